//! The interrupt line, SLEEP and wake-up, and the RETFIE context check.
//!
//! # Interrupts (DS39582 §14.11, mid-range manual §8)
//! The interrupt request is sampled at Q1 of every cycle. A flag that becomes
//! visible at cycle `t` (with its enable bits and GIE set) lets the
//! instruction executing at `t` complete; then two dummy cycles push the PC,
//! clear GIE and load 0x0004: the latency from flag to the first ISR
//! instruction is 3 cycles. It is 3 after a 2-cycle instruction too
//! (DS39582 §14.11: "the latency is the same for one or two-cycle
//! instructions"): when `t` is the first cycle of a 2-cycle instruction, its
//! second cycle (a flush of the prefetched word) serves as the first dummy
//! cycle, and the acknowledge (`Step::Interrupt`) lasts one cycle. A flag
//! written by software at cycle `c` becomes visible at `c + 1`; so does a
//! flag raised by a pin the software's write changed (INT, RB change, CCP
//! capture: the pin changes at Q4, the flag is sampled at the next Q1).
//! The acknowledge itself is in the slow path (`schedule.rs`).

use super::{intcon, status, Mcu, Warning};
use crate::sfr::addr;

impl Mcu {
    /// Leave SLEEP (interrupt or WDT wake-up).
    pub(crate) fn wake(&mut self) {
        // XT/HS/LP: the oscillator start-up timer runs first (periph/wdt.rs).
        if self.ost_delay_wake() {
            self.recompute_next_event();
            return;
        }
        self.asleep = false;
        self.periph_set_awake(true);
        // The instruction after SLEEP runs first; then, with GIE set, the
        // pending interrupt vectors.
        self.irq_at = u64::MAX;
        self.update_irq(self.cycle);
        self.recompute_next_event();
    }

    /// Recompute the interrupt request after a flag or enable changed;
    /// `visible` is the cycle from which the change is seen (Q1 sampling).
    pub(crate) fn update_irq(&mut self, visible: u64) {
        let ic = self.regs[addr::INTCON as usize];
        if self.prof.is_some() {
            let mask = self.irq_sources();
            if let Some(p) = self.prof.as_deref_mut() {
                p.sources(mask, visible);
            }
        }
        let request = self.irq_condition();
        let line = if self.asleep {
            request
        } else {
            request && ic & intcon::GIE != 0
        };
        if line {
            if self.irq_at == u64::MAX {
                self.irq_at = visible + 1;
                if self.irq_at < self.next_event {
                    self.next_event = self.irq_at;
                }
            }
        } else {
            self.irq_at = u64::MAX;
        }
    }

    /// An interrupt condition: a flag with its enable set (and PEIE for the
    /// peripheral sources), whatever GIE is: what wakes the chip from SLEEP.
    pub(crate) fn irq_condition(&self) -> bool {
        let ic = self.regs[addr::INTCON as usize];
        let core = ic & (ic >> 3) & 0x07 != 0;
        let periph = (self.regs[addr::PIR1 as usize] & self.regs[addr::PIE1 as usize]) != 0
            || (self.regs[addr::PIR2 as usize] & self.regs[addr::PIE2 as usize]) != 0;
        core || (ic & intcon::PEIE != 0 && periph)
    }

    /// The interrupt sources with flag and enable set (PEIE for the
    /// peripheral ones): INTCON bits 0-2, PIR1 at bits 3-10, PIR2 at 11-18.
    fn irq_sources(&self) -> u32 {
        let ic = self.regs[addr::INTCON as usize];
        let core = (ic & (ic >> 3) & 0x07) as u32;
        if ic & intcon::PEIE == 0 {
            return core;
        }
        let p1 = (self.regs[addr::PIR1 as usize] & self.regs[addr::PIE1 as usize]) as u32;
        let p2 = (self.regs[addr::PIR2 as usize] & self.regs[addr::PIE2 as usize]) as u32;
        core | p1 << 3 | p2 << 11
    }

    /// Set flag bits in a flag register (INTCON, PIR1, PIR2) from hardware,
    /// visible from cycle `visible`.
    ///
    /// A flag of INTCON, PIR1 or PIR2 whose enable bit is clear (ADIF with
    /// ADIE clear) changes neither the interrupt condition nor the line,
    /// which every change of an enable bit, of GIE or of the sleep state
    /// has already brought up to date (`update_irq`): then, unless the
    /// profile counters record the sources, nothing else is recomputed.
    pub(crate) fn raise_flag(&mut self, reg: u16, mask: u8, visible: u64) {
        self.regs[reg as usize] |= mask;
        let enable = match reg {
            addr::INTCON => self.regs[addr::INTCON as usize] >> 3,
            addr::PIR1 => self.regs[addr::PIE1 as usize],
            addr::PIR2 => self.regs[addr::PIE2 as usize],
            _ => 0xFF,
        };
        if mask & enable == 0 && self.prof.is_none() {
            return;
        }
        self.update_irq(visible);
    }

    /// SLEEP: clears the WDT and its postscaler, PD = 0, TO = 1, and stops
    /// the core until a wake-up event.
    ///
    /// With an interrupt condition already in the registers when SLEEP
    /// executes (a flag raised at or before its cycle, or written by an
    /// earlier instruction, with its enable set; GIE does not matter) SLEEP
    /// completes as a NOP: the WDT is not cleared, TO and PD keep their
    /// values and the core does not stop, so there is no start-up delay
    /// (DS39582 §14.14.2).
    pub(crate) fn sleep(&mut self) {
        if self.irq_condition() {
            return;
        }
        self.wdt_clear();
        let st = &mut self.regs[addr::STATUS as usize];
        *st = (*st & !status::PD) | status::TO;
        self.asleep = true;
        self.periph_set_awake(false);
        // No condition is pending (checked above): a flag raised from now on
        // wakes the chip through `update_irq`.
        self.irq_at = u64::MAX;
        self.next_event = self.cycle + 1;
    }

    /// RETFIE at cycle `at`: check the handler restored the context.
    pub(crate) fn retfie_check(&mut self, at: u64) {
        if let Some((w, st, pclath)) = self.isr_entry.take() {
            // TO/PD are not context: CLRWDT in a handler legitimately sets them.
            let mask = !(status::TO | status::PD);
            let changed = (
                w != self.w,
                (st ^ self.regs[addr::STATUS as usize]) & mask != 0,
                pclath != self.regs[addr::PCLATH as usize],
            );
            if changed.0 || changed.1 || changed.2 {
                self.warn(Warning::IsrContextChanged {
                    cycle: at,
                    w: changed.0,
                    status: changed.1,
                    pclath: changed.2,
                });
            }
        }
    }
}
