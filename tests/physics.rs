//! The simulation core against closed forms and invariants: linear frequency responses, the
//! Jenkins loop energy, Den Hartog's Coulomb oscillator, the energy balance of a spin-up, the
//! order of convergence, and a golden checksum for determinism.

use blade_dynamics::config::{ParameterSet, Parameters, Value};
use blade_dynamics::integrator::{Sample, Simulation};
use blade_dynamics::model::{Jenkins, JenkinsElement};
use nalgebra::{Complex, Matrix2, Vector2};
use std::f64::consts::PI;

/// Default parameters with `overrides` applied (panics on a bad test set-up only).
fn params(overrides: &[(&str, Value)]) -> Parameters {
    Parameters::default()
        .with_values(overrides.iter().map(|(n, v)| (*n, v)))
        .unwrap_or_else(|e| panic!("test parameters rejected: {e}"))
}

fn d(x: f64) -> Value {
    Value::Double(x)
}

fn simulation(p: &Parameters) -> Simulation {
    Simulation::new(p.model(), p.drive(), p.integration()).with_baseline(p.simulation.baseline)
}

/// Runs `steps` steps and returns every sample (the first is t = 0).
fn run(p: &Parameters, steps: u64) -> Vec<Sample> {
    let mut sim = simulation(p);
    let mut out = vec![sim.sample()];
    out.extend((0..steps).map(|_| sim.step()));
    out
}

/// Complex amplitude of the fundamental at `omega` of a signal sampled uniformly over a whole
/// number of periods (endpoint excluded): spectrally accurate for a periodic signal.
fn fourier_amplitude(t: &[f64], y: &[f64], omega: f64) -> Complex<f64> {
    let n = y.len() as f64;
    let (mut c, mut s) = (0.0, 0.0);
    for (ti, yi) in t.iter().zip(y) {
        c += yi * (omega * ti).cos();
        s += yi * (omega * ti).sin();
    }
    Complex::new(2.0 * c / n, 2.0 * s / n)
}

/// Steady-state amplitudes of y1 and y2 over the last `periods` periods of a run whose period
/// is exactly `steps_per_period` steps.
fn steady_amplitudes(
    samples: &[Sample],
    omega: f64,
    steps_per_period: usize,
    periods: usize,
) -> (f64, f64) {
    let tail = &samples[samples.len() - 1 - periods * steps_per_period..samples.len() - 1];
    let t: Vec<f64> = tail.iter().map(|s| s.time).collect();
    let y1: Vec<f64> = tail.iter().map(|s| s.y1).collect();
    let y2: Vec<f64> = tail.iter().map(|s| s.y2).collect();
    (
        fourier_amplitude(&t, &y1, omega).norm(),
        fourier_amplitude(&t, &y2, omega).norm(),
    )
}

/// 100 Hz excitation so that a period is exactly 1000 steps of 1e-5 s.
const OMEGA: f64 = 2.0 * PI * 100.0;

fn constant_speed_overrides(mu: f64) -> Vec<(&'static str, Value)> {
    vec![
        ("disc.profile", Value::String("constant".into())),
        ("disc.speed", d(OMEGA)),
        ("contact.friction_coefficient", d(mu)),
        // Heavier damping than the paper's so the transient dies within the test's 0.6 s.
        ("blade.damping", d(50.0)),
        ("damper.damping", d(5.0)),
        ("integration.step", d(1e-5)),
    ]
}

/// μ = 0: no friction, so the blade is the single-degree-of-freedom oscillator
/// `m1 ÿ + c1 ẏ + k1 y = F0 sin ωt`, |Y| = F0 / |k1 − m1 ω² + i c1 ω|.
#[test]
fn frictionless_blade_matches_linear_frequency_response() {
    let p = params(&constant_speed_overrides(0.0));
    let samples = run(&p, 60_000);
    let (y1, y2) = steady_amplitudes(&samples, OMEGA, 1000, 10);
    let b = &p.blade;
    let exact = p.excitation.amplitude
        / Complex::new(b.stiffness - b.mass * OMEGA * OMEGA, b.damping * OMEGA).norm();
    let err = (y1 - exact).abs() / exact;
    assert!(
        err < 1e-4,
        "|Y1| = {y1:e}, closed form {exact:e}, relative error {err:e}"
    );
    assert!(
        y2 < 1e-12,
        "the damper must stay at rest without friction, |Y2| = {y2:e}"
    );
    // And the undamped baseline is the same oscillator.
    let worst = samples
        .iter()
        .map(|s| (s.y1 - s.undamped_y1).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-9 * exact,
        "damped (mu = 0) and undamped blades differ by {worst:e} m"
    );
}

/// μ so large that the contact never slips: the linear 2-DOF system coupled by kd,
/// `(K − ω² M + i ω C) Y = [F0, 0]`.
#[test]
fn stuck_contact_matches_two_dof_frequency_response() {
    let p = params(&constant_speed_overrides(1e3));
    let samples = run(&p, 60_000);
    assert!(
        samples
            .iter()
            .all(|s| s.contact == blade_dynamics::model::ContactKind::Stick)
    );
    let (y1, y2) = steady_amplitudes(&samples, OMEGA, 1000, 10);
    let (b, m, kd) = (&p.blade, &p.damper, p.contact.stiffness);
    let w2 = OMEGA * OMEGA;
    let c = |re: f64, im: f64| Complex::new(re, im);
    let dynamic = Matrix2::new(
        c(b.stiffness + kd - b.mass * w2, b.damping * OMEGA),
        c(-kd, 0.0),
        c(-kd, 0.0),
        c(m.stiffness + kd - m.equivalent_mass * w2, m.damping * OMEGA),
    );
    let exact = dynamic
        .lu()
        .solve(&Vector2::new(c(p.excitation.amplitude, 0.0), c(0.0, 0.0)))
        .expect("regular dynamic stiffness");
    let (e1, e2) = (exact[0].norm(), exact[1].norm());
    assert!(
        (y1 - e1).abs() / e1 < 1e-4,
        "|Y1| = {y1:e}, closed form {e1:e}"
    );
    assert!(
        (y2 - e2).abs() / e2 < 1e-4,
        "|Y2| = {y2:e}, closed form {e2:e}"
    );
}

/// The Jenkins element under `x = X sin(2π s)` at constant N dissipates
/// `4 μN (X − μN/kd)` per cycle when X > μN/kd, and nothing when it never slips.
#[test]
fn jenkins_loop_energy_per_cycle() {
    let law = Jenkins {
        stiffness: 1e6,
        friction_coefficient: 0.2,
    };
    let n = 180.0;
    let slip = law.friction_coefficient * n / law.stiffness;
    for (amplitude, expected) in [
        (1e-3, 4.0 * 0.2 * n * (1e-3 - slip)),
        (1e-4, 4.0 * 0.2 * n * (1e-4 - slip)),
        (0.5 * slip, 0.0),
    ] {
        let mut element = JenkinsElement::new(law);
        let samples = 200_000;
        let x = |i: usize| amplitude * (2.0 * PI * i as f64 / samples as f64).sin();
        // First cycle from the virgin state, then measure the second.
        for i in 0..samples {
            element.update(x(i), n);
        }
        let (mut energy, mut x_prev, mut f_prev) = (0.0, x(samples), element.update(x(samples), n));
        for i in samples + 1..=2 * samples {
            let (xi, fi) = (x(i), element.update(x(i), n));
            energy += 0.5 * (fi + f_prev) * (xi - x_prev);
            (x_prev, f_prev) = (xi, fi);
        }
        let tolerance = 1e-4 * (4.0 * 0.2 * n * amplitude);
        assert!(
            (energy - expected).abs() < tolerance,
            "X = {amplitude:e}: dissipated {energy:e} J per cycle, expected {expected:e} J"
        );
    }
}

/// Den Hartog (1931): `m ẍ + k x = F0 sin ωt − F sgn ẋ` in continuous slip has the steady
/// amplitude `X = (F0/k) sqrt(1/(1−β²)² − (F/F0)² U²)`, `U = sin(π/β) / (β (1 + cos(π/β)))`,
/// `β = ω/ωn`. Realised here with an immobile damper (huge m2), no viscous damping on the blade,
/// a constant normal load (Coriolis off, constant speed) and a stiff contact.
///
/// A finite kd leaves a short stick at each reversal, which lowers the amplitude by an amount
/// that falls as kd^(-1/2) (the stuck time is ~ sqrt(μN / (kd ÿ))). The test checks that rate
/// (kd = 1e8 and 1e9 N/m) and that the Richardson extrapolation to kd → ∞ meets Den Hartog's
/// amplitude to 1e-4.
#[test]
fn coulomb_oscillator_matches_den_hartog() {
    let friction = 40.0; // F = μN [N], F/F0 = 0.1
    let (mu, l2, w) = (0.2, 0.01, 600.0);
    let m3 = friction / (mu * l2 * w * w);
    let amplitude = |kd: f64, h: f64| {
        let p = params(&[
            ("disc.profile", Value::String("constant".into())),
            ("disc.speed", d(w)),
            ("blade.damping", d(0.0)),
            ("damper.equivalent_mass", d(1e4)),
            ("damper.mass", d(m3)),
            ("damper.stiffness", d(1e6)),
            ("contact.stiffness", d(kd)),
            ("contact.friction_coefficient", d(mu)),
            ("contact.coriolis", Value::Bool(false)),
            ("integration.step", d(h)),
        ]);
        // Friction alone removes the start-up transient within a second; measure 0.2 s.
        let mut sim = simulation(&p);
        let mut peak: f64 = 0.0;
        for _ in 0..(2.0 / h) as u64 {
            let s = sim.step();
            if s.time > 1.8 {
                peak = peak.max(s.y1.abs());
            }
        }
        (p, peak)
    };
    let (p, x8) = amplitude(1e8, 5e-6);
    let (_, x9) = amplitude(1e9, 1e-6);
    let (k, m, f0) = (p.blade.stiffness, p.blade.mass, p.excitation.amplitude);
    let beta = w / (k / m).sqrt();
    let u = (PI / beta).sin() / (beta * (1.0 + (PI / beta).cos()));
    let exact = f0 / k * (1.0 / (1.0 - beta * beta).powi(2) - (friction / f0 * u).powi(2)).sqrt();
    let rate = (exact - x8) / (exact - x9);
    assert!(
        (rate - 10f64.sqrt()).abs() < 0.3,
        "error ratio kd 1e8 : 1e9 = {rate:.3}, expected sqrt(10) ({x8:e}, {x9:e}, exact {exact:e})"
    );
    let extrapolated = x9 + (x9 - x8) / (10f64.sqrt() - 1.0);
    let err = (extrapolated - exact).abs() / exact;
    assert!(
        err < 1e-4,
        "extrapolated {extrapolated:e} m, Den Hartog {exact:e} m, error {err:e}"
    );
}

/// Over the paper's whole default run (spin-up and steady state, 10 s), the work of the
/// excitation and of the tangential inertial forces equals the change of kinetic and elastic
/// energy plus everything dissipated by c1, c2 and the contact.
#[test]
fn energy_balance_over_spin_up() {
    for coriolis in [true, false] {
        let p = params(&[
            ("contact.coriolis", Value::Bool(coriolis)),
            ("integration.energy_account", Value::Bool(true)),
        ]);
        let mut sim = simulation(&p);
        for _ in 0..p.steps() {
            sim.step();
        }
        let e = sim.energy().expect("energy account kept");
        let residual = (e.input - sim.stored_energy() - e.dissipated()) / e.input;
        assert!(
            residual.abs() < 1e-6,
            "coriolis {coriolis}: residual {residual:e}, {e:?}"
        );
        assert!(
            e.friction > 0.1 * e.input,
            "the damper must dissipate: {e:?}"
        );
        assert!(sim.transition_counts().stick_to_slip > 100);
        assert_eq!(sim.transition_counts().event_limit_reached, 0);
    }
}

/// The balance also holds where the contact separates: a damper tuned near the excitation
/// (k2 = 3e4 N/m) and a large excitation move the damper fast enough for the Coriolis term to
/// exceed the centrifugal load (2 ω ẏ2 > l2 ω²), so N falls below zero every cycle.
#[test]
fn energy_balance_with_separations() {
    let p = params(&[
        ("disc.profile", Value::String("constant".into())),
        ("damper.stiffness", d(3e4)),
        ("contact.friction_coefficient", d(0.5)),
        ("excitation.amplitude", d(2000.0)),
        ("simulation.duration", d(1.0)),
        ("integration.energy_account", Value::Bool(true)),
    ]);
    let mut sim = simulation(&p);
    let mut min_load = f64::INFINITY;
    for _ in 0..p.steps() {
        min_load = min_load.min(sim.step().normal_load);
    }
    let counts = sim.transition_counts();
    assert!(counts.separation > 50, "expected separations: {counts:?}");
    assert!(counts.recontact + 1 >= counts.separation);
    assert!(min_load < 0.0);
    let e = sim.energy().expect("energy account kept");
    let residual = (e.input - sim.stored_energy() - e.dissipated()) / e.input;
    assert!(residual.abs() < 1e-6, "residual {residual:e}, {e:?}");
    // A falling N makes a stuck contact slip before it separates, and in slip |f1| = μN → 0:
    // the spring is (almost) unloaded when the contact opens.
    assert!(
        e.separation >= 0.0 && e.separation < 1e-12 * e.input,
        "{e:?}"
    );
}

/// y1 at a fixed time for steps h, h/2, h/4: the observed order log2(e(h)/e(h/2)) against the
/// scheme's 4, for a smooth case (contact stuck at constant speed: no transition at all) and
/// for the paper's spin-up with friction transitions located by bisection (which must not
/// spoil the order).
#[test]
fn observed_order_of_convergence() {
    let at = |mu: f64, profile: &str, h: f64, duration: f64| {
        let p = params(&[
            ("contact.friction_coefficient", d(mu)),
            ("disc.profile", Value::String(profile.into())),
            ("integration.step", d(h)),
            ("simulation.duration", d(duration)),
        ]);
        let mut sim = simulation(&p);
        let mut s = sim.sample();
        for _ in 0..p.steps() {
            s = sim.step();
        }
        assert!((s.time - duration).abs() < 1e-12);
        (s.y1, sim.transition_counts().total())
    };
    for (mu, profile, h, duration) in [(1e3, "constant", 4e-5, 0.4), (0.2, "spin_up", 4e-5, 1.0)] {
        let (a, ta) = at(mu, profile, h, duration);
        let (b, _) = at(mu, profile, h / 2.0, duration);
        let (c, tc) = at(mu, profile, h / 4.0, duration);
        let order = ((a - b) / (b - c)).abs().log2();
        assert!(
            (3.7..=4.3).contains(&order),
            "mu = {mu}: observed order {order:.3} (y1 = {a:e}, {b:e}, {c:e}; transitions {ta}, {tc})"
        );
        if mu < 1.0 {
            assert!(tc > 50, "the friction case must contain transitions: {tc}");
        } else {
            assert_eq!(tc, 0);
        }
        eprintln!("mu = {mu}: observed order {order:.3}, transitions {tc}");
    }
}

/// FNV-1a over the bits of every sample of a short default run. A change here means the
/// numbers changed: if that was intended, say why in the commit and update the constant.
#[test]
fn golden_checksum_of_short_default_run() {
    let p = params(&[("simulation.duration", d(0.5))]);
    let mut hash: u64 = 0xcbf2_9ce4_8422_2325;
    for s in run(&p, p.steps()) {
        for x in [
            s.time,
            s.y1,
            s.v1,
            s.y2,
            s.v2,
            s.normal_load,
            s.friction_force,
            s.undamped_y1,
        ] {
            for byte in x.to_bits().to_le_bytes() {
                hash = (hash ^ byte as u64).wrapping_mul(0x0000_0100_0000_01b3);
            }
        }
        hash = (hash ^ s.contact as u64).wrapping_mul(0x0000_0100_0000_01b3);
    }
    assert_eq!(hash, GOLDEN, "checksum {hash:#018x}");
}

const GOLDEN: u64 = 0xf779_ac03_cb73_ea2a;

/// The precomputed step map (the default) and the stage-by-stage step (taken when the energy
/// account is kept) are the same RK4 and must give the same run up to rounding.
#[test]
fn step_map_and_stage_by_stage_runs_agree() {
    let fast = params(&[("simulation.duration", d(4.0))]);
    let staged = params(&[
        ("simulation.duration", d(4.0)),
        ("integration.energy_account", Value::Bool(true)),
    ]);
    let (a, b) = (run(&fast, fast.steps()), run(&staged, staged.steps()));
    let peak = a.iter().map(|s| s.y1.abs()).fold(0.0, f64::max);
    let worst = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x.y1 - y.y1).abs())
        .fold(0.0, f64::max);
    assert!(
        worst < 1e-9 * peak,
        "runs differ by {worst:e} m (peak {peak:e} m)"
    );
    let worst_undamped = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x.undamped_y1 - y.undamped_y1).abs())
        .fold(0.0, f64::max);
    assert!(
        worst_undamped < 1e-9 * peak,
        "baselines differ by {worst_undamped:e} m"
    );
}
