//! The bladed disc's harmonic balance at constant speed: the disc of
//! [`crate::model::bladed_disc`] under the travelling-wave forcing `Q_j = F0 sin(Ω t + 2π n j / N)`,
//! every one of its 2N half contacts by the single blade's AFT
//! ([`crate::analysis::harmonic_balance`]: the same Jenkins law, Jacobian and projections, with
//! half the contact stiffness and half the damper's normal load, as the time domain has them):
//!
//! ```text
//! blade j:  L1_j X1_j + kc (2 X1_j − X1_{j−1} − X1_{j+1}) + F_A,j + F_B,j−1 = Q_j
//! damper j: L2 X2_j − F_A,j − F_B,j = 0
//! F_A,j = AFT(X1_j, X2_j),   F_B,j = AFT(X1_{j+1}, X2_j)
//! ```
//!
//! with `L` the single blade's dynamic-stiffness blocks per harmonic and `X` each body's
//! coefficients `[c0, c1, s1, …, cH, sH]`.
//!
//! **Two reductions.**
//! - [`Reduction::Cyclic`]: a tuned disc forced in nodal diameter n responds as a travelling
//!   wave, `y_j(τ) = y_0(τ + j θ)` with `θ = 2π n / N`, so sector j's coefficients are sector
//!   0's shifted: per harmonic h a rotation by `h θ` ([`shift`](crate::analysis::harmonic_balance)).
//!   One sector is solved, its neighbour blade being `R(θ) X1` and the contact B of the damper
//!   before it `R(θ)ᵀ F_B`: `2 (2H + 1)` unknowns whatever N. At n = 0 it is the paper's single
//!   blade (the two half contacts see the same motion).
//! - [`Reduction::FullAnnulus`]: every sector's unknowns, `2 N (2H + 1)`, mistuned or not. A
//!   sector couples only to its neighbours, so the Jacobian is periodic block tridiagonal and
//!   is solved by [`crate::analysis::block_cyclic`] in O(N (4H)³), not by a dense LU.
//!
//! Newton and the pseudo-arclength continuation are the single blade's (`harmonic_balance::newton`,
//! `continue_balance`); stability along a curve is its turning-point rule, and [`floquet`]
//! gives a point's Floquet multipliers from the time integration. [`steady_orbit`] and
//! [`time_sweep`] run the time domain at constant speed.

use crate::analysis::forced::{
    Floquet, ForcedError, distance_left, drive, period_map_multipliers, period_step,
};
use crate::analysis::harmonic_balance::{
    Balance, ContactLaw, Fourier, HbError, HbSettings, PeriodSummary, SweepKind, continue_balance,
    newton,
};
use crate::analysis::linear::Complex64;
use crate::integrator::{DiscSimulation, IntegrationSettings};
use crate::model::Contact;
use crate::model::bladed_disc::{BladedDisc, Contacts, forcing_phase};
use nalgebra::{DMatrix, DVector};

/// The most unknowns a full-annulus balance may have: its Jacobian is assembled dense
/// (4096² doubles are 128 MB, and the continuation holds about three such copies), though
/// solved by blocks. N = 24 at H = 32 has 3120, N = 144 at H = 8 would have 4896.
pub const MAX_ANNULUS_UNKNOWNS: usize = 4096;

/// How the disc is solved (module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Reduction {
    /// One sector with the travelling wave's phase shift (a tuned disc only).
    Cyclic,
    /// Every sector.
    FullAnnulus,
}

/// One periodic solution of the disc.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscHbSolution {
    /// Excitation frequency Ω (rad/s).
    pub omega: f64,
    /// Disc speed ω (rad/s).
    pub disc_speed: f64,
    /// Every sector's coefficients (m), sector by sector: blade j's then damper j's, each
    /// `[c0, c1, s1, …, cH, sH]` (a cyclic solution's expanded over the annulus).
    pub coefficients: DVector<f64>,
    /// Newton iterations of the solve.
    pub iterations: usize,
    /// Largest residual at the solution, relative to F0 (-).
    pub residual: f64,
    /// What the AFT found over the period, per damper: its contact A (with blade j) and B
    /// (with blade j + 1). `y1_*` there is that blade's, `y2_*` the damper's.
    pub contacts: Vec<[PeriodSummary; 2]>,
    /// Stability by the turning-point rule; `None` outside a continuation.
    pub stable: Option<bool>,
}

impl DiscHbSolution {
    /// Number of blades N.
    pub fn blades(&self) -> usize {
        self.contacts.len()
    }

    /// Coefficients per displacement, 2H + 1.
    fn m(&self) -> usize {
        self.coefficients.len() / (2 * self.blades())
    }

    /// Blade j's fundamental as a complex amplitude `Re sin + Im cos` (the single blade's and
    /// [`BladedDisc::linear_response`]'s convention: `y = Im(Y e^{iΩt})`).
    pub fn blade_fundamental(&self, j: usize) -> Complex64 {
        self.fundamental_at(2 * self.m() * j)
    }

    /// Damper j's fundamental, the same way.
    pub fn damper_fundamental(&self, j: usize) -> Complex64 {
        self.fundamental_at(2 * self.m() * j + self.m())
    }

    /// The fundamental of the body whose coefficients start at `i`: `s1 + i c1`.
    fn fundamental_at(&self, i: usize) -> Complex64 {
        Complex64::new(self.coefficients[i + 2], self.coefficients[i + 1])
    }

    /// Every blade's fundamental amplitude |Y1_j| (m).
    pub fn blade_amplitudes(&self) -> Vec<f64> {
        (0..self.blades())
            .map(|j| self.blade_fundamental(j).norm())
            .collect()
    }

    /// The blade of the largest fundamental, and that amplitude (m).
    pub fn worst_blade(&self) -> (usize, f64) {
        self.blade_amplitudes()
            .into_iter()
            .enumerate()
            .fold(
                (0, f64::NEG_INFINITY),
                |w, (j, a)| if a > w.1 { (j, a) } else { w },
            )
    }

    /// The energy the contacts dissipate per period, summed over the disc (J).
    pub fn energy_per_cycle(&self) -> f64 {
        self.contacts
            .iter()
            .flatten()
            .map(|c| c.energy_per_cycle)
            .sum()
    }

    /// The share of the period each state holds, over every contact (stick, slip,
    /// separation; -).
    pub fn shares(&self) -> [f64; 3] {
        let count = 2.0 * self.blades() as f64;
        let mut s = [0.0; 3];
        for c in self.contacts.iter().flatten() {
            for (t, v) in s.iter_mut().zip(c.shares) {
                *t += v / count;
            }
        }
        s
    }
}

/// The disc's harmonic-balance problem: disc, forcing, sweep kind, discretisation, reduction.
#[derive(Debug, Clone)]
pub struct DiscBalance {
    disc: BladedDisc,
    nodal_diameter: usize,
    force: f64,
    kind: SweepKind,
    settings: HbSettings,
    reduction: Reduction,
    f: Fourier,
    x_ref: f64,
    /// R(θ), θ = 2π n / N: blade j + 1's coefficients from blade j's on the travelling wave.
    shift: DMatrix<f64>,
}

impl DiscBalance {
    /// The problem for `disc` under the forcing of amplitude `force` (N) in nodal diameter
    /// `nodal_diameter` (taken mod N), swept as `kind`, solved as `reduction`. Refused: the
    /// single blade's bad settings, and the cyclic reduction of a mistuned disc.
    pub fn new(
        disc: BladedDisc,
        nodal_diameter: usize,
        force: f64,
        kind: SweepKind,
        settings: HbSettings,
        reduction: Reduction,
    ) -> Result<Self, HbError> {
        let n = settings.checked(force, &kind)?;
        let blades = disc.blades();
        // Chosen samples (the single blade's choice) are rounded up to a multiple of N, so that the travelling wave's shift by θ moves
        // the AFT's sample grid onto itself (docs/disc.md: the reductions then agree to
        // rounding; otherwise to the AFT's own discretisation error).
        let n = if settings.samples == 0 {
            n.div_ceil(blades) * blades
        } else {
            n
        };
        let k1 = disc.sector.blade.stiffness;
        if reduction == Reduction::Cyclic && !disc.is_tuned() {
            let spread = disc
                .blade_stiffness
                .iter()
                .map(|k| (k / k1 - 1.0).abs())
                .fold(0.0, f64::max);
            {
                return Err(HbError::Invalid {
                    name: "largest blade stiffness deviation, |k1_j / k1 − 1|",
                    value: spread,
                    allowed: "0: the cyclic reduction is of a tuned disc (a mistuned one is \
                              solved over the full annulus)",
                });
            }
        }
        let unknowns = 2 * (2 * settings.harmonics + 1) * blades;
        if reduction == Reduction::FullAnnulus && unknowns > MAX_ANNULUS_UNKNOWNS {
            return Err(HbError::Invalid {
                name: "full-annulus unknowns, 2 N (2H + 1)",
                value: unknowns as f64,
                allowed: "at most 4096: fewer harmonics or blades (the tuned disc by its cyclic \
                          sector has 2 (2H + 1) whatever N)",
            });
        }
        let nodal_diameter = nodal_diameter % blades;
        let f = Fourier::new(settings.harmonics, n);
        let theta = forcing_phase(blades, nodal_diameter, 1);
        Ok(Self {
            shift: f.shift(theta),
            x_ref: force / k1,
            f,
            disc,
            nodal_diameter,
            force,
            kind,
            settings,
            reduction,
        })
    }

    /// The disc.
    pub fn disc(&self) -> &BladedDisc {
        &self.disc
    }

    /// The forcing's nodal diameter n.
    pub fn nodal_diameter(&self) -> usize {
        self.nodal_diameter
    }

    /// The excitation amplitude F0 (N).
    pub fn force(&self) -> f64 {
        self.force
    }

    /// The sweep kind.
    pub fn kind(&self) -> SweepKind {
        self.kind
    }

    /// The reduction.
    pub fn reduction(&self) -> Reduction {
        self.reduction
    }

    /// Harmonics H.
    pub fn harmonics(&self) -> usize {
        self.settings.harmonics
    }

    /// AFT samples per period.
    pub fn samples(&self) -> usize {
        self.f.n
    }

    /// Unknowns solved for: `2 (2H + 1)` cyclic, `2 N (2H + 1)` over the full annulus.
    pub fn unknowns(&self) -> usize {
        match self.reduction {
            Reduction::Cyclic => 2 * self.f.m,
            Reduction::FullAnnulus => 2 * self.f.m * self.disc.blades(),
        }
    }

    /// The half contacts' law at Ω.
    fn law(&self, omega: f64) -> ContactLaw {
        ContactLaw::of(&self.disc.sector, self.kind.disc_speed(omega)).half()
    }

    /// Blade j's dynamic-stiffness block at Ω, with its own stiffness k1_j.
    fn blade_block(&self, j: usize, omega: f64) -> DMatrix<f64> {
        let mut blade = self.disc.sector.blade;
        blade.stiffness = self.disc.blade_stiffness[j];
        self.f.linear_block(&blade, omega)
    }

    /// The residual (N) and Jacobian (N/m) of the cyclic sector, and its contacts.
    fn cyclic_residual(
        &self,
        x: &DVector<f64>,
        omega: f64,
        jacobian: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>, [PeriodSummary; 2]) {
        let m = self.f.m;
        let (law, r) = (self.law(omega), &self.shift);
        let (x1, x2) = (x.rows(0, m), x.rows(m, m));
        let next = r * x1;
        let a = self.f.aft(&law, x1, x2, omega, jacobian);
        let b = self.f.aft(&law, next.rows(0, m), x2, omega, jacobian);
        let (l1, l2) = (
            self.blade_block(0, omega),
            self.f.linear_block(&self.disc.sector.damper, omega),
        );
        let kc = self.disc.coupling_stiffness;
        let chain = (DMatrix::identity(m, m) * 2.0 - r - r.transpose()) * kc;
        let mut res = DVector::zeros(2 * m);
        res.rows_mut(0, m)
            .copy_from(&(&l1 * x1 + &chain * x1 + &a.coefficients + r.tr_mul(&b.coefficients)));
        res.rows_mut(m, m)
            .copy_from(&(&l2 * x2 - &a.coefficients - &b.coefficients));
        res[2] -= self.force; // Q_0 = F0 sin τ
        let jac = a.jacobian.zip(b.jacobian).map(|(ja, jb)| {
            let (ja_b, ja_d) = (ja.columns(0, m), ja.columns(m, m));
            let (jb_b, jb_d) = (jb.columns(0, m) * r, jb.columns(m, m));
            let mut j = DMatrix::zeros(2 * m, 2 * m);
            j.view_mut((0, 0), (m, m))
                .copy_from(&(&l1 + &chain + ja_b + r.tr_mul(&jb_b)));
            j.view_mut((0, m), (m, m))
                .copy_from(&(ja_d + r.tr_mul(&jb_d)));
            j.view_mut((m, 0), (m, m)).copy_from(&(-ja_b - &jb_b));
            j.view_mut((m, m), (m, m)).copy_from(&(&l2 - ja_d - jb_d));
            j
        });
        (res, jac, [a.summary, b.summary])
    }

    /// The residual (N) and Jacobian (N/m) over the full annulus, and every contact.
    fn annulus_residual(
        &self,
        x: &DVector<f64>,
        omega: f64,
        jacobian: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>, Vec<[PeriodSummary; 2]>) {
        let (m, blades) = (self.f.m, self.disc.blades());
        let size = 2 * m * blades;
        let blade = |j: usize| 2 * m * (j % blades);
        let damper = |j: usize| 2 * m * (j % blades) + m;
        let law = self.law(omega);
        let kc = self.disc.coupling_stiffness;
        let l2 = self.f.linear_block(&self.disc.sector.damper, omega);
        let mut res = DVector::zeros(size);
        let mut jac = jacobian.then(|| DMatrix::zeros(size, size));
        let mut contacts = Vec::with_capacity(blades);
        for j in 0..blades {
            let (b, d) = (blade(j), damper(j));
            let (prev, next) = (blade(j + blades - 1), blade(j + 1));
            let l1 = self.blade_block(j, omega);
            let coupling = x.rows(b, m) * (2.0 * kc) - x.rows(prev, m) * kc - x.rows(next, m) * kc;
            let mut rb = res.rows_mut(b, m);
            rb += &l1 * x.rows(b, m) + coupling;
            let mut rd = res.rows_mut(d, m);
            rd += &l2 * x.rows(d, m);
            let beta = forcing_phase(blades, self.nodal_diameter, j);
            // Q_j = F0 sin(τ + β) = F0 sin β cos τ + F0 cos β sin τ.
            res[b + 1] -= self.force * beta.sin();
            res[b + 2] -= self.force * beta.cos();
            if let Some(jm) = jac.as_mut() {
                let mut own = jm.view_mut((b, b), (m, m));
                own += &l1;
                for k in 0..m {
                    jm[(b + k, b + k)] += 2.0 * kc;
                    jm[(b + k, prev + k)] -= kc;
                    jm[(b + k, next + k)] -= kc;
                }
                let mut dd = jm.view_mut((d, d), (m, m));
                dd += &l2;
            }
            let mut sides = [PeriodSummary::default(); 2];
            for (side, other) in [b, next].into_iter().enumerate() {
                let aft = self
                    .f
                    .aft(&law, x.rows(other, m), x.rows(d, m), omega, jacobian);
                let mut ro = res.rows_mut(other, m);
                ro += &aft.coefficients;
                let mut rd = res.rows_mut(d, m);
                rd -= &aft.coefficients;
                if let (Some(jm), Some(ja)) = (jac.as_mut(), aft.jacobian.as_ref()) {
                    for (row, sign) in [(other, 1.0), (d, -1.0)] {
                        for (col, part) in [(other, 0), (d, m)] {
                            let mut v = jm.view_mut((row, col), (m, m));
                            v += ja.columns(part, m) * sign;
                        }
                    }
                }
                sides[side] = aft.summary;
            }
            contacts.push(sides);
        }
        (res, jac, contacts)
    }

    /// The residual, Jacobian and contacts of the reduction in use (`x` its unknowns).
    fn evaluate(
        &self,
        x: &DVector<f64>,
        omega: f64,
        jacobian: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>, Vec<[PeriodSummary; 2]>) {
        match self.reduction {
            Reduction::Cyclic => {
                let (r, j, c) = self.cyclic_residual(x, omega, jacobian);
                (r, j, vec![c; self.disc.blades()])
            }
            Reduction::FullAnnulus => self.annulus_residual(x, omega, jacobian),
        }
    }

    /// The cyclic sector's coefficients spread over the annulus: sector j is sector 0
    /// shifted by `j θ`.
    pub fn expand(&self, sector: &DVector<f64>) -> DVector<f64> {
        let m = self.f.m;
        let blades = self.disc.blades();
        let mut out = DVector::zeros(2 * m * blades);
        let (mut x1, mut x2) = (
            sector.rows(0, m).into_owned(),
            sector.rows(m, m).into_owned(),
        );
        for j in 0..blades {
            out.rows_mut(2 * m * j, m).copy_from(&x1);
            out.rows_mut(2 * m * j + m, m).copy_from(&x2);
            x1 = &self.shift * x1;
            x2 = &self.shift * x2;
        }
        out
    }

    /// The residual (N) over the full annulus of any disc's coefficients `x` (sector by
    /// sector, as [`DiscHbSolution::coefficients`]): how well a solution solves the
    /// unreduced equations.
    pub fn annulus_residual_of(&self, x: &DVector<f64>, omega: f64) -> DVector<f64> {
        self.annulus_residual(x, omega, false).0
    }

    /// The linear disc with the contacts stuck at Ω, as the reduction's unknowns: the first
    /// guess.
    pub fn stuck_guess(&self, omega: f64) -> DVector<f64> {
        let m = self.f.m;
        let mut x = DVector::zeros(self.unknowns());
        let Some(r) =
            self.disc
                .linear_response(Contacts::Stuck, omega, self.nodal_diameter, self.force)
        else {
            return x;
        };
        let sectors = match self.reduction {
            Reduction::Cyclic => 1,
            Reduction::FullAnnulus => self.disc.blades(),
        };
        for j in 0..sectors {
            let (b, d) = (2 * m * j, 2 * m * j + m);
            x[b + 1] = r.blades[j].im;
            x[b + 2] = r.blades[j].re;
            x[d + 1] = r.dampers[j].im;
            x[d + 2] = r.dampers[j].re;
        }
        x
    }

    /// The stuck linear disc's state at Ω (rad/s) and phase zero, every slider unloaded (its
    /// spring force `kd/2 (y1 − y2)`): where a time sweep starts. At rest where the linear disc
    /// is singular.
    pub fn stuck_start(&self, omega: f64) -> (Vec<[f64; 4]>, Vec<[Contact; 2]>) {
        let blades = self.disc.blades();
        let response =
            self.disc
                .linear_response(Contacts::Stuck, omega, self.nodal_diameter, self.force);
        let states = match response {
            // y = Re(Y) sin Ωt + Im(Y) cos Ωt: at t = 0, y = Im(Y), ẏ = Ω Re(Y).
            Some(r) => (0..blades)
                .map(|j| {
                    let (b, d) = (r.blades[j], r.dampers[j]);
                    [b.im, omega * b.re, d.im, omega * d.re]
                })
                .collect(),
            None => vec![[0.0; 4]; blades],
        };
        (states, vec![[Contact::Stick { offset: 0.0 }; 2]; blades])
    }

    /// The periodic solution at Ω (rad/s) by Newton from `guess` (the reduction's unknowns, m;
    /// the stuck linear disc if `None`).
    pub fn solve(
        &self,
        omega: f64,
        guess: Option<&DVector<f64>>,
    ) -> Result<DiscHbSolution, HbError> {
        newton(self, omega, guess)
    }

    /// Pseudo-arclength continuation from Ω = `from` to `to` (rad/s) with at least `points`
    /// points, each marked by the turning-point rule.
    pub fn continuation(
        &self,
        from: f64,
        to: f64,
        points: usize,
    ) -> Result<Vec<DiscHbSolution>, HbError> {
        continue_balance(self, from, to, points)
    }

    /// A solution's unknowns in this reduction (sector 0's for the cyclic one): to continue
    /// from it.
    pub fn unknowns_of(&self, sol: &DiscHbSolution) -> DVector<f64> {
        match self.reduction {
            Reduction::Cyclic => sol.coefficients.rows(0, 2 * self.f.m).into_owned(),
            Reduction::FullAnnulus => sol.coefficients.clone(),
        }
    }

    /// The state of every sector `[y1, ẏ1, y2, ẏ2]` (m, m/s) and every contact's state at
    /// t = 0 (phase zero of blade 0's forcing): where the time integration starts to follow
    /// the same orbit. A stuck contact's slider is where the AFT's force puts it.
    pub fn start_state(&self, sol: &DiscHbSolution) -> (Vec<[f64; 4]>, Vec<[Contact; 2]>) {
        let (m, blades) = (self.f.m, self.disc.blades());
        let x = &sol.coefficients;
        let at = |i: usize| self.f.at_zero(x.rows(i, m), sol.omega);
        let states: Vec<[f64; 4]> = (0..blades)
            .map(|j| {
                let ((y1, v1), (y2, v2)) = (at(2 * m * j), at(2 * m * j + m));
                [y1, v1, y2, v2]
            })
            .collect();
        let law = self.law(sol.omega);
        let contacts = (0..blades)
            .map(|j| {
                let d = 2 * m * j + m;
                [j, (j + 1) % blades].map(|other| {
                    let b = 2 * m * other;
                    let aft = self
                        .f
                        .aft(&law, x.rows(b, m), x.rows(d, m), sol.omega, false);
                    aft.contact_at_start(states[other][0] - states[j][2], law.stiffness)
                })
            })
            .collect();
        (states, contacts)
    }
}

impl Balance for DiscBalance {
    type Solution = DiscHbSolution;

    fn unknowns(&self) -> usize {
        DiscBalance::unknowns(self)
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
        let (r, j, _) = self.evaluate(x, omega, jacobian);
        (r, j)
    }

    fn blocks(&self) -> Option<usize> {
        (self.reduction == Reduction::FullAnnulus).then_some(self.disc.blades())
    }

    fn start(&self, omega: f64) -> DVector<f64> {
        self.stuck_guess(omega)
    }

    fn solution(&self, x: DVector<f64>, omega: f64, iterations: usize) -> DiscHbSolution {
        let (r, _, contacts) = self.evaluate(&x, omega, false);
        let coefficients = match self.reduction {
            Reduction::Cyclic => self.expand(&x),
            Reduction::FullAnnulus => x,
        };
        DiscHbSolution {
            omega,
            disc_speed: self.kind.disc_speed(omega),
            coefficients,
            iterations,
            residual: r.amax() / self.force,
            contacts,
            stable: None,
        }
    }

    fn unknowns_of(&self, s: &DiscHbSolution) -> DVector<f64> {
        DiscBalance::unknowns_of(self, s)
    }

    fn iterations(s: &DiscHbSolution) -> usize {
        s.iterations
    }

    fn mark(s: &mut DiscHbSolution, forwards: bool) {
        s.stable = Some(forwards);
    }
}

/// The default range of excitation frequency (rad/s) of a forced response with friction in
/// nodal diameter `nodal_diameter`: from 0.7 of the free blades' frequency of that diameter,
/// `(k1 + 4 kc sin²(π n / N)) / m1`, to 1.3 of its first stuck frequency, widened by 3σ of the
/// blades' scatter `scatter` on each side (the friction's resonance lies between the free and
/// the stuck disc's).
pub fn default_range(disc: &BladedDisc, nodal_diameter: usize, scatter: f64) -> (f64, f64) {
    let spread = 1.0 - 3.0 * scatter;
    let b = disc.sector.blade;
    let chain = (std::f64::consts::PI * nodal_diameter as f64 / disc.blades() as f64)
        .sin()
        .powi(2);
    let blade = ((b.stiffness + 4.0 * disc.coupling_stiffness * chain) / b.mass).sqrt();
    let stuck = disc.sector_modes(nodal_diameter, Contacts::Stuck)[0];
    (0.7 * blade * spread.max(0.1), 1.3 * stuck * (2.0 - spread))
}

/// The time integration of the disc at one excitation frequency until periodic: every blade's
/// fundamental over the last period, how far from periodic it still was, and the state it
/// ended in (at phase zero: whole periods), where a sweep's next point starts.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscOrbit {
    /// Excitation frequency Ω (rad/s).
    pub omega: f64,
    /// Blade j's fundamental over the last period, `Re sin + Im cos` (m).
    pub blades: Vec<Complex64>,
    /// Periods integrated.
    pub periods: usize,
    /// The largest change of a blade's fundamental over the last period, relative to the
    /// largest blade's amplitude (-).
    pub change: f64,
    /// The distance left to the periodic orbit, estimated from the contraction per period
    /// (relative, -).
    pub remaining: f64,
    /// Whether `remaining` came below the tolerance within the periods allowed.
    pub steady: bool,
    /// Every sector's `[y1, ẏ1, y2, ẏ2]` at the end.
    pub states: Vec<[f64; 4]>,
    /// Every contact's state at the end.
    pub contacts: Vec<[Contact; 2]>,
}

impl DiscOrbit {
    /// The blade of the largest fundamental, and that amplitude (m).
    pub fn worst_blade(&self) -> (usize, f64) {
        self.blades.iter().map(|y| y.norm()).enumerate().fold(
            (0, f64::NEG_INFINITY),
            |w, (j, a)| if a > w.1 { (j, a) } else { w },
        )
    }
}

/// The fewest periods a steady orbit is integrated for: the first change needs two, and the
/// distance rule four changes.
const MIN_PERIODS: usize = 5;

/// Integrates the disc of `hb` at Ω = `omega` (rad/s) and `hb`'s disc speed from `states` and
/// `contacts` at phase zero, with the largest step not above `max_step` that divides the
/// period, until the distance left to the periodic orbit is below `tolerance` of the largest
/// amplitude, or for `max_periods` (at least 5). The distance is the single blade's estimate
/// (`forced::distance_left`: the change times `ρ / (1 − ρ)`, ρ the slowest contraction of the
/// last three periods, below 1) applied to the blades' fundamentals' change per period.
pub fn steady_orbit(
    hb: &DiscBalance,
    omega: f64,
    states: &[[f64; 4]],
    contacts: &[[Contact; 2]],
    max_step: f64,
    tolerance: f64,
    max_periods: usize,
) -> Result<DiscOrbit, ForcedError> {
    let (steps, step) = period_step(omega, max_step)?;
    let settings = IntegrationSettings {
        step,
        ..IntegrationSettings::default()
    };
    let mut sim = DiscSimulation::new(
        hb.disc.clone(),
        hb.nodal_diameter,
        drive(&hb.kind, omega, hb.force),
        settings,
    )
    .with_baseline(false)
    .with_state(states, contacts)
    .ok_or(ForcedError::Invalid {
        name: "start state",
        value: states.len() as f64,
        allowed: "one state per blade",
    })?;
    let blades = hb.disc.blades();
    let basis: Vec<(f64, f64)> = (0..steps)
        .map(|i| (std::f64::consts::TAU * i as f64 / steps as f64).sin_cos())
        .collect();
    let mut last: Option<Vec<Complex64>> = None;
    let (mut change, mut remaining) = (f64::INFINITY, f64::INFINITY);
    let mut changes = Vec::new();
    let mut periods = 0;
    while periods < max_periods.max(MIN_PERIODS) {
        periods += 1;
        let mut sums = vec![Complex64::new(0.0, 0.0); blades];
        for &(sin, cos) in &basis {
            for (s, sector) in sums.iter_mut().zip(&sim.sample().sectors) {
                *s += Complex64::new(sector.y1 * sin, sector.y1 * cos);
            }
            sim.advance();
            if let Some(divergence) = sim.divergence() {
                return Err(ForcedError::Diverged { omega, divergence });
            }
        }
        let fundamentals: Vec<Complex64> = sums.iter().map(|s| s * (2.0 / steps as f64)).collect();
        if let Some(prev) = &last {
            let largest = fundamentals.iter().map(|y| y.norm()).fold(0.0, f64::max);
            change = fundamentals
                .iter()
                .zip(prev)
                .map(|(a, b)| (a - b).norm())
                .fold(0.0, f64::max)
                / largest.max(f64::MIN_POSITIVE);
            changes.push(change);
            // The single blade's rule on the changes (`forced::distance_left`): once four
            // changes are in (five periods), the estimate, or zero where the change is.
            if let Some(d) = distance_left(&changes) {
                remaining = if change == 0.0 { 0.0 } else { d };
            }
        }
        last = Some(fundamentals);
        if remaining < tolerance {
            break;
        }
    }
    let end = sim.sample();
    Ok(DiscOrbit {
        omega,
        blades: last.unwrap_or_default(),
        periods,
        change,
        remaining,
        steady: remaining < tolerance,
        states: end
            .sectors
            .iter()
            .map(|s| [s.y1, s.v1, s.y2, s.v2])
            .collect(),
        contacts: sim.contacts().to_vec(),
    })
}

/// [`steady_orbit`] from the balance's solution `sol` at its phase zero
/// ([`DiscBalance::start_state`]): the time integration on the same orbit.
pub fn time_domain_orbit(
    hb: &DiscBalance,
    sol: &DiscHbSolution,
    max_step: f64,
    tolerance: f64,
    max_periods: usize,
) -> Result<DiscOrbit, ForcedError> {
    let (states, contacts) = hb.start_state(sol);
    steady_orbit(
        hb,
        sol.omega,
        &states,
        &contacts,
        max_step,
        tolerance,
        max_periods,
    )
}

/// Every sector's `[y1, ẏ1, y2, ẏ2]` and every contact's state at phase zero.
type PhaseZero = (Vec<[f64; 4]>, Vec<[Contact; 2]>);

/// Steady orbits of the disc over `omegas` (rad/s, in grid order) in `direction`, each from
/// the state the previous one ended in (the first from the stuck linear disc at phase zero,
/// [`DiscBalance::stuck_start`]), so that multiple solutions and jumps show between the sweeps
/// up and down, each allowed `max_time` simulated seconds (at least 5 periods, at most a
/// million); `done` is
/// called after each point. The results in grid order; after a failed
/// point the next starts again from the stuck linear disc.
#[allow(clippy::too_many_arguments)]
pub fn time_sweep(
    hb: &DiscBalance,
    omegas: &[f64],
    direction: crate::analysis::forced::Direction,
    max_step: f64,
    tolerance: f64,
    max_time: f64,
    done: &(dyn Fn() + Sync),
) -> Vec<Result<DiscOrbit, ForcedError>> {
    let order: Vec<usize> = match direction {
        crate::analysis::forced::Direction::Up => (0..omegas.len()).collect(),
        crate::analysis::forced::Direction::Down => (0..omegas.len()).rev().collect(),
    };
    let mut out: Vec<Option<Result<DiscOrbit, ForcedError>>> = vec![None; omegas.len()];
    let mut start: Option<PhaseZero> = None;
    for i in order {
        let (states, contacts) = start.take().unwrap_or_else(|| hb.stuck_start(omegas[i]));
        // At most a million periods a point: above Ω = 2π 1e6 / max_time that cuts --max-time
        // short (docs/disc.md).
        let periods = (max_time * omegas[i] / std::f64::consts::TAU)
            .ceil()
            .clamp(MIN_PERIODS as f64, 1e6) as usize;
        let r = steady_orbit(
            hb, omegas[i], &states, &contacts, max_step, tolerance, periods,
        );
        if let Ok(o) = &r {
            start = Some((o.states.clone(), o.contacts.clone()));
        }
        out[i] = Some(r);
        done();
    }
    out.into_iter().flatten().collect()
}

/// Floquet multipliers of the disc's orbit `sol` of `hb`: the Jacobian of the time
/// integration's map over one period, by central differences about the orbit's state at phase
/// zero ([`DiscBalance::start_state`]), as the single blade's
/// ([`crate::analysis::forced::floquet`]). The state is every sector's `[y1, ẏ1, y2, ẏ2]`,
/// and the slider's offset of every contact stuck at phase zero that leaves stick somewhere in
/// the period as the integration runs the orbit (one stuck throughout has a neutral offset, a
/// multiplier of exactly 1: it is held). The step is the largest not above `max_step` that divides the
/// period. `None` if a perturbed run ends with a contact in another state than it started in
/// (the section grazes a transition).
pub fn floquet(
    hb: &DiscBalance,
    sol: &DiscHbSolution,
    max_step: f64,
) -> Result<Option<Floquet>, ForcedError> {
    let (states, contacts) = hb.start_state(sol);
    let blades = hb.disc.blades();
    let (steps, step) = period_step(sol.omega, max_step)?;
    let settings = IntegrationSettings {
        step,
        ..IntegrationSettings::default()
    };
    let new_sim = |x: &[[f64; 4]], c: &[[Contact; 2]]| {
        DiscSimulation::new(
            hb.disc.clone(),
            hb.nodal_diameter,
            drive(&hb.kind, sol.omega, hb.force),
            settings,
        )
        .with_baseline(false)
        .with_state(x, c)
    };
    // The contacts whose sliders are in the state: stuck at phase zero and leaving stick in
    // the orbit's own period, as the time integration runs it (the AFT's samples may call a
    // contact slipping that the integration keeps stuck, whose slider is then neutral).
    let Some(mut base_run) = new_sim(&states, &contacts) else {
        return Ok(None);
    };
    let mut moved = vec![[false; 2]; blades];
    for _ in 0..steps {
        base_run.advance();
        for e in base_run.step_events() {
            moved[e.damper][e.side as usize] = true;
        }
    }
    let in_state: Vec<(usize, usize)> = (0..blades)
        .flat_map(|j| [(j, 0), (j, 1)])
        .filter(|&(j, side)| matches!(contacts[j][side], Contact::Stick { .. }) && moved[j][side])
        .collect();
    let pack = |x: &[[f64; 4]], c: &[[Contact; 2]]| -> Option<Vec<f64>> {
        for j in 0..blades {
            for side in 0..2 {
                if c[j][side].kind() != contacts[j][side].kind() {
                    return None;
                }
            }
        }
        let mut v: Vec<f64> = x.iter().flatten().copied().collect();
        for &(j, side) in &in_state {
            match c[j][side] {
                Contact::Stick { offset } => v.push(offset),
                _ => return None,
            }
        }
        Some(v)
    };
    let run = |v: &[f64]| -> Result<Option<Vec<f64>>, ForcedError> {
        let x: Vec<[f64; 4]> = (0..blades)
            .map(|j| [v[4 * j], v[4 * j + 1], v[4 * j + 2], v[4 * j + 3]])
            .collect();
        let mut c = contacts.clone();
        for (k, &(j, side)) in in_state.iter().enumerate() {
            c[j][side] = Contact::Stick {
                offset: v[4 * blades + k],
            };
        }
        let Some(mut sim) = new_sim(&x, &c) else {
            return Ok(None);
        };
        for _ in 0..steps {
            sim.advance();
        }
        if let Some(divergence) = sim.divergence() {
            return Err(ForcedError::Diverged {
                omega: sol.omega,
                divergence,
            });
        }
        let end: Vec<[f64; 4]> = sim
            .sample()
            .sectors
            .iter()
            .map(|s| [s.y1, s.v1, s.y2, s.v2])
            .collect();
        Ok(pack(&end, sim.contacts()))
    };
    let Some(base) = pack(&states, &contacts) else {
        return Ok(None);
    };
    let a = sol.worst_blade().1.max(f64::MIN_POSITIVE);
    let scale = |i: usize| {
        if i < 4 * blades && i % 2 == 1 {
            a * sol.omega
        } else {
            a
        }
    };
    period_map_multipliers(&base, scale, run)
}
