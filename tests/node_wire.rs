//! The node on the wire, against peers this project did not write: a Cyclone DDS Python peer
//! (`tests/wire/peer.py`, hand-written IDL types) and a second ros2-client context.
//!
//! Every process that opens a DDS participant runs in a private loopback-only network
//! namespace: under `launch_scripts/run_tests.sh` the whole suite already does; a test run any
//! other way re-runs itself inside `launch_scripts/netns.sh` before touching DDS.

use blade_dynamics::config::{ParameterSet, Value};
use blade_dynamics::settings::Configuration;
use serde_json::Value as Json;
use std::process::Command;

mod common;
use common::{core_samples, exclusive, inside_netns, same};

/// Starts the node with `args`, runs the Python peer in `mode` for `seconds`, stops the node
/// with SIGINT, and returns the peer's JSON and the node's stderr. Each test uses its own DDS
/// domain, since under `run_tests.sh` they share one network namespace and run in parallel.
fn node_and_peer(args: &[&str], mode: &str, seconds: f64, domain: u16) -> (Json, String) {
    node_and_peer_in(args, mode, seconds, domain, "")
}

/// The same with the peer looking for the node's topics under namespace `ns` (`a/b/`).
fn node_and_peer_in(
    args: &[&str],
    mode: &str,
    seconds: f64,
    domain: u16,
    ns: &str,
) -> (Json, String) {
    common::node_and_python(
        args,
        "tests/wire/peer.py",
        mode,
        seconds,
        domain,
        &[("BLADE_NS", ns)],
    )
}

fn f(v: &Json) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// Everything the node publishes reaches the Cyclone peer, with the exact values the core
/// computes for the same configuration, on the publication grid, and without a gap: `state`,
/// `joint_states`, `contact_wrench` and `/clock` at `publish_rate`; `state_batch` at 10 kHz.
#[test]
fn cyclone_peer_receives_every_topic_with_the_core_values() {
    if !inside_netns("cyclone_peer_receives_every_topic_with_the_core_values") {
        return;
    }
    let _dds = exclusive();
    // Publication is on the simulated-time grid: slow motion and fast forward give the same
    // samples, each identical to the core's.
    for factor in [0.5, 4.0] {
        received_stream_is_the_core_stream(factor);
    }
}

fn received_stream_is_the_core_stream(factor: f64) {
    let (out, log) = node_and_peer(
        &[&format!("-p real_time_factor:={factor}")],
        "receive",
        4.0,
        11,
    );
    let p = Configuration::default()
        .with_values([("real_time_factor", &Value::Double(factor))])
        .unwrap()
        .physics;
    let states = out["state"].as_array().expect("state samples");
    assert!(
        states.len() as f64 > 50.0 * factor,
        "too few state samples: {}\n{log}",
        states.len()
    );
    let last = |topic: &str| {
        out[topic]
            .as_array()
            .and_then(|a| a.last())
            .map_or(0.0, |x| f(&x[0]))
    };
    let t_last = ["state", "joint_states", "contact_wrench", "state_batch"]
        .map(last)
        .into_iter()
        .fold(0.0, f64::max);
    // Batches reach one batch period past their stamp.
    let core = core_samples(&p, t_last + 0.02);
    let h = p.integration.step;
    let at = |t: f64| &core[(t / h).round() as usize];

    // state: consecutive on the 100 Hz grid, values identical to the core's.
    for pair in states.windows(2) {
        let (a, b) = (f(&pair[0][0]), f(&pair[1][0]));
        assert!(
            (b - a - 0.01).abs() < 1e-9,
            "gap in state between {a} and {b}"
        );
    }
    for s in states {
        common::assert_state_row_is_the_core(s, at(f(&s[0])));
    }
    // joint_states and contact_wrench carry the same instants and values.
    for j in out["joint_states"].as_array().unwrap() {
        let c = at(f(&j[0]));
        assert_eq!(j[1], serde_json::json!(["blade", "damper"]));
        assert!(same(f(&j[2][0]), c.y1) && same(f(&j[2][1]), c.y2));
        assert!(same(f(&j[4][0]), -c.friction_force));
    }
    for w in out["contact_wrench"].as_array().unwrap() {
        let c = at(f(&w[0]));
        assert!(same(f(&w[1]), -c.friction_force) && same(f(&w[2]), c.normal_load));
    }
    // /clock: the state stamps.
    let clock: Vec<f64> = out["clock"].as_array().unwrap().iter().map(f).collect();
    assert!(clock.len() as f64 > 50.0 * factor);
    for t in &clock {
        assert!(
            ((t / 0.01).round() * 0.01 - t).abs() < 1e-9,
            "clock {t} off the publication grid"
        );
    }
    // state_batch: every 10 kHz sample, batches back to back, values identical.
    let batches = out["state_batch"].as_array().unwrap();
    assert!(batches.len() as f64 > 50.0 * factor);
    let mut expected_start: Option<f64> = None;
    for b in batches {
        let (start, period) = (f(&b[0]), f(&b[1]));
        assert!((period - 1e-4).abs() < 1e-15);
        let y: Vec<f64> = b[2].as_array().unwrap().iter().map(f).collect();
        assert_eq!(y.len(), 100);
        if let Some(e) = expected_start {
            assert!(
                (start - e).abs() < 1e-9,
                "batch starts at {start}, expected {e}: samples missing"
            );
        }
        for (i, yi) in y.iter().enumerate() {
            let c = at(start + i as f64 * period);
            assert!(same(*yi, c.y1), "batch sample at {} differs", c.time);
        }
        expected_start = Some(start + 100.0 * period);
    }
    assert!(!out["stats"].as_array().unwrap().is_empty(), "no stats");
}

/// Commands and a parameter set from the Cyclone peer steer the simulation; bad ones are refused
/// on `/rosout` with the value and the allowed range, and leave the stream as it was.
#[test]
fn cyclone_peer_commands_and_parameters_steer_the_simulation() {
    if !inside_netns("cyclone_peer_commands_and_parameters_steer_the_simulation") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = node_and_peer(&["-p disc.profile:=constant"], "command", 6.0, 12);
    let sent = out["sent"].as_array().expect("sent");
    assert_eq!(
        sent.len(),
        11,
        "the peer's schedule did not complete:\n{log}"
    );
    // sent[0] is an undecodable disc_speed_cmd (one byte for a float64): skipped with a
    // warning, and the commands after it still arrive (the ramp below).
    let t_good = f(&sent[1][0]);
    let t_bad = f(&sent[3][0]);
    let t_param = f(&sent[9][0]);
    let states = out["state"].as_array().unwrap();
    // The ramp: from 600 rad/s to 300 rad/s within disc.ramp_time (1 s) after the command,
    // smoothly (no jump between samples 10 ms apart larger than the peak acceleration allows).
    let speed = |t0: f64, t1: f64| {
        states
            .iter()
            .filter(move |s| (t0..t1).contains(&f(&s[0])))
            .map(|s| f(&s[8]))
    };
    assert!(speed(0.0, t_good).all(|w| w == 600.0));
    assert!(
        speed(t_good + 1.2, t_bad).all(|w| (w - 300.0).abs() < 1e-9),
        "disc did not reach 300 rad/s"
    );
    let ramp: Vec<f64> = speed(t_good, t_good + 1.2).collect();
    assert!(
        ramp.windows(2)
            .all(|w| w[1] <= w[0] && w[0] - w[1] <= 2.0 * 300.0 * 0.01 + 1e-9)
    );
    // The amplitude, from the 10 kHz batches: 200 N after the command, unchanged by the bad
    // commands, 100 N after the parameter set.
    let batches = out["state_batch"].as_array().unwrap();
    let peak_q = |t0: f64, t1: f64| {
        batches
            .iter()
            .filter(|b| f(&b[0]) >= t0 && f(&b[0]) + 0.01 <= t1)
            .flat_map(|b| b[5].as_array().unwrap().iter().map(f))
            .fold(0.0_f64, |m, q| m.max(q.abs()))
    };
    let between_commands = peak_q(t_good + 0.1, t_bad);
    let after_bad = peak_q(t_bad + 0.1, t_param);
    let after_param = peak_q(t_param + 0.1, f64::INFINITY);
    assert!(
        (between_commands - 200.0).abs() < 0.1,
        "peak Q1 {between_commands} after excitation_cmd 200"
    );
    assert!(
        (after_bad - 200.0).abs() < 0.1,
        "peak Q1 {after_bad} after the bad commands"
    );
    assert!(
        (after_param - 100.0).abs() < 0.1,
        "peak Q1 {after_param} after excitation.amplitude := 100"
    );
    assert!(
        speed(t_bad, f64::INFINITY).all(|w| (w - 300.0).abs() < 1e-9),
        "a bad speed command moved the disc"
    );
    // The stream went on at 100 Hz throughout.
    for pair in states.windows(2) {
        assert!((f(&pair[1][0]) - f(&pair[0][0]) - 0.01).abs() < 1e-9);
    }
    // Each bad command is refused on /rosout naming the value and what is allowed.
    let warnings: Vec<String> = out["rosout"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|r| r[0].as_u64() == Some(30))
        .map(|r| r[2].as_str().unwrap().to_string())
        .collect();
    for expected in [
        "target_speed = NaN; allowed: a speed in [0, disc.max_speed = 3000] rad/s",
        "target_speed = -5",
        "target_speed = 1000000000",
        "data = -1.0; allowed: a force in [0, 1e6] N",
        "engine_order = 0.0; allowed: a number > 0 and <= 5.2360e1",
        "phase_form = \"sideways\"",
        "disc_speed_cmd: a message that does not decode as std_msgs/msg/Float64 was skipped",
    ] {
        assert!(
            warnings.iter().any(|w| w.contains(expected)),
            "no /rosout warning with `{expected}` in {warnings:?}"
        );
    }
    // The parameter services answer: a live parameter is set, a fixed one refused with a reason.
    let replies = out["parameter_replies"].as_array().unwrap();
    assert_eq!(replies.len(), 2, "{replies:?}");
    assert_eq!(replies[0][0][0], Json::Bool(true));
    assert_eq!(replies[1][0][0], Json::Bool(false));
    assert!(
        replies[1][0][1]
            .as_str()
            .unwrap()
            .contains("integration.step` cannot be changed while the simulation runs")
    );
}

/// `-r __ns:=` and `-r __node:=` move every relative topic; `/clock` stays absolute.
#[test]
fn namespace_and_node_name_move_the_topics() {
    if !inside_netns("namespace_and_node_name_move_the_topics") {
        return;
    }
    let _dds = exclusive();
    let args = [
        "-r __ns:=/disc/blade_00",
        "-r __node:=b0",
        "-p real_time_factor:=4.0",
    ];
    let (out, log) = node_and_peer_in(&args, "receive", 2.0, 14, "disc/blade_00/");
    for topic in [
        "state",
        "joint_states",
        "contact_wrench",
        "state_batch",
        "clock",
    ] {
        assert!(
            !out[topic].as_array().unwrap().is_empty(),
            "nothing on {topic}\n{log}"
        );
    }
    assert!(log.contains("started /disc/blade_00/b0"), "{log}");
    let (root, _) = node_and_peer_in(&args, "receive", 2.0, 14, "");
    assert!(
        root["state"].as_array().unwrap().is_empty(),
        "state still in the root namespace"
    );
}

/// Bad arguments and configuration stop the node before it opens DDS, with status 2 and a
/// message naming the problem.
#[test]
fn bad_arguments_exit_with_status_2_and_a_reason() {
    for (args, env, expect) in [
        (
            vec!["--ros-args", "-p", "blade.mass:=-1"],
            None,
            "blade.mass",
        ),
        (
            vec!["--ros-args", "-p", "blade.mas:=1"],
            None,
            "did you mean `blade.mass`",
        ),
        (
            vec!["--ros-args", "--params-file", "/nonexistent.yaml"],
            None,
            "cannot read",
        ),
        (
            vec!["--ros-args", "-r", "__ns:=bad//ns"],
            None,
            "invalid ROS name",
        ),
        (vec!["--ros-args", "--bogus"], None, "unknown ROS argument"),
        (
            vec!["--bogus"],
            None,
            "unknown argument `--bogus`; blade_node takes",
        ),
        (
            vec!["--ros-args", "-p", "excitation.amplitude:=1e300"],
            None,
            "`excitation.amplitude` = 1e300",
        ),
        (
            vec!["--record-dir", "/nonexistent/dir"],
            None,
            "--record-dir \"/nonexistent/dir\": No such file or directory",
        ),
        (vec!["--record-dir"], None, "--record-dir needs a directory"),
        (vec!["--record", "../up"], None, "has a `..` component"),
        (
            vec!["--ros-args", "-p", "record.path:=/etc/bag"],
            None,
            "is absolute",
        ),
        (vec![], Some("300"), "ROS_DOMAIN_ID"),
    ] {
        let mut cmd = Command::new(env!("CARGO_BIN_EXE_blade_node"));
        cmd.args(&args);
        if let Some(d) = env {
            cmd.env("ROS_DOMAIN_ID", d);
        }
        let out = cmd.output().unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains(expect), "{args:?}: `{expect}` not in {err}");
    }
}

/// The Rust side checks itself with a second ros2-client context in the same namespace: it
/// receives `state`, and sets and reads parameters through the node's parameter services
/// (ros2-client's `Enhanced` service mapping).
#[test]
fn second_ros2_client_context_subscribes_and_sets_parameters() {
    if !inside_netns("second_ros2_client_context_subscribes_and_sets_parameters") {
        return;
    }
    let _dds = exclusive();
    use blade_dynamics::node::msg::{BladeState, DdsTypeName, Float64};
    use futures::StreamExt;
    use ros2_client::rcl_interfaces::{
        GetParametersRequest, GetParametersResponse, SetParametersRequest, SetParametersResponse,
    };
    use ros2_client::{
        Context, ContextOptions, Name, NodeName, NodeOptions, Parameter, ParameterValue,
        QosProfile, ServiceMapping, ServiceTypeName,
    };
    const DOMAIN: u16 = 13;
    use std::time::Duration;

    let mut child = Command::new(env!("CARGO_BIN_EXE_blade_node"))
        .args(["--ros-args", "-p", "disc.profile:=constant"])
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("blade_node starts");
    let rt = tokio::runtime::Runtime::new().unwrap();
    let result = rt.block_on(async {
        let context = Context::with_options(ContextOptions::new().domain_id(DOMAIN)).unwrap();
        let mut node = context
            .new_node(
                NodeName::new("/", "rust_test_peer").unwrap(),
                NodeOptions::new().enable_rosout(false),
            )
            .unwrap();
        let qos = QosProfile::publisher_default()
            .history(ros2_client::qos::History::KeepLast { depth: 10 });
        let topic = node
            .create_topic(
                &Name::new("/", "state").unwrap(),
                BladeState::type_name(),
                &qos,
            )
            .unwrap();
        let state = node
            .create_subscription::<BladeState>(&topic, None)
            .unwrap();
        let amplitude_topic = node
            .create_topic(
                &Name::new("/", "excitation_amplitude_cmd").unwrap(),
                Float64::type_name(),
                &qos,
            )
            .unwrap();
        let amplitude = node
            .create_publisher::<Float64>(&amplitude_topic, None)
            .unwrap();
        let set = node
            .create_client::<SetParametersRequest, SetParametersResponse>(
                ServiceMapping::Enhanced,
                &Name::new("/blade_node", "set_parameters").unwrap(),
                &ServiceTypeName::new("rcl_interfaces", "SetParameters"),
                qos.clone(),
                qos.clone(),
            )
            .unwrap();
        let get = node
            .create_client::<GetParametersRequest, GetParametersResponse>(
                ServiceMapping::Enhanced,
                &Name::new("/blade_node", "get_parameters").unwrap(),
                &ServiceTypeName::new("rcl_interfaces", "GetParameters"),
                qos.clone(),
                qos,
            )
            .unwrap();
        tokio::spawn(node.spinner().unwrap().spin());
        let work = async {
            let mut stream = Box::pin(state.async_stream());
            let mut stamps = Vec::new();
            while stamps.len() < 20 {
                let (msg, _) = stream
                    .next()
                    .await
                    .expect("stream open")
                    .expect("a state sample");
                stamps.push(msg.header.stamp.seconds());
            }
            set.wait_for_service(&node).await;
            let call = |name: &str, value: ParameterValue| SetParametersRequest {
                parameter: vec![
                    Parameter {
                        name: name.into(),
                        value,
                    }
                    .into(),
                ],
            };
            let id = set
                .async_send_request(call("excitation.amplitude", ParameterValue::Double(123.0)))
                .await
                .unwrap();
            let ok = set.async_receive_response(id).await.unwrap();
            let id = set
                .async_send_request(call("blade.mass", ParameterValue::Double(-1.0)))
                .await
                .unwrap();
            let refused = set.async_receive_response(id).await.unwrap();
            get.wait_for_service(&node).await;
            let id = get
                .async_send_request(GetParametersRequest {
                    names: vec!["excitation.amplitude".into()],
                })
                .await
                .unwrap();
            let value = get.async_receive_response(id).await.unwrap();
            // After the set, the excitation force stays within the new amplitude (the samples
            // still queued from before the set are passed over: the first 100).
            let mut peak: f64 = 0.0;
            for i in 0..200 {
                let (msg, _) = stream.next().await.unwrap().unwrap();
                if i >= 100 {
                    peak = peak.max(msg.excitation_force.abs());
                }
            }
            // A command changes the excitation; `ros2 param get` then shows the amplitude in
            // force (the node brings ros2-client's store in line with its own parameters).
            let mut commanded = None;
            for _ in 0..100 {
                amplitude.publish(Float64 { data: 77.0 }).unwrap();
                tokio::time::sleep(Duration::from_millis(100)).await;
                let id = get
                    .async_send_request(GetParametersRequest {
                        names: vec!["excitation.amplitude".into()],
                    })
                    .await
                    .unwrap();
                let v = get.async_receive_response(id).await.unwrap();
                let v = ParameterValue::from(v.values[0].clone());
                if v == ParameterValue::Double(77.0) {
                    commanded = Some(v);
                    break;
                }
            }
            (stamps, ok, refused, value, peak, commanded)
        };
        tokio::time::timeout(Duration::from_secs(30), work).await
    });
    let _ = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status();
    let _ = child.wait();
    let (stamps, ok, refused, value, peak, commanded) =
        result.expect("the exchange finished within 30 s");
    assert_eq!(
        commanded,
        Some(ParameterValue::Double(77.0)),
        "GetParameters after excitation_amplitude_cmd 77 N"
    );
    assert!(
        stamps.windows(2).all(|w| (w[1] - w[0] - 0.01).abs() < 1e-9),
        "{stamps:?}"
    );
    assert!(ok.results[0].successful, "{:?}", ok.results);
    assert!(!refused.results[0].successful);
    assert!(
        refused.results[0].reason.contains("blade.mass"),
        "{}",
        refused.results[0].reason
    );
    assert_eq!(
        ParameterValue::from(value.values[0].clone()),
        ParameterValue::Double(123.0)
    );
    assert!(
        peak <= 123.0 + 1e-9 && peak > 0.0,
        "peak excitation {peak} N after setting 123 N"
    );
}

/// `ros2 topic pub --once` and `ros2 service call` as a Cyclone DDS peer does them, 100 times
/// each: a fresh writer waits until it sees the node's reader, writes one command and is
/// deleted at once; every command takes effect (or, refused, gets its reason on `/rosout`),
/// and the calls of fresh Trigger clients, each in a fresh participant, are answered.
#[test]
fn every_once_writer_and_fresh_client_of_a_cyclone_peer_is_heard() {
    if !inside_netns("every_once_writer_and_fresh_client_of_a_cyclone_peer_is_heard") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = common::node_and_python(
        &[],
        "tests/wire/once_peer.py",
        "once",
        1.0,
        16,
        &[("ONCE_COUNT", "100")],
    );
    let accepted: Vec<f64> = out["accepted"].as_array().unwrap().iter().map(f).collect();
    let missing: Vec<f64> = (0..100)
        .map(|i| 100.0 + i as f64)
        .filter(|e| !accepted.contains(e))
        .collect();
    assert!(
        missing.is_empty(),
        "{} of 100 once-commands lost: {missing:?}\n{log}",
        missing.len()
    );
    assert_eq!(
        out["refused"], 100,
        "refusals on /rosout of 100 bad once-commands"
    );
    // Every call: a fresh Cyclone participant's reply reader drops a reply that the first
    // HEARTBEAT it sees already announces (issue 20.3: 1 call in 2000 before the node waited
    // for the reader's first ACKNACK, `client_reader_ready`).
    let answered = out["service_answers"].as_u64().unwrap_or(0);
    assert!(
        answered == 100,
        "{answered} answers to 100 fresh Trigger clients\n{log}"
    );
}
