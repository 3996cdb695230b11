//! The bladed disc as an engineer reads it: its modes (a table per nodal diameter, stuck and
//! free, and the nodal-diameter diagram with the excitation of the engine order in force), and
//! a run's figures (the blades' envelopes, the travelling wave, a damper's loops).

use super::plot::{Figure, Panel, PlotError, ReferenceLine, Series, Stroke, colour};
use crate::analysis::disc::DiscTrace;
use crate::analysis::disc_balance::{DiscHbSolution, DiscOrbit};
use crate::analysis::forced::{Floquet, stability};
use crate::analysis::run::RunAnalysis;
use crate::integrator::DiscSample;
use crate::model::bladed_disc::{BladedDisc, Contacts};
use crate::output::{field, write_table};
use crate::summary::DiscSummary;
use std::f64::consts::PI;
use std::path::{Path, PathBuf};

/// The columns of [`modes_rows`], with their units.
pub const MODES_COLUMNS: [&str; 9] = [
    "nodal_diameter",
    "stuck_1_rad_s",
    "stuck_2_rad_s",
    "free_1_rad_s",
    "free_2_rad_s",
    "stuck_1_hz",
    "stuck_2_hz",
    "free_1_hz",
    "free_2_hz",
];

/// The tuned disc's two frequencies per nodal diameter, 0 to N/2, with the contacts stuck and
/// free, in rad/s and Hz: the rows of `modes.csv` under [`MODES_COLUMNS`].
pub fn modes_rows(disc: &BladedDisc) -> (Vec<String>, Vec<Vec<String>>) {
    let header = MODES_COLUMNS.map(String::from).to_vec();
    let rows = disc
        .nodal_diameters()
        .map(|n| {
            let (s, f) = (
                disc.sector_modes(n, Contacts::Stuck),
                disc.sector_modes(n, Contacts::Free),
            );
            let w = [s[0], s[1], f[0], f[1]];
            std::iter::once(n.to_string())
                .chain(w.iter().map(|w| field(*w)))
                .chain(w.iter().map(|w| field(w / (2.0 * PI))))
                .collect()
        })
        .collect();
    (header, rows)
}

/// The nodal diameter that engine order `eo` excites on a disc of `blades` blades: the forcing
/// pattern `sin(E θ + 2π E j / N)` is diameter `E mod N`, folded to 0 … N/2 (past N/2 the wave
/// travels backward). `None` for an engine order that is not a whole number.
pub fn excited_diameter(eo: f64, blades: usize) -> Option<usize> {
    if eo.fract() != 0.0 || !eo.is_finite() || eo < 0.0 || blades == 0 {
        return None;
    }
    let r = (eo as u64 % blades as u64) as usize;
    Some(r.min(blades - r))
}

/// Writes `modes.csv` and the nodal-diameter diagram `modes.png` / `modes.svg` into `dir`:
/// frequency (Hz) against nodal diameter, stuck and free, with the excitation frequency
/// `E ω / 2π` of engine order `eo` at disc speed `speed` (rad/s) and the diameter it excites.
pub fn write_modes(
    dir: &Path,
    disc: &BladedDisc,
    eo: f64,
    speed: f64,
) -> Result<PathBuf, PlotError> {
    let csv = dir.join("modes.csv");
    let (header, rows) = modes_rows(disc);
    let header: Vec<&str> = header.iter().map(String::as_str).collect();
    write_table(&csv, &header, &rows).map_err(|e| PlotError::Draw {
        path: csv.clone(),
        message: e.to_string(),
    })?;
    let hz = |n: usize, contacts, i: usize| disc.sector_modes(n, contacts)[i] / (2.0 * PI);
    let curve = |contacts, i| -> Vec<(f64, f64)> {
        disc.nodal_diameters()
            .map(|n| (n as f64, hz(n, contacts, i)))
            .collect()
    };
    let mut panel = Panel::new(
        &format!(
            "{} blades, kc = {} N/m: modes per nodal diameter",
            disc.blades(),
            disc.coupling_stiffness
        ),
        "nodal diameter n",
        "frequency (Hz)",
    )
    .with(
        Series::line("stuck, 1st", curve(Contacts::Stuck, 0), colour::BLUE)
            .stroke(Stroke::LineMarkers),
    )
    .with(
        Series::line("stuck, 2nd", curve(Contacts::Stuck, 1), colour::RED)
            .stroke(Stroke::LineMarkers),
    )
    .with(Series::line("free, 1st", curve(Contacts::Free, 0), colour::BLUE).stroke(Stroke::Dashed))
    .with(Series::line("free, 2nd", curve(Contacts::Free, 1), colour::RED).stroke(Stroke::Dashed));
    let excitation = eo * speed / (2.0 * PI);
    let excited = excited_diameter(eo, disc.blades());
    panel.horizontal.push(ReferenceLine {
        label: format!(
            "EO {eo} at {speed} rad/s: {excitation:.1} Hz{}",
            excited.map_or(String::new(), |n| format!(", nodal diameter {n}"))
        ),
        ..ReferenceLine::line(excitation, colour::GREEN, true)
    });
    if let Some(n) = excited {
        panel
            .vertical
            .push(ReferenceLine::line(n as f64, colour::GREEN, true));
    }
    let half = (disc.blades() / 2) as f64;
    panel.x_range = Some((-0.02 * half.max(1.0), half * 1.02 + 0.02));
    let [png, _svg] = Figure::single(panel).save(&dir.join("modes"))?;
    Ok(png)
}

/// One point of an amplification-factor sweep ([`write_af_sweep`]): the swept value and the
/// factors of its samples.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct AfPoint {
    /// Where on the x axis (as plotted: log10(kc / k1) for a coupling sweep, σ for a scatter
    /// sweep).
    pub x: f64,
    /// The 95 % quantile of AF.
    pub q95: f64,
    /// Mean AF.
    pub mean: f64,
    /// Largest AF.
    pub max: f64,
}

/// The amplification factor against the swept quantity: the 95 % quantile, the mean and the
/// largest of each point's samples, with Whitehead's bound (1 + √N) / 2 as a line; with
/// `free` (a sweep with friction's reference), the same disc's 95 % quantile with the
/// contacts free; `stem`.png and .svg.
pub fn write_af_sweep(
    stem: &Path,
    title: &str,
    x_label: &str,
    points: &[AfPoint],
    free: &[AfPoint],
    whitehead: f64,
) -> Result<PathBuf, PlotError> {
    let series = |f: fn(&AfPoint) -> f64| points.iter().map(|p| (p.x, f(p))).collect::<Vec<_>>();
    let mut panel = Panel::new(title, x_label, "amplification factor AF (-)")
        .with(
            Series::line("95 % quantile", series(|p| p.q95), colour::BLUE)
                .stroke(Stroke::LineMarkers),
        )
        .with(Series::line("mean", series(|p| p.mean), colour::GREEN).stroke(Stroke::LineMarkers))
        .with(
            Series::line("largest sample", series(|p| p.max), colour::RED).stroke(Stroke::Dashed),
        );
    if !free.is_empty() {
        let q: Vec<(f64, f64)> = free.iter().map(|p| (p.x, p.q95)).collect();
        let max: Vec<(f64, f64)> = free.iter().map(|p| (p.x, p.max)).collect();
        panel = panel
            .with(
                Series::line("95 % quantile, contacts free (mu = 0)", q, colour::GREY)
                    .stroke(Stroke::LineMarkers),
            )
            .with(
                Series::line("largest sample, contacts free", max, colour::GREY)
                    .stroke(Stroke::Dotted),
            );
    }
    panel.horizontal.push(ReferenceLine {
        label: format!("Whitehead's bound (1 + sqrt N) / 2 = {whitehead:.4}"),
        ..ReferenceLine::line(whitehead, colour::BLACK, true)
    });
    panel
        .horizontal
        .push(ReferenceLine::line(1.0, colour::BLACK, false));
    let [png, _svg] = Figure::single(panel).save(stem)?;
    Ok(png)
}

/// The columns of [`analysis_rows`]: per blade, t0 of the damped and the undamped disc's blade
/// and the reduction rates of eq. (8)-(10) against the undamped disc's same blade.
pub const ANALYSIS_COLUMNS: [&str; 8] = [
    "blade",
    "t0_s",
    "t0_undamped_s",
    "steady_power_reduction",
    "transient_power_reduction",
    "steady_amplitude_reduction",
    "transient_amplitude_reduction",
    "peak_after_t0_m",
];

/// One row per blade of the analyses `blades` (blade j's at index j), under
/// [`ANALYSIS_COLUMNS`]; a rate that does not exist (no baseline, or a blade steady from the
/// start) is empty.
pub fn analysis_rows(blades: &[RunAnalysis]) -> (Vec<String>, Vec<Vec<String>>) {
    let header = ANALYSIS_COLUMNS.map(String::from).to_vec();
    let opt = |x: Option<f64>| x.map_or(String::new(), field);
    let rows = blades
        .iter()
        .enumerate()
        .map(|(j, a)| {
            let r = a.rates.as_ref();
            vec![
                j.to_string(),
                field(a.damped.steady_state.time),
                opt(a.undamped.as_ref().map(|u| u.steady_state.time)),
                opt(r.map(|r| r.steady_power)),
                opt(r.and_then(|r| r.transient_power)),
                opt(r.map(|r| r.steady_amplitude)),
                opt(r.and_then(|r| r.transient_amplitude)),
                field(a.damped.metrics.steady_peak.value),
            ]
        })
        .collect();
    (header, rows)
}

/// The figures of a disc's run, into `dir`: `envelopes` (each blade's peak |y1| per window,
/// the worst blade and the undamped disc's drawn out), `travelling_wave` (the blades'
/// displacements across the disc at four instants of the last excitation period `period`, s)
/// and `loops` (the worst blade's damper: both contacts' friction force against their
/// relative displacement over the run's last samples); PNG and SVG each, each pushed onto
/// `written` as it is saved (so that a caller whose later figure fails can remove the earlier).
pub fn write_run_figures(
    dir: &Path,
    trace: &DiscTrace,
    summary: &DiscSummary,
    period: f64,
    written: &mut Vec<PathBuf>,
) -> Result<(), PlotError> {
    let mm = 1e3;
    let worst = summary.worst_blade;
    let n = summary.blades;
    let envelope = trace.closed_envelope();
    let mut panel = Panel::new(
        &format!(
            "{n} blades, nodal diameter {}: envelopes",
            summary.nodal_diameter
        ),
        "time (s)",
        "peak |y1| per window (mm)",
    );
    let blade = |j: usize, undamped: bool| -> Vec<(f64, f64)> {
        envelope
            .iter()
            .map(|p| {
                let v = if undamped { p.undamped[j] } else { p.damped[j] };
                (p.time, v * mm)
            })
            .filter(|(_, v)| v.is_finite())
            .collect()
    };
    for j in (0..n).filter(|&j| j != worst) {
        let label = if j == usize::from(worst == 0) {
            "other blades"
        } else {
            ""
        };
        panel = panel.with(Series::line(label, blade(j, false), colour::GREY).weight(0.6));
    }
    if summary.max_abs_y1_undamped_m.is_some() {
        panel = panel.with(
            Series::line(
                &format!("undamped disc, blade {worst}"),
                blade(worst, true),
                colour::BLACK,
            )
            .stroke(Stroke::Dashed),
        );
    }
    panel = panel.with(Series::line(
        &format!("blade {worst} (worst)"),
        blade(worst, false),
        colour::RED,
    ));
    written.extend(Figure::single(panel).save(&dir.join("envelopes"))?);

    let tail: Vec<&DiscSample> = trace.tail().collect();
    let Some(last) = tail.last() else {
        return Ok(());
    };
    let mut wave = Panel::new(
        "travelling wave: the blades over the last excitation period",
        "blade j",
        "y1_j (mm)",
    );
    let colours = [colour::BLUE, colour::GREEN, colour::RED, colour::BLACK];
    for (k, c) in colours.iter().enumerate() {
        let t = last.time - period * (3 - k) as f64 / 4.0;
        let Some(s) = tail
            .iter()
            .min_by(|a, b| (a.time - t).abs().total_cmp(&(b.time - t).abs()))
        else {
            continue;
        };
        let points = s
            .sectors
            .iter()
            .enumerate()
            .map(|(j, b)| (j as f64, b.y1 * mm))
            .collect();
        wave = wave.with(
            Series::line(&format!("t = {:.4} s", s.time), points, *c).stroke(Stroke::LineMarkers),
        );
    }
    written.extend(Figure::single(wave).save(&dir.join("travelling_wave"))?);

    let next = (worst + 1) % n.max(1);
    let contact = |side: usize| -> Vec<(f64, f64)> {
        tail.iter()
            .map(|s| {
                let (d, b) = (
                    &s.sectors[worst],
                    &s.sectors[if side == 0 { worst } else { next }],
                );
                ((b.y1 - d.y2) * mm, d.friction_force[side])
            })
            .collect()
    };
    let loops = Panel::new(
        &format!("damper {worst} (between blades {worst} and {next}): hysteresis loops"),
        "relative displacement, blade minus damper (mm)",
        "friction force (N)",
    )
    .with(Series::line(
        &format!("contact A, blade {worst}"),
        contact(0),
        colour::BLUE,
    ))
    .with(
        Series::line(&format!("contact B, blade {next}"), contact(1), colour::RED)
            .stroke(Stroke::Dashed),
    );
    written.extend(Figure::single(loops).save(&dir.join("loops"))?);
    Ok(())
}

/// The columns of [`disc_frf_rows`] before the blades' (`blade_NNN_y1_m`, the fundamental's
/// amplitude of each).
pub const DISC_FRF_COLUMNS: [&str; 3] = [
    "excitation_frequency_rad_s",
    "disc_speed_rad_s",
    "stable_turning_point_rule",
];

/// The columns after the blades'.
pub const DISC_FRF_WORST: [&str; 4] = ["worst_blade", "worst_y1_m", "stick_share", "slip_share"];

/// The columns after those, where the Floquet multipliers were found.
pub const DISC_FRF_FLOQUET: [&str; 2] = ["largest_multiplier", "stable_floquet"];

/// One row per point of a disc's continued curve, in order along it: Ω, ω, the turning-point
/// rule's stability, every blade's |Y1_j| (m), the worst blade and its amplitude, and the
/// shares of stick and slip over every contact; with `floquet` (one per point, or empty), the
/// largest multiplier's modulus and the stability it says (empty where none was found).
pub fn disc_frf_rows(
    curve: &[DiscHbSolution],
    floquet: &[Option<Floquet>],
) -> (Vec<String>, Vec<Vec<String>>) {
    let blades = curve.first().map_or(0, DiscHbSolution::blades);
    let with_floquet = !floquet.is_empty();
    let header = DISC_FRF_COLUMNS
        .iter()
        .map(|c| c.to_string())
        .chain((0..blades).map(|j| format!("blade_{j:03}_y1_m")))
        .chain(DISC_FRF_WORST.iter().map(|c| c.to_string()))
        .chain(
            DISC_FRF_FLOQUET
                .iter()
                .filter(|_| with_floquet)
                .map(|c| c.to_string()),
        )
        .collect();
    let rows = curve
        .iter()
        .enumerate()
        .map(|(i, p)| {
            let (worst, amplitude) = p.worst_blade();
            let shares = p.shares();
            let f = floquet.get(i).and_then(Option::as_ref);
            let floquet_fields = with_floquet.then(|| {
                [
                    f.map_or(String::new(), |f| field(f.largest)),
                    stable_field(f.map(Floquet::stable)),
                ]
            });
            [field(p.omega), field(p.disc_speed), stable_field(p.stable)]
                .into_iter()
                .chain(p.blade_amplitudes().into_iter().map(field))
                .chain([
                    worst.to_string(),
                    field(amplitude),
                    field(shares[0]),
                    field(shares[1]),
                ])
                .chain(floquet_fields.into_iter().flatten())
                .collect()
        })
        .collect();
    (header, rows)
}

fn stable_field(stable: Option<bool>) -> String {
    stable.map_or(String::new(), |s| s.to_string())
}

/// The time domain's rows, swept up then down (each in grid order): Ω, the direction, every
/// blade's |Y1_j| (m) over the last period, the worst blade and its amplitude, the periods
/// integrated, the last period's change, the distance left it implies and whether that came
/// below the tolerance.
pub fn time_domain_rows(up: &[DiscOrbit], down: &[DiscOrbit]) -> (Vec<String>, Vec<Vec<String>>) {
    let blades = up.first().or(down.first()).map_or(0, |o| o.blades.len());
    let header = [
        "excitation_frequency_rad_s".to_string(),
        "direction".to_string(),
    ]
    .into_iter()
    .chain((0..blades).map(|j| format!("blade_{j:03}_y1_m")))
    .chain(
        [
            "worst_blade",
            "worst_y1_m",
            "periods",
            "change",
            "remaining",
            "steady",
        ]
        .map(String::from),
    )
    .collect();
    let rows = [("up", up), ("down", down)]
        .into_iter()
        .flat_map(|(direction, orbits)| {
            orbits.iter().map(move |o| {
                let (j, a) = o.worst_blade();
                [field(o.omega), direction.to_string()]
                    .into_iter()
                    .chain(o.blades.iter().map(|y| field(y.norm())))
                    .chain([
                        j.to_string(),
                        field(a),
                        o.periods.to_string(),
                        field(o.change),
                        field(o.remaining),
                        o.steady.to_string(),
                    ])
                    .collect()
            })
        })
        .collect();
    (header, rows)
}

/// The peak of a curve's worst blade: (Ω (rad/s), blade, |Y1| (m)); `None` for no points.
pub fn worst_peak(curve: &[DiscHbSolution]) -> Option<(f64, usize, f64)> {
    curve
        .iter()
        .map(|p| {
            let (j, a) = p.worst_blade();
            (p.omega, j, a)
        })
        .max_by(|a, b| a.2.total_cmp(&b.2))
}

/// The disc's forced response in one figure: every blade's |Y1_j| against Ω (thin), the worst
/// blade's at each Ω (thick), and the tuned disc's (dashed, its cyclic sector), with the
/// points marked that are unstable by their Floquet multipliers (`floquet`, one per point, or
/// empty) where found and by the turning-point rule otherwise, and the time domain's worst
/// blade swept up and down (markers, where given); `stem`.png and .svg.
pub fn write_disc_frf(
    stem: &Path,
    title: &str,
    curve: &[DiscHbSolution],
    floquet: &[Option<Floquet>],
    tuned: &[DiscHbSolution],
    (up, down): (&[DiscOrbit], &[DiscOrbit]),
) -> Result<PathBuf, PlotError> {
    let blades = curve.first().map_or(0, DiscHbSolution::blades);
    let mm = |a: f64| a * 1e3;
    let mut panel = Panel::new(
        title,
        "excitation frequency (rad/s)",
        "|Y1| fundamental (mm)",
    );
    for j in 0..blades {
        let points = curve
            .iter()
            .map(|p| (p.omega, mm(p.blade_fundamental(j).norm())))
            .collect();
        let label = if j == 0 { "each blade" } else { "" };
        panel = panel.with(Series::line(label, points, colour::GREY).weight(0.6));
    }
    let worst = curve
        .iter()
        .map(|p| (p.omega, mm(p.worst_blade().1)))
        .collect();
    panel = panel.with(Series::line("worst blade", worst, colour::RED).weight(2.0));
    let unstable: Vec<(f64, f64)> = curve
        .iter()
        .enumerate()
        .filter(|(i, p)| {
            stability(floquet.get(*i).and_then(Option::as_ref), p.stable) == Some(false)
        })
        .map(|(_, p)| (p.omega, mm(p.worst_blade().1)))
        .collect();
    if !unstable.is_empty() {
        let label = if floquet.is_empty() {
            "unstable (turning-point rule)"
        } else {
            "unstable (Floquet)"
        };
        panel = panel.with(Series::line(label, unstable, colour::RED).stroke(Stroke::Markers));
    }
    for (label, orbits, c) in [
        ("time domain, swept up (worst blade)", up, colour::BLUE),
        ("time domain, swept down (worst blade)", down, colour::GREEN),
    ] {
        if !orbits.is_empty() {
            let points = orbits
                .iter()
                .map(|o| (o.omega, mm(o.worst_blade().1)))
                .collect();
            panel = panel.with(Series::line(label, points, c).stroke(Stroke::Markers));
        }
    }
    let reference = tuned
        .iter()
        .map(|p| (p.omega, mm(p.worst_blade().1)))
        .collect();
    panel = panel.with(Series::line("tuned disc", reference, colour::BLACK).stroke(Stroke::Dashed));
    let [png, _svg] = Figure::single(panel).save(stem)?;
    Ok(png)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Engine orders fold onto the diameters as a cyclic disc's do: N = 24, E = 21 excites
    /// nodal diameter 3 (backward), E = 24 diameter 0, E = 12 diameter 12.
    #[test]
    fn engine_orders_alias_onto_the_diameters() {
        assert_eq!(excited_diameter(21.0, 24), Some(3));
        assert_eq!(excited_diameter(3.0, 24), Some(3));
        assert_eq!(excited_diameter(24.0, 24), Some(0));
        assert_eq!(excited_diameter(12.0, 24), Some(12));
        assert_eq!(excited_diameter(1.0, 7), Some(1));
        assert_eq!(excited_diameter(5.0, 7), Some(2));
        assert_eq!(excited_diameter(1.5, 24), None);
    }

    /// One row per diameter 0 … N/2, each the sector's frequencies in rad/s and in Hz.
    #[test]
    fn the_table_has_each_diameter_in_both_units() {
        let sector = crate::config::Parameters::default().model();
        let disc = BladedDisc::tuned(sector, 7, 4e4);
        let (header, rows) = modes_rows(&disc);
        assert_eq!(header.len(), MODES_COLUMNS.len());
        assert_eq!(rows.len(), 4);
        for (n, row) in rows.iter().enumerate() {
            assert_eq!(row[0], n.to_string());
            let w: f64 = row[1].parse().unwrap();
            let f: f64 = row[5].parse().unwrap();
            assert!((w / (2.0 * PI) - f).abs() <= 1e-9 * f);
            assert_eq!(w, disc.sector_modes(n, Contacts::Stuck)[0]);
        }
    }
}
