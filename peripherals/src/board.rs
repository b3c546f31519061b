//! The board: which device pin goes to which MCU pin (as data), plus the
//! robot's geometry and motor parameters, with a small text format.
//!
//! # Board file format
//!
//! Plain text, one `key = value` per line, grouped under `[section]`
//! headers; `#` starts a comment; blank lines are ignored; keys not given
//! keep the default ([`Board::default`], the paper's robot). Pins use the
//! datasheet names (`RA0`, `rc2`); four-pin lists are separated by spaces.
//! The full list of sections and keys, with units and defaults, is in
//! `peripherals/BOARD.md`. Example:
//!
//! ```text
//! [wiring]
//! servo = RC1          # servo signal moved to RC1
//! [robot]
//! wheelbase_mm = 120
//! [console]
//! baud = 19200
//! ```
//!
//! Errors ([`BoardError`]) name the file, the line and the field.

use crate::device::Device;
use crate::devices::ir_ranger::Ranger;
use crate::devices::lcd::LcdModule;
use crate::devices::servo::ScanServo;
use crate::devices::stepper::{Load, StepperMotor};
use crate::devices::uart::Terminal;
use crate::devices::Env;
use crate::world::Footprint;
use picsim_emulator::pins::Pin;
use std::path::Path;
use thiserror::Error;

/// Device pin → MCU pin wiring.
#[derive(Clone, Debug, PartialEq)]
pub struct Wiring {
    /// IR ranger output → analog input (default RA0/AN0).
    pub sensor: Pin,
    /// Servo signal ← (default RC2).
    pub servo: Pin,
    /// Drive stepper coils A–D via ULN2003, pin high = coil on (RB0–RB3).
    pub drive: [Pin; 4],
    /// Steering stepper coils A–D (RB4–RB7).
    pub steer: [Pin; 4],
    /// LCD D4–D7 (RD4–RD7).
    pub lcd_data: [Pin; 4],
    /// LCD RS (RE0).
    pub lcd_rs: Pin,
    /// LCD E (RE1). R/W is tied low.
    pub lcd_e: Pin,
    /// Console receive line ← chip TX (RC6).
    pub console_tx: Pin,
}

/// Robot geometry (mm).
#[derive(Clone, Debug, PartialEq)]
pub struct RobotGeometry {
    /// Rear axle to steered front wheel.
    pub wheelbase_mm: f64,
    /// Outline rectangle.
    pub footprint: Footprint,
    /// Servo axis (the sensor's beam origin), ahead of the rear axle.
    pub sensor_forward_mm: f64,
    /// Servo axis, left of the centre line.
    pub sensor_left_mm: f64,
}

/// Drive stepper parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct DriveParams {
    /// Full steps for `travel_mm` (paper 5.1: 1,400 steps = 6 in).
    pub travel_steps: f64,
    /// Distance for `travel_steps` (152.4 mm).
    pub travel_mm: f64,
    /// Highest full-step rate the rotor follows (steps/s).
    pub max_rate: f64,
}

impl DriveParams {
    /// Rear-wheel travel per full step (mm).
    pub fn mm_per_step(&self) -> f64 {
        self.travel_mm / self.travel_steps
    }
}

/// Steering stepper parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct SteerParams {
    /// Full steps per revolution of the output shaft.
    pub steps_per_rev: f64,
    /// Mechanical limit either side (degrees).
    pub limit_deg: f64,
    /// Highest full-step rate the rotor follows (steps/s).
    pub max_rate: f64,
}

impl SteerParams {
    /// Full steps per degree of steering.
    pub fn steps_per_degree(&self) -> f64 {
        self.steps_per_rev / 360.0
    }
}

/// Scan servo parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct ServoParams {
    /// Pulse width for −90° (µs).
    pub min_pulse_us: f64,
    /// Pulse width for +90° (µs).
    pub max_pulse_us: f64,
    /// Slew rate (degrees per second).
    pub deg_per_s: f64,
    /// Pulses shorter than this are glitches and ignored (µs).
    pub ignore_below_us: f64,
    /// Pulses longer than this are ignored (µs).
    pub ignore_above_us: f64,
}

/// IR ranger parameters.
#[derive(Clone, Debug, PartialEq)]
pub struct SensorParams {
    /// Measurement period (ms), datasheet 38.3 ± 9.6.
    pub period_ms: f64,
    /// Uniform jitter of each period, ± (ms); 0 = exact.
    pub jitter_ms: f64,
    /// Gaussian output noise, standard deviation (mV); 0 = none.
    pub noise_mv: f64,
    /// Rays across the beam (odd is symmetric).
    pub rays: u32,
    /// Total beam width (degrees).
    pub beam_deg: f64,
}

/// The whole board.
#[derive(Clone, Debug, PartialEq)]
pub struct Board {
    /// Pin wiring.
    pub wiring: Wiring,
    /// Oscillator (Hz); instruction cycles per second = clock_hz / 4.
    pub clock_hz: f64,
    /// Supply voltage (V).
    pub supply_v: f64,
    /// Geometry.
    pub robot: RobotGeometry,
    /// Drive stepper.
    pub drive: DriveParams,
    /// Steering stepper.
    pub steer: SteerParams,
    /// Scan servo.
    pub servo: ServoParams,
    /// IR ranger.
    pub sensor: SensorParams,
    /// Console baud rate (8N1).
    pub baud: f64,
    /// Simulated-time limit (s).
    pub max_time_s: f64,
    /// No drive step for this long ends the run as stalled (s).
    pub stall_s: f64,
}

fn pin(s: &str) -> Pin {
    Pin::parse(s).expect("valid default pin")
}

impl Default for Board {
    /// The paper's robot on its documented default wiring.
    fn default() -> Self {
        Board {
            wiring: Wiring {
                sensor: pin("RA0"),
                servo: pin("RC2"),
                drive: [pin("RB0"), pin("RB1"), pin("RB2"), pin("RB3")],
                steer: [pin("RB4"), pin("RB5"), pin("RB6"), pin("RB7")],
                lcd_data: [pin("RD4"), pin("RD5"), pin("RD6"), pin("RD7")],
                lcd_rs: pin("RE0"),
                lcd_e: pin("RE1"),
                console_tx: pin("RC6"),
            },
            clock_hz: 20_000_000.0,
            supply_v: 5.0,
            robot: RobotGeometry {
                wheelbase_mm: 100.0,
                footprint: Footprint {
                    length: 140.0,
                    width: 100.0,
                    rear_overhang: 25.0,
                },
                sensor_forward_mm: 80.0,
                sensor_left_mm: 0.0,
            },
            drive: DriveParams {
                travel_steps: 1400.0,
                travel_mm: 152.4,
                max_rate: 500.0,
            },
            steer: SteerParams {
                steps_per_rev: 2048.0,
                limit_deg: 70.0,
                max_rate: 500.0,
            },
            servo: ServoParams {
                min_pulse_us: 500.0,
                max_pulse_us: 2500.0,
                deg_per_s: 600.0,
                ignore_below_us: 300.0,
                ignore_above_us: 3000.0,
            },
            sensor: SensorParams {
                period_ms: 38.3,
                jitter_ms: 0.0,
                noise_mv: 0.0,
                rays: 5,
                beam_deg: 4.0,
            },
            baud: 9600.0,
            max_time_s: 300.0,
            stall_s: 30.0,
        }
    }
}

/// A bad board file.
#[derive(Debug, Error, PartialEq)]
pub enum BoardError {
    /// The file could not be read.
    #[error("{file}: {message}")]
    Io {
        /// File name.
        file: String,
        /// OS error text.
        message: String,
    },
    /// A line or value that does not parse or is out of range.
    #[error("{file}:{line}: {field}: {message}")]
    Syntax {
        /// File name.
        file: String,
        /// 1-based line.
        line: usize,
        /// `section.key` (or the offending text).
        field: String,
        /// What is wrong.
        message: String,
    },
}

impl Board {
    /// Instruction cycles per second (`clock_hz / 4`).
    pub fn cycles_per_second(&self) -> f64 {
        self.clock_hz / 4.0
    }

    /// Seconds → instruction cycles (rounded to nearest).
    pub fn cycles(&self, seconds: f64) -> u64 {
        (seconds * self.cycles_per_second()).round().max(0.0) as u64
    }

    /// Read and parse a board file.
    pub fn load(path: &Path) -> Result<Board, BoardError> {
        let file = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|e| BoardError::Io {
            file: file.clone(),
            message: e.to_string(),
        })?;
        Board::parse(&file, &text)
    }

    /// Parse board text; `file` names it in errors. Starts from the default
    /// board and applies each key.
    pub fn parse(file: &str, text: &str) -> Result<Board, BoardError> {
        let mut b = Board::default();
        let mut section = String::new();
        let mut pin_lines: Vec<(Pin, usize, String)> = Vec::new();
        let mut pulse_line = (0, String::from("servo.min_pulse_us"));
        for (i, raw) in text.lines().enumerate() {
            let line_no = i + 1;
            let line = raw.split('#').next().unwrap_or("").trim();
            if line.is_empty() {
                continue;
            }
            let err = |field: &str, message: String| BoardError::Syntax {
                file: file.to_string(),
                line: line_no,
                field: field.to_string(),
                message,
            };
            if let Some(rest) = line.strip_prefix('[') {
                let name = rest
                    .strip_suffix(']')
                    .ok_or_else(|| err(line, "section header needs a closing ']'".into()))?
                    .trim();
                if !SECTIONS.contains(&name) {
                    return Err(err(
                        name,
                        format!("unknown section (known: {})", SECTIONS.join(", ")),
                    ));
                }
                section = name.to_string();
                continue;
            }
            let (key, value) = line
                .split_once('=')
                .ok_or_else(|| err(line, "expected `key = value`".into()))?;
            let (key, value) = (key.trim(), value.trim());
            let field = format!("{section}.{key}");
            let num = |lo: f64, hi: f64| -> Result<f64, BoardError> {
                let v: f64 = value
                    .parse()
                    .map_err(|_| err(&field, format!("`{value}` is not a number")))?;
                if !(lo..=hi).contains(&v) {
                    return Err(err(&field, format!("{v} is outside {lo}..={hi}")));
                }
                Ok(v)
            };
            let one_pin = || -> Result<Pin, BoardError> {
                Pin::parse(value)
                    .ok_or_else(|| err(&field, format!("`{value}` is not a pin (RA0..RE2)")))
            };
            let four_pins = || -> Result<[Pin; 4], BoardError> {
                let ps: Vec<&str> = value.split_whitespace().collect();
                if ps.len() != 4 {
                    return Err(err(&field, format!("expected 4 pins, got {}", ps.len())));
                }
                let mut out = [pin("RA0"); 4];
                for (o, p) in out.iter_mut().zip(ps) {
                    *o = Pin::parse(p).ok_or_else(|| err(&field, format!("`{p}` is not a pin")))?;
                }
                Ok(out)
            };
            match (section.as_str(), key) {
                ("wiring", "sensor") => b.wiring.sensor = one_pin()?,
                ("wiring", "servo") => b.wiring.servo = one_pin()?,
                ("wiring", "drive") => b.wiring.drive = four_pins()?,
                ("wiring", "steer") => b.wiring.steer = four_pins()?,
                ("wiring", "lcd_data") => b.wiring.lcd_data = four_pins()?,
                ("wiring", "lcd_rs") => b.wiring.lcd_rs = one_pin()?,
                ("wiring", "lcd_e") => b.wiring.lcd_e = one_pin()?,
                ("wiring", "console_tx") => b.wiring.console_tx = one_pin()?,
                ("chip", "clock_hz") => b.clock_hz = num(32_768.0, 20_000_000.0)?,
                ("chip", "supply_v") => b.supply_v = num(2.0, 5.5)?,
                ("robot", "wheelbase_mm") => b.robot.wheelbase_mm = num(1.0, 10_000.0)?,
                ("robot", "length_mm") => b.robot.footprint.length = num(1.0, 10_000.0)?,
                ("robot", "width_mm") => b.robot.footprint.width = num(1.0, 10_000.0)?,
                ("robot", "rear_overhang_mm") => {
                    b.robot.footprint.rear_overhang = num(0.0, 10_000.0)?
                }
                ("robot", "sensor_forward_mm") => {
                    b.robot.sensor_forward_mm = num(-10_000.0, 10_000.0)?
                }
                ("robot", "sensor_left_mm") => b.robot.sensor_left_mm = num(-10_000.0, 10_000.0)?,
                ("drive", "travel_steps") => b.drive.travel_steps = num(1.0, 1e9)?,
                ("drive", "travel_mm") => b.drive.travel_mm = num(1e-6, 1e9)?,
                ("drive", "max_rate") => b.drive.max_rate = num(1.0, 1e6)?,
                ("steer", "steps_per_rev") => b.steer.steps_per_rev = num(1.0, 1e9)?,
                ("steer", "limit_deg") => b.steer.limit_deg = num(0.0, 89.0)?,
                ("steer", "max_rate") => b.steer.max_rate = num(1.0, 1e6)?,
                ("servo", "min_pulse_us") => b.servo.min_pulse_us = num(1.0, 1e5)?,
                ("servo", "max_pulse_us") => b.servo.max_pulse_us = num(1.0, 1e5)?,
                ("servo", "deg_per_s") => b.servo.deg_per_s = num(1e-3, 1e6)?,
                ("servo", "ignore_below_us") => b.servo.ignore_below_us = num(0.0, 1e5)?,
                ("servo", "ignore_above_us") => b.servo.ignore_above_us = num(0.0, 1e6)?,
                ("sensor", "period_ms") => b.sensor.period_ms = num(0.01, 1e4)?,
                ("sensor", "jitter_ms") => b.sensor.jitter_ms = num(0.0, 1e3)?,
                ("sensor", "noise_mv") => b.sensor.noise_mv = num(0.0, 1e4)?,
                ("sensor", "rays") => b.sensor.rays = num(1.0, 99.0)? as u32,
                ("sensor", "beam_deg") => b.sensor.beam_deg = num(0.0, 90.0)?,
                ("console", "baud") => b.baud = num(50.0, 1_250_000.0)?,
                ("sim", "max_time_s") => b.max_time_s = num(0.0, 1e7)?,
                ("sim", "stall_s") => b.stall_s = num(0.0, 1e7)?,
                ("", _) => return Err(err(&field, "key before any [section]".into())),
                _ => return Err(err(&field, "unknown key (see BOARD.md)".into())),
            }
            if section == "servo" && key.ends_with("_pulse_us") {
                pulse_line = (line_no, field.clone());
            }
            if section == "wiring" {
                pin_lines.retain(|(_, _, f)| *f != field);
                let pins: Vec<Pin> = match key {
                    "drive" => b.wiring.drive.to_vec(),
                    "steer" => b.wiring.steer.to_vec(),
                    "lcd_data" => b.wiring.lcd_data.to_vec(),
                    _ => vec![one_pin()?],
                };
                for p in pins {
                    pin_lines.push((p, line_no, field.clone()));
                }
            }
        }
        if b.servo.min_pulse_us >= b.servo.max_pulse_us {
            return Err(BoardError::Syntax {
                file: file.into(),
                line: pulse_line.0,
                field: pulse_line.1,
                message: "servo.min_pulse_us must be below servo.max_pulse_us".into(),
            });
        }
        // Two devices on one pin: report the later line.
        let all = b.wired_pins();
        for (idx, (p, _)) in all.iter().enumerate() {
            if let Some((q, name)) = all[..idx].iter().find(|(q, _)| q == p) {
                let (line, field) = pin_lines
                    .iter()
                    .rev()
                    .find(|(x, _, _)| x == q)
                    .map(|(_, l, f)| (*l, f.clone()))
                    .unwrap_or((0, "wiring".into()));
                return Err(BoardError::Syntax {
                    file: file.into(),
                    line,
                    field,
                    message: format!("{p} is already wired to {name}"),
                });
            }
        }
        Ok(b)
    }

    /// The robot's devices in the loop's order (sensor, servo, drive,
    /// steer, lcd, console; see [`crate::sim`]), for a chip described by
    /// `env`.
    pub fn devices(&self, env: &Env) -> Vec<Box<dyn Device>> {
        let w = &self.wiring;
        let cps = env.cycles_per_second;
        vec![
            Box::new(Ranger::new("sensor", w.sensor, &self.sensor, env, env.seed)),
            Box::new(ScanServo::new("servo", w.servo, &self.servo, cps)),
            Box::new(StepperMotor::new("drive", w.drive, Load::Drive(self.drive.clone()), cps)),
            Box::new(StepperMotor::new("steer", w.steer, Load::Steer(self.steer.clone()), cps)),
            Box::new(LcdModule::new("lcd", w.lcd_rs, w.lcd_e, w.lcd_data, cps)),
            Box::new(Terminal::new("console", Some(w.console_tx), None, self.baud, cps)),
        ]
    }

    /// Every wired MCU pin with the device pin's name, in a fixed order.
    pub fn wired_pins(&self) -> Vec<(Pin, &'static str)> {
        let w = &self.wiring;
        let mut v = vec![(w.sensor, "sensor"), (w.servo, "servo")];
        for (p, n) in w
            .drive
            .iter()
            .zip(["drive.A", "drive.B", "drive.C", "drive.D"])
        {
            v.push((*p, n));
        }
        for (p, n) in w
            .steer
            .iter()
            .zip(["steer.A", "steer.B", "steer.C", "steer.D"])
        {
            v.push((*p, n));
        }
        for (p, n) in w
            .lcd_data
            .iter()
            .zip(["lcd.D4", "lcd.D5", "lcd.D6", "lcd.D7"])
        {
            v.push((*p, n));
        }
        v.push((w.lcd_rs, "lcd.RS"));
        v.push((w.lcd_e, "lcd.E"));
        v.push((w.console_tx, "console.RX"));
        v
    }
}

const SECTIONS: [&str; 10] = [
    "wiring", "chip", "robot", "drive", "steer", "servo", "sensor", "console", "sim", "lcd",
];

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_board_is_the_documented_one() {
        let b = Board::default();
        assert_eq!(b.wiring.sensor.to_string(), "RA0");
        assert_eq!(b.wiring.servo.to_string(), "RC2");
        assert_eq!(b.wiring.console_tx.to_string(), "RC6");
        assert!((b.drive.mm_per_step() * 1400.0 - 152.4).abs() < 1e-12);
        assert_eq!(b.cycles(1.0), 5_000_000);
        assert!((b.steer.steps_per_degree() * 60.0 - 341.33).abs() < 0.01);
    }

    #[test]
    fn parse_overrides() {
        let b = Board::parse(
            "t.board",
            "# test\n[wiring]\nservo = rc1\ndrive = RD0 RD1 RD2 RD3\n[console]\nbaud = 19200 # fast\n",
        )
        .unwrap();
        assert_eq!(b.wiring.servo.to_string(), "RC1");
        assert_eq!(b.wiring.drive[3].to_string(), "RD3");
        assert_eq!(b.baud, 19200.0);
    }

    #[test]
    fn errors_name_file_line_and_field() {
        let e = Board::parse("x.board", "[robot]\nwheelbase_mm = abc\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.board:2: robot.wheelbase_mm: `abc` is not a number"
        );
        let e = Board::parse("x.board", "[robot]\n\ncolour = red\n").unwrap_err();
        assert!(
            e.to_string()
                .starts_with("x.board:3: robot.colour: unknown key"),
            "{e}"
        );
        let e = Board::parse("x.board", "[wiring]\nservo = RA0\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.board:2: wiring.servo: RA0 is already wired to sensor"
        );
        let e = Board::parse("x.board", "[wiring]\ndrive = RB0 RB1\n").unwrap_err();
        assert!(e.to_string().contains("expected 4 pins"));
        let e = Board::parse("x.board", "[nope]\n").unwrap_err();
        assert!(e
            .to_string()
            .starts_with("x.board:1: nope: unknown section"));
        let e = Board::parse("x.board", "[servo]\n\nmax_pulse_us = 400\n").unwrap_err();
        assert_eq!(
            e.to_string(),
            "x.board:3: servo.max_pulse_us: servo.min_pulse_us must be below servo.max_pulse_us"
        );
        let e = Board::parse("x.board", "[chip]\nclock_hz = 40000000\n").unwrap_err();
        assert!(e.to_string().contains("outside"));
    }
}
