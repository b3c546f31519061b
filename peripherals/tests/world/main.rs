//! The integration tests of `picsim-peripherals`, one binary (one link)
//! with a module per subject:
//!
//! - `mazes`: the built-in mazes against the paper's behaviour;
//! - `sim_loop`: the simulation loop driven by a scripted fake chip;
//! - `parsers_never_panic`: property tests of the maze and board parsers.
//!
//! Run one module with `cargo test -p picsim-peripherals --test world mazes::`.

mod mazes;
mod parsers_never_panic;
mod sim_loop;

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
