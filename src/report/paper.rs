//! The paper's Section 3 as a library: its parameter cases (Tables 2 and 3, with and without
//! Coriolis), its three sweeps (Tables 4, 5, 6), the steady cases computed from them, and its
//! conclusions checked on our results (what `blade_sim paper` reports in `report.html` and
//! `headline.json`).
//!
//! The paper's Tables 2 and 3 (the parameters of Fig. 5-8 and 10) are missing from our copy;
//! Table 2 is taken as the paper's defaults (Table 1 with Table 5's m2, m3 and Tables 4/6's
//! k2 = 8e5 N/m, F0 = 400 N), and Table 3 as the heavy-damper, low-excitation corner of the
//! sweeps (m3 = 0.08 kg, m2 = 0.089 kg, F0 = 200 N). See [`TABLE3`].

use crate::analysis::AnalysisError;
use crate::analysis::expression::Link;
use crate::analysis::record::{Columns, Record};
use crate::analysis::run::{AnalysisOptions, RunAnalysis, simulate};
use crate::analysis::steady_response::SteadyResponse;
use crate::analysis::sweep::{Sweep, SweepPoint};
use crate::config::{ConfigErrors, ParameterSet, Parameters, Value};

/// Our stand-in for the paper's missing Table 3 (Fig. 7 and 8), on top of Table 2.
pub const TABLE3: [(&str, f64); 3] = [
    ("damper.mass", 0.08),
    ("damper.equivalent_mass", 0.089),
    ("excitation.amplitude", 200.0),
];

/// Table 3 on top of `table2`.
pub fn table3(table2: &Parameters) -> Result<Parameters, ConfigErrors> {
    let values: Vec<(&str, Value)> = TABLE3
        .iter()
        .map(|(n, v)| (*n, Value::Double(*v)))
        .collect();
    table2.with_values(values.iter().map(|(n, v)| (*n, v)))
}

/// The four steady cases' parameters, in [`CASE_NAMES`] order, from Table 2's (`base`).
pub fn case_parameters(base: &Parameters) -> Result<[Parameters; 4], ConfigErrors> {
    let no_coriolis = |p: &Parameters| p.with_values([("contact.coriolis", &Value::Bool(false))]);
    let t3 = table3(base)?;
    let (base_nc, t3_nc) = (no_coriolis(base)?, no_coriolis(&t3)?);
    Ok([base.clone(), base_nc, t3, t3_nc])
}

/// The analysis options of the paper's runs: `p`'s, with the bisection checked against the
/// linear scan.
pub fn options(p: &Parameters) -> AnalysisOptions {
    let mut o = AnalysisOptions::for_parameters(p);
    o.cross_check = true;
    o
}

/// The paper's three sweeps (Tables 4, 5, 6) with `points` points each (at least 2).
pub fn sweeps(points: usize) -> Result<Vec<PaperSweep>, String> {
    if points < 2 {
        return Err(format!(
            "{points} points per sweep: at least 2 (a sweep from one end to the other)"
        ));
    }
    let s = |e: &dyn std::fmt::Display| e.to_string();
    let m3 = Sweep::range("damper.mass", 0.04, 0.08, points)
        .map_err(|e| s(&e))?
        .with_link(Link::parse("damper.equivalent_mass=damper.mass+0.009").map_err(|e| s(&e))?);
    let k2 = Sweep::range("damper.stiffness", 6e5, 1e6, points).map_err(|e| s(&e))?;
    let f0 = Sweep::range("excitation.amplitude", 200.0, 800.0, points).map_err(|e| s(&e))?;
    Ok(vec![
        (
            "m3",
            "Table 4: damper mass (m₂ = m₃ + 0.009 kg)",
            [11, 12],
            m3,
        ),
        ("k2", "Table 5: damper stiffness", [13, 14], k2),
        ("F0", "Table 6: excitation amplitude", [15, 16], f0),
    ])
}

/// One steady case of the paper (Table 2 or 3, with or without Coriolis): its record, the run's
/// analysis and the steady response.
pub struct SteadyCase {
    /// The recorded run.
    pub record: Record,
    /// Its analysis.
    pub run: RunAnalysis,
    /// Its steady response.
    pub steady: SteadyResponse,
}

impl SteadyCase {
    /// Simulates `p` (every column) and analyses it with [`options`].
    pub fn compute(p: &Parameters) -> Result<Self, AnalysisError> {
        let run = simulate(p, Columns::Full, &mut |_, _| {})?;
        let options = options(p);
        let analysis = RunAnalysis::new(&run.record, &options)?;
        let steady = SteadyResponse::new(
            &run.record,
            options.period,
            analysis.damped.steady_state.time,
        )?;
        Ok(SteadyCase {
            record: run.record,
            run: analysis,
            steady,
        })
    }
}

/// One of the paper's sweeps: (name, title, figure numbers, the sweep).
pub type PaperSweep = (&'static str, &'static str, [u8; 2], Sweep);

/// The steady cases, in the order [`conclusions`] reads them.
pub const CASE_NAMES: [&str; 4] = [
    "Table 2, with Coriolis",
    "Table 2, without Coriolis",
    "Table 3, with Coriolis",
    "Table 3, without Coriolis",
];

/// One of the paper's qualitative conclusions, checked on our results.
pub struct Check {
    /// The claim, with the figures it is read from.
    pub claim: &'static str,
    /// Whether it holds in our results.
    pub holds: Verdict,
    /// The numbers it is judged on.
    pub evidence: String,
}

/// How far a claim holds.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Verdict {
    /// It holds.
    Holds,
    /// It holds in part.
    Partly,
    /// It does not hold.
    DoesNotHold,
}

impl Verdict {
    /// In words.
    pub fn text(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Partly => "holds in part",
            Verdict::DoesNotHold => "does not hold",
        }
    }
}

/// Spearman's rank correlation of y against x (-).
pub fn spearman(pairs: &[(f64, f64)]) -> f64 {
    let rank = |v: Vec<f64>| {
        let mut idx: Vec<usize> = (0..v.len()).collect();
        idx.sort_by(|&a, &b| v[a].total_cmp(&v[b]));
        let mut r = vec![0.0; v.len()];
        for (k, &i) in idx.iter().enumerate() {
            r[i] = k as f64;
        }
        r
    };
    let n = pairs.len() as f64;
    if n < 3.0 {
        return f64::NAN;
    }
    let rx = rank(pairs.iter().map(|p| p.0).collect());
    let ry = rank(pairs.iter().map(|p| p.1).collect());
    let d2: f64 = rx.iter().zip(&ry).map(|(a, b)| (a - b) * (a - b)).sum();
    1.0 - 6.0 * d2 / (n * (n * n - 1.0))
}

/// (x, rate) pairs of a sweep for one rate.
fn rate_pairs(
    points: &[SweepPoint],
    f: &dyn Fn(&crate::analysis::sweep::PointAnalysis) -> Option<f64>,
) -> Vec<(f64, f64)> {
    points
        .iter()
        .filter_map(|p| p.outcome.as_ref().ok().and_then(f).map(|v| (p.abscissa, v)))
        .collect()
}

/// The paper's qualitative conclusions, each checked on the steady cases (Tables 2 and 3, with
/// and without Coriolis, in [`CASE_NAMES`] order) and the sweeps of Tables 4-6.
pub fn conclusions(
    cases: &[SteadyCase],
    sweeps: &[PaperSweep],
    results: &[Vec<SweepPoint>],
) -> Vec<Check> {
    let mut checks = Vec::new();
    // 1. Only odd harmonics.
    let even = |c: &SteadyCase| {
        (
            c.steady.harmonics_y1.largest_even,
            c.steady.harmonics_f1.largest_even,
        )
    };
    let (e2c, f2c) = even(&cases[0]);
    let (e2n, f2n) = even(&cases[1]);
    let (e3c, f3c) = even(&cases[2]);
    let (e3n, f3n) = even(&cases[3]);
    let max_with = e2c.max(f2c).max(e3c).max(f3c);
    let max_without = e2n.max(f2n).max(e3n).max(f3n);
    checks.push(Check {
        claim: "Only odd multiples of f_e appear in the spectra of y1 and f1 (Fig. 6, 8)",
        holds: if max_with < 1e-3 {
            Verdict::Holds
        } else if max_without < 1e-6 {
            Verdict::Partly
        } else {
            Verdict::DoesNotHold
        },
        evidence: format!(
            "Without Coriolis the largest even harmonic is {:.1e} of the fundamental (y1 and f1, \
             Tables 2 and 3): numerically zero. With Coriolis, N = m3(l2ω² − 2ωẏ2) varies at f_e \
             and the slip force ±μN gets even harmonics: largest even harmonic / fundamental = \
             {:.2} % (y1) and {:.2} % (f1) for Table 2, {:.2} % (y1) and {:.2} % (f1) for Table 3.",
            max_without,
            100.0 * e2c,
            100.0 * f2c,
            100.0 * e3c,
            100.0 * f3c
        ),
    });
    // 2. Period T.
    let worst_t = cases
        .iter()
        .map(|c| c.steady.portrait.periodicity.at_period)
        .fold(0.0, f64::max);
    let least_half = cases
        .iter()
        .map(|c| {
            c.steady
                .portrait
                .periodicity
                .at_half_period
                .min(c.steady.portrait.periodicity.at_third_period)
        })
        .fold(f64::INFINITY, f64::min);
    let non_harmonic = cases
        .iter()
        .map(|c| c.steady.harmonics_y1.largest_non_harmonic)
        .fold(0.0, f64::max);
    checks.push(Check {
        claim: "The steady motion is periodic with minimum period T = 2π/ω0; no fractional frequencies, bifurcation or chaos",
        holds: if worst_t < 1e-5 && least_half > 0.1 {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        },
        evidence: format!(
            "rms(y1(t) − y1(t − T)) / rms(y1) ≤ {worst_t:.1e} over the last 5 periods in all four \
             cases, against ≥ {least_half:.2} at T/2 and T/3; the largest spectral line of y1 off \
             the harmonics is {non_harmonic:.1e} of the fundamental. (In f1, lines near 2e-5 of \
             the fundamental between the harmonics are aliases of f1's high harmonics: the sample \
             rate is 523.6 f_e, not a multiple of f_e.)"
        ),
    });
    // 3. Asymmetric loops.
    let asym = |c: &SteadyCase| c.steady.hysteresis.force_asymmetry;
    checks.push(Check {
        claim: "With Coriolis the hysteresis loop is not symmetrical (Fig. 5b, 7b)",
        holds: if asym(&cases[0]) > 10.0 * asym(&cases[1])
            && asym(&cases[2]) > 10.0 * asym(&cases[3])
        {
            Verdict::Holds
        } else {
            Verdict::DoesNotHold
        },
        evidence: format!(
            "Half-period asymmetry index rms(f1(t) + f1(t + T/2)) / (2 rms f1): {:.3} with and \
             {:.1e} without Coriolis (Table 2); {:.3} and {:.1e} (Table 3). f1 ranges {:.1} … \
             {:.1} N with Coriolis, {:.1} … {:.1} N without (Table 2).",
            asym(&cases[0]),
            asym(&cases[1]),
            asym(&cases[2]),
            asym(&cases[3]),
            cases[0].steady.hysteresis.force_range.0,
            cases[0].steady.hysteresis.force_range.1,
            cases[1].steady.hysteresis.force_range.0,
            cases[1].steady.hysteresis.force_range.1
        ),
    });
    // 4. Reduction falls as F0 rises.
    if let Some(k) = sweeps.iter().position(|s| s.0 == "F0") {
        let pts = &results[k];
        let rho = |f: &dyn Fn(&crate::analysis::sweep::PointAnalysis) -> Option<f64>| {
            spearman(&rate_pairs(pts, f))
        };
        let r_eds = rho(&|a| a.analysis.rates.map(|r| r.steady_power));
        let r_edt = rho(&|a| a.analysis.rates.and_then(|r| r.transient_power));
        let r_ads = rho(&|a| a.analysis.rates.map(|r| r.steady_amplitude));
        let r_adt = rho(&|a| a.analysis.rates.and_then(|r| r.transient_amplitude));
        let edt = rate_pairs(pts, &|a| a.analysis.rates.and_then(|r| r.transient_power));
        let first_negative = edt.iter().find(|(_, v)| *v < 0.0).map(|p| p.0);
        let all = [r_eds, r_edt, r_ads, r_adt];
        checks.push(Check {
            claim: "The reduction falls as F0 rises, and E_dt can become negative (Fig. 15, 16)",
            holds: if all.iter().all(|r| *r < -0.9) {
                Verdict::Holds
            } else if all.iter().all(|r| *r < 0.0) {
                Verdict::Partly
            } else {
                Verdict::DoesNotHold
            },
            evidence: format!(
                "Spearman rank correlation with F0 over 200–800 N: E_ds {r_eds:.3}, E_dt \
                 {r_edt:.3}, A_ds {r_ads:.3}, A_dt {r_adt:.3} (−1 is a strictly falling curve). \
                 E_dt is negative {}.",
                match first_negative {
                    Some(f) => format!("from F0 = {f:.0} N on"),
                    None => "nowhere in the range".to_string(),
                }
            ),
        });
    }
    // 5. Transient reductions larger than steady ones.
    let mut lines = Vec::new();
    let mut larger = 0;
    for ((name, _, _, _), pts) in sweeps.iter().zip(results) {
        let max = |f: &dyn Fn(&crate::analysis::sweep::PointAnalysis) -> Option<f64>| {
            rate_pairs(pts, f)
                .iter()
                .map(|p| p.1)
                .fold(f64::NEG_INFINITY, f64::max)
        };
        let eds = max(&|a| a.analysis.rates.map(|r| r.steady_power));
        let ads = max(&|a| a.analysis.rates.map(|r| r.steady_amplitude));
        let edt = max(&|a| a.analysis.rates.and_then(|r| r.transient_power));
        let adt = max(&|a| a.analysis.rates.and_then(|r| r.transient_amplitude));
        if eds.max(ads) < edt.min(adt) {
            larger += 1;
        }
        lines.push(format!(
            "{name}: max E_ds {:.1} %, A_ds {:.1} %; max E_dt {:.1} %, A_dt {:.1} %",
            100.0 * eds,
            100.0 * ads,
            100.0 * edt,
            100.0 * adt
        ));
    }
    checks.push(Check {
        claim: "The maxima of E_ds and A_ds are smaller than those of E_dt and A_dt (Section 3.3)",
        holds: if larger == sweeps.len() {
            Verdict::Holds
        } else if larger > 0 {
            Verdict::Partly
        } else {
            Verdict::DoesNotHold
        },
        evidence: lines.join("; ") + ".",
    });
    // 6. A_dt rises with damper mass.
    if let Some(k) = sweeps.iter().position(|s| s.0 == "m3") {
        let r = spearman(&rate_pairs(&results[k], &|a| {
            a.analysis.rates.and_then(|r| r.transient_amplitude)
        }));
        checks.push(Check {
            claim: "A_dt increases with the damper mass m3 (Fig. 12)",
            holds: if r > 0.9 {
                Verdict::Holds
            } else if r > 0.0 {
                Verdict::Partly
            } else {
                Verdict::DoesNotHold
            },
            evidence: format!(
                "Spearman rank correlation of A_dt with m3 over 0.04–0.08 kg: {r:.3}."
            ),
        });
    }
    checks
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spearman_reads_a_monotone_trend_whatever_its_shape() {
        let up: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, (i as f64).exp())).collect();
        let down: Vec<(f64, f64)> = (0..10).map(|i| (i as f64, -(i as f64).powi(3))).collect();
        assert!((spearman(&up) - 1.0).abs() < 1e-12);
        assert!((spearman(&down) + 1.0).abs() < 1e-12);
        assert!(spearman(&up[..2]).is_nan(), "too few points");
    }

    /// The four cases are Table 2 and Table 3, each with and without Coriolis, in
    /// CASE_NAMES order; Table 3 differs from Table 2 by TABLE3 only.
    #[test]
    fn the_cases_are_the_two_tables_with_and_without_coriolis() {
        let base = Parameters::default();
        let [a, b, c, d] = case_parameters(&base).unwrap();
        assert_eq!(a, base);
        assert!(a.contact.coriolis && !b.contact.coriolis);
        assert!(c.contact.coriolis && !d.contact.coriolis);
        for (name, v) in TABLE3 {
            let get = |p: &Parameters| Parameters::spec(name).map(|s| (s.get)(p));
            assert_eq!(get(&c), Some(Value::Double(v)), "{name}");
            assert_eq!(get(&d), Some(Value::Double(v)), "{name}");
        }
        let mut t3_as_t2 = c.clone();
        t3_as_t2.damper = base.damper.clone();
        t3_as_t2.excitation = base.excitation.clone();
        assert_eq!(t3_as_t2, base, "Table 3 changes nothing but TABLE3");
        assert_eq!(
            b.with_values([("contact.coriolis", &Value::Bool(true))])
                .unwrap(),
            a
        );
        // Each sweep has its points and the paper's figure numbers.
        let s = sweeps(5).unwrap();
        assert_eq!(
            s.iter().map(|x| x.2).collect::<Vec<_>>(),
            [[11, 12], [13, 14], [15, 16]]
        );
        assert!(s.iter().all(|x| x.3.values.len() == 5));
        assert!(sweeps(1).is_err());
    }
}
