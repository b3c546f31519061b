//! `picsim debug FW [--board B] [--scenario S] [--batch FILE|-]`: the
//! interactive debugger (gdb's command names), and its batch mode for
//! scripts and tests. The commands are in `command.rs`, the machine and its
//! history in `engine.rs`, the session (locations, expressions, printing)
//! here. docs/debugger.md is the user's reference.

pub mod command;
pub mod engine;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::ExitCode;

use picsim_emulator::image::{Image, SymbolKind};
use picsim_emulator::isa::decode;
use picsim_emulator::pins::Pin;
use picsim_emulator::{sfr, Mcu, McuOptions, WatchKind, WatchMark};
use picsim_peripherals::board_file::BoardSpec;

use crate::error::CliError;
use crate::input;
use crate::out::{errln, outln};
use crate::state_file::Edit;
use crate::stimulus::{self, Progress, ScenarioRun};
use command::{Command, Unit};
use engine::{Engine, Stop, Target};

/// Arguments of `picsim debug`.
#[derive(clap::Args, Debug)]
pub struct DebugArgs {
    /// Firmware image (HEX or ELF; the ELF beside a HEX gives the symbols
    /// and source lines).
    #[arg(value_name = "FW")]
    pub firmware: PathBuf,
    /// The board the chip is on (a built-in name or a TOML board file).
    #[arg(long, value_name = "B")]
    pub board: Option<String>,
    /// Run on this scenario's board, with its steps as stimulus (run as
    /// `picsim test` runs them; the end of the steps stops the run).
    #[arg(long, value_name = "S", conflicts_with = "board")]
    pub scenario: Option<PathBuf>,
    /// Read commands from FILE (`-`: standard input), echo each before its
    /// output; a bad command ends the session with exit 2.
    #[arg(long, value_name = "FILE|-")]
    pub batch: Option<String>,
    /// The most cycles one `continue`, `next` or `finish` runs before it
    /// stops by itself.
    #[arg(long, value_name = "N", default_value_t = 100_000_000)]
    pub run_limit: u64,
    /// Cycles between history snapshots (reverse execution re-executes at
    /// most this many cycles per step back).
    #[arg(long, value_name = "N", default_value_t = Engine::DEFAULT_INTERVAL)]
    pub snapshot_interval: u64,
}

/// What the chip runs on.
pub struct Setup {
    /// The board.
    pub board: BoardSpec,
    /// Its name as a state file records it (`--board`'s value, `scenario
    /// PATH`).
    pub name: String,
    /// A scenario's steps, run on the board as `picsim test` runs them.
    pub steps: Option<ScenarioRun>,
}

impl Setup {
    /// The board of `--board` (a built-in name or a TOML file).
    pub fn board(b: &str) -> Result<Setup, CliError> {
        let (board, _) = crate::board_run::load_board(b)?;
        Ok(Setup {
            board,
            name: b.to_string(),
            steps: None,
        })
    }

    /// The board and the steps of the scenario file `path`, with the
    /// firmware being debugged in place of the scenario's own.
    pub fn scenario(path: &Path, firmware: &(PathBuf, Image)) -> Result<Setup, CliError> {
        let (board, steps) = crate::test_cmd::scenario_setup(path, firmware)?;
        Ok(Setup {
            board,
            name: format!("scenario {}", path.display()),
            steps: Some(steps),
        })
    }
}

/// A numbered breakpoint or watchpoint.
#[derive(Clone, Debug)]
enum Point {
    Break { addr: u16, temporary: bool },
    Watch(WatchMark),
}

#[derive(Clone, Debug)]
struct Numbered {
    id: u32,
    what: Point,
    /// As the user wrote the location.
    loc: String,
    hits: u64,
}

/// One debugging session.
#[derive(Debug)]
pub struct Session {
    image: Image,
    firmware: PathBuf,
    engine: Engine,
    points: Vec<Numbered>,
    next_id: u32,
    run_limit: u64,
    /// The cycle at the last stop, and at the one before (the `time`
    /// stopwatch: the length of the last run).
    last_stop: u64,
    previous_stop: u64,
    /// The stop of the last command that moved the machine (taken by the
    /// DAP server, [`Session::take_stop`]).
    stop: Option<Stop>,
    /// The board as the command line named it (`bare`), and the clock:
    /// what a state file records.
    board_name: String,
    clock_hz: u32,
    /// The hand edits (`set var`, `set pin`) since power-on, with their
    /// cycles: a state file replays them.
    edits: Vec<(u64, Edit)>,
}

/// A failed command: one line.
type CmdResult = Result<(), String>;

impl Session {
    /// A session on `image` (loaded from `firmware`) on the board (the
    /// bare chip at 20 MHz without one).
    pub fn new(
        image: Image,
        firmware: PathBuf,
        setup: Option<Setup>,
        run_limit: u64,
        interval: u64,
    ) -> Session {
        let (clock, vdd, devices, board_name, steps) = match setup {
            Some(s) => (
                s.board.clock_hz,
                s.board.supply_v,
                s.board.devices,
                s.name,
                s.steps,
            ),
            None => (20e6, 5.0, Vec::new(), "bare".to_string(), None),
        };
        let mcu = Mcu::new(
            &image,
            McuOptions {
                clock_hz: clock as u32,
                vdd,
                ..McuOptions::default()
            },
        );
        let engine = Engine::new(mcu, clock / 4.0, devices, steps, interval);
        Session {
            image,
            firmware,
            engine,
            points: Vec::new(),
            next_id: 1,
            run_limit,
            last_stop: 0,
            previous_stop: 0,
            stop: None,
            board_name,
            clock_hz: clock as u32,
            edits: Vec::new(),
        }
    }

    /// The chip.
    pub(crate) fn mcu(&self) -> &Mcu {
        self.engine.mcu()
    }

    /// The firmware's image (symbols and source lines).
    pub(crate) fn image(&self) -> &Image {
        &self.image
    }

    /// The stop of the last command that moved the machine, if one did
    /// since the last call.
    pub(crate) fn take_stop(&mut self) -> Option<Stop> {
        self.stop.take()
    }

    /// Run forward at most `cycles` cycles (the DAP server's `continue`,
    /// in slices so a `pause` can come between them; `first`: the first
    /// slice, which steps over a breakpoint at the PC). `None`: the slice
    /// ended without a stop; otherwise the stop, reported into `out` as
    /// `continue` does.
    pub(crate) fn resume(&mut self, cycles: u64, first: bool, out: &mut String) -> Option<Stop> {
        let limit = self.engine.cycle().saturating_add(cycles);
        let stop = if first {
            self.engine.run(limit)
        } else {
            self.engine.run_on(limit)
        };
        if stop == Stop::Limit {
            return None;
        }
        self.count_hit(&stop);
        let _ = self.report(stop.clone(), out, "");
        Some(stop)
    }

    /// A stop that ends a run from outside (the DAP client's `pause`),
    /// reported into `out` as any stop.
    pub(crate) fn paused(&mut self, out: &mut String) {
        let _ = self.report(Stop::Done, out, "");
        self.stop = Some(Stop::Done);
    }

    /// Replace every breakpoint and watchpoint by these (the DAP client
    /// sends whole sets): breakpoints at program addresses, watchpoints,
    /// each with its location as the client named it.
    pub(crate) fn replace_points(
        &mut self,
        breaks: &[(u16, String)],
        watches: &[(WatchMark, String)],
    ) -> Result<(), String> {
        self.points.clear();
        for (addr, loc) in breaks {
            let what = Point::Break {
                addr: *addr,
                temporary: false,
            };
            self.add(what, loc);
        }
        for (mark, loc) in watches {
            self.add(Point::Watch(*mark), loc);
        }
        self.sync_marks()
    }

    /// Run one command line, appending its output to `out`; `Ok(false)`
    /// on `quit`.
    pub fn execute(&mut self, line: &str, out: &mut String) -> Result<bool, String> {
        let Some(cmd) = command::parse(line)? else {
            return Ok(true);
        };
        if cmd == Command::Quit {
            return Ok(false);
        }
        self.run_command(cmd, out)?;
        Ok(true)
    }

    fn run_command(&mut self, cmd: Command, out: &mut String) -> CmdResult {
        match cmd {
            Command::Break { loc, temporary } => {
                let addr = self.code_loc(&loc)?;
                let id = self.add(Point::Break { addr, temporary }, &loc);
                let kind = if temporary {
                    "Temporary breakpoint"
                } else {
                    "Breakpoint"
                };
                let _ = writeln!(out, "{kind} {id} at 0x{addr:04X}{}", self.place(addr));
                self.sync_marks()
            }
            Command::Delete(None) => {
                self.points.clear();
                self.sync_marks()
            }
            Command::Delete(Some(n)) => {
                let before = self.points.len();
                self.points.retain(|p| p.id != n);
                if self.points.len() == before {
                    return Err(format!("delete: no breakpoint or watchpoint number {n}"));
                }
                self.sync_marks()
            }
            Command::InfoBreakpoints => self.info_breakpoints(out),
            Command::Watch { loc, kind, equals } => self.watch(&loc, kind, equals, out),
            Command::Continue(n) => self.continue_n(n, out),
            Command::Stepi(n) => {
                let stop = self.engine.stepi(n);
                self.count_hit(&stop);
                self.report(stop, out, "")
            }
            Command::Next => self.next(out),
            Command::Finish => {
                let depth = self.mcu().stack_depth();
                if depth == 0 {
                    return Err("finish: the stack is empty: not in a subroutine or handler".into());
                }
                let mcu = self.mcu();
                let ret = mcu.stack_slots()[((mcu.stack_pointer() + 7) & 7) as usize];
                self.run_to_return(ret, depth - 1, out)
            }
            Command::UntilCycle(c) => {
                if c < self.engine.cycle() {
                    return Err(format!(
                        "until-cycle: cycle {c} is in the past (now {}): use reverse commands",
                        self.engine.cycle()
                    ));
                }
                let stop = self.engine.run(c);
                self.count_hit(&stop);
                self.report(stop, out, "")
            }
            Command::ReverseStepi(n) => {
                let stop = self.engine.reverse_stepi(n);
                self.report(stop, out, "")
            }
            Command::ReverseNext => {
                let depth = self.mcu().stack_depth();
                let stop = self.engine.reverse_stepi(1);
                if stop == Stop::Done && self.mcu().stack_depth() > depth {
                    let stop = self.engine.reverse_to(Target::DepthAtMost(depth));
                    return self.report(stop, out, "");
                }
                self.report(stop, out, "")
            }
            Command::ReverseFinish => {
                let depth = self.mcu().stack_depth();
                if depth == 0 {
                    return Err(
                        "reverse-finish: the stack is empty: not in a subroutine or handler".into(),
                    );
                }
                let stop = self.engine.reverse_to(Target::DepthAtMost(depth - 1));
                self.report(stop, out, "")
            }
            Command::ReverseContinue => {
                let breaks = self.break_addrs();
                let stop = self.engine.reverse_to(Target::Marks(&breaks));
                self.report(stop, out, "")
            }
            Command::Print(e) => {
                let v = self.eval(&e)?;
                let _ = writeln!(out, "{e} = 0x{v:02X} ({v})");
                Ok(())
            }
            Command::InfoRegisters => {
                self.registers(out);
                Ok(())
            }
            Command::Examine { count, unit, loc } => self.examine(count, unit, &loc, out),
            Command::SetVar { loc, value } => self.set_var(&loc, &value),
            Command::SetPin { pin, level } => {
                let p = Pin::parse(&pin).ok_or_else(|| {
                    format!("set pin: '{pin}' is not a pin name (RA0..RA5, RB0..RB7, RC0..RC7, RD0..RD7, RE0..RE2)")
                })?;
                self.edit(Edit::Pin(p, level));
                Ok(())
            }
            Command::Disassemble => {
                let pc = self.mcu().pc();
                let from = pc.saturating_sub(4);
                for a in from..(from + 10).min(0x2000) {
                    let mark = if a == pc { "=>" } else { "  " };
                    let _ = writeln!(out, "{mark} {}", self.insn_line(a));
                }
                Ok(())
            }
            Command::List => self.list(out),
            Command::InfoStack => self.info_stack(out),
            Command::InfoDevices => {
                self.devices(out);
                Ok(())
            }
            Command::Time => self.time(out),
            Command::Snapshot { save: true, file } => self.save_snapshot(&file, out),
            Command::Snapshot { save: false, file } => self.restore(&file, out),
            Command::Dump => {
                let mut buf = Vec::new();
                picsim_emulator::trace::write_dump(self.mcu(), &mut buf)
                    .map_err(|e| format!("dump: {e}"))?;
                out.push_str(&String::from_utf8_lossy(&buf));
                Ok(())
            }
            Command::Help => {
                out.push_str(HELP);
                Ok(())
            }
            Command::Quit => Ok(()),
        }
    }

    /// `info breakpoints`: every breakpoint and watchpoint with its hits.
    fn info_breakpoints(&self, out: &mut String) -> CmdResult {
        if self.points.is_empty() {
            out.push_str("No breakpoints or watchpoints.\n");
        }
        for p in &self.points {
            let _ = match p.what {
                Point::Break { addr, temporary } => writeln!(
                    out,
                    "{:<3} {:<10} 0x{addr:04X} {}{}  hits {}",
                    p.id,
                    if temporary { "tbreak" } else { "breakpoint" },
                    p.loc,
                    self.place(addr),
                    p.hits
                ),
                Point::Watch(m) => writeln!(
                    out,
                    "{:<3} {:<10} 0x{:03X} {} {}{}  hits {}",
                    p.id,
                    "watch",
                    m.addr,
                    p.loc,
                    kind_name(m.kind),
                    m.equals
                        .map(|v| format!(" if == 0x{v:02X}"))
                        .unwrap_or_default(),
                    p.hits
                ),
            };
        }
        Ok(())
    }

    /// `watch`/`rwatch`/`awatch LOC [if == V]` on general purpose RAM.
    fn watch(
        &mut self,
        loc: &str,
        kind: WatchKind,
        equals: Option<String>,
        out: &mut String,
    ) -> CmdResult {
        let addr = self.data_loc(loc)?;
        let equals = equals.map(|v| self.byte_value(&v, "watch")).transpose()?;
        let mark = WatchMark { addr, kind, equals };
        if !matches!(sfr::locate(addr), sfr::Location::Gpr(_)) {
            return Err(format!(
                "watch: {loc} (0x{addr:03X}) is not general purpose RAM: only RAM can be watched"
            ));
        }
        let id = self.add(Point::Watch(mark), loc);
        let _ = writeln!(
            out,
            "Watchpoint {id}: {loc} (0x{addr:03X}) {}",
            kind_name(kind)
        );
        self.sync_marks()
    }

    /// `continue [N]`: run to the next stop, N times past breakpoints and watchpoints.
    fn continue_n(&mut self, n: u64, out: &mut String) -> CmdResult {
        let mut stop = Stop::Done;
        for _ in 0..n.max(1) {
            let limit = self.engine.cycle().saturating_add(self.run_limit);
            stop = self.engine.run(limit);
            if !matches!(stop, Stop::Breakpoint(_) | Stop::Watch(_)) {
                break;
            }
            self.count_hit(&stop);
            if n > 1 {
                self.drop_temporary(&stop);
            }
        }
        self.report(stop, out, "run limit (--run-limit) reached")
    }

    /// `next`: one instruction, a CALL with all it calls.
    fn next(&mut self, out: &mut String) -> CmdResult {
        let pc = self.mcu().pc();
        let call = matches!(
            decode(self.mcu().program_word(pc)),
            picsim_emulator::isa::Insn::Call { .. }
        );
        if !call {
            let stop = self.engine.stepi(1);
            self.count_hit(&stop);
            return self.report(stop, out, "");
        }
        let depth = self.mcu().stack_depth();
        self.run_to_return(pc.wrapping_add(1) & 0x1FFF, depth, out)
    }

    /// `set var LOC = V` (`W`, `PC` or a data location).
    fn set_var(&mut self, loc: &str, value: &str) -> CmdResult {
        let v = self.eval(value)?;
        let edit = match loc.to_ascii_uppercase().as_str() {
            "W" | "$W" => Edit::W(v as u8),
            "PC" | "$PC" => Edit::Pc(v as u16 & 0x1FFF),
            _ => {
                let a = self.data_loc(loc)?;
                if v > 0xFF {
                    return Err(format!("set var: {value} = {v} does not fit in a byte"));
                }
                Edit::Var(a, v as u8)
            }
        };
        self.edit(edit);
        Ok(())
    }

    /// `info stack`: the PC, then the return addresses, innermost first.
    fn info_stack(&self, out: &mut String) -> CmdResult {
        let mcu = self.mcu();
        let pc = mcu.pc();
        let _ = writeln!(out, "#0  0x{pc:04X}{}", self.place(pc));
        let (slots, sp) = (mcu.stack_slots(), mcu.stack_pointer());
        for i in 0..mcu.stack_depth() {
            let a = slots[((sp + 7 - i) & 7) as usize];
            let _ = writeln!(out, "#{}  0x{a:04X}{}", i + 1, self.place(a));
        }
        Ok(())
    }

    /// `time`: the cycle, the time and the stopwatch since the previous stop.
    fn time(&self, out: &mut String) -> CmdResult {
        let mcu = self.mcu();
        let c = mcu.cycle();
        let us = |n: u64| mcu.cycles_to_seconds(n) * 1e6;
        let sw = c.saturating_sub(self.previous_stop);
        let _ = writeln!(
            out,
            "cycle {c}  time {:.3} us  stopwatch {sw} cycles ({:.3} us) since the previous stop",
            us(c),
            us(sw)
        );
        Ok(())
    }

    /// `snapshot save FILE`: the present as a state file.
    fn save_snapshot(&self, file: &str, out: &mut String) -> CmdResult {
        crate::state_file::save(
            file,
            &self.image,
            self.mcu(),
            self.clock_hz,
            &self.board_name,
            self.edits.clone(),
            self.board_lines(),
        )
        .map_err(|e| format!("snapshot save: {e}"))?;
        let _ = writeln!(
            out,
            "Saved the state at cycle {} to {file}",
            self.engine.cycle()
        );
        Ok(())
    }

    /// A hand change of the present: applied, remembered for state files,
    /// and the history restarts here.
    fn edit(&mut self, e: Edit) {
        self.edits.push((self.engine.cycle(), e));
        e.apply(self.engine.mcu_mut());
        self.engine.edited();
    }

    /// `snapshot restore F`: re-execute from power-on with the file's
    /// edits to its cycle, check the state against its dump, and continue
    /// from there (the present is unchanged when anything fails).
    fn restore(&mut self, file: &str, out: &mut String) -> CmdResult {
        let st = crate::state_file::load(
            Path::new(file),
            &self.image,
            self.clock_hz,
            self.mcu().part(),
            &self.board_name,
        )
        .map_err(|e| format!("snapshot restore: {e}"))?;
        let mut engine = self.engine.power_on_copy();
        for (c, e) in &st.edits {
            engine.advance_to(*c);
            e.apply(engine.mcu_mut());
            engine.edited();
        }
        engine.advance_to(st.cycle);
        st.verify(engine.mcu())
            .map_err(|e| format!("snapshot restore: {file}: {e}"))?;
        let engine = std::mem::replace(&mut self.engine, engine);
        if let Err(e) = st.verify_board(&self.board_lines()) {
            self.engine = engine;
            return Err(format!("snapshot restore: {file}: {e}"));
        }
        self.edits = st.edits;
        self.sync_marks()?;
        let _ = writeln!(out, "Restored the state at cycle {} from {file}", st.cycle);
        self.report(Stop::Done, out, "")
    }

    /// The scenario's state as `picsim test` reports it (`PASS ...`,
    /// `FAIL ...`), or `RUN path: step ... (K of N steps done)` while a
    /// step runs; `None` without a scenario.
    pub(crate) fn scenario_line(&self) -> Option<String> {
        let run = self.engine.machine().stimulus()?;
        let script = run.script();
        Some(match run.progress() {
            Progress::Passed(c) => stimulus::pass_line(script, *c as f64 / run.cycles_per_second()),
            Progress::Failed(f) => format!(
                "FAIL {}: {}",
                script.path,
                stimulus::failure_line(script, f, run.cycles_per_second())
            ),
            Progress::Running => format!(
                "RUN {}: {} ({} of {} steps done)",
                script.path,
                script.labels[run.step_index()],
                run.step_index(),
                script.labels.len()
            ),
        })
    }

    /// `info devices`: the scenario's state, every device's report lines,
    /// a terminal's transmission still in flight, and the fingerprint of
    /// the whole machine.
    fn devices(&mut self, out: &mut String) {
        if self.engine.machine().bench().devices().is_empty() {
            out.push_str("No devices (the bare chip).\n");
        }
        for l in self.board_lines() {
            let _ = writeln!(out, "{l}");
        }
        let _ = writeln!(
            out,
            "machine fingerprint {:016x}",
            self.engine.fingerprint()
        );
    }

    /// The board's lines of the present ([`crate::state_file::board_lines`]).
    fn board_lines(&self) -> Vec<String> {
        let m = self.engine.machine();
        crate::state_file::board_lines(
            self.scenario_line(),
            m.bench().devices(),
            self.engine.cycle(),
        )
    }

    /// Run with a temporary stop at `ret` until the stack depth is `depth`
    /// there (`next` over a CALL, `finish`); user marks stop it too.
    fn run_to_return(&mut self, ret: u16, depth: u8, out: &mut String) -> CmdResult {
        let mut breaks = self.break_addrs();
        breaks.push(ret);
        let watches = self.watch_marks();
        self.engine
            .set_marks(&breaks, &watches)
            .map_err(|a| format!("watch: 0x{a:03X} cannot be watched"))?;
        let limit = self.engine.cycle().saturating_add(self.run_limit);
        let stop = loop {
            let stop = self.engine.run(limit);
            match stop {
                Stop::Breakpoint(pc) if pc == ret && self.mcu().stack_depth() <= depth => {
                    break Stop::Done;
                }
                Stop::Breakpoint(pc) if pc == ret && !self.break_addrs().contains(&pc) => continue,
                other => break other,
            }
        };
        self.sync_marks()?;
        self.count_hit(&stop);
        self.report(stop, out, "run limit (--run-limit) reached")
    }

    fn add(&mut self, what: Point, loc: &str) -> u32 {
        let id = self.next_id;
        self.next_id += 1;
        self.points.push(Numbered {
            id,
            what,
            loc: loc.to_string(),
            hits: 0,
        });
        id
    }

    fn break_addrs(&self) -> Vec<u16> {
        self.points
            .iter()
            .filter_map(|p| match p.what {
                Point::Break { addr, .. } => Some(addr),
                Point::Watch(_) => None,
            })
            .collect()
    }

    fn watch_marks(&self) -> Vec<WatchMark> {
        self.points
            .iter()
            .filter_map(|p| match p.what {
                Point::Watch(m) => Some(m),
                Point::Break { .. } => None,
            })
            .collect()
    }

    fn sync_marks(&mut self) -> CmdResult {
        let (b, w) = (self.break_addrs(), self.watch_marks());
        self.engine
            .set_marks(&b, &w)
            .map_err(|a| format!("watch: 0x{a:03X} cannot be watched"))
    }

    /// Count a forward stop's hit on its breakpoint or watchpoint.
    fn count_hit(&mut self, stop: &Stop) {
        match stop {
            Stop::Breakpoint(pc) => {
                for p in &mut self.points {
                    if matches!(p.what, Point::Break { addr, .. } if addr == *pc) {
                        p.hits += 1;
                    }
                }
            }
            Stop::Watch(h) => {
                for p in &mut self.points {
                    if let Point::Watch(m) = p.what {
                        if sfr_slot(m.addr) == h.addr {
                            p.hits += 1;
                        }
                    }
                }
            }
            _ => {}
        }
    }

    /// A temporary breakpoint that stopped the run is deleted.
    fn drop_temporary(&mut self, stop: &Stop) {
        if let Stop::Breakpoint(pc) = stop {
            let before = self.points.len();
            self.points.retain(
                |p| !matches!(p.what, Point::Break { addr, temporary: true } if addr == *pc),
            );
            if self.points.len() != before {
                let _ = self.sync_marks();
            }
        }
    }

    /// The stop line and the instruction at the PC.
    fn report(&mut self, stop: Stop, out: &mut String, limit_text: &str) -> CmdResult {
        let pc = self.mcu().pc();
        let cycle = self.engine.cycle();
        match &stop {
            Stop::Limit if !limit_text.is_empty() => {
                let _ = writeln!(out, "Stopped: {limit_text} at cycle {cycle}");
            }
            Stop::Done | Stop::Limit => {}
            Stop::Breakpoint(a) => {
                let ids: Vec<String> = self
                    .points
                    .iter()
                    .filter(|p| matches!(p.what, Point::Break { addr, .. } if addr == *a))
                    .map(|p| p.id.to_string())
                    .collect();
                let _ = writeln!(
                    out,
                    "Breakpoint {} at 0x{a:04X}{}, cycle {cycle}",
                    ids.join(","),
                    self.place(*a)
                );
                self.drop_temporary(&stop);
            }
            Stop::Watch(h) => {
                let name = self.data_name(h.addr);
                if h.write {
                    let _ = writeln!(
                        out,
                        "Watchpoint: {name} (0x{:03X}) written 0x{:02X} (was 0x{:02X}) by the instruction at cycle {}, now cycle {cycle}",
                        h.addr, h.value, h.old, h.cycle
                    );
                } else {
                    let _ = writeln!(
                        out,
                        "Watchpoint: {name} (0x{:03X}) read 0x{:02X} by the instruction at cycle {}, now cycle {cycle}",
                        h.addr, h.value, h.cycle
                    );
                }
            }
            Stop::Halted(why) => {
                let _ = writeln!(out, "The run is over: {why}, cycle {cycle}");
            }
            Stop::HistoryStart => {
                let _ = writeln!(
                    out,
                    "Reached the start of the recorded history, cycle {cycle}"
                );
            }
            Stop::Scenario(_) => {
                let line = self.scenario_line().unwrap_or_default();
                let _ = writeln!(out, "Scenario: {line}, cycle {cycle}");
            }
        }
        let _ = writeln!(out, "=> {}", self.insn_line(pc));
        self.last_stop_update();
        self.stop = Some(stop);
        Ok(())
    }

    fn last_stop_update(&mut self) {
        self.previous_stop = self.last_stop;
        self.last_stop = self.engine.cycle();
    }

    /// `0x0005 <loop+1> incf 0x20, f  ; t.asm:12`.
    pub(crate) fn insn_line(&self, a: u16) -> String {
        let word = self.mcu().program_word(a);
        let insn = decode(word);
        let sym = |code: bool, v: u16| -> Option<String> {
            if code {
                self.image.code_label(v as u32).map(str::to_string)
            } else {
                None
            }
        };
        let text = insn.display_with(&sym).to_string();
        let src = self
            .image
            .source_of(a as u32)
            .map(|(f, l)| format!("  ; {}:{l}", short(f)))
            .unwrap_or_default();
        format!(
            "0x{a:04X}{:<14} {word:04X}  {text:<24}{src}",
            self.label_at(a)
        )
    }

    /// ` <label+off>` for a program address, or "".
    pub(crate) fn label_at(&self, a: u16) -> String {
        self.image
            .symbols
            .iter()
            .filter(|s| s.kind == SymbolKind::Code && s.value <= a as u32)
            .max_by_key(|s| (s.value, std::cmp::Reverse(s.name.clone())))
            .map(|s| {
                let off = a as u32 - s.value;
                if off == 0 {
                    format!(" <{}>", s.name)
                } else {
                    format!(" <{}+{off}>", s.name)
                }
            })
            .unwrap_or_default()
    }

    /// ` (label) file.asm:LINE` for a program address.
    pub(crate) fn place(&self, a: u16) -> String {
        let mut s = String::new();
        if let Some(l) = self.image.code_label(a as u32) {
            let _ = write!(s, " ({l})");
        }
        if let Some((f, line)) = self.image.source_of(a as u32) {
            let _ = write!(s, " {}:{line}", short(f));
        }
        s
    }

    /// The name to show for a data address: a data symbol, an SFR, or hex.
    pub(crate) fn data_name(&self, a: u16) -> String {
        if let Some(s) = sfr::at(a) {
            return s.name.to_string();
        }
        self.image
            .symbols
            .iter()
            .find(|s| s.kind == SymbolKind::Data && s.value == a as u32)
            .map_or_else(|| format!("0x{a:03X}"), |s| s.name.clone())
    }

    /// A program LOC: a code label, `0xADDR`, or `file.asm:LINE`.
    pub(crate) fn code_loc(&self, loc: &str) -> Result<u16, String> {
        if let Some((file, line)) = loc.rsplit_once(':') {
            let n: u32 = line
                .parse()
                .map_err(|_| format!("'{loc}': '{line}' is not a line number"))?;
            let addrs = self.image.addrs_of_line(file, n);
            if self.image.lines.is_empty() {
                return Err(format!(
                    "'{loc}': the image has no source lines (give the ELF, or the HEX with its ELF beside it)"
                ));
            }
            return addrs
                .first()
                .map(|a| *a as u16)
                .ok_or_else(|| format!("'{loc}': no code at that line"));
        }
        if let Some(s) = self.image.symbol(loc) {
            if s.kind == SymbolKind::Code {
                return Ok(s.value as u16 & 0x1FFF);
            }
            return Err(format!("'{loc}' is a data symbol, not a program location"));
        }
        match command::parse_u64(loc) {
            Some(v) if v < 0x2000 => Ok(v as u16),
            Some(v) => Err(format!(
                "'{loc}': 0x{v:X} is outside program memory (0x0000-0x1FFF)"
            )),
            None => Err(format!(
                "'{loc}' is neither a label of the image, an address nor file.asm:LINE"
            )),
        }
    }

    /// A data LOC: a data symbol, an SFR name, or `0xADDR`.
    pub(crate) fn data_loc(&self, loc: &str) -> Result<u16, String> {
        if let Some(s) = sfr::by_name(&loc.to_ascii_uppercase()) {
            return Ok(s.addrs[0]);
        }
        if let Some(s) = self.image.symbol(loc) {
            if s.kind == SymbolKind::Data && s.value < 0x200 {
                return Ok(s.value as u16);
            }
            return Err(format!(
                "'{loc}' is not a data address (a code label or a constant above 0x1FF)"
            ));
        }
        match command::parse_u64(loc) {
            Some(v) if v < 0x200 => Ok(v as u16),
            Some(v) => Err(format!(
                "'{loc}': 0x{v:X} is outside data memory (0x000-0x1FF)"
            )),
            None => Err(format!(
                "'{loc}' is neither a data symbol, an SFR name nor an address"
            )),
        }
    }

    /// A byte-valued expression.
    fn byte_value(&self, e: &str, what: &str) -> Result<u8, String> {
        let v = self.eval(e)?;
        u8::try_from(v).map_err(|_| format!("{what}: {e} = {v} does not fit in a byte"))
    }

    /// `print`'s expressions: terms joined left to right by `+ - & | ^`; a
    /// term is a number, W, PC, a register or data symbol (its value), a
    /// code label (its address), or `&NAME` (a data symbol's address).
    pub(crate) fn eval(&self, e: &str) -> Result<u64, String> {
        let mut acc: Option<u64> = None;
        let mut op = '+';
        let mut term = String::new();
        let flush = |term: &mut String, acc: &mut Option<u64>, op: char| -> Result<(), String> {
            let t = term.trim();
            if t.is_empty() {
                return Err(format!("'{e}': missing operand"));
            }
            let v = self.term(t)?;
            let a = acc.unwrap_or(0);
            *acc = Some(match op {
                '+' => a.wrapping_add(v),
                '-' => a.wrapping_sub(v),
                '&' => a & v,
                '|' => a | v,
                _ => a ^ v,
            });
            term.clear();
            Ok(())
        };
        for ch in e.chars() {
            if "+-&|^".contains(ch) {
                if term.trim().is_empty() && ch == '&' {
                    // `&NAME`: an address, not an operator.
                    term.push(ch);
                    continue;
                }
                flush(&mut term, &mut acc, op)?;
                op = ch;
            } else {
                term.push(ch);
            }
        }
        flush(&mut term, &mut acc, op)?;
        Ok(acc.unwrap_or(0))
    }

    fn term(&self, t: &str) -> Result<u64, String> {
        let mcu = self.mcu();
        if let Some(n) = t.strip_prefix('&') {
            return self.data_loc(n.trim()).map(u64::from);
        }
        match t.to_ascii_uppercase().trim_start_matches('$') {
            "W" => return Ok(mcu.w() as u64),
            "PC" => return Ok(mcu.pc() as u64),
            "CYCLE" => return Ok(mcu.cycle()),
            _ => {}
        }
        if let Some(s) = sfr::by_name(&t.to_ascii_uppercase()) {
            return Ok(mcu.peek(s.addrs[0]) as u64);
        }
        if let Some(s) = self.image.symbol(t) {
            return Ok(match s.kind {
                SymbolKind::Code => s.value as u64,
                SymbolKind::Data if s.value < 0x200 => mcu.peek(s.value as u16) as u64,
                SymbolKind::Data => s.value as u64,
            });
        }
        if let Some(inner) = t.strip_prefix('*') {
            let a = self.eval(inner)?;
            if a >= 0x200 {
                return Err(format!("'{t}': 0x{a:X} is outside data memory"));
            }
            return Ok(mcu.peek(a as u16) as u64);
        }
        command::parse_u64(t).ok_or_else(|| {
            format!("'{t}' is neither a number, W, PC, a register nor a symbol of the image")
        })
    }

    fn registers(&self, out: &mut String) {
        let mcu = self.mcu();
        let _ = writeln!(out, "W        0x{:02X}", mcu.w());
        let _ = writeln!(out, "PC       0x{:04X}{}", mcu.pc(), self.place(mcu.pc()));
        for s in sfr::SFRS {
            if s.name == "INDF" {
                continue;
            }
            let v = mcu.peek(s.addrs[0]);
            let bits: Vec<String> = (0..8)
                .rev()
                .filter(|&b| !s.bits[b].is_empty())
                .map(|b| format!("{}={}", s.bits[b], (v >> b) & 1))
                .collect();
            let line = format!("{:<8} 0x{v:02X}  {}", s.name, bits.join(" "));
            out.push_str(line.trim_end());
            out.push('\n');
        }
    }

    fn examine(&self, count: u32, unit: Unit, loc: &str, out: &mut String) -> CmdResult {
        let mcu = self.mcu();
        match unit {
            Unit::Byte => {
                let a = self.data_loc(loc)?;
                let end = (a as u32 + count).min(0x200) as u16;
                let mut x = a;
                while x < end {
                    let _ = write!(out, "0x{x:03X}:");
                    for y in x..(x + 8).min(end) {
                        let _ = write!(out, " {:02X}", mcu.peek(y));
                    }
                    out.push('\n');
                    x += 8;
                }
            }
            Unit::Word => {
                let a = self.code_loc(loc)?;
                let end = (a as u32 + count).min(0x2000) as u16;
                let mut x = a;
                while x < end {
                    let _ = write!(out, "0x{x:04X}:");
                    for y in x..(x + 8).min(end) {
                        let _ = write!(out, " {:04X}", mcu.program_word(y));
                    }
                    out.push('\n');
                    x += 8;
                }
            }
        }
        Ok(())
    }

    fn list(&self, out: &mut String) -> CmdResult {
        let pc = self.mcu().pc();
        let Some((file, line)) = self.image.source_of(pc as u32) else {
            return Err(format!(
                "list: no source line for 0x{pc:04X} (the image has no line information for it)"
            ));
        };
        let path = self.source_path(file);
        let text = input::read_text(&path, "source", input::MAX_FILE, |e| {
            CliError::Input(format!("{}: cannot read: {e}", path.display()))
        })
        .map_err(|e| format!("list: {e}"))?;
        let lines: Vec<&str> = text.lines().collect();
        let from = line.saturating_sub(5).max(1);
        for n in from..(from + 10) {
            let Some(t) = lines.get(n as usize - 1) else {
                break;
            };
            let mark = if n == line { "=>" } else { "  " };
            let _ = writeln!(out, "{mark} {n:>5}  {t}");
        }
        Ok(())
    }

    /// Where a recorded source file is: as recorded, or beside the firmware.
    pub(crate) fn source_path(&self, file: &str) -> PathBuf {
        let p = Path::new(file);
        if p.is_file() {
            return p.to_path_buf();
        }
        let dir = self.firmware.parent().unwrap_or(Path::new(""));
        let beside = dir.join(p.file_name().unwrap_or_default());
        if beside.is_file() {
            beside
        } else {
            p.to_path_buf()
        }
    }
}

/// The storage address of a data address (mirrors share one).
fn sfr_slot(a: u16) -> u16 {
    match sfr::locate(a) {
        sfr::Location::Gpr(c) | sfr::Location::Sfr(c) => c,
        sfr::Location::Unimplemented => a,
    }
}

fn kind_name(k: WatchKind) -> &'static str {
    match k {
        WatchKind::Read => "read",
        WatchKind::Write => "write",
        WatchKind::Access => "access",
    }
}

/// The last path component of a recorded file name.
fn short(f: &str) -> &str {
    f.rsplit(['/', '\\']).next().unwrap_or(f)
}

const HELP: &str = "\
break LOC, tbreak LOC, delete [N], info breakpoints
watch LOC [read|write|access] [if == V]
continue [N], stepi [N], next, finish, until-cycle N
reverse-stepi [N], reverse-next, reverse-finish, reverse-continue
print EXPR, info registers, x/Nxb LOC (data), x/Nxh LOC (program)
set var LOC = V, set pin RB0 = 0|1|z
disassemble, list, info stack, info devices, time, dump, quit
snapshot save FILE, snapshot restore FILE (state files)
LOC: a label or symbol, 0xADDR, or file.asm:LINE (docs/debugger.md)
";

/// The board of `--board`, or the board and steps of `--scenario`.
fn setup_of(a: &DebugArgs, image: &Image) -> Result<Option<Setup>, CliError> {
    if let Some(b) = &a.board {
        return Setup::board(b).map(Some);
    }
    if let Some(s) = &a.scenario {
        return Setup::scenario(s, &(a.firmware.clone(), image.clone())).map(Some);
    }
    Ok(None)
}

/// `picsim debug`.
pub fn run(a: &DebugArgs) -> Result<ExitCode, CliError> {
    if a.snapshot_interval == 0 {
        return Err(CliError::Usage(
            "--snapshot-interval: must be at least 1".into(),
        ));
    }
    let image = input::load_image(&a.firmware)?;
    let image = input::with_symbols_beside(&a.firmware, image)?;
    let setup = setup_of(a, &image)?;
    let mut session = Session::new(
        image,
        a.firmware.clone(),
        setup,
        a.run_limit,
        a.snapshot_interval,
    );
    match &a.batch {
        Some(spec) => batch(&mut session, spec),
        None => interactive(&mut session),
    }
}

/// Batch mode: each command echoed after `(picsim) `, then its output; a
/// bad command is one line on stderr naming the file and line, exit 2.
fn batch(session: &mut Session, spec: &str) -> Result<ExitCode, CliError> {
    let (name, text) = if spec == "-" {
        let mut s = String::new();
        std::io::Read::read_to_string(&mut std::io::stdin().take_limit(), &mut s)
            .map_err(|e| CliError::Input(format!("stdin: cannot read: {e}")))?;
        ("stdin".to_string(), s)
    } else {
        let p = Path::new(spec);
        let t = input::read_text(p, "batch", input::MAX_FILE, |e| {
            CliError::Input(format!("{spec}: cannot read: {e}"))
        })?;
        (spec.to_string(), t)
    };
    for (i, line) in text.lines().enumerate() {
        if line.trim().is_empty() {
            continue;
        }
        outln!("(picsim) {}", line.trim())?;
        let mut out = String::new();
        let r = session.execute(line, &mut out);
        crate::out::with_stdout(|w| std::io::Write::write_all(w, out.as_bytes()))?;
        match r {
            Ok(true) => {}
            Ok(false) => return Ok(ExitCode::SUCCESS),
            Err(e) => {
                return Err(CliError::Input(format!("{name}:{}: {e}", i + 1)));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// A reader of standard input with the size limit of batch files.
trait TakeLimit {
    fn take_limit(self) -> std::io::Take<std::io::Stdin>;
}

impl TakeLimit for std::io::Stdin {
    fn take_limit(self) -> std::io::Take<std::io::Stdin> {
        std::io::Read::take(self, input::MAX_FILE)
    }
}

/// Interactive mode: rustyline's line editing and history; errors are
/// printed and the session goes on.
fn interactive(session: &mut Session) -> Result<ExitCode, CliError> {
    let mut rl =
        rustyline::DefaultEditor::new().map_err(|e| CliError::Input(format!("terminal: {e}")))?;
    outln!("picsim debugger: 'help' lists the commands, 'quit' ends.")?;
    {
        let mut out = String::new();
        let _ = session.report(Stop::Done, &mut out, "");
        crate::out::with_stdout(|w| std::io::Write::write_all(w, out.as_bytes()))?;
    }
    loop {
        match rl.readline("(picsim) ") {
            Ok(line) => {
                if !line.trim().is_empty() {
                    let _ = rl.add_history_entry(line.as_str());
                }
                let mut out = String::new();
                let r = session.execute(&line, &mut out);
                crate::out::with_stdout(|w| std::io::Write::write_all(w, out.as_bytes()))?;
                match r {
                    Ok(true) => {}
                    Ok(false) => break,
                    Err(e) => errln!("error: {e}"),
                }
            }
            Err(rustyline::error::ReadlineError::Interrupted) => continue,
            Err(rustyline::error::ReadlineError::Eof) => break,
            Err(e) => return Err(CliError::Input(format!("terminal: {e}"))),
        }
    }
    Ok(ExitCode::SUCCESS)
}
