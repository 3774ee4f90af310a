//! Orthogonal initialisation (Saxe, McClelland and Ganguli 2014), as PyTorch's
//! `nn.init.orthogonal_` that Stable-Baselines3 applies with gain sqrt(2) to hidden layers,
//! 0.01 to the action head and 1 to the value head (biases zero).
//!
//! Draw A with i.i.d. N(0, 1) entries, shaped tall (max(r, c) x min(r, c)); take the QR
//! factorisation A = QR with diag(R) > 0 (what PyTorch gets by multiplying Q by sign(diag R));
//! the result is gain * Q, transposed back if the matrix is wide. So a tall matrix has
//! orthonormal columns and a wide one orthonormal rows, each scaled by `gain`.

use super::rng::Rng;
use ndarray::Array2;

/// An orthogonal `rows x cols` matrix times `gain`.
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut Rng) -> Array2<f64> {
    let (tall_r, tall_c) = (rows.max(cols), rows.min(cols));
    let mut a = Array2::from_shape_simple_fn((tall_r, tall_c), || rng.normal());
    // Modified Gram-Schmidt on the columns, done twice ("twice is enough", Giraud et al. 2005)
    // so Q is orthonormal to round-off. Gram-Schmidt yields the QR factor with diag(R) > 0.
    for j in 0..tall_c {
        for _pass in 0..2 {
            for k in 0..j {
                let proj = a.column(k).dot(&a.column(j));
                let qk = a.column(k).to_owned();
                a.column_mut(j).scaled_add(-proj, &qk);
            }
        }
        let norm = a.column(j).dot(&a.column(j)).sqrt();
        a.column_mut(j).mapv_inplace(|v| v / norm);
    }
    a.mapv_inplace(|v| v * gain);
    if rows < cols {
        a.t().to_owned()
    } else {
        a
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn assert_identity(m: &Array2<f64>, scale: f64) {
        for i in 0..m.nrows() {
            for j in 0..m.ncols() {
                let want = if i == j { scale } else { 0.0 };
                assert!((m[[i, j]] - want).abs() < 1e-12, "[{i},{j}] = {}", m[[i, j]]);
            }
        }
    }

    #[test]
    fn tall_has_orthonormal_columns_wide_has_orthonormal_rows() {
        let mut rng = Rng::new(1);
        let g = 2f64.sqrt();
        let tall = orthogonal(64, 4, g, &mut rng);
        assert_eq!(tall.dim(), (64, 4));
        assert_identity(&tall.t().dot(&tall), 2.0);
        let wide = orthogonal(4, 64, g, &mut rng);
        assert_eq!(wide.dim(), (4, 64));
        assert_identity(&wide.dot(&wide.t()), 2.0);
        let square = orthogonal(64, 64, 0.01, &mut rng);
        assert_identity(&square.t().dot(&square), 1e-4);
        assert_identity(&square.dot(&square.t()), 1e-4);
    }

    #[test]
    fn seeded() {
        assert_eq!(orthogonal(5, 3, 1.0, &mut Rng::new(9)), orthogonal(5, 3, 1.0, &mut Rng::new(9)));
        assert_ne!(orthogonal(5, 3, 1.0, &mut Rng::new(9)), orthogonal(5, 3, 1.0, &mut Rng::new(10)));
    }
}
