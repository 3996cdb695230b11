//! Which subscriber is not keeping up. A reliable keep-last writer overwrites its oldest samples
//! rather than wait for a slow reader (the patched rustdds, `vendor/rustdds/PATCHES.md` 1 and 5),
//! so one frozen subscriber costs the others nothing; what it missed is counted per reader, and
//! this turns the counts into `/rosout` warnings that name it, at most one per reader and topic
//! every [`WARN_EVERY`].

use std::collections::BTreeMap;
use std::time::{Duration, Instant};

/// Least time between two warnings about the same reader of the same topic.
pub const WARN_EVERY: Duration = Duration::from_secs(5);

/// Fewest newly overwritten samples worth a warning. A sample overwritten before its
/// acknowledgement came back may still have been received: at 1 kHz a depth of 10 is 10 ms of
/// history, about an ACKNACK round trip on a loaded machine, so a healthy reader can count a
/// few (seen: 1 at start, and 12, in 2 of 6 runs of
/// `a_frozen_subscriber_costs_a_healthy_one_nothing`, for an rclpy subscriber that received
/// every sample). A reader 50 samples behind is 5 such round trips behind at 1 kHz; a frozen
/// one passes that within 50 samples.
pub const MIN_WORTH_A_WARNING: u64 = 50;

/// One matched reader's count, as the DDS layer reports it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Lag {
    /// The reader's GUID (12-byte participant prefix and 4-byte entity id).
    pub reader: [u8; 16],
    /// Samples overwritten before this reader acknowledged them, since it matched.
    pub overwritten: u64,
}

#[derive(Debug, Default)]
struct Seen {
    warned_count: u64,
    warned_at: Option<Instant>,
}

/// Per (topic, reader): what was last warned about.
#[derive(Debug, Default)]
pub struct LagMonitor {
    seen: BTreeMap<(String, [u8; 16]), Seen>,
}

/// A reader's GUID as 32 hex digits, as rclpy's `endpoint_gid` bytes read.
pub fn guid_hex(guid: &[u8; 16]) -> String {
    guid.iter().map(|b| format!("{b:02x}")).collect()
}

impl LagMonitor {
    /// Takes the current counts of `topic`'s readers and returns the warnings due now. Readers
    /// no longer matched are forgotten, so the memory is that of the matched readers.
    pub fn update(&mut self, topic: &str, lags: &[Lag], now: Instant) -> Vec<String> {
        self.seen
            .retain(|(t, r), _| t != topic || lags.iter().any(|l| l.reader == *r));
        let mut warnings = Vec::new();
        for lag in lags.iter().filter(|l| l.overwritten > 0) {
            let seen = self
                .seen
                .entry((topic.to_string(), lag.reader))
                .or_default();
            let due = seen
                .warned_at
                .is_none_or(|t| now.duration_since(t) >= WARN_EVERY);
            if lag.overwritten >= seen.warned_count + MIN_WORTH_A_WARNING && due {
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
            }
        }
        warnings
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn warns_about_the_lagging_reader_only_and_not_too_often() {
        let (slow, fast) = ([1u8; 16], [2u8; 16]);
        let mut m = LagMonitor::default();
        let t0 = Instant::now();
        let lags = |n| {
            [
                Lag {
                    reader: slow,
                    overwritten: n,
                },
                Lag {
                    reader: fast,
                    overwritten: 0,
                },
            ]
        };
        // A few samples acknowledged late are not worth a warning.
        assert!(
            m.update("/state", &lags(MIN_WORTH_A_WARNING - 1), t0)
                .is_empty()
        );
        let first = MIN_WORTH_A_WARNING + 30;
        let w = m.update("/state", &lags(first), t0);
        assert_eq!(w.len(), 1);
        assert!(
            w[0].contains(&guid_hex(&slow)) && w[0].contains(&format!("{first} samples")),
            "{w:?}"
        );
        assert!(
            m.update("/state", &lags(first + 40), t0 + Duration::from_secs(1))
                .is_empty()
        );
        let second = first + MIN_WORTH_A_WARNING;
        let w = m.update("/state", &lags(second), t0 + WARN_EVERY);
        assert!(
            w[0].contains(&format!("{MIN_WORTH_A_WARNING} since the last warning")),
            "{w:?}"
        );
        assert!(
            m.update("/state", &lags(second), t0 + 3 * WARN_EVERY)
                .is_empty(),
            "no news"
        );
        // Gone: forgotten.
        m.update("/state", &[], t0 + 4 * WARN_EVERY);
        assert!(m.seen.is_empty());
    }
}
