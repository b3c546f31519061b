//! HD44780 character LCD (16 × 2, 4-bit bus, R/W tied low) as a board
//! device: the controller model of [`crate::hd44780`] on any six pins.
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | controller | everything in [`crate::hd44780`]'s table: 4-bit interface, power-on state and busy times, strobes lost while busy |
//! | pins | RS, E, D4–D7 as the chip drives them; a pin that is an input reads low at the LCD |
//! | recorded | the visible text once it has stayed unchanged for 20 ms after a change (`lcd "…" "…"` in the event trace), each lost strobe (`lcd-lost`) |
//! | power-on | the module powers up with the chip (cycle 0) |
//! | not modelled | 8-bit bus wiring, reads (R/W), other geometries |
//!
//! Board keys: `rs`, `e`, `d4`, `d5`, `d6`, `d7`. Scenario: `expect_lcd`.

use crate::board::BoardError;
use crate::device::{Ctx, Device, DevicePin, PinUse};
use crate::devices::Env;
use crate::event::EventKind;
use crate::hd44780::{Lcd, LcdStrobe};
use crate::toml_file::Table;
use picsim_emulator::pins::{Pin, PinEdge};
use std::any::Any;

/// Time the text must stay unchanged before it is recorded (s).
const SETTLE_S: f64 = 0.020;

/// An HD44780 module.
#[derive(Clone, Debug)]
pub struct LcdModule {
    name: String,
    rs: Pin,
    e: Pin,
    data: [Pin; 4],
    lcd: Lcd,
    settle: u64,
    dirty: Option<u64>,
    shown: [String; 2],
}

impl LcdModule {
    /// A module on these pins, for a chip with `cps` cycles per second.
    pub fn new(name: &str, rs: Pin, e: Pin, data: [Pin; 4], cps: f64) -> LcdModule {
        LcdModule {
            name: name.to_string(),
            rs,
            e,
            data,
            lcd: Lcd::new(cps),
            settle: (SETTLE_S * cps).round() as u64,
            dirty: None,
            shown: [" ".repeat(16), " ".repeat(16)],
        }
    }

    /// The visible text of both lines now.
    pub fn visible(&self) -> [String; 2] {
        self.lcd.visible()
    }

    /// Strobes lost while the controller was busy.
    pub fn lost(&self) -> u64 {
        self.lcd.lost()
    }

    /// Instructions and data writes executed.
    pub fn executed(&self) -> u64 {
        self.lcd.executed()
    }
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, env: &Env) -> Result<Box<dyn Device>, BoardError> {
    let data = [t.pin("d4")?, t.pin("d5")?, t.pin("d6")?, t.pin("d7")?];
    Ok(Box::new(LcdModule::new(
        name,
        t.pin("rs")?,
        t.pin("e")?,
        data,
        env.cycles_per_second,
    )))
}

impl Device for LcdModule {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "lcd_hd44780"
    }
    fn pins(&self) -> Vec<DevicePin> {
        let mut v = vec![
            DevicePin {
                pin: self.rs,
                role: "rs",
                usage: PinUse::Listen,
            },
            DevicePin {
                pin: self.e,
                role: "e",
                usage: PinUse::Listen,
            },
        ];
        for (pin, role) in self.data.iter().zip(["d4", "d5", "d6", "d7"]) {
            v.push(DevicePin {
                pin: *pin,
                role,
                usage: PinUse::Listen,
            });
        }
        v
    }
    fn edges(&mut self, ctx: &mut Ctx<'_>, _edges: &[PinEdge]) {
        let hi = |p: Pin| ctx.driven(p) == Some(true);
        let mut d = 0;
        for (i, p) in self.data.iter().enumerate() {
            if hi(*p) {
                d |= 1 << i;
            }
        }
        let (rs, e) = (hi(self.rs), hi(self.e));
        match self.lcd.pins(ctx.now(), rs, e, d) {
            LcdStrobe::Executed { .. } => self.dirty = Some(ctx.now() + self.settle),
            LcdStrobe::Lost => ctx.push(EventKind::LcdLost),
            _ => {}
        }
    }
    fn deadline(&self) -> Option<u64> {
        self.dirty
    }
    fn fire(&mut self, ctx: &mut Ctx<'_>) {
        self.dirty = None;
        let v = self.lcd.visible();
        if v != self.shown {
            self.shown = v.clone();
            ctx.push(EventKind::LcdText { lines: v });
        }
    }
    fn report(&self) -> Vec<String> {
        let v = self.lcd.visible();
        vec![
            format!("lcd |{}|", v[0]),
            format!("lcd |{}|  ({} lost strobes)", v[1], self.lcd.lost()),
        ]
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
