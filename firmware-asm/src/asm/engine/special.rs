//! gpasm's 27 special mnemonics of the 14-bit core, each expanded to the
//! base instructions gpasm emits for it (checked against gpasm 1.4):
//!
//! | mnemonic | expansion |
//! |---|---|
//! | `addcf f,d` / `adddcf f,d` | `btfsc 3,0` / `btfsc 3,1`; `incf f,d` |
//! | `subcf f,d` / `subdcf f,d` | `btfsc 3,0` / `btfsc 3,1`; `decf f,d` |
//! | `negf f,d` | `comf f,1`; `incf f,d` |
//! | `b k` | `goto k` |
//! | `bc bnc bdc bndc bz bnz k` | `btfsc`/`btfss` of C, DC or Z; `goto k` |
//! | `clrc clrdc clrz` / `setc setdc setz` | `bcf` / `bsf` of C, DC, Z |
//! | `skpc skpnc skpdc skpndc skpz skpnz` | `btfss` / `btfsc` of C, DC, Z |
//! | `movfw f` / `tstf f` | `movf f,0` / `movf f,1` |
//! | `lcall k` / `lgoto k` | `bcf`/`bsf PCLATH,3`, `bcf`/`bsf PCLATH,4` (bits 11, 12 of k); `call`/`goto k` |
//!
//! `addcf` gives gpasm's Message 318 ("Special Instruction Mnemonic
//! used"); the others give none.

use super::syntax::{keyword, Keyword};
use super::{split_args, Asm, Line, E};
use crate::asm::Severity;

/// One word of an expansion.
pub(super) enum Part {
    /// A base instruction with fixed operands.
    Fixed(&'static str, &'static str),
    /// A base instruction with the source's operands and a suffix.
    Rest(&'static str, &'static str),
    /// A base instruction with the source's first operand and a suffix.
    First(&'static str, &'static str),
}

use Part::{First, Fixed, Rest};

/// What a special mnemonic stands for.
#[derive(Clone, Copy)]
pub(super) enum Special {
    /// These words.
    Expand(&'static [Part]),
    /// `lcall`/`lgoto`: the PCLATH bits, then this branch.
    Long(&'static str),
}

/// The special mnemonics (lower case).
pub(super) const SPECIALS: &[(&str, Special)] = &[
    (
        "addcf",
        Special::Expand(&[Fixed("btfsc", "3,0"), Rest("incf", "")]),
    ),
    (
        "adddcf",
        Special::Expand(&[Fixed("btfsc", "3,1"), Rest("incf", "")]),
    ),
    (
        "subcf",
        Special::Expand(&[Fixed("btfsc", "3,0"), Rest("decf", "")]),
    ),
    (
        "subdcf",
        Special::Expand(&[Fixed("btfsc", "3,1"), Rest("decf", "")]),
    ),
    (
        "negf",
        Special::Expand(&[First("comf", ",1"), Rest("incf", "")]),
    ),
    ("b", Special::Expand(&[Rest("goto", "")])),
    (
        "bc",
        Special::Expand(&[Fixed("btfsc", "3,0"), Rest("goto", "")]),
    ),
    (
        "bdc",
        Special::Expand(&[Fixed("btfsc", "3,1"), Rest("goto", "")]),
    ),
    (
        "bz",
        Special::Expand(&[Fixed("btfsc", "3,2"), Rest("goto", "")]),
    ),
    (
        "bnc",
        Special::Expand(&[Fixed("btfss", "3,0"), Rest("goto", "")]),
    ),
    (
        "bndc",
        Special::Expand(&[Fixed("btfss", "3,1"), Rest("goto", "")]),
    ),
    (
        "bnz",
        Special::Expand(&[Fixed("btfss", "3,2"), Rest("goto", "")]),
    ),
    ("clrc", Special::Expand(&[Fixed("bcf", "3,0")])),
    ("clrdc", Special::Expand(&[Fixed("bcf", "3,1")])),
    ("clrz", Special::Expand(&[Fixed("bcf", "3,2")])),
    ("setc", Special::Expand(&[Fixed("bsf", "3,0")])),
    ("setdc", Special::Expand(&[Fixed("bsf", "3,1")])),
    ("setz", Special::Expand(&[Fixed("bsf", "3,2")])),
    ("skpc", Special::Expand(&[Fixed("btfss", "3,0")])),
    ("skpdc", Special::Expand(&[Fixed("btfss", "3,1")])),
    ("skpz", Special::Expand(&[Fixed("btfss", "3,2")])),
    ("skpnc", Special::Expand(&[Fixed("btfsc", "3,0")])),
    ("skpndc", Special::Expand(&[Fixed("btfsc", "3,1")])),
    ("skpnz", Special::Expand(&[Fixed("btfsc", "3,2")])),
    ("movfw", Special::Expand(&[Rest("movf", ",0")])),
    ("tstf", Special::Expand(&[Rest("movf", ",1")])),
    ("lcall", Special::Long("call")),
    ("lgoto", Special::Long("goto")),
];

impl Asm<'_> {
    /// Assemble special mnemonic `op` (lower case) with operand text `rest`
    /// at column `rest_col`; None when `op` is not one.
    pub(super) fn special(
        &mut self,
        op: &str,
        rest: &str,
        rest_col: usize,
        opcol: usize,
        line: &Line,
    ) -> Option<Result<(), E>> {
        let Some(Keyword::Special(special)) = keyword(op) else {
            return None;
        };
        let parts = match special {
            Special::Expand(parts) => parts,
            Special::Long(branch) => {
                return Some(self.long_branch(branch, rest, rest_col, opcol, line))
            }
        };
        if op == "addcf" {
            self.diag(
                Severity::Message,
                Some(318),
                line,
                opcol,
                "Special Instruction Mnemonic used.",
            );
        }
        let fixed_ops = parts.iter().all(|p| matches!(p, Fixed(..)));
        if fixed_ops && !rest.trim().is_empty() {
            return Some(super::err(
                Some(211),
                "Extraneous arguments on the line.",
                rest_col,
            ));
        }
        for p in parts {
            let (mn, text, col) = match p {
                Fixed(mn, ops) => (*mn, (*ops).to_string(), opcol),
                Rest(mn, suffix) => (*mn, format!("{rest}{suffix}"), rest_col),
                First(mn, suffix) => {
                    let first = split_args(rest)
                        .into_iter()
                        .next()
                        .map(|(_, t)| t)
                        .unwrap_or_default();
                    (*mn, format!("{first}{suffix}"), rest_col)
                }
            };
            if let Err(e) = self.base_insn(mn, &text, col, opcol, line) {
                return Some(Err(e));
            }
        }
        Some(Ok(()))
    }

    /// `lcall`/`lgoto`: PCLATH<4:3> from bits 12:11 of the target (always
    /// both bits, as gpasm does), then the CALL/GOTO.
    fn long_branch(
        &mut self,
        branch: &str,
        rest: &str,
        rest_col: usize,
        opcol: usize,
        line: &Line,
    ) -> Result<(), E> {
        let v = match self.eval_str(rest, rest_col) {
            Ok(v) => v,
            Err(e) => {
                // Keep the layout: the expansion is three words.
                self.pc += 3;
                return Err(e);
            }
        };
        let page = (v >> 11) & 3;
        for (bit, n) in [(1, 3), (2, 4)] {
            let mn = if page & bit != 0 { "bsf" } else { "bcf" };
            self.base_insn(mn, &format!("0x0A,{n}"), opcol, opcol, line)?;
        }
        self.base_insn(branch, rest, rest_col, opcol, line)
    }

    fn base_insn(
        &mut self,
        mn: &str,
        text: &str,
        col: usize,
        opcol: usize,
        line: &Line,
    ) -> Result<(), E> {
        let toks = self.lex(text, col)?;
        self.instruction(mn, &toks, opcol, col + text.len(), line)
    }
}
