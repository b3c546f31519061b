//! The simulation loop driven by a scripted fake chip.

use picsim_emulator::pins::Pin;
use picsim_peripherals::sharp::typical_voltage;
use picsim_peripherals::testing::ScriptChip;
use picsim_peripherals::{Board, EventKind, Maze, Motor, Outcome, Simulation};

type Writes = Vec<(u64, Pin, Option<bool>)>;

const OPEN: &str = "size 3000 3000\nstart 1500 500 90\ngoal 0 0 10 10\nwall 0 2900 3000 2900\n";
const MS: u64 = 5_000; // cycles per millisecond at 20 MHz

fn pin(s: &str) -> Pin {
    Pin::parse(s).unwrap()
}

/// Coil patterns on four pins, one pattern every `dt` cycles from `t`.
fn coils(w: &mut Writes, pins: [Pin; 4], t: u64, dt: u64, seq: &[u8], n: usize) -> u64 {
    let mut c = t;
    for k in 0..n {
        let p = seq[k % seq.len()];
        for (i, pin) in pins.iter().enumerate() {
            w.push((c, *pin, Some(p >> i & 1 != 0)));
        }
        c += dt;
    }
    c
}

const FULL: [u8; 4] = [0b0011, 0b0110, 0b1100, 0b1001];
const WAVE: [u8; 4] = [0b0001, 0b0010, 0b0100, 0b1000];
const HALF: [u8; 8] = [
    0b0001, 0b0011, 0b0010, 0b0110, 0b0100, 0b1100, 0b1000, 0b1001,
];

fn sim(writes: Writes, maze: &str) -> Simulation<ScriptChip> {
    let board = Board::default();
    let mut s = Simulation::new(
        ScriptChip::new(writes),
        board,
        Maze::parse("t", maze).unwrap(),
        0,
    )
    .unwrap();
    s.set_max_time(60.0);
    s.set_stall_time(5.0);
    s
}

#[test]
fn fourteen_hundred_full_steps_drive_six_inches() {
    let b = Board::default();
    for (seq, n) in [(&FULL[..], 1401), (&WAVE[..], 1401), (&HALF[..], 2801)] {
        let mut w = Writes::new();
        // The first pattern only energises the motor.
        coils(
            &mut w,
            b.wiring.drive,
            MS,
            2 * MS / (n as u64 / 1400),
            seq,
            n,
        );
        let mut s = sim(w, OPEN);
        let sum = s.run();
        assert!(matches!(sum.outcome, Outcome::Stalled { .. }), "{sum}");
        assert!((sum.distance_mm - 152.4).abs() < 1e-6, "{sum}");
        assert!((s.pose().y - 652.4).abs() < 1e-6 && (s.pose().x - 1500.0).abs() < 1e-9);
        assert_eq!(sum.drive_steps, 1400.0);
        assert_eq!(sum.lost_drive, 0.0);
    }
}

#[test]
fn steering_sixty_degrees_then_a_quarter_circle() {
    let b = Board::default();
    let mut w = Writes::new();
    let t = coils(&mut w, b.wiring.steer, MS, 3 * MS, &FULL, 342); // +341 steps: right
    coils(&mut w, b.wiring.drive, t + 10 * MS, 3 * MS, &FULL, 836);
    let mut s = sim(w, OPEN);
    let sum = s.run();
    assert!((s.steer_deg() - 59.94).abs() < 0.01, "{}", s.steer_deg());
    assert_eq!((sum.turns_left, sum.turns_right), (0, 1));
    // Right turn from north: heading east, rear axle R to the right and R ahead.
    let r = 100.0 / (341.0_f64 / (2048.0 / 360.0)).to_radians().tan();
    let p = s.pose();
    assert!(p.heading_deg().abs() < 0.2, "{p}");
    assert!(
        (p.x - (1500.0 + r)).abs() < 0.5 && (p.y - (500.0 + r)).abs() < 0.5,
        "{p}"
    );
}

#[test]
fn steering_stops_at_its_mechanical_limit() {
    let b = Board::default();
    let mut w = Writes::new();
    coils(&mut w, b.wiring.steer, MS, 3 * MS, &FULL, 500); // 499 steps right
    let mut s = sim(w, OPEN);
    let sum = s.run();
    assert!((s.steer_deg() - 70.0).abs() < 0.2, "{}", s.steer_deg());
    assert!(sum.lost_steer > 100.0);
    assert!(s.events().iter().any(|e| matches!(
        e.kind,
        EventKind::LostSteps {
            motor: Motor::Steer,
            ..
        }
    )));
}

#[test]
fn steps_above_the_maximum_rate_are_lost() {
    let b = Board::default();
    let mut w = Writes::new();
    coils(&mut w, b.wiring.drive, MS, MS, &FULL, 101); // 1,000 steps/s
    let mut s = sim(w, OPEN);
    let sum = s.run();
    assert_eq!(sum.lost_drive, 100.0);
    assert_eq!(sum.distance_mm, 0.0);
}

#[test]
fn coil_lines_written_one_by_one_still_step() {
    // BSF/BCF on separate cycles: AB → ABC (invalid) → BC.
    let b = Board::default();
    let d = b.wiring.drive;
    let mut w: Writes = vec![(100, d[0], Some(true)), (100, d[1], Some(true))];
    let mut t = 3 * MS;
    for k in 0..100usize {
        let on = d[(k + 2) % 4];
        let off = d[k % 4];
        w.push((t, on, Some(true)));
        w.push((t + 1, off, Some(false)));
        t += 3 * MS;
    }
    let mut s = sim(w, OPEN);
    let sum = s.run();
    assert_eq!(sum.drive_steps, 100.0, "{sum}");
}

#[test]
fn driving_into_a_wall_is_a_collision() {
    let b = Board::default();
    let mut w = Writes::new();
    coils(&mut w, b.wiring.drive, MS, 3 * MS, &FULL, 3000);
    let mut s = sim(
        w,
        "size 3000 3000\nstart 1500 500 90\ngoal 0 0 10 10\nwall 0 800 3000 800\n",
    );
    let sum = s.run();
    let Outcome::Collision { wall, at } = sum.outcome else {
        panic!("{sum}")
    };
    assert_eq!(wall, 0);
    // Front edge (115 mm ahead of the rear axle) reached y = 800.
    assert!((s.pose().y + 115.0 - 800.0).abs() < 0.2, "{}", s.pose());
    assert!((at.y - (s.pose().y + 45.0)).abs() < 1e-9);
}

#[test]
fn reaching_the_goal_ends_the_run() {
    let b = Board::default();
    let mut w = Writes::new();
    coils(&mut w, b.wiring.drive, MS, 3 * MS, &FULL, 3000);
    let mut s = sim(
        w,
        "size 3000 3000\nstart 1500 500 90\ngoal 1400 700 1600 800\n",
    );
    let sum = s.run();
    assert_eq!(sum.outcome, Outcome::GoalReached);
    // Footprint centre (45 mm ahead of the axle) at y = 700.
    assert!((s.pose().y + 45.0 - 700.0).abs() < 0.2);
}

fn lcd_writes(w: &mut Writes, t: &mut u64, rs: bool, byte: u8, nibbles: usize) {
    let b = Board::default();
    let ww = &b.wiring;
    let nibs = if nibbles == 1 {
        vec![byte >> 4]
    } else {
        vec![byte >> 4, byte & 0xF]
    };
    for n in nibs {
        w.push((*t, ww.lcd_rs, Some(rs)));
        for i in 0..4 {
            w.push((*t, ww.lcd_data[i], Some(n >> i & 1 != 0)));
        }
        w.push((*t + 2, ww.lcd_e, Some(true)));
        w.push((*t + 5, ww.lcd_e, Some(false)));
        *t += 10;
    }
    *t += 2 * MS;
}

#[test]
fn lcd_shows_hello() {
    let mut w = Writes::new();
    let mut t = 20 * MS;
    for _ in 0..3 {
        lcd_writes(&mut w, &mut t, false, 0x30, 1);
        t += 5 * MS;
    }
    lcd_writes(&mut w, &mut t, false, 0x20, 1);
    for c in [0x28, 0x0C, 0x01, 0x06] {
        lcd_writes(&mut w, &mut t, false, c, 2);
    }
    for &c in b"HELLO" {
        lcd_writes(&mut w, &mut t, true, c, 2);
    }
    let mut s = sim(w, OPEN);
    let sum = s.run();
    assert_eq!(sum.lcd[0], "HELLO           ");
    assert_eq!(sum.lcd_lost, 0);
    let texts: Vec<_> = s
        .events()
        .iter()
        .filter(|e| matches!(e.kind, EventKind::LcdText { .. }))
        .collect();
    assert_eq!(texts.len(), 1, "{texts:?}");
    assert!(texts[0]
        .to_string()
        .ends_with("lcd \"HELLO           \" \"                \""));
}

#[test]
fn console_line_and_pose_event() {
    let b = Board::default();
    let tx = b.wiring.console_tx;
    let bit = 5e6 / 9600.0;
    let mut w: Writes = vec![(0, tx, Some(true))];
    let mut t = 10.0 * MS as f64;
    for &c in b"GO\n" {
        let mut lv = vec![false];
        lv.extend((0..8).map(|i| c >> i & 1 != 0));
        lv.push(true);
        for (i, l) in lv.into_iter().enumerate() {
            w.push(((t + i as f64 * bit).round() as u64, tx, Some(l)));
        }
        t += 10.0 * bit;
    }
    let mut s = sim(w, OPEN);
    let sum = s.run();
    assert_eq!(sum.uart_tail, vec!["GO".to_string()]);
    let lines: Vec<String> = s.events().iter().map(|e| e.to_string()).collect();
    let i = lines
        .iter()
        .position(|l| l.contains("uart \"GO\""))
        .unwrap();
    assert!(
        lines[i + 1].contains("pose x=1500.0 y=500.0 h=90.0"),
        "{lines:?}"
    );
}

#[test]
fn sensor_voltage_reaches_the_chip_once_per_period() {
    // Wall 300 mm ahead of the servo axis (axle 500, axis 580, wall 880).
    let mut s = sim(
        vec![],
        "size 3000 3000\nstart 1500 500 90\ngoal 0 0 10 10\nwall 0 880 3000 880\n",
    );
    s.set_max_time(0.2);
    s.set_stall_time(100.0);
    let sum = s.run();
    assert_eq!(sum.outcome, Outcome::TimeLimit);
    let v = s.chip().voltage(pin("RA0"));
    assert!((v - typical_voltage(Some(300.0))).abs() < 1e-12);
    let updates: Vec<u64> = s
        .events()
        .iter()
        .filter(|e| matches!(e.kind, EventKind::Sensor { .. }))
        .map(|e| e.cycle)
        .collect();
    // The first measurement lands at 38.3 ms; later identical ones are not recorded.
    assert_eq!(updates, vec![191_500]);
}

#[test]
fn servo_pulses_turn_the_horn() {
    let b = Board::default();
    let mut w = Writes::new();
    for k in 0..20u64 {
        let t = k * 20 * MS;
        w.push((t, b.wiring.servo, Some(true)));
        w.push((t + 2000 * 5, b.wiring.servo, Some(false))); // 2.0 ms = +45°
    }
    let mut s = sim(w, OPEN);
    s.set_max_time(1.0);
    s.run();
    let ev: Vec<String> = s.events().iter().map(|e| e.to_string()).collect();
    assert!(
        ev.iter()
            .any(|e| e.ends_with("servo-pulse 2000.0us target=+45.0")),
        "{ev:?}"
    );
    // Arrival 75 ms after the first pulse ended (45° at 600°/s).
    assert!(
        ev.iter()
            .any(|e| e == &format!("{:010x} servo-at +45.0", 10_000 + 375_000)),
        "{ev:?}"
    );
    assert_eq!(s.servo_deg(), 45.0);
}

#[test]
fn chip_halt_and_time_limit_end_the_run() {
    let mut s = sim(vec![], OPEN);
    s.set_stall_time(1000.0);
    let sum = s.run();
    assert_eq!(sum.outcome, Outcome::TimeLimit);
    assert_eq!(sum.cycles, 300_000_000);
    let board = Board::default();
    let chip = ScriptChip::new(vec![]).halt_at(12_345);
    let mut s = Simulation::new(chip, board, Maze::parse("t", OPEN).unwrap(), 0).unwrap();
    let sum = s.run();
    assert_eq!(sum.outcome, Outcome::ChipStopped("scripted halt".into()));
    assert!(
        sum.to_string().starts_with(
            "outcome:   chip-stopped \"scripted halt\"\ntime:      0.002469 s (12345 cycles)"
        ),
        "{sum}"
    );
}

#[test]
fn start_overlapping_a_wall_is_refused() {
    let m = Maze::parse(
        "t",
        "size 3000 3000\nstart 1500 500 90\ngoal 0 0 10 10\nwall 0 600 3000 600\n",
    )
    .unwrap();
    let e = Simulation::new(ScriptChip::new(vec![]), Board::default(), m, 0).unwrap_err();
    assert!(e.to_string().contains("overlaps wall #1"));
}

#[test]
fn step_runs_of_both_motors_stay_in_cycle_order() {
    let b = Board::default();
    let mut w = Writes::new();
    coils(&mut w, b.wiring.drive, MS, 3 * MS, &FULL, 201);
    coils(&mut w, b.wiring.steer, MS + 7, 3 * MS, &FULL, 51);
    // Reverse the steering after a pause.
    coils(
        &mut w,
        b.wiring.steer,
        400 * MS,
        3 * MS,
        &[0b1001, 0b1100, 0b0110, 0b0011],
        20,
    );
    let mut s = sim(w, OPEN);
    s.run();
    let ev = s.events();
    assert!(ev.windows(2).all(|p| p[0].cycle <= p[1].cycle));
    let total = |m: Motor| -> f64 {
        ev.iter()
            .filter_map(|e| match e.kind {
                EventKind::Steps { motor, steps, .. } if motor == m => Some(steps),
                _ => None,
            })
            .sum()
    };
    assert_eq!(total(Motor::Drive), 200.0);
    // 50 right, then 20 patterns from DA back: 1 step to re-phase + 19 left.
    assert!((total(Motor::Steer) - s.steer_deg() * (2048.0 / 360.0)).abs() < 1e-9);
    assert!(ev.iter().any(
        |e| matches!(e.kind, EventKind::Steps { motor: Motor::Steer, steps, .. } if steps < 0.0)
    ));
}
