//! Short property-test versions of the fuzz targets `coff` and `lkr`
//! (fuzz/): the COFF reader and the linker never panic on mutated or
//! truncated objects and their errors are one line naming the file; the
//! linker-script parser never panics and names the file and line.

use picsim_firmware_asm::asm::coff::read_object;
use picsim_firmware_asm::link::{link, script, Input};
use proptest::prelude::*;

fn config(cases: u32) -> ProptestConfig {
    ProptestConfig {
        cases,
        failure_persistence: None,
        ..ProptestConfig::default()
    }
}

const SEEDS: [&[u8]; 3] = [
    include_bytes!("../../../fuzz/corpus/coff/p01_main.o"),
    include_bytes!("../../../fuzz/corpus/coff/p05_l0.o"),
    include_bytes!("../../../fuzz/corpus/coff/idata_main.o"),
];

fn lkr_line() -> impl Strategy<Value = String> {
    let word = prop::sample::select(vec![
        "CODEPAGE",
        "DATABANK",
        "SHAREBANK",
        "SECTION",
        "LIBPATH",
        "INCLUDE",
        "FILES",
        "STACK",
        "#IFDEF",
        "#IFNDEF",
        "#ELSE",
        "#FI",
        "#DEFINE",
        "PROTECTED",
        "NAME=a",
        "NAME=b",
        "START=0x0",
        "START=0x20",
        "END=0x7FF",
        "END=0x10",
        "END=0xFFFFFFFF",
        "START=zz",
        "ROM=a",
        "RAM=b",
        "SIZE=4",
        "//",
        "X",
        "=",
        "a.lkr",
        "FILL=0",
    ]);
    prop::collection::vec(word, 0..6).prop_map(|w| w.join(" "))
}

proptest! {
    #![proptest_config(config(1500))]

    #[test]
    fn coff_reader_and_linker_never_panic(
        seed in 0..SEEDS.len(),
        muts in prop::collection::vec((any::<prop::sample::Index>(), any::<u8>()), 1..8),
        cut in any::<prop::sample::Index>(),
        truncate in any::<bool>(),
    ) {
        let mut o = SEEDS[seed].to_vec();
        for (i, v) in muts {
            let k = i.index(o.len());
            o[k] = v;
        }
        if truncate {
            o.truncate(cut.index(o.len()));
        }
        let _ = read_object(&o);
        if let Err(e) = link(&[Input { name: "m.o".into(), bytes: o }], &script::builtin()) {
            prop_assert!(e.0.starts_with("m.o"), "{}", e);
            prop_assert!(!e.0.contains('\n'), "{}", e);
        }
    }

    #[test]
    fn script_parser_never_panics(lines in prop::collection::vec(lkr_line(), 0..10)) {
        let text = lines.join("\n");
        let again = text.clone();
        if let Err(e) = script::parse("p.lkr", &text, &mut |_| Some(again.clone())) {
            // The file is p.lkr or the INCLUDEd name the error is in.
            prop_assert!(!e.file.is_empty() && e.line >= 1, "{}", e);
            prop_assert!(e.line <= lines.len(), "{}", e);
        }
    }
}

#[test]
fn every_truncation_of_an_object_is_an_error_naming_a_byte() {
    for seed in SEEDS {
        assert!(read_object(seed).is_ok());
        for cut in 0..seed.len() {
            let e = read_object(&seed[..cut]).unwrap_err();
            assert!(e.offset <= cut, "{cut}: {e}");
        }
    }
}
