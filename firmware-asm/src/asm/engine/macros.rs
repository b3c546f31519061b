//! Text-level expansion: macros (`macro`/`endm` captured, `local` names
//! renamed, expanded at each call), `while`/`endw` loops (at most
//! [`WHILE_LIMIT`] iterations), `#define` substitution (object- and
//! function-like, repeated for nested defines) and `#v(expr)`.

use std::borrow::Cow;
use std::rc::Rc;

use super::lexer::{comment_start, ident_start};
use super::syntax::{line_directive, read_ident, split_args, split_head, Head};
use super::{err, Asm, Directive, Flow, Line, Map, E, NEST_LIMIT, WHILE_LIMIT};

/// A `#define`: its parameters when function-like, and its body.
#[derive(Clone, Debug)]
pub(super) struct Define {
    pub(super) params: Option<Vec<String>>,
    pub(super) body: String,
}

/// A captured `macro`: its parameter names and body lines.
#[derive(Debug)]
pub(super) struct Macro {
    pub(super) params: Vec<String>,
    pub(super) body: Vec<Line>,
}

/// Callback of [`replace_idents`]: (identifier, text after it, end offset) →
/// (replacement, offset where the unreplaced text resumes).
type Replacer<'a> = dyn FnMut(&str, &str, usize) -> Option<(String, usize)> + 'a;

/// Replace whole identifiers of `text` (outside quotes) via `f`.
fn replace_idents(text: &str, f: &mut Replacer<'_>) -> Option<String> {
    let b = text.as_bytes();
    let mut out = String::new();
    let mut changed = false;
    let mut i = 0;
    let mut last = 0;
    while i < b.len() {
        let c = b[i];
        if c == b'"' || c == b'\'' {
            // A prefixed literal H'..' is handled as quotes too: skip them.
            let q = c;
            i += 1;
            while i < b.len() && b[i] != q {
                if b[i] == b'\\' {
                    i += 1;
                }
                i += 1;
            }
            i += 1;
            continue;
        }
        if c.is_ascii_digit() {
            while i < b.len() && b[i].is_ascii_alphanumeric() {
                i += 1;
            }
            continue;
        }
        if ident_start(c) && c != b'.' {
            let j = read_ident(b, i);
            let word = &text[i..j];
            if let Some((rep, consumed_to)) = f(word, &text[j..], j) {
                out.push_str(&text[last..i]);
                out.push_str(&rep);
                last = consumed_to;
                i = consumed_to;
                changed = true;
                continue;
            }
            i = j;
            continue;
        }
        i += 1;
    }
    if !changed {
        return None;
    }
    out.push_str(&text[last.min(text.len())..]);
    Some(out)
}

/// Parse `(a, b)` after a function-like define name; returns args and the
/// offset just past `)` relative to `after`.
fn call_args(after: &str) -> Option<(Vec<String>, usize)> {
    let t = after.trim_start();
    let skip = after.len() - t.len();
    if !t.starts_with('(') {
        return None;
    }
    let b = t.as_bytes();
    let mut depth = 0;
    for (i, &c) in b.iter().enumerate() {
        match c {
            b'(' => depth += 1,
            b')' => {
                depth -= 1;
                if depth == 0 {
                    let inner = &t[1..i];
                    let args = split_args(inner).into_iter().map(|(_, s)| s).collect();
                    return Some((args, skip + i + 1));
                }
            }
            _ => {}
        }
    }
    None
}

impl Asm<'_> {
    /// `NAME macro params`: capture the body up to `endm` (`lines[*i]` on,
    /// advancing `*i`). `Some(Flow::End)` when there is no `endm`.
    pub(super) fn capture_macro(
        &mut self,
        lines: &[Line],
        i: &mut usize,
        line: &Line,
        code: &str,
        head: &Head,
    ) -> Option<Flow> {
        let Some((name, _)) = head.label.clone() else {
            self.error(
                line,
                E {
                    code: Some(129),
                    msg: "macro needs a name".into(),
                    col: 0,
                },
            );
            return None;
        };
        let params: Vec<String> = split_args(&code[head.rest..])
            .into_iter()
            .map(|(_, s)| s)
            .collect();
        let mut body = Vec::new();
        let mut closed = false;
        while *i < lines.len() {
            let l = &lines[*i];
            *i += 1;
            if line_directive(&l.text) == Some(Directive::Endm) {
                closed = true;
                break;
            }
            body.push(l.clone());
        }
        if !closed {
            self.error(
                line,
                E {
                    code: Some(125),
                    msg: format!("Unterminated macro \"{name}\" (missing endm)"),
                    col: 0,
                },
            );
            return Some(Flow::End);
        }
        self.begin_list(line);
        self.end_list();
        self.macros.insert(name, Rc::new(Macro { params, body }));
        None
    }

    /// `while cond` … `endw`: capture the body (`lines[*i]` on, advancing
    /// `*i`, nested loops included) and run it while `cond` is non-zero, at
    /// most [`WHILE_LIMIT`] times. `Some(flow)` when the body ends the pass
    /// or the block (`end`, `exitm`, no `endw`).
    pub(super) fn run_while(
        &mut self,
        lines: &[Line],
        i: &mut usize,
        line: &Line,
        code: &str,
        head: &Head,
    ) -> Option<Flow> {
        let cond_text = code[head.rest..].to_string();
        let cond_col = head.rest;
        let mut body = Vec::new();
        let mut depth = 0;
        let mut closed = false;
        let mut endw = line.clone();
        while *i < lines.len() {
            let l = &lines[*i];
            *i += 1;
            match line_directive(&l.text) {
                Some(Directive::While) => depth += 1,
                Some(Directive::Endw) if depth == 0 => {
                    closed = true;
                    endw = l.clone();
                    break;
                }
                Some(Directive::Endw) => depth -= 1,
                _ => {}
            }
            body.push(l.clone());
        }
        if !closed {
            self.error(
                line,
                E {
                    code: Some(125),
                    msg: "Unterminated while (missing endw)".into(),
                    col: 0,
                },
            );
            return Some(Flow::End);
        }
        let mut n = 0;
        loop {
            let subst = self.substitute(&cond_text);
            let v = match self.eval_str(&subst, cond_col) {
                Ok(v) => v,
                Err(e) => {
                    self.error(line, e);
                    break;
                }
            };
            if v == 0 {
                break;
            }
            n += 1;
            if n > WHILE_LIMIT {
                // gpasm reports it at the endw.
                self.error(
                    &endw,
                    E {
                        code: Some(140),
                        msg: format!("WHILE must terminate within {WHILE_LIMIT} iterations."),
                        col: 0,
                    },
                );
                break;
            }
            match self.run_lines(&body) {
                Flow::Next => {}
                f => return Some(f),
            }
        }
        None
    }

    /// Apply `#define` substitution (repeatedly, for nested defines).
    /// Borrowed when nothing was replaced (most lines).
    pub(super) fn substitute<'t>(&self, text: &'t str) -> Cow<'t, str> {
        if self.defines.is_empty() {
            return Cow::Borrowed(text);
        }
        let mut cur = Cow::Borrowed(text);
        for _ in 0..16 {
            let defs = &self.defines;
            let r = replace_idents(&cur, &mut |word, after, end| {
                let d = defs.get(word)?;
                match &d.params {
                    None => Some((d.body.clone(), end)),
                    Some(params) => {
                        // gpasm also takes `NAME a, b` (no parentheses): the
                        // rest of the line is the argument list.
                        let (args, used) = call_args(after).unwrap_or_else(|| {
                            let args = split_args(after).into_iter().map(|(_, s)| s).collect();
                            (args, after.len())
                        });
                        let body = replace_idents(&d.body, &mut |w, _, e| {
                            params
                                .iter()
                                .position(|p| p == w)
                                .map(|k| (args.get(k).cloned().unwrap_or_default(), e))
                        })
                        .unwrap_or_else(|| d.body.clone());
                        Some((body, end + used))
                    }
                }
            });
            match r {
                Some(n) => cur = Cow::Owned(n),
                None => break,
            }
        }
        cur
    }

    /// Replace every `#v(expr)` by the decimal value of `expr` (gpasm's way
    /// of building names such as `lab#v(i)` in loops).
    pub(super) fn expand_hash_v(&mut self, code: &str) -> Result<String, E> {
        let mut out = String::new();
        let mut rest = code;
        let mut base = 0;
        while let Some(k) = rest.find("#v(").or_else(|| rest.find("#V(")) {
            out.push_str(&rest[..k]);
            let inner_start = k + 3;
            let b = rest.as_bytes();
            let mut depth = 1;
            let mut j = inner_start;
            while j < b.len() && depth > 0 {
                match b[j] {
                    b'(' => depth += 1,
                    b')' => depth -= 1,
                    _ => {}
                }
                j += 1;
            }
            if depth != 0 {
                return err(Some(1102), "missing ')' after #v(", base + k);
            }
            let v = self.eval_str(&rest[inner_start..j - 1], base + inner_start)?;
            out.push_str(&v.to_string());
            base += j;
            rest = &rest[j..];
        }
        out.push_str(rest);
        Ok(out)
    }

    pub(super) fn hash_define(&mut self, rest: &str, col: usize) -> Result<(), E> {
        let t = rest.trim_start();
        let b = t.as_bytes();
        let n = read_ident(b, 0);
        if n == 0 {
            return err(Some(124), "#define needs a name", col);
        }
        let name = t[..n].to_string();
        let (params, body) = if b.get(n) == Some(&b'(') {
            let close = t[n..].find(')').ok_or(E {
                code: Some(1102),
                msg: "missing ')' in #define".into(),
                col,
            })?;
            let ps = t[n + 1..n + close]
                .split(',')
                .map(|s| s.trim().to_string())
                .filter(|s| !s.is_empty())
                .collect();
            (Some(ps), t[n + close + 1..].trim().to_string())
        } else {
            (None, t[n..].trim().to_string())
        };
        self.defines.insert(name, Define { params, body });
        Ok(())
    }

    pub(super) fn expand_macro(&mut self, m: &Macro, rest: &str, col: usize) -> Result<Flow, E> {
        if self.depth > NEST_LIMIT {
            return err(
                Some(1102),
                "Macro expansion nested too deeply (recursive macro?)",
                col,
            );
        }
        let args: Vec<String> = split_args(rest).into_iter().map(|(_, s)| s).collect();
        if args.len() > m.params.len() {
            return err(
                Some(129),
                format!(
                    "Too many macro arguments ({} > {})",
                    args.len(),
                    m.params.len()
                ),
                col,
            );
        }
        self.local_counter += 1;
        let n = self.local_counter;
        let mut locals: Vec<String> = Vec::new();
        for l in &m.body {
            let code = &l.text[..comment_start(&l.text)];
            let h = split_head(code, &Map::default());
            if h.op
                .as_ref()
                .is_some_and(|(o, _)| o.eq_ignore_ascii_case("local"))
            {
                locals.extend(split_args(&code[h.rest..]).into_iter().map(|(_, s)| s));
            }
        }
        for w in &locals {
            self.locals.insert(format!("_{w}_L{n}"), w.clone());
        }
        let body: Vec<Line> = m
            .body
            .iter()
            .map(|l| {
                let code = &l.text[..comment_start(&l.text)];
                let t = replace_idents(code, &mut |w, _, e| {
                    if let Some(k) = m.params.iter().position(|p| p == w) {
                        return Some((args.get(k).cloned().unwrap_or_default(), e));
                    }
                    if locals.iter().any(|x| x == w) {
                        return Some((format!("_{w}_L{n}"), e));
                    }
                    None
                })
                .unwrap_or_else(|| code.to_string());
                Line {
                    file: l.file.clone(),
                    lineno: l.lineno,
                    text: Rc::from(t),
                }
            })
            .collect();
        // Keep the listing entry for the call; expansions are not listed.
        // The call line is listed first, then the expanded lines.
        self.end_list();
        self.depth += 1;
        let flow = self.run_lines(&body);
        self.depth -= 1;
        self.cur_list = None;
        Ok(if flow == Flow::End {
            Flow::End
        } else {
            Flow::Next
        })
    }
}
