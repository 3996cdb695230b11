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
use crate::config::Parameters;
use crate::integrator::Simulation;
use crate::model::ContactKind;
use crate::msg::{BladeState, BladeStateBatch, RosMessage, SimulationEvent, from_cdr};
use crate::session::{EventKind, Session, apply_physics};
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

fn format_err(path: &Path, message: String) -> BagError {
    BagError::Format {
        path: path.to_path_buf(),
        message,
    }
}

/// [`BagReader::read`], file by file, with a panic of the MCAP reader turned into an error
/// naming the file: mcap 0.26 indexes past its buffer on a record whose length is near 2^64
/// (`9 + len` wraps), and a damaged file must be refused, not crash the reader.
fn read_guarded(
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

struct Sampled {
    time: f64,
    y1: f64,
    v1: f64,
    y2: f64,
    normal_load: f64,
    friction_force: f64,
    contact: u8,
    undamped_y1: f64,
}

/// Reads the last run of bag `path`. `topic` picks the sample topic when the bag holds
/// several blades; `given` replaces the parameters of the events.
pub fn read_run(
    path: &Path,
    topic: Option<&str>,
    given: Option<Parameters>,
) -> Result<BagRun, BagError> {
    let reader = BagReader::open(path)?;
    let batch_type = BladeStateBatch::ros_type();
    let state_type = BladeState::ros_type();
    let event_type = SimulationEvent::ros_type();
    let mut raw: Vec<Raw> = Vec::new();
    let read = read_guarded(&reader, |m| {
        if m.type_name == batch_type || m.type_name == state_type || m.type_name == event_type {
            raw.push((
                m.log_time,
                raw.len(),
                m.topic.to_string(),
                m.type_name.to_string(),
                m.data.to_vec(),
            ));
        }
    })?;
    // Log-time order (stable): a `ros2 bag record` bag may hold channels in any order.
    raw.sort_by_key(|r| (r.0, r.1));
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

    // Walk in log order; a START or RESET event, or time running back, starts a new run.
    let mut samples: Vec<Sampled> = Vec::new();
    let mut events: Vec<SimulationEvent> = Vec::new();
    let mut interval: Option<f64> = None;
    let mut messages = 0usize;
    let mut next_time = f64::NEG_INFINITY;
    let mut run_start: Option<f64> = None;
    let mut seen_events: std::collections::HashSet<u64> = std::collections::HashSet::new();
    for (_, _, t, ty, data) in &raw {
        if Some(t) == event_topic.as_ref() && *ty == event_type {
            let e: SimulationEvent = from_cdr(data).map_err(|m| format_err(path, m))?;
            // A latched topic is delivered again to late joiners: each event once.
            if !seen_events.insert(e.sequence) {
                continue;
            }
            if matches!(
                EventKind::from_u8(e.kind),
                Some(EventKind::Start | EventKind::Reset)
            ) {
                samples.clear();
                events.clear();
                messages = 0;
                interval = None;
                next_time = f64::NEG_INFINITY;
                run_start = Some(e.header.stamp.seconds());
            }
            events.push(e);
            continue;
        }
        if *t != sample_topic {
            continue;
        }
        let last_time = samples.last().map(|l| l.time);
        let (batch, start, period) = decode_samples(path, ty, data, &sample_topic, last_time)?;
        if batch.is_empty() {
            continue;
        }
        let tol = 1e-7;
        if start < next_time - tol {
            if start < samples.first().map(|s| s.time).unwrap_or(f64::INFINITY) - tol {
                // Time ran back with no reset event seen: a new run.
                samples.clear();
                events.clear();
                messages = 0;
                interval = None;
            } else {
                // Already have it (delivered twice).
                continue;
            }
        }
        if let (Some(dt), Some(last)) = (interval, samples.last())
            && period.is_finite()
            && (start - last.time - dt).abs() > 1e-6 * dt.max(1e-9) + 1e-9
        {
            return Err(format_err(
                path,
                format!(
                    "{sample_topic}: samples missing between t = {} s and {} s (every {dt} s expected); the recording is not complete",
                    last.time, start
                ),
            ));
        }
        if interval.is_none() && period.is_finite() && period > 0.0 {
            interval = Some(period);
        }
        next_time = batch.last().map(|s| s.time).unwrap_or(start) + period.max(0.0);
        samples.extend(batch);
        messages += 1;
    }
    let interval = interval.filter(|_| samples.len() >= 2).ok_or_else(|| {
        format_err(
            path,
            format!(
                "{sample_topic}: fewer than two samples in the bag's last run{}: nothing to analyse",
                run_start
                    .map(|t| format!(" (after the START or RESET event at t = {t} s)"))
                    .unwrap_or_default()
            ),
        )
    })?;
    if *sample_type == state_type {
        report.warnings.push(format!(
            "samples from {sample_topic} (BladeState at publish_rate, every {interval} s); record state_batch for every sample at batch.sample_rate"
        ));
    }
    report.topic = sample_topic.clone();
    report.type_name = sample_type.clone();
    report.samples = samples.len();
    report.messages = messages;
    report.events = events.len();

    // Parameters: given, else from the run's first event.
    let first_event = events.first().filter(|e| {
        matches!(
            EventKind::from_u8(e.kind),
            Some(EventKind::Start | EventKind::Reset)
        ) && e.step == 0
    });
    let parameters = match (given, first_event) {
        (Some(p), _) => p,
        (None, Some(e)) => Parameters::default()
            .with_yaml(&e.parameters, "the bag's START event", "/blade_node")
            .map_err(|err| format_err(path, format!("parameters of the START event: {err}")))?,
        (None, None) => {
            return Err(format_err(
                path,
                format!(
                    "no START or RESET event on {} before the samples: the run's parameters are unknown; record the node's `events` topic from the start, or give them with --params FILE",
                    event_topic.as_deref().unwrap_or("events")
                ),
            ));
        }
    };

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
    } = replay(path, &parameters, first_event.is_some(), &run, &mut report)?;
    let contact = samples
        .iter()
        .map(|s| {
            ContactKind::ALL
                .get(s.contact as usize)
                .copied()
                .ok_or_else(|| {
                    format_err(
                        path,
                        format!(
                            "contact_state {} at t = {} s: allowed are 0 to {} ({})",
                            s.contact,
                            s.time,
                            ContactKind::ALL.len() - 1,
                            ContactKind::NAMES.join(", ")
                        ),
                    )
                })
        })
        .collect::<Result<Vec<_>, _>>()?;
    let record = Record {
        start_time: samples[0].time,
        interval,
        y1: samples.iter().map(|s| s.y1).collect(),
        v1: samples.iter().map(|s| s.v1).collect(),
        y2: samples.iter().map(|s| s.y2).collect(),
        v2,
        friction_force: samples.iter().map(|s| s.friction_force).collect(),
        normal_load: samples.iter().map(|s| s.normal_load).collect(),
        contact,
        undamped_y1,
        undamped_v1,
    };
    Ok(BagRun {
        record,
        parameters,
        report,
    })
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
    let last_step = samples.last().map(|s| s.time / h).unwrap_or(0.0);
    if !(last_step.is_finite() && (0.0..1e12).contains(&last_step)) {
        return Err(format_err(
            path,
            format!(
                "{sample_topic}: a sample at t = {} s: not a time a run reaches",
                samples.last().map(|s| s.time).unwrap_or(f64::NAN)
            ),
        ));
    }
    let replay_ok = has_start
        && every >= 1
        && ((every as f64 * h) - interval).abs() < 1e-9 * interval.max(1.0) + 1e-12;
    let mut v2 = vec![f64::NAN; samples.len()];
    let mut undamped_y1: Vec<f64> = samples.iter().map(|s| s.undamped_y1).collect();
    let mut undamped_v1 = vec![f64::NAN; samples.len()];
    if replay_ok {
        let mut session = Session::new(parameters).with_baseline(true);
        let mut current = parameters.clone();
        let mut pending = events.iter().skip(1).peekable();
        let (mut dev_y1, mut dev_base) = (0.0f64, 0.0f64);
        let mut has_recorded_baseline = false;
        for (i, s) in samples.iter().enumerate() {
            let target = (s.time / h).round() as u64;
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
            dev_y1 = dev_y1.max((r.y1 - s.y1).abs());
            if s.undamped_y1.is_finite() {
                has_recorded_baseline = true;
                dev_base = dev_base.max((r.undamped_y1 - s.undamped_y1).abs());
            }
            undamped_y1[i] = r.undamped_y1;
        }
        report.replayed = true;
        report.replay_y1_deviation = Some(dev_y1);
        report.replay_baseline_deviation = has_recorded_baseline.then_some(dev_base);
        let scale = samples.iter().map(|s| s.y1.abs()).fold(0.0, f64::max);
        if dev_y1 > 1e-9 * scale.max(1e-12) {
            report.warnings.push(format!(
                "the replay of the events differs from the recording by up to {dev_y1:.3e} m in y1: the events may be incomplete (record them from the start)"
            ));
        }
    } else {
        report.warnings.push(
            "no replay (no START event, or the sample interval is not a whole number of integration steps): the baseline is the recorded one and the damper velocity is unknown"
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
    samples: &'a [Sampled],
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
                    format!("no {batch_type} or {state_type} topic: nothing to analyse"),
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
) -> Result<(Vec<Sampled>, f64, f64), BagError> {
    let mut batch: Vec<Sampled> = Vec::new();
    let (start, period) = if *ty == BladeStateBatch::ros_type() {
        let b: BladeStateBatch = from_cdr(data).map_err(|m| format_err(path, m))?;
        let n = b.blade_displacement.len();
        let cols = [
            b.blade_velocity.len(),
            b.damper_displacement.len(),
            b.normal_load.len(),
            b.friction_force.len(),
            b.contact_state.len(),
            b.undamped_blade_displacement.len(),
        ];
        if cols.iter().any(|&c| c != n) {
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
            batch.push(Sampled {
                time: t0 + i as f64 * b.sample_period,
                y1: b.blade_displacement[i],
                v1: b.blade_velocity[i],
                y2: b.damper_displacement[i],
                normal_load: b.normal_load[i],
                friction_force: b.friction_force[i],
                contact: b.contact_state[i],
                undamped_y1: b.undamped_blade_displacement[i],
            });
        }
        (t0, b.sample_period)
    } else {
        let s: BladeState = from_cdr(data).map_err(|m| format_err(path, m))?;
        let t0 = s.header.stamp.seconds();
        batch.push(Sampled {
            time: t0,
            y1: s.blade_displacement,
            v1: s.blade_velocity,
            y2: s.damper_displacement,
            normal_load: s.normal_load,
            friction_force: s.friction_force,
            contact: s.contact_state,
            undamped_y1: s.undamped_blade_displacement,
        });
        let period = last_time.map(|l| t0 - l).unwrap_or(f64::NAN);
        (t0, period)
    };
    Ok((batch, start, period))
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
            let next = Parameters::default()
                .with_yaml(&e.parameters, "a bag event", "/blade_node")
                .map_err(|err| format!("parameters of the event at step {}: {err}", e.step))?;
            apply_physics(sim, current, &next);
            *current = next;
        }
        EventKind::Start | EventKind::Reset | EventKind::Pause | EventKind::Resume => {}
    }
    Ok(())
}
