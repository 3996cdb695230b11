//! The model's linear limits at constant disc speed, in closed form: the steady response to
//! the excitation `Q1 = F0 sin(Ω t)` (Ω = EO·ω) of
//!
//! ```text
//! m1 ÿ1 + c1 ẏ1 + k1 y1 = Q1 − f1
//! m2 ÿ2 + c2 ẏ2 + k2 y2 = f1
//! ```
//!
//! (eq. 3 with α = 0) when the friction force is linear: the damper **free** (`f1 = 0`: μ = 0,
//! or separated) or **stuck** (`f1 = kd (y1 − y2 − s)`, the slider fixed at `s`, which only
//! shifts the static equilibrium), and of the **undamped** blade alone. These are the
//! references a nonlinear forced response must meet at its limits (μ large, μ = 0), and the
//! undamped baseline of every reduction rate.
//!
//! The steady response is `y = Im(Y e^{iΩt}) = Re(Y) sin Ωt + Im(Y) cos Ωt` with the complex
//! amplitudes `Y = (K − Ω² M + iΩ C)⁻¹ [F0, 0]ᵀ`; `|Y|` is the amplitude (m).

use crate::model::BladeDamper;
pub use rustfft::num_complex::Complex64;

/// How the contact acts in a linear limit.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LinearContact {
    /// No friction force: blade and damper move apart (μ = 0).
    Free,
    /// The slider stuck: the contact spring kd joins blade and damper.
    Stuck,
}

/// Complex amplitudes (m) of the steady response: `y = Re(Y) sin Ωt + Im(Y) cos Ωt`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearResponse {
    /// The blade, y1.
    pub blade: Complex64,
    /// The damper, y2.
    pub damper: Complex64,
}

/// The steady response of blade and damper to `F0 sin(Ω t)` on the blade, with the contact
/// `contact`, at excitation frequency `omega` (rad/s) and amplitude `force` (N).
pub fn linear_response(
    m: &BladeDamper,
    contact: LinearContact,
    omega: f64,
    force: f64,
) -> LinearResponse {
    let kd = match contact {
        LinearContact::Free => 0.0,
        LinearContact::Stuck => m.contact.stiffness,
    };
    // The dynamic stiffness D = K − Ω² M + iΩ C, symmetric: [[a, −kd], [−kd, b]].
    let body = |o: &crate::model::Oscillator| {
        Complex64::new(o.stiffness + kd - omega * omega * o.mass, omega * o.damping)
    };
    let (a, b) = (body(&m.blade), body(&m.damper));
    let det = a * b - kd * kd;
    LinearResponse {
        blade: b * force / det,
        damper: kd * force / det,
    }
}

/// The steady response of the undamped blade alone (the baseline) to `F0 sin(Ω t)`.
pub fn undamped_response(m: &BladeDamper, omega: f64, force: f64) -> Complex64 {
    let o = &m.blade;
    force / Complex64::new(o.stiffness - omega * omega * o.mass, omega * o.damping)
}

/// The complex amplitude at `omega` (rad/s) of a signal sampled every `interval` s from
/// `start_time`, over the whole periods it holds from its end backwards: `Re` the sine part,
/// `Im` the cosine part, as [`LinearResponse`] has them (trapezoidal projection; exact for a
/// pure harmonic up to the sampling of the integrals). `None` if it holds less than a period,
/// or `omega` or `interval` is not a positive number.
pub fn harmonic_amplitude(
    values: &[f64],
    start_time: f64,
    interval: f64,
    omega: f64,
) -> Option<Complex64> {
    let positive = |x: f64| x.is_finite() && x > 0.0;
    if values.is_empty() || !positive(omega) || !positive(interval) {
        return None;
    }
    let period = std::f64::consts::TAU / omega;
    let span = (values.len() - 1) as f64 * interval;
    // A record of exactly whole periods on a grid that divides them (the forced response's
    // steady points) holds them up to rounding: 1e-9 of a period is not lost to it.
    let periods = (span / period + 1e-9).floor();
    if periods.is_nan() || periods < 1.0 {
        return None;
    }
    let samples = (periods * period / interval).round() as usize;
    let first = values.len() - 1 - samples;
    let (mut s, mut c) = (0.0, 0.0);
    for (j, y) in values[first..].iter().enumerate() {
        let t = start_time + (first + j) as f64 * interval;
        let w = if j == 0 || j == samples { 0.5 } else { 1.0 };
        s += w * y * (omega * t).sin();
        c += w * y * (omega * t).cos();
    }
    let scale = 2.0 / samples as f64;
    Some(Complex64::new(s * scale, c * scale))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Parameters;

    /// Free, the blade is the undamped blade and the damper stays at rest; stuck, the static
    /// limit is the springs in series and parallel, and the blade's amplitude peaks at the
    /// stuck system's first natural frequency (from det(K − ω² M) = 0; kd stiffens it above
    /// the blade's own).
    #[test]
    fn the_limits_are_the_springs_they_say() {
        let m = Parameters::default().model();
        for omega in [10.0, 600.0, 894.0, 3000.0] {
            let free = linear_response(&m, LinearContact::Free, omega, 400.0);
            let u = undamped_response(&m, omega, 400.0);
            assert!(
                (free.blade - u).norm() <= 1e-14 * u.norm(),
                "{} against {u}",
                free.blade
            );
            assert_eq!(free.damper, Complex64::new(0.0, 0.0));
        }
        let (k1, k2, kd) = (m.blade.stiffness, m.damper.stiffness, m.contact.stiffness);
        let stuck = linear_response(&m, LinearContact::Stuck, 0.0, 1.0);
        // Statically: y1 = F (k2 + kd) / (k1 k2 + k1 kd + k2 kd), y2 = F kd / (same).
        let d = k1 * k2 + k1 * kd + k2 * kd;
        assert!((stuck.blade.re - (k2 + kd) / d).abs() < 1e-18);
        assert!((stuck.damper.re - kd / d).abs() < 1e-18);
        // The stuck system's first resonance lies between 0 and the blade's own.
        let peak = (1..4000)
            .map(|i| i as f64)
            .max_by(|a, b| {
                let r = |w: f64| {
                    linear_response(&m, LinearContact::Stuck, w, 1.0)
                        .blade
                        .norm()
                };
                r(*a).total_cmp(&r(*b))
            })
            .unwrap();
        let (a, d) = ((k1 + kd) / m.blade.mass, (k2 + kd) / m.damper.mass);
        let coupling = kd * kd / (m.blade.mass * m.damper.mass);
        let first = (0.5 * (a + d - ((a - d).powi(2) + 4.0 * coupling).sqrt())).sqrt();
        assert!(
            first > (k1 / m.blade.mass).sqrt(),
            "kd stiffens the blade's mode"
        );
        assert!(
            (peak - first).abs() < 2.0,
            "peak at {peak} rad/s, ω1 = {first} rad/s"
        );
    }

    /// The projection reads back the amplitude and phase of a sampled harmonic.
    #[test]
    fn the_projection_reads_a_harmonic() {
        let (omega, h) = (900.0, 2e-5);
        let y: Vec<f64> = (0..100_000)
            .map(|i| {
                let t = i as f64 * h;
                3e-4 * (omega * t).sin() - 1e-4 * (omega * t).cos() + 5e-5
            })
            .collect();
        // A constant offset does not enter: the projection is over whole periods.
        let a = harmonic_amplitude(&y, 0.0, h, omega).unwrap();
        assert!(
            (a.re - 3e-4).abs() < 1e-8 && (a.im + 1e-4).abs() < 1e-8,
            "{a}"
        );
        assert!(harmonic_amplitude(&y[..10], 0.0, h, omega).is_none());
        for (values, omega, h) in [
            (&y[..0], 900.0, h),
            (&y[..], f64::NAN, h),
            (&y[..], 900.0, 0.0),
        ] {
            assert!(harmonic_amplitude(values, 0.0, h, omega).is_none());
        }
    }
}
