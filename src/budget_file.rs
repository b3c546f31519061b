//! Budget files (format: docs/budgets.md): limits on a firmware's cycles,
//! stack, memory and interrupt latency, measured over a run of the
//! firmware on a board or over a scenario, with the chip's counters
//! (`picsim_emulator::profile`).
//!
//! Parsing goes through the project's TOML reader (`toml_file`): every
//! error names the file, the line and the key; an unknown key is an error.
//! Measurement is deterministic: the same firmware and file give the same
//! figures, and the lines come out in file order.

use std::path::Path;

use picsim_emulator::image::{Image, SymbolKind};
use picsim_emulator::profile::{Entry, Profile, RoutineStats};
use picsim_emulator::{Mcu, McuOptions, NoObserver, StopReason};
use picsim_firmware_asm::asm::{stack_depth, StackDepth};
use picsim_firmware_asm::firmware::ObservedMcu;
use picsim_peripherals::board_file::BoardSpec;
use picsim_peripherals::toml_file::{self, Item, Table, Value};
use picsim_peripherals::Bench;

use crate::error::CliError;

/// The limits a file can set on the whole firmware (top level).
pub const FIGURES: [&str; 6] = [
    "program_words",
    "ram_bytes",
    "eeprom_bytes",
    "stack_static",
    "stack_runtime",
    "isr_latency",
];

/// What a routine or span limit bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Stat {
    /// The longest call (span).
    Worst,
    /// The mean over calls, rounded up.
    Mean,
    /// All calls together.
    Total,
}

impl Stat {
    const ALL: [(&'static str, Stat); 3] = [
        ("worst", Stat::Worst),
        ("mean", Stat::Mean),
        ("total", Stat::Total),
    ];
}

/// A value poked before each measured call (see docs/budgets.md).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Inputs {
    /// The data symbol (or address) written.
    pub symbol: String,
    /// First value.
    pub from: u8,
    /// Last value (inclusive).
    pub to: u8,
    /// Cycles each call may take before it counts as not returning.
    pub cycles: u64,
}

/// What a timed limit measures.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum Target {
    /// A routine: the label of its entry.
    Routine(String),
    /// From one label (or address) to another.
    Span(String, String),
}

/// One cycle limit of a routine or a span.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Timed {
    /// The name printed (`key`, or `NAME.STAT`).
    pub key: String,
    /// What is timed.
    pub target: Target,
    /// Which statistic.
    pub stat: Stat,
    /// The limit in cycles.
    pub limit: u64,
    /// Include the cycles spent in interrupts (default true).
    pub interrupts: bool,
    /// Values poked before separate calls.
    pub inputs: Option<Inputs>,
    /// The line of its table, for messages.
    pub line: usize,
}

/// The run the figures are measured over (`[run]`).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct RunSpec {
    /// Board file (relative to the budget file) or built-in board name.
    pub board: Option<String>,
    /// Cycle limit of the run.
    pub cycles: Option<u64>,
    /// Or simulated time.
    pub time: Option<String>,
    /// End the run on the `until_count`-th arrival at this label.
    pub until: Option<String>,
    /// See `until` (default 1).
    pub until_count: u64,
}

/// A parsed budget file.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BudgetFile {
    /// The file as named.
    pub name: String,
    /// The run.
    pub run: RunSpec,
    /// Whole-firmware limits (key, limit), in file order.
    pub figures: Vec<(String, u64)>,
    /// Routine and span limits, in file order.
    pub timed: Vec<Timed>,
}

fn int(t: &Table, key: &str) -> Result<Option<u64>, CliError> {
    match t.get(key) {
        None => Ok(None),
        Some(Item {
            value: Value::Int(n),
            line,
        }) => {
            if *n < 0 {
                Err(CliError::from(t.error_at(
                    *line,
                    key,
                    format!("{n} is negative"),
                )))
            } else {
                Ok(Some(*n as u64))
            }
        }
        Some(Item { line, .. }) => Err(CliError::from(t.error_at(
            *line,
            key,
            "expected a whole number of cycles, bytes or levels",
        ))),
    }
}

impl BudgetFile {
    /// Parse the text of budget file `name`.
    pub fn parse(name: &str, text: &str) -> Result<BudgetFile, CliError> {
        let root = toml_file::parse(name, text)?;
        let mut figures = Vec::new();
        for k in FIGURES {
            if let Some(v) = int(&root, k)? {
                figures.push((k.to_string(), v));
            }
        }
        // File order for the figures.
        figures.sort_by_key(|(k, _)| {
            root.entries()
                .iter()
                .position(|(e, _)| e == k)
                .unwrap_or(usize::MAX)
        });
        let run = match root.table_opt("run")? {
            None => RunSpec {
                board: None,
                cycles: None,
                time: None,
                until: None,
                until_count: 1,
            },
            Some(t) => {
                let r = RunSpec {
                    board: t.str_opt("board")?.map(String::from),
                    cycles: int(t, "cycles")?,
                    time: t.str_opt("time")?.map(String::from),
                    until: t.str_opt("until")?.map(String::from),
                    until_count: int(t, "until_count")?.unwrap_or(1).max(1),
                };
                if let Some(s) = &r.time {
                    picsim_peripherals::duration::Duration::parse(s)
                        .map_err(|m| CliError::from(t.error("time", m)))?;
                }
                if r.cycles.is_some() && r.time.is_some() {
                    return Err(CliError::from(
                        t.error("time", "give `cycles` or `time`, not both"),
                    ));
                }
                t.finish("known: board, cycles, time, until, until_count")?;
                r
            }
        };
        let mut timed = Vec::new();
        for (section, is_span) in [("routine", false), ("span", true)] {
            for t in root.tables(section)? {
                let (target, default_name) = if is_span {
                    let from = t.str("from")?.to_string();
                    let to = t.str("to")?.to_string();
                    let n = format!("{from}..{to}");
                    (Target::Span(from, to), n)
                } else {
                    let n = t.str("name")?.to_string();
                    (Target::Routine(n.clone()), n)
                };
                let key = t.str_opt("key")?.map(String::from);
                let interrupts = t.bool_opt("interrupts")?.unwrap_or(true);
                let inputs = match t.table_opt("inputs")? {
                    None => None,
                    Some(i) if !is_span => {
                        let byte = |k: &str| -> Result<u8, CliError> {
                            let v = int(i, k)?
                                .ok_or_else(|| CliError::from(i.error(k, "missing (required)")))?;
                            u8::try_from(v).map_err(|_| {
                                CliError::from(i.error(k, format!("{v} is not a byte (0..=255)")))
                            })
                        };
                        let inp = Inputs {
                            symbol: i.str("symbol")?.to_string(),
                            from: byte("from")?,
                            to: byte("to")?,
                            cycles: int(i, "cycles")?.unwrap_or(1_000_000),
                        };
                        if inp.from > inp.to {
                            return Err(CliError::from(i.error("to", "below `from`")));
                        }
                        i.finish("known: symbol, from, to, cycles")?;
                        Some(inp)
                    }
                    Some(_) => {
                        return Err(CliError::from(
                            t.error("inputs", "only a [[routine]] takes inputs"),
                        ))
                    }
                };
                let mut n = 0;
                for (s, stat) in Stat::ALL {
                    if let Some(limit) = int(t, s)? {
                        n += 1;
                        timed.push(Timed {
                            key: key.clone().unwrap_or_else(|| format!("{default_name}.{s}")),
                            target: target.clone(),
                            stat,
                            limit,
                            interrupts,
                            inputs: inputs.clone(),
                            line: t.line,
                        });
                    }
                }
                if n == 0 {
                    return Err(CliError::from(t.error(
                        "worst",
                        "no limit: give `worst`, `mean` or `total` (cycles)",
                    )));
                }
                if n > 1 && key.is_some() {
                    return Err(CliError::from(t.error(
                        "key",
                        "one `key` names one limit: give one of worst, mean, total",
                    )));
                }
                t.finish(if is_span {
                    "known: from, to, key, worst, mean, total, interrupts"
                } else {
                    "known: name, key, worst, mean, total, interrupts, inputs"
                })?;
            }
        }
        root.finish(&format!(
            "known: {}, [run], [[routine]], [[span]]",
            FIGURES.join(", ")
        ))?;
        if figures.is_empty() && timed.is_empty() {
            return Err(CliError::Input(format!("{name}: no limits")));
        }
        Ok(BudgetFile {
            name: name.to_string(),
            run,
            figures,
            timed,
        })
    }

    /// Whether any figure needs a run of the firmware.
    pub fn needs_run(&self) -> bool {
        !self.timed.is_empty()
            || self
                .figures
                .iter()
                .any(|(k, _)| k == "stack_runtime" || k == "isr_latency")
    }
}

/// One figure against its limit.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Line {
    /// Name.
    pub key: String,
    /// Measured value (`None`: could not be measured, with why).
    pub measured: Result<u64, String>,
    /// Limit.
    pub limit: u64,
}

impl Line {
    /// Within the limit.
    pub fn ok(&self) -> bool {
        matches!(self.measured, Ok(m) if m <= self.limit)
    }
}

impl std::fmt::Display for Line {
    /// `key  measured <= limit  ok|EXCEEDED` (as `picsim budget` always
    /// printed), `not measured: why` in place of the figure.
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match &self.measured {
            Ok(m) => write!(
                f,
                "{:<14} {:>12} <= {:<12} {}",
                self.key,
                m,
                self.limit,
                if self.ok() { "ok" } else { "EXCEEDED" }
            ),
            Err(why) => write!(
                f,
                "{:<14} {:>12} <= {:<12} EXCEEDED (not measured: {why})",
                self.key, "-", self.limit
            ),
        }
    }
}

/// A program address of the image: a code label or a number.
pub fn code_addr(image: &Image, s: &str) -> Option<u16> {
    if let Some(sym) = image
        .symbols
        .iter()
        .find(|x| x.name == s && x.kind == SymbolKind::Code)
    {
        return Some(sym.value as u16 & 0x1FFF);
    }
    crate::error::parse_number("", s)
        .ok()
        .filter(|&v| v < 0x2000)
        .map(|v| v as u16)
}

/// The figures of a run, for [`check`].
#[derive(Debug, Default)]
pub struct Runs {
    /// The main run's counters (a run on the board, or the scenario).
    pub main: Option<Profile>,
    /// Per limit with inputs (index in `timed`): the counters of each
    /// input's call.
    pub inputs: Vec<(usize, Vec<Profile>)>,
    /// Indices of the spans in the main run's profile, per timed limit.
    pub spans: Vec<Option<usize>>,
}

fn stats_of(p: &Profile, addr: u16) -> RoutineStats {
    let mut out = RoutineStats::default();
    for e in [Entry::Call(addr), Entry::Interrupt] {
        if e.addr() != addr {
            continue;
        }
        if let Some(i) = p.context_index(e) {
            let s = p.stats(i);
            if s.calls == 0 {
                continue;
            }
            if out.calls == 0 {
                out = s;
            } else {
                out.calls += s.calls;
                out.worst_wall = out.worst_wall.max(s.worst_wall);
                out.worst_own = out.worst_own.max(s.worst_own);
                out.best_own = out.best_own.min(s.best_own);
                out.total_wall += s.total_wall;
                out.total_own += s.total_own;
            }
        }
    }
    out
}

fn stat_value(stat: Stat, calls: u64, worst: u64, total: u64) -> u64 {
    match stat {
        Stat::Worst => worst,
        Stat::Total => total,
        Stat::Mean => total.div_ceil(calls.max(1)),
    }
}

/// Every limit of `b` against the measurements, in file order (figures
/// first, as written, then the routines and spans).
pub fn check(b: &BudgetFile, image: &Image, runs: &Runs) -> Vec<Line> {
    let all: Vec<&Profile> = runs
        .main
        .iter()
        .chain(runs.inputs.iter().flat_map(|(_, v)| v.iter()))
        .collect();
    let mut lines = Vec::new();
    for (k, limit) in &b.figures {
        let measured = match k.as_str() {
            "program_words" => Ok(image.words_used() as u64),
            "eeprom_bytes" => Ok(image.eeprom.iter().filter(|e| e.is_some()).count() as u64),
            "ram_bytes" => image
                .symbols
                .iter()
                .find(|s| s.name == "FW_RAM_BYTES")
                .map(|s| u64::from(s.value))
                .ok_or_else(|| "the image has no FW_RAM_BYTES symbol".to_string()),
            "stack_static" => match stack_depth(image) {
                (StackDepth::Bounded(m), None) => Ok(u64::from(m)),
                (StackDepth::Bounded(m), Some(StackDepth::Bounded(i))) => Ok(u64::from(m + i + 1)),
                _ => {
                    Err("the static call depth is unbounded (recursion or a computed call)".into())
                }
            },
            "stack_runtime" => Ok(all
                .iter()
                .map(|p| u64::from(p.max_depth()))
                .max()
                .unwrap_or(0)),
            "isr_latency" => all
                .iter()
                .filter_map(|p| p.worst_latency())
                .max()
                .ok_or_else(|| "no interrupt was taken".to_string()),
            _ => Err("unknown".into()),
        };
        lines.push(Line {
            key: k.clone(),
            measured,
            limit: *limit,
        });
    }
    for (i, t) in b.timed.iter().enumerate() {
        let measured = match &t.target {
            Target::Routine(name) => {
                let addr = code_addr(image, name);
                let profiles: Vec<&Profile> = match runs.inputs.iter().find(|(k, _)| *k == i) {
                    Some((_, v)) => v.iter().collect(),
                    None => runs.main.iter().collect(),
                };
                match addr {
                    None => Err(format!("no code label `{name}`")),
                    Some(a) => {
                        let mut s = RoutineStats::default();
                        for p in profiles {
                            let x = stats_of(p, a);
                            if x.calls == 0 {
                                if t.inputs.is_some() {
                                    s.calls = 0;
                                    break;
                                }
                                continue;
                            }
                            s.calls += x.calls;
                            s.worst_wall = s.worst_wall.max(x.worst_wall);
                            s.worst_own = s.worst_own.max(x.worst_own);
                            s.total_wall += x.total_wall;
                            s.total_own += x.total_own;
                        }
                        if s.calls == 0 {
                            Err(format!("`{name}` never returned in the run"))
                        } else if t.interrupts {
                            Ok(stat_value(t.stat, s.calls, s.worst_wall, s.total_wall))
                        } else {
                            Ok(stat_value(t.stat, s.calls, s.worst_own, s.total_own))
                        }
                    }
                }
            }
            Target::Span(from, to) => {
                match (runs.main.as_ref(), runs.spans.get(i).copied().flatten()) {
                    (Some(p), Some(k)) => {
                        let s = p.spans()[k];
                        if s.count == 0 {
                            Err(format!("`{from}` was never followed by `{to}`"))
                        } else if t.interrupts {
                            Ok(stat_value(t.stat, s.count, s.worst_wall, s.total_wall))
                        } else {
                            Ok(stat_value(t.stat, s.count, s.worst_own, s.total_own))
                        }
                    }
                    _ => Err("not run".into()),
                }
            }
        };
        lines.push(Line {
            key: t.key.clone(),
            measured,
            limit: t.limit,
        });
    }
    lines
}

/// Resolve every label the file names in `image` (before anything runs).
pub fn check_labels(b: &BudgetFile, image: &Image, fw: &str) -> Result<(), CliError> {
    let mut names: Vec<&str> = b.run.until.iter().map(String::as_str).collect();
    for t in &b.timed {
        match &t.target {
            Target::Routine(n) => names.push(n),
            Target::Span(f, to) => {
                names.push(f);
                names.push(to);
            }
        }
    }
    for n in names {
        if code_addr(image, n).is_none() {
            return Err(CliError::Input(format!(
                "{fw}: the image has no code symbol `{n}` (use an ELF or a built image)"
            )));
        }
    }
    for t in &b.timed {
        if let Some(i) = &t.inputs {
            if image.symbol(&i.symbol).is_none()
                && crate::error::parse_number("", &i.symbol).is_err()
            {
                return Err(CliError::Input(format!(
                    "{fw}: the image has no symbol `{}` (named by {}:{})",
                    i.symbol, b.name, t.line
                )));
            }
        }
    }
    Ok(())
}

/// The board of the `[run]` section: a file relative to the budget file,
/// or a built-in board; the bare chip when none.
pub fn run_board(b: &BudgetFile, budget_dir: &Path) -> Result<BoardSpec, CliError> {
    match &b.run.board {
        None => Ok(BoardSpec::bare(20e6)),
        Some(name) => {
            let p = budget_dir.join(name);
            let spec = if p.exists() {
                p.display().to_string()
            } else {
                name.clone()
            };
            crate::board_run::load_board(&spec).map(|(b, _)| b)
        }
    }
}

/// Add the file's spans to a chip's counters; their indices per timed
/// limit.
pub fn add_spans(b: &BudgetFile, image: &Image, mcu: &mut Mcu) -> Vec<Option<usize>> {
    let p = mcu.profile_mut().expect("counters attached");
    b.timed
        .iter()
        .map(|t| match &t.target {
            Target::Span(f, to) => Some(p.add_span(
                code_addr(image, f).unwrap_or(0),
                code_addr(image, to).unwrap_or(0),
            )),
            Target::Routine(_) => None,
        })
        .collect()
}

/// A chip for `image` on `board` with counters.
fn chip(image: &Image, board: &BoardSpec) -> Mcu {
    let mut mcu = Mcu::new(
        image,
        McuOptions {
            clock_hz: (board.cycles_per_second() * 4.0).round() as u32,
            vdd: board.supply_v,
            ..McuOptions::default()
        },
    );
    mcu.enable_profile();
    mcu
}

/// The run's cycle limit (default 10 simulated seconds).
fn run_cycles(b: &BudgetFile, board: &BoardSpec) -> u64 {
    let cps = board.cycles_per_second();
    match (&b.run.cycles, &b.run.time) {
        (Some(c), _) => *c,
        (None, Some(t)) => picsim_peripherals::duration::Duration::parse(t)
            .map(|d| d.cycles(cps))
            .unwrap_or(0),
        (None, None) => (10.0 * cps).round() as u64,
    }
}

/// Run `mcu` on `board` to `cycles`, or to the `until`-th arrival at
/// `until` (the chip stops before executing it); returns the chip.
fn run_on_board(mut mcu: Mcu, board: BoardSpec, cycles: u64, until: Option<(u16, u64)>) -> Mcu {
    let cps = board.cycles_per_second();
    if let Some((a, _)) = until {
        mcu.set_breakpoint(Some(a));
    }
    let mut bench = Bench::new(ObservedMcu::new(mcu, NoObserver), cps, board.devices);
    bench.set_recording(false);
    let mut arrivals = 0;
    while !bench.done() && bench.cycle() < cycles {
        bench.step(cycles);
        if let Some(StopReason::Breakpoint(a)) = bench.chip_mut().take_stop() {
            arrivals += 1;
            if until.is_some_and(|(_, n)| arrivals >= n) {
                break;
            }
            // Step over the breakpoint: one instruction without it.
            bench.chip_mut().mcu.set_breakpoint(None);
            let c = bench.cycle();
            bench.step(c + 1);
            bench.chip_mut().mcu.set_breakpoint(Some(a));
        }
    }
    let mut m = bench.chip().mcu.clone();
    m.set_breakpoint(None);
    m
}

/// Builds the run's board afresh (a board's devices cannot be copied).
pub type MakeBoard = dyn Fn() -> Result<BoardSpec, CliError>;

/// The main run's counters, the input sweeps' and the span indices.
pub type Measured = (Profile, Vec<(usize, Vec<Profile>)>, Vec<Option<usize>>);

/// The main run on the `[run]` board (with the spans), and the input sweeps.
pub fn measure_run(b: &BudgetFile, image: &Image, mk: &MakeBoard) -> Result<Measured, CliError> {
    let board = mk()?;
    let cycles = run_cycles(b, &board);
    let mut mcu = chip(image, &board);
    let spans = add_spans(b, image, &mut mcu);
    let until = b
        .run
        .until
        .as_deref()
        .and_then(|u| code_addr(image, u))
        .map(|a| (a, b.run.until_count));
    let mut mcu = run_on_board(mcu, board, cycles, until);
    let main = mcu.take_profile().expect("counters attached");
    Ok((main, sweeps(b, image, mk, cycles)?, spans))
}

/// For each routine limit with inputs: a run from reset to the routine's
/// first entry, then for each value a copy of the chip there with the
/// value poked, run alone until the call returns (the board's devices
/// cannot be copied: the routine must not need them).
pub fn sweeps(
    b: &BudgetFile,
    image: &Image,
    mk: &MakeBoard,
    cycles: u64,
) -> Result<Vec<(usize, Vec<Profile>)>, CliError> {
    let mut out = Vec::new();
    for (i, t) in b.timed.iter().enumerate() {
        let (Target::Routine(name), Some(inp)) = (&t.target, &t.inputs) else {
            continue;
        };
        let Some(entry) = code_addr(image, name) else {
            continue;
        };
        let addr = image
            .symbol(&inp.symbol)
            .map(|s| s.value as u16)
            .or_else(|| {
                crate::error::parse_number("", &inp.symbol)
                    .ok()
                    .map(|v| v as u16)
            })
            .unwrap_or(0);
        let board = mk()?;
        let snap = run_on_board(chip(image, &board), board, cycles, Some((entry, 1)));
        let mut profiles = Vec::new();
        if snap.pc() == entry && snap.stack_depth() > 0 {
            // The call returns to the word after its CALL: the top of the
            // stack.
            let ret = snap.stack_slots()[(snap.stack_pointer().wrapping_sub(1) & 7) as usize];
            let mut edges = Vec::new();
            for v in inp.from..=inp.to {
                let mut m = snap.clone();
                m.poke(addr, v);
                m.set_breakpoint(Some(ret));
                let end = m.cycle() + inp.cycles;
                // The board's pins are still watched: drop their edges.
                while m.run_until(end) == StopReason::PinChange {
                    edges.clear();
                    m.take_edges(&mut edges);
                }
                profiles.push(m.take_profile().expect("counters attached"));
            }
        }
        out.push((i, profiles));
    }
    Ok(out)
}
