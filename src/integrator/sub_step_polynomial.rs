//! The RK4 sub-step of a linear frozen system as a polynomial in its length τ, for the
//! bisection of event location.
//!
//! Event location takes about 25 RK4 sub-steps from the same start state `x` (with the same
//! start rates `k1`), differing only in their length τ. When the frozen system is linear and
//! time-invariant, `ẋ = A x + f(t)` with `f = c + b_Q Q1 + b_α α` (stick and separated always,
//! slip at constant disc speed; the cases of `step_map`), the classical RK4 sub-step is exactly
//! (in exact arithmetic)
//!
//! ```text
//! x(τ) = x + τ/6 · S,   S = k1 + 2 k2 + 2 k3 + k4
//!      = P0 + τ (P1 + τ (P2 + τ P3))                    (x, k1: fixed per bisection)
//!        + 4 g_m + 2 τ A g_m + τ²/2 A² g_m + g_1       (g = f − c at τ/2 and τ)
//! P0 = k1 + 5 w,  P1 = A (k1 + 2 w),  P2 = A² (k1 + w) / 2,  P3 = A³ k1 / 4,  w = A x + c
//! ```
//!
//! which follows from writing out `k2 = A (x + τ/2 k1) + f_m`, `k3 = A (x + τ/2 k2) + f_m`,
//! `k4 = A (x + τ k3) + f_1`. The vectors are formed once per bisection, so a bisection
//! iteration costs a short Horner evaluation instead of three dependent evaluations of the
//! equations, and its dependency chain is much shorter. `A`, `b_Q`, `b_α` and `c` are not
//! written down by hand: they are the responses of `damped_rates` (the one right-hand side) to
//! unit inputs, as for `step_map`. It agrees with the stage-by-stage sub-step to rounding
//! (unit test below).

use crate::model::equations::{Coefficients, DampedState, damped_rates_with};
use crate::model::{Contact, DriveSample};

/// `a + s b`, component by component.
#[inline(always)]
fn axpy(a: &DampedState, s: f64, b: &DampedState) -> DampedState {
    std::array::from_fn(|i| a[i] + s * b[i])
}

/// The frozen system `ẋ = A x + c + b_Q Q1 + b_α α` of one contact state at one disc speed.
#[derive(Debug, Clone, Copy)]
struct LinearSystem {
    /// `A`, column-major: `a[j] = A e_j`.
    a: [DampedState; 4],
    b_force: DampedState,
    b_acceleration: DampedState,
    constant: DampedState,
}

impl LinearSystem {
    fn new(c: &Coefficients, contact: Contact, speed: f64) -> Self {
        let rates = |x: &DampedState, force: f64, acceleration: f64| {
            let mut d = DriveSample::default();
            d.disc.speed = speed;
            d.disc.acceleration = acceleration;
            d.force = force;
            damped_rates_with::<false>(c, contact, x, &d).state
        };
        let constant = rates(&[0.0; 4], 0.0, 0.0);
        let response = |r: DampedState| axpy(&r, -1.0, &constant);
        Self {
            a: std::array::from_fn(|j| {
                let mut x = [0.0; 4];
                x[j] = 1.0;
                response(rates(&x, 0.0, 0.0))
            }),
            b_force: response(rates(&[0.0; 4], 1.0, 0.0)),
            b_acceleration: response(rates(&[0.0; 4], 0.0, 1.0)),
            constant,
        }
    }

    #[inline(always)]
    fn apply(&self, v: &DampedState) -> DampedState {
        std::array::from_fn(|i| {
            self.a[0][i] * v[0] + self.a[1][i] * v[1] + self.a[2][i] * v[2] + self.a[3][i] * v[3]
        })
    }
}

/// Coefficients of one input's contribution to `S` through the middle stage,
/// `4 b + 2 τ A b + τ²/2 A² b`.
#[derive(Debug, Clone, Copy)]
struct MidInput([DampedState; 3]);

impl MidInput {
    fn new(system: &LinearSystem, b: &DampedState) -> Self {
        let ab = system.apply(b);
        let aab = system.apply(&ab);
        Self([
            b.map(|v| 4.0 * v),
            ab.map(|v| 2.0 * v),
            aab.map(|v| 0.5 * v),
        ])
    }

    #[inline(always)]
    fn at(&self, tau: f64) -> DampedState {
        axpy(&self.0[0], tau, &axpy(&self.0[1], tau, &self.0[2]))
    }
}

/// The RK4 sub-step from one start state as a function of its length (module docs).
#[derive(Debug, Clone, Copy)]
pub(crate) struct SubStepPolynomial {
    x: DampedState,
    p: [DampedState; 4],
    force_mid: MidInput,
    acceleration_mid: MidInput,
    b_force: DampedState,
    b_acceleration: DampedState,
}

impl SubStepPolynomial {
    /// The sub-step from state `x`, whose rates are `k1`, in the frozen contact `contact` at
    /// constant disc speed `speed` (any speed for stick and separated).
    pub(crate) fn new(
        c: &Coefficients,
        contact: Contact,
        speed: f64,
        x: &DampedState,
        k1: &DampedState,
    ) -> Self {
        let system = LinearSystem::new(c, contact, speed);
        let w = axpy(&system.apply(x), 1.0, &system.constant);
        let a_k1 = system.apply(k1);
        let a_w = system.apply(&w);
        let aa_k1 = system.apply(&a_k1);
        let p = [
            axpy(k1, 5.0, &w),
            axpy(&a_k1, 2.0, &a_w),
            system.apply(&axpy(&a_k1, 1.0, &a_w)).map(|v| 0.5 * v),
            system.apply(&aa_k1).map(|v| 0.25 * v),
        ];
        Self {
            x: *x,
            p,
            force_mid: MidInput::new(&system, &system.b_force),
            acceleration_mid: MidInput::new(&system, &system.b_acceleration),
            b_force: system.b_force,
            b_acceleration: system.b_acceleration,
        }
    }

    /// The state after the sub-step of length `tau`, with drive `dm` at its middle and `d1`
    /// at its end.
    #[inline(always)]
    pub(crate) fn state(&self, tau: f64, dm: &DriveSample, d1: &DriveSample) -> DampedState {
        let p = &self.p;
        let mut s = axpy(&p[0], tau, &axpy(&p[1], tau, &axpy(&p[2], tau, &p[3])));
        s = axpy(&s, dm.force, &self.force_mid.at(tau));
        s = axpy(&s, d1.force, &self.b_force);
        if dm.disc.acceleration != 0.0 || d1.disc.acceleration != 0.0 {
            s = axpy(&s, dm.disc.acceleration, &self.acceleration_mid.at(tau));
            s = axpy(&s, d1.disc.acceleration, &self.b_acceleration);
        }
        axpy(&self.x, tau / 6.0, &s)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Parameters;
    use crate::integrator::rk4::damped_step;
    use crate::model::equations::damped_rates;

    use crate::integrator::step_map::input as drive;

    /// The polynomial and the stage-by-stage sub-step agree to rounding, in every contact
    /// state, for sub-steps from the whole step down to the event tolerance.
    #[test]
    fn polynomial_equals_stage_by_stage_sub_step() {
        let p = Parameters::default();
        let c = Coefficients::from(&p.model());
        let w = 600.0;
        let x = [1.2e-3, -0.7, 3e-4, 0.25];
        for contact in [
            Contact::Stick { offset: 2e-4 },
            Contact::Separated,
            Contact::Slip { direction: 1.0 },
            Contact::Slip { direction: -1.0 },
        ] {
            for alpha in [0.0, 150.0] {
                let k1 = damped_rates(&c, contact, &x, &drive(w, alpha, 350.0));
                let poly = SubStepPolynomial::new(&c, contact, w, &x, &k1.state);
                for tau in [2e-5, 1.3e-5, 7e-6, 1e-9, 1e-12] {
                    let dm = drive(w, alpha * 0.9, 350.0 + 2e6 * tau);
                    let d1 = drive(w, alpha * 0.8, 350.0 + 4e6 * tau);
                    let staged = damped_step(&c, contact, &x, &k1, &dm, &d1, tau).state;
                    let poly = poly.state(tau, &dm, &d1);
                    for i in 0..4 {
                        let scale = x[i].abs().max(staged[i].abs());
                        assert!(
                            (poly[i] - staged[i]).abs() < 1e-14 * scale,
                            "{contact:?} alpha {alpha} tau {tau:e} component {i}: \
                             polynomial {} vs staged {}",
                            poly[i],
                            staged[i]
                        );
                    }
                }
            }
        }
    }
}
