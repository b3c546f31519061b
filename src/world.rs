//! `picsim run [FIRMWARE] --maze M`: the firmware on the chip, wired to the
//! robot's board, in a maze; optionally with the event trace (`--trace`),
//! routine calls (`--trace-calls`), the instruction trace for a cycle window
//! (`--trace-insn --from --to`), a VCD (`--vcd`), an SVG plot (`--svg`) and
//! an animated HTML replay (`--html`).

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;
use std::time::Instant;

use picsim_emulator::image::Image;
use picsim_emulator::pins::Pin;
use picsim_emulator::trace::InsnTracer;
use picsim_emulator::{Mcu, McuOptions};
use picsim_peripherals::{builtin_maze, Board, EventKind, Maze, Outcome, Simulation, Summary};

use crate::error::CliError;
use crate::event_trace::{self, fnv64, Header, Probes, Routine, TraceChip};
use crate::html_replay;
use crate::input::{self, MAX_FILE};
use crate::out::{self, errln};
use crate::output::Sink;
use crate::svg_out;
use crate::vcd_out::{self, Sample};

/// The optional outputs of a maze run.
#[derive(Debug, Default, Clone)]
pub struct Outputs {
    /// Event trace destination.
    pub trace: Option<String>,
    /// Routines whose calls and returns go into the event trace.
    pub trace_calls: Vec<String>,
    /// Instruction trace destination.
    pub trace_insn: Option<String>,
    /// Extra register columns of the instruction trace.
    pub trace_regs: Vec<u16>,
    /// Instruction trace window `[from, to)`.
    pub from: u64,
    /// End of the window (exclusive).
    pub to: u64,
    /// VCD destination.
    pub vcd: Option<String>,
    /// Registers in the VCD: (name, address).
    pub vcd_regs: Vec<(String, u16)>,
    /// SVG destination.
    pub svg: Option<String>,
    /// HTML replay destination.
    pub html: Option<String>,
    /// An output is on stdout: the summary goes to stderr.
    pub summary_to_stderr: bool,
}

/// What a maze run needs.
#[derive(Debug)]
pub struct WorldRun<'a> {
    /// `--coverage` and `--profile`.
    pub analysis: crate::coverage::Analysis,
    /// The firmware.
    pub image: &'a Image,
    /// Its name for trace headers (file name, or `built-in`).
    pub firmware_name: String,
    /// Built-in maze name or maze file.
    pub maze: &'a str,
    /// Board file or `robot` (`None`: the default robot).
    pub board: Option<&'a str>,
    /// Seed for sensor noise/jitter.
    pub seed: u64,
    /// Sensor noise override in mV (`None`: the board's).
    pub noise_mv: Option<f64>,
    /// Simulated-time limit in seconds (`None`: the board's).
    pub max_time: Option<f64>,
    /// Where to write every UART line as sent.
    pub uart: Option<&'a str>,
    /// Clock override in Hz (`None`: the board's).
    pub clock_hz: Option<u32>,
    /// Traces and plots.
    pub outputs: Outputs,
}

/// Load a maze: a built-in name, else a file. Also returns the header text
/// (name and hash of the maze text).
pub fn load_maze(spec: &str) -> Result<(Maze, String), CliError> {
    if let Some(m) = builtin_maze(spec) {
        let text = picsim_peripherals::builtin_mazes()
            .iter()
            .find(|b| b.0 == spec)
            .map(|b| b.2)
            .unwrap_or_default();
        let maze = m?;
        return Ok((
            maze,
            format!("{spec} fnv64={:016X}", fnv64(text.as_bytes())),
        ));
    }
    let path = Path::new(spec);
    if !path.exists() {
        let names: Vec<&str> = picsim_peripherals::builtin_mazes()
            .iter()
            .map(|m| m.0)
            .collect();
        return Err(CliError::Usage(format!(
            "--maze: '{spec}' is neither a built-in maze ({}) nor a file",
            names.join(", ")
        )));
    }
    let text = input::read_text(path, "maze", MAX_FILE, |e| {
        CliError::Input(format!("{spec}: {e}"))
    })?;
    let maze = Maze::parse(&path.display().to_string(), &text)?;
    Ok((
        maze,
        format!("{} fnv64={:016X}", file_name(path), fnv64(text.as_bytes())),
    ))
}

/// Load the robot's board: the built-in `robot`, or a board file; also
/// returns the header text (name and hash).
pub fn load_board(spec: &str) -> Result<(Board, String), CliError> {
    let path = Path::new(spec);
    if spec == "robot" && !path.exists() {
        return Ok((Board::default(), "default".to_string()));
    }
    let text = input::read_text(path, "board", MAX_FILE, |e| {
        CliError::Input(format!("{}: {e}", path.display()))
    })?;
    let board = Board::parse(&path.display().to_string(), &text)?;
    Ok((
        board,
        format!("{} fnv64={:016X}", file_name(path), fnv64(text.as_bytes())),
    ))
}

fn file_name(p: &Path) -> String {
    p.file_name()
        .map(|n| n.to_string_lossy().into_owned())
        .unwrap_or_else(|| p.display().to_string())
}

/// Resolve `--trace-calls` names against the image's code symbols.
fn routines(image: &Image, names: &[String]) -> Result<Vec<Routine>, CliError> {
    if !names.is_empty() && image.symbols.is_empty() {
        return Err(CliError::Usage(
            "--trace-calls: the firmware has no symbols (give an ELF image)".into(),
        ));
    }
    names
        .iter()
        .map(|n| match image.symbol(n) {
            Some(s) if s.kind == picsim_emulator::image::SymbolKind::Code => Ok(Routine {
                name: n.clone(),
                addr: (s.value & 0x1FFF) as u16,
            }),
            _ => Err(CliError::Usage(format!(
                "--trace-calls: '{n}' is not a code label of the firmware"
            ))),
        })
        .collect()
}

/// Open the output `spec` names (a path or `-`), if any: the sink with
/// its name for messages.
pub(crate) fn open(spec: &Option<String>) -> Result<Option<(String, Sink)>, CliError> {
    spec.as_ref()
        .map(|s| {
            Sink::open(s)
                .map(|k| (s.clone(), k))
                .map_err(|e| CliError::write(s, e))
        })
        .transpose()
}

/// The instruction tracer of `--trace-insn` (when given): its window,
/// registers and header (this picsim, `run_line` about the run, the
/// numbers note) written for `program`.
pub(crate) fn insn_tracer(
    spec: &Option<String>,
    regs: &[u16],
    (from, to): (u64, u64),
    program: &str,
    run_line: String,
) -> Result<Option<(InsnTracer<Sink>, u64, u64)>, CliError> {
    let Some((spec, sink)) = open(spec)? else {
        return Ok(None);
    };
    let mut t = InsnTracer::new(sink, regs.to_vec()).window(from, to);
    let extra = vec![
        format!("picsim={}", crate::VERSION),
        run_line,
        "numbers are hexadecimal (CYCLE, PC, OP, registers); see docs/traces.md".to_string(),
    ];
    t.header(program, &extra)
        .map_err(|e| CliError::write(&spec, e))?;
    Ok(Some((t, from, to)))
}

/// Finish and commit the instruction trace the probes hold, if any.
pub(crate) fn finish_insn_trace(
    probes: &mut Probes,
    spec: &Option<String>,
) -> Result<(), CliError> {
    if let (Some((t, _, _)), Some(spec)) = (probes.insn.take(), spec) {
        let sink = t.finish().map_err(|e| CliError::write(spec, e))?;
        sink.commit().map_err(|e| CliError::write(spec, e))?;
    }
    Ok(())
}

/// The chip of a robot board run: `image` at the board's clock and supply
/// voltage.
pub fn board_mcu(image: &Image, board: &Board) -> Mcu {
    Mcu::new(
        image,
        McuOptions {
            clock_hz: board.clock_hz as u32,
            vdd: board.supply_v,
            ..McuOptions::default()
        },
    )
}

/// Write one output: `f` fills the sink, then the sink is committed
/// (nothing is visible before); an error names the output.
pub(crate) fn write_out(
    out: Option<(String, Sink)>,
    f: impl FnOnce(&mut Sink) -> std::io::Result<()>,
) -> Result<(), CliError> {
    if let Some((spec, mut sink)) = out {
        f(&mut sink).map_err(|e| CliError::write(&spec, e))?;
        sink.commit().map_err(|e| CliError::write(&spec, e))?;
    }
    Ok(())
}

/// The outputs of a run, opened before it starts: a bad path fails at
/// once, and nothing is visible until it is complete.
#[derive(Debug)]
struct Sinks {
    trace: Option<(String, Sink)>,
    vcd: Option<(String, Sink)>,
    svg: Option<(String, Sink)>,
    html: Option<(String, Sink)>,
}

impl Sinks {
    fn open(o: &Outputs) -> Result<Sinks, CliError> {
        Ok(Sinks {
            trace: open(&o.trace)?,
            vcd: open(&o.vcd)?,
            svg: open(&o.svg)?,
            html: open(&o.html)?,
        })
    }

    /// The run records the world (events and poses) for some output.
    fn sampled(&self) -> bool {
        self.vcd.is_some() || self.svg.is_some() || self.html.is_some()
    }
}

/// What the chip's probes watch for the outputs `o`: the routines of
/// `--trace-calls`, the VCD's signals and registers, and the instruction
/// trace window (its header written).
fn probes_for(w: &WorldRun, board: &Board) -> Result<Probes, CliError> {
    let o = &w.outputs;
    let mut probes = Probes::default();
    probes.set_routines(routines(w.image, &o.trace_calls)?);
    probes.signals = o.vcd.is_some();
    probes.regs = o.vcd_regs.iter().map(|r| r.1).collect();
    probes.insn = insn_tracer(
        &o.trace_insn,
        &o.trace_regs,
        (o.from, o.to),
        &w.firmware_name,
        format!(
            "clock: {} Hz, maze {}, seed {}, window {}..{}",
            board.clock_hz, w.maze, w.seed, o.from, o.to
        ),
    )?;
    Ok(probes)
}

/// Run `sim` to its outcome, sampling the world after each scheduler pass
/// (each sample that differs from the last).
fn run_sampled(sim: &mut Simulation<TraceChip>) -> (Summary, Vec<Sample>) {
    let mut samples: Vec<Sample> = Vec::new();
    let mut push = |sim: &Simulation<TraceChip>| {
        let s = Sample {
            cycle: sim.chip().mcu().cycle(),
            pose: sim.pose(),
            servo_deg: sim.servo_deg(),
            steer_deg: sim.steer_deg(),
        };
        if samples.last().is_none_or(|l| l.differs(&s)) {
            samples.push(s);
        }
    };
    push(sim);
    loop {
        sim.step();
        push(sim);
        let done = sim
            .events()
            .last()
            .is_some_and(|e| matches!(e.kind, EventKind::Outcome { .. }));
        if done {
            break;
        }
    }
    (sim.run(), samples)
}

/// The VCD of a run: the sensor voltage, the A/D results, the wired pins
/// from their `initial` levels, the probes' signals and registers, the
/// world's samples.
fn write_vcd(
    sink: &mut Sink,
    sim: &Simulation<TraceChip>,
    probes: &Probes,
    vcd_regs: &[(String, u16)],
    (wired, initial): (&[(Pin, &'static str)], &[Option<bool>]),
    samples: &[Sample],
    clock: f64,
) -> std::io::Result<()> {
    let chip = sim.chip();
    let sensor: Vec<(u64, f64)> = sim
        .events()
        .iter()
        .filter_map(|e| match e.kind {
            EventKind::Sensor { volts, .. } => Some((e.cycle, volts)),
            _ => None,
        })
        .collect();
    let adc = chip.adc_results();
    let reg_names: Vec<String> = vcd_regs.iter().map(|r| r.0.clone()).collect();
    let v = vcd_out::VcdInput {
        sensor: &sensor,
        adc: &adc,
        clock_hz: clock,
        pins: wired,
        initial,
        edges: &chip.edges,
        signals: &probes.sig_changes,
        samples,
        regs: &reg_names,
        reg_changes: &probes.reg_changes,
        end: chip.mcu().cycle(),
    };
    vcd_out::write(sink, &v)
}

/// The run summary (stdout, or stderr with `--summary-to-stderr`): the
/// maze, then the simulation's summary, whose console line says how many
/// of its lines it shows.
fn print_summary(maze: &str, summary: &Summary, to_stderr: bool) -> Result<(), CliError> {
    let mut text = format!("maze:      {maze}\n{summary}");
    if summary.uart_tail.len() < summary.uart_lines {
        let line = format!(
            "console:   {} lines, {} framing errors",
            summary.uart_lines, summary.framing_errors
        );
        text = text.replacen(
            &line,
            &format!("{line} (the last {} shown)", summary.uart_tail.len()),
            1,
        );
    }
    if to_stderr {
        for line in text.lines() {
            errln!("{line}");
        }
    } else {
        out::with_stdout(|o| writeln!(o, "{text}"))?;
    }
    Ok(())
}

/// Run the robot; exit 0 when the goal is reached, 1 for any other outcome.
pub fn run(mut w: WorldRun) -> Result<ExitCode, CliError> {
    let analysis = std::mem::take(&mut w.analysis);
    let w = &w;
    let (mut board, board_text) = match w.board {
        Some(p) => load_board(p)?,
        None => (Board::default(), "default".to_string()),
    };
    if let Some(hz) = w.clock_hz {
        board.clock_hz = hz as f64;
    }
    if let Some(mv) = w.noise_mv {
        board.sensor.noise_mv = mv;
    }
    let (maze, maze_text) = load_maze(w.maze)?;
    let o = &w.outputs;
    let mut sinks = Sinks::open(o)?;
    let probes = probes_for(w, &board)?;
    let mut mcu = board_mcu(w.image, &board);
    analysis.enable(&mut mcu);
    let wired = board.wired_pins();
    let initial: Vec<Option<bool>> = wired.iter().map(|(p, _)| mcu.pin_driven(*p)).collect();
    let mut chip = TraceChip::new(mcu, sinks.trace.is_some() || sinks.vcd.is_some(), probes);
    chip.keep_edges = sinks.vcd.is_some();
    let geometry = board.robot.clone();
    let clock = board.clock_hz;
    let mut sim = Simulation::new(chip, board, maze, w.seed)?;
    sim.set_recording(sinks.trace.is_some() || sinks.sampled());
    if let Some(t) = w.max_time {
        sim.set_max_time(t);
    }
    let started = Instant::now();
    let (summary, samples) = if sinks.sampled() {
        run_sampled(&mut sim)
    } else {
        (sim.run(), Vec::new())
    };
    let wall = started.elapsed().as_secs_f64();
    write_out(open(&w.uart.map(str::to_string))?, |sink| {
        sim.uart_lines()
            .iter()
            .try_for_each(|line| writeln!(sink, "{line}"))
    })?;
    let chip = sim.chip();
    let mut probes = chip.probes.borrow_mut();
    finish_insn_trace(&mut probes, &o.trace_insn)?;
    write_out(sinks.trace.take(), |sink| {
        let records = event_trace::chip_records(chip, &mut probes);
        let h = Header {
            firmware: w.firmware_name.clone(),
            firmware_hash: w.image.fingerprint(),
            words: w.image.words_used(),
            maze: maze_text.clone(),
            board: board_text.clone(),
            seed: w.seed,
            clock_hz: clock as u64,
        };
        event_trace::write_trace(sink, &h, sim.events(), &records)
    })?;
    write_out(sinks.vcd.take(), |sink| {
        write_vcd(
            sink,
            &sim,
            &probes,
            &o.vcd_regs,
            (&wired, &initial),
            &samples,
            clock,
        )
    })?;
    let plot = || svg_out::Plot {
        maze: sim.maze(),
        geometry: &geometry,
        samples: &samples,
        events: sim.events(),
        outcome: &summary.outcome,
        title: format!("{} / {} / seed {}", w.firmware_name, w.maze, w.seed),
        seconds: summary.seconds,
    };
    write_out(sinks.svg.take(), |sink| svg_out::write(sink, &plot()))?;
    write_out(sinks.html.take(), |sink| {
        let replay = html_replay::Replay {
            plot: plot(),
            cycles_per_second: clock / 4.0,
            end_cycle: summary.cycles,
        };
        html_replay::write(sink, &replay)
    })?;
    drop(probes);
    analysis.finish(w.image, sim.chip().mcu())?;
    print_summary(w.maze, &summary, o.summary_to_stderr)?;
    if wall > 0.0 {
        errln!(
            "picsim {}: speed {:.1} simulated s per wall s ({:.1} M cycles/s)",
            crate::VERSION,
            summary.seconds / wall,
            summary.cycles as f64 / wall / 1e6
        );
    }
    Ok(if summary.outcome == Outcome::GoalReached {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
