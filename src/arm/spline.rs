//! The cubic interpolating spline with not-a-knot ends (SciPy's `make_interp_spline(x, y)`,
//! k = 3, the default boundary condition): the muscle torque profile of the Elastica arm.
//!
//! With second derivatives M_i at the knots x_i (h_i = x_(i+1) - x_i), the piece on
//! [x_i, x_(i+1)] is
//!   S(s) = M_i (x_(i+1) - s)^3 / (6 h_i) + M_(i+1) (s - x_i)^3 / (6 h_i)
//!        + (y_i / h_i - M_i h_i / 6) (x_(i+1) - s) + (y_(i+1) / h_i - M_(i+1) h_i / 6) (s - x_i),
//! continuity of S' at the interior knots gives
//!   h_(i-1) M_(i-1) + 2 (h_(i-1) + h_i) M_i + h_i M_(i+1) = 6 (D_i - D_(i-1)),  D_i = (y_(i+1) - y_i) / h_i,
//! and "not a knot" asks S''' continuous at x_1 and x_(m-2):
//!   (M_1 - M_0) / h_0 = (M_2 - M_1) / h_1, and the same at the other end.
//! With four points that makes S the one cubic through them. Outside [x_0, x_(m-1)] S
//! continues its end piece (SciPy's `extrapolate=True`).

/// A not-a-knot cubic spline through (x_i, y_i), i = 0..m, m >= 4.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    x: Vec<f64>,
    y: Vec<f64>,
    /// Second derivatives at the knots.
    m: Vec<f64>,
}

impl CubicSpline {
    /// The spline through the points; None unless m >= 4, x strictly increasing and every
    /// value finite (the system is then diagonally dominant apart from its two end rows, and
    /// solved by Gaussian elimination with partial pivoting).
    pub fn not_a_knot(x: &[f64], y: &[f64]) -> Option<Self> {
        let n = x.len();
        if n < 4 || y.len() != n || !x.iter().chain(y).all(|v| v.is_finite()) || x.windows(2).any(|w| !(w[1] > w[0])) {
            return None;
        }
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let d: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        // The augmented system [A | b], one row per knot.
        let mut rows = vec![vec![0.0; n + 1]; n];
        rows[0][0] = -h[1];
        rows[0][1] = h[0] + h[1];
        rows[0][2] = -h[0];
        for i in 1..n - 1 {
            rows[i][i - 1] = h[i - 1];
            rows[i][i] = 2.0 * (h[i - 1] + h[i]);
            rows[i][i + 1] = h[i];
            rows[i][n] = 6.0 * (d[i] - d[i - 1]);
        }
        let (a, b) = (h[n - 3], h[n - 2]);
        rows[n - 1][n - 3] = -b;
        rows[n - 1][n - 2] = a + b;
        rows[n - 1][n - 1] = -a;
        let m = crate::lattice::local_fit::solve_finite(rows)?;
        Some(Self { x: x.to_vec(), y: y.to_vec(), m })
    }

    /// S(s), any finite s (the end pieces continue outside the knots).
    pub fn eval(&self, s: f64) -> f64 {
        let last = self.x.len() - 2;
        // The piece: the last i with x_i <= s, clamped to the first and last pieces.
        let i = self.x[1..=last].partition_point(|&xi| xi <= s);
        let (x0, x1) = (self.x[i], self.x[i + 1]);
        let h = x1 - x0;
        let (a, b) = (x1 - s, s - x0);
        let (m0, m1) = (self.m[i], self.m[i + 1]);
        m0 * a * a * a / (6.0 * h) + m1 * b * b * b / (6.0 * h) + (self.y[i] / h - m0 * h / 6.0) * a + (self.y[i + 1] / h - m1 * h / 6.0) * b
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn linspace(a: f64, b: f64, n: usize) -> Vec<f64> {
        (0..n).map(|i| a + (b - a) * i as f64 / (n - 1) as f64).collect()
    }

    #[test]
    fn reproduces_every_cubic_exactly_and_interpolates() {
        // Not-a-knot splines reproduce cubics (the end conditions hold for any cubic), so the
        // spline of p equals p everywhere, also extrapolated; error ~ round-off of the solve.
        let p = |s: f64| 0.3 - 1.2 * s + 0.7 * s * s - 0.05 * s * s * s;
        for n in [4, 5, 8, 12] {
            let x = linspace(0.0, 10.0, n);
            let y: Vec<f64> = x.iter().map(|&s| p(s)).collect();
            let sp = CubicSpline::not_a_knot(&x, &y).unwrap();
            for k in 0..=120 {
                let s = -1.0 + 12.0 * k as f64 / 120.0;
                assert!((sp.eval(s) - p(s)).abs() < 1e-11, "n {n} s {s}: {} vs {}", sp.eval(s), p(s));
            }
            for (xi, yi) in x.iter().zip(&y) {
                assert!((sp.eval(*xi) - yi).abs() < 1e-12);
            }
        }
    }

    #[test]
    fn is_c1_at_every_knot_and_one_cubic_over_the_first_and_last_two_intervals() {
        let x = linspace(0.0, 1.0, 8);
        let y = [0.0, 0.4, -0.9, 0.2, 1.0, -0.3, 0.6, 0.0];
        let sp = CubicSpline::not_a_knot(&x, &y).unwrap();
        // The slope of piece i at s, and its (constant) third derivative, from the piece formula.
        let slope = |i: usize, s: f64| {
            let h = x[i + 1] - x[i];
            let (a, b) = (x[i + 1] - s, s - x[i]);
            -sp.m[i] * a * a / (2.0 * h) + sp.m[i + 1] * b * b / (2.0 * h) - (y[i] / h - sp.m[i] * h / 6.0) + (y[i + 1] / h - sp.m[i + 1] * h / 6.0)
        };
        let third = |i: usize| (sp.m[i + 1] - sp.m[i]) / (x[i + 1] - x[i]);
        for i in 1..7 {
            assert!((slope(i - 1, x[i]) - slope(i, x[i])).abs() < 1e-12, "the slope jumps at knot {i}");
        }
        assert!((third(0) - third(1)).abs() < 1e-10 * third(0).abs(), "not a knot at x_1");
        assert!((third(5) - third(6)).abs() < 1e-10 * third(6).abs(), "not a knot at x_6");
        // ... and the third derivative does jump at a knot in between (a spline, not one cubic).
        assert!((third(2) - third(3)).abs() > 1.0);
    }

    #[test]
    fn refuses_too_few_or_unordered_or_non_finite_points() {
        assert!(CubicSpline::not_a_knot(&[0.0, 1.0, 2.0], &[0.0; 3]).is_none());
        assert!(CubicSpline::not_a_knot(&[0.0, 2.0, 1.0, 3.0], &[0.0; 4]).is_none());
        assert!(CubicSpline::not_a_knot(&[0.0, 1.0, 2.0, 3.0], &[0.0, f64::NAN, 0.0, 0.0]).is_none());
        assert!(CubicSpline::not_a_knot(&[0.0, 1.0, 2.0, 3.0], &[0.0; 3]).is_none());
    }
}
