//! The real PIC16F877A behind the board's [`Chip`] interface: put a
//! [`McuChip`] on a [`Bench`](picsim_peripherals::Bench) (a board of
//! generic devices) or in a [`Simulation`](picsim_peripherals::Simulation)
//! (the robot in a maze). Self-contained: no other module of the CLI.

use picsim_emulator::pins::{Pin, PinEdge};
use picsim_emulator::{Mcu, StopReason};
use picsim_peripherals::{Chip, ChipStop};

/// The board's view of why the chip stopped.
pub fn chip_stop(stop: StopReason) -> ChipStop {
    match stop {
        StopReason::CycleLimit => ChipStop::Reached,
        StopReason::PinChange => ChipStop::PinChange,
        other => ChipStop::Halted(other.to_string()),
    }
}

/// One change a board made to the chip's inputs, with the chip's cycle
/// when it was made: what [`replay`] puts into a bare chip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Stimulus {
    /// `schedule_pin_level(pin, level, at)`.
    Scheduled {
        /// The input pin.
        pin: Pin,
        /// The level it is driven to (`None`: released).
        level: Option<bool>,
        /// The cycle the drive takes effect.
        at: u64,
    },
    /// `set_pin_level(pin, level)` at cycle `cycle`.
    Level {
        /// The input pin.
        pin: Pin,
        /// The level it is driven to (`None`: released).
        level: Option<bool>,
        /// The chip's cycle when the board drove it.
        cycle: u64,
    },
    /// `set_pin_voltage(pin, volts)` at cycle `cycle`.
    Voltage {
        /// The analog input pin.
        pin: Pin,
        /// Its voltage.
        volts: f64,
        /// The chip's cycle when the board set it.
        cycle: u64,
    },
    /// The board watched pins (so the chip's inputs can change: SLEEP can
    /// end by a pin) at cycle `cycle`.
    ExternalInputs {
        /// The chip's cycle when the board started watching.
        cycle: u64,
    },
}

/// An [`Mcu`] driven by the simulation loop; optionally logging the
/// board's input changes ([`McuChip::recording`]), or pausing the board's
/// loop at the debugger's marks ([`McuChip::pausing`]). A clone is the
/// whole chip (the debugger's snapshots).
#[derive(Clone, Debug)]
pub struct McuChip(pub Mcu, Option<Vec<Stimulus>>, bool);

impl McuChip {
    /// The chip, not logging; a breakpoint or watchpoint ends the run.
    pub fn new(mcu: Mcu) -> McuChip {
        McuChip(mcu, None, false)
    }

    /// The chip, logging every input change the board makes.
    pub fn recording(mcu: Mcu) -> McuChip {
        McuChip(mcu, Some(Vec::new()), false)
    }

    /// The chip as the debugger runs it on the board: its breakpoint and
    /// watch marks pause the board's loop ([`ChipStop::Paused`]) instead of
    /// ending it.
    pub fn pausing(mcu: Mcu) -> McuChip {
        McuChip(mcu, None, true)
    }

    /// The input changes logged so far (empty when not recording).
    pub fn take_log(&mut self) -> Vec<Stimulus> {
        self.1.as_mut().map(std::mem::take).unwrap_or_default()
    }

    fn log(&mut self, s: Stimulus) {
        if let Some(l) = self.1.as_mut() {
            l.push(s);
        }
    }
}

/// The chip's visible state as bytes (cycle, PC, W, stack depth, every
/// data address as `peek` reads it), for checking that two runs ended in
/// the same place.
pub fn state_bytes(mcu: &Mcu) -> Vec<u8> {
    let mut v = Vec::with_capacity(525);
    v.extend_from_slice(&mcu.cycle().to_le_bytes());
    v.extend_from_slice(&mcu.pc().to_le_bytes());
    v.push(mcu.w());
    v.push(mcu.stack_depth());
    v.extend((0..512u16).map(|a| mcu.peek(a)));
    v
}

/// Run a bare `mcu` to cycle `until` with the input changes a board made
/// (`log`, from [`McuChip::recording`]) and nothing else: scheduled drives
/// are queued at once, the rest applied at the cycle they were made. Since
/// the chip is deterministic, it takes the same path as on the board; what
/// differs is only the board's own cost.
pub fn replay(mcu: &mut Mcu, log: &[Stimulus], until: u64) {
    for s in log {
        if let Stimulus::Scheduled { pin, level, at } = *s {
            mcu.schedule_pin_level(pin, level, at);
        }
    }
    for s in log {
        match *s {
            Stimulus::Scheduled { .. } => continue,
            Stimulus::Level { pin, level, cycle } => {
                mcu.run_until(cycle);
                mcu.set_pin_level(pin, level);
            }
            Stimulus::Voltage { pin, volts, cycle } => {
                mcu.run_until(cycle);
                mcu.set_pin_voltage(pin, volts);
            }
            Stimulus::ExternalInputs { cycle } => {
                mcu.run_until(cycle);
                mcu.set_external_inputs(true);
            }
        }
    }
    mcu.run_until(until);
}

impl Chip for McuChip {
    fn cycle(&self) -> u64 {
        self.0.cycle()
    }

    fn run_until(&mut self, cycle: u64) -> ChipStop {
        match self.0.run_until(cycle) {
            StopReason::Breakpoint(_) | StopReason::Watchpoint if self.2 => ChipStop::Paused,
            stop => chip_stop(stop),
        }
    }

    fn watch_pins(&mut self, pins: &[Pin]) {
        self.0.watch_pins(pins);
        // The board drives inputs (the sensor), so SLEEP can still end.
        self.0.set_external_inputs(true);
        let cycle = self.0.cycle();
        self.log(Stimulus::ExternalInputs { cycle });
    }

    fn unwatch_pins(&mut self, pins: &[Pin]) {
        self.0.unwatch_pins(pins);
    }

    fn watch_pins_delayed(&mut self, pins: &[Pin], delay: u64) {
        self.0.watch_pins_delayed(pins, delay);
    }

    fn take_edges(&mut self, out: &mut Vec<PinEdge>) {
        self.0.take_edges(out);
    }

    fn pin_driven(&self, pin: Pin) -> Option<bool> {
        self.0.pin_driven(pin)
    }

    fn set_pin_level(&mut self, pin: Pin, level: Option<bool>) {
        self.0.set_pin_level(pin, level);
        let cycle = self.0.cycle();
        self.log(Stimulus::Level { pin, level, cycle });
    }

    fn set_pin_voltage(&mut self, pin: Pin, volts: f64) {
        self.0.set_pin_voltage(pin, volts);
        let cycle = self.0.cycle();
        self.log(Stimulus::Voltage { pin, volts, cycle });
    }
    fn set_supply_voltage(&mut self, volts: f64) {
        self.0.set_supply_voltage(volts);
    }

    fn schedule_pin_level(&mut self, pin: Pin, level: Option<bool>, at: u64) {
        self.0.schedule_pin_level(pin, level, at);
        self.log(Stimulus::Scheduled { pin, level, at });
    }

    fn pin_level(&self, pin: Pin) -> bool {
        self.0.pin_level(pin)
    }
}
