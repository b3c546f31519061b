//! The built-in mazes against the paper's behaviour (the reference
//! controller `PaperRobot`): outcome and decision sequence as documented in
//! MAZES.md, and byte-identical event traces run to run.

use picsim_peripherals::testing::PaperRobot;
use picsim_peripherals::{builtin_maze, Board, Outcome, Simulation, Summary};

fn run_with(name: &str, board: Board, seed: u64) -> (Summary, String, String) {
    let maze = builtin_maze(name).unwrap().unwrap();
    let chip = PaperRobot::new(&board);
    let mut sim = Simulation::new(chip, board, maze, seed).unwrap();
    let s = sim.run();
    let trace: String = sim.events().iter().map(|e| format!("{e}\n")).collect();
    let decisions: String = sim.chip().decisions.iter().map(|d| d.1).collect();
    (s, decisions, trace)
}

fn run(name: &str) -> (Summary, String, String) {
    run_with(name, Board::default(), 1)
}

/// The decision sequence written in each maze file's header comment.
fn documented(name: &str) -> String {
    let text = picsim_peripherals::builtin_mazes()
        .iter()
        .find(|m| m.0 == name)
        .unwrap()
        .2;
    let line = text
        .lines()
        .find(|l| l.contains("Expected decisions"))
        .unwrap();
    line.split(':').nth(1).unwrap().split_whitespace().collect()
}

#[test]
fn m1_paper_environment() {
    let (s, d, _) = run("m1");
    assert_eq!(s.outcome, Outcome::GoalReached, "{s}");
    assert_eq!(d, "SSSSLSSSSSRSSS");
    assert_eq!(d, documented("m1"));
    assert_eq!((s.turns_left, s.turns_right), (1, 1));
    assert_eq!(s.lost_drive + s.lost_steer, 0.0);
}

#[test]
fn m2_straight() {
    let (s, d, _) = run("m2");
    assert_eq!(s.outcome, Outcome::GoalReached, "{s}");
    assert_eq!(d, documented("m2"));
    assert!(d.chars().all(|c| c == 'S'));
}

#[test]
fn m3_dead_end_no_movement() {
    let (s, d, _) = run("m3");
    assert!(matches!(s.outcome, Outcome::Stalled { .. }), "{s}");
    assert!(d.starts_with(&documented("m3")), "{d}");
    assert!(d.ends_with("NNN"));
    assert!(s.uart_tail.iter().all(|l| l == "X=11111 N"), "{s}");
}

#[test]
fn m4_zigzag() {
    let (s, d, _) = run("m4");
    assert_eq!(s.outcome, Outcome::GoalReached, "{s}");
    assert_eq!(d, documented("m4"));
    assert_eq!((s.turns_left, s.turns_right), (2, 2));
}

#[test]
fn m5_long_course() {
    let (s, d, _) = run("m5");
    assert_eq!(s.outcome, Outcome::GoalReached, "{s}");
    assert_eq!(d, documented("m5"));
    assert_eq!((s.turns_left, s.turns_right), (3, 3));
}

#[test]
fn traces_are_deterministic() {
    let a = run("m1");
    let b = run("m1");
    assert_eq!(a.2, b.2);
    assert_eq!(a.0.to_string(), b.0.to_string());
    // With noise and jitter the seed matters, and is still reproducible.
    let mut noisy = Board::default();
    noisy.sensor.noise_mv = 15.0;
    noisy.sensor.jitter_ms = 9.6;
    let x = run_with("m1", noisy.clone(), 7);
    let y = run_with("m1", noisy.clone(), 7);
    let z = run_with("m1", noisy, 8);
    assert_eq!(x.2, y.2);
    assert_ne!(x.2, z.2);
    // The mazes leave enough margin for 15 mV of noise.
    assert_eq!(x.0.outcome, Outcome::GoalReached, "{}", x.0);
    assert_eq!(x.1, "SSSSLSSSSSRSSS");
}

#[test]
fn trace_has_every_kind_of_event() {
    let (_, _, t) = run("m1");
    for kind in [
        " servo-pulse ",
        " servo-at ",
        " steps drive ",
        " steps steer ",
        " sensor d=",
        " uart \"X=",
        " pose ",
        " outcome goal-reached",
    ] {
        assert!(t.contains(kind), "missing {kind}");
    }
    // Cycle column is monotonic.
    let cycles: Vec<u64> = t
        .lines()
        .map(|l| u64::from_str_radix(&l[..10], 16).unwrap())
        .collect();
    assert!(cycles.windows(2).all(|w| w[0] <= w[1]));
}

#[test]
fn the_example_in_mazes_md_works() {
    let doc = include_str!("../../MAZES.md");
    let at = doc.find("### Example").unwrap();
    let block = &doc[at..];
    let start = block.find("```text\n").unwrap() + 8;
    let text = &block[start..start + block[start..].find("```").unwrap()];
    let maze = picsim_peripherals::Maze::parse("MAZES.md", text).unwrap();
    let board = Board::default();
    let mut sim = Simulation::new(PaperRobot::new(&board), board, maze, 0).unwrap();
    let s = sim.run();
    assert_eq!(s.outcome, Outcome::GoalReached, "{s}");
    let d: String = sim.chip().decisions.iter().map(|d| d.1).collect();
    assert!(d.starts_with("SSSL"), "{d}");
}

#[test]
fn another_wiring_from_a_board_file_works_end_to_end() {
    let text = r#"# rewired robot
[[device]]
type = "servo"
pin = "RC1"
[[device]]
type = "stepper"
motor = "drive"
a = "RD0"
b = "RD1"
c = "RD2"
d = "RD3"
[[device]]
type = "stepper"
motor = "steer"
a = "RA1"
b = "RA2"
c = "RA3"
d = "RA4"
[[device]]
type = "uart"
rx = "RB7"
baud = 19200
"#;
    let board = Board::parse("rewired.toml", text).unwrap();
    assert_eq!(board.wiring.steer[0].to_string(), "RA1");
    let (s, d, _) = run_with("m1", board, 1);
    assert_eq!(s.outcome, Outcome::GoalReached, "{s}");
    assert_eq!(d, "SSSSLSSSSSRSSS");
    assert_eq!(s.uart_tail.last().map(String::as_str), Some("X=10001 S"));
    assert_eq!(s.framing_errors, 0);
}
