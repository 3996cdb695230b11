//! The analyses (paper Section 3) against closed forms on synthetic signals: the steady-state
//! time t0 by both search methods and the effect of `flag`, the reduction rates of eq. 8–10
//! with their signs, the spectrum of an odd-harmonic signal, the Jenkins loop energy
//! `4μN(X − μN/kd)`; then sweeps with a linked parameter and the `blade_sim` commands
//! `analyze` and `sweep` end to end.

use blade_dynamics::analysis::AnalysisError;
use blade_dynamics::analysis::expression::Link;
use blade_dynamics::analysis::hysteresis::{HysteresisLoop, loop_area};
use blade_dynamics::analysis::linear::{
    Complex64, LinearContact, harmonic_amplitude, linear_response, undamped_response,
};
use blade_dynamics::analysis::phase_portrait::Periodicity;
use blade_dynamics::analysis::record::{Columns, Record, Recorder};
use blade_dynamics::analysis::reduction::{
    BladeMetrics, CompanionRates, Companions, ReductionRates,
};
use blade_dynamics::analysis::run::{AnalysisOptions, RunAnalysis, simulate};
use blade_dynamics::analysis::spectrum::{HarmonicContent, Spectrum};
use blade_dynamics::analysis::steady_state::{
    MethodComparison, SearchMethod, Signal, SteadyState, SteadyStateSearch, correlation_trace,
    steady_state_time,
};
use blade_dynamics::analysis::sweep::{Sweep, SweepError, run_sweep};
use blade_dynamics::config::{ParameterSet, Parameters, Value};
use blade_dynamics::model::{ContactKind, Jenkins, JenkinsElement};
use std::f64::consts::PI;
use std::path::Path;

mod common;
use common::{blade_sim, text};

fn signal<'a>(values: &'a [f64], dt: f64) -> Signal<'a> {
    Signal {
        name: "y",
        values,
        start_time: 0.0,
        interval: dt,
    }
}

fn search(flag: f64, method: SearchMethod) -> SteadyStateSearch {
    SteadyStateSearch { flag, method }
}

const METHODS: [SearchMethod; 2] = [SearchMethod::Bisection, SearchMethod::LinearScan];

/// Periodic (period `period`) from sample `switch` on; before it, the same plus a large
/// component at an unrelated frequency, so that every window reaching before `switch` fails.
fn switched_signal(len: usize, dt: f64, period: f64, switch: usize) -> Vec<f64> {
    (0..len)
        .map(|i| {
            let t = i as f64 * dt;
            let w = 2.0 * PI / period;
            let p = (w * t).sin() + 0.3 * (3.0 * w * t + 0.4).sin();
            if i < switch {
                p + 2.0 * (1.37 * w * (t - switch as f64 * dt)).cos()
            } else {
                p
            }
        })
        .collect()
}

#[test]
fn t0_of_a_switch_to_periodicity_is_found_to_one_sample_by_both_methods() {
    // A whole number of samples per period, and a fractional one (the paper's case has
    // T/Δt = 523.6).
    for (dt, period) in [(1e-3, 0.1), (1e-3, 0.10037)] {
        for switch in [1234, 4321, 7777] {
            let y = switched_signal(12_000, dt, period, switch);
            for method in METHODS {
                let s = steady_state_time(&signal(&y, dt), period, &search(0.999, method))
                    .expect("steady");
                assert!(
                    s.index.abs_diff(switch) <= 1,
                    "{method:?}, T/Δt = {}: t0 at sample {} for a switch at {switch}",
                    period / dt,
                    s.index
                );
                let f = s.failing.expect("a failing window before t0");
                assert_eq!(f.index + 1, s.index);
                assert!(f.correlation <= 0.999);
            }
        }
    }
}

#[test]
fn bisection_needs_far_fewer_correlations_than_the_plain_scan_on_a_clean_switch() {
    let (dt, period) = (1e-3, 0.1);
    let y = switched_signal(12_000, dt, period, 1234);
    let b = steady_state_time(
        &signal(&y, dt),
        period,
        &search(0.999, SearchMethod::Bisection),
    )
    .unwrap();
    let l = steady_state_time(
        &signal(&y, dt),
        period,
        &search(0.999, SearchMethod::LinearScan),
    )
    .unwrap();
    assert_eq!(b.index, l.index);
    // Plain scan: one window per sample from N − 2n back to the failing one.
    assert_eq!(l.correlations, 12_000 - 200 - 1233 + 1);
    // Bisection: about (N − 2n − k)/n steps of a period, then log2(n) halvings.
    assert!(b.correlations < 120, "{}", b.correlations);
    assert!(b.evaluations <= b.correlations);
}

#[test]
fn the_fast_bisection_equals_the_bisection_of_every_window() {
    // Without a trace the bisection decides windows by a lower bound of C where it can: the
    // windows tested, t0, the failing window and its C must be those of evaluating every
    // window (the traced search), for every flag and signal, at whole and fractional
    // samples per period.
    for (dt, period) in [(2e-4, 0.01), (2e-4, 0.010_037)] {
        let signals = [
            beating_signal(60_000, dt, period),
            decaying_harmonic(60_000, dt, period, 1.0, 1.0),
            switched_signal(60_000, dt, period, 12_345),
        ];
        for y in &signals {
            for flag in [0.9999, 0.999, 0.998, 0.99, 0.9] {
                let how = search(flag, SearchMethod::Bisection);
                let fast = steady_state_time(&signal(y, dt), period, &how);
                let every = blade_dynamics::analysis::steady_state::steady_state_time_traced(
                    &signal(y, dt),
                    period,
                    &how,
                );
                match (fast, every) {
                    (Ok(fast), Ok((every, path))) => {
                        assert_eq!(fast.index, every.index, "flag {flag}");
                        assert_eq!(fast.failing, every.failing, "flag {flag}");
                        assert_eq!(fast.correlations, every.correlations);
                        assert_eq!(every.evaluations, every.correlations);
                        assert_eq!(path.len(), every.correlations);
                        assert!(fast.evaluations <= fast.correlations);
                    }
                    (Err(a), Err(b)) => assert_eq!(a, b, "flag {flag}"),
                    (a, b) => panic!("flag {flag}: {a:?} against {b:?}"),
                }
            }
        }
    }
}

/// sin ωt plus a 3rd harmonic of amplitude `a e^{−t/τ}`: over a window of whole periods the
/// harmonic is orthogonal to every phase of the (pure sine) reference, so
/// `C = 1/√(1 + ā²)` with `ā²` the mean of `a² e^{−2t/τ}` over the window.
fn decaying_harmonic(len: usize, dt: f64, period: f64, a: f64, tau: f64) -> Vec<f64> {
    let w = 2.0 * PI / period;
    (0..len)
        .map(|i| {
            let t = i as f64 * dt;
            (w * t).sin() + a * (-t / tau).exp() * (3.0 * w * t).sin()
        })
        .collect()
}

#[test]
fn lower_flags_give_earlier_t0_as_the_closed_form_says() {
    let (dt, period, a, tau) = (1e-3, 0.05, 1.0, 1.0);
    let y = decaying_harmonic(10_000, dt, period, a, tau);
    let mut previous = f64::INFINITY;
    for flag in [0.999, 0.998, 0.997] {
        // C(t) = flag where the window's mean of a² e^{−2s/τ} over [t, t + T) is 1/flag² − 1.
        let target = 1.0 / (flag * flag) - 1.0;
        let mean = a * a * tau / (2.0 * period) * (1.0 - (-2.0 * period / tau).exp());
        let predicted = -0.5 * tau * (target / mean).ln();
        for method in METHODS {
            let s = steady_state_time(&signal(&y, dt), period, &search(flag, method)).unwrap();
            assert!(
                (s.time - predicted).abs() < 5.0 * dt,
                "flag {flag}, {method:?}: t0 = {} s, closed form {predicted} s",
                s.time
            );
            if method == SearchMethod::Bisection {
                assert!(s.time < previous, "flag {flag}: t0 must fall with the flag");
                previous = s.time;
            }
        }
    }
}

/// A forced response with a decaying free vibration at 1.49 times its frequency, as the
/// undamped blade after the spin-up's resonance crossing (k1/m1 against ω0): C oscillates
/// about the flag from window to window before it settles.
fn beating_signal(len: usize, dt: f64, period: f64) -> Vec<f64> {
    let w = 2.0 * PI / period;
    (0..len)
        .map(|i| {
            let t = i as f64 * dt;
            (w * t).sin() + 30.0 * (-t).exp() * (1.49 * w * t + 0.3).sin()
        })
        .collect()
}

#[test]
fn bisection_steps_over_failing_windows_where_c_hovers_near_the_flag() {
    let (dt, period) = (2e-4, 0.01);
    let y = beating_signal(60_000, dt, period);
    let c = MethodComparison::new(&signal(&y, dt), period, 0.999).unwrap();
    assert!(
        c.bisection.index + 1 < c.linear.index,
        "bisection t0 {} s, linear {} s",
        c.bisection.time,
        c.linear.time
    );
    assert!(c.stepped_over > 0);
    // Every window from the linear scan's t0 to the end is steady, and the one before is not:
    // the trace of every window's C agrees with the scan.
    let trace = &c.trace;
    assert_eq!(trace.linear_scan_time(0.999), Some(c.linear.time));
    assert!(trace.values[c.linear.index..].iter().all(|&v| v > 0.999));
    assert!(trace.values[c.linear.index - 1] <= 0.999);
    // Windows the bisection stepped over lie between its t0 and the linear scan's.
    let over = trace.failing_after(0.999, c.bisection.time);
    assert_eq!(over.len(), c.stepped_over);
    assert!(over.iter().all(|&t| t < c.linear.time));
}

#[test]
fn the_fast_linear_scan_equals_the_scan_of_every_window() {
    // The scan certifies windows by a bound instead of evaluating each: its t0 must be the
    // last failing window of the full trace, for every flag and signal.
    let (dt, period) = (2e-4, 0.01);
    let signals = [
        beating_signal(60_000, dt, period),
        decaying_harmonic(60_000, dt, period, 1.0, 1.0),
        switched_signal(60_000, dt, period, 12_345),
    ];
    for y in &signals {
        let trace = correlation_trace(&signal(y, dt), period).unwrap();
        for flag in [0.9999, 0.999, 0.998, 0.99, 0.9] {
            let s = steady_state_time(
                &signal(y, dt),
                period,
                &search(flag, SearchMethod::LinearScan),
            );
            match trace.linear_scan_time(flag) {
                Some(t) => {
                    let s = s.unwrap();
                    assert_eq!(s.time, t, "flag {flag}");
                    assert!(s.evaluations <= s.correlations);
                }
                None => assert!(matches!(s, Err(AnalysisError::NotSteady { .. }))),
            }
        }
    }
}

#[test]
fn bad_inputs_are_errors_with_their_numbers() {
    let dt = 1e-3;
    let noise: Vec<f64> = (0..5000)
        .map(|i| ((i * 7919) % 1000) as f64 / 1000.0 - 0.5)
        .collect();
    for method in METHODS {
        match steady_state_time(&signal(&noise, dt), 0.1, &search(0.999, method)) {
            Err(AnalysisError::NotSteady {
                correlation, flag, ..
            }) => {
                assert!(correlation <= 0.999);
                assert_eq!(flag, 0.999);
            }
            other => panic!("{other:?}"),
        }
    }
    let zeros = vec![0.0; 5000];
    assert!(matches!(
        steady_state_time(&signal(&zeros, dt), 0.1, &SteadyStateSearch::default()),
        Err(AnalysisError::ZeroReference { .. })
    ));
    assert!(matches!(
        steady_state_time(
            &signal(&zeros[..150], dt),
            0.1,
            &SteadyStateSearch::default()
        ),
        Err(AnalysisError::RecordTooShort {
            samples: 150,
            needed: 200,
            ..
        })
    ));
    assert!(matches!(
        steady_state_time(
            &signal(&noise, dt),
            0.1,
            &search(1.0, SearchMethod::Bisection)
        ),
        Err(AnalysisError::InvalidSetting { name: "flag", .. })
    ));
    assert!(matches!(
        steady_state_time(&signal(&noise, dt), 0.004, &SteadyStateSearch::default()),
        Err(AnalysisError::PeriodTooShort { samples: 4, .. })
    ));
}

/// A steady state at sample `index` of a signal sampled every `dt` (what the search returns).
fn steady_at(index: usize, dt: f64) -> SteadyState {
    SteadyState {
        time: index as f64 * dt,
        index,
        window: 0,
        correlations: 0,
        evaluations: 0,
        failing: None,
        method: SearchMethod::Bisection,
        flag: 0.999,
    }
}

/// `amplitude(t) · sin ωt` with 100 samples per period, so the samples hit the peaks.
fn piecewise_sine(len: usize, dt: f64, period: f64, amplitude: &dyn Fn(f64) -> f64) -> Vec<f64> {
    (0..len)
        .map(|i| {
            let t = i as f64 * dt;
            amplitude(t) * (2.0 * PI * t / period).sin()
        })
        .collect()
}

#[test]
fn reduction_rates_match_closed_forms_and_e_dt_can_be_negative() {
    let (dt, period, len) = (1e-4, 0.01, 100_001);
    // Undamped: amplitude 2 up to 2 s, 1.5 up to t0' = 5 s, then 1. Damped: 2.4 up to
    // t0 = 2 s (larger than the undamped blade's: a negative E_dt), then 0.6.
    let undamped = piecewise_sine(len, dt, period, &|t| {
        if t < 2.0 {
            2.0
        } else if t < 5.0 {
            1.5
        } else {
            1.0
        }
    });
    let damped = piecewise_sine(len, dt, period, &|t| if t < 2.0 { 2.4 } else { 0.6 });
    let companions = Companions {
        periods: 10,
        transient_horizon: 1.0,
    };
    let metrics = |y: &[f64], k: usize| {
        BladeMetrics::new(&signal(y, dt), None, &steady_at(k, dt), period, &companions)
    };
    let u = metrics(&undamped, 50_000);
    let d = metrics(&damped, 20_000);
    let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-9, "{what}: {a} vs {b}");
    // Mean powers of a sine of amplitude A over whole periods: A²/2.
    close(u.steady_power, 0.5, "P_s'");
    close(d.steady_power, 0.18, "P_s");
    close(
        u.transient_power.unwrap(),
        (2.0 * 4.0 + 3.0 * 2.25) / 5.0 / 2.0,
        "P_t'",
    );
    close(d.transient_power.unwrap(), 2.4 * 2.4 / 2.0, "P_t");
    let r = ReductionRates::new(&d, &u);
    close(r.steady_power, 1.0 - 0.36, "E_ds = 1 − (0.6/1)²");
    close(r.steady_amplitude, 1.0 - 0.6, "A_ds = 1 − 0.6/1");
    let e_dt = 1.0 - 2.88 / 1.475;
    close(r.transient_power.unwrap(), e_dt, "E_dt");
    assert!(
        e_dt < 0.0,
        "the damped transient is the stronger one: E_dt < 0"
    );
    close(
        r.transient_amplitude.unwrap(),
        1.0 - 2.4 / 2.0,
        "A_dt = 1 − 2.4/2 < 0",
    );
    // Companions: last 10 periods, horizon [0, 1 s] (both amplitude 2 vs 2.4), whole-run peaks.
    let c = CompanionRates::new(&d, &u);
    close(c.steady_power, 1.0 - 0.36, "E_ds companion");
    close(c.steady_amplitude, 0.4, "A_ds companion");
    close(c.transient_power, 1.0 - 1.44, "E_dt companion");
    close(c.transient_amplitude, 1.0 - 1.2, "A_dt companion");
}

#[test]
fn steady_from_the_start_has_no_transient_rates() {
    let (dt, period) = (1e-3, 0.1);
    let y = piecewise_sine(5000, dt, period, &|_| 1.0);
    let s = steady_state_time(&signal(&y, dt), period, &SteadyStateSearch::default()).unwrap();
    assert_eq!(s.index, 0);
    assert!(s.failing.is_none());
    let companions = Companions {
        periods: 10,
        transient_horizon: 1.0,
    };
    let m = BladeMetrics::new(&signal(&y, dt), None, &s, period, &companions);
    assert!(m.transient_power.is_none() && m.transient_peak.is_none());
    let r = ReductionRates::new(&m, &m);
    assert!(r.transient_power.is_none() && r.transient_amplitude.is_none());
    assert_eq!(r.steady_power, 0.0);
}

#[test]
fn spectrum_of_an_odd_harmonic_signal() {
    // T/Δt = 123.4: five periods are exactly 617 samples, so the sampling is coherent.
    let (dt, period) = (1e-3, 0.1234);
    let w = 2.0 * PI / period;
    let y: Vec<f64> = (0..20_000)
        .map(|i| {
            let t = i as f64 * dt;
            2.0 * (w * t).sin() + 0.5 * (3.0 * w * t + 0.7).sin() + 0.1 * (5.0 * w * t).cos()
        })
        .collect();
    let s = Spectrum::new(&signal(&y, dt), period, 2.0).unwrap();
    assert_eq!(s.periods % 5, 0, "{} periods", s.periods);
    let h = s.harmonics(8);
    let expected = [2.0, 0.0, 0.5, 0.0, 0.1, 0.0, 0.0, 0.0];
    for (x, e) in h.iter().zip(expected) {
        assert!(
            (x.amplitude - e).abs() < 1e-9,
            "order {}: {}",
            x.order,
            x.amplitude
        );
        assert!((x.frequency - x.order as f64 / period).abs() < 1e-9);
    }
    let c = HarmonicContent::new(&s, 8);
    assert!(c.largest_even < 1e-9);
    assert_eq!(c.largest_odd_order, 3);
    assert!((c.largest_odd - 0.25).abs() < 1e-9);
    assert!(c.largest_non_harmonic < 1e-9);

    // The paper's sampling, T/Δt = 523.6: no whole number of samples per period; the chosen
    // number of periods keeps the leakage below 1e-5.
    let (dt, period) = (2e-5, 2.0 * PI / 600.0);
    let w = 2.0 * PI / period;
    let y: Vec<f64> = (0..200_000)
        .map(|i| {
            let t = i as f64 * dt;
            (w * t).sin() + 0.01 * (3.0 * w * t).sin()
        })
        .collect();
    let s = Spectrum::new(&signal(&y, dt), period, 0.0).unwrap();
    let h = s.harmonics(4);
    assert!((h[0].amplitude - 1.0).abs() < 1e-5 && (h[2].amplitude - 0.01).abs() < 1e-5);
    assert!(h[1].amplitude < 1e-5 && h[3].amplitude < 1e-5);
}

/// The Jenkins element at constant N driven through `x = X sin ωt` (second cycle, after the
/// initial loading), as a record: y1 = x, y2 = 0.
fn jenkins_record(x_amp: f64, normal: f64, law: Jenkins, per_period: usize) -> Record {
    let mut element = JenkinsElement::new(law);
    let limit = law.friction_coefficient * normal;
    let dt = 1.0 / per_period as f64;
    let n = 3 * per_period + 1;
    let mut r = Record {
        start_time: 0.0,
        interval: dt,
        ..Record::default()
    };
    let mut previous_f = 0.0;
    for i in 0..n {
        let t = i as f64 * dt;
        let x = x_amp * (2.0 * PI * t).sin();
        let f = element.update(x, normal);
        let slipping = (f.abs() - limit).abs() < 1e-12 * limit && (f - previous_f).abs() < 1e-9;
        previous_f = f;
        r.y1.push(x);
        r.v1.push(x_amp * 2.0 * PI * (2.0 * PI * t).cos());
        r.y2.push(0.0);
        r.v2.push(0.0);
        r.friction_force.push(f);
        r.normal_load.push(normal);
        r.contact.push(if slipping {
            ContactKind::Slip
        } else {
            ContactKind::Stick
        });
    }
    r
}

#[test]
fn loop_area_is_the_jenkins_energy_per_cycle() {
    let law = Jenkins {
        stiffness: 1e6,
        friction_coefficient: 0.2,
    };
    let normal = 180.0;
    let slip = law.friction_coefficient * normal / law.stiffness; // μN/kd = 36 µm
    for x_amp in [50e-6, 200e-6, 1.7e-3] {
        let r = jenkins_record(x_amp, normal, law, 20_000);
        let lp = HysteresisLoop::last_period(&r, 1.0).unwrap();
        let expected = 4.0 * law.friction_coefficient * normal * (x_amp - slip);
        assert!(
            (lp.dissipated_energy - expected).abs() < 1e-3 * expected,
            "X = {x_amp}: {} J vs {expected} J",
            lp.dissipated_energy
        );
        // Stick lasts from a reversal until x has moved back by 2μN/kd: acos(1 − 2x_s/X)/π.
        let stick = (1.0 - 2.0 * slip / x_amp).acos() / PI;
        assert!(
            (lp.stick_fraction - stick).abs() < 1e-3,
            "X = {x_amp}: stick {} vs {stick}",
            lp.stick_fraction
        );
        assert!((lp.stick_fraction + lp.slip_fraction - 1.0).abs() < 1e-12);
        assert!(
            lp.force_asymmetry < 1e-3,
            "symmetric loop: {}",
            lp.force_asymmetry
        );
    }
    // Below the slip amplitude the element only sticks: no area.
    let r = jenkins_record(0.5 * slip, normal, law, 2000);
    let lp = HysteresisLoop::last_period(&r, 1.0).unwrap();
    assert!(lp.dissipated_energy.abs() < 1e-12 && lp.stick_fraction == 1.0);
    // A unit square traversed clockwise encloses +1.
    assert!((loop_area(&[0.0, 0.0, 1.0, 1.0], &[0.0, 1.0, 1.0, 0.0]) - 1.0).abs() < 1e-15);
}

#[test]
fn periodicity_residuals_of_an_odd_harmonic_signal() {
    let (dt, period) = (1e-3, 0.1234);
    let w = 2.0 * PI / period;
    let y: Vec<f64> = (0..5000)
        .map(|i| (w * i as f64 * dt).sin() + 0.2 * (3.0 * w * i as f64 * dt).sin())
        .collect();
    let p = Periodicity::new(&y, dt, period, 5).unwrap();
    assert!(p.at_period < 1e-3, "{}", p.at_period);
    assert!(
        (p.at_half_period - 2.0).abs() < 1e-2,
        "{}",
        p.at_half_period
    );
    assert!(p.minimum_period_is_t(1e-3));
}

/// A quick parameter set: constant speed from t = 0 and heavy blade damping, so both blades
/// settle within a second.
fn quick(duration: f64) -> Parameters {
    let values = [
        ("disc.profile", Value::String("constant".into())),
        ("blade.damping", Value::Double(40.0)),
        ("simulation.duration", Value::Double(duration)),
    ];
    Parameters::default()
        .with_values(values.iter().map(|(n, v)| (*n, v)))
        .unwrap()
}

#[test]
fn a_sweep_sets_linked_parameters_and_reports_bad_points() {
    let base = quick(1.5);
    let sweep = Sweep::list(
        "damper.mass",
        vec![Value::Double(0.04), Value::Double(0.06), Value::Double(0.2)],
    )
    .with_link(Link::parse("damper.equivalent_mass = damper.mass + 0.009").unwrap());
    let points = run_sweep(&base, &sweep, &AnalysisOptions::for_parameters, &|_| {}).unwrap();
    assert_eq!(points.len(), 3);
    for (p, m3) in points.iter().zip([0.04, 0.06, 0.2]) {
        assert_eq!(p.linked.len(), 1);
        assert!((p.linked[0].1 - (m3 + 0.009)).abs() < 1e-15);
    }
    // m3 = 0.2 kg with m2 = 0.209 kg is valid; each point ran and has rates.
    for p in &points {
        let a = p
            .outcome
            .as_ref()
            .unwrap_or_else(|e| panic!("point {}: {e}", p.index));
        let r = a.analysis.rates.unwrap();
        assert!(r.steady_power.is_finite() && r.steady_amplitude.is_finite());
        assert!(a.normal_load.max > a.normal_load.min);
    }
    // Without the link, m3 = 0.06 ≥ m2 = 0.059 is rejected at that point only.
    let plain = Sweep::list(
        "damper.mass",
        vec![Value::Double(0.04), Value::Double(0.06)],
    );
    let points = run_sweep(&base, &plain, &AnalysisOptions::for_parameters, &|_| {}).unwrap();
    assert!(points[0].outcome.is_ok());
    assert!(matches!(points[1].outcome, Err(SweepError::Parameters(_))));
    // Names are checked before anything runs.
    let bad = Sweep::list("damper.mas", vec![Value::Double(0.04)]);
    assert!(matches!(
        run_sweep(&base, &bad, &AnalysisOptions::for_parameters, &|_| {}),
        Err(SweepError::Parameter(_))
    ));
}

#[test]
fn a_sweep_sharing_one_baseline_equals_each_point_run_on_its_own() {
    // Over the contact stiffness the undamped blade is the same at every point: the sweep
    // runs it once and the other points integrate the damped blade alone. Every outcome,
    // rejected points and cross-checks included, must equal the point run with its own
    // baseline; the excitation amplitude changes the baseline, so that sweep shares nothing.
    let base = quick(1.5);
    let options = |p: &Parameters| {
        let mut o = AnalysisOptions::for_parameters(p);
        o.cross_check = true;
        o
    };
    let sweeps = [
        Sweep::list(
            "damper.stiffness",
            vec![
                Value::Double(6e5),
                Value::Double(-1.0),
                Value::Double(8e5),
                Value::Double(1e6),
            ],
        ),
        Sweep::range("excitation.amplitude", 200.0, 800.0, 3).unwrap(),
        Sweep::list(
            "contact.friction_coefficient",
            vec![Value::Double(0.1), Value::Double(0.3)],
        ),
    ];
    for sweep in &sweeps {
        let points = run_sweep(&base, sweep, &options, &|_| {}).unwrap();
        assert_eq!(points.len(), sweep.values.len());
        for point in &points {
            let alone = match sweep.point(&base, point.index) {
                Ok((p, _)) => blade_dynamics::analysis::sweep::run_point(&p, &options(&p)),
                Err(e) => Err(e),
            };
            assert_eq!(
                point.outcome, alone,
                "{} point {}",
                sweep.parameter, point.index
            );
        }
        assert!(points.iter().filter(|p| p.outcome.is_ok()).count() >= 2);
    }
}

#[test]
fn a_simulated_run_is_analysed_with_both_blades_steady() {
    let p = quick(1.5);
    let run = simulate(&p, Columns::Full, &mut |_, _| {}).expect("a finite run");
    let mut options = AnalysisOptions::for_parameters(&p);
    options.cross_check = true;
    let a = RunAnalysis::new(&run.record, &options).unwrap();
    let u = a.undamped.unwrap();
    assert!(a.damped.steady_state.time < 1.0 && u.steady_state.time < 1.0);
    // c1 = 40 N s/m: the margin is ln 100 · 2 m1/c1 = 0.115 s.
    assert!((options.steady_margin - 100f64.ln() * 2.0 * 0.5 / 40.0).abs() < 1e-12);
    assert!(a.cross_check.is_some());
    // The recorder keeps what it was asked for.
    let small = Recorder::new(Columns::Displacements, 1e-3, 10).finish();
    assert!(small.friction_force.is_empty());
}

#[test]
fn analyze_reads_a_run_directory() {
    let dir = tempfile::tempdir().unwrap();
    let run_dir = dir.path().join("run");
    let run = run_dir.to_str().unwrap();
    let out = blade_sim(&[
        "run",
        "-q",
        "-p",
        "disc.profile:=constant",
        "-p",
        "blade.damping:=40.0",
        "--duration",
        "1.5",
        "--out",
        run,
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    // parameters.yaml reads back to the parameters of the run.
    let yaml = std::fs::read_to_string(run_dir.join("parameters.yaml")).unwrap();
    let back = blade_dynamics::settings::Configuration::default()
        .with_yaml(&yaml, "parameters.yaml", "/blade_node")
        .unwrap();
    assert_eq!(back.physics, quick(1.5));
    // The CSV reads back to the record the simulation makes in memory.
    let record = blade_dynamics::output::read_timeseries(&run_dir.join("timeseries.csv")).unwrap();
    let memory = simulate(&quick(1.5), Columns::Full, &mut |_, _| {})
        .expect("a finite run")
        .record;
    assert_eq!(record.len(), memory.len());
    assert_eq!(record.y1, memory.y1);
    assert_eq!(record.friction_force, memory.friction_force);
    assert_eq!(record.contact, memory.contact);
    assert!((record.interval - memory.interval).abs() < 1e-15);

    let out = blade_sim(&["analyze", run, "--no-plots"]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let stdout = text(&out.stdout);
    assert!(
        stdout.contains("by bisection") && stdout.contains("E_ds ="),
        "{stdout}"
    );
    let json: serde_json::Value = serde_json::from_str(
        &std::fs::read_to_string(run_dir.join("analysis/analysis.json")).unwrap(),
    )
    .unwrap();
    let t0 = json["run"]["damped"]["steady_state"]["t0_s"]
        .as_f64()
        .unwrap();
    assert!(t0 > 0.0 && t0 < 1.0, "{t0}");
    assert!(json["run"]["rates"]["E_ds"].as_f64().is_some());
    assert!(run_dir.join("analysis/harmonics.csv").exists());

    // A directory without parameters.yaml is bad input (exit 2).
    std::fs::remove_file(run_dir.join("parameters.yaml")).unwrap();
    let out = blade_sim(&["analyze", run, "--no-plots"]);
    assert_eq!(out.status.code(), Some(2), "{}", text(&out.stderr));
    assert!(text(&out.stderr).contains("parameters.yaml"));
}

#[test]
fn sweep_writes_its_csv_and_rejects_bad_links() {
    let dir = tempfile::tempdir().unwrap();
    let out_dir = dir.path().join("sweep");
    let common = [
        "-q",
        "-p",
        "disc.profile:=constant",
        "-p",
        "blade.damping:=40.0",
        "--duration",
        "1.2",
    ];
    let mut args = vec![
        "sweep",
        "--param",
        "damper.mass",
        "--from",
        "0.04",
        "--to",
        "0.05",
        "--points",
        "2",
        "--link",
        "damper.equivalent_mass=damper.mass+0.009",
        "--cross-check",
        "--out",
        out_dir.to_str().unwrap(),
    ];
    args.extend(common);
    let out = blade_sim(&args);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let csv = std::fs::read_to_string(out_dir.join("sweep.csv")).unwrap();
    let mut lines = csv.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    assert_eq!(
        &header[..3],
        ["index", "damper.mass", "damper.equivalent_mass"]
    );
    for col in [
        "t0_s",
        "t0_undamped_s",
        "E_ds",
        "E_dt",
        "A_ds",
        "A_dt",
        "t0_linear_s",
    ] {
        assert!(header.contains(&col), "{col}");
    }
    let rows: Vec<&str> = lines.collect();
    assert_eq!(rows.len(), 2);
    assert!(rows[1].starts_with("1,0.05,0.059"), "{}", rows[1]);
    for f in [
        "sweep_power.png",
        "sweep_power.svg",
        "sweep_power.csv",
        "sweep_amplitude.png",
    ] {
        assert!(out_dir.join(f).exists(), "{f}");
    }

    let bad_dir = dir.path().join("bad");
    for link in [
        "damper.equivalent_mass",
        "damper.equivalent_mass=damper.mas+1",
        "contact.coriolis=1",
    ] {
        let mut args = vec![
            "sweep",
            "--param",
            "damper.mass",
            "--values",
            "0.04",
            "--link",
            link,
            "--out",
            bad_dir.to_str().unwrap(),
        ];
        args.extend(common);
        let out = blade_sim(&args);
        assert_eq!(out.status.code(), Some(2), "{link}: {}", text(&out.stderr));
        assert!(
            !Path::new(&bad_dir).exists(),
            "nothing is written on bad input"
        );
    }
}

#[test]
fn a_timeseries_that_is_not_a_run_is_rejected_with_the_reason() {
    use blade_dynamics::output::{ReadError, read_timeseries};
    let dir = tempfile::tempdir().unwrap();
    let header =
        blade_dynamics::output::csv_header(blade_dynamics::session::BLADE_COLUMNS).join(",");
    let row = |t: f64| format!("{t},0,0,0,0,0,180,0,stick,600,0,0,0");
    let write = |name: &str, text: String| {
        let p = dir.path().join(name);
        std::fs::write(&p, text).unwrap();
        p
    };
    let ok = write(
        "ok.csv",
        format!("{header}\n{}\n{}\n{}\n", row(0.0), row(0.1), row(0.2)),
    );
    assert_eq!(read_timeseries(&ok).unwrap().len(), 3);
    let uneven = write(
        "uneven.csv",
        format!("{header}\n{}\n{}\n{}\n", row(0.0), row(0.15), row(0.2)),
    );
    assert!(matches!(
        read_timeseries(&uneven),
        Err(ReadError::NotUniform { line: 3, .. })
    ));
    let missing = write("missing.csv", "time_s,y1_m\n0,0\n".to_string());
    assert!(matches!(
        read_timeseries(&missing),
        Err(ReadError::MissingColumn { column, .. }) if column == "v1_m_per_s"
    ));
    let bad = write(
        "bad.csv",
        format!(
            "{header}\n{}\n{}\n",
            row(0.0),
            row(0.1).replace("stick", "glued")
        ),
    );
    assert!(matches!(
        read_timeseries(&bad),
        Err(ReadError::BadRow { line: 3, .. })
    ));
    // A time column that is not finite, constant or decreasing is no run either.
    for (name, times, says) in [
        ("nan.csv", [0.0, f64::NAN, 0.2], "NaN in column time_s"),
        ("inf.csv", [0.0, 0.1, f64::INFINITY], "inf in column time_s"),
        (
            "constant.csv",
            [0.1, 0.1, 0.1],
            "it must increase by a constant step",
        ),
        (
            "decreasing.csv",
            [0.2, 0.1, 0.0],
            "it must increase by a constant step",
        ),
    ] {
        let p = write(
            name,
            format!(
                "{header}\n{}\n{}\n{}\n",
                row(times[0]),
                row(times[1]),
                row(times[2])
            ),
        );
        let e = read_timeseries(&p).expect_err(name);
        assert!(e.to_string().contains(says), "{name}: {e}");
    }
    // Nor is a non-finite load (the undamped blade alone may be NaN: no baseline).
    let p = write(
        "load.csv",
        format!(
            "{header}\n{}\n{}\n",
            row(0.0),
            row(0.1).replace(",180,", ",NaN,")
        ),
    );
    let e = read_timeseries(&p).expect_err("NaN load");
    assert!(e.to_string().contains("NaN in column normal_load_n"), "{e}");
}

#[test]
fn paper_writes_every_figure_its_data_and_the_report() {
    // Short runs and two points per sweep: the files and the report, not the numbers.
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("paper");
    let o = blade_sim(&[
        "paper",
        "-q",
        "--points",
        "2",
        "--duration",
        "11",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let report = std::fs::read_to_string(out.join("report.html")).unwrap();
    let stems = [
        "fig05_phase_portrait_loop",
        "fig06_steady_response_spectra",
        "fig07_phase_portrait_loop",
        "fig08_steady_response_spectra",
        "fig10_steady_state_time",
        "fig11_power_vs_m3",
        "fig12_amplitude_vs_m3",
        "fig13_power_vs_k2",
        "fig14_amplitude_vs_k2",
        "fig15_power_vs_F0",
        "fig16_amplitude_vs_F0",
        "sweep_m3_t0_peaks",
        "sweep_k2_t0_peaks",
        "sweep_F0_t0_peaks",
    ];
    for stem in stems {
        for ext in ["png", "svg", "csv"] {
            assert!(out.join(format!("{stem}.{ext}")).exists(), "{stem}.{ext}");
        }
        assert!(
            report.contains(&format!("{stem}.png")),
            "report lacks {stem}"
        );
    }
    for f in [
        "sweep_m3.csv",
        "sweep_k2.csv",
        "sweep_F0.csv",
        "harmonics_table2.csv",
        "harmonics_table3.csv",
        "headline.json",
        "parameters.yaml",
    ] {
        assert!(out.join(f).exists(), "{f}");
    }
    assert!(report.contains("Tables 2 and 3") && report.contains("Does the paper"));
    let headline: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("headline.json")).unwrap()).unwrap();
    assert_eq!(headline["cases"].as_array().unwrap().len(), 4);
    assert!(headline["conclusions"].as_array().unwrap().len() >= 4);
}

/// A run that ends inside the spin-up has no response at the working speed: `analyze` refuses
/// it with exit 2 and the reason, instead of reporting rates of 0.00 % from two blades that
/// have not yet been loaded differently.
#[test]
fn analyze_refuses_a_run_that_ends_before_the_working_speed() {
    let dir = tempfile::tempdir().unwrap();
    let run = dir.path().join("run");
    let out = blade_sim(&[
        "run",
        "--duration",
        "0.19",
        "--quiet",
        "--out",
        run.to_str().unwrap(),
    ]);
    assert!(out.status.success(), "{}", text(&out.stderr));
    let out = blade_sim(&["analyze", run.to_str().unwrap()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("the record ends at 0.19 s, before the disc reaches its working speed"),
        "{stderr}"
    );
    assert!(!run.join("analysis").exists());
}

// ---------------------------------------------------------------------------------------------
// The linear limits at constant speed

/// A run at constant speed `omega` (rad/s) with engine order `eo` and friction coefficient
/// `mu`, long enough for the transient (decay rate c1 / 2 m1 = 1/s) to fall below 1e-6.
fn constant_speed_run(omega: f64, eo: f64, mu: f64) -> (Parameters, Record) {
    let p = Parameters::default()
        .with_values([
            ("disc.profile", &Value::String("constant".into())),
            ("disc.speed", &Value::Double(omega)),
            ("excitation.engine_order", &Value::Double(eo)),
            ("contact.friction_coefficient", &Value::Double(mu)),
            // Low enough that the stuck damper's normal load stays positive near the stuck
            // resonance (at 100 N it goes through zero there and the contact separates).
            ("excitation.amplitude", &Value::Double(40.0)),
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

/// The model's linear limits at constant disc speed against the time integration: with the
/// damper free (μ = 0), stuck (μ so large that it never slips) and for the undamped blade, the
/// steady response of the event-located RK4 is the closed form of `analysis::linear`, in
/// amplitude and phase, below, near and above the resonances, to 1e-5 relative (seen: 1.6e-7 to
/// 1.5e-6 on 2026-12-21, from what is left of the transient after 12 s and the sampling).
#[test]
fn free_stuck_and_undamped_steady_responses_are_the_closed_forms() {
    // Below, near and above the blade's own resonance (894 rad/s), and near the stuck
    // system's first (about 1275 rad/s).
    for eo in [0.8, 1.45, 2.1, 2.5] {
        let omega = 600.0;
        let w = eo * omega;
        for (mu, contact) in [(0.0, LinearContact::Free), (1e6, LinearContact::Stuck)] {
            let (p, r) = constant_speed_run(omega, eo, mu);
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
                // Nothing couples a free damper: the stick instants at each velocity reversal
                // (μ = 0) pass no force on.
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

// ---------------------------------------------------------------------------------------
// Forced response: harmonic balance against the closed forms and the time integration.

use blade_dynamics::analysis::forced::{
    Direction, FrfRequest, SteadySettings, floquet, frf, steady_point, stuck_start, time_sweep,
};
use blade_dynamics::analysis::harmonic_balance::{HarmonicBalance, HbSettings, SweepKind};

fn model_with_mu(mu: f64) -> blade_dynamics::model::BladeDamper {
    let mut m = Parameters::default().model();
    m.contact.friction_coefficient = mu;
    m
}

/// With the damper stuck (μ so large it never slips) and free (μ = 0), the harmonic balance
/// is the closed-form linear 2-DOF response to 1e-6, in amplitude and phase, and carries no
/// higher harmonic; below, at and above the blade's resonance and near the stuck one.
#[test]
fn harmonic_balance_stuck_and_free_is_the_closed_form() {
    let kind = SweepKind::Frequency { disc_speed: 600.0 };
    for (mu, contact) in [(1e6, LinearContact::Stuck), (0.0, LinearContact::Free)] {
        // 1 N keeps the stuck damper's normal load positive at the stuck resonance.
        let hb = HarmonicBalance::new(model_with_mu(mu), 1.0, kind, HbSettings::default()).unwrap();
        for w in [500.0, 894.0, 1100.0, 1250.0, 1600.0] {
            let s = hb.solve(w, None).unwrap();
            let expected = linear_response(hb.model(), contact, w, 1.0);
            let e1 = rel(s.blade_fundamental(), expected.blade);
            eprintln!(
                "{contact:?}, Ω = {w}: |y1| = {:.6e} m, {e1:.1e} from the closed form",
                s.contact.y1_fundamental
            );
            assert!(
                e1 < 1e-6,
                "{contact:?} Ω = {w}: {} vs {}",
                s.blade_fundamental(),
                expected.blade
            );
            match contact {
                LinearContact::Stuck => {
                    assert!(rel(s.damper_fundamental(), expected.damper) < 1e-6);
                    assert_eq!(s.contact.shares, [1.0, 0.0, 0.0], "stuck throughout");
                }
                LinearContact::Free => assert!(s.damper_fundamental().norm() < 1e-12),
            }
            let m = s.coefficients.len() / 2;
            let higher = (3..m).map(|j| s.coefficients[j].abs()).fold(0.0, f64::max);
            assert!(
                higher < 1e-9 * s.contact.y1_fundamental,
                "harmonics above the first: {higher}"
            );
        }
    }
}

/// The balance (H = 32) and the time integration agree on the same orbit over the
/// friction-damped resonance of the paper's blade at F0 = 40 N, in the blade's fundamental
/// to 1e-3 everywhere, and in the energy the contact dissipates per cycle to 1e-3 wherever it
/// slips for at least 5 % of the period (seen 2026-12-22 on the 41 points of the README's
/// curve: 1.7e-4 and 8.5e-4). Where slip has only just begun (2 % of the period at 840 rad/s)
/// the energy, a thousandth of the excitation's work there, differs by 3.4e-3: the short slip
/// phase converges slowly in H (it does not improve with more AFT samples). Stick and slip
/// share the periods here, so the friction is far from either linear limit.
#[test]
fn harmonic_balance_and_time_domain_agree_on_the_same_orbit() {
    let mut p = Parameters::default();
    p.excitation.amplitude = 40.0;
    let request = FrfRequest {
        kind: SweepKind::Frequency { disc_speed: 600.0 },
        from: 840.0,
        to: 1240.0,
        points: 9,
        curve_points: 60,
        hb: HbSettings::default(),
        steady: SteadySettings::default(),
        up_down: false,
        time_domain: true,
    };
    let r = frf(&p.model(), 40.0, &request, &|| {}).unwrap();
    let mut slipping = 0;
    for g in &r.grid {
        let c = g.up.as_ref().unwrap();
        let t = c.time.as_ref().unwrap();
        assert!(
            t.steady,
            "Ω = {}: not steady ({:.1e})",
            g.omega, t.remaining
        );
        let (df, de) = (
            c.fundamental_difference().unwrap(),
            c.energy_difference().unwrap(),
        );
        eprintln!(
            "Ω = {:.1}: y1 {:.6e} m, differences {df:.1e} (fundamental), {de:.1e} (energy), slip {:.2}",
            g.omega, t.period.y1_fundamental, t.period.shares[1]
        );
        assert!(df < 1e-3, "Ω = {}: fundamental {df:.2e}", g.omega);
        if t.period.shares[1] >= 0.05 {
            assert!(de < 1e-3, "Ω = {}: energy {de:.2e}", g.omega);
        }
        if t.period.shares[1] > 0.2 && t.period.shares[0] > 0.1 {
            slipping += 1;
        }
    }
    assert!(slipping >= 6, "{slipping} points with stick and slip");
    // The damped peak is far below the undamped one: the damper matters at this level.
    let peak = r
        .curve
        .iter()
        .map(|s| s.contact.y1_fundamental)
        .fold(0.0, f64::max);
    let undamped = blade_dynamics::analysis::forced::undamped_peak(&p.model(), 40.0).0;
    eprintln!("peak {peak:.4e} m, undamped {undamped:.4e} m");
    assert!(peak < 0.02 * undamped);
}

/// Where the Floquet multipliers of the balance's orbit leave the unit circle the time
/// integration finds no periodic response, and where they are inside it it does: a
/// period-doubling window near Ω = 1367 rad/s at F0 = 40 N (multiplier through −1), and a
/// Neimark–Sacker stretch of the speed sweep at F0 = 400 N (complex pair), both found on
/// 2026-12-22 and neither visible to the turning-point rule.
#[test]
fn floquet_instability_is_where_the_time_domain_is_not_periodic() {
    let m = model_with_mu(0.2);
    let steady = SteadySettings {
        max_time: 10.0,
        ..SteadySettings::default()
    };
    let cases = [
        (
            40.0,
            SweepKind::Frequency { disc_speed: 600.0 },
            1362.755,
            true,
        ),
        (
            40.0,
            SweepKind::Frequency { disc_speed: 600.0 },
            1367.557,
            false,
        ),
        (
            400.0,
            SweepKind::Speed { engine_order: 1.0 },
            1219.359,
            false,
        ),
        (400.0, SweepKind::Speed { engine_order: 1.0 }, 1300.0, true),
    ];
    for (force, kind, w, stable) in cases {
        let hb = HarmonicBalance::new(m, force, kind, HbSettings::default()).unwrap();
        let t = steady_point(&m, force, &kind, w, &stuck_start(&m, w, force), &steady).unwrap();
        let s = hb.solve(w, Some(&t.coefficients(hb.harmonics()))).unwrap();
        let f = floquet(&hb, &s, 2e-5).unwrap().expect("multipliers");
        eprintln!(
            "F0 = {force}, Ω = {w}: largest multiplier {:.4} ({:?}); time domain steady: {} \
             after {} periods",
            f.largest, f.multipliers, t.steady, t.periods
        );
        assert_eq!(f.stable(), stable, "F0 = {force}, Ω = {w}: {f:?}");
        assert_eq!(t.steady, stable, "F0 = {force}, Ω = {w}: time domain");
        assert_eq!(
            s.stable, None,
            "a lone solve has no turning-point indication"
        );
    }
}

/// Stepping up and down from the previous steady state: each point starts where the one
/// before it in its direction ended (the first from the stuck linear response), and at
/// F0 = 40 N there is one stable orbit at each frequency of the grid, which both directions
/// land on (to the periodicity tolerance).
#[test]
fn time_sweeps_up_and_down_continue_from_the_previous_state() {
    let m = model_with_mu(0.2);
    let kind = SweepKind::Frequency { disc_speed: 600.0 };
    let ws = [880.0, 920.0, 960.0];
    let s = SteadySettings::default();
    let up = time_sweep(&m, 40.0, &kind, &ws, Direction::Up, &s, &|| {});
    let down = time_sweep(&m, 40.0, &kind, &ws, Direction::Down, &s, &|| {});
    let point = |v: &[Result<_, _>], i: usize| -> blade_dynamics::analysis::forced::TimePoint {
        v[i].as_ref().cloned().unwrap()
    };
    assert_eq!(point(&up, 0).start, stuck_start(&m, ws[0], 40.0));
    assert_eq!(point(&down, 2).start, stuck_start(&m, ws[2], 40.0));
    for i in 1..ws.len() {
        assert_eq!(point(&up, i).start, point(&up, i - 1).end, "up, point {i}");
        assert_eq!(
            point(&down, i - 1).start,
            point(&down, i).end,
            "down, point {i}"
        );
    }
    for (u, d) in up.iter().zip(&down) {
        let (u, d) = (u.as_ref().unwrap(), d.as_ref().unwrap());
        assert!(u.steady && d.steady);
        let diff = (u.period.y1_fundamental - d.period.y1_fundamental).abs();
        assert!(
            diff < 1e-4 * u.period.y1_fundamental,
            "{} vs {}",
            u.period.y1_fundamental,
            d.period.y1_fundamental
        );
    }
}

/// docs/analysis.md's table of `timeseries.csv` is the blade's column table (header, unit,
/// meaning), row for row.
#[test]
fn the_docs_table_of_the_csv_is_the_column_table() {
    use blade_dynamics::session::BLADE_COLUMNS;
    let docs =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/analysis.md")).unwrap();
    let table: Vec<Vec<String>> = docs
        .split("| column | unit | meaning |")
        .nth(1)
        .expect("the CSV's table in docs/analysis.md")
        .lines()
        .skip(2)
        .take_while(|l| l.starts_with('|'))
        .map(|l| {
            l.trim_matches('|')
                .split(" | ")
                .map(|c| c.trim().to_string())
                .collect()
        })
        .collect();
    let expected: Vec<Vec<String>> = BLADE_COLUMNS
        .iter()
        .map(|c| {
            vec![
                format!("`{}`", c.header()),
                if c.unit.is_empty() { "–" } else { c.unit }.to_string(),
                c.description.to_string(),
            ]
        })
        .collect();
    assert_eq!(table, expected);
}
