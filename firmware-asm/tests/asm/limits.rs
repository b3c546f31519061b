//! Runaway sources end with an error instead of running for minutes or
//! printing hundreds of thousands of lines (inputs found by fuzzing, kept in
//! fuzz/regressions/).

use picsim_firmware_asm::asm::{assemble_str, AsmOptions};

#[test]
fn nested_loops_that_never_end_stop_at_the_line_budget() {
    // As fuzz/regressions/asm-slow-nested-while-65536.asm, smaller: the
    // outer loop never advances.
    // Each loop stops at gpasm's 256 iterations (Error 140), so it takes
    // three levels (256^3 lines) to reach the budget.
    let src = " list p=16f877a\ni = 0\n while i < 10\nj = 0\n while j < 1000\nk = 0\n while k < 1000\nx = 1\n endw\n endw\n endw\n end\n";
    let e = assemble_str("nested.asm", src, &AsmOptions::default()).unwrap_err();
    assert!(
        e.diagnostics
            .iter()
            .any(|d| d.message.contains("expands to more than 500000 lines")),
        "{:?}",
        e.diagnostics.last()
    );
}

#[test]
fn an_error_flood_is_cut_after_1000_diagnostics() {
    // The fuzzed input's loops now stop at 256 iterations (Error 140)...
    let src = std::fs::read_to_string("../fuzz/regressions/asm-error-flood-255-bytes.asm")
        .expect("regression input");
    let e = assemble_str("flood.asm", &src, &AsmOptions::default()).unwrap_err();
    assert!(e.diagnostics.iter().any(|d| d.code == Some(140)));
    // ... so the flood is made by hand.
    let src = "\tbogus\n".repeat(3000) + "\tend\n";
    let e = assemble_str("flood.asm", &src, &AsmOptions::default()).unwrap_err();
    assert_eq!(e.diagnostics.len(), 1001);
    assert_eq!(
        e.diagnostics[1000].message,
        "more than 1000 diagnostics; the rest are not shown"
    );
    assert_eq!(e.diagnostics[1000].code, None);
}
