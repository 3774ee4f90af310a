//! Strains: shear/stretch sigma on elements and curvature/twist kappa on Voronoi points.

use super::geometry::compute_geometry;
use super::Rod;
use crate::lanes::{dot3, Lane};
use crate::so3::{inv_rotate_magnitude, theta_over_sin_theta, THETA_SERIES_LIMIT};

/// (Q t, sigma) with sigma = e Q t - (0, 0, 1) (local frame); `q` row-major.
#[inline(always)]
pub fn shear_stretch_strain<L: Lane>(q: &[L; 9], t: [L; 3], e: L) -> ([L; 3], [L; 3]) {
    let a = dot3([q[0], q[1], q[2]], t);
    let b = dot3([q[3], q[4], q[5]], t);
    let c = dot3([q[6], q[7], q[8]], t);
    ([a, b, c], [e * a, e * b, e.mul_sub(c, L::splat(1.0))])
}

/// kappa = inv_rotate(Q_(k+1), Q_k) / D0_k, i.e. Q_(k+1) = exp(-D0 \[kappa\]x) Q_k (see
/// [`crate::so3::inv_rotate`]); `a` = Q_k and `b` = Q_(k+1), row-major.
///
/// With M = Q_(k+1) Q_k^T (M_ij = row i of Q_(k+1) . row j of Q_k): w = (M21 - M12, M02 - M20,
/// M10 - M01), y = 1 - cos(theta) = 1 - (trace M - 1) / 2 and kappa = -w theta / (2 sin theta) / D0,
/// theta / sin(theta) by its series in y, or by libm beyond the series' range (rare).
#[inline(always)]
pub fn curvature<L: Lane>(a: &[L; 9], b: &[L; 9], inv_d0: L) -> [L; 3] {
    let m21 = row(b, 2, a, 1);
    let m12 = row(b, 1, a, 2);
    let m02 = row(b, 0, a, 2);
    let m20 = row(b, 2, a, 0);
    let m10 = row(b, 1, a, 0);
    let m01 = row(b, 0, a, 1);
    let (m00, m11, m22) = (row(b, 0, a, 0), row(b, 1, a, 1), row(b, 2, a, 2));
    let w = [m21 - m12, m02 - m20, m10 - m01];
    let trace = Lane::clamp(m00 + m11 + m22, -1.0, 3.0);
    let half = L::splat(0.5);
    let y = L::splat(1.0) - half.mul_sub(trace, half);
    let magnitude = if y.any_ge(THETA_SERIES_LIMIT) {
        y.zip_map(trace, |y, tr| if y >= THETA_SERIES_LIMIT { inv_rotate_magnitude(tr) } else { -0.5 * theta_over_sin_theta(y) })
    } else {
        L::splat(-0.5) * theta_over_sin_theta(y)
    };
    let s = magnitude * inv_d0;
    [w[0] * s, w[1] * s, w[2] * s]
}

/// Row i of `m` dotted with row j of `o`.
#[inline(always)]
fn row<L: Lane>(m: &[L; 9], i: usize, o: &[L; 9], j: usize) -> L {
    dot3([m[3 * i], m[3 * i + 1], m[3 * i + 2]], [o[3 * j], o[3 * j + 1], o[3 * j + 2]])
}

/// The rows of a director matrix as a `[f64; 9]`.
#[inline(always)]
pub(crate) fn director_entries(rod: &Rod, k: usize) -> [f64; 9] {
    std::array::from_fn(|i| rod.director.m[i][k])
}

/// sigma_k for every element, after the geometry; leaves Q_k t_k in `rod.local_tangent`.
pub fn compute_shear_stretch_strains(rod: &mut Rod) {
    compute_geometry(rod);
    for k in 0..rod.n {
        let (qt, sigma) = shear_stretch_strain(&director_entries(rod, k), rod.tangents.get(k), rod.dilatation[k]);
        rod.local_tangent.set(k, qt);
        rod.sigma.set(k, sigma);
    }
}

/// kappa_k for every Voronoi point.
pub fn compute_bending_twist_strains(rod: &mut Rod) {
    for k in 0..rod.n - 1 {
        let kappa = curvature(&director_entries(rod, k), &director_entries(rod, k + 1), rod.inv_rest_voronoi_lengths[k]);
        rod.kappa.set(k, kappa);
    }
}

#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};
    use crate::so3::{exp_neg_skew, inv_rotate};
    use crate::vec3::matmul;

    /// Directors turned by a constant local rotation per element give a constant curvature;
    /// the batched kernel equals the scalar map `inv_rotate` to round-off, on both branches.
    #[test]
    fn constant_curvature_and_twist() {
        for kappa in [[0.0, 0.0, 2.0], [30.0, -10.0, 5.0], [60.0, -10.0, 5.0], [0.3, 0.1, 0.0]] {
            let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
            for k in 1..rod.n {
                let d = rod.rest_voronoi_lengths[k - 1];
                let step = exp_neg_skew([kappa[0] * d, kappa[1] * d, kappa[2] * d]);
                let q = matmul(&step, &rod.director.get(k - 1));
                rod.director.set(k, q);
            }
            super::compute_bending_twist_strains(&mut rod);
            for k in 0..rod.n - 1 {
                let got = rod.kappa.get(k);
                let scalar = inv_rotate(&rod.director.get(k + 1), &rod.director.get(k));
                for i in 0..3 {
                    // exp_neg_skew's 1e-14 guard shortens the angle by 1e-14 rad: 1e-14 / D0 = 3e-12 1/m.
                    assert!((got[i] - kappa[i]).abs() < 1e-9, "{got:?} vs {kappa:?}");
                    let s = scalar[i] / rod.rest_voronoi_lengths[k];
                    assert!((got[i] - s).abs() <= 1e-12 * (1.0 + s.abs()), "{got:?} vs {s}");
                }
            }
        }
    }

    #[test]
    fn shear_strain_of_a_tilted_element() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        // Move the tip sideways along d1 (= +y) without turning the directors: pure shear.
        let l0 = rod.rest_lengths[rod.n - 1];
        rod.position.y[rod.n] += 0.1 * l0;
        super::compute_shear_stretch_strains(&mut rod);
        let s = rod.sigma.get(rod.n - 1);
        // e Q t = (dx . d1, dx . d2, dx . d3) / l0 = (0.1, 0, 1).
        assert!((s[0] - 0.1).abs() < 1e-12 && s[1].abs() < 1e-12 && s[2].abs() < 1e-12, "{s:?}");
    }
}
