#!/usr/bin/env bash
# run_tests.sh: every check and test of the project, as CI runs them (.ci/run calls this).
#
#   launch_scripts/run_tests.sh
#
# First installs or finds what the tests need (setup_ros.sh: Debian packages, Rust components,
# and, while cargo works, the project's venv with ROS 2 Kilted rclpy, the Cyclone DDS peer and
# the bag readers, and a colcon workspace with our messages), then formatting, lints (warnings are errors),
# documentation (warnings are errors), and the whole test suite in release mode, inside a
# private loopback-only network namespace (netns.sh), so that no test can send a packet off
# this machine.
set -euo pipefail
cd "$(dirname "$0")/.."
# Each step's heading says when it began (minutes and seconds since the start).
phase() { printf '== [%d:%02d] %s\n' $((SECONDS / 60)) $((SECONDS % 60)) "$*"; }
phase "setup (launch_scripts/setup_ros.sh): Debian packages and Rust components now; the venv and the colcon workspace beside the build below"
launch_scripts/setup_ros.sh --system
# The Python side (pip and colcon: about a minute and a half on a fresh machine, much of it
# downloading) runs while cargo builds; the tests wait for it (ros_env.sh needs it).
setup_log=$(mktemp)
launch_scripts/setup_ros.sh --python >"$setup_log" 2>&1 &
setup_pid=$!
log=
# A check that fails below ends the script: the setup is not left running.
trap 'kill "$setup_pid" 2>/dev/null || true; rm -f "$setup_log" ${log:+"$log"}' EXIT
phase "cargo fetch (every crate the workspace needs, the vendored crates' dev-dependencies too: the tests build inside a network namespace that reaches no registry)"
cargo fetch --quiet --target "$(rustc -vV | sed -n 's/^host: //p')"
phase "cargo fmt --check"
# This package only: the vendored crates keep their upstream formatting, so that their patches
# stay diffs against upstream.
cargo fmt -p blade_dynamics -- --check
phase "cargo clippy --no-deps --all-targets --features bench -D warnings"
# The release profile, as cargo doc and the tests below: the three share one build of the
# build scripts and proc macros (openssl-sys, zstd's C library, the derives), and clippy and doc
# one check of the dependencies.
# The `bench` feature: the benches measured with criterion, which the tests do not build.
# `--no-deps`: this package's lints only (the vendored crates are workspace members, and keep
# their upstream code); they are still checked.
cargo clippy --release --no-deps --all-targets --features bench -- -D warnings
phase "cargo clippy --no-default-features: the core (physics, session, analyses, storage) without DDS, OpenSSL or plotters"
cargo clippy --release --no-deps --no-default-features --features bench --lib --tests --examples --benches -- -D warnings
phase "cargo doc (warnings are errors)"
RUSTDOCFLAGS="-D warnings" cargo doc --release --no-deps --features bench --quiet
# The vendored crates' unit tests (rustdds with DDS Security, cdr-encoding; the receive-path
# fuzzer among them) are built and run in the same cargo invocations as ours: one feature
# resolution, so that no dependency is built a second time with other features (a separate
# `cargo test -p rustdds` rebuilt about 70 of them).
TEST_PACKAGES=(-p blade_dynamics -p rustdds -p cdr-encoding)
phase "cargo test --release: the build"
cargo test --release "${TEST_PACKAGES[@]}" --lib --bins --tests --examples --no-run
phase "setup (launch_scripts/setup_ros.sh --python), waited for"
if ! wait "$setup_pid"; then
  cat "$setup_log" >&2
  echo "run_tests: launch_scripts/setup_ros.sh --python failed (its output above)" >&2
  exit 1
fi
cat "$setup_log" >&2
# shellcheck disable=SC1091
. launch_scripts/ros_env.sh
# Benches are type-checked by clippy above and run with `cargo bench` (criterion's with
# `--features bench`); not linking seven release bench binaries here saves CI a minute or more.
# RUSTDDS_FUZZ_SECONDS sets the fuzzer's budget (vendor/rustdds/src/rtps/receive_fuzz.rs).
export RUSTDDS_FUZZ_SECONDS=${RUSTDDS_FUZZ_SECONDS:-5}
# rustdds's own tests on domains 140-192 (RUSTDDS_TEST_DOMAIN_ID is their base; its lock-order
# test takes 200-229), away from ours (0-100), which run beside them under nextest.
export RUSTDDS_TEST_DOMAIN_ID=${RUSTDDS_TEST_DOMAIN_ID:-140}
log=$(mktemp)
status=0
if cargo nextest --version >/dev/null 2>&1; then
  # cargo-nextest (on the project's machines; .config/nextest.toml): the test binaries side by
  # side, each DDS binary's tests one at a time, the real-time stream tests alone. About half
  # the time of `cargo test`, which runs the binaries one after another.
  phase "cargo nextest run --release (private network namespace): ours and the vendored crates' unit tests"
  launch_scripts/netns.sh cargo nextest run --release "${TEST_PACKAGES[@]}" --lib --bins --tests --examples 2>&1 | tee "$log" || status=$?
  # Its closing line: "Summary [ 170.1s] 1064 tests run: 1063 passed, 1 failed, 0 skipped".
  awk '/^ *Summary \[/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed/) p = $i + 0; if ($(i+1) ~ /^(failed|timed)/) f += $i } }
       END { printf "tests: %d passed, %d failed\n", p, f }' "$log"
else
  phase "cargo test --release (private network namespace; cargo-nextest not found): ours, then the vendored crates' unit tests"
  launch_scripts/netns.sh cargo test --release "${TEST_PACKAGES[@]}" --lib --bins --tests --examples --no-fail-fast 2>&1 | tee "$log" || status=$?
  # One closing line over all test binaries (cargo prints one "test result" line per binary).
  awk '/^test result:/ { for (i = 1; i <= NF; i++) { if ($(i+1) ~ /^passed/) p += $i; if ($(i+1) ~ /^failed/) f += $i } }
       END { printf "tests: %d passed, %d failed\n", p, f }' "$log"
fi
phase "done (status $status)"
exit "$status"
