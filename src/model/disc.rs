//! Disc motion: angular speed `ω(t)`, acceleration `α(t)` and angle `θ(t)` of the bladed disc.
//!
//! The paper (Section 3) spins the disc up with `α(t) = ω0 [cos(2πt/T_up + π) + 1] / T_up` for
//! `0 ≤ t ≤ T_up` and then turns it uniformly at `ω0`. A commanded speed change generalises this
//! to a *ramp*: starting at time `t_s` with speed `ω_s` and acceleration `α_s`, over `T_r`,
//!
//! ```text
//! α(τ) = α_s (1 + cos(πτ/T_r)) / 2  +  A (1 − cos(2πτ/T_r)) / T_r,    0 ≤ τ = t − t_s ≤ T_r
//! A    = (ω_target − ω_s) − α_s T_r / 2
//! ```
//!
//! The first term fades the acceleration the disc already had smoothly to zero (so a new command
//! during a ramp causes no jump in `α`), the second is the paper's cosine bump sized so that the
//! speed arrives exactly at the target. With `ω_s = α_s = 0` and `T_r = T_up` it is the paper's
//! spin-up. `ω` and `θ` are the closed-form integrals; after the ramp the disc turns uniformly.
//!
//! Position in the data flow: parameters -> [`DiscMotion`] -> drive sample for the integrator.

use std::f64::consts::PI;

/// Speed, acceleration and angle of the disc at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DiscState {
    /// Angular speed ω (rad/s).
    pub speed: f64,
    /// Angular acceleration α = dω/dt (rad/s²).
    pub acceleration: f64,
    /// Angle θ = ∫ω dt since t = 0 (rad).
    pub angle: f64,
}

/// One cosine-shaped speed ramp followed by uniform rotation at its target.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DiscMotion {
    /// Start of the ramp t_s (s).
    start_time: f64,
    /// Ramp duration T_r (s); zero means uniform rotation from `start_time` on.
    ramp_time: f64,
    /// State of the disc at `start_time`.
    start: DiscState,
    /// Amplitude `A` of the cosine bump (rad/s) (see module docs).
    bump: f64,
    /// Target speed reached at `start_time + ramp_time` (rad/s).
    target: f64,
    /// 1 / T_r (1/s) (0 without a ramp), so that evaluation needs no division.
    inv_ramp_time: f64,
    /// Angle at the end of the ramp (rad).
    end_angle: f64,
}

impl DiscMotion {
    /// Uniform rotation at `speed` (rad/s) from t = 0.
    pub fn constant(speed: f64) -> Self {
        Self::ramp(0.0, DiscState::default(), speed, 0.0)
    }

    /// The paper's spin-up from rest to `speed` (rad/s) over `spin_up_time` (s) (Section 3).
    pub fn spin_up(speed: f64, spin_up_time: f64) -> Self {
        Self::ramp(0.0, DiscState::default(), speed, spin_up_time)
    }

    /// A ramp from `start` (taken at `start_time`) to `target` over `ramp_time` (module docs).
    pub fn ramp(start_time: f64, start: DiscState, target: f64, ramp_time: f64) -> Self {
        if ramp_time <= 0.0 {
            return Self {
                start_time,
                ramp_time: 0.0,
                start: DiscState {
                    speed: target,
                    acceleration: 0.0,
                    angle: start.angle,
                },
                bump: 0.0,
                target,
                inv_ramp_time: 0.0,
                end_angle: start.angle,
            };
        }
        let bump = (target - start.speed) - start.acceleration * ramp_time / 2.0;
        let tr = ramp_time;
        Self {
            start_time,
            ramp_time,
            start,
            bump,
            target,
            inv_ramp_time: 1.0 / tr,
            end_angle: start.angle
                + start.speed * tr
                + start.acceleration * (tr * tr / 4.0 + tr * tr / (PI * PI))
                + bump * tr / 2.0,
        }
    }

    /// A new ramp that starts from this motion's state at `time` (speed, acceleration and angle
    /// all continuous) and ends at `target` after `ramp_time`.
    pub fn commanded(&self, time: f64, target: f64, ramp_time: f64) -> Self {
        Self::ramp(time, self.state(time), target, ramp_time)
    }

    /// The speed the disc is heading for (rad/s).
    pub fn target(&self) -> f64 {
        self.target
    }

    /// End of the ramp (s); from then on the disc turns uniformly.
    pub fn ramp_end(&self) -> f64 {
        self.start_time + self.ramp_time
    }

    /// Speed, acceleration and angle at time `t` (s). Before `start_time` the start state is
    /// held (the motion is only ever evaluated forward in time).
    #[inline]
    pub fn state(&self, t: f64) -> DiscState {
        let tau = (t - self.start_time).max(0.0);
        if tau >= self.ramp_time {
            return self.uniform_state(tau);
        }
        let (s1, c1) = (PI * tau * self.inv_ramp_time).sin_cos();
        // Double-angle identities: one sin_cos serves both cosine terms.
        let s2 = 2.0 * s1 * c1;
        let c2 = 2.0 * c1 * c1 - 1.0;
        self.ramp_state(tau, s1, c1, s2, c2)
    }

    /// State during the ramp given `sin/cos(πτ/T_r)` and `sin/cos(2πτ/T_r)`; split out so a
    /// caller that advances these by rotation (the integrator's drive cursor) avoids `sin_cos`.
    #[inline]
    pub(crate) fn ramp_state(&self, tau: f64, s1: f64, c1: f64, s2: f64, c2: f64) -> DiscState {
        const INV_2PI2: f64 = 1.0 / (2.0 * PI * PI);
        const INV_4PI2: f64 = 1.0 / (4.0 * PI * PI);
        let (speed, acceleration) = self.ramp_speed_acceleration(tau, s1, c1, s2, c2);
        let (tr, inv_tr) = (self.ramp_time, self.inv_ramp_time);
        let (a0, a) = (self.start.acceleration, self.bump);
        let angle = self.start.angle
            + self.start.speed * tau
            + a0 * (0.25 * tau * tau + tr * tr * (1.0 - c1) * INV_2PI2)
            + a * (0.5 * tau * tau * inv_tr + tr * (c2 - 1.0) * INV_4PI2);
        DiscState {
            speed,
            acceleration,
            angle,
        }
    }

    /// Speed and acceleration of [`DiscMotion::ramp_state`] alone (the drive cursor needs the
    /// angle only for the integrated excitation phase). The terms of the start acceleration
    /// are skipped when it is zero (a spin-up from rest), which leaves the values unchanged.
    #[inline(always)]
    pub(crate) fn ramp_speed_acceleration(
        &self,
        tau: f64,
        s1: f64,
        c1: f64,
        s2: f64,
        c2: f64,
    ) -> (f64, f64) {
        const INV_2PI: f64 = 1.0 / (2.0 * PI);
        let (tr, inv_tr) = (self.ramp_time, self.inv_ramp_time);
        let a0 = self.start.acceleration;
        let a = self.bump;
        let bump_acceleration = a * (1.0 - c2) * inv_tr;
        let bump_speed = a * (tau * inv_tr - s2 * INV_2PI);
        if a0 == 0.0 {
            return (self.start.speed + bump_speed, bump_acceleration);
        }
        let acceleration = a0 * 0.5 * (1.0 + c1) + bump_acceleration;
        let speed = self.start.speed + a0 * (0.5 * tau + tr * s1 * INV_2PI) + bump_speed;
        (speed, acceleration)
    }

    #[inline]
    fn uniform_state(&self, tau: f64) -> DiscState {
        DiscState {
            speed: self.target,
            acceleration: 0.0,
            angle: self.end_angle + self.target * (tau - self.ramp_time),
        }
    }

    /// Start time of the ramp (s), its length (s) and the inverse of its length (1/s).
    pub(crate) fn ramp_window(&self) -> (f64, f64, f64) {
        (self.start_time, self.ramp_time, self.inv_ramp_time)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ω is the integral of α and θ the integral of ω (Simpson's rule on a fine grid).
    #[test]
    fn speed_and_angle_are_integrals_of_acceleration() {
        let start = DiscState {
            speed: 100.0,
            acceleration: 250.0,
            angle: 3.0,
        };
        let m = DiscMotion::ramp(0.5, start, 700.0, 2.0);
        let (t0, t1, n) = (0.5, 3.5, 30_000);
        let h = (t1 - t0) / n as f64;
        let (mut int_a, mut int_w) = (0.0, 0.0);
        for i in 0..n {
            let a = t0 + i as f64 * h;
            let (sa, sm, sb) = (m.state(a), m.state(a + h / 2.0), m.state(a + h));
            int_a += h / 6.0 * (sa.acceleration + 4.0 * sm.acceleration + sb.acceleration);
            int_w += h / 6.0 * (sa.speed + 4.0 * sm.speed + sb.speed);
        }
        let end = m.state(t1);
        assert!((start.speed + int_a - end.speed).abs() < 1e-9);
        assert!((start.angle + int_w - end.angle).abs() < 1e-8);
        assert_eq!(end.speed, 700.0);
    }

    #[test]
    fn paper_spin_up_matches_section_3_formula() {
        let m = DiscMotion::spin_up(600.0, 3.0);
        for &t in &[0.0, 0.4, 1.5, 2.9, 3.0] {
            let paper = 600.0 * ((2.0 * PI * t / 3.0 + PI).cos() + 1.0) / 3.0;
            assert!((m.state(t).acceleration - paper).abs() < 1e-9, "t = {t}");
        }
        assert!((m.state(1.5).speed - 300.0).abs() < 1e-9);
        assert_eq!(m.state(10.0).speed, 600.0);
    }

    #[test]
    fn command_during_ramp_is_continuous() {
        let m = DiscMotion::spin_up(600.0, 3.0);
        let n = m.commanded(1.0, 200.0, 0.5);
        let (a, b) = (m.state(1.0), n.state(1.0));
        assert!((a.speed - b.speed).abs() < 1e-12);
        assert!((a.acceleration - b.acceleration).abs() < 1e-12);
        assert!((a.angle - b.angle).abs() < 1e-12);
        assert!((n.state(1.5).speed - 200.0).abs() < 1e-9);
        assert!(n.state(1.5).acceleration.abs() < 1e-9);
    }
}
