//! Mistuning statistics of the bladed disc: the amplification factor of the worst blade, its
//! Monte Carlo over random mistuning, and the pieces that make such a study shardable.
//!
//! **Amplification factor** (papers differ; this is ours): for one mistuning sample, forced in
//! nodal diameter n with amplitude F0 and damped as the tuned disc is,
//!
//! ```text
//! AF = max over blades j and over the band Ω ∈ [Ω_from, Ω_to] of |Y1_j(Ω)|
//!      / max over the band of the tuned disc's |Y1(Ω)| (every tuned blade the same),
//! ```
//!
//! the blades' fundamentals. The maxima are taken on the band's grid and then refined by a
//! golden-section search between the grid's neighbours of the largest, so that a resonance
//! between two grid points is not missed by the grid's spacing.
//!
//! Two models ([`StudyModel`]): the dampers' contacts free (μ = 0, the linear chain of
//! [`FreeChain`]), or the dampers' friction at the parameters' F0, μ and disc speed, each
//! sample's full annulus continued over the band by the disc's harmonic balance
//! ([`crate::analysis::disc_balance`]; the tuned disc by its cyclic sector). With friction the
//! maximum is taken on the continued curve's points and then refined by golden section on the
//! worst blade between the neighbours of its largest point, each trial a Newton solve from
//! that point ([`friction_peak`]); at a fold (Ω not increasing through the three points) the
//! curve's point is kept.
//!
//! **Samples.** Sample i of seed s draws blade j's deviation from its own stream
//! ([`Parameters::sample_deviations`]), corrected to zero mean: each sample is reproducible
//! alone, so a study splits into shards that are independent by construction, and merging them
//! is concatenating their samples in index order.

use crate::analysis::disc_balance::{DiscBalance, Reduction};
use crate::analysis::harmonic_balance::{HbError, HbSettings, SweepKind};
use crate::config::Parameters;
use crate::model::bladed_disc::{BladedDisc, ChainDamping, Contacts, FreeChain};
use nalgebra::Complex;
use serde::{Deserialize, Serialize};

/// The band of excitation frequency over which the maxima are taken: `points` frequencies from
/// `from` to `to` (rad/s), evenly spaced.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// Lowest frequency (rad/s).
    pub from: f64,
    /// Highest frequency (rad/s).
    pub to: f64,
    /// Grid points (at least 3).
    pub points: usize,
}

impl Band {
    /// Frequency of grid point `i` (rad/s).
    pub fn at(&self, i: usize) -> f64 {
        self.from + (self.to - self.from) * i as f64 / (self.points - 1) as f64
    }

    /// The band around the free chain's family of `disc` (nodal diameters 0 to N/2), widened
    /// by `spread` (relative) on each side for the blades' scatter: every resonance of a
    /// mistuned disc whose blades deviate by less than `spread` lies in it.
    pub fn around(disc: &BladedDisc, spread: f64, points: usize) -> Self {
        let (low, high) = disc
            .nodal_diameters()
            .map(|n| disc.sector_modes(n, Contacts::Free))
            .fold((f64::INFINITY, 0.0f64), |(lo, hi), [w, _]| {
                (lo.min(w), hi.max(w))
            });
        Band {
            from: low * (1.0 - spread),
            to: high * (1.0 + spread),
            points,
        }
    }
}

/// The largest blade amplitude of one sample over a band, and where it is.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BandPeak {
    /// |Y1| of the worst blade there (m).
    pub amplitude: f64,
    /// The worst blade.
    pub blade: usize,
    /// The frequency (rad/s).
    pub frequency: f64,
}

/// Blades refined, at most: those of the largest grid maxima.
const REFINED: usize = 8;
/// A blade is refined if its grid maximum is at least this fraction of the grid's largest: a
/// resonance that the grid's spacing straddles shows lower on the grid than it is.
const REFINED_FRACTION: f64 = 0.25;
/// Golden-section steps of a refinement: the bracket of two grid spacings shrinks 0.618^60,
/// 3e-13 of it.
const GOLDEN_STEPS: usize = 60;

/// The worst blade's peak of `chain` over `band`. On the grid, each blade's largest amplitude
/// and where; then, for the blades whose grid maximum is at least a quarter of the largest
/// (the eight largest), that blade's amplitude refined by golden section between the grid
/// neighbours of its maximum; the largest of them. Per blade, not of the largest blade
/// amplitude: blades whose resonances lie closer than a grid spacing (nearly equal blades)
/// make the largest amplitude multimodal between grid points, while each blade's own is not.
/// The grid should resolve the resonances' widths.
pub fn peak(chain: &mut FreeChain, band: &Band) -> BandPeak {
    let n = chain.blades();
    let mut y = vec![Complex::new(0.0, 0.0); n];
    // Each blade's grid maximum: (amplitude, grid index).
    let mut per_blade = vec![(f64::NEG_INFINITY, 0usize); n];
    for i in 0..band.points {
        if !chain.solve(band.at(i), &mut y) {
            continue;
        }
        for (m, v) in per_blade.iter_mut().zip(&y) {
            let a = v.norm();
            if a > m.0 {
                *m = (a, i);
            }
        }
    }
    let top = per_blade
        .iter()
        .map(|m| m.0)
        .fold(f64::NEG_INFINITY, f64::max);
    if !top.is_finite() {
        // No finite value on the grid (a singular chain everywhere): NaN, said by the caller.
        return BandPeak {
            amplitude: f64::NAN,
            blade: 0,
            frequency: f64::NAN,
        };
    }
    let mut blades: Vec<usize> = (0..n)
        .filter(|&j| per_blade[j].0 >= REFINED_FRACTION * top)
        .collect();
    blades.sort_by(|&a, &b| per_blade[b].0.total_cmp(&per_blade[a].0));
    blades.truncate(REFINED);
    let mut best = BandPeak {
        amplitude: f64::NEG_INFINITY,
        blade: 0,
        frequency: band.from,
    };
    for j in blades {
        let p = refine(chain, band, j, per_blade[j], &mut y);
        if p.amplitude > best.amplitude {
            best = p;
        }
    }
    best
}

/// The largest of `f` on `[a, b]` by `steps` golden-section steps, and where: the better of
/// the last two trial points (a NaN trial counts as smaller).
fn golden_max(mut f: impl FnMut(f64) -> f64, mut a: f64, mut b: f64, steps: usize) -> (f64, f64) {
    let ratio = (5f64.sqrt() - 1.0) / 2.0;
    let (mut c, mut d) = (b - ratio * (b - a), a + ratio * (b - a));
    let (mut fc, mut fd) = (f(c), f(d));
    for _ in 0..steps {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - ratio * (b - a);
            fc = f(c);
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + ratio * (b - a);
            fd = f(d);
        }
    }
    if fc > fd { (fc, c) } else { (fd, d) }
}

/// Blade `j`'s amplitude, its grid maximum `at` (amplitude, grid index), refined by golden
/// section between the grid neighbours.
fn refine(
    chain: &mut FreeChain,
    band: &Band,
    j: usize,
    at: (f64, usize),
    y: &mut [Complex<f64>],
) -> BandPeak {
    let i = at.1;
    let (a, b) = (
        band.at(i.saturating_sub(1)),
        band.at((i + 1).min(band.points - 1)),
    );
    let f = |w: f64| {
        if chain.solve(w, y) {
            y[j].norm()
        } else {
            f64::NAN
        }
    };
    let (refined, w) = golden_max(f, a, b, GOLDEN_STEPS);
    let (amplitude, frequency) = if refined > at.0 {
        (refined, w)
    } else {
        (at.0, band.at(i))
    };
    BandPeak {
        amplitude,
        blade: j,
        frequency,
    }
}

/// One mistuning sample's result.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct MistuningSample {
    /// Its index (its deviations are [`Parameters::sample_deviations`] of it).
    pub index: u64,
    /// Its amplification factor.
    pub af: f64,
    /// Its worst blade's peak.
    pub peak: BandPeak,
}

/// What a study solves per sample (module docs).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StudyModel {
    /// The dampers' contacts free (μ = 0): the linear chain damped as given, on the band's grid.
    Free(ChainDamping),
    /// The dampers' friction: each sample's full annulus by harmonic balance of `harmonics`
    /// H, continued over the band with at least `band.points` points.
    Friction {
        /// Harmonics H.
        harmonics: usize,
    },
}

/// A sample whose balance failed, and why.
#[derive(Debug, Clone, PartialEq)]
pub struct SampleError {
    /// The sample's index; `None` for the study's tuned disc.
    pub index: Option<u64>,
    /// The balance's failure.
    pub error: HbError,
}

impl std::fmt::Display for SampleError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.index {
            Some(i) => write!(f, "mistuning sample {i}: {}", self.error),
            None => write!(f, "the study's tuned disc: {}", self.error),
        }
    }
}

impl std::error::Error for SampleError {}

/// The most points a friction sample's continuation is asked for (the continuation's own
/// bound).
const MAX_FRICTION_POINTS: usize = 100_000;

/// Golden-section steps of a friction peak's refinement, each a Newton solve: the bracket of
/// two curve steps shrinks 0.618^24, 1e-5 of it.
const FRICTION_GOLDEN_STEPS: usize = 24;

/// The worst blade's peak of the balance `hb` over `band`, continued with at least
/// `band.points` points (four times that if the continuation stalls) and refined on the worst
/// blade (module docs).
pub fn friction_peak(hb: &DiscBalance, band: &Band) -> Result<BandPeak, HbError> {
    // A curve whose kinks take more than the continuation's 20 points per point asked for is
    // tried once more with four times the points (a sample of a study is not given up lightly).
    let curve = match hb.continuation(band.from, band.to, band.points) {
        Err(HbError::Stalled { .. }) => hb.continuation(
            band.from,
            band.to,
            (4 * band.points).min(MAX_FRICTION_POINTS),
        )?,
        other => other?,
    };
    let Some((k, (j, a))) = curve
        .iter()
        .map(|p| p.worst_blade())
        .enumerate()
        .max_by(|x, y| x.1.1.total_cmp(&y.1.1))
    else {
        return Err(HbError::Stalled {
            omega: band.from,
            points: 0,
        });
    };
    let best = BandPeak {
        amplitude: a,
        blade: j,
        frequency: curve[k].omega,
    };
    if k == 0 || k + 1 >= curve.len() {
        return Ok(best);
    }
    let (lo, mid, hi) = (curve[k - 1].omega, curve[k].omega, curve[k + 1].omega);
    if !(lo < mid && mid < hi) {
        return Ok(best);
    }
    let guess = hb.unknowns_of(&curve[k]);
    let f = |w: f64| {
        hb.solve(w, Some(&guess))
            .map_or(f64::NAN, |s| s.blade_fundamental(j).norm())
    };
    let (refined, w) = golden_max(f, lo, hi, FRICTION_GOLDEN_STEPS);
    Ok(if refined > best.amplitude {
        BandPeak {
            amplitude: refined,
            blade: j,
            frequency: w,
        }
    } else {
        best
    })
}

/// A mistuning study of the disc of `p` (blades, coupling, forcing's nodal diameter,
/// amplitude, σ and seed), of the model `model`, over `band`.
#[derive(Debug, Clone)]
pub struct Study {
    disc: BladedDisc,
    nodal_diameter: usize,
    amplitude: f64,
    model: StudyModel,
    /// The chain's damping (the free model's; viscous under friction, unused).
    damping: ChainDamping,
    band: Band,
    params: Parameters,
    /// The tuned disc's peak over the band.
    pub tuned: BandPeak,
}

impl Study {
    /// The study of `p` (its mistuning drawn per sample; `disc.stiffness_deviations` is not
    /// used).
    pub fn new(p: &Parameters, damping: ChainDamping, band: Band) -> Self {
        let mut s = Self::unsolved(p, StudyModel::Free(damping), band);
        s.tuned = peak(&mut s.chain(), &band);
        s
    }

    /// The study of `p` with the dampers' friction (module docs): the tuned disc's peak by its
    /// cyclic sector, each sample's over the full annulus, by harmonic balance of `harmonics`
    /// H. Errors: the balance's settings, and the tuned disc's curve.
    pub fn with_friction(
        p: &Parameters,
        harmonics: usize,
        band: Band,
    ) -> Result<Self, SampleError> {
        let mut s = Self::unsolved(p, StudyModel::Friction { harmonics }, band);
        let tuned = |error| SampleError { index: None, error };
        let hb = s
            .balance(s.disc.clone(), Reduction::Cyclic)
            .map_err(tuned)?;
        s.tuned = friction_peak(&hb, &band).map_err(tuned)?;
        // Every sample's problem is checked here once (the unknowns' bound, say).
        s.balance(s.disc.clone(), Reduction::FullAnnulus)
            .map_err(tuned)?;
        Ok(s)
    }

    fn unsolved(p: &Parameters, model: StudyModel, band: Band) -> Self {
        let mut tuned_params = p.clone();
        tuned_params.disc.stiffness_deviations = vec![0.0; p.disc.blades.max(1) as usize];
        Self {
            disc: tuned_params.bladed_disc(),
            nodal_diameter: p.nodal_diameter().unwrap_or(0),
            amplitude: p.excitation.amplitude,
            model,
            damping: match model {
                StudyModel::Free(d) => d,
                StudyModel::Friction { .. } => ChainDamping::Viscous,
            },
            band,
            params: p.clone(),
            tuned: BandPeak {
                amplitude: f64::NAN,
                blade: 0,
                frequency: f64::NAN,
            },
        }
    }

    /// The model.
    pub fn model(&self) -> StudyModel {
        self.model
    }

    /// The balance of `disc` under this study's forcing at the disc speed of its parameters.
    fn balance(&self, disc: BladedDisc, reduction: Reduction) -> Result<DiscBalance, HbError> {
        let harmonics = match self.model {
            StudyModel::Friction { harmonics } => harmonics,
            StudyModel::Free(_) => 1,
        };
        DiscBalance::new(
            disc,
            self.nodal_diameter,
            self.amplitude,
            SweepKind::Frequency {
                disc_speed: self.params.disc.speed,
            },
            HbSettings {
                harmonics,
                ..HbSettings::default()
            },
            reduction,
        )
    }

    /// The band.
    pub fn band(&self) -> &Band {
        &self.band
    }

    fn chain(&self) -> FreeChain {
        FreeChain::new(
            &self.disc,
            self.nodal_diameter,
            self.amplitude,
            self.damping,
        )
    }

    /// Sample `index` on `chain` (this study's; the free model's).
    fn sample(&self, chain: &mut FreeChain, index: u64) -> Result<MistuningSample, SampleError> {
        let k1 = self.disc.sector.blade.stiffness;
        let deviations = self.params.sample_deviations(index);
        let peak = match self.model {
            StudyModel::Free(_) => {
                chain.set_deviations(k1, &deviations);
                peak(chain, &self.band)
            }
            StudyModel::Friction { .. } => {
                let disc = self.disc.clone().with_deviations(&deviations);
                self.balance(disc, Reduction::FullAnnulus)
                    .and_then(|hb| friction_peak(&hb, &self.band))
                    .map_err(|error| SampleError {
                        index: Some(index),
                        error,
                    })?
            }
        };
        Ok(MistuningSample {
            index,
            af: peak.amplitude / self.tuned.amplitude,
            peak,
        })
    }

    /// Samples `indices`, in their order, on this thread; the first failure stops it.
    pub fn run(
        &self,
        indices: impl Iterator<Item = u64>,
    ) -> Result<Vec<MistuningSample>, SampleError> {
        let mut chain = self.chain();
        indices.map(|i| self.sample(&mut chain, i)).collect()
    }

    /// Samples `indices`, in their order, on every core (rayon): the same samples as
    /// [`run`](Self::run), bit for bit (each is computed alone).
    pub fn run_parallel(
        &self,
        indices: impl Iterator<Item = u64>,
    ) -> Result<Vec<MistuningSample>, SampleError> {
        use rayon::prelude::*;
        let indices: Vec<u64> = indices.collect();
        indices
            .par_iter()
            .map_init(|| self.chain(), |chain, &i| self.sample(chain, i))
            .collect()
    }
}

/// Whitehead's bound on the amplification factor of a disc of N blades with one mode per blade
/// (light damping): (1 + √N) / 2.
pub fn whitehead_bound(blades: usize) -> f64 {
    (1.0 + (blades as f64).sqrt()) / 2.0
}

/// The q-quantile of `values` (0 ≤ q ≤ 1), interpolated linearly between order statistics
/// (Hyndman and Fan's type 7, R's and NumPy's default); NaN if there are none.
pub fn quantile(values: &[f64], q: f64) -> f64 {
    if values.is_empty() {
        return f64::NAN;
    }
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * q.clamp(0.0, 1.0);
    let (lo, frac) = (h.floor() as usize, h - h.floor());
    if lo + 1 < v.len() {
        v[lo] + frac * (v[lo + 1] - v[lo])
    } else {
        v[lo]
    }
}

/// The standard deviation of the q-quantile of `values` by the bootstrap: `resamples`
/// resamples with replacement, drawn from ChaCha8 of `seed` (reproducible).
pub fn bootstrap_sd(values: &[f64], q: f64, resamples: usize, seed: u64) -> f64 {
    use rand::{RngExt, SeedableRng};
    if values.len() < 2 || resamples < 2 {
        return f64::NAN;
    }
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut resample = vec![0.0; values.len()];
    let estimates: Vec<f64> = (0..resamples)
        .map(|_| {
            for r in resample.iter_mut() {
                *r = values[rng.random_range(0..values.len())];
            }
            quantile(&resample, q)
        })
        .collect();
    let mean = estimates.iter().sum::<f64>() / resamples as f64;
    (estimates.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / (resamples - 1) as f64).sqrt()
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::bladed_disc::Contacts;

    fn disc_params(blades: i64, kc_over_k1: f64, scatter: f64) -> Parameters {
        let mut p = Parameters::default();
        p.disc.blades = blades;
        p.disc.coupling_stiffness = kc_over_k1 * p.blade.stiffness;
        p.mistuning.scatter = scatter;
        p.mistuning.seed = 3;
        p
    }

    /// The O(N) chain solve is the full complex solve's blades (contacts free), mistuned, at
    /// N = 1, 2, 3 and 7, in and out of resonance.
    #[test]
    fn the_free_chain_is_the_complex_solve() {
        for blades in [1, 2, 3, 7] {
            let p = disc_params(blades, 0.05, 0.04);
            let disc = p.bladed_disc();
            let mut chain =
                FreeChain::new(&disc, 1 % blades as usize, 400.0, ChainDamping::Viscous);
            let mut y = vec![Complex::new(0.0, 0.0); blades as usize];
            for w in [500.0, 880.0, 894.0, 905.0, 1300.0] {
                assert!(chain.solve(w, &mut y));
                let full = disc
                    .linear_response(Contacts::Free, w, 1 % blades as usize, 400.0)
                    .unwrap();
                let scale = full.blades.iter().map(|v| v.norm()).fold(0.0, f64::max);
                for (a, b) in y.iter().zip(&full.blades) {
                    assert!(
                        (a - b).norm() < 1e-12 * scale,
                        "N = {blades}, w = {w}: {a} against {b}"
                    );
                }
            }
        }
    }

    /// AF = 1 without mistuning; with the blades decoupled (kc = 0) and hysteretic damping,
    /// AF = max_j k1 / k1_j (the softest blade's resonance, F0 / (k1_j η), over the tuned
    /// F0 / (k1 η)), to 1e-9.
    #[test]
    fn af_is_one_tuned_and_the_softest_blade_decoupled() {
        let band = |p: &Parameters| {
            let mut t = p.clone();
            t.disc.stiffness_deviations = vec![0.0; p.disc.blades as usize];
            Band::around(&t.bladed_disc(), 0.2, 400)
        };
        let tuned = disc_params(10, 0.05, 0.0);
        let s = Study::new(&tuned, ChainDamping::Hysteretic(0.002), band(&tuned));
        assert!(s.run(0..3).unwrap().iter().all(|x| x.af == 1.0));
        let p = disc_params(10, 0.0, 0.03);
        let study = Study::new(&p, ChainDamping::Hysteretic(0.002), band(&p));
        for x in study.run(0..20).unwrap() {
            let d = p.sample_deviations(x.index);
            let expected = d.iter().map(|d| (1.0 + d).powi(-2)).fold(0.0, f64::max);
            assert!(
                (x.af - expected).abs() < 1e-9 * expected,
                "sample {}: AF {} against {expected}",
                x.index,
                x.af
            );
            let softest = d
                .iter()
                .enumerate()
                .min_by(|a, b| a.1.total_cmp(b.1))
                .unwrap()
                .0;
            assert_eq!(x.peak.blade, softest);
        }
    }

    /// Whitehead's bound holds for every sample, N = 10 and 24, from weak to moderate coupling,
    /// while mistuning does amplify (some sample above 1.2 where the coupling is weak against
    /// the scatter); strong coupling brings AF to 1, as 1 / kc.
    #[test]
    fn whiteheads_bound_holds_and_strong_coupling_removes_the_amplification() {
        assert!((whitehead_bound(10) - 2.0811).abs() < 1e-4);
        assert!((whitehead_bound(24) - 2.9495).abs() < 1e-4);
        for blades in [10, 24] {
            let mut largest: f64 = 0.0;
            for kc in [1e-3, 1e-2, 3e-2, 0.1] {
                let p = disc_params(blades, kc, 0.02);
                let band = {
                    let mut t = p.clone();
                    t.disc.stiffness_deviations = vec![0.0; blades as usize];
                    Band::around(&t.bladed_disc(), 0.1, 2000)
                };
                let study = Study::new(&p, ChainDamping::Hysteretic(0.001), band);
                for x in study.run_parallel(0..40).unwrap() {
                    assert!(
                        x.af <= whitehead_bound(blades as usize),
                        "N = {blades}, kc = {kc}: AF {}",
                        x.af
                    );
                    largest = largest.max(x.af);
                }
            }
            assert!(
                largest > 1.2,
                "N = {blades}: mistuning amplifies ({largest})"
            );
            // Strong coupling: the mistuned modes are the tuned ones perturbed by δ k1 / kc,
            // and AF goes to 1 as 1 / kc. Diameter 0, not degenerate (mistuning does not split
            // it into two standing modes).
            let mut gaps = Vec::new();
            for kc in [3.0, 30.0, 300.0] {
                let mut p = disc_params(blades, kc, 0.02);
                p.excitation.nodal_diameter = 0;
                let w0 = (p.blade.stiffness / p.blade.mass).sqrt();
                let band = Band {
                    from: 0.9 * w0,
                    to: 1.1 * w0,
                    points: 2000,
                };
                let study = Study::new(&p, ChainDamping::Hysteretic(0.001), band);
                let gap = study
                    .run(0..10)
                    .unwrap()
                    .iter()
                    .map(|x| (x.af - 1.0).abs())
                    .fold(0.0, f64::max);
                gaps.push(gap);
            }
            // A decade of kc takes |AF - 1| down by about ten (at least five asserted).
            assert!(
                gaps[1] < gaps[0] / 5.0 && gaps[2] < gaps[1] / 5.0 && gaps[2] < 0.005,
                "N = {blades}: |AF - 1| {gaps:?}"
            );
            eprintln!("N = {blades}: |AF - 1| at kc = 3, 30, 300 k1: {gaps:?}");
        }
    }

    /// The friction study's machinery against what it must reduce to: with μ = 0 (the dampers
    /// decoupled, the blades viscous) every sample's AF is the free chain's, the continued and
    /// refined curve's peak against the grid's golden-refined one; and with zero scatter the
    /// full annulus's peak is the cyclic sector's (AF = 1).
    #[test]
    fn the_friction_study_reduces_to_the_free_chain_and_to_the_tuned_disc() {
        let mut p = disc_params(4, 0.2, 0.03);
        p.contact.friction_coefficient = 0.0;
        p.excitation.amplitude = 40.0;
        let band = Band {
            from: 800.0,
            to: 1100.0,
            points: 40,
        };
        let friction = Study::with_friction(&p, 2, band).unwrap();
        let free = Study::new(
            &p,
            ChainDamping::Viscous,
            Band {
                points: 3000,
                ..band
            },
        );
        let rel = |a: f64, b: f64| (a - b).abs() / b;
        let e = rel(friction.tuned.amplitude, free.tuned.amplitude);
        eprintln!("tuned peak: {e:.1e} from the chain's");
        assert!(e < 1e-10, "tuned: {e:.1e}");
        let (a, b) = (friction.run(0..6).unwrap(), free.run(0..6).unwrap());
        for (x, y) in a.iter().zip(&b) {
            let e = rel(x.af, y.af);
            eprintln!(
                "sample {}: AF {:.6} against {:.6} ({e:.1e})",
                x.index, x.af, y.af
            );
            assert!(e < 1e-10, "sample {}: {} against {}", x.index, x.af, y.af);
            assert_eq!(x.peak.blade, y.peak.blade);
        }
        assert!(a.iter().any(|x| x.af > 1.01), "mistuned samples amplify");
        // Zero scatter, with friction: every sample is the tuned disc over the full annulus.
        let mut tuned = disc_params(4, 0.2, 0.0);
        tuned.excitation.amplitude = 40.0;
        let study = Study::with_friction(&tuned, 2, band).unwrap();
        for x in study.run(0..2).unwrap() {
            eprintln!("tuned sample {}: AF - 1 = {:.1e}", x.index, x.af - 1.0);
            assert!((x.af - 1.0).abs() < 1e-10, "{}", x.af);
        }
    }

    /// A sample is the same alone, in a run and in a parallel run: shards are independent.
    #[test]
    fn a_sample_is_the_same_however_it_is_run() {
        let p = disc_params(12, 0.02, 0.03);
        let band = Band {
            from: 850.0,
            to: 950.0,
            points: 300,
        };
        let study = Study::new(&p, ChainDamping::Viscous, band);
        let all = study.run_parallel(0..16).unwrap();
        assert_eq!(all, study.run(0..16).unwrap());
        assert_eq!(study.run([9].into_iter()).unwrap()[0], all[9]);
        assert_eq!(
            p.sample_deviations(0),
            p.stiffness_deviations(),
            "sample 0 is the disc's own"
        );
        assert_ne!(p.sample_deviations(1), p.sample_deviations(0));
        let d = p.sample_deviations(5);
        assert!(d.iter().sum::<f64>().abs() < 1e-15, "zero mean");
    }

    /// The quantile interpolates between order statistics (type 7); the bootstrap's standard
    /// deviation shrinks as the samples grow.
    #[test]
    fn quantile_and_bootstrap() {
        let v: Vec<f64> = (1..=5).map(f64::from).collect();
        assert_eq!(quantile(&v, 0.5), 3.0);
        assert_eq!(quantile(&v, 0.95), 4.8);
        assert_eq!(quantile(&v, 1.0), 5.0);
        assert!(quantile(&[], 0.5).is_nan());
        let many: Vec<f64> = (0..4000)
            .map(|i| ((i * 7919) % 1000) as f64 / 1000.0)
            .collect();
        let (small, large) = (
            bootstrap_sd(&many[..200], 0.95, 200, 1),
            bootstrap_sd(&many, 0.95, 200, 1),
        );
        assert!(large < small, "{large} against {small}");
        assert_eq!(bootstrap_sd(&many, 0.95, 200, 1), large, "reproducible");
    }
}
