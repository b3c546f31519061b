//! Every error names the gpasm message (number and text) and the exact
//! location (file, line, column).

use picsim_firmware_asm::asm::{assemble_str, AsmError, AsmOptions, Assembly, HexFormat, Severity};

fn fail(src: &str) -> AsmError {
    fail_with(src, &AsmOptions::default())
}

fn warns(src: &str) -> Assembly {
    assemble_str("t.asm", src, &AsmOptions::default()).unwrap_or_else(|e| panic!("{e}\n{src}"))
}

fn fail_with(src: &str, opts: &AsmOptions) -> AsmError {
    match assemble_str("t.asm", src, opts) {
        Ok(_) => panic!("assembled without error:\n{src}"),
        Err(e) => e,
    }
}

fn at(e: &AsmError) -> (String, usize, usize, Option<u16>) {
    (e.file.clone(), e.line, e.col, e.code)
}

#[test]
fn unknown_mnemonic() {
    let e = fail("\torg 0\n\tmovlx 3\n\tend\n");
    assert_eq!(at(&e), ("t.asm".into(), 2, 2, Some(181)));
    assert_eq!(e.message, "Unknown opcode: \"movlx\"");
    assert_eq!(
        e.to_string(),
        "t.asm:2:2: error: [181] Unknown opcode: \"movlx\""
    );
}

#[test]
fn undefined_symbol() {
    let e = fail("\torg 0\n\tmovlw  1 + NOPE\n\tend\n");
    assert_eq!(at(&e), ("t.asm".into(), 2, 13, Some(113)));
    assert_eq!(e.message, "Symbol not previously defined: \"NOPE\"");
}

#[test]
fn literal_out_of_range_is_truncated_with_warning_202() {
    let a = warns("\tmovlw 0x1A0\n\tmovlw -.256\n\tmovlw -.255\n\tend\n");
    assert_eq!(a.image.program[0], Some(0x30A0));
    assert_eq!(a.image.program[1], Some(0x3000));
    assert_eq!(a.image.program[2], Some(0x3001));
    let w: Vec<(usize, usize, Option<u16>)> =
        a.warnings.iter().map(|d| (d.line, d.col, d.code)).collect();
    assert_eq!(w, vec![(1, 8, Some(202)), (2, 8, Some(202))]);
    assert_eq!(
        a.warnings[0].message,
        "Argument out of range. Least significant bits used. 416 (0x1a0) => 160 (0xa0)"
    );
}

#[test]
fn bit_number_out_of_range_is_truncated() {
    let a = warns("\tbsf 0x20, 8\n\tbcf 0x20, -1\n\tend\n");
    assert_eq!(a.image.program[0], Some(0x1420));
    assert_eq!(a.image.program[1], Some(0x13A0));
    assert_eq!(
        a.warnings[0].message,
        "Argument out of range. Least significant bits used. Bit{8} > 7."
    );
    assert_eq!(
        (a.warnings[0].line, a.warnings[0].col, a.warnings[0].code),
        (1, 12, Some(202))
    );
    assert_eq!(
        a.warnings[1].message,
        "Argument out of range. Least significant bits used. Bit{-1} < 0."
    );
}

#[test]
fn destination_out_of_range_uses_its_low_bit() {
    let a = warns("\taddwf 0x20, 2\n\taddwf 0x20, 5\n\tend\n");
    assert_eq!(a.image.program[0], Some(0x0720));
    assert_eq!(a.image.program[1], Some(0x07A0));
    assert_eq!(
        (a.warnings[0].line, a.warnings[0].col, a.warnings[0].code),
        (1, 14, Some(202))
    );
}

#[test]
fn branch_target_outside_program_memory_is_masked_silently() {
    let a = warns("\tgoto 0x2000\n\tcall 0x3001\n\tend\n");
    assert_eq!(a.image.program[0], Some(0x2800));
    assert_eq!(a.image.program[1], Some(0x2001));
    assert!(a.warnings.is_empty(), "{:?}", a.warnings);
}

#[test]
fn unterminated_macro() {
    let e = fail("\tnop\nM1\tmacro\n\tnop\n");
    assert_eq!(at(&e), ("t.asm".into(), 2, 1, Some(125)));
    assert_eq!(e.message, "Unterminated macro \"M1\" (missing endm)");
}

#[test]
fn unterminated_if() {
    let e = fail("\tif 1\n\tnop\n");
    assert_eq!(at(&e), ("t.asm".into(), 1, 1, Some(212)));
    assert_eq!(e.message, "Unterminated if (expected endif)");
}

#[test]
fn unterminated_while() {
    let e = fail("i = 0\n\twhile i < 2\ni = i + 1\n");
    assert_eq!(at(&e), ("t.asm".into(), 2, 1, Some(125)));
}

#[test]
fn include_not_found() {
    // gpasm reports it at the line after the include.
    let e = fail("\tnop\n\t#include \"missing.inc\"\n\tend\n");
    assert_eq!(at(&e), ("t.asm".into(), 3, 11, Some(105)));
    assert_eq!(
        e.message,
        "Cannot open file. Include file \"missing.inc\" not found."
    );
}

#[test]
fn recursive_include() {
    let mut opts = AsmOptions::default();
    opts.files
        .insert("a.inc".into(), "\tnop\n\t#include \"b.inc\"\n".into());
    opts.files
        .insert("b.inc".into(), "\n\t#include \"a.inc\"\n".into());
    let e = fail_with("\t#include \"a.inc\"\n\tend\n", &opts);
    // Reported where the cycle closes: line 2 of b.inc.
    assert_eq!(at(&e), ("b.inc".into(), 2, 11, Some(105)));
    assert_eq!(e.message, "Recursive include of \"a.inc\"");
}

#[test]
fn code_past_maxrom_is_written_with_warning_220() {
    let a = warns("\torg 0x3000\n\tnop\n\tend\n");
    assert_eq!(a.badrom, vec![(0x3000, 0)]);
    assert_eq!((a.warnings[0].line, a.warnings[0].code), (2, Some(220)));
    assert_eq!(
        a.warnings[0].message,
        "Address exceeds maximum range for this processor. Address{0x3000} > MAXROM{0x21ff}"
    );
    assert!(
        a.hex(HexFormat::Inhx32).contains(":02600000000"),
        "{}",
        a.hex(HexFormat::Inhx32)
    );
}

#[test]
fn write_into_the_gap_above_the_idlocs_warns_220() {
    let a = warns("\torg 0x2004\n\tnop\n\tend\n");
    assert_eq!(a.badrom, vec![(0x2004, 0)]);
    assert_eq!(
        (a.warnings[0].line, a.warnings[0].col, a.warnings[0].code),
        (2, 2, Some(220))
    );
}

#[test]
fn duplicate_label_at_another_address() {
    let e = fail("here\tnop\n\tnop\nhere\tnop\n\tend\n");
    assert_eq!(at(&e), ("t.asm".into(), 3, 1, Some(116)));
    assert_eq!(
        e.message,
        "Address label duplicated or different in second pass: \"here\""
    );
}

#[test]
fn same_value_redefinitions_are_accepted() {
    let a = warns("A\tequ 5\nA\tequ 5\nl1\nl2\tnop\n\tend\n");
    assert!(a.warnings.is_empty());
    let e = fail("A\tequ 5\nA\tequ 6\n\tend\n");
    assert_eq!((e.line, e.code), (2, Some(116)));
}

#[test]
fn missing_end_is_error_125_without_a_location() {
    let e = fail("\tnop\n");
    assert_eq!(at(&e), ("".into(), 0, 0, Some(125)));
    assert_eq!(e.message, "Illegal condition: EOF encountered before END.");
}

#[test]
fn overlapping_code() {
    let e = fail("\torg 0\n\tnop\n\tnop\n\torg 1\n\tclrw\n");
    assert_eq!(at(&e), ("t.asm".into(), 5, 2, Some(118)));
    assert_eq!(e.message, "Overwriting previous address contents: 0x0001");
}

#[test]
fn user_error_directive() {
    let e = fail("\terror \"stop here\"\n");
    assert_eq!(at(&e), ("t.asm".into(), 1, 2, Some(101)));
    assert_eq!(e.message, "ERROR: (stop here)");
}

#[test]
fn syntax_error_in_expression() {
    let e = fail("\tmovlw (1 + 2\n");
    assert_eq!(at(&e), ("t.asm".into(), 1, 14, Some(1102)));
}

#[test]
fn error_inside_an_include_names_the_include() {
    let mut opts = AsmOptions::default();
    opts.files
        .insert("sub.inc".into(), "; sub\n\tnop\n\tbogus\n".into());
    let e = fail_with("\t#include \"sub.inc\"\n", &opts);
    assert_eq!(at(&e), ("sub.inc".into(), 3, 2, Some(181)));
}

#[test]
fn all_errors_are_collected_in_order() {
    let e = fail("\tfoo\n\tnop\n\tbar\n\tend\n");
    let lines: Vec<usize> = e.errors().map(|d| d.line).collect();
    assert_eq!(lines, vec![1, 3]);
    assert!(e.errors().all(|d| d.severity == Severity::Error));
}

#[test]
fn recursive_macro_is_stopped() {
    let e = fail("R\tmacro\n\tnop\n\tR\n\tendm\n\tR\n");
    assert_eq!(e.code, Some(1102));
    assert!(e.message.contains("nested too deeply"), "{}", e.message);
    assert_eq!((e.line, e.col), (3, 2));
}

#[test]
fn runaway_while_is_stopped() {
    // gpasm: 256 iterations at most, reported at the endw.
    let e = fail("i = 0\n\twhile i >= 0\ni = i + 1\n\tendw\n\tend\n");
    assert_eq!((e.line, e.code), (4, Some(140)));
}

#[test]
fn missing_operand() {
    let e = fail("\tmovwf\n");
    assert_eq!((e.line, e.col, e.code), (1, 7, Some(128)));
    let e = fail("\tbsf 0x20\n");
    assert_eq!((e.line, e.code), (1, Some(128)));
    let e = fail("\tnop 3\n");
    assert_eq!((e.line, e.col, e.code), (1, 6, Some(211)));
}

#[test]
fn one_bad_instruction_does_not_cascade() {
    let e = fail("\tcall nowhere\nl1\tnop\nl2\tgoto l1\n\tgoto l2\n\tend\n");
    let errs: Vec<(usize, Option<u16>)> = e.errors().map(|d| (d.line, d.code)).collect();
    assert_eq!(errs, vec![(1, Some(113))]);
}
