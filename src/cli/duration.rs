//! The one parser for every seconds flag (`--timeout`, `--plan-timeout`, `--connect-timeout`,
//! `--read-timeout`, ...): the rule the environment variables follow (`llm::config::checked_seconds`).
//!
//! Used as a clap `value_parser`, so a bad value is reported by clap with the flag's name, exit 2.

use pddl_forge::llm::config::{checked_seconds, SecondsError};

/// Parses a number of seconds: finite, above zero, at most 24 h. Returns the number (the caller
/// turns it into a `Duration`, which cannot panic for a value this parser accepted).
pub fn seconds(s: &str) -> Result<f64, SecondsError> {
    let v: f64 = s
        .trim()
        .parse()
        .map_err(|_| SecondsError::NotANumber(s.to_string()))?;
    checked_seconds(v).map(|_| v)
}

#[cfg(test)]
mod tests {
    use super::seconds;

    #[test]
    fn accepts_positive_finite_seconds_up_to_a_day() {
        assert_eq!(seconds("30"), Ok(30.0));
        assert_eq!(seconds("0.5"), Ok(0.5));
        assert_eq!(seconds("86400"), Ok(86400.0));
    }

    #[test]
    fn refuses_zero_negative_non_finite_huge_and_text() {
        for bad in [
            "0", "-1", "nan", "NaN", "inf", "-inf", "1e20", "86401", "", "ten", "1s",
        ] {
            let e = seconds(bad).expect_err(bad);
            assert!(e.to_string().contains("seconds"), "{bad}: {e}");
        }
    }
}
