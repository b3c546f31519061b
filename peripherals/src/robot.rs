//! The robot's body in its maze: what the plug-in devices of a robot
//! board share (pose, walls, geometry) and the world's own rules (stall
//! and time limits).
//!
//! The devices change it: the drive stepper moves the pose (bicycle
//! kinematics with the steering stepper's angle) and checks walls and the
//! goal after each half-step; the steering stepper counts turns; the IR
//! ranger casts its rays from the servo's mount. The loop
//! ([`crate::bench::Bench`]) fires the stall and time-limit deadlines
//! after every device's deadline of the same cycle.

use crate::board::RobotGeometry;
use crate::maze::Maze;
use crate::world::Pose;

/// The robot in its maze.
#[derive(Clone, Debug)]
pub struct World {
    /// The maze.
    pub maze: Maze,
    /// Geometry (wheelbase, footprint, sensor mount).
    pub geometry: RobotGeometry,
    /// Pose now.
    pub pose: Pose,
    /// Distance driven by the rear axle, forward plus backward (mm).
    pub distance_mm: f64,
    /// Turns to the left and to the right (steering past ∓30°).
    pub turns: [u32; 2],
    /// −1/0/+1 while the steering is past −30°/inside/past +30°.
    pub turning: i8,
    /// Cycle of the last drive step (or the start).
    pub last_move: u64,
    /// Cycle at which the run ends by the time limit.
    pub max_cycle: u64,
    /// Cycles without a drive step that end the run as stalled.
    pub stall_cycles: u64,
}

impl World {
    /// The world's deadlines in tie-break order: the stall check, then the
    /// time limit.
    pub fn deadlines(&self) -> [u64; 2] {
        [self.last_move + self.stall_cycles, self.max_cycle]
    }

    /// Count a turn when the steering angle crosses ±30°.
    pub fn steered(&mut self, steer_deg: f64) {
        if self.turning == 0 && steer_deg.abs() >= 30.0 {
            self.turning = steer_deg.signum() as i8;
            self.turns[(steer_deg > 0.0) as usize] += 1;
        } else if steer_deg.abs() < 30.0 {
            self.turning = 0;
        }
    }
}
