//! The relocatable projects of `tests/reloc/p*/` (two to five sources each:
//! banked, absolute and shared data, overlays, idata, tables and calls
//! across pages, `__CONFIG`). `expected.hex` and `NAME.gpasm.o` were written
//! by gpasm -c + gplink with gputils' 16f877a_g.lkr (`tests/reloc/regen.sh`).
//!
//! Without gputils: picsim's objects carry the same sections, contents,
//! relocations and symbols as gpasm's, and `link` gives `expected.hex` from
//! picsim's objects, from gpasm's, and from a mix, with the built-in script.
//! With gputils: gplink links picsim's objects (alone and mixed with
//! gpasm's) to the same HEX, and picsim links with gputils' own script.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};
use std::process::Command;

use crate::have;
use picsim_firmware_asm::asm::coff::{read_object, Object};
use picsim_firmware_asm::asm::{assemble_object_str, to_hex, AsmOptions, HexFormat};
use picsim_firmware_asm::link::{self, script, Input};

struct Project {
    dir: PathBuf,
    /// Source stems in link order: main, then l0, l1, ...
    stems: Vec<String>,
}

fn projects() -> Vec<Project> {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/reloc");
    let mut v = Vec::new();
    for e in std::fs::read_dir(&root).unwrap() {
        let dir = e.unwrap().path();
        if !dir.is_dir() {
            continue;
        }
        let mut libs: Vec<String> = std::fs::read_dir(&dir)
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|x| x == "asm"))
            .map(|p| p.file_stem().unwrap().to_string_lossy().into_owned())
            .filter(|s| s != "main")
            .collect();
        libs.sort();
        let mut stems = vec!["main".to_string()];
        stems.extend(libs);
        v.push(Project { dir, stems });
    }
    v.sort_by(|a, b| a.dir.cmp(&b.dir));
    v
}

fn ours(p: &Project, stem: &str) -> Vec<u8> {
    let src = p.dir.join(format!("{stem}.asm"));
    let text = std::fs::read_to_string(&src).unwrap();
    assemble_object_str(
        &src.display().to_string(),
        &text,
        &AsmOptions::default(),
        &format!("{stem}.o"),
    )
    .unwrap_or_else(|e| panic!("{}: {e}", src.display()))
    .0
}

fn theirs(p: &Project, stem: &str) -> Vec<u8> {
    std::fs::read(p.dir.join(format!("{stem}.gpasm.o"))).unwrap()
}

fn expected(p: &Project) -> String {
    std::fs::read_to_string(p.dir.join("expected.hex")).unwrap()
}

/// What must agree between two objects: per section its name, flags,
/// address, size and contents, its relocations with the symbol *names*,
/// and the non-debug symbols (name, section name, value, class).
fn essence(o: &Object) -> (Vec<String>, BTreeSet<String>) {
    let mut secs = Vec::new();
    for s in &o.sections {
        let rel: Vec<String> = s
            .relocs
            .iter()
            .map(|r| {
                let name = &o.symbol(r.symbol).unwrap().name;
                format!("{}:{}{:+}:{}", r.at, name, r.offset, r.kind)
            })
            .collect();
        secs.push(format!(
            "{} flags={:#x} addr={:#x} size={} data={:02x?} relocs={rel:?}",
            s.name, s.flags, s.addr, s.size, s.data
        ));
    }
    let syms = o
        .symbols
        .iter()
        .filter(|s| matches!(s.class, 2 | 3 | 6 | 109))
        .map(|s| {
            let sec = match s.section {
                0 => "UNDEF".to_string(),
                n if n > 0 => o.sections[n as usize - 1].name.clone(),
                n => n.to_string(),
            };
            // gpasm makes some labels C_LABEL, others C_STAT; both are
            // local: compare local/global only.
            let scope = if s.class == 2 { "global" } else { "local" };
            format!("{} {sec} {:#x} {scope}", s.name, s.value)
        })
        .collect();
    (secs, syms)
}

#[test]
fn there_are_twenty_projects_of_two_to_five_sources() {
    let ps = projects();
    assert!(ps.len() >= 20, "{} projects", ps.len());
    for p in &ps {
        assert!((2..=5).contains(&p.stems.len()), "{}", p.dir.display());
    }
}

#[test]
fn picsim_objects_match_gpasm_objects() {
    let mut n = 0;
    for p in projects() {
        for stem in &p.stems {
            let a = read_object(&ours(&p, stem)).unwrap();
            let b = read_object(&theirs(&p, stem)).unwrap();
            let (sa, ya) = essence(&a);
            let (sb, yb) = essence(&b);
            assert_eq!(sa, sb, "{}/{stem}: sections", p.dir.display());
            assert_eq!(ya, yb, "{}/{stem}: symbols", p.dir.display());
            n += 1;
        }
    }
    assert!(n >= 50, "{n} objects compared");
}

fn link_hex(objs: Vec<(String, Vec<u8>)>, s: &script::Script) -> String {
    let inputs: Vec<Input> = objs
        .into_iter()
        .map(|(name, bytes)| Input { name, bytes })
        .collect();
    let l = link::link(&inputs, s).unwrap_or_else(|e| panic!("{e}"));
    to_hex(&l.image, HexFormat::Inhx32)
}

#[test]
fn picsim_link_gives_gplinks_hex_from_either_objects() {
    let s = script::builtin();
    for p in projects() {
        let want = expected(&p);
        let mine: Vec<_> = p
            .stems
            .iter()
            .map(|t| (format!("{t}.o"), ours(&p, t)))
            .collect();
        let gp: Vec<_> = p
            .stems
            .iter()
            .map(|t| (format!("{t}.gpasm.o"), theirs(&p, t)))
            .collect();
        // main from one assembler, the libraries from the other, both ways.
        let mix1: Vec<_> = (0..p.stems.len())
            .map(|i| {
                if i == 0 {
                    mine[i].clone()
                } else {
                    gp[i].clone()
                }
            })
            .collect();
        let mix2: Vec<_> = (0..p.stems.len())
            .map(|i| {
                if i == 0 {
                    gp[i].clone()
                } else {
                    mine[i].clone()
                }
            })
            .collect();
        for (what, objs) in [
            ("picsim", mine),
            ("gpasm", gp),
            ("mix1", mix1),
            ("mix2", mix2),
        ] {
            assert_eq!(
                link_hex(objs, &s),
                want,
                "{} ({what} objects)",
                p.dir.display()
            );
        }
    }
}

const LKR: &str = "/usr/share/gputils/lkr/16f877a_g.lkr";

#[test]
fn gplink_links_picsim_objects_and_picsim_reads_gputils_script() {
    if !have("gplink") || !Path::new(LKR).exists() {
        eprintln!("note: gplink not installed, skipping");
        return;
    }
    let gs = script::parse_file(Path::new(LKR)).unwrap();
    let tmp = std::env::temp_dir().join(format!("picsim-reloc-{}", std::process::id()));
    let mut linked = 0;
    for p in projects() {
        let want = expected(&p);
        std::fs::create_dir_all(&tmp).unwrap();
        let mut mine = Vec::new();
        let mut mixed = Vec::new();
        for (i, t) in p.stems.iter().enumerate() {
            let a = tmp.join(format!("{t}.o"));
            std::fs::write(&a, ours(&p, t)).unwrap();
            let b = tmp.join(format!("{t}.g.o"));
            std::fs::write(&b, theirs(&p, t)).unwrap();
            mine.push(a.clone());
            mixed.push(if i % 2 == 0 { b } else { a });
        }
        for objs in [&mine, &mixed] {
            let out = tmp.join("out.hex");
            let st = Command::new("gplink")
                .arg("-q")
                .arg("-s")
                .arg(LKR)
                .arg("-o")
                .arg(&out)
                .args(objs.iter())
                .output()
                .unwrap();
            assert!(
                st.status.success(),
                "{}: gplink: {}",
                p.dir.display(),
                String::from_utf8_lossy(&st.stderr)
            );
            assert_eq!(
                std::fs::read_to_string(&out).unwrap(),
                want,
                "{}",
                p.dir.display()
            );
            linked += 1;
        }
        let objs: Vec<_> = p.stems.iter().map(|t| (t.clone(), ours(&p, t))).collect();
        assert_eq!(
            link_hex(objs, &gs),
            want,
            "{} (gputils script)",
            p.dir.display()
        );
        let _ = std::fs::remove_dir_all(&tmp);
    }
    assert!(linked >= 40);
}

#[test]
fn link_errors_name_file_and_place() {
    let p = &projects()[0];
    let s = script::builtin();
    let main = ("main.o".to_string(), ours(p, "main"));
    // Undefined: main alone.
    let e = link::link(
        &[Input {
            name: main.0.clone(),
            bytes: main.1.clone(),
        }],
        &s,
    )
    .unwrap_err();
    assert!(e.0.starts_with("main.o: undefined symbol \""), "{e}");
    // Duplicate: a library twice.
    let l0 = ours(p, &p.stems[1]);
    let two = [
        Input {
            name: "a.o".into(),
            bytes: l0.clone(),
        },
        Input {
            name: "b.o".into(),
            bytes: l0.clone(),
        },
    ];
    let e = link::link(&two, &s).unwrap_err();
    assert!(e.0.starts_with("b.o: duplicate global symbol"), "{e}");
    assert!(e.0.ends_with("(also defined in a.o)"), "{e}");
    // Does not fit: a script with a 4-word code page.
    let tiny = script::parse(
        "tiny.lkr",
        "CODEPAGE NAME=p START=0 END=3\nDATABANK NAME=g START=0x20 END=0x6F\nSHAREBANK NAME=s START=0x70 END=0x7F\n",
        &mut |_| None,
    )
    .unwrap();
    let all: Vec<Input> = p
        .stems
        .iter()
        .map(|t| Input {
            name: format!("{t}.o"),
            bytes: ours(p, t),
        })
        .collect();
    let e = link::link(&all, &tiny).unwrap_err();
    assert!(
        e.0.contains("does not fit in any free CODEPAGE region")
            || e.0.contains("outside the script's memory"),
        "{e}"
    );
    // Truncated object: the file and the byte.
    for cut in [0, 10, 30, 100, l0.len() - 3] {
        let e = link::link(
            &[Input {
                name: "cut.o".into(),
                bytes: l0[..cut].to_vec(),
            }],
            &s,
        )
        .unwrap_err();
        assert!(e.0.starts_with("cut.o: byte "), "{cut}: {e}");
        assert!(!e.0.contains('\n'));
    }
}

#[test]
fn script_errors_name_file_and_line() {
    let bad = [
        (
            "CODEPAGE NAME=a START=0x10 END=0x5\n",
            1,
            "END=0x5 is below",
        ),
        ("// c\nBOGUS x\n", 2, "unknown directive \"BOGUS\""),
        ("DATABANK NAME=g START=zz END=1\n", 1, "bad number \"zz\""),
        (
            "#IFDEF X\nCODEPAGE NAME=a START=0 END=1\n",
            2,
            "#IFDEF without #FI",
        ),
        ("INCLUDE missing.lkr\n", 1, "cannot find INCLUDE file"),
        ("SECTION NAME=x\n", 1, "SECTION needs ROM= or RAM="),
    ];
    for (text, line, msg) in bad {
        let e = script::parse("t.lkr", text, &mut |_| None).unwrap_err();
        assert_eq!((e.file.as_str(), e.line), ("t.lkr", line), "{text}: {e}");
        assert!(e.message.contains(msg), "{text}: {e}");
    }
    // INCLUDE and #IFDEF/#ELSE work.
    let s = script::parse(
        "t.lkr",
        "#DEFINE A\n#IFDEF A\nINCLUDE part.lkr\n#ELSE\nCODEPAGE NAME=no START=0 END=1\n#FI\nSECTION NAME=s ROM=p\n",
        &mut |p| (p == Path::new("part.lkr")).then(|| "CODEPAGE NAME=p START=0 END=0x7FF PROTECTED\n".into()),
    )
    .unwrap();
    assert_eq!(s.regions.len(), 1);
    assert_eq!(
        (
            s.regions[0].name.as_str(),
            s.regions[0].end,
            s.regions[0].protected
        ),
        ("p", 0x7FF, true)
    );
    assert_eq!(s.sections, vec![("s".to_string(), "p".to_string())]);
}

/// #19: label differences. `b - a` of two labels of one section is a
/// constant (project p21 checks the values against gplink's HEX); every
/// other expression with two relocatable symbols is gpasm's Error 151 at
/// its line (as gpasm 1.4.0 gives it for each of these), not a silently
/// wrong relocation.
#[test]
fn label_differences_are_constants_or_error_151() {
    let src = |operand: &str| {
        format!(
            "\tlist p=16f877a\n\tudata\nv1\tres 1\nv2\tres 3\nprog\tcode\nstart:\n\tnop\ntab:\n\
             \tretlw 1\n\tretlw 2\ntab_end:\n\tnop\nother\tcode\no1:\tnop\n\textern ext\n\
             \tmovlw {operand}\n\tend\n"
        )
    };
    let opts = AsmOptions::default();
    for ok in [
        "tab_end - tab",
        "(tab_end - tab)",
        "low (tab_end - tab)",
        "high(tab_end - start)",
        "v2 - v1",
        "tab_end - 1",
    ] {
        assert!(
            assemble_object_str("x.asm", &src(ok), &opts, "x.o").is_ok(),
            "{ok}"
        );
    }
    for bad in [
        "o1 - tab",
        "tab - v1",
        "2*(tab_end - tab)",
        "(tab_end - tab) + o1",
        "-tab + tab_end",
        "ext - tab",
        "tab_end - tab + 5",
        "tab - start + tab_end - start",
    ] {
        let e = assemble_object_str("x.asm", &src(bad), &opts, "x.o").unwrap_err();
        assert_eq!((e.code, e.line), (Some(151), 16), "{bad}: {e}");
        assert_eq!(
            e.message, "Operand contains unresolvable labels or is too complex.",
            "{bad}"
        );
    }
}
