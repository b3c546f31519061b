//! A firmware image as the chip's programmer sees it: program memory, the ID
//! locations, the configuration word, data EEPROM, and (when the file had
//! them) symbols.
//!
//! Byte addresses in files follow gpasm's convention: byte address = 2 ×
//! word address, little-endian words; ID locations at words 0x2000-0x2003,
//! the configuration word at 0x2007, data EEPROM bytes at 0x2100-0x21FF (one
//! byte per word: the low byte; loaders ignore the high byte).

/// Words of program memory on the PIC16F877A (4 pages of 2K).
pub const PROGRAM_WORDS: usize = 8192;
/// Bytes of data EEPROM.
pub const EEPROM_BYTES: usize = 256;
/// Word address of the configuration word.
pub const CONFIG_ADDR: u32 = 0x2007;
/// Word address of the first ID location.
pub const IDLOC_ADDR: u32 = 0x2000;
/// Word address of the first data EEPROM byte.
pub const EEPROM_ADDR: u32 = 0x2100;

/// What a symbol names.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SymbolKind {
    /// A label in program memory (value = word address).
    Code,
    /// A data-memory address or any other constant (value as defined).
    Data,
}

/// A named value from the image's symbol table.
#[derive(Clone, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct Symbol {
    /// The name as written in the source.
    pub name: String,
    /// Word address for [`SymbolKind::Code`], the value otherwise.
    pub value: u32,
    /// What it names.
    pub kind: SymbolKind,
}

/// The source line that emitted one program word (debug line information:
/// written by `picsim asm` into the ELF's `.picsim.lines` section, read from
/// the ELF or from a gpasm `.cod` file).
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct SourceLine {
    /// Word address in program memory (0..0x2000).
    pub addr: u32,
    /// Index into [`Image::files`].
    pub file: u32,
    /// 1-based line number in that file.
    pub line: u32,
}

/// A complete image. Unprogrammed locations are `None`; the chip reads an
/// unprogrammed program word as 0x3FFF (erased flash), which executes as
/// `addlw 0xff`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Image {
    /// Program memory, [`PROGRAM_WORDS`] entries of 14-bit words.
    pub program: Vec<Option<u16>>,
    /// ID locations 0x2000-0x2003.
    pub idlocs: [Option<u16>; 4],
    /// The configuration word at 0x2007.
    pub config: Option<u16>,
    /// Data EEPROM initial contents, [`EEPROM_BYTES`] entries.
    pub eeprom: Vec<Option<u8>>,
    /// Symbols, sorted by (kind, value, name) so any output built from them is
    /// deterministic.
    pub symbols: Vec<Symbol>,
    /// Source files named by [`Image::lines`], as the assembler saw them.
    pub files: Vec<String>,
    /// Line information, sorted by address, at most one entry per word
    /// (empty when the file had none: HEX, or an ELF without the section).
    pub lines: Vec<SourceLine>,
}

impl Default for Image {
    fn default() -> Self {
        Image {
            program: vec![None; PROGRAM_WORDS],
            idlocs: [None; 4],
            config: None,
            eeprom: vec![None; EEPROM_BYTES],
            symbols: Vec::new(),
            files: Vec::new(),
            lines: Vec::new(),
        }
    }
}

/// FNV-1a, 64 bits: the stable, dependency-free content hash of
/// fingerprints and trace headers.
pub fn fnv64(bytes: &[u8]) -> u64 {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for &b in bytes {
        h ^= b as u64;
        h = h.wrapping_mul(0x0000_0100_0000_01b3);
    }
    h
}

impl Image {
    /// The firmware's fingerprint: [`fnv64`] of everything the chip loads
    /// from the image — program words, ID locations, configuration word,
    /// EEPROM, in that order, each location as `0` when unprogrammed or
    /// `1, high byte, low byte` — so it does not depend on the file format
    /// (HEX, COD, ELF) nor on symbols and lines. Event-trace headers, sweep
    /// JSON and debugger state files all carry this one value.
    pub fn fingerprint(&self) -> u64 {
        let mut bytes = Vec::with_capacity(self.program.len() * 3 + 64);
        let mut put = |w: Option<u16>| match w {
            Some(v) => bytes.extend_from_slice(&[1, (v >> 8) as u8, v as u8]),
            None => bytes.push(0),
        };
        self.program.iter().for_each(|&w| put(w));
        self.idlocs.iter().for_each(|&w| put(w));
        put(self.config);
        self.eeprom.iter().for_each(|&b| put(b.map(u16::from)));
        fnv64(&bytes)
    }

    /// The program word at `addr` as the chip reads it (0x3FFF when erased).
    pub fn word(&self, addr: usize) -> u16 {
        self.program.get(addr).copied().flatten().unwrap_or(0x3FFF)
    }

    /// The configuration word as the chip reads it (0x3FFF when erased).
    pub fn config_word(&self) -> u16 {
        self.config.unwrap_or(0x3FFF)
    }

    /// Number of programmed program words.
    pub fn words_used(&self) -> usize {
        self.program.iter().filter(|w| w.is_some()).count()
    }

    /// The code label at a word address, if any (the first by name).
    pub fn code_label(&self, addr: u32) -> Option<&str> {
        self.symbols
            .iter()
            .find(|s| s.kind == SymbolKind::Code && s.value == addr)
            .map(|s| s.name.as_str())
    }

    /// Look a symbol up by name (exact match).
    pub fn symbol(&self, name: &str) -> Option<&Symbol> {
        self.symbols.iter().find(|s| s.name == name)
    }

    /// Sort the symbol table into its canonical order.
    pub fn sort_symbols(&mut self) {
        self.symbols
            .sort_by(|a, b| (a.kind, a.value, &a.name).cmp(&(b.kind, b.value, &b.name)));
    }

    /// The source file and line of the program word at `addr`, if known.
    pub fn source_of(&self, addr: u32) -> Option<(&str, u32)> {
        let i = self.lines.binary_search_by_key(&addr, |l| l.addr).ok()?;
        let l = self.lines[i];
        Some((self.files.get(l.file as usize)?.as_str(), l.line))
    }

    /// The word addresses emitted by `file:line`, ascending. `file` matches a
    /// recorded name exactly or by its last path component(s): `blink.asm`
    /// matches `src/blink.asm`.
    pub fn addrs_of_line(&self, file: &str, line: u32) -> Vec<u32> {
        let matches = |f: &str| {
            f == file || f.ends_with(&format!("/{file}")) || f.ends_with(&format!("\\{file}"))
        };
        self.lines
            .iter()
            .filter(|l| {
                l.line == line && self.files.get(l.file as usize).is_some_and(|f| matches(f))
            })
            .map(|l| l.addr)
            .collect()
    }

    /// Put the line table into its canonical order (by address, one entry
    /// per word: the first recorded wins) and drop entries naming no file.
    pub fn sort_lines(&mut self) {
        let files = self.files.len() as u32;
        self.lines
            .retain(|l| l.file < files && l.addr < PROGRAM_WORDS as u32);
        self.lines.sort_by_key(|l| l.addr);
        self.lines.dedup_by_key(|l| l.addr);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn with_lines() -> Image {
        let mut img = Image {
            files: vec!["src/blink.asm".into(), "inc/macros.inc".into()],
            lines: vec![
                SourceLine {
                    addr: 5,
                    file: 0,
                    line: 12,
                },
                SourceLine {
                    addr: 1,
                    file: 1,
                    line: 3,
                },
                SourceLine {
                    addr: 5,
                    file: 1,
                    line: 9,
                },
                SourceLine {
                    addr: 6,
                    file: 0,
                    line: 12,
                },
                SourceLine {
                    addr: 7,
                    file: 4,
                    line: 1,
                },
            ],
            ..Image::default()
        };
        img.sort_lines();
        img
    }

    #[test]
    fn fingerprint_covers_what_the_chip_loads_and_nothing_else() {
        let a = Image::default();
        // The empty image: 8192 + 4 + 1 + 256 unprogrammed locations.
        assert_eq!(a.fingerprint(), fnv64(&[0; 8192 + 4 + 1 + 256]));
        let mut b = Image::default();
        b.program[0] = Some(0x2805);
        assert_ne!(b.fingerprint(), a.fingerprint());
        let mut c = b.clone();
        c.symbols.push(Symbol {
            name: "x".into(),
            value: 0,
            kind: SymbolKind::Code,
        });
        assert_eq!(c.fingerprint(), b.fingerprint(), "symbols are not loaded");
        let mut d = Image::default();
        d.eeprom[0] = Some(0);
        assert_ne!(d.fingerprint(), a.fingerprint(), "0x00 differs from erased");
        // FNV-1a's published test value.
        assert_eq!(fnv64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }

    #[test]
    fn source_of_finds_the_word_s_line() {
        let img = with_lines();
        assert_eq!(
            img.lines.len(),
            3,
            "duplicate word and unknown file dropped"
        );
        assert_eq!(img.source_of(1), Some(("inc/macros.inc", 3)));
        assert_eq!(img.source_of(5), Some(("src/blink.asm", 12)));
        assert_eq!(img.source_of(2), None);
    }

    #[test]
    fn addrs_of_line_matches_by_path_suffix() {
        let img = with_lines();
        assert_eq!(img.addrs_of_line("blink.asm", 12), vec![5, 6]);
        assert_eq!(img.addrs_of_line("src/blink.asm", 12), vec![5, 6]);
        assert_eq!(img.addrs_of_line("link.asm", 12), Vec::<u32>::new());
        assert_eq!(img.addrs_of_line("blink.asm", 13), Vec::<u32>::new());
    }
}
