//! The analysis of one sweep point of `blade_sim paper`: the steady-state time of a 20 s
//! record by the paper's bisection and by the linear scan, the metrics of the reduction rates,
//! and the whole `RunAnalysis` with the paper's cross-check.
//!
//! ```text
//! cargo bench --features bench --bench analysis
//! ```
//!
//! `sweep_point_20s` times the integration of such a point into its record, with both blades
//! and with the damped blade alone.
//!
//! The record is the paper's default case run for 20 s (1 000 001 samples of y1 and y1'), made
//! once before the timings.

use blade_dynamics::analysis::reduction::BladeMetrics;
use blade_dynamics::analysis::run::{AnalysisOptions, RunAnalysis, simulate, simulate_reusing};
use blade_dynamics::analysis::{
    Columns, Record, SearchMethod, Signal, SteadyStateSearch, steady_state_time,
};
use blade_dynamics::config::{ParameterSet, Parameters, Value};
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn paper_record() -> (Parameters, Record) {
    let p = Parameters::default()
        .with_values([("simulation.duration", &Value::Double(20.0))])
        .expect("valid parameters");
    let run = simulate(&p, Columns::Displacements, &mut |_, _| {}).expect("the run");
    (p, run.record)
}

fn analysis(c: &mut Criterion) {
    let (p, record) = paper_record();
    let options = AnalysisOptions::for_parameters(&p);
    let signal = |name, values| Signal {
        name,
        values,
        start_time: record.start_time,
        interval: record.interval,
    };
    let search = |method| SteadyStateSearch {
        method,
        ..SteadyStateSearch::default()
    };
    let mut g = c.benchmark_group("analysis_20s");
    g.sample_size(10);
    for (name, values) in [("y1", &record.y1), ("y1'", &record.undamped_y1)] {
        for method in [SearchMethod::Bisection, SearchMethod::LinearScan] {
            g.bench_function(format!("steady_state_time/{}/{name}", method.name()), |b| {
                b.iter(|| {
                    black_box(
                        steady_state_time(&signal(name, values), options.period, &search(method))
                            .expect("steady"),
                    )
                })
            });
        }
    }
    let steady = steady_state_time(
        &signal("y1", &record.y1),
        options.period,
        &search(SearchMethod::Bisection),
    )
    .expect("steady");
    g.bench_function("blade_metrics/y1", |b| {
        b.iter(|| {
            black_box(BladeMetrics::new(
                &signal("y1", &record.y1),
                Some(&record.v1),
                &steady,
                options.period,
                &options.companions,
            ))
        })
    });
    let mut paper = options;
    paper.cross_check = true;
    g.bench_function("run_analysis/paper_cross_checked", |b| {
        b.iter(|| black_box(RunAnalysis::new(&record, &paper).expect("analysis")))
    });
    g.finish();
}

/// The integration of one sweep point into its record: both blades (a sweep's first point),
/// and the damped blade alone (the points that share its baseline).
fn sweep_point(c: &mut Criterion) {
    let (p, _) = paper_record();
    let mut damped_only = p.clone();
    damped_only.simulation.baseline = false;
    let mut g = c.benchmark_group("sweep_point_20s");
    g.sample_size(10);
    for (name, p) in [("both_blades", &p), ("damped_only", &damped_only)] {
        let mut spent = Some(Record::default());
        g.bench_function(format!("simulate/{name}"), |b| {
            b.iter(|| {
                let run = simulate_reusing(
                    p,
                    Columns::Displacements,
                    spent.take().unwrap_or_default(),
                    &mut |_, _| {},
                )
                .expect("the run");
                let y = run.record.y1[run.record.len() / 2];
                spent = Some(run.record);
                black_box(y)
            })
        });
    }
    g.finish();
}

criterion_group!(benches, analysis, sweep_point);
criterion_main!(benches);
