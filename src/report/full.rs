//! Everything `blade_sim analyze` computes for one full record: the run's analysis, t0 by
//! bisection against the linear scan for both blades, t0 at each of the figure's flags, and
//! the steady response; with its JSON and Fig. 10.

use crate::analysis::AnalysisError;
use crate::analysis::Record;
use crate::analysis::run::{AnalysisOptions, RunAnalysis};
use crate::analysis::steady_response::SteadyResponse;
use crate::analysis::steady_state::{
    MethodComparison, SearchMethod, Signal, SteadyStateSearch, steady_state_time,
};
use crate::report::figures::{FLAGS, SteadyStateCase, steady_state_figure};
use crate::report::{comparison_json, run_json, steady_json};
use serde_json::json;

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
    pub fn new(record: &Record, options: &AnalysisOptions) -> Result<Self, AnalysisError> {
        let (run, baseline_error) = match RunAnalysis::new(record, options) {
            Ok(a) => (a, None),
            Err(e) if record.has_baseline() => {
                let mut damped_only = record.clone();
                damped_only.undamped_y1.clear();
                damped_only.undamped_v1.clear();
                let a = RunAnalysis::new(&damped_only, options)?;
                (a, Some(e.to_string()))
            }
            Err(e) => return Err(e),
        };
        let signal = |name, values| Signal {
            name,
            values,
            start_time: record.start_time,
            interval: record.interval,
        };
        let flag = options.search.flag;
        let damped_methods =
            MethodComparison::new(&signal("y1", &record.y1), options.period, flag)?;
        let undamped_methods = if baseline_error.is_none() && record.has_baseline() {
            Some(MethodComparison::new(
                &signal("y1'", &record.undamped_y1),
                options.period,
                flag,
            )?)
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
        let steady = SteadyResponse::new(record, options.period, run.damped.steady_state.time)?;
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
                "y1": crate::report::num(self.flag_t0[0][j]),
                "y1_undamped": crate::report::num(self.flag_t0[1][j]),
            })).collect::<Vec<_>>(),
            "steady": steady_json(&self.steady),
        })
    }

    /// Fig. 10 for this run.
    pub fn steady_state_figure(&self, record: &Record) -> crate::report::plot::Figure {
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
