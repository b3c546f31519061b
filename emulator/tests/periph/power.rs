//! Power-up timer, oscillator start-up timer, brown-out reset and PCON
//! (DS39582 §14.4-14.6, Tables 14-5/14-6) through the chip: every delay to
//! the cycle.
use crate::util::*;
use picsim_emulator::image::Image;
use picsim_emulator::isa::{encode, Insn};
use picsim_emulator::sfr::addr;
use picsim_emulator::{Mcu, McuOptions, Observer, ResetKind, Step};

/// HS, WDT off, PWRT off, BOR on.
const CFG_HS_NOPWRT: u16 = 0x3F7A;
/// RC, WDT off, PWRT on, BOR on.
const CFG_RC_PWRT: u16 = 0x3FF3;
/// HS, WDT off, PWRT on, BOR off.
const CFG_HS_NOBOR: u16 = 0x3F32;

/// PWRT (72 ms) at 20 MHz in Tcy.
const PWRT: u64 = 360_000;
/// OST (1024 Tosc) in Tcy.
const OST: u64 = 256;
/// TBOR (100 µs) at 20 MHz.
const TBOR: u64 = 500;

/// The program: `bsf STATUS,RP0; movlw 3; movwf PCON; bcf STATUS,RP0;
/// loop: incf 0x20,F; goto loop`.
fn program(config: u16, timers: bool) -> Mcu {
    let prog = [
        Insn::Bsf { f: 0x03, b: 5 },
        Insn::Movlw { k: 3 },
        Insn::Movwf { f: 0x0E },
        Insn::Bcf { f: 0x03, b: 5 },
        Insn::Incf {
            f: 0x20,
            d: picsim_emulator::isa::Dest::F,
        },
        Insn::Goto { k: 4 },
    ];
    let mut img = Image::default();
    for (i, &insn) in prog.iter().enumerate() {
        img.program[i] = Some(encode(insn));
    }
    img.config = Some(config);
    Mcu::new(
        &img,
        McuOptions {
            power_up_timers: timers,
            ..McuOptions::default()
        },
    )
}

/// Cycles at which the instruction at address 0 starts.
#[derive(Default)]
struct Starts(Vec<u64>);

impl Observer for Starts {
    fn step(&mut self, _: &Mcu, s: Step) {
        if let Step::Insn { cycle, pc: 0, .. } = s {
            self.0.push(cycle);
        }
    }
}

fn first_insn(m: &mut Mcu, limit: u64) -> Vec<u64> {
    let mut o = Starts::default();
    m.run_until_with(limit, &mut o);
    o.0
}

#[test]
fn power_on_waits_for_pwrt_then_ost() {
    let cases = [
        (CFG_HS_NOWDT, PWRT + OST),
        (CFG_HS_NOPWRT, OST),
        (CFG_RC_PWRT, PWRT),
        (CFG_RC_NOWDT, 0),
    ];
    for (cfg, want) in cases {
        let mut m = program(cfg, true);
        assert_eq!(m.in_reset(), want > 0, "{cfg:04X}");
        assert_eq!(first_insn(&mut m, want + 10), vec![want], "{cfg:04X}");
        assert!(!m.in_reset());
        assert_eq!(m.peek(addr::PCON), 0x03, "the program set PCON");
    }
    // Without the option, cycle 0 is the first instruction (all earlier runs).
    let mut m = program(CFG_HS_NOWDT, false);
    assert_eq!(first_insn(&mut m, 10), vec![0]);
}

#[test]
fn pcon_records_power_on_and_brown_out_not_mclr() {
    let mut m = program(CFG_HS_NOWDT, false);
    assert_eq!(m.peek(addr::PCON), 0x00, "POR = 0 at power-on");
    m.run_until(100);
    assert_eq!(m.peek(addr::PCON), 0x03);
    m.reset(ResetKind::Mclr);
    assert_eq!(m.peek(addr::PCON), 0x03, "MCLR leaves PCON");
    m.reset(ResetKind::Watchdog);
    assert_eq!(m.peek(addr::PCON), 0x03, "WDT leaves PCON");
    m.reset(ResetKind::BrownOut);
    assert_eq!(m.peek(addr::PCON), 0x02, "BOR = 0, POR kept");
    assert_eq!(m.status() & 0x18, 0x18, "TO = PD = 1");
}

#[test]
fn a_dip_longer_than_tbor_resets_and_holds_until_vdd_and_pwrt() {
    let mut m = program(CFG_HS_NOWDT, false);
    run_to_at_least(&mut m, 1000);
    let dip = m.cycle();
    m.set_supply_voltage(3.5);
    m.run_until(dip + TBOR - 1);
    assert!(!m.in_reset(), "still running one cycle before TBOR");
    m.run_until(dip + TBOR);
    assert!(m.in_reset(), "brown-out at TBOR");
    assert_eq!(m.peek(addr::PCON), 0x02);
    assert_ne!(m.peek(0x20), 0, "RAM is kept");
    assert_eq!(m.pc(), 0);
    m.set_external_inputs(true);
    m.run_until(5000);
    assert!(m.in_reset(), "held while VDD < VBOR");
    assert_eq!(m.cycle(), 5000);
    m.set_supply_voltage(4.9);
    let starts = first_insn(&mut m, 5000 + PWRT + OST + 5);
    assert_eq!(starts, vec![5000 + PWRT + OST], "PWRT + OST after VDD rose");
    assert_eq!(m.peek(addr::PCON), 0x03, "the program set BOR again");
}

/// Run to the first instruction boundary at or after `c`.
fn run_to_at_least(m: &mut Mcu, c: u64) {
    m.run_until(c);
}

#[test]
fn tbor_is_exact_to_the_cycle() {
    for (len, resets) in [(TBOR - 1, false), (TBOR, true)] {
        let mut m = idle_chip();
        run_to(&mut m, 100);
        m.set_supply_voltage(3.9);
        run_to(&mut m, 100 + len);
        m.set_supply_voltage(5.0);
        assert_eq!(m.in_reset(), resets, "dip of {len} cycles");
    }
}

#[test]
fn a_dip_during_the_power_up_timer_starts_it_over() {
    let mut m = program(CFG_HS_NOWDT, false);
    m.set_supply_voltage(3.0);
    m.run_until(TBOR + 10);
    assert!(m.in_reset());
    m.set_supply_voltage(5.0);
    let up = m.cycle();
    m.run_until(up + 1000);
    m.set_supply_voltage(3.0); // during the PWRT: no release
    m.run_until(up + PWRT + OST + 10);
    assert!(m.in_reset());
    m.set_supply_voltage(5.0);
    let up2 = m.cycle();
    assert_eq!(
        first_insn(&mut m, up2 + PWRT + OST + 5),
        vec![up2 + PWRT + OST]
    );
}

#[test]
fn no_brown_out_with_boren_clear_and_power_on_below_vbor_waits() {
    let mut m = program(CFG_HS_NOBOR, false);
    m.run_until(100);
    m.set_supply_voltage(2.0);
    m.run_until(10_000);
    assert!(!m.in_reset());
    assert_eq!(m.peek(addr::PCON), 0x03);
    // Power-on with VDD below VBOR (BOREN, timers on): held until it rises.
    let img = Image {
        config: Some(CFG_HS_NOWDT),
        ..Image::default()
    };
    let mut m = Mcu::new(
        &img,
        McuOptions {
            vdd: 3.3,
            power_up_timers: true,
            ..McuOptions::default()
        },
    );
    m.set_external_inputs(true);
    m.run_until(1_000_000);
    assert!(m.in_reset());
    m.set_supply_voltage(5.0);
    m.run_until(1_000_000 + PWRT + OST);
    assert!(!m.in_reset());
    assert_eq!(m.peek(addr::PCON), 0x00, "a power-on: POR = 0");
}
