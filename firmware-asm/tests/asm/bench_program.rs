//! The generated benchmark program, shared by `benches/asm_bench.rs` and
//! `tests/asm/corpus.rs` (whose expected HEX, `tests/corpus/bench10k.hex`, comes
//! from gpasm via `tests/corpus/regen.sh`).

use std::fmt::Write as _;

/// A program of exactly `lines` lines: instructions, labels, equ/set,
/// comments and macro calls.
pub fn program(lines: usize) -> String {
    let mut s = String::from(
        "\tlist p=16f877a, r=dec\n\t#include <p16f877a.inc>\n\terrorlevel -302, -306\n\
         \tcblock 0x20\n\tcnt, acc, tmp:4\n\tendc\nDELAY\tmacro n\n\tlocal l\n\tmovlw n\n\
         \tmovwf cnt\nl\tdecfsz cnt, f\n\tgoto l\n\tendm\n\torg 0\n\tgoto main\n\torg 4\n\tretfie\nmain:\n",
    );
    let mut n = s.lines().count();
    let mut k = 0;
    while n < lines - 1 {
        // 10 lines: 7 one-word instructions, an equ, a set, a comment and,
        // every fifth block, a macro call (4 words) instead of a nop.
        let _ = match k % 10 {
            0 => writeln!(s, "L{k}:\tmovlw {}", k % 256),
            1 => writeln!(s, "\taddwf acc, f"),
            2 => writeln!(s, "\tbtfsc STATUS, Z"),
            3 => writeln!(s, "\tgoto L{}", k - 3),
            4 => writeln!(s, "\tmovf tmp+{}, w ; comment", k % 4),
            5 => writeln!(s, "K{k}\tequ ({k} * 3) & 0x7F"),
            6 => writeln!(s, "; block {k}"),
            7 => writeln!(s, "V{} set K{} + 1", k % 7, k - 2),
            8 if k % 50 == 8 => writeln!(s, "\tDELAY {}", k % 200),
            8 => writeln!(s, "\tnop"),
            _ => writeln!(s, "\txorlw (K{} + 3) & 0xFF", k - 4),
        };
        k += 1;
        n += 1;
    }
    s.push_str("\tend\n");
    s
}
