//! `picsim ann train` and `picsim ann build`.

use std::path::PathBuf;

use picsim_firmware_asm::ann::{self, TrainConfig};

use crate::error::CliError;
use crate::input::{self, MAX_FILE};
use crate::out::{errln, out, outln};
use crate::output;

/// `picsim ann ...`
#[derive(clap::Subcommand, Debug)]
pub enum AnnCommand {
    /// Train the 5-H-3 network on Table 4.1 (or a CSV) and write the weights.
    Train(TrainArgs),
    /// Generate the fixed-point network as PIC code, combine it with the
    /// robot firmware and write HEX (+ .elf with symbols, + the .asm).
    Build(BuildArgs),
    /// How every one of the 32 inputs is decided, per firmware variant
    /// (paper, rules, robust), next to Table 4.1.
    Report,
}

/// Arguments of `picsim ann build`.
#[derive(clap::Args, Debug)]
pub struct BuildArgs {
    /// Weights file [default: the committed firmware-asm/ann/weights.txt].
    #[arg(long)]
    pub weights: Option<PathBuf>,
    /// HEX file to write; the ELF and the source go beside it (.elf, .asm).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// Train a network with this many hidden units on Table 4.1 instead of
    /// reading weights (with --seed).
    #[arg(long, conflicts_with = "weights", value_parser = clap::value_parser!(u16).range(1..=16))]
    pub hidden: Option<u16>,
    /// Seed of the trained network's initial weights (with --hidden;
    /// decimal or 0x...).
    #[arg(long, conflicts_with = "weights", value_parser = crate::args::number)]
    pub seed: Option<u64>,
    /// The firmware's ADC threshold th (1..255; the paper's 95).
    #[arg(long, value_name = "TH", value_parser = clap::value_parser!(u8).range(1..))]
    pub threshold: Option<u8>,
    /// A firmware variant: `paper` (the default), `rules` (the rule-table
    /// baseline) or `robust` (see `picsim ann report`).
    #[arg(long, value_name = "NAME", conflicts_with_all = ["weights", "hidden", "seed"])]
    pub variant: Option<String>,
}

/// Arguments of `picsim ann train`.
#[derive(clap::Args, Debug)]
pub struct TrainArgs {
    /// Weights file to write [default: print to stdout only].
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    /// Training set as CSV (X1,X2,X3,X4,X5,output) instead of Table 4.1.
    #[arg(long)]
    pub csv: Option<PathBuf>,
    /// Hidden units.
    #[arg(long, default_value = "2", value_parser = clap::value_parser!(u16).range(1..=16))]
    pub hidden: u16,
    /// Seed of the initial weights (decimal or 0x...).
    #[arg(long, value_parser = crate::args::number)]
    pub seed: Option<u64>,
    /// Training epochs.
    #[arg(long, default_value = "4000", value_parser = crate::args::number)]
    pub epochs: u64,
}

/// Run an `ann` subcommand.
pub fn run(cmd: &AnnCommand) -> Result<(), CliError> {
    match cmd {
        AnnCommand::Train(a) => train(a),
        AnnCommand::Build(a) => build(a),
        AnnCommand::Report => {
            use picsim_firmware_asm::variant;
            let r = variant::report(&[variant::paper(95), variant::rules(), variant::robust()])
                .map_err(|e| CliError::Input(format!("ann report: {e}")))?;
            out!("{r}")
        }
    }
}

/// A variant by name (`--variant`).
pub fn variant_by_name(name: &str) -> Result<picsim_firmware_asm::variant::Variant, CliError> {
    picsim_firmware_asm::variant::by_name(name).ok_or_else(|| {
        CliError::Usage(format!(
            "--variant: '{name}' is not a variant (paper, rules, robust)"
        ))
    })
}

fn build(a: &BuildArgs) -> Result<(), CliError> {
    use picsim_firmware_asm::firmware::DEFAULT_WEIGHTS;
    let (name, text) = match &a.weights {
        Some(p) => (
            p.display().to_string(),
            input::read_text(p, "weights", MAX_FILE, |e| {
                CliError::Input(format!("{}: cannot read: {e}", p.display()))
            })?,
        ),
        None => ("weights.txt".to_string(), DEFAULT_WEIGHTS.to_string()),
    };
    let mut v = match &a.variant {
        Some(n) => variant_by_name(n)?,
        None => picsim_firmware_asm::variant::paper(95),
    };
    if a.variant.is_none() {
        let text = if a.hidden.is_some() || a.seed.is_some() {
            let mut cfg = TrainConfig::default();
            if let Some(h) = a.hidden {
                cfg.hidden = usize::from(h);
            }
            if let Some(s) = a.seed {
                cfg.seed = s;
            }
            ann::write_weights(&ann::train(&cfg))
        } else {
            text
        };
        v.decider = picsim_firmware_asm::variant::Decider::Ann(text);
    }
    if let Some(th) = a.threshold {
        v.threshold = th;
    }
    let built = picsim_firmware_asm::variant::build_variant(&v)
        .map_err(|e| CliError::Input(format!("{name}: {e}")))?;
    // Write all three or none: every file goes to a temporary name first.
    output::write_all(&[
        (a.output.clone(), built.hex.as_bytes()),
        (a.output.with_extension("elf"), &built.elf),
        (a.output.with_extension("asm"), built.asm.as_bytes()),
    ])
    .map_err(|(p, e)| CliError::write(&p.display().to_string(), e))?;
    outln!(
        "wrote {} (+ .elf, .asm): {} program words",
        a.output.display(),
        built.image.words_used()
    )?;
    if let Some(w) = budget_warning(built.image.words_used() as u64) {
        errln!("{w}");
    }
    Ok(())
}

/// The warning `ann build` prints when the image is over the committed
/// budget's `program_words` (a bigger network than the budget was set
/// for); `None` within it.
pub fn budget_warning(words: u64) -> Option<String> {
    let budget = crate::budget_file::BudgetFile::parse(
        "robot.budget",
        include_str!("../firmware-asm/budget/robot.budget"),
    )
    .ok()?;
    let limit = budget
        .figures
        .iter()
        .find(|(k, _)| k == "program_words")
        .map(|(_, v)| *v)?;
    (words > limit).then(|| {
        format!(
            "picsim: warning: {words} program words exceed the budget's program_words = {limit} \
             (firmware-asm/budget/robot.budget; `picsim budget` checks every figure)"
        )
    })
}

fn train(a: &TrainArgs) -> Result<(), CliError> {
    let mut cfg = TrainConfig {
        hidden: usize::from(a.hidden),
        epochs: a.epochs as usize,
        ..TrainConfig::default()
    };
    if let Some(s) = a.seed {
        cfg.seed = s;
    }
    if let Some(csv) = &a.csv {
        let text = input::read_text(csv, "CSV", MAX_FILE, |e| {
            CliError::Input(format!("{}: cannot read: {e}", csv.display()))
        })?;
        cfg.samples = ann::parse_samples_csv(&text)
            .map_err(|e| CliError::Input(format!("{}:{e}", csv.display())))?;
    }
    let net = ann::train(&cfg);
    let fixed = ann::quantize(&net).ok();
    let text = ann::write_weights(&net);
    if let Some(path) = &a.output {
        output::write_all(&[(path.clone(), text.as_bytes())])
            .map_err(|(p, e)| CliError::write(&p.display().to_string(), e))?;
    }
    out!("{}", ann::report(&net, fixed.as_ref(), &cfg.samples))
}
