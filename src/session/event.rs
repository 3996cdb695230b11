//! A run's history: what happened to the simulation, enough from a `Start` or `Reset` on to
//! replay it exactly (the node's `events` topic, a recording's, a replay's).

use crate::config::Parameters;
use crate::integrator::Simulation;

/// What happened to the simulation (the `events` topic): enough, from a `Start` or `Reset`
/// on, to replay the run exactly.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[repr(u8)]
pub enum EventKind {
    /// The simulation started (t = 0).
    Start = 0,
    /// It was reset to t = 0.
    Reset = 1,
    /// A disc speed command took effect.
    DiscSpeed = 2,
    /// An excitation command took effect.
    Excitation = 3,
    /// A parameter set took effect.
    Parameters = 4,
    /// Stepping paused.
    Pause = 5,
    /// Stepping resumed.
    Resume = 6,
}

impl EventKind {
    /// From its wire value.
    pub fn from_u8(v: u8) -> Option<Self> {
        use EventKind::*;
        [
            Start, Reset, DiscSpeed, Excitation, Parameters, Pause, Resume,
        ]
        .into_iter()
        .find(|k| *k as u8 == v)
    }
}

/// One change to the simulation, as it took effect.
#[derive(Debug, Clone, PartialEq)]
pub struct Event {
    /// Number of this event since the thread started (0, 1, ...): a reader drops repeats
    /// (a latched topic delivered twice) by it.
    pub sequence: u64,
    /// What.
    pub kind: EventKind,
    /// Integration steps done before it took effect.
    pub step: u64,
    /// Simulated time at which it took effect (s).
    pub time: f64,
    /// The parameters in force after it.
    pub parameters: Parameters,
    /// For [`EventKind::DiscSpeed`]: target speed (rad/s) and ramp time (s).
    pub disc_speed: Option<(f64, f64)>,
}

/// Applies the physics of parameter set `next` (model and excitation) to `sim`, which runs
/// with `current`, as the node does at a parameter set (and a replay of its events must);
/// true if anything changed.
pub fn apply_physics(sim: &mut Simulation, current: &Parameters, next: &Parameters) -> bool {
    let model = next.model() != current.model();
    let excitation = next.excitation() != current.excitation();
    if model {
        sim.set_model(next.model());
    }
    if excitation {
        sim.set_excitation(next.excitation());
    }
    model || excitation
}
