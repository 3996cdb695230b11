//! The rclpy examples (`examples/listener.py`, `commander.py`, `live_plot.py`,
//! `disc_watch.py`) against the node, run as their headers run them: node and example in one
//! private network namespace, the example's own command line, its printed lines and its
//! `--json` summary checked.
//!
//! ```text
//! launch_scripts/netns.sh bash -c '. launch_scripts/ros_env.sh; cargo test --release --test examples'
//! ```
//!
//! The examples need rclpy (ROS 2 Kilted on Fast DDS), our messages and matplotlib for the
//! `python3` on PATH, which `launch_scripts/ros_env.sh` provides (`run_tests.sh` sources it);
//! without them these tests fail and say so. Each test has its own DDS domain (60-63).

use serde_json::Value as Json;

mod common;
use common::{ROOT, exclusive, inside_netns};

/// Starts `blade_node --ros-args NODE_ARGS` in DDS domain `domain`, runs
/// `python3 examples/EXAMPLE ARGS` (at most 120 s) alongside it, stops the node with SIGINT and
/// returns the example's stdout and the node's log. Asserts that both exited 0.
fn node_and_example(
    node_args: &[&str],
    example: &str,
    args: &[&str],
    domain: u16,
) -> (String, String) {
    common::require_python("rclpy, rmw_fastrtps_cpp, matplotlib, blade_dynamics.msg");
    let command = format!(
        "timeout 120 python3 {ROOT}/examples/{example} {}",
        args.join(" ")
    );
    common::node_and_command(
        node_args,
        &command,
        domain,
        &[("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")],
    )
}

/// The `--json` summary: the last line of the output.
fn summary(stdout: &str) -> Json {
    let last = stdout.lines().last().unwrap_or("");
    serde_json::from_str(last).unwrap_or_else(|e| panic!("JSON summary: {e}\n{stdout}"))
}

fn f(v: &Json) -> f64 {
    v.as_f64().unwrap_or(f64::NAN)
}

/// At 1 kHz the listener sizes its queue from the node's `publish_rate` (depth 100), prints one
/// line per message with N and f1, every stamp on the 1 ms grid and later than the one before,
/// and its summary agrees with the lines.
#[test]
fn listener_prints_every_state_in_order_with_a_queue_sized_for_the_rate() {
    if !inside_netns("listener_prints_every_state_in_order_with_a_queue_sized_for_the_rate") {
        return;
    }
    let _dds = exclusive();
    let count = 300;
    let (out, log) = node_and_example(
        &["-p", "publish_rate:=1000.0"],
        "listener.py",
        &["--count", &count.to_string(), "--json"],
        60,
    );
    let s = summary(&out);
    assert_eq!(s["count"], count, "summary: {s}\n{log}");
    assert_eq!(f(&s["rate_hz"]), 1000.0, "rate asked from the node: {s}");
    assert_eq!(s["depth"], 100, "depth for 1 kHz: {s}");
    let lines: Vec<&str> = out.lines().filter(|l| l.starts_with("t = ")).collect();
    assert_eq!(lines.len(), count, "one line per message:\n{out}");
    let field = |line: &str, name: &str| -> f64 {
        let rest = &line[line
            .find(name)
            .unwrap_or_else(|| panic!("{name} in {line}"))
            + name.len()..];
        rest.split_whitespace().next().unwrap().parse().unwrap()
    };
    let stamps: Vec<f64> = lines.iter().map(|l| field(l, "t = ")).collect();
    for l in &lines {
        let (n, f1) = (field(l, " N = "), field(l, " f1 = "));
        // Coulomb's bound of the Jenkins element (mu = 0.2), to the printed digits.
        assert!(f1.abs() <= 0.2 * n.max(0.0) + 2e-3, "f1 beyond mu N: {l}");
    }
    for w in stamps.windows(2) {
        let periods = (w[1] - w[0]) / 1e-3;
        assert!(
            periods > 0.5 && (periods - periods.round()).abs() < 0.1,
            "stamps {} then {}: not later on the 1 ms grid",
            w[0],
            w[1]
        );
    }
    let (first, last) = (f(&s["first_stamp"]), f(&s["last_stamp"]));
    assert!((first - stamps[0]).abs() < 1e-4 && (last - stamps[count - 1]).abs() < 1e-4);
    // Reliable, 100 ms of queue: the few lost, if any, are not the rule.
    let on_grid = ((last - first) / 1e-3).round() as usize + 1;
    assert!(
        count * 100 >= on_grid * 99,
        "{count} received of {on_grid} published between {first} and {last} s"
    );
}

/// Through the resonance with the default range (the node's omega_n / EO +-15 %): every step
/// reaches its target, a peak per step, and the step at omega_n / EO has by far the largest.
#[test]
fn commander_reaches_each_target_and_finds_the_resonance_at_omega_n_over_eo() {
    if !inside_netns("commander_reaches_each_target_and_finds_the_resonance_at_omega_n_over_eo") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = node_and_example(
        &["-p", "disc.profile:=constant"],
        "commander.py",
        &["--steps", "3", "--dwell", "1.0", "--ramp", "0.3", "--json"],
        61,
    );
    assert!(
        !out.contains("did not answer"),
        "k1, m1, EO not asked from the node:\n{out}"
    );
    let s = summary(&out);
    assert_eq!(s["ok"], true, "{s}\n{log}");
    // Paper Table 1: k1 = 4e5 N/m, m1 = 0.5 kg, EO = 1.
    let resonance = (4e5f64 / 0.5).sqrt();
    assert!((f(&s["resonance_speed"]) - resonance).abs() < 1e-9, "{s}");
    let steps = s["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 3, "{s}");
    for (i, (step, factor)) in steps.iter().zip([0.85, 1.0, 1.15]).enumerate() {
        let target = f(&step["target"]);
        assert!(
            (target - factor * resonance).abs() < 1e-6,
            "target {i}: {step}"
        );
        assert!(
            (f(&step["reached"]) - target).abs() < 0.01,
            "step {i} reached {} for {target} rad/s",
            step["reached"]
        );
        let peak = f(&step["peak_y1"]);
        assert!(peak.is_finite() && peak > 0.0, "peak of step {i}: {step}");
        // The dwell, in 10 kHz state_batch samples.
        let samples = step["samples"].as_u64().unwrap();
        assert!(samples >= 9_900, "step {i}: {samples} samples in 1 s");
        assert!(
            f(&step["dwell_end"]) - f(&step["dwell_start"]) >= 0.99,
            "dwell of step {i}: {step}"
        );
    }
    let printed = out
        .lines()
        .filter(|l| l.starts_with("step ") && l.contains("peak |y1| ="))
        .count();
    assert_eq!(printed, 3, "one line per step:\n{out}");
    // Over a whole dwell the step after the resonance still carries its vibration; by the
    // second half of the dwell that has died down.
    let peak = |i: usize, key: &str| f(&steps[i][key]);
    let late = |i: usize| peak(i, "peak_y1_second_half");
    assert!(
        late(1) > 3.0 * late(0) && late(1) > 3.0 * late(2),
        "no resonance at {resonance} rad/s: peaks over the second half of each dwell {} {} {} m",
        late(0),
        late(1),
        late(2)
    );
    assert!(
        peak(1, "peak_y1") > peak(0, "peak_y1") && peak(1, "peak_y1") > peak(2, "peak_y1"),
        "{s}"
    );
    assert!((f(&s["peak_at"]) - resonance).abs() < 0.01, "{s}");
}

/// Headless, the live plot writes a 1000 x 600 PNG of what it received: a complete run of
/// 10 kHz `state_batch` samples.
#[test]
fn live_plot_writes_a_png_of_the_samples_it_received() {
    if !inside_netns("live_plot_writes_a_png_of_the_samples_it_received") {
        return;
    }
    let _dds = exclusive();
    let dir = tempfile::tempdir().unwrap();
    let png = dir.path().join("plot/live.png");
    let (out, log) = node_and_example(
        &[],
        "live_plot.py",
        &["--seconds", "3", "--save", png.to_str().unwrap(), "--json"],
        62,
    );
    let s = summary(&out);
    let bytes =
        std::fs::read(&png).unwrap_or_else(|e| panic!("{}: {e}\n{out}\n{log}", png.display()));
    assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "not a PNG");
    assert_eq!(&bytes[12..16], b"IHDR");
    let dim = |at: usize| u32::from_be_bytes(bytes[at..at + 4].try_into().unwrap());
    assert_eq!((dim(16), dim(20)), (1000, 600), "figure size at 100 dpi");
    // Two panels of lines and labels, far more than a blank canvas compresses to.
    assert!(bytes.len() > 20_000, "PNG of {} bytes", bytes.len());
    let samples = s["samples"].as_u64().unwrap();
    let span = f(&s["last_stamp"]) - f(&s["first_stamp"]);
    assert!(span > 1.0, "simulated time covered: {span} s\n{out}");
    // Every sample at 10 kHz from the first to the last: no batch lost.
    let expected = span / 1e-4 + 1.0;
    assert!(
        (samples as f64 - expected).abs() < 0.5,
        "{samples} samples over {span} s, {expected} on the grid"
    );
    assert!(out.contains(&format!("saved {}", png.display())), "{out}");
}

/// The disc watcher on a node of 8 mistuned blades: every batch there (none lost between the
/// first and the last), each of 8 blades and of the size our own CDR encoding gives a batch of
/// 100 samples, and the worst blade it reports the core's own disc's over the same samples.
#[test]
fn disc_watch_sees_every_batch_of_the_disc_and_its_worst_blade() {
    use blade_dynamics::config::{ParameterSet, Parameters, Value};
    use blade_dynamics::session::{Batch, Session};
    if !inside_netns("disc_watch_sees_every_batch_of_the_disc_and_its_worst_blade") {
        return;
    }
    let _dds = exclusive();
    let physics = [
        ("disc.blades", "8"),
        ("disc.coupling_stiffness", "2e4"),
        ("mistuning.scatter", "0.02"),
    ];
    let args: Vec<String> = physics
        .iter()
        .flat_map(|(n, v)| ["-p".to_string(), format!("{n}:={v}")])
        .collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    let (out, log) = node_and_example(&args, "disc_watch.py", &["--duration", "4", "--json"], 63);
    let s = summary(&out);
    assert_eq!(s["lost"].as_u64(), Some(0), "{s}\n{out}\n{log}");
    assert_eq!(s["blades"].as_u64(), Some(8), "{s}");
    let (first, last) = (f(&s["first_stamp"]), f(&s["last_stamp"]));
    let batches = s["batches"].as_u64().unwrap();
    assert!(batches > 100, "{batches} batches\n{out}");
    // Contiguous: as many batches of 10 ms as the stamps span.
    assert_eq!(((last - first) / 0.01).round() as u64 + 1, batches, "{s}");
    let mut p = Parameters::default();
    for (n, v) in physics {
        p = p.with_values([(n, &Value::parse_scalar(v))]).unwrap();
    }
    // The core's disc on the batch grid (every fifth step) over the batches received.
    let mut core = Session::disc(&p);
    let (mut worst, mut grid) = ((0.0f64, 0usize, 0.0f64), Vec::new());
    let end = ((last + 0.01) / 2e-5).round() as u64;
    while core.system().steps() < end {
        let s = core.advance().unwrap();
        let step = core.system().steps();
        if step.is_multiple_of(5) && s.time > first - 1e-9 {
            for (j, x) in s.sectors.iter().enumerate() {
                if x.y1.abs() > worst.0 {
                    worst = (x.y1.abs(), j, s.time);
                }
            }
            if grid.len() < 100 {
                grid.push(s);
            }
        }
    }
    assert_eq!(f(&s["worst_abs_y1_m"]), worst.0, "{s}");
    assert_eq!(s["worst_blade"].as_u64(), Some(worst.1 as u64), "{s}");
    // The size on the wire: our encoding of a batch of 100 samples of 8 blades, as rclpy
    // serialises what it received.
    let m = blade_dynamics::topics::bladed_disc_state_batch(&Batch {
        start_time: first,
        sample_period: 1e-4,
        samples: grid,
    });
    assert_eq!(
        s["bytes"].as_u64(),
        Some(blade_dynamics::msg::cdr(&m).len() as u64),
        "{s}"
    );
}
