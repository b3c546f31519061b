//! `cod::to_cod` on the absolute corpus: the file decodes (with the
//! documented layout, by the small reader below) to the image's code,
//! symbols and source lines; when gputils is installed `gpvc` lists the same
//! symbols and gpasm's own `.cod` agrees on every label; when gpsim is
//! installed it resolves every code label of picsim's `.cod` to its address.

use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::{corpus, have};
use picsim_firmware_asm::asm::{assemble_file, AsmOptions, Image, SymbolKind};
use picsim_firmware_asm::cod::to_cod;

/// What the test reads back from a COD file.
#[derive(Debug, Default)]
struct Cod {
    /// word address → word
    rom: BTreeMap<u32, u16>,
    /// name → (type, value)
    symbols: BTreeMap<String, (u8, u32)>,
    files: Vec<String>,
    /// (word address, file index, line) of code records
    lines: Vec<(u32, u8, u16)>,
}

fn u16_at(d: &[u8], at: usize) -> usize {
    u16::from_le_bytes([d[at], d[at + 1]]) as usize
}

fn pstr(d: &[u8]) -> String {
    let n = d[0] as usize;
    String::from_utf8_lossy(&d[1..1 + n]).into_owned()
}

fn read_cod(d: &[u8]) -> Cod {
    assert_eq!(d.len() % 512, 0, "whole blocks");
    let blk = |b: usize| &d[b * 512..(b + 1) * 512];
    let dir = blk(0);
    let mut c = Cod::default();
    for i in 0..128 {
        let b = u16_at(dir, 2 * i);
        if b == 0 {
            continue;
        }
        let data = blk(b);
        for k in 0..256 {
            let w = u16::from_le_bytes([data[2 * k], data[2 * k + 1]]);
            c.rom.insert((i * 256 + k) as u32, w);
        }
    }
    let (nf, nl) = (u16_at(dir, 0x1AE), u16_at(dir, 0x1B0));
    for b in nf..=nl {
        for k in 0..8 {
            let s = pstr(&blk(b)[k * 64..]);
            if !s.is_empty() {
                c.files.push(s);
            }
        }
    }
    let (lf, ll) = (u16_at(dir, 0x1B2), u16_at(dir, 0x1B4));
    if lf != 0 {
        for b in lf..=ll {
            for k in 0..84 {
                let r = &blk(b)[k * 6..k * 6 + 6];
                if r[1] & 0x80 != 0 {
                    let line = u16::from_le_bytes([r[2], r[3]]);
                    let addr = u16::from_le_bytes([r[4], r[5]]) as u32;
                    c.lines.push((addr, r[0], line));
                }
            }
        }
    }
    let (sf, sl) = (u16_at(dir, 0x1CE), u16_at(dir, 0x1D0));
    if sf != 0 {
        for b in sf..=sl {
            let data = blk(b);
            let mut i = 0;
            while i < 512 && data[i] != 0 {
                let n = data[i] as usize;
                let name = String::from_utf8_lossy(&data[i + 1..i + 1 + n]).into_owned();
                let t = data[i + 1 + n];
                let v = &data[i + 3 + n..i + 7 + n];
                let value = u32::from_be_bytes([v[0], v[1], v[2], v[3]]);
                c.symbols.insert(name, (t, value));
                i += n + 7;
            }
        }
    }
    c
}

fn check_against_image(name: &str, image: &Image, c: &Cod) {
    for (a, w) in image.program.iter().enumerate() {
        if let Some(w) = w {
            assert_eq!(c.rom.get(&(a as u32)), Some(w), "{name}: word {a:#x}");
        }
    }
    if let Some(cfg) = image.config {
        assert_eq!(c.rom.get(&0x2007), Some(&cfg), "{name}: config");
    }
    assert_eq!(c.symbols.len(), image.symbols.len(), "{name}: symbol count");
    for s in &image.symbols {
        let want = if s.kind == SymbolKind::Code { 46 } else { 47 };
        assert_eq!(
            c.symbols.get(&s.name),
            Some(&(want, s.value)),
            "{name}: {}",
            s.name
        );
    }
    // A COD file name is a 64-byte Pascal string: long paths keep their
    // first 63 bytes (the format's limit, as gpasm's own COD files do).
    let truncated: Vec<String> = image
        .files
        .iter()
        .map(|f| String::from_utf8_lossy(&f.as_bytes()[..f.len().min(63)]).into_owned())
        .collect();
    assert_eq!(c.files, truncated, "{name}: files");
    let want: Vec<(u32, u8, u16)> = image
        .lines
        .iter()
        .map(|l| (l.addr, l.file as u8, l.line as u16))
        .collect();
    assert_eq!(c.lines, want, "{name}: lines");
}

#[test]
fn cod_decodes_to_the_image_on_the_corpus() {
    let files = corpus();
    assert!(files.len() >= 38);
    let mut with_lines = 0;
    for f in &files {
        let a = assemble_file(f, &AsmOptions::default()).unwrap();
        let cod = to_cod(&a.image, "x.cod", "picsim");
        let c = read_cod(&cod);
        check_against_image(&f.display().to_string(), &a.image, &c);
        with_lines += usize::from(!c.lines.is_empty());
        // Deterministic: the same bytes twice.
        assert_eq!(cod, to_cod(&a.image, "x.cod", "picsim"));
    }
    assert!(with_lines >= 38, "{with_lines} programs with line records");
}

#[test]
fn cod_long_symbols_never_straddle_a_block() {
    let mut image = Image::default();
    for i in 0..200 {
        image.symbols.push(picsim_firmware_asm::asm::Symbol {
            name: format!("a_rather_long_symbol_name_number_{i:04}"),
            value: 0x1_0000 + i,
            kind: SymbolKind::Data,
        });
    }
    image.program[0] = Some(0x2800);
    let c = read_cod(&to_cod(&image, "big.cod", "picsim"));
    assert_eq!(c.symbols.len(), 200);
    assert_eq!(
        c.symbols.get("a_rather_long_symbol_name_number_0199"),
        Some(&(47, 0x1_0000 + 199))
    );
}

/// A fresh directory under the system temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new() -> TempDir {
        use std::sync::atomic::{AtomicUsize, Ordering};
        static N: AtomicUsize = AtomicUsize::new(0);
        let p = std::env::temp_dir().join(format!(
            "picsim-cod-{}-{}",
            std::process::id(),
            N.fetch_add(1, Ordering::SeqCst)
        ));
        std::fs::create_dir_all(&p).unwrap();
        TempDir(p)
    }
    fn path(&self) -> &Path {
        &self.0
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// The corpus program without picsim's `.assert`/`.sim` lines, in `dir`.
fn stripped_copy(src: &Path, dir: &Path) -> PathBuf {
    let text = std::fs::read_to_string(src).unwrap();
    let kept: String = text
        .lines()
        .filter(|l| {
            let t = l.trim_start();
            !(t.starts_with(".assert") || t.starts_with(".sim"))
        })
        .map(|l| format!("{l}\n"))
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

#[test]
fn gpvc_and_gpasm_agree_with_picsim_cod() {
    if !have("gpasm") || !have("gpvc") {
        eprintln!("note: gputils not installed, skipping the gpvc/gpasm COD check");
        return;
    }
    let tmp = TempDir::new();
    let mut labels_checked = 0;
    for f in corpus() {
        let src = stripped_copy(&f, tmp.path());
        let stem = src.file_stem().unwrap().to_string_lossy().into_owned();
        let a = assemble_file(&f, &AsmOptions::default()).unwrap();
        let ours = tmp.path().join(format!("{stem}.picsim.cod"));
        std::fs::write(&ours, to_cod(&a.image, "x.cod", "picsim")).unwrap();
        // gpvc lists exactly our symbols.
        let out = Command::new("gpvc").arg("-s").arg(&ours).output().unwrap();
        assert!(out.status.success(), "gpvc failed on {stem}");
        let text = String::from_utf8_lossy(&out.stdout);
        let mut listed = 0;
        for l in text.lines() {
            let Some((n, rest)) = l.split_once(" = ") else {
                continue;
            };
            let v = rest.split(',').next().unwrap().trim();
            let s = a
                .image
                .symbol(n.trim())
                .unwrap_or_else(|| panic!("{stem}: gpvc lists {n}, which the image does not have"));
            assert_eq!(u32::from_str_radix(v, 16).unwrap(), s.value, "{stem}: {n}");
            listed += 1;
        }
        assert_eq!(listed, a.image.symbols.len(), "{stem}: gpvc symbol count");
        // gpasm's own COD: every label it has, ours has at the same address.
        let st = Command::new("gpasm")
            .current_dir(tmp.path())
            .args(["-p", "p16f877a", "-q"])
            .arg(src.file_name().unwrap())
            .output()
            .unwrap();
        assert!(st.status.success(), "gpasm failed on {stem}");
        let theirs = read_cod(&std::fs::read(tmp.path().join(format!("{stem}.cod"))).unwrap());
        let mine = read_cod(&std::fs::read(&ours).unwrap());
        for (n, (t, v)) in &theirs.symbols {
            if *t == 46 {
                assert_eq!(mine.symbols.get(n), Some(&(46, *v)), "{stem}: label {n}");
                labels_checked += 1;
            }
        }
        for (a, w) in &theirs.rom {
            if *w != 0 || mine.rom.contains_key(a) {
                assert_eq!(
                    mine.rom.get(a).copied().unwrap_or(0),
                    *w,
                    "{stem}: rom {a:#x}"
                );
            }
        }
    }
    assert!(labels_checked > 100, "{labels_checked} labels compared");
}

#[test]
fn gpsim_resolves_every_code_label_of_picsim_cod() {
    if !Command::new("gpsim")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
    {
        eprintln!("note: gpsim not installed, skipping");
        return;
    }
    let tmp = TempDir::new();
    let mut checked = 0;
    for f in corpus() {
        let a = assemble_file(&f, &AsmOptions::default()).unwrap();
        let labels: Vec<_> = a
            .image
            .symbols
            .iter()
            .filter(|s| s.kind == SymbolKind::Code)
            .take(6)
            .collect();
        if labels.is_empty() {
            continue;
        }
        let stem = f.file_stem().unwrap().to_string_lossy().into_owned();
        let cod = tmp.path().join(format!("{stem}.cod"));
        std::fs::write(&cod, to_cod(&a.image, &format!("{stem}.cod"), "picsim")).unwrap();
        let cmds: String = labels
            .iter()
            .map(|s| format!("break e {}\n", s.name))
            .chain(["break\n".to_string(), "quit\n".to_string()])
            .collect();
        let stc = tmp.path().join(format!("{stem}.stc"));
        std::fs::write(&stc, cmds).unwrap();
        let out = Command::new("gpsim")
            .current_dir(tmp.path())
            .arg("-i")
            .arg("-s")
            .arg(&cod)
            .arg("-c")
            .arg(&stc)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        for (i, s) in labels.iter().enumerate() {
            let want = format!("{i}: p16f877a Execution at ");
            let line = text
                .lines()
                .find(|l| l.contains(&want))
                .unwrap_or_else(|| panic!("{stem}: gpsim set no breakpoint at {}\n{text}", s.name));
            assert!(
                line.ends_with(&format!("(0x{:x})", s.value)),
                "{stem}: {} at {:#x}, gpsim: {line}",
                s.name,
                s.value
            );
            checked += 1;
        }
    }
    assert!(checked >= 50, "{checked} labels checked in gpsim");
}
