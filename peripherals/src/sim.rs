//! A maze run of the robot: the robot board's plug-in devices on the one
//! simulation loop ([`Bench`]) with the robot's [`World`].
//!
//! The robot is a board like any other: its devices are, in this order
//! (the loop's tie-break order), the IR ranger (`sensor`), the scan servo
//! (`servo`), the drive and steering steppers (`drive`, `steer`), the LCD
//! (`lcd`) and the console UART (`console`), then any other devices of the
//! board file. So:
//! * edges of one cycle are applied together (a port write that changes
//!   four coil lines is one coil pattern), then the devices they touch are
//!   updated in the order servo, drive, steer, LCD, console;
//! * deadlines due at the same cycle fire in the order sensor, servo
//!   arrival, LCD settle, console sample, then the world's stall check and
//!   time limit;
//! * an output a device produces at a deadline (the sensor's voltage)
//!   is applied to the chip at the chip's current cycle, which may be past
//!   the deadline by the rest of one instruction.

use crate::bench::Bench;
use crate::board::Board;
use crate::chip::Chip;
use crate::devices::lcd::LcdModule;
use crate::devices::servo::ScanServo;
use crate::devices::stepper::StepperMotor;
use crate::devices::uart::Terminal;
use crate::devices::Env;
use crate::event::Event;
use crate::maze::{Maze, MazeError};
use crate::rng::SplitMix64;
use crate::robot::World;
use crate::world::{Pose, Vec2};
use std::fmt;

/// How a run ended.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// The footprint centre entered the goal rectangle.
    GoalReached,
    /// The footprint touched a wall.
    Collision {
        /// Footprint centre when it happened.
        at: Vec2,
        /// Index of the wall in the maze (0-based).
        wall: usize,
    },
    /// No drive step for the stall time.
    Stalled {
        /// Seconds without a drive step.
        seconds: f64,
    },
    /// Simulated-time limit reached.
    TimeLimit,
    /// The chip stopped for its own reason.
    ChipStopped(String),
}

impl fmt::Display for Outcome {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Outcome::GoalReached => write!(f, "goal-reached"),
            Outcome::Collision { at, wall } => {
                write!(
                    f,
                    "collision wall=#{} at x={:.1} y={:.1}",
                    wall + 1,
                    at.x,
                    at.y
                )
            }
            Outcome::Stalled { seconds } => write!(f, "stalled {seconds:.1}s"),
            Outcome::TimeLimit => write!(f, "time-limit"),
            Outcome::ChipStopped(s) => write!(f, "chip-stopped {s:?}"),
        }
    }
}

/// End-of-run summary with a deterministic `Display`.
#[derive(Clone, Debug, PartialEq)]
pub struct Summary {
    /// How the run ended.
    pub outcome: Outcome,
    /// Simulated seconds.
    pub seconds: f64,
    /// Instruction cycles.
    pub cycles: u64,
    /// Distance driven by the rear axle, forward plus backward (mm).
    pub distance_mm: f64,
    /// Net drive position (full steps).
    pub drive_steps: f64,
    /// Turns to the left (steering went past −30°).
    pub turns_left: u32,
    /// Turns to the right (steering went past +30°).
    pub turns_right: u32,
    /// Drive steps lost (full steps).
    pub lost_drive: f64,
    /// Steering steps lost (full steps).
    pub lost_steer: f64,
    /// Final pose.
    pub pose: Pose,
    /// Final steering angle (degrees, + = right).
    pub steer_deg: f64,
    /// Visible LCD text.
    pub lcd: [String; 2],
    /// LCD strobes lost while busy.
    pub lcd_lost: u64,
    /// Console framing errors.
    pub framing_errors: u64,
    /// The last (up to 5) console lines.
    pub uart_tail: Vec<String>,
    /// Number of console lines.
    pub uart_lines: usize,
}

impl fmt::Display for Summary {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "outcome:   {}", self.outcome)?;
        writeln!(
            f,
            "time:      {:.6} s ({} cycles)",
            self.seconds, self.cycles
        )?;
        writeln!(
            f,
            "distance:  {:.1} mm (net {:.1} drive steps)",
            self.distance_mm, self.drive_steps
        )?;
        writeln!(
            f,
            "turns:     {} left, {} right",
            self.turns_left, self.turns_right
        )?;
        writeln!(
            f,
            "lost:      drive {:.1} steps, steer {:.1} steps",
            self.lost_drive, self.lost_steer
        )?;
        writeln!(f, "pose:      {} steer={:+.1}", self.pose, self.steer_deg)?;
        writeln!(f, "lcd:       |{}|", self.lcd[0])?;
        writeln!(
            f,
            "           |{}|  ({} lost strobes)",
            self.lcd[1], self.lcd_lost
        )?;
        write!(
            f,
            "console:   {} lines, {} framing errors",
            self.uart_lines, self.framing_errors
        )?;
        for l in &self.uart_tail {
            write!(f, "\n  > {l}")?;
        }
        Ok(())
    }
}

/// Indices of the robot's devices in the board's list.
const SERVO: usize = 1;
const DRIVE: usize = 2;
const STEER: usize = 3;
const LCD: usize = 4;
const CONSOLE: usize = 5;

/// A run of the robot: chip, devices and world on one scheduler.
#[derive(Debug)]
pub struct Simulation<C: Chip> {
    bench: Bench<C>,
    board: Board,
}

impl<C: Chip> Simulation<C> {
    /// A run of `chip` on `board` in `maze`, with every random quantity
    /// derived from `seed`. Time and stall limits come from the board
    /// (`sim.max_time_s`, `sim.stall_s`). Fails when the robot does not fit
    /// at the maze's start.
    pub fn new(chip: C, board: Board, maze: Maze, seed: u64) -> Result<Self, MazeError> {
        maze.check_start(&board.robot.footprint)?;
        let cps = board.cycles_per_second();
        let env = Env {
            cycles_per_second: cps,
            supply_v: board.supply_v,
            seed: SplitMix64::new(seed).fork(1).next_u64(),
        };
        let devices = board.devices(&env);
        let world = World {
            pose: maze.start,
            maze,
            geometry: board.robot.clone(),
            distance_mm: 0.0,
            turns: [0, 0],
            turning: 0,
            last_move: chip.cycle(),
            max_cycle: board.cycles(board.max_time_s),
            stall_cycles: board.cycles(board.stall_s).max(1),
        };
        let bench = Bench::with_world(chip, cps, devices, Some(world));
        Ok(Simulation { bench, board })
    }

    fn device<T: 'static>(&self, k: usize) -> &T {
        self.bench.devices()[k]
            .as_any()
            .downcast_ref()
            .expect("the robot's devices lead the board's list")
    }

    fn world(&self) -> &World {
        self.bench.world().expect("a maze run has a world")
    }

    /// Turn event recording on or off (on by default).
    pub fn set_recording(&mut self, on: bool) {
        self.bench.set_recording(on);
    }

    /// Override the simulated-time limit (seconds of robot time).
    pub fn set_max_time(&mut self, seconds: f64) {
        let c = self.board.cycles(seconds);
        if let Some(w) = self.bench.world_mut() {
            w.max_cycle = c;
        }
    }

    /// Override the stall time (seconds without a drive step).
    pub fn set_stall_time(&mut self, seconds: f64) {
        let c = self.board.cycles(seconds).max(1);
        if let Some(w) = self.bench.world_mut() {
            w.stall_cycles = c;
        }
    }

    /// Events recorded so far, in cycle order. Complete once the run has
    /// ended; while stepping, the events since an open run of motor steps
    /// began are held back until the run closes (direction change, a
    /// 100 ms pause before the next step, or the end).
    pub fn events(&self) -> &[Event] {
        self.bench.events()
    }

    /// The chip.
    pub fn chip(&self) -> &C {
        self.bench.chip()
    }

    /// The loop with the board's devices.
    pub fn bench(&self) -> &Bench<C> {
        &self.bench
    }

    /// The robot's pose now.
    pub fn pose(&self) -> Pose {
        self.world().pose
    }

    /// The maze.
    pub fn maze(&self) -> &Maze {
        &self.world().maze
    }

    /// Steering angle now (degrees, + = right).
    pub fn steer_deg(&self) -> f64 {
        self.device::<StepperMotor>(STEER).steer_deg()
    }

    /// Servo horn angle at the chip's current cycle (degrees, + = right).
    pub fn servo_deg(&self) -> f64 {
        self.device::<ScanServo>(SERVO)
            .angle_at(self.bench.chip().cycle())
    }

    /// The console lines received so far.
    pub fn uart_lines(&self) -> &[String] {
        self.device::<Terminal>(CONSOLE).lines()
    }

    /// Run to the end and summarise. Calling it again returns the same
    /// summary.
    pub fn run(&mut self) -> Summary {
        while self.bench.outcome().is_none() {
            self.step();
        }
        self.summary()
    }

    /// One scheduler pass (public for stepping debuggers and benches).
    pub fn step(&mut self) {
        self.bench.step(u64::MAX);
    }

    /// The summary of the run so far (final once `run` has returned).
    pub fn summary(&self) -> Summary {
        let cycles = self.bench.chip().cycle();
        let w = self.world();
        let drive = self.device::<StepperMotor>(DRIVE).rotor();
        let steer = self.device::<StepperMotor>(STEER).rotor();
        let lcd = self.device::<LcdModule>(LCD);
        let console = self.device::<Terminal>(CONSOLE);
        let lines = console.lines();
        let tail = lines.len().saturating_sub(5);
        Summary {
            outcome: self.bench.outcome().cloned().unwrap_or(Outcome::TimeLimit),
            seconds: cycles as f64 / self.board.cycles_per_second(),
            cycles,
            distance_mm: w.distance_mm,
            drive_steps: drive.position() as f64 / 2.0,
            turns_left: w.turns[0],
            turns_right: w.turns[1],
            lost_drive: drive.lost() as f64 / 2.0,
            lost_steer: steer.lost() as f64 / 2.0,
            pose: w.pose,
            steer_deg: self.steer_deg(),
            lcd: lcd.visible(),
            lcd_lost: lcd.lost(),
            framing_errors: console.framing_errors(),
            uart_tail: lines[tail..].to_vec(),
            uart_lines: lines.len(),
        }
    }
}
