//! Property tests: the assembler never panics, and images survive the
//! disassembler and the ELF writer unchanged.

use picsim_emulator::image::Image;
use picsim_firmware_asm::asm::{assemble_str, to_elf, to_hex, AsmOptions, HexFormat};
use picsim_firmware_asm::disasm::to_source;
use proptest::prelude::*;

const PIECES: &[&str] = &[
    "\t",
    " ",
    "nop",
    "movlw",
    "addwf",
    "goto",
    "call",
    "bsf",
    "STATUS",
    "W",
    "f",
    ",",
    "0x20",
    "1Fh",
    "H'",
    "'",
    "\"",
    "(",
    ")",
    "+",
    "-",
    "<<",
    "high",
    "$",
    "lab",
    "lab:",
    ":",
    "equ",
    "set",
    "=",
    "macro",
    "endm",
    "local",
    "exitm",
    "if",
    "else",
    "endif",
    "ifdef",
    "while",
    "endw",
    "cblock",
    "endc",
    "org",
    "#define",
    "#undefine",
    "#include",
    "<p16f877a.inc>",
    "\"x.inc\"",
    "dt",
    "dw",
    "db",
    "da",
    "de",
    "fill",
    "res",
    "end",
    "banksel",
    "pagesel",
    "__config",
    "__idlocs",
    ";",
    "#v(",
    ".assert",
    "radix",
    "dec",
    "list",
    "r=",
    "errorlevel",
    "-302",
    "messg",
    "error",
    "9",
    "é",
    "\\",
    "0b",
    ".5",
    "D'",
    "x:3",
    "~",
    "!",
    "%",
    "/",
    "0",
];

fn line() -> impl Strategy<Value = String> {
    prop::collection::vec(prop::sample::select(PIECES), 0..8).prop_map(|v| v.concat())
}

fn image() -> impl Strategy<Value = Image> {
    (
        prop::collection::vec((0usize..8192, 0u16..0x4000), 0..60),
        prop::collection::vec(prop::option::of(0u16..0x4000), 4),
        prop::option::of(0u16..0x4000),
        // EEPROM bytes an `org` can reach in gpasm's addressing (org 0x2100
        // + 2n is byte n, and only below org 0x2200).
        prop::collection::vec((0usize..128, any::<u8>()), 0..20),
    )
        .prop_map(|(prog, ids, config, ee)| {
            let mut im = Image::default();
            for (a, w) in prog {
                im.program[a] = Some(w);
            }
            for (i, w) in ids.into_iter().enumerate() {
                im.idlocs[i] = w;
            }
            im.config = config;
            for (a, b) in ee {
                im.eeprom[a] = Some(b);
            }
            im
        })
}

proptest! {
    #![proptest_config(crate::proptest_config(300))]

    #[test]
    fn never_panics_on_garbage(lines in prop::collection::vec(line(), 0..12)) {
        let src = lines.join("\n");
        let _ = assemble_str("fuzz.asm", &src, &AsmOptions::default());
    }

    #[test]
    fn disassembly_round_trips(im in image()) {
        let src = to_source(&im);
        let a = assemble_str("d.asm", &src, &AsmOptions::default())
            .map_err(|e| TestCaseError::fail(format!("{e}\n{src}")))?;
        prop_assert_eq!(&a.image.program, &im.program);
        prop_assert_eq!(a.image.idlocs, im.idlocs);
        prop_assert_eq!(a.image.config, im.config);
        prop_assert_eq!(&a.image.eeprom, &im.eeprom);
        prop_assert_eq!(to_hex(&a.image, HexFormat::Inhx32), to_hex(&im, HexFormat::Inhx32));
    }

    #[test]
    fn elf_round_trips_through_the_loader(im in image()) {
        let back = picsim_emulator::loader::load_bytes("p.elf", &to_elf(&im))
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(&back.program, &im.program);
        prop_assert_eq!(back.idlocs, im.idlocs);
        prop_assert_eq!(back.config, im.config);
        prop_assert_eq!(&back.eeprom, &im.eeprom);
        let hex = picsim_emulator::loader::load_hex("p.hex", &to_hex(&im, HexFormat::Inhx8m))
            .map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert_eq!(&hex.program, &im.program);
        prop_assert_eq!(&hex.eeprom, &im.eeprom);
    }
}
