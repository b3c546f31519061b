//! Device directives: the configuration word (`__config`, `__fuses`), the
//! ID locations (`__idlocs`) and the data memory limits (`__maxram`,
//! `__badram`), with gpasm's checks and diagnostics.

use super::super::lexer::TokKind;
use super::super::syntax::split_args;
use super::super::{err, Asm, Line, E};
use super::{split_toks, syntax};
use crate::asm::Severity;

impl Asm<'_> {
    /// `__config [addr,] value` and `__fuses value`: a value wider than
    /// 14 bits is truncated with Message 303.
    pub(super) fn config(
        &mut self,
        rest: &str,
        col: usize,
        opcol: usize,
        line: &Line,
    ) -> Result<(), E> {
        let args = split_args(rest);
        let (addr, (off, vtext)) = match args.len() {
            0 => return err(Some(128), "Missing argument(s).", col),
            1 => (0x2007, args[0].clone()),
            2 => (self.eval_str(&args[0].1, col + args[0].0)?, args[1].clone()),
            _ => return syntax(col + args[2].0),
        };
        let v = self.eval_str(&vtext, col + off)?;
        if addr != 0x2007 {
            return err(
                Some(126),
                format!("Configuration address 0x{addr:X} is not 0x2007"),
                col,
            );
        }
        if !(0..=0x3FFF).contains(&v) {
            self.diag(
                Severity::Message,
                Some(303),
                line,
                col + off,
                format!(
                    "Program word too large. Truncated to core size: 0x{:04X}",
                    v as u32
                ),
            );
        }
        let save = self.pc;
        self.pc = 0x2007;
        self.config_write = true;
        let r = self.put_word((v & 0x3FFF) as u16, opcol);
        self.config_write = false;
        self.pc = save;
        if let Some(l) = self.cur_list.as_mut() {
            l.addr = Some(0x2007);
        }
        r
    }

    /// `__idlocs value`: four nibbles at 0x2000-0x2003; a value wider than
    /// 16 bits keeps its last four hex digits (Message 304).
    pub(super) fn idlocs(
        &mut self,
        rest: &str,
        col: usize,
        opcol: usize,
        line: &Line,
    ) -> Result<(), E> {
        let v = self.eval_str(rest, col)?;
        if !(0..=0xFFFF).contains(&v) {
            self.diag(
                Severity::Message,
                Some(304),
                line,
                col,
                format!(
                    "An ID Locations value too large. Last four hex digits used: 0x{:X} ==> 0x{:04X}",
                    v as u32,
                    v & 0xFFFF
                ),
            );
        }
        let save = self.pc;
        self.pc = 0x2000;
        self.config_write = true;
        let mut r = Ok(());
        for k in 0..4 {
            let nib = ((v >> (12 - 4 * k)) & 0xF) as u16;
            r = r.and(self.put_word(nib, opcol));
        }
        self.config_write = false;
        self.pc = save;
        r
    }

    /// `__maxram addr`: the highest data address (Warning 219 above it).
    pub(super) fn maxram_directive(&mut self, rest: &str, col: usize) -> Result<(), E> {
        self.maxram = self.eval_str(rest, col)?;
        Ok(())
    }

    /// `__badram a[-b], ...`: data addresses that are not implemented
    /// (Warning 219 on use).
    pub(super) fn badram_directive(
        &mut self,
        rest: &str,
        col: usize,
        line: &Line,
    ) -> Result<(), E> {
        let toks = self.lex(rest, col)?;
        if toks.is_empty() {
            return err(Some(128), "Missing argument(s).", col);
        }
        for arg in split_toks(&toks) {
            let Some(first) = arg.first() else {
                return err(Some(128), "Missing argument(s).", col + rest.len());
            };
            if let TokKind::Str(s) = &first.kind {
                return err(
                    Some(124),
                    format!("Illegal argument: \"{}\"", String::from_utf8_lossy(s)),
                    first.col,
                );
            }
            // A range `a-b`: the first top-level binary minus.
            let mut depth = 0;
            let mut dash = None;
            for (k, t) in arg.iter().enumerate().skip(1) {
                match t.kind {
                    TokKind::Op("(") => depth += 1,
                    TokKind::Op(")") => depth -= 1,
                    TokKind::Op("-") if depth == 0 => {
                        let prev_is_op = matches!(&arg[k - 1].kind, TokKind::Op(o) if *o != ")");
                        if !prev_is_op {
                            dash = Some(k);
                            break;
                        }
                    }
                    _ => {}
                }
            }
            let end_col = arg.last().map(|t| t.col + 1).unwrap_or(col);
            let (lo, hi) = match dash {
                Some(k) => {
                    if k + 1 >= arg.len() {
                        return syntax(end_col);
                    }
                    let lo = self.eval_toks(&arg[..k], arg[k].col)?;
                    let hi = self.eval_toks(&arg[k + 1..], end_col)?;
                    (lo, hi)
                }
                None => {
                    let v = self.eval_toks(arg, end_col)?;
                    (v, v)
                }
            };
            if lo > hi {
                self.diag(
                    Severity::Warning,
                    Some(219),
                    line,
                    first.col,
                    format!(
                        "Invalid RAM location specified. Start{{{:#x}}} > End{{{:#x}}}",
                        lo as u32, hi as u32
                    ),
                );
                continue;
            }
            self.badram.push((lo, hi));
        }
        Ok(())
    }
}
