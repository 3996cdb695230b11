//! `blade_dynamics`: a turbine blade with an under-platform friction damper on a rotating
//! bladed disc, after the paper in `shared/paper/` ("Dynamics of a Turbine Blade with an
//! Under-Platform Damper Considering the Bladed Disc's Rotation").
//!
//! Data flow: [`config`] (typed, validated parameters) -> [`model`] (the physics, pure) ->
//! [`integrator`] (event-located RK4) -> [`session`] (one run, its step and history) ->
//! [`session::Sink`]s: [`summary`], [`output`] (CSV), [`analysis`], [`bag`] (with [`msg`], the
//! message layouts) -> shells: the `blade_sim` command-line tool and the ROS 2 node ([`node`],
//! binary `blade_node`). The dependency rule and its test: `docs/ARCHITECTURE.md`.
//!
//! # The API
//!
//! What a library user needs is re-exported here; the modules hold the rest (the node's
//! internals are crate-private).
//!
//! ```
//! use blade_dynamics::{Every, ParameterSet, Parameters, Session, Sink, SinkError, Sample};
//!
//! /// The largest |y1| of a run.
//! struct PeakY1(f64);
//! impl Sink for PeakY1 {
//!     fn sample(&mut self, _step: u64, s: &Sample) -> Result<(), SinkError> {
//!         self.0 = self.0.max(s.y1.abs());
//!         Ok(())
//!     }
//! }
//!
//! let p = Parameters::default()
//!     .with_values([("simulation.duration", &blade_dynamics::config::Value::Double(0.05))])
//!     .unwrap();
//! let mut peak = Every::new(10, PeakY1(0.0));
//! Session::new(&p).run(p.steps(), &mut peak, |_| {}).unwrap();
//! assert!(peak.inner.0 > 0.0);
//! ```
//!
//! - Parameters: the simulation's [`Parameters`] and the shells' [`Settings`], together a
//!   [`Configuration`] (one parameters file, one set of ROS 2 parameters); [`ParameterSet`]
//!   (defaults, YAML files, `-p` values, validation), [`Value`],
//!   [`ConfigError`], [`ConfigErrors`].
//! - The core: [`Simulation`] (one step at a time), [`Sample`], [`Divergence`].
//! - A run: [`Session`] stepping a [`System`] (the blade's [`Simulation`]) into any [`Sink`]
//!   ([`Every`], tuples, `Option`), whose lifecycle (`finish`, `abandon`)
//!   [`Session::run_to_end`] drives; [`SinkError`], [`SessionError`]; a system's outputs as
//!   [`session::Column`]s ([`session::BLADE_COLUMNS`]).
//! - Sinks and readers: [`SummaryAccumulator`] / [`RunSummary`], [`CsvWriter`] /
//!   [`read_timeseries`], [`Recorder`] / [`Record`], [`bag::Recording`] / [`read_run`].
//! - Analysis: [`simulate`], [`RunAnalysis`] with [`AnalysisOptions`], [`run_sweep`] of a
//!   [`Sweep`], [`AnalysisError`]; the paper's Section 3: [`report::paper`].
//! - The node: [`node::run`] of a [`node::NodeConfig`].

// Every public item is documented (clippy turns this into an error in CI).
#![warn(missing_docs)]

pub mod analysis;
pub mod bag;
pub mod config;
pub mod integrator;
pub mod model;
pub mod msg;
#[cfg(feature = "node")]
pub mod node;
pub mod output;
#[cfg(feature = "reports")]
pub mod report;
pub mod session;
pub mod settings;
pub mod summary;
pub mod topics;
pub mod type_hash;

pub use analysis::run::{AnalysisOptions, RunAnalysis, simulate};
pub use analysis::sweep::{Sweep, run_sweep};
pub use analysis::{AnalysisError, Record, Recorder};
pub use bag::run::read_run;
pub use config::{ConfigError, ConfigErrors, ParameterSet, Parameters, Value};
pub use integrator::{Divergence, Sample, Simulation};
pub use output::{CsvWriter, read_timeseries};
pub use session::{Every, Session, SessionError, Sink, SinkError, System};
pub use settings::{Configuration, Settings};
pub use summary::{RunSummary, SummaryAccumulator};
