//! COD files on the command line: `picsim run` and `picsim debug` on a COD
//! that gpasm wrote (skipped with a note when gpasm is not installed) and on
//! picsim's own `--cod` output, a HEX with its COD beside it, and a gpasm
//! COD whose source path was too long for the format (63 bytes kept).

use crate::common::{picsim_out, Scratch};
use std::process::Command;

const PROG: &str = include_str!("../debugger/prog.asm");

fn have_gpasm() -> bool {
    Command::new("gpasm")
        .arg("-v")
        .output()
        .is_ok_and(|o| o.status.success())
}

fn gpasm(dir: &std::path::Path, src: &str) {
    let out = Command::new("gpasm")
        .current_dir(dir)
        .args(["-p", "p16f877a", "-q", src])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gpasm: {}",
        String::from_utf8_lossy(&out.stdout)
    );
}

fn run(s: &Scratch, fw: &str, extra: &[&str]) -> String {
    let mut args = vec!["run", fw, "--cycles", "3000", "--dump"];
    args.extend_from_slice(extra);
    let (code, out, err) = picsim_out(&s.dir, &args);
    assert_eq!(code, 0, "{fw}: {err}");
    out
}

/// The batch script and what it must print for prog.asm (line 42 is
/// `incf depth, f` at level2, 0x001B).
const SCRIPT: &str = "break prog.asm:42\ncontinue\nlist\nbreak level1\ncontinue\nprint count\n";

fn check_debug(s: &Scratch, fw: &str) {
    std::fs::write(s.path("cmds.txt"), SCRIPT).unwrap();
    let (code, out, err) = picsim_out(&s.dir, &["debug", fw, "--batch", "cmds.txt"]);
    assert_eq!(code, 0, "{fw}: {err}\n{out}");
    for want in [
        "Breakpoint 1 at 0x001B (level2) prog.asm:42\n",
        "Breakpoint 1 at 0x001B (level2) prog.asm:42, cycle 12\n",
        "=>    42      incf depth, f\n",
        "      41  level2:\n",
        "Breakpoint 2 at 0x0019 (level1) prog.asm:39\n",
        "count = 0x01 (1)\n",
    ] {
        assert!(out.contains(want), "{fw}: no {want:?} in\n{out}");
    }
}

#[test]
fn gpasm_cod_runs_and_debugs_like_its_hex() {
    if !have_gpasm() {
        eprintln!("note: gpasm not installed, skipping the gpasm COD command-line test");
        return;
    }
    let s = Scratch::new("cod-gpasm", &[("prog.asm", PROG.as_bytes())]);
    gpasm(&s.dir, "prog.asm");
    let hex_dump = run(&s, "prog.hex", &[]);
    assert_eq!(run(&s, "prog.cod", &[]), hex_dump);
    // Labels from the COD: --stop-at on the COD, and on the HEX beside it.
    let at_cod = run(&s, "prog.cod", &["--stop-at", "level2"]);
    assert!(at_cod.contains("V PC 001B"), "{at_cod}");
    assert_eq!(run(&s, "prog.hex", &["--stop-at", "level2"]), at_cod);
    check_debug(&s, "prog.cod");
    check_debug(&s, "prog.hex");
}

#[test]
fn picsim_cod_output_runs_and_debugs() {
    let s = Scratch::new("cod-picsim", &[("prog.asm", PROG.as_bytes())]);
    let (code, _, err) = picsim_out(&s.dir, &["asm", "prog.asm", "-o", "fw.hex", "--cod"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(run(&s, "fw.cod", &[]), run(&s, "fw.hex", &[]));
    check_debug(&s, "fw.cod");
}

#[test]
fn a_truncated_source_path_is_resolved_for_list_and_break() {
    if !have_gpasm() {
        eprintln!("note: gpasm not installed, skipping the truncated COD name test");
        return;
    }
    let s = Scratch::new("cod-long", &[]);
    let deep = s
        .dir
        .join("sources_in_a_directory_whose_name_is_long")
        .join("and_deeper_still");
    std::fs::create_dir_all(&deep).unwrap();
    let src = deep.join("prog.asm");
    std::fs::write(&src, PROG).unwrap();
    assert!(src.to_string_lossy().len() > 63);
    // gpasm is given the absolute path, so its COD records it cut to 63 bytes.
    gpasm(&s.dir, src.to_str().unwrap());
    let cod = deep.join("prog.cod");
    let bytes = std::fs::read(&cod).unwrap();
    assert_eq!(bytes[0x400], 63, "the recorded name is cut");
    // Run from another directory: only the resolution can find the source.
    check_debug(&s, cod.to_str().unwrap());
}
