//! The node under hostile traffic from another process: a Cyclone DDS peer
//! (`tests/wire/hostile_peer.py`) sending what a buggy or malicious script on the domain could.
//!
//! Every process that opens a DDS participant runs in a private loopback-only network
//! namespace: under `launch_scripts/run_tests.sh` the whole suite already does; a test run any
//! other way re-runs itself inside `launch_scripts/netns.sh` before touching DDS. Domains 70–79.

use serde_json::Value as Json;

mod common;
use common::{exclusive, inside_netns};

fn hostile(args: &[&str], mode: &str, seconds: f64, domain: u16) -> (Json, String) {
    common::require_python("cyclonedds");
    common::node_and_python(
        args,
        "tests/wire/hostile_peer.py",
        mode,
        seconds,
        domain,
        &[],
    )
}

fn rosout(out: &Json) -> Vec<(u64, String)> {
    out["rosout"]
        .as_array()
        .unwrap()
        .iter()
        .map(|r| (r[0].as_u64().unwrap(), r[1].as_str().unwrap().to_string()))
        .collect()
}

/// The node's throttled lines (`blade_dynamics::node::log`) about one thing: those of `lines`
/// that start with `prefix`, and the summaries of what was suppressed under `key`
/// (`` N more `key` messages suppressed ``). Returns the lines and the count they stand for:
/// each line, plus the `(N similar messages suppressed)` it carries, plus each summary's N.
fn throttled<'a>(lines: &'a [(u64, String)], prefix: &str, key: &str) -> (Vec<&'a String>, u64) {
    let summary = format!(" more `{key}` message");
    let mut matching = Vec::new();
    let mut count = 0;
    for (_, m) in lines {
        if m.starts_with(prefix) {
            let similar = m
                .rsplit_once(" (")
                .and_then(|(_, tail)| tail.split(' ').next())
                .filter(|_| m.ends_with(" suppressed)"))
                .and_then(|n| n.parse::<u64>().ok())
                .unwrap_or(0);
            count += 1 + similar;
        } else if let Some((n, _)) = m.split_once(&summary) {
            count += n.parse::<u64>().unwrap();
        } else {
            continue;
        }
        matching.push(m);
    }
    (matching, count)
}

/// A command whose payload is not exactly its type (short with declared padding, long by more
/// than padding, a string without its NUL) is refused with a reason and changes nothing; the
/// well-formed commands after them are taken.
#[test]
fn payloads_of_the_wrong_length_are_refused_and_change_nothing() {
    if !inside_netns("payloads_of_the_wrong_length_are_refused_and_change_nothing") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = hostile(&["-p disc.profile:=constant"], "lengths", 4.0, 70);
    let log_lines = rosout(&out);
    let mut accepted: Vec<&String> = log_lines
        .iter()
        .filter(|(_, m)| m.starts_with("accepted "))
        .map(|(_, m)| m)
        .collect();
    // Only the two good commands are accepted. They come on two topics, whose samples DDS
    // orders per writer, not across writers: seen in either order.
    accepted.sort();
    assert_eq!(
        accepted,
        [
            "accepted disc_speed_command DiscSpeedCommand { target_speed: 500.0, ramp_time: 0.0 }",
            "accepted excitation_amplitude_cmd 123"
        ],
        "node log:\n{log}"
    );
    // Each refused with its reason, on a line of its own (or counted by the throttling).
    let refused = |topic: &str, reason: &str| {
        let prefix = format!("{topic}: a message that does not decode as ");
        let (lines, count) = throttled(&log_lines, &prefix, &format!("undecodable {topic}"));
        (
            lines
                .iter()
                .any(|m| m.starts_with(&prefix) && m.contains(reason)),
            count,
        )
    };
    for (topic, reason) in [
        ("excitation_amplitude_cmd", "unexpected end of input"),
        ("disc_speed_command", "unexpected end of input"),
        (
            "disc_speed_cmd",
            "sample of 12 bytes, but its type takes 8: 4 bytes left over",
        ),
        ("excitation_cmd", "does not end in its NUL terminator"),
    ] {
        assert_eq!(
            refused(topic, reason),
            (true, 5),
            "{topic}: not 5 refusals with `{reason}` in {log_lines:?}"
        );
    }
    // The disc kept its 600 rad/s until the good command, and the amplitude its 400 N (peak
    // excitation within 1 % over the bad commands).
    let sent = out["sent"].as_array().unwrap();
    let t_good = sent.last().unwrap()[0].as_f64().unwrap();
    let speeds = out["speeds"].as_array().unwrap();
    let before: Vec<(f64, f64, f64)> = speeds
        .iter()
        .map(|r| {
            (
                r[0].as_f64().unwrap(),
                r[1].as_f64().unwrap(),
                r[2].as_f64().unwrap(),
            )
        })
        .filter(|(t, _, _)| *t <= t_good)
        .collect();
    assert!(
        before.len() > 100,
        "{} states before the good command",
        before.len()
    );
    assert!(before.iter().all(|(_, w, _)| *w == 600.0));
    let peak = before
        .iter()
        .filter(|(t, _, _)| *t > 1.0)
        .fold(0.0_f64, |m, (_, _, q)| m.max(q.abs()));
    assert!((peak - 400.0).abs() < 4.0, "peak Q1 {peak} N");
    let last = speeds.last().unwrap();
    assert_eq!(last[1].as_f64(), Some(500.0), "the good speed command");
}

/// A service reply too large for one DATA goes out as DATA_FRAG with the request's identity in
/// inline QoS; Cyclone DDS takes it, and no client connected at the time is wedged after it.
/// (rustdds wrote a stray byte before the inline QoS of every DATA_FRAG: Cyclone dropped the
/// fragments and every connected client's in-order reader waited for the lost reply.)
#[test]
fn a_fragmented_reply_reaches_its_client_and_wedges_nobody() {
    if !inside_netns("a_fragmented_reply_reaches_its_client_and_wedges_nobody") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = hostile(&[], "big_reply", 0.0, 71);
    let calls = &out["calls"];
    assert_eq!(
        calls["found"],
        serde_json::json!([true, true]),
        "{out}\n{log}"
    );
    let unknown = "unknown parameter `no_such_parameter_0000`";
    for (call, results) in [
        ("p_small", 1),
        ("q_small", 1),
        ("p_big", 1000),
        ("p_after", 1),
        ("q_after", 1),
    ] {
        let c = &calls[call];
        assert_eq!(
            c[0].as_u64(),
            Some(results),
            "{call}: {c} (null: no reply)\n{log}"
        );
        assert_eq!(c[1], Json::Bool(false), "{call}: {c}");
        assert!(c[2].as_str().unwrap().contains(unknown), "{call}: {c}");
    }
}

/// 10 000 Trigger calls at 2 kHz from one client (its writer keep-last 10, as rmw makes it):
/// every call is answered or counted on `/rosout` as not answered, with the reason.
#[test]
fn every_service_request_is_answered_or_counted() {
    if !inside_netns("every_service_request_is_answered_or_counted") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = hostile(&[], "trigger_flood", 3.0, 72);
    assert_eq!(out["found"], Json::Bool(true), "{log}");
    let calls = out["calls"].as_u64().unwrap();
    let answered = out["answered"].as_u64().unwrap();
    // The last report says how many were not answered so far.
    let last = rosout(&out)
        .into_iter()
        .filter(|(level, m)| *level == 30 && m.starts_with("/unpause: "))
        .map(|(_, m)| m)
        .next_back();
    let not_answered = last
        .as_deref()
        .and_then(|m| m.split(", ").last())
        .and_then(|t| t.strip_suffix(" not answered"))
        .map(|n| n.parse::<u64>().unwrap())
        .unwrap_or(0);
    assert_eq!(
        answered + not_answered,
        calls,
        "{answered} answered, {not_answered} counted as not answered of {calls}; last report: \
         {last:?}\n{log}"
    );
    assert!(answered > 0);
}

/// A flood of invalid commands (NaN speeds as fast as the peer can write, and 1 MB phase forms)
/// gives throttled `/rosout` lines (50, then 20 a second) that count what they suppressed, none longer than a
/// screen line's worth of value, and changes nothing; the good command after it is taken.
#[test]
fn a_flood_of_bad_commands_is_throttled_counted_and_cut() {
    if !inside_netns("a_flood_of_bad_commands_is_throttled_counted_and_cut") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = hostile(&["-p disc.profile:=constant"], "command_flood", 3.0, 73);
    let lines = rosout(&out);
    let sent = out["flood_sent"]["disc_speed_cmd"].as_u64().unwrap();
    assert!(sent > 10_000, "only {sent} commands sent");
    // Refusals of disc_speed_cmd: the lines, and the counts they say they suppressed.
    let (refusal_lines, counted) =
        throttled(&lines, "rejected disc_speed_cmd", "rejected disc_speed_cmd");
    // A burst of 50, then 20 a second (`blade_dynamics::node::log`), over the 3 s flood and
    // the 2.5 s after it.
    assert!(
        refusal_lines.len() <= 50 + 20 * 6,
        "{} lines for {sent} refusals: {refusal_lines:?}",
        refusal_lines.len()
    );
    // Every refusal the node read is counted; DDS may drop commands from the reader's
    // keep-last 10 before the node reads them, as for any ROS 2 subscriber.
    assert!(
        counted > 1_000 && counted <= sent,
        "{counted} counted of {sent} sent: {refusal_lines:?}"
    );
    // The 1 MB phase forms are refused with the value cut.
    let phase: Vec<&String> = lines
        .iter()
        .map(|(_, m)| m)
        .filter(|m| m.contains("phase_form = "))
        .collect();
    assert!(!phase.is_empty(), "no refusal of the phase form: {lines:?}");
    for (_, m) in &lines {
        assert!(
            m.len() < 1000,
            "a line of {} bytes: {}…",
            m.len(),
            &m[..200]
        );
    }
    assert!(
        phase[0].contains("(1000000 bytes)"),
        "the cut value says its length: {}",
        phase[0]
    );
    assert!(log.len() < 100_000, "{} bytes of node log", log.len());
    // The flood changed nothing; the good command after it is taken.
    let t_good = out["sent"][0][0].as_f64().unwrap();
    let speeds = out["speeds"].as_array().unwrap();
    let last = speeds.last().unwrap();
    assert_eq!(last[1].as_f64(), Some(500.0));
    let before: Vec<f64> = speeds
        .iter()
        .filter(|r| r[0].as_f64().unwrap() <= t_good)
        .map(|r| r[1].as_f64().unwrap())
        .collect();
    assert!(before.len() > 100 && before.iter().all(|w| *w == 600.0));
}

/// As fast as possible, readers that stop taking do not set the pace (a reliable keep-last
/// writer overwrites, as DDS keep-last does): the simulation runs on far faster than real
/// time, each stalled subscriber is named on `/rosout` with the samples overwritten before it
/// acknowledged them, and what the node itself failed to deliver (none here) is what
/// `stats.dropped_samples` counts.
#[test]
fn stalled_readers_do_not_pace_the_node_and_their_loss_is_reported() {
    if !inside_netns("stalled_readers_do_not_pace_the_node_and_their_loss_is_reported") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = hostile(&["-p real_time_factor:=0.0"], "slow_reader", 8.0, 74);
    let stats = out["stats"].as_array().unwrap();
    let last = stats.last().unwrap_or_else(|| panic!("no stats\n{log}"));
    let simulated = last[0].as_f64().unwrap();
    assert!(
        simulated > 80.0,
        "{simulated} s simulated in 8 s: paced by a stalled reader?"
    );
    let lines = rosout(&out);
    for topic in ["/state", "/state_batch"] {
        assert!(
            lines.iter().any(|(level, m)| *level == 30
                && m.starts_with("subscriber ")
                && m.contains(&format!(" of {topic} is not keeping up: "))
                && m.contains("samples were overwritten before it acknowledged them")),
            "no warning naming the stalled subscriber of {topic}: {lines:?}"
        );
    }
    let undelivered = lines
        .iter()
        .filter(|(_, m)| m.starts_with("an output not delivered ("))
        .count();
    let dropped = last[2].as_u64().unwrap();
    assert_eq!(
        dropped > 0,
        undelivered > 0,
        "stats.dropped_samples {dropped} and {undelivered} lines of undelivered outputs"
    );
}

/// `control.read_only`: the node publishes and answers what only reads, but has no command
/// subscriptions and no control services, and refuses every parameter set with the reason.
#[test]
fn a_read_only_node_publishes_and_takes_no_commands() {
    if !inside_netns("a_read_only_node_publishes_and_takes_no_commands") {
        return;
    }
    let _dds = exclusive();
    let (out, log) = hostile(
        &["-p disc.profile:=constant -p control.read_only:=true"],
        "read_only",
        0.0,
        75,
    );
    assert_eq!(out["found"], Json::Bool(true), "{log}");
    for group in ["command_readers", "control_readers"] {
        let readers = out[group].as_object().unwrap();
        assert!(!readers.is_empty());
        assert!(
            readers.values().all(|n| n.as_u64() == Some(0)),
            "{group}: {readers:?}"
        );
    }
    let set = &out["set"][0];
    assert_eq!(set[0], Json::Bool(false), "{set}");
    assert!(
        set[1]
            .as_str()
            .unwrap()
            .contains("read-only (control.read_only"),
        "{set}"
    );
    assert_eq!(out["state_answered"], Json::Bool(true));
    let speeds = out["speeds"].as_array().unwrap();
    assert!(speeds.len() > 100);
    assert!(speeds.iter().all(|r| r[1].as_f64() == Some(600.0)));
    assert!(log.contains("read-only (control.read_only)"), "{log}");
}
