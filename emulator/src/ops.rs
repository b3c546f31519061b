//! The program as the hot loop runs it: every program word is decoded once
//! (at load, and again when firmware rewrites flash) into an [`Op`] whose
//! [`Kind`] already says everything that does not depend on run-time state:
//! the operation, the destination (W or f) and how the file operand is
//! reached. The loop in `exec.rs` then dispatches once per instruction, with
//! no further decoding branch.
//!
//! # One program per bank
//! Each word is decoded four times, once for each RP1:RP0 bank, so the
//! operand is resolved too: the hot loop fetches from the copy of the
//! current bank (`ops[index(bank, pc)]`) and switches copies when RP1:RP0
//! change. Each copy ends in two [`Kind::Wrap`] entries at 0x2000 and
//! 0x2001, where the PC lands after the last word (or a skip over it), so
//! the loop increments the PC without masking it.
//!
//! # Operand classes
//! - **B** (plain storage): in this bank the operand is a storage slot with
//!   no side effect for the access the instruction makes (general purpose
//!   RAM, common RAM, FSR; for a read-only access also the SFRs whose read
//!   is their stored value), so `k` is the slot itself.
//! - **S** (the rest): `k` is the 9-bit data address, which goes through the
//!   read/write slot maps of [`crate::mcu::Mcu`] (INDF, SFRs with side
//!   effects, unimplemented addresses).
//!
//! # Counted loops
//! A DECFSZ/INCFSZ f,F on plain storage whose next word is a GOTO (the
//! loop of nearly every delay and counter) becomes one op, so the loop takes
//! one dispatch per turn; the GOTO keeps its own op for jumps to it, and the
//! hot loop runs the pair singly whenever single steps are observed or the
//! window ends between them. A BTFSC/BTFSS on plain storage followed by a
//! GOTO (flag polls, branches on a bit) is fused the same way.
//!
//! A fused pair whose GOTO jumps back to its first word is a spin loop: a
//! delay loop counting a plain register down or up, or a poll of a bit of
//! plain storage. Nothing but the loop itself changes that storage before
//! the event window ends, so the hot loop runs every turn that starts in
//! the window at once (`exec.rs`), unless the profile counters count the
//! turns.
//!
//! STATUS bit operations on C, Z and RP1:RP0:IRP have kinds of their own,
//! because the hot loop keeps C, DC and Z outside the STATUS register (see
//! `exec.rs`) and compares test them on nearly every branch.

use crate::isa::{decode, Dest, Insn};
use crate::mcu::Slot;
use crate::sfr::addr;

/// What an [`Op`] does. Byte-oriented kinds are named `<insn><class><dest>`
/// (`AddwfBF`: ADDWF on plain storage, result to f); bit-oriented kinds
/// `<insn><class>`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[allow(missing_docs)]
pub(crate) enum Kind {
    AddwfBW,
    AddwfBF,
    AddwfSW,
    AddwfSF,
    AndwfBW,
    AndwfBF,
    AndwfSW,
    AndwfSF,
    ComfBW,
    ComfBF,
    ComfSW,
    ComfSF,
    DecfBW,
    DecfBF,
    DecfSW,
    DecfSF,
    DecfszBW,
    DecfszBF,
    DecfszSW,
    DecfszSF,
    IncfBW,
    IncfBF,
    IncfSW,
    IncfSF,
    IncfszBW,
    IncfszBF,
    IncfszSW,
    IncfszSF,
    IorwfBW,
    IorwfBF,
    IorwfSW,
    IorwfSF,
    MovfBW,
    MovfBF,
    MovfSW,
    MovfSF,
    RlfBW,
    RlfBF,
    RlfSW,
    RlfSF,
    RrfBW,
    RrfBF,
    RrfSW,
    RrfSF,
    SubwfBW,
    SubwfBF,
    SubwfSW,
    SubwfSF,
    SwapfBW,
    SwapfBF,
    SwapfSW,
    SwapfSF,
    XorwfBW,
    XorwfBF,
    XorwfSW,
    XorwfSF,
    MovwfB,
    MovwfS,
    ClrfB,
    ClrfS,
    /// `f` = the bit mask.
    BcfB,
    BcfS,
    BsfB,
    BsfS,
    BtfscB,
    BtfscS,
    BtfssB,
    BtfssS,
    /// BCF/BSF on STATUS bit RP0, RP1 or IRP; `f` = the bit mask.
    BcfStatusBank,
    BsfStatusBank,
    /// BCF/BSF STATUS,C and STATUS,Z.
    ClrC,
    SetC,
    ClrZ,
    SetZ,
    /// BTFSC/BTFSS STATUS,C and STATUS,Z.
    BtfscC,
    BtfssC,
    BtfscZ,
    BtfssZ,
    /// Literal operations: `f` = the literal.
    Movlw,
    Addlw,
    Sublw,
    Andlw,
    Iorlw,
    Xorlw,
    Retlw,
    /// CALL/GOTO: `k` = the 11-bit target.
    Call,
    Goto,
    Return,
    Retfie,
    Clrw,
    /// NOP and the reserved words, which run as NOP.
    Nop,
    Clrwdt,
    Sleep,
    Option,
    /// TRIS 5..7: `f` = the register (TRISA..TRISC at 0x80 | f).
    Tris,
    /// DECFSZ/INCFSZ f,F on plain storage whose next word is a GOTO: the
    /// counted loop, run as one op (`fuse`); `k` = the slot, the target is
    /// the GOTO's.
    DecfszGoto,
    IncfszGoto,
    /// BTFSC/BTFSS on plain storage whose next word is a GOTO (a flag poll
    /// or a branch on a bit), run as one op (`fuse`); `f` = the bit mask,
    /// `k` = the slot.
    BtfscGoto,
    BtfssGoto,
    /// A debugger breakpoint on this word (`debug.rs`): the hot loop stops
    /// before executing it; the word's own op comes back when the mark is
    /// removed. Takes no time.
    Break,
    /// Not an instruction: the PC ran past 0x1FFF (`k` = where it wraps to,
    /// 0x0000 or 0x0001). Takes no time.
    Wrap,
}

/// Flag in the `k` of a class S op whose operand is INDF (the 9-bit address
/// stays in the low bits), so the hot loop goes straight to the indirect
/// target.
pub(crate) const INDIRECT: u16 = 0x8000;

/// Entries per bank copy (a power of two above 0x2001).
pub(crate) const BANK_STRIDE: usize = 1 << 14;

/// Where the op for `pc` runs with RP1:RP0 = `bank` (`pc` may be 0x2000 or
/// 0x2001, the wrap entries).
#[inline(always)]
pub(crate) fn index(bank: u16, pc: usize) -> usize {
    (bank as usize) * BANK_STRIDE + pc
}

/// The program `words` predecoded for the four banks, with the wrap
/// entries (see the module doc); the rest of each copy is never reached.
pub(crate) fn predecode_all(words: &[u16], maps: &Maps) -> Box<[Op]> {
    let mut ops = vec![Op::new(Kind::Nop, 0, 0); 4 * BANK_STRIDE].into_boxed_slice();
    for bank in 0..4u16 {
        let end = index(bank, words.len());
        ops[end] = Op::new(Kind::Wrap, 0, 0);
        ops[end + 1] = Op::new(Kind::Wrap, 0, 1);
    }
    rewrite_words(&mut ops, 0, words, maps);
    ops
}

/// Predecode `words` at `base` (again, when firmware writes program memory)
/// in every bank copy, and the fused pairs around them.
pub(crate) fn rewrite_words(ops: &mut [Op], base: usize, words: &[u16], maps: &Maps) {
    for bank in 0..4u16 {
        for (i, &w) in words.iter().enumerate() {
            ops[index(bank, base + i)] = predecode(w, bank, maps);
        }
        for pc in base.saturating_sub(1)..base + words.len() {
            fuse(&mut ops[index(bank, pc)..]);
        }
    }
}

/// Fuse `ops[0]` with `ops[1]` when they are a counted loop's DECFSZ/INCFSZ
/// f,F and GOTO, or a BTFSC/BTFSS on plain storage and GOTO, or undo that
/// when they no longer are.
pub(crate) fn fuse(ops: &mut [Op]) {
    let goto_next = ops[1].kind == Kind::Goto;
    ops[0].kind = match ops[0].kind {
        Kind::DecfszBF | Kind::DecfszGoto if goto_next => Kind::DecfszGoto,
        Kind::IncfszBF | Kind::IncfszGoto if goto_next => Kind::IncfszGoto,
        Kind::BtfscB | Kind::BtfscGoto if goto_next => Kind::BtfscGoto,
        Kind::BtfssB | Kind::BtfssGoto if goto_next => Kind::BtfssGoto,
        Kind::DecfszGoto => Kind::DecfszBF,
        Kind::IncfszGoto => Kind::IncfszBF,
        Kind::BtfscGoto => Kind::BtfscB,
        Kind::BtfssGoto => Kind::BtfssB,
        k => k,
    };
}

/// One predecoded instruction: `k` is the operand's storage slot (class B),
/// its data address (class S) or the branch target; `f` the bit mask, the
/// 8-bit literal or TRIS's register.
///
/// The hot loop indexes storage with a class B `k` unchecked: a class B op
/// is made only by [`Op::plain`], from a [`Slot`] (in range by its type),
/// and [`Op::new`] refuses class B kinds. The fields are written only by
/// these constructors and by [`fuse`], which keeps the class.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Op {
    pub(crate) kind: Kind,
    pub(crate) f: u8,
    pub(crate) k: u16,
}

impl Op {
    /// An op without a storage operand (any kind but class B).
    pub(crate) fn new(kind: Kind, f: u8, k: u16) -> Op {
        assert!(!kind.is_plain(), "{kind:?} takes a Slot (Op::plain)");
        Op { kind, f, k }
    }

    /// A class B op on storage slot `slot`.
    pub(crate) fn plain(kind: Kind, f: u8, slot: Slot) -> Op {
        assert!(kind.is_plain(), "{kind:?} is no class B kind");
        Op {
            kind,
            f,
            k: slot.get(),
        }
    }
}

impl Kind {
    /// A class B kind: its `k` is a storage slot.
    pub(crate) fn is_plain(self) -> bool {
        use Kind::*;
        matches!(
            self,
            AddwfBW
                | AddwfBF
                | AndwfBW
                | AndwfBF
                | ComfBW
                | ComfBF
                | DecfBW
                | DecfBF
                | DecfszBW
                | DecfszBF
                | IncfBW
                | IncfBF
                | IncfszBW
                | IncfszBF
                | IorwfBW
                | IorwfBF
                | MovfBW
                | MovfBF
                | RlfBW
                | RlfBF
                | RrfBW
                | RrfBF
                | SubwfBW
                | SubwfBF
                | SwapfBW
                | SwapfBF
                | XorwfBW
                | XorwfBF
                | MovwfB
                | ClrfB
                | BcfB
                | BsfB
                | BtfscB
                | BtfssB
                | DecfszGoto
                | IncfszGoto
        )
    }
}

/// The data-memory slot maps the operands are resolved with (see
/// [`crate::mcu::Mcu`]): address → storage slot, `SPECIAL` for the SFR path.
pub(crate) struct Maps<'a> {
    pub(crate) read: &'a [u16; 512],
    pub(crate) write: &'a [u16; 512],
}

/// How an instruction uses its file operand.
#[derive(Clone, Copy, PartialEq)]
enum Access {
    Read,
    Write,
    ReadWrite,
}

impl Maps<'_> {
    /// The operand for file address `f` in `bank` accessed as `access`:
    /// its storage slot when the access is plain (class B), else the data
    /// address for the SFR path (class S, [`INDIRECT`] for INDF).
    fn operand(&self, bank: u16, f: u8, access: Access) -> Result<Slot, u16> {
        let a = (bank << 7) | (f & 0x7F) as u16;
        let (r, w) = (self.read[a as usize], self.write[a as usize]);
        // A map entry is a slot exactly when it is plain storage (the SFR
        // path's entries have `SPECIAL` set, `mcu::slot_maps_for`).
        let plain = match access {
            Access::Read => Slot::new(r),
            Access::Write => Slot::new(w),
            Access::ReadWrite => Slot::new(r).filter(|_| r == w),
        };
        match plain {
            Some(slot) => Ok(slot),
            None if f & 0x7F == 0 => Err(INDIRECT | a),
            None => Err(a),
        }
    }

    /// `kinds[0]` on the slot when the operand is plain, else `kinds[1]` on
    /// the address.
    fn op(&self, bank: u16, f: u8, access: Access, b: u8, kinds: [Kind; 2]) -> Op {
        match self.operand(bank, f, access) {
            Ok(slot) => Op::plain(kinds[0], b, slot),
            Err(a) => Op::new(kinds[1], b, a),
        }
    }

    /// A byte-oriented operation: `kinds` are its B/W, B/F, S/W and S/F
    /// kinds.
    fn byte(&self, bank: u16, f: u8, d: Dest, kinds: [Kind; 4]) -> Op {
        if d == Dest::F {
            self.op(bank, f, Access::ReadWrite, 0, [kinds[1], kinds[3]])
        } else {
            self.op(bank, f, Access::Read, 0, [kinds[0], kinds[2]])
        }
    }

    /// MOVWF/CLRF: `kinds` are the B and S kinds.
    fn store(&self, bank: u16, f: u8, kinds: [Kind; 2]) -> Op {
        self.op(bank, f, Access::Write, 0, kinds)
    }

    /// A bit-oriented operation on a B or S operand.
    fn bit(&self, bank: u16, f: u8, b: u8, access: Access, kinds: [Kind; 2]) -> Op {
        self.op(bank, f, access, 1 << b, kinds)
    }
}

/// Decode a program word for execution with RP1:RP0 = `bank` (total: every
/// `u16` gives an op).
pub(crate) fn predecode(word: u16, bank: u16, maps: &Maps) -> Op {
    use Access::*;
    use Kind::*;
    const ST: u8 = addr::STATUS as u8;
    const C: u8 = 0;
    const Z: u8 = 2;
    match decode(word) {
        Insn::Addwf { f, d } => maps.byte(bank, f, d, [AddwfBW, AddwfBF, AddwfSW, AddwfSF]),
        Insn::Andwf { f, d } => maps.byte(bank, f, d, [AndwfBW, AndwfBF, AndwfSW, AndwfSF]),
        Insn::Comf { f, d } => maps.byte(bank, f, d, [ComfBW, ComfBF, ComfSW, ComfSF]),
        Insn::Decf { f, d } => maps.byte(bank, f, d, [DecfBW, DecfBF, DecfSW, DecfSF]),
        Insn::Decfsz { f, d } => maps.byte(bank, f, d, [DecfszBW, DecfszBF, DecfszSW, DecfszSF]),
        Insn::Incf { f, d } => maps.byte(bank, f, d, [IncfBW, IncfBF, IncfSW, IncfSF]),
        Insn::Incfsz { f, d } => maps.byte(bank, f, d, [IncfszBW, IncfszBF, IncfszSW, IncfszSF]),
        Insn::Iorwf { f, d } => maps.byte(bank, f, d, [IorwfBW, IorwfBF, IorwfSW, IorwfSF]),
        Insn::Movf { f, d } => maps.byte(bank, f, d, [MovfBW, MovfBF, MovfSW, MovfSF]),
        Insn::Rlf { f, d } => maps.byte(bank, f, d, [RlfBW, RlfBF, RlfSW, RlfSF]),
        Insn::Rrf { f, d } => maps.byte(bank, f, d, [RrfBW, RrfBF, RrfSW, RrfSF]),
        Insn::Subwf { f, d } => maps.byte(bank, f, d, [SubwfBW, SubwfBF, SubwfSW, SubwfSF]),
        Insn::Swapf { f, d } => maps.byte(bank, f, d, [SwapfBW, SwapfBF, SwapfSW, SwapfSF]),
        Insn::Xorwf { f, d } => maps.byte(bank, f, d, [XorwfBW, XorwfBF, XorwfSW, XorwfSF]),
        Insn::Movwf { f } => maps.store(bank, f, [MovwfB, MovwfS]),
        Insn::Clrf { f } => maps.store(bank, f, [ClrfB, ClrfS]),
        Insn::Bcf { f: ST, b: C } => Op::new(ClrC, 0, 0),
        Insn::Bsf { f: ST, b: C } => Op::new(SetC, 0, 0),
        Insn::Bcf { f: ST, b: Z } => Op::new(ClrZ, 0, 0),
        Insn::Bsf { f: ST, b: Z } => Op::new(SetZ, 0, 0),
        Insn::Bcf {
            f: ST,
            b: b @ 5..=7,
        } => Op::new(BcfStatusBank, 1 << b, 0),
        Insn::Bsf {
            f: ST,
            b: b @ 5..=7,
        } => Op::new(BsfStatusBank, 1 << b, 0),
        Insn::Btfsc { f: ST, b: C } => Op::new(BtfscC, 0, 0),
        Insn::Btfss { f: ST, b: C } => Op::new(BtfssC, 0, 0),
        Insn::Btfsc { f: ST, b: Z } => Op::new(BtfscZ, 0, 0),
        Insn::Btfss { f: ST, b: Z } => Op::new(BtfssZ, 0, 0),
        Insn::Bcf { f, b } => maps.bit(bank, f, b, ReadWrite, [BcfB, BcfS]),
        Insn::Bsf { f, b } => maps.bit(bank, f, b, ReadWrite, [BsfB, BsfS]),
        Insn::Btfsc { f, b } => maps.bit(bank, f, b, Read, [BtfscB, BtfscS]),
        Insn::Btfss { f, b } => maps.bit(bank, f, b, Read, [BtfssB, BtfssS]),
        Insn::Movlw { k } => Op::new(Movlw, k, 0),
        Insn::Addlw { k } => Op::new(Addlw, k, 0),
        Insn::Sublw { k } => Op::new(Sublw, k, 0),
        Insn::Andlw { k } => Op::new(Andlw, k, 0),
        Insn::Iorlw { k } => Op::new(Iorlw, k, 0),
        Insn::Xorlw { k } => Op::new(Xorlw, k, 0),
        Insn::Retlw { k } => Op::new(Retlw, k, 0),
        Insn::Call { k } => Op::new(Call, 0, k),
        Insn::Goto { k } => Op::new(Goto, 0, k),
        Insn::Return => Op::new(Return, 0, 0),
        Insn::Retfie => Op::new(Retfie, 0, 0),
        Insn::Clrw => Op::new(Clrw, 0, 0),
        Insn::Nop | Insn::Reserved(_) => Op::new(Nop, 0, 0),
        Insn::Clrwdt => Op::new(Clrwdt, 0, 0),
        Insn::Sleep => Op::new(Sleep, 0, 0),
        Insn::Option => Op::new(Kind::Option, 0, 0),
        Insn::Tris { f } => Op::new(Tris, f, 0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn slot(i: u16) -> Slot {
        Slot::new(i).unwrap()
    }

    fn op(word: u16, bank: u16) -> Op {
        let m = crate::mcu::slot_maps();
        predecode(
            word,
            bank,
            &Maps {
                read: &m.0,
                write: &m.1,
            },
        )
    }

    #[test]
    fn counted_loops_fuse_and_flash_writes_refuse_them() {
        let (read, write) = crate::mcu::slot_maps();
        let maps = Maps {
            read: &read,
            write: &write,
        };
        // 0: DECFSZ 0x20,F / 1: GOTO 0 / 2: INCFSZ 0x20,F / 3: NOP
        let mut words = vec![0u16; 0x2000];
        words[..3].copy_from_slice(&[0x0BA0, 0x2800, 0x0FA0]);
        let mut ops = predecode_all(&words, &maps);
        for bank in 0..4 {
            assert_eq!(ops[index(bank, 0)].kind, Kind::DecfszGoto);
            assert_eq!(ops[index(bank, 2)].kind, Kind::IncfszBF);
        }
        // The GOTO becomes a NOP and the NOP at 3 a GOTO.
        rewrite_words(&mut ops, 1, &[0x0000], &maps);
        rewrite_words(&mut ops, 3, &[0x2800], &maps);
        for bank in 0..4 {
            assert_eq!(ops[index(bank, 0)].kind, Kind::DecfszBF);
            assert_eq!(ops[index(bank, 2)].kind, Kind::IncfszGoto);
        }
        // A DECFSZ written in front of a GOTO fuses.
        rewrite_words(&mut ops, 2, &[0x0BA0], &maps);
        assert_eq!(ops[index(1, 2)].kind, Kind::DecfszGoto);
        // BTFSC 0x20,1 / BTFSS 0x20,1 before a GOTO fuse; a BTFSC on an
        // SFR with a read handler (TMR1L) does not.
        rewrite_words(&mut ops, 5, &[0x18A0, 0x2805, 0x1CA0, 0x2805], &maps);
        rewrite_words(&mut ops, 9, &[0x180E, 0x2809], &maps);
        assert_eq!(ops[index(0, 5)].kind, Kind::BtfscGoto);
        assert_eq!(ops[index(2, 7)].kind, Kind::BtfssGoto);
        assert_eq!(ops[index(0, 9)].kind, Kind::BtfscS);
        rewrite_words(&mut ops, 6, &[0x0000], &maps);
        assert_eq!(ops[index(0, 5)].kind, Kind::BtfscB);
    }

    #[test]
    fn operands_resolve_per_bank() {
        // ADDWF 0x20,F in banks 0 and 1: RAM 0x020 / 0x0A0.
        assert_eq!(op(0x07A0, 0), Op::plain(Kind::AddwfBF, 0, slot(0x020)));
        assert_eq!(op(0x07A0, 1), Op::plain(Kind::AddwfBF, 0, slot(0x0A0)));
        // ADDWF 0x70,W in bank 3: common RAM, slot 0x070.
        assert_eq!(op(0x0770, 3), Op::plain(Kind::AddwfBW, 0, slot(0x070)));
        // INCF FSR,F in bank 2: plain in every bank.
        assert_eq!(op(0x0A84, 2), Op::plain(Kind::IncfBF, 0, slot(0x004)));
        // ADDWF INDF,F in bank 1: the SFR path with address 0x080.
        assert_eq!(op(0x0780, 1), Op::new(Kind::AddwfSF, 0, INDIRECT | 0x080));
        // MOVWF 0x10: T1CON (SFR path) in bank 0, RAM 0x110 in bank 2.
        assert_eq!(op(0x0090, 0), Op::new(Kind::MovwfS, 0, 0x010));
        assert_eq!(op(0x0090, 2), Op::plain(Kind::MovwfB, 0, slot(0x110)));
        // MOVF TMR1L,W takes the SFR path (a lazy counter).
        assert_eq!(op(0x080E, 0), Op::new(Kind::MovfSW, 0, 0x00E));
        // MOVF INTCON,W reads storage; MOVWF INTCON takes the SFR path.
        assert_eq!(op(0x080B, 0), Op::plain(Kind::MovfBW, 0, slot(0x00B)));
        assert_eq!(op(0x008B, 0), Op::new(Kind::MovwfS, 0, 0x00B));
    }

    #[test]
    fn status_bits_and_literals() {
        // BSF STATUS,RP0 / BCF STATUS,IRP / BSF STATUS,DC (SFR path)
        assert_eq!(op(0x1683, 0), Op::new(Kind::BsfStatusBank, 0x20, 0));
        assert_eq!(op(0x1383, 1), Op::new(Kind::BcfStatusBank, 0x80, 0));
        assert_eq!(op(0x1483, 0), Op::new(Kind::BsfS, 0x02, 0x003));
        // BTFSS STATUS,Z / BCF 0x25,7 in bank 1 / MOVLW 0x5A / GOTO 0x123
        assert_eq!(op(0x1D03, 0).kind, Kind::BtfssZ);
        assert_eq!(op(0x13A5, 1), Op::plain(Kind::BcfB, 0x80, slot(0x0A5)));
        assert_eq!(op(0x305A, 2), Op::new(Kind::Movlw, 0x5A, 0));
        assert_eq!(op(0x2923, 3), Op::new(Kind::Goto, 0, 0x123));
    }
}
