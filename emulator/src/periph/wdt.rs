//! The watchdog timer, SLEEP wake-up timing and the oscillator start-up
//! timer (DS39582 §14.4, §14.13, §14.14).
//!
//! | behaviour | fidelity |
//! |---|---|
//! | WDT enabled by the configuration word's WDTEN, free-running RC oscillator | exact |
//! | time-out period 18 ms nominal (param. 31 typical) × postscaler 1:1..1:128 when PSA = 1 (PS2:0), 1:1 when the prescaler is assigned to Timer0 | nominal period only: temperature/VDD spread (7-33 ms) not modelled |
//! | CLRWDT and SLEEP clear the WDT and its postscaler | exact |
//! | PSA/PS change: the WDT's phase is kept, the postscaler count cleared | approximate (the datasheet asks for a CLRWDT around the switch) |
//! | time-out while awake: WDT reset (TO = 0, PD = 1, MCLR/WDT register column), warning | exact |
//! | time-out in SLEEP: wake-up, TO = 0, PD = 0, execution continues after SLEEP | exact |
//! | oscillator start-up timer: 1024 Tosc (256 Tcy) after a wake-up from SLEEP in XT, HS or LP mode before the first instruction; not in RC mode | exact (the OST on power-on and the 72 ms PWRT are not modelled: power-on starts at cycle 0) |
//! | "asleep with nothing that can wake it": the run stops with `StopReason::SleepForever` | see `Mcu::run_until` |

use crate::config::Oscillator;
use crate::mcu::{status, Mcu, ResetKind, Warning};
use crate::periph::{Event, Owner, Path, Peripheral};
use crate::sfr::addr;

/// The nominal WDT period without postscaler (DS39582 param. 31, typ.).
pub const WDT_PERIOD_NS: u64 = 18_000_000;
/// The oscillator start-up timer in instruction cycles (1024 Tosc).
pub const OST_CYCLES: u64 = 256;

/// Watchdog state.
#[derive(Clone, Debug, Default)]
pub(crate) struct Wdt {
    /// Cycle at which the WDT and its postscaler were last cleared.
    pub(crate) base: u64,
    /// The oscillator start-up timer is running (asleep until it ends).
    pub(crate) ost_running: bool,
    /// The OST just finished: the next wake-up is the real one.
    pub(crate) ost_done: bool,
}

impl Mcu {
    /// One WDT period (without postscaler) in instruction cycles.
    pub(crate) fn wdt_period_cycles(&self) -> u64 {
        (WDT_PERIOD_NS * self.cycles_per_second())
            .div_ceil(1_000_000_000)
            .max(1)
    }

    fn wdt_ratio(&self) -> u64 {
        let option = self.regs[addr::OPTION_REG as usize];
        if option & 0x08 != 0 {
            1 << (option & 7)
        } else {
            1
        }
    }

    /// Schedule the time-out.
    pub(crate) fn wdt_reschedule(&mut self) {
        if !self.config.wdt_enabled {
            self.cancel(Event::Watchdog);
            return;
        }
        let at = self.p.wdt.base + self.wdt_ratio() * self.wdt_period_cycles();
        self.schedule(Event::Watchdog, at);
    }

    /// CLRWDT/SLEEP: clear the watchdog and its postscaler.
    pub(crate) fn wdt_clear(&mut self) {
        self.p.wdt.base = self.cycle;
        self.wdt_reschedule();
    }

    /// OPTION_REG changed: the postscaler ratio may have changed.
    pub(crate) fn wdt_option_changed(&mut self, old: u8, new: u8) {
        let ratio = |o: u8| if o & 0x08 != 0 { 1u64 << (o & 7) } else { 1 };
        if ratio(old) != ratio(new) {
            let p = self.wdt_period_cycles();
            let w = &mut self.p.wdt;
            let elapsed = self.cycle.saturating_sub(w.base);
            w.base += elapsed / p * p;
        }
        self.wdt_reschedule();
    }

    /// The time-out at cycle `at`.
    pub(crate) fn wdt_timeout(&mut self, at: u64) {
        let asleep = self.asleep;
        self.warn(Warning::WatchdogTimeout { cycle: at, asleep });
        if asleep {
            self.regs[addr::STATUS as usize] &= !(status::TO | status::PD);
            self.p.wdt.base = at;
            self.wdt_reschedule();
            self.wake();
        } else {
            self.reset(ResetKind::Watchdog);
        }
    }

    /// Reset: the WDT starts over.
    pub(crate) fn wdt_reset(&mut self) {
        self.p.wdt = Wdt {
            base: self.cycle,
            ..Wdt::default()
        };
        self.wdt_reschedule();
    }

    /// Called at the start of a wake-up: in XT/HS/LP mode, start the OST and
    /// return true (the core stays stopped until it ends).
    pub(crate) fn ost_delay_wake(&mut self) -> bool {
        if self.p.wdt.ost_done {
            self.p.wdt.ost_done = false;
            return false;
        }
        if self.config.oscillator == Oscillator::Rc {
            return false;
        }
        self.irq_at = u64::MAX;
        if !self.p.wdt.ost_running {
            self.p.wdt.ost_running = true;
            let at = self.cycle + OST_CYCLES;
            self.schedule(Event::OscStartup, at);
        }
        true
    }

    /// The OST ended: wake for real.
    pub(crate) fn ost_end(&mut self) {
        self.p.wdt.ost_running = false;
        self.p.wdt.ost_done = true;
        self.wake();
    }
}

impl Mcu {
    /// While asleep: can anything still wake the chip (DS39582 §14.14.1)?
    /// The WDT, a pending interrupt, an enabled INT/RB-change/capture input
    /// while the board can change pins, or a scheduled peripheral event that
    /// sets a flag whose enable (and PEIE) is set.
    pub(crate) fn periph_wake_possible(&self) -> bool {
        if self.config.wdt_enabled || self.p.wdt.ost_running {
            return true;
        }
        let ic = self.regs[addr::INTCON as usize];
        let pie1 = self.regs[addr::PIE1 as usize];
        let pie2 = self.regs[addr::PIE2 as usize];
        let pe = ic & 0x40 != 0;
        let capture = |n: usize, en: bool| {
            en && (4..=7).contains(&(self.regs[[addr::CCP1CON, addr::CCP2CON][n] as usize] & 0x0F))
        };
        if self.external_inputs
            && (ic & 0x18 != 0
                || (pe && (capture(0, pie1 & 0x04 != 0) || capture(1, pie2 & 0x01 != 0))))
        {
            return true;
        }
        if self.cmp_wake_possible() || self.power_wake_possible() {
            return true;
        }
        let pending = |e: Event| self.deadlines[e as usize] != u64::MAX;
        let en1 = |m: u8| pe && pie1 & m != 0;
        let en2 = |m: u8| pe && pie2 & m != 0;
        (pending(Event::Timer0Overflow) && ic & 0x20 != 0)
            || (pending(Event::Timer1Overflow) && en1(0x01))
            || (pending(Event::Timer2Match) && en1(0x02))
            || (pending(Event::Ccp1Match) && en1(0x04))
            || (pending(Event::Ccp2Match) && (en2(0x01) || en1(0x40)))
            || (pending(Event::AdcDone) && en1(0x40))
            || (pending(Event::EepromDone) && en2(0x10))
            || (pending(Event::UsartTx) && en1(0x10))
            || (pending(Event::UsartRx) && en1(0x20))
            || pending(Event::UsartLine)
            || pending(Event::PinDrive)
            || (self.external_inputs && self.mssp_wake_possible() && en1(0x08))
            || (pending(Event::UsartSync) && en1(0x30))
            || (self.external_inputs && self.usart_sync_wake_possible() && en1(0x30))
            || pending(Event::CoreStall)
            || pending(Event::OscStartup)
    }
}

/// The watchdog owns no SFR; its prescaler is Timer0's (OPTION_REG,
/// `Mcu::wdt_option_changed` from `timer0.rs`).
impl Peripheral for Wdt {
    const SFRS: &'static [(u16, Path)] = &[];
    const LINKS: &'static [Owner] = &[Owner::comparator, Owner::mssp, Owner::power, Owner::usart];
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.wdt_reset();
    }
}
