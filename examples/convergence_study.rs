//! Convergence study behind the default integration step (README, "Choice of step").
//!
//! ```text
//! cargo run --release --example convergence_study
//! ```
//!
//! Runs the paper's default 10 s case (spin-up and steady state) with the step halved from
//! 8e-5 s to 2.5e-6 s and prints the headline figures of `blade_sim run` with their relative
//! change against the next finer step. The default step is the largest whose figures change by
//! less than 1e-5.

use blade_dynamics::config::{ParameterSet, Parameters, Value};
use blade_dynamics::integrator::Simulation;
use blade_dynamics::summary::SummaryAccumulator;

fn main() {
    let steps = [8e-5, 4e-5, 2e-5, 1e-5, 5e-6, 2.5e-6];
    let names = [
        "max|y1| damped",
        "max|y1| undamped",
        "N max",
        "f1 min",
        "f1 max",
        "y1(10 s)",
    ];
    let mut rows = Vec::new();
    for h in steps {
        let p = Parameters::default()
            .with_values([("integration.step", &Value::Double(h))])
            .expect("valid step");
        let mut sim = Simulation::new(p.model(), p.drive(), p.integration());
        let mut acc = SummaryAccumulator::new();
        let mut last = sim.sample();
        acc.observe(&last);
        for _ in 0..p.steps() {
            last = sim.step();
            for e in sim.step_events() {
                acc.observe_event(e);
            }
            acc.observe(&last);
        }
        let s = acc.finish(sim.steps(), sim.transition_counts(), None, 0.0, 0.0);
        let undamped = s.max_abs_y1_undamped_m.map_or(f64::NAN, |p| p.value);
        rows.push((
            h,
            [
                s.max_abs_y1_damped_m.value,
                undamped,
                s.normal_load_n.max,
                s.friction_force_n.min,
                s.friction_force_n.max,
                last.y1,
            ],
            s.transitions.total(),
        ));
    }
    println!(
        "{:>9} {:>6}  {}",
        "step [s]",
        "trans.",
        names.map(|n| format!("{n:>28}")).join("")
    );
    for (i, (h, v, t)) in rows.iter().enumerate() {
        let cells: Vec<String> = v
            .iter()
            .enumerate()
            .map(|(j, x)| match rows.get(i + 1) {
                Some((_, finer, _)) => {
                    format!("{x:>16.9e} ({:>8.1e})", ((x - finer[j]) / finer[j]).abs())
                }
                None => format!("{x:>16.9e} {:>10}", ""),
            })
            .collect();
        println!("{h:>9.1e} {t:>6}  {}", cells.join(""));
    }
    println!("(in brackets: relative change against the next finer step)");
}
