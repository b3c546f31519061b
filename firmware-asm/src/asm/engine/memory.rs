//! Where assembled words go: program memory, the ID locations and the
//! configuration word, the EEPROM region (addressed in HEX bytes, as gpasm
//! does), BADROM addresses (Warning 220); overwrites (Error 118); and the
//! [`Image`] built from them at the end of pass 2.

use picsim_emulator::image::{Image, SourceLine, Symbol, SymbolKind};
use picsim_emulator::isa::{encode, Insn};

use super::{Asm, Sym, SymClass, E, MEM_WORDS};
use crate::asm::Severity;

/// Highest word address + 1 that code may be placed at (gpasm: Error 117,
/// "Address wrapped around 0").
const ADDR_LIMIT: u32 = 0x1_0000;

/// HEX byte address of the EEPROM region (word 0x2100).
const EE_BYTE: u32 = 0x4200;

impl Asm<'_> {
    pub(super) fn put_word(&mut self, word: u16, col: usize) -> Result<(), E> {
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
    pub(super) fn here(&self) -> i64 {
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

    pub(super) fn put_insn(&mut self, insn: Insn, col: usize) -> Result<(), E> {
        self.put_word(encode(insn), col)
    }

    /// Pass 2's image: memory, EEPROM, symbols (sorted by name, labels
    /// below 0x2000 as code) and line records; and the BADROM words.
    pub(super) fn image(&mut self) -> (Image, Vec<(u32, u16)>) {
        let (mut image, badrom) = self.memory_image();
        self.add_symbols(&mut image);
        self.add_lines(&mut image);
        (image, badrom)
    }

    /// The words of program memory, IDs, configuration and EEPROM (EEPROM
    /// words sorted by HEX byte), and the BADROM words.
    fn memory_image(&mut self) -> (Image, Vec<(u32, u16)>) {
        let mut image = Image::default();
        let mut badrom = Vec::new();
        for (addr, w) in self.mem.iter().enumerate() {
            let Some(w) = *w else { continue };
            match addr {
                0..=0x1FFF => image.program[addr] = Some(w),
                0x2000..=0x2003 => image.idlocs[addr - 0x2000] = Some(w),
                0x2007 => image.config = Some(w),
                0x2100..=0x21FF => {}
                _ => badrom.push((addr as u32, w)),
            }
        }
        badrom.extend(self.far.iter().map(|(&k, &v)| (k, v)));
        // EEPROM byte n is the HEX byte 0x4200 + 2n (the low byte of word
        // 0x2100 + n); the odd bytes, high bytes to a programmer, are only in
        // the HEX.
        self.ee_words.sort_by_key(|w| w.0);
        for &(byte, w) in &self.ee_words {
            for (b, v) in [(byte, w as u8), (byte + 1, (w >> 8) as u8)] {
                let n = ((b - EE_BYTE) / 2) as usize;
                if b % 2 == 0 && n < image.eeprom.len() {
                    image.eeprom[n] = Some(v);
                }
            }
        }
        (image, badrom)
    }

    /// The symbols, by name.
    fn add_symbols(&self, image: &mut Image) {
        let mut names: Vec<(&String, &Sym)> = self.syms.iter().collect();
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
    }

    /// The line records (word address, file, line).
    fn add_lines(&self, image: &mut Image) {
        for (addr, file, lineno) in &self.line_table {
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
    }
}
