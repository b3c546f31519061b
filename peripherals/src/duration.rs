//! Simulated durations as written in board and scenario files: a number
//! with a unit suffix, `cy` (instruction cycles), `us`, `ms` or `s`
//! (`"2s"`, `"1.5ms"`, `"100 us"`, `"5000cy"`).

/// A parsed duration, kept in its unit until the clock is known.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Duration {
    /// Instruction cycles.
    Cycles(u64),
    /// Seconds.
    Seconds(f64),
}

impl Duration {
    /// Parse `text`; the error says what is wrong (the caller names the
    /// file and key).
    pub fn parse(text: &str) -> Result<Duration, String> {
        let t = text.trim();
        let split = t
            .find(|c: char| c.is_ascii_alphabetic())
            .ok_or_else(|| format!("`{t}` has no unit (cy, us, ms, s)"))?;
        let (num, unit) = (t[..split].trim(), t[split..].trim());
        if unit == "cy" {
            let n: u64 = num
                .replace('_', "")
                .parse()
                .map_err(|_| format!("`{num}` is not a whole number of cycles"))?;
            return Ok(Duration::Cycles(n));
        }
        let scale = match unit {
            "s" => 1.0,
            "ms" => 1e-3,
            "us" => 1e-6,
            _ => return Err(format!("`{unit}` is not a time unit (cy, us, ms, s)")),
        };
        let v: f64 = num
            .replace('_', "")
            .parse()
            .map_err(|_| format!("`{num}` is not a number"))?;
        if !v.is_finite() || v < 0.0 || v * scale > 1e7 {
            return Err(format!("`{t}` is outside 0..=1e7 s"));
        }
        Ok(Duration::Seconds(v * scale))
    }

    /// Instruction cycles at `cycles_per_second`, rounded to the nearest.
    pub fn cycles(self, cycles_per_second: f64) -> u64 {
        match self {
            Duration::Cycles(n) => n,
            Duration::Seconds(s) => (s * cycles_per_second).round() as u64,
        }
    }
}

impl std::fmt::Display for Duration {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Duration::Cycles(n) => write!(f, "{n}cy"),
            Duration::Seconds(s) => write!(f, "{s}s"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units() {
        let cps = 5_000_000.0;
        assert_eq!(Duration::parse("2s").unwrap().cycles(cps), 10_000_000);
        assert_eq!(Duration::parse("1.5ms").unwrap().cycles(cps), 7_500);
        assert_eq!(Duration::parse("100 us").unwrap().cycles(cps), 500);
        assert_eq!(Duration::parse("5_000cy").unwrap().cycles(cps), 5_000);
        assert_eq!(Duration::parse("0.1us").unwrap().cycles(cps), 1); // 0.5 rounds up
    }

    #[test]
    fn errors() {
        assert!(Duration::parse("10").unwrap_err().contains("no unit"));
        assert!(Duration::parse("10min")
            .unwrap_err()
            .contains("not a time unit"));
        assert!(Duration::parse("1.2.3ms")
            .unwrap_err()
            .contains("not a number"));
        assert!(Duration::parse("1.5cy")
            .unwrap_err()
            .contains("whole number"));
        assert!(Duration::parse("-1ms").unwrap_err().contains("outside"));
    }
}
