//! The drive (disc and excitation) on the integrator's half-step grid `t_k = k h / 2`.
//!
//! Times come from integer counts, never from summing `h`, so the grid is exact and a run is
//! reproducible bit for bit. The value at the end of a step is the start of the next, so a step
//! needs the drive at two new instants.
//!
//! `sin`/`cos` dominate a plain evaluation of the drive (the excitation phase reaches thousands
//! of radians, where `sin` is slowest). On the grid the phases move by small increments, so the
//! cursor carries `(sin, cos)` of each phase and rotates them by the increment, whose sine and
//! cosine come from short Taylor series (error below 1e-17 for increments up to
//! [`MAX_INCREMENT`]). Every [`RESYNC_EVERY`] instants, and for any larger increment, the
//! values are recomputed exactly, so rounding cannot accumulate: the cursor agrees with
//! [`Drive::at`] to about 1e-13 (tested).

use crate::model::disc::{DiscMotion, DiscState};
use crate::model::{Drive, DriveSample, PhaseForm};
use std::f64::consts::PI;

/// Largest phase increment (rad) handled by the series; larger ones are computed exactly.
pub(crate) const MAX_INCREMENT: f64 = 0.05;
/// Instants between exact recomputations.
pub(crate) const RESYNC_EVERY: u32 = 1024;

/// `(sin x, cos x)` for `|x| ≤ MAX_INCREMENT`, by Taylor series.
#[inline(always)]
fn small_sin_cos(x: f64) -> (f64, f64) {
    // Horner form with reciprocal constants (a division would cost more than the series).
    const S3: f64 = 1.0 / 6.0;
    const S5: f64 = 1.0 / 20.0;
    const S7: f64 = 1.0 / 42.0;
    const C4: f64 = 1.0 / 12.0;
    const C6: f64 = 1.0 / 30.0;
    const C8: f64 = 1.0 / 56.0;
    let x2 = x * x;
    let s = x * (1.0 - x2 * S3 * (1.0 - x2 * S5 * (1.0 - x2 * S7)));
    let c = 1.0 - x2 * 0.5 * (1.0 - x2 * C4 * (1.0 - x2 * C6 * (1.0 - x2 * C8)));
    (s, c)
}

/// `(sin x, cos x)` of a phase increment: by the series when it is small enough, else exactly.
#[inline(always)]
pub(crate) fn increment_sin_cos(x: f64) -> (f64, f64) {
    if x.abs() > MAX_INCREMENT {
        x.sin_cos()
    } else {
        small_sin_cos(x)
    }
}

/// `sin` and `cos` of a phase that is moved forward in small steps.
#[derive(Debug, Clone, Copy)]
struct Rotor {
    phase: f64,
    sin: f64,
    cos: f64,
}

impl Rotor {
    fn exact(phase: f64) -> Self {
        let (sin, cos) = phase.sin_cos();
        Self { phase, sin, cos }
    }

    #[inline(always)]
    fn advance_to(&mut self, phase: f64, resync: bool) {
        let d = phase - self.phase;
        if resync || d.abs() > MAX_INCREMENT {
            *self = Self::exact(phase);
            return;
        }
        let (sd, cd) = small_sin_cos(d);
        self.rotate(phase, sd, cd);
    }

    /// Moves to `phase`, expected to lie `increment` ahead, by the precomputed `(sin, cos)` of
    /// that increment (a phase linear in time on a uniform grid). Anything else (the first
    /// instant of a ramp, say) is computed exactly.
    #[inline(always)]
    fn advance_uniformly(&mut self, phase: f64, increment: &Increment, resync: bool) {
        if resync || (phase - self.phase - increment.angle).abs() > 1e-9 {
            *self = Self::exact(phase);
        } else {
            self.rotate(phase, increment.sin, increment.cos);
        }
    }

    /// `(sin, cos)` of a nearby `phase`, leaving the rotor as it is.
    #[inline(always)]
    fn rotated_to(&self, phase: f64) -> (f64, f64) {
        let d = phase - self.phase;
        if d.abs() > MAX_INCREMENT {
            return phase.sin_cos();
        }
        let (sd, cd) = small_sin_cos(d);
        (self.sin * cd + self.cos * sd, self.cos * cd - self.sin * sd)
    }

    #[inline(always)]
    fn rotate(&mut self, phase: f64, sd: f64, cd: f64) {
        let (s, c) = (self.sin, self.cos);
        self.sin = s * cd + c * sd;
        self.cos = c * cd - s * sd;
        self.phase = phase;
    }
}

/// A fixed phase increment with its sine and cosine.
#[derive(Debug, Clone, Copy)]
struct Increment {
    angle: f64,
    sin: f64,
    cos: f64,
}

impl Increment {
    fn new(angle: f64) -> Self {
        let (sin, cos) = angle.sin_cos();
        Self { angle, sin, cos }
    }
}

#[derive(Debug, Clone)]
pub(crate) struct DriveCursor {
    half_step: f64,
    /// Index k of the current instant on the half-step grid (always even: a step boundary).
    k: u64,
    current: DriveSample,
    /// Phase `π τ / T_r` of the disc's ramp (unused once the ramp is over), and its
    /// increment per half step.
    ramp: Rotor,
    ramp_increment: Increment,
    /// Excitation phase ψ, and its increment per half step once the disc turns uniformly.
    excitation: Rotor,
    uniform_increment: Increment,
    since_resync: u32,
}

impl DriveCursor {
    pub(crate) fn new(drive: &Drive, step: f64) -> Self {
        Self::resume(drive, step, 0)
    }

    /// A cursor at the start of step number `steps`.
    pub(crate) fn resume(drive: &Drive, step: f64, steps: u64) -> Self {
        let half_step = step / 2.0;
        let k = 2 * steps;
        let t = k as f64 * half_step;
        let disc = drive.disc.state(t);
        let (_, _, inv_len) = drive.disc.ramp_window();
        // Both phase forms advance by EO ω0 per second once the speed is constant.
        let uniform_rate = drive.excitation.engine_order * drive.disc.target();
        Self {
            half_step,
            k,
            current: drive.at(t),
            ramp: Rotor::exact(ramp_phase(&drive.disc, t)),
            ramp_increment: Increment::new(PI * half_step * inv_len),
            excitation: Rotor::exact(drive.excitation.phase(t, &disc)),
            uniform_increment: Increment::new(uniform_rate * half_step),
            since_resync: 0,
        }
    }

    /// The drive at the current step boundary.
    #[inline]
    pub(crate) fn sample(&self) -> DriveSample {
        self.current
    }

    /// Moves to the next step boundary; returns the drive at the middle and at the end of the
    /// step just crossed.
    #[inline]
    pub(crate) fn advance(&mut self, drive: &Drive) -> (DriveSample, DriveSample) {
        let mid = self.at_index(drive, self.k + 1);
        self.k += 2;
        // Returned from the local, not read back from `self.current`: the store and a wider
        // reload would miss the store-to-load forwarding and stall.
        let end = self.at_index(drive, self.k);
        self.keep(&end);
        (mid, end)
    }

    /// `self.current = *end`, field by field: a copy of the whole struct compiles to 16-byte
    /// moves out of the 8-byte stores that just wrote `end`, which miss the store-to-load
    /// forwarding and stall (a quarter of a smooth step's time, in a profile). Destructured,
    /// so that a field added to the sample is a compile error here, not a field left behind.
    #[inline(always)]
    fn keep(&mut self, end: &DriveSample) {
        let DriveSample {
            time,
            disc:
                crate::model::DiscState {
                    speed,
                    acceleration,
                    angle,
                },
            force,
        } = *end;
        self.current.time = time;
        self.current.disc.speed = speed;
        self.current.disc.acceleration = acceleration;
        self.current.disc.angle = angle;
        self.current.force = force;
    }

    /// [`DriveCursor::advance`], with the excitation's quadrature `F0 cos ψ` at the middle and
    /// at the end (the bladed disc's blades are excited at phases `ψ + β_j`).
    #[inline]
    pub(crate) fn advance_with_quadrature(
        &mut self,
        drive: &Drive,
    ) -> ((DriveSample, f64), (DriveSample, f64)) {
        let mid = self.at_index(drive, self.k + 1);
        let mid_quadrature = drive.excitation.amplitude * self.excitation.cos;
        self.k += 2;
        let end = self.at_index(drive, self.k);
        self.keep(&end);
        (
            (mid, mid_quadrature),
            (end, drive.excitation.amplitude * self.excitation.cos),
        )
    }

    /// The excitation's quadrature `F0 cos ψ` at the current step boundary.
    #[inline]
    pub(crate) fn quadrature(&self, drive: &Drive) -> f64 {
        drive.excitation.amplitude * self.excitation.cos
    }

    /// The drive at any time `t` near the current instant (within a step or so): the phases
    /// are rotated from the current ones by short series, not recomputed. The integrator's
    /// event location evaluates the drive at many instants inside one step this way.
    #[inline(always)]
    pub(crate) fn near(&self, drive: &Drive, t: f64) -> DriveSample {
        self.near_with_quadrature(drive, t).0
    }

    /// [`DriveCursor::near`], with the excitation's quadrature `F0 cos ψ` at `t`.
    #[inline(always)]
    pub(crate) fn near_with_quadrature(&self, drive: &Drive, t: f64) -> (DriveSample, f64) {
        let (start, len, inv_len) = drive.disc.ramp_window();
        let tau = t - start;
        let disc = if tau >= 0.0 && tau < len {
            let (s1, c1) = self.ramp.rotated_to(PI * tau * inv_len);
            ramp_disc(drive, tau, s1, c1)
        } else {
            drive.disc.state(t)
        };
        let (sin, cos) = self.excitation.rotated_to(drive.excitation.phase(t, &disc));
        (
            DriveSample {
                time: t,
                disc,
                force: drive.excitation.amplitude * sin,
            },
            drive.excitation.amplitude * cos,
        )
    }

    /// `(sin, cos)` of the excitation phase at a time `t` near the current instant and after
    /// the disc's ramp, as [`DriveCursor::near`] computes it.
    #[inline(always)]
    pub(crate) fn uniform_excitation_sin_cos(&self, drive: &Drive, t: f64) -> (f64, f64) {
        let disc = drive.disc.state(t);
        self.excitation.rotated_to(drive.excitation.phase(t, &disc))
    }

    #[inline(always)]
    fn at_index(&mut self, drive: &Drive, k: u64) -> DriveSample {
        // Through i64: the same value for any reachable k, and a single conversion instruction
        // on x86-64 (u64 -> f64 is a sequence of several).
        let t = k as i64 as f64 * self.half_step;
        self.since_resync += 1;
        let resync = self.since_resync >= RESYNC_EVERY;
        if resync {
            self.since_resync = 0;
        }
        let (start, len, inv_len) = drive.disc.ramp_window();
        let tau = t - start;
        if tau >= 0.0 && tau < len {
            self.ramp
                .advance_uniformly(PI * tau * inv_len, &self.ramp_increment, resync);
            let disc = ramp_disc(drive, tau, self.ramp.sin, self.ramp.cos);
            self.excitation
                .advance_to(drive.excitation.phase(t, &disc), resync);
            return DriveSample {
                time: t,
                disc,
                force: drive.excitation.amplitude * self.excitation.sin,
            };
        }
        let disc = drive.disc.state(t);
        let phase = drive.excitation.phase(t, &disc);
        self.excitation
            .advance_uniformly(phase, &self.uniform_increment, resync);
        DriveSample {
            time: t,
            disc,
            force: drive.excitation.amplitude * self.excitation.sin,
        }
    }
}

/// The disc during its ramp from `sin/cos(πτ/T_r)`. The angle is computed only where the
/// excitation phase needs it (the integrated form); nothing else in the step reads it.
#[inline(always)]
fn ramp_disc(drive: &Drive, tau: f64, s1: f64, c1: f64) -> DiscState {
    let (s2, c2) = (2.0 * s1 * c1, 2.0 * c1 * c1 - 1.0);
    match drive.excitation.phase_form {
        PhaseForm::Integrated => drive.disc.ramp_state(tau, s1, c1, s2, c2),
        PhaseForm::Paper => {
            let (speed, acceleration) = drive.disc.ramp_speed_acceleration(tau, s1, c1, s2, c2);
            DiscState {
                speed,
                acceleration,
                angle: f64::NAN,
            }
        }
    }
}

fn ramp_phase(disc: &DiscMotion, t: f64) -> f64 {
    let (start, _, inv_len) = disc.ramp_window();
    PI * (t - start).max(0.0) * inv_len
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::Excitation;

    #[test]
    fn series_matches_libm() {
        for i in -100..=100 {
            let x = MAX_INCREMENT * i as f64 / 100.0;
            let (s, c) = small_sin_cos(x);
            assert!((s - x.sin()).abs() < 1e-17, "{x}");
            assert!((c - x.cos()).abs() < 1e-16, "{x}");
        }
    }

    /// The rotating cursor and direct evaluation agree over a spin-up and steady running,
    /// for both phase forms and a commanded ramp that starts with the disc accelerating.
    #[test]
    fn cursor_agrees_with_direct_evaluation() {
        for phase_form in [PhaseForm::Paper, PhaseForm::Integrated] {
            let drive = Drive {
                disc: DiscMotion::spin_up(600.0, 3.0).commanded(2.0, 900.0, 1.5),
                excitation: Excitation {
                    amplitude: 400.0,
                    engine_order: 3.0,
                    phase_form,
                },
            };
            let h = 1e-5;
            let mut cursor = DriveCursor::new(&drive, h);
            let mut worst: f64 = 0.0;
            for _ in 0..500_000 {
                let (mid, end) = cursor.advance(&drive);
                let inside = cursor.near(&drive, end.time - 0.3 * h);
                for d in [mid, end, inside] {
                    let exact = drive.at(d.time);
                    worst = worst.max((d.force - exact.force).abs() / 400.0);
                    assert!((d.disc.speed - exact.disc.speed).abs() < 1e-9);
                }
            }
            assert!(
                worst < 1e-11,
                "{phase_form}: worst relative force error {worst:e}"
            );
        }
    }
}
