//! What the disc's harmonic balance costs per continuation point (issue 23's targets: the tuned
//! disc by cyclic reduction within 2× of the single blade's point; the mistuned full annulus of
//! N = 24 at H = 8 in at most 0.5 s a point): the same continuation (F0 = 40 N, 600 rad/s,
//! Ω from 850 to 1400 rad/s, at least 100 points) of the paper's blade alone, of the tuned disc of
//! 24 blades (kc = 8e4 N/m, nodal diameter 1) by its cyclic sector, and of the same disc
//! mistuned (σ = 2 %) over the full annulus; each figure the fastest of three runs, the
//! variants taking turns. Then the linear solve alone: the periodic block-tridiagonal solve
//! against a dense LU of a matrix of the full annulus's shape (24 blocks of 2 (2H + 1) = 34).
//!
//! ```text
//! cargo bench --bench disc_balance
//! cargo bench --bench disc_balance -- 16    # another H
//! ```
//!
//! A benchmark: it prints a table; it checks only that both solves gave finite numbers.

use blade_dynamics::analysis::block_cyclic::BlockCyclic;
use blade_dynamics::analysis::disc_balance::{DiscBalance, Reduction};
use blade_dynamics::analysis::harmonic_balance::{HarmonicBalance, HbSettings, SweepKind};
use blade_dynamics::config::Parameters;
use nalgebra::{DMatrix, DVector};
use std::time::Instant;

const KIND: SweepKind = SweepKind::Frequency { disc_speed: 600.0 };
const RANGE: (f64, f64) = (850.0, 1400.0);
const POINTS: usize = 100;

/// Seconds and points of one continuation of `run`.
fn timed(run: &dyn Fn() -> usize) -> (f64, usize) {
    let t = Instant::now();
    let points = run();
    (t.elapsed().as_secs_f64(), points)
}

fn main() {
    let h: usize = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(8);
    let settings = HbSettings {
        harmonics: h,
        ..HbSettings::default()
    };
    let mut p = Parameters::default();
    p.disc.blades = 24;
    p.disc.coupling_stiffness = 8e4;
    p.excitation.amplitude = 40.0;
    let tuned = {
        let mut t = p.clone();
        t.mistuning.scatter = 0.0;
        t.bladed_disc()
    };
    p.mistuning.scatter = 0.02;
    let mistuned = p.bladed_disc();
    let single = HarmonicBalance::new(p.model(), 40.0, KIND, settings).expect("valid");
    let cyclic =
        DiscBalance::new(tuned, 1, 40.0, KIND, settings, Reduction::Cyclic).expect("valid");
    let annulus =
        DiscBalance::new(mistuned, 1, 40.0, KIND, settings, Reduction::FullAnnulus).expect("valid");
    let variants: [(&str, usize, &dyn Fn() -> usize); 3] = [
        ("single blade", single_unknowns(h), &|| {
            single
                .continuation(RANGE.0, RANGE.1, POINTS)
                .map_or(0, |c| c.len())
        }),
        ("tuned disc, cyclic sector", cyclic.unknowns(), &|| {
            cyclic
                .continuation(RANGE.0, RANGE.1, POINTS)
                .map_or(0, |c| c.len())
        }),
        ("mistuned disc, full annulus", annulus.unknowns(), &|| {
            annulus
                .continuation(RANGE.0, RANGE.1, POINTS)
                .map_or(0, |c| c.len())
        }),
    ];
    let mut best = [(f64::INFINITY, 0usize); 3];
    for _ in 0..3 {
        for (i, (_, _, run)) in variants.iter().enumerate() {
            let (s, n) = timed(*run);
            if s < best[i].0 {
                best[i] = (s, n);
            }
        }
    }
    println!(
        "continuation of Omega {}..{} rad/s, H = {h}, N = 24 (fastest of 3):",
        RANGE.0, RANGE.1
    );
    println!(
        "{:<30} {:>9} {:>7} {:>10} {:>14}",
        "", "unknowns", "points", "total (s)", "per point (ms)"
    );
    for ((name, unknowns, _), (s, n)) in variants.iter().zip(best) {
        println!(
            "{name:<30} {unknowns:>9} {n:>7} {s:>10.3} {:>14.3}",
            1e3 * s / n.max(1) as f64
        );
    }
    let per = |i: usize| best[i].0 / best[i].1.max(1) as f64;
    println!(
        "cyclic sector / single blade, per point: {:.2}",
        per(1) / per(0)
    );

    // The linear solve alone, on a matrix of the full annulus's shape.
    let (blocks, b) = (24, 2 * (2 * h + 1));
    let a = block_matrix(blocks, b);
    let r = DVector::from_fn(blocks * b, |i, _| (i as f64).sin());
    let mut times = [f64::INFINITY; 2];
    for _ in 0..5 {
        let t = Instant::now();
        let x = BlockCyclic::factor(&a, blocks).and_then(|f| f.solve(&r));
        times[0] = times[0].min(t.elapsed().as_secs_f64());
        let t = Instant::now();
        let y = a.clone().lu().solve(&r);
        times[1] = times[1].min(t.elapsed().as_secs_f64());
        if let (Some(x), Some(y)) = (x, y) {
            assert!((x - y).amax().is_finite());
        }
    }
    println!(
        "one factorisation and solve, {} unknowns: block cyclic {:.3} ms, dense LU {:.3} ms ({:.0}x)",
        blocks * b,
        1e3 * times[0],
        1e3 * times[1],
        times[1] / times[0]
    );
}

fn single_unknowns(h: usize) -> usize {
    2 * (2 * h + 1)
}

/// A periodic block-tridiagonal matrix, diagonally dominant, entries from a fixed sequence.
fn block_matrix(blocks: usize, b: usize) -> DMatrix<f64> {
    let n = blocks * b;
    let mut a = DMatrix::zeros(n, n);
    let mut seed = 0.5_f64;
    for j in 0..blocks {
        for k in [j, (j + 1) % blocks, (j + blocks - 1) % blocks] {
            for r in 0..b {
                for c in 0..b {
                    seed = (seed * 3.7 + 0.13).fract();
                    a[(j * b + r, k * b + c)] += seed - 0.5;
                }
            }
        }
        for r in 0..b {
            a[(j * b + r, j * b + r)] += 2.0 * b as f64;
        }
    }
    a
}
