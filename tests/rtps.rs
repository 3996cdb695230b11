//! The node under single hostile RTPS datagrams (issue 19): `tests/wire/rtps_attack.py` reads
//! the node's SPDP announcement and sends, from a plain UDP socket, each datagram that used to
//! take the node down: a DATA_FRAG declaring a 4 GiB sample to the SPDP or SEDP reader, twenty
//! 256 MiB ones from twenty GUID prefixes, a NACK_FRAG for fragment 0 or for fragments near
//! 2^32, a GAP to 2^62, a HEARTBEAT advertising 2^62 samples (the last three spoofing a matched
//! Cyclone DDS endpoint). Each test runs the node under a 4 GiB address-space limit (so that a
//! regression aborts the node instead of eating the machine) and asserts what a user sees: the
//! node kept publishing `state`, answered `get_simulation_state`, its RSS stayed within a few
//! MB, it said what it refused, and it exited 0 on SIGINT.
//!
//! Every process runs in a private loopback-only network namespace (`inside_netns`).
//! Domains 80–89.

use serde_json::Value as Json;

mod common;
use common::{ROOT, exclusive, inside_netns};

/// How long the peer watches the node after the attack, in seconds.
const WATCH: f64 = 3.0;

/// RSS growth allowed over the attack and the watch after it, in kB ("a few MB"; seen: 0 to
/// 100 kB with the bounds, 30 MB to 3.7 GB without them).
const RSS_SLACK_KB: i64 = 8 * 1024;

/// Runs the node (4 GiB address-space limit) and `rtps_attack.py MODE` beside it; returns the
/// peer's JSON, the node's log and its exit status after SIGINT.
fn attack(mode: &str, domain: u16) -> (Json, String, Option<i32>) {
    common::require_python("cyclonedds");
    let dir = tempfile::tempdir().unwrap();
    let (out, log) = (dir.path().join("peer.out"), dir.path().join("node.log"));
    let script = format!(
        "(ulimit -v 4194304; exec {node} --ros-args --params-file {ROOT}/config/paper.yaml) \
         2>{log} & export NODE_PID=$!; \
         python3 {ROOT}/tests/wire/rtps_attack.py {mode} {WATCH} >{out}; PEER=$?; \
         kill -INT $NODE_PID; wait $NODE_PID; NODE_RC=$?; \
         [ $PEER -eq 0 ] || {{ echo peer failed: $PEER >&2; exit 1; }}; exit $NODE_RC",
        node = env!("CARGO_BIN_EXE_blade_node"),
        log = log.display(),
        out = out.display(),
    );
    let status = std::process::Command::new("bash")
        .args(["-c", &script])
        .env("ROS_DOMAIN_ID", domain.to_string())
        .status()
        .expect("bash");
    let node_log = std::fs::read_to_string(&log).unwrap_or_default();
    let text = std::fs::read_to_string(&out).unwrap_or_default();
    let json = serde_json::from_str(&text).unwrap_or_else(|e| {
        panic!("{mode}: no peer JSON ({e}), exit {status}\n{text}\nnode log:\n{node_log}")
    });
    (json, node_log, status.code())
}

/// The node survived `mode` as a user sees it, and its log names `refused` (a refusal kind of
/// `rustdds::Refusal`) if given.
fn survives(mode: &str, domain: u16, refused: Option<&str>) {
    let (out, log, rc) = attack(mode, domain);
    let n = |k: &str| out[k].as_i64().unwrap_or(-1);
    eprintln!(
        "{mode}: sent {}, states after {} (late {}), answered {}/{}, RSS {} -> max {} kB",
        n("sent"),
        n("states_after"),
        n("states_late"),
        n("answered"),
        n("calls"),
        n("rss_before_kb"),
        n("rss_max_kb")
    );
    assert_eq!(
        rc,
        Some(0),
        "{mode}: the node's exit status\n{out}\nnode log:\n{log}"
    );
    assert!(n("sent") > 0, "{mode}: nothing sent: {out}");
    assert_eq!(out["alive"], Json::Bool(true), "{mode}: {out}\n{log}");
    // Publishing on, in the second half of the watch too (100 Hz: 150 states there).
    assert!(
        n("states_late") >= 30,
        "{mode}: the node stopped publishing: {out}\n{log}"
    );
    // Every call of get_simulation_state answered, one late answer allowed for a busy machine.
    assert!(
        n("calls") >= 4 && n("answered") >= n("calls") - 1,
        "{mode}: service calls not answered: {out}\n{log}"
    );
    let growth = n("rss_max_kb") - n("rss_before_kb");
    assert!(
        n("rss_before_kb") > 0 && growth <= RSS_SLACK_KB,
        "{mode}: RSS grew by {growth} kB: {out}"
    );
    if let Some(kind) = refused {
        assert!(
            log.lines().any(|l| l.contains("refused ")
                && l.contains("RTPS submessage")
                && l.contains(kind)),
            "{mode}: no `refused ... {kind}` line in the node's log:\n{log}"
        );
    }
}

/// One DATA_FRAG declaring sampleSize 0xFFFFFFFF to the SPDP reader, from a GUID prefix never
/// seen: the node allocated 4 GiB and aborted. (SROS2's Enforce mode did not help: the SPDP
/// reader takes it before any handshake.)
#[test]
fn a_4_gib_fragment_to_the_spdp_reader_is_refused() {
    if !inside_netns("a_4_gib_fragment_to_the_spdp_reader_is_refused") {
        return;
    }
    let _dds = exclusive();
    survives("datafrag_spdp", 80, Some("oversized_sample"));
}

/// The same to the SEDP publications reader.
#[test]
fn a_4_gib_fragment_to_the_sedp_reader_is_refused() {
    if !inside_netns("a_4_gib_fragment_to_the_sedp_reader_is_refused") {
        return;
    }
    let _dds = exclusive();
    survives("datafrag_sedp", 81, Some("oversized_sample"));
}

/// Twenty DATA_FRAGs of 256 MiB from twenty prefixes: 2.9 GB in 2 s, then an abort.
#[test]
fn fragments_from_twenty_unknown_writers_cost_no_memory() {
    if !inside_netns("fragments_from_twenty_unknown_writers_cost_no_memory") {
        return;
    }
    let _dds = exclusive();
    survives("datafrag_flood", 82, Some("oversized_sample"));
}

/// A NACK_FRAG for fragment 0 from a matched reader: the DDS event loop thread panicked
/// (`index out of bounds`), the node went silent and exited 0 on SIGINT.
#[test]
fn a_nack_frag_for_fragment_zero_is_refused() {
    if !inside_netns("a_nack_frag_for_fragment_zero_is_refused") {
        return;
    }
    let _dds = exclusive();
    survives("nackfrag_zero", 83, Some("invalid_nack_frag"));
}

/// A NACK_FRAG for 32 fragments near 2^32: 512 MiB of bit vector per datagram. (Its sample,
/// the node's first `/clock`, is long evicted: the node answers with a GAP for the sample and
/// marks nothing else, so there is no refusal to log.)
#[test]
fn a_nack_frag_for_fragments_near_2_pow_32_costs_nothing() {
    if !inside_netns("a_nack_frag_for_fragments_near_2_pow_32_costs_nothing") {
        return;
    }
    let _dds = exclusive();
    survives("nackfrag_huge", 84, None);
}

/// A GAP from a matched writer up to 2^62: every sequence number went into a map (130 MB/s)
/// and SIGINT went unanswered until the abort.
#[test]
fn a_gap_to_2_pow_62_is_refused() {
    if !inside_netns("a_gap_to_2_pow_62_is_refused") {
        return;
    }
    let _dds = exclusive();
    survives("gap_huge", 85, Some("invalid_gap"));
}

/// A HEARTBEAT advertising 2^62 samples from a matched writer: every number went into a `Vec`
/// (a 4 GiB allocation, abort). A valid heartbeat, so nothing is refused: the reader asks for
/// one ACKNACK's worth.
#[test]
fn a_heartbeat_of_2_pow_62_samples_costs_one_acknack() {
    if !inside_netns("a_heartbeat_of_2_pow_62_samples_costs_one_acknack") {
        return;
    }
    let _dds = exclusive();
    survives("heartbeat_huge", 86, None);
}
