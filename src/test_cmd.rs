//! `picsim test SCENARIO...`: run scenario files (format and semantics in
//! `docs/scenarios.md`), print one line per scenario in input order and a
//! total, optionally write a JUnit XML report.
//!
//! Every scenario, its board, its firmware and its steps are checked before
//! any runs, so bad input (exit 2) never produces partial output. Runs go in
//! parallel (`--jobs`); each is deterministic and the report is printed in
//! input order, so the output is the same whatever the number of jobs.
//! Times in the report and in the JUnit file are simulated, never the wall
//! clock.

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc;
use std::sync::Arc;

use picsim_emulator::image::Image;
use picsim_emulator::profile::Profile;
use picsim_emulator::{Mcu, McuOptions};
use picsim_peripherals::board_file::{self, MAX_BOARD_BYTES};
use picsim_peripherals::{Bench, BoardSpec};
use rayon::prelude::*;

use crate::chip::{McuChip, Stimulus};
use crate::error::CliError;
use crate::input;
use crate::out::outln;
use crate::output::AtomicFile;
use crate::scenario::{self, Scenario, MAX_SCENARIO_BYTES};
use crate::stimulus::{self, secs, Failure, Progress, ScenarioRun, Script};

/// Arguments of `picsim test`.
#[derive(clap::Args, Debug)]
pub struct TestArgs {
    /// Scenario files (TOML; format: docs/scenarios.md).
    #[arg(required = true, value_name = "SCENARIO")]
    pub scenarios: Vec<PathBuf>,
    /// Firmware image (HEX or ELF) for every scenario, instead of each
    /// one's `firmware`.
    #[arg(long, value_name = "FW")]
    pub firmware: Option<PathBuf>,
    /// Write a JUnit XML report to FILE once all scenarios have run (not
    /// written on bad input). Times in it are simulated seconds.
    #[arg(long, value_name = "FILE")]
    pub junit: Option<PathBuf>,
    /// Run up to N scenarios at once [default: the number of CPUs]. The
    /// output does not depend on it.
    #[arg(long, short = 'j', value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub jobs: Option<u16>,
    /// Write code coverage as LCOV, merged over the scenarios, to FILE
    /// (the firmware needs line information: its ELF, or the ELF beside
    /// the HEX); a summary goes to stderr.
    #[arg(long, value_name = "FILE")]
    pub coverage: Option<String>,
}

/// Chip warnings listed in a test case's JUnit output.
const MAX_WARNINGS: usize = 10;

/// A scenario checked and ready to run.
#[derive(Debug)]
struct Prepared {
    /// The path as given on the command line.
    path: String,
    scenario: Scenario,
    image: Image,
    clock_hz: f64,
    supply_v: f64,
    /// The steps, resolved (shared with the runs).
    script: Arc<Script>,
}

/// The board a scenario names: its file (relative to the scenario) or a
/// built-in board; two copies (the second to try the `set` steps on).
fn load_board(sc: &Scenario, dir: &Path) -> Result<(BoardSpec, BoardSpec, String), CliError> {
    let spot = &sc.board;
    let bad = |m: String| CliError::from(sc.error(spot.line, "board", m));
    let file = dir.join(&spot.value);
    if file.is_file() {
        let text = input::read_text(&file, "board", MAX_BOARD_BYTES, |e| {
            bad(format!("{}: cannot read: {e}", file.display()))
        })?;
        let name = file.display().to_string();
        let parse = || BoardSpec::parse(&name, &text).map_err(CliError::from);
        return Ok((parse()?, parse()?, spot.value.clone()));
    }
    if let Some(r) = board_file::builtin(&spot.value) {
        let a = r?;
        let b = board_file::builtin(&spot.value).expect("still built in")?;
        return Ok((a, b, spot.value.clone()));
    }
    let builtins: Vec<&str> = board_file::BUILTIN.iter().map(|(n, _, _)| *n).collect();
    Err(bad(format!(
        "`{}` is neither a file (no {}) nor a built-in board ({})",
        spot.value,
        file.display(),
        builtins.join(", ")
    )))
}

/// The board a scenario file names and its steps, ready to run on it
/// (for `picsim debug --scenario` and `picsim dap`): the scenario is read
/// and checked as `picsim test --firmware FW` would, with `firmware` in
/// place of the scenario's own.
pub(crate) fn scenario_setup(
    path: &Path,
    firmware: &(PathBuf, Image),
) -> Result<(BoardSpec, ScenarioRun), CliError> {
    let (p, board) = prepare(path, Some(firmware))?;
    let run = ScenarioRun::new(p.script, board.cycles_per_second());
    Ok((board, run))
}

/// Read, parse and check one scenario with its board and firmware; the
/// board comes back fresh for the run.
fn prepare(
    path: &Path,
    firmware: Option<&(PathBuf, Image)>,
) -> Result<(Prepared, BoardSpec), CliError> {
    let shown = path.display().to_string();
    let text = input::read_text(path, "scenario", MAX_SCENARIO_BYTES, |e| {
        CliError::Input(format!("{shown}: cannot read: {e}"))
    })?;
    let sc = scenario::parse(&shown, &text)?;
    let dir = path.parent().unwrap_or(Path::new(""));
    let image = match (firmware, &sc.firmware) {
        (Some((_, image)), _) => image.clone(),
        (None, Some(spot)) => {
            let fw = dir.join(&spot.value);
            input::load_image(&fw)
                .and_then(|i| input::with_symbols_beside(&fw, i))
                .map_err(|e| CliError::from(sc.error(spot.line, "firmware", e.to_string())))?
        }
        (None, None) => {
            return Err(CliError::from(sc.error(
                1,
                "firmware",
                "missing (required unless --firmware is given)",
            )))
        }
    };
    let (board, scratch, board_name) = load_board(&sc, dir)?;
    let ops = scenario::resolve(&sc, &board, &board_name, scratch, &image)?;
    let script = Arc::new(Script::new(&shown, &sc, ops));
    let p = Prepared {
        path: shown,
        scenario: sc,
        image,
        clock_hz: board.clock_hz,
        supply_v: board.supply_v,
        script,
    };
    Ok((p, board))
}

/// The result of one run.
#[derive(Debug, Clone)]
struct Outcome {
    /// The chip's cycle at the end.
    cycle: u64,
    /// Instruction cycles per second.
    cps: f64,
    failure: Option<Failure>,
    /// The run stopped with a panic (a picsim bug): its message.
    panic: Option<String>,
    /// Device report lines and chip warnings (JUnit system-out).
    notes: Vec<String>,
    /// The chip's counters, when it had them (`--coverage`).
    profile: Option<Box<Profile>>,
}

impl Outcome {
    fn seconds(&self) -> f64 {
        self.cycle as f64 / self.cps
    }
    fn passed(&self) -> bool {
        self.failure.is_none() && self.panic.is_none()
    }
}

/// The chip options of a prepared scenario (its board's clock and supply).
fn chip_options(p: &Prepared) -> McuOptions {
    McuOptions {
        clock_hz: p.clock_hz.round() as u32,
        vdd: p.supply_v,
        ..McuOptions::default()
    }
}

/// Run one prepared scenario on its board (with the chip's counters when
/// `profile`).
fn execute(p: &Prepared, board: BoardSpec, profile: bool) -> Outcome {
    let mut mcu = Mcu::new(&p.image, chip_options(p));
    if profile {
        mcu.enable_profile();
    }
    execute_on(p, board, mcu)
}

/// [`execute`] on a chip built from the scenario's image.
fn execute_on(p: &Prepared, board: BoardSpec, mcu: Mcu) -> Outcome {
    execute_with(p, board, McuChip::new(mcu)).0
}

/// Run the scenario on `chip` and a fresh board: the outcome, and the
/// board as the run left it.
fn execute_with(p: &Prepared, board: BoardSpec, chip: McuChip) -> (Outcome, Bench<McuChip>) {
    let cps = board.cycles_per_second();
    let mut bench = Bench::new(chip, cps, board.devices);
    bench.set_recording(false);
    let mut stim = ScenarioRun::new(Arc::clone(&p.script), cps);
    stimulus::run_to_end(&mut stim, &mut bench);
    let failure = match stim.progress() {
        Progress::Failed(f) => Some(f.clone()),
        _ => None,
    };
    let mut notes = bench.report();
    let warnings = bench.chip().0.warnings();
    for w in warnings.iter().take(MAX_WARNINGS) {
        let (cycle, text) = crate::event_trace::warning_line(w);
        notes.push(format!("warning: cycle {cycle}: {text}"));
    }
    // The chip keeps the first `log::WARNINGS_CAPACITY` and counts the rest.
    let total = warnings.len() as u64 + bench.chip().0.warnings_dropped();
    if total > MAX_WARNINGS as u64 {
        notes.push(format!(
            "warning: {} more warnings not shown",
            total - MAX_WARNINGS as u64
        ));
    }
    let profile = bench.chip_mut().0.take_profile().map(Box::new);
    let outcome = Outcome {
        cycle: bench.cycle(),
        cps,
        failure,
        panic: None,
        notes,
        profile,
    };
    (outcome, bench)
}

/// One run of the scenario at `path` for `picsim bench`: a chip built
/// for it and a closure that runs the scenario once on that chip and a
/// fresh board. Parsing and the chip's construction happen before the
/// closure, freeing the chip and the board after it (in
/// [`BenchEnd`]'s drop), so that only the run is timed.
pub(crate) fn bench_case(path: &Path) -> Result<(Mcu, BenchRun), CliError> {
    let (p, board) = prepare(path, None)?;
    let mcu = Mcu::new(&p.image, chip_options(&p));
    Ok((
        mcu,
        Box::new(move |chip| {
            let (o, mut bench) = execute_with(&p, board, chip);
            BenchEnd {
                cycle: o.cycle,
                passed: o.failure.is_none(),
                log: bench.chip_mut().take_log(),
                keep: Box::new((p, bench)),
            }
        }),
    ))
}

/// One timed scenario run of `picsim bench`.
pub(crate) type BenchRun = Box<dyn FnOnce(McuChip) -> BenchEnd>;

/// How a scenario run of `picsim bench` ended.
pub(crate) struct BenchEnd {
    /// Cycles run.
    pub cycle: u64,
    /// Every step passed.
    pub passed: bool,
    /// The board's input changes (when the chip was recording).
    pub log: Vec<Stimulus>,
    /// The scenario and the board after the run, to be freed untimed.
    keep: Box<(Prepared, Bench<McuChip>)>,
}

impl BenchEnd {
    /// The chip as the run left it.
    pub fn chip(&self) -> &Mcu {
        &self.keep.1.chip().0
    }
}

/// The scenario at `path` run with `firmware` (in place of its own) on a
/// chip with counters, after `setup` (which adds spans and returns what
/// it wants back): the counters at the end of the run, whether it passed
/// or not, and `setup`'s value.
pub(crate) fn profiled_run<T>(
    path: &Path,
    firmware: (PathBuf, Image),
    setup: impl FnOnce(&mut Mcu) -> T,
) -> Result<(Profile, T), CliError> {
    let (p, board) = prepare(path, Some(&firmware))?;
    let mut mcu = Mcu::new(&p.image, chip_options(&p));
    mcu.enable_profile();
    let t = setup(&mut mcu);
    let o = execute_on(&p, board, mcu);
    let profile = o.profile.expect("counters attached");
    Ok((*profile, t))
}

/// How one scenario run ended: what `picsim test` prints as its line.
#[derive(Debug, Clone, PartialEq)]
pub struct ScenarioReport {
    /// The chip's cycle at the end of the run.
    pub cycle: u64,
    /// The simulated time at the end of the run, in seconds.
    pub seconds: f64,
    /// The report line, exactly as `picsim test` prints it (`PASS ...` or
    /// `FAIL path: step N (line L) ...`).
    pub line: String,
    /// Every step passed.
    pub passed: bool,
}

/// Run the scenario file at `path` (format: `docs/scenarios.md`) as
/// `picsim test` does, with `firmware` (HEX or ELF) in place of the
/// scenario's own `firmware` when given. Bad input (an unreadable or
/// malformed scenario, board or firmware) is an error; a failed
/// expectation is a report with `passed == false`.
pub fn run_scenario(path: &Path, firmware: Option<&Path>) -> Result<ScenarioReport, CliError> {
    let firmware = firmware
        .map(|fw| Ok::<_, CliError>((fw.to_path_buf(), crate::load_firmware(fw)?)))
        .transpose()?;
    let (p, board) = prepare(path, firmware.as_ref())?;
    let o = execute(&p, board, false);
    Ok(ScenarioReport {
        cycle: o.cycle,
        seconds: o.seconds(),
        line: report_line(&p, &o),
        passed: o.passed(),
    })
}

/// [`execute`], with a panic turned into an outcome.
fn execute_caught(p: &Prepared, board: BoardSpec, profile: bool) -> Outcome {
    let cps = board.cycles_per_second();
    std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| execute(p, board, profile)))
        .unwrap_or_else(|e| {
            let msg = e
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| e.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "a panic".to_string());
            Outcome {
                cycle: 0,
                cps,
                failure: None,
                panic: Some(msg),
                notes: Vec::new(),
                profile: None,
            }
        })
}

/// The failure as one line: `step N (line L) {...}: at T s: what`.
fn failure_line(p: &Prepared, o: &Outcome) -> Option<String> {
    if let Some(m) = &o.panic {
        return Some(format!("internal error: picsim panicked: {m}"));
    }
    let f = o.failure.as_ref()?;
    Some(stimulus::failure_line(&p.script, f, o.cps))
}

/// The report line of one scenario.
fn report_line(p: &Prepared, o: &Outcome) -> String {
    match failure_line(p, o) {
        None => stimulus::pass_line(&p.script, o.seconds()),
        Some(f) => format!("FAIL {}: {f}", p.path),
    }
}

/// An XML attribute value: `& < > " '` as entities, tab/LF/CR as
/// character references (kept through attribute normalisation), other
/// characters XML 1.0 cannot carry as `\u{..}`.
fn xml(s: &str) -> String {
    escape(s, true)
}

/// XML element text: as [`xml`], but tab and LF stay as they are.
fn xml_text(s: &str) -> String {
    escape(s, false)
}

fn escape(s: &str, attr: bool) -> String {
    let mut out = String::with_capacity(s.len());
    for c in s.chars() {
        match c {
            '&' => out.push_str("&amp;"),
            '<' => out.push_str("&lt;"),
            '>' => out.push_str("&gt;"),
            '"' => out.push_str("&quot;"),
            '\'' => out.push_str("&apos;"),
            '\t' | '\n' if !attr => out.push(c),
            '\t' => out.push_str("&#9;"),
            '\n' => out.push_str("&#10;"),
            '\r' => out.push_str("&#13;"),
            c if (c as u32) < 0x20 || c == '\u{FFFE}' || c == '\u{FFFF}' => {
                out.push_str(&format!("\\u{{{:X}}}", c as u32));
            }
            c => out.push(c),
        }
    }
    out
}

/// The JUnit XML report: one testsuite, one testcase per scenario.
fn junit(preps: &[Prepared], outcomes: &[Outcome]) -> String {
    let failures = outcomes.iter().filter(|o| o.failure.is_some()).count();
    let errors = outcomes.iter().filter(|o| o.panic.is_some()).count();
    let total: f64 = outcomes.iter().map(Outcome::seconds).sum();
    let head = format!(
        "name=\"picsim test\" tests=\"{}\" failures=\"{failures}\" errors=\"{errors}\" time=\"{}\"",
        outcomes.len(),
        secs(total)
    );
    let mut x = String::from("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    x.push_str(&format!("<testsuites {head}>\n"));
    x.push_str(&format!("  <testsuite {head} skipped=\"0\">\n"));
    for (p, o) in preps.iter().zip(outcomes) {
        x.push_str(&format!(
            "    <testcase classname=\"{}\" name=\"{}\" time=\"{}\"",
            xml(&p.path),
            xml(&p.scenario.name),
            secs(o.seconds())
        ));
        if o.passed() && o.notes.is_empty() {
            x.push_str("/>\n");
            continue;
        }
        x.push_str(">\n");
        if let Some(m) = &o.panic {
            let msg = format!("internal error: picsim panicked: {m}");
            x.push_str(&format!(
                "      <error message=\"{}\" type=\"panic\">{}</error>\n",
                xml(&msg),
                xml_text(&msg)
            ));
        }
        if let Some(f) = &o.failure {
            let step = &p.scenario.steps[f.step];
            let message = failure_line(p, o).unwrap_or_default();
            let body = format!(
                "{}\n{}\nat {} s (cycle {})\n{}",
                p.path,
                step.label(),
                secs(f.cycle as f64 / o.cps),
                f.cycle,
                f.what
            );
            x.push_str(&format!(
                "      <failure message=\"{}\" type=\"{}\">{}</failure>\n",
                xml(&message),
                step.kind(),
                xml_text(&body)
            ));
        }
        if !o.notes.is_empty() {
            x.push_str(&format!(
                "      <system-out>{}</system-out>\n",
                xml_text(&(o.notes.join("\n") + "\n"))
            ));
        }
        x.push_str("    </testcase>\n");
    }
    x.push_str("  </testsuite>\n</testsuites>\n");
    x
}

/// Run `picsim test`.
pub fn run(a: &TestArgs) -> Result<ExitCode, CliError> {
    let firmware = match &a.firmware {
        Some(fw) => {
            let image = input::load_image(fw)
                .and_then(|i| input::with_symbols_beside(fw, i))
                .map_err(|e| CliError::Input(format!("--firmware: {e}")))?;
            Some((fw.clone(), image))
        }
        None => None,
    };
    // Everything is checked before anything runs.
    let mut preps = Vec::with_capacity(a.scenarios.len());
    let mut boards = Vec::with_capacity(a.scenarios.len());
    for path in &a.scenarios {
        let (p, board) = prepare(path, firmware.as_ref())?;
        preps.push(p);
        boards.push(board);
    }
    let n = preps.len();
    let mut coverage_sink = None;
    if let Some(spec) = &a.coverage {
        for p in &preps {
            crate::coverage::check_lines(&p.image, &p.path)?;
        }
        let sink = crate::output::Sink::open(spec).map_err(|e| CliError::write(spec, e))?;
        coverage_sink = Some((spec.clone(), sink));
    }
    let profile = coverage_sink.is_some();
    let jobs = a.jobs.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        usize::from,
    );
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(jobs.min(n).max(1))
        .thread_name(|i| format!("test-{i}"))
        .build()
        .map_err(|e| CliError::Input(format!("test: cannot start {jobs} threads: {e}")))?;
    let cancel = AtomicBool::new(false);
    let mut outcomes: Vec<Option<Outcome>> = vec![None; n];
    let mut printed = 0;
    let mut print_error = None;
    let (tx, rx) = mpsc::channel::<(usize, Outcome)>();
    std::thread::scope(|s| {
        let (preps, cancel, pool) = (&preps, &cancel, &pool);
        let work: Vec<(usize, BoardSpec)> = boards.into_iter().enumerate().collect();
        s.spawn(move || {
            pool.install(|| {
                work.into_par_iter().for_each_with(tx, |tx, (i, board)| {
                    if cancel.load(Ordering::Relaxed) {
                        return;
                    }
                    let _ = tx.send((i, execute_caught(&preps[i], board, profile)));
                });
            });
        });
        // Print in input order as soon as each scenario and all before it
        // are done.
        for (i, o) in rx.iter() {
            outcomes[i] = Some(o);
            while printed < n {
                let Some(o) = &outcomes[printed] else {
                    break;
                };
                if print_error.is_none() {
                    if let Err(e) = outln!("{}", report_line(&preps[printed], o)) {
                        print_error = Some(e);
                        cancel.store(true, Ordering::Relaxed);
                    }
                }
                printed += 1;
            }
        }
    });
    if let Some(e) = print_error {
        return Err(e);
    }
    let outcomes: Vec<Outcome> = outcomes
        .into_iter()
        .map(|o| o.expect("every scenario ran"))
        .collect();
    let passed = outcomes.iter().filter(|o| o.passed()).count();
    outln!("{passed} passed, {} failed", n - passed)?;
    if coverage_sink.is_some() {
        let mut cov = crate::coverage::Coverage::default();
        for (p, o) in preps.iter().zip(&outcomes) {
            if let Some(prof) = &o.profile {
                cov.add(&p.image, &prof.flat());
            }
        }
        crate::coverage::write_coverage(coverage_sink.take(), &cov)?;
    }
    if let Some(path) = &a.junit {
        let text = junit(&preps, &outcomes);
        let shown = path.display().to_string();
        let mut f = AtomicFile::create(path).map_err(|e| CliError::write(&shown, e))?;
        f.write_all(text.as_bytes())
            .map_err(|e| CliError::write(&shown, e))?;
        f.commit().map_err(|e| CliError::write(&shown, e))?;
    }
    Ok(ExitCode::from(if passed == n { 0 } else { 1 }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quoting_and_xml_escaping() {
        assert_eq!(
            xml("a<b>&\"'\n\u{1}"),
            "a&lt;b&gt;&amp;&quot;&apos;&#10;\\u{1}"
        );
    }
}
