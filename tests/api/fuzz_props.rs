//! Short property-test versions of the fuzz targets in fuzz/ (see the
//! README's "Fuzzing" section): the HEX and ELF loaders, the assembler, the
//! maze and board parsers and the core never panic on arbitrary input, and
//! their errors name the input.

use picsim_emulator::image::Image;
use picsim_emulator::loader::{load_bytes, load_elf, load_hex};
use picsim_emulator::{Mcu, McuOptions};
use picsim_firmware_asm::asm::{assemble_str, AsmOptions};
use picsim_peripherals::{Board, Maze};
use proptest::prelude::*;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

/// One HEX-looking line: a record with random fields (sometimes valid).
fn hex_line() -> impl Strategy<Value = String> {
    (
        0u8..=20,
        any::<u16>(),
        prop_oneof![Just(0u8), Just(1), Just(2), Just(4), any::<u8>()],
        prop::collection::vec(any::<u8>(), 0..20),
        any::<bool>(),
        "[0-9A-Fa-fG: ]{0,6}",
    )
        .prop_map(|(n, addr, kind, data, fix_sum, junk)| {
            let mut b = vec![n, (addr >> 8) as u8, addr as u8, kind];
            b.extend_from_slice(&data);
            let sum = b.iter().fold(0u8, |s, x| s.wrapping_add(*x)).wrapping_neg();
            if fix_sum {
                b.push(sum);
            }
            let hex: String = b.iter().map(|x| format!("{x:02X}")).collect();
            format!(":{hex}{junk}")
        })
}

proptest! {
    #![proptest_config(config(3000))]

    #[test]
    fn hex_loader_never_panics(lines in prop::collection::vec(hex_line(), 0..8), eof in any::<bool>()) {
        let mut text = lines.join("\n");
        if eof {
            text.push_str("\n:00000001FF\n");
        }
        if let Err(e) = load_hex("p.hex", &text) {
            prop_assert!(e.to_string().starts_with("p.hex"), "{}", e);
        }
    }

    #[test]
    fn load_bytes_never_panics(bytes in prop::collection::vec(any::<u8>(), 0..200)) {
        if let Err(e) = load_bytes("p.bin", &bytes) {
            prop_assert!(e.to_string().starts_with("p.bin"), "{}", e);
        }
    }

    #[test]
    fn elf_loader_never_panics_on_mutated_images(
        muts in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let mut elf = include_bytes!("../../fuzz/corpus/elf/alu_flags.elf").to_vec();
        for (i, v) in muts {
            let k = i.index(elf.len());
            elf[k] = v;
        }
        if truncate {
            elf.truncate(cut.index(elf.len()));
        }
        if let Err(e) = load_elf("p.elf", &elf) {
            prop_assert!(e.to_string().starts_with("p.elf"), "{}", e);
        }
    }

}

proptest! {
    // Maze validation and the board defaults cost more per case.
    #![proptest_config(config(600))]

    #[test]
    fn maze_parser_never_panics(lines in prop::collection::vec(maze_line(), 0..8)) {
        if let Err(e) = Maze::parse("m.maze", &lines.join("\n")) {
            prop_assert!(e.to_string().starts_with("m.maze"), "{}", e);
        }
    }

    #[test]
    fn board_parser_never_panics(lines in prop::collection::vec(board_line(), 0..8)) {
        if let Err(e) = Board::parse("b.board", &lines.join("\n")) {
            prop_assert!(e.to_string().starts_with("b.board"), "{}", e);
        }
    }
}

fn number() -> impl Strategy<Value = String> {
    prop_oneof![
        (-5000.0f64..5000.0).prop_map(|x| format!("{x:.1}")),
        Just("nan".to_string()),
        Just("inf".to_string()),
        Just("-0".to_string()),
        Just("1e308".to_string()),
        "[a-z0-9.]{0,4}",
    ]
}

fn maze_line() -> impl Strategy<Value = String> {
    (
        prop_oneof![
            Just("size"),
            Just("start"),
            Just("goal"),
            Just("wall"),
            Just("path"),
            Just("#"),
            Just("bogus"),
        ],
        prop::collection::vec(number(), 0..7),
    )
        .prop_map(|(k, nums)| format!("{k} {}", nums.join(" ")))
}

fn board_line() -> impl Strategy<Value = String> {
    let section = prop_oneof![
        Just("wiring"),
        Just("chip"),
        Just("robot"),
        Just("drive"),
        Just("steer"),
        Just("servo"),
        Just("sensor"),
        Just("console"),
        Just("sim"),
        Just("lcd"),
        Just("nosuch"),
    ];
    let key = prop_oneof![
        Just("servo".to_string()),
        Just("baud".to_string()),
        Just("noise_mv".to_string()),
        Just("jitter_ms".to_string()),
        Just("clock_hz".to_string()),
        Just("min_pulse_us".to_string()),
        Just("max_pulse_us".to_string()),
        Just("supply_v".to_string()),
        Just("max_time_s".to_string()),
        "[a-z_]{1,10}",
    ];
    let value = prop_oneof![
        number(),
        Just("RC1".to_string()),
        Just("RB7".to_string()),
        Just("RZ9".to_string()),
        Just("".to_string()),
    ];
    prop_oneof![
        section.prop_map(|s| format!("[{s}]")),
        (key, value).prop_map(|(k, v)| format!("{k} = {v}")),
        "[\\[\\]=# a-z0-9]{0,12}",
    ]
}

fn asm_line() -> impl Strategy<Value = String> {
    let op = prop_oneof![
        Just("movlw".to_string()),
        Just("addwf".to_string()),
        Just("bsf".to_string()),
        Just("goto".to_string()),
        Just("call".to_string()),
        Just("retlw".to_string()),
        Just("org".to_string()),
        Just("equ".to_string()),
        Just("set".to_string()),
        Just("cblock".to_string()),
        Just("endc".to_string()),
        Just("if".to_string()),
        Just("else".to_string()),
        Just("endif".to_string()),
        Just("endw".to_string()),
        Just("macro".to_string()),
        Just("endm".to_string()),
        Just("local".to_string()),
        Just("db".to_string()),
        Just("dt".to_string()),
        Just("da".to_string()),
        Just("fill".to_string()),
        Just("res".to_string()),
        Just("banksel".to_string()),
        Just("pagesel".to_string()),
        Just("__config".to_string()),
        Just("#define".to_string()),
        Just("#ifdef".to_string()),
        Just("radix".to_string()),
        Just("end".to_string()),
        "[a-z]{1,6}",
    ];
    let arg = prop_oneof![
        Just("0x20".to_string()),
        Just("w".to_string()),
        Just("f".to_string()),
        Just("STATUS".to_string()),
        Just("$".to_string()),
        Just("lab".to_string()),
        Just("\"str\"".to_string()),
        Just("1/0".to_string()),
        Just("(1<<40)".to_string()),
        Just("-1".to_string()),
        Just("i < 3".to_string()),
        "[0-9a-z_+*()<>,.]{0,6}",
    ];
    (
        prop_oneof![Just(""), Just("lab"), Just("i"), Just("    ")],
        op,
        prop::collection::vec(arg, 0..3),
    )
        .prop_map(|(label, op, args)| format!("{label} {op} {}", args.join(",")))
}

proptest! {
    // The assembler is not optimised in test builds. No `while`: a loop
    // that never ends costs 65536 iterations (the fuzz target covers it).
    #![proptest_config(config(400))]

    #[test]
    fn assembler_never_panics(lines in prop::collection::vec(asm_line(), 0..10)) {
        let text = lines.join("\n");
        if let Err(e) = assemble_str("p.asm", &text, &AsmOptions::default()) {
            prop_assert!(!e.to_string().is_empty());
        }
    }
}

proptest! {
    #![proptest_config(config(2000))]

    /// Random program words (repeated over the 8K words) with random SFR
    /// writes between slices of a few hundred cycles: no panic, the PC stays
    /// in program memory, the cycle counter grows, the stack depth is at
    /// most 8.
    #[test]
    fn core_never_panics_on_random_images(
        words in prop::collection::vec(0u16..0x4000, 1..64),
        cfg in 0u16..0x4000,
        writes in prop::collection::vec((0u16..0x200, any::<u8>(), 1u64..300), 1..6),
    ) {
        let mut image = Image {
            config: Some(cfg),
            ..Image::default()
        };
        for (a, slot) in image.program.iter_mut().enumerate() {
            *slot = Some(words[a % words.len()]);
        }
        let mut mcu = Mcu::new(&image, McuOptions::default());
        let mut last = 0;
        for (addr, v, n) in writes {
            mcu.write(addr, v);
            let limit = mcu.cycle() + n;
            mcu.run_until(limit);
            prop_assert!(mcu.cycle() >= last);
            last = mcu.cycle();
            prop_assert!(mcu.pc() < 0x2000);
            prop_assert!(mcu.stack_depth() <= 8);
        }
    }
}
