//! What a run publishes, whatever carries it: the topics and their types, the outputs of a
//! run in publication order ([`Output`]), the messages built from them ([`messages`]) and the
//! stream rates ([`StreamRates`]) by which a run's steps become states and batches. One place
//! for what goes on which topic, shared by the node's DDS publishers, its recorder and the
//! offline recording of `blade_sim run --bag`, so that a recording holds exactly what a
//! subscriber sees. No transport here: the DDS type names and the QoS are the node's.

use crate::config::Parameters;
use crate::integrator::{Sample, Simulation};
use crate::msg::{
    BladeState, BladeStateBatch, Clock, Header, JointState, RosMessage, SimulationEvent,
    SimulationStats, Time, Vector3, Wrench, WrenchStamped,
};
use crate::session::{BLADE_COLUMNS, Batch, Batcher, Event};

/// Messages on a latched topic (`events`) that a late joiner gets (transient local depth).
pub const LATCHED_DEPTH: usize = 1000;

/// Messages a subscriber of a volatile topic keeps by default (rclpy, rclcpp), and the depth
/// the node offers.
pub const VOLATILE_DEPTH: usize = 10;

/// A published topic: its name (relative to the node's namespace unless it starts with `/`)
/// and its type.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct TopicSpec {
    /// Name as the node resolves it.
    pub name: &'static str,
    /// `pkg/Name`.
    pub type_name: &'static str,
    /// Latched: late joiners get the history (QoS transient local).
    pub latched: bool,
}

/// A topic the node publishes (but `/rosout`): one for each kind of [`Message`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Published {
    /// `state`: [`BladeState`] at `publish_rate`.
    State,
    /// `joint_states`: the blade and damper as joints.
    Joints,
    /// `contact_wrench`: the contact force.
    Wrench,
    /// `state_batch`: every sample at `batch.sample_rate`.
    Batch,
    /// `stats`: the pacing statistics.
    Stats,
    /// `events`: the run's history, latched.
    Events,
    /// `/clock`: simulated time.
    Clock,
}

impl Published {
    /// Every topic, in [`PUBLISHED`] order (a topic's index there is `topic as usize`).
    pub const ALL: [Published; 7] = [
        Published::State,
        Published::Joints,
        Published::Wrench,
        Published::Batch,
        Published::Stats,
        Published::Events,
        Published::Clock,
    ];

    /// Its name, type and durability.
    pub const fn spec(self) -> TopicSpec {
        let (name, type_name, latched) = match self {
            Published::State => ("state", BladeState::FULL_NAME, false),
            Published::Joints => ("joint_states", JointState::FULL_NAME, false),
            Published::Wrench => ("contact_wrench", WrenchStamped::FULL_NAME, false),
            Published::Batch => ("state_batch", BladeStateBatch::FULL_NAME, false),
            Published::Stats => ("stats", SimulationStats::FULL_NAME, false),
            Published::Events => ("events", SimulationEvent::FULL_NAME, true),
            Published::Clock => ("/clock", Clock::FULL_NAME, false),
        };
        TopicSpec {
            name,
            type_name,
            latched,
        }
    }
}

/// Every topic the node publishes (but `/rosout`), in [`Published::ALL`] order.
pub const PUBLISHED: [TopicSpec; 7] = {
    let mut out = [Published::State.spec(); 7];
    let mut i = 0;
    while i < Published::ALL.len() {
        out[i] = Published::ALL[i].spec();
        i += 1;
    }
    out
};

/// One message for one of the [`PUBLISHED`] topics.
#[derive(Debug, Clone, PartialEq)]
pub enum Message {
    /// `state`.
    State(BladeState),
    /// `joint_states`.
    Joints(JointState),
    /// `contact_wrench`.
    Wrench(WrenchStamped),
    /// `state_batch`.
    Batch(BladeStateBatch),
    /// `stats`.
    Stats(SimulationStats),
    /// `events`.
    Event(SimulationEvent),
    /// `/clock`.
    Clock(Clock),
}

impl Message {
    /// Its topic.
    pub fn topic(&self) -> Published {
        match self {
            Message::State(_) => Published::State,
            Message::Joints(_) => Published::Joints,
            Message::Wrench(_) => Published::Wrench,
            Message::Batch(_) => Published::Batch,
            Message::Stats(_) => Published::Stats,
            Message::Event(_) => Published::Events,
            Message::Clock(_) => Published::Clock,
        }
    }

    /// Simulated time it refers to (s).
    pub fn time(&self) -> f64 {
        match self {
            Message::State(m) => m.header.stamp.seconds(),
            Message::Joints(m) => m.header.stamp.seconds(),
            Message::Wrench(m) => m.header.stamp.seconds(),
            Message::Batch(m) => m.header.stamp.seconds(),
            Message::Stats(m) => m.header.stamp.seconds(),
            Message::Event(m) => m.header.stamp.seconds(),
            Message::Clock(m) => m.clock.seconds(),
        }
    }

    /// Serialised as on the wire: the CDR little-endian encapsulation header, then the
    /// message (what rosbag2 stores for `cdr` channels).
    pub fn to_cdr(&self) -> Vec<u8> {
        match self {
            Message::State(m) => cdr(m),
            Message::Joints(m) => cdr(m),
            Message::Wrench(m) => cdr(m),
            Message::Batch(m) => cdr(m),
            Message::Stats(m) => cdr(m),
            Message::Event(m) => cdr(m),
            Message::Clock(m) => cdr(m),
        }
    }
}

pub use crate::msg::{CDR_LE_HEADER, cdr, from_cdr};

/// How severe a `/rosout` line is.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Level {
    /// Information.
    Info,
    /// A warning: something refused or not keeping up; the simulation goes on.
    Warn,
    /// An error: the simulation cannot go on as it was (it diverged).
    Error,
}

impl Level {
    /// Warn if `warn`, else Info.
    pub fn warn_if(warn: bool) -> Self {
        if warn { Level::Warn } else { Level::Info }
    }
}

/// What a run hands to its publishers and recordings, in order.
#[derive(Debug, Clone)]
pub enum Output {
    /// A sample at `publish_rate`; `clock` says whether `/clock` goes out with it.
    State {
        /// The sample.
        sample: Sample,
        /// Publish `/clock` too.
        clock: bool,
    },
    /// A full batch (or the partial one before a reset or the end of a recording).
    Batch(Batch),
    /// Pacing statistics (the node's, against the wall clock).
    Stats(SimulationStats),
    /// A change to the simulation.
    Event(Box<Event>),
    /// A line for `/rosout`: its level and text (not recorded).
    Log(Level, String),
}

/// Whole steps between two instants at `rate` (Hz) of simulated time, at least 1.
pub fn steps_per(rate: f64, step: f64) -> u64 {
    ((1.0 / (rate * step)).round() as u64).max(1)
}

/// The stream rates of a parameter set, in integration steps: a state every
/// `publish_every` steps (on the grid of whole multiples from t = 0 or a reset), a batch
/// sample every `batch_every` steps in batches of `batch_len`, and, when every step is
/// recorded (`record.every_step`), batches of `every_step_len` (one batch period).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct StreamRates {
    /// Steps between two published states (`publish_rate`).
    pub publish_every: u64,
    /// Steps between two batch samples (`batch.sample_rate`).
    pub batch_every: u64,
    /// Samples per batch (`batch.period · batch.sample_rate`).
    pub batch_len: usize,
    /// Samples per batch of a recording of every step (`batch.period / integration.step`).
    pub every_step_len: usize,
}

impl StreamRates {
    /// The rates of `p`.
    pub fn of(p: &Parameters) -> Self {
        let h = p.integration.step;
        Self {
            publish_every: steps_per(p.node.publish_rate, h),
            batch_every: steps_per(p.batch.sample_rate, h),
            batch_len: ((p.batch.period * p.batch.sample_rate).round() as usize).max(1),
            every_step_len: ((p.batch.period / h).round() as usize).max(1),
        }
    }

    /// The batcher of the published `state_batch` stream, from `sim`'s current step.
    pub fn batcher(&self, h: f64, sim: &Simulation) -> Batcher {
        Batcher::starting_at(self.batch_every, self.batch_len, h, sim)
    }

    /// The batcher of a recording that batches for itself, from `sim`'s current step: every
    /// step when `every_step`, else the `state_batch` stream's. (A node that publishes
    /// `state_batch` records its published batches instead, unless every step is recorded.)
    pub fn recording_batcher(&self, every_step: bool, h: f64, sim: &Simulation) -> Batcher {
        if every_step {
            Batcher::starting_at(1, self.every_step_len, h, sim)
        } else {
            self.batcher(h, sim)
        }
    }
}

fn frame(t: f64) -> Header {
    Header {
        stamp: Time::from_seconds(t),
        frame_id: "disc".into(),
    }
}

/// `BladeState` from a sample: every column of [`BLADE_COLUMNS`] in its field, the time in the
/// header.
pub fn blade_state(s: &Sample) -> BladeState {
    let mut m = BladeState {
        header: frame(s.time),
        ..BladeState::default()
    };
    for c in BLADE_COLUMNS {
        if let Some(field) = c.field {
            m.set_number(field, c.number(s));
        }
    }
    m
}

/// `BladeStateBatch` from a batch: each column of [`BLADE_COLUMNS`] that the batch message
/// carries (it leaves out `v2`, `relative_displacement` and `disc_acceleration`).
pub fn blade_state_batch(b: &Batch) -> BladeStateBatch {
    let mut m = BladeStateBatch {
        header: frame(b.start_time),
        sample_period: b.sample_period,
        ..BladeStateBatch::default()
    };
    for c in BLADE_COLUMNS {
        let Some(field) = c.field else { continue };
        if m.numbers_len(field).is_none() {
            continue;
        }
        for s in &b.samples {
            m.push_number(field, c.number(s));
        }
    }
    m
}

/// `SimulationEvent` from an event.
pub fn simulation_event(e: &Event) -> SimulationEvent {
    let (target_speed, ramp_time) = e.disc_speed.unwrap_or((f64::NAN, f64::NAN));
    SimulationEvent {
        header: frame(e.time),
        sequence: e.sequence,
        kind: e.kind as u8,
        step: e.step,
        target_speed,
        ramp_time,
        parameters: e
            .parameters
            .as_ref()
            .map(|p| p.to_yaml("/**"))
            .unwrap_or_default(),
    }
}

/// The messages of one output, in publication order; `clock` adds `/clock` to a state.
pub fn messages(o: &Output, clock: bool, mut f: impl FnMut(Message)) {
    match o {
        Output::State {
            sample: s,
            clock: c,
        } => {
            f(Message::State(blade_state(s)));
            f(Message::Joints(JointState {
                header: frame(s.time),
                name: vec!["blade".into(), "damper".into()],
                position: vec![s.y1, s.y2],
                velocity: vec![s.v1, s.v2],
                effort: vec![-s.friction_force, s.friction_force],
            }));
            f(Message::Wrench(WrenchStamped {
                header: frame(s.time),
                wrench: Wrench {
                    force: Vector3 {
                        x: 0.0,
                        y: -s.friction_force,
                        z: s.normal_load,
                    },
                    torque: Vector3::default(),
                },
            }));
            if *c || clock {
                f(Message::Clock(Clock {
                    clock: Time::from_seconds(s.time),
                }));
            }
        }
        Output::Batch(b) => f(Message::Batch(blade_state_batch(b))),
        Output::Stats(s) => f(Message::Stats(s.clone())),
        Output::Event(e) => f(Message::Event(simulation_event(e))),
        Output::Log(..) => {}
    }
}

#[cfg(test)]
mod topic_tests {
    use super::*;

    /// Every column but the time has a field in `BladeState`, each its own; the batch carries
    /// all but three; the messages hold the sample's values, the contact state as its index.
    #[test]
    fn the_messages_carry_the_column_table() {
        let mut seen = std::collections::BTreeSet::new();
        let mut m = BladeState::default();
        let mut b = BladeStateBatch::default();
        let mut in_batch = Vec::new();
        for c in BLADE_COLUMNS {
            let Some(field) = c.field else {
                assert_eq!(c.name, "time");
                continue;
            };
            assert!(seen.insert(field), "{field} twice");
            assert!(m.set_number(field, 1.0), "BladeState has no {field}");
            if b.push_number(field, 1.0) {
                in_batch.push(c.name);
            }
        }
        assert_eq!(seen.len(), BLADE_COLUMNS.len() - 1);
        assert_eq!(
            in_batch,
            [
                "y1",
                "v1",
                "y2",
                "normal_load",
                "friction_force",
                "contact_state",
                "disc_speed",
                "excitation_force",
                "undamped_y1"
            ]
        );
        let p = Parameters::default();
        let mut sim = Simulation::new(p.model(), p.drive(), p.integration()).with_baseline(true);
        for _ in 0..20_000 {
            sim.step();
        }
        let s = sim.sample();
        let m = blade_state(&s);
        assert_eq!(m.header.stamp.seconds(), s.time);
        assert_eq!(
            (
                m.blade_displacement,
                m.damper_velocity,
                m.undamped_blade_displacement
            ),
            (s.y1, s.v2, s.undamped_y1)
        );
        assert_eq!(m.relative_displacement, s.relative_displacement());
        assert_eq!(m.contact_state, s.contact as u8);
        let batch = blade_state_batch(&Batch {
            start_time: s.time,
            sample_period: 1e-4,
            samples: vec![s, s],
        });
        assert_eq!(batch.blade_displacement, [s.y1, s.y1]);
        assert_eq!(batch.contact_state, [s.contact as u8; 2]);
        assert_eq!(batch.undamped_blade_displacement.len(), 2);
    }

    #[test]
    fn every_topic_is_at_its_index_once() {
        for (i, t) in Published::ALL.into_iter().enumerate() {
            assert_eq!(t as usize, i);
            assert_eq!(PUBLISHED[i], t.spec());
        }
        let mut names: Vec<&str> = PUBLISHED.iter().map(|t| t.name).collect();
        names.sort();
        names.dedup();
        assert_eq!(names.len(), Published::ALL.len());
    }
}
