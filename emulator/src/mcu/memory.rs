//! The data memory map: the slot maps that send each 9-bit data address to
//! its storage slot or to the SFR path, and the accesses through them.
//!
//! # Read vs peek
//! [`Mcu::read`]/[`Mcu::write`] are the chip's own accesses with every side
//! effect (reading PORTB ends an RB change mismatch, writing TMR0 clears the
//! prescaler, writing PCL jumps...). [`Mcu::peek`]/[`Mcu::poke`] have none:
//! they serve traces, dumps, debuggers and tests. `poke` stores the value in
//! the register's storage slot and re-derives dependent state (pin levels,
//! interrupt line) but never triggers a side effect such as a jump or a
//! conversion start.

use super::{status, Mcu, SPECIAL, UNIMPLEMENTED};
use crate::sfr::{self, addr, Location};

/// The data-memory slot maps `(read, write)`: for each 9-bit address, its
/// storage index when the access needs no SFR path (general purpose and
/// common RAM, FSR, and for reads the SFRs of `periph::read_is_plain`), else
/// `SPECIAL | canonical address`.
#[cfg(test)]
pub(crate) fn slot_maps() -> ([u16; 512], [u16; 512]) {
    slot_maps_for(crate::part::Part::Pic16f877a)
}

/// [`slot_maps`] for a family member's memory map.
pub(crate) fn slot_maps_for(part: crate::part::Part) -> ([u16; 512], [u16; 512]) {
    let mut rmap = [0u16; 512];
    let mut wmap = [0u16; 512];
    for a in 0..512 {
        let (r, w) = match part.locate(a as u16) {
            Location::Gpr(c) => (c, c),
            Location::Sfr(c) if c == addr::FSR => (c, c),
            Location::Sfr(c) if crate::periph::read_is_plain(c) => (c, SPECIAL | c),
            Location::Sfr(c) => (SPECIAL | c, SPECIAL | c),
            Location::Unimplemented => (UNIMPLEMENTED, UNIMPLEMENTED),
        };
        rmap[a] = r;
        wmap[a] = w;
    }
    (rmap, wmap)
}

impl Mcu {
    /// True when `addr` (0x000-0x1FF) has no register (reads 0) on the
    /// PIC16F877A; [`Mcu::unimplemented`] answers for the chip's own part.
    pub fn is_unimplemented(addr: u16) -> bool {
        sfr::locate(addr) == Location::Unimplemented
    }

    /// True when `addr` (0x000-0x1FF) has no register on this chip's part.
    pub fn unimplemented(&self, addr: u16) -> bool {
        self.rmap[(addr & 0x1FF) as usize] == UNIMPLEMENTED
    }

    /// Read a data address without side effects, as a debugger sees it:
    /// SFRs show their current value (timers computed for the current
    /// cycle), INDF shows 0, unimplemented addresses 0.
    pub fn peek(&self, a: u16) -> u8 {
        let slot = crate::debug::unwatched(self.rmap[(a & 0x1FF) as usize]);
        if slot & SPECIAL == 0 {
            self.regs[(slot & 0x1FF) as usize]
        } else if slot == UNIMPLEMENTED {
            0
        } else if slot == SPECIAL | addr::INDF {
            // A debugger shows INDF as the register FSR points at (0 when
            // that is INDF itself).
            let t = self.indirect_addr();
            if self.rmap[t as usize] == SPECIAL | addr::INDF {
                0
            } else {
                self.peek(t)
            }
        } else {
            self.peek_sfr(slot & 0x1FF)
        }
    }

    /// Store into a data address without side effects (see the module doc).
    pub fn poke(&mut self, a: u16, v: u8) {
        let slot = crate::debug::unwatched(self.wmap[(a & 0x1FF) as usize]);
        if slot & SPECIAL == 0 {
            self.regs[(slot & 0x1FF) as usize] = v;
        } else if slot != UNIMPLEMENTED {
            self.poke_sfr(slot & 0x1FF, v);
        }
    }

    /// Read a data address as an instruction would (with side effects).
    pub fn read(&mut self, a: u16) -> u8 {
        self.read_abs(a & 0x1FF)
    }

    /// Write a data address as an instruction would (with side effects).
    /// A write to PCL jumps but, not being an instruction, costs no cycle.
    pub fn write(&mut self, a: u16, v: u8) {
        let cycle = self.cycle;
        self.write_abs(a & 0x1FF, v);
        self.cycle = cycle;
    }

    #[inline(always)]
    fn read_abs(&mut self, a: u16) -> u8 {
        let slot = self.rmap[(a & 0x1FF) as usize];
        if slot & SPECIAL == 0 {
            self.regs[(slot & 0x1FF) as usize]
        } else {
            self.read_special(slot)
        }
    }

    #[inline(always)]
    fn write_abs(&mut self, a: u16, v: u8) {
        let slot = self.wmap[(a & 0x1FF) as usize];
        if slot & SPECIAL == 0 {
            self.regs[(slot & 0x1FF) as usize] = v;
        } else {
            self.write_special(slot, v);
        }
    }

    /// The data address INDF reaches: IRP:FSR.
    fn indirect_addr(&self) -> u16 {
        (((self.regs[addr::STATUS as usize] & status::IRP) as u16) << 1)
            | self.regs[addr::FSR as usize] as u16
    }

    #[cold]
    pub(crate) fn read_special(&mut self, slot: u16) -> u8 {
        if slot & crate::debug::WATCHED != 0 {
            return self.watched_read(slot);
        }
        if slot == UNIMPLEMENTED {
            return 0;
        }
        let a = slot & 0x1FF;
        if a == addr::INDF {
            return self.read_indirect();
        }
        self.read_sfr(a)
    }

    /// An instruction's read of INDF that reaches an SFR (`exec.rs`
    /// resolves INDF to plain storage itself). Out of line, so that the
    /// SFR reads above save no registers.
    #[cold]
    #[inline(never)]
    fn read_indirect(&mut self) -> u8 {
        let t = self.indirect_addr();
        // INDF through FSR pointing at INDF (any bank) reads 0.
        if self.wmap[t as usize] == SPECIAL | addr::INDF {
            return 0;
        }
        self.read_abs(t)
    }

    #[cold]
    pub(crate) fn write_special(&mut self, slot: u16, v: u8) {
        if slot & crate::debug::WATCHED != 0 {
            return self.watched_write(slot, v);
        }
        if slot == UNIMPLEMENTED {
            return;
        }
        let a = slot & 0x1FF;
        if a == addr::INDF {
            return self.write_indirect(v);
        }
        self.write_sfr(a, v);
    }

    /// An instruction's write of INDF that reaches an SFR (see
    /// [`Mcu::read_indirect`]); through FSR pointing at INDF it does
    /// nothing.
    #[cold]
    #[inline(never)]
    fn write_indirect(&mut self, v: u8) {
        let t = self.indirect_addr();
        if self.wmap[t as usize] != SPECIAL | addr::INDF {
            self.write_abs(t, v);
        }
    }
}
