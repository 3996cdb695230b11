//! Shared by the benchmarks that open DDS participants (`fleet`, `rclpy_reception`,
//! `churn_soak`, `flood_soak`).

use std::path::Path;
use std::process::Command;

/// Whether to run benchmark `name` in this process. `cargo bench` passes `--bench`;
/// `cargo test --all-targets` runs the binary without it, and a test run has no use for
/// minutes of DDS traffic (false, after one line). Outside the private loopback-only network
/// namespace, re-runs this binary inside `launch_scripts/netns.sh` and exits with its status.
pub fn run_in_netns(name: &str) -> bool {
    if !std::env::args().any(|a| a == "--bench") {
        println!(
            "{name}: benchmark only; run `cargo bench --bench {name}` (with `--features bench` for the criterion benches)"
        );
        return false;
    }
    if std::env::var("BLADE_NETNS_INSIDE").as_deref() != Ok("1") {
        let exe = std::env::current_exe().expect("the benchmark's path");
        let status =
            Command::new(Path::new(env!("CARGO_MANIFEST_DIR")).join("launch_scripts/netns.sh"))
                .arg(exe)
                .args(std::env::args().skip(1))
                .status()
                .expect("launch_scripts/netns.sh runs");
        std::process::exit(status.code().unwrap_or(1));
    }
    true
}

/// VmRSS and VmHWM of `pid` [kB].
#[allow(dead_code)] // not every benchmark samples memory
pub fn memory_kb(pid: u32) -> Option<(u64, u64)> {
    let status = std::fs::read_to_string(format!("/proc/{pid}/status")).ok()?;
    let field = |name: &str| {
        status
            .lines()
            .find(|l| l.starts_with(name))
            .and_then(|l| l.split_whitespace().nth(1))
            .and_then(|v| v.parse::<u64>().ok())
    };
    Some((field("VmRSS:")?, field("VmHWM:")?))
}
