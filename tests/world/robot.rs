//! The paper's robot end to end, through the `picsim` binary: the built-in
//! ANN firmware in every built-in maze (outcomes as peripherals/MAZES.md
//! writes them down), the firmware `picsim ann build` writes, the budget
//! check, and run-to-run repeatability.

use std::process::{Command, Output};

fn picsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_picsim"))
        .args(args)
        .output()
        .expect("picsim runs")
}

fn stdout(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

fn field<'a>(text: &'a str, key: &str) -> &'a str {
    text.lines()
        .find_map(|l| l.strip_prefix(key))
        .map(str::trim)
        .unwrap_or_else(|| panic!("no `{key}` line in:\n{text}"))
}

fn uart_lines(path: &std::path::Path) -> Vec<String> {
    std::fs::read_to_string(path)
        .unwrap()
        .lines()
        .map(str::to_string)
        .collect()
}

/// (maze, exit code, outcome prefix, decisions in order).
const EXPECTED: &[(&str, i32, &str, &str)] = &[
    ("m1", 0, "goal-reached", "SSSSLSSSSSRSSS"),
    ("m2", 0, "goal-reached", "SSSSSSSS"),
    ("m3", 1, "stalled", "SSSX"),
    ("m4", 0, "goal-reached", "SSLSSRSLSSRSS"),
    ("m5", 0, "goal-reached", "SSSSSLSSSRSSSSSSRSSLSSSSLSRSSSS"),
];

#[test]
fn every_builtin_maze_has_its_expected_outcome() {
    let dir = std::env::temp_dir().join(format!("picsim-robot-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    for &(maze, code, outcome, decisions) in EXPECTED {
        let uart = dir.join(format!("{maze}.uart"));
        let o = picsim(&["run", "--maze", maze, "--uart", uart.to_str().unwrap()]);
        let out = stdout(&o);
        assert_eq!(o.status.code(), Some(code), "{maze}:\n{out}");
        assert!(
            field(&out, "outcome:").starts_with(outcome),
            "{maze}:\n{out}"
        );
        assert_eq!(
            field(&out, "lost:"),
            "drive 0.0 steps, steer 0.0 steps",
            "{maze}"
        );
        let lines = uart_lines(&uart);
        let got: String = lines.iter().map(|l| l.chars().last().unwrap()).collect();
        assert_eq!(got, decisions, "{maze}: decisions {lines:?}");
        for l in &lines {
            // One line per decision: five bits, a space, S/L/R/X.
            let (bits, d) = l.split_at(5);
            assert!(bits.chars().all(|c| c == '0' || c == '1'), "{maze}: {l:?}");
            assert!(matches!(d, " S" | " L" | " R" | " X"), "{maze}: {l:?}");
        }
    }
    // The dead end is the paper's "no movement" row: all five inputs 1.
    assert_eq!(uart_lines(&dir.join("m3.uart")).last().unwrap(), "11111 X");
    // The turns of m1 are the table's left and right rows.
    let m1 = uart_lines(&dir.join("m1.uart"));
    assert!(m1.contains(&"01111 L".to_string()) && m1.contains(&"11110 R".to_string()));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn ann_build_output_runs_m1_to_the_goal_and_passes_its_budget() {
    let dir = std::env::temp_dir().join(format!("picsim-build-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let hex = dir.join("firmware.hex");
    let o = picsim(&["ann", "build", "-o", hex.to_str().unwrap()]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for ext in ["hex", "elf", "asm"] {
        assert!(hex.with_extension(ext).exists(), "{ext} written");
    }
    let o = picsim(&["run", hex.to_str().unwrap(), "--maze", "m1"]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    assert_eq!(field(&stdout(&o), "outcome:"), "goal-reached");

    // The budget passes with the committed limits ...
    let o = picsim(&["budget", hex.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(0), "{}", stdout(&o));
    let report = stdout(&o);
    let ann: u64 = field(&report, "ann_cycles")
        .split_whitespace()
        .next()
        .unwrap()
        .parse()
        .unwrap();
    // ... and fails when a limit is tightened below the measured figure.
    // (The committed budget with ann_forward's worst case one cycle under
    // the measured figure, beside a copy of its board.)
    let committed = include_str!("../../firmware-asm/budget/robot.budget");
    assert!(committed.contains("worst = 560\n"));
    let tight = dir.join("tight.budget");
    std::fs::write(
        &tight,
        committed.replacen("worst = 560\n", &format!("worst = {}\n", ann - 1), 1),
    )
    .unwrap();
    std::fs::write(
        dir.join("robot.board.toml"),
        include_str!("../../firmware-asm/budget/robot.board.toml"),
    )
    .unwrap();
    let o = picsim(&[
        "budget",
        hex.to_str().unwrap(),
        "--budget",
        tight.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(1), "{}", stdout(&o));
    assert!(stdout(&o).contains("EXCEEDED"));
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_maze_run_is_repeatable_byte_for_byte() {
    let a = picsim(&["run", "--maze", "m2", "--seed", "7", "--max-time", "20"]);
    let b = picsim(&["run", "--maze", "m2", "--seed", "7", "--max-time", "20"]);
    assert_eq!(a.status.code(), b.status.code());
    assert!(!a.stdout.is_empty());
    assert_eq!(a.stdout, b.stdout);
}

#[test]
fn mazes_lists_the_five_builtin_mazes_and_draws_them() {
    let o = picsim(&["mazes", "--ascii"]);
    assert!(o.status.success());
    let out = stdout(&o);
    for m in ["m1", "m2", "m3", "m4", "m5"] {
        assert!(
            out.lines().any(|l| l.starts_with(&format!("{m} "))),
            "{m}:\n{out}"
        );
    }
    assert!(
        out.lines().filter(|l| l.contains('#')).count() > 20,
        "{out}"
    );
}
