//! Strains: shear/stretch sigma on elements and curvature/twist kappa on Voronoi points.

use super::geometry::compute_geometry;
use super::Rod;
use crate::so3::{inv_rotate_magnitude, theta_over_sin_theta, THETA_SERIES_LIMIT};

/// sigma_k = e_k Q_k t_k - (0, 0, 1) (local frame), after the geometry; leaves Q_k t_k in
/// `rod.local_tangent`.
#[inline(always)]
pub fn compute_shear_stretch_strains(rod: &mut Rod) {
    compute_geometry(rod);
    let n = rod.n;
    let q = &rod.director.m;
    let [tx, ty, tz] = rod.tangents.parts();
    let (tx, ty, tz) = (&tx[..n], &ty[..n], &tz[..n]);
    let e = &rod.dilatation[..n];
    let [qtx, qty, qtz] = rod.local_tangent.parts_mut();
    let [sx, sy, sz] = rod.sigma.parts_mut();
    let (q0, q1, q2, q3, q4, q5, q6, q7, q8) =
        (&q[0][..n], &q[1][..n], &q[2][..n], &q[3][..n], &q[4][..n], &q[5][..n], &q[6][..n], &q[7][..n], &q[8][..n]);
    let (qtx, qty, qtz, sx, sy, sz) = (&mut qtx[..n], &mut qty[..n], &mut qtz[..n], &mut sx[..n], &mut sy[..n], &mut sz[..n]);
    for k in 0..n {
        let a = q0[k] * tx[k] + q1[k] * ty[k] + q2[k] * tz[k];
        let b = q3[k] * tx[k] + q4[k] * ty[k] + q5[k] * tz[k];
        let c = q6[k] * tx[k] + q7[k] * ty[k] + q8[k] * tz[k];
        qtx[k] = a;
        qty[k] = b;
        qtz[k] = c;
        sx[k] = e[k] * a;
        sy[k] = e[k] * b;
        sz[k] = e[k] * c - 1.0;
    }
}

/// kappa_k = inv_rotate(Q_(k+1), Q_k) / D0_k, i.e. Q_(k+1) = exp(-D0 [kappa]x) Q_k
/// (see [`crate::so3::inv_rotate`], which this computes for all Voronoi points at once).
#[inline(always)]
pub fn compute_bending_twist_strains(rod: &mut Rod) {
    let m = rod.n - 1;
    let q = &rod.director.m;
    // Q_k entries a_ij and Q_(k+1) entries b_ij, for k in 0..m.
    let [a00, a01, a02, a10, a11, a12, a20, a21, a22]: [&[f64]; 9] = std::array::from_fn(|i| &q[i][..m]);
    let [b00, b01, b02, b10, b11, b12, b20, b21, b22]: [&[f64]; 9] = std::array::from_fn(|i| &q[i][1..m + 1]);
    let [wx, wy, wz] = rod.kappa.parts_mut();
    let (wx, wy, wz) = (&mut wx[..m], &mut wy[..m], &mut wz[..m]);
    let mag = &mut rod.rotation_scratch[..m];
    // M_ij = d_i(k+1) . d_j(k) = row i of Q_(k+1) . row j of Q_k.
    // w = (M21 - M12, M02 - M20, M10 - M01); y = 1 - cos(theta) = 1 - (trace M - 1) / 2.
    let mut beyond = false;
    for k in 0..m {
        let m21 = b20[k] * a10[k] + b21[k] * a11[k] + b22[k] * a12[k];
        let m12 = b10[k] * a20[k] + b11[k] * a21[k] + b12[k] * a22[k];
        let m02 = b00[k] * a20[k] + b01[k] * a21[k] + b02[k] * a22[k];
        let m20 = b20[k] * a00[k] + b21[k] * a01[k] + b22[k] * a02[k];
        let m10 = b10[k] * a00[k] + b11[k] * a01[k] + b12[k] * a02[k];
        let m01 = b00[k] * a10[k] + b01[k] * a11[k] + b02[k] * a12[k];
        let m00 = b00[k] * a00[k] + b01[k] * a01[k] + b02[k] * a02[k];
        let m11 = b10[k] * a10[k] + b11[k] * a11[k] + b12[k] * a12[k];
        let m22 = b20[k] * a20[k] + b21[k] * a21[k] + b22[k] * a22[k];
        wx[k] = m21 - m12;
        wy[k] = m02 - m20;
        wz[k] = m10 - m01;
        let trace = (m00 + m11 + m22).clamp(-1.0, 3.0);
        let y = 1.0 - (0.5 * trace - 0.5);
        beyond |= y >= THETA_SERIES_LIMIT;
        // -theta / (2 sin theta) by the series; libm below for larger angles (rare).
        mag[k] = -0.5 * theta_over_sin_theta(y);
    }
    if beyond {
        for k in 0..m {
            let m00 = b00[k] * a00[k] + b01[k] * a01[k] + b02[k] * a02[k];
            let m11 = b10[k] * a10[k] + b11[k] * a11[k] + b12[k] * a12[k];
            let m22 = b20[k] * a20[k] + b21[k] * a21[k] + b22[k] * a22[k];
            let trace = (m00 + m11 + m22).clamp(-1.0, 3.0);
            if 1.0 - (0.5 * trace - 0.5) >= THETA_SERIES_LIMIT {
                mag[k] = inv_rotate_magnitude(trace);
            }
        }
    }
    let inv_d0 = &rod.inv_rest_voronoi_lengths[..m];
    for k in 0..m {
        let s = mag[k] * inv_d0[k];
        wx[k] *= s;
        wy[k] *= s;
        wz[k] *= s;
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
