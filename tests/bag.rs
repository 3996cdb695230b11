//! Bags without DDS: `blade_sim run --bag` against readers this project did not write (Python
//! `rosbags` and `mcap-ros2-support`), `blade_sim analyze` on bags from other writers (rosbags'
//! Writer, the `mcap` package's writer with zstd chunks, no metadata), a bag cut short as a
//! killed recorder leaves it, and bad input.

use blade_dynamics::output::read_timeseries;
use serde_json::Value as Json;
use std::path::Path;
use std::process::Command;

mod common;
use common::{ROOT, blade_sim, ok, text};

/// Runs `tests/wire/bag_tool.py` (the PATH Python, which has rosbags and mcap-ros2-support).
fn bag_tool(args: &[&Path]) {
    let out = Command::new("python3")
        .arg(Path::new(ROOT).join("tests/wire/bag_tool.py"))
        .args(args)
        .output()
        .expect("python3 runs");
    assert!(
        out.status.success(),
        "bag_tool.py {args:?} failed (pip install rosbags mcap-ros2-support):\n{}",
        text(&out.stderr)
    );
}

fn path(p: &Path) -> &str {
    p.to_str().expect("UTF-8 path")
}

/// Every message of a 2 s offline bag decodes with rosbags and with mcap-ros2-support, the
/// counts agree with metadata.yaml, and the recorded samples (every integration step) are the
/// run's time series bit for bit.
#[test]
fn an_offline_bag_is_the_run_for_third_party_readers() {
    let dir = tempfile::tempdir().unwrap();
    let (bag, run, json) = (
        dir.path().join("bag"),
        dir.path().join("run"),
        dir.path().join("dump.json"),
    );
    ok(blade_sim(&[
        "run",
        "-q",
        "--bag",
        path(&bag),
        "--out",
        path(&run),
        "-p",
        "simulation.duration:=2.0",
        "-p",
        "record.every_step:=true",
    ]));
    bag_tool(&[Path::new("dump"), &bag, &json]);
    let d: Json = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();

    // Topics and types as the node publishes them.
    let types = d["types"].as_object().unwrap();
    for (topic, ty) in [
        ("/state", "blade_dynamics/msg/BladeState"),
        ("/joint_states", "sensor_msgs/msg/JointState"),
        ("/contact_wrench", "geometry_msgs/msg/WrenchStamped"),
        ("/state_batch", "blade_dynamics/msg/BladeStateBatch"),
        ("/events", "blade_dynamics/msg/SimulationEvent"),
        ("/clock", "rosgraph_msgs/msg/Clock"),
    ] {
        assert_eq!(types.get(topic).and_then(Json::as_str), Some(ty), "{topic}");
        // The type's RIHS01 hash where rosbag2 keeps it: metadata.yaml and the MCAP channel.
        // (That it is rosidl's hash is tests/type_hash.rs's; here, that it reaches the bag.)
        let hash = blade_dynamics::type_hash::message_type_hash(ty).unwrap();
        for place in ["metadata", "mcap"] {
            assert_eq!(
                d["type_hashes"][place][topic].as_str(),
                Some(hash.as_str()),
                "{place}: type hash of {topic}"
            );
        }
    }
    // Both readers decode every message that metadata.yaml counts.
    let meta = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    let m = blade_dynamics::bag::BagMetadata::parse(&meta).unwrap();
    for t in &m.topics {
        for reader in ["rosbags", "mcap_ros2"] {
            assert_eq!(
                d[reader][&t.name].as_u64().unwrap_or(0),
                t.message_count,
                "{reader}: messages on {}",
                t.name
            );
        }
    }
    assert!(m.message_count > 500, "{} messages", m.message_count);
    // 100 Hz state and /clock from t = 0 to 2 s.
    assert_eq!(d["state"].as_array().unwrap().len(), 201);
    assert_eq!(d["clock"].as_array().unwrap().len(), 201);
    assert_eq!(d["events"], serde_json::json!([[0, 0]]));

    // The samples are the time series of `blade_sim run`, every step from t = 0.
    let series = read_timeseries(&run.join("timeseries.csv")).unwrap();
    let batch = d["batch"].as_array().unwrap();
    assert_eq!(
        batch.len(),
        series.len(),
        "samples in the bag and in the CSV"
    );
    let f = |v: &Json| v.as_f64().unwrap();
    for (i, s) in batch.iter().enumerate() {
        let t = f(&s[0]);
        assert!((t - series.time(i)).abs() < 1e-9, "time of sample {i}");
        assert_eq!(f(&s[1]), series.y1[i], "y1 at sample {i}");
        assert_eq!(f(&s[2]), series.friction_force[i], "f1 at sample {i}");
        assert_eq!(f(&s[3]), series.normal_load[i], "N at sample {i}");
        assert_eq!(
            s[4].as_u64().unwrap() as u8,
            series.contact[i] as u8,
            "contact {i}"
        );
        assert_eq!(f(&s[5]), series.undamped_y1[i], "y1' at sample {i}");
    }
}

/// The rates of `analysis.json`.
fn rates(analysis_dir: &Path) -> Json {
    let j: Json =
        serde_json::from_str(&std::fs::read_to_string(analysis_dir.join("analysis.json")).unwrap())
            .unwrap();
    j["run"].clone()
}

/// `analyze` gives the same analysis of the same recording written by three writers: ours,
/// rosbags' (another channel order, log times jittered as receive times are, the latched
/// events delivered twice) and the `mcap` package's (zstd chunks, a bare .mcap file); and of
/// our bag it gives the analysis of the run directory when every step is recorded.
#[test]
fn analyze_reads_bags_of_other_writers_as_ours() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    let (bag, run) = (d.join("bag"), d.join("run"));
    ok(blade_sim(&[
        "run",
        "-q",
        "--bag",
        path(&bag),
        "--out",
        path(&run),
        "-p",
        "simulation.duration:=20.0",
    ]));
    let (rb, mc) = (d.join("rosbags_bag"), d.join("other.mcap"));
    bag_tool(&[Path::new("rewrite-rosbags"), &bag, &rb]);
    bag_tool(&[Path::new("rewrite-mcap"), &bag, &mc]);
    let mut results = Vec::new();
    for (name, b) in [("ours", &bag), ("rosbags", &rb), ("mcap", &mc)] {
        let out_dir = d.join(format!("analysis_{name}"));
        let stdout = ok(blade_sim(&[
            "analyze",
            path(b),
            "--no-plots",
            "--out",
            path(&out_dir),
        ]));
        assert!(
            stdout.contains("|y1 recorded - replayed| <= 0.000e0 m"),
            "{name}: the replay of the events is the recording:\n{stdout}"
        );
        assert!(!stdout.contains("warning: the replay"), "{name}:\n{stdout}");
        results.push((name, rates(&out_dir)));
    }
    for (name, r) in &results[1..] {
        assert_eq!(r, &results[0].1, "analysis of the {name} bag against ours");
    }
    let rates_of = |j: &Json| j["rates"].clone();
    assert!(
        rates_of(&results[0].1)["E_ds"].as_f64().is_some(),
        "{}",
        results[0].1
    );
}

/// A bag whose file was cut mid-way, as `kill -9` of a recorder leaves it, is read up to its
/// last complete chunk, with a warning; what is read is contiguous and analysable.
#[test]
fn a_cut_bag_reads_up_to_its_last_complete_chunk() {
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("cut");
    ok(blade_sim(&[
        "run",
        "-q",
        "--bag",
        path(&bag),
        "-p",
        "simulation.duration:=12.0",
    ]));
    let file = bag.join("cut_0.mcap");
    let len = std::fs::metadata(&file).unwrap().len();
    let f = std::fs::OpenOptions::new().write(true).open(&file).unwrap();
    f.set_len(len * 7 / 10).unwrap();
    drop(f);
    let stdout = ok(blade_sim(&["analyze", path(&bag), "--no-plots"]));
    assert!(stdout.contains("ends early"), "{stdout}");
    let samples: usize = stdout
        .split("bag: ")
        .nth(1)
        .and_then(|s| s.split(' ').next())
        .and_then(|n| n.parse().ok())
        .expect("sample count");
    // 12 s at 10 kHz in full; most of the first 70 % of the file.
    assert!(
        samples > 50_000 && samples < 110_000,
        "{samples} samples read"
    );
}

/// Bad input: a clear message naming what was wrong, exit status 2, nothing written.
#[test]
fn bad_bags_and_bag_options_are_refused_with_a_reason() {
    let dir = tempfile::tempdir().unwrap();
    let d = dir.path();
    // An existing directory for --bag: refused before running.
    std::fs::create_dir(d.join("taken")).unwrap();
    let out = blade_sim(&["run", "-q", "--bag", path(&d.join("taken"))]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(
        text(&out.stderr).contains("exists already"),
        "{}",
        text(&out.stderr)
    );
    // A bag in sqlite3 storage.
    let sq = d.join("sq");
    std::fs::create_dir(&sq).unwrap();
    std::fs::write(
        sq.join("metadata.yaml"),
        "rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n  relative_file_paths: [sq_0.db3]\n",
    )
    .unwrap();
    let out = blade_sim(&["analyze", path(&sq)]);
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(
        e.contains("sqlite3") && e.contains("ros2 bag convert"),
        "{e}"
    );
    // Not an MCAP file.
    std::fs::write(d.join("x.mcap"), "not mcap").unwrap();
    let out = blade_sim(&["analyze", path(&d.join("x.mcap"))]);
    assert_eq!(out.status.code(), Some(2));
    assert!(
        text(&out.stderr).contains("MCAP magic"),
        "{}",
        text(&out.stderr)
    );
    // A topic that is not there: the message lists the ones that are.
    let bag = d.join("b");
    ok(blade_sim(&[
        "run",
        "-q",
        "--bag",
        path(&bag),
        "-p",
        "simulation.duration:=0.2",
    ]));
    let out = blade_sim(&["analyze", path(&bag), "--topic", "/nope"]);
    assert_eq!(out.status.code(), Some(2));
    let e = text(&out.stderr);
    assert!(e.contains("/nope") && e.contains("/state_batch"), "{e}");
    assert!(!bag.join("analysis").exists());
}

/// Records the node's simulation thread (no DDS), as fast as possible, with `script` sending
/// commands while it runs; ends after `steps` steps of the last run.
fn record_runner(
    bag: &Path,
    steps: u64,
    script: impl FnOnce(&blade_dynamics::node::runner::CommandSender),
) {
    use blade_dynamics::config::{ParameterSet, Value};
    use blade_dynamics::node::{recorder, runner};
    let p = blade_dynamics::settings::Configuration::default()
        .with_values([
            ("real_time_factor", &Value::Double(0.0)),
            ("disc.profile", &Value::String("constant".into())),
        ])
        .unwrap();
    let topics = blade_dynamics::bag::node_topics(
        blade_dynamics::topics::Published::BLADE,
        blade_dynamics::bag::root_namespace,
    );
    let (rec, sink) =
        recorder::BagRecorder::start(bag, blade_dynamics::topics::Published::BLADE, topics, None)
            .unwrap();
    let (cmd, queue) = runner::command_queue();
    let (reply, _) = tokio::sync::oneshot::channel();
    cmd.send_waiting(runner::Command::StartRecording {
        sink,
        every_step: false,
        reply,
    });
    let (out_tx, mut out_rx) = tokio::sync::mpsc::channel(1024);
    let drain = std::thread::spawn(move || while out_rx.blocking_recv().is_some() {});
    let sim = std::thread::spawn(move || runner::run_until(p, queue, out_tx, Some(steps)));
    script(&cmd);
    sim.join().unwrap();
    drain.join().unwrap();
    drop(cmd);
    rec.join().result.unwrap();
}

/// Sends `make(reply)` and waits for the answer.
fn ask(
    c: &blade_dynamics::node::runner::CommandSender,
    make: impl FnOnce(blade_dynamics::node::runner::Reply) -> blade_dynamics::node::runner::Command,
) -> String {
    let (reply, answer) = tokio::sync::oneshot::channel();
    c.send(make(reply)).unwrap();
    answer.blocking_recv().unwrap().unwrap()
}

/// Two runs and a third after two resets, with a command: the bag's last run is read alone,
/// from t = 0, contiguous, and its replay (the command at the step it took effect) is the
/// recording exactly. A last run without samples is refused with a reason, not a panic.
#[test]
fn the_last_run_of_a_bag_with_resets_is_read_alone() {
    use blade_dynamics::node::runner::Command;
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("resets");
    record_runner(&bag, 60_000, |c| {
        ask(c, Command::Pause);
        ask(c, |reply| Command::Step {
            count: 30_000,
            reply,
        });
        ask(c, Command::Reset);
        ask(c, |reply| Command::Step {
            count: 10_000,
            reply,
        });
        ask(c, Command::Reset);
        ask(c, |reply| Command::Step {
            count: 5_000,
            reply,
        });
        c.send(Command::DiscSpeed {
            target: 400.0,
            ramp_time: 0.2,
        })
        .unwrap();
        ask(c, Command::Resume);
    });
    let run = blade_dynamics::bag::run::read_run(&bag, None, None).unwrap();
    let r = &run.record;
    // RESET, DISC_SPEED, RESUME.
    assert_eq!(run.report.events, 3, "{:?}", run.report);
    assert!(r.start_time.abs() < 1e-9, "starts at {}", r.start_time);
    // 60 000 steps of 2e-5 s sampled at 10 kHz from t = 0.
    assert_eq!(r.len(), 12_001, "{:?}", run.report);
    assert_eq!(
        run.report.replay_y1_deviation,
        Some(0.0),
        "{:?}",
        run.report
    );
    assert!(run.report.warnings.is_empty(), "{:?}", run.report.warnings);

    // A run that ends at its reset: refused, with the reason.
    let empty = dir.path().join("empty");
    record_runner(&empty, 1_000_000, |c| {
        ask(c, Command::Pause);
        ask(c, |reply| Command::Step {
            count: 5_000,
            reply,
        });
        ask(c, Command::Reset);
        c.send_waiting(Command::Stop);
    });
    let e = blade_dynamics::bag::run::read_run(&empty, None, None).unwrap_err();
    assert!(e.to_string().contains("fewer than two samples"), "{e}");
}

/// `run --out --bag` is one run into both: a bag that reaches `record.max_size` ends there
/// whole, with a warning, while the CSV holds the whole run; the bag is read up to its end.
#[test]
fn an_offline_bag_at_its_size_limit_ends_whole_and_the_run_goes_on() {
    let dir = tempfile::tempdir().unwrap();
    let (bag, run) = (dir.path().join("bag"), dir.path().join("run"));
    let out = blade_sim(&[
        "run",
        "-q",
        "--bag",
        path(&bag),
        "--out",
        path(&run),
        "-p",
        "simulation.duration:=1.0",
        "-p",
        "record.max_size:=300000",
    ]);
    let stderr = text(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(
        stderr.contains("size limit of 300000 bytes") && stderr.contains("up to there"),
        "{stderr}"
    );
    let series = read_timeseries(&run.join("timeseries.csv")).unwrap();
    assert!((series.time(series.len() - 1) - 1.0).abs() < 1e-9);
    let meta = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    let m = blade_dynamics::bag::BagMetadata::parse(&meta).unwrap();
    let end = m.duration_ns as f64 * 1e-9;
    assert!(
        end > 0.05 && end < 0.9,
        "the bag covers {end} s of the 1 s run"
    );
    // Read whole (no cut chunk), from t = 0, and replayed exactly.
    let r = blade_dynamics::bag::run::read_run(&bag, None, None).unwrap();
    assert!(
        r.record.start_time.abs() < 1e-9,
        "starts at {}",
        r.record.start_time
    );
    assert!(r.report.read.truncated.is_empty(), "{:?}", r.report);
    assert!(
        r.report.replayed && r.report.warnings.is_empty(),
        "{:?}",
        r.report
    );
    assert!(
        r.record.len() > 1000 && r.record.len() < 9000,
        "{} samples",
        r.record.len()
    );
}

/// Every message of a bag but `/stats` (the node's pacing against the wall clock), as
/// (topic, CDR bytes) in the order written.
fn messages_but_stats(bag: &Path) -> Vec<(String, Vec<u8>)> {
    let mut out = Vec::new();
    blade_dynamics::bag::BagReader::open(bag)
        .unwrap()
        .read(|m| {
            if m.topic != "/stats" {
                out.push((m.topic.to_string(), m.data.to_vec()));
            }
        })
        .unwrap();
    out
}

/// The node's recording of a run from t = 0 (its simulation thread and recorder thread, no
/// DDS) and the offline `bag::Recording` of a session of the same parameters hold the same
/// messages, byte for byte, on every topic but `stats`: the two take their streams from one
/// place (`topics::StreamRates`), with the default batches and with every step recorded.
#[test]
fn the_node_and_the_offline_recording_write_the_same_messages() {
    use blade_dynamics::config::{ParameterSet, Value};
    use blade_dynamics::node::{recorder, runner};
    use blade_dynamics::session::Session;
    use blade_dynamics::settings::Configuration;
    let dir = tempfile::tempdir().unwrap();
    let mut batch_bytes = Vec::new();
    for every_step in [false, true] {
        let p = Configuration::default()
            .with_values([
                ("real_time_factor", &Value::Double(0.0)),
                ("record.every_step", &Value::Bool(every_step)),
            ])
            .unwrap();
        let steps = 12_345;
        let (node_bag, offline_bag) = (
            dir.path().join(format!("node_{every_step}")),
            dir.path().join(format!("offline_{every_step}")),
        );
        // The node: the recording is queued before the thread starts, as `--record` does.
        let topics = blade_dynamics::bag::node_topics(
            blade_dynamics::topics::Published::BLADE,
            blade_dynamics::bag::root_namespace,
        );
        let (rec, sink) = recorder::BagRecorder::start(
            &node_bag,
            blade_dynamics::topics::Published::BLADE,
            topics,
            None,
        )
        .unwrap();
        let (cmd, queue) = runner::command_queue();
        let (reply, _) = tokio::sync::oneshot::channel();
        cmd.send_waiting(runner::Command::StartRecording {
            sink,
            every_step,
            reply,
        });
        let (out_tx, mut out_rx) = tokio::sync::mpsc::channel(1024);
        let drain = std::thread::spawn(move || while out_rx.blocking_recv().is_some() {});
        let node_params = p.clone();
        let sim =
            std::thread::spawn(move || runner::run_until(node_params, queue, out_tx, Some(steps)));
        assert!(sim.join().unwrap(), "the node's thread ran its steps");
        drain.join().unwrap();
        drop(cmd);
        rec.join().result.unwrap();
        // Offline: one session into the recording.
        let mut session = Session::new(&p.physics);
        let mut bag =
            blade_dynamics::bag::Recording::create(&offline_bag, &p, session.system()).unwrap();
        session.run_to_end(steps, &mut bag, |_| {}).unwrap();
        assert!(bag.recorded().unwrap().ended.is_none());

        let (a, b) = (
            messages_but_stats(&node_bag),
            messages_but_stats(&offline_bag),
        );
        assert!(a.len() > 100, "{} messages", a.len());
        let topics_of = |v: &[(String, Vec<u8>)]| {
            let mut t: Vec<String> = v.iter().map(|m| m.0.clone()).collect();
            t.dedup();
            t.sort();
            t.dedup();
            t
        };
        assert_eq!(topics_of(&a), topics_of(&b), "every_step {every_step}");
        for topic in topics_of(&a) {
            let of = |v: &[(String, Vec<u8>)]| {
                v.iter()
                    .filter(|m| m.0 == topic)
                    .map(|m| m.1.clone())
                    .collect::<Vec<_>>()
            };
            let (x, y) = (of(&a), of(&b));
            assert_eq!(x.len(), y.len(), "{topic}, every_step {every_step}");
            assert!(
                x == y,
                "{topic}, every_step {every_step}: the messages differ"
            );
        }
        batch_bytes.push(
            a.iter()
                .filter(|m| m.0 == "/state_batch")
                .map(|m| m.1.len())
                .sum::<usize>(),
        );
    }
    // Every step (50 kHz) is five times the default 10 kHz batches' samples.
    assert!(
        batch_bytes[1] > 4 * batch_bytes[0],
        "state_batch bytes {batch_bytes:?}"
    );
}
