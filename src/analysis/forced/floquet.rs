//! The Floquet multipliers of a periodic orbit by time integration (the monodromy matrix by
//! differences of perturbed periods), and the stability they say.

use super::*;

/// Floquet multipliers of a periodic orbit, from the time integration.
#[derive(Debug, Clone, PartialEq)]
pub struct Floquet {
    /// The multipliers (eigenvalues of the period map's Jacobian).
    pub multipliers: Vec<crate::analysis::linear::Complex64>,
    /// The largest modulus: the orbit is stable if it is below 1.
    pub largest: f64,
}

impl Floquet {
    /// Stable: every multiplier inside the unit circle.
    pub fn stable(&self) -> bool {
        self.largest < 1.0
    }
}

/// A point's stability: by its Floquet multipliers where they were found, by the continuation's
/// turning-point rule otherwise.
pub fn stability(floquet: Option<&Floquet>, turning_point_rule: Option<bool>) -> Option<bool> {
    floquet.map(Floquet::stable).or(turning_point_rule)
}

/// Floquet multipliers of the balance's orbit `sol`: the Jacobian of the time integration's
/// map over one period, by central differences about the orbit's state at phase zero. The
/// state is `[y1, ẏ1, y2, ẏ2]`, and the slider's offset too where the contact sticks there and
/// leaves stick in the integrated period (a slip or separation in the period wipes the
/// element's memory; stuck all period, the offset is neutral and held). Transitions are located by
/// the integrator, so the differences carry the jumps of the non-smooth flow (saltation).
/// `None` if a perturbed run ends in another contact state (the section grazes a transition).
pub fn floquet(
    hb: &HarmonicBalance,
    sol: &HbSolution,
    max_step: f64,
) -> Result<Option<Floquet>, ForcedError> {
    let (x0, contact) = hb.start_state(sol);
    let model = *hb.model();
    let kind = hb.kind();
    let (steps, step) = period_step(sol.omega, max_step)?;
    let integration = IntegrationSettings {
        step,
        ..IntegrationSettings::default()
    };
    // Stuck throughout, the slider's offset is neutral (every offset is a periodic orbit, a
    // multiplier of exactly 1): it is held, and the map is of the four states. Whether it is
    // stuck throughout is the integration's word on the orbit's own period, not the AFT's
    // samples (which may show a slip of one sample where the integration never leaves stick).
    // One period of the time integration from a state and contact: the state, contact and
    // transitions at its end.
    let period = |x: [f64; 4], c: Contact| -> Result<([f64; 4], Contact, u64), ForcedError> {
        let mut session = Session::from_system(
            Simulation::new(model, drive(&kind, sol.omega, hb.force()), integration)
                .with_baseline(false)
                .with_initial_state(x, c),
        );
        for _ in 0..steps {
            session
                .advance()
                .map_err(|divergence| ForcedError::Diverged {
                    omega: sol.omega,
                    divergence,
                })?;
        }
        let (s, system) = (session.system().sample(), session.system());
        Ok((
            [s.y1, s.v1, s.y2, s.v2],
            system.contact(),
            system.transition_counts().total(),
        ))
    };
    let stick = matches!(contact, Contact::Stick { .. }) && period(x0, contact)?.2 > 0;
    let pack = |x: [f64; 4], c: Contact| -> Option<Vec<f64>> {
        let mut v = x.to_vec();
        match (c, stick) {
            (Contact::Stick { offset }, true) => v.push(offset),
            (_, true) => return None,
            (c, false) if c.kind() != contact.kind() => return None,
            _ => {}
        }
        Some(v)
    };
    let run = |v: &[f64]| -> Result<Option<Vec<f64>>, ForcedError> {
        let c = match contact {
            Contact::Stick { .. } if stick => Contact::Stick { offset: v[4] },
            other => other,
        };
        let (x, c, _) = period([v[0], v[1], v[2], v[3]], c)?;
        Ok(pack(x, c))
    };
    let base = pack(x0, contact).unwrap_or_default();
    let a = sol.contact.y1_peak.max(f64::MIN_POSITIVE);
    let scale = [a, a * sol.omega, a, a * sol.omega, a];
    period_map_multipliers(&base, |j| scale[j], run)
}

/// The Floquet multipliers of a period map `run` (a state to the state one period later, or
/// `None` where the run ends in another contact state) about its fixed point `base`: the
/// map's Jacobian by central differences of `1e-4 × scale(j)` in each state j, and its
/// eigenvalues. `None` if a perturbed run returns `None`. The single blade's and the disc's
/// ([`crate::analysis::disc_balance::floquet`]) share it.
pub(crate) fn period_map_multipliers(
    base: &[f64],
    scale: impl Fn(usize) -> f64,
    run: impl Fn(&[f64]) -> Result<Option<Vec<f64>>, ForcedError>,
) -> Result<Option<Floquet>, ForcedError> {
    let dim = base.len();
    let mut jac = nalgebra::DMatrix::zeros(dim, dim);
    for j in 0..dim {
        // Large enough that the transitions, located to 1e-12 s, do not blur the
        // difference; small enough to stay in the linear range.
        let d = 1e-4 * scale(j);
        let mut plus = base.to_vec();
        let mut minus = base.to_vec();
        plus[j] += d;
        minus[j] -= d;
        let (Some(fp), Some(fm)) = (run(&plus)?, run(&minus)?) else {
            return Ok(None);
        };
        for i in 0..dim {
            jac[(i, j)] = (fp[i] - fm[i]) / (2.0 * d);
        }
    }
    let multipliers: Vec<_> = jac.complex_eigenvalues().iter().copied().collect();
    let largest = multipliers.iter().map(|z| z.norm()).fold(0.0, f64::max);
    Ok(Some(Floquet {
        multipliers,
        largest,
    }))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Parameters;
    use crate::model::equations::{Coefficients, damped_rates};

    #[test]
    fn the_multipliers_of_a_stuck_orbit_are_those_of_the_linear_flow() {
        // Stuck throughout (μ huge), the flow at constant speed is linear, ẋ = A x + b(t), and
        // the period map's multipliers are exp(λ T) of A's eigenvalues λ.
        let mut model = Parameters::default().model();
        model.contact.friction_coefficient = 1e6;
        let kind = SweepKind::Frequency { disc_speed: 600.0 };
        let settings = HbSettings {
            harmonics: 4,
            ..HbSettings::default()
        };
        let hb = HarmonicBalance::new(model, 2.0, kind, settings).unwrap();
        let omega = 700.0;
        let sol = hb.solve(omega, None).unwrap();
        assert_eq!(sol.contact.shares, [1.0, 0.0, 0.0]);
        let f = floquet(&hb, &sol, 2e-5).unwrap().expect("multipliers");
        // A, column by column, from the model's own rates (linear in the state when stuck).
        let c = Coefficients::from(&model);
        let d = drive(&kind, omega, 0.0).at(0.0);
        let stuck = Contact::Stick { offset: 0.0 };
        let rates = |x: [f64; 4]| damped_rates(&c, stuck, &x, &d).state;
        let r0 = rates([0.0; 4]);
        let a = nalgebra::DMatrix::from_fn(4, 4, |i, j| {
            let mut x = [0.0; 4];
            x[j] = 1.0;
            rates(x)[i] - r0[i]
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
        assert_eq!(found.len(), 4, "{f:?}");
        for (x, y) in found.iter().zip(&expected) {
            assert!(
                (x - y).abs() < 1e-4 * y.max(1e-3),
                "{found:?} vs {expected:?}"
            );
        }
        assert!(f.stable() && (f.largest - expected[3]).abs() < 1e-4);
        // Stability: the multipliers where there are some, the turning-point rule otherwise.
        assert_eq!(stability(Some(&f), Some(false)), Some(true));
        assert_eq!(stability(None, Some(false)), Some(false));
        assert_eq!(stability(None, None), None);
    }
}
