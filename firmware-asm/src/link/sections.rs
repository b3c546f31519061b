//! The sections of a link and their placement (gplink 1.4's order, see the
//! module doc of [`super`]): the objects' code, idata and udata sections,
//! the ROM copies of idata and the `.cinit` table the linker adds, then
//! absolute sections at their addresses and relocatable ones by
//! decreasing size into the smallest free gap.

use std::collections::HashMap;

use super::script::{self, RegionKind, Script};
use super::LinkError;
use crate::asm::coff::Object;

/// COFF section flags (gputils' `STYP_*`).
pub(super) const STYP_TEXT: u32 = 0x20;
const STYP_DATA: u32 = 0x40;
const STYP_BSS: u32 = 0x80;
const STYP_ABS: u32 = 0x1000;
const STYP_SHARED: u32 = 0x2000;
/// `udata_ovr`: sections of one name share one block.
pub(super) const STYP_OVERLAY: u32 = 0x4000;

/// The memory a section goes to.
#[derive(Clone, Copy, PartialEq, Eq, Debug)]
pub(super) enum Mem {
    Rom,
    Ram,
    Shared,
}

impl Mem {
    /// The script region kind that holds relocatable sections of this memory.
    fn region(self) -> RegionKind {
        match self {
            Mem::Rom => RegionKind::Code,
            Mem::Ram => RegionKind::Data,
            Mem::Shared => RegionKind::Shared,
        }
    }

    /// What a section's size counts in messages.
    fn units_name(self) -> &'static str {
        if self == Mem::Rom {
            "words"
        } else {
            "bytes"
        }
    }
}

/// A section to place.
#[derive(Debug)]
pub(super) struct Sec {
    /// The object it comes from (`None`: made by the linker).
    pub obj: Option<usize>,
    /// Its index among the object's sections.
    pub idx: usize,
    pub name: String,
    pub mem: Mem,
    /// `code`, `romdata`, `idata`, `udata`.
    pub kind: &'static str,
    /// Units: words in ROM, bytes in RAM.
    pub units: u32,
    /// Size in bytes as the object counts it.
    pub size: u32,
    /// The address of an absolute section.
    pub abs: Option<u32>,
    /// Where it was placed.
    pub addr: Option<u32>,
    /// Contents as words (ROM sections).
    pub words: Vec<u16>,
}

impl Sec {
    /// A ROM section the linker makes.
    fn linker_rom(name: String, words: Vec<u16>, units: u32) -> Sec {
        Sec {
            obj: None,
            idx: 0,
            name,
            mem: Mem::Rom,
            kind: "romdata",
            units,
            size: 2 * units,
            abs: None,
            addr: None,
            words,
        }
    }

    /// The section for messages: `file: section "name"` (the name as
    /// the object spells it, control characters escaped: one line).
    pub(super) fn describe(&self, files: &[&str]) -> String {
        let name = self.name.escape_debug();
        match self.obj {
            Some(o) => format!("{}: section \"{name}\"", files[o]),
            None => format!("section \"{name}\""),
        }
    }
}

/// All sections of a link.
#[derive(Debug)]
pub(super) struct Layout {
    pub secs: Vec<Sec>,
    /// `udata_ovr` name → its one section in `secs`.
    pub overlay: HashMap<String, usize>,
    /// (idata section, its ROM copy) in `secs`.
    rom_of: Vec<(usize, usize)>,
    /// The `.cinit` table in `secs`, when there is idata.
    pub cinit: Option<usize>,
}

/// `retlw b`.
fn retlw(b: u32) -> u16 {
    0x3400 | (b & 0xFF) as u16
}

impl Layout {
    /// The objects' sections in input order, then the idata ROM copies and
    /// `.cinit`. Sections that are neither code nor data are left out.
    pub(super) fn collect(objs: &[Object]) -> Layout {
        let mut l = Layout {
            secs: Vec::new(),
            overlay: HashMap::new(),
            rom_of: Vec::new(),
            cinit: None,
        };
        let mut idata = Vec::new();
        for (o, obj) in objs.iter().enumerate() {
            for (k, s) in obj.sections.iter().enumerate() {
                let (mem, kind) = if s.flags & STYP_TEXT != 0 {
                    (Mem::Rom, "code")
                } else if s.flags & STYP_DATA != 0 {
                    (Mem::Ram, "idata")
                } else if s.flags & STYP_SHARED != 0 {
                    (Mem::Shared, "udata")
                } else if s.flags & STYP_BSS != 0 {
                    (Mem::Ram, "udata")
                } else {
                    continue;
                };
                let units = if mem == Mem::Rom { s.size / 2 } else { s.size };
                if s.flags & STYP_OVERLAY != 0 {
                    if let Some(&j) = l.overlay.get(&s.name) {
                        l.secs[j].units = l.secs[j].units.max(units);
                        l.secs[j].size = l.secs[j].size.max(s.size);
                        continue;
                    }
                    l.overlay.insert(s.name.clone(), l.secs.len());
                }
                let words = if mem == Mem::Rom {
                    s.data
                        .chunks(2)
                        .map(|c| u16::from_le_bytes([c[0], *c.get(1).unwrap_or(&0)]))
                        .collect()
                } else {
                    Vec::new()
                };
                if kind == "idata" {
                    idata.push(l.secs.len());
                }
                l.secs.push(Sec {
                    obj: Some(o),
                    idx: k,
                    name: s.name.clone(),
                    mem,
                    kind,
                    units,
                    size: s.size,
                    abs: (s.flags & STYP_ABS != 0).then_some(s.addr),
                    addr: None,
                    words,
                });
            }
        }
        for &i in &idata {
            let (o, k) = (l.secs[i].obj.expect("object section"), l.secs[i].idx);
            let data = &objs[o].sections[k].data;
            let copy = Sec::linker_rom(
                format!("{}_i", l.secs[i].name),
                data.iter().map(|&b| retlw(b.into())).collect(),
                data.len() as u32,
            );
            l.rom_of.push((i, l.secs.len()));
            l.secs.push(copy);
        }
        if !idata.is_empty() {
            let n = 2 + 6 * idata.len() as u32;
            l.secs.push(Sec::linker_rom(".cinit".into(), Vec::new(), n));
            l.cinit = Some(l.secs.len() - 1);
        }
        l
    }

    /// Place every section (absolute ones first, then by decreasing size),
    /// then fill `.cinit` with the placed addresses.
    pub(super) fn place(&mut self, script: &Script, files: &[&str]) -> Result<(), LinkError> {
        let regions = &script.regions;
        let mut free: Vec<Free> = regions
            .iter()
            .enumerate()
            .map(|(i, r)| Free {
                region: i,
                gaps: vec![(r.start, r.end)],
            })
            .collect();
        for s in self.secs.iter_mut() {
            let Some(a) = s.abs else { continue };
            let mems: &[RegionKind] = match s.mem {
                Mem::Rom => &[RegionKind::Code],
                _ => &[RegionKind::Data, RegionKind::Shared],
            };
            if !reserve(&mut free, regions, mems, a, s.units) {
                return Err(LinkError(format!(
                    "{} at 0x{a:X} ({} {}) is outside the script's memory or overlaps another section",
                    s.describe(files),
                    s.units,
                    s.mem.units_name()
                )));
            }
            s.addr = Some(a);
        }
        let mut order: Vec<usize> = (0..self.secs.len())
            .filter(|&i| self.secs[i].abs.is_none())
            .collect();
        order.sort_by_key(|&i| std::cmp::Reverse(self.secs[i].units));
        let assigned: HashMap<&str, &str> = script
            .sections
            .iter()
            .map(|(s, r)| (s.as_str(), r.as_str()))
            .collect();
        for i in order {
            let s = &self.secs[i];
            if s.units == 0 {
                self.secs[i].addr = Some(0);
                continue;
            }
            let mem = s.mem.region();
            let only = assigned.get(s.name.as_str()).copied();
            let a = take(&mut free, regions, s.units, only, mem).ok_or_else(|| {
                LinkError(format!(
                    "{} ({} {}) does not fit in any free {} region{}",
                    s.describe(files),
                    s.units,
                    s.mem.units_name(),
                    match mem {
                        RegionKind::Code => "CODEPAGE",
                        RegionKind::Data => "DATABANK",
                        RegionKind::Shared => "SHAREBANK",
                    },
                    only.map(|r| format!(" (SECTION assigns it to \"{r}\")"))
                        .unwrap_or_default()
                ))
            })?;
            self.secs[i].addr = Some(a);
        }
        self.fill_cinit();
        Ok(())
    }

    /// `.cinit`: the entry count, then per idata section its ROM copy's
    /// address, its RAM address and its size, each as two `retlw`.
    fn fill_cinit(&mut self) {
        let Some(c) = self.cinit else { return };
        let n = self.rom_of.len() as u32;
        let mut w = vec![retlw(n), retlw(n >> 8)];
        for &(ram, rom) in &self.rom_of {
            let (ra, ro, size) = (
                self.secs[ram].addr.unwrap_or(0),
                self.secs[rom].addr.unwrap_or(0),
                self.secs[ram].size,
            );
            for v in [ro, ra, size] {
                w.push(retlw(v));
                w.push(retlw(v >> 8));
            }
        }
        self.secs[c].words = w;
    }
}

/// The free gaps (inclusive address ranges) of one script region.
struct Free {
    region: usize,
    gaps: Vec<(u32, u32)>,
}

/// Take `units` from the smallest free gap that holds them among the
/// regions of `mem` (only the region `only`, when a `SECTION` line names
/// one; otherwise the unprotected ones), the lowest address on ties.
fn take(
    free: &mut [Free],
    regions: &[script::Region],
    units: u32,
    only: Option<&str>,
    mem: RegionKind,
) -> Option<u32> {
    let mut best: Option<(u32, u32, usize, usize)> = None; // (gap size, start, free idx, gap idx)
    for (fi, f) in free.iter().enumerate() {
        let r = &regions[f.region];
        if r.kind != mem {
            continue;
        }
        match only {
            Some(n) if r.name != n => continue,
            None if r.protected => continue,
            _ => {}
        }
        for (gi, &(s, e)) in f.gaps.iter().enumerate() {
            let len = e - s + 1;
            if len >= units {
                let better = match best {
                    None => true,
                    Some((bl, bs, _, _)) => len < bl || (len == bl && s < bs),
                };
                if better {
                    best = Some((len, s, fi, gi));
                }
            }
        }
    }
    let (_, s, fi, gi) = best?;
    let (gs, ge) = free[fi].gaps[gi];
    if s + units > ge {
        free[fi].gaps.remove(gi);
    } else {
        free[fi].gaps[gi] = (gs + units, ge);
    }
    Some(s)
}

/// Reserve [a, a+n) in every region's gaps; false when some address is in
/// no region of that memory.
fn reserve(
    free: &mut [Free],
    regions: &[script::Region],
    mems: &[RegionKind],
    a: u32,
    n: u32,
) -> bool {
    if n == 0 {
        return true;
    }
    let Some(end) = a.checked_add(n - 1) else {
        return false;
    };
    let mut covered = 0u32;
    for f in free.iter_mut() {
        let r = &regions[f.region];
        if !mems.contains(&r.kind) {
            continue;
        }
        let (lo, hi) = (a.max(r.start), end.min(r.end));
        if lo > hi {
            continue;
        }
        covered += hi - lo + 1;
        let mut out = Vec::new();
        for &(s, e) in &f.gaps {
            if e < lo || s > hi {
                out.push((s, e));
            } else {
                if s < lo {
                    out.push((s, lo - 1));
                }
                if e > hi {
                    out.push((hi + 1, e));
                }
            }
        }
        f.gaps = out;
    }
    covered >= n
}
