//! Every PIC16F877A interrupt source with the datasheet latency
//! (DS39582 §14.11, Figure 14-14): a flag visible at cycle t lets the
//! instruction at t finish (1 cycle here), then two dummy cycles; the
//! acknowledge (`Step::Interrupt`) starts at t + 1 and the first ISR
//! instruction (0x0004) at t + 3.
use crate::util::*;
use picsim_emulator::isa::Insn;
use picsim_emulator::pins::{Pin, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::{Mcu, Observer, Step};

#[derive(Default)]
struct Acks {
    acks: Vec<u64>,
    first_isr: Option<u64>,
}

impl Observer for Acks {
    fn step(&mut self, _: &Mcu, s: Step) {
        match s {
            Step::Interrupt { cycle, .. } => self.acks.push(cycle),
            Step::Insn { cycle, pc: 4, .. }
                if self.first_isr.is_none() && !self.acks.is_empty() =>
            {
                self.first_isr = Some(cycle)
            }
            _ => {}
        }
    }
}

/// Run `m` (erased flash: 1-cycle instructions) and check that the first
/// interrupt is acknowledged at `t + 1` with the ISR at `t + 3`.
fn expect_latency(mut m: Mcu, t: u64, flag_reg: u16, flag: u8) {
    let mut o = Acks::default();
    m.run_until_with(t + 10, &mut o);
    assert_eq!(o.acks.first().copied(), Some(t + 1), "acknowledge cycle");
    assert_eq!(o.first_isr, Some(t + 3), "first ISR instruction");
    assert_eq!(m.peek(flag_reg) & flag, flag, "flag still set in the ISR");
    assert_eq!(m.peek(addr::INTCON) & 0x80, 0, "GIE cleared on entry");
}

fn base(pie1: u8, pie2: u8) -> Mcu {
    let mut m = idle_chip();
    m.write(addr::PIE1, pie1);
    m.write(addr::PIE2, pie2);
    m.write(addr::INTCON, 0xC0);
    m
}

#[test]
fn t0if() {
    let mut m = idle_chip();
    m.write(addr::OPTION_REG, 0x88); // internal clock, PSA = 1 (1:1)
    m.write(addr::INTCON, 0xA0);
    expect_latency(m, 256, addr::INTCON, 0x04);
}

#[test]
fn intf_rising_edge() {
    let mut m = idle_chip();
    m.write(addr::INTCON, 0x90);
    run_to(&mut m, 100);
    m.set_pin_level(Pin::new(Port::B, 0).unwrap(), Some(true));
    expect_latency(m, 100, addr::INTCON, 0x02);
}

#[test]
fn rbif_change_on_rb4() {
    let mut m = idle_chip();
    m.write(addr::INTCON, 0x88);
    run_to(&mut m, 100);
    m.set_pin_level(Pin::new(Port::B, 4).unwrap(), Some(true));
    expect_latency(m, 100, addr::INTCON, 0x01);
}

#[test]
fn tmr1if() {
    let mut m = base(0x01, 0);
    m.write(addr::TMR1H, 0xFF);
    m.write(addr::TMR1L, 0x00);
    m.write(addr::T1CON, 0x01);
    expect_latency(m, 256, addr::PIR1, 0x01);
}

#[test]
fn tmr2if() {
    let mut m = base(0x02, 0);
    m.write(addr::PR2, 9);
    m.write(addr::T2CON, 0x04);
    expect_latency(m, 10, addr::PIR1, 0x02);
}

#[test]
fn ccp1if_compare() {
    let mut m = base(0x04, 0);
    m.write(addr::CCPR1L, 50);
    m.write(addr::CCP1CON, 0x0A);
    m.write(addr::T1CON, 0x01);
    expect_latency(m, 50, addr::PIR1, 0x04);
}

#[test]
fn ccp2if_compare() {
    let mut m = base(0, 0x01);
    m.write(addr::CCPR2L, 60);
    m.write(addr::CCP2CON, 0x0A);
    m.write(addr::T1CON, 0x01);
    expect_latency(m, 60, addr::PIR2, 0x01);
}

#[test]
fn adif_fosc32() {
    let mut m = base(0x40, 0);
    m.write(addr::ADCON0, 0x81);
    m.write(addr::ADCON0, 0x85);
    expect_latency(m, 96, addr::PIR1, 0x40);
}

#[test]
fn txif_after_tsr_load() {
    let mut m = idle_chip();
    m.write(addr::SPBRG, 129);
    m.write(addr::TXSTA, 0x24);
    m.write(addr::RCSTA, 0x80);
    m.write(addr::TXREG, 0x41); // TXIF = 0 until the TSR load at cycle 1
    m.write(addr::PIE1, 0x10);
    m.write(addr::INTCON, 0xC0);
    expect_latency(m, 1, addr::PIR1, 0x10);
}

#[test]
fn rcif() {
    let mut m = base(0x20, 0);
    m.write(addr::SPBRG, 129);
    m.write(addr::TXSTA, 0x04);
    m.write(addr::RCSTA, 0x90);
    // The line driver raises the floating RC7 at 0 and starts at 1; the
    // stop bit's third sample is (16·9 + 9) ticks of 130 Tosc later, the
    // flag at the next cycle boundary: 1 + 4972 + 1.
    m.usart_inject(0x31);
    expect_latency(m, 1 + (16 * 9 + 9) * 130 / 4 + 1, addr::PIR1, 0x20);
}

#[test]
fn eeif() {
    let mut m = base(0, 0x10);
    m.write(addr::EECON1, 0x04);
    m.write(addr::EECON2, 0x55);
    m.write(addr::EECON2, 0xAA);
    m.write(addr::EECON1, 0x06);
    expect_latency(m, 20_000, addr::PIR2, 0x10);
}

#[test]
fn software_set_flags_of_unmodelled_sources_interrupt() {
    // PSPIF, SSPIF (PIR1), BCLIF, CMIF (PIR2): set by software at cycle 0,
    // visible at 1.
    for (reg, en, bit) in [
        (addr::PIR1, addr::PIE1, 0x80u8),
        (addr::PIR1, addr::PIE1, 0x08),
        (addr::PIR2, addr::PIE2, 0x08),
        (addr::PIR2, addr::PIE2, 0x40),
    ] {
        let mut m = idle_chip();
        m.write(en, bit);
        m.write(addr::INTCON, 0xC0);
        m.write(reg, bit);
        expect_latency(m, 1, reg, bit);
    }
}

/// A flag the hardware raises while its enable bit is clear (ADIF with
/// ADIE clear, T0IF with T0IE clear) requests nothing (`raise_flag` then
/// leaves the line alone); enabling it later by software at cycle c
/// requests the interrupt from c + 1, as a software-set flag would.
#[test]
fn a_flag_raised_while_disabled_interrupts_once_enabled() {
    // ADIF at 96 (Fosc/32 from GO at 0), GIE and PEIE set, ADIE clear.
    let mut m = base(0, 0);
    m.write(addr::ADCON0, 0x81);
    m.write(addr::ADCON0, 0x85);
    let mut o = Acks::default();
    m.run_until_with(200, &mut o);
    assert!(o.acks.is_empty(), "ADIE clear: no interrupt");
    assert_eq!(m.peek(addr::PIR1) & 0x40, 0x40, "ADIF set at 96");
    m.write(addr::PIE1, 0x40);
    expect_latency(m, 201, addr::PIR1, 0x40);
    // T0IF at 256 (1:1), GIE set, T0IE clear.
    let mut m = idle_chip();
    m.write(addr::OPTION_REG, 0x88);
    m.write(addr::INTCON, 0x80);
    let mut o = Acks::default();
    m.run_until_with(300, &mut o);
    assert!(o.acks.is_empty(), "T0IE clear: no interrupt");
    assert_eq!(m.peek(addr::INTCON) & 0x04, 0x04, "T0IF set at 256");
    m.write(addr::INTCON, 0xA4);
    expect_latency(m, 301, addr::INTCON, 0x04);
}

#[test]
fn peie_gates_peripheral_sources() {
    let mut m = idle_chip();
    m.write(addr::PIE1, 0x02);
    m.write(addr::INTCON, 0x80); // GIE without PEIE
    m.write(addr::PR2, 9);
    m.write(addr::T2CON, 0x04);
    let mut o = Acks::default();
    m.run_until_with(1000, &mut o);
    assert!(o.acks.is_empty());
}

#[test]
fn timer1_async_oscillator_wakes_sleep() {
    // §6.7: Timer1 in asynchronous oscillator mode runs in SLEEP; TMR1IF
    // with TMR1IE wakes the chip (GIE = 0: continue after SLEEP).
    let mut m = chip(
        &[Insn::Sleep, Insn::Movlw { k: 7 }, Insn::Goto { k: 2 }],
        CFG_RC_NOWDT,
    );
    m.write(addr::PIE1, 0x01);
    m.write(addr::INTCON, 0x40);
    m.write(addr::TMR1H, 0xFF);
    m.write(addr::T1CON, 0x0F);
    // 256 ticks of 32.768 kHz = 39 063 Tcy at 5 MHz (rounded up).
    let t = (256u64 * 5_000_000).div_ceil(32_768);
    run_to(&mut m, t);
    assert!(!m.is_asleep() || m.cycle() < t + 2);
    m.run_until(t + 3);
    assert!(!m.is_asleep());
    assert_eq!(m.w(), 7);
    let mut m2 = chip(
        &[Insn::Sleep, Insn::Movlw { k: 7 }, Insn::Goto { k: 2 }],
        CFG_RC_NOWDT,
    );
    m2.write(addr::PIE1, 0x01);
    m2.write(addr::INTCON, 0x40);
    m2.write(addr::TMR1H, 0xFF);
    m2.write(addr::T1CON, 0x01); // internal clock stops in SLEEP
    assert_eq!(
        m2.run_until(200_000),
        picsim_emulator::StopReason::SleepForever
    );
}

#[test]
fn latency_is_3_whichever_cycle_of_a_goto_the_flag_comes_in() {
    // §14.11: "the latency is the same for one or two-cycle instructions".
    // `goto 0` at 0 starts at even cycles. Flag in the GOTO's first cycle
    // (10): the GOTO's second cycle is the first dummy cycle, a 1-cycle
    // acknowledge at 12, the ISR at 13. Flag in its second cycle (11): the
    // GOTO completes, a 2-cycle acknowledge at 12, the ISR at 14.
    for (pr2, t, isr) in [(9u8, 10u64, 13u64), (10, 11, 14)] {
        let mut m = chip(&[Insn::Goto { k: 0 }], CFG_HS_NOWDT);
        m.write(addr::PIE1, 0x02);
        m.write(addr::INTCON, 0xC0);
        m.write(addr::PR2, pr2);
        m.write(addr::T2CON, 0x04);
        let mut o = Acks::default();
        m.run_until_with(40, &mut o);
        assert_eq!(o.acks.first().copied(), Some(12), "flag at {t}");
        assert_eq!(o.first_isr, Some(isr), "flag at {t}");
        assert_eq!(isr - t, 3, "latency");
        let top = (m.stack_pointer() + 7) % 8;
        assert_eq!(
            m.stack_slots()[top as usize],
            0,
            "the GOTO's target is pushed"
        );
    }
}

#[test]
fn capture_falling_edges_and_every_16th_rising() {
    // §8.1: mode 0100 every falling edge; mode 0111 every 16th rising edge.
    let rc2 = Pin::new(Port::C, 2).unwrap();
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x01);
    m.write(addr::CCP1CON, 0x04);
    m.set_pin_level(rc2, Some(true));
    run_to(&mut m, 30);
    assert_eq!(m.peek(addr::PIR1) & 0x04, 0, "rising edge ignored");
    m.set_pin_level(rc2, Some(false));
    assert_eq!(m.peek(addr::PIR1) & 0x04, 0x04);
    assert_eq!(m.peek(addr::CCPR1L), 30);
    let mut m = idle_chip();
    m.write(addr::T1CON, 0x01);
    m.write(addr::CCP1CON, 0x07);
    for i in 1..=16u64 {
        run_to(&mut m, 10 * i);
        m.set_pin_level(rc2, Some(true));
        assert_eq!(m.peek(addr::PIR1) & 0x04 != 0, i == 16, "edge {i}");
        run_to(&mut m, 10 * i + 5);
        m.set_pin_level(rc2, Some(false));
    }
    assert_eq!(m.peek(addr::CCPR1L), 160);
}

#[test]
fn t0cki_rising_edges_through_the_prescaler() {
    // §5.2: T0CS = 1, T0SE = 0: RA4 rising edges; PSA = 0, 1:2.
    let ra4 = Pin::new(Port::A, 4).unwrap();
    let mut m = idle_chip();
    m.write(addr::OPTION_REG, 0xE0); // T0CS = 1, T0SE = 0, PSA = 0, 1:2
    for i in 0..6u64 {
        run_to(&mut m, 10 * i + 1);
        m.set_pin_level(ra4, Some(true));
        run_to(&mut m, 10 * i + 6);
        m.set_pin_level(ra4, Some(false));
    }
    assert_eq!(m.peek(addr::TMR0), 3);
}

/// Run `program` (1-cycle instructions from 0, then erased flash) and
/// return the cycle of the first acknowledge and of the first ISR
/// instruction.
fn first_interrupt(mut m: Mcu) -> (u64, u64) {
    let mut o = Acks::default();
    m.run_until_with(20, &mut o);
    (o.acks[0], o.first_isr.expect("the ISR ran"))
}

#[test]
fn flags_from_the_chips_own_pin_writes_come_a_cycle_after_the_write() {
    // Fig. 14-11: a port write changes the pin at Q4; INTF is sampled at the
    // next Q1. So one instruction runs after the writing one and the vector
    // comes exactly when a software `bsf INTCON,INTF` in its place gives it:
    // write at cycle 2, acknowledge at 4, ISR at 6.
    let nop = Insn::Nop;
    let sw = chip(&[nop, nop, Insn::Bsf { f: 0x0B, b: 1 }], CFG_HS_NOWDT);
    let mut sw = sw;
    sw.write(addr::INTCON, 0x90);
    assert_eq!(first_interrupt(sw), (4, 6), "software INTF");
    // INT from RB0 as an output (INTEDG = 1: rising).
    let mut m = chip(&[nop, nop, Insn::Bsf { f: 0x06, b: 0 }], CFG_HS_NOWDT);
    m.write(addr::TRISB, 0xFE);
    m.write(addr::INTCON, 0x90);
    assert_eq!(first_interrupt(m), (4, 6), "INT from an RB0 write");
    // CCP1 capture (every rising edge) from RC2 as an output (§8.1.2: a
    // write to the port can cause a capture).
    let mut m = chip(&[nop, nop, Insn::Bsf { f: 0x07, b: 2 }], CFG_HS_NOWDT);
    m.write(addr::TRISC, 0xFB);
    m.write(addr::T1CON, 0x01);
    m.write(addr::CCP1CON, 0x05);
    m.write(addr::PIE1, 0x04);
    m.write(addr::INTCON, 0xC0);
    assert_eq!(first_interrupt(m), (4, 6), "capture from an RC2 write");
    // RB change from a pull-up change: RB7:RB4 inputs held high by the weak
    // pull-ups and latched by a PORTB read; `bsf OPTION_REG,RBPU` at cycle 1
    // lets them float (read 0): RBIF seen at 2, acknowledge at 3.
    let mut m = chip(
        &[Insn::Bsf { f: 0x03, b: 5 }, Insn::Bsf { f: 0x01, b: 7 }],
        CFG_HS_NOWDT,
    );
    m.write(addr::OPTION_REG, 0x7F);
    assert_eq!(m.read(addr::PORTB) & 0xF0, 0xF0);
    m.write(addr::INTCON, 0x88);
    assert_eq!(first_interrupt(m), (3, 5), "RBIF from a pull-up change");
    // A TRIS change: RB4 an output driving its latch 0, made an input again
    // with the pull-ups on: it reads 1 against the latched 0.
    let mut m = chip(
        &[Insn::Bsf { f: 0x03, b: 5 }, Insn::Bsf { f: 0x06, b: 4 }],
        CFG_HS_NOWDT,
    );
    m.write(addr::OPTION_REG, 0x7F);
    m.write(addr::TRISB, 0xEF);
    assert_eq!(m.read(addr::PORTB) & 0x10, 0x00);
    m.write(addr::INTCON, 0x88);
    assert_eq!(first_interrupt(m), (3, 5), "RBIF from a TRIS change");
}

#[test]
fn flags_from_board_edges_are_seen_at_the_edge() {
    // An edge the board applies at cycle t (between instructions, before
    // Q1 of t) is sampled at t: acknowledge at t + 1, ISR at t + 3.
    let mut m = idle_chip();
    m.write(addr::INTCON, 0x90);
    run_to(&mut m, 7);
    m.set_pin_level(Pin::new(Port::B, 0).unwrap(), Some(true));
    assert_eq!(first_interrupt(m), (8, 10));
}
