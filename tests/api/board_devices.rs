//! The generic board devices through the real chip, on the plug-in loop
//! (`Bench`): terminal frames into the USART receiver, clock pulses into
//! T0CKI and T1CKI, a button into RB0/INT and the RB change interrupt
//! (with and without contact bounce), an analog source into the ADC, an
//! LED, a pull-up on the open-drain RA4, and the LCD.

use picsim::chip::{self, McuChip};
use picsim_emulator::sfr::addr;
use picsim_emulator::{Mcu, McuOptions};
use picsim_firmware_asm::asm::{assemble_str, AsmOptions};
use picsim_peripherals::devices::{button::Button, led::Led, uart::Terminal};
use picsim_peripherals::{Bench, BoardSpec, SetValue};

/// Assemble `body` (after the standard header, at 20 MHz) and put the chip
/// on the board `board` (TOML).
fn bench(body: &str, board: &str) -> Bench<McuChip> {
    let src = format!(
        "    list p=16f877a, r=dec\n    #include <p16f877a.inc>\n    __CONFIG _HS_OSC & _WDT_OFF & _PWRTE_OFF & _LVP_OFF & _BODEN_OFF\n{body}\n    end\n"
    );
    let asm = assemble_str("t.asm", &src, &AsmOptions::default())
        .unwrap_or_else(|e| panic!("{e}\n{src}"));
    let spec = BoardSpec::parse("t.board.toml", board).unwrap();
    let mcu = Mcu::new(
        &asm.image,
        McuOptions {
            clock_hz: spec.clock_hz as u32,
            ..McuOptions::default()
        },
    );
    Bench::new(McuChip::new(mcu), spec.cycles_per_second(), spec.devices)
}

/// [`bench`] with the chip logging the board's input changes.
fn recording_bench(body: &str, board: &str) -> (Bench<McuChip>, Mcu) {
    let b = bench(body, board);
    let fresh = b.chip().0.clone();
    let devices = BoardSpec::parse("t.board.toml", board).unwrap();
    (
        Bench::new(
            McuChip::recording(fresh.clone()),
            devices.cycles_per_second(),
            devices.devices,
        ),
        fresh,
    )
}

fn peek(b: &Bench<McuChip>, a: u16) -> u8 {
    b.chip().0.peek(a)
}

/// A receiver that copies every byte into 0x20.. (FSR), counts them in
/// 0x70 and ORs RCSTA's FERR of each into 0x71.
fn echo_receiver(spbrg: u8) -> String {
    format!(
        "    org 0
    bsf STATUS, RP0
    movlw {spbrg}
    movwf SPBRG
    movlw 0x04          ; BRGH = 1, async
    movwf TXSTA
    bcf STATUS, RP0
    movlw 0x90          ; SPEN, CREN
    movwf RCSTA
    movlw 0x20
    movwf FSR
    clrf 0x70
    clrf 0x71
wait:
    btfss PIR1, RCIF
    goto wait
    movf RCSTA, W
    andlw 0x04
    iorwf 0x71, F
    movf RCREG, W
    movwf INDF
    incf FSR, F
    incf 0x70, F
    goto wait"
    )
}

const TERM: &str = "[[device]]\ntype = \"uart\"\nname = \"term\"\nrx = \"RC6\"\ntx = \"RC7\"\n";

fn send(b: &mut Bench<McuChip>, text: &[u8]) {
    b.with_device_as::<Terminal, _>("term", |t, ctx| t.send(ctx, text))
        .expect("a terminal")
        .expect("sent");
}

#[test]
fn a_bare_chip_replaying_the_board_s_input_log_ends_where_the_board_run_did() {
    // Terminal bytes and button presses (scheduled drives) and an analog
    // source (a voltage) on one board; `chip::replay` gives the same state,
    // and a run without the log does not (so the comparison can fail).
    let board = format!("{TERM}baud = 115200\n[[device]]\ntype = \"button\"\nname = \"b\"\npin = \"RB0\"\n[[device]]\ntype = \"analog\"\nname = \"a\"\npin = \"RA0\"\nvolts = 2.5\n");
    let (mut b, fresh) = recording_bench(&echo_receiver(10), &board);
    b.run_until(1000);
    send(&mut b, b"replay");
    b.run_until(4000);
    press(&mut b, "b", true);
    b.run_until(9000);
    press(&mut b, "b", false);
    b.run_until(12_000);
    let log = b.chip_mut().take_log();
    assert!(log
        .iter()
        .any(|s| matches!(s, chip::Stimulus::Scheduled { .. })));
    assert!(log
        .iter()
        .any(|s| matches!(s, chip::Stimulus::Voltage { .. })));
    assert!(log
        .iter()
        .any(|s| matches!(s, chip::Stimulus::ExternalInputs { .. })));
    assert_eq!(peek(&b, 0x70), 6, "six bytes received on the board");
    let end = chip::state_bytes(&b.chip().0);
    let mut bare = fresh.clone();
    chip::replay(&mut bare, &log, b.cycle());
    assert_eq!(bare.peek(0x70), 6);
    assert_eq!(chip::state_bytes(&bare), end);
    let mut idle = fresh;
    idle.run_until(b.cycle());
    assert_ne!(chip::state_bytes(&idle), end);
}

#[test]
fn terminal_frames_reach_the_usart_at_9600_and_115200_baud() {
    // SPBRG 129 → 9615 baud, 10 → 113636 baud (BRGH = 1 at 20 MHz,
    // Table 10-4); the terminal sends at the nominal rates.
    for (spbrg, baud) in [(129u8, 9600u32), (10, 115_200)] {
        let board = format!("{TERM}baud = {baud}\n");
        let mut b = bench(&echo_receiver(spbrg), &board);
        b.run_until(1000);
        let msg = b"Hi\x00\xFF\x55 picsim";
        send(&mut b, msg);
        let done = b.device_as::<Terminal>("term").unwrap().send_done_at();
        // 10 bits per byte, back to back, at the terminal's rate.
        let expect = 1000 + (msg.len() as f64 * 10.0 * 5e6 / baud as f64).round() as u64;
        assert!(done.abs_diff(expect) <= 1, "{done} vs {expect}");
        b.run_until(done + 2000);
        let n = peek(&b, 0x70) as usize;
        let got: Vec<u8> = (0..n).map(|i| peek(&b, 0x20 + i as u16)).collect();
        assert_eq!(got, msg, "{baud} baud");
        assert_eq!(peek(&b, 0x71), 0, "{baud}: no FERR");
    }
}

#[test]
fn terminal_frames_set_rcif_at_the_same_cycles_as_the_chips_line_driver() {
    // The terminal's queued pin drives and the emulator's own line driver
    // (`usart_inject`, tested against §10.2.2's sampling) are two ways to
    // put the same frames on RC7: every RCIF must come in the same cycle.
    fn rcif_cycles(mut step: impl FnMut(u64) -> bool, bytes: usize) -> Vec<u64> {
        let mut out = Vec::new();
        let mut c = 0;
        while out.len() < bytes && c < 200_000 {
            c += 1;
            if step(c) {
                out.push(c);
            }
        }
        out
    }
    let prog = echo_receiver(10);
    let board = format!("{TERM}baud = 113636.36\n");
    let mut b = bench(&prog, &board);
    b.run_until(400);
    b.with_device_as::<Terminal, _>("term", |t, ctx| t.send_at(ctx, b"AZ", 500))
        .unwrap()
        .unwrap();
    let mut last = 0;
    let via_device = rcif_cycles(
        |c| {
            b.run_until(c);
            let n = peek(&b, 0x70);
            let hit = n != last;
            last = n;
            hit
        },
        2,
    );
    // The same chip, no board: the line driver starts a frame at 501 after
    // driving the floating RC7 high at 500, so start it one cycle earlier.
    let asm = assemble_str(
        "t.asm",
        &format!("    list p=16f877a, r=dec\n    #include <p16f877a.inc>\n    __CONFIG _HS_OSC & _WDT_OFF & _PWRTE_OFF & _LVP_OFF & _BODEN_OFF\n{prog}\n    end\n"),
        &AsmOptions::default(),
    )
    .unwrap();
    let mut m = Mcu::new(&asm.image, McuOptions::default());
    while m.cycle() < 499 {
        m.run_until(499);
    }
    assert_eq!(m.cycle(), 499, "the wait loop lands on 499");
    m.usart_inject(b'A' as u16);
    m.usart_inject(b'Z' as u16);
    let mut last = 0;
    let via_driver = rcif_cycles(
        |c| {
            while m.cycle() < c {
                m.run_until(c);
            }
            let n = m.peek(0x70);
            let hit = n != last;
            last = n;
            hit
        },
        2,
    );
    assert_eq!(via_device.len(), 2);
    assert_eq!(via_device, via_driver);
    assert_eq!(peek(&b, 0x20), b'A');
    assert_eq!(peek(&b, 0x21), b'Z');
}

#[test]
fn a_terminal_at_the_wrong_baud_rate_gives_framing_errors() {
    // The chip at 113636 baud, the terminal at 57600: stop bits sampled in
    // the middle of the slow frames' data bits.
    let mut b = bench(&echo_receiver(10), &format!("{TERM}baud = 57600\n"));
    b.run_until(1000);
    send(&mut b, b"\x55\x55\x55");
    b.run_until(20_000);
    assert_ne!(peek(&b, 0x71) & 0x04, 0, "FERR seen");
}

#[test]
fn the_terminal_decodes_what_the_chip_sends() {
    let prog = "    org 0
    bsf STATUS, RP0
    movlw 129
    movwf SPBRG
    movlw 0x24          ; TXEN, BRGH
    movwf TXSTA
    bcf STATUS, RP0
    movlw 0x80
    movwf RCSTA
    clrf 0x70
next:
    movf 0x70, W
    call msg
    iorlw 0
    btfsc STATUS, Z
    goto $
tx: btfss PIR1, TXIF
    goto tx
    movwf TXREG
    incf 0x70, F
    goto next
msg:
    addwf PCL, F
    dt \"READY\\r\\n\", 0";
    let mut b = bench(prog, &format!("{TERM}baud = 9600\n"));
    b.run_until(5_000_000 / 100);
    let t = b.device_as::<Terminal>("term").unwrap();
    assert_eq!(t.received(), b"READY\r\n");
    assert_eq!(t.framing_errors(), 0);
    let ev: Vec<String> = b.events().iter().map(|e| e.to_string()).collect();
    assert!(ev.iter().any(|e| e.ends_with("uart \"READY\"")), "{ev:?}");
}

#[test]
fn t0cki_counts_the_pulses_of_a_clock_on_ra4() {
    // T0CS = 1, T0SE = 0 (rising edge), PSA = 1: TMR0 counts each pulse.
    let prog = "    org 0
    bsf STATUS, RP0
    movlw 0x38          ; T0CS, PSA (WDT), rising edge
    movwf OPTION_REG
    bcf STATUS, RP0
    clrf TMR0
    goto $";
    let board = "[[device]]\ntype = \"clock\"\nname = \"ck\"\npin = \"RA4\"\nhz = 10000\nstart = \"100us\"\npulses = 200\n";
    let mut b = bench(prog, board);
    b.run_until(5_000_000 / 10); // 100 ms: all 200 pulses (20 ms) are over
    assert_eq!(peek(&b, addr::TMR0), 200);
}

#[test]
fn t1cki_counts_a_clock_on_rc0_after_its_first_falling_edge() {
    // TMR1CS = 1, T1SYNC = 1 (asynchronous), TMR1ON. The clock idles low,
    // so its first rising edge comes before any falling edge and is not
    // counted (§6.5: the counter needs a falling edge after being enabled):
    // 300 pulses count 299.
    let prog = "    org 0
    clrf TMR1L
    clrf TMR1H
    movlw 0x07
    movwf T1CON
    goto $";
    let board = "[[device]]\ntype = \"clock\"\nname = \"ck\"\npin = \"RC0\"\nhz = 50000\nstart = \"10us\"\npulses = 300\n";
    let mut b = bench(prog, board);
    b.run_until(5_000_000 / 50);
    let t1 = u16::from(peek(&b, addr::TMR1H)) << 8 | u16::from(peek(&b, addr::TMR1L));
    assert_eq!(t1, 299);
}

/// Counts INTF (RB0/INT) in 0x70 and RBIF (RB change, reading PORTB to end
/// the mismatch) in 0x71 from the ISR.
const ISR_COUNTER: &str = "    org 0
    goto main
    org 4
    btfss INTCON, INTF
    goto rb
    bcf INTCON, INTF
    incf 0x70, F
rb: btfss INTCON, RBIF
    goto out
    movf PORTB, W
    bcf INTCON, RBIF
    incf 0x71, F
out:
    retfie
main:
    clrf 0x70
    clrf 0x71
    bsf STATUS, RP0
    movlw 0x3F          ; RBPU off, INTEDG = 0 (falling)
    movwf OPTION_REG
    bcf STATUS, RP0
    movf PORTB, W
    movlw 0x98          ; GIE, INTE, RBIE
    movwf INTCON
    goto $";

fn press(b: &mut Bench<McuChip>, name: &str, down: bool) {
    b.set(name, "pressed", &SetValue::Bool(down)).unwrap();
}

#[test]
fn a_button_on_rb0_fires_int_and_one_on_rb4_fires_rb_change() {
    let board = "[[device]]\ntype = \"button\"\nname = \"b0\"\npin = \"RB0\"\n[[device]]\ntype = \"button\"\nname = \"b4\"\npin = \"RB4\"\n";
    let mut b = bench(ISR_COUNTER, board);
    let ms = 5_000u64;
    b.run_until(ms);
    for k in 1..=3u64 {
        press(&mut b, "b0", true);
        b.run_until(ms * (2 * k));
        press(&mut b, "b0", false);
        b.run_until(ms * (2 * k + 1));
    }
    assert_eq!(peek(&b, 0x70), 3, "three falling edges on RB0");
    assert_eq!(peek(&b, 0x71), 0);
    press(&mut b, "b4", true);
    b.run_until(ms * 10);
    press(&mut b, "b4", false);
    b.run_until(ms * 11);
    assert_eq!(peek(&b, 0x71), 2, "press and release are two changes");
    assert!(!b.device_as::<Button>("b0").unwrap().is_pressed());
}

#[test]
fn a_bouncing_button_gives_the_firmware_every_bounce() {
    // bounces = 3: on a press the line goes low, high, low, high, low,
    // high and settles low: 4 falling edges, each an INT.
    let board = "[[device]]\ntype = \"button\"\nname = \"b0\"\npin = \"RB0\"\nbounce = \"2ms\"\nbounces = 3\n";
    let mut b = bench(ISR_COUNTER, board);
    // 2 ms = 10,000 cycles: edges at +0, +1666, +3333, +5000, +6666,
    // +8333 (falling at +0, +3333, +6666) and the settling fall at +10,000.
    b.run_until(5_000);
    press(&mut b, "b0", true);
    b.run_until(5_000 + 1_000);
    assert_eq!(peek(&b, 0x70), 1);
    b.run_until(5_000 + 3_333);
    assert_eq!(peek(&b, 0x70), 1, "the second fall is at +3333");
    b.run_until(5_000 + 3_343);
    assert_eq!(peek(&b, 0x70), 2);
    b.run_until(5_000 + 9_990);
    assert_eq!(peek(&b, 0x70), 3);
    b.run_until(5_000 + 10_010);
    assert_eq!(peek(&b, 0x70), 4);
    let rb0 = picsim_emulator::pins::Pin::parse("RB0").unwrap();
    assert!(!b.chip().0.pin_level(rb0), "settled low while pressed");
}

#[test]
fn an_analog_source_is_what_the_adc_converts() {
    // Left-justified result of AN0 into 0x70 (ADRESH) in a loop; Fosc/32.
    let prog = "    org 0
    bsf STATUS, RP0
    clrf ADCON1         ; all analog, left justified
    bcf STATUS, RP0
    movlw 0x81          ; Fosc/32, AN0, ADON
    movwf ADCON0
loop:
    movlw 100
    movwf 0x72
acq:
    decfsz 0x72, F
    goto acq
    bsf ADCON0, GO
busy:
    btfsc ADCON0, GO
    goto busy
    movf ADRESH, W
    movwf 0x70
    goto loop";
    let board = "[[device]]\ntype = \"analog\"\nname = \"pot\"\npin = \"RA0\"\nvolts = 2.5\n";
    let mut b = bench(prog, board);
    b.run_until(20_000);
    // 10-bit code floor(2.5 / 5 * 1024) = 512; ADRESH = 512 >> 2.
    assert_eq!(peek(&b, 0x70), 128);
    b.set("pot", "volts", &SetValue::Number(1.0)).unwrap();
    b.run_until(40_000);
    // floor(1.0 / 5 * 1024) = 204; 204 >> 2 = 51.
    assert_eq!(peek(&b, 0x70), 51);
    let e = b.set("pot", "volts", &SetValue::Number(7.0)).unwrap_err();
    assert!(e.contains("0..=5"), "{e}");
}

#[test]
fn a_piecewise_linear_source_ramps() {
    // 0 V at 0 → 5 V at 10 ms: at 5 ms the ADC reads about half scale.
    let prog = "    org 0
    bsf STATUS, RP0
    clrf ADCON1
    bcf STATUS, RP0
    movlw 0x81
    movwf ADCON0
loop:
    bsf ADCON0, GO
busy:
    btfsc ADCON0, GO
    goto busy
    movf ADRESH, W
    movwf 0x70
    goto loop";
    let board = "[[device]]\ntype = \"analog\"\nname = \"ramp\"\npin = \"RA0\"\npoints = [[\"0ms\", 0.0], [\"10ms\", 5.0]]\nstep = \"10us\"\n";
    let mut b = bench(prog, board);
    b.run_until(25_000); // 5 ms
    let v = peek(&b, 0x70);
    assert!((125..=128).contains(&v), "{v}");
    b.run_until(100_000);
    assert_eq!(peek(&b, 0x70), 255);
}

#[test]
fn an_led_follows_its_pin_active_high_or_low() {
    // RB0 toggles every 256 * 3 cycles or so; RB1 = !RB0.
    let prog = "    org 0
    movlw 0x02
    movwf PORTB
    bsf STATUS, RP0
    clrf TRISB
    bcf STATUS, RP0
loop:
    decfsz 0x70, F
    goto loop
    movlw 0x03
    xorwf PORTB, F
    goto loop";
    let board = "[[device]]\ntype = \"led\"\nname = \"a\"\npin = \"RB0\"\n[[device]]\ntype = \"led\"\nname = \"b\"\npin = \"RB1\"\nactive = \"low\"\n";
    let mut b = bench(prog, board);
    b.run_until(100_000);
    let (a, bb) = (
        b.device_as::<Led>("a").unwrap(),
        b.device_as::<Led>("b").unwrap(),
    );
    // Both are lit exactly when RB0 is high.
    assert!(a.turn_ons() > 50);
    assert_eq!(a.turn_ons(), bb.turn_ons());
    assert_eq!(a.is_on(), bb.is_on());
    assert_eq!(a.is_on(), peek(&b, addr::PORTB) & 1 == 1);
}

#[test]
fn a_pull_up_makes_the_open_drain_ra4_read_high_when_released() {
    // RA4 output latch 1 releases the open-drain pin: PORTA bit 4 reads
    // the line. 0x70 = PORTA with the latch at 1, 0x71 with it at 0.
    let prog = "    org 0
    bsf STATUS, RP0
    movlw 0x06
    movwf ADCON1        ; digital
    bcf TRISA, 4
    bcf STATUS, RP0
    bsf PORTA, 4
    nop
    movf PORTA, W
    movwf 0x70
    bcf PORTA, 4
    nop
    movf PORTA, W
    movwf 0x71
    goto $";
    let with = bench(prog, "[[device]]\ntype = \"pull\"\npin = \"RA4\"\n");
    let without = bench(prog, "");
    let mut r = Vec::new();
    for mut b in [with, without] {
        b.run_until(100);
        r.push((peek(&b, 0x70) & 0x10, peek(&b, 0x71) & 0x10));
    }
    assert_eq!(r, [(0x10, 0), (0, 0)]);
}

#[test]
fn watched_pins_keep_their_edges_until_unwatched() {
    // RB1 toggles every few cycles; no device listens to it.
    let prog = "    org 0
    bsf STATUS, RP0
    clrf TRISB
    bcf STATUS, RP0
loop:
    movlw 0x02
    xorwf PORTB, F
    goto loop";
    let mut b = bench(prog, "");
    let rb1 = picsim_emulator::pins::Pin::parse("RB1").unwrap();
    b.watch(rb1);
    b.run_until(200);
    let seen = b.take_watched_edges();
    assert!(seen.len() > 30, "{}", seen.len());
    assert!(seen.iter().all(|e| e.pin == rb1));
    // The first edge is CLRF TRISB making RB1 an output (low), then one
    // every 4 cycles (movlw, xorwf, goto).
    assert_eq!((seen[0].cycle, seen[0].level), (1, Some(false)));
    assert!(
        seen[1..].windows(2).all(|w| w[1].cycle - w[0].cycle == 4),
        "{seen:?}"
    );
    b.unwatch(rb1);
    b.run_until(400);
    assert!(b.take_watched_edges().is_empty());
}

/// The `supply` device: a board's VDD waveform dips below VBOR for 200 µs
/// at 1 ms; with BOREN the chip resets (PCON.BOR = 0) and restarts
/// 72 ms + 1024 Tosc after VDD is back; with a dip shorter than TBOR
/// (100 µs) nothing happens.
#[test]
fn a_supply_waveform_browns_the_chip_out() {
    let body = "    org 0
    bsf STATUS, RP0
    movlw 3
    movwf PCON          ; POR = BOR = 1
    bcf STATUS, RP0
    incf 0x21, F        ; counts starts
loop:
    incf 0x20, F
    goto loop";
    let src = format!(
        "    list p=16f877a, r=dec\n    #include <p16f877a.inc>\n    __CONFIG _HS_OSC & _WDT_OFF & _PWRTE_OFF & _LVP_OFF & _BODEN_ON\n{body}\n    end\n"
    );
    let asm = assemble_str("t.asm", &src, &AsmOptions::default()).unwrap();
    let run = |dip_us: u32| {
        let board = format!(
            "clock_hz = 20_000_000\n[[device]]\nname = \"vdd\"\ntype = \"supply\"\nstep = \"1us\"\npoints = [[\"0ms\", 5.0], [\"1ms\", 5.0], [\"1.001ms\", 3.5], [\"{}us\", 3.5], [\"{}us\", 5.0]]\n",
            1001 + dip_us,
            1002 + dip_us
        );
        let spec = BoardSpec::parse("t.board.toml", &board).unwrap();
        let mcu = Mcu::new(&asm.image, McuOptions::default());
        let mut b = Bench::new(McuChip::new(mcu), spec.cycles_per_second(), spec.devices);
        b.run_until(40_000);
        let m = &b.chip().0;
        (m.in_reset(), m.peek(addr::PCON), m.peek(0x21))
    };
    assert_eq!(
        run(50),
        (false, 0x03, 1),
        "a 50 us dip is shorter than TBOR"
    );
    let (held, pcon, starts) = run(200);
    assert!(held, "in reset: PWRT runs after VDD is back");
    assert_eq!((pcon, starts), (0x02, 1), "BOR = 0, RAM kept");
}

/// A breakpoint on a board: the debugger's chip (`McuChip::pausing`)
/// pauses the board's loop there and runs on from it; the plain chip
/// (`McuChip::new`) takes it as a halt, ending the run.
#[test]
fn a_breakpoint_pauses_the_pausing_chip_and_halts_the_plain_one() {
    let prog = "    org 0
    bsf STATUS, RP0
    clrf TRISB
    bcf STATUS, RP0
loop:
    incf PORTB, F
    goto loop";
    let board = "[[device]]\ntype = \"led\"\nname = \"a\"\npin = \"RB0\"\n";
    let plain = bench(prog, board);
    let spec = BoardSpec::parse("t.board.toml", board).unwrap();
    let mut pausing = Bench::new(
        McuChip::pausing(plain.chip().0.clone()),
        spec.cycles_per_second(),
        spec.devices,
    );
    let mut plain = plain;
    for b in [&mut plain, &mut pausing] {
        b.chip_mut().0.set_breakpoint(Some(3));
    }
    // `loop` (0x003) is first reached at cycle 3 (BSF, CLRF, BCF).
    pausing.run_until(1000);
    assert!(pausing.paused());
    assert_eq!(pausing.halted(), None);
    assert_eq!((pausing.chip().0.pc(), pausing.cycle()), (3, 3));
    // From the mark it runs on: the INCF, then the GOTO's address.
    pausing.chip_mut().0.set_breakpoint(Some(4));
    pausing.run_until(1000);
    assert_eq!((pausing.chip().0.pc(), pausing.cycle()), (4, 4));
    assert_eq!(peek(&pausing, addr::PORTB), 1);
    plain.run_until(1000);
    assert!(!plain.paused());
    assert_eq!(plain.halted(), Some("breakpoint 0003"));
}
