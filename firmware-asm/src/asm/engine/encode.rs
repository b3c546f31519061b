//! Instruction encoding: the 35 mid-range mnemonics plus `option` and
//! `tris`, each described by its operand shape ([`Shape`]) in one table
//! ([`MNEMONICS`]); the operands are evaluated and range-checked as gpasm
//! does (its warnings and messages), and the word is built by
//! `picsim_emulator::isa::encode`.

use picsim_emulator::isa::{encode, Dest, Insn};

use super::super::reloc::RelocType;
use super::directive::split_toks;
use super::lexer::{Tok, TokKind};
use super::syntax::{keyword, Keyword};
use super::{err, Asm, Line, E};
use crate::asm::Severity;

/// The operands a mnemonic takes, and how they make the instruction.
#[derive(Clone, Copy)]
pub(super) enum Shape {
    /// `f[,d]`: a byte-oriented file register operation (no `d`: Message
    /// 305, the file).
    FileDest(fn(u8, Dest) -> Insn),
    /// `f`.
    File(fn(u8) -> Insn),
    /// `f,b`: a bit-oriented file register operation.
    FileBit(fn(u8, u8) -> Insn),
    /// `k`, an 8-bit literal.
    Literal(fn(u8) -> Insn),
    /// `k`, an 11-bit branch target (its relocation type in object mode).
    Branch(fn(u16) -> Insn, RelocType),
    /// `tris f`: not recommended (Warning 224); gpasm encodes the low five
    /// bits of `f`.
    Tris,
    /// No operand (`option` is not recommended: Warning 224).
    Bare(Insn),
}

use Shape::{Bare, Branch, File, FileBit, FileDest, Literal, Tris};

/// The base mnemonics (lower case) and their shapes.
pub(super) const MNEMONICS: &[(&str, Shape)] = &[
    ("addwf", FileDest(|f, d| Insn::Addwf { f, d })),
    ("andwf", FileDest(|f, d| Insn::Andwf { f, d })),
    ("comf", FileDest(|f, d| Insn::Comf { f, d })),
    ("decf", FileDest(|f, d| Insn::Decf { f, d })),
    ("decfsz", FileDest(|f, d| Insn::Decfsz { f, d })),
    ("incf", FileDest(|f, d| Insn::Incf { f, d })),
    ("incfsz", FileDest(|f, d| Insn::Incfsz { f, d })),
    ("iorwf", FileDest(|f, d| Insn::Iorwf { f, d })),
    ("movf", FileDest(|f, d| Insn::Movf { f, d })),
    ("rlf", FileDest(|f, d| Insn::Rlf { f, d })),
    ("rrf", FileDest(|f, d| Insn::Rrf { f, d })),
    ("subwf", FileDest(|f, d| Insn::Subwf { f, d })),
    ("swapf", FileDest(|f, d| Insn::Swapf { f, d })),
    ("xorwf", FileDest(|f, d| Insn::Xorwf { f, d })),
    ("clrf", File(|f| Insn::Clrf { f })),
    ("movwf", File(|f| Insn::Movwf { f })),
    ("bcf", FileBit(|f, b| Insn::Bcf { f, b })),
    ("bsf", FileBit(|f, b| Insn::Bsf { f, b })),
    ("btfsc", FileBit(|f, b| Insn::Btfsc { f, b })),
    ("btfss", FileBit(|f, b| Insn::Btfss { f, b })),
    ("addlw", Literal(|k| Insn::Addlw { k })),
    ("andlw", Literal(|k| Insn::Andlw { k })),
    ("iorlw", Literal(|k| Insn::Iorlw { k })),
    ("movlw", Literal(|k| Insn::Movlw { k })),
    ("retlw", Literal(|k| Insn::Retlw { k })),
    ("sublw", Literal(|k| Insn::Sublw { k })),
    ("xorlw", Literal(|k| Insn::Xorlw { k })),
    ("call", Branch(|k| Insn::Call { k }, RelocType::Call)),
    ("goto", Branch(|k| Insn::Goto { k }, RelocType::Goto)),
    ("tris", Tris),
    ("clrw", Bare(Insn::Clrw)),
    ("nop", Bare(Insn::Nop)),
    ("clrwdt", Bare(Insn::Clrwdt)),
    ("retfie", Bare(Insn::Retfie)),
    ("return", Bare(Insn::Return)),
    ("sleep", Bare(Insn::Sleep)),
    ("option", Bare(Insn::Option)),
];

/// A base mnemonic (lower case).
pub(super) fn is_base_mnemonic(l: &str) -> bool {
    shape_of(l).is_some()
}

/// The shape of base mnemonic `op` (any case).
pub(super) fn shape_of(op: &str) -> Option<Shape> {
    match keyword(op)? {
        Keyword::Mnemonic(shape) => Some(shape),
        _ => None,
    }
}

/// One instruction's operands, split on top-level commas, and where the
/// operand text ends (the column of "Missing argument(s)").
struct Operands<'t> {
    ops: Vec<&'t [Tok]>,
    end: usize,
}

impl<'t> Operands<'t> {
    /// The operands of `toks` split on top-level commas (none when there
    /// are no tokens).
    fn split(toks: &'t [Tok], end: usize) -> Self {
        let ops = if toks.is_empty() {
            Vec::new()
        } else {
            split_toks(toks)
        };
        Operands { ops, end }
    }

    /// Error 128 (too few) or 211 (too many, at the first extra operand)
    /// unless the count is in `n`.
    fn want(&self, n: std::ops::RangeInclusive<usize>) -> Result<(), E> {
        let len = self.ops.len();
        if n.contains(&len) {
            Ok(())
        } else if len < *n.start() {
            err(Some(128), "Missing argument(s)", self.end)
        } else {
            let c = self
                .ops
                .get(*n.end())
                .and_then(|o| o.first())
                .map(|t| t.col)
                .unwrap_or(self.end);
            err(Some(211), "Extraneous arguments on the line", c)
        }
    }

    /// Operand `i`, not empty (else Error 128).
    fn get(&self, i: usize) -> Result<&'t [Tok], E> {
        match self.ops.get(i) {
            Some(o) if !o.is_empty() => Ok(o),
            _ => err(Some(128), "Missing argument(s)", self.end),
        }
    }

    /// The column of an operand (the end of the text when it is empty).
    fn col(&self, o: &[Tok]) -> usize {
        o.first().map(|t| t.col).unwrap_or(self.end)
    }
}

/// The operand counts of each shape.
fn arity(shape: Shape) -> std::ops::RangeInclusive<usize> {
    match shape {
        FileDest(_) => 1..=2,
        File(_) | Literal(_) | Branch(..) | Tris => 1..=1,
        FileBit(_) => 2..=2,
        Bare(_) => 0..=0,
    }
}

impl Asm<'_> {
    /// Assemble base mnemonic `op` (lower case) with operand tokens `toks`
    /// ending at column `end`. On an error the word is still counted, so
    /// one error does not move every later label.
    pub(super) fn instruction(
        &mut self,
        op: &str,
        toks: &[Tok],
        opcol: usize,
        end: usize,
        line: &Line,
    ) -> Result<(), E> {
        let insn = match self.insn_word(op, toks, opcol, end, line) {
            Ok(i) => i,
            Err(e) => {
                self.pc += 1;
                return Err(e);
            }
        };
        self.put_word(insn, opcol)
    }

    /// The word of base mnemonic `op` (lower case; anything else is Error
    /// 181) from its operand tokens.
    pub(super) fn insn_word(
        &mut self,
        op: &str,
        toks: &[Tok],
        opcol: usize,
        end: usize,
        line: &Line,
    ) -> Result<u16, E> {
        let Some(shape) = shape_of(op) else {
            return err(Some(181), format!("Unknown opcode: \"{op}\""), opcol);
        };
        let ops = Operands::split(toks, end);
        ops.want(arity(shape))?;
        if matches!(shape, Tris | Bare(Insn::Option)) {
            self.diag(
                Severity::Warning,
                Some(224),
                line,
                opcol,
                format!("Use of this instruction is not recommended: \"{op}\""),
            );
        }
        let insn = match shape {
            FileDest(make) => {
                let f = self.file_operand(&ops, 0, line)?;
                make(f, self.dest_operand(&ops, opcol, line)?)
            }
            File(make) => make(self.file_operand(&ops, 0, line)?),
            FileBit(make) => {
                let f = self.file_operand(&ops, 0, line)?;
                make(f, self.bit_operand(&ops, line)?)
            }
            Literal(make) => {
                let o = ops.get(0)?;
                let v = self.operand(o, end, RelocType::Low)?;
                make(self.lit8(v, ops.col(o), line))
            }
            Branch(make, kind) => make(self.branch_target(&ops, kind)?),
            Tris => return Ok(0x0060 | (self.file_operand(&ops, 0, line)? as u16 & 0x1F)),
            Bare(insn) => insn,
        };
        Ok(encode(insn))
    }

    /// File register operand `i`, checked ([`Asm::file_reg`]).
    fn file_operand(&mut self, ops: &Operands, i: usize, line: &Line) -> Result<u8, E> {
        let o = ops.get(i)?;
        let v = self.operand(o, ops.end, RelocType::F)?;
        Ok(self.file_reg(v, ops.col(o), line))
    }

    /// The destination, the second operand: `w`/`f` (unless defined as
    /// symbols) or an expression whose bit 0 is used (Warning 202 unless 0
    /// or 1); absent, the file (Message 305).
    fn dest_operand(&mut self, ops: &Operands, opcol: usize, line: &Line) -> Result<Dest, E> {
        let Some(dt) = ops.ops.get(1).copied() else {
            self.diag(
                Severity::Message,
                Some(305),
                line,
                opcol,
                "Using default destination of 1 (file).",
            );
            return Ok(Dest::F);
        };
        if let [Tok {
            kind: TokKind::Ident(n),
            ..
        }] = dt
        {
            if !self.syms.contains_key(n.as_str()) {
                if n.eq_ignore_ascii_case("w") {
                    return Ok(Dest::W);
                }
                if n.eq_ignore_ascii_case("f") {
                    return Ok(Dest::F);
                }
            }
        }
        let v = self.eval_toks(dt, ops.end)?;
        if v != 0 && v != 1 {
            self.diag(
                Severity::Warning,
                Some(202),
                line,
                ops.col(dt),
                format!(
                    "Argument out of range. Least significant bits used. {} ({})",
                    v as i32,
                    c_hex(v)
                ),
            );
        }
        Ok(if v & 1 == 0 { Dest::W } else { Dest::F })
    }

    /// The bit number, the second operand: outside 0..=7, Warning 202 and
    /// the low three bits.
    fn bit_operand(&mut self, ops: &Operands, line: &Line) -> Result<u8, E> {
        let bo = ops.get(1)?;
        let b = self.eval_toks(bo, ops.end)?;
        if !(0..=7).contains(&b) {
            let why = if b < 0 {
                format!("Bit{{{b}}} < 0.")
            } else {
                format!("Bit{{{b}}} > 7.")
            };
            self.diag(
                Severity::Warning,
                Some(202),
                line,
                ops.col(bo),
                format!("Argument out of range. Least significant bits used. {why}"),
            );
        }
        Ok((b & 7) as u8)
    }

    /// A CALL/GOTO target: gpasm 1.4 uses the low 11 bits of any target,
    /// silently (no page-crossing message either). Pass 2 of an absolute
    /// assembly records the full target for the memory report.
    fn branch_target(&mut self, ops: &Operands, kind: RelocType) -> Result<u16, E> {
        let o = ops.get(0)?;
        let v = self.operand(o, ops.end, kind)?;
        if self.pass == 2 && self.reloc.is_none() {
            self.branches.push((self.pc, v as u32 & 0x1FFF));
        }
        Ok((v & 0x7FF) as u16)
    }

    /// gpasm's checks of a file-register operand: Warning 219 past
    /// `__maxram` or in `__badram`, Message 302 outside bank 0; the
    /// register's low 7 bits are used.
    pub(super) fn file_reg(&mut self, v: i64, col: usize, line: &Line) -> u8 {
        if v < 0 || v > self.maxram {
            self.diag(
                Severity::Warning,
                Some(219),
                line,
                col,
                format!(
                    "Invalid RAM location specified. Register{{{:#x}}} > MAXRAM{{{:#x}}}",
                    v as u32, self.maxram as u32
                ),
            );
        } else if self.badram.iter().any(|&(lo, hi)| (lo..=hi).contains(&v)) {
            self.diag(
                Severity::Warning,
                Some(219),
                line,
                col,
                format!(
                    "Invalid RAM location specified. Address{{{:#x}}} in BADRAM.",
                    v as u32
                ),
            );
        }
        let bank = (v as u32) & 0x180;
        if bank != 0 {
            self.diag(
                Severity::Message,
                Some(302),
                line,
                col,
                format!(
                    "Register in operand not in bank 0. Ensure that bank bits are correct. \
                     Bank_bits = {bank:#x}, register{{{}}}.",
                    c_hex(v & 0x7F)
                ),
            );
        }
        (v & 0x7F) as u8
    }

    /// An 8-bit literal: outside -255..=255, Warning 202 and the low byte.
    pub(super) fn lit8(&mut self, v: i64, col: usize, line: &Line) -> u8 {
        let t = v & 0xFF;
        if !(-255..=255).contains(&v) {
            self.diag(
                Severity::Warning,
                Some(202),
                line,
                col,
                format!(
                    "Argument out of range. Least significant bits used. {} ({}) => {t} ({})",
                    v as i32,
                    c_hex(v),
                    c_hex(t)
                ),
            );
        }
        t as u8
    }
}

/// C's `%#x` of a 32-bit value (`0` for zero, else `0x...`).
pub(in crate::asm::engine) fn c_hex(v: i64) -> String {
    let u = v as u32;
    if u == 0 {
        "0".into()
    } else {
        format!("{u:#x}")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every table entry builds the instruction that the emulator's
    /// instruction set names by that mnemonic, and every shape has the
    /// operand count of its instructions.
    #[test]
    fn table_matches_the_instruction_set() {
        for &(name, shape) in MNEMONICS {
            let insn = match shape {
                FileDest(make) => make(0x21, Dest::W),
                File(make) => make(0x21),
                FileBit(make) => make(0x21, 3),
                Literal(make) => make(0x5A),
                Branch(make, _) => make(0x123),
                Tris => Insn::Tris { f: 6 },
                Bare(insn) => insn,
            };
            assert_eq!(insn.mnemonic(), name);
            // The bit, literal or target operand; TRIS's operand is a port
            // number, not a file register, to the instruction set.
            let operands = usize::from(insn.file().is_some())
                + usize::from(insn.dest().is_some())
                + usize::from(matches!(shape, FileBit(_) | Literal(_) | Branch(..) | Tris));
            assert_eq!(*arity(shape).end(), operands, "{name}");
        }
        assert_eq!(MNEMONICS.len(), 37);
    }

    #[test]
    fn c_hex_is_printf_hash_x() {
        assert_eq!(c_hex(0), "0");
        assert_eq!(c_hex(0x1F), "0x1f");
        assert_eq!(c_hex(-1), "0xffffffff");
    }
}
