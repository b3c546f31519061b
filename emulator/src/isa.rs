//! The PIC16 mid-range instruction set: one table for decode, encode and
//! disassembly, shared by the core, the disassembler, the tracer and the
//! assembler (`firmware-asm`), so none of them can drift from the others.
//!
//! Words are 14 bits. [`decode`] accepts any `u16`; bits 14 and 15 are ignored,
//! so it is total over all 65,536 inputs and in particular over the 16,384
//! valid words.
//!
//! # Reserved encodings
//!
//! The unassigned space of the mid-range map is `11 1011 kkkk kkkk` and
//! `00 0000 0xxx xxxx` outside NOP (`0x0000`, `0x0020`, `0x0040`, `0x0060`), RETURN (`0x0008`),
//! RETFIE (`0x0009`), OPTION (`0x0062`), SLEEP (`0x0063`), CLRWDT (`0x0064`)
//! and TRIS 5..7 (`0x0065`..`0x0067`). Microchip documents these words as
//! reserved; the 14-bit core's instruction decoder does not trap, so such a
//! word executes as a one-cycle no-operation. picsim models exactly that:
//! [`Insn::Reserved`] keeps the word (so encode/decode round-trip), runs as a
//! NOP, and disassembles as `dw 0x....` like gpdasm. (gpsim instead reports
//! them as "invalid" and halts; see the divergence list.)
//!
//! Don't-care bits (`x` in the datasheet's opcode table, e.g. in MOVLW, RETLW,
//! CLRW, SUBLW, ADDLW) are ignored by decode; [`encode`] writes them as gpasm
//! does (zero, except CLRW which gpasm assembles as `0x0103`).

use std::fmt;

/// Destination select of a byte-oriented file register operation (the `d` bit).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Dest {
    /// `d = 0`: the result goes to W.
    W,
    /// `d = 1`: the result goes back to the file register.
    F,
}

impl Dest {
    fn from_bit(word: u16) -> Dest {
        if word & 0x80 != 0 {
            Dest::F
        } else {
            Dest::W
        }
    }
    fn bit(self) -> u16 {
        match self {
            Dest::W => 0,
            Dest::F => 0x80,
        }
    }
}

/// One decoded mid-range instruction. `f` is the 7-bit file address within the
/// bank, `b` a bit number 0..=7, `k` a literal (8 bits) or a branch target
/// (11 bits).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Insn {
    // ---- byte-oriented file register operations: 00 oooo dfff ffff ----
    /// `00 0111 dfff ffff`
    Addwf { f: u8, d: Dest },
    /// `00 0101 dfff ffff`
    Andwf { f: u8, d: Dest },
    /// `00 0001 1fff ffff`
    Clrf { f: u8 },
    /// `00 0001 0xxx xxxx`
    Clrw,
    /// `00 1001 dfff ffff`
    Comf { f: u8, d: Dest },
    /// `00 0011 dfff ffff`
    Decf { f: u8, d: Dest },
    /// `00 1011 dfff ffff`
    Decfsz { f: u8, d: Dest },
    /// `00 1010 dfff ffff`
    Incf { f: u8, d: Dest },
    /// `00 1111 dfff ffff`
    Incfsz { f: u8, d: Dest },
    /// `00 0100 dfff ffff`
    Iorwf { f: u8, d: Dest },
    /// `00 1000 dfff ffff`
    Movf { f: u8, d: Dest },
    /// `00 0000 1fff ffff`
    Movwf { f: u8 },
    /// `00 0000 0xx0 0000`
    Nop,
    /// `00 1101 dfff ffff`
    Rlf { f: u8, d: Dest },
    /// `00 1100 dfff ffff`
    Rrf { f: u8, d: Dest },
    /// `00 0010 dfff ffff`
    Subwf { f: u8, d: Dest },
    /// `00 1110 dfff ffff`
    Swapf { f: u8, d: Dest },
    /// `00 0110 dfff ffff`
    Xorwf { f: u8, d: Dest },
    // ---- bit-oriented file register operations: 01 oobb bfff ffff ----
    /// `01 00bb bfff ffff`
    Bcf { f: u8, b: u8 },
    /// `01 01bb bfff ffff`
    Bsf { f: u8, b: u8 },
    /// `01 10bb bfff ffff`
    Btfsc { f: u8, b: u8 },
    /// `01 11bb bfff ffff`
    Btfss { f: u8, b: u8 },
    // ---- literal and control operations ----
    /// `11 111x kkkk kkkk`
    Addlw { k: u8 },
    /// `11 1001 kkkk kkkk`
    Andlw { k: u8 },
    /// `10 0kkk kkkk kkkk`
    Call { k: u16 },
    /// `00 0000 0110 0100`
    Clrwdt,
    /// `10 1kkk kkkk kkkk`
    Goto { k: u16 },
    /// `11 1000 kkkk kkkk`
    Iorlw { k: u8 },
    /// `11 00xx kkkk kkkk`
    Movlw { k: u8 },
    /// `00 0000 0000 1001`
    Retfie,
    /// `11 01xx kkkk kkkk`
    Retlw { k: u8 },
    /// `00 0000 0000 1000`
    Return,
    /// `00 0000 0110 0011`
    Sleep,
    /// `11 110x kkkk kkkk`
    Sublw { k: u8 },
    /// `11 1010 kkkk kkkk`
    Xorlw { k: u8 },
    // ---- legacy mid-range instructions (DS33023, "not recommended") ----
    /// `00 0000 0110 0010`: W -> OPTION_REG.
    Option,
    /// `00 0000 0110 0fff` with f = 5..=7: W -> TRISA/TRISB/TRISC.
    Tris { f: u8 },
    /// Any other word of `00 0000 0xxx xxxx`, and `11 1011 xxxx xxxx`: runs
    /// as a one-cycle NOP.
    Reserved(u16),
}

/// Decode a program word. Total: never panics; bits 14-15 are ignored.
pub fn decode(word: u16) -> Insn {
    let w = word & 0x3FFF;
    let f = (w & 0x7F) as u8;
    let d = Dest::from_bit(w);
    let b = ((w >> 7) & 7) as u8;
    let k8 = (w & 0xFF) as u8;
    let k11 = w & 0x7FF;
    match w >> 12 {
        0b00 => match (w >> 8) & 0xF {
            0b0000 => {
                if w & 0x80 != 0 {
                    Insn::Movwf { f }
                } else {
                    match w {
                        0x0000 | 0x0020 | 0x0040 | 0x0060 => Insn::Nop,
                        0x0008 => Insn::Return,
                        0x0009 => Insn::Retfie,
                        0x0062 => Insn::Option,
                        0x0063 => Insn::Sleep,
                        0x0064 => Insn::Clrwdt,
                        0x0065..=0x0067 => Insn::Tris { f: (w & 7) as u8 },
                        _ => Insn::Reserved(w),
                    }
                }
            }
            0b0001 => {
                if w & 0x80 != 0 {
                    Insn::Clrf { f }
                } else {
                    Insn::Clrw
                }
            }
            0b0010 => Insn::Subwf { f, d },
            0b0011 => Insn::Decf { f, d },
            0b0100 => Insn::Iorwf { f, d },
            0b0101 => Insn::Andwf { f, d },
            0b0110 => Insn::Xorwf { f, d },
            0b0111 => Insn::Addwf { f, d },
            0b1000 => Insn::Movf { f, d },
            0b1001 => Insn::Comf { f, d },
            0b1010 => Insn::Incf { f, d },
            0b1011 => Insn::Decfsz { f, d },
            0b1100 => Insn::Rrf { f, d },
            0b1101 => Insn::Rlf { f, d },
            0b1110 => Insn::Swapf { f, d },
            _ => Insn::Incfsz { f, d },
        },
        0b01 => match (w >> 10) & 3 {
            0 => Insn::Bcf { f, b },
            1 => Insn::Bsf { f, b },
            2 => Insn::Btfsc { f, b },
            _ => Insn::Btfss { f, b },
        },
        0b10 => {
            if w & 0x0800 != 0 {
                Insn::Goto { k: k11 }
            } else {
                Insn::Call { k: k11 }
            }
        }
        _ => match (w >> 8) & 0xF {
            0b0000..=0b0011 => Insn::Movlw { k: k8 },
            0b0100..=0b0111 => Insn::Retlw { k: k8 },
            0b1000 => Insn::Iorlw { k: k8 },
            0b1001 => Insn::Andlw { k: k8 },
            0b1010 => Insn::Xorlw { k: k8 },
            0b1011 => Insn::Reserved(w),
            0b1100 | 0b1101 => Insn::Sublw { k: k8 },
            _ => Insn::Addlw { k: k8 },
        },
    }
}

/// Encode an instruction as gpasm assembles it. Fields are masked to their
/// width (`f` to 7 bits, `b` to 3, `k` to 8 or 11), so every value encodes.
pub fn encode(insn: Insn) -> u16 {
    let fd = |op: u16, f: u8, d: Dest| (op << 8) | d.bit() | (f as u16 & 0x7F);
    let fb = |op: u16, f: u8, b: u8| (op << 10) | ((b as u16 & 7) << 7) | (f as u16 & 0x7F);
    match insn {
        Insn::Addwf { f, d } => fd(0x07, f, d),
        Insn::Andwf { f, d } => fd(0x05, f, d),
        Insn::Clrf { f } => 0x0180 | (f as u16 & 0x7F),
        Insn::Clrw => 0x0103,
        Insn::Comf { f, d } => fd(0x09, f, d),
        Insn::Decf { f, d } => fd(0x03, f, d),
        Insn::Decfsz { f, d } => fd(0x0B, f, d),
        Insn::Incf { f, d } => fd(0x0A, f, d),
        Insn::Incfsz { f, d } => fd(0x0F, f, d),
        Insn::Iorwf { f, d } => fd(0x04, f, d),
        Insn::Movf { f, d } => fd(0x08, f, d),
        Insn::Movwf { f } => 0x0080 | (f as u16 & 0x7F),
        Insn::Nop => 0x0000,
        Insn::Rlf { f, d } => fd(0x0D, f, d),
        Insn::Rrf { f, d } => fd(0x0C, f, d),
        Insn::Subwf { f, d } => fd(0x02, f, d),
        Insn::Swapf { f, d } => fd(0x0E, f, d),
        Insn::Xorwf { f, d } => fd(0x06, f, d),
        Insn::Bcf { f, b } => fb(0x4, f, b),
        Insn::Bsf { f, b } => fb(0x5, f, b),
        Insn::Btfsc { f, b } => fb(0x6, f, b),
        Insn::Btfss { f, b } => fb(0x7, f, b),
        Insn::Addlw { k } => 0x3E00 | k as u16,
        Insn::Andlw { k } => 0x3900 | k as u16,
        Insn::Call { k } => 0x2000 | (k & 0x7FF),
        Insn::Clrwdt => 0x0064,
        Insn::Goto { k } => 0x2800 | (k & 0x7FF),
        Insn::Iorlw { k } => 0x3800 | k as u16,
        Insn::Movlw { k } => 0x3000 | k as u16,
        Insn::Retfie => 0x0009,
        Insn::Retlw { k } => 0x3400 | k as u16,
        Insn::Return => 0x0008,
        Insn::Sleep => 0x0063,
        Insn::Sublw { k } => 0x3C00 | k as u16,
        Insn::Xorlw { k } => 0x3A00 | k as u16,
        Insn::Option => 0x0062,
        Insn::Tris { f } => 0x0060 | (f as u16 & 7),
        Insn::Reserved(w) => w & 0x3FFF,
    }
}

impl Insn {
    /// The gpasm mnemonic, lower case.
    pub fn mnemonic(self) -> &'static str {
        match self {
            Insn::Addwf { .. } => "addwf",
            Insn::Andwf { .. } => "andwf",
            Insn::Clrf { .. } => "clrf",
            Insn::Clrw => "clrw",
            Insn::Comf { .. } => "comf",
            Insn::Decf { .. } => "decf",
            Insn::Decfsz { .. } => "decfsz",
            Insn::Incf { .. } => "incf",
            Insn::Incfsz { .. } => "incfsz",
            Insn::Iorwf { .. } => "iorwf",
            Insn::Movf { .. } => "movf",
            Insn::Movwf { .. } => "movwf",
            Insn::Nop => "nop",
            Insn::Rlf { .. } => "rlf",
            Insn::Rrf { .. } => "rrf",
            Insn::Subwf { .. } => "subwf",
            Insn::Swapf { .. } => "swapf",
            Insn::Xorwf { .. } => "xorwf",
            Insn::Bcf { .. } => "bcf",
            Insn::Bsf { .. } => "bsf",
            Insn::Btfsc { .. } => "btfsc",
            Insn::Btfss { .. } => "btfss",
            Insn::Addlw { .. } => "addlw",
            Insn::Andlw { .. } => "andlw",
            Insn::Call { .. } => "call",
            Insn::Clrwdt => "clrwdt",
            Insn::Goto { .. } => "goto",
            Insn::Iorlw { .. } => "iorlw",
            Insn::Movlw { .. } => "movlw",
            Insn::Retfie => "retfie",
            Insn::Retlw { .. } => "retlw",
            Insn::Return => "return",
            Insn::Sleep => "sleep",
            Insn::Sublw { .. } => "sublw",
            Insn::Xorlw { .. } => "xorlw",
            Insn::Option => "option",
            Insn::Tris { .. } => "tris",
            Insn::Reserved(_) => "dw",
        }
    }

    /// The file register operand (7-bit, within the bank), if any.
    pub fn file(self) -> Option<u8> {
        match self {
            Insn::Addwf { f, .. }
            | Insn::Andwf { f, .. }
            | Insn::Comf { f, .. }
            | Insn::Decf { f, .. }
            | Insn::Decfsz { f, .. }
            | Insn::Incf { f, .. }
            | Insn::Incfsz { f, .. }
            | Insn::Iorwf { f, .. }
            | Insn::Movf { f, .. }
            | Insn::Rlf { f, .. }
            | Insn::Rrf { f, .. }
            | Insn::Subwf { f, .. }
            | Insn::Swapf { f, .. }
            | Insn::Xorwf { f, .. }
            | Insn::Clrf { f }
            | Insn::Movwf { f }
            | Insn::Bcf { f, .. }
            | Insn::Bsf { f, .. }
            | Insn::Btfsc { f, .. }
            | Insn::Btfss { f, .. } => Some(f),
            _ => None,
        }
    }

    /// The destination bit of the 14 byte-oriented instructions that have
    /// one (ADDWF ... XORWF, DECFSZ, INCFSZ, SWAPF); `None` for the others.
    pub fn dest(self) -> Option<Dest> {
        match self {
            Insn::Addwf { d, .. }
            | Insn::Andwf { d, .. }
            | Insn::Comf { d, .. }
            | Insn::Decf { d, .. }
            | Insn::Decfsz { d, .. }
            | Insn::Incf { d, .. }
            | Insn::Incfsz { d, .. }
            | Insn::Iorwf { d, .. }
            | Insn::Movf { d, .. }
            | Insn::Rlf { d, .. }
            | Insn::Rrf { d, .. }
            | Insn::Subwf { d, .. }
            | Insn::Swapf { d, .. }
            | Insn::Xorwf { d, .. } => Some(d),
            _ => None,
        }
    }

    /// Whether the instruction writes its file register operand: the
    /// byte-oriented ones with d = 1, CLRF, MOVWF, BCF and BSF.
    pub fn writes_file(self) -> bool {
        self.dest() == Some(Dest::F)
            || matches!(
                self,
                Insn::Clrf { .. } | Insn::Movwf { .. } | Insn::Bcf { .. } | Insn::Bsf { .. }
            )
    }

    /// Whether the instruction reads its file register operand: every
    /// instruction with one but CLRF and MOVWF, which only write it.
    pub fn reads_file(self) -> bool {
        self.file().is_some() && !matches!(self, Insn::Clrf { .. } | Insn::Movwf { .. })
    }

    /// Instruction cycles when no skip is taken and PCL is not written:
    /// 2 for GOTO, CALL, RETURN, RETLW and RETFIE, else 1. A taken skip and a
    /// write to PCL each add one cycle at run time.
    pub fn base_cycles(self) -> u32 {
        match self {
            Insn::Goto { .. }
            | Insn::Call { .. }
            | Insn::Return
            | Insn::Retlw { .. }
            | Insn::Retfie => 2,
            _ => 1,
        }
    }

    /// Format with a symbol resolver for branch targets and file registers
    /// (`sym(true, addr)` for program addresses, `sym(false, f)` for files).
    /// Unresolved operands print as numbers, exactly like [`fmt::Display`].
    pub fn display_with<'a>(
        self,
        sym: &'a dyn Fn(bool, u16) -> Option<String>,
    ) -> impl fmt::Display + 'a {
        DisplayWith { insn: self, sym }
    }
}

struct DisplayWith<'a> {
    insn: Insn,
    sym: &'a dyn Fn(bool, u16) -> Option<String>,
}

impl fmt::Display for DisplayWith<'_> {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_insn(out, self.insn, self.sym)
    }
}

fn write_insn(
    out: &mut fmt::Formatter<'_>,
    insn: Insn,
    sym: &dyn Fn(bool, u16) -> Option<String>,
) -> fmt::Result {
    let m = insn.mnemonic();
    let file = |f: u8| sym(false, f as u16).unwrap_or_else(|| format!("0x{f:02x}"));
    let dest = |d: Dest| match d {
        Dest::W => "0x0",
        Dest::F => "0x1",
    };
    match insn {
        Insn::Addwf { f, d }
        | Insn::Andwf { f, d }
        | Insn::Comf { f, d }
        | Insn::Decf { f, d }
        | Insn::Decfsz { f, d }
        | Insn::Incf { f, d }
        | Insn::Incfsz { f, d }
        | Insn::Iorwf { f, d }
        | Insn::Movf { f, d }
        | Insn::Rlf { f, d }
        | Insn::Rrf { f, d }
        | Insn::Subwf { f, d }
        | Insn::Swapf { f, d }
        | Insn::Xorwf { f, d } => write!(out, "{m:<8}{}, {}", file(f), dest(d)),
        Insn::Clrf { f } | Insn::Movwf { f } => write!(out, "{m:<8}{}", file(f)),
        Insn::Bcf { f, b } | Insn::Bsf { f, b } | Insn::Btfsc { f, b } | Insn::Btfss { f, b } => {
            write!(out, "{m:<8}{}, 0x{b:x}", file(f))
        }
        Insn::Call { k } | Insn::Goto { k } => {
            let t = sym(true, k).unwrap_or_else(|| format!("0x{k:04x}"));
            write!(out, "{m:<8}{t}")
        }
        Insn::Addlw { k }
        | Insn::Andlw { k }
        | Insn::Iorlw { k }
        | Insn::Movlw { k }
        | Insn::Retlw { k }
        | Insn::Sublw { k }
        | Insn::Xorlw { k } => write!(out, "{m:<8}0x{k:02x}"),
        Insn::Tris { f } => write!(out, "{m:<8}0x{f:02x}"),
        Insn::Reserved(w) => write!(out, "{m:<8}0x{w:04x}"),
        Insn::Clrw
        | Insn::Nop
        | Insn::Clrwdt
        | Insn::Retfie
        | Insn::Return
        | Insn::Sleep
        | Insn::Option => out.write_str(m),
    }
}

/// gpdasm spelling: `addwf   0x20, 0x1`, `goto    0x0123`, `dw      0x0001`.
impl fmt::Display for Insn {
    fn fmt(&self, out: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_insn(out, *self, &|_, _| None)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn decode_encode_round_trip_all_words() {
        for w in 0..0x4000u16 {
            let i = decode(w);
            assert_eq!(decode(encode(i)), i, "word {w:04X}");
        }
    }

    #[test]
    fn reads_file_is_every_file_operation_but_clrf_and_movwf() {
        for w in 0..0x4000u16 {
            let i = decode(w);
            // CLRF 00 0001 1fff ffff, MOVWF 00 0000 1fff ffff.
            let writes_only = matches!(w & 0x3F80, 0x0180 | 0x0080);
            assert_eq!(
                i.reads_file(),
                i.file().is_some() && !writes_only,
                "{w:04X} {i}"
            );
        }
    }

    #[test]
    fn writes_file_is_the_d_bit_and_the_four_writers() {
        // Over all words: a byte op writes f exactly when bit 7 (d) is set;
        // CLRF, MOVWF, BCF, BSF always; nothing else does.
        for w in 0..0x4000u16 {
            let i = decode(w);
            let want = match w >> 12 {
                0 => i.file().is_some() && w & 0x80 != 0,
                1 => w & 0x0800 == 0, // BCF 01 00bb, BSF 01 01bb
                _ => false,
            };
            assert_eq!(i.writes_file(), want, "{w:04X} {i}");
        }
    }

    #[test]
    fn encode_is_exact_for_canonical_words() {
        // Words gpasm writes (checked with gpasm 1.4 / gpdasm).
        for (w, text) in [
            (0x0720, "addwf   0x20, 0x0"),
            (0x07A0, "addwf   0x20, 0x1"),
            (0x0085, "movwf   0x05"),
            (0x1283, "bcf     0x03, 0x5"),
            (0x1FFF, "btfss   0x7f, 0x7"),
            (0x2923, "goto    0x0123"),
            (0x27FF, "call    0x07ff"),
            (0x3080, "movlw   0x80"),
            (0x3400, "retlw   0x00"),
            (0x0103, "clrw"),
            (0x01A1, "clrf    0x21"),
            (0x0000, "nop"),
            (0x0008, "return"),
            (0x0009, "retfie"),
            (0x0063, "sleep"),
            (0x0064, "clrwdt"),
            (0x0062, "option"),
            (0x3C03, "sublw   0x03"),
            (0x3EFF, "addlw   0xff"),
            (0x0001, "dw      0x0001"),
            (0x3B12, "dw      0x3b12"),
        ] {
            let i = decode(w);
            assert_eq!(encode(i), w, "{text}");
            assert_eq!(i.to_string(), text);
        }
    }

    #[test]
    fn dont_care_bits_are_ignored() {
        assert_eq!(decode(0x3312), Insn::Movlw { k: 0x12 });
        assert_eq!(decode(0x3712), Insn::Retlw { k: 0x12 });
        assert_eq!(decode(0x3D12), Insn::Sublw { k: 0x12 });
        assert_eq!(decode(0x3F12), Insn::Addlw { k: 0x12 });
        assert_eq!(decode(0x017F), Insn::Clrw);
        assert_eq!(decode(0x0060), Insn::Nop);
        assert_eq!(decode(0x3FFF), Insn::Addlw { k: 0xFF });
        assert_eq!(decode(0xC000), Insn::Nop);
    }

    #[test]
    fn every_word_decodes_to_one_of_the_families() {
        let mut reserved = 0;
        for w in 0..0x4000u16 {
            if let Insn::Reserved(r) = decode(w) {
                assert_eq!(r, w);
                reserved += 1;
            }
        }
        // 128 words of 00 0000 0xxx xxxx minus 4 NOPs, RETURN, RETFIE,
        // OPTION, SLEEP, CLRWDT and 3 TRIS = 116; plus 256 of 11 1011.
        assert_eq!(reserved, 116 + 256);
    }
}
