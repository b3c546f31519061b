//! Square-wave or pulse source on one pin: an external clock for T0CKI or
//! T1CKI, a pulse train for CCP capture, RB0/INT or RB change inputs.
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | edges | pulse `n` rises at `start + round(n·P)` and falls at `start + round(n·P + duty·P)` instruction cycles, `P = Fcy / hz`: exact to the instruction cycle, with no accumulated drift |
//! | delivery | edges are queued in the chip ahead of time (64 at a time), so the chip does not stop for them; each takes effect at its own cycle, whatever instruction is running |
//! | count | `pulses = N` stops after N pulses (low afterwards); otherwise it runs for ever |
//! | limits | `hz` up to Fcy / 2 (a rising and a falling edge need different cycles); faster inputs need sub-cycle timing, which picsim does not model (T1 oscillator crystals, asynchronous prescaler inputs above Fcy) |
//! | not modelled | rise/fall times, jitter |
//!
//! Board keys: `pin`, `hz`, `duty` (0 < duty < 1, default 0.5), `start` (a
//! duration, default 0), `pulses`, `idle = "low" | "high"` (the level
//! between pulses, default low: pulses are high-going). Scenario: `{ set =
//! NAME, hz = 1000 }` restarts the wave at the new frequency, `{ set =
//! NAME, running = false }` stops it.

use crate::board::BoardError;
use crate::device::{Ctx, Device, DevicePin, PinUse, SetValue};
use crate::devices::Env;
use crate::toml_file::Table;
use picsim_emulator::pins::Pin;
use std::any::Any;

/// Edges queued in the chip per callback.
const BATCH: u64 = 64;

/// A clock or pulse source.
#[derive(Clone, Debug)]
pub struct Clock {
    name: String,
    pin: Pin,
    cps: f64,
    hz: f64,
    duty: f64,
    idle_high: bool,
    start: u64,
    pulses: Option<u64>,
    /// Index of the next edge to queue (even = leading edge of pulse k/2).
    next_edge: u64,
    running: bool,
    next: Option<u64>,
}

impl Clock {
    /// A `hz` source on `pin` starting at `start`, with `duty` high time.
    pub fn new(name: &str, pin: Pin, cps: f64, hz: f64, duty: f64, start: u64) -> Clock {
        Clock {
            name: name.to_string(),
            pin,
            cps,
            hz,
            duty,
            idle_high: false,
            start,
            pulses: None,
            next_edge: 0,
            running: true,
            next: Some(start),
        }
    }

    /// Stop after `n` pulses.
    pub fn with_pulses(mut self, n: u64) -> Clock {
        self.pulses = Some(n);
        self
    }

    /// Cycle of edge `i`.
    fn edge_at(&self, i: u64) -> u64 {
        let period = self.cps / self.hz;
        let k = (i / 2) as f64;
        let off = if i.is_multiple_of(2) {
            k * period
        } else {
            (k + self.duty) * period
        };
        self.start + off.round() as u64
    }

    /// Edges produced so far (queued included).
    pub fn edges_queued(&self) -> u64 {
        self.next_edge
    }

    fn queue(&mut self, ctx: &mut Ctx<'_>) {
        let end = self.pulses.map_or(u64::MAX, |n| n * 2);
        let stop = (self.next_edge + BATCH).min(end);
        let mut last = self.start;
        while self.next_edge < stop {
            let i = self.next_edge;
            let at = self.edge_at(i).max(ctx.now());
            let active = i.is_multiple_of(2);
            ctx.drive_at(self.pin, Some(active != self.idle_high), at);
            last = at;
            self.next_edge += 1;
        }
        self.next = (self.next_edge < end).then_some(last);
    }
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, env: &Env) -> Result<Box<dyn Device>, BoardError> {
    let cps = env.cycles_per_second;
    let pin = t.pin("pin")?;
    let hz = t
        .num_opt("hz", 1e-3, cps / 2.0)?
        .ok_or_else(|| t.error("hz", "missing (required)"))?;
    let duty = t.num("duty", 0.5, 0.0, 1.0)?;
    if duty <= 0.0 || duty >= 1.0 {
        return Err(t.error("duty", "must be strictly between 0 and 1"));
    }
    let start = t.duration_opt("start")?.map_or(0, |d| d.cycles(cps));
    let mut c = Clock::new(name, pin, cps, hz, duty, start);
    c.idle_high = t.choice("idle", &["low", "high"])? == "high";
    if let Some(n) = t.num_opt("pulses", 1.0, 1e12)? {
        c = c.with_pulses(n as u64);
    }
    Ok(Box::new(c))
}

impl Device for Clock {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "clock"
    }
    fn pins(&self) -> Vec<DevicePin> {
        DevicePin::single(self.pin, PinUse::Drive)
    }
    fn start(&mut self, ctx: &mut Ctx<'_>) {
        ctx.drive(self.pin, Some(self.idle_high));
        self.queue(ctx);
    }
    fn deadline(&self) -> Option<u64> {
        self.next.filter(|_| self.running)
    }
    fn fire(&mut self, ctx: &mut Ctx<'_>) {
        self.queue(ctx);
    }
    fn set(&mut self, ctx: &mut Ctx<'_>, key: &str, value: &SetValue) -> Result<(), String> {
        match (key, value) {
            ("hz", SetValue::Number(hz)) if *hz > 0.0 && *hz <= self.cps / 2.0 => {
                // Edges already queued stay; the new wave starts after them.
                let from = self.next.unwrap_or(ctx.now()).max(ctx.now()) + 1;
                self.hz = *hz;
                self.start = from;
                self.next_edge = 0;
                self.pulses = None;
                self.running = true;
                self.next = Some(from);
                ctx.note(format!("{hz} Hz"));
                Ok(())
            }
            ("hz", v) => Err(format!(
                "hz takes a number in (0, {}], not {v}",
                self.cps / 2.0
            )),
            ("running", SetValue::Bool(false)) => {
                self.running = false;
                self.next = None;
                Ok(())
            }
            _ => Err(format!(
                "a clock has no settable key `{key}` with that value (hz = NUMBER, running = false)"
            )),
        }
    }
    fn report(&self) -> Vec<String> {
        vec![format!("clock {} Hz, {} edges", self.hz, self.next_edge)]
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
