//! The syntax of one line, before any evaluation: the keyword tables,
//! gpasm's column rule (label, operation, operands: [`split_head`]) and
//! the operand split on top-level commas ([`split_args`]).

use std::borrow::Cow;
use std::rc::Rc;
use std::sync::OnceLock;

use super::directive::{Directive, DIRECTIVES, OBJECT_DIRECTIVES};
use super::encode::{Shape, MNEMONICS};
use super::lexer::{comment_start, ident_char, ident_start};
use super::special::{Special, SPECIALS};
use super::{Macro, Map};

/// What a keyword is.
#[derive(Clone, Copy)]
pub(super) enum Keyword {
    /// A directive of gpasm's keyword list (an operation even in column 1).
    Directive(Directive),
    /// An object-file directive (in column 1 a label, as in gpasm).
    ObjectDirective(Directive),
    /// A special mnemonic.
    Special(Special),
    /// A base mnemonic.
    Mnemonic(Shape),
}

/// Every keyword packed ([`pack`]) and sorted once, for one binary search
/// on integers per word (every word of every line is looked up: scanning
/// lists took a fifth of the run time, comparing strings another tenth).
struct Keywords {
    keys: Vec<u128>,
    values: Vec<Keyword>,
}

static KEYWORDS: OnceLock<Keywords> = OnceLock::new();

fn keywords() -> &'static Keywords {
    KEYWORDS.get_or_init(|| {
        let mut all: Vec<(u128, Keyword)> = DIRECTIVES
            .iter()
            .map(|&(w, d)| (w, Keyword::Directive(d)))
            .chain(
                OBJECT_DIRECTIVES
                    .iter()
                    .map(|&(w, d)| (w, Keyword::ObjectDirective(d))),
            )
            .chain(SPECIALS.iter().map(|&(w, s)| (w, Keyword::Special(s))))
            .chain(MNEMONICS.iter().map(|&(w, s)| (w, Keyword::Mnemonic(s))))
            .map(|(w, k)| (pack(w).expect("keywords are at most 16 bytes"), k))
            .collect();
        all.sort_unstable_by_key(|e| e.0);
        Keywords {
            keys: all.iter().map(|e| e.0).collect(),
            values: all.iter().map(|e| e.1).collect(),
        }
    })
}

/// The keyword `word` (any case) is, if any.
pub(super) fn keyword(word: &str) -> Option<Keyword> {
    let k = pack(word)?;
    let t = keywords();
    t.keys.binary_search(&k).ok().map(|i| t.values[i])
}

/// Whether `word` (any case) is a directive keyword or a mnemonic.
pub(super) fn is_keyword(word: &str) -> bool {
    !matches!(keyword(word), None | Some(Keyword::ObjectDirective(_)))
}

/// A word of at most 16 bytes, lowered to ASCII lower case, as one integer
/// (`None` when longer: no keyword is).
fn pack(word: &str) -> Option<u128> {
    let b = word.as_bytes();
    if b.len() > 16 {
        return None;
    }
    Some(
        b.iter()
            .fold(0u128, |k, c| (k << 8) | u128::from(c.to_ascii_lowercase())),
    )
}

/// A base or special mnemonic (any case).
pub(super) fn is_mnemonic(l: &str) -> bool {
    matches!(keyword(l), Some(Keyword::Special(_) | Keyword::Mnemonic(_)))
}

/// `word` in ASCII lower case, borrowed when it is already (the operation
/// of every line is lowered, often more than once, and a new string each
/// time was a tenth of the allocations).
pub(super) fn lower(word: &str) -> Cow<'_, str> {
    if word.bytes().any(|c| c.is_ascii_uppercase()) {
        Cow::Owned(word.to_ascii_lowercase())
    } else {
        Cow::Borrowed(word)
    }
}

/// The head of a line as byte ranges of the code (no allocation): label
/// (start, end), operation (start, end), where the operands start, and
/// gpasm's column-1 warning.
#[derive(Clone, Copy, Debug, Default)]
pub(super) struct Spans {
    pub(super) label: Option<(usize, usize)>,
    pub(super) op: Option<(usize, usize)>,
    pub(super) rest: usize,
    pub(super) col1: Option<u16>,
}

/// The head of a line: label, operation and where the operands start.
#[derive(Debug, Default)]
pub(super) struct Head {
    pub(super) label: Option<(String, usize)>,
    pub(super) op: Option<(String, usize)>,
    pub(super) rest: usize,
    /// gpasm's column-1 warning (203 opcode, 205 directive, 206 macro call).
    pub(super) col1: Option<u16>,
}

pub(super) fn read_ident(b: &[u8], i: usize) -> usize {
    let mut j = i;
    if j < b.len() && ident_start(b[j]) {
        j += 1;
        while j < b.len() && ident_char(b[j]) {
            j += 1;
        }
    }
    j
}

pub(super) fn skip_ws(b: &[u8], mut i: usize) -> usize {
    while i < b.len() && b[i].is_ascii_whitespace() {
        i += 1;
    }
    i
}

/// Split a line (comment already removed) into label / op / operands using
/// gpasm's column rule.
pub(super) fn split_head(code: &str, macros: &Map<String, Rc<Macro>>) -> Head {
    let sp = head_spans(code, macros);
    Head {
        label: sp.label.map(|(a, b)| (code[a..b].to_string(), a)),
        op: sp.op.map(|(a, b)| (code[a..b].to_string(), a)),
        rest: sp.rest,
        col1: sp.col1,
    }
}

/// [`split_head`] as byte ranges.
pub(super) fn head_spans(code: &str, macros: &Map<String, Rc<Macro>>) -> Spans {
    let b = code.as_bytes();
    let mut h = Spans::default();
    let mut i = 0;
    if !b.is_empty() && !b[0].is_ascii_whitespace() {
        let j = read_ident(b, 0);
        if j == 0 {
            h.rest = 0;
            return h;
        }
        let word = &code[..j];
        let colon = b.get(j) == Some(&b':');
        let next = skip_ws(b, j + colon as usize);
        let next_word = &code[next..read_ident(b, next)];
        let next_is_def = matches!(
            &*lower(next_word),
            "equ" | "set" | "macro" | "variable" | "constant"
        ) || b.get(next) == Some(&b'=');
        // A mnemonic in column 1 is an opcode even before `equ` (gpasm:
        // `B equ 6` is a syntax error, B being a special mnemonic).
        if !colon
            && (!next_is_def || is_mnemonic(&lower(word)))
            && (word.starts_with('#') || is_keyword(word) || macros.contains_key(word))
        {
            // Opcode, directive or macro call in column 1.
            let l = lower(word);
            h.col1 = if macros.contains_key(word) {
                Some(206)
            } else if is_mnemonic(&l) {
                Some(203)
            } else if word.starts_with('#')
                || matches!(&*l, "list" | "errorlevel" | "processor" | "nolist")
            {
                None
            } else {
                Some(205)
            };
        } else {
            h.label = Some((0, j));
            i = j + colon as usize;
        }
    }
    i = skip_ws(b, i);
    let j = read_ident(b, i);
    if j > i {
        let word = &code[i..j];
        if h.label.is_none() && b.get(j) == Some(&b':') && !is_keyword(word) {
            h.label = Some((i, j));
            let k = skip_ws(b, j + 1);
            let l = read_ident(b, k);
            if l > k {
                h.op = Some((k, l));
                h.rest = l;
            } else {
                h.rest = k;
            }
            return h;
        }
        // `name = expr` / `name += 1` indented: an assignment.
        let k = skip_ws(b, j);
        if h.label.is_none() && !is_keyword(word) && is_assign_at(&code[k..]) {
            h.label = Some((i, j));
            h.rest = k;
            return h;
        }
        h.op = Some((i, j));
        h.rest = j;
    } else {
        h.rest = i;
    }
    h
}

pub(super) fn is_assign_at(s: &str) -> bool {
    (s.starts_with('=') && !s.starts_with("=="))
        || [
            "+=", "-=", "*=", "/=", "%=", "&=", "|=", "^=", "<<=", ">>=", "++", "--",
        ]
        .iter()
        .any(|p| s.starts_with(p))
}

/// Split operand text on top-level commas (outside quotes and parentheses),
/// returning (offset, trimmed text).
pub(super) fn split_args(s: &str) -> Vec<(usize, String)> {
    let b = s.as_bytes();
    let mut out = Vec::new();
    let mut depth = 0i32;
    let mut start = 0;
    let mut i = 0;
    while i < b.len() {
        match b[i] {
            q @ (b'"' | b'\'') => {
                i += 1;
                while i < b.len() && b[i] != q {
                    if b[i] == b'\\' {
                        i += 1;
                    }
                    i += 1;
                }
            }
            b'(' => depth += 1,
            b')' => depth -= 1,
            b',' if depth == 0 => {
                out.push((start, s[start..i].to_string()));
                start = i + 1;
            }
            _ => {}
        }
        i += 1;
    }
    out.push((start, s[start..].to_string()));
    out.into_iter()
        .map(|(o, t)| {
            let lead = t.len() - t.trim_start().len();
            (o + lead, t.trim().to_string())
        })
        .filter(|(_, t)| !t.is_empty())
        .collect()
}

/// The directive of a line's operation before define substitution (for
/// conditionals and block capture).
pub(super) fn line_directive(raw: &str) -> Option<Directive> {
    let code = &raw[..comment_start(raw)];
    let h = head_spans(code, &Map::default());
    h.op.and_then(|(a, b)| Directive::parse(&code[a..b]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// No word is in two keyword lists (one lookup answers for all).
    #[test]
    fn keywords_are_distinct() {
        let k = &keywords().keys;
        assert!(k.windows(2).all(|w| w[0] < w[1]));
        assert_eq!(
            k.len(),
            DIRECTIVES.len() + OBJECT_DIRECTIVES.len() + SPECIALS.len() + MNEMONICS.len()
        );
    }

    #[test]
    fn column_rule() {
        let m = Map::default();
        let h = split_head("lab nop", &m);
        assert_eq!(h.label.unwrap().0, "lab");
        assert_eq!(h.op.unwrap().0, "nop");
        let h = split_head("\tlab: nop", &m);
        assert_eq!(h.label.unwrap().0, "lab");
        let h = split_head("\tnop", &m);
        assert!(h.label.is_none());
        let h = split_head("nop", &m);
        assert!(h.label.is_none());
        assert_eq!(h.op.unwrap().0, "nop");
        let h = split_head("x = 3", &m);
        assert_eq!(h.label.unwrap().0, "x");
        assert!(h.op.is_none());
    }

    #[test]
    fn args_split_outside_quotes_and_parens() {
        let a: Vec<String> = split_args(" a, (b,c) , \"x,y\"")
            .into_iter()
            .map(|x| x.1)
            .collect();
        assert_eq!(a, vec!["a", "(b,c)", "\"x,y\""]);
    }
}
