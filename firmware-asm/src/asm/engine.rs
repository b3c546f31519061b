//! The two-pass assembler proper. Pass 1 runs the whole source (includes,
//! macros, conditionals, loops) only to learn label addresses; pass 2 runs it
//! again with forward references resolved and produces the image, the
//! listing and the diagnostics.

use std::borrow::Cow;
use std::collections::{BTreeMap, HashMap, HashSet};
use std::hash::{BuildHasherDefault, Hasher};
use std::rc::Rc;

use picsim_emulator::image::{Image, SourceLine, Symbol, SymbolKind};
use picsim_emulator::isa::{encode, Insn};

use super::expr::{self, Env, ExprError};
use super::lexer::{self, comment_start, Radix, Tok, TokKind};
use super::{
    AsmError, AsmOptions, Assembly, Diagnostic, HexFormat, Severity, SimDirective, SimKind,
};

mod cond;
mod directive;
mod encode;
mod files;
mod macros;
mod sections;
mod special;
mod syntax;

use cond::Conds;
use directive::{is_directive, Directive};
use encode::is_base_mnemonic;
use files::text_lines;
use macros::{Define, Macro};
pub(super) use sections::assemble_object;
use syntax::{
    is_assign_at, is_special, line_directive, lower, read_ident, split_args, split_head, Head,
};

/// Highest word address + 1 the assembler tracks (program, IDs, config, EEPROM).
const MEM_WORDS: usize = 0x2200;
/// Iteration limit of one `while` loop (gpasm's: Error 140 past it).
const WHILE_LIMIT: usize = 256;
/// Highest word address + 1 that code may be placed at (gpasm: Error 117,
/// "Address wrapped around 0").
const ADDR_LIMIT: u32 = 0x1_0000;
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

/// HEX byte address of the EEPROM region (word 0x2100).
const EE_BYTE: u32 = 0x4200;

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

    fn put_word(&mut self, word: u16, col: usize) -> Result<(), E> {
        if self.reloc.is_some() {
            return self.reloc_put_word(word, col);
        }
        let addr = self.pc;
        self.pc += 1;
        if let Some(l) = self.cur_list.as_mut() {
            if l.addr.is_none() {
                l.addr = Some(addr);
            }
            l.words.push(word);
        }
        if self.pass != 2 {
            return Ok(());
        }
        if let (true, Some((file, lineno))) = (addr < 0x2000, &self.src) {
            self.line_table.push((addr, file.clone(), *lineno));
        }
        if (0x2100..MEM_WORDS as u32).contains(&addr) {
            return self.put_eeprom_word(addr, word, col);
        }
        let wrapped = addr >= ADDR_LIMIT;
        if wrapped {
            self.warn_here(Severity::Error, 117, col, "Address wrapped around 0.");
        }
        let far = addr as usize >= MEM_WORDS;
        let taken = if wrapped {
            false
        } else if far {
            self.far.contains_key(&addr)
        } else {
            self.mem[addr as usize].is_some()
        };
        if taken {
            self.overwritten(addr, col);
        }
        // gpasm writes code and data at BADROM addresses too, with a warning
        // (the ID locations and configuration word are exempt for
        // __idlocs/__config).
        if !self.config_write && (0x2000..0x2100).contains(&addr) {
            self.warn_here(
                Severity::Warning,
                220,
                col,
                format!(
                    "Address exceeds maximum range for this processor. \
                     BADROM_START{{0x2000}} <= Address{{{addr:#x}}} <= BADROM_END{{0x20ff}}"
                ),
            );
        } else if far {
            self.warn_here(
                Severity::Warning,
                220,
                col,
                format!(
                    "Address exceeds maximum range for this processor. \
                     Address{{{addr:#x}}} > MAXROM{{0x21ff}}"
                ),
            );
        }
        if taken || wrapped {
            return Ok(());
        }
        if far {
            self.far.insert(addr, word);
            return Ok(());
        }
        let slot = &mut self.mem[addr as usize];
        *slot = Some(word);
        Ok(())
    }

    /// `$`: the word address, but where `org` counts HEX bytes (org
    /// 0x2100-0x21FF, HEX bytes 0x4200-0x42FF) gpasm's org-style address,
    /// HEX byte − 0x2100 (`org 0x2100` + `de 1` makes `$` 0x2102; past
    /// byte 0x42FF it is the word address again).
    fn here(&self) -> i64 {
        let byte = 2 * self.pc + u32::from(self.ee_odd);
        if (EE_BYTE..EE_BYTE + 0x100).contains(&byte) {
            i64::from(byte - 0x2100)
        } else {
            i64::from(self.pc)
        }
    }

    /// Pass 2: a word at EEPROM word `addr`, at HEX byte `2 × addr` (one
    /// more after an odd `org`, as gpasm places it). A word on a byte already
    /// written is Error 118. The image's EEPROM bytes are the HEX's
    /// even bytes (a programmer's view: byte n is the low byte of word
    /// 0x2100 + n); see [`Asm::ee_words`] for the HEX.
    fn put_eeprom_word(&mut self, addr: u32, word: u16, col: usize) -> Result<(), E> {
        let byte = 2 * addr + u32::from(self.ee_odd);
        let i = (byte - EE_BYTE) as usize;
        if self.ee_taken[i] || self.ee_taken[i + 1] {
            self.overwritten(addr, col);
            return Ok(());
        }
        self.ee_taken[i] = true;
        self.ee_taken[i + 1] = true;
        self.ee_words.push((byte, word));
        Ok(())
    }

    /// Error 118 at word `addr`, the first time only (as gpasm 1.4: later
    /// overwrites are silent, though the source is rejected anyway).
    fn overwritten(&mut self, addr: u32, col: usize) {
        if !self.overwrite_reported {
            self.overwrite_reported = true;
            self.warn_here(
                Severity::Error,
                118,
                col,
                format!("Overwriting previous address contents: 0x{addr:04X}"),
            );
        }
    }

    fn put_insn(&mut self, insn: Insn, col: usize) -> Result<(), E> {
        self.put_word(encode(insn), col)
    }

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

    /// One active line that is not a conditional or block start.
    fn line(&mut self, line: &Line, raw_code: &str, raw_head: Head) -> Result<Flow, E> {
        self.src = Some((line.file.clone(), line.lineno));
        if self.in_cblock {
            let op = raw_head.op.as_ref().map(|(o, _)| lower(o));
            if op.as_deref() == Some("endc") {
                self.in_cblock = false;
                return Ok(Flow::Next);
            }
            let mut text = self.substitute(raw_code).into_owned();
            if text.contains("#v(") || text.contains("#V(") {
                text = self.expand_hash_v(&text)?;
            }
            return self.cblock_line(&text).map(|_| Flow::Next);
        }
        let rawop = raw_head.op.as_ref().map(|(o, _)| lower(o));
        let no_subst = matches!(rawop.as_deref(), Some("#define" | "#undefine" | "#undef"));
        let (mut code, mut head);
        if no_subst || self.defines.is_empty() {
            code = Cow::Borrowed(raw_code);
            head = raw_head;
        } else {
            code = self.substitute(raw_code);
            // Unchanged text has the head run_lines found.
            head = match code {
                Cow::Borrowed(_) => raw_head,
                Cow::Owned(_) => split_head(&code, &self.macros),
            };
        }
        if code.contains("#v(") || code.contains("#V(") {
            code = Cow::Owned(self.expand_hash_v(&code)?);
            head = split_head(&code, &self.macros);
        }
        let rest_raw = &code[head.rest..];
        let rest = rest_raw.trim_start();
        let rest_col = head.rest + (rest_raw.len() - rest.len());

        // Assignments: `name = expr`, `name += expr`, `name++`.
        if let (Some((name, lcol)), None) = (&head.label, &head.op) {
            let t = rest.trim_start();
            let off = rest_col + (rest.len() - t.len());
            if is_assign_at(t) {
                return self.assign(name, t, off, *lcol).map(|_| Flow::Next);
            }
        }

        let Some((op, opcol)) = head.op.clone() else {
            if let Some((name, col)) = &head.label {
                self.label_here(name, *col)?;
            }
            if !rest.trim().is_empty() {
                return err(
                    Some(1102),
                    "Parser error: syntax error",
                    rest_col + rest.len() - rest.trim_start().len(),
                );
            }
            return Ok(Flow::Next);
        };
        let opl = lower(&op);
        let label = head.label.clone();
        if let Some(code) = head.col1 {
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
        }

        if head.col1 == Some(203)
            && split_head(rest, &Map::default())
                .op
                .is_some_and(|(o, _)| is_directive(&lower(&o)))
        {
            return err(Some(1102), "Parser error: syntax error", rest_col);
        }

        // Macro call.
        if let Some(m) = self.macros.get(&op).cloned() {
            if let Some((name, col)) = &label {
                self.label_here(name, *col)?;
            }
            return self.expand_macro(&m, rest, opcol);
        }

        match &*opl {
            "equ" => {
                let (name, col) = label.ok_or(E {
                    code: Some(129),
                    msg: "equ needs a label".into(),
                    col: opcol,
                })?;
                let v = self.eval_str(rest, rest_col)?;
                if let Some(l) = self.cur_list.as_mut() {
                    l.value = Some(v);
                }
                self.define_sym(&name, v, SymClass::Equ, col)?;
            }
            "set" => {
                let (name, col) = label.ok_or(E {
                    code: Some(129),
                    msg: "set needs a label".into(),
                    col: opcol,
                })?;
                let v = self.eval_str(rest, rest_col)?;
                if let Some(l) = self.cur_list.as_mut() {
                    l.value = Some(v);
                }
                self.define_sym(&name, v, SymClass::Var, col)?;
            }
            "variable" | "constant" => {
                let class = if &*opl == "variable" {
                    SymClass::Var
                } else {
                    SymClass::Equ
                };
                for (off, arg) in split_args(rest) {
                    let col = rest_col + off;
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
            }
            "cblock" => {
                if let Some((name, col)) = &label {
                    self.label_here(name, *col)?;
                }
                if !rest.trim().is_empty() {
                    self.cblock = Some(self.eval_str(rest, rest_col)?);
                }
                if self.cblock.is_none() {
                    return err(Some(128), "cblock needs a start address", rest_col);
                }
                self.in_cblock = true;
            }
            "endc" => return err(Some(129), "endc without cblock", opcol),
            "org" if self.reloc.is_some() => {
                return err(
                    Some(1102),
                    "org in relocatable mode: use an absolute section (name code ADDR)",
                    opcol,
                )
            }
            "org" => self.org_directive(&label, rest, rest_col)?,
            "#define" => self.hash_define(rest, rest_col)?,
            "#undefine" | "#undef" => {
                self.defines.remove(rest.trim());
            }
            "#include" | "include" => {
                let t = rest.trim();
                let (name, angle) =
                    if let Some(n) = t.strip_prefix('<').and_then(|s| s.strip_suffix('>')) {
                        (n, true)
                    } else if let Some(n) = t.strip_prefix('"').and_then(|s| s.strip_suffix('"')) {
                        (n, false)
                    } else {
                        (t, false)
                    };
                let col = rest_col + rest.len() - rest.trim_start().len();
                self.depth += 1;
                let r = self.include(name, line, col, angle);
                self.depth -= 1;
                return r;
            }
            "list" => {
                self.list_on = true;
                self.list_options(rest, rest_col, line)?;
            }
            "processor" => self.processor(rest, rest_col, line)?,
            "radix" => self.radix_directive(rest, rest_col, line)?,
            "errorlevel" => self.errorlevel(rest, rest_col, line)?,
            "messg" => {
                let text = self.string_arg(rest, rest_col)?;
                if self.pass == 2 {
                    self.messages.push(text.clone());
                }
                self.diag(
                    Severity::Message,
                    Some(301),
                    line,
                    opcol,
                    format!("MESSAGE: \"{text}\""),
                );
            }
            "error" => {
                let text = self.string_arg(rest, rest_col)?;
                return err(Some(101), format!("ERROR: ({text})"), opcol);
            }
            "local" => {}
            "exitm" => return Ok(Flow::Exitm),
            "end" => return Ok(Flow::End),
            "pageselw" => self.pageselw(&label, rest, rest_col, opcol)?,
            "banksel" | "bankisel" | "pagesel" => {
                self.select_directive(&opl, &label, rest, rest_col, opcol)?
            }
            "__config" | "__fuses" => self.config(rest, rest_col, opcol, line)?,
            "__idlocs" => self.idlocs(rest, rest_col, opcol, line)?,
            "__maxram" => self.maxram_directive(rest, rest_col)?,
            "__badram" => self.badram_directive(rest, rest_col, line)?,
            "title" | "subtitle" | "stitle" | "page" | "space" | "expand" | "noexpand" => {}
            "nolist" => self.list_on = false,
            ".assert" | ".sim" => {
                let text = self.string_arg(rest, rest_col)?;
                if self.pass == 2 {
                    self.asserts.push(SimDirective {
                        kind: if &*opl == ".assert" {
                            SimKind::Assert
                        } else {
                            SimKind::Sim
                        },
                        address: self.pc,
                        text,
                        file: line.file.to_string(),
                        line: line.lineno,
                    });
                }
            }
            "res" => self.res_directive(&label, rest, rest_col, opcol)?,
            "dw" | "data" | "db" | "da" | "dt" | "de" | "fill" => {
                if let Some((name, col)) = &label {
                    self.label_here(name, *col)?;
                }
                if !self.reloc_data(&opl, rest, rest_col)? {
                    self.data(&opl, rest, rest_col, line)?;
                }
            }
            "code" | "udata" | "udata_shr" | "udata_ovr" | "idata" | "extern" | "global"
                if self.reloc.is_some() =>
            {
                return self.reloc_directive(&opl, label, rest, rest_col, line);
            }
            _ if is_special(&opl) => {
                if let Some((name, col)) = &label {
                    self.label_here(name, *col)?;
                }
                if let Some(r) = self.special(&opl, rest, rest_col, opcol, line) {
                    r?;
                }
            }
            _ if is_base_mnemonic(&opl) => {
                if let Some((name, col)) = &label {
                    self.label_here(name, *col)?;
                }
                let toks = self.lex(rest, rest_col)?;
                self.instruction(&opl, &toks, opcol, rest_col + rest.len(), line)?;
            }
            // gpasm's object-only directives in absolute mode (the 18F
            // access-bank ones too) and its 16-bit-only `code_pack`.
            "code" | "udata" | "udata_shr" | "udata_ovr" | "idata" | "extern" | "global"
            | "udata_acs" | "idata_acs" | "access_ovr"
                if self.reloc.is_none() =>
            {
                return err(
                    Some(149),
                    format!("Directive only allowed when generating an object file: \"{op}\""),
                    opcol,
                )
            }
            "code_pack" => {
                return err(
                    Some(181),
                    "code_pack is only supported on 16bit cores.",
                    opcol,
                )
            }
            _ => return err(Some(181), format!("Unknown opcode: \"{op}\""), opcol),
        }
        Ok(Flow::Next)
    }

    /// "org": set the address (in the EEPROM region, gpasm's HEX-byte
    /// addressing: see [`Asm::put_eeprom_word`]), then the label.
    fn org_directive(
        &mut self,
        label: &Option<(String, usize)>,
        rest: &str,
        rest_col: usize,
    ) -> Result<(), E> {
        let v = self.eval_str(rest, rest_col)?;
        if !(0..=u32::MAX as i64).contains(&v) {
            return err(
                Some(220),
                format!("Address exceeds maximum range for this processor: org 0x{v:X}"),
                rest_col,
            );
        }
        if (0x2100..0x2200).contains(&v) {
            // gpasm addresses the EEPROM region in HEX bytes: each
            // EEPROM byte takes two, so org 0x2100 + 2n is byte n.
            // gpasm 1.4 does so only below org 0x2200 (bytes 0-127):
            // org 0x2200 is the word 0x2200 (BADROM, Warning 220).
            // An odd org is an odd HEX byte address: the words go
            // one byte up (see put_eeprom_word).
            self.pc = 0x2100 + (v as u32 - 0x2100) / 2;
            self.ee_odd = v % 2 != 0;
        } else {
            self.pc = v as u32;
            self.ee_odd = false;
        }
        if let Some(l) = self.cur_list.as_mut() {
            l.addr = Some(v as u32);
        }
        if let Some((name, col)) = label {
            self.label_here(name, *col)?;
        }
        Ok(())
    }

    /// `pageselw k`: `movlw` of the page number, `movwf PCLATH`.
    fn pageselw(
        &mut self,
        label: &Option<(String, usize)>,
        rest: &str,
        rest_col: usize,
        opcol: usize,
    ) -> Result<(), E> {
        if let Some((name, col)) = label {
            self.label_here(name, *col)?;
        }
        let v = self.eval_str(rest, rest_col)?;
        // gpasm 1.4 loads the page number (not the PCLATH bits).
        self.put_insn(
            Insn::Movlw {
                k: ((v >> 11) & 3) as u8,
            },
            opcol,
        )?;
        self.put_insn(Insn::Movwf { f: 0x0A }, opcol)?;
        Ok(())
    }

    /// `banksel`, `bankisel`, `pagesel`: the `bcf`/`bsf` pairs of the bank or
    /// page bits (relocatable operands through `reloc_select`).
    fn select_directive(
        &mut self,
        opl: &str,
        label: &Option<(String, usize)>,
        rest: &str,
        rest_col: usize,
        opcol: usize,
    ) -> Result<(), E> {
        if let Some((name, col)) = label {
            self.label_here(name, *col)?;
        }
        if self.reloc_select(opl, rest, rest_col, opcol)? {
            return Ok(());
        }
        let v = self.eval_str(rest, rest_col)?;
        match opl {
            "banksel" => {
                let bank = (v >> 7) & 3;
                self.bit_op(bank & 1 != 0, 3, 5, opcol)?;
                self.bit_op(bank & 2 != 0, 3, 6, opcol)?;
            }
            "bankisel" => self.bit_op((v >> 8) & 1 != 0, 3, 7, opcol)?,
            _ => {
                let page = (v >> 11) & 3;
                self.bit_op(page & 1 != 0, 0x0A, 3, opcol)?;
                self.bit_op(page & 2 != 0, 0x0A, 4, opcol)?;
            }
        }
        Ok(())
    }

    /// `res n`: n erased words (0x3FFF), as gpasm writes them in absolute
    /// mode.
    fn res_directive(
        &mut self,
        label: &Option<(String, usize)>,
        rest: &str,
        rest_col: usize,
        opcol: usize,
    ) -> Result<(), E> {
        if let Some((name, col)) = label {
            self.label_here(name, *col)?;
        }
        let n = self.eval_str(rest, rest_col)?;
        if !(0..=0x2200).contains(&n) {
            return err(Some(126), format!("res count {n} out of range"), rest_col);
        }
        if self.reloc_res(n) {
            return Ok(());
        }
        // gpasm (absolute mode) writes erased words for `res`.
        for _ in 0..n {
            self.put_word(0x3FFF, opcol)?;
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

    fn assign(&mut self, name: &str, t: &str, off: usize, lcol: usize) -> Result<(), E> {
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

    fn cblock_line(&mut self, text: &str) -> Result<(), E> {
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

    fn bit_op(&mut self, set: bool, f: u8, b: u8, col: usize) -> Result<(), E> {
        let insn = if set {
            Insn::Bsf { f, b }
        } else {
            Insn::Bcf { f, b }
        };
        self.put_insn(insn, col)
    }

    /// Values of a data directive's operands: strings as bytes, expressions as one value.
    fn data_items(&mut self, rest: &str, col: usize) -> Result<Vec<Result<i64, Vec<u8>>>, E> {
        let mut out = Vec::new();
        for (off, arg) in split_args(rest) {
            let toks = self.lex(&arg, col + off)?;
            if let [Tok {
                kind: TokKind::Str(s),
                ..
            }] = toks.as_slice()
            {
                out.push(Err(s.clone()));
            } else {
                out.push(Ok(self.eval_toks(&toks, col + off + arg.len())?));
            }
        }
        Ok(out)
    }

    fn data(&mut self, op: &str, rest: &str, col: usize, line: &Line) -> Result<(), E> {
        if op == "fill" {
            let args = split_args(rest);
            if args.len() != 2 {
                return err(Some(128), "fill needs a value and a count", col);
            }
            let count = self.eval_str(&args[1].1, col + args[1].0)?;
            if !(0..=0x2200).contains(&count) {
                return err(
                    Some(126),
                    format!("fill count {count} out of range"),
                    col + args[1].0,
                );
            }
            let vt = args[0].1.trim();
            let inner = vt
                .strip_prefix('(')
                .and_then(|s| s.strip_suffix(')'))
                .map(str::trim);
            let insn_text = inner.filter(|s| {
                let w = &s[..read_ident(s.as_bytes(), 0)];
                is_base_mnemonic(&w.to_ascii_lowercase())
            });
            for _ in 0..count {
                let word = match insn_text {
                    Some(s) => {
                        let n = read_ident(s.as_bytes(), 0);
                        let base = col + args[0].0 + 1;
                        let toks = self.lex(&s[n..], base + n)?;
                        self.insn_word(
                            &s[..n].to_ascii_lowercase(),
                            &toks,
                            base,
                            base + s.len(),
                            line,
                        )?
                    }
                    None => (self.eval_str(vt, col + args[0].0)? & 0x3FFF) as u16,
                };
                self.put_word(word, col)?;
            }
            return Ok(());
        }
        let items = self.data_items(rest, col)?;
        if items.is_empty() {
            return err(Some(128), "Missing argument(s)", col);
        }
        let bytes_of = |items: &[Result<i64, Vec<u8>>]| -> Vec<i64> {
            let mut b = Vec::new();
            for it in items {
                match it {
                    Ok(v) => b.push(*v),
                    Err(s) => b.extend(s.iter().map(|&c| c as i64)),
                }
            }
            b
        };
        match op {
            "dt" => {
                for v in bytes_of(&items) {
                    self.put_insn(
                        Insn::Retlw {
                            k: (v & 0xFF) as u8,
                        },
                        col,
                    )?;
                }
            }
            "de" => {
                for v in bytes_of(&items) {
                    self.put_word((v & 0xFF) as u16, col)?;
                }
            }
            "db" => {
                let b = bytes_of(&items);
                for &v in &b {
                    if !(-128..=255).contains(&v) {
                        self.diag(
                            Severity::Warning,
                            Some(202),
                            line,
                            col,
                            format!(
                                "Argument out of range. Least significant bits used. {} ({}) > 0xff",
                                v as i32,
                                encode::c_hex(v)
                            ),
                        );
                    }
                }
                for pair in b.chunks(2) {
                    let w = ((pair[0] & 0xFF) << 8) | pair.get(1).map(|x| x & 0xFF).unwrap_or(0);
                    self.word_303(w, line, col)?;
                }
            }
            "da" => {
                for it in &items {
                    match it {
                        Ok(v) => self.word_303(*v, line, col)?,
                        Err(s) => {
                            for pair in s.chunks(2) {
                                let w = ((pair[0] as i64 & 0x7F) << 7)
                                    | pair.get(1).map(|&x| x as i64 & 0x7F).unwrap_or(0);
                                self.put_word(w as u16, col)?;
                            }
                        }
                    }
                }
            }
            _ => {
                // dw / data
                for it in &items {
                    match it {
                        Ok(v) => self.word_303(*v, line, col)?,
                        Err(s) => {
                            for pair in s.chunks(2) {
                                let w = ((pair[0] as i64) << 8)
                                    | pair.get(1).map(|&x| x as i64).unwrap_or(0);
                                self.word_303(w, line, col)?;
                            }
                        }
                    }
                }
            }
        }
        Ok(())
    }

    /// A data word: gpasm keeps 16 bits, then truncates a word wider than
    /// 14 bits with Message 303.
    fn word_303(&mut self, v: i64, line: &Line, col: usize) -> Result<(), E> {
        let v = v & 0xFFFF;
        if v > 0x3FFF {
            self.diag(
                Severity::Message,
                Some(303),
                line,
                col,
                format!("Program word too large. Truncated to core size: 0x{v:04X}"),
            );
        }
        self.put_word((v & 0x3FFF) as u16, col)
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

    let mut image = Image::default();
    let mut badrom = Vec::new();
    for (addr, w) in a.mem.iter().enumerate() {
        let Some(w) = *w else { continue };
        match addr {
            0..=0x1FFF => image.program[addr] = Some(w),
            0x2000..=0x2003 => image.idlocs[addr - 0x2000] = Some(w),
            0x2007 => image.config = Some(w),
            0x2100..=0x21FF => {}
            _ => badrom.push((addr as u32, w)),
        }
    }
    badrom.extend(a.far.iter().map(|(&k, &v)| (k, v)));
    // EEPROM byte n is the HEX byte 0x4200 + 2n (the low byte of word
    // 0x2100 + n); the odd bytes, high bytes to a programmer, are only in
    // the HEX.
    a.ee_words.sort_by_key(|w| w.0);
    for &(byte, w) in &a.ee_words {
        for (b, v) in [(byte, w as u8), (byte + 1, (w >> 8) as u8)] {
            let n = ((b - EE_BYTE) / 2) as usize;
            if b % 2 == 0 && n < image.eeprom.len() {
                image.eeprom[n] = Some(v);
            }
        }
    }
    let mut names: Vec<(&String, &Sym)> = a.syms.iter().collect();
    names.sort_by(|a, b| a.0.cmp(b.0));
    for (n, s) in names {
        let kind = if s.class == SymClass::Label && s.value < 0x2000 {
            SymbolKind::Code
        } else {
            SymbolKind::Data
        };
        image.symbols.push(Symbol {
            name: n.clone(),
            value: s.value as u32,
            kind,
        });
    }
    image.sort_symbols();
    for (addr, file, lineno) in &a.line_table {
        let index = match image.files.iter().position(|f| **f == **file) {
            Some(i) => i,
            None => {
                image.files.push(file.to_string());
                image.files.len() - 1
            }
        };
        image.lines.push(SourceLine {
            addr: *addr,
            file: index as u32,
            line: *lineno as u32,
        });
    }
    image.sort_lines();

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
