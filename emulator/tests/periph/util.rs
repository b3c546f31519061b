//! Shared helpers of the peripheral tests (`crate::util`).

use picsim_emulator::image::Image;
use picsim_emulator::isa::{encode, Insn};
use picsim_emulator::{Mcu, McuOptions};

/// Config word: HS oscillator, WDT off, LVP off, PWRT on (the robot's).
pub const CFG_HS_NOWDT: u16 = 0x3F72;
/// Config word: RC oscillator, WDT off.
pub const CFG_RC_NOWDT: u16 = 0x3FFB;
/// Config word: HS oscillator, WDT on, LVP off.
pub const CFG_HS_WDT: u16 = 0x3F76;

/// A 20 MHz chip running `insns` from address 0 (the rest is erased flash:
/// `addlw 0xff`, one cycle each).
pub fn chip(insns: &[Insn], config: u16) -> Mcu {
    let mut img = Image::default();
    for (i, &insn) in insns.iter().enumerate() {
        img.program[i] = Some(encode(insn));
    }
    img.config = Some(config);
    Mcu::new(&img, McuOptions::default())
}

/// A chip that executes one-cycle instructions forever (erased flash), so
/// `run_until(c)` stops exactly at `c`.
pub fn idle_chip() -> Mcu {
    chip(&[], CFG_HS_NOWDT)
}

/// Run to exactly cycle `c` (the test programs use 1-cycle instructions).
pub fn run_to(m: &mut Mcu, c: u64) {
    while m.cycle() < c {
        if m.run_until(c) != picsim_emulator::StopReason::PinChange {
            break;
        }
    }
    assert_eq!(m.cycle(), c, "overshot");
}

/// Load a gpasm HEX test program from `tests/programs/`.
pub fn program(name: &str) -> Mcu {
    let path = format!("{}/tests/programs/{name}.hex", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let img = picsim_emulator::loader::load_hex(&path, &text).expect("hex");
    Mcu::new(&img, McuOptions::default())
}

/// Run a self-checking program until it writes its result byte (RAM
/// `result`, 0 while running; 1 = pass, anything else = the failing check)
/// or `max` cycles pass; then check that it sits in `done: goto done`.
pub fn run_program(name: &str, max: u64, result: u16) -> (Mcu, u8) {
    let mut m = program(name);
    while m.cycle() < max && m.peek(result) == 0 {
        let c = m.cycle();
        m.run_until(c + 200);
    }
    let v = m.peek(result);
    let c = m.cycle();
    m.run_until(c + 10);
    let pc = m.pc();
    m.run_until(c + 21);
    // `done: goto done` (or `done: clrwdt / goto done`).
    assert!(m.pc().abs_diff(pc) <= 1, "{name}: not parked in done loop");
    (m, v)
}

/// A proptest configuration of `cases` cases whose failure seeds are kept
/// beside the test's source file (`<module>.proptest-regressions`, e.g.
/// `periph/props.proptest-regressions`), as they were when every module
/// was a binary of its own. (Proptest's default would put them in
/// `tests/proptest-regressions/<module>.txt`, having found `main.rs`, where
/// the modules of different binaries would share names.)
pub fn proptest_config(cases: u32) -> proptest::test_runner::Config {
    proptest::test_runner::Config {
        cases,
        failure_persistence: Some(Box::new(
            proptest::test_runner::FileFailurePersistence::WithSource("proptest-regressions"),
        )),
        ..proptest::test_runner::Config::default()
    }
}
