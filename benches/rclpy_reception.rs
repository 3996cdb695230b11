//! What an rclpy user's script receives from the node: the share of `state` messages a
//! subscriber in Python (ROS 2 Kilted rclpy on rmw_fastrtps_cpp, `benches/rclpy_reception.py`)
//! loses at publish_rate 100 Hz, 1 kHz and 5 kHz with a keep-last queue of 10, 100 and 1000
//! (spinning rclpy's default SingleThreadedExecutor, and at 5 kHz also
//! rclpy.experimental.EventsExecutor); and the round trip of a command, rclpy publishing `excitation_amplitude_cmd` to the node's
//! `/rosout` line "accepted excitation_amplitude_cmd VALUE" arriving back in rclpy.
//!
//! ```text
//! cargo bench --bench rclpy_reception
//! ```
//!
//! prints two Markdown tables, ready for the README, in about 3 minutes. Runs itself inside a
//! private loopback network namespace (launch_scripts/netns.sh) and finds rclpy through
//! launch_scripts/ros_env.sh (after launch_scripts/setup_ros.sh). A benchmark: it asserts
//! nothing.
//!
//! "Published" is what the node put on the stamp grid between the first and the last stamp the
//! subscriber took, (last - first) / period + 1; "lost" is what of that never reached the
//! script's callback. The node's own drops and the achieved real-time factor come from its
//! `stats`, so that a node slowed by its subscriber is told apart from a subscriber that loses.

mod common;
use serde_json::Value as Json;
use std::process::{Child, Command, Stdio};
use std::time::Duration;

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const DOMAIN: u16 = 70;
/// Wall seconds of reception counted per run (after the peer's 1 s warm-up).
const WINDOW: f64 = 10.0;
const RATES: [f64; 3] = [100.0, 1000.0, 5000.0];
const DEPTHS: [u32; 3] = [10, 100, 1000];
const COMMANDS: u32 = 200;
const SPACING: f64 = 0.05;

/// `blade_node` with `args`, in the bench's domain, its log discarded.
fn start_node(args: &[String]) -> Child {
    Command::new(env!("CARGO_BIN_EXE_blade_node"))
        .arg("--ros-args")
        .args(args)
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("blade_node starts")
}

fn stop_node(mut node: Child) {
    let _ = Command::new("kill")
        .args(["-INT", &node.id().to_string()])
        .status();
    let _ = node.wait();
}

/// `python3 benches/rclpy_reception.py ARGS` with rclpy from ros_env.sh; its JSON.
fn peer(args: &[String]) -> Json {
    let script = format!(
        ". {ROOT}/launch_scripts/ros_env.sh && exec python3 {ROOT}/benches/rclpy_reception.py {}",
        args.join(" ")
    );
    let out = Command::new("bash")
        .args(["-c", &script])
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .env("RMW_IMPLEMENTATION", "rmw_fastrtps_cpp")
        .stderr(Stdio::inherit())
        .output()
        .expect("bash runs");
    let text = String::from_utf8_lossy(&out.stdout);
    match serde_json::from_str::<Json>(text.trim()) {
        Ok(j) if j.get("error").is_none() && out.status.success() => j,
        _ => {
            eprintln!(
                "rclpy_reception.py {} failed ({}): {}\n(rclpy comes from launch_scripts/setup_ros.sh)",
                args.join(" "),
                out.status,
                text.trim()
            );
            std::process::exit(1);
        }
    }
}

struct Reception {
    published: u64,
    received: u64,
    gaps: u64,
    longest_gap: u64,
    node_dropped: u64,
    node_rtf: f64,
    peer_cpu: f64,
}

/// The executor the script spins: rclpy's default, or rclpy.experimental.EventsExecutor.
#[derive(Clone, Copy, PartialEq)]
enum Executor {
    SingleThreaded,
    Events,
}

impl Executor {
    fn name(self) -> &'static str {
        match self {
            Executor::SingleThreaded => "SingleThreaded",
            Executor::Events => "Events",
        }
    }
}

fn reception(rate: f64, depth: u32, executor: Executor) -> Reception {
    let mut args = vec!["reception".into(), depth.to_string(), WINDOW.to_string()];
    if executor == Executor::Events {
        args.push("events".into());
    }
    let out = peer(&args);
    let stamps: Vec<i64> = out["stamps_ns"]
        .as_array()
        .unwrap()
        .iter()
        .filter_map(Json::as_i64)
        .collect();
    let period = 1e9 / rate;
    let (mut gaps, mut longest) = (0, 0);
    for w in stamps.windows(2) {
        // Periods skipped between two messages taken one after the other.
        let missed = (((w[1] - w[0]) as f64 / period).round() as i64 - 1).max(0) as u64;
        if missed > 0 {
            gaps += 1;
            longest = longest.max(missed);
        }
    }
    let published = match (stamps.first(), stamps.last()) {
        (Some(a), Some(b)) => ((b - a) as f64 / period).round() as u64 + 1,
        _ => 0,
    };
    let stat = |which: &str, key: &str| out[which][key].as_f64().unwrap_or(f64::NAN);
    let wall = out["wall_s"].as_f64().unwrap_or(f64::NAN);
    Reception {
        published,
        received: stamps.len() as u64,
        gaps,
        longest_gap: longest,
        node_dropped: (stat("stats_last", "dropped_samples")
            - stat("stats_first", "dropped_samples"))
        .max(0.0) as u64,
        // Simulated time the node covered over the window's wall time.
        node_rtf: published as f64 / rate / wall,
        peer_cpu: 100.0 * out["cpu_s"].as_f64().unwrap_or(f64::NAN) / wall,
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn main() {
    if !common::run_in_netns("rclpy_reception") {
        return;
    }

    let mut rows = Vec::new();
    for rate in RATES {
        let node = start_node(&["-p".into(), format!("publish_rate:={rate:.1}")]);
        // Where the default executor cannot keep up, the events executor too.
        let executors: &[Executor] = if rate >= 5000.0 {
            &[Executor::SingleThreaded, Executor::Events]
        } else {
            &[Executor::SingleThreaded]
        };
        for &executor in executors {
            for depth in DEPTHS {
                let r = reception(rate, depth, executor);
                eprintln!(
                    "{rate:>5.0} Hz depth {depth:>4} {:>14}: {} of {} received",
                    executor.name(),
                    r.received,
                    r.published
                );
                rows.push((rate, depth, executor, r));
            }
        }
        stop_node(node);
        std::thread::sleep(Duration::from_millis(500));
    }
    println!(
        "\n**Reception in rclpy** (`state`, reliable, keep-last; {WINDOW:.0} s per cell, rtf 1)\n"
    );
    println!(
        "| publish rate | depth | executor | published | received | lost | gaps (longest, periods) | node drops | node rtf | rclpy CPU |"
    );
    println!("|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|");
    for (rate, depth, executor, r) in &rows {
        let lost = r.published.saturating_sub(r.received);
        println!(
            "| {rate:.0} Hz | {depth} | {} | {} | {} | {:.2} % | {} ({}) | {} | {:.3} | {:.0} % |",
            executor.name(),
            r.published,
            r.received,
            100.0 * lost as f64 / r.published.max(1) as f64,
            r.gaps,
            r.longest_gap,
            r.node_dropped,
            r.node_rtf,
            r.peer_cpu,
        );
    }

    // Command round trip, node at 1 kHz in real time; the peer idle between commands, then
    // also taking every `state` (depth 100) as a monitoring script would.
    let node = start_node(&[
        "-p".into(),
        "publish_rate:=1000.0".into(),
        "-p".into(),
        "real_time_factor:=1.0".into(),
    ]);
    let mut latency_rows = Vec::new();
    for state_depth in [0u32, 100] {
        let out = peer(&[
            "latency".into(),
            COMMANDS.to_string(),
            SPACING.to_string(),
            state_depth.to_string(),
        ]);
        let mut ms: Vec<f64> = out["latencies_ms"]
            .as_array()
            .unwrap()
            .iter()
            .filter_map(Json::as_f64)
            .collect();
        ms.sort_by(f64::total_cmp);
        latency_rows.push((state_depth, ms, out["unanswered"].as_u64().unwrap_or(0)));
    }
    stop_node(node);
    println!(
        "\n**Command round trip** (rclpy publishes `excitation_amplitude_cmd`, {COMMANDS} values {:.0} ms apart, until the node's `/rosout` line \"accepted excitation_amplitude_cmd VALUE\" reaches rclpy; node at 1 kHz, rtf 1)\n",
        SPACING * 1e3
    );
    println!("| rclpy peer | answered | p50 | p99 | max |");
    println!("|---|---:|---:|---:|---:|");
    for (state_depth, ms, unanswered) in &latency_rows {
        let what = if *state_depth == 0 {
            "only the command and `/rosout`".to_string()
        } else {
            format!("also taking `state` at 1 kHz (depth {state_depth})")
        };
        if ms.is_empty() {
            println!("| {what} | 0 of {COMMANDS} | - | - | - |");
            continue;
        }
        println!(
            "| {what} | {} of {} | {:.2} ms | {:.2} ms | {:.2} ms |",
            ms.len(),
            ms.len() as u64 + unanswered,
            percentile(ms, 0.5),
            percentile(ms, 0.99),
            ms.last().unwrap(),
        );
    }
}
