//! Events of a run, each with its instruction cycle and a deterministic
//! one-line text form (the event trace).
//!
//! Line format: `CCCCCCCCCC kind fields…` where `CCCCCCCCCC` is the cycle
//! in 10-digit lower-case hex. Numbers use fixed decimals; strings are
//! quoted with Rust's `{:?}` escaping.

use crate::sim::Outcome;
use crate::stepper::LossReason;
use crate::world::Pose;
use std::fmt;

/// Which stepper.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum Motor {
    /// The drive (rear wheel) stepper.
    Drive,
    /// The steering stepper.
    Steer,
}

impl Motor {
    /// Short name.
    pub fn name(self) -> &'static str {
        match self {
            Motor::Drive => "drive",
            Motor::Steer => "steer",
        }
    }
}

/// One recorded event.
#[derive(Clone, Debug, PartialEq)]
pub struct Event {
    /// Instruction cycle (for step runs: the first step's).
    pub cycle: u64,
    /// What happened.
    pub kind: EventKind,
}

/// What happened.
#[derive(Clone, Debug, PartialEq)]
pub enum EventKind {
    /// A servo pulse whose width differs from the previous accepted one.
    ServoPulse {
        /// Width in µs.
        width_us: f64,
        /// The target angle it sets (degrees, + = right).
        target_deg: f64,
    },
    /// A servo pulse ignored as a glitch.
    ServoIgnored {
        /// Width in µs.
        width_us: f64,
    },
    /// The servo horn reached its target.
    ServoArrived {
        /// Angle (degrees).
        angle_deg: f64,
    },
    /// A run of steps in one direction.
    Steps {
        /// Which motor.
        motor: Motor,
        /// Signed full steps (half-steps / 2).
        steps: f64,
        /// Cycle of the run's last step.
        until: u64,
    },
    /// Steps lost.
    LostSteps {
        /// Which motor.
        motor: Motor,
        /// Full steps lost (half-steps / 2).
        steps: f64,
        /// Why.
        reason: LossReason,
    },
    /// A new sensor output, recorded when the 8-bit value an ideal ADC with
    /// Vref = supply would read from it changes.
    Sensor {
        /// Nearest wall along the beam, if any.
        distance_mm: Option<f64>,
        /// Output voltage.
        volts: f64,
    },
    /// The LCD's visible text changed and then stayed for 20 ms.
    LcdText {
        /// The two visible lines.
        lines: [String; 2],
    },
    /// An LCD strobe was lost because the part was busy.
    LcdLost,
    /// A complete console line.
    UartLine {
        /// The text without the line end.
        text: String,
    },
    /// A console framing error.
    UartFramingError,
    /// The robot's pose (after each console line and at the end).
    Pose {
        /// The pose.
        pose: Pose,
    },
    /// A board device's note (LED on/off, a terminal line, ...).
    Device {
        /// The device's name.
        device: String,
        /// What happened.
        text: String,
    },
    /// The run ended.
    Outcome {
        /// How.
        outcome: Outcome,
    },
}

impl fmt::Display for Event {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{:010x} ", self.cycle)?;
        match &self.kind {
            EventKind::ServoPulse {
                width_us,
                target_deg,
            } => {
                write!(f, "servo-pulse {width_us:.1}us target={target_deg:+.1}")
            }
            EventKind::ServoIgnored { width_us } => write!(f, "servo-ignored {width_us:.1}us"),
            EventKind::ServoArrived { angle_deg } => write!(f, "servo-at {angle_deg:+.1}"),
            EventKind::Steps {
                motor,
                steps,
                until,
            } => {
                write!(f, "steps {} {steps:+.1} until={until:010x}", motor.name())
            }
            EventKind::LostSteps {
                motor,
                steps,
                reason,
            } => {
                write!(f, "lost {} {steps:.1} {}", motor.name(), reason.name())
            }
            EventKind::Sensor { distance_mm, volts } => match distance_mm {
                Some(d) => write!(f, "sensor d={d:.1}mm v={volts:.3}"),
                None => write!(f, "sensor d=none v={volts:.3}"),
            },
            EventKind::LcdText { lines } => write!(f, "lcd {:?} {:?}", lines[0], lines[1]),
            EventKind::LcdLost => write!(f, "lcd-lost"),
            EventKind::UartLine { text } => write!(f, "uart {text:?}"),
            EventKind::UartFramingError => write!(f, "uart-framing-error"),
            EventKind::Pose { pose } => write!(f, "pose {pose}"),
            EventKind::Device { device, text } => write!(f, "dev {device} {text}"),
            EventKind::Outcome { outcome } => write!(f, "outcome {outcome}"),
        }
    }
}
