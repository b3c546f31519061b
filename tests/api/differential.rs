//! Differential testing against gpsim: 200 generated programs
//! (tools/difftest/src/gen.rs, seeds 1_000_001..=1_000_200) are assembled
//! with gpasm and run on gpsim (shared/oracle/gpsim-trace) and on picsim;
//! their instruction traces and final dumps are compared
//! (tools/difftest/src/compare.rs). Every disagreement must be explained by
//! one of the classification rules, each tied to a DIVERGENCES.md entry.
//!
//! Needs `gpasm` and `gpsim` on PATH and the gpsim-trace harness
//! (`$GPSIM_TRACE`, or shared/oracle/gpsim-trace beside the repository);
//! without them the test prints a skip note and passes. The full run is
//! `cargo run --release --manifest-path tools/difftest/Cargo.toml -- --count 5000 --seed 1`.

use crate::gen;
use crate::runner;

use std::path::Path;

/// The generator is deterministic: the same seed gives the same program,
/// and different seeds give different programs.
#[test]
fn generator_is_deterministic() {
    let a = gen::generate(7);
    let b = gen::generate(7);
    assert_eq!(a.source, b.source);
    assert_eq!(a.cycles, b.cycles);
    assert_ne!(gen::generate(8).source, a.source);
    assert!(a.source.contains("\ndone\n    goto done\n"));
}

/// Generated programs assemble with picsim's own assembler (gpasm-compatible)
/// and reach `done` on picsim within their cycle limit (except those with a
/// 9-level call chain, whose outermost return goes astray on the
/// datasheet's circular stack).
#[test]
fn generated_programs_reach_done_on_picsim() {
    use picsim_emulator::{Mcu, McuOptions, StopReason};
    use picsim_firmware_asm::asm::{assemble_str, AsmOptions};
    let mut reached = 0;
    for seed in 1..=40 {
        let p = gen::generate(seed);
        let asm = assemble_str("p.asm", &p.source, &AsmOptions::default())
            .unwrap_or_else(|e| panic!("seed {seed}: {e}\n{}", p.source));
        let done = asm.image.symbol("done").expect("label done").value as u16;
        let mut mcu = Mcu::new(&asm.image, McuOptions::default());
        mcu.set_breakpoint(Some(done));
        let stop = mcu.run_until(p.cycles);
        if p.ninth_call {
            continue;
        }
        assert_eq!(stop, StopReason::Breakpoint(done), "seed {seed}");
        reached += 1;
    }
    assert!(reached >= 30, "{reached}");
}

#[test]
fn picsim_agrees_with_gpsim_on_200_generated_programs() {
    let repo = Path::new(env!("CARGO_MANIFEST_DIR"));
    let Some(gt) = runner::find_gpsim_trace(repo) else {
        eprintln!("skipped: gpsim-trace not found (set GPSIM_TRACE)");
        return;
    };
    if !runner::on_path("gpasm") || !runner::on_path("gpsim") {
        eprintln!("skipped: gpasm and gpsim are not both on PATH");
        return;
    }
    let dir = std::env::temp_dir().join(format!("picsim-differential-{}", std::process::id()));
    let s = runner::run_many(1_000_001, 200, 4, &gt, &dir, false, &|_, _| {});
    eprintln!("{s}");
    assert_eq!(s.programs, 200);
    assert!(
        s.errors.is_empty(),
        "harness errors (programs kept in {}):\n{s}",
        dir.display()
    );
    assert!(
        s.unclassified.is_empty(),
        "unclassified disagreements (programs kept in {}):\n{s}",
        dir.display()
    );
    // The comparison really compared something.
    assert!(s.records > 200 * 50, "{s}");
    assert!(s.agreed > 100, "{s}");
    let _ = std::fs::remove_dir_all(&dir);
}

/// DIVERGENCES.md #10 (and #9), picsim's side: with PR2 = 4 and Timer2 on
/// from cycle 6, TMR2 reads 01 03 00 02 04 01 03 00 at cycles 6, 8, ..., 20
/// (the match increment resets it to 00h; gpsim reads 05 there); with the
/// postscaler at 1:2 TMR2IF is visible to the PIR1 read at cycle 15 (gpsim:
/// 17). After `clrf TMR2` while running, TMR2 restarts from 00h and still
/// resets at PR2 (gpsim loses the match, #9).
#[test]
fn timer2_match_resets_to_zero_and_sets_tmr2if_on_the_same_increment() {
    use picsim_emulator::{Mcu, McuOptions};
    use picsim_firmware_asm::asm::{assemble_str, AsmOptions};
    let run = |t2con: u8, mid: &str| -> Vec<u8> {
        let mut src = format!(
            "    #include <p16f877a.inc>\n    org 0\n    bsf STATUS,RP0\n    movlw 4\n    movwf PR2\n    bcf STATUS,RP0\n    movlw 0x{t2con:02X}\n    movwf T2CON\n"
        );
        for _ in 0..8 {
            src.push_str("    movf TMR2,W\n    movf PIR1,W\n");
        }
        src.push_str(mid);
        for _ in 0..8 {
            src.push_str("    movf TMR2,W\n    movf PIR1,W\n");
        }
        src.push_str("done goto done\n    end\n");
        let asm = assemble_str("t2.asm", &src, &AsmOptions::default()).unwrap();
        let mut mcu = Mcu::new(&asm.image, McuOptions::default());
        let mut w = Vec::new();
        // one value of W per executed instruction, cycles 6..
        mcu.run_until(6);
        for _ in 0..(32 + mid.lines().count()) {
            let c = mcu.cycle();
            mcu.run_until(c + 1);
            w.push(mcu.w());
        }
        w
    };
    let w = run(0x04, "");
    let tmr2: Vec<u8> = w.iter().step_by(2).take(8).copied().collect();
    assert_eq!(tmr2, [1, 3, 0, 2, 4, 1, 3, 0]);
    // post 1:2: the second match (cycle 15) sets TMR2IF; PIR1 at 13 is clear
    let w = run(0x0C, "");
    assert_eq!((w[7] & 2, w[9] & 2), (0, 2), "{w:02X?}");
    // clrf TMR2 at cycle 22 while running: 00h there, reads 1 3 0 from 23 on
    let w = run(0x04, "    clrf TMR2\n");
    let after: Vec<u8> = w[17..].iter().step_by(2).take(4).copied().collect();
    assert_eq!(after, [1, 3, 0, 2], "{w:02X?}");
}

/// DIVERGENCES.md #11, picsim's side: TMR0 = FDh with the prescaler (1:64)
/// on Timer0; OPTION_REG = 8Ch (prescaler to the WDT) written at cycle 11;
/// TMR0 then counts every cycle: FF, 00, 01, 02 at cycles 13-16 (gpsim: FD,
/// FD, 01, 02), and T0IF is set by the overflow.
#[test]
fn tmr0_counts_from_the_cycle_after_the_prescaler_moves_to_the_wdt() {
    use picsim_emulator::{Mcu, McuOptions};
    use picsim_firmware_asm::asm::{assemble_str, AsmOptions};
    let src = "    #include <p16f877a.inc>\n    org 0\n    bsf STATUS,RP0\n    movlw 0x85\n    movwf OPTION_REG\n    bcf STATUS,RP0\n    movlw 0xFD\n    movwf TMR0\n    nop\n    nop\n    movf TMR0,W\n    bsf STATUS,RP0\n    movlw 0x8C\n    movwf OPTION_REG\n    bcf STATUS,RP0\n    movf TMR0,W\n    movf TMR0,W\n    movf TMR0,W\n    movf TMR0,W\n    movf INTCON,W\ndone goto done\n    end\n";
    let asm = assemble_str("psa.asm", src, &AsmOptions::default()).unwrap();
    let mut mcu = Mcu::new(&asm.image, McuOptions::default());
    mcu.run_until(13);
    let mut w = Vec::new();
    for c in 13..18 {
        assert_eq!(mcu.cycle(), c);
        mcu.run_until(c + 1);
        w.push(mcu.w());
    }
    assert_eq!(w[..4], [0xFF, 0x00, 0x01, 0x02], "{w:02X?}");
    assert_eq!(w[4] & 0x04, 0x04, "T0IF");
}
