//! The analyses of paper Section 3: when the blade reaches steady state, how much the damper
//! reduces steady and transient vibration, the spectra, hysteresis loops and phase portraits of
//! the steady state, and sweeps of any parameter.
//!
//! Pure functions over sampled signals ([`Record`]): no I/O, no clock, no threads, except that
//! [`sweep::run_sweep`] runs its points in parallel with rayon. Position in the data flow:
//! samples of a run (from [`crate::integrator::Simulation`] or a `blade_sim run` directory read
//! by the shell) -> [`Record`] -> analyses -> the shells (`blade_sim analyze | sweep | paper`),
//! which write the CSV, plots and report.
//!
//! - [`steady_state`]: t0 by normalised cross-correlation with bisection (Section 3.2), and the
//!   plain linear scan; [`correlation`] holds the NCC itself.
//! - [`reduction`]: E_ds, E_dt, A_ds, A_dt (eq. 8–10) and companions that depend on neither t0
//!   nor the run length.
//! - [`spectrum`], [`hysteresis`], [`phase_portrait`]: the steady state (Fig. 5–8), gathered
//!   for one run by [`steady_response`].
//! - [`run`]: simulate one parameter set into a record and analyse it; the default duration.
//! - [`sweep`] and [`expression`]: parameter sweeps with linked parameters (Fig. 11–16).
//! - [`disc`]: what the bladed disc's figures need of a run (envelopes, the last samples).
//! - [`linear`], [`harmonic_balance`] and [`forced`]: the forced response at constant speed —
//!   closed-form linear limits, harmonic balance with continuation, and the time-domain steady
//!   points that check it (speed and frequency sweeps, step up and down).

pub mod block_cyclic;
pub mod continuation;
pub mod correlation;
pub mod disc;
pub mod disc_balance;
mod error;
pub mod expression;
pub mod forced;
pub mod harmonic_balance;
pub mod hysteresis;
pub mod linear;
pub mod mistuning;
pub mod phase_portrait;
pub mod record;
pub mod reduction;
pub mod run;
pub mod spectrum;
pub mod steady_response;
pub mod steady_state;
pub mod sweep;

pub use error::AnalysisError;
pub use record::{Columns, Record, Recorder};
pub use steady_state::{
    DEFAULT_FLAG, SearchMethod, Signal, SteadyState, SteadyStateSearch, steady_state_time,
};
