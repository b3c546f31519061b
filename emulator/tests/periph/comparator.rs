//! The comparators and CVRCON voltage reference (DS39582 §12, §13) through
//! the chip: the eight CM modes, CxINV, CIS, CVREF, CMIF and its mismatch
//! latch, the RA4/RA5 outputs, analog pins, timing and SLEEP.
use crate::util::*;
use picsim_emulator::isa::{Dest, Insn};
use picsim_emulator::pins::{Pin, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::{Mcu, Observer, Step};

fn ra(bit: u8) -> Pin {
    Pin::new(Port::A, bit).unwrap()
}

/// Apply RA0..RA3 voltages.
fn volts(m: &mut Mcu, v: [f64; 4]) {
    for (i, &x) in v.iter().enumerate() {
        m.set_pin_voltage(ra(i as u8), x);
    }
}

fn outs(m: &Mcu) -> u8 {
    m.peek(addr::CMCON) >> 6
}

#[test]
fn the_eight_modes_compare_the_datasheet_inputs() {
    // (CMCON, RA0..RA3 volts, C2OUT:C1OUT)
    let cases: &[(u8, [f64; 4], u8)] = &[
        // 000 reset and 111 off: outputs 0.
        (0x00, [0.0, 0.0, 5.0, 5.0], 0b00),
        (0x07, [0.0, 0.0, 5.0, 5.0], 0b00),
        (0x37, [0.0, 0.0, 5.0, 5.0], 0b00), // inverted but off: still 0
        // 001: C1 = RA3 > RA0; C2 off.
        (0x01, [1.0, 0.0, 5.0, 2.0], 0b01),
        (0x01, [3.0, 0.0, 5.0, 2.0], 0b00),
        // 010 two independent: C1 RA3 > RA0, C2 RA2 > RA1.
        (0x02, [1.0, 1.0, 2.0, 2.0], 0b11),
        (0x02, [1.0, 3.0, 2.0, 2.0], 0b01),
        (0x02, [3.0, 1.0, 2.0, 2.0], 0b10),
        (0x03, [1.0, 3.0, 2.0, 2.0], 0b01),
        // 100 common reference RA2: RA3 does not take part.
        (0x04, [1.0, 3.0, 2.0, 0.0], 0b01),
        (0x04, [3.0, 1.0, 2.0, 5.0], 0b10),
        (0x05, [1.0, 1.0, 2.0, 0.0], 0b11),
        // inversion per comparator.
        (0x12, [1.0, 1.0, 2.0, 2.0], 0b10),
        (0x22, [1.0, 1.0, 2.0, 2.0], 0b01),
        (0x32, [1.0, 1.0, 2.0, 2.0], 0b00),
        // equal inputs: VIN+ > VIN- is false.
        (0x02, [2.0, 2.0, 2.0, 2.0], 0b00),
    ];
    for &(cmcon, v, want) in cases {
        let mut m = idle_chip();
        volts(&mut m, v);
        m.write(addr::CMCON, cmcon);
        assert_eq!(outs(&m), want, "CMCON {cmcon:02X} {v:?}");
        // The outputs follow later voltage changes too.
        volts(&mut m, [v[0], v[1], v[2], v[3]]);
        assert_eq!(outs(&m), want, "CMCON {cmcon:02X} {v:?} (again)");
    }
}

#[test]
fn mode_110_compares_against_cvref_with_cis_switching_vin_minus() {
    // CVRR = 1: CVREF = CVR/24 * VDD; CVR = 6 -> 1.25 V.
    let mut m = idle_chip();
    m.write(addr::CVRCON, 0xA6);
    m.write(addr::CMCON, 0x06);
    volts(&mut m, [1.24, 1.26, 0.0, 0.0]);
    assert_eq!(outs(&m), 0b01);
    volts(&mut m, [1.26, 1.24, 0.0, 0.0]);
    assert_eq!(outs(&m), 0b10);
    // CIS = 1: C1 VIN- is RA3, C2 VIN- is RA2.
    m.write(addr::CMCON, 0x0E);
    volts(&mut m, [5.0, 5.0, 1.26, 1.24]);
    assert_eq!(outs(&m), 0b01);
    // CVRR = 0: CVREF = VDD/4 + CVR/32 * VDD; CVR = 8 -> 2.5 V.
    m.write(addr::CVRCON, 0x88);
    volts(&mut m, [0.0, 0.0, 2.49, 2.51]);
    assert_eq!(outs(&m), 0b10);
    // CVREN = 0: the reference is off (0 V).
    m.write(addr::CVRCON, 0x08);
    volts(&mut m, [0.0, 0.0, 0.1, 0.1]);
    assert_eq!(outs(&m), 0b00);
}

#[test]
fn cvroe_puts_cvref_on_ra2_for_the_converter() {
    let mut m = idle_chip();
    m.set_pin_voltage(ra(2), 4.0);
    m.write(addr::CVRCON, 0xE0 | 12); // CVREN, CVROE, CVRR: 12/24 * 5 = 2.5 V
    assert!((m.pin_voltage(ra(2)) - 2.5).abs() < 1e-9);
    // AN2 converts it: 2.5 V of 5 V is 512.
    m.write(addr::ADCON1, 0x80);
    m.write(addr::ADCON0, 0x91); // Fosc/32, AN2, ADON
    run_to(&mut m, 200);
    m.write(addr::ADCON0, 0x95);
    run_to(&mut m, 300);
    let code = (u16::from(m.peek(addr::ADRESH)) << 8) | u16::from(m.peek(0x9E));
    assert_eq!(code, 512);
    m.write(addr::CVRCON, 0xA0 | 12); // CVROE off: the board's 4 V again
    assert!((m.pin_voltage(ra(2)) - 4.0).abs() < 1e-9);
}

#[test]
fn analog_inputs_of_the_mode_read_0_through_porta() {
    let cases: &[(u8, u8)] = &[
        (0x07, 0x0F),
        (0x00, 0x00),
        (0x01, 0x06),
        (0x02, 0x00),
        (0x04, 0x08),
        (0x06, 0x00),
    ];
    for &(cmcon, digital) in cases {
        let mut m = idle_chip();
        m.write(addr::ADCON1, 0x06); // PCFG: all digital
        for b in 0..4 {
            m.set_pin_level(ra(b), Some(true));
        }
        m.write(addr::CMCON, cmcon);
        assert_eq!(m.read(addr::PORTA) & 0x0F, digital, "CMCON {cmcon:02X}");
    }
}

#[test]
fn outputs_drive_ra4_open_drain_and_ra5_when_tris_allows() {
    let mut m = idle_chip();
    m.write(addr::ADCON1, 0x06);
    volts(&mut m, [1.0, 3.0, 2.0, 2.0]); // C1 = 1, C2 = 0
    m.write(addr::CMCON, 0x03);
    assert_eq!(outs(&m), 0b01);
    // TRISA inputs: the outputs stay off the pins.
    assert_eq!(m.pin_driven(ra(4)), None);
    assert_eq!(m.pin_driven(ra(5)), None);
    m.write(addr::TRISA, 0x0F);
    assert_eq!(m.pin_driven(ra(4)), None, "RA4 open drain releases a 1");
    assert_eq!(m.pin_driven(ra(5)), Some(false));
    volts(&mut m, [3.0, 1.0, 2.0, 2.0]); // C1 = 0, C2 = 1
    assert_eq!(m.pin_driven(ra(4)), Some(false));
    assert_eq!(m.pin_driven(ra(5)), Some(true));
    // Mode 010 has no outputs: the latches drive again (0).
    m.write(addr::PORTA, 0x20);
    m.write(addr::CMCON, 0x02);
    assert_eq!(m.pin_driven(ra(5)), Some(true));
    assert_eq!(m.pin_driven(ra(4)), Some(false));
}

#[test]
fn cmif_stays_set_while_the_mismatch_lasts() {
    let mut m = idle_chip();
    volts(&mut m, [1.0, 1.0, 0.0, 0.0]);
    m.write(addr::CMCON, 0x02); // both 0, latched 0
    assert_eq!(m.peek(addr::PIR2) & 0x40, 0);
    m.set_pin_voltage(ra(3), 2.0); // C1 -> 1
    assert_eq!(m.peek(addr::PIR2) & 0x40, 0x40);
    // Clearing CMIF without reading CMCON: set again.
    m.write(addr::PIR2, 0x00);
    assert_eq!(m.peek(addr::PIR2) & 0x40, 0x40, "mismatch persists");
    // A CMCON read ends the mismatch; then CMIF clears for good.
    m.read(addr::CMCON);
    m.write(addr::PIR2, 0x00);
    assert_eq!(m.peek(addr::PIR2) & 0x40, 0);
    // A peek (debugger) does not end a mismatch.
    m.set_pin_voltage(ra(3), 0.5); // C1 -> 0
    m.peek(addr::CMCON);
    m.write(addr::PIR2, 0x00);
    assert_eq!(m.peek(addr::PIR2) & 0x40, 0x40);
    // Back to the latched value before clearing: the flag stays as set,
    // clearing it now sticks.
    m.set_pin_voltage(ra(3), 2.0);
    m.write(addr::PIR2, 0x00);
    assert_eq!(m.peek(addr::PIR2) & 0x40, 0);
}

#[derive(Default)]
struct Acks {
    ack: Option<u64>,
    isr: Option<u64>,
}

impl Observer for Acks {
    fn step(&mut self, _: &Mcu, s: Step) {
        match s {
            Step::Interrupt { cycle, .. } if self.ack.is_none() => self.ack = Some(cycle),
            Step::Insn { cycle, pc: 4, .. } if self.isr.is_none() && self.ack.is_some() => {
                self.isr = Some(cycle)
            }
            _ => {}
        }
    }
}

fn first_interrupt(m: &mut Mcu, limit: u64) -> (u64, u64) {
    let mut o = Acks::default();
    m.run_until_with(limit, &mut o);
    (o.ack.expect("acknowledged"), o.isr.expect("ISR ran"))
}

fn enable_cmie(m: &mut Mcu) {
    m.write(addr::PIE2, 0x40);
    m.write(addr::INTCON, 0xC0);
}

#[test]
fn a_board_voltage_change_interrupts_with_the_usual_latency() {
    for t in [7u64, 8] {
        let mut m = idle_chip();
        volts(&mut m, [1.0, 1.0, 0.0, 0.0]);
        m.write(addr::CMCON, 0x02);
        enable_cmie(&mut m);
        run_to(&mut m, t);
        m.set_pin_voltage(ra(3), 2.0);
        assert_eq!(first_interrupt(&mut m, t + 10), (t + 1, t + 3), "t = {t}");
    }
}

#[test]
fn an_instructions_cmcon_write_is_seen_a_cycle_later() {
    // movlw 0x02 (0); bsf STATUS,RP0 (1); movwf CMCON at cycle 2: C1 goes
    // to 1, CMIF seen at 3, acknowledge 4, ISR 6, as after a software
    // `bsf PIR2,CMIF` at cycle 2.
    let prog = [
        Insn::Movlw { k: 0x02 },
        Insn::Bsf { f: 0x03, b: 5 },
        Insn::Movwf { f: 0x1C },
    ];
    let mut m = chip(&prog, CFG_HS_NOWDT);
    volts(&mut m, [1.0, 1.0, 0.0, 2.0]);
    enable_cmie(&mut m);
    assert_eq!(first_interrupt(&mut m, 20), (4, 6));
    assert_eq!(m.peek(addr::CMCON) & 0xC0, 0x40);
    // A CVRCON write that flips an output: the same latency.
    let prog = [
        Insn::Movlw { k: 0xAF },
        Insn::Bsf { f: 0x03, b: 5 },
        Insn::Movwf { f: 0x1D },
    ];
    let mut m = chip(&prog, CFG_HS_NOWDT);
    m.write(addr::CVRCON, 0xA0); // 0 V
    volts(&mut m, [1.0, 5.0, 0.0, 0.0]);
    m.write(addr::CMCON, 0x06);
    assert_eq!(m.read(addr::CMCON) & 0xC0, 0x00);
    enable_cmie(&mut m);
    // CVREF = 15/24 * 5 = 3.125 V > 1.0 V: C1 -> 1 at the write (cycle 2).
    assert_eq!(first_interrupt(&mut m, 20), (4, 6));
}

#[test]
fn a_firmware_polls_cmcon_and_copies_c1out() {
    // loop: movf CMCON,W ; movwf 0x20 (bank 1: 0xA0) ; goto loop
    let prog = [
        Insn::Bsf { f: 0x03, b: 5 },
        Insn::Movlw { k: 0x02 },
        Insn::Movwf { f: 0x1C },
        Insn::Movf {
            f: 0x1C,
            d: Dest::W,
        },
        Insn::Movwf { f: 0x20 },
        Insn::Goto { k: 3 },
    ];
    let mut m = chip(&prog, CFG_HS_NOWDT);
    volts(&mut m, [1.0, 1.0, 0.0, 0.0]);
    m.run_until(50);
    assert_eq!(m.peek(0xA0) & 0xC0, 0x00);
    m.set_pin_voltage(ra(3), 4.0);
    m.set_pin_voltage(ra(2), 4.0);
    m.run_until(60);
    assert_eq!(m.peek(0xA0) & 0xC0, 0xC0);
}

#[test]
fn cmif_wakes_the_chip_from_sleep() {
    let prog = [Insn::Sleep, Insn::Movlw { k: 7 }, Insn::Goto { k: 2 }];
    let mut m = chip(&prog, CFG_HS_NOWDT);
    m.set_external_inputs(true);
    volts(&mut m, [1.0, 1.0, 0.0, 0.0]);
    m.write(addr::CMCON, 0x02);
    m.write(addr::PIE2, 0x40);
    m.write(addr::INTCON, 0x40); // PEIE, GIE = 0: wake, no vector
    m.run_until(1000);
    assert!(m.is_asleep());
    assert_eq!(m.cycle(), 1000);
    m.set_pin_voltage(ra(3), 2.0);
    m.run_until(5000);
    assert!(!m.is_asleep());
    assert_eq!(m.w(), 7);
}
