//! Option and message directives, with gpasm's checks and diagnostics:
//! `list` and its options, `processor`, `radix`, `errorlevel`, `messg`,
//! `error`, and picsim's `.assert`/`.sim`.

use super::super::lexer::{Radix, Tok, TokKind};
use super::super::{err, split_args, Asm, Line, E};
use super::{split_toks, syntax, Stmt};
use crate::asm::{HexFormat, Severity, SimDirective, SimKind};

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
    pub(super) fn processor(&mut self, rest: &str, col: usize, line: &Line) -> Result<(), E> {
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
    pub(super) fn radix_value(&mut self, v: &str, col: usize, line: &Line) -> Result<(), E> {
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

    pub(super) fn radix_directive(&mut self, rest: &str, col: usize, line: &Line) -> Result<(), E> {
        let parts = split_args(rest);
        if parts.len() > 1 {
            return syntax(col + parts[1].0);
        }
        self.radix_value(rest, col, line)
    }

    /// `list` options, validated as gpasm 1.4 does.
    pub(super) fn list_options(&mut self, rest: &str, col: usize, line: &Line) -> Result<(), E> {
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
    pub(super) fn errorlevel(&mut self, rest: &str, col: usize, line: &Line) -> Result<(), E> {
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

    /// `list [options]`: listing on, then the options.
    pub(super) fn list(&mut self, s: &Stmt) -> Result<(), E> {
        self.list_on = true;
        self.list_options(s.rest, s.rest_col, s.line)
    }

    /// `messg "text"`: Message 301, and the text kept for the caller.
    pub(super) fn messg(&mut self, s: &Stmt) -> Result<(), E> {
        let text = self.string_arg(s.rest, s.rest_col)?;
        if self.pass == 2 {
            self.messages.push(text.clone());
        }
        self.diag(
            Severity::Message,
            Some(301),
            s.line,
            s.opcol,
            format!("MESSAGE: \"{text}\""),
        );
        Ok(())
    }

    /// `error "text"`: Error 101.
    pub(super) fn error_directive(&mut self, s: &Stmt) -> Result<(), E> {
        let text = self.string_arg(s.rest, s.rest_col)?;
        err(Some(101), format!("ERROR: ({text})"), s.opcol)
    }

    /// `.assert "text"` / `.sim "text"`: kept (pass 2) with the address
    /// they stand at, for the simulator; nothing is assembled.
    pub(super) fn sim_directive(&mut self, kind: SimKind, s: &Stmt) -> Result<(), E> {
        let text = self.string_arg(s.rest, s.rest_col)?;
        if self.pass == 2 {
            self.asserts.push(SimDirective {
                kind,
                address: self.pc,
                text,
                file: s.line.file.to_string(),
                line: s.line.lineno,
            });
        }
        Ok(())
    }

    /// A string operand: the quoted strings' text (commas between them
    /// ignored), else the operand text without its quotes.
    fn string_arg(&mut self, rest: &str, col: usize) -> Result<String, E> {
        let toks = self.lex(rest, col)?;
        let mut s = String::new();
        for t in &toks {
            match &t.kind {
                TokKind::Str(b) => s.push_str(&String::from_utf8_lossy(b)),
                TokKind::Op(",") => {}
                _ => return Ok(rest.trim().trim_matches('"').to_string()),
            }
        }
        Ok(s)
    }
}
