//! I/O ports A-E (DS39582 §4) and the pin interface to the board.
//!
//! | behaviour | fidelity |
//! |---|---|
//! | TRIS, output latch and pin level as separate things; reads return the pin level | exact |
//! | BSF/BCF on a port: read-modify-write of the pin levels into the latch | exact (falls out of the read path) |
//! | RA4/T0CKI open drain: drives low only | exact |
//! | ADCON1 PCFG analog pins (and the comparators' analog inputs, `comparator.rs`) read 0 as digital inputs; output drivers still work | exact |
//! | PORTB weak pull-ups (RBPU = 0) on input pins | exact (logic level only) |
//! | RB0/INT edge (INTEDG) sets INTF at the cycle of the edge | exact at instruction-cycle resolution |
//! | edges the chip makes itself (a PORTx, TRISx, OPTION or ADCON1 write changing RB0, RB7:RB4 or RC2/RC1): the pin changes at Q4 of the write, INTF/RBIF/CCPxIF are visible from the next cycle, as a software write of the flag would be (Fig. 14-11) | exact; the captured TMR1 value is the one at the writing cycle |
//! | RB7:RB4 change: RBIF while input levels differ from the value latched by the last PORTB read | exact |
//! | floating inputs (nothing drives, no pull-up) | read 0 (silicon: undefined) |
//! | read-modify-write hazard (output bits whose pin level differs from the latch are written back with the pin level) | modelled as on silicon, and reported as a `PortReadModifyWrite` warning |
//! | peripheral pin functions | USART TX (RC6) and the MSSP's I²C lines (RC3, RC4: open drain, low or released) own their pins whatever TRIS says; CCP compare/PWM outputs (RC2, RC1) and the MSSP's SPI SDO (RC5) and master SCK (RC3) replace the latch data but still need TRIS = 0, as on silicon; SDO floats while the SPI slave's SS is high |
//! | peripheral inputs: RC0/T1CKI edges, RC2/CCP1 and RC1/CCP2 capture edges, RC7/RX levels for the USART receiver, RC3/SCK and RA5/SS for the MSSP (SPI slave, I²C clock stretching) | at the cycle of the pin change |
//! | PORTD/PORTE parallel slave port | `psp.rs` (it owns PORTD and TRISE and hands them to this model while PSPMODE is clear) |
//! | drive strength, contention, Schmitt-trigger thresholds, analog levels of outputs | not modelled (outputs are 0 V or VDD) |

use crate::mcu::{intcon, Mcu, ResetKind, Warning};
use crate::periph::{Event, Owner, Path, Peripheral};
use crate::pins::{Pin, PinEdge, Port};
use crate::sfr::addr;

/// Port state that is not an SFR's storage.
#[derive(Clone, Debug, Default)]
pub(crate) struct Ports {
    /// Output latches (what PORTx writes store).
    pub(crate) latch: [u8; 5],
    /// Pins the board drives, and their levels.
    pub(crate) ext_mask: [u8; 5],
    pub(crate) ext_level: [u8; 5],
    /// Analog voltage per pin index (volts).
    pub(crate) volts: Vec<f64>,
    /// Pins a peripheral owns as outputs, and their levels.
    pub(crate) periph_mask: [u8; 5],
    pub(crate) periph_level: [u8; 5],
    /// Pins whose output data comes from a peripheral instead of the latch
    /// while TRIS still decides the direction (CCP compare/PWM outputs).
    pub(crate) data_mask: [u8; 5],
    pub(crate) data_level: [u8; 5],
    /// Pins a peripheral holds floating whatever TRIS says (the MSSP's SDO
    /// while SS is high).
    pub(crate) float_mask: [u8; 5],
    /// Cycle to stamp edges with instead of the current one (a scheduled
    /// peripheral event serviced after a 2-cycle instruction straddled it).
    stamp: Option<u64>,
    /// True while an instruction's SFR write is applied: pin changes it
    /// makes reach the chip's own input logic at the next Q1, one cycle
    /// after the write (`Mcu::write_sfr`).
    pub(crate) own_write: bool,
    /// RC2:RC0 levels at the last update (T1CKI, CCP2, CCP1 inputs), RC3
    /// (the MSSP's SCK/SCL input) and RC7 (the USART's RX input).
    rc: u8,
    /// RA5 level at the last update (the MSSP's SS input).
    ra5: bool,
    /// What the chip drove at the last update (mask, level).
    drove_mask: [u8; 5],
    drove_level: [u8; 5],
    /// RB7:RB4 as latched by the last PORTB read.
    rb_latched: u8,
    /// RB0 level at the last update, for INT edges.
    rb0: bool,
    /// RA4 level at the last update, for T0CKI edges.
    ra4: bool,
    /// The last instruction read of a port: (cycle, port, value), to
    /// recognise the write of a read-modify-write instruction.
    last_read: Option<(u64, usize, u8)>,
    /// Board drives scheduled for later cycles ([`Mcu::schedule_pin_level`]),
    /// keyed by (cycle, order of scheduling).
    pub(crate) queue: std::collections::BTreeMap<(u64, u64), (Pin, Option<bool>)>,
    /// Scheduling counter: same-cycle drives apply in call order.
    queue_seq: u64,
}

fn width_mask(port: usize) -> u8 {
    match port {
        0 => 0x3F,
        4 => 0x07,
        _ => 0xFF,
    }
}

/// Digital-input mask of PORTA and PORTE for an ADCON1 PCFG value (analog
/// pins read 0). AN0-AN3 = RA0-RA3, AN4 = RA5, AN5-AN7 = RE0-RE2.
pub(crate) fn analog_channels(pcfg: u8) -> u8 {
    match pcfg & 0x0F {
        0b0000 | 0b0001 | 0b1000 => 0xFF,
        0b0010 | 0b0011 => 0x1F,
        0b0100 | 0b0101 => 0x0B,
        0b0110 | 0b0111 => 0x00,
        0b1001..=0b1011 => 0x3F,
        0b1100 => 0x1F,
        0b1101 => 0x0F,
        0b1110 => 0x01,
        _ => 0x0D,
    }
}

impl Mcu {
    fn pcfg_digital(&self, port: usize) -> u8 {
        let an = analog_channels(self.regs[addr::ADCON1 as usize]);
        match port {
            0 => {
                let analog_ra = (an & 0x0F) | ((an & 0x10) << 1);
                !analog_ra & !self.p.comparator.analog & 0x3F
            }
            4 => !(an >> 5) & 0x07,
            _ => 0xFF,
        }
    }

    /// (mask, level) of the pins the chip drives on `port`.
    fn driven(&self, port: usize) -> (u8, u8) {
        let tris = self.regs[addr::TRISA as usize + port];
        let pp = &self.p.ports;
        let mut mask = !tris & width_mask(port) & !pp.float_mask[port];
        let mut level =
            (pp.latch[port] & !pp.data_mask[port]) | (pp.data_level[port] & pp.data_mask[port]);
        if port == 0 && level & 0x10 != 0 {
            mask &= !0x10; // RA4 is open drain: a 1 releases the pin
        }
        mask = (mask & !pp.periph_mask[port]) | pp.periph_mask[port];
        level = (level & !pp.periph_mask[port]) | (pp.periph_level[port] & pp.periph_mask[port]);
        (mask, level & mask)
    }

    /// Pin levels of `port` (all pins, before the analog-input masking).
    fn levels(&self, port: usize) -> u8 {
        let (mask, level) = self.driven(port);
        let pp = &self.p.ports;
        let mut input = pp.ext_level[port] & pp.ext_mask[port];
        if port == 1 && self.regs[addr::OPTION_REG as usize] & 0x80 == 0 {
            let tris = self.regs[addr::TRISB as usize];
            input |= tris & !pp.ext_mask[port]; // weak pull-ups on inputs
        }
        (level & mask) | (input & !mask)
    }

    /// What a read of PORTx returns, without side effects.
    pub(crate) fn port_pins(&self, a: u16) -> u8 {
        let port = (a - addr::PORTA) as usize;
        self.levels(port) & self.pcfg_digital(port) & width_mask(port)
    }

    /// An instruction reads PORTx: a PORTB read also latches RB7:RB4 for the
    /// change-interrupt comparison.
    pub(crate) fn port_read(&mut self, a: u16) -> u8 {
        let v = self.port_pins(a);
        self.p.ports.last_read = Some((self.cycle, (a - addr::PORTA) as usize, v));
        if a == addr::PORTB {
            self.p.ports.rb_latched = v & 0xF0;
        }
        v
    }

    /// An instruction writes PORTx: the latch takes the value.
    pub(crate) fn port_write(&mut self, a: u16, v: u8) {
        let port = (a - addr::PORTA) as usize;
        if let Some((cycle, p, read)) = self.p.ports.last_read {
            if cycle == self.cycle && p == port {
                // The write of a read-modify-write instruction: output bits
                // it did not change but whose pin level differed from the
                // latch now take the pin level.
                let outputs = !self.regs[addr::TRISA as usize + port] & width_mask(port);
                let old = self.p.ports.latch[port];
                let flipped = (read ^ old) & outputs & !(read ^ v);
                if flipped != 0 {
                    self.warn(Warning::PortReadModifyWrite {
                        cycle,
                        pc: self.pc.wrapping_sub(1) & 0x1FFF,
                        port: port as u8,
                        pins: flipped,
                    });
                }
            }
        }
        self.p.ports.latch[port] = v & width_mask(port);
        self.port_config_changed();
    }

    /// Re-derive pin levels after any change of latches, TRIS, ADCON1,
    /// OPTION_REG, peripheral pin ownership or external levels; record edges
    /// of watched pins and raise INTF/RBIF/T0CKI edges.
    pub(crate) fn port_config_changed(&mut self) {
        self.analog_inputs_changed();
        if self.p.ports.volts.is_empty() {
            self.p.ports.volts = vec![0.0; 40];
        }
        let now = self.p.ports.stamp.unwrap_or(self.cycle);
        // When the input logic sees the new levels: at once for the board's
        // and the peripherals' edges, at the next Q1 for an instruction's
        // write (its pins change at Q4).
        let seen = now + u64::from(self.p.ports.own_write);
        for (port, &pname) in Port::ALL.iter().enumerate() {
            let (mask, level) = self.driven(port);
            let pp = &self.p.ports;
            let changed = (mask ^ pp.drove_mask[port]) | ((level ^ pp.drove_level[port]) & mask);
            if changed != 0 {
                self.p.ports.drove_mask[port] = mask;
                self.p.ports.drove_level[port] = level;
                for bit in 0..pname.width() {
                    if changed & (1 << bit) != 0 {
                        let pin = Pin { port: pname, bit };
                        let lvl = (mask & (1 << bit) != 0).then_some(level & (1 << bit) != 0);
                        self.push_edge(PinEdge {
                            cycle: now,
                            pin,
                            level: lvl,
                        });
                    }
                }
            }
        }
        // RB0/INT edge.
        let rb = self.levels(1);
        let rb0 = rb & 1 != 0;
        if rb0 != self.p.ports.rb0 {
            self.p.ports.rb0 = rb0;
            let rising_selected = self.regs[addr::OPTION_REG as usize] & 0x40 != 0;
            if rb0 == rising_selected {
                self.raise_flag(addr::INTCON, intcon::INTF, seen);
            }
        }
        // RB7:RB4 change (input pins only).
        let inputs = self.regs[addr::TRISB as usize] & 0xF0;
        if (rb ^ self.p.ports.rb_latched) & inputs != 0
            && self.regs[addr::INTCON as usize] & intcon::RBIF == 0
        {
            self.raise_flag(addr::INTCON, intcon::RBIF, seen);
        }
        // T0CKI edge on RA4.
        let ra = self.levels(0);
        let ra4 = ra & 0x10 != 0;
        if ra4 != self.p.ports.ra4 {
            self.p.ports.ra4 = ra4;
            let option = self.regs[addr::OPTION_REG as usize];
            let falling = option & 0x10 != 0;
            if option & 0x20 != 0 && ra4 != falling {
                self.tmr0_external_edge();
            }
        }
        // RA5/SS level (MSSP slave select).
        let ra5 = ra & 0x20 != 0;
        if ra5 != self.p.ports.ra5 {
            self.p.ports.ra5 = ra5;
            self.mssp_ss_pin(ra5, seen);
        }
        // Comparator inputs driven as outputs (comparator.rs).
        if self.p.comparator.on {
            self.cmp_update(seen);
        }
        // RC0/T1CKI, RC1/CCP2, RC2/CCP1, RC3/SCK, RC4/SDA, RC6/CK, RC7/RX
        // edges.
        let rc = self.levels(2) & 0xDF;
        let diff = rc ^ self.p.ports.rc;
        if diff != 0 {
            self.p.ports.rc = rc;
            if diff & 1 != 0 {
                if rc & 1 != 0 {
                    self.tmr1_external_edge();
                } else {
                    self.tmr1_falling_edge();
                }
            }
            if diff & 4 != 0 {
                self.ccp_pin_edge(0, rc & 4 != 0, seen);
            }
            if diff & 2 != 0 {
                self.ccp_pin_edge(1, rc & 2 != 0, seen);
            }
            if diff & 8 != 0 {
                self.mssp_sck_pin(rc & 8 != 0, seen);
            }
            if diff & 0x10 != 0 {
                self.mssp_sda_pin(rc & 0x10 != 0, seen);
            }
            if diff & 0x40 != 0 {
                self.usart_ck_pin(rc & 0x40 != 0, seen);
            }
            if diff & 0x80 != 0 {
                self.usart_rx_pin(rc & 0x80 != 0, seen);
            }
        }
        // Peripherals registered with pin inputs (`Peripheral::WATCHES_PINS`).
        self.pins_changed(seen);
    }

    /// A peripheral supplies (`Some`) or stops supplying (`None`) the output
    /// data of `pin`; the pin drives it only while its TRIS bit is 0. Edges
    /// are stamped with cycle `at`.
    pub(crate) fn set_periph_data_at(&mut self, pin: Pin, level: Option<bool>, at: u64) {
        let port = pin.port as usize;
        let bit = 1u8 << pin.bit;
        let pp = &mut self.p.ports;
        let (old_mask, old_level) = (pp.data_mask[port], pp.data_level[port]);
        match level {
            Some(l) => {
                pp.data_mask[port] |= bit;
                pp.data_level[port] = (pp.data_level[port] & !bit) | if l { bit } else { 0 };
            }
            None => pp.data_mask[port] &= !bit,
        }
        if pp.data_mask[port] != old_mask || pp.data_level[port] != old_level {
            self.p.ports.stamp = Some(at);
            self.port_config_changed();
            self.p.ports.stamp = None;
        }
    }

    /// A peripheral holds `pin` floating (`true`) whatever its TRIS bit
    /// says, or lets TRIS decide again; edges are stamped with cycle `at`.
    pub(crate) fn set_periph_float_at(&mut self, pin: Pin, float: bool, at: u64) {
        let port = pin.port as usize;
        let bit = 1u8 << pin.bit;
        let old = self.p.ports.float_mask[port];
        if float {
            self.p.ports.float_mask[port] |= bit;
        } else {
            self.p.ports.float_mask[port] &= !bit;
        }
        if self.p.ports.float_mask[port] != old {
            self.p.ports.stamp = Some(at);
            self.port_config_changed();
            self.p.ports.stamp = None;
        }
    }

    /// [`Mcu::set_periph_pin`] with the edges stamped at cycle `at`.
    pub(crate) fn set_periph_pin_at(&mut self, pin: Pin, level: Option<bool>, at: u64) {
        self.p.ports.stamp = Some(at);
        self.set_periph_pin(pin, level);
        self.p.ports.stamp = None;
    }

    /// A peripheral takes (`Some(level)`) or releases (`None`) a pin.
    pub(crate) fn set_periph_pin(&mut self, pin: Pin, level: Option<bool>) {
        let port = pin.port as usize;
        let bit = 1u8 << pin.bit;
        let pp = &mut self.p.ports;
        let (old_mask, old_level) = (pp.periph_mask[port], pp.periph_level[port]);
        match level {
            Some(l) => {
                pp.periph_mask[port] |= bit;
                pp.periph_level[port] = (pp.periph_level[port] & !bit) | if l { bit } else { 0 };
            }
            None => pp.periph_mask[port] &= !bit,
        }
        if pp.periph_mask[port] != old_mask || pp.periph_level[port] != old_level {
            self.port_config_changed();
        }
    }

    // ---- the board side ----

    /// The level the chip drives on `pin`: `Some(level)` when it is an
    /// output (or a peripheral drives it), `None` when it is an input or a
    /// released open-drain output.
    pub fn pin_driven(&self, pin: Pin) -> Option<bool> {
        let (port, bit) = (pin.port as usize, 1u8 << pin.bit);
        // An input no peripheral drives (`driven`'s mask without computing
        // it: the A/D converter's common case).
        if self.regs[addr::TRISA as usize + port] & bit != 0
            && self.p.ports.periph_mask[port] & bit == 0
        {
            return None;
        }
        let (mask, level) = self.driven(port);
        (mask & bit != 0).then_some(level & bit != 0)
    }

    /// The logic level on `pin` as the chip's input buffer sees it (before
    /// analog masking): driven output, board level, pull-up, or 0.
    pub fn pin_level(&self, pin: Pin) -> bool {
        self.levels(pin.port as usize) & (1 << pin.bit) != 0
    }

    /// The board drives `pin` to `level` (`None` releases it), from the
    /// current cycle on.
    pub fn set_pin_level(&mut self, pin: Pin, level: Option<bool>) {
        let port = pin.port as usize;
        let bit = 1u8 << pin.bit;
        let pp = &mut self.p.ports;
        match level {
            Some(l) => {
                pp.ext_mask[port] |= bit;
                pp.ext_level[port] = (pp.ext_level[port] & !bit) | if l { bit } else { 0 };
            }
            None => pp.ext_mask[port] &= !bit,
        }
        self.port_config_changed();
        self.recompute_next_event();
    }

    /// [`Mcu::set_pin_level`] for a change that happened at cycle `at`
    /// (not later than now): edges are stamped `at`.
    pub(crate) fn set_pin_level_at(&mut self, pin: Pin, level: Option<bool>, at: u64) {
        self.p.ports.stamp = Some(at);
        self.set_pin_level(pin, level);
        self.p.ports.stamp = None;
    }

    /// The board drives `pin` to `level` at cycle `at`, exactly: the change
    /// is queued and applied when the chip reaches `at` (as an event, so the
    /// chip need not stop there), with its edges and the flags they raise
    /// stamped `at`. An `at` already past (at most the rest of one
    /// instruction, for a board that ran the chip to `at`) applies at once,
    /// stamped `at`. Drives for the same cycle apply in call order.
    pub fn schedule_pin_level(&mut self, pin: Pin, level: Option<bool>, at: u64) {
        let seq = self.p.ports.queue_seq;
        self.p.ports.queue_seq += 1;
        self.p.ports.queue.insert((at, seq), (pin, level));
        self.pin_drive_event();
    }

    /// Board drives queued by [`Mcu::schedule_pin_level`] that have not
    /// been applied yet.
    pub fn pin_drives_pending(&self) -> usize {
        self.p.ports.queue.len()
    }

    /// The `Event::PinDrive` handler: apply every queued drive due by now
    /// and schedule the next.
    pub(crate) fn pin_drive_event(&mut self) {
        while let Some((&(at, seq), &(pin, level))) = self.p.ports.queue.iter().next() {
            if at > self.cycle {
                self.schedule(Event::PinDrive, at);
                return;
            }
            self.p.ports.queue.remove(&(at, seq));
            self.set_pin_level_at(pin, level, at);
        }
    }

    /// The board applies `volts` to `pin` (an analog input for the ADC).
    pub fn set_pin_voltage(&mut self, pin: Pin, volts: f64) {
        if self.p.ports.volts.is_empty() {
            self.p.ports.volts = vec![0.0; 40];
        }
        self.p.ports.volts[pin.index()] = volts;
        self.analog_inputs_changed();
        if self.p.comparator.on && pin.port == Port::A && pin.bit < 4 {
            self.cmp_update(self.cycle);
        }
    }

    /// The voltage on `pin`: VDD or 0 V when the chip drives it, else what
    /// the board applied (0 V when nothing did).
    pub fn pin_voltage(&self, pin: Pin) -> f64 {
        match self.pin_driven(pin) {
            Some(true) => self.options.vdd,
            Some(false) => 0.0,
            None => match self.cvref_on_ra2() {
                Some(v) if pin.port == Port::A && pin.bit == 2 => v,
                _ => self.p.ports.volts.get(pin.index()).copied().unwrap_or(0.0),
            },
        }
    }
}

/// PORTA-PORTC, PORTE and TRISA-TRISD: pin levels and directions (PORTD
/// and TRISE belong to the parallel slave port, `psp.rs`, which hands
/// them to the port model while PSPMODE is clear).
impl Peripheral for Ports {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::PORTA, Path::Handled),
        (addr::PORTB, Path::Handled),
        (addr::PORTC, Path::Handled),
        (addr::PORTE, Path::Handled),
        (addr::TRISA, Path::PlainRead),
        (addr::TRISB, Path::PlainRead),
        (addr::TRISC, Path::PlainRead),
        (addr::TRISD, Path::PlainRead),
    ];
    const LINKS: &'static [Owner] = &[Owner::ccp, Owner::comparator, Owner::mssp, Owner::timer0, Owner::timer1, Owner::usart];
    fn read(m: &mut Mcu, a: u16) -> u8 {
        match a {
            addr::PORTA..=addr::PORTE => m.port_read(a),
            _ => m.stored_sfr(a),
        }
    }
    fn peek(m: &Mcu, a: u16) -> u8 {
        match a {
            addr::PORTA..=addr::PORTE => m.port_pins(a),
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::PORTA..=addr::PORTE => m.port_write(a, v),
            _ => {
                m.store_sfr(a, v);
                m.port_config_changed();
            }
        }
    }
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::PORTA..=addr::PORTE => {
                m.p.ports.latch[(a - addr::PORTA) as usize] = v;
                m.port_config_changed();
            }
            _ => m.poke_plain(a, v),
        }
    }
    fn reset(m: &mut Mcu, kind: ResetKind) {
        if kind == ResetKind::PowerOn {
            m.p.ports.latch = [0; 5];
        }
    }
}
