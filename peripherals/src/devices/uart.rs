//! UART terminal on the chip's USART pins: it receives what the chip
//! sends on TX (RC6) and sends bytes to the chip's RX (RC7) as real 8N1
//! frames on the pin.
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | receiving | the waveform of the `rx` pin decoded by [`crate::uart::UartRx`] (mid-bit sampling at the terminal's own baud rate, framing errors counted); a baud mismatch gives wrong bytes or framing errors as on a real terminal |
//! | sending | each byte is a frame of start bit, 8 data bits LSB first, stop bit; bit `i` of a frame starting at cycle `s` begins at `s + round(i·Fcy/baud)`; frames follow each other back to back; the line idles high from the start of the run |
//! | delivery | a frame's edges are queued in the chip when it is sent, so each lands at its exact cycle and the chip does not stop for them; the chip's edges on `rx` reach the decoder at the latest at the frame's stop-bit sample, in cycle order (the chip does not stop at each) |
//! | text | received bytes are kept whole; lines for the event trace (`uart "…"`, followed by the robot's pose on a maze run) and the summary end at `\n`, `\r` is dropped; framing errors are recorded (`uart-framing-error`) |
//! | not modelled | parity, 9-bit frames, flow control, break |
//!
//! Board keys: `rx` (the pin it listens to, normally RC6), `tx` (the pin it
//! drives, normally RC7), `baud` (default 9600); at least one of `rx`, `tx`.
//! Scenario: `send_uart`, `wait_uart`, `expect_uart`.

use crate::board::BoardError;
use crate::device::{Ctx, Device, DevicePin, PinUse, SetValue};
use crate::devices::Env;
use crate::event::EventKind;
use crate::toml_file::Table;
use crate::uart::{UartOutput, UartRx};
use picsim_emulator::pins::{Pin, PinEdge};
use std::any::Any;

/// A UART terminal.
#[derive(Clone, Debug)]
pub struct Terminal {
    name: String,
    rx: Option<Pin>,
    tx: Option<Pin>,
    baud: f64,
    bit_cycles: f64,
    decoder: UartRx,
    received: Vec<u8>,
    lines: Vec<String>,
    sent: u64,
    /// When the transmit line is free (cycles, fractional: the terminal's
    /// own bit clock runs on, so back-to-back frames do not drift).
    tx_free: f64,
}

impl Terminal {
    /// A terminal at `baud` on a chip with `cps` cycles per second.
    pub fn new(name: &str, rx: Option<Pin>, tx: Option<Pin>, baud: f64, cps: f64) -> Terminal {
        Terminal {
            name: name.to_string(),
            rx,
            tx,
            baud,
            bit_cycles: cps / baud,
            decoder: UartRx::new(baud, cps),
            received: Vec::new(),
            lines: Vec::new(),
            sent: 0,
            tx_free: 0.0,
        }
    }

    /// Every byte received so far.
    pub fn received(&self) -> &[u8] {
        &self.received
    }

    /// The complete lines received so far (without `\r\n`).
    pub fn lines(&self) -> &[String] {
        &self.lines
    }

    /// Framing errors so far.
    pub fn framing_errors(&self) -> u64 {
        self.decoder.framing_errors()
    }

    /// The baud rate.
    pub fn baud(&self) -> f64 {
        self.baud
    }

    /// Cycle at which the last byte sent so far has left the line (the end
    /// of its stop bit, rounded).
    pub fn send_done_at(&self) -> u64 {
        self.tx_free.round() as u64
    }

    /// Queue `bytes` on the transmit pin from `ctx.now()` (after anything
    /// still being sent). Errors when the terminal has no `tx` pin.
    pub fn send(&mut self, ctx: &mut Ctx<'_>, bytes: &[u8]) -> Result<(), String> {
        let now = ctx.now();
        self.send_at(ctx, bytes, now)
    }

    /// [`Terminal::send`] with the first start bit at cycle `at` (≥ now),
    /// or when the line is free if that is later.
    pub fn send_at(&mut self, ctx: &mut Ctx<'_>, bytes: &[u8], at: u64) -> Result<(), String> {
        let Some(pin) = self.tx else {
            return Err(format!("{} has no tx pin to send on", self.name));
        };
        let mut s = self.tx_free.max(at.max(ctx.now()) as f64);
        for &b in bytes {
            // start, 8 data bits, stop: levels of bits 0..10
            let bits: u16 = (u16::from(b) << 1) | 1 << 9;
            let mut prev = true;
            for i in 0..10u32 {
                let level = bits >> i & 1 != 0;
                if level != prev {
                    let t = (s + f64::from(i) * self.bit_cycles).round() as u64;
                    ctx.drive_at(pin, Some(level), t);
                    prev = level;
                }
            }
            s += 10.0 * self.bit_cycles;
            self.sent += 1;
        }
        self.tx_free = s;
        Ok(())
    }
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, env: &Env) -> Result<Box<dyn Device>, BoardError> {
    let rx = t.pin_opt("rx")?;
    let tx = t.pin_opt("tx")?;
    if rx.is_none() && tx.is_none() {
        return Err(t.error_at(t.line, "rx", "a uart needs an rx or a tx pin"));
    }
    if rx.is_some() && rx == tx {
        return Err(t.error("tx", "rx and tx are the same pin"));
    }
    let cps = env.cycles_per_second;
    let baud = t.num("baud", 9600.0, 50.0, cps / 2.0)?;
    Ok(Box::new(Terminal::new(name, rx, tx, baud, cps)))
}

impl Device for Terminal {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "uart"
    }
    fn pins(&self) -> Vec<DevicePin> {
        let mut v = Vec::new();
        if let Some(pin) = self.rx {
            v.push(DevicePin {
                pin,
                role: "rx",
                usage: PinUse::Listen,
            });
        }
        if let Some(pin) = self.tx {
            v.push(DevicePin {
                pin,
                role: "tx",
                usage: PinUse::Drive,
            });
        }
        v
    }
    /// A frame's edges are only decoded: they may come as late as its stop
    /// bit's sample (9.5 bits after the start edge), when the text it
    /// completes is due.
    fn edge_delay(&self) -> Option<u64> {
        Some((9.5 * self.bit_cycles).round() as u64)
    }
    fn start(&mut self, ctx: &mut Ctx<'_>) {
        if let Some(pin) = self.tx {
            ctx.drive(pin, Some(true));
        }
        self.tx_free = ctx.now() as f64;
    }
    fn edges(&mut self, ctx: &mut Ctx<'_>, edges: &[PinEdge]) {
        if let Some(e) = edges.iter().rev().find(|e| Some(e.pin) == self.rx) {
            self.decoder.edge(ctx.now(), e.level);
        }
    }
    fn deadline(&self) -> Option<u64> {
        self.decoder.next_deadline()
    }
    fn fire(&mut self, ctx: &mut Ctx<'_>) {
        match self.decoder.sample() {
            UartOutput::Byte(b) => self.received.push(b),
            UartOutput::Line(text) => {
                self.received.push(b'\n');
                self.lines.push(text.clone());
                ctx.push(EventKind::UartLine { text });
                if let Some(pose) = ctx.world().map(|w| w.pose) {
                    ctx.push(EventKind::Pose { pose });
                }
            }
            UartOutput::FramingError => ctx.push(EventKind::UartFramingError),
            UartOutput::None => {}
        }
    }
    fn set(&mut self, ctx: &mut Ctx<'_>, key: &str, value: &SetValue) -> Result<(), String> {
        match (key, value) {
            ("send", SetValue::Text(s)) => self.send(ctx, s.as_bytes()),
            _ => Err(format!("a uart has no settable key `{key}` (send = TEXT)")),
        }
    }
    fn report(&self) -> Vec<String> {
        let mut v = vec![format!(
            "uart {} bytes received, {} sent, {} framing errors",
            self.received.len(),
            self.sent,
            self.decoder.framing_errors()
        )];
        let text = String::from_utf8_lossy(&self.received);
        for l in text
            .lines()
            .rev()
            .take(5)
            .collect::<Vec<_>>()
            .into_iter()
            .rev()
        {
            v.push(format!("> {}", l.trim_end_matches('\r').escape_debug()));
        }
        v
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
