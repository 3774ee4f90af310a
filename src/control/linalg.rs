//! Small dense linear solves for the controllers (3 or 4 unknowns).

/// Solves the n x (n+1) augmented system [A | b] by Gaussian elimination with partial pivoting;
/// None when a pivot is below 1e-300 (singular to working precision). The solution may hold
/// non-finite values when A is badly conditioned: callers decide what to do with them.
pub fn solve_augmented(mut m: Vec<Vec<f64>>) -> Option<Vec<f64>> {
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
}
