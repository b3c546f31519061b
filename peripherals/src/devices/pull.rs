//! Pull-up or pull-down resistor on one pin: the level of the line
//! whenever nothing else drives it (open-drain lines such as I²C, RA4).
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | level | logic level only: the pull's level while neither the chip nor a device drives the pin; any driver wins |
//! | timing | instantaneous (no RC rise time) |
//! | not modelled | resistance, rise time, current, analog level (an ADC reads 0 V) |
//!
//! Board keys: `pin`, `to = "up" | "down"` (default up).

use crate::board::BoardError;
use crate::device::{Device, DevicePin, PinUse};
use crate::devices::Env;
use crate::toml_file::Table;
use picsim_emulator::pins::Pin;
use std::any::Any;

/// A pull resistor.
#[derive(Clone, Debug)]
pub struct Pull {
    name: String,
    pin: Pin,
    up: bool,
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, _env: &Env) -> Result<Box<dyn Device>, BoardError> {
    Ok(Box::new(Pull {
        name: name.to_string(),
        pin: t.pin("pin")?,
        up: t.choice("to", &["up", "down"])? == "up",
    }))
}

impl Device for Pull {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "pull"
    }
    fn pins(&self) -> Vec<DevicePin> {
        DevicePin::single(self.pin, PinUse::Pull(self.up))
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
