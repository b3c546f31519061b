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

pub(super) mod options;

use super::super::reloc::Kind;
use super::syntax::Table;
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
    /// `code udata udata_shr udata_ovr idata` (object mode).
    Section(Kind),
    Extern,
    Global,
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
pub(super) static DIRECTIVES: Table<Directive> = Table::new(&[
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
]);

/// The object-file directives: not keywords to the column rule (in
/// column 1 they are labels, as in gpasm).
static OBJECT_DIRECTIVES: Table<Directive> = Table::new(&[
    ("code", D::Section(Kind::Code)),
    ("udata", D::Section(Kind::Udata)),
    ("udata_shr", D::Section(Kind::UdataShr)),
    ("udata_ovr", D::Section(Kind::UdataOvr)),
    ("idata", D::Section(Kind::Idata)),
    ("extern", D::Extern),
    ("global", D::Global),
    ("udata_acs", D::AccessSection),
    ("idata_acs", D::AccessSection),
    ("access_ovr", D::AccessSection),
    ("code_pack", D::CodePack),
]);

impl Directive {
    /// The directive `word` (any case) names, if any.
    pub(super) fn parse(word: &str) -> Option<Directive> {
        DIRECTIVES.get(word).or_else(|| OBJECT_DIRECTIVES.get(word))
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
    DIRECTIVES.get(word).is_some()
}
