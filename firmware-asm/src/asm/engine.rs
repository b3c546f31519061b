//! The two-pass assembler proper. Pass 1 runs the whole source (includes,
//! macros, conditionals, loops) only to learn label addresses; pass 2 runs it
//! again with forward references resolved and produces the image, the
//! listing and the diagnostics.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};
use std::rc::Rc;

use super::expr::{self, Env, ExprError};
use super::lexer::{self, comment_start, Radix, Tok};
use super::{AsmError, AsmOptions, Assembly, Diagnostic, HexFormat, Severity, SimDirective};

mod cond;
mod directive;
mod encode;
mod files;
mod macros;
mod memory;
mod sections;
mod special;
mod syntax;

use cond::Conds;
use directive::{is_directive, Directive, Stmt};
use files::text_lines;
use macros::{Define, Macro};
pub(super) use sections::assemble_object;
use syntax::{is_assign_at, keyword, line_directive, lower, split_args, split_head, Head, Keyword};

/// Highest word address + 1 the assembler tracks (program, IDs, config, EEPROM).
const MEM_WORDS: usize = 0x2200;
/// Iteration limit of one `while` loop (gpasm's: Error 140 past it).
const WHILE_LIMIT: usize = 256;
/// Source lines one pass may run through, counting every repetition of a
/// `while` body and macro expansion: a runaway source (nested loops that
/// never end) stops with an error instead of running for minutes.
const LINE_BUDGET: usize = 500_000;
/// Diagnostics kept; after that one line says that more were suppressed.
const MAX_DIAGNOSTICS: usize = 1_000;
/// Nesting limit of macro expansions and includes.
const NEST_LIMIT: usize = 200;

/// The assembler's name-keyed maps (symbols, defines, macros, files):
/// looked up for every identifier of every line, so they hash with
/// [`NameHasher`] rather than SipHash (which took 8% of an assembly). No
/// output depends on their iteration order (symbols are sorted).
type Map<K, V> = HashMap<K, V, BuildHasherDefault<NameHasher>>;

/// A multiply-rotate hash over 8-byte chunks: fast for short names, not
/// resistant to chosen collisions (the input is the user's own source).
#[derive(Default)]
struct NameHasher(u64);

impl NameHasher {
    fn add(&mut self, x: u64) {
        self.0 = (self.0.rotate_left(5) ^ x).wrapping_mul(0x51_7c_c1_b7_27_22_0a_95);
    }
}

impl Hasher for NameHasher {
    fn write(&mut self, bytes: &[u8]) {
        for chunk in bytes.chunks(8) {
            let mut b = [0u8; 8];
            b[..chunk.len()].copy_from_slice(chunk);
            self.add(u64::from_le_bytes(b));
        }
    }
    fn write_u8(&mut self, i: u8) {
        self.add(u64::from(i));
    }
    fn write_usize(&mut self, i: usize) {
        self.add(i as u64);
    }
    fn finish(&self) -> u64 {
        self.0
    }
}

#[derive(Clone, Debug)]
struct Line {
    file: Rc<str>,
    lineno: usize,
    text: Rc<str>,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum SymClass {
    Label,
    Equ,
    Var,
    Cblock,
}

#[derive(Clone, Copy, Debug)]
struct Sym {
    value: i64,
    class: SymClass,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Flow {
    Next,
    Exitm,
    End,
}

/// One listed line (kept as data: the listing text is only built when
/// asked for, [`Assembly::listing`]).
type ListLine = super::output::ListRow;

/// The state of one assembly pass.
struct Asm<'o> {
    /// Listing enabled (`list` / `nolist`).
    list_on: bool,
    opts: &'o AsmOptions,
    pass: u8,
    radix: Radix,
    pc: u32,
    mem: Vec<Option<u16>>,
    syms: Map<String, Sym>,
    prev: Map<String, Sym>,
    defines: Map<String, Define>,
    macros: Map<String, Rc<Macro>>,
    cblock: Option<i64>,
    in_cblock: bool,
    diags: Vec<Diagnostic>,
    errorlevel: u8,
    suppressed: HashSet<u16>,
    include_stack: Vec<String>,
    file_cache: Map<String, Rc<Vec<Line>>>,
    listing: Vec<ListLine>,
    cur_list: Option<ListLine>,
    asserts: Vec<SimDirective>,
    messages: Vec<String>,
    local_counter: usize,
    ram: Vec<(u32, u32)>,
    branches: Vec<(u32, u32)>,
    code_labels: Vec<(String, u32)>,
    depth: usize,
    /// Set while evaluating in pass 1 when a symbol was unknown.
    undefined_seen: bool,
    /// Lines run so far in this pass (see [`LINE_BUDGET`]).
    lines_run: usize,
    /// The source line being assembled (file, line number).
    src: Option<(Rc<str>, usize)>,
    /// Pass 2: (word address, file, line) for every program word emitted.
    line_table: Vec<(u32, Rc<str>, usize)>,
    /// Relocatable mode (`-c`): sections, relocations (see `sections`).
    reloc: Option<Box<super::reloc::State>>,
    /// Relocatable mode: the object's file name, upper case.
    object_name: String,
    /// Relocatable mode: the last evaluation used a relocatable symbol.
    tagged_seen: bool,
    /// Words at addresses past [`MEM_WORDS`] (BADROM, Warning 220).
    far: BTreeMap<u32, u16>,
    /// `__maxram` (gpasm's default for the 16F877A: 0x1FF).
    maxram: i64,
    /// `__badram` ranges (inclusive).
    badram: Vec<(i64, i64)>,
    /// Set while `__config`/`__idlocs` write (exempt from BADROM checks).
    config_write: bool,
    /// The HEX format chosen by `list f=`.
    hex_format: Option<HexFormat>,
    /// Renamed macro `local` names declared so far (an unassigned one reads
    /// as 0 with Warning 231).
    locals: Map<String, String>,
    /// The EEPROM region was entered by an odd `org` (gpasm addresses it
    /// in HEX bytes): each word goes one byte past `2 × pc`.
    ee_odd: bool,
    /// Pass 2: which HEX bytes of the EEPROM region (0x4200 + i) are
    /// written.
    ee_taken: Vec<bool>,
    /// Pass 2: every word written in the EEPROM region, (HEX byte address,
    /// value).
    ee_words: Vec<(u32, u16)>,
    /// Error 118 was given: gpasm reports the first overwrite only.
    overwrite_reported: bool,
}

struct Lookup<'a> {
    syms: &'a Map<String, Sym>,
    prev: &'a Map<String, Sym>,
    locals: &'a Map<String, String>,
    pass: u8,
    undefined: &'a mut bool,
    /// The value of `$` (tagged in relocatable mode).
    here: i64,
    /// Relocatable mode: set when a relocatable symbol or `$` was used.
    tagged: Option<std::cell::Cell<bool>>,
    unassigned: &'a mut Option<String>,
}

impl Env for Lookup<'_> {
    fn symbol(&mut self, name: &str, col: usize) -> Result<i64, ExprError> {
        if let Some(s) = self.syms.get(name).or_else(|| self.prev.get(name)) {
            if let (Some(t), SymClass::Label) = (&self.tagged, s.class) {
                t.set(true);
            }
            return Ok(s.value);
        }
        if let Some(orig) = self.locals.get(name) {
            // gpasm: a macro local never assigned reads as 0 (Warning 231).
            *self.unassigned = Some(orig.clone());
            return Ok(0);
        }
        if self.pass == 1 {
            *self.undefined = true;
            return Ok(0);
        }
        Err(ExprError::new(
            Some(113),
            format!("Symbol not previously defined: \"{name}\""),
            col,
        ))
    }
    fn here(&self) -> i64 {
        if let Some(t) = &self.tagged {
            t.set(true);
        }
        self.here
    }
}

/// An error with a column, before the line is known.
struct E {
    code: Option<u16>,
    msg: String,
    col: usize,
}

impl From<ExprError> for E {
    fn from(e: ExprError) -> E {
        E {
            code: e.code,
            msg: e.message,
            col: e.col,
        }
    }
}

fn err<T>(code: Option<u16>, msg: impl Into<String>, col: usize) -> Result<T, E> {
    Err(E {
        code,
        msg: msg.into(),
        col,
    })
}

impl<'o> Asm<'o> {
    fn new(opts: &'o AsmOptions, pass: u8, prev: Map<String, Sym>) -> Self {
        // As in gpasm, pass 2 starts with pass 1's labels and constants (at
        // their final pass-1 values; a redefinition with another value is
        // Error 116), but not with its variables (`set`), which must be
        // assigned before use.
        let syms: Map<String, Sym> = prev
            .into_iter()
            .filter(|(_, s)| s.class != SymClass::Var)
            .collect();
        let mut a = Asm {
            list_on: true,
            opts,
            pass,
            radix: Radix::Hex,
            pc: 0,
            mem: vec![None; MEM_WORDS],
            syms,
            prev: Map::default(),
            defines: Map::default(),
            macros: Map::default(),
            cblock: None,
            in_cblock: false,
            diags: Vec::new(),
            errorlevel: 0,
            suppressed: HashSet::new(),
            include_stack: Vec::new(),
            file_cache: Map::default(),
            listing: Vec::new(),
            cur_list: None,
            asserts: Vec::new(),
            messages: Vec::new(),
            local_counter: 0,
            ram: Vec::new(),
            branches: Vec::new(),
            code_labels: Vec::new(),
            depth: 0,
            undefined_seen: false,
            lines_run: 0,
            src: None,
            line_table: Vec::new(),
            reloc: None,
            object_name: String::new(),
            tagged_seen: false,
            far: BTreeMap::new(),
            maxram: 0x1FF,
            badram: Vec::new(),
            config_write: false,
            hex_format: None,
            locals: Map::default(),
            ee_odd: false,
            ee_taken: vec![false; 2 * (MEM_WORDS - 0x2100) + 1],
            ee_words: Vec::new(),
            overwrite_reported: false,
        };
        // gpasm defines the processor symbol; the device header checks it.
        a.defines.insert(
            "__16F877A".into(),
            Define {
                params: None,
                body: "1".into(),
            },
        );
        for (n, v) in &opts.defines {
            a.defines.insert(
                n.clone(),
                Define {
                    params: None,
                    body: v.clone(),
                },
            );
        }
        a
    }

    // ---------------------------------------------------------------- diagnostics

    fn diag(
        &mut self,
        sev: Severity,
        code: Option<u16>,
        line: &Line,
        col: usize,
        msg: impl Into<String>,
    ) {
        if self.pass != 2 {
            return;
        }
        if sev != Severity::Error {
            if let Some(c) = code {
                if self.suppressed.contains(&c) {
                    return;
                }
            }
            if (sev == Severity::Message && self.errorlevel >= 1)
                || (sev == Severity::Warning && self.errorlevel >= 2)
            {
                return;
            }
        }
        if self.diags.len() > MAX_DIAGNOSTICS {
            return;
        }
        let message = if self.diags.len() == MAX_DIAGNOSTICS {
            format!("more than {MAX_DIAGNOSTICS} diagnostics; the rest are not shown")
        } else {
            msg.into()
        };
        self.diags.push(Diagnostic {
            severity: if self.diags.len() == MAX_DIAGNOSTICS {
                Severity::Error
            } else {
                sev
            },
            code: if self.diags.len() == MAX_DIAGNOSTICS {
                None
            } else {
                code
            },
            file: line.file.to_string(),
            line: line.lineno,
            col: col + 1,
            message,
        });
    }

    fn error(&mut self, line: &Line, e: E) {
        self.diag(Severity::Error, e.code, line, e.col, e.msg);
    }

    // ---------------------------------------------------------------- evaluation

    fn lex(&self, s: &str, base: usize) -> Result<Vec<Tok>, E> {
        let mut t = lexer::lex(s, self.radix).map_err(|e| E {
            code: Some(108),
            msg: e.message,
            col: e.col + base,
        })?;
        for tok in &mut t {
            tok.col += base;
        }
        Ok(t)
    }

    fn eval_toks(&mut self, toks: &[Tok], end_col: usize) -> Result<i64, E> {
        if let Some(c) = self.reloc_constant(toks, end_col)? {
            self.tagged_seen = false;
            return Ok(c);
        }
        let mut und = false;
        let mut unassigned = None;
        let mut l = Lookup {
            syms: &self.syms,
            prev: &self.prev,
            locals: &self.locals,
            pass: self.pass,
            undefined: &mut und,
            here: match &self.reloc {
                Some(r) => r.here(self.pc),
                None => self.here(),
            },
            tagged: self.reloc.as_ref().map(|_| std::cell::Cell::new(false)),
            unassigned: &mut unassigned,
        };
        let r = expr::eval(toks, &mut l, end_col);
        self.tagged_seen = l.tagged.as_ref().is_some_and(|t| t.get());
        if und {
            self.undefined_seen = true;
        }
        if let Some(name) = unassigned {
            self.warn_here(
                Severity::Warning,
                231,
                toks.first().map(|t| t.col).unwrap_or(end_col),
                format!("Symbol not assigned a value: \"{name}\""),
            );
        }
        Ok(r?)
    }

    fn eval_str(&mut self, s: &str, base: usize) -> Result<i64, E> {
        let toks = self.lex(s, base)?;
        if toks.is_empty() {
            return err(Some(128), "Missing argument(s)", base);
        }
        self.eval_toks(&toks, base + s.len())
    }

    // ---------------------------------------------------------------- symbols

    /// gpasm's redefinition rules: a variable (`set`, `variable`, `=`)
    /// always takes the new value (the symbol keeps the kind of its first
    /// definition); a label, `equ`, `constant` or cblock name that exists
    /// already keeps its value in pass 1, and in pass 2 (which starts from
    /// pass 1's final values) a different value is Error 116.
    fn define_sym(&mut self, name: &str, value: i64, class: SymClass, col: usize) -> Result<(), E> {
        if let Some(old) = self.syms.get_mut(name) {
            if class == SymClass::Var {
                old.value = value;
                return Ok(());
            }
            if self.pass == 2 && old.value != value {
                return err(
                    Some(116),
                    format!("Address label duplicated or different in second pass: \"{name}\""),
                    col,
                );
            }
            return Ok(());
        }
        self.syms.insert(name.to_string(), Sym { value, class });
        if class == SymClass::Label {
            self.code_labels.push((name.to_string(), value as u32));
        }
        Ok(())
    }

    /// A diagnostic at the line being assembled.
    fn warn_here(&mut self, sev: Severity, code: u16, col: usize, msg: impl Into<String>) {
        let Some((file, lineno)) = self.src.clone() else {
            return;
        };
        let line = Line {
            file,
            lineno,
            text: Rc::from(""),
        };
        self.diag(sev, Some(code), &line, col, msg);
    }

    // ---------------------------------------------------------------- output

    // ---------------------------------------------------------------- files

    // ---------------------------------------------------------------- the line loop

    /// Run a block of lines (a file, a macro expansion or a loop body);
    /// conditionals must balance within it.
    fn run_lines(&mut self, lines: &[Line]) -> Flow {
        let mut conds = Conds::default();
        let mut i = 0;
        while i < lines.len() {
            let line = &lines[i];
            i += 1;
            if self.over_budget(line) {
                return Flow::End;
            }
            // Conditionals are tracked even in inactive regions.
            if let Some(c) = line_directive(&line.text).and_then(Directive::cond) {
                self.conditional(c, line, &mut conds);
                continue;
            }
            if !conds.active() {
                continue;
            }
            // Block capture: macro and while bodies.
            let code = &line.text[..comment_start(&line.text)];
            let head = split_head(code, &self.macros);
            let opl = head.op.as_ref().map(|(o, _)| lower(o));
            if opl.as_deref() == Some("macro") {
                if let Some(f) = self.capture_macro(lines, &mut i, line, code, &head) {
                    return f;
                }
                continue;
            }
            if opl.as_deref() == Some("while") {
                if let Some(f) = self.run_while(lines, &mut i, line, code, &head) {
                    return f;
                }
                continue;
            }
            if opl.as_deref() == Some("endm") || opl.as_deref() == Some("endw") {
                self.error(
                    line,
                    E {
                        code: Some(129),
                        msg: format!("{} without a block", opl.as_deref().unwrap_or_default()),
                        col: 0,
                    },
                );
                continue;
            }
            self.begin_list(line);
            let r = self.line(line, code, head);
            self.end_list();
            match r {
                Ok(Flow::Next) => {}
                Ok(f) => return f,
                Err(e) => self.error(line, e),
            }
        }
        self.unterminated_if(&conds);
        Flow::Next
    }

    /// Count `line` against [`LINE_BUDGET`]; past it, the error (pass 2)
    /// and `true`: the pass stops.
    fn over_budget(&mut self, line: &Line) -> bool {
        self.lines_run += 1;
        if self.lines_run > LINE_BUDGET {
            // Reported even past the diagnostics cap: it says why the
            // assembly stopped.
            if self.pass == 2 {
                self.diags.push(Diagnostic {
                    severity: Severity::Error,
                    code: None,
                    file: line.file.to_string(),
                    line: line.lineno,
                    col: 1,
                    message: format!(
                        "the source expands to more than {LINE_BUDGET} lines \
                         (a while or macro that does not end?)"
                    ),
                });
            }
            return true;
        }
        false
    }

    fn begin_list(&mut self, line: &Line) {
        if self.pass == 2 && self.list_on {
            self.cur_list = Some(ListLine {
                addr: None,
                value: None,
                words: Vec::new(),
                lineno: line.lineno,
                text: line.text.to_string(),
            });
        } else {
            self.cur_list = None;
        }
    }

    fn end_list(&mut self) {
        if let Some(l) = self.cur_list.take() {
            self.listing.push(l);
        }
    }

    /// One active line that is not a conditional or block start: `#define`
    /// substitution and `#v()`, then an assignment or a label alone, a
    /// macro call, a directive ([`Asm::directive`]) or an instruction.
    fn line(&mut self, line: &Line, raw_code: &str, raw_head: Head) -> Result<Flow, E> {
        self.src = Some((line.file.clone(), line.lineno));
        if self.in_cblock {
            return self.cblock_body(raw_code, &raw_head).map(|_| Flow::Next);
        }
        let (code, head) = self.expanded(raw_code, raw_head)?;
        let rest_raw = &code[head.rest..];
        let rest = rest_raw.trim_start();
        let rest_col = head.rest + (rest_raw.len() - rest.len());
        let Some((op, opcol)) = head.op.clone() else {
            return self.no_operation(&head, rest, rest_col).map(|_| Flow::Next);
        };
        self.column1(&head, &op, rest, rest_col, line)?;
        let s = Stmt {
            label: head.label.clone(),
            op: &op,
            opcol,
            rest,
            rest_col,
            line,
        };
        if let Some(m) = self.macros.get(&op).cloned() {
            self.place_label(&s)?;
            return self.expand_macro(&m, rest, opcol);
        }
        match keyword(&op) {
            Some(Keyword::Directive(d) | Keyword::ObjectDirective(d)) => self.directive(d, &s),
            Some(Keyword::Special(_)) => {
                self.place_label(&s)?;
                if let Some(r) = self.special(&lower(&op), rest, rest_col, opcol, line) {
                    r?;
                }
                Ok(Flow::Next)
            }
            Some(Keyword::Mnemonic(_)) => {
                self.place_label(&s)?;
                let toks = self.lex(rest, rest_col)?;
                self.instruction(&lower(&op), &toks, opcol, rest_col + rest.len(), line)?;
                Ok(Flow::Next)
            }
            None => err(Some(181), format!("Unknown opcode: \"{op}\""), opcol),
        }
    }

    /// The line after `#define` substitution (except of a `#define` or
    /// `#undefine` line) and `#v()`, and its head.
    fn expanded<'c>(
        &mut self,
        raw_code: &'c str,
        raw_head: Head,
    ) -> Result<(Cow<'c, str>, Head), E> {
        let raw_directive = raw_head.op.as_ref().and_then(|(o, _)| Directive::parse(o));
        let no_subst = matches!(raw_directive, Some(Directive::Define | Directive::Undefine));
        let (mut code, mut head) = if no_subst || self.defines.is_empty() {
            (Cow::Borrowed(raw_code), raw_head)
        } else {
            let code = self.substitute(raw_code);
            // Unchanged text has the head run_lines found.
            let head = match code {
                Cow::Borrowed(_) => raw_head,
                Cow::Owned(_) => split_head(&code, &self.macros),
            };
            (code, head)
        };
        if code.contains("#v(") || code.contains("#V(") {
            code = Cow::Owned(self.expand_hash_v(&code)?);
            head = split_head(&code, &self.macros);
        }
        Ok((code, head))
    }

    /// A line without an operation: an assignment (`name = expr`,
    /// `name += expr`, `name++`), a label alone, or nothing.
    fn no_operation(&mut self, head: &Head, rest: &str, rest_col: usize) -> Result<(), E> {
        if let Some((name, lcol)) = &head.label {
            let t = rest.trim_start();
            let off = rest_col + (rest.len() - t.len());
            if is_assign_at(t) {
                return self.assign(name, t, off, *lcol);
            }
            self.label_here(name, *lcol)?;
        }
        if !rest.trim().is_empty() {
            return err(
                Some(1102),
                "Parser error: syntax error",
                rest_col + rest.len() - rest.trim_start().len(),
            );
        }
        Ok(())
    }

    /// gpasm's column-1 diagnostics: Warning 203/205/206 for an opcode,
    /// directive or macro call there, and Error 1102 for an opcode in
    /// column 1 followed by a directive.
    fn column1(
        &mut self,
        head: &Head,
        op: &str,
        rest: &str,
        rest_col: usize,
        line: &Line,
    ) -> Result<(), E> {
        let Some(code) = head.col1 else {
            return Ok(());
        };
        let what = match code {
            203 => "opcode",
            205 => "directive",
            _ => "call to macro",
        };
        self.diag(
            Severity::Warning,
            Some(code),
            line,
            0,
            format!("Found {what} in column 1: \"{op}\""),
        );
        if code == 203
            && split_head(rest, &Map::default())
                .op
                .is_some_and(|(o, _)| is_directive(&o))
        {
            return err(Some(1102), "Parser error: syntax error", rest_col);
        }
        Ok(())
    }

    fn label_here(&mut self, name: &str, col: usize) -> Result<(), E> {
        if let Some(l) = self.cur_list.as_mut() {
            if l.addr.is_none() {
                l.addr = Some(self.pc);
            }
        }
        let value = self.reloc_label(name, col)?.unwrap_or(self.pc as i64);
        self.define_sym(name, value, SymClass::Label, col)
    }

    /// Run the top-level file `name` (its lines come from the file cache
    /// when pass 1 left them there).
    fn run_top(&mut self, name: &str, text: &str) {
        let lines = match self.file_cache.get(name) {
            Some(lines) => lines.clone(),
            None => {
                let lines = Rc::new(text_lines(name, text));
                self.file_cache.insert(name.to_string(), lines.clone());
                lines
            }
        };
        self.include_stack.push(name.to_string());
        let flow = self.run_lines(&lines);
        self.include_stack.pop();
        if flow != Flow::End && self.lines_run <= LINE_BUDGET {
            // gpasm: no END is an error without a location.
            if self.pass == 2 {
                self.diags.push(Diagnostic {
                    severity: Severity::Error,
                    code: Some(125),
                    file: String::new(),
                    line: 0,
                    col: 0,
                    message: "Illegal condition: EOF encountered before END.".into(),
                });
            }
        }
        if self.in_cblock {
            let l = Line {
                file: Rc::from(name),
                lineno: lines.len(),
                text: Rc::from(""),
            };
            self.error(
                &l,
                E {
                    code: Some(129),
                    msg: "Unterminated cblock (missing endc)".into(),
                    col: 0,
                },
            );
        }
    }
}

/// Stack for the assembler thread: macro expansion and includes recurse.
const STACK_BYTES: usize = 64 << 20;

pub(super) fn assemble(name: &str, text: &str, opts: &AsmOptions) -> Result<Assembly, AsmError> {
    // Run on a thread with a known, large stack so that deep (or runaway)
    // macro nesting hits NEST_LIMIT, never the caller's stack size.
    std::thread::scope(|s| {
        match std::thread::Builder::new()
            .name("picsim-asm".into())
            .stack_size(STACK_BYTES)
            .spawn_scoped(s, || assemble_here(name, text, opts))
        {
            Ok(h) => h.join().unwrap_or_else(|p| std::panic::resume_unwind(p)),
            Err(_) => assemble_here(name, text, opts),
        }
    })
}

fn assemble_here(name: &str, text: &str, opts: &AsmOptions) -> Result<Assembly, AsmError> {
    let mut p1 = Asm::new(opts, 1, Map::default());
    p1.run_top(name, text);
    let prev = std::mem::take(&mut p1.syms);
    let mut a = Asm::new(opts, 2, prev);
    // The files read in pass 1 (split into lines) serve pass 2.
    a.file_cache = std::mem::take(&mut p1.file_cache);
    a.run_top(name, text);

    let errors: Vec<&Diagnostic> = a
        .diags
        .iter()
        .filter(|d| d.severity == Severity::Error)
        .collect();
    if let Some(first) = errors.first() {
        return Err(AsmError {
            file: first.file.clone(),
            line: first.line,
            col: first.col,
            code: first.code,
            message: first.message.clone(),
            diagnostics: a.diags.clone(),
        });
    }

    let (image, badrom) = a.image();

    let report = super::report::MemoryReport::build(&image, &a.ram, &a.branches);
    let warnings = a.diags.clone();
    Ok(Assembly {
        image,
        source_name: name.to_string(),
        list_rows: a.listing,
        warnings,
        messages: a.messages,
        asserts: a.asserts,
        report,
        branch_targets: a.branches,
        ram: a.ram,
        badrom,
        eeprom_hex: a.ee_words,
        hex_format: a.hex_format,
    })
}
