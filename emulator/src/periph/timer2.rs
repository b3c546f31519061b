//! Timer2 (DS39582 §7): the 8-bit TMR2 with its period register PR2, the
//! 1:1/1:4/1:16 prescaler and the 1:1..1:16 postscaler; the time base of the
//! PWM (see `ccp.rs`).
//!
//! | behaviour | fidelity |
//! |---|---|
//! | TMR2 counts Fosc/4 through the prescaler from 00h; on the increment after TMR2 = PR2 it is cleared (period PR2 + 1 ticks) | exact, lazy (computed on read) |
//! | TMR2 above PR2 (after a PR2 or TMR2 write) counts to FFh, wraps to 00h without a match | exact |
//! | TMR2IF set on the cycle TMR2 is cleared by the match, after TOUTPS + 1 matches | exact at instruction-cycle resolution (a match event is the reset to 00h) |
//! | prescaler and postscaler counters cleared by a write to TMR2 or T2CON and by any reset; TMR2 itself not changed by a T2CON write | exact (§7.1) |
//! | TMR2 write: counting resumes from the written value on the next cycle, no inhibit | exact per §7 (no inhibit named) |
//! | TMR2ON = 0: count frozen | exact |
//! | SLEEP: Timer2 stops (Fosc/4 clock) | exact |
//! | TMR2 output to the SSP clock | the match resets, before the postscaler (`tmr2_match_at_or_after`, see `mssp.rs`) |

use crate::mcu::{Mcu, ResetKind};
use crate::periph::{implemented, Event, Owner, Path, Peripheral};
use crate::sfr::addr;

/// Lazy Timer2 state: at `base_cycle` TMR2 was `v0`, the prescaler had
/// counted `pre` cycles and the postscaler `post_count` matches.
#[derive(Clone, Debug, Default)]
pub(crate) struct Timer2 {
    pub(crate) base_cycle: u64,
    pub(crate) v0: u8,
    pub(crate) pre: u64,
    pub(crate) post_count: u64,
    pub(crate) running: bool,
}

/// Timer2 arithmetic at one PR2/prescaler/postscaler setting.
#[derive(Clone, Copy, Debug)]
pub(crate) struct T2Geom {
    /// Prescale ratio in cycles per tick (1, 4, 16).
    pub(crate) k: u64,
    /// Period in ticks (PR2 + 1).
    pub(crate) p: u64,
    /// Postscale ratio (1..16).
    pub(crate) post: u64,
    pub(crate) pr2: u8,
}

impl T2Geom {
    /// Ticks from a count of `v0` to the first match reset.
    fn ticks_to_first(&self, v0: u8) -> u64 {
        if v0 <= self.pr2 {
            (self.pr2 - v0) as u64 + 1
        } else {
            (256 - v0 as u64) + self.pr2 as u64 + 1
        }
    }
}

impl Mcu {
    pub(crate) fn t2_geom(&self) -> T2Geom {
        let t2con = self.regs[addr::T2CON as usize];
        let k = match t2con & 3 {
            0 => 1,
            1 => 4,
            _ => 16,
        };
        let pr2 = self.regs[addr::PR2 as usize];
        T2Geom {
            k,
            p: pr2 as u64 + 1,
            post: ((t2con >> 3) & 0x0F) as u64 + 1,
            pr2,
        }
    }

    /// (ticks, value, match resets) of Timer2 at `now`.
    fn t2_state_at(&self, now: u64) -> (u64, u8, u64) {
        let t = &self.p.timer2;
        if !t.running || now <= t.base_cycle {
            return (0, t.v0, 0);
        }
        let g = self.t2_geom();
        let n = (t.pre + (now - t.base_cycle)) / g.k;
        let first = g.ticks_to_first(t.v0);
        if n < first {
            (n, (t.v0 as u64 + n) as u8, 0)
        } else {
            let m = n - first;
            (n, (m % g.p) as u8, 1 + m / g.p)
        }
    }

    /// TMR2 at the current cycle.
    pub(crate) fn tmr2_value(&self) -> u8 {
        self.t2_state_at(self.cycle).1
    }

    /// Fold elapsed time into the base at `now`.
    fn tmr2_rebase(&mut self, now: u64) -> u64 {
        let t = &self.p.timer2;
        if !t.running || now <= t.base_cycle {
            self.p.timer2.base_cycle = self.p.timer2.base_cycle.max(now);
            return 0;
        }
        let g = self.t2_geom();
        let (_, v, resets) = self.t2_state_at(now);
        let t = &mut self.p.timer2;
        t.pre = (t.pre + (now - t.base_cycle)) % g.k;
        t.post_count = (t.post_count + resets) % g.post;
        t.v0 = v;
        t.base_cycle = now;
        self.regs[addr::TMR2 as usize] = v;
        resets
    }

    /// The cycle of the `j`-th (1-based) match reset after the base.
    fn t2_reset_cycle(&self, j: u64) -> u64 {
        let t = &self.p.timer2;
        let g = self.t2_geom();
        let n = g.ticks_to_first(t.v0) + (j - 1) * g.p;
        t.base_cycle + n * g.k - t.pre
    }

    /// The cycle of the first match reset at or after cycle `c` (the TMR2
    /// output that clocks the MSSP), `None` while Timer2 is stopped.
    pub(crate) fn tmr2_match_at_or_after(&self, c: u64) -> Option<u64> {
        if !self.p.timer2.running {
            return None;
        }
        let g = self.t2_geom();
        let first = self.t2_reset_cycle(1);
        if first >= c {
            return Some(first);
        }
        Some(self.t2_reset_cycle(1 + (c - first).div_ceil(g.p * g.k)))
    }

    /// Schedule the next match reset that matters: every one while a PWM
    /// runs, else the one that sets TMR2IF.
    pub(crate) fn tmr2_reschedule(&mut self) {
        if !self.p.timer2.running {
            self.cancel(Event::Timer2Match);
            return;
        }
        let g = self.t2_geom();
        let j = if self.pwm_active() {
            1
        } else {
            g.post - self.p.timer2.post_count % g.post
        };
        let at = self.t2_reset_cycle(j);
        self.schedule(Event::Timer2Match, at);
    }

    /// T2CON or PR2 is about to change: bring the count up to date.
    pub(crate) fn tmr2_before_change(&mut self) {
        let now = self.cycle;
        self.tmr2_rebase(now);
    }

    /// After a T2CON write (`clear` = the prescaler and postscaler counters
    /// are cleared) or a PR2 write, or waking/sleeping.
    pub(crate) fn tmr2_after_change(&mut self, clear: bool) {
        let now = self.cycle;
        let on = self.regs[addr::T2CON as usize] & 0x04 != 0 && !self.asleep;
        let t = &mut self.p.timer2;
        if clear {
            t.pre = 0;
            t.post_count = 0;
        }
        t.running = on;
        t.base_cycle = t.base_cycle.max(now);
        self.tmr2_reschedule();
    }

    /// An instruction writes TMR2: prescaler and postscaler cleared.
    pub(crate) fn tmr2_write(&mut self, v: u8) {
        let now = self.cycle;
        let t = &mut self.p.timer2;
        t.v0 = v;
        t.pre = 0;
        t.post_count = 0;
        t.base_cycle = now;
        self.regs[addr::TMR2 as usize] = v;
        self.tmr2_reschedule();
    }

    /// The match reset at cycle `at`.
    pub(crate) fn tmr2_match(&mut self, at: u64) {
        // The event falls on a match reset; the postscaler rolled over with
        // it when its count is back at 0.
        let resets = self.tmr2_rebase(at);
        if resets > 0 && self.p.timer2.post_count == 0 {
            self.raise_flag(addr::PIR1, 0x02, at);
        }
        self.pwm_period_start(at);
        self.tmr2_reschedule();
    }

    /// Reset: TMR2 = 00h, counters cleared, T2CON = 00h (timer off).
    pub(crate) fn tmr2_reset(&mut self) {
        self.p.timer2 = Timer2 {
            base_cycle: self.cycle,
            ..Timer2::default()
        };
        self.regs[addr::TMR2 as usize] = 0;
        self.cancel(Event::Timer2Match);
    }
}

/// TMR2, T2CON and PR2.
impl Peripheral for Timer2 {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::TMR2, Path::Handled),
        (addr::T2CON, Path::PlainRead),
        (addr::PR2, Path::PlainRead),
    ];
    const LINKS: &'static [Owner] = &[Owner::ccp];
    fn peek(m: &Mcu, a: u16) -> u8 {
        match a {
            addr::TMR2 => m.tmr2_value(),
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::TMR2 => m.tmr2_write(v),
            _ => {
                m.tmr2_before_change();
                m.store_sfr(a, v);
                m.tmr2_after_change(a == addr::T2CON);
            }
        }
    }
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        m.tmr2_before_change();
        if a == addr::TMR2 {
            // Keep the prescaler/postscaler counts: only the value changes.
            m.p.timer2.v0 = v;
            m.regs[a as usize] = v;
            m.tmr2_reschedule();
        } else {
            m.regs[a as usize] = v & implemented(a);
            m.tmr2_after_change(false);
        }
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.tmr2_reset();
    }
}
