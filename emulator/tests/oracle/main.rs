//! The integration tests against the reference tools' outputs, one binary
//! (one link) with a module per subject:
//!
//! - `gpsim_pages`: the second differential against gpsim (programs over
//!   all four pages, helpers in `gpsim_pages/`);
//! - `gpsim_probes`: picsim's side of the gpsim probe programs of
//!   `tests/data/gpsim-probes/`;
//! - `cod_loader`: the COD loader on a file gpasm wrote (`tests/data/`).
//!
//! Run one module with `cargo test -p picsim-emulator --test oracle gpsim_pages::`.

mod cod_loader;
mod gpsim_pages;
mod gpsim_probes;

use proptest::test_runner::{Config, FileFailurePersistence};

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
