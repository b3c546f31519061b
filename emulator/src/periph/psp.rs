//! The parallel slave port (DS39582 §4.6): PORTD as an 8-bit bus that an
//! external master reads and writes through the RD (RE0), WR (RE1) and CS
//! (RE2) strobes, which the board drives. 40-pin parts only (PORTD and
//! TRISE are unimplemented on the 28-pin parts, `part.rs`, so PSPMODE
//! cannot be set there).
//!
//! | behaviour | fidelity |
//! |---|---|
//! | PSPMODE (TRISE<4>): PORTD's TRISD ignored, its pins float unless the master reads (CS and RD low), then they drive the output latch | exact (logic levels) |
//! | two latches at PORTD's address: a write stores the output latch and sets OBF; a read returns the input latch and clears IBF | exact |
//! | a master write (CS and WR low) ends when either rises: PORTD's levels are latched at that edge; IBF and PSPIF set on the Q4 after the next Q2, visible from the next cycle | exact at instruction-cycle resolution (an edge at cycle `t`: an instruction at `t` sees IBF = 0, one at `t + 1` sees 1; the interrupt vectors one cycle after an INT edge at `t` would) |
//! | a master read (CS and RD low): OBF cleared at once; when either rises PSPIF set as for a write | exact at instruction-cycle resolution |
//! | a write while IBF is set: IBOV set with IBF; the input latch takes the new byte | IBOV as the datasheet says; whether the latch keeps the old byte is not stated (DS39582 §4.6), picsim overwrites it |
//! | IBF and OBF held clear while PSPMODE = 0; IBOV cleared by software only | exact |
//! | strobes read through the digital input buffer: an RE pin configured analog (ADCON1 PCFG) reads 0, i.e. asserted | as the port model reads it; the datasheet requires PCFG digital and TRISE<2:0> = 1 |
//! | setup/hold times (params. 62-66), TTL input levels | not modelled |

use crate::mcu::{Mcu, ResetKind};
use crate::periph::{Owner, Path, Peripheral};
use crate::sfr::addr;

/// TRISE bits of the PSP.
const IBF: u8 = 0x80;
const OBF: u8 = 0x40;
const IBOV: u8 = 0x20;
const PSPMODE: u8 = 0x10;
/// PIR1.PSPIF.
const PSPIF: u8 = 0x80;
/// Port index of PORTD in the port model.
const PORT_D: usize = 3;

/// PSP state besides TRISE.
#[derive(Clone, Debug, Default)]
pub(crate) struct Psp {
    /// PSPMODE as last applied to the pins.
    on: bool,
    /// The input latch: the byte the master wrote last.
    input: u8,
    /// A master write (CS and WR low) is in progress.
    writing: bool,
    /// A master read (CS and RD low) is in progress.
    reading: bool,
}

impl Mcu {
    fn psp_mode(&self) -> bool {
        self.regs[addr::TRISE as usize] & PSPMODE != 0
    }

    /// Drive PORTD for the PSP: float (no read), the output latch (a master
    /// read), or give the pins back to TRISD (PSPMODE off).
    fn psp_drive(&mut self) {
        let pp = &mut self.p.ports;
        let (float, mask) = match (self.p.psp.on, self.p.psp.reading) {
            (false, _) => (0, 0),
            (true, false) => (0xFF, 0),
            (true, true) => (0xFF, 0xFF),
        };
        let level = pp.latch[PORT_D];
        if pp.float_mask[PORT_D] != float
            || pp.periph_mask[PORT_D] != mask
            || (mask != 0 && pp.periph_level[PORT_D] != level)
        {
            pp.float_mask[PORT_D] = float;
            pp.periph_mask[PORT_D] = mask;
            pp.periph_level[PORT_D] = level;
            self.port_config_changed();
        }
    }

    /// PSPMODE may have changed (a TRISE write or poke, a reset).
    fn psp_mode_changed(&mut self) {
        let on = self.psp_mode();
        if on == self.p.psp.on {
            return;
        }
        self.p.psp.on = on;
        self.p.psp.writing = false;
        self.p.psp.reading = false;
        if !on {
            self.regs[addr::TRISE as usize] &= !(IBF | OBF);
        }
        self.psp_drive();
        if on {
            // Strobes already asserted when PSPMODE is set start a transfer.
            self.psp_strobes(self.cycle);
        }
    }

    /// Follow the strobes: `seen` is the cycle from which the chip sees the
    /// levels (the board's edge cycle).
    fn psp_strobes(&mut self, seen: u64) {
        let e = self.port_pins(addr::PORTE);
        let (rd, wr, cs) = (e & 1 != 0, e & 2 != 0, e & 4 != 0);
        let writing = !cs && !wr;
        let reading = !cs && !rd;
        if self.p.psp.writing && !writing {
            // The write ends: the bus is latched, IBF/PSPIF on the Q4 after
            // the next Q2, visible from the next cycle.
            self.p.psp.input = self.port_pins(addr::PORTD);
            let overflow = if self.regs[addr::TRISE as usize] & IBF != 0 {
                IBOV
            } else {
                0
            };
            self.set_bits_at(addr::TRISE, IBF | overflow, seen + 1);
            self.set_bits_at(addr::PIR1, PSPIF, seen + 1);
        }
        if self.p.psp.reading && !reading {
            self.set_bits_at(addr::PIR1, PSPIF, seen + 1);
        }
        if reading && !self.p.psp.reading {
            self.regs[addr::TRISE as usize] &= !OBF;
        }
        self.p.psp.writing = writing;
        let drive = reading != self.p.psp.reading;
        self.p.psp.reading = reading;
        if drive {
            self.psp_drive();
        }
    }
}

/// PORTD (its two latches in PSP mode; the port model otherwise) and TRISE
/// (its TRISE<2:0> are the port model's directions). Links: the port
/// model's pins (`ports.rs`: float and peripheral-driven masks of PORTD,
/// PORTE levels), PIR1.PSPIF.
impl Peripheral for Psp {
    const SFRS: &'static [(u16, Path)] =
        &[(addr::PORTD, Path::Handled), (addr::TRISE, Path::PlainRead)];
    const LINKS: &'static [Owner] = &[Owner::ports];
    const WATCHES_PINS: bool = true;

    fn read(m: &mut Mcu, a: u16) -> u8 {
        match a {
            addr::PORTD if m.p.psp.on => {
                m.regs[addr::TRISE as usize] &= !IBF;
                m.p.psp.input
            }
            addr::PORTD => m.port_read(a),
            _ => m.stored_sfr(a),
        }
    }
    fn peek(m: &Mcu, a: u16) -> u8 {
        match a {
            addr::PORTD if m.p.psp.on => m.p.psp.input,
            addr::PORTD => m.port_pins(a),
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        if a == addr::PORTD {
            if m.p.psp.on {
                m.p.ports.latch[PORT_D] = v;
                m.regs[addr::TRISE as usize] |= OBF;
                m.psp_drive();
            } else {
                m.port_write(a, v);
            }
        } else {
            m.store_sfr(a, v);
            m.port_config_changed();
            m.psp_mode_changed();
        }
    }
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        if a == addr::PORTD {
            m.p.ports.latch[PORT_D] = v;
            m.port_config_changed();
            m.psp_drive();
        } else {
            m.poke_plain(a, v);
            m.psp_mode_changed();
        }
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        // TRISE took its reset value (PSPMODE = 0): PORTD back to TRISD.
        m.p.psp = Psp::default();
        m.psp_drive();
    }
    fn pins_changed(m: &mut Mcu, seen: u64) {
        if m.p.psp.on && m.psp_mode() {
            m.psp_strobes(seen);
        }
    }
}
