//! What a linear mistuning study costs (issue 23's target: 1000 samples of N = 24 over a band of
//! 2000 points in at most 10 s): `analysis::mistuning::Study` of the paper's sector on a disc
//! of 24 blades, kc = 2e4 N/m, σ = 2 %, the dampers' contacts free (μ = 0), on one thread
//! (`Study::run`) and on every core (`Study::run_parallel`, rayon), side by side, each figure
//! the fastest of three runs with the variants taking turns; and the cost of one chain solve
//! (`FreeChain::solve`) against N.
//!
//! ```text
//! cargo bench --bench mistuning            # 1000 samples, N = 24, 2000 points
//! cargo bench --bench mistuning -- 200     # another number of samples
//! ```
//!
//! A benchmark: it prints a table and asserts nothing.

use blade_dynamics::analysis::mistuning::{Band, Study};
use blade_dynamics::config::Parameters;
use blade_dynamics::model::bladed_disc::{ChainDamping, FreeChain};
use nalgebra::Complex;
use std::time::Instant;

fn parameters(blades: i64) -> Parameters {
    let mut p = Parameters::default();
    p.disc.blades = blades;
    p.disc.coupling_stiffness = 2e4;
    p.mistuning.scatter = 0.02;
    p
}

fn main() {
    let samples: u64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(1000);
    let p = parameters(24);
    let tuned = {
        let mut t = p.clone();
        t.disc.stiffness_deviations = vec![0.0; 24];
        t.bladed_disc()
    };
    let band = Band::around(&tuned, 3.0 * 0.02 + 0.02, 2000);
    let study = Study::new(&p, ChainDamping::Viscous, band);
    let (mut serial, mut parallel) = (f64::INFINITY, f64::INFINITY);
    let mut q = 0.0;
    for _ in 0..3 {
        let t = Instant::now();
        // The free chain's samples cannot fail (a singular chain is a NaN, not an error).
        let a = study.run(0..samples).unwrap_or_default();
        serial = serial.min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let b = study.run_parallel(0..samples).unwrap_or_default();
        parallel = parallel.min(t.elapsed().as_secs_f64());
        assert_eq!(a, b, "the same samples");
        q = a.iter().map(|s| s.af).fold(0.0, f64::max);
    }
    println!(
        "{samples} samples, N = 24, {} points from {:.1} to {:.1} rad/s (largest AF {q:.4}):",
        band.points, band.from, band.to
    );
    println!(
        "  one thread {serial:.3} s ({:.3} ms a sample), every core ({} threads) {parallel:.3} s, {:.2} times faster",
        1e3 * serial / samples as f64,
        rayon::current_num_threads(),
        serial / parallel
    );
    println!("\n| N | one chain solve (ns) | ns per blade |\n|---|---|---|");
    for n in [4usize, 24, 72, 144] {
        let p = parameters(n as i64);
        let disc = p.bladed_disc();
        let mut chain = FreeChain::new(&disc, 1, 400.0, ChainDamping::Viscous);
        let mut y = vec![Complex::new(0.0, 0.0); n];
        let solves = 2_000_000 / n;
        let mut best = f64::INFINITY;
        for _ in 0..3 {
            let t = Instant::now();
            for i in 0..solves {
                chain.solve(850.0 + (i % 1000) as f64 * 0.1, &mut y);
            }
            std::hint::black_box(&y);
            best = best.min(t.elapsed().as_secs_f64() / solves as f64);
        }
        println!("| {n} | {:.0} | {:.1} |", best * 1e9, best * 1e9 / n as f64);
    }
}
