//! Which subscriber is not keeping up. A reliable keep-last writer overwrites its oldest samples
//! rather than wait for a slow reader (the patched rustdds, `vendor/rustdds/PATCHES.md` 1 and 5),
//! so one frozen subscriber costs the others nothing; what it missed is counted per reader, and
//! this turns the counts into `/rosout` warnings that name it, at most one per reader and topic
//! every [`WARN_EVERY`].
//!
//! A sample overwritten before its acknowledgement came back may still have been received: at
//! 1 kHz a depth of 10 is 10 ms of history, about an ACKNACK round trip on a loaded machine, so a
//! healthy reader counts some (seen: 62 and then 81 more over some seconds, in CI, for an rclpy
//! subscriber that received every sample). What tells a reader that is behind from one that is
//! late with its acknowledgements is the share: between two polls, a frozen reader acknowledges
//! nothing while samples are overwritten, a healthy one acknowledges far more than were
//! overwritten. A poll in which the overwritten samples are at least [`LAGGING_SHARE`] of those
//! acknowledged (and at least [`MIN_OVERWRITTEN_IN_A_POLL`]) marks the reader as not keeping up.
//! This holds at any publish rate: a frozen reader of a 10 Hz topic acknowledges nothing too.

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Least time between two warnings about the same reader of the same topic.
pub const WARN_EVERY: Duration = Duration::from_secs(5);

/// The overwritten samples, as a share of the acknowledged ones between two polls, from which a
/// reader is not keeping up (1/4: a reader losing a fifth of a topic is named).
pub const LAGGING_SHARE: (u64, u64) = (1, 4);

/// Fewest samples overwritten between two polls that can mark a reader as not keeping up.
pub const MIN_OVERWRITTEN_IN_A_POLL: u64 = 5;

/// One matched reader's counts, as the DDS layer reports them.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lag {
    /// The reader's GUID (12-byte participant prefix and 4-byte entity id).
    pub reader: [u8; 16],
    /// Samples overwritten before this reader acknowledged them, since it matched.
    pub overwritten: u64,
    /// The reader has acknowledged every sample below this sequence number.
    pub acked_before: i64,
}

#[derive(Debug)]
struct Seen {
    /// The counts of the previous poll.
    overwritten: u64,
    acked_before: i64,
    /// A poll since the last warning found it behind.
    behind: bool,
    warned_count: u64,
    warned_at: Option<Instant>,
}

/// Per (topic, reader): the previous counts and what was last warned about.
#[derive(Debug, Default)]
pub struct LagMonitor {
    seen: BTreeMap<(String, [u8; 16]), Seen>,
}

/// A reader's GUID as 32 hex digits, as rclpy's `endpoint_gid` bytes read.
pub fn guid_hex(guid: &[u8; 16]) -> String {
    guid.iter().map(|b| format!("{b:02x}")).collect()
}

/// Between two polls, `overwritten` samples were lost to a reader that acknowledged `acked`.
fn behind(overwritten: u64, acked: u64) -> bool {
    let (num, den) = LAGGING_SHARE;
    overwritten >= MIN_OVERWRITTEN_IN_A_POLL && overwritten.saturating_mul(den) >= acked * num
}

impl LagMonitor {
    /// Takes the current counts of `topic`'s readers (polled about once a second) and returns
    /// the warnings due now. A reader is judged from its second poll on. Readers no longer
    /// matched are forgotten, so the memory is that of the matched readers.
    pub fn update(&mut self, topic: &str, lags: &[Lag], now: Instant) -> Vec<String> {
        self.seen
            .retain(|(t, r), _| t != topic || lags.iter().any(|l| l.reader == *r));
        let mut warnings = Vec::new();
        for lag in lags {
            let Some(seen) = self.seen.get_mut(&(topic.to_string(), lag.reader)) else {
                self.seen.insert(
                    (topic.to_string(), lag.reader),
                    Seen {
                        overwritten: lag.overwritten,
                        acked_before: lag.acked_before,
                        behind: false,
                        warned_count: lag.overwritten,
                        warned_at: None,
                    },
                );
                continue;
            };
            let lost = lag.overwritten.saturating_sub(seen.overwritten);
            let acked = u64::try_from(lag.acked_before - seen.acked_before).unwrap_or(0);
            seen.behind |= behind(lost, acked);
            (seen.overwritten, seen.acked_before) = (lag.overwritten, lag.acked_before);
            let due = seen
                .warned_at
                .is_none_or(|t| now.duration_since(t) >= WARN_EVERY);
            if seen.behind && due {
                warnings.push(format!(
                    "subscriber {} of {topic} is not keeping up: {} samples were overwritten before \
                     it acknowledged them ({} since the last warning); the other subscribers are \
                     not affected",
                    guid_hex(&lag.reader),
                    lag.overwritten,
                    lag.overwritten - seen.warned_count,
                ));
                seen.warned_count = lag.overwritten;
                seen.warned_at = Some(now);
                seen.behind = false;
            }
        }
        warnings
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Polls once a second, for `seconds`, readers whose counts grow by (overwritten, acked)
    /// per second; returns the warnings and when they came.
    fn run(
        m: &mut LagMonitor,
        readers: &[([u8; 16], u64, i64)],
        seconds: u64,
    ) -> Vec<(u64, String)> {
        let t0 = Instant::now();
        let mut out = Vec::new();
        for s in 0..seconds {
            let lags: Vec<Lag> = readers
                .iter()
                .map(|&(reader, lost, acked)| Lag {
                    reader,
                    overwritten: lost * s,
                    acked_before: 1 + acked * s as i64,
                })
                .collect();
            for w in m.update("/state", &lags, t0 + Duration::from_secs(s)) {
                out.push((s, w));
            }
        }
        out
    }

    #[test]
    fn a_frozen_reader_is_named_at_any_rate_and_a_late_acknowledging_one_is_not() {
        let (frozen, healthy, slow, frozen_10hz) = ([1u8; 16], [2u8; 16], [3u8; 16], [4u8; 16]);
        let mut m = LagMonitor::default();
        let w = run(
            &mut m,
            &[
                (frozen, 1000, 0),
                // 60 of 1000 a second acknowledged too late (more than seen in CI).
                (healthy, 60, 1000),
                // Loses half of what it gets past.
                (slow, 500, 1000),
                (frozen_10hz, 10, 0),
            ],
            12,
        );
        let named = |g: &[u8; 16]| -> Vec<u64> {
            w.iter()
                .filter(|(_, t)| t.contains(&guid_hex(g)))
                .map(|(s, _)| *s)
                .collect()
        };
        // Judged from the second poll, then at most once every WARN_EVERY.
        assert_eq!(named(&frozen), [1, 6, 11], "{w:?}");
        assert_eq!(named(&slow), [1, 6, 11], "{w:?}");
        assert_eq!(named(&frozen_10hz), [1, 6, 11], "{w:?}");
        assert!(named(&healthy).is_empty(), "{w:?}");
        let first = &w
            .iter()
            .find(|(_, t)| t.contains(&guid_hex(&frozen)))
            .unwrap()
            .1;
        assert!(
            first.contains("1000 samples were overwritten") && first.contains("(1000 since"),
            "{first}"
        );
        let second = &w
            .iter()
            .filter(|(_, t)| t.contains(&guid_hex(&frozen)))
            .nth(1)
            .unwrap()
            .1;
        assert!(
            second.contains("6000 samples") && second.contains("(5000 since"),
            "{second}"
        );
    }

    #[test]
    fn a_reader_that_caught_up_is_not_named_again_and_a_gone_one_is_forgotten() {
        let r = [7u8; 16];
        let mut m = LagMonitor::default();
        let t0 = Instant::now();
        let at = |s: u64| t0 + Duration::from_secs(s);
        let lag = |overwritten, acked_before| {
            [Lag {
                reader: r,
                overwritten,
                acked_before,
            }]
        };
        assert!(m.update("/state", &lag(0, 1), at(0)).is_empty());
        assert_eq!(m.update("/state", &lag(900, 1), at(1)).len(), 1);
        // Resumed: acknowledges everything, nothing more overwritten.
        for s in 2..20 {
            assert!(
                m.update("/state", &lag(900, 1000 * s as i64), at(s))
                    .is_empty()
            );
        }
        // A few late acknowledgements, too few to count, whatever the share.
        assert!(m.update("/state", &lag(904, 19_000), at(20)).is_empty());
        // Another topic's readers are its own.
        m.update("/normal_load", &[], at(21));
        assert_eq!(m.seen.len(), 1);
        m.update("/state", &[], at(21));
        assert!(m.seen.is_empty());
    }
}
