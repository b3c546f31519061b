//! `picsim budget [FIRMWARE] [--budget FILE] [--scenario S]`: measure a
//! firmware's cycle, stack, memory and interrupt-latency figures and check
//! them against a budget file (format: docs/budgets.md; the reading and
//! measuring are in `budget_file.rs`). Without `--budget`, the robot
//! firmware's committed budget (`firmware-asm/budget/robot.budget`, run on
//! `robot.board.toml` beside it). Exit 0 when every figure is within its
//! limit, 1 when one is exceeded (each line says `ok` or `EXCEEDED`, and
//! stderr names the exceeded ones), 2 for bad input.

use std::path::{Path, PathBuf};
use std::process::ExitCode;

use picsim_firmware_asm::firmware;
use picsim_peripherals::board_file::BoardSpec;

use crate::budget_file::{self, BudgetFile, Runs};
use crate::error::CliError;
use crate::input::{self, MAX_FILE};
use crate::out::{errln, outln};

/// The committed budget of the robot firmware and the board it runs on.
const ROBOT_BUDGET: &str = include_str!("../firmware-asm/budget/robot.budget");
const ROBOT_BOARD: &str = include_str!("../firmware-asm/budget/robot.board.toml");

/// Arguments of `picsim budget`.
#[derive(clap::Args, Debug)]
pub struct BudgetArgs {
    /// Firmware (ELF, or HEX with the ELF written beside it by `picsim ann
    /// build` / `picsim asm --elf`); omit for the built-in firmware.
    pub firmware: Option<PathBuf>,
    /// Budget file (docs/budgets.md) [default: the committed
    /// firmware-asm/budget/robot.budget].
    #[arg(long)]
    pub budget: Option<PathBuf>,
    /// Measure over this scenario's run (its board and steps, with
    /// FIRMWARE in place of its own) instead of the budget's `[run]`.
    #[arg(long, value_name = "S")]
    pub scenario: Option<PathBuf>,
}

/// Run the command.
pub fn run(a: &BudgetArgs) -> Result<ExitCode, CliError> {
    let (budget, board) = read_budget(a)?;
    let (image, name, path) = match &a.firmware {
        Some(p) => (
            input::with_symbols_beside(p, input::load_image(p)?)?,
            p.display().to_string(),
            Some(p.clone()),
        ),
        None => (
            firmware::build_default()?.image,
            "built-in firmware".to_string(),
            None,
        ),
    };
    budget_file::check_labels(&budget, &image, &name)?;
    let mut runs = Runs::default();
    if budget.needs_run() {
        match &a.scenario {
            Some(s) => {
                let fw = (
                    path.unwrap_or_else(|| PathBuf::from("built-in")),
                    image.clone(),
                );
                let (main, spans) = crate::test_cmd::profiled_run(s, fw, |mcu| {
                    budget_file::add_spans(&budget, &image, mcu)
                })?;
                runs.main = Some(main);
                runs.spans = spans;
                let cycles = 10 * board()?.cycles_per_second() as u64;
                runs.inputs = budget_file::sweeps(&budget, &image, &*board, cycles)?;
            }
            None => {
                let (main, inputs, spans) = budget_file::measure_run(&budget, &image, &*board)?;
                runs.main = Some(main);
                runs.inputs = inputs;
                runs.spans = spans;
            }
        }
    }
    let lines = budget_file::check(&budget, &image, &runs);
    let mut ok = true;
    for l in &lines {
        outln!("{l}")?;
        ok &= l.ok();
    }
    for l in lines.iter().filter(|l| !l.ok()) {
        match &l.measured {
            Ok(m) => errln!(
                "picsim: budget {}: {} exceeded: {m} > {}",
                budget.name,
                l.key,
                l.limit
            ),
            Err(why) => errln!(
                "picsim: budget {}: {} not measured: {why}",
                budget.name,
                l.key
            ),
        }
    }
    Ok(if ok {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// A deferred board: the `[run]` board is read only when a run is needed.
type BoardFn = Box<budget_file::MakeBoard>;

/// The budget file (or the committed one) and its board.
fn read_budget(a: &BudgetArgs) -> Result<(BudgetFile, BoardFn), CliError> {
    Ok(match &a.budget {
        Some(p) => {
            let text = input::read_text(p, "budget", MAX_FILE, |e| {
                CliError::Input(format!("{}: cannot read: {e}", p.display()))
            })?;
            let b = BudgetFile::parse(&p.display().to_string(), &text)?;
            let dir = p
                .parent()
                .map_or_else(|| Path::new(".").to_path_buf(), Path::to_path_buf);
            let b2 = b.clone();
            (b, Box::new(move || budget_file::run_board(&b2, &dir)))
        }
        None => {
            let b = BudgetFile::parse("robot.budget", ROBOT_BUDGET)?;
            (
                b,
                Box::new(|| {
                    BoardSpec::parse("robot.board.toml", ROBOT_BOARD).map_err(CliError::from)
                }),
            )
        }
    })
}
