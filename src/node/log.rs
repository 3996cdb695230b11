//! The node's log lines (`/rosout` and stderr), bounded against floods: a queue of
//! [`LOG_QUEUE_DEPTH`] lines whose overflow is counted, and throttling of repeated lines by key
//! as rclcpp's `RCLCPP_WARN_THROTTLE` does, at most one line per key every [`THROTTLE_PERIOD`],
//! the next one saying how many were suppressed. 50 000 bad commands give a handful of lines,
//! not 50 000.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Lines queued for the log task; more are dropped and counted.
pub const LOG_QUEUE_DEPTH: usize = 1024;

/// Shortest time between two lines of one throttling key.
pub const THROTTLE_PERIOD: Duration = Duration::from_secs(1);

/// A throttling key: what kind of line (`rejected`, `accepted`, ...) and about what.
pub type Key = (&'static str, &'static str);

/// One line for the log task.
#[derive(Debug)]
pub struct LogLine {
    /// A warning (else information).
    pub warn: bool,
    /// Throttling key, (what, topic or service): lines of one key are throttled together.
    pub key: Option<Key>,
    /// The text.
    pub text: String,
}

/// Where the node's parts send log lines (cheap to clone).
#[derive(Debug, Clone)]
pub struct Log {
    tx: tokio::sync::mpsc::Sender<LogLine>,
    dropped: Arc<AtomicU64>,
}

impl Log {
    /// A log and the receiving end of its queue, for the log task.
    pub fn new() -> (Self, tokio::sync::mpsc::Receiver<LogLine>) {
        let (tx, rx) = tokio::sync::mpsc::channel(LOG_QUEUE_DEPTH);
        (
            Self {
                tx,
                dropped: Arc::new(AtomicU64::new(0)),
            },
            rx,
        )
    }

    /// A line that is always written (unless the queue is full).
    pub fn send(&self, warn: bool, text: String) {
        self.line(LogLine {
            warn,
            key: None,
            text,
        });
    }

    /// A line throttled with the others of `key`.
    pub fn throttled(&self, warn: bool, key: Key, text: String) {
        self.line(LogLine {
            warn,
            key: Some(key),
            text,
        });
    }

    fn line(&self, line: LogLine) {
        if self.tx.try_send(line).is_err() {
            self.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Lines dropped so far because the queue was full.
    pub fn dropped(&self) -> u64 {
        self.dropped.load(Ordering::Relaxed)
    }
}

/// Throttling state of the log task: per key, when its last line went out and how many were
/// suppressed since. The keys are the node's own (`&'static str`), so the map stays small.
#[derive(Debug, Default)]
pub struct Throttle {
    keys: HashMap<Key, (Instant, u64)>,
}

impl Throttle {
    /// The text to write for `line` at `now`, or None if it is suppressed.
    pub fn admit(&mut self, line: &LogLine, now: Instant) -> Option<String> {
        let Some(key) = line.key else {
            return Some(line.text.clone());
        };
        match self.keys.get_mut(&key) {
            Some((last, suppressed)) if now.duration_since(*last) < THROTTLE_PERIOD => {
                *suppressed += 1;
                None
            }
            Some((last, suppressed)) => {
                let text = with_suppressed(&line.text, *suppressed);
                (*last, *suppressed) = (now, 0);
                Some(text)
            }
            None => {
                self.keys.insert(key, (now, 0));
                Some(line.text.clone())
            }
        }
    }

    /// For the keys whose period is over with lines suppressed: a line saying so (so that a
    /// flood that stops is still counted), at `now`.
    pub fn overdue(&mut self, now: Instant) -> Vec<String> {
        let mut out = Vec::new();
        for ((what, about), (last, suppressed)) in &mut self.keys {
            if *suppressed > 0 && now.duration_since(*last) >= THROTTLE_PERIOD {
                out.push(format!(
                    "{suppressed} more `{what} {about}` message{} suppressed (throttled to one every {} s)",
                    if *suppressed == 1 { "" } else { "s" },
                    THROTTLE_PERIOD.as_secs_f64()
                ));
                (*last, *suppressed) = (now, 0);
            }
        }
        out.sort();
        out
    }
}

fn with_suppressed(text: &str, suppressed: u64) -> String {
    if suppressed == 0 {
        text.to_string()
    } else {
        format!(
            "{text} ({suppressed} similar message{} suppressed)",
            if suppressed == 1 { "" } else { "s" }
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(key: Option<Key>, text: &str) -> LogLine {
        LogLine {
            warn: true,
            key,
            text: text.into(),
        }
    }

    #[test]
    fn repeated_lines_are_throttled_and_counted() {
        let mut t = Throttle::default();
        let t0 = Instant::now();
        let a = line(
            Some(("rejected", "disc_speed_cmd")),
            "rejected disc_speed_cmd: x",
        );
        assert_eq!(
            t.admit(&a, t0).as_deref(),
            Some("rejected disc_speed_cmd: x")
        );
        for k in 1..=999u64 {
            assert_eq!(t.admit(&a, t0 + Duration::from_micros(k)), None);
        }
        // Other keys and unkeyed lines are not affected.
        assert!(
            t.admit(&line(Some(("accepted", "disc_speed_cmd")), "o"), t0)
                .is_some()
        );
        assert!(t.admit(&line(None, "n"), t0).is_some());
        assert_eq!(
            t.admit(&a, t0 + THROTTLE_PERIOD).as_deref(),
            Some("rejected disc_speed_cmd: x (999 similar messages suppressed)")
        );
        // A flood that stops is reported once its period is over.
        assert_eq!(t.admit(&a, t0 + THROTTLE_PERIOD * 3 / 2), None);
        assert!(t.overdue(t0 + THROTTLE_PERIOD * 3 / 2).is_empty());
        assert_eq!(
            t.overdue(t0 + THROTTLE_PERIOD * 2),
            ["1 more `rejected disc_speed_cmd` message suppressed (throttled to one every 1 s)"]
        );
        assert!(t.overdue(t0 + THROTTLE_PERIOD * 4).is_empty());
    }

    #[test]
    fn a_full_queue_drops_and_counts() {
        let (log, mut rx) = Log::new();
        for i in 0..LOG_QUEUE_DEPTH + 10 {
            log.send(false, format!("{i}"));
        }
        assert_eq!(log.dropped(), 10);
        assert_eq!(rx.try_recv().unwrap().text, "0");
    }
}
