//! Normal load `N` between damper and platform, paper eq. (5)–(6):
//! `N = m3 (a_2en − a_2k) = m3 (l2 ω² − 2 ω ẏ2)`, the damper's centrifugal force minus its
//! Coriolis force (gravity neglected, as in the paper). With the Coriolis term switched off,
//! `N = m3 l2 ω²` (the paper's "without Coriolis" curves of Fig. 5b and 7b).

/// Normal load N (N) for contact mass `m3` (kg), radius `l2` (m), disc speed `omega` (rad/s)
/// and damper velocity `v2` (m/s); `coriolis` selects eq. (5) in full or its centrifugal part.
#[inline]
pub fn normal_load(m3: f64, l2: f64, omega: f64, v2: f64, coriolis: bool) -> f64 {
    // Expanded so that v2 (which changes from one RK4 stage to the next) meets one product and
    // one difference, not three operations: the stages form a dependent chain.
    let centrifugal = m3 * l2 * omega * omega;
    if coriolis {
        centrifugal - 2.0 * m3 * omega * v2
    } else {
        centrifugal
    }
}

/// Time derivative dN/dt (N/s), given the disc's acceleration `alpha` (rad/s²) and the damper's
/// acceleration `a2` (m/s²). The slip law of the Jenkins element needs it (see `friction`).
#[inline]
pub fn normal_load_rate(
    m3: f64,
    l2: f64,
    omega: f64,
    alpha: f64,
    v2: f64,
    a2: f64,
    coriolis: bool,
) -> f64 {
    let coriolis_rate = if coriolis {
        2.0 * (alpha * v2 + omega * a2)
    } else {
        0.0
    };
    m3 * (2.0 * l2 * omega * alpha - coriolis_rate)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_values_at_working_speed() {
        // m3 l2 ω0² = 0.05 · 0.01 · 600² = 180 N.
        assert!((normal_load(0.05, 0.01, 600.0, 0.0, true) - 180.0).abs() < 1e-12);
        // A damper moving at +1 m/s loses 2 ω m3 = 60 N to the Coriolis force.
        assert!((normal_load(0.05, 0.01, 600.0, 1.0, true) - 120.0).abs() < 1e-12);
        assert!((normal_load(0.05, 0.01, 600.0, 1.0, false) - 180.0).abs() < 1e-12);
    }

    #[test]
    fn rate_is_derivative() {
        let (w, a, v, acc) = (300.0, 400.0, 0.3, -50.0);
        let e = 1e-6;
        let n = |s: f64| normal_load(0.05, 0.01, w + a * s, v + acc * s, true);
        let fd = (n(e) - n(-e)) / (2.0 * e);
        let exact = normal_load_rate(0.05, 0.01, w, a, v, acc, true);
        assert!((fd - exact).abs() < 1e-6 * exact.abs().max(1.0));
    }
}
