//! LED on one pin, active high (anode to the pin) or active low (cathode
//! to the pin, anode to VDD).
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | state | on while the chip drives the pin to its active level; off while it drives the other level or the pin is an input / released open-drain output |
//! | timing | changes at the cycle of the chip's pin edge |
//! | recorded | each change as an event (`dev NAME on` / `off`), the number of turn-ons, the cycles spent on |
//! | not modelled | brightness, current, forward voltage (the pin reads back its driven level) |
//!
//! Board keys: `pin`, `active = "high" | "low"` (default high).

use crate::board::BoardError;
use crate::device::{Ctx, Device, DevicePin, PinUse};
use crate::devices::Env;
use crate::toml_file::Table;
use picsim_emulator::pins::{Pin, PinEdge};
use std::any::Any;

/// An LED.
#[derive(Clone, Debug)]
pub struct Led {
    name: String,
    pin: Pin,
    active_high: bool,
    on: bool,
    since: u64,
    on_cycles: u64,
    turn_ons: u64,
}

impl Led {
    /// An LED on `pin`, off.
    pub fn new(name: &str, pin: Pin, active_high: bool) -> Led {
        Led {
            name: name.to_string(),
            pin,
            active_high,
            on: false,
            since: 0,
            on_cycles: 0,
            turn_ons: 0,
        }
    }

    /// Whether it is lit.
    pub fn is_on(&self) -> bool {
        self.on
    }

    /// How many times it turned on.
    pub fn turn_ons(&self) -> u64 {
        self.turn_ons
    }

    /// Cycles spent lit before `now` (≥ the last change).
    pub fn on_cycles(&self, now: u64) -> u64 {
        self.on_cycles + if self.on { now - self.since } else { 0 }
    }
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, _env: &Env) -> Result<Box<dyn Device>, BoardError> {
    let pin = t.pin("pin")?;
    let active_high = t.choice("active", &["high", "low"])? == "high";
    Ok(Box::new(Led::new(name, pin, active_high)))
}

impl Device for Led {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "led"
    }
    fn pins(&self) -> Vec<DevicePin> {
        DevicePin::single(self.pin, PinUse::Listen)
    }
    fn edges(&mut self, ctx: &mut Ctx<'_>, edges: &[PinEdge]) {
        let Some(e) = edges.iter().rev().find(|e| e.pin == self.pin) else {
            return;
        };
        let on = e.level == Some(self.active_high);
        if on != self.on {
            let now = ctx.now();
            if self.on {
                self.on_cycles += now - self.since;
            } else {
                self.turn_ons += 1;
            }
            self.on = on;
            self.since = now;
            ctx.note(if on { "on".into() } else { "off".into() });
        }
    }
    fn report(&self) -> Vec<String> {
        vec![format!(
            "led {} ({} turn-ons)",
            if self.on { "on" } else { "off" },
            self.turn_ons
        )]
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
