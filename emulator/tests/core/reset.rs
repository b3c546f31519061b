//! Reset values of the SFRs: power-on (DS39582 Table 2-1, POR column) and
//! the MCLR / WDT columns with TO/PD per Table 14-6 and Table 14-7.

use crate::util::*;
use picsim_emulator::isa::Insn::*;
use picsim_emulator::sfr;
use picsim_emulator::{Mcu, ResetKind};

/// (address, name, value, mask of the defined bits: `x`/`q` bits are
/// excluded, unimplemented `-` bits are included and must read 0).
type Row = (u16, &'static str, u8, u8);

/// Table 2-1, "Value on POR, BOR" (ports and `xxxx xxxx` registers left out).
const POR: &[Row] = &[
    (0x002, "PCL", 0x00, 0xFF),
    (0x003, "STATUS", 0x18, 0xF8), // 0001 1xxx
    (0x00A, "PCLATH", 0x00, 0xFF), // ---0 0000
    (0x00B, "INTCON", 0x00, 0xFE), // 0000 000x
    (0x00C, "PIR1", 0x00, 0xFF),
    (0x00D, "PIR2", 0x00, 0xFF),  // -0-0 0--0
    (0x010, "T1CON", 0x00, 0xFF), // --00 0000
    (0x011, "TMR2", 0x00, 0xFF),
    (0x012, "T2CON", 0x00, 0xFF), // -000 0000
    (0x014, "SSPCON", 0x00, 0xFF),
    (0x017, "CCP1CON", 0x00, 0xFF), // --00 0000
    (0x018, "RCSTA", 0x00, 0xFE),   // 0000 000x
    (0x019, "TXREG", 0x00, 0xFF),
    (0x01A, "RCREG", 0x00, 0xFF),
    (0x01D, "CCP2CON", 0x00, 0xFF),
    (0x01F, "ADCON0", 0x00, 0xFF), // 0000 00-0
    (0x081, "OPTION_REG", 0xFF, 0xFF),
    (0x085, "TRISA", 0x3F, 0xFF), // --11 1111
    (0x086, "TRISB", 0xFF, 0xFF),
    (0x087, "TRISC", 0xFF, 0xFF),
    (0x088, "TRISD", 0xFF, 0xFF),
    (0x089, "TRISE", 0x07, 0xFF), // 0000 -111
    (0x08C, "PIE1", 0x00, 0xFF),
    (0x08D, "PIE2", 0x00, 0xFF), // -0-0 0--0
    (0x08E, "PCON", 0x00, 0xFE), // ---- --0x (Table 14-7)
    (0x091, "SSPCON2", 0x00, 0xFF),
    (0x092, "PR2", 0xFF, 0xFF),
    (0x093, "SSPADD", 0x00, 0xFF),
    (0x094, "SSPSTAT", 0x00, 0xFF),
    (0x098, "TXSTA", 0x02, 0xFF), // 0000 -010
    (0x099, "SPBRG", 0x00, 0xFF),
    (0x09C, "CMCON", 0x07, 0xFF),
    (0x09D, "CVRCON", 0x00, 0xFF), // 000- 0000
    (0x09F, "ADCON1", 0x00, 0xFF), // 00-- 0000
    (0x18C, "EECON1", 0x00, 0x77), // x--- x000
    (0x18D, "EECON2", 0x00, 0xFF), // not a physical register
];

#[track_caller]
fn check_rows(m: &Mcu, rows: &[Row], what: &str) {
    for &(a, name, v, mask) in rows {
        assert_eq!(sfr::at(a).map(|s| s.name), Some(name), "table row {a:#x}");
        assert_eq!(
            m.peek(a) & mask,
            v & mask,
            "{what}: {name} ({a:#05x}) = {:#04x}",
            m.peek(a)
        );
    }
}

#[test]
fn power_on_values_table_2_1() {
    let m = chip(&[]);
    check_rows(&m, POR, "POR");
    assert_eq!(m.pc(), 0);
    assert_eq!(m.stack_depth(), 0);
    assert_eq!(m.cycle(), 0);
    assert_eq!(m.status() & (TO | PD), TO | PD);
}

#[test]
fn power_on_mirrors_read_the_same() {
    let m = chip(&[]);
    for bank in 0..4u16 {
        let b = bank * 0x80;
        assert_eq!(m.peek(b + 0x02), 0x00, "PCL bank {bank}");
        assert_eq!(m.peek(b + 0x03) & 0xF8, 0x18, "STATUS bank {bank}");
        assert_eq!(m.peek(b + 0x0A), 0x00, "PCLATH bank {bank}");
        assert_eq!(m.peek(b + 0x0B) & 0xFE, 0x00, "INTCON bank {bank}");
    }
    assert_eq!(m.peek(0x181), 0xFF, "OPTION_REG in bank 3");
    assert_eq!(m.peek(0x186), 0xFF, "TRISB in bank 3");
}

#[test]
fn power_on_values_as_instructions_read_them() {
    // bsf STATUS,RP0; movf OPTION_REG,w; movwf 0x70; movf TRISE,w;
    // movwf 0x71; movf TXSTA,w; movwf 0x72; movf CMCON,w; movwf 0x73;
    // movf PR2,w; movwf 0x74; movf TRISA,w; movwf 0x75
    let mut m = chip(&[
        Bsf { f: 3, b: 5 },
        Movf { f: 0x01, d: W },
        Movwf { f: 0x70 },
        Movf { f: 0x09, d: W },
        Movwf { f: 0x71 },
        Movf { f: 0x18, d: W },
        Movwf { f: 0x72 },
        Movf { f: 0x1C, d: W },
        Movwf { f: 0x73 },
        Movf { f: 0x12, d: W },
        Movwf { f: 0x74 },
        Movf { f: 0x05, d: W },
        Movwf { f: 0x75 },
    ]);
    assert_eq!(steps(&mut m, 13), 13);
    let got: Vec<u8> = (0x70..0x76).map(|a| m.peek(a)).collect();
    assert_eq!(got, [0xFF, 0x07, 0x02, 0x07, 0xFF, 0x3F]);
}

/// A chip with everything an MCLR reset resets changed, plus some values an
/// MCLR reset keeps; with `status` poked last.
fn dirty_chip(status: u8) -> Mcu {
    // 0: call 0x10 (so the PC and the stack are not at their reset state).
    let mut m = chip_blocks(&[(0, &[Call { k: 0x10 }]), (0x10, &[Nop, Nop])]);
    steps(&mut m, 2);
    assert_eq!(m.pc(), 0x11);
    assert_eq!(m.stack_depth(), 1);
    for (a, v) in [
        (addr::OPTION_REG, 0x00u8),
        (addr::TRISA, 0x00),
        (addr::TRISB, 0x00),
        (addr::TRISC, 0x00),
        (addr::TRISD, 0x00),
        (addr::TRISE, 0x10),
        (addr::PCLATH, 0x1F),
        (addr::PIE1, 0x01),
        (addr::PIE2, 0x01),
        (addr::PR2, 0x10),
        (addr::TXSTA, 0x06),
        (addr::SPBRG, 0x19),
        (addr::CMCON, 0x02),
        (addr::ADCON1, 0x06),
        (addr::CCP1CON, 0x0C),
        (addr::T2CON, 0x03),
        (addr::SSPADD, 0x31),
        (addr::FSR, 0x55),
        (addr::T1CON, 0x30),
        (addr::EEADR, 0x12),
        (addr::EEDATA, 0x34),
        (addr::EECON1, 0x84),
        (addr::PCON, 0x03),
        (0x20, 0xAB),
        (0xA0, 0xCD),
        (0x1EF, 0xEF),
        (0x7F, 0x77),
    ] {
        m.poke(a, v);
    }
    // INTCON: RBIF (kept) and PEIE (cleared), no GIE.
    m.poke(addr::INTCON, 0x41);
    m.set_w(0x5A);
    m.poke(addr::STATUS, status);
    m
}

/// Table 14-7 "MCLR Reset during normal operation" values of the resettable
/// registers (and `u` for the rest).
fn check_after_mclr(m: &Mcu, what: &str) {
    let rows: &[Row] = &[
        (0x002, "PCL", 0x00, 0xFF),
        (0x00A, "PCLATH", 0x00, 0xFF),
        (0x00B, "INTCON", 0x01, 0xFF), // 0000 000u
        (0x00C, "PIR1", 0x00, 0xFF),
        (0x00D, "PIR2", 0x00, 0xFF),
        (0x010, "T1CON", 0x30, 0xFF), // --uu uuuu
        (0x012, "T2CON", 0x00, 0xFF),
        (0x014, "SSPCON", 0x00, 0xFF),
        (0x017, "CCP1CON", 0x00, 0xFF),
        (0x01D, "CCP2CON", 0x00, 0xFF),
        (0x01F, "ADCON0", 0x00, 0xFF),
        (0x081, "OPTION_REG", 0xFF, 0xFF),
        (0x085, "TRISA", 0x3F, 0xFF),
        (0x086, "TRISB", 0xFF, 0xFF),
        (0x087, "TRISC", 0xFF, 0xFF),
        (0x088, "TRISD", 0xFF, 0xFF),
        (0x089, "TRISE", 0x07, 0xFF),
        (0x08C, "PIE1", 0x00, 0xFF),
        (0x08D, "PIE2", 0x00, 0xFF),
        (0x08E, "PCON", 0x03, 0xFF), // ---- --uu
        (0x092, "PR2", 0xFF, 0xFF),
        (0x093, "SSPADD", 0x00, 0xFF),
        (0x098, "TXSTA", 0x02, 0xFF),
        (0x099, "SPBRG", 0x00, 0xFF),
        (0x09C, "CMCON", 0x07, 0xFF),
        (0x09F, "ADCON1", 0x00, 0xFF),
        (0x004, "FSR", 0x55, 0xFF),    // uuuu uuuu
        (0x10C, "EEDATA", 0x34, 0xFF), // uuuu uuuu
        (0x10D, "EEADR", 0x12, 0xFF),  // uuuu uuuu
        (0x18C, "EECON1", 0x80, 0xF7), // u--- q000
    ];
    check_rows(m, rows, what);
    // GPRs and W are unchanged; PC and the stack restart.
    assert_eq!(m.peek(0x20), 0xAB, "{what}");
    assert_eq!(m.peek(0xA0), 0xCD, "{what}");
    assert_eq!(m.peek(0x1EF), 0xEF, "{what}");
    assert_eq!(m.peek(0x7F), 0x77, "{what}");
    assert_eq!(m.w(), 0x5A, "{what}: W is not reset");
    assert_eq!(m.pc(), 0, "{what}");
    assert_eq!(m.stack_depth(), 0, "{what}");
}

#[test]
fn mclr_reset_normal_operation_keeps_to_pd_and_flags() {
    // Table 14-7: STATUS 000u uuuu (IRP/RP cleared; TO, PD, Z, DC, C kept).
    for (before, after) in [
        (0xFFu8, 0x1Fu8),
        (0xE7, 0x07),
        (0xF8, 0x18),
        (0x6D, 0x0D),
        (0x90, 0x10),
    ] {
        let mut m = dirty_chip(before);
        m.reset(ResetKind::Mclr);
        assert_eq!(m.status(), after, "STATUS {before:#04x} -> {after:#04x}");
        check_after_mclr(&m, "MCLR");
    }
}

#[test]
fn mclr_reset_during_sleep_sets_to_clears_pd() {
    // Table 14-7: 0001 0uuu.
    let mut m = dirty_chip(0xE0 | TO | C | Z);
    m.reset(ResetKind::MclrSleep);
    assert_eq!(m.status(), TO | C | Z);
    check_after_mclr(&m, "MCLR during sleep");
    let mut m = dirty_chip(0xE0 | DC);
    m.reset(ResetKind::MclrSleep);
    assert_eq!(m.status(), TO | DC);
}

#[test]
fn watchdog_reset_clears_to() {
    // Table 14-7 "WDT Reset": 0000 1uuu.
    let mut m = dirty_chip(0xFF);
    m.reset(ResetKind::Watchdog);
    assert_eq!(m.status(), PD | C | DC | Z);
    check_after_mclr(&m, "WDT reset");
    // Then an MCLR reset in normal operation keeps TO = 0 (Table 14-6: u u).
    m.reset(ResetKind::Mclr);
    assert_eq!(m.status(), PD | C | DC | Z);
}

#[test]
fn mclr_pin_while_sleeping_is_the_sleep_kind() {
    let mut m = chip(&[Bsf { f: 3, b: 0 }, Sleep, Nop]);
    steps(&mut m, 1);
    let c = m.cycle();
    m.run_until(c + 1);
    assert!(m.is_asleep());
    assert_eq!(m.status(), TO | C);
    m.mclr_reset();
    assert!(!m.is_asleep());
    assert_eq!(m.pc(), 0);
    assert_eq!(m.status(), TO | C, "0001 0uuu");
    // Awake: mclr_reset() is the normal-operation kind, TO/PD kept.
    let mut m = chip(&[Nop]);
    m.poke(addr::STATUS, TO | Z | RP0);
    m.mclr_reset();
    assert_eq!(m.status(), TO | Z);
}

#[test]
fn power_on_reset_from_a_dirty_state() {
    let mut m = dirty_chip(0xE7);
    m.reset(ResetKind::PowerOn);
    check_rows(&m, POR, "POR after running");
    assert_eq!(m.status() & (TO | PD), TO | PD);
    assert_eq!(
        m.peek(addr::PCON) & 0x02,
        0,
        "PCON.POR = 0 after a power-on reset"
    );
    assert_eq!(m.pc(), 0);
    assert_eq!(m.stack_depth(), 0);
}

#[test]
fn execution_restarts_at_0_after_reset_with_ram_kept() {
    // 0: incf 0x30,f; 1: goto 0
    let mut m = chip(&[Incf { f: 0x30, d: F }, Goto { k: 0 }]);
    let c = m.cycle();
    m.run_until(c + 30); // 10 iterations of 3 cycles
    assert_eq!(m.peek(0x30), 10);
    m.reset(ResetKind::Mclr);
    assert_eq!(m.pc(), 0);
    let c = m.cycle();
    assert_eq!(step(&mut m), 1);
    assert_eq!(m.peek(0x30), 11);
    assert_eq!(m.cycle(), c + 1, "the cycle counter keeps running");
}

#[test]
fn mclr_keeps_the_uuuu_registers_of_table_14_7() {
    // TMR0, PORTB's latch, TMR1L, CCPR1L, ADRESH: uuuu uuuu on MCLR.
    let mut m = chip(&[Nop]);
    m.poke(addr::OPTION_REG, 0x00);
    m.poke(addr::TMR0, 0x42);
    m.poke(addr::PORTB, 0x5A);
    m.poke(addr::TMR1L, 0x11);
    m.poke(addr::CCPR1L, 0x22);
    m.poke(addr::ADRESH, 0x33);
    m.poke(addr::ADRESL, 0x44);
    m.reset(ResetKind::Mclr);
    assert_eq!(m.peek(addr::OPTION_REG), 0xFF);
    assert_eq!(m.peek(addr::TMR0), 0x42);
    assert_eq!(m.peek(addr::TMR1L), 0x11);
    assert_eq!(m.peek(addr::CCPR1L), 0x22);
    assert_eq!(m.peek(addr::ADRESH), 0x33);
    assert_eq!(m.peek(addr::ADRESL), 0x44);
    // The PORTB latch shows on the pins once TRISB makes them outputs.
    assert_eq!(m.peek(addr::TRISB), 0xFF);
    m.poke(addr::TRISB, 0x00);
    assert_eq!(m.peek(addr::PORTB), 0x5A);
    // TMR2, unlike the others, is 0000 0000 on MCLR.
    m.poke(addr::TMR2, 0x21);
    m.reset(ResetKind::Mclr);
    assert_eq!(m.peek(addr::TMR2), 0x00, "TMR2 0000 0000 on MCLR");
}
