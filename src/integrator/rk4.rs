//! One classical fourth-order Runge–Kutta step of the damped system in a frozen contact state,
//! carrying the energy integrals along with the same stage weights.

use crate::model::equations::{
    Coefficients, DampedRates, DampedState, Powers, UndampedState, damped_rates_with,
    undamped_rates,
};
use crate::model::{Contact, DriveSample};

/// Result of one RK4 step of the damped system.
#[derive(Debug, Clone, Copy)]
pub(crate) struct DampedStep {
    /// State at the end of the step.
    pub state: DampedState,
    /// Rates at the end of the step (the first stage of the next step).
    pub end_rates: DampedRates,
    /// Energy integrals over the step (J).
    pub work: Powers,
}

#[inline(always)]
pub(super) fn axpy4(x: &DampedState, a: f64, k: &DampedState) -> DampedState {
    [
        x[0] + a * k[0],
        x[1] + a * k[1],
        x[2] + a * k[2],
        x[3] + a * k[3],
    ]
}

#[inline(always)]
fn weighted(h: f64, p: [&Powers; 4]) -> Powers {
    let w = |f: fn(&Powers) -> f64| h / 6.0 * (f(p[0]) + 2.0 * f(p[1]) + 2.0 * f(p[2]) + f(p[3]));
    Powers {
        input: w(|p| p.input),
        blade_damping: w(|p| p.blade_damping),
        damper_damping: w(|p| p.damper_damping),
        friction: w(|p| p.friction),
    }
}

/// RK4 step of size `h` from `x` whose rates at the start are `k1`; `dm` and `d1` are the
/// drive at the middle and the end of the step.
#[inline]
pub(crate) fn damped_step(
    model: &Coefficients,
    contact: Contact,
    x: &DampedState,
    k1: &DampedRates,
    dm: &DriveSample,
    d1: &DriveSample,
    h: f64,
) -> DampedStep {
    damped_step_with::<true>(model, contact, x, k1, dm, d1, h)
}

/// [`damped_step`], with the energy integrals only if `POWERS` (`work` is zero otherwise); the
/// state and the end rates are the same to the last bit either way.
#[inline(always)]
pub(crate) fn damped_step_with<const POWERS: bool>(
    model: &Coefficients,
    contact: Contact,
    x: &DampedState,
    k1: &DampedRates,
    dm: &DriveSample,
    d1: &DriveSample,
    h: f64,
) -> DampedStep {
    let rates =
        |x: &DampedState, d: &DriveSample| damped_rates_with::<POWERS>(model, contact, x, d);
    let k2 = rates(&axpy4(x, h / 2.0, &k1.state), dm);
    let k3 = rates(&axpy4(x, h / 2.0, &k2.state), dm);
    let k4 = rates(&axpy4(x, h, &k3.state), d1);
    let mut state = *x;
    for (i, s) in state.iter_mut().enumerate() {
        *s += h / 6.0 * (k1.state[i] + 2.0 * k2.state[i] + 2.0 * k3.state[i] + k4.state[i]);
    }
    DampedStep {
        state,
        end_rates: rates(&state, d1),
        work: if POWERS {
            weighted(h, [&k1.powers, &k2.powers, &k3.powers, &k4.powers])
        } else {
            Powers::default()
        },
    }
}

/// RK4 step of size `h` for the undamped blade, drive at start, middle and end.
#[inline]
pub(crate) fn undamped_step(
    blade: &Coefficients,
    x: &UndampedState,
    d0: &DriveSample,
    dm: &DriveSample,
    d1: &DriveSample,
    h: f64,
) -> UndampedState {
    let k1 = undamped_rates(blade, x, d0);
    let k2 = undamped_rates(blade, &[x[0] + h / 2.0 * k1[0], x[1] + h / 2.0 * k1[1]], dm);
    let k3 = undamped_rates(blade, &[x[0] + h / 2.0 * k2[0], x[1] + h / 2.0 * k2[1]], dm);
    let k4 = undamped_rates(blade, &[x[0] + h * k3[0], x[1] + h * k3[1]], d1);
    [
        x[0] + h / 6.0 * (k1[0] + 2.0 * k2[0] + 2.0 * k3[0] + k4[0]),
        x[1] + h / 6.0 * (k1[1] + 2.0 * k2[1] + 2.0 * k3[1] + k4[1]),
    ]
}
