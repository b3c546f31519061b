//! Record-by-record comparison of picsim's trace with gpsim's, and the
//! classification of every disagreement by a named class tied to an entry
//! of DIVERGENCES.md.
//!
//! The walk pairs picsim's records with gpsim's and keeps a cycle offset
//! `d` (gpsim's cycle minus picsim's): a pair agrees when kind, PC, opcode,
//! W, STATUS, FSR and PCLATH are equal and gpsim's cycle is picsim's + `d`.
//! At a disagreement the classes below are tried in order. A class either
//! *resumes* the walk (the difference is a known one-off: gpsim's one-cycle
//! interrupt acknowledge, its early wake-up; the offset, and for the wake-up
//! the pairing, change, and everything after must agree again) or *ends* it
//! (gpsim's run is no longer the datasheet's from there on). A disagreement
//! no class explains is [`Class::Unclassified`]: a picsim bug or a gpsim
//! defect not yet listed. When both traces are walked to the end the final
//! dumps are compared too (`V CYCLES` with the offset).
//!
//! The classes look at picsim's state around the records (INTCON, PIR1,
//! PIE1, OPTION_REG, TMR0 after every step: [`Snap`]), never at gpsim's: the
//! condition of each class is a datasheet fact about the program at that
//! point, and the records must differ exactly the way the DIVERGENCES.md
//! entry says gpsim differs.

use std::fmt;

use picsim_emulator::isa::{decode, Dest, Insn};
use picsim_emulator::trace::{Record, RecordKind, Trace};

use super::gen::{Program, CONFIG_HS};
use super::runner::{PicsimRun, Snap};

/// A named kind of disagreement (DIVERGENCES.md, "Found by the second
/// differential").
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// DIVERGENCES.md #3: gpsim's interrupt acknowledge takes one cycle,
    /// picsim's two (DS39582 §14.11); the records after it agree with gpsim
    /// one cycle earlier. Resumes.
    AckLatency,
    /// DIVERGENCES.md #3: the interrupt became pending in the first cycle of
    /// a 2-cycle instruction; gpsim drops that instruction's second cycle,
    /// so its acknowledge comes a cycle early (and its handler a cycle
    /// early too, or in the same cycle as picsim's when picsim's
    /// acknowledge takes 1 cycle and gpsim's 2). Resumes.
    AckDropsCycle,
    /// DIVERGENCES.md #3: an instruction enabled an interrupt whose flag
    /// was already set (GIE, T0IE, PEIE or the flag written); gpsim
    /// acknowledges right after it, picsim after the next instruction (the
    /// write lands in Q4, the request is sampled in the next Q1; DS39582
    /// Figure 14-11). Ends.
    AckAfterEnable,
    /// DIVERGENCES.md #4: a flag-setting instruction with STATUS as its
    /// destination (CLRF, COMF, ADDWF, ... STATUS,f, directly or through
    /// INDF): gpsim writes C and DC from the result. Resumes with C and DC
    /// left out of the comparison while they differ; an instruction that
    /// reads them then (RLF, RRF, a STATUS read, a skip on C or DC, the
    /// handler's context save) ends the walk with this class.
    StatusDest,
    /// DIVERGENCES.md #11: TMR0 read within 8 cycles after OPTION_REG moved
    /// the prescaler from Timer0 to the WDT. Ends.
    PsaSwitch,
    /// DIVERGENCES.md #17: after an OPTION_REG write that changes T0SE, PSA
    /// or PS, gpsim's TMR0 reads return the value at that write until TMR0
    /// overflows (its count goes on); a TMR0 read differs. Ends.
    OptionStopsTmr0,
    /// DIVERGENCES.md #13: SLEEP with an interrupt condition already set
    /// (flag and enable, GIE clear) is a NOP (DS39582 §14.14.2); gpsim
    /// sleeps. Ends.
    SleepPending,
    /// DIVERGENCES.md #15: gpsim sets T0IF at the end of the cycle in which
    /// TMR0 overflows: an instruction of that cycle reading INTCON sees it
    /// clear, one clearing T0IF does not clear it, one writing TMR0
    /// cancels it. Ends.
    T0ifLate,
    /// DIVERGENCES.md #16: woken from SLEEP by an interrupt flag, gpsim runs
    /// the next instruction in the flag's cycle, picsim one cycle later.
    /// Resumes (picsim has one more `Z` record).
    WakeEarly,
    /// DIVERGENCES.md #20: SLEEP with the prescaler assigned to Timer0:
    /// gpsim clears the prescaler (as if it were the WDT's), picsim keeps
    /// its count; TMR0 (or T0IF, a TMR0 interrupt) then differs until TMR0
    /// is written. Ends.
    SleepClearsPrescaler,
    /// DIVERGENCES.md #19: woken from SLEEP by the WDT, gpsim runs the next
    /// instruction one cycle after the time-out (it shows TO = 0 a cycle
    /// asleep first), picsim in the time-out cycle. Resumes (gpsim has one
    /// more `Z` record).
    WdtWake,
    /// DIVERGENCES.md #18 (not gpsim's error: a suspected picsim defect,
    /// reported): after a wake-up from SLEEP, picsim's TMR0 does not count
    /// the first instruction cycle, gpsim's does; a Timer0 observable (TMR0
    /// or T0IF read, a TMR0 interrupt, the dump) differs by the missing
    /// tick until TMR0 is written. Ends.
    Tmr0AfterWake,
    /// emulator/src/periph/DIVERGENCES.md, oscillator start-up timer: after
    /// a wake-up in HS mode picsim waits 1024 Tosc, gpsim does not. Ends.
    OscStartup,
    /// DIVERGENCES.md #8: PCL in the final dump (gpsim shows PC + 1).
    DumpPcl,
    /// Not the chip (DIVERGENCES.md, second differential: the harness):
    /// both reach `done` with an interrupt due at that boundary; gpsim-trace
    /// stops there, picsim acknowledges first (its breakpoint is checked
    /// before the next fetch, after the acknowledge). Ends, no dump.
    StopAtAcknowledge,
    /// No class explains it.
    Unclassified,
}

impl Class {
    /// All classes, in report order.
    pub const ALL: [Class; 16] = [
        Class::AckLatency,
        Class::AckDropsCycle,
        Class::AckAfterEnable,
        Class::StatusDest,
        Class::PsaSwitch,
        Class::OptionStopsTmr0,
        Class::SleepPending,
        Class::T0ifLate,
        Class::WakeEarly,
        Class::WdtWake,
        Class::SleepClearsPrescaler,
        Class::Tmr0AfterWake,
        Class::OscStartup,
        Class::DumpPcl,
        Class::StopAtAcknowledge,
        Class::Unclassified,
    ];

    /// The class's name with its DIVERGENCES.md entry.
    pub fn name(self) -> &'static str {
        match self {
            Class::AckLatency => "interrupt acknowledge 1 cycle in gpsim (#3)",
            Class::AckDropsCycle => "2-cycle insn cut short by an interrupt (#3)",
            Class::AckAfterEnable => "acknowledge right after the enabling insn (#3)",
            Class::StatusDest => "STATUS as destination, C/DC written (#4)",
            Class::PsaSwitch => "prescaler moved to the WDT (#11)",
            Class::OptionStopsTmr0 => "TMR0 stopped by an OPTION_REG write (#17)",
            Class::SleepPending => "SLEEP with an interrupt pending (#13)",
            Class::T0ifLate => "T0IF a cycle late in gpsim (#15)",
            Class::WakeEarly => "wake-up in the flag's cycle in gpsim (#16)",
            Class::WdtWake => "WDT wake-up a cycle later in gpsim (#19)",
            Class::SleepClearsPrescaler => "SLEEP clears Timer0's prescaler in gpsim (#20)",
            Class::Tmr0AfterWake => "TMR0 a tick behind after a wake-up (#18, picsim?)",
            Class::OscStartup => "no oscillator start-up timer (periph OST)",
            Class::DumpPcl => "PCL in the final dump (#8)",
            Class::StopAtAcknowledge => "stop at done with an interrupt due (harness)",
            Class::Unclassified => "UNCLASSIFIED",
        }
    }

    /// Whether the walk goes on after a disagreement of this class.
    pub fn resumes(self) -> bool {
        matches!(
            self,
            Class::AckLatency
                | Class::AckDropsCycle
                | Class::StatusDest
                | Class::WakeEarly
                | Class::WdtWake
                | Class::DumpPcl
        )
    }
}

/// One disagreement.
#[derive(Clone, Debug)]
pub struct Disagreement {
    /// picsim's record index (0-based), or the number of records for the
    /// dump.
    pub index: usize,
    pub class: Class,
    /// The records around it, both traces.
    pub detail: String,
}

impl fmt::Display for Disagreement {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "record #{}: {}\n{}",
            self.index,
            self.class.name(),
            self.detail
        )
    }
}

/// The comparison of one program.
#[derive(Clone, Debug, Default)]
pub struct Outcome {
    /// Record pairs that agreed (with the offset).
    pub records_equal: usize,
    /// Dump entries compared equal.
    pub dump_equal: usize,
    /// Every disagreement, in order; the walk ended at the last one unless
    /// its class resumes.
    pub disagreements: Vec<Disagreement>,
    /// Whether both traces were walked to the end.
    pub complete: bool,
    /// Interrupt acknowledges both traces agreed on.
    pub interrupts: usize,
    /// SLEEP cycles (`Z` records) both traces agreed on.
    pub sleep_cycles: usize,
}

impl Outcome {
    /// No disagreement is unclassified.
    pub fn explained(&self) -> bool {
        self.disagreements
            .iter()
            .all(|d| d.class != Class::Unclassified)
    }

    /// The class that ended the record walk before the end of the traces,
    /// if one did.
    pub fn ended_by(&self) -> Option<Class> {
        if self.complete {
            return None;
        }
        self.disagreements.last().map(|d| d.class)
    }
}

/// What a class does with the walk.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Then {
    /// Skip `a` of picsim's and `b` of gpsim's records, new offset `d`.
    Resume {
        a: usize,
        b: usize,
        d: i64,
    },
    End,
}

/// The walk's position at a disagreement.
struct At<'a> {
    p: &'a Program,
    ours: &'a [Record],
    theirs: &'a [Record],
    snaps: &'a [Snap],
    /// picsim's and gpsim's record index.
    ia: usize,
    ib: usize,
    /// gpsim's cycle minus picsim's so far.
    d: i64,
    /// STATUS bits (C, DC) still differing after a #4 write, left out of
    /// record comparisons.
    ignore: u8,
}

impl At<'_> {
    /// picsim's record `o` records from here.
    fn a(&self, o: isize) -> Option<&Record> {
        self.ours.get(self.ia.checked_add_signed(o)?)
    }
    fn b(&self, o: isize) -> Option<&Record> {
        self.theirs.get(self.ib.checked_add_signed(o)?)
    }
    fn kind_a(&self, o: isize) -> Option<RecordKind> {
        self.a(o).map(|r| r.kind)
    }
    fn kind_b(&self, o: isize) -> Option<RecordKind> {
        self.b(o).map(|r| r.kind)
    }
    /// picsim's state after record `o` (before the first: after reset).
    fn after(&self, o: isize) -> Snap {
        match self.ia.checked_add_signed(o) {
            Some(k) => self.snaps[k],
            None => Snap {
                option: 0xFF,
                ..Snap::default()
            },
        }
    }
    fn before(&self, o: isize) -> Snap {
        self.after(o - 1)
    }
    /// picsim's cycles for record `o`.
    fn span(&self, o: isize) -> Option<u64> {
        Some(self.a(o + 1)?.cycle - self.a(o)?.cycle)
    }
    fn insn(&self, o: isize) -> Option<Insn> {
        self.a(o)?.op.map(decode)
    }
    /// picsim's record `oa` and gpsim's `ob` are equal but for the cycle;
    /// the cycle difference beyond the offset.
    fn equal_but_cycle(&self, oa: isize, ob: isize) -> Option<i64> {
        let (a, b) = (self.a(oa)?, self.b(ob)?);
        self.same_but_cycle(a, b)
            .then(|| b.cycle as i64 - a.cycle as i64 - self.d)
    }
    /// [`same_but_cycle`] with the STATUS bits of `ignore` left out.
    fn same_but_cycle(&self, a: &Record, b: &Record) -> bool {
        let mut b = b.clone();
        b.status = (b.status & !self.ignore) | (a.status & self.ignore);
        same_but_cycle(a, &b)
    }
    /// The 9-bit data address the instruction of picsim's record `o`
    /// addresses (RP1:RP0, or IRP:FSR for INDF, from the record before).
    fn file_addr(&self, o: isize) -> Option<u16> {
        let f = self.insn(o)?.file()? as u16;
        let (status, fsr) = match self.a(o - 1) {
            Some(r) => (r.status as u16, r.fsr as u16),
            None => (0x18, 0),
        };
        Some(if f == 0 {
            ((status & 0x80) << 1) | fsr
        } else {
            ((status & 0x60) << 2) | f
        })
    }
    /// Whether record `o` is an instruction that reads its file register
    /// `reg` (7-bit address in every bank it is mirrored in, `tmr0` for
    /// TMR0 at 01h/101h only).
    fn reads(&self, o: isize, reg: u16) -> bool {
        let Some(insn) = self.insn(o) else {
            return false;
        };
        let reads_file = !matches!(insn, Insn::Movwf { .. } | Insn::Clrf { .. });
        let a = self.file_addr(o);
        reads_file
            && match reg {
                0x01 => matches!(a, Some(0x001 | 0x101)),
                r => a.is_some_and(|a| a & 0x7F == r),
            }
    }
    /// Whether record `o` writes TMR0 (at 01h or 101h, directly or through
    /// INDF).
    fn writes_tmr0(&self, o: isize) -> bool {
        self.insn(o).is_some_and(Insn::writes_file)
            && matches!(self.file_addr(o), Some(0x001 | 0x101))
    }
    /// Whether record `o` sets TMR0 without reading it (MOVWF, CLRF): a
    /// read-modify-write (BSF, INCF, ...) writes back what it read.
    fn sets_tmr0(&self, o: isize) -> bool {
        matches!(self.insn(o), Some(Insn::Movwf { .. } | Insn::Clrf { .. }))
            && matches!(self.file_addr(o), Some(0x001 | 0x101))
    }
    /// What, looking back from record `o`, can make gpsim's Timer0 differ
    /// from picsim's: an OPTION_REG write that changed T0SE, PSA or PS
    /// (DIVERGENCES.md #17), a wake-up from SLEEP (the last of a run of `Z`
    /// records; #18, or #20 when the prescaler was on Timer0). The
    /// look-back ends at the last MOVWF/CLRF of TMR0 (a read-modify-write
    /// writes back what it read); with `flag` (the observable is T0IF: an
    /// INTCON read or an acknowledge) only at one followed by a write of
    /// INTCON, since a flag raised before the TMR0 write (the handler's
    /// `bcf INTCON,T0IF` ... `movwf TMR0`) stays.
    fn timer0_history(&self, o: isize, flag: bool) -> Timer0History {
        let mut h = Timer0History::default();
        let mut intcon_written = false;
        let mut k = o - 1;
        while let Some(r) = self.a(k) {
            if self.sets_tmr0(k) && (!flag || intcon_written) {
                break;
            }
            intcon_written |= self.writes_intcon(k);
            if (self.before(k).option ^ self.after(k).option) & 0x1F != 0 {
                h.option_changed = true;
            }
            if r.kind == RecordKind::Sleep && self.kind_a(k + 1) != Some(RecordKind::Sleep) {
                h.woke = true;
                h.woke_prescaled |= self.after(k).option & 0x08 == 0;
            }
            k -= 1;
        }
        h
    }
    /// The class [`At::timer0_history`] points at, if any.
    fn timer0_class(&self, o: isize, flag: bool) -> Option<Class> {
        let h = self.timer0_history(o, flag);
        if h.option_changed {
            Some(Class::OptionStopsTmr0)
        } else if h.woke_prescaled {
            Some(Class::SleepClearsPrescaler)
        } else if h.woke {
            Some(Class::Tmr0AfterWake)
        } else {
            None
        }
    }
    /// Whether record `o` ran in the cycle TMR0 rolled over. From the last
    /// MOVWF/CLRF of TMR0 (value `v` at cycle `w`, prescaler cleared, ratio
    /// `ps`) with no OPTION_REG change, wake-up or other TMR0 write since,
    /// TMR0 rolls over at w + 2 + (256 - v)·ps + 256·ps·n (DS39582 §5.0,
    /// §5.3; both simulators agree on this, the two inhibit cycles
    /// included). Without such a write in view: TMR0 reads 00 at the start
    /// with FFh one cycle before (a 1-cycle record before), or T0IF clear at
    /// the start and rising during it.
    fn in_rollover_cycle(&self, o: isize) -> bool {
        let Some(r) = self.a(o) else { return false };
        let mut k = o - 1;
        while let Some(x) = self.a(k) {
            if self.sets_tmr0(k) {
                let v = match self.insn(k) {
                    Some(Insn::Movwf { .. }) => x.w as u64,
                    _ => 0,
                };
                let option = self.after(k).option;
                let ps = if option & 0x08 == 0 {
                    2u64 << (option & 7)
                } else {
                    1
                };
                let first = x.cycle + 2 + (256 - v) * ps;
                return r.cycle >= first && (r.cycle - first).is_multiple_of(256 * ps);
            }
            let option_changed = (self.before(k).option ^ self.after(k).option) & 0x2F != 0;
            let woke = x.kind == RecordKind::Sleep;
            if option_changed || woke || self.writes_tmr0(k) {
                break;
            }
            k -= 1;
        }
        if self.before(o).tmr0 != 0 {
            return false;
        }
        let seen = self.span(o - 1) == Some(1) && self.before(o - 1).tmr0 == 0xFF;
        seen || (self.before(o).intcon & 0x04 == 0
            && (self.after(o).intcon & 0x04 != 0 || self.writes_intcon(o)))
    }
    /// Whether record `o` writes INTCON (directly or through INDF).
    fn writes_intcon(&self, o: isize) -> bool {
        self.insn(o).is_some_and(Insn::writes_file)
            && self.file_addr(o).is_some_and(|a| a & 0x7F == 0x0B)
    }
    /// Whether record `o` is a flag-setting instruction writing STATUS.
    fn writes_status_with_flags(&self, o: isize) -> bool {
        let flags = match self.insn(o) {
            Some(Insn::Clrf { .. }) => true,
            Some(
                Insn::Addwf { d, .. }
                | Insn::Andwf { d, .. }
                | Insn::Comf { d, .. }
                | Insn::Decf { d, .. }
                | Insn::Incf { d, .. }
                | Insn::Iorwf { d, .. }
                | Insn::Movf { d, .. }
                | Insn::Rlf { d, .. }
                | Insn::Rrf { d, .. }
                | Insn::Subwf { d, .. }
                | Insn::Xorwf { d, .. },
            ) => d == Dest::F,
            _ => false,
        };
        flags && self.file_addr(o).is_some_and(|a| a & 0x7F == 0x03)
    }
}

/// A record as text, or `(end)`.
fn show(r: Option<&Record>) -> String {
    r.map_or("(end)".into(), |r| r.to_string())
}

fn same_but_cycle(a: &Record, b: &Record) -> bool {
    a.kind == b.kind
        && a.pc == b.pc
        && a.op == b.op
        && (a.w, a.status, a.fsr, a.pclath) == (b.w, b.status, b.fsr, b.pclath)
}

fn same_record(a: &Record, b: &Record, d: i64) -> bool {
    same_but_cycle(a, b) && b_cycle_ok(a, b, d)
}

fn b_cycle_ok(a: &Record, b: &Record, d: i64) -> bool {
    b.cycle as i64 == a.cycle as i64 + d
}

/// `same_record` with the STATUS bits of `ignore` left out.
fn same_masked(a: &Record, b: &Record, d: i64, ignore: u8) -> bool {
    let mut b = b.clone();
    b.status = (b.status & !ignore) | (a.status & ignore);
    same_record(a, &b, d)
}

/// What may make gpsim's Timer0 differ, since the write that would resync
/// it (see [`At::timer0_history`]).
#[derive(Clone, Copy, Debug, Default)]
struct Timer0History {
    option_changed: bool,
    woke: bool,
    woke_prescaled: bool,
}

/// Whether an interrupt would be requested with state `s` (GIE and a flag
/// with its enables).
fn requested(s: Snap) -> bool {
    s.intcon & 0x80 != 0 && s.irq_condition()
}

/// Classify the disagreement at `at`.
fn classify(at: &At) -> (Class, Then) {
    use RecordKind::{Insn as X, Interrupt as I, Sleep as Z};
    let d = at.d;
    let resume = |d| Then::Resume { a: 0, b: 0, d };
    // #3: the records after an acknowledge agree but gpsim is a cycle
    // earlier (its acknowledge takes 1 cycle, picsim's 2).
    if at.kind_a(-1) == Some(I) && at.span(-1) == Some(2) && at.equal_but_cycle(0, 0) == Some(-1) {
        return (Class::AckLatency, resume(d - 1));
    }
    // #3: an acknowledge in both, gpsim's a cycle early: the 2-cycle
    // instruction before it lost its second cycle in gpsim. When picsim's
    // acknowledge then takes 1 cycle (that second cycle was its first dummy
    // cycle) and gpsim's 2, the handler starts in the same cycle in both:
    // the offset stays.
    if at.kind_a(0) == Some(I) && at.span(-1) == Some(2) && at.equal_but_cycle(0, 0) == Some(-1) {
        if at.equal_but_cycle(1, 1) == Some(0) {
            return (Class::AckDropsCycle, Then::Resume { a: 1, b: 1, d });
        }
        return (Class::AckDropsCycle, resume(d - 1));
    }
    // #3: gpsim acknowledges right after the instruction that made the
    // request (picsim: after the next one).
    // (When that next instruction withdraws the request, e.g. `bcf
    // INTCON,GIE`, picsim takes no interrupt at all.)
    if at.kind_b(0) == Some(I)
        && at.kind_a(0) == Some(X)
        && (at.kind_a(1) == Some(I) || !requested(at.after(0)))
        && requested(at.after(-1))
        && !requested(at.before(-1))
    {
        return (Class::AckAfterEnable, Then::End);
    }
    // The harness, not the chip: both reached `done` with an interrupt due
    // at that boundary; gpsim-trace stops before stepping (so before the
    // acknowledge), picsim's breakpoint is checked after it.
    if at.b(0).is_none() && at.a(0).is_some_and(|x| x.kind == I && x.pc == at.p.done) {
        return (Class::StopAtAcknowledge, Then::End);
    }
    // #13: SLEEP with an interrupt condition set: picsim runs it as a NOP
    // (PD unchanged, the next instruction follows), gpsim sleeps (PD = 0,
    // `Z` records).
    if let (Some(x), Some(y)) = (at.a(0), at.b(0)) {
        let pending_sleep =
            |o: isize| at.insn(o) == Some(Insn::Sleep) && at.before(o).irq_condition();
        let nop_here = pending_sleep(0) && y.pc == x.pc && (x.status ^ y.status) == 0x08;
        let asleep_after = pending_sleep(-1) && x.kind == X && y.kind == Z;
        if nop_here || asleep_after {
            return (Class::SleepPending, Then::End);
        }
    }
    // #16: woken by an interrupt flag, gpsim runs the instruction after
    // SLEEP one cycle earlier: picsim has one more `Z` record, then the
    // traces agree with the offset one less.
    if at.kind_a(-1) == Some(Z)
        && at.kind_b(-1) == Some(Z)
        && at.kind_a(0) == Some(Z)
        && at.kind_b(0) == Some(X)
        && at.after(0).irq_condition()
        && at.p.config != CONFIG_HS
    {
        if let (Some(x), Some(y)) = (at.a(1), at.b(0)) {
            if at.same_but_cycle(x, y) && y.cycle as i64 - x.cycle as i64 == d - 1 {
                return (
                    Class::WakeEarly,
                    Then::Resume {
                        a: 1,
                        b: 0,
                        d: d - 1,
                    },
                );
            }
            // The first instruction after the wake-up reads TMR0 or INTCON
            // and differs: the Timer0 class of the wake-up (#18, #20).
            let same_insn = (x.kind, x.pc, x.op) == (y.kind, y.pc, y.op);
            if same_insn && (at.reads(1, 0x01) || at.reads(1, 0x0B)) {
                if let Some(c) = at.timer0_class(1, at.reads(1, 0x0B)) {
                    return (c, Then::End);
                }
            }
        }
    }
    // #19: woken by the WDT (TO = 0), gpsim runs the instruction after
    // SLEEP one cycle later than picsim: gpsim has one more `Z` record.
    if at.kind_a(-1) == Some(Z)
        && at.kind_b(-1) == Some(Z)
        && at.kind_a(0) == Some(X)
        && at.kind_b(0) == Some(Z)
        && at.a(0).is_some_and(|x| x.status & 0x18 == 0)
        && at.p.config != CONFIG_HS
    {
        if let (Some(x), Some(y)) = (at.a(0), at.b(1)) {
            if at.same_but_cycle(x, y) && y.cycle as i64 - x.cycle as i64 == d + 1 {
                return (
                    Class::WdtWake,
                    Then::Resume {
                        a: 0,
                        b: 1,
                        d: d + 1,
                    },
                );
            }
        }
    }
    // periph OST: HS mode, both asleep before, picsim still waits for the
    // oscillator start-up timer where gpsim runs the next instruction.
    if at.p.config == CONFIG_HS
        && at.kind_a(-1) == Some(Z)
        && at.kind_a(0) == Some(Z)
        && at.kind_b(0) == Some(X)
    {
        return (Class::OscStartup, Then::End);
    }
    // #4: a flag-setting instruction with STATUS as its destination:
    // gpsim writes C and DC from the result. Only C/DC differ: go on with
    // them masked; Z too: end.
    if let (Some(x), Some(y)) = (at.a(0), at.b(0)) {
        if at.writes_status_with_flags(0)
            && (x.kind, x.pc, x.op, x.w, x.fsr, x.pclath)
                == (y.kind, y.pc, y.op, y.w, y.fsr, y.pclath)
            && (x.status ^ y.status) & !0x07 == 0
            && b_cycle_ok(x, y, d)
        {
            let then = if (x.status ^ y.status) & !0x03 == 0 {
                Then::Resume { a: 1, b: 1, d }
            } else {
                Then::End
            };
            return (Class::StatusDest, then);
        }
    }
    // #4, continued: C/DC still differ from such a write, and this
    // instruction read them (RLF/RRF, or STATUS as a source).
    if let (Some(p), Some(q)) = (at.a(-1), at.b(-1)) {
        let reads_c = matches!(at.insn(0), Some(Insn::Rlf { .. } | Insn::Rrf { .. }));
        if (p.status ^ q.status) & 0x03 != 0
            && (p.status ^ q.status) & !0x03 == 0
            && (reads_c || at.reads(0, 0x03))
        {
            return (Class::StatusDest, Then::End);
        }
    }
    // #15 and #11 concern a read: this record's (W or STATUS differ) or the
    // previous one's (a skip went the other way, or the value moved on).
    for o in [0isize, -1] {
        let Some(r) = at.a(o) else { continue };
        // #15: INTCON read (or read-modify-written), or TMR0 written, in
        // the cycle TMR0 rolls over.
        if at.in_rollover_cycle(o)
            && (at.reads(o, 0x0B) || at.writes_intcon(o) || at.writes_tmr0(o))
        {
            return (Class::T0ifLate, Then::End);
        }
        // #11: TMR0 read within 8 cycles after an OPTION_REG write that
        // moved the prescaler from Timer0 to the WDT (PSA 0 -> 1).
        if at.reads(o, 0x01) {
            let moved = (1..=8).any(|back| {
                let k = back as isize;
                let Some(w) = at.a(o - k) else { return false };
                r.cycle - w.cycle <= 8
                    && at.before(o - k).option & 0x08 == 0
                    && at.after(o - k).option & 0x08 != 0
            });
            if moved {
                return (Class::PsaSwitch, Then::End);
            }
        }
    }
    // #17, #18, #20: a Timer0 observable (a TMR0 read here or just before;
    // T0IF: an INTCON read here or just before, an interrupt acknowledge in
    // either trace) after what makes gpsim's Timer0 differ.
    let tmr0_read = at.reads(0, 0x01) || at.reads(-1, 0x01);
    let flag_seen = at.reads(0, 0x0B)
        || at.reads(-1, 0x0B)
        || at.kind_a(0) == Some(I)
        || at.kind_b(0) == Some(I);
    let class = if tmr0_read {
        at.timer0_class(0, false)
    } else {
        None
    };
    if let Some(c) = class.or_else(|| {
        if flag_seen {
            at.timer0_class(0, true)
        } else {
            None
        }
    }) {
        return (c, Then::End);
    }
    (Class::Unclassified, Then::End)
}

/// Compare picsim's run of `p` with gpsim's trace.
pub fn compare(p: &Program, ours: &PicsimRun, theirs: &Trace) -> Outcome {
    let (a, b) = (&ours.trace.records, &theirs.records);
    let mut out = Outcome::default();
    let (mut ia, mut ib, mut d) = (0usize, 0usize, 0i64);
    let mut last_resume = None;
    loop {
        // While C/DC differ after a STATUS-destination write (#4), leave
        // them out.
        let ignore = match (
            ia.checked_sub(1).map(|k| &a[k]),
            ib.checked_sub(1).map(|k| &b[k]),
        ) {
            (Some(p), Some(q)) if (p.status ^ q.status) & !0x03 == 0 => p.status ^ q.status,
            _ => 0,
        };
        // An instruction reading the differing C/DC can put the difference
        // where no record shows it (RRF into a register): stop there.
        let reads_masked = ignore != 0
            && a.get(ia).and_then(|x| x.op).is_some_and(|op| {
                let at = At {
                    p,
                    ours: a,
                    theirs: b,
                    snaps: &ours.snaps,
                    ia,
                    ib,
                    d,
                    ignore,
                };
                let c = matches!(decode(op), Insn::Rlf { .. } | Insn::Rrf { .. });
                (c && ignore & 0x01 != 0) || at.reads(0, 0x03)
            });
        match (a.get(ia), b.get(ib)) {
            (None, None) => break,
            (Some(x), Some(y)) if same_masked(x, y, d, ignore) && !reads_masked => {
                out.records_equal += 1;
                match x.kind {
                    RecordKind::Interrupt => out.interrupts += 1,
                    RecordKind::Sleep => out.sleep_cycles += 1,
                    _ => {}
                }
                ia += 1;
                ib += 1;
                continue;
            }
            _ => {}
        }
        let at = At {
            p,
            ours: a,
            theirs: b,
            snaps: &ours.snaps,
            ia,
            ib,
            d,
            ignore,
        };
        let (mut class, then) = classify(&at);
        // A resume must make progress: the same position twice is not
        // explained by it.
        if then != Then::End && last_resume == Some((ia, ib)) {
            class = Class::Unclassified;
        }
        let mut detail = String::new();
        for o in -4isize..3 {
            let mark = if o == 0 { ">" } else { " " };
            if at.a(o).is_none() && at.b(o).is_none() {
                continue;
            }
            detail.push_str(&format!(
                "  {mark} picsim {}\n  {mark} gpsim  {}\n",
                show(at.a(o)),
                show(at.b(o))
            ));
        }
        detail.push_str(&format!("  (cycle offset gpsim - picsim before: {d})"));
        out.disagreements.push(Disagreement {
            index: ia,
            class,
            detail,
        });
        match then {
            Then::Resume {
                a: sa,
                b: sb,
                d: nd,
            } if class.resumes() => {
                last_resume = Some((ia, ib));
                ia += sa;
                ib += sb;
                d = nd;
            }
            _ => return out,
        }
    }
    out.complete = true;
    let end = At {
        p,
        ours: a,
        theirs: b,
        snaps: &ours.snaps,
        ia: a.len(),
        ib: b.len(),
        d,
        ignore: 0,
    };
    let timer0_class = end.timer0_class(0, true);
    // C/DC still differing from a STATUS-destination write at the end.
    let cdc = match (a.last(), b.last()) {
        (Some(p), Some(q)) => (p.status ^ q.status) & 0x03,
        _ => 0,
    };
    compare_dumps(&ours.trace, theirs, d, timer0_class, cdc, &mut out);
    out
}

/// Compare the final dumps (records agreed to the end): every `V` value
/// both have (CYCLES with the offset; picsim's STACK_DEPTH against gpsim's
/// STACK_DEPTH_DERIVED) and every data address gpsim shows.
/// With `timer0_class` (DIVERGENCES.md #17, #18 or #20 holds at the end) TMR0
/// and INTCON differences are of that class; `cdc` are the STATUS bits
/// (C, DC) the last records still differ in after a #4 write.
fn compare_dumps(
    ours: &Trace,
    theirs: &Trace,
    d: i64,
    timer0_class: Option<Class>,
    cdc: u8,
    out: &mut Outcome,
) {
    let (od, td) = (&ours.dump, &theirs.dump);
    if td.values.is_empty() {
        return;
    }
    // What INDF shows in a dump is the register FSR (with IRP) points at.
    let indf_target = match (od.value("STATUS"), od.value("FSR")) {
        (Some(Some(st)), Some(Some(fsr))) => Some((((st & 0x80) << 1) | fsr) as u16),
        _ => None,
    };
    let mut diffs: Vec<(Class, String)> = Vec::new();
    for (name, v) in &td.values {
        let mine = match name.as_str() {
            "STACK_DEPTH_DERIVED" => od.value("STACK_DEPTH"),
            "CYCLES" => od.value("CYCLES").map(|c| c.map(|c| (c as i64 + d) as u64)),
            _ => od.value(name),
        };
        match mine {
            None => {}
            Some(m) if m == *v => out.dump_equal += 1,
            Some(m) => diffs.push((
                match timer0_class {
                    Some(c) if matches!(name.as_str(), "TMR0" | "INTCON") => c,
                    _ if name == "STATUS"
                        && cdc != 0
                        && m.zip(*v).is_some_and(|(m, v)| m ^ v == cdc as u64) =>
                    {
                        Class::StatusDest
                    }
                    _ => Class::Unclassified,
                },
                format!("V {name}: picsim {m:02X?} gpsim {v:02X?}"),
            )),
        }
    }
    let mut pcl_seen = false;
    for addr in 0..512u16 {
        let (m, g) = (od.byte(addr), td.byte(addr));
        if g.is_none() {
            continue;
        }
        if m == g {
            out.dump_equal += 1;
            continue;
        }
        // INDF shows the register FSR points at: classify by that one.
        let shown = match indf_target {
            Some(t) if addr & 0x7F == 0 => t,
            _ => addr,
        };
        let pcl = |a: u16| a & 0x7F == 0x02;
        if pcl(shown) {
            // One DumpPcl entry for PCL and its mirrors.
            if !pcl_seen {
                diffs.push((
                    Class::DumpPcl,
                    format!("D {addr:03X} (PCL): picsim {m:02X?} gpsim {g:02X?}"),
                ));
            }
            pcl_seen = true;
            continue;
        }
        let timer0 = matches!(shown, 0x001 | 0x101) || shown & 0x7F == 0x0B;
        let status_cdc =
            shown & 0x7F == 0x03 && cdc != 0 && m.zip(g).is_some_and(|(m, g)| m ^ g == cdc);
        diffs.push((
            match timer0_class {
                Some(c) if timer0 => c,
                _ if status_cdc => Class::StatusDest,
                _ => Class::Unclassified,
            },
            format!("D {addr:03X}: picsim {m:02X?} gpsim {g:02X?}"),
        ));
    }
    // One disagreement per class, with every entry of it.
    let mut classes: Vec<Class> = diffs.iter().map(|x| x.0).collect();
    classes.sort();
    classes.dedup();
    for class in classes {
        let detail: Vec<String> = diffs
            .iter()
            .filter(|x| x.0 == class)
            .map(|x| format!("  final dump {}", x.1))
            .collect();
        out.disagreements.push(Disagreement {
            index: ours.records.len(),
            class,
            detail: detail.join("\n"),
        });
    }
}
