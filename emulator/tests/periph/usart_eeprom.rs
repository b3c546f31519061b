//! USART (DS39582 §10) and data EEPROM / flash (§3) timing.
use crate::util::*;
use picsim_emulator::mcu::UsartTxByte;
use picsim_emulator::pins::{Pin, PinEdge, Port};
use picsim_emulator::sfr::addr;

const TXIF: u8 = 0x10;
const RCIF: u8 = 0x20;
const EEIF: u8 = 0x10;
/// 9600 baud at 20 MHz: BRGH = 1, SPBRG = 129, one bit = 4·130 Tcy (§10.1).
const BIT: u64 = 520;

fn tx6() -> Pin {
    Pin::new(Port::C, 6).unwrap()
}

fn usart_chip() -> picsim_emulator::Mcu {
    let mut m = idle_chip();
    m.watch_pins(&[tx6()]);
    m.write(addr::SPBRG, 129);
    m.write(addr::TXSTA, 0x24); // TXEN, BRGH
    m.write(addr::RCSTA, 0x90); // SPEN, CREN
    m
}

fn tx_edges(m: &mut picsim_emulator::Mcu, until: u64) -> Vec<(u64, Option<bool>)> {
    let mut out = Vec::new();
    while m.cycle() < until {
        m.run_until(until);
        let mut e: Vec<PinEdge> = Vec::new();
        m.take_edges(&mut e);
        out.extend(
            e.into_iter()
                .filter(|e| e.pin == tx6())
                .map(|e| (e.cycle, e.level)),
        );
    }
    out
}

#[test]
fn tx_frame_waveform_and_trmt() {
    let mut m = usart_chip();
    assert_eq!(m.peek(addr::PIR1) & TXIF, TXIF, "TXEN sets TXIF");
    run_to(&mut m, 10);
    m.write(addr::TXREG, 0x41); // 'A' = 0100 0001, LSB first
                                // TXREG → TSR one Tcy after the write (cycle 11); the start bit waits
                                // for the next shift clock of the BRG, which started with SPEN at 0.
    let t = BIT;
    let e = tx_edges(&mut m, t + 10 * BIT + 5);
    assert_eq!(
        e,
        vec![
            (0, Some(true)),
            (t, Some(false)),           // start
            (t + BIT, Some(true)),      // bit 0 = 1
            (t + 2 * BIT, Some(false)), // bit 1..5 = 0
            (t + 7 * BIT, Some(true)),  // bit 6 = 1
            (t + 8 * BIT, Some(false)), // bit 7 = 0
            (t + 9 * BIT, Some(true)),  // stop
        ]
    );
    assert_eq!(
        m.usart_tx_log(),
        &[UsartTxByte {
            cycle: t,
            data: 0x41,
            nine_bit: false
        }]
    );
    assert_eq!(m.peek(addr::TXSTA) & 0x02, 0x02);
}

#[test]
fn trmt_and_txif_timing_back_to_back() {
    let mut m = usart_chip();
    run_to(&mut m, 10);
    m.write(addr::TXREG, 0x55);
    assert_eq!(m.peek(addr::PIR1) & TXIF, 0, "cleared by the write");
    run_to(&mut m, 11);
    assert_eq!(
        m.peek(addr::PIR1) & TXIF,
        TXIF,
        "TSR loaded: TXREG empty again"
    );
    assert_eq!(m.peek(addr::TXSTA) & 0x02, 0, "TRMT = 0");
    run_to(&mut m, 20);
    m.write(addr::TXREG, 0xAA);
    run_to(&mut m, 11 * BIT - 1);
    assert_eq!(m.peek(addr::PIR1) & TXIF, 0, "second byte waits in TXREG");
    run_to(&mut m, 11 * BIT);
    assert_eq!(m.peek(addr::PIR1) & TXIF, TXIF);
    assert_eq!(m.peek(addr::TXSTA) & 0x02, 0);
    run_to(&mut m, 21 * BIT - 1);
    assert_eq!(m.peek(addr::TXSTA) & 0x02, 0);
    run_to(&mut m, 21 * BIT);
    assert_eq!(
        m.peek(addr::TXSTA) & 0x02,
        0x02,
        "TRMT at the end of the stop bit"
    );
    let log: Vec<(u64, u16)> = m.usart_tx_log().iter().map(|b| (b.cycle, b.data)).collect();
    assert_eq!(log, vec![(BIT, 0x55), (11 * BIT, 0xAA)]);
}

#[test]
fn brgh0_bit_time_is_64_tosc_per_count() {
    // BRGH = 0: baud = Fosc / (64 (X + 1)); X = 31 → 512 Tcy per bit.
    let mut m = idle_chip();
    m.write(addr::SPBRG, 31);
    m.write(addr::TXSTA, 0x20);
    m.write(addr::RCSTA, 0x80);
    m.write(addr::TXREG, 0x00);
    run_to(&mut m, 11 * 512 - 1);
    assert_eq!(m.peek(addr::TXSTA) & 0x02, 0);
    run_to(&mut m, 11 * 512);
    assert_eq!(m.peek(addr::TXSTA) & 0x02, 0x02);
}

/// Cycles from a start edge at a cycle boundary to the first cycle boundary
/// after the third sample of bit `i` (samples 7, 8, 9 of a x16 clock of
/// `tick` Tosc, §10.1.1): when that bit is decided.
fn decided(i: u64, tick: u64) -> u64 {
    (16 * i + 9) * tick / 4 + 1
}

#[test]
fn rx_byte_arrives_at_the_stop_bit_sample_and_overrun() {
    // The line driver drives the floating RC7 high at 100 and starts the
    // first frame at 101; 9600 baud, BRGH = 1: a x16 tick is 130 Tosc; the
    // stop bit (bit 9) is decided 4973 cycles after the start edge.
    let mut m = usart_chip();
    run_to(&mut m, 100);
    m.usart_inject(0x5A);
    m.usart_inject(0x33);
    m.usart_inject(0x44);
    assert_eq!(decided(9, 130), 4973);
    let first = 101 + decided(9, 130);
    run_to(&mut m, first - 1);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0);
    run_to(&mut m, first);
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF);
    run_to(&mut m, first + 2 * 10 * BIT);
    assert_eq!(
        m.peek(addr::RCSTA) & 0x02,
        0x02,
        "third byte overran the 2-byte FIFO"
    );
    assert_eq!(m.read(addr::RCREG), 0x5A);
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF);
    assert_eq!(m.read(addr::RCREG), 0x33);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0);
    m.write(addr::RCSTA, 0x80); // CREN = 0 clears OERR
    assert_eq!(m.peek(addr::RCSTA) & 0x02, 0);
}

fn unlock_and_write(m: &mut picsim_emulator::Mcu, eecon1: u8) {
    m.write(addr::EECON1, eecon1 | 0x04);
    m.write(addr::EECON2, 0x55);
    m.write(addr::EECON2, 0xAA);
    m.write(addr::EECON1, eecon1 | 0x06);
}

#[test]
fn eeprom_write_takes_4ms_and_sets_eeif() {
    // §3.4 and param. D122 (TDEW 4 ms typ.): 20 000 Tcy at 20 MHz.
    let mut m = idle_chip();
    m.write(addr::EEADR, 5);
    m.write(addr::EEDATA, 0xA5);
    run_to(&mut m, 10);
    unlock_and_write(&mut m, 0);
    assert_eq!(m.peek(addr::EECON1) & 0x02, 0x02);
    run_to(&mut m, 10 + 20_000 - 1);
    assert_eq!(m.eeprom()[5], 0xFF);
    assert_eq!(m.peek(addr::PIR2) & EEIF, 0);
    run_to(&mut m, 10 + 20_000);
    assert_eq!(m.eeprom()[5], 0xA5);
    assert_eq!(m.peek(addr::PIR2) & EEIF, EEIF);
    assert_eq!(m.peek(addr::EECON1) & 0x02, 0);
    // read back
    m.write(addr::EEDATA, 0);
    m.write(addr::EECON1, 0x01);
    assert_eq!(m.peek(addr::EEDATA), 0xA5);
    assert_eq!(m.peek(addr::EECON1) & 0x01, 0);
}

#[test]
fn eeprom_write_needs_the_unlock_sequence_and_wren() {
    let mut m = idle_chip();
    m.write(addr::EEADR, 1);
    m.write(addr::EEDATA, 0x12);
    m.write(addr::EECON1, 0x06); // WREN + WR without 55/AA
    assert_eq!(m.peek(addr::EECON1) & 0x02, 0);
    m.write(addr::EECON2, 0x55);
    m.write(addr::EECON2, 0xAA);
    m.write(addr::EECON1, 0x02); // WR without WREN
    assert_eq!(m.peek(addr::EECON1) & 0x02, 0);
    m.write(addr::EECON2, 0x55);
    m.write(addr::EECON2, 0x00);
    m.write(addr::EECON2, 0xAA);
    m.write(addr::EECON1, 0x06); // broken sequence
    assert_eq!(m.peek(addr::EECON1) & 0x02, 0);
    run_to(&mut m, 50_000);
    assert_eq!(m.eeprom()[1], 0xFF);
}

#[test]
fn mclr_during_eeprom_write_sets_wrerr() {
    let mut m = idle_chip();
    m.write(addr::EEDATA, 0x12);
    unlock_and_write(&mut m, 0);
    run_to(&mut m, 1000);
    m.mclr_reset();
    assert_eq!(m.peek(addr::EECON1) & 0x0A, 0x08, "WRERR = 1, WR = 0");
    run_to(&mut m, 30_000);
    assert_eq!(m.eeprom()[0], 0xFF);
    assert_eq!(m.peek(addr::PIR2) & EEIF, 0);
}

#[test]
fn flash_read_skips_two_instructions() {
    // §3.6: the two instructions after BSF EECON1,RD are ignored.
    let mut m = idle_chip();
    m.write(addr::EEADRH, 0x00);
    m.write(addr::EEADR, 0x00);
    m.write(addr::EECON1, 0x81); // EEPGD | RD at cycle 0, pc = 0
                                 // The instruction at 0 stands for the BSF; at the boundary after it the
                                 // core skips two words and loses 2 cycles.
    m.run_until(1);
    assert_eq!(m.cycle(), 3, "2 cycles stalled");
    assert_eq!(m.pc(), 3);
    assert_eq!(m.peek(addr::EEDATA), 0xFF);
    assert_eq!(m.peek(addr::EEDATH), 0x3F);
}

#[test]
fn flash_block_write_stalls_4ms_and_redecodes() {
    let mut m = idle_chip();
    m.write(addr::EEADRH, 0x01);
    let words = [0x3055u16, 0x00A0, 0x2903, 0x0000]; // movlw 55h, movwf 20h, goto 103h, nop
    for (i, w) in words.iter().enumerate() {
        m.write(addr::EEADR, i as u8);
        m.write(addr::EEDATA, *w as u8);
        m.write(addr::EEDATH, (*w >> 8) as u8);
        unlock_and_write(&mut m, 0x80);
        let c = m.cycle();
        m.run_until(c + 1);
        if i < 3 {
            assert_eq!(m.cycle(), c + 3, "buffer load: 2 ignored cycles");
        } else {
            assert_eq!(m.cycle(), c + 1 + 20_000, "block write stalls TPEW = 4 ms");
        }
    }
    assert_eq!(m.program_word(0x100), 0x3055);
    assert_eq!(m.program_word(0x103), 0x0000);
    assert_eq!(m.peek(addr::PIR2) & EEIF, EEIF);
    m.set_pc(0x100);
    let c = m.cycle();
    m.run_until(c + 2);
    assert_eq!(m.peek(0x20), 0x55, "re-decoded words execute");
}

#[test]
fn flash_write_protect_ignores_protected_range() {
    // WRT = 10: 0000-00FFh protected
    let mut m = chip(&[], CFG_HS_NOWDT & 0x3DFF);
    m.write(addr::EEADR, 3);
    m.write(addr::EEDATA, 0);
    m.write(addr::EEDATH, 0);
    unlock_and_write(&mut m, 0x80);
    let c = m.cycle();
    m.run_until(c + 30_000);
    assert_eq!(m.program_word(3), 0x3FFF);
}

#[test]
fn nine_bit_frames() {
    // §10.2: TX9 sends TX9D as the 9th bit (11-bit frame); RX9 puts the 9th
    // received bit in RX9D.
    let mut m = idle_chip();
    m.write(addr::SPBRG, 129);
    m.write(addr::TXSTA, 0x65); // TX9, TXEN, BRGH, TX9D = 1
    m.write(addr::RCSTA, 0xD0); // SPEN, RX9, CREN
    m.write(addr::TXREG, 0x00);
    run_to(&mut m, BIT + 11 * BIT - 1);
    assert_eq!(m.peek(addr::TXSTA) & 0x02, 0);
    run_to(&mut m, BIT + 11 * BIT);
    assert_eq!(m.peek(addr::TXSTA) & 0x02, 0x02, "11 bit times");
    assert_eq!(m.usart_tx_log()[0].data, 0x100);
    assert!(m.usart_tx_log()[0].nine_bit);
    let c = m.cycle();
    m.usart_inject(0x1A5);
    // RC7 was floating: driven high at c, the start bit at c + 1; the stop
    // bit is bit 10.
    let at = c + 1 + decided(10, 130);
    run_to(&mut m, at - 1);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0);
    run_to(&mut m, at);
    assert_eq!(
        m.peek(addr::PIR1) & RCIF,
        RCIF,
        "stop bit of a 9-bit frame decided after its 9th x16 tick"
    );
    assert_eq!(m.peek(addr::RCSTA) & 0x01, 0x01, "RX9D");
    assert_eq!(m.read(addr::RCREG), 0xA5);
}

/// Drive RC7 as a board UART would: an idle-high line, then a frame of
/// `data` (`nbits` data bits, LSB first, one stop bit; `stop` its level)
/// starting at `start`, each bit `bit` cycles long (a real number: the
/// sender's clock is not the chip's), edges at whole cycles.
fn send(m: &mut picsim_emulator::Mcu, start: u64, bit: f64, data: u16, nbits: u32, stop: bool) {
    let rx = Pin::new(Port::C, 7).unwrap();
    let mut levels = vec![false];
    levels.extend((0..nbits).map(|i| data >> i & 1 != 0));
    levels.push(stop);
    for (i, &l) in levels.iter().enumerate() {
        run_to(m, start + (i as f64 * bit).round() as u64);
        m.set_pin_level(rx, Some(l));
    }
    run_to(m, start + ((nbits + 2) as f64 * bit).round() as u64);
    m.set_pin_level(rx, Some(true));
}

/// A chip receiving at `spbrg`, BRGH = 1 (with RC7 idle high from cycle 0).
fn receiver(spbrg: u8, rcsta: u8) -> picsim_emulator::Mcu {
    let mut m = idle_chip();
    m.write(addr::SPBRG, spbrg);
    m.write(addr::TXSTA, 0x04);
    m.write(addr::RCSTA, rcsta);
    m.set_pin_level(Pin::new(Port::C, 7).unwrap(), Some(true));
    m
}

#[test]
fn frames_on_the_rx_pin_at_9600_and_115200_baud() {
    // §10.2.2 from the pin: 9600 baud (SPBRG = 129, 9615 baud on the chip)
    // and 115200 (SPBRG = 10, 113636 baud: -1.4 %), sent at the nominal
    // rates by a terminal: every byte arrives, RCIF when its stop bit is
    // decided.
    for (spbrg, baud) in [(129u8, 9600.0), (10, 115_200.0)] {
        let bit = 5_000_000.0 / baud;
        let tick = spbrg as u64 + 1;
        let mut m = receiver(spbrg, 0x90);
        let mut got = vec![];
        let mut t = 100u64;
        for &b in b"Hi\x00\xFF\x55" {
            send(&mut m, t, bit, b as u16, 8, true);
            let rcif_at = t + decided(9, tick);
            assert!(m.cycle() >= rcif_at);
            assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF, "{baud}: RCIF");
            assert_eq!(m.peek(addr::RCSTA) & 0x04, 0, "{baud}: no FERR");
            got.push(m.read(addr::RCREG));
            t = m.cycle() + 7;
        }
        assert_eq!(got, b"Hi\x00\xFF\x55", "{baud} baud");
    }
}

#[test]
fn rcif_comes_exactly_when_the_stop_bit_is_decided() {
    // 9600 baud: start edge at 1000, stop bit decided 4973 cycles later.
    let mut m = receiver(129, 0x90);
    let rx = Pin::new(Port::C, 7).unwrap();
    run_to(&mut m, 1000);
    m.set_pin_level(rx, Some(false));
    for i in 1..=9u64 {
        run_to(&mut m, 1000 + 520 * i);
        m.set_pin_level(rx, Some(i % 2 == 1 || i == 9)); // 0x55, stop high
    }
    run_to(&mut m, 1000 + decided(9, 130) - 1);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0);
    run_to(&mut m, 1000 + decided(9, 130));
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF);
    assert_eq!(m.read(addr::RCREG), 0x55);
}

#[test]
fn a_wrong_baud_rate_gives_a_framing_error() {
    // The chip at 115200 (bit 44 Tcy), the terminal at 57600 (86.8 Tcy):
    // the receiver's stop-bit samples fall in the sender's data bit 3 of
    // 0x55 (a 0): FERR, which travels with the byte through the FIFO.
    let mut m = receiver(10, 0x90);
    send(&mut m, 100, 5_000_000.0 / 57_600.0, 0x55, 8, true);
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF);
    assert_eq!(m.peek(addr::RCSTA) & 0x04, 0x04, "FERR");
    // The rest of the slow frame has falling edges of its own, which the
    // idle receiver takes for start bits, as silicon does: drain the FIFO.
    let mut n = 0;
    while m.peek(addr::PIR1) & RCIF != 0 {
        let _ = m.read(addr::RCREG);
        n += 1;
    }
    assert!((1..=2).contains(&n));
    m.write(addr::RCSTA, 0x80); // CREN off and on: OERR cleared
    m.write(addr::RCSTA, 0x90);
    // A good frame next: FERR clears with the new head.
    let t = m.cycle() + 1000;
    send(&mut m, t, 5_000_000.0 / 115_200.0, 0x41, 8, true);
    assert_eq!(m.peek(addr::RCSTA) & 0x04, 0);
    assert_eq!(m.read(addr::RCREG), 0x41);
    // A low stop bit at the right rate: FERR, the data as received.
    let t = m.cycle() + 1000;
    send(&mut m, t, 44.0, 0x7E, 8, false);
    assert_eq!(m.peek(addr::RCSTA) & 0x04, 0x04);
    assert_eq!(m.read(addr::RCREG), 0x7E);
}

#[test]
fn each_bit_is_the_majority_of_three_samples() {
    // 9600 baud, x16 tick = 32.5 Tcy: the samples of bit i are at 227.5,
    // 260 and 292.5 cycles into the bit. A glitch covering one sample does
    // not change the bit; covering two it does.
    let rx = Pin::new(Port::C, 7).unwrap();
    for (from, to, want) in [(220u64, 240u64, 0xFFu8), (220, 270, 0xFE)] {
        let mut m = receiver(129, 0x90);
        run_to(&mut m, 1000);
        m.set_pin_level(rx, Some(false)); // start
        run_to(&mut m, 1520);
        m.set_pin_level(rx, Some(true)); // data 0xFF...
        run_to(&mut m, 1520 + from);
        m.set_pin_level(rx, Some(false)); // ... with a glitch in bit 0
        run_to(&mut m, 1520 + to);
        m.set_pin_level(rx, Some(true));
        run_to(&mut m, 1000 + 11 * 520);
        assert_eq!(m.read(addr::RCREG), want, "glitch {from}..{to}");
    }
}

#[test]
fn a_short_low_pulse_is_a_false_start() {
    // A low pulse shorter than the start bit's samples: high at the 7th to
    // 9th ticks, no byte; the next real frame is received normally.
    let rx = Pin::new(Port::C, 7).unwrap();
    let mut m = receiver(129, 0x90);
    run_to(&mut m, 1000);
    m.set_pin_level(rx, Some(false));
    run_to(&mut m, 1100);
    m.set_pin_level(rx, Some(true));
    run_to(&mut m, 9000);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0, "no byte from a glitch");
    send(&mut m, 9000, 520.0, 0x33, 8, true);
    assert_eq!(m.read(addr::RCREG), 0x33);
}

#[test]
fn address_detect_loads_only_bytes_with_the_ninth_bit_set() {
    // §10.2.3: RX9 = 1, ADDEN = 1: a byte with bit 8 = 0 is not loaded.
    let mut m = receiver(129, 0xD8); // SPEN, RX9, CREN, ADDEN
    send(&mut m, 100, 520.0, 0x042, 9, true);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0, "data byte ignored");
    let t = m.cycle() + 100;
    send(&mut m, t, 520.0, 0x1A7, 9, true);
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF, "address byte loaded");
    assert_eq!(m.peek(addr::RCSTA) & 0x01, 0x01, "RX9D");
    assert_eq!(m.read(addr::RCREG), 0xA7);
    // ADDEN cleared: data bytes arrive too.
    m.write(addr::RCSTA, 0xD0);
    let t = m.cycle() + 100;
    send(&mut m, t, 520.0, 0x042, 9, true);
    assert_eq!(m.peek(addr::RCSTA) & 0x01, 0);
    assert_eq!(m.read(addr::RCREG), 0x42);
}

#[test]
fn gpasm_odd_eeprom_org_hex_programs_the_even_bytes() {
    // gpasm 1.4's HEX for `org 0x2101` / `de 1,2,3`, `org 0x2108` /
    // `data 0x1234`, `org 0x2111` / `de 0x55`: gpasm takes an EEPROM org as
    // a HEX byte address, so odd orgs put the values in the high bytes. A
    // programmer stores the low byte of word 0x2100 + n (HEX byte
    // 0x4200 + 2n) as EEPROM byte n and drops the high bytes. (gpsim 0.31
    // reads such a record from its start rounded down to a word: 1, 2, 3 at
    // bytes 0-2, 0x1234 whole at byte 4, 0x55 at byte 8.)
    let hex = ":020000040000FA\n:06420100010002000300B1\n:0242080034126E\n\
               :02421100550056\n:00000001FF\n";
    let img = picsim_emulator::loader::load_hex("odd.hex", hex).unwrap();
    let mut m = picsim_emulator::Mcu::new(&img, picsim_emulator::McuOptions::default());
    let mut want = [0xFFu8; 256];
    want[1..4].fill(0x00);
    want[4] = 0x34;
    want[9] = 0x00;
    assert_eq!(m.eeprom(), &want);
    // The same bytes through EEADR / EECON1.RD (§3.3: EEDATA valid at once).
    for (a, &v) in want.iter().enumerate().take(12) {
        m.write(addr::EEADR, a as u8);
        m.write(addr::EECON1, 0x01);
        assert_eq!(m.peek(addr::EEDATA), v, "EEPROM byte {a}");
    }
}
