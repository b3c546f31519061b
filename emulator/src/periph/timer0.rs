//! Timer0 (DS39582 §5): the 8-bit TMR0 with the prescaler it shares with the
//! watchdog.
//!
//! | behaviour | fidelity |
//! |---|---|
//! | internal clock (Fosc/4), 8-bit count, T0IF on FFh→00h | exact, lazy (computed on read) |
//! | prescaler 1:2..1:256 (PSA = 0) or 1:1 (PSA = 1) | exact |
//! | write to TMR0: prescaler cleared, increment inhibited for 2 cycles | exact (reads at +1, +2 give the value written) |
//! | change of PS2:PS0 with the prescaler on Timer0: TMR0 and the 8-bit prescaler counter kept, only the tap moves (Fig. 5-1: an 8-bit counter and an 8-to-1 MUX; §5.3 names TMR0 writes and CLRWDT as what clears it, not OPTION writes) | exact for the count; an extra TMR0 increment from a glitch of the MUX output at the switch is not modelled (the datasheet says nothing of it) |
//! | change of PSA or T0CS: TMR0 kept; the prescaler count starts from 0 on Timer0 after PSA 1→0 (it counted for the WDT; the datasheet's switching sequence clears it with CLRWDT anyway) | exact for the count; the recommended switching sequences are not checked |
//! | T0CKI (RA4) external clock, edge select T0SE | counted on the board's pin edges; the 2-Tosc synchroniser delay is not modelled |
//! | SLEEP | internal clock stops; counting resumes on wake-up |
//! | prescaler shared with the WDT (PSA = 1: the WDT gets 1:2^PS, Timer0 1:1; CLRWDT/SLEEP clear it) | exact, see `wdt.rs` |

use crate::mcu::{intcon, Mcu, ResetKind};
use crate::periph::{Event, Owner, Path, Peripheral};
use crate::sfr::addr;

/// Lazy Timer0 state: at `base_cycle` the count (TMR0 << shift | prescaler)
/// was `base_ticks`, and it has advanced one tick per cycle since (when the
/// clock is internal and the core is awake).
#[derive(Clone, Debug, Default)]
pub(crate) struct Timer0 {
    base_cycle: u64,
    base_ticks: u64,
    /// The whole 8-bit prescaler counter at `base_cycle` (its low `shift`
    /// bits are also the low bits of `base_ticks`; the rest decide when the
    /// next TMR0 increment comes after a ratio change). It advances with
    /// the ticks.
    base_presc: u8,
    /// log2 of the prescale ratio applied to TMR0 (0 when PSA = 1).
    shift: u32,
    /// Counting from the instruction clock (T0CS = 0 and awake).
    running: bool,
}

impl Timer0 {
    fn ticks_at(&self, now: u64) -> u64 {
        if self.running && now > self.base_cycle {
            self.base_ticks + (now - self.base_cycle)
        } else {
            self.base_ticks
        }
    }

    /// The 8-bit prescaler counter at `now`.
    fn presc_at(&self, now: u64) -> u8 {
        self.base_presc
            .wrapping_add(self.ticks_at(now).wrapping_sub(self.base_ticks) as u8)
    }
}

/// Prescaler shift from OPTION_REG: PSA = 1 gives 1:1, else 1:2^(PS+1).
fn shift_of(option: u8) -> u32 {
    if option & 0x08 != 0 {
        0
    } else {
        (option & 7) as u32 + 1
    }
}

impl Mcu {
    /// TMR0 as read at the current cycle.
    pub(crate) fn tmr0_value(&self) -> u8 {
        let t = &self.p.timer0;
        ((t.ticks_at(self.cycle) >> t.shift) & 0xFF) as u8
    }

    fn tmr0_rebase(&mut self, now: u64) {
        let t = &mut self.p.timer0;
        t.base_presc = t.presc_at(now);
        t.base_ticks = t.ticks_at(now) & ((256u64 << t.shift) - 1);
        t.base_cycle = t.base_cycle.max(now);
    }

    fn tmr0_reschedule(&mut self) {
        let now = self.cycle;
        self.tmr0_schedule_after(now);
    }

    /// Schedule the first overflow strictly after cycle `after`.
    fn tmr0_schedule_after(&mut self, after: u64) {
        let t = &self.p.timer0;
        if !t.running {
            self.cancel(Event::Timer0Overflow);
            return;
        }
        let period = 256u64 << t.shift;
        let at = if t.base_cycle > after {
            t.base_cycle + (period - t.base_ticks % period)
        } else {
            after + (period - t.ticks_at(after) % period)
        };
        self.schedule(Event::Timer0Overflow, at);
    }

    /// An instruction writes TMR0: the prescaler is cleared and counting
    /// resumes two cycles later.
    pub(crate) fn tmr0_write(&mut self, v: u8) {
        let now = self.cycle;
        self.tmr0_set(v, now + 2);
    }

    /// Set the count to `v` with the prescaler cleared, counting from `from`.
    pub(crate) fn tmr0_set(&mut self, v: u8, from: u64) {
        let t = &mut self.p.timer0;
        t.base_ticks = (v as u64) << t.shift;
        t.base_presc = 0;
        t.base_cycle = from;
        self.tmr0_reschedule();
    }

    /// OPTION_REG changed from `old` to `new`.
    pub(crate) fn option_changed(&mut self, old: u8, new: u8) {
        self.wdt_option_changed(old, new);
        let now = self.cycle;
        self.tmr0_rebase(now);
        let t = &mut self.p.timer0;
        let ns = shift_of(new);
        if ns != t.shift {
            let value = t.base_ticks >> t.shift;
            if t.shift > 0 && ns > 0 {
                // A new tap on the same counter (Fig. 5-1).
                t.base_ticks = value << ns | (t.base_presc as u64 & ((1 << ns) - 1));
            } else {
                // The prescaler moves between Timer0 and the WDT.
                t.base_ticks = value << ns;
                t.base_presc = 0;
            }
            t.shift = ns;
        }
        t.running = new & 0x20 == 0 && !self.asleep;
        if t.base_cycle < now {
            t.base_cycle = now;
        }
        self.tmr0_reschedule();
        self.port_config_changed();
    }

    /// Reset: TMR0 keeps its value on MCLR (the table's `u`); the prescaler
    /// follows OPTION_REG = 0xFF (assigned to the WDT, T0CKI clock).
    pub(crate) fn tmr0_reset(&mut self, now: u64) {
        let v = self.regs[addr::TMR0 as usize];
        let option = self.regs[addr::OPTION_REG as usize];
        let t = &mut self.p.timer0;
        t.shift = shift_of(option);
        t.base_ticks = (v as u64) << t.shift;
        t.base_presc = 0;
        t.base_cycle = now;
        t.running = option & 0x20 == 0;
        self.tmr0_reschedule();
    }

    /// The overflow event.
    pub(crate) fn tmr0_overflow(&mut self, at: u64) {
        self.raise_flag(addr::INTCON, intcon::T0IF, at);
        self.tmr0_schedule_after(at);
    }

    /// Freeze (entering SLEEP) or resume (waking) the internal clock.
    pub(crate) fn tmr0_set_awake(&mut self, awake: bool) {
        let now = self.cycle;
        self.tmr0_rebase(now);
        let internal = self.regs[addr::OPTION_REG as usize] & 0x20 == 0;
        self.p.timer0.running = awake && internal;
        self.p.timer0.base_cycle = now;
        self.tmr0_reschedule();
    }

    /// A qualifying T0CKI edge (external clock mode).
    pub(crate) fn tmr0_external_edge(&mut self) {
        let now = self.cycle;
        let t = &mut self.p.timer0;
        if t.running {
            return;
        }
        let period = 256u64 << t.shift;
        t.base_ticks += 1;
        if t.base_ticks >= period {
            t.base_ticks -= period;
            self.raise_flag(addr::INTCON, intcon::T0IF, now);
        }
    }
}

/// TMR0 and OPTION_REG (the prescaler assignment, shared with the WDT:
/// `Mcu::option_changed` tells `wdt.rs`).
impl Peripheral for Timer0 {
    const SFRS: &'static [(u16, Path)] = &[
        (addr::TMR0, Path::Handled),
        (addr::OPTION_REG, Path::PlainRead),
    ];
    const LINKS: &'static [Owner] = &[Owner::ports, Owner::wdt];
    fn peek(m: &Mcu, a: u16) -> u8 {
        match a {
            addr::TMR0 => m.tmr0_value(),
            _ => m.stored_sfr(a),
        }
    }
    fn write(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::TMR0 => m.tmr0_write(v),
            _ => Self::poke(m, a, v),
        }
    }
    fn poke(m: &mut Mcu, a: u16, v: u8) {
        match a {
            addr::TMR0 => m.tmr0_set(v, m.cycle),
            _ => {
                let old = m.regs[a as usize];
                m.regs[a as usize] = v;
                m.option_changed(old, v);
            }
        }
    }
    fn reset(m: &mut Mcu, _kind: ResetKind) {
        m.tmr0_reset(m.cycle);
    }
}
