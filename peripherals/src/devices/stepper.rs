//! A unipolar stepper motor behind a ULN2003 driver (pin high = coil on),
//! as a board device: the rotor model of [`crate::stepper`] on four pins.
//! On a robot board the `drive` motor turns the rear axle and the `steer`
//! motor the front wheel.
//!
//! # Fidelity
//!
//! | aspect | model |
//! |---|---|
//! | rotor | everything in [`crate::stepper`]'s table: full, wave and half steps from the coil pattern, steps lost when too fast or past the end stops |
//! | coils | the four pins are read together: a port write that changes several coils is one pattern |
//! | drive (maze run) | each half-step moves the rear axle `travel_mm / travel_steps / 2` along the bicycle model with the steering motor's angle; walls and the goal are checked after every half-step |
//! | steer (maze run) | the steering angle is position / steps-per-degree, limited to ±`limit_deg`; a turn is counted each time it passes ±30° |
//! | recorded | runs of steps (`steps drive +700.0 until=…`), lost steps |
//! | not modelled | torque, inertia, resonance, back-EMF |
//!
//! Board keys: `a`, `b`, `c`, `d` (coil pins), `motor = "drive" | "steer"`,
//! `max_rate` (full steps/s); for a drive motor `travel_steps` and
//! `travel_mm`, for a steering motor `steps_per_rev` and `limit_deg`.

use crate::board::{Board, BoardError, DriveParams, SteerParams};
use crate::device::{Ctx, Device, DevicePin, PinUse};
use crate::devices::Env;
use crate::event::{EventKind, Motor};
use crate::sim::Outcome;
use crate::stepper::{StepResult, Stepper};
use crate::toml_file::Table;
use picsim_emulator::pins::{Pin, PinEdge};
use std::any::Any;

/// What a motor turns.
#[derive(Clone, Debug, PartialEq)]
pub enum Load {
    /// The rear axle.
    Drive(DriveParams),
    /// The steered front wheel.
    Steer(SteerParams),
}

/// A stepper motor.
#[derive(Clone, Debug)]
pub struct StepperMotor {
    name: String,
    coils: [Pin; 4],
    load: Load,
    rotor: Stepper,
}

impl StepperMotor {
    /// A motor at position 0 on `coils` (A–D).
    pub fn new(name: &str, coils: [Pin; 4], load: Load, cps: f64) -> StepperMotor {
        let rotor = match &load {
            Load::Drive(p) => Stepper::new(p.max_rate, cps, None),
            Load::Steer(p) => {
                let lim = (p.limit_deg * p.steps_per_degree() * 2.0).floor() as i64;
                Stepper::new(p.max_rate, cps, Some(lim))
            }
        };
        StepperMotor {
            name: name.to_string(),
            coils,
            load,
            rotor,
        }
    }

    /// Which motor of the robot it is.
    pub fn motor(&self) -> Motor {
        match self.load {
            Load::Drive(_) => Motor::Drive,
            Load::Steer(_) => Motor::Steer,
        }
    }

    /// The rotor model.
    pub fn rotor(&self) -> &Stepper {
        &self.rotor
    }

    /// Steering angle (degrees, + = right); 0 for a drive motor.
    pub fn steer_deg(&self) -> f64 {
        match &self.load {
            Load::Steer(p) => self.rotor.position() as f64 / 2.0 / p.steps_per_degree(),
            Load::Drive(_) => 0.0,
        }
    }

    /// After a drive half-step: collision, then goal; true when the run
    /// ended.
    fn check_world(ctx: &mut Ctx<'_>) -> bool {
        let Some(w) = ctx.world() else {
            return false;
        };
        let fp = w.geometry.footprint;
        let at = fp.centre(&w.pose);
        let outcome = match w.maze.walls.iter().position(|s| fp.hits(&w.pose, s)) {
            Some(wall) => Outcome::Collision { at, wall },
            None if w.maze.in_goal(at) => Outcome::GoalReached,
            None => return false,
        };
        ctx.finish(outcome);
        true
    }
}

/// Read `a`..`d` and the motor's parameters (over `board`'s defaults).
pub fn params(t: &Table, board: &Board) -> Result<([Pin; 4], Load), BoardError> {
    let coils = [t.pin("a")?, t.pin("b")?, t.pin("c")?, t.pin("d")?];
    for (i, p) in coils.iter().enumerate() {
        if coils[..i].contains(p) {
            return Err(t.error(
                ["a", "b", "c", "d"][i],
                format!("{p} is already a coil of this motor"),
            ));
        }
    }
    let load = match t.choice("motor", &["drive", "steer"])? {
        "drive" => {
            let d = &board.drive;
            Load::Drive(DriveParams {
                travel_steps: t.num("travel_steps", d.travel_steps, 1.0, 1e9)?,
                travel_mm: t.num("travel_mm", d.travel_mm, 1e-6, 1e9)?,
                max_rate: t.num("max_rate", d.max_rate, 1.0, 1e6)?,
            })
        }
        _ => {
            let s = &board.steer;
            Load::Steer(SteerParams {
                steps_per_rev: t.num("steps_per_rev", s.steps_per_rev, 1.0, 1e9)?,
                limit_deg: t.num("limit_deg", s.limit_deg, 0.0, 89.0)?,
                max_rate: t.num("max_rate", s.max_rate, 1.0, 1e6)?,
            })
        }
    };
    Ok((coils, load))
}

/// Board-file constructor.
pub fn build(name: &str, t: &Table, env: &Env) -> Result<Box<dyn Device>, BoardError> {
    let (coils, load) = params(t, &Board::default())?;
    Ok(Box::new(StepperMotor::new(
        name,
        coils,
        load,
        env.cycles_per_second,
    )))
}

impl Device for StepperMotor {
    fn name(&self) -> &str {
        &self.name
    }
    fn kind(&self) -> &'static str {
        "stepper"
    }
    fn pins(&self) -> Vec<DevicePin> {
        self.coils
            .iter()
            .zip(["a", "b", "c", "d"])
            .map(|(&pin, role)| DevicePin {
                pin,
                role,
                usage: PinUse::Listen,
            })
            .collect()
    }
    fn edges(&mut self, ctx: &mut Ctx<'_>, _edges: &[PinEdge]) {
        let mut pattern = 0;
        for (i, p) in self.coils.iter().enumerate() {
            if ctx.driven(*p) == Some(true) {
                pattern |= 1 << i;
            }
        }
        let motor = self.motor();
        match self.rotor.set_coils(ctx.now(), pattern) {
            StepResult::None => {}
            StepResult::Lost(d, reason) => ctx.push(EventKind::LostSteps {
                motor,
                steps: d.unsigned_abs() as f64 / 2.0,
                reason,
            }),
            StepResult::Moved(d) => {
                ctx.step(motor, d as i64);
                match &self.load {
                    Load::Drive(p) => {
                        let ds = p.mm_per_step() / 2.0 * d.signum() as f64;
                        let steer = ctx
                            .find::<StepperMotor>(|m| m.motor() == Motor::Steer)
                            .map_or(0.0, StepperMotor::steer_deg);
                        let now = ctx.now();
                        let Some(w) = ctx.world_mut() else {
                            return;
                        };
                        w.last_move = now;
                        for _ in 0..d.unsigned_abs() {
                            let w = ctx.world_mut().expect("world checked above");
                            let wheelbase = w.geometry.wheelbase_mm;
                            w.pose.advance(ds, steer, wheelbase);
                            w.distance_mm += ds.abs();
                            if Self::check_world(ctx) {
                                break;
                            }
                        }
                    }
                    Load::Steer(_) => {
                        let s = self.steer_deg();
                        if let Some(w) = ctx.world_mut() {
                            w.steered(s);
                        }
                    }
                }
            }
        }
    }
    fn report(&self) -> Vec<String> {
        vec![format!(
            "stepper at {:+.1} steps ({:.1} lost)",
            self.rotor.position() as f64 / 2.0,
            self.rotor.lost() as f64 / 2.0
        )]
    }
    fn as_any(&self) -> &dyn Any {
        self
    }
    fn as_any_mut(&mut self) -> &mut dyn Any {
        self
    }
}
