//! `picsim run FW --board ...` without a maze (#14 point 5): the bare chip
//! is a board with no devices; a board's devices run on the plug-in loop;
//! --max-time, --uart, --trace, --vcd and chip warnings work for every
//! firmware; bad boards are one-line errors.

use crate::common::{check, picsim_out, Scratch};

const HEADER: &str = "    list p=16f877a, r=dec\n    #include <p16f877a.inc>\n    __CONFIG _XT_OSC & _WDT_OFF & _PWRTE_OFF & _LVP_OFF & _BODEN_OFF\n";

/// Assemble `body` into `dir/fw.hex` with `picsim asm`.
fn firmware(s: &Scratch, body: &str) {
    std::fs::write(s.path("fw.asm"), format!("{HEADER}{body}\n    end\n")).unwrap();
    let (code, _, err) = picsim_out(&s.dir, &["asm", "fw.asm", "-o", "fw.hex"]);
    assert_eq!(code, 0, "{err}");
}

/// RB0 toggles every 1000 cycles (a 4 MHz chip: every millisecond).
const TOGGLE: &str = "    org 0
    bsf STATUS, RP0
    clrf TRISB
    bcf STATUS, RP0
    clrf PORTB
loop:
    movlw 248           ; 1 + 248 * 4 + ... : see the count below
    movwf 0x70
wait:
    nop
    decfsz 0x70, F
    goto wait
    movlw 1
    xorwf PORTB, F
    goto loop";

const LED_BOARD: &str =
    "clock_hz = 4000000\n[[device]]\ntype = \"led\"\nname = \"led1\"\npin = \"RB0\"\n";

#[test]
fn a_board_run_records_its_devices_events_and_takes_the_boards_clock() {
    let s = Scratch::new("board-led", &[("b.toml", LED_BOARD.as_bytes())]);
    firmware(&s, TOGGLE);
    let (code, _, err) = picsim_out(
        &s.dir,
        &[
            "run",
            "fw.hex",
            "--board",
            "b.toml",
            "--max-time",
            "0.01",
            "--trace",
            "ev.trace",
        ],
    );
    assert_eq!(code, 0, "{err}");
    // 10 ms at 4 MHz = 10,000 instruction cycles.
    assert!(
        err.contains("picsim: stopped: cycle limit at cycle 10000 "),
        "{err}"
    );
    assert!(err.contains("picsim: board: led1: led"), "{err}");
    let trace = std::fs::read_to_string(s.path("ev.trace")).unwrap();
    assert!(trace.contains("# board: b.toml fnv64="), "{trace}");
    assert!(trace.contains("# clock: 4000000 Hz"), "{trace}");
    let ons: Vec<u64> = trace
        .lines()
        .filter(|l| l.ends_with(" dev led1 on"))
        .map(|l| u64::from_str_radix(&l[..10], 16).unwrap())
        .collect();
    // The loop: movlw, movwf (2), 248 * (nop + decfsz) + 247 gotos * 2 + the
    // skip (1 + 1) ... one toggle every 2 + 248*2 + 247*2 + 1 + 2 + 2 = 997
    // cycles; on every second toggle.
    assert!(ons.len() >= 4, "{trace}");
    let gaps: Vec<u64> = ons.windows(2).map(|w| w[1] - w[0]).collect();
    assert!(gaps.iter().all(|g| *g == gaps[0]), "{gaps:?}");
    assert_eq!(gaps[0], 2 * 997);
}

#[test]
fn the_bare_chip_writes_what_the_usart_sent_and_a_vcd_of_every_pin() {
    let s = Scratch::new("board-bare-uart", &[]);
    firmware(
        &s,
        "    org 0
    bsf STATUS, RP0
    movlw 25            ; 9600 baud at 4 MHz, BRGH = 1
    movwf SPBRG
    movlw 0x24
    movwf TXSTA
    bcf STATUS, RP0
    movlw 0x80
    movwf RCSTA
    movlw 'H'
    call tx
    movlw 'i'
    call tx
    goto $
tx: btfss PIR1, TXIF
    goto tx
    movwf TXREG
    return",
    );
    let (code, _, err) = picsim_out(
        &s.dir,
        &[
            "run",
            "fw.hex",
            "--clock",
            "4000000",
            "--max-time",
            "0.01",
            "--uart",
            "u.bin",
            "--vcd",
            "w.vcd",
        ],
    );
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read(s.path("u.bin")).unwrap(), b"Hi");
    let vcd = std::fs::read_to_string(s.path("w.vcd")).unwrap();
    assert!(vcd.contains(" RC6 "), "{vcd}");
    assert!(vcd.contains("$enddefinitions"), "{vcd}");
}

#[test]
fn built_in_boards_are_listed_and_usable() {
    let s = Scratch::new("board-builtin", &[]);
    firmware(&s, "    org 0\n    goto $");
    let (code, out, _) = picsim_out(&s.dir, &["boards"]);
    assert_eq!(code, 0);
    assert!(out.lines().any(|l| l.starts_with("bare ")), "{out}");
    assert!(out.lines().any(|l| l.starts_with("robot ")), "{out}");
    assert!(out.contains("device types: led, button"), "{out}");
    let (code, _, err) = picsim_out(
        &s.dir,
        &["run", "fw.hex", "--board", "robot", "--cycles", "1000"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("picsim: board: servo: servo at +0.0 deg"),
        "{err}"
    );
}

#[test]
fn stop_at_not_reached_on_a_board_is_exit_1_and_reached_is_0() {
    let s = Scratch::new("board-stop", &[("b.toml", LED_BOARD.as_bytes())]);
    firmware(&s, TOGGLE);
    let (code, _, err) = picsim_out(
        &s.dir,
        &[
            "run",
            "fw.hex",
            "--board",
            "b.toml",
            "--stop-at",
            "0x100",
            "--cycles",
            "5000",
        ],
    );
    assert_eq!(code, 1, "{err}");
    assert!(
        err.contains("picsim: --stop-at 0x100 not reached: stopped by cycle limit"),
        "{err}"
    );
    let (code, _, err) = picsim_out(
        &s.dir,
        &["run", "fw.hex", "--board", "b.toml", "--stop-at", "3"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(
        err.contains("picsim: stopped: breakpoint 0003 at cycle 3 "),
        "{err}"
    );
}

#[test]
fn chip_warnings_are_printed_on_a_board_run() {
    let s = Scratch::new("board-warn", &[("b.toml", LED_BOARD.as_bytes())]);
    firmware(&s, "    org 0\nr:  call r");
    let (code, _, err) = picsim_out(
        &s.dir,
        &["run", "fw.hex", "--board", "b.toml", "--cycles", "100"],
    );
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("picsim: warning: cycle "), "{err}");
    assert!(err.to_lowercase().contains("stack"), "{err}");
}

#[test]
fn bad_boards_are_one_line_errors_naming_file_line_and_key() {
    let hex = {
        let s = Scratch::new("board-bad-hex", &[]);
        firmware(&s, "    org 0\n    goto $");
        std::fs::read(s.path("fw.hex")).unwrap()
    };
    let cases: [(&str, &str); 5] = [
        ("[[device]]\ntype = \"lamp\"\n", "b.toml:2: device[0].type: unknown device type `lamp`"),
        ("[[device]]\ntype = \"led\"\npin = \"RB0\"\nhue = 3\n", "b.toml:4: device[0].hue: unknown key"),
        ("[[device]]\ntype = \"led\"\npin = \"RB0\"\n[[device]]\ntype = \"button\"\npin = \"RB0\"\n", "b.toml:6: device[1].pin: RB0 is already wired to `led1` (led)"),
        ("[[device]]\ntype = \"led\"\npin = \"RX0\"\n", "b.toml:3: device[0].pin: `RX0` is not a pin"),
        ("[[device]]\ntype = \"button\"\npin = \"RB0\"\nbounce = \"3 fortnights\"\n", "b.toml:4: device[0].bounce: `fortnights` is not a time unit"),
    ];
    for (k, (board, want)) in cases.iter().enumerate() {
        let s = Scratch::new(
            &format!("board-bad-{k}"),
            &[("fw.hex", &hex), ("b.toml", board.as_bytes())],
        );
        let before = s.listing();
        let (code, _, err) = picsim_out(
            &s.dir,
            &[
                "run", "fw.hex", "--board", "b.toml", "--trace", "t.trace", "--vcd", "w.vcd",
            ],
        );
        assert_eq!(code, 2, "{err}");
        let lines: Vec<&str> = err.lines().collect();
        assert_eq!(lines.len(), 1, "{err}");
        assert!(
            lines[0].starts_with(&format!("picsim: error: {want}")),
            "{err}"
        );
        assert_eq!(s.listing(), before, "no output file");
    }
    check(
        "board-unknown-name",
        &[("fw.hex", &hex)],
        &["run", "fw.hex", "--board", "lab-bench"],
        "picsim: error: --board: 'lab-bench' is neither a file nor a built-in board (bare, robot)",
    );
}

#[test]
fn the_vcd_shows_named_registers() {
    let s = Scratch::new("board-vcd-regs", &[("b.toml", LED_BOARD.as_bytes())]);
    firmware(&s, TOGGLE);
    let (code, _, err) = picsim_out(
        &s.dir,
        &[
            "run",
            "fw.hex",
            "--board",
            "b.toml",
            "--cycles",
            "5000",
            "--vcd",
            "w.vcd",
            "--vcd-regs",
            "PORTB,0x70",
        ],
    );
    assert_eq!(code, 0, "{err}");
    let vcd = std::fs::read_to_string(s.path("w.vcd")).unwrap();
    let id = |name: &str| {
        vcd.lines()
            .find(|l| l.starts_with("$var wire 8 ") && l.ends_with(&format!(" {name} $end")))
            .and_then(|l| l.split_whitespace().nth(3))
            .map(str::to_string)
            .unwrap_or_else(|| panic!("no {name} in {vcd}"))
    };
    let portb = id("PORTB");
    // RB0 toggles: PORTB goes to 1 and back to 0.
    assert!(
        vcd.lines()
            .any(|l| l == format!("b1 {portb}") || l == format!("b00000001 {portb}")),
        "{vcd}"
    );
    let counter = id("0x70");
    assert!(
        vcd.lines()
            .any(|l| l.ends_with(&format!(" {counter}")) && l.starts_with("b1111")),
        "the loop counter starts at 248: {vcd}"
    );
    check(
        "vcd-regs-alone",
        &[("fw.hex", &std::fs::read(s.path("fw.hex")).unwrap())],
        &["run", "fw.hex", "--vcd-regs", "PORTB"],
        "picsim: error: the following required arguments were not provided: --vcd <FILE|-> (see `picsim run --help`)",
    );
}
