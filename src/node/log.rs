//! The node's log lines (`/rosout` and stderr), bounded against floods: a queue of
//! [`LOG_QUEUE_DEPTH`] lines whose overflow is counted, and throttling of lines by key (what,
//! and about which topic or service), in the spirit of rclcpp's `RCLCPP_WARN_THROTTLE` but as a
//! token bucket: a key may write [`THROTTLE_BURST`] lines at once and [`THROTTLE_RATE`] a second
//! after that; the next line written says how many were suppressed. Commands at a human (or
//! `ros2 topic pub --once`) rate are all logged; 50 000 bad commands give a few dozen lines.

use std::collections::HashMap;
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

/// Lines queued for the log task; more are dropped and counted.
pub const LOG_QUEUE_DEPTH: usize = 1024;

/// Lines one throttling key may write at once.
pub const THROTTLE_BURST: f64 = 50.0;

/// Lines a second one throttling key may write after its burst.
pub const THROTTLE_RATE: f64 = 20.0;

/// How often the log task reports keys whose suppressed lines no line has reported yet.
pub const THROTTLE_PERIOD: Duration = Duration::from_secs(1);

/// A throttling key: what kind of line (`rejected`, `accepted`, ...) and about what.
pub type Key = (&'static str, &'static str);

pub use crate::topics::Level;

/// One line for the log task.
#[derive(Debug)]
pub struct LogLine {
    /// How severe.
    pub level: Level,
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
        self.at(Level::warn_if(warn), text);
    }

    /// A line at `level` that is always written (unless the queue is full).
    pub fn at(&self, level: Level, text: String) {
        self.line(LogLine {
            level,
            key: None,
            text,
        });
    }

    /// A line throttled with the others of `key`.
    pub fn throttled(&self, warn: bool, key: Key, text: String) {
        self.line(LogLine {
            level: Level::warn_if(warn),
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

/// Throttling state of the log task: per key, its tokens, when they were counted, and how
/// many lines were suppressed since its last line. The keys are the node's own (`&'static
/// str` pairs), so the map stays small.
#[derive(Debug, Default)]
pub struct Throttle {
    keys: HashMap<Key, Bucket>,
}

#[derive(Debug)]
struct Bucket {
    tokens: f64,
    at: Instant,
    suppressed: u64,
}

impl Bucket {
    fn refill(&mut self, now: Instant) {
        let dt = now.saturating_duration_since(self.at).as_secs_f64();
        self.tokens = (self.tokens + dt * THROTTLE_RATE).min(THROTTLE_BURST);
        self.at = now;
    }
}

impl Throttle {
    /// The text to write for `line` at `now`, or None if it is suppressed.
    pub fn admit(&mut self, line: &LogLine, now: Instant) -> Option<String> {
        let Some(key) = line.key else {
            return Some(line.text.clone());
        };
        let b = self.keys.entry(key).or_insert(Bucket {
            tokens: THROTTLE_BURST,
            at: now,
            suppressed: 0,
        });
        b.refill(now);
        if b.tokens < 1.0 {
            b.suppressed += 1;
            return None;
        }
        b.tokens -= 1.0;
        let text = with_suppressed(&line.text, b.suppressed);
        b.suppressed = 0;
        Some(text)
    }

    /// For the keys with suppressed lines that have a token again: a line saying how many
    /// (so that a flood that stops is still counted), at `now`.
    pub fn overdue(&mut self, now: Instant) -> Vec<String> {
        let mut out = Vec::new();
        for ((what, about), b) in &mut self.keys {
            b.refill(now);
            if b.suppressed > 0 && b.tokens >= 1.0 {
                b.tokens -= 1.0;
                out.push(format!(
                    "{} more `{what} {about}` message{} suppressed (throttled to {THROTTLE_RATE} a second)",
                    b.suppressed,
                    if b.suppressed == 1 { "" } else { "s" },
                ));
                b.suppressed = 0;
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
            level: Level::Warn,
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
        // The burst goes through, then nothing until a token is back.
        for _ in 0..THROTTLE_BURST as usize {
            assert_eq!(
                t.admit(&a, t0).as_deref(),
                Some("rejected disc_speed_cmd: x")
            );
        }
        for k in 1..=999u64 {
            assert_eq!(t.admit(&a, t0 + Duration::from_micros(k)), None);
        }
        // Other keys and unkeyed lines are not affected.
        assert!(
            t.admit(&line(Some(("accepted", "disc_speed_cmd")), "o"), t0)
                .is_some()
        );
        assert!(t.admit(&line(None, "n"), t0).is_some());
        // One token back after 1 / THROTTLE_RATE: the line says what was suppressed.
        let next = t0 + Duration::from_secs_f64(1.0 / THROTTLE_RATE) + Duration::from_millis(1);
        assert_eq!(
            t.admit(&a, next).as_deref(),
            Some("rejected disc_speed_cmd: x (999 similar messages suppressed)")
        );
        // A flood that stops is reported once a token is back.
        assert_eq!(t.admit(&a, next), None);
        assert!(t.overdue(next).is_empty());
        assert_eq!(
            t.overdue(next + Duration::from_secs(1)),
            ["1 more `rejected disc_speed_cmd` message suppressed (throttled to 20 a second)"]
        );
        assert!(t.overdue(next + Duration::from_secs(3)).is_empty());
        // A steady 20 a second is never throttled.
        let mut t = Throttle::default();
        for k in 0..1000u32 {
            let at = t0 + Duration::from_secs_f64(f64::from(k) / THROTTLE_RATE);
            assert!(t.admit(&a, at).is_some(), "line {k}");
        }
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
