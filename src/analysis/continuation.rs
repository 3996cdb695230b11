//! Pseudo-arclength continuation of a curve `R(x, λ) = 0` for `λ` from 0 to 1, for any
//! system's harmonic balance (or any smooth-enough equations): the [`Problem`] gives the residual
//! and its Jacobian in scaled unknowns, a Newton solve at fixed `λ`, and what a point of the
//! curve is to its caller; [`continuation`] traces the curve.
//!
//! The method: a tangent predictor, a corrector on the hyperplane through the predictor
//! orthogonal to the previous tangent (the chord, the bordered Jacobian factorised at the
//! previous point, first; Newton with a fresh Jacobian where the chord stalls), the step adapted
//! to the corrector's iterations and bounded so that the curve stays resolved (`λ` by at most
//! `1/(points − 1)`, and `x` by at most 10 % of `max(|x|, 1)` per step, so the unknowns are
//! scaled to order 1). Turning points are passed, as long as the curve runs back less than
//! [`RETRACE`] of the range: further back it is taken for running over itself (seen at kinks of
//! a non-smooth curve), and a natural-parameter step from the farthest point goes on. Where the
//! corrector fails however small the step, a natural-parameter step (Newton at a slightly larger
//! `λ` from the last point) takes the curve past the kink. Each point but the last is marked
//! with the sign of the tangent's `dλ/ds` there ([`Problem::mark`]), the turning-point rule of
//! stability.

use nalgebra::{DMatrix, DVector};

/// How far back in λ (a fraction of the range) the continuation may run before it is taken
/// for running back over the curve rather than round a fold: a quarter of the range.
pub const RETRACE: f64 = 0.25;

/// Natural-parameter steps a continuation may take past kinks before it is called stalled.
pub const MAX_JUMPS: usize = 50;

/// The equations `R(x, λ) = 0` of a curve, in unknowns `x` scaled to order 1 and residuals
/// scaled to order 1, with `λ` from 0 (the start) to 1 (the end).
pub trait Problem {
    /// What a point of the curve is to the caller.
    type Point;
    /// Why a solve failed.
    type Error;
    /// The number of unknowns `n`.
    fn unknowns(&self) -> usize;
    /// `R(x, λ)` and, with `jacobian`, `[∂R/∂x  ∂R/∂λ]` (`n × (n + 1)`), or `None` where it
    /// cannot be had.
    fn residual(
        &self,
        x: &DVector<f64>,
        lambda: f64,
        jacobian: bool,
    ) -> (DVector<f64>, Option<DMatrix<f64>>);
    /// The point at `λ` solved by Newton from `guess` (scaled), or from the problem's own start
    /// without one.
    fn solve(&self, lambda: f64, guess: Option<&DVector<f64>>) -> Result<Self::Point, Self::Error>;
    /// The same at the end of the range (`λ = 1`, which the problem may know exactly).
    fn solve_end(&self, guess: &DVector<f64>) -> Result<Self::Point, Self::Error>;
    /// The point the corrector found at `(x, λ)` in `iterations`.
    fn point(&self, x: &DVector<f64>, lambda: f64, iterations: usize) -> Self::Point;
    /// A point's scaled unknowns.
    fn unknowns_of(&self, point: &Self::Point) -> DVector<f64>;
    /// The iterations its solve took.
    fn iterations_of(&self, point: &Self::Point) -> usize;
    /// Marks a point with the sign of `dλ/ds` there (`true`: the curve runs forwards).
    fn mark(&self, point: &mut Self::Point, forwards: bool);
    /// The error of a continuation that stalled at `λ` after `points` points.
    fn stalled(&self, lambda: f64, points: usize) -> Self::Error;
    /// `[J; rowᵀ]` factorised, to solve with: a dense LU unless the problem knows a structure
    /// of its Jacobian `J` (`n × (n + 1)`) to exploit. `None` where it is singular.
    fn factor(&self, j: &DMatrix<f64>, row: &DVector<f64>) -> Option<Box<dyn Factored>> {
        dense_factor(j, row)
    }
}

/// `[J; rowᵀ]` by a dense LU, `None` where it is singular.
pub fn dense_factor(j: &DMatrix<f64>, row: &DVector<f64>) -> Option<Box<dyn Factored>> {
    let lu = bordered(j, row).lu();
    lu.is_invertible()
        .then(|| Box::new(lu) as Box<dyn Factored>)
}

/// A square system factorised: what the corrector and the tangent solve with.
pub trait Factored {
    /// The solution for `rhs`, `None` where it cannot be had.
    fn solve(&self, rhs: &DVector<f64>) -> Option<DVector<f64>>;
}

impl Factored for nalgebra::linalg::LU<f64, nalgebra::Dyn, nalgebra::Dyn> {
    fn solve(&self, rhs: &DVector<f64>) -> Option<DVector<f64>> {
        nalgebra::linalg::LU::solve(self, rhs)
    }
}

/// `[J; rowᵀ]`: a Jacobian bordered by the arclength condition's row.
fn bordered(j: &DMatrix<f64>, row: &DVector<f64>) -> DMatrix<f64> {
    let n = j.nrows();
    let mut a = DMatrix::zeros(n + 1, j.ncols());
    a.view_mut((0, 0), (n, j.ncols())).copy_from(j);
    a.row_mut(n).copy_from(&row.transpose());
    a
}

/// The corrector: R = 0 on the hyperplane through `pred` orthogonal to `plane`. The chord
/// (`chord`, the bordered Jacobian factorised at the previous point) first; where the state of
/// a non-smooth problem changes within the step the chord can stall, and Newton with a fresh
/// Jacobian each iteration takes over (16 iterations each). The point and its iterations.
fn correct<P: Problem>(
    p: &P,
    pred: &DVector<f64>,
    plane: &DVector<f64>,
    chord: &dyn Factored,
    tol: f64,
) -> Option<(DVector<f64>, usize)> {
    let n = p.unknowns();
    for full in [false, true] {
        let mut y = pred.clone();
        for it in 0..16 {
            let (r, j) = p.residual(&y.rows(0, n).into_owned(), y[n], full);
            if r.amax() < tol {
                return Some((y, it));
            }
            let g = r.push(plane.dot(&(&y - pred)));
            let step = match j {
                Some(j) => p.factor(&j, plane).and_then(|f| f.solve(&g)),
                None => chord.solve(&g),
            };
            match step {
                Some(d) => y -= d,
                None => break,
            }
            if !y.iter().all(|v| v.is_finite()) {
                break;
            }
        }
    }
    None
}

/// Traces the curve of `p` from `λ = 0` to `λ = 1` with steps bounded so that at least
/// `points` points (2 or more) resolve it, to residuals below `tolerance`; the points in order
/// along the curve. Errors: those of the first and last solves, and [`Problem::stalled`].
pub fn continuation<P: Problem>(
    p: &P,
    points: usize,
    tolerance: f64,
) -> Result<Vec<P::Point>, P::Error> {
    let n = p.unknowns();
    let dl_max = 1.0 / (points.max(2) - 1) as f64;
    let eval =
        |z: &DVector<f64>, jacobian: bool| p.residual(&z.rows(0, n).into_owned(), z[n], jacobian);
    let first = p.solve(0.0, None)?;
    let mut z = DVector::zeros(n + 1);
    z.rows_mut(0, n).copy_from(&p.unknowns_of(&first));
    let mut tangent = DVector::zeros(n + 1);
    tangent[n] = 1.0;
    let mut out = vec![first];
    let mut ds = dl_max;
    let ds_min = dl_max * 1e-6;
    let max_points = points * 20;
    // Where the corrector fails however small the step (a kink of the non-smooth curve),
    // or the curve runs back over itself, a natural-parameter step (Newton at a slightly
    // larger λ from the farthest point) takes it past; `jumps` counts them.
    let mut jumps = 0usize;
    let mut jump_next = false;
    let mut farthest = (0.0f64, 0usize);
    loop {
        // One factorisation per step: A = [J(z); t_prev] gives the tangent
        // (A t = [0; 1]) and is the chord of the corrector, which solves R = 0 on the
        // hyperplane through the predictor orthogonal to t_prev.
        let (_, j) = eval(&z, true);
        let Some(j) = j else {
            return Err(p.stalled(z[n], out.len()));
        };
        let mut rhs = DVector::zeros(n + 1);
        rhs[n] = 1.0;
        let Some((lu, t)) = p
            .factor(&j, &tangent)
            .and_then(|lu| lu.solve(&rhs).map(|t| (lu, t)))
        else {
            return Err(p.stalled(z[n], out.len()));
        };
        let t = t.normalize();
        if let Some(last) = out.last_mut() {
            p.mark(last, t[n] > 0.0);
        }
        let plane = std::mem::replace(&mut tangent, t);
        let amplitude = z.rows(0, n).norm().max(1.0);
        let within = |y: &DVector<f64>| {
            (y[n] - z[n]).abs() <= dl_max * 1.0001
                && (y.rows(0, n) - z.rows(0, n)).norm() <= 0.1 * amplitude
        };
        // Predictor and chord corrector; the step halves until the corrector converges
        // within the step's bounds.
        let step = loop {
            if ds < ds_min || jump_next {
                break None;
            }
            let pred = &z + &tangent * ds;
            match correct(p, &pred, &plane, &*lu, tolerance) {
                Some((y, it)) if within(&y) => break Some((y, it)),
                _ => ds *= 0.5,
            }
        };
        let (y, iterations) = match step {
            Some(s) => s,
            None => {
                jump_next = false;
                jumps += 1;
                if jumps > MAX_JUMPS {
                    return Err(p.stalled(z[n], out.len()));
                }
                let l = (z[n] + 0.25 * dl_max).min(1.0);
                let s = p
                    .solve(l, Some(&z.rows(0, n).into_owned()))
                    .map_err(|_| p.stalled(z[n], out.len()))?;
                let mut y = DVector::zeros(n + 1);
                y.rows_mut(0, n).copy_from(&p.unknowns_of(&s));
                y[n] = l;
                tangent = DVector::zeros(n + 1);
                tangent[n] = 1.0;
                ds = 0.1 * dl_max;
                (y, p.iterations_of(&s))
            }
        };
        if y[n] < farthest.0 - RETRACE {
            // Running back over the curve: return to the farthest point and step past it.
            out.truncate(farthest.1 + 1);
            z.rows_mut(0, n).copy_from(&p.unknowns_of(&out[farthest.1]));
            z[n] = farthest.0;
            jump_next = true;
            continue;
        }
        ds = (ds * if iterations <= 5 { 1.4 } else { 0.7 }).min(4.0 * dl_max * amplitude);
        if y[n] >= 1.0 {
            // The end of the range: solve there exactly, from the point interpolated
            // between the last two.
            let w = (1.0 - z[n]) / (y[n] - z[n]);
            let guess = z.rows(0, n) + (y.rows(0, n) - z.rows(0, n)) * w;
            let mut last = p.solve_end(&guess)?;
            p.mark(&mut last, tangent[n] > 0.0);
            out.push(last);
            return Ok(out);
        }
        out.push(p.point(&y.rows(0, n).into_owned(), y[n], iterations));
        if y[n] > farthest.0 {
            farthest = (y[n], out.len() - 1);
        }
        z = y;
        if out.len() >= max_points {
            return Err(p.stalled(z[n], out.len()));
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The curve `x³ − x = a (λ − ½)`: an S with a fold at each x = ±1/√3, where
    /// `a (λ − ½) = ∓2/(3√3) ≈ ∓0.385`; its middle branch spans `0.77 / a` of λ.
    struct Cubic {
        a: f64,
    }

    #[derive(Debug, Clone)]
    struct Pt {
        x: f64,
        lambda: f64,
        forwards: Option<bool>,
    }

    impl Problem for Cubic {
        type Point = Pt;
        type Error = String;
        fn unknowns(&self) -> usize {
            1
        }
        fn residual(
            &self,
            x: &DVector<f64>,
            lambda: f64,
            jacobian: bool,
        ) -> (DVector<f64>, Option<DMatrix<f64>>) {
            let (x, c) = (x[0], self.a * (lambda - 0.5));
            let r = DVector::from_element(1, x * x * x - x - c);
            let j = jacobian.then(|| DMatrix::from_row_slice(1, 2, &[3.0 * x * x - 1.0, -self.a]));
            (r, j)
        }
        fn solve(&self, lambda: f64, guess: Option<&DVector<f64>>) -> Result<Pt, String> {
            let mut x = guess.map_or(-1.5, |g| g[0]);
            for _ in 0..100 {
                let (r, j) = self.residual(&DVector::from_element(1, x), lambda, true);
                if r[0].abs() < 1e-13 {
                    return Ok(Pt {
                        x,
                        lambda,
                        forwards: None,
                    });
                }
                x -= r[0] / j.unwrap()[(0, 0)];
            }
            Err(format!("no solution at {lambda}"))
        }
        fn solve_end(&self, guess: &DVector<f64>) -> Result<Pt, String> {
            self.solve(1.0, Some(guess))
        }
        fn point(&self, x: &DVector<f64>, lambda: f64, _: usize) -> Pt {
            Pt {
                x: x[0],
                lambda,
                forwards: None,
            }
        }
        fn unknowns_of(&self, p: &Pt) -> DVector<f64> {
            DVector::from_element(1, p.x)
        }
        fn iterations_of(&self, _: &Pt) -> usize {
            0
        }
        fn mark(&self, p: &mut Pt, forwards: bool) {
            p.forwards = Some(forwards);
        }
        fn stalled(&self, lambda: f64, points: usize) -> String {
            format!("stalled at {lambda} after {points}")
        }
    }

    #[test]
    fn an_s_curve_is_traced_round_both_folds() {
        // a = 4: the middle branch spans 0.19 of λ, less than RETRACE: it is traced.
        let p = Cubic { a: 4.0 };
        let curve = continuation(&p, 50, 1e-10).unwrap();
        for q in &curve {
            let r = q.x.powi(3) - q.x - 4.0 * (q.lambda - 0.5);
            assert!(r.abs() < 1e-9, "{q:?}");
        }
        let (first, last) = (&curve[0], curve.last().unwrap());
        assert_eq!((first.lambda, last.lambda), (0.0, 1.0));
        assert!(first.x < -1.0 && last.x > 1.0, "{first:?} {last:?}");
        // It runs backwards between the folds: the middle branch, x between ±1/√3.
        let back: Vec<&Pt> = curve.iter().filter(|q| q.forwards == Some(false)).collect();
        assert!(!back.is_empty());
        assert!(back.iter().all(|q| q.x.abs() < 0.6), "{back:?}");
        // x rises monotonically along the curve (it is the curve's parameter here).
        assert!(
            curve.windows(2).all(|w| w[1].x > w[0].x),
            "x falls somewhere"
        );
        // Resolved: λ moves by at most 1/49 a step.
        assert!(
            curve
                .windows(2)
                .all(|w| (w[1].lambda - w[0].lambda).abs() <= 1.0001 / 49.0)
        );
    }

    #[test]
    fn a_curve_that_runs_far_back_is_cut_at_its_farthest_point() {
        // a = 1: the middle branch spans 0.77 of λ, past RETRACE: taken for running back over
        // the curve, it is cut at the fold and a natural-parameter step goes on from there,
        // onto the upper branch.
        let curve = continuation(&Cubic { a: 1.0 }, 50, 1e-10).unwrap();
        let last = curve.last().unwrap();
        assert_eq!(last.lambda, 1.0);
        assert!(last.x > 1.0, "{last:?}");
        let mut farthest = 0.0f64;
        for q in &curve {
            assert!(
                q.lambda > farthest - RETRACE,
                "ran back past RETRACE: {q:?}"
            );
            farthest = farthest.max(q.lambda);
        }
        // Nothing of the middle branch but its first steps after the fold is kept.
        assert!(
            curve.iter().all(|q| q.x < -0.4 || q.x > 1.0),
            "{:?}",
            curve
                .iter()
                .filter(|q| q.x >= -0.4 && q.x <= 1.0)
                .collect::<Vec<_>>()
        );
    }
}
