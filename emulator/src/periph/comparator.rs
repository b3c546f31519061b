//! The analog comparators (DS39582 §12, CMCON) and the comparator voltage
//! reference (§13, CVRCON), fed by the pin voltages the board applies
//! ([`Mcu::set_pin_voltage`]).
//!
//! | behaviour | fidelity |
//! |---|---|
//! | the eight CM2:CM0 modes of Fig. 12-1: 000 reset (RA0-RA3 analog, outputs 0), 001 one independent comparator with output (C1: RA0- RA3+, C1OUT on RA4; C2 off, RA1/RA2 digital), 010 two independent (C1: RA0- RA3+, C2: RA1- RA2+), 011 the same with outputs on RA4/RA5, 100 two common reference (C1: RA0- RA2+, C2: RA1- RA2+; RA3 digital), 101 the same with outputs, 110 four inputs multiplexed (VIN- by CIS: RA0/RA1 or RA3/RA2; VIN+ = CVREF for both), 111 off (all digital, outputs 0) | exact |
//! | output = (VIN+ > VIN-) XOR CxINV; an off comparator reads 0 whatever CxINV | ideal comparator: no offset (param. D300), no hysteresis; equal inputs give VIN+ > VIN- false |
//! | C1OUT/C2OUT read-only in CMCON | exact |
//! | CMIF (PIR2<6>) set while the outputs differ from the value latched by the last CMCON read or write; clearing CMIF while the mismatch lasts sets it again (§12.6) | exact |
//! | timing: a voltage the board applies at cycle t changes the output at t (CMIF seen at t); a change made by an instruction (CMCON, CVRCON, an output pin feeding an input) is seen one cycle after the write | instruction-cycle resolution; the response time (param. 300, 400 ns max.) and the mode-change settling time (param. 301, 10 µs) are not modelled |
//! | pins an analog mode uses read 0 through PORTA (as ADCON1's analog pins do); RA4/RA5 outputs need their TRISA bit 0, RA4 stays open drain (§12.5) | exact |
//! | a CMCON write that changes an output (a mode change) sets CMIF, then latches the new outputs: the "false interrupt" §12.1 warns about | exact as far as the datasheet tells (it advises CMIE = 0 around mode changes) |
//! | comparators run in SLEEP; CMIF with CMIE and PEIE wakes the chip | exact |
//! | CVREF = CVR/24 · VDD (CVRR = 1) or VDD/4 + CVR/32 · VDD (CVRR = 0) (Eq. 13-1/13-2); CVREN = 0: the ladder is off, picsim takes 0 V | ideal ladder: the settling time (param. 310, 10 µs) is not modelled |
//! | CVROE: CVREF on RA2 (the A/D converter and the comparators read it there) while RA2 is not driven as an output | exact; output impedance not modelled |
//!
//! Lazy: with CM2:CM0 = 000 or 111 nothing is evaluated; with a comparator
//! on, outputs are computed only when an input can have changed (a voltage
//! or pin change, a CMCON/CVRCON write), never per instruction.

use crate::mcu::{Mcu, ResetKind};
use crate::periph::{implemented, Owner, Path, Peripheral};
use crate::pins::{Pin, Port};
use crate::sfr::addr;

/// CMIF in PIR2.
const CMIF: u8 = 0x40;

/// Comparator state besides CMCON/CVRCON.
#[derive(Clone, Debug, Default)]
pub(crate) struct Comparators {
    /// RA0-RA3 pins the comparator mode makes analog inputs (read 0).
    pub(crate) analog: u8,
    /// At least one comparator runs (CM2:CM0 other than 000 and 111).
    pub(crate) on: bool,
    /// C2OUT:C1OUT (bits 7:6) as latched by the last CMCON read or write.
    latched: u8,
    /// Guards against re-entry through the port update the outputs cause.
    updating: bool,
}

/// Analog pins of each mode (RA0-RA3 as bits 0-3).
fn analog_pins(cm: u8) -> u8 {
    match cm & 7 {
        0b000 | 0b010 | 0b011 | 0b110 => 0x0F,
        0b001 => 0x09,
        0b100 | 0b101 => 0x07,
        _ => 0x00,
    }
}

fn ra(bit: u8) -> Pin {
    Pin { port: Port::A, bit }
}

impl Mcu {
    /// CVREF in volts, or `None` with CVREN = 0.
    pub(crate) fn cvref(&self) -> Option<f64> {
        let c = self.regs[addr::CVRCON as usize];
        if c & 0x80 == 0 {
            return None;
        }
        let vdd = self.options.vdd;
        let n = f64::from(c & 0x0F);
        Some(if c & 0x20 != 0 {
            n / 24.0 * vdd
        } else {
            vdd / 4.0 + n / 32.0 * vdd
        })
    }

    /// CVREF as put on RA2 by CVROE (CVREN and CVROE set).
    pub(crate) fn cvref_on_ra2(&self) -> Option<f64> {
        if self.regs[addr::CVRCON as usize] & 0x40 == 0 {
            return None;
        }
        self.cvref()
    }

    /// (VIN+, VIN-) of comparator `n` (0 = C1, 1 = C2), `None` when off.
    fn cmp_inputs(&self, n: usize) -> Option<(f64, f64)> {
        let cmcon = self.regs[addr::CMCON as usize];
        let v = |bit| self.pin_voltage(ra(bit));
        let cis = cmcon & 0x08 != 0;
        match (cmcon & 7, n) {
            (0b001..=0b011, 0) => Some((v(3), v(0))),
            (0b010 | 0b011, 1) => Some((v(2), v(1))),
            (0b100 | 0b101, 0) => Some((v(2), v(0))),
            (0b100 | 0b101, 1) => Some((v(2), v(1))),
            (0b110, _) => {
                let minus = match (n, cis) {
                    (0, false) => 0,
                    (0, true) => 3,
                    (_, false) => 1,
                    (_, true) => 2,
                };
                Some((self.cvref().unwrap_or(0.0), v(minus)))
            }
            _ => None,
        }
    }

    /// Recompute C1OUT/C2OUT, their pins and CMIF; `visible` is the cycle
    /// from which a change is seen.
    pub(crate) fn cmp_update(&mut self, visible: u64) {
        if self.p.comparator.updating {
            return;
        }
        self.p.comparator.updating = true;
        let cmcon = self.regs[addr::CMCON as usize];
        let mut out = 0u8;
        for n in 0..2 {
            if let Some((plus, minus)) = self.cmp_inputs(n) {
                let inv = cmcon & (0x10 << n) != 0;
                if (plus > minus) != inv {
                    out |= 0x40 << n;
                }
            }
        }
        self.regs[addr::CMCON as usize] = (cmcon & 0x3F) | out;
        let cm = cmcon & 7;
        let c1_pin = matches!(cm, 0b001 | 0b011 | 0b101);
        let c2_pin = matches!(cm, 0b011 | 0b101);
        let at = self.cycle;
        self.set_periph_data_at(ra(4), c1_pin.then_some(out & 0x40 != 0), at);
        self.set_periph_data_at(ra(5), c2_pin.then_some(out & 0x80 != 0), at);
        if out != self.p.comparator.latched && self.regs[addr::PIR2 as usize] & CMIF == 0 {
            self.raise_flag(addr::PIR2, CMIF, visible);
        }
        self.p.comparator.updating = false;
    }

    /// An instruction writes CMCON: the mode may change; the write ends a
    /// mismatch (§12.6).
    pub(crate) fn cmcon_write(&mut self, v: u8) {
        self.store_sfr(addr::CMCON, v);
        let cm = self.regs[addr::CMCON as usize] & 7;
        self.p.comparator.on = !matches!(cm, 0b000 | 0b111);
        self.p.comparator.analog = analog_pins(cm);
        self.cmp_update(self.cycle + 1);
        self.p.comparator.latched = self.regs[addr::CMCON as usize] & 0xC0;
        self.port_config_changed();
    }

    /// An instruction reads CMCON: the read ends a mismatch (§12.6).
    pub(crate) fn cmcon_read(&mut self) -> u8 {
        let v = self.regs[addr::CMCON as usize];
        self.p.comparator.latched = v & 0xC0;
        v
    }

    /// An instruction writes CVRCON.
    pub(crate) fn cvrcon_write(&mut self, v: u8) {
        self.store_sfr(addr::CVRCON, v);
        if self.p.comparator.on {
            self.cmp_update(self.cycle + 1);
        }
    }

    /// After PIR2 was written: a mismatch that lasts sets CMIF again.
    pub(crate) fn cmp_pir2_written(&mut self, visible: u64) {
        if self.p.comparator.on
            && self.regs[addr::PIR2 as usize] & CMIF == 0
            && self.regs[addr::CMCON as usize] & 0xC0 != self.p.comparator.latched
        {
            self.regs[addr::PIR2 as usize] |= CMIF;
            self.update_irq(visible);
        }
    }

    /// A debugger stored CMCON/CVRCON: mode and outputs follow, no flag
    /// from the store itself.
    pub(crate) fn cmp_poked(&mut self) {
        let cm = self.regs[addr::CMCON as usize] & 7;
        self.p.comparator.on = !matches!(cm, 0b000 | 0b111);
        self.p.comparator.analog = analog_pins(cm);
        self.p.comparator.latched = self.regs[addr::CMCON as usize] & 0xC0;
        self.cmp_update(self.cycle);
        self.p.comparator.latched = self.regs[addr::CMCON as usize] & 0xC0;
    }

    /// Reset: CMCON = 07h (off), CVRCON = 0; pins released.
    pub(crate) fn cmp_reset(&mut self) {
        self.p.comparator = Comparators::default();
        let at = self.cycle;
        self.set_periph_data_at(ra(4), None, at);
        self.set_periph_data_at(ra(5), None, at);
    }

    /// Can the comparators wake the chip (CMIE, PEIE, a comparator on and
    /// a board that can change voltages)?
    pub(crate) fn cmp_wake_possible(&self) -> bool {
        self.p.comparator.on
            && self.external_inputs
            && self.regs[addr::INTCON as usize] & 0x40 != 0
            && self.regs[addr::PIE2 as usize] & CMIF != 0
    }
}

/// CMCON and CVRCON. Links: the pins (analog inputs, RA4/RA5 outputs,
/// `ports.rs`) and PIR2 (a write of CMIF, `periph::Core`).
impl Peripheral for Comparators {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::CMCON, Path::Handled),
        (addr::CVRCON, Path::Handled),
    ];
    const LINKS: &'static [Owner] = &[Owner::ports];
    fn read(m: &mut Mcu, a: u16) -> u8 {
        match a {
            addr::CMCON => m.cmcon_read(),
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::CMCON => m.cmcon_write(v),
            _ => m.cvrcon_write(v),
        }
    }
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        m.regs[a as usize] = v & implemented(a);
        m.cmp_poked();
        m.port_config_changed();
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.cmp_reset();
    }
}
