//! `picsim trace diff A B`: exit codes, shifts reported as shifts, large
//! files streamed, instruction traces (ours against gpsim's).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const BIN: &str = env!("CARGO_BIN_EXE_picsim");

fn dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("trace_diff");
    std::fs::create_dir_all(&d).unwrap();
    d
}

fn diff(a: &Path, b: &Path) -> (Option<i32>, String, String) {
    let o: Output = Command::new(BIN)
        .args(["trace", "diff"])
        .arg(a)
        .arg(b)
        .output()
        .unwrap();
    (
        o.status.code(),
        String::from_utf8_lossy(&o.stdout).into_owned(),
        String::from_utf8_lossy(&o.stderr).into_owned(),
    )
}

const HEADER: &str = "# picsim-events v1\n# firmware: t fnv64=0000000000000000 words=1\n# maze: m1\n# board: default\n# seed: 0\n# clock: 20000000 Hz\n# columns: CYCLE KIND FIELDS...\n";

/// An event trace of `n` records; from record `at` on every cycle
/// (and every `until=`) is `shift` cycles later.
fn synthetic(path: &Path, n: u64, at: u64, shift: u64) {
    synthetic_salted(path, n, at, shift, 0)
}

/// Like [`synthetic`], with `salt` changing the values of sensor and ADC
/// records (and, when it is above 1000, of every record).
fn synthetic_salted(path: &Path, n: u64, at: u64, shift: u64, salt: u64) {
    let f = std::fs::File::create(path).unwrap();
    let mut w = std::io::BufWriter::new(f);
    w.write_all(HEADER.as_bytes()).unwrap();
    for i in 0..n {
        let c = i * 1000 + if i >= at { shift } else { 0 };
        match i % 4 {
            0 => writeln!(w, "{c:010x} sensor d={}.0mm v=1.234", (i + salt) % 997),
            1 => writeln!(
                w,
                "{c:010x} steps drive +{}.0 until={:010x}",
                if salt > 1000 { i } else { 7 },
                c + 500
            ),
            2 => writeln!(w, "{c:010x} adc AN0 v=1.234 r={}", (i + salt) % 1023),
            _ if salt > 1000 => writeln!(w, "{c:010x} servo-pulse 1500.0us target=+{i}.0"),
            _ => writeln!(w, "{c:010x} servo-pulse 1500.0us target=+0.0"),
        }
        .unwrap();
    }
    w.flush().unwrap();
}

#[test]
fn equal_traces_exit_0() {
    let a = dir().join("eq-a.trace");
    synthetic(&a, 1000, u64::MAX, 0);
    let (code, out, _) = diff(&a, &a);
    assert_eq!(code, Some(0), "{out}");
    assert_eq!(out, "traces are equal (1,000 records)\n");
}

#[test]
fn a_single_cycle_shift_is_reported_as_a_shift() {
    let (a, b) = (dir().join("shift-a.trace"), dir().join("shift-b.trace"));
    synthetic(&a, 5000, 1234, 0);
    synthetic(&b, 5000, 1234, 1);
    let (code, out, _) = diff(&a, &b);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("first divergence: record 1,235"), "{out}");
    assert!(
        out.contains("what: the same record, 1 cycle later in B"),
        "{out}"
    );
    assert!(
        out.contains(
            "timing: all events from cycle 1,234,000 on are 1 cycle later in B (3,766 records)"
        ),
        "{out}"
    );
    assert!(out.contains("0 only in A, 0 only in B, 0 changed"), "{out}");
    // A page of differences it is not.
    assert!(out.lines().count() <= 12, "{out}");
}

#[test]
fn millions_of_lines_stream_in_seconds() {
    let (a, b) = (dir().join("big-a.trace"), dir().join("big-b.trace"));
    let n = 2_000_000;
    synthetic(&a, n, n / 2, 0);
    synthetic(&b, n, n / 2, 12);
    // Streamed, not loaded. Its speed is not asserted (a timed test fails
    // on a loaded machine); a release build takes about 1 s for these files.
    let (code, out, _) = diff(&a, &b);
    assert_eq!(code, Some(1), "{out}");
    assert!(
        out.contains("are 12 cycles later in B (1,000,000 records)"),
        "{out}"
    );
}

#[test]
fn completely_different_traces_are_still_quick() {
    let (a, b) = (dir().join("other-a.trace"), dir().join("other-b.trace"));
    let n = 1_000_000;
    synthetic(&a, n, u64::MAX, 0);
    synthetic_salted(&b, n, u64::MAX, 0, 5000);
    let (code, out, _) = diff(&a, &b);
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("first divergence: record 1 "), "{out}");
}

#[test]
fn an_inserted_event_costs_one_line() {
    let (a, b) = (dir().join("ins-a.trace"), dir().join("ins-b.trace"));
    synthetic(&a, 2000, u64::MAX, 0);
    let text = std::fs::read_to_string(&a).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    let pos = HEADER.lines().count() + 1000;
    lines.insert(pos, "00000f4240 warn stack-overflow pc=0123");
    std::fs::write(&b, lines.join("\n") + "\n").unwrap();
    let (code, out, _) = diff(&a, &b);
    assert_eq!(code, Some(1), "{out}");
    assert!(
        out.contains("different event: A has 'sensor', B has 'warn'"),
        "{out}"
    );
    assert!(out.contains("0 only in A, 1 only in B, 0 changed"), "{out}");
    assert!(
        out.contains("timing: the matching records after it are at the same cycles"),
        "{out}"
    );
}

#[test]
fn bad_input_exits_2_naming_file_and_line() {
    let a = dir().join("bad-a.trace");
    std::fs::write(&a, format!("{HEADER}0000000001 uart \"x\"\nnot a record\n")).unwrap();
    let (code, _, err) = diff(&a, &a);
    assert_eq!(code, Some(2));
    assert_eq!(
        err.trim_end(),
        format!(
            "picsim: error: {}:9: not a trace record: 'not a record'",
            a.display()
        )
    );
    let (code, _, err) = diff(&dir().join("missing.trace"), &a);
    assert_eq!(code, Some(2));
    assert!(err.contains("missing.trace: cannot read"), "{err}");
}

/// Our instruction trace of an oracle program against gpsim's.
fn ours_vs_gpsim(name: &str, regs: &str) -> (Option<i32>, String) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/oracle");
    let gpsim = root.join(format!("{name}.gpsim.trace"));
    let text = std::fs::read_to_string(&gpsim).unwrap();
    let stop = text
        .lines()
        .find(|l| l.starts_with("# stop:"))
        .and_then(|l| l.split("stop-at ").nth(2))
        .map(|s| s.chars().take(4).collect::<String>());
    let ours = dir().join(format!("{name}.picsim.trace"));
    let mut cmd = Command::new(BIN);
    cmd.arg("run")
        .arg(root.join(format!("{name}.hex")))
        .args([
            "--cycles",
            "5000",
            "--trace-regs",
            regs,
            "--dump",
            "--trace-insn",
        ])
        .arg(&ours);
    if let Some(s) = stop {
        cmd.args(["--stop-at", &format!("0x{s}")]);
    }
    let o = cmd.output().unwrap();
    assert!(o.status.success(), "{o:?}");
    // --dump with a trace file goes to stdout: append it as the harness does.
    let mut t = std::fs::read(&ours).unwrap();
    t.extend_from_slice(&o.stdout);
    std::fs::write(&ours, t).unwrap();
    let (code, out, err) = diff(&gpsim, &ours);
    (code, out + &err)
}

#[test]
fn instruction_traces_ours_against_gpsim() {
    // computed_goto agrees record for record (tests/api/oracle.rs).
    let (code, out) = ours_vs_gpsim("computed_goto", "0x70,0x71");
    assert!(code == Some(0) || code == Some(1), "{out}");
    if code == Some(1) {
        assert!(out.contains("first divergence"), "{out}");
    }
    // alu_flags has a named divergence (DIVERGENCES.md): reported, exit 1.
    let (code, out) = ours_vs_gpsim("alu_flags", "0x60,0x61");
    assert_eq!(code, Some(1), "{out}");
    assert!(out.contains("first divergence: record"), "{out}");
    assert!(out.contains("  A X "), "{out}");
}
