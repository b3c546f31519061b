//! `picsim link`: links gputils-format COFF objects (from `picsim asm -c` or
//! `gpasm -c`) with a gputils/MPLINK linker script into an [`Image`].
//!
//! Placement follows what gplink 1.4 does (observed from its map files):
//! absolute sections first, at their addresses; then, per memory (program,
//! banked RAM, shared RAM), the relocatable sections by decreasing size
//! (ties in input order), each into the *smallest* free gap that holds it
//! among the unprotected regions of that memory (or the region a `SECTION`
//! line names), the lowest address on ties. `udata_ovr` sections of one
//! name share one block sized by the largest. Each `idata` section gets a
//! ROM copy `NAME_i` (one `retlw` per byte) and the table `.cinit`
//! (`_cinit`): entry count, then per section ROM address, RAM address and
//! size, each as two `retlw` (low, high).
//!
//! Relocations: CALL/GOTO take the low 11 bits of the target, F the low 7,
//! LOW/HIGH/UPPER the bytes, ALL the 14-bit value, BANKSEL/PAGESEL_BITS
//! and IBANKSEL become `bcf`/`bsf` of STATUS RP0/RP1, PCLATH 3/4 and
//! STATUS IRP.

mod relocate;
mod resolve;
pub mod script;
mod sections;

use picsim_emulator::image::{Image, SymbolKind};

use crate::asm::coff::{read_object, Object};
use script::Script;

/// One input object.
#[derive(Clone, Debug)]
pub struct Input {
    /// File name, for messages.
    pub name: String,
    /// The bytes.
    pub bytes: Vec<u8>,
}

/// A link failure: one line naming the file and place.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct LinkError(pub String);

/// Where one section went.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Placed {
    /// Section name.
    pub name: String,
    /// Object file (empty for sections the linker made).
    pub file: String,
    /// `code`, `romdata`, `idata`, `udata`.
    pub kind: &'static str,
    /// Address (word address in program memory, byte address in RAM).
    pub addr: u32,
    /// Size in bytes as the object counts it.
    pub size: u32,
    /// In program memory.
    pub rom: bool,
}

/// The result of a link.
#[derive(Clone, Debug)]
pub struct Linked {
    /// Program, configuration, EEPROM, symbols, source lines.
    pub image: Image,
    /// Every section's placement.
    pub placed: Vec<Placed>,
}

/// Link `inputs` with `script`: read the objects, resolve the globals,
/// collect and place the sections, then relocate them into the image and
/// gather its symbols and source lines.
pub fn link(inputs: &[Input], script: &Script) -> Result<Linked, LinkError> {
    let objs = inputs
        .iter()
        .map(|i| read_object(&i.bytes).map_err(|e| LinkError(format!("{}: {e}", i.name))))
        .collect::<Result<Vec<Object>, _>>()?;
    let files: Vec<&str> = inputs.iter().map(|i| i.name.as_str()).collect();
    let globals = resolve::globals(&objs, &files)?;
    let mut layout = sections::Layout::collect(&objs);
    layout.place(script, &files)?;
    let symbols = resolve::Symbols::new(&objs, &files, globals, &layout);
    let mut image = Image::default();
    for s in &layout.secs {
        relocate::section_into(&mut image, s, &objs, &symbols)?;
    }
    relocate::symbols_and_lines(&mut image, &objs, &symbols)?;
    let placed = layout
        .secs
        .iter()
        .map(|s| Placed {
            name: s.name.clone(),
            file: s.obj.map(|o| files[o].to_string()).unwrap_or_default(),
            kind: s.kind,
            addr: s.addr.unwrap_or(0),
            size: s.size,
            rom: s.mem == sections::Mem::Rom,
        })
        .collect();
    Ok(Linked { image, placed })
}

/// The map file: every section's placement, then the symbols by address.
pub fn map(l: &Linked) -> String {
    let mut s = String::from("picsim link map\n\nSection                  Type     Address   Location  Size(Bytes)  File\n");
    let mut placed = l.placed.clone();
    placed.sort_by_key(|p| (!p.rom, p.addr));
    for p in &placed {
        s.push_str(&format!(
            "{:<24} {:<8} 0x{:06x}  {:<8}  0x{:06x}     {}\n",
            p.name,
            p.kind,
            p.addr,
            if p.rom { "program" } else { "data" },
            p.size,
            p.file
        ));
    }
    s.push_str("\nSymbol                   Address   Location\n");
    for sym in &l.image.symbols {
        s.push_str(&format!(
            "{:<24} 0x{:06x}  {}\n",
            sym.name,
            sym.value,
            if sym.kind == SymbolKind::Code {
                "program"
            } else {
                "data"
            }
        ));
    }
    s
}
