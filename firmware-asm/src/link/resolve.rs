//! Symbol resolution: the global symbols of all objects, and the address
//! of any symbol once the sections are placed.

use std::collections::HashMap;

use super::sections::{Layout, STYP_OVERLAY};
use super::LinkError;
use crate::asm::coff::Object;

/// COFF storage class of an external (global or extern) symbol.
pub(super) const C_EXT: u8 = 2;

/// Global name → (object, symbol index) of its definition.
pub(super) type Globals = HashMap<String, (usize, u32)>;

/// The globals of all objects. A name defined global twice, or declared
/// extern and defined nowhere (`_cinit` aside, which the linker makes), is
/// an error naming the object.
pub(super) fn globals(objs: &[Object], files: &[&str]) -> Result<Globals, LinkError> {
    let mut globals = Globals::new();
    for (o, obj) in objs.iter().enumerate() {
        for s in obj
            .symbols
            .iter()
            .filter(|s| s.class == C_EXT && s.section > 0)
        {
            if let Some((p, _)) = globals.get(&s.name) {
                return Err(LinkError(format!(
                    "{}: duplicate global symbol \"{}\" (also defined in {})",
                    files[o],
                    s.name.escape_debug(),
                    files[*p]
                )));
            }
            globals.insert(s.name.clone(), (o, s.index));
        }
    }
    for (o, obj) in objs.iter().enumerate() {
        let undefined = obj.symbols.iter().find(|s| {
            s.class == C_EXT
                && s.section == 0
                && !globals.contains_key(&s.name)
                && s.name != "_cinit"
        });
        if let Some(s) = undefined {
            return Err(LinkError(format!(
                "{}: undefined symbol \"{}\" (declared extern, defined global in no object)",
                files[o],
                s.name.escape_debug()
            )));
        }
    }
    Ok(globals)
}

/// Symbol addresses after placement.
#[derive(Debug)]
pub(super) struct Symbols<'a> {
    objs: &'a [Object],
    pub files: &'a [&'a str],
    globals: Globals,
    /// (object, section index) → (placed base, absolute).
    pub base: HashMap<(usize, usize), (u32, bool)>,
    /// Where `.cinit` went, when there is one.
    pub cinit: Option<u32>,
}

impl<'a> Symbols<'a> {
    /// The section bases of `layout`; the members of a `udata_ovr` block
    /// share its base.
    pub(super) fn new(
        objs: &'a [Object],
        files: &'a [&'a str],
        globals: Globals,
        layout: &Layout,
    ) -> Symbols<'a> {
        let mut base = HashMap::new();
        for s in &layout.secs {
            if let Some(o) = s.obj {
                base.insert((o, s.idx), (s.addr.unwrap_or(0), s.abs.is_some()));
            }
        }
        for (o, obj) in objs.iter().enumerate() {
            for (k, s) in obj.sections.iter().enumerate() {
                if s.flags & STYP_OVERLAY != 0 && !base.contains_key(&(o, k)) {
                    if let Some(&j) = layout.overlay.get(&s.name) {
                        base.insert((o, k), (layout.secs[j].addr.unwrap_or(0), false));
                    }
                }
            }
        }
        let cinit = layout.cinit.and_then(|c| layout.secs[c].addr);
        Symbols {
            objs,
            files,
            globals,
            base,
            cinit,
        }
    }

    /// The address of symbol `idx` of object `o`: its section's base plus
    /// its value (the value alone in an absolute section), an extern
    /// through its global definition, `_cinit` the table's address.
    pub(super) fn addr_of(&self, o: usize, idx: u32) -> Result<u32, LinkError> {
        let s = self.objs[o].symbol(idx).ok_or_else(|| {
            LinkError(format!(
                "{}: relocation names symbol {idx}, which is not a symbol entry",
                self.files[o]
            ))
        })?;
        if s.section > 0 {
            return self.in_section(o, s.section, &s.name, s.value);
        }
        if s.section == 0 {
            if let Some(&(go, gi)) = self.globals.get(&s.name) {
                let g = self.objs[go].symbol(gi).expect("global index");
                return self.in_section(go, g.section, &g.name, g.value);
            }
            if s.name == "_cinit" {
                if let Some(a) = self.cinit {
                    return Ok(a);
                }
            }
            return Err(LinkError(format!(
                "{}: undefined symbol \"{}\"",
                self.files[o],
                s.name.escape_debug()
            )));
        }
        Ok(s.value)
    }

    /// `value` in section `sec` (1-based) of object `o`.
    fn in_section(&self, o: usize, sec: i16, name: &str, value: u32) -> Result<u32, LinkError> {
        let (b, abs) = self
            .base
            .get(&(o, sec as usize - 1))
            .copied()
            .ok_or_else(|| {
                LinkError(format!(
                    "{}: symbol \"{}\" is in section {sec}, which holds neither code nor data",
                    self.files[o],
                    name.escape_debug()
                ))
            })?;
        Ok(if abs { value } else { b.wrapping_add(value) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::asm::coff::ObjSymbol;

    /// A symbol name is bytes of the object: a control character in it is
    /// escaped, so the error stays one line (found by the COFF fuzz
    /// property).
    #[test]
    fn undefined_symbol_with_a_newline_is_one_line() {
        let obj = Object {
            symbols: vec![ObjSymbol {
                name: "\nub1".into(),
                class: C_EXT,
                section: 0,
                ..ObjSymbol::default()
            }],
            ..Object::default()
        };
        let e = globals(&[obj], &["m.o"]).unwrap_err();
        assert_eq!(
            e.0,
            "m.o: undefined symbol \"\\nub1\" (declared extern, defined global in no object)"
        );
    }
}
