//! The RK4 step as a precomputed affine map, for steps where the frozen system is linear and
//! time-invariant apart from its forcing.
//!
//! With the contact state frozen, eq. (3) is linear in the state, and the drive enters only
//! through `Q1` and `α` (stick and separated: always; slip: when the disc speed ω is constant
//! over the step, since ω multiplies ẏ2 in the Coriolis term of N). For such a system one
//! classical RK4 step is exactly (in exact arithmetic) an affine map of the state and of the
//! drive at the step's start, middle and end:
//!
//! ```text
//! x(t+h) = Φ x(t) + Σ_{s ∈ start, mid, end} (g_Q(s) Q1(t_s) + g_α(s) α(t_s)) + c
//! ```
//!
//! The map is not derived by hand: its columns are obtained by applying the very same RK4 step
//! (`rk4::damped_step`, on the very same right-hand side) to unit inputs, so there is no second
//! copy of the equations, and a test checks that the map and the stage-by-stage step agree to
//! rounding. The map costs 40 independent multiply-adds instead of four dependent evaluations of
//! the equations, which is what makes a step fast.

use super::rk4::{damped_step, undamped_step};
use crate::model::disc::DiscState;
use crate::model::equations::{Coefficients, DampedState, UndampedState, damped_rates};
use crate::model::{Contact, DriveSample};

/// Drive sample with only the fields the right-hand side reads.
pub(crate) fn input(speed: f64, acceleration: f64, force: f64) -> DriveSample {
    DriveSample {
        time: 0.0,
        disc: DiscState {
            speed,
            acceleration,
            angle: 0.0,
        },
        force,
    }
}

/// One RK4 step of the damped system from `x` with drive `(Q, α)` at start, middle and end.
fn damped_response(
    c: &Coefficients,
    contact: Contact,
    x: &DampedState,
    speed: f64,
    q: [f64; 3],
    a: [f64; 3],
    h: f64,
) -> DampedState {
    let d0 = input(speed, a[0], q[0]);
    let dm = input(speed, a[1], q[1]);
    let d1 = input(speed, a[2], q[2]);
    let k1 = damped_rates(c, contact, x, &d0);
    damped_step(c, contact, x, &k1, &dm, &d1, h).state
}

fn sub(a: &DampedState, b: &DampedState) -> DampedState {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2], a[3] - b[3]]
}

fn unit(i: usize) -> [f64; 3] {
    let mut u = [0.0; 3];
    u[i] = 1.0;
    u
}

/// The affine RK4 step map of the damped system in one frozen contact state (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DampedStepMap {
    /// Φ, column-major: `phi(j)` is the response to state component j.
    phi: [DampedState; 4],
    /// Response to Q1 at start, middle, end.
    g_force: [DampedState; 3],
    /// Response to α at start, middle, end.
    g_acceleration: [DampedState; 3],
    /// Response to nothing (the constant part: slider offset in stick, μ m3 l2 ω² in slip).
    constant: DampedState,
}

impl DampedStepMap {
    /// The map of the step of size `h` in state `contact` at constant disc speed `speed`.
    pub(crate) fn new(c: &Coefficients, contact: Contact, speed: f64, h: f64) -> Self {
        let zero = [0.0; 3];
        let constant = damped_response(c, contact, &[0.0; 4], speed, zero, zero, h);
        let phi = std::array::from_fn(|j| {
            let mut x = [0.0; 4];
            x[j] = 1.0;
            sub(
                &damped_response(c, contact, &x, speed, zero, zero, h),
                &constant,
            )
        });
        let g_force = std::array::from_fn(|s| {
            sub(
                &damped_response(c, contact, &[0.0; 4], speed, unit(s), zero, h),
                &constant,
            )
        });
        let g_acceleration = std::array::from_fn(|s| {
            sub(
                &damped_response(c, contact, &[0.0; 4], speed, zero, unit(s), h),
                &constant,
            )
        });
        Self {
            phi,
            g_force,
            g_acceleration,
            constant,
        }
    }

    /// The state after one step from `x` under drive samples `d0`, `dm`, `d1`.
    ///
    /// Written column by column so that it compiles to packed arithmetic; every component sees
    /// the same operations in the same order as `constant + Φ x + Σ (g_Q Q + g_α α)` written
    /// out per component. The α columns are skipped when α is zero at all three instants (the
    /// disc turning uniformly): adding `g_α · 0` changes nothing.
    #[inline(always)]
    pub(crate) fn apply(&self, x: &DampedState, d: [&DriveSample; 3]) -> DampedState {
        let phi = &self.phi;
        let response = add(
            add(
                add(scale(&phi[0], x[0]), scale(&phi[1], x[1])),
                scale(&phi[2], x[2]),
            ),
            scale(&phi[3], x[3]),
        );
        add_forcing(
            add(self.constant, response),
            &self.g_force,
            &self.g_acceleration,
            d,
        )
    }
}

#[inline(always)]
fn scale<const N: usize>(v: &[f64; N], a: f64) -> [f64; N] {
    std::array::from_fn(|i| v[i] * a)
}

#[inline(always)]
fn add<const N: usize>(a: [f64; N], b: [f64; N]) -> [f64; N] {
    std::array::from_fn(|i| a[i] + b[i])
}

/// `out` plus the responses to Q1 and α at the three stage times; the α columns are skipped
/// when α is zero throughout (uniform rotation), which leaves the sum bit for bit the same.
#[inline(always)]
fn add_forcing<const N: usize>(
    mut out: [f64; N],
    g_force: &[[f64; N]; 3],
    g_acceleration: &[[f64; N]; 3],
    d: [&DriveSample; 3],
) -> [f64; N] {
    if d.iter().all(|ds| ds.disc.acceleration == 0.0) {
        for (g, ds) in g_force.iter().zip(d) {
            out = add(out, scale(g, ds.force));
        }
    } else {
        for ((g, ga), ds) in g_force.iter().zip(g_acceleration).zip(d) {
            out = add(
                out,
                add(scale(g, ds.force), scale(ga, ds.disc.acceleration)),
            );
        }
    }
    out
}

/// The same for the undamped blade (always linear and time-invariant).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct UndampedStepMap {
    phi: [UndampedState; 2],
    g_force: [UndampedState; 3],
    g_acceleration: [UndampedState; 3],
}

impl UndampedStepMap {
    pub(crate) fn new(c: &Coefficients, h: f64) -> Self {
        let response = |x: UndampedState, q: [f64; 3], a: [f64; 3]| {
            undamped_step(
                c,
                &x,
                &input(0.0, a[0], q[0]),
                &input(0.0, a[1], q[1]),
                &input(0.0, a[2], q[2]),
                h,
            )
        };
        let zero = [0.0; 3];
        Self {
            phi: [
                response([1.0, 0.0], zero, zero),
                response([0.0, 1.0], zero, zero),
            ],
            g_force: std::array::from_fn(|s| response([0.0; 2], unit(s), zero)),
            g_acceleration: std::array::from_fn(|s| response([0.0; 2], zero, unit(s))),
        }
    }

    /// As [`DampedStepMap::apply`].
    #[inline(always)]
    pub(crate) fn apply(&self, x: &UndampedState, d: [&DriveSample; 3]) -> UndampedState {
        let out = add(scale(&self.phi[0], x[0]), scale(&self.phi[1], x[1]));
        add_forcing(out, &self.g_force, &self.g_acceleration, d)
    }
}

/// Step maps for the current model and step size, built when first needed.
#[derive(Debug, Clone, Default)]
pub(crate) struct StepMaps {
    /// Stick with slider offset 0, and the response to a unit offset.
    stick: Option<(DampedStepMap, DampedState)>,
    separated: Option<DampedStepMap>,
    /// Slip in direction −1 and +1, with the disc speed they were built for.
    slip: [Option<(f64, DampedStepMap)>; 2],
}

impl StepMaps {
    /// The map for `contact` at disc speed `speed`, building it if needed; `None` when the
    /// frozen system is not time-invariant over the step (slip while the speed changes).
    #[inline]
    pub(crate) fn get(
        &mut self,
        c: &Coefficients,
        contact: Contact,
        speed: f64,
        speed_constant: bool,
        h: f64,
    ) -> Option<(&DampedStepMap, DampedState)> {
        match contact {
            Contact::Stick { offset } => {
                let (map, per_offset) = self.stick.get_or_insert_with(|| {
                    let map = DampedStepMap::new(c, Contact::Stick { offset: 0.0 }, speed, h);
                    let zero = [0.0; 3];
                    let shifted = damped_response(
                        c,
                        Contact::Stick { offset: 1.0 },
                        &[0.0; 4],
                        speed,
                        zero,
                        zero,
                        h,
                    );
                    (map, sub(&shifted, &map.constant))
                });
                let shift = per_offset.map(|v| v * offset);
                Some((map, shift))
            }
            Contact::Separated => Some((
                self.separated
                    .get_or_insert_with(|| DampedStepMap::new(c, Contact::Separated, speed, h)),
                [0.0; 4],
            )),
            Contact::Slip { direction } => {
                if !speed_constant {
                    return None;
                }
                let slot = &mut self.slip[usize::from(direction > 0.0)];
                if slot.as_ref().is_none_or(|(w, _)| *w != speed) {
                    *slot = Some((speed, DampedStepMap::new(c, contact, speed, h)));
                }
                slot.as_ref().map(|(_, m)| (m, [0.0; 4]))
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Parameters;

    /// The map and the stage-by-stage RK4 step give the same state, in every contact state,
    /// from an arbitrary state under an arbitrary drive.
    #[test]
    fn map_equals_stage_by_stage_step() {
        let p = Parameters::default();
        let c = Coefficients::from(&p.model());
        let (h, w) = (1e-5, 600.0);
        let x = [1.2e-3, -0.7, 3e-4, 0.25];
        let d = [
            input(w, 120.0, 350.0),
            input(w, 80.0, 390.0),
            input(w, 40.0, 399.0),
        ];
        let mut maps = StepMaps::default();
        for contact in [
            Contact::Stick { offset: 2e-4 },
            Contact::Separated,
            Contact::Slip { direction: 1.0 },
            Contact::Slip { direction: -1.0 },
        ] {
            let k1 = damped_rates(&c, contact, &x, &d[0]);
            let direct = damped_step(&c, contact, &x, &k1, &d[1], &d[2], h).state;
            let (map, shift) = maps.get(&c, contact, w, true, h).unwrap();
            let mapped = map.apply(&x, [&d[0], &d[1], &d[2]]);
            for i in 0..4 {
                let scale = direct[i].abs().max(1e-9);
                assert!(
                    (mapped[i] + shift[i] - direct[i]).abs() < 1e-12 * scale,
                    "{contact:?} component {i}: map {} vs step {}",
                    mapped[i] + shift[i],
                    direct[i]
                );
            }
        }
        let u = UndampedStepMap::new(&c, h);
        let direct = undamped_step(&c, &[x[0], x[1]], &d[0], &d[1], &d[2], h);
        let mapped = u.apply(&[x[0], x[1]], [&d[0], &d[1], &d[2]]);
        assert!((mapped[0] - direct[0]).abs() < 1e-12 * direct[0].abs());
        assert!((mapped[1] - direct[1]).abs() < 1e-12 * direct[1].abs());
    }
}
