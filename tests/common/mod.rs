//! Shared by the test binaries that run the binaries or open DDS participants (the list of
//! binaries and their DDS domains is below): the private network namespace and
//! one-at-a-time running.

#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The repository.
pub const ROOT: &str = env!("CARGO_MANIFEST_DIR");

static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The DDS tests of one binary run one at a time, each in its own domain as well, so that no
/// test can see another's node and the pacing of one is not disturbed by the others. (Under
/// `cargo test`, by this lock; under `cargo nextest run`, where each test is a process of its
/// own, by `.config/nextest.toml`'s test group of one thread a binary. Binaries run side by
/// side there, so each has domains of its own: node_wire 11-16, node_control 21-28, fleet 31,
/// rclpy 41-53, examples 60-63, hostile 70-75, rtps 80-86, security 90-93; rustdds's own
/// tests 140-192 and 200-229, as `run_tests.sh` sets them.)
pub fn exclusive() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|p| p.into_inner())
}

/// True when this process may open DDS participants: under `launch_scripts/run_tests.sh` the
/// whole suite already runs in a private loopback-only network namespace. Otherwise re-runs
/// `test` inside `launch_scripts/netns.sh`, asserts that it passed there, and returns false.
pub fn inside_netns(test: &str) -> bool {
    if std::env::var("BLADE_NETNS_INSIDE").as_deref() == Ok("1") {
        return true;
    }
    let exe = std::env::current_exe().expect("test binary");
    let status = Command::new(Path::new(ROOT).join("launch_scripts/netns.sh"))
        .arg(exe)
        .args(["--exact", test, "--nocapture"])
        .status()
        .expect("launch_scripts/netns.sh runs");
    assert!(
        status.success(),
        "{test} failed inside the network namespace"
    );
    false
}

/// Runs the `blade_sim` binary with `args`.
pub fn blade_sim(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_blade_sim"))
        .args(args)
        .output()
        .expect("blade_sim runs")
}

/// Output bytes as text.
pub fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

/// The stdout of a command that must have succeeded (else its whole output in the failure).
pub fn ok(out: std::process::Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}\nstdout:\n{}\nstderr:\n{}",
        out.status.code(),
        text(&out.stdout),
        text(&out.stderr)
    );
    text(&out.stdout)
}

/// Starts `blade_node --ros-args NODE_ARGS` (or `blade_node NODE_ARGS` when they hold
/// `--ros-args`: node options first) in DDS domain `domain`, runs the shell command
/// `peer` beside it with `env`, stops the node with SIGINT, and returns the peer's stdout and the
/// node's stderr. Asserts that the peer and the node both exited 0. Every DDS test uses its own
/// domain.
///
/// A peer that dies of SIGSEGV (seen once of the Cyclone DDS Python peer, in a run of the whole
/// suite: the crash in cyclonedds-python's C layer that its users report too) is the peer's
/// fault, not the node's: the run is started again once, saying so; a second crash fails.
pub fn node_and_command(
    node_args: &[&str],
    peer: &str,
    domain: u16,
    env: &[(&str, &str)],
) -> (String, String) {
    const PEER_SEGFAULT: i32 = 128 + 11;
    for attempt in 1.. {
        let dir = tempfile::tempdir().unwrap();
        let (out, log) = (dir.path().join("peer.out"), dir.path().join("node.log"));
        let script = format!(
            "{node} {args} 2>{log} & NODE=$!; \
             {peer} >{out}; PEER=$?; \
             kill -INT $NODE; wait $NODE; NODE_RC=$?; \
             [ $PEER -eq 0 ] || {{ echo peer failed: $PEER >&2; \
             [ $PEER -eq {PEER_SEGFAULT} ] && [ $NODE_RC -eq 0 ] && exit {PEER_SEGFAULT}; exit 1; }}; \
             exit $NODE_RC",
            node = env!("CARGO_BIN_EXE_blade_node"),
            // Node options (`--record PATH`) go before `--ros-args`: given with it, the
            // arguments are as they are; else they are ROS arguments.
            args = if node_args.contains(&"--ros-args") {
                node_args.join(" ")
            } else {
                format!("--ros-args {}", node_args.join(" "))
            },
            log = log.display(),
            out = out.display(),
        );
        let status = Command::new("bash")
            .args(["-c", &script])
            .env("ROS_DOMAIN_ID", domain.to_string())
            .envs(env.iter().copied())
            .status()
            .expect("bash");
        let node_log = std::fs::read_to_string(&log).unwrap_or_default();
        let stdout = std::fs::read_to_string(&out).unwrap_or_default();
        if status.code() == Some(PEER_SEGFAULT) && attempt == 1 {
            eprintln!(
                "the peer ({peer}) died of SIGSEGV and the node exited cleanly: running both \
                 again, once\nnode log:\n{node_log}"
            );
            continue;
        }
        assert!(
            status.success(),
            "node or peer ({peer}) failed: {status}\npeer stdout:\n{stdout}\nnode log:\n{node_log}"
        );
        return (stdout, node_log);
    }
    unreachable!("the loop returns or panics")
}

/// [`node_and_command`] with the Python peer `peer` (a path under the repository) run as
/// `python3 PEER MODE SECONDS`, whose stdout is one JSON object.
pub fn node_and_python(
    node_args: &[&str],
    peer: &str,
    mode: &str,
    seconds: f64,
    domain: u16,
    env: &[(&str, &str)],
) -> (serde_json::Value, String) {
    let command = format!("python3 {ROOT}/{peer} {mode} {seconds}");
    let (text, node_log) = node_and_command(node_args, &command, domain, env);
    let out = serde_json::from_str(&text)
        .unwrap_or_else(|e| panic!("peer JSON: {e}\n{text}\nnode log:\n{node_log}"));
    (out, node_log)
}

/// Asserts that the `python3` on PATH imports `modules` (the real-ROS tier's peers), with the
/// way to get them if not.
pub fn require_python(modules: &str) {
    let probe = Command::new("python3")
        .args(["-c", &format!("import {modules}")])
        .output()
        .expect("python3 runs");
    assert!(
        probe.status.success(),
        "the python3 on PATH cannot import {modules}: run the tests with \
         launch_scripts/run_tests.sh (it runs launch_scripts/setup_ros.sh and sources \
         launch_scripts/ros_env.sh), or do both by hand\n{}",
        String::from_utf8_lossy(&probe.stderr)
    );
}

/// The core's samples for the same configuration, every step up to `t_end`.
pub fn core_samples(
    p: &blade_dynamics::config::Parameters,
    t_end: f64,
) -> Vec<blade_dynamics::integrator::Sample> {
    let mut sim =
        blade_dynamics::integrator::Simulation::new(p.model(), p.drive(), p.integration())
            .with_baseline(p.simulation.baseline);
    let mut out = vec![sim.sample()];
    while sim.time() < t_end + 1e-9 {
        out.push(sim.step());
    }
    out
}

/// Equal, or both NaN.
pub fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// A `state` message as the peers write it (`[stamp, y1, v1, y2, v2, N, f1, contact, w, alpha,
/// Q1, undamped y1, y1 - y2]`) carries exactly the core's sample `c`.
pub fn assert_state_row_is_the_core(
    row: &serde_json::Value,
    c: &blade_dynamics::integrator::Sample,
) {
    let expect = [
        c.time,
        c.y1,
        c.v1,
        c.y2,
        c.v2,
        c.normal_load,
        c.friction_force,
        c.contact as u8 as f64,
        c.disc_speed,
        c.disc_acceleration,
        c.excitation_force,
        c.undamped_y1,
        c.relative_displacement(),
    ];
    for (i, e) in expect.iter().enumerate().skip(1) {
        let got = row[i].as_f64().unwrap_or(f64::NAN);
        assert!(
            same(got, *e),
            "state at t = {}: field {i} is {got} on the wire, {e} in the core",
            c.time
        );
    }
}
