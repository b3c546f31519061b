//! `picsim test` through the binary: small firmwares assembled with
//! `picsim asm`, their boards and scenarios; every step kind passing and
//! failing (the exact failure line), every class of bad input (exit 2, one
//! line naming file:line:key, no JUnit file), `--jobs` not changing a byte
//! of the output, `--firmware`, the JUnit report, and the examples in
//! `examples/`.

use std::path::Path;
use std::process::Command;

use crate::common::{bin, listing, Scratch};

/// The header every test firmware starts with (20 MHz, HS).
const HEADER: &str = "    list p=16f877a, r=dec\n    #include <p16f877a.inc>\n    __CONFIG _HS_OSC & _WDT_OFF & _PWRTE_OFF & _LVP_OFF & _BODEN_OFF\n\n";

// echo: RB7:RB0 = 0x55; USART at 9600 baud (SPBRG 129, BRGH): sends
// "READY\r\n", then echoes every byte with a..z upper-cased, counting the
// bytes in `count`.
//
// io: RB0 is on while the button on RB4 is pressed (low); AN0 is converted
// in a loop, ADRESH (left-justified) to PORTD.
//
// lcd: HD44780 on RD4-RD7, RS = RE0, E = RE1: after 20 ms, 4-bit mode,
// 2 lines, display on, clear; "T=25" on line 1, "OK" on line 2.
const ECHO_ASM: &str = r#"    cblock 0x20
    count
    tmp
    endc
    org 0
    bsf STATUS, RP0
    clrf TRISB
    movlw 129           ; 9615 baud at 20 MHz (BRGH = 1)
    movwf SPBRG
    movlw 0x24          ; TXEN, BRGH
    movwf TXSTA
    bcf STATUS, RP0
    movlw 0x55
    movwf PORTB
    movlw 0x90          ; SPEN, CREN
    movwf RCSTA
    clrf count
    clrf tmp
banner:
    movf tmp, W
    call msg
    iorlw 0
    btfsc STATUS, Z
    goto echo
    call putc
    incf tmp, F
    goto banner
echo:
    btfss PIR1, RCIF
    goto echo
    movf RCREG, W
    movwf tmp
    incf count, F
    movlw 'a'
    subwf tmp, W        ; C = tmp >= 'a'
    btfss STATUS, C
    goto send
    movlw 'z' + 1
    subwf tmp, W        ; C = tmp > 'z'
    btfsc STATUS, C
    goto send
    movlw 0x20
    subwf tmp, F
send:
    movf tmp, W
    call putc
    goto echo
putc:
    btfss PIR1, TXIF
    goto putc
    movwf TXREG
    return
msg:
    addwf PCL, F
    dt "READY\r\n", 0
    end
"#;

const IO_ASM: &str = r#"    org 0
    bsf STATUS, RP0
    movlw 0xF0
    movwf TRISB         ; RB0-RB3 outputs, RB4-RB7 inputs
    clrf TRISD
    movlw 0x0E
    movwf ADCON1        ; AN0 analog, left-justified
    bcf STATUS, RP0
    clrf PORTB
    movlw 0x81
    movwf ADCON0        ; Fosc/32, AN0, ADON
loop:
    btfsc PORTB, 4      ; RB0 = button on RB4 pressed (low)
    goto off
    bsf PORTB, 0
    goto adc
off:
    bcf PORTB, 0
adc:
    movlw 40            ; acquisition time
    movwf 0x70
acq:
    decfsz 0x70, F
    goto acq
    bsf ADCON0, GO
busy:
    btfsc ADCON0, GO
    goto busy
    movf ADRESH, W
    movwf PORTD
    goto loop
    end
"#;

const LCD_ASM: &str = r#"    cblock 0x20
    d1
    d2
    d3
    byte
    endc
    org 0
    bsf STATUS, RP0
    movlw 0x06
    movwf ADCON1        ; PORTE digital
    clrf TRISD
    clrf TRISE
    bcf STATUS, RP0
    clrf PORTD
    clrf PORTE
    movlw 20
    call delay_ms       ; power-on wait
    movlw 0x20          ; function set in 8-bit mode: DL = 0 (4-bit)
    call nibble
    call delay_100us
    movlw 0x28          ; 4-bit, 2 lines
    call cmd
    movlw 0x0C          ; display on
    call cmd
    movlw 0x01          ; clear
    call cmd
    movlw 2
    call delay_ms
    movlw 0x06          ; entry mode: increment
    call cmd
    movlw 'T'
    call data
    movlw '='
    call data
    movlw '2'
    call data
    movlw '5'
    call data
    movlw 0xC0          ; line 2
    call cmd
    movlw 'O'
    call data
    movlw 'K'
    call data
idle:
    goto idle
nibble:                 ; W<7:4> on RD7:RD4, pulse E (RE1)
    andlw 0xF0
    movwf PORTD
    bsf PORTE, 1
    nop
    nop
    bcf PORTE, 1
    return
cmd:
    bcf PORTE, 0        ; RS = 0
    goto write
data:
    bsf PORTE, 0        ; RS = 1
write:
    movwf byte
    call nibble
    swapf byte, W
    call nibble
    goto delay_100us
delay_100us:
    movlw 165
    movwf d1
d100:
    decfsz d1, F
    goto d100
    return
delay_ms:               ; W milliseconds
    movwf d2
dms:
    movlw 10
    movwf d3
dms_inner:
    call delay_100us
    decfsz d3, F
    goto dms_inner
    decfsz d2, F
    goto dms
    return
    end
"#;

const ECHO_BOARD: &str = r#"[[device]]
type = "uart"
name = "term"
rx = "RC6"
tx = "RC7"
baud = 9600
"#;

const IO_BOARD: &str = r#"[[device]]
type = "button"
name = "btn"
pin = "RB4"
[[device]]
type = "analog"
name = "pot"
pin = "RA0"
volts = 2.5
[[device]]
type = "led"
name = "led"
pin = "RB0"
"#;

const LCD_BOARD: &str = r#"[[device]]
type = "lcd_hd44780"
name = "lcd"
rs = "RE0"
e = "RE1"
d4 = "RD4"
d5 = "RD5"
d6 = "RD6"
d7 = "RD7"
"#;

const ECHO_PASS: &str = r#"firmware = "echo.hex"
board = "echo.board.toml"
timeout = "200ms"
steps = [
  { wait_uart = "READY\r\n", device = "term", within = "20ms" },
  { expect_reg = "PORTB", value = 0x55 },
  { expect_pin = "RB0", level = 1 },
  { expect_pin = "RB1", level = 0 },
  { send_uart = "abc\r", device = "term" },
  { expect_uart = "ABC\r", device = "term", within = "10ms" },
  { expect_reg = "count", value = 4 },
  { send_uart = "xyz" },
  { wait_uart = "XY" },
  { expect_uart = "Z", within = "3ms" },
]
"#;

const IO_PASS: &str = r#"firmware = "io.hex"
board = "io.board.toml"
timeout = "100ms"
steps = [
  { delay = "1ms" },
  { expect_pin = "RB0", level = 0 },
  { expect_reg = "PORTD", value = 0x80 },
  { set = "btn", pressed = true },
  { wait_pin = "RB0", level = 1, within = "100us" },
  { expect_pin = "RB0", level = 1 },
  { set = "pot", volts = 1.25 },
  { delay = "1ms" },
  { expect_reg = "PORTD", value = 0x40 },
  { expect_reg = "portd", value = 0x40, mask = 0xF0 },
  { expect_reg = 0x08, value = 0x40 },
  { expect_reg = "0x08", value = 0x40 },
  { set = "btn", pressed = false },
  { wait_pin = "RB0", level = 0 },
]
"#;

const LCD_PASS: &str = r#"firmware = "lcd.hex"
board = "lcd.board.toml"
timeout = "200ms"
steps = [
  { delay = "10ms" },
  { expect_lcd = "", device = "lcd", line = 1 },
  { delay = "30ms" },
  { expect_lcd = "T=25", device = "lcd", line = 1 },
  { expect_lcd = "OK", line = 2 },
]
"#;

/// Run picsim in `dir`: (exit code, stdout, stderr).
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

/// A scratch directory with the three firmwares assembled (HEX and ELF),
/// their boards and their passing scenarios.
fn fixture(name: &str) -> Scratch {
    let files: Vec<(String, String)> = vec![
        ("echo.asm".into(), format!("{HEADER}{ECHO_ASM}")),
        ("io.asm".into(), format!("{HEADER}{IO_ASM}")),
        ("lcd.asm".into(), format!("{HEADER}{LCD_ASM}")),
        ("echo.board.toml".into(), ECHO_BOARD.into()),
        ("io.board.toml".into(), IO_BOARD.into()),
        ("lcd.board.toml".into(), LCD_BOARD.into()),
        ("echo.scenario.toml".into(), ECHO_PASS.into()),
        ("io.scenario.toml".into(), IO_PASS.into()),
        ("lcd.scenario.toml".into(), LCD_PASS.into()),
    ];
    let refs: Vec<(&str, &[u8])> = files
        .iter()
        .map(|(n, t)| (n.as_str(), t.as_bytes()))
        .collect();
    let s = Scratch::new(&format!("scenarios-{name}"), &refs);
    for fw in ["echo", "io", "lcd"] {
        let (code, _, err) = picsim(&s.dir, &["asm", "-q", &format!("{fw}.asm"), "--elf"]);
        assert_eq!(code, 0, "{fw}.asm: {err}");
    }
    s
}

/// A scenario on firmware/board `fw` with `timeout` and `steps`.
fn scenario(fw: &str, timeout: &str, steps: &str) -> String {
    format!(
        "firmware = \"{fw}.hex\"\nboard = \"{fw}.board.toml\"\ntimeout = \"{timeout}\"\nsteps = [\n{steps}\n]\n"
    )
}

#[test]
fn every_step_kind_passes() {
    let s = fixture("pass");
    let (code, out, err) = picsim(
        &s.dir,
        &[
            "test",
            "echo.scenario.toml",
            "io.scenario.toml",
            "lcd.scenario.toml",
        ],
    );
    assert_eq!(
        out,
        "PASS echo.scenario.toml (10 steps, 0.016696 s simulated)\n\
         PASS io.scenario.toml (14 steps, 0.002014 s simulated)\n\
         PASS lcd.scenario.toml (5 steps, 0.040000 s simulated)\n\
         3 passed, 0 failed\n"
    );
    assert_eq!(err, "");
    assert_eq!(code, 0);
}

/// Write `f.scenario.toml`, run it, expect exit 1 and return the FAIL line.
fn fail_line(s: &Scratch, fw: &str, timeout: &str, steps: &str) -> String {
    std::fs::write(s.path("f.scenario.toml"), scenario(fw, timeout, steps)).unwrap();
    let (code, out, err) = picsim(&s.dir, &["test", "f.scenario.toml"]);
    assert_eq!(code, 1, "{out}{err}");
    assert_eq!(err, "");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 2, "{out}");
    assert_eq!(lines[1], "0 passed, 1 failed");
    lines[0].to_string()
}

#[test]
fn failures_name_the_step_its_line_the_time_and_what_was_seen() {
    let s = fixture("fail");
    let cases: &[(&str, &str, &str, &str)] = &[
        // wait_uart: within, then the timeout
        (
            "echo",
            "200ms",
            r#"  { wait_uart = "READY\r\n", device = "term", within = "3ms" },"#,
            r#"step 1 (line 5) { wait_uart = "READY\r\n", device = "term", within = "3ms" }: at 0.003000 s: "READY\r\n" not received on term within 3ms: term received "RE" since the start"#,
        ),
        (
            "echo",
            "5ms",
            r#"  { wait_uart = "READY\r\nX" },"#,
            r#"step 1 (line 5) { wait_uart = "READY\r\nX" }: at 0.005000 s: timeout 5ms reached while waiting for "READY\r\nX" on term: term received "READ" since the start"#,
        ),
        // expect_uart without within: at once (the echo is not back yet)
        (
            "echo",
            "200ms",
            "  { wait_uart = \"READY\\r\\n\" },\n  { send_uart = \"abc\\r\" },\n  { expect_uart = \"ABC\" },",
            r#"step 3 (line 7) { expect_uart = "ABC" }: at 0.007336 s: "ABC" not received on term: term received nothing since the last match"#,
        ),
        // expect_uart within: what the terminal did receive
        (
            "echo",
            "200ms",
            "  { wait_uart = \"READY\\r\\n\" },\n  { send_uart = \"abc\\r\" },\n  { expect_uart = \"abc\", within = \"15ms\" },",
            r#"step 3 (line 7) { expect_uart = "abc", within = "15ms" }: at 0.022336 s: "abc" not received on term within 15ms: term received "ABC\r" since the last match"#,
        ),
        // a match moves the cursor past it: the second "AB" is not there
        (
            "echo",
            "200ms",
            "  { wait_uart = \"READY\\r\\n\" },\n  { send_uart = \"abab\" },\n  { wait_uart = \"AB\" },\n  { expect_uart = \"AB\", within = \"5ms\" },\n  { expect_uart = \"AB\" },",
            r#"step 5 (line 9) { expect_uart = "AB" }: at 0.012536 s: "AB" not received on term: term received nothing since the last match"#,
        ),
        // expect_reg on a data symbol (from the ELF beside the HEX)
        (
            "echo",
            "200ms",
            "  { wait_uart = \"READY\\r\\n\" },\n  { send_uart = \"abc\\r\" },\n  { delay = \"10ms\" },\n  { expect_reg = \"count\", value = 3 },",
            "step 4 (line 8) { expect_reg = \"count\", value = 3 }: at 0.017336 s: count (0x020) is 0x04 = 0b00000100, expected 0x03 = 0b00000011",
        ),
        // delay past the timeout
        (
            "io",
            "5ms",
            r#"  { delay = "10ms" },"#,
            r#"step 1 (line 5) { delay = "10ms" }: at 0.005000 s: timeout 5ms reached during the delay"#,
        ),
        // wait_pin: within, then the timeout
        (
            "io",
            "100ms",
            r#"  { wait_pin = "RB0", level = 1, within = "1ms" },"#,
            r#"step 1 (line 5) { wait_pin = "RB0", level = 1, within = "1ms" }: at 0.001000 s: RB0 did not become 1 within 1ms: it is 0"#,
        ),
        (
            "io",
            "2ms",
            r#"  { wait_pin = "RB0", level = 1, within = "10ms" },"#,
            r#"step 1 (line 5) { wait_pin = "RB0", level = 1, within = "10ms" }: at 0.002000 s: timeout 2ms reached while waiting for RB0 = 1: it is 0"#,
        ),
        // expect_pin: an output, and an input nobody drives
        (
            "io",
            "100ms",
            "  { delay = \"1ms\" },\n  { expect_pin = \"RB0\", level = 1 },",
            r#"step 2 (line 6) { expect_pin = "RB0", level = 1 }: at 0.001000 s: RB0 is 0, expected 1"#,
        ),
        (
            "io",
            "100ms",
            r#"  { expect_pin = "RB5", level = 1 },"#,
            r#"step 1 (line 5) { expect_pin = "RB5", level = 1 }: at 0.000000 s: RB5 is 0, expected 1 (an input: the chip does not drive it)"#,
        ),
        // expect_reg: SFR, with a mask, by address
        (
            "io",
            "100ms",
            "  { delay = \"1ms\" },\n  { expect_reg = \"PORTD\", value = 0x81 },",
            r#"step 2 (line 6) { expect_reg = "PORTD", value = 0x81 }: at 0.001000 s: PORTD (0x008) is 0x80 = 0b10000000, expected 0x81 = 0b10000001"#,
        ),
        (
            "io",
            "100ms",
            "  { delay = \"1ms\" },\n  { expect_reg = \"PORTD\", value = 0x01, mask = 0x0F },",
            r#"step 2 (line 6) { expect_reg = "PORTD", value = 0x01, mask = 0x0F }: at 0.001000 s: PORTD (0x008) & 0x0F is 0x00, expected 0x01 (the register is 0x80 = 0b10000000)"#,
        ),
        (
            "io",
            "100ms",
            "  { delay = \"1ms\" },\n  { expect_reg = 8, value = 0x81 },",
            r#"step 2 (line 6) { expect_reg = 8, value = 0x81 }: at 0.001000 s: 0x008 is 0x80 = 0b10000000, expected 0x81 = 0b10000001"#,
        ),
        // set changes what the firmware sees: the pot at 1.25 V is 0x40
        (
            "io",
            "100ms",
            "  { set = \"pot\", volts = 1.25 },\n  { delay = \"1ms\" },\n  { expect_reg = \"PORTD\", value = 0x80 },",
            r#"step 3 (line 7) { expect_reg = "PORTD", value = 0x80 }: at 0.001000 s: PORTD (0x008) is 0x40 = 0b01000000, expected 0x80 = 0b10000000"#,
        ),
        // expect_lcd
        (
            "lcd",
            "100ms",
            "  { delay = \"40ms\" },\n  { expect_lcd = \"T=26\", device = \"lcd\", line = 1 },",
            r#"step 2 (line 6) { expect_lcd = "T=26", device = "lcd", line = 1 }: at 0.040000 s: lcd line 1 is "T=25", expected "T=26""#,
        ),
        (
            "lcd",
            "100ms",
            "  { delay = \"15ms\" },\n  { expect_lcd = \"T=25\", line = 1 },",
            r#"step 2 (line 6) { expect_lcd = "T=25", line = 1 }: at 0.015000 s: lcd line 1 is "", expected "T=25""#,
        ),
    ];
    for (fw, timeout, steps, want) in cases {
        let line = fail_line(&s, fw, timeout, steps);
        assert_eq!(line, format!("FAIL f.scenario.toml: {want}"), "{steps}");
    }
}

/// Write `b.scenario.toml` (and `extra` files), run it with `--junit`,
/// expect exit 2 with one line on stderr, nothing on stdout and no JUnit
/// file; return the line.
fn bad(s: &Scratch, text: &str, extra: &[(&str, &str)]) -> String {
    std::fs::write(s.path("b.scenario.toml"), text).unwrap();
    for (f, t) in extra {
        std::fs::write(s.path(f), t).unwrap();
    }
    let before = s.listing();
    let (code, out, err) = picsim(&s.dir, &["test", "b.scenario.toml", "--junit", "j.xml"]);
    assert_eq!(code, 2, "{text}: {out}{err}");
    assert_eq!(out, "", "{text}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert_eq!(s.listing(), before, "no file written");
    err.trim_end().to_string()
}

/// (scenario text, extra files, the error line or its start)
type BadCase<'a> = (String, Vec<(&'a str, &'a str)>, &'a str);

#[test]
fn bad_input_is_one_line_naming_file_line_and_key_and_no_output() {
    let s = fixture("bad");
    let head = |fw: &str| format!("firmware = \"{fw}.hex\"\nboard = \"{fw}.board.toml\"\n");
    let cases: Vec<BadCase> = vec![
        // the scenario file
        (
            format!("{}steps = [ {{ delay = }} ]\n", head("echo")),
            vec![],
            "picsim: error: b.scenario.toml:3: toml: ",
        ),
        (
            format!("{}steps = [\n  {{ wait_urt = \"x\" }},\n]\n", head("echo")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].wait_urt: unknown step (a step is one of wait_uart, send_uart, expect_uart, set, delay, wait_pin, expect_pin, expect_reg, expect_lcd)",
        ),
        (
            format!("{}steps = [\n  {{ wait_uart = \"x\", timeout = \"1s\" }},\n]\n", head("echo")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].timeout: unknown key (a wait_uart step takes device and within)",
        ),
        (
            format!("{}steps = [\n  {{ delay = \"5min\" }},\n]\n", head("echo")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].delay: `min` is not a time unit (cy, us, ms, s)",
        ),
        (
            format!("{}timeout = \"2 hours\"\nsteps = []\n", head("echo")),
            vec![],
            "picsim: error: b.scenario.toml:3: timeout: `hours` is not a time unit (cy, us, ms, s)",
        ),
        (
            format!("{}steps = []\ntimout = \"1s\"\n", head("echo")),
            vec![],
            "picsim: error: b.scenario.toml:4: timout: unknown key (a scenario takes name, firmware, board, timeout and steps)",
        ),
        // devices named by steps
        (
            format!("{}steps = [\n  {{ wait_uart = \"x\", device = \"tty\" }},\n]\n", head("echo")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].device: board echo.board.toml has no device `tty` (uart devices: term)",
        ),
        (
            format!("{}steps = [\n  {{ send_uart = \"x\", device = \"btn\" }},\n]\n", head("io")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].device: `btn` is a button, not a uart (uart devices: none)",
        ),
        (
            format!("{}steps = [\n  {{ expect_lcd = \"x\", device = \"term\" }},\n]\n", head("echo")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].device: `term` is a uart, not a lcd_hd44780 (lcd_hd44780 devices: none)",
        ),
        (
            format!("{}steps = [\n  {{ set = \"lamp\", on = true }},\n]\n", head("io")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].set: board io.board.toml has no device `lamp` (devices: btn, pot, led)",
        ),
        (
            format!("{}steps = [\n  {{ set = \"btn\", pressed = 1 }},\n]\n", head("io")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].pressed: pressed takes true or false, not 1",
        ),
        (
            format!("{}steps = [\n  {{ delay = \"1ms\" }},\n  {{ set = \"pot\", volts = 7 }},\n]\n", head("io")),
            vec![],
            "picsim: error: b.scenario.toml:5: steps[1].volts: volts takes a number in 0..=5, not 7",
        ),
        // registers
        (
            format!("{}steps = [\n  {{ expect_reg = \"nosuch\", value = 1 }},\n]\n", head("io")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].expect_reg: `nosuch` is neither an SFR name, a data symbol of the firmware nor an address",
        ),
        (
            format!("{}steps = [\n  {{ expect_reg = \"PORTB\", value = 0x100 }},\n]\n", head("io")),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].value: 256 is outside 0..=255",
        ),
        // the firmware
        (
            "firmware = \"gone.hex\"\nboard = \"io.board.toml\"\nsteps = []\n".to_string(),
            vec![],
            "picsim: error: b.scenario.toml:1: firmware: gone.hex: cannot read: No such file or directory (os error 2)",
        ),
        (
            "board = \"io.board.toml\"\nsteps = []\n".to_string(),
            vec![],
            "picsim: error: b.scenario.toml:1: firmware: missing (required unless --firmware is given)",
        ),
        // the board
        (
            "firmware = \"io.hex\"\n\nboard = \"gone.board.toml\"\nsteps = []\n".to_string(),
            vec![],
            "picsim: error: b.scenario.toml:3: board: `gone.board.toml` is neither a file (no gone.board.toml) nor a built-in board (",
        ),
        (
            "firmware = \"io.hex\"\nboard = \"lamp.board.toml\"\nsteps = []\n".to_string(),
            vec![("lamp.board.toml", "[[device]]\ntype = \"lamp\"\npin = \"RB0\"\n")],
            "picsim: error: lamp.board.toml:2: device[0].type: unknown device type `lamp` (known: ",
        ),
        (
            "firmware = \"io.hex\"\nboard = \"bare\"\nsteps = [\n  { set = \"pot\", volts = 1 },\n]\n".to_string(),
            vec![],
            "picsim: error: b.scenario.toml:4: steps[0].set: board bare has no device `pot` (devices: none)",
        ),
    ];
    for (text, extra, want) in &cases {
        let line = bad(&s, text, extra);
        assert!(line.starts_with(want), "{text}\n got: {line}\nwant: {want}");
        if !want.ends_with(": ") && !want.ends_with('(') && !want.ends_with("(known: ") {
            assert_eq!(&line, want);
        }
    }
    // A scenario file that does not exist.
    let (code, out, err) = picsim(&s.dir, &["test", "nope.toml", "--junit", "j.xml"]);
    assert_eq!((code, out.as_str()), (2, ""));
    assert_eq!(
        err,
        "picsim: error: nope.toml: cannot read: No such file or directory (os error 2)\n"
    );
    assert!(!s.path("j.xml").exists());
}

#[test]
fn every_scenario_is_checked_before_any_runs() {
    let s = fixture("check-first");
    std::fs::write(
        s.path("late.scenario.toml"),
        scenario("io", "1s", "  { expect_reg = \"nosuch\", value = 1 },"),
    )
    .unwrap();
    let before = s.listing();
    let (code, out, err) = picsim(
        &s.dir,
        &[
            "test",
            "echo.scenario.toml",
            "io.scenario.toml",
            "late.scenario.toml",
            "--junit",
            "j.xml",
        ],
    );
    assert_eq!(code, 2);
    assert_eq!(out, "", "nothing ran");
    assert!(
        err.starts_with("picsim: error: late.scenario.toml:5: steps[0].expect_reg: "),
        "{err}"
    );
    assert_eq!(s.listing(), before);
}

#[test]
fn jobs_do_not_change_a_byte_of_the_output_or_the_junit_report() {
    let s = fixture("jobs");
    std::fs::write(
        s.path("late.scenario.toml"),
        scenario("echo", "1s", "  { wait_uart = \"READY\\r\\n\" },\n  { send_uart = \"a<b>&\\\"\" },\n  { expect_uart = \"x\", within = \"20ms\" },"),
    )
    .unwrap();
    std::fs::write(
        s.path("pin.scenario.toml"),
        format!(
            "name = \"pin <&> \\\"check\\\"\"\n{}",
            scenario(
                "io",
                "1s",
                "  { wait_pin = \"RB0\", level = 1, within = \"2ms\" },"
            )
        ),
    )
    .unwrap();
    let list = [
        "lcd.scenario.toml",
        "late.scenario.toml",
        "echo.scenario.toml",
        "pin.scenario.toml",
        "io.scenario.toml",
        "lcd.scenario.toml",
    ];
    let mut runs = Vec::new();
    for jobs in ["1", "2", "4"] {
        let junit = format!("j{jobs}.xml");
        let mut args = vec!["test", "--jobs", jobs, "--junit", &junit];
        args.extend(list);
        let (code, out, err) = picsim(&s.dir, &args);
        assert_eq!((code, err.as_str()), (1, ""), "{out}");
        runs.push((out, std::fs::read_to_string(s.path(&junit)).unwrap()));
    }
    assert_eq!(runs[0], runs[1], "--jobs 1 vs 2");
    assert_eq!(runs[0], runs[2], "--jobs 1 vs 4");
    let (out, xml) = &runs[0];
    assert_eq!(
        out.as_str(),
        "PASS lcd.scenario.toml (5 steps, 0.040000 s simulated)\n\
         FAIL late.scenario.toml: step 3 (line 7) { expect_uart = \"x\", within = \"20ms\" }: at 0.027336 s: \"x\" not received on term within 20ms: term received \"A<B>&\\\"\" since the last match\n\
         PASS echo.scenario.toml (10 steps, 0.016696 s simulated)\n\
         FAIL pin.scenario.toml: step 1 (line 6) { wait_pin = \"RB0\", level = 1, within = \"2ms\" }: at 0.002000 s: RB0 did not become 1 within 2ms: it is 0\n\
         PASS io.scenario.toml (14 steps, 0.002014 s simulated)\n\
         PASS lcd.scenario.toml (5 steps, 0.040000 s simulated)\n\
         4 passed, 2 failed\n"
    );
    // The JUnit report: one testcase per scenario in input order, simulated
    // times, failures with the step, escaped.
    assert!(xml.starts_with("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"picsim test\" tests=\"6\" failures=\"2\" errors=\"0\" time=\"0.128045\">\n  <testsuite name=\"picsim test\" tests=\"6\" failures=\"2\" errors=\"0\" time=\"0.128045\" skipped=\"0\">\n"), "{xml}");
    assert!(xml.ends_with("  </testsuite>\n</testsuites>\n"), "{xml}");
    let cases: Vec<&str> = xml
        .lines()
        .filter(|l| l.trim_start().starts_with("<testcase"))
        .collect();
    assert_eq!(
        cases,
        [
            "    <testcase classname=\"lcd.scenario.toml\" name=\"lcd\" time=\"0.040000\">",
            "    <testcase classname=\"late.scenario.toml\" name=\"late\" time=\"0.027336\">",
            "    <testcase classname=\"echo.scenario.toml\" name=\"echo\" time=\"0.016696\">",
            "    <testcase classname=\"pin.scenario.toml\" name=\"pin &lt;&amp;&gt; &quot;check&quot;\" time=\"0.002000\">",
            "    <testcase classname=\"io.scenario.toml\" name=\"io\" time=\"0.002014\">",
            "    <testcase classname=\"lcd.scenario.toml\" name=\"lcd\" time=\"0.040000\">",
        ]
    );
    assert!(
        xml.contains("      <failure message=\"step 3 (line 7) { expect_uart = &quot;x&quot;, within = &quot;20ms&quot; }: at 0.027336 s: &quot;x&quot; not received on term within 20ms: term received &quot;A&lt;B&gt;&amp;\\&quot;&quot; since the last match\" type=\"expect_uart\">late.scenario.toml\nstep 3 (line 7) { expect_uart = &quot;x&quot;, within = &quot;20ms&quot; }\nat 0.027336 s (cycle 136678)\n&quot;x&quot; not received on term within 20ms: term received &quot;A&lt;B&gt;&amp;\\&quot;&quot; since the last match</failure>\n"),
        "{xml}"
    );
    assert!(xml.contains("type=\"wait_pin\""), "{xml}");
    // Nothing but the report is left behind.
    assert!(!listing(&s.dir).iter().any(|f| f.contains("picsim-tmp")));
}

#[test]
fn firmware_overrides_every_scenarios_firmware() {
    let s = fixture("override");
    std::fs::write(
        s.path("other.scenario.toml"),
        ECHO_PASS.replace("echo.hex", "not-built.hex"),
    )
    .unwrap();
    let (code, out, err) = picsim(
        &s.dir,
        &[
            "test",
            "--firmware",
            "echo.hex",
            "other.scenario.toml",
            "echo.scenario.toml",
        ],
    );
    assert_eq!((code, err.as_str()), (0, ""), "{out}");
    assert_eq!(
        out,
        "PASS other.scenario.toml (10 steps, 0.016696 s simulated)\n\
         PASS echo.scenario.toml (10 steps, 0.016696 s simulated)\n\
         2 passed, 0 failed\n"
    );
    // The io scenario on the echo firmware: RB0 is driven high (0x55).
    let (code, out, _) = picsim(
        &s.dir,
        &["test", "--firmware", "echo.hex", "io.scenario.toml"],
    );
    assert_eq!(code, 1);
    assert!(
        out.starts_with("FAIL io.scenario.toml: step 2 (line 6) { expect_pin = \"RB0\", level = 0 }: at 0.001000 s: RB0 is 1, expected 0\n"),
        "{out}"
    );
    // A bad --firmware is bad input.
    let (code, out, err) = picsim(
        &s.dir,
        &["test", "--firmware", "gone.hex", "io.scenario.toml"],
    );
    assert_eq!((code, out.as_str()), (2, ""));
    assert_eq!(
        err,
        "picsim: error: --firmware: gone.hex: cannot read: No such file or directory (os error 2)\n"
    );
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), &target).unwrap();
        }
    }
}

/// The five examples pass; `fails.scenario.toml` fails naming the step,
/// the expected text and what the terminal received.
#[test]
fn the_examples_pass_and_the_failing_one_fails_usefully() {
    const EXAMPLES: [&str; 5] = ["blink", "uart_echo", "adc_pwm", "button", "lcd_hello"];
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("examples");
    let s = Scratch::new("scenarios-examples", &[]);
    copy_dir(&root, &s.dir);
    for n in EXAMPLES {
        let (code, _, err) = picsim(&s.dir.join(n), &["asm", "-q", &format!("{n}.asm"), "--elf"]);
        assert_eq!(code, 0, "{n}.asm: {err}");
    }
    let scenarios: Vec<String> = EXAMPLES
        .iter()
        .map(|n| format!("{n}/{n}.scenario.toml"))
        .collect();
    let mut args = vec!["test", "--junit", "examples.xml"];
    args.extend(scenarios.iter().map(String::as_str));
    let (code, out, err) = picsim(&s.dir, &args);
    assert_eq!((code, err.as_str()), (0, ""), "{out}");
    let lines: Vec<&str> = out.lines().collect();
    assert_eq!(lines.len(), 6, "{out}");
    for (l, sc) in lines.iter().zip(&scenarios) {
        assert!(l.starts_with(&format!("PASS {sc} (")), "{out}");
    }
    assert_eq!(lines[5], "5 passed, 0 failed");
    let xml = std::fs::read_to_string(s.path("examples.xml")).unwrap();
    assert!(xml.contains("tests=\"5\" failures=\"0\""), "{xml}");

    let (code, out, err) = picsim(&s.dir, &["test", "uart_echo/fails.scenario.toml"]);
    assert_eq!((code, err.as_str()), (1, ""), "{out}");
    let first = out.lines().next().unwrap_or_default();
    assert!(
        first.starts_with("FAIL uart_echo/fails.scenario.toml: step 3 (line "),
        "{out}"
    );
    assert!(
        first.contains(r#"{ expect_uart = "abc\r", device = "term", within = "15ms" }: at "#),
        "{out}"
    );
    assert!(
        first.ends_with(r#" s: "abc\r" not received on term within 15ms: term received "ABC\r" since the last match"#),
        "{out}"
    );
    assert!(out.ends_with("\n0 passed, 1 failed\n"), "{out}");
}

/// A closed stdout ends the command quietly with 141, a full one with exit
/// 2 naming stdout; neither writes the JUnit file or leaves a temporary.
#[test]
fn an_unwritable_stdout_writes_no_report() {
    use std::process::Stdio;
    let s = fixture("stdout");
    let closed = || {
        let mut reader = Command::new("true")
            .stdin(Stdio::piped())
            .spawn()
            .expect("true runs");
        let w = reader.stdin.take().expect("a pipe");
        reader.wait().unwrap();
        Stdio::from(w)
    };
    let full = || {
        Stdio::from(
            std::fs::File::options()
                .write(true)
                .open("/dev/full")
                .unwrap(),
        )
    };
    let before = s.listing();
    for (stdout, code, want) in [
        (closed(), 141, ""),
        (
            full(),
            2,
            "picsim: error: stdout: cannot write: No space left on device (os error 28)\n",
        ),
    ] {
        let out = Command::new(bin())
            .current_dir(&s.dir)
            .args([
                "test",
                "--junit",
                "j.xml",
                "io.scenario.toml",
                "lcd.scenario.toml",
            ])
            .stdout(stdout)
            .stderr(Stdio::piped())
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(code));
        assert_eq!(String::from_utf8_lossy(&out.stderr), want);
        assert_eq!(s.listing(), before);
    }
}

// psp: the parallel slave port (PSPMODE, RE2:RE0 digital), PORTD latch
// 0x3C for the master's read; on PSPIF it copies a written byte to PORTB
// (IBF), or sets PORTB to 0xFF after a read.
const PSP_ASM: &str = r#"    org 0
    bsf STATUS, RP0
    movlw 0x06
    movwf ADCON1
    movlw 0x17
    movwf TRISE
    clrf TRISB
    bcf STATUS, RP0
    clrf PORTB
    movlw 0x3C
    movwf PORTD
wait:
    btfss PIR1, PSPIF
    goto wait
    bcf PIR1, PSPIF
    bsf STATUS, RP0
    btfss TRISE, IBF
    goto was_read
    bcf STATUS, RP0
    movf PORTD, W
    movwf PORTB
    goto wait
was_read:
    bcf STATUS, RP0
    movlw 0xFF
    movwf PORTB
    goto wait
    end
"#;

// The master's strobes as buttons (pressed = low, released = high) and the
// bus byte 0xA5 as pulls on RD7..RD0.
const PSP_BOARD: &str = r#"[[device]]
type = "button"
name = "rd"
pin = "RE0"
pressed = "low"
pull = "up"
[[device]]
type = "button"
name = "wr"
pin = "RE1"
pressed = "low"
pull = "up"
[[device]]
type = "button"
name = "cs"
pin = "RE2"
pressed = "low"
pull = "up"
[[device]]
type = "pull"
pin = "RD0"
to = "up"
[[device]]
type = "pull"
pin = "RD1"
to = "down"
[[device]]
type = "pull"
pin = "RD2"
to = "up"
[[device]]
type = "pull"
pin = "RD3"
to = "down"
[[device]]
type = "pull"
pin = "RD4"
to = "down"
[[device]]
type = "pull"
pin = "RD5"
to = "up"
[[device]]
type = "pull"
pin = "RD6"
to = "down"
[[device]]
type = "pull"
pin = "RD7"
to = "up"
"#;

const PSP_PASS: &str = r#"firmware = "psp.hex"
board = "psp.board.toml"
timeout = "10ms"
steps = [
  { delay = "100us" },
  { expect_reg = "TRISE", value = 0x57 },
  { expect_pin = "RD3", level = 0 },
  { set = "cs", pressed = true },
  { set = "wr", pressed = true },
  { delay = "10us" },
  { set = "wr", pressed = false },
  { wait_pin = "RB0", level = 1, within = "10us" },
  { expect_reg = "PORTB", value = 0xA5 },
  { expect_reg = "TRISE", value = 0x57 },
  { set = "rd", pressed = true },
  { expect_reg = "TRISE", value = 0x17 },
  { expect_pin = "RD3", level = 1 },
  { expect_pin = "RD0", level = 0 },
  { set = "rd", pressed = false },
  { wait_pin = "RB6", level = 1, within = "10us" },
  { expect_reg = "PORTB", value = 0xFF },
  { expect_pin = "RD3", level = 0 },
  { set = "cs", pressed = false },
]
"#;

#[test]
fn a_psp_master_writes_and_reads_the_firmware_through_the_board() {
    let files: Vec<(&str, String)> = vec![
        ("psp.asm", format!("{HEADER}{PSP_ASM}")),
        ("psp.board.toml", PSP_BOARD.into()),
        ("psp.scenario.toml", PSP_PASS.into()),
    ];
    let refs: Vec<(&str, &[u8])> = files.iter().map(|(n, t)| (*n, t.as_bytes())).collect();
    let s = Scratch::new("scenarios-psp", &refs);
    let (code, _, err) = picsim(&s.dir, &["asm", "-q", "psp.asm", "--elf"]);
    assert_eq!(code, 0, "psp.asm: {err}");
    let (code, out, err) = picsim(&s.dir, &["test", "psp.scenario.toml"]);
    assert_eq!(err, "");
    assert!(
        out.starts_with("PASS psp.scenario.toml (19 steps, "),
        "{out}"
    );
    assert!(out.ends_with("1 passed, 0 failed\n"), "{out}");
    assert_eq!(code, 0);
}
