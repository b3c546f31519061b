//! The `picsim` command line: the clap definitions of every subcommand
//! (`Cli`), the dispatch to each subcommand's `run` function, and the
//! exit-code contract ([`main`]). The binary (`src/main.rs`) only calls
//! [`main`]. Not part of the library's stable API.

use std::io::IsTerminal;
use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

use crate::error::CliError;
use crate::out::{self, errln, outln};
use crate::VERSION;
use crate::{
    ann_cmd, args, asm_cmd, bare, bench_cmd, board_run, budget_cmd, coverage, dap, debug,
    disasm_cmd, input, link_cmd, maze_cmd, output, paper_cmd, state_file, sweep, test_cmd,
    trace_diff, world,
};

/// The exit codes, for `--help`.
const EXIT_CODES: &str = "\
Exit codes:
  0    success (maze run: goal reached; trace diff: equal; budget: within limits)
  1    another outcome (trace diff: different; budget: a limit exceeded; bare run: --stop-at not reached)
  2    bad input or an I/O error: one line on stderr naming the file (or stdout) and place
  129, 130, 143  ended by SIGHUP, SIGINT, SIGTERM (temporary outputs removed)
  141  standard output closed by its reader (`picsim mazes | head -1`): quiet";

/// Notes under `picsim run --help`.
const RUN_NOTES: &str = "\
Notes:
  Bare chip: `picsim run FW [--cycles N]` (5000 cycles by default); exit 1 when --stop-at is not reached.
  Maze: `picsim run [FW] --maze m1` (no FW: the built-in robot firmware); exit 0 when the goal is reached.
  Cycles are decimal in messages and the summary, hexadecimal in traces and dumps.
  At most one output can be `-` (stdout); the summary then goes to stderr.
  Formats of the instruction trace, the dump and the event trace: docs/traces.md in the sources.";

/// Cycle-exact PIC16F877A emulator, robot world and toolchain.
///
/// Formats of the instruction trace, dump and event trace: docs/traces.md.
#[derive(Parser, Debug)]
#[command(
    name = "picsim",
    version = VERSION,
    about,
    after_help = EXIT_CODES,
    arg_required_else_help = true
)]
struct Cli {
    /// How the chip runs instructions: `translator` (the default: hot
    /// straight-line code compiled to host code, the interpreter for the
    /// rest) or `interpreter` alone. The results are identical.
    #[arg(long, global = true, value_enum, default_value = "translator")]
    engine: EngineArg,
    #[command(subcommand)]
    command: Command,
}

/// `--engine`.
#[derive(clap::ValueEnum, Clone, Copy, Debug, PartialEq, Eq)]
enum EngineArg {
    Translator,
    Interpreter,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run firmware: on the bare chip (`--cycles`), or in a maze (`--maze`).
    #[command(after_help = RUN_NOTES)]
    Run(Box<RunArgs>),
    /// Disassemble a firmware image.
    Disasm(DisasmArgs),
    /// Assemble a gpasm source file.
    Asm(asm_cmd::AsmArgs),
    /// Link relocatable objects (picsim asm -c, gpasm -c) into a HEX file.
    Link(link_cmd::LinkArgs),
    /// List the built-in boards (`--board NAME`) and the device types a
    /// board file can use.
    Boards,
    /// List the built-in mazes.
    Mazes {
        /// Also draw each maze as ASCII art (50 mm per character).
        #[arg(long)]
        ascii: bool,
    },
    /// Generate mazes (`maze gen`).
    #[command(subcommand)]
    Maze(maze_cmd::MazeCommand),
    /// Measure the firmware's cycle, stack and memory figures against a budget.
    Budget(budget_cmd::BudgetArgs),
    /// Train the network, build the firmware.
    #[command(subcommand)]
    Ann(ann_cmd::AnnCommand),
    /// Work with traces.
    #[command(subcommand)]
    Trace(TraceCommand),
    /// Run every (maze, seed) combination in parallel and summarise; `sweep merge` joins shards.
    Sweep(Box<sweep::SweepArgs>),
    /// The paper's section 5 tests on the emulated robot, next to the
    /// paper's figures; exit 0 when all agree, 1 otherwise.
    Paper(paper_cmd::PaperArgs),
    /// Emulator speed: core, peripherals and a maze run (and gpsim's, when installed).
    Bench(bench_cmd::BenchArgs),
    /// Debug a firmware: breakpoints, watchpoints, stepping, reverse execution (gdb's commands).
    Debug(Box<debug::DebugArgs>),
    /// A Debug Adapter Protocol server on stdin/stdout (VS Code, nvim-dap): the debugger for editors.
    Dap,
    /// Run scenario files: stimulus and expectations; exit 0 all pass, 1 any fails, 2 bad input.
    Test(test_cmd::TestArgs),
    /// Print a shell completion script: `picsim completions bash >
    /// ~/.local/share/bash-completion/completions/picsim`.
    Completions {
        /// The shell.
        shell: clap_complete::Shell,
    },
    /// Print the manual page (roff): `picsim man > picsim.1; man ./picsim.1`,
    /// or one subcommand's (`picsim man run`).
    Man {
        /// A subcommand (`run`, `asm`, `trace diff`, ...); none: picsim's.
        command: Vec<String>,
    },
}

#[derive(Subcommand, Debug)]
enum TraceCommand {
    /// Compare two traces of one kind (two event traces, or two
    /// instruction traces); exit 0 equal, 1 different, 2 bad input or two
    /// kinds. Formats: docs/traces.md.
    Diff {
        /// The reference trace.
        a: PathBuf,
        /// The trace to compare with it.
        b: PathBuf,
    },
}

#[derive(clap::Args, Debug)]
struct RunArgs {
    /// Firmware image (Intel HEX or ELF).
    firmware: Option<PathBuf>,
    /// Run the bare chip for this many instruction cycles [default: 5000].
    /// A two-cycle instruction that starts on the last cycle ends one
    /// cycle after the limit.
    #[arg(long, value_parser = args::number, conflicts_with = "max_time")]
    cycles: Option<u64>,
    /// Oscillator frequency in Hz [default: the board's, 20 MHz without
    /// a board].
    #[arg(long, value_parser = args::clock_hz)]
    clock: Option<u32>,
    /// Write the instruction trace (format: docs/traces.md) to FILE or `-`.
    /// A maze run needs a window (--to).
    #[arg(long, value_name = "FILE|-")]
    trace_insn: Option<String>,
    /// Extra register columns for the instruction trace: addresses, SFR
    /// names (PORTB, TMR0) or data symbols of the ELF, comma-separated.
    #[arg(long, value_name = "REG,...")]
    trace_regs: Option<String>,
    /// First cycle of the instruction trace window.
    #[arg(long, value_parser = args::number)]
    from: Option<u64>,
    /// End (exclusive) of the instruction trace window.
    #[arg(long, value_parser = args::number)]
    to: Option<u64>,
    /// Print the final state (V and D records) after the run.
    #[arg(long)]
    dump: bool,
    /// Stop before executing this address or label (comma list or repeated:
    /// the first reached); exit 1 when none is reached. Labels come from
    /// an ELF, or from the ELF beside a HEX.
    #[arg(long, value_name = "LABEL|ADDR,...")]
    stop_at: Vec<String>,
    /// Run in this maze (built-in name or maze file) with the robot's board.
    #[arg(long)]
    maze: Option<String>,
    /// Board: a TOML board file or a built-in board (`picsim boards`).
    /// Maze runs: the robot's board (default `robot`; see
    /// peripherals/BOARD.md); bare runs: the devices around the chip
    /// (docs/boards.md).
    #[arg(long, value_name = "NAME|FILE")]
    board: Option<String>,
    /// Maze runs: seed for sensor noise and timing jitter [default: 0].
    /// It changes nothing when both are 0, as on the default board: give
    /// --noise or a board with jitter.
    #[arg(long, value_parser = args::number)]
    seed: Option<u64>,
    /// Maze runs: sensor noise, standard deviation in mV (default: the board's, 0).
    #[arg(long, value_name = "MV", value_parser = args::noise_mv)]
    noise: Option<f64>,
    /// Simulated-time limit in seconds (bare runs: instead of --cycles).
    #[arg(long, value_parser = args::seconds)]
    max_time: Option<f64>,
    /// Maze runs: write every line the chip sent on the UART to FILE or
    /// `-`; bare runs: every byte the USART transmitted.
    #[arg(long, value_name = "FILE|-")]
    uart: Option<String>,
    /// Write the event trace to FILE or `-` (bare runs: the board's
    /// devices' events).
    #[arg(long, value_name = "FILE|-")]
    trace: Option<String>,
    /// Maze runs: log calls to and returns from these routines (needs symbols).
    #[arg(long, value_name = "NAME,...")]
    trace_calls: Option<String>,
    /// Write a VCD: maze runs, the wired pins and internal signals; bare
    /// runs, every I/O pin and internal signals.
    #[arg(long, value_name = "FILE|-")]
    vcd: Option<String>,
    /// Registers shown in the VCD as 8-bit signals: addresses, SFR names
    /// or data symbols, comma-separated.
    #[arg(long, value_name = "REG,...", requires = "vcd")]
    vcd_regs: Option<String>,
    /// Maze runs: write an SVG plot of the run.
    #[arg(long, value_name = "FILE|-")]
    svg: Option<String>,
    /// Maze runs: write a self-contained HTML replay (animated path,
    /// sensor ray, decisions, LCD and console; no network).
    #[arg(long, value_name = "FILE|-")]
    html: Option<String>,
    /// Write code coverage as LCOV (lines, and skips taken / not taken)
    /// to FILE or `-`; needs line information (the ELF, or the HEX with
    /// the ELF beside it). A summary of never-executed words and one-sided
    /// skips goes to stderr.
    #[arg(long, value_name = "FILE|-")]
    coverage: Option<String>,
    /// Write the run's profile in callgrind's format (callgrind_annotate,
    /// KCachegrind) to FILE or `-`; the top routines go to stderr.
    #[arg(long, value_name = "FILE|-")]
    profile: Option<String>,
    /// At the end, write the state to FILE (a state file: docs/debugger.md;
    /// on a board, its devices' lines too), for --load-state.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["trace", "vcd"])]
    save_state: Option<String>,
    /// Start from the state in FILE (saved by --save-state or the
    /// debugger's `snapshot save`), for the same firmware and --board;
    /// --cycles and the trace window still count from power-on.
    #[arg(long, value_name = "FILE", conflicts_with_all = ["trace", "vcd"])]
    load_state: Option<PathBuf>,
    /// The family member to run (bare and board runs): pic16f873a,
    /// pic16f874a, pic16f876a or pic16f877a [default: pic16f877a]
    /// (docs/chip.md).
    #[arg(long, value_name = "PART", value_parser = args::part)]
    chip: Option<picsim_emulator::Part>,
}

#[derive(clap::Args, Debug)]
struct DisasmArgs {
    /// Firmware image (Intel HEX or ELF).
    firmware: PathBuf,
}

/// Parse the process arguments, run the subcommand and map its result to
/// the exit code (0, 1, 2, 141; see `EXIT_CODES`).
pub fn main() -> ExitCode {
    if let Err(e) = output::remove_on_signals() {
        errln!("picsim: warning: cannot handle signals ({e}): an interrupted run may leave temporaries");
    }
    let cli = match Cli::try_parse() {
        Ok(cli) => cli,
        // --help and --version: clap's text, written like any other output
        // (clap's own printing ignores a closed or full stdout).
        Err(e) if !e.use_stderr() => {
            let text = e.render();
            return finish(
                if std::io::stdout().is_terminal() {
                    out::out!("{}", text.ansi())
                } else {
                    out::out!("{text}")
                }
                .map(|()| ExitCode::SUCCESS),
            );
        }
        // `picsim`, `picsim ann`, `picsim trace` alone: the command list.
        Err(e) if e.kind() == clap::error::ErrorKind::DisplayHelpOnMissingArgumentOrSubcommand => {
            errln!("{}", e.render().to_string().trim_end());
            return ExitCode::from(2);
        }
        // A usage error is one line like every other input error.
        Err(e) => {
            let args: Vec<String> = std::env::args().skip(1).collect();
            errln!(
                "picsim: {} (see `{} --help`)",
                usage_line(&e.to_string()),
                command_path(&args)
            );
            return ExitCode::from(2);
        }
    };
    finish(dispatch(cli))
}

/// clap's message on one line: the first line, the arguments listed under
/// it (`the following required arguments were not provided: <SOURCE>`),
/// and its suggestion (`did you mean '--ascii'?`).
fn usage_line(text: &str) -> String {
    let mut lines = text.lines();
    let mut line = lines.next().unwrap_or("bad arguments").to_string();
    let mut listed = Vec::new();
    let mut tips = Vec::new();
    let mut in_list = line.ends_with(':');
    for l in lines {
        let t = l.trim();
        if let Some(tip) = t.strip_prefix("tip: ") {
            let tip = tip.trim();
            // Only the suggestions; not "to pass '--x' as a value, use '-- --x'".
            if let Some((_, what)) = tip.rsplit_once(": ") {
                if tip.starts_with("a similar") || tip.starts_with("some similar") {
                    tips.push(format!("did you mean {what}?"));
                }
            }
        } else if in_list && l.starts_with("  ") && !t.is_empty() {
            listed.push(t.to_string());
        } else {
            in_list = false;
        }
    }
    if !listed.is_empty() {
        line.push(' ');
        line.push_str(&listed.join(", "));
    }
    if !tips.is_empty() {
        line.push_str(&format!(" ({})", tips.join("; ")));
    }
    line
}

/// `picsim SUB...`: the subcommands named on the command line, for the
/// `--help` hint of a usage error.
fn command_path(args: &[String]) -> String {
    use clap::CommandFactory;
    let mut cmd = Cli::command();
    let mut path = String::from("picsim");
    for a in args {
        if a.starts_with('-') {
            continue;
        }
        let Some(sub) = cmd.find_subcommand(a).cloned() else {
            break;
        };
        path.push(' ');
        path.push_str(sub.get_name());
        cmd = sub;
    }
    path
}

/// The exit code of a command's result; an error is one line on stderr.
fn finish(r: Result<ExitCode, CliError>) -> ExitCode {
    match r {
        Ok(code) => code,
        Err(CliError::BrokenPipe) => ExitCode::from(out::EXIT_BROKEN_PIPE),
        Err(e) => {
            errln!("picsim: error: {e}");
            ExitCode::from(2)
        }
    }
}

fn dispatch(cli: Cli) -> Result<ExitCode, CliError> {
    match cli.engine {
        EngineArg::Translator => picsim_emulator::Engine::Translator,
        EngineArg::Interpreter => picsim_emulator::Engine::Interpreter,
    }
    .set_default();
    match cli.command {
        Command::Run(a) => run(*a),
        Command::Disasm(a) => {
            let image = input::load_image(&a.firmware)?;
            out::with_stdout(|w| disasm_cmd::listing(&image, w))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Asm(a) => asm_cmd::run(&a),
        Command::Link(a) => link_cmd::run(&a),
        Command::Ann(c) => {
            ann_cmd::run(&c)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Trace(TraceCommand::Diff { a, b }) => {
            let same = trace_diff::run(&a, &b)?;
            Ok(ExitCode::from(if same { 0 } else { 1 }))
        }
        Command::Sweep(a) => sweep::run(&a),
        Command::Maze(c) => {
            maze_cmd::run(&c)?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Bench(a) => bench_cmd::run(&a),
        Command::Paper(a) => paper_cmd::run(&a),
        Command::Test(a) => test_cmd::run(&a),
        Command::Debug(a) => debug::run(&a),
        Command::Dap => dap::run(),
        Command::Budget(a) => budget_cmd::run(&a),
        Command::Completions { shell } => {
            use clap::CommandFactory;
            let mut buf = Vec::new();
            clap_complete::generate(shell, &mut Cli::command(), "picsim", &mut buf);
            out::with_stdout(|w| std::io::Write::write_all(w, &buf))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Man { command } => {
            use clap::CommandFactory;
            let mut cmd = Cli::command();
            cmd.build();
            let mut name = String::from("picsim");
            for c in &command {
                let Some(sub) = cmd.find_subcommand(c).cloned() else {
                    return Err(CliError::Usage(format!(
                        "man: '{c}' is not a subcommand of `{name}`"
                    )));
                };
                name.push('-');
                name.push_str(sub.get_name());
                cmd = sub.display_name(name.clone()).version(VERSION);
            }
            let mut buf = Vec::new();
            clap_mangen::Man::new(cmd)
                .render(&mut buf)
                .map_err(|e| CliError::write("-", e))?;
            out::with_stdout(|w| std::io::Write::write_all(w, &buf))?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Boards => {
            for (name, description, _) in picsim_peripherals::board_file::BUILTIN {
                outln!("{name:<6} {description}")?;
            }
            outln!(
                "device types: {} (docs/boards.md)",
                picsim_peripherals::devices::kinds()
            )?;
            Ok(ExitCode::SUCCESS)
        }
        Command::Mazes { ascii } => {
            for (name, description, _) in picsim_peripherals::builtin_mazes() {
                outln!("{name:<4} {description}")?;
                if ascii {
                    let (maze, _) = world::load_maze(name)?;
                    outln!("{}", maze.to_ascii(50.0))?;
                }
            }
            Ok(ExitCode::SUCCESS)
        }
    }
}

fn run(a: RunArgs) -> Result<ExitCode, CliError> {
    let clock = u64::from(a.clock.unwrap_or(20_000_000));
    let part = a.chip.unwrap_or(picsim_emulator::Part::Pic16f877a);
    if a.maze.is_some() || a.firmware.is_none() {
        if part != picsim_emulator::Part::Pic16f877a {
            return Err(CliError::Usage(format!(
                "run: --chip {} is for bare and board runs: the robot's firmware and world are the PIC16F877A's",
                part.name().to_ascii_lowercase()
            )));
        }
        return run_world(a, clock as u32);
    }
    // Options of the world only.
    let maze_only = [
        ("--trace-calls", a.trace_calls.is_some()),
        ("--svg", a.svg.is_some()),
        ("--html", a.html.is_some()),
        ("--noise", a.noise.is_some()),
        ("--seed", a.seed.is_some()),
    ];
    if let Some((name, _)) = maze_only.iter().find(|(_, given)| *given) {
        return Err(CliError::Usage(format!(
            "run: {name} is for maze runs (--maze): the bare chip has no robot"
        )));
    }
    stdout_outputs(&a)?;
    let state_board = a.board.clone().unwrap_or_else(|| "bare".to_string());
    let board = a.board.as_deref().map(board_run::load_board).transpose()?;
    // The board's clock, unless --clock is given.
    let clock = match (&board, &a.clock) {
        (Some((b, _)), None) => b.clock_hz as u64,
        _ => clock,
    };
    let Some(fw) = a.firmware.clone() else {
        return Err(CliError::Usage("run: no firmware".into()));
    };
    let image = input::with_symbols_beside(&fw, input::load_image_for(&fw, part)?)?;
    let (trace_regs, from, to) = insn_trace_window(&a, &image)?;
    let mut stop_at = Vec::new();
    for s in a.stop_at.iter().flat_map(|s| s.split(',')) {
        let s = s.trim();
        if !s.is_empty() {
            stop_at.push((s.to_string(), bare::parse_stop(&image, s)?));
        }
    }
    let regs = vcd_regs(&a, &image)?;
    let opts = bare::BareRun {
        program: fw
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default(),
        cycles: match (a.cycles, a.max_time) {
            (Some(c), _) => c,
            (None, Some(s)) => (s * clock as f64 / 4.0).round() as u64,
            (None, None) => bare::DEFAULT_CYCLES,
        },
        clock_hz: clock as u32,
        part,
        trace_insn: a.trace_insn,
        trace_regs,
        from,
        to,
        dump: a.dump,
        stop_at,
        uart: a.uart,
        save_state: a.save_state,
        load_state: a
            .load_state
            .as_deref()
            .map(|p| {
                let st = state_file::load(p, &image, clock as u32, part, &state_board)?;
                Ok::<_, CliError>((p.display().to_string(), st))
            })
            .transpose()?,
    };
    let outputs = board_run::BoardOutputs {
        trace: a.trace,
        vcd_regs: regs,
        vcd: a.vcd,
        state_board,
    };
    let analysis = coverage::Analysis::open(
        a.coverage.as_deref(),
        a.profile.as_deref(),
        Some((&image, &fw.display().to_string())),
    )?;
    match board {
        Some((b, name)) => board_run::run(&image, &opts, b, &name, &outputs, analysis),
        None if outputs.trace.is_some() || outputs.vcd.is_some() => {
            let bare = picsim_peripherals::BoardSpec::bare(clock as f64);
            board_run::run(&image, &opts, bare, "bare", &outputs, analysis)
        }
        None => bare::run(&image, &opts, analysis),
    }
}

/// At most one output on stdout (`--dump` counts as one): the options
/// writing there. With one there, the summary goes to stderr so that
/// stdout holds that output alone.
fn stdout_outputs(a: &RunArgs) -> Result<Vec<&'static str>, CliError> {
    let on_stdout: Vec<&'static str> = [
        ("--trace", &a.trace),
        ("--trace-insn", &a.trace_insn),
        ("--vcd", &a.vcd),
        ("--svg", &a.svg),
        ("--html", &a.html),
        ("--uart", &a.uart),
        ("--coverage", &a.coverage),
        ("--profile", &a.profile),
    ]
    .iter()
    .filter(|(_, v)| v.as_deref() == Some("-"))
    .map(|(n, _)| *n)
    .collect();
    if on_stdout.len() > 1 || (on_stdout.len() == 1 && a.dump) {
        let mut names = on_stdout.clone();
        if a.dump {
            names.push("--dump");
        }
        return Err(CliError::Usage(format!(
            "run: {} write to stdout (`-`): only one output can; give the others a file",
            match names.split_last() {
                Some((last, rest)) => format!("{} and {last}", rest.join(", ")),
                None => String::new(),
            }
        )));
    }
    Ok(on_stdout)
}

fn run_world(a: RunArgs, clock: u32) -> Result<ExitCode, CliError> {
    if a.cycles.is_some() || a.dump || !a.stop_at.is_empty() {
        let why = if a.maze.is_some() {
            "are for the bare chip (without --maze)"
        } else {
            "run a firmware on the bare chip: name the firmware (without one, `run` is a maze run of the built-in firmware)"
        };
        return Err(CliError::Usage(format!(
            "run: --cycles, --dump and --stop-at {why}"
        )));
    }
    let on_stdout = stdout_outputs(&a)?;
    if a.trace_insn.is_some() && a.to.is_none() {
        return Err(CliError::Usage(
            "run: --trace-insn in a maze run needs a window end, --to CYCLE (and --from CYCLE): a whole run is hundreds of millions of instructions, some 40 bytes each"
                .into(),
        ));
    }
    let (image, firmware_name) = match &a.firmware {
        Some(fw) => (
            input::with_symbols_beside(fw, input::load_image(fw)?)?,
            fw.file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
        ),
        None => (
            picsim_firmware_asm::firmware::build_default()?.image,
            "built-in".to_string(),
        ),
    };
    let maze = a.maze.as_deref().unwrap_or("m1");
    if a.max_time == Some(0.0) {
        return Err(CliError::Usage(
            "--max-time: a maze run needs a positive number of seconds".into(),
        ));
    }
    let clock_hz = a.clock.is_some().then_some(clock);
    let (trace_regs, from, to) = insn_trace_window(&a, &image)?;
    let regs = vcd_regs(&a, &image)?;
    let outputs = world::Outputs {
        trace: a.trace,
        trace_calls: a
            .trace_calls
            .as_deref()
            .map(|s| {
                s.split(',')
                    .map(|t| t.trim().to_string())
                    .filter(|t| !t.is_empty())
                    .collect()
            })
            .unwrap_or_default(),
        trace_insn: a.trace_insn,
        trace_regs,
        from,
        to,
        vcd_regs: regs,
        vcd: a.vcd,
        svg: a.svg,
        html: a.html,
        summary_to_stderr: !on_stdout.is_empty(),
    };
    let analysis = coverage::Analysis::open(
        a.coverage.as_deref(),
        a.profile.as_deref(),
        Some((&image, &firmware_name)),
    )?;
    world::run(world::WorldRun {
        analysis,
        image: &image,
        firmware_name,
        outputs,
        maze,
        board: a.board.as_deref(),
        seed: a.seed.unwrap_or(0),
        noise_mv: a.noise,
        max_time: a.max_time,
        uart: a.uart.as_deref(),
        clock_hz,
    })
}

/// `--trace-regs`, `--from` and `--to` of the instruction trace.
/// `--vcd-regs`: (name as written, address); it needs `--vcd`.
fn vcd_regs(
    a: &RunArgs,
    image: &picsim_emulator::image::Image,
) -> Result<Vec<(String, u16)>, CliError> {
    let Some(text) = &a.vcd_regs else {
        return Ok(Vec::new());
    };
    let addrs = bare::parse_regs(text, image)?;
    let names = text.split(',').map(str::trim).filter(|t| !t.is_empty());
    Ok(names.map(String::from).zip(addrs).collect())
}

fn insn_trace_window(
    a: &RunArgs,
    image: &picsim_emulator::image::Image,
) -> Result<(Vec<u16>, u64, u64), CliError> {
    let regs = match &a.trace_regs {
        Some(r) => bare::parse_regs(r, image)?,
        None => Vec::new(),
    };
    let (from, to) = (a.from.unwrap_or(0), a.to.unwrap_or(u64::MAX));
    if from >= to {
        return Err(CliError::Usage(format!(
            "--from {from} --to {to}: the instruction trace window is empty"
        )));
    }
    Ok((regs, from, to))
}
