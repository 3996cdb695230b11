//! Pacing against the wall clock: when the next step is due at the target real-time factor,
//! overruns, and how far the thread may catch up.

use super::*;

/// The most publication instants the node sends back to back when it is late: half the
/// default subscription depth of 10 (rclpy, rclcpp), so that a subscriber that takes one
/// message per period loses nothing to a catch-up.
pub const MAX_CATCH_UP: u32 = 5;

pub(super) struct Pacing {
    pub(super) factor: f64,
    pub(super) wall_ref: Instant,
    pub(super) sim_ref: f64,
    pub(super) overruns: u64,
}

impl Pacing {
    pub(super) fn new(factor: f64, sim_now: f64) -> Self {
        Self {
            factor,
            wall_ref: Instant::now(),
            sim_ref: sim_now,
            overruns: 0,
        }
    }

    /// Waits until simulated time `t` is due (`period` is the wall time between two
    /// publications); counts a late instant (by more than a period) as an overrun. Late
    /// instants are caught up back to back, but never more than [`MAX_CATCH_UP`] of them: a
    /// longer delay re-anchors the clock (simulated time then trails wall time by it), so that
    /// a stall is not followed by a burst larger than a subscriber's queue.
    pub(super) fn wait_for(&mut self, t: f64, period: Duration) {
        let slack = period;
        if self.factor <= 0.0 {
            return;
        }
        let due =
            self.wall_ref + Duration::from_secs_f64(((t - self.sim_ref) / self.factor).max(0.0));
        let now = Instant::now();
        if now > due {
            let late = now - due;
            if late > slack {
                self.overruns += 1;
            }
            if late > period * MAX_CATCH_UP {
                *self = Self {
                    overruns: self.overruns,
                    ..Self::new(self.factor, t)
                };
            }
            return;
        }
        // Sleep most of the way, then spin the last stretch for a precise instant. A sleep
        // shorter than about 100 µs overshoots by its timer slack, so below a 1 ms publication
        // period the thread spins all the way (a core's worth of CPU, for p99 jitter in µs).
        let spin = if slack < Duration::from_millis(1) {
            Duration::from_millis(1)
        } else {
            Duration::from_micros(150)
        };
        if due - now > spin {
            std::thread::sleep(due - now - spin);
        }
        while Instant::now() < due {
            std::hint::spin_loop();
        }
    }
}
