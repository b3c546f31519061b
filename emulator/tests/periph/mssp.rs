//! MSSP (DS39582 §9): SPI master and slave, I²C master, on the pins.
//!
//! The timing rules are those of `emulator/src/periph/mssp.rs`'s fidelity
//! table: an SPI master transfer's position p (0..=16) falls p half SCK
//! periods after Q1 of the cycle following the SSPBUF write; an I²C
//! sequence's steps fall TBRG = 2·(SSPADD + 1) Tosc apart from that same
//! Q1. Every expectation below is a cycle number; one cycle off fails.
use crate::util::*;
use picsim_emulator::pins::{Pin, PinEdge, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::Mcu;

const SSPIF: u8 = 0x08;
const BCLIF: u8 = 0x08;
const BF: u8 = 0x01;
const WCOL: u8 = 0x80;
const SSPOV: u8 = 0x40;

fn pin(port: Port, bit: u8) -> Pin {
    Pin::new(port, bit).unwrap()
}
fn sck() -> Pin {
    pin(Port::C, 3)
}
fn sdi() -> Pin {
    pin(Port::C, 4)
}
fn sdo() -> Pin {
    pin(Port::C, 5)
}
fn ss() -> Pin {
    pin(Port::A, 5)
}

/// Run to `until`, collecting the chip's edges on `pins` from the current
/// cycle on (the chips of these tests watch every MSSP pin from the start).
fn edges(m: &mut Mcu, pins: &[Pin], until: u64) -> Vec<(u64, Pin, Option<bool>)> {
    let from = m.cycle();
    let mut out = Vec::new();
    while m.cycle() < until {
        m.run_until(until);
        let mut e: Vec<PinEdge> = Vec::new();
        m.take_edges(&mut e);
        out.extend(
            e.into_iter()
                .filter(|e| pins.contains(&e.pin) && e.cycle >= from)
                .map(|e| (e.cycle, e.pin, e.level)),
        );
    }
    out
}

fn only(e: &[(u64, Pin, Option<bool>)], p: Pin) -> Vec<(u64, Option<bool>)> {
    e.iter().filter(|x| x.1 == p).map(|x| (x.0, x.2)).collect()
}

/// An idle chip that reports the edges of the MSSP pins.
fn watched() -> Mcu {
    let mut m = idle_chip();
    m.watch_pins(&[sck(), sdi(), sdo(), ss()]);
    m
}

/// An SPI master: TRISC3 = TRISC5 = 0 (SCK, SDO out), SDI in.
fn spi_master(sspcon: u8, sspstat: u8) -> Mcu {
    let mut m = watched();
    m.write(addr::TRISC, 0xD7);
    m.write(addr::SSPSTAT, sspstat);
    m.write(addr::SSPCON, sspcon);
    m
}

/// The first cycle at or after `from` in which `f` holds (peeking each
/// cycle).
fn first_cycle(m: &mut Mcu, from: u64, to: u64, f: impl Fn(&Mcu) -> bool) -> Option<u64> {
    run_to(m, from);
    for c in from..to {
        run_to(m, c);
        if f(m) {
            return Some(c);
        }
    }
    None
}

fn sspif(m: &Mcu) -> bool {
    m.peek(addr::PIR1) & SSPIF != 0
}

#[test]
fn spi_master_fosc4_mode0_waveform_and_sspif() {
    // CKP = 0, CKE = 0, Fosc/4: SCK period 1 Tcy. Write at cycle 10:
    // positions at Tosc 44 + 2p, i.e. cycle 11 + p/2; even positions
    // raise SCK and put the next bit on SDO, odd ones lower SCK.
    let mut m = spi_master(0x20, 0x00);
    run_to(&mut m, 10);
    m.write(addr::SSPBUF, 0xA5);
    let e = edges(&mut m, &[sck(), sdo()], 30);
    let mut want_sck = Vec::new();
    for i in 0..8u64 {
        want_sck.push((11 + i, Some(true)));
        want_sck.push((11 + i, Some(false)));
    }
    assert_eq!(only(&e, sck()), want_sck);
    // SDO: 0xA5 = 1010 0101, bit 7 at cycle 11 (it was 0 before).
    assert_eq!(
        only(&e, sdo()),
        vec![
            (11, Some(true)),
            (12, Some(false)),
            (13, Some(true)),
            (14, Some(false)),
            (16, Some(true)),
            (17, Some(false)),
            (18, Some(true)),
        ]
    );
    let mut m = spi_master(0x20, 0x00);
    run_to(&mut m, 10);
    m.write(addr::SSPBUF, 0xA5);
    assert_eq!(first_cycle(&mut m, 10, 40, sspif), Some(19));
    assert_eq!(m.peek(addr::SSPSTAT) & BF, BF);
    // SDI was low throughout: the received byte is 0.
    assert_eq!(m.read(addr::SSPBUF), 0x00);
    assert_eq!(m.peek(addr::SSPSTAT) & BF, 0, "a read clears BF");
}

#[test]
fn spi_master_sspif_at_8_sck_periods_for_each_clock() {
    // SSPM 0000, 0001, 0010: SCK = Fosc/4, /16, /64 → 1, 4, 16 Tcy per bit.
    for (sspm, tcy) in [(0u8, 1u64), (1, 4), (2, 16)] {
        let mut m = spi_master(0x20 | sspm, 0x00);
        run_to(&mut m, 7);
        m.write(addr::SSPBUF, 0x3C);
        assert_eq!(
            first_cycle(&mut m, 7, 300, sspif),
            Some(8 + 8 * tcy),
            "SSPM {sspm}"
        );
    }
}

#[test]
fn spi_master_samples_sdi_in_the_middle_or_at_the_end() {
    // Fosc/16 (bit = 4 Tcy, half = 2 Tcy), CKE = 0. Write at 20: position
    // p at cycle 21 + 2p; SMP = 0 samples at odd p (cycles 23, 27, ...),
    // SMP = 1 at even p ≥ 2 (25, 29, ...). SDI changes every 2 cycles from
    // cycle 22 on with the pattern 1,0,0,1,1,0,1,0,1,1,0,0,1,0,1,1.
    let pattern = [1, 0, 0, 1, 1, 0, 1, 0, 1, 1, 0, 0, 1, 0, 1, 1u8];
    let mut got = Vec::new();
    for smp in [0x00u8, 0x80] {
        let mut m = spi_master(0x21, smp);
        run_to(&mut m, 20);
        for (k, &b) in pattern.iter().enumerate() {
            m.schedule_pin_level(sdi(), Some(b == 1), 22 + 2 * k as u64);
        }
        m.write(addr::SSPBUF, 0x00);
        assert_eq!(first_cycle(&mut m, 20, 80, sspif), Some(21 + 32));
        got.push(m.read(addr::SSPBUF));
    }
    // SMP=0: samples at 23 + 4i see pattern[2i]; SMP=1: at 25 + 4i see
    // pattern[2i + 1].
    let byte = |off: usize| (0..8).fold(0u8, |a, i| (a << 1) | pattern[2 * i + off]);
    assert_eq!(got, vec![byte(0), byte(1)]);
    assert_ne!(byte(0), byte(1));
}

#[test]
fn spi_master_cke1_and_ckp1() {
    // CKP = 1 (idle high), CKE = 1, Fosc/16 (half = 2 Tcy). Write 0x81 at
    // 10: bit 7 on SDO at the write; SCK active (low) at odd positions
    // (cycles 13, 17, ...), idle (high) at even ≥ 2 (15, 19, ..., 43),
    // the next bit at even positions 2..14.
    let mut m = spi_master(0x31, 0x40);
    assert_eq!(m.pin_driven(sck()), Some(true), "idle high");
    run_to(&mut m, 10);
    m.write(addr::SSPBUF, 0x81);
    assert_eq!(m.pin_driven(sdo()), Some(true), "bit 7 at the write");
    let e = edges(&mut m, &[sck(), sdo()], 60);
    let mut want = Vec::new();
    for i in 0..8u64 {
        want.push((13 + 4 * i, Some(false)));
        want.push((15 + 4 * i, Some(true)));
    }
    assert_eq!(only(&e, sck()), want);
    // 1000 0001: bit 6 (0) at position 2 = cycle 15, bit 0 (1) at 14 = 39.
    assert_eq!(
        only(&e, sdo()),
        vec![(10, Some(true)), (15, Some(false)), (39, Some(true))]
    );
}

#[test]
fn spi_master_tmr2_clock_follows_the_matches() {
    // PR2 = 4, prescale 1:1, postscale 1:3 (the SSP takes the match before
    // the postscaler): a match every 5 cycles.
    let mut m = spi_master(0x23, 0x00);
    m.write(addr::PR2, 4);
    m.write(addr::T2CON, 0x14); // TMR2ON, postscale 1:3
                                // Matches at 5, 10, 15, ... (TMR2 counts 0..4 from cycle 0).
    run_to(&mut m, 12);
    m.write(addr::SSPBUF, 0xFF);
    // Position 0 at the first match at or after 13 (15), then one per
    // match: position 16 at 15 + 16·5 = 95.
    let e = edges(&mut m, &[sck()], 100);
    let s = only(&e, sck());
    assert_eq!(s.len(), 16);
    assert_eq!(s[0], (15, Some(true)));
    assert_eq!(s[1], (20, Some(false)));
    assert_eq!(s[15], (90, Some(false)));
    let mut m = spi_master(0x23, 0x00);
    m.write(addr::PR2, 4);
    m.write(addr::T2CON, 0x14);
    run_to(&mut m, 12);
    m.write(addr::SSPBUF, 0xFF);
    assert_eq!(first_cycle(&mut m, 12, 200, sspif), Some(95));
}

#[test]
fn spi_master_wcol_during_a_transfer() {
    let mut m = spi_master(0x21, 0x00);
    run_to(&mut m, 5);
    m.write(addr::SSPBUF, 0x12);
    run_to(&mut m, 37); // position 16 at 6 + 32 = 38
    m.write(addr::SSPBUF, 0x34);
    assert_eq!(m.peek(addr::SSPCON) & WCOL, WCOL, "the write collides");
    assert_eq!(m.peek(addr::SSPBUF), 0x12, "and is ignored");
    run_to(&mut m, 38);
    assert!(sspif(&m));
    m.write(addr::SSPCON, 0x21); // software clears WCOL
    m.write(addr::SSPBUF, 0x34);
    assert_eq!(m.peek(addr::SSPCON) & WCOL, 0, "idle: accepted");
    assert_eq!(m.peek(addr::SSPBUF), 0x34);
}

/// An SPI slave: SCK, SDI in, SDO out.
fn spi_slave(sspcon: u8, sspstat: u8) -> Mcu {
    let mut m = watched();
    m.set_pin_level(sck(), Some(false));
    m.set_pin_level(ss(), Some(false));
    m.write(addr::ADCON1, 0x06); // PORTA digital
    m.write(addr::TRISC, 0xDF);
    m.write(addr::SSPSTAT, sspstat);
    m.write(addr::SSPCON, sspcon);
    m
}

/// The board clocks a byte into a slave: SCK high at `t0 + 10i`, low at
/// `t0 + 10i + 5`, SDI = bit 7 - i from `t0 + 10i - 2`.
fn clock_in(m: &mut Mcu, t0: u64, byte: u8) {
    for i in 0..8u64 {
        let b = byte >> (7 - i) & 1 != 0;
        m.schedule_pin_level(sdi(), Some(b), t0 + 10 * i - 2);
        m.schedule_pin_level(sck(), Some(true), t0 + 10 * i);
        m.schedule_pin_level(sck(), Some(false), t0 + 10 * i + 5);
    }
}

#[test]
fn spi_slave_receives_and_transmits_on_the_pin_edges() {
    // SSPM 0101 (SS off), CKP = 0, CKE = 0: output on rising, sample on
    // falling; the 8th falling edge (t0 + 75) completes the byte.
    let mut m = spi_slave(0x25, 0x00);
    run_to(&mut m, 5);
    m.write(addr::SSPBUF, 0x6A);
    clock_in(&mut m, 20, 0xC3);
    let e = edges(&mut m, &[sdo()], 100);
    // 0x6A = 0110 1010 on the rising edges 20, 30, ...
    assert_eq!(
        only(&e, sdo()),
        vec![
            (30, Some(true)),
            (50, Some(false)),
            (60, Some(true)),
            (70, Some(false)),
            (80, Some(true)),
            (90, Some(false)),
        ]
    );
    let mut m = spi_slave(0x25, 0x00);
    run_to(&mut m, 5);
    m.write(addr::SSPBUF, 0x6A);
    clock_in(&mut m, 20, 0xC3);
    assert_eq!(first_cycle(&mut m, 5, 200, sspif), Some(95));
    assert_eq!(m.read(addr::SSPBUF), 0xC3);
}

#[test]
fn spi_slave_overflow_keeps_the_old_byte() {
    let mut m = spi_slave(0x25, 0x00);
    clock_in(&mut m, 20, 0x11);
    clock_in(&mut m, 120, 0x22);
    run_to(&mut m, 100);
    assert_eq!(m.peek(addr::SSPBUF), 0x11);
    m.write(addr::PIR1, 0);
    assert_eq!(first_cycle(&mut m, 100, 300, sspif), Some(195));
    assert_eq!(m.peek(addr::SSPCON) & SSPOV, SSPOV);
    assert_eq!(m.peek(addr::SSPBUF), 0x11, "the second byte is lost");
    // A write during the transfer collides (slave: once clocking began).
    clock_in(&mut m, 220, 0x33);
    run_to(&mut m, 240);
    m.write(addr::SSPBUF, 0x55);
    assert_eq!(m.peek(addr::SSPCON) & WCOL, WCOL);
}

#[test]
fn spi_slave_select_gates_the_clock_and_floats_sdo() {
    // SSPM 0100: SS control. SS high: SDO floats although TRISC5 = 0, and
    // SCK edges are ignored; SS rising mid-byte resets the count.
    let mut m = spi_slave(0x24, 0x00);
    assert_eq!(m.pin_driven(sdo()), Some(false), "SS low: SDO driven");
    m.set_pin_level(ss(), Some(true));
    assert_eq!(m.pin_driven(sdo()), None, "SS high: SDO floats");
    clock_in(&mut m, 20, 0xFF); // ignored
    run_to(&mut m, 100);
    assert!(!sspif(&m));
    // Four bits with SS low, then SS high, then a whole byte with SS low.
    m.schedule_pin_level(ss(), Some(false), 110);
    for i in 0..4u64 {
        m.schedule_pin_level(sck(), Some(true), 120 + 10 * i);
        m.schedule_pin_level(sck(), Some(false), 125 + 10 * i);
    }
    m.schedule_pin_level(ss(), Some(true), 160);
    m.schedule_pin_level(ss(), Some(false), 170);
    clock_in(&mut m, 200, 0x5A);
    assert_eq!(first_cycle(&mut m, 100, 400, sspif), Some(275));
    assert_eq!(m.peek(addr::SSPBUF), 0x5A);
    assert!(m.pin_driven(sdo()).is_some(), "SS low again: SDO driven");
}

#[test]
fn spi_slave_wakes_the_chip_from_sleep() {
    use picsim_emulator::isa::Insn;
    let mut m = chip(&[Insn::Sleep, Insn::Nop, Insn::Goto { k: 2 }], CFG_HS_NOWDT);
    m.set_external_inputs(true);
    m.set_pin_level(sck(), Some(false));
    m.write(addr::TRISC, 0xDF);
    m.write(addr::SSPCON, 0x25);
    m.write(addr::PIE1, SSPIF);
    m.write(addr::INTCON, 0x40); // PEIE
    clock_in(&mut m, 100, 0x01);
    m.run_until(150);
    assert!(m.pc() <= 1, "asleep until the byte");
    m.run_until(2000);
    assert!(sspif(&m));
    assert!(m.pc() >= 2, "woken by SSPIF");
}

// ---- I²C master ----

fn scl() -> Pin {
    sck()
}
fn sda() -> Pin {
    sdi()
}

/// An I²C master at SSPADD = `sspadd`, both lines pulled up by the board.
fn i2c_master(sspadd: u8) -> Mcu {
    let mut m = watched();
    m.set_pin_level(scl(), Some(true));
    m.set_pin_level(sda(), Some(true));
    m.write(addr::TRISC, 0xFF);
    m.write(addr::SSPADD, sspadd);
    m.write(addr::SSPCON, 0x28);
    m
}

const SEN: u8 = 0x01;
const RSEN: u8 = 0x02;
const PEN: u8 = 0x04;
const RCEN: u8 = 0x08;
const ACKEN: u8 = 0x10;
const ACKSTAT: u8 = 0x40;

#[test]
fn i2c_start_timing_from_sspadd() {
    // SSPADD = 9: TBRG = 20 Tosc = 5 Tcy. SEN at 10: t0 = Tosc 44 (cycle
    // 11); SDA low at t0 + TBRG = cycle 16; SEN = 0 and SSPIF at 21.
    let mut m = i2c_master(9);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    let e = edges(&mut m, &[scl(), sda()], 40);
    assert_eq!(e, vec![(16, sda(), Some(false))]);
    let mut m = i2c_master(9);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    assert_eq!(first_cycle(&mut m, 10, 60, sspif), Some(21));
    assert_eq!(m.peek(addr::SSPCON2) & SEN, 0);
    assert_eq!(m.peek(addr::SSPSTAT) & 0x08, 0x08, "S");
}

#[test]
fn i2c_start_at_a_half_cycle_tbrg() {
    // SSPADD = 4: TBRG = 10 Tosc = 2.5 Tcy. SEN at 10: SDA low at Tosc 54
    // (cycle 13), SSPIF at Tosc 64 (cycle 16).
    let mut m = i2c_master(4);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    let e = edges(&mut m, &[sda()], 40);
    assert_eq!(e, vec![(13, sda(), Some(false))]);
    let mut m = i2c_master(4);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    assert_eq!(first_cycle(&mut m, 10, 60, sspif), Some(16));
}

#[test]
fn i2c_transmit_a_byte_and_read_the_ack() {
    // SSPADD = 9 (TBRG = 5 Tcy). After a start, SSPBUF = 0xA0 at 30: SCL
    // low at the write with bit 7 on SDA; t0 = cycle 31; SCL released at
    // t0 + TBRG = 36, the clocks' rises at 36 + 10i, falls at 41 + 10i.
    for ack in [true, false] {
        let setup = |m: &mut Mcu| {
            run_to(m, 10);
            m.write(addr::SSPCON2, SEN);
            run_to(m, 30);
            m.write(addr::PIR1, 0);
            m.write(addr::SSPBUF, 0xA0);
            if ack {
                // The slave pulls SDA low after the 8th fall (111) and
                // lets go after the 9th (121).
                m.schedule_pin_level(sda(), Some(false), 112);
                m.schedule_pin_level(sda(), Some(true), 122);
            }
        };
        let mut m = i2c_master(9);
        setup(&mut m);
        assert_eq!(m.peek(addr::SSPSTAT) & 0x05, 0x05, "BF and R/W");
        let e = edges(&mut m, &[scl()], 130);
        let s = only(&e, scl());
        assert_eq!(s[0], (30, Some(false)), "SCL low at the write");
        for i in 0..9u64 {
            assert_eq!(s[1 + 2 * i as usize], (36 + 10 * i, None), "rise {i}");
            assert_eq!(
                s[2 + 2 * i as usize],
                (41 + 10 * i, Some(false)),
                "fall {i}"
            );
        }
        assert_eq!(s.len(), 19, "SCL held low after the 9th clock");
        let mut m = i2c_master(9);
        setup(&mut m);
        // BF clears at the 8th fall, SSPIF at the 9th.
        assert_eq!(
            first_cycle(&mut m, 30, 200, |m| m.peek(addr::SSPSTAT) & BF == 0),
            Some(111)
        );
        assert_eq!(first_cycle(&mut m, 111, 200, sspif), Some(121));
        assert_eq!(m.peek(addr::SSPCON2) & ACKSTAT == 0, ack, "ACKSTAT");
        assert_eq!(m.peek(addr::SSPSTAT) & 0x04, 0, "R/W cleared");
    }
}

#[test]
fn i2c_sda_bits_of_a_transmitted_byte() {
    let mut m = i2c_master(9);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    run_to(&mut m, 30);
    m.write(addr::SSPBUF, 0x5A); // 0101 1010
    let e = edges(&mut m, &[sda()], 130);
    // Bit 7 (0) at the write: SDA already low after the start, no edge.
    // Each next bit at the falls 41 + 10i; SDA released for the ACK at 111.
    assert_eq!(
        only(&e, sda()),
        vec![
            (41, None),
            (51, Some(false)),
            (61, None),
            (81, Some(false)),
            (91, None),
            (101, Some(false)),
            (111, None),
        ]
    );
}

#[test]
fn i2c_receive_ack_restart_and_stop() {
    let mut m = i2c_master(9);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    run_to(&mut m, 30);
    m.write(addr::SSPBUF, 0xA1); // done at 121
    run_to(&mut m, 130);
    // RCEN at 130: t0 = 131; SCL released at 136 + 10i, low at 141 + 10i
    // with SDA sampled there. The slave sends 0x96.
    m.write(addr::PIR1, 0);
    m.write(addr::SSPCON2, RCEN);
    let byte = 0x96u8;
    for i in 0..8u64 {
        m.schedule_pin_level(sda(), Some(byte >> (7 - i) & 1 != 0), 132 + 10 * i);
    }
    m.schedule_pin_level(sda(), Some(true), 212);
    assert_eq!(first_cycle(&mut m, 130, 300, sspif), Some(211));
    assert_eq!(m.peek(addr::SSPCON2) & RCEN, 0);
    assert_eq!(m.read(addr::SSPBUF), 0x96);
    // ACKEN (ACKDT = 0) at 220: SDA low at once, SCL released at 226, low
    // at 231 with SSPIF and ACKEN = 0, SDA released.
    run_to(&mut m, 220);
    m.write(addr::PIR1, 0);
    m.write(addr::SSPCON2, ACKEN);
    let e = edges(&mut m, &[scl(), sda()], 240);
    assert_eq!(
        e,
        vec![
            (220, sda(), Some(false)),
            (226, scl(), None),
            (231, scl(), Some(false)),
            (231, sda(), None),
        ]
    );
    assert!(sspif(&m) && m.peek(addr::SSPCON2) & ACKEN == 0);
    // RSEN at 240: SDA released (already), SCL released at 246, SDA low
    // at 251 (S), SSPIF and RSEN = 0 at 256.
    m.write(addr::PIR1, 0);
    m.write(addr::SSPCON2, RSEN);
    let e = edges(&mut m, &[scl(), sda()], 255);
    assert_eq!(e, vec![(246, scl(), None), (251, sda(), Some(false))]);
    assert!(!sspif(&m));
    run_to(&mut m, 256);
    assert!(sspif(&m) && m.peek(addr::SSPCON2) & RSEN == 0);
    // A byte from 260 ends at 261 + 18·5 = 351 with SCL low; PEN at 360:
    // SDA low at once, SCL released at 366, SDA released at 371 (P = 1,
    // S = 0), PEN = 0 and SSPIF at 376.
    run_to(&mut m, 260);
    m.write(addr::SSPBUF, 0x00);
    run_to(&mut m, 360);
    m.write(addr::PIR1, 0);
    m.write(addr::SSPCON2, PEN);
    let e = edges(&mut m, &[scl(), sda()], 375);
    assert_eq!(
        e,
        vec![
            (360, sda(), Some(false)),
            (366, scl(), None),
            (371, sda(), None)
        ]
    );
    assert_eq!(m.peek(addr::SSPSTAT) & 0x18, 0x10, "P set, S clear");
    assert!(!sspif(&m));
    run_to(&mut m, 376);
    assert!(sspif(&m) && m.peek(addr::SSPCON2) & PEN == 0);
}

#[test]
fn i2c_bus_collision_at_start_and_during_a_byte() {
    // SEN with SDA held low by another device: BCLIF at once, SEN cleared.
    let mut m = i2c_master(9);
    m.set_pin_level(sda(), Some(false));
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    assert_eq!(m.peek(addr::PIR2) & BCLIF, BCLIF);
    assert_eq!(m.peek(addr::SSPCON2) & SEN, 0);
    // A '1' bit read back low while SCL is high: BCLIF at that SCL rise.
    let mut m = i2c_master(9);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    run_to(&mut m, 30);
    m.write(addr::SSPBUF, 0x80);
    // Bit 7 = 1 released at the write; the board holds SDA low from 32:
    // SCL rises at 36, the line is checked when SCL is to fall (41).
    m.schedule_pin_level(sda(), Some(false), 32);
    assert_eq!(
        first_cycle(&mut m, 30, 100, |m| m.peek(addr::PIR2) & BCLIF != 0),
        Some(41)
    );
    assert_eq!(m.pin_driven(scl()), None, "lines released");
    assert_eq!(m.pin_driven(sda()), None);
    // The module is idle again: a write is accepted.
    m.write(addr::SSPBUF, 0x00);
    assert_eq!(m.peek(addr::SSPCON) & WCOL, 0);
}

#[test]
fn i2c_clock_stretching_delays_the_high_time() {
    let mut m = i2c_master(9);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    run_to(&mut m, 30);
    m.write(addr::SSPBUF, 0xFF);
    // The slave holds SCL low from 30 to 50: the first release (36) sees
    // it low; the high time starts at 50, the fall comes at 55.
    m.schedule_pin_level(scl(), Some(false), 30);
    m.schedule_pin_level(scl(), Some(true), 50);
    let e = edges(&mut m, &[scl()], 70);
    let s = only(&e, scl());
    assert_eq!(
        &s[..4],
        &[(30, Some(false)), (36, None), (55, Some(false)), (60, None)]
    );
}

#[test]
fn i2c_wcol_while_a_sequence_runs() {
    let mut m = i2c_master(9);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    run_to(&mut m, 12);
    m.write(addr::SSPBUF, 0x12);
    assert_eq!(m.peek(addr::SSPCON) & WCOL, WCOL);
    m.write(addr::SSPCON, 0x28);
    m.write(addr::SSPCON2, SEN | PEN);
    assert_eq!(m.peek(addr::SSPCON) & WCOL, WCOL);
    assert_eq!(m.peek(addr::SSPCON2) & PEN, 0, "not queued");
}

#[test]
fn idle_mssp_schedules_nothing() {
    // Enabled and idle in every mode, the chip runs without a stop.
    for con in [0x20u8, 0x25, 0x28] {
        let mut m = idle_chip();
        m.write(addr::SSPCON, con);
        assert_eq!(
            m.run_until(1_000_000),
            picsim_emulator::StopReason::CycleLimit
        );
        assert_eq!(m.cycle(), 1_000_000);
    }
}

#[test]
fn i2c_byte_after_a_restart_at_a_half_cycle_tbrg() {
    // SSPADD = 12 (400 kHz class at 20 MHz): TBRG = 26 Tosc = 6.5 Tcy.
    let mut m = i2c_master(12);
    run_to(&mut m, 10);
    m.write(addr::SSPCON2, SEN);
    assert!(first_cycle(&mut m, 10, 200, sspif).is_some());
    m.write(addr::PIR1, 0);
    m.write(addr::SSPBUF, 0x20);
    let c = m.cycle();
    assert!(first_cycle(&mut m, c, 400, sspif).is_some());
    m.write(addr::PIR1, 0);
    m.write(addr::SSPCON2, RSEN);
    let c = m.cycle();
    assert!(first_cycle(&mut m, c, 600, sspif).is_some());
    m.write(addr::PIR1, 0);
    let w = m.cycle();
    m.write(addr::SSPBUF, 0xA1);
    // First SCL release at Tosc 4(w+1) + 26 (cycle w + 7); SSPIF at
    // Tosc 4(w+1) + 18·26, i.e. cycle w + 1 + 117.
    let e = edges(&mut m, &[scl()], w + 10);
    assert_eq!(only(&e, scl()), vec![(w, Some(false)), (w + 7, None)]);
    assert_eq!(first_cycle(&mut m, w + 10, w + 300, sspif), Some(w + 118));
}
