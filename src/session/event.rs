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
    /// Whether an event of this kind carries the parameters in force after it.
    pub fn carries_parameters(self) -> bool {
        matches!(
            self,
            EventKind::Start | EventKind::Reset | EventKind::Excitation | EventKind::Parameters
        )
    }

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

/// One change to the simulation, as it took effect, with the parameter set `P` in force after
/// it: the simulation's [`Parameters`], or a shell's set that holds them beside its settings
/// (the node's events carry every parameter of the node).
#[derive(Debug, Clone, PartialEq)]
pub struct Event<P = Parameters> {
    /// Number of this event since the thread started (0, 1, ...): a reader drops repeats
    /// (a latched topic delivered twice) by it.
    pub sequence: u64,
    /// What.
    pub kind: EventKind,
    /// Integration steps done before it took effect.
    pub step: u64,
    /// Simulated time at which it took effect (s).
    pub time: f64,
    /// The parameters in force after it, for the kinds that set them (`Start`, `Reset`,
    /// `Excitation`, `Parameters`); `None` for the others, whose parameters are those of the
    /// event before (a disc speed command carries its target in `disc_speed`).
    pub parameters: Option<Box<P>>,
    /// For [`EventKind::DiscSpeed`]: target speed (rad/s) and ramp time (s).
    pub disc_speed: Option<(f64, f64)>,
}

/// Most events a history keeps since its start or reset ([`History`]).
pub const MAX_HISTORY: usize = 10_000;

/// The events since the last start or reset, bounded: enough to replay the run from t = 0
/// while it holds at most [`MAX_HISTORY`] events (the parameters only where they change, so
/// a disc speed command costs its 64 bytes). Past that it lets go of them and says so: a
/// recording started from then on cannot be replayed from t = 0, and a reset starts a complete
/// history again. Memory is bounded by the cap whatever the stream of commands.
#[derive(Debug)]
pub struct History<P = Parameters> {
    events: Vec<Event<P>>,
    /// Events let go of since the last start or reset.
    dropped: u64,
}

impl<P> Default for History<P> {
    fn default() -> Self {
        Self {
            events: Vec::new(),
            dropped: 0,
        }
    }
}

impl<P> History<P> {
    /// Takes `e`; a start or reset begins a new history. True when this event made the
    /// history let go of the earlier ones (once per start or reset).
    pub fn push(&mut self, e: Event<P>) -> bool {
        if matches!(e.kind, EventKind::Start | EventKind::Reset) {
            self.events.clear();
            self.dropped = 0;
        }
        if self.dropped > 0 {
            self.dropped += 1;
            return false;
        }
        if self.events.len() >= MAX_HISTORY {
            self.dropped = self.events.len() as u64 + 1;
            self.events = Vec::new();
            return true;
        }
        self.events.push(e);
        false
    }

    /// The events to replay the run from t = 0, or `None` if they were let go of.
    pub fn complete(&self) -> Option<&[Event<P>]> {
        (self.dropped == 0).then_some(&self.events[..])
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn event(sequence: u64, kind: EventKind) -> Event {
        Event {
            sequence,
            kind,
            step: sequence,
            time: 0.0,
            parameters: kind
                .carries_parameters()
                .then(|| Box::new(Parameters::default())),
            disc_speed: (kind == EventKind::DiscSpeed).then_some((300.0, 1.0)),
        }
    }

    #[test]
    fn a_history_is_complete_up_to_its_cap_and_then_lets_go_until_a_reset() {
        let mut h = History::default();
        assert!(!h.push(event(0, EventKind::Start)));
        for i in 1..MAX_HISTORY as u64 {
            assert!(!h.push(event(i, EventKind::DiscSpeed)));
        }
        let complete = h.complete().expect("complete at the cap");
        assert_eq!(complete.len(), MAX_HISTORY);
        assert_eq!(complete[0].kind, EventKind::Start);
        assert!(
            complete[1].parameters.is_none(),
            "a speed command carries no parameters"
        );
        // One more: it lets go, once, and holds nothing from then on.
        assert!(h.push(event(MAX_HISTORY as u64, EventKind::Excitation)));
        for i in 0..3 * MAX_HISTORY as u64 {
            assert!(!h.push(event(i, EventKind::DiscSpeed)));
        }
        assert!(h.complete().is_none());
        assert!(h.events.capacity() == 0, "memory released");
        // A reset starts a complete history.
        assert!(!h.push(event(0, EventKind::Reset)));
        assert_eq!(h.complete().map(<[Event]>::len), Some(1));
    }
}
