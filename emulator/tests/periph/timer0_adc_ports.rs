//! Timer0 (DS39582 §5), A/D converter (§11) and I/O ports (§4).
use crate::util::*;
use picsim_emulator::pins::{Pin, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::Warning;

#[test]
fn tmr0_write_inhibits_two_cycles_at_1_to_1() {
    // §5.1: after a TMR0 write the increment is inhibited for 2 Tcy.
    let mut m = idle_chip();
    m.write(addr::OPTION_REG, 0xC8); // T0CS = 0, PSA = 1
    run_to(&mut m, 50);
    m.write(addr::TMR0, 0x80);
    run_to(&mut m, 51);
    assert_eq!(m.peek(addr::TMR0), 0x80);
    run_to(&mut m, 52);
    assert_eq!(m.peek(addr::TMR0), 0x80);
    run_to(&mut m, 53);
    assert_eq!(m.peek(addr::TMR0), 0x81);
}

#[test]
fn tmr0_write_clears_the_prescaler() {
    // §5.3: a TMR0 write clears the prescaler; 1:2: first increment at +4.
    let mut m = idle_chip();
    m.write(addr::OPTION_REG, 0xC0); // PSA = 0, PS = 000 (1:2)
    run_to(&mut m, 51); // prescaler half way
    m.write(addr::TMR0, 0x10);
    run_to(&mut m, 54);
    assert_eq!(m.peek(addr::TMR0), 0x10);
    run_to(&mut m, 55);
    assert_eq!(m.peek(addr::TMR0), 0x11);
}

#[test]
fn a_ratio_change_keeps_the_prescaler_count_and_moves_the_tap() {
    // Fig. 5-1: the prescaler is an 8-bit counter whose output an 8-to-1
    // MUX picks by PS2:PS0; §5.3: TMR0 writes and CLRWDT clear it, an OPTION
    // write does not. TMR0 = 10h written at 50 (1:16): the counter runs
    // from 52. At 62 it holds 10 = 0b1010; 1:4 taps bit 1, whose low bits 10
    // wrap after 2 more ticks: TMR0 = 11h from 64, then every 4 cycles.
    let mut m = idle_chip();
    m.write(addr::OPTION_REG, 0xC3); // T0CS = 0, PSA = 0, 1:16
    run_to(&mut m, 50);
    m.write(addr::TMR0, 0x10);
    run_to(&mut m, 62);
    m.write(addr::OPTION_REG, 0xC1); // 1:4
    run_to(&mut m, 63);
    assert_eq!(m.peek(addr::TMR0), 0x10);
    run_to(&mut m, 64);
    assert_eq!(m.peek(addr::TMR0), 0x11, "the counter kept its count");
    run_to(&mut m, 68);
    assert_eq!(m.peek(addr::TMR0), 0x12);
    // At 70 the counter holds 18 = 0b1_0010; back to 1:16: its low four
    // bits 0010 wrap after 14 ticks, at 84 (a cleared one: 86).
    run_to(&mut m, 70);
    m.write(addr::OPTION_REG, 0xC3);
    run_to(&mut m, 83);
    assert_eq!(m.peek(addr::TMR0), 0x12);
    run_to(&mut m, 84);
    assert_eq!(m.peek(addr::TMR0), 0x13);
    // Rewriting the same ratio changes nothing: the next increment at 100.
    run_to(&mut m, 90);
    m.write(addr::OPTION_REG, 0xC3);
    run_to(&mut m, 99);
    assert_eq!(m.peek(addr::TMR0), 0x13);
    run_to(&mut m, 100);
    assert_eq!(m.peek(addr::TMR0), 0x14);
    // Through the WDT and back (PSA 0 → 1 → 0): the count starts from 0.
    run_to(&mut m, 105);
    m.write(addr::OPTION_REG, 0xCB); // PSA = 1: TMR0 at 1:1 from here
    run_to(&mut m, 107);
    assert_eq!(m.peek(addr::TMR0), 0x16);
    m.write(addr::OPTION_REG, 0xC0); // PSA = 0, 1:2, a fresh count
    run_to(&mut m, 108);
    assert_eq!(m.peek(addr::TMR0), 0x16);
    run_to(&mut m, 109);
    assert_eq!(m.peek(addr::TMR0), 0x17);
}

#[test]
fn tmr0_overflow_sets_t0if_at_256_ticks() {
    let mut m = idle_chip();
    m.write(addr::OPTION_REG, 0xC1); // 1:4
    run_to(&mut m, 1023);
    assert_eq!(m.peek(addr::INTCON) & 0x04, 0);
    run_to(&mut m, 1024);
    assert_eq!(m.peek(addr::INTCON) & 0x04, 0x04);
    assert_eq!(m.peek(addr::TMR0), 0);
}

/// Conversion time in Tcy for each ADCS2:ADCS0 (Table 11-1): 12 TAD; with
/// the RC clock one Tcy more, added before the A/D clock starts so that a
/// SLEEP after the GO write can execute (note 1 of the A/D conversion timing
/// figure, param. 134 TGO).
#[test]
fn adc_go_done_clears_after_12_tad_for_every_adcs() {
    for (adcs, tcy) in [
        (0b000u8, 6u64),
        (0b100, 12),
        (0b001, 24),
        (0b101, 48),
        (0b010, 96),
        (0b110, 192),
        (0b011, 241),
        (0b111, 241),
    ] {
        let mut m = idle_chip();
        m.write(addr::ADCON1, ((adcs & 4) << 4) | 0x80 | 0x0E); // ADCS2, right justified, AN0 only
        let adcon0 = ((adcs & 3) << 6) | 0x01;
        m.write(addr::ADCON0, adcon0);
        run_to(&mut m, 1000);
        m.set_pin_voltage(Pin::new(Port::A, 0).unwrap(), 2.5);
        m.write(addr::ADCON0, adcon0 | 0x04);
        run_to(&mut m, 1000 + tcy - 1);
        assert_eq!(
            m.peek(addr::ADCON0) & 0x04,
            0x04,
            "ADCS {adcs:03b}: still converting"
        );
        assert_eq!(m.peek(addr::PIR1) & 0x40, 0);
        run_to(&mut m, 1000 + tcy);
        assert_eq!(
            m.peek(addr::ADCON0) & 0x04,
            0,
            "ADCS {adcs:03b}: done at {tcy}"
        );
        assert_eq!(m.peek(addr::PIR1) & 0x40, 0x40);
        let code = u16::from_le_bytes([m.peek(addr::ADRESL), m.peek(addr::ADRESH)]);
        assert_eq!(code, 512, "2.5 V of 5 V");
        let tad_short = m
            .warnings()
            .iter()
            .any(|w| matches!(w, Warning::AdcTadTooShort { .. }));
        // At 20 MHz only 32 Tosc (1.6 µs), 64 Tosc and RC meet TAD >= 1.6 µs.
        assert_eq!(tad_short, tcy < 96, "ADCS {adcs:03b}");
    }
}

/// A conversion start reuses the pin voltage and references the previous
/// start sampled while nothing they depend on changed (`adc.rs`, `Inputs`):
/// between conversions on one chip, each input changes in turn (the pin's
/// voltage, ADCS2:ADCS0, PCFG with an external Vref+, Vref+'s voltage, the
/// pin as an output driving 1 and 0, VDD, the channel), and every result
/// and completion cycle is the datasheet's (§11: 12 TAD after GO;
/// result = floor(Vin · 1024 / (Vref+ - Vref-)), clamped to 1023), as
/// from a chip that sampled afresh.
#[test]
fn adc_inputs_sampled_again_after_every_change_between_conversions() {
    let mut m = idle_chip();
    let an = |n| Pin::new(Port::A, n).unwrap();
    let mut at = 1000;
    run_to(&mut m, at);
    // (what changes, ADCON0 with GO, conversion cycles, result)
    let mut convert =
        |m: &mut picsim_emulator::Mcu, what: &str, adcon0: u8, tcy: u64, code: u16| {
            m.write(addr::ADCON0, adcon0 & !0x04);
            m.write(addr::ADCON0, adcon0 | 0x04);
            run_to(m, at + tcy - 1);
            assert_eq!(m.peek(addr::ADCON0) & 0x04, 0x04, "{what}: converting");
            run_to(m, at + tcy);
            assert_eq!(m.peek(addr::ADCON0) & 0x04, 0, "{what}: done after {tcy}");
            let got = u16::from_le_bytes([m.peek(addr::ADRESL), m.peek(addr::ADRESH)]);
            assert_eq!(got, code, "{what}");
            at += tcy + 100;
            run_to(m, at);
        };
    m.write(addr::ADCON1, 0x8E); // right justified, AN0 only, Vref = VDD
    m.set_pin_voltage(an(0), 2.5);
    convert(&mut m, "first", 0x81, 96, 512); // Fosc/32: TAD = 8 Tcy
    convert(&mut m, "same inputs", 0x81, 96, 512);
    m.set_pin_voltage(an(0), 1.25);
    convert(&mut m, "pin voltage", 0x81, 96, 256);
    convert(&mut m, "ADCS1:0 = Fosc/8", 0x41, 24, 256);
    m.write(addr::ADCON1, 0x85); // PCFG 0101: AN0, AN1 analog, Vref+ = AN3
    m.set_pin_voltage(an(3), 2.5);
    convert(&mut m, "Vref+ = AN3", 0x41, 24, 512);
    m.set_pin_voltage(an(3), 5.0);
    convert(&mut m, "Vref+ voltage", 0x41, 24, 256);
    m.write(addr::ADCON1, 0xC5); // ADCS2: Fosc/16
    convert(&mut m, "ADCS2", 0x41, 48, 256);
    m.write(addr::TRISA, 0xFE);
    m.write(addr::PORTA, 0x01);
    convert(&mut m, "AN0 an output at 1", 0x41, 48, 1023);
    m.write(addr::PORTA, 0x00);
    convert(&mut m, "AN0 an output at 0", 0x41, 48, 0);
    m.write(addr::TRISA, 0xFF);
    m.write(addr::ADCON1, 0x8E);
    m.set_pin_voltage(an(0), 2.25);
    convert(&mut m, "2.25 V of 5 V", 0x81, 96, 460);
    m.set_supply_voltage(4.5);
    convert(&mut m, "VDD", 0x81, 96, 512);
    m.write(addr::ADCON1, 0x80); // AN0-AN7 analog
    m.set_pin_voltage(an(1), 3.375);
    convert(&mut m, "channel AN1", 0x89, 96, 768);
    convert(&mut m, "channel AN0", 0x81, 96, 512);
}

#[test]
fn adc_acquisition_warning_and_left_justify() {
    let mut m = idle_chip();
    m.write(addr::ADCON1, 0x0E);
    m.set_pin_voltage(Pin::new(Port::A, 0).unwrap(), 5.0);
    m.write(addr::ADCON0, 0x81);
    run_to(&mut m, 10);
    m.write(addr::ADCON0, 0x85); // GO 2 µs after ADON: < Tacq
    assert!(matches!(
        m.warnings(),
        [Warning::AdcAcquisition {
            channel: 0,
            elapsed_cycles: 10,
            ..
        }]
    ));
    run_to(&mut m, 200);
    assert_eq!(m.peek(addr::ADRESH), 0xFF);
    assert_eq!(m.peek(addr::ADRESL), 0xC0);
}

#[test]
fn the_conversion_and_warning_logs_survive_resets_and_count_what_they_drop() {
    let mut m = idle_chip();
    m.set_adc_log(true);
    m.write(addr::ADCON1, 0x8E);
    m.set_pin_voltage(Pin::new(Port::A, 0).unwrap(), 2.5);
    m.write(addr::ADCON0, 0x81);
    run_to(&mut m, 1000);
    m.write(addr::ADCON0, 0x85);
    run_to(&mut m, 1100);
    // Not taken yet when the chip resets: the conversion stays logged and
    // the log stays on.
    m.mclr_reset();
    m.reset(picsim_emulator::ResetKind::Watchdog);
    m.write(addr::ADCON1, 0x8E);
    m.write(addr::ADCON0, 0x81);
    run_to(&mut m, 3000);
    m.write(addr::ADCON0, 0x85);
    run_to(&mut m, 3100);
    let mut conv = Vec::new();
    m.take_adc_conversions(&mut conv);
    let got: Vec<(u64, u16)> = conv.iter().map(|c| (c.cycle, c.result)).collect();
    assert_eq!(got, vec![(1096, 512), (3096, 512)]);
    assert_eq!(m.adc_conversions_dropped(), 0);
    // Warnings: kept across resets, at most WARNINGS_CAPACITY, the rest
    // counted. (GO right after ADON: one Tacq warning each.)
    assert_eq!(m.warnings().len(), 0);
    let cap = picsim_emulator::log::WARNINGS_CAPACITY;
    for i in 0..cap + 5 {
        m.write(addr::ADCON0, 0x00);
        m.write(addr::ADCON0, 0x81);
        m.write(addr::ADCON0, 0x85);
        if i == 3 {
            m.mclr_reset();
            m.write(addr::ADCON1, 0x8E);
        }
    }
    assert_eq!(m.warnings().len(), cap);
    assert_eq!(m.warnings_dropped(), 5);
}

#[test]
fn ra4_is_open_drain_and_analog_pins_read_0() {
    let mut m = idle_chip();
    let ra4 = Pin::new(Port::A, 4).unwrap();
    m.write(addr::TRISA, 0x00);
    m.write(addr::PORTA, 0x10);
    assert_eq!(m.pin_driven(ra4), None, "a 1 releases RA4");
    m.write(addr::PORTA, 0x00);
    assert_eq!(m.pin_driven(ra4), Some(false));
    // POR ADCON1 = 0: RA0-3, RA5 analog: read 0 even when driven high.
    let mut m = idle_chip();
    m.set_pin_level(Pin::new(Port::A, 0).unwrap(), Some(true));
    assert_eq!(m.read(addr::PORTA) & 1, 0);
    m.write(addr::ADCON1, 0x06); // all digital
    assert_eq!(m.read(addr::PORTA) & 1, 1);
}

#[test]
fn portb_pullups_and_change_mismatch_cleared_by_read() {
    // §4.2: RBPU = 0 pulls inputs up; RBIF while RB7:4 differ from the last read.
    let mut m = idle_chip();
    assert_eq!(m.read(addr::PORTB), 0x00, "floating inputs read 0 (picsim)");
    m.write(addr::OPTION_REG, 0x7F); // RBPU = 0
    m.write(addr::INTCON, 0);
    assert_eq!(m.read(addr::PORTB), 0xFF);
    m.write(addr::INTCON, 0);
    let rb5 = Pin::new(Port::B, 5).unwrap();
    m.set_pin_level(rb5, Some(false));
    assert_eq!(m.peek(addr::INTCON) & 0x01, 0x01);
    assert_eq!(m.read(addr::PORTB), 0xDF); // ends the mismatch
    m.write(addr::INTCON, 0);
    run_to(&mut m, 10);
    assert_eq!(m.peek(addr::INTCON) & 0x01, 0, "no new mismatch");
}

#[test]
fn int_edge_select() {
    // OPTION.INTEDG = 0: INTF on the falling edge of RB0.
    let mut m = idle_chip();
    let rb0 = Pin::new(Port::B, 0).unwrap();
    m.set_pin_level(rb0, Some(true));
    m.write(addr::OPTION_REG, 0xBF);
    m.write(addr::INTCON, 0);
    m.set_pin_level(rb0, Some(true));
    assert_eq!(m.peek(addr::INTCON) & 0x02, 0);
    m.set_pin_level(rb0, Some(false));
    assert_eq!(m.peek(addr::INTCON) & 0x02, 0x02);
}

#[test]
fn sleep_aborts_a_tosc_conversion_but_not_an_rc_one() {
    // §11.7: only the RC clock converts in SLEEP; ADIF then wakes the chip.
    use picsim_emulator::isa::Insn;
    for (adcon0, wakes) in [(0x81u8, false), (0xC1, true)] {
        let mut m = chip(
            &[Insn::Sleep, Insn::Movlw { k: 9 }, Insn::Goto { k: 2 }],
            CFG_RC_NOWDT,
        );
        m.write(addr::ADCON1, 0x0E);
        m.write(addr::PIE1, 0x40);
        m.write(addr::INTCON, 0x40);
        m.write(addr::ADCON0, adcon0);
        m.write(addr::ADCON0, adcon0 | 0x04); // GO, then SLEEP at cycle 0
        let r = m.run_until(1000);
        assert_eq!(!m.is_asleep(), wakes, "ADCON0 {adcon0:#x}");
        if wakes {
            assert_eq!(m.w(), 9);
        } else {
            assert_eq!(r, picsim_emulator::StopReason::SleepForever);
            assert_eq!(m.peek(addr::ADCON0), adcon0, "GO cleared, ADON kept");
        }
    }
}

#[test]
fn a_scheduled_board_drive_lands_at_its_cycle_without_stopping_the_chip() {
    // RB0/INT falling edge queued for cycle 1001 while the chip runs on:
    // INTF is clear at 1000 and set at 1001 (a board edge is seen at its
    // cycle), in one run_until call.
    let mut m = idle_chip();
    let rb0 = Pin::new(Port::B, 0).unwrap();
    m.write(addr::OPTION_REG, 0xBF); // INTEDG = 0: falling edge
    m.set_pin_level(rb0, Some(true));
    m.schedule_pin_level(rb0, Some(false), 1001);
    m.schedule_pin_level(rb0, Some(true), 2000);
    assert_eq!(m.pin_drives_pending(), 2);
    run_to(&mut m, 1000);
    assert_eq!(m.peek(addr::INTCON) & 0x02, 0);
    assert!(m.pin_level(rb0));
    run_to(&mut m, 1001);
    assert_eq!(m.peek(addr::INTCON) & 0x02, 0x02);
    assert!(!m.pin_level(rb0));
    assert_eq!(m.pin_drives_pending(), 1);
    run_to(&mut m, 3000);
    assert!(m.pin_level(rb0));
    assert_eq!(m.pin_drives_pending(), 0);
}

#[test]
fn scheduled_drives_of_one_cycle_apply_in_call_order_and_past_ones_at_once() {
    let mut m = idle_chip();
    let ra4 = Pin::new(Port::A, 4).unwrap();
    run_to(&mut m, 50);
    // A drive for a cycle already past applies now.
    m.schedule_pin_level(ra4, Some(true), 49);
    assert!(m.pin_level(ra4));
    m.schedule_pin_level(ra4, Some(false), 60);
    m.schedule_pin_level(ra4, Some(true), 60);
    run_to(&mut m, 61);
    assert!(m.pin_level(ra4), "the later call wins");
}

#[test]
fn a_delayed_watch_stops_the_chip_that_many_cycles_after_the_first_edge() {
    use picsim_emulator::isa::Insn;
    // RB1 toggles every 4 cycles from cycle 1 (CLRF TRISB at 0); watched
    // with a delay of 10: the first stop is at 1 + 10 with every edge up
    // to then, in order, and an ordinary watch would stop at 1.
    let prog = [
        Insn::Bsf { f: 0x03, b: 5 },
        Insn::Clrf { f: 0x06 },
        Insn::Bcf { f: 0x03, b: 5 },
        Insn::Movlw { k: 0x02 },
        Insn::Xorwf {
            f: 0x06,
            d: picsim_emulator::isa::Dest::F,
        },
        Insn::Goto { k: 3 },
    ];
    let rb1 = Pin::new(Port::B, 1).unwrap();
    let mut m = chip(&prog, CFG_HS_NOWDT);
    m.watch_pins(&[rb1]);
    m.watch_pins_delayed(&[rb1], 10);
    assert_eq!(m.run_until(1000), picsim_emulator::StopReason::PinChange);
    let mut edges = Vec::new();
    m.take_edges(&mut edges);
    assert_eq!(edges[0].cycle, 1);
    assert!(
        m.cycle() >= 11 && m.cycle() <= 12,
        "stopped at {}",
        m.cycle()
    );
    assert!(edges.len() >= 3, "{edges:?}");
    assert!(edges.iter().all(|e| e.cycle <= m.cycle()));
    let mut eager = chip(&prog, CFG_HS_NOWDT);
    eager.watch_pins(&[rb1]);
    assert_eq!(
        eager.run_until(1000),
        picsim_emulator::StopReason::PinChange
    );
    assert!(eager.cycle() <= 2, "{}", eager.cycle());
}
