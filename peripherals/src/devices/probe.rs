//! Logic probe on one pin: records every level change the chip drives.
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | what | the chip-driven level of the pin (`1`, `0`, `z` for input / released) at the cycle of each change |
//! | storage | the first `keep` changes (default 100,000) are kept with their cycles; all are counted, with the cycles spent high |
//! | recorded | with `trace = true`, each change as an event `dev NAME 1|0|z` |
//! | not modelled | levels the board drives on an input pin (the probe sees the chip's side) |
//!
//! Board keys: `pin`, `keep`, `trace`.

use crate::board::BoardError;
use crate::device::{Ctx, Device, DevicePin, PinUse};
use crate::devices::Env;
use crate::toml_file::Table;
use picsim_emulator::pins::{Pin, PinEdge};
use std::any::Any;

/// A logic probe.
#[derive(Clone, Debug)]
pub struct Probe {
    name: String,
    pin: Pin,
    keep: usize,
    trace: bool,
    changes: Vec<(u64, Option<bool>)>,
    count: u64,
    level: Option<bool>,
    high_since: Option<u64>,
    high_cycles: u64,
}

impl Probe {
    /// A probe on `pin` keeping the first `keep` changes.
    pub fn new(name: &str, pin: Pin, keep: usize) -> Probe {
        Probe {
            name: name.to_string(),
            pin,
            keep,
            trace: false,
            changes: Vec::new(),
            count: 0,
            level: None,
            high_since: None,
            high_cycles: 0,
        }
    }

    /// The kept changes: (cycle, level).
    pub fn changes(&self) -> &[(u64, Option<bool>)] {
        &self.changes
    }

    /// All changes seen.
    pub fn count(&self) -> u64 {
        self.count
    }

    /// Cycles spent high before `now`.
    pub fn high_cycles(&self, now: u64) -> u64 {
        self.high_cycles + self.high_since.map_or(0, |s| now - s)
    }
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, _env: &Env) -> Result<Box<dyn Device>, BoardError> {
    let mut p = Probe::new(name, t.pin("pin")?, t.num("keep", 1e5, 0.0, 1e7)? as usize);
    p.trace = t.bool_opt("trace")?.unwrap_or(false);
    Ok(Box::new(p))
}

impl Device for Probe {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "probe"
    }
    fn pins(&self) -> Vec<DevicePin> {
        DevicePin::single(self.pin, PinUse::Listen)
    }
    fn edges(&mut self, ctx: &mut Ctx<'_>, edges: &[PinEdge]) {
        let Some(e) = edges.iter().rev().find(|e| e.pin == self.pin) else {
            return;
        };
        if e.level == self.level {
            return;
        }
        let now = ctx.now();
        if let Some(s) = self.high_since.take() {
            self.high_cycles += now - s;
        }
        if e.level == Some(true) {
            self.high_since = Some(now);
        }
        self.level = e.level;
        self.count += 1;
        if self.changes.len() < self.keep {
            self.changes.push((now, e.level));
        }
        if self.trace {
            let l = match e.level {
                Some(true) => "1",
                Some(false) => "0",
                None => "z",
            };
            ctx.note(l.into());
        }
    }
    fn report(&self) -> Vec<String> {
        vec![format!("probe {} changes", self.count)]
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
