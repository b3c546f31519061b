//! The library's stable API (`src/lib.rs`) as a Rust user drives it: a
//! scenario file through `picsim::run_scenario` gives the line `picsim
//! test` prints (the same text as `tests/cli/scenarios.rs` expects of the
//! binary), a failed expectation is a report and bad input an error naming
//! file, line and key; `picsim::load_firmware` reads what it wrote.

use std::path::{Path, PathBuf};

use picsim::firmware_asm::asm::{assemble_str, AsmOptions, HexFormat};

/// PORTD = 0x80 (output), then a loop.
const PROGRAM: &str = "    list p=16f877a, r=dec
    #include <p16f877a.inc>
    __CONFIG _HS_OSC & _WDT_OFF & _PWRTE_OFF & _LVP_OFF & _BODEN_OFF
    org 0
    bsf STATUS, RP0
    clrf TRISD
    bcf STATUS, RP0
    movlw 0x80
    movwf PORTD
loop:
    goto loop
    end
";

/// A fresh directory with `p.hex` (PROGRAM) and `f.scenario.toml`
/// (`text`); returns the scenario's path.
fn scenario(name: &str, text: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("picsim-api-{}-{name}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let asm = assemble_str("p.asm", PROGRAM, &AsmOptions::default()).unwrap();
    std::fs::write(dir.join("p.hex"), asm.hex(HexFormat::Inhx32)).unwrap();
    let path = dir.join("f.scenario.toml");
    std::fs::write(&path, text).unwrap();
    path
}

fn steps(expect: u8) -> String {
    format!(
        "firmware = \"p.hex\"\nboard = \"bare\"\ntimeout = \"10ms\"\nsteps = [\n  {{ delay = \"1ms\" }},\n  {{ expect_reg = \"PORTD\", value = 0x{expect:02X} }},\n]\n"
    )
}

fn done(path: &Path) {
    let _ = std::fs::remove_dir_all(path.parent().unwrap());
}

#[test]
fn a_scenario_passes_and_fails_as_picsim_test_reports_it() {
    let pass = scenario("pass", &steps(0x80));
    let r = picsim::run_scenario(&pass, None).unwrap();
    assert!(r.passed, "{r:?}");
    assert_eq!(
        r.line,
        format!("PASS {} (2 steps, 0.001000 s simulated)", pass.display())
    );
    // 1 ms at the bare board's 20 MHz is 5000 instruction cycles; the
    // chip ends one later: five one-cycle instructions, then two-cycle
    // `goto loop`s from cycle 5, so the one starting at 4999 ends at 5001.
    assert_eq!(r.cycle, 5001);
    assert_eq!(r.seconds, 5001.0 / 5e6);
    let fail = scenario("fail", &steps(0x81));
    let r = picsim::run_scenario(&fail, None).unwrap();
    assert!(!r.passed);
    assert_eq!(
        r.line,
        format!(
            "FAIL {}: step 2 (line 6) {{ expect_reg = \"PORTD\", value = 0x81 }}: at 0.001000 s: PORTD (0x008) is 0x80 = 0b10000000, expected 0x81 = 0b10000001",
            fail.display()
        )
    );
    // The firmware given in place of the scenario's own.
    let hex = pass.with_file_name("p.hex");
    let image = picsim::load_firmware(&hex).unwrap();
    assert_eq!(image.word(3), 0x3080, "movlw 0x80");
    let r = picsim::run_scenario(&fail, Some(&hex)).unwrap();
    assert!(!r.passed);
    done(&pass);
    done(&fail);
}

#[test]
fn bad_input_is_an_error_naming_the_file_and_key() {
    let path = scenario("bad", "board = \"bare\"\nsteps = [{ delay = \"1ms\" }]\n");
    let e = picsim::run_scenario(&path, None).unwrap_err().to_string();
    assert_eq!(
        e,
        format!(
            "{}:1: firmware: missing (required unless --firmware is given)",
            path.display()
        )
    );
    let e = picsim::load_firmware(&path.with_file_name("none.hex"))
        .unwrap_err()
        .to_string();
    assert!(
        e.starts_with(&format!(
            "{}: cannot read: ",
            path.with_file_name("none.hex").display()
        )),
        "{e}"
    );
    done(&path);
}
