//! The `picsim` binary as a process: every test here runs the built
//! `picsim` (`CARGO_BIN_EXE_picsim`, or `$PICSIM_TEST_BIN`) on files in a
//! scratch directory and asserts on its exit code, stdout, stderr and
//! output files. One module per subject; shared helpers in [`common`].
//! Test data: `tests/firmware`, `tests/mazes`, `tests/debugger`, golden
//! traces in `traces/` (paths relative to the package root, the tests'
//! working directory).

mod board_run;
mod budget;
mod bus_devices;
mod cli;
mod cod_cli;
mod common;
mod coverage;
mod dap;
mod debugger;
mod determinism;
mod devices;
mod errors;
mod faults;
mod golden;
mod reloc_cli;
mod scenarios;
mod state;
mod trace_diff;

/// The program generator of the gpsim differential test (tools/difftest,
/// a separate crate outside the workspace): the debugger and state tests
/// run its programs.
#[allow(dead_code)]
#[path = "../../tools/difftest/src/gen.rs"]
mod gen;
