//! The CLI's error type: every failure is one line on stderr and exit 2.

use picsim_emulator::loader::LoadError;
use picsim_peripherals::{BoardError, MazeError};

/// A failure of a picsim command caused by its input or environment.
#[derive(Debug, thiserror::Error)]
pub enum CliError {
    /// A firmware image could not be loaded.
    #[error(transparent)]
    Load(#[from] LoadError),
    /// A maze (file or built-in) is malformed, or the robot does not fit
    /// its start.
    #[error(transparent)]
    Maze(#[from] MazeError),
    /// A board file, the robot's board file or a scenario file is
    /// malformed (`file:line: key: reason`).
    #[error(transparent)]
    Board(#[from] BoardError),
    /// The built-in robot firmware did not build (a bug of the committed
    /// sources or weights).
    #[error("built-in firmware: {0}")]
    Firmware(#[from] picsim_firmware_asm::firmware::FirmwareError),
    /// A command-line value is malformed.
    #[error("{0}")]
    Usage(String),
    /// An output could not be written.
    #[error("{path}: cannot write: {reason}")]
    Write {
        /// The output's path (`stdout` for `-`).
        path: String,
        /// The I/O error.
        reason: String,
    },
    /// Any other input error, already formatted as `file:place: reason`.
    #[error("{0}")]
    Input(String),
    /// The reader of standard output went away (`picsim ... | head`): not
    /// an error of picsim's; the command ends quietly with exit 141.
    #[error("standard output closed")]
    BrokenPipe,
}

impl CliError {
    /// Wrap an I/O error on `path` (`-`: standard output, named `stdout`).
    pub fn write(path: &str, e: std::io::Error) -> CliError {
        if path == "-" && e.kind() == std::io::ErrorKind::BrokenPipe {
            return CliError::BrokenPipe;
        }
        CliError::Write {
            path: if path == "-" { "stdout" } else { path }.to_string(),
            reason: e.to_string(),
        }
    }
}

/// A number written as decimal, `0x1F`, or `1Fh` (`_` separators
/// allowed); `None` when it is not one.
pub fn number_value(s: &str) -> Option<u64> {
    let t = s.trim().replace('_', "");
    let r = if let Some(h) = t.strip_prefix("0x").or_else(|| t.strip_prefix("0X")) {
        u64::from_str_radix(h, 16)
    } else if let Some(h) = t.strip_suffix('h').or_else(|| t.strip_suffix('H')) {
        u64::from_str_radix(h, 16)
    } else {
        t.parse::<u64>()
    };
    r.ok()
}

/// [`number_value`] for a value inside a larger argument (a list of
/// addresses or labels, a budget file's field): the error names `what`.
/// Whole option values are typed by clap instead ([`crate::args`]).
pub fn parse_number(what: &str, s: &str) -> Result<u64, CliError> {
    number_value(s).ok_or_else(|| CliError::Usage(format!("{what}: '{s}' is not a number")))
}
