//! The committed firmware on the emulator with the robot board (its
//! plug-in devices, no maze): decisions for all 32 input patterns (UART and
//! LCD), the scan order and its waits, the moves, the halt, and the servo
//! pulse train.

use std::sync::{Arc, OnceLock};

use picsim_emulator::image::Image;
use picsim_emulator::StopReason;
use picsim_firmware_asm::ann::{parse_weights, quantize, table41, Decision};
use picsim_firmware_asm::firmware::*;
use picsim_peripherals::devices::stepper::StepperMotor;

/// 2.4 V (ADRESH 122, ≈ 9.5 cm: obstacle) and 0.5 V (ADRESH 25: far).
const NEAR_V: f64 = 2.4;
const FAR_V: f64 = 0.5;
const MS: u64 = CYCLES_PER_S / 1000;

fn image() -> &'static Image {
    &crate::built().image
}

fn adc8(v: f64) -> u8 {
    (((v / 5.0) * 1024.0).floor() as u16 >> 2) as u8
}

/// The sensor for a pattern: bit 4 (X1) at −90°, ..., bit 0 (X5) at +90°;
/// far at any other angle.
fn sensor_for(pattern: u8) -> SensorFn {
    Arc::new(move |deg: f64| {
        let bit = match deg.round() as i32 {
            -90 => 4,
            -45 => 3,
            0 => 2,
            45 => 1,
            90 => 0,
            _ => return FAR_V,
        };
        if pattern >> bit & 1 == 1 {
            NEAR_V
        } else {
            FAR_V
        }
    })
}

fn bits(p: u8) -> String {
    format!("{p:05b}")
}

/// The expected decision: the firmware's integer net, modelled on the host.
fn expected(p: u8) -> Decision {
    quantize(&parse_weights(DEFAULT_WEIGHTS).unwrap())
        .unwrap()
        .decide(p)
}

struct Outcome {
    lines: Vec<String>,
    lcd: [String; 2],
    lcd_lost: u64,
    lcd_executed: u64,
}

/// Every pattern once, from reset to its first UART line (two threads).
fn outcomes() -> &'static Vec<Outcome> {
    static O: OnceLock<Vec<Outcome>> = OnceLock::new();
    O.get_or_init(|| {
        let run = |p: u8| {
            let mut b = RobotBench::new(image(), sensor_for(p));
            let lines = b.run_lines(1, 5 * CYCLES_PER_S);
            // let the report's LCD writes finish too
            let c = b.cycle();
            b.run_until(c + 20 * MS);
            Outcome {
                lines,
                lcd: b.lcd().visible(),
                lcd_lost: b.lcd().lost(),
                lcd_executed: b.lcd().executed(),
            }
        };
        std::thread::scope(|s| {
            let odd = s.spawn(move || {
                (0u8..32)
                    .filter(|p| p % 2 == 1)
                    .map(run)
                    .collect::<Vec<_>>()
            });
            let even: Vec<Outcome> = (0u8..32).filter(|p| p % 2 == 0).map(run).collect();
            let odd = odd.join().unwrap();
            let mut all = Vec::new();
            for (e, o) in even.into_iter().zip(odd) {
                all.push(e);
                all.push(o);
            }
            all
        })
    })
}

#[test]
fn every_pattern_prints_its_bits_and_decision() {
    for (p, o) in outcomes().iter().enumerate() {
        let p = p as u8;
        let want = format!("{} {}\r\n", bits(p), expected(p).letter());
        assert_eq!(o.lines, vec![want], "pattern {}", bits(p));
    }
    // the decisions are the paper's moves: all four occur
    let letters: String = outcomes()
        .iter()
        .map(|o| o.lines[0].as_bytes()[6] as char)
        .collect();
    for l in ['S', 'L', 'R', 'X'] {
        assert!(letters.contains(l), "{letters}");
    }
}

#[test]
fn table_rows_decide_as_the_paper_says() {
    let rows = table41();
    assert_eq!(rows.len(), 14);
    for row in rows {
        let line = &outcomes()[row.pattern as usize].lines[0];
        assert_eq!(
            line,
            &format!("{} {}\r\n", bits(row.pattern), row.target.letter()),
            "table row {}",
            bits(row.pattern)
        );
    }
}

#[test]
fn lcd_shows_bits_decision_and_readings() {
    let near = format!("{:02X}", adc8(NEAR_V));
    let far = format!("{:02X}", adc8(FAR_V));
    assert_eq!((near.as_str(), far.as_str()), ("7A", "19"));
    for (p, o) in outcomes().iter().enumerate() {
        let p = p as u8;
        let l0 = format!("X={} D={}     ", bits(p), expected(p).letter());
        let readings: Vec<&str> = (0..5)
            .map(|i| {
                if p >> (4 - i) & 1 == 1 {
                    near.as_str()
                } else {
                    far.as_str()
                }
            })
            .collect();
        let l1 = format!("{} ", readings.join(" ")) + " ";
        assert_eq!(o.lcd, [l0, l1], "pattern {}", bits(p));
        assert_eq!(o.lcd_lost, 0, "no strobe while busy");
        // Init, clear, two addresses and 32 characters at least.
        assert!(o.lcd_executed > 30, "{} LCD instructions", o.lcd_executed);
    }
}

/// Cycles of each `bsf ADCON0,GO` (the readings) during a run.
#[derive(Default)]
struct GoWatch(Vec<u64>);

impl picsim_emulator::Observer for GoWatch {
    fn step(&mut self, _: &picsim_emulator::Mcu, s: picsim_emulator::Step) {
        // bsf ADCON0,GO = 01 01bb bfff ffff with b = 2, f = 0x1F
        if let picsim_emulator::Step::Insn {
            cycle, op: 0x151F, ..
        } = s
        {
            self.0.push(cycle);
        }
    }
}

#[test]
fn scan_order_and_waits() {
    let mut b = RobotBench::with_observer(image(), sensor_for(0b10001), GoWatch::default());
    let end = 3 * CYCLES_PER_S;
    b.run_until(end);
    assert_eq!(b.uart_text(), "10001 S\r\n");
    let go = b.observer();
    // servo angles of the pulse train, consecutive repeats merged
    let cycles_per_us = b.cycles_per_second() / 1e6;
    let mut angles: Vec<(u64, i32)> = Vec::new();
    for &(fall, width) in b.pulses() {
        let deg = ((width as f64 / cycles_per_us - 1500.0) * 0.09).round() as i32;
        if angles.last().map(|a| a.1) != Some(deg) {
            angles.push((fall, deg));
        }
    }
    let order: Vec<i32> = angles.iter().map(|a| a.1).collect();
    assert_eq!(order, [0, -45, -90, 0, 45, 90, 0]);
    // six readings: 0, then one after each of the next five moves
    assert_eq!(go.0.len(), 6);
    for (k, &read) in go.0.iter().enumerate().skip(1) {
        let (changed, deg) = angles[k];
        let moved = (deg - angles[k - 1].1).unsigned_abs() as f64;
        // the new target is set at the end of the first new pulse; then slew
        // at 600 deg/s, then a whole sensor period (38.3 + 9.6 ms)
        let need = (moved / 600.0 + 0.0479) * CYCLES_PER_S as f64;
        let got = (read - changed) as f64;
        assert!(got > need, "reading {k} at {deg}: {got} <= {need} cycles");
        assert!(
            got < need + 0.1 * CYCLES_PER_S as f64,
            "reading {k} waits too long"
        );
    }
    // the first reading is more than a sensor period after power-up
    assert!(go.0[0] > 48 * MS);
    // one pulse per 20 ms frame (the fall moves by a width change)
    for w in b.pulses().windows(2) {
        let d = w[1].0 - w[0].0;
        assert!((17 * MS..=23 * MS).contains(&d), "{d}");
    }
}

/// Steps of each motor in order: (motor 0 = drive / 1 = steering, full
/// steps, signed), consecutive steps of the same motor and direction merged.
fn step_runs(log: &[(u64, u8)]) -> Vec<(u8, i64)> {
    let mut runs: Vec<(u8, i64)> = Vec::new();
    let mut prev = [None::<u8>; 2];
    for &(_, v) in log {
        for m in 0..2u8 {
            let pat = if m == 0 { v & 0xF } else { v >> 4 };
            if pat == 0 {
                continue;
            }
            let Some(old) = prev[m as usize].replace(pat) else {
                continue;
            };
            let d = decode_stepper(&[(0, old), (1, pat)]).net_full_steps;
            if d == 0 {
                continue;
            }
            match runs.last_mut() {
                Some((lm, n)) if *lm == m && (*n > 0) == (d > 0) => *n += d,
                _ => runs.push((m, d)),
            }
        }
    }
    runs
}

/// Run a pattern to its first line, then `after` more; the coil log
/// (PORTB) from the line on, and the bench.
fn run_move(pattern: u8, after: u64) -> (RobotBench, Vec<(u64, u8)>) {
    let mut b = RobotBench::new(image(), sensor_for(pattern));
    b.run_lines(1, 5 * CYCLES_PER_S);
    // from the start bit of the line's first byte: the move starts after the
    // report (the last bytes are still being shifted out then)
    let t = b.mcu().usart_tx_log()[0].cycle;
    b.run_until(t + after);
    let log = b.coils().iter().copied().filter(|&(c, _)| c >= t).collect();
    (b, log)
}

fn min_step_interval(log: &[(u64, u8)]) -> u64 {
    let lo: Vec<(u64, u8)> = log.iter().map(|&(c, v)| (c, v & 0xF)).collect();
    let hi: Vec<(u64, u8)> = log.iter().map(|&(c, v)| (c, v >> 4)).collect();
    decode_stepper(&lo)
        .min_interval
        .min(decode_stepper(&hi).min_interval)
}

/// The board's stepper models: (drive, steering) net half-steps, after
/// checking that neither lost a step or saw an invalid pattern.
fn rotors(b: &RobotBench) -> (i64, i64) {
    let pos = |name: &str| {
        let m = b.bench().device_as::<StepperMotor>(name).unwrap();
        assert_eq!((m.rotor().lost(), m.rotor().invalid()), (0, 0), "{name}");
        m.rotor().position()
    };
    (pos("drive"), pos("steer"))
}

#[test]
fn straight_is_1400_drive_steps() {
    let (b, log) = run_move(0b10001, 4 * CYCLES_PER_S);
    assert_eq!(step_runs(&log), [(0, 1400)]);
    assert_eq!(rotors(&b), (2800, 0));
    // 2.5 ms per step (400 steps/s), under the motor's 500 steps/s
    let min = min_step_interval(&log);
    assert!((12_500..12_700).contains(&min), "{min}");
    // released after the move; the next scan has started (servo at -45)
    assert_eq!(log.last().unwrap().1, 0);
    assert_eq!(b.coils().last().unwrap().1, 0);
    assert!(b.pulses().iter().any(|&(c, w)| c > log[0].0 && w == 5000));
}

#[test]
fn left_turn_steers_drives_and_steers_back() {
    let (b, log) = run_move(0b01111, 9 * CYCLES_PER_S / 2);
    assert_eq!(step_runs(&log), [(1, -341), (0, 835), (1, 341)]);
    assert_eq!(rotors(&b), (1670, 0));
    assert!(min_step_interval(&log) >= 12_500);
    assert_eq!(log.last().unwrap().1, 0, "both motors released");
}

#[test]
fn right_turn_mirrors_the_left() {
    let (b, log) = run_move(0b11110, 9 * CYCLES_PER_S / 2);
    assert_eq!(step_runs(&log), [(1, 341), (0, 835), (1, -341)]);
    assert_eq!(rotors(&b), (1670, 0));
    assert_eq!(log.last().unwrap().1, 0);
}

#[test]
fn no_movement_halts_with_motors_off() {
    let (mut b, log) = run_move(0b11111, 0);
    assert!(log.iter().all(|&(_, v)| v == 0));
    let t = b.cycle();
    b.run_until(t + 2 * CYCLES_PER_S);
    assert_eq!(b.uart_text(), "11111 X\r\n", "no further scan");
    assert!(
        b.coils().iter().all(|&(_, v)| v == 0),
        "steppers never energised"
    );
    let halt = image().symbol("halt_loop").unwrap().value as u16;
    assert_eq!(b.mcu().pc(), halt);
    // the servo keeps its 0 deg pulses
    let late: Vec<_> = b.pulses().iter().filter(|&&(c, _)| c > t).collect();
    assert_eq!(late.len(), 100);
    assert!(late.iter().all(|&&(_, w)| w == 7500));
}

#[test]
fn servo_pulse_train_survives_ccpr1_at_zero() {
    // Stop in the ISR at the end of a pulse and move CCPR1 so that the
    // next rise would be scheduled at 0000h.
    let mut b = RobotBench::new(image(), sensor_for(0));
    b.run_until(30 * MS);
    let fell = image().symbol("isr_fell").unwrap().value as u16;
    b.mcu_mut().set_breakpoint(Some(fell));
    assert_eq!(b.run_until(CYCLES_PER_S), StopReason::Breakpoint(fell));
    b.mcu_mut().set_breakpoint(None);
    let low_0deg: u32 = 50_000 - 3 * 1250;
    let x = (0x1_0000 - low_0deg) as u16;
    b.mcu_mut().poke(0x15, x as u8); // CCPR1L
    b.mcu_mut().poke(0x16, (x >> 8) as u8); // CCPR1H
    let n = b.pulses().len();
    let t = b.cycle();
    b.run_until(t + 100);
    assert_eq!((b.mcu().peek(0x16), b.mcu().peek(0x15)), (0x00, 0x01));
    b.run_until(t + 80 * MS);
    assert!(b.pulses().len() >= n + 2, "pulses continue");
}

/// W, STATUS and PCLATH at each interrupt and after its RETFIE.
#[derive(Default)]
struct ContextWatch {
    at_entry: Option<(u8, u8, u8)>,
    checked: u64,
    mismatches: Vec<String>,
}

impl picsim_emulator::Observer for ContextWatch {
    fn step(&mut self, mcu: &picsim_emulator::Mcu, s: picsim_emulator::Step) {
        let ctx = (mcu.w(), mcu.status(), mcu.peek(0x0A));
        match s {
            picsim_emulator::Step::Interrupt { .. } => self.at_entry = Some(ctx),
            picsim_emulator::Step::Insn { op: 0x0009, .. } => {
                if let Some(e) = self.at_entry.take() {
                    self.checked += 1;
                    if e != ctx {
                        self.mismatches.push(format!("{e:02X?} -> {ctx:02X?}"));
                    }
                }
            }
            _ => {}
        }
    }
}

#[test]
fn isr_restores_w_status_pclath() {
    // through power-up, a scan, the ANN, the report and part of the move
    let mut b = RobotBench::with_observer(image(), sensor_for(0b01111), ContextWatch::default());
    b.run_until(8 * CYCLES_PER_S);
    let w = b.observer();
    assert!(w.checked > 700, "{}", w.checked);
    assert!(
        w.mismatches.is_empty(),
        "{:?}",
        &w.mismatches[..w.mismatches.len().min(5)]
    );
}
