//! A recorded run read back from a bag, for `blade_sim analyze BAG_DIR`.
//!
//! The reader takes what any recorder of the node's topics leaves, the node's own
//! (`--record`) or `ros2 bag record`: it finds the topics by type, not by name, orders by log
//! time, drops duplicates, and takes the last run of the bag (after its last `START` or
//! `RESET` event). It rebuilds the run from the `events` topic (the parameters at the start and
//! every command, at the step where it took effect) by replaying the core, which gives the
//! undamped baseline and the damper velocity (not on `state_batch`) and checks the recording
//! sample by sample against the replay.

use super::{BagError, BagReader, ReadReport};
use crate::analysis::Record;
use crate::config::{ConfigErrors, ParameterSet, Parameters};
use crate::integrator::Simulation;
use crate::model::ContactKind;
use crate::msg::{BladeState, BladeStateBatch, RosMessage, SimulationEvent, from_cdr};
use crate::session::{BLADE_COLUMNS, ColumnValue, EventKind, Session, apply_physics};
use crate::settings::Configuration;
use std::path::Path;

/// A run read from a bag.
#[derive(Debug, Clone)]
pub struct BagRun {
    /// Its samples, the baseline and damper velocity from the replay.
    pub record: Record,
    /// Its parameters at the start (from the events, or given).
    pub parameters: Parameters,
    /// What was found on the way.
    pub report: BagRunReport,
}

/// What reading the run found.
#[derive(Debug, Clone, Default)]
pub struct BagRunReport {
    /// Topic the samples came from.
    pub topic: String,
    /// Its type.
    pub type_name: String,
    /// Samples.
    pub samples: usize,
    /// Messages of that topic used (after dropping duplicates and other runs).
    pub messages: usize,
    /// Events of the run.
    pub events: usize,
    /// Whether the baseline and damper velocity come from a replay of the events.
    pub replayed: bool,
    /// Largest |y1 recorded − y1 replayed| (m).
    pub replay_y1_deviation: Option<f64>,
    /// Largest |y1' recorded − y1' replayed| (m), if the bag carries the baseline.
    pub replay_baseline_deviation: Option<f64>,
    /// Reading the files.
    pub read: ReadReport,
    /// Things the analysis should say.
    pub warnings: Vec<String>,
}

pub(super) fn format_err(path: &Path, message: String) -> BagError {
    BagError::Format {
        path: path.to_path_buf(),
        message,
    }
}

/// [`BagReader::read`], file by file, with a panic of the MCAP reader turned into an error
/// naming the file: mcap 0.26 indexes past its buffer on a record whose length is near 2^64
/// (`9 + len` wraps), and a damaged file must be refused, not crash the reader.
pub(super) fn read_guarded(
    reader: &BagReader,
    mut f: impl FnMut(super::BagMessage<'_>),
) -> Result<ReadReport, BagError> {
    let mut report = ReadReport::default();
    for file in &reader.files {
        let one = BagReader {
            path: file.clone(),
            files: vec![file.clone()],
            metadata: None,
        };
        let read = std::panic::catch_unwind(std::panic::AssertUnwindSafe(|| one.read(&mut f)))
            .map_err(|panic| BagError::Mcap {
            path: file.clone(),
            message: format!(
                "the MCAP reader failed on this file ({}): a record's length or offset runs \
                     past what the file holds; the file is damaged",
                panic_message(panic.as_ref())
            ),
        })??;
        report.messages += read.messages;
        report.files.extend(read.files);
        report.truncated.extend(read.truncated);
    }
    Ok(report)
}

/// The message a panic carried, cut (it is echoed).
fn panic_message(panic: &(dyn std::any::Any + Send)) -> String {
    let text = panic
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| panic.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "a panic".into());
    crate::config::cut(text, 200)
}

/// A message of the three types the reader takes: log time, order read, topic, type, CDR.
type Raw = (u64, usize, String, String, Vec<u8>);

/// Samples as the bag holds them: their times, and in `record` every column of
/// [`BLADE_COLUMNS`] that an analysis [`Record`] keeps, taken from the message field the table
/// names (NaN where the messages do not carry one: `BladeStateBatch` has no damper velocity),
/// and the contact state.
#[derive(Debug, Default)]
struct Samples {
    time: Vec<f64>,
    record: Record,
}

impl Samples {
    fn len(&self) -> usize {
        self.time.len()
    }

    fn is_empty(&self) -> bool {
        self.time.is_empty()
    }

    fn first_time(&self) -> Option<f64> {
        self.time.first().copied()
    }

    fn last_time(&self) -> Option<f64> {
        self.time.last().copied()
    }

    fn clear(&mut self) {
        *self = Self::default();
    }

    /// Appends `more`.
    fn append(&mut self, more: Samples) {
        let Samples { time, mut record } = more;
        self.time.extend(time);
        for c in BLADE_COLUMNS {
            if let (Some((to, _)), Some((from, _))) =
                (self.record.signal_mut(c.name), record.signal_mut(c.name))
            {
                to.append(from);
            }
        }
        self.record.contact.extend(record.contact);
    }

    /// Appends the sample at `time` whose column values `number` gives by message field
    /// (`None` where the message has no such field); a contact state that is not one is an
    /// error naming it.
    fn push(&mut self, time: f64, number: impl Fn(&str) -> Option<f64>) -> Result<(), String> {
        for c in BLADE_COLUMNS {
            let value = c.field.and_then(&number).unwrap_or(f64::NAN);
            if let Some((values, _)) = self.record.signal_mut(c.name) {
                values.push(value);
            } else if let ColumnValue::Label { names, .. } = c.value {
                // The one label column, the contact state, by its index in the table's names.
                let kind = (value >= 0.0 && value.fract() == 0.0)
                    .then(|| ContactKind::ALL.get(value as usize))
                    .flatten()
                    .ok_or_else(|| {
                        format!(
                            "{} {value} at t = {time} s: allowed are 0 to {} ({})",
                            c.field.unwrap_or(c.name),
                            names.len() - 1,
                            names.join(", ")
                        )
                    })?;
                self.record.contact.push(*kind);
            }
        }
        self.time.push(time);
        Ok(())
    }
}

/// Reads the last run of bag `path`. `topic` picks the sample topic when the bag holds
/// several blades; `given` replaces the parameters of the events.
pub fn read_run(
    path: &Path,
    topic: Option<&str>,
    given: Option<Parameters>,
) -> Result<BagRun, BagError> {
    let (raw, read) = read_messages(path)?;
    let mut report = BagRunReport {
        read,
        ..Default::default()
    };
    for (file, e) in &report.read.truncated {
        report.warnings.push(format!(
            "{}: ends early ({e}); read up to its last complete chunk",
            file.display()
        ));
    }

    let (sample_topic, sample_type) = find_sample_topic(path, &raw, topic)?;
    let event_topic = find_event_topic(&raw, &sample_topic);
    let walked = last_run(path, &raw, &sample_topic, event_topic.as_deref())?;
    let (samples, events) = (walked.samples, walked.events);
    let interval = walked
        .interval
        .filter(|_| samples.len() >= 2)
        .ok_or_else(|| {
            format_err(
                path,
                format!(
                    "{sample_topic}: fewer than two samples in the bag's last run{}: nothing to analyse",
                    walked
                        .start
                        .map(|t| format!(" (after the START or RESET event at t = {t} s)"))
                        .unwrap_or_default()
                ),
            )
        })?;
    if sample_type == BladeState::ros_type() {
        report.warnings.push(format!(
            "samples from {sample_topic} (BladeState at publish_rate, every {interval} s); record state_batch for every sample at batch.sample_rate"
        ));
    }
    report.topic = sample_topic.clone();
    report.type_name = sample_type.clone();
    report.samples = samples.len();
    report.messages = walked.messages;
    report.events = events.len();

    let (parameters, from_start) = run_parameters(path, given, &events, event_topic.as_deref())?;

    // Replay the run from its events.
    let run = LastRun {
        topic: &sample_topic,
        samples: &samples,
        events: &events,
        interval,
    };
    let Replayed {
        v2,
        undamped_y1,
        undamped_v1,
    } = replay(path, &parameters, from_start, &run, &mut report)?;
    let start_time = samples.time[0];
    let mut record = samples.record;
    record.start_time = start_time;
    record.interval = interval;
    // The replay's damper velocity where there was one, else the recorded one (BladeState
    // carries it, BladeStateBatch does not).
    for (recorded, replayed) in record.v2.iter_mut().zip(v2) {
        if replayed.is_finite() {
            *recorded = replayed;
        }
    }
    record.undamped_y1 = undamped_y1;
    record.undamped_v1 = undamped_v1;
    Ok(BagRun {
        record,
        parameters,
        report,
    })
}

/// The bag's messages of our sample and event types, in log-time order (stable: a
/// `ros2 bag record` bag may hold channels in any order), and what reading found.
fn read_messages(path: &Path) -> Result<(Vec<Raw>, ReadReport), BagError> {
    let reader = BagReader::open(path)?;
    let types = [
        BladeStateBatch::ros_type(),
        BladeState::ros_type(),
        SimulationEvent::ros_type(),
    ];
    let mut raw: Vec<Raw> = Vec::new();
    let read = read_guarded(&reader, |m| {
        if types.iter().any(|t| *t == m.type_name) {
            raw.push((
                m.log_time,
                raw.len(),
                m.topic.to_string(),
                m.type_name.to_string(),
                m.data.to_vec(),
            ));
        }
    })?;
    raw.sort_by_key(|r| (r.0, r.1));
    Ok((raw, read))
}

/// The bag's last run: its samples on `sample_topic` and its events on `event_topic`.
struct Walked {
    samples: Samples,
    events: Vec<SimulationEvent>,
    /// The sample interval the messages state (s).
    interval: Option<f64>,
    /// Sample messages taken.
    messages: usize,
    /// Time of the START or RESET event that began it (s).
    start: Option<f64>,
}

/// Walks `raw` in log order: a START or RESET event, or time running back, starts a new run;
/// samples delivered twice are taken once, and a gap in them is an error.
fn last_run(
    path: &Path,
    raw: &[Raw],
    sample_topic: &str,
    event_topic: Option<&str>,
) -> Result<Walked, BagError> {
    let event_type = SimulationEvent::ros_type();
    let mut w = Walked {
        samples: Samples::default(),
        events: Vec::new(),
        interval: None,
        messages: 0,
        start: None,
    };
    let mut next_time = f64::NEG_INFINITY;
    let mut seen_events: std::collections::HashSet<u64> = std::collections::HashSet::new();
    for (_, _, t, ty, data) in raw {
        if Some(t.as_str()) == event_topic && *ty == event_type {
            let e: SimulationEvent = from_cdr(data).map_err(|m| format_err(path, m))?;
            // A latched topic is delivered again to late joiners: each event once.
            if !seen_events.insert(e.sequence) {
                continue;
            }
            if matches!(
                EventKind::from_u8(e.kind),
                Some(EventKind::Start | EventKind::Reset)
            ) {
                w.samples.clear();
                w.events.clear();
                w.messages = 0;
                w.interval = None;
                next_time = f64::NEG_INFINITY;
                w.start = Some(e.header.stamp.seconds());
            }
            w.events.push(e);
            continue;
        }
        if t != sample_topic {
            continue;
        }
        let last_time = w.samples.last_time();
        let (batch, start, period) = decode_samples(path, ty, data, sample_topic, last_time)?;
        if batch.is_empty() {
            continue;
        }
        let tol = 1e-7;
        if start < next_time - tol {
            if start < w.samples.first_time().unwrap_or(f64::INFINITY) - tol {
                // Time ran back with no reset event seen: a new run.
                w.samples.clear();
                w.events.clear();
                w.messages = 0;
                w.interval = None;
            } else {
                // Already have it (delivered twice).
                continue;
            }
        }
        if let (Some(dt), Some(last)) = (w.interval, w.samples.last_time())
            && period.is_finite()
            && (start - last - dt).abs() > 1e-6 * dt.max(1e-9) + 1e-9
        {
            return Err(format_err(
                path,
                format!(
                    "{sample_topic}: samples missing between t = {last} s and {start} s (every {dt} s expected); the recording is not complete"
                ),
            ));
        }
        if w.interval.is_none() && period.is_finite() && period > 0.0 {
            w.interval = Some(period);
        }
        next_time = batch.last_time().unwrap_or(start) + period.max(0.0);
        w.samples.append(batch);
        w.messages += 1;
    }
    Ok(w)
}

/// The run's parameters: `given`, else those of its first event (a START or RESET at step 0);
/// and whether it has that event (a replay needs it).
pub(super) fn run_parameters(
    path: &Path,
    given: Option<Parameters>,
    events: &[SimulationEvent],
    event_topic: Option<&str>,
) -> Result<(Parameters, bool), BagError> {
    let first_event = events.first().filter(|e| {
        matches!(
            EventKind::from_u8(e.kind),
            Some(EventKind::Start | EventKind::Reset)
        ) && e.step == 0
    });
    let parameters = match (given, first_event) {
        (Some(p), _) => p,
        (None, Some(e)) => event_parameters(&e.parameters, "the bag's START event")
            .map_err(|err| format_err(path, format!("parameters of the START event: {err}")))?,
        (None, None) => {
            return Err(format_err(
                path,
                format!(
                    "no START or RESET event on {} before the samples: the run's parameters are unknown; record the node's `events` topic from the start, or give them with --params FILE",
                    event_topic.unwrap_or("events")
                ),
            ));
        }
    };
    Ok((parameters, first_event.is_some()))
}

/// The damper velocity and the undamped baseline (y1', ẏ1') at each sample, from a replay of
/// the run's events from its parameters, with the replay's deviation from the recording in
/// `report`. Without a START event, or with a sample interval that is not a whole number of
/// steps, there is no replay: the recorded baseline, NaN for the rest, and a warning.
fn replay(
    path: &Path,
    parameters: &Parameters,
    has_start: bool,
    run: &LastRun<'_>,
    report: &mut BagRunReport,
) -> Result<Replayed, BagError> {
    let LastRun {
        topic: sample_topic,
        samples,
        events,
        interval,
    } = *run;
    let h = parameters.integration.step;
    let every = (interval / h).round() as u64;
    // The replay steps to the last sample: bounded by what the samples span.
    let last_step = samples.last_time().map(|t| t / h).unwrap_or(0.0);
    if !(last_step.is_finite() && (0.0..1e12).contains(&last_step)) {
        return Err(format_err(
            path,
            format!(
                "{sample_topic}: a sample at t = {} s: not a time a run reaches",
                samples.last_time().unwrap_or(f64::NAN)
            ),
        ));
    }
    let replay_ok = has_start
        && every >= 1
        && ((every as f64 * h) - interval).abs() < 1e-9 * interval.max(1.0) + 1e-12;
    let mut v2 = vec![f64::NAN; samples.len()];
    let recorded = &samples.record;
    let mut undamped_y1: Vec<f64> = recorded.undamped_y1.clone();
    let mut undamped_v1 = vec![f64::NAN; samples.len()];
    if replay_ok {
        let mut session = Session::new(parameters).with_baseline(true);
        let mut current = parameters.clone();
        let mut pending = events.iter().skip(1).peekable();
        let (mut dev_y1, mut dev_base) = (0.0f64, 0.0f64);
        let mut has_recorded_baseline = false;
        for (i, &time) in samples.time.iter().enumerate() {
            let target = (time / h).round() as u64;
            // The events due at the current step, as the node applied them before stepping.
            let mut apply_due = |session: &mut Session| -> Result<(), BagError> {
                let done = session.system().steps();
                while let Some(e) = pending.next_if(|e| e.step <= done) {
                    apply_event(session.system_mut(), &mut current, e)
                        .map_err(|m| format_err(path, m))?;
                }
                Ok(())
            };
            while session.system().steps() < target {
                apply_due(&mut session)?;
                if let Err(d) = session.advance() {
                    return Err(format_err(path, format!("the replay of the events: {d}")));
                }
            }
            apply_due(&mut session)?;
            let r = session.system().sample();
            v2[i] = r.v2;
            undamped_v1[i] = r.undamped_v1;
            dev_y1 = dev_y1.max((r.y1 - recorded.y1[i]).abs());
            if recorded.undamped_y1[i].is_finite() {
                has_recorded_baseline = true;
                dev_base = dev_base.max((r.undamped_y1 - recorded.undamped_y1[i]).abs());
            }
            undamped_y1[i] = r.undamped_y1;
        }
        report.replayed = true;
        report.replay_y1_deviation = Some(dev_y1);
        report.replay_baseline_deviation = has_recorded_baseline.then_some(dev_base);
        let scale = recorded.y1.iter().map(|y| y.abs()).fold(0.0, f64::max);
        if dev_y1 > 1e-9 * scale.max(1e-12) {
            report.warnings.push(format!(
                "the replay of the events differs from the recording by up to {dev_y1:.3e} m in y1: the events may be incomplete (record them from the start)"
            ));
        }
    } else {
        report.warnings.push(
            "no replay (no START event, or the sample interval is not a whole number of integration steps): the baseline and the damper velocity are the recorded ones (BladeStateBatch has no damper velocity: unknown)"
                .into(),
        );
    }
    Ok(Replayed {
        v2,
        undamped_y1,
        undamped_v1,
    })
}

/// The bag's last run as read: its sample topic, samples, events and sample interval (s).
#[derive(Clone, Copy)]
struct LastRun<'a> {
    topic: &'a str,
    samples: &'a Samples,
    events: &'a [SimulationEvent],
    interval: f64,
}

/// What a replay gives each sample: the damper velocity (m/s) and the undamped baseline
/// y1' (m), ẏ1' (m/s); NaN where there was no replay.
struct Replayed {
    v2: Vec<f64>,
    undamped_y1: Vec<f64>,
    undamped_v1: Vec<f64>,
}

/// The topics of type `ty` in `raw`, sorted, each once.
fn topics_of(raw: &[Raw], ty: &str) -> Vec<String> {
    let mut t: Vec<String> = raw
        .iter()
        .filter(|r| r.3 == ty)
        .map(|r| r.2.clone())
        .collect();
    t.sort();
    t.dedup();
    t
}

/// The sample topic and its type: `topic` if given, else the one `state_batch`, else the one
/// `state` (by type, so remapped names work); several blades need `topic`.
fn find_sample_topic(
    path: &Path,
    raw: &[Raw],
    topic: Option<&str>,
) -> Result<(String, String), BagError> {
    let (batch_type, state_type) = (BladeStateBatch::ros_type(), BladeState::ros_type());
    let batches = topics_of(raw, &batch_type);
    let states = topics_of(raw, &state_type);
    Ok(match topic {
        Some(t) => {
            let ty = raw
                .iter()
                .find(|r| r.2 == t)
                .map(|r| r.3.clone())
                .ok_or_else(|| {
                    format_err(
                        path,
                        format!(
                            "no topic {t} of type {batch_type} or {state_type}; the bag has {}",
                            batches
                                .iter()
                                .chain(&states)
                                .cloned()
                                .collect::<Vec<_>>()
                                .join(", ")
                        ),
                    )
                })?;
            (t.to_string(), ty)
        }
        None => match (batches.as_slice(), states.as_slice()) {
            ([one], _) => (one.clone(), batch_type.clone()),
            ([], [one]) => (one.clone(), state_type.clone()),
            ([], []) => {
                return Err(format_err(
                    path,
                    format!(
                        "no {batch_type} or {state_type} topic: nothing to analyse here (a \
                         bag of the bladed disc, disc_state_batch, is read by blade_sim disc \
                         analyze)"
                    ),
                ));
            }
            (b, s) => {
                let all = if b.is_empty() { s } else { b };
                return Err(format_err(
                    path,
                    format!(
                        "several blades in this bag ({}): pick one with --topic",
                        all.join(", ")
                    ),
                ));
            }
        },
    })
}

/// The events topic of the sample topic's node: its namespace + `/events`.
fn find_event_topic(raw: &[Raw], sample_topic: &str) -> Option<String> {
    let ns = sample_topic.rsplit_once('/').map(|(a, _)| a).unwrap_or("");
    topics_of(raw, &SimulationEvent::ros_type())
        .iter()
        .find(|t| t.rsplit_once('/').map(|(a, _)| a).unwrap_or("") == ns)
        .cloned()
}

/// The samples of one `state_batch` or `state` message, its first time and its sample period
/// (a `state`'s from the previous sample at `last_time`, NaN for the first).
fn decode_samples(
    path: &Path,
    ty: &str,
    data: &[u8],
    sample_topic: &str,
    last_time: Option<f64>,
) -> Result<(Samples, f64, f64), BagError> {
    let mut batch = Samples::default();
    let (start, period) = if *ty == BladeStateBatch::ros_type() {
        let b: BladeStateBatch = from_cdr(data).map_err(|m| format_err(path, m))?;
        // Every column the batch carries has one value a sample.
        let lengths: Vec<usize> = BLADE_COLUMNS
            .iter()
            .filter_map(|c| c.field.and_then(|f| b.numbers_len(f)))
            .collect();
        let n = lengths.first().copied().unwrap_or(0);
        if lengths.iter().any(|&c| c != n) {
            return Err(format_err(
                path,
                format!(
                    "{sample_topic} at t = {} s: columns of different lengths",
                    b.header.stamp.seconds()
                ),
            ));
        }
        let t0 = b.header.stamp.seconds();
        if !(b.sample_period.is_finite() && b.sample_period > 0.0 && t0.is_finite()) {
            return Err(format_err(
                path,
                format!(
                    "{sample_topic}: a batch at t = {t0} s with sample_period {}: a finite period > 0 is expected",
                    b.sample_period
                ),
            ));
        }
        for i in 0..n {
            batch
                .push(t0 + i as f64 * b.sample_period, |f| b.number_at(f, i))
                .map_err(|m| format_err(path, m))?;
        }
        (t0, b.sample_period)
    } else {
        let s: BladeState = from_cdr(data).map_err(|m| format_err(path, m))?;
        let t0 = s.header.stamp.seconds();
        batch
            .push(t0, |f| s.number(f))
            .map_err(|m| format_err(path, m))?;
        let period = last_time.map(|l| t0 - l).unwrap_or(f64::NAN);
        (t0, period)
    };
    Ok((batch, start, period))
}

/// The simulation's parameters from an event's parameters file, which holds every parameter
/// of the node that recorded it (its settings too).
fn event_parameters(yaml: &str, source: &str) -> Result<Parameters, ConfigErrors> {
    Configuration::default()
        .with_yaml(yaml, source, "/blade_node")
        .map(|c| c.physics)
}

/// Applies one recorded event to a replay, as the node's simulation thread applied it.
fn apply_event(
    sim: &mut Simulation,
    current: &mut Parameters,
    e: &SimulationEvent,
) -> Result<(), String> {
    let kind = EventKind::from_u8(e.kind)
        .ok_or_else(|| format!("event kind {}: allowed are 0 to 6", e.kind))?;
    match kind {
        EventKind::DiscSpeed => sim.command_disc_speed(e.target_speed, e.ramp_time),
        EventKind::Excitation | EventKind::Parameters => {
            let next = event_parameters(&e.parameters, "a bag event")
                .map_err(|err| format!("parameters of the event at step {}: {err}", e.step))?;
            apply_physics(sim, current, &next);
            *current = next;
        }
        EventKind::Start | EventKind::Reset | EventKind::Pause | EventKind::Resume => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::msg::{Time, cdr};

    fn batch(n: usize) -> BladeStateBatch {
        let mut b = BladeStateBatch {
            sample_period: 1e-4,
            ..BladeStateBatch::default()
        };
        b.header.stamp = Time::from_seconds(1.0);
        for c in BLADE_COLUMNS {
            for i in 0..n {
                if let Some(f) = c.field {
                    b.push_number(f, if f == "contact_state" { 1.0 } else { i as f64 });
                }
            }
        }
        b
    }

    fn decode(m: &BladeStateBatch) -> Result<Samples, String> {
        decode_samples(
            Path::new("bag"),
            &BladeStateBatch::ros_type(),
            &cdr(m),
            "/state_batch",
            None,
        )
        .map(|(s, _, _)| s)
        .map_err(|e| e.to_string())
    }

    #[test]
    fn a_batch_gives_its_columns_and_nan_for_what_it_does_not_carry() {
        let s = decode(&batch(3)).unwrap();
        assert_eq!(s.time, [1.0, 1.0001, 1.0002]);
        assert_eq!(s.record.y1, [0.0, 1.0, 2.0]);
        assert_eq!(s.record.undamped_y1, [0.0, 1.0, 2.0]);
        assert_eq!(s.record.contact, [ContactKind::Slip; 3]);
        // No damper velocity on state_batch.
        assert!(s.record.v2.iter().all(|v| v.is_nan()) && s.record.v2.len() == 3);
        let m = blade_state_one();
        let (one, _, _) = decode_samples(
            Path::new("bag"),
            &BladeState::ros_type(),
            &cdr(&m),
            "/state",
            Some(0.5),
        )
        .unwrap();
        assert_eq!(one.record.v2, [m.damper_velocity]);
        assert_eq!(one.time, [2.0]);
    }

    fn blade_state_one() -> BladeState {
        let mut m = BladeState {
            blade_displacement: 1e-3,
            damper_velocity: -0.25,
            contact_state: 2,
            ..BladeState::default()
        };
        m.header.stamp = Time::from_seconds(2.0);
        m
    }

    #[test]
    fn bad_batches_are_errors_naming_what_is_wrong() {
        let mut b = batch(3);
        b.normal_load.pop();
        let e = decode(&b).unwrap_err();
        assert!(e.contains("columns of different lengths"), "{e}");
        let mut b = batch(3);
        b.contact_state[1] = 7;
        let e = decode(&b).unwrap_err();
        assert!(
            e.contains(
                "contact_state 7 at t = 1.0001 s: allowed are 0 to 2 (stick, slip, separated)"
            ),
            "{e}"
        );
        let mut b = batch(2);
        b.sample_period = 0.0;
        let e = decode(&b).unwrap_err();
        assert!(e.contains("a finite period > 0 is expected"), "{e}");
    }
}
