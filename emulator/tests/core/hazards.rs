//! Firmware hazard warnings that silicon does not give but firmware authors
//! want: read-modify-write on a port whose pin levels differ from the latch,
//! and an interrupt handler that returns with its context changed.

use crate::util::*;
use picsim_emulator::isa::Insn::*;
use picsim_emulator::Warning;

/// Port A all outputs, ADCON1 = `adcon1`, latch RA0 = 1, then `bsf PORTA,1`.
fn rmw_program(adcon1: u8) -> Vec<picsim_emulator::isa::Insn> {
    vec![
        Bsf { f: 3, b: 5 },
        Movlw { k: 0x00 },
        Movwf { f: 0x05 }, // TRISA = 0: outputs
        Movlw { k: adcon1 },
        Movwf { f: 0x1F }, // ADCON1
        Bcf { f: 3, b: 5 },
        Movlw { k: 0x01 },
        Movwf { f: 0x05 },     // PORTA latch = 0000 0001
        Bsf { f: 0x05, b: 1 }, // read pins, set bit 1, write back
        Goto { k: 9 },
    ]
}

#[test]
fn bsf_on_a_port_with_an_analog_output_clears_its_latch_and_warns() {
    // PCFG = 0000: RA0 is analog and reads 0, so the BSF writes RA0 = 0.
    let mut m = chip(&rmw_program(0x00));
    m.run_until(30);
    assert_eq!(
        m.pin_driven(picsim_emulator::pins::Pin::parse("RA0").unwrap()),
        Some(false)
    );
    let w: Vec<_> = m
        .warnings()
        .iter()
        .filter(|w| matches!(w, Warning::PortReadModifyWrite { .. }))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", m.warnings());
    assert_eq!(
        *w[0],
        Warning::PortReadModifyWrite {
            cycle: 8,
            pc: 8,
            port: 0,
            pins: 0x01
        }
    );
}

#[test]
fn bsf_on_a_digital_port_does_not_warn() {
    // PCFG = 0110: all digital; RA0 reads back 1.
    let mut m = chip(&rmw_program(0x06));
    m.run_until(30);
    assert_eq!(
        m.pin_driven(picsim_emulator::pins::Pin::parse("RA0").unwrap()),
        Some(true)
    );
    assert!(m
        .warnings()
        .iter()
        .all(|w| !matches!(w, Warning::PortReadModifyWrite { .. })));
}

/// Timer0 at 1:1 from reset overflows at cycle 256; the handler at 0x0004
/// is `isr`, main spins with W = 0x5A.
fn isr_chip(isr: &[picsim_emulator::isa::Insn]) -> picsim_emulator::Mcu {
    let main = [
        Bsf { f: 3, b: 5 },
        Movlw { k: 0x88 }, // OPTION: T0CS = 0, PSA = 1 (1:1)
        Movwf { f: 0x01 },
        Bcf { f: 3, b: 5 },
        Movlw { k: 0xA0 }, // GIE | T0IE
        Movwf { f: 0x0B },
        Movlw { k: 0x5A },
        Goto { k: 0x27 }, // spin here
    ];
    chip_blocks(&[(0, &[Goto { k: 0x20 }]), (4, isr), (0x20, &main)])
}

#[test]
fn an_isr_that_clobbers_w_is_reported_at_retfie() {
    let mut m = isr_chip(&[Bcf { f: 0x0B, b: 2 }, Movlw { k: 0x00 }, Retfie]);
    m.run_until(400);
    let w: Vec<_> = m
        .warnings()
        .iter()
        .filter(|w| matches!(w, Warning::IsrContextChanged { .. }))
        .collect();
    assert_eq!(w.len(), 1, "{:?}", m.warnings());
    match *w[0] {
        Warning::IsrContextChanged {
            w, status, pclath, ..
        } => {
            assert!(w, "W changed");
            assert!(!status, "BCF and MOVLW leave the flags alone");
            assert!(!pclath);
        }
        _ => unreachable!(),
    }
}

#[test]
fn an_isr_that_saves_and_restores_its_context_is_quiet() {
    // movwf W_SAVE; swapf STATUS,w; movwf S_SAVE; ...; swapf S_SAVE,w;
    // movwf STATUS; swapf W_SAVE,f; swapf W_SAVE,w; retfie
    let isr = [
        Movwf { f: 0x70 },
        Swapf { f: 3, d: W },
        Movwf { f: 0x71 },
        Bcf { f: 0x0B, b: 2 },
        Movlw { k: 0x00 }, // clobbers W and (through the next line) Z
        Iorlw { k: 0x00 },
        Swapf { f: 0x71, d: W },
        Movwf { f: 3 },
        Swapf { f: 0x70, d: F },
        Swapf { f: 0x70, d: W },
        Retfie,
    ];
    let mut m = isr_chip(&isr);
    m.run_until(700);
    assert!(m.cycle() >= 700);
    assert_eq!(m.w(), 0x5A);
    assert!(
        m.warnings()
            .iter()
            .all(|w| !matches!(w, Warning::IsrContextChanged { .. })),
        "{:?}",
        m.warnings()
    );
}
