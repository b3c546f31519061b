//! The PIC16F87XA family (`part.rs`): each part's RAM map, flash
//! wrap-around, EEPROM size and pins through the chip, and the loader's
//! refusal of code past a smaller part's flash.
use crate::util::*;
use picsim_emulator::image::Image;
use picsim_emulator::isa::{encode, Dest, Insn};
use picsim_emulator::loader::{load_hex, load_hex_for};
use picsim_emulator::part::{Part, PARTS};
use picsim_emulator::pins::{Pin, Port};
use picsim_emulator::sfr::addr;
use picsim_emulator::{Mcu, McuOptions};

fn chip_for(part: Part, insns: &[Insn]) -> Mcu {
    let mut img = Image::default();
    for (i, &insn) in insns.iter().enumerate() {
        img.program[i] = Some(encode(insn));
    }
    img.config = Some(CFG_HS_NOWDT);
    Mcu::new(
        &img,
        McuOptions {
            part,
            ..McuOptions::default()
        },
    )
}

/// The same program on every part: it writes a marker through FSR/INDF
/// into 0x120 (bank 2), 0x1A0 (bank 3), 0x110 and 0xF5, then reads them
/// back into 0x21..0x24 in bank 0.
fn ram_probe(part: Part) -> Mcu {
    let mut p = vec![Insn::Bsf { f: 0x03, b: 7 }]; // IRP = 1
    let put = |p: &mut Vec<Insn>, fsr: u8, k: u8| {
        p.push(Insn::Movlw { k: fsr });
        p.push(Insn::Movwf { f: 0x04 });
        p.push(Insn::Movlw { k });
        p.push(Insn::Movwf { f: 0x00 });
    };
    put(&mut p, 0x20, 0x11); // 0x120
    put(&mut p, 0xA0, 0x22); // 0x1A0
    put(&mut p, 0x10, 0x33); // 0x110
    p.push(Insn::Bcf { f: 0x03, b: 7 });
    put(&mut p, 0xF5, 0x44); // 0x0F5
    p.push(Insn::Bsf { f: 0x03, b: 7 });
    for (i, fsr) in [0x20u8, 0xA0, 0x10].iter().enumerate() {
        p.push(Insn::Movlw { k: *fsr });
        p.push(Insn::Movwf { f: 0x04 });
        p.push(Insn::Movf {
            f: 0x00,
            d: Dest::W,
        });
        p.push(Insn::Movwf { f: 0x40 + i as u8 });
    }
    p.push(Insn::Movf {
        f: 0x75,
        d: Dest::W,
    });
    p.push(Insn::Movwf { f: 0x43 });
    p.push(Insn::Sleep);
    let mut m = chip_for(part, &p);
    m.run_until(200);
    m
}

#[test]
fn the_same_program_sees_each_parts_ram_map() {
    // 368-byte parts: 0x120, 0x1A0, 0x110 are their own RAM, 0xF5 is common
    // RAM (= 0x75). 192-byte parts: 0x120 is 0x20, 0x1A0 is 0xA0, 0x110
    // is unimplemented (reads 0), 0xF5 is not 0x75.
    for d in &PARTS {
        let m = ram_probe(d.part);
        let got = [m.peek(0x40), m.peek(0x41), m.peek(0x42), m.peek(0x43)];
        if d.ram_bytes == 368 {
            assert_eq!(got, [0x11, 0x22, 0x33, 0x44], "{}", d.name);
            assert_eq!(m.peek(0x20), 0, "{}", d.name);
        } else {
            assert_eq!(got, [0x11, 0x22, 0x00, 0x00], "{}", d.name);
            assert_eq!(m.peek(0x20), 0x11, "{}: 0x120 is 0x20", d.name);
            assert_eq!(m.peek(0xA0), 0x22, "{}: 0x1A0 is 0xA0", d.name);
            assert_eq!(m.peek(0xF5), 0x44, "{}", d.name);
            assert!(m.unimplemented(0x110));
        }
    }
}

#[test]
fn the_28_pin_parts_have_no_portd_porte() {
    for d in &PARTS {
        let mut m = chip_for(d.part, &[]);
        m.write(addr::TRISD, 0x00);
        m.write(addr::PORTD, 0xA5);
        m.write(addr::TRISE, 0x00);
        m.write(addr::PORTE, 0x05);
        let rd0 = Pin::new(Port::D, 0).unwrap();
        if d.pins == 40 {
            assert_eq!(m.read(addr::PORTD), 0xA5, "{}", d.name);
            assert_eq!(m.pin_driven(rd0), Some(true));
            assert_eq!(m.peek(addr::TRISE) & 0x07, 0x00);
        } else {
            assert_eq!(m.read(addr::PORTD), 0x00, "{}", d.name);
            assert_eq!(m.read(addr::TRISD), 0x00, "{}", d.name);
            assert_eq!(m.read(addr::TRISE), 0x00, "{}", d.name);
            assert_eq!(m.pin_driven(rd0), None, "{}: no RD0 driver", d.name);
            assert!(m.unimplemented(addr::PORTE));
        }
    }
}

#[test]
fn a_4k_part_wraps_the_pc_at_0x1000() {
    // goto 0x0FFF; at 0x0FFF: incf 0x20; then the PC is 0x1000, which is
    // 0x0000 again on a 4K part (goto 0x0FFF) and erased flash on an 8K
    // one (addlw 0xFF runs on).
    let mut img = Image::default();
    img.program[0] = Some(encode(Insn::Goto { k: 0x7FF }));
    img.program[0x7FF] = Some(encode(Insn::Bsf { f: 0x0A, b: 3 })); // PCLATH = 0x08
    img.program[0x800] = Some(encode(Insn::Goto { k: 0x7FF })); // -> 0x0FFF
    img.program[0xFFF] = Some(encode(Insn::Incf {
        f: 0x20,
        d: Dest::F,
    }));
    img.config = Some(CFG_HS_NOWDT);
    let run = |part| {
        let mut m = Mcu::new(
            &img,
            McuOptions {
                part,
                ..McuOptions::default()
            },
        );
        m.run_until(100);
        m.peek(0x20)
    };
    // 4K: 0x0FFF, wrap to 0x0000 (goto 0x7FF with PCLATH<3> = 1 -> 0x0FFF
    // again), so 0x20 keeps counting; 8K: once.
    assert!(run(Part::Pic16f873a) > 10);
    assert!(run(Part::Pic16f874a) > 10);
    assert_eq!(run(Part::Pic16f876a), 1);
    assert_eq!(run(Part::Pic16f877a), 1);
}

#[test]
fn a_128_byte_eeprom_ignores_eeadr_bit_7() {
    let mut img = Image::default();
    img.eeprom[0x05] = Some(0x5A);
    img.config = Some(CFG_HS_NOWDT);
    for (part, want) in [(Part::Pic16f873a, 0x5A), (Part::Pic16f877a, 0xFF)] {
        let mut m = Mcu::new(
            &img,
            McuOptions {
                part,
                ..McuOptions::default()
            },
        );
        m.write(addr::EEADR, 0x85);
        m.write(addr::EECON1, 0x01); // RD
        assert_eq!(m.peek(addr::EEDATA), want, "{part}");
    }
}

#[test]
fn the_loader_refuses_code_past_a_smaller_parts_flash() {
    // One word at 0x1000 (byte address 0x2000), on line 2.
    let hex = ":020000040000FA\n:022000000030AE\n:00000001FF\n";
    assert!(load_hex("big.hex", hex).is_ok());
    assert!(load_hex_for("big.hex", hex, Part::Pic16f876a).is_ok());
    let e = load_hex_for("big.hex", hex, Part::Pic16f873a).unwrap_err();
    assert_eq!(
        e.to_string(),
        "big.hex:2: program word 0x1000 is past the PIC16F873A's flash (4096 words, 0x0000-0x0fff)"
    );
    // EEPROM byte 0x80 (word 0x2180, byte address 0x4300).
    let ee = ":020000040000FA\n:02430000AA0011\n:00000001FF\n";
    assert!(load_hex_for("ee.hex", ee, Part::Pic16f876a).is_ok());
    let e = load_hex_for("ee.hex", ee, Part::Pic16f874a).unwrap_err();
    assert!(
        e.to_string().starts_with(
            "ee.hex:2: EEPROM byte 0x80 (word 0x2180) is past the PIC16F874A's 128-byte"
        ),
        "{e}"
    );
}

#[test]
fn four_k_parts_protect_the_4k_column_of_wrt() {
    use picsim_emulator::config::WriteProtect as W;
    assert_eq!(Part::Pic16f873a.first_writable(W::FirstHalf), 0x800);
    assert_eq!(Part::Pic16f874a.first_writable(W::FirstQuarter), 0x400);
    assert_eq!(Part::Pic16f876a.first_writable(W::FirstHalf), 0x1000);
    assert_eq!(Part::Pic16f873a.first_writable(W::First256), 0x100);
}
