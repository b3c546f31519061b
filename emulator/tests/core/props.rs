//! Properties of the core against plain arithmetic models: the ALU flags
//! of ADDWF/ADDLW/SUBWF/SUBLW (exhaustively over all 65,536 operand pairs),
//! rotations through carry, skip instructions and their cycles, and random
//! straight-line programs checked against a small independent reference
//! model of W, RAM, C/DC/Z, PC and cycles.

use crate::model::Model;
use crate::util::*;
use picsim_emulator::isa::Insn::{self, *};
use picsim_emulator::isa::{encode, Dest};
use picsim_emulator::Mcu;
use proptest::prelude::*;

const R: u8 = 0x20;

// ------------------------------------------------------------------ models

/// `a + b + cin` in u16: (result, C, DC, Z) as STATUS bits.
fn add_model(a: u8, b: u8, cin: u16) -> (u8, u8) {
    let s = a as u16 + b as u16 + cin;
    let r = (s & 0xFF) as u8;
    let mut f = 0;
    if s > 0xFF {
        f |= C;
    }
    if (a as u16 & 0xF) + (b as u16 & 0xF) + cin > 0xF {
        f |= DC;
    }
    if r == 0 {
        f |= Z;
    }
    (r, f)
}

/// `a - b` as the ALU does it: a + !b + 1 (C = no borrow, DC = no digit
/// borrow).
fn sub_model(a: u8, b: u8) -> (u8, u8) {
    add_model(a, !b, 1)
}

/// A second, independent formulation of subtraction (signed i16 and nibble
/// comparison) to cross-check the model itself.
fn sub_model_signed(a: u8, b: u8) -> (u8, u8) {
    let d = a as i16 - b as i16;
    let r = d.rem_euclid(256) as u8;
    let mut f = 0;
    if d >= 0 {
        f |= C;
    }
    if (a & 0xF) as i16 - (b & 0xF) as i16 >= 0 {
        f |= DC;
    }
    if r == 0 {
        f |= Z;
    }
    (r, f)
}

#[test]
fn the_two_subtraction_models_agree() {
    for a in 0..=255u8 {
        for b in 0..=255u8 {
            assert_eq!(sub_model(a, b), sub_model_signed(a, b), "{a} - {b}");
        }
    }
}

// ------------------------------------------------------------------ exhaustive

/// addlw k at k, sublw k at 0x100 + k, for every k.
fn literal_chip() -> Mcu {
    let mut img = image_at(0, &[]);
    for k in 0..=255u8 {
        img.program[k as usize] = Some(encode(Addlw { k }));
        img.program[0x100 + k as usize] = Some(encode(Sublw { k }));
    }
    Mcu::new(&img, Default::default())
}

#[test]
fn addlw_exhaustive_all_pairs() {
    let mut m = literal_chip();
    for w in 0..=255u8 {
        // Start from every combination of stale flags (they must not leak).
        set_flags(&mut m, w);
        for k in 0..=255u8 {
            m.set_pc(k as u16);
            m.set_w(w);
            let c0 = m.cycle();
            let before = m.status();
            step(&mut m);
            let (r, f) = add_model(w, k, 0);
            assert_eq!(m.w(), r, "{w:#x} + {k:#x}");
            assert_eq!(m.status(), (before & !(C | DC | Z)) | f, "{w:#x} + {k:#x}");
            assert_eq!(m.cycle() - c0, 1);
            assert_eq!(m.pc(), k as u16 + 1);
        }
    }
}

#[test]
fn sublw_exhaustive_all_pairs() {
    let mut m = literal_chip();
    for w in 0..=255u8 {
        set_flags(&mut m, !w);
        for k in 0..=255u8 {
            m.set_pc(0x100 + k as u16);
            m.set_w(w);
            let c0 = m.cycle();
            let before = m.status();
            step(&mut m);
            let (r, f) = sub_model(k, w);
            assert_eq!(m.w(), r, "{k:#x} - {w:#x}");
            assert_eq!(m.status(), (before & !(C | DC | Z)) | f, "{k:#x} - {w:#x}");
            assert_eq!(m.cycle() - c0, 1);
            assert_eq!(m.pc(), 0x101 + k as u16);
        }
    }
}

#[test]
fn addwf_subwf_exhaustive_all_pairs_both_destinations() {
    let prog = [
        Addwf { f: R, d: Dest::W },
        Addwf { f: R, d: Dest::F },
        Subwf { f: R, d: Dest::W },
        Subwf { f: R, d: Dest::F },
    ];
    let mut m = chip(&prog);
    for a in 0..=255u8 {
        for w in 0..=255u8 {
            for (i, insn) in prog.iter().enumerate() {
                m.set_pc(i as u16);
                m.set_w(w);
                m.poke(R as u16, a);
                let c0 = m.cycle();
                let stale = m.status();
                step(&mut m);
                let (r, f) = if i < 2 {
                    add_model(a, w, 0)
                } else {
                    sub_model(a, w)
                };
                let (ew, ef) = if i % 2 == 0 { (r, a) } else { (w, r) };
                assert_eq!(
                    (m.w(), m.peek(R as u16)),
                    (ew, ef),
                    "{insn:?} f={a:#x} w={w:#x}"
                );
                assert_eq!(
                    m.status(),
                    (stale & !(C | DC | Z)) | f,
                    "{insn:?} f={a:#x} w={w:#x}"
                );
                assert_eq!(m.cycle() - c0, 1);
                assert_eq!(m.pc(), i as u16 + 1);
            }
        }
    }
}

#[test]
fn rlf_rrf_exhaustive_nine_bit_rotation() {
    let prog = [
        Rlf { f: R, d: Dest::W },
        Rlf { f: R, d: Dest::F },
        Rrf { f: R, d: Dest::W },
        Rrf { f: R, d: Dest::F },
    ];
    let mut m = chip(&prog);
    for v in 0..=255u8 {
        for other in 0..8u8 {
            // `other`: the initial C, DC, Z.
            for (i, _) in prog.iter().enumerate() {
                m.set_pc(i as u16);
                m.set_w(0x5A);
                m.poke(R as u16, v);
                set_flags(&mut m, other);
                let cin = (other & C) as u16;
                // The 9-bit register C:f rotated by one.
                let nine = ((cin << 8) | v as u16) as u32;
                let rot = if i < 2 {
                    ((nine << 1) | (nine >> 8)) & 0x1FF
                } else {
                    ((nine >> 1) | ((nine & 1) << 8)) & 0x1FF
                };
                let (r, cout) = ((rot & 0xFF) as u8, (rot >> 8) as u8);
                step(&mut m);
                let (ew, ef) = if i % 2 == 0 { (r, v) } else { (0x5A, r) };
                assert_eq!((m.w(), m.peek(R as u16)), (ew, ef), "#{i} v={v:#x} c={cin}");
                // C from the rotation; DC and Z untouched.
                assert_eq!(
                    flags(&m),
                    (other & (DC | Z)) | cout,
                    "#{i} v={v:#x} c={cin}"
                );
            }
        }
    }
}

// ------------------------------------------------------------------ proptest

proptest! {
    #![proptest_config(proptest_config(512))]

    #[test]
    fn prop_addwf_flags(a: u8, w: u8, stale in 0u8..8, d in dest()) {
        let mut m = chip(&[Addwf { f: R, d }]);
        m.set_w(w);
        m.poke(R as u16, a);
        set_flags(&mut m, stale);
        prop_assert_eq!(step(&mut m), 1);
        let (r, f) = add_model(a, w, 0);
        let (ew, ef) = if d == Dest::W { (r, a) } else { (w, r) };
        prop_assert_eq!(m.w(), ew);
        prop_assert_eq!(m.peek(R as u16), ef);
        prop_assert_eq!(m.status(), TOPD | f);
    }

    #[test]
    fn prop_subwf_flags(a: u8, w: u8, stale in 0u8..8, d in dest()) {
        let mut m = chip(&[Subwf { f: R, d }]);
        m.set_w(w);
        m.poke(R as u16, a);
        set_flags(&mut m, stale);
        prop_assert_eq!(step(&mut m), 1);
        let (r, f) = sub_model(a, w);
        let (ew, ef) = if d == Dest::W { (r, a) } else { (w, r) };
        prop_assert_eq!(m.w(), ew);
        prop_assert_eq!(m.peek(R as u16), ef);
        prop_assert_eq!(m.status(), TOPD | f);
    }

    #[test]
    fn prop_addlw_sublw_flags(k: u8, w: u8, stale in 0u8..8) {
        let mut m = chip(&[Addlw { k }, Sublw { k }]);
        m.set_w(w);
        set_flags(&mut m, stale);
        prop_assert_eq!(step(&mut m), 1);
        let (r, f) = add_model(w, k, 0);
        prop_assert_eq!(m.w(), r);
        prop_assert_eq!(m.status(), TOPD | f);
        m.set_w(w);
        prop_assert_eq!(step(&mut m), 1);
        let (r, f) = sub_model(k, w);
        prop_assert_eq!(m.w(), r);
        prop_assert_eq!(m.status(), TOPD | f);
    }

    #[test]
    fn prop_rlf_rrf_through_carry(v: u8, c: bool, z: bool, left: bool, d in dest()) {
        let insn = if left { Rlf { f: R, d } } else { Rrf { f: R, d } };
        let mut m = chip(&[insn]);
        m.set_w(0xC3);
        m.poke(R as u16, v);
        set_flags(&mut m, if c { C } else { 0 } | if z { Z } else { 0 });
        prop_assert_eq!(step(&mut m), 1);
        let nine = ((c as u16) << 8) | v as u16;
        let rot = if left { ((nine << 1) | (nine >> 8)) & 0x1FF } else { (nine >> 1) | ((nine & 1) << 8) };
        let r = rot as u8;
        let (ew, ef) = if d == Dest::W { (r, v) } else { (0xC3, r) };
        prop_assert_eq!(m.w(), ew);
        prop_assert_eq!(m.peek(R as u16), ef);
        prop_assert_eq!(m.status(), TOPD | (rot >> 8) as u8 | if z { Z } else { 0 });
    }

    #[test]
    fn prop_incfsz_decfsz_skip_and_cycles(v: u8, inc: bool, d in dest(), stale in 0u8..8) {
        let insn = if inc { Incfsz { f: R, d } } else { Decfsz { f: R, d } };
        let mut m = chip(&[insn, Movlw { k: 1 }, Movlw { k: 2 }]);
        m.set_w(0x77);
        m.poke(R as u16, v);
        set_flags(&mut m, stale);
        let r = if inc { v.wrapping_add(1) } else { v.wrapping_sub(1) };
        let skip = r == 0;
        prop_assert_eq!(step(&mut m), if skip { 2 } else { 1 });
        prop_assert_eq!(m.pc(), if skip { 2 } else { 1 });
        let (ew, ef) = if d == Dest::W { (r, v) } else { (0x77, r) };
        prop_assert_eq!(m.w(), ew);
        prop_assert_eq!(m.peek(R as u16), ef);
        prop_assert_eq!(m.status(), TOPD | stale, "no flags");
        prop_assert_eq!(step(&mut m), 1);
        prop_assert_eq!(m.w(), if skip { 2 } else { 1 });
    }

    #[test]
    fn prop_btfsc_btfss_skip_and_cycles(v: u8, b in 0u8..8, set: bool, stale in 0u8..8) {
        let insn = if set { Btfss { f: R, b } } else { Btfsc { f: R, b } };
        let mut m = chip(&[insn, Movlw { k: 1 }, Movlw { k: 2 }]);
        m.poke(R as u16, v);
        set_flags(&mut m, stale);
        let bit = v & (1 << b) != 0;
        let skip = bit == set;
        prop_assert_eq!(step(&mut m), if skip { 2 } else { 1 });
        prop_assert_eq!(m.pc(), if skip { 2 } else { 1 });
        prop_assert_eq!(m.peek(R as u16), v);
        prop_assert_eq!(m.status(), TOPD | stale);
        prop_assert_eq!(m.w(), 0);
    }
}

// ------------------------------------------------------------------ random programs

/// GPRs the random programs use (bank 0 and common RAM).
const FILES: [u8; 10] = [0x20, 0x21, 0x22, 0x23, 0x24, 0x25, 0x26, 0x27, 0x70, 0x7F];
const STATUS: u8 = 3;

fn gpr() -> impl Strategy<Value = u8> {
    prop::sample::select(FILES.to_vec())
}

fn insn() -> impl Strategy<Value = Insn> {
    prop_oneof![
        any::<u8>().prop_map(|k| Movlw { k }),
        gpr().prop_map(|f| Movwf { f }),
        (gpr(), dest()).prop_map(|(f, d)| Addwf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Subwf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Andwf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Iorwf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Xorwf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Comf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Incf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Decf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Movf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Swapf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Rlf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Rrf { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Incfsz { f, d }),
        (gpr(), dest()).prop_map(|(f, d)| Decfsz { f, d }),
        gpr().prop_map(|f| Clrf { f }),
        Just(Clrw),
        Just(Nop),
        any::<u8>().prop_map(|k| Addlw { k }),
        any::<u8>().prop_map(|k| Sublw { k }),
        any::<u8>().prop_map(|k| Andlw { k }),
        any::<u8>().prop_map(|k| Iorlw { k }),
        any::<u8>().prop_map(|k| Xorlw { k }),
        (gpr(), 0u8..8).prop_map(|(f, b)| Bcf { f, b }),
        (gpr(), 0u8..8).prop_map(|(f, b)| Bsf { f, b }),
        (gpr(), 0u8..8).prop_map(|(f, b)| Btfsc { f, b }),
        (gpr(), 0u8..8).prop_map(|(f, b)| Btfss { f, b }),
        // STATUS: test the flags, set/clear them, read them into W.
        (0u8..3).prop_map(|b| Btfsc { f: STATUS, b }),
        (0u8..3).prop_map(|b| Btfss { f: STATUS, b }),
        (0u8..3).prop_map(|b| Bcf { f: STATUS, b }),
        (0u8..3).prop_map(|b| Bsf { f: STATUS, b }),
        Just(Movf {
            f: STATUS,
            d: Dest::W
        }),
        Just(Swapf {
            f: STATUS,
            d: Dest::W
        }),
    ]
}

proptest! {
    #![proptest_config(proptest_config(1000))]

    #[test]
    fn prop_random_programs_match_the_reference_model(
        prog in prop::collection::vec(insn(), 1..48),
        w: u8,
        ram in prop::array::uniform10(any::<u8>()),
        init_flags in 0u8..8,
    ) {
        let mut model = Model::new(w, init_flags, false, 0);
        for (i, &f) in FILES.iter().enumerate() {
            model.mem[f as usize] = ram[i];
        }
        let mut model_cycles = 0;
        let mut padded = prog.clone();
        padded.extend([Nop, Nop]);
        let mut m = chip(&padded);
        m.set_w(w);
        for (i, &f) in FILES.iter().enumerate() {
            m.poke(f as u16, ram[i]);
        }
        set_flags(&mut m, init_flags);
        let c0 = m.cycle();
        let mut n = 0;
        while (model.pc as usize) < prog.len() {
            let insn = prog[model.pc as usize];
            let pc = model.pc;
            let cyc = model.exec(insn);
            model_cycles += cyc;
            n += 1;
            let got = step(&mut m);
            prop_assert_eq!(got, cyc, "cycles of #{} {:?} at {}", n, insn, pc);
            prop_assert_eq!(m.pc(), model.pc, "PC after {:?}", insn);
            prop_assert_eq!(m.w(), model.w, "W after {:?} at {}", insn, pc);
            prop_assert_eq!(m.status(), model.status(), "STATUS after {:?} at {}", insn, pc);
        }
        for &f in FILES.iter() {
            prop_assert_eq!(m.peek(f as u16), model.at(f as u16), "RAM {:#x}", f);
        }
        prop_assert_eq!(m.cycle() - c0, model_cycles);
        prop_assert!(n >= 1);
    }
}

#[test]
fn reference_model_sanity() {
    // The model itself on a known program: 0x0F + 0x01 with DC, then a skip.
    let mut model = Model::new(0, 0, false, 0);
    let prog = [
        Movlw { k: 0x0F },
        Movwf { f: 0x20 },
        Movlw { k: 0x01 },
        Addwf {
            f: 0x20,
            d: Dest::F,
        },
        Btfss { f: STATUS, b: 1 },
        Movlw { k: 0xEE },
        Decfsz {
            f: 0x21,
            d: Dest::F,
        },
        Nop,
    ];
    let mut total = 0;
    while (model.pc as usize) < prog.len() {
        total += model.exec(prog[model.pc as usize]);
    }
    assert_eq!(model.at(0x20), 0x10);
    assert!(model.dc && !model.c && !model.z);
    assert_eq!(model.w, 0x01);
    assert_eq!(model.at(0x21), 0xFF);
    assert_eq!(total, 4 + 2 + 1 + 1);
    // And the chip agrees.
    let mut m = chip(&prog);
    assert_eq!(steps(&mut m, 7), total);
    assert_eq!(m.peek(0x20), 0x10);
    assert_eq!(m.peek(0x21), 0xFF);
    assert_eq!(m.w(), 0x01);
    assert_eq!(flags(&m), DC);
}
