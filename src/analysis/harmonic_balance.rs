//! Multi-harmonic balance (HB) of the model at constant disc speed, with the friction force by
//! alternating frequency–time (AFT), Newton on the harmonic coefficients and pseudo-arclength
//! continuation in frequency.
//!
//! The equations are eq. (3) at constant speed (α = 0):
//!
//! ```text
//! m1 ÿ1 + c1 ẏ1 + k1 y1 = F0 sin(Ω t) − f1
//! m2 ÿ2 + c2 ẏ2 + k2 y2 = f1
//! N = m3 (l2 ω² − 2 ω ẏ2)                      (centrifugal minus Coriolis, eq. 5)
//! ```
//!
//! with Ω = EO·ω. Each displacement is a Fourier series in τ = Ω t up to harmonic H, even and
//! odd harmonics and the mean (Coriolis makes N, and with it f1, carry even harmonics):
//! `y = c0 + Σ_k (c_k cos kτ + s_k sin kτ)`, the coefficients ordered `[c0, c1, s1, …, cH, sH]`,
//! blade first, then damper (`2 (2H + 1)` unknowns, in m).
//!
//! **AFT.** The displacements and the damper's velocity are synthesised at `samples` instants
//! of one period, N(t) follows from ẏ2(t), and the Jenkins element of `model::friction` is
//! stepped through the period with its three states as a return map: separated if `N ≤ 0`
//! (`f1 = 0`; the spring restarts unloaded), otherwise the trial force `f1 + kd Δ(y1 − y2)`,
//! kept if `|trial| ≤ μN` (stick) and clamped to `±μN` if not (slip, following N). Two passes
//! make the loop periodic (a slip or a separation wipes the element's memory; stuck throughout,
//! the slider stays where the first pass put it, which only moves the mean). The force samples
//! are projected back on the harmonics. The Jacobian of the force coefficients is carried
//! through the same passes exactly (stick: `∂f_n = ∂f_{n−1} + kd ∂Δu`; slip: `∂f = ±μ ∂N`;
//! separated: 0), so Newton converges quadratically away from the instants where the state
//! sequence itself changes.
//!
//! **Continuation.** Pseudo-arclength in `(x / x_ref, λ)`, `x_ref = F0/k1` and
//! `Ω = Ω_from + λ (Ω_to − Ω_from)`: a tangent predictor, a corrector on the hyperplane through
//! the predictor orthogonal to the previous tangent, the step adapted to the corrector's
//! iterations and bounded so that the curve stays resolved (λ by at most `1/(points − 1)`, and
//! `x / x_ref` by at most 10 % of `max(|x / x_ref|, 1)` per step). Turning points are passed
//! and marked, as long as the curve runs back less than [`RETRACE`](crate::analysis::continuation::RETRACE) of the range: further
//! back it is taken for running over itself (seen at kinks of the non-smooth curve), and a
//! natural-parameter step from the farthest point goes on, which would also cut off a fold
//! that long (none was met on the paper's blade). After such a step the turning-point rule
//! restarts in the sweep's direction.
//!
//! **Stability indication.** Along a curve that starts stable (far from resonance the response
//! is nearly linear and damped), a Floquet multiplier crosses +1 at each simple turning point,
//! so [`HbSolution::stable`] marks a point stable where the curve runs in the sweep's direction
//! (`dλ/ds > 0`) and unstable between two turning points. This is the saddle-node rule only:
//! a Neimark–Sacker or period-doubling bifurcation does not show in it, and on the paper's
//! blade both occur (`docs/analysis.md`). The Floquet multipliers of
//! [`crate::analysis::forced::floquet`], from the time integration, are what the `frf` command
//! reports; the rule stands in only where they cannot be had.

use crate::analysis::block_cyclic::{BlockCyclic, Bordered};
use crate::analysis::continuation::{Factored, Problem, continuation, dense_factor};
use crate::model::BladeDamper;
use nalgebra::{DMatrix, DVector};
use thiserror::Error;

/// What is swept, and how disc speed and excitation frequency move together.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum SweepKind {
    /// Excitation frequency Ω swept at fixed disc speed (rad/s): the centrifugal load fixed,
    /// EO = Ω/ω a real ratio (a classic FRF).
    Frequency {
        /// Disc speed ω (rad/s).
        disc_speed: f64,
    },
    /// Disc speed swept at a fixed engine order: Ω = EO·ω, so the normal load moves with the
    /// frequency (the Campbell crossing).
    Speed {
        /// Engine order EO (-).
        engine_order: f64,
    },
}

impl SweepKind {
    /// Disc speed ω (rad/s) at excitation frequency `omega` (rad/s).
    pub fn disc_speed(&self, omega: f64) -> f64 {
        match *self {
            SweepKind::Frequency { disc_speed } => disc_speed,
            SweepKind::Speed { engine_order } => omega / engine_order,
        }
    }

    /// Excitation frequency Ω (rad/s) at swept value `x` (Ω itself, or the disc speed).
    pub fn excitation_frequency(&self, x: f64) -> f64 {
        match *self {
            SweepKind::Frequency { .. } => x,
            SweepKind::Speed { engine_order } => engine_order * x,
        }
    }

    /// The swept value (Ω, or the disc speed) at excitation frequency `omega`.
    pub fn swept(&self, omega: f64) -> f64 {
        match *self {
            SweepKind::Frequency { .. } => omega,
            SweepKind::Speed { engine_order } => omega / engine_order,
        }
    }

    /// Checks the kind's own number: a positive disc speed, or a positive engine order.
    pub fn check(&self) -> Result<(), HbError> {
        let (name, value) = match *self {
            SweepKind::Frequency { disc_speed } => ("disc speed (rad/s)", disc_speed),
            SweepKind::Speed { engine_order } => ("engine order", engine_order),
        };
        if value.is_finite() && value > 0.0 {
            Ok(())
        } else {
            Err(HbError::Invalid {
                name,
                value,
                allowed: "a positive number (the forced response runs at a constant, non-zero speed)",
            })
        }
    }

    /// The swept quantity's name as CSV columns and axes have it.
    pub fn swept_name(&self) -> &'static str {
        match self {
            SweepKind::Frequency { .. } => "excitation_frequency_rad_s",
            SweepKind::Speed { .. } => "disc_speed_rad_s",
        }
    }
}

/// Harmonic-balance settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct HbSettings {
    /// Highest harmonic H (≥ 1).
    pub harmonics: usize,
    /// AFT samples per period (> 2H; 0: `max(256, 16H)` rounded up to a power of two).
    pub samples: usize,
    /// Newton stops when the largest residual is below this fraction of F0 (-).
    pub tolerance: f64,
    /// Newton iterations allowed per solve.
    pub max_iterations: usize,
}

/// The default number of harmonics, chosen from the convergence study in `docs/analysis.md`
/// (paper's blade, F0 = 40 N, frequency sweep at 600 rad/s; measured 2026-12-22): doubling H
/// from 32 changes the blade's fundamental by 1.3e-5 at the resonant peak and 1.6e-4 on the
/// steepest flank (from 16 to 32: 9.4e-4 and 7.6e-4), and the time domain agrees with H = 32 to 1.7e-4 (energy per cycle 8.5e-4);
/// with H = 16 it misses by 1.1e-3 (energy 1.5e-3), more than the 1e-3 asked of the
/// cross-check. Odd and even harmonics are both carried.
pub const DEFAULT_HARMONICS: usize = 32;

impl Default for HbSettings {
    fn default() -> Self {
        Self {
            harmonics: DEFAULT_HARMONICS,
            samples: 0,
            tolerance: 1e-8,
            max_iterations: 40,
        }
    }
}

impl HbSettings {
    /// Checks the settings with the problem's excitation amplitude `force` (N) and sweep
    /// `kind`, and returns the AFT samples per period (chosen where `samples` is 0).
    pub fn checked(&self, force: f64, kind: &SweepKind) -> Result<usize, HbError> {
        let h = self.harmonics;
        if h == 0 || h > 256 {
            return Err(HbError::Invalid {
                name: "harmonics",
                value: h as f64,
                allowed: "1 to 256",
            });
        }
        let n = if self.samples == 0 {
            (16 * h).max(256).next_power_of_two()
        } else {
            self.samples
        };
        if n <= 2 * h || n > 1 << 16 {
            return Err(HbError::Invalid {
                name: "samples",
                value: n as f64,
                allowed: "more than 2H and at most 65536 (0 chooses)",
            });
        }
        if !(force.is_finite() && force > 0.0) {
            return Err(HbError::Invalid {
                name: "excitation amplitude (N)",
                value: force,
                allowed: "a positive number",
            });
        }
        kind.check()?;
        if !(self.tolerance.is_finite() && self.tolerance > 0.0) {
            return Err(HbError::Invalid {
                name: "tolerance",
                value: self.tolerance,
                allowed: "a positive number",
            });
        }
        Ok(n)
    }
}

/// Why a harmonic-balance solve or continuation failed.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum HbError {
    /// A setting or problem value is out of range.
    #[error("harmonic balance: {name} = {value}: expected {allowed}")]
    Invalid {
        /// What.
        name: &'static str,
        /// The value given.
        value: f64,
        /// What is allowed.
        allowed: &'static str,
    },
    /// Newton did not converge.
    #[error(
        "harmonic balance: Newton did not converge at Ω = {omega} rad/s in {iterations} \
         iterations (largest residual {residual:.3e} of F0)"
    )]
    NoConvergence {
        /// Excitation frequency (rad/s).
        omega: f64,
        /// Iterations made.
        iterations: usize,
        /// Largest residual reached, relative to F0.
        residual: f64,
    },
    /// The continuation's step fell below its floor before the end of the range.
    #[error(
        "harmonic balance: the continuation stalled at Ω = {omega} rad/s after {points} points \
         (the step fell below its floor; the curve may end, or branch, there)"
    )]
    Stalled {
        /// Last excitation frequency reached (rad/s).
        omega: f64,
        /// Points found.
        points: usize,
    },
}

/// One periodic solution.
#[derive(Debug, Clone, PartialEq)]
pub struct HbSolution {
    /// Excitation frequency Ω (rad/s).
    pub omega: f64,
    /// Disc speed ω (rad/s).
    pub disc_speed: f64,
    /// Harmonic coefficients (m), blade then damper, each `[c0, c1, s1, …, cH, sH]`.
    pub coefficients: DVector<f64>,
    /// Newton iterations of the solve.
    pub iterations: usize,
    /// Largest residual at the solution, relative to F0 (-).
    pub residual: f64,
    /// What the AFT found over the period.
    pub contact: PeriodSummary,
    /// Stability by the turning-point rule (module docs); `None` outside a continuation.
    pub stable: Option<bool>,
}

/// The contact over one period, and the amplitudes.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PeriodSummary {
    /// Half the peak-to-peak blade displacement (m).
    pub y1_peak: f64,
    /// Amplitude of the blade's fundamental (m).
    pub y1_fundamental: f64,
    /// Half the peak-to-peak damper displacement (m).
    pub y2_peak: f64,
    /// Amplitude of the damper's fundamental (m).
    pub y2_fundamental: f64,
    /// Smallest and largest friction force (N).
    pub friction_force: (f64, f64),
    /// Smallest and largest normal load (N).
    pub normal_load: (f64, f64),
    /// Shares of the period in stick, slip and separation (-).
    pub shares: [f64; 3],
    /// Energy dissipated by the contact per period, ∮ f1 d(y1 − y2) (J).
    pub energy_per_cycle: f64,
}

impl HbSolution {
    /// The blade's fundamental as a complex amplitude `Re sin + Im cos`, as
    /// [`crate::analysis::linear::LinearResponse`] has it.
    pub fn blade_fundamental(&self) -> crate::analysis::linear::Complex64 {
        crate::analysis::linear::Complex64::new(self.coefficients[2], self.coefficients[1])
    }

    /// The damper's fundamental, the same way.
    pub fn damper_fundamental(&self) -> crate::analysis::linear::Complex64 {
        let m = self.coefficients.len() / 2;
        crate::analysis::linear::Complex64::new(self.coefficients[m + 2], self.coefficients[m + 1])
    }

    /// The swept value of this point (Ω or disc speed) under `kind`.
    pub fn swept(&self, kind: &SweepKind) -> f64 {
        kind.swept(self.omega)
    }
}

/// The Fourier basis of a balance up to harmonic H at `n` AFT samples per period, its
/// derivative and projections, and a contact's AFT on it: what the single blade's balance and
/// the disc's ([`crate::analysis::disc_balance`]) share.
#[derive(Debug, Clone)]
pub(crate) struct Fourier {
    /// Highest harmonic H.
    pub(crate) h: usize,
    /// Coefficients per displacement, 2H + 1.
    pub(crate) m: usize,
    /// AFT samples per period.
    pub(crate) n: usize,
    /// Synthesis, m × n: column i holds [1, cos τ_i, sin τ_i, …].
    pub(crate) st: DMatrix<f64>,
    /// Its transpose, n × m.
    pub(crate) s: DMatrix<f64>,
    /// d/dτ of the synthesis, n × m.
    pub(crate) sd: DMatrix<f64>,
    /// Its transpose, m × n.
    pub(crate) sdt: DMatrix<f64>,
    /// cos pτ_i and sin pτ_i for p = 0..2H, (2H + 1) × n: the masks' harmonics.
    harm2c: DMatrix<f64>,
    /// The sines.
    harm2s: DMatrix<f64>,
    /// Projection weights per coefficient (1/n for the mean, 2/n otherwise).
    pub(crate) weights: DVector<f64>,
}

/// A Jenkins contact as the AFT steps it: its stiffness and friction coefficient, and its
/// normal load `centrifugal − coriolis ẏ2` at the disc speed of the point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct ContactLaw {
    /// Tangential stiffness (N/m).
    pub(crate) stiffness: f64,
    /// Friction coefficient (-).
    pub(crate) friction: f64,
    /// Centrifugal part of the normal load (N).
    pub(crate) centrifugal: f64,
    /// The Coriolis factor 2 m3 ω (N s/m), 0 where Coriolis is off.
    pub(crate) coriolis: f64,
}

impl ContactLaw {
    /// The single blade's contact at disc speed `w` (rad/s).
    pub(crate) fn of(md: &BladeDamper, w: f64) -> Self {
        let (m3, l2) = (md.contact_mass, md.damper.radius);
        Self {
            stiffness: md.contact.stiffness,
            friction: md.contact.friction_coefficient,
            centrifugal: m3 * l2 * w * w,
            coriolis: if md.coriolis { 2.0 * m3 * w } else { 0.0 },
        }
    }

    /// One of the two half contacts of a disc's damper: half the stiffness and half the
    /// normal load (as μ/2: halving is exact), as the time domain has them.
    pub(crate) fn half(self) -> Self {
        Self {
            stiffness: 0.5 * self.stiffness,
            friction: 0.5 * self.friction,
            ..self
        }
    }
}

impl Fourier {
    /// The basis up to harmonic `h` at `n` samples (checked by the caller: n > 2h).
    pub(crate) fn new(h: usize, n: usize) -> Self {
        let m = 2 * h + 1;
        let mut st = DMatrix::zeros(m, n);
        let mut sdt = DMatrix::zeros(m, n);
        for i in 0..n {
            let tau = std::f64::consts::TAU * i as f64 / n as f64;
            st[(0, i)] = 1.0;
            for k in 1..=h {
                let (sin, cos) = (k as f64 * tau).sin_cos();
                st[(2 * k - 1, i)] = cos;
                st[(2 * k, i)] = sin;
                sdt[(2 * k - 1, i)] = -(k as f64) * sin;
                sdt[(2 * k, i)] = k as f64 * cos;
            }
        }
        let harm2c = DMatrix::from_fn(2 * h + 1, n, |p, i| {
            (std::f64::consts::TAU * (p * i % n) as f64 / n as f64).cos()
        });
        let harm2s = DMatrix::from_fn(2 * h + 1, n, |p, i| {
            (std::f64::consts::TAU * (p * i % n) as f64 / n as f64).sin()
        });
        let mut weights = DVector::from_element(m, 2.0 / n as f64);
        weights[0] = 1.0 / n as f64;
        Self {
            h,
            m,
            n,
            s: st.transpose(),
            harm2c,
            harm2s,
            sd: sdt.transpose(),
            st,
            sdt,
            weights,
        }
    }

    /// `G[i][j] = Σ_n w_n b_i(τ_n) b_j(τ_n)` over the basis `b = [1, cos τ, sin τ, …]`, from
    /// the mask's harmonics up to 2H by the product formulas: O(n H + H²), where the product
    /// `E diag(w) S` would cost O(n H²).
    fn mask_gram(&self, w: &[f64]) -> DMatrix<f64> {
        let h = self.h;
        let wv = nalgebra::DVectorView::from_slice(w, self.n);
        let wc = &self.harm2c * wv;
        let ws = &self.harm2s * wv;
        let cw = |p: i64| wc[p.unsigned_abs() as usize];
        let sw = |p: i64| p.signum() as f64 * ws[p.unsigned_abs() as usize];
        let basis = |i: usize| -> (bool, i64) {
            if i == 0 {
                (true, 0)
            } else {
                (i % 2 == 1, i.div_ceil(2) as i64)
            }
        };
        let m = 2 * h + 1;
        DMatrix::from_fn(m, m, |i, j| {
            let ((ci, a), (cj, b)) = (basis(i), basis(j));
            0.5 * match (ci, cj) {
                (true, true) => cw(a - b) + cw(a + b),
                (false, false) => cw(a - b) - cw(a + b),
                (false, true) => sw(a + b) + sw(a - b),
                (true, false) => sw(a + b) - sw(a - b),
            }
        })
    }

    /// `E diag(w) S` (or `… Sd` if `derivative`) from the mask's Gram matrix.
    fn projected(&self, g: &DMatrix<f64>, derivative: bool) -> DMatrix<f64> {
        let m = self.m;
        let mut p = if derivative {
            let mut q = DMatrix::zeros(m, m);
            for k in 1..=self.h {
                let (c, s) = (2 * k - 1, 2 * k);
                // d/dτ cos kτ = −k sin kτ; d/dτ sin kτ = k cos kτ.
                q.column_mut(c).copy_from(&(g.column(s) * -(k as f64)));
                q.column_mut(s).copy_from(&(g.column(c) * k as f64));
            }
            q
        } else {
            g.clone()
        };
        for (r, w) in self.weights.iter().enumerate() {
            p.row_mut(r).scale_mut(*w);
        }
        p
    }

    /// The dynamic-stiffness block of one body at Ω: per harmonic k,
    /// `[[k − (kΩ)² m, c kΩ], [−c kΩ, k − (kΩ)² m]]` on `(c_k, s_k)`.
    pub(crate) fn linear_block(&self, body: &crate::model::Oscillator, omega: f64) -> DMatrix<f64> {
        let mut l = DMatrix::zeros(self.m, self.m);
        l[(0, 0)] = body.stiffness;
        for k in 1..=self.h {
            let w = k as f64 * omega;
            let d = body.stiffness - w * w * body.mass;
            let (c, s) = (2 * k - 1, 2 * k);
            l[(c, c)] = d;
            l[(s, s)] = d;
            l[(c, s)] = body.damping * w;
            l[(s, c)] = -body.damping * w;
        }
        l
    }

    /// `R(φ)`: the coefficients of `y(τ + φ)` from those of `y(τ)`, per harmonic k the
    /// rotation `c' = c cos kφ + s sin kφ`, `s' = −c sin kφ + s cos kφ` (the mean kept).
    pub(crate) fn shift(&self, phi: f64) -> DMatrix<f64> {
        let mut r = DMatrix::zeros(self.m, self.m);
        r[(0, 0)] = 1.0;
        for k in 1..=self.h {
            let (sin, cos) = (k as f64 * phi).sin_cos();
            let (c, s) = (2 * k - 1, 2 * k);
            r[(c, c)] = cos;
            r[(c, s)] = sin;
            r[(s, c)] = -sin;
            r[(s, s)] = cos;
        }
        r
    }

    /// A displacement of coefficients `c` (m) and its velocity (m/s) at τ = 0, at Ω (rad/s).
    pub(crate) fn at_zero(&self, c: nalgebra::DVectorView<f64>, omega: f64) -> (f64, f64) {
        let y: f64 = (0..self.m).map(|j| c[j] * self.st[(j, 0)]).sum();
        let v: f64 = (0..self.m).map(|j| c[j] * self.sdt[(j, 0)]).sum::<f64>() * omega;
        (y, v)
    }

    /// One contact's friction force over one period by AFT (module docs): the Jenkins element
    /// `law` between a blade of coefficients `x1` and a damper of coefficients `x2` (m), at
    /// Ω = `omega` (rad/s), and the force coefficients' Jacobian with respect to both if asked.
    pub(crate) fn aft(
        &self,
        law: &ContactLaw,
        x1: nalgebra::DVectorView<f64>,
        x2: nalgebra::DVectorView<f64>,
        omega: f64,
        with_jacobian: bool,
    ) -> Aft {
        let (m, n) = (self.m, self.n);
        let (kd, mu) = (law.stiffness, law.friction);
        let (centrifugal, coriolis) = (law.centrifugal, law.coriolis);
        let xu = x1 - x2;
        let u = &self.s * &xu;
        let y1 = &self.s * x1;
        let y2 = &self.s * x2;
        let du = &self.sd * &xu; // d(y1 − y2)/dτ
        let v2 = (&self.sd * x2) * omega;
        // ∂N/∂(damper coefficient j) at sample i = −coriolis Ω sd[i][j].
        let dn_scale = -coriolis * omega;
        let mut forces = vec![0.0; n];
        let mut states = [0usize; 3];
        let mut normal = (f64::INFINITY, f64::NEG_INFINITY);
        // For the Jacobian (module docs): the stick and signed slip masks, and per stick
        // segment the sample before it (its anchor) with the sum of the projection over it.
        let mut first = (0, 0.0);
        let mut stick_mask = vec![0.0; if with_jacobian { n } else { 0 }];
        let mut slip_mask = stick_mask.clone();
        let mut segments: Vec<(Anchor, DVector<f64>)> = Vec::new();
        // Stuck from the very start: the first sample of the first pass anchors it, unloaded.
        let mut anchor = Anchor::Start;
        let (mut f, mut prev) = (0.0, 0usize);
        for pass in 0..2 {
            for i in 0..n {
                let load = centrifugal - coriolis * v2[i];
                let state;
                if load <= 0.0 {
                    f = 0.0;
                    state = 2;
                } else {
                    let trial = f + kd * (u[i] - u[prev]);
                    let limit = mu * load;
                    if trial.abs() <= limit {
                        f = trial;
                        state = 0;
                    } else {
                        f = trial.signum() * limit;
                        state = 1;
                    }
                }
                if pass == 1 {
                    if i == 0 {
                        first = (state, f);
                    }
                    forces[i] = f;
                    states[state] += 1;
                    normal = (normal.0.min(load), normal.1.max(load));
                    if with_jacobian {
                        match state {
                            0 => {
                                stick_mask[i] = kd;
                                let e = self.st.column(i);
                                match segments.iter_mut().find(|(a, _)| *a == anchor) {
                                    Some((_, sum)) => *sum += e,
                                    None => segments.push((anchor, e.into_owned())),
                                }
                            }
                            1 => slip_mask[i] = f.signum() * mu * dn_scale,
                            _ => {}
                        }
                    }
                }
                if state != 0 {
                    anchor = if state == 1 {
                        Anchor::Slip(i, f.signum())
                    } else {
                        Anchor::Separated(i)
                    };
                }
                prev = i;
            }
        }
        let fv = DVector::from_vec(forces);
        let coefficients = (&self.st * &fv).component_mul(&self.weights);
        let jacobian = with_jacobian.then(|| {
            // Stick: ∂f_n = kd [S_n, −S_n] + c, with c = ∂f_b − kd [S_b, −S_b] fixed over the
            // segment after anchor b; slip: ∂f_n = [0, ±μ ∂N/∂x2] = [0, ±μ (−2 m3 ω Ω) Sd_n].
            let g_stick = self.mask_gram(&stick_mask);
            let g_slip = self.mask_gram(&slip_mask);
            let p_stick = self.projected(&g_stick, false);
            let q_slip = self.projected(&g_slip, true);
            let mut j = DMatrix::zeros(m, 2 * m);
            j.view_mut((0, 0), (m, m)).copy_from(&p_stick);
            j.view_mut((0, m), (m, m)).copy_from(&(q_slip - &p_stick));
            for (a, sum) in &segments {
                let e = sum.component_mul(&self.weights);
                let mut c = DVector::zeros(2 * m);
                let b = match *a {
                    Anchor::Start => 0,
                    Anchor::Slip(b, _) | Anchor::Separated(b) => b,
                };
                for r in 0..m {
                    c[r] = -kd * self.st[(r, b)];
                    c[m + r] = kd * self.st[(r, b)];
                }
                if let Anchor::Slip(b, sign) = *a {
                    for r in 0..m {
                        c[m + r] += sign * mu * dn_scale * self.sdt[(r, b)];
                    }
                }
                j.ger(1.0, &e, &c, 1.0);
            }
            j
        });
        let half_range = |v: &DVector<f64>| 0.5 * (v.max() - v.min());
        let fundamental = |x: nalgebra::DVectorView<f64>| x[1].hypot(x[2]);
        let energy = std::f64::consts::TAU / n as f64 * fv.dot(&du);
        let summary = PeriodSummary {
            y1_peak: half_range(&y1),
            y1_fundamental: fundamental(x1),
            y2_peak: half_range(&y2),
            y2_fundamental: fundamental(x2),
            friction_force: (fv.min(), fv.max()),
            normal_load: normal,
            shares: states.map(|c| c as f64 / n as f64),
            energy_per_cycle: energy,
        };
        Aft {
            coefficients,
            jacobian,
            summary,
            first,
        }
    }
}

/// The harmonic-balance problem: model, excitation amplitude, sweep kind and discretisation.
#[derive(Debug, Clone)]
pub struct HarmonicBalance {
    model: BladeDamper,
    force: f64,
    kind: SweepKind,
    settings: HbSettings,
    /// The Fourier basis and its AFT.
    f: Fourier,
    /// Reference displacement F0/k1 (m).
    x_ref: f64,
}

/// The sample a stick segment starts after, which fixes the constant part of its Jacobian.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Anchor {
    /// Stuck since the first sample of the first pass, from an unloaded spring.
    Start,
    /// A slip sample, with the sign of its force.
    Slip(usize, f64),
    /// A separated sample.
    Separated(usize),
}

impl Aft {
    /// The contact's state at τ = 0 as the time integration holds it, where the relative
    /// displacement blade − damper is `u` (m) and the contact's stiffness `stiffness` (N/m): a
    /// stuck contact's slider where the AFT's force puts it.
    pub(crate) fn contact_at_start(&self, u: f64, stiffness: f64) -> crate::model::Contact {
        use crate::model::Contact;
        match self.first {
            (0, f) => Contact::Stick {
                offset: u - f / stiffness,
            },
            (1, f) => Contact::Slip {
                direction: f.signum(),
            },
            _ => Contact::Separated,
        }
    }
}

/// The AFT's outputs at one point.
pub(crate) struct Aft {
    /// Force coefficients (N), length m.
    pub(crate) coefficients: DVector<f64>,
    /// ∂(force coefficients)/∂x, m × 2m, if asked for.
    pub(crate) jacobian: Option<DMatrix<f64>>,
    pub(crate) summary: PeriodSummary,
    /// The contact state (0 stick, 1 slip, 2 separated) and force at τ = 0.
    pub(crate) first: (usize, f64),
}

impl HarmonicBalance {
    /// The problem for `model` under `F0 sin(Ω t)` of amplitude `force` (N), swept as `kind`.
    pub fn new(
        model: BladeDamper,
        force: f64,
        kind: SweepKind,
        settings: HbSettings,
    ) -> Result<Self, HbError> {
        let h = settings.harmonics;
        let n = settings.checked(force, &kind)?;
        Ok(Self {
            x_ref: force / model.blade.stiffness,
            f: Fourier::new(h, n),
            model,
            force,
            kind,
            settings,
        })
    }

    /// The model.
    pub fn model(&self) -> &BladeDamper {
        &self.model
    }

    /// The excitation amplitude F0 (N).
    pub fn force(&self) -> f64 {
        self.force
    }

    /// The sweep kind.
    pub fn kind(&self) -> SweepKind {
        self.kind
    }

    /// AFT samples per period in use.
    pub fn samples(&self) -> usize {
        self.f.n
    }

    /// The harmonics H.
    pub fn harmonics(&self) -> usize {
        self.settings.harmonics
    }

    /// The friction force over one period by AFT (module docs).
    fn aft(&self, x: &DVector<f64>, omega: f64, with_jacobian: bool) -> Aft {
        let m = self.f.m;
        let law = ContactLaw::of(&self.model, self.kind.disc_speed(omega));
        self.f
            .aft(&law, x.rows(0, m), x.rows(m, m), omega, with_jacobian)
    }

    /// The residual (N) of the balance at coefficients `x` (m) and Ω, and its Jacobian
    /// (N/m) if asked for.
    fn residual(
        &self,
        x: &DVector<f64>,
        omega: f64,
        with_jacobian: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>, PeriodSummary) {
        let m = self.f.m;
        let aft = self.aft(x, omega, with_jacobian);
        let (l1, l2) = (
            self.f.linear_block(&self.model.blade, omega),
            self.f.linear_block(&self.model.damper, omega),
        );
        let mut r = DVector::zeros(2 * m);
        r.rows_mut(0, m)
            .copy_from(&(&l1 * x.rows(0, m) + &aft.coefficients));
        r.rows_mut(m, m)
            .copy_from(&(&l2 * x.rows(m, m) - &aft.coefficients));
        r[2] -= self.force; // F0 sin τ on the blade
        let jac = aft.jacobian.map(|jf| {
            let mut j = DMatrix::zeros(2 * m, 2 * m);
            j.view_mut((0, 0), (m, m)).copy_from(&l1);
            j.view_mut((m, m), (m, m)).copy_from(&l2);
            let mut top = j.view_mut((0, 0), (m, 2 * m));
            top += &jf;
            let mut bottom = j.view_mut((m, 0), (m, 2 * m));
            bottom -= &jf;
            j
        });
        (r, jac, aft.summary)
    }

    fn solution(&self, x: DVector<f64>, omega: f64, iterations: usize) -> HbSolution {
        let (r, _, contact) = self.residual(&x, omega, false);
        HbSolution {
            omega,
            disc_speed: self.kind.disc_speed(omega),
            coefficients: x,
            iterations,
            residual: r.amax() / self.force,
            contact,
            stable: None,
        }
    }

    /// The state `[y1, ẏ1, y2, ẏ2]` (m, m/s) and contact state of a solution at t = 0 (phase
    /// zero of the excitation): where a time integration starts to follow the same orbit.
    pub fn start_state(&self, sol: &HbSolution) -> ([f64; 4], crate::model::Contact) {
        let m = self.f.m;
        let x = &sol.coefficients;
        let at = |b: usize| self.f.at_zero(x.rows(b * m, m), sol.omega);
        let ((y1, v1), (y2, v2)) = (at(0), at(1));
        let aft = self.aft(x, sol.omega, false);
        let contact = aft.contact_at_start(y1 - y2, self.model.contact.stiffness);
        ([y1, v1, y2, v2], contact)
    }

    /// The linear response with the damper stuck at Ω, as coefficients: the first guess.
    pub fn stuck_guess(&self, omega: f64) -> DVector<f64> {
        let r = crate::analysis::linear::linear_response(
            &self.model,
            crate::analysis::linear::LinearContact::Stuck,
            omega,
            self.force,
        );
        let mut x = DVector::zeros(2 * self.f.m);
        x[1] = r.blade.im;
        x[2] = r.blade.re;
        x[self.f.m + 1] = r.damper.im;
        x[self.f.m + 2] = r.damper.re;
        x
    }

    /// The periodic solution at Ω (rad/s) by Newton from `guess` (coefficients, m; the stuck
    /// linear response if `None`).
    pub fn solve(&self, omega: f64, guess: Option<&DVector<f64>>) -> Result<HbSolution, HbError> {
        newton(self, omega, guess)
    }

    /// Pseudo-arclength continuation from Ω = `from` to `to` (rad/s; either order), with steps
    /// bounded so that at least `points` points resolve the range (module docs). The points in
    /// order along the curve, each with its stability indication.
    pub fn continuation(
        &self,
        from: f64,
        to: f64,
        points: usize,
    ) -> Result<Vec<HbSolution>, HbError> {
        continue_balance(self, from, to, points)
    }
}

impl Balance for HarmonicBalance {
    type Solution = HbSolution;

    fn unknowns(&self) -> usize {
        2 * self.f.m
    }

    fn force(&self) -> f64 {
        self.force
    }

    fn scale(&self) -> f64 {
        self.x_ref
    }

    fn settings(&self) -> &HbSettings {
        &self.settings
    }

    fn residual(
        &self,
        x: &DVector<f64>,
        omega: f64,
        jacobian: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>) {
        let (r, j, _) = HarmonicBalance::residual(self, x, omega, jacobian);
        (r, j)
    }

    fn start(&self, omega: f64) -> DVector<f64> {
        self.stuck_guess(omega)
    }

    fn solution(&self, x: DVector<f64>, omega: f64, iterations: usize) -> HbSolution {
        HarmonicBalance::solution(self, x, omega, iterations)
    }

    fn unknowns_of(&self, s: &HbSolution) -> DVector<f64> {
        s.coefficients.clone()
    }

    fn iterations(s: &HbSolution) -> usize {
        s.iterations
    }

    fn mark(s: &mut HbSolution, forwards: bool) {
        s.stable = Some(forwards);
    }
}

/// A harmonic balance at constant speed, the single blade's or the disc's: what Newton
/// ([`newton`]) and the continuation in frequency ([`continue_balance`]) need of it.
pub(crate) trait Balance {
    /// A solved point.
    type Solution;
    /// Number of unknown coefficients.
    fn unknowns(&self) -> usize;
    /// The excitation amplitude F0 (N), the residuals' scale.
    fn force(&self) -> f64;
    /// The coefficients' scale F0/k1 (m).
    fn scale(&self) -> f64;
    /// Harmonics, tolerance and iterations.
    fn settings(&self) -> &HbSettings;
    /// The residual (N) at coefficients `x` (m) and Ω (rad/s), and its Jacobian (N/m).
    fn residual(
        &self,
        x: &DVector<f64>,
        omega: f64,
        jacobian: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>);
    /// The number of blocks where the Jacobian is periodic block tridiagonal (the disc's full
    /// annulus, [`crate::analysis::block_cyclic`]), `None` where it is solved dense.
    fn blocks(&self) -> Option<usize> {
        None
    }
    /// The first guess at Ω: the stuck linear response.
    fn start(&self, omega: f64) -> DVector<f64>;
    /// The point at coefficients `x` found in `iterations`.
    fn solution(&self, x: DVector<f64>, omega: f64, iterations: usize) -> Self::Solution;
    /// A point's unknowns (m): its coefficients, as this problem solves for them.
    fn unknowns_of(&self, s: &Self::Solution) -> DVector<f64>;
    /// Its Newton iterations.
    fn iterations(s: &Self::Solution) -> usize;
    /// Marks its stability by the turning-point rule.
    fn mark(s: &mut Self::Solution, forwards: bool);
}

/// The periodic solution of `b` at Ω (rad/s) by damped Newton from `guess` (m; the problem's
/// stuck start if `None`), to residuals below the tolerance of F0.
pub(crate) fn newton<B: Balance>(
    b: &B,
    omega: f64,
    guess: Option<&DVector<f64>>,
) -> Result<B::Solution, HbError> {
    if !(omega.is_finite() && omega > 0.0) {
        return Err(HbError::Invalid {
            name: "excitation frequency (rad/s)",
            value: omega,
            allowed: "a positive number",
        });
    }
    let settings = *b.settings();
    let mut x = guess.cloned().unwrap_or_else(|| b.start(omega));
    let mut best = f64::INFINITY;
    for it in 0..settings.max_iterations {
        let (r, j) = b.residual(&x, omega, true);
        let res = r.amax() / b.force();
        best = best.min(res);
        if res < settings.tolerance {
            return Ok(b.solution(x, omega, it));
        }
        let dx = j.and_then(|j| match b.blocks() {
            Some(blocks) => BlockCyclic::factor(&j, blocks).and_then(|f| f.solve(&r)),
            None => j.lu().solve(&r),
        });
        let Some(dx) = dx else {
            break;
        };
        // Damped step: halve while the residual grows (the force is only piecewise smooth).
        let mut step = 1.0;
        loop {
            let trial = &x - &dx * step;
            let (rt, _) = b.residual(&trial, omega, false);
            let finite = rt.iter().all(|v| v.is_finite());
            if finite && (rt.amax() < r.amax() || step < 1e-3) {
                x = trial;
                break;
            }
            if step < 1e-3 {
                return Err(HbError::NoConvergence {
                    omega,
                    iterations: it + 1,
                    residual: best,
                });
            }
            step *= 0.5;
        }
    }
    Err(HbError::NoConvergence {
        omega,
        iterations: settings.max_iterations,
        residual: best,
    })
}

/// Pseudo-arclength continuation of `b` from Ω = `from` to `to` (rad/s; either order) with at
/// least `points` points (module docs).
pub(crate) fn continue_balance<B: Balance>(
    b: &B,
    from: f64,
    to: f64,
    points: usize,
) -> Result<Vec<B::Solution>, HbError> {
    if !(2..=100_000).contains(&points) {
        return Err(HbError::Invalid {
            name: "points",
            value: points as f64,
            allowed: "2 to 100000",
        });
    }
    for (name, v) in [("from (rad/s)", from), ("to (rad/s)", to)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(HbError::Invalid {
                name,
                value: v,
                allowed: "a positive number",
            });
        }
    }
    if from == to {
        return Err(HbError::Invalid {
            name: "to (rad/s)",
            value: to,
            allowed: "a frequency other than from",
        });
    }
    let sweep = Sweep {
        hb: b,
        from,
        span: to - from,
        to,
    };
    continuation(&sweep, points, b.settings().tolerance)
}

/// A frequency sweep of a [`Balance`] as a continuation problem: unknowns `x / x_ref`,
/// residuals relative to F0, `Ω = from + λ (to − from)` (`to` exactly at the end).
struct Sweep<'a, B> {
    hb: &'a B,
    from: f64,
    span: f64,
    to: f64,
}

impl<B> Sweep<'_, B> {
    fn omega(&self, lambda: f64) -> f64 {
        self.from + lambda * self.span
    }
}

impl<B: Balance> Problem for Sweep<'_, B> {
    type Point = B::Solution;
    type Error = HbError;

    fn unknowns(&self) -> usize {
        self.hb.unknowns()
    }

    fn residual(
        &self,
        z: &DVector<f64>,
        lambda: f64,
        jacobian: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>) {
        let (hb, m2, scale) = (self.hb, self.hb.unknowns(), self.hb.scale());
        let x = z * scale;
        let (r, j) = hb.residual(&x, self.omega(lambda), jacobian);
        let r = r / hb.force();
        let j = j.map(|j| {
            let mut full = DMatrix::zeros(m2, m2 + 1);
            full.view_mut((0, 0), (m2, m2))
                .copy_from(&(j * (scale / hb.force())));
            // ∂R/∂λ by a difference (the AFT's dependence on Ω is through ẏ2 and ω).
            let dl = 1e-7;
            let (r2, _) = hb.residual(&x, self.omega(lambda + dl), false);
            let col = (r2 / hb.force() - &r) / dl;
            full.column_mut(m2).copy_from(&col);
            full
        });
        (r, j)
    }

    fn solve(&self, lambda: f64, guess: Option<&DVector<f64>>) -> Result<B::Solution, HbError> {
        let guess = guess.map(|g| g * self.hb.scale());
        newton(self.hb, self.omega(lambda), guess.as_ref())
    }

    fn solve_end(&self, guess: &DVector<f64>) -> Result<B::Solution, HbError> {
        newton(self.hb, self.to, Some(&(guess * self.hb.scale())))
    }

    fn point(&self, z: &DVector<f64>, lambda: f64, iterations: usize) -> B::Solution {
        self.hb
            .solution(z * self.hb.scale(), self.omega(lambda), iterations)
    }

    fn unknowns_of(&self, point: &B::Solution) -> DVector<f64> {
        self.hb.unknowns_of(point) / self.hb.scale()
    }

    fn iterations_of(&self, point: &B::Solution) -> usize {
        B::iterations(point)
    }

    fn mark(&self, point: &mut B::Solution, forwards: bool) {
        B::mark(point, forwards);
    }

    fn stalled(&self, lambda: f64, points: usize) -> HbError {
        HbError::Stalled {
            omega: self.omega(lambda),
            points,
        }
    }

    fn factor(&self, j: &DMatrix<f64>, row: &DVector<f64>) -> Option<Box<dyn Factored>> {
        match self.hb.blocks() {
            Some(blocks) => {
                Bordered::factor(j, row, blocks).map(|f| Box::new(f) as Box<dyn Factored>)
            }
            None => dense_factor(j, row),
        }
    }
}

/// The blade's fundamental amplitude at one Ω for each number of harmonics in `harmonics`,
/// each solved from `guess` (its harmonics carried over) or from the stuck guess: `(H, amplitude (m), relative change from the previous H)`.
pub fn harmonic_convergence(
    model: BladeDamper,
    force: f64,
    kind: SweepKind,
    omega: f64,
    harmonics: &[usize],
    guess: Option<&HbSolution>,
) -> Result<Vec<(usize, f64, Option<f64>)>, HbError> {
    let mut out: Vec<(usize, f64, Option<f64>)> = Vec::new();
    for &h in harmonics {
        let hb = HarmonicBalance::new(
            model,
            force,
            kind,
            HbSettings {
                harmonics: h,
                ..HbSettings::default()
            },
        )?;
        let start = guess.map(|g| resized(&g.coefficients, hb.f.m));
        let s = hb.solve(omega, start.as_ref())?;
        let a = s.contact.y1_fundamental;
        let change = out.last().map(|p| (a - p.1).abs() / a);
        out.push((h, a, change));
    }
    Ok(out)
}

/// Coefficients of one H carried over to another (harmonics above the smaller H dropped or
/// zero).
pub fn resized(x: &DVector<f64>, m_new: usize) -> DVector<f64> {
    let m_old = x.len() / 2;
    let keep = m_old.min(m_new);
    let mut y = DVector::zeros(2 * m_new);
    for b in 0..2 {
        for j in 0..keep {
            y[b * m_new + j] = x[b * m_old + j];
        }
    }
    y
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Parameters;

    fn problem(mu: f64, force: f64, h: usize) -> HarmonicBalance {
        let mut m = Parameters::default().model();
        m.contact.friction_coefficient = mu;
        let settings = HbSettings {
            harmonics: h,
            ..HbSettings::default()
        };
        HarmonicBalance::new(
            m,
            force,
            SweepKind::Frequency { disc_speed: 600.0 },
            settings,
        )
        .unwrap()
    }

    /// The AFT's Jacobian, built from the stick and slip masks' harmonics and the segments'
    /// anchors, is the difference quotient of the force coefficients, at a point of the
    /// friction-damped resonance with stick and slip in every period.
    #[test]
    fn the_aft_jacobian_is_the_difference_quotient() {
        let hb = problem(0.2, 40.0, 8);
        let s = hb.solve(920.0, None).unwrap();
        assert!(
            s.contact.shares[0] > 0.1 && s.contact.shares[1] > 0.1,
            "{s:?}"
        );
        // Away from the solution, so that nothing is special about the point.
        let x = &s.coefficients * 1.01;
        let aft = hb.aft(&x, 920.0, true);
        let j = aft.jacobian.unwrap();
        let mut worst: f64 = 0.0;
        for c in 0..x.len() {
            let d = 1e-9 * x.amax();
            let mut xp = x.clone();
            xp[c] += d;
            let mut xm = x.clone();
            xm[c] -= d;
            let (fp, fm) = (hb.aft(&xp, 920.0, false), hb.aft(&xm, 920.0, false));
            let col = (fp.coefficients - fm.coefficients) / (2.0 * d);
            let err = (col - j.column(c)).amax() / j.amax();
            worst = worst.max(err);
        }
        eprintln!("largest column error {worst:.3e}");
        // The difference quotient is exact until a perturbation moves a sample across a
        // stick/slip boundary; 1e-9 of the amplitude moves none here.
        assert!(worst < 1e-5, "largest column error {worst:.3e}");
    }

    /// Galerkin orthogonality: the work of the excitation per period equals what the two
    /// dampers and the contact dissipate, to Newton's tolerance (ẏ lies in the harmonics kept,
    /// so the balance conserves energy exactly).
    #[test]
    fn the_balance_conserves_energy_over_a_period() {
        let hb = problem(0.2, 40.0, 16);
        let m = hb.f.m;
        for omega in [850.0, 930.0, 1200.0] {
            let s = hb.solve(omega, None).unwrap();
            let x = &s.coefficients;
            // W_in = ∮ F0 sin τ dy1 = −π F0 c1(y1); viscous: π Ω c Σ k² (c_k² + s_k²).
            let input = -std::f64::consts::PI * hb.force * x[1];
            let viscous = |b: usize, c: f64| {
                (1..=hb.harmonics())
                    .map(|k| {
                        let (ck, sk) = (x[b * m + 2 * k - 1], x[b * m + 2 * k]);
                        (k * k) as f64 * (ck * ck + sk * sk)
                    })
                    .sum::<f64>()
                    * std::f64::consts::PI
                    * omega
                    * c
            };
            let out = viscous(0, hb.model.blade.damping)
                + viscous(1, hb.model.damper.damping)
                + s.contact.energy_per_cycle;
            eprintln!(
                "Ω = {omega}: energy balance {:.1e} of the input",
                (input - out).abs() / input
            );
            assert!(
                (input - out).abs() < 1e-8 * input,
                "Ω = {omega}: in {input}, out {out}"
            );
            assert!(
                s.contact.energy_per_cycle > 0.01 * input,
                "the contact dissipates"
            );
        }
    }

    /// Bad settings are refused with the value and what is allowed.
    #[test]
    fn bad_settings_are_refused() {
        let m = Parameters::default().model();
        let k = SweepKind::Frequency { disc_speed: 600.0 };
        for (h, n, f) in [
            (0, 0, 1.0),
            (300, 0, 1.0),
            (8, 10, 1.0),
            (8, 0, -1.0),
            (8, 0, f64::NAN),
        ] {
            let settings = HbSettings {
                harmonics: h,
                samples: n,
                ..HbSettings::default()
            };
            let e = HarmonicBalance::new(m, f, k, settings).unwrap_err();
            assert!(e.to_string().contains("expected"), "{e}");
        }
        let hb = problem(0.2, 40.0, 4);
        assert!(hb.solve(-1.0, None).is_err());
        assert!(hb.continuation(900.0, 900.0, 10).is_err());
        assert!(hb.continuation(900.0, 1000.0, 1).is_err());
        assert!(hb.continuation(f64::INFINITY, 1000.0, 10).is_err());
    }
}
