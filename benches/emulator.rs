//! Emulated instruction cycles per wall-clock second on the benchmark
//! programs of shared/bench (copied to benches/data, assembled by gpasm):
//! `loop.asm` (core only) and `periph.asm` (TMR0 interrupt, TMR1, ADC).
//!
//! The third row is a whole maze run: the default firmware in m1 with every
//! device of the board (sensor, servo, both steppers, LCD, console).
//!
//! Run with `cargo bench --bench emulator`. It prints figures and asserts
//! nothing about time (a benchmark, never a timed test). `picsim bench` and
//! `benches/run.sh` print the same rows plus gpsim's speed on the same
//! images (when gpsim is installed) and the callgrind figure. For stable,
//! machine-independent numbers count host instructions with callgrind at two
//! cycle counts and take the difference, which removes start-up:
//! `valgrind --tool=callgrind --callgrind-out-file=cg.N target/release/picsim run benches/data/loop.hex --cycles N`
//! for N = 2000000 and 6000000; host instructions per emulated cycle =
//! (Ir(6M) - Ir(2M)) / 4M, Ir being the `summary:` line of cg.N.

use std::time::Instant;

use picsim_emulator::loader::load_hex;
use picsim_emulator::{Mcu, McuOptions};
use picsim_peripherals::{builtin_maze, Board, Simulation};

/// The library's adapter of the chip to the board (its input recording and
/// replay serve `picsim bench`, not this bench).
use picsim::McuChip;

fn bench_maze(maze: &str) {
    let fw = picsim_firmware_asm::firmware::build_default().expect("the default firmware builds");
    let mut best = f64::MAX;
    let mut end = (0, 0.0, String::new());
    for _ in 0..3 {
        let board = Board::default();
        let mcu = Mcu::new(
            &fw.image,
            McuOptions {
                clock_hz: board.clock_hz as u32,
                vdd: board.supply_v,
                ..McuOptions::default()
            },
        );
        let m = builtin_maze(maze)
            .expect("built-in maze")
            .expect("valid maze");
        let mut sim = Simulation::new(McuChip::new(mcu), board, m, 0).expect("robot fits");
        sim.set_recording(false);
        let t = Instant::now();
        let s = sim.run();
        best = best.min(t.elapsed().as_secs_f64());
        end = (s.cycles, s.seconds, s.outcome.to_string());
    }
    let rate = end.0 as f64 / best;
    println!(
        "{:<12} {:>12} cycles in {:>7.3} s  = {:>7.1} M cycles/s  ({:.1} robot-s per wall-s, {})",
        format!("maze {maze}"),
        end.0,
        best,
        rate / 1e6,
        end.1 / best,
        end.2
    );
}

fn bench(name: &str, hex: &str, cycles: u64) {
    let image = load_hex(name, hex).expect("benchmark HEX is valid");
    // Warm up once, then take the best of three.
    let mut best = f64::MAX;
    let mut end_state = (0, 0);
    for _ in 0..3 {
        let mut mcu = Mcu::new(&image, McuOptions::default());
        let t = Instant::now();
        mcu.run_until(cycles);
        let dt = t.elapsed().as_secs_f64();
        best = best.min(dt);
        end_state = (mcu.cycle(), mcu.pc());
    }
    let rate = end_state.0 as f64 / best;
    println!(
        "{name:<12} {:>12} cycles in {:>7.3} s  = {:>7.1} M cycles/s  ({:.1}x real time at 20 MHz)",
        end_state.0,
        best,
        rate / 1e6,
        rate / 5e6
    );
}

fn main() {
    let cycles: u64 = std::env::var("PICSIM_BENCH_CYCLES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200_000_000);
    bench("loop.asm", include_str!("data/loop.hex"), cycles);
    bench("periph.asm", include_str!("data/periph.hex"), cycles);
    bench_maze("m1");
}
