//! The directives as a typed [`Directive`], parsed once from the
//! operation word by one table lookup ([`Directive::parse`]), and the one
//! `match` that hands each to its handler, a small function in the file of
//! its family:
//!
//! | family | directives | file |
//! |---|---|---|
//! | symbols | `equ set variable constant cblock endc`, `name = expr` | `directive/symbols.rs` |
//! | placement | `org res banksel bankisel pagesel pageselw` | `directive/placement.rs` |
//! | data | `dw data db da dt de fill` | `directive/data.rs` |
//! | device | `__config __fuses __idlocs __maxram __badram` | `directive/device.rs` |
//! | options and messages | `list nolist processor radix errorlevel messg error .assert .sim title …` | `directive/options.rs` |
//! | text | `#define #undefine #include` | `macros.rs`, `files.rs` |
//! | conditionals | `if ifdef ifndef elif else endif` (also with `#`) | `cond.rs` |
//! | blocks | `macro endm local exitm while endw` | `macros.rs` |
//! | object mode | `code udata udata_shr udata_ovr idata extern global` | `sections.rs` |

mod data;
mod device;
pub(super) mod options;
mod placement;
mod symbols;

use super::super::reloc::Kind;
use super::lexer::{Tok, TokKind};
use super::syntax::{keyword, Keyword};
use super::{err, Asm, Flow, Line, SymClass, E};
use crate::asm::SimKind;

/// One directive.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Directive {
    Equ,
    Set,
    Variable,
    Constant,
    Cblock,
    Endc,
    Org,
    Res,
    /// `banksel`, `bankisel`, `pagesel`.
    Select(Select),
    Pageselw,
    /// `dw data db da dt de fill`.
    Data(DataOp),
    /// `__config`, `__fuses`.
    Config,
    Idlocs,
    Maxram,
    Badram,
    List,
    Nolist,
    Processor,
    Radix,
    Errorlevel,
    Messg,
    Error,
    /// `.assert`, `.sim` (picsim's).
    Sim(SimKind),
    /// Listing layout, accepted and ignored: `title subtitle stitle page
    /// space expand noexpand`.
    Layout,
    End,
    /// `#define`.
    Define,
    /// `#undefine`, `#undef`.
    Undefine,
    /// `#include`, `include`.
    Include,
    /// `if ifdef ifndef elif else endif`, with or without `#`.
    Cond(CondOp),
    Macro,
    Endm,
    Local,
    Exitm,
    While,
    Endw,
    /// `code udata udata_shr udata_ovr idata extern global` (object mode).
    Object(ObjectOp),
    /// `udata_acs idata_acs access_ovr`: the 18F's access-bank sections.
    AccessSection,
    /// `code_pack` (16-bit cores only).
    CodePack,
}

/// The bank and page selection directives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Select {
    Banksel,
    Bankisel,
    Pagesel,
}

/// The data directives.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum DataOp {
    /// `dw`, `data`: words (strings two characters a word).
    Dw,
    /// `db`: bytes packed two a word.
    Db,
    /// `da`: strings packed two 7-bit characters a word.
    Da,
    /// `dt`: a `retlw` of each byte.
    Dt,
    /// `de`: a word of each byte (EEPROM data).
    De,
    /// `fill value, count`.
    Fill,
}

/// The object-file directives of the 14-bit core.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum ObjectOp {
    /// A section of this kind.
    Section(Kind),
    Extern,
    Global,
}

/// The conditionals.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum CondOp {
    If,
    Ifdef,
    Ifndef,
    Elif,
    Else,
    Endif,
}

use Directive as D;

/// The directive keywords: words that gpasm's column rule treats as an
/// operation even in column 1 (see `syntax::head_spans`).
pub(super) const DIRECTIVES: &[(&str, Directive)] = &[
    ("equ", D::Equ),
    ("set", D::Set),
    ("variable", D::Variable),
    ("constant", D::Constant),
    ("cblock", D::Cblock),
    ("endc", D::Endc),
    ("org", D::Org),
    ("#define", D::Define),
    ("#undefine", D::Undefine),
    ("#undef", D::Undefine),
    ("#include", D::Include),
    ("include", D::Include),
    ("list", D::List),
    ("nolist", D::Nolist),
    ("radix", D::Radix),
    ("errorlevel", D::Errorlevel),
    ("messg", D::Messg),
    ("error", D::Error),
    ("if", D::Cond(CondOp::If)),
    ("ifdef", D::Cond(CondOp::Ifdef)),
    ("ifndef", D::Cond(CondOp::Ifndef)),
    ("elif", D::Cond(CondOp::Elif)),
    ("else", D::Cond(CondOp::Else)),
    ("endif", D::Cond(CondOp::Endif)),
    ("#if", D::Cond(CondOp::If)),
    ("#ifdef", D::Cond(CondOp::Ifdef)),
    ("#ifndef", D::Cond(CondOp::Ifndef)),
    ("#elif", D::Cond(CondOp::Elif)),
    ("#else", D::Cond(CondOp::Else)),
    ("#endif", D::Cond(CondOp::Endif)),
    ("while", D::While),
    ("endw", D::Endw),
    ("macro", D::Macro),
    ("endm", D::Endm),
    ("local", D::Local),
    ("exitm", D::Exitm),
    ("banksel", D::Select(Select::Banksel)),
    ("bankisel", D::Select(Select::Bankisel)),
    ("pagesel", D::Select(Select::Pagesel)),
    ("pageselw", D::Pageselw),
    ("__fuses", D::Config),
    ("__config", D::Config),
    ("__idlocs", D::Idlocs),
    ("__maxram", D::Maxram),
    ("__badram", D::Badram),
    ("de", D::Data(DataOp::De)),
    ("dt", D::Data(DataOp::Dt)),
    ("dw", D::Data(DataOp::Dw)),
    ("data", D::Data(DataOp::Dw)),
    ("db", D::Data(DataOp::Db)),
    ("da", D::Data(DataOp::Da)),
    ("fill", D::Data(DataOp::Fill)),
    ("end", D::End),
    ("res", D::Res),
    ("processor", D::Processor),
    ("title", D::Layout),
    ("subtitle", D::Layout),
    ("stitle", D::Layout),
    ("page", D::Layout),
    ("space", D::Layout),
    ("expand", D::Layout),
    ("noexpand", D::Layout),
    (".assert", D::Sim(SimKind::Assert)),
    (".sim", D::Sim(SimKind::Sim)),
];

/// The object-file directives: not keywords to the column rule (in
/// column 1 they are labels, as in gpasm).
pub(super) const OBJECT_DIRECTIVES: &[(&str, Directive)] = &[
    ("code", D::Object(ObjectOp::Section(Kind::Code))),
    ("udata", D::Object(ObjectOp::Section(Kind::Udata))),
    ("udata_shr", D::Object(ObjectOp::Section(Kind::UdataShr))),
    ("udata_ovr", D::Object(ObjectOp::Section(Kind::UdataOvr))),
    ("idata", D::Object(ObjectOp::Section(Kind::Idata))),
    ("extern", D::Object(ObjectOp::Extern)),
    ("global", D::Object(ObjectOp::Global)),
    ("udata_acs", D::AccessSection),
    ("idata_acs", D::AccessSection),
    ("access_ovr", D::AccessSection),
    ("code_pack", D::CodePack),
];

impl Directive {
    /// The directive `word` (any case) names, if any.
    pub(super) fn parse(word: &str) -> Option<Directive> {
        match keyword(word)? {
            Keyword::Directive(d) | Keyword::ObjectDirective(d) => Some(d),
            _ => None,
        }
    }

    /// The conditional, if this is one.
    pub(super) fn cond(self) -> Option<CondOp> {
        match self {
            D::Cond(c) => Some(c),
            _ => None,
        }
    }
}

/// A directive keyword (any case; not the object-file directives).
pub(super) fn is_directive(word: &str) -> bool {
    matches!(keyword(word), Some(Keyword::Directive(_)))
}

/// One directive or instruction line, split: what every handler needs.
pub(super) struct Stmt<'a> {
    /// The label and its column.
    pub(super) label: Option<(String, usize)>,
    /// The operation as written, and its column.
    pub(super) op: &'a str,
    pub(super) opcol: usize,
    /// The operands (leading blanks trimmed), and their column.
    pub(super) rest: &'a str,
    pub(super) rest_col: usize,
    pub(super) line: &'a Line,
}

/// The syntax error gpasm's parser gives (Error 1102).
pub(super) fn syntax<T>(col: usize) -> Result<T, E> {
    err(Some(1102), "Parser error: syntax error", col)
}

/// Split tokens on top-level commas, keeping empty operands.
pub(super) fn split_toks(toks: &[Tok]) -> Vec<&[Tok]> {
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

/// Error 149: gpasm's object-only directives in absolute mode (the 18F
/// access-bank ones too).
fn object_only(s: &Stmt) -> Result<Flow, E> {
    err(
        Some(149),
        format!(
            "Directive only allowed when generating an object file: \"{}\"",
            s.op
        ),
        s.opcol,
    )
}

impl Asm<'_> {
    /// Define the label of `s`, if any, at the current address.
    pub(super) fn place_label(&mut self, s: &Stmt) -> Result<(), E> {
        match &s.label {
            Some((name, col)) => self.label_here(name, *col),
            None => Ok(()),
        }
    }

    /// Run directive `d`.
    pub(super) fn directive(&mut self, d: Directive, s: &Stmt) -> Result<Flow, E> {
        let (rest, col, line) = (s.rest, s.rest_col, s.line);
        match d {
            D::Equ => self.equ(s, SymClass::Equ)?,
            D::Set => self.equ(s, SymClass::Var)?,
            D::Variable => self.variables(s, SymClass::Var)?,
            D::Constant => self.variables(s, SymClass::Equ)?,
            D::Cblock => self.cblock(s)?,
            D::Endc => return err(Some(129), "endc without cblock", s.opcol),
            D::Org => self.org(s)?,
            D::Res => self.res(s)?,
            D::Select(which) => self.select(which, s)?,
            D::Pageselw => self.pageselw(s)?,
            D::Data(op) => self.data(op, s)?,
            D::Config => self.config(rest, col, s.opcol, line)?,
            D::Idlocs => self.idlocs(rest, col, s.opcol, line)?,
            D::Maxram => self.maxram_directive(rest, col)?,
            D::Badram => self.badram_directive(rest, col, line)?,
            D::List => self.list(s)?,
            D::Nolist => self.list_on = false,
            D::Processor => self.processor(rest, col, line)?,
            D::Radix => self.radix_directive(rest, col, line)?,
            D::Errorlevel => self.errorlevel(rest, col, line)?,
            D::Messg => self.messg(s)?,
            D::Error => self.error_directive(s)?,
            D::Sim(kind) => self.sim_directive(kind, s)?,
            D::Layout | D::Local => {}
            D::End => return Ok(Flow::End),
            D::Exitm => return Ok(Flow::Exitm),
            D::Define => self.hash_define(rest, col)?,
            D::Undefine => {
                self.defines.remove(rest.trim());
            }
            D::Include => return self.include_directive(s),
            D::Object(op) if self.reloc.is_some() => return self.reloc_directive(op, s),
            D::Object(_) => return object_only(s),
            D::AccessSection if self.reloc.is_none() => return object_only(s),
            D::CodePack => {
                return err(
                    Some(181),
                    "code_pack is only supported on 16bit cores.",
                    s.opcol,
                )
            }
            // Conditionals and blocks are run before `#define`
            // substitution (`run_lines`): one that only substitution made
            // is not one, nor are the access-bank sections in object mode.
            D::Cond(_) | D::Macro | D::Endm | D::While | D::Endw | D::AccessSection => {
                return err(Some(181), format!("Unknown opcode: \"{}\"", s.op), s.opcol)
            }
        }
        Ok(Flow::Next)
    }
}
