//! The PIC16F877A as a whole: the core (W, STATUS, PC, stack), the data
//! memory map, the on-chip peripherals and the scheduler that ties them to
//! instruction cycles.
//!
//! This file holds the [`Mcu`] struct, its options, reset and the public
//! accessors; the rest is in files named after what they do:
//!
//! | file | contents |
//! |---|---|
//! | `memory.rs` | slot maps, `peek`/`poke`/`read`/`write`, the SFR path, INDF |
//! | `schedule.rs` | `run_until`, the slow path, peripheral events |
//! | `interrupts.rs` | the interrupt line, SLEEP and wake-up, RETFIE check |
//! | `stack.rs` | the 8-level return stack |
//! | `slot.rs` | `Slot`, the storage index that is in range by construction |
//! | `pin_watch.rs` | pin edges for the board, and the stops they cause |
//!
//! The instructions themselves run in `exec.rs` (the hot loop) on the
//! predecoded program of `ops.rs`.
//!
//! # Time
//! [`Mcu::cycle`] counts instruction cycles (Tcy = 4 Tosc) since power-on.
//! An instruction that starts at cycle `c` does all its data-memory reads and
//! writes "at" `c`: a value a peripheral makes visible at cycle `t` is seen by
//! an instruction starting at `t` or later. A 2-cycle instruction occupies
//! `c` and `c + 1`.
//!
//! # Stopping
//! [`Mcu::run_until`] runs whole instructions until the cycle counter reaches
//! the limit (a 2-cycle instruction that straddles it is completed), and
//! returns a [`StopReason`]. It also returns early when a watched pin changes
//! level, at a breakpoint, or when the chip sleeps with nothing that could
//! wake it.
//!
//! Reads vs peeks are described in `memory.rs`, interrupt timing in
//! `interrupts.rs`.

mod interrupts;
mod memory;
mod pin_watch;
mod schedule;
mod slot;
mod stack;

#[cfg(test)]
pub(crate) use memory::slot_maps;
pub(crate) use memory::slot_maps_for;
pub(crate) use slot::{Slot, SLOTS};

use crate::config::Config;
use crate::image::{Image, EEPROM_BYTES, PROGRAM_WORDS};
use crate::ops::{predecode_all, Maps, Op};
use crate::periph::{Peripherals, EVENT_COUNT};
use crate::pins::PinEdge;
use crate::profile::Profile;
use crate::sfr::{addr, Location, SFRS};

pub use crate::periph::usart::UsartTxByte;

/// Bit 15 of a map slot: the address needs the SFR path.
pub(crate) const SPECIAL: u16 = 0x8000;
/// Slot of unimplemented addresses (reads 0, writes ignored).
const UNIMPLEMENTED: u16 = SPECIAL | 0x1FF;

/// STATUS bits.
pub mod status {
    #![allow(missing_docs)]
    pub const C: u8 = 0x01;
    pub const DC: u8 = 0x02;
    pub const Z: u8 = 0x04;
    pub const PD: u8 = 0x08;
    pub const TO: u8 = 0x10;
    pub const RP0: u8 = 0x20;
    pub const RP1: u8 = 0x40;
    pub const IRP: u8 = 0x80;
}

/// INTCON bits.
pub mod intcon {
    #![allow(missing_docs)]
    pub const RBIF: u8 = 0x01;
    pub const INTF: u8 = 0x02;
    pub const T0IF: u8 = 0x04;
    pub const RBIE: u8 = 0x08;
    pub const INTE: u8 = 0x10;
    pub const T0IE: u8 = 0x20;
    pub const PEIE: u8 = 0x40;
    pub const GIE: u8 = 0x80;
}

/// Why [`Mcu::run_until`] returned.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// The cycle limit was reached.
    CycleLimit,
    /// A watched pin changed level; the edges are in [`Mcu::take_edges`].
    PinChange,
    /// The PC reached the breakpoint address (before executing it).
    Breakpoint(u16),
    /// SLEEP with no enabled wake-up source (no WDT, no interrupt that can
    /// fire while asleep, no external input): the chip would sleep forever.
    SleepForever,
    /// An instruction accessed a watched address (`Mcu::set_watches`); the
    /// hit is in [`Mcu::take_watch_hit`]. The instruction has completed
    /// (and an interrupt acknowledge due right after it).
    Watchpoint,
}

impl std::fmt::Display for StopReason {
    /// A short description: `cycle limit`, `pin change`, `breakpoint 0045`,
    /// `asleep with no wake-up source`.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            StopReason::CycleLimit => f.write_str("cycle limit"),
            StopReason::PinChange => f.write_str("pin change"),
            StopReason::Breakpoint(pc) => write!(f, "breakpoint {pc:04X}"),
            StopReason::SleepForever => f.write_str("asleep with no wake-up source"),
            StopReason::Watchpoint => f.write_str("watchpoint"),
        }
    }
}

/// The kind of reset.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ResetKind {
    /// Power-on reset: every register takes its POR value.
    PowerOn,
    /// MCLR pin reset during normal operation.
    Mclr,
    /// MCLR reset while in SLEEP.
    MclrSleep,
    /// Watchdog time-out during normal operation (TO = 0).
    Watchdog,
    /// Brown-out reset (VDD below VBOR with BOREN, `periph/power.rs`):
    /// registers take their POR values, PCON.BOR = 0, PCON.POR kept.
    BrownOut,
}

/// Something the chip did that firmware authors want to know about. None of
/// these is an error: the chip does exactly this on silicon.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Warning {
    /// A 9th push overwrote the oldest return address (DS39582 §2.4).
    StackOverflow { cycle: u64, pc: u16 },
    /// A return with an empty stack (the circular stack yields a stale entry).
    StackUnderflow { cycle: u64, pc: u16 },
    /// An A/D conversion started less than the acquisition time after the
    /// channel was selected or the module turned on.
    AdcAcquisition {
        cycle: u64,
        channel: u8,
        elapsed_cycles: u64,
    },
    /// An A/D conversion ran with TAD below the 1.6 µs minimum.
    AdcTadTooShort { cycle: u64, tad_ns: u32 },
    /// A watchdog time-out reset the chip (or woke it from SLEEP).
    WatchdogTimeout { cycle: u64, asleep: bool },
    /// Firmware hazard: a read-modify-write instruction on a port wrote
    /// back pin levels that differ from the output latch on output pins it
    /// did not mean to change (`pins`: the bits whose latch flipped), e.g.
    /// BSF on PORTA with an output configured analog (reads 0), or a loaded
    /// output pin (DS39582 §4, the read-modify-write note).
    PortReadModifyWrite {
        cycle: u64,
        pc: u16,
        port: u8,
        pins: u8,
    },
    /// Firmware hazard: the interrupt handler returned (RETFIE) with W,
    /// STATUS (C, DC, Z, RP1:RP0, IRP) or PCLATH different from their values
    /// when the interrupt was taken (DS39582 §14.12, context saving).
    IsrContextChanged {
        cycle: u64,
        w: bool,
        status: bool,
        pclath: bool,
    },
}

/// Options for building an [`Mcu`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct McuOptions {
    /// Oscillator frequency Fosc in Hz (default 20 MHz).
    pub clock_hz: u32,
    /// Supply voltage VDD in volts (default 5.0).
    pub vdd: f64,
    /// The family member (default PIC16F877A): memory sizes and pins
    /// (`part.rs`).
    pub part: crate::part::Part,
    /// Count from the rise of VDD: hold the chip in reset for the power-up
    /// timer (PWRTEN) and the oscillator start-up timer (XT/HS/LP) before
    /// the first instruction, and apply BOR to the initial VDD
    /// (`periph/power.rs`). Default false: cycle 0 is the first
    /// instruction, as in every earlier run and golden trace.
    pub power_up_timers: bool,
}

impl Default for McuOptions {
    fn default() -> Self {
        McuOptions {
            clock_hz: 20_000_000,
            vdd: 5.0,
            part: crate::part::Part::Pic16f877a,
            power_up_timers: false,
        }
    }
}

/// A record for an [`Observer`]: what happened during one step of the core.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Step {
    /// An instruction at `pc` with opcode `op` executed starting at `cycle`.
    Insn { cycle: u64, pc: u16, op: u16 },
    /// An interrupt was acknowledged at `cycle`; `ret` is the pushed address.
    Interrupt { cycle: u64, ret: u16 },
    /// One cycle spent asleep at `cycle` (PC stays at `pc`).
    Sleep { cycle: u64, pc: u16 },
}

/// Sees every step of the core, after it completed. Used by the instruction
/// tracer and by budget measurements; the default run uses [`NoObserver`],
/// which compiles to nothing.
pub trait Observer {
    /// False for observers that ignore every step (lets the core skip the
    /// bookkeeping that only observers need).
    const ACTIVE: bool = true;
    /// Called after each step with the chip in its post-step state: events
    /// that fell inside the step (e.g. a conversion that completed during the
    /// second cycle of a GOTO) are already applied.
    fn step(&mut self, mcu: &Mcu, step: Step);
}

/// An observer that does nothing.
#[derive(Clone, Copy, Debug, Default)]
pub struct NoObserver;

impl Observer for NoObserver {
    const ACTIVE: bool = false;
    #[inline(always)]
    fn step(&mut self, _: &Mcu, _: Step) {}
}

/// The microcontroller.
#[derive(Clone, Debug)]
pub struct Mcu {
    // ---- hot state, used by every instruction ----
    pub(crate) cycle: u64,
    pub(crate) next_event: u64,
    pub(crate) pc: u16,
    pub(crate) w: u8,
    pub(crate) break_pc: u16,
    /// The program predecoded for the hot loop, one copy per RP1:RP0 bank:
    /// `ops[ops::index(bank, pc)]` (`ops.rs`). Taken out of the struct while the
    /// hot loop runs (see `exec.rs`).
    pub(crate) ops: Box<[Op]>,
    /// Data address → slot for reads ([`slot_maps`]).
    pub(crate) rmap: [u16; 512],
    /// Data address → slot for writes ([`slot_maps`]).
    pub(crate) wmap: [u16; 512],
    /// Data storage, one byte per slot (`slot.rs`).
    pub(crate) regs: [u8; SLOTS],
    // ---- the rest ----
    /// Program memory (shared by the chip's copies until flash
    /// self-programming writes it).
    pub(crate) words: std::sync::Arc<Vec<u16>>,
    pub(crate) stack: [u16; 8],
    pub(crate) sp: u8,
    pub(crate) depth: u8,
    pub(crate) limit: u64,
    pub(crate) deadlines: [u64; EVENT_COUNT],
    /// Bit `i` set when `deadlines[i]` may be scheduled (clear: it is
    /// `u64::MAX`), so the slow path scans only the armed events.
    pub(crate) armed: u32,
    /// Counts the changes of `deadlines` by [`Mcu::schedule`],
    /// [`Mcu::cancel`] and resets (wrapping): `service_due_events` knows
    /// from it whether an event's handler changed the schedule.
    pub(crate) sched_gen: u32,
    /// Earliest instruction boundary at which a pending interrupt is taken.
    pub(crate) irq_at: u64,
    pub(crate) asleep: bool,
    /// A watched pin changed during the current instruction.
    pub(crate) pin_stop: bool,
    pub(crate) config: Config,
    pub(crate) options: McuOptions,
    pub(crate) eeprom: [u8; EEPROM_BYTES],
    pub(crate) p: Peripherals,
    /// SFR bits to set at a later cycle: (cycle, register, mask)
    /// (`Mcu::set_bits_at`).
    pub(crate) deferred: Vec<(u64, u16, u8)>,
    pub(crate) edges: Vec<PinEdge>,
    pub(crate) watch_mask: u64,
    /// Pins watched with a delay (`watch_pins_delayed`), and the delay.
    pub(crate) lazy_mask: u64,
    pub(crate) lazy_delay: [u64; 40],
    /// When a delayed watch stops the chip (`u64::MAX`: none pending).
    pub(crate) lazy_stop: u64,
    /// Warnings, bounded and kept across resets (`log.rs`).
    pub(crate) warnings: crate::log::Log<Warning>,
    /// Every byte the USART transmitted (`log.rs`).
    pub(crate) usart_tx: crate::log::Log<UsartTxByte>,
    /// Completed A/D conversions, when logging is on
    /// ([`Mcu::set_adc_log`]; `log.rs`).
    pub(crate) adc_log: Option<crate::log::Log<crate::periph::adc::AdcConversion>>,
    pub(crate) stack_overflows: u64,
    /// The board can still change input pins (so SLEEP may end by a pin).
    pub(crate) external_inputs: bool,
    /// W, STATUS and PCLATH when the running interrupt was taken.
    pub(crate) isr_entry: Option<(u8, u8, u8)>,
    /// The debugger's marks (`debug.rs`).
    pub(crate) marks: crate::debug::Marks,
    /// Coverage and profile counters, kept by the hot loop when attached
    /// (`profile.rs`).
    pub(crate) prof: Option<Box<Profile>>,
    /// The translated blocks (`jit/`), made while the hot loop runs.
    pub(crate) jit: crate::jit::Cache,
}

impl Mcu {
    /// A chip programmed with `image`, after a power-on reset.
    pub fn new(image: &Image, options: McuOptions) -> Mcu {
        let (rmap, wmap) = slot_maps_for(options.part);
        // A 4K part's flash appears in both halves of the 13-bit PC's range
        // (wrap-around, part.rs).
        let pmask = options.part.program_mask() as usize;
        let words: Vec<u16> = (0..PROGRAM_WORDS)
            .map(|a| image.word(a & pmask) & 0x3FFF)
            .collect();
        let maps = Maps {
            read: &rmap,
            write: &wmap,
        };
        let ops = predecode_all(&words, &maps);
        let words = std::sync::Arc::new(words);
        let mut eeprom = [0xFFu8; EEPROM_BYTES];
        for (e, v) in eeprom.iter_mut().zip(&image.eeprom) {
            if let Some(v) = v {
                *e = *v;
            }
        }
        let mut mcu = Mcu {
            cycle: 0,
            next_event: 0,
            pc: 0,
            w: 0,
            break_pc: u16::MAX,
            ops,
            rmap,
            wmap,
            regs: [0; SLOTS],
            words,
            stack: [0; 8],
            sp: 0,
            depth: 0,
            limit: 0,
            deadlines: [u64::MAX; EVENT_COUNT],
            armed: 0,
            sched_gen: 0,
            irq_at: u64::MAX,
            asleep: false,
            pin_stop: false,
            config: Config::decode(image.config_word()),
            options,
            eeprom,
            p: Peripherals::default(),
            deferred: Vec::new(),
            edges: Vec::new(),
            watch_mask: 0,
            lazy_mask: 0,
            lazy_delay: [0; 40],
            lazy_stop: u64::MAX,
            warnings: crate::log::Log::new(crate::log::WARNINGS_CAPACITY),
            usart_tx: crate::log::Log::new(crate::log::USART_TX_CAPACITY),
            adc_log: None,
            stack_overflows: 0,
            external_inputs: false,
            isr_entry: None,
            marks: crate::debug::Marks::default(),
            prof: None,
            jit: crate::jit::Cache::default(),
        };
        mcu.reset(ResetKind::PowerOn);
        if options.power_up_timers {
            mcu.power_on_timers();
        }
        mcu
    }

    /// Run instructions with `engine` from now on (see [`crate::Engine`];
    /// the results are the same, only the speed differs).
    pub fn set_engine(&mut self, engine: crate::Engine) {
        self.jit.engine = engine;
        self.jit.clear();
    }

    /// With the translator: how many times an instruction must start
    /// before a block is compiled from it (default 10,000, at least 1; a low
    /// value makes tests and experiments translate short runs). Drops the
    /// blocks made so far.
    pub fn set_translation_threshold(&mut self, starts: u16) {
        self.jit.hot = starts.max(1);
        self.jit.clear();
    }

    /// How many translated blocks the chip holds now (a diagnostic: 0 with
    /// the interpreter, and after any change of the program).
    pub fn translated_blocks(&self) -> usize {
        self.jit.blocks.as_ref().map_or(0, |b| b.len())
    }

    /// The engine this chip runs with.
    pub fn engine(&self) -> crate::Engine {
        self.jit.engine
    }

    /// Apply a reset. Registers take the value of the datasheet's POR or
    /// MCLR/WDT column (Table 2-1); STATUS.TO/PD and PCON record the cause
    /// (Table 14-6). The cycle counter keeps running.
    pub fn reset(&mut self, kind: ResetKind) {
        self.periph_sync_regs();
        let old_status = self.regs[addr::STATUS as usize];
        let old_pcon = self.regs[addr::PCON as usize];
        for s in SFRS {
            let a = s.addrs[0] as usize;
            self.regs[a] = match kind {
                ResetKind::PowerOn | ResetKind::BrownOut => s.por,
                _ => (self.regs[a] & s.keep) | (s.mclr & !s.keep),
            } & s.implemented;
        }
        let (to, pd) = match kind {
            ResetKind::PowerOn | ResetKind::BrownOut => (true, true),
            ResetKind::Mclr => (old_status & status::TO != 0, old_status & status::PD != 0),
            ResetKind::MclrSleep => (true, false),
            ResetKind::Watchdog => (false, true),
        };
        let st = &mut self.regs[addr::STATUS as usize];
        *st &= !(status::TO | status::PD);
        *st |= if to { status::TO } else { 0 } | if pd { status::PD } else { 0 };
        if kind == ResetKind::BrownOut {
            // Table 14-6: BOR = 0, POR unchanged.
            self.regs[addr::PCON as usize] = old_pcon & 0x02;
        }
        if kind == ResetKind::PowerOn {
            self.regs[addr::PCON as usize] = 0x00;
            self.w = 0;
            for a in 0..512u16 {
                if let Location::Gpr(c) = self.options.part.locate(a) {
                    self.regs[c as usize] = 0;
                }
            }
        }
        self.pc = 0;
        self.sp = 0;
        self.depth = 0;
        self.asleep = false;
        self.irq_at = u64::MAX;
        self.deadlines = [u64::MAX; EVENT_COUNT];
        self.armed = 0;
        self.sched_gen = self.sched_gen.wrapping_add(1);
        self.periph_reset(kind);
        self.next_event = self.cycle;
        if let Some(p) = self.prof.as_deref_mut() {
            p.reset();
        }
    }

    // ------------------------------------------------------------------
    // Public state access
    // ------------------------------------------------------------------

    /// Instruction cycles since power-on.
    pub fn cycle(&self) -> u64 {
        self.cycle
    }
    /// The program counter (13 bits): the address of the next instruction.
    pub fn pc(&self) -> u16 {
        self.pc
    }
    /// The working register.
    pub fn w(&self) -> u8 {
        self.w
    }
    /// Set W (a debugger/test operation, no side effects).
    pub fn set_w(&mut self, w: u8) {
        self.w = w;
    }
    /// Set the PC (a debugger/test operation).
    pub fn set_pc(&mut self, pc: u16) {
        self.pc = pc & 0x1FFF;
    }
    /// STATUS.
    pub fn status(&self) -> u8 {
        self.regs[addr::STATUS as usize]
    }
    /// Valid return addresses on the stack (0..=8).
    pub fn stack_depth(&self) -> u8 {
        self.depth
    }
    /// The hardware stack pointer (0..=7): the slot the next push writes.
    pub fn stack_pointer(&self) -> u8 {
        self.sp
    }
    /// The stack's eight slots, in slot order.
    pub fn stack_slots(&self) -> [u16; 8] {
        self.stack
    }
    /// True while in SLEEP.
    pub fn is_asleep(&self) -> bool {
        self.asleep
    }
    /// The decoded configuration word.
    pub fn config(&self) -> Config {
        self.config
    }
    /// The options the chip was built with.
    pub fn options(&self) -> McuOptions {
        self.options
    }
    /// The program word at `addr` (13-bit address).
    pub fn program_word(&self, addr: u16) -> u16 {
        self.words[(addr & 0x1FFF) as usize]
    }
    /// Data EEPROM contents.
    pub fn eeprom(&self) -> &[u8; EEPROM_BYTES] {
        &self.eeprom
    }
    /// Warnings so far, in cycle order: the first
    /// [`crate::log::WARNINGS_CAPACITY`]; resets keep them.
    pub fn warnings(&self) -> &[Warning] {
        self.warnings.entries()
    }
    /// Warnings that did not fit in [`Mcu::warnings`].
    pub fn warnings_dropped(&self) -> u64 {
        self.warnings.dropped()
    }
    /// Number of pushes that overwrote a return address (9th nested CALL...).
    pub fn stack_overflows(&self) -> u64 {
        self.stack_overflows
    }
    /// Attach fresh coverage and profile counters (`profile.rs`): from now
    /// on every instruction is counted, in the reset root's context.
    pub fn enable_profile(&mut self) {
        self.prof = Some(Box::new(Profile::new(&self.words)));
    }
    /// The counters, when attached.
    pub fn profile(&self) -> Option<&Profile> {
        self.prof.as_deref()
    }
    /// The counters, to add spans before a run.
    pub fn profile_mut(&mut self) -> Option<&mut Profile> {
        self.prof.as_deref_mut()
    }
    /// Detach the counters.
    pub fn take_profile(&mut self) -> Option<Profile> {
        self.prof.take().map(|b| *b)
    }
    /// Stop before executing the instruction at `pc` (`None` clears it).
    pub fn set_breakpoint(&mut self, pc: Option<u16>) {
        self.break_pc = pc.map(|p| p & 0x1FFF).unwrap_or(u16::MAX);
    }
    /// Converts instruction cycles to seconds at the configured clock.
    pub fn cycles_to_seconds(&self, cycles: u64) -> f64 {
        cycles as f64 * 4.0 / self.options.clock_hz as f64
    }
    /// Instruction cycles per second (Fosc / 4).
    pub fn cycles_per_second(&self) -> u64 {
        self.options.clock_hz as u64 / 4
    }

    /// The family member this chip is.
    pub fn part(&self) -> crate::part::Part {
        self.options.part
    }

    /// CLRWDT: clears the WDT and its postscaler; TO = PD = 1.
    pub(crate) fn clrwdt(&mut self) {
        self.wdt_clear();
        self.regs[addr::STATUS as usize] |= status::TO | status::PD;
    }

    /// The 13-bit PC after a write of `v` to PCL: PCLATH<4:0>:v, and one
    /// extra cycle (the prefetched instruction is discarded), added to the
    /// cycle counter at once.
    pub(crate) fn pcl_write(&mut self, v: u8) {
        self.pc = (((self.regs[addr::PCLATH as usize] as u16) & 0x1F) << 8) | v as u16;
        self.cycle += 1;
    }

    /// Push a warning.
    pub(crate) fn warn(&mut self, w: Warning) {
        self.warnings.push(w);
    }

    /// Push the warning `w` makes, made only when the log has room (a
    /// full log just counts it: a warning every A/D conversion costs a
    /// count).
    #[inline(always)]
    pub(crate) fn warn_with(&mut self, w: impl FnOnce() -> Warning) {
        self.warnings.push_with(w);
    }
}
