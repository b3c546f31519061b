//! The parallel slave port (DS39582 §4.6) through the chip: PSPMODE, the
//! two PORTD latches, IBF/OBF/IBOV, PSPIF and their timing after the
//! master's strobe edges (RD = RE0, WR = RE1, CS = RE2, driven by the
//! board at exact cycles), the bus drivers, and the 28-pin parts.
use crate::util::*;
use picsim_emulator::isa::{Dest, Insn};
use picsim_emulator::pins::{Pin, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::{Mcu, McuOptions, Observer, Part, Step};

const RD: Pin = Pin {
    port: Port::E,
    bit: 0,
};
const WR: Pin = Pin {
    port: Port::E,
    bit: 1,
};
const CS: Pin = Pin {
    port: Port::E,
    bit: 2,
};

fn rd_pin(bit: u8) -> Pin {
    Pin::new(Port::D, bit).unwrap()
}

/// The master drives the bus (PORTD pins) with `v` at cycle `at`.
fn bus(m: &mut Mcu, v: Option<u8>, at: u64) {
    for b in 0..8 {
        m.schedule_pin_level(rd_pin(b), v.map(|v| v & (1 << b) != 0), at);
    }
}

/// What the chip drives on PORTD (None: the bus floats).
fn driven(m: &Mcu) -> Option<u8> {
    let mut v = 0;
    for b in 0..8 {
        match m.pin_driven(rd_pin(b)) {
            Some(l) => v |= u8::from(l) << b,
            None => return None,
        }
    }
    Some(v)
}

/// Instructions that put the chip in PSP mode: RE2:RE0 digital inputs,
/// PSPMODE; bank 0 after them. 7 cycles.
fn psp_setup() -> Vec<Insn> {
    vec![
        Insn::Bsf {
            f: addr::STATUS as u8,
            b: 5,
        },
        Insn::Movlw { k: 0x06 }, // PCFG = 0110: all digital
        Insn::Movwf {
            f: (addr::ADCON1 & 0x7F) as u8,
        },
        Insn::Movlw { k: 0x17 }, // PSPMODE, TRISE<2:0> inputs
        Insn::Movwf {
            f: (addr::TRISE & 0x7F) as u8,
        },
        Insn::Bcf {
            f: addr::STATUS as u8,
            b: 5,
        },
        Insn::Nop,
    ]
}

/// A chip in PSP mode (after `psp_setup`) with the strobes released high,
/// followed by `then`; the rest of flash is one-cycle `addlw 0xff`.
fn psp_chip(then: &[Insn]) -> Mcu {
    let mut p = psp_setup();
    p.extend_from_slice(then);
    let mut m = chip(&p, CFG_HS_NOWDT);
    for s in [RD, WR, CS] {
        m.set_pin_level(s, Some(true));
    }
    run_to(&mut m, 7);
    assert_eq!(m.peek(addr::TRISE), 0x17);
    m
}

/// Records W after every instruction at the cycle it started.
#[derive(Default)]
struct WAfter(Vec<(u64, u8)>);

impl Observer for WAfter {
    fn step(&mut self, mcu: &Mcu, step: Step) {
        if let Step::Insn { cycle, .. } = step {
            self.0.push((cycle, mcu.w()));
        }
    }
}

/// The value W holds after the instruction that started at `cycle`.
fn w_at(obs: &WAfter, cycle: u64) -> u8 {
    obs.0
        .iter()
        .find(|&&(c, _)| c == cycle)
        .unwrap_or_else(|| panic!("no instruction at {cycle}"))
        .1
}

/// A master write ending at `end` with `data` on the bus.
fn master_write(m: &mut Mcu, start: u64, end: u64, data: u8) {
    m.schedule_pin_level(CS, Some(false), start);
    m.schedule_pin_level(WR, Some(false), start);
    bus(m, Some(data), start);
    m.schedule_pin_level(WR, Some(true), end);
    m.schedule_pin_level(CS, Some(true), end + 2);
    bus(m, None, end + 3);
}

#[test]
fn ibf_is_seen_from_the_cycle_after_the_wr_rising_edge() {
    // Bank 1, then `movf TRISE, W` every cycle.
    let mut prog = vec![Insn::Bsf {
        f: addr::STATUS as u8,
        b: 5,
    }];
    prog.extend(std::iter::repeat_n(
        Insn::Movf {
            f: (addr::TRISE & 0x7F) as u8,
            d: Dest::W,
        },
        100,
    ));
    for end in [30u64, 31, 44] {
        let mut m = psp_chip(&prog);
        master_write(&mut m, 20, end, 0x5A);
        let mut obs = WAfter::default();
        m.run_until_with(end + 10, &mut obs);
        // The instruction at the edge's cycle reads at Q2, before the Q4
        // that sets IBF; the next one sees it.
        assert_eq!(w_at(&obs, end - 1) & 0x80, 0, "edge {end}");
        assert_eq!(w_at(&obs, end) & 0x80, 0, "edge {end}");
        assert_eq!(w_at(&obs, end + 1) & 0x80, 0x80, "edge {end}");
        assert_eq!(w_at(&obs, end + 1) & 0x20, 0, "no overflow");
    }
}

#[test]
fn pspif_is_seen_from_the_cycle_after_the_edge_and_a_cs_rise_ends_the_write_too() {
    // `movf PIR1, W` every cycle (bank 0).
    let prog: Vec<Insn> = std::iter::repeat_n(
        Insn::Movf {
            f: addr::PIR1 as u8,
            d: Dest::W,
        },
        100,
    )
    .collect();
    let mut m = psp_chip(&prog);
    // WR stays low; CS rises at 40.
    m.schedule_pin_level(WR, Some(false), 20);
    m.schedule_pin_level(CS, Some(false), 22);
    m.schedule_pin_level(CS, Some(true), 40);
    let mut obs = WAfter::default();
    m.run_until_with(60, &mut obs);
    assert_eq!(w_at(&obs, 40) & 0x80, 0);
    assert_eq!(w_at(&obs, 41) & 0x80, 0x80);
    assert_eq!(m.peek(addr::TRISE) & 0x80, 0x80);
}

#[test]
fn the_psp_interrupt_vectors_one_cycle_after_an_int_edge_would() {
    // PSPIE, PEIE, GIE; then one-cycle instructions.
    let mut prog = vec![
        Insn::Bsf {
            f: addr::STATUS as u8,
            b: 5,
        },
        Insn::Bsf {
            f: (addr::PIE1 & 0x7F) as u8,
            b: 7,
        },
        Insn::Bcf {
            f: addr::STATUS as u8,
            b: 5,
        },
        Insn::Movlw { k: 0xC0 },
        Insn::Movwf {
            f: addr::INTCON as u8,
        },
    ];
    prog.extend(std::iter::repeat_n(Insn::Nop, 60));
    let mut m = psp_chip(&prog);
    master_write(&mut m, 20, 40, 0x01);
    #[derive(Default)]
    struct Ack(Option<u64>);
    impl Observer for Ack {
        fn step(&mut self, _: &Mcu, step: Step) {
            if let (None, Step::Insn { cycle, pc: 4, .. }) = (self.0, step) {
                self.0 = Some(cycle);
            }
        }
    }
    let mut ack = Ack::default();
    m.run_until_with(80, &mut ack);
    // PSPIF visible at 41, latency 3: the first ISR instruction at 44.
    assert_eq!(ack.0, Some(44));
}

#[test]
fn the_input_latch_takes_the_bus_at_the_rising_edge_and_a_read_clears_ibf() {
    let mut m = psp_chip(&[]);
    master_write(&mut m, 20, 40, 0x11);
    // The bus changes while WR is low: the value at the edge counts.
    bus(&mut m, Some(0xC3), 30);
    run_to(&mut m, 50);
    assert_eq!(m.peek(addr::TRISE) & 0xE0, 0x80, "IBF only");
    assert_eq!(m.peek(addr::PORTD), 0xC3, "peek shows the input latch");
    assert_eq!(m.peek(addr::TRISE) & 0x80, 0x80, "peek keeps IBF");
    assert_eq!(m.read(addr::PORTD), 0xC3);
    assert_eq!(m.peek(addr::TRISE) & 0x80, 0, "the read cleared IBF");
    // Two writes without a read: IBOV with the second; software clears it.
    master_write(&mut m, 60, 70, 0x01);
    master_write(&mut m, 80, 90, 0x02);
    run_to(&mut m, 100);
    assert_eq!(m.peek(addr::TRISE) & 0xE0, 0xA0, "IBF and IBOV");
    assert_eq!(m.read(addr::PORTD), 0x02);
    assert_eq!(m.peek(addr::TRISE) & 0xE0, 0x20, "IBOV stays");
    m.write(addr::TRISE, 0x17);
    assert_eq!(m.peek(addr::TRISE) & 0xE0, 0x00);
}

#[test]
fn a_master_read_clears_obf_at_once_and_gets_the_output_latch_on_the_bus() {
    // Bank 1, then `movf TRISE, W` every cycle.
    let mut prog = vec![Insn::Bsf {
        f: addr::STATUS as u8,
        b: 5,
    }];
    prog.extend(std::iter::repeat_n(
        Insn::Movf {
            f: (addr::TRISE & 0x7F) as u8,
            d: Dest::W,
        },
        30,
    ));
    let mut m = psp_chip(&prog);
    assert_eq!(driven(&m), None, "TRISD ignored: the bus floats");
    m.write(addr::PORTD, 0x3C);
    assert_eq!(m.peek(addr::TRISE) & 0x40, 0x40, "OBF");
    assert_eq!(driven(&m), None);
    m.schedule_pin_level(CS, Some(false), 20);
    m.schedule_pin_level(RD, Some(false), 25);
    m.schedule_pin_level(RD, Some(true), 40);
    let mut obs = WAfter::default();
    m.run_until_with(26, &mut obs);
    // The instruction at the RD falling edge already reads OBF = 0.
    assert_eq!(w_at(&obs, 24) & 0x40, 0x40);
    assert_eq!(w_at(&obs, 25) & 0x40, 0, "OBF cleared at the read's start");
    assert_eq!(driven(&m), Some(0x3C));
    // A firmware write during the read reaches the bus and sets OBF.
    m.write(addr::PORTD, 0x81);
    assert_eq!(driven(&m), Some(0x81));
    assert_eq!(m.peek(addr::TRISE) & 0x40, 0x40);
    run_to(&mut m, 40);
    assert_eq!(m.peek(addr::PIR1) & 0x80, 0);
    run_to(&mut m, 41);
    assert_eq!(driven(&m), None, "released at the RD rising edge");
    assert_eq!(m.peek(addr::PIR1) & 0x80, 0x80, "PSPIF from the next cycle");
    assert_eq!(m.peek(addr::TRISE) & 0x80, 0, "a read sets no IBF");
}

#[test]
fn without_pspmode_portd_is_a_plain_port_and_ibf_obf_stay_clear() {
    let mut m = psp_chip(&[]);
    m.write(addr::PORTD, 0x3C);
    master_write(&mut m, 20, 30, 0x77);
    run_to(&mut m, 40);
    assert_eq!(m.peek(addr::TRISE) & 0xC0, 0xC0);
    // PSPMODE off: IBF and OBF held clear, TRISD decides again.
    m.write(addr::TRISE, 0x07);
    assert_eq!(m.peek(addr::TRISE), 0x07);
    m.write(addr::TRISD, 0x00);
    assert_eq!(driven(&m), Some(0x3C));
    m.write(addr::PORTD, 0x42);
    assert_eq!(m.peek(addr::TRISE), 0x07, "no OBF");
    m.write(addr::PIR1, 0x00);
    master_write(&mut m, 50, 60, 0x99);
    run_to(&mut m, 70);
    assert_eq!(m.peek(addr::TRISE), 0x07, "no IBF");
    assert_eq!(m.peek(addr::PIR1) & 0x80, 0, "no PSPIF");
    assert_eq!(m.read(addr::PORTD), 0x42, "the pins");
}

#[test]
fn a_reset_ends_pspmode_and_releases_the_bus() {
    let mut m = psp_chip(&[]);
    m.write(addr::PORTD, 0x3C);
    m.set_pin_level(CS, Some(false));
    m.set_pin_level(RD, Some(false));
    assert_eq!(driven(&m), Some(0x3C));
    m.mclr_reset();
    assert_eq!(m.peek(addr::TRISE), 0x07);
    assert_eq!(driven(&m), None, "TRISD = 0xFF after the reset");
}

#[test]
fn the_28_pin_parts_have_no_psp() {
    for part in [Part::Pic16f873a, Part::Pic16f876a] {
        let mut m = Mcu::new(
            &picsim_emulator::image::Image::default(),
            McuOptions {
                part,
                ..McuOptions::default()
            },
        );
        m.write(addr::TRISE, 0x17);
        assert_eq!(m.peek(addr::TRISE), 0, "{part:?}");
        m.write(addr::PORTD, 0x55);
        assert_eq!(m.peek(addr::PORTD), 0, "{part:?}");
    }
}
