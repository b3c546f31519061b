//! `picsim run FIRMWARE --cycles N`: the bare chip, no world.

use std::process::ExitCode;

use picsim_emulator::image::{Image, SymbolKind};
use picsim_emulator::trace::write_dump;
use picsim_emulator::{sfr, Mcu, McuOptions, StopReason};

use crate::coverage::Analysis;
use crate::error::{parse_number, CliError};
use crate::out::{self, errln};
use crate::output::Sink;

/// The cycle limit of a bare run without `--cycles`.
pub const DEFAULT_CYCLES: u64 = 5_000;

/// Chip warnings shown on stderr after a bare run; the rest are counted.
pub const MAX_WARNINGS: usize = 10;

/// What the bare run should do.
#[derive(Debug, Clone)]
pub struct BareRun {
    /// Label for trace headers.
    pub program: String,
    /// Cycle limit.
    pub cycles: u64,
    /// Fosc in Hz.
    pub clock_hz: u32,
    /// The family member (`--chip`).
    pub part: picsim_emulator::Part,
    /// Instruction trace destination (`-` = stdout).
    pub trace_insn: Option<String>,
    /// Extra register columns.
    pub trace_regs: Vec<u16>,
    /// Instruction trace window.
    pub from: u64,
    /// End of the window (exclusive).
    pub to: u64,
    /// Print the final dump to stdout (or append it to a trace on stdout).
    pub dump: bool,
    /// Stop before the first of these addresses reached (as written, and
    /// the address).
    pub stop_at: Vec<(String, u16)>,
    /// Write the bytes the USART transmitted to this destination.
    pub uart: Option<String>,
    /// Write the final state to this state file.
    pub save_state: Option<String>,
    /// Start from this state (checked against the firmware).
    pub load_state: Option<(String, crate::state_file::State)>,
}

/// Parse `--trace-regs 0x0B,PORTB,counter`: addresses, SFR names of the
/// emulator's table, or data symbols of the image.
pub fn parse_regs(s: &str, image: &Image) -> Result<Vec<u16>, CliError> {
    s.split(',')
        .map(str::trim)
        .filter(|t| !t.is_empty())
        .map(|t| {
            if let Some(r) = sfr::by_name(&t.to_ascii_uppercase()) {
                return Ok(r.addrs[0]);
            }
            let v = match parse_number("--trace-regs", t) {
                Ok(v) => v,
                Err(e) => match image.symbol(t) {
                    Some(sym) if sym.kind == SymbolKind::Data => sym.value as u64,
                    _ if t.starts_with(|c: char| c.is_ascii_digit()) => return Err(e),
                    _ => {
                        return Err(CliError::Usage(format!(
                            "--trace-regs: '{t}' is neither an address, an SFR name nor a data symbol of the image"
                        )))
                    }
                },
            };
            if v > 0x1FF {
                return Err(CliError::Usage(format!(
                    "--trace-regs: {t} is outside the data space 0x000-0x1FF"
                )));
            }
            Ok(v as u16)
        })
        .collect()
}

/// Resolve `--stop-at LABEL|ADDR` against the image's symbols.
pub fn parse_stop(image: &Image, s: &str) -> Result<u16, CliError> {
    if let Some(sym) = image.symbol(s) {
        return Ok(sym.value as u16 & 0x1FFF);
    }
    match parse_number("--stop-at", s) {
        Ok(v) if v < 0x2000 => Ok(v as u16),
        _ => Err(CliError::Usage(format!(
            "--stop-at: '{s}' is neither a program address nor a label of the image"
        ))),
    }
}

/// Run the bare chip: exit 0, or 1 when `--stop-at` was given and none
/// of its addresses was reached. The stop line and the chip's warnings go
/// to stderr.
pub fn run(image: &Image, opts: &BareRun, analysis: Analysis) -> Result<ExitCode, CliError> {
    let mut mcu = Mcu::new(
        image,
        McuOptions {
            clock_hz: opts.clock_hz,
            part: opts.part,
            ..McuOptions::default()
        },
    );
    analysis.enable(&mut mcu);
    if let Some((file, st)) = &opts.load_state {
        if opts.cycles < st.cycle {
            return Err(CliError::Usage(format!(
                "--load-state: the state is at cycle {}, after --cycles {} (both count from power-on)",
                st.cycle, opts.cycles
            )));
        }
        st.replay_bare(&mut mcu)
            .map_err(|e| CliError::Input(format!("{file}: {e}")))?;
    }
    let stops: Vec<u16> = opts.stop_at.iter().map(|(_, a)| *a).collect();
    let tracer = crate::world::insn_tracer(
        &opts.trace_insn,
        &opts.trace_regs,
        (opts.from, opts.to),
        &opts.program,
        format!("clock: {} Hz, cycles {}", opts.clock_hz, opts.cycles),
    )?;
    let stop = if let (Some(spec), Some((mut tracer, _, _))) = (&opts.trace_insn, tracer) {
        let stop = run_loop(&mut mcu, opts.cycles, &stops, &mut tracer);
        if opts.dump && spec == "-" {
            write_dump(&mcu, tracer.writer()).map_err(|e| CliError::write(spec, e))?;
        }
        let sink = tracer.finish().map_err(|e| CliError::write(spec, e))?;
        sink.commit().map_err(|e| CliError::write(spec, e))?;
        stop
    } else {
        run_loop(
            &mut mcu,
            opts.cycles,
            &stops,
            &mut picsim_emulator::NoObserver,
        )
    };
    if let Some(spec) = &opts.uart {
        let mut sink = Sink::open(spec).map_err(|e| CliError::write(spec, e))?;
        for b in mcu.usart_tx_log() {
            std::io::Write::write_all(&mut sink, &[b.data as u8])
                .map_err(|e| CliError::write(spec, e))?;
        }
        sink.commit().map_err(|e| CliError::write(spec, e))?;
    }
    analysis.finish(image, &mcu)?;
    if let Some(spec) = &opts.save_state {
        let edits = opts
            .load_state
            .as_ref()
            .map(|(_, s)| s.edits.clone())
            .unwrap_or_default();
        crate::state_file::save(spec, image, &mcu, opts.clock_hz, "bare", edits, Vec::new())?;
    }
    let reached = matches!(stop, StopReason::Breakpoint(_));
    finish(&mcu, opts, &stop.to_string(), reached)
}

/// The end of a bare or board run: the dump (`--dump`), the chip's
/// warnings and the stop line on stderr; exit 0, or 1 when `--stop-at`
/// was given and none of its addresses was `reached`.
pub fn finish(mcu: &Mcu, opts: &BareRun, stop: &str, reached: bool) -> Result<ExitCode, CliError> {
    if opts.dump && opts.trace_insn.as_deref() != Some("-") {
        out::with_stdout(|w| write_dump(mcu, w))?;
    }
    let warnings = mcu.warnings();
    for w in warnings.iter().take(MAX_WARNINGS) {
        let (cycle, text) = crate::event_trace::warning_line(w);
        errln!("picsim: warning: cycle {cycle}: {text}");
    }
    // The chip keeps the first `log::WARNINGS_CAPACITY` and counts the rest.
    let total = warnings.len() as u64 + mcu.warnings_dropped();
    if total > MAX_WARNINGS as u64 {
        errln!(
            "picsim: warning: {} more warnings not shown",
            total - MAX_WARNINGS as u64
        );
    }
    let cycle = mcu.cycle();
    let over = if stop == "cycle limit" && cycle > opts.cycles {
        format!(
            "; --cycles {}: the last instruction began before the limit and took {} cycles",
            opts.cycles,
            cycle + 1 - opts.cycles
        )
    } else {
        String::new()
    };
    errln!(
        "picsim: stopped: {stop} at cycle {cycle} (decimal; 0x{cycle:X} in traces and dumps), PC {:04X}{over}",
        mcu.pc()
    );
    if !opts.stop_at.is_empty() && !reached {
        let names: Vec<&str> = opts.stop_at.iter().map(|(n, _)| n.as_str()).collect();
        errln!(
            "picsim: --stop-at {} not reached: stopped by {stop}",
            names.join(",")
        );
        return Ok(ExitCode::from(1));
    }
    Ok(ExitCode::SUCCESS)
}

/// Run to `cycles` or the first of `stops`: one address is the chip's
/// breakpoint; several are checked before each instruction.
fn run_loop<O: picsim_emulator::Observer>(
    mcu: &mut Mcu,
    cycles: u64,
    stops: &[u16],
    obs: &mut O,
) -> StopReason {
    if stops.len() <= 1 {
        mcu.set_breakpoint(stops.first().copied());
        loop {
            match mcu.run_until_with(cycles, obs) {
                StopReason::PinChange => continue,
                other => return other,
            }
        }
    }
    loop {
        let pc = mcu.pc();
        if stops.contains(&pc) {
            return StopReason::Breakpoint(pc);
        }
        if mcu.cycle() >= cycles {
            return StopReason::CycleLimit;
        }
        match mcu.run_until_with(mcu.cycle() + 1, obs) {
            StopReason::CycleLimit | StopReason::PinChange => {}
            other => return other,
        }
    }
}
