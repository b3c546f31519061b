//! The emulator's COD loader on COD files gpasm writes (the absolute corpus,
//! when gputils is installed; skipped with a note otherwise) and on
//! picsim's own `--cod` output: the program, ID, configuration and EEPROM
//! words are gpasm's HEX, the symbols are the ones `picsim asm` gives the
//! same source, and every program word's source line is the one gpasm's
//! listing shows for it.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{corpus, have};
use picsim_emulator::loader::{load_bytes, load_file};
use picsim_firmware_asm::asm::{assemble_file, AsmOptions, Image, SymbolKind};
use picsim_firmware_asm::cod::to_cod;

/// The absolute corpus and the accepted sources of the dialect corpus
/// (tests/corpus/gp).
fn gpasm_corpus() -> Vec<PathBuf> {
    let mut v = corpus();
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus/gp");
    let mut gp: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "asm"))
        .filter(|p| {
            std::fs::read_to_string(p.with_extension("gpasm"))
                .is_ok_and(|t| t.starts_with("accept"))
        })
        .collect();
    gp.sort();
    v.extend(gp);
    v
}

/// A fresh directory under the system temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> TempDir {
        let p = std::env::temp_dir().join(format!("picsim-codin-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&p);
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The corpus program without picsim's `.assert`/`.sim` lines (blanked, so
/// line numbers stay), with the corpus' include files, in `dir`.
fn stripped_copy(src: &Path, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(src).unwrap();
    let kept: String = text
        .lines()
        .map(|l| {
            let t = l.trim_start();
            if t.starts_with(".assert") || t.starts_with(".sim") {
                "\n".to_string()
            } else {
                format!("{l}\n")
            }
        })
        .collect();
    let out = dir.join(src.file_name().unwrap());
    std::fs::write(&out, kept).unwrap();
    for e in std::fs::read_dir(src.parent().unwrap()).unwrap() {
        let p = e.unwrap().path();
        if p.extension().is_some_and(|e| e == "inc") {
            std::fs::copy(&p, dir.join(p.file_name().unwrap())).unwrap();
        }
    }
    out
}

/// What gpasm's listing says about program words: word address → the
/// listing's line number (`None` for a macro expansion row, `M`).
fn listing_lines(lst: &str) -> BTreeMap<u32, Option<u32>> {
    let mut map = BTreeMap::new();
    let mut last: Option<(u32, Option<u32>)> = None;
    for row in lst.lines() {
        if row.starts_with("SYMBOL TABLE") {
            break;
        }
        let b = row.as_bytes();
        let hex4 = |s: &str| s.len() == 4 && s.bytes().all(|c| c.is_ascii_hexdigit());
        let words = |from: usize| -> Vec<&str> {
            row.get(from..row.len().min(22))
                .unwrap_or("")
                .split_whitespace()
                .take_while(|w| hex4(w))
                .collect()
        };
        if b.len() >= 27 && hex4(&row[..4]) && &row[4..7] == "   " {
            let loc = u32::from_str_radix(&row[..4], 16).unwrap();
            let field = row[22..27].trim();
            let line = field.parse::<u32>().ok();
            let ws = words(7);
            // gpasm 1.4.0's listing shows `res N` one word late (its COD
            // has the right address): those rows are left out.
            let text = row.get(28..).unwrap_or("").to_ascii_lowercase();
            let is_res = text.split_whitespace().take(2).any(|w| w == "res");
            if loc >= 0x2000 || ws.is_empty() || is_res {
                last = None;
                continue;
            }
            for k in 0..ws.len() as u32 {
                map.insert(loc + k, line);
            }
            last = Some((loc + ws.len() as u32, line));
        } else if row.starts_with("       ") && b.len() > 7 && b[7] != b' ' {
            // A continuation row: more words of the line above.
            if let Some((next, line)) = last {
                let ws = words(7);
                for k in 0..ws.len() as u32 {
                    map.insert(next + k, line);
                }
                last = Some((next + ws.len() as u32, line));
            }
        } else {
            last = None;
        }
    }
    map
}

/// Sources whose gpasm 1.4.0 COD lacks the line records of some code lines
/// (after `list w=1`... `list w=0`, the records of the lines before are
/// missing from the file).
const GPASM_LOSES_LINES: &[&str] = &["mi23_list_options_ok"];

/// The constants gpasm 1.4.0 defines for `-p p16f877a`.
const GPASM_PREDEFINED: &[&str] = &[
    "__16F877A",
    "__CODE_END",
    "__CODE_START",
    "__COMMON_RAM_END",
    "__COMMON_RAM_START",
    "__EEPROM_END",
    "__EEPROM_START",
    "__VECTOR_INT",
    "__VECTOR_RESET",
];

/// Whether `n` is the name `picsim asm` gives a macro `local` label in one
/// expansion: `_NAME_Ln`.
fn is_macro_local(n: &str) -> bool {
    n.starts_with('_')
        && n.rsplit_once("_L")
            .is_some_and(|(_, k)| !k.is_empty() && k.bytes().all(|b| b.is_ascii_digit()))
}

fn base(f: &str) -> &str {
    f.rsplit('/').next().unwrap_or(f)
}

#[test]
fn gpasm_cod_loads_with_its_hex_words_symbols_and_listing_lines() {
    if !have("gpasm") {
        eprintln!("note: gpasm not installed, skipping the gpasm COD loader check");
        return;
    }
    let tmp = TempDir::new();
    let (mut programs, mut rows, mut macro_rows, mut refused) = (0, 0, 0, 0);
    for f in gpasm_corpus() {
        let src = stripped_copy(&f, &tmp.0);
        let stem = src.file_stem().unwrap().to_string_lossy().into_owned();
        let out = Command::new("gpasm")
            .current_dir(&tmp.0)
            // INHX32 whatever `list f=` says (INHX8S would split the HEX).
            .args(["-p", "p16f877a", "-q", "-a", "inhx32"])
            .arg(src.file_name().unwrap())
            .output()
            .unwrap();
        assert!(out.status.success(), "gpasm failed on {stem}");
        let cod_path = tmp.0.join(format!("{stem}.cod"));
        let hex = match load_file(&tmp.0.join(format!("{stem}.hex"))) {
            Ok(h) => h,
            Err(e) => {
                // BADROM data (0x2004-0x2006, ...) the chip has no place for:
                // refused from the COD as from the HEX.
                let c = load_file(&cod_path).unwrap_err().to_string();
                let reason = |m: &str| m.split(": ").last().unwrap_or("").to_string();
                assert_eq!(reason(&c), reason(&e.to_string()), "{stem}");
                refused += 1;
                continue;
            }
        };
        let cod = load_file(&cod_path).unwrap_or_else(|e| panic!("{e}"));
        assert_eq!(cod.program, hex.program, "{stem}: program words");
        assert_eq!(cod.config, hex.config, "{stem}: config");
        assert_eq!(cod.idlocs, hex.idlocs, "{stem}: ID locations");
        if stem.starts_with("ee") {
            // After an odd EEPROM org gpasm's COD memory map rounds the
            // range out to whole words (0x4201-0x4206 is mapped as
            // 0x4200-0x4207), so the COD programs a 0 where the HEX has
            // no byte; every byte the HEX has is the same.
            for (k, (c, h)) in cod.eeprom.iter().zip(&hex.eeprom).enumerate() {
                assert!(
                    c == h || (h.is_none() && *c == Some(0)),
                    "{stem}: EEPROM byte {k}: COD {c:?}, HEX {h:?}"
                );
            }
        } else {
            assert_eq!(cod.eeprom, hex.eeprom, "{stem}: EEPROM");
        }

        // The symbols picsim's assembler gives the same source.
        let ours = assemble_file(&src, &AsmOptions::default()).unwrap().image;
        let table = |img: &Image| -> BTreeMap<String, (u32, SymbolKind)> {
            img.symbols
                .iter()
                .map(|s| (s.name.clone(), (s.value, s.kind)))
                .collect()
        };
        let (mut theirs, mut mine) = (table(&cod), table(&ours));
        // `picsim asm` also lists each expansion's macro `local` labels
        // (as `_NAME_Ln`); gpasm's COD and listing leave them out.
        mine.retain(|n, _| !is_macro_local(n));
        // `list st=off` leaves the symbol table out of gpasm's COD too.
        let text = std::fs::read_to_string(&src).unwrap().to_ascii_lowercase();
        if text.contains("st=off") {
            assert!(cod.symbols.is_empty(), "{stem}: st=off");
            mine.clear();
        }
        // gpasm's processor constants, in every gpasm COD; `picsim asm`
        // does not put them in its symbol table.
        for n in GPASM_PREDEFINED {
            theirs.remove(*n);
        }
        let only = |a: &BTreeMap<String, (u32, SymbolKind)>,
                    b: &BTreeMap<String, (u32, SymbolKind)>| {
            a.iter()
                .filter(|(n, v)| b.get(*n) != Some(v))
                .map(|(n, v)| format!("{n}={v:?}"))
                .collect::<Vec<_>>()
        };
        assert_eq!(
            (only(&theirs, &mine), only(&mine, &theirs)),
            (vec![], vec![]),
            "{stem}: symbols (gpasm's COD only, picsim asm only)"
        );

        // Each program word's line is the listing's.
        let lst = std::fs::read_to_string(tmp.0.join(format!("{stem}.lst"))).unwrap();
        let listed = listing_lines(&lst);
        let words: Vec<u32> = (0..0x2000)
            .filter(|&a| cod.program[a as usize].is_some())
            .collect();
        let shown: Vec<u32> = listed.keys().copied().collect();
        assert!(
            shown.iter().all(|a| words.contains(a)),
            "{stem}: the listing shows words the COD lacks"
        );
        assert!(
            shown.len() + 8 >= words.len(),
            "{stem}: listing rows missing"
        );
        for (&addr, &line) in &listed {
            let got = cod.source_of(addr);
            if got.is_none() && GPASM_LOSES_LINES.contains(&stem.as_str()) {
                continue;
            }
            assert!(got.is_some(), "{stem}: no line for {addr:#x}");
            match line {
                Some(n) => {
                    assert_eq!(got.unwrap().1, n, "{stem}: line of {addr:#x}");
                    rows += 1;
                }
                None => macro_rows += 1,
            }
        }
        // And the same as picsim's own line table (file by name, line).
        let lines = |img: &Image| -> Vec<(u32, String, u32)> {
            img.lines
                .iter()
                .map(|l| {
                    (
                        l.addr,
                        base(&img.files[l.file as usize]).to_string(),
                        l.line,
                    )
                })
                .collect()
        };
        // (Under `noexpand` gpasm's COD has no records for macro bodies:
        // their words are the call's line there, the body's in picsim's.)
        if !text.contains("noexpand") && !GPASM_LOSES_LINES.contains(&stem.as_str()) {
            assert_eq!(lines(&cod), lines(&ours), "{stem}: lines");
        }
        programs += 1;
    }
    assert!(programs >= 100, "{programs} programs");
    assert!(refused < 5, "{refused} refused");
    assert!(rows > 1000, "{rows} listing rows compared");
    assert!(macro_rows > 10, "{macro_rows} macro rows");
}

#[test]
fn picsim_cod_output_round_trips_through_the_loader() {
    for f in corpus() {
        let a = assemble_file(&f, &AsmOptions::default()).unwrap();
        let cod = to_cod(&a.image, "x.cod", "picsim");
        let back = load_bytes("x.cod", &cod).unwrap_or_else(|e| panic!("{}: {e}", f.display()));
        let mut want = a.image.clone();
        // A COD file name keeps its first 63 bytes.
        for n in &mut want.files {
            n.truncate(63);
        }
        assert_eq!(back, want, "{}", f.display());
        // Recognised by content as well.
        assert_eq!(load_bytes("fw.bin", &cod).unwrap(), back);
    }
}
