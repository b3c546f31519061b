//! The self-checking peripheral programs in `tests/programs/` (gpasm
//! sources, HEX committed; `programs/regen.sh` rebuilds them). Each writes 1
//! (pass) or 0x8n (check n failed) to RAM 0x70 and parks in `done: goto done`.
use crate::util::*;

const RESULT: u16 = 0x70;

fn pass(name: &str, max: u64) -> picsim_emulator::Mcu {
    let (m, v) = run_program(name, max, RESULT);
    assert_eq!(v, 1, "{name}: result {v:#04x} at cycle {}", m.cycle());
    m
}

#[test]
fn timer1_program() {
    pass("timer1", 200_000);
}

#[test]
fn timer2_pwm_program() {
    pass("timer2_pwm", 100_000);
}

#[test]
fn ccp_compare_program() {
    pass("ccp_compare", 100_000);
}

#[test]
fn wdt_sleep_program() {
    let m = pass("wdt_sleep", 1_000_000);
    // SLEEP woken by the WDT, then one WDT reset while awake.
    let w = m.warnings();
    assert_eq!(w.len(), 2, "{w:?}");
}

#[test]
fn usart_tx_program() {
    let m = pass("usart_tx", 100_000);
    let bytes: Vec<u8> = m.usart_tx_log().iter().map(|b| b.data as u8).collect();
    assert_eq!(bytes, b"OK\n");
    // Back to back: each start bit 10 bit times (10 x 520 Tcy) after the last.
    let c: Vec<u64> = m.usart_tx_log().iter().map(|b| b.cycle).collect();
    assert_eq!(c[1] - c[0], 5200);
    assert_eq!(c[2] - c[1], 5200);
}

#[test]
fn eeprom_program() {
    let m = pass("eeprom", 200_000);
    assert_eq!(m.eeprom()[0x10], 0x5A);
    assert_eq!(m.program_word(0x0C00), 0x3477);
}

#[test]
fn interrupts_program() {
    let m = pass("interrupts", 400_000);
    assert_eq!(m.peek(0x75), 4, "Timer1 interrupts");
}

#[test]
fn usart_echo_program() {
    let mut m = program("usart_echo");
    m.run_until(100);
    for b in b"hi\n" {
        m.usart_inject(*b as u16);
    }
    while m.cycle() < 100_000 && m.peek(0x70) == 0 {
        let c = m.cycle();
        m.run_until(c + 200);
    }
    assert_eq!(m.peek(0x70), 1);
    let c = m.cycle();
    m.run_until(c + 20_000); // let the last echo finish
    let echo: Vec<u8> = m.usart_tx_log().iter().map(|b| b.data as u8).collect();
    assert_eq!(echo, b"hi\n");
}
