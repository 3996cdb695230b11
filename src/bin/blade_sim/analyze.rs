//! `blade_sim analyze DIR`: the analyses of one `blade_sim run --out DIR` directory
//! (`timeseries.csv`, `parameters.yaml`, and `summary.json` if present): t0 of both
//! blades by bisection and linear scan, the reduction rates and companions, the steady loop,
//! portrait and spectra; written to `DIR/analysis/` (JSON, CSV, PNG, SVG) and summarised on
//! stdout.
//!
//! ```text
//! blade_sim run --duration 20 --out out/run && blade_sim analyze out/run
//! ```

use crate::params::{NODE_NAME, read_parameters_file};
use crate::{CliError, at};
use blade_dynamics::analysis::run::AnalysisOptions;
use blade_dynamics::analysis::steady_state::MethodComparison;
use blade_dynamics::config::{ParameterSet, Parameters};
use blade_dynamics::output::{read_timeseries, write_table, write_text};
use blade_dynamics::report::figures::{Case, phase_and_loop, save_with_data, steady_dynamics};
use blade_dynamics::report::full::FullAnalysis;
use blade_dynamics::report::plot::{Stroke, colour};
use blade_dynamics::report::{HARMONICS_HEADER, harmonics_rows};
use blade_dynamics::settings::Configuration;
use serde_json::json;
use std::path::{Path, PathBuf};

/// Arguments of `blade_sim analyze`.
#[derive(clap::Args)]
pub struct AnalyzeArgs {
    /// A directory written by `blade_sim run --out DIR` (timeseries.csv, parameters.yaml), or
    /// a bag: a rosbag2 directory in MCAP storage (or one .mcap file) recorded by
    /// `blade_node --record`, `blade_sim run --bag` or `ros2 bag record` of the node's topics.
    pub dir: PathBuf,
    /// In a bag of several blades: the `state_batch` (or `state`) topic to analyse.
    #[arg(long, value_name = "TOPIC")]
    pub topic: Option<String>,
    /// The run's parameters, if DIR has no parameters.yaml (older runs).
    #[arg(long = "params", value_name = "FILE")]
    pub params: Option<PathBuf>,
    /// Threshold on C for t0 (-), strictly between 0 and 1.
    #[arg(long, default_value_t = 0.999, allow_hyphen_values = true,
          value_parser = crate::ranges::flag())]
    pub flag: f64,
    /// Where to write the results (default DIR/analysis).
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Only print and write JSON/CSV, no plots.
    #[arg(long)]
    pub no_plots: bool,
}

/// The parameters of a run directory (DIR/parameters.yaml or `--params`).
pub fn run_parameters(dir: &Path, given: Option<&Path>) -> Result<Parameters, CliError> {
    let path = given.map_or_else(|| dir.join("parameters.yaml"), Path::to_path_buf);
    let text = read_parameters_file(&path).map_err(|e| {
        CliError::Input(format!(
            "{e}; a directory from `blade_sim run --out DIR` has parameters.yaml, or give the \
             run's parameters with --params FILE"
        ))
    })?;
    Configuration::default()
        .with_yaml(&text, &path.display().to_string(), NODE_NAME)
        .map(|c| c.physics)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
}

/// Runs the command.
pub fn analyze_command(args: &AnalyzeArgs) -> Result<(), CliError> {
    let is_bag = is_bag(&args.dir, "timeseries.csv");
    let mut bag_report = None;
    let (params, record) = if is_bag {
        let given = match &args.params {
            Some(p) => Some(run_parameters(&args.dir, Some(p))?),
            None => None,
        };
        let run = without_panic_output(|| {
            blade_dynamics::bag::run::read_run(&args.dir, args.topic.as_deref(), given)
        })
        .map_err(|e| CliError::Input(e.to_string()))?;
        print_bag_report(&run.report)?;
        bag_report = Some(bag_json(&run.report));
        (run.parameters, run.record)
    } else {
        let params = run_parameters(&args.dir, args.params.as_deref())?;
        let record = read_timeseries(&args.dir.join("timeseries.csv"))
            .map_err(|e| CliError::Input(e.to_string()))?;
        (params, record)
    };
    let mut options = AnalysisOptions::for_parameters(&params);
    options.search.flag = args.flag;
    let full = FullAnalysis::new(&record, &options)?;
    let out = args.out.clone().unwrap_or_else(|| {
        if args.dir.is_file() {
            args.dir.with_extension("analysis")
        } else {
            args.dir.join("analysis")
        }
    });
    std::fs::create_dir_all(&out).map_err(at(&out))?;
    // The run's own summary (refined N and f1 ranges, transitions) goes along, if present.
    let summary: Option<serde_json::Value> = std::fs::read_to_string(args.dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let mut json = full.to_json();
    json["run_summary"] = summary.clone().unwrap_or(serde_json::Value::Null);
    json["bag"] = bag_report.unwrap_or(serde_json::Value::Null);
    let text = serde_json::to_string_pretty(&json).map_err(|e| CliError::Failure(e.to_string()))?;
    let json_path = out.join("analysis.json");
    write_text(&json_path, &(text + "\n")).map_err(at(&json_path))?;
    let harmonics_path = out.join("harmonics.csv");
    write_table(
        &harmonics_path,
        &HARMONICS_HEADER,
        &harmonics_rows(&full.steady),
    )
    .map_err(at(&harmonics_path))?;
    if !args.no_plots {
        let case = Case {
            label: "this run",
            colour: colour::BLUE,
            stroke: Stroke::Solid,
        };
        let period = options.period;
        save_with_data(
            &phase_and_loop(
                "run",
                &[(case, &full.steady.portrait, &full.steady.hysteresis)],
            ),
            &out.join("phase_loop"),
        )?;
        let case = Case {
            label: "this run",
            colour: colour::BLUE,
            stroke: Stroke::Solid,
        };
        save_with_data(
            &steady_dynamics(
                "run",
                period,
                3,
                &[(
                    case,
                    &record,
                    &full.steady.spectrum_y1,
                    &full.steady.spectrum_f1,
                )],
            ),
            &out.join("steady"),
        )?;
        save_with_data(
            &full.steady_state_figure(&record),
            &out.join("steady_state_time"),
        )?;
    }
    if let Some(s) = &summary {
        outln!(
            "run: N {} … {} N, f1 {} … {} N, {} stick→slip transitions (summary.json)",
            s["normal_load_n"]["min"],
            s["normal_load_n"]["max"],
            s["friction_force_n"]["min"],
            s["friction_force_n"]["max"],
            s["transitions"]["stick_to_slip"]
        );
    }
    print_summary(&full, &out)
}

/// Whether `dir` is a bag: one file, a directory with `metadata.yaml`, or without the run's
/// `own` output (`timeseries.csv`, `blades`) and with `.mcap` files.
pub(crate) fn is_bag(dir: &std::path::Path, own: &str) -> bool {
    dir.is_file()
        || dir.join("metadata.yaml").is_file()
        || (!dir.join(own).exists()
            && std::fs::read_dir(dir).is_ok_and(|d| {
                d.flatten()
                    .any(|e| e.path().extension().is_some_and(|x| x == "mcap"))
            }))
}

/// Runs `f` without the panic hook's output: the bag reader turns a panic of the MCAP crate
/// on a damaged file into an error naming the file, which is what the user is to see, not a
/// "panicked at" line before it. A panic that escapes `f` is still reported, with its message,
/// and ends the process as before. (Nothing else runs while a bag is read.)
pub(crate) fn without_panic_output<T>(f: impl FnOnce() -> T) -> T {
    use std::sync::{Arc, Mutex};
    let seen: Arc<Mutex<Option<String>>> = Arc::default();
    let hook = std::panic::take_hook();
    let keep = Arc::clone(&seen);
    std::panic::set_hook(Box::new(move |info| {
        if let Ok(mut s) = keep.lock() {
            *s = Some(info.to_string());
        }
    }));
    let result = std::panic::catch_unwind(std::panic::AssertUnwindSafe(f));
    std::panic::set_hook(hook);
    match result {
        Ok(v) => v,
        Err(panic) => {
            if let Some(message) = seen.lock().ok().and_then(|mut s| s.take()) {
                errln!("{message}");
            }
            std::panic::resume_unwind(panic)
        }
    }
}

fn bag_json(r: &blade_dynamics::bag::run::BagRunReport) -> serde_json::Value {
    json!({
        "topic": r.topic,
        "type": r.type_name,
        "samples": r.samples,
        "messages": r.messages,
        "events": r.events,
        "replayed": r.replayed,
        "replay_y1_max_deviation_m": r.replay_y1_deviation,
        "replay_baseline_max_deviation_m": r.replay_baseline_deviation,
        "files": r.read.files,
        "truncated": r.read.truncated.iter().map(|(f, e)| json!({"file": f, "error": e})).collect::<Vec<_>>(),
        "warnings": r.warnings,
    })
}

fn print_bag_report(r: &blade_dynamics::bag::run::BagRunReport) -> Result<(), CliError> {
    outln!(
        "bag: {} samples from {} messages on {} ({}), {} events",
        r.samples,
        r.messages,
        r.topic,
        r.type_name,
        r.events
    );
    if r.replayed {
        outln!(
            "replay of the events: |y1 recorded - replayed| <= {:.3e} m{}; the undamped baseline and damper velocity are the replay's",
            r.replay_y1_deviation.unwrap_or(f64::NAN),
            r.replay_baseline_deviation
                .map(|d| format!(", |y1' recorded - replayed| <= {d:.3e} m"))
                .unwrap_or_default()
        );
    }
    for w in &r.warnings {
        outln!("warning: {w}");
    }
    Ok(())
}

fn print_summary(full: &FullAnalysis, out: &Path) -> Result<(), CliError> {
    let a = &full.run;
    let line = |name: &str, m: &MethodComparison| -> Result<(), CliError> {
        outln!(
            "{name:<4} t0 = {:.5} s by bisection ({} correlations), {:.5} s by linear scan ({} windows, {} evaluated){}",
            m.bisection.time,
            m.bisection.correlations,
            m.linear.time,
            m.linear.correlations,
            m.linear.evaluations,
            if m.stepped_over > 0 {
                format!(
                    "; the bisection stepped over {} failing windows",
                    m.stepped_over
                )
            } else {
                String::new()
            }
        );
        Ok(())
    };
    outln!(
        "period T = {:.6} s (f_e = {:.4} Hz), flag {}",
        a.options.period,
        1.0 / a.options.period,
        a.options.search.flag
    );
    line("y1", &full.damped_methods)?;
    if let Some(u) = &full.undamped_methods {
        line("y1'", u)?;
    }
    if let Some(e) = &full.baseline_error {
        outln!("undamped baseline not analysed: {e}");
    }
    let pct = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{:.2} %", 100.0 * v));
    if let (Some(r), Some(c)) = (a.rates, a.companions) {
        outln!(
            "E_ds = {}  E_dt = {}  A_ds = {}  A_dt = {}",
            pct(Some(r.steady_power)),
            pct(r.transient_power),
            pct(Some(r.steady_amplitude)),
            pct(r.transient_amplitude)
        );
        outln!(
            "companions: E_ds(last {} periods) = {}  E_dt(0..{} s) = {}  A_ds(last period) = {}  A_dt(whole run) = {}",
            a.options.companions.periods,
            pct(Some(c.steady_power)),
            a.options.companions.transient_horizon,
            pct(Some(c.transient_power)),
            pct(Some(c.steady_amplitude)),
            pct(Some(c.transient_amplitude))
        );
    }
    let s = &full.steady;
    outln!(
        "loop: {:.4e} J per cycle, stick {:.1} %, slip {:.1} %, separated {:.1} %, asymmetry of f1 {:.4}",
        s.hysteresis.dissipated_energy,
        100.0 * s.hysteresis.stick_fraction,
        100.0 * s.hysteresis.slip_fraction,
        100.0 * s.hysteresis.separated_fraction,
        s.hysteresis.force_asymmetry
    );
    outln!(
        "harmonics (relative to the fundamental): y1 largest even {:.3e} (order {}), odd {:.3e} (order {}); f1 even {:.3e} (order {}), odd {:.3e} (order {})",
        s.harmonics_y1.largest_even,
        s.harmonics_y1.largest_even_order,
        s.harmonics_y1.largest_odd,
        s.harmonics_y1.largest_odd_order,
        s.harmonics_f1.largest_even,
        s.harmonics_f1.largest_even_order,
        s.harmonics_f1.largest_odd,
        s.harmonics_f1.largest_odd_order
    );
    outln!(
        "periodicity of y1: residual {:.2e} at T, {:.3} at T/2",
        s.portrait.periodicity.at_period,
        s.portrait.periodicity.at_half_period
    );
    for w in &a.warnings {
        outln!("warning: {w}");
    }
    outln!("wrote {}", out.display());
    Ok(())
}
