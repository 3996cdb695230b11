//! Speed of the forced-response computations (figures in the README, "Forced response"):
//!
//! - `hb_continuation/h15` and `/h32`: one pseudo-arclength continuation of the paper's blade at
//!   F0 = 40 N over 626–1658 rad/s (the `frf` default range) resolved by at least 200 points,
//!   with H = 15 and with the default H = 32; the points it takes are printed.
//! - `design/damper_mass_41`: the 41-point design curve of the README (damper.mass 0.005 to
//!   0.2 kg with the equivalent mass linked, 40 least curve points each, both cores), without
//!   and with its three time-domain spot checks.
//! - `steady_point/*`: one time-domain steady point from the stuck linear response, off
//!   resonance (700 rad/s) and at the friction-damped peak (940 rad/s), with the paper's blade
//!   damping c1 = 1 N s/m and a four times lighter one.
//!
//! ```text
//! cargo bench --features bench --bench forced_response
//! ```

use blade_dynamics::analysis::expression::Link;
use blade_dynamics::analysis::forced::{
    DesignRequest, KindOf, SteadySettings, design, steady_point, stuck_start,
};
use blade_dynamics::analysis::harmonic_balance::{HarmonicBalance, HbSettings, SweepKind};
use blade_dynamics::analysis::sweep::Sweep;
use blade_dynamics::config::Parameters;
use criterion::{Criterion, criterion_group, criterion_main};
use std::hint::black_box;

const KIND: SweepKind = SweepKind::Frequency { disc_speed: 600.0 };

fn continuation(c: &mut Criterion) {
    let m = Parameters::default().model();
    let mut g = c.benchmark_group("hb_continuation");
    g.sample_size(10);
    for h in [15, 32] {
        let hb = HarmonicBalance::new(
            m,
            40.0,
            KIND,
            HbSettings {
                harmonics: h,
                ..HbSettings::default()
            },
        )
        .unwrap();
        let points = hb.continuation(626.1, 1657.9, 200).unwrap().len();
        eprintln!("H = {h}: {points} points per continuation");
        g.bench_function(format!("h{h}"), |b| {
            b.iter(|| black_box(hb.continuation(626.1, 1657.9, 200).unwrap().len()))
        });
    }
    g.finish();
}

fn design_curve(c: &mut Criterion) {
    let mut base = Parameters::default();
    base.excitation.amplitude = 40.0;
    let sweep = Sweep::range("damper.mass", 0.005, 0.2, 41)
        .unwrap()
        .with_link(Link::parse("damper.equivalent_mass=damper.mass+0.009").unwrap());
    let mut g = c.benchmark_group("design");
    g.sample_size(10);
    for checks in [false, true] {
        let request = DesignRequest {
            kind: KindOf::Frequency,
            range: None,
            curve_points: 40,
            hb: HbSettings::default(),
            steady: SteadySettings::default(),
            checks,
        };
        let name = if checks {
            "damper_mass_41_with_checks"
        } else {
            "damper_mass_41"
        };
        g.bench_function(name, |b| {
            b.iter(|| black_box(design(&base, &sweep, &request, &|| {}).unwrap().optimum))
        });
    }
    g.finish();
}

fn steady(c: &mut Criterion) {
    let mut g = c.benchmark_group("steady_point");
    g.sample_size(10);
    for damping in [1.0, 0.25] {
        let mut m = Parameters::default().model();
        m.blade.damping = damping;
        for w in [700.0, 940.0] {
            let s = SteadySettings::default();
            let start = stuck_start(&m, w, 40.0);
            let p = steady_point(&m, 40.0, &KIND, w, &start, &s).unwrap();
            eprintln!(
                "c1 = {damping}, Ω = {w}: {} periods ({:.2} s simulated), steady {}",
                p.periods,
                p.periods as f64 * std::f64::consts::TAU / w,
                p.steady
            );
            g.bench_function(format!("c1_{damping}_omega_{w}"), |b| {
                b.iter(|| {
                    black_box(
                        steady_point(&m, 40.0, &KIND, w, &start, &s)
                            .unwrap()
                            .periods,
                    )
                })
            });
        }
    }
    g.finish();
}

criterion_group!(benches, continuation, design_curve, steady);
criterion_main!(benches);
