//! `picsim sweep`: every (maze, seed) combination of a sweep, in parallel
//! (rayon), summarised as one table row per maze; `--json` for machines;
//! `--shard I/N` for a deterministic slice of a big sweep, and
//! `picsim sweep merge FILE...` to put the shards' JSON back together;
//! `--svg FILE` (and `picsim sweep plot FILE...` for several sweeps side by
//! side) writes the per-maze success plot (`sweep_plot`).
//!
//! Determinism: each run is a pure function of (firmware, board, maze, seed,
//! max time), the results are sorted by (maze position on the command line,
//! seed) before anything is printed, and the table and the JSON hold no
//! wall-clock value. The throughput (simulated robot-seconds per wall second)
//! goes to stderr on its own labelled line. So the output is byte-identical
//! whatever `--jobs` is, and merging the shards of a sweep gives exactly the
//! output of the unsharded sweep.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::time::Instant;

use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};
use picsim_emulator::image::Image;

use picsim_peripherals::rng::SplitMix64;
use picsim_peripherals::{Board, Maze, Outcome, Pose, Simulation, Summary};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::chip::McuChip;
use crate::error::CliError;
use crate::input::{self, MAX_JSON};
use crate::out::{errln, out};
use crate::output::AtomicFile;

/// The JSON format tag; `merge` refuses anything else.
pub const FORMAT: &str = "picsim-sweep 1";

/// `picsim sweep ...` and `picsim sweep merge ...`.
#[derive(clap::Args, Debug)]
#[command(args_conflicts_with_subcommands = true)]
pub struct SweepArgs {
    #[command(subcommand)]
    sub: Option<SweepCommand>,
    #[command(flatten)]
    run: RunArgs,
}

#[derive(clap::Subcommand, Debug)]
enum SweepCommand {
    /// Merge the `--json` outputs of the shards of one sweep and print the
    /// table (or, with `--json`, the JSON of the whole sweep).
    Merge {
        /// The shards' JSON files (every shard exactly once).
        #[arg(required = true)]
        files: Vec<PathBuf>,
        /// Print the merged sweep as JSON.
        #[arg(long)]
        json: bool,
        /// Also write the per-maze success plot (SVG) to FILE.
        #[arg(long, value_name = "FILE")]
        svg: Option<PathBuf>,
    },
    /// Print the per-maze success plot (SVG) of several sweeps' `--json`
    /// outputs, one row per sweep (e.g. one per firmware variant and noise
    /// level), one column per maze.
    Plot {
        /// The sweeps' JSON files, one row each in this order.
        #[arg(required = true)]
        files: Vec<PathBuf>,
    },
}

#[derive(clap::Args, Debug)]
struct RunArgs {
    /// Comma-separated built-in maze names or maze files [default: m1, or
    /// none with --generate].
    #[arg(long)]
    mazes: Option<String>,
    /// Also run N generated mazes (`picsim maze gen`), named `gen:S` for
    /// maze seeds S = --generate-seed .. --generate-seed + N.
    #[arg(long, value_name = "N")]
    generate: Option<u64>,
    /// First maze seed of --generate.
    #[arg(long, value_name = "S", default_value = "0")]
    generate_seed: u64,
    #[command(flatten)]
    gen: crate::maze_cmd::GenFlags,
    /// Start pose perturbation per run: the rear axle moved up to ±MM
    /// along and across the start heading, the heading turned up to ±DEG
    /// (uniform, from the run's seed).
    #[arg(long, value_name = "MM,DEG")]
    start_jitter: Option<String>,
    /// The board's sensor as it is (the default board: the typical unit, no
    /// noise, no period jitter). Without it, sweeps use a realistic sensor:
    /// a unit drawn per run from the datasheet's spread (unless the board
    /// fixes gain/offset_v), ±9.6 ms period jitter and 10 mV noise where
    /// the board has none.
    #[arg(long)]
    ideal: bool,
    /// Seeds: `A..B` (B excluded), `A..=B`, or one number.
    #[arg(long, default_value = "0..10")]
    seeds: String,
    /// Worker threads (default and most: the number of CPUs, or of runs if fewer).
    #[arg(long, value_parser = clap::value_parser!(u64).range(1..))]
    jobs: Option<u64>,
    /// Sensor noise, standard deviation in mV (default: the board's).
    #[arg(long, value_name = "MV")]
    noise: Option<f64>,
    /// Run only slice I of N (1 ≤ I ≤ N): combination k (in (maze, seed)
    /// order, from 0) belongs to shard k mod N + 1.
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Print JSON (per-run results and the per-maze summary) instead of
    /// the table.
    #[arg(long)]
    json: bool,
    /// Firmware image (Intel HEX or ELF; default: the built-in firmware).
    #[arg(long)]
    firmware: Option<PathBuf>,
    /// A built-in firmware variant instead: `paper` (the built-in
    /// firmware), `rules` or `robust` (`picsim ann report`).
    #[arg(long, value_name = "NAME", conflicts_with = "firmware")]
    variant: Option<String>,
    /// Board file (default: the paper's robot).
    #[arg(long)]
    board: Option<PathBuf>,
    /// Simulated-time limit per run in seconds (default: the board's).
    #[arg(long, value_name = "S")]
    max_time: Option<f64>,
    /// Also list every run (maze, seed, outcome, time) under the table.
    #[arg(long)]
    runs: bool,
    /// Also write the per-maze success plot (SVG) to FILE.
    #[arg(long, value_name = "FILE")]
    svg: Option<PathBuf>,
}

/// What defines a sweep; shards of one sweep have equal configs.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Config {
    /// Firmware file name, or `built-in`.
    pub firmware: String,
    /// The firmware fingerprint (`Image::fingerprint`, the `fnv64=` of
    /// the event trace header): FNV-1a 64 of its program, ID, config and EEPROM.
    pub firmware_fnv64: String,
    /// Board file name, or `default`.
    pub board: String,
    /// Maze specs as given.
    pub mazes: Vec<String>,
    /// First seed.
    pub seed_start: u64,
    /// One past the last seed.
    pub seed_end: u64,
    /// Sensor noise override (mV).
    pub noise_mv: Option<f64>,
    /// Simulated-time limit override (s).
    pub max_time_s: Option<f64>,
    /// `realistic` or `ideal` (see `--ideal`).
    #[serde(default)]
    pub sensor: String,
    /// Start jitter (mm, degrees), if any.
    #[serde(default)]
    pub start_jitter: Option<[f64; 2]>,
    /// The generator's options for the `gen:S` mazes (size, corridor,
    /// legs, leg length, dead ends), if any.
    #[serde(default)]
    pub generator: Option<String>,
}

/// One run's result.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct RunResult {
    /// Maze spec.
    pub maze: String,
    /// Seed.
    pub seed: u64,
    /// `goal`, `collision`, `stalled`, `time-limit` or `chip-stopped`.
    pub outcome: String,
    /// The outcome as `picsim run` prints it.
    pub detail: String,
    /// Simulated seconds.
    pub seconds: f64,
    /// Instruction cycles.
    pub cycles: u64,
    /// Distance driven (mm).
    pub distance_mm: f64,
    /// Drive steps lost.
    pub lost_drive: f64,
    /// Steering steps lost.
    pub lost_steer: f64,
    /// Turns left.
    pub turns_left: u32,
    /// Turns right.
    pub turns_right: u32,
    /// The maze's expected outcome: `goal` or `stop`.
    #[serde(default)]
    pub expected: String,
    /// `None`: the run did what the maze expects; else its failure class
    /// (`score::CLASSES`).
    #[serde(default)]
    pub failure: Option<String>,
    /// The firmware's last console line before the end (its last input and
    /// decision, e.g. `11000 R`).
    #[serde(default)]
    pub last_line: Option<String>,
    /// Every decision letter in order (the last character of each console
    /// line).
    #[serde(default)]
    pub decisions: String,
    /// The sensor unit of the run (gain, offset V) when drawn.
    #[serde(default)]
    pub sensor_unit: Option<[f64; 2]>,
}

/// One table row.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct MazeStats {
    /// Maze spec.
    pub maze: String,
    /// Runs.
    pub runs: usize,
    /// The expected outcome (`goal`, `stop`; `mixed` for the all-mazes row).
    #[serde(default)]
    pub expected: String,
    /// Runs that reached the goal.
    pub goals: usize,
    /// Runs that did what the maze expects.
    #[serde(default)]
    pub successes: usize,
    /// successes / runs.
    pub success_rate: f64,
    /// Runs that failed by a wrong stop decision.
    #[serde(default)]
    pub wrong_stops: usize,
    /// Runs that stalled without a stop decision.
    #[serde(default)]
    pub stalls: usize,
    /// Mean simulated time to the goal (s), over the runs that reached it.
    pub mean_goal_s: Option<f64>,
    /// Longest simulated time to the goal (s).
    pub worst_goal_s: Option<f64>,
    /// Mean lost steps (drive + steering) per run.
    pub mean_lost_steps: f64,
    /// Most lost steps in one run.
    pub max_lost_steps: f64,
    /// Runs that ended on a wall.
    pub collisions: usize,
    /// Runs that stalled.
    pub stalled: usize,
    /// Runs that hit the time limit.
    pub time_limit: usize,
    /// Runs where the chip stopped.
    pub chip_stopped: usize,
    /// Simulated seconds, all runs.
    pub total_s: f64,
}

/// The JSON document of a sweep or of one shard.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Report {
    /// [`FORMAT`].
    pub format: String,
    /// The sweep.
    pub config: Config,
    /// This shard (1-based index, count); `[1, 1]` for a whole sweep.
    pub shard: [usize; 2],
    /// Per-run results in (maze, seed) order.
    pub runs: Vec<RunResult>,
    /// Per-maze table, recomputed from `runs`.
    pub summary: Vec<MazeStats>,
}

/// Run `picsim sweep` or `picsim sweep merge`.
pub fn run(a: &SweepArgs) -> Result<ExitCode, CliError> {
    match &a.sub {
        Some(SweepCommand::Merge { files, json, svg }) => merge(files, *json, svg.as_deref()),
        Some(SweepCommand::Plot { files }) => plot(files),
        None => sweep(&a.run),
    }
}

/// Parse `A..B`, `A..=B` or `N` into a half-open range.
pub fn parse_seeds(s: &str) -> Result<(u64, u64), CliError> {
    let bad = || {
        CliError::Usage(format!(
            "--seeds: '{s}' is not A..B, A..=B or a number (e.g. 0..20)"
        ))
    };
    let num = |t: &str| t.trim().parse::<u64>().map_err(|_| bad());
    let (a, b) = if let Some((a, b)) = s.split_once("..=") {
        (num(a)?, num(b)?.checked_add(1).ok_or_else(bad)?)
    } else if let Some((a, b)) = s.split_once("..") {
        (num(a)?, num(b)?)
    } else {
        let n = num(s)?;
        (n, n.checked_add(1).ok_or_else(bad)?)
    };
    if a >= b {
        return Err(CliError::Usage(format!("--seeds: '{s}' is empty")));
    }
    Ok((a, b))
}

/// Parse `I/N` (1 ≤ I ≤ N).
pub fn parse_shard(s: &str) -> Result<(usize, usize), CliError> {
    let bad = || CliError::Usage(format!("--shard: '{s}' is not I/N with 1 <= I <= N"));
    let (i, n) = s.split_once('/').ok_or_else(bad)?;
    let i: usize = i.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if i == 0 || n == 0 || i > n {
        return Err(bad());
    }
    Ok((i, n))
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// Everything one run needs; shared read-only by the workers.
#[derive(Debug)]
pub struct Setup {
    /// The firmware.
    pub image: Image,
    /// The board, with the noise override applied.
    pub board: Board,
    /// Parsed mazes, in command-line order, with their specs.
    pub mazes: Vec<(String, Maze)>,
    /// Simulated-time limit override.
    pub max_time_s: Option<f64>,
    /// Draw a sensor unit per run (when the board fixes none).
    pub realistic: bool,
    /// Start jitter (mm, degrees).
    pub start_jitter: Option<(f64, f64)>,
}

/// Period jitter of the realistic sensor (ms, ±; the datasheet's 38.3 ± 9.6).
pub const REALISTIC_JITTER_MS: f64 = 9.6;
/// Output noise of the realistic sensor (mV, σ).
pub const REALISTIC_NOISE_MV: f64 = 10.0;

/// Parse `MM,DEG` (both ≥ 0).
pub fn parse_start_jitter(s: &str) -> Result<(f64, f64), CliError> {
    let bad = || {
        CliError::Usage(format!(
            "--start-jitter: '{s}' is not MM,DEG (e.g. 10,1.5; both 0..100)"
        ))
    };
    let (a, b) = s.split_once(',').ok_or_else(bad)?;
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite() && (0.0..=100.0).contains(v))
            .ok_or_else(bad)
    };
    Ok((num(a)?, num(b)?))
}

/// The random stream of run (maze `name`, `seed`) for `purpose`: a pure
/// function of the three, whatever the job count or shard.
fn run_rng(name: &str, seed: u64, purpose: u64) -> SplitMix64 {
    let h = crate::event_trace::fnv64(name.as_bytes());
    SplitMix64::new(seed ^ h.rotate_left(17)).fork(purpose)
}

/// Run one combination.
pub fn run_one(setup: &Setup, maze: usize, seed: u64) -> RunResult {
    let (name, m) = &setup.mazes[maze];
    let mut board = setup.board.clone();
    let mut unit = None;
    if setup.realistic && board.sensor.gain.is_none() && board.sensor.offset_v.is_none() {
        let (g, o) = picsim_peripherals::sharp::draw_unit(&mut run_rng(name, seed, 1));
        board.sensor.gain = Some(g);
        board.sensor.offset_v = Some(o);
        unit = Some([g, o]);
    }
    let mut m = m.clone();
    if let Some((mm, deg)) = setup.start_jitter {
        let mut r = run_rng(name, seed, 2);
        let (along, across, turn) = (r.uniform_sym(mm), r.uniform_sym(mm), r.uniform_sym(deg));
        let p = m.start.to_world(along, across);
        m.start = Pose::new_deg(p.x, p.y, m.start.heading_deg() + turn);
    }
    let mcu = crate::world::board_mcu(&setup.image, &setup.board);
    let expect = m.expect.clone();
    let mut sim = match Simulation::new(McuChip::new(mcu), board, m, seed) {
        Ok(sim) => sim,
        // Only a jittered start can overlap a wall (the unjittered one was
        // checked before the sweep): a collision at time 0.
        Err(e) => {
            let mut r = result(
                name,
                seed,
                &Summary {
                    outcome: Outcome::Collision {
                        at: picsim_peripherals::Vec2::new(0.0, 0.0),
                        wall: 0,
                    },
                    seconds: 0.0,
                    cycles: 0,
                    distance_mm: 0.0,
                    drive_steps: 0.0,
                    turns_left: 0,
                    turns_right: 0,
                    lost_drive: 0.0,
                    lost_steer: 0.0,
                    pose: Pose::new_deg(0.0, 0.0, 0.0),
                    steer_deg: 0.0,
                    lcd: [String::new(), String::new()],
                    lcd_lost: 0,
                    framing_errors: 0,
                    uart_tail: Vec::new(),
                    uart_lines: 0,
                },
            );
            r.detail = format!("jittered start: {}", e.message);
            r.expected = expect.name().to_string();
            r.failure = Some("collision".into());
            r.sensor_unit = unit;
            return r;
        }
    };
    sim.set_recording(false);
    if let Some(t) = setup.max_time_s {
        sim.set_max_time(t);
    }
    let summary = sim.run();
    let mut r = result(name, seed, &summary);
    let centre = setup.board.robot.footprint.centre(&summary.pose);
    let last = sim.uart_lines().last().map(|l| l.trim_end().to_string());
    r.failure =
        crate::score::score(&expect, &summary.outcome, centre, last.as_deref()).map(str::to_string);
    r.expected = expect.name().to_string();
    r.decisions = sim
        .uart_lines()
        .iter()
        .filter_map(|l| l.trim_end().chars().last())
        .collect();
    r.last_line = last;
    r.sensor_unit = unit;
    r
}

fn result(maze: &str, seed: u64, s: &Summary) -> RunResult {
    let outcome = match s.outcome {
        Outcome::GoalReached => "goal",
        Outcome::Collision { .. } => "collision",
        Outcome::Stalled { .. } => "stalled",
        Outcome::TimeLimit => "time-limit",
        Outcome::ChipStopped(_) => "chip-stopped",
    };
    RunResult {
        maze: maze.to_string(),
        seed,
        outcome: outcome.to_string(),
        detail: s.outcome.to_string(),
        seconds: s.seconds,
        cycles: s.cycles,
        distance_mm: s.distance_mm,
        lost_drive: s.lost_drive,
        lost_steer: s.lost_steer,
        turns_left: s.turns_left,
        turns_right: s.turns_right,
        expected: String::new(),
        failure: None,
        last_line: None,
        decisions: String::new(),
        sensor_unit: None,
    }
}

/// The combinations of shard `i` of `n` (1-based), in (maze, seed) order.
pub fn combinations(mazes: usize, seeds: (u64, u64), shard: (usize, usize)) -> Vec<(usize, u64)> {
    let (i, n) = shard;
    (0..mazes)
        .flat_map(|m| (seeds.0..seeds.1).map(move |s| (m, s)))
        .enumerate()
        .filter(|(k, _)| k % n == i - 1)
        .map(|(_, c)| c)
        .collect()
}

/// Run `combos` on `jobs` threads (0: rayon's default) with an optional
/// progress bar; results in `combos` order.
pub fn run_all(
    setup: &Setup,
    combos: &[(usize, u64)],
    jobs: usize,
    bar: &ProgressBar,
) -> Result<Vec<RunResult>, CliError> {
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs)
        .build()
        .map_err(|e| CliError::Input(format!("--jobs: cannot start the threads: {e}")))?;
    let results = pool.install(|| {
        combos
            .par_iter()
            .map(|&(m, s)| {
                let r = run_one(setup, m, s);
                bar.inc(1);
                r
            })
            .collect()
    });
    bar.finish_and_clear();
    Ok(results)
}

/// The table rows, one per maze of `config`, from `runs`, and a last
/// row `(all)` over every run when there is more than one maze.
pub fn summarise(config: &Config, runs: &[RunResult]) -> Vec<MazeStats> {
    let mut rows: Vec<MazeStats> = config
        .mazes
        .iter()
        .map(|maze| {
            let rs: Vec<&RunResult> = runs.iter().filter(|r| &r.maze == maze).collect();
            stats(maze, &rs)
        })
        .collect();
    if config.mazes.len() > 1 {
        let all: Vec<&RunResult> = runs.iter().collect();
        rows.push(stats("(all)", &all));
    }
    rows
}

fn stats(maze: &str, rs: &[&RunResult]) -> MazeStats {
    let count = |o: &str| rs.iter().filter(|r| r.outcome == o).count();
    let failed = |c: &str| {
        rs.iter()
            .filter(|r| r.failure.as_deref() == Some(c))
            .count()
    };
    let goal_times: Vec<f64> = rs
        .iter()
        .filter(|r| r.outcome == "goal")
        .map(|r| r.seconds)
        .collect();
    let lost: Vec<f64> = rs.iter().map(|r| r.lost_drive + r.lost_steer).collect();
    let n = rs.len();
    let successes = rs.iter().filter(|r| r.failure.is_none()).count();
    let mut kinds: Vec<&str> = rs.iter().map(|r| r.expected.as_str()).collect();
    kinds.sort_unstable();
    kinds.dedup();
    MazeStats {
        maze: maze.to_string(),
        runs: n,
        expected: match kinds.as_slice() {
            [one] => one.to_string(),
            [] => String::new(),
            _ => "mixed".to_string(),
        },
        goals: goal_times.len(),
        successes,
        success_rate: if n == 0 {
            0.0
        } else {
            successes as f64 / n as f64
        },
        wrong_stops: failed("wrong-stop"),
        stalls: failed("stall"),
        mean_goal_s: (!goal_times.is_empty())
            .then(|| goal_times.iter().sum::<f64>() / goal_times.len() as f64),
        worst_goal_s: goal_times.iter().copied().reduce(f64::max),
        mean_lost_steps: if n == 0 {
            0.0
        } else {
            lost.iter().sum::<f64>() / n as f64
        },
        max_lost_steps: lost.iter().copied().fold(0.0, f64::max),
        collisions: count("collision"),
        stalled: count("stalled"),
        time_limit: count("time-limit"),
        chip_stopped: count("chip-stopped"),
        total_s: rs.iter().map(|r| r.seconds).sum(),
    }
}

/// For each failure class, the console lines (input and decision) that
/// preceded its failures, most frequent first (ties by text): one line per
/// class, e.g. `collision after: 10001 S ×12, 11000 R ×3`.
pub fn failure_causes(runs: &[RunResult]) -> Vec<String> {
    crate::score::CLASSES
        .iter()
        .filter_map(|class| {
            let mut counts: std::collections::BTreeMap<&str, usize> = Default::default();
            for r in runs.iter().filter(|r| r.failure.as_deref() == Some(*class)) {
                *counts
                    .entry(r.last_line.as_deref().unwrap_or("(none)"))
                    .or_default() += 1;
            }
            if counts.is_empty() {
                return None;
            }
            let mut v: Vec<(&str, usize)> = counts.into_iter().collect();
            v.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(b.0)));
            let shown: Vec<String> = v.iter().take(6).map(|(l, n)| format!("{l} ×{n}")).collect();
            let more = if v.len() > 6 { ", ..." } else { "" };
            Some(format!("{class} after: {}{more}", shown.join(", ")))
        })
        .collect()
}

fn opt_s(v: Option<f64>) -> String {
    v.map(|t| format!("{t:.3}")).unwrap_or_else(|| "-".into())
}

/// The human-readable table (deterministic).
pub fn table(report: &Report, list_runs: bool) -> String {
    let c = &report.config;
    let mut out = String::new();
    let opt = |v: Option<f64>, unit: &str| {
        v.map(|x| format!("{x} {unit}"))
            .unwrap_or_else(|| "board's".into())
    };
    let _ = writeln!(
        out,
        "sweep: firmware {} (fnv64={}), board {}, seeds {}..{}, sensor {}, noise {}, start jitter {}, max-time {}{}",
        c.firmware,
        c.firmware_fnv64,
        c.board,
        c.seed_start,
        c.seed_end,
        if c.sensor.is_empty() { "board's" } else { &c.sensor },
        opt(c.noise_mv, "mV"),
        c.start_jitter
            .map(|[mm, deg]| format!("±{mm} mm ±{deg}°"))
            .unwrap_or_else(|| "none".into()),
        opt(c.max_time_s, "s"),
        if report.shard[1] > 1 {
            format!(", shard {}/{}", report.shard[0], report.shard[1])
        } else {
            String::new()
        }
    );
    if let Some(g) = &c.generator {
        let _ = writeln!(out, "generated mazes: {g}");
    }
    let _ = writeln!(
        out,
        "{:<10} {:>6} {:>5} {:>5} {:>8} {:>10} {:>10} {:>9} {:>9} {:>6} {:>6} {:>6} {:>6} {:>5}",
        "maze",
        "expect",
        "runs",
        "ok",
        "success",
        "mean-s",
        "worst-s",
        "lost-avg",
        "lost-max",
        "wall",
        "wrong",
        "stall",
        "tout",
        "chip"
    );
    for s in &report.summary {
        let _ = writeln!(
            out,
            "{:<10} {:>6} {:>5} {:>5} {:>7.1}% {:>10} {:>10} {:>9.1} {:>9.1} {:>6} {:>6} {:>6} {:>6} {:>5}",
            s.maze,
            s.expected,
            s.runs,
            s.successes,
            s.success_rate * 100.0,
            opt_s(s.mean_goal_s),
            opt_s(s.worst_goal_s),
            s.mean_lost_steps,
            s.max_lost_steps,
            s.collisions,
            s.wrong_stops,
            s.stalls,
            s.time_limit,
            s.chip_stopped
        );
    }
    let _ = writeln!(
        out,
        "(ok: runs that did what the maze expects, the goal or a stop in its stop region; \
         mean-s, worst-s: simulated time to the goal over the runs that reached it; \
         lost: drive + steering steps per run; failures: wall = collision, wrong = wrong stop, \
         stall, tout = time-out, chip = chip stopped)"
    );
    for l in failure_causes(&report.runs) {
        let _ = writeln!(out, "{l}");
    }
    if list_runs {
        for r in &report.runs {
            let _ = writeln!(
                out,
                "  {:<10} seed {:>6}  {:>10.3} s  lost {:>5.1}  {}  {}  last {}  {}",
                r.maze,
                r.seed,
                r.seconds,
                r.lost_drive + r.lost_steer,
                r.failure.as_deref().unwrap_or("ok"),
                r.detail,
                r.last_line.as_deref().unwrap_or("-"),
                r.decisions
            );
        }
    }
    out
}

/// The JSON text (deterministic, one trailing newline).
pub fn to_json(report: &Report) -> String {
    let mut s = serde_json::to_string_pretty(report).expect("the report serialises");
    s.push('\n');
    s
}

fn print(text: &str) -> Result<(), CliError> {
    out!("{text}")
}

/// Build the sweep's setup and config from the arguments.
fn setup(a: &RunArgs) -> Result<(Setup, Config), CliError> {
    let (image, firmware) = match (&a.firmware, &a.variant) {
        (Some(fw), _) => (input::load_image(fw)?, file_name(fw)),
        (None, Some(v)) => (
            picsim_firmware_asm::variant::build_variant(&crate::ann_cmd::variant_by_name(v)?)
                .map_err(|e| CliError::Input(format!("--variant {v}: {e}")))?
                .image,
            format!("variant {v}"),
        ),
        (None, None) => (
            picsim_firmware_asm::firmware::build_default()?.image,
            "built-in".to_string(),
        ),
    };
    let (mut board, board_name) = match &a.board {
        Some(p) => (
            crate::world::load_board(&p.to_string_lossy())?.0,
            file_name(p),
        ),
        None => (Board::default(), "default".to_string()),
    };
    if let Some(mv) = a.noise {
        if !(mv.is_finite() && (0.0..=1e4).contains(&mv)) {
            return Err(CliError::Usage(format!("--noise: {mv} is not 0..10000 mV")));
        }
        board.sensor.noise_mv = mv;
    }
    if !a.ideal {
        if board.sensor.jitter_ms == 0.0 {
            board.sensor.jitter_ms = REALISTIC_JITTER_MS;
        }
        if a.noise.is_none() && board.sensor.noise_mv == 0.0 {
            board.sensor.noise_mv = REALISTIC_NOISE_MV;
        }
    }
    let start_jitter = a
        .start_jitter
        .as_deref()
        .map(parse_start_jitter)
        .transpose()?;
    if let Some(t) = a.max_time {
        if !(t.is_finite() && t > 0.0) {
            return Err(CliError::Usage(format!(
                "--max-time: {t} is not a positive number of seconds"
            )));
        }
    }
    let named = match (&a.mazes, a.generate) {
        (Some(m), _) => m.as_str(),
        (None, Some(_)) => "",
        (None, None) => "m1",
    };
    let mut specs: Vec<String> = named
        .split(',')
        .map(|s| s.trim().to_string())
        .filter(|s| !s.is_empty())
        .collect();
    if specs.is_empty() && a.generate.is_none() {
        return Err(CliError::Usage("--mazes: no maze".into()));
    }
    let mut mazes = Vec::new();
    for s in &specs {
        if mazes.iter().any(|(n, _): &(String, Maze)| n == s) {
            return Err(CliError::Usage(format!("--mazes: '{s}' given twice")));
        }
        let (m, _) = crate::world::load_maze(s)?;
        m.check_start(&board.robot.footprint)?;
        mazes.push((s.clone(), m));
    }
    let mut generator = None;
    if let Some(n) = a.generate {
        if n == 0 || n > 1_000_000 {
            return Err(CliError::Usage(format!(
                "--generate: {n} is not 1..1000000"
            )));
        }
        a.gen.options(0)?;
        let g = &a.gen;
        generator = Some(format!(
            "size {}, corridor {} mm, legs {}, leg {} mm, dead ends {}",
            g.size, g.corridor, g.legs, g.leg_mm, g.dead_ends
        ));
        for k in 0..n {
            let seed = a.generate_seed.checked_add(k).ok_or_else(|| {
                CliError::Usage("--generate-seed: the maze seeds overflow".into())
            })?;
            let name = format!("gen:{seed}");
            if specs.contains(&name) {
                return Err(CliError::Usage(format!("--mazes: '{name}' given twice")));
            }
            let text = crate::maze_cmd::generated_text(&a.gen, seed, k)?;
            let m = Maze::parse(&name, &text)?;
            m.check_start(&board.robot.footprint)?;
            mazes.push((name.clone(), m));
            specs.push(name);
        }
    }
    let (seed_start, seed_end) = parse_seeds(&a.seeds)?;
    let config = Config {
        firmware,
        firmware_fnv64: format!("{:016X}", image.fingerprint()),
        board: board_name,
        mazes: specs,
        seed_start,
        seed_end,
        noise_mv: a.noise,
        max_time_s: a.max_time,
        sensor: if a.ideal { "ideal" } else { "realistic" }.to_string(),
        start_jitter: start_jitter.map(|(mm, deg)| [mm, deg]),
        generator,
    };
    Ok((
        Setup {
            image,
            board,
            mazes,
            max_time_s: a.max_time,
            realistic: !a.ideal,
            start_jitter,
        },
        config,
    ))
}

/// Open the `--svg` file (before the sweep runs, so that a bad path fails
/// at once; the file appears only when complete).
fn open_svg(p: Option<&Path>) -> Result<Option<(String, AtomicFile)>, CliError> {
    p.map(|p| {
        let name = p.display().to_string();
        AtomicFile::create(p)
            .map(|k| (name.clone(), k))
            .map_err(|e| CliError::write(&name, e))
    })
    .transpose()
}

/// Write the per-maze plot of `report` into the `--svg` file, if any.
fn write_svg(sink: Option<(String, AtomicFile)>, report: &Report) -> Result<(), CliError> {
    if let Some((name, mut k)) = sink {
        let svg = crate::sweep_plot::per_maze_svg(&[(crate::sweep_plot::label(report), report)]);
        std::io::Write::write_all(&mut k, svg.as_bytes())
            .and_then(|()| k.commit())
            .map_err(|e| CliError::write(&name, e))?;
    }
    Ok(())
}

fn sweep(a: &RunArgs) -> Result<ExitCode, CliError> {
    let (setup, config) = setup(a)?;
    let svg = open_svg(a.svg.as_deref())?;
    let shard = a
        .shard
        .as_deref()
        .map(parse_shard)
        .transpose()?
        .unwrap_or((1, 1));
    let combos = combinations(
        setup.mazes.len(),
        (config.seed_start, config.seed_end),
        shard,
    );
    // More threads than runs or cores only cost their start-up (and a
    // hundred thousand of them take minutes to start).
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let cap = combos.len().min(cores).max(1);
    let jobs = match a.jobs.map(|j| usize::try_from(j).unwrap_or(usize::MAX)) {
        Some(j) if j > cap => {
            let n = combos.len();
            errln!(
                "picsim: note: --jobs {j} capped at {cap} ({n} run{}, {cores} core{})",
                if n == 1 { "" } else { "s" },
                if cores == 1 { "" } else { "s" }
            );
            cap
        }
        Some(j) => j,
        None => cap,
    };
    let bar =
        ProgressBar::with_draw_target(Some(combos.len() as u64), ProgressDrawTarget::stderr());
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {elapsed} (eta {eta})")
            .expect("valid template"),
    );
    let cpu0 = crate::bench_cmd::cpu_times();
    let started = Instant::now();
    let mut runs = run_all(&setup, &combos, jobs, &bar)?;
    let wall = started.elapsed().as_secs_f64();
    let cpu = cpu0
        .zip(crate::bench_cmd::cpu_times())
        .map(|(a, b)| b.0 - a.0);
    let order = |r: &RunResult| {
        (
            config.mazes.iter().position(|m| m == &r.maze).unwrap_or(0),
            r.seed,
        )
    };
    runs.sort_by_key(order);
    let simulated: f64 = runs.iter().map(|r| r.seconds).sum();
    let threads = jobs;
    // CPU time tells a busy machine from a slow sweep: on a shared host the
    // scheduler may give the whole process less than one CPU, whatever the
    // number of jobs.
    let cpu_text = cpu
        .filter(|c| *c > 0.0)
        .map(|c| {
            format!(
                "; cpu {c:.2} s = {:.1} robot-s per cpu-s, {:.2} CPUs busy",
                simulated / c,
                c / wall.max(1e-9)
            )
        })
        .unwrap_or_default();
    errln!(
        "picsim: throughput (wall clock, not part of the results): {} runs, {:.1} simulated robot-s in {:.2} wall-s = {:.1} robot-s per wall-s, {} jobs{cpu_text}",
        runs.len(),
        simulated,
        wall,
        if wall > 0.0 { simulated / wall } else { 0.0 },
        threads
    );
    let summary = summarise(&config, &runs);
    let report = Report {
        format: FORMAT.to_string(),
        config,
        shard: [shard.0, shard.1],
        runs,
        summary,
    };
    write_svg(svg, &report)?;
    print(&if a.json {
        to_json(&report)
    } else {
        table(&report, a.runs)
    })?;
    Ok(ExitCode::SUCCESS)
}

/// Merge shard reports into the report of the whole sweep.
pub fn merge_reports(parts: Vec<(String, Report)>) -> Result<Report, CliError> {
    let Some((first_name, first)) = parts.first() else {
        return Err(CliError::Usage("sweep merge: no file".into()));
    };
    let n = first.shard[1];
    let mut seen = vec![None::<&str>; n];
    for (name, r) in &parts {
        if r.format != FORMAT {
            return Err(CliError::Input(format!(
                "{name}: not a picsim sweep JSON (format '{}', expected '{FORMAT}')",
                r.format
            )));
        }
        if r.config != first.config {
            return Err(CliError::Input(format!(
                "{name}: a different sweep from {first_name} (config differs)"
            )));
        }
        let [i, k] = r.shard;
        if k != n || i == 0 || i > n {
            return Err(CliError::Input(format!(
                "{name}: shard {i}/{k} does not belong with {first_name}'s {}/{n}",
                first.shard[0]
            )));
        }
        if let Some(other) = seen[i - 1] {
            return Err(CliError::Input(format!(
                "{name}: shard {i}/{n} is also in {other}"
            )));
        }
        seen[i - 1] = Some(name);
    }
    let missing: Vec<String> = seen
        .iter()
        .enumerate()
        .filter(|(_, s)| s.is_none())
        .map(|(i, _)| format!("{}/{n}", i + 1))
        .collect();
    if !missing.is_empty() {
        return Err(CliError::Input(format!(
            "sweep merge: missing shard(s) {}",
            missing.join(", ")
        )));
    }
    let config = first.config.clone();
    let mut runs: Vec<RunResult> = Vec::new();
    for (name, r) in &parts {
        let expected: Vec<(String, u64)> = combinations(
            config.mazes.len(),
            (config.seed_start, config.seed_end),
            (r.shard[0], n),
        )
        .into_iter()
        .map(|(m, s)| (config.mazes[m].clone(), s))
        .collect();
        let got: Vec<(String, u64)> = r.runs.iter().map(|x| (x.maze.clone(), x.seed)).collect();
        if got != expected {
            return Err(CliError::Input(format!(
                "{name}: its runs are not those of shard {}/{n}",
                r.shard[0]
            )));
        }
        runs.extend(r.runs.iter().cloned());
    }
    runs.sort_by_key(|r| {
        (
            config.mazes.iter().position(|m| m == &r.maze).unwrap_or(0),
            r.seed,
        )
    });
    let summary = summarise(&config, &runs);
    Ok(Report {
        format: FORMAT.to_string(),
        config,
        shard: [1, 1],
        runs,
        summary,
    })
}

/// Read one sweep's (or shard's) JSON.
fn read_report(f: &Path) -> Result<(String, Report), CliError> {
    let name = f.display().to_string();
    let text = input::read_text(f, "sweep JSON", MAX_JSON, |e| {
        CliError::Input(format!("{name}: {e}"))
    })?;
    let r: Report = serde_json::from_str(&text)
        .map_err(|e| CliError::Input(format!("{name}: not a picsim sweep JSON: {e}")))?;
    if r.format != FORMAT {
        return Err(CliError::Input(format!(
            "{name}: not a picsim sweep JSON (format '{}', expected '{FORMAT}')",
            r.format
        )));
    }
    Ok((name, r))
}

fn merge(files: &[PathBuf], json: bool, svg: Option<&Path>) -> Result<ExitCode, CliError> {
    let svg = open_svg(svg)?;
    let parts = files
        .iter()
        .map(|f| read_report(f))
        .collect::<Result<Vec<_>, _>>()?;
    let report = merge_reports(parts)?;
    write_svg(svg, &report)?;
    print(&if json {
        to_json(&report)
    } else {
        table(&report, false)
    })?;
    Ok(ExitCode::SUCCESS)
}

/// `picsim sweep plot`: one row per file, labelled by its firmware and
/// noise (and its file name where two rows would read the same).
fn plot(files: &[PathBuf]) -> Result<ExitCode, CliError> {
    let parts = files
        .iter()
        .map(|f| read_report(f))
        .collect::<Result<Vec<_>, _>>()?;
    let labels: Vec<String> = parts
        .iter()
        .map(|(_, r)| crate::sweep_plot::label(r))
        .collect();
    let rows: Vec<(String, &Report)> = parts
        .iter()
        .zip(&labels)
        .map(|((name, r), l)| {
            let twice = labels.iter().filter(|x| *x == l).count() > 1;
            (
                if twice {
                    format!("{l} ({})", file_name(Path::new(name)))
                } else {
                    l.clone()
                },
                r,
            )
        })
        .collect();
    print(&crate::sweep_plot::per_maze_svg(&rows))?;
    Ok(ExitCode::SUCCESS)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn seeds_and_shards_parse() {
        assert_eq!(parse_seeds("0..20").unwrap(), (0, 20));
        assert_eq!(parse_seeds("3..=5").unwrap(), (3, 6));
        assert_eq!(parse_seeds("7").unwrap(), (7, 8));
        assert!(parse_seeds("5..5").is_err());
        assert!(parse_seeds("a..b").is_err());
        assert_eq!(parse_shard("2/4").unwrap(), (2, 4));
        assert!(parse_shard("0/4").is_err());
        assert!(parse_shard("5/4").is_err());
        assert!(parse_shard("1").is_err());
    }

    #[test]
    fn shards_partition_the_combinations() {
        let all = combinations(3, (10, 17), (1, 1));
        assert_eq!(all.len(), 21);
        let mut union: Vec<(usize, u64)> = (1..=4)
            .flat_map(|i| combinations(3, (10, 17), (i, 4)))
            .collect();
        union.sort();
        assert_eq!(union, all);
    }

    fn run(maze: &str, seed: u64, outcome: &str, seconds: f64, lost: f64) -> RunResult {
        RunResult {
            maze: maze.into(),
            seed,
            outcome: outcome.into(),
            detail: outcome.into(),
            seconds,
            cycles: (seconds * 5e6) as u64,
            distance_mm: 0.0,
            lost_drive: lost,
            lost_steer: 0.0,
            turns_left: 0,
            turns_right: 0,
            expected: "goal".into(),
            failure: (outcome != "goal").then(|| outcome.replace("time-limit", "time-out")),
            last_line: Some("10001 S".into()),
            decisions: "SS".into(),
            sensor_unit: None,
        }
    }

    fn config() -> Config {
        Config {
            firmware: "t".into(),
            firmware_fnv64: "0".into(),
            board: "default".into(),
            mazes: vec!["a".into(), "b".into()],
            seed_start: 0,
            seed_end: 3,
            noise_mv: None,
            max_time_s: Some(1.0),
            sensor: "ideal".into(),
            start_jitter: None,
            generator: None,
        }
    }

    #[test]
    fn summary_counts_outcomes() {
        let runs = vec![
            run("a", 0, "goal", 10.0, 0.0),
            run("a", 1, "goal", 12.0, 2.0),
            run("a", 2, "collision", 5.0, 1.0),
            run("b", 0, "time-limit", 1.0, 0.0),
        ];
        let s = summarise(&config(), &runs);
        assert_eq!(s[0].goals, 2);
        assert_eq!(s[0].mean_goal_s, Some(11.0));
        assert_eq!(s[0].worst_goal_s, Some(12.0));
        assert_eq!(s[0].collisions, 1);
        assert_eq!(s[0].mean_lost_steps, 1.0);
        assert_eq!(s[0].max_lost_steps, 2.0);
        assert_eq!(s[1].goals, 0);
        assert_eq!(s[1].mean_goal_s, None);
        assert_eq!(s[1].time_limit, 1);
        assert_eq!((s[0].successes, s[0].success_rate), (2, 2.0 / 3.0));
        assert_eq!(s[2].maze, "(all)");
        assert_eq!((s[2].runs, s[2].successes, s[2].collisions), (4, 2, 1));
        assert_eq!(
            failure_causes(&runs),
            vec![
                "collision after: 10001 S ×1".to_string(),
                "time-out after: 10001 S ×1".to_string()
            ]
        );
        assert_eq!(parse_start_jitter("10,1.5").unwrap(), (10.0, 1.5));
        assert!(parse_start_jitter("10").is_err());
        assert!(parse_start_jitter("-1,2").is_err());
    }

    #[test]
    fn merge_checks_shards() {
        let c = config();
        let shard = |i: usize| {
            let runs: Vec<RunResult> = combinations(2, (0, 3), (i, 2))
                .into_iter()
                .map(|(m, s)| run(&c.mazes[m], s, "goal", 1.0 + s as f64 / 3.0, 0.0))
                .collect();
            Report {
                format: FORMAT.into(),
                config: c.clone(),
                shard: [i, 2],
                summary: summarise(&c, &runs),
                runs,
            }
        };
        let m = merge_reports(vec![("x".into(), shard(2)), ("y".into(), shard(1))]).unwrap();
        assert_eq!(m.runs.len(), 6);
        assert_eq!(m.shard, [1, 1]);
        let back: Report = serde_json::from_str(&to_json(&m)).unwrap();
        assert_eq!(back, m);
        assert!(merge_reports(vec![("x".into(), shard(1))]).is_err());
        assert!(merge_reports(vec![("x".into(), shard(1)), ("y".into(), shard(1))]).is_err());
    }
}
