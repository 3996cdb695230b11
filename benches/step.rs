//! Integration speed on the paper's default run: ns per step and simulated seconds per wall
//! second.
//!
//! ```text
//! cargo bench --features bench --bench step
//! ```
//!
//! `paper_default_10s/damped+baseline` is one whole default run (10 s simulated: 3 s spin-up
//! and 7 s steady state, with every stick/slip transition located); criterion reports the time
//! per run, and the ns per step is that time divided by the 500 000 steps of 2e-5 s.

use blade_dynamics::config::{ParameterSet, Parameters, Value};
use blade_dynamics::integrator::Simulation;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

fn run(params: &Parameters, baseline: bool) -> f64 {
    let mut sim = Simulation::new(params.model(), params.drive(), params.integration())
        .with_baseline(baseline);
    let mut acc = 0.0;
    for _ in 0..params.steps() {
        acc += sim.step().y1;
    }
    acc
}

fn paper_default(c: &mut Criterion) {
    let params = Parameters::default();
    let mut g = c.benchmark_group("paper_default_10s");
    g.sample_size(10);
    g.bench_function("damped+baseline", |b| {
        b.iter(|| black_box(run(&params, true)))
    });
    g.bench_function("damped_only", |b| b.iter(|| black_box(run(&params, false))));
    g.finish();
}

/// The parts of the default run's cost: 10 s at the paper's 600 rad/s from t = 0, with the
/// contact stuck throughout (no transitions), and with the paper's friction (two stick/slip
/// transitions per period); damped blade only.
fn constant_speed(c: &mut Criterion) {
    let constant = |mu: f64| {
        Parameters::default()
            .with_values([
                ("disc.profile", &Value::String("constant".into())),
                ("contact.friction_coefficient", &Value::Double(mu)),
            ])
            .expect("valid parameters")
    };
    let mut g = c.benchmark_group("constant_speed_10s");
    g.sample_size(10);
    let stuck = constant(1e3);
    g.bench_function("contact_stuck", |b| {
        b.iter(|| black_box(run(&stuck, false)))
    });
    let friction = constant(0.2);
    g.bench_function("paper_friction", |b| {
        b.iter(|| black_box(run(&friction, false)))
    });
    g.finish();
}

criterion_group!(benches, paper_default, constant_speed);
criterion_main!(benches);
