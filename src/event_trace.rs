//! The event trace of a maze run (`picsim run --maze M --trace FILE`).
//!
//! One line per observable event, in cycle order, after a versioned header:
//!
//! ```text
//! # picsim-events v1
//! # firmware: robot.asm fnv64=0123456789ABCDEF words=1234
//! # maze: m1 fnv64=...
//! # board: default
//! # seed: 0
//! # clock: 20000000 Hz
//! # columns: CYCLE KIND FIELDS...
//! 0000000000 servo-pulse 1500.0us target=+0.0
//! ```
//!
//! The cycle is 10 lower-case hex digits. The world's events (servo pulses
//! and arrivals, stepper step runs and lost steps, sensor updates, LCD text,
//! UART lines, poses, the outcome) use the text of
//! [`picsim_peripherals::Event`]; the chip adds `adc` (conversions), `warn`
//! (stack wrap, Tacq/TAD, watchdog) and, with `--trace-calls`, `call` and
//! `return`. Events of one cycle keep the order world first, then chip
//! (conversions, warnings, calls in the order they happened).
//!
//! [`TraceChip`] is the chip the traced run uses: the [`Mcu`] plus the
//! observers that only some runs need (instruction trace for a cycle window,
//! call tracing, internal signals for the VCD). Without them it runs the
//! plain hot loop, so the event trace alone costs only the conversion log.

use std::cell::RefCell;
use std::fmt::Write as _;
use std::io::{self, Write};

use picsim_emulator::isa::{decode, Insn};
use picsim_emulator::pins::{Pin, PinEdge};
use picsim_emulator::trace::InsnTracer;
use picsim_emulator::{Mcu, Observer, Step, Warning};
use picsim_peripherals::{Chip, ChipStop, Event};

use crate::chip::McuChip;
use crate::output::Sink;

/// The format tag on the first line.
pub const FORMAT: &str = "# picsim-events v1";

/// The start of the header line naming the picsim that wrote a trace
/// (`# picsim=0.1.0-37f5b20`); `trace diff` and the golden traces ignore it.
pub const VERSION_LINE: &str = "# picsim=";

pub use picsim_emulator::image::fnv64;

/// One record of the chip side of the trace.
#[derive(Clone, Debug, PartialEq)]
pub enum ChipRecord {
    /// A completed A/D conversion.
    Adc {
        /// Channel.
        channel: u8,
        /// Input voltage.
        volts: f64,
        /// 10-bit result.
        result: u16,
    },
    /// A chip warning (text already formatted).
    Warn(String),
    /// A traced routine was entered (depth = stack depth after the call).
    Call(String, u8),
    /// A traced routine returned.
    Return(String),
}

/// One line of the trace for a warning: the cycle and the text.
///
/// Known warnings get a short form; any other (the emulator may add kinds)
/// is written from its `Debug` form as `kebab-name field=value ...`.
pub fn warning_line(w: &Warning) -> (u64, String) {
    if let Warning::StackOverflow { cycle, pc } = *w {
        return (cycle, format!("stack-overflow pc={pc:04X}"));
    }
    if let Warning::StackUnderflow { cycle, pc } = *w {
        return (cycle, format!("stack-underflow pc={pc:04X}"));
    }
    if let Warning::AdcAcquisition {
        cycle,
        channel,
        elapsed_cycles,
    } = *w
    {
        return (cycle, format!("tacq AN{channel} after={elapsed_cycles}cy"));
    }
    if let Warning::AdcTadTooShort { cycle, tad_ns } = *w {
        return (cycle, format!("tad-short {tad_ns}ns"));
    }
    if let Warning::WatchdogTimeout { cycle, asleep } = *w {
        let s = if asleep { " asleep" } else { "" };
        return (cycle, format!("wdt-timeout{s}"));
    }
    debug_line(&format!("{w:?}"))
}

/// `Name { cycle: 5, pc: 16 }` -> (5, "name pc=16").
fn debug_line(d: &str) -> (u64, String) {
    let (name, rest) = d.split_once(' ').unwrap_or((d, ""));
    let mut out = String::new();
    for (i, c) in name.chars().enumerate() {
        if c.is_ascii_uppercase() && i > 0 {
            out.push('-');
        }
        out.push(c.to_ascii_lowercase());
    }
    let mut cycle = 0;
    let fields = rest.trim_matches(|c| c == '{' || c == '}' || c == ' ');
    for f in fields.split(", ").filter(|f| !f.is_empty()) {
        let (k, v) = f.split_once(": ").unwrap_or((f, ""));
        if k == "cycle" {
            cycle = v.parse().unwrap_or(0);
        } else {
            let _ = write!(out, " {k}={v}");
        }
    }
    (cycle, out)
}

impl ChipRecord {
    fn text(&self, out: &mut String) {
        match self {
            ChipRecord::Adc {
                channel,
                volts,
                result,
            } => {
                let _ = write!(out, "adc AN{channel} v={volts:.3} r={result}");
            }
            ChipRecord::Warn(s) => {
                let _ = write!(out, "warn {s}");
            }
            ChipRecord::Call(n, d) => {
                let _ = write!(out, "call {n} depth={d}");
            }
            ChipRecord::Return(n) => {
                let _ = write!(out, "return {n}");
            }
        }
    }
}

/// A routine traced by `--trace-calls`.
#[derive(Clone, Debug)]
pub struct Routine {
    /// Name.
    pub name: String,
    /// Entry address.
    pub addr: u16,
}

/// Opcodes that return: RETURN, RETFIE, RETLW k.
fn is_return(op: u16) -> bool {
    matches!(decode(op), Insn::Return | Insn::Retfie | Insn::Retlw { .. })
}

/// CALL k.
fn is_call(op: u16) -> bool {
    matches!(decode(op), Insn::Call { .. })
}

/// The per-step observers of a traced run.
#[derive(Debug, Default)]
pub struct Probes {
    /// Instruction trace and its window.
    pub insn: Option<(InsnTracer<Sink>, u64, u64)>,
    /// Routines whose calls are logged, indexed by address.
    pub routines: Vec<Routine>,
    by_addr: Vec<Option<usize>>,
    open: Vec<(usize, u8)>,
    /// Sample GO/DONE and T0IF for the VCD.
    pub signals: bool,
    last_sig: u8,
    /// Chip records found by the observers.
    pub records: Vec<(u64, ChipRecord)>,
    /// Internal-signal changes: (cycle, bit 0 = GO/DONE, bit 1 = T0IF).
    pub sig_changes: Vec<(u64, u8)>,
    /// Registers sampled after every step for the VCD (data addresses).
    pub regs: Vec<u16>,
    last_regs: Vec<Option<u8>>,
    /// Their changes: (cycle, index in `regs`, value); the first sample of
    /// each is its value at the start.
    pub reg_changes: Vec<(u64, usize, u8)>,
}

impl Probes {
    /// Set the routines to log.
    pub fn set_routines(&mut self, routines: Vec<Routine>) {
        self.by_addr = vec![None; 0x2000];
        for (i, r) in routines.iter().enumerate() {
            self.by_addr[r.addr as usize & 0x1FFF] = Some(i);
        }
        self.routines = routines;
    }

    fn calls_on(&self) -> bool {
        !self.routines.is_empty()
    }

    /// Whether a run over `[from, to)` needs the per-step observer.
    fn needed(&self, from: u64, to: u64) -> bool {
        self.calls_on()
            || self.signals
            || !self.regs.is_empty()
            || self
                .insn
                .as_ref()
                .is_some_and(|(_, a, b)| from < *b && to >= *a)
    }
}

impl Observer for Probes {
    fn step(&mut self, mcu: &Mcu, step: Step) {
        if let Some((t, _, _)) = self.insn.as_mut() {
            t.step(mcu, step);
        }
        if self.calls_on() {
            if let Step::Insn { cycle, op, .. } = step {
                if is_return(op) {
                    let depth = mcu.stack_depth();
                    while let Some(&(i, d)) = self.open.last() {
                        if depth < d {
                            self.open.pop();
                            let n = self.routines[i].name.clone();
                            self.records.push((cycle, ChipRecord::Return(n)));
                        } else {
                            break;
                        }
                    }
                }
                // A CALL whose target is a traced routine's entry.
                if is_call(op) {
                    if let Some(Some(i)) = self.by_addr.get(mcu.pc() as usize & 0x1FFF) {
                        let d = mcu.stack_depth();
                        self.open.push((*i, d));
                        let n = self.routines[*i].name.clone();
                        self.records.push((cycle, ChipRecord::Call(n, d)));
                    }
                }
            }
        }
        if !self.regs.is_empty() {
            let c = match step {
                Step::Insn { cycle, .. }
                | Step::Interrupt { cycle, .. }
                | Step::Sleep { cycle, .. } => cycle,
            };
            self.last_regs.resize(self.regs.len(), None);
            for (k, &a) in self.regs.iter().enumerate() {
                let v = mcu.peek(a);
                if self.last_regs[k] != Some(v) {
                    self.last_regs[k] = Some(v);
                    self.reg_changes.push((c, k, v));
                }
            }
        }
        if self.signals {
            let go = (mcu.peek(0x1F) >> 2) & 1;
            let t0if = ((mcu.peek(0x0B) >> 2) & 1) << 1;
            let s = go | t0if;
            if s != self.last_sig {
                self.last_sig = s;
                let c = match step {
                    Step::Insn { cycle, .. }
                    | Step::Interrupt { cycle, .. }
                    | Step::Sleep { cycle, .. } => cycle,
                };
                self.sig_changes.push((c, s));
            }
        }
    }
}

/// The chip's records of a traced run, merged by cycle: its A/D
/// conversions, its warnings and what the observers found (taken out of
/// `probes`).
pub fn chip_records(chip: &TraceChip, probes: &mut Probes) -> Vec<(u64, ChipRecord)> {
    let warnings: Vec<(u64, ChipRecord)> = chip
        .mcu()
        .warnings()
        .iter()
        .map(|x| {
            let (c, t) = warning_line(x);
            (c, ChipRecord::Warn(t))
        })
        .collect();
    merge_records(vec![
        chip.adc.clone(),
        warnings,
        std::mem::take(&mut probes.records),
    ])
}

/// The chip of a traced maze run.
#[derive(Debug)]
pub struct TraceChip {
    /// The microcontroller (as the board's plain chip).
    pub inner: McuChip,
    /// Observers (behind a cell so the run's owner can take them back
    /// through `Simulation::chip()`).
    pub probes: RefCell<Probes>,
    /// Completed A/D conversions, as chip records.
    pub adc: Vec<(u64, ChipRecord)>,
    /// Every edge the board saw (for the VCD), when `keep_edges`.
    pub edges: Vec<PinEdge>,
    /// Keep a copy of the pin edges.
    pub keep_edges: bool,
    /// The conversion log is on.
    adc_log: bool,
}

impl TraceChip {
    /// Wrap `mcu`; `adc_log` turns on the conversion log.
    pub fn new(mut mcu: Mcu, adc_log: bool, probes: Probes) -> TraceChip {
        mcu.set_adc_log(adc_log);
        TraceChip {
            inner: McuChip::new(mcu),
            probes: RefCell::new(probes),
            adc: Vec::new(),
            edges: Vec::new(),
            keep_edges: false,
            adc_log,
        }
    }
}

impl TraceChip {
    /// The completed A/D conversions' results with their cycles.
    pub fn adc_results(&self) -> Vec<(u64, u16)> {
        self.adc
            .iter()
            .filter_map(|(c, r)| match r {
                ChipRecord::Adc { result, .. } => Some((*c, *result)),
                _ => None,
            })
            .collect()
    }
}

impl TraceChip {
    fn take_conversions(&mut self) {
        if !self.adc_log {
            return;
        }
        let mut conv = Vec::new();
        self.inner.0.take_adc_conversions(&mut conv);
        for c in conv {
            self.adc.push((
                c.cycle,
                ChipRecord::Adc {
                    channel: c.channel,
                    volts: c.volts,
                    result: c.result,
                },
            ));
        }
    }

    /// The microcontroller.
    pub fn mcu(&self) -> &Mcu {
        &self.inner.0
    }
}

impl Chip for TraceChip {
    fn cycle(&self) -> u64 {
        self.inner.cycle()
    }

    fn run_until(&mut self, cycle: u64) -> ChipStop {
        let probes = self.probes.get_mut();
        let mcu = &mut self.inner.0;
        if !probes.needed(mcu.cycle(), cycle) {
            let stop = self.inner.run_until(cycle);
            self.take_conversions();
            return stop;
        }
        let stop = mcu.run_until_with(cycle, probes);
        self.take_conversions();
        crate::chip::chip_stop(stop)
    }

    fn watch_pins(&mut self, pins: &[Pin]) {
        self.inner.watch_pins(pins);
    }

    fn unwatch_pins(&mut self, pins: &[Pin]) {
        self.inner.unwatch_pins(pins);
    }

    fn watch_pins_delayed(&mut self, pins: &[Pin], delay: u64) {
        self.inner.watch_pins_delayed(pins, delay);
    }

    fn take_edges(&mut self, out: &mut Vec<PinEdge>) {
        let n = out.len();
        self.inner.take_edges(out);
        if self.keep_edges {
            self.edges.extend_from_slice(&out[n..]);
        }
    }

    fn pin_driven(&self, pin: Pin) -> Option<bool> {
        self.inner.pin_driven(pin)
    }

    fn set_pin_level(&mut self, pin: Pin, level: Option<bool>) {
        self.inner.set_pin_level(pin, level);
    }

    fn set_pin_voltage(&mut self, pin: Pin, volts: f64) {
        self.inner.set_pin_voltage(pin, volts);
    }
    fn set_supply_voltage(&mut self, volts: f64) {
        self.inner.set_supply_voltage(volts);
    }

    fn schedule_pin_level(&mut self, pin: Pin, level: Option<bool>, at: u64) {
        self.inner.schedule_pin_level(pin, level, at);
    }

    fn pin_level(&self, pin: Pin) -> bool {
        self.inner.pin_level(pin)
    }
}

/// The header's values.
#[derive(Debug, Clone)]
pub struct Header {
    /// Firmware name (file name or `built-in`).
    pub firmware: String,
    /// [`Image::fingerprint`](picsim_emulator::image::Image::fingerprint).
    pub firmware_hash: u64,
    /// Words used.
    pub words: usize,
    /// Maze name and the hash of its text.
    pub maze: String,
    /// Board (`default` or file name with hash).
    pub board: String,
    /// Seed.
    pub seed: u64,
    /// Fosc in Hz.
    pub clock_hz: u64,
}

/// Write the whole trace: header, then the world's events and the chip's
/// records merged by cycle (world first on a tie; each list is in cycle
/// order already).
pub fn write_trace<W: Write>(
    out: &mut W,
    h: &Header,
    events: &[Event],
    chip: &[(u64, ChipRecord)],
) -> io::Result<()> {
    writeln!(out, "{FORMAT}")?;
    writeln!(out, "{VERSION_LINE}{}", crate::VERSION)?;
    writeln!(
        out,
        "# firmware: {} fnv64={:016X} words={}",
        h.firmware, h.firmware_hash, h.words
    )?;
    writeln!(out, "# maze: {}", h.maze)?;
    writeln!(out, "# board: {}", h.board)?;
    writeln!(out, "# seed: {}", h.seed)?;
    writeln!(out, "# clock: {} Hz", h.clock_hz)?;
    writeln!(out, "# cycles: hexadecimal, 10 digits")?;
    writeln!(out, "# columns: CYCLE KIND FIELDS...")?;
    let mut line = String::with_capacity(128);
    let (mut i, mut j) = (0, 0);
    while i < events.len() || j < chip.len() {
        line.clear();
        let world = match (events.get(i), chip.get(j)) {
            (Some(e), Some((c, _))) => e.cycle <= *c,
            (Some(_), None) => true,
            _ => false,
        };
        if world {
            let _ = write!(line, "{}", events[i]);
            i += 1;
        } else {
            let (c, r) = &chip[j];
            let _ = write!(line, "{c:010x} ");
            r.text(&mut line);
            j += 1;
        }
        line.push('\n');
        out.write_all(line.as_bytes())?;
    }
    Ok(())
}

/// Merge several cycle-ordered record lists into one (stable: earlier
/// lists first on a tie).
pub fn merge_records(lists: Vec<Vec<(u64, ChipRecord)>>) -> Vec<(u64, ChipRecord)> {
    let mut all: Vec<(usize, u64, ChipRecord)> = Vec::new();
    for (k, l) in lists.into_iter().enumerate() {
        all.extend(l.into_iter().map(|(c, r)| (k, c, r)));
    }
    all.sort_by_key(|&(k, c, _)| (c, k));
    all.into_iter().map(|(_, c, r)| (c, r)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warnings_have_one_line_each() {
        let w = Warning::StackOverflow {
            cycle: 7,
            pc: 0x123,
        };
        assert_eq!(warning_line(&w), (7, "stack-overflow pc=0123".into()));
        assert_eq!(
            debug_line("PortReadModifyWrite { cycle: 5, pc: 16, port: 1, pins: 4 }"),
            (5, "port-read-modify-write pc=16 port=1 pins=4".into())
        );
    }

    #[test]
    fn records_merge_stably_by_cycle() {
        let m = merge_records(vec![
            vec![(5, ChipRecord::Warn("a".into()))],
            vec![
                (1, ChipRecord::Warn("b".into())),
                (5, ChipRecord::Warn("c".into())),
            ],
        ]);
        let order: Vec<String> = m
            .iter()
            .map(|(_, r)| {
                let mut s = String::new();
                r.text(&mut s);
                s
            })
            .collect();
        assert_eq!(order, ["warn b", "warn a", "warn c"]);
    }
}
