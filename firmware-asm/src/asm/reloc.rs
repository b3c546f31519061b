//! Relocatable mode (`picsim asm -c`): sections, `extern`/`global`, and the
//! relocations the engine records for operands that use relocatable
//! symbols. [`super::coff`] writes the result as a gputils COFF object.
//!
//! A relocatable symbol (a label in a section, an `extern`, or `$`) takes
//! part in expressions as a *tagged* value: `(id + 1) * TAG + offset`. The
//! tag survives `+`/`-` of constants, so an operand `sym + k` evaluates to
//! `tag(sym) + k` and the engine turns it into the word with a zero field
//! and a relocation `(sym, k, type)`; `high`/`low`/`upper` in front of the
//! whole operand choose the relocation type. Any other use of a relocatable
//! value (products, shifts, `high` inside a larger expression) is an error.

use std::collections::HashMap;
use std::rc::Rc;

/// Distance between two tags (expressions wrap to 32 bits as in gpasm, so
/// tags stay below 2^31: at most [`SECTION_BASE`] symbols per object,
/// offsets within ±32 K).
pub(super) const TAG: i64 = 1 << 16;
/// Tag ids at and above this name the start of a section (`$`).
const SECTION_BASE: usize = 30_000;
/// Relocatable symbols one object may define.
pub(super) const MAX_SYMBOLS: usize = SECTION_BASE;

/// gputils' relocation types (the subset the 14-bit core uses).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[repr(u16)]
pub(super) enum RelocType {
    Call = 1,
    Goto = 2,
    High = 3,
    Low = 4,
    Banksel = 6,
    All = 8,
    Ibanksel = 9,
    F = 10,
    Upper = 21,
    PageselBits = 24,
}

/// What a section holds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum Kind {
    Code,
    Udata,
    UdataShr,
    UdataOvr,
    Idata,
}

impl Kind {
    fn default_name(self) -> &'static str {
        match self {
            Kind::Code => ".code",
            Kind::Udata => ".udata",
            Kind::UdataShr => ".udata_shr",
            Kind::UdataOvr => ".udata_ovr",
            Kind::Idata => ".idata",
        }
    }
    /// COFF section flags.
    pub(super) fn flags(self) -> u32 {
        match self {
            Kind::Code => 0x20,
            Kind::Idata => 0x40,
            Kind::Udata => 0x80,
            Kind::UdataShr => 0x2080,
            Kind::UdataOvr => 0x4080,
        }
    }
}

/// One relocation: at byte offset `at` of its section.
#[derive(Clone, Debug)]
pub(super) struct Reloc {
    pub at: u32,
    pub sym: usize,
    pub offset: i16,
    pub kind: RelocType,
}

#[derive(Clone, Debug)]
pub(super) struct Section {
    pub name: String,
    pub kind: Kind,
    /// Absolute address (word address for code, RAM address for data).
    pub addr: Option<u32>,
    /// Contents: code as little-endian words, idata as bytes.
    pub data: Vec<u8>,
    /// Size in bytes (code: 2 per word; udata: reserved bytes).
    pub size: u32,
    pub relocs: Vec<Reloc>,
    /// (word address as the object records it, file, line) per code word.
    pub lines: Vec<(u32, Rc<str>, usize)>,
}

/// How a relocatable symbol is defined.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(super) enum SymDef {
    /// `extern`: defined in another object.
    Extern,
    /// A label at `value` (section-relative, or absolute in an absolute
    /// section) of section `section`.
    Label { section: usize, value: u32 },
    /// A label gpasm makes for `$` (`_SECTION_ADDR`).
    Auto { section: usize, value: u32 },
}

#[derive(Clone, Debug)]
pub(super) struct RSym {
    pub name: String,
    pub def: SymDef,
}

/// The relocatable state of one pass.
#[derive(Clone, Debug, Default)]
pub(super) struct State {
    pub sections: Vec<Section>,
    pub cur: Option<usize>,
    pub syms: Vec<RSym>,
    ids: HashMap<String, usize>,
    pub globals: Vec<(String, Rc<str>, usize)>,
    /// Section-relative counter saved per section when another is opened.
    saved_pc: Vec<u32>,
    /// More than [`MAX_SYMBOLS`] symbols were defined.
    pub too_many: bool,
}

impl State {
    /// The state for pass 2: the symbol ids of pass 1 (tags stay the same),
    /// no sections yet.
    pub(super) fn next_pass(&self) -> State {
        State {
            ids: self.ids.clone(),
            syms: self.syms.clone(),
            ..State::default()
        }
    }

    fn id(&mut self, name: &str, def: SymDef) -> usize {
        if let Some(&i) = self.ids.get(name) {
            self.syms[i].def = def;
            return i;
        }
        if self.syms.len() >= MAX_SYMBOLS {
            // Beyond the tag space: reuse the last id (the engine reports
            // the error through `too_many`).
            self.too_many = true;
            return MAX_SYMBOLS - 1;
        }
        self.syms.push(RSym {
            name: name.to_string(),
            def,
        });
        self.ids.insert(name.to_string(), self.syms.len() - 1);
        self.syms.len() - 1
    }

    pub(super) fn tag(id: usize) -> i64 {
        (id as i64 + 1) * TAG
    }

    /// Split a value into (tag id, offset); `None` for a plain number.
    pub(super) fn decode(v: i64) -> Option<(usize, i64)> {
        let k = (v + TAG / 2).div_euclid(TAG);
        if k <= 0 {
            return None;
        }
        Some(((k - 1) as usize, v - k * TAG))
    }

    /// Open (or reopen) a section; returns the new program counter.
    pub(super) fn open(
        &mut self,
        kind: Kind,
        name: Option<&str>,
        addr: Option<u32>,
        pc: u32,
    ) -> Result<u32, String> {
        if let Some(c) = self.cur {
            self.saved_pc[c] = pc;
        }
        let name = name.unwrap_or(kind.default_name());
        if let Some(i) = self.sections.iter().position(|s| s.name == name) {
            if self.sections[i].kind != kind {
                return Err(format!("Section \"{name}\" reopened with a different type"));
            }
            self.cur = Some(i);
            return Ok(self.saved_pc[i]);
        }
        self.sections.push(Section {
            name: name.to_string(),
            kind,
            addr,
            data: Vec::new(),
            size: 0,
            relocs: Vec::new(),
            lines: Vec::new(),
        });
        // Labels of an absolute section have absolute values.
        let start = addr.unwrap_or(0);
        self.saved_pc.push(start);
        self.cur = Some(self.sections.len() - 1);
        Ok(start)
    }

    pub(super) fn current(&self) -> Option<&Section> {
        self.cur.map(|c| &self.sections[c])
    }

    fn base(&self, c: usize) -> u32 {
        self.sections[c].addr.unwrap_or(0)
    }

    /// Define a label at `pc`; its value in expressions.
    pub(super) fn label(&mut self, name: &str, pc: u32) -> Result<i64, String> {
        let Some(c) = self.cur else {
            return Err(format!(
                "Label \"{name}\" outside a section in relocatable mode (add a code or udata directive)"
            ));
        };
        let id = self.id(
            name,
            SymDef::Label {
                section: c,
                value: pc,
            },
        );
        Ok(State::tag(id))
    }

    pub(super) fn declare_extern(&mut self, name: &str) -> i64 {
        let id = self.id(name, SymDef::Extern);
        State::tag(id)
    }

    /// The value of `$` at `pc` in the current section (plain `pc` outside
    /// a section).
    pub(super) fn here(&self, pc: u32) -> i64 {
        match self.cur {
            Some(c) => State::tag(SECTION_BASE + c) + i64::from(pc),
            None => i64::from(pc),
        }
    }

    /// Resolve a decoded tag to a symbol index (making gpasm's `$` label at
    /// `pc` when the tag is a section start) and the final offset.
    pub(super) fn symbol_for(&mut self, id: usize, off: i64, pc: u32) -> Option<(usize, i64)> {
        if id >= SECTION_BASE {
            let c = id - SECTION_BASE;
            let s = self.sections.get(c)?;
            let name = format!("_{}_{:04X}", s.name, pc);
            let sym = self.id(
                &name,
                SymDef::Auto {
                    section: c,
                    value: pc,
                },
            );
            return Some((sym, off - i64::from(pc)));
        }
        (id < self.syms.len()).then_some((id, off))
    }

    /// Store one code word at `pc` (word address) of the current section.
    pub(super) fn put_word(
        &mut self,
        pc: u32,
        word: u16,
        src: Option<(Rc<str>, usize)>,
    ) -> Result<(), String> {
        let c = self
            .cur
            .ok_or("Code outside a section in relocatable mode (add a code directive)")?;
        let base = self.base(c);
        let s = &mut self.sections[c];
        if s.kind != Kind::Code {
            return Err(format!(
                "Program words are not allowed in data section \"{}\"",
                s.name
            ));
        }
        let at = ((pc - base) * 2) as usize;
        if s.data.len() < at + 2 {
            s.data.resize(at + 2, 0);
        }
        s.data[at..at + 2].copy_from_slice(&word.to_le_bytes());
        s.size = s.size.max(at as u32 + 2);
        if let Some((f, l)) = src {
            s.lines.push((pc, f, l));
        }
        Ok(())
    }

    /// Store idata bytes at `pc` (byte offset) of the current section.
    pub(super) fn put_bytes(&mut self, pc: u32, bytes: &[u8]) -> Result<(), String> {
        let c = self.cur.ok_or("Data outside a section")?;
        let base = self.base(c);
        let s = &mut self.sections[c];
        let at = (pc - base) as usize;
        if s.data.len() < at + bytes.len() {
            s.data.resize(at + bytes.len(), 0);
        }
        s.data[at..at + bytes.len()].copy_from_slice(bytes);
        s.size = s.size.max((at + bytes.len()) as u32);
        Ok(())
    }

    /// Reserve `n` bytes at `pc` of the current data section.
    pub(super) fn reserve(&mut self, pc: u32, n: u32) {
        if let Some(c) = self.cur {
            let base = self.base(c);
            let s = &mut self.sections[c];
            s.size = s.size.max(pc - base + n);
        }
    }

    /// Record a relocation for the word at `pc` of the current section.
    pub(super) fn reloc(
        &mut self,
        pc: u32,
        sym: usize,
        offset: i64,
        kind: RelocType,
    ) -> Result<(), String> {
        let c = self.cur.ok_or("Relocation outside a section")?;
        let base = self.base(c);
        let offset = i16::try_from(offset)
            .map_err(|_| format!("Relocation offset {offset} out of range"))?;
        self.sections[c].relocs.push(Reloc {
            at: (pc - base) * 2,
            sym,
            offset,
            kind,
        });
        Ok(())
    }

    /// A word in its own absolute code section (the configuration word),
    /// leaving the current section as it is.
    pub(super) fn put_absolute(
        &mut self,
        name: &str,
        addr: u32,
        word: u16,
        src: Option<(Rc<str>, usize)>,
    ) -> Result<(), String> {
        let i = match self.sections.iter().position(|s| s.name == name) {
            Some(i) => i,
            None => {
                self.sections.push(Section {
                    name: name.to_string(),
                    kind: Kind::Code,
                    addr: Some(addr),
                    data: Vec::new(),
                    size: 0,
                    relocs: Vec::new(),
                    lines: Vec::new(),
                });
                self.saved_pc.push(addr);
                self.sections.len() - 1
            }
        };
        let saved = self.cur;
        self.cur = Some(i);
        let r = self.put_word(addr, word, src);
        self.cur = saved;
        r
    }

    /// `name` is a label of this object.
    pub(super) fn is_label(&self, name: &str) -> bool {
        self.ids
            .get(name)
            .is_some_and(|&i| matches!(self.syms[i].def, SymDef::Label { .. }))
    }

    /// The symbol id of a relocatable `name` (label or extern).
    pub(super) fn id_of(&self, name: &str) -> Option<usize> {
        self.ids.get(name).copied()
    }

    /// (section, section-relative value) of the label `name`.
    pub(super) fn label_at(&self, name: &str) -> Option<(usize, u32)> {
        match self.syms[*self.ids.get(name)?].def {
            SymDef::Label { section, value } => Some((section, value)),
            _ => None,
        }
    }

    /// `name` is declared `extern`.
    pub(super) fn is_extern(&self, name: &str) -> bool {
        self.ids
            .get(name)
            .is_some_and(|&i| self.syms[i].def == SymDef::Extern)
    }

    /// `name` is declared `global`.
    pub(super) fn is_global(&self, name: &str) -> bool {
        self.globals.iter().any(|g| g.0 == name)
    }

    /// Put the configuration sections last, as gpasm orders them.
    pub(super) fn config_last(&mut self) {
        let n = self.sections.len();
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by_key(|&i| self.sections[i].name.starts_with(".config_"));
        let mut new_of = vec![0; n];
        for (new, &old) in order.iter().enumerate() {
            new_of[old] = new;
        }
        let old = std::mem::take(&mut self.sections);
        let mut slots: Vec<Option<Section>> = old.into_iter().map(Some).collect();
        self.sections = order
            .iter()
            .map(|&i| slots[i].take().expect("each once"))
            .collect();
        for s in &mut self.syms {
            match &mut s.def {
                SymDef::Label { section, .. } | SymDef::Auto { section, .. } => {
                    *section = new_of[*section]
                }
                SymDef::Extern => {}
            }
        }
        self.cur = self.cur.map(|c| new_of[c]);
    }
}
