//! `blade_sim analyze DIR`: the analyses of one `blade_sim run --out DIR` directory
//! (`timeseries.csv`, `parameters.yaml`, and `summary.json` if present): t0 of both
//! blades by bisection and linear scan, the reduction rates and companions, the steady loop,
//! portrait and spectra; written to `DIR/analysis/` (JSON, CSV, PNG, SVG) and summarised on
//! stdout.
//!
//! ```text
//! blade_sim run --duration 20 --out out/run && blade_sim analyze out/run
//! ```

use crate::CliError;
use crate::params::NODE_NAME;
use blade_dynamics::analysis::AnalysisError;
use blade_dynamics::analysis::Record;
use blade_dynamics::analysis::run::{AnalysisOptions, RunAnalysis};
use blade_dynamics::analysis::steady_response::SteadyResponse;
use blade_dynamics::analysis::steady_state::{
    MethodComparison, SearchMethod, Signal, SteadyStateSearch, steady_state_time,
};
use blade_dynamics::config::Parameters;
use blade_dynamics::output::{read_timeseries, write_table, write_text};
use blade_dynamics::report::figures::{
    Case, FLAGS, SteadyStateCase, phase_and_loop, save_with_data, steady_dynamics,
    steady_state_figure,
};
use blade_dynamics::report::plot::{Stroke, colour};
use blade_dynamics::report::{
    HARMONICS_HEADER, comparison_json, harmonics_rows, run_json, steady_json,
};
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
    /// Threshold on C for t0 (-).
    #[arg(long, default_value_t = 0.999)]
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
    let text = std::fs::read_to_string(&path).map_err(|e| {
        CliError::Input(format!(
            "{}: {e}; a directory from `blade_sim run --out DIR` has parameters.yaml, or give \
             the run's parameters with --params FILE",
            path.display()
        ))
    })?;
    Parameters::default()
        .with_yaml(&text, &path.display().to_string(), NODE_NAME)
        .map_err(|e| CliError::Input(format!("{}: {e}", path.display())))
}

/// Everything `analyze` computes for one full record.
pub struct FullAnalysis {
    /// The run's analysis (rates etc.), of the damped blade alone if the baseline failed.
    pub run: RunAnalysis,
    /// Why the baseline could not be analysed, if it could not.
    pub baseline_error: Option<String>,
    /// Bisection against linear scan, damped blade.
    pub damped_methods: MethodComparison,
    /// The same for the undamped blade.
    pub undamped_methods: Option<MethodComparison>,
    /// Bisection t0 for each of [`FLAGS`], damped and undamped (s) (NaN where none).
    pub flag_t0: [[f64; 3]; 2],
    /// Loop, portrait, spectra.
    pub steady: SteadyResponse,
}

impl FullAnalysis {
    /// Analyses `record` with `options`.
    pub fn new(record: &Record, options: &AnalysisOptions) -> Result<Self, CliError> {
        // A record that cannot be analysed as it is (too short, ending in the spin-up) is bad
        // input (exit 2); anything else is a failure of the analysis (exit 1).
        let fail = |e: AnalysisError| match e {
            AnalysisError::EndsBeforeWorkingSpeed { .. }
            | AnalysisError::RecordTooShort { .. }
            | AnalysisError::PeriodTooShort { .. }
            | AnalysisError::InvalidSetting { .. } => CliError::Input(e.to_string()),
            _ => CliError::Failure(e.to_string()),
        };
        let (run, baseline_error) = match RunAnalysis::new(record, options) {
            Ok(a) => (a, None),
            Err(e) if record.has_baseline() => {
                let mut damped_only = record.clone();
                damped_only.undamped_y1.clear();
                damped_only.undamped_v1.clear();
                let a = RunAnalysis::new(&damped_only, options).map_err(fail)?;
                (a, Some(e.to_string()))
            }
            Err(e) => return Err(fail(e)),
        };
        let signal = |name, values| Signal {
            name,
            values,
            start_time: record.start_time,
            interval: record.interval,
        };
        let flag = options.search.flag;
        let damped_methods =
            MethodComparison::new(&signal("y1", &record.y1), options.period, flag).map_err(fail)?;
        let undamped_methods = if baseline_error.is_none() && record.has_baseline() {
            Some(
                MethodComparison::new(&signal("y1'", &record.undamped_y1), options.period, flag)
                    .map_err(fail)?,
            )
        } else {
            None
        };
        let mut flag_t0 = [[f64::NAN; 3]; 2];
        for (k, values) in [&record.y1, &record.undamped_y1].into_iter().enumerate() {
            if k == 1 && undamped_methods.is_none() {
                continue;
            }
            for (j, (f, _)) in FLAGS.iter().enumerate() {
                let search = SteadyStateSearch {
                    flag: *f,
                    method: SearchMethod::Bisection,
                };
                if let Ok(s) = steady_state_time(&signal("y1", values), options.period, &search) {
                    flag_t0[k][j] = s.time;
                }
            }
        }
        let steady = SteadyResponse::new(record, options.period, run.damped.steady_state.time)
            .map_err(fail)?;
        Ok(Self {
            run,
            baseline_error,
            damped_methods,
            undamped_methods,
            flag_t0,
            steady,
        })
    }

    /// The JSON of everything.
    pub fn to_json(&self) -> serde_json::Value {
        json!({
            "run": run_json(&self.run),
            "baseline_error": self.baseline_error,
            "methods": {
                "y1": comparison_json(&self.damped_methods),
                "y1_undamped": self.undamped_methods.as_ref().map(comparison_json),
            },
            "t0_for_flags_s": FLAGS.iter().enumerate().map(|(j, (f, _))| json!({
                "flag": f,
                "y1": blade_dynamics::report::num(self.flag_t0[0][j]),
                "y1_undamped": blade_dynamics::report::num(self.flag_t0[1][j]),
            })).collect::<Vec<_>>(),
            "steady": steady_json(&self.steady),
        })
    }

    /// Fig. 10 for this run.
    pub fn steady_state_figure(&self, record: &Record) -> blade_dynamics::report::plot::Figure {
        let mut cases = vec![SteadyStateCase {
            label: "damped blade y₁",
            values: &record.y1,
            start_time: record.start_time,
            interval: record.interval,
            trace: &self.damped_methods.trace,
            t0: self.flag_t0[0],
            bisection_path: &self.damped_methods.bisection_path,
            linear_t0: self.damped_methods.linear.time,
        }];
        if let Some(u) = &self.undamped_methods {
            cases.push(SteadyStateCase {
                label: "undamped blade y₁′",
                values: &record.undamped_y1,
                start_time: record.start_time,
                interval: record.interval,
                trace: &u.trace,
                t0: self.flag_t0[1],
                bisection_path: &u.bisection_path,
                linear_t0: u.linear.time,
            });
        }
        steady_state_figure(&cases)
    }
}

/// Runs the command.
pub fn analyze_command(args: &AnalyzeArgs) -> Result<(), CliError> {
    if !(args.flag > 0.0 && args.flag < 1.0) {
        return Err(CliError::Input(format!(
            "--flag {}: expected 0 < flag < 1",
            args.flag
        )));
    }
    let is_bag = args.dir.is_file()
        || args.dir.join("metadata.yaml").is_file()
        || (!args.dir.join("timeseries.csv").exists()
            && std::fs::read_dir(&args.dir).is_ok_and(|d| {
                d.flatten()
                    .any(|e| e.path().extension().is_some_and(|x| x == "mcap"))
            }));
    let mut bag_report = None;
    let (params, record) = if is_bag {
        let given = match &args.params {
            Some(p) => Some(run_parameters(&args.dir, Some(p))?),
            None => None,
        };
        let run = blade_dynamics::bag::run::read_run(&args.dir, args.topic.as_deref(), given)
            .map_err(|e| CliError::Input(e.to_string()))?;
        print_bag_report(&run.report);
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
    std::fs::create_dir_all(&out)?;
    // The run's own summary (refined N and f1 ranges, transitions) goes along, if present.
    let summary: Option<serde_json::Value> = std::fs::read_to_string(args.dir.join("summary.json"))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    let mut json = full.to_json();
    json["run_summary"] = summary.clone().unwrap_or(serde_json::Value::Null);
    json["bag"] = bag_report.unwrap_or(serde_json::Value::Null);
    let text = serde_json::to_string_pretty(&json).map_err(std::io::Error::other)?;
    write_text(&out.join("analysis.json"), &(text + "\n"))?;
    write_table(
        &out.join("harmonics.csv"),
        &HARMONICS_HEADER,
        &harmonics_rows(&full.steady),
    )?;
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
        println!(
            "run: N {} … {} N, f1 {} … {} N, {} stick→slip transitions (summary.json)",
            s["normal_load_n"]["min"],
            s["normal_load_n"]["max"],
            s["friction_force_n"]["min"],
            s["friction_force_n"]["max"],
            s["transitions"]["stick_to_slip"]
        );
    }
    print_summary(&full, &out);
    Ok(())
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

fn print_bag_report(r: &blade_dynamics::bag::run::BagRunReport) {
    println!(
        "bag: {} samples from {} messages on {} ({}), {} events",
        r.samples, r.messages, r.topic, r.type_name, r.events
    );
    if r.replayed {
        println!(
            "replay of the events: |y1 recorded - replayed| <= {:.3e} m{}; the undamped baseline and damper velocity are the replay's",
            r.replay_y1_deviation.unwrap_or(f64::NAN),
            r.replay_baseline_deviation
                .map(|d| format!(", |y1' recorded - replayed| <= {d:.3e} m"))
                .unwrap_or_default()
        );
    }
    for w in &r.warnings {
        println!("warning: {w}");
    }
}

fn print_summary(full: &FullAnalysis, out: &Path) {
    let a = &full.run;
    let line = |name: &str, m: &MethodComparison| {
        println!(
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
        )
    };
    println!(
        "period T = {:.6} s (f_e = {:.4} Hz), flag {}",
        a.options.period,
        1.0 / a.options.period,
        a.options.search.flag
    );
    line("y1", &full.damped_methods);
    if let Some(u) = &full.undamped_methods {
        line("y1'", u);
    }
    if let Some(e) = &full.baseline_error {
        println!("undamped baseline not analysed: {e}");
    }
    let pct = |x: Option<f64>| x.map_or("-".to_string(), |v| format!("{:.2} %", 100.0 * v));
    if let (Some(r), Some(c)) = (a.rates, a.companions) {
        println!(
            "E_ds = {}  E_dt = {}  A_ds = {}  A_dt = {}",
            pct(Some(r.steady_power)),
            pct(r.transient_power),
            pct(Some(r.steady_amplitude)),
            pct(r.transient_amplitude)
        );
        println!(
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
    println!(
        "loop: {:.4e} J per cycle, stick {:.1} %, slip {:.1} %, separated {:.1} %, asymmetry of f1 {:.4}",
        s.hysteresis.dissipated_energy,
        100.0 * s.hysteresis.stick_fraction,
        100.0 * s.hysteresis.slip_fraction,
        100.0 * s.hysteresis.separated_fraction,
        s.hysteresis.force_asymmetry
    );
    println!(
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
    println!(
        "periodicity of y1: residual {:.2e} at T, {:.3} at T/2",
        s.portrait.periodicity.at_period, s.portrait.periodicity.at_half_period
    );
    for w in &a.warnings {
        println!("warning: {w}");
    }
    println!("wrote {}", out.display());
}
