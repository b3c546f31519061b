//! The USART in asynchronous mode (DS39582 §10): TXSTA, RCSTA, SPBRG,
//! TXREG, RCREG; RC6/TX and RC7/RX.
//!
//! | behaviour | fidelity |
//! |---|---|
//! | baud rate: one bit = 16·(SPBRG + 1) Tcy (BRGH = 0) or 4·(SPBRG + 1) Tcy (BRGH = 1), i.e. Fosc/(64(X+1)) and Fosc/(16(X+1)) (§10.1) | exact |
//! | TXEN = 1 sets TXIF (TXREG empty); a TXREG write clears TXIF; TXREG moves to the TSR one Tcy after the write when the TSR is empty (TXIF set again, TRMT = 0) | exact at instruction-cycle resolution |
//! | frame on RC6: start bit at the first shift clock of the free-running BRG at or after the TSR load (Figure 10-2), 8 (or 9 with TX9, TX9D) data bits LSB first, stop bit; the next TXREG byte is loaded at the end of the stop bit; TRMT = 0 from the TSR load, 1 when the TSR is empty at the end of a stop bit | exact at instruction-cycle resolution; the BRG restarts when SPBRG is written or the transmitter is enabled (SPEN and TXEN) |
//! | RC6 is driven by the USART while SPEN = 1 and TXEN = 1 (idle high) whatever TRISC6 says; TXEN = 0 aborts a frame and releases the pin | exact |
//! | every transmitted byte is logged with the cycle of its start bit (`Mcu::usart_tx_log`; bounded, kept across resets: `log.rs`) | picsim API |
//! | reception from the RC7/RX pin (SPEN, CREN, SYNC = 0): a falling edge while idle starts a frame; every bit is decided by a majority of three samples at the 7th, 8th and 9th ticks of a x16 clock started by that edge (§10.1.1; a tick is (SPBRG + 1) Tcy with BRGH = 0, (SPBRG + 1) Tosc with BRGH = 1); a start bit that samples high is a false start (no byte, back to idle) | exact at Tosc resolution of the samples, with pin levels at instruction-cycle resolution; the x16 clock is aligned to the start edge (silicon: to its next tick, up to 1/16 bit later) |
//! | the byte goes to the 2-byte FIFO when its stop bit is decided: RCIF, RX9D and FERR (a stop bit sampled low) travel with it; the flag is visible from the first cycle boundary after the third stop-bit sample; RCREG reads pop the FIFO and show the next byte's RX9D/FERR | exact |
//! | RX9 = 1 with ADDEN = 1: bytes whose 9th bit is 0 are discarded (no RCIF) | exact |
//! | overrun: a byte completing with the FIFO full is lost and sets OERR; no byte is loaded until CREN is cleared (which clears OERR) | exact |
//! | `Mcu::usart_inject`: a built-in line driver that sends bytes as 8N1 (or 9-bit) frames on RC7 at the configured baud rate, back to back, idle high (it first drives the floating line high for one cycle) | picsim API; a board UART drives RC7 itself |
//! | SPEN = 0: the receiver and transmitter are reset, FIFO emptied | exact |
//! | synchronous mode (SYNC = 1): master and slave, SREN/CREN, CK on RC6 and DT on RC7 | `usart_sync.rs`, see its table |
//! | SLEEP (asynchronous) | not modelled: a frame in progress completes (on silicon the BRG stops) |

use std::collections::VecDeque;

use crate::mcu::{Mcu, ResetKind};
use crate::periph::{Event, Owner, Path, Peripheral};
use crate::pins::{Pin, Port};
use crate::sfr::addr;

#[path = "usart_sync.rs"]
mod sync;

/// One byte the USART transmitted.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct UsartTxByte {
    /// Instruction cycle at which the start bit began.
    pub cycle: u64,
    /// The data (bit 8 = TX9D when TX9 was set).
    pub data: u16,
    /// The frame had 9 data bits.
    pub nine_bit: bool,
}

const TX_PIN: Pin = Pin {
    port: Port::C,
    bit: 6,
};
const RX_PIN: Pin = Pin {
    port: Port::C,
    bit: 7,
};
/// RCSTA bits.
const RX9D: u8 = 0x01;
const OERR: u8 = 0x02;
const FERR: u8 = 0x04;
const ADDEN: u8 = 0x08;
/// FIFO entry bits above the 9 data bits.
const ENTRY_FERR: u16 = 0x200;
const TXIF: u8 = 0x10;
const RCIF: u8 = 0x20;

/// A frame being shifted out.
#[derive(Clone, Copy, Debug)]
pub(crate) struct TxFrame {
    start: u64,
    bit: u64,
    /// Level sequence: start, data, (9th), stop.
    bits: u16,
    nbits: u32,
}

/// A frame being received: the start edge at Tosc `t0`, the x16 clock's
/// tick `tick` (Tosc), the next bit to decide (0 = start bit) and the bits
/// decided so far.
#[derive(Clone, Copy, Debug)]
pub(crate) struct RxFrame {
    t0: u64,
    tick: u64,
    next: u32,
    data_bits: u32,
    data: u16,
}

impl RxFrame {
    /// Tosc times of the three samples of bit `i`.
    fn samples(&self, i: u32) -> [u64; 3] {
        let b = self.t0 + 16 * i as u64 * self.tick;
        [b + 7 * self.tick, b + 8 * self.tick, b + 9 * self.tick]
    }
}

/// A frame the line driver is sending: its levels (start, data, stop) and
/// the cycle each bit starts.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LineFrame {
    start: u64,
    bit: u64,
    levels: u16,
    nbits: u32,
}

/// USART state.
#[derive(Clone, Debug, Default)]
pub(crate) struct Usart {
    /// TXREG holds a byte not yet moved to the TSR.
    txreg: Option<u16>,
    tsr: Option<TxFrame>,
    /// The frame being received from RC7.
    rx: Option<RxFrame>,
    /// RC7 level changes since the running frame's start edge (Tosc time,
    /// level), oldest first; the first entry is the level in force.
    rx_history: Vec<(u64, bool)>,
    /// The receive FIFO (at most 2 entries: data, bit 8 = RX9D, bit 9 =
    /// FERR).
    fifo: VecDeque<u16>,
    /// The built-in line driver (`Mcu::usart_inject`): bytes not yet sent
    /// and the frame on the line.
    line_queue: VecDeque<u16>,
    line: Option<LineFrame>,
    /// A tick of the free-running baud rate generator (reset by SPBRG writes
    /// and by enabling the transmitter).
    pub(crate) brg_base: u64,
    /// Synchronous mode (`usart_sync.rs`).
    sync: sync::SyncState,
}

impl Mcu {
    fn usart_bit_cycles(&self) -> u64 {
        let x = self.regs[addr::SPBRG as usize] as u64 + 1;
        if self.regs[addr::TXSTA as usize] & 0x04 != 0 {
            4 * x
        } else {
            16 * x
        }
    }

    /// The x16 sample clock's tick in Tosc (§10.1.1).
    fn usart_tick_tosc(&self) -> u64 {
        let x = self.regs[addr::SPBRG as usize] as u64 + 1;
        if self.regs[addr::TXSTA as usize] & 0x04 != 0 {
            x
        } else {
            4 * x
        }
    }

    fn rx_enabled(&self) -> bool {
        self.regs[addr::RCSTA as usize] & 0x90 == 0x90
            && self.regs[addr::TXSTA as usize] & 0x10 == 0
    }

    fn tx_enabled(&self) -> bool {
        self.regs[addr::RCSTA as usize] & 0x80 != 0
            && self.regs[addr::TXSTA as usize] & 0x30 == 0x20
    }

    fn set_txif(&mut self, on: bool, visible: u64) {
        if on {
            self.raise_flag(addr::PIR1, TXIF, visible);
        } else {
            self.regs[addr::PIR1 as usize] &= !TXIF;
            self.update_irq(visible);
        }
    }

    /// TXSTA or RCSTA was written (values already stored).
    pub(crate) fn usart_config(&mut self, old_txsta: u8, old_rcsta: u8) {
        let now = self.cycle;
        let rcsta = self.regs[addr::RCSTA as usize];
        if rcsta & 0x80 == 0 && old_rcsta & 0x80 != 0 {
            self.p.usart.fifo.clear();
            self.regs[addr::PIR1 as usize] &= !RCIF;
        }
        if !self.rx_enabled() {
            // The receiver is reset: a frame in progress is dropped.
            self.p.usart.rx = None;
            self.cancel(Event::UsartRx);
        }
        if rcsta & 0x10 == 0 {
            self.regs[addr::RCSTA as usize] &= !0x02; // clearing CREN clears OERR
        }
        let was_sync = old_rcsta & 0x80 != 0 && old_txsta & 0x10 != 0;
        if self.usart_sync() {
            if !was_sync {
                // The asynchronous transmitter gives the pins up.
                self.p.usart.tsr = None;
                self.cancel(Event::UsartTx);
            }
            self.sync_config(now);
            return;
        }
        self.sync_config(now);
        let was_enabled = old_rcsta & 0x80 != 0 && old_txsta & 0x30 == 0x20;
        if self.tx_enabled() {
            if !was_enabled {
                self.p.usart.brg_base = now;
            }
            if self.p.usart.tsr.is_none() {
                self.set_periph_pin_at(TX_PIN, Some(true), now);
                if self.p.usart.txreg.is_some() {
                    self.schedule(Event::UsartTx, now + 1);
                } else {
                    self.set_txif(true, now);
                }
            }
        } else {
            // Transmitter reset: frame aborted, pin released.
            self.p.usart.tsr = None;
            self.cancel(Event::UsartTx);
            self.regs[addr::TXSTA as usize] |= 0x02;
            self.set_periph_pin_at(TX_PIN, None, now);
            self.regs[addr::PIR1 as usize] &= !TXIF;
            self.update_irq(now);
        }
    }

    /// An instruction writes TXREG.
    pub(crate) fn txreg_write(&mut self, v: u8) {
        let now = self.cycle;
        let nine = self.regs[addr::TXSTA as usize] & 0x40 != 0;
        let d = v as u16
            | if nine {
                ((self.regs[addr::TXSTA as usize] & 1) as u16) << 8
            } else {
                0
            };
        self.regs[addr::TXREG as usize] = v;
        self.p.usart.txreg = Some(d);
        self.set_txif(false, now + 1);
        if self.usart_sync() {
            self.sync_txreg_written(now);
        } else if self.tx_enabled() && self.p.usart.tsr.is_none() {
            // The TSR takes the byte one Tcy later (UsartTx with no frame).
            self.schedule(Event::UsartTx, now + 1);
        }
    }

    /// Move TXREG to the TSR at cycle `at` and start the frame.
    fn tx_load(&mut self, at: u64) {
        let Some(d) = self.p.usart.txreg.take() else {
            return;
        };
        let nine = self.regs[addr::TXSTA as usize] & 0x40 != 0;
        let ndata = if nine { 9 } else { 8 };
        let data = d & if nine { 0x1FF } else { 0xFF };
        // start (0), data LSB first, stop (1)
        let bits = (data << 1) | (1 << (ndata + 1));
        let bit = self.usart_bit_cycles();
        // The start bit begins at the next shift clock of the BRG (Fig. 10-2).
        let base = self.p.usart.brg_base.min(at);
        let start = base + (at - base).div_ceil(bit) * bit;
        self.p.usart.tsr = Some(TxFrame {
            start,
            bit,
            bits,
            nbits: ndata + 2,
        });
        self.usart_tx.push(UsartTxByte {
            cycle: start,
            data,
            nine_bit: nine,
        });
        self.regs[addr::TXSTA as usize] &= !0x02;
        self.set_txif(true, at);
        if start == at {
            self.set_periph_pin_at(TX_PIN, Some(false), at);
            self.schedule(Event::UsartTx, at + bit);
        } else {
            self.schedule(Event::UsartTx, start);
        }
    }

    /// A bit boundary of the frame in the TSR at cycle `at`.
    pub(crate) fn usart_tx_event(&mut self, at: u64) {
        let Some(f) = self.p.usart.tsr else {
            if self.tx_enabled() {
                self.tx_load(at);
            }
            return;
        };
        if at < f.start + f.bit {
            // The start bit begins.
            self.set_periph_pin_at(TX_PIN, Some(false), at);
            self.schedule(Event::UsartTx, f.start + f.bit);
            return;
        }
        let i = ((at - f.start) / f.bit) as u32;
        if i < f.nbits {
            let level = f.bits >> i & 1 != 0;
            self.set_periph_pin_at(TX_PIN, Some(level), at);
            self.schedule(Event::UsartTx, at + f.bit);
            return;
        }
        // End of the stop bit.
        self.p.usart.tsr = None;
        if self.p.usart.txreg.is_some() && self.tx_enabled() {
            self.tx_load(at);
        } else {
            self.regs[addr::TXSTA as usize] |= 0x02;
        }
    }

    /// RC7 changed to `level` at cycle `at` (the pin path calls this for
    /// every change of the input level).
    pub(crate) fn usart_rx_pin(&mut self, level: bool, at: u64) {
        let t = 4 * at;
        if self.p.usart.rx.is_some() {
            self.p.usart.rx_history.push((t, level));
            return;
        }
        if level || !self.rx_enabled() {
            return;
        }
        // A falling edge while idle: a start bit (§10.2.2).
        let nine = self.regs[addr::RCSTA as usize] & 0x40 != 0;
        let f = RxFrame {
            t0: t,
            tick: self.usart_tick_tosc(),
            next: 0,
            data_bits: if nine { 9 } else { 8 },
            data: 0,
        };
        self.p.usart.rx = Some(f);
        self.p.usart.rx_history.clear();
        self.p.usart.rx_history.push((t, false));
        self.schedule_rx_decision(f);
    }

    /// The decision of the frame's next bit is made at the first cycle
    /// boundary after its third sample (so every pin change up to that
    /// sample is known).
    fn schedule_rx_decision(&mut self, f: RxFrame) {
        let last = f.samples(f.next)[2];
        self.schedule(Event::UsartRx, last / 4 + 1);
    }

    /// The RC7 level at Tosc time `t` from the frame's history.
    fn rx_level_at(&self, t: u64) -> bool {
        let h = &self.p.usart.rx_history;
        h.iter().rev().find(|e| e.0 <= t).map_or(h[0].1, |e| e.1)
    }

    /// Decide the next bit of the frame being received, at cycle `at`.
    pub(crate) fn usart_rx_event(&mut self, at: u64) {
        let Some(mut f) = self.p.usart.rx else {
            return;
        };
        let s = f.samples(f.next);
        let highs = s.iter().filter(|&&t| self.rx_level_at(t)).count();
        let bit = highs >= 2;
        // Forget the history before the last sample (keep the level then).
        let keep = self.p.usart.rx_history.iter().rposition(|e| e.0 <= s[2]);
        if let Some(k) = keep {
            self.p.usart.rx_history.drain(..k);
        }
        let stop = f.data_bits + 1;
        if f.next == 0 && bit {
            // A false start: the line was high again at the sample point.
            self.p.usart.rx = None;
            return;
        }
        if f.next >= 1 && f.next < stop {
            f.data |= u16::from(bit) << (f.next - 1);
        }
        if f.next < stop {
            f.next += 1;
            self.p.usart.rx = Some(f);
            self.schedule_rx_decision(f);
            return;
        }
        self.p.usart.rx = None;
        let ferr = if bit { 0 } else { ENTRY_FERR };
        self.rx_complete(f.data | ferr, f.data_bits == 9, at);
        // A low line after the stop bit starts nothing until it falls again.
    }

    /// A received entry (data, 9th bit, FERR) is complete at cycle `at`.
    fn rx_complete(&mut self, entry: u16, nine: bool, at: u64) {
        let rcsta = self.regs[addr::RCSTA as usize];
        if rcsta & OERR != 0 {
            return; // no transfer until CREN is cleared
        }
        if nine && rcsta & ADDEN != 0 && entry & 0x100 == 0 {
            return; // address detect: a data byte is ignored
        }
        if self.p.usart.fifo.len() >= 2 {
            self.regs[addr::RCSTA as usize] |= OERR;
            return;
        }
        self.p.usart.fifo.push_back(entry);
        if self.p.usart.fifo.len() == 1 {
            self.usart_rx_head();
        }
        self.raise_flag(addr::PIR1, RCIF, at);
    }

    /// The board sends a byte to RC7/RX through picsim's line driver (bit 8
    /// is the 9th data bit, sent when RX9 is set when its frame starts):
    /// frames follow each other back to back at the configured baud rate.
    pub fn usart_inject(&mut self, data: u16) {
        self.p.usart.line_queue.push_back(data & 0x1FF);
        if self.p.usart.line.is_none() {
            let now = self.cycle;
            let start = if self.pin_level(RX_PIN) {
                now
            } else {
                // The line must be idle high before the first start bit.
                self.set_pin_level(RX_PIN, Some(true));
                now + 1
            };
            self.line_next(start);
        }
        self.recompute_next_event();
    }

    /// Start the line driver's next frame at cycle `start` (if any).
    fn line_next(&mut self, start: u64) {
        let Some(d) = self.p.usart.line_queue.pop_front() else {
            return;
        };
        let nine = self.regs[addr::RCSTA as usize] & 0x40 != 0;
        let ndata = if nine { 9 } else { 8 };
        let data = d & if nine { 0x1FF } else { 0xFF };
        self.p.usart.line = Some(LineFrame {
            start,
            bit: self.usart_bit_cycles(),
            levels: (data << 1) | (1 << (ndata + 1)),
            nbits: ndata + 2,
        });
        self.schedule(Event::UsartLine, start);
    }

    /// A bit boundary of the line driver's frame at cycle `at`.
    pub(crate) fn usart_line_event(&mut self, at: u64) {
        let Some(f) = self.p.usart.line else {
            return;
        };
        let i = ((at - f.start) / f.bit) as u32;
        if i < f.nbits {
            let level = f.levels >> i & 1 != 0;
            self.set_pin_level_at(RX_PIN, Some(level), at);
            self.schedule(Event::UsartLine, at + f.bit);
            return;
        }
        self.p.usart.line = None;
        self.line_next(at);
    }

    /// RCREG, RX9D and FERR show the FIFO's head.
    fn usart_rx_head(&mut self) {
        if let Some(&h) = self.p.usart.fifo.front() {
            let r = &mut self.regs[addr::RCSTA as usize];
            *r &= !(RX9D | FERR);
            *r |= ((h >> 8) as u8 & 1) | if h & ENTRY_FERR != 0 { FERR } else { 0 };
            self.regs[addr::RCREG as usize] = h as u8;
        }
    }

    /// An instruction reads RCREG: pop the FIFO.
    pub(crate) fn rcreg_read(&mut self) -> u8 {
        let now = self.cycle;
        let v = self.regs[addr::RCREG as usize];
        if self.p.usart.fifo.pop_front().is_some() {
            self.usart_rx_head();
            if self.p.usart.fifo.is_empty() {
                self.regs[addr::PIR1 as usize] &= !RCIF;
                self.update_irq(now + 1);
            }
        }
        v
    }

    /// Reset: transmitter and receiver idle, FIFO empty, pins released.
    pub(crate) fn usart_reset(&mut self) {
        let now = self.cycle;
        let u = &mut self.p.usart;
        // The line driver (the board's side) survives.
        let (queue, line) = (std::mem::take(&mut u.line_queue), u.line.take());
        self.p.usart = Usart {
            line_queue: queue,
            line,
            ..Usart::default()
        };
        self.set_periph_pin_at(TX_PIN, None, now);
        self.set_periph_pin_at(RX_PIN, None, now); // DT of the synchronous mode
        if let Some(f) = line {
            // The reset cleared every deadline: the next bit boundary.
            let next = f.start + (now.saturating_sub(f.start)).div_ceil(f.bit) * f.bit;
            self.schedule(Event::UsartLine, next);
        }
    }

    /// Every byte the USART has transmitted, oldest first, with the cycle of
    /// its start bit: the first [`crate::log::USART_TX_CAPACITY`] since the
    /// last [`Mcu::clear_usart_tx_log`]; resets keep them.
    pub fn usart_tx_log(&self) -> &[UsartTxByte] {
        self.usart_tx.entries()
    }

    /// Transmitted bytes that did not fit in [`Mcu::usart_tx_log`].
    pub fn usart_tx_dropped(&self) -> u64 {
        self.usart_tx.dropped()
    }

    /// Empty the transmit log.
    pub fn clear_usart_tx_log(&mut self) {
        self.usart_tx.clear();
    }

    /// Bytes injected with [`Mcu::usart_inject`] that the line driver has
    /// not finished sending yet.
    pub fn usart_rx_pending(&self) -> usize {
        self.p.usart.line_queue.len() + self.p.usart.line.is_some() as usize
    }
}

/// TXSTA, RCSTA, SPBRG, TXREG and RCREG.
impl Peripheral for Usart {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::RCSTA, Path::PlainRead),
        (addr::TXREG, Path::Handled),
        (addr::RCREG, Path::Handled),
        (addr::TXSTA, Path::PlainRead),
        (addr::SPBRG, Path::PlainRead),
    ];
    const LINKS: &'static [Owner] = &[Owner::ports];
    fn read(m: &mut Mcu, a: u16) -> u8 {
        match a {
            addr::RCREG => m.rcreg_read(),
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::TXREG => m.txreg_write(v),
            addr::RCREG => {}
            _ => {
                let (tx, rc) = (m.regs[addr::TXSTA as usize], m.regs[addr::RCSTA as usize]);
                m.store_sfr(a, v);
                if a == addr::SPBRG {
                    m.p.usart.brg_base = m.cycle; // the BRG restarts
                } else {
                    m.usart_config(tx, rc);
                }
            }
        }
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.usart_reset();
    }
}

#[cfg(test)]
mod tests {
    use crate::image::Image;
    use crate::mcu::{Mcu, McuOptions, ResetKind};
    use crate::sfr::addr;

    /// The transmit log belongs to the chip, not to the USART's state: an
    /// MCLR or WDT reset keeps it, and when full it keeps the oldest bytes
    /// and counts the rest (`log.rs`).
    #[test]
    fn the_transmit_log_survives_resets_and_counts_what_it_drops() {
        let mut m = Mcu::new(&Image::default(), McuOptions::default());
        m.usart_tx = crate::log::Log::new(2);
        let send = |m: &mut Mcu, b: u8| {
            m.write(addr::SPBRG, 129);
            m.write(addr::TXSTA, 0x24); // TXEN, BRGH
            m.write(addr::RCSTA, 0x80); // SPEN
            m.write(addr::TXREG, b);
            let end = m.cycle() + 12 * 520; // a frame and a bit at 9600 Bd
            m.run_until(end);
        };
        send(&mut m, 0x41);
        m.mclr_reset();
        send(&mut m, 0x42);
        m.reset(ResetKind::Watchdog);
        send(&mut m, 0x43);
        let data: Vec<u16> = m.usart_tx_log().iter().map(|b| b.data).collect();
        assert_eq!(data, [0x41, 0x42]);
        assert_eq!(m.usart_tx_dropped(), 1);
        m.clear_usart_tx_log();
        send(&mut m, 0x44);
        assert_eq!(m.usart_tx_log().len(), 1);
        assert_eq!(m.usart_tx_dropped(), 1);
    }
}
