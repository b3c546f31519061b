//! Assembles a generated 10,000-line program and prints the time, wall
//! clock and CPU (plain harness; no timed assertions; the target, 30 ms in
//! a release build, and the figures are in benches/README.md).
//! Run: `cargo bench -p picsim-firmware-asm` (`-- --runs N` for N runs).

use std::time::Instant;

use picsim_firmware_asm::asm::{assemble_str, to_hex, AsmOptions, HexFormat};

#[path = "../tests/asm/bench_program.rs"]
mod bench_program;
use bench_program::program;

fn main() {
    let src = program(10_000);
    // `--emit FILE` writes the program (used by tests/corpus/regen.sh).
    let args: Vec<String> = std::env::args().collect();
    if let Some(i) = args.iter().position(|a| a == "--emit") {
        let path = args.get(i + 1).expect("--emit needs a file name");
        std::fs::write(path, &src).expect("write the program");
        return;
    }
    assert_eq!(src.lines().count(), 10_000);
    // `--runs N`: N timed runs instead of 20 (`--runs 0` under callgrind:
    // one assembly, the warm-up).
    let runs = match args.iter().position(|a| a == "--runs") {
        Some(i) => args
            .get(i + 1)
            .and_then(|n| n.parse().ok())
            .expect("--runs needs a count"),
        None => 20,
    };
    let opts = AsmOptions::default();
    // Warm-up, then the best of 20, in wall-clock time and in the process's
    // CPU time (the assembler runs on a thread of its own, for its stack),
    // which a loaded machine disturbs less.
    let a = assemble_str("bench.asm", &src, &opts).expect("bench program assembles");
    let (mut best, mut best_cpu) = (f64::MAX, f64::MAX);
    for _ in 0..runs {
        let (t, c) = (Instant::now(), cpu_time::ProcessTime::now());
        let a = assemble_str("bench.asm", &src, &opts).expect("bench program assembles");
        let hex = to_hex(&a.image, HexFormat::Inhx32);
        std::hint::black_box(hex);
        best_cpu = best_cpu.min(c.elapsed().as_secs_f64());
        best = best.min(t.elapsed().as_secs_f64());
    }
    println!(
        "assemble 10,000 lines ({} words): {:.1} ms wall, {:.1} ms CPU (best of {runs})",
        a.image.words_used(),
        best * 1e3,
        best_cpu * 1e3
    );
}
