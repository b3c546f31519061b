//! `--coverage` (LCOV) and `--profile` (callgrind's format) of `picsim run`
//! and `picsim test`: exact figures on a small program, merging over
//! scenarios, and the tools that read the files (`lcov`, `genhtml`,
//! `callgrind_annotate`), skipped with a note when not installed.

use std::process::Command;

use crate::common::{check, picsim, Scratch};

/// The repository's root.
fn root() -> std::path::PathBuf {
    std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Whether `tool` runs (`tool --version`); prints a skip note when not.
fn have(tool: &str) -> bool {
    let ok = Command::new(tool)
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success());
    if !ok {
        eprintln!("note: {tool} not installed: its check is skipped");
    }
    ok
}

/// Three calls of `sub`, whose skip is taken twice, then a loop to the end.
const P_ASM: &str = "    org 0
    movlw 3
    movwf 0x20
again:
    call sub
    decfsz 0x20,f
    goto again
done:
    goto done
    org 0x10
sub:
    btfss 0x20,0
    nop
    return
    end
";

#[test]
fn coverage_and_profile_of_a_bare_run_are_exact() {
    let s = Scratch::new("cov_bare", &[("p.asm", P_ASM.as_bytes())]);
    let (code, err) = picsim(&s.dir, &["asm", "p.asm", "--elf"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = picsim(
        &s.dir,
        &[
            "run",
            "p.hex",
            "--cycles",
            "200",
            "--coverage",
            "p.info",
            "--profile",
            "p.cg",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let lcov = std::fs::read_to_string(s.path("p.info")).unwrap();
    // 28 cycles to `done`, then 86 turns of `goto done` to cycle 200.
    assert_eq!(
        lcov,
        "TN:\nSF:p.asm\nBRDA:6,0,0,1\nBRDA:6,0,1,2\nBRDA:12,0,0,2\nBRDA:12,0,1,1\n\
         DA:2,1\nDA:3,1\nDA:5,3\nDA:6,3\nDA:7,2\nDA:9,86\nDA:12,3\nDA:13,1\nDA:14,3\n\
         BRF:4\nBRH:4\nLF:9\nLH:9\nend_of_record\n"
    );
    assert!(
        err.contains("coverage: 9 of 9 words executed (100.0%), 2 of 2 skips both ways, 0 one-sided, 0 never run"),
        "{err}"
    );
    let cg = std::fs::read_to_string(s.path("p.cg")).unwrap();
    let body: Vec<&str> = cg.lines().skip(4).collect();
    assert_eq!(
        body,
        [
            "positions: instr line",
            "events: Cycles Instructions",
            "summary: 200 103",
            "",
            "fl=p.asm",
            "fn=(reset)",
            "0x0000 2 1 1",
            "0x0001 3 1 1",
            "0x0002 5 6 3",
            "cfn=sub",
            "calls=3 0x0010 12",
            "0x0002 5 12 7",
            "0x0003 6 4 3",
            "0x0004 7 4 2",
            "0x0005 9 172 86",
            "",
            "fl=p.asm",
            "fn=sub",
            "0x0010 12 5 3",
            "0x0011 13 1 1",
            "0x0012 14 6 3",
            "",
            "totals: 200 103",
        ]
    );
    assert!(cg.contains("\ncmd: picsim run p.hex --cycles 200"), "{cg}");
    // The top routines on stderr: own, inclusive, calls, worst call.
    assert!(
        err.lines().any(|l| l.split_whitespace().collect::<Vec<_>>()
            == ["profile:", "12", "6.0%", "12", "3", "4", "sub"]),
        "{err}"
    );
    if have("callgrind_annotate") {
        let out = Command::new("callgrind_annotate")
            .arg("--inclusive=yes")
            .arg(s.path("p.cg"))
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout);
        assert!(out.status.success(), "{text}");
        assert!(
            text.contains("200 (100.0%) 103 (100.0%)  PROGRAM TOTALS"),
            "{text}"
        );
        assert!(text.contains("p.asm:sub"), "{text}");
    }
}

#[test]
fn coverage_needs_line_information() {
    let s = Scratch::new("cov_hex", &[("p.asm", P_ASM.as_bytes())]);
    let (code, err) = picsim(&s.dir, &["asm", "p.asm"]);
    assert_eq!(code, 0, "{err}");
    let hex = std::fs::read(s.path("p.hex")).unwrap();
    check(
        "cov_nolines",
        &[("p.hex", &hex)],
        &["run", "p.hex", "--coverage", "c.info"],
        "picsim: error: --coverage: p.hex has no source line information: give the ELF written by `picsim asm --elf` (or the HEX with that ELF beside it)",
    );
}

/// A scratch copy of examples/NAME (sources, board, scenarios), assembled
/// with its ELF.
fn example(s: &Scratch, name: &str) {
    let src = root().join("examples").join(name);
    let dst = s.path(name);
    std::fs::create_dir_all(&dst).unwrap();
    for e in std::fs::read_dir(&src).unwrap() {
        let e = e.unwrap();
        std::fs::copy(e.path(), dst.join(e.file_name())).unwrap();
    }
    let asm = format!("{name}/{name}.asm");
    let hex = format!("{name}/{name}.hex");
    let (code, err) = picsim(&s.dir, &["asm", &asm, "-o", &hex, "--elf"]);
    assert_eq!(code, 0, "{err}");
}

/// The `DA` hits of `line` in the record of `file`.
fn hits(lcov: &str, file: &str, line: u32) -> Option<u64> {
    let rec = lcov
        .split("end_of_record")
        .find(|r| r.contains(&format!("SF:{file}\n")))?;
    rec.lines()
        .find_map(|l| l.strip_prefix(&format!("DA:{line},")))
        .map(|v| v.parse().unwrap())
}

#[test]
fn test_coverage_merges_scenarios_and_the_tools_read_it() {
    let s = Scratch::new("cov_test", &[]);
    example(&s, "blink");
    example(&s, "uart_echo");
    let blink = "blink/blink.scenario.toml";
    let echo = "uart_echo/uart_echo.scenario.toml";
    let (code, err) = picsim(&s.dir, &["test", blink, "--coverage", "one.info"]);
    assert_eq!(code, 0, "{err}");
    let (code, err) = picsim(
        &s.dir,
        &[
            "test",
            blink,
            echo,
            blink,
            "-j",
            "2",
            "--coverage",
            "all.info",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let one = std::fs::read_to_string(s.path("one.info")).unwrap();
    let all = std::fs::read_to_string(s.path("all.info")).unwrap();
    // blink.asm:56 is the handler's first instruction: 75 Timer0
    // interrupts in one run of the scenario, twice that in two.
    assert_eq!(hits(&one, "blink/blink.asm", 56), Some(75));
    assert_eq!(hits(&all, "blink/blink.asm", 56), Some(150));
    // line 65 (`goto isr_exit` after the T0IF test) never runs
    assert_eq!(hits(&all, "blink/blink.asm", 65), Some(0));
    assert!(one.contains("BRDA:64,0,0,75\nBRDA:64,0,1,0\n"), "{one}");
    assert!(hits(&all, "uart_echo/uart_echo.asm", 111).unwrap() > 0);
    assert_eq!(all.matches("end_of_record").count(), 2);
    assert!(
        err.contains("coverage: 40 of 41 words executed (97.6%)"),
        "{err}"
    );
    assert!(
        err.contains("coverage: never executed: 000C (1 word) blink/blink.asm:65 (isr+8)"),
        "{err}"
    );
    assert!(
        err.contains("coverage: skip always taken: 000B btfss   0x0b, 0x2 blink/blink.asm:64 (isr+7) (ran 150 times)"),
        "{err}"
    );
    // The same merged file whatever the number of jobs.
    let (code, err) = picsim(
        &s.dir,
        &[
            "test",
            blink,
            echo,
            blink,
            "-j",
            "1",
            "--coverage",
            "j1.info",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(s.path("j1.info")).unwrap(), all);
    if have("lcov") {
        let out = Command::new("lcov")
            .args(["--summary", "all.info", "--rc", "lcov_branch_coverage=1"])
            .current_dir(&s.dir)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{text}");
        let lines = all.lines().filter(|l| l.starts_with("DA:")).count();
        let hit = all
            .lines()
            .filter(|l| l.starts_with("DA:") && !l.ends_with(",0"))
            .count();
        assert!(
            text.contains(&format!("({hit} of {lines} lines)")),
            "{text}"
        );
    }
    if have("genhtml") {
        let out = Command::new("genhtml")
            .args(["--branch-coverage", "-o", "html", "all.info"])
            .current_dir(&s.dir)
            .output()
            .unwrap();
        let text = String::from_utf8_lossy(&out.stdout).into_owned()
            + &String::from_utf8_lossy(&out.stderr);
        assert!(out.status.success(), "{text}");
        assert!(s.path("html/index.html").exists());
        assert!(s.path("html/blink/blink.asm.gcov.html").exists(), "{text}");
    }
}
