//! What a run publishes, whatever carries it: the topics and their types, the outputs of a
//! run in publication order ([`Output`]), the messages built from them ([`messages`]) and the
//! stream rates ([`StreamRates`]) by which a run's steps become states and batches. One place
//! for what goes on which topic, shared by the node's DDS publishers, its recorder and the
//! offline recording of `blade_sim run --bag`, so that a recording holds exactly what a
//! subscriber sees. No transport here: the DDS type names and the QoS are the node's.

use crate::config::ParameterSet;
use crate::integrator::{DiscSample, DiscSimulation, Sample, Simulation};
use crate::msg::{
    BladeState, BladeStateBatch, BladedDiscState, BladedDiscStateBatch, Clock, Header, JointState,
    RosMessage, SimulationEvent, SimulationStats, Time, Vector3, Wrench, WrenchStamped,
};
use crate::session::{
    BLADE_COLUMNS, Batch, Batcher, DISC_COLUMNS, Event, SECTOR_COLUMNS, SectorRow, System,
};
use crate::settings::Configuration;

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
    /// `disc_state`: [`BladedDiscState`] at `publish_rate` (the bladed disc, `disc.blades` ≥ 2).
    DiscState,
    /// `disc_state_batch`: every sample of the disc at `batch.sample_rate`.
    DiscBatch,
}

impl Published {
    /// Every topic, in [`PUBLISHED`] order (a topic's index there is `topic as usize`).
    pub const ALL: [Published; 9] = [
        Published::State,
        Published::Joints,
        Published::Wrench,
        Published::Batch,
        Published::Stats,
        Published::Events,
        Published::Clock,
        Published::DiscState,
        Published::DiscBatch,
    ];

    /// The topics of a node of the paper's blade (`disc.blades` 1), in [`ALL`](Self::ALL)
    /// order.
    pub const BLADE: &'static [Published] = &[
        Published::State,
        Published::Joints,
        Published::Wrench,
        Published::Batch,
        Published::Stats,
        Published::Events,
        Published::Clock,
    ];

    /// The topics of a node of the bladed disc (`disc.blades` ≥ 2), in [`ALL`](Self::ALL)
    /// order: the disc's state and batches instead of the blade's, no `contact_wrench` (2N
    /// contacts are in the state).
    pub const DISC: &'static [Published] = &[
        Published::Joints,
        Published::Stats,
        Published::Events,
        Published::Clock,
        Published::DiscState,
        Published::DiscBatch,
    ];

    /// The topics a node with `c` publishes (but `/rosout`).
    pub fn of(c: &Configuration) -> &'static [Published] {
        if c.physics.bladed_disc_on() {
            Self::DISC
        } else {
            Self::BLADE
        }
    }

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
            Published::DiscState => ("disc_state", BladedDiscState::FULL_NAME, false),
            Published::DiscBatch => ("disc_state_batch", BladedDiscStateBatch::FULL_NAME, false),
        };
        TopicSpec {
            name,
            type_name,
            latched,
        }
    }
}

/// Every topic a node publishes (but `/rosout`), of the blade or of the disc, in
/// [`Published::ALL`] order.
pub const PUBLISHED: [TopicSpec; 9] = {
    let mut out = [Published::State.spec(); 9];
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
    /// `disc_state`.
    DiscState(BladedDiscState),
    /// `disc_state_batch`.
    DiscBatch(BladedDiscStateBatch),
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
            Message::DiscState(_) => Published::DiscState,
            Message::DiscBatch(_) => Published::DiscBatch,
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
            Message::DiscState(m) => m.header.stamp.seconds(),
            Message::DiscBatch(m) => m.header.stamp.seconds(),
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
            Message::DiscState(m) => cdr(m),
            Message::DiscBatch(m) => cdr(m),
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
    /// The bladed disc's sample at `publish_rate`; `clock` as for [`State`](Self::State).
    DiscState {
        /// The sample.
        sample: DiscSample,
        /// Publish `/clock` too.
        clock: bool,
    },
    /// A full batch of the disc (or a partial one, as for [`Batch`](Self::Batch)).
    DiscBatch(Batch<DiscSample>),
    /// Pacing statistics (the node's, against the wall clock).
    Stats(SimulationStats),
    /// A change to the simulation.
    Event(Box<Event<Configuration>>),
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
    /// The rates of `c`.
    pub fn of(c: &Configuration) -> Self {
        let h = c.physics.integration.step;
        let (node, batch) = (&c.settings.node, &c.settings.batch);
        Self {
            publish_every: steps_per(node.publish_rate, h),
            batch_every: steps_per(batch.sample_rate, h),
            batch_len: ((batch.period * batch.sample_rate).round() as usize).max(1),
            every_step_len: ((batch.period / h).round() as usize).max(1),
        }
    }

    /// The batcher of the published `state_batch` stream, from `sim`'s current step.
    pub fn batcher<Y: System>(&self, h: f64, sim: &Y) -> Batcher<Y::Sample> {
        Batcher::starting_at(self.batch_every, self.batch_len, h, sim)
    }

    /// The batcher of a recording that batches for itself, from `sim`'s current step: every
    /// step when `every_step`, else the `state_batch` stream's. (A node that publishes
    /// `state_batch` records its published batches instead, unless every step is recorded.)
    pub fn recording_batcher<Y: System>(
        &self,
        every_step: bool,
        h: f64,
        sim: &Y,
    ) -> Batcher<Y::Sample> {
        if every_step {
            Batcher::starting_at(1, self.every_step_len, h, sim)
        } else {
            self.batcher(h, sim)
        }
    }
}

/// Bytes a queue of outputs between the simulation thread and a consumer (the publisher, a
/// recorder) may hold when full of its largest outputs, the batches ([`output_queue_depth`]).
pub const OUTPUT_QUEUE_BYTES: usize = 256 << 20;

/// The depth of a queue of `c`'s outputs: `most`, or fewer where `c`'s batches are large (a
/// disc's hold a sample of every blade; a recording of every step holds one per step), so that
/// the queue full of batches holds at most [`OUTPUT_QUEUE_BYTES`]; at least 8. The blade's
/// queues keep `most` at any batch the parameters allow.
pub fn output_queue_depth(c: &Configuration, most: usize) -> usize {
    let rates = StreamRates::of(c);
    let len = if c.settings.record.every_step {
        rates.batch_len.max(rates.every_step_len)
    } else {
        rates.batch_len
    };
    let n = c.physics.disc.blades.max(1) as usize;
    let sample = if c.physics.bladed_disc_on() {
        std::mem::size_of::<DiscSample>()
            + n * std::mem::size_of::<crate::integrator::SectorSample>()
    } else {
        std::mem::size_of::<Sample>()
    };
    (OUTPUT_QUEUE_BYTES / (len * sample).max(1)).clamp(8, most.max(8))
}

/// The streams of a run, decided once for every consumer: what each step's sample becomes.
/// A state every `publish_every` steps (on the grid from the start or a reset), the published
/// `state_batch` batches (when batches are published), and a recording's own batches (when it
/// records every step, or when none are published; else it takes the published ones). The
/// node's sink (`node::runner::fanout::Fanout`) adds pacing and the publisher to it; the
/// offline `bag::Recording`, which publishes nothing, writes what it yields into a bag. So a
/// recording of the node from t = 0 and `blade_sim run --bag` hold the same messages.
#[derive(Debug)]
pub struct Streams<S = Sample> {
    rates: StreamRates,
    h: f64,
    to_state: u64,
    published: Option<Batcher<S>>,
    /// A recording in progress: `Some(own batcher, if it batches for itself)`.
    recording: Option<Option<Batcher<S>>>,
    every_step: bool,
}

/// What one sample became ([`Streams::push`]).
#[derive(Debug)]
pub struct Step<S = Sample> {
    /// A published batch completed (also the recording's, unless it batches for itself).
    pub published: Option<Batch<S>>,
    /// A recording's own batch completed.
    pub recorded: Option<Batch<S>>,
    /// This sample is a state instant.
    pub state: bool,
}

impl<S: crate::session::Timed> Streams<S> {
    /// The streams of `c` from `sim`'s current step, publishing batches when `publish_batches`
    /// (the node with `batch.enabled`; never offline).
    pub fn new<Y: System<Sample = S>>(c: &Configuration, publish_batches: bool, sim: &Y) -> Self {
        let rates = StreamRates::of(c);
        let h = c.physics.integration.step;
        Self {
            rates,
            h,
            to_state: rates.publish_every,
            published: publish_batches.then(|| rates.batcher(h, sim)),
            recording: None,
            every_step: false,
        }
    }

    /// The rates in force.
    pub fn rates(&self) -> &StreamRates {
        &self.rates
    }

    /// Takes the next sample `s`.
    #[inline(always)]
    pub fn push(&mut self, s: &S) -> Step<S> {
        let published = self.published.as_mut().and_then(|b| b.push(s));
        let recorded = match &mut self.recording {
            Some(Some(b)) => b.push(s),
            _ => None,
        };
        self.to_state -= 1;
        let state = self.to_state == 0;
        if state {
            self.to_state = self.rates.publish_every;
        }
        Step {
            published,
            recorded,
            state,
        }
    }

    /// The published partial batch so far, taken (before a reset: the samples so far are
    /// data).
    pub fn take_published(&mut self) -> Option<Batch<S>> {
        let b = self.published.as_mut()?.take();
        (!b.samples.is_empty()).then_some(b)
    }

    /// Whether a recording takes the published batches (it has no batcher of its own).
    pub fn recording_takes_published(&self) -> bool {
        matches!(self.recording, Some(None))
    }

    /// A recording starts at `sim`'s current step, of every step when `every_step`: it
    /// batches for itself when it records every step or nothing is published, starting with
    /// the current sample when it is on its grid (so that a recording from t = 0 holds the
    /// initial state as `blade_sim run` writes it).
    pub fn start_recording<Y: System<Sample = S>>(&mut self, every_step: bool, sim: &Y) {
        let own = (every_step || self.published.is_none())
            .then(|| self.rates.recording_batcher(every_step, self.h, sim));
        self.recording = Some(own);
        self.every_step = every_step;
    }

    /// The recording's partial batch so far (its own, or a copy of the published one); the
    /// recording goes on.
    pub fn recording_partial(&mut self) -> Option<Batch<S>> {
        let partial = match self.recording.as_mut()? {
            Some(b) => b.take(),
            None => self
                .published
                .as_ref()
                .map(|b| b.current().clone())
                .unwrap_or_default(),
        };
        (!partial.samples.is_empty()).then_some(partial)
    }

    /// The recording ends: its partial batch, if any.
    pub fn stop_recording(&mut self) -> Option<Batch<S>> {
        let partial = self.recording_partial();
        self.recording = None;
        partial
    }

    /// Whether a recording is in progress.
    pub fn recording(&self) -> bool {
        self.recording.is_some()
    }

    /// The recording ends without its partial batch (its recorder has gone).
    pub fn drop_recording(&mut self) {
        self.recording = None;
    }

    /// Back to t = 0 (`sim` being the new simulation): new batches and the state grid from 0;
    /// a recording goes on with its own batches anew.
    pub fn reset<Y: System<Sample = S>>(&mut self, publish_batches: bool, sim: &Y) {
        self.published = publish_batches.then(|| self.rates.batcher(self.h, sim));
        if self.recording.is_some() {
            self.start_recording(self.every_step, sim);
        }
        self.to_state = self.rates.publish_every;
    }

    /// A new `publish_rate` after `steps` steps (the live one of the stream rates): the next
    /// state on the new grid.
    pub fn set_publish_every(&mut self, every: u64, steps: u64) {
        if every != self.rates.publish_every {
            self.rates.publish_every = every;
            self.to_state = every - steps % every;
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

/// `BladedDiscState` from a disc sample: the disc's columns ([`DISC_COLUMNS`]) in their
/// fields, and each column of [`SECTOR_COLUMNS`] that has a field as an array, sector by
/// sector.
pub fn bladed_disc_state(s: &DiscSample) -> BladedDiscState {
    let mut m = BladedDiscState {
        header: frame(s.time),
        ..BladedDiscState::default()
    };
    for c in DISC_COLUMNS {
        if let Some(field) = c.field {
            m.set_number(field, c.number(s));
        }
    }
    for c in SECTOR_COLUMNS {
        let Some(field) = c.field else { continue };
        for j in 0..s.sectors.len() {
            m.push_number(field, c.number(&SectorRow::of(s, j)));
        }
    }
    m
}

/// `BladedDiscStateBatch` from a batch of the disc: the disc's columns that it carries one per
/// sample, and each sector column it carries sample by sample, N per sample (it leaves out
/// the damper's velocity and `disc_acceleration`).
pub fn bladed_disc_state_batch(b: &Batch<DiscSample>) -> BladedDiscStateBatch {
    let blades = b.samples.first().map_or(0, |s| s.sectors.len());
    let mut m = BladedDiscStateBatch {
        header: frame(b.start_time),
        sample_period: b.sample_period,
        blades: blades as u32,
        ..BladedDiscStateBatch::default()
    };
    for c in DISC_COLUMNS {
        let Some(field) = c.field else { continue };
        if m.numbers_len(field).is_none() {
            continue;
        }
        for s in &b.samples {
            m.push_number(field, c.number(s));
        }
    }
    for c in SECTOR_COLUMNS {
        let Some(field) = c.field else { continue };
        if m.numbers_len(field).is_none() {
            continue;
        }
        for s in &b.samples {
            for j in 0..s.sectors.len() {
                m.push_number(field, c.number(&SectorRow::of(s, j)));
            }
        }
    }
    m
}

/// The name of blade j's joint in `joint_states` (`blade_007`), and of damper j's
/// (`damper_007`), as blade j's file is `blade_007.csv`.
pub fn disc_joint_names(blades: usize) -> Vec<String> {
    (0..blades)
        .map(|j| format!("blade_{j:03}"))
        .chain((0..blades).map(|j| format!("damper_{j:03}")))
        .collect()
}

/// `joint_states` of the disc: the N blades, then the N dampers; the effort on blade j is
/// −(f_A,j + f_B,j−1), on damper j f_A,j + f_B,j.
pub fn disc_joint_state(s: &DiscSample) -> JointState {
    let n = s.sectors.len();
    let blades = s.sectors.iter();
    let effort_on_blade = |j: usize| {
        let before = s.sectors[(j + n - 1) % n].friction_force[1];
        -(s.sectors[j].friction_force[0] + before)
    };
    JointState {
        header: frame(s.time),
        name: disc_joint_names(n),
        position: blades
            .clone()
            .map(|x| x.y1)
            .chain(s.sectors.iter().map(|x| x.y2))
            .collect(),
        velocity: blades
            .clone()
            .map(|x| x.v1)
            .chain(s.sectors.iter().map(|x| x.v2))
            .collect(),
        effort: (0..n)
            .map(effort_on_blade)
            .chain(
                s.sectors
                    .iter()
                    .map(|x| x.friction_force[0] + x.friction_force[1]),
            )
            .collect(),
    }
}

/// A system a node runs: what its samples and batches become ([`Output`]) and the topics that
/// carry them.
pub trait Streamed: System {
    /// The topics of a node running it (but `/rosout`).
    const TOPICS: &'static [Published];
    /// A sample at `publish_rate`; `clock` adds `/clock`.
    fn state(sample: Self::Sample, clock: bool) -> Output;
    /// A batch of its samples.
    fn batch(batch: Batch<Self::Sample>) -> Output;
}

impl Streamed for Simulation {
    const TOPICS: &'static [Published] = Published::BLADE;
    fn state(sample: Sample, clock: bool) -> Output {
        Output::State { sample, clock }
    }
    fn batch(batch: Batch) -> Output {
        Output::Batch(batch)
    }
}

impl Streamed for DiscSimulation {
    const TOPICS: &'static [Published] = Published::DISC;
    fn state(sample: DiscSample, clock: bool) -> Output {
        Output::DiscState { sample, clock }
    }
    fn batch(batch: Batch<DiscSample>) -> Output {
        Output::DiscBatch(batch)
    }
}

/// `SimulationEvent` from an event.
pub fn simulation_event<P: ParameterSet>(e: &Event<P>) -> SimulationEvent {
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
        Output::DiscState {
            sample: s,
            clock: c,
        } => {
            f(Message::DiscState(bladed_disc_state(s)));
            f(Message::Joints(disc_joint_state(s)));
            if *c || clock {
                f(Message::Clock(Clock {
                    clock: Time::from_seconds(s.time),
                }));
            }
        }
        Output::DiscBatch(b) => f(Message::DiscBatch(bladed_disc_state_batch(b))),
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
        let p = crate::config::Parameters::default();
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

    /// The streams of the default parameters: a state every `publish_every` steps, the
    /// published batches, which a recording takes unless it records every step; one of every
    /// step batches for itself, with the sample it started at.
    #[test]
    fn streams_make_states_and_batches_at_their_rates() {
        use crate::config::ParameterSet;
        let c = Configuration::default()
            .with_values([("publish_rate", &crate::config::Value::Double(1000.0))])
            .unwrap();
        let p = &c.physics;
        let mut sim = Simulation::new(p.model(), p.drive(), p.integration());
        let mut streams = Streams::new(&c, true, &sim);
        let rates = *streams.rates();
        assert_eq!((rates.publish_every, rates.batch_every), (50, 5));
        assert!(!streams.recording());
        streams.start_recording(false, &sim);
        assert!(streams.recording_takes_published());
        let (mut states, mut published) = (0, 0);
        for _ in 0..1000 {
            sim.step();
            let made = streams.push(&sim.sample());
            states += usize::from(made.state);
            published += usize::from(made.published.is_some());
            assert!(made.recorded.is_none(), "it takes the published batches");
        }
        assert_eq!(states, 1000 / 50);
        // 1000 steps of 2e-5 s at 10 kHz in batches of 0.01 s (100 samples): two.
        assert_eq!(published, 2);
        let partial = streams.stop_recording().unwrap();
        // A copy of the published batch under way: the sample at step 1000.
        assert_eq!(partial.samples.len(), 1);
        streams.start_recording(true, &sim);
        assert!(!streams.recording_takes_published());
        let mut recorded = 0;
        for _ in 0..1000 {
            sim.step();
            let made = streams.push(&sim.sample());
            recorded += made.recorded.map_or(0, |b| b.samples.len());
        }
        // Batches of every step over one period (500 steps) each, the first from the sample
        // the recording started at: two, and one sample left over.
        assert_eq!(recorded, 1000);
        assert_eq!(streams.stop_recording().map(|b| b.samples.len()), Some(1));
        assert!(!streams.recording());
    }

    /// The disc's messages carry its column tables: every sector column with a field is an
    /// array of N in `BladedDiscState`, sector by sector; the batch holds them sample by sample
    /// (element i N + j); the joints are the N blades then the N dampers, and their efforts
    /// balance. Its streams batch and publish as the blade's do.
    #[test]
    fn the_disc_messages_carry_its_column_tables() {
        let mut p = crate::config::Parameters::default();
        p.disc.blades = 5;
        p.disc.coupling_stiffness = 2e4;
        p.mistuning.scatter = 0.03;
        let mut session = crate::session::Session::disc(&p);
        for _ in 0..30_000 {
            session.advance().unwrap();
        }
        let s = session.system().sample();
        let m = bladed_disc_state(&s);
        assert_eq!(m.header.stamp.seconds(), s.time);
        assert_eq!(
            (m.disc_speed, m.disc_acceleration),
            (s.disc_speed, s.disc_acceleration)
        );
        let mut fields = std::collections::BTreeSet::new();
        for c in SECTOR_COLUMNS {
            let Some(field) = c.field else {
                assert!(
                    ["time", "disc_speed", "disc_acceleration"].contains(&c.name),
                    "{} has no field",
                    c.name
                );
                continue;
            };
            assert!(fields.insert(field), "{field} twice");
            assert_eq!(m.numbers_len(field), Some(5), "{field}");
            for j in 0..5 {
                assert_eq!(
                    m.number_at(field, j),
                    Some(c.number(&SectorRow::of(&s, j))),
                    "{field} of blade {j}"
                );
            }
        }
        assert_eq!(m.contact_state_b[3], s.sectors[3].contact[1] as u8);
        assert_eq!(m.undamped_blade_velocity[4], s.sectors[4].undamped_v1);
        let mut next = s.clone();
        next.time += 1e-4;
        next.sectors[2].y1 = 7.0;
        let b = bladed_disc_state_batch(&Batch {
            start_time: s.time,
            sample_period: 1e-4,
            samples: vec![s.clone(), next],
        });
        assert_eq!((b.blades, b.disc_speed.len()), (5, 2));
        assert_eq!(b.blade_displacement.len(), 10);
        assert_eq!(b.blade_displacement[5 + 2], 7.0);
        assert_eq!(b.blade_displacement[2], s.sectors[2].y1);
        assert_eq!(b.friction_force_b[4], s.sectors[4].friction_force[1]);
        let j = disc_joint_state(&s);
        assert_eq!(j.name, disc_joint_names(5));
        assert_eq!(
            (j.name[0].as_str(), j.name[9].as_str()),
            ("blade_000", "damper_004")
        );
        assert_eq!(
            (j.position[1], j.position[6]),
            (s.sectors[1].y1, s.sectors[1].y2)
        );
        let sum: f64 = j.effort.iter().sum();
        let scale: f64 = j.effort.iter().map(|e| e.abs()).sum();
        assert!(scale > 0.1, "the contacts carry load: {:?}", j.effort);
        assert!(sum.abs() < 1e-12 * scale, "{sum} of {scale}");
        // Blade 0 is pushed by its own contact A and by damper 4's contact B.
        let f = |k: usize, side: usize| s.sectors[k].friction_force[side];
        assert_eq!(j.effort[0], -(f(0, 0) + f(4, 1)));
        // The streams of the disc: states at publish_rate, batches of every sample.
        let c = Configuration {
            physics: p,
            ..Configuration::default()
        };
        let mut streams = Streams::new(&c, true, session.system());
        let (mut states, mut samples) = (0, 0);
        for _ in 0..1000 {
            let made = streams.push(&session.advance().unwrap());
            states += usize::from(made.state);
            samples += made.published.map_or(0, |b| b.samples.len());
        }
        let rates = *streams.rates();
        assert_eq!(states as u64, 1000 / rates.publish_every);
        assert_eq!(samples, 200, "two batches of 100");
        let mut o = Vec::new();
        messages(&DiscSimulation::state(s, false), true, |m| {
            o.push(m.topic())
        });
        assert_eq!(
            o,
            [Published::DiscState, Published::Joints, Published::Clock]
        );
        assert!(o.iter().all(|t| Published::DISC.contains(t)));
    }

    /// The queues of outputs keep their depth for the blade at any batch the parameters
    /// allow, and hold a disc's batches within the byte budget: fewer of them, at least 8.
    #[test]
    fn output_queues_are_bounded_in_bytes() {
        let mut c = Configuration::default();
        assert_eq!(output_queue_depth(&c, 4096), 4096);
        c.settings.record.every_step = true;
        assert_eq!(
            output_queue_depth(&c, 4096),
            4096,
            "a blade's batch of every step"
        );
        c.physics.disc.blades = 24;
        let per_batch = 500
            * (std::mem::size_of::<DiscSample>()
                + 24 * std::mem::size_of::<crate::integrator::SectorSample>());
        let depth = output_queue_depth(&c, 4096);
        assert!(
            depth < 4096 && depth * per_batch <= OUTPUT_QUEUE_BYTES,
            "{depth}"
        );
        assert!(
            (depth + 1) * per_batch > OUTPUT_QUEUE_BYTES,
            "{depth}: as many as fit"
        );
        c.physics.disc.blades = 1024;
        c.settings.batch.period = 0.019;
        assert_eq!(output_queue_depth(&c, 4096), 8, "at least 8");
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
