//! Memory of the node under subscriber churn (issue 10.3): `blade_node` as fast as it can go
//! (real_time_factor 0) while a `state` subscriber comes and goes, a new DDS participant
//! (a new Cyclone DDS process, `benches/churn_soak.py`) each visit: JOIN s subscribed, LEAVE s
//! away, for the whole run. The node's VmRSS and VmHWM (/proc/PID/status) are sampled every
//! SAMPLE s; the table and the verdict "RSS flat within 10 %" (each of the last three samples
//! within 10 % of the level after the warm-up, the mean of the samples of the minute after it)
//! are printed at the end.
//!
//! ```text
//! cargo bench --features bench --bench churn_soak                          # 30 minutes
//! BLADE_SOAK_MINUTES=5 cargo bench --features bench --bench churn_soak     # a shorter run
//! ```
//!
//! | variable | default | |
//! | --- | --- | --- |
//! | `BLADE_SOAK_MINUTES` | 30 | length of the run |
//! | `BLADE_SOAK_WARMUP_MINUTES` | 5 | warm-up before the reference level (at most a third of the run) |
//! | `BLADE_SOAK_SAMPLE_S` | 30 | RSS sampling period |
//! | `BLADE_SOAK_JOIN_S` / `BLADE_SOAK_LEAVE_S` | 10 / 10 | a visit, the pause between visits |
//! | `BLADE_SOAK_BEST_EFFORT` | unset | `1`: the subscriber is best-effort instead of reliable |
//!
//! Runs itself inside a private loopback network namespace (launch_scripts/netns.sh), like the
//! DDS tests, and finds the Cyclone DDS Python peer through launch_scripts/ros_env.sh (after
//! launch_scripts/setup_ros.sh). Bounded: the run ends after BLADE_SOAK_MINUTES and every
//! process it started is stopped (SIGINT, then SIGKILL after 10 s), also when it fails. A
//! benchmark: it reports whether the flatness criterion holds and asserts nothing.

mod common;
use common::memory_kb;
use std::io::Read;
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const DOMAIN: u16 = 93;
/// Allowed deviation of the final RSS from the level after warm-up.
const TOLERANCE: f64 = 0.10;

fn env_f64(name: &str, default: f64) -> f64 {
    match std::env::var(name) {
        Ok(v) => v.trim().parse().unwrap_or_else(|_| {
            eprintln!("churn_soak: {name}={v:?} is not a number");
            std::process::exit(2)
        }),
        Err(_) => default,
    }
}

/// Children of this run, stopped when it ends however it ends.
struct Procs {
    node: Option<Child>,
    peer: Option<Child>,
}

impl Procs {
    fn stop(child: &mut Child) {
        if let Ok(None) = child.try_wait() {
            let _ = Command::new("kill")
                .args(["-INT", &child.id().to_string()])
                .status();
            let deadline = Instant::now() + Duration::from_secs(10);
            while Instant::now() < deadline {
                if let Ok(Some(_)) = child.try_wait() {
                    return;
                }
                std::thread::sleep(Duration::from_millis(50));
            }
            let _ = child.kill();
        }
        let _ = child.wait();
    }
}

impl Drop for Procs {
    fn drop(&mut self) {
        if let Some(mut p) = self.peer.take() {
            Procs::stop(&mut p);
        }
        if let Some(mut n) = self.node.take() {
            Procs::stop(&mut n);
        }
    }
}

fn start_peer(join_s: f64, best_effort: bool) -> Child {
    let script = format!(
        ". {ROOT}/launch_scripts/ros_env.sh && exec python3 {ROOT}/benches/churn_soak.py {join_s}{}",
        if best_effort { " best_effort" } else { "" }
    );
    Command::new("bash")
        .args(["-c", &script])
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .stdout(Stdio::piped())
        .stderr(Stdio::inherit())
        .spawn()
        .expect("bash runs")
}

/// The peer's count of received samples, once it has exited.
fn peer_received(mut peer: Child) -> Option<u64> {
    let mut text = String::new();
    peer.stdout.take()?.read_to_string(&mut text).ok()?;
    let status = peer.wait().ok()?;
    let json: serde_json::Value = serde_json::from_str(text.trim()).ok()?;
    if !status.success() {
        return None;
    }
    json["received"].as_u64()
}

struct Sample {
    t: Duration,
    visits: usize,
    rss_kb: u64,
    hwm_kb: u64,
}

fn mb(kb: u64) -> f64 {
    kb as f64 / 1024.0
}

fn main() {
    if !common::run_in_netns("churn_soak") {
        return;
    }
    let minutes = env_f64("BLADE_SOAK_MINUTES", 30.0);
    let sample_s = env_f64("BLADE_SOAK_SAMPLE_S", 30.0).max(1.0);
    let warm_up_min = env_f64("BLADE_SOAK_WARMUP_MINUTES", 5.0).min(minutes / 3.0);
    let join_s = env_f64("BLADE_SOAK_JOIN_S", 10.0);
    let leave_s = env_f64("BLADE_SOAK_LEAVE_S", 10.0);
    let best_effort = std::env::var("BLADE_SOAK_BEST_EFFORT").as_deref() == Ok("1");
    let run = Duration::from_secs_f64(minutes * 60.0);
    let period = Duration::from_secs_f64(sample_s);
    eprintln!(
        "churn_soak: {minutes} min at real_time_factor 0, a {} `state` subscriber {join_s} s in, \
         {leave_s} s out; RSS every {sample_s} s, warm-up {warm_up_min:.1} min",
        if best_effort {
            "best-effort"
        } else {
            "reliable"
        }
    );

    let node = Command::new(env!("CARGO_BIN_EXE_blade_node"))
        .args(["--ros-args", "-p", "real_time_factor:=0.0"])
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .stdout(Stdio::null())
        .stderr(Stdio::null())
        .spawn()
        .expect("blade_node starts");
    let pid = node.id();
    let mut procs = Procs {
        node: Some(node),
        peer: None,
    };

    let start = Instant::now();
    let mut samples: Vec<Sample> = Vec::new();
    let mut next_sample = start + period;
    let mut visits = 0usize;
    let mut received: Vec<u64> = Vec::new();
    let mut failed_visits = 0usize;
    // The first visit starts after one leave period, as the others do.
    let mut next_join = start + Duration::from_secs_f64(leave_s);
    let mut node_ended = None;
    loop {
        let now = Instant::now();
        if let Some(node) = procs.node.as_mut()
            && let Ok(Some(status)) = node.try_wait()
        {
            node_ended = Some(status);
            break;
        }
        if now >= next_sample {
            let (rss_kb, hwm_kb) = memory_kb(pid).unwrap_or((0, 0));
            let s = Sample {
                t: now - start,
                visits,
                rss_kb,
                hwm_kb,
            };
            eprintln!(
                "{:>6.1} min  visits {:>4}  RSS {:>7.1} MB  VmHWM {:>7.1} MB",
                s.t.as_secs_f64() / 60.0,
                s.visits,
                mb(rss_kb),
                mb(hwm_kb)
            );
            samples.push(s);
            next_sample += period;
        }
        if now - start >= run {
            break;
        }
        let peer_done = match procs.peer.as_mut() {
            Some(p) => matches!(p.try_wait(), Ok(Some(_))),
            None => false,
        };
        if peer_done {
            match peer_received(procs.peer.take().expect("a peer")) {
                Some(n) => received.push(n),
                None => failed_visits += 1,
            }
            next_join = Instant::now() + Duration::from_secs_f64(leave_s);
        }
        if procs.peer.is_none()
            && now >= next_join
            && now - start + Duration::from_secs_f64(join_s) < run
        {
            procs.peer = Some(start_peer(join_s, best_effort));
            visits += 1;
            next_join = Instant::now() + Duration::from_secs(3600 * 24);
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    drop(procs);
    if let Some(status) = node_ended {
        eprintln!(
            "churn_soak: blade_node ended ({status}) after {:.0} s",
            start.elapsed().as_secs_f64()
        );
        std::process::exit(1);
    }

    println!(
        "\n**Node memory under subscriber churn** (real_time_factor 0; a {} `state` subscriber, \
         a new participant each visit, {join_s:.0} s in, {leave_s:.0} s out; {minutes} min)\n",
        if best_effort {
            "best-effort"
        } else {
            "reliable"
        }
    );
    let warm_up = Duration::from_secs_f64(warm_up_min * 60.0);
    // A sample is taken a little after its instant: count the one due at the end of the warm-up.
    let in_warm_up = |s: &Sample| s.t <= warm_up + period / 2;
    // The level after warm-up: the samples of the minute after it (at least the first one).
    let after: Vec<&Sample> = samples.iter().filter(|s| !in_warm_up(s)).collect();
    let reference_end = warm_up + Duration::from_secs(60) + period / 2;
    let reference = match after.iter().take_while(|s| s.t <= reference_end).count() {
        0 => &after[..after.len().min(1)],
        n => &after[..n],
    };
    let level =
        reference.iter().map(|s| s.rss_kb as f64).sum::<f64>() / reference.len().max(1) as f64;
    println!("| time [min] | visits | VmRSS [MB] | VmHWM [MB] | vs level after warm-up |");
    println!("|---:|---:|---:|---:|---:|");
    for s in &samples {
        let vs = if !in_warm_up(s) && level > 0.0 {
            format!("{:+.1} %", (s.rss_kb as f64 / level - 1.0) * 100.0)
        } else {
            "warm-up".to_string()
        };
        println!(
            "| {:.1} | {} | {:.1} | {:.1} | {vs} |",
            s.t.as_secs_f64() / 60.0,
            s.visits,
            mb(s.rss_kb),
            mb(s.hwm_kb)
        );
    }
    received.sort_unstable();
    if let (Some(lo), Some(hi)) = (received.first(), received.last()) {
        println!(
            "\nvisits: {} completed ({} failed); `state` samples taken per visit: min {lo}, median {}, max {hi}",
            received.len(),
            failed_visits,
            received[received.len() / 2]
        );
    } else {
        println!("\nvisits: none completed ({failed_visits} failed)");
    }
    let last: Vec<&Sample> = after.iter().rev().take(3).copied().collect();
    if level <= 0.0 || last.is_empty() {
        println!(
            "RSS flat within 10 %: no verdict (run too short for a warm-up and samples after it)"
        );
        return;
    }
    let worst = last
        .iter()
        .map(|s| s.rss_kb as f64 / level - 1.0)
        .fold(0.0f64, |w, d| if d.abs() > w.abs() { d } else { w });
    let flat = worst.abs() <= TOLERANCE;
    println!(
        "RSS flat within 10 %: {} (level in the minute after the {warm_up_min:.1} min warm-up \
         {:.1} MB; last {} samples at most {:+.1} % from it)",
        if flat { "yes" } else { "NO" },
        level / 1024.0,
        last.len(),
        worst * 100.0
    );
}
