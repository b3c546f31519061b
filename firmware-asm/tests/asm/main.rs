//! The integration tests of the assembler, linker and COD writer/reader
//! (`picsim-firmware-asm`'s `asm`, `link`, `cod`, `disasm`), one binary (one
//! link) with a module per subject:
//!
//! - `corpus`: `tests/corpus/` against the HEX gpasm wrote, and the
//!   disassembler round trip; `bench_program`: the generated benchmark
//!   program (shared with `benches/asm_bench.rs`);
//! - `errors`, `features`, `limits`, `props`: messages and locations,
//!   outputs and extensions, runaway sources, property tests;
//! - `cod_input`, `cod_output`: COD files read by the emulator, written by
//!   `cod::to_cod`;
//! - `reloc_projects`, `reloc_props`: relocatable objects and the linker.
//!
//! Run one module with `cargo test -p picsim-firmware-asm --test asm corpus::`.

mod bench_program;
mod cod_input;
mod cod_output;
mod corpus;
mod errors;
mod features;
mod limits;
mod props;
mod reloc_projects;
mod reloc_props;

use std::path::{Path, PathBuf};
use std::process::Command;

use proptest::test_runner::{Config, FileFailurePersistence};

/// The absolute programs of `tests/corpus/` (`*.asm` but the `err_*`
/// ones), sorted.
pub fn corpus() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/corpus");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "asm"))
        .filter(|p| !p.file_name().unwrap().to_string_lossy().starts_with("err_"))
        .collect();
    v.sort();
    v
}

/// True when the gputils tool `tool` (gpasm, gpvc, gplink) runs here.
pub fn have(tool: &str) -> bool {
    Command::new(tool)
        .arg("-v")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// A proptest configuration of `cases` cases whose failure seeds are kept
/// beside the test's source file (`<module>.proptest-regressions`), as
/// they were when every module was a binary of its own. (Proptest's default
/// would put them in `tests/proptest-regressions/<module>.txt`, having found
/// this `main.rs`.)
pub fn proptest_config(cases: u32) -> Config {
    Config {
        cases,
        failure_persistence: Some(Box::new(FileFailurePersistence::WithSource(
            "proptest-regressions",
        ))),
        ..Config::default()
    }
}
