//! The local affine fit: weighted least squares y ~ a + B x (x, y in R^3) over a few samples,
//! with a ridge on the slopes B. Two models use it: the goal encoder's q(tip) around a target
//! ([`super::encoder`]) and the local-linear baseline's tip(q) around a lattice point
//! ([`crate::control::inverse_model::LocalLinear`]).
//!
//! The fit accumulates the normal equations of [1, x] -> y (4 unknowns, 3 outputs) and solves
//! them by Gaussian elimination with partial pivoting ([`eliminate`]), which also serves the
//! controllers' small damped least-squares steps ([`solve_augmented`]). Each caller keeps the
//! finish it has always had, so its numbers keep their bits: back substitution for every
//! coefficient ([`AffineFit::solve`]), or Gauss-Jordan elimination upward for the intercept
//! alone ([`AffineFit::intercept`], the encoder's). The two round differently (a few ulps), so
//! neither can take the other's without changing the encoder's or the baseline's outputs.

/// Normal equations of a weighted affine fit: [M | R] with M = sum w [1, x][1, x]^T (4 x 4) and
/// R = sum w [1, x] y^T (4 x 3), one row per unknown (intercept, then the slopes of x_0..x_2).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct AffineFit {
    rows: [[f64; 7]; 4],
}

impl AffineFit {
    /// No samples yet.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds sample (x, y) with weight `w`.
    pub fn add(&mut self, w: f64, x: [f64; 3], y: [f64; 3]) {
        let x = [1.0, x[0], x[1], x[2]];
        for a in 0..4 {
            for b in 0..4 {
                self.rows[a][b] += w * x[a] * x[b];
            }
            for o in 0..3 {
                self.rows[a][4 + o] += w * x[a] * y[o];
            }
        }
    }

    /// The total weight (the intercept's diagonal entry).
    pub fn weight(&self) -> f64 {
        self.rows[0][0]
    }

    /// Adds `lambda` to the slopes' diagonal entries (a ridge on B; the intercept is free).
    pub fn ridge(&mut self, lambda: f64) {
        for (a, row) in self.rows.iter_mut().enumerate().skip(1) {
            row[a] += lambda;
        }
    }

    /// The weighted mean of y (the intercept of a fit without slopes).
    pub fn weighted_mean(&self) -> [f64; 3] {
        let w = self.weight().max(f64::MIN_POSITIVE);
        std::array::from_fn(|o| self.rows[0][4 + o] / w)
    }

    /// Every coefficient, per output o: (a_o, B_o0, B_o1, B_o2), by elimination and back
    /// substitution; None for an output when a pivot is below 1e-300 or its solution is not finite.
    pub fn solve(&self) -> [Option<[f64; 4]>; 3] {
        let mut m = self.rows;
        if !eliminate(&mut m, |p| !(p.abs() < 1e-300)) {
            return [None; 3];
        }
        std::array::from_fn(|o| {
            let mut x = [0.0; 4];
            back_substitute(&m, 4 + o, &mut x);
            x.iter().all(|v| v.is_finite()).then_some(x)
        })
    }

    /// The intercepts a alone, by Gauss-Jordan elimination (the elimination above, then the
    /// columns eliminated upward in order); None when a pivot is not above 1e-12 x the largest
    /// entry of M (singular to the fit's precision) or a is not finite.
    pub fn intercept(&self) -> Option<[f64; 3]> {
        let mut m = self.rows;
        let scale = m.iter().flat_map(|r| &r[..4]).fold(0.0f64, |a, v| a.max(v.abs()));
        if !eliminate(&mut m, |p| p.abs() > 1e-12 * scale) {
            return None;
        }
        for col in 1..4 {
            let (above, rest) = m.split_at_mut(col);
            let pivot = &rest[0];
            for row in above {
                let f = row[col] / pivot[col];
                for c in col..7 {
                    row[c] -= f * pivot[c];
                }
            }
        }
        let a: [f64; 3] = std::array::from_fn(|o| m[0][4 + o] / m[0][0]);
        a.iter().all(|v| v.is_finite()).then_some(a)
    }
}

/// Forward elimination with partial pivoting of the augmented system [A | B] (n rows, A n x n,
/// any number of right-hand sides after it): row swaps and subtractions leave A upper
/// triangular. False, at the first pivot `accept` refuses (the rows are then half eliminated).
pub fn eliminate<R: AsRef<[f64]> + AsMut<[f64]>>(m: &mut [R], accept: impl Fn(f64) -> bool) -> bool {
    let n = m.len();
    for c in 0..n {
        let Some(p) = (c..n).max_by(|&a, &b| m[a].as_ref()[c].abs().total_cmp(&m[b].as_ref()[c].abs())) else {
            return false;
        };
        if !accept(m[p].as_ref()[c]) {
            return false;
        }
        m.swap(c, p);
        let (top, below) = m.split_at_mut(c + 1);
        let pivot = top[c].as_ref();
        for row in below {
            let row = row.as_mut();
            let k = row[c] / pivot[c];
            for q in c..row.len() {
                row[q] -= k * pivot[q];
            }
        }
    }
    true
}

/// Back substitution on an eliminated system: the solution for the right-hand side in column
/// `col` into `x` (length n).
fn back_substitute<R: AsRef<[f64]>>(m: &[R], col: usize, x: &mut [f64]) {
    let n = m.len();
    for r in (0..n).rev() {
        let row = m[r].as_ref();
        let s: f64 = (r + 1..n).map(|q| row[q] * x[q]).sum();
        x[r] = (row[col] - s) / row[r];
    }
}

/// Solves the n x (n+1) augmented system [A | b] by [`eliminate`] and back substitution; None
/// when a pivot is below 1e-300 (singular to working precision). The solution may hold
/// non-finite values when A is badly conditioned: callers decide what to do with them.
pub fn solve_augmented(mut m: Vec<Vec<f64>>) -> Option<Vec<f64>> {
    if !eliminate(&mut m, |p| !(p.abs() < 1e-300)) {
        return None;
    }
    let mut x = vec![0.0; m.len()];
    back_substitute(&m, m.len(), &mut x);
    Some(x)
}

/// [`solve_augmented`], None also when the solution is not finite.
pub fn solve_finite(m: Vec<Vec<f64>>) -> Option<Vec<f64>> {
    solve_augmented(m).filter(|x| x.iter().all(|v| v.is_finite()))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn solves_a_pivoting_system_and_refuses_a_singular_one() {
        // x = (1, 2, 3); the first pivot is zero, so partial pivoting must swap rows.
        let m = vec![vec![0.0, 1.0, 1.0, 5.0], vec![2.0, 1.0, 0.0, 4.0], vec![1.0, 0.0, 3.0, 10.0]];
        let x = solve_finite(m).unwrap();
        for (xi, want) in x.iter().zip([1.0, 2.0, 3.0]) {
            assert!((xi - want).abs() < 1e-14, "{x:?}");
        }
        assert!(solve_augmented(vec![vec![1.0, 2.0, 1.0], vec![2.0, 4.0, 2.0]]).is_none());
    }

    /// The Gauss-Jordan elimination the encoder has always done: each column eliminated above
    /// and below its pivot in one pass (the reference for [`AffineFit::intercept`]).
    fn interleaved_gauss_jordan(mut m: [[f64; 4]; 4], mut rhs: [[f64; 3]; 4]) -> Option<[f64; 3]> {
        let scale = m.iter().flatten().fold(0.0f64, |a, v| a.max(v.abs()));
        for col in 0..4 {
            let piv = (col..4).max_by(|&a, &b| m[a][col].abs().total_cmp(&m[b][col].abs()))?;
            if !(m[piv][col].abs() > 1e-12 * scale) {
                return None;
            }
            m.swap(col, piv);
            rhs.swap(col, piv);
            for r in 0..4 {
                if r != col {
                    let f = m[r][col] / m[col][col];
                    for c in col..4 {
                        m[r][c] -= f * m[col][c];
                    }
                    for o in 0..3 {
                        rhs[r][o] -= f * rhs[col][o];
                    }
                }
            }
        }
        let x: [f64; 3] = std::array::from_fn(|o| rhs[0][o] / m[0][0]);
        x.iter().all(|v| v.is_finite()).then_some(x)
    }

    /// The elimination and back substitution of `control/linalg.rs`, where the local-linear
    /// model and the controllers solved before (the reference for [`solve_augmented`]).
    fn old_solve_augmented(mut m: Vec<Vec<f64>>) -> Option<Vec<f64>> {
        let n = m.len();
        for c in 0..n {
            let p = (c..n).max_by(|&a, &b| m[a][c].abs().total_cmp(&m[b][c].abs()))?;
            if m[p][c].abs() < 1e-300 {
                return None;
            }
            m.swap(c, p);
            for r in c + 1..n {
                let k = m[r][c] / m[c][c];
                for q in c..=n {
                    m[r][q] -= k * m[c][q];
                }
            }
        }
        let mut x = vec![0.0; n];
        for r in (0..n).rev() {
            let s: f64 = (r + 1..n).map(|q| m[r][q] * x[q]).sum();
            x[r] = (m[r][n] - s) / m[r][r];
        }
        Some(x)
    }

    /// Both finishes give, bit for bit, what their callers computed before the fit was shared:
    /// the intercept the encoder's interleaved Gauss-Jordan, and every coefficient the old
    /// solve per output (the local-linear model's); on 2000 random weighted fits of 3 to 12
    /// samples (some nearly degenerate, some with no weight or a NaN) with either caller's ridge.
    /// The general solve keeps the old one's bits on 1 to 4 unknowns.
    #[test]
    fn both_finishes_keep_their_callers_bits() {
        let mut r = crate::rng::SplitMix64::new(3);
        let mut u = move || 2.0 * r.next_f64() - 1.0;
        let (mut solved, mut refused) = (0, 0);
        for case in 0..2000 {
            let mut fit = AffineFit::new();
            let n = 3 + case % 10;
            let flat = case % 7 == 0;
            for _ in 0..n {
                let x = [u() * 20.0, u() * 20.0, if flat { 1e-9 * u() } else { u() * 10.0 }];
                let w = match case % 17 {
                    0 => f64::NAN,
                    13 => 0.0,
                    _ => 0.5 + 0.5 * u(),
                };
                fit.add(w, x, [u(), 0.1 * u(), 30.0 * u()]);
            }
            fit.ridge(if case % 2 == 0 { 1e-3 } else { 1e-6 * fit.weight() });
            let m: [[f64; 4]; 4] = std::array::from_fn(|a| std::array::from_fn(|b| fit.rows[a][b]));
            let rhs: [[f64; 3]; 4] = std::array::from_fn(|a| std::array::from_fn(|o| fit.rows[a][4 + o]));
            let want = interleaved_gauss_jordan(m, rhs);
            assert_eq!(fit.intercept().map(|a| a.map(f64::to_bits)), want.map(|a| a.map(f64::to_bits)), "case {case}");
            let all = fit.solve();
            for o in 0..3 {
                let aug: Vec<Vec<f64>> = (0..4).map(|a| m[a].iter().copied().chain(std::iter::once(rhs[a][o])).collect()).collect();
                let old = old_solve_augmented(aug.clone()).filter(|x| x.iter().all(|v| v.is_finite()));
                let bits = |x: &[f64]| x.iter().map(|v| v.to_bits()).collect::<Vec<_>>();
                assert_eq!(all[o].map(|x| bits(&x)), old.as_deref().map(bits), "case {case} output {o}");
                let n = 1 + (case + o) % 4;
                let small: Vec<Vec<f64>> = aug[..n].iter().map(|r| r[..n].iter().copied().chain(std::iter::once(r[4])).collect()).collect();
                let (new, old) = (solve_augmented(small.clone()), old_solve_augmented(small));
                assert_eq!(new.as_deref().map(bits), old.as_deref().map(bits), "case {case}, {n} unknowns");
            }
            if want.is_some() {
                solved += 1;
            } else {
                refused += 1;
            }
        }
        assert!(solved > 1000 && refused > 100, "{solved} solved, {refused} refused");
    }

    /// Against nalgebra's LU on random systems of 1 to 4 unknowns: backward-stable elimination
    /// with partial pivoting gives a forward error within a small multiple of cond(A) n eps.
    #[test]
    fn agrees_with_nalgebra_within_the_condition_bound() {
        let mut rng = crate::rng::SplitMix64::new(11);
        let mut u = || 2.0 * rng.next_f64() - 1.0;
        for trial in 0..2000 {
            let n = 1 + trial % 4;
            let a = nalgebra::DMatrix::from_fn(n, n, |_, _| u());
            let b = nalgebra::DVector::from_fn(n, |_, _| u());
            let sv = a.clone().svd(false, false).singular_values;
            let cond = sv.max() / sv.min();
            if !(cond < 1e8) {
                continue;
            }
            let reference = a.clone().lu().solve(&b).expect("well-conditioned");
            let m: Vec<Vec<f64>> = (0..n).map(|i| (0..n).map(|j| a[(i, j)]).chain([b[i]]).collect()).collect();
            let x = solve_finite(m).expect("well-conditioned");
            let err = (nalgebra::DVector::from_vec(x) - &reference).norm() / reference.norm();
            assert!(err <= 16.0 * n as f64 * cond * f64::EPSILON, "n = {n}, cond = {cond:.3e}: relative difference {err:.3e}");
        }
    }
}
