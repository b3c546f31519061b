//! Outputs, report, warnings and picsim extensions of the assembler.

use std::path::Path;

use picsim_emulator::image::SymbolKind;
use picsim_firmware_asm::asm::{
    assemble_file, assemble_str, to_elf, to_hex, AsmOptions, HexFormat, Severity, SimKind,
    StackDepth,
};

fn corpus(name: &str) -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("tests/corpus")
        .join(name)
}

/// Assemble a snippet; an `end` is appended when it has none (gpasm:
/// Error 125 without it).
fn asm(src: &str) -> picsim_firmware_asm::asm::Assembly {
    assemble_str("t.asm", &with_end(src), &AsmOptions::default()).unwrap_or_else(|e| panic!("{e}"))
}

fn with_end(src: &str) -> String {
    if src.lines().any(|l| l.trim().eq_ignore_ascii_case("end")) {
        src.to_string()
    } else {
        format!("{src}\n\tend\n")
    }
}

#[test]
fn sim_directives_are_returned_not_assembled() {
    let a = assemble_file(&corpus("c25_sim.asm"), &AsmOptions::default()).unwrap();
    let got: Vec<(SimKind, u32, &str)> = a
        .asserts
        .iter()
        .map(|d| (d.kind, d.address, d.text.as_str()))
        .collect();
    assert_eq!(
        got,
        vec![
            (SimKind::Assert, 1, "w == 5"),
            (SimKind::Sim, 2, "trace on"),
            (SimKind::Assert, 2, "w == 6"),
        ]
    );
    assert_eq!(a.asserts[0].line, 5);
    assert_eq!(a.image.words_used(), 3);
}

#[test]
fn report_counts_hand_checked_program() {
    let src = "\tcblock 0x20\n\ta, b:3\n\tendc\n\tcblock 0xA0\n\tc:2\n\tendc\n\tcblock 0x110\n\td\n\tendc\n\
               \tcblock 0x7E\n\te:2\n\tendc\n\tcblock 0x0C\n\tsfr1\n\tendc\n\
               \tcblock 0x1FE\n\tmirror\n\tendc\n\tcblock 0x16E\n\tb2:4\n\tendc\n\
               \torg 0\n\tnop\n\tnop\n\torg 0x800\n\tnop\n\torg 0x1FFE\n\tnop\n\tnop\n\tnop\n\
               \torg 0x2100\n\tde 1, 2, 3\n";
    // 0x1FFE, 0x1FFF are page 3; the third nop would be at 0x2000 (an ID
    // location) -- allowed, it is part of the chip.
    let a = asm(src);
    let r = &a.report;
    assert_eq!(r.page_words, [2, 1, 0, 2]);
    assert_eq!(r.program_words, 5);
    // 0x0C is an SFR; 0x1FE mirrors 0x7E (already counted); 0x16E-0x171 is
    // two bank-2 bytes and the shared 0x70, 0x71.
    assert_eq!(r.ram_bank_bytes, [8, 2, 3, 0]);
    assert_eq!(r.ram_bytes, 13);
    assert_eq!(r.eeprom_bytes, 3);
    assert_eq!(a.image.idlocs[0], Some(0));
    let text = r.to_string();
    assert!(text.contains("Program memory: 5 of 8192 words"), "{text}");
    assert!(text.contains("bank 1: 2 of 80 bytes"), "{text}");
    assert!(text.contains("EEPROM: 3 of 256 bytes"), "{text}");
}

#[test]
fn stack_depth_of_known_programs() {
    let a = assemble_file(&corpus("c26_stack.asm"), &AsmOptions::default()).unwrap();
    assert_eq!(a.report.main_depth, StackDepth::Bounded(3));
    assert_eq!(a.report.isr_depth, StackDepth::Bounded(2));
    assert_eq!(a.report.stack_depth, StackDepth::Bounded(5));
    assert!(!a.report.stack_overflows());

    // No interrupt code, one level.
    let a = asm("\torg 0\n\tcall s\n\tgoto $\ns\treturn\n");
    assert_eq!(a.report.main_depth, StackDepth::Bounded(1));
    assert_eq!(a.report.isr_depth, StackDepth::Bounded(0));

    // Skips take both paths; the deepest branch counts.
    let a = asm(
        "\torg 0\n\tbtfsc 3,2\n\tcall a\n\tcall b2\n\tgoto $\na\treturn\nb2\tcall a\n\treturn\n",
    );
    assert_eq!(a.report.main_depth, StackDepth::Bounded(2));

    // 9 nested calls: more than the 8 levels.
    let a = assemble_file(&corpus("stack_nesting.asm"), &AsmOptions::default()).unwrap();
    assert_eq!(a.report.main_depth, StackDepth::Bounded(9));
    // Its code runs from 0 straight through 0x0004: no interrupt routine.
    assert_eq!(a.report.isr_depth, StackDepth::Bounded(0));
    assert_eq!(a.report.stack_depth, StackDepth::Bounded(9));
    assert!(a.report.stack_overflows());

    // Code at 0x0004 that the reset code jumps over, in a program that
    // never sets GIE (no INTCON write but BCF/CLRF, no RETFIE): no
    // interrupt can come, so no interrupt level (#22 point 15).
    let quiet =
        "\torg 0\n\tgoto main\n\torg 4\n\tcall s\n\tgoto $\nmain\tbcf 0x0B,7\nloop\tgoto loop\ns\treturn\n";
    let a = asm(quiet);
    assert_eq!(a.report.isr_depth, StackDepth::Bounded(0));
    assert!(a.report.to_string().contains("interrupt 0"), "{}", a.report);
    // The same with `bsf INTCON,GIE` (bank 1's mirror 0x8B) somewhere: the
    // code at 0x0004 is an interrupt routine.
    let a = asm(&quiet.replace("loop\t", "\tbsf 0x8B,7\nloop\t"));
    assert_eq!(a.report.isr_depth, StackDepth::Bounded(2));
    // movwf INTCON enables them too.
    let a = asm(&quiet.replace("loop\t", "\tmovwf 0x0B\nloop\t"));
    assert_eq!(a.report.isr_depth, StackDepth::Bounded(2));

    // timer0_int: ISR without calls (1 level), main without calls.
    let a = assemble_file(&corpus("timer0_int.asm"), &AsmOptions::default()).unwrap();
    assert_eq!(a.report.stack_depth, StackDepth::Bounded(1));
}

#[test]
fn recursion_is_unbounded() {
    let a = asm("\torg 0\n\tcall r\n\tgoto $\nr\tdecfsz 0x20,f\n\tcall r\n\treturn\n");
    assert_eq!(a.report.main_depth, StackDepth::Unbounded);
    assert!(a.report.stack_overflows());
    assert!(a.report.to_string().contains("unbounded"));
    // Mutual recursion through the interrupt routine.
    let a = asm("\torg 0\n\tgoto $\n\torg 4\n\tcall p\n\tretfie\np\tcall q\n\treturn\nq\tcall p\n\treturn\n");
    assert_eq!(a.report.isr_depth, StackDepth::Unbounded);
    assert_eq!(a.report.main_depth, StackDepth::Bounded(0));
}

#[test]
fn far_calls_use_the_assembled_target() {
    // call to page 1 from page 0: the word holds only 11 bits, the report
    // uses the full address the source gave.
    let a = asm("\terrorlevel -306\n\torg 0\n\tpagesel f\n\tcall f\n\tgoto $\n\torg 0x800\nf\tcall g\n\treturn\ng\treturn\n");
    assert_eq!(a.report.main_depth, StackDepth::Bounded(2));
    assert_eq!(a.branch_targets[0], (2, 0x800));
}

#[test]
fn line_table_maps_words_to_source_lines_through_includes_and_macros() {
    let mut opts = AsmOptions::default();
    opts.files.insert(
        "defs.inc".into(),
        "twice macro\n    nop\n    nop\n    endm\n".into(),
    );
    let src = "    include \"defs.inc\"\n    org 0\nstart:\n    clrw\n    twice\n    goto start\n    end\n";
    let a = assemble_str("main.asm", &with_end(src), &opts).unwrap();
    let img = &a.image;
    assert_eq!(img.source_of(0), Some(("main.asm", 4)));
    // Macro bodies map to the line inside the macro definition.
    assert_eq!(img.source_of(1), Some(("defs.inc", 2)));
    assert_eq!(img.source_of(2), Some(("defs.inc", 3)));
    assert_eq!(img.source_of(3), Some(("main.asm", 6)));
    assert_eq!(img.source_of(4), None);
    assert_eq!(img.addrs_of_line("main.asm", 6), vec![3]);
    let back = picsim_emulator::loader::load_bytes("m.elf", &to_elf(img)).unwrap();
    assert_eq!(back.source_of(2), Some(("defs.inc", 3)));
}

#[test]
fn elf_layout_and_loader_round_trip() {
    let a = assemble_file(&corpus("c20_de.asm"), &AsmOptions::default()).unwrap();
    let elf = to_elf(&a.image);
    assert_eq!(&elf[..6], b"\x7FELF\x01\x01");
    assert_eq!(u16::from_le_bytes([elf[16], elf[17]]), 2); // ET_EXEC
    assert_eq!(u16::from_le_bytes([elf[18], elf[19]]), 204); // EM_MCHP_PIC
    let phnum = u16::from_le_bytes([elf[44], elf[45]]);
    assert_eq!(phnum, 3); // program word, EEPROM run, EEPROM byte 0x78
                          // Second segment: EEPROM at byte 0x4200.
    let ph = 52 + 32;
    let vaddr = u32::from_le_bytes(elf[ph + 8..ph + 12].try_into().unwrap());
    let size = u32::from_le_bytes(elf[ph + 16..ph + 20].try_into().unwrap());
    assert_eq!((vaddr, size), (0x4200, 22));

    for name in [
        "c22_isr.asm",
        "c17_config_idlocs.asm",
        "c20_de.asm",
        "c08_cblock.asm",
    ] {
        let a = assemble_file(&corpus(name), &AsmOptions::default()).unwrap();
        let back = picsim_emulator::loader::load_bytes(name, &to_elf(&a.image)).unwrap();
        assert_eq!(back.program, a.image.program, "{name}");
        assert_eq!(back.idlocs, a.image.idlocs, "{name}");
        assert_eq!(back.config, a.image.config, "{name}");
        assert_eq!(back.eeprom, a.image.eeprom, "{name}");
        let mut s1 = back.symbols.clone();
        let mut s2 = a.image.symbols.clone();
        s1.sort();
        s2.sort();
        assert_eq!(s1, s2, "{name}");
        assert_eq!(back.files, a.image.files, "{name}");
        assert_eq!(back.lines, a.image.lines, "{name}");
        // And the HEX loads to the same image.
        let h =
            picsim_emulator::loader::load_hex(name, &to_hex(&a.image, HexFormat::Inhx32)).unwrap();
        assert_eq!(h.program, a.image.program);
        assert_eq!(h.eeprom, a.image.eeprom);
    }
}

#[test]
fn symbols_have_kinds() {
    let a = assemble_file(&corpus("c22_isr.asm"), &AsmOptions::default()).unwrap();
    let init = a.image.symbol("init").unwrap();
    assert_eq!((init.kind, init.value), (SymbolKind::Code, 0x13));
    let s = a.image.symbol("s_tmp").unwrap();
    assert_eq!((s.kind, s.value), (SymbolKind::Data, 0x71));
    assert_eq!(a.image.symbol("STATUS").unwrap().value, 3);
    assert_eq!(a.image.config, Some(0x3F72));
}

#[test]
fn warnings_carry_gpasm_numbers_and_errorlevel_filters_them() {
    let a = asm("\tmovf 0xA0, w\n\taddwf 0x20\n");
    let codes: Vec<(Option<u16>, usize, usize)> =
        a.warnings.iter().map(|d| (d.code, d.line, d.col)).collect();
    assert_eq!(codes, vec![(Some(302), 1, 7), (Some(305), 2, 2)]);
    assert!(a.warnings.iter().all(|d| d.severity == Severity::Message));
    assert_eq!(
        a.warnings[1].to_string(),
        "t.asm:2:2: message: [305] Using default destination of 1 (file)."
    );
    let a = asm("\terrorlevel -302\n\tmovf 0xA0, w\n\taddwf 0x20\n");
    assert_eq!(
        a.warnings.iter().map(|d| d.code).collect::<Vec<_>>(),
        vec![Some(305)]
    );
    let a = asm("\terrorlevel 1\n\tmovf 0xA0, w\n\taddwf 0x20\n");
    assert!(a.warnings.is_empty());
    let a = asm("\terrorlevel -302\n\terrorlevel +302\n\tmovf 0xA0, w\n");
    assert_eq!(a.warnings.len(), 1);
}

#[test]
fn messg_is_collected() {
    let a = asm("\tmessg \"hello\"\n\tnop\n");
    assert_eq!(a.messages, vec!["hello".to_string()]);
    assert_eq!(a.warnings[0].code, Some(301));
}

#[test]
fn include_dirs_and_virtual_files() {
    let dir = std::env::temp_dir().join(format!("picsim-asm-inc-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join("k.inc"), "KVAL equ 0x33\n").unwrap();
    let opts = AsmOptions {
        include_dirs: vec![dir.clone()],
        ..Default::default()
    };
    let a = assemble_str("t.asm", "\t#include <k.inc>\n\tmovlw KVAL\n\tend\n", &opts).unwrap();
    assert_eq!(a.image.program[0], Some(0x3033));
    std::fs::remove_dir_all(&dir).unwrap();

    let mut opts = AsmOptions::default();
    opts.files.insert("lib/v.inc".into(), "VV equ 7\n".into());
    let a = assemble_str(
        "lib/main.asm",
        "\t#include \"v.inc\"\n\tretlw VV\n\tend\n",
        &opts,
    )
    .unwrap();
    assert_eq!(a.image.program[0], Some(0x3407));
}

#[test]
fn builtin_header_matches_gputils_symbols() {
    // Names and values of gputils' p16f877a.inc (facts, extracted once into
    // the corpus) must all be defined, with the same values, by the header
    // generated from the emulator's tables.
    let facts = std::fs::read_to_string(corpus("p16f877a_gputils_symbols.txt")).unwrap();
    let mut src = String::from("\t#include <p16f877a.inc>\n");
    let mut expect = Vec::new();
    for l in facts.lines() {
        let (name, v) = l.split_once(' ').unwrap();
        expect.push((name.to_string(), u32::from_str_radix(v, 16).unwrap()));
    }
    src.push_str("\tend\n");
    let a = asm(&src);
    assert!(expect.len() > 300);
    for (name, v) in &expect {
        let s = a
            .image
            .symbol(name)
            .unwrap_or_else(|| panic!("{name} missing"));
        assert_eq!(s.value, *v, "{name}");
    }
    // And nothing else, and no processor-mismatch message.
    assert_eq!(a.image.symbols.len(), expect.len());
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
    assert!(a.messages.is_empty(), "{:?}", a.messages);
}

#[test]
fn listing_shows_addresses_words_and_source() {
    let a = asm("\torg 0x10\nstart\tmovlw 0x12\n\tdt 1, 2, 3, 4\nK\tequ 5\n\tend\n");
    let l = &a.listing();
    assert!(
        l.contains("0010   3012           00002 start\tmovlw 0x12"),
        "{l}"
    );
    assert!(
        l.contains("0011   3401 3402 3403 00003 \tdt 1, 2, 3, 4"),
        "{l}"
    );
    assert!(l.contains("       3404"), "{l}");
    assert!(l.contains("  00000005            00004 K\tequ 5"), "{l}");
    assert!(l.contains("start"), "{l}");
    assert!(l.contains("Program Memory Words Used:     5"), "{l}");
    assert!(l.contains("Stack: 0 of 8 levels"), "{l}");
}

#[test]
fn hex_formats_differ_only_in_the_extended_address_record() {
    let a = asm("\torg 0\n\tnop\n\t__config 0x3F72\n");
    assert_eq!(
        to_hex(&a.image, HexFormat::Inhx32),
        ":020000040000FA\n:020000000000FE\n:02400E00723FFF\n:00000001FF\n"
    );
    assert_eq!(
        to_hex(&a.image, HexFormat::Inhx8m),
        ":020000000000FE\n:02400E00723FFF\n:00000001FF\n"
    );
}

#[test]
fn define_and_macro_corner_cases() {
    let a = asm(
        "#define N 3\n#define ADD(a,b) a+b\nM\tmacro x\n\tretlw ADD(x, N)\n\tendm\n\tM 1\n\tM N\n",
    );
    assert_eq!(a.image.program[0], Some(0x3404));
    assert_eq!(a.image.program[1], Some(0x3406));
    // `local` labels are distinct per expansion.
    let a = asm("W8\tmacro\n\tlocal l\nl\tgoto l\n\tendm\n\tW8\n\tW8\n");
    assert_eq!(a.image.program[0], Some(0x2800));
    assert_eq!(a.image.program[1], Some(0x2801));
}

#[test]
fn errors_write_nothing_and_success_writes_everything() {
    use picsim_firmware_asm::asm::{assemble_to_files, BuildError, OutputSet};
    let dir = std::env::temp_dir().join(format!("picsim-asm-out-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let out = OutputSet {
        hex: Some((dir.join("p.hex"), HexFormat::Inhx32)),
        lst: Some(dir.join("p.lst")),
        elf: Some(dir.join("p.elf")),
        report: Some(dir.join("p.rpt")),
        sym: Some(dir.join("p.sym")),
    };
    let src = dir.join("p.asm");
    std::fs::write(&src, "\torg 0\n\tmovlw (1 +\n").unwrap();
    std::fs::write(dir.join("p.hex"), "old").unwrap();
    match assemble_to_files(&src, &AsmOptions::default(), &out) {
        Err(BuildError::Asm(e)) => assert_eq!((e.line, e.code), (2, Some(1102))),
        other => panic!("{other:?}"),
    }
    // The old HEX is untouched, nothing else exists, no temporaries are left.
    assert_eq!(std::fs::read_to_string(dir.join("p.hex")).unwrap(), "old");
    let names: Vec<String> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(names.len(), 2, "{names:?}");

    std::fs::write(&src, "\torg 0\nl\tgoto l\n\tend\n").unwrap();
    let a = assemble_to_files(&src, &AsmOptions::default(), &out).unwrap();
    assert_eq!(
        std::fs::read_to_string(dir.join("p.hex")).unwrap(),
        to_hex(&a.image, HexFormat::Inhx32)
    );
    assert_eq!(std::fs::read(dir.join("p.elf")).unwrap(), to_elf(&a.image));
    assert!(std::fs::read_to_string(dir.join("p.lst"))
        .unwrap()
        .contains("2800"));
    assert!(std::fs::read_to_string(dir.join("p.sym"))
        .unwrap()
        .contains("l "));
    assert!(std::fs::read_to_string(dir.join("p.rpt"))
        .unwrap()
        .contains("1 of 8192"));

    // An unwritable output: nothing is replaced.
    let bad = OutputSet {
        hex: Some((dir.join("p.hex"), HexFormat::Inhx8m)),
        lst: Some(dir.join("no/such/dir/p.lst")),
        ..OutputSet::default()
    };
    let before = std::fs::read_to_string(dir.join("p.hex")).unwrap();
    assert!(matches!(
        assemble_to_files(&src, &AsmOptions::default(), &bad),
        Err(BuildError::Io(_))
    ));
    assert_eq!(std::fs::read_to_string(dir.join("p.hex")).unwrap(), before);
    let names = std::fs::read_dir(&dir).unwrap().count();
    assert_eq!(names, 6);
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn command_line_defines() {
    let opts = AsmOptions {
        defines: vec![
            ("SPEED".into(), "7".into()),
            ("DEBUG".into(), String::new()),
        ],
        ..Default::default()
    };
    let src = "\tifdef DEBUG\n\tmovlw SPEED\n\telse\n\tsleep\n\tendif\n\tifdef NDEBUG\n\tsleep\n\tendif\n";
    let a = assemble_str("t.asm", &with_end(src), &opts).unwrap();
    assert_eq!(a.image.program[0], Some(0x3007));
    assert_eq!(a.image.words_used(), 1);
}

#[test]
fn column_one_warnings_like_gpasm() {
    let a = asm("M\tmacro\n\tnop\n\tendm\nlist p=16f877a\nradix dec\nnop\nM\n#define X 1\nend\n");
    let got: Vec<(Option<u16>, usize, String)> = a
        .warnings
        .iter()
        .map(|d| (d.code, d.line, d.message.clone()))
        .collect();
    assert_eq!(
        got,
        vec![
            (
                Some(205),
                5,
                "Found directive in column 1: \"radix\"".to_string()
            ),
            (
                Some(203),
                6,
                "Found opcode in column 1: \"nop\"".to_string()
            ),
            (
                Some(206),
                7,
                "Found call to macro in column 1: \"M\"".to_string()
            ),
            (
                Some(205),
                9,
                "Found directive in column 1: \"end\"".to_string()
            ),
        ]
    );
    assert_eq!(a.image.words_used(), 2);
}

#[test]
fn listing_includes_expansions_and_honours_nolist() {
    let mut opts = AsmOptions::default();
    opts.files.insert(
        "x.inc".into(),
        "\tnolist\nHIDDEN\tequ 1\n\tlist\nSHOWN\tequ 2\n".into(),
    );
    let src = "\t#include \"x.inc\"\nM\tmacro v\n\tretlw v\n\tendm\n\torg 0\n\tM 7\n\tend\n";
    let a = assemble_str("t.asm", &with_end(src), &opts).unwrap();
    let l = &a.listing();
    assert!(!l.contains("HIDDEN\tequ"), "{l}");
    assert!(
        l.contains("  00000002            00004 SHOWN\tequ 2"),
        "{l}"
    );
    let call = l.find("00006 \tM 7").expect("call line listed");
    let exp = l
        .find("0000   3407           00003 \tretlw 7")
        .expect("expansion listed");
    assert!(call < exp, "{l}");
}
