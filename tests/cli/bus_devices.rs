//! The MSSP's board devices through the real chip and `picsim test`: the
//! examples `sr595` (SPI master → 74HC595), `i2c_eeprom` (24LC256 page
//! write, ACK polling, read-back), `i2c_rtc` (DS1307 across midnight) and
//! `i2c_slave` (the MSSP as a slave to the scripted `i2c_master`) pass; broken variants fail where they should; bad device-output names
//! and bad device keys are one line, exit 2.

use std::path::Path;
use std::process::Command;

use crate::common::{bin, Scratch};

const EXAMPLES: [&str; 4] = ["sr595", "i2c_eeprom", "i2c_rtc", "i2c_slave"];

fn picsim(dir: &Path, args: &[&str]) -> (i32, String, String) {
    let out = Command::new(bin())
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run picsim");
    (
        out.status.code().unwrap_or(-1),
        String::from_utf8(out.stdout).unwrap(),
        String::from_utf8(out.stderr).unwrap(),
    )
}

/// The three examples copied into a scratch directory and assembled.
fn examples(name: &str) -> Scratch {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let s = Scratch::new(name, &[]);
    // `common` holds the I²C routines both I²C examples include.
    for n in EXAMPLES.iter().chain(&["common"]) {
        let to = s.dir.join(n);
        std::fs::create_dir_all(&to).unwrap();
        for e in std::fs::read_dir(root.join(n)).unwrap() {
            let e = e.unwrap();
            std::fs::copy(e.path(), to.join(e.file_name())).unwrap();
        }
    }
    for n in EXAMPLES {
        let to = s.dir.join(n);
        let (code, _, err) = picsim(&to, &["asm", "-q", &format!("{n}.asm"), "--elf"]);
        assert_eq!(code, 0, "{n}.asm: {err}");
    }
    s
}

#[test]
fn the_bus_examples_pass() {
    let s = examples("bus-examples");
    let scenarios: Vec<String> = EXAMPLES
        .iter()
        .map(|n| format!("{n}/{n}.scenario.toml"))
        .collect();
    let mut args = vec!["test"];
    args.extend(scenarios.iter().map(String::as_str));
    let (code, out, err) = picsim(&s.dir, &args);
    assert_eq!((code, err.as_str()), (0, ""), "{out}");
    assert!(out.ends_with("4 passed, 0 failed\n"), "{out}");
}

/// Replace `from` by `to` in `file` (which must contain it).
fn edit(s: &Scratch, file: &str, from: &str, to: &str) {
    let p = s.dir.join(file);
    let text = std::fs::read_to_string(&p).unwrap();
    assert!(text.contains(from), "{file} lacks {from:?}");
    std::fs::write(&p, text.replacen(from, to, 1)).unwrap();
}

#[test]
fn a_wrong_spi_mode_or_a_missing_pull_up_fails() {
    // CKE = 0: SDO changes on the rising edge the 595 samples on, so it
    // takes each bit one clock late: the outputs are not 0xA5.
    let s = examples("bus-broken");
    edit(
        &s,
        "sr595/sr595.asm",
        "movlw 0x40          ; SMP = 0, CKE = 1",
        "movlw 0x00",
    );
    let (code, _, err) = picsim(&s.dir.join("sr595"), &["asm", "-q", "sr595.asm", "--elf"]);
    assert_eq!(code, 0, "{err}");
    let (code, out, _) = picsim(&s.dir, &["test", "sr595/sr595.scenario.toml"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("sr.q"), "{out}");
    // Without the SDA pull-up the line floats low: the start condition is a
    // bus collision and nothing is written.
    let board = "i2c_eeprom/i2c_eeprom.board.toml";
    edit(
        &s,
        board,
        "name = \"sda_pullup\"\npin = \"RC4\"",
        "name = \"sda_pullup\"\npin = \"RB7\"",
    );
    let (code, out, err) = picsim(&s.dir, &["test", "i2c_eeprom/i2c_eeprom.scenario.toml"]);
    assert_eq!(code, 1, "{out}{err}");
    // The RTC started a second earlier: the first read shows it.
    edit(&s, "i2c_rtc/i2c_rtc.board.toml", "23:59:58", "23:59:57");
    let (code, out, _) = picsim(&s.dir, &["test", "i2c_rtc/i2c_rtc.scenario.toml"]);
    assert_eq!(code, 1, "{out}");
    assert!(out.contains("t0 (0x020) is 0x57"), "{out}");
}

#[test]
fn bad_outputs_and_keys_are_one_line_exit_2() {
    let s = examples("bus-bad");
    let sc = "sr595/sr595.scenario.toml";
    edit(
        &s,
        sc,
        "{ expect_pin = \"sr.q0\", level = 1 },",
        "{ expect_pin = \"sr.q8\", level = 1 },",
    );
    let (code, out, err) = picsim(&s.dir, &["test", sc]);
    assert_eq!((code, out.as_str()), (2, ""));
    assert_eq!(
        err.trim_end(),
        "picsim: error: sr595/sr595.scenario.toml:13: steps[1].expect_pin: `sr` (sr_74hc595) has no output `q8` (outputs: q0, q1, q2, q3, q4, q5, q6, q7)"
    );
    edit(&s, sc, "\"sr.q8\"", "\"nope.q0\"");
    let (code, _, err) = picsim(&s.dir, &["test", sc]);
    assert_eq!(code, 2);
    assert!(err.contains("has no device `nope`"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");

    let board = "i2c_eeprom/i2c_eeprom.board.toml";
    edit(&s, board, "address = 0 ", "address = 8 ");
    let (code, _, err) = picsim(&s.dir, &["test", "i2c_eeprom/i2c_eeprom.scenario.toml"]);
    assert_eq!(code, 2);
    assert!(
        err.contains("i2c_eeprom.board.toml:") && err.contains("address"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");

    let board = "i2c_rtc/i2c_rtc.board.toml";
    edit(&s, board, "2026-12-17 23:59:58", "2026-02-30 12:00:00");
    let (code, _, err) = picsim(&s.dir, &["test", "i2c_rtc/i2c_rtc.scenario.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("`2026-02-30 12:00:00` is not a time"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");

    // An open-drain bus line cannot also be an LED's.
    edit(
        &s,
        board,
        "[[device]]\ntype = \"rtc_ds1307\"",
        "[[device]]\ntype = \"led\"\npin = \"RC4\"\n\n[[device]]\ntype = \"rtc_ds1307\"",
    );
    edit(&s, board, "2026-02-30", "2026-02-28");
    let (code, _, err) = picsim(&s.dir, &["test", "i2c_rtc/i2c_rtc.scenario.toml"]);
    assert_eq!(code, 2);
    assert!(err.contains("RC4 is already wired to `led"), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
}

/// The `i2c_master`'s report line of a bare board run of the slave example.
fn host_line(s: &Scratch) -> String {
    let (code, _, err) = picsim(
        &s.dir.join("i2c_slave"),
        &[
            "run",
            "i2c_slave.hex",
            "--board",
            "i2c_slave.board.toml",
            "--max-time",
            "0.003",
        ],
    );
    assert_eq!(code, 0, "{err}");
    err.lines()
        .find_map(|l| l.strip_prefix("picsim: board: host: "))
        .unwrap_or_else(|| panic!("no host line: {err}"))
        .to_string()
}

#[test]
fn the_i2c_master_reads_back_what_the_slave_firmware_answers() {
    let s = examples("bus-slave");
    assert_eq!(host_line(&s), "i2c_master 84+ 11+ 22+ 33+ 85+ r12 r23 r34");
    // Another address: nothing is acknowledged after the first byte's
    // NACK (the host goes on with its script, the slave ignores it).
    edit(&s, "i2c_slave/i2c_slave.asm", "movlw 0x84 ", "movlw 0x86 ");
    let (code, _, err) = picsim(
        &s.dir.join("i2c_slave"),
        &["asm", "-q", "i2c_slave.asm", "--elf"],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(host_line(&s), "i2c_master 84- 11- 22- 33- 85- rFF rFF rFF");
    // A slave that never sets CKP after the read address holds SCL: the
    // host waits there.
    edit(&s, "i2c_slave/i2c_slave.asm", "movlw 0x86 ", "movlw 0x84 ");
    edit(
        &s,
        "i2c_slave/i2c_slave.asm",
        "    bsf SSPCON, CKP         ; let the master clock it out",
        "    nop",
    );
    let (code, _, err) = picsim(
        &s.dir.join("i2c_slave"),
        &["asm", "-q", "i2c_slave.asm", "--elf"],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(host_line(&s), "i2c_master 84+ 11+ 22+ 33+ 85+");
}

#[test]
fn a_bad_i2c_master_script_is_one_line_exit_2() {
    let s = examples("bus-script");
    let board = "i2c_slave/i2c_slave.board.toml";
    edit(&s, board, "0x33 stop", "0x133 stop");
    let (code, out, err) = picsim(&s.dir, &["test", "i2c_slave/i2c_slave.scenario.toml"]);
    assert_eq!((code, out.as_str()), (2, ""));
    assert!(
        err.contains("i2c_slave.board.toml:") && err.contains("`0x133` is not start, stop"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1, "{err}");
}
