//! Timer1, Timer2 and CCP/PWM timing against DS39582 §6-§8.
//! Register writes through `Mcu::write` happen at the chip's current cycle,
//! as an instruction starting at that cycle would do them; the program is
//! erased flash (1-cycle `addlw 0xff`), so `run_to` lands on exact cycles.

use crate::util::*;
use picsim_emulator::pins::{Pin, PinEdge, Port};
use picsim_emulator::sfr::addr;

const TMR1IF: u8 = 0x01;
const TMR2IF: u8 = 0x02;
const CCP1IF: u8 = 0x04;

fn tmr1(m: &picsim_emulator::Mcu) -> u16 {
    u16::from_le_bytes([m.peek(addr::TMR1L), m.peek(addr::TMR1H)])
}

#[test]
fn timer1_internal_clock_counts_every_cycle_and_overflows_at_65536() {
    // §6: TMR1 increments at Fosc/4 through a 1:1 prescaler; TMR1IF on FFFFh→0000h.
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x01);
    run_to(&mut m, 100);
    assert_eq!(tmr1(&m), 100);
    run_to(&mut m, 65_535);
    assert_eq!(tmr1(&m), 0xFFFF);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, 0);
    run_to(&mut m, 65_536);
    assert_eq!(tmr1(&m), 0);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, TMR1IF);
}

#[test]
fn timer1_prescaler_1_to_8() {
    // §6, T1CKPS = 11: one increment per 8 Tcy.
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x31);
    run_to(&mut m, 15);
    assert_eq!(tmr1(&m), 1);
    run_to(&mut m, 16);
    assert_eq!(tmr1(&m), 2);
    run_to(&mut m, 8 * 65_536 - 1);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, 0);
    run_to(&mut m, 8 * 65_536);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, TMR1IF);
}

#[test]
fn timer1_write_clears_prescaler_and_keeps_other_byte() {
    // §6.4: writing TMR1H or TMR1L clears the prescaler.
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x21); // 1:4
    run_to(&mut m, 403); // TMR1 = 100, prescaler at 3
    assert_eq!(tmr1(&m), 100);
    m.write(addr::TMR1L, 0xF0);
    assert_eq!(tmr1(&m), 0x00F0);
    run_to(&mut m, 406);
    assert_eq!(tmr1(&m), 0x00F0);
    run_to(&mut m, 407); // 4 cycles after the write, not 1
    assert_eq!(tmr1(&m), 0x00F1);
    m.write(addr::TMR1H, 0xFF);
    assert_eq!(tmr1(&m), 0xFFF1);
    run_to(&mut m, 407 + 4 * 15 - 1);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, 0);
    run_to(&mut m, 407 + 4 * 15);
    assert_eq!(tmr1(&m), 0);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, TMR1IF);
}

#[test]
fn timer1_off_freezes_the_count() {
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x01);
    run_to(&mut m, 50);
    m.write(addr::T1CON, 0x00);
    run_to(&mut m, 500);
    assert_eq!(tmr1(&m), 50);
    m.write(addr::T1CON, 0x01);
    run_to(&mut m, 510);
    assert_eq!(tmr1(&m), 60);
}

#[test]
fn timer1_counts_t1cki_rising_edges() {
    // §6.5: TMR1CS = 1, T1OSCEN = 0: rising edges on RC0/T1CKI; enabled with
    // the pin low, the first of the 5 is not counted (Fig. 6-2).
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x03);
    let rc0 = Pin::new(Port::C, 0).unwrap();
    for i in 0..5u64 {
        m.set_pin_level(rc0, Some(true));
        run_to(&mut m, 10 + 20 * i);
        m.set_pin_level(rc0, Some(false));
        run_to(&mut m, 20 + 20 * i);
    }
    assert_eq!(tmr1(&m), 4);
}

#[test]
fn timer1_counter_needs_a_falling_edge_before_the_first_rising_one() {
    // §6.5, Fig. 6-2: "in Counter mode, a falling edge must be registered by
    // the counter prior to the first incrementing rising edge". T1CKI low at
    // enable: the first rising edge is not counted, the next ones are.
    let rc0 = Pin::new(Port::C, 0).unwrap();
    let mut m = idle_chip();
    m.set_pin_level(rc0, Some(false));
    m.write(addr::T1CON, 0x03);
    m.set_pin_level(rc0, Some(true));
    run_to(&mut m, 10);
    assert_eq!(tmr1(&m), 0, "the first rising edge after enable");
    m.set_pin_level(rc0, Some(false));
    run_to(&mut m, 20);
    m.set_pin_level(rc0, Some(true));
    run_to(&mut m, 30);
    assert_eq!(tmr1(&m), 1);
    // T1CKI high at enable: falling, then rising counts at once.
    let mut m = idle_chip();
    m.set_pin_level(rc0, Some(true));
    m.write(addr::T1CON, 0x03);
    m.set_pin_level(rc0, Some(false));
    run_to(&mut m, 10);
    m.set_pin_level(rc0, Some(true));
    run_to(&mut m, 20);
    assert_eq!(tmr1(&m), 1, "enabled high");
    // Switching the counter off and on again disarms it; so does TMR1CS
    // 0 → 1 with the timer on.
    m.write(addr::T1CON, 0x02);
    m.set_pin_level(rc0, Some(false));
    m.write(addr::T1CON, 0x03);
    m.set_pin_level(rc0, Some(true));
    run_to(&mut m, 30);
    assert_eq!(tmr1(&m), 1, "re-enabled low: not counted");
    m.write(addr::T1CON, 0x01);
    m.set_pin_level(rc0, Some(false));
    m.write(addr::T1CON, 0x03);
    m.set_pin_level(rc0, Some(true));
    run_to(&mut m, 40);
    assert_eq!(tmr1(&m), 1, "TMR1CS set with T1CKI low: not counted");
}

#[test]
fn timer1_t1osc_runs_at_32768_hz_and_in_sleep() {
    // §6.6: T1OSC 32.768 kHz; asynchronous mode keeps counting in SLEEP.
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x0F); // osc, async, ext, on
    let one_second = 5_000_000;
    run_to(&mut m, one_second);
    assert_eq!(tmr1(&m), 32_768);
    // Reads every 777 cycles re-base the timer: no drift.
    while m.cycle() < 2 * one_second - 1000 {
        let c = m.cycle();
        run_to(&mut m, c + 777);
        let _ = m.read(addr::TMR1L);
    }
    run_to(&mut m, 2 * one_second - 1);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, 0);
    run_to(&mut m, 2 * one_second);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, TMR1IF);
    // A TMR1 write keeps the oscillator's phase: tick n at ceil(n · 5e6 / 32768).
    m.write(addr::TMR1L, 0x00);
    m.write(addr::TMR1H, 0x00);
    let t3 = 2 * one_second + (3 * 5_000_000u64).div_ceil(32_768);
    run_to(&mut m, t3 - 1);
    assert_eq!(tmr1(&m), 2);
    run_to(&mut m, t3);
    assert_eq!(tmr1(&m), 3);
}

#[test]
fn timer1_torn_16_bit_read_across_a_carry() {
    // §6.4 / §6.5.1: the two bytes are read at different cycles; reading
    // TMR1L then TMR1H across the carry gives a torn value on silicon.
    let mut m = idle_chip();
    m.write(addr::TMR1L, 0xFF);
    m.write(addr::T1CON, 0x01);
    // TMR1 = 00FFh at the T1CON write: TMR1L read at +0 gives FFh, TMR1H
    // read one cycle later gives 01h.
    assert_eq!(m.read(addr::TMR1L), 0xFF);
    run_to(&mut m, 1);
    assert_eq!(m.read(addr::TMR1H), 0x01);
}

#[test]
fn timer2_period_is_pr2_plus_one() {
    // §7: TMR2 counts 00h..PR2, cleared on the next increment; TMR2IF at the
    // match reset (postscaler 1:1).
    let mut m = idle_chip();
    m.write(addr::PR2, 9);
    m.write(addr::T2CON, 0x04);
    run_to(&mut m, 9);
    assert_eq!(m.peek(addr::TMR2), 9);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, 0);
    run_to(&mut m, 10);
    assert_eq!(m.peek(addr::TMR2), 0);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, TMR2IF);
    m.write(addr::PIR1, 0);
    run_to(&mut m, 19);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, 0);
    run_to(&mut m, 20);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, TMR2IF);
}

#[test]
fn timer2_prescaler_and_postscaler() {
    // T2CKPS = 01 (1:4), TOUTPS = 0010 (1:3): TMR2IF every 3·4·(PR2+1) Tcy.
    let mut m = idle_chip();
    m.write(addr::PR2, 4);
    m.write(addr::T2CON, 0x04 | 0x01 | (2 << 3));
    run_to(&mut m, 3);
    assert_eq!(m.peek(addr::TMR2), 0);
    run_to(&mut m, 4);
    assert_eq!(m.peek(addr::TMR2), 1);
    run_to(&mut m, 59);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, 0);
    run_to(&mut m, 60);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, TMR2IF);
    m.write(addr::PIR1, 0);
    run_to(&mut m, 119);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, 0);
    run_to(&mut m, 120);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, TMR2IF);
}

#[test]
fn timer2_write_clears_prescaler_and_above_pr2_wraps_through_ff() {
    // §7.1: a TMR2 write clears the prescaler; a count above PR2 runs to FFh.
    let mut m = idle_chip();
    m.write(addr::PR2, 0x10);
    m.write(addr::T2CON, 0x04);
    run_to(&mut m, 5);
    m.write(addr::TMR2, 0xFD);
    run_to(&mut m, 7);
    assert_eq!(m.peek(addr::TMR2), 0xFF);
    run_to(&mut m, 8);
    assert_eq!(m.peek(addr::TMR2), 0x00);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, 0, "the FFh wrap is no match");
    run_to(&mut m, 8 + 0x11 - 1);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, 0);
    run_to(&mut m, 8 + 0x11);
    assert_eq!(m.peek(addr::PIR1) & TMR2IF, TMR2IF);
}

fn rc2() -> Pin {
    Pin::new(Port::C, 2).unwrap()
}

fn edges(m: &mut picsim_emulator::Mcu, until: u64) -> Vec<(u64, Option<bool>)> {
    let mut out = Vec::new();
    while m.cycle() < until {
        m.run_until(until);
        let mut e: Vec<PinEdge> = Vec::new();
        m.take_edges(&mut e);
        out.extend(
            e.into_iter()
                .filter(|e| e.pin == rc2())
                .map(|e| (e.cycle, e.level)),
        );
    }
    out
}

#[test]
fn pwm_edges_at_exact_cycles() {
    // §8.3: period = (PR2+1)·4·Tosc·prescale, duty = DC·Tosc·prescale; the
    // pin rises at the TMR2 match reset and the duty is latched then.
    let mut m = idle_chip();
    m.watch_pins(&[rc2()]);
    m.write(addr::PR2, 9);
    m.write(addr::CCPR1L, 2);
    m.write(addr::CCP1CON, 0x0C | 0x10); // PWM, DC1B = 01: duty 9 Tosc
    m.write(addr::TRISC, 0xFB);
    m.write(addr::T2CON, 0x04);
    let e = edges(&mut m, 45);
    // 9 Tosc = 2.25 Tcy: the falling edge lies in cycle start + 2.
    assert_eq!(
        e,
        vec![
            (0, Some(false)),
            (10, Some(true)),
            (12, Some(false)),
            (20, Some(true)),
            (22, Some(false)),
            (30, Some(true)),
            (32, Some(false)),
            (40, Some(true)),
            (42, Some(false))
        ]
    );
    assert_eq!(m.peek(addr::CCPR1H), 2, "duty latched into CCPR1H");
}

#[test]
fn pwm_duty_change_takes_effect_at_next_period_and_prescaler_16() {
    let mut m = idle_chip();
    m.watch_pins(&[rc2()]);
    m.write(addr::PR2, 9); // period 10·16 = 160 Tcy
    m.write(addr::CCPR1L, 5); // duty 20 Tosc·16 = 80 Tcy
    m.write(addr::CCP1CON, 0x0C);
    m.write(addr::TRISC, 0xFB);
    m.write(addr::T2CON, 0x06);
    let e = edges(&mut m, 300);
    assert_eq!(
        e,
        vec![(0, Some(false)), (160, Some(true)), (240, Some(false))]
    );
    m.write(addr::CCPR1L, 1); // 4·16/4 = 16 Tcy, from the period at 320
    let e = edges(&mut m, 400);
    assert_eq!(e, vec![(320, Some(true)), (336, Some(false))]);
    m.write(addr::CCPR1L, 40); // duty 160 Tosc ≥ period: stays high
    let e = edges(&mut m, 700);
    assert_eq!(e, vec![(480, Some(true))]);
}

#[test]
fn pwm_needs_trisc_output() {
    let mut m = idle_chip();
    m.write(addr::PR2, 9);
    m.write(addr::CCPR1L, 2);
    m.write(addr::CCP1CON, 0x0C);
    m.write(addr::T2CON, 0x04);
    run_to(&mut m, 11);
    assert_eq!(m.pin_driven(rc2()), None);
    m.write(addr::TRISC, 0xFB);
    assert_eq!(m.pin_driven(rc2()), Some(true));
}

#[test]
fn compare_sets_pin_and_flag_on_the_match_cycle() {
    // §8.2: mode 1000: CCP1 pin driven high, CCP1IF set when TMR1 = CCPR1.
    let mut m = idle_chip();
    m.write(addr::TRISC, 0xFB);
    m.write(addr::CCPR1L, 0x34);
    m.write(addr::CCPR1H, 0x01);
    m.write(addr::CCP1CON, 0x08);
    assert_eq!(m.pin_driven(rc2()), Some(false));
    m.write(addr::T1CON, 0x01);
    run_to(&mut m, 0x133);
    assert_eq!(m.peek(addr::PIR1) & CCP1IF, 0);
    assert_eq!(m.pin_driven(rc2()), Some(false));
    run_to(&mut m, 0x134);
    assert_eq!(m.peek(addr::PIR1) & CCP1IF, CCP1IF);
    assert_eq!(m.pin_driven(rc2()), Some(true));
}

#[test]
fn special_event_trigger_gives_timer1_period_ccpr_plus_one() {
    // §8.2.4: mode 1011 resets TMR1 (CCPR1 becomes a period register);
    // TMR1IF is not set.
    let mut m = idle_chip();
    m.write(addr::CCPR1L, 99);
    m.write(addr::CCP1CON, 0x0B);
    m.write(addr::T1CON, 0x01);
    run_to(&mut m, 99);
    assert_eq!(tmr1(&m), 99);
    assert_eq!(m.peek(addr::PIR1) & CCP1IF, CCP1IF);
    run_to(&mut m, 100);
    assert_eq!(tmr1(&m), 0);
    m.write(addr::PIR1, 0);
    run_to(&mut m, 198);
    assert_eq!(tmr1(&m), 98);
    assert_eq!(m.peek(addr::PIR1) & CCP1IF, 0);
    run_to(&mut m, 199);
    assert_eq!(m.peek(addr::PIR1) & CCP1IF, CCP1IF);
    run_to(&mut m, 200);
    assert_eq!(tmr1(&m), 0);
    assert_eq!(m.peek(addr::PIR1) & TMR1IF, 0);
}

#[test]
fn ccp2_special_event_starts_an_adc_conversion() {
    // §8.2.4 / §11: CCP2 special event sets GO when ADON = 1.
    let mut m = idle_chip();
    m.write(addr::ADCON0, 0x81); // Fosc/32, AN0, ADON
    m.write(addr::CCPR2L, 50);
    m.write(addr::CCP2CON, 0x0B);
    m.write(addr::T1CON, 0x01);
    run_to(&mut m, 50);
    assert_eq!(m.peek(addr::ADCON0) & 0x04, 0x04, "GO set by the trigger");
    run_to(&mut m, 50 + 96 - 1);
    assert_eq!(m.peek(addr::ADCON0) & 0x04, 0x04);
    run_to(&mut m, 50 + 96); // 12 TAD of 32 Tosc = 96 Tcy
    assert_eq!(m.peek(addr::ADCON0) & 0x04, 0);
    assert_eq!(m.peek(addr::PIR1) & 0x40, 0x40);
}

#[test]
fn capture_every_4th_rising_edge() {
    // §8.1: mode 0110 captures TMR1 on every 4th rising edge of RC2.
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x01);
    m.write(addr::CCP1CON, 0x06);
    for i in 1..=4u64 {
        run_to(&mut m, 100 * i);
        m.set_pin_level(rc2(), Some(true));
        run_to(&mut m, 100 * i + 50);
        m.set_pin_level(rc2(), Some(false));
        if i < 4 {
            assert_eq!(m.peek(addr::PIR1) & CCP1IF, 0);
        }
    }
    assert_eq!(m.peek(addr::PIR1) & CCP1IF, CCP1IF);
    assert_eq!(
        u16::from_le_bytes([m.peek(addr::CCPR1L), m.peek(addr::CCPR1H)]),
        400
    );
}

#[test]
fn compare_match_at_0000h_coincides_with_the_overflow() {
    // The match at TMR1 = 0000h falls on the overflow cycle: both CCP1IF and
    // TMR1IF are set in it, and the pin is set.
    let mut m = idle_chip();
    m.write(addr::TRISC, 0xFB);
    m.write(addr::CCP1CON, 0x08);
    m.write(addr::TMR1H, 0xFF);
    m.write(addr::TMR1L, 0x00);
    m.write(addr::T1CON, 0x01);
    run_to(&mut m, 255);
    assert_eq!(m.peek(addr::PIR1) & (CCP1IF | TMR1IF), 0);
    run_to(&mut m, 256);
    assert_eq!(m.peek(addr::PIR1) & (CCP1IF | TMR1IF), CCP1IF | TMR1IF);
    assert_eq!(m.pin_driven(rc2()), Some(true));
}

#[test]
fn pwm_holds_its_level_in_sleep_and_resumes() {
    // §7/§8.3: Timer2 stops in SLEEP, so the PWM output keeps its level; the
    // rest of the high time runs after the wake-up.
    use picsim_emulator::isa::Insn;
    let mut prog = vec![Insn::Nop; 120];
    prog.push(Insn::Sleep); // at cycle 120, 20 cycles into the high time
    prog.push(Insn::Goto { k: 121 });
    let mut m = chip(&prog, CFG_RC_NOWDT);
    m.write(addr::PR2, 99);
    m.write(addr::CCPR1L, 50); // 200 Tosc = 50 Tcy high
    m.write(addr::CCP1CON, 0x0C);
    m.write(addr::TRISC, 0xFB);
    m.write(addr::T2CON, 0x04);
    m.write(addr::INTCON, 0x10); // INTE: RB0 wakes
    m.set_external_inputs(true);
    run_to(&mut m, 1000);
    assert!(m.is_asleep());
    assert_eq!(m.pin_driven(rc2()), Some(true), "held high in SLEEP");
    m.set_pin_level(Pin::new(Port::B, 0).unwrap(), Some(true));
    m.watch_pins(&[rc2()]);
    let e = edges(&mut m, 1200);
    // Fosc/4 clocks stop from the SLEEP instruction's cycle (120: TMR2 = 20,
    // 30 Tcy of high time left) and resume at the wake-up (1001, RC
    // oscillator: no OST).
    assert_eq!(
        e,
        vec![
            (1031, Some(false)),
            (1081, Some(true)),
            (1131, Some(false)),
            (1181, Some(true))
        ]
    );
}

#[test]
fn ccp2_pwm_on_rc1_shares_the_timer2_period() {
    // §8.3: both PWMs use Timer2; CCP2's output is RC1, duty CCPR2L:CCP2CON<5:4>.
    let rc1 = Pin::new(Port::C, 1).unwrap();
    let mut m = idle_chip();
    m.watch_pins(&[rc1]);
    m.write(addr::PR2, 19); // 20 Tcy
    m.write(addr::CCPR2L, 2);
    m.write(addr::CCP2CON, 0x0C | 0x20); // DC2B = 10: duty 10 Tosc = 2.5 Tcy
    m.write(addr::TRISC, 0xFD);
    m.write(addr::T2CON, 0x04);
    let mut out = Vec::new();
    while m.cycle() < 65 {
        m.run_until(65);
        let mut e: Vec<PinEdge> = Vec::new();
        m.take_edges(&mut e);
        out.extend(
            e.into_iter()
                .filter(|e| e.pin == rc1)
                .map(|e| (e.cycle, e.level)),
        );
    }
    assert_eq!(
        out,
        vec![
            (0, Some(false)),
            (20, Some(true)),
            (22, Some(false)),
            (40, Some(true)),
            (42, Some(false)),
            (60, Some(true)),
            (62, Some(false))
        ]
    );
}
