//! Right-hand sides of the equations of motion, eq. (3) with (4), (5) and (7):
//!
//! ```text
//! m1 (ÿ1 − l1 α) + c1 ẏ1 + k1 y1 = Q1 − f1
//! m2 (ÿ2 − l2 α) + c2 ẏ2 + k2 y2 = f1
//! ```
//!
//! For a frozen contact state (the integrator holds it fixed within a step), and the same for
//! the undamped blade (`f1 = 0`, no damper) that every reduction rate is measured against.
//! Alongside the state rates come the powers whose integrals make the energy balance.

use super::friction::{Contact, ContactKinematics};
use super::normal_load::normal_load_rate;
use super::{BladeDamper, DriveSample, Oscillator};

/// State of the damped system: `[y1, ẏ1, y2, ẏ2]` in [m, m/s, m, m/s].
pub type DampedState = [f64; 4];
/// State of the undamped blade: `[y1, ẏ1]` in [m, m/s].
pub type UndampedState = [f64; 2];

/// Powers (W) whose time integrals are the energy account of the damped system.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Powers {
    /// Power of the excitation and of the tangential inertial forces of the disc's
    /// acceleration: `Q1 ẏ1 + m1 l1 α ẏ1 + m2 l2 α ẏ2`.
    pub input: f64,
    /// Viscous dissipation of the blade `c1 ẏ1²`.
    pub blade_damping: f64,
    /// Viscous dissipation of the damper `c2 ẏ2²`.
    pub damper_damping: f64,
    /// Friction dissipation at the slider `f1 (ẏb − ẏ2)` (non-zero in slip only).
    pub friction: f64,
}

/// Rates of the damped system, with the quantities the contact law needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DampedRates {
    /// d/dt of `[y1, ẏ1, y2, ẏ2]`.
    pub state: DampedState,
    /// Energy flows.
    pub powers: Powers,
    /// Normal load N (N).
    pub normal_load: f64,
    /// dN/dt (N/s).
    pub normal_load_rate: f64,
    /// Friction force f1 (N).
    pub friction_force: f64,
}

/// The constants of eq. (3) in the form the right-hand side uses them (inverse masses
/// instead of divisions, products formed once); derived from a [`BladeDamper`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Coefficients {
    blade: BodyCoefficients,
    damper: BodyCoefficients,
    m3: f64,
    l2: f64,
    coriolis: bool,
    law: crate::model::Jenkins,
}

#[derive(Debug, Clone, Copy, PartialEq)]
struct BodyCoefficients {
    inv_mass: f64,
    stiffness: f64,
    damping: f64,
    radius: f64,
    mass_radius: f64,
}

impl From<&Oscillator> for BodyCoefficients {
    fn from(b: &Oscillator) -> Self {
        Self {
            inv_mass: 1.0 / b.mass,
            stiffness: b.stiffness,
            damping: b.damping,
            radius: b.radius,
            mass_radius: b.mass * b.radius,
        }
    }
}

impl BodyCoefficients {
    #[inline(always)]
    fn acceleration(&self, y: f64, v: f64, force: f64, alpha: f64) -> f64 {
        (force - self.damping * v - self.stiffness * y) * self.inv_mass + self.radius * alpha
    }
}

impl From<&BladeDamper> for Coefficients {
    fn from(m: &BladeDamper) -> Self {
        Self {
            blade: (&m.blade).into(),
            damper: (&m.damper).into(),
            m3: m.contact_mass,
            l2: m.damper.radius,
            coriolis: m.coriolis,
            law: m.contact,
        }
    }
}

/// Rates of the damped system in contact state `contact` at `x` and drive sample `d`.
#[inline(always)]
pub fn damped_rates(
    c: &Coefficients,
    contact: Contact,
    x: &DampedState,
    d: &DriveSample,
) -> DampedRates {
    damped_rates_with::<true>(c, contact, x, d)
}

/// [`damped_rates`], with the powers computed only if `POWERS` (left at zero otherwise). The
/// step loop without an energy account never reads them, and in slip the friction power needs
/// the slider speed, so leaving them out makes a stage evaluation markedly cheaper. The state
/// rates, N, dN/dt and f1 are the same to the last bit either way.
#[inline(always)]
pub fn damped_rates_with<const POWERS: bool>(
    c: &Coefficients,
    contact: Contact,
    x: &DampedState,
    d: &DriveSample,
) -> DampedRates {
    let [y1, v1, y2, v2] = *x;
    let (omega, alpha) = (d.disc.speed, d.disc.acceleration);
    let n = super::normal_load::normal_load(c.m3, c.l2, omega, v2, c.coriolis);
    let f1 = c.law.friction_force(contact, y1, y2, n);
    // f1 enters last: within an RK4 stage it depends on the stage state through N (slip) or
    // y1 − y2 (stick), and the stages form a dependent chain; the rest proceeds in parallel.
    let a1 = c.blade.acceleration(y1, v1, d.force, alpha) - f1 * c.blade.inv_mass;
    let a2 = c.damper.acceleration(y2, v2, 0.0, alpha) + f1 * c.damper.inv_mass;
    // dN/dt only matters in slip (the slider's law and its dissipation).
    let (n_rate, friction) = match contact {
        Contact::Slip { direction } => {
            let n_rate = normal_load_rate(c.m3, c.l2, omega, alpha, v2, a2, c.coriolis);
            let friction = if POWERS {
                let k = ContactKinematics {
                    y1,
                    v1,
                    y2,
                    v2,
                    normal_load: n,
                    normal_load_rate: n_rate,
                };
                f1 * direction * c.law.slider_speed(direction, &k)
            } else {
                0.0
            };
            (n_rate, friction)
        }
        _ => (0.0, 0.0),
    };
    let powers = if POWERS {
        Powers {
            input: d.force * v1 + alpha * (c.blade.mass_radius * v1 + c.damper.mass_radius * v2),
            blade_damping: c.blade.damping * v1 * v1,
            damper_damping: c.damper.damping * v2 * v2,
            friction,
        }
    } else {
        Powers::default()
    };
    DampedRates {
        state: [v1, a1, v2, a2],
        powers,
        normal_load: n,
        normal_load_rate: n_rate,
        friction_force: f1,
    }
}

/// Rates of the undamped blade (`f1 = 0`, eq. 3 first line alone).
#[inline(always)]
pub fn undamped_rates(c: &Coefficients, x: &UndampedState, d: &DriveSample) -> UndampedState {
    [
        x[1],
        c.blade
            .acceleration(x[0], x[1], d.force, d.disc.acceleration),
    ]
}

/// Kinetic plus elastic energy of blade and damper springs (k1, k2) (J).
pub fn mechanical_energy(model: &BladeDamper, x: &DampedState) -> f64 {
    let (b, m) = (&model.blade, &model.damper);
    0.5 * (b.mass * x[1] * x[1]
        + b.stiffness * x[0] * x[0]
        + m.mass * x[3] * x[3]
        + m.stiffness * x[2] * x[2])
}
