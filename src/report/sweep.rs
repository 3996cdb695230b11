//! The files of a parameter sweep: `sweep.csv` (every point's results, SI units) and its
//! three figures (reduction of power and amplitude, t0 and peaks against the parameter).

use crate::analysis::steady_state::SearchMethod;
use crate::analysis::sweep::{Sweep, SweepPoint};
use crate::config::Value;
use crate::output::{field, write_table};
use crate::report::figures::{save_with_data, sweep_figures};
use crate::report::plot::PlotError;
use std::path::{Path, PathBuf};

/// Column names of sweep.csv after the swept and linked parameters.
pub const SWEEP_COLUMNS: [&str; 31] = [
    "t0_s",
    "t0_undamped_s",
    "t0_bisection_s",
    "t0_linear_s",
    "t0_undamped_bisection_s",
    "t0_undamped_linear_s",
    "E_ds",
    "E_dt",
    "A_ds",
    "A_dt",
    "E_ds_last_periods",
    "E_dt_horizon",
    "A_ds_last_period",
    "A_dt_whole_run",
    "y1_transient_max_m",
    "y1_steady_max_m",
    "y1_undamped_transient_max_m",
    "y1_undamped_steady_max_m",
    "steady_power_m2",
    "steady_power_undamped_m2",
    "transient_power_m2",
    "transient_power_undamped_m2",
    "normal_load_min_n",
    "normal_load_max_n",
    "friction_force_min_n",
    "friction_force_max_n",
    "correlations",
    "correlations_undamped",
    "transitions",
    "warnings",
    "error",
];

/// The linked parameters' values of one point, in the sweep's order (empty where missing).
pub fn linked_fields(sweep: &Sweep, linked: &[(String, f64)]) -> Vec<String> {
    sweep
        .links
        .iter()
        .map(|l| {
            linked
                .iter()
                .find(|(n, _)| *n == l.parameter)
                .map_or(String::new(), |(_, v)| field(*v))
        })
        .collect()
}

/// The header and rows of sweep.csv.
pub fn sweep_rows(sweep: &Sweep, points: &[SweepPoint]) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header = vec!["index".to_string(), sweep.parameter.clone()];
    header.extend(sweep.links.iter().map(|l| l.parameter.clone()));
    header.extend(SWEEP_COLUMNS.iter().map(|s| s.to_string()));
    let opt = |v: Option<f64>| v.map_or(String::new(), field);
    let rows = points
        .iter()
        .map(|p| {
            let mut row = vec![p.index.to_string(), value_field(&p.value)];
            row.extend(linked_fields(sweep, &p.linked));
            match &p.outcome {
                Ok(a) => {
                    let d = &a.analysis.damped;
                    let u = a.analysis.undamped.as_ref();
                    let r = a.analysis.rates;
                    let c = a.analysis.companions;
                    let x = a.analysis.cross_check;
                    let by = |method: SearchMethod, undamped: bool| -> Option<f64> {
                        let main = if undamped {
                            u.map(|u| u.steady_state)
                        } else {
                            Some(d.steady_state)
                        };
                        let other =
                            x.and_then(|x| if undamped { x.undamped } else { Some(x.damped) });
                        [main, other]
                            .into_iter()
                            .flatten()
                            .find(|s| s.method == method)
                            .map(|s| s.time)
                    };
                    row.extend([
                        field(d.steady_state.time),
                        opt(u.map(|u| u.steady_state.time)),
                        opt(by(SearchMethod::Bisection, false)),
                        opt(by(SearchMethod::LinearScan, false)),
                        opt(by(SearchMethod::Bisection, true)),
                        opt(by(SearchMethod::LinearScan, true)),
                        opt(r.map(|r| r.steady_power)),
                        opt(r.and_then(|r| r.transient_power)),
                        opt(r.map(|r| r.steady_amplitude)),
                        opt(r.and_then(|r| r.transient_amplitude)),
                        opt(c.map(|c| c.steady_power)),
                        opt(c.map(|c| c.transient_power)),
                        opt(c.map(|c| c.steady_amplitude)),
                        opt(c.map(|c| c.transient_amplitude)),
                        opt(d.metrics.transient_peak.map(|p| p.value)),
                        field(d.metrics.steady_peak.value),
                        opt(u.and_then(|u| u.metrics.transient_peak).map(|p| p.value)),
                        opt(u.map(|u| u.metrics.steady_peak.value)),
                        field(d.metrics.steady_power),
                        opt(u.map(|u| u.metrics.steady_power)),
                        opt(d.metrics.transient_power),
                        opt(u.and_then(|u| u.metrics.transient_power)),
                        field(a.normal_load.min),
                        field(a.normal_load.max),
                        field(a.friction_force.min),
                        field(a.friction_force.max),
                        d.steady_state.correlations.to_string(),
                        u.map_or(String::new(), |u| u.steady_state.correlations.to_string()),
                        a.transitions.to_string(),
                        a.analysis
                            .warnings
                            .iter()
                            .map(|w| w.to_string())
                            .collect::<Vec<_>>()
                            .join("; "),
                        String::new(),
                    ]);
                }
                Err(e) => {
                    row.extend(std::iter::repeat_n(String::new(), SWEEP_COLUMNS.len() - 1));
                    row.push(e.to_string());
                }
            }
            row
        })
        .collect();
    (header, rows)
}

fn value_field(v: &Value) -> String {
    match v {
        Value::Double(x) => field(*x),
        Value::String(s) => s.clone(),
        other => other.to_string(),
    }
}

/// Writes sweep.csv: one row per point, the swept and linked values and every result (SI
/// units; rates as fractions; empty where undefined, with the point's error in `error`).
pub fn write_sweep_csv(path: &Path, sweep: &Sweep, points: &[SweepPoint]) -> std::io::Result<()> {
    let (header, rows) = sweep_rows(sweep, points);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    write_table(path, &header, &rows)
}

/// sweep.csv as text (what `blade_sim sweep` without `--out` prints).
pub fn sweep_csv_text(sweep: &Sweep, points: &[SweepPoint]) -> String {
    let (header, rows) = sweep_rows(sweep, points);
    let mut w = csv::Writer::from_writer(Vec::new());
    let _ = w.write_record(&header);
    for r in rows {
        let _ = w.write_record(&r);
    }
    String::from_utf8_lossy(&w.into_inner().unwrap_or_default()).into_owned()
}

/// Writes `<prefix>_power`, `<prefix>_amplitude` and `<prefix>_t0_peaks` (PNG, SVG, CSV);
/// returns the PNG paths in that order.
pub fn write_sweep_plots(
    dir: &Path,
    prefix: &str,
    title: &str,
    sweep: &Sweep,
    points: &[SweepPoint],
) -> Result<Vec<PathBuf>, PlotError> {
    let [power, amplitude, t0] = sweep_figures(title, &sweep.parameter, points);
    Ok(vec![
        save_with_data(&power, &dir.join(format!("{prefix}_power")))?,
        save_with_data(&amplitude, &dir.join(format!("{prefix}_amplitude")))?,
        save_with_data(&t0, &dir.join(format!("{prefix}_t0_peaks")))?,
    ])
}
