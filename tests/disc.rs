//! The bladed disc in the time domain against what it must reduce to (the reductions
//! 2 to 4; reduction 1, the tuned disc forced in phase against the single blade, is a unit
//! test of `integrator::disc`): the linear disc's complex solve with the contacts free
//! (μ = 0) and stuck (μ → ∞), tuned and mistuned, and the travelling wave of a tuned disc
//! with friction (every blade the same motion, shifted by its phase), forward and backward.
//! And the disc's harmonic balance (`analysis::disc_balance`, issue 23's exact results 1, 2
//! and 4): the cyclic sector against the full annulus, the linear limits against the complex
//! solve, and the balance against this time integration on the same orbit.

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

mod balance {
    use blade_dynamics::analysis::disc_balance::{DiscBalance, Reduction, time_domain_orbit};
    use blade_dynamics::analysis::harmonic_balance::{HarmonicBalance, HbSettings, SweepKind};
    use blade_dynamics::config::Parameters;
    use blade_dynamics::model::bladed_disc::BladedDisc;
    use blade_dynamics::model::bladed_disc::Contacts;

    fn disc(blades: usize, deviations: Option<&[f64]>) -> BladedDisc {
        let sector = Parameters::default().model();
        let kc = 0.2 * sector.blade.stiffness;
        let d = BladedDisc::tuned(sector, blades, kc);
        match deviations {
            Some(dv) => d.with_deviations(dv),
            None => d,
        }
    }

    fn settings(h: usize) -> HbSettings {
        HbSettings {
            harmonics: h,
            ..HbSettings::default()
        }
    }

    fn mistuning(blades: usize) -> Vec<f64> {
        (0..blades).map(super::mistuning).collect()
    }

    const KIND: SweepKind = SweepKind::Frequency { disc_speed: 600.0 };

    /// The slip share of the contact that slips least over the period, over the disc.
    fn least_slip(s: &blade_dynamics::analysis::disc_balance::DiscHbSolution) -> f64 {
        s.contacts
            .iter()
            .flatten()
            .map(|c| c.shares[1])
            .fold(1.0, f64::min)
    }

    /// The exact result 1: the tuned disc's balance on one sector, with the phase
    /// shift h θ per harmonic, is the full annulus's. The full annulus, solved from the cyclic
    /// solution spread over the sectors and perturbed by 1 %, returns to it within 1e-8 of the
    /// largest coefficient (seen: 1e-15), and the spread solution leaves a residual of the
    /// unreduced equations below 1e-10 of F0; N even and odd, forward, backward and standing
    /// waves, at frequencies where every contact slips for part of the period. At n = 0 the
    /// sector is the paper's single blade (its two half contacts see the same motion).
    #[test]
    fn the_cyclic_sector_is_the_full_annulus() {
        for (blades, n, w) in [
            (6, 1, 1000.0),
            (6, 2, 1200.0),
            (6, 3, 1150.0),
            (5, 2, 1150.0),
            (5, 4, 1000.0),
        ] {
            let d = disc(blades, None);
            let make = |r| DiscBalance::new(d.clone(), n, 40.0, KIND, settings(8), r).unwrap();
            let (cyclic, full) = (make(Reduction::Cyclic), make(Reduction::FullAnnulus));
            let s = cyclic.solve(w, None).unwrap();
            assert!(
                least_slip(&s) > 0.05,
                "N = {blades}, n = {n}: every contact slips ({})",
                least_slip(&s)
            );
            let residual = full.annulus_residual_of(&s.coefficients, w).amax() / 40.0;
            let f = full.solve(w, Some(&(&s.coefficients * 1.01))).unwrap();
            let diff = (&f.coefficients - &s.coefficients).amax() / s.coefficients.amax();
            eprintln!(
                "N = {blades}, n = {n}, Ω = {w}: residual {residual:.1e}, full annulus {diff:.1e} from the sector"
            );
            assert!(residual < 1e-10, "N = {blades}, n = {n}: {residual:.1e}");
            assert!(diff < 1e-8, "N = {blades}, n = {n}: {diff:.1e}");
        }
        // The same AFT samples for both (the disc's own choice is a multiple of N).
        let same = HbSettings {
            samples: 384,
            ..settings(8)
        };
        let d = disc(6, None);
        let single = HarmonicBalance::new(d.sector, 40.0, KIND, same).unwrap();
        let sector = DiscBalance::new(d, 0, 40.0, KIND, same, Reduction::Cyclic).unwrap();
        for w in [920.0, 1100.0] {
            let (a, b) = (
                single.solve(w, None).unwrap(),
                sector.solve(w, None).unwrap(),
            );
            let m = a.coefficients.len();
            let diff = (&a.coefficients - b.coefficients.rows(0, m)).amax() / a.coefficients.amax();
            eprintln!("n = 0, Ω = {w}: {diff:.1e} from the single blade");
            assert!(diff < 1e-10, "Ω = {w}: {diff:.1e}");
        }
    }

    /// The exact result 2: with the contacts free (μ = 0) and stuck (μ = 1e6, F0 = 1 N
    /// keeps every normal load positive), the balance is the linear disc's complex solve per
    /// frequency to 1e-12, tuned (cyclic, n = 1) and mistuned (full annulus), below, at and
    /// above the resonances; no harmonic above the first.
    #[test]
    fn free_and_stuck_balances_are_the_complex_solve() {
        let deviations = mistuning(5);
        for (mu, contacts) in [(0.0, Contacts::Free), (1e6, Contacts::Stuck)] {
            for (mistuned, reduction) in
                [(false, Reduction::Cyclic), (true, Reduction::FullAnnulus)]
            {
                let mut d = disc(5, mistuned.then_some(&deviations[..]));
                d.sector.contact.friction_coefficient = mu;
                let hb = DiscBalance::new(d.clone(), 1, 1.0, KIND, settings(8), reduction).unwrap();
                for w in [600.0, 894.0, 1000.0, 1300.0, 1700.0] {
                    let s = hb.solve(w, None).unwrap();
                    let r = d.linear_response(contacts, w, 1, 1.0).unwrap();
                    let scale = r.blades.iter().map(|y| y.norm()).fold(0.0, f64::max);
                    let mut worst: f64 = 0.0;
                    for j in 0..5 {
                        worst = worst
                            .max((s.blade_fundamental(j) - r.blades[j]).norm() / scale)
                            .max((s.damper_fundamental(j) - r.dampers[j]).norm() / scale);
                    }
                    let m = s.coefficients.len() / 10;
                    let higher = (0..10)
                        .flat_map(|b| (3..m).map(move |k| b * m + k))
                        .map(|i| s.coefficients[i].abs())
                        .fold(0.0, f64::max)
                        / scale;
                    eprintln!(
                        "{contacts:?}, mistuned {mistuned}, Ω = {w}: {worst:.1e}, higher harmonics {higher:.1e}"
                    );
                    assert!(
                        worst < 1e-12,
                        "{contacts:?} {mistuned} Ω = {w}: {worst:.1e}"
                    );
                    assert!(
                        higher < 1e-12,
                        "{contacts:?} {mistuned} Ω = {w}: {higher:.1e}"
                    );
                }
            }
        }
    }

    /// The exact result 4: the balance (H = 32) against the time integration of the
    /// disc started on its orbit at phase zero and run until the distance left to the periodic
    /// orbit (estimated from the change per period and its contraction) is below 1e-9: every blade's fundamental within 1e-3 of the largest, tuned
    /// (cyclic, n = 1) and mistuned (full annulus), with every contact slipping for part of
    /// the period (seen 2026-12-25: 1e-5 to 1.7e-4).
    #[test]
    fn the_balance_is_the_time_integration_on_the_same_orbit() {
        let deviations = mistuning(4);
        for (mistuned, reduction) in [(false, Reduction::Cyclic), (true, Reduction::FullAnnulus)] {
            let d = disc(4, mistuned.then_some(&deviations[..]));
            let hb = DiscBalance::new(d, 1, 40.0, KIND, settings(32), reduction).unwrap();
            for w in [1000.0, 1100.0] {
                let s = hb.solve(w, None).unwrap();
                assert!(least_slip(&s) > 0.05, "every contact slips");
                let o = time_domain_orbit(&hb, &s, 2e-5, 1e-9, 4000).unwrap();
                assert!(o.remaining < 1e-9, "steady: {o:?}");
                let worst = (0..4)
                    .map(|j| (o.blades[j] - s.blade_fundamental(j)).norm())
                    .fold(0.0, f64::max)
                    / s.worst_blade().1;
                eprintln!(
                    "mistuned {mistuned}, Ω = {w}: {worst:.1e} after {} periods",
                    o.periods
                );
                assert!(worst < 1e-3, "mistuned {mistuned}, Ω = {w}: {worst:.1e}");
            }
        }
    }

    /// The disc's Floquet multipliers (`disc_balance::floquet`). Stuck throughout (μ = 1e6), the
    /// flow is linear and the period map's multipliers are `exp(λ T)` of the linear disc's
    /// `[[0, I], [−M⁻¹K, −M⁻¹C]]` (contact springs kd/2 each), to 1e-4 (mistuned, N = 4). On a
    /// slipping orbit of the tuned disc forced in phase, the in-phase motions are the single
    /// blade's, so the single blade's multipliers on its own orbit are among the disc's (N = 3,
    /// within 1e-5; seen 2026-12-25: 7e-7 at most).
    #[test]
    fn the_disc_multipliers_are_the_linear_flow_stuck_and_contain_the_single_blade() {
        use blade_dynamics::analysis::disc_balance::floquet;
        use nalgebra::DMatrix;
        let deviations = mistuning(4);
        let mut d = disc(4, Some(&deviations));
        d.sector.contact.friction_coefficient = 1e6;
        let hb =
            DiscBalance::new(d.clone(), 1, 2.0, KIND, settings(4), Reduction::FullAnnulus).unwrap();
        let omega = 700.0;
        let sol = hb.solve(omega, None).unwrap();
        assert_eq!(sol.shares(), [1.0, 0.0, 0.0], "stuck throughout");
        let f = floquet(&hb, &sol, 2e-5).unwrap().expect("multipliers");
        let n = 2 * d.blades();
        let k = d.stiffness_matrix(Contacts::Stuck);
        let (b, dm) = (d.sector.blade, d.sector.damper);
        let blades = d.blades();
        let mass = |i: usize| if i < blades { b.mass } else { dm.mass };
        let damping = |i: usize| if i < blades { b.damping } else { dm.damping };
        let a = DMatrix::from_fn(2 * n, 2 * n, |i, j| match (i < n, j < n) {
            (true, false) => f64::from(u8::from(j == i + n)),
            (false, true) => -k[(i - n, j)] / mass(i - n),
            (false, false) if i == j => -damping(i - n) / mass(i - n),
            _ => 0.0,
        });
        let period = std::f64::consts::TAU / omega;
        let mut expected: Vec<f64> = a
            .complex_eigenvalues()
            .iter()
            .map(|l| (l.re * period).exp())
            .collect();
        let mut found: Vec<f64> = f.multipliers.iter().map(|m| m.norm()).collect();
        expected.sort_by(f64::total_cmp);
        found.sort_by(f64::total_cmp);
        assert_eq!(found.len(), 2 * n);
        for (x, y) in found.iter().zip(&expected) {
            assert!(
                (x - y).abs() < 1e-4 * y.max(1e-3),
                "{found:?} vs {expected:?}"
            );
        }
        // Slipping, tuned, in phase: the single blade's multipliers are among the disc's.
        let d = disc(3, None);
        let same = HbSettings {
            samples: 384,
            ..settings(16)
        };
        let disc_hb =
            DiscBalance::new(d.clone(), 0, 40.0, KIND, same, Reduction::FullAnnulus).unwrap();
        let single = HarmonicBalance::new(d.sector, 40.0, KIND, same).unwrap();
        let w = 1000.0;
        let (s_disc, s_single) = (
            disc_hb.solve(w, None).unwrap(),
            single.solve(w, None).unwrap(),
        );
        assert!(least_slip(&s_disc) > 0.05, "slipping");
        let fd = floquet(&disc_hb, &s_disc, 2e-5)
            .unwrap()
            .expect("disc multipliers");
        let fs = blade_dynamics::analysis::forced::floquet(&single, &s_single, 2e-5)
            .unwrap()
            .expect("single-blade multipliers");
        eprintln!(
            "single blade {:?}\ndisc largest {:.6}",
            fs.multipliers, fd.largest
        );
        for m in &fs.multipliers {
            let nearest = fd
                .multipliers
                .iter()
                .map(|z| (z - m).norm())
                .fold(f64::INFINITY, f64::min);
            eprintln!("single-blade multiplier {m:.6}: the disc's nearest {nearest:.1e} away");
            assert!(
                nearest < 1e-5,
                "{m} not among the disc's {:?}",
                fd.multipliers
            );
        }
        assert!(fd.largest >= fs.largest - 1e-3);
    }

    /// Continued over a resonance, the mistuned disc's curve is resolved (at least the points
    /// asked for, each marked by the turning-point rule, the last at the end of the range), and
    /// refusals name what is wrong.
    #[test]
    fn the_mistuned_curve_is_continued_and_bad_problems_are_refused() {
        let deviations = mistuning(4);
        let d = disc(4, Some(&deviations));
        let hb = DiscBalance::new(
            d.clone(),
            1,
            40.0,
            KIND,
            settings(4),
            Reduction::FullAnnulus,
        )
        .unwrap();
        let curve = hb.continuation(900.0, 1300.0, 30).unwrap();
        assert!(curve.len() >= 30);
        assert!(
            curve
                .iter()
                .all(|p| p.residual < 1e-8 && p.stable.is_some())
        );
        let e = DiscBalance::new(d, 1, 40.0, KIND, settings(4), Reduction::Cyclic).unwrap_err();
        assert!(
            e.to_string()
                .contains("cyclic reduction is of a tuned disc"),
            "{e}"
        );
        let e = DiscBalance::new(disc(4, None), 1, -1.0, KIND, settings(4), Reduction::Cyclic)
            .unwrap_err();
        assert!(e.to_string().contains("excitation amplitude"), "{e}");
        // 144 blades at H = 8 over the full annulus: 4896 unknowns, refused; cyclic, allowed.
        let big = disc(144, None);
        let e = DiscBalance::new(
            big.clone(),
            1,
            40.0,
            KIND,
            settings(8),
            Reduction::FullAnnulus,
        )
        .unwrap_err();
        assert!(e.to_string().contains("at most 4096"), "{e}");
        assert!(DiscBalance::new(big, 1, 40.0, KIND, settings(8), Reduction::Cyclic).is_ok());
    }
}
