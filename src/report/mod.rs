//! Results as JSON (analysis.json, headline.json) and the HTML report of `blade_sim paper`.
//!
//! The reports of the analyses, as a library: the JSON of `analysis.json` and `headline.json`, the
//! HTML report, the plotting layer ([`plot`]) and the paper's figures ([`figures`]). `blade_sim`
//! parses arguments and calls them.

pub mod disc;
pub mod figures;
pub mod frf;
pub mod full;
pub mod paper;
pub mod paper_report;
pub mod plot;
pub mod sweep;

use crate::analysis::hysteresis::HysteresisLoop;
use crate::analysis::run::{BladeAnalysis, RunAnalysis};
use crate::analysis::spectrum::{HarmonicContent, Spectrum};
use crate::analysis::steady_response::{HARMONIC_ORDERS, SteadyResponse};
use crate::analysis::steady_state::{MethodComparison, SteadyState};
use serde_json::{Value as Json, json};

/// A finite number, or null.
pub fn num(x: f64) -> Json {
    if x.is_finite() { json!(x) } else { Json::Null }
}

/// An optional number, or null.
pub fn opt(x: Option<f64>) -> Json {
    x.map_or(Json::Null, num)
}

/// One steady-state search.
pub fn steady_state_json(s: &SteadyState) -> Json {
    json!({
        "t0_s": num(s.time),
        "method": s.method.name(),
        "flag": s.flag,
        "window_samples": s.window,
        "correlations": s.correlations,
        "evaluations": s.evaluations,
        "failing_window": s.failing.map(|f| json!({
            "start_s": num(f.time),
            "correlation": num(f.correlation),
        })),
    })
}

/// One blade's t0 and metrics.
pub fn blade_json(b: &BladeAnalysis) -> Json {
    let m = &b.metrics;
    json!({
        "steady_state": steady_state_json(&b.steady_state),
        "steady_power_m2": num(m.steady_power),
        "transient_power_m2": opt(m.transient_power),
        "transient_peak_m": m.transient_peak.map(|p| json!({"value": num(p.value), "time_s": num(p.time)})),
        "steady_peak_m": json!({"value": num(m.steady_peak.value), "time_s": num(m.steady_peak.time)}),
        "last_periods_power_m2": num(m.last_periods_power),
        "last_period_peak_m": num(m.last_period_peak),
        "horizon_power_m2": num(m.horizon_power),
        "whole_run_peak_m": json!({"value": num(m.overall_peak.value), "time_s": num(m.overall_peak.time)}),
    })
}

/// The rates and companions of a run.
pub fn run_json(a: &RunAnalysis) -> Json {
    json!({
        "period_s": a.options.period,
        "excitation_frequency_hz": 1.0 / a.options.period,
        "flag": a.options.search.flag,
        "method": a.options.search.method.name(),
        "end_time_s": a.end_time,
        "steady_margin_s": a.options.steady_margin,
        "companion_periods": a.options.companions.periods,
        "companion_transient_horizon_s": a.options.companions.transient_horizon,
        "damped": blade_json(&a.damped),
        "undamped": a.undamped.as_ref().map(blade_json),
        "rates": a.rates.map(|r| json!({
            "E_ds": num(r.steady_power),
            "E_dt": opt(r.transient_power),
            "A_ds": num(r.steady_amplitude),
            "A_dt": opt(r.transient_amplitude),
        })),
        "companions": a.companions.map(|c| json!({
            "E_ds_last_periods": num(c.steady_power),
            "E_dt_horizon": num(c.transient_power),
            "A_ds_last_period": num(c.steady_amplitude),
            "A_dt_whole_run": num(c.transient_amplitude),
        })),
        "warnings": a.warnings.iter().map(|w| w.to_string()).collect::<Vec<_>>(),
    })
}

/// Bisection against linear scan.
pub fn comparison_json(c: &MethodComparison) -> Json {
    json!({
        "bisection": steady_state_json(&c.bisection),
        "linear": steady_state_json(&c.linear),
        "difference_s": num(c.linear.time - c.bisection.time),
        "failing_windows_stepped_over": c.stepped_over,
    })
}

fn loop_json(l: &HysteresisLoop) -> Json {
    json!({
        "dissipated_energy_per_cycle_j": num(l.dissipated_energy),
        "stick_fraction": num(l.stick_fraction),
        "slip_fraction": num(l.slip_fraction),
        "separated_fraction": num(l.separated_fraction),
        "friction_force_range_n": [num(l.force_range.0), num(l.force_range.1)],
        "relative_displacement_range_m": [num(l.displacement_range.0), num(l.displacement_range.1)],
        "normal_load_range_n": [num(l.normal_load_range.0), num(l.normal_load_range.1)],
        "force_asymmetry": num(l.force_asymmetry),
        "displacement_asymmetry": num(l.displacement_asymmetry),
    })
}

fn harmonics_json(s: &Spectrum, c: &HarmonicContent) -> Json {
    json!({
        "periods": s.periods,
        "samples": s.samples,
        "start_s": s.start_time,
        "excitation_frequency_hz": s.excitation_frequency,
        "largest_even_relative": num(c.largest_even),
        "largest_even_order": c.largest_even_order,
        "largest_odd_relative": num(c.largest_odd),
        "largest_odd_order": c.largest_odd_order,
        "largest_non_harmonic_relative": num(c.largest_non_harmonic),
        "harmonics": s.harmonics(HARMONIC_ORDERS).iter().map(|h| json!({
            "order": h.order,
            "frequency_hz": h.frequency,
            "amplitude": num(h.amplitude),
            "relative": num(h.relative),
        })).collect::<Vec<_>>(),
    })
}

/// The steady response.
pub fn steady_json(s: &SteadyResponse) -> Json {
    let p = &s.portrait.periodicity;
    json!({
        "hysteresis_loop": loop_json(&s.hysteresis),
        "spectrum_y1_m": harmonics_json(&s.spectrum_y1, &s.harmonics_y1),
        "spectrum_f1_n": harmonics_json(&s.spectrum_f1, &s.harmonics_f1),
        "periodicity_y1": {
            "residual_at_T": num(p.at_period),
            "residual_at_T_over_2": num(p.at_half_period),
            "residual_at_T_over_3": num(p.at_third_period),
            "residual_at_2T": num(p.at_double_period),
            "periods_compared": p.periods,
        },
    })
}

/// Rows of a harmonics table: order, f/f_e, frequency, amplitudes and relative amplitudes of
/// y1 and f1.
pub fn harmonics_rows(s: &SteadyResponse) -> Vec<Vec<String>> {
    use crate::output::field;
    let hy = s.spectrum_y1.harmonics(HARMONIC_ORDERS);
    let hf = s.spectrum_f1.harmonics(HARMONIC_ORDERS);
    hy.iter()
        .zip(&hf)
        .map(|(y, f)| {
            vec![
                y.order.to_string(),
                field(y.frequency),
                field(y.amplitude),
                field(y.relative),
                field(f.amplitude),
                field(f.relative),
            ]
        })
        .collect()
}

/// Header of [`harmonics_rows`].
pub const HARMONICS_HEADER: [&str; 6] = [
    "order",
    "frequency_hz",
    "y1_amplitude_m",
    "y1_relative",
    "f1_amplitude_n",
    "f1_relative",
];

/// Escapes text for HTML.
pub fn html_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A simple HTML page builder.
#[derive(Default)]
pub struct Html {
    body: String,
}

impl Html {
    /// Raw HTML.
    pub fn raw(&mut self, s: &str) -> &mut Self {
        self.body.push_str(s);
        self.body.push('\n');
        self
    }

    /// A heading of level `level`.
    pub fn heading(&mut self, level: u8, text: &str) -> &mut Self {
        let id: String = text
            .chars()
            .map(|c| {
                if c.is_alphanumeric() {
                    c.to_ascii_lowercase()
                } else {
                    '-'
                }
            })
            .collect();
        self.raw(&format!(
            "<h{level} id=\"{id}\">{}</h{level}>",
            html_escape(text)
        ))
    }

    /// A paragraph of text (escaped).
    pub fn para(&mut self, text: &str) -> &mut Self {
        self.raw(&format!("<p>{}</p>", html_escape(text)))
    }

    /// A figure with caption and links to the SVG and CSV beside the PNG.
    pub fn figure(&mut self, stem: &str, caption: &str) -> &mut Self {
        self.raw(&format!(
            "<figure><a href=\"{stem}.svg\"><img src=\"{stem}.png\" alt=\"{alt}\"></a>\
             <figcaption>{cap} <span class=\"files\">[<a href=\"{stem}.svg\">SVG</a>, \
             <a href=\"{stem}.csv\">CSV</a>]</span></figcaption></figure>",
            alt = html_escape(caption),
            cap = html_escape(caption)
        ))
    }

    /// A table with a header row; cells are escaped.
    pub fn table(&mut self, header: &[&str], rows: &[Vec<String>]) -> &mut Self {
        let mut t = String::from("<table><thead><tr>");
        for h in header {
            t.push_str(&format!("<th>{}</th>", html_escape(h)));
        }
        t.push_str("</tr></thead><tbody>");
        for r in rows {
            t.push_str("<tr>");
            for c in r {
                t.push_str(&format!("<td>{}</td>", html_escape(c)));
            }
            t.push_str("</tr>");
        }
        t.push_str("</tbody></table>");
        self.raw(&t)
    }

    /// Preformatted text.
    pub fn pre(&mut self, text: &str) -> &mut Self {
        self.raw(&format!("<pre>{}</pre>", html_escape(text)))
    }

    /// The whole page.
    pub fn page(&self, title: &str) -> String {
        format!(
            "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\
             <title>{t}</title><style>\
             body{{font-family:'DejaVu Sans',Helvetica,Arial,sans-serif;max-width:1200px;margin:2em auto;\
             padding:0 1em;color:#111;line-height:1.45}}\
             figure{{margin:1.5em 0}} img{{max-width:100%;border:1px solid #ddd}}\
             figcaption{{font-size:.92em;color:#333;margin-top:.4em}} .files{{color:#777}}\
             table{{border-collapse:collapse;margin:1em 0;font-size:.9em}}\
             th,td{{border:1px solid #bbb;padding:.25em .6em;text-align:left;vertical-align:top}}\
             th{{background:#f0f0f0}} pre{{background:#f7f7f7;padding:.8em;overflow-x:auto;font-size:.85em}}\
             .holds{{color:#006400;font-weight:bold}} .fails{{color:#a00000;font-weight:bold}}\
             </style></head><body>\n<h1>{t}</h1>\n{b}</body></html>\n",
            t = html_escape(title),
            b = self.body
        )
    }
}
