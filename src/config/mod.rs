//! Parameters: typed structures with nested groups whose dotted names (`blade.mass`, ...) are
//! the ROS 2 parameter names and the YAML keys. Names, defaults, units, allowed ranges and
//! descriptions come from one table per set (`define_parameters!`): the simulation's
//! [`Parameters`] here, the shells' settings in `settings`. Lookup, setting, validation and
//! the parameters file are written once, for any set ([`ParameterSet`]).
//!
//! Data flow: YAML file / `name:=value` overrides -> a [`ParameterSet`] (the shells read files
//! into `settings::Configuration`, which holds the [`Parameters`]) -> [`ParameterSet::validate`]
//! -> [`Parameters::model`], [`Parameters::drive`], [`Parameters::integration`] for the core.

mod error;
mod spec;
mod value;
pub mod yaml;

pub use error::{ConfigError, ConfigErrors, MAX_LISTED_ERRORS};
pub use spec::{Param, ParamInfo, ParamSpec, Rule, TextRule};
pub use value::{
    DiscProfile, Mismatch, ParamType, SHOWN_CHARS, Value, cut, shown, shown_name, shown_number,
};
pub use yaml::MAX_PARAMETERS_FILE_BYTES;

use crate::integrator::IntegrationSettings;
use crate::model::bladed_disc::{BladedDisc, Contacts};
use crate::model::{BladeDamper, DiscMotion, Drive, Excitation, Jenkins, Oscillator, PhaseForm};

/// Largest `h ω_max` accepted: RK4 is stable up to 2.83 on the imaginary axis, but its phase
/// and amplitude errors grow as `(h ω)^4`, so the step must resolve the stiffest mode well.
pub const MAX_STEP_TIMES_STIFFEST_FREQUENCY: f64 = 0.5;

/// Defines a parameter set: a struct per group (fields with their docs, units and defaults),
/// the set's struct `$root` holding the groups, and its table `$table` (name, description,
/// unit, type, rule, whether live, accessors). Used here for the physics ([`Parameters`]) and
/// by the shells for their settings (`settings::Settings`).
macro_rules! define_parameters {
    (
        $(#[doc = $rdoc:literal])*
        $root:ident, $table:ident;
        $(
            $(#[doc = $gdoc:literal])*
            $group:ident ($prefix:literal) : $gty:ident {
                $(
                    $(#[doc = $doc:literal])+
                    $field:ident : $fty:ty = $default:expr, unit $unit:literal, $rule:expr, live $live:expr;
                )+
            }
        )+
    ) => {
        $(
            $(#[doc = $gdoc])*
            #[derive(Debug, Clone, PartialEq)]
            pub struct $gty {
                $(
                    $(#[doc = $doc])+
                    #[doc = concat!("\n\nUnit: ", $unit, ". Default: `", stringify!($default), "`.")]
                    pub $field: $fty,
                )+
            }

            impl Default for $gty {
                fn default() -> Self {
                    Self { $($field: $default,)+ }
                }
            }
        )+

        $(#[doc = $rdoc])*
        #[derive(Debug, Clone, PartialEq, Default)]
        pub struct $root {
            $(
                $(#[doc = $gdoc])*
                pub $group: $gty,
            )+
        }

        #[doc = concat!("The table of every parameter of [`", stringify!($root), "`]: name, unit, description, rule, accessors.")]
        pub static $table: &[$crate::config::ParamSpec<$root>] = &[
            $($(
                $crate::config::ParamSpec {
                    info: $crate::config::ParamInfo {
                        name: concat!($prefix, stringify!($field)),
                        description: concat!($($doc),+),
                        unit: $unit,
                        type_name: <$fty as $crate::config::ParamType>::TYPE_NAME,
                        rule: $rule,
                        live: $live,
                    },
                    get: |p: &$root| $crate::config::ParamType::to_value(&p.$group.$field),
                    set: |p: &mut $root, v: &$crate::config::Value| {
                        p.$group.$field = <$fty as $crate::config::ParamType>::from_value(v)?;
                        Ok(())
                    },
                },
            )+)+
        ];
    };
}
pub(crate) use define_parameters;

define_parameters! {
    /// The simulation's parameters: the physics (blade, damper, contact, disc, excitation), the
    /// integrator, the run and the mistuning, grouped as in the YAML file and the ROS 2
    /// parameter names. The shells' settings (the node's pacing and rates, batching, recording,
    /// access control) are `settings::Settings`; a parameters file holds both
    /// (`settings::Configuration`).
    Parameters, PARAMETERS;
    /// The blade's first bending mode in y (paper Section 2, Table 1).
    blade("blade."): BladeParams {
        /// Equivalent blade mass m1 (Table 1).
        mass: f64 = 0.5, unit "kg", Rule::PositiveAtMost(MAX_MASS), live true;
        /// Blade vibrational stiffness k1 (Table 1).
        stiffness: f64 = 4.0e5, unit "N/m", Rule::PositiveAtMost(MAX_STIFFNESS), live true;
        /// Blade linear damping coefficient c1 (Table 1).
        damping: f64 = 1.0, unit "N s/m", Rule::Within(0.0, MAX_DAMPING), live true;
        /// Rotation radius of the platform l1 (Table 1, eq. 4).
        radius: f64 = 0.01, unit "m", Rule::Within(0.0, MAX_RADIUS), live true;
    }
    /// The damper on its elastic beam (paper Section 2, Tables 1 and 5).
    damper("damper."): DamperParams {
        /// Total equivalent mass of damper and elastic beam m2 (Table 5).
        equivalent_mass: f64 = 0.059, unit "kg", Rule::PositiveAtMost(MAX_MASS), live true;
        /// Damper mass m3 that presses on the platform (eq. 5, Table 5); must be < m2.
        mass: f64 = 0.05, unit "kg", Rule::PositiveAtMost(MAX_MASS), live true;
        /// Damper vibrational stiffness k2 (Table 5).
        stiffness: f64 = 8.0e5, unit "N/m", Rule::PositiveAtMost(MAX_STIFFNESS), live true;
        /// Damper linear damping coefficient c2 (Table 1).
        damping: f64 = 1.0, unit "N s/m", Rule::Within(0.0, MAX_DAMPING), live true;
        /// Rotation radius of the damper l2 (Table 1, eq. 4 and 6).
        radius: f64 = 0.01, unit "m", Rule::Within(0.0, MAX_RADIUS), live true;
    }
    /// The friction contact between damper and platform (eq. 5-7, Fig. 4).
    contact("contact."): ContactParams {
        /// Contact stiffness kd of the Jenkins element (Table 1, eq. 7).
        stiffness: f64 = 1.0e6, unit "N/m", Rule::PositiveAtMost(MAX_STIFFNESS), live true;
        /// Coefficient of kinetic friction mu (Table 1).
        friction_coefficient: f64 = 0.2, unit "-", Rule::Within(0.0, MAX_FRICTION_COEFFICIENT), live true;
        /// Include the Coriolis force in the normal load, N = m3 (l2 w^2 - 2 w v2) (eq. 5-6); false gives N = m3 l2 w^2.
        coriolis: bool = true, unit "-", Rule::Any, live true;
    }
    /// The disc's rotation (paper Section 3).
    disc("disc."): DiscParams {
        /// Speed profile from t = 0: `spin_up` (the paper's cosine spin-up) or `constant`.
        profile: DiscProfile = DiscProfile::SpinUp, unit "-", Rule::Any, live false;
        /// Working angular speed w0 (Table 1).
        speed: f64 = 600.0, unit "rad/s", Rule::NonNegative, live false;
        /// Duration of the spin-up from rest to w0 (the paper's 3 s, Section 3).
        spin_up_time: f64 = 3.0, unit "s", Rule::PositiveAtMost(MAX_RAMP_TIME), live false;
        /// Duration of a commanded speed change (same cosine-shaped acceleration).
        ramp_time: f64 = 1.0, unit "s", Rule::PositiveAtMost(MAX_RAMP_TIME), live true;
        /// Highest speed accepted, for w0 and for speed commands.
        max_speed: f64 = 3000.0, unit "rad/s", Rule::PositiveAtMost(MAX_DISC_SPEED), live false;
        /// Blades on the disc N, each damper between blade j and blade j+1 (docs/disc.md); 1 is the paper's single sector (one blade, one damper), which every shell runs; the disc (N >= 2) runs in `blade_sim disc` and on the node (disc_state, disc_state_batch).
        blades: i64 = 1, unit "-", Rule::IntegerWithin(1, MAX_BLADES as i64), live false;
        /// Blade-to-blade coupling stiffness through the disc kc (the disc only).
        coupling_stiffness: f64 = 0.0, unit "N/m", Rule::Within(0.0, MAX_STIFFNESS), live false;
        /// The blades' deviations delta_j, blade j's stiffness k1 (1 + delta_j)^2, one per blade (disc.blades of them), each in [-0.5, 0.5]; empty (the default) draws them from mistuning.scatter and mistuning.seed (the disc only).
        stiffness_deviations: Vec<f64> = Vec::new(), unit "-", Rule::Any, live false;
    }
    /// The aerodynamic excitation Q1 on the blade (Table 1).
    excitation("excitation."): ExcitationParams {
        /// Excitation amplitude F0 (Tables 4-6).
        amplitude: f64 = 400.0, unit "N", Rule::Within(0.0, MAX_AMPLITUDE), live true;
        /// Phase form: `paper` for Q1 = F0 sin(EO w(t) t) (Table 1, literal), `integrated` for Q1 = F0 sin(EO theta(t)), theta = integral of w.
        phase: PhaseForm = PhaseForm::Paper, unit "-", Rule::Any, live true;
        /// Engine order EO: excitations per revolution.
        engine_order: f64 = 1.0, unit "-", Rule::Positive, live true;
        /// Nodal diameter n of the forcing on the disc, blade j at phase 2 pi n j / N (0: every blade in phase); -1 takes EO mod N, the pattern an integer engine order makes (the disc only).
        nodal_diameter: i64 = -1, unit "-", Rule::IntegerWithin(-1, MAX_BLADES as i64 - 1), live false;
    }
    /// The integrator (Section 3: fourth-order Runge-Kutta).
    integration("integration."): IntegrationParams {
        /// Fixed RK4 time step h; the default comes from the convergence study (docs/model.md).
        step: f64 = 2.0e-5, unit "s", Rule::Within(MIN_STEP, f64::INFINITY), live false;
        /// Width to which contact transitions are located by bisection.
        event_tolerance: f64 = 1.0e-12, unit "s", Rule::Positive, live false;
        /// Keep every n-th step in the output (1 = every step).
        output_every: i64 = 1, unit "-", Rule::IntegerAtLeast(1), live false;
        /// Keep the energy account (input work, dissipation by c1, c2 and friction) and report the energy balance; slower, as it integrates stage by stage.
        energy_account: bool = false, unit "-", Rule::Any, live false;
    }
    /// The run.
    simulation("simulation."): SimulationParams {
        /// Simulated duration of a `blade_sim run`.
        duration: f64 = 10.0, unit "s", Rule::Positive, live false;
        /// Also integrate the undamped blade (the baseline of the reduction rates).
        baseline: bool = true, unit "-", Rule::Any, live false;
    }
    /// Mistuning of a blade on a bladed disc: its properties scattered from a seed, so that every blade of a fleet differs and every run of one blade is the same.
    mistuning("mistuning."): MistuningParams {
        /// Standard deviation sigma of the blades' relative deviations delta = sigma z (z standard normal clipped to [-3, 3]; 0: tuned): a blade's stiffness is k1 (1 + delta)^2, its natural frequency sqrt(k1/m1) (1 + delta). On a fleet node (`mistuning.blade`) its contact stiffness kd and friction coefficient mu are also scaled, each by 1 + sigma z of its own; on the disc (`disc.blades` >= 2) each blade j draws delta_j as fleet blade j does, shifted to zero mean.
        scatter: f64 = 0.0, unit "-", Rule::NonNegative, live false;
        /// Seed of the scatter; with `mistuning.blade` it fixes the blade's properties on any machine, and the disc's blades' likewise.
        seed: i64 = 0, unit "-", Rule::IntegerAtLeast(0), live false;
        /// Index of this blade on the disc (0, 1, ...).
        blade: i64 = 0, unit "-", Rule::IntegerAtLeast(0), live false;
    }
}

/// Most blades on a disc (`disc.blades`): the largest turbomachinery stages have around a
/// hundred and fifty; the full mistuned modal problem is 2N × 2N.
pub const MAX_BLADES: usize = 1024;

/// Largest `disc.max_speed` (rad/s): about 950 000 rpm, beyond any turbomachine.
pub const MAX_DISC_SPEED: f64 = 1e5;

/// Largest `excitation.amplitude` (N).
pub const MAX_AMPLITUDE: f64 = 1e6;

/// Largest mass (`blade.mass`, `damper.equivalent_mass`, `damper.mass`; kg): 100 t, beyond any
/// blade or damper (the paper's are 0.5 kg and 59 g); a heavy damper is how a model grounds it
/// (the Coulomb oscillator of tests/physics.rs takes 10 t).
pub const MAX_MASS: f64 = 1e5;

/// Largest stiffness (`blade.stiffness`, `damper.stiffness`, `contact.stiffness`; N/m): a
/// thousand times the stiffest steel contact of a blade root (about 1e9 N/m); the paper's are
/// 4e5 to 1e6 N/m.
pub const MAX_STIFFNESS: f64 = 1e12;

/// Largest linear damping (`blade.damping`, `damper.damping`; N s/m): 16 times the critical
/// damping 2 sqrt(k m) = 6.3e8 N s/m of the stiffest and heaviest oscillator the bounds allow;
/// the paper's is 1 N s/m.
pub const MAX_DAMPING: f64 = 1e10;

/// Largest rotation radius (`blade.radius`, `damper.radius`; m): the largest turbine discs are
/// under 2 m in radius; the paper's is 0.01 m. With `disc.max_speed` it bounds the centrifugal
/// acceleration l w^2, and with the mass the normal load (`damper.radius:=1e300` ran to N =
/// 1.8e304 N).
pub const MAX_RADIUS: f64 = 10.0;

/// Largest `contact.friction_coefficient`: material pairs stay below a few; values up to this
/// keep the contact stuck whatever the load, which is how a model takes the stuck limit (the
/// linear limits of tests/analysis.rs take 1e6).
pub const MAX_FRICTION_COEFFICIENT: f64 = 1e6;

/// Longest spin-up or commanded speed change (`disc.spin_up_time`, `disc.ramp_time`; s): a
/// little over a day; the paper's spin-up takes 3 s.
pub const MAX_RAMP_TIME: f64 = 1e5;

/// Smallest `integration.step` (s): 20 000 times finer than the default, which converged.
pub const MIN_STEP: f64 = 1e-9;

/// Smallest `integration.event_tolerance` as a share of `integration.step`: a bisection halves
/// the step at most 40 times, and its bracket stays thousands of float spacings wide.
pub const MIN_EVENT_TOLERANCE_PER_STEP: f64 = 1e-12;

/// Fewest integration steps in a speed change (`disc.ramp_time`, `disc.spin_up_time`, a
/// commanded ramp): a shorter ramp's acceleration is not resolved by the step.
pub const MIN_RAMP_STEPS: f64 = 10.0;

/// Largest `EO ω h`: the step samples the excitation at least twice per period at
/// `disc.max_speed` (Nyquist); above it the sampled excitation is another one (aliased).
pub const MAX_EXCITATION_PHASE_PER_STEP: f64 = std::f64::consts::PI;

/// Most integration steps in `simulation.duration`: 1e11 (about a day at a microsecond each).
pub const MAX_STEPS: f64 = 1e11;

/// Largest `mistuning.scatter`: with z clipped to 3 standard deviations, every deviation stays
/// within ±0.3 (a stiffness factor from 0.49 to 1.69).
pub const MAX_MISTUNING_SCATTER: f64 = 0.1;

/// A set of parameters with a table: the physics ([`Parameters`]), or the physics with the
/// shells' settings (`settings::Configuration`). Lookup, typed setting, validation and the
/// parameters file are written once here.
pub trait ParameterSet: Clone + Default + PartialEq + 'static {
    /// One parameter of the set.
    type Param: Param<Self>;

    /// Every parameter, in the order of the parameters files and the docs' table.
    fn params() -> impl Iterator<Item = Self::Param>;

    /// Pushes a reason for each rule between parameters that `self` breaks (called once every
    /// parameter satisfies its own rule).
    fn check_between(&self, errors: &mut ConfigErrors);

    /// The rules between parameters that [`ParameterSet::check_between`] (and the node's
    /// publishing rules) apply to `name`, in words (empty if none): what ROS 2 calls a
    /// parameter's `additional_constraints`.
    fn constraints(name: &str) -> String;

    /// The parameter named `name`.
    fn spec(name: &str) -> Option<Self::Param> {
        Self::params().find(|s| s.info().name == name)
    }

    /// The closest parameter name to `name`, if it is close enough to be a likely typo.
    fn suggest(name: &str) -> Option<String> {
        // No parameter name is half this long: a longer one is like none of them.
        if name.len() > 128 {
            return None;
        }
        Self::params()
            .map(|s| {
                let n = s.info().name;
                let last = n.rsplit('.').next().unwrap_or(n);
                let score =
                    strsim::jaro_winkler(name, n).max(strsim::jaro_winkler(name, last) - 0.05);
                (score, n)
            })
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .filter(|(score, _)| *score > 0.8)
            .map(|(_, n)| n.to_string())
    }

    /// Value of parameter `name`.
    fn get(&self, name: &str) -> Result<Value, ConfigError> {
        let spec = Self::spec(name).ok_or_else(|| unknown::<Self>(name))?;
        Ok(spec.value_in(self))
    }

    /// Sets parameter `name`, checking type and the parameter's own rule (but not the rules
    /// between parameters: see [`ParameterSet::validate`]).
    fn set(&mut self, name: &str, value: &Value) -> Result<(), ConfigError> {
        let spec = Self::spec(name).ok_or_else(|| unknown::<Self>(name))?;
        spec.check(value)?;
        spec.write(self, value)
            .map_err(|m| m.into_error(name, value, spec.info().type_name))
    }

    /// Sets several parameters at once and validates the result as a whole; on any error
    /// `self` is left unchanged and every error is reported.
    fn with_values<'a>(
        &self,
        values: impl IntoIterator<Item = (&'a str, &'a Value)>,
    ) -> Result<Self, ConfigErrors> {
        let mut next = self.clone();
        let mut errors = ConfigErrors::new();
        for (name, value) in values {
            if errors.is_full() {
                // Past the listed errors only the count is kept: no message or suggestion is
                // built.
                let quiet = Self::spec(name)
                    .is_some_and(|s| s.check(value).is_ok() && s.write(&mut next, value).is_ok());
                if !quiet {
                    errors.count();
                }
            } else if let Err(e) = next.set(name, value) {
                errors.push(e);
            }
        }
        errors.into_result()?;
        next.validate()?;
        Ok(next)
    }

    /// Checks every parameter's rule, then the rules between parameters.
    fn validate(&self) -> Result<(), ConfigErrors> {
        let mut errors = ConfigErrors::new();
        for e in Self::params().filter_map(|s| s.check(&s.value_in(self)).err()) {
            errors.push(e);
        }
        if !errors.is_empty() {
            return Err(errors);
        }
        self.check_between(&mut errors);
        errors.into_result()
    }

    /// Applies a parameters file (text) for node `fqn` on top of `self`, validating the result.
    /// Every error in the file is reported; on error nothing is applied.
    fn with_yaml(&self, text: &str, source_name: &str, fqn: &str) -> Result<Self, ConfigErrors> {
        let pairs = yaml::parse(text, source_name, fqn)?;
        self.with_values(pairs.iter().map(|(n, v)| (n.as_str(), v)))
    }

    /// This set as a ROS 2 parameters file for section `key` (e.g. `/**`).
    fn to_yaml(&self, key: &str) -> String {
        yaml::write(
            key,
            Self::params().map(|s| {
                let i = s.info();
                (i.name, i.unit, i.description, s.value_in(self))
            }),
        )
    }
}

impl ParameterSet for Parameters {
    type Param = &'static ParamSpec<Parameters>;

    fn params() -> impl Iterator<Item = Self::Param> {
        PARAMETERS.iter()
    }

    fn check_between(&self, errors: &mut ConfigErrors) {
        let d = &self.damper;
        if d.mass >= d.equivalent_mass {
            errors.push(invalid(
                "damper.mass",
                d.mass,
                format!(
                    "a damper mass m3 below damper.equivalent_mass m2 = {} kg (m3 is part of m2, eq. 5)",
                    shown_number(d.equivalent_mass)
                ),
            ));
        }
        if self.disc.speed > self.disc.max_speed {
            errors.push(invalid(
                "disc.speed",
                self.disc.speed,
                format!(
                    "at most disc.max_speed = {} rad/s",
                    shown_number(self.disc.max_speed)
                ),
            ));
        }
        // The deviations first: the step's bound below is taken on the disc they make.
        let blades = self.disc.blades.max(1) as usize;
        let errors_before = errors.len();
        let given = &self.disc.stiffness_deviations;
        if !given.is_empty() {
            let shown = Value::DoubleArray(given.clone()).to_string();
            if given.len() != blades {
                errors.push(ConfigError::InvalidParameter {
                    name: "disc.stiffness_deviations".into(),
                    value: shown.clone(),
                    allowed: format!(
                        "one deviation per blade: disc.blades = {blades} numbers ({} given), or [] \
                         to draw them from mistuning.scatter",
                        given.len()
                    ),
                });
            }
            if let Some(d) = given.iter().find(|d| !(d.is_finite() && d.abs() <= 0.5)) {
                errors.push(ConfigError::InvalidParameter {
                    name: "disc.stiffness_deviations".into(),
                    value: shown.clone(),
                    allowed: format!(
                        "finite deviations in [-0.5, 0.5] (k1 (1 + delta)^2 from 0.25 k1 to \
                         2.25 k1); {d:?} is not"
                    ),
                });
            }
            if self.mistuning.scatter != 0.0 {
                errors.push(ConfigError::InvalidParameter {
                    name: "disc.stiffness_deviations".into(),
                    value: shown,
                    allowed: "[] with mistuning.scatter > 0: the deviations are given or \
                              drawn, not both"
                        .into(),
                });
            }
        }
        let deviations_ok = errors.len() == errors_before;
        let w_max = if deviations_ok {
            self.stiffest_frequency()
        } else {
            self.model().stuck_mode_frequencies()[1]
        };
        let h_max = MAX_STEP_TIMES_STIFFEST_FREQUENCY / w_max;
        if self.integration.step > h_max {
            errors.push(invalid(
                "integration.step",
                self.integration.step,
                format!(
                    "at most {h_max:.3e} s: {MAX_STEP_TIMES_STIFFEST_FREQUENCY} / w_max, where \
                     w_max = {w_max:.1} rad/s is the stiffest mode with the contact stuck"
                ),
            ));
        }
        let h = self.integration.step;
        let tol = self.integration.event_tolerance;
        if tol >= h || tol < MIN_EVENT_TOLERANCE_PER_STEP * h {
            errors.push(invalid(
                "integration.event_tolerance",
                tol,
                format!(
                    "at least {MIN_EVENT_TOLERANCE_PER_STEP:e} integration.step = {:e} s (a \
                     narrower bracket is not resolved in floating point) and less than \
                     integration.step = {} s",
                    MIN_EVENT_TOLERANCE_PER_STEP * h,
                    shown_number(h)
                ),
            ));
        }
        let min_ramp = self.min_ramp_time();
        for (name, value) in [
            ("disc.ramp_time", self.disc.ramp_time),
            ("disc.spin_up_time", self.disc.spin_up_time),
        ] {
            if value < min_ramp {
                errors.push(invalid(
                    name,
                    value,
                    format!(
                        "at least {MIN_RAMP_STEPS} integration steps, {min_ramp:e} s (a shorter \
                         speed change is not resolved by the step)"
                    ),
                ));
            }
        }
        let max_eo = self.max_engine_order();
        if self.excitation.engine_order > max_eo {
            errors.push(invalid(
                "excitation.engine_order",
                self.excitation.engine_order,
                format!(
                    "at most {max_eo:.4e}: EO disc.max_speed integration.step <= pi, so that \
                     the step samples the excitation at least twice per period"
                ),
            ));
        }
        if self.disc.blades >= 2 {
            let n = self.disc.blades;
            if self.excitation.nodal_diameter >= n {
                errors.push(invalid(
                    "excitation.nodal_diameter",
                    self.excitation.nodal_diameter as f64,
                    format!(
                        "a nodal diameter from 0 to disc.blades - 1 = {}, or -1",
                        n - 1
                    ),
                ));
            }
            if self.nodal_diameter().is_none() {
                errors.push(invalid(
                    "excitation.nodal_diameter",
                    -1.0,
                    format!(
                        "a nodal diameter from 0 to {}: -1 takes EO mod N, and \
                         excitation.engine_order = {} is not an integer below 1e15",
                        n - 1,
                        shown_number(self.excitation.engine_order)
                    ),
                ));
            }
            if self.integration.energy_account {
                errors.push(ConfigError::InvalidParameter {
                    name: "integration.energy_account".into(),
                    value: "true".into(),
                    allowed: "false with disc.blades >= 2 (the disc keeps no energy account)"
                        .into(),
                });
            }
        }
        if self.simulation.duration > MAX_STEPS * h {
            errors.push(invalid(
                "simulation.duration",
                self.simulation.duration,
                format!(
                    "at most {MAX_STEPS:e} integration steps, {:.4e} s at integration.step = {} s",
                    MAX_STEPS * h,
                    shown_number(h)
                ),
            ));
        }
        // The rate checks depend on the step; with a bad step they would only repeat its error.
        if self.mistuning.scatter > MAX_MISTUNING_SCATTER {
            errors.push(invalid(
                "mistuning.scatter",
                self.mistuning.scatter,
                format!("at most {MAX_MISTUNING_SCATTER} (a relative standard deviation)"),
            ));
        }
        if self.simulation.duration < self.integration.step {
            errors.push(invalid(
                "simulation.duration",
                self.simulation.duration,
                format!(
                    "at least integration.step = {} s",
                    shown_number(self.integration.step)
                ),
            ));
        }
    }

    fn constraints(name: &str) -> String {
        match name {
            "damper.mass" => "must be < damper.equivalent_mass (m3 is part of m2, eq. 5)",
            "damper.equivalent_mass" => "must be > damper.mass (m3 is part of m2, eq. 5)",
            "disc.speed" => "must be <= disc.max_speed",
            "disc.max_speed" => "must be >= disc.speed; excitation.engine_order disc.max_speed integration.step <= pi",
            "integration.step" => {
                return format!(
                    "must be <= {MAX_STEP_TIMES_STIFFEST_FREQUENCY} / w_max, w_max the stiffest mode with the contact stuck; > integration.event_tolerance; <= pi / (excitation.engine_order disc.max_speed)"
                );
            }
            "integration.event_tolerance" => {
                return format!(
                    "must be >= {MIN_EVENT_TOLERANCE_PER_STEP:e} integration.step and < integration.step"
                );
            }
            "disc.ramp_time" | "disc.spin_up_time" => {
                return format!("must be >= {MIN_RAMP_STEPS} integration.step");
            }
            "excitation.engine_order" => {
                "must be <= pi / (disc.max_speed integration.step)"
            }
            "excitation.nodal_diameter" => "must be < disc.blades; -1 needs an integer excitation.engine_order (the disc only)",
            "integration.energy_account" => "must be false with disc.blades >= 2",
            "disc.stiffness_deviations" => "must hold disc.blades numbers in [-0.5, 0.5], or be empty; empty with mistuning.scatter > 0",
            "mistuning.scatter" => {
                return format!("must be <= {MAX_MISTUNING_SCATTER} (a relative standard deviation)");
            }
            "simulation.duration" => {
                return format!("must be >= integration.step and <= {MAX_STEPS:e} integration.step");
            }
            _ => "",
        }
        .to_string()
    }
}

impl Parameters {
    /// The physical model (call after [`ParameterSet::validate`]).
    pub fn model(&self) -> BladeDamper {
        self.model_with(self.mistuning_factors())
    }

    /// The model with mistuning factors `m` (the tuned sector with the default ones).
    fn model_with(&self, m: MistuningFactors) -> BladeDamper {
        let (b, d, c) = (&self.blade, &self.damper, &self.contact);
        BladeDamper {
            blade: Oscillator {
                mass: b.mass,
                stiffness: b.stiffness * m.blade_stiffness,
                damping: b.damping,
                radius: b.radius,
            },
            damper: Oscillator {
                mass: d.equivalent_mass,
                stiffness: d.stiffness,
                damping: d.damping,
                radius: d.radius,
            },
            contact_mass: d.mass,
            contact: Jenkins {
                stiffness: c.stiffness * m.contact_stiffness,
                friction_coefficient: c.friction_coefficient * m.friction_coefficient,
            },
            coriolis: c.coriolis,
        }
    }

    /// The factors this blade's mistuning applies (all 1 when `mistuning.scatter` is 0).
    pub fn mistuning_factors(&self) -> MistuningFactors {
        let [k1, kd, mu] = self.deviations_of(self.mistuning.blade);
        MistuningFactors {
            blade_stiffness: (1.0 + k1).powi(2),
            contact_stiffness: 1.0 + kd,
            friction_coefficient: 1.0 + mu,
        }
    }

    /// The deviations σ z blade `blade` of `mistuning.seed` draws, for k1 (as (1 + δ)²), kd and
    /// μ in that order (z standard normal clipped to ±3); all 0 when the scatter is.
    fn deviations_of(&self, blade: i64) -> [f64; 3] {
        self.sample_draws(blade, 0)
    }

    /// The draws σ z of blade `blade` in mistuning sample `sample` of `mistuning.seed` (z
    /// standard normal clipped to ±3), for k1, kd and μ; sample 0 is the disc's and the
    /// fleet's own mistuning.
    fn sample_draws(&self, blade: i64, sample: u64) -> [f64; 3] {
        let m = &self.mistuning;
        if m.scatter == 0.0 {
            return [0.0; 3];
        }
        // One stream per (seed, blade, sample): ChaCha8 is specified, so the scatter is the
        // same on every platform and version of this program.
        use rand::SeedableRng;
        use rand_distr::Distribution;
        let mut seed = [0u8; 32];
        seed[..8].copy_from_slice(&m.seed.to_le_bytes());
        seed[8..16].copy_from_slice(&blade.to_le_bytes());
        seed[16..24].copy_from_slice(&sample.to_le_bytes());
        let mut rng = rand_chacha::ChaCha8Rng::from_seed(seed);
        std::array::from_fn(|_| {
            let z: f64 = rand_distr::StandardNormal.sample(&mut rng);
            m.scatter * z.clamp(-3.0, 3.0)
        })
    }

    /// The blades' deviations δ_j of the bladed disc (`disc.blades` of them): blade j's
    /// stiffness is k1 (1 + δ_j)². `disc.stiffness_deviations` as given, or drawn from `mistuning.seed` as the fleet's blade j draws
    /// its own (the same stream, σ = `mistuning.scatter`, clipped to 3σ), then shifted to zero
    /// mean; all zero when the scatter is.
    pub fn stiffness_deviations(&self) -> Vec<f64> {
        if !self.disc.stiffness_deviations.is_empty() {
            return self.disc.stiffness_deviations.clone();
        }
        self.sample_deviations(0)
    }

    /// The blades' deviations δ_j of mistuning sample `sample` (a Monte Carlo study's,
    /// `analysis::mistuning`): blade j draws σ z from its own stream of (`mistuning.seed`, j,
    /// `sample`), clipped to 3σ, and the draws are shifted to zero mean, so that each sample is
    /// reproducible alone. Sample 0 is the disc's own ([`Parameters::stiffness_deviations`]
    /// without a list); `disc.stiffness_deviations` is not used.
    pub fn sample_deviations(&self, sample: u64) -> Vec<f64> {
        let n = self.disc.blades.max(1) as usize;
        let mut d: Vec<f64> = (0..n)
            .map(|j| self.sample_draws(j as i64, sample)[0])
            .collect();
        let mean = d.iter().sum::<f64>() / n as f64;
        d.iter_mut().for_each(|x| *x -= mean);
        d
    }

    /// Whether these parameters are a bladed disc (`disc.blades` ≥ 2), not the paper's single
    /// sector.
    pub fn bladed_disc_on(&self) -> bool {
        self.disc.blades >= 2
    }

    /// The bladed disc of `disc.blades` sectors: the tuned sector (no per-blade factors of the
    /// fleet's `mistuning.blade`), `disc.coupling_stiffness`, and the blades' stiffnesses from
    /// [`Parameters::stiffness_deviations`].
    pub fn bladed_disc(&self) -> BladedDisc {
        let sector = self.model_with(MistuningFactors::default());
        let k1 = sector.blade.stiffness;
        BladedDisc {
            sector,
            coupling_stiffness: self.disc.coupling_stiffness,
            blade_stiffness: self
                .stiffness_deviations()
                .iter()
                .map(|d| k1 * (1.0 + d).powi(2))
                .collect(),
        }
    }

    /// The forcing's nodal diameter on the disc: `excitation.nodal_diameter`, or with -1 the
    /// engine order's, EO mod N (`None` when EO is not an integer then).
    pub fn nodal_diameter(&self) -> Option<usize> {
        let n = self.disc.blades.max(1);
        match self.excitation.nodal_diameter {
            -1 => {
                let eo = self.excitation.engine_order;
                (eo.fract() == 0.0 && eo < 1e15).then(|| (eo as i64).rem_euclid(n) as usize)
            }
            d => Some(d.rem_euclid(n) as usize),
        }
    }

    /// The disc motion and excitation from t = 0.
    pub fn drive(&self) -> Drive {
        let disc = match self.disc.profile {
            DiscProfile::SpinUp => DiscMotion::spin_up(self.disc.speed, self.disc.spin_up_time),
            DiscProfile::Constant => DiscMotion::constant(self.disc.speed),
        };
        Drive {
            disc,
            excitation: self.excitation(),
        }
    }

    /// The excitation.
    pub fn excitation(&self) -> Excitation {
        Excitation {
            amplitude: self.excitation.amplitude,
            engine_order: self.excitation.engine_order,
            phase_form: self.excitation.phase,
        }
    }

    /// Integrator settings.
    pub fn integration(&self) -> IntegrationSettings {
        IntegrationSettings {
            step: self.integration.step,
            event_tolerance: self.integration.event_tolerance,
            energy_account: self.integration.energy_account,
        }
    }

    /// The stiffest mode with the contacts stuck (rad/s), which bounds the step: the single
    /// blade's, or on the disc (`disc.blades` >= 2) the tuned disc's of the stiffest blade over
    /// every nodal diameter (stiffening a blade raises every frequency, so this bounds the
    /// mistuned disc's too).
    pub fn stiffest_frequency(&self) -> f64 {
        let single = self.model().stuck_mode_frequencies()[1];
        if self.disc.blades < 2 && self.disc.stiffness_deviations.is_empty() {
            return single;
        }
        let disc = self.bladed_disc();
        let mut stiffest = disc.sector;
        stiffest.blade.stiffness = disc.blade_stiffness.iter().copied().fold(0.0, f64::max);
        let tuned = BladedDisc::tuned(stiffest, disc.blades(), disc.coupling_stiffness);
        tuned
            .nodal_diameters()
            .map(|n| tuned.sector_modes(n, Contacts::Stuck)[1])
            .fold(single, f64::max)
    }

    /// Shortest speed change the step resolves: [`MIN_RAMP_STEPS`] steps (s).
    pub fn min_ramp_time(&self) -> f64 {
        MIN_RAMP_STEPS * self.integration.step
    }

    /// Largest engine order whose excitation the step samples at least twice per period at
    /// `disc.max_speed` ([`MAX_EXCITATION_PHASE_PER_STEP`]).
    pub fn max_engine_order(&self) -> f64 {
        MAX_EXCITATION_PHASE_PER_STEP / (self.disc.max_speed * self.integration.step)
    }

    /// Number of steps in `simulation.duration` (rounded to the nearest whole step).
    pub fn steps(&self) -> u64 {
        (self.simulation.duration / self.integration.step).round() as u64
    }
}

/// Multipliers of a mistuned blade's properties (see `mistuning.scatter`).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MistuningFactors {
    /// On blade stiffness k1.
    pub blade_stiffness: f64,
    /// On contact stiffness kd.
    pub contact_stiffness: f64,
    /// On friction coefficient mu.
    pub friction_coefficient: f64,
}

impl Default for MistuningFactors {
    fn default() -> Self {
        Self {
            blade_stiffness: 1.0,
            contact_stiffness: 1.0,
            friction_coefficient: 1.0,
        }
    }
}

fn unknown<P: ParameterSet>(name: &str) -> ConfigError {
    ConfigError::UnknownParameter {
        name: name.to_string(),
        suggestion: P::suggest(name),
    }
}

/// Parameter `name` has `value`, where `allowed` is what it may be.
pub fn invalid(name: &str, value: f64, allowed: String) -> ConfigError {
    ConfigError::InvalidParameter {
        name: name.to_string(),
        value: format!("{value:?}"),
        allowed,
    }
}
