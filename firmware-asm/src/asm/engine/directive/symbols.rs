//! Symbol directives: `equ`, `set`, `variable`, `constant`, `cblock` …
//! `endc`, and the assignments `name = expr`, `name += expr`, `name++`
//! (gpasm's redefinition rules are in `Asm::define_sym`).

use super::super::expr;
use super::super::syntax::{read_ident, split_args, Head};
use super::super::{err, Asm, SymClass, E};
use super::{Directive, Stmt};

impl Asm<'_> {
    /// `name equ expr` (a constant) and `name set expr` (a variable).
    pub(super) fn equ(&mut self, s: &Stmt, class: SymClass) -> Result<(), E> {
        let what = if class == SymClass::Equ { "equ" } else { "set" };
        let (name, col) = s.label.clone().ok_or(E {
            code: Some(129),
            msg: format!("{what} needs a label"),
            col: s.opcol,
        })?;
        let v = self.eval_str(s.rest, s.rest_col)?;
        if let Some(l) = self.cur_list.as_mut() {
            l.value = Some(v);
        }
        self.define_sym(&name, v, class, col)
    }

    /// `variable a[=v], …` and `constant a=v, …` (a constant needs its
    /// value).
    pub(super) fn variables(&mut self, s: &Stmt, class: SymClass) -> Result<(), E> {
        for (off, arg) in split_args(s.rest) {
            let col = s.rest_col + off;
            let (name, value) = match arg.find('=') {
                Some(eq) => (
                    arg[..eq].trim().to_string(),
                    Some(self.eval_str(&arg[eq + 1..], col + eq + 1)?),
                ),
                None => (arg.clone(), None),
            };
            if value.is_none() && class == SymClass::Equ {
                return err(Some(129), "constant needs a value", col);
            }
            self.define_sym(&name, value.unwrap_or(0), class, col)?;
        }
        Ok(())
    }

    /// `cblock [addr]`: the lines up to `endc` name consecutive addresses
    /// (from `addr`, else where the last cblock ended).
    pub(super) fn cblock(&mut self, s: &Stmt) -> Result<(), E> {
        self.place_label(s)?;
        if !s.rest.trim().is_empty() {
            self.cblock = Some(self.eval_str(s.rest, s.rest_col)?);
        }
        if self.cblock.is_none() {
            return err(Some(128), "cblock needs a start address", s.rest_col);
        }
        self.in_cblock = true;
        Ok(())
    }

    /// One line inside `cblock`: `name`, `name:count`, … (gpasm 1.4: a
    /// count of 0..=512).
    pub(in crate::asm::engine) fn cblock_line(&mut self, text: &str) -> Result<(), E> {
        for (off, item) in split_args(text) {
            let (name, count) = match item.split_once(':') {
                // gpasm 1.4: `name:` needs a size.
                Some((_, c)) if c.trim().is_empty() => {
                    return err(Some(1102), "Parser error: syntax error", off + item.len())
                }
                Some((n, c)) => (n.trim().to_string(), self.eval_str(c, off + n.len() + 1)?),
                None => (item.clone(), 1),
            };
            if name.is_empty() || read_ident(name.as_bytes(), 0) != name.len() {
                return err(Some(1102), format!("bad cblock item \"{item}\""), off);
            }
            if !(0..=0x200).contains(&count) {
                return err(
                    Some(126),
                    format!("cblock size {count} out of range (0..512)"),
                    off,
                );
            }
            let addr = self.cblock.unwrap_or(0);
            self.define_sym(&name, addr, SymClass::Cblock, off)?;
            if self.pass == 2 && count > 0 {
                self.ram.push((addr as u32, count as u32));
            }
            self.cblock = Some(addr + count);
        }
        Ok(())
    }

    /// `name = expr`, `name op= expr`, `name++`, `name--` at column
    /// `off` (`lcol`: the name's): a variable, truncated to 32 bits.
    pub(in crate::asm::engine) fn assign(
        &mut self,
        name: &str,
        t: &str,
        off: usize,
        lcol: usize,
    ) -> Result<(), E> {
        let old = self.syms.get(name).map(|s| s.value);
        let get_old = |me: &Self| -> Result<i64, E> {
            old.ok_or_else(|| E {
                code: Some(113),
                msg: format!("Symbol not previously defined: \"{name}\""),
                col: lcol,
            })
            .or_else(|e| if me.pass == 1 { Ok(0) } else { Err(e) })
        };
        let v = if t.starts_with("++") {
            get_old(self)? + 1
        } else if t.starts_with("--") {
            get_old(self)? - 1
        } else {
            let ops = [
                "<<=", ">>=", "+=", "-=", "*=", "/=", "%=", "&=", "|=", "^=", "=",
            ];
            let op = ops
                .iter()
                .find(|o| t.starts_with(**o))
                .copied()
                .unwrap_or("=");
            let rhs = self.eval_str(&t[op.len()..], off + op.len())?;
            if op == "=" {
                rhs
            } else {
                let a = get_old(self)?;
                match op {
                    "<<=" => expr::shl(a, rhs),
                    ">>=" => expr::shr(a, rhs),
                    "+=" => a + rhs,
                    "-=" => a - rhs,
                    "*=" => a * rhs,
                    "/=" | "%=" if rhs == 0 => return err(Some(1105), "Divide by zero", off),
                    "/=" => a / rhs,
                    "%=" => a % rhs,
                    "&=" => a & rhs,
                    "|=" => a | rhs,
                    _ => a ^ rhs,
                }
            }
        };
        if let Some(l) = self.cur_list.as_mut() {
            l.value = Some(v);
        }
        self.define_sym(name, v as i32 as i64, SymClass::Var, lcol)
    }

    /// A line inside `cblock`: `endc`, or names (after `#define`
    /// substitution and `#v()`).
    pub(in crate::asm::engine) fn cblock_body(
        &mut self,
        raw_code: &str,
        raw_head: &Head,
    ) -> Result<(), E> {
        let op = raw_head.op.as_ref().and_then(|(o, _)| Directive::parse(o));
        if op == Some(Directive::Endc) {
            self.in_cblock = false;
            return Ok(());
        }
        let mut text = self.substitute(raw_code).into_owned();
        if text.contains("#v(") || text.contains("#V(") {
            text = self.expand_hash_v(&text)?;
        }
        self.cblock_line(&text)
    }
}
