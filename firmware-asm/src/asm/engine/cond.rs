//! Conditional assembly: `if`, `ifdef`, `ifndef`, `elif`, `else`, `endif`
//! (also spelt with `#`). They are tracked even in inactive regions and
//! must balance within one block of lines (a file, a macro expansion, a
//! loop body): an `if` left open is Error 212 at the `if`.

use super::directive::CondOp;
use super::lexer::comment_start;
use super::syntax::split_head;
use super::{Asm, Line, Map, E};

/// One open `if`.
struct Cond {
    /// This branch is being assembled.
    active: bool,
    /// Some branch of this if has been taken.
    taken: bool,
    /// The enclosing context is active.
    parent: bool,
    line: Line,
}

/// The conditionals open in one block of lines.
#[derive(Default)]
pub(super) struct Conds(Vec<Cond>);

impl Conds {
    /// Whether the current line is assembled.
    pub(super) fn active(&self) -> bool {
        self.0.last().map(|c| c.active).unwrap_or(true)
    }
}

/// Error 129 for a conditional without its `if`.
fn unmatched(what: &str) -> E {
    E {
        code: Some(129),
        msg: format!("{what} without if"),
        col: 0,
    }
}

impl Asm<'_> {
    /// Track conditional `op` at `line` (whether or not the region is
    /// active).
    pub(super) fn conditional(&mut self, op: CondOp, line: &Line, conds: &mut Conds) {
        match op {
            CondOp::If | CondOp::Ifdef | CondOp::Ifndef => self.open_if(op, line, conds),
            CondOp::Elif => self.elif(line, conds),
            CondOp::Else => match conds.0.last_mut() {
                Some(c) => {
                    c.active = c.parent && !c.taken;
                    c.taken = true;
                }
                None => self.error(line, unmatched("else")),
            },
            CondOp::Endif => {
                if conds.0.pop().is_none() {
                    self.error(line, unmatched("endif"));
                }
            }
        }
    }

    /// `if`/`ifdef`/`ifndef`: evaluated (and listed) only in an active region.
    fn open_if(&mut self, op: CondOp, line: &Line, conds: &mut Conds) {
        let active = conds.active();
        let value = if active {
            self.begin_list(line);
            let r = self.cond_value(line, op);
            self.end_list();
            r.unwrap_or_else(|e| {
                self.error(line, e);
                false
            })
        } else {
            false
        };
        conds.0.push(Cond {
            active: active && value,
            taken: value,
            parent: active,
            line: line.clone(),
        });
    }

    /// `elif`: evaluated when no earlier branch was taken.
    fn elif(&mut self, line: &Line, conds: &mut Conds) {
        let Some(c) = conds.0.last() else {
            self.error(line, unmatched("elif"));
            return;
        };
        let (parent, taken) = (c.parent, c.taken);
        let v = if parent && !taken {
            self.cond_value(line, CondOp::If).unwrap_or_else(|e| {
                self.error(line, e);
                false
            })
        } else {
            false
        };
        if let Some(c) = conds.0.last_mut() {
            c.active = parent && !taken && v;
            c.taken |= v;
        }
    }

    /// Error 212 at an `if` left open at the end of a block.
    pub(super) fn unterminated_if(&mut self, conds: &Conds) {
        if let Some(c) = conds.0.last() {
            let l = c.line.clone();
            self.error(
                &l,
                E {
                    code: Some(212),
                    msg: "Unterminated if (expected endif)".into(),
                    col: 0,
                },
            );
        }
    }

    /// The value of an `if` (an expression after `#define` substitution)
    /// or an `ifdef`/`ifndef` (a `#define` or a symbol).
    fn cond_value(&mut self, line: &Line, op: CondOp) -> Result<bool, E> {
        let code = &line.text[..comment_start(&line.text)];
        let head = split_head(code, &Map::default());
        let rest = &code[head.rest..];
        if op == CondOp::Ifdef || op == CondOp::Ifndef {
            let name = rest.trim();
            let defined = self.defines.contains_key(name) || self.syms.contains_key(name);
            return Ok(if op == CondOp::Ifdef {
                defined
            } else {
                !defined
            });
        }
        let s = self.substitute(rest);
        Ok(self.eval_str(&s, head.rest)? != 0)
    }
}
