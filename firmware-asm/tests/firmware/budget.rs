//! The budget figures of the committed firmware, measured by
//! `firmware::measure` (the limits of `budget/robot.budget` are checked by
//! `picsim budget`, tests/budget.rs).

use std::sync::OnceLock;

use picsim_firmware_asm::asm::StackDepth;
use picsim_firmware_asm::firmware::*;

use crate::built;

fn measured() -> &'static Measurements {
    static M: OnceLock<Measurements> = OnceLock::new();
    M.get_or_init(|| measure(&built().image).expect("measurable"))
}

#[test]
fn measured_figures() {
    let m = measured();
    let b = built();
    // ann.inc's contract: 542 worst, 535 best (measured on the emulated chip by the generator)
    assert_eq!((m.ann_cycles, m.ann_cycles_best), (542, 535));
    // a scan: 6 readings with waits of 55 ms after 110/185 ms servo moves
    let s = m.scan_cycles as f64 / CYCLES_PER_S as f64;
    assert!((1.13..1.16).contains(&s), "scan {s} s");
    assert!((25..=45).contains(&m.isr_cycles), "isr {}", m.isr_cycles);
    let StackDepth::Bounded(static_depth) = b.report.stack_depth else {
        panic!("unbounded stack")
    };
    assert_eq!(m.stack_static, Some(static_depth));
    assert_eq!(m.stack_static, Some(5));
    assert!(m.stack_runtime <= static_depth && m.stack_runtime >= 4);
    assert_eq!(m.program_words, b.report.program_words);
    assert_eq!(m.ram_bytes, Some(b.report.ram_bytes));
    assert_eq!(m.ram_bytes, Some(63));
}

#[test]
fn image_without_symbols_is_an_error() {
    let mut image = built().image.clone();
    image.symbols.clear();
    assert_eq!(measure(&image), Err(MeasureError::NoSymbol("scan")));
}

#[test]
fn measure_with_a_halting_decision() {
    // all obstacles: 11111 -> no movement; the run ends at the time limit
    let m = measure_with(&built().image, std::sync::Arc::new(|_| 2.4)).unwrap();
    assert_eq!(m.ann_cycles, measured().ann_cycles);
    assert!(m.scan_cycles.abs_diff(measured().scan_cycles) < 1000);
    assert!(m.stack_runtime <= 8);
}
