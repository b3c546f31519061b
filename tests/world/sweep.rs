//! `picsim sweep`: results byte-identical whatever `--jobs` is, shards that
//! merge back into exactly the unsharded output, and input errors.

use std::path::PathBuf;
use std::process::{Command, Output};

fn picsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_picsim"))
        .args(args)
        .output()
        .expect("picsim runs")
}

fn ok(args: &[&str]) -> String {
    let o = picsim(args);
    assert!(
        o.status.success(),
        "picsim {args:?} failed: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    String::from_utf8(o.stdout).expect("utf-8 output")
}

/// A small sweep: 2 mazes x 4 seeds, at most 12 simulated seconds each,
/// with enough sensor noise that the seeds end differently (collisions at
/// different places, time limits).
const SMALL: &[&str] = &[
    "sweep",
    "--mazes",
    "m1,m2",
    "--seeds",
    "0..4",
    "--max-time",
    "12",
    "--noise",
    "300",
];

fn with(extra: &[&'static str]) -> Vec<&'static str> {
    SMALL.iter().chain(extra).copied().collect()
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("picsim-sweep-test-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn jobs_do_not_change_the_results() {
    let j1 = ok(&with(&["--json", "--jobs", "1"]));
    let j2 = ok(&with(&["--json", "--jobs", "2"]));
    let j3 = ok(&with(&["--json", "--jobs", "3"]));
    assert_eq!(j1, j2, "--jobs 1 and --jobs 2 differ");
    assert_eq!(j1, j3, "--jobs 1 and --jobs 3 differ");
    let v: serde_json::Value = serde_json::from_str(&j1).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 8);
    let keys: Vec<(String, u64)> = runs
        .iter()
        .map(|r| {
            (
                r["maze"].as_str().unwrap().to_string(),
                r["seed"].as_u64().unwrap(),
            )
        })
        .collect();
    let expected: Vec<(String, u64)> = ["m1", "m2"]
        .iter()
        .flat_map(|m| (0..4).map(move |s| (m.to_string(), s)))
        .collect();
    assert_eq!(keys, expected, "runs in (maze, seed) order");
    for r in runs {
        let s = r["seconds"].as_f64().unwrap();
        assert!(s > 0.0 && s <= 12.0 + 1e-3, "max-time respected: {s}");
    }
    let details: std::collections::BTreeSet<&str> =
        runs.iter().map(|r| r["detail"].as_str().unwrap()).collect();
    assert!(details.len() >= 3, "the seeds matter: {details:?}");
    // One row per maze and the (all) row.
    let summary = v["summary"].as_array().unwrap();
    assert_eq!(summary.len(), 3);
    assert_eq!(summary[2]["maze"], "(all)");
    assert_eq!(summary[2]["runs"], 8);

    let t1 = ok(&with(&["--jobs", "1", "--runs"]));
    let t2 = ok(&with(&["--jobs", "2", "--runs"]));
    assert_eq!(t1, t2, "tables differ between --jobs 1 and 2");
    for m in ["m1 ", "m2 "] {
        assert!(t1.lines().any(|l| l.starts_with(m)), "a row for {m}:\n{t1}");
    }
}

#[test]
fn shards_merge_into_the_whole_sweep() {
    let whole_json = ok(&with(&["--json", "--jobs", "2"]));
    let whole_table = ok(&with(&["--jobs", "2"]));
    let mut files = Vec::new();
    for i in 1..=3 {
        let shard = format!("{i}/3");
        let shard: &'static str = Box::leak(shard.into_boxed_str());
        let text = ok(&with(&["--json", "--shard", shard, "--jobs", "1"]));
        let v: serde_json::Value = serde_json::from_str(&text).unwrap();
        let expected = if i == 3 { 2 } else { 3 };
        assert_eq!(
            v["runs"].as_array().unwrap().len(),
            expected,
            "shard {shard}"
        );
        let f = tmp(&format!("shard{i}.json"));
        std::fs::write(&f, text).unwrap();
        files.push(f.display().to_string());
    }
    // Any order of the files.
    let merged_json = ok(&["sweep", "merge", "--json", &files[2], &files[0], &files[1]]);
    assert_eq!(merged_json, whole_json);
    let merged_table = ok(&["sweep", "merge", &files[1], &files[2], &files[0]]);
    assert_eq!(merged_table, whole_table);

    // A missing shard and a repeated one are errors (exit 2).
    let o = picsim(&["sweep", "merge", &files[0], &files[1]]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("missing shard"));
    let o = picsim(&["sweep", "merge", &files[0], &files[0], &files[1], &files[2]]);
    assert_eq!(o.status.code(), Some(2));
    // A shard of another sweep.
    let other = ok(&[
        "sweep",
        "--mazes",
        "m1",
        "--seeds",
        "0..2",
        "--max-time",
        "1",
        "--json",
        "--shard",
        "2/3",
    ]);
    let f = tmp("other.json");
    std::fs::write(&f, other).unwrap();
    let o = picsim(&[
        "sweep",
        "merge",
        &files[0],
        &f.display().to_string(),
        &files[2],
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("different sweep"));
}

#[test]
fn bad_arguments_exit_2() {
    for args in [
        &["sweep", "--shard", "3/2"][..],
        &["sweep", "--shard", "0/2"],
        &["sweep", "--seeds", "5..5"],
        &["sweep", "--seeds", "x"],
        &["sweep", "--mazes", "nosuchmaze"],
        &["sweep", "--mazes", "m1,m1"],
        &["sweep", "--jobs", "0"],
        &["sweep", "--max-time", "-1"],
        &["sweep", "--firmware", "/nonexistent/fw.hex"],
    ] {
        let o = picsim(args);
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        assert!(o.stdout.is_empty(), "{args:?}");
    }
}

#[test]
fn throughput_goes_to_stderr_only() {
    let o = picsim(&[
        "sweep",
        "--mazes",
        "m2",
        "--seeds",
        "0..2",
        "--max-time",
        "1",
        "--jobs",
        "2",
    ]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("robot-s per wall-s"), "{err}");
    let out = String::from_utf8_lossy(&o.stdout);
    assert!(!out.contains("wall-s"), "{out}");
}

#[test]
fn bench_prints_its_rows() {
    let out = ok(&[
        "bench",
        "--cycles",
        "200000",
        "--repeat",
        "1",
        "--maze",
        "m2",
        "--no-gpsim",
    ]);
    for row in ["loop.asm ", "periph.asm ", "maze ", "firmware "] {
        // The CPU figure too: the emulating thread's clock measures even
        // these short runs.
        assert!(
            out.lines()
                .any(|l| l.starts_with(row) && l.contains("M/s wall") && l.contains("M/s cpu")),
            "no {row} row:\n{out}"
        );
    }
    assert!(out.contains("goal-reached"), "{out}");
    assert!(out.contains("gpsim: not run (--no-gpsim)"), "{out}");
    assert!(!out.contains("counters "), "{out}");
}

/// `--counters`: one row per program with its cycles, both rates and their
/// ratio (a figure, not a timed assertion: only its shape is checked).
#[test]
fn bench_counters_rows_give_both_rates() {
    let out = ok(&[
        "bench",
        "--cycles",
        "300000",
        "--repeat",
        "1",
        "--maze",
        "m2",
        "--no-gpsim",
        "--counters",
    ]);
    for name in ["loop.asm", "periph.asm", "firmware"] {
        let row = out
            .lines()
            .find(|l| l.starts_with(&format!("counters {name}: 300000 cycles: ")))
            .unwrap_or_else(|| panic!("no counters row for {name}:\n{out}"));
        let nums: Vec<f64> = row
            .split(|c: char| !(c.is_ascii_digit() || c == '.'))
            .filter_map(|t| t.parse().ok())
            .collect();
        // 300000, free M/s, counted M/s, ratio (the name's digits aside).
        let n = nums.len();
        let (free, counted, ratio) = (nums[n - 3], nums[n - 2], nums[n - 1]);
        assert!(free > 0.0 && counted > 0.0, "{row}");
        assert!(
            (free / counted - ratio).abs() < 0.01 * ratio + 0.006,
            "{row}"
        );
    }
}

/// `--jobs` is capped at the number of runs and of cores (a hundred
/// thousand threads once took minutes to start for two runs), with a note
/// on stderr; the results are those of any other `--jobs`.
#[test]
fn jobs_are_capped_at_runs_and_cores() {
    let o = picsim(&[
        "sweep",
        "--seeds",
        "0..2",
        "--max-time",
        "0.5",
        "--json",
        "--jobs",
        "100000",
    ]);
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{err}");
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let note = format!(
        "picsim: note: --jobs 100000 capped at {} (2 runs, {cores} core{})",
        cores.min(2),
        if cores == 1 { "" } else { "s" }
    );
    assert_eq!(
        err.lines()
            .filter(|l| l.contains("note:"))
            .collect::<Vec<_>>(),
        [note.as_str()],
        "{err}"
    );
    assert!(err.contains(&format!(", {} jobs", cores.min(2))), "{err}");
    let one = ok(&[
        "sweep",
        "--seeds",
        "0..2",
        "--max-time",
        "0.5",
        "--json",
        "--jobs",
        "1",
    ]);
    assert_eq!(String::from_utf8(o.stdout).unwrap(), one);
}

/// `data-success` of the plot's cell (row, maze).
fn cell(svg: &str, row: &str, maze: &str) -> String {
    let key = format!(r#"data-row="{row}" data-maze="{maze}" "#);
    let l = svg
        .lines()
        .find(|l| l.contains(&key))
        .unwrap_or_else(|| panic!("no cell {row} / {maze}:\n{svg}"));
    let at = l.find("data-success=\"").unwrap() + 14;
    l[at..at + l[at..].find('"').unwrap()].to_string()
}

#[test]
fn per_maze_plot_holds_each_sweeps_rates() {
    let svg = tmp("sweep.svg");
    let svg_arg: &'static str = Box::leak(svg.display().to_string().into_boxed_str());
    let json = ok(&with(&["--json", "--jobs", "2", "--svg", svg_arg]));
    let one = std::fs::read_to_string(&svg).unwrap();
    let v: serde_json::Value = serde_json::from_str(&json).unwrap();
    // One row (built-in, 300 mV); every maze's cell is its summary rate.
    for s in v["summary"].as_array().unwrap().iter().take(2) {
        let m = s["maze"].as_str().unwrap();
        let rate = format!("{:.3}", s["success_rate"].as_f64().unwrap());
        assert_eq!(cell(&one, "built-in, 300 mV", m), rate, "{m}");
    }
    assert_eq!(one.matches("data-maze=").count(), 2);
    // A second sweep in which 3 of m1's 4 runs succeed: `sweep plot` puts
    // the two side by side, one row each, the rates recomputed from the runs.
    let mut b = v.clone();
    b["config"]["firmware"] = "variant robust".into();
    for k in 0..3 {
        b["runs"][k]["failure"] = serde_json::Value::Null;
    }
    b["runs"][4]["failure"] = "collision".into();
    let (fa, fb) = (tmp("a.json"), tmp("b.json"));
    std::fs::write(&fa, &json).unwrap();
    std::fs::write(&fb, b.to_string()).unwrap();
    let (fa, fb) = (fa.display().to_string(), fb.display().to_string());
    let two = ok(&["sweep", "plot", &fa, &fb]);
    assert_eq!(two, ok(&["sweep", "plot", &fa, &fb]), "deterministic");
    assert_eq!(two.matches("data-maze=").count(), 4);
    assert_eq!(cell(&two, "robust, 300 mV", "m1"), "0.750");
    assert_eq!(
        cell(&two, "built-in, 300 mV", "m1"),
        cell(&one, "built-in, 300 mV", "m1")
    );
    let rows: Vec<usize> = ["built-in, 300 mV", "robust, 300 mV"]
        .iter()
        .map(|r| two.find(&format!(r#"data-row="{r}""#)).unwrap())
        .collect();
    assert!(rows[0] < rows[1], "rows in file order");
    // The same sweep twice: the rows are told apart by file name.
    let same = ok(&["sweep", "plot", &fa, &fa]);
    assert_eq!(
        same.matches(r#"data-row="built-in, 300 mV (a.json)" data-maze="#)
            .count(),
        4
    );
    // `merge --svg` of the whole sweep as one shard is the sweep's plot.
    let merged = tmp("merged.svg");
    ok(&[
        "sweep",
        "merge",
        &fa,
        "--svg",
        &merged.display().to_string(),
    ]);
    assert_eq!(std::fs::read_to_string(&merged).unwrap(), one);
    // A file that is not a sweep: exit 2, one line naming it, no SVG.
    let bad = tmp("bad.json");
    std::fs::write(&bad, "{}").unwrap();
    let o = picsim(&["sweep", "plot", &fa, &bad.display().to_string()]);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    assert!(String::from_utf8_lossy(&o.stderr).contains("bad.json: not a picsim sweep JSON"));
    let nowhere = tmp("no-such-dir/x.svg");
    let o = picsim(&[
        "sweep",
        "merge",
        &fa,
        "--svg",
        &nowhere.display().to_string(),
    ]);
    assert_eq!(o.status.code(), Some(2));
}
