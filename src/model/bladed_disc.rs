//! The bladed disc as the paper's Section 2.1 describes it before reducing it to one sector: N
//! blades in a circle, blade j coupled to its neighbours through the disc (stiffness `kc`), and
//! damper j between blade j and blade j+1 (indices mod N). This module holds its linear modes:
//! the contacts stuck (each of damper j's two contacts a spring kd/2) or free (μ = 0, no contact
//! force), at constant speed (α = 0), as the equations of motion relative to the disc give them:
//!
//! ```text
//! m1 ÿ1_j + k1_j y1_j + kc (2 y1_j − y1_{j−1} − y1_{j+1}) = −f_A,j − f_B,j−1
//! m2 ÿ2_j + k2 y2_j                                     =  f_A,j + f_B,j
//! stuck: f_A,j = kd/2 (y1_j − y2_j),  f_B,j = kd/2 (y1_{j+1} − y2_j);   free: f = 0
//! ```
//!
//! Tuned (every k1_j = k1), a travelling wave of nodal diameter n, `y_j = Y e^{i θ j}` with
//! `θ = 2π n / N`, turns the 2N equations into one 2×2 Hermitian problem per n:
//!
//! ```text
//! K(θ) = | k1 + 4 kc sin²(θ/2) + kd      −kd/2 (1 + e^{−iθ}) |     M = diag(m1, m2)
//!        | −kd/2 (1 + e^{iθ})            k2 + kd             |
//! ```
//!
//! (kd → 0 with the contacts free). At n = 0 it is the single blade's stuck system (the
//! paper's reduction); at n = N/2 the damper's coupling `1 + e^{iθ}` vanishes: a damper between
//! two blades moving in antiphase is not moved by them. Mistuned (`k1_j = k1 (1 + δ_j)²`), the
//! modes are those of the full 2N × 2N problem ([`BladedDisc::modes`]), which for a tuned disc
//! are the union of the per-diameter ones ([`BladedDisc::sector_modes`]).

use super::BladeDamper;
use nalgebra::{Complex, DMatrix, DVector, SymmetricEigen};
use std::f64::consts::PI;

/// How the dampers' contacts act in a linear mode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Contacts {
    /// Stuck: each of a damper's two contacts is a spring of half the contact stiffness.
    Stuck,
    /// Free (μ = 0): no contact force; blades and dampers are apart.
    Free,
}

/// N sectors of the paper's blade and damper on one disc, the blades coupled through it.
#[derive(Debug, Clone, PartialEq)]
pub struct BladedDisc {
    /// The sector: blade, damper and contact (its blade stiffness is the tuned k1).
    pub sector: BladeDamper,
    /// Blade-to-blade coupling stiffness through the disc, kc (N/m).
    pub coupling_stiffness: f64,
    /// Each blade's stiffness k1_j (N/m), N of them (N ≥ 2).
    pub blade_stiffness: Vec<f64>,
}

impl BladedDisc {
    /// `blades` identical sectors (`blades` ≥ 2) coupled by `coupling_stiffness` (N/m).
    pub fn tuned(sector: BladeDamper, blades: usize, coupling_stiffness: f64) -> Self {
        Self {
            blade_stiffness: vec![sector.blade.stiffness; blades.max(2)],
            sector,
            coupling_stiffness,
        }
    }

    /// The same disc mistuned: blade j's stiffness k1 (1 + δ_j)², one δ per blade.
    pub fn with_deviations(mut self, deviations: &[f64]) -> Self {
        let k1 = self.sector.blade.stiffness;
        self.blade_stiffness = deviations.iter().map(|d| k1 * (1.0 + d).powi(2)).collect();
        self
    }

    /// Number of blades N.
    pub fn blades(&self) -> usize {
        self.blade_stiffness.len()
    }

    /// Tuned: every blade's stiffness is the sector's k1.
    pub fn is_tuned(&self) -> bool {
        self.blade_stiffness
            .iter()
            .all(|k| *k == self.sector.blade.stiffness)
    }

    /// The distinct nodal diameters, 0 to N/2 (n and N − n are the same standing modes).
    pub fn nodal_diameters(&self) -> std::ops::RangeInclusive<usize> {
        0..=self.blades() / 2
    }

    /// The contact stiffness of a damper in `contacts` (both of its contacts together, N/m).
    fn contact_stiffness(&self, contacts: Contacts) -> f64 {
        match contacts {
            Contacts::Stuck => self.sector.contact.stiffness,
            Contacts::Free => 0.0,
        }
    }

    /// The two angular frequencies (rad/s, lowest first) of nodal diameter `n` of the tuned
    /// disc (its sector's k1 for every blade), from the 2×2 Hermitian problem in closed form.
    pub fn sector_modes(&self, n: usize, contacts: Contacts) -> [f64; 2] {
        let (b, d) = (self.sector.blade, self.sector.damper);
        let kd = self.contact_stiffness(contacts);
        let theta = 2.0 * PI * n as f64 / self.blades() as f64;
        let chain = 4.0 * self.coupling_stiffness * (theta / 2.0).sin().powi(2);
        // M^{-1/2} K M^{-1/2} = [[a, c], [conj(c), e]]; |1 + e^{iθ}|² = 4 cos²(θ/2).
        let a = (b.stiffness + chain + kd) / b.mass;
        let e = (d.stiffness + kd) / d.mass;
        let c2 = (kd / 2.0).powi(2) * 4.0 * (theta / 2.0).cos().powi(2) / (b.mass * d.mass);
        let mean = (a + e) / 2.0;
        let half = (((a - e) / 2.0).powi(2) + c2).sqrt();
        [(mean - half).max(0.0).sqrt(), (mean + half).max(0.0).sqrt()]
    }

    /// Every angular frequency (rad/s, ascending, 2N of them) of the disc as it is (mistuned
    /// or not), from the full 2N × 2N symmetric problem.
    pub fn modes(&self, contacts: Contacts) -> Vec<f64> {
        let n = self.blades();
        let k = self.stiffness_matrix(contacts);
        let (b, d) = (self.sector.blade, self.sector.damper);
        // Mass-normalised: M^{-1/2} K M^{-1/2}, symmetric, the eigenvalues of M^{-1} K.
        let scale: Vec<f64> = (0..2 * n)
            .map(|i| if i < n { b.mass } else { d.mass }.sqrt().recip())
            .collect();
        let k = DMatrix::from_fn(2 * n, 2 * n, |i, j| k[(i, j)] * scale[i] * scale[j]);
        super::angular_frequencies(SymmetricEigen::new(k).eigenvalues.iter())
    }

    /// The stiffness matrix K (N/m) of the 2N unknowns y1_0 … y1_{N−1}, y2_0 … y2_{N−1}.
    pub fn stiffness_matrix(&self, contacts: Contacts) -> DMatrix<f64> {
        let n = self.blades();
        let d = self.sector.damper;
        let (kc, kd) = (self.coupling_stiffness, self.contact_stiffness(contacts));
        let mut k = DMatrix::<f64>::zeros(2 * n, 2 * n);
        let (blade, damper) = (|j: usize| j % n, |j: usize| n + j % n);
        for j in 0..n {
            k[(blade(j), blade(j))] += self.blade_stiffness[j] + 2.0 * kc;
            k[(blade(j), blade(j + 1))] -= kc;
            k[(blade(j + 1), blade(j))] -= kc;
            k[(damper(j), damper(j))] += d.stiffness;
            // Damper j's contacts: a spring kd/2 to blade j and one to blade j+1.
            for other in [blade(j), blade(j + 1)] {
                k[(other, other)] += kd / 2.0;
                k[(damper(j), damper(j))] += kd / 2.0;
                k[(other, damper(j))] -= kd / 2.0;
                k[(damper(j), other)] -= kd / 2.0;
            }
        }
        k
    }

    /// The steady response of the linear disc (contacts stuck or free, constant speed) to the
    /// forces `F0 sin(Ω t + β_j)` on the blades, β_j = [`forcing_phase`]`(N, n, j)`: the
    /// complex amplitudes of the blades and of the dampers. Ω is `frequency` (rad/s), n `nodal_diameter`, F0 `amplitude` (N); the
    /// damping is the sector's c1 and c2. `None` where `K − Ω² M + iΩ C` is singular (an
    /// undamped resonance).
    pub fn linear_response(
        &self,
        contacts: Contacts,
        frequency: f64,
        nodal_diameter: usize,
        amplitude: f64,
    ) -> Option<DiscResponse> {
        let n = self.blades();
        let (b, d) = (self.sector.blade, self.sector.damper);
        let k = self.stiffness_matrix(contacts);
        let dynamic = DMatrix::from_fn(2 * n, 2 * n, |i, j| {
            let (mass, damping) = if i < n {
                (b.mass, b.damping)
            } else {
                (d.mass, d.damping)
            };
            let diagonal = if i == j {
                Complex::new(-frequency * frequency * mass, frequency * damping)
            } else {
                Complex::new(0.0, 0.0)
            };
            Complex::new(k[(i, j)], 0.0) + diagonal
        });
        let force = DVector::from_fn(2 * n, |i, _| {
            if i < n {
                Complex::from_polar(amplitude, forcing_phase(n, nodal_diameter, i))
            } else {
                Complex::new(0.0, 0.0)
            }
        });
        let y = dynamic.lu().solve(&force)?;
        Some(DiscResponse {
            blades: y.rows(0, n).iter().copied().collect(),
            dampers: y.rows(n, n).iter().copied().collect(),
        })
    }
}

/// The steady response of the linear disc ([`BladedDisc::linear_response`]): complex amplitudes
/// Y (m), each displacement being `Im(Y e^{iΩt})`.
#[derive(Debug, Clone, PartialEq)]
pub struct DiscResponse {
    /// Blade j's, j = 0 … N−1.
    pub blades: Vec<Complex<f64>>,
    /// Damper j's.
    pub dampers: Vec<Complex<f64>>,
}

/// How the blades of the free chain ([`FreeChain`]) are damped.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ChainDamping {
    /// The sector's viscous c1 on each blade (N s/m).
    Viscous,
    /// Hysteretic (structural) damping of loss factor η: blade j's stiffness k1_j (1 + iη), the
    /// coupling's kc (1 + iη); no viscous term.
    Hysteretic(f64),
}

/// The blades of the disc with the dampers' contacts free (μ = 0): the dampers decouple, and the
/// blades are the cyclic chain `(k1_j − Ω² m1 + iΩ c1) Y_j + kc (2 Y_j − Y_{j−1} − Y_{j+1}) =
/// F0 e^{iβ_j}`, solved per frequency in O(N) (the periodic tridiagonal system by the Thomas
/// algorithm and one Sherman–Morrison correction), with its buffers allocated once: what a
/// mistuning study solves millions of times.
#[derive(Debug, Clone)]
pub struct FreeChain {
    stiffness: Vec<Complex<f64>>,
    coupling: Complex<f64>,
    mass: f64,
    damping: f64,
    /// 1 + iη.
    loss: Complex<f64>,
    force: Vec<Complex<f64>>,
    work: Vec<Complex<f64>>,
    x: Vec<Complex<f64>>,
    z: Vec<Complex<f64>>,
}

impl FreeChain {
    /// The blades of `disc`, forced in nodal diameter `nodal_diameter` with amplitude
    /// `amplitude` (N), damped as `damping` says.
    pub fn new(
        disc: &BladedDisc,
        nodal_diameter: usize,
        amplitude: f64,
        damping: ChainDamping,
    ) -> Self {
        let n = disc.blades();
        let (eta, c) = match damping {
            ChainDamping::Viscous => (0.0, disc.sector.blade.damping),
            ChainDamping::Hysteretic(eta) => (eta, 0.0),
        };
        let complex = Complex::new(1.0, eta);
        Self {
            stiffness: disc.blade_stiffness.iter().map(|k| complex * k).collect(),
            coupling: complex * disc.coupling_stiffness,
            mass: disc.sector.blade.mass,
            damping: c,
            loss: complex,
            force: (0..n)
                .map(|j| Complex::from_polar(amplitude, forcing_phase(n, nodal_diameter, j)))
                .collect(),
            work: vec![Complex::new(0.0, 0.0); n],
            x: vec![Complex::new(0.0, 0.0); n],
            z: vec![Complex::new(0.0, 0.0); n],
        }
    }

    /// Number of blades N.
    pub fn blades(&self) -> usize {
        self.force.len()
    }

    /// The blades' stiffnesses replaced by `k1 (1 + δ_j)²` (with the chain's damping), one δ
    /// per blade: the next mistuning sample, without allocating.
    pub fn set_deviations(&mut self, k1: f64, deviations: &[f64]) {
        for (k, d) in self.stiffness.iter_mut().zip(deviations) {
            *k = self.loss * (k1 * (1.0 + d).powi(2));
        }
    }

    /// The blades' complex amplitudes Y_j (m) at `frequency` Ω (rad/s), into `out` (N of
    /// them); false, with `out` unchanged, where the system is singular (an undamped
    /// resonance).
    pub fn solve(&mut self, frequency: f64, out: &mut [Complex<f64>]) -> bool {
        let n = self.blades();
        let dynamic = Complex::new(-frequency * frequency * self.mass, frequency * self.damping);
        let diagonal = |j: usize| self.stiffness[j] + 2.0 * self.coupling + dynamic;
        let off = -self.coupling;
        match n {
            0 => return true,
            1 => {
                // One blade is its own neighbour: the coupling cancels.
                let d = self.stiffness[0] + dynamic;
                if d == Complex::new(0.0, 0.0) {
                    return false;
                }
                out[0] = self.force[0] / d;
                return true;
            }
            2 => {
                // Each blade is both neighbours of the other: off-diagonal 2 (−kc).
                let (a, b, c) = (diagonal(0), diagonal(1), 2.0 * off);
                let det = a * b - c * c;
                if det == Complex::new(0.0, 0.0) {
                    return false;
                }
                out[0] = (b * self.force[0] - c * self.force[1]) / det;
                out[1] = (a * self.force[1] - c * self.force[0]) / det;
                return true;
            }
            _ => {}
        }
        if off == Complex::new(0.0, 0.0) {
            // Decoupled: each blade alone (checked whole first, so that `out` stays as it was).
            if (0..n).any(|j| diagonal(j) == Complex::new(0.0, 0.0)) {
                return false;
            }
            for (j, o) in out.iter_mut().enumerate().take(n) {
                *o = self.force[j] / diagonal(j);
            }
            return true;
        }
        // Periodic tridiagonal: A = T + u v^T, T tridiagonal with its corners folded into the
        // diagonal, u = (γ, 0, …, 0, off), v = (1, 0, …, 0, off / γ).
        let gamma = -diagonal(0);
        let last = n - 1;
        let b = |j: usize| match j {
            0 => diagonal(0) - gamma,
            j if j == last => diagonal(last) - off * off / gamma,
            j => diagonal(j),
        };
        // Thomas, both right-hand sides at once: the force into x, u into z.
        let mut denom = b(0);
        if denom == Complex::new(0.0, 0.0) {
            return false;
        }
        self.x[0] = self.force[0] / denom;
        self.z[0] = gamma / denom;
        for j in 1..n {
            self.work[j] = off / denom;
            denom = b(j) - off * self.work[j];
            if denom == Complex::new(0.0, 0.0) {
                return false;
            }
            let u = if j == last {
                off
            } else {
                Complex::new(0.0, 0.0)
            };
            self.x[j] = (self.force[j] - off * self.x[j - 1]) / denom;
            self.z[j] = (u - off * self.z[j - 1]) / denom;
        }
        for j in (0..last).rev() {
            let w = self.work[j + 1];
            self.x[j] = self.x[j] - w * self.x[j + 1];
            self.z[j] = self.z[j] - w * self.z[j + 1];
        }
        let v_last = off / gamma;
        let den = Complex::new(1.0, 0.0) + self.z[0] + v_last * self.z[last];
        if den == Complex::new(0.0, 0.0) {
            return false;
        }
        let factor = (self.x[0] + v_last * self.x[last]) / den;
        for ((o, x), z) in out.iter_mut().zip(&self.x).zip(&self.z) {
            *o = x - factor * z;
        }
        true
    }
}

/// The phase β_j = 2π n j / N (rad, in [0, 2π)) of the excitation of blade j when the forcing
/// has nodal diameter n on a disc of N blades (n = 0: every blade in phase).
pub fn forcing_phase(blades: usize, nodal_diameter: usize, blade: usize) -> f64 {
    let turns = (blade % blades) * (nodal_diameter % blades) % blades;
    2.0 * PI * turns as f64 / blades as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Parameters;

    fn disc(blades: usize) -> BladedDisc {
        let sector = Parameters::default().model();
        let kc = 0.2 * sector.blade.stiffness;
        BladedDisc::tuned(sector, blades, kc)
    }

    fn close(a: f64, b: f64, rel: f64) -> bool {
        (a - b).abs() <= rel * a.abs().max(b.abs())
    }

    /// μ = 0: the blades are the linear cyclic chain, ω_n² = (k1 + 4 kc sin²(π n / N)) / m1,
    /// and every damper rings alone at sqrt(k2 / m2).
    #[test]
    fn free_blades_are_the_cyclic_chain() {
        for blades in [2, 7, 24] {
            let disc = disc(blades);
            let (b, d) = (disc.sector.blade, disc.sector.damper);
            for n in disc.nodal_diameters() {
                let s = (PI * n as f64 / blades as f64).sin();
                let chain = ((b.stiffness + 4.0 * disc.coupling_stiffness * s * s) / b.mass).sqrt();
                let alone = (d.stiffness / d.mass).sqrt();
                let mut expected = [chain, alone];
                expected.sort_by(f64::total_cmp);
                let got = disc.sector_modes(n, Contacts::Free);
                for (g, e) in got.iter().zip(expected) {
                    assert!(
                        close(*g, e, 1e-12),
                        "N = {blades}, n = {n}: {g} against {e}"
                    );
                }
            }
        }
    }

    /// Tuned, nodal diameter 0, stuck: the paper's single-blade stuck system (its reduction).
    #[test]
    fn diameter_zero_is_the_single_blade() {
        let disc = disc(24);
        let single = disc.sector.stuck_mode_frequencies();
        let got = disc.sector_modes(0, Contacts::Stuck);
        for (g, s) in got.iter().zip(single) {
            assert!(close(*g, s, 1e-12), "{g} against {s}");
        }
    }

    /// At n = N/2 the damper is not moved by two blades in antiphase: blade and damper ring
    /// apart, each with its contact springs.
    #[test]
    fn half_the_blades_decouple_blade_and_damper() {
        let disc = disc(24);
        let (b, d, kd) = (
            disc.sector.blade,
            disc.sector.damper,
            disc.sector.contact.stiffness,
        );
        let blade = ((b.stiffness + 4.0 * disc.coupling_stiffness + kd) / b.mass).sqrt();
        let damper = ((d.stiffness + kd) / d.mass).sqrt();
        let mut expected = [blade, damper];
        expected.sort_by(f64::total_cmp);
        let got = disc.sector_modes(12, Contacts::Stuck);
        for (g, e) in got.iter().zip(expected) {
            assert!(close(*g, e, 1e-12), "{g} against {e}");
        }
    }

    /// Tuned, the full 2N × 2N problem's frequencies are the per-diameter 2×2 ones, each n of
    /// 0 … N−1 once (n and N − n the pair of a standing mode), stuck and free, N even and odd.
    #[test]
    fn the_full_problem_is_the_union_of_the_diameters() {
        for blades in [7, 24] {
            let disc = disc(blades);
            for contacts in [Contacts::Stuck, Contacts::Free] {
                let mut per_diameter: Vec<f64> = (0..blades)
                    .flat_map(|n| disc.sector_modes(n, contacts))
                    .collect();
                per_diameter.sort_by(f64::total_cmp);
                let full = disc.modes(contacts);
                assert_eq!(full.len(), 2 * blades);
                for (f, p) in full.iter().zip(&per_diameter) {
                    assert!(
                        close(*f, *p, 1e-9),
                        "N = {blades}, {contacts:?}: {f} against {p}"
                    );
                }
            }
        }
    }

    /// Mistuned: the same deviation on every blade is the tuned disc of k1 (1 + δ)²; any
    /// deviations keep the trace of M^{-1} K, the sum of the squared frequencies.
    #[test]
    fn mistuning_keeps_what_it_must() {
        let tuned = disc(24);
        let uniform = tuned.clone().with_deviations(&[0.03; 24]);
        let mut stiffer = tuned.clone();
        stiffer.sector.blade.stiffness *= 1.03_f64.powi(2);
        let stiffer = BladedDisc::tuned(stiffer.sector, 24, tuned.coupling_stiffness);
        for (u, s) in uniform
            .modes(Contacts::Stuck)
            .iter()
            .zip(stiffer.modes(Contacts::Stuck))
        {
            assert!(close(*u, s, 1e-9), "{u} against {s}");
        }
        let deviations: Vec<f64> = (0..24).map(|j| 0.05 * ((j as f64) * 2.399).sin()).collect();
        let mistuned = tuned.clone().with_deviations(&deviations);
        let (b, d) = (tuned.sector.blade, tuned.sector.damper);
        let (kc, kd) = (tuned.coupling_stiffness, tuned.sector.contact.stiffness);
        let trace: f64 = mistuned
            .blade_stiffness
            .iter()
            .map(|k1| (k1 + 2.0 * kc + kd) / b.mass + (d.stiffness + kd) / d.mass)
            .sum();
        let sum: f64 = mistuned.modes(Contacts::Stuck).iter().map(|w| w * w).sum();
        assert!(close(sum, trace, 1e-9), "{sum} against {trace}");
        // Mistuning splits the tuned disc's double frequencies (n and N − n).
        let tuned_modes = tuned.modes(Contacts::Stuck);
        let split = mistuned.modes(Contacts::Stuck);
        let pairs = |w: &[f64]| w.windows(2).filter(|p| close(p[0], p[1], 1e-9)).count();
        assert!(
            pairs(&tuned_modes) >= 20,
            "the tuned disc has its double modes"
        );
        assert!(pairs(&split) < pairs(&tuned_modes), "mistuning splits them");
    }
}
