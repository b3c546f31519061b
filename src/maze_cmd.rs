//! `picsim maze gen`: a random corridor maze in the maze format
//! (`peripherals::mazegen`), to stdout or a file (written atomically).
//! The option parsing is shared with `picsim sweep --generate`.

use std::path::PathBuf;

use picsim_peripherals::mazegen::{self, GenOptions};

use crate::error::{parse_number, CliError};
use crate::out::out;
use crate::output;

/// `picsim maze ...`
#[derive(clap::Subcommand, Debug)]
pub enum MazeCommand {
    /// Generate a random corridor maze (90° walls, widths and lengths off
    /// the step grid, a goal or a dead end) in the maze format.
    Gen(GenArgs),
}

/// The generator's options, as `maze gen` and `sweep --generate` take them.
#[derive(clap::Args, Debug, Clone)]
pub struct GenFlags {
    /// Largest maze, `WxH` in mm.
    #[arg(long, value_name = "WxH", default_value = "3000x3000")]
    pub size: String,
    /// Corridor width in mm: `MM` (fixed) or `A..B` (drawn per maze).
    #[arg(long, value_name = "MM|A..B", default_value = "200..260")]
    pub corridor: String,
    /// Legs (straight stretches) per maze: `N` or `A..B` (inclusive).
    #[arg(long, value_name = "N|A..B", default_value = "2..5")]
    pub legs: String,
    /// Leg length range in mm, centre line corner to corner: `A..B`.
    #[arg(long, value_name = "A..B", default_value = "350..1100")]
    pub leg_mm: String,
    /// Dead ends: every maze (`all`), none (`none`, the default), or every
    /// K-th generated maze of a sweep (`K`).
    #[arg(long, value_name = "none|all|K", default_value = "none")]
    pub dead_ends: String,
}

/// Arguments of `picsim maze gen`.
#[derive(clap::Args, Debug)]
pub struct GenArgs {
    /// The seed (decimal or 0x...): the same seed gives the same maze.
    #[arg(long, value_parser = crate::args::number)]
    pub seed: u64,
    /// Write the maze here instead of standard output.
    #[arg(short = 'o', long = "output")]
    pub output: Option<PathBuf>,
    #[command(flatten)]
    pub flags: GenFlags,
}

fn range(what: &str, s: &str) -> Result<(f64, f64), CliError> {
    let bad = || CliError::Usage(format!("{what}: '{s}' is not a number or A..B"));
    let num = |t: &str| {
        t.trim()
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(bad)
    };
    let (a, b) = match s.split_once("..") {
        Some((a, b)) => (num(a)?, num(b)?),
        None => {
            let v = num(s)?;
            (v, v)
        }
    };
    if a > b {
        return Err(bad());
    }
    Ok((a, b))
}

/// How often a sweep's generated mazes are dead ends.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DeadEnds {
    /// Never.
    None,
    /// Always.
    All,
    /// Generated maze k (0-based) is one when k mod K == K − 1.
    Every(u64),
}

impl DeadEnds {
    /// Whether generated maze `k` of a sweep is a dead end.
    pub fn is_dead_end(self, k: u64) -> bool {
        match self {
            DeadEnds::None => false,
            DeadEnds::All => true,
            DeadEnds::Every(n) => k % n == n - 1,
        }
    }
}

impl GenFlags {
    /// The generator options for `seed` (dead ends not yet decided) and
    /// the dead-end rule.
    pub fn options(&self, seed: u64) -> Result<(GenOptions, DeadEnds), CliError> {
        let (w, h) = self
            .size
            .split_once(['x', 'X'])
            .and_then(|(w, h)| Some((w.trim().parse().ok()?, h.trim().parse().ok()?)))
            .ok_or_else(|| CliError::Usage(format!("--size: '{}' is not WxH in mm", self.size)))?;
        let legs = range("--legs", &self.legs)?;
        if legs.0 < 1.0 || legs.0.fract() != 0.0 || legs.1.fract() != 0.0 {
            return Err(CliError::Usage(format!(
                "--legs: '{}' is not a whole number or A..B of them",
                self.legs
            )));
        }
        let dead = match self.dead_ends.as_str() {
            "none" => DeadEnds::None,
            "all" => DeadEnds::All,
            k => match parse_number("--dead-ends", k)? {
                0 => return Err(CliError::Usage("--dead-ends: K must be at least 1".into())),
                n => DeadEnds::Every(n),
            },
        };
        let o = GenOptions {
            seed,
            max_size: (w, h),
            corridor: range("--corridor", &self.corridor)?,
            legs: (legs.0 as usize, legs.1 as usize),
            leg_mm: range("--leg-mm", &self.leg_mm)?,
            dead_end: false,
        };
        Ok((o, dead))
    }
}

/// The text of generated maze `k` of a sweep (`seed` = its maze seed).
pub fn generated_text(flags: &GenFlags, seed: u64, k: u64) -> Result<String, CliError> {
    let (mut o, dead) = flags.options(seed)?;
    o.dead_end = dead.is_dead_end(k);
    mazegen::generate(&o).map_err(|e| CliError::Usage(format!("maze gen: {e}")))
}

/// Run a `maze` subcommand.
pub fn run(cmd: &MazeCommand) -> Result<(), CliError> {
    match cmd {
        MazeCommand::Gen(a) => {
            let (mut o, dead) = a.flags.options(a.seed)?;
            o.dead_end = match dead {
                DeadEnds::None => false,
                DeadEnds::All => true,
                DeadEnds::Every(_) => {
                    return Err(CliError::Usage(
                        "--dead-ends: K is for sweeps; maze gen takes none or all".into(),
                    ))
                }
            };
            let text =
                mazegen::generate(&o).map_err(|e| CliError::Usage(format!("maze gen: {e}")))?;
            match &a.output {
                Some(p) => output::write_all(&[(p.clone(), text.as_bytes())])
                    .map_err(|(p, e)| CliError::write(&p.display().to_string(), e)),
                None => out!("{text}"),
            }
        }
    }
}
