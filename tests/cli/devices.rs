//! Small test firmwares (firmware-asm/firmware/tests/*.asm, assembled here by
//! `picsim asm`) drive the board's parts through the real chip in a maze run:
//! the drive stepper walks 1,400 steps and the robot moves 152.4 mm; the
//! servo visits the five scan angles and the ADC readings match the IR
//! ranger model's voltage for the known wall distances; the LCD shows
//! "HELLO".

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use picsim_peripherals::sharp::{adc8, typical_voltage, IrRanger};
use picsim_peripherals::world::{ray_cast, Pose};
use picsim_peripherals::{Board, Maze};

const FW: &str = "firmware-asm/firmware/tests";

fn picsim(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_picsim"))
        .args(args)
        .output()
        .expect("picsim runs")
}

/// Assemble a test firmware with our assembler into a temp dir.
fn assemble(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("picsim-devices-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let hex = dir.join(format!("{name}.hex"));
    let src = Path::new(FW).join(format!("{name}.asm"));
    let o = picsim(&[
        "asm",
        "-q",
        src.to_str().unwrap(),
        "-o",
        hex.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    hex
}

fn summary(o: &Output) -> String {
    String::from_utf8_lossy(&o.stdout).into_owned()
}

#[test]
fn the_drive_stepper_walks_1400_steps_and_the_robot_moves_152_4_mm() {
    let hex = assemble("stepper_walk");
    let o = picsim(&[
        "run",
        hex.to_str().unwrap(),
        "--maze",
        "m2",
        "--max-time",
        "6",
    ]);
    let s = summary(&o);
    assert!(
        s.contains("distance:  152.4 mm (net 1400.0 drive steps)"),
        "{s}"
    );
    assert!(
        s.contains("lost:      drive 0.0 steps, steer 0.0 steps"),
        "{s}"
    );
    // Straight ahead: the heading has not changed (north).
    assert!(s.contains("h=90.0"), "{s}");
}

#[test]
fn the_lcd_shows_hello() {
    let hex = assemble("lcd_hello");
    let o = picsim(&[
        "run",
        hex.to_str().unwrap(),
        "--maze",
        "m2",
        "--max-time",
        "1",
    ]);
    let s = summary(&o);
    assert!(s.contains("lcd:       |HELLO           |"), "{s}");
    assert!(s.contains("(0 lost strobes)"), "{s}");
}

/// The 8-bit reading the IR ranger model gives at servo angle `deg` (+ =
/// the robot's right) in `maze` from its start pose, with the default board.
fn model_reading(maze: &Maze, deg: f64) -> u8 {
    let board = Board::default();
    let g = &board.robot;
    let pose: Pose = maze.start;
    let origin = pose.to_world(g.sensor_forward_mm, g.sensor_left_mm);
    let sensor = IrRanger::new(&board.sensor, board.supply_v, board.cycles_per_second(), 0);
    let axis = pose.heading - deg.to_radians();
    let nearest = sensor
        .ray_offsets()
        .iter()
        .filter_map(|off| ray_cast(&maze.walls, origin, axis + off.to_radians()))
        .fold(None, |b: Option<f64>, d| Some(b.map_or(d, |b| b.min(d))));
    adc8(typical_voltage(nearest), board.supply_v)
}

#[test]
fn servo_scan_readings_match_the_sensor_model_for_known_walls() {
    let hex = assemble("servo_adc");
    let maze_path = Path::new(FW).join("servo_room.maze");
    let dir = hex.parent().unwrap();
    let uart = dir.join("servo.uart");
    let o = picsim(&[
        "run",
        hex.to_str().unwrap(),
        "--maze",
        maze_path.to_str().unwrap(),
        "--max-time",
        "3",
        "--uart",
        uart.to_str().unwrap(),
    ]);
    assert!(
        summary(&o).contains("outcome:   time-limit"),
        "{}",
        summary(&o)
    );
    let line = std::fs::read_to_string(&uart).unwrap();
    let got: Vec<u8> = line
        .split_whitespace()
        .map(|h| u8::from_str_radix(h, 16).unwrap())
        .collect();
    let maze = Maze::load(&maze_path).unwrap();
    let expected: Vec<u8> = [-90.0, -45.0, 0.0, 45.0, 90.0]
        .iter()
        .map(|&a| model_reading(&maze, a))
        .collect();
    assert_eq!(got.len(), 5, "{line:?}");
    for (i, (g, e)) in got.iter().zip(&expected).enumerate() {
        // The bit-banged pulses are within 1 us of nominal (0.1 degree).
        assert!(
            g.abs_diff(*e) <= 1,
            "angle #{i}: read {g}, model {e} ({got:?} vs {expected:?})"
        );
    }
    // The walls are at different distances: the readings tell them apart.
    assert!(
        got[2] > got[0] && got[0] > got[1] && got[1] > got[4],
        "{got:?}"
    );
}
