//! picsim through its Rust API, no process: the chip on boards of
//! generic devices through the library's `McuChip` (`board_devices`),
//! the emulator against gpsim (`oracle`, `differential`; skipped with a
//! note when gputils/gpsim are absent) and short property tests of the
//! fuzz targets (`fuzz_props`); the library's API as a user calls it
//! (`library`). Test data: `tests/oracle`.

mod board_devices;
mod differential;
mod fuzz_props;
mod library;
mod oracle;

/// The gpsim differential's generator, trace comparison and runner
/// (tools/difftest, a separate crate outside the workspace).
#[allow(dead_code)]
#[path = "../../tools/difftest/src/compare.rs"]
mod compare;
#[allow(dead_code)]
#[path = "../../tools/difftest/src/gen.rs"]
mod gen;
#[allow(dead_code)]
#[path = "../../tools/difftest/src/runner.rs"]
mod runner;
