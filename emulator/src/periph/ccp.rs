//! CCP1 and CCP2 (DS39582 §8): capture, compare and PWM. CCP1 is on RC2,
//! CCP2 on RC1.
//!
//! | behaviour | fidelity |
//! |---|---|
//! | capture (modes 0100-0111: every falling, every rising, every 4th, every 16th rising edge): CCPRx = TMR1, CCPxIF | exact at instruction-cycle resolution (the pin edge's cycle); the capture prescaler counter is cleared when the mode changes |
//! | compare (1000 set / 1001 clear output on match, 1010 interrupt only, 1011 special event trigger): on the Timer1 increment into CCPRx | exact, scheduled from the lazy Timer1 |
//! | compare output: mode 1000 starts low, mode 1001 starts high when selected; CCPxCON = 0 forces the output latch low and gives the pin back to PORTC | picsim's reading of §8.4 (the datasheet names only the clear-to-low) |
//! | special event trigger: TMR1 reset (see `timer1.rs`); CCP2 also sets GO and starts an A/D conversion when ADON = 1 | exact |
//! | writing CCPRx or TMR1 to a value equal to the other | no match (a match is an increment into CCPRx) |
//! | PWM (11xx): period (PR2 + 1)·4·Tosc·prescale; duty CCPRxL:CCPxCON<5:4> in Tosc·prescale, latched into CCPRxH (read-only) at the period start | exact |
//! | PWM pin edges: rising at the Timer2 match reset, falling at period start + floor(duty·prescale / 4) instruction cycles (the Tosc edge lies inside that cycle); duty 0 or a pulse shorter than one Tcy: low; duty ≥ period: stays high | Tosc resolution rounded down to the instruction cycle |
//! | PWM or compare output reaches the pin only while TRISC bit = 0 | exact |
//! | PR2 or duty changed in mid-period | the falling edge of the running period keeps its latched time |
//! | Timer1 in asynchronous counter mode with compare/capture (§8: does not work) | not checked: works as if synchronised |

use crate::mcu::{Mcu, ResetKind};
use crate::periph::{implemented, Event, Owner, Path, Peripheral};
use crate::pins::{Pin, Port};
use crate::sfr::addr;

/// State of one CCP module besides its SFRs.
#[derive(Clone, Debug, Default)]
pub(crate) struct Ccp {
    /// Qualifying edges counted by the capture prescaler.
    pub(crate) capture_edges: u32,
    /// The compare/PWM output latch.
    pub(crate) out: bool,
    /// The duty cycle latched at the last PWM period start.
    pub(crate) duty: u16,
    /// Cycles left of a PWM high time frozen by SLEEP.
    pub(crate) frozen_fall: Option<u64>,
}

fn con_addr(n: usize) -> u16 {
    if n == 0 {
        addr::CCP1CON
    } else {
        addr::CCP2CON
    }
}

fn ccpr_l(n: usize) -> u16 {
    if n == 0 {
        addr::CCPR1L
    } else {
        addr::CCPR2L
    }
}

/// The pin of CCPn (RC2 for CCP1, RC1 for CCP2).
pub(crate) fn ccp_pin(n: usize) -> Pin {
    Pin {
        port: Port::C,
        bit: if n == 0 { 2 } else { 1 },
    }
}

impl Mcu {
    fn ccp_mode(&self, n: usize) -> u8 {
        self.regs[con_addr(n) as usize] & 0x0F
    }

    /// CCPRx (16 bits).
    pub(crate) fn ccpr(&self, n: usize) -> u16 {
        let l = ccpr_l(n) as usize;
        u16::from_le_bytes([self.regs[l], self.regs[l + 1]])
    }

    /// CCPn is in a compare mode.
    pub(crate) fn ccp_compare_active(&self, n: usize) -> bool {
        (8..=11).contains(&self.ccp_mode(n))
    }

    /// Either CCP is in PWM mode.
    pub(crate) fn pwm_active(&self) -> bool {
        self.ccp_mode(0) >= 12 || self.ccp_mode(1) >= 12
    }

    fn ccp_set_out(&mut self, n: usize, level: bool, at: u64) {
        self.p.ccp[n].out = level;
        self.set_periph_data_at(ccp_pin(n), Some(level), at);
    }

    /// An instruction writes CCPxCON.
    pub(crate) fn ccp_con_write(&mut self, n: usize, v: u8) {
        let now = self.cycle;
        let old = self.ccp_mode(n);
        self.store_sfr(con_addr(n), v);
        let new = self.ccp_mode(n);
        if old != new {
            self.p.ccp[n].capture_edges = 0;
            let fall = if n == 0 {
                Event::Pwm1Fall
            } else {
                Event::Pwm2Fall
            };
            self.cancel(fall);
            match new {
                8 | 12..=15 => self.ccp_set_out(n, false, now),
                9 => self.ccp_set_out(n, true, now),
                _ => {
                    self.p.ccp[n].out = false;
                    self.set_periph_data_at(ccp_pin(n), None, now);
                }
            }
        }
        let now = self.cycle;
        self.tmr1_rebase_at(now);
        self.tmr1_reschedule();
        self.tmr2_before_change();
        self.tmr2_reschedule();
    }

    /// An instruction writes CCPRxL (`high` = false) or CCPRxH.
    pub(crate) fn ccpr_write(&mut self, n: usize, high: bool, v: u8) {
        if high && self.ccp_mode(n) >= 12 {
            return; // CCPRxH is the read-only duty latch in PWM mode
        }
        self.regs[(ccpr_l(n) + high as u16) as usize] = v;
        if self.ccp_compare_active(n) {
            let now = self.cycle;
            self.tmr1_rebase_at(now);
            self.tmr1_reschedule();
        }
    }

    /// The compare match of CCPn at cycle `at`.
    pub(crate) fn ccp_match(&mut self, n: usize, at: u64) {
        if n == 0 {
            self.raise_flag(addr::PIR1, 0x04, at);
        } else {
            self.raise_flag(addr::PIR2, 0x01, at);
        }
        match self.ccp_mode(n) {
            8 => self.ccp_set_out(n, true, at),
            9 => self.ccp_set_out(n, false, at),
            11 => {
                self.tmr1_special_reset(at);
                if n == 1 && self.regs[addr::ADCON0 as usize] & 0x05 == 0x01 {
                    self.regs[addr::ADCON0 as usize] |= 0x04;
                    self.adc_start(at);
                }
                return;
            }
            _ => {}
        }
        self.tmr1_rebase_at(at);
        self.tmr1_reschedule();
    }

    /// A Timer2 match reset at `at` starts a PWM period.
    pub(crate) fn pwm_period_start(&mut self, at: u64) {
        let g = self.t2_geom();
        for n in 0..2 {
            if self.ccp_mode(n) < 12 {
                continue;
            }
            let l = self.regs[ccpr_l(n) as usize];
            let duty = ((l as u16) << 2) | ((self.regs[con_addr(n) as usize] >> 4) & 3) as u16;
            self.regs[(ccpr_l(n) + 1) as usize] = l;
            self.p.ccp[n].duty = duty;
            let fall_ev = if n == 0 {
                Event::Pwm1Fall
            } else {
                Event::Pwm2Fall
            };
            let fall = duty as u64 * g.k / 4;
            if duty as u64 >= 4 * g.p {
                self.cancel(fall_ev);
                self.ccp_set_out(n, true, at);
            } else if fall == 0 {
                self.cancel(fall_ev);
                self.ccp_set_out(n, false, at);
            } else {
                self.ccp_set_out(n, true, at);
                self.schedule(fall_ev, at + fall);
            }
        }
    }

    /// The PWM output of CCPn falls at `at`.
    pub(crate) fn pwm_fall(&mut self, n: usize, at: u64) {
        if self.ccp_mode(n) >= 12 {
            self.ccp_set_out(n, false, at);
        }
    }

    /// A level change of the CCPn pin (capture input); the flag is visible
    /// from cycle `seen`.
    pub(crate) fn ccp_pin_edge(&mut self, n: usize, rising: bool, seen: u64) {
        let mode = self.ccp_mode(n);
        let every = match (mode, rising) {
            (4, false) | (5, true) => 1,
            (6, true) => 4,
            (7, true) => 16,
            _ => return,
        };
        let c = &mut self.p.ccp[n];
        c.capture_edges += 1;
        if c.capture_edges < every {
            return;
        }
        c.capture_edges = 0;
        let v = self.tmr1_value();
        let l = ccpr_l(n) as usize;
        self.regs[l] = v as u8;
        self.regs[l + 1] = (v >> 8) as u8;
        if n == 0 {
            self.raise_flag(addr::PIR1, 0x04, seen);
        } else {
            self.raise_flag(addr::PIR2, 0x01, seen);
        }
    }

    /// SLEEP stops Timer2: a PWM output holds its level; the rest of a high
    /// time resumes on wake-up.
    pub(crate) fn pwm_set_awake(&mut self, awake: bool) {
        let now = self.cycle;
        for n in 0..2 {
            let ev = if n == 0 {
                Event::Pwm1Fall
            } else {
                Event::Pwm2Fall
            };
            if awake {
                if let Some(left) = self.p.ccp[n].frozen_fall.take() {
                    self.schedule(ev, now + left);
                }
            } else {
                let d = self.deadlines[ev as usize];
                if d != u64::MAX {
                    self.p.ccp[n].frozen_fall = Some(d.saturating_sub(now));
                    self.cancel(ev);
                }
            }
        }
    }

    /// Reset: both modules off (CCPxCON = 0), pins back to PORTC.
    pub(crate) fn ccp_reset(&mut self) {
        let now = self.cycle;
        for n in 0..2 {
            self.p.ccp[n] = Ccp::default();
            self.set_periph_data_at(ccp_pin(n), None, now);
        }
        self.cancel(Event::Pwm1Fall);
        self.cancel(Event::Pwm2Fall);
    }
}

/// CCPR1L/H, CCP1CON, CCPR2L/H, CCP2CON. Links: TMR1 (capture, compare,
/// special event reset), TMR2 (PWM period and duty), the A/D (CCP2's
/// special event starts a conversion).
impl Peripheral for [Ccp; 2] {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::CCPR1L, Path::PlainRead),
        (addr::CCPR1H, Path::PlainRead),
        (addr::CCP1CON, Path::PlainRead),
        (addr::CCPR2L, Path::PlainRead),
        (addr::CCPR2H, Path::PlainRead),
        (addr::CCP2CON, Path::PlainRead),
    ];
    const LINKS: &'static [Owner] = &[Owner::adc, Owner::ports, Owner::timer1, Owner::timer2];
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::CCPR1L => m.ccpr_write(0, false, v),
            addr::CCPR1H => m.ccpr_write(0, true, v),
            addr::CCP1CON => m.ccp_con_write(0, v),
            addr::CCPR2L => m.ccpr_write(1, false, v),
            addr::CCPR2H => m.ccpr_write(1, true, v),
            _ => m.ccp_con_write(1, v),
        }
    }
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        let now = m.cycle;
        m.regs[a as usize] = v & implemented(a);
        m.tmr1_rebase_at(now);
        m.tmr1_reschedule();
        m.tmr2_before_change();
        m.tmr2_reschedule();
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.ccp_reset();
    }
}
