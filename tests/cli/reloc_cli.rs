//! The relocatable flow on the command line (#19): `picsim asm -c` to
//! objects, `picsim link` (built-in or given script, `-m`, `--cod`) to the
//! HEX gplink writes; bad objects and scripts are one line naming the file
//! and place, exit 2, and nothing is written.

use crate::common::{picsim, Scratch};

const PROJECT: &str = "firmware-asm/tests/reloc/p03";

fn project(name: &str) -> Scratch {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(PROJECT);
    let files: Vec<(String, Vec<u8>)> = [
        "main.asm",
        "l0.asm",
        "l1.asm",
        "l2.asm",
        "l3.asm",
        "expected.hex",
    ]
    .iter()
    .filter_map(|f| std::fs::read(dir.join(f)).ok().map(|b| (f.to_string(), b)))
    .collect();
    let refs: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
    Scratch::new(name, &refs)
}

fn sources(s: &Scratch) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(&s.dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".asm"))
        .collect();
    v.sort_by_key(|n| (n != "main.asm", n.clone()));
    v
}

#[test]
fn asm_c_then_link_gives_gplinks_hex_map_and_cod() {
    let s = project("reloc_cli_flow");
    let srcs = sources(&s);
    assert!(srcs.len() >= 2);
    let mut objs = Vec::new();
    for f in &srcs {
        let (code, err) = picsim(&s.dir, &["asm", "-c", f]);
        assert_eq!(code, 0, "{f}: {err}");
        objs.push(f.replace(".asm", ".o"));
    }
    let mut args = vec!["link", "-o", "fw.hex", "-m", "--cod"];
    args.extend(objs.iter().map(String::as_str));
    let (code, err) = picsim(&s.dir, &args);
    assert_eq!(code, 0, "{err}");
    let got = std::fs::read_to_string(s.dir.join("fw.hex")).unwrap();
    let want = std::fs::read_to_string(s.dir.join("expected.hex")).unwrap();
    assert_eq!(got, want);
    let map = std::fs::read_to_string(s.dir.join("fw.map")).unwrap();
    assert!(map.contains("rst") && map.contains("main_c"), "{map}");
    let cod = std::fs::read(s.dir.join("fw.cod")).unwrap();
    assert_eq!(cod.len() % 512, 0);
    assert!(
        cod.windows(5).any(|w| w == b"start"),
        "the COD names the label start"
    );
}

#[test]
fn bad_objects_and_scripts_are_one_line_exit_2_and_write_nothing() {
    let s = project("reloc_cli_bad");
    let (code, err) = picsim(&s.dir, &["asm", "-c", "main.asm"]);
    assert_eq!(code, 0, "{err}");
    let obj = std::fs::read(s.dir.join("main.o")).unwrap();
    std::fs::write(s.dir.join("cut.o"), &obj[..obj.len() / 2]).unwrap();
    std::fs::write(
        s.dir.join("bad.lkr"),
        "CODEPAGE NAME=p START=0 END=0x7FF\nDATABANK NAME=g START=0x20\n",
    )
    .unwrap();
    let cases: [(&[&str], &str); 4] = [
        (&["link", "-o", "x.hex", "cut.o"], "cut.o: byte "),
        (
            &["link", "-o", "x.hex", "main.o"],
            "main.o: undefined symbol",
        ),
        (
            &["link", "-o", "x.hex", "-s", "bad.lkr", "main.o"],
            "bad.lkr:2: DATABANK needs START= and END=",
        ),
        (
            &["link", "-o", "x.hex", "-s", "none.lkr", "main.o"],
            "none.lkr: cannot read the linker script",
        ),
    ];
    for (args, want) in cases {
        let (code, err) = picsim(&s.dir, args);
        assert_eq!(code, 2, "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: {err}");
        assert!(err.starts_with(want), "{args:?}: {err}");
        assert!(!s.dir.join("x.hex").exists(), "{args:?} wrote output");
    }
    // An assembly error in -c mode: exit 2, no object.
    std::fs::write(
        s.dir.join("e.asm"),
        "        code\n        global nowhere\n        nop\n        end\n",
    )
    .unwrap();
    let (code, err) = picsim(&s.dir, &["asm", "-c", "e.asm"]);
    assert_eq!(code, 2, "{err}");
    assert!(
        err.contains("e.asm:2:") && err.contains("\"nowhere\" is not defined"),
        "{err}"
    );
    assert!(!s.dir.join("e.o").exists());
}
