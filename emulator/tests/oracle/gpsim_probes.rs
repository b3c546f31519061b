//! The gpsim probe programs of `tests/data/gpsim-probes/` (gpasm sources,
//! HEX committed; `run.sh` there runs each on gpsim and on picsim). Each
//! probe shows one place where gpsim 0.31 and the datasheet (DS39582) part
//! or agree (`emulator/src/periph/DIVERGENCES.md`, `DIVERGENCES.md`); it
//! stores its observations in RAM from 0x20 and parks in `done: goto done`.
//! These tests check picsim's side: the values the datasheet requires.
use picsim_emulator::{Mcu, McuOptions};

/// Load probe `name`, run it for `cycles` and check that it sits at `done`.
fn probe(name: &str, cycles: u64, done: u16) -> Mcu {
    let path = format!(
        "{}/tests/data/gpsim-probes/{name}.hex",
        env!("CARGO_MANIFEST_DIR")
    );
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let img = picsim_emulator::loader::load_hex(&path, &text).expect("hex");
    let mut m = Mcu::new(&img, McuOptions::default());
    // `run_until` also returns at pin changes: go on to the limit.
    while m.cycle() < cycles {
        if m.run_until(cycles) != picsim_emulator::StopReason::PinChange {
            break;
        }
    }
    assert_eq!(m.pc(), done, "{name}: not parked at done");
    m
}

fn bytes(m: &Mcu, from: u16, n: u16) -> Vec<u8> {
    (from..from + n).map(|a| m.peek(a)).collect()
}

/// (a) §11.7: a CCP2 special event trigger starts a conversion that ends
/// with GO = 0 and ADIF = 1; with the trigger left running, also when it
/// comes more often than a conversion takes (it sets GO, already set).
#[test]
fn ccp2_triggered_conversion_finishes() {
    let m = probe("ccp2_adc", 5000, 0x49);
    assert_eq!(
        bytes(&m, 0x20, 8),
        [0x85, 0x81, 0x40, 0x01, 0x40, 0x81, 0x40, 0x81]
    );
}

/// (b) Register 11-2: analog pins read 0 through PORTA/PORTE, for every
/// PCFG value (1100: AN4 analog, AN5 digital; 1101: AN4 digital), and at
/// power-on before ADCON1 is written (00h: all analog).
#[test]
fn analog_pins_read_zero_for_every_pcfg() {
    let m = probe("porta_analog", 5000, 0x1F);
    assert_eq!(bytes(&m, 0x41, 2), [0x00, 0x00]);
    assert_eq!(
        bytes(&m, 0x20, 16),
        [
            0x00, 0x00, 0x00, 0x00, 0x24, 0x24, 0x2F, 0x2F, 0x00, 0x00, 0x00, 0x00, 0x00, 0x20,
            0x2E, 0x22
        ]
    );
    assert_eq!(
        bytes(&m, 0x30, 16),
        [
            0x00, 0x00, 0x07, 0x07, 0x07, 0x07, 0x07, 0x07, 0x00, 0x06, 0x06, 0x06, 0x07, 0x07,
            0x07, 0x07
        ]
    );
}

/// (c) §3.4: no write without the 55h/AAh sequence, none with WREN = 0:
/// WR reads 0, no EEIF after 5 ms, the bytes keep the erased value.
#[test]
fn eeprom_write_needs_the_sequence_and_wren() {
    let m = probe("eeprom_wr_guard", 60_000, 0x30);
    assert_eq!(
        bytes(&m, 0x20, 7),
        [0x04, 0x00, 0xFF, 0x00, 0x00, 0xFF, 0x04]
    );
}

/// (d) §3.6: a program memory read gives the flash word and the two
/// instructions after the RD write are ignored (both ways of setting RD).
#[test]
fn program_memory_read_ignores_two_instructions() {
    let m = probe("eepgd_read", 5000, 0x2A);
    assert_eq!(bytes(&m, 0x20, 6), [0x34, 0x12, 0x00, 0xBC, 0x2A, 0x00]);
}

/// (e) §11.4: an aborted conversion sets no ADIF and leaves ADRESH.
#[test]
fn aborted_conversion_sets_no_adif() {
    let m = probe("adc_abort", 5000, 0x1B);
    assert_eq!(bytes(&m, 0x20, 2), [0x00, 0x55]);
}

/// (f) §10.2.1: TXIF is clear while TXREG holds a byte; two TXREG writes
/// in a row send two frames (TRMT after 2 × 5200 Tcy, plus the wait for
/// the first BRG tick: at most one bit time, 520 Tcy).
#[test]
fn second_txreg_write_clears_txif_and_both_frames_go_out() {
    let m = probe("txreg_twice", 30_000, 0x33);
    assert_eq!(bytes(&m, 0x20, 5), [0x10, 0x00, 0x00, 0x00, 0x00]);
    let t = u16::from_be_bytes([m.peek(0x25), m.peek(0x26)]);
    assert!((10_400..=10_400 + 520).contains(&t), "TRMT after {t} Tcy");
}

/// (g) §4.2: RBIF from a TRISB write (low output → pulled-up input) and
/// from an RBPU write (floating → pulled up); none without a change.
#[test]
fn rbif_from_tris_and_pull_up_changes() {
    let m = probe("rbif_tris", 5000, 0x24);
    assert_eq!(bytes(&m, 0x20, 5), [0x03, 0xFF, 0x03, 0xFF, 0x02]);
}

/// (h) §14.11, Fig. 14-11: with INTF pending, the instruction after
/// `bsf INTCON,GIE` runs before the vector.
#[test]
fn instruction_after_gie_enable_runs_before_the_vector() {
    let m = probe("gie_enable", 5000, 0x11);
    assert_eq!(bytes(&m, 0x20, 3), [0x01, 0x01, 0x01]);
}
