//! Issue 21 end to end: generated mazes, the expected outcome of a maze,
//! realistic sweeps and their scoring, firmware variants. Small samples
//! only (a few short runs); the 200-maze tables are README figures.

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

fn tmp(name: &str) -> std::path::PathBuf {
    let dir = std::env::temp_dir().join(format!("picsim-research-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

#[test]
fn maze_gen_is_a_pure_function_of_its_options() {
    let a = ok(&["maze", "gen", "--seed", "11"]);
    assert_eq!(a, ok(&["maze", "gen", "--seed", "11"]));
    assert_ne!(a, ok(&["maze", "gen", "--seed", "12"]));
    assert!(a.contains("\nexpect goal\n"), "{a}");
    let d = ok(&[
        "maze",
        "gen",
        "--seed",
        "11",
        "--dead-ends",
        "all",
        "--corridor",
        "230",
    ]);
    assert!(d.contains("\nexpect stop "), "{d}");
    assert!(d.contains("corridor 230 mm"), "{d}");
    // Written atomically to a file, and the file runs as a maze.
    let f = tmp("g11.maze");
    ok(&["maze", "gen", "--seed", "11", "-o", f.to_str().unwrap()]);
    assert_eq!(std::fs::read_to_string(&f).unwrap(), a);
    let j = ok(&[
        "sweep",
        "--mazes",
        f.to_str().unwrap(),
        "--seeds",
        "0",
        "--ideal",
        "--max-time",
        "3",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&j).unwrap();
    assert_eq!(v["runs"][0]["expected"], "goal");
    assert_eq!(v["runs"][0]["failure"], "time-out");
}

#[test]
fn bad_generator_options_and_expect_lines_exit_2() {
    let o = picsim(&["maze", "gen", "--seed", "1", "--corridor", "90"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(o.stdout.is_empty());
    let f = tmp("bad-expect.maze");
    std::fs::write(
        &f,
        "size 1000 1000\nstart 500 100 90\ngoal 0 0 10 10\nexpect home\n",
    )
    .unwrap();
    let o = picsim(&["sweep", "--mazes", f.to_str().unwrap(), "--seeds", "0"]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("bad-expect.maze:4:8: `home` is not an outcome (goal, stop)"),
        "{err}"
    );
    let o = picsim(&["sweep", "--generate", "2", "--start-jitter", "5"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("--start-jitter"));
}

#[test]
fn realistic_sweeps_draw_a_unit_per_run_and_are_deterministic() {
    let args = [
        "sweep",
        "--generate",
        "2",
        "--seeds",
        "0..2",
        "--max-time",
        "6",
        "--start-jitter",
        "5,0.5",
        "--json",
    ];
    let j1 = ok(&[&args[..], &["--jobs", "1"]].concat());
    let j2 = ok(&[&args[..], &["--jobs", "2"]].concat());
    assert_eq!(j1, j2, "--jobs 1 and 2 differ");
    let v: serde_json::Value = serde_json::from_str(&j1).unwrap();
    let runs = v["runs"].as_array().unwrap();
    assert_eq!(runs.len(), 4);
    assert_eq!(runs[0]["maze"], "gen:0");
    let units: Vec<(f64, f64)> = runs
        .iter()
        .map(|r| {
            let u = r["sensor_unit"].as_array().unwrap();
            (u[0].as_f64().unwrap(), u[1].as_f64().unwrap())
        })
        .collect();
    for (g, o) in &units {
        assert!(
            (0.868..=1.133).contains(g) && (-0.15..=0.15).contains(o),
            "{g} {o}"
        );
    }
    assert_ne!(units[0], units[1], "seeds draw different units");
    assert_eq!(v["config"]["sensor"], "realistic");
    // Ideal: no unit drawn.
    let i = ok(&[
        "sweep",
        "--generate",
        "1",
        "--seeds",
        "0",
        "--max-time",
        "2",
        "--ideal",
        "--json",
    ]);
    let v: serde_json::Value = serde_json::from_str(&i).unwrap();
    assert!(v["runs"][0]["sensor_unit"].is_null());
}

#[test]
fn the_dead_end_is_scored_as_a_stop() {
    let t = ok(&[
        "sweep", "--mazes", "m3", "--seeds", "0", "--ideal", "--runs",
    ]);
    let row = t
        .lines()
        .find(|l| l.starts_with("m3 "))
        .expect("a row for m3");
    assert!(row.contains("stop") && row.contains("100.0%"), "{row}");
    assert!(t.contains("last 11111 X"), "{t}");
}

#[test]
fn ann_report_and_variant_builds() {
    let r = ok(&["ann", "report"]);
    assert!(
        r.contains("rules: S 16 L 8 R 4 X 4 of 32; Table 4.1 14/14"),
        "{r}"
    );
    assert!(
        r.contains("robust: S 16 L 8 R 4 X 4 of 32; Table 4.1 14/14"),
        "{r}"
    );
    let hex = tmp("rules.hex");
    let out = ok(&[
        "ann",
        "build",
        "--variant",
        "rules",
        "-o",
        hex.to_str().unwrap(),
    ]);
    assert!(out.starts_with("wrote "), "{out}");
    let th = tmp("th80.hex");
    ok(&[
        "ann",
        "build",
        "--threshold",
        "80",
        "-o",
        th.to_str().unwrap(),
    ]);
    let src = std::fs::read_to_string(th.with_extension("asm")).unwrap();
    assert!(src.contains("TH              equ     .80 "));
    // 4 hidden units: over the budget's program words, with a warning.
    let big = tmp("h4.hex");
    let o = picsim(&["ann", "build", "--hidden", "4", "-o", big.to_str().unwrap()]);
    assert!(o.status.success());
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.contains("exceed the budget's program_words = 1100"),
        "{err}"
    );
}

#[test]
fn paper_reproduces_section_5_deterministically() {
    let fig = tmp("fig51.svg");
    let a = ok(&["paper", "--svg", fig.to_str().unwrap()]);
    // 5.1: 1,400 steps for 6 in.
    assert!(
        a.contains("the first straight move of m1 is 1400 drive steps, the world moved 152.40 mm"),
        "{a}"
    );
    // 5.2: the 0° reading through the chip's ADC: 2.3 V at 10 cm is 117
    // (⌊2.3·1024/5⌋ >> 2 with the model's 2.30 V), th crossed at 130 mm.
    assert!(a.contains(" 100mm=117 "), "{a}");
    assert!(
        a.contains("th = 95: a wall between 44 and 130 mm along the beam reads >= th"),
        "{a}"
    );
    // 5.3: the paper's order.
    assert!(
        a.contains("servo targets +0, -45, -90, +0, +45, +90, +0\n"),
        "{a}"
    );
    // 5.4: ±45° collides in m1, ±60° (835 drive steps) reaches the goal.
    assert!(
        a.contains("+-60 deg (341 steering steps, 835 drive steps per 90 deg turn; the firmware has 835): goal-reached"),
        "{a}"
    );
    assert!(
        a.contains("+-45 deg (256 steering steps, 1443 drive steps): collision"),
        "{a}"
    );
    // 5.5: every row of Table 4.1, float, fixed point and firmware.
    assert!(a.contains("  00101       left           "), "{a}");
    assert!(a.contains("   00101 L\n"), "{a}");
    assert!(
        a.contains("picsim: float 14/14, fixed point 14/14, firmware 14/14"),
        "{a}"
    );
    // 5.6: m1's goal.
    assert!(
        a.contains("goal-reached in 64.4 s, 14 decisions (1 left, 1 right turns: SSSSLSSSSSRSSS)"),
        "{a}"
    );
    assert!(
        a.trim_end()
            .ends_with("summary: 5 of 6 sections agree with the paper (differs: 5.2)"),
        "{a}"
    );
    // The same bytes again; the figure is an SVG that renders.
    let svg = std::fs::read(&fig).unwrap();
    assert_eq!(ok(&["paper"]), a);
    let tree = resvg::usvg::Tree::from_data(&svg, &resvg::usvg::Options::default())
        .expect("Figure 5.1 parses as SVG");
    assert!(tree.size().width() > 600.0);
    assert_eq!(String::from_utf8_lossy(&svg).matches("<circle").count(), 36);
}

/// `picsim run --maze m1 --html F`, its bytes.
fn replay(maze: &str, name: &str) -> String {
    let f = tmp(name);
    let o = picsim(&["run", "--maze", maze, "--html", f.to_str().unwrap()]);
    assert!(o.status.code().is_some_and(|c| c <= 1), "{o:?}");
    std::fs::read_to_string(&f).unwrap()
}

#[test]
fn html_replay_is_self_contained_and_deterministic() {
    let a = replay("m1", "m1a.html");
    assert_eq!(a, replay("m1", "m1b.html"), "same run, same bytes");
    assert!(a.starts_with("<!DOCTYPE html>\n<html"));
    assert!(a.trim_end().ends_with("</html>"));
    for part in [
        "<svg id=\"view\"",
        "<script>",
        "id=\"play\"",
        "id=\"t\" type=\"range\"",
        "id=\"lcd\"",
        "id=\"uart\"",
        "id=\"ray\"",
        "id=\"robot\"",
    ] {
        assert!(a.contains(part), "{part}");
    }
    // Nothing from the network: no src/href attributes, and the only URL is
    // the SVG namespace.
    assert!(!a.contains(" src=") && !a.contains(" href="));
    let urls = a.matches("http").count();
    assert_eq!(urls, a.matches("http://www.w3.org/2000/svg").count());
    // 64.4 s at one frame per 40 ms; the robot moves; 14 decisions.
    let frames = a.split("\"frames\": [").nth(1).unwrap();
    let frames = &frames[..frames.find("\n],").unwrap()];
    let rows: Vec<Vec<&str>> = frames
        .split('[')
        .map(|r| r.trim_end_matches([',', '\n', ']']))
        .filter(|r| !r.is_empty())
        .map(|r| r.split(',').collect())
        .collect();
    assert!(rows.len() > 1600, "{} frames", rows.len());
    assert_eq!(rows[0][0], "0.000");
    assert!(rows.iter().all(|r| r.len() == 7));
    let last = &rows[rows.len() - 1];
    assert_ne!(rows[0][1..3], last[1..3], "the robot moved");
    let decisions = a.split("\"decisions\": [").nth(1).unwrap();
    let decisions = &decisions[..decisions.find("\n],").unwrap()];
    assert_eq!(decisions.matches("\n[").count(), 14);
    assert_eq!(decisions.matches(",\"L\",\"").count(), 1);
    assert_eq!(decisions.matches(",\"R\",\"").count(), 1);
    // The player itself under Node (when installed), with a stub DOM: it
    // runs to the end, and `#t=30` shows 30 s.
    let script = a.split("<script>\n").nth(1).unwrap();
    let script = &script[..script.find("</script>").unwrap()];
    let stub = r##"
const els = {};
function mk(id) { return { id, attrs: {}, style: {}, textContent: "", value: "0", max: "0",
  setAttribute(k, v) { this.attrs[k] = v; }, appendChild() {}, addEventListener() {} }; }
const document = { getElementById(id) { return els[id] || (els[id] = mk(id)); },
  createElementNS(ns, t) { return mk(t); }, body: mk("body") };
const location = { hash: "#t=30" };
function requestAnimationFrame() {}
"##;
    let js = tmp("player.js");
    std::fs::write(
        &js,
        format!("{stub}{script}\nconsole.log(els.pose.textContent + '|' + els.decision.textContent + '|' + document.body.attrs['data-ready']);\n"),
    )
    .unwrap();
    match Command::new("node").arg(&js).output() {
        Ok(o) => {
            let out = String::from_utf8_lossy(&o.stdout);
            assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
            assert!(out.starts_with("t=30.000 x="), "{out}");
            assert!(out.trim_end().ends_with("|10001 S|1"), "{out}");
        }
        Err(_) => eprintln!("note: node not installed: the player script is not run"),
    }
    // Headless Chromium: load it at two times, the shown pose differs and
    // no script error is logged.
    let Some(chrome) = ["chromium", "chromium-browser", "google-chrome"]
        .into_iter()
        .find(|c| Command::new(c).arg("--version").output().is_ok())
    else {
        eprintln!("note: chromium not installed: the headless load of the replay is skipped");
        return;
    };
    let file = tmp("m1a.html");
    let dom = |t: &str| {
        let o = Command::new(chrome)
            .args([
                "--headless",
                "--disable-gpu",
                "--no-sandbox",
                "--enable-logging=stderr",
                "--dump-dom",
                &format!("file://{}#t={t}", file.display()),
            ])
            .output()
            .expect("chromium runs");
        let err = String::from_utf8_lossy(&o.stderr).to_string();
        assert!(!err.contains("Uncaught"), "script error: {err}");
        let out = String::from_utf8_lossy(&o.stdout).to_string();
        assert!(out.contains("data-ready=\"1\""), "the player ran: {out}");
        let pose = out.split("<output id=\"pose\">").nth(1).unwrap_or("");
        pose[..pose.find('<').unwrap_or(0)].to_string()
    };
    let (p0, p1) = (dom("0"), dom("30"));
    assert!(p0.starts_with("t=0.000 "), "{p0}");
    assert!(p1.starts_with("t=30.000 "), "{p1}");
    let xy = |p: &str| p.split(' ').skip(1).take(2).collect::<Vec<_>>().join(" ");
    assert_ne!(xy(&p0), xy(&p1), "the robot moved between 0 and 30 s");
}

#[test]
fn held_out_mazes_from_the_documented_format() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/mazes");
    for m in ["heldout-right", "heldout-wide"] {
        let path = format!("{dir}/{m}.maze");
        let o = picsim(&["run", "--maze", &path]);
        let out = String::from_utf8_lossy(&o.stdout);
        assert_eq!(o.status.code(), Some(0), "{m}: {out}");
        assert!(out.contains("outcome:   goal-reached"), "{m}: {out}");
    }
    let t = ok(&[
        "sweep",
        "--mazes",
        &format!("{dir}/heldout-deadend.maze"),
        "--seeds",
        "0",
        "--ideal",
        "--runs",
    ]);
    let row = t
        .lines()
        .find(|l| l.contains("heldout-deadend.maze "))
        .expect("a row for the dead end");
    assert!(row.contains("stop") && row.contains("100.0%"), "{t}");
    assert!(t.contains("last 11111 X"), "{t}");
}

#[test]
fn robust_variant_turns_toward_the_side_that_reads_farther() {
    use picsim_firmware_asm::firmware::{RobotBench, SensorFn};
    use picsim_firmware_asm::variant;
    use std::sync::Arc;
    let img = variant::build_variant(&variant::robust()).unwrap().image;
    // Wall ahead near (2.4 V), neither side within th (bits 00100), one
    // side nearer than the other: the bits alone say "left".
    let first_line = |left_v: f64, right_v: f64| {
        let f: SensorFn = Arc::new(move |deg: f64| match deg.round() as i32 {
            0 => 2.4,
            -90 | -45 => left_v,
            45 | 90 => right_v,
            _ => 0.5,
        });
        let mut b = RobotBench::new(&img, f);
        let cps = b.cycles_per_second() as u64;
        b.run_lines(1, 5 * cps).first().cloned().unwrap_or_default()
    };
    assert_eq!(first_line(1.5, 0.6), "00100 R\r\n", "left nearer: right");
    assert_eq!(first_line(0.6, 1.5), "00100 L\r\n", "right nearer: left");
    assert_eq!(first_line(1.0, 1.0), "00100 L\r\n", "a tie turns left");
    // A bit pattern the rule turns right on (left wall within th): the
    // readings agree.
    assert_eq!(first_line(2.4, 0.6), "11100 R\r\n");
}

#[test]
fn success_table_sample_is_the_same_for_any_job_count() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/tools/success-table.sh");
    let run = |jobs: &str| {
        let out = tmp(&format!("table-jobs{jobs}"));
        let _ = std::fs::remove_dir_all(&out);
        let o = Command::new("sh")
            .args([script, "2", "rules robust", "0 30"])
            .env("PICSIM", env!("CARGO_BIN_EXE_picsim"))
            .env("OUT", &out)
            .env("JOBS", jobs)
            .output()
            .expect("sh runs");
        assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
        let svg = std::fs::read_to_string(out.join("success.svg")).unwrap();
        let mazes = std::fs::read_to_string(out.join("success-mazes.svg")).unwrap();
        (String::from_utf8(o.stdout).unwrap(), svg, mazes)
    };
    let (t1, s1, m1) = run("1");
    let (t2, s2, m2) = run("2");
    assert_eq!(t1, t2, "the table depends on --jobs");
    assert_eq!(s1, s2, "the plot depends on --jobs");
    assert_eq!(m1, m2, "the per-maze plot depends on --jobs");
    // The per-maze plot: a row per cell, a column per maze, and each row's
    // total is the table's success count.
    assert_eq!(m1.matches("data-maze=").count(), 4 * 2, "{m1}");
    for (row, line) in [
        "rules, 0 mV",
        "rules, 30 mV",
        "robust, 0 mV",
        "robust, 30 mV",
    ]
    .iter()
    .zip(t1.lines().filter(|l| l.starts_with("| `")))
    {
        let ok = line.split(" | ").nth(3).unwrap().split(' ').next().unwrap();
        assert!(
            m1.contains(&format!(r#"data-row="{row}" data-total="{ok}/2">"#)),
            "{row}: {ok}/2 in\n{m1}"
        );
    }
    let rows: Vec<&str> = t1.lines().filter(|l| l.starts_with("| `")).collect();
    assert_eq!(rows.len(), 4, "{t1}");
    assert!(rows[0].starts_with("| `rules` | 0 | 2 | "), "{t1}");
    assert!(rows[3].starts_with("| `robust` | 30 | 2 | "), "{t1}");
    assert_eq!(s1.matches("<polyline").count(), 2);
    assert!(resvg::usvg::Tree::from_data(s1.as_bytes(), &Default::default()).is_ok());
}

#[test]
fn robust_variant_sets_the_distance_to_the_wall_ahead_before_a_turn() {
    use picsim_firmware_asm::firmware::{decode_stepper, RobotBench, SensorFn};
    use picsim_firmware_asm::variant;
    use std::sync::Arc;
    let v = variant::robust();
    let a = v.align.clone().expect("the robust variant aligns");
    assert_eq!((a.low, a.high, a.steps, a.max), (114, 119, 28, 24));
    let src = variant::variant_source(&v).unwrap();
    assert_eq!(
        src.matches("        call    align           ; (variant)\n")
            .count(),
        2
    );
    assert!(src.contains("\n        call    ann_forward     ; -> ann_dec"));
    assert!(!src.contains("\ncall "), "an opcode in column 1");
    let img = variant::build_variant(&v).unwrap().image;
    // `00111` (left open): a left turn. The 0° reading never changes, so the
    // variant creeps (or backs off) its 24 moves of 28 steps, then turns.
    // (drive steps net, drive half-steps backwards) from the first line to
    // the second.
    let drive = |front_v: f64| {
        let f: SensorFn = Arc::new(move |deg: f64| match deg.round() as i32 {
            0 => front_v,
            -90 | -45 => 0.6,
            _ => 2.4,
        });
        let mut b = RobotBench::new(&img, f);
        let cps = b.cycles_per_second() as u64;
        let first = b.run_lines(1, 5 * cps);
        assert_eq!(first, ["00111 L\r\n"], "{front_v} V");
        let t = b.cycle();
        let lines = b.run_lines(2, 15 * cps);
        assert_eq!(lines.len(), 2, "{front_v} V: {lines:?}");
        let log: Vec<(u64, u8)> = b
            .coils()
            .iter()
            .filter(|&&(c, _)| c >= t)
            .map(|&(c, p)| (c, p & 0x0F))
            .collect();
        let r = decode_stepper(&log);
        (r.net_full_steps, r.half_backward)
    };
    // 2.3 V reads 117, in the band: the plain turn.
    assert_eq!(drive(2.3), (835, 0));
    // 2.4 V reads 122 (> 119): 24 back-offs first.
    assert_eq!(drive(2.4), (835 - 24 * 28, 2 * 24 * 28));
    // 1.9 V reads 97 (< 114, but >= th: the wall is ahead): 24 creeps.
    assert_eq!(drive(1.9), (835 + 24 * 28, 0));
}
