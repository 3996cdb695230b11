//! What the bladed disc's step costs: the paper's spin-up (3 s) and 7 s at speed for N = 24
//! against real time, and the cost of a step against N at the working speed, with the event
//! location's windows (`integrator::disc`) and, side by side, with every trial point
//! integrating the whole ring, and with contacts that never slip (the step without
//! transitions). The disc is mistuned (k1 (1 + δ_j)², a fixed zero-mean pattern, 2 %),
//! coupled by kc = 0.05 k1 and forced by the paper's engine order 1 in nodal diameter 1, so
//! its contacts switch at different instants; the undamped disc is integrated alongside, as
//! `blade_sim disc run` does.
//!
//! ```text
//! cargo bench --bench disc            # N = 4, 24, 72, 144, and N = 24 through the spin-up
//! cargo bench --bench disc -- 24 48   # chosen N
//! ```
//!
//! Each figure is the fastest of three runs, the variants taking turns (this machine's speed
//! drifts by tens of percent within minutes). One thread; a benchmark: it prints a table and
//! asserts nothing.

use blade_dynamics::config::Parameters;
use blade_dynamics::integrator::DiscSimulation;
use blade_dynamics::model::DiscMotion;
use blade_dynamics::model::bladed_disc::BladedDisc;
use std::time::Instant;

#[derive(Clone, Copy, PartialEq)]
enum Variant {
    Windows,
    WholeRing,
    Stuck,
}

fn disc(n: usize, variant: Variant, spin_up: bool) -> DiscSimulation {
    let p = Parameters::default();
    let mut sector = p.model();
    if variant == Variant::Stuck {
        sector.contact.friction_coefficient = 100.0;
    }
    // A fixed, zero-mean pattern of deviations (no random source needed for a benchmark).
    let deviations: Vec<f64> = (0..n)
        .map(|j| 0.02 * (j as f64 * 2.399_963).sin())
        .collect();
    let mean = deviations.iter().sum::<f64>() / n as f64;
    let deviations: Vec<f64> = deviations.iter().map(|d| d - mean).collect();
    let disc =
        BladedDisc::tuned(sector, n, 0.05 * sector.blade.stiffness).with_deviations(&deviations);
    let mut drive = p.drive();
    if !spin_up {
        drive.disc = DiscMotion::constant(p.disc.speed);
    }
    DiscSimulation::new(disc, 1, drive, p.integration()).with_windows(variant != Variant::WholeRing)
}

/// Wall seconds for `steps` steps of `sim`; the transitions and trial sub-steps in them.
fn time(sim: &mut DiscSimulation, steps: u64) -> (f64, u64, u64) {
    let (e0, t0) = (sim.transition_counts().total(), sim.location_trials());
    let start = Instant::now();
    for _ in 0..steps {
        sim.advance();
    }
    let wall = start.elapsed().as_secs_f64();
    (
        wall,
        sim.transition_counts().total() - e0,
        sim.location_trials() - t0,
    )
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
    let (settle, measured) = ((0.3 / h) as u64, (0.2 / h) as u64);
    println!("cost per step at 600 rad/s (0.3 s settled, 0.2 s measured; fastest of 3)");
    println!(
        "| N | windows: us/step | ns/step/blade | whole ring: us/step | stuck, no transitions: us/step | transitions per step | trial sub-steps per transition |"
    );
    println!("|---|---|---|---|---|---|---|");
    for &n in &sizes {
        let variants = [Variant::Windows, Variant::WholeRing, Variant::Stuck];
        let mut sims: Vec<DiscSimulation> = variants.iter().map(|v| disc(n, *v, false)).collect();
        for s in &mut sims {
            time(s, settle);
        }
        let mut best = [f64::INFINITY; 3];
        let (mut events, mut trials) = (0, 0);
        for _ in 0..3 {
            for (i, s) in sims.iter_mut().enumerate() {
                let (w, e, t) = time(s, measured);
                best[i] = best[i].min(w);
                if i == 0 {
                    (events, trials) = (e, t);
                }
            }
        }
        let us = |s: f64| s / measured as f64 * 1e6;
        println!(
            "| {n} | {:.2} | {:.0} | {:.2} | {:.2} | {:.2} | {:.1} |",
            us(best[0]),
            us(best[0]) * 1e3 / n as f64,
            us(best[1]),
            us(best[2]),
            events as f64 / measured as f64,
            trials as f64 / events.max(1) as f64
        );
    }
    if sizes.contains(&24) {
        let steps = (10.0 / h).round() as u64;
        let mut best = f64::INFINITY;
        let mut events = 0;
        for _ in 0..3 {
            let (w, e, _) = time(&mut disc(24, Variant::Windows, true), steps);
            best = best.min(w);
            events = e;
        }
        println!(
            "\nN = 24, the paper's spin-up (3 s) and 7 s at speed: {best:.2} s of wall time, \
             {:.1} times real time, {events} transitions (fastest of 3)",
            10.0 / best
        );
    }
}
