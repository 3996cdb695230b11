//! The ranges of the options that are counts, times and thresholds, checked as clap parses
//! them: a value outside is refused before anything runs or is written (exit 2), with the
//! option, the value as given and the range, e.g. `invalid value '1000000000' for '--points
//! <K>': expected an integer from 1 to 10000`. The options take values that begin with `-`
//! (`allow_hyphen_values`; clap's `allow_negative_numbers` does not take `-1e-6`), so that
//! `--points -3` gets this message too, not "unexpected argument".

/// Most points of a sweep (`sweep`, each of `paper`'s three, `design`): each point is a whole
/// run, 20 s of simulated time by default, so 10 000 are hours of work on a workstation.
pub const MAX_SWEEP_POINTS: usize = 10_000;

/// Most grid points of `frf`'s time domain, and least points of a continued curve (the
/// continuation's own limit).
pub const MAX_FRF_POINTS: usize = 100_000;

/// Most samples of a mistuning study (`disc mistuning`): a million of N = 24 over a band of
/// 2000 points are about three hours on two cores.
pub const MAX_MISTUNING_SAMPLES: usize = 1_000_000;

/// Most harmonics of the balance (its own limit).
pub const MAX_HARMONICS: usize = 256;

/// Most AFT samples per period (the balance's own limit).
pub const MAX_AFT_SAMPLES: usize = 1 << 16;

/// Most simulated time per time-domain point of `frf` and `design` (s): an hour, 1.8e8 steps
/// at the default step and 60 times the default; a point not steady by then will not be.
pub const MAX_POINT_TIME: f64 = 3600.0;

/// A parser of an integer option in `[min, max]`.
pub fn count(
    min: usize,
    max: usize,
) -> impl Fn(&str) -> Result<usize, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        text.trim()
            .parse::<usize>()
            .ok()
            .filter(|n| (min..=max).contains(n))
            .ok_or_else(|| format!("expected an integer from {min} to {max}"))
    }
}

/// A parser of a number option that `admits` and `allowed` describes.
pub fn number(
    admits: fn(f64) -> bool,
    allowed: &'static str,
) -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    move |text: &str| {
        text.trim()
            .parse::<f64>()
            .ok()
            .filter(|x| admits(*x))
            .ok_or_else(|| format!("expected {allowed}"))
    }
}

/// `--flag`: a threshold on the correlation C, strictly between 0 and 1.
pub fn flag() -> impl Fn(&str) -> Result<f64, String> + Clone + Send + Sync + 'static {
    number(
        |x| x > 0.0 && x < 1.0,
        "a number strictly between 0 and 1 (a threshold on the correlation C)",
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_and_numbers_outside_their_range_say_the_range() {
        let points = count(2, 100);
        assert_eq!(points("41"), Ok(41));
        assert_eq!(points(" 100 "), Ok(100));
        for bad in ["1", "101", "-3", "18446744073709551615", "1e9", "x", ""] {
            assert_eq!(
                points(bad),
                Err("expected an integer from 2 to 100".into()),
                "{bad}"
            );
        }
        let f = flag();
        assert_eq!(f("0.999"), Ok(0.999));
        for bad in ["0", "1", "-0.5", "nan", "inf", "1e300"] {
            assert!(
                f(bad).unwrap_err().contains("strictly between 0 and 1"),
                "{bad}"
            );
        }
    }
}
