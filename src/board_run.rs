//! `picsim run FIRMWARE --board BOARD`: the firmware on a board of plug-in
//! devices without a maze (the bare chip is the board with no devices):
//! the plug-in loop ([`Bench`]) to a cycle limit or a `--stop-at` address,
//! with the event trace (`--trace`), the instruction trace, a VCD of every
//! I/O pin (`--vcd`) and what the USART sent (`--uart`).

use std::io::Write;
use std::path::Path;
use std::process::ExitCode;

use picsim_emulator::image::Image;
use picsim_emulator::part::Part;
use picsim_emulator::pins::Pin;
use picsim_emulator::{Mcu, McuOptions};
use picsim_peripherals::board_file::{self, BoardSpec};
use picsim_peripherals::{Bench, Chip};

use crate::bare::BareRun;
use crate::error::CliError;
use crate::event_trace::{self, Header, Probes, TraceChip};
use crate::state_file::{self, State};
use crate::vcd_out;
use crate::world::{finish_insn_trace, insn_tracer, open, write_out};

/// A board for `--board NAME|FILE`: a file when one exists by that name,
/// else a built-in board (`picsim boards`). Also returns the trace header
/// text (name and hash).
pub fn load_board(spec: &str) -> Result<(BoardSpec, String), CliError> {
    let path = Path::new(spec);
    if path.exists() {
        let text = crate::input::read_text(path, "board", board_file::MAX_BOARD_BYTES, |e| {
            CliError::Input(format!("{spec}: {e}"))
        })?;
        let b = BoardSpec::parse(&path.display().to_string(), &text)?;
        let name = path
            .file_name()
            .map_or(spec.into(), |n| n.to_string_lossy().into_owned());
        return Ok((
            b,
            format!("{name} fnv64={:016X}", event_trace::fnv64(text.as_bytes())),
        ));
    }
    match board_file::builtin(spec) {
        Some(b) => Ok((b?, spec.to_string())),
        None => Err(CliError::Usage(format!(
            "--board: '{spec}' is neither a file nor a built-in board ({})",
            board_file::BUILTIN
                .iter()
                .map(|b| b.0)
                .collect::<Vec<_>>()
                .join(", ")
        ))),
    }
}

/// The outputs only a board run writes.
#[derive(Debug, Default, Clone)]
pub struct BoardOutputs {
    /// Event trace destination.
    pub trace: Option<String>,
    /// VCD destination.
    pub vcd: Option<String>,
    /// Registers in the VCD: (name, address).
    pub vcd_regs: Vec<(String, u16)>,
    /// The board as a state file names it (`--board`'s value), for
    /// `--save-state` / `--load-state`.
    pub state_board: String,
}

/// Run the board to the first position at or after cycle `c` (or the end
/// of the run), as the debugger's engine does.
fn run_board_to(bench: &mut Bench<TraceChip>, c: u64) {
    while !bench.done() && bench.cycle() < c {
        bench.step(c);
        let _ = bench.take_watched_edges();
    }
}

/// Every I/O pin of the 40-pin package, for the VCD (named by the pin).
fn all_pins() -> Vec<(Pin, &'static str)> {
    (0..40)
        .filter_map(Pin::from_index)
        .map(|p| (p, ""))
        .collect()
}

/// A 28-pin part has no PORTD/PORTE: a device wired there is an error.
fn check_ports(board: &BoardSpec, board_name: &str, part: Part) -> Result<(), CliError> {
    for d in &board.devices {
        for p in d.pins() {
            if !part.has_port(p.pin.port) {
                return Err(CliError::Input(format!(
                    "{board_name}: device '{}' pin {} = {}: the {} (28 pins) has no PORT{:?}",
                    d.name(),
                    p.role,
                    p.pin,
                    part.name(),
                    p.pin.port
                )));
            }
        }
    }
    Ok(())
}

/// `--load-state`: re-execute the board from power-on with the file's
/// edits, then check the chip and the board against the file.
fn restore_state(
    bench: &mut Bench<TraceChip>,
    (file, st): &(String, State),
    cycles: u64,
) -> Result<(), CliError> {
    if cycles < st.cycle {
        return Err(CliError::Usage(format!(
            "--load-state: the state is at cycle {}, after --cycles {cycles} (both count from power-on)",
            st.cycle
        )));
    }
    for (c, e) in &st.edits {
        run_board_to(bench, *c);
        e.apply(&mut bench.chip_mut().inner.0);
    }
    run_board_to(bench, st.cycle);
    let lines = state_file::board_lines(None, bench.devices(), bench.cycle());
    st.verify(&bench.chip().inner.0)
        .and_then(|()| st.verify_board(&lines))
        .map_err(|e| CliError::Input(format!("{file}: {e}")))
}

/// Run the board to `cycles` or one of the `stops` addresses (one
/// breakpoint is the chip's; several are checked every cycle): the
/// breakpoint reached, if any, and the stop's text.
fn run_to_stops(bench: &mut Bench<TraceChip>, cycles: u64, stops: &[u16]) -> (Option<u16>, String) {
    if stops.len() == 1 {
        bench.chip_mut().inner.0.set_breakpoint(Some(stops[0]));
    }
    let mut reached = None;
    while !bench.done() && bench.cycle() < cycles {
        let pc = bench.chip().inner.0.pc();
        if stops.len() > 1 && stops.contains(&pc) {
            reached = Some(pc);
            break;
        }
        let to = if stops.len() > 1 {
            bench.cycle() + 1
        } else {
            cycles
        };
        bench.step(to);
        let _ = bench.take_watched_edges();
    }
    let mcu = &bench.chip().inner.0;
    if reached.is_none() && stops.len() == 1 && bench.halted().is_some() && mcu.pc() == stops[0] {
        reached = Some(stops[0]);
    }
    let stop_text = match (reached, bench.halted()) {
        (Some(pc), _) => format!("breakpoint {pc:04X}"),
        (None, Some(why)) => why.to_string(),
        (None, None) => "cycle limit".to_string(),
    };
    (reached, stop_text)
}

/// Run `image` on `board` to `opts.cycles` (or a `--stop-at` address):
/// exit 0, or 1 when `--stop-at` was given and not reached.
pub fn run(
    image: &Image,
    opts: &BareRun,
    board: BoardSpec,
    board_name: &str,
    out: &BoardOutputs,
    analysis: crate::coverage::Analysis,
) -> Result<ExitCode, CliError> {
    check_ports(&board, board_name, opts.part)?;
    let trace_sink = open(&out.trace)?;
    let vcd_sink = open(&out.vcd)?;
    let uart_sink = open(&opts.uart)?;
    let mut probes = Probes::default();
    probes.signals = vcd_sink.is_some();
    probes.regs = out.vcd_regs.iter().map(|r| r.1).collect();
    probes.insn = insn_tracer(
        &opts.trace_insn,
        &opts.trace_regs,
        (opts.from, opts.to),
        &opts.program,
        format!(
            "clock: {} Hz, board {board_name}, cycles {}",
            opts.clock_hz, opts.cycles
        ),
    )?;
    let mut mcu = Mcu::new(
        image,
        McuOptions {
            clock_hz: opts.clock_hz,
            vdd: board.supply_v,
            part: opts.part,
            ..McuOptions::default()
        },
    );
    analysis.enable(&mut mcu);
    let stops: Vec<u16> = opts.stop_at.iter().map(|(_, a)| *a).collect();
    let pins = all_pins();
    let initial: Vec<Option<bool>> = pins.iter().map(|(p, _)| mcu.pin_driven(*p)).collect();
    let mut chip = TraceChip::new(mcu, trace_sink.is_some() || vcd_sink.is_some(), probes);
    chip.keep_edges = vcd_sink.is_some();
    let cps = opts.clock_hz as f64 / 4.0;
    let mut bench = Bench::new(chip, cps, board.devices);
    bench.set_recording(trace_sink.is_some());
    if vcd_sink.is_some() {
        for (p, _) in &pins {
            bench.watch(*p);
        }
    }
    if let Some(ls) = &opts.load_state {
        restore_state(&mut bench, ls, opts.cycles)?;
    }
    let (reached, stop_text) = run_to_stops(&mut bench, opts.cycles, &stops);
    // Outputs.
    let chip = bench.chip();
    let mut probes = chip.probes.borrow_mut();
    finish_insn_trace(&mut probes, &opts.trace_insn)?;
    write_out(uart_sink, |sink| {
        chip.inner
            .0
            .usart_tx_log()
            .iter()
            .try_for_each(|b| sink.write_all(&[b.data as u8]))
    })?;
    write_out(trace_sink, |sink| {
        let records = event_trace::chip_records(chip, &mut probes);
        let h = Header {
            firmware: opts.program.clone(),
            firmware_hash: image.fingerprint(),
            words: image.words_used(),
            maze: "none".into(),
            board: board_name.to_string(),
            seed: 0,
            clock_hz: u64::from(opts.clock_hz),
        };
        event_trace::write_trace(sink, &h, bench.events(), &records)
    })?;
    write_out(vcd_sink, |sink| {
        let reg_names: Vec<String> = out.vcd_regs.iter().map(|r| r.0.clone()).collect();
        let v = vcd_out::VcdInput {
            sensor: &[],
            adc: &chip.adc_results(),
            clock_hz: f64::from(opts.clock_hz),
            pins: &pins,
            initial: &initial,
            edges: &chip.edges,
            signals: &probes.sig_changes,
            samples: &[],
            regs: &reg_names,
            reg_changes: &probes.reg_changes,
            end: chip.cycle(),
        };
        vcd_out::write(sink, &v)
    })?;
    drop(probes);
    for line in bench.report() {
        crate::out::errln!("picsim: board: {line}");
    }
    let mcu = &bench.chip().inner.0;
    analysis.finish(image, mcu)?;
    if let Some(spec) = &opts.save_state {
        let edits = opts
            .load_state
            .as_ref()
            .map(|(_, s)| s.edits.clone())
            .unwrap_or_default();
        let lines = state_file::board_lines(None, bench.devices(), bench.cycle());
        state_file::save(
            spec,
            image,
            mcu,
            opts.clock_hz,
            &out.state_board,
            edits,
            lines,
        )?;
    }
    crate::bare::finish(mcu, opts, &stop_text, reached.is_some())
}
