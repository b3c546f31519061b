//! The scan servo as a board device: the hobby-servo model of
//! [`crate::servo`] on one pin; it carries the IR ranger on a robot
//! board.
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | servo | everything in [`crate::servo`]'s table: pulse width → target angle, end stops, glitches ignored, constant slew rate, arrival time |
//! | recorded | each accepted pulse whose width differs from the previous accepted one (`servo-pulse`), ignored pulses (`servo-ignored`), arrival at the target (`servo-at`) |
//! | not modelled | see [`crate::servo`] |
//!
//! Board keys: `pin` (default RC2) and the servo parameters
//! `min_pulse_us`, `max_pulse_us`, `deg_per_s`, `ignore_below_us`,
//! `ignore_above_us` (defaults: the paper robot's, `peripherals/BOARD.md`).

use crate::board::{BoardError, ServoParams};
use crate::device::{Ctx, Device, DevicePin, PinUse};
use crate::devices::Env;
use crate::event::EventKind;
use crate::servo::{PulseResult, Servo};
use crate::toml_file::Table;
use picsim_emulator::pins::{Pin, PinEdge};
use std::any::Any;

/// The scan servo.
#[derive(Clone, Debug)]
pub struct ScanServo {
    name: String,
    pin: Pin,
    cps: f64,
    servo: Servo,
    last_width: Option<u64>,
}

impl ScanServo {
    /// A servo at 0° on `pin`.
    pub fn new(name: &str, pin: Pin, params: &ServoParams, cps: f64) -> ScanServo {
        ScanServo {
            name: name.to_string(),
            pin,
            cps,
            servo: Servo::new(params, cps),
            last_width: None,
        }
    }

    /// Horn angle at `cycle` (degrees, + = right).
    pub fn angle_at(&self, cycle: u64) -> f64 {
        self.servo.angle_at(cycle)
    }

    /// The servo model.
    pub fn model(&self) -> &Servo {
        &self.servo
    }
}

/// Read the servo parameters of a `[[device]]` table over `defaults`.
pub fn params(t: &Table, defaults: &ServoParams) -> Result<ServoParams, BoardError> {
    let p = ServoParams {
        min_pulse_us: t.num("min_pulse_us", defaults.min_pulse_us, 1.0, 1e5)?,
        max_pulse_us: t.num("max_pulse_us", defaults.max_pulse_us, 1.0, 1e5)?,
        deg_per_s: t.num("deg_per_s", defaults.deg_per_s, 1e-3, 1e6)?,
        ignore_below_us: t.num("ignore_below_us", defaults.ignore_below_us, 0.0, 1e5)?,
        ignore_above_us: t.num("ignore_above_us", defaults.ignore_above_us, 0.0, 1e6)?,
    };
    if p.min_pulse_us >= p.max_pulse_us {
        let key = if t.has("max_pulse_us") {
            "max_pulse_us"
        } else {
            "min_pulse_us"
        };
        return Err(t.error(key, "min_pulse_us must be below max_pulse_us"));
    }
    Ok(p)
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, env: &Env) -> Result<Box<dyn Device>, BoardError> {
    let pin = t.pin("pin")?;
    let p = params(t, &crate::Board::default().servo)?;
    Ok(Box::new(ScanServo::new(
        name,
        pin,
        &p,
        env.cycles_per_second,
    )))
}

impl Device for ScanServo {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "servo"
    }
    fn pins(&self) -> Vec<DevicePin> {
        DevicePin::single(self.pin, PinUse::Listen)
    }
    fn edges(&mut self, ctx: &mut Ctx<'_>, edges: &[PinEdge]) {
        for e in edges.iter().filter(|e| e.pin == self.pin) {
            match self.servo.edge(e.cycle, e.level) {
                Some(PulseResult::Accepted { width, target_deg })
                    if self.last_width != Some(width) =>
                {
                    self.last_width = Some(width);
                    let width_us = width as f64 * 1e6 / self.cps;
                    ctx.push(EventKind::ServoPulse {
                        width_us,
                        target_deg,
                    });
                }
                Some(PulseResult::Ignored { width }) => {
                    let width_us = width as f64 * 1e6 / self.cps;
                    ctx.push(EventKind::ServoIgnored { width_us });
                }
                _ => {}
            }
        }
    }
    fn deadline(&self) -> Option<u64> {
        self.servo.next_deadline()
    }
    fn fire(&mut self, ctx: &mut Ctx<'_>) {
        let angle_deg = self.servo.arrive();
        ctx.push(EventKind::ServoArrived { angle_deg });
    }
    fn report(&self) -> Vec<String> {
        let (ok, ignored) = self.servo.counts();
        vec![format!(
            "servo at {:+.1} deg ({ok} pulses, {ignored} ignored)",
            self.servo.target()
        )]
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
