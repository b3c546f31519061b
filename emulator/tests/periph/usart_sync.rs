//! USART synchronous mode (DS39582 §10.3 master, §10.4 slave) through the
//! chip's pins: the test is the other end of the CK/DT pair.
use crate::util::*;
use picsim_emulator::isa::Insn;
use picsim_emulator::pins::{Pin, PinEdge, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::Mcu;

const TXIF: u8 = 0x10;
const RCIF: u8 = 0x20;
const TRMT: u8 = 0x02;
const OERR: u8 = 0x02;
const SREN: u8 = 0x20;
/// SPBRG = 3: one bit = (3 + 1) Tcy (Fosc/(4(X+1)), §10.1), CK high for
/// the first two cycles of the bit and low for the last two.
const SPBRG: u8 = 3;
const BIT: u64 = 4;

fn ck() -> Pin {
    Pin::new(Port::C, 6).unwrap()
}
fn dt() -> Pin {
    Pin::new(Port::C, 7).unwrap()
}

/// Edges of CK and DT recorded until `until`, as (cycle, pin bit, level).
fn edges(m: &mut Mcu, until: u64) -> Vec<(u64, u8, Option<bool>)> {
    let mut out = Vec::new();
    while m.cycle() < until {
        m.run_until(until);
        let mut e: Vec<PinEdge> = Vec::new();
        m.take_edges(&mut e);
        out.extend(
            e.into_iter()
                .filter(|e| e.pin == ck() || e.pin == dt())
                .map(|e| (e.cycle, e.pin.bit, e.level)),
        );
    }
    out
}

/// A synchronous master (CSRC = 1) with the BRG started at cycle 0;
/// `txsta` adds TXEN or TX9, `rcsta` SREN/CREN/RX9 to SPEN.
fn master(txsta: u8, rcsta: u8) -> Mcu {
    let mut m = idle_chip();
    m.watch_pins(&[ck(), dt()]);
    m.write(addr::SPBRG, SPBRG);
    m.write(addr::RCSTA, 0x80 | rcsta);
    m.write(addr::TXSTA, 0x90 | txsta); // CSRC, SYNC
    m
}

/// The CK and DT edges of a master sending `data` (n bits) whose first bit
/// starts at cycle `s`, with DT low before.
fn master_frame(s: u64, data: u16, n: u64) -> Vec<(u64, u8, Option<bool>)> {
    let mut v = Vec::new();
    let mut dt_level = false;
    for i in 0..n {
        let c = s + i * BIT;
        v.push((c, 6, Some(true)));
        let b = data >> i & 1 != 0;
        if b != dt_level {
            v.push((c, 7, Some(b)));
            dt_level = b;
        }
        v.push((c + 2, 6, Some(false)));
    }
    v
}

#[test]
fn master_transmission_waveform_txif_and_trmt() {
    let mut m = master(0x20, 0);
    assert_eq!(m.peek(addr::PIR1) & TXIF, TXIF, "TXEN sets TXIF");
    run_to(&mut m, 10);
    m.write(addr::TXREG, 0xA5);
    assert_eq!(m.peek(addr::PIR1) & TXIF, 0, "the write empties TXIF");
    run_to(&mut m, 11);
    // TXREG → TSR one Tcy after the write: TXIF again, TRMT = 0.
    assert_eq!(m.peek(addr::PIR1) & TXIF, TXIF);
    assert_eq!(m.peek(addr::TXSTA) & TRMT, 0);
    // BRG ticks every 4 cycles from cycle 0: the first bit at 12.
    let e = edges(&mut m, 43);
    let mut want = vec![(0, 6, Some(false)), (0, 7, Some(false))];
    want.extend(master_frame(12, 0xA5, 8));
    assert_eq!(e, want);
    assert_eq!(m.peek(addr::TXSTA) & TRMT, 0, "last bit until 44");
    run_to(&mut m, 44);
    assert_eq!(m.peek(addr::TXSTA) & TRMT, TRMT);
    assert_eq!(
        edges(&mut m, 80),
        vec![],
        "CK idles low, DT holds the last bit"
    );
    assert_eq!(m.usart_tx_log()[0].cycle, 12);
    assert_eq!(m.usart_tx_log()[0].data, 0xA5);
}

#[test]
fn master_back_to_back_words_and_nine_bits() {
    let mut m = master(0x60, 0); // TXEN, TX9
    run_to(&mut m, 10);
    m.write(addr::TXSTA, 0xF1); // TX9D = 1
    m.write(addr::TXREG, 0x00);
    run_to(&mut m, 12);
    m.write(addr::TXREG, 0x03); // TX9D still 1
    run_to(&mut m, 13);
    assert_eq!(m.peek(addr::PIR1) & TXIF, 0, "TXREG full");
    // First word: bits at 12 + 4i, i = 0..8; its end (48) loads the second.
    let e = edges(&mut m, 47);
    assert_eq!(m.peek(addr::PIR1) & TXIF, 0);
    assert_eq!(*e.last().unwrap(), (46, 6, Some(false)));
    run_to(&mut m, 48);
    assert_eq!(m.peek(addr::PIR1) & TXIF, TXIF, "second word in the TSR");
    assert_eq!(m.peek(addr::TXSTA) & TRMT, 0);
    let e = edges(&mut m, 48 + 9 * BIT);
    let mut want = master_frame(48, 0x103, 9);
    // DT was high (the first word's 9th bit): bit 0 = 1 makes no edge.
    want.retain(|&(c, p, _)| !(c == 48 && p == 7));
    assert_eq!(e, want);
    assert_eq!(m.peek(addr::TXSTA) & TRMT, TRMT);
}

#[test]
fn txen_cleared_mid_word_aborts_and_releases_the_pins() {
    let mut m = master(0x20, 0);
    m.write(addr::TXREG, 0xFF);
    run_to(&mut m, 20);
    m.write(addr::TXSTA, 0x90);
    assert_eq!(m.pin_driven(ck()), None);
    assert_eq!(m.pin_driven(dt()), None);
    assert_eq!(m.peek(addr::TXSTA) & TRMT, TRMT);
    assert_eq!(m.peek(addr::PIR1) & TXIF, 0);
}

/// The slave's answer to a master receiving: bit `i` of `data` is on DT
/// only in the cycle of the `i`th falling edge of CK (first bit at `s`), the
/// opposite level before and after, so a sample one cycle off reads it
/// wrong.
fn answer(m: &mut Mcu, s: u64, data: u16, n: u64) {
    for i in 0..n {
        let b = data >> i & 1 != 0;
        let fall = s + i * BIT + 2;
        m.schedule_pin_level(dt(), Some(!b), fall - 1);
        m.schedule_pin_level(dt(), Some(b), fall);
        m.schedule_pin_level(dt(), Some(!b), fall + 1);
    }
}

#[test]
fn master_single_reception_samples_on_the_falling_edge() {
    let mut m = master(0x20, 0);
    run_to(&mut m, 10);
    m.write(addr::RCSTA, 0x80 | SREN);
    assert_eq!(m.pin_driven(dt()), None, "DT released for the reception");
    // First clock at the first BRG tick after the write: 12.
    answer(&mut m, 12, 0x5A, 8);
    let e = edges(&mut m, 41);
    let clocks: Vec<_> = e.iter().filter(|e| e.1 == 6 && e.0 > 0).copied().collect();
    let mut want = Vec::new();
    for i in 0..8 {
        want.push((12 + i * BIT, 6, Some(true)));
        if i < 7 {
            want.push((14 + i * BIT, 6, Some(false)));
        }
    }
    assert_eq!(clocks, want);
    assert_eq!(
        m.peek(addr::PIR1) & RCIF,
        0,
        "the last falling edge is at 42"
    );
    run_to(&mut m, 42);
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF);
    assert_eq!(m.peek(addr::RCSTA) & SREN, 0, "SREN cleared after one word");
    assert_eq!(m.read(addr::RCREG), 0x5A);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0);
    let e = edges(&mut m, 100);
    assert!(
        e.iter().all(|e| e.1 != 6 || e.0 == 42),
        "no more clocks: {e:?}"
    );
}

#[test]
fn master_continuous_reception_and_overrun() {
    let mut m = master(0, 0x40); // RX9
    run_to(&mut m, 10);
    m.write(addr::RCSTA, 0xD0); // SPEN, RX9, CREN
    let word = 9 * BIT;
    for k in 0..3 {
        answer(&mut m, 12 + k * word, 0x100 | (0x11 * (k as u16 + 1)), 9);
    }
    // Word k ends at its last falling edge: 12 + k·36 + 8·4 + 2.
    run_to(&mut m, 45);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0);
    run_to(&mut m, 46);
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF);
    run_to(&mut m, 46 + 2 * word - 1);
    assert_eq!(m.peek(addr::RCSTA) & OERR, 0);
    run_to(&mut m, 46 + 2 * word);
    assert_eq!(
        m.peek(addr::RCSTA) & OERR,
        OERR,
        "third word with the FIFO full"
    );
    assert_eq!(m.read(addr::RCREG), 0x11);
    assert_eq!(m.peek(addr::RCSTA) & 1, 1, "RX9D of the second word");
    assert_eq!(m.read(addr::RCREG), 0x22);
    m.write(addr::RCSTA, 0xC0); // clear CREN: OERR cleared, clock stops
    assert_eq!(m.peek(addr::RCSTA) & OERR, 0);
    assert_eq!(
        m.pin_driven(ck()),
        None,
        "CK released: neither TXEN nor CREN"
    );
}

/// Clock a word into a slave: DT set at `t`, CK rises at `t + 1` and falls
/// at `t + 3` for each bit; returns the cycle of the last falling edge.
fn clock_in(m: &mut Mcu, t0: u64, data: u16, n: u64) -> u64 {
    let mut fall = 0;
    for i in 0..n {
        let t = t0 + i * 5;
        m.schedule_pin_level(dt(), Some(data >> i & 1 != 0), t);
        m.schedule_pin_level(ck(), Some(true), t + 1);
        fall = t + 3;
        m.schedule_pin_level(ck(), Some(false), fall);
    }
    fall
}

fn slave(txsta: u8, rcsta: u8, insns: &[Insn]) -> Mcu {
    let mut m = chip(insns, CFG_RC_NOWDT);
    m.watch_pins(&[ck(), dt()]);
    m.set_pin_level(ck(), Some(false));
    m.write(addr::RCSTA, 0x80 | rcsta);
    m.write(addr::TXSTA, 0x10 | txsta); // SYNC, CSRC = 0
    m
}

#[test]
fn slave_reception_completes_at_the_last_falling_edge() {
    let mut m = slave(0, 0x10, &[]);
    assert_eq!(m.pin_driven(ck()), None, "CK is an input");
    assert_eq!(m.pin_driven(dt()), None);
    let fall = clock_in(&mut m, 20, 0xC3, 8);
    run_to(&mut m, fall - 1);
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0);
    run_to(&mut m, fall);
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF);
    assert_eq!(m.read(addr::RCREG), 0xC3);
}

#[test]
fn slave_receives_in_sleep_and_rcif_wakes_the_chip() {
    let mut m = slave(0, 0x10, &[Insn::Sleep, Insn::Nop, Insn::Goto { k: 2 }]);
    m.set_external_inputs(true);
    m.write(addr::PIE1, RCIF);
    m.write(addr::INTCON, 0x40); // PEIE, GIE = 0
    let fall = clock_in(&mut m, 20, 0x81, 8);
    edges(&mut m, fall - 1);
    assert!(m.is_asleep());
    assert_eq!(m.peek(addr::PIR1) & RCIF, 0);
    edges(&mut m, fall);
    assert!(m.is_asleep());
    assert_eq!(m.peek(addr::PIR1) & RCIF, RCIF);
    // The flag at the last falling edge; the chip wakes at the next cycle.
    edges(&mut m, fall + 1);
    assert!(!m.is_asleep());
    assert_eq!(m.read(addr::RCREG), 0x81);
}

/// Clock a word out of a slave: CK rises at `t` and falls at `t + 2` for
/// each bit; returns the last falling edge.
fn clock_out(m: &mut Mcu, t0: u64, n: u64) -> u64 {
    let mut fall = 0;
    for i in 0..n {
        let t = t0 + i * 4;
        m.schedule_pin_level(ck(), Some(true), t);
        fall = t + 2;
        m.schedule_pin_level(ck(), Some(false), fall);
    }
    fall
}

#[test]
fn slave_transmission_follows_the_external_clock() {
    let mut m = slave(0x20, 0, &[]);
    assert_eq!(m.pin_driven(dt()), Some(false), "DT an output");
    assert_eq!(m.peek(addr::PIR1) & TXIF, TXIF);
    run_to(&mut m, 5);
    m.write(addr::TXREG, 0x96); // 1001 0110
    run_to(&mut m, 6);
    assert_eq!(m.peek(addr::PIR1) & TXIF, TXIF, "in the TSR at 6");
    assert_eq!(m.peek(addr::TXSTA) & TRMT, 0);
    let fall = clock_out(&mut m, 20, 8);
    let e = edges(&mut m, fall - 1);
    let dts: Vec<_> = e
        .iter()
        .filter(|e| e.1 == 7 && e.0 > 0)
        .map(|e| (e.0, e.2))
        .collect();
    // Bits 0..7 = 0,1,1,0,1,0,0,1 at the rising edges 20 + 4i.
    assert_eq!(
        dts,
        vec![
            (24, Some(true)),
            (32, Some(false)),
            (36, Some(true)),
            (40, Some(false)),
            (48, Some(true)),
        ]
    );
    assert_eq!(m.peek(addr::TXSTA) & TRMT, 0);
    run_to(&mut m, fall);
    assert_eq!(
        m.peek(addr::TXSTA) & TRMT,
        TRMT,
        "empty at the last falling edge"
    );
}

#[test]
fn slave_transmitter_in_sleep_wakes_when_the_second_word_loads() {
    // §10.4.1: two words written, then SLEEP: the first shifts out on the
    // master's clock, the second moves to the TSR and TXIF wakes the chip.
    let mut m = slave(0x20, 0, &[Insn::Sleep, Insn::Nop, Insn::Goto { k: 2 }]);
    m.set_external_inputs(true);
    m.write(addr::TXREG, 0x01);
    run_to(&mut m, 1);
    m.write(addr::TXREG, 0x02);
    m.write(addr::PIE1, TXIF);
    m.write(addr::INTCON, 0x40);
    run_to(&mut m, 3);
    assert!(m.is_asleep());
    assert_eq!(m.peek(addr::PIR1) & TXIF, 0);
    let fall = clock_out(&mut m, 20, 8);
    edges(&mut m, fall - 1); // (DT edges stop `run_until`)
    assert!(m.is_asleep());
    assert_eq!(m.peek(addr::PIR1) & TXIF, 0);
    edges(&mut m, fall);
    assert!(m.is_asleep());
    assert_eq!(
        m.peek(addr::PIR1) & TXIF,
        TXIF,
        "second word loaded at {fall}"
    );
    edges(&mut m, fall + 1);
    assert!(!m.is_asleep());
    assert_eq!(m.peek(addr::TXSTA) & TRMT, 0);
}
