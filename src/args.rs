//! clap value parsers shared by the subcommands: a typed value or the
//! reason it is not one. clap turns the reason into its usage error
//! (`invalid value 'abc' for '--cycles <CYCLES>': REASON`), which
//! `cli::main` prints on one line and exits 2 with.

use picsim_emulator::Part;

use crate::error::number_value;

/// A count or an address: decimal, `0x1F` or `1Fh` (`_` separators
/// allowed).
pub fn number(s: &str) -> Result<u64, String> {
    number_value(s).ok_or_else(|| "not a number (decimal, 0x1F or 1Fh)".to_string())
}

/// `--clock`: an oscillator frequency in Hz, 1 Hz..40 MHz (the
/// PIC16F877A's range).
pub fn clock_hz(s: &str) -> Result<u32, String> {
    let hz = number(s)?;
    if !(1..=40_000_000).contains(&hz) {
        return Err(format!("{hz} Hz is outside 1 Hz..40 MHz"));
    }
    Ok(hz as u32)
}

/// A simulated time in seconds, 0..=1e7 (`--max-time 2.5`).
pub fn seconds(s: &str) -> Result<f64, String> {
    match s.trim().parse::<f64>() {
        Ok(v) if v.is_finite() && (0.0..=1e7).contains(&v) => Ok(v),
        _ => Err("not a number of seconds in 0..=1e7".to_string()),
    }
}

/// Sensor noise, a standard deviation in mV, 0..=10000.
pub fn noise_mv(s: &str) -> Result<f64, String> {
    s.trim()
        .parse::<f64>()
        .ok()
        .filter(|v| (0.0..=10_000.0).contains(v))
        .ok_or_else(|| "not 0..10000 mV".to_string())
}

/// `--chip`: a member of the family, by name (any case).
pub fn part(s: &str) -> Result<Part, String> {
    Part::from_name(s).ok_or_else(|| format!("not one of {}", Part::names()))
}
