//! Errors of the analyses: each says what went wrong and with which numbers.

use thiserror::Error;

/// Why an analysis could not be done.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum AnalysisError {
    /// The simulation's state became non-finite: there is nothing to analyse.
    #[error("{0}")]
    Diverged(crate::integrator::Divergence),
    /// A sink of the run refused a sample (the in-memory record and summary never do; a sink
    /// a caller adds may).
    #[error("{0}")]
    Sink(#[from] crate::session::SinkError),
    /// The record ends before the disc reaches its working speed.
    #[error(
        "the record ends at {end} s, before the disc reaches its working speed (the spin-up ends \
         at {at_speed_from} s): there is no response at that speed to analyse; run longer than \
         the spin-up (at least a few seconds beyond it)"
    )]
    EndsBeforeWorkingSpeed {
        /// Time of the last sample (s).
        end: f64,
        /// End of the spin-up (s).
        at_speed_from: f64,
    },
    /// A setting is out of range.
    #[error("analysis setting {name} = {value}: expected {allowed}")]
    InvalidSetting {
        /// Setting name.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// The excitation period has too few samples for a correlation window.
    #[error(
        "the excitation period spans {samples} samples; at least {minimum} are needed (use a \
         smaller integration.output_every or step)"
    )]
    PeriodTooShort {
        /// Samples per period.
        samples: usize,
        /// Least accepted.
        minimum: usize,
    },
    /// The record is shorter than the analysis needs.
    #[error("{signal}: the record has {samples} samples; at least {needed} are needed")]
    RecordTooShort {
        /// Signal name.
        signal: &'static str,
        /// Samples in the record.
        samples: usize,
        /// Samples needed.
        needed: usize,
    },
    /// The last excitation period of the signal is zero, so nothing correlates with it.
    #[error("{signal}: the reference period (the last excitation period) is zero or not finite")]
    ZeroReference {
        /// Signal name.
        signal: &'static str,
    },
    /// The period before the reference already fails the threshold: no steady state.
    #[error(
        "{signal} is not steady at the end of the run: the period before the last correlates \
         with it only to C = {correlation:.6} (flag {flag}); run longer"
    )]
    NotSteady {
        /// Signal name.
        signal: &'static str,
        /// C of the window just before the reference (-).
        correlation: f64,
        /// Threshold (-).
        flag: f64,
    },
    /// A column the analysis needs was not recorded.
    #[error("the record has no {name} column")]
    MissingSignal {
        /// Column name.
        name: &'static str,
    },
    /// The steady part is shorter than the analysis needs.
    #[error("{what} needs {needed:.6} s of steady state after t0; the record has {available:.6} s")]
    SteadyPartTooShort {
        /// What needed it.
        what: &'static str,
        /// Time needed (s).
        needed: f64,
        /// Time available (s).
        available: f64,
    },
}

impl AnalysisError {
    /// Whether the input cannot be analysed as it is (a record too short or ending in the
    /// spin-up, a period too short for it, a bad setting), rather than the analysis failing on
    /// it: what a command-line tool reports as bad input (exit 2).
    pub fn is_bad_input(&self) -> bool {
        matches!(
            self,
            AnalysisError::EndsBeforeWorkingSpeed { .. }
                | AnalysisError::RecordTooShort { .. }
                | AnalysisError::PeriodTooShort { .. }
                | AnalysisError::InvalidSetting { .. }
        )
    }
}
