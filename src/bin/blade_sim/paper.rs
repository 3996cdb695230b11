//! `blade_sim paper --out DIR`: the paper's Section 3 from its parameters, in one command.
//!
//! ```text
//! blade_sim paper --out out/section3            # Fig. 5-16, CSV behind each, report.html
//! blade_sim paper --out out/quick --points 11   # coarser sweeps
//! ```
//!
//! The paper's Tables 2 and 3 (the parameters of Fig. 5-8 and 10) are missing from our copy;
//! Table 2 is taken as the paper's defaults (Table 1 with Table 5's m2, m3 and Tables 4/6's
//! k2 = 8e5 N/m, F0 = 400 N), and Table 3 as the heavy-damper, low-excitation corner of the
//! sweeps (m3 = 0.08 kg, m2 = 0.089 kg, F0 = 200 N). See [`TABLE3`].

use crate::CliError;
use crate::analyze::FullAnalysis;
use crate::figures::{Case, parameter_axis, phase_and_loop, save_with_data, steady_dynamics};
use crate::params::{ParamArgs, parameters_or_exit};
use crate::plot::{Stroke, colour};
use crate::report::{Html, run_json, steady_json};
use crate::sweep_cmd::{run_sweep_with_bar, write_sweep_csv, write_sweep_plots};
use blade_dynamics::analysis::expression::Link;
use blade_dynamics::analysis::record::{Columns, Record};
use blade_dynamics::analysis::run::{
    AnalysisOptions, DEFAULT_ANALYSIS_DURATION, RunAnalysis, simulate,
};
use blade_dynamics::analysis::steady_response::SteadyResponse;
use blade_dynamics::analysis::sweep::{Sweep, SweepPoint};
use blade_dynamics::config::{Parameters, Value};
use blade_dynamics::output::write_text;
use rayon::prelude::*;
use serde_json::json;
use std::path::PathBuf;
use std::time::Instant;

/// Our stand-in for the paper's missing Table 3 (Fig. 7 and 8), on top of Table 2.
pub const TABLE3: [(&str, f64); 3] = [
    ("damper.mass", 0.08),
    ("damper.equivalent_mass", 0.089),
    ("excitation.amplitude", 200.0),
];

/// Arguments of `blade_sim paper`.
#[derive(clap::Args)]
pub struct PaperArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Output directory.
    #[arg(long, value_name = "DIR")]
    pub out: PathBuf,
    /// Points per sweep (Fig. 11-16).
    #[arg(long, default_value_t = 41)]
    pub points: usize,
    /// No progress bars.
    #[arg(long, short)]
    pub quiet: bool,
}

/// One steady case (Table 2 or 3, with or without Coriolis).
struct SteadyCase {
    record: Record,
    run: RunAnalysis,
    steady: SteadyResponse,
}

fn with(base: &Parameters, values: &[(&str, Value)]) -> Result<Parameters, CliError> {
    base.with_values(values.iter().map(|(n, v)| (*n, v)))
        .map_err(|e| CliError::Input(format!("paper case parameters rejected: {e}")))
}

/// One of the paper's sweeps: short name, title, the numbers of its two figures, the sweep.
type PaperSweep = (&'static str, &'static str, [u8; 2], Sweep);

/// The paper's three sweeps (Tables 4, 5, 6).
fn sweeps(points: usize) -> Result<Vec<PaperSweep>, CliError> {
    let input = |e: String| CliError::Input(e);
    let m3 = Sweep::range("damper.mass", 0.04, 0.08, points)
        .map_err(|e| input(e.to_string()))?
        .with_link(
            Link::parse("damper.equivalent_mass=damper.mass+0.009")
                .map_err(|e| input(e.to_string()))?,
        );
    let k2 =
        Sweep::range("damper.stiffness", 6e5, 1e6, points).map_err(|e| input(e.to_string()))?;
    let f0 = Sweep::range("excitation.amplitude", 200.0, 800.0, points)
        .map_err(|e| input(e.to_string()))?;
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

/// Runs the command.
pub fn paper_command(args: &PaperArgs) -> Result<(), CliError> {
    let started = Instant::now();
    if args.points < 2 {
        return Err(CliError::Input("--points: at least 2".into()));
    }
    let base = parameters_or_exit(&args.params, Some(DEFAULT_ANALYSIS_DURATION))?;
    let table3_values: Vec<(&str, Value)> = TABLE3
        .iter()
        .map(|(n, v)| (*n, Value::Double(*v)))
        .collect();
    let table3 = with(&base, &table3_values)?;
    let no_coriolis = [("contact.coriolis", Value::Bool(false))];
    let case_params = vec![
        base.clone(),
        with(&base, &no_coriolis)?,
        table3.clone(),
        with(&table3, &no_coriolis)?,
    ];
    let sweeps = sweeps(args.points)?;
    std::fs::create_dir_all(&args.out)?;
    crate::plot::ensure_font()?;

    // 1. The four steady cases, in parallel.
    let t = Instant::now();
    if !args.quiet {
        eprintln!("steady cases (Table 2 and 3, with and without Coriolis) ...");
    }
    let cases: Vec<Result<SteadyCase, CliError>> = case_params
        .par_iter()
        .map(|p| {
            let run = simulate(p, Columns::Full, &mut |_, _| {})
                .map_err(|e| CliError::Failure(e.to_string()))?;
            let mut options = AnalysisOptions::for_parameters(p);
            options.cross_check = true;
            let analysis = RunAnalysis::new(&run.record, &options)
                .map_err(|e| CliError::Failure(e.to_string()))?;
            let steady = SteadyResponse::new(
                &run.record,
                options.period,
                analysis.damped.steady_state.time,
            )
            .map_err(|e| CliError::Failure(e.to_string()))?;
            Ok(SteadyCase {
                record: run.record,
                run: analysis,
                steady,
            })
        })
        .collect();
    let cases: Vec<SteadyCase> = cases.into_iter().collect::<Result<_, _>>()?;
    let fig10_options = {
        let mut o = AnalysisOptions::for_parameters(&base);
        o.cross_check = true;
        o
    };
    let fig10 = FullAnalysis::new(&cases[0].record, &fig10_options)?;
    let steady_time = t.elapsed().as_secs_f64();

    // 2. The sweeps.
    let t = Instant::now();
    let options = |p: &Parameters| {
        let mut o = AnalysisOptions::for_parameters(p);
        o.cross_check = true;
        o
    };
    let mut sweep_results = Vec::new();
    for (name, _, _, sweep) in &sweeps {
        let points =
            run_sweep_with_bar(&base, sweep, &options, &format!("sweep {name}"), args.quiet)?;
        sweep_results.push(points);
    }
    let sweep_time = t.elapsed().as_secs_f64();

    // 3. Figures, CSV, report.
    let t = Instant::now();
    let out = &args.out;
    let with_c = |label| Case {
        label,
        colour: colour::BLUE,
        stroke: Stroke::Solid,
    };
    let without_c = |label| Case {
        label,
        colour: colour::RED,
        stroke: Stroke::Dashed,
    };
    let period = fig10_options.period;
    for (k, (fig_a, fig_b, table)) in [(5, 6, "Table 2"), (7, 8, "Table 3")]
        .into_iter()
        .enumerate()
    {
        let (a, b) = (&cases[2 * k], &cases[2 * k + 1]);
        save_with_data(
            &phase_and_loop(
                table,
                &[
                    (
                        with_c("with Coriolis"),
                        &a.steady.portrait,
                        &a.steady.hysteresis,
                    ),
                    (
                        without_c("without Coriolis"),
                        &b.steady.portrait,
                        &b.steady.hysteresis,
                    ),
                ],
            ),
            &out.join(format!("fig{fig_a:02}_phase_portrait_loop")),
        )?;
        save_with_data(
            &steady_dynamics(
                table,
                period,
                3,
                &[
                    (
                        with_c("with Coriolis"),
                        &a.record,
                        &a.steady.spectrum_y1,
                        &a.steady.spectrum_f1,
                    ),
                    (
                        without_c("without Coriolis"),
                        &b.record,
                        &b.steady.spectrum_y1,
                        &b.steady.spectrum_f1,
                    ),
                ],
            ),
            &out.join(format!("fig{fig_b:02}_steady_response_spectra")),
        )?;
    }
    save_with_data(
        &fig10.steady_state_figure(&cases[0].record),
        &out.join("fig10_steady_state_time"),
    )?;
    for ((name, title, figs, sweep), points) in sweeps.iter().zip(&sweep_results) {
        write_sweep_csv(&out.join(format!("sweep_{name}.csv")), sweep, points)?;
        let pngs = write_sweep_plots(out, &format!("sweep_{name}"), title, sweep, points)?;
        // The paper's numbering for the two rate figures.
        for (png, fig) in pngs.iter().take(2).zip(figs) {
            let stem = png.with_extension("");
            let kind = if *fig % 2 == 1 { "power" } else { "amplitude" };
            let target = out.join(format!("fig{fig}_{kind}_vs_{name}"));
            for ext in ["png", "svg", "csv"] {
                std::fs::rename(stem.with_extension(ext), target.with_extension(ext))?;
            }
        }
    }
    for (k, table) in ["table2", "table3"].into_iter().enumerate() {
        let (header, rows) = harmonics_table(&cases[2 * k], &cases[2 * k + 1]);
        blade_dynamics::output::write_table(
            &out.join(format!("harmonics_{table}.csv")),
            &header,
            &rows,
        )?;
    }
    write_text(
        &out.join("parameters.yaml"),
        &crate::run_cmd::parameters_file(&base),
    )?;
    write_text(
        &out.join("parameters_table3.yaml"),
        &crate::run_cmd::parameters_file(&table3),
    )?;
    let checks = conclusions(&cases, &sweeps, &sweep_results);
    let figures_time = t.elapsed().as_secs_f64();
    let total = started.elapsed().as_secs_f64();
    let timing = Timing {
        steady: steady_time,
        sweeps: sweep_time,
        figures: figures_time,
        total,
        points: args.points,
    };
    let headline = headline_json(&cases, &fig10, &sweeps, &sweep_results, &checks, &timing);
    write_text(
        &out.join("headline.json"),
        &(serde_json::to_string_pretty(&headline).map_err(std::io::Error::other)? + "\n"),
    )?;
    write_text(
        &out.join("report.html"),
        &report_html(
            &base,
            &table3,
            &cases,
            &fig10,
            &sweeps,
            &sweep_results,
            &checks,
            &timing,
        ),
    )?;
    if !args.quiet {
        for p in sweep_results.iter().flatten() {
            if let Err(e) = &p.outcome {
                eprintln!("sweep point {} ({}): {e}", p.index, p.value);
            }
        }
    }
    println!(
        "paper: {} sweep points in {:.1} s, steady cases {:.1} s, figures {:.1} s, total {:.1} s; wrote {}",
        3 * args.points,
        sweep_time,
        steady_time,
        figures_time,
        total,
        out.join("report.html").display()
    );
    Ok(())
}

/// Wall times of the stages (s).
struct Timing {
    steady: f64,
    sweeps: f64,
    figures: f64,
    total: f64,
    points: usize,
}

/// One of the paper's qualitative conclusions, checked on our results.
struct Check {
    claim: &'static str,
    holds: Verdict,
    evidence: String,
}

#[derive(Clone, Copy, PartialEq)]
enum Verdict {
    Holds,
    Partly,
    DoesNotHold,
}

impl Verdict {
    fn text(self) -> &'static str {
        match self {
            Verdict::Holds => "holds",
            Verdict::Partly => "holds in part",
            Verdict::DoesNotHold => "does not hold",
        }
    }
}

/// Spearman's rank correlation of y against x (-).
fn spearman(pairs: &[(f64, f64)]) -> f64 {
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
    f: &dyn Fn(&blade_dynamics::analysis::sweep::PointAnalysis) -> Option<f64>,
) -> Vec<(f64, f64)> {
    points
        .iter()
        .filter_map(|p| p.outcome.as_ref().ok().and_then(f).map(|v| (p.abscissa, v)))
        .collect()
}

fn conclusions(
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
        let rho = |f: &dyn Fn(&blade_dynamics::analysis::sweep::PointAnalysis) -> Option<f64>| {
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
        let max = |f: &dyn Fn(&blade_dynamics::analysis::sweep::PointAnalysis) -> Option<f64>| {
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

/// Harmonics 1-15 of y1 (m) and f1 (N), with and without Coriolis, for one table.
fn harmonics_table(
    with: &SteadyCase,
    without: &SteadyCase,
) -> ([&'static str; 6], Vec<Vec<String>>) {
    use blade_dynamics::analysis::steady_response::HARMONIC_ORDERS;
    use blade_dynamics::output::field;
    let h = |s: &blade_dynamics::analysis::spectrum::Spectrum| s.harmonics(HARMONIC_ORDERS);
    let (yw, yn) = (h(&with.steady.spectrum_y1), h(&without.steady.spectrum_y1));
    let (fw, f_n) = (h(&with.steady.spectrum_f1), h(&without.steady.spectrum_f1));
    let rows = (0..yw.len())
        .map(|i| {
            vec![
                yw[i].order.to_string(),
                field(yw[i].frequency),
                field(yw[i].amplitude),
                field(yn[i].amplitude),
                field(fw[i].amplitude),
                field(f_n[i].amplitude),
            ]
        })
        .collect();
    (
        [
            "order",
            "frequency_hz",
            "y1_with_coriolis_m",
            "y1_without_coriolis_m",
            "f1_with_coriolis_n",
            "f1_without_coriolis_n",
        ],
        rows,
    )
}

/// A fraction as a percentage, in scientific form when below 0.01 %.
fn percent_small(x: f64) -> String {
    if 100.0 * x >= 0.01 {
        format!("{:.2}", 100.0 * x)
    } else {
        format!("{:.1e}", 100.0 * x)
    }
}

fn pct(x: Option<f64>) -> String {
    x.map_or("–".into(), |v| format!("{:.2}", 100.0 * v))
}

fn case_rows(names: &[&str], cases: &[SteadyCase]) -> Vec<Vec<String>> {
    names
        .iter()
        .zip(cases)
        .map(|(name, c)| {
            let r = c.run.rates;
            let x = c.run.companions;
            let t0 = c.run.damped.steady_state.time;
            let t0u = c.run.undamped.map(|u| u.steady_state.time);
            let lin = c.run.cross_check;
            let l = &c.steady.hysteresis;
            vec![
                name.to_string(),
                format!(
                    "{t0:.4} / {}",
                    lin.map_or("–".into(), |l| format!("{:.4}", l.damped.time))
                ),
                format!(
                    "{} / {}",
                    t0u.map_or("–".into(), |t| format!("{t:.4}")),
                    lin.and_then(|l| l.undamped)
                        .map_or("–".into(), |l| format!("{:.4}", l.time))
                ),
                pct(r.map(|r| r.steady_power)),
                pct(r.and_then(|r| r.transient_power)),
                pct(r.map(|r| r.steady_amplitude)),
                pct(r.and_then(|r| r.transient_amplitude)),
                format!(
                    "{} / {} / {} / {}",
                    pct(x.map(|x| x.steady_power)),
                    pct(x.map(|x| x.transient_power)),
                    pct(x.map(|x| x.steady_amplitude)),
                    pct(x.map(|x| x.transient_amplitude))
                ),
                format!("{:.4}", l.dissipated_energy),
                format!(
                    "{:.1} / {:.1}",
                    100.0 * l.stick_fraction,
                    100.0 * l.slip_fraction
                ),
                format!("{:.1} … {:.1}", l.force_range.0, l.force_range.1),
                format!(
                    "{:.1} … {:.1}",
                    l.normal_load_range.0, l.normal_load_range.1
                ),
                format!(
                    "{} / {}",
                    percent_small(c.steady.harmonics_y1.largest_even),
                    percent_small(c.steady.harmonics_f1.largest_even)
                ),
            ]
        })
        .collect()
}

const CASE_HEADER: [&str; 13] = [
    "case",
    "t0 (s) bisection / linear",
    "t0' (s) bisection / linear",
    "E_ds (%)",
    "E_dt (%)",
    "A_ds (%)",
    "A_dt (%)",
    "companions E_ds / E_dt / A_ds / A_dt (%)",
    "loop energy (J/cycle)",
    "stick / slip (%)",
    "f1 range (N)",
    "N range (N)",
    "largest even harmonic y1 / f1 (% of fundamental)",
];

const CASE_NAMES: [&str; 4] = [
    "Table 2, with Coriolis",
    "Table 2, without Coriolis",
    "Table 3, with Coriolis",
    "Table 3, without Coriolis",
];

fn headline_json(
    cases: &[SteadyCase],
    fig10: &FullAnalysis,
    sweeps: &[PaperSweep],
    results: &[Vec<SweepPoint>],
    checks: &[Check],
    timing: &Timing,
) -> serde_json::Value {
    json!({
        "cases": CASE_NAMES.iter().zip(cases).map(|(n, c)| json!({
            "name": n,
            "run": run_json(&c.run),
            "linear_scan_t0_s": c.run.cross_check.map(|l| json!({
                "y1": l.damped.time,
                "y1_undamped": l.undamped.map(|u| u.time),
            })),
            "steady": steady_json(&c.steady),
        })).collect::<Vec<_>>(),
        "fig10": fig10.to_json(),
        "sweeps": sweeps.iter().zip(results).map(|((name, title, _, s), pts)| json!({
            "name": name,
            "title": title,
            "parameter": s.parameter,
            "points": pts.len(),
            "failed_points": pts.iter().filter(|p| p.outcome.is_err()).count(),
        })).collect::<Vec<_>>(),
        "conclusions": checks.iter().map(|c| json!({
            "claim": c.claim,
            "verdict": c.holds.text(),
            "evidence": c.evidence,
        })).collect::<Vec<_>>(),
        "wall_time_s": {
            "steady_cases_and_fig10": timing.steady,
            "sweeps": timing.sweeps,
            "figures_and_report": timing.figures,
            "total": timing.total,
            "points_per_sweep": timing.points,
        },
    })
}

#[allow(clippy::too_many_arguments)]
fn report_html(
    base: &Parameters,
    table3: &Parameters,
    cases: &[SteadyCase],
    fig10: &FullAnalysis,
    sweeps: &[PaperSweep],
    results: &[Vec<SweepPoint>],
    checks: &[Check],
    timing: &Timing,
) -> String {
    let mut h = Html::default();
    let period = 2.0 * std::f64::consts::PI / (base.excitation.engine_order * base.disc.speed);
    h.para(&format!(
        "Reproduction of Section 3 of “Dynamics of a Turbine Blade with an Under-Platform Damper \
         Considering the Bladed Disc's Rotation” with blade_sim {}. Every run: spin-up over {} s to \
         ω0 = {} rad/s, then {} s at uniform speed ({} s simulated, step {} s); steady-state time \
         t0 by normalised cross-correlation with the last excitation period T = {:.6} s and \
         bisection (flag 0.999), as in Section 3.2; the linear scan's t0 is given beside it.",
        env!("CARGO_PKG_VERSION"),
        base.disc.spin_up_time,
        base.disc.speed,
        base.simulation.duration - base.disc.spin_up_time,
        base.simulation.duration,
        base.integration.step,
        period
    ));
    h.heading(2, "Parameters");
    h.para(
        "The paper's Tables 2 and 3 (the parameters of Fig. 5–8 and 10) are missing from our copy. \
         Table 2 is taken as the paper's defaults: Table 1 with m2 = 0.059 kg, m3 = 0.05 kg \
         (Table 5), k2 = 8e5 N/m and F0 = 400 N (Tables 4 and 6). Table 3 is our choice: the \
         heavy-damper, low-excitation corner of the sweeps, m3 = 0.08 kg, m2 = 0.089 kg, \
         F0 = 200 N, the rest as Table 2. The sweeps follow Tables 4–6. The excitation is the \
         paper's literal Q1 = F0 sin(ω(t)·t) (Table 1).",
    );
    let rows: Vec<Vec<String>> = [
        ("m1 (kg)", base.blade.mass, table3.blade.mass),
        ("k1 (N/m)", base.blade.stiffness, table3.blade.stiffness),
        ("c1 (N s/m)", base.blade.damping, table3.blade.damping),
        ("l1 (m)", base.blade.radius, table3.blade.radius),
        (
            "m2 (kg)",
            base.damper.equivalent_mass,
            table3.damper.equivalent_mass,
        ),
        ("m3 (kg)", base.damper.mass, table3.damper.mass),
        ("k2 (N/m)", base.damper.stiffness, table3.damper.stiffness),
        ("c2 (N s/m)", base.damper.damping, table3.damper.damping),
        ("l2 (m)", base.damper.radius, table3.damper.radius),
        ("kd (N/m)", base.contact.stiffness, table3.contact.stiffness),
        (
            "μ (-)",
            base.contact.friction_coefficient,
            table3.contact.friction_coefficient,
        ),
        ("ω0 (rad/s)", base.disc.speed, table3.disc.speed),
        (
            "F0 (N)",
            base.excitation.amplitude,
            table3.excitation.amplitude,
        ),
    ]
    .iter()
    .map(|(n, a, b)| vec![n.to_string(), format!("{a}"), format!("{b}")])
    .collect();
    h.table(&["parameter", "Table 2 (ours)", "Table 3 (ours)"], &rows);
    h.raw(
        "<p>Complete parameter sets: <a href=\"parameters.yaml\">parameters.yaml</a> (Table 2, the \
         base of the sweeps) and <a href=\"parameters_table3.yaml\">parameters_table3.yaml</a>; \
         each reproduces a run with <code>blade_sim run --params FILE</code>.</p>",
    );

    h.heading(2, "Headline numbers");
    h.table(&CASE_HEADER, &case_rows(&CASE_NAMES, cases));
    h.para(
        "Rates are (undamped − damped)/undamped: positive means the damper reduces the vibration. \
         Companions: E_ds from the last 10 periods, E_dt over [0, 3 s] (the spin-up) for both \
         blades, A_ds from the last period's peak, A_dt from the whole run's peaks; none depends \
         on t0.",
    );

    h.heading(2, "Does the paper's qualitative picture hold?");
    let rows: Vec<Vec<String>> = checks
        .iter()
        .map(|c| {
            vec![
                c.claim.to_string(),
                c.holds.text().to_string(),
                c.evidence.clone(),
            ]
        })
        .collect();
    h.table(&["paper's conclusion", "our result", "evidence"], &rows);

    h.heading(2, "Steady state (Section 3.1)");
    let (_, rows) = harmonics_table(&cases[0], &cases[1]);
    let rows: Vec<Vec<String>> = rows
        .iter()
        .take(9)
        .map(|r| {
            let num = |t: &str| t.parse::<f64>().unwrap_or(f64::NAN);
            vec![
                r[0].clone(),
                format!("{:.2}", num(&r[1])),
                format!("{:.3e}", 1e3 * num(&r[2])),
                format!("{:.3e}", 1e3 * num(&r[3])),
                format!("{:.3e}", num(&r[4])),
                format!("{:.3e}", num(&r[5])),
            ]
        })
        .collect();
    h.para(
        "Harmonics of the steady state in multiples of f_e = ω0/2π (Table 2; all 15 orders for \
         both tables in harmonics_table2.csv and harmonics_table3.csv):",
    );
    h.table(
        &[
            "order j",
            "frequency j·f_e (Hz)",
            "|Y1| with Coriolis (mm)",
            "|Y1| without (mm)",
            "|F1| with Coriolis (N)",
            "|F1| without (N)",
        ],
        &rows,
    );
    h.figure(
        "fig05_phase_portrait_loop",
        "Fig. 5 (Table 2): (a) phase portrait y1–ẏ1 over the last 5 steady periods; (b) hysteresis \
         loop f1 against y1 − y2 over the last period, with and without the Coriolis term in N.",
    );
    h.figure(
        "fig06_steady_response_spectra",
        "Fig. 6 (Table 2): y1 and f1 over the last 3 periods, and their amplitude spectra against \
         f/f_e over whole steady periods (log scale; each bin drawn as a line). Lines between the \
         harmonics of f1, near 2e-5 of its fundamental, are aliases of f1's high harmonics (its \
         kinks), since the sample rate is not a multiple of f_e.",
    );
    h.figure(
        "fig07_phase_portrait_loop",
        "Fig. 7 (Table 3, m3 = 0.08 kg, F0 = 200 N): phase portrait and hysteresis loop.",
    );
    h.figure(
        "fig08_steady_response_spectra",
        "Fig. 8 (Table 3): steady response, friction force and spectra.",
    );

    h.heading(2, "Steady-state time (Section 3.2)");
    let d = &fig10.damped_methods;
    let mut text = format!(
        "Table 2: bisection t0 = {:.4} s ({} correlations) and linear scan t0 = {:.4} s ({} windows \
         decided, {} evaluated) for the damped blade",
        d.bisection.time,
        d.bisection.correlations,
        d.linear.time,
        d.linear.correlations,
        d.linear.evaluations
    );
    if let Some(u) = &fig10.undamped_methods {
        text.push_str(&format!(
            "; t0' = {:.4} s ({} correlations) and {:.4} s ({} windows, {} evaluated) for the \
             undamped blade, where the bisection stepped over {} failing windows",
            u.bisection.time,
            u.bisection.correlations,
            u.linear.time,
            u.linear.correlations,
            u.linear.evaluations,
            u.stepped_over
        ));
    }
    text.push_str(&format!(
        ". t0 for flag 0.999 / 0.998 / 0.997: {:.4} / {:.4} / {:.4} s (damped), {:.4} / {:.4} / \
         {:.4} s (undamped). Near t0 the blade's decaying free vibration beats against the forced \
         response, so C oscillates about the flag from window to window (panels e, f): the linear \
         scan stops at the last failing window going back, while the bisection, stepping a whole \
         period at first, can land beyond short runs of failing windows and report an earlier t0.",
        fig10.flag_t0[0][0],
        fig10.flag_t0[0][1],
        fig10.flag_t0[0][2],
        fig10.flag_t0[1][0],
        fig10.flag_t0[1][1],
        fig10.flag_t0[1][2]
    ));
    h.para(&text);
    h.figure(
        "fig10_steady_state_time",
        "Fig. 10 (Table 2): (a, b) the damped and undamped response with t0 for flag 0.999, 0.998 \
         and 0.997; (c, d) the correlation coefficient C of every window (grey) and the windows \
         the bisection evaluated (black); (e, f) the same near t0, with both methods' t0.",
    );

    h.heading(2, "Vibration reduction (Section 3.3)");
    for ((name, title, figs, sweep), pts) in sweeps.iter().zip(results) {
        let xs: Vec<f64> = pts.iter().map(|p| p.abscissa).collect();
        let (axis, _) = parameter_axis(&sweep.parameter, &xs);
        h.heading(3, title);
        let failed = pts.iter().filter(|p| p.outcome.is_err()).count();
        h.para(&format!(
            "{} points over {}{}. Solid: the paper's rates with the bisection's t0; dotted: the \
             same with the linear scan's t0; dashed: the t0-free companions. Data: sweep_{name}.csv.",
            pts.len(),
            axis,
            if failed > 0 {
                format!(" ({failed} points failed; see the CSV's error column)")
            } else {
                String::new()
            }
        ));
        let kind = |f: u8| if f % 2 == 1 { "power" } else { "amplitude" };
        h.figure(
            &format!("fig{}_{}_vs_{name}", figs[0], kind(figs[0])),
            &format!("Fig. {}: E_dt and E_ds against {axis}.", figs[0]),
        );
        h.figure(
            &format!("fig{}_{}_vs_{name}", figs[1], kind(figs[1])),
            &format!("Fig. {}: A_dt and A_ds against {axis}.", figs[1]),
        );
        h.figure(
            &format!("sweep_{name}_t0_peaks"),
            &format!(
                "t0, t0' and the peaks of |y1| behind Fig. {} and {}.",
                figs[0], figs[1]
            ),
        );
    }

    h.heading(2, "Run time");
    h.para(&format!(
        "This report took {:.1} s of wall time: steady cases and Fig. 10 {:.1} s, the three \
         sweeps of {} points {:.1} s, figures and report {:.1} s.",
        timing.total, timing.steady, timing.points, timing.sweeps, timing.figures
    ));
    h.heading(2, "Parameters used (Table 2, YAML)");
    h.pre(&base.to_yaml("/**"));
    h.page("blade_dynamics: the paper's Section 3")
}
