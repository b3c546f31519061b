//! Fake chips for tests, benches and maze design: they implement [`Chip`]
//! without an emulator.
//!
//! * [`ScriptChip`] plays a fixed list of pin writes.
//! * [`PaperRobot`] is a behavioural model of the paper's firmware: scan at
//!   0, −45, −90, 0, +45, +90° (paper 5.3), threshold each 8-bit ADC value
//!   at th = 95, look the five bits up in Table 4.1, then drive 1,400 steps
//!   straight, or turn with the steering at ±60° (341 steps) for a quarter
//!   circle, or stay. It prints one console line per decision,
//!   `X=10001 S` (S straight, L left, R right, N no movement, ? not in the
//!   table — it then stays too). It is the reference the built-in mazes are
//!   designed and tested against.

use crate::board::Board;
use crate::chip::{Chip, ChipStop};
use crate::sharp::adc8;
use picsim_emulator::pins::{Pin, PinEdge};
use std::collections::{BTreeMap, VecDeque};

/// Paper Table 4.1: five bits (X1 = −90° … X5 = +90°, as `b"10001"`) →
/// decision letter `S`, `L`, `R`, `N`; `None` for a pattern not in the table.
pub fn table_4_1(bits: &[u8; 5]) -> Option<char> {
    let s = std::str::from_utf8(bits).ok()?;
    Some(match s {
        "11011" | "10011" | "11001" | "10001" | "00000" => 'S',
        "01111" | "00111" | "01101" | "00101" => 'L',
        "11110" | "11100" | "10110" | "10100" => 'R',
        "11111" => 'N',
        _ => return None,
    })
}

/// Shared pin bookkeeping of the fakes.
#[derive(Clone, Debug)]
struct Pins {
    cycle: u64,
    levels: [Option<bool>; 40],
    watched: [bool; 40],
    edges: VecDeque<PinEdge>,
    volts: [f64; 40],
}

impl Default for Pins {
    fn default() -> Self {
        Pins {
            cycle: 0,
            levels: [None; 40],
            watched: [false; 40],
            edges: VecDeque::new(),
            volts: [0.0; 40],
        }
    }
}

impl Pins {
    fn write(&mut self, cycle: u64, pin: Pin, level: Option<bool>) -> bool {
        let i = pin.index();
        if self.levels[i] == level {
            return false;
        }
        self.levels[i] = level;
        if self.watched[i] {
            self.edges.push_back(PinEdge { cycle, pin, level });
            return true;
        }
        false
    }
}

/// The [`Chip`] pin methods of a fake with a `pins: Pins` field: it watches
/// what it is asked to, reports its own writes as edges, ignores the
/// board's drive (the fakes have no inputs that care) and stores the
/// analog voltages.
macro_rules! pin_access {
    () => {
        fn watch_pins(&mut self, pins: &[Pin]) {
            self.pins.watched = [false; 40];
            for p in pins {
                self.pins.watched[p.index()] = true;
            }
        }
        fn take_edges(&mut self, out: &mut Vec<PinEdge>) {
            out.extend(self.pins.edges.drain(..));
        }
        fn pin_driven(&self, pin: Pin) -> Option<bool> {
            self.pins.levels[pin.index()]
        }
        fn set_pin_level(&mut self, _pin: Pin, _level: Option<bool>) {}
        fn set_pin_voltage(&mut self, pin: Pin, volts: f64) {
            self.pins.volts[pin.index()] = volts;
        }
    };
}

/// A chip that writes pins at scripted cycles and otherwise idles.
#[derive(Clone, Debug, Default)]
pub struct ScriptChip {
    pins: Pins,
    script: VecDeque<(u64, Pin, Option<bool>)>,
    halt_at: Option<u64>,
}

impl ScriptChip {
    /// A chip that performs `writes` (cycle, pin, level), sorted by cycle.
    pub fn new(mut writes: Vec<(u64, Pin, Option<bool>)>) -> ScriptChip {
        writes.sort_by_key(|w| w.0);
        ScriptChip {
            script: writes.into(),
            ..Default::default()
        }
    }

    /// Stop with [`ChipStop::Halted`] at this cycle.
    pub fn halt_at(mut self, cycle: u64) -> ScriptChip {
        self.halt_at = Some(cycle);
        self
    }

    /// The last voltage applied to `pin`.
    pub fn voltage(&self, pin: Pin) -> f64 {
        self.pins.volts[pin.index()]
    }
}

impl Chip for ScriptChip {
    fn cycle(&self) -> u64 {
        self.pins.cycle
    }
    fn run_until(&mut self, cycle: u64) -> ChipStop {
        let end = self.halt_at.map_or(cycle, |h| h.min(cycle));
        while let Some(&(c, pin, level)) = self.script.front() {
            if c > end {
                break;
            }
            self.script.pop_front();
            self.pins.cycle = self.pins.cycle.max(c);
            let changed = self.pins.write(c, pin, level);
            let same_cycle_next = self.script.front().is_some_and(|n| n.0 == c);
            if changed && !same_cycle_next {
                return ChipStop::PinChange;
            }
        }
        self.pins.cycle = self.pins.cycle.max(end);
        if self.halt_at.is_some_and(|h| h <= cycle) {
            return ChipStop::Halted("scripted halt".into());
        }
        if !self.pins.edges.is_empty() {
            return ChipStop::PinChange;
        }
        ChipStop::Reached
    }
    pin_access!();
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Action {
    ServoFrame,
    ServoLow,
    Sample(usize),
    Decide,
    Coils(u8, u8), // motor (0 drive, 1 steer), pattern
    Tx(bool),
    Rescan,
}

/// Behavioural model of the paper's firmware (see the module docs).
#[derive(Clone, Debug)]
pub struct PaperRobot {
    pins: Pins,
    board: Board,
    cps: f64,
    queue: BTreeMap<(u64, u64), Action>,
    seq: u64,
    servo_us: f64,
    bits: [u8; 5],
    phase: [u8; 2],
    /// Decisions made so far, as `(bits, letter)`.
    pub decisions: Vec<(String, char)>,
}

/// Scan order (paper 5.3) and the bit each reading fills (X1 = −90°).
const SCAN: [(f64, Option<usize>); 7] = [
    (0.0, Some(2)),
    (-45.0, Some(1)),
    (-90.0, Some(0)),
    (0.0, None),
    (45.0, Some(3)),
    (90.0, Some(4)),
    (0.0, None),
];
const FULL_STEPS: [u8; 4] = [0b0011, 0b0110, 0b1100, 0b1001];

impl PaperRobot {
    /// Cycles between steps (2.5 ms: 400 steps/s, under the 500 limit).
    pub const STEP_S: f64 = 0.0025;
    /// Settling time per scan position (slew ≤ 150 ms + two sensor periods).
    pub const SETTLE_S: f64 = 0.25;

    /// The controller for `board` (its wiring, motors and baud rate).
    pub fn new(board: &Board) -> PaperRobot {
        let mut r = PaperRobot {
            pins: Pins::default(),
            board: board.clone(),
            cps: board.cycles_per_second(),
            queue: BTreeMap::new(),
            seq: 0,
            servo_us: 1500.0,
            bits: *b"00000",
            phase: [0, 0],
            decisions: Vec::new(),
        };
        r.at(0, Action::ServoFrame);
        // Energise both motors at their first phase so the first step counts.
        r.at(1, Action::Coils(0, FULL_STEPS[0]));
        r.at(1, Action::Coils(1, FULL_STEPS[0]));
        r.at(r.cyc(0.1), Action::Tx(true));
        r.schedule_scan(r.cyc(0.3));
        r
    }

    fn cyc(&self, s: f64) -> u64 {
        (s * self.cps).round() as u64
    }

    fn at(&mut self, c: u64, a: Action) {
        self.seq += 1;
        self.queue.insert((c, self.seq), a);
    }

    /// Full steps that turn the rear axle through 90° at the steering angle
    /// the firmware reaches with `steer_steps` steps.
    pub fn turn_steps(board: &Board, steer_steps: u32) -> u32 {
        let deg = steer_steps as f64 / board.steer.steps_per_degree();
        let r = board.robot.wheelbase_mm / libm::tan(deg.to_radians());
        (std::f64::consts::FRAC_PI_2 * r / board.drive.mm_per_step()).round() as u32
    }

    /// Steering steps for 60°.
    pub fn steer_steps(board: &Board) -> u32 {
        (60.0 * board.steer.steps_per_degree()).round() as u32
    }

    fn schedule_scan(&mut self, t: u64) {
        // The servo angle is set by Sample actions' predecessors: encode the
        // scan as Sample(k) at t + (k+1)·settle with the width set at the
        // previous sample.
        self.servo_us = 1500.0;
        let settle = self.cyc(Self::SETTLE_S);
        for k in 0..SCAN.len() {
            self.at(t + settle * (k as u64 + 1), Action::Sample(k));
        }
        self.at(t + settle * (SCAN.len() as u64 + 1), Action::Decide);
    }

    fn steps(&mut self, t: u64, motor: u8, n: u32, dir: i32) -> u64 {
        let dt = self.cyc(Self::STEP_S);
        let mut c = t;
        for _ in 0..n {
            c += dt;
            let p = &mut self.phase[motor as usize];
            *p = (*p as i32 + dir).rem_euclid(4) as u8;
            let pat = FULL_STEPS[*p as usize];
            self.at(c, Action::Coils(motor, pat));
        }
        c
    }

    fn send(&mut self, t: u64, text: &str) -> u64 {
        let bit = self.cps / self.board.baud;
        let mut c = t as f64;
        for &b in text.as_bytes() {
            let mut levels = vec![false];
            levels.extend((0..8).map(|i| b >> i & 1 != 0));
            levels.push(true);
            for (i, l) in levels.into_iter().enumerate() {
                self.at((c + i as f64 * bit).round() as u64, Action::Tx(l));
            }
            c += 10.0 * bit;
        }
        c.round() as u64
    }

    fn act(&mut self, now: u64, a: Action) {
        let w = self.board.wiring.clone();
        match a {
            Action::ServoFrame => {
                self.pins.write(now, w.servo, Some(true));
                let width = self.cyc(self.servo_us * 1e-6);
                self.at(now + width, Action::ServoLow);
                self.at(now + self.cyc(0.020), Action::ServoFrame);
            }
            Action::ServoLow => {
                self.pins.write(now, w.servo, Some(false));
            }
            Action::Sample(k) => {
                // Sample k reads the position set before it; then move on.
                let v = self.pins.volts[w.sensor.index()];
                if let Some(bit) = SCAN[k].1 {
                    self.bits[bit] = if adc8(v, self.board.supply_v) >= 95 {
                        b'1'
                    } else {
                        b'0'
                    };
                }
                if let Some(next) = SCAN.get(k + 1) {
                    self.servo_us = 1500.0 + next.0 / 90.0 * 1000.0;
                }
            }
            Action::Decide => {
                self.servo_us = 1500.0;
                let bits = self.bits;
                let d = table_4_1(&bits).unwrap_or('?');
                let s = String::from_utf8_lossy(&bits).into_owned();
                self.decisions.push((s.clone(), d));
                let mut t = self.send(now, &format!("X={s} {d}\n"));
                let steer = Self::steer_steps(&self.board);
                match d {
                    'S' => t = self.steps(t, 0, self.board.drive.travel_steps.round() as u32, 1),
                    'L' | 'R' => {
                        let dir = if d == 'R' { 1 } else { -1 };
                        t = self.steps(t, 1, steer, dir);
                        t = self.steps(t, 0, Self::turn_steps(&self.board, steer), 1);
                        t = self.steps(t, 1, steer, -dir);
                    }
                    _ => t += self.cyc(1.0),
                }
                self.at(t, Action::Rescan);
            }
            Action::Coils(m, pat) => {
                let pins = if m == 0 { w.drive } else { w.steer };
                for (i, p) in pins.iter().enumerate() {
                    self.pins.write(now, *p, Some(pat >> i & 1 != 0));
                }
            }
            Action::Tx(l) => {
                self.pins.write(now, w.console_tx, Some(l));
            }
            Action::Rescan => {
                // Scan sample 0 needs the servo at 0 first.
                self.servo_us = 1500.0;
                self.schedule_scan(now);
            }
        }
    }
}

impl Chip for PaperRobot {
    fn cycle(&self) -> u64 {
        self.pins.cycle
    }
    fn run_until(&mut self, cycle: u64) -> ChipStop {
        while let Some((&(c, s), &a)) = self.queue.iter().next() {
            if c > cycle {
                break;
            }
            self.queue.remove(&(c, s));
            self.pins.cycle = self.pins.cycle.max(c);
            self.act(c, a);
            let more_now = self.queue.keys().next().is_some_and(|k| k.0 == c);
            if !self.pins.edges.is_empty() && !more_now {
                return ChipStop::PinChange;
            }
        }
        self.pins.cycle = self.pins.cycle.max(cycle);
        if self.pins.edges.is_empty() {
            ChipStop::Reached
        } else {
            ChipStop::PinChange
        }
    }
    pin_access!();
}
