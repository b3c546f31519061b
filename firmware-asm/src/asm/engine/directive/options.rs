//! gpasm's option directives, with its checks and diagnostics: `list`
//! options, `processor`, `radix`, `errorlevel`, `__config`/`__fuses`,
//! `__idlocs`, `__maxram` and `__badram`. A child of `engine` (it extends
//! the pass state `Asm`).

use super::super::lexer::{Radix, Tok, TokKind};
use super::super::{err, split_args, Asm, Line, E};
use crate::asm::{HexFormat, Severity};

/// The syntax error gpasm's parser gives (Error 1102).
fn syntax<T>(col: usize) -> Result<T, E> {
    err(Some(1102), "Parser error: syntax error", col)
}

/// Split tokens on top-level commas, keeping empty operands.
fn split_toks(toks: &[Tok]) -> Vec<&[Tok]> {
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    for (k, t) in toks.iter().enumerate() {
        match t.kind {
            TokKind::Op("(") => depth += 1,
            TokKind::Op(")") => depth -= 1,
            TokKind::Op(",") if depth == 0 => {
                out.push(&toks[start..k]);
                start = k + 1;
            }
            _ => {}
        }
    }
    out.push(&toks[start..]);
    out
}

/// True when `toks` is one operand of a unary operator: a number, a name,
/// or one parenthesised group.
fn is_unary_operand(toks: &[Tok]) -> bool {
    match toks {
        [t] => matches!(t.kind, TokKind::Num(_) | TokKind::Ident(_)),
        [first, .., last] if first.kind == TokKind::Op("(") && last.kind == TokKind::Op(")") => {
            // The first '(' must close at the last token.
            let mut depth = 0;
            for (k, t) in toks.iter().enumerate() {
                match t.kind {
                    TokKind::Op("(") => depth += 1,
                    TokKind::Op(")") => {
                        depth -= 1;
                        if depth == 0 && k + 1 != toks.len() {
                            return false;
                        }
                    }
                    _ => {}
                }
            }
            true
        }
        _ => false,
    }
}

/// A plain constant: `2` or `(2)`.
fn constant(toks: &[Tok]) -> Option<i64> {
    match toks {
        [Tok {
            kind: TokKind::Num(n),
            ..
        }] => Some(*n),
        [open, inner @ .., close]
            if open.kind == TokKind::Op("(") && close.kind == TokKind::Op(")") =>
        {
            constant(inner)
        }
        _ => None,
    }
}

impl Asm<'_> {
    /// `processor NAME` (and `list p=NAME`).
    pub(in crate::asm::engine) fn processor(
        &mut self,
        rest: &str,
        col: usize,
        line: &Line,
    ) -> Result<(), E> {
        let name = rest.trim();
        if name.is_empty() {
            return syntax(col);
        }
        if self.opts.processor.is_some() {
            self.diag(
                Severity::Warning,
                Some(215),
                line,
                col,
                "Processor superseded by command line.",
            );
            return Ok(());
        }
        let p = name.to_ascii_lowercase();
        let p = p.trim_start_matches("pic").trim_start_matches('p');
        match picsim_emulator::Part::from_name(p) {
            // A family member: its processor symbol replaces __16F877A, so
            // its header's check passes.
            Some(part) => {
                self.defines.remove("__16F877A");
                self.defines.insert(
                    format!("__{}", &part.name()[3..]),
                    super::super::Define {
                        params: None,
                        body: "1".into(),
                    },
                );
            }
            None => self.diag(
                Severity::Warning,
                Some(215),
                line,
                col,
                format!(
                    "Processor \"{name}\" ignored: picsim assembles for the PIC16F87XA family."
                ),
            ),
        }
        Ok(())
    }

    /// `radix NAME` / `list r=NAME`: an unknown name is Warning 218 (hex),
    /// a number is Error 124.
    pub(in crate::asm::engine) fn radix_value(
        &mut self,
        v: &str,
        col: usize,
        line: &Line,
    ) -> Result<(), E> {
        let v = v.trim();
        if v.is_empty() {
            return err(Some(128), "Missing argument(s).", col);
        }
        self.radix = match v.to_ascii_lowercase().as_str() {
            "hex" | "hexadecimal" => Radix::Hex,
            "dec" | "decimal" => Radix::Dec,
            "oct" | "octal" => Radix::Oct,
            _ if v.starts_with(|c: char| c.is_ascii_digit() || c == '.') => {
                return err(Some(124), "Illegal argument.", col);
            }
            _ => {
                self.diag(
                    Severity::Warning,
                    Some(218),
                    line,
                    col,
                    "Expected dec, oct, hex. Will use hex.",
                );
                Radix::Hex
            }
        };
        Ok(())
    }

    pub(in crate::asm::engine) fn radix_directive(
        &mut self,
        rest: &str,
        col: usize,
        line: &Line,
    ) -> Result<(), E> {
        let parts = split_args(rest);
        if parts.len() > 1 {
            return syntax(col + parts[1].0);
        }
        self.radix_value(rest, col, line)
    }

    /// `list` options, validated as gpasm 1.4 does.
    pub(in crate::asm::engine) fn list_options(
        &mut self,
        rest: &str,
        col: usize,
        line: &Line,
    ) -> Result<(), E> {
        if rest.trim().is_empty() {
            return Ok(());
        }
        let raw: Vec<&str> = rest.split(',').collect();
        if raw.iter().any(|a| a.trim().is_empty()) {
            return syntax(col);
        }
        for (off, arg) in split_args(rest) {
            let acol = col + off;
            let Some((k, v)) = arg.split_once('=') else {
                match arg.to_ascii_lowercase().as_str() {
                    "free" | "fixed" | "wrap" | "nowrap" => continue,
                    _ => return err(Some(124), format!("Illegal argument: \"{arg}\""), acol),
                }
            };
            let (key, v) = (k.trim(), v.trim());
            let vcol = acol + arg.find('=').unwrap_or(0) + 1;
            if v.is_empty() {
                return syntax(vcol);
            }
            match key.to_ascii_lowercase().as_str() {
                "p" => self.processor(v, vcol, line)?,
                "r" => self.radix_value(v, vcol, line)?,
                "f" => {
                    let f = match v.to_ascii_lowercase().as_str() {
                        "inhx8m" => Some(HexFormat::Inhx8m),
                        "inhx32" => Some(HexFormat::Inhx32),
                        "inhx8s" => Some(HexFormat::Inhx8s),
                        "inhx16" => None,
                        _ if self.opts.hex_format.is_some() => None,
                        _ => {
                            return err(
                                Some(124),
                                "Expected inhx8m, inhx8s, inhx16, or inhx32.",
                                vcol,
                            )
                        }
                    };
                    if self.opts.hex_format.is_some() {
                        self.diag(
                            Severity::Warning,
                            Some(217),
                            line,
                            acol,
                            "Hex file format specified on command line.",
                        );
                    } else if f.is_some() {
                        self.hex_format = f;
                    }
                }
                "w" => {
                    let n = self.eval_str(v, vcol)?;
                    if !(0..=2).contains(&n) {
                        return err(Some(124), "Expected w= 0, 1, 2", vcol);
                    }
                    self.errorlevel = n as u8;
                }
                "b" | "c" | "m" | "n" => {
                    self.eval_str(v, vcol)?;
                }
                "x" | "st" | "mm" | "t" => {
                    if !v.eq_ignore_ascii_case("on") && !v.eq_ignore_ascii_case("off") {
                        return err(Some(129), "Expected \"ON\" or \"OFF\".", vcol);
                    }
                }
                _ => return err(Some(124), format!("Illegal argument: \"{key}\""), acol),
            }
        }
        Ok(())
    }

    /// `errorlevel` operands: `0`/`1`/`2`, `-N` (suppress message N),
    /// `+N` (enable it again); bare numbers are decimal here.
    pub(in crate::asm::engine) fn errorlevel(
        &mut self,
        rest: &str,
        col: usize,
        line: &Line,
    ) -> Result<(), E> {
        let saved = self.radix;
        self.radix = Radix::Dec;
        let toks = self.lex(rest, col);
        self.radix = saved;
        let toks = toks?;
        if toks.is_empty() {
            return syntax(col + rest.len());
        }
        let expected = "Expected 0, 1, 2, +|-<message number>.";
        for arg in split_toks(&toks) {
            let acol = arg.first().map(|t| t.col).unwrap_or(col);
            match arg {
                [Tok {
                    kind: TokKind::Op(sign @ ("-" | "+")),
                    ..
                }, tail @ ..] => {
                    if tail.is_empty() {
                        return syntax(acol + 1);
                    }
                    if !is_unary_operand(tail) {
                        return err(Some(124), expected, acol);
                    }
                    let saved = self.radix;
                    self.radix = Radix::Dec;
                    let code = self.eval_toks(tail, acol);
                    self.radix = saved;
                    let code = code?;
                    if *sign == "-" {
                        if (100..200).contains(&code) {
                            self.diag(
                                Severity::Warning,
                                Some(222),
                                line,
                                acol,
                                "Error messages cannot be disabled.",
                            );
                        } else if let Ok(c) = u16::try_from(code) {
                            self.suppressed.insert(c);
                        }
                    } else if let Ok(c) = u16::try_from(code) {
                        self.suppressed.remove(&c);
                    }
                }
                _ => match constant(arg) {
                    Some(n @ 0..=2) => self.errorlevel = n as u8,
                    Some(_) => return err(Some(124), "Expected w= 0, 1, 2", acol),
                    None => return err(Some(124), expected, acol),
                },
            }
        }
        Ok(())
    }

    /// `__config [addr,] value` and `__fuses value`: a value wider than
    /// 14 bits is truncated with Message 303.
    pub(in crate::asm::engine) fn config(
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
    pub(in crate::asm::engine) fn idlocs(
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
    pub(in crate::asm::engine) fn maxram_directive(
        &mut self,
        rest: &str,
        col: usize,
    ) -> Result<(), E> {
        self.maxram = self.eval_str(rest, col)?;
        Ok(())
    }

    /// `__badram a[-b], ...`: data addresses that are not implemented
    /// (Warning 219 on use).
    pub(in crate::asm::engine) fn badram_directive(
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
