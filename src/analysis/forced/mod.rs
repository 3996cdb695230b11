//! The forced response at constant disc speed: steady periodic points by time integration,
//! sweeps of them stepped up and down, the frequency-response curve of both methods side by
//! side, and the design curve (resonant peak against a parameter).
//!
//! **Time domain.** Each point integrates the paper's model (event-located RK4 of
//! [`crate::integrator`], stepped by a [`Session`] into a sink holding the period) at constant
//! disc speed under `F0 sin(Ω t)`, with a step that divides
//! the excitation period exactly (the largest not above `max_step`), so that the state one
//! period later is on the grid. After each period the mismatch `r` of the state with the one a
//! period before (displacements relative to the blade's amplitude, velocities to Ω times it)
//! measures how far the response is from periodic; with the contraction per period estimated
//! from successive mismatches, `ρ = r_k / r_{k−1}`, the distance left to the periodic orbit is
//! about `r ρ / (1 − ρ)`, and the point is steady when that is below `tolerance`. Points of a
//! sweep start from the state the previous one ended in (its phase is zero there: whole
//! periods), so multiple solutions and jumps show between the sweep up and the sweep down; the
//! first point starts from the stuck linear response.
//!
//! **Frequency domain.** [`crate::analysis::harmonic_balance`]. The curve is continued over
//! the range; at each time-domain point the balance is also solved from that point's own
//! harmonics, so the two methods are compared on the same orbit (at a frequency with several
//! periodic solutions, the one the sweep landed on).

mod design;
mod floquet;
mod frf;
mod steady;

pub use design::*;
pub use floquet::*;
pub use frf::*;
pub use steady::*;

use crate::analysis::harmonic_balance::{
    HarmonicBalance, HbError, HbSettings, HbSolution, SweepKind, harmonic_convergence,
};
use crate::analysis::linear::{
    LinearContact, harmonic_amplitude, linear_response, undamped_response,
};
use crate::integrator::{Divergence, IntegrationSettings, Sample, Simulation};
use crate::model::{BladeDamper, Contact, ContactKind, DiscMotion, Drive, Excitation, PhaseForm};
use crate::session::{Session, SessionError, Sink, SinkError};
use nalgebra::DVector;
use std::time::Instant;
use thiserror::Error;

/// Why a forced-response point or curve could not be computed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum ForcedError {
    /// The harmonic balance failed.
    #[error(transparent)]
    Hb(#[from] HbError),
    /// The time integration diverged.
    #[error("time domain at Ω = {omega} rad/s: {divergence}")]
    Diverged {
        /// Excitation frequency (rad/s).
        omega: f64,
        /// What diverged.
        divergence: Divergence,
    },
    /// A sink of the session refused a sample (the period's buffer never does).
    #[error("forced response: {0}")]
    Sink(String),
    /// A setting is out of range.
    #[error("forced response: {name} = {value}: expected {allowed}")]
    Invalid {
        /// Setting.
        name: &'static str,
        /// Value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
}
