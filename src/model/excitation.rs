//! Aerodynamic excitation `Q1` on the blade (paper Table 1: `Q1 = F0 sin(ω(t)·t)`).
//!
//! Two phase forms:
//! - [`PhaseForm::Paper`], the paper's literal `Q1 = F0 sin(EO·ω(t)·t)`. It reproduces the
//!   paper, but during spin-up its instantaneous frequency is `EO (ω + α t)`, not `EO ω`: with
//!   the paper's values it sweeps up to about 1.9 ω0 and through the blade's resonance.
//! - [`PhaseForm::Integrated`], the physical `Q1 = F0 sin(EO·θ(t))` with `θ = ∫ω dt`, whose
//!   frequency is `EO ω(t)` at every instant.
//!
//! At uniform speed from t = 0 the two coincide. `EO` is the engine order (default 1).

use super::disc::DiscState;
use std::fmt;

/// How the excitation phase follows the disc (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PhaseForm {
    /// `Q1 = F0 sin(EO ω(t) t)`, the paper's literal form (Table 1).
    Paper,
    /// `Q1 = F0 sin(EO θ(t))`, `θ = ∫ω dt`.
    Integrated,
}

impl PhaseForm {
    /// Names accepted in configuration files and on the command line.
    pub const NAMES: &'static [&'static str] = &["paper", "integrated"];

    /// The configuration name of this form.
    pub fn name(self) -> &'static str {
        match self {
            PhaseForm::Paper => "paper",
            PhaseForm::Integrated => "integrated",
        }
    }

    /// Parses a configuration name.
    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "paper" => Some(PhaseForm::Paper),
            "integrated" => Some(PhaseForm::Integrated),
            _ => None,
        }
    }
}

impl fmt::Display for PhaseForm {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// Harmonic excitation of the blade.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    /// Amplitude F0 (N) (paper Tables 4–6).
    pub amplitude: f64,
    /// Engine order EO (-): excitations per revolution.
    pub engine_order: f64,
    /// Phase form (module docs).
    pub phase_form: PhaseForm,
}

impl Excitation {
    /// Phase ψ of the excitation (rad) at time `t` for disc state `disc`.
    #[inline]
    pub fn phase(&self, t: f64, disc: &DiscState) -> f64 {
        match self.phase_form {
            PhaseForm::Paper => self.engine_order * disc.speed * t,
            PhaseForm::Integrated => self.engine_order * disc.angle,
        }
    }

    /// Force Q1 (N) at time `t`.
    #[inline]
    pub fn force(&self, t: f64, disc: &DiscState) -> f64 {
        self.amplitude * self.phase(t, disc).sin()
    }
}
