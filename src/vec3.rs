//! Tiny fixed-size linear algebra on `[f64; 3]` and row-major `[[f64; 3]; 3]`.
//!
//! The rod kernels use these instead of a general library so that every sum is evaluated in the
//! same order as PyElastica's kernels (index 0, 1, 2), which keeps the two simulators equal to
//! round-off over long runs. Products that feed a sum go through [`Lane::mul_add`], as in the
//! kernels (fused only in the default (fma) build).

use crate::lanes::{cross3, dot3};

/// A 3-vector.
pub type V3 = [f64; 3];
/// A 3x3 matrix, row-major: `m[i][j]` is row i, column j.
pub type M3 = [[f64; 3]; 3];

/// The identity matrix.
pub const IDENTITY: M3 = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

#[inline(always)]
pub fn dot(a: V3, b: V3) -> f64 {
    dot3(a, b)
}

#[inline(always)]
pub fn cross(a: V3, b: V3) -> V3 {
    cross3(a, b)
}

#[inline(always)]
pub fn norm(a: V3) -> f64 {
    dot(a, a).sqrt()
}

#[inline(always)]
pub fn sub(a: V3, b: V3) -> V3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

#[inline(always)]
pub fn add(a: V3, b: V3) -> V3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}

#[inline(always)]
pub fn scale(a: V3, s: f64) -> V3 {
    [a[0] * s, a[1] * s, a[2] * s]
}

/// `Q v`: with the directors as rows of Q, this takes a global vector to local components.
#[inline(always)]
pub fn matvec(q: &M3, v: V3) -> V3 {
    [dot(q[0], v), dot(q[1], v), dot(q[2], v)]
}

/// `Q^T v`: local components back to global ones.
#[inline(always)]
pub fn matvec_t(q: &M3, v: V3) -> V3 {
    [
        dot([q[0][0], q[1][0], q[2][0]], v),
        dot([q[0][1], q[1][1], q[2][1]], v),
        dot([q[0][2], q[1][2], q[2][2]], v),
    ]
}

/// `A B`.
#[inline(always)]
pub fn matmul(a: &M3, b: &M3) -> M3 {
    let mut out = [[0.0; 3]; 3];
    for i in 0..3 {
        for m in 0..3 {
            out[i][m] = dot(a[i], [b[0][m], b[1][m], b[2][m]]);
        }
    }
    out
}

/// `A^T`.
#[inline(always)]
pub fn transpose(a: &M3) -> M3 {
    [
        [a[0][0], a[1][0], a[2][0]],
        [a[0][1], a[1][1], a[2][1]],
        [a[0][2], a[1][2], a[2][2]],
    ]
}

/// Elementwise product of two diagonals stored as vectors (`diag(a) b`).
#[inline(always)]
pub fn hadamard(a: V3, b: V3) -> V3 {
    [a[0] * b[0], a[1] * b[1], a[2] * b[2]]
}

#[inline(always)]
pub fn is_finite(a: V3) -> bool {
    a[0].is_finite() && a[1].is_finite() && a[2].is_finite()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cross_is_right_handed() {
        assert_eq!(cross([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]), [0.0, 0.0, 1.0]);
        assert_eq!(cross([0.0, 0.0, 1.0], [0.0, 1.0, 0.0]), [-1.0, 0.0, 0.0]);
    }

    #[test]
    fn matvec_and_transpose_are_inverse_for_rotations() {
        let c = 0.6_f64;
        let s = 0.8_f64;
        let q: M3 = [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]];
        let v = [0.3, -1.2, 2.0];
        let back = matvec_t(&q, matvec(&q, v));
        for i in 0..3 {
            assert!((back[i] - v[i]).abs() < 1e-15);
        }
        assert_eq!(matvec_t(&q, v), matvec(&transpose(&q), v));
        let qq = matmul(&q, &transpose(&q));
        for i in 0..3 {
            for j in 0..3 {
                assert!((qq[i][j] - IDENTITY[i][j]).abs() < 1e-15);
            }
        }
    }
}
