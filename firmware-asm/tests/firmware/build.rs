//! Building the robot firmware: our assembler vs gpasm, the outputs, the
//! constants the firmware was designed with.

use std::path::PathBuf;
use std::process::Command;

use picsim_emulator::image::SymbolKind;
use picsim_emulator::loader::{load_elf, load_hex};
use picsim_firmware_asm::ann::CodegenOptions;
use picsim_firmware_asm::asm::StackDepth;
use picsim_firmware_asm::firmware::*;

use crate::built;

fn constant(name: &str) -> u32 {
    built()
        .image
        .symbol(name)
        .unwrap_or_else(|| panic!("no symbol {name}"))
        .value
}

#[test]
fn config_word_is_hs_wdt_off_lvp_off_pwrte_boden_cp_off() {
    // _HS_OSC 3FFE & _WDT_OFF 3FFB & _LVP_OFF 3F7F & _PWRTE_ON 3FF7
    // & _BODEN_ON 3FFF & _CP_OFF 3FFF
    assert_eq!(built().image.config, Some(0x3F72));
}

#[test]
fn generated_source_is_one_file_with_ann_inc_inlined() {
    let b = built();
    assert!(!b.asm.contains(ANN_INCLUDE));
    assert!(b.asm.contains("#include <p16f877a.inc>"));
    assert!(b.asm.contains(&b.ann_inc));
    assert!(b.asm.contains("ann_forward:"));
    assert_eq!(b.asm.matches("\n        end\n").count(), 1);
    assert!(b.listing.contains("ann_forward"));
}

#[test]
fn report_matches_the_image() {
    let b = built();
    assert_eq!(b.report.program_words as usize, b.image.words_used());
    assert_eq!(b.report.page_words[1..], [0, 0, 0], "all code in page 0");
    assert_eq!(b.report.ram_bytes, constant("FW_RAM_BYTES"));
    assert_eq!(b.report.ram_bytes, 63);
    assert_eq!(b.report.stack_depth, StackDepth::Bounded(5));
    assert_eq!(b.report.isr_depth, StackDepth::Bounded(1));
    // the routines the measurements need are code symbols
    for name in [
        "scan",
        "ann_forward",
        "isr",
        "isr_end",
        "halt_loop",
        "main_loop",
    ] {
        let s = b.image.symbol(name).unwrap();
        assert_eq!(s.kind, SymbolKind::Code, "{name}");
    }
    assert_eq!(constant("isr"), 4);
    // the tanh table is at 0x700, the code below it
    assert!(b.image.program[0x700].is_some());
    assert!(constant("code_end") < 0x700);
}

#[test]
fn hex_and_elf_round_trip() {
    let b = built();
    let h = load_hex("robot.hex", &b.hex).unwrap();
    assert_eq!(h.program, b.image.program);
    assert_eq!(h.config, b.image.config);
    let e = load_elf("robot.elf", &b.elf).unwrap();
    assert_eq!(e.program, b.image.program);
    assert_eq!(
        e.symbol("ann_forward").map(|s| s.value),
        Some(constant("ann_forward"))
    );
    assert_eq!(e.symbol("scan").map(|s| s.value), Some(constant("scan")));
}

#[test]
fn design_constants() {
    assert_eq!(constant("TH"), 95);
    assert_eq!(constant("STRAIGHT_STEPS"), 1400);
    assert_eq!(constant("STEER_STEPS"), 341);
    assert_eq!(constant("TURN_STEPS"), 835);
    assert_eq!(constant("STEP_100US"), 25);
    // steering: 60 deg of a 2048-step revolution
    assert_eq!(
        (60.0f64 * 2048.0 / 360.0).round() as u32,
        constant("STEER_STEPS")
    );
    // the turn: bicycle model, wheelbase 100 mm, 152.4 mm per 1400 steps
    let delta = (constant("STEER_STEPS") as f64 * 360.0 / 2048.0).to_radians();
    let r = 100.0 / delta.tan();
    let steps = std::f64::consts::FRAC_PI_2 * r / (152.4 / 1400.0);
    assert!((steps - 835.0).abs() < 0.5, "{steps}");
    // servo waits cover slew (600 deg/s) + one 20 ms frame + the pulse
    assert!(constant("SERVO45_MS") as f64 >= 45.0 / 0.6 + 22.5);
    assert!(constant("SERVO90_MS") as f64 >= 90.0 / 0.6 + 22.5);
    // the sensor wait covers the longest period (38.3 + 9.6 ms)
    assert!(constant("SENSOR_MS") as f64 > 47.9);
}

#[test]
fn servo_steps_keep_the_isr_update_safe() {
    // The ISR adds a step to CCPR1 a byte at a time; the intermediate value
    // must not be at or just ahead of Timer1: low bytes away from 0 and 0xFF.
    let unit = constant("SRV_UNIT");
    let frame = constant("SRV_FRAME");
    assert_eq!((unit, frame), (1250, 50_000));
    for i in 1..=5 {
        let hi = i * unit;
        let lo = frame - hi;
        for step in [hi, lo] {
            assert!((0x40..=0xF0).contains(&(step & 0xFF)), "step {step:#06X}");
        }
        // 2.5 Timer1 counts per microsecond: 500..2500 us
        assert_eq!(hi * 2 / 5, 500 * i);
    }
}

#[test]
fn build_with_options_and_bad_weights() {
    let opts = BuildOptions {
        ann: CodegenOptions {
            table_org: 0x600,
            ..CodegenOptions::default()
        },
    };
    let b = build(DEFAULT_WEIGHTS, &opts).unwrap();
    assert!(b.image.program[0x600].is_some());
    assert!(b.image.program[0x700].is_none());
    assert_eq!(b.report.program_words, built().report.program_words);
    assert!(matches!(
        build("picsim-ann-weights 99\n", &BuildOptions::default()),
        Err(FirmwareError::Ann(_))
    ));
    let same = build(DEFAULT_WEIGHTS, &BuildOptions::default()).unwrap();
    assert_eq!(same.hex, built().hex);
}

fn gpasm() -> Option<PathBuf> {
    let ok = Command::new("gpasm").arg("--version").output().ok()?;
    ok.status.success().then(|| PathBuf::from("gpasm"))
}

#[test]
fn gpasm_assembles_the_generated_source_to_the_same_bytes() {
    let Some(gpasm) = gpasm() else {
        println!("note: gpasm not found; skipping the gputils comparison");
        return;
    };
    let b = built();
    let dir = std::env::temp_dir().join(format!("picsim-fw-gpasm-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let src = dir.join("robot.asm");
    std::fs::write(&src, &b.asm).unwrap();
    let out = Command::new(gpasm)
        .current_dir(&dir)
        .args(["-o", "robot.hex", "robot.asm"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "gpasm failed:\n{}{}",
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    let theirs = std::fs::read_to_string(dir.join("robot.hex")).unwrap();
    let _ = std::fs::remove_dir_all(&dir);
    let image = load_hex("gpasm.hex", &theirs).unwrap();
    assert_eq!(image.program, b.image.program);
    assert_eq!(image.config, b.image.config);
    assert_eq!(theirs, b.hex, "HEX text identical");
}
