//! The figures of the analyses, built from their results (paper Fig. 5–16 and companions), and
//! the CSV behind each: every plotted point, in long form (`panel, series, x, y`, with the
//! axis quantities and units in the header).

use super::plot::{
    Figure, Legend, Panel, PlotError, ReferenceLine, Series, Stroke, colour, decimate,
};
use crate::analysis::hysteresis::HysteresisLoop;
use crate::analysis::phase_portrait::PhasePortrait;
use crate::analysis::record::Record;
use crate::analysis::spectrum::Spectrum;
use crate::analysis::steady_state::CorrelationTrace;
use crate::analysis::sweep::SweepPoint;
use crate::config::{ParameterSet, Parameters};
use crate::output::{field, write_table};
use plotters::style::RGBColor;
use std::path::{Path, PathBuf};

/// Curves per long line after decimation (min/max envelope).
pub const ENVELOPE_BUCKETS: usize = 2000;

/// Highest harmonic order shown in the spectra.
pub const SPECTRUM_ORDERS: f64 = 12.5;

/// Writes `<stem>.png`, `<stem>.svg` and `<stem>.csv` (the plotted points); returns the PNG.
pub fn save_with_data(figure: &Figure, stem: &Path) -> Result<PathBuf, PlotError> {
    let [png, _svg] = figure.save(stem)?;
    let csv = stem.with_extension("csv");
    write_figure_csv(figure, &csv).map_err(|e| PlotError::Draw {
        path: csv.clone(),
        message: e.to_string(),
    })?;
    Ok(png)
}

/// Every plotted point of `figure`, one row each.
pub fn write_figure_csv(figure: &Figure, path: &Path) -> std::io::Result<()> {
    let mut rows = Vec::new();
    for (i, p) in figure.panels.iter().enumerate() {
        for s in &p.series {
            for &(x, y) in &s.points {
                rows.push(vec![
                    format!("{}", i + 1),
                    p.title.clone(),
                    s.label.clone(),
                    p.x_label.clone(),
                    field(x),
                    p.y_label.clone(),
                    field(y),
                ]);
            }
        }
    }
    write_table(
        path,
        &[
            "panel",
            "panel_title",
            "series",
            "x_quantity",
            "x",
            "y_quantity",
            "y",
        ],
        &rows,
    )
}

/// A case of the steady-state figures: its name, colour and stroke.
pub struct Case<'a> {
    /// Legend text, e.g. "with Coriolis".
    pub label: &'a str,
    /// Colour.
    pub colour: RGBColor,
    /// Stroke.
    pub stroke: Stroke,
}

/// Fig. 5 / 7: (a) phase portrait y1–ẏ1, (b) hysteresis loop f1 against y1 − y2.
pub fn phase_and_loop(
    title: &str,
    cases: &[(Case<'_>, &PhasePortrait, &HysteresisLoop)],
) -> Figure {
    let mut a = Panel::new(
        &format!("(a) {title}: phase portrait, steady state"),
        "y₁ (mm)",
        "ẏ₁ (m/s)",
    );
    let mut b = Panel::new(
        &format!("(b) {title}: hysteresis loop, one period"),
        "y₁ − y₂ (µm)",
        "f₁ (N)",
    );
    for (case, portrait, lp) in cases {
        let pts = portrait
            .displacement
            .iter()
            .zip(&portrait.velocity)
            .map(|(y, v)| (y * 1e3, *v))
            .collect();
        a = a.with(Series::line(case.label, pts, case.colour).stroke(case.stroke));
        let mut pts: Vec<(f64, f64)> = lp
            .relative_displacement
            .iter()
            .zip(&lp.friction_force)
            .map(|(x, f)| (x * 1e6, *f))
            .collect();
        if let Some(&first) = pts.first() {
            pts.push(first);
        }
        b = b.with(Series::line(case.label, pts, case.colour).stroke(case.stroke));
    }
    b.legend = Legend::Middle;
    Figure::grid(vec![a, b], 2, (1180, 480))
}

/// Fig. 6 / 8: the steady response and friction force over the last `periods` periods, and
/// their amplitude spectra against f/f_e (log scale).
pub fn steady_dynamics(
    title: &str,
    period: f64,
    periods: usize,
    cases: &[(Case<'_>, &Record, &Spectrum, &Spectrum)],
) -> Figure {
    let mut a = Panel::new(
        &format!("(a) {title}: y₁, last {periods} periods"),
        "t − t_end (ms)",
        "y₁ (mm)",
    );
    let mut b = Panel::new(
        &format!("(b) {title}: amplitude spectrum of y₁"),
        "f / f_e",
        "|Y₁| (mm)",
    );
    let mut c = Panel::new(
        &format!("(c) {title}: f₁, last {periods} periods"),
        "t − t_end (ms)",
        "f₁ (N)",
    );
    let mut d = Panel::new(
        &format!("(d) {title}: amplitude spectrum of f₁"),
        "f / f_e",
        "|F₁| (N)",
    );
    let mut floors = [f64::INFINITY; 2];
    let mut peaks = [0.0_f64; 2];
    for (case, record, sy, sf) in cases {
        let m = ((periods as f64 * period) / record.interval).round() as usize + 1;
        let first = record.len().saturating_sub(m);
        let end = record.end_time();
        let tail = |v: &[f64], scale: f64| -> Vec<(f64, f64)> {
            (first..record.len())
                .map(|i| ((record.time(i) - end) * 1e3, v[i] * scale))
                .collect()
        };
        a = a
            .with(Series::line(case.label, tail(&record.y1, 1e3), case.colour).stroke(case.stroke));
        c = c.with(
            Series::line(case.label, tail(&record.friction_force, 1.0), case.colour)
                .stroke(case.stroke),
        );
        for (k, (s, scale)) in [(sy, 1e3), (sf, 1.0)].into_iter().enumerate() {
            let pts: Vec<(f64, f64)> = s
                .amplitudes
                .iter()
                .enumerate()
                .skip(1)
                .map(|(m, v)| (s.frequency(m) / s.excitation_frequency, v * scale))
                .take_while(|(x, _)| *x <= SPECTRUM_ORDERS)
                .collect();
            let peak = pts.iter().map(|p| p.1).fold(0.0, f64::max);
            peaks[k] = peaks[k].max(peak);
            floors[k] = floors[k].min(peak * 1e-7);
            let series = Series::line(case.label, pts, case.colour)
                .stroke(Stroke::Stems)
                .weight(if case.stroke == Stroke::Dashed {
                    0.9
                } else {
                    1.3
                });
            if k == 0 {
                b = b.with(series);
            } else {
                d = d.with(series);
            }
        }
    }
    for (k, p) in [&mut b, &mut d].into_iter().enumerate() {
        p.log_y = true;
        p.x_range = Some((0.0, SPECTRUM_ORDERS));
        p.y_range = Some((floors[k].max(peaks[k] * 1e-7), peaks[k] * 3.0));
        // Only the harmonic bins rise above the floor, so draw the spectrum as its bins.
        for s in &mut p.series {
            s.points.retain(|&(_, y)| y > peaks[k] * 1e-7);
        }
    }
    Figure::grid(vec![a, b, c, d], 2, (1180, 820))
}

/// The three flags of Fig. 10 and their colours.
pub const FLAGS: [(f64, RGBColor); 3] = [
    (0.999, colour::BLUE),
    (0.998, colour::GREEN),
    (0.997, colour::RED),
];

/// One blade's data for Fig. 10.
pub struct SteadyStateCase<'a> {
    /// "damped blade y₁" or similar.
    pub label: &'a str,
    /// Its displacement (m) with the record's grid.
    pub values: &'a [f64],
    /// Record start (s) and interval (s).
    pub start_time: f64,
    /// Sample interval (s).
    pub interval: f64,
    /// Its correlation trace.
    pub trace: &'a CorrelationTrace,
    /// t0 by bisection for each of [`FLAGS`] (s) (NaN if none).
    pub t0: [f64; 3],
    /// The windows the bisection evaluated at flag 0.999: (start time (s), C).
    pub bisection_path: &'a [(f64, f64)],
    /// t0 by the linear scan at flag 0.999 (s).
    pub linear_t0: f64,
}

/// A panel of C against window start: C of every window (decimated) and the bisection's
/// evaluations (markers of `marker_weight`), within `window` (s) if given.
fn correlation_panel(
    title: &str,
    c: &SteadyStateCase<'_>,
    window: Option<(f64, f64)>,
    marker_weight: f64,
) -> Panel {
    let inside = |t: f64| window.is_none_or(|(lo, hi)| t >= lo && t <= hi);
    let trace: Vec<(f64, f64)> = c
        .trace
        .values
        .iter()
        .enumerate()
        .map(|(i, v)| (c.trace.start_time + i as f64 * c.trace.interval, *v))
        .filter(|(t, _)| inside(*t))
        .collect();
    Panel::new(title, "window start (s)", "C (-)")
        .with(
            Series::line(
                "C of every window",
                decimate(&trace, ENVELOPE_BUCKETS),
                colour::GREY,
            )
            .weight(0.7),
        )
        .with(
            Series::line(
                "bisection evaluations (flag 0.999)",
                c.bisection_path
                    .iter()
                    .copied()
                    .filter(|(t, _)| inside(*t))
                    .collect(),
                colour::BLACK,
            )
            .stroke(Stroke::Markers)
            .weight(marker_weight),
        )
}

/// Fig. 10: each blade's response with t0 for flags 0.999, 0.998, 0.997 (top), and C of every
/// window with the flags and the bisection's evaluations (bottom).
pub fn steady_state_figure(cases: &[SteadyStateCase<'_>]) -> Figure {
    let mut top = Vec::new();
    let mut bottom = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let letter = |i: usize| (b'a' + (i * cases.len() + k) as u8) as char;
        let pts: Vec<(f64, f64)> = c
            .values
            .iter()
            .enumerate()
            .map(|(i, v)| (c.start_time + i as f64 * c.interval, v * 1e3))
            .collect();
        let mut p = Panel::new(
            &format!("({}) {}: t₀ for three flags", letter(0), c.label),
            "t (s)",
            "displacement (mm)",
        )
        .with(Series::line("", decimate(&pts, ENVELOPE_BUCKETS), colour::GREY).weight(0.6));
        for ((flag, col), t0) in FLAGS.iter().zip(c.t0) {
            p.vertical.push(ReferenceLine::line(t0, *col, false));
            // Legend entries for the rules.
            p.series.push(Series::line(
                &format!("t₀ = {t0:.3} s (flag {flag})"),
                vec![],
                *col,
            ));
        }
        top.push(p);

        let mut q = correlation_panel(
            &format!("({}) {}: correlation coefficient C", letter(1), c.label),
            c,
            None,
            0.45,
        );
        for ((flag, col), t0) in FLAGS.iter().zip(c.t0) {
            q.horizontal.push(ReferenceLine::line(*flag, *col, true));
            q.vertical.push(ReferenceLine::line(t0, *col, false));
        }
        q.y_range = Some((0.990, 1.0008));
        q.legend = Legend::LowerRight;
        bottom.push(q);
    }
    let mut zoom = Vec::new();
    for (k, c) in cases.iter().enumerate() {
        let letter = (b'a' + (2 * cases.len() + k) as u8) as char;
        let t_bis = c.t0[0];
        let lo = c.t0.iter().copied().fold(t_bis, f64::min).min(c.linear_t0) - 0.08;
        let hi = c.linear_t0.max(t_bis) + 0.08;
        let mut q = correlation_panel(
            &format!(
                "({letter}) {}: near t₀, bisection against linear scan",
                c.label
            ),
            c,
            Some((lo, hi)),
            0.8,
        )
        .with(Series::line(
            &format!("t₀ = {t_bis:.4} s, bisection"),
            vec![],
            colour::BLUE,
        ))
        .with(
            Series::line(
                &format!("t₀ = {:.4} s, linear scan", c.linear_t0),
                vec![],
                colour::BLACK,
            )
            .stroke(Stroke::Dashed),
        );
        q.horizontal
            .push(ReferenceLine::line(FLAGS[0].0, FLAGS[0].1, true));
        q.vertical
            .push(ReferenceLine::line(t_bis, colour::BLUE, false));
        q.vertical
            .push(ReferenceLine::line(c.linear_t0, colour::BLACK, true));
        q.x_range = Some((lo, hi));
        q.y_range = Some((0.9975, 1.0003));
        q.legend = Legend::LowerRight;
        zoom.push(q);
    }
    let columns = cases.len().max(1);
    let mut panels = top;
    panels.extend(bottom);
    panels.extend(zoom);
    Figure::grid(panels, columns, (590 * columns as u32, 1200))
}

/// Axis label and scale for a swept parameter: symbol, unit, power of ten.
pub fn parameter_axis(name: &str, values: &[f64]) -> (String, f64) {
    let symbol = match name {
        "damper.mass" => "damper mass m₃",
        "damper.equivalent_mass" => "equivalent damper mass m₂",
        "damper.stiffness" => "damper stiffness k₂",
        "damper.damping" => "damper damping c₂",
        "excitation.amplitude" => "excitation amplitude F₀",
        "blade.mass" => "blade mass m₁",
        "blade.stiffness" => "blade stiffness k₁",
        "blade.damping" => "blade damping c₁",
        "contact.stiffness" => "contact stiffness k_d",
        "contact.friction_coefficient" => "friction coefficient μ",
        "disc.speed" => "disc speed ω₀",
        "simulation.duration" => "run length",
        other => other,
    };
    let unit = Parameters::spec(name).map_or("-", |s| s.unit);
    let largest = values.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    // The power of ten of the smallest non-zero magnitude, so that 6e5 … 1e6 reads 6 … 10.
    let smallest = values
        .iter()
        .map(|v| v.abs())
        .filter(|v| *v > 0.0)
        .fold(largest, f64::min);
    let exponent = if smallest > 0.0 {
        smallest.log10().floor() as i32
    } else {
        0
    };
    if exponent >= 4 || exponent <= -3 {
        let sup: String = super::plot::tick_label(10f64.powi(exponent))
            .trim_start_matches("1×")
            .to_string();
        (format!("{symbol} ({sup} {unit})"), 10f64.powi(-exponent))
    } else if unit == "-" {
        (format!("{symbol} (-)"), 1.0)
    } else {
        (format!("{symbol} ({unit})"), 1.0)
    }
}

/// The two kinds of reduction rate a sweep draws: of vibrational power (E, eq. 8 and 9) and of
/// the maximum |y1| (A, eq. 10).
#[derive(Clone, Copy)]
enum RateKind {
    Power,
    Amplitude,
}

impl RateKind {
    /// Panel heading, symbol, the equations of the transient and steady rates, and the labels
    /// of the transient and steady companions.
    fn text(
        self,
    ) -> (
        &'static str,
        &'static str,
        &'static str,
        &'static str,
        [&'static str; 2],
    ) {
        match self {
            RateKind::Power => (
                "vibrational power reduction",
                "E",
                "eq. 9",
                "eq. 8",
                [
                    "E_dt over [0, spin-up end] (t₀-free companion)",
                    "E_ds over the last 10 periods (companion)",
                ],
            ),
            RateKind::Amplitude => (
                "reduction of the maximum |y₁|",
                "A",
                "eq. 10",
                "eq. 10",
                [
                    "A_dt from whole-run peaks (companion)",
                    "A_ds from the last period's peak (companion)",
                ],
            ),
        }
    }

    /// Whether the steady rate is drawn with t0 by both methods (A_ds, the peak after t0);
    /// E_ds, over one period, is drawn once.
    fn steady_needs_t0(self) -> bool {
        matches!(self, RateKind::Amplitude)
    }

    fn transient(self, r: &crate::analysis::reduction::ReductionRates) -> Option<f64> {
        match self {
            RateKind::Power => r.transient_power,
            RateKind::Amplitude => r.transient_amplitude,
        }
    }

    fn steady(self, r: &crate::analysis::reduction::ReductionRates) -> f64 {
        match self {
            RateKind::Power => r.steady_power,
            RateKind::Amplitude => r.steady_amplitude,
        }
    }

    /// (transient, steady) of the companions.
    fn companion(self, c: &crate::analysis::reduction::CompanionRates) -> (f64, f64) {
        match self {
            RateKind::Power => (c.transient_power, c.steady_power),
            RateKind::Amplitude => (c.transient_amplitude, c.steady_amplitude),
        }
    }
}

/// The figures of a sweep: power rates (Fig. 11/13/15), amplitude rates (Fig. 12/14/16), and
/// t0, t0' with the peaks of |y1| of both blades. `title` names the sweep. Where the points
/// carry a cross-check, the t0-dependent rates are also drawn with the linear scan's t0
/// (dotted).
pub fn sweep_figures(title: &str, parameter: &str, points: &[SweepPoint]) -> [Figure; 3] {
    use crate::analysis::sweep::PointAnalysis;
    let xs: Vec<f64> = points.iter().map(|p| p.abscissa).collect();
    let (x_label, scale) = parameter_axis(parameter, &xs);
    let ok: Vec<_> = points
        .iter()
        .filter_map(|p| p.outcome.as_ref().ok().map(|a| (p.abscissa * scale, a)))
        .collect();
    let series = |f: &dyn Fn(&PointAnalysis) -> Option<f64>| {
        ok.iter()
            .filter_map(|(x, a)| f(a).map(|v| (*x, v)))
            .collect::<Vec<_>>()
    };
    let pct = 100.0;
    let main = |a: &PointAnalysis| a.analysis.rates;
    let other = |a: &PointAnalysis| a.analysis.cross_check.and_then(|c| c.rates);
    let other_name = |a: &PointAnalysis| {
        a.analysis
            .cross_check
            .map(|c| c.damped.method.name())
            .unwrap_or("linear")
    };
    let has_other = ok.iter().any(|(_, a)| other(a).is_some());
    let other_method = ok
        .iter()
        .map(|(_, a)| other_name(a))
        .next()
        .unwrap_or("linear");
    let main_method = if other_method == "linear" {
        "bisection"
    } else {
        "linear scan"
    };
    let line =
        |label: &str, pts, c, stroke, w| Series::line(label, pts, c).stroke(stroke).weight(w);
    // One panel per rate kind: the transient and steady rates with t0 by the main method (and
    // by the other, where cross-checked), then their t0-free companions.
    let rate_panel = |kind: RateKind| {
        let (heading, e, eq_t, eq_s, companion_labels) = kind.text();
        let steady_label = if kind.steady_needs_t0() {
            format!("{e}_ds (steady, {eq_s}), t₀ by {main_method}")
        } else {
            format!("{e}_ds (steady, {eq_s})")
        };
        let mut panel = Panel::new(
            &format!("{title}: {heading}"),
            &x_label,
            "reduction rate (%)",
        )
        .with(line(
            &format!("{e}_dt (transient, {eq_t}), t₀ by {main_method}"),
            series(&|a| main(a).and_then(|r| kind.transient(&r)).map(|v| v * pct)),
            colour::RED,
            Stroke::LineMarkers,
            1.0,
        ))
        .with(line(
            &steady_label,
            series(&|a| main(a).map(|r| kind.steady(&r) * pct)),
            colour::BLUE,
            Stroke::LineMarkers,
            1.0,
        ));
        if has_other {
            panel = panel.with(line(
                &format!("{e}_dt, t₀ by {other_method} scan"),
                series(&|a| other(a).and_then(|r| kind.transient(&r)).map(|v| v * pct)),
                colour::RED,
                Stroke::Dotted,
                1.0,
            ));
            if kind.steady_needs_t0() {
                panel = panel.with(line(
                    &format!("{e}_ds, t₀ by {other_method} scan"),
                    series(&|a| other(a).map(|r| kind.steady(&r) * pct)),
                    colour::BLUE,
                    Stroke::Dotted,
                    1.0,
                ));
            }
        }
        panel
            .with(line(
                companion_labels[0],
                series(&|a| a.analysis.companions.map(|c| kind.companion(&c).0 * pct)),
                colour::RED,
                Stroke::Dashed,
                0.8,
            ))
            .with(line(
                companion_labels[1],
                series(&|a| a.analysis.companions.map(|c| kind.companion(&c).1 * pct)),
                colour::BLUE,
                Stroke::Dashed,
                0.8,
            ))
    };
    let (power, amplitude) = (rate_panel(RateKind::Power), rate_panel(RateKind::Amplitude));
    let mut t0 = Panel::new(&format!("{title}: steady-state times"), &x_label, "t₀ (s)")
        .with(line(
            &format!("t₀ damped, {main_method}"),
            series(&|a| Some(a.analysis.damped.steady_state.time)),
            colour::BLUE,
            Stroke::LineMarkers,
            1.0,
        ))
        .with(line(
            &format!("t₀′ undamped, {main_method}"),
            series(&|a| a.analysis.undamped.map(|u| u.steady_state.time)),
            colour::RED,
            Stroke::LineMarkers,
            1.0,
        ));
    if has_other {
        t0 = t0
            .with(line(
                &format!("t₀ damped, {other_method} scan"),
                series(&|a| a.analysis.cross_check.map(|c| c.damped.time)),
                colour::BLUE,
                Stroke::Dotted,
                1.0,
            ))
            .with(line(
                &format!("t₀′ undamped, {other_method} scan"),
                series(&|a| {
                    a.analysis
                        .cross_check
                        .and_then(|c| c.undamped)
                        .map(|u| u.time)
                }),
                colour::RED,
                Stroke::Dotted,
                1.0,
            ));
    }
    let mut peaks = Panel::new(
        &format!("{title}: peaks of |y₁|"),
        &x_label,
        "max |y₁| (mm)",
    )
    .with(line(
        "y₁tm damped, before t₀",
        series(&|a| {
            a.analysis
                .damped
                .metrics
                .transient_peak
                .map(|p| p.value * 1e3)
        }),
        colour::BLUE,
        Stroke::LineMarkers,
        1.0,
    ))
    .with(line(
        "y′₁tm undamped, before t₀′",
        series(&|a| {
            a.analysis
                .undamped
                .and_then(|u| u.metrics.transient_peak)
                .map(|p| p.value * 1e3)
        }),
        colour::RED,
        Stroke::LineMarkers,
        1.0,
    ))
    .with(line(
        "y₁sm damped, after t₀",
        series(&|a| Some(a.analysis.damped.metrics.steady_peak.value * 1e3)),
        colour::BLUE,
        Stroke::Dashed,
        1.0,
    ))
    .with(line(
        "y′₁sm undamped, after t₀′",
        series(&|a| {
            a.analysis
                .undamped
                .map(|u| u.metrics.steady_peak.value * 1e3)
        }),
        colour::RED,
        Stroke::Dashed,
        1.0,
    ));
    peaks.log_y = true;
    [
        Figure::single(power).sized((820, 540)),
        Figure::single(amplitude).sized((820, 540)),
        Figure::grid(vec![t0, peaks], 2, (1180, 480)),
    ]
}
