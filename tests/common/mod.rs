//! Shared by the test binaries that open DDS participants (`node_wire`, `node_control`,
//! `fleet`): the private network namespace and one-at-a-time running.

#![allow(dead_code)]

use std::path::Path;
use std::process::Command;

/// The repository.
pub const ROOT: &str = env!("CARGO_MANIFEST_DIR");

static ONE_AT_A_TIME: std::sync::Mutex<()> = std::sync::Mutex::new(());

/// The DDS tests of one binary run one at a time, each in its own domain as well, so that no
/// test can see another's node and the pacing of one is not disturbed by the others.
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
