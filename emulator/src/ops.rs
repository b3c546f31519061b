//! The program as the hot loop runs it: every program word is decoded once
//! (at load, and again when firmware rewrites flash) into an [`Op`] whose
//! [`Kind`] already says everything that does not depend on run-time state:
//! the operation, the destination (W or f) and how the file operand is
//! reached. The loop in `exec.rs` then dispatches once per instruction, with
//! no further decoding branch.
//!
//! # Operand classes
//! - **B** (banked RAM): `f` is general purpose RAM with its own storage in
//!   each of the four banks (0x20-0x6F on the PIC16F877A), so the storage
//!   index is `RP1:RP0:f` with no map lookup and no side effect possible.
//! - **S** (the rest): SFRs, INDF, common RAM and the GPRs that exist only in
//!   some banks go through the read/write slot maps of [`crate::mcu::Mcu`].
//!
//! STATUS bit operations on C, Z and RP1:RP0:IRP have kinds of their own,
//! because the hot loop keeps C, DC and Z outside the STATUS register (see
//! `exec.rs`) and compares test them on nearly every branch.

use crate::isa::{decode, Dest, Insn};
use crate::sfr::{self, addr, Location};

/// What an [`Op`] does. Byte-oriented kinds are named `<insn><class><dest>`
/// (`AddwfBF`: ADDWF on banked RAM, result to f); bit-oriented kinds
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
    /// `k` = the bit mask.
    BcfB,
    BcfS,
    BsfB,
    BsfS,
    BtfscB,
    BtfscS,
    BtfssB,
    BtfssS,
    /// BCF/BSF on STATUS bit RP0, RP1 or IRP; `k` = the bit mask.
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
}

/// One predecoded instruction: `f` is the 7-bit file address, TRIS's
/// register or the 8-bit literal; `k` the branch target or the bit mask.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct Op {
    pub(crate) kind: Kind,
    pub(crate) f: u8,
    pub(crate) k: u16,
}

/// True when `f` is general purpose RAM with distinct storage `bank:f` in
/// every bank (class B).
fn banked_ram(f: u8) -> bool {
    (0..4u16).all(|bank| {
        let a = (bank << 7) | f as u16;
        sfr::locate(a) == Location::Gpr(a)
    })
}

impl Op {
    fn new(kind: Kind, f: u8, k: u16) -> Op {
        Op { kind, f, k }
    }
}

/// A byte-oriented operation: `kinds` are its B/W, B/F, S/W and S/F kinds.
fn byte(f: u8, d: Dest, kinds: [Kind; 4]) -> Op {
    let class = if banked_ram(f) { 0 } else { 2 };
    let dest = if d == Dest::F { 1 } else { 0 };
    Op::new(kinds[class + dest], f, 0)
}

/// A bit-oriented operation on a B or S operand.
fn bit(f: u8, b: u8, kinds: [Kind; 2]) -> Op {
    let class = if banked_ram(f) { 0 } else { 1 };
    Op::new(kinds[class], f, 1 << b)
}

/// Decode a program word (total: every `u16` gives an op).
pub(crate) fn predecode(word: u16) -> Op {
    use Kind::*;
    const ST: u8 = addr::STATUS as u8;
    const C: u8 = 0;
    const Z: u8 = 2;
    match decode(word) {
        Insn::Addwf { f, d } => byte(f, d, [AddwfBW, AddwfBF, AddwfSW, AddwfSF]),
        Insn::Andwf { f, d } => byte(f, d, [AndwfBW, AndwfBF, AndwfSW, AndwfSF]),
        Insn::Comf { f, d } => byte(f, d, [ComfBW, ComfBF, ComfSW, ComfSF]),
        Insn::Decf { f, d } => byte(f, d, [DecfBW, DecfBF, DecfSW, DecfSF]),
        Insn::Decfsz { f, d } => byte(f, d, [DecfszBW, DecfszBF, DecfszSW, DecfszSF]),
        Insn::Incf { f, d } => byte(f, d, [IncfBW, IncfBF, IncfSW, IncfSF]),
        Insn::Incfsz { f, d } => byte(f, d, [IncfszBW, IncfszBF, IncfszSW, IncfszSF]),
        Insn::Iorwf { f, d } => byte(f, d, [IorwfBW, IorwfBF, IorwfSW, IorwfSF]),
        Insn::Movf { f, d } => byte(f, d, [MovfBW, MovfBF, MovfSW, MovfSF]),
        Insn::Rlf { f, d } => byte(f, d, [RlfBW, RlfBF, RlfSW, RlfSF]),
        Insn::Rrf { f, d } => byte(f, d, [RrfBW, RrfBF, RrfSW, RrfSF]),
        Insn::Subwf { f, d } => byte(f, d, [SubwfBW, SubwfBF, SubwfSW, SubwfSF]),
        Insn::Swapf { f, d } => byte(f, d, [SwapfBW, SwapfBF, SwapfSW, SwapfSF]),
        Insn::Xorwf { f, d } => byte(f, d, [XorwfBW, XorwfBF, XorwfSW, XorwfSF]),
        Insn::Movwf { f } => byte(f, Dest::W, [MovwfB, MovwfB, MovwfS, MovwfS]),
        Insn::Clrf { f } => byte(f, Dest::W, [ClrfB, ClrfB, ClrfS, ClrfS]),
        Insn::Bcf { f: ST, b: C } => Op::new(ClrC, ST, 0),
        Insn::Bsf { f: ST, b: C } => Op::new(SetC, ST, 0),
        Insn::Bcf { f: ST, b: Z } => Op::new(ClrZ, ST, 0),
        Insn::Bsf { f: ST, b: Z } => Op::new(SetZ, ST, 0),
        Insn::Bcf {
            f: ST,
            b: b @ 5..=7,
        } => Op::new(BcfStatusBank, ST, 1 << b),
        Insn::Bsf {
            f: ST,
            b: b @ 5..=7,
        } => Op::new(BsfStatusBank, ST, 1 << b),
        Insn::Btfsc { f: ST, b: C } => Op::new(BtfscC, ST, 0),
        Insn::Btfss { f: ST, b: C } => Op::new(BtfssC, ST, 0),
        Insn::Btfsc { f: ST, b: Z } => Op::new(BtfscZ, ST, 0),
        Insn::Btfss { f: ST, b: Z } => Op::new(BtfssZ, ST, 0),
        Insn::Bcf { f, b } => bit(f, b, [BcfB, BcfS]),
        Insn::Bsf { f, b } => bit(f, b, [BsfB, BsfS]),
        Insn::Btfsc { f, b } => bit(f, b, [BtfscB, BtfscS]),
        Insn::Btfss { f, b } => bit(f, b, [BtfssB, BtfssS]),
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
        Insn::Option => Op::new(Option, 0, 0),
        Insn::Tris { f } => Op::new(Tris, f, 0),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn banked_ram_is_0x20_to_0x6f() {
        let banked: Vec<u8> = (0..0x80u8).filter(|&f| banked_ram(f)).collect();
        assert_eq!(banked, (0x20..=0x6Fu8).collect::<Vec<_>>());
    }

    #[test]
    fn classes_and_destinations() {
        // ADDWF 0x20,F / ADDWF 0x70,W / ADDWF INDF,F
        assert_eq!(predecode(0x07A0).kind, Kind::AddwfBF);
        assert_eq!(predecode(0x0770).kind, Kind::AddwfSW);
        assert_eq!(predecode(0x0780).kind, Kind::AddwfSF);
        // BSF STATUS,RP0 / BCF STATUS,IRP / BSF STATUS,DC (generic path)
        assert_eq!(predecode(0x1683), Op::new(Kind::BsfStatusBank, 3, 0x20));
        assert_eq!(predecode(0x1383), Op::new(Kind::BcfStatusBank, 3, 0x80));
        assert_eq!(predecode(0x1483), Op::new(Kind::BsfS, 3, 0x02));
        // BTFSS STATUS,Z / BCF 0x25,7
        assert_eq!(predecode(0x1D03).kind, Kind::BtfssZ);
        assert_eq!(predecode(0x13A5), Op::new(Kind::BcfB, 0x25, 0x80));
    }
}
