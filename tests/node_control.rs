//! The node's simulation-control and recording services, and its recordings, against peers
//! this project did not write: a Cyclone DDS Python peer (`tests/wire/control_peer.py`,
//! hand-written IDL types in `tests/wire/blade_types.py`) in both service mappings, and the
//! bag readers of the ROS 2 world (rosbags, mcap, mcap-ros2-support) on what the node recorded.
//!
//! Every process that opens a DDS participant runs in a private loopback-only network
//! namespace: under `launch_scripts/run_tests.sh` the whole suite already does; a test run any
//! other way re-runs itself inside `launch_scripts/netns.sh` before touching DDS.
//!
//! A full disk while recording is not tested: it cannot be made without a size-limited file
//! system (a loop device or tmpfs mount), which the tests cannot count on having.

use blade_dynamics::config::{ParameterSet, Parameters, Value};
use blade_dynamics::integrator::Simulation;
use blade_dynamics::settings::Configuration;
use serde_json::Value as Json;
use std::path::Path;
use std::process::Command;

mod common;
use common::{ROOT, exclusive, inside_netns};

/// What one run of the node with the control peer gave.
struct Run {
    /// The peer's JSON.
    out: Json,
    /// The node's stderr.
    log: String,
    /// The node was still running when the peer had finished.
    alive_at_end: bool,
    /// The node's exit status after SIGINT.
    node_rc: i32,
}

/// Starts the node with `node_args` (in directory `cwd`, with `env`), runs
/// `control_peer.py peer_args` against it, then stops the node with SIGINT. All in one bash
/// call, so in one network namespace.
fn node_and_peer(
    node_args: &str,
    peer_args: &str,
    domain: u16,
    cwd: &Path,
    env: &[(&str, &str)],
) -> Run {
    let dir = tempfile::tempdir().unwrap();
    let (json, log, rc) = (
        dir.path().join("peer.json"),
        dir.path().join("node.log"),
        dir.path().join("rc"),
    );
    let script = format!(
        "{node} {node_args} 2>{log} & NODE=$!; \
         python3 {root}/tests/wire/control_peer.py {peer_args} >{json}; PEER=$?; \
         kill -0 $NODE 2>/dev/null; ALIVE=$?; \
         kill -INT $NODE; wait $NODE; NODE_RC=$?; \
         echo $ALIVE $NODE_RC >{rc}; \
         [ $PEER -eq 0 ] || {{ echo peer failed >&2; exit 1; }}",
        node = env!("CARGO_BIN_EXE_blade_node"),
        root = ROOT,
        log = log.display(),
        json = json.display(),
        rc = rc.display(),
    );
    let mut cmd = Command::new("bash");
    cmd.args(["-c", &script])
        .current_dir(cwd)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env_remove("RMW_IMPLEMENTATION");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let status = cmd.status().expect("bash");
    let log = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(status.success(), "peer failed: {status}\nnode log:\n{log}");
    let rc = std::fs::read_to_string(&rc).expect("exit statuses");
    let rc: Vec<i32> = rc.split_whitespace().map(|x| x.parse().unwrap()).collect();
    let text = std::fs::read_to_string(&json).expect("peer output");
    Run {
        out: serde_json::from_str(&text).expect("peer JSON"),
        log,
        alive_at_end: rc[0] == 0,
        node_rc: rc[1],
    }
}

/// `control_peer.py bag|killed DIR`: the bag checks, which open no DDS participant.
fn check_bag(mode: &str, dir: &Path) -> Json {
    let out = Command::new("python3")
        .arg(Path::new(ROOT).join("tests/wire/control_peer.py"))
        .arg(mode)
        .arg(dir)
        .output()
        .expect("python3");
    assert!(
        out.status.success(),
        "control_peer.py {mode} {}: {}",
        dir.display(),
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("bag check JSON")
}

fn f(v: &Json) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

fn u(v: &Json) -> u64 {
    v.as_u64().unwrap_or(u64::MAX)
}

fn s(v: &Json) -> &str {
    v.as_str().unwrap_or("")
}

fn list(v: &Json) -> &[Json] {
    v.as_array().map_or(&[], Vec::as_slice)
}

/// The number after `prefix` in `text` (`"paused at t = 0.83 s"`, `"t = "` → 0.83).
fn number_after(text: &str, prefix: &str) -> f64 {
    text.split(prefix)
        .nth(1)
        .and_then(|r| r.split_whitespace().next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no number after `{prefix}` in {text:?}"))
}

/// The core's y1 for the same configuration, every step up to `t_end` (as `node_wire`'s
/// `core_samples`, keeping only y1).
fn core_y1(p: &Parameters, t_end: f64) -> Vec<f64> {
    let mut sim =
        Simulation::new(p.model(), p.drive(), p.integration()).with_baseline(p.simulation.baseline);
    let mut out = vec![sim.sample().y1];
    while sim.time() < t_end + 1e-9 {
        out.push(sim.step().y1);
    }
    out
}

/// The core's y1 at `t` (on the step grid).
fn at(core: &[f64], h: f64, t: f64) -> f64 {
    let i = (t / h).round() as usize;
    *core
        .get(i)
        .unwrap_or_else(|| panic!("t = {t} beyond the core run"))
}

/// `[stamp, y1]` states: consecutive on the 100 Hz grid from `first`, y1 bit for bit the core's.
fn states_are_the_core_stream(states: &[Json], first: f64, core: &[f64], h: f64, what: &str) {
    assert!(!states.is_empty(), "{what}: no states");
    for (k, st) in states.iter().enumerate() {
        let t = f(&st[0]);
        let expect = first + 0.01 * k as f64;
        assert!(
            (t - expect).abs() < 1e-9,
            "{what}: state {k} at t = {t}, expected {expect} (a gap or a jump)"
        );
        let c = at(core, h, t);
        assert_eq!(
            f(&st[1]).to_bits(),
            c.to_bits(),
            "{what}: y1 at t = {t} is {} on the wire, {c} in the core",
            st[1],
        );
    }
}

/// Batches `[start, period, [y1...]]`: back to back at 1e-4 s from `first_start`, each y1
/// bit for bit the core's. Returns the number of samples.
fn batches_are_the_core_stream(
    batches: &[Json],
    first_start: f64,
    core: &[f64],
    h: f64,
    what: &str,
) -> usize {
    assert!(!batches.is_empty(), "{what}: no state_batch");
    let mut expected = first_start;
    let mut n = 0;
    // From t = 0: the published batches begin at the first 10 kHz instant after it (1e-4 s);
    // a recording of its own batches begins with the sample at t = 0 itself.
    if first_start == 1e-4 && f(&batches[0][0]) == 0.0 {
        expected = 0.0;
    }
    for b in batches {
        let (start, period) = (f(&b[0]), f(&b[1]));
        assert!(
            (start - expected).abs() < 1e-9,
            "{what}: batch starts at {start}, expected {expected}: samples missing"
        );
        assert!((period - 1e-4).abs() < 1e-15, "{what}: period {period}");
        let y = list(&b[2]);
        assert!(!y.is_empty(), "{what}: an empty batch at {start}");
        for (i, yi) in y.iter().enumerate() {
            let t = start + i as f64 * period;
            let c = at(core, h, t);
            assert_eq!(
                f(yi).to_bits(),
                c.to_bits(),
                "{what}: batch sample at t = {t} is {yi}, {c} in the core",
            );
        }
        n += y.len();
        expected = start + y.len() as f64 * period;
    }
    n
}

/// The Cyclone peer runs the simulation through the simulation_interfaces and std_srvs
/// services, in both service mappings: the "enhanced" one (RMW_IMPLEMENTATION unset; plain
/// payloads) and rmw_cyclonedds_cpp's (a 16-byte `guid, seq` header the reply must echo).
/// Every answer is checked, and the stream around each call: paused means still, a step
/// request advances exactly its steps, a reset goes back to t = 0, and the states are the
/// core's bit for bit throughout. The node goes on publishing and exits 0 on SIGINT.
#[test]
fn cyclone_peer_controls_the_simulation() {
    // One at a time, also across the re-runs in network namespaces (CPU for the pacing).
    let _dds = exclusive();
    if !inside_netns("cyclone_peer_controls_the_simulation") {
        return;
    }
    control_in_mapping("plain", &[], 21);
    control_in_mapping(
        "cyclone",
        &[("RMW_IMPLEMENTATION", "rmw_cyclonedds_cpp")],
        22,
    );
}

/// A step request of 10 000 000 steps while paused does not hold the node's services: it
/// answers get_simulation_state meanwhile, and a pause or a reset stops the step, whose answer
/// says so. 99 such requests at once: one is taken, the others refused at once, and the node
/// still answers (issue 19.6: every control service, get_simulation_state included, went
/// unanswered for about 5 minutes).
#[test]
fn a_long_step_holds_no_service_and_a_pause_or_reset_stops_it() {
    let _dds = exclusive();
    if !inside_netns("a_long_step_holds_no_service_and_a_pause_or_reset_stops_it") {
        return;
    }
    let cwd = tempfile::tempdir().unwrap();
    let run = node_and_peer("", "long_step", 27, cwd.path(), &[]);
    let (out, log) = (&run.out, &run.log);
    let ctx = format!("{out}\nnode log:\n{log}");
    assert_eq!(out["discovered"], Json::Bool(true), "node not found; {ctx}");
    assert_eq!(out["pause"]["success"], Json::Bool(true), "{ctx}");
    const PAUSED: u64 = 2; // simulation_interfaces/msg/SimulationState STATE_PAUSED
    for stop in ["pause", "reset"] {
        assert_eq!(
            out[format!("{stop}_state_while_stepping")].as_u64(),
            Some(PAUSED),
            "get_simulation_state while stepping; {ctx}"
        );
        let step = &out[format!("{stop}_step")];
        assert!(
            s(&step["message"]).starts_with(&format!("interrupted by a {stop} after ")),
            "the step's answer; {ctx}"
        );
        assert_eq!(
            step["result"].as_u64(),
            Some(4),
            "RESULT_OPERATION_FAILED; {ctx}"
        );
    }
    assert_eq!(out["pause_stop"]["success"], Json::Bool(true), "{ctx}");
    assert!(
        s(&out["pause_stop"]["message"]).contains("the step request in progress was stopped"),
        "{ctx}"
    );
    assert_eq!(
        out["reset_stop"]["result"].as_u64(),
        Some(1),
        "RESULT_OK; {ctx}"
    );
    assert_eq!(out["flood_state"].as_u64(), Some(PAUSED), "{ctx}");
    assert_eq!(out["flood_pause"]["success"], Json::Bool(true), "{ctx}");
    assert!(run.alive_at_end && run.node_rc == 0, "{ctx}");
}

/// Recordings one after the other are bounded together by `record.max_total_size` (issue
/// 19.8: an anonymous peer recorded 10 bags of 827 MB in 8.5 s; `record.max_size` bounds one):
/// each is given what is left, and once too little is left a start is refused with the reason,
/// while the node goes on.
#[test]
fn recordings_together_stay_within_max_total_size() {
    let _dds = exclusive();
    if !inside_netns("recordings_together_stay_within_max_total_size") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let total = 700_000u64;
    let run = node_and_peer(
        &format!(
            "--record-dir {} --ros-args -p real_time_factor:=4.0 -p record.every_step:=true \
             -p record.max_size:=250000 -p record.max_total_size:={total}",
            dir.path().display()
        ),
        "record_total",
        28,
        dir.path(),
        &[],
    );
    let (out, log) = (&run.out, &run.log);
    let ctx = format!("{out}\nnode log:\n{log}");
    assert_eq!(out["discovered"], Json::Bool(true), "{ctx}");
    let starts: Vec<(bool, String)> = list(&out["starts"])
        .iter()
        .map(|r| {
            (
                r["success"] == Json::Bool(true),
                s(&r["message"]).to_string(),
            )
        })
        .collect();
    // Every step recorded, so that a bag fills within the peer's 1.5 s on a slow machine too.
    // Each bag's messages 250 000 bytes at most (about 274 000 on disk), 700 000 together: the
    // third gets what is left, and with less than 64 kB left the fourth is refused, and so is
    // the fifth.
    assert!(
        starts[..3].iter().all(|(ok, _)| *ok),
        "the first three start; {ctx}"
    );
    for (ok, message) in &starts[3..] {
        assert!(!ok, "a start past the total; {ctx}");
        assert!(
            message.starts_with("recording refused: this node's 3 recordings since it started")
                && message.contains(&format!("record.max_total_size is {total} bytes")),
            "{message}"
        );
    }
    let on_disk: u64 = std::fs::read_dir(dir.path())
        .unwrap()
        .filter_map(Result::ok)
        .filter(|e| e.path().is_dir())
        .flat_map(|bag| std::fs::read_dir(bag.path()).unwrap())
        .filter_map(Result::ok)
        .map(|f| f.metadata().unwrap().len())
        .sum();
    // The limits bound the messages' records; a bag's files add its metadata and index.
    assert!(
        on_disk <= total + 3 * 16_384,
        "{on_disk} bytes on disk; {ctx}"
    );
    assert!(run.alive_at_end && run.node_rc == 0, "{ctx}");
}

fn control_in_mapping(mapping: &str, env: &[(&str, &str)], domain: u16) {
    let cwd = tempfile::tempdir().unwrap();
    let run = node_and_peer("", &format!("control {mapping}"), domain, cwd.path(), env);
    let (out, log) = (&run.out, &run.log);
    let ctx = format!("mapping {mapping}; node log:\n{log}");
    assert_eq!(out["discovered"], Json::Bool(true), "node not found; {ctx}");
    let p = Parameters::default();
    let h = p.integration.step;
    assert_eq!(h, 2e-5);

    // get_simulator_features.
    let features: Vec<u64> = list(&out["features"]["features"]).iter().map(u).collect();
    for want in [20, 24, 25, 26, 31, 32] {
        assert!(
            features.contains(&want),
            "feature {want} missing from {features:?}; {ctx}"
        );
    }
    // Playing at first; a step while running is refused.
    assert_eq!(
        u(&out["state_playing"]["state"]),
        1,
        "{}",
        out["state_playing"]
    );
    assert_eq!(u(&out["state_playing"]["result"]), 1);
    let step_running = &out["step_running"];
    assert_eq!(u(&step_running["result"]), 4, "{step_running}; {ctx}");
    assert!(
        s(&step_running["message"]).contains("pause"),
        "{step_running}"
    );

    // pause: the state says PAUSED and the stream stands still.
    assert_eq!(
        out["pause"]["success"],
        Json::Bool(true),
        "{}; {ctx}",
        out["pause"]
    );
    let t_pause = number_after(s(&out["pause"]["message"]), "t = ");
    assert_eq!(
        u(&out["state_paused"]["state"]),
        2,
        "{}",
        out["state_paused"]
    );
    let last = f(&out["paused_last_stamp"]);
    assert!(
        last <= t_pause + 1e-12,
        "a state at {last} after pausing at {t_pause}"
    );
    assert!(
        list(&out["paused_later"]).is_empty(),
        "the stream went on while paused: {}",
        out["paused_later"]
    );

    // step_simulation 5000: exactly 0.1 s of simulated time, the states on the way published,
    // identical to the core's.
    let step = &out["step_5000"];
    assert_eq!(u(&step["result"]), 1, "{step}; {ctx}");
    let t_step = number_after(s(&step["message"]), "t = ");
    assert!(
        (t_step - t_pause - 5000.0 * 2e-5).abs() < 1e-9,
        "stepped from {t_pause} to {t_step}, not by 0.1 s"
    );
    let core = core_y1(&p, t_pause + 2.0);
    let stepped = list(&out["step_5000_states"]);
    assert_eq!(
        stepped.len(),
        10,
        "5000 steps publish 10 states at 100 Hz: {}",
        out["step_5000_states"]
    );
    states_are_the_core_stream(stepped, last + 0.01, &core, h, "stepped");
    let t_last = f(&stepped[9][0]);
    assert!(t_last <= t_step + 1e-9 && t_last > t_step - 0.01);
    let clock: Vec<f64> = list(&out["step_5000_clock"]).iter().map(f).collect();
    assert_eq!(clock.len(), 10, "/clock while stepping: {clock:?}");
    assert!(
        (clock[9] - t_last).abs() < 1e-9,
        "/clock ends at {}",
        clock[9]
    );

    // Steps out of range: refused, naming what is allowed.
    assert_eq!(u(&out["step_0"]["result"]), 4, "{}", out["step_0"]);
    let max = &out["step_max"];
    assert_eq!(u(&max["result"]), 4, "{max}");
    assert!(
        s(&max["message"]).contains("18446744073709551615")
            && s(&max["message"]).contains("1 to 10000000"),
        "{max}"
    );

    // reset_simulation while paused: back to t = 0, one state there, still paused.
    assert_eq!(u(&out["reset_all"]["result"]), 1, "{}", out["reset_all"]);
    let reset = list(&out["reset_states"]);
    assert_eq!(reset.len(), 1, "after the reset: {}", out["reset_states"]);
    states_are_the_core_stream(reset, 0.0, &core, h, "reset");
    assert_eq!(
        u(&out["state_after_reset"]["state"]),
        2,
        "{}",
        out["state_after_reset"]
    );
    // A reset of the time alone is not a feature; state 7 is no state.
    let time_only = &out["reset_time"];
    assert_eq!(u(&time_only["result"]), 0, "{time_only}");
    assert!(s(&time_only["message"]).contains("scope 1"), "{time_only}");
    let bad_state = &out["set_7"];
    assert_eq!(u(&bad_state["result"]), 103, "{bad_state}");
    assert!(s(&bad_state["message"]).contains("state 7"), "{bad_state}");

    // set_simulation_state PLAYING: time runs again from 0, the core's trajectory; an unpause
    // then is a no-op that says so, and the stream goes on.
    assert_eq!(
        u(&out["set_playing"]["result"]),
        1,
        "{}",
        out["set_playing"]
    );
    let playing = list(&out["playing_states"]);
    states_are_the_core_stream(playing, 0.01, &core, h, "playing");
    let unpause = &out["unpause"];
    assert_eq!(unpause["success"], Json::Bool(true), "{unpause}");
    assert!(s(&unpause["message"]).contains("already"), "{unpause}");
    let before_unpause = u(&out["unpause_after"]) as usize;
    assert!(before_unpause > 0, "no state between PLAYING and unpause");
    assert!(
        playing.len() > before_unpause,
        "no state after the unpause: the simulation stopped"
    );

    // rmw_cyclonedds_cpp's mapping: every reply echoes its request's guid and sequence number.
    let echo = list(&out["echo"]);
    if mapping == "cyclone" {
        assert_eq!(echo.len(), 14, "one reply per call: {}", out["echo"]);
        for e in echo {
            assert_eq!(e[1], e[3], "guid not echoed: {e}");
            assert_eq!(e[2], e[4], "seq not echoed: {e}");
        }
    } else {
        assert!(echo.is_empty());
    }
    assert!(run.alive_at_end, "the node had ended; {ctx}");
    assert_eq!(run.node_rc, 0, "exit status after SIGINT; {ctx}");
}

/// Records with `--record` at real_time_factor 4 and stops the node with `signal` after
/// `seconds`; returns the bag directory (in `tmp`) and the node's exit status and log.
fn record_and_signal(
    tmp: &Path,
    signal: &str,
    seconds: f64,
    domain: u16,
) -> (std::path::PathBuf, i32, String) {
    let bag = tmp.join(format!("bag_{}", signal.to_lowercase()));
    let log = tmp.join(format!("node_{}.log", signal.to_lowercase()));
    let script = format!(
        "{node} --record {bag} --ros-args -p real_time_factor:=4 2>{log} & NODE=$!; \
         sleep {seconds}; kill -{signal} $NODE; wait $NODE",
        node = env!("CARGO_BIN_EXE_blade_node"),
        bag = bag.display(),
        log = log.display(),
    );
    let status = Command::new("bash")
        .args(["-c", &script])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .env_remove("RMW_IMPLEMENTATION")
        .status()
        .expect("bash");
    let log = std::fs::read_to_string(&log).unwrap_or_default();
    // A shell reports death by signal N as 128 + N.
    (bag, status.code().unwrap_or(-1), log)
}

/// `blade_node --record DIR` leaves a bag that the ROS 2 world reads: after SIGTERM and SIGINT
/// a finished one (rosbags and mcap_ros2 decode every message, as many as metadata.yaml
/// counts); after kill -9 one readable up to its last flush (mcap's non-seeking reader, and
/// `blade_sim analyze`, which warns that the file ends early). In each, the 10 kHz samples
/// run from the first instant after t = 0 without a gap and are the core's bit for bit.
#[test]
fn recording_survives_sigint_sigterm_and_kill_9() {
    // One at a time, also across the re-runs in network namespaces (CPU for the pacing).
    let _dds = exclusive();
    if !inside_netns("recording_survives_sigint_sigterm_and_kill_9") {
        return;
    }
    let tmp = tempfile::tempdir().unwrap();
    let p = Configuration::default()
        .with_values([("real_time_factor", &Value::Double(4.0))])
        .unwrap()
        .physics;
    let h = p.integration.step;
    // 3 s of wall time at 4x is about 12 s of simulated time; the core goes a little further.
    let core = core_y1(&p, 16.0);

    for signal in ["TERM", "INT"] {
        let (bag, rc, log) = record_and_signal(tmp.path(), signal, 3.0, 23);
        assert_eq!(rc, 0, "SIG{signal}: exit status; node log:\n{log}");
        assert!(
            log.contains("closed"),
            "SIG{signal}: bag not closed:\n{log}"
        );
        let name = bag.file_name().unwrap().to_string_lossy().into_owned();
        assert!(
            bag.join("metadata.yaml").is_file(),
            "SIG{signal}: no metadata.yaml"
        );
        assert!(
            bag.join(format!("{name}_0.mcap")).is_file(),
            "SIG{signal}: no {name}_0.mcap"
        );
        let out = check_bag("bag", &bag);
        let meta = &out["metadata"];
        let total = u(&meta["message_count"]);
        assert!(total > 0);
        assert!(
            out["rosbags"]["error"].is_null(),
            "SIG{signal}: rosbags: {}",
            out["rosbags"]["error"]
        );
        assert_eq!(
            u(&out["rosbags"]["count"]),
            total,
            "SIG{signal}: rosbags count"
        );
        assert_eq!(
            u(&out["mcap_ros2"]["count"]),
            total,
            "SIG{signal}: mcap_ros2 count"
        );
        assert_eq!(out["rosbags"]["topics"], meta["topics"], "SIG{signal}");
        assert_eq!(out["mcap_ros2"]["topics"], meta["topics"], "SIG{signal}");
        assert_eq!(
            out["batches_agree"],
            Json::Bool(true),
            "SIG{signal}: the readers differ"
        );
        let n = batches_are_the_core_stream(
            list(&out["batches"]),
            1e-4,
            &core,
            h,
            &format!("SIG{signal}"),
        );
        assert!(n > 10_000, "SIG{signal}: only {n} samples");
        states_are_the_core_stream(
            list(&out["states"]),
            0.0,
            &core,
            h,
            &format!("SIG{signal} state"),
        );
    }

    // kill -9: no summary, no footer.
    let (bag, rc, log) = record_and_signal(tmp.path(), "KILL", 2.5, 23);
    assert_eq!(rc, 128 + 9, "kill -9: exit status; node log:\n{log}");
    let out = check_bag("killed", &bag);
    let name = bag.file_name().unwrap().to_string_lossy().into_owned();
    let files: Vec<&str> = list(&out["files"]).iter().map(s).collect();
    assert!(
        files.contains(&"metadata.yaml") && files.contains(&format!("{name}_0.mcap").as_str()),
        "kill -9 left {files:?}"
    );
    // metadata.yaml is as of the last flush: the file holds at least that much.
    let flushed = u(&out["metadata"]["message_count"]);
    let read = u(&out["mcap"]["count"]);
    assert!(flushed > 0, "metadata.yaml: {}", out["metadata"]);
    assert!(
        read >= flushed,
        "mcap read {read} messages, metadata.yaml counted {flushed} at the last flush"
    );
    let n = batches_are_the_core_stream(list(&out["batches"]), 1e-4, &core, h, "kill -9");
    assert!(n > 0);
    eprintln!(
        "kill -9: metadata.yaml counts {flushed} messages, mcap's NonSeekingReader read {read} \
         ({n} state_batch samples), ending with {}; rosbags: {} messages, error {}",
        out["mcap"]["end"], out["rosbags"]["count"], out["rosbags"]["error"]
    );
    let analysis = Command::new(env!("CARGO_BIN_EXE_blade_sim"))
        .arg("analyze")
        .arg(&bag)
        .arg("--no-plots")
        .arg("--out")
        .arg(tmp.path().join("analysis"))
        .output()
        .expect("blade_sim analyze");
    let text = String::from_utf8_lossy(&analysis.stdout).into_owned()
        + &String::from_utf8_lossy(&analysis.stderr);
    assert!(
        analysis.status.success(),
        "analyze on the killed bag failed:\n{text}"
    );
    assert!(
        text.lines()
            .any(|l| l.starts_with("warning:") && l.contains("ends early")),
        "no warning that the file ends early:\n{text}"
    );
}

/// Recording by service, and by the `record.*` parameters set through the parameter services:
/// start and stop answer with what they did, a second start or stop says why not, a
/// recording into an existing directory is refused by the parameter validator, and one into an
/// impossible place fails with the path while the simulation goes on. The bag reads with
/// rosbags and holds the core's samples.
#[test]
fn recording_by_service_and_parameter() {
    // One at a time, also across the re-runs in network namespaces (CPU for the pacing).
    let _dds = exclusive();
    if !inside_netns("recording_by_service_and_parameter") {
        return;
    }
    let cwd = tempfile::tempdir().unwrap();
    // A regular file where the unwritable path wants a directory (refused even as root).
    std::fs::write(cwd.path().join("afile"), b"").unwrap();
    // A symbolic link out of the recording directory (the node's cwd).
    let outside = tempfile::tempdir().unwrap();
    std::os::unix::fs::symlink(outside.path(), cwd.path().join("link")).unwrap();
    let run = node_and_peer("", "record", 24, cwd.path(), &[]);
    let (out, log) = (&run.out, &run.log);
    assert_eq!(
        out["discovered"],
        Json::Bool(true),
        "node not found:\n{log}"
    );

    assert_eq!(
        out["set_path"][0][0],
        Json::Bool(true),
        "{}",
        out["set_path"]
    );
    let start = &out["start"];
    assert_eq!(start["success"], Json::Bool(true), "{start}\n{log}");
    assert!(s(&start["message"]).contains("bag1"), "{start}");
    let again = &out["start_again"];
    assert_eq!(again["success"], Json::Bool(false), "{again}");
    assert!(
        s(&again["message"]).contains("already recording"),
        "{again}"
    );
    let stop = &out["stop"];
    assert_eq!(stop["success"], Json::Bool(true), "{stop}");
    let count = number_after(s(&stop["message"]), "closed: ");
    assert!(count > 0.0, "{stop}");
    let stop_again = &out["stop_again"];
    assert_eq!(stop_again["success"], Json::Bool(false), "{stop_again}");
    assert!(
        s(&stop_again["message"]).contains("not recording"),
        "{stop_again}"
    );
    // record.enabled := true while record.path names the bag just written: refused.
    let enable = &out["enable_existing"][0];
    assert_eq!(enable[0], Json::Bool(false), "{enable}");
    assert!(s(&enable[1]).contains("record.path"), "{enable}");
    // A path under a regular file: the start fails naming it; the stream goes on.
    assert_eq!(
        out["set_bad_path"][0][0],
        Json::Bool(true),
        "{}",
        out["set_bad_path"]
    );
    let bad = &out["start_bad"];
    assert_eq!(bad["success"], Json::Bool(false), "{bad}");
    assert!(s(&bad["message"]).contains("afile"), "{bad}");
    // Names out of the recording directory are refused with what is allowed; the empty name
    // (one from the time) is taken.
    for (path, problem) in [
        ("/tmp/anywhere", "is absolute"),
        ("../up", "has a `..` component"),
        ("a/../../b", "has a `..` component"),
        ("bag\nforged", "control character '\\n'"),
    ] {
        let r = &out["set_escaping"][path][0];
        assert_eq!(r[0], Json::Bool(false), "{path:?}: {r}");
        assert!(
            s(&r[1]).contains(problem) && s(&r[1]).contains("relative path inside"),
            "{path:?}: {r}"
        );
    }
    assert_eq!(out["set_escaping"][""][0][0], Json::Bool(true));
    assert_eq!(
        out["set_link"][0][0],
        Json::Bool(true),
        "{}",
        out["set_link"]
    );
    let link = &out["start_link"];
    assert_eq!(link["success"], Json::Bool(false), "{link}");
    assert!(s(&link["message"]).contains("is a symbolic link"), "{link}");
    assert_eq!(
        std::fs::read_dir(outside.path()).unwrap().count(),
        0,
        "something was written through the link"
    );
    assert!(
        !log.contains("\nforged"),
        "a record.path forged a log line:\n{log}"
    );
    assert!(
        !list(&out["after_bad"]).is_empty(),
        "no state after the failed start: the simulation stopped"
    );
    assert!(run.alive_at_end, "the node had ended:\n{log}");
    assert_eq!(run.node_rc, 0, "exit status after SIGINT:\n{log}");

    // The bag, in the node's working directory: rosbags reads every message; the samples
    // from the start of the recording are the core's.
    let bag = cwd.path().join("bag1");
    let checked = check_bag("bag", &bag);
    let total = u(&checked["metadata"]["message_count"]);
    assert_eq!(total as f64, count, "stop_recording said {count} messages");
    assert!(
        checked["rosbags"]["error"].is_null(),
        "{}",
        checked["rosbags"]["error"]
    );
    assert_eq!(u(&checked["rosbags"]["count"]), total);
    assert_eq!(u(&checked["mcap_ros2"]["count"]), total);
    let t_start = number_after(s(&start["message"]), "t = ");
    let p = Parameters::default();
    let h = p.integration.step;
    let core = core_y1(&p, t_start + 10.0);
    // The recording takes the published batches: the first is the one completed after the
    // start (it may have begun before).
    let batches = list(&checked["batches"]);
    let first = f(&batches[0][0]);
    assert!(
        (first - t_start).abs() <= 0.01 + 1e-9,
        "the first batch starts at {first}, the recording at {t_start}"
    );
    batches_are_the_core_stream(batches, first, &core, h, "bag1");
    // The state at the start, then the 100 Hz grid.
    let states = list(&checked["states"]);
    states_are_the_core_stream(&states[..1], t_start, &core, h, "bag1 first state");
    let next = ((t_start + 1e-9) / 0.01).floor() * 0.01 + 0.01;
    states_are_the_core_stream(&states[1..], next, &core, h, "bag1 state");
}

/// Runs `blade_node NODE_ARGS` beside the Cyclone peer receiving for `seconds`, in DDS domain
/// `domain`, all in one `wrapper` command (`bash -c`, or `unshare --mount bash -c`), with the
/// shell text `before` the node and `after` it has stopped; files go to `dir`. Asserts that
/// all succeeded; returns the peer's JSON and the node's stderr.
fn recording_with_receiver(
    wrapper: &[&str],
    (before, after): (&str, &str),
    node_args: &str,
    seconds: f64,
    domain: u16,
    dir: &std::path::Path,
) -> (Json, String) {
    let (json, log) = (dir.join("peer.json"), dir.join("node.log"));
    let script = format!(
        "{before} {node} {node_args} 2>{log} & NODE=$!; \
         python3 {root}/tests/wire/peer.py receive {seconds} >{json}; PEER=$?; \
         kill -INT $NODE; wait $NODE; NODE_RC=$?; {after} \
         [ $PEER -eq 0 ] || {{ echo peer failed >&2; exit 1; }}; exit $NODE_RC",
        node = env!("CARGO_BIN_EXE_blade_node"),
        log = log.display(),
        root = ROOT,
        json = json.display(),
    );
    let status = Command::new(wrapper[0])
        .args(&wrapper[1..])
        .arg(&script)
        .env("ROS_DOMAIN_ID", domain.to_string())
        .status()
        .expect("the wrapper runs");
    let node_log = std::fs::read_to_string(&log).unwrap_or_default();
    assert!(
        status.success(),
        "node or peer failed: {status}\n{node_log}"
    );
    let out = serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    (out, node_log)
}

/// A full disk ends the recording with a report naming the bag and the error; the simulation
/// goes on publishing, and what was written before is readable. The bag goes to a 1 MiB tmpfs
/// mounted in a private mount namespace (root in the test's namespaces; no disk is filled).
#[test]
fn a_full_disk_ends_the_recording_and_the_simulation_goes_on() {
    let _dds = exclusive();
    if !inside_netns("a_full_disk_ends_the_recording_and_the_simulation_goes_on") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let small = dir.path().join("small");
    std::fs::create_dir(&small).unwrap();
    // 0.73 MB of bag per simulated second: the 1 MiB fills in about 1.4 s of simulated time,
    // a third of a second at real_time_factor 4; the peer listens for 4 s of wall time.
    let mount = format!(
        "mount -t tmpfs -o size=1m tmpfs {small} || {{ echo 'cannot mount a tmpfs (needs root in the namespace)' >&2; exit 3; }};",
        small = small.display()
    );
    let copy = format!(
        "cp -r {small}/bag {out}/bag_copy;",
        small = small.display(),
        out = dir.path().display()
    );
    let (out, node_log) = recording_with_receiver(
        &["unshare", "--mount", "bash", "-c"],
        (&mount, &copy),
        &format!(
            "--record {}/bag --ros-args -p real_time_factor:=4.0",
            small.display()
        ),
        4.0,
        25,
        dir.path(),
    );
    // Reported, naming the bag and the cause.
    let report = node_log
        .lines()
        .find(|l| l.contains("recording to") && l.contains("stopped"))
        .unwrap_or_else(|| panic!("no report of the failed recording:\n{node_log}"));
    assert!(
        report.contains("/bag") && report.contains("No space left on device"),
        "{report}"
    );
    assert!(report.contains("the simulation goes on"), "{report}");
    // The simulation went on: states long after the disk was full, on the grid.
    let states = list(&out["state"]);
    let last = f(&list(&states[states.len() - 1])[0]);
    assert!(last > 8.0, "the last state at t = {last} s\n{node_log}");
    // What was flushed before is readable by our reader.
    let bag = dir.path().join("bag_copy");
    let reader = blade_dynamics::bag::BagReader::open(&bag).unwrap();
    let mut batches = 0;
    reader
        .read(|m| {
            if m.type_name == "blade_dynamics/msg/BladeStateBatch" {
                batches += 1;
            }
        })
        .unwrap();
    assert!(batches > 10, "{batches} batches readable");
}

/// `record.max_size` ends a recording cleanly: the bag is finished (summary and
/// `metadata.yaml`) with the messages that fitted, the node says why, and the simulation goes
/// on. `--record-dir` holds the bag.
#[test]
fn a_recording_ends_cleanly_at_its_size_limit() {
    let _dds = exclusive();
    if !inside_netns("a_recording_ends_cleanly_at_its_size_limit") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let limit = 300_000u64;
    let (out, node_log) = recording_with_receiver(
        &["bash", "-c"],
        ("", ""),
        &format!(
            "--record-dir {} --record bag --ros-args -p real_time_factor:=4.0 -p record.max_size:={limit}",
            dir.path().display()
        ),
        3.0,
        26,
        dir.path(),
    );
    let report = node_log
        .lines()
        .find(|l| l.contains("recording to") && l.contains("ended"))
        .unwrap_or_else(|| panic!("no report of the size limit:\n{node_log}"));
    assert!(
        report.contains(&format!("size limit of {limit} bytes (record.max_size)"))
            && report.contains("the bag is complete")
            && report.contains("the simulation goes on"),
        "{report}"
    );
    let states = list(&out["state"]);
    let last = f(&list(&states[states.len() - 1])[0]);
    assert!(last > 6.0, "the last state at t = {last} s\n{node_log}");
    // The bag is whole: its metadata counts what the reader reads, and the messages' records
    // fill the limit without passing it.
    let bag = dir.path().join("bag");
    let meta = std::fs::read_to_string(bag.join("metadata.yaml")).unwrap();
    let reader = blade_dynamics::bag::BagReader::open(&bag).unwrap();
    let (mut count, mut bytes) = (0u64, 0u64);
    let read = reader
        .read(|m| {
            count += 1;
            bytes += 31 + m.data.len() as u64;
        })
        .unwrap();
    assert!(
        read.truncated.is_empty(),
        "the bag was not finished: {read:?}"
    );
    assert!(
        meta.contains(&format!("message_count: {count}")),
        "{count} messages read; metadata:\n{meta}"
    );
    assert!(
        bytes <= limit && bytes > limit - 20_000,
        "{bytes} bytes of message records"
    );
}
