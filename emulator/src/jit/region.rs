//! The run of the program one translated block covers: from an entry PC in
//! one RP1:RP0 bank, forward through the instructions the translator
//! compiles, to the first one it does not (which the interpreter then runs).
//!
//! # What a region holds
//! Every instruction of a region is one of these [`Shape`]s:
//! - **Plain**: one cycle, falls through. The byte and bit operations on
//!   plain storage (class B, `ops.rs`), on INDF (a side exit to the
//!   interpreter when IRP:FSR reaches anything but plain storage, decided
//!   at run time through the slot maps) and reads of STATUS; the literal
//!   operations, CLRW, NOP, the C and Z bit operations.
//! - **Bank**: BCF/BSF on RP0, RP1 or IRP. The bank of the instructions
//!   after it is known here, so their operands are those of the new bank's
//!   copy of the program.
//! - **Skip**: BTFSC/BTFSS, DECFSZ/INCFSZ (1 cycle, or 2 when it skips).
//! - **Jump**: GOTO, CALL, RETURN, RETLW (2 cycles): the block returns the
//!   target.
//! - **WritesStatus**: a write of STATUS (the bank may change at run time):
//!   the block returns after it.
//!
//! An instruction right after a Skip may not run; the region goes on past
//! it (the skip's path), so a Jump or a STATUS write there ends only its own
//! path, and a Bank there returns after it too (the two paths would reach
//! the next instruction in different banks). A STATUS write anywhere else
//! ends the region.
//!
//! # Following jumps
//! A Jump that always runs (not after a Skip) is followed: the region goes
//! on at its target — for GOTO and CALL the target in the jump's own page
//! (PCLATH<4:3> equal to the PC's, checked at run time: the block returns
//! the real target when it differs), for RETURN and RETLW the address after
//! a CALL the region followed (checked against the popped address the same
//! way). Each PC is in a region once: the region ends where the walk comes
//! back to a PC it holds (a loop), and there the block returns.
//!
//! Not in a region (the interpreter runs them): every other SFR access,
//! RETFIE, SLEEP, CLRWDT, OPTION, TRIS, the wrap entries, the debugger's
//! marks, and a spin loop (a fused DECFSZ/INCFSZ/BTFSC/BTFSS + GOTO back to
//! itself), which the interpreter runs all at once (`exec.rs`).

use crate::isa::{decode, Dest, Insn};
use crate::mcu::SPECIAL;
use crate::ops::{self, Kind, Maps, Op, INDIRECT};
use crate::sfr::addr;

/// The most instructions one region holds (bounds the compile time and
/// the cycles a block may need, [`Region::max_cycles`]).
pub(super) const MAX_ITEMS: usize = 48;

/// The fewest a region is compiled with: entering a block and leaving it
/// costs about as much as interpreting four instructions, so a shorter
/// region stays interpreted.
pub(super) const MIN_ITEMS: usize = 4;

/// How an instruction of a region ends (see the module doc).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Shape {
    Plain,
    Bank,
    Skip,
    Jump,
    WritesStatus,
}

/// The file operand of an instruction of a region.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Operand {
    /// No file operand (literal and control operations, the flag kinds).
    None,
    /// Plain storage: the slot.
    Slot(u16),
    /// INDF: the slot IRP:FSR reaches, when it is plain storage.
    Indirect,
    /// STATUS, assembled from the flags on a read.
    Status,
}

/// One instruction of a region.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) struct Item {
    pub(super) pc: u16,
    pub(super) insn: Insn,
    /// The predecoded kind (for the STATUS bit kinds and the bit mask).
    pub(super) op: Op,
    pub(super) operand: Operand,
    pub(super) shape: Shape,
    /// The previous instruction is a Skip: this one may not run.
    pub(super) skippable: bool,
    /// A followed Jump: the PC the region goes on at (the next item's).
    pub(super) follow: Option<u16>,
}

impl Item {
    /// The block returns after this instruction (on its own path; a
    /// followed Jump returns only when its check fails).
    pub(super) fn exits_after(&self) -> bool {
        match self.shape {
            Shape::Jump => self.follow.is_none(),
            Shape::WritesStatus => true,
            Shape::Bank => self.skippable,
            Shape::Plain | Shape::Skip => false,
        }
    }
}

/// A region: `items` in the order the walk met them, from `start`; `end`
/// is where the walk stopped (the PC after the last item, or a followed
/// jump's target).
#[derive(Clone, Debug, PartialEq, Eq)]
pub(super) struct Region {
    pub(super) start: u16,
    pub(super) items: Vec<Item>,
    pub(super) end: u16,
}

impl Region {
    /// The most cycles any path through the region takes: the block runs
    /// only when at least that many are left in the event window.
    pub(super) fn max_cycles(&self) -> i64 {
        self.items
            .iter()
            .map(|i| match i.shape {
                Shape::Plain | Shape::Bank | Shape::WritesStatus => 1,
                Shape::Skip | Shape::Jump => 2,
            })
            .sum()
    }
}

/// The region entered at `start` with RP1:RP0 = `bank`, over the program
/// `words` predecoded as `ops` (all four copies) with `maps`; `None` when
/// the instruction at `start` is not one a region holds.
pub(super) fn build(
    ops: &[Op],
    words: &[u16],
    maps: &Maps,
    start: u16,
    bank: u16,
) -> Option<Region> {
    let mut items: Vec<Item> = Vec::new();
    let (mut pc, mut bank, mut skippable) = (start, bank, false);
    // The return addresses of the CALLs followed and not yet returned from.
    let mut returns: Vec<u16> = Vec::new();
    while items.len() < MAX_ITEMS
        && (pc as usize) < words.len()
        && !items.iter().any(|i| i.pc == pc)
    {
        let op = ops[ops::index(bank, pc as usize)];
        let Some((insn, operand, shape)) = classify(op, pc, words, maps) else {
            break;
        };
        let follow = match (shape, skippable, insn) {
            (Shape::Jump, false, Insn::Goto { k }) => Some((pc & 0x1800) | k),
            (Shape::Jump, false, Insn::Call { k }) if returns.len() < 8 => {
                returns.push((pc + 1) & 0x1FFF);
                Some((pc & 0x1800) | k)
            }
            (Shape::Jump, false, Insn::Return | Insn::Retlw { .. }) => returns.pop(),
            _ => None,
        };
        let item = Item {
            pc,
            insn,
            op,
            operand,
            shape,
            skippable,
            follow,
        };
        items.push(item);
        pc += 1;
        if shape == Shape::Bank && !skippable {
            // The bit mask is the op's `f`; RP1:RP0 are STATUS bits 6:5.
            let rp = u16::from(op.f & 0x60) >> 5;
            bank = match op.kind {
                Kind::BsfStatusBank => bank | rp,
                _ => bank & !rp,
            };
        }
        if let Some(to) = follow {
            pc = to;
            skippable = false;
            continue;
        }
        if item.exits_after() && !skippable {
            break;
        }
        skippable = shape == Shape::Skip;
    }
    (!items.is_empty()).then_some(Region {
        start,
        items,
        end: pc,
    })
}

/// What the instruction at `pc` (predecoded as `op`) is in a region, or
/// `None` when the interpreter runs it.
fn classify(op: Op, pc: u16, words: &[u16], maps: &Maps) -> Option<(Insn, Operand, Shape)> {
    let insn = decode(words[pc as usize]);
    let shape = match op.kind {
        Kind::Break
        | Kind::Wrap
        | Kind::Retfie
        | Kind::Clrwdt
        | Kind::Sleep
        | Kind::Option
        | Kind::Tris => return None,
        Kind::BcfStatusBank | Kind::BsfStatusBank => Shape::Bank,
        Kind::ClrC | Kind::SetC | Kind::ClrZ | Kind::SetZ => Shape::Plain,
        Kind::BtfscC | Kind::BtfssC | Kind::BtfscZ | Kind::BtfssZ => Shape::Skip,
        Kind::Movlw
        | Kind::Addlw
        | Kind::Sublw
        | Kind::Andlw
        | Kind::Iorlw
        | Kind::Xorlw
        | Kind::Clrw
        | Kind::Nop => Shape::Plain,
        Kind::Retlw | Kind::Call | Kind::Goto | Kind::Return => Shape::Jump,
        Kind::DecfszGoto | Kind::IncfszGoto | Kind::BtfscGoto | Kind::BtfssGoto => {
            // A spin loop stays with the interpreter, which runs its turns
            // at once; the GOTO's target is checked within its page.
            let goto = words.get(pc as usize + 1).copied().unwrap_or(0);
            if goto & 0x7FF == pc & 0x7FF {
                return None;
            }
            return Some((insn, Operand::Slot(op.k), Shape::Skip));
        }
        _ => return file_operation(insn, op, maps),
    };
    Some((insn, Operand::None, shape))
}

/// A byte- or bit-oriented instruction on a file operand.
fn file_operation(insn: Insn, op: Op, maps: &Maps) -> Option<(Insn, Operand, Shape)> {
    let skip = matches!(
        insn,
        Insn::Btfsc { .. } | Insn::Btfss { .. } | Insn::Decfsz { .. } | Insn::Incfsz { .. }
    );
    let writes = insn.writes_file();
    let operand = if op.kind.is_plain() {
        Operand::Slot(op.k)
    } else if op.k & INDIRECT != 0 {
        Operand::Indirect
    } else {
        let a = (op.k & 0x1FF) as usize;
        let status = SPECIAL | addr::STATUS;
        let read_ok = !insn.reads_file() || maps.read[a] == status;
        let write_ok = !writes || maps.write[a] == status;
        // A counter on STATUS (a skip that writes it) stays interpreted.
        if !(read_ok && write_ok) || (skip && writes) {
            return None;
        }
        Operand::Status
    };
    let shape = if skip {
        Shape::Skip
    } else if operand == Operand::Status && writes {
        Shape::WritesStatus
    } else {
        Shape::Plain
    };
    Some((insn, operand, shape))
}

/// The destination of a byte-oriented instruction (`W` for the others).
pub(super) fn dest(insn: Insn) -> Dest {
    insn.dest().unwrap_or(Dest::W)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mcu::slot_maps_for;
    use crate::ops::predecode_all;
    use crate::part::Part;

    fn region(words: &[u16], start: u16, bank: u16) -> Option<Region> {
        // SLEEP after the words: no region goes past them.
        let mut program = vec![0x0063u16; 0x2000];
        program[..words.len()].copy_from_slice(words);
        let (read, write) = slot_maps_for(Part::Pic16f877a);
        let maps = Maps {
            read: &read,
            write: &write,
        };
        let ops = predecode_all(&program, &maps);
        build(&ops, &program, &maps, start, bank)
    }

    fn shapes(r: &Region) -> Vec<Shape> {
        r.items.iter().map(|i| i.shape).collect()
    }

    #[test]
    fn a_region_follows_jumps_until_it_comes_back_and_counts_its_cycles() {
        // movlw 5; movwf 0x20; incf 0x20,F; goto 0; movlw 1
        let r = region(&[0x3005, 0x00A0, 0x0AA0, 0x2800, 0x3001], 0, 0).unwrap();
        assert_eq!(
            shapes(&r),
            [Shape::Plain, Shape::Plain, Shape::Plain, Shape::Jump]
        );
        assert_eq!(r.items[3].follow, Some(0));
        assert_eq!((r.end, r.max_cycles()), (0, 5));
        assert_eq!(r.items[1].operand, Operand::Slot(0x20));
        // call 4; goto 0; nop; nop; incf 0x20,F; return: into the
        // subroutine and back, then the GOTO to the start ends it.
        let r = region(&[0x2004, 0x2800, 0, 0, 0x0AA0, 0x0008], 0, 0).unwrap();
        let pcs: Vec<u16> = r.items.iter().map(|i| i.pc).collect();
        assert_eq!(pcs, [0, 4, 5, 1]);
        assert_eq!(r.items[2].follow, Some(1));
        assert_eq!((r.end, r.max_cycles()), (0, 7));
        // A RETURN without a followed CALL returns from the block.
        let r = region(&[0x0AA0, 0x0008], 0, 0).unwrap();
        assert_eq!((r.items[1].follow, r.end), (None, 2));
        // GOTO and CALL are followed in their own page.
        let mut words = vec![0x0063u16; 0x1001];
        words[0x1000] = 0x2805;
        let r = region(&words, 0x1000, 0).unwrap();
        assert_eq!(r.items[0].follow, Some(0x1005));
    }

    #[test]
    fn a_jump_after_a_skip_ends_only_its_path() {
        // btfsc 0x20,0; goto 5; clrw; bsf ADCON0,GO (an SFR: interpreted)
        let r = region(&[0x1820, 0x2805, 0x0103, 0x141F], 0, 0).unwrap();
        assert_eq!(shapes(&r), [Shape::Skip, Shape::Jump, Shape::Plain]);
        assert!(r.items[1].skippable && !r.items[2].skippable);
        assert_eq!((r.end, r.max_cycles()), (3, 5));
    }

    #[test]
    fn a_bank_switch_resolves_the_next_operands_in_the_new_bank() {
        // bsf STATUS,RP0; movwf 0x20 (0xA0 in bank 1); bcf STATUS,RP0; movwf 0x20
        let r = region(&[0x1683, 0x00A0, 0x1283, 0x00A0], 0, 0).unwrap();
        assert_eq!(r.items[1].operand, Operand::Slot(0xA0));
        assert_eq!(r.items[3].operand, Operand::Slot(0x20));
        // Entered in bank 1, the first MOVWF is already bank 1's.
        let r = region(&[0x00A0], 0, 1).unwrap();
        assert_eq!(r.items[0].operand, Operand::Slot(0xA0));
    }

    #[test]
    fn a_skipped_bank_switch_or_status_write_returns_after_it() {
        // btfss 0x20,1; bsf STATUS,RP0; movwf 0x20
        let r = region(&[0x1CA0, 0x1683, 0x00A0], 0, 0).unwrap();
        assert!(r.items[1].exits_after());
        // The MOVWF is reached only by the skip, in bank 0.
        assert_eq!(r.items[2].operand, Operand::Slot(0x20));
        // movwf STATUS ends the region; swapf STATUS,W only reads it.
        let r = region(&[0x0E03, 0x0083, 0x3001], 0, 0).unwrap();
        assert_eq!(shapes(&r), [Shape::Plain, Shape::WritesStatus]);
        assert_eq!(r.items[0].operand, Operand::Status);
    }

    #[test]
    fn sfr_accesses_spin_loops_and_control_words_stay_interpreted() {
        // bsf ADCON0,GO
        assert_eq!(region(&[0x151F], 0, 0), None);
        // decfsz 0x20,F; goto $-1 (a spin) — but entered at the GOTO, a jump
        let spin = [0x0BA0, 0x2800];
        assert_eq!(region(&spin, 0, 0), None);
        assert_eq!(shapes(&region(&spin, 1, 0).unwrap()), [Shape::Jump]);
        // decfsz 0x20,F; goto 5: a counted loop, compiled as a skip
        let r = region(&[0x0BA0, 0x2805], 0, 0).unwrap();
        assert_eq!(shapes(&r), [Shape::Skip, Shape::Jump]);
        // retfie, sleep, clrwdt, option, tris PORTB
        for w in [0x0009, 0x0063, 0x0064, 0x0062, 0x0066] {
            assert_eq!(region(&[w], 0, 0), None, "{w:#06x}");
        }
        // movwf INDF is compiled (its target is checked at run time).
        assert_eq!(
            region(&[0x0080], 0, 0).unwrap().items[0].operand,
            Operand::Indirect
        );
        // A region stops before the end of program memory.
        let mut words = vec![0x3001u16; 0x2000];
        words[0x1FFF] = 0x3002;
        let r = region(&words, 0x1FF0, 0).unwrap();
        assert_eq!((r.items.len(), r.end), (16, 0x2000));
        let r = region(&words, 0, 0).unwrap();
        assert_eq!(r.items.len(), MAX_ITEMS);
    }
}
