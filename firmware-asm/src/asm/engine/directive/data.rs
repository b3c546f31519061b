//! Data directives: `dw`/`data`, `db`, `da`, `dt`, `de` and `fill`, with
//! gpasm's packing and truncation rules (Warning 202, Message 303).

use picsim_emulator::isa::Insn;

use super::super::encode::{c_hex, is_base_mnemonic};
use super::super::lexer::{Tok, TokKind};
use super::super::syntax::{read_ident, split_args};
use super::super::{err, Asm, Line, E};
use super::{DataOp, Stmt};
use crate::asm::Severity;

/// One operand of a data directive: a value, or a string's bytes.
pub(in crate::asm::engine) type DataItem = Result<i64, Vec<u8>>;

/// The bytes of `items`: a value is one byte, a string its characters.
fn bytes_of(items: &[DataItem]) -> Vec<i64> {
    let mut b = Vec::new();
    for it in items {
        match it {
            Ok(v) => b.push(*v),
            Err(s) => b.extend(s.iter().map(|&c| c as i64)),
        }
    }
    b
}

impl Asm<'_> {
    /// Data directive `op` (the label first; object mode's idata and
    /// relocatable words through `reloc_data`).
    pub(super) fn data(&mut self, op: DataOp, s: &Stmt) -> Result<(), E> {
        self.place_label(s)?;
        if self.reloc_data(op, s)? {
            return Ok(());
        }
        let (rest, col, line) = (s.rest, s.rest_col, s.line);
        if op == DataOp::Fill {
            return self.fill(rest, col, line);
        }
        let items = self.data_items(rest, col)?;
        if items.is_empty() {
            return err(Some(128), "Missing argument(s)", col);
        }
        match op {
            DataOp::Dt => {
                for v in bytes_of(&items) {
                    let k = (v & 0xFF) as u8;
                    self.put_insn(Insn::Retlw { k }, col)?;
                }
                Ok(())
            }
            DataOp::De => {
                for v in bytes_of(&items) {
                    self.put_word((v & 0xFF) as u16, col)?;
                }
                Ok(())
            }
            DataOp::Db => self.db(&items, col, line),
            DataOp::Da => self.da(&items, col, line),
            // dw, data (fill returned above)
            _ => self.dw(&items, col, line),
        }
    }

    /// Values of a data directive's operands: strings as bytes, expressions as one value.
    pub(in crate::asm::engine) fn data_items(
        &mut self,
        rest: &str,
        col: usize,
    ) -> Result<Vec<DataItem>, E> {
        let mut out = Vec::new();
        for (off, arg) in split_args(rest) {
            let toks = self.lex(&arg, col + off)?;
            if let [Tok {
                kind: TokKind::Str(s),
                ..
            }] = toks.as_slice()
            {
                out.push(Err(s.clone()));
            } else {
                out.push(Ok(self.eval_toks(&toks, col + off + arg.len())?));
            }
        }
        Ok(out)
    }

    /// `fill value, count`: `count` words of `value`, which may be an
    /// instruction in parentheses (`fill (goto $), 4`).
    fn fill(&mut self, rest: &str, col: usize, line: &Line) -> Result<(), E> {
        let args = split_args(rest);
        if args.len() != 2 {
            return err(Some(128), "fill needs a value and a count", col);
        }
        let count = self.eval_str(&args[1].1, col + args[1].0)?;
        if !(0..=0x2200).contains(&count) {
            return err(
                Some(126),
                format!("fill count {count} out of range"),
                col + args[1].0,
            );
        }
        let vt = args[0].1.trim();
        let inner = vt
            .strip_prefix('(')
            .and_then(|s| s.strip_suffix(')'))
            .map(str::trim);
        let insn_text = inner.filter(|s| {
            let w = &s[..read_ident(s.as_bytes(), 0)];
            is_base_mnemonic(&w.to_ascii_lowercase())
        });
        for _ in 0..count {
            let word = match insn_text {
                Some(s) => {
                    let n = read_ident(s.as_bytes(), 0);
                    let base = col + args[0].0 + 1;
                    let toks = self.lex(&s[n..], base + n)?;
                    let op = s[..n].to_ascii_lowercase();
                    self.insn_word(&op, &toks, base, base + s.len(), line)?
                }
                None => (self.eval_str(vt, col + args[0].0)? & 0x3FFF) as u16,
            };
            self.put_word(word, col)?;
        }
        Ok(())
    }

    /// `db`: bytes two a word, high byte first (Warning 202 outside
    /// -128..=255).
    fn db(&mut self, items: &[DataItem], col: usize, line: &Line) -> Result<(), E> {
        let b = bytes_of(items);
        for &v in &b {
            if !(-128..=255).contains(&v) {
                self.diag(
                    Severity::Warning,
                    Some(202),
                    line,
                    col,
                    format!(
                        "Argument out of range. Least significant bits used. {} ({}) > 0xff",
                        v as i32,
                        c_hex(v)
                    ),
                );
            }
        }
        for pair in b.chunks(2) {
            let w = ((pair[0] & 0xFF) << 8) | pair.get(1).map(|x| x & 0xFF).unwrap_or(0);
            self.word_303(w, line, col)?;
        }
        Ok(())
    }

    /// `da`: a value a word; a string two 7-bit characters a word.
    fn da(&mut self, items: &[DataItem], col: usize, line: &Line) -> Result<(), E> {
        for it in items {
            match it {
                Ok(v) => self.word_303(*v, line, col)?,
                Err(s) => {
                    for pair in s.chunks(2) {
                        let w = ((pair[0] as i64 & 0x7F) << 7)
                            | pair.get(1).map(|&x| x as i64 & 0x7F).unwrap_or(0);
                        self.put_word(w as u16, col)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// `dw`/`data`: a value a word; a string two characters a word, high
    /// byte first.
    fn dw(&mut self, items: &[DataItem], col: usize, line: &Line) -> Result<(), E> {
        for it in items {
            match it {
                Ok(v) => self.word_303(*v, line, col)?,
                Err(s) => {
                    for pair in s.chunks(2) {
                        let w =
                            ((pair[0] as i64) << 8) | pair.get(1).map(|&x| x as i64).unwrap_or(0);
                        self.word_303(w, line, col)?;
                    }
                }
            }
        }
        Ok(())
    }

    /// A data word: gpasm keeps 16 bits, then truncates a word wider than
    /// 14 bits with Message 303.
    fn word_303(&mut self, v: i64, line: &Line, col: usize) -> Result<(), E> {
        let v = v & 0xFFFF;
        if v > 0x3FFF {
            self.diag(
                Severity::Message,
                Some(303),
                line,
                col,
                format!("Program word too large. Truncated to core size: 0x{v:04X}"),
            );
        }
        self.put_word((v & 0x3FFF) as u16, col)
    }
}
