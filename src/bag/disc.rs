//! A bladed disc's run read from a bag: the node's (or `blade_sim disc run --bag`'s)
//! `disc_state_batch` messages of the bag's last run, blade by blade, with the parameters of
//! its START or RESET event. Every length is checked against the message's `blades` before it
//! is used, and a gap between batches is refused: the analyses need every sample.

use super::run::{format_err, read_guarded, run_parameters};
use super::{BagError, BagReader, ReadReport};
use crate::analysis::Record;
use crate::config::{MAX_BLADES, Parameters};
use crate::msg::{BladedDiscStateBatch, RosMessage, SimulationEvent, from_cdr};
use crate::session::{ColumnValue, EventKind, SECTOR_COLUMNS};
use std::path::Path;

/// A disc's run read from a bag.
#[derive(Debug, Clone)]
pub struct DiscBagRun {
    /// Blade j's samples, as `blade_sim disc analyze` reads blade j's file (the damper's
    /// velocity is not in the batches: empty).
    pub blades: Vec<Record>,
    /// The run's parameters at its start (from its START or RESET event).
    pub parameters: Parameters,
    /// What was found on the way.
    pub report: DiscBagReport,
}

/// What reading a disc's run found.
#[derive(Debug, Clone, Default)]
pub struct DiscBagReport {
    /// The topic the samples came from.
    pub topic: String,
    /// Samples per blade.
    pub samples: usize,
    /// Batch messages of the last run.
    pub messages: usize,
    /// Events of the last run.
    pub events: usize,
    /// Reading the files.
    pub read: ReadReport,
    /// Things the analysis should say.
    pub warnings: Vec<String>,
}

/// The columns of blade j's file that an analysis [`Record`] keeps and the batch carries:
/// (the record's signal, the batch's field).
fn carried() -> Vec<(&'static str, &'static str)> {
    let probe = BladedDiscStateBatch::default();
    SECTOR_COLUMNS
        .iter()
        .filter(|c| matches!(c.value, ColumnValue::Number(_)))
        .filter(|c| Record::default().signal_mut(c.name).is_some())
        .filter_map(|c| Some((c.name, c.field?)))
        .filter(|(_, field)| probe.numbers_len(field).is_some())
        .collect()
}

/// One batch, checked: its blades, sample period, every per-sector array's length, and every
/// value: finite numbers (NaN allowed in the undamped disc's, off with `simulation.baseline:
/// false`), contact states among the column's labels (stick, slip, separated).
fn checked(path: &Path, topic: &str, b: &BladedDiscStateBatch) -> Result<usize, BagError> {
    let n = b.blades as usize;
    let at = b.header.stamp.seconds();
    let bad = |what: String| format_err(path, format!("{topic}: the batch at t = {at} s {what}"));
    if !(1..=MAX_BLADES).contains(&n) {
        return Err(bad(format!(
            "says blades = {n}: allowed is 1 to {MAX_BLADES}"
        )));
    }
    if !(b.sample_period.is_finite() && b.sample_period > 0.0) {
        return Err(bad(format!(
            "has sample_period = {}: a positive duration is needed",
            b.sample_period
        )));
    }
    let k = b.disc_speed.len();
    if let Some(w) = b.disc_speed.iter().find(|w| !w.is_finite()) {
        return Err(bad(format!(
            "has disc_speed {w}: a finite number is needed"
        )));
    }
    let per_sector = SECTOR_COLUMNS
        .iter()
        .filter_map(|c| Some((c, c.field?)))
        .filter(|(_, f)| b.numbers_len(f).is_some());
    for (c, field) in per_sector {
        let len = b.numbers_len(field).unwrap_or(0);
        if len != k * n {
            return Err(bad(format!(
                "has {len} values of {field}: {k} samples of {n} blades are {}",
                k * n
            )));
        }
        let nan_allowed = c.name.starts_with("undamped_");
        let label = match c.value {
            ColumnValue::Label { names, .. } => Some(names),
            ColumnValue::Number(_) => None,
        };
        for i in 0..len {
            let x = b.number_at(field, i).unwrap_or(f64::NAN);
            let fine = match label {
                Some(names) => x >= 0.0 && (x as usize) < names.len(),
                None => x.is_finite() || (nan_allowed && x.is_nan()),
            };
            if !fine {
                return Err(bad(format!(
                    "has {x} in {field} of blade {} at sample {}: {}",
                    i % n,
                    i / n,
                    match label {
                        Some(names) => format!("a contact state is 0 to {}", names.len() - 1),
                        None => "a finite number is needed".to_string(),
                    }
                )));
            }
        }
    }
    Ok(k)
}

/// Reads the last run of disc bag `path` (a rosbag2 directory or one `.mcap` file).
pub fn read_disc_run(path: &Path) -> Result<DiscBagRun, BagError> {
    let reader = BagReader::open(path)?;
    let (batch_type, event_type) = (
        BladedDiscStateBatch::ros_type(),
        SimulationEvent::ros_type(),
    );
    let mut raw: Vec<(u64, usize, String, bool, Vec<u8>)> = Vec::new();
    let read = read_guarded(&reader, |m| {
        let batch = m.type_name == batch_type;
        if batch || m.type_name == event_type {
            raw.push((
                m.log_time,
                raw.len(),
                m.topic.to_string(),
                batch,
                m.data.to_vec(),
            ));
        }
    })?;
    raw.sort_by_key(|r| (r.0, r.1));
    let mut report = DiscBagReport {
        read,
        ..DiscBagReport::default()
    };
    for (file, e) in &report.read.truncated {
        report.warnings.push(format!(
            "{}: ends early ({e}); read up to its last complete chunk",
            file.display()
        ));
    }
    let mut topics: Vec<&str> = raw.iter().filter(|r| r.3).map(|r| r.2.as_str()).collect();
    topics.sort_unstable();
    topics.dedup();
    let topic = match topics[..] {
        [one] => one.to_string(),
        [] => {
            return Err(format_err(
                path,
                format!(
                    "no {batch_type} messages: record the disc node's disc_state_batch (a node \
                     with disc.blades >= 2), or use blade_sim analyze for a single blade's bag"
                ),
            ));
        }
        ref many => {
            return Err(format_err(
                path,
                format!(
                    "{} topics of {batch_type} ({}): one disc per bag",
                    many.len(),
                    many.join(", ")
                ),
            ));
        }
    };
    // The node's events: the event topic in the batches' namespace (as the single blade's
    // reader finds it, whatever the names were remapped to), each event once (a latched
    // history may be delivered again).
    let namespace = |t: &str| t.rsplit_once('/').map_or("", |(ns, _)| ns).to_string();
    let mut event_topics: Vec<&str> = raw
        .iter()
        .filter(|r| !r.3 && namespace(&r.2) == namespace(&topic))
        .map(|r| r.2.as_str())
        .collect();
    event_topics.sort_unstable();
    event_topics.dedup();
    let event_topic = match event_topics[..] {
        [] => None,
        [one] => Some(one.to_string()),
        ref many => {
            return Err(format_err(
                path,
                format!(
                    "{} topics of {event_type} beside {topic} ({}): which is the disc's is not \
                     known",
                    many.len(),
                    many.join(", ")
                ),
            ));
        }
    };
    // The last run: what follows the last START or RESET event.
    let mut events: Vec<SimulationEvent> = Vec::new();
    let mut batches: Vec<BladedDiscStateBatch> = Vec::new();
    let mut seen = std::collections::BTreeSet::new();
    // The batches of the run so far by their stamps (ns): one delivered twice is taken once.
    let mut stamps = std::collections::BTreeSet::new();
    let mut twice = 0usize;
    for (_, _, t, batch, data) in &raw {
        if *batch {
            if *t != topic {
                continue;
            }
            let b: BladedDiscStateBatch =
                from_cdr(data).map_err(|m| format_err(path, format!("{topic}: {m}")))?;
            checked(path, &topic, &b)?;
            if !stamps.insert((b.header.stamp.sec, b.header.stamp.nanosec)) {
                twice += 1;
                continue;
            }
            batches.push(b);
        } else if Some(t) == event_topic.as_ref() {
            let e: SimulationEvent =
                from_cdr(data).map_err(|m| format_err(path, format!("{t}: {m}")))?;
            if !seen.insert(e.sequence) {
                continue;
            }
            if matches!(
                EventKind::from_u8(e.kind),
                Some(EventKind::Start | EventKind::Reset)
            ) {
                events.clear();
                batches.clear();
                stamps.clear();
            }
            events.push(e);
        }
    }
    if twice > 0 {
        report.warnings.push(format!(
            "{topic}: {twice} batches delivered twice (the same stamp) were taken once"
        ));
    }
    let (parameters, _) = run_parameters(path, None, &events, event_topic.as_deref())?;
    let Some(first) = batches.first() else {
        return Err(format_err(
            path,
            format!("{topic}: no batch in the bag's last run: nothing to analyse"),
        ));
    };
    let (n, period) = (first.blades as usize, first.sample_period);
    if n as i64 != parameters.disc.blades {
        return Err(format_err(
            path,
            format!(
                "{topic}: batches of {n} blades, and the run's parameters say disc.blades = {}",
                parameters.disc.blades
            ),
        ));
    }
    let start_time = first.header.stamp.seconds();
    let mut samples = 0usize;
    // Contiguous, batch after batch: each starts where the last ended (to a thousandth of a
    // sample period; the stamps are whole nanoseconds).
    for b in &batches {
        let at = b.header.stamp.seconds();
        let expected = start_time + samples as f64 * period;
        if b.blades as usize != n || (b.sample_period - period).abs() > 1e-9 * period {
            return Err(format_err(
                path,
                format!(
                    "{topic}: the batch at t = {at} s has {} blades every {} s; the run's first \
                     had {n} every {period} s",
                    b.blades, b.sample_period
                ),
            ));
        }
        if (at - expected).abs() > 1e-3 * period + 1e-9 {
            return Err(format_err(
                path,
                format!(
                    "{topic}: samples missing or repeated: a batch starts at t = {at} s where \
                     the samples so far end at t = {expected} s; a lossless recording (the \
                     node's recorder) has none"
                ),
            ));
        }
        samples += b.disc_speed.len();
    }
    if samples < 2 {
        return Err(format_err(
            path,
            format!("{topic}: fewer than two samples in the bag's last run: nothing to analyse"),
        ));
    }
    let columns = carried();
    let mut blades: Vec<Record> = (0..n)
        .map(|_| Record {
            start_time,
            interval: period,
            ..Record::default()
        })
        .collect();
    for (signal, field) in &columns {
        for (j, record) in blades.iter_mut().enumerate() {
            let Some((values, _)) = record.signal_mut(signal) else {
                continue;
            };
            // Every value was checked with its batch (`checked`).
            values.reserve_exact(samples);
            for b in &batches {
                values.extend(
                    (0..b.disc_speed.len())
                        .map(|i| b.number_at(field, i * n + j).unwrap_or(f64::NAN)),
                );
            }
        }
    }
    report.topic = topic;
    report.samples = samples;
    report.messages = batches.len();
    report.events = events.len();
    Ok(DiscBagRun {
        blades,
        parameters,
        report,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::bag::{BagWriter, Recording, node_topics, root_namespace};
    use crate::session::{Batch, Event, Session, Sink};
    use crate::settings::Configuration;
    use crate::topics::Published;

    fn configuration() -> Configuration {
        let mut c = Configuration::default();
        c.physics.disc.blades = 3;
        c.physics.disc.coupling_stiffness = 2e4;
        c.physics.mistuning.scatter = 0.02;
        c
    }

    /// The first 20 steps' samples of `c`'s disc, and the batch of those from one index to
    /// another, every step a sample.
    fn batches(
        c: &Configuration,
    ) -> (
        Vec<crate::integrator::DiscSample>,
        impl Fn(usize, usize) -> BladedDiscStateBatch,
    ) {
        let mut sim = Session::disc(&c.physics);
        let samples: Vec<_> = (0..20).map(|_| sim.advance().unwrap()).collect();
        let held = samples.clone();
        let batch = move |from: usize, to: usize| {
            crate::topics::bladed_disc_state_batch(&Batch {
                start_time: held[from].time,
                sample_period: 2e-5,
                samples: held[from..to].to_vec(),
            })
        };
        (samples, batch)
    }

    /// A disc recorded as the node records it reads back blade by blade, every sample of the
    /// batch grid equal to the session's.
    #[test]
    fn a_recorded_disc_reads_back_sample_for_sample() {
        let c = configuration();
        let dir = tempfile::tempdir().unwrap();
        let bag = dir.path().join("bag");
        let mut session = Session::disc(&c.physics);
        let mut rec = Recording::create(&bag, &c, session.system()).unwrap();
        let mut grid = Vec::new();
        rec.sample(0, &session.system().sample()).unwrap();
        grid.push(session.system().sample());
        for i in 1..=2_000u64 {
            let s = session.step(&mut rec).unwrap();
            if i % 5 == 0 {
                grid.push(s);
            }
        }
        rec.finish().unwrap();
        let run = read_disc_run(&bag).unwrap();
        assert_eq!(run.blades.len(), 3);
        assert_eq!(run.report.samples, grid.len());
        assert_eq!(run.parameters.disc.blades, 3);
        for (j, r) in run.blades.iter().enumerate() {
            assert_eq!((r.start_time, r.interval), (0.0, 1e-4));
            for (i, s) in grid.iter().enumerate() {
                let x = &s.sectors[j];
                assert_eq!(
                    (
                        r.y1[i],
                        r.v1[i],
                        r.y2[i],
                        r.normal_load[i],
                        r.undamped_y1[i]
                    ),
                    (x.y1, x.v1, x.y2, x.normal_load, x.undamped_y1),
                    "blade {j}, sample {i}"
                );
            }
            assert!(r.v2.is_empty(), "not in the batches");
        }
    }

    /// A bag of batches written by hand: a gap between two, a batch whose arrays are short of
    /// its `blades`, and one of too many blades are refused, each saying what is wrong.
    #[test]
    fn gaps_and_bad_lengths_are_refused_with_why() {
        let c = configuration();
        let (_, batch) = batches(&c);
        let tmp = tempfile::tempdir().unwrap();
        let write = |name: &str, batches: Vec<BladedDiscStateBatch>| {
            let path = tmp.path().join(name);
            let mut w =
                BagWriter::create(&path, node_topics(Published::DISC, root_namespace)).unwrap();
            let at = |t: Published| Published::DISC.iter().position(|p| *p == t).unwrap();
            let start = crate::topics::simulation_event(&Event {
                sequence: 0,
                kind: EventKind::Start,
                step: 0,
                time: 0.0,
                parameters: Some(Box::new(c.clone())),
                disc_speed: None,
            });
            w.write(at(Published::Events), 1, &crate::msg::cdr(&start))
                .unwrap();
            for (i, b) in batches.iter().enumerate() {
                w.write(at(Published::DiscBatch), 2 + i as u64, &crate::msg::cdr(b))
                    .unwrap();
            }
            w.finish().unwrap();
            path
        };
        let whole = write("whole", vec![batch(0, 5), batch(5, 10)]);
        assert_eq!(read_disc_run(&whole).unwrap().report.samples, 10);
        let e = read_disc_run(&write("gap", vec![batch(0, 5), batch(6, 10)]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("samples missing or repeated"), "{e}");
        let mut short = batch(0, 5);
        short.friction_force_a.pop();
        let e = read_disc_run(&write("short", vec![short]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("14 values of friction_force_a: 5 samples of 3 blades are 15"),
            "{e}"
        );
        let mut many = batch(0, 5);
        many.blades = 4000;
        let e = read_disc_run(&write("many", vec![many]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("blades = 4000: allowed is 1 to 1024"), "{e}");
        let mut state = batch(0, 5);
        state.contact_state_b[7] = 7;
        let e = read_disc_run(&write("state", vec![state]))
            .unwrap_err()
            .to_string();
        assert!(
            e.contains("7 in contact_state_b of blade 1 at sample 2: a contact state is 0 to 2"),
            "{e}"
        );
        let mut nan = batch(0, 5);
        nan.blade_displacement[4] = f64::NAN;
        let e = read_disc_run(&write("nan", vec![nan]))
            .unwrap_err()
            .to_string();
        assert!(e.contains("NaN in blade_displacement of blade 1"), "{e}");
    }

    /// `ros2 bag record -a` of a disc node and a fleet node in another namespace, the disc's
    /// latched START delivered twice and one batch twice: the disc's run is read whole, with its
    /// own parameters (not the other node's START, which comes later).
    #[test]
    fn another_nodes_events_and_repeated_messages_leave_the_disc_run_whole() {
        let c = configuration();
        let (samples, batch) = batches(&c);
        let start = |c: &Configuration| {
            crate::msg::cdr(&crate::topics::simulation_event(&Event {
                sequence: 0,
                kind: EventKind::Start,
                step: 0,
                time: 0.0,
                parameters: Some(Box::new(c.clone())),
                disc_speed: None,
            }))
        };
        let tmp = tempfile::tempdir().unwrap();
        let path = tmp.path().join("mixed");
        let mut topics = node_topics(Published::DISC, root_namespace);
        topics.extend(node_topics(Published::BLADE, |n| format!("/fleet/b0/{n}")));
        let at = |t: Published| Published::DISC.iter().position(|p| *p == t).unwrap();
        let other_events = Published::DISC.len()
            + Published::BLADE
                .iter()
                .position(|p| *p == Published::Events)
                .unwrap();
        let mut w = BagWriter::create(&path, topics).unwrap();
        w.write(at(Published::Events), 1, &start(&c)).unwrap();
        w.write(at(Published::DiscBatch), 2, &crate::msg::cdr(&batch(0, 5)))
            .unwrap();
        w.write(at(Published::Events), 3, &start(&c)).unwrap();
        w.write(other_events, 4, &start(&Configuration::default()))
            .unwrap();
        w.write(at(Published::DiscBatch), 5, &crate::msg::cdr(&batch(0, 5)))
            .unwrap();
        w.write(at(Published::DiscBatch), 6, &crate::msg::cdr(&batch(5, 10)))
            .unwrap();
        w.finish().unwrap();
        let run = read_disc_run(&path).unwrap();
        assert_eq!(run.parameters.disc.blades, 3);
        assert_eq!((run.report.samples, run.report.events), (10, 1));
        assert!(
            run.report.warnings[0].contains("1 batches delivered twice"),
            "{:?}",
            run.report.warnings
        );
        assert_eq!(run.blades[1].y1[7], samples[7].sectors[1].y1);
    }
}
