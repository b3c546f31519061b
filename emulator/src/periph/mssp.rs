//! The master synchronous serial port (DS39582 §9): SPI master and slave,
//! I²C master (the I²C slave is `mssp_i2c_slave.rs`); SSPBUF, SSPCON, SSPCON2, SSPSTAT, SSPADD; RC3 SCK/SCL, RC4
//! SDI/SDA, RC5 SDO, RA5 SS.
//!
//! Times are kept in Tosc (4 per instruction cycle); pin edges and flags
//! are stamped with the instruction cycle that contains them (edges of one
//! cycle in their order). The module is lazy: idle, it schedules nothing;
//! a transfer costs one event per clock edge (SPI) or per BRG time-out
//! (I²C), never one per instruction.
//!
//! | behaviour | fidelity |
//! |---|---|
//! | SPI master clock (SSPM 0000/0001/0010): SCK period 4, 16, 64 Tosc (§9.3.2) | exact |
//! | SPI master clock SSPM 0011: SCK toggles at each TMR2 match (TMR2 output/2, before the postscaler, Fig. 7-1) | exact while Timer2 keeps its setting; each next edge is the next match computed at the previous one (a Timer2 stopped mid-transfer stalls the transfer until the next SSPCON/SSPBUF write) |
//! | SPI master start: the clock starts at Q1 of the cycle after the SSPBUF write (position 0); position p at p half-periods; CKE = 0: idle→active edges at even positions output the next bit (bit 7 at position 0); CKE = 1: bit 7 on SDO at the write, active→idle edges at even positions ≥ 2 output the next bit; SMP = 0 samples SDI at odd positions (middle of the bit), SMP = 1 at even positions ≥ 2 (end of the bit); CKP the idle level | the datasheet (Fig. 9-3) gives no cycle for the first edge: picsim's rule, so the byte ends 8 SCK periods after the write's next cycle (SSPIF at write + 1 + 8, 32, 128 cycles) |
//! | SPI master end (position 16): SSPSR → SSPBUF, BF = 1, SSPIF; SDO keeps bit 0 | exact per the rule above |
//! | SSPBUF write while a transfer runs (master: always; slave: once its first clock edge has come): ignored, WCOL = 1 | exact |
//! | SSPBUF read: BF = 0 | exact |
//! | SPI slave (SSPM 0100/0101): SCK from the pin (CKP idle level); CKE = 0 outputs the next bit on idle→active edges and samples SDI on active→idle; CKE = 1 puts bit 7 on SDO at the SSPBUF write, samples on idle→active and outputs on active→idle; the 8th sample completes the byte (SSPIF, BF) at that edge's cycle | exact at instruction-cycle resolution of the board's edges; SMP must be 0 in slave mode and is treated as 0 |
//! | SPI slave overflow: a byte completes while BF = 1: SSPOV = 1, SSPBUF keeps the old byte (the new one is lost), SSPIF set | exact (§9.3.4, SSPOV) |
//! | SS control (SSPM 0100): while RA5 is high the slave ignores SCK and SDO floats even with TRISC5 = 0; RA5 rising resets the bit count (a partial byte is lost) | exact (§9.3.7); RA5 must be a digital input, as the datasheet requires |
//! | SPI in SLEEP: a slave keeps receiving and SSPIF wakes the chip | exact |
//! | SPI master in SLEEP | not modelled: a transfer in progress completes (silicon: the clock stops) |
//! | SDO, SCK (master) outputs: the MSSP supplies the data, TRISC decides the direction (TRISC5 = 0, TRISC3 = 0 needed) | exact |
//! | I²C master (SSPM 1000): TBRG = 2·(SSPADD<6:0> + 1) Tosc (the BRG counts on Q2 and Q4, Fscl = Fosc/(4·(SSPADD + 1))) | exact |
//! | SDA (RC4) and SCL (RC3) open drain: the MSSP drives low or releases, whatever TRISC says; the line level is the wired-AND of the chip and the board (a `pull` gives the high) | exact (logic levels) |
//! | SEN: SDA low one TBRG after the write (S = 1), SEN = 0 and SSPIF one TBRG later, SCL left high; SDA or SCL low at the write or SCL low before SDA falls: bus collision | exact (§9.4.8) |
//! | RSEN: SDA released at the write, SCL released one TBRG later, SDA low one TBRG after SCL is high (S = 1), RSEN = 0 and SSPIF one TBRG later; SDA low when SCL has risen: bus collision | exact (§9.4.9) |
//! | SSPBUF write (transmit): SCL low at the write, each bit: SDA at SCL low, SCL released one TBRG later, high one TBRG; BF = 0 at the 8th falling edge; 9th clock: SDA released, ACKSTAT from SDA at the 9th falling edge, SSPIF then; SCL held low; R/W = 1 during the transmission | exact (§9.4.10); a '1' bit sampled low while SCL is high is a bus collision |
//! | RCEN: 8 clocks, SDA sampled at each falling edge, SSPBUF, BF, SSPIF and RCEN = 0 at the 8th falling edge; SSPOV when BF was still set | exact (§9.4.11) |
//! | ACKEN: ACKDT on SDA at the write, SCL released one TBRG later, high one TBRG, then SCL low, ACKEN = 0, SSPIF, SDA released | exact (§9.4.12) |
//! | PEN: SDA low at the write, SCL released one TBRG later, SDA released one TBRG after SCL is high (P = 1, S = 0), PEN = 0 and SSPIF one TBRG later; SDA still low then: bus collision | exact (§9.4.13) |
//! | clock stretching by a slave: after the master releases SCL, the high time counts from the cycle SCL is seen high | exact at instruction-cycle resolution |
//! | bus collision: BCLIF, the sequence bits cleared, both lines released, the master idle | exact for the checks listed; arbitration loss during an address is the '1'-sampled-low rule |
//! | a sequence bit (SEN, RSEN, PEN, RCEN, ACKEN) or an SSPBUF write while a sequence runs | WCOL = 1, not started (§9.4.7.1) |
//! | I²C slave (SSPM 0110/0111/1110/1111): addresses, ACK, BF/SSPOV, clock stretching, GCEN | `mssp_i2c_slave.rs`, see its table |
//! | firmware-controlled master (1011), start/stop detection of other masters in master mode (multi-master idle detection) | not modelled: the module does nothing in 1011; the master's S/P come from its own sequences only |

use crate::mcu::{Mcu, ResetKind};
use crate::periph::{Event, Owner, Path, Peripheral};
use crate::pins::{Pin, Port};
use crate::sfr::addr;

#[path = "mssp_i2c_slave.rs"]
mod i2c_slave;

const SCK: Pin = Pin {
    port: Port::C,
    bit: 3,
};
const SDI: Pin = Pin {
    port: Port::C,
    bit: 4,
};
const SDO: Pin = Pin {
    port: Port::C,
    bit: 5,
};
/// The I²C lines (the same pins as SCK and SDI).
const SCL: Pin = SCK;
const SDA: Pin = SDI;

/// SSPCON bits.
const WCOL: u8 = 0x80;
const SSPOV: u8 = 0x40;
const SSPEN: u8 = 0x20;
const CKP: u8 = 0x10;
/// SSPSTAT bits.
const SMP: u8 = 0x80;
const CKE: u8 = 0x40;
const STAT_P: u8 = 0x10;
const STAT_S: u8 = 0x08;
const STAT_RW: u8 = 0x04;
const BF: u8 = 0x01;
/// SSPCON2 bits.
const SEN: u8 = 0x01;
const RSEN: u8 = 0x02;
const PEN: u8 = 0x04;
const RCEN: u8 = 0x08;
const ACKEN: u8 = 0x10;
const ACKDT: u8 = 0x20;
const ACKSTAT: u8 = 0x40;
const SEQ_BITS: u8 = SEN | RSEN | PEN | RCEN | ACKEN;
/// PIR1.SSPIF, PIR2.BCLIF.
const SSPIF: u8 = 0x08;
const BCLIF: u8 = 0x08;

/// What the module is doing.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum Seq {
    /// Nothing scheduled.
    #[default]
    Idle,
    /// An SPI master transfer.
    Spi,
    /// I²C master sequences.
    Start,
    Restart,
    Stop,
    Tx,
    Rx,
    Ack,
}

/// The module's mode, from SSPEN and SSPM.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Mode {
    Off,
    SpiMaster,
    SpiSlave {
        ss: bool,
    },
    I2cMaster,
    /// I²C slave (`mssp_i2c_slave.rs`): 10-bit addresses, Start/Stop
    /// interrupts.
    I2cSlave {
        ten: bool,
        sp_irq: bool,
    },
    /// A mode picsim does not model (firmware-controlled master).
    Other,
}

/// MSSP state beyond its registers.
#[derive(Clone, Debug, Default)]
pub(crate) struct Mssp {
    /// The shift register.
    sr: u8,
    /// The sequence in progress and its next step.
    pub(crate) seq: Seq,
    step: u32,
    /// Tosc time of the next step (`u64::MAX`: waiting for SCL high).
    next_t: u64,
    /// SPI slave: bits sampled of the current byte, and whether its first
    /// clock edge has come.
    bits: u32,
    shifting: bool,
    /// SPI slave: the last SCK and SS levels seen.
    sck: bool,
    ss_high: bool,
    /// The level the module puts on SDO.
    sdo: bool,
    /// The I²C slave (`mssp_i2c_slave.rs`).
    slave: i2c_slave::I2cSlave,
}

impl Mcu {
    fn mssp_mode(&self) -> Mode {
        let con = self.regs[addr::SSPCON as usize];
        if con & SSPEN == 0 {
            return Mode::Off;
        }
        match con & 0x0F {
            0..=3 => Mode::SpiMaster,
            4 => Mode::SpiSlave { ss: true },
            5 => Mode::SpiSlave { ss: false },
            8 => Mode::I2cMaster,
            m @ (6 | 7 | 14 | 15) => Mode::I2cSlave {
                ten: m & 1 != 0,
                sp_irq: m & 8 != 0,
            },
            _ => Mode::Other,
        }
    }

    fn ssp_bit(&self, a: u16, m: u8) -> bool {
        self.regs[a as usize] & m != 0
    }

    fn set_ssp_bits(&mut self, a: u16, m: u8, on: bool) {
        let r = &mut self.regs[a as usize];
        if on {
            *r |= m;
        } else {
            *r &= !m;
        }
    }

    /// Schedule the next step at Tosc time `t`.
    fn mssp_at(&mut self, t: u64) {
        self.p.mssp.next_t = t;
        self.schedule(Event::Mssp, t / 4);
    }

    fn mssp_idle(&mut self) {
        self.p.mssp.seq = Seq::Idle;
        self.p.mssp.step = 0;
        self.cancel(Event::Mssp);
    }

    /// Release every pin the module holds.
    fn mssp_release_pins(&mut self, at: u64) {
        self.set_periph_data_at(SCK, None, at);
        self.set_periph_data_at(SDO, None, at);
        self.set_periph_float_at(SDO, false, at);
        self.set_periph_pin_at(SCL, None, at);
        self.set_periph_pin_at(SDA, None, at);
    }

    /// SSPCON written (new value already stored; `old` the previous one).
    pub(crate) fn sspcon_write(&mut self, old: u8) {
        let now = self.cycle;
        let new = self.regs[addr::SSPCON as usize];
        let mode_changed = (old ^ new) & (SSPEN | 0x0F) != 0;
        if mode_changed {
            self.mssp_idle();
            self.p.mssp.bits = 0;
            self.p.mssp.shifting = false;
            self.mssp_release_pins(now);
        }
        match self.mssp_mode() {
            Mode::SpiMaster => {
                if self.p.mssp.seq == Seq::Idle {
                    let idle = new & CKP != 0;
                    self.set_periph_data_at(SCK, Some(idle), now);
                }
                if mode_changed {
                    self.set_periph_data_at(SDO, Some(self.p.mssp.sdo), now);
                }
            }
            Mode::SpiSlave { .. } => {
                if mode_changed {
                    self.p.mssp.sck = self.pin_level(SCK);
                    self.p.mssp.ss_high = self.pin_level(crate::pins::Pin {
                        port: Port::A,
                        bit: 5,
                    });
                    self.set_periph_data_at(SDO, Some(self.p.mssp.sdo), now);
                    self.mssp_ss_float(now);
                }
            }
            Mode::I2cMaster => {
                if mode_changed {
                    // Both lines released (open drain).
                    self.set_periph_pin_at(SCL, None, now);
                    self.set_periph_pin_at(SDA, None, now);
                }
            }
            Mode::I2cSlave { .. } => {
                if mode_changed {
                    self.i2c_slave_enter(now);
                }
                // CKP holds or releases SCL.
                self.i2c_slave_hold(now);
            }
            Mode::Off | Mode::Other => {}
        }
    }

    /// SDO floats while SS control is on and RA5 is high.
    fn mssp_ss_float(&mut self, at: u64) {
        let float = matches!(self.mssp_mode(), Mode::SpiSlave { ss: true }) && self.p.mssp.ss_high;
        self.set_periph_float_at(SDO, float, at);
    }

    fn mssp_set_sdo(&mut self, level: bool, at: u64) {
        self.p.mssp.sdo = level;
        self.set_periph_data_at(SDO, Some(level), at);
    }

    /// An instruction reads SSPBUF: BF is cleared.
    pub(crate) fn sspbuf_read(&mut self) -> u8 {
        let v = self.regs[addr::SSPBUF as usize];
        if self.mssp_mode() != Mode::Off {
            self.set_ssp_bits(addr::SSPSTAT, BF, false);
        }
        v
    }

    /// An instruction writes SSPBUF.
    pub(crate) fn sspbuf_write(&mut self, v: u8) {
        let now = self.cycle;
        match self.mssp_mode() {
            Mode::SpiMaster => {
                if self.p.mssp.seq != Seq::Idle {
                    self.set_ssp_bits(addr::SSPCON, WCOL, true);
                    return;
                }
                self.regs[addr::SSPBUF as usize] = v;
                self.p.mssp.sr = v;
                self.p.mssp.seq = Seq::Spi;
                self.p.mssp.step = 0;
                if self.ssp_bit(addr::SSPSTAT, CKE) {
                    self.mssp_set_sdo(v & 0x80 != 0, now);
                }
                self.spi_schedule_position(4 * (now + 1));
            }
            Mode::SpiSlave { .. } => {
                if self.p.mssp.shifting {
                    self.set_ssp_bits(addr::SSPCON, WCOL, true);
                    return;
                }
                self.regs[addr::SSPBUF as usize] = v;
                self.p.mssp.sr = v;
                if self.ssp_bit(addr::SSPSTAT, CKE) {
                    self.mssp_set_sdo(v & 0x80 != 0, now);
                }
            }
            Mode::I2cMaster => {
                if self.p.mssp.seq != Seq::Idle {
                    self.set_ssp_bits(addr::SSPCON, WCOL, true);
                    return;
                }
                self.regs[addr::SSPBUF as usize] = v;
                self.p.mssp.sr = v;
                self.set_ssp_bits(addr::SSPSTAT, BF | STAT_RW, true);
                self.i2c_begin(Seq::Tx, now);
            }
            Mode::I2cSlave { .. } => self.i2c_slave_sspbuf_write(v, now),
            Mode::Off | Mode::Other => self.regs[addr::SSPBUF as usize] = v,
        }
    }

    // ---- SPI master ----

    /// Half a SCK period in Tosc (SSPM 0000..0010), `None` for TMR2.
    fn spi_half_tosc(&self) -> Option<u64> {
        match self.regs[addr::SSPCON as usize] & 0x0F {
            0 => Some(2),
            1 => Some(8),
            2 => Some(32),
            _ => None,
        }
    }

    /// Schedule the next position of the master transfer; `t` is the Tosc
    /// time it falls at for the Fosc-derived clocks (the transfer's start
    /// for position 0).
    fn spi_schedule_position(&mut self, t: u64) {
        match self.spi_half_tosc() {
            Some(_) => self.mssp_at(t),
            None => match self.tmr2_match_at_or_after(t.div_ceil(4)) {
                Some(c) => self.mssp_at(4 * c),
                None => self.cancel(Event::Mssp), // no clock: stalled
            },
        }
    }

    fn spi_sample(&mut self) {
        let bit = self.pin_level(SDI);
        self.p.mssp.sr = (self.p.mssp.sr << 1) | u8::from(bit);
    }

    /// The master transfer's positions due by cycle `at`.
    fn spi_master_event(&mut self, at: u64) {
        loop {
            let t = self.p.mssp.next_t;
            let p = self.p.mssp.step;
            let cke = self.ssp_bit(addr::SSPSTAT, CKE);
            let smp = self.ssp_bit(addr::SSPSTAT, SMP);
            let idle = self.ssp_bit(addr::SSPCON, CKP);
            let even = p.is_multiple_of(2);
            // Sample before the edge changes anything.
            if (smp && even && p >= 2) || (!smp && !even) {
                self.spi_sample();
            }
            // SCK: CKE=0: active at even positions, idle at odd ones;
            // CKE=1: active at odd, idle at even (position 0: already idle).
            let active = p < 16 && if cke { !even } else { even };
            self.set_periph_data_at(SCK, Some(if active { !idle } else { idle }), at);
            if p == 16 {
                self.spi_complete(at, true);
                return;
            }
            // SDO takes the next bit (the shift register's MSB: every
            // earlier sample has shifted it) at even positions, except
            // CKE=1's position 0 (bit 7 went out at the write).
            if even && !(cke && p == 0) {
                let bit = self.p.mssp.sr & 0x80 != 0;
                self.mssp_set_sdo(bit, at);
            }
            self.p.mssp.step = p + 1;
            let next = match self.spi_half_tosc() {
                Some(h) => t + h,
                None => 4 * (at + 1),
            };
            self.spi_schedule_position(next);
            if self.deadlines[Event::Mssp as usize] > at {
                return;
            }
            self.cancel(Event::Mssp);
        }
    }

    /// A byte is complete at cycle `at` (SSPSR → SSPBUF unless a slave
    /// overflows).
    fn spi_complete(&mut self, at: u64, master: bool) {
        if !master && self.ssp_bit(addr::SSPSTAT, BF) {
            self.set_ssp_bits(addr::SSPCON, SSPOV, true);
        } else {
            self.regs[addr::SSPBUF as usize] = self.p.mssp.sr;
            self.set_ssp_bits(addr::SSPSTAT, BF, true);
        }
        if master {
            self.mssp_idle();
        }
        self.raise_flag(addr::PIR1, SSPIF, at);
    }

    // ---- SPI slave: pin changes ----

    /// RC3 changed to `level`, seen at cycle `at`.
    pub(crate) fn mssp_sck_pin(&mut self, level: bool, at: u64) {
        match self.mssp_mode() {
            Mode::SpiSlave { ss } => {
                let was = self.p.mssp.sck;
                self.p.mssp.sck = level;
                if was == level || (ss && self.p.mssp.ss_high) {
                    return;
                }
                let idle = self.ssp_bit(addr::SSPCON, CKP);
                let to_active = level != idle;
                let cke = self.ssp_bit(addr::SSPSTAT, CKE);
                // CKE=0: output on idle→active, sample on active→idle;
                // CKE=1: sample on idle→active, output on active→idle.
                if to_active != cke {
                    let bit = self.p.mssp.sr & 0x80 != 0;
                    if cke && self.p.mssp.bits == 0 {
                        return; // the clock's return after a complete byte
                    }
                    self.p.mssp.shifting = true;
                    self.mssp_set_sdo(bit, at);
                } else {
                    self.p.mssp.shifting = true;
                    self.spi_sample();
                    self.p.mssp.bits += 1;
                    if self.p.mssp.bits == 8 {
                        self.p.mssp.bits = 0;
                        self.p.mssp.shifting = false;
                        self.spi_complete(at, false);
                    }
                }
            }
            Mode::I2cMaster if level && self.p.mssp.next_t == u64::MAX => {
                // The clock stretched by a slave is released: the high
                // time counts from here.
                self.p.mssp.next_t = 4 * at;
                self.i2c_scl_high();
            }
            Mode::I2cSlave { .. } => self.i2c_slave_scl(level, at),
            _ => {}
        }
    }

    /// RC4 changed to `level`, seen at cycle `at` (SDA of an I²C slave).
    pub(crate) fn mssp_sda_pin(&mut self, level: bool, at: u64) {
        if let Mode::I2cSlave { .. } = self.mssp_mode() {
            self.i2c_slave_sda(level, at);
        }
    }

    /// RA5 changed to `level`, seen at cycle `at`.
    pub(crate) fn mssp_ss_pin(&mut self, level: bool, at: u64) {
        if let Mode::SpiSlave { ss: true } = self.mssp_mode() {
            if self.p.mssp.ss_high == level {
                return;
            }
            self.p.mssp.ss_high = level;
            if level {
                // §9.3.7: the SPI resets; a partial byte is lost.
                self.p.mssp.bits = 0;
                self.p.mssp.shifting = false;
            } else if self.ssp_bit(addr::SSPSTAT, CKE) {
                let bit = self.p.mssp.sr & 0x80 != 0;
                self.mssp_set_sdo(bit, at);
            }
            self.mssp_ss_float(at);
        }
    }

    /// The slave can wake the chip from SLEEP (its clock is the board's).
    pub(crate) fn mssp_wake_possible(&self) -> bool {
        matches!(
            self.mssp_mode(),
            Mode::SpiSlave { .. } | Mode::I2cSlave { .. }
        )
    }

    // ---- I²C master ----

    /// TBRG in Tosc.
    fn tbrg(&self) -> u64 {
        2 * ((self.regs[addr::SSPADD as usize] & 0x7F) as u64 + 1)
    }

    /// SSPCON2 written (value already stored; `old` the previous one).
    pub(crate) fn sspcon2_write(&mut self, old: u8) {
        let now = self.cycle;
        let new = self.regs[addr::SSPCON2 as usize];
        let started = new & !old & SEQ_BITS;
        if self.mssp_mode() != Mode::I2cMaster || started == 0 {
            return;
        }
        if self.p.mssp.seq != Seq::Idle {
            // Not queued: the write collides.
            self.regs[addr::SSPCON2 as usize] = (new & !started) | (old & started);
            self.set_ssp_bits(addr::SSPCON, WCOL, true);
            return;
        }
        // The lowest-numbered bit wins when several are set at once.
        let seq = if started & SEN != 0 {
            Seq::Start
        } else if started & RSEN != 0 {
            Seq::Restart
        } else if started & PEN != 0 {
            Seq::Stop
        } else if started & RCEN != 0 {
            Seq::Rx
        } else {
            Seq::Ack
        };
        self.i2c_begin(seq, now);
    }

    fn drive(&mut self, pin: Pin, low: bool, at: u64) {
        self.set_periph_pin_at(pin, if low { Some(false) } else { None }, at);
    }

    /// Start sequence `seq` after the write at cycle `now`.
    fn i2c_begin(&mut self, seq: Seq, now: u64) {
        self.p.mssp.seq = seq;
        self.p.mssp.step = 0;
        let t0 = 4 * (now + 1);
        match seq {
            Seq::Start => {
                if !self.pin_level(SDA) || !self.pin_level(SCL) {
                    self.i2c_collision(now);
                    return;
                }
            }
            Seq::Restart | Seq::Rx => self.drive(SDA, false, now),
            Seq::Stop => self.drive(SDA, true, now),
            Seq::Tx => {
                self.drive(SCL, true, now);
                let bit = self.p.mssp.sr & 0x80 != 0;
                self.drive(SDA, !bit, now);
            }
            Seq::Ack => {
                let ackdt = self.ssp_bit(addr::SSPCON2, ACKDT);
                self.drive(SDA, !ackdt, now);
            }
            Seq::Idle | Seq::Spi => {}
        }
        let tb = self.tbrg();
        self.mssp_at(t0 + tb);
    }

    /// Bus collision at cycle `at`.
    fn i2c_collision(&mut self, at: u64) {
        self.regs[addr::SSPCON2 as usize] &= !SEQ_BITS;
        self.set_ssp_bits(addr::SSPSTAT, STAT_RW, false);
        self.mssp_idle();
        self.set_periph_pin_at(SCL, None, at);
        self.set_periph_pin_at(SDA, None, at);
        self.raise_flag(addr::PIR2, BCLIF, at);
    }

    /// A sequence ends at cycle `at`: its bit cleared, SSPIF.
    fn i2c_done(&mut self, bit: u8, at: u64) {
        self.regs[addr::SSPCON2 as usize] &= !bit;
        self.mssp_idle();
        self.raise_flag(addr::PIR1, SSPIF, at);
    }

    /// Release SCL at cycle `at`; when it is high, the high time begins
    /// (else the step waits for the line: clock stretching).
    fn i2c_release_scl(&mut self, at: u64) {
        self.drive(SCL, false, at);
        if self.pin_level(SCL) {
            self.i2c_scl_high();
        } else {
            self.p.mssp.next_t = u64::MAX;
            self.cancel(Event::Mssp);
        }
    }

    /// SCL is high after a release (at Tosc `next_t`): the next step is
    /// one TBRG later.
    fn i2c_scl_high(&mut self) {
        self.p.mssp.step += 1;
        let t = self.p.mssp.next_t;
        let tb = self.tbrg();
        self.mssp_at(t + tb);
    }

    /// The I²C step due at Tosc `next_t` (cycle `at`).
    fn i2c_event(&mut self, at: u64) {
        let t = self.p.mssp.next_t;
        let tb = self.tbrg();
        let step = self.p.mssp.step;
        match self.p.mssp.seq {
            Seq::Start => match step {
                0 => {
                    if !self.pin_level(SCL) || !self.pin_level(SDA) {
                        self.i2c_collision(at);
                        return;
                    }
                    self.drive(SDA, true, at);
                    self.set_ssp_bits(addr::SSPSTAT, STAT_S, true);
                    self.set_ssp_bits(addr::SSPSTAT, STAT_P, false);
                    self.p.mssp.step = 1;
                    self.mssp_at(t + tb);
                }
                _ => self.i2c_done(SEN, at),
            },
            Seq::Restart => match step {
                0 => self.i2c_release_scl(at),
                1 => {
                    if !self.pin_level(SDA) {
                        self.i2c_collision(at);
                        return;
                    }
                    self.drive(SDA, true, at);
                    self.set_ssp_bits(addr::SSPSTAT, STAT_S, true);
                    self.set_ssp_bits(addr::SSPSTAT, STAT_P, false);
                    self.p.mssp.step = 2;
                    self.mssp_at(t + tb);
                }
                _ => self.i2c_done(RSEN, at),
            },
            Seq::Stop => match step {
                0 => self.i2c_release_scl(at),
                1 => {
                    self.drive(SDA, false, at);
                    if !self.pin_level(SDA) {
                        self.i2c_collision(at);
                        return;
                    }
                    self.set_ssp_bits(addr::SSPSTAT, STAT_P, true);
                    self.set_ssp_bits(addr::SSPSTAT, STAT_S, false);
                    self.p.mssp.step = 2;
                    self.mssp_at(t + tb);
                }
                _ => self.i2c_done(PEN, at),
            },
            Seq::Ack => match step {
                0 => self.i2c_release_scl(at),
                _ => {
                    self.drive(SCL, true, at);
                    self.drive(SDA, false, at);
                    self.i2c_done(ACKEN, at);
                }
            },
            Seq::Tx => {
                // Steps: 2i = SCL released (bit i), 2i+1 = SCL falls after
                // bit i; i = 8 is the acknowledge clock.
                let bit = step / 2;
                if step.is_multiple_of(2) {
                    self.i2c_release_scl(at);
                    return;
                }
                let sda = self.pin_level(SDA);
                if bit < 8 {
                    let sent = self.p.mssp.sr & 0x80 != 0;
                    if sent && !sda {
                        self.i2c_collision(at);
                        return;
                    }
                    self.p.mssp.sr <<= 1;
                    self.drive(SCL, true, at);
                    if bit == 7 {
                        self.set_ssp_bits(addr::SSPSTAT, BF, false);
                        self.drive(SDA, false, at);
                    } else {
                        let next = self.p.mssp.sr & 0x80 != 0;
                        self.drive(SDA, !next, at);
                    }
                    self.p.mssp.step = step + 1;
                    self.mssp_at(t + tb);
                } else {
                    self.set_ssp_bits(addr::SSPCON2, ACKSTAT, sda);
                    self.drive(SCL, true, at);
                    self.set_ssp_bits(addr::SSPSTAT, STAT_RW, false);
                    self.mssp_idle();
                    self.raise_flag(addr::PIR1, SSPIF, at);
                }
            }
            Seq::Rx => {
                if step.is_multiple_of(2) {
                    self.i2c_release_scl(at);
                    return;
                }
                self.spi_sample();
                self.drive(SCL, true, at);
                if step / 2 == 7 {
                    if self.ssp_bit(addr::SSPSTAT, BF) {
                        self.set_ssp_bits(addr::SSPCON, SSPOV, true);
                    } else {
                        self.regs[addr::SSPBUF as usize] = self.p.mssp.sr;
                        self.set_ssp_bits(addr::SSPSTAT, BF, true);
                    }
                    self.i2c_done(RCEN, at);
                } else {
                    self.p.mssp.step = step + 1;
                    self.mssp_at(t + tb);
                }
            }
            Seq::Idle | Seq::Spi => {}
        }
    }

    /// The `Event::Mssp` handler.
    pub(crate) fn mssp_event(&mut self, at: u64) {
        match self.p.mssp.seq {
            Seq::Idle => {}
            Seq::Spi => self.spi_master_event(at),
            _ => {
                // Several steps may fall in one cycle (small SSPADD).
                loop {
                    self.i2c_event(at);
                    if self.p.mssp.seq == Seq::Idle || self.deadlines[Event::Mssp as usize] > at {
                        return;
                    }
                    self.cancel(Event::Mssp);
                }
            }
        }
    }

    /// Reset: the module off, pins released.
    pub(crate) fn mssp_reset(&mut self) {
        let now = self.cycle;
        self.p.mssp = Mssp::default();
        self.cancel(Event::Mssp);
        self.mssp_release_pins(now);
    }
}

/// SSPBUF, SSPCON, SSPCON2, SSPADD and SSPSTAT. Link: TMR2/2 clocks the
/// SPI master with SSPM = 0011 (`tmr2_match_at_or_after`).
impl Peripheral for Mssp {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::SSPBUF, Path::Handled),
        (addr::SSPCON, Path::Handled),
        (addr::SSPCON2, Path::Handled),
        (addr::SSPADD, Path::Handled),
        (addr::SSPSTAT, Path::Handled),
    ];
    const LINKS: &'static [Owner] = &[Owner::ports, Owner::timer2];
    fn read(m: &mut Mcu, a: u16) -> u8 {
        match a {
            addr::SSPBUF => m.sspbuf_read(),
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::SSPBUF => m.sspbuf_write(v),
            addr::SSPCON | addr::SSPCON2 => {
                let old = m.regs[a as usize];
                m.store_sfr(a, v);
                if a == addr::SSPCON {
                    m.sspcon_write(old);
                } else {
                    m.sspcon2_write(old);
                }
            }
            addr::SSPADD => {
                m.store_sfr(a, v);
                if let Mode::I2cSlave { .. } = m.mssp_mode() {
                    m.i2c_slave_sspadd_written();
                }
            }
            _ => m.store_sfr(a, v),
        }
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.mssp_reset();
    }
}
