//! What the bladed disc's step costs: the paper's spin-up (3 s) and 7 s at speed for N = 24
//! against real time, and the cost of a step against N, with the bisection's windows
//! (`integrator::disc`) and, side by side, with every bisection point integrating the whole
//! ring. The disc is mistuned (k1 (1 + δ_j)², δ from a seed, σ = 2 %) and forced by the paper's
//! engine order 1 with nodal diameter 1, so its contacts switch at different instants; the
//! undamped disc is integrated alongside, as `blade_sim disc run` does.
//!
//! ```text
//! cargo bench --bench disc            # N = 4, 24, 72, 144: 1 s each, and N = 24 for 10 s
//! cargo bench --bench disc -- 24 48   # chosen N
//! ```
//!
//! One thread; a benchmark: it prints a table and asserts nothing.

use blade_dynamics::config::Parameters;
use blade_dynamics::integrator::DiscSimulation;
use blade_dynamics::model::bladed_disc::BladedDisc;
use std::time::Instant;

fn disc(n: usize, windows: bool, friction: bool) -> DiscSimulation {
    let p = Parameters::default();
    let mut sector = p.model();
    if !friction {
        // Contacts that never slip: the step without transitions (after the contacts close).
        sector.contact.friction_coefficient = 100.0;
    }
    // A fixed, zero-mean pattern of deviations (no random source needed for a benchmark).
    let deviations: Vec<f64> = (0..n)
        .map(|j| 0.02 * ((j as f64 * 2.399_963).sin()))
        .collect();
    let mean = deviations.iter().sum::<f64>() / n as f64;
    let deviations: Vec<f64> = deviations.iter().map(|d| d - mean).collect();
    let disc =
        BladedDisc::tuned(sector, n, 0.05 * sector.blade.stiffness).with_deviations(&deviations);
    DiscSimulation::new(disc, 1, p.drive(), p.integration()).with_windows(windows)
}

/// Seconds of wall time for `duration` simulated seconds; the transitions located.
fn time(n: usize, windows: bool, friction: bool, duration: f64) -> (f64, u64, u64) {
    let mut sim = disc(n, windows, friction);
    let steps = (duration / Parameters::default().integration.step).round() as u64;
    let start = Instant::now();
    for _ in 0..steps {
        sim.advance();
    }
    let wall = start.elapsed().as_secs_f64();
    (wall, sim.transition_counts().total(), sim.location_trials())
}

fn main() {
    let args: Vec<usize> = std::env::args()
        .skip(1)
        .filter_map(|a| a.parse().ok())
        .collect();
    let sizes = if args.is_empty() {
        vec![4, 24, 72, 144]
    } else {
        args
    };
    let h = Parameters::default().integration.step;
    println!("cost per step, 1 s from rest (the spin-up's first second)");
    println!(
        "| N | windows: us/step | ns/step/blade | whole ring: us/step | transitions | trial sub-steps per transition | stuck (μ = 100, no transitions): us/step |"
    );
    println!("|---|---|---|---|---|---|---|");
    for &n in &sizes {
        let (w, events, trials) = time(n, true, true, 1.0);
        let (r, _, _) = time(n, false, true, 1.0);
        let (free, _, _) = time(n, true, false, 1.0);
        let per_step = |s: f64| s / (1.0 / h) * 1e6;
        println!(
            "| {n} | {:.2} | {:.0} | {:.2} | {events} | {:.1} | {:.2} |",
            per_step(w),
            per_step(w) * 1e3 / n as f64,
            per_step(r),
            trials as f64 / events.max(1) as f64,
            per_step(free)
        );
    }
    if sizes.contains(&24) || std::env::args().len() == 1 {
        let (w, events, _) = time(24, true, true, 10.0);
        println!(
            "\nN = 24, spin-up 3 s + 7 s at speed: {w:.2} s of wall time, {:.1} times real \
             time, {events} transitions",
            10.0 / w
        );
    }
}
