//! The bladed disc in the time domain against what it must reduce to (the reductions
//! 2 to 4; reduction 1, the tuned disc forced in phase against the single blade, is a unit
//! test of `integrator::disc`): the linear disc's complex solve with the contacts free
//! (μ = 0) and stuck (μ → ∞), tuned and mistuned, and the travelling wave of a tuned disc
//! with friction (every blade the same motion, shifted by its phase), forward and backward.

use blade_dynamics::config::{ParameterSet, Parameters, Value};
use blade_dynamics::integrator::{DiscSimulation, IntegrationSettings};
use blade_dynamics::model::bladed_disc::{BladedDisc, Contacts};
use blade_dynamics::model::{DiscMotion, Drive, Excitation, PhaseForm};
use std::f64::consts::PI;

/// A step that divides the excitation period: 500 steps of 20 µs, Ω = 2π / 10 ms.
const H: f64 = 2e-5;
const STEPS_PER_PERIOD: usize = 500;

fn omega() -> f64 {
    2.0 * PI / (STEPS_PER_PERIOD as f64 * H)
}

/// The paper's sector with damping c1 = c2 = 20 N s/m (transients gone in a second) and
/// friction coefficient `mu`, `blades` of them coupled by kc = 0.1 k1, mistuned by `deviation`.
fn disc(blades: usize, mu: f64, deviation: impl Fn(usize) -> f64) -> BladedDisc {
    let mut sector = Parameters::default().model();
    sector.blade.damping = 20.0;
    sector.damper.damping = 20.0;
    sector.contact.friction_coefficient = mu;
    let kc = 0.1 * sector.blade.stiffness;
    let deviations: Vec<f64> = (0..blades).map(deviation).collect();
    BladedDisc::tuned(sector, blades, kc).with_deviations(&deviations)
}

/// At constant speed Ω (engine order 1), F0 = `force`, from rest; the state over the last
/// `periods` periods after `settle` seconds: per step, every blade's and damper's
/// displacement; and the transitions located in those periods.
fn run(
    disc: BladedDisc,
    force: f64,
    nodal_diameter: usize,
    settle: f64,
    periods: usize,
) -> (Vec<Vec<[f64; 2]>>, u64) {
    let drive = Drive {
        disc: DiscMotion::constant(omega()),
        excitation: Excitation {
            amplitude: force,
            engine_order: 1.0,
            phase_form: PhaseForm::Paper,
        },
    };
    let settings = IntegrationSettings {
        step: H,
        ..IntegrationSettings::default()
    };
    let mut sim = DiscSimulation::new(disc, nodal_diameter, drive, settings).with_baseline(false);
    let settle_steps = (settle / H).round() as usize;
    for _ in 0..settle_steps {
        sim.advance();
    }
    let before = sim.transition_counts().total();
    let samples = (0..periods * STEPS_PER_PERIOD)
        .map(|_| sim.step().sectors.iter().map(|s| [s.y1, s.y2]).collect())
        .collect();
    (samples, sim.transition_counts().total() - before)
}

/// The largest difference, over the recorded steps, between the run and the complex solve
/// per blade and damper (`Im(Y e^{iΩt})`), relative to the largest amplitude.
fn against_complex_solve(disc: &BladedDisc, contacts: Contacts, nodal_diameter: usize) -> f64 {
    let response = disc
        .linear_response(contacts, omega(), nodal_diameter, 50.0)
        .expect("damped: not singular");
    let (blades, dampers) = (&response.blades, &response.dampers);
    let settle = 1.5;
    let (samples, _) = run(disc.clone(), 50.0, nodal_diameter, settle, 1);
    let scale = blades
        .iter()
        .chain(dampers)
        .map(|y| y.norm())
        .fold(0.0, f64::max);
    let mut worst: f64 = 0.0;
    for (k, s) in samples.iter().enumerate() {
        let t = settle + (k + 1) as f64 * H;
        let rotor = nalgebra::Complex::from_polar(1.0, omega() * t);
        for (j, [y1, y2]) in s.iter().enumerate() {
            worst = worst
                .max((y1 - (blades[j] * rotor).im).abs())
                .max((y2 - (dampers[j] * rotor).im).abs());
        }
    }
    worst / scale
}

fn mistuning(j: usize) -> f64 {
    0.03 * ((j as f64) * 2.399_963).sin()
}

/// μ = 0: the blades are the linear cyclic chain (the dampers carry nothing), tuned and
/// mistuned, forward wave and in phase.
#[test]
fn free_contacts_are_the_linear_chain() {
    for (deviation, n) in [(0.0, 3), (0.0, 0), (1.0, 3)] {
        let disc = disc(12, 0.0, |j| deviation * mistuning(j));
        let e = against_complex_solve(&disc, Contacts::Free, n);
        assert!(e < 1e-6, "mistuned {deviation}, n = {n}: {e:e}");
    }
}

/// μ → ∞: the contacts never slip, and the disc is the linear one with springs kd/2.
#[test]
fn stuck_contacts_are_the_linear_disc_with_contact_springs() {
    for (deviation, n) in [(0.0, 2), (1.0, 2), (1.0, 5)] {
        let disc = disc(10, 1e4, |j| deviation * mistuning(j));
        let e = against_complex_solve(&disc, Contacts::Stuck, n);
        assert!(e < 1e-6, "mistuned {deviation}, n = {n}: {e:e}");
    }
}

/// Tuned, with friction (the contacts stick and slip), forced in nodal diameter n: in the
/// steady state blade j moves as blade 0 does a phase 2π n j / N earlier, so every harmonic
/// of every blade has the same amplitude and that phase; n = 3 travels forward, n = N − 3
/// (what engine order 17 makes on 20 blades) is diameter 3 travelling backward.
#[test]
fn a_tuned_disc_carries_the_travelling_wave_of_its_forcing() {
    let blades = 20;
    for n in [3, blades - 3] {
        let (s, transitions) = run(disc(blades, 0.2, |_| 0.0), 400.0, n, 1.5, 2);
        let amplitude = s.iter().map(|b| b[0][0].abs()).fold(0.0, f64::max);
        // Each contact sticks and slips twice a period in the steady state.
        assert!(
            transitions >= 2 * 2 * blades as u64 * 2,
            "n = {n}: {transitions} transitions in two periods"
        );
        // Blade j at step k is blade 0 at step k + (n j / N) of a period, mod one period.
        let mut worst: f64 = 0.0;
        for j in 0..blades {
            let shift = n * j * STEPS_PER_PERIOD / blades % STEPS_PER_PERIOD;
            assert_eq!(
                n * j * STEPS_PER_PERIOD % blades,
                0,
                "the shift is whole steps"
            );
            for k in 0..STEPS_PER_PERIOD {
                let other = s[k + shift][0];
                worst = worst
                    .max((s[k][j][0] - other[0]).abs())
                    .max((s[k][j][1] - other[1]).abs());
            }
        }
        assert!(
            worst < 1e-9 * amplitude,
            "n = {n}: {worst:e} m of {amplitude:e} m"
        );
    }
}

/// The forcing's default diameter is the engine order's, EO mod N: on 24 blades engine order
/// 21 forces diameter 21, the backward wave of diameter 3; a non-integer engine order has
/// none, and the disc refuses it until n is given.
#[test]
fn the_engine_order_sets_the_default_nodal_diameter() {
    let with = |pairs: &[(&str, Value)]| {
        Parameters::default().with_values(pairs.iter().map(|(n, v)| (*n, v)))
    };
    let p = with(&[
        ("disc.blades", Value::Integer(24)),
        ("excitation.engine_order", Value::Double(21.0)),
    ])
    .unwrap();
    assert_eq!(p.nodal_diameter(), Some(21));
    // Diameter 21 of 24 is diameter 3 travelling backward: blade j's phase is minus its own.
    use blade_dynamics::model::bladed_disc::forcing_phase;
    for j in 0..24 {
        let (back, forth) = (forcing_phase(24, 21, j), forcing_phase(24, 3, j));
        let sum = (back + forth) % (2.0 * PI);
        assert!(
            sum.min(2.0 * PI - sum) < 1e-12,
            "blade {j}: {back} + {forth}"
        );
    }
    let e = with(&[
        ("disc.blades", Value::Integer(24)),
        ("excitation.engine_order", Value::Double(2.5)),
    ])
    .unwrap_err()
    .to_string();
    assert!(
        e.contains("excitation.nodal_diameter") && e.contains("not an integer"),
        "{e}"
    );
    let given = with(&[
        ("disc.blades", Value::Integer(24)),
        ("excitation.engine_order", Value::Double(2.5)),
        ("excitation.nodal_diameter", Value::Integer(2)),
    ])
    .unwrap();
    assert_eq!(given.nodal_diameter(), Some(2));
    let e = with(&[
        ("disc.blades", Value::Integer(24)),
        ("excitation.nodal_diameter", Value::Integer(24)),
    ])
    .unwrap_err()
    .to_string();
    assert!(e.contains("from 0 to disc.blades - 1 = 23"), "{e}");
}

/// Random mistuning: the disc's deviations are the fleet's blades' own draws shifted to zero
/// mean, fixed by the seed; zero scatter is the tuned disc.
#[test]
fn the_disc_is_mistuned_from_the_seed_with_zero_mean() {
    let disc = |scatter: f64, seed: i64| {
        let p = Parameters::default()
            .with_values([
                ("disc.blades", &Value::Integer(36)),
                ("mistuning.scatter", &Value::Double(scatter)),
                ("mistuning.seed", &Value::Integer(seed)),
            ])
            .unwrap();
        (p.stiffness_deviations(), p.bladed_disc(), p)
    };
    let (tuned, d, _) = disc(0.0, 1);
    assert!(tuned.iter().all(|x| *x == 0.0));
    assert!(d.blade_stiffness.iter().all(|k| *k == 4.0e5));
    let (a, da, p) = disc(0.03, 1);
    assert_eq!(a, disc(0.03, 1).0, "the same seed, the same disc");
    assert_ne!(a, disc(0.03, 2).0);
    assert!(a.iter().sum::<f64>().abs() < 1e-15, "zero mean");
    let sd = (a.iter().map(|x| x * x).sum::<f64>() / 35.0).sqrt();
    assert!((0.015..0.045).contains(&sd), "about the scatter: {sd}");
    // Blade j's deviation is fleet blade j's, shifted by the mean.
    let fleet = |j: usize| {
        p.clone()
            .with_values([("mistuning.blade", &Value::Integer(j as i64))])
            .unwrap()
            .mistuning_factors()
            .blade_stiffness
            .sqrt()
            - 1.0
    };
    let shift = a[0] - fleet(0);
    for (j, (d, k)) in a.iter().zip(&da.blade_stiffness).enumerate() {
        assert!((d - (fleet(j) + shift)).abs() < 1e-15, "blade {j}");
        assert!((k - 4.0e5 * (1.0 + d).powi(2)).abs() < 1e-9);
    }
}

/// Deviations given as a list (`disc.stiffness_deviations`, a ROS 2 `double_array`): as typed
/// on the command line or in a parameters file, one per blade, and refused with the reason when
/// there are too few, one is out of range, or the scatter is asked for as well.
#[test]
fn the_deviations_may_be_given_blade_by_blade() {
    let typed = Value::parse_scalar("[0.01, -0.02, 0, 0.01]");
    assert_eq!(typed, Value::DoubleArray(vec![0.01, -0.02, 0.0, 0.01]));
    let with = |pairs: &[(&str, Value)]| {
        Parameters::default().with_values(pairs.iter().map(|(n, v)| (*n, v)))
    };
    let p = with(&[
        ("disc.blades", Value::Integer(4)),
        ("disc.stiffness_deviations", typed.clone()),
    ])
    .unwrap();
    assert_eq!(p.stiffness_deviations(), [0.01, -0.02, 0.0, 0.01]);
    let k = p.bladed_disc().blade_stiffness;
    assert!((k[1] - 4.0e5 * 0.98 * 0.98).abs() < 1e-9, "{}", k[1]);
    // Back and forth through a parameters file.
    let yaml = p.to_yaml("/**");
    assert!(
        yaml.contains("stiffness_deviations: [0.01, -0.02, 0.0, 0.01]"),
        "{yaml}"
    );
    let again = Parameters::default()
        .with_yaml(&yaml, "file", "/blade_node")
        .unwrap();
    assert_eq!(again.disc.stiffness_deviations, p.disc.stiffness_deviations);
    for (pairs, says) in [
        (
            vec![
                ("disc.blades", Value::Integer(5)),
                ("disc.stiffness_deviations", typed.clone()),
            ],
            "disc.blades = 5 numbers (4 given)",
        ),
        (
            vec![
                ("disc.blades", Value::Integer(2)),
                (
                    "disc.stiffness_deviations",
                    Value::DoubleArray(vec![0.1, 0.7]),
                ),
            ],
            "0.7 is not",
        ),
        (
            vec![
                ("disc.blades", Value::Integer(4)),
                ("disc.stiffness_deviations", typed.clone()),
                ("mistuning.scatter", Value::Double(0.01)),
            ],
            "given or drawn, not both",
        ),
        (
            vec![("disc.stiffness_deviations", Value::Double(0.1))],
            "double_array",
        ),
        // One blade is a disc too (blade_sim disc run takes it): one deviation.
        (
            vec![(
                "disc.stiffness_deviations",
                Value::DoubleArray(vec![0.1, 0.2]),
            )],
            "disc.blades = 1 numbers (2 given)",
        ),
        (
            vec![
                ("disc.blades", Value::Integer(2)),
                (
                    "disc.stiffness_deviations",
                    Value::DoubleArray(vec![f64::INFINITY, 0.0]),
                ),
            ],
            "inf is not",
        ),
    ] {
        let e = with(&pairs).unwrap_err().to_string();
        assert!(
            e.contains("disc.stiffness_deviations") && e.contains(says),
            "{e}"
        );
    }
}
