//! The node against real ROS 2: rclpy of ROS 2 Kilted on `rmw_fastrtps_cpp` (Fast DDS), the
//! peer our users are, with our messages as colcon builds them (`tests/rclpy/peer.py`).
//!
//! `launch_scripts/run_tests.sh` installs that peer (`launch_scripts/setup_ros.sh`: a venv with
//! the Kilted wheels and a colcon workspace) and puts it first on PATH; run any other way, these
//! tests fail and say so. Each test has its own DDS domain and runs in the private loopback-only
//! network namespace.

use blade_dynamics::config::{ParameterSet, Parameters};
use serde_json::Value as Json;

mod common;
use common::{core_samples, exclusive, inside_netns, node_and_python, same};

const PEER: &str = "tests/rclpy/peer.py";

/// Runs the rclpy peer against the node; checks first that the peer is real rclpy on Fast DDS.
fn rclpy(
    args: &[&str],
    mode: &str,
    seconds: f64,
    domain: u16,
    env: &[(&str, &str)],
) -> (Json, String) {
    common::require_python(
        "rclpy, rmw_fastrtps_cpp, blade_dynamics.msg, simulation_interfaces.srv",
    );
    let mut env = env.to_vec();
    env.push(("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp"));
    node_and_python(args, PEER, mode, seconds, domain, &env)
}

fn f(v: &Json) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn strings(v: &Json) -> Vec<String> {
    v.as_array()
        .map(|a| {
            a.iter()
                .filter_map(|s| s.as_str().map(String::from))
                .collect()
        })
        .unwrap_or_default()
}

/// The node, every topic with exactly one type, every service, `/clock` owned by our node.
#[test]
fn rclpy_sees_the_node_its_topics_with_one_type_each_and_its_services() {
    if !inside_netns("rclpy_sees_the_node_its_topics_with_one_type_each_and_its_services") {
        return;
    }
    let _dds = exclusive();
    let (g, log) = rclpy(&[], "graph", 1.0, 41, &[]);
    let nodes = g["nodes"].as_array().unwrap();
    assert!(
        nodes.contains(&serde_json::json!(["blade_node", "/"])),
        "node not in the graph: {nodes:?}\n{log}"
    );
    let expected_topics = [
        ("/state", "blade_dynamics/msg/BladeState"),
        ("/state_batch", "blade_dynamics/msg/BladeStateBatch"),
        ("/stats", "blade_dynamics/msg/SimulationStats"),
        ("/events", "blade_dynamics/msg/SimulationEvent"),
        ("/joint_states", "sensor_msgs/msg/JointState"),
        ("/contact_wrench", "geometry_msgs/msg/WrenchStamped"),
        ("/clock", "rosgraph_msgs/msg/Clock"),
        ("/disc_speed_cmd", "std_msgs/msg/Float64"),
        ("/disc_speed_command", "blade_dynamics/msg/DiscSpeedCommand"),
        ("/excitation_cmd", "blade_dynamics/msg/ExcitationCommand"),
        ("/excitation_amplitude_cmd", "std_msgs/msg/Float64"),
        ("/rosout", "rcl_interfaces/msg/Log"),
        ("/parameter_events", "rcl_interfaces/msg/ParameterEvent"),
    ];
    let topics = g["topics"].as_object().unwrap();
    for (name, types) in topics {
        assert_eq!(
            strings(types).len(),
            1,
            "topic {name} has more than one type in the graph: {types}"
        );
    }
    for (name, ty) in expected_topics {
        assert_eq!(strings(&topics[name]), [ty], "type of {name}");
    }
    let services = g["services"].as_object().unwrap();
    let expected_services = [
        ("/pause", "std_srvs/srv/Trigger"),
        ("/unpause", "std_srvs/srv/Trigger"),
        ("/reset", "std_srvs/srv/Trigger"),
        ("/start_recording", "std_srvs/srv/Trigger"),
        ("/stop_recording", "std_srvs/srv/Trigger"),
        (
            "/reset_simulation",
            "simulation_interfaces/srv/ResetSimulation",
        ),
        (
            "/step_simulation",
            "simulation_interfaces/srv/StepSimulation",
        ),
        (
            "/get_simulation_state",
            "simulation_interfaces/srv/GetSimulationState",
        ),
        (
            "/set_simulation_state",
            "simulation_interfaces/srv/SetSimulationState",
        ),
        (
            "/get_simulator_features",
            "simulation_interfaces/srv/GetSimulatorFeatures",
        ),
        (
            "/blade_node/list_parameters",
            "rcl_interfaces/srv/ListParameters",
        ),
        (
            "/blade_node/get_parameters",
            "rcl_interfaces/srv/GetParameters",
        ),
        (
            "/blade_node/get_parameter_types",
            "rcl_interfaces/srv/GetParameterTypes",
        ),
        (
            "/blade_node/set_parameters",
            "rcl_interfaces/srv/SetParameters",
        ),
        (
            "/blade_node/set_parameters_atomically",
            "rcl_interfaces/srv/SetParametersAtomically",
        ),
        (
            "/blade_node/describe_parameters",
            "rcl_interfaces/srv/DescribeParameters",
        ),
        (
            "/blade_node/get_type_description",
            "type_description_interfaces/srv/GetTypeDescription",
        ),
    ];
    for (name, ty) in expected_services {
        assert_eq!(strings(&services[name]), [ty], "service {name}");
    }
    assert_eq!(
        services.len(),
        expected_services.len(),
        "services: {services:?}"
    );
    // /clock: one publisher, our node, one type.
    assert_eq!(
        g["clock_publishers"],
        serde_json::json!([{"node": "blade_node", "namespace": "/", "type": "rosgraph_msgs/msg/Clock"}]),
        "who publishes /clock"
    );
    // Every endpoint of our node on its topics announces the RIHS01 hash of its type, the one
    // rosidl computes (tests/type_hash.rs checks our hashes against rosidl's own files).
    // A type asked for by the hash the node announces, with its sources; a service type; a
    // wrong hash and a type the node does not use are refused with the reason.
    let d = &g["described"];
    let state = &d["blade_dynamics/msg/BladeState"][0];
    assert_eq!(state["successful"], Json::Bool(true), "{d}");
    assert_eq!(state["type_name"], "blade_dynamics/msg/BladeState");
    assert!(strings(&state["fields"]).contains(&"normal_load".to_string()));
    assert_eq!(
        strings(&state["referenced"]),
        ["builtin_interfaces/msg/Time", "std_msgs/msg/Header"]
    );
    assert_eq!(
        state["sources"][0],
        serde_json::json!(["blade_dynamics/msg/BladeState", "msg"])
    );
    assert_eq!(
        d["std_srvs/srv/Trigger"][0]["successful"],
        Json::Bool(true),
        "{d}"
    );
    let wrong = &d["blade_dynamics/msg/BladeState"][1];
    assert_eq!(wrong["successful"], Json::Bool(false));
    assert!(
        wrong["failure_reason"].as_str().unwrap().contains("hash"),
        "{wrong}"
    );
    let unknown = &d["nav_msgs/msg/Odometry"][0];
    assert_eq!(unknown["successful"], Json::Bool(false));
    assert!(
        unknown["failure_reason"]
            .as_str()
            .unwrap()
            .contains("allowed"),
        "{unknown}"
    );
    // Every endpoint of the node announces the RIHS01 hash of its type, the one rosidl
    // generated (the peer reads it from `share/<pkg>/<msg|srv>/<Name>.json`): its topics,
    // /rosout and /parameter_events, both DDS topics of every service (the request type's
    // hash on rq/, the response type's on rr/) and ros_discovery_info.
    let endpoints = g["endpoints"].as_object().unwrap();
    let mut wanted: Vec<String> = expected_topics.iter().map(|(n, _)| n.to_string()).collect();
    for (name, _) in expected_services {
        wanted.push(format!("rq{name}Request"));
        wanted.push(format!("rr{name}Reply"));
    }
    wanted.push("ros_discovery_info".into());
    let mut checked = 0;
    for name in &wanted {
        let found = endpoints[name.as_str()]
            .as_array()
            .unwrap_or_else(|| panic!("no endpoints of ours on {name}: {endpoints:?}"));
        for e in found {
            let rosidl = e["rosidl"]
                .as_str()
                .unwrap_or_else(|| panic!("no rosidl hash for {name}: {e}"));
            assert!(rosidl.starts_with("RIHS01_") && rosidl.len() == 71, "{e}");
            assert_eq!(e["hash"].as_str(), Some(rosidl), "type hash on {name}: {e}");
            checked += 1;
        }
    }
    // 13 topics (the command topics have a reader, the rest a writer), 17 services of two
    // endpoints each, and the node's participant's ros_discovery_info writer.
    assert_eq!(checked, 13 + 2 * 17 + 1, "endpoints checked");
}

/// `joint_states`, `contact_wrench`, `/clock`, `state` and `state_batch` at 100 Hz: complete,
/// on the publication grid, and bit-identical to the core's run of the same configuration.
#[test]
fn rclpy_receives_every_stream_complete_and_equal_to_the_core() {
    if !inside_netns("rclpy_receives_every_stream_complete_and_equal_to_the_core") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = rclpy(&[], "stream", 3.0, 42, &[]);
    let p = Parameters::default();
    let states = out["state"].as_array().unwrap();
    assert!(
        states.len() > 150,
        "too few states: {}\n{log}",
        states.len()
    );
    let t_last = f(&states.last().unwrap()[0]) + 0.05;
    let core = core_samples(&p, t_last);
    let h = p.integration.step;
    let at = |t: f64| &core[(t / h).round() as usize];
    let grid = |topic: &str, stamps: Vec<f64>| {
        for pair in stamps.windows(2) {
            assert!(
                (pair[1] - pair[0] - 0.01).abs() < 1e-9,
                "{topic}: gap between {} and {}",
                pair[0],
                pair[1]
            );
        }
    };
    grid("state", states.iter().map(|s| f(&s[0])).collect());
    for s in states {
        common::assert_state_row_is_the_core(s, at(f(&s[0])));
    }
    let joints = out["joint_states"].as_array().unwrap();
    assert!(joints.len() > 150);
    grid("joint_states", joints.iter().map(|j| f(&j[0])).collect());
    for j in joints {
        let c = at(f(&j[0]));
        assert_eq!(j[1], serde_json::json!(["blade", "damper"]));
        assert!(
            same(f(&j[2][0]), c.y1) && same(f(&j[2][1]), c.y2),
            "joint positions at {}",
            c.time
        );
        assert!(
            same(f(&j[3][0]), c.v1) && same(f(&j[3][1]), c.v2),
            "joint velocities at {}",
            c.time
        );
    }
    let wrenches = out["contact_wrench"].as_array().unwrap();
    assert!(wrenches.len() > 150);
    grid(
        "contact_wrench",
        wrenches.iter().map(|w| f(&w[0])).collect(),
    );
    for w in wrenches {
        let c = at(f(&w[0]));
        assert!(same(f(&w[1]), -c.friction_force) && same(f(&w[2]), c.normal_load));
    }
    let clock: Vec<f64> = out["clock"].as_array().unwrap().iter().map(f).collect();
    assert!(clock.len() > 150);
    grid("/clock", clock);
    let batches = out["state_batch"].as_array().unwrap();
    assert!(batches.len() > 150);
    let mut next: Option<f64> = None;
    for b in batches {
        let (start, period) = (f(&b[0]), f(&b[1]));
        let y: Vec<f64> = b[2].as_array().unwrap().iter().map(f).collect();
        assert_eq!(y.len(), 100);
        if let Some(e) = next {
            assert!((start - e).abs() < 1e-9, "batch at {start}, expected {e}");
        }
        for (i, yi) in y.iter().enumerate() {
            assert!(same(*yi, at(start + i as f64 * period).y1));
        }
        next = Some(start + 100.0 * period);
    }
}

/// An rclpy node with `use_sim_time` follows the node's `/clock`.
#[test]
fn a_use_sim_time_rclpy_node_follows_the_clock() {
    if !inside_netns("a_use_sim_time_rclpy_node_follows_the_clock") {
        return;
    }
    let _dds = exclusive();
    // Slow motion: simulated time runs at a tenth of wall time, so following it is visible.
    let (out, log) = rclpy(&["-p real_time_factor:=0.1"], "sim_time", 3.0, 43, &[]);
    assert_eq!(out["use_sim_time"], Json::Bool(true));
    let samples = out["samples"].as_array().unwrap();
    assert!(samples.len() > 10, "no /clock reached the peer\n{log}");
    let last = samples.last().unwrap();
    let (now, clock) = (f(&last[0]), f(&last[1]));
    assert!(
        now < 1.0,
        "ROS time {now} s is wall time, not the simulated {clock} s"
    );
    assert!(
        (now - clock).abs() <= 0.011,
        "ROS time {now} s, last /clock {clock} s"
    );
}

/// Every command type applied from rclpy, each bad one refused with a reason on `/rosout`.
#[test]
fn rclpy_commands_take_effect_and_bad_ones_are_refused_on_rosout() {
    if !inside_netns("rclpy_commands_take_effect_and_bad_ones_are_refused_on_rosout") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = rclpy(&["-p disc.profile:=constant"], "commands", 1.0, 44, &[]);
    let lines: Vec<String> = out["rosout"]
        .as_array()
        .unwrap()
        .iter()
        .map(|l| l["msg"].as_str().unwrap_or("").to_string())
        .collect();
    let has = |s: &str| lines.iter().any(|l| l.contains(s));
    for accepted in [
        "accepted disc_speed_cmd 300",
        "accepted disc_speed_command",
        "accepted excitation_cmd",
        "accepted excitation_amplitude_cmd 77",
    ] {
        assert!(
            has(accepted),
            "no `{accepted}` on /rosout: {lines:#?}\n{log}"
        );
    }
    let refusals: Vec<&String> = lines
        .iter()
        .filter(|l| {
            !l.starts_with("accepted") && !l.starts_with("started") && !l.starts_with("parameter")
        })
        .collect();
    for topic in [
        "disc_speed_cmd",
        "disc_speed_command",
        "excitation_cmd",
        "excitation_amplitude_cmd",
    ] {
        assert!(
            refusals.iter().any(|l| l.contains(topic)),
            "no refusal naming {topic} on /rosout: {refusals:#?}"
        );
    }
    assert!(
        refusals
            .iter()
            .all(|l| l.contains("allowed") || l.contains("must")),
        "a refusal without what is allowed: {refusals:#?}"
    );
    // The excitation in force after the last valid command: F0 = 77 N.
    let states = out["states"].as_array().unwrap();
    let f_max = states.iter().map(|s| f(&s[2]).abs()).fold(0.0, f64::max);
    assert!(
        f_max <= 77.0 + 1e-9,
        "excitation {f_max} N after the 77 N command"
    );
}

/// Trigger and simulation_interfaces services from rclpy clients.
#[test]
fn rclpy_calls_the_control_services() {
    if !inside_netns("rclpy_calls_the_control_services") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = rclpy(&[], "services", 1.0, 45, &[]);
    let features: Vec<u64> = out["features"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|v| v.as_u64())
        .collect();
    for feature in [20, 24, 25, 26, 31, 32] {
        assert!(
            features.contains(&feature),
            "feature {feature} missing: {features:?}"
        );
    }
    assert_eq!(out["pause"][0], Json::Bool(true), "{out}\n{log}");
    assert!(
        out["received_while_paused"].as_u64().unwrap() <= 1,
        "states while paused: {out}"
    );
    assert_eq!(out["state_paused"], 2, "STATE_PAUSED");
    assert_eq!(out["step"][0], 1, "RESULT_OK for step while paused: {out}");
    let (before, after) = (f(&out["stepped_to"][0]), f(&out["stepped_to"][1]));
    assert!(
        (after - before - 0.1).abs() < 1e-9,
        "5000 steps of 20 us from {before} went to {after}"
    );
    assert_eq!(out["unpause"][0], Json::Bool(true));
    assert_eq!(
        out["step_while_running"][0], 4,
        "RESULT_OPERATION_FAILED for step while running"
    );
    assert!(
        out["received_after_unpause"].as_u64().unwrap() > 20,
        "{out}"
    );
}

/// list / get / set / describe through `rclpy.parameter_client`, with full descriptors.
#[test]
fn rclpy_parameter_client_lists_gets_sets_and_describes() {
    if !inside_netns("rclpy_parameter_client_lists_gets_sets_and_describes") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = rclpy(&[], "params", 1.0, 46, &[]);
    let names = strings(&out["names"]);
    for spec in blade_dynamics::settings::Configuration::params() {
        assert!(
            names.iter().any(|n| n == spec.name),
            "{} not listed\n{log}",
            spec.name
        );
    }
    assert!(names.iter().any(|n| n == "use_sim_time"));
    assert_eq!(
        out["get"],
        serde_json::json!([[3, 400.0], [3, 0.5], [0, 0.0]])
    );
    assert_eq!(out["types"], serde_json::json!([3, 1, 0]));
    let d = &out["describe"];
    assert_eq!(d[0]["name"], "damper.mass");
    assert!(
        d[0]["description"].as_str().unwrap().ends_with("[kg]"),
        "{}",
        d[0]
    );
    assert!(
        d[0]["additional_constraints"]
            .as_str()
            .unwrap()
            .contains("damper.equivalent_mass")
    );
    // excitation.amplitude: [0, MAX_AMPLITUDE].
    assert_eq!(
        d[1]["floating_point_range"],
        serde_json::json!([[0.0, blade_dynamics::config::MAX_AMPLITUDE]])
    );
    assert_eq!(d[2]["name"], "publish_rate");
    assert!(
        d[2]["additional_constraints"]
            .as_str()
            .unwrap()
            .contains("1 / integration.step")
    );
    assert_eq!(d[4]["name"], "integration.step");
    assert_eq!(
        d[4]["read_only"],
        Json::Bool(true),
        "a parameter fixed while running"
    );
    assert!(
        d[4]["additional_constraints"]
            .as_str()
            .unwrap()
            .contains("fixed while running")
    );
    assert_eq!(d[5]["type"], 0, "an unknown name is described as NOT_SET");
    assert_eq!(out["set"][0], serde_json::json!([true, ""]));
    assert_eq!(out["set"][1][0], Json::Bool(false));
    assert!(out["set"][1][1].as_str().unwrap().contains("blade.mass"));
    assert_eq!(out["set_atomically_bad"][0], Json::Bool(false));
    // An integer for a double is refused with what to write instead, and changes nothing.
    assert_eq!(out["set_integer_for_double"][0], Json::Bool(false));
    let reason = out["set_integer_for_double"][1].as_str().unwrap();
    assert!(
        reason.contains("`excitation.amplitude` is a double") && reason.contains("300.0"),
        "{reason}"
    );
    assert_eq!(
        f(&out["amplitude_after"]),
        250.0,
        "an atomic set that failed, and a set of the wrong type, changed nothing"
    );
}

/// At 1 kHz one subscriber frozen with SIGSTOP costs a healthy one nothing: no sample lost,
/// and the frozen one gets nothing while frozen.
#[test]
fn a_frozen_subscriber_costs_a_healthy_one_nothing() {
    if !inside_netns("a_frozen_subscriber_costs_a_healthy_one_nothing") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = rclpy(&["-p publish_rate:=1000.0"], "stall", 12.0, 47, &[]);
    let stamps: Vec<f64> = out["stamps"].as_array().unwrap().iter().map(f).collect();
    assert!(stamps.len() > 10_000, "only {} states\n{log}", stamps.len());
    let mut gaps = 0;
    for pair in stamps.windows(2) {
        if (pair[1] - pair[0] - 0.001).abs() > 1e-9 {
            gaps += 1;
        }
    }
    assert_eq!(
        gaps, 0,
        "the healthy subscriber missed samples while the other was frozen\n{log}"
    );
    assert!(!log.contains("WouldBlock"), "publish blocked:\n{log}");
    // The frozen one, and only it, is named on /rosout (here: the node's stderr copy of it).
    let (frozen, healthy) = (
        out["gids"]["frozen_listener"]
            .as_str()
            .expect("frozen subscriber's gid"),
        out["gids"]["rclpy_peer"]
            .as_str()
            .expect("healthy subscriber's gid"),
    );
    let warnings: Vec<&str> = log
        .lines()
        .filter(|l| l.contains("is not keeping up"))
        .collect();
    assert!(
        warnings
            .iter()
            .any(|w| w.contains(frozen) && w.contains("/state")),
        "no warning names the frozen subscriber {frozen}:\n{log}"
    );
    assert!(
        !warnings.iter().any(|w| w.contains(healthy)),
        "the healthy subscriber {healthy} was named:\n{log}"
    );
}

/// Runs `tests/wire/message_lost_peer.py MODE SECONDS` (rclpy on Fast DDS) against the node
/// publishing at 1 kHz.
fn message_lost_peer(
    mode: &str,
    seconds: f64,
    domain: u16,
    env: &[(&str, &str)],
) -> (Json, String) {
    common::require_python("rclpy, rmw_fastrtps_cpp, blade_dynamics.msg");
    let mut env = env.to_vec();
    env.push(("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp"));
    node_and_python(
        &["-p publish_rate:=1000.0"],
        "tests/wire/message_lost_peer.py",
        mode,
        seconds,
        domain,
        &env,
    )
}

/// The message_lost event of `ros2 topic echo`, from rclpy on Fast DDS
/// (`tests/wire/message_lost_peer.py`: `SubscriptionEventCallbacks(message_lost=...)` with
/// echo's QoS) at 1 kHz: a fresh participant per join, 5 joins in turn on each of
/// `joint_states`, `/clock` and `state` (each a new reader of a writer that has written for a
/// while, and repeated joins after readers left), every one received and none told of a lost
/// sample. Before rustdds patch 15, 3 to 6 per join at 1 kHz and 1 in most joins at 100 Hz.
#[test]
fn late_and_repeated_joiners_are_told_of_no_lost_message() {
    if !inside_netns("late_and_repeated_joiners_are_told_of_no_lost_message") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = message_lost_peer("fresh", 10.0, 50, &[("LOST_RUNS", "5")]);
    for topic in ["joint_states", "clock", "state"] {
        let t = &out["topics"][topic];
        assert_eq!(
            t["received"], 5,
            "joins of {topic} that got a message: {t}\n{log}"
        );
        assert_eq!(
            t["lost_total"], 0,
            "messages lost for joiners of {topic}: {t}\n{log}"
        );
    }
}

/// The same for one subscription per topic over 5 s of a steady 1 kHz stream: no message_lost
/// event from the join on.
#[test]
fn a_steady_1_khz_stream_loses_no_message() {
    if !inside_netns("a_steady_1_khz_stream_loses_no_message") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = message_lost_peer("stream", 5.0, 51, &[]);
    for topic in ["joint_states", "clock", "state"] {
        let t = &out["topics"][topic];
        assert!(
            t["received"].as_u64().unwrap_or(0) > 1000,
            "{topic} at 1 kHz for 5 s: {t}\n{log}"
        );
        assert_eq!(t["lost_total"], 0, "messages lost on {topic}: {t}\n{log}");
    }
}

/// `ros2 topic pub --once` as rclpy does it, 100 times: a fresh publisher waits until it sees
/// the node's subscription, publishes one command and is destroyed at once; every command takes
/// effect (or, for the refused ones, gets its reason on `/rosout`), and every call of a fresh
/// Trigger client is answered.
#[test]
fn every_once_publisher_and_fresh_client_is_heard() {
    if !inside_netns("every_once_publisher_and_fresh_client_is_heard") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = rclpy(&[], "once", 1.0, 48, &[("ONCE_COUNT", "100")]);
    let accepted: Vec<f64> = out["accepted"].as_array().unwrap().iter().map(f).collect();
    let expected: Vec<f64> = (0..100).map(|i| 100.0 + i as f64).collect();
    let missing: Vec<&f64> = expected.iter().filter(|e| !accepted.contains(e)).collect();
    assert!(
        missing.is_empty(),
        "{} of 100 --once commands lost: {missing:?}\n{log}",
        missing.len()
    );
    assert_eq!(
        out["refused"], 100,
        "refusals on /rosout for 100 bad --once commands"
    );
    assert_eq!(
        out["service_answers"], 100,
        "answers to 100 fresh Trigger clients\n{log}"
    );
}

/// A node whose step does not resolve its damping (h c1 / m1 = 4e4, far outside RK4's stable
/// region; the parameters pass validation, which bounds the step by the stiffest undamped
/// mode): its state overflows within a few steps. The node publishes nothing non-finite,
/// pauses by itself, says why on `/rosout` (level ERROR) and in `get_simulation_state`, refuses
/// to resume or step, and runs again once the damping is mended and the simulation reset.
#[test]
fn a_diverging_simulation_pauses_says_why_and_runs_again_after_a_reset() {
    if !inside_netns("a_diverging_simulation_pauses_says_why_and_runs_again_after_a_reset") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = rclpy(&["-p blade.damping:=1e9"], "diverged", 1.0, 49, &[]);
    let why = "the simulation diverged at t = ";
    let (state, message) = (&out["state"][0], out["state"][1].as_str().unwrap_or(""));
    assert_eq!(state, 2, "STATE_PAUSED expected: {out}\n{log}");
    assert!(message.contains(why), "{out}\n{log}");
    // Trigger: success false; StepSimulation: RESULT_OPERATION_FAILED (4).
    assert_eq!(out["unpause"][0], false, "{out}\n{log}");
    assert_eq!(out["step"][0], 4, "{out}\n{log}");
    for refused in [&out["unpause"], &out["step"]] {
        assert!(
            refused[1].as_str().unwrap_or("").contains(why)
                && refused[1].as_str().unwrap_or("").contains("reset"),
            "{refused}\n{log}"
        );
    }
    // Nothing non-finite was published (JSON has no NaN: the peer writes it as null).
    for s in out["states_while_diverged"].as_array().unwrap() {
        assert!(
            s.as_array()
                .unwrap()
                .iter()
                .all(|v| v.as_f64().is_some_and(f64::is_finite)),
            "a non-finite state was published: {s}\n{log}"
        );
    }
    let errors: Vec<&Json> = out["rosout"]
        .as_array()
        .unwrap()
        .iter()
        .filter(|l| l["msg"].as_str().unwrap_or("").contains(why))
        .collect();
    assert_eq!(errors.len(), 1, "{out}\n{log}");
    assert_eq!(
        errors[0]["level"], 40,
        "ERROR level expected: {}",
        errors[0]
    );
    assert!(log.contains(&format!("[ERROR] {why}")), "{log}");
    // Mended and reset: it runs, and says nothing of the divergence any more.
    assert_eq!(out["set"][0][0], true, "{out}");
    assert_eq!(out["reset"][0], 1, "RESULT_OK expected: {out}");
    assert_eq!(out["unpause_after_reset"][0], true, "{out}");
    let after = out["states_after_reset"].as_array().unwrap();
    assert!(after.len() > 10, "{out}\n{log}");
    assert!(
        after.iter().all(|s| s
            .as_array()
            .unwrap()
            .iter()
            .all(|v| v.as_f64().is_some_and(f64::is_finite))),
        "{out}"
    );
    assert_eq!(
        out["state_after_reset"][0], 1,
        "STATE_PLAYING expected: {out}"
    );
    assert_eq!(out["state_after_reset"][1], "", "{out}");
}

/// A subscriber that joins /rosout late (`ros2 topic echo /rosout`, rqt_console started after
/// the node) gets every line the node logged before, as from an rcl node (`/rosout` keeps the
/// last 1000 for 10 s: rcl's `rcl_qos_profile_rosout_default`), not only the last one: the
/// start-up line and the divergence's ERROR both, logged before it joined, in either order.
#[test]
fn a_late_rosout_subscriber_gets_the_lines_logged_before_it_joined() {
    if !inside_netns("a_late_rosout_subscriber_gets_the_lines_logged_before_it_joined") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = rclpy(&["-p blade.damping:=1e9"], "late_rosout", 2.0, 52, &[]);
    let lines = out["rosout"].as_array().unwrap();
    for expected in ["started /blade_node", "the simulation diverged at t = "] {
        assert!(
            lines
                .iter()
                .any(|l| l["msg"].as_str().unwrap_or("").contains(expected)),
            "no /rosout line with {expected:?} for a late subscriber: {out}\n{log}"
        );
    }
}

/// The bladed disc on the node (`-p disc.blades:=4`), as rclpy sees it: its own topics (and
/// not the blade's), every state equal to the core's disc until the first command, the batches
/// lossless, 2N joints whose efforts balance, the speed and excitation commands taken (a
/// fractional engine order refused on `/rosout`, saying why), and the node's recording of it
/// from t = 0 holding the same samples.
#[test]
fn rclpy_runs_the_bladed_disc_node() {
    use blade_dynamics::bag::disc::read_disc_run;
    use blade_dynamics::session::Session;
    if !inside_netns("rclpy_runs_the_bladed_disc_node") {
        return;
    }
    let _dds = exclusive();
    let dir = tempfile::tempdir().unwrap();
    let bag = dir.path().join("disc_bag");
    let physics = [
        "disc.blades:=4",
        "disc.coupling_stiffness:=2e4",
        "mistuning.scatter:=0.02",
        "mistuning.seed:=1",
    ];
    let mut args = vec!["--record", bag.to_str().unwrap(), "--ros-args"];
    for p in &physics {
        args.extend(["-p", p]);
    }
    let (out, log) = rclpy(&args, "disc", 2.0, 53, &[]);
    let topics = strings(&out["topics"]);
    for t in [
        "/disc_state",
        "/disc_state_batch",
        "/joint_states",
        "/events",
        "/clock",
    ] {
        assert!(topics.iter().any(|x| x == t), "{t} missing: {topics:?}");
    }
    for t in ["/state", "/state_batch", "/contact_wrench"] {
        assert!(
            !topics.iter().any(|x| x == t),
            "{t} on a disc node: {topics:?}"
        );
    }
    let mut p = Parameters::default();
    for a in &physics {
        let (name, value) = a.split_once(":=").unwrap();
        p = p
            .with_values([(name, &blade_dynamics::config::Value::parse_scalar(value))])
            .unwrap();
    }
    let h = p.integration.step;
    let commanded = f(&out["sent"][0][1]);
    assert!(commanded > 0.5, "the first command at {commanded} s\n{log}");
    let states = out["disc_state"].as_array().unwrap();
    let before: Vec<&Json> = states.iter().filter(|s| f(&s[0]) <= commanded).collect();
    assert!(
        before.len() > 50,
        "{} states before the command\n{log}",
        before.len()
    );
    // The core's disc, stepped to each state's stamp.
    let mut core = Session::disc(&p);
    let mut at = |t: f64| {
        let step = (t / h).round() as u64;
        assert!(core.system().steps() <= step, "stamps in order");
        while core.system().steps() < step {
            core.advance().unwrap();
        }
        core.system().sample()
    };
    for s in &before {
        let c = at(f(&s[0]));
        assert!(same(f(&s[1]), c.disc_speed) && same(f(&s[2]), c.disc_acceleration));
        for j in 0..4 {
            let x = &c.sectors[j];
            let expect = [
                x.y1,
                x.v1,
                x.y2,
                x.v2,
                x.normal_load,
                x.friction_force[0],
                x.friction_force[1],
                x.contact[0] as u8 as f64,
                x.contact[1] as u8 as f64,
                x.excitation_force,
                x.undamped_y1,
                x.undamped_v1,
            ];
            for (k, e) in expect.into_iter().enumerate() {
                let got = f(&s[3 + k][j]);
                assert!(
                    same(got, e),
                    "disc_state at {}: field {} of blade {j} is {got}, the core's {e}",
                    c.time,
                    3 + k
                );
            }
        }
    }
    // The batches: none lost, 100 samples of 4 blades each, equal to the core before the
    // command.
    let batches = out["disc_state_batch"].as_array().unwrap();
    assert!(batches.len() > 100, "{} batches", batches.len());
    let mut core = Session::disc(&p);
    let mut next: Option<f64> = None;
    for b in batches {
        let (start, period) = (f(&b[0]), f(&b[1]));
        assert_eq!(b[2].as_u64(), Some(4));
        let k = b[3].as_array().unwrap().len();
        let y1: Vec<f64> = b[4].as_array().unwrap().iter().map(f).collect();
        assert_eq!((k, y1.len()), (100, 400));
        if let Some(e) = next {
            assert!(
                (start - e).abs() < 1e-9,
                "a batch at {start}, expected {e}: lost"
            );
        }
        next = Some(start + k as f64 * period);
        if start + k as f64 * period < commanded {
            for i in 0..k {
                let step = ((start + i as f64 * period) / h).round() as u64;
                while core.system().steps() < step {
                    core.advance().unwrap();
                }
                let c = core.system().sample();
                for j in 0..4 {
                    assert!(
                        same(y1[i * 4 + j], c.sectors[j].y1),
                        "batch y1 at {}",
                        c.time
                    );
                }
            }
        }
    }
    // 2N joints, the N blades then the N dampers; their efforts balance (each contact's force
    // acts on a blade and, opposite, on a damper).
    let joints = out["joint_states"].as_array().unwrap();
    assert!(joints.len() > 100);
    let names = strings(&joints[0][1]);
    assert_eq!(
        names,
        [
            "blade_000",
            "blade_001",
            "blade_002",
            "blade_003",
            "damper_000",
            "damper_001",
            "damper_002",
            "damper_003"
        ]
    );
    for jt in joints {
        let effort: Vec<f64> = jt[4].as_array().unwrap().iter().map(f).collect();
        let scale: f64 = effort.iter().map(|e| e.abs()).sum::<f64>().max(1.0);
        assert!(
            effort.iter().sum::<f64>().abs() < 1e-9 * scale,
            "{effort:?}"
        );
        let t = f(&jt[0]);
        if let Some(s) = states.iter().find(|s| f(&s[0]) == t) {
            for j in 0..4 {
                assert!(same(f(&jt[2][j]), f(&s[3][j])) && same(f(&jt[2][4 + j]), f(&s[5][j])));
            }
        }
    }
    // The commands: the speed reached, the fractional engine order refused, the integer one
    // taken (nodal diameter 2 of 4: blades 0 and 2 in phase, 1 and 3 opposite).
    let last = states.last().unwrap();
    assert!((f(&last[1]) - 300.0).abs() < 1e-9, "disc speed {}", last[1]);
    let rosout_lines: Vec<&str> = out["rosout"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(|l| l["msg"].as_str())
        .collect();
    assert!(
        rosout_lines
            .iter()
            .any(|m| m.contains("the bladed disc of 4 blades")),
        "{rosout_lines:?}"
    );
    let rosout = out["rosout"].as_array().unwrap();
    assert!(
        rosout.iter().any(
            |l| l["msg"].as_str().is_some_and(|m| m.contains("engine_order")
                && m.contains("an integer on this bladed disc of 4 blades"))
        ),
        "no refusal of engine order 2.5 on /rosout: {rosout:?}"
    );
    let q: Vec<f64> = last[12].as_array().unwrap().iter().map(f).collect();
    for (j, sign) in [(1, -1.0), (2, 1.0), (3, -1.0)] {
        assert!((q[j] - sign * q[0]).abs() < 1e-9 * 200.0, "Q = {q:?}");
    }
    // The control services act on the disc as on the blade: nothing while paused, 5000 steps
    // (0.1 s) on request, running again after.
    assert_eq!(out["pause"][0], Json::Bool(true), "{}", out["pause"]);
    assert_eq!(out["received_while_paused"].as_u64(), Some(0));
    assert_eq!(out["step"][0].as_u64(), Some(1), "{}", out["step"]);
    let (t0, t1) = (f(&out["stepped_to"][0]), f(&out["stepped_to"][1]));
    assert!((t1 - t0 - 0.1).abs() < 1e-9, "stepped from {t0} to {t1}");
    assert_eq!(out["unpause"][0], Json::Bool(true), "{}", out["unpause"]);
    assert!(f(&states.last().unwrap()[0]) > t1, "running again");
    // The recording from t = 0: the same samples as the stream.
    let run = read_disc_run(&bag).unwrap_or_else(|e| panic!("{e}\n{log}"));
    assert_eq!(run.parameters.disc.blades, 4);
    assert!(
        run.report.events >= 3,
        "START, the speed and the excitation: {:?}",
        run.report
    );
    assert_eq!(run.blades.len(), 4);
    let record = &run.blades[2];
    assert_eq!(record.start_time, 0.0);
    for b in batches {
        let (start, period) = (f(&b[0]), f(&b[1]));
        let i0 = ((start - record.start_time) / record.interval).round() as usize;
        assert!((record.interval - period).abs() < 1e-15);
        for i in 0..100 {
            assert!(
                same(record.y1[i0 + i], f(&b[4][i * 4 + 2])),
                "the bag's blade 2 at {}",
                start + i as f64 * period
            );
        }
    }
}
