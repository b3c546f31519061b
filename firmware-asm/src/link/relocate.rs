//! Relocation: the placed ROM sections' words with their relocations
//! applied, written into the image, and the image's symbols and source
//! lines.

use std::collections::HashMap;

use picsim_emulator::image::{Image, SourceLine, Symbol, SymbolKind};

use super::resolve::{Symbols, C_EXT};
use super::sections::{Mem, Sec, STYP_TEXT};
use super::LinkError;
use crate::asm::coff::{ObjReloc, Object};

/// gputils' 14-bit relocation types.
const R_CALL: u16 = 1;
const R_GOTO: u16 = 2;
const R_HIGH: u16 = 3;
const R_LOW: u16 = 4;
const R_BANKSEL: u16 = 6;
const R_ALL: u16 = 8;
const R_IBANKSEL: u16 = 9;
const R_F: u16 = 10;
const R_UPPER: u16 = 21;
const R_PAGESEL_BITS: u16 = 24;

/// COFF storage classes of the symbols the image lists: external, static,
/// label.
const C_STAT: u8 = 3;
const C_LABEL: u8 = 6;

/// Relocate ROM section `s` and write its words into `image`; RAM
/// sections write nothing.
pub(super) fn section_into(
    image: &mut Image,
    s: &Sec,
    objs: &[Object],
    syms: &Symbols,
) -> Result<(), LinkError> {
    if s.mem != Mem::Rom {
        return Ok(());
    }
    let mut words = s.words.clone();
    if let Some(o) = s.obj {
        for r in &objs[o].sections[s.idx].relocs {
            let v = syms.addr_of(o, r.symbol)? as i64 + i64::from(r.offset);
            apply(&mut words, r, v)
                .map_err(|e| LinkError(format!("{}: {e}", s.describe(syms.files))))?;
        }
    }
    let at = s.addr.unwrap_or(0);
    for (i, w) in words.iter().enumerate() {
        put(image, at.saturating_add(i as u32), *w & 0x3FFF)
            .map_err(|e| LinkError(format!("{} {e}", s.describe(syms.files))))?;
    }
    Ok(())
}

/// Apply relocation `r` with symbol value `v` to the section's `words`;
/// the error is the message after the section's name.
fn apply(words: &mut [u16], r: &ObjReloc, v: i64) -> Result<(), String> {
    let wi = (r.at / 2) as usize;
    let Some(w) = words.get_mut(wi) else {
        return Err(format!("relocation at byte {} outside the section", r.at));
    };
    match r.kind {
        R_CALL | R_GOTO => *w |= (v & 0x7FF) as u16,
        R_F => *w |= (v & 0x7F) as u16,
        R_LOW => *w |= (v & 0xFF) as u16,
        R_HIGH => *w |= ((v >> 8) & 0xFF) as u16,
        R_UPPER => *w |= ((v >> 16) & 0xFF) as u16,
        R_ALL => *w |= (v & 0x3FFF) as u16,
        R_IBANKSEL => *w = if v & 0x100 != 0 { 0x1783 } else { 0x1383 },
        R_BANKSEL | R_PAGESEL_BITS => {
            // bcf/bsf of STATUS RP0, RP1 (a bank) or PCLATH 3, 4 (a page).
            let (bit0, bit1, sel) = if r.kind == R_BANKSEL {
                (0x1283, 0x1303, v >> 7)
            } else {
                (0x118A, 0x120A, v >> 11)
            };
            let set = |op: u16, on: bool| if on { op | 0x0400 } else { op };
            *w = set(bit0, sel & 1 != 0);
            let Some(w2) = words.get_mut(wi + 1) else {
                return Err(format!(
                    "bank/page selection at byte {} needs two words",
                    r.at
                ));
            };
            *w2 = set(bit1, sel & 2 != 0);
        }
        k => {
            return Err(format!(
                "relocation type {k} at byte {} is not supported for the 14-bit core",
                r.at
            ))
        }
    }
    Ok(())
}

/// Write word `w` at program-space address `a` (program, ID locations,
/// configuration word, EEPROM); the error is the message after the
/// section's name.
fn put(image: &mut Image, a: u32, w: u16) -> Result<(), String> {
    let slot = match a {
        0..=0x1FFF => &mut image.program[a as usize],
        0x2000..=0x2003 => &mut image.idlocs[(a - 0x2000) as usize],
        0x2007 => &mut image.config,
        0x2100..=0x21FF => {
            image.eeprom[(a - 0x2100) as usize] = Some((w & 0xFF) as u8);
            return Ok(());
        }
        _ => return Err(format!("writes 0x{a:X}, outside program memory")),
    };
    if slot.is_some() {
        return Err(format!("overlaps another section at 0x{a:X}"));
    }
    *slot = Some(w);
    Ok(())
}

/// The image's symbols (every external, static and label symbol of a
/// placed section, and `_cinit`; sorted, one per name) and source lines
/// (the first line at each program address).
pub(super) fn symbols_and_lines(
    image: &mut Image,
    objs: &[Object],
    syms: &Symbols,
) -> Result<(), LinkError> {
    let mut names: Vec<(String, u32, SymbolKind)> = Vec::new();
    for (o, obj) in objs.iter().enumerate() {
        for s in &obj.symbols {
            if matches!(s.class, C_EXT | C_STAT | C_LABEL) && s.section > 0 {
                let sec = &obj.sections[s.section as usize - 1];
                let kind = if sec.flags & STYP_TEXT != 0 {
                    SymbolKind::Code
                } else {
                    SymbolKind::Data
                };
                names.push((s.name.clone(), syms.addr_of(o, s.index)?, kind));
            }
        }
        lines_of(image, o, obj, syms);
    }
    if let Some(a) = syms.cinit {
        names.push(("_cinit".into(), a, SymbolKind::Code));
    }
    names.sort();
    names.dedup_by(|a, b| a.0 == b.0);
    image.symbols = names
        .into_iter()
        .map(|(name, value, kind)| Symbol { name, value, kind })
        .collect();
    image.sort_symbols();
    image.sort_lines();
    Ok(())
}

/// The source lines of object `o`'s placed sections, at their placed
/// addresses (the first line wins at an address).
fn lines_of(image: &mut Image, o: usize, obj: &Object, syms: &Symbols) {
    let files: HashMap<u32, String> = obj
        .symbols
        .iter()
        .filter_map(|s| s.aux_name.clone().map(|n| (s.index, n)))
        .collect();
    for (k, sec) in obj.sections.iter().enumerate() {
        let Some(&(b, abs)) = syms.base.get(&(o, k)) else {
            continue;
        };
        for &(f, line, a) in &sec.lines {
            let Some(file) = files.get(&f) else { continue };
            let fi = match image.files.iter().position(|x| x == file) {
                Some(i) => i,
                None => {
                    image.files.push(file.clone());
                    image.files.len() - 1
                }
            };
            let addr = if abs { a } else { b.wrapping_add(a) };
            if addr < 0x2000 && !image.lines.iter().any(|l| l.addr == addr) {
                image.lines.push(SourceLine {
                    addr,
                    file: fi as u32,
                    line: line.into(),
                });
            }
        }
    }
}
