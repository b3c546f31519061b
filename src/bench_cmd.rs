//! `picsim bench`: emulated instruction cycles per second on the core
//! benchmark (benches/data/loop.hex, a copy of shared/bench/loop.asm), the
//! peripheral benchmark (periph.hex: TMR0 interrupt, TMR1, ADC) and a whole
//! maze run (the default firmware in m1 with every device of the board);
//! and, when `gpsim` is on the PATH, gpsim's speed on the same images and
//! the ratio. It prints figures and asserts nothing about time.
//!
//! Timing: each picsim figure is the best of `--repeat` runs. gpsim is run
//! twice per image, for N and 2N cycles, and its rate is N divided by the
//! difference of the two times, which removes its start-up (loading the
//! processor model and the HEX). Both wall time and, on Linux, CPU time
//! (from /proc: this process's own for picsim, the waited-for children's for
//! gpsim) are measured; the ratio uses CPU time when it is available, as it
//! is less disturbed by other load on the machine.
//!
//! gpsim has no robot world: for the maze row it runs the same firmware
//! image on the bare chip (inputs floating) for the maze run's cycle count,
//! so that ratio compares the core and on-chip peripherals on the same code,
//! not the world models.

use std::process::{Command, ExitCode, Stdio};
use std::time::Instant;

use picsim_emulator::image::Image;
use picsim_emulator::loader::load_hex;
use picsim_emulator::{Mcu, McuOptions};
use picsim_peripherals::{builtin_maze, Board, Simulation};

use crate::chip::McuChip;
use crate::error::CliError;
use crate::out::outln;

/// Shortest CPU time that is reported (/proc counts in 10 ms ticks).
const MIN_CPU_S: f64 = 0.25;

const LOOP_HEX: &str = include_str!("../benches/data/loop.hex");
const PERIPH_HEX: &str = include_str!("../benches/data/periph.hex");

/// `picsim bench` options.
#[derive(clap::Args, Debug)]
pub struct BenchArgs {
    /// Cycles for loop.hex and periph.hex.
    #[arg(long, default_value = "100000000", value_parser = crate::args::number)]
    cycles: u64,
    /// Built-in maze of the maze row.
    #[arg(long, default_value = "m1")]
    maze: String,
    /// Runs per picsim figure (the best is kept).
    #[arg(long, default_value = "3")]
    repeat: u32,
    /// Do not run gpsim even when it is installed.
    #[arg(long)]
    no_gpsim: bool,
    /// The gpsim executable.
    #[arg(long, default_value = "gpsim")]
    gpsim: String,
    /// Also time these scenarios (`picsim test` files) on their boards,
    /// each next to its firmware on the bare chip for as many cycles, with
    /// the board's input replayed and idle.
    #[arg(long, value_name = "FILE")]
    scenario: Vec<std::path::PathBuf>,
    /// Also time loop.hex, periph.hex and the built-in firmware with the
    /// coverage/profile counters attached (what `--coverage`, `--profile`
    /// and `budget` run), each next to its free run.
    #[arg(long)]
    counters: bool,
}

/// A duration measured both ways.
#[derive(Clone, Copy, Debug)]
struct Took {
    wall: f64,
    cpu: Option<f64>,
    /// `cpu` is counted in 10 ms clock ticks (/proc, for gpsim's process),
    /// not by the thread's nanosecond clock.
    ticks: bool,
}

impl Took {
    fn best(self, o: Took) -> Took {
        Took {
            wall: self.wall.min(o.wall),
            cpu: match (self.cpu, o.cpu) {
                (Some(a), Some(b)) => Some(a.min(b)),
                _ => None,
            },
            ticks: self.ticks || o.ticks,
        }
    }

    /// CPU time when known and, counted in clock ticks, long enough to be
    /// read to a few per cent; else wall time.
    fn time(&self) -> f64 {
        self.cpu_long().unwrap_or(self.wall)
    }

    fn cpu_long(&self) -> Option<f64> {
        self.cpu
            .filter(|c| *c > 0.0 && (!self.ticks || *c >= MIN_CPU_S))
    }
}

/// (own user+sys, waited-for children's user+sys) in seconds, from
/// /proc/self/stat; `None` off Linux.
pub(crate) fn cpu_times() -> Option<(f64, f64)> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name (which is in parentheses).
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    // rest[0] is field 3 (state); utime is field 14, stime 15, cutime 16, cstime 17.
    let get = |n: usize| f.get(n - 3).and_then(|s| s.parse::<f64>().ok());
    // Clock ticks per second: 100 on every Linux configuration in use.
    let tick = 100.0;
    Some(((get(14)? + get(15)?) / tick, (get(16)? + get(17)?) / tick))
}

/// `f()` and the CPU time this thread spent in it (s; nanosecond clock, so
/// a run of milliseconds is measured to well under a per cent, and other
/// processes' load does not count).
fn thread_time<T>(f: impl FnOnce() -> T) -> (T, f64) {
    let t = cpu_time::ThreadTime::now();
    let r = f();
    (r, t.elapsed().as_secs_f64())
}

/// `f()` timed by the wall clock and by CPU time: this thread's (the
/// emulator runs on it), or with `children` the user+sys of the child
/// processes waited for meanwhile (gpsim).
fn measure<T>(f: impl FnOnce() -> T, children: bool) -> (T, Took) {
    let c0 = cpu_times();
    let t = Instant::now();
    let (r, thread) = thread_time(f);
    let wall = t.elapsed().as_secs_f64();
    let c1 = cpu_times();
    let cpu = if children {
        c0.zip(c1).map(|(a, b)| b.1 - a.1)
    } else {
        Some(thread)
    };
    (
        r,
        Took {
            wall,
            cpu,
            ticks: children,
        },
    )
}

fn bare(image: &Image, cycles: u64, repeat: u32) -> (u64, Took) {
    let mut best: Option<Took> = None;
    let mut done = 0;
    for _ in 0..repeat.max(1) {
        let mut mcu = Mcu::new(image, McuOptions::default());
        let (_, took) = measure(|| mcu.run_until(cycles), false);
        done = mcu.cycle();
        best = Some(best.map_or(took, |b| b.best(took)));
    }
    (done, best.expect("at least one run"))
}

/// The counters' cost on `image` for `cycles`: (free-run rate, counted
/// rate) in cycles per second of thread CPU time, the best of `repeat`
/// interleaved pairs (so the machine's other load weighs on both alike).
fn counted_pair(image: &Image, cycles: u64, repeat: u32) -> (f64, f64) {
    let (mut free, mut counted) = (0.0f64, 0.0f64);
    for _ in 0..repeat.max(1) {
        let mut mcu = Mcu::new(image, McuOptions::default());
        let (_, t) = thread_time(|| mcu.run_until(cycles));
        free = free.max(mcu.cycle() as f64 / t);
        let mut mcu = Mcu::new(image, McuOptions::default());
        mcu.enable_profile();
        let (_, t) = thread_time(|| mcu.run_until(cycles));
        counted = counted.max(mcu.cycle() as f64 / t);
    }
    (free, counted)
}

fn maze_run(image: &Image, maze: &str, repeat: u32) -> Result<(u64, f64, String, Took), CliError> {
    let mut best: Option<Took> = None;
    let mut out = (0, 0.0, String::new());
    for _ in 0..repeat.max(1) {
        let m = builtin_maze(maze)
            .ok_or_else(|| CliError::Usage(format!("--maze: '{maze}' is not a built-in maze")))??;
        let board = Board::default();
        let mcu = crate::world::board_mcu(image, &board);
        let mut sim = Simulation::new(McuChip::new(mcu), board, m, 0)?;
        sim.set_recording(false);
        let (s, took) = measure(|| sim.run(), false);
        out = (s.cycles, s.seconds, s.outcome.to_string());
        best = Some(best.map_or(took, |b| b.best(took)));
    }
    Ok((out.0, out.1, out.2, best.expect("at least one run")))
}

fn gpsim_available(exe: &str) -> bool {
    Command::new(exe)
        .arg("--version")
        .stdin(Stdio::null())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .status()
        .map(|s| s.success())
        .unwrap_or(false)
}

/// Time gpsim running `hex` for `cycles` cycles (start-up included).
fn gpsim_once(exe: &str, dir: &std::path::Path, hex: &str, cycles: u64) -> Result<Took, String> {
    let hex_path = dir.join("image.hex");
    let script = dir.join("bench.stc");
    std::fs::write(&hex_path, hex).map_err(|e| e.to_string())?;
    std::fs::write(
        &script,
        format!(
            "processor p16f877a\nload {}\nbreak c {cycles}\nrun\nquit\n",
            hex_path.display()
        ),
    )
    .map_err(|e| e.to_string())?;
    let (out, took) = measure(
        || {
            Command::new(exe)
                .arg("-i")
                .arg("-c")
                .arg(&script)
                .stdin(Stdio::null())
                .output()
        },
        true,
    );
    let out = out.map_err(|e| e.to_string())?;
    let text = String::from_utf8_lossy(&out.stdout);
    if !text.contains("cycle break") {
        return Err(format!(
            "gpsim did not reach the cycle break ({})",
            text.lines().last().unwrap_or("no output")
        ));
    }
    Ok(took)
}

/// gpsim's cycles per second on `hex`: N / (t(2N) - t(N)).
fn gpsim_rate(exe: &str, hex: &str, cycles: u64) -> Result<f64, String> {
    // An unpredictable name, created 0700: nothing planted in it is followed.
    let tmp = crate::output::TempDir::new("picsim-bench-").map_err(|e| e.to_string())?;
    let dir = tmp.path();
    let r = (|| {
        let a = gpsim_once(exe, dir, hex, cycles)?;
        let b = gpsim_once(exe, dir, hex, 2 * cycles)?;
        let dt = b.time() - a.time();
        if dt <= 0.0 {
            return Err("gpsim timings too short to difference".into());
        }
        Ok(cycles as f64 / dt)
    })();
    drop(tmp);
    r
}

struct Row {
    name: &'static str,
    cycles: u64,
    took: Took,
    hex: String,
    note: String,
}

/// Wall time to gather per scenario figure, at least (s): a scenario run
/// lasts milliseconds, so it is repeated.
const SCENARIO_WALL_S: f64 = 0.5;

/// For each scenario: its runs on its board (repeated to about half a
/// second, fresh board each time) against the same firmware on the bare
/// chip for the same cycles, in emulated cycles per second of the thread's
/// CPU time;
/// the best of `repeat` such measurements each. The bare chip runs twice
/// beside each board run:
/// idle (no input at all: a firmware waiting for input sits in its poll
/// loop) and replaying the board's input changes (`chip::replay`: the same
/// instructions as on the board, so the ratio is the board's own cost).
fn scenario_rows(paths: &[std::path::PathBuf], repeat: u32) -> Result<Vec<String>, CliError> {
    let mut rows = Vec::new();
    for path in paths {
        let (mcu, once) = crate::test_cmd::bench_case(path)?;
        let (end, first) = measure(|| once(McuChip::recording(mcu)), false);
        let (cycles, passed) = (end.cycle, end.passed);
        let state = crate::chip::state_bytes(end.chip());
        let log = end.log.clone();
        let runs = ((SCENARIO_WALL_S / first.wall.max(1e-6)).ceil() as u32).clamp(1, 100_000);
        let rate = |wall: f64| cycles as f64 * f64::from(runs) / wall;
        let (mut board, mut idle, mut replayed) = (0.0f64, 0.0f64, 0.0f64);
        let mut same = true;
        for _ in 0..repeat.max(1) {
            // The three kinds of run interleaved, so that the machine's other
            // load weighs on each alike.
            let (mut wall_board, mut wall_idle, mut wall_replay) = (0.0, 0.0, 0.0);
            for _ in 0..runs {
                let (mcu, once) = crate::test_cmd::bench_case(path)?;
                let (done, took) = thread_time(|| once(McuChip::new(mcu)));
                wall_board += took;
                drop(done);
                let (mut mcu, _) = crate::test_cmd::bench_case(path)?;
                wall_idle += thread_time(|| mcu.run_until(cycles)).1;
                let (mut mcu, _) = crate::test_cmd::bench_case(path)?;
                wall_replay += thread_time(|| crate::chip::replay(&mut mcu, &log, cycles)).1;
                same &= crate::chip::state_bytes(&mcu) == state;
            }
            board = board.max(rate(wall_board));
            idle = idle.max(rate(wall_idle));
            replayed = replayed.max(rate(wall_replay));
        }
        rows.push(format!(
            "scenario {}: {cycles} cycles x {runs} runs: {:.1} M/s on its board; bare: {:.1} M/s \
             with its input replayed ({:.0}%), {:.1} M/s idle ({:.0}%){}{}",
            path.display(),
            board / 1e6,
            replayed / 1e6,
            100.0 * board / replayed,
            idle / 1e6,
            100.0 * board / idle,
            if passed { "" } else { " (the scenario FAILED)" },
            if same {
                ""
            } else {
                " (the replay ended elsewhere)"
            }
        ));
    }
    Ok(rows)
}

fn mcps(cycles: u64, t: f64) -> f64 {
    cycles as f64 / t / 1e6
}

/// Run the benchmark and print the figures.
pub fn run(a: &BenchArgs) -> Result<ExitCode, CliError> {
    let cycles = a.cycles;
    let loop_img = load_hex("loop.hex", LOOP_HEX)?;
    let periph_img = load_hex("periph.hex", PERIPH_HEX)?;
    let fw = picsim_firmware_asm::firmware::build_default()?;
    let mut rows = Vec::new();
    let (c, t) = bare(&loop_img, cycles, a.repeat);
    rows.push(Row {
        name: "loop.asm",
        cycles: c,
        took: t,
        hex: LOOP_HEX.into(),
        note: "core only".into(),
    });
    let (c, t) = bare(&periph_img, cycles, a.repeat);
    rows.push(Row {
        name: "periph.asm",
        cycles: c,
        took: t,
        hex: PERIPH_HEX.into(),
        note: "TMR0 IRQ, TMR1, ADC".into(),
    });
    let (c, secs, outcome, t) = maze_run(&fw.image, &a.maze, a.repeat)?;
    rows.push(Row {
        name: "maze",
        cycles: c,
        took: t,
        hex: fw.hex.clone(),
        note: format!(
            "default firmware in {}, all devices: {outcome} after {secs:.3} simulated s, {:.1} robot-s per wall-s",
            a.maze,
            secs / t.wall
        ),
    });
    // The same firmware on the bare chip for as many cycles: what the world
    // costs next to the chip.
    let (c, t) = bare(&fw.image, c, a.repeat);
    rows.push(Row {
        name: "firmware",
        cycles: c,
        took: t,
        hex: fw.hex.clone(),
        note: "the maze row's firmware on the bare chip, no world".into(),
    });
    let scenarios = scenario_rows(&a.scenario, a.repeat)?;
    let gpsim = !a.no_gpsim && gpsim_available(&a.gpsim);
    outln!(
        "picsim bench: emulated instruction cycles per second (best of {}; \
         cpu = CPU time of the emulating thread)",
        a.repeat.max(1)
    )?;
    for r in &rows {
        let cpu = r
            .took
            .cpu_long()
            .map(|c| format!("{:>8.1} M/s cpu", mcps(r.cycles, c)))
            .unwrap_or_else(|| "       - cpu".into());
        outln!(
            "{:<11} {:>11} cycles  {:>8.3} s wall  {:>8.1} M/s wall  {cpu}  ({})",
            r.name,
            r.cycles,
            r.took.wall,
            mcps(r.cycles, r.took.wall),
            r.note
        )?;
    }
    for r in &scenarios {
        outln!("{r}")?;
    }
    if a.counters {
        // The firmware for 50 M cycles: its first scan and drive steps.
        for (name, image, n) in [
            ("loop.asm", &loop_img, cycles),
            ("periph.asm", &periph_img, cycles),
            ("firmware", &fw.image, cycles.min(50_000_000)),
        ] {
            let (free, counted) = counted_pair(image, n, a.repeat);
            outln!(
                "counters {name}: {n} cycles: {:.1} M/s free, {:.1} M/s counted ({:.2}x the time; thread cpu)",
                free / 1e6,
                counted / 1e6,
                free / counted
            )?;
        }
    }
    if !gpsim {
        outln!(
            "gpsim: not run ({})",
            if a.no_gpsim {
                "--no-gpsim"
            } else {
                "not installed"
            }
        )?;
        return Ok(ExitCode::SUCCESS);
    }
    outln!(
        "gpsim (same images; N / (t(2N) - t(N)), cpu time of the gpsim process when known; \
         the maze image runs on gpsim's bare chip, without the world):"
    )?;
    // (The firmware row is the maze row's image on the bare chip: one gpsim
    // measurement of that image serves both rows, and the firmware row's
    // ratio is the like-for-like one.)
    let mut maze_rate = None;
    for r in rows.iter().filter(|r| r.name != "firmware") {
        // gpsim is slower: a tenth of picsim's cycles (at least 20 M, about
        // half a second, so 10 ms CPU ticks are a few per cent) keeps the
        // measurement to seconds.
        let n = (r.cycles / 10).max(20_000_000);
        match gpsim_rate(&a.gpsim, &r.hex, n) {
            Ok(rate) => {
                let ours = r.cycles as f64 / r.took.time();
                outln!(
                    "{:<11} gpsim {:>8.1} M/s   picsim/gpsim = {:.1}x",
                    r.name,
                    rate / 1e6,
                    ours / rate
                )?;
                if r.name == "maze" {
                    maze_rate = Some(rate);
                }
            }
            Err(e) => outln!("{:<11} gpsim failed: {e}", r.name)?,
        }
    }
    if let (Some(rate), Some(r)) = (maze_rate, rows.iter().find(|r| r.name == "firmware")) {
        let ours = r.cycles as f64 / r.took.time();
        outln!(
            "{:<11} gpsim {:>8.1} M/s   picsim/gpsim = {:.1}x  (the maze row's gpsim run; both bare chips)",
            r.name,
            rate / 1e6,
            ours / rate
        )?;
    }
    Ok(ExitCode::SUCCESS)
}
