//! `blade_sim frf` and `blade_sim design`: the forced response at constant disc speed by
//! harmonic balance with continuation, checked point by point by the time integration, and the
//! design curve (resonant peak against a parameter).
//!
//! ```text
//! blade_sim frf --sweep frequency --from 700 --to 1400 --points 41 --up-down -p excitation.amplitude:=40 --out out/frf
//! blade_sim design --param damper.mass --from 0.01 --to 0.2 --points 41 \
//!     --link damper.equivalent_mass=damper.mass+0.009 -p excitation.amplitude:=40 --out out/design
//! ```

use crate::params::{ParamArgs, parameters_or_exit, write_parameters};
use crate::progress::job_bar;
use crate::ranges::{
    MAX_AFT_SAMPLES, MAX_FRF_POINTS, MAX_HARMONICS, MAX_POINT_TIME, MAX_SWEEP_POINTS, count, number,
};
use crate::{CliError, at};
use blade_dynamics::analysis::expression::Link;
use blade_dynamics::analysis::forced::MAX_STEPS_PER_PERIOD;
use blade_dynamics::analysis::forced::{
    DesignRequest, ForcedError, FrfRequest, KindOf, SteadySettings, check_design, default_range,
    design, frf,
};
use blade_dynamics::analysis::harmonic_balance::{
    DEFAULT_HARMONICS, HbError, HbSettings, SweepKind,
};
use blade_dynamics::analysis::sweep::Sweep;
use blade_dynamics::config::{ParameterSet, Parameters, Value, shown_number};
use blade_dynamics::report::frf::{frf_report, frf_rows, write_design, write_frf};
use std::path::PathBuf;

/// The design command's least points per curve: its peaks are refined by a parabola, and on
/// the README's design curve 40 and 200 give optima 1e-5 apart.
pub const DESIGN_CURVE_POINTS: usize = 40;

/// What both commands share: how each curve is swept and computed.
#[derive(clap::Args, Debug, Clone)]
pub struct CurveArgs {
    #[command(flatten)]
    pub params: ParamArgs,
    /// Sweep the excitation frequency at the disc speed of `disc.speed`, or the disc speed
    /// at the engine order of `excitation.engine_order` (always at constant speed: the
    /// spin-up profile does not apply).
    #[arg(long, default_value = "frequency", value_parser = ["frequency", "speed"])]
    pub sweep: String,
    /// Harmonics H of the balance (even and odd; 1 to 256).
    #[arg(long, default_value_t = DEFAULT_HARMONICS, allow_hyphen_values = true,
          value_parser = count(1, MAX_HARMONICS))]
    pub harmonics: usize,
    /// AFT samples per period (more than 2H, at most 65536; 0 chooses max(256, 16H) rounded
    /// to a power of 2).
    #[arg(long, default_value_t = 0, allow_hyphen_values = true,
          value_parser = count(0, MAX_AFT_SAMPLES))]
    pub samples: usize,
    /// Least points of each continued curve (its steps are bounded by the range over this;
    /// 2 to 100000); default 200 for frf, 40 for design (whose peaks are refined by a
    /// parabola).
    #[arg(long, allow_hyphen_values = true, value_parser = count(2, MAX_FRF_POINTS))]
    pub curve_points: Option<usize>,
    /// Time domain: a point is steady when its estimated distance to the periodic orbit is
    /// below this fraction of the blade's amplitude (> 0, at most 1).
    #[arg(long, default_value_t = 1e-6, allow_hyphen_values = true,
          value_parser = number(|x| x > 0.0 && x <= 1.0, "a fraction > 0 and at most 1"))]
    pub tolerance: f64,
    /// Time domain: simulated seconds allowed per point (> 0, at most 3600).
    #[arg(long, default_value_t = 60.0, value_name = "S", allow_hyphen_values = true,
          value_parser = number(|x| x > 0.0 && x <= MAX_POINT_TIME,
                                "a time in seconds > 0 and at most 3600 (an hour per point)"))]
    pub max_time: f64,
    /// Write the CSV, figures and report here (default: frf.csv on stdout).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// No progress bar.
    #[arg(long, short)]
    pub quiet: bool,
}

impl CurveArgs {
    fn kind(&self) -> KindOf {
        if self.sweep == "speed" {
            KindOf::Speed
        } else {
            KindOf::Frequency
        }
    }

    fn hb(&self) -> HbSettings {
        HbSettings {
            harmonics: self.harmonics,
            samples: self.samples,
            ..HbSettings::default()
        }
    }

    /// The time domain's settings (the options' ranges are checked as they are parsed).
    fn steady(&self, p: &Parameters) -> SteadySettings {
        SteadySettings {
            tolerance: self.tolerance,
            max_time: self.max_time,
            max_step: p.integration.step,
        }
    }
}

/// Arguments of `blade_sim frf`.
#[derive(clap::Args)]
pub struct FrfArgs {
    #[command(flatten)]
    pub curve: CurveArgs,
    /// First swept value (rad/s: Ω, or the disc speed); default 0.7 times the blade's own
    /// resonance.
    #[arg(long, requires = "to", allow_hyphen_values = true)]
    pub from: Option<f64>,
    /// Last swept value (rad/s); default 1.3 times the stuck system's first resonance.
    #[arg(long, requires = "from", allow_hyphen_values = true)]
    pub to: Option<f64>,
    /// Grid points of the time domain and the cross-check, both ends included (2 to 100000).
    #[arg(long, default_value_t = 41, allow_hyphen_values = true,
          value_parser = count(2, MAX_FRF_POINTS))]
    pub points: usize,
    /// Step the time domain down as well as up (in parallel), each point from the previous
    /// steady state.
    #[arg(long)]
    pub up_down: bool,
    /// The balance alone: no time integration.
    #[arg(long)]
    pub no_time_domain: bool,
}

/// Bad settings are bad input; a balance that does not converge is a failure of the work.
fn forced_error(e: ForcedError) -> CliError {
    match e {
        ForcedError::Invalid { .. } | ForcedError::Hb(HbError::Invalid { .. }) => {
            CliError::Input(e.to_string())
        }
        _ => CliError::Failure(e.to_string()),
    }
}

/// The swept range `(from, to)`: two different values whose excitation frequencies the time
/// domain resolves at `p`'s step h: at most π / h (the step samples the excitation at least
/// twice per period) and at least 2π / (MAX_STEPS_PER_PERIOD h) (a period of at most a
/// million steps); a swept disc speed also at most `disc.max_speed`.
pub(crate) fn check_range(
    names: (&str, &str),
    (from, to): (f64, f64),
    kind: &SweepKind,
    p: &Parameters,
) -> Result<(), CliError> {
    let h = p.integration.step;
    let (lo, mut hi) = (
        kind.swept(std::f64::consts::TAU / (MAX_STEPS_PER_PERIOD * h)),
        kind.swept(std::f64::consts::PI / h),
    );
    let what = match kind {
        SweepKind::Frequency { .. } => "frequencies",
        SweepKind::Speed { .. } => {
            hi = hi.min(p.disc.max_speed);
            "disc speeds"
        }
    };
    let within = |x: f64| x.is_finite() && (lo..=hi).contains(&x);
    if !(within(from) && within(to) && from != to) {
        return Err(CliError::Input(format!(
            "{} {} {} {}: expected two different positive {what} (rad/s) from {} to {}: \
             an excitation period of at most {MAX_STEPS_PER_PERIOD:e} and at least 2 steps of \
             integration.step = {} s{}",
            names.0,
            shown_number(from),
            names.1,
            shown_number(to),
            shown_number(lo),
            shown_number(hi),
            shown_number(h),
            if what == "disc speeds" {
                ", and at most disc.max_speed"
            } else {
                ""
            }
        )));
    }
    Ok(())
}

/// A table as CSV on stdout.
pub fn print_csv((header, rows): (Vec<String>, Vec<Vec<String>>)) -> Result<(), CliError> {
    let mut w = csv::Writer::from_writer(std::io::stdout());
    let fail = |e: csv::Error| match e.into_kind() {
        csv::ErrorKind::Io(e) => crate::console::stdout_error(e),
        other => CliError::Failure(format!("cannot write to stdout: {other:?}")),
    };
    w.write_record(&header).map_err(fail)?;
    for r in rows {
        w.write_record(&r).map_err(fail)?;
    }
    w.flush().map_err(crate::console::stdout_error)
}

/// Runs `blade_sim frf`.
pub fn frf_command(args: &FrfArgs) -> Result<(), CliError> {
    let c = &args.curve;
    let cfg = parameters_or_exit(&c.params, None)?;
    crate::params::single_blade_or_exit(&cfg, "frf")?;
    let p = &cfg.physics;
    let model = p.model();
    let force = p.excitation.amplitude;
    let kind = c.kind().kind(p);
    let (from, to) = match (args.from, args.to) {
        (Some(a), Some(b)) => (a, b),
        _ => default_range(&model, &kind),
    };
    check_range(("--from", "--to"), (from, to), &kind, p)?;
    let request = FrfRequest {
        kind,
        from,
        to,
        points: args.points,
        curve_points: c.curve_points.unwrap_or(200),
        hb: c.hb(),
        steady: c.steady(p),
        up_down: args.up_down,
        time_domain: !args.no_time_domain,
    };
    let jobs = if request.time_domain {
        args.points * if args.up_down { 2 } else { 1 }
    } else {
        0
    };
    let bar = job_bar(jobs, "time domain", c.quiet || jobs == 0);
    let result = frf(&model, force, &request, &|| bar.inc(1)).map_err(forced_error)?;
    bar.finish_and_clear();
    match &c.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(at(dir))?;
            let png = write_frf(dir, &result, &model, force)?;
            write_parameters(dir, &cfg)?;
            if !c.quiet {
                err!("{}", frf_report(&result, &model, force));
                errln!("wrote {} and the CSV beside it", png.display());
            }
        }
        None => {
            print_csv(frf_rows(&result))?;
            if !c.quiet {
                err!("{}", frf_report(&result, &model, force));
            }
        }
    }
    Ok(())
}

/// Arguments of `blade_sim design`.
#[derive(clap::Args)]
pub struct DesignArgs {
    #[command(flatten)]
    pub curve: CurveArgs,
    /// Dotted name of the design parameter, e.g. damper.mass.
    #[arg(long, value_name = "NAME")]
    pub param: String,
    /// First value of the parameter (its SI unit).
    #[arg(long, allow_hyphen_values = true, requires = "to")]
    pub from: f64,
    /// Last value of the parameter.
    #[arg(long, allow_hyphen_values = true)]
    pub to: f64,
    /// Points of the parameter range, both ends included (2 to 10000).
    #[arg(long, default_value_t = 41, allow_hyphen_values = true,
          value_parser = count(2, MAX_SWEEP_POINTS))]
    pub points: usize,
    /// Linked parameter, NAME=EXPR, set at each point after the swept one (repeatable).
    #[arg(long, value_name = "NAME=EXPR")]
    pub link: Vec<String>,
    /// First swept value of each curve (rad/s); default 0.7 times the blade's resonance.
    #[arg(long, requires = "range_to", allow_hyphen_values = true)]
    pub range_from: Option<f64>,
    /// Last swept value of each curve (rad/s); default 1.3 times the stuck resonance.
    #[arg(long, requires = "range_from", allow_hyphen_values = true)]
    pub range_to: Option<f64>,
    /// No time-domain spot checks (the ends and the optimum otherwise).
    #[arg(long)]
    pub no_checks: bool,
}

/// Runs `blade_sim design`.
pub fn design_command(args: &DesignArgs) -> Result<(), CliError> {
    let c = &args.curve;
    let cfg = parameters_or_exit(&c.params, None)?;
    crate::params::single_blade_or_exit(&cfg, "design")?;
    let base = &cfg.physics;
    let input = |e: String| CliError::Input(e);
    let mut sweep = Sweep::range(&args.param, args.from, args.to, args.points)
        .map_err(|e| input(e.to_string()))?;
    for l in &args.link {
        sweep = sweep.with_link(Link::parse(l).map_err(|e| input(e.to_string()))?);
    }
    sweep.check(base).map_err(|e| input(e.to_string()))?;
    if !matches!(base.get(&args.param), Ok(Value::Double(_))) {
        return Err(input(format!(
            "--param {}: a design parameter must be a number (double)",
            args.param
        )));
    }
    let range = match (args.range_from, args.range_to) {
        (Some(a), Some(b)) => {
            check_range(
                ("--range-from", "--range-to"),
                (a, b),
                &c.kind().kind(base),
                base,
            )?;
            Some((a, b))
        }
        _ => None,
    };
    let request = DesignRequest {
        kind: c.kind(),
        range,
        curve_points: c.curve_points.unwrap_or(DESIGN_CURVE_POINTS),
        hb: c.hb(),
        steady: c.steady(base),
        checks: !args.no_checks,
    };
    check_design(base, &request).map_err(forced_error)?;
    let bar = job_bar(args.points, "design", c.quiet);
    let result = design(base, &sweep, &request, &|| bar.inc(1))
        .map_err(|e| CliError::Input(e.to_string()))?;
    bar.finish_and_clear();
    if result.optimum.is_none() {
        let first = result
            .points
            .iter()
            .find_map(|d| d.peak.as_ref().err().cloned())
            .unwrap_or_default();
        return Err(CliError::Failure(format!(
            "no point of the design curve has a peak, nothing was written; the first point \
             failed with: {first}"
        )));
    }
    let what = format!(
        "Each point: the {} sweep {} by harmonic balance (H = {}), peak of the blade's \
         fundamental; F₀ = {} N.",
        c.kind().name(),
        range.map_or("over 0.7 ω_blade to 1.3 ω_stuck".into(), |(a, b)| format!(
            "from {a} to {b} rad/s"
        )),
        c.harmonics,
        base.excitation.amplitude
    );
    let text = blade_dynamics::report::frf::design_report(&sweep, &result, &what);
    match &c.out {
        Some(dir) => {
            std::fs::create_dir_all(dir).map_err(at(dir))?;
            let png = write_design(dir, &sweep, &result, &what)?;
            write_parameters(dir, &cfg)?;
            if !c.quiet {
                err!("{text}");
                errln!("wrote {} and the CSV beside it", png.display());
            }
        }
        None => {
            print_csv(blade_dynamics::report::frf::design_rows(&sweep, &result))?;
            if !c.quiet {
                err!("{text}");
            }
        }
    }
    Ok(())
}
