//! The engine's relocatable-mode hooks (a child module of `engine`, so the
//! engine itself only calls them): section directives, `extern`/`global`,
//! operands with relocatable symbols, `banksel`/`pagesel`/`bankisel` on
//! them, idata, and the two-pass driver that hands the sections to
//! [`super::super::coff`].

use std::rc::Rc;

use super::super::reloc::{Kind, RelocType, State};
use super::super::{AsmError, AsmOptions, Diagnostic, Severity};
use super::directive::{DataOp, ObjectOp, Select, Stmt};
use super::lexer::{Tok, TokKind};
use super::{err, split_args, Asm, Flow, Line, SymClass, E};

impl Asm<'_> {
    fn state(&mut self) -> &mut State {
        self.reloc.as_mut().expect("relocatable mode")
    }

    /// `code`, `udata`, `udata_shr`, `udata_ovr`, `idata`, `extern`, `global`.
    pub(super) fn reloc_directive(&mut self, op: ObjectOp, s: &Stmt) -> Result<Flow, E> {
        let (label, rest, rest_col, line) = (&s.label, s.rest, s.rest_col, s.line);
        match op {
            ObjectOp::Extern => {
                for (off, name) in split_args(rest) {
                    let name = name.trim().to_string();
                    let v = self.state().declare_extern(&name);
                    self.define_sym(&name, v, SymClass::Label, rest_col + off)?;
                }
            }
            ObjectOp::Global => {
                for (_, name) in split_args(rest) {
                    let name = name.trim().to_string();
                    let (f, l) = (line.file.clone(), line.lineno);
                    self.state().globals.push((name, f, l));
                }
            }
            ObjectOp::Section(kind) => {
                let addr = if rest.trim().is_empty() {
                    None
                } else {
                    let v = self.eval_str(rest, rest_col)?;
                    if !(0..0x2000).contains(&v) {
                        return err(
                            Some(126),
                            format!("Section address 0x{v:X} out of range"),
                            rest_col,
                        );
                    }
                    Some(v as u32)
                };
                let name = label.as_ref().map(|(n, _)| n.as_str());
                let pc = self.pc;
                let col = label.as_ref().map(|l| l.1).unwrap_or(rest_col);
                self.pc = self.state().open(kind, name, addr, pc).map_err(|m| E {
                    code: Some(1102),
                    msg: m,
                    col,
                })?;
                if let Some(l) = self.cur_list.as_mut() {
                    l.addr = Some(self.pc);
                }
            }
        }
        Ok(Flow::Next)
    }

    /// The label value in relocatable mode (a tag), `None` in absolute mode.
    pub(super) fn reloc_label(&mut self, name: &str, col: usize) -> Result<Option<i64>, E> {
        let pc = self.pc;
        match self.reloc.as_mut() {
            None => Ok(None),
            Some(r) => r.label(name, pc).map(Some).map_err(|m| E {
                code: Some(1102),
                msg: m,
                col,
            }),
        }
    }

    /// `put_word` in relocatable mode: into the current section.
    pub(super) fn reloc_put_word(&mut self, word: u16, col: usize) -> Result<(), E> {
        let addr = self.pc;
        self.pc += 1;
        if let Some(l) = self.cur_list.as_mut() {
            if l.addr.is_none() {
                l.addr = Some(addr);
            }
            l.words.push(word);
        }
        let src = self.src.clone();
        let obj = self.object_name.clone();
        let r = self.state();
        let res = if addr >= 0x2000 {
            // __config: gpasm's absolute section `.config_ADDR_OBJECT`.
            r.put_absolute(&format!(".config_{addr:04X}_{obj}"), addr, word, src)
        } else {
            r.put_word(addr, word, src)
        };
        res.map_err(|m| E {
            code: Some(1102),
            msg: m,
            col,
        })
    }

    /// gpasm's rules for expressions with relocatable symbols, checked
    /// before an expression is evaluated in relocatable mode: `A - B` of
    /// two labels of one section is their distance, a constant (also in
    /// parentheses and under `high`/`low`/`upper`); any other expression
    /// with two or more relocatable symbols (`2*(b-a)`, `b - a + 5`, labels
    /// of two sections, an extern) is gpasm's Error 151. `None`: not such
    /// an expression.
    pub(super) fn reloc_constant(&self, toks: &[Tok], end: usize) -> Result<Option<i64>, E> {
        let Some(r) = self.reloc.as_deref() else {
            return Ok(None);
        };
        let rel = |t: &Tok| matches!(&t.kind, TokKind::Ident(n) if r.id_of(n).is_some());
        if toks.iter().filter(|t| rel(t)).count() < 2 {
            return Ok(None);
        }
        let col = toks.first().map_or(end, |t| t.col);
        let mut inner = toks;
        let mut sel = None;
        if let [Tok {
            kind: TokKind::Ident(n),
            ..
        }, rest @ ..] = inner
        {
            sel = match n.to_ascii_lowercase().as_str() {
                "high" => Some(8),
                "low" => Some(0),
                "upper" => Some(16),
                _ => None,
            };
            if sel.is_some() {
                inner = rest;
            }
        }
        while let [Tok {
            kind: TokKind::Op("("),
            ..
        }, mid @ .., Tok {
            kind: TokKind::Op(")"),
            ..
        }] = inner
        {
            inner = mid;
        }
        if let [Tok {
            kind: TokKind::Ident(a),
            ..
        }, Tok {
            kind: TokKind::Op("-"),
            ..
        }, Tok {
            kind: TokKind::Ident(b),
            ..
        }] = inner
        {
            if let (Some((sa, va)), Some((sb, vb))) = (r.label_at(a), r.label_at(b)) {
                if sa == sb {
                    let d = i64::from(va) - i64::from(vb);
                    return Ok(Some(sel.map_or(d, |s| (d >> s) & 0xFF)));
                }
            }
        }
        err(
            Some(151),
            "Operand contains unresolvable labels or is too complex.",
            col,
        )
    }

    /// Evaluate an instruction operand; a relocatable one becomes 0 plus a
    /// relocation of `kind` (literal operands: `high`/`low`/`upper` choose,
    /// plain is LOW).
    pub(super) fn operand(&mut self, toks: &[Tok], end: usize, kind: RelocType) -> Result<i64, E> {
        if self.reloc.is_none() {
            return self.eval_toks(toks, end);
        }
        let sel = match toks.first() {
            Some(Tok {
                kind: TokKind::Ident(n),
                ..
            }) if toks.len() > 1 => match n.to_ascii_lowercase().as_str() {
                "high" => Some(RelocType::High),
                "low" => Some(RelocType::Low),
                "upper" => Some(RelocType::Upper),
                _ => None,
            },
            _ => None,
        };
        let inner = if sel.is_some() { &toks[1..] } else { toks };
        let v = self.eval_toks(inner, end)?;
        let decoded = if self.tagged_seen {
            State::decode(v)
        } else {
            None
        };
        let Some((id, off)) = decoded else {
            if self.tagged_seen {
                return err(
                    Some(1102),
                    "relocatable symbol in an expression picsim cannot relocate \
                     (use sym, sym+k, high/low/upper sym+k)",
                    toks.first().map(|t| t.col).unwrap_or(end),
                );
            }
            return if sel.is_some() {
                self.eval_toks(toks, end)
            } else {
                Ok(v)
            };
        };
        let kind = sel.unwrap_or(kind);
        let col = toks.first().map(|t| t.col).unwrap_or(end);
        self.add_reloc(id, off, kind, col)?;
        Ok(0)
    }

    fn add_reloc(&mut self, id: usize, off: i64, kind: RelocType, col: usize) -> Result<(), E> {
        let pc = self.pc;
        let r = self.state();
        let Some((sym, off)) = r.symbol_for(id, off, pc) else {
            return err(
                Some(1102),
                "relocatable expression picsim cannot relocate",
                col,
            );
        };
        r.reloc(pc, sym, off, kind).map_err(|m| E {
            code: Some(1102),
            msg: m,
            col,
        })
    }

    /// `banksel`/`pagesel`/`bankisel` on a relocatable symbol: placeholder
    /// words and one relocation. `false` when the operand is absolute.
    pub(super) fn reloc_select(
        &mut self,
        which: Select,
        rest: &str,
        rest_col: usize,
        opcol: usize,
    ) -> Result<bool, E> {
        if self.reloc.is_none() {
            return Ok(false);
        }
        let v = self.eval_str(rest, rest_col)?;
        if !self.tagged_seen {
            return Ok(false);
        }
        let Some((id, off)) = State::decode(v) else {
            return Ok(false);
        };
        let (kind, words) = match which {
            Select::Banksel => (RelocType::Banksel, 2),
            Select::Bankisel => (RelocType::Ibanksel, 1),
            Select::Pagesel => (RelocType::PageselBits, 2),
        };
        self.add_reloc(id, off, kind, rest_col)?;
        for _ in 0..words {
            self.put_word(0, opcol)?;
        }
        Ok(true)
    }

    /// `res` in a data section: reserve bytes. `false` elsewhere.
    pub(super) fn reloc_res(&mut self, n: i64) -> bool {
        let pc = self.pc;
        match self.reloc.as_mut() {
            Some(r) if r.current().is_some_and(|s| s.kind != Kind::Code) => {
                r.reserve(pc, n as u32);
                self.pc += n as u32;
                true
            }
            _ => false,
        }
    }

    /// Data directives in relocatable mode: bytes in an idata section,
    /// relocatable words (`dw`/`data`/`dt` of symbols) in a code section.
    /// `false` when the ordinary path applies.
    pub(super) fn reloc_data(&mut self, op: DataOp, s: &Stmt) -> Result<bool, E> {
        let (rest, col) = (s.rest, s.rest_col);
        let Some(kind) = self.reloc.as_ref().map(|r| r.current().map(|s| s.kind)) else {
            return Ok(false);
        };
        match kind {
            Some(Kind::Idata) => {
                let items = self.data_items(rest, col)?;
                let mut bytes = Vec::new();
                for it in items {
                    match (op, it) {
                        (_, Err(s)) => bytes.extend(s),
                        (DataOp::Db | DataOp::De, Ok(v)) => bytes.push((v & 0xFF) as u8),
                        (DataOp::Dw, Ok(v)) => bytes.extend(((v & 0xFFFF) as u16).to_le_bytes()),
                        _ => {
                            return err(
                                Some(1102),
                                format!(
                                    "\"{}\" is not supported in an idata section",
                                    s.op.to_ascii_lowercase()
                                ),
                                col,
                            )
                        }
                    }
                }
                let pc = self.pc;
                self.state().put_bytes(pc, &bytes).map_err(|m| E {
                    code: Some(1102),
                    msg: m,
                    col,
                })?;
                self.pc += bytes.len() as u32;
                Ok(true)
            }
            Some(Kind::Code) if matches!(op, DataOp::Dw | DataOp::Dt) => {
                let items = self.data_items(rest, col)?;
                if items
                    .iter()
                    .all(|i| i.as_ref().map_or(true, |v| State::decode(*v).is_none()))
                {
                    return Ok(false);
                }
                for it in items {
                    let vals: Vec<i64> = match it {
                        Ok(v) => vec![v],
                        Err(s) => s.iter().map(|&b| i64::from(b)).collect(),
                    };
                    for v in vals {
                        let w = match State::decode(v) {
                            Some((id, off)) => {
                                self.add_reloc(id, off, RelocType::All, col)?;
                                0
                            }
                            None => v,
                        };
                        let w = if op == DataOp::Dt {
                            0x3400 | (w & 0xFF)
                        } else {
                            w & 0x3FFF
                        };
                        self.put_word(w as u16, col)?;
                    }
                }
                Ok(true)
            }
            _ => Ok(false),
        }
    }
}

/// Assemble `text` as a relocatable object: the COFF bytes and the
/// warnings.
pub(in super::super) fn assemble_object(
    name: &str,
    text: &str,
    opts: &AsmOptions,
    object_name: &str,
) -> Result<(Vec<u8>, Vec<Diagnostic>), AsmError> {
    let obj = object_name.to_ascii_uppercase();
    let mut p1 = Asm::new(opts, 1, super::Map::default());
    p1.reloc = Some(Box::default());
    p1.object_name = obj.clone();
    p1.run_top(name, text);
    let prev = std::mem::take(&mut p1.syms);
    let next = p1.reloc.as_ref().map(|r| r.next_pass()).unwrap_or_default();
    let mut a = Asm::new(opts, 2, prev);
    a.file_cache = std::mem::take(&mut p1.file_cache);
    a.reloc = Some(Box::new(next));
    a.object_name = obj;
    a.run_top(name, text);

    if a.reloc.as_ref().is_some_and(|r| r.too_many) {
        let line = Line {
            file: Rc::from(name),
            lineno: 0,
            text: Rc::from(""),
        };
        a.diag(
            Severity::Error,
            Some(1102),
            &line,
            0,
            format!(
                "more than {} relocatable symbols in one object",
                super::super::reloc::MAX_SYMBOLS
            ),
        );
    }
    let globals = a
        .reloc
        .as_ref()
        .map(|r| r.globals.clone())
        .unwrap_or_default();
    for (g, file, lineno) in globals {
        let state = a.reloc.as_ref().expect("relocatable mode");
        if !state.is_label(&g) {
            let line = Line {
                file: file.clone(),
                lineno,
                text: Rc::from(""),
            };
            let msg = if state.is_extern(&g) {
                format!("Symbol \"{g}\" is declared both extern and global")
            } else {
                format!("Global symbol \"{g}\" is not defined in this file")
            };
            a.diag(Severity::Error, Some(113), &line, 0, msg);
        }
    }
    if let Some(first) = a.diags.iter().find(|d| d.severity == Severity::Error) {
        return Err(AsmError {
            file: first.file.clone(),
            line: first.line,
            col: first.col,
            code: first.code,
            message: first.message.clone(),
            diagnostics: a.diags.clone(),
        });
    }
    let mut state = a.reloc.take().expect("relocatable mode");
    state.config_last();
    let bytes = super::super::coff::write_object(&state, name);
    Ok((bytes, a.diags))
}
