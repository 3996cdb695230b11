//! The files of `blade_sim frf` and `blade_sim design`: CSV with units in every column name,
//! figures (PNG, SVG and the plotted points as CSV) and a short Markdown report.
//!
//! - frf: `frf.csv` (the grid: closed forms, the time domain up and down, the balance on the
//!   same orbits, their differences), `curve.csv` (the continued balance curve),
//!   `convergence.csv` (H against the peak's amplitude), `frf_figure.png|svg|csv`, `report.md`.
//! - design: `design.csv`, `design_figure.png|svg|csv`, `report.md`.

use crate::analysis::forced::{Checked, Design, Frf, FrfPoint, undamped_peak};
use crate::analysis::harmonic_balance::{PeriodSummary, SweepKind};
use crate::analysis::linear::{LinearContact, linear_response, undamped_response};
use crate::analysis::sweep::Sweep;
use crate::model::BladeDamper;
use crate::output::{field, write_table, write_text};
use crate::report::figures::{parameter_axis, save_with_data};
use crate::report::plot::{Figure, Panel, PlotError, Series, Stroke, colour};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Plotted points (x, y).
type Points = Vec<(f64, f64)>;

/// The largest difference and the swept value where it occurs (rad/s).
pub type Worst = Option<(f64, f64)>;

/// Columns of one period's summary, with units.
pub const PERIOD_COLUMNS: [&str; 12] = [
    "y1_fundamental_m",
    "y1_peak_m",
    "y2_fundamental_m",
    "y2_peak_m",
    "friction_force_min_n",
    "friction_force_max_n",
    "normal_load_min_n",
    "normal_load_max_n",
    "stick_share",
    "slip_share",
    "separated_share",
    "energy_per_cycle_j",
];

fn period_fields(p: &PeriodSummary) -> Vec<String> {
    let mut v: Vec<String> = [
        p.y1_fundamental,
        p.y1_peak,
        p.y2_fundamental,
        p.y2_peak,
        p.friction_force.0,
        p.friction_force.1,
        p.normal_load.0,
        p.normal_load.1,
    ]
    .iter()
    .map(|x| field(*x))
    .collect();
    v.extend(p.shares.iter().map(|x| field(*x)));
    v.push(field(p.energy_per_cycle));
    v
}

fn stable_field(s: Option<bool>) -> String {
    match s {
        Some(true) => "stable".into(),
        Some(false) => "unstable".into(),
        None => String::new(),
    }
}

/// The swept axis's label with unit.
pub fn swept_label(kind: &SweepKind) -> String {
    match kind {
        SweepKind::Frequency { disc_speed } => {
            format!("excitation frequency Ω (rad/s), disc at {disc_speed} rad/s")
        }
        SweepKind::Speed { engine_order } => format!("disc speed ω (rad/s), EO {engine_order}"),
    }
}

/// curve.csv: the continued curve, one row per point in order along it.
pub fn curve_rows(frf: &Frf) -> (Vec<String>, Vec<Vec<String>>) {
    // The swept quantity is one of the two columns (its name is `SweepKind::swept_name`):
    // one name per column.
    let curve = &frf.curve;
    let mut header: Vec<String> = ["index", "excitation_frequency_rad_s", "disc_speed_rad_s"]
        .iter()
        .map(|s| s.to_string())
        .collect();
    header.extend(PERIOD_COLUMNS.iter().map(|s| s.to_string()));
    header.extend(
        [
            "stability",
            "largest_floquet_multiplier",
            "stability_turning_point_rule",
            "newton_iterations",
            "residual_of_f0",
        ]
        .map(String::from),
    );
    let rows = curve
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let mut r = vec![i.to_string(), field(s.omega), field(s.disc_speed)];
            r.extend(period_fields(&s.contact));
            r.push(stable_field(frf.stable(i)));
            r.push(
                frf.floquet
                    .get(i)
                    .and_then(|f| f.as_ref())
                    .map_or(String::new(), |f| field(f.largest)),
            );
            r.push(stable_field(s.stable));
            r.push(s.iterations.to_string());
            r.push(field(s.residual));
            r
        })
        .collect();
    (header, rows)
}

/// Time-domain columns of one direction (prefix `up_` or `down_`).
const TIME_COLUMNS: [&str; 6] = [
    "periods",
    "remaining",
    "steady",
    "step_s",
    "wall_s",
    "error",
];

fn checked_fields(c: Option<&Checked>) -> Vec<String> {
    let blank = |n: usize| vec![String::new(); n];
    let Some(c) = c else {
        return blank(PERIOD_COLUMNS.len() * 2 + TIME_COLUMNS.len() + 3);
    };
    let mut v = Vec::new();
    match &c.time {
        Ok(t) => {
            v.extend(period_fields(&t.period));
            v.extend([
                t.periods.to_string(),
                field(t.remaining),
                t.steady.to_string(),
                field(t.step),
                field(t.wall_seconds),
                String::new(),
            ]);
        }
        Err(e) => {
            v.extend(blank(PERIOD_COLUMNS.len() + TIME_COLUMNS.len() - 1));
            v.push(e.to_string());
        }
    }
    match &c.hb {
        Some(Ok(h)) => {
            v.extend(period_fields(&h.contact));
            v.push(String::new());
        }
        Some(Err(e)) => {
            v.extend(blank(PERIOD_COLUMNS.len()));
            v.push(e.to_string());
        }
        None => v.extend(blank(PERIOD_COLUMNS.len() + 1)),
    }
    v.push(c.fundamental_difference().map_or(String::new(), field));
    v.push(c.energy_difference().map_or(String::new(), field));
    v
}

fn checked_header(prefix: &str) -> Vec<String> {
    let mut h: Vec<String> = PERIOD_COLUMNS
        .iter()
        .map(|c| format!("{prefix}td_{c}"))
        .collect();
    h.extend(TIME_COLUMNS.iter().map(|c| format!("{prefix}td_{c}")));
    h.extend(PERIOD_COLUMNS.iter().map(|c| format!("{prefix}hb_{c}")));
    h.push(format!("{prefix}hb_error"));
    h.push(format!("{prefix}y1_fundamental_difference"));
    h.push(format!("{prefix}energy_difference"));
    h
}

/// frf.csv: the grid, one row per point.
pub fn frf_rows(frf: &Frf) -> (Vec<String>, Vec<Vec<String>>) {
    // The swept quantity is one of the two speed columns (`SweepKind::swept_name`).
    let mut header: Vec<String> = [
        "excitation_frequency_rad_s",
        "disc_speed_rad_s",
        "undamped_y1_m",
        "stuck_y1_m",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    header.extend(checked_header("up_"));
    header.extend(checked_header("down_"));
    let rows = frf
        .grid
        .iter()
        .map(|p: &FrfPoint| {
            let mut r = vec![
                field(p.omega),
                field(p.disc_speed),
                field(p.undamped),
                field(p.stuck),
            ];
            r.extend(checked_fields(p.up.as_ref()));
            r.extend(checked_fields(p.down.as_ref()));
            r
        })
        .collect();
    (header, rows)
}

/// The closed forms over the range, finely enough for the undamped peak (its own frequency
/// is among the points).
fn closed_forms(
    model: &BladeDamper,
    force: f64,
    kind: &SweepKind,
    range: (f64, f64),
) -> (Points, Points) {
    let (a, b) = (range.0.min(range.1), range.0.max(range.1));
    let mut xs: Vec<f64> = (0..=600).map(|i| a + (b - a) * i as f64 / 600.0).collect();
    for w in [
        undamped_peak(model, force).1,
        model.stuck_mode_frequencies()[0],
    ] {
        let x = kind.swept(w);
        if x > a && x < b {
            xs.push(x);
        }
    }
    xs.sort_by(f64::total_cmp);
    let at = |f: &dyn Fn(f64) -> f64| -> Vec<(f64, f64)> {
        xs.iter()
            .map(|&x| (x, f(kind.excitation_frequency(x))))
            .collect()
    };
    (
        at(&|w| undamped_response(model, w, force).norm()),
        at(&|w| {
            linear_response(model, LinearContact::Stuck, w, force)
                .blade
                .norm()
        }),
    )
}

/// The frequency-response figure: the balance (solid where stable, dashed where not), the
/// time domain up and down (markers), the undamped and stuck closed forms; log amplitude.
pub fn frf_figure(frf: &Frf, model: &BladeDamper, force: f64) -> Figure {
    let kind = frf.request.kind;
    let mut panel = Panel::new(
        &format!("Forced response, F₀ = {force} N"),
        &swept_label(&kind),
        "blade amplitude |Y₁| (m), fundamental",
    );
    panel.log_y = true;
    let (undamped, stuck) = closed_forms(model, force, &kind, (frf.request.from, frf.request.to));
    panel = panel
        .with(Series::line(
            "undamped blade (closed form)",
            undamped,
            colour::GREY,
        ))
        .with(
            Series::line("damper stuck (closed form)", stuck, colour::GREY).stroke(Stroke::Dotted),
        );
    // Split the curve where its stability changes; each piece shares its end point.
    let mut labelled = [false, false];
    let mut start = 0;
    for i in 1..=frf.curve.len() {
        let end = i == frf.curve.len();
        if end || frf.stable(i) != frf.stable(start) {
            let stable = frf.stable(start) != Some(false);
            let pts: Vec<(f64, f64)> = frf.curve[start..(i + 1).min(frf.curve.len())]
                .iter()
                .map(|s| (s.swept(&kind), s.contact.y1_fundamental))
                .collect();
            let k = usize::from(!stable);
            let label = match (labelled[k], stable) {
                (true, _) => "",
                (false, true) => "harmonic balance, stable",
                (false, false) => "harmonic balance, unstable",
            };
            labelled[k] = true;
            let s = Series::line(label, pts, colour::BLUE).weight(1.5);
            panel = panel.with(if stable { s } else { s.stroke(Stroke::Dashed) });
            start = i;
        }
    }
    for (name, pick, c) in [
        (
            "time domain, stepping up",
            (|p: &FrfPoint| p.up.as_ref()) as fn(&FrfPoint) -> Option<&Checked>,
            colour::GREEN,
        ),
        (
            "time domain, stepping down",
            |p: &FrfPoint| p.down.as_ref(),
            colour::RED,
        ),
    ] {
        let pts: Vec<(f64, f64)> = frf
            .grid
            .iter()
            .filter_map(|p| {
                let t = pick(p)?.time.as_ref().ok()?;
                Some((p.swept, t.period.y1_fundamental))
            })
            .collect();
        if !pts.is_empty() {
            panel = panel.with(Series::line(name, pts, c).stroke(Stroke::Markers));
        }
    }
    Figure::single(panel).sized((860, 520))
}

/// Every time-domain point of the grid that ran: the grid point, its direction, the check and
/// the time-domain result.
fn time_points(
    frf: &Frf,
) -> impl Iterator<
    Item = (
        &FrfPoint,
        &'static str,
        &Checked,
        &crate::analysis::forced::TimePoint,
    ),
> {
    frf.grid.iter().flat_map(|p| {
        [("up", p.up.as_ref()), ("down", p.down.as_ref())]
            .into_iter()
            .filter_map(move |(d, c)| {
                let c = c?;
                Some((p, d, c, c.time.as_ref().ok()?))
            })
    })
}

/// The largest of the grid's differences between the methods at the steady time-domain points:
/// `(fundamental, energy)`, with the swept value where each occurs.
pub fn largest_differences(frf: &Frf) -> (Worst, Worst) {
    let mut fund: Option<(f64, f64)> = None;
    let mut energy: Option<(f64, f64)> = None;
    let keep = |best: &mut Option<(f64, f64)>, d: Option<f64>, x: f64| {
        if let Some(d) = d
            && best.is_none_or(|b| d > b.0)
        {
            *best = Some((d, x));
        }
    };
    for (p, _, c, _) in time_points(frf).filter(|(_, _, _, t)| t.steady) {
        keep(&mut fund, c.fundamental_difference(), p.swept);
        keep(&mut energy, c.energy_difference(), p.swept);
    }
    (fund, energy)
}

/// report.md of an frf.
pub fn frf_report(frf: &Frf, model: &BladeDamper, force: f64) -> String {
    let kind = frf.request.kind;
    let r = &frf.request;
    let mut s = String::new();
    let _ = writeln!(s, "# Forced response\n");
    let _ = writeln!(
        s,
        "- Swept: {} from {} to {} rad/s; F₀ = {force} N; {} grid points.",
        swept_label(&kind),
        r.from,
        r.to,
        r.points
    );
    let _ = writeln!(
        s,
        "- Harmonic balance: H = {} (even and odd), {} AFT samples per period; {} curve points \
         in {:.3} s.",
        r.hb.harmonics,
        frf.samples,
        frf.curve.len(),
        frf.curve_seconds
    );
    if r.time_domain {
        let points: Vec<&Checked> = frf
            .grid
            .iter()
            .flat_map(|p| [p.up.as_ref(), p.down.as_ref()])
            .flatten()
            .collect();
        let steady = points
            .iter()
            .filter(|c| c.time.as_ref().is_ok_and(|t| t.steady))
            .count();
        let _ = writeln!(
            s,
            "- Time domain: {steady} of {} points steady ({}) in {:.2} s wall, periodic to an \
             estimated {:.0e} of the amplitude.",
            points.len(),
            if r.up_down {
                "stepping up and down, in parallel"
            } else {
                "stepping up"
            },
            frf.time_seconds,
            r.steady.tolerance
        );
    }
    if let Some((a, w, i)) = crate::analysis::forced::resonant_peak(&frf.curve) {
        let (u, uw) = undamped_peak(model, force);
        let _ = writeln!(
            s,
            "- Resonant peak: |Y₁| = {a:.6e} m at {} = {:.3} rad/s ({}); the undamped blade's is \
             {u:.6e} m at Ω = {uw:.3} rad/s: {:.1} times smaller.",
            if matches!(kind, SweepKind::Speed { .. }) {
                "ω"
            } else {
                "Ω"
            },
            kind.swept(w),
            stable_field(frf.stable(i)),
            u / a
        );
    }
    let turning = frf
        .curve
        .windows(2)
        .filter(|w| w[0].stable != w[1].stable)
        .count();
    let unstable: Vec<usize> = (0..frf.curve.len())
        .filter(|&i| frf.stable(i) == Some(false))
        .collect();
    let missing = frf.floquet.iter().filter(|f| f.is_none()).count();
    let _ = writeln!(
        s,
        "- Stability: Floquet multipliers from the time integration at every curve point \
         ({:.2} s; {missing} points without, where the turning-point rule stands in); {} \
         unstable points{}; turning points: {turning}.",
        frf.floquet_seconds,
        unstable.len(),
        match (unstable.first(), unstable.last()) {
            (Some(&a), Some(&b)) => format!(
                ", between {:.3} and {:.3} rad/s",
                frf.curve[a].swept(&kind),
                frf.curve[b].swept(&kind)
            ),
            _ => String::new(),
        }
    );
    let unsteady: Vec<String> = time_points(frf)
        .filter(|(_, _, _, t)| !t.steady)
        .map(|(p, d, _, _)| format!("{:.3} ({d})", p.swept))
        .collect();
    if !unsteady.is_empty() {
        let _ = writeln!(
            s,
            "- Time-domain points not periodic within {} s (no Ω-periodic orbit is stable \
             there; their harmonics are of the last period only): {}.",
            r.steady.max_time,
            unsteady.join(", ")
        );
    }
    let (fund, energy) = largest_differences(frf);
    if let Some((d, x)) = fund {
        let _ = writeln!(
            s,
            "- Largest difference balance − time domain on the same orbit: y1 fundamental \
             {d:.2e} (at {x:.3} rad/s){}.",
            energy.map_or(String::new(), |(e, xe)| format!(
                ", energy per cycle {e:.2e} (at {xe:.3} rad/s)"
            ))
        );
    }
    let over: Vec<String> = time_points(frf)
        .filter_map(|(p, d, c, t)| {
            let f = c.fundamental_difference()?;
            let e = c.energy_difference().unwrap_or(0.0);
            ((f > 1e-3 || e > 1e-3) && t.steady).then(|| {
                format!(
                    "{:.3} rad/s ({d}): fundamental {f:.2e}, energy {e:.2e}; stick {:.2}, slip \
                     {:.2}, separated {:.2}",
                    p.swept, t.period.shares[0], t.period.shares[1], t.period.shares[2]
                )
            })
        })
        .collect();
    if fund.is_none() {
        let _ = writeln!(s, "- No steady time-domain point to compare with.");
    } else if over.is_empty() {
        let _ = writeln!(
            s,
            "- Every steady grid point agrees to 1e-3 or better in the y1 fundamental and the \
             energy per cycle."
        );
    } else {
        let _ = writeln!(s, "- Steady points differing by more than 1e-3:");
        for o in over {
            let _ = writeln!(s, "  - {o}");
        }
    }
    for c in &frf.convergence {
        let _ = writeln!(
            s,
            "\n## Convergence in H at the {} (Ω = {:.3} rad/s)\n\n| H | y1 fundamental (m) | \
             change from the previous H |\n|---|---|---|",
            c.at, c.omega
        );
        for (h, a, change) in &c.rows {
            let _ = writeln!(
                s,
                "| {h} | {a:.9e} | {} |",
                change.map_or("".into(), |c| format!("{c:.2e}"))
            );
        }
    }
    s
}

/// Writes frf.csv, curve.csv, convergence.csv, the figure and report.md into `dir`; returns
/// the figure's PNG.
pub fn write_frf(
    dir: &Path,
    frf: &Frf,
    model: &BladeDamper,
    force: f64,
) -> Result<PathBuf, PlotError> {
    let io = |path: PathBuf| {
        move |e: std::io::Error| PlotError::Draw {
            path: path.clone(),
            message: e.to_string(),
        }
    };
    let table = |name: &str, (h, r): (Vec<String>, Vec<Vec<String>>)| {
        let h: Vec<&str> = h.iter().map(String::as_str).collect();
        write_table(&dir.join(name), &h, &r).map_err(io(dir.join(name)))
    };
    table("frf.csv", frf_rows(frf))?;
    table("curve.csv", curve_rows(frf))?;
    table(
        "convergence.csv",
        (
            [
                "at",
                "excitation_frequency_rad_s",
                "harmonics",
                "y1_fundamental_m",
                "relative_change",
            ]
            .map(String::from)
            .to_vec(),
            frf.convergence
                .iter()
                .flat_map(|c| {
                    c.rows.iter().map(|(h, a, change)| {
                        vec![
                            c.at.to_string(),
                            field(c.omega),
                            h.to_string(),
                            field(*a),
                            change.map_or(String::new(), field),
                        ]
                    })
                })
                .collect(),
        ),
    )?;
    write_text(&dir.join("report.md"), &frf_report(frf, model, force))
        .map_err(io(dir.join("report.md")))?;
    save_with_data(&frf_figure(frf, model, force), &dir.join("frf_figure"))
}

/// design.csv: one row per design point.
pub fn design_rows(sweep: &Sweep, design: &Design) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header = vec!["index".to_string(), sweep.parameter.clone()];
    header.extend(sweep.links.iter().map(|l| l.parameter.clone()));
    header.extend(
        [
            "peak_y1_fundamental_m",
            "peak_excitation_frequency_rad_s",
            "peak_swept_rad_s",
            "peak_stability",
            "peak_largest_floquet_multiplier",
            "undamped_peak_y1_m",
            "reduction_factor",
            "curve_points",
            "curve_wall_s",
            "check_td_y1_fundamental_m",
            "check_hb_y1_fundamental_m",
            "check_difference",
            "error",
        ]
        .map(String::from),
    );
    let rows = design
        .points
        .iter()
        .map(|d| {
            let mut r = vec![d.index.to_string(), field(d.value)];
            r.extend(crate::report::sweep::linked_fields(sweep, &d.linked));
            match &d.peak {
                Ok(p) => r.extend([
                    field(p.amplitude),
                    field(p.omega),
                    field(p.swept),
                    stable_field(p.stable),
                    p.largest_multiplier.map_or(String::new(), field),
                    field(p.undamped),
                    field(p.undamped / p.amplitude),
                    p.curve_points.to_string(),
                    field(p.seconds),
                ]),
                Err(_) => r.extend(vec![String::new(); 9]),
            }
            let c = d.check.as_ref();
            let td = c.and_then(|c| c.time.as_ref().ok().map(|t| t.period.y1_fundamental));
            let hb = c.and_then(|c| match &c.hb {
                Some(Ok(h)) => Some(h.contact.y1_fundamental),
                _ => None,
            });
            r.push(td.map_or(String::new(), field));
            r.push(hb.map_or(String::new(), field));
            r.push(
                c.and_then(Checked::fundamental_difference)
                    .map_or(String::new(), field),
            );
            r.push(d.peak.as_ref().err().cloned().unwrap_or_default());
            r
        })
        .collect();
    (header, rows)
}

/// The design figure: the resonant peak and its frequency against the parameter.
pub fn design_figure(sweep: &Sweep, design: &Design) -> Figure {
    let xs: Vec<f64> = design.points.iter().map(|d| d.value).collect();
    let (label, scale) = parameter_axis(&sweep.parameter, &xs);
    let pick = |f: &dyn Fn(&crate::analysis::forced::ResonantPeak) -> f64| -> Vec<(f64, f64)> {
        design
            .points
            .iter()
            .filter_map(|d| d.peak.as_ref().ok().map(|p| (d.value * scale, f(p))))
            .collect()
    };
    let mut amplitude = Panel::new(
        "Resonant peak of the blade",
        &label,
        "peak blade amplitude |Y₁| (m), fundamental",
    )
    .with(
        Series::line(
            "with the damper (harmonic balance)",
            pick(&|p| p.amplitude),
            colour::BLUE,
        )
        .stroke(Stroke::LineMarkers),
    );
    let checks: Vec<(f64, f64)> = design
        .points
        .iter()
        .filter_map(|d| {
            let t = d.check.as_ref()?.time.as_ref().ok()?;
            Some((d.value * scale, t.period.y1_fundamental))
        })
        .collect();
    if !checks.is_empty() {
        amplitude = amplitude.with(
            Series::line("time-domain spot checks", checks, colour::RED).stroke(Stroke::Markers),
        );
    }
    amplitude.log_y = true;
    if let Some((x, y)) = design.optimum {
        amplitude = amplitude.with(
            Series::line(
                &format!("optimum {y:.3e} m"),
                vec![(x * scale, y)],
                colour::BLACK,
            )
            .stroke(Stroke::Markers),
        );
    }
    let frequency = Panel::new(
        "Frequency of the peak",
        &label,
        "peak at (rad/s), swept value",
    )
    .with(Series::line("", pick(&|p| p.swept), colour::BLUE).stroke(Stroke::LineMarkers));
    Figure::grid(vec![amplitude, frequency], 2, (1200, 460))
}

/// report.md of a design curve.
pub fn design_report(sweep: &Sweep, design: &Design, what: &str) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "# Design curve: {}\n", sweep.parameter);
    let _ = writeln!(s, "- {what}");
    let ok = design.points.iter().filter(|d| d.peak.is_ok()).count();
    let _ = writeln!(
        s,
        "- {} points ({ok} with a peak) in {:.2} s wall.",
        design.points.len(),
        design.seconds
    );
    match design.optimum {
        Some((x, y)) => {
            let _ = writeln!(
                s,
                "- Optimum: {} = {x:.6} gives the smallest resonant peak, {y:.6e} m{}.",
                sweep.parameter,
                match design.points.first().zip(design.points.last()) {
                    Some((a, b)) if x == a.value || x == b.value =>
                        " (at an end of the range: the optimum may lie outside it)",
                    _ => " (parabola through the smallest point and its neighbours)",
                }
            );
        }
        None => {
            let _ = writeln!(s, "- No point has a peak.");
        }
    }
    for d in &design.points {
        if let Some(c) = &d.check {
            let _ = match (&c.time, c.fundamental_difference()) {
                (Ok(t), Some(f)) => writeln!(
                    s,
                    "- Spot check at {} = {}: time domain {:.6e} m, balance {f:.2e} apart.",
                    sweep.parameter, d.value, t.period.y1_fundamental
                ),
                (Err(e), _) => writeln!(s, "- Spot check at {}: {e}", d.value),
                _ => writeln!(s, "- Spot check at {}: the balance did not solve", d.value),
            };
        }
        if let Err(e) = &d.peak {
            let _ = writeln!(s, "- Point {} ({}): {e}", d.index, d.value);
        }
    }
    s
}

/// Writes design.csv, the figure and report.md into `dir`; returns the figure's PNG.
pub fn write_design(
    dir: &Path,
    sweep: &Sweep,
    design: &Design,
    what: &str,
) -> Result<PathBuf, PlotError> {
    let err = |path: PathBuf| {
        move |e: std::io::Error| PlotError::Draw {
            path: path.clone(),
            message: e.to_string(),
        }
    };
    let (h, r) = design_rows(sweep, design);
    let h: Vec<&str> = h.iter().map(String::as_str).collect();
    write_table(&dir.join("design.csv"), &h, &r).map_err(err(dir.join("design.csv")))?;
    write_text(&dir.join("report.md"), &design_report(sweep, design, what))
        .map_err(err(dir.join("report.md")))?;
    save_with_data(&design_figure(sweep, design), &dir.join("design_figure"))
}
