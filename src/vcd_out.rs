//! The VCD of a maze run (`--vcd FILE`), written with the `vcd` crate.
//!
//! Scope `picsim`: one wire per wired pin (`RB0_drive_A`, ...; `z` while
//! the pin is an input), the chip's internal signals `GO_DONE` and `T0IF`
//! (the TMR0 overflow flag) at instruction-cycle resolution, and the world
//! as real variables: `servo_deg`, `steer_deg`, `robot_x_mm`, `robot_y_mm`,
//! `robot_heading_deg`, sampled after every scheduler pass (they change
//! only at pin edges and device deadlines), the sensor's output `sensor_v`
//! and the last A/D result `adc_result` (10 bits). The timescale is the largest
//! VCD unit that divides the instruction cycle `Tcy = 4 / Fosc` exactly
//! (100 ns at 20 MHz, timestamps are `cycle * Tcy / unit`); a clock whose
//! Tcy is not a whole number of femtoseconds is rounded to 1 fs.

use std::io::{self, Write};

use picsim_emulator::pins::{Pin, PinEdge};
use picsim_peripherals::Pose;
use vcd::{IdCode, TimescaleUnit, Value, VarType};

/// The world's state after a scheduler pass.
#[derive(Clone, Copy, Debug)]
pub struct Sample {
    /// Chip cycle.
    pub cycle: u64,
    /// Robot pose.
    pub pose: Pose,
    /// Servo horn angle.
    pub servo_deg: f64,
    /// Steering angle.
    pub steer_deg: f64,
}

impl Sample {
    /// Whether `o` shows a different state.
    pub fn differs(&self, o: &Sample) -> bool {
        self.pose != o.pose || self.servo_deg != o.servo_deg || self.steer_deg != o.steer_deg
    }
}

/// Everything the VCD shows.
#[derive(Debug)]
pub struct VcdInput<'a> {
    /// Fosc in Hz.
    pub clock_hz: f64,
    /// Wired pins and their board names (empty: the pin's name alone).
    pub pins: &'a [(Pin, &'static str)],
    /// Their levels at cycle 0 (`None`: input).
    pub initial: &'a [Option<bool>],
    /// Pin edges in cycle order.
    pub edges: &'a [PinEdge],
    /// Internal signals: (cycle, bit 0 GO/DONE, bit 1 T0IF).
    pub signals: &'a [(u64, u8)],
    /// World samples.
    pub samples: &'a [Sample],
    /// The sensor's output voltage changes: (cycle, volts).
    pub sensor: &'a [(u64, f64)],
    /// Completed A/D conversions: (cycle, 10-bit result).
    pub adc: &'a [(u64, u16)],
    /// Registers shown as 8-bit vectors (their names) and their changes:
    /// (cycle, index, value).
    pub regs: &'a [String],
    /// See `regs`.
    pub reg_changes: &'a [(u64, usize, u8)],
    /// Last cycle of the run.
    pub end: u64,
}

/// The timescale (multiplier, unit) and the timestamps per cycle.
pub fn timescale(clock_hz: f64) -> (u32, TimescaleUnit, u64) {
    let tcy_fs = (4.0e15 / clock_hz).round().max(1.0) as u64;
    let units: [(u64, TimescaleUnit); 6] = [
        (1_000_000_000_000_000, TimescaleUnit::S),
        (1_000_000_000_000, TimescaleUnit::MS),
        (1_000_000_000, TimescaleUnit::US),
        (1_000_000, TimescaleUnit::NS),
        (1_000, TimescaleUnit::PS),
        (1, TimescaleUnit::FS),
    ];
    for (base, unit) in units {
        for mult in [100u64, 10, 1] {
            let u = base * mult;
            if tcy_fs.is_multiple_of(u) {
                return (mult as u32, unit, tcy_fs / u);
            }
        }
    }
    (1, TimescaleUnit::FS, tcy_fs)
}

/// A 10-bit value, most significant bit first.
/// A register's value as an 8-bit vector, MSB first.
fn byte_bits(x: u8) -> Vec<Value> {
    (0..8)
        .rev()
        .map(|k| {
            if x >> k & 1 != 0 {
                Value::V1
            } else {
                Value::V0
            }
        })
        .collect()
}

fn bits(r: u16) -> Vec<Value> {
    (0..10)
        .rev()
        .map(|k| {
            if r >> k & 1 != 0 {
                Value::V1
            } else {
                Value::V0
            }
        })
        .collect()
}

fn level(l: Option<bool>) -> Value {
    match l {
        Some(true) => Value::V1,
        Some(false) => Value::V0,
        None => Value::Z,
    }
}

#[derive(Clone, Copy)]
enum Change {
    Pin(usize, Option<bool>),
    Sig(u8),
    World(usize),
    Sensor(f64),
    Adc(u16),
    Reg(usize, u8),
}

/// Write the VCD to `out`.
pub fn write<W: Write>(out: &mut W, v: &VcdInput) -> io::Result<()> {
    let mut w = vcd::Writer::new(out);
    let (mult, unit, per_cycle) = timescale(v.clock_hz);
    w.comment(&format!(
        "picsim={} maze run; one timestamp unit per the timescale, Tcy = 4/Fosc",
        crate::VERSION
    ))?;
    w.timescale(mult, unit)?;
    w.add_module("picsim")?;
    // The sensor's pin is an analog input: a real signal of its voltage
    // (the same values as `sensor_v`), not a wire that would stay at `z`.
    let mut pin_ids: Vec<IdCode> = Vec::new();
    let analog: Vec<bool> = v.pins.iter().map(|(_, name)| *name == "sensor").collect();
    for (k, (p, name)) in v.pins.iter().enumerate() {
        let n = if name.is_empty() {
            p.to_string()
        } else {
            format!("{p}_{}", name.replace('.', "_"))
        };
        pin_ids.push(if analog[k] {
            w.add_var(VarType::Real, 64, &n, None)?
        } else {
            w.add_wire(1, &n)?
        });
    }
    let go = w.add_wire(1, "GO_DONE")?;
    let t0if = w.add_wire(1, "T0IF")?;
    let real = |w: &mut vcd::Writer<&mut W>, n: &str| w.add_var(VarType::Real, 64, n, None);
    let servo = real(&mut w, "servo_deg")?;
    let steer = real(&mut w, "steer_deg")?;
    let x = real(&mut w, "robot_x_mm")?;
    let y = real(&mut w, "robot_y_mm")?;
    let h = real(&mut w, "robot_heading_deg")?;
    let sensor_v = real(&mut w, "sensor_v")?;
    let adc = w.add_wire(10, "adc_result")?;
    let mut reg_ids = Vec::new();
    for r in v.regs {
        reg_ids.push(w.add_wire(8, r)?);
    }
    w.upscope()?;
    w.enddefinitions()?;

    // Every change with its cycle, in cycle order (stable: pins, then
    // internal signals, then the world on a tie).
    let mut changes: Vec<(u64, Change)> = Vec::new();
    for e in v.edges {
        if let Some(k) = v.pins.iter().position(|(p, _)| *p == e.pin) {
            changes.push((e.cycle, Change::Pin(k, e.level)));
        }
    }
    changes.extend(v.signals.iter().map(|&(c, s)| (c, Change::Sig(s))));
    changes.extend(
        v.samples
            .iter()
            .enumerate()
            .map(|(i, s)| (s.cycle, Change::World(i))),
    );
    changes.extend(v.sensor.iter().map(|&(c, x)| (c, Change::Sensor(x))));
    changes.extend(v.adc.iter().map(|&(c, r)| (c, Change::Adc(r))));
    changes.extend(
        v.reg_changes
            .iter()
            .map(|&(c, k, x)| (c, Change::Reg(k, x))),
    );
    changes.sort_by_key(|c| c.0);

    w.timestamp(0)?;
    w.begin(vcd::SimulationCommand::Dumpvars)?;
    // A pin wired twice (a shared line) shows the same level on each wire.
    for (k, id) in pin_ids.iter().enumerate() {
        if analog[k] {
            w.change_real(*id, 0.0)?;
        } else {
            w.change_scalar(*id, level(v.initial[k]))?;
        }
    }
    w.change_scalar(go, Value::V0)?;
    w.change_scalar(t0if, Value::V0)?;
    let (p0, s0, st0) = match v.samples.first() {
        Some(s) => (s.pose, s.servo_deg, s.steer_deg),
        None => (Pose::new_deg(0.0, 0.0, 0.0), 0.0, 0.0),
    };
    w.change_real(servo, s0)?;
    w.change_real(steer, st0)?;
    w.change_real(x, p0.x)?;
    w.change_real(y, p0.y)?;
    w.change_real(h, p0.heading_deg())?;
    w.change_real(sensor_v, 0.0)?;
    w.change_vector(adc, bits(0))?;
    for id in &reg_ids {
        w.change_vector(*id, byte_bits(0))?;
    }
    w.end()?;
    let mut now = 0u64;
    let mut sig = 0u8;
    let mut levels: Vec<Option<bool>> = v.initial.to_vec();
    for (c, ch) in changes {
        let t = c * per_cycle;
        let mut stamp = |w: &mut vcd::Writer<&mut W>| -> io::Result<()> {
            if t != now {
                now = t;
                w.timestamp(t)?;
            }
            Ok(())
        };
        match ch {
            Change::Pin(k, l) => {
                let pin = v.pins[k].0;
                for (j, (p, _)) in v.pins.iter().enumerate() {
                    if *p == pin && !analog[j] && levels[j] != l {
                        levels[j] = l;
                        stamp(&mut w)?;
                        w.change_scalar(pin_ids[j], level(l))?;
                    }
                }
            }
            Change::Sig(s) => {
                let d = s ^ sig;
                sig = s;
                if d != 0 {
                    stamp(&mut w)?;
                }
                if d & 1 != 0 {
                    w.change_scalar(go, if s & 1 != 0 { Value::V1 } else { Value::V0 })?;
                }
                if d & 2 != 0 {
                    w.change_scalar(t0if, if s & 2 != 0 { Value::V1 } else { Value::V0 })?;
                }
            }
            Change::Sensor(x) => {
                stamp(&mut w)?;
                w.change_real(sensor_v, x)?;
                for (j, id) in pin_ids.iter().enumerate() {
                    if analog[j] {
                        w.change_real(*id, x)?;
                    }
                }
            }
            Change::Adc(r) => {
                stamp(&mut w)?;
                w.change_vector(adc, bits(r))?;
            }
            Change::Reg(k, x) => {
                stamp(&mut w)?;
                w.change_vector(reg_ids[k], byte_bits(x))?;
            }
            Change::World(i) => {
                let s = v.samples[i];
                let prev = if i > 0 { Some(v.samples[i - 1]) } else { None };
                let vals = [
                    (servo, s.servo_deg, prev.map(|p| p.servo_deg)),
                    (steer, s.steer_deg, prev.map(|p| p.steer_deg)),
                    (x, s.pose.x, prev.map(|p| p.pose.x)),
                    (y, s.pose.y, prev.map(|p| p.pose.y)),
                    (h, s.pose.heading_deg(), prev.map(|p| p.pose.heading_deg())),
                ];
                for (id, val, old) in vals {
                    if old != Some(val) && i > 0 {
                        stamp(&mut w)?;
                        w.change_real(id, val)?;
                    }
                }
            }
        }
    }
    let t_end = v.end * per_cycle;
    if t_end > now {
        w.timestamp(t_end)?;
    }
    w.flush()
}
