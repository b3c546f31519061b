//! Golden event traces (`traces/*.trace`) and the run outputs (VCD, SVG,
//! instruction-trace window).
//!
//! Each scenario runs `picsim run ... --trace NEW` and compares NEW with
//! `traces/NAME.trace` byte for byte. On a difference the test fails with
//! `picsim trace diff`'s report (the first diverging event, the shift) and
//! leaves NEW under the target directory. Re-record every golden trace with
//!
//! ```text
//! PICSIM_BLESS=1 cargo test -p picsim --test cli golden::
//! ```

use std::path::{Path, PathBuf};
use std::process::Command;

use picsim_firmware_asm::asm::{self, AsmOptions};

const BIN: &str = env!("CARGO_BIN_EXE_picsim");

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

fn out_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("golden");
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// Assemble a test firmware to an ELF under the target directory.
fn test_firmware(name: &str, defines: &[(&str, &str)]) -> PathBuf {
    let src = root().join("tests/firmware").join(format!("{name}.asm"));
    let opts = AsmOptions {
        defines: defines
            .iter()
            .map(|(a, b)| (a.to_string(), b.to_string()))
            .collect(),
        ..AsmOptions::default()
    };
    let a = asm::assemble_file(&src, &opts).unwrap_or_else(|e| panic!("{name}: {e}"));
    let mut tag = String::from(name);
    for (k, v) in defines {
        tag.push_str(&format!("-{k}{}", v.trim_start_matches('.')));
    }
    let elf = out_dir().join(format!("{tag}.elf"));
    std::fs::write(&elf, asm::to_elf(&a.image)).unwrap();
    elf
}

fn picsim(args: &[&str]) -> std::process::Output {
    Command::new(BIN).args(args).output().unwrap()
}

/// Run one scenario, write its trace to `new`.
fn record(firmware: Option<&Path>, maze: &str, extra: &[&str], new: &Path) {
    let mut args: Vec<String> = vec!["run".into()];
    if let Some(f) = firmware {
        args.push(f.display().to_string());
    }
    args.extend(["--maze".into(), maze.into(), "--trace".into()]);
    args.push(new.display().to_string());
    args.extend(extra.iter().map(|s| s.to_string()));
    let argv: Vec<&str> = args.iter().map(String::as_str).collect();
    let o = picsim(&argv);
    assert!(
        o.status.code() == Some(0) || o.status.code() == Some(1),
        "picsim {argv:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
}

/// A trace without its `# picsim=VERSION` header line: which build wrote
/// it is not part of what is compared.
fn without_version(t: &[u8]) -> Vec<u8> {
    t.split_inclusive(|&b| b == b'\n')
        .filter(|l| !l.starts_with(b"# picsim="))
        .flatten()
        .copied()
        .collect()
}

/// Compare `new` with the golden trace `name` (or bless it).
fn check(name: &str, new: &Path) {
    let golden = root().join("traces").join(format!("{name}.trace"));
    if std::env::var_os("PICSIM_BLESS").is_some_and(|v| v != "0") {
        std::fs::copy(new, &golden).unwrap();
        return;
    }
    let Ok(want) = std::fs::read(&golden) else {
        panic!(
            "{}: no golden trace; record it with `PICSIM_BLESS=1 cargo test -p picsim --test cli golden::` (new trace: {})",
            golden.display(),
            new.display()
        );
    };
    let got = std::fs::read(new).unwrap();
    if without_version(&want) != without_version(&got) {
        let o = picsim(&[
            "trace",
            "diff",
            &golden.display().to_string(),
            &new.display().to_string(),
        ]);
        panic!(
            "{name}: the trace differs from {} (new trace kept at {}; bless with PICSIM_BLESS=1 cargo test -p picsim --test cli golden::)\n{}{}",
            golden.display(),
            new.display(),
            String::from_utf8_lossy(&o.stdout),
            String::from_utf8_lossy(&o.stderr)
        );
    }
}

fn maze_scenario(maze: &str) {
    let name = format!("default-{maze}");
    let new = out_dir().join(format!("{name}.trace"));
    record(None, maze, &[], &new);
    check(&name, &new);
}

#[test]
fn golden_default_m1() {
    maze_scenario("m1");
}

#[test]
fn golden_default_m2() {
    maze_scenario("m2");
}

#[test]
fn golden_default_m3() {
    maze_scenario("m3");
}

#[test]
fn golden_default_m4() {
    maze_scenario("m4");
}

#[test]
fn golden_default_m5() {
    maze_scenario("m5");
}

#[test]
fn golden_drive_servo_m2() {
    let fw = test_firmware("drive_servo", &[]);
    let new = out_dir().join("drive_servo-m2.trace");
    record(Some(&fw), "m2", &["--max-time", "30"], &new);
    check("drive_servo-m2", &new);
}

#[test]
fn golden_drive_servo_m1_calls() {
    let fw = test_firmware("drive_servo", &[]);
    let new = out_dir().join("drive_servo-m1.trace");
    record(
        Some(&fw),
        "m1",
        &["--max-time", "30", "--trace-calls", "hex_digit,uart_tx"],
        &new,
    );
    let text = std::fs::read_to_string(&new).unwrap();
    assert!(text.contains(" call uart_tx depth=1\n"), "{text}");
    assert!(text.contains(" return uart_tx\n"));
    assert!(text.contains(" outcome collision"));
    check("drive_servo-m1", &new);
}

/// One changed constant (the steps per frame) makes the comparison fail,
/// naming the first diverging event.
#[test]
fn a_changed_constant_names_the_first_diverging_event() {
    let golden = root().join("traces/drive_servo-m2.trace");
    if !golden.exists() {
        return; // not blessed yet: golden_drive_servo_m2 reports it
    }
    let fw = test_firmware("drive_servo", &[("STEPS", ".8")]);
    let new = out_dir().join("drive_servo-m2-steps8.trace");
    record(Some(&fw), "m2", &["--max-time", "30"], &new);
    let o = picsim(&[
        "trace",
        "diff",
        &golden.display().to_string(),
        &new.display().to_string(),
    ]);
    let report = String::from_utf8_lossy(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{report}");
    assert!(
        report.contains("header: A \"# firmware: drive_servo.elf"),
        "{report}"
    );
    let first = report
        .lines()
        .skip_while(|l| !l.starts_with("first divergence"))
        .collect::<Vec<_>>();
    assert!(!first.is_empty(), "{report}");
    // The first event that differs is the drive's step run.
    assert!(
        first
            .iter()
            .any(|l| l.starts_with("  A ") && l.contains(" steps drive ")),
        "{report}"
    );
    assert!(
        first.iter().any(|l| l.contains("what: 'steps' differs")),
        "{report}"
    );
}

#[test]
fn traces_are_byte_identical_run_to_run() {
    let fw = test_firmware("drive_servo", &[]);
    let a = out_dir().join("again-a.trace");
    let b = out_dir().join("again-b.trace");
    record(Some(&fw), "m1", &["--max-time", "5", "--seed", "7"], &a);
    record(Some(&fw), "m1", &["--max-time", "5", "--seed", "7"], &b);
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

#[test]
fn instruction_trace_for_a_cycle_window_in_a_maze_run() {
    let fw = test_firmware("drive_servo", &[]);
    let insn = out_dir().join("window.insn");
    let o = picsim(&[
        "run",
        &fw.display().to_string(),
        "--maze",
        "m2",
        "--max-time",
        "2",
        "--trace-insn",
        &insn.display().to_string(),
        "--from",
        "1000000",
        "--to",
        "1000100",
    ]);
    assert!(o.status.code().is_some_and(|c| c <= 1), "{o:?}");
    let text = std::fs::read_to_string(&insn).unwrap();
    let recs: Vec<&str> = text.lines().filter(|l| !l.starts_with('#')).collect();
    assert!(recs.len() >= 50 && recs.len() <= 100, "{}", recs.len());
    for r in &recs {
        let c = u64::from_str_radix(&r[2..10], 16).unwrap();
        assert!((1_000_000..1_000_100).contains(&c), "{r}");
    }
}

#[test]
fn bad_outputs_are_one_line_errors_with_no_file_left() {
    let fw = test_firmware("drive_servo", &[]);
    let o = picsim(&[
        "run",
        &fw.display().to_string(),
        "--maze",
        "m2",
        "--trace",
        "/nonexistent-dir/x.trace",
    ]);
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("picsim: error: /nonexistent-dir/x.trace: cannot write"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
    let o = picsim(&["run", "--maze", "m2", "--trace-calls", "no_such_label"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("'no_such_label'"));
}

#[test]
fn vcd_parses_and_shows_pins_signals_and_the_robot() {
    let fw = test_firmware("drive_servo", &[]);
    let path = out_dir().join("drive_servo-m2.vcd");
    let o = picsim(&[
        "run",
        &fw.display().to_string(),
        "--maze",
        "m2",
        "--max-time",
        "3",
        "--vcd",
        &path.display().to_string(),
    ]);
    assert!(o.status.code().is_some_and(|c| c <= 1), "{o:?}");
    let f = std::io::BufReader::new(std::fs::File::open(&path).unwrap());
    let mut p = vcd::Parser::new(f);
    let h = p.parse_header().unwrap();
    assert_eq!(h.timescale, Some((100, vcd::TimescaleUnit::NS)));
    let id = |n: &str| {
        h.find_var(&["picsim", n])
            .unwrap_or_else(|| panic!("{n}"))
            .code
    };
    let (sensor_v, adc) = (id("sensor_v"), id("adc_result"));
    let (mut n_sensor, mut n_adc) = (0, 0);
    let (rb0, servo, go, y) = (
        id("RB0_drive_A"),
        id("RC2_servo"),
        id("GO_DONE"),
        id("robot_y_mm"),
    );
    let mut last_t = 0;
    let (mut n_rb0, mut n_servo, mut n_go) = (0, 0, 0);
    let mut ys = Vec::new();
    for cmd in p {
        match cmd.unwrap() {
            vcd::Command::Timestamp(t) => {
                assert!(t >= last_t, "time goes back: {t} < {last_t}");
                last_t = t;
            }
            vcd::Command::ChangeScalar(i, _) if i == rb0 => n_rb0 += 1,
            vcd::Command::ChangeScalar(i, _) if i == servo => n_servo += 1,
            vcd::Command::ChangeScalar(i, _) if i == go => n_go += 1,
            vcd::Command::ChangeReal(i, v) if i == y => ys.push(v),
            vcd::Command::ChangeReal(i, v) if i == sensor_v => {
                assert!((0.0..=5.0).contains(&v));
                n_sensor += 1;
            }
            vcd::Command::ChangeVector(i, v) if i == adc => {
                assert_eq!(v.len(), 10);
                n_adc += 1;
            }
            _ => {}
        }
    }
    // 3 s = 15 M cycles = 30 M units of 100 ns.
    assert!(last_t >= 29_000_000, "{last_t}");
    assert!(n_rb0 > 100, "{n_rb0}");
    assert!(n_servo > 200, "{n_servo}"); // 50 pulses/s, two edges each
    assert!(n_go >= 4, "{n_go}"); // GO set and cleared per conversion
    assert!(n_sensor >= 10 && n_adc >= 3, "{n_sensor} {n_adc}");
    assert!(ys.windows(2).all(|w| w[1] >= w[0]) && ys.last() > ys.first());
}

/// The SVG of m1 with the built-in firmware renders, and the path reaches
/// the goal.
#[test]
fn svg_of_m1_shows_the_path_reaching_the_goal() {
    let path = out_dir().join("default-m1.svg");
    let o = picsim(&["run", "--maze", "m1", "--svg", &path.display().to_string()]);
    assert_eq!(o.status.code(), Some(0), "{o:?}");
    let data = std::fs::read(&path).unwrap();
    let tree = resvg::usvg::Tree::from_data(&data, &resvg::usvg::Options::default()).unwrap();
    let size = tree.size().to_int_size();
    let mut pix = resvg::tiny_skia::Pixmap::new(size.width(), size.height()).unwrap();
    resvg::render(
        &tree,
        resvg::tiny_skia::Transform::default(),
        &mut pix.as_mut(),
    );
    // Kept beside the SVG for inspection.
    pix.save_png(out_dir().join("default-m1.png")).unwrap();
    let maze = picsim_peripherals::builtin_maze("m1").unwrap().unwrap();
    // The SVG's user unit is 1 mm, with a 20 mm margin, y up.
    let to_px = |x: f64, y: f64| ((x + 20.0) as i64, (maze.height - y + 20.0) as i64);
    let is_path = |px: i64, py: i64| {
        let Some(c) = pix.pixel(px as u32, py as u32) else {
            return false;
        };
        // The path colour #0050ff (premultiplied, opaque).
        c.blue() > 200 && c.red() < 60 && c.green() < 120 && c.alpha() == 255
    };
    let near = |x: f64, y: f64, r: i64| {
        let (cx, cy) = to_px(x, y);
        (-r..=r).any(|dx| (-r..=r).any(|dy| is_path(cx + dx, cy + dy)))
    };
    // Somewhere inside the goal box.
    let (g0, g1) = (maze.goal_min, maze.goal_max);
    let mut in_goal = false;
    let mut y = g0.y;
    while y <= g1.y && !in_goal {
        let mut x = g0.x;
        while x <= g1.x && !in_goal {
            in_goal = near(x, y, 0);
            x += 2.0;
        }
        y += 2.0;
    }
    assert!(in_goal, "no path pixel inside the goal box");
    // Near the start (the footprint centre is 50 mm ahead of the axle).
    let s = maze.start;
    let (hx, hy) = (s.heading.cos(), s.heading.sin());
    assert!(
        near(s.x + 50.0 * hx, s.y + 50.0 * hy, 4),
        "no path at the start"
    );
    // Half way along the first straight (1400 steps of 0.1089 mm).
    assert!(
        near(s.x + 126.0 * hx, s.y + 126.0 * hy, 4),
        "no path on the first straight"
    );
    // Away from the path (a wall corner outside the maze's corridors) it is not path colour.
    assert!(!near(1.0, 1.0, 2));
}
