//! Every one of the 16,384 program words executes (no panic) with the cycle
//! count and PC advance DS39582 Table 15-2 gives for its instruction.

use crate::util::*;
use picsim_emulator::isa::{decode, Dest, Insn};
use picsim_emulator::{Mcu, McuOptions, ResetKind};

/// True when the instruction writes PCL (bank 0, f = 2 as destination).
fn writes_pcl(insn: Insn) -> bool {
    use Insn::*;
    match insn {
        Movwf { f } | Clrf { f } | Bcf { f, .. } | Bsf { f, .. } => f == 2,
        Addwf { f, d }
        | Andwf { f, d }
        | Comf { f, d }
        | Decf { f, d }
        | Decfsz { f, d }
        | Incf { f, d }
        | Incfsz { f, d }
        | Iorwf { f, d }
        | Movf { f, d }
        | Rlf { f, d }
        | Rrf { f, d }
        | Subwf { f, d }
        | Swapf { f, d }
        | Xorwf { f, d } => f == 2 && d == Dest::F,
        _ => false,
    }
}

fn prepare(m: &mut Mcu, a: u16) {
    if m.is_asleep() {
        m.reset(ResetKind::Mclr);
    }
    m.poke(addr::INTCON, 0);
    m.poke(addr::PCLATH, 0);
    m.poke(addr::FSR, 0x20);
    m.poke(addr::STATUS, TOPD);
    m.set_w(0x3C);
    m.set_pc(a);
}

#[test]
fn every_word_executes_with_table_15_2_cycles() {
    use Insn::*;
    let mut counts = [0u32; 3];
    for half in 0..2u16 {
        let mut img = image_at(0, &[]);
        for a in 0..0x2000u16 {
            img.program[a as usize] = Some(half * 0x2000 + a);
        }
        let mut m = Mcu::new(&img, McuOptions::default());
        for a in 0..0x2000u16 {
            let word = half * 0x2000 + a;
            let insn = decode(word);
            prepare(&mut m, a);
            let depth = m.stack_depth();
            let c = step(&mut m);
            let next = (a + 1) & 0x1FFF;
            let what = format!("{word:#06x} {insn}");
            match insn {
                Goto { k } => {
                    assert_eq!(c, 2, "{what}");
                    assert_eq!(m.pc(), k, "{what}");
                }
                Call { k } => {
                    assert_eq!(c, 2, "{what}");
                    assert_eq!(m.pc(), k, "{what}");
                    assert_eq!(m.stack_depth(), (depth + 1).min(8), "{what}");
                }
                Return | Retlw { .. } | Retfie => assert_eq!(c, 2, "{what}"),
                _ if writes_pcl(insn) => {
                    // A taken skip that also writes PCL is the edge case of
                    // tests/core/insns.rs; it cannot occur here (PCL + 1 != 0x00/0x01
                    // for these addresses).
                    assert_eq!(c, 2, "{what}");
                }
                Btfsc { .. } | Btfss { .. } | Incfsz { .. } | Decfsz { .. } => {
                    let skipped = m.pc() == (a + 2) & 0x1FFF;
                    assert!(skipped || m.pc() == next, "{what}: PC {:#x}", m.pc());
                    assert_eq!(c, if skipped { 2 } else { 1 }, "{what}");
                }
                _ => {
                    assert_eq!(c, 1, "{what}");
                    assert_eq!(m.pc(), next, "{what}");
                }
            }
            assert!(c >= insn.base_cycles() as u64, "{what}");
            counts[c as usize] += 1;
        }
    }
    // Both cycle counts occur, and nothing else.
    assert_eq!(counts[0], 0);
    assert_eq!(counts[1] + counts[2], 0x4000);
    assert!(
        counts[2] > 2048 + 2048,
        "GOTO and CALL alone are 4096 words"
    );
}
