//! One test (or a few) per instruction of the mid-range set (DS39582 §15,
//! Table 15-2; DS33023 §29): result, destination, flags, PC and cycles.

use crate::util::*;
use picsim_emulator::isa::Insn::{self, *};
use picsim_emulator::{Mcu, Warning};

const R: u8 = 0x20; // a GPR in bank 0
const ALL: u8 = C | DC | Z;

/// Run `insn` once at 0 with W = `w`, flags = `fl`, RAM[0x20] = `v`.
/// Returns the chip and the cycles taken.
fn one(insn: Insn, w: u8, fl: u8, v: u8) -> (Mcu, u64) {
    let mut m = chip(&[insn, Nop, Nop]);
    m.set_w(w);
    set_flags(&mut m, fl);
    m.poke(R as u16, v);
    let c = step_checked(&mut m);
    (m, c)
}

/// Assert W, RAM[0x20], flags, PC and cycles after `one`.
#[track_caller]
fn check(r: (Mcu, u64), w: u8, f: u8, fl: u8, pc: u16, cycles: u64) {
    let (m, c) = r;
    assert_eq!(m.w(), w, "W");
    assert_eq!(m.peek(R as u16), f, "f");
    assert_eq!(flags(&m), fl, "flags C|DC|Z = {:03b}", flags(&m));
    assert_eq!(m.status() & !ALL, TOPD, "STATUS upper bits");
    assert_eq!(m.pc(), pc, "PC");
    assert_eq!(c, cycles, "cycles");
}

// ---------------------------------------------------------------- ADDWF

#[test]
fn addwf_plain_both_destinations() {
    check(
        one(Addwf { f: R, d: W }, 0x12, ALL, 0x34),
        0x46,
        0x34,
        0,
        1,
        1,
    );
    check(
        one(Addwf { f: R, d: F }, 0x12, ALL, 0x34),
        0x12,
        0x46,
        0,
        1,
        1,
    );
}

#[test]
fn addwf_carry_digit_carry_zero() {
    // Carry out of bit 7 only.
    check(
        one(Addwf { f: R, d: W }, 0xF0, 0, 0x20),
        0x10,
        0x20,
        C,
        1,
        1,
    );
    // Digit carry only (0x08 + 0x08).
    check(
        one(Addwf { f: R, d: F }, 0x08, 0, 0x08),
        0x08,
        0x10,
        DC,
        1,
        1,
    );
    // 0x80 + 0x80 = 0x100: Z and C, no DC.
    check(
        one(Addwf { f: R, d: F }, 0x80, 0, 0x80),
        0x80,
        0x00,
        C | Z,
        1,
        1,
    );
    // 0xFF + 0x01: all three.
    check(
        one(Addwf { f: R, d: W }, 0x01, 0, 0xFF),
        0x00,
        0xFF,
        C | DC | Z,
        1,
        1,
    );
    // 0x0F + 0x01 = 0x10: DC; 0xF8 + 0x08 = 0x100 -> C, DC, Z
    check(
        one(Addwf { f: R, d: W }, 0x01, C | Z, 0x0F),
        0x10,
        0x0F,
        DC,
        1,
        1,
    );
    check(
        one(Addwf { f: R, d: W }, 0x08, 0, 0xF8),
        0x00,
        0xF8,
        C | DC | Z,
        1,
        1,
    );
}

// ---------------------------------------------------------------- logic

#[test]
fn andwf_sets_only_z() {
    check(
        one(Andwf { f: R, d: W }, 0xF0, C | DC, 0x3C),
        0x30,
        0x3C,
        C | DC,
        1,
        1,
    );
    check(
        one(Andwf { f: R, d: F }, 0xF0, C | DC, 0x0F),
        0xF0,
        0x00,
        C | DC | Z,
        1,
        1,
    );
    check(
        one(Andwf { f: R, d: F }, 0xFF, Z, 0x81),
        0xFF,
        0x81,
        0,
        1,
        1,
    );
}

#[test]
fn iorwf_sets_only_z() {
    check(
        one(Iorwf { f: R, d: W }, 0xF0, C, 0x0C),
        0xFC,
        0x0C,
        C,
        1,
        1,
    );
    check(
        one(Iorwf { f: R, d: F }, 0x00, DC, 0x00),
        0x00,
        0x00,
        DC | Z,
        1,
        1,
    );
    check(
        one(Iorwf { f: R, d: F }, 0x01, Z, 0x80),
        0x01,
        0x81,
        0,
        1,
        1,
    );
}

#[test]
fn xorwf_sets_only_z() {
    check(
        one(Xorwf { f: R, d: W }, 0xFF, C, 0x0F),
        0xF0,
        0x0F,
        C,
        1,
        1,
    );
    check(
        one(Xorwf { f: R, d: F }, 0x5A, DC, 0x5A),
        0x5A,
        0x00,
        DC | Z,
        1,
        1,
    );
}

#[test]
fn comf_both_destinations() {
    check(
        one(Comf { f: R, d: W }, 0x00, C | DC, 0x5A),
        0xA5,
        0x5A,
        C | DC,
        1,
        1,
    );
    check(one(Comf { f: R, d: F }, 0x11, 0, 0xFF), 0x11, 0x00, Z, 1, 1);
    check(one(Comf { f: R, d: F }, 0x11, Z, 0x00), 0x11, 0xFF, 0, 1, 1);
}

// ---------------------------------------------------------------- CLRF / CLRW

#[test]
fn clrf_clears_and_sets_z_only() {
    check(
        one(Clrf { f: R }, 0x77, C | DC, 0xAB),
        0x77,
        0x00,
        C | DC | Z,
        1,
        1,
    );
    check(one(Clrf { f: R }, 0x77, 0, 0x00), 0x77, 0x00, Z, 1, 1);
}

#[test]
fn clrw_clears_w_and_sets_z_only() {
    check(one(Clrw, 0x77, C | DC, 0xAB), 0x00, 0xAB, C | DC | Z, 1, 1);
    check(one(Clrw, 0x00, 0, 0xAB), 0x00, 0xAB, Z, 1, 1);
}

// ---------------------------------------------------------------- INCF / DECF

#[test]
fn incf_z_only_no_carry() {
    check(one(Incf { f: R, d: W }, 0, 0, 0x41), 0x42, 0x41, 0, 1, 1);
    check(one(Incf { f: R, d: F }, 0, Z, 0x41), 0x00, 0x42, 0, 1, 1);
    // 0xFF + 1 = 0: Z, but C and DC untouched (both ways).
    check(one(Incf { f: R, d: F }, 0, 0, 0xFF), 0x00, 0x00, Z, 1, 1);
    check(
        one(Incf { f: R, d: W }, 9, C | DC, 0xFF),
        0x00,
        0xFF,
        C | DC | Z,
        1,
        1,
    );
    check(
        one(Incf { f: R, d: F }, 9, C | DC, 0x0F),
        9,
        0x10,
        C | DC,
        1,
        1,
    );
}

#[test]
fn decf_z_only_no_borrow() {
    check(one(Decf { f: R, d: W }, 0, 0, 0x41), 0x40, 0x41, 0, 1, 1);
    check(
        one(Decf { f: R, d: F }, 0, C | DC, 0x01),
        0x00,
        0x00,
        C | DC | Z,
        1,
        1,
    );
    // 0 - 1 wraps to 0xFF: C (borrow) untouched.
    check(
        one(Decf { f: R, d: F }, 0, Z | C, 0x00),
        0x00,
        0xFF,
        C,
        1,
        1,
    );
    check(one(Decf { f: R, d: W }, 0, 0, 0x10), 0x0F, 0x10, 0, 1, 1);
}

// ---------------------------------------------------------------- INCFSZ / DECFSZ

#[test]
fn decfsz_not_taken_and_taken() {
    // 2 -> 1: no skip, 1 cycle, PC + 1; flags untouched (Z set stays set).
    check(one(Decfsz { f: R, d: F }, 0x55, Z, 2), 0x55, 1, Z, 1, 1);
    // 1 -> 0: skip, 2 cycles, PC + 2; Z not set by the zero result.
    check(one(Decfsz { f: R, d: F }, 0x55, 0, 1), 0x55, 0, 0, 2, 2);
    // d = W: the register is untouched.
    check(one(Decfsz { f: R, d: W }, 0x55, C, 1), 0, 1, C, 2, 2);
    check(one(Decfsz { f: R, d: W }, 0x55, C, 0), 0xFF, 0, C, 1, 1);
}

#[test]
fn incfsz_not_taken_and_taken() {
    check(
        one(Incfsz { f: R, d: F }, 0x55, DC, 0xFE),
        0x55,
        0xFF,
        DC,
        1,
        1,
    );
    check(
        one(Incfsz { f: R, d: F }, 0x55, 0, 0xFF),
        0x55,
        0x00,
        0,
        2,
        2,
    );
    check(
        one(Incfsz { f: R, d: W }, 0x55, C, 0xFF),
        0x00,
        0xFF,
        C,
        2,
        2,
    );
    check(
        one(Incfsz { f: R, d: W }, 0x55, Z, 0x00),
        0x01,
        0x00,
        Z,
        1,
        1,
    );
}

#[test]
fn skip_over_a_goto_does_not_execute_it() {
    // decfsz; goto 0x100; movlw 1: the GOTO is skipped (2 cycles total),
    // then MOVLW runs.
    let mut m = chip(&[Decfsz { f: R, d: F }, Goto { k: 0x100 }, Movlw { k: 1 }]);
    m.poke(R as u16, 1);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 2);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 1);
    assert_eq!(m.cycle(), 3);
    // Not taken: the GOTO runs (2 cycles).
    let mut m = chip(&[Decfsz { f: R, d: F }, Goto { k: 0x100 }, Movlw { k: 1 }]);
    m.poke(R as u16, 2);
    assert_eq!(step(&mut m), 1);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x100);
    assert_eq!(m.cycle(), 3);
}

// ---------------------------------------------------------------- MOVF / MOVWF

#[test]
fn movf_sets_z_both_destinations() {
    check(
        one(Movf { f: R, d: W }, 0x11, C | DC | Z, 0x80),
        0x80,
        0x80,
        C | DC,
        1,
        1,
    );
    check(one(Movf { f: R, d: W }, 0x11, 0, 0x00), 0x00, 0x00, Z, 1, 1);
    // movf f,f: a test for zero, the register keeps its value.
    check(one(Movf { f: R, d: F }, 0x11, 0, 0x00), 0x11, 0x00, Z, 1, 1);
    check(one(Movf { f: R, d: F }, 0x11, Z, 0x42), 0x11, 0x42, 0, 1, 1);
}

#[test]
fn movwf_no_flags() {
    check(one(Movwf { f: R }, 0x00, 0, 0x99), 0x00, 0x00, 0, 1, 1);
    check(one(Movwf { f: R }, 0xA5, ALL, 0x00), 0xA5, 0xA5, ALL, 1, 1);
}

// ---------------------------------------------------------------- NOP

#[test]
fn nop_changes_only_pc_and_cycle() {
    check(one(Nop, 0x3C, C | Z, 0x5A), 0x3C, 0x5A, C | Z, 1, 1);
    // The alternative NOP encodings 0x0020, 0x0040, 0x0060.
    for w in [0x0020u16, 0x0040, 0x0060] {
        let ins = picsim_emulator::isa::decode(w);
        assert_eq!(ins, Nop);
    }
}

// ---------------------------------------------------------------- RLF / RRF

#[test]
fn rlf_rotates_through_carry_leaves_z() {
    // 0x80 with C=0: -> 0x00, C=1, Z untouched (stays clear!).
    check(one(Rlf { f: R, d: F }, 0, 0, 0x80), 0, 0x00, C, 1, 1);
    // 0x41 with C=1 -> 0x83, C=0; Z and DC kept.
    check(
        one(Rlf { f: R, d: W }, 0, C | Z | DC, 0x41),
        0x83,
        0x41,
        Z | DC,
        1,
        1,
    );
    check(one(Rlf { f: R, d: F }, 7, C, 0xFF), 7, 0xFF, C, 1, 1);
}

#[test]
fn rrf_rotates_through_carry_leaves_z() {
    check(one(Rrf { f: R, d: F }, 0, 0, 0x01), 0, 0x00, C, 1, 1);
    check(one(Rrf { f: R, d: W }, 0, C | Z, 0x82), 0xC1, 0x82, Z, 1, 1);
    check(one(Rrf { f: R, d: F }, 0, C | DC, 0x00), 0, 0x80, DC, 1, 1);
}

// ---------------------------------------------------------------- SUBWF

#[test]
fn subwf_no_borrow_and_borrow() {
    // f - W. 5 - 3 = 2: C = 1 (no borrow), DC = 1 (no digit borrow).
    check(one(Subwf { f: R, d: W }, 3, 0, 5), 2, 5, C | DC, 1, 1);
    // 3 - 5 = 0xFE: borrow, digit borrow: C = 0, DC = 0.
    check(one(Subwf { f: R, d: F }, 5, ALL, 3), 5, 0xFE, 0, 1, 1);
    // Equal: 0, Z, C = DC = 1.
    check(
        one(Subwf { f: R, d: F }, 0x42, 0, 0x42),
        0x42,
        0,
        C | DC | Z,
        1,
        1,
    );
    // 0x10 - 0x01 = 0x0F: no borrow, but a digit borrow.
    check(
        one(Subwf { f: R, d: W }, 0x01, DC, 0x10),
        0x0F,
        0x10,
        C,
        1,
        1,
    );
    // 0x01 - 0x10 = 0xF1: borrow, no digit borrow.
    check(
        one(Subwf { f: R, d: W }, 0x10, C, 0x01),
        0xF1,
        0x01,
        DC,
        1,
        1,
    );
    // x - 0 = x: C = 1, DC = 1.
    check(
        one(Subwf { f: R, d: W }, 0x00, 0, 0x00),
        0x00,
        0x00,
        C | DC | Z,
        1,
        1,
    );
}

// ---------------------------------------------------------------- SWAPF

#[test]
fn swapf_no_flags() {
    check(one(Swapf { f: R, d: W }, 0, 0, 0xA5), 0x5A, 0xA5, 0, 1, 1);
    check(one(Swapf { f: R, d: F }, 0, ALL, 0x0F), 0, 0xF0, ALL, 1, 1);
    check(one(Swapf { f: R, d: F }, 0, 0, 0x00), 0, 0x00, 0, 1, 1);
}

// ---------------------------------------------------------------- BCF / BSF

#[test]
fn bcf_bsf_every_bit_no_flags() {
    for b in 0..8u8 {
        check(
            one(Bcf { f: R, b }, 0x11, ALL, 0xFF),
            0x11,
            !(1 << b),
            ALL,
            1,
            1,
        );
        check(one(Bsf { f: R, b }, 0x11, 0, 0x00), 0x11, 1 << b, 0, 1, 1);
        check(one(Bsf { f: R, b }, 0x11, 0, 1 << b), 0x11, 1 << b, 0, 1, 1);
    }
}

#[test]
fn bsf_bcf_on_status_switch_banks_and_flags() {
    let mut m = chip(&[
        Bsf { f: 3, b: 5 },
        Movwf { f: R },
        Bcf { f: 3, b: 5 },
        Bsf { f: 3, b: 0 },
        Bcf { f: 3, b: 4 }, // TO is read-only
    ]);
    m.set_w(0x9C);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.status(), TOPD | RP0);
    step(&mut m);
    assert_eq!(m.peek(0xA0), 0x9C);
    assert_eq!(m.peek(0x20), 0x00);
    step(&mut m);
    step(&mut m);
    assert_eq!(m.status(), TOPD | C);
    step(&mut m);
    assert_eq!(m.status(), TOPD | C, "bcf STATUS,TO must not clear TO");
}

// ---------------------------------------------------------------- BTFSC / BTFSS

#[test]
fn btfsc_both_ways_every_bit() {
    for b in 0..8u8 {
        // Bit clear: skip (2 cycles, PC + 2).
        check(
            one(Btfsc { f: R, b }, 0, 0, !(1 << b)),
            0,
            !(1 << b),
            0,
            2,
            2,
        );
        // Bit set: no skip.
        check(one(Btfsc { f: R, b }, 0, Z, 1 << b), 0, 1 << b, Z, 1, 1);
    }
}

#[test]
fn btfss_both_ways_every_bit() {
    for b in 0..8u8 {
        check(one(Btfss { f: R, b }, 0, 0, 1 << b), 0, 1 << b, 0, 2, 2);
        check(
            one(Btfss { f: R, b }, 0, C, !(1 << b)),
            0,
            !(1 << b),
            C,
            1,
            1,
        );
    }
}

#[test]
fn btfss_on_status_z_after_an_alu_op() {
    // movlw 0; iorlw 0 (Z=1); btfss STATUS,Z (taken); movlw 1; movlw 2
    let mut m = chip(&[
        Movlw { k: 0 },
        Iorlw { k: 0 },
        Btfss { f: 3, b: 2 },
        Movlw { k: 1 },
        Movlw { k: 2 },
    ]);
    assert_eq!(steps(&mut m, 3), 4);
    assert_eq!(m.pc(), 4);
    step(&mut m);
    assert_eq!(m.w(), 2);
}

// ---------------------------------------------------------------- literals

#[test]
fn addlw_flags() {
    check(one(Addlw { k: 0x34 }, 0x12, ALL, 0), 0x46, 0, 0, 1, 1);
    check(one(Addlw { k: 0x0F }, 0x01, 0, 0), 0x10, 0, DC, 1, 1);
    check(one(Addlw { k: 0xF0 }, 0x20, 0, 0), 0x10, 0, C, 1, 1);
    check(
        one(Addlw { k: 0x01 }, 0xFF, 0, 0),
        0x00,
        0,
        C | DC | Z,
        1,
        1,
    );
    check(one(Addlw { k: 0x80 }, 0x80, 0, 0), 0x00, 0, C | Z, 1, 1);
}

#[test]
fn sublw_is_k_minus_w() {
    // k - W: 2 - 1 = 1, C = 1, DC = 1.
    check(one(Sublw { k: 2 }, 1, 0, 0), 1, 0, C | DC, 1, 1);
    // 2 - 2 = 0: Z, C, DC.
    check(one(Sublw { k: 2 }, 2, 0, 0), 0, 0, C | DC | Z, 1, 1);
    // 2 - 3 = 0xFF: borrow (C = 0), digit borrow (DC = 0).
    check(one(Sublw { k: 2 }, 3, ALL, 0), 0xFF, 0, 0, 1, 1);
    // 0x10 - 0x01 = 0x0F: C = 1, DC = 0.
    check(one(Sublw { k: 0x10 }, 0x01, 0, 0), 0x0F, 0, C, 1, 1);
    // 0x00 - 0x80 = 0x80: borrow, no digit borrow.
    check(one(Sublw { k: 0x00 }, 0x80, 0, 0), 0x80, 0, DC, 1, 1);
}

#[test]
fn andlw_iorlw_xorlw_z_only() {
    check(
        one(Andlw { k: 0x0F }, 0x3C, C | DC, 0),
        0x0C,
        0,
        C | DC,
        1,
        1,
    );
    check(one(Andlw { k: 0x0F }, 0xF0, 0, 0), 0x00, 0, Z, 1, 1);
    check(one(Iorlw { k: 0x00 }, 0x00, C, 0), 0x00, 0, C | Z, 1, 1);
    check(one(Iorlw { k: 0x81 }, 0x18, Z, 0), 0x99, 0, 0, 1, 1);
    check(one(Xorlw { k: 0xFF }, 0xFF, DC, 0), 0x00, 0, DC | Z, 1, 1);
    check(one(Xorlw { k: 0xFF }, 0x0F, Z, 0), 0xF0, 0, 0, 1, 1);
}

#[test]
fn movlw_no_flags() {
    check(one(Movlw { k: 0x00 }, 0x55, 0, 0), 0x00, 0, 0, 1, 1);
    check(one(Movlw { k: 0xC3 }, 0x55, ALL, 0), 0xC3, 0, ALL, 1, 1);
}

// ---------------------------------------------------------------- CALL / GOTO / RETURN / RETLW / RETFIE

#[test]
fn goto_two_cycles_and_page_bits() {
    let mut m = chip(&[Goto { k: 0x7FF }]);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x7FF);
    assert_eq!(flags(&m), 0);
    // PCLATH<4:3> = 11 (and <2:0> ignored): page 3.
    for (pclath, target) in [
        (0x08u8, 0x0800u16 | 0x123),
        (0x10, 0x1000 | 0x123),
        (0x18, 0x1800 | 0x123),
        (0x07, 0x123),
        (0x1F, 0x1923),
    ] {
        let mut m = chip(&[Goto { k: 0x123 }]);
        m.poke(addr::PCLATH, pclath);
        assert_eq!(step(&mut m), 2);
        assert_eq!(m.pc(), target, "PCLATH {pclath:#x}");
        assert_eq!(m.peek(addr::PCLATH), pclath, "GOTO leaves PCLATH");
    }
}

#[test]
fn call_pushes_return_address_and_uses_page_bits() {
    let mut m = chip_at(0x0345, &[Call { k: 0x0456 }]);
    m.poke(addr::PCLATH, 0x18);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x1C56);
    assert_eq!(m.stack_depth(), 1);
    assert_eq!(m.stack_pointer(), 1);
    assert_eq!(m.stack_slots()[0], 0x0346);
    assert_eq!(m.stack_overflows(), 0);
}

#[test]
fn return_pops_and_takes_two_cycles() {
    // 0: call 0x10; 1: movlw 0x11 ... 0x10: movlw 0x22; 0x11: return
    let mut m = chip_blocks(&[
        (0, &[Call { k: 0x10 }, Movlw { k: 0x11 }]),
        (0x10, &[Movlw { k: 0x22 }, Return]),
    ]);
    assert_eq!(step(&mut m), 2);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 0x22);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 1);
    assert_eq!(m.stack_depth(), 0);
    assert_eq!(m.stack_pointer(), 0);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 0x11);
    assert_eq!(m.cycle(), 6);
    assert!(m.warnings().is_empty());
}

#[test]
fn return_returns_across_pages_ignoring_pclath() {
    // A return address in page 3 comes back whole; PCLATH is not used.
    let mut m = chip_blocks(&[(0x1800, &[Call { k: 0x10 }]), (0x1810, &[Return])]);
    m.set_pc(0x1800);
    m.poke(addr::PCLATH, 0x18);
    step(&mut m);
    assert_eq!(m.pc(), 0x1810);
    m.poke(addr::PCLATH, 0x00);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x1801);
}

#[test]
fn retlw_loads_w_and_returns() {
    let mut m = chip_blocks(&[(0, &[Call { k: 0x20 }]), (0x20, &[Retlw { k: 0xA7 }])]);
    set_flags(&mut m, Z | C);
    assert_eq!(step(&mut m), 2);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.w(), 0xA7);
    assert_eq!(m.pc(), 1);
    assert_eq!(m.stack_depth(), 0);
    assert_eq!(flags(&m), Z | C, "RETLW affects no flags");
    // retlw 0 does not set Z either.
    let mut m = chip_blocks(&[(0, &[Call { k: 0x20 }]), (0x20, &[Retlw { k: 0 }])]);
    m.set_w(5);
    steps(&mut m, 2);
    assert_eq!(m.w(), 0);
    assert_eq!(flags(&m), 0);
}

#[test]
fn retfie_pops_and_sets_gie() {
    let mut m = chip_blocks(&[(0, &[Call { k: 0x30 }, Nop]), (0x30, &[Retfie])]);
    m.poke(addr::INTCON, 0x40);
    step(&mut m);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 1);
    assert_eq!(m.peek(addr::INTCON), 0xC0);
    assert_eq!(m.stack_depth(), 0);
    assert_eq!(flags(&m), 0);
}

#[test]
fn interrupt_then_retfie_round_trip() {
    // INTF and INTE set with GIE: the interrupt vectors to 4 with GIE
    // cleared; RETFIE returns and sets GIE again.
    let mut m = chip_blocks(&[(0, &[Nop, Nop, Nop]), (4, &[Bcf { f: 0x0B, b: 1 }, Retfie])]);
    m.poke(addr::INTCON, 0x80 | 0x10);
    step(&mut m);
    m.poke(addr::INTCON, 0x80 | 0x10 | 0x02);
    let mut n = Count::default();
    let c = m.cycle();
    // nop at 1 completes, then 2 interrupt cycles.
    m.run_until_with(c + 3, &mut n);
    assert_eq!(n.irqs, 1);
    assert_eq!(m.cycle(), c + 3);
    assert_eq!(
        n.last,
        Some(picsim_emulator::Step::Interrupt {
            cycle: c + 1,
            ret: 2
        })
    );
    assert_eq!(m.pc(), 4);
    assert_eq!(m.peek(addr::INTCON), 0x12, "GIE cleared on entry");
    assert_eq!(m.stack_depth(), 1);
    assert_eq!(step(&mut m), 1);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 2);
    assert_eq!(m.stack_depth(), 0);
    assert_eq!(
        m.peek(addr::INTCON),
        0x90,
        "RETFIE sets GIE, INTF cleared by the ISR"
    );
    // No second interrupt: the next instruction runs at 2.
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.pc(), 3);
}

// ---------------------------------------------------------------- CLRWDT / SLEEP

#[test]
fn clrwdt_sets_to_and_pd() {
    let mut m = chip(&[Clrwdt]);
    m.poke(addr::STATUS, C | Z);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.status(), TOPD | C | Z);
    assert_eq!(m.pc(), 1);
}

#[test]
fn sleep_clears_pd_sets_to() {
    let mut m = chip(&[Sleep, Nop]);
    m.poke(addr::STATUS, PD | C);
    let c = m.cycle();
    m.run_until(c + 1);
    assert!(m.is_asleep());
    assert_eq!(m.status(), TO | C);
    assert_eq!(m.pc(), 1);
    assert_eq!(m.cycle(), c + 1);
}

// ---------------------------------------------------------------- OPTION / TRIS / reserved

#[test]
fn option_loads_option_reg_from_w() {
    let mut m = chip(&[Option]);
    m.set_w(0x47);
    set_flags(&mut m, Z);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.peek(addr::OPTION_REG), 0x47);
    assert_eq!(m.peek(0x181), 0x47);
    assert_eq!(flags(&m), Z);
    assert_eq!(m.w(), 0x47);
}

#[test]
fn tris_loads_trisa_b_c() {
    let mut m = chip(&[Tris { f: 5 }, Tris { f: 6 }, Tris { f: 7 }]);
    m.set_w(0x00);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.peek(addr::TRISA), 0x00);
    assert_eq!(m.peek(addr::TRISB), 0xFF);
    m.set_w(0x5A);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.peek(addr::TRISB), 0x5A);
    assert_eq!(m.peek(0x186), 0x5A);
    assert_eq!(m.peek(addr::TRISC), 0xFF);
    m.set_w(0x0F);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.peek(addr::TRISC), 0x0F);
    assert_eq!(m.peek(addr::TRISA), 0x00);
    assert_eq!(m.peek(addr::TRISD), 0xFF);
    assert_eq!(m.pc(), 3);
    // TRIS 5 with W = 0xFF: TRISA has 6 bits.
    let mut m = chip(&[Tris { f: 5 }]);
    m.poke(addr::TRISA, 0x00);
    m.set_w(0xFF);
    step(&mut m);
    assert_eq!(m.peek(addr::TRISA), 0x3F);
}

#[test]
fn reserved_words_run_as_one_cycle_nops() {
    for word in [
        0x0001u16, 0x0007, 0x000A, 0x0061, 0x0068, 0x007F, 0x3B00, 0x3B12, 0x3BFF,
    ] {
        let ins = picsim_emulator::isa::decode(word);
        assert_eq!(ins, Reserved(word));
        let (m, c) = one(ins, 0x3C, C | Z, 0x5A);
        assert_eq!(c, 1, "{word:#06x}");
        assert_eq!(m.pc(), 1);
        assert_eq!(m.w(), 0x3C);
        assert_eq!(m.status(), TOPD | C | Z);
        assert_eq!(m.peek(R as u16), 0x5A);
        assert_eq!(m.stack_depth(), 0);
    }
}

#[test]
fn erased_words_execute_as_addlw_ff() {
    // An empty image: every word is 0x3FFF = addlw 0xff.
    let mut m = chip(&[]);
    assert_eq!(m.program_word(0), 0x3FFF);
    m.set_w(0x01);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 0x00);
    assert_eq!(flags(&m), C | DC | Z);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 0xFF);
    assert_eq!(flags(&m), 0);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 0xFE);
    assert_eq!(flags(&m), C | DC);
    assert_eq!(m.pc(), 3);
    // 100 cycles of erased flash: W = 0xFE - 100.
    let c = m.cycle();
    m.run_until(c + 100);
    assert_eq!(m.cycle(), c + 100);
    assert_eq!(m.w(), 0xFEu8.wrapping_sub(100));
    assert_eq!(m.pc(), 103);
}

// ---------------------------------------------------------------- PCL

#[test]
fn pcl_read_is_low_byte_of_pc_plus_1() {
    let mut m = chip_at(0x0123, &[Movf { f: 2, d: W }, Movf { f: 2, d: W }]);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 0x24);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 0x25);
    // At 0x1FF: PC + 1 = 0x200 -> 0x00 (and Z).
    let mut m = chip_at(0x01FF, &[Movf { f: 2, d: W }]);
    m.set_w(9);
    step(&mut m);
    assert_eq!(m.w(), 0x00);
    assert_eq!(flags(&m), Z);
}

#[test]
fn pcl_write_jumps_to_pclath_and_costs_two_cycles() {
    let mut m = chip(&[Movwf { f: 2 }]);
    m.poke(addr::PCLATH, 0x05);
    m.set_w(0x10);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x0510);
    // PCLATH<4:0> all used (unlike GOTO).
    let mut m = chip(&[Movwf { f: 2 }]);
    m.poke(addr::PCLATH, 0x1F);
    m.set_w(0xFF);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x1FFF);
    // A bit instruction on PCL also writes it: bsf PCL,7 at 0x0005 -> PC+1 =
    // 6 | 0x80.
    let mut m = chip_at(5, &[Bsf { f: 2, b: 7 }]);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x0086);
    // clrf PCL at 0x0234 with PCLATH=2 -> 0x0200; Z set.
    let mut m = chip_at(0x0234, &[Clrf { f: 2 }]);
    m.poke(addr::PCLATH, 2);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x0200);
    assert_eq!(flags(&m), Z);
    // The instruction after a PCL write costs its normal cycles again.
    let mut m = chip_blocks(&[(0, &[Movwf { f: 2 }]), (0x40, &[Nop, Nop])]);
    m.set_w(0x40);
    assert_eq!(step(&mut m), 2);
    assert_eq!(step(&mut m), 1);
    assert_eq!(step(&mut m), 1);
}

#[test]
fn computed_goto_table_with_addwf_pcl() {
    // main: movlw i; call table; (done)
    // table at 0x0100: addwf PCL,f; retlw 'a'; retlw 'b'; retlw 'c'; retlw 'd'
    let table: &[Insn] = &[
        Addwf { f: 2, d: F },
        Retlw { k: b'a' },
        Retlw { k: b'b' },
        Retlw { k: b'c' },
        Retlw { k: b'd' },
    ];
    for i in 0..4u8 {
        let mut m = chip_blocks(&[
            (0, &[Movlw { k: i }, Call { k: 0x100 }, Nop]),
            (0x100, table),
        ]);
        m.poke(addr::PCLATH, 0x01);
        set_flags(&mut m, ALL);
        assert_eq!(step(&mut m), 1);
        assert_eq!(step(&mut m), 2);
        // addwf PCL,f: PCL reads 0x01 (PC + 1), + i -> 0x0101 + i; 2 cycles.
        assert_eq!(step(&mut m), 2);
        assert_eq!(m.pc(), 0x0101 + i as u16);
        // Flags by the addition 0x01 + i (no C, no DC, no Z).
        assert_eq!(flags(&m), 0);
        assert_eq!(step(&mut m), 2);
        assert_eq!(m.w(), b'a' + i);
        assert_eq!(m.pc(), 2);
        assert_eq!(m.cycle(), 7);
    }
}

#[test]
fn computed_goto_across_a_256_word_boundary_needs_pclath() {
    // addwf PCL,f at 0x01FE with W=3: PCL reads 0xFF, + 3 = 0x02 with C;
    // PCLATH=1 -> 0x0102 (the table "wraps" within the page; C set).
    let mut m = chip_at(0x01FE, &[Addwf { f: 2, d: F }]);
    m.poke(addr::PCLATH, 0x01);
    m.set_w(3);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x0102);
    assert_eq!(flags(&m), C | DC);
}

// ---------------------------------------------------------------- PC wrap

#[test]
fn pc_wraps_at_end_of_program_memory() {
    let mut m = chip_at(0x1FFF, &[Movlw { k: 1 }]);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.pc(), 0x0000);
    assert_eq!(m.w(), 1);
    // A taken skip at 0x1FFF lands on 0x0001.
    let mut m = chip_at(0x1FFF, &[Btfss { f: 3, b: 3 }]); // PD = 1
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x0001);
    // A taken skip at 0x1FFE lands on 0x0000.
    let mut m = chip_at(0x1FFE, &[Btfsc { f: 3, b: 0 }]); // C = 0
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x0000);
    // CALL at 0x1FFF pushes 0x0000.
    let mut m = chip_at(0x1FFF, &[Call { k: 0x10 }]);
    step(&mut m);
    assert_eq!(m.stack_slots()[0], 0x0000);
    assert_eq!(m.pc(), 0x0010);
}

#[test]
fn pc_wraps_inside_one_run() {
    // The wrap costs no cycle and is no instruction: one run of 4 cycles
    // executes 0x1FFE, 0x1FFF (a taken skip over 0x0000), 0x0001.
    let program: &[(u16, &[Insn])] = &[
        (0x1FFE, &[Movlw { k: 1 }, Btfss { f: 3, b: 3 }]), // PD = 1: skip
        (0x0000, &[Addlw { k: 0x10 }, Addlw { k: 1 }, Goto { k: 2 }]),
    ];
    for observed in [false, true] {
        let mut m = chip_blocks(program);
        m.set_pc(0x1FFE);
        let mut n = Count::default();
        if observed {
            m.run_until_with(4, &mut n);
            assert_eq!(n.insns, 3);
        } else {
            m.run_until(4);
        }
        assert_eq!(
            (m.cycle(), m.pc(), m.w()),
            (4, 0x0002, 2),
            "observed {observed}"
        );
    }
}

// ---------------------------------------------------------------- STATUS as destination

#[test]
fn clrf_status_keeps_c_dc_to_pd() {
    // DS39582 §2.2.2.1: clrf STATUS -> 000u u1uu.
    let mut m = chip(&[Clrf { f: 3 }]);
    m.poke(addr::STATUS, 0xFF);
    step(&mut m);
    assert_eq!(m.status(), 0x1F);
    let mut m = chip(&[Clrf { f: 3 }]);
    m.poke(addr::STATUS, 0xE0 | TOPD);
    step(&mut m);
    assert_eq!(m.status(), TOPD | Z);
    // With TO = PD = 0: they stay 0.
    let mut m = chip(&[Clrf { f: 3 }]);
    m.poke(addr::STATUS, 0xE0 | C);
    step(&mut m);
    assert_eq!(m.status(), Z | C);
}

#[test]
fn flag_setting_ops_on_status_write_only_irp_rp() {
    // addwf STATUS,f: STATUS = 0x19 (TO PD C), W = 0xE7: sum 0x100 -> the
    // upper bits get 000, then C = DC = Z = 1 by the addition.
    let mut m = chip(&[Addwf { f: 3, d: F }]);
    m.poke(addr::STATUS, 0x19);
    m.set_w(0xE7);
    step(&mut m);
    assert_eq!(m.status(), 0x1F);
    // STATUS 0x18, W = 0x20: sum 0x38 -> RP0 set, flags 0.
    let mut m = chip(&[Addwf { f: 3, d: F }]);
    m.set_w(0x20);
    step(&mut m);
    assert_eq!(m.status(), 0x38);
    // xorwf STATUS,f with W = 0x27: RP0 toggles; the low bits of the result
    // (C, DC, Z = 1, 1, 1 xor 0) are NOT stored; Z by the result (nonzero).
    let mut m = chip(&[Xorwf { f: 3, d: F }]);
    m.poke(addr::STATUS, 0x18);
    m.set_w(0x27);
    step(&mut m);
    assert_eq!(m.status(), 0x18 | RP0);
    // incf STATUS,f with STATUS = 0xFF -> 0x00: IRP RP1 RP0 cleared, Z = 1
    // by the result, C and DC kept, TO/PD kept.
    let mut m = chip(&[Incf { f: 3, d: F }]);
    m.poke(addr::STATUS, 0xFF);
    step(&mut m);
    assert_eq!(m.status(), 0x1F);
    // decf STATUS,f with STATUS = 0x18 -> 0x17: upper bits 000, Z = 0, the
    // low bits of the result (1, 1, 1) are not stored.
    let mut m = chip(&[Decf { f: 3, d: F }]);
    m.poke(addr::STATUS, 0x18);
    step(&mut m);
    assert_eq!(m.status(), 0x18);
    // comf STATUS,f from 0x18: result 0xE7 -> IRP RP1 RP0 set, Z = 0.
    let mut m = chip(&[Comf { f: 3, d: F }]);
    m.poke(addr::STATUS, 0x18 | Z);
    step(&mut m);
    assert_eq!(m.status(), 0xE0 | TOPD);
    // rlf STATUS,f: only C by the rotation; 0x98 (IRP TO PD) with C=0:
    // result 0x38 -> RP0 = 1, RP1 = 0, IRP = 0; C = old bit 7 = 1.
    let mut m = chip(&[Rlf { f: 3, d: F }]);
    m.poke(addr::STATUS, 0x98 | Z);
    step(&mut m);
    assert_eq!(m.status(), 0x18 | RP0 | Z | C);
    // subwf STATUS,w: the destination is W: a normal subtraction.
    let mut m = chip(&[Subwf { f: 3, d: W }]);
    m.poke(addr::STATUS, 0x19);
    m.set_w(0x19);
    step(&mut m);
    assert_eq!(m.w(), 0);
    assert_eq!(m.status(), TOPD | C | DC | Z);
}

#[test]
fn non_flag_ops_on_status_write_all_but_to_pd() {
    // movwf STATUS with 0x00 from 0x1F: TO/PD stay, C/DC/Z cleared.
    let mut m = chip(&[Movwf { f: 3 }]);
    m.poke(addr::STATUS, 0x1F);
    m.set_w(0x00);
    step(&mut m);
    assert_eq!(m.status(), 0x18);
    // movwf STATUS with 0xFF from 0x00 (TO = PD = 0): TO/PD stay 0.
    let mut m = chip(&[Movwf { f: 3 }]);
    m.poke(addr::STATUS, 0x00);
    m.set_w(0xFF);
    step(&mut m);
    assert_eq!(m.status(), 0xE7);
    // swapf STATUS,f from 0x19: 0x91 -> IRP and C, TO/PD kept.
    let mut m = chip(&[Swapf { f: 3, d: F }]);
    m.poke(addr::STATUS, 0x19);
    step(&mut m);
    assert_eq!(m.status(), 0x99);
}

// ---------------------------------------------------------------- INDF / FSR

#[test]
fn indf_reaches_all_four_banks_with_irp() {
    for (a, label) in [
        (0x030u16, "bank 0"),
        (0x0B0, "bank 1"),
        (0x130, "bank 2"),
        (0x1B0, "bank 3"),
    ] {
        let mut m = chip(&[Movwf { f: 0 }, Incf { f: 0, d: F }, Movf { f: 0, d: W }]);
        let st = TOPD | if a & 0x100 != 0 { IRP } else { 0 };
        m.poke(addr::STATUS, st);
        m.poke(addr::FSR, a as u8);
        m.set_w(0x5C);
        assert_eq!(step(&mut m), 1);
        assert_eq!(m.peek(a), 0x5C, "{label}");
        for other in [0x030u16, 0x0B0, 0x130, 0x1B0] {
            if other != a {
                assert_eq!(m.peek(other), 0, "{label}: {other:#x} untouched");
            }
        }
        step(&mut m);
        assert_eq!(m.peek(a), 0x5D);
        m.set_w(0);
        step(&mut m);
        assert_eq!(m.w(), 0x5D, "{label}");
        assert_eq!(m.peek(addr::INDF), 0x5D, "peek INDF follows FSR");
        // RP1:RP0 have no effect on indirect addressing.
        assert_eq!(m.status(), st);
    }
}

#[test]
fn indf_ignores_rp_bits() {
    let mut m = chip(&[Movwf { f: 0 }]);
    m.poke(addr::STATUS, TOPD | RP0 | RP1);
    m.poke(addr::FSR, 0x40);
    m.set_w(0x77);
    step(&mut m);
    assert_eq!(m.peek(0x040), 0x77);
    assert_eq!(m.peek(0x1C0), 0x00);
}

#[test]
fn indf_through_fsr_0_reads_0_writes_nothing() {
    for (fsr, irp) in [(0x00u8, 0u8), (0x80, 0), (0x00, IRP), (0x80, IRP)] {
        let mut m = chip(&[
            Movf { f: 0, d: W },
            Movwf { f: 0 },
            Incf { f: 0, d: F },
            Movf { f: 0, d: W },
        ]);
        for a in 0x20..0x80u16 {
            m.poke(a, a as u8);
        }
        m.poke(addr::STATUS, TOPD | irp);
        m.poke(addr::FSR, fsr);
        m.set_w(0xAA);
        step(&mut m);
        assert_eq!(m.w(), 0, "FSR {fsr:#x} IRP {irp}");
        assert_eq!(flags(&m), Z);
        m.set_w(0xAA);
        step(&mut m);
        step(&mut m);
        // incf INDF,f read 0 -> 1: Z cleared, nothing stored.
        assert_eq!(flags(&m), 0);
        step(&mut m);
        assert_eq!(m.w(), 0);
        assert_eq!(m.peek(addr::FSR), fsr);
        assert_eq!(m.status() & !(ALL), TOPD | irp);
        for a in 0x20..0x80u16 {
            assert_eq!(m.peek(a), a as u8, "{a:#x} untouched");
        }
    }
}

#[test]
fn indf_to_status_follows_the_status_rule() {
    // FSR = 0x03: clrf INDF is clrf STATUS (000u u1uu).
    let mut m = chip(&[Clrf { f: 0 }]);
    m.poke(addr::STATUS, 0xFF);
    m.poke(addr::FSR, 0x83);
    step(&mut m);
    assert_eq!(m.status(), 0x1F);
}

#[test]
fn indf_to_pcl_jumps() {
    let mut m = chip(&[Movwf { f: 0 }]);
    m.poke(addr::FSR, 0x02);
    m.poke(addr::PCLATH, 0x03);
    m.set_w(0x21);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x0321);
}

#[test]
fn fsr_walks_a_buffer() {
    // clear 0x40..0x4F with the classic loop:
    // 0: movlw 0x40; 1: movwf FSR; 2: clrf INDF; 3: incf FSR,f;
    // 4: btfss FSR,4; 5: goto 2; 6: nop
    let mut m = chip(&[
        Movlw { k: 0x40 },
        Movwf { f: 4 },
        Clrf { f: 0 },
        Incf { f: 4, d: F },
        Btfss { f: 4, b: 4 },
        Goto { k: 2 },
        Nop,
    ]);
    for a in 0x3F..=0x50u16 {
        m.poke(a, 0xEE);
    }
    m.set_breakpoint(Some(6));
    let r = m.run_until(10_000);
    assert_eq!(r, picsim_emulator::StopReason::Breakpoint(6));
    for a in 0x40..=0x4Fu16 {
        assert_eq!(m.peek(a), 0);
    }
    assert_eq!(m.peek(0x3F), 0xEE);
    assert_eq!(m.peek(0x50), 0xEE);
    // 2 + 16 * (clrf 1 + incf 1 + btfss 1 + goto 2) - last goto skipped:
    // 2 + 15 * 5 + (1 + 1 + 2) = 81.
    assert_eq!(m.cycle(), 81);
}

// ---------------------------------------------------------------- banks and mirrors

#[test]
fn rp_bits_select_the_bank_for_direct_access() {
    for bank in 0..4u16 {
        let mut m = chip(&[Movwf { f: 0x40 }, Movf { f: 0x40, d: W }]);
        m.poke(addr::STATUS, TOPD | ((bank as u8) << 5));
        m.set_w(0x10 + bank as u8);
        step(&mut m);
        for b in 0..4u16 {
            let expect = if b == bank { 0x10 + bank as u8 } else { 0 };
            assert_eq!(
                m.peek(b * 0x80 + 0x40),
                expect,
                "bank {bank}: {:#x}",
                b * 0x80 + 0x40
            );
        }
        m.set_w(0);
        step(&mut m);
        assert_eq!(m.w(), 0x10 + bank as u8);
    }
}

#[test]
fn core_sfrs_are_mirrored_in_all_banks() {
    for bank in 0..4u8 {
        let rp = bank << 5;
        // PCLATH, FSR, INTCON written in this bank, seen at the canonical
        // address; STATUS bit set in this bank; PCL read in this bank.
        let mut m = chip_at(
            0x0210,
            &[
                Movlw { k: 0x0C },
                Movwf { f: 0x0A },
                Movlw { k: 0x6A },
                Movwf { f: 0x04 },
                Movlw { k: 0x50 },
                Movwf { f: 0x0B },
                Bsf { f: 0x03, b: 0 },
                Movf { f: 0x02, d: W },
                Movf { f: 0x0A, d: W },
            ],
        );
        m.poke(addr::STATUS, TOPD | rp);
        steps(&mut m, 7);
        assert_eq!(m.peek(addr::PCLATH), 0x0C, "bank {bank}");
        for b in 0..4u16 {
            assert_eq!(m.peek(b * 0x80 + 0x0A), 0x0C);
            assert_eq!(m.peek(b * 0x80 + 0x04), 0x6A);
            assert_eq!(m.peek(b * 0x80 + 0x0B), 0x50);
            assert_eq!(m.peek(b * 0x80 + 0x03), TOPD | rp | C);
        }
        assert_eq!(m.peek(addr::FSR), 0x6A);
        assert_eq!(m.peek(addr::INTCON), 0x50);
        assert_eq!(m.status(), TOPD | rp | C);
        step(&mut m);
        assert_eq!(m.w(), 0x18, "PCL in bank {bank}");
        step(&mut m);
        assert_eq!(m.w(), 0x0C);
    }
}

#[test]
fn bank_specific_mirrors_tmr0_portb_option_trisb() {
    // Bank 3 f=0x01 is OPTION_REG, f=0x06 is TRISB.
    let mut m = chip(&[Movwf { f: 0x01 }, Movwf { f: 0x06 }]);
    m.poke(addr::STATUS, TOPD | RP0 | RP1);
    m.set_w(0x8F);
    steps(&mut m, 2);
    assert_eq!(m.peek(addr::OPTION_REG), 0x8F);
    assert_eq!(m.peek(addr::TRISB), 0x8F);
    assert_eq!(m.peek(0x181), 0x8F);
    // Bank 1 too.
    let mut m = chip(&[Movwf { f: 0x01 }, Movwf { f: 0x06 }]);
    m.poke(addr::STATUS, TOPD | RP0);
    m.set_w(0x0F);
    steps(&mut m, 2);
    assert_eq!(m.peek(0x181), 0x0F);
    assert_eq!(m.peek(0x186), 0x0F);
    // Bank 2 f=0x06 is PORTB's latch: with TRISB = 0 the pins show it.
    let mut m = chip(&[Movwf { f: 0x06 }]);
    m.poke(addr::TRISB, 0x00);
    m.poke(addr::STATUS, TOPD | RP1);
    m.set_w(0xA5);
    step(&mut m);
    assert_eq!(m.peek(addr::PORTB), 0xA5);
    assert_eq!(m.peek(0x106), 0xA5);
}

#[test]
fn common_ram_0x70_is_shared_by_all_banks() {
    for wbank in 0..4u8 {
        for off in [0x70u8, 0x75, 0x7F] {
            let mut m = chip(&[
                Movwf { f: off },
                Bsf { f: 3, b: 5 },
                Bsf { f: 3, b: 6 },
                Movf { f: off, d: W },
            ]);
            m.poke(addr::STATUS, TOPD | (wbank << 5));
            let v = 0x30 + wbank + off;
            m.set_w(v);
            step(&mut m);
            for b in 0..4u16 {
                assert_eq!(m.peek(b * 0x80 + off as u16), v, "written in bank {wbank}");
            }
            steps(&mut m, 2);
            m.set_w(0);
            step(&mut m);
            assert_eq!(m.w(), v, "read in bank 3");
        }
    }
    // Indirect too: FSR=0xF3 (IRP=1 -> 0x1F3) is 0x73.
    let mut m = chip(&[Movwf { f: 0 }]);
    m.poke(addr::STATUS, TOPD | IRP);
    m.poke(addr::FSR, 0xF3);
    m.set_w(0x42);
    step(&mut m);
    assert_eq!(m.peek(0x73), 0x42);
}

#[test]
fn unimplemented_addresses_read_0_and_ignore_writes() {
    // (bank bits, f): 0x08F, 0x090, 0x095, 0x105, 0x107, 0x109, 0x185, 0x187,
    // 0x18E, 0x18F.
    for a in [
        0x08Fu16, 0x090, 0x095, 0x096, 0x097, 0x09A, 0x09B, 0x105, 0x107, 0x108, 0x109, 0x185,
        0x187, 0x188, 0x189, 0x18E, 0x18F,
    ] {
        let f = (a & 0x7F) as u8;
        let mut m = chip(&[
            Movwf { f },
            Movlw { k: 0x99 },
            Movf { f, d: W },
            Comf { f, d: F },
            Movf { f, d: W },
        ]);
        m.poke(addr::STATUS, TOPD | ((a >> 7) as u8) << 5);
        m.set_w(0xFF);
        step(&mut m);
        assert_eq!(m.peek(a), 0, "{a:#x}");
        step(&mut m);
        step(&mut m);
        assert_eq!(m.w(), 0, "{a:#x} reads 0");
        assert_eq!(flags(&m), Z);
        step(&mut m);
        step(&mut m);
        assert_eq!(m.w(), 0, "{a:#x} after comf");
        m.poke(a, 0x55);
        assert_eq!(m.peek(a), 0);
        // Nothing leaked into GPRs of any bank.
        for g in (0x20..0x80u16)
            .chain(0xA0..0xF0)
            .chain(0x110..0x170)
            .chain(0x190..0x1F0)
        {
            assert_eq!(m.peek(g), 0, "{a:#x} leaked into {g:#x}");
        }
    }
}

#[test]
fn unimplemented_sfr_bits_read_0() {
    // PCLATH<7:5>, TRISA<7:6>, PIE2 bits 7,5,2,1.
    let mut m = chip(&[
        Movwf { f: 0x0A },
        Bsf { f: 3, b: 5 },
        Movwf { f: 0x05 },
        Movwf { f: 0x0D },
        Movf { f: 0x0A, d: W },
    ]);
    m.set_w(0xFF);
    steps(&mut m, 4);
    assert_eq!(m.peek(addr::PCLATH), 0x1F);
    assert_eq!(m.peek(addr::TRISA), 0x3F);
    assert_eq!(m.peek(addr::PIE2), 0x59);
    step(&mut m);
    assert_eq!(m.w(), 0x1F);
}

// ---------------------------------------------------------------- stack

/// 0: call 0x10; 1: nop; 0x10 + 2L: call 0x12 + 2L; 0x11 + 2L: return
/// for L in 0..levels-1, then `return` at the deepest level: `levels` + 1
/// nested pushes.
fn nest(levels: u16) -> Mcu {
    let mut body = Vec::new();
    for l in 0..levels {
        body.push(Call { k: 0x12 + 2 * l });
        body.push(Return);
    }
    body.push(Return);
    chip_blocks(&[(0, &[Call { k: 0x10 }, Nop]), (0x10, &body)])
}

#[test]
fn eight_nested_calls_fit() {
    let mut m = nest(7); // 8 pushes
    for i in 0..8 {
        assert_eq!(step(&mut m), 2);
        assert_eq!(m.stack_depth(), i + 1);
    }
    assert_eq!(m.stack_overflows(), 0);
    assert_eq!(m.stack_pointer(), 0);
    assert_eq!(
        m.stack_slots(),
        [0x01, 0x11, 0x13, 0x15, 0x17, 0x19, 0x1B, 0x1D]
    );
    // Eight returns unwind to 1.
    let mut pcs = Vec::new();
    for _ in 0..8 {
        assert_eq!(step(&mut m), 2);
        pcs.push(m.pc());
    }
    assert_eq!(pcs, [0x1D, 0x1B, 0x19, 0x17, 0x15, 0x13, 0x11, 0x01]);
    assert_eq!(m.stack_depth(), 0);
    assert!(m.warnings().is_empty());
}

#[test]
fn ninth_call_overwrites_the_oldest_return_address() {
    let mut m = nest(8); // 9 pushes
    for _ in 0..9 {
        assert_eq!(step(&mut m), 2);
    }
    assert_eq!(m.stack_overflows(), 1);
    assert_eq!(m.stack_depth(), 8);
    assert_eq!(m.stack_pointer(), 1);
    // Slot 0 held 0x01 (main's return); the 9th push wrote 0x1F over it.
    assert_eq!(
        m.stack_slots(),
        [0x1F, 0x11, 0x13, 0x15, 0x17, 0x19, 0x1B, 0x1D]
    );
    assert!(m
        .warnings()
        .iter()
        .any(|w| matches!(w, Warning::StackOverflow { .. })));
    assert_eq!(m.warnings().len(), 1);
    let mut pcs = Vec::new();
    for _ in 0..9 {
        assert_eq!(step(&mut m), 2);
        pcs.push(m.pc());
    }
    // The 9th RETURN goes to slot 0's value, 0x1F: main's 0x01 is lost.
    assert_eq!(pcs, [0x1F, 0x1D, 0x1B, 0x19, 0x17, 0x15, 0x13, 0x11, 0x1F]);
    assert!(m
        .warnings()
        .iter()
        .any(|w| matches!(w, Warning::StackUnderflow { .. })));
}

#[test]
fn return_with_empty_stack_is_circular() {
    // A RETURN with nothing pushed pops slot 7 (0 after power-on).
    let mut m = chip_at(0x50, &[Return]);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0);
    assert_eq!(m.stack_pointer(), 7);
    assert_eq!(m.stack_depth(), 0);
    assert!(matches!(m.warnings(), [Warning::StackUnderflow { .. }]));
}

// ---------------------------------------------------------------- skip + PCL write

#[test]
fn incfsz_pcl_taken_takes_two_cycles() {
    // incfsz PCL,f at 0x00FE: PCL reads 0xFF, +1 = 0x00 -> jump to
    // PCLATH:00 with a true test. Table 15-2, note 3: "If the PC is
    // modified, or a conditional test is true, the instruction requires two
    // cycles" -- two, not three; and the next instruction costs its own.
    let mut m = chip_blocks(&[(0, &[Nop, Nop, Nop]), (0xFE, &[Incfsz { f: 2, d: F }])]);
    m.set_pc(0xFE);
    assert_eq!(step(&mut m), 2);
    // picsim: the PCL write decides the PC (PCLATH:00), no extra skip.
    assert_eq!(m.pc(), 0, "lands at PCLATH:00");
    assert_eq!(step(&mut m), 1, "the next NOP takes 1 cycle");
    // decfsz PCL,f at 0x0000: PCL reads 0x01, -1 = 0x00.
    let mut m = chip(&[Decfsz { f: 2, d: F }, Nop, Nop]);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0);
    // ... which is the DECFSZ itself again: it loops at 2 cycles a turn.
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0);
}

#[test]
fn incfsz_pcl_not_taken_is_a_plain_pcl_write() {
    // incfsz PCL,f at 0x0040: PCL reads 0x41 -> 0x42: jump to 0x0042 (2
    // cycles), no skip.
    let mut m = chip_blocks(&[(
        0x40,
        &[Incfsz { f: 2, d: F }, Nop, Movlw { k: 1 }, Movlw { k: 2 }],
    )]);
    m.set_pc(0x40);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x42);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 1);
}

#[test]
fn pcl_mirror_in_bank_1_and_pcl_through_indf() {
    // movwf 0x02 with RP0 = 1 is PCL (0x82): a jump, 2 cycles.
    let mut m = chip(&[Movwf { f: 2 }]);
    m.poke(addr::STATUS, TOPD | RP0);
    m.poke(addr::PCLATH, 0x04);
    m.set_w(0x80);
    assert_eq!(step(&mut m), 2);
    assert_eq!(m.pc(), 0x0480);
    // movf INDF,w with FSR = 0x82 reads PCL = low byte of PC + 1.
    let mut m = chip_at(0x0177, &[Movf { f: 0, d: W }]);
    m.poke(addr::FSR, 0x82);
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.w(), 0x78);
}

#[test]
fn stack_overflow_warning_is_dated_at_the_ninth_call() {
    let mut m = nest(8);
    let mut starts = Vec::new();
    for _ in 0..9 {
        starts.push(m.cycle());
        step(&mut m);
    }
    assert_eq!(starts, [0, 2, 4, 6, 8, 10, 12, 14, 16]);
    match m.warnings() {
        [Warning::StackOverflow { cycle, .. }] => assert_eq!(*cycle, 16),
        w => panic!("{w:?}"),
    }
}

#[test]
fn after_an_overflow_the_stack_keeps_working_as_a_ring() {
    // The first RETURN after the overflow pops slot 0 (the 9th push).
    let mut m = nest(8);
    steps(&mut m, 9); // 9 pushes, sp = 1
    assert_eq!(step(&mut m), 2); // return from 0x20 -> 0x1F (pops slot 0)
    assert_eq!(m.pc(), 0x1F);
    assert_eq!(m.stack_pointer(), 0);
    assert_eq!(m.stack_depth(), 7);
    assert_eq!(m.stack_overflows(), 1);
}
