//! The model's linear limits at constant disc speed against the time integration: with the
//! damper free (μ = 0), stuck (μ so large that it never slips) and for the undamped blade, the
//! steady response of the event-located RK4 is the closed form of `analysis::linear`, in
//! amplitude and phase, below, near and above the resonances, to 1e-5 relative (seen: 1.6e-7 to
//! 1.5e-6 on 2026-12-21, from what is left of the transient after 12 s and the sampling).

use blade_dynamics::analysis::linear::{
    Complex64, LinearContact, harmonic_amplitude, linear_response, undamped_response,
};
use blade_dynamics::analysis::record::Columns;
use blade_dynamics::config::{Parameters, Value};
use blade_dynamics::model::ContactKind;
use blade_dynamics::simulate;

/// A run at constant speed `omega` (rad/s) with engine order `eo` and friction coefficient
/// `mu`, long enough for the transient (decay rate c1 / 2 m1 = 1/s) to fall below 1e-6.
fn run(omega: f64, eo: f64, mu: f64) -> (Parameters, blade_dynamics::Record) {
    let p = Parameters::default()
        .with_values([
            ("disc.profile", &Value::String("constant".into())),
            ("disc.speed", &Value::Double(omega)),
            ("excitation.engine_order", &Value::Double(eo)),
            ("contact.friction_coefficient", &Value::Double(mu)),
            ("simulation.duration", &Value::Double(16.0)),
        ])
        .unwrap();
    let r = simulate(&p, Columns::Full, &mut |_, _| {}).unwrap();
    (p, r.record)
}

/// Relative distance of two complex amplitudes.
fn rel(a: Complex64, b: Complex64) -> f64 {
    (a - b).norm() / b.norm()
}

#[test]
fn free_stuck_and_undamped_steady_responses_are_the_closed_forms() {
    // Below, near and above the blade's own resonance (894 rad/s) and the stuck system's.
    for eo in [0.8, 1.45, 2.5] {
        let omega = 600.0;
        let w = eo * omega;
        for (mu, contact) in [(0.0, LinearContact::Free), (1e6, LinearContact::Stuck)] {
            let (p, r) = run(omega, eo, mu);
            let m = p.model();
            let f0 = p.excitation.amplitude;
            let tail = r.len() - 200_000; // the last 4 s
            let at =
                |v: &[f64]| harmonic_amplitude(&v[tail..], r.time(tail), r.interval, w).unwrap();
            let expected = linear_response(&m, contact, w, f0);
            let (y1, y2) = (at(&r.y1), at(&r.y2));
            eprintln!(
                "{contact:?}, Ω = {w} rad/s: |y1| = {:.6e} m, relative to the closed form {:.1e}",
                y1.norm(),
                rel(y1, expected.blade)
            );
            assert!(
                rel(y1, expected.blade) < 1e-5,
                "{contact:?}, Ω = {w}: y1 {y1} against {}",
                expected.blade
            );
            match contact {
                LinearContact::Free => assert!(y2.norm() < 1e-6 * y1.norm(), "free damper {y2}"),
                LinearContact::Stuck => {
                    assert!(
                        rel(y2, expected.damper) < 1e-5,
                        "stuck, Ω = {w}: y2 {y2} against {}",
                        expected.damper
                    );
                    // Stuck throughout: the slip limit was never reached.
                    assert!(r.contact.iter().all(|c| *c == ContactKind::Stick));
                }
            }
            let u = at(&r.undamped_y1);
            let expected = undamped_response(&m, w, f0);
            assert!(
                rel(u, expected) < 1e-5,
                "undamped, Ω = {w}: {u} against {expected}"
            );
        }
    }
}
