//! Dry friction between platform and damper: the Jenkins element of paper eq. (7) and Fig. 4.
//!
//! A spring of stiffness `kd` joins the platform point (displacement `y1`) to a slider point
//! `yb` that rubs on the damper (displacement `y2`); the friction force is
//! `f1 = kd (y1 − yb)` (eq. 7), entering eq. (3) as `−f1` on the blade and `+f1` on the damper.
//! The slider's position is kept as its offset `p = yb − y2` on the damper. There are three
//! contact states:
//!
//! | state | slider | friction force |
//! |---|---|---|
//! | **stick** | rides with the damper: `p` constant | `f1 = kd (y1 − y2 − p)`, `|f1| ≤ μN` |
//! | **slip** in direction `s = ±1` | slides on the damper, `yb = y1 − s μN/kd` | `f1 = s μ N` (follows N as N changes) |
//! | **separated** | unloaded: `yb = y1` | `f1 = 0` |
//!
//! Transitions (each one located in time by bisection in the integrator):
//! - **stick → slip** when `|kd (y1 − y2 − p)|` would exceed `μN`: either the spring is loaded
//!   further, or `N` falls under the load the spring already carries. The direction is the sign
//!   of `f1` at that instant; `f1` is continuous.
//! - **slip → stick** when the slider stops relative to the damper. In slip the slider moves
//!   at `ẏb = ẏ1 − s μ Ṅ/kd`, so slip continues while `s (ẏb − ẏ2) = s (ẏ1 − ẏ2) − μṄ/kd > 0`
//!   and sticks when this reaches zero; `p` is then frozen at `y1 − s μN/kd − y2`, so `f1` is
//!   continuous. (The paper's Fig. 4 text lets the slider "keep static with point 1" in slip,
//!   which is this law for constant N; with N varying through the Coriolis term, the slider has
//!   to follow N for `|f1| = μN` to hold, and we take that exact kinematics.)
//! - **stick or slip → separated** when `N ≤ 0`; the energy in the spring, `f1²/(2 kd)`, is
//!   released (counted as contact dissipation).
//! - **separated → stick** (re-contact) when `N > 0` again, with the spring unloaded
//!   (`p = y1 − y2`, `f1 = 0`). The paper is silent here; an unloaded spring is the choice that
//!   adds no energy and matches its initial condition `y1 = y2 = yb = 0`.
//!
//! At t = 0 of a spin-up, ω = 0 so `N = 0`: the contact starts separated and closes as soon as
//! the centrifugal load is positive. The paper assumes the contact never separates; it can in
//! the first milliseconds of a spin-up, when ω is tiny and the Coriolis term dominates.
//! Where two conditions trip at once, separation wins over slip. The stick limit carries a
//! relative slack of [`STICK_LIMIT_SLACK`] so that rounding at a slip→stick instant cannot
//! restart the slip at the same instant.

/// Relative slack on the stick limit `μN`: a slip that has just stopped leaves `|f1| = μN` up
/// to rounding, and without this band the rounding alone would restart the slip at once and
/// the two states would trade places forever at one instant. 1e-9 of `μN` moves a transition
/// by far less than the event tolerance.
pub const STICK_LIMIT_SLACK: f64 = 1e-9;

/// Contact state of the Jenkins element, with the data it needs.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Contact {
    /// Slider rides with the damper at offset `offset = yb − y2` (m).
    Stick {
        /// Slider offset on the damper p = yb − y2 (m).
        offset: f64,
    },
    /// Slider slides on the damper; `direction` = +1.0 or −1.0 is the sign of f1.
    Slip {
        /// Sign of the friction force, ±1.
        direction: f64,
    },
    /// No normal load: no friction force.
    Separated,
}

/// The kind of contact state, without its data (for output and counting).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
#[repr(u8)]
pub enum ContactKind {
    /// Slider stuck to the damper.
    Stick = 0,
    /// Slider sliding on the damper.
    Slip = 1,
    /// Contact unloaded (N ≤ 0).
    Separated = 2,
}

impl ContactKind {
    /// Every kind, in the order of its `u8` (the messages' `contact_state`).
    pub const ALL: [ContactKind; 3] = [
        ContactKind::Stick,
        ContactKind::Slip,
        ContactKind::Separated,
    ];

    /// The kinds' names, in the same order.
    pub const NAMES: &'static [&'static str] = &["stick", "slip", "separated"];

    /// Lower-case name used in CSV and JSON output.
    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The kind of that name, if it is one of [`Self::NAMES`].
    pub fn from_name(name: &str) -> Option<Self> {
        Self::NAMES
            .iter()
            .position(|n| *n == name)
            .map(|i| Self::ALL[i])
    }
}

impl Contact {
    /// The kind of this state.
    pub fn kind(&self) -> ContactKind {
        match self {
            Contact::Stick { .. } => ContactKind::Stick,
            Contact::Slip { .. } => ContactKind::Slip,
            Contact::Separated => ContactKind::Separated,
        }
    }
}

/// A change of contact state.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Transition {
    /// Stick → slip.
    StickToSlip,
    /// Slip → stick.
    SlipToStick,
    /// Stick or slip → separated.
    Separation,
    /// Separated → stick, spring unloaded.
    Recontact,
}

/// Contact constants: contact stiffness kd (N/m) and friction coefficient μ (-).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Jenkins {
    /// Contact stiffness kd (N/m) (Table 1).
    pub stiffness: f64,
    /// Coefficient of kinetic friction μ (-) (Table 1).
    pub friction_coefficient: f64,
}

/// Kinematic quantities the contact law reads at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactKinematics {
    /// Blade (platform) displacement y1 (m).
    pub y1: f64,
    /// Blade velocity ẏ1 (m/s).
    pub v1: f64,
    /// Damper displacement y2 (m).
    pub y2: f64,
    /// Damper velocity ẏ2 (m/s).
    pub v2: f64,
    /// Normal load N (N).
    pub normal_load: f64,
    /// Rate of change of the normal load dN/dt (N/s).
    pub normal_load_rate: f64,
}

impl Jenkins {
    /// Friction force f1 (N) on the blade (eq. 7) in state `contact`.
    #[inline]
    pub fn friction_force(&self, contact: Contact, y1: f64, y2: f64, normal_load: f64) -> f64 {
        match contact {
            Contact::Stick { offset } => self.stiffness * (y1 - y2 - offset),
            Contact::Slip { direction } => direction * self.friction_coefficient * normal_load,
            Contact::Separated => 0.0,
        }
    }

    /// The transition that state `contact` must make at kinematics `k`, if any (module docs).
    #[inline]
    pub fn pending_transition(
        &self,
        contact: Contact,
        k: &ContactKinematics,
    ) -> Option<Transition> {
        let n = k.normal_load;
        match contact {
            Contact::Stick { .. } => {
                if n <= 0.0 {
                    Some(Transition::Separation)
                } else if self.friction_force(contact, k.y1, k.y2, n).abs()
                    > self.friction_coefficient * n * (1.0 + STICK_LIMIT_SLACK)
                {
                    Some(Transition::StickToSlip)
                } else {
                    None
                }
            }
            Contact::Slip { direction } => {
                if n <= 0.0 {
                    Some(Transition::Separation)
                } else if self.slider_speed(direction, k) <= 0.0 {
                    Some(Transition::SlipToStick)
                } else {
                    None
                }
            }
            Contact::Separated => (n > 0.0).then_some(Transition::Recontact),
        }
    }

    /// Speed of the slider relative to the damper in the slip direction, `s (ẏb − ẏ2)` (m/s).
    #[inline]
    pub fn slider_speed(&self, direction: f64, k: &ContactKinematics) -> f64 {
        direction * (k.v1 - k.v2) - self.friction_coefficient * k.normal_load_rate / self.stiffness
    }

    /// The state after `transition` from `contact` at kinematics `k`.
    pub fn apply(
        &self,
        contact: Contact,
        transition: Transition,
        k: &ContactKinematics,
    ) -> Contact {
        match transition {
            Transition::Separation => Contact::Separated,
            Transition::Recontact => Contact::Stick {
                offset: k.y1 - k.y2,
            },
            Transition::StickToSlip => {
                let f = self.friction_force(contact, k.y1, k.y2, k.normal_load);
                Contact::Slip {
                    direction: if f >= 0.0 { 1.0 } else { -1.0 },
                }
            }
            Transition::SlipToStick => {
                let direction = match contact {
                    Contact::Slip { direction } => direction,
                    _ => 0.0,
                };
                let yb =
                    k.y1 - direction * self.friction_coefficient * k.normal_load / self.stiffness;
                Contact::Stick { offset: yb - k.y2 }
            }
        }
    }

    /// Energy stored in the contact spring, f1²/(2 kd) (J).
    #[inline]
    pub fn spring_energy(&self, friction_force: f64) -> f64 {
        friction_force * friction_force / (2.0 * self.stiffness)
    }
}

/// The Jenkins element driven by a prescribed relative displacement `x = y1 − y2` at a given
/// normal load: the contact law of this module in displacement-driven form (a return mapping,
/// exact for piecewise-monotone motion between samples). Used to study the element alone, e.g.
/// its hysteresis loop and the energy it dissipates per cycle, `4 μN (X − μN/kd)`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct JenkinsElement {
    law: Jenkins,
    contact: Contact,
}

impl JenkinsElement {
    /// An element at rest with an unloaded spring.
    pub fn new(law: Jenkins) -> Self {
        Self {
            law,
            contact: Contact::Separated,
        }
    }

    /// Moves the element to relative displacement `x` (m) under normal load `normal_load` (N)
    /// and returns the friction force f1 (N).
    pub fn update(&mut self, x: f64, normal_load: f64) -> f64 {
        let k = ContactKinematics {
            y1: x,
            v1: 0.0,
            y2: 0.0,
            v2: 0.0,
            normal_load,
            normal_load_rate: 0.0,
        };
        if normal_load <= 0.0 {
            self.contact = Contact::Separated;
            return 0.0;
        }
        if self.contact == Contact::Separated {
            self.contact = self.law.apply(self.contact, Transition::Recontact, &k);
        }
        let limit = self.law.friction_coefficient * normal_load;
        let offset = match self.contact {
            Contact::Stick { offset } => offset,
            Contact::Slip { direction } => x - direction * limit / self.law.stiffness,
            Contact::Separated => x,
        };
        let trial = self.law.stiffness * (x - offset);
        if trial.abs() > limit {
            let direction = trial.signum();
            self.contact = Contact::Stick {
                offset: x - direction * limit / self.law.stiffness,
            };
            direction * limit
        } else {
            self.contact = Contact::Stick { offset };
            trial
        }
    }
}
