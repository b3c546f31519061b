//! State files: `picsim run --save-state F` / `--load-state F` and the
//! debugger's `snapshot save F` / `snapshot restore F` (format in
//! docs/debugger.md, "State files").
//!
//! A state is kept as what reproduces it exactly: the firmware's
//! fingerprint, the clock, part and board, the cycle, and the hand edits
//! of a debugging session (`set var`, `set pin`) with the cycle of each.
//! The machine is deterministic, so re-executing from power-on with the
//! edits reaches the same state, peripherals' internal counters, pending
//! events and board devices included. The file also holds the state's
//! dump (`V`/`D` records: every register, W, PC, the stack, the cycle),
//! which loading checks byte for byte after re-executing: a file of
//! another firmware, board or picsim fails there, never silently. On a
//! board (version 2) it holds the board's lines too — the scenario's
//! state and every device's report lines, as `info devices` prints them —
//! which loading checks the same way.

use std::fmt::Write as _;

use picsim_emulator::image::Image;
use picsim_emulator::pins::Pin;
use picsim_emulator::{Mcu, Part};
use picsim_peripherals::devices::uart::Terminal;
use picsim_peripherals::Device;

use crate::error::CliError;
use crate::input;
use crate::output::Sink;

/// The format version this picsim writes. Version 1 (no `machine`
/// records) is read too.
pub const VERSION: u32 = 2;

/// A hand change of the present, at a cycle.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Edit {
    /// `set var ADDR = V`.
    Var(u16, u8),
    /// `set var W = V`.
    W(u8),
    /// `set var PC = V`.
    Pc(u16),
    /// `set pin PIN = 0|1|z`.
    Pin(Pin, Option<bool>),
}

impl Edit {
    /// Apply to the chip.
    pub fn apply(self, mcu: &mut Mcu) {
        match self {
            Edit::Var(a, v) => mcu.poke(a, v),
            Edit::W(v) => mcu.set_w(v),
            Edit::Pc(v) => mcu.set_pc(v),
            Edit::Pin(p, l) => mcu.set_pin_level(p, l),
        }
    }
}

/// One state file's contents.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct State {
    /// [`Image::fingerprint`](picsim_emulator::image::Image::fingerprint) of the firmware.
    pub firmware: u64,
    /// Fosc in Hz.
    pub clock_hz: u32,
    /// The part's name (`PIC16F877A`).
    pub part: String,
    /// The board as the command line named it (`bare` without one).
    pub board: String,
    /// The cycle of the state.
    pub cycle: u64,
    /// The hand edits, in order, each with the cycle it was made at.
    pub edits: Vec<(u64, Edit)>,
    /// The board's lines ([`board_lines`]); none on the bare chip.
    pub machine: Vec<String>,
    /// The dump of the state (`picsim run --dump`'s lines).
    pub dump: Vec<String>,
}

/// The board's lines a state file keeps and `info devices` prints: the
/// scenario's state (`scenario: ...`) when steps run, then every device's
/// report lines as `name (kind): line`, with a terminal's transmission to
/// the chip still in flight at cycle `now`.
pub fn board_lines(scenario: Option<String>, devices: &[Box<dyn Device>], now: u64) -> Vec<String> {
    let mut v: Vec<String> = scenario
        .map(|l| format!("scenario: {l}"))
        .into_iter()
        .collect();
    for d in devices {
        for l in d.report() {
            v.push(format!("{} ({}): {l}", d.name(), d.kind()));
        }
        if let Some(t) = d.as_any().downcast_ref::<Terminal>() {
            if t.send_done_at() > now {
                v.push(format!(
                    "{} ({}): sending to the chip until cycle {}",
                    d.name(),
                    d.kind(),
                    t.send_done_at()
                ));
            }
        }
    }
    v
}

/// The dump lines of the chip's present state.
pub fn dump_lines(mcu: &Mcu) -> Vec<String> {
    let mut buf = Vec::new();
    // Writing to a Vec cannot fail.
    let _ = picsim_emulator::trace::write_dump(mcu, &mut buf);
    String::from_utf8_lossy(&buf)
        .lines()
        .map(str::to_string)
        .collect()
}

impl State {
    /// The file's text.
    pub fn to_text(&self) -> String {
        let mut s = String::new();
        let _ = writeln!(s, "picsim-state {VERSION}");
        let _ = writeln!(s, "firmware {:016x}", self.firmware);
        let _ = writeln!(s, "clock {}", self.clock_hz);
        let _ = writeln!(s, "part {}", self.part);
        let _ = writeln!(s, "board {}", self.board);
        let _ = writeln!(s, "cycle {}", self.cycle);
        for (c, e) in &self.edits {
            let _ = match e {
                Edit::Var(a, v) => writeln!(s, "edit {c} var 0x{a:03X} 0x{v:02X}"),
                Edit::W(v) => writeln!(s, "edit {c} w 0x{v:02X}"),
                Edit::Pc(v) => writeln!(s, "edit {c} pc 0x{v:04X}"),
                Edit::Pin(p, l) => writeln!(
                    s,
                    "edit {c} pin {p} {}",
                    match l {
                        Some(true) => "1",
                        Some(false) => "0",
                        None => "z",
                    }
                ),
            };
        }
        for l in &self.machine {
            let _ = writeln!(s, "machine {l}");
        }
        for l in &self.dump {
            let _ = writeln!(s, "{l}");
        }
        s.push_str("end\n");
        s
    }

    /// Read a state file's text; `Err` is `LINE: message`.
    pub fn parse(text: &str) -> Result<State, String> {
        let mut lines = text.lines().enumerate().map(|(i, l)| (i + 1, l));
        let mut next = |key: &str| -> Result<(usize, String), String> {
            match lines.next() {
                Some((n, l)) => match l.strip_prefix(key).and_then(|r| r.strip_prefix(' ')) {
                    Some(v) => Ok((n, v.to_string())),
                    None => Err(format!("{n}: expected '{key} ...', found '{}'", clip(l))),
                },
                None => Err(format!("truncated: no '{key}' line")),
            }
        };
        let (n, v) = next("picsim-state")
            .map_err(|_| "1: not a picsim state file (no 'picsim-state' header)".to_string())?;
        match v.parse::<u32>() {
            Ok(1 | VERSION) => {}
            Ok(other) => {
                return Err(format!(
                    "{n}: state file version {other}; this picsim reads versions 1 and {VERSION}"
                ))
            }
            Err(_) => return Err(format!("{n}: bad version '{}'", clip(&v))),
        }
        let num = |(n, v): (usize, String), what: &str, hex: bool| -> Result<u64, String> {
            let r = if hex {
                u64::from_str_radix(&v, 16)
            } else {
                v.parse()
            };
            r.map_err(|_| format!("{n}: bad {what} '{}'", clip(&v)))
        };
        let firmware = num(next("firmware")?, "firmware fingerprint", true)?;
        let (n, c) = next("clock")?;
        let clock_hz = u32::try_from(num((n, c.clone()), "clock", false)?)
            .map_err(|_| format!("{n}: bad clock '{}'", clip(&c)))?;
        let part = next("part")?.1;
        let board = next("board")?.1;
        let cycle = num(next("cycle")?, "cycle", false)?;
        let mut edits = Vec::new();
        let mut machine = Vec::new();
        let mut dump = Vec::new();
        let mut ended = false;
        for (n, l) in text.lines().enumerate().map(|(i, l)| (i + 1, l)).skip(6) {
            if ended {
                return Err(format!("{n}: text after 'end'"));
            }
            if l == "end" {
                ended = true;
            } else if let Some(e) = l.strip_prefix("edit ") {
                if !dump.is_empty() || !machine.is_empty() {
                    return Err(format!("{n}: an edit after the machine or dump records"));
                }
                edits.push(parse_edit(e).ok_or_else(|| format!("{n}: bad edit '{}'", clip(l)))?);
            } else if let Some(m) = l.strip_prefix("machine ") {
                if !dump.is_empty() {
                    return Err(format!("{n}: a machine record after the dump"));
                }
                machine.push(m.to_string());
            } else if l.starts_with("V ") || l.starts_with("D ") {
                dump.push(l.to_string());
            } else {
                return Err(format!("{n}: unexpected line '{}'", clip(l)));
            }
        }
        if !ended {
            return Err("truncated: no 'end' line".into());
        }
        if dump.is_empty() {
            return Err("no dump records (V/D lines)".into());
        }
        if edits.windows(2).any(|w| w[0].0 > w[1].0) || edits.last().is_some_and(|e| e.0 > cycle) {
            return Err("the edits' cycles are not in order up to the state's cycle".into());
        }
        Ok(State {
            firmware,
            clock_hz,
            part,
            board,
            cycle,
            edits,
            machine,
            dump,
        })
    }

    /// Check the file was written for this firmware, clock, part and
    /// board; `Err` is the message.
    pub fn check(
        &self,
        firmware: u64,
        clock_hz: u32,
        part: &str,
        board: &str,
    ) -> Result<(), String> {
        if self.firmware != firmware {
            return Err(format!(
                "saved with another firmware (fingerprint {:016x}, this one is {firmware:016x})",
                self.firmware
            ));
        }
        if self.clock_hz != clock_hz {
            return Err(format!(
                "saved at {} Hz, this run is at {clock_hz} Hz",
                self.clock_hz
            ));
        }
        if !self.part.eq_ignore_ascii_case(part) {
            return Err(format!(
                "saved on the {}, this run is on the {part}",
                self.part
            ));
        }
        if self.board != board {
            return Err(format!(
                "saved on board '{}', this run is on '{board}'",
                self.board
            ));
        }
        Ok(())
    }

    /// Compare the re-executed chip with the saved dump.
    pub fn verify(&self, mcu: &Mcu) -> Result<(), String> {
        if mcu.cycle() != self.cycle {
            return Err(format!(
                "re-executing does not reach cycle {} (stopped at {})",
                self.cycle,
                mcu.cycle()
            ));
        }
        let now = dump_lines(mcu);
        if let Some((a, b)) = self.dump.iter().zip(&now).find(|(a, b)| a != b) {
            return Err(format!(
                "re-executing does not reproduce the saved state: '{a}' saved, '{b}' now"
            ));
        }
        if now.len() != self.dump.len() {
            return Err(
                "re-executing does not reproduce the saved state (dump lengths differ)".into(),
            );
        }
        Ok(())
    }

    /// Compare the re-executed board's lines ([`board_lines`]) with the
    /// saved ones (a version 1 file has none: nothing to compare).
    pub fn verify_board(&self, now: &[String]) -> Result<(), String> {
        if self.machine.is_empty() {
            return Ok(());
        }
        if let Some((a, b)) = self.machine.iter().zip(now).find(|(a, b)| a != b) {
            return Err(format!(
                "re-executing does not reproduce the saved board: '{a}' saved, '{b}' now"
            ));
        }
        if now.len() != self.machine.len() {
            return Err(format!(
                "re-executing does not reproduce the saved board: {} lines saved, {} now",
                self.machine.len(),
                now.len()
            ));
        }
        Ok(())
    }

    /// Re-execute the bare chip `mcu` (at power-on) to the state.
    pub fn replay_bare(&self, mcu: &mut Mcu) -> Result<(), String> {
        for (c, e) in &self.edits {
            run_to(mcu, *c);
            e.apply(mcu);
        }
        run_to(mcu, self.cycle);
        self.verify(mcu)
    }
}

/// Read and check the state file `path` for this firmware, clock, part
/// and board: one line naming the file on any failure.
pub fn load(
    path: &std::path::Path,
    image: &Image,
    clock_hz: u32,
    part: Part,
    board: &str,
) -> Result<State, CliError> {
    let name = path.display();
    let text = input::read_text(path, "state", input::MAX_FILE, |e| {
        CliError::Input(format!("{name}: cannot read: {e}"))
    })?;
    let st = State::parse(&text).map_err(|e| {
        // `LINE: message` follows the name as `FILE:LINE: message`.
        let sep = if e.starts_with(|c: char| c.is_ascii_digit()) {
            ":"
        } else {
            ": "
        };
        CliError::Input(format!("{name}{sep}{e}"))
    })?;
    st.check(image.fingerprint(), clock_hz, part.name(), board)
        .map_err(|e| CliError::Input(format!("{name}: {e}")))?;
    Ok(st)
}

/// Write the chip's present state to `spec` (whole or not at all).
pub fn save(
    spec: &str,
    image: &Image,
    mcu: &Mcu,
    clock_hz: u32,
    board: &str,
    edits: Vec<(u64, Edit)>,
    machine: Vec<String>,
) -> Result<(), CliError> {
    let st = State {
        firmware: image.fingerprint(),
        clock_hz,
        part: mcu.part().name().to_string(),
        board: board.to_string(),
        cycle: mcu.cycle(),
        edits,
        machine,
        dump: dump_lines(mcu),
    };
    let mut sink = Sink::open(spec).map_err(|e| CliError::write(spec, e))?;
    std::io::Write::write_all(&mut sink, st.to_text().as_bytes())
        .map_err(|e| CliError::write(spec, e))?;
    sink.commit().map_err(|e| CliError::write(spec, e))
}

/// Run the bare chip to the first instruction boundary at or after `c`.
fn run_to(mcu: &mut Mcu, c: u64) {
    while mcu.cycle() < c {
        match mcu.run_until(c) {
            picsim_emulator::StopReason::CycleLimit | picsim_emulator::StopReason::PinChange => {}
            _ => break,
        }
    }
}

fn parse_edit(e: &str) -> Option<(u64, Edit)> {
    let f: Vec<&str> = e.split(' ').collect();
    let c: u64 = f.first()?.parse().ok()?;
    let hex = |s: &str| u32::from_str_radix(s.strip_prefix("0x")?, 16).ok();
    let edit = match f.get(1..)? {
        ["var", a, v] => Edit::Var(
            u16::try_from(hex(a)?).ok().filter(|&a| a < 0x200)?,
            u8::try_from(hex(v)?).ok()?,
        ),
        ["w", v] => Edit::W(u8::try_from(hex(v)?).ok()?),
        ["pc", v] => Edit::Pc(u16::try_from(hex(v)?).ok().filter(|&a| a < 0x2000)?),
        ["pin", p, l] => Edit::Pin(
            Pin::parse(p)?,
            match *l {
                "0" => Some(false),
                "1" => Some(true),
                "z" => None,
                _ => return None,
            },
        ),
        _ => return None,
    };
    Some((c, edit))
}

/// A line as quoted in a message: at most 40 characters.
fn clip(s: &str) -> String {
    if s.chars().count() > 40 {
        format!("{}...", s.chars().take(40).collect::<String>())
    } else {
        s.to_string()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample() -> State {
        State {
            firmware: 0x0123_4567_89ab_cdef,
            clock_hz: 20_000_000,
            part: "PIC16F877A".into(),
            board: "bare".into(),
            cycle: 1000,
            edits: vec![
                (10, Edit::Var(0x20, 5)),
                (20, Edit::W(0xA0)),
                (30, Edit::Pc(0x123)),
                (40, Edit::Pin(Pin::parse("RB0").unwrap(), None)),
            ],
            machine: vec!["term (uart): uart 3 bytes received, 0 sent, 0 framing errors".into()],
            dump: vec!["V cycle 3e8".into(), "D 000 --".into()],
        }
    }

    #[test]
    fn text_round_trip() {
        let s = sample();
        assert_eq!(State::parse(&s.to_text()).unwrap(), s);
        // Version 1: no machine records.
        let v1 = State {
            machine: Vec::new(),
            ..sample()
        };
        let text = v1.to_text().replace("picsim-state 2", "picsim-state 1");
        assert_eq!(State::parse(&text).unwrap(), v1);
    }

    #[test]
    fn corrupt_files_give_one_line() {
        let good = sample().to_text();
        let cases = [
            ("", "1: not a picsim state file"),
            ("hello\n", "1: not a picsim state file"),
            (
                &good.replace("picsim-state 2", "picsim-state 3"),
                "1: state file version 3",
            ),
            (
                &good.replace("V cycle 3e8\n", "V cycle 3e8\nmachine x\n"),
                "a machine record after the dump",
            ),
            (&good.replace("cycle 1000", "cycle x"), "6: bad cycle 'x'"),
            (
                &good.replace("edit 20 w 0xA0", "edit 20 w 0x1A0"),
                "8: bad edit",
            ),
            (&good.replace("end\n", ""), "truncated: no 'end'"),
            (
                &good.lines().take(8).collect::<Vec<_>>().join("\n"),
                "truncated: no 'end'",
            ),
            (&format!("{good}more\n"), "text after 'end'"),
            (&good.replace("edit 40", "edit 4000"), "not in order"),
        ];
        for (text, want) in cases {
            let e = State::parse(text).unwrap_err();
            assert!(e.contains(want) && !e.contains('\n'), "{want}: {e}");
        }
    }
}
