//! WDT, SLEEP, wake-up and resets against DS39582 §14.
use crate::util::*;
use picsim_emulator::isa::{Dest, Insn};
use picsim_emulator::mcu::status;
use picsim_emulator::pins::{Pin, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::{StopReason, Warning};

/// 18 ms at 5 MHz instruction clock (DS39582 param. 31, typical).
const WDT: u64 = 90_000;

#[test]
fn wdt_reset_after_18ms_with_postscaler_1_to_1() {
    let mut m = chip(&[], CFG_HS_WDT);
    m.write(addr::OPTION_REG, 0x08); // PSA = 1 (WDT), PS = 000: 1:1
    run_to(&mut m, WDT - 1);
    assert!(m.warnings().is_empty());
    assert_eq!(m.status() & status::TO, status::TO);
    m.run_until(WDT + 1);
    assert_eq!(
        m.warnings(),
        &[Warning::WatchdogTimeout {
            cycle: WDT,
            asleep: false
        }]
    );
    // WDT reset: TO = 0, PD = 1, PC = 0, OPTION back to FFh (Table 14-6).
    assert_eq!(m.status() & (status::TO | status::PD), status::PD);
    assert_eq!(m.peek(addr::OPTION_REG), 0xFF);
    assert_eq!(m.pc(), 1, "one instruction ran from the reset vector");
}

#[test]
fn wdt_postscaler_shared_with_timer0() {
    // §5.3/§14.13: PSA = 1, PS = 011 gives the WDT 1:8; Timer0 then runs 1:1.
    let mut m = chip(&[], CFG_HS_WDT);
    m.write(addr::OPTION_REG, 0x0B & !0x20); // T0CS = 0, PSA = 1, 1:8
    run_to(&mut m, 300);
    assert_eq!(m.peek(addr::TMR0), 300u64 as u8, "TMR0 at 1:1");
    run_to(&mut m, 8 * WDT - 1);
    assert!(m.warnings().is_empty());
    m.run_until(8 * WDT + 1);
    assert_eq!(m.warnings().len(), 1);
    // Prescaler given to Timer0: WDT 1:1.
    let mut m = chip(&[], CFG_HS_WDT);
    m.write(addr::OPTION_REG, 0x03);
    m.run_until(WDT + 1);
    assert_eq!(
        m.warnings(),
        &[Warning::WatchdogTimeout {
            cycle: WDT,
            asleep: false
        }]
    );
}

#[test]
fn clrwdt_keeps_the_watchdog_off() {
    let mut m = chip(&[Insn::Clrwdt, Insn::Goto { k: 0 }], CFG_HS_WDT);
    m.write(addr::OPTION_REG, 0x08);
    m.run_until(10 * WDT);
    assert!(m.warnings().is_empty());
    assert_eq!(m.status() & status::TO, status::TO);
}

fn sleeper(config: u16) -> picsim_emulator::Mcu {
    chip(
        &[
            Insn::Sleep,
            Insn::Movlw { k: 0x55 },
            Insn::Movwf { f: 0x20 },
            Insn::Goto { k: 3 },
        ],
        config,
    )
}

#[test]
fn wdt_wakes_from_sleep_after_the_oscillator_start_up_timer() {
    // §14.14.1: WDT time-out in SLEEP wakes the chip (TO = 0, PD = 0) and it
    // continues after SLEEP; in HS mode the OST (1024 Tosc = 256 Tcy) runs first.
    let mut m = sleeper(CFG_HS_WDT);
    m.write(addr::OPTION_REG, 0x08);
    run_to(&mut m, 1);
    assert!(m.is_asleep());
    assert_eq!(m.status() & (status::TO | status::PD), status::TO);
    run_to(&mut m, WDT + 255);
    assert!(m.is_asleep(), "OST still running");
    assert_eq!(
        m.warnings(),
        &[Warning::WatchdogTimeout {
            cycle: WDT,
            asleep: true
        }]
    );
    assert_eq!(m.status() & (status::TO | status::PD), 0);
    m.run_until(WDT + 257);
    assert!(!m.is_asleep());
    assert_eq!(m.w(), 0x55, "movlw after SLEEP ran at WDT + 256");
    assert_eq!(m.pc(), 2);
}

#[test]
fn rc_oscillator_has_no_start_up_timer() {
    let mut m = sleeper(0x3FFF); // RC, WDT on
    m.write(addr::OPTION_REG, 0x08);
    m.run_until(WDT + 1);
    assert!(!m.is_asleep());
    assert_eq!(m.w(), 0x55);
}

#[test]
fn sleep_with_no_wake_source_stops_the_run() {
    let mut m = sleeper(CFG_HS_NOWDT);
    assert_eq!(m.run_until(1_000_000), StopReason::SleepForever);
    assert!(m.is_asleep());
}

#[test]
fn int_wakes_sleep_with_gie_clear_and_continues() {
    // §14.14.2: an enabled interrupt wakes the chip; GIE = 0: continue after
    // SLEEP without vectoring.
    let mut m = sleeper(CFG_RC_NOWDT);
    m.write(addr::INTCON, 0x10); // INTE
    m.set_external_inputs(true);
    let rb0 = Pin::new(Port::B, 0).unwrap();
    m.set_pin_level(rb0, Some(false));
    run_to(&mut m, 100);
    assert!(m.is_asleep());
    m.set_pin_level(rb0, Some(true)); // rising edge (INTEDG = 1)
    m.run_until(110);
    assert!(!m.is_asleep());
    assert_eq!(m.peek(0x20), 0x55);
    assert_eq!(m.pc(), 3);
}

#[test]
fn int_wakes_sleep_with_gie_set_runs_next_then_vectors() {
    let mut m = sleeper(CFG_RC_NOWDT);
    m.write(addr::INTCON, 0x90); // GIE | INTE
    m.set_external_inputs(true);
    let rb0 = Pin::new(Port::B, 0).unwrap();
    run_to(&mut m, 100);
    m.set_pin_level(rb0, Some(true));
    m.run_until(104);
    // movlw after SLEEP ran (W = 55h), then the vector: PC at 0x0004+.
    assert_eq!(m.w(), 0x55);
    assert_eq!(m.peek(0x20), 0x00, "movwf not executed before the ISR");
    assert!(m.pc() >= 4 && m.pc() < 8, "pc = {:#x}", m.pc());
    assert_eq!(m.peek(addr::INTCON) & 0x80, 0, "GIE cleared on entry");
}

#[test]
fn mclr_reset_kinds_set_to_pd_per_table_14_6() {
    let mut m = sleeper(CFG_HS_NOWDT);
    m.set_external_inputs(true);
    m.write(addr::INTCON, 0x10); // INTE: a possible wake source, keeps it asleep
    run_to(&mut m, 10);
    m.mclr_reset(); // during SLEEP: TO = 1, PD = 0
    assert_eq!(m.status() & (status::TO | status::PD), status::TO);
    assert_eq!(m.pc(), 0);
    assert!(!m.is_asleep());
    m.write(0x20, 0x99);
    m.write(addr::T1CON, 0x01);
    let c = m.cycle();
    m.run_until(c + 1);
    m.mclr_reset(); // awake: TO, PD unchanged; GPR and T1CON kept
    assert_eq!(m.peek(0x20), 0x99);
    assert_eq!(m.peek(addr::T1CON), 0x01);
    assert_eq!(m.peek(addr::PCLATH), 0);
}

#[test]
fn timer0_keeps_its_count_over_mclr() {
    // Table 2-1: TMR0 is 'u' on MCLR.
    let mut m = idle_chip();
    m.write(addr::OPTION_REG, 0xC8); // T0CS = 0, PSA = 1
    run_to(&mut m, 77);
    m.mclr_reset();
    assert_eq!(m.peek(addr::TMR0), 77);
    let _ = Dest::W;
}

#[test]
fn sleep_forever_unless_an_enabled_source_can_fire() {
    // §14.14.1: only enabled sources wake the chip. Board inputs with INTE and
    // RBIE clear, or Timer1 running asynchronously with TMR1IE clear, cannot.
    let mut m = sleeper(CFG_HS_NOWDT);
    m.set_external_inputs(true);
    assert_eq!(m.run_until(1_000_000), StopReason::SleepForever);
    let mut m = sleeper(CFG_HS_NOWDT);
    m.set_external_inputs(true);
    m.write(addr::INTCON, 0x10); // INTE: RB0 may still wake it
    assert_eq!(m.run_until(1_000_000), StopReason::CycleLimit);
    let mut m = sleeper(CFG_HS_NOWDT);
    m.write(addr::T1CON, 0x0F);
    assert_eq!(m.run_until(100_000_000), StopReason::SleepForever);
    let mut m = sleeper(CFG_HS_NOWDT);
    m.write(addr::T1CON, 0x0F);
    m.write(addr::PIE1, 0x01);
    m.write(addr::INTCON, 0x40);
    m.run_until(100_000_000);
    assert!(!m.is_asleep(), "TMR1IF (async oscillator) woke it");
}

/// Records every step an observer is shown.
#[derive(Debug, Default)]
struct Steps(Vec<picsim_emulator::mcu::Step>);

impl picsim_emulator::mcu::Observer for Steps {
    fn step(&mut self, _: &picsim_emulator::Mcu, s: picsim_emulator::mcu::Step) {
        self.0.push(s);
    }
}

#[test]
fn an_observed_sleep_lasts_as_long_as_an_unobserved_one() {
    // The WDT time-out wakes the chip at WDT, the OST holds it 256 more
    // cycles; an observer (a trace, a debugger) sees one `Sleep` step per
    // cycle in between and nothing else, and the chip ends in the state of
    // the unobserved run.
    use picsim_emulator::mcu::Step;
    let mut plain = sleeper(CFG_HS_WDT);
    plain.write(addr::OPTION_REG, 0x08);
    plain.run_until(WDT + 260);
    let mut seen = sleeper(CFG_HS_WDT);
    seen.write(addr::OPTION_REG, 0x08);
    let mut steps = Steps::default();
    seen.run_until_with(WDT + 260, &mut steps);
    let s = &steps.0;
    assert_eq!(
        s[0],
        Step::Insn {
            cycle: 0,
            pc: 0,
            op: 0x0063
        }
    );
    let asleep = s[1..]
        .iter()
        .take_while(|x| matches!(x, Step::Sleep { .. }))
        .count();
    assert_eq!(asleep as u64, WDT + 255, "cycles 1..WDT+256 asleep");
    assert_eq!(s[1], Step::Sleep { cycle: 1, pc: 1 });
    assert_eq!(
        s[asleep],
        Step::Sleep {
            cycle: WDT + 255,
            pc: 1
        }
    );
    assert_eq!(
        s[asleep + 1],
        Step::Insn {
            cycle: WDT + 256,
            pc: 1,
            op: 0x3055
        },
        "movlw 0x55 runs right after the start-up timer"
    );
    assert_eq!(seen.cycle(), plain.cycle());
    assert_eq!(seen.pc(), plain.pc());
    assert_eq!(seen.w(), plain.w());
    assert_eq!(seen.status(), plain.status());
    assert_eq!(seen.status() & (status::TO | status::PD), 0);
    assert_eq!(seen.warnings(), plain.warnings());
}

/// Ten NOPs, then SLEEP at cycle 10, `movlw 0x55`, `movwf 0x20`, a loop.
fn late_sleeper(config: u16) -> picsim_emulator::Mcu {
    let mut p = vec![Insn::Nop; 10];
    p.extend([
        Insn::Sleep,
        Insn::Movlw { k: 0x55 },
        Insn::Movwf { f: 0x20 },
        Insn::Goto { k: 13 },
    ]);
    chip(&p, config)
}

#[test]
fn sleep_with_an_interrupt_pending_completes_as_a_nop() {
    // §14.14.2: flag and enable set before SLEEP (GIE = 0): SLEEP is a NOP.
    // The WDT is not cleared (its time-out stays at WDT, not 10 + WDT), TO
    // and PD keep their reset value 1, the next instruction runs at cycle 11.
    let mut m = late_sleeper(CFG_HS_WDT);
    m.write(addr::OPTION_REG, 0x08);
    m.write(addr::INTCON, 0x12); // INTE | INTF
    run_to(&mut m, 12);
    assert!(!m.is_asleep());
    assert_eq!(m.w(), 0x55, "movlw ran at cycle 11");
    assert_eq!(m.pc(), 12);
    assert_eq!(
        m.status() & (status::TO | status::PD),
        status::TO | status::PD
    );
    m.run_until(WDT + 1);
    assert_eq!(
        m.warnings(),
        &[Warning::WatchdogTimeout {
            cycle: WDT,
            asleep: false
        }]
    );
    // The peripheral sources need PEIE too: TMR1IF with TMR1IE but PEIE
    // clear is no interrupt condition, and SLEEP sleeps.
    let mut m = late_sleeper(CFG_HS_WDT);
    m.write(addr::OPTION_REG, 0x08);
    m.write(addr::PIR1, 0x01);
    m.write(addr::PIE1, 0x01); // TMR1IE
    run_to(&mut m, 12);
    assert!(m.is_asleep());
    assert_eq!(m.status() & (status::TO | status::PD), status::TO);
    // ... and with PEIE set it is a NOP again.
    let mut m = late_sleeper(CFG_HS_WDT);
    m.write(addr::PIR1, 0x01);
    m.write(addr::PIE1, 0x01);
    m.write(addr::INTCON, 0x40);
    run_to(&mut m, 12);
    assert!(!m.is_asleep());
    assert_eq!(m.w(), 0x55);
}

#[test]
fn sleep_then_a_flag_sleeps_and_wakes() {
    // The enable set by the instruction before SLEEP, the flag set while
    // asleep: SLEEP executes fully (PD = 0) and the flag wakes the chip.
    let mut m = late_sleeper(CFG_RC_NOWDT);
    m.write(addr::INTCON, 0x10); // INTE, no flag yet
    m.set_external_inputs(true);
    run_to(&mut m, 20);
    assert!(m.is_asleep());
    assert_eq!(m.status() & (status::TO | status::PD), status::TO);
    m.set_pin_level(Pin::new(Port::B, 0).unwrap(), Some(true));
    m.run_until(30);
    assert!(!m.is_asleep());
    assert_eq!(m.peek(0x20), 0x55);
}
