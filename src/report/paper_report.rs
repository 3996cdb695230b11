//! What `blade_sim paper` writes besides the figures: the headline (JSON), the report
//! (HTML) and the harmonics tables, from the steady cases, Fig. 10's analysis, the sweeps and
//! the conclusion checks.

use super::full::FullAnalysis;
use super::paper::{CASE_NAMES, Check, PaperSweep, SteadyCase};
use super::sweep::{write_sweep_csv, write_sweep_plots};
use super::{Html, run_json, steady_json};
use crate::analysis::sweep::SweepPoint;
use crate::config::{ParameterSet, Parameters};
use crate::output::{parameters_file, write_table, write_text};
use crate::report::figures::{
    Case, parameter_axis, phase_and_loop, save_with_data, steady_dynamics,
};
use crate::report::plot::{PlotError, Stroke, colour};
use crate::settings::{Configuration, Settings};
use rayon::prelude::*;
use serde_json::json;
use std::path::Path;
use thiserror::Error;

/// Why the paper's files could not be written.
#[derive(Debug, Error)]
pub enum PaperError {
    /// A figure.
    #[error(transparent)]
    Plot(#[from] PlotError),
    /// A file.
    #[error("{path}: {source}")]
    Io {
        /// Which file.
        path: std::path::PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// An I/O error on `path`, naming it.
fn at(path: &Path) -> impl Fn(std::io::Error) -> PaperError + '_ {
    move |source| PaperError::Io {
        path: path.to_path_buf(),
        source,
    }
}

/// The steady cases and what is derived from them, for the paper's figures and report.
pub struct Cases<'a> {
    /// Table 2's parameters.
    pub base: &'a Parameters,
    /// Table 3's.
    pub table3: &'a Parameters,
    /// The settings the command was given, written beside the parameters in the parameter
    /// files (so that `--params` of them runs the same).
    pub settings: &'a Settings,
    /// The four steady cases, in [`CASE_NAMES`] order.
    pub steady: &'a [SteadyCase],
    /// The full analysis of the first (Fig. 10).
    pub fig10: &'a FullAnalysis,
    /// The excitation period of the first (s).
    pub period: f64,
}

/// Writes Fig. 5-16 (PNG, SVG and the CSV behind each), `sweep_<name>.csv`, the harmonics
/// tables and the two parameter files into `out`.
pub fn write_figures_and_tables(
    out: &Path,
    cases: &Cases<'_>,
    sweeps: &[PaperSweep],
    sweep_results: &[Vec<SweepPoint>],
) -> Result<(), PaperError> {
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
    let period = cases.period;
    let settings = cases.settings;
    let (fig10, base, table3, cases) = (cases.fig10, cases.base, cases.table3, cases.steady);
    // Each figure on its own: written side by side on the pool's threads.
    let steady_figures = |k: usize| -> Result<(), PaperError> {
        let (fig_a, fig_b, table) = [(5, 6, "Table 2"), (7, 8, "Table 3")][k];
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
        Ok(())
    };
    let sweep_figures = |i: usize| -> Result<(), PaperError> {
        let ((name, title, figs, sweep), points) = (&sweeps[i], &sweep_results[i]);
        let csv = out.join(format!("sweep_{name}.csv"));
        write_sweep_csv(&csv, sweep, points).map_err(at(&csv))?;
        let pngs = write_sweep_plots(out, &format!("sweep_{name}"), title, sweep, points)?;
        // The paper's numbering for the two rate figures.
        for (png, fig) in pngs.iter().take(2).zip(figs) {
            let stem = png.with_extension("");
            let kind = if *fig % 2 == 1 { "power" } else { "amplitude" };
            let target = out.join(format!("fig{fig}_{kind}_vs_{name}"));
            for ext in ["png", "svg", "csv"] {
                let to = target.with_extension(ext);
                std::fs::rename(stem.with_extension(ext), &to).map_err(at(&to))?;
            }
        }
        Ok(())
    };
    let fig10_figure = || -> Result<(), PaperError> {
        save_with_data(
            &fig10.steady_state_figure(&cases[0].record),
            &out.join("fig10_steady_state_time"),
        )?;
        Ok(())
    };
    let jobs = 2 + 1 + sweeps.len().min(sweep_results.len());
    (0..jobs)
        .into_par_iter()
        .map(|j| match j {
            0 | 1 => steady_figures(j),
            2 => fig10_figure(),
            _ => sweep_figures(j - 3),
        })
        .collect::<Result<(), PaperError>>()?;
    for (k, table) in ["table2", "table3"].into_iter().enumerate() {
        let (header, rows) = harmonics_table(&cases[2 * k], &cases[2 * k + 1]);
        let path = out.join(format!("harmonics_{table}.csv"));
        write_table(&path, &header, &rows).map_err(at(&path))?;
    }
    for (name, p) in [
        ("parameters.yaml", base),
        ("parameters_table3.yaml", table3),
    ] {
        let path = out.join(name);
        let all = Configuration {
            physics: p.clone(),
            settings: settings.clone(),
        };
        write_text(&path, &parameters_file(&all)).map_err(at(&path))?;
    }
    Ok(())
}

/// Wall times of the stages (s). The steady cases and the sweeps run side by side: each is
/// the time from their common start until that part was done.
pub struct Timing {
    /// The steady cases and Fig. 10's analysis.
    pub steady: f64,
    /// The three sweeps.
    pub sweeps: f64,
    /// Figures, CSV and tables.
    pub figures: f64,
    /// Everything.
    pub total: f64,
    /// Points per sweep.
    pub points: usize,
}

/// Harmonics 1-15 of y1 (m) and f1 (N), with and without Coriolis, for one table.
pub fn harmonics_table(
    with: &SteadyCase,
    without: &SteadyCase,
) -> ([&'static str; 6], Vec<Vec<String>>) {
    use crate::analysis::steady_response::HARMONIC_ORDERS;
    use crate::output::field;
    let h = |s: &crate::analysis::spectrum::Spectrum| s.harmonics(HARMONIC_ORDERS);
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

/// The paper report's headline figures as JSON (`headline.json`): each steady case's
/// reduction rates, steady-state time and contact shares, the sweeps' points, the checks of
/// the paper's conclusions and the stages' wall times (s), in SI units throughout.
pub fn headline_json(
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

/// The paper report as one HTML page (`report.html`): the parameters (`base` and Table 3's),
/// the steady cases, the figures, the sweeps, the conclusions checked and the timings.
#[allow(clippy::too_many_arguments)]
pub fn report_html(
    base: &Parameters,
    settings: &Settings,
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
        "This report took {:.1} s of wall time. The steady cases with Fig. 10 and the three \
         sweeps ran side by side: the former were done after {:.1} s, the sweeps of {} points \
         after {:.1} s; then figures and report {:.1} s.",
        timing.total, timing.steady, timing.points, timing.sweeps, timing.figures
    ));
    h.heading(2, "Parameters used (Table 2, YAML)");
    let all = Configuration {
        physics: base.clone(),
        settings: settings.clone(),
    };
    h.pre(&all.to_yaml("/**"));
    h.page("blade_dynamics: the paper's Section 3")
}
