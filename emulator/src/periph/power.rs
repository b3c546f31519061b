//! Power-up and brown-out (DS39582 §14.4-14.6, Table 14-5, PCON): the
//! power-up timer, the oscillator start-up timer at power-on, brown-out
//! reset against the supply the board applies ([`Mcu::set_supply_voltage`]).
//!
//! | behaviour | fidelity |
//! |---|---|
//! | power-on with [`crate::McuOptions::power_up_timers`]: the chip is held in reset for TPWRT = 72 ms (param. 33 typical; PWRTEN = 0) and then 1024 Tosc of OST (XT/HS/LP; Table 14-5), cycle 0 being the rise of VDD; the first instruction runs at the end | nominal PWRT only (the 28-132 ms spread is not modelled) |
//! | power-on without that option (the default): cycle 0 is the end of the start-up timers, as all earlier picsim runs and the golden traces count | by definition |
//! | BOREN = 1 and VDD below VBOR = 4.0 V (param. D005 typical) for longer than TBOR = 100 µs (param. 35): brown-out reset; registers take their POR/BOR values, PCON.BOR = 0, PCON.POR unchanged, STATUS TO = PD = 1 (Table 14-6) | nominal VBOR and TBOR; no hysteresis (param. D005 gives none for this part); a dip shorter than TBOR resets nothing |
//! | the chip stays in reset while VDD < VBOR, then 72 ms of PWRT and (XT/HS/LP) 1024 Tosc of OST pass before the first instruction (Table 14-5, "Brown-out Reset: 72 ms + 1024 TOSC"); a new dip during them starts over | exact at instruction-cycle resolution |
//! | PCON: POR = 0 at power-on, BOR = 0 at a brown-out; software sets them; MCLR and WDT resets leave them | exact; BOR reads 0 at power-on (its value is unknown, `x`, on silicon) |
//! | VDD below VBOR with BOREN = 0 | the chip runs on (operation below the rated voltage is not modelled); the A/D and CVREF use the new VDD |
//! | while held in reset the core runs nothing; an observer sees the held cycles as `Step::Sleep` records at PC 0 | picsim's reporting choice |

use crate::config::Oscillator;
use crate::mcu::{Mcu, ResetKind};
use crate::periph::{Event, Owner, Path, Peripheral};
use crate::sfr::addr;

/// VBOR, the brown-out trip voltage (DS39582 param. D005, typical).
pub const VBOR_V: f64 = 4.0;
/// TBOR, how long VDD must stay below VBOR for a reset (param. 35, typ.).
pub const TBOR_NS: u64 = 100_000;
/// TPWRT, the power-up timer (param. 33, typical).
pub const TPWRT_NS: u64 = 72_000_000;
/// The oscillator start-up timer in Tcy (1024 Tosc).
pub const OST_TCY: u64 = 256;

/// The supply state.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) enum PowerState {
    /// Running (or VDD fine).
    #[default]
    Running,
    /// VDD fell below VBOR at this cycle; a reset comes after TBOR.
    Dipping,
    /// Held in reset: released at the `Event::PowerUp` deadline, or not
    /// before VDD rises (`release` false).
    Held { kind: ResetKind, release: bool },
}

/// Power state besides PCON.
#[derive(Clone, Debug, Default)]
pub(crate) struct Power {
    pub(crate) state: PowerState,
}

impl Mcu {
    fn ns_cycles(&self, ns: u64) -> u64 {
        (ns * self.cycles_per_second()).div_ceil(1_000_000_000)
    }

    /// The start-up delay after VDD is good: PWRT (when `pwrt`) and the OST
    /// (XT/HS/LP).
    fn startup_cycles(&self, pwrt: bool) -> u64 {
        let p = if pwrt { self.ns_cycles(TPWRT_NS) } else { 0 };
        let o = if self.config.oscillator == Oscillator::Rc {
            0
        } else {
            OST_TCY
        };
        p + o
    }

    /// Apply a reset of `kind` and hold the chip in it: released at the
    /// cycle `release` when given, else when VDD rises above VBOR.
    fn power_hold(&mut self, kind: ResetKind, release: Option<u64>) {
        self.reset(kind);
        // Nothing runs while the chip is held: only the board's drives stay.
        for e in Event::ALL {
            if e != Event::PinDrive {
                self.cancel(e);
            }
        }
        self.asleep = true;
        self.p.power.state = PowerState::Held {
            kind,
            release: release.is_some(),
        };
        if let Some(at) = release {
            self.schedule(Event::PowerUp, at);
        }
        self.next_event = self.cycle;
    }

    /// Power-on with the start-up timers: hold the chip from cycle 0.
    pub(crate) fn power_on_timers(&mut self) {
        let bor_low = self.config.brown_out_reset && self.options.vdd < VBOR_V;
        let delay = self.startup_cycles(self.config.power_up_timer);
        if bor_low {
            self.power_hold(ResetKind::PowerOn, None);
        } else if delay > 0 {
            self.power_hold(ResetKind::PowerOn, Some(self.cycle + delay));
        }
    }

    /// The board changes VDD now (volts). With BOREN, a dip below VBOR
    /// longer than TBOR resets the chip and holds it until VDD is back and
    /// the start-up timers ran out (see the module table).
    pub fn set_supply_voltage(&mut self, volts: f64) {
        self.options.vdd = volts;
        self.analog_inputs_changed();
        if self.p.comparator.on {
            self.cmp_update(self.cycle);
        }
        if !self.config.brown_out_reset {
            return;
        }
        let low = volts < VBOR_V;
        let now = self.cycle;
        match (self.p.power.state, low) {
            (PowerState::Running, true) => {
                self.p.power.state = PowerState::Dipping;
                let at = now + self.ns_cycles(TBOR_NS);
                self.schedule(Event::PowerUp, at);
            }
            (PowerState::Dipping, false) => {
                self.p.power.state = PowerState::Running;
                self.cancel(Event::PowerUp);
            }
            (PowerState::Held { kind, .. }, true) => {
                self.cancel(Event::PowerUp);
                self.p.power.state = PowerState::Held {
                    kind,
                    release: false,
                };
            }
            (PowerState::Held { kind, release }, false) if !release => {
                // A brown-out always runs the PWRT (§14.6: "the Power-up
                // Timer then keeps the device in Reset for TPWRT").
                let pwrt = kind != ResetKind::PowerOn || self.config.power_up_timer;
                let at = now + self.startup_cycles(pwrt);
                self.p.power.state = PowerState::Held {
                    kind,
                    release: true,
                };
                self.schedule(Event::PowerUp, at);
            }
            _ => {}
        }
        self.recompute_next_event();
    }

    /// The supply voltage now.
    pub fn supply_voltage(&self) -> f64 {
        self.options.vdd
    }

    /// True while the chip is held in reset (brown-out, start-up timers).
    pub fn in_reset(&self) -> bool {
        matches!(self.p.power.state, PowerState::Held { .. })
    }

    /// The `Event::PowerUp` deadline: the end of TBOR (a brown-out) or of
    /// the start-up timers (the first instruction).
    pub(crate) fn power_event(&mut self) {
        match self.p.power.state {
            PowerState::Dipping => {
                self.power_hold(ResetKind::BrownOut, None);
            }
            PowerState::Held {
                kind,
                release: true,
            } => {
                // Leave reset: registers and peripherals start from here.
                let pcon = self.regs[addr::PCON as usize];
                self.reset(kind);
                self.regs[addr::PCON as usize] = pcon;
                self.p.power.state = PowerState::Running;
                self.recompute_next_event();
            }
            _ => {}
        }
    }

    /// While held: is a release possible (scheduled, or by the board)?
    pub(crate) fn power_wake_possible(&self) -> bool {
        match self.p.power.state {
            PowerState::Held { release, .. } => release || self.external_inputs,
            _ => false,
        }
    }
}

/// PCON (plain storage; its bits are set by the resets, `mcu/mod.rs`, `Mcu::reset`).
impl Peripheral for Power {
    const SFRS: &'static [(u16, Path)] = &[(addr::PCON, Path::Handled)];
    const LINKS: &'static [Owner] = &[Owner::comparator];
}
