//! The hot loop keeps PC, W, C/DC/Z and the bank in locals and writes them
//! back only when something outside it runs (`exec.rs`); with an observer
//! attached it writes them back and reloads them after every instruction.
//! So a cached value that an instruction forgets to update from the
//! registers (the bank after an RP0 change) is repaired at once in the
//! observed run and stays stale in the other: random programs that mix
//! plain RAM, INDF, FSR and STATUS operands, skips, calls and a TMR0
//! interrupt must leave both in the same state at every stop, with stops at
//! every phase. (The instructions' semantics themselves are checked against
//! the reference model in `tests/core/model.rs`, the oracle traces and gpsim.)

use crate::util::*;
use picsim_emulator::isa::Insn::{self, *};
use picsim_emulator::{Mcu, StopReason};
use proptest::prelude::*;

/// The state compared after every stop.
fn state(m: &Mcu) -> (u64, u16, u8, u8, u8, u8, Vec<u8>) {
    let ram = (0x20..0x24)
        .chain(0xA0..0xA4)
        .chain(0x120..0x124)
        .chain(0x70..0x72)
        .map(|a| m.peek(a))
        .collect();
    (
        m.cycle(),
        m.pc(),
        m.w(),
        m.status(),
        m.peek(addr::FSR),
        m.stack_depth(),
        ram,
    )
}

/// File operands: banked RAM, common RAM, INDF, FSR, STATUS.
fn file() -> impl Strategy<Value = u8> + Clone {
    prop_oneof![
        0x20u8..0x24,
        0x70u8..0x72,
        Just(0x00),
        Just(0x04),
        Just(0x03)
    ]
}

/// One instruction of the body; `len` bounds GOTO targets (body indexes).
fn insn(len: u16) -> impl Strategy<Value = Insn> {
    prop_oneof![
        16 => file_insn(file()),
        5 => prop_oneof![
            any::<u8>().prop_map(|k| Addlw { k }),
            any::<u8>().prop_map(|k| Sublw { k }),
            // FSR targets: RAM in banks 0-2, common RAM, STATUS, INDF itself.
            prop::sample::select(vec![0x20u8, 0x23, 0xA1, 0x70, 0x03, 0x83, 0x00])
                .prop_map(|k| Movlw { k }),
            (0..len).prop_map(|t| Goto { k: BODY + 6 + t }),
            Just(Call { k: SUB }),
        ],
    ]
}

const BODY: u16 = 0x20;
const SUB: u16 = 0x10;

/// Reset vector, an ISR that saves and restores W and STATUS and counts
/// TMR0 overflows in 0x7F, a subroutine, a set-up that makes TMR0 count
/// every cycle with its interrupt on, then the body, looping.
fn chips(body: &[Insn]) -> (Mcu, Mcu) {
    let isr = isr_saving(&[Bcf { f: 0x0B, b: 2 }, Incf { f: 0x7F, d: F }]);
    let sub = [Xorlw { k: 0x3C }, Retlw { k: 0x11 }];
    let mut main = vec![
        Bsf { f: 3, b: 5 },
        Movlw { k: 0x08 }, // OPTION_REG: TMR0 on Tcy, prescaler to the WDT
        Movwf { f: 0x01 },
        Bcf { f: 3, b: 5 },
        Movlw { k: 0xA0 }, // INTCON: GIE | T0IE
        Movwf { f: 0x0B },
    ];
    main.extend_from_slice(body);
    main.push(Goto { k: BODY + 6 });
    let blocks: [(u16, &[Insn]); 4] = [
        (0, &[Goto { k: BODY }]),
        (4, &isr),
        (SUB, &sub),
        (BODY, &main),
    ];
    (chip_blocks(&blocks), chip_blocks(&blocks))
}

proptest! {
    #![proptest_config(proptest_config(64))]
    #[test]
    fn locals_and_registers_agree_at_every_stop(
        body in (1u16..24).prop_flat_map(|n| proptest::collection::vec(insn(n), n as usize))
    ) {
        const STRIDES: [u64; 10] = [1, 2, 3, 5, 8, 13, 21, 34, 55, 89];
        let (mut fast, mut observed) = chips(&body);
        let mut seen = Count::default();
        let mut limit = 0;
        for i in 0..400 {
            limit += STRIDES[i % STRIDES.len()] + (i / STRIDES.len()) as u64 % 3;
            fast.run_until(limit);
            observed.run_until_with(limit, &mut seen);
            prop_assert_eq!(state(&fast), state(&observed), "at limit {}", limit);
        }
        prop_assert!(seen.insns > 1000);
    }
}

#[test]
fn counted_loops_stop_like_single_steps() {
    // DECFSZ f,F / GOTO and INCFSZ f,F / GOTO run as one op in the fast
    // path (`ops::fuse`). Stopped at every cycle, with the TMR0 interrupt
    // falling between the two instructions of a pair on some turns, the
    // chip must be where single steps take it.
    let top = BODY + 6;
    let body = [
        Movlw { k: 7 },
        Movwf { f: 0x21 },
        Decfsz { f: 0x21, d: F },
        Goto { k: top + 2 },
        Movlw { k: 0xFA },
        Movwf { f: 0x22 },
        Incfsz { f: 0x22, d: F },
        Goto { k: top + 6 },
    ];
    let (mut fast, mut observed) = chips(&body);
    let mut seen = Count::default();
    for limit in 1..1500 {
        fast.run_until(limit);
        observed.run_until_with(limit, &mut seen);
        assert_eq!(state(&fast), state(&observed), "at limit {limit}");
    }
    assert!(seen.irqs >= 4, "the interrupt must land inside the loops");
    // A breakpoint on the GOTO of a pair stops before it.
    let (mut m, _) = chips(&body);
    m.set_breakpoint(Some(top + 3));
    m.run_until(1000);
    assert_eq!((m.pc(), m.peek(0x21)), (top + 3, 6));
}

/// Run `insns` (then a tight loop) in the fast path, without an observer.
fn run(insns: &[Insn]) -> Mcu {
    let mut all = insns.to_vec();
    let end = all.len() as u16;
    all.push(Goto { k: end });
    let mut m = chip(&all);
    m.run_until(200);
    assert_eq!(m.pc(), end, "the program ran to its end");
    m
}

#[test]
fn flags_written_through_status_are_the_ones_later_instructions_use() {
    // MOVWF STATUS with C = 1: RLF shifts it in.
    let m = run(&[
        Clrf { f: 0x20 },
        Movlw { k: C },
        Movwf { f: 0x03 },
        Rlf { f: 0x20, d: F },
    ]);
    assert_eq!(m.peek(0x20), 0x01);
    // MOVWF STATUS with Z = 1, C = 0: BTFSC STATUS,Z does not skip, BTFSC
    // STATUS,C does.
    let m = run(&[
        Movlw { k: Z },
        Movwf { f: 0x03 },
        Btfsc { f: 0x03, b: 2 },
        Incf { f: 0x21, d: F },
        Btfsc { f: 0x03, b: 0 },
        Incf { f: 0x22, d: F },
    ]);
    assert_eq!((m.peek(0x21), m.peek(0x22)), (1, 0));
    // BSF STATUS,DC (the SFR path) is seen by MOVF STATUS,W.
    let m = run(&[
        Clrf { f: 0x03 },
        Bsf { f: 0x03, b: 1 },
        Movf { f: 0x03, d: W },
    ]);
    assert_eq!(m.w() & (C | DC), DC);
    // Through INDF: FSR = STATUS, MOVWF INDF sets C; RLF of 0x80 gives
    // 0x01 with C = 1, and RLF of that into W gives 0x03.
    let m = run(&[
        Movlw { k: 0x03 },
        Movwf { f: 0x04 },
        Movlw { k: C },
        Movwf { f: 0x00 },
        Movlw { k: 0x80 },
        Movwf { f: 0x23 },
        Rlf { f: 0x23, d: F },
        Rlf { f: 0x23, d: W },
    ]);
    assert_eq!((m.peek(0x23), m.w()), (0x01, 0x03));
}

#[test]
fn status_as_destination_keeps_the_flag_rule_in_the_fast_path() {
    // INCF STATUS,F with STATUS = 0x1B (TO, PD, C, DC... = 0x18 | 0x03):
    // only IRP:RP1:RP0 take the result (0x1C -> RP bits 0), Z from the
    // result (not zero: Z = 0), C and DC unchanged (DS39582 §2.2.2.1).
    let m = run(&[
        Movlw { k: 0x03 },
        Movwf { f: 0x03 },
        Incf { f: 0x03, d: F },
        Movf { f: 0x03, d: W },
        Movwf { f: 0x24 },
    ]);
    assert_eq!(m.peek(0x24) & 0xE7, 0x03, "STATUS {:02X}", m.peek(0x24));
    // CLRF STATUS: bank 0 and Z = 1, C kept.
    let m = run(&[
        Bsf { f: 0x03, b: 0 },
        Bsf { f: 0x03, b: 5 },
        Clrf { f: 0x03 },
        Movf { f: 0x03, d: W },
    ]);
    assert_eq!(m.w() & 0xE7, Z | C);
}

/// Ground truth for the counters: every instruction step an observer sees,
/// with its cost up to the next step (an interrupt acknowledge ends it).
#[derive(Default)]
struct PerWord {
    counts: Vec<u64>,
    cycles: Vec<u64>,
    open: std::option::Option<(u16, u64)>,
    acks: u64,
}

impl PerWord {
    fn close(&mut self, at: u64) {
        if let Some((pc, start)) = self.open.take() {
            self.cycles[pc as usize] += at - start;
        }
    }
}

impl picsim_emulator::Observer for PerWord {
    fn step(&mut self, _: &Mcu, step: picsim_emulator::Step) {
        use picsim_emulator::Step;
        if self.counts.is_empty() {
            self.counts = vec![0; 0x2000];
            self.cycles = vec![0; 0x2000];
        }
        match step {
            Step::Insn { cycle, pc, .. } => {
                self.close(cycle);
                self.counts[pc as usize] += 1;
                self.open = Some((pc, cycle));
            }
            Step::Interrupt { cycle, .. } => {
                self.close(cycle);
                self.acks += 1;
            }
            Step::Sleep { .. } => {}
        }
    }
}

proptest! {
    #![proptest_config(proptest_config(48))]
    /// The coverage and profile counters (`profile.rs`), kept by the hot
    /// loop with the cycles of skips, PCL writes and fused counted loops
    /// added off the common path, give every word the executions and
    /// cycles an observer sees, and the same with or without one.
    #[test]
    fn counters_match_the_observed_instructions(
        body in (1u16..24).prop_flat_map(|n| proptest::collection::vec(
            prop_oneof![
                8 => insn(n),
                // A counted loop's pair (fused when nothing observes it).
                1 => Just(Decfsz { f: 0x23, d: F }),
                // A PCL write's extra cycle: W | 0x20 lands in the body.
                1 => Just(Movf { f: 0x02, d: W }),
                1 => Just(Addwf { f: 0x02, d: F }),
            ],
            n as usize,
        ))
    ) {
        let (mut fast, mut observed) = chips(&body);
        fast.enable_profile();
        observed.enable_profile();
        let mut truth = PerWord::default();
        for limit in [50u64, 333, 1000, 2500] {
            fast.run_until(limit);
            observed.run_until_with(limit, &mut truth);
        }
        truth.close(observed.cycle());
        for m in [&fast, &observed] {
            let p = m.profile().unwrap();
            let flat = p.flat();
            prop_assert_eq!(p.insns(), flat.iter().map(|w| w.count).sum::<u64>());
            let total: u64 = flat.iter().map(|w| w.cycles).sum();
            prop_assert_eq!(total + p.ack_cycles().0, m.cycle());
        }
        prop_assert_eq!(fast.cycle(), observed.cycle());
        let (f, o) = (fast.profile().unwrap().flat(), observed.profile().unwrap().flat());
        for a in 0..0x2000usize {
            prop_assert_eq!((f[a].count, f[a].cycles), (o[a].count, o[a].cycles), "word {:#x} fast vs observed", a);
            prop_assert_eq!((o[a].count, o[a].cycles), (truth.counts[a], truth.cycles[a]), "word {:#x} vs the steps", a);
        }
        prop_assert_eq!(observed.profile().unwrap().ack_cycles().1, truth.acks);
    }
}

/// Spin loops and flag polls (`ops::fuse`, `exec.rs`): DECFSZ/INCFSZ f,F +
/// GOTO back to itself with the counter at `dec`/`inc`, a BTFSS/BTFSC +
/// GOTO back to itself on bit `b` of the ISR's tick counter (0x7F), a
/// BTFSC + GOTO forward, and with GIE off a poll of T0IF, which only the
/// TMR0 event raises. The fast path runs all the turns of such a loop that
/// start in the event window at once.
fn spin_body(dec: u8, inc: u8, b: u8) -> Vec<Insn> {
    let top = BODY + 6;
    vec![
        Movlw { k: dec },
        Movwf { f: 0x21 },
        Decfsz { f: 0x21, d: F }, // top + 2
        Goto { k: top + 2 },
        Movlw { k: inc },
        Movwf { f: 0x22 },
        Incfsz { f: 0x22, d: F }, // top + 6
        Goto { k: top + 6 },
        Btfss { f: 0x7F, b }, // top + 8: wait for bit b of the ticks set
        Goto { k: top + 8 },
        Btfsc { f: 0x7F, b }, // top + 10: then clear
        Goto { k: top + 10 },
        Btfss { f: 0x22, b: 0 }, // top + 12: clear (INCFSZ ended at 0)
        Goto { k: top + 14 },
        Bcf { f: 0x0B, b: 7 },   // GIE off: poll T0IF
        Btfss { f: 0x0B, b: 2 }, // top + 15
        Goto { k: top + 15 },
        Bcf { f: 0x0B, b: 2 },
        Incf { f: 0x23, d: F },
        Bsf { f: 0x0B, b: 7 },
    ]
}

/// The state of [`state`] plus the ticks and INTCON.
fn spin_state(m: &Mcu) -> (u64, u16, u8, u8, u8, u8, Vec<u8>, u8, u8) {
    let (c, pc, w, st, fsr, depth, ram) = state(m);
    (
        c,
        pc,
        w,
        st,
        fsr,
        depth,
        ram,
        m.peek(0x7F),
        m.peek(addr::INTCON),
    )
}

#[test]
fn spin_loops_and_polls_stop_like_single_steps() {
    // Stopped at every cycle: the TMR0 interrupt lands inside the spins and
    // polls, and the window ends on every turn's first and second cycle.
    let body = spin_body(0, 0xF0, 1);
    let (mut fast, mut observed) = chips(&body);
    let mut seen = Count::default();
    for limit in 1..4000 {
        fast.run_until(limit);
        observed.run_until_with(limit, &mut seen);
        assert_eq!(spin_state(&fast), spin_state(&observed), "at limit {limit}");
    }
    assert!(seen.irqs >= 8, "the interrupt must land inside the loops");
    assert!(fast.peek(0x23) >= 1, "the T0IF poll must have ended");
    // One long run against single steps.
    let (mut fast, mut observed) = chips(&body);
    fast.run_until(200_000);
    observed.run_until_with(200_000, &mut Count::default());
    assert_eq!(spin_state(&fast), spin_state(&observed));
    // A breakpoint mark on a poll's GOTO and on a spin's GOTO stops there
    // (the pair is unfused); the counter has turned once.
    let top = BODY + 6;
    let (mut m, _) = chips(&body);
    m.set_break_marks(&[top + 3]);
    assert_eq!(m.run_until(10_000), StopReason::Breakpoint(top + 3));
    assert_eq!(m.peek(0x21), 0xFF);
    let (mut m, _) = chips(&body);
    m.set_break_marks(&[top + 11]);
    assert_eq!(m.run_until(10_000), StopReason::Breakpoint(top + 11));
    assert_eq!(m.peek(0x7F) & 2, 2);
}

#[test]
fn spin_loops_and_polls_keep_the_counters() {
    // With the counters attached the spins run turn by turn: every word's
    // executions and cycles are the observed ones.
    let (mut fast, mut observed) = chips(&spin_body(3, 0xFE, 0));
    fast.enable_profile();
    observed.enable_profile();
    let mut truth = PerWord::default();
    for limit in [100u64, 777, 3000, 9000] {
        fast.run_until(limit);
        observed.run_until_with(limit, &mut truth);
    }
    let (f, o) = (
        fast.profile().unwrap().flat(),
        observed.profile().unwrap().flat(),
    );
    assert_eq!(fast.cycle(), observed.cycle());
    for a in 0..0x2000usize {
        assert_eq!(
            (f[a].count, f[a].cycles),
            (o[a].count, o[a].cycles),
            "word {a:#x}"
        );
        assert_eq!(o[a].count, truth.counts[a], "word {a:#x} vs the steps");
    }
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]
    /// Any counter start values and polled bit, stopped at irregular
    /// limits: the fast path ends where single steps do.
    #[test]
    fn spin_loops_and_polls_agree_with_single_steps(
        dec in any::<u8>(),
        inc in any::<u8>(),
        b in 0u8..3,
        strides in proptest::collection::vec(1u64..700, 40),
    ) {
        let (mut fast, mut observed) = chips(&spin_body(dec, inc, b));
        let mut limit = 0;
        for s in strides {
            limit += s;
            fast.run_until(limit);
            observed.run_until_with(limit, &mut Count::default());
            prop_assert_eq!(spin_state(&fast), spin_state(&observed), "at limit {}", limit);
        }
    }
}
