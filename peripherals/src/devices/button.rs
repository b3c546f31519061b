//! Push button or switch between one pin and a rail, with its pull
//! resistor and optional contact bounce.
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | levels | pressed: the `pressed` level; released: the pull (`up` = high, `down` = low, `none` = released, so the chip's own weak pull-up or a `pull` device decides) |
//! | contention | the chip's output driver wins over the button (no current model) |
//! | bounce | with `bounce = "2ms"`, each press or release toggles the line `bounces` times (default 3) at evenly spaced cycles within the bounce time before it settles; deterministic, the same on every run |
//! | timing | a scenario's `set` takes effect at the chip's current cycle; bounce edges at their exact cycles (the chip queues them) |
//! | not modelled | contact resistance, RC debounce networks, random bounce |
//!
//! Board keys: `pin`, `pressed = "low" | "high"` (default low), `pull =
//! "up" | "down" | "none"` (default up), `bounce` (a duration, default
//! none), `bounces` (1..=100). Scenario: `{ set = NAME, pressed = BOOL }`.

use crate::board::BoardError;
use crate::device::{Ctx, Device, DevicePin, PinUse, SetValue};
use crate::devices::Env;
use crate::toml_file::Table;
use picsim_emulator::pins::Pin;
use std::any::Any;

/// A button.
#[derive(Clone, Debug)]
pub struct Button {
    name: String,
    pin: Pin,
    pressed_level: bool,
    released_level: Option<bool>,
    bounce_cycles: u64,
    bounces: u32,
    pressed: bool,
    presses: u64,
}

impl Button {
    /// A released button on `pin`.
    pub fn new(name: &str, pin: Pin, pressed_level: bool, released_level: Option<bool>) -> Button {
        Button {
            name: name.to_string(),
            pin,
            pressed_level,
            released_level,
            bounce_cycles: 0,
            bounces: 0,
            pressed: false,
            presses: 0,
        }
    }

    /// Bounce for `cycles` with `bounces` toggles on every change.
    pub fn with_bounce(mut self, cycles: u64, bounces: u32) -> Button {
        self.bounce_cycles = cycles;
        self.bounces = bounces;
        self
    }

    fn level(&self, pressed: bool) -> Option<bool> {
        if pressed {
            Some(self.pressed_level)
        } else {
            self.released_level
        }
    }

    /// Whether it is held down.
    pub fn is_pressed(&self) -> bool {
        self.pressed
    }

    /// Press (`true`) or release it from `ctx.now()`.
    pub fn press(&mut self, ctx: &mut Ctx<'_>, down: bool) {
        if down == self.pressed {
            return;
        }
        self.pressed = down;
        if down {
            self.presses += 1;
        }
        let now = ctx.now();
        let (from, to) = (self.level(!down), self.level(down));
        let n = u64::from(self.bounces) * 2;
        if self.bounce_cycles > 0 && n > 0 {
            // Toggle between the new and the old level, then settle.
            for i in 0..n {
                let at = now + self.bounce_cycles * i / n;
                ctx.drive_at(self.pin, if i.is_multiple_of(2) { to } else { from }, at);
            }
            ctx.drive_at(self.pin, to, now + self.bounce_cycles);
        } else {
            ctx.drive_at(self.pin, to, now);
        }
        ctx.note(if down {
            "pressed".into()
        } else {
            "released".into()
        });
    }
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, env: &Env) -> Result<Box<dyn Device>, BoardError> {
    let pin = t.pin("pin")?;
    let pressed_level = t.choice("pressed", &["low", "high"])? == "high";
    let released_level = match t.choice("pull", &["up", "down", "none"])? {
        "up" => Some(true),
        "down" => Some(false),
        _ => None,
    };
    if released_level == Some(pressed_level) {
        return Err(t.error(
            "pull",
            "the pull gives the same level as a press: the button would do nothing",
        ));
    }
    let mut b = Button::new(name, pin, pressed_level, released_level);
    if let Some(d) = t.duration_opt("bounce")? {
        let bounces = t.num("bounces", 3.0, 1.0, 100.0)? as u32;
        b = b.with_bounce(d.cycles(env.cycles_per_second), bounces);
    } else if t.has("bounces") {
        return Err(t.error("bounces", "needs `bounce` (the bounce time)"));
    }
    Ok(Box::new(b))
}

impl Device for Button {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "button"
    }
    fn pins(&self) -> Vec<DevicePin> {
        DevicePin::single(self.pin, PinUse::Drive)
    }
    fn start(&mut self, ctx: &mut Ctx<'_>) {
        let l = self.level(false);
        ctx.drive(self.pin, l);
    }
    fn set(&mut self, ctx: &mut Ctx<'_>, key: &str, value: &SetValue) -> Result<(), String> {
        match (key, value) {
            ("pressed", SetValue::Bool(b)) => {
                self.press(ctx, *b);
                Ok(())
            }
            ("pressed", v) => Err(format!("pressed takes true or false, not {v}")),
            _ => Err(format!("a button has no settable key `{key}` (pressed)")),
        }
    }
    fn report(&self) -> Vec<String> {
        vec![format!(
            "button {} ({} presses)",
            if self.pressed { "pressed" } else { "released" },
            self.presses
        )]
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
