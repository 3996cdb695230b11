//! Memory and log volume of the node under a stream of commands: `blade_node` at real time
//! while a Cyclone DDS peer (`tests/wire/hostile_peer.py`) writes, for the whole run, either
//! invalid commands (`command_flood`: NaN disc speeds as fast as it can, and twenty 1 MB phase
//! forms) or, with `BLADE_FLOOD_KIND=setpoints`, accepted ones (`setpoint_stream`: a disc
//! speed set-point every millisecond, each an event in the node's history and on `events`), or,
//! with `BLADE_FLOOD_KIND=rtps`, hostile RTPS datagrams from a plain UDP socket
//! (`tests/wire/rtps_attack.py soak`: 2000 a second of DATA_FRAGs of any declared size from any
//! prefix, NACK_FRAG, GAP and HEARTBEAT of random numbers from matched endpoints, and captured
//! datagrams with bytes flipped). The node's VmRSS and VmHWM are sampled every 5 s; at the end
//! the table, the
//! commands sent, the `/rosout` lines the peer received and the bytes of the node's stderr are
//! printed, with the verdict "RSS flat within 10 %" (every sample after the first 10 s within
//! 10 % of the sample at 10 s).
//!
//! ```text
//! cargo bench --bench flood_soak                             # 60 s of invalid commands
//! BLADE_FLOOD_SECONDS=600 cargo bench --bench flood_soak     # longer
//! BLADE_FLOOD_KIND=setpoints cargo bench --bench flood_soak  # 60 s of accepted set-points
//! BLADE_FLOOD_KIND=rtps cargo bench --bench flood_soak       # 60 s of hostile datagrams
//! ```
//!
//! Runs itself inside a private loopback network namespace (launch_scripts/netns.sh) and finds
//! the Cyclone DDS Python peer through launch_scripts/ros_env.sh. Bounded: the peer stops after
//! BLADE_FLOOD_SECONDS and the node is stopped after it. A benchmark: it asserts nothing.

mod common;
use common::memory_kb;
use std::process::Command;
use std::time::{Duration, Instant};

const ROOT: &str = env!("CARGO_MANIFEST_DIR");
const DOMAIN: u16 = 94;

fn main() {
    if !common::run_in_netns("flood_soak") {
        return;
    }
    let seconds: f64 = std::env::var("BLADE_FLOOD_SECONDS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(60.0);
    let (script, mode, what) = match std::env::var("BLADE_FLOOD_KIND").as_deref() {
        Ok("setpoints") => (
            "hostile_peer.py",
            "setpoint_stream",
            "accepted disc speed set-points at 1 kHz",
        ),
        Ok("rtps") => (
            "rtps_attack.py",
            "soak",
            "hostile RTPS datagrams at 2 kHz (DATA_FRAG of any size from any prefix, NACK_FRAG, \
             GAP and HEARTBEAT of random numbers, captured datagrams with bytes flipped)",
        ),
        _ => ("hostile_peer.py", "command_flood", "invalid commands"),
    };
    let dir = tempfile::tempdir().expect("a temporary directory");
    let (log, result) = (dir.path().join("node.log"), dir.path().join("peer.json"));
    let mut node = Command::new(env!("CARGO_BIN_EXE_blade_node"))
        .args(["--ros-args", "-p", "disc.profile:=constant"])
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .stderr(std::fs::File::create(&log).expect("the node's log"))
        .spawn()
        .expect("blade_node runs");
    let peer = Command::new("bash")
        .args([
            "-c",
            &format!(
                ". {ROOT}/launch_scripts/ros_env.sh && cd {ROOT}/tests/wire && \
                 exec python3 {script} {mode} {seconds}"
            ),
        ])
        .env("ROS_DOMAIN_ID", DOMAIN.to_string())
        .stdout(std::fs::File::create(&result).expect("the peer's result"))
        .spawn()
        .expect("the flood peer runs");
    let start = Instant::now();
    let mut samples = Vec::new();
    let bound = Duration::from_secs_f64(seconds + 30.0);
    let mut next = Duration::ZERO;
    let mut peer = Some(peer);
    while start.elapsed() < bound {
        if start.elapsed() >= next {
            if let Some(m) = memory_kb(node.id()).filter(|m| m.0 > 0) {
                samples.push((start.elapsed().as_secs_f64(), m));
            }
            next += Duration::from_secs(5);
        }
        if let Some(p) = peer.as_mut()
            && let Ok(Some(_)) = p.try_wait()
        {
            peer = None;
            break;
        }
        std::thread::sleep(Duration::from_millis(100));
    }
    if let Some(mut p) = peer {
        let _ = p.kill();
        let _ = p.wait();
    }
    let _ = Command::new("kill")
        .args(["-INT", &node.id().to_string()])
        .status();
    let _ = node.wait();
    println!("flood_soak: {seconds} s of {what}; node memory");
    println!("| t [s] | VmRSS [MB] | VmHWM [MB] |\n|---|---|---|");
    for (t, (rss, hwm)) in &samples {
        println!(
            "| {t:.0} | {:.1} | {:.1} |",
            *rss as f64 / 1024.0,
            *hwm as f64 / 1024.0
        );
    }
    let json: Option<serde_json::Value> = std::fs::read(&result)
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok());
    if let Some(j) = &json {
        println!(
            "commands sent: {}; /rosout lines received by the peer: {}",
            j["flood_sent"],
            j["rosout"].as_array().map_or(0, Vec::len)
        );
    } else {
        println!("the peer gave no result");
    }
    let stderr = std::fs::metadata(&log).map(|m| m.len()).unwrap_or(0);
    println!("node stderr: {stderr} bytes");
    let reference = samples.iter().find(|(t, _)| *t >= 10.0).map(|s| s.1.0);
    let verdict = reference.is_some_and(|r| {
        samples
            .iter()
            .filter(|(t, _)| *t >= 10.0)
            .all(|(_, (rss, _))| (*rss as f64 - r as f64).abs() <= 0.1 * r as f64)
    });
    println!(
        "RSS flat within 10 % of the level at 10 s: {}",
        if verdict { "yes" } else { "no" }
    );
}
