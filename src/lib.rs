//! picsim as a library: the PIC16F877A on a board or in the robot's maze,
//! driven from your own Rust code and tests. The `picsim` binary is a thin
//! layer over this crate (`src/main.rs` calls [`cli::main`]).
//!
//! The stable API is small:
//! - firmware: [`load_firmware`] (Intel HEX or ELF, with the symbols of the
//!   ELF beside a HEX) and [`builtin_firmware`] (the robot's firmware);
//! - the robot world: [`load_maze`], [`load_board`], [`board_mcu`] and
//!   [`maze_simulation`], which gives a [`peripherals::Simulation`] whose
//!   `run` returns the run's [`peripherals::Summary`];
//! - boards of generic devices: [`load_board_spec`] and [`chip::McuChip`],
//!   the real chip behind the board loop's `Chip` interface;
//! - scenario files (`docs/scenarios.md`): [`run_scenario`];
//! - errors: [`CliError`], one line naming the file and place.
//!
//! The workspace crates are re-exported ([`emulator`], [`peripherals`],
//! [`firmware_asm`]) so one dependency on `picsim` is enough. Everything
//! else (the subcommands' modules) is private to the command line.
//!
//! # Example
//!
//! The built-in firmware in maze `m1` for one simulated second: the run
//! ends on the time limit, after exactly one second of instruction cycles
//! at the robot board's 20 MHz (5 million), still on the maze's first
//! stretch (no turn yet).
//!
//! ```rust
//! use picsim::peripherals::Outcome;
//!
//! let image = picsim::builtin_firmware()?;
//! let mut sim = picsim::maze_simulation(&image, "m1", "robot", 0)?;
//! sim.set_max_time(1.0);
//! let summary = sim.run();
//! assert_eq!(summary.outcome, Outcome::TimeLimit);
//! assert_eq!(summary.cycles, 5_000_000);
//! assert_eq!(summary.turns_left + summary.turns_right, 0);
//! # Ok::<(), picsim::CliError>(())
//! ```

#![warn(missing_docs)]

mod ann_cmd;
mod args;
mod asm_cmd;
mod bare;
mod bench_cmd;
mod board_run;
mod budget_cmd;
mod budget_file;
pub mod chip;
#[doc(hidden)]
pub mod cli;
mod coverage;
mod dap;
mod debug;
mod disasm_cmd;
mod error;
mod event_trace;
mod html_replay;
mod input;
mod link_cmd;
mod maze_cmd;
mod out;
mod output;
mod paper_cmd;
mod profile_out;
mod scenario;
mod score;
mod state_file;
mod stimulus;
mod svg_out;
mod sweep;
mod sweep_plot;
mod test_cmd;
mod trace_diff;
mod vcd_out;
mod world;

use std::path::Path;

pub use picsim_emulator as emulator;
pub use picsim_firmware_asm as firmware_asm;
pub use picsim_peripherals as peripherals;

use picsim_emulator::image::Image;
use picsim_peripherals::Simulation;

pub use board_run::load_board as load_board_spec;
pub use chip::McuChip;
pub use error::CliError;
pub use test_cmd::{run_scenario, ScenarioReport};
pub use world::{board_mcu, load_board, load_maze};

/// This build: the crate version and `git describe --always --dirty` of
/// the sources it was built from (build.rs), e.g. `0.1.0-37f5b20-dirty`.
pub const VERSION: &str = env!("PICSIM_VERSION");

/// Load the firmware image at `path`, as `picsim run FW` does: Intel HEX or
/// ELF (by content), with the symbols and line information of the ELF
/// beside a HEX (`fw.hex` + `fw.elf`) when there is one.
pub fn load_firmware(path: &Path) -> Result<Image, CliError> {
    input::with_symbols_beside(path, input::load_image(path)?)
}

/// The robot's built-in firmware (`picsim run --maze M` without a
/// firmware): the committed sources and network weights, assembled.
pub fn builtin_firmware() -> Result<Image, CliError> {
    picsim_firmware_asm::firmware::build_default()
        .map(|b| b.image)
        .map_err(CliError::from)
}

/// A robot run ready to go: `image` on the chip of the robot's board
/// `board` (`robot` or a board file: [`load_board`]) in the maze `maze`
/// (a built-in name or a maze file: [`load_maze`]), with sensor-noise and
/// jitter seed `seed`. Call `run` on it for the [`peripherals::Summary`]
/// (`picsim run --maze` prints the same run, with a [`chip::McuChip`] in
/// place of its tracing chip).
pub fn maze_simulation(
    image: &Image,
    maze: &str,
    board: &str,
    seed: u64,
) -> Result<Simulation<McuChip>, CliError> {
    let (board, _) = load_board(board)?;
    let (maze, _) = load_maze(maze)?;
    let mcu = board_mcu(image, &board);
    Simulation::new(McuChip::new(mcu), board, maze, seed).map_err(CliError::from)
}
