//! Timer1 (DS39582 §6): the 16-bit TMR1H:TMR1L with its prescaler, the
//! internal clock, the T1CKI input and the T1OSC crystal oscillator.
//!
//! | behaviour | fidelity |
//! |---|---|
//! | internal clock Fosc/4, prescaler 1:1/2/4/8 (T1CKPS), TMR1IF on FFFFh→0000h | exact, lazy (computed on read, overflow scheduled) |
//! | write of TMR1L or TMR1H: that byte replaced, prescaler cleared, no increment inhibit (read at +1 shows value + 1 at 1:1) | exact per §6.4 (the datasheet names no inhibit for Timer1) |
//! | 8-bit reads of a running 16-bit timer (TMR1L then TMR1H across a carry gives a torn value) | exact: each byte is the count at the reading instruction's cycle |
//! | TMR1ON = 0: count frozen, prescaler kept | exact |
//! | external clock on RC0/T1CKI (TMR1CS = 1, T1OSCEN = 0): rising edges counted through the prescaler | counted on the board's pin edges at instruction-cycle resolution; the synchroniser delay is not modelled |
//! | "after Timer1 is enabled in Counter mode, the module must first have a falling edge before the counter begins to increment" (§6.5, Fig. 6-2) | exact: after the counter is enabled (TMR1ON or TMR1CS set with T1OSCEN = 0) rising edges count only once a falling edge has come, so with T1CKI low at enable the first rising edge is not counted (Fig. 6-2, "T1CKI default low") |
//! | T1OSC crystal (TMR1CS = 1, T1OSCEN = 1) | an ideal 32.768 kHz clock (tick n at ceil(n · Fcy / 32768)), its phase starting when the mode is selected and kept exactly across register accesses; the oscillator's start-up time is not modelled; RC0/RC1 are not taken from the port |
//! | SLEEP: internal clock and synchronised external modes stop; asynchronous (T1SYNC = 1) external/oscillator modes keep counting and TMR1IF wakes the chip | exact |
//! | special event trigger of CCP1/CCP2 (mode 1011): TMR1 reads CCPRx for the rest of the tick and is 0000h from the next tick (period CCPRx + 1 ticks); TMR1IF not set | exact for internal/oscillator clocks; with T1CKI edges the reset happens at the match |
//! | asynchronous-write corruption, synchroniser delay of 2 Tosc | not modelled |

use crate::mcu::{Mcu, ResetKind};
use crate::periph::{implemented, Event, Owner, Path, Peripheral};
use crate::sfr::addr;

/// The T1OSC crystal frequency picsim assumes (DS39582 Table 6-1: 32 kHz).
pub const T1OSC_HZ: u64 = 32_768;

/// How Timer1 is clocked at the moment.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum Clock {
    /// Not counting from time (off, asleep in a synchronous mode, or
    /// counting T1CKI edges which arrive through the pin path).
    #[default]
    Stopped,
    /// Fosc/4.
    Internal,
    /// The 32.768 kHz T1OSC.
    Osc,
}

/// Lazy Timer1 state: at `base_cycle` the tick count (TMR1 << shift |
/// prescaler) was `base_ticks`.
#[derive(Clone, Debug, Default)]
pub(crate) struct Timer1 {
    pub(crate) base_cycle: u64,
    pub(crate) base_ticks: u64,
    /// log2 of the prescale ratio (T1CKPS).
    pub(crate) shift: u32,
    pub(crate) clock: Clock,
    /// Counting T1CKI rising edges (TMR1ON, TMR1CS, !T1OSCEN, awake or async).
    pub(crate) edges: bool,
    /// The counter mode is enabled (TMR1ON, TMR1CS, !T1OSCEN; asleep or not).
    counter_on: bool,
    /// A falling T1CKI edge has been registered since the counter was
    /// enabled: rising edges count only from then on (§6.5).
    armed: bool,
    /// Before this cycle TMR1 reads `hold_value` (special event reset).
    pub(crate) hold_until: u64,
    pub(crate) hold_value: u16,
    /// T1OSC only: the oscillator's progress toward its next tick at
    /// `base_cycle`, as (elapsed cycles · 32768) mod cycles-per-second.
    pub(crate) phase: u64,
}

impl Timer1 {
    fn period(&self) -> u64 {
        0x1_0000u64 << self.shift
    }

    /// Tick count at cycle `now` (not reduced modulo the period).
    pub(crate) fn ticks_at(&self, now: u64, cps: u64) -> u64 {
        if now <= self.base_cycle {
            return self.base_ticks;
        }
        let dt = now - self.base_cycle;
        match self.clock {
            Clock::Stopped => self.base_ticks,
            Clock::Internal => self.base_ticks + dt,
            Clock::Osc => {
                self.base_ticks + (dt as u128 * T1OSC_HZ as u128 / cps.max(1) as u128) as u64
            }
        }
    }

    /// The first cycle at which the tick count reaches `target` (absolute,
    /// >= base_ticks), or `None` when the timer does not advance with time.
    fn cycle_of(&self, target: u64, cps: u64) -> Option<u64> {
        let n = target.saturating_sub(self.base_ticks);
        match self.clock {
            Clock::Stopped => None,
            Clock::Internal => Some(self.base_cycle + n),
            Clock::Osc => {
                let need = (n as u128 * cps as u128).saturating_sub(self.phase as u128);
                Some(self.base_cycle + need.div_ceil(T1OSC_HZ as u128) as u64)
            }
        }
    }

    /// TMR1 at `now`.
    #[inline(always)]
    pub(crate) fn value_at(&self, now: u64, cps: u64) -> u16 {
        if now < self.hold_until {
            return self.hold_value;
        }
        if self.clock == Clock::Osc {
            return self.osc_value_at(now, cps);
        }
        self.count_of(self.ticks_at(now, cps))
    }

    /// [`Timer1::value_at`] on the T1OSC clock (out of line: its 128-bit
    /// division would make every TMR1 read save registers).
    #[cold]
    #[inline(never)]
    fn osc_value_at(&self, now: u64, cps: u64) -> u16 {
        self.count_of(self.ticks_at(now, cps))
    }

    /// TMR1 for a tick count.
    #[inline(always)]
    fn count_of(&self, ticks: u64) -> u16 {
        ((ticks >> self.shift) & 0xFFFF) as u16
    }
}

impl Mcu {
    fn t1_cps(&self) -> u64 {
        self.cycles_per_second().max(1)
    }

    /// TMR1 as read at the current cycle.
    pub(crate) fn tmr1_value(&self) -> u16 {
        self.p.timer1.value_at(self.cycle, self.t1_cps())
    }

    /// Fold elapsed time into the base at `now` (never moves the base back).
    pub(crate) fn tmr1_rebase_at(&mut self, now: u64) {
        let cps = self.t1_cps();
        let t = &mut self.p.timer1;
        if now < t.base_cycle {
            return;
        }
        let ticks = t.ticks_at(now, cps) % t.period();
        if t.clock == Clock::Osc {
            // Keep the oscillator's phase exactly (no drift over rebases).
            let num = (now - t.base_cycle) as u128 * T1OSC_HZ as u128 + t.phase as u128;
            t.phase = (num % cps as u128) as u64;
        }
        t.base_cycle = now;
        t.base_ticks = ticks;
        self.sync_tmr1_regs();
    }

    /// Copy the current count into the TMR1L/TMR1H slots (for resets that
    /// keep the value and for dumps).
    pub(crate) fn sync_tmr1_regs(&mut self) {
        let v = self.tmr1_value();
        self.regs[addr::TMR1L as usize] = v as u8;
        self.regs[addr::TMR1H as usize] = (v >> 8) as u8;
    }

    /// Derive the clock from T1CON and the sleep state, then reschedule.
    pub(crate) fn tmr1_config(&mut self) {
        let now = self.cycle;
        self.tmr1_rebase_at(now);
        let t1con = self.regs[addr::T1CON as usize];
        let on = t1con & 0x01 != 0;
        let ext = t1con & 0x02 != 0;
        let async_ = t1con & 0x04 != 0;
        let osc = t1con & 0x08 != 0;
        let runs = on && (!self.asleep || (ext && async_));
        let clock = match (runs, ext, osc) {
            (false, _, _) => Clock::Stopped,
            (true, false, _) => Clock::Internal,
            (true, true, true) => Clock::Osc,
            (true, true, false) => Clock::Stopped,
        };
        let t = &mut self.p.timer1;
        let new_shift = ((t1con >> 4) & 3) as u32;
        if new_shift != t.shift {
            let count = t.base_ticks >> t.shift;
            t.shift = new_shift;
            t.base_ticks = count << new_shift;
        }
        if clock != t.clock {
            if clock == Clock::Osc {
                t.phase = 0;
            }
            t.clock = clock;
            t.base_cycle = t.base_cycle.max(now);
        }
        t.edges = runs && ext && !osc;
        let counter_on = on && ext && !osc;
        if counter_on && !t.counter_on {
            // Just enabled: wait for a falling edge (§6.5).
            t.armed = false;
        }
        t.counter_on = counter_on;
        self.tmr1_reschedule();
    }

    /// A falling edge on RC0/T1CKI arms the counter (§6.5).
    pub(crate) fn tmr1_falling_edge(&mut self) {
        let t = &mut self.p.timer1;
        if t.counter_on {
            t.armed = true;
        }
    }

    /// Schedule the overflow and the CCP compare matches.
    pub(crate) fn tmr1_reschedule(&mut self) {
        let cps = self.t1_cps();
        let t = &self.p.timer1;
        let period = t.period();
        let now_ticks = t.base_ticks % period;
        let base = t.base_ticks - now_ticks;
        let overflow = t.cycle_of(base + period, cps);
        match overflow {
            Some(c) => self.schedule(Event::Timer1Overflow, c),
            None => self.cancel(Event::Timer1Overflow),
        }
        for n in 0..2 {
            let ev = if n == 0 {
                Event::Ccp1Match
            } else {
                Event::Ccp2Match
            };
            let at = if self.ccp_compare_active(n) {
                let t = &self.p.timer1;
                let target = (self.ccpr(n) as u64) << t.shift;
                let mut abs = base + target;
                // A match due at the base cycle itself that has not been
                // serviced yet (the overflow event of the same cycle rebased
                // the timer first) stays due.
                let pending_now =
                    abs == t.base_ticks && self.deadlines[ev as usize] == t.base_cycle;
                if abs < t.base_ticks || (abs == t.base_ticks && !pending_now) {
                    abs += period;
                }
                // A match is the increment into CCPRx; from the hold state the
                // next tick gives 0000h.
                t.cycle_of(abs, cps)
            } else {
                None
            };
            match at {
                Some(c) => self.schedule(ev, c.max(self.p.timer1.hold_until)),
                None => self.cancel(ev),
            }
        }
    }

    /// An instruction (or the debugger) writes TMR1L (`high` = false) or
    /// TMR1H: that byte changes, the prescaler is cleared.
    pub(crate) fn tmr1_write(&mut self, high: bool, v: u8) {
        let now = self.cycle;
        self.tmr1_rebase_at(now);
        let cur = self.tmr1_value();
        let new = if high {
            (cur & 0x00FF) | (v as u16) << 8
        } else {
            (cur & 0xFF00) | v as u16
        };
        let t = &mut self.p.timer1;
        t.hold_until = 0;
        t.base_ticks = (new as u64) << t.shift;
        t.base_cycle = now;
        self.sync_tmr1_regs();
        self.tmr1_reschedule();
    }

    /// The overflow event at cycle `at`.
    pub(crate) fn tmr1_overflow(&mut self, at: u64) {
        self.raise_flag(addr::PIR1, 0x01, at);
        self.tmr1_rebase_at(at);
        self.tmr1_reschedule();
    }

    /// A special event trigger at the match cycle `at`: TMR1 holds CCPRx for
    /// the rest of the tick, then restarts at 0000h.
    pub(crate) fn tmr1_special_reset(&mut self, at: u64) {
        let cps = self.t1_cps();
        self.tmr1_rebase_at(at);
        let t = &mut self.p.timer1;
        let hold = t.value_at(at, cps);
        match t.cycle_of(t.base_ticks + (1u64 << t.shift), cps) {
            Some(next) => {
                // The prescaler is at a tick boundary at the match cycle.
                t.hold_until = next;
                t.hold_value = hold;
                t.base_cycle = next;
                t.base_ticks = 0;
            }
            None => {
                t.base_ticks = 0;
                t.hold_until = 0;
            }
        }
        self.tmr1_reschedule();
    }

    /// A rising edge on RC0/T1CKI.
    pub(crate) fn tmr1_external_edge(&mut self) {
        if !self.p.timer1.edges || !self.p.timer1.armed {
            return;
        }
        let now = self.cycle;
        let t = &mut self.p.timer1;
        let period = t.period();
        t.base_ticks += 1;
        t.base_cycle = now;
        let wrapped = t.base_ticks >= period;
        if wrapped {
            t.base_ticks -= period;
        }
        let tick_boundary = t.base_ticks & ((1u64 << t.shift) - 1) == 0;
        let count = (t.base_ticks >> t.shift) as u16;
        if wrapped {
            self.raise_flag(addr::PIR1, 0x01, now);
        }
        if tick_boundary {
            for n in 0..2 {
                if self.ccp_compare_active(n) && self.ccpr(n) == count {
                    self.ccp_match(n, now);
                }
            }
        }
        self.sync_tmr1_regs();
    }

    /// Reset: TMR1 and T1CON keep their values on MCLR/WDT (Table 2-1),
    /// the prescaler is cleared.
    pub(crate) fn tmr1_reset(&mut self) {
        let v = u16::from_le_bytes([
            self.regs[addr::TMR1L as usize],
            self.regs[addr::TMR1H as usize],
        ]);
        let now = self.cycle;
        self.p.timer1 = Timer1::default();
        let t = &mut self.p.timer1;
        t.shift = ((self.regs[addr::T1CON as usize] >> 4) & 3) as u32;
        t.base_ticks = (v as u64) << t.shift;
        t.base_cycle = now;
        self.tmr1_config();
    }
}

/// TMR1L, TMR1H and T1CON.
impl Peripheral for Timer1 {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::TMR1L, Path::Handled),
        (addr::TMR1H, Path::Handled),
        (addr::T1CON, Path::PlainRead),
    ];
    const LINKS: &'static [Owner] = &[Owner::ccp];
    fn peek(m: &Mcu, a: u16) -> u8 {
        match a {
            addr::TMR1L => m.tmr1_value() as u8,
            addr::TMR1H => (m.tmr1_value() >> 8) as u8,
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::TMR1L => m.tmr1_write(false, v),
            addr::TMR1H => m.tmr1_write(true, v),
            _ => {
                m.store_sfr(a, v);
                m.tmr1_config();
            }
        }
    }
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::T1CON => {
                m.regs[a as usize] = v & implemented(a);
                m.tmr1_config();
            }
            _ => Self::write(m, a, v),
        }
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.tmr1_reset();
    }
}
