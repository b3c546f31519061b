//! Running a program on picsim, parsing traces in the shared/oracle format,
//! and comparing picsim's records with gpsim's.
//!
//! The comparison walks both record lists in order. Up to the first
//! disagreement everything (T, CYCLE, PC, OP, W, STATUS, FSR, PCLATH) must
//! be equal. The first disagreement is classified by the rules below, tried
//! in order; each is tied to an entry of DIVERGENCES.md. After a classified
//! disagreement the rest of the program is not compared (gpsim's run is no
//! longer the datasheet's). A disagreement no rule explains is
//! `Unclassified`: a picsim bug or a gpsim defect not yet listed.
//!
//! When the records agree to the end (same count) and neither trace has an
//! interrupt acknowledge, the final dumps are compared too: every data
//! address gpsim shows, except PCL (DIVERGENCES.md #8), TMR0 (gpsim's
//! observer effect, shared/oracle/README.md "Probably gpsim bugs" 8) and the
//! registers of DIVERGENCES.md #5.

use picsim_emulator::image::Image;
use picsim_emulator::isa::{decode, Dest, Insn};
use picsim_emulator::trace::{write_dump, InsnTracer, Record, RecordKind, Trace};
use picsim_emulator::{Mcu, McuOptions};

/// Read a trace with the emulator's one reader of the format.
pub fn parse(text: &str) -> Result<Trace, String> {
    Trace::parse(text).map_err(|e| e.to_string())
}

/// The classes of the first disagreement of a program.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum Class {
    /// DIVERGENCES.md #1: the 9th nested CALL (gpsim stalls on it).
    NinthCall,
    /// DIVERGENCES.md #2 and #3: at or after the first interrupt
    /// acknowledge (gpsim keeps GIE set, acknowledges in 1 cycle and drops
    /// the second cycle of an interrupted 2-cycle instruction).
    Interrupt,
    /// DIVERGENCES.md #4: a flag-setting instruction with STATUS as its
    /// destination.
    StatusDest,
    /// DIVERGENCES.md #5: a read of an SFR whose unimplemented bits gpsim
    /// reads back as written.
    UnimplementedBits,
    /// DIVERGENCES.md #7: execution of a word not in the image.
    ErasedWord,
    /// DIVERGENCES.md #9: TMR2 written while Timer2 runs; gpsim then
    /// ignores the PR2 match (no reset to 00h, no TMR2IF).
    Tmr2Write,
    /// DIVERGENCES.md #10: gpsim's Timer2 match reset is one cycle late
    /// (TMR2 reads PR2+1 where it should read 00h, TMR2IF is set a cycle
    /// later).
    Tmr2Late,
    /// DIVERGENCES.md #11: for two cycles after the prescaler is moved from
    /// Timer0 to the WDT, gpsim's TMR0 reads its old value (an overflow in
    /// them can be lost).
    PsaSwitch,
    /// No rule explains it.
    Unclassified,
}

impl Class {
    /// All classes, in report order.
    pub const ALL: [Class; 9] = [
        Class::NinthCall,
        Class::Interrupt,
        Class::StatusDest,
        Class::UnimplementedBits,
        Class::ErasedWord,
        Class::Tmr2Write,
        Class::Tmr2Late,
        Class::PsaSwitch,
        Class::Unclassified,
    ];
    /// Short name with its DIVERGENCES.md entry.
    pub fn name(self) -> &'static str {
        match self {
            Class::NinthCall => "9th CALL (DIVERGENCES #1)",
            Class::Interrupt => "interrupt acknowledge (DIVERGENCES #2, #3)",
            Class::StatusDest => "STATUS as destination (DIVERGENCES #4)",
            Class::UnimplementedBits => "unimplemented SFR bits (DIVERGENCES #5)",
            Class::ErasedWord => "erased program word (DIVERGENCES #7)",
            Class::Tmr2Write => "TMR2 written while running (DIVERGENCES #9)",
            Class::Tmr2Late => "Timer2 match one cycle late (DIVERGENCES #10)",
            Class::PsaSwitch => "prescaler moved to the WDT (DIVERGENCES #11)",
            Class::Unclassified => "UNCLASSIFIED",
        }
    }
}

/// The result of comparing one program.
#[derive(Debug, Clone)]
pub struct Outcome {
    /// Records compared and found equal before the first disagreement (or
    /// all records).
    pub records_equal: usize,
    /// The first disagreement, if any: (record index, class, description).
    pub disagreement: Option<(usize, Class, String)>,
    /// Dump entries compared.
    pub dump_compared: usize,
}

/// Registers of DIVERGENCES.md #5 (absolute addresses, mirrors included).
pub const UNIMPLEMENTED_BITS: [u16; 11] = [
    0x085, 0x185, 0x09F, 0x01F, 0x010, 0x012, 0x089, 0x189, 0x08D, 0x00D, 0x10E,
];
/// EEADRH (DIVERGENCES.md #5 as well).
pub const EEADRH: u16 = 0x10F;

/// The instruction of an `X` record (`None` for I/S/Z).
fn insn(r: &Record) -> Option<Insn> {
    (r.kind == RecordKind::Insn).then(|| decode(r.op.unwrap_or(0)))
}

/// The file register an instruction addresses (absolute, using RP1:RP0,
/// or IRP:FSR for INDF), if it has a file operand.
fn file_of(i: Option<Insn>, status: u8, fsr: u8) -> Option<u16> {
    let f = i?.file()? as u16;
    if f == 0 {
        return Some(((status as u16 & 0x80) << 1) | fsr as u16);
    }
    Some(((status as u16 & 0x60) << 2) | f)
}

/// Whether the instruction sets flags and writes its file operand (the
/// STATUS-destination rule applies to it): byte-oriented with d = 1, and
/// CLRF.
fn writes_f_with_flags(i: Option<Insn>) -> bool {
    use Insn::*;
    matches!(
        i,
        Some(
            Addwf { d: Dest::F, .. }
                | Andwf { d: Dest::F, .. }
                | Comf { d: Dest::F, .. }
                | Decf { d: Dest::F, .. }
                | Incf { d: Dest::F, .. }
                | Iorwf { d: Dest::F, .. }
                | Movf { d: Dest::F, .. }
                | Subwf { d: Dest::F, .. }
                | Xorwf { d: Dest::F, .. }
                | Rrf { d: Dest::F, .. }
                | Rlf { d: Dest::F, .. }
                | Clrf { .. }
        )
    )
}

fn is_ack(r: &Record) -> bool {
    r.kind == RecordKind::Interrupt
}

fn is_call(i: Option<Insn>) -> bool {
    matches!(i, Some(Insn::Call { .. }))
}

fn is_return(i: Option<Insn>) -> bool {
    matches!(i, Some(Insn::Return | Insn::Retfie | Insn::Retlw { .. }))
}

/// The names of the fields in which `a` and `b` differ.
fn differing(a: &Record, b: &Record) -> Vec<&'static str> {
    let d = [
        ("T", a.kind != b.kind),
        ("CYCLE", a.cycle != b.cycle),
        ("PC", a.pc != b.pc),
        ("OP", a.op != b.op),
        ("W", a.w != b.w),
        ("STATUS", a.status != b.status),
        ("FSR", a.fsr != b.fsr),
        ("PCLATH", a.pclath != b.pclath),
    ];
    d.iter().filter(|x| x.1).map(|x| x.0).collect()
}

/// What the agreeing prefix of the traces did that the classification
/// rules need: the call depth and the Timer2/OPTION_REG history.
#[derive(Debug)]
struct History {
    depth: i32,
    /// T2CON as last written (W at a MOVWF, 0 after CLRF) and whether TMR2
    /// was written while TMR2ON was set (DIVERGENCES.md #9).
    t2con: u8,
    tmr2_written_running: bool,
    /// PIE1.TMR2IE as last set or cleared by BSF/BCF.
    tmr2ie: bool,
    /// OPTION_REG as last written, and the cycle of the last write that
    /// moved the prescaler from Timer0 to the WDT (PSA 0 -> 1).
    option: u8,
    psa_switch: Option<u64>,
}

impl History {
    fn new() -> History {
        History {
            depth: 0,
            t2con: 0,
            tmr2_written_running: false,
            tmr2ie: false,
            option: 0xFF,
            psa_switch: None,
        }
    }

    /// Timer2 runs (TMR2ON as last written).
    fn timer2_on(&self) -> bool {
        self.t2con & 0x04 != 0
    }

    /// Take in record `r`, which both traces agree on; `before` is the
    /// record before it (its STATUS and FSR address `r`'s operand).
    fn track(&mut self, r: &Record, before: &Record) {
        let ins = insn(r);
        let f = file_of(ins, before.status, before.fsr);
        match ins {
            Some(Insn::Bsf { b: 1, .. }) if f == Some(0x08C) => self.tmr2ie = true,
            Some(Insn::Bcf { b: 1, .. }) if f == Some(0x08C) => self.tmr2ie = false,
            Some(Insn::Movwf { .. }) if matches!(f, Some(0x081 | 0x181)) => {
                // W after MOVWF is the value written to OPTION_REG.
                if self.option & 0x08 == 0 && r.w & 0x08 != 0 {
                    self.psa_switch = Some(r.cycle);
                }
                self.option = r.w;
            }
            Some(Insn::Movwf { .. }) if f == Some(0x012) => self.t2con = r.w,
            Some(Insn::Clrf { .. }) if f == Some(0x012) => self.t2con = 0,
            _ => {}
        }
        // A byte-oriented write of TMR2 (d = 1 or CLRF/MOVWF).
        let byte_write = ins
            .is_some_and(|i| i.writes_file() && !matches!(i, Insn::Bcf { .. } | Insn::Bsf { .. }));
        if f == Some(0x011) && byte_write && self.timer2_on() {
            self.tmr2_written_running = true;
        }
        if r.kind == RecordKind::Interrupt || is_call(ins) {
            self.depth += 1;
        } else if is_return(ins) {
            self.depth -= 1;
        }
    }
}

/// The first disagreement, at record `i`: `a` picsim's record, `b`
/// gpsim's (`None` past a trace's end).
#[derive(Debug)]
struct Disagreement<'t> {
    i: usize,
    a: Option<&'t Record>,
    b: Option<&'t Record>,
}

impl Disagreement<'_> {
    /// One of them is an interrupt acknowledge.
    fn ack(&self) -> bool {
        self.a.is_some_and(is_ack) || self.b.is_some_and(is_ack)
    }

    /// The message: the record number, why, the fields and both records.
    fn describe(&self, why: &str) -> String {
        let fields: Vec<&str> = match (self.a, self.b) {
            (Some(a), Some(b)) => differing(a, b),
            _ => vec!["record count"],
        };
        format!(
            "record #{}: {why}; differs in {}\n  picsim: {}\n  gpsim:  {}",
            self.i,
            fields.join(","),
            self.a.map_or("(end)".into(), |r| r.to_string()),
            self.b.map_or("(end)".into(), |r| r.to_string())
        )
    }
}

/// The index of a trace's first interrupt acknowledge.
fn first_ack(t: &Trace) -> Option<usize> {
    t.records.iter().position(is_ack)
}

/// Rules 1 and 2: a ninth CALL or a gpsim stall, or an interrupt timing
/// difference.
fn classify_stack_and_interrupts(
    d: &Disagreement,
    h: &History,
    ours: &Trace,
    gpsim: &Trace,
) -> Class {
    let (our_i, their_i) = (first_ack(ours), first_ack(gpsim));
    let ins = insn(d.a.or(d.b).expect("a record"));
    let first = [our_i, their_i].into_iter().flatten().min();
    if (is_call(ins) && h.depth >= 8) || d.b.is_some_and(|r| r.kind == RecordKind::Stall) {
        // Rule 1 (DIVERGENCES #1): a CALL made at stack depth 8, or gpsim
        // stalled ('S') where picsim executed.
        Class::NinthCall
    } else if (d.a.is_none() && d.b.is_some_and(is_ack))
        || (d.b.is_none() && d.a.is_some_and(is_ack))
    {
        // Rule 2 (DIVERGENCES #3), at the stop: one simulator stopped at
        // the boundary where the other acknowledged an interrupt.
        Class::Interrupt
    } else if first.is_some_and(|x| x <= d.i) {
        // Rule 2 (DIVERGENCES #2, #3): an interrupt acknowledge happened in
        // either trace at or before this record, and both simulators
        // acknowledged their first interrupt at most two records apart.
        match (our_i, their_i) {
            (Some(x), Some(y)) if x.abs_diff(y) <= 2 => Class::Interrupt,
            _ => Class::Unclassified,
        }
    } else {
        Class::Unclassified
    }
}

/// Rules 3 to 8, by the registers the instruction (or the one before)
/// addresses.
fn classify_registers(d: &Disagreement, h: &History, image: &Image, ours: &Trace) -> Class {
    let rec = d.a.or(d.b).expect("a record");
    let ins = insn(rec);
    let i = d.i;
    let prev = i.checked_sub(1).map(|k| &ours.records[k]);
    let (status, fsr) = prev.map_or((0x18, 0), |p| (p.status, p.fsr));
    let only_w_status = d.a.is_some_and(|x| {
        d.b.is_some_and(|y| differing(x, y).iter().all(|&n| n == "W" || n == "STATUS"))
    });
    let f = file_of(ins, status, fsr);
    // The file the previous instruction addressed.
    let pf = prev.and_then(|p| {
        let (ps, pfsr) = i
            .checked_sub(2)
            .map_or((0x18, 0), |k| (ours.records[k].status, ours.records[k].fsr));
        file_of(insn(p), ps, pfsr)
    });
    if only_w_status && writes_f_with_flags(ins) && f.is_some_and(|f| f & 0x7F == 0x03) {
        // Rule 3 (DIVERGENCES #4): STATUS as the destination of a
        // flag-setting instruction; only W/STATUS differ.
        Class::StatusDest
    } else if only_w_status && f.is_some_and(|f| UNIMPLEMENTED_BITS.contains(&f) || f == EEADRH) {
        // Rule 4 (DIVERGENCES #5): a read of a register with
        // unimplemented bits; only W/STATUS differ.
        Class::UnimplementedBits
    } else if image.program[(rec.pc & 0x1FFF) as usize].is_none() {
        // Rule 5 (DIVERGENCES #7).
        Class::ErasedWord
    } else if h.timer2_on()
        && (matches!(f, Some(0x00C | 0x011))
            || matches!(pf, Some(0x00C | 0x011))
            || (h.tmr2ie && d.ack()))
    {
        // Rules 6 and 7 (DIVERGENCES #9, #10): Timer2 is on, and this
        // or the previous instruction read PIR1 or TMR2, or this record
        // is an interrupt acknowledge with TMR2IE set. #9 when TMR2 was
        // written while Timer2 ran (gpsim then ignores the PR2 match),
        // else #10 (gpsim's match reset and TMR2IF are a cycle late;
        // TMR2 reads PR2+1 where it should read 00h).
        if h.tmr2_written_running {
            Class::Tmr2Write
        } else {
            Class::Tmr2Late
        }
    } else if h
        .psa_switch
        .is_some_and(|c| rec.cycle.saturating_sub(c) <= 8)
        && (matches!(f, Some(0x001 | 0x101)) || d.ack())
    {
        // Rule 8 (DIVERGENCES #11): within 8 cycles of moving the
        // prescaler to the WDT, a TMR0 read or an interrupt acknowledge.
        Class::PsaSwitch
    } else {
        Class::Unclassified
    }
}

/// The final dumps compared where gpsim has a register, leaving out what
/// differs by a listed divergence (PCL, TMR0, unimplemented bits, Timer2
/// at the stop): the number compared, or the first difference with the
/// number compared up to it.
fn compare_dumps(h: &History, ours: &Trace, gpsim: &Trace) -> Result<usize, (usize, String)> {
    let mut compared = 0;
    for a in 0..512u16 {
        // `--`: gpsim has no register there.
        let Some(Some(v)) = gpsim.dump.data[a as usize] else {
            continue;
        };
        // DIVERGENCES #10: with Timer2 on at the stop, TMR2 and PIR1
        // follow gpsim's late match.
        let timer2 = h.timer2_on() && (a == 0x011 || a == 0x00C);
        if timer2
            || a & 0x7F == 0x02
            || a & 0xFF == 0x01
            || UNIMPLEMENTED_BITS.contains(&a)
            || a == EEADRH
        {
            continue;
        }
        let mine = ours.dump.byte(a);
        compared += 1;
        if mine != Some(v) {
            let why = format!(
                "final dump D {a:03X}: picsim {} gpsim {v:02X}",
                mine.map_or("(none)".into(), |m| format!("{m:02X}"))
            );
            return Err((compared, why));
        }
    }
    Ok(compared)
}

/// Compare picsim's trace with gpsim's; `image` is the program.
pub fn compare(image: &Image, ours: &Trace, gpsim: &Trace) -> Outcome {
    let n = ours.records.len().min(gpsim.records.len());
    let mut h = History::new();
    for i in 0..=n {
        let (a, b) = (ours.records.get(i), gpsim.records.get(i));
        if a == b {
            let Some(r) = a else {
                break; // both ended together
            };
            h.track(r, if i > 0 { &ours.records[i - 1] } else { r });
            continue;
        }
        let d = Disagreement { i, a, b };
        let class = match classify_stack_and_interrupts(&d, &h, ours, gpsim) {
            Class::Unclassified => classify_registers(&d, &h, image, ours),
            c => c,
        };
        return Outcome {
            records_equal: i,
            disagreement: Some((i, class, d.describe(class.name()))),
            dump_compared: 0,
        };
    }
    // Records agree. Compare dumps when no interrupt happened.
    let mut dump_compared = 0;
    if first_ack(ours).is_none() && (0..512).any(|a| gpsim.dump.covers(a)) {
        match compare_dumps(&h, ours, gpsim) {
            Ok(c) => dump_compared = c,
            Err((compared, why)) => {
                return Outcome {
                    records_equal: n,
                    disagreement: Some((n, Class::Unclassified, why)),
                    dump_compared: compared,
                }
            }
        }
    }
    Outcome {
        records_equal: n,
        disagreement: None,
        dump_compared,
    }
}

/// Run `image` on picsim the way gpsim-trace runs it: stop before `stop_at`
/// or at the first instruction boundary at or after `cycles`; no register
/// columns; the dump appended.
pub fn run_picsim(image: &Image, cycles: u64, stop_at: Option<u16>) -> String {
    let mut mcu = Mcu::new(image, McuOptions::default());
    mcu.set_breakpoint(stop_at);
    let mut tracer = InsnTracer::new(Vec::new(), Vec::new());
    while mcu.run_until_with(cycles, &mut tracer) == picsim_emulator::StopReason::PinChange {}
    write_dump(&mcu, tracer.writer()).expect("write to memory");
    String::from_utf8(tracer.finish().expect("write to memory")).expect("ASCII trace")
}

/// The address of `label` in a gpasm listing's symbol table.
pub fn label_address(lst: &str, label: &str) -> Option<u16> {
    lst.lines().find_map(|l| {
        let mut f = l.split_whitespace();
        if f.next()? == label {
            u16::from_str_radix(f.next()?, 16).ok()
        } else {
            None
        }
    })
}
