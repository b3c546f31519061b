//! Writing gputils-format (Microchip COFF, version 2) relocatable objects.
//!
//! Layout (all little-endian), as gpasm 1.4 writes it:
//!
//! - file header, 20 bytes: magic 0x1240, section count u16, time stamp
//!   u32, symbol table offset u32, symbol count u32, optional header size
//!   u16 (18), flags u16 (0);
//! - optional header, 18 bytes: magic 0x5678, version u32 (1), processor
//!   u32 (0x877A), ROM width u32 (14), RAM width u32 (8);
//! - section headers, 40 bytes: name[8] (or 0, 0, 0, 0 + string offset),
//!   physical and virtual address u32 (absolute sections: their address),
//!   size in bytes u32, data, relocation and line table offsets u32,
//!   relocation and line counts u16, flags u32 (0x20 code, 0x40 idata,
//!   0x80 udata, 0x2000 shared, 0x4000 overlay, 0x1000 absolute);
//! - every section's data (code: words low byte first), then every
//!   section's relocations (12 bytes: byte offset u32, symbol index u32,
//!   offset i16, type u16), then every section's line numbers (16 bytes:
//!   `.file` symbol index u32, line u16, word address u32, flags u16,
//!   function u32);
//! - the symbol table, 20 bytes each: name[8], value u32, section number
//!   i16 (0 undefined, -2 debug), type u32, class u8 (2 external, 3 static,
//!   6 label, 103 file, 107 end of file, 109 section), aux count u8; `.file`
//!   has one aux (string offset of the file name, line included, flags) and
//!   a section symbol one aux (length, relocations, line numbers);
//! - the string table: its size u32 (including itself), then NUL-terminated
//!   names longer than 8 bytes.
//!
//! The time stamp is `SOURCE_DATE_EPOCH` or 0, so objects are deterministic.

use std::rc::Rc;

use super::reloc::{Kind, State, SymDef};

const C_EXT: u8 = 2;
const C_STAT: u8 = 3;
const C_LABEL: u8 = 6;
const C_FILE: u8 = 103;
const C_EOF: u8 = 107;
const C_SECTION: u8 = 109;

struct Strings(Vec<u8>);

impl Strings {
    fn add(&mut self, s: &str) -> u32 {
        let at = self.0.len() as u32 + 4;
        self.0.extend_from_slice(s.as_bytes());
        self.0.push(0);
        at
    }
    fn name(&mut self, s: &str) -> [u8; 8] {
        let mut n = [0u8; 8];
        if s.len() <= 8 {
            n[..s.len()].copy_from_slice(s.as_bytes());
        } else {
            let at = self.add(s);
            n[4..].copy_from_slice(&at.to_le_bytes());
        }
        n
    }
}

struct Sym {
    name: [u8; 8],
    value: u32,
    section: i16,
    class: u8,
    aux: Option<[u8; 20]>,
}

fn push_sym(out: &mut Vec<u8>, s: &Sym) {
    out.extend_from_slice(&s.name);
    out.extend_from_slice(&s.value.to_le_bytes());
    out.extend_from_slice(&s.section.to_le_bytes());
    out.extend_from_slice(&0u32.to_le_bytes());
    out.push(s.class);
    out.push(u8::from(s.aux.is_some()));
    if let Some(a) = &s.aux {
        out.extend_from_slice(a);
    }
}

fn stamp() -> u32 {
    std::env::var("SOURCE_DATE_EPOCH")
        .ok()
        .and_then(|s| s.trim().parse().ok())
        .unwrap_or(0)
}

/// The symbol table of an object: the `.file` entries, the externs, each
/// section with its labels (then its `auto` labels), `.eof`; and the symbol
/// number of each of the state's symbols.
struct Symbols {
    syms: Vec<Sym>,
    count: u32,
    /// The source files (the top-level one first), and the symbol number of
    /// each one's `.file` entry.
    files: Vec<Rc<str>>,
    file_index: Vec<u32>,
    sym_index: Vec<u32>,
}

/// The file offsets of each section's data, relocations and line records
/// (0 when it has none), and of the symbol table.
struct Layout {
    data_at: Vec<u32>,
    rel_at: Vec<u32>,
    line_at: Vec<u32>,
    symptr: u32,
}

/// The COFF bytes of an assembled relocatable source (`top` is the main
/// source file's name).
pub(super) fn write_object(state: &State, top: &str) -> Vec<u8> {
    let mut strings = Strings(Vec::new());
    let t = symbols(state, top, &mut strings);
    let l = layout(state);
    let mut out = Vec::new();
    write_headers(&mut out, state, &t, &l, &strings);
    write_sections(&mut out, state, &t, &l);
    debug_assert_eq!(out.len() as u32, l.symptr);
    for s in &t.syms {
        push_sym(&mut out, s);
    }
    out.extend_from_slice(&(strings.0.len() as u32 + 4).to_le_bytes());
    out.extend_from_slice(&strings.0);
    out
}

/// The symbol table (names longer than 8 bytes go to `strings`).
fn symbols(state: &State, top: &str, strings: &mut Strings) -> Symbols {
    // Files: the top-level source, then every file that emitted code.
    let mut files: Vec<Rc<str>> = vec![Rc::from(top)];
    for s in &state.sections {
        for (_, f, _) in &s.lines {
            if !files.iter().any(|g| **g == **f) {
                files.push(f.clone());
            }
        }
    }
    let mut syms: Vec<Sym> = Vec::new();
    let mut count = 0u32;
    let mut file_index = Vec::new();
    for f in &files {
        file_index.push(count);
        let mut aux = [0u8; 20];
        let at = strings.add(f);
        aux[..4].copy_from_slice(&at.to_le_bytes());
        syms.push(Sym {
            name: *b".file\0\0\0",
            value: 0,
            section: -2,
            class: C_FILE,
            aux: Some(aux),
        });
        count += 2;
    }
    let mut sym_index = vec![0u32; state.syms.len()];
    for (i, s) in state.syms.iter().enumerate() {
        if s.def == SymDef::Extern {
            sym_index[i] = count;
            syms.push(Sym {
                name: strings.name(&s.name),
                value: 0,
                section: 0,
                class: C_EXT,
                aux: None,
            });
            count += 1;
        }
    }
    for (k, sec) in state.sections.iter().enumerate() {
        let mut aux = [0u8; 20];
        aux[..4].copy_from_slice(&sec.size.to_le_bytes());
        aux[4..6].copy_from_slice(&(sec.relocs.len() as u16).to_le_bytes());
        aux[6..8].copy_from_slice(&(sec.lines.len() as u16).to_le_bytes());
        syms.push(Sym {
            name: strings.name(&sec.name),
            value: sec.addr.unwrap_or(0),
            section: k as i16 + 1,
            class: C_SECTION,
            aux: Some(aux),
        });
        count += 2;
        for auto in [false, true] {
            for (i, s) in state.syms.iter().enumerate() {
                let (section, value, class) = match s.def {
                    SymDef::Label { section, value } if !auto => (
                        section,
                        value,
                        if state.is_global(&s.name) {
                            C_EXT
                        } else {
                            C_STAT
                        },
                    ),
                    SymDef::Auto { section, value } if auto => (section, value, C_LABEL),
                    _ => continue,
                };
                if section != k {
                    continue;
                }
                sym_index[i] = count;
                syms.push(Sym {
                    name: strings.name(&s.name),
                    value,
                    section: k as i16 + 1,
                    class,
                    aux: None,
                });
                count += 1;
            }
        }
    }
    syms.push(Sym {
        name: *b".eof\0\0\0\0",
        value: 0,
        section: -2,
        class: C_EOF,
        aux: None,
    });
    count += 1;
    Symbols {
        syms,
        count,
        files,
        file_index,
        sym_index,
    }
}

/// Where each part of the object goes.
fn layout(state: &State) -> Layout {
    let nsec = state.sections.len();
    let headers = 20 + 18 + 40 * nsec;
    let mut data_at = Vec::new();
    let mut at = headers as u32;
    for s in &state.sections {
        let has = matches!(s.kind, Kind::Code | Kind::Idata) && s.size > 0;
        data_at.push(if has { at } else { 0 });
        if has {
            at += s.size;
        }
    }
    let mut rel_at = Vec::new();
    for s in &state.sections {
        rel_at.push(if s.relocs.is_empty() { 0 } else { at });
        at += 12 * s.relocs.len() as u32;
    }
    let mut line_at = Vec::new();
    for s in &state.sections {
        line_at.push(if s.lines.is_empty() { 0 } else { at });
        at += 16 * s.lines.len() as u32;
    }
    Layout {
        data_at,
        rel_at,
        line_at,
        symptr: at,
    }
}

/// The file header, the optional header and the section headers.
fn write_headers(out: &mut Vec<u8>, state: &State, t: &Symbols, l: &Layout, strings: &Strings) {
    let nsec = state.sections.len();
    out.extend_from_slice(&0x1240u16.to_le_bytes());
    out.extend_from_slice(&(nsec as u16).to_le_bytes());
    out.extend_from_slice(&stamp().to_le_bytes());
    out.extend_from_slice(&l.symptr.to_le_bytes());
    out.extend_from_slice(&t.count.to_le_bytes());
    out.extend_from_slice(&18u16.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&0x5678u16.to_le_bytes());
    out.extend_from_slice(&1u32.to_le_bytes());
    out.extend_from_slice(&0x877Au32.to_le_bytes());
    out.extend_from_slice(&14u32.to_le_bytes());
    out.extend_from_slice(&8u32.to_le_bytes());
    for (k, s) in state.sections.iter().enumerate() {
        // Section names longer than 8 bytes share the symbol's string.
        let name = if s.name.len() <= 8 {
            let mut n = [0u8; 8];
            n[..s.name.len()].copy_from_slice(s.name.as_bytes());
            n
        } else {
            let at = find_string(&strings.0, &s.name);
            let mut n = [0u8; 8];
            n[4..].copy_from_slice(&at.to_le_bytes());
            n
        };
        out.extend_from_slice(&name);
        let addr = s.addr.unwrap_or(0);
        out.extend_from_slice(&addr.to_le_bytes());
        out.extend_from_slice(&addr.to_le_bytes());
        out.extend_from_slice(&s.size.to_le_bytes());
        out.extend_from_slice(&l.data_at[k].to_le_bytes());
        out.extend_from_slice(&l.rel_at[k].to_le_bytes());
        out.extend_from_slice(&l.line_at[k].to_le_bytes());
        out.extend_from_slice(&(s.relocs.len() as u16).to_le_bytes());
        out.extend_from_slice(&(s.lines.len() as u16).to_le_bytes());
        let abs = if s.addr.is_some() { 0x1000 } else { 0 };
        out.extend_from_slice(&(s.kind.flags() | abs).to_le_bytes());
    }
}

/// Each section's data, then the relocations, then the line records.
fn write_sections(out: &mut Vec<u8>, state: &State, t: &Symbols, l: &Layout) {
    for (k, s) in state.sections.iter().enumerate() {
        if l.data_at[k] != 0 {
            let mut d = s.data.clone();
            d.resize(s.size as usize, 0);
            out.extend_from_slice(&d);
        }
    }
    for s in &state.sections {
        for r in &s.relocs {
            out.extend_from_slice(&r.at.to_le_bytes());
            out.extend_from_slice(&t.sym_index[r.sym].to_le_bytes());
            out.extend_from_slice(&r.offset.to_le_bytes());
            out.extend_from_slice(&(r.kind as u16).to_le_bytes());
        }
    }
    for s in &state.sections {
        for (addr, f, line) in &s.lines {
            let fi = t.files.iter().position(|g| **g == **f).unwrap_or(0);
            out.extend_from_slice(&t.file_index[fi].to_le_bytes());
            out.extend_from_slice(&(*line as u16).to_le_bytes());
            out.extend_from_slice(&addr.to_le_bytes());
            out.extend_from_slice(&0u16.to_le_bytes());
            out.extend_from_slice(&0u32.to_le_bytes());
        }
    }
}

/// Offset (as the string table counts, from its size field) of `s`.
fn find_string(table: &[u8], s: &str) -> u32 {
    let mut at = 0;
    for part in table.split(|&b| b == 0) {
        if part == s.as_bytes() {
            return at as u32 + 4;
        }
        at += part.len() + 1;
    }
    0
}

/// A COFF object as read back (gputils' version 2 format, 14-bit core).
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct Object {
    /// Sections in file order.
    pub sections: Vec<ObjSection>,
    /// Symbols in file order (aux entries folded into their symbol).
    pub symbols: Vec<ObjSymbol>,
}

/// One section of an [`Object`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ObjSection {
    /// Name.
    pub name: String,
    /// Physical address (absolute sections).
    pub addr: u32,
    /// Size in bytes.
    pub size: u32,
    /// Flags (0x20 code, 0x40 idata, 0x80 udata, 0x1000 absolute, 0x2000
    /// shared, 0x4000 overlay).
    pub flags: u32,
    /// Contents (code and idata; empty for udata).
    pub data: Vec<u8>,
    /// Relocations.
    pub relocs: Vec<ObjReloc>,
    /// Line numbers: (file symbol index, line, word address).
    pub lines: Vec<(u32, u16, u32)>,
}

/// One relocation of an [`ObjSection`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ObjReloc {
    /// Byte offset in the section.
    pub at: u32,
    /// Index into [`Object::symbols`] (the raw COFF index, aux entries counted).
    pub symbol: u32,
    /// Offset added to the symbol.
    pub offset: i16,
    /// gputils relocation type.
    pub kind: u16,
}

/// One symbol of an [`Object`].
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct ObjSymbol {
    /// Raw COFF index (aux entries counted).
    pub index: u32,
    /// Name.
    pub name: String,
    /// Value.
    pub value: u32,
    /// Section number (1-based; 0 undefined; negative: absolute/debug).
    pub section: i16,
    /// Storage class.
    pub class: u8,
    /// The aux entry's bytes, if any (`.file`: string offset of the name
    /// resolved into [`ObjSymbol::aux_name`]).
    pub aux: Option<[u8; 20]>,
    /// `.file`: the file name.
    pub aux_name: Option<String>,
}

/// Why an object could not be read: the byte offset and what was wrong.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("byte {offset}: {message}")]
pub struct CoffError {
    /// Byte offset in the file.
    pub offset: usize,
    /// What is wrong.
    pub message: String,
}

struct Rd<'a>(&'a [u8]);

impl Rd<'_> {
    fn bytes(&self, at: usize, n: usize, what: &str) -> Result<&[u8], CoffError> {
        at.checked_add(n)
            .and_then(|e| self.0.get(at..e))
            .ok_or_else(|| CoffError {
                offset: at.min(self.0.len()),
                message: format!(
                    "truncated {what} ({n} bytes needed, file has {})",
                    self.0.len()
                ),
            })
    }
    fn u16(&self, at: usize, what: &str) -> Result<u16, CoffError> {
        let b = self.bytes(at, 2, what)?;
        Ok(u16::from_le_bytes([b[0], b[1]]))
    }
    fn u32(&self, at: usize, what: &str) -> Result<u32, CoffError> {
        let b = self.bytes(at, 4, what)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
}

fn bad(offset: usize, message: impl Into<String>) -> CoffError {
    CoffError {
        offset,
        message: message.into(),
    }
}

/// Read a gputils COFF object (version 2, as gpasm 1.4 and `picsim asm -c`
/// write it). Every offset and count is checked against the file: a
/// truncated or corrupt object is an error naming the byte, never a panic.
pub fn read_object(d: &[u8]) -> Result<Object, CoffError> {
    let r = Rd(d);
    let magic = r.u16(0, "file header")?;
    if magic != 0x1240 {
        return Err(bad(
            0,
            format!("not a gputils COFF v2 object (magic 0x{magic:04X}, expected 0x1240)"),
        ));
    }
    let nsec = r.u16(2, "file header")? as usize;
    let symptr = r.u32(8, "file header")? as usize;
    let nsyms = r.u32(12, "file header")? as usize;
    let opthdr = r.u16(16, "file header")? as usize;
    if opthdr != 18 {
        return Err(bad(
            16,
            format!("optional header size {opthdr}, expected 18"),
        ));
    }
    let proc_type = r.u32(26, "optional header")?;
    if proc_type != 0x877A {
        return Err(bad(
            26,
            format!("processor 0x{proc_type:X} is not the 16F877A (0x877A)"),
        ));
    }
    let sec0 = 20 + opthdr;
    // Symbols first: the string table follows them.
    let sym_bytes = nsyms
        .checked_mul(20)
        .ok_or_else(|| bad(12, "symbol count overflows"))?;
    r.bytes(symptr, sym_bytes, "symbol table")?;
    let strtab = symptr + sym_bytes;
    let strsize = if strtab == d.len() {
        4
    } else {
        r.u32(strtab, "string table size")? as usize
    };
    if strsize < 4 {
        return Err(bad(
            strtab,
            format!("string table size {strsize} is below 4"),
        ));
    }
    let strings = if strtab == d.len() {
        &[][..]
    } else {
        r.bytes(strtab, strsize, "string table")?
    };
    let string_at = |off: u32, at: usize| -> Result<String, CoffError> {
        let o = off as usize;
        if o < 4 || o >= strings.len() {
            return Err(bad(
                at,
                format!("string offset {off} outside the string table"),
            ));
        }
        let end = strings[o..]
            .iter()
            .position(|&b| b == 0)
            .ok_or_else(|| bad(at, format!("string at offset {off} is not terminated")))?;
        Ok(String::from_utf8_lossy(&strings[o..o + end]).into_owned())
    };
    let name8 = |b: &[u8], at: usize| -> Result<String, CoffError> {
        if b[..4] == [0, 0, 0, 0] {
            string_at(u32::from_le_bytes([b[4], b[5], b[6], b[7]]), at)
        } else {
            let n = b.iter().position(|&c| c == 0).unwrap_or(8);
            Ok(String::from_utf8_lossy(&b[..n]).into_owned())
        }
    };
    let mut obj = Object::default();
    let mut i = 0;
    while i < nsyms {
        let at = symptr + 20 * i;
        let e = r.bytes(at, 20, "symbol")?;
        let numaux = e[19] as usize;
        if i + numaux >= nsyms {
            return Err(bad(at, "aux entry past the end of the symbol table"));
        }
        let class = e[18];
        let mut s = ObjSymbol {
            index: i as u32,
            name: name8(&e[..8], at)?,
            value: u32::from_le_bytes([e[8], e[9], e[10], e[11]]),
            section: i16::from_le_bytes([e[12], e[13]]),
            class,
            aux: None,
            aux_name: None,
        };
        if numaux > 0 {
            let a = r.bytes(at + 20, 20, "aux symbol")?;
            let mut aux = [0u8; 20];
            aux.copy_from_slice(a);
            if class == C_FILE {
                s.aux_name = Some(string_at(
                    u32::from_le_bytes([aux[0], aux[1], aux[2], aux[3]]),
                    at + 20,
                )?);
            }
            s.aux = Some(aux);
        }
        if s.section > nsec as i16 {
            return Err(bad(
                at,
                format!("symbol \"{}\" in section {} of {nsec}", s.name, s.section),
            ));
        }
        obj.symbols.push(s);
        i += 1 + numaux;
    }
    for k in 0..nsec {
        let at = sec0 + 40 * k;
        let h = r.bytes(at, 40, "section header")?;
        let f = |o: usize| u32::from_le_bytes([h[o], h[o + 1], h[o + 2], h[o + 3]]);
        let mut s = ObjSection {
            name: name8(&h[..8], at)?,
            addr: f(8),
            size: f(16),
            flags: f(36),
            ..ObjSection::default()
        };
        let (scnptr, relptr, lnnoptr) = (f(20) as usize, f(24) as usize, f(28) as usize);
        let nreloc = u16::from_le_bytes([h[32], h[33]]) as usize;
        let nlnno = u16::from_le_bytes([h[34], h[35]]) as usize;
        if s.flags & 0x60 != 0 && s.size > 0 {
            s.data = r.bytes(scnptr, s.size as usize, "section data")?.to_vec();
        } else if s.size > 0x10_0000 {
            return Err(bad(
                at + 16,
                format!("section size {} is implausible", s.size),
            ));
        }
        for j in 0..nreloc {
            let e = r.bytes(relptr + 12 * j, 12, "relocation")?;
            let rel = ObjReloc {
                at: u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
                symbol: u32::from_le_bytes([e[4], e[5], e[6], e[7]]),
                offset: i16::from_le_bytes([e[8], e[9]]),
                kind: u16::from_le_bytes([e[10], e[11]]),
            };
            if rel.symbol as usize >= nsyms {
                return Err(bad(
                    relptr + 12 * j + 4,
                    format!("relocation symbol {} of {nsyms}", rel.symbol),
                ));
            }
            if rel.at as usize + 2 > s.data.len() {
                return Err(bad(
                    relptr + 12 * j,
                    format!(
                        "relocation at byte {} outside section \"{}\"",
                        rel.at, s.name
                    ),
                ));
            }
            s.relocs.push(rel);
        }
        for j in 0..nlnno {
            let e = r.bytes(lnnoptr + 16 * j, 16, "line number")?;
            s.lines.push((
                u32::from_le_bytes([e[0], e[1], e[2], e[3]]),
                u16::from_le_bytes([e[4], e[5]]),
                u32::from_le_bytes([e[6], e[7], e[8], e[9]]),
            ));
        }
        obj.sections.push(s);
    }
    Ok(obj)
}

impl Object {
    /// The symbol with raw COFF index `index`.
    pub fn symbol(&self, index: u32) -> Option<&ObjSymbol> {
        self.symbols
            .binary_search_by_key(&index, |s| s.index)
            .ok()
            .map(|i| &self.symbols[i])
    }
}
