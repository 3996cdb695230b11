//! The physics of the paper: a blade and an under-platform damper, two degrees of freedom
//! measured relative to the rotating disc (Section 2), coupled by a Jenkins friction contact.
//!
//! Nothing here knows about ROS, files, threads or clocks: the model is plain data plus pure
//! functions, fed by the integrator (`crate::integrator`) and read by every shell.
//! Position in the data flow: validated parameters -> [`BladeDamper`] + [`Drive`] -> integrator.

pub mod bladed_disc;
pub mod disc;
pub mod equations;
pub mod excitation;
pub mod friction;
pub mod normal_load;

pub use disc::{DiscMotion, DiscState};
pub use excitation::{Excitation, PhaseForm};
pub use friction::{Contact, ContactKind, Jenkins, JenkinsElement, Transition};
pub use normal_load::normal_load;

/// A single-degree-of-freedom body on the disc: the blade (m1, k1, c1, l1) or the damper
/// (m2, k2, c2, l2) of eq. (3).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Oscillator {
    /// Equivalent mass (kg).
    pub mass: f64,
    /// Vibrational stiffness in y (N/m).
    pub stiffness: f64,
    /// Linear (viscous) damping coefficient in y (N s/m).
    pub damping: f64,
    /// Rotation radius l about the disc centre (m) (eq. 4).
    pub radius: f64,
}

/// The blade–damper system of eq. (3)–(7), with validated constants.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BladeDamper {
    /// Blade: m1, k1, c1, l1.
    pub blade: Oscillator,
    /// Damper with its elastic beam: m2 (total equivalent mass), k2, c2, l2.
    pub damper: Oscillator,
    /// Damper mass m3 (kg) that carries the normal load (eq. 5), m3 < m2.
    pub contact_mass: f64,
    /// Friction contact (eq. 7).
    pub contact: Jenkins,
    /// Include the Coriolis term in the normal load (eq. 5–6).
    pub coriolis: bool,
}

/// The angular frequencies (rad/s, ascending) of a mass-normalised stiffness' eigenvalues
/// (rad²/s²; round-off below zero taken as zero).
pub(crate) fn angular_frequencies<'a>(eigenvalues: impl Iterator<Item = &'a f64>) -> Vec<f64> {
    let mut w: Vec<f64> = eigenvalues.map(|l| l.max(0.0).sqrt()).collect();
    w.sort_by(f64::total_cmp);
    w
}

impl BladeDamper {
    /// Normal load N (N) at disc speed `omega` (rad/s) and damper velocity `v2` (m/s).
    #[inline]
    pub fn normal_load(&self, omega: f64, v2: f64) -> f64 {
        normal_load(
            self.contact_mass,
            self.damper.radius,
            omega,
            v2,
            self.coriolis,
        )
    }

    /// Angular frequencies (rad/s) of the two modes with the contact stuck (the stiffest linear
    /// state of the system), lowest first. The integration step is checked against the larger.
    pub fn stuck_mode_frequencies(&self) -> [f64; 2] {
        use nalgebra::{Matrix2, SymmetricEigen};
        let (b, d, kd) = (self.blade, self.damper, self.contact.stiffness);
        // Mass-normalised stiffness M^{-1/2} K M^{-1/2}: symmetric, same eigenvalues as M^{-1}K.
        let (s1, s2) = (b.mass.sqrt(), d.mass.sqrt());
        let k = Matrix2::new(
            (b.stiffness + kd) / b.mass,
            -kd / (s1 * s2),
            -kd / (s1 * s2),
            (d.stiffness + kd) / d.mass,
        );
        let w = angular_frequencies(SymmetricEigen::new(k).eigenvalues.iter());
        [w[0], w[1]]
    }

    /// Natural angular frequency of the blade alone, sqrt(k1/m1) (rad/s).
    pub fn blade_frequency(&self) -> f64 {
        (self.blade.stiffness / self.blade.mass).sqrt()
    }
}

/// What drives the system: the disc's motion and the excitation on the blade. Both are known
/// functions of time only.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Drive {
    /// Disc speed profile.
    pub disc: DiscMotion,
    /// Excitation Q1 on the blade.
    pub excitation: Excitation,
}

/// The drive evaluated at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct DriveSample {
    /// Time t (s).
    pub time: f64,
    /// Disc state at t.
    pub disc: DiscState,
    /// Excitation force Q1 (N).
    pub force: f64,
}

impl Drive {
    /// The drive at time `t` (s).
    #[inline]
    pub fn at(&self, t: f64) -> DriveSample {
        let disc = self.disc.state(t);
        DriveSample {
            time: t,
            disc,
            force: self.excitation.force(t, &disc),
        }
    }
}
