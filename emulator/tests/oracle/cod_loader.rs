//! The COD loader on a gpasm-written file (tests/data/fixture.cod, from
//! fixture.asm; gpasm 1.4.0): the image, symbols and source lines it holds,
//! recognition by content, one error per malformed field naming the byte
//! offset, truncated names resolved against the real files, and no panic on
//! random bytes or random corruptions.

use std::path::{Path, PathBuf};

use picsim_emulator::cod::{resolve_truncated_names, MAX_NAME};
use picsim_emulator::image::{Image, SourceLine, SymbolKind};
use picsim_emulator::loader::{load_bytes, load_file, load_hex, LoadError};
use proptest::prelude::*;

const COD: &[u8] = include_bytes!("../data/fixture.cod");
const HEX: &str = include_str!("../data/fixture.hex");

/// Byte offsets in fixture.cod: its file name, line, map and symbol blocks.
const FILES: usize = 5 * 512;
const LINES: usize = 6 * 512;
const MAP: usize = 7 * 512;
const SYMS: usize = 8 * 512;

fn fixture() -> Image {
    load_bytes("fixture.cod", COD).unwrap()
}

#[test]
fn words_config_idlocs_and_eeprom_are_gpasm_s_hex() {
    let img = fixture();
    let hex = load_hex("fixture.hex", HEX).unwrap();
    assert_eq!(img.program, hex.program);
    assert_eq!(img.words_used(), 15);
    assert_eq!(img.program[0x900], Some(0x01A0));
    assert_eq!(img.config, Some(0x3F72));
    assert_eq!(img.idlocs, [Some(1), Some(2), Some(3), Some(4)]);
    assert_eq!(img.eeprom[..4], [Some(1), Some(2), Some(3), None]);
    assert_eq!(img.eeprom, hex.eeprom);
}

#[test]
fn long_symbols_labels_are_code_the_rest_data() {
    let img = fixture();
    let sym = |n: &str| {
        let s = img.symbol(n).unwrap_or_else(|| panic!("no {n}"));
        (s.value, s.kind)
    };
    assert_eq!(sym("start"), (0, SymbolKind::Code));
    assert_eq!(sym("loop"), (0xA, SymbolKind::Code));
    assert_eq!(sym("far"), (0x900, SymbolKind::Code));
    // A label in the EEPROM space is data, as picsim asm classifies it.
    assert_eq!(sym("ee_tab"), (0x2100, SymbolKind::Data));
    // cblock names (type 2) and equates (type 47).
    assert_eq!(sym("cnt"), (0x20, SymbolKind::Data));
    assert_eq!(sym("tmp"), (0x21, SymbolKind::Data));
    assert_eq!(sym("STATUS"), (3, SymbolKind::Data));
    assert_eq!(sym("__EEPROM_START"), (0x2100, SymbolKind::Data));
    assert_eq!(img.symbols.len(), 16);
    assert_eq!(img.code_label(0x900), Some("far"));
}

#[test]
fn lines_cover_every_word_a_line_emitted() {
    let img = fixture();
    assert_eq!(img.files, vec!["fixture.asm".to_string()]);
    // (first word, last word, line): lgoto (3 words), dw (3), dt (2), the
    // macro body lines 11/12, then one word a line.
    let want = [
        (0, 2, 15),
        (3, 5, 16),
        (6, 7, 17),
        (8, 8, 11),
        (9, 9, 12),
        (0xA, 0xA, 19),
        (0xB, 0xB, 20),
        (0xC, 0xC, 21),
        (0x900, 0x900, 23),
        (0x901, 0x901, 24),
    ];
    let mut expect = Vec::new();
    for (a, b, line) in want {
        for addr in a..=b {
            expect.push(SourceLine {
                addr,
                file: 0,
                line,
            });
        }
    }
    assert_eq!(img.lines, expect);
    assert_eq!(img.source_of(1), Some(("fixture.asm", 15)));
    assert_eq!(img.addrs_of_line("fixture.asm", 20), vec![0xB]);
}

#[test]
fn recognised_by_content_under_any_name() {
    let img = load_bytes("firmware.bin", COD).unwrap();
    assert_eq!(img, fixture());
    // A HEX file named .cod is read as COD and refused as such.
    let e = load_bytes("x.cod", HEX.as_bytes()).unwrap_err();
    assert!(matches!(e, LoadError::Cod { offset: 0, .. }), "{e}");
}

fn corrupt(at: usize, bytes: &[u8]) -> String {
    let mut d = COD.to_vec();
    d[at..at + bytes.len()].copy_from_slice(bytes);
    load_bytes("f.cod", &d).unwrap_err().to_string()
}

#[test]
fn malformed_fields_are_named_by_offset() {
    let e = load_bytes("f.cod", &COD[..511]).unwrap_err().to_string();
    assert_eq!(
        e,
        "f.cod: offset 0x0: truncated COD file: 511 bytes, less than its 512-byte directory block"
    );
    let e = load_bytes("f.cod", &COD[..1000]).unwrap_err().to_string();
    assert_eq!(
        e,
        "f.cod: offset 0x200: truncated COD file: 1000 bytes is not a whole number of 512-byte blocks"
    );
    assert_eq!(
        corrupt(0x12, &[40, 0]),
        "f.cod: offset 0x12: code block for bytes 0x1200-0x13ff is block 40, the file has 9 blocks"
    );
    assert_eq!(
        corrupt(0x1CE, &[8, 0, 7, 0]),
        "f.cod: offset 0x1ce: the long symbol table ends at block 7, before its first block 8"
    );
    assert_eq!(
        corrupt(0x1B4, &[9, 0]),
        "f.cod: offset 0x1b2: the line table runs to block 9, the file has 9 blocks"
    );
    assert_eq!(
        corrupt(0x1B9, &[1, 0]),
        "f.cod: offset 0x1b9: a second directory block (code above 64 KiB): the PIC16F87XA has none"
    );
    // Memory map: a reversed range, a range no code block holds, a word
    // outside the chip.
    assert_eq!(
        corrupt(MAP, &[0x10, 0, 0x08, 0]),
        "f.cod: offset 0xe00: memory map range 0x0010-0x0008 ends before it starts"
    );
    assert_eq!(
        corrupt(MAP, &[0, 0x02, 0x01, 0x02]),
        "f.cod: offset 0xe00: memory map names byte 0x0200, which no code block holds"
    );
    assert_eq!(
        corrupt(MAP, &[0x10, 0x40, 0x11, 0x40]),
        "f.cod: offset 0xe00: image byte 0x4010: data at byte address 0x4010 (word 0x2008) is \
         outside the PIC16F877A's program, ID, configuration and EEPROM spaces"
    );
    // A symbol running past its block; a line naming a file not in the table.
    // The fixture's 16 symbols end at byte 259 of their block: a 250-byte
    // name there does not fit.
    assert_eq!(
        corrupt(SYMS + 259, &[250]),
        "f.cod: offset 0x1103: symbol of 250 characters runs past the end of its block"
    );
    // Record 17 is the code line `start: lgoto far`.
    assert_eq!(
        corrupt(LINES + 6 * 17, &[3]),
        "f.cod: offset 0xc66: line record names file 3, the file name table has 1"
    );
    // An EEPROM word with a high byte (as gpasm writes `data 0x1201`
    // there): the low byte is EEPROM byte 0, the high byte is dropped.
    let mut d = COD.to_vec();
    d[4 * 512 + 1] = 0x12;
    let img = load_bytes("f.cod", &d).unwrap();
    assert_eq!(img.eeprom[0], Some(d[4 * 512]));
    // No file names: the line table then names a missing file.
    assert!(corrupt(FILES, &[0]).contains("the file name table has 0"));
}

#[test]
fn a_file_without_memory_map_programs_its_non_zero_words() {
    let mut d = COD.to_vec();
    d[0x1BB..0x1BF].fill(0);
    let img = load_bytes("f.cod", &d).unwrap();
    let hex = load_hex("fixture.hex", HEX).unwrap();
    // Every word of the fixture is non-zero, so nothing is lost.
    assert_eq!(img.program, hex.program);
    assert_eq!(img.config, hex.config);
}

/// A fresh directory, removed on drop.
struct Tmp(PathBuf);

impl Drop for Tmp {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

#[test]
fn truncated_names_resolve_to_the_one_file_that_fits() {
    let tmp = Tmp(std::env::temp_dir().join(format!("picsim-cod-names-{}", std::process::id())));
    let long_dir = tmp
        .0
        .join("a_directory_name_long_enough_to_push_the_path_past_the_limit");
    let sub = long_dir.join("src");
    std::fs::create_dir_all(&sub).unwrap();
    let main = sub.join("program.asm");
    let inc = tmp
        .0
        .join("a_rather_long_include_file_name_that_gets_cut_by_cod.inc");
    std::fs::write(&main, "").unwrap();
    std::fs::write(sub.join("program.cod"), COD).unwrap();
    std::fs::write(sub.join("program.hex"), "").unwrap();
    std::fs::write(sub.join("other.asm"), "").unwrap();
    std::fs::write(&inc, "").unwrap();
    let cut = |p: &Path| {
        let s = p.to_string_lossy().into_owned();
        assert!(s.len() > MAX_NAME, "{s} is short");
        s[..MAX_NAME].to_string()
    };
    let mut img = Image {
        files: vec![
            cut(&main),
            cut(&inc),
            "short.asm".into(),
            cut(&tmp
                .0
                .join("no_file_at_all_begins_with_this_rather_long_name.asm")),
        ],
        ..Image::default()
    };
    let before = img.files.clone();
    resolve_truncated_names(&mut img, &sub.join("program.cod"));
    // The main source: cut inside a directory name, so several files fit;
    // the one named like the COD file wins (program.cod's hex is skipped).
    assert_eq!(img.files[0], main.to_string_lossy());
    // The include: cut inside its own name, one file fits.
    assert_eq!(img.files[1], inc.to_string_lossy());
    // Short names and names nothing fits stay as recorded.
    assert_eq!(img.files[2], "short.asm");
    assert_eq!(img.files[3], before[3]);
}

proptest! {
    #![proptest_config(crate::proptest_config(3000))]

    #[test]
    fn random_bytes_never_panic(data in proptest::collection::vec(any::<u8>(), 0..2100)) {
        let _ = load_bytes("r.cod", &data);
        let mut blocks = data.clone();
        blocks.resize(data.len().div_ceil(512).max(1) * 512, 0);
        let _ = load_bytes("r.cod", &blocks);
    }

    #[test]
    fn corrupted_cod_never_panics(
        edits in proptest::collection::vec((0usize..4608, any::<u8>()), 1..12),
        cut in 0usize..10,
    ) {
        let mut d = COD.to_vec();
        for (at, v) in edits {
            d[at] = v;
        }
        if cut > 0 {
            d.truncate(cut * 512 - usize::from(cut % 2 == 0));
        }
        match load_bytes("c.cod", &d) {
            Ok(img) => prop_assert!(img.lines.iter().all(|l| (l.file as usize) < img.files.len())),
            Err(e) => prop_assert!(e.to_string().starts_with("c.cod: offset 0x"), "{}", e),
        }
    }

    /// Corruptions of the directory's table pointers, where a bad value
    /// sends the reader furthest.
    #[test]
    fn corrupted_directory_never_panics(at in 0x1A0usize..0x1D6, v in any::<u16>()) {
        let mut d = COD.to_vec();
        d[at..at + 2].copy_from_slice(&v.to_le_bytes());
        let _ = load_bytes("c.cod", &d);
    }
}

#[test]
fn load_file_reads_a_cod_file() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/fixture.cod");
    assert_eq!(load_file(&p).unwrap(), fixture());
}
