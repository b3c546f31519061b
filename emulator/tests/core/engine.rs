//! The translator against the interpreter (`emulator/src/jit/`): the same
//! random programs on a chip of each engine, stopped at the same limits
//! (every phase of the programs' loops), must be in the same state at
//! every stop — cycle, PC, W, STATUS, the stack depth, every data address,
//! the warnings. The translator compiles a block at the first start of an
//! instruction here (threshold 1), so nearly everything that can be
//! translated is. The programs mix what the translator handles (plain
//! RAM, bank switches, INDF, STATUS as operand, skips, CALL/RETURN, GOTO
//! with PCLATH changed under it, stack overflow and underflow) with what it
//! leaves to the interpreter at a side exit or a block's end (INDF reaching
//! SFRs, the TMR0 and A/D interrupts, SLEEP woken by the A/D converter),
//! and a flash self-write over code the translator has compiled.

use crate::util::*;
use picsim_emulator::isa::Insn::{self, *};
use picsim_emulator::{Engine, Mcu, McuOptions};
use proptest::prelude::*;

/// Everything compared at a stop.
fn state(m: &Mcu) -> (u64, u16, u8, u8, u8, bool, Vec<u8>, usize) {
    let data = (0..0x200u16).map(|a| m.peek(a)).collect();
    (
        m.cycle(),
        m.pc(),
        m.w(),
        m.status(),
        m.stack_depth(),
        m.is_asleep(),
        data,
        m.warnings().len(),
    )
}

fn file() -> impl Strategy<Value = u8> + Clone {
    prop_oneof![
        4 => 0x20u8..0x24,
        1 => 0x70u8..0x72,
        1 => Just(0x00),
        1 => Just(0x04),
        1 => Just(0x03)
    ]
}

/// One unit of the body (one instruction, or a few that belong together);
/// a GOTO's target is an index into the body, taken modulo its length.
fn unit() -> impl Strategy<Value = Vec<Insn>> {
    let one = prop_oneof![
        20 => file_insn(file()),
        17 => prop_oneof![
            // Banks and IRP.
            (5u8..8).prop_map(|b| Bsf { f: 3, b }),
            (5u8..8).prop_map(|b| Bcf { f: 3, b }),
            any::<u8>().prop_map(|k| Addlw { k }),
            any::<u8>().prop_map(|k| Sublw { k }),
            any::<u8>().prop_map(|k| Andlw { k }),
            any::<u8>().prop_map(|k| Iorlw { k }),
            any::<u8>().prop_map(|k| Xorlw { k }),
            Just(Clrw),
            Just(Nop),
            // FSR targets: RAM in every bank, STATUS, INDF, TMR0, PORTB, PCL
            // is left out (a computed jump into the body's middle is fine, but
            // the random value would leave the program).
            prop::sample::select(vec![
                0x20u8, 0x23, 0xA1, 0x70, 0x03, 0x83, 0x00, 0x01, 0x06, 0x0B
            ])
            .prop_map(|k| Movlw { k }),
            any::<u16>().prop_map(|t| Goto { k: t }),
            Just(Call { k: SUB }),
            Just(Call { k: DEEP }),
            Just(Return),
            // PCLATH's page bit: the next GOTO leaves the page it predicts.
            Just(Bsf { f: 0x0A, b: 3 }),
            Just(Bcf { f: 0x0A, b: 3 }),
        ],
    ];
    prop_oneof![
        20 => one.prop_map(|i| vec![i]),
        // Start a conversion (FRC clock: it runs on in SLEEP) and sleep
        // until its interrupt wakes the chip.
        1 => Just(vec![
            Bcf { f: 3, b: 5 },
            Bcf { f: 3, b: 6 },
            Bsf { f: 0x1F, b: 2 },
            Sleep,
        ]),
    ]
}

/// Where the body's GOTO targets are taken relative to.
const BODY: u16 = 0x40;
const SUB: u16 = 0x10;
/// Nine nested CALLs: the ninth overflows the stack.
const DEEP: u16 = 0x20;

/// The chip: a reset vector that clears PCLATH, an ISR that saves W and
/// STATUS, clears T0IF and ADIF and counts in 0x7F, the subroutines, a
/// set-up (TMR0 on Tcy with its interrupt, the A/D converter on FRC with
/// its interrupt), then the body, looping.
fn program(body: &[Vec<Insn>]) -> picsim_emulator::image::Image {
    let isr = isr_saving(&[
        Bcf { f: 0x03, b: 5 },
        Bcf { f: 0x03, b: 6 },
        Bcf { f: 0x0B, b: 2 },
        Bcf { f: 0x0C, b: 6 },
        Incf { f: 0x7F, d: F },
    ]);
    let sub = [Xorlw { k: 0x3C }, Retlw { k: 0x11 }];
    let mut deep = Vec::new();
    for i in 0..9 {
        deep.push(Call {
            k: DEEP + 2 * (i + 1),
        });
        deep.push(Return);
    }
    deep.push(Incf { f: 0x72, d: F });
    deep.push(Return);
    let setup = [
        Bsf { f: 3, b: 5 },
        Movlw { k: 0x08 }, // OPTION_REG: TMR0 on Tcy, prescaler to the WDT
        Movwf { f: 0x01 },
        Bsf { f: 0x0C, b: 6 }, // PIE1: ADIE
        Bcf { f: 3, b: 5 },
        Movlw { k: 0xC1 }, // ADCON0: FRC, AN0, ADON
        Movwf { f: 0x1F },
        Movlw { k: 0xE0 }, // INTCON: GIE | PEIE | T0IE
        Movwf { f: 0x0B },
    ];
    let flat: Vec<Insn> = body.iter().flatten().copied().collect();
    let start = BODY + setup.len() as u16;
    let mut main = setup.to_vec();
    for insn in &flat {
        main.push(match *insn {
            Goto { k } if k != start => Goto {
                k: start + k % flat.len() as u16,
            },
            i => i,
        });
    }
    main.push(Goto { k: start });
    image_blocks(&[
        (0, &[Clrf { f: 0x0A }, Goto { k: BODY }]),
        (4, &isr),
        (SUB, &sub),
        (DEEP, &deep),
        (BODY, &main),
    ])
}

/// A chip of each engine; the translator's compiles at the first start.
fn pair(image: &picsim_emulator::image::Image) -> (Mcu, Mcu) {
    let mut translated = Mcu::new(image, McuOptions::default());
    translated.set_engine(Engine::Translator);
    translated.set_translation_threshold(1);
    let mut interpreted = Mcu::new(image, McuOptions::default());
    interpreted.set_engine(Engine::Interpreter);
    (translated, interpreted)
}

proptest! {
    #![proptest_config(proptest_config(64))]
    #[test]
    fn translated_and_interpreted_runs_agree_at_every_stop(
        body in proptest::collection::vec(unit(), 1..28)
    ) {
        const STRIDES: [u64; 10] = [1, 2, 3, 5, 8, 13, 21, 34, 55, 89];
        let (mut t, mut i) = pair(&program(&body));
        let mut limit = 0;
        for n in 0..300 {
            limit += STRIDES[n % STRIDES.len()] + (n / STRIDES.len()) as u64 % 3;
            t.run_until(limit);
            i.run_until(limit);
            prop_assert_eq!(state(&t), state(&i), "at limit {}", limit);
        }
        // One long run too, to the same state.
        t.run_until(limit + 20_000);
        i.run_until(limit + 20_000);
        prop_assert_eq!(state(&t), state(&i));
        prop_assert_eq!(t.warnings(), i.warnings());
    }
}

/// A counting loop over plain RAM, INDF and a subroutine.
fn counting_loop() -> Vec<Insn> {
    vec![
        Movlw { k: 0x30 },
        Movwf { f: 0x04 },
        Incf { f: 0x20, d: F },
        Movf { f: 0x20, d: W },
        Movwf { f: 0x00 },
        Incf { f: 0x04, d: F },
        Call { k: 0x10 },
        Btfss { f: 0x04, b: 3 },
        Goto { k: 2 },
        Goto { k: 0 },
    ]
}

#[test]
fn the_translator_compiles_hot_loops_and_gives_the_same_state() {
    let image = image_blocks(&[
        (0, &counting_loop()),
        (0x10, &[Addwf { f: 0x21, d: F }, Return]),
    ]);
    let (mut t, mut i) = pair(&image);
    t.set_translation_threshold(16);
    for limit in [10, 1_000, 100_000, 100_001, 250_007] {
        t.run_until(limit);
        i.run_until(limit);
        assert_eq!(state(&t), state(&i), "at {limit}");
    }
    assert!(t.translated_blocks() >= 1, "the loop was translated");
    assert_eq!(i.translated_blocks(), 0);
    // Observed runs use the interpreter, and agree.
    let mut seen = Count::default();
    t.run_until_with(260_000, &mut seen);
    i.run_until(260_000);
    assert_eq!(state(&t), state(&i));
    assert!(seen.insns > 1000);
}

#[test]
fn a_flash_self_write_drops_the_compiled_blocks() {
    // Loop: count in 0x20 with the literal at 0x101 (movlw 1); after 50
    // turns write the block 0x100..0x103 with movlw 7 and loop on.
    let mut main = vec![
        // 0x00: EEADRH = 1, EEADR = 0 (bank 2)
        Bsf { f: 3, b: 6 },
        Movlw { k: 0x01 },
        Movwf { f: 0x0F },
        Clrf { f: 0x0D },
        Bcf { f: 3, b: 6 },
        Call { k: 0x100 },
        Decfsz { f: 0x22, d: F },
        Goto { k: 0x05 },
    ];
    // 0x08: write the four words (each: EEDATA/EEDATH, EEPGD|WREN, 55/AA, WR).
    for (n, w) in [0x3007u16, 0x07A0, 0x0008, 0x0000].into_iter().enumerate() {
        main.extend([
            Bsf { f: 3, b: 6 },
            Movlw { k: n as u8 },
            Movwf { f: 0x0D }, // EEADR
            Movlw { k: w as u8 },
            Movwf { f: 0x0C }, // EEDATA
            Movlw { k: (w >> 8) as u8 },
            Movwf { f: 0x0E },  // EEDATH
            Bsf { f: 3, b: 5 }, // bank 3
            Movlw { k: 0x84 },
            Movwf { f: 0x0C }, // EECON1: EEPGD | WREN
            Movlw { k: 0x55 },
            Movwf { f: 0x0D },
            Movlw { k: 0xAA },
            Movwf { f: 0x0D },
            Bsf { f: 0x0C, b: 1 }, // WR
            Nop,
            Nop,
            Bcf { f: 3, b: 5 },
            Bcf { f: 3, b: 6 },
        ]);
    }
    let after = main.len() as u16;
    main.extend([Call { k: 0x100 }, Goto { k: after }]);
    // 0x100: movlw 1; addwf 0x20,F; return; nop
    let sub = [Movlw { k: 1 }, Addwf { f: 0x20, d: F }, Return, Nop];
    let (mut t, mut i) = pair(&image_blocks(&[(0, &main), (0x100, &sub)]));
    t.poke(0x22, 50);
    i.poke(0x22, 50);
    let mut limit = 0;
    for _ in 0..40 {
        limit += 7_919;
        t.run_until(limit);
        i.run_until(limit);
        assert_eq!(state(&t), state(&i), "at {limit}");
    }
    assert_eq!(t.program_word(0x100), 0x3007, "the block was rewritten");
    // The rewritten subroutine runs: +7 a turn of 8 cycles (CALL, MOVLW,
    // ADDWF, RETURN, GOTO), also where its old block was compiled.
    let v = t.peek(0x20);
    t.run_until(limit + 80);
    i.run_until(limit + 80);
    assert_eq!(t.peek(0x20).wrapping_sub(v), 70);
    assert_eq!(state(&t), state(&i));
    assert!(t.translated_blocks() >= 1);
}

proptest! {
    #![proptest_config(proptest_config(48))]
    /// Any program words at all (every SFR, reserved words, OPTION, TRIS,
    /// computed jumps through PCL): the two engines agree.
    #[test]
    fn any_words_run_alike_on_both_engines(
        words in proptest::collection::vec(0u16..0x4000, 8..96)
    ) {
        let mut image = picsim_emulator::image::Image::default();
        for (i, w) in words.iter().enumerate() {
            image.program[i] = Some(*w);
        }
        image.config = Some(CFG);
        let (mut t, mut i) = pair(&image);
        let mut limit = 0;
        for n in 0..60u64 {
            limit += 1 + n * 7 % 97;
            t.run_until(limit);
            i.run_until(limit);
            prop_assert_eq!(state(&t), state(&i), "at limit {}", limit);
        }
    }
}
