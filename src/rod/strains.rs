//! Strains: shear/stretch sigma on elements and curvature/twist kappa on Voronoi points.

use super::geometry::compute_all_dilatations;
use super::Rod;
use crate::so3::inv_rotate;
use crate::vec3::{matvec, M3, V3};

/// (Q t, sigma) with sigma = e Q t - (0, 0, 1): the tangent in local components and the
/// shear/stretch strain of one element.
#[inline(always)]
pub(crate) fn element_shear_strain(q: &M3, tangent: V3, dilatation: f64) -> (V3, V3) {
    let qt = matvec(q, tangent);
    let e = dilatation;
    (qt, [e * qt[0], e * qt[1], e * qt[2] - 1.0])
}

/// kappa = inv_rotate(Q_next, Q) / D0, i.e. Q_next = exp(-D0 [kappa]x) Q.
#[inline(always)]
pub(crate) fn voronoi_curvature(q_next: &M3, q: &M3, inv_rest_voronoi_length: f64) -> V3 {
    let w = inv_rotate(q_next, q);
    let s = inv_rest_voronoi_length;
    [w[0] * s, w[1] * s, w[2] * s]
}

/// sigma_k for every element; also updates the geometry and leaves Q_k t_k in
/// `rod.local_tangent`.
pub fn compute_shear_stretch_strains(rod: &mut Rod) {
    compute_all_dilatations(rod);
    for k in 0..rod.n {
        let (qt, sigma) = element_shear_strain(&rod.director[k], rod.tangents[k], rod.dilatation[k]);
        rod.local_tangent[k] = qt;
        rod.sigma[k] = sigma;
    }
}

/// kappa_k for every Voronoi point.
pub fn compute_bending_twist_strains(rod: &mut Rod) {
    for k in 0..rod.n - 1 {
        rod.kappa[k] = voronoi_curvature(&rod.director[k + 1], &rod.director[k], rod.inv_rest_voronoi_lengths[k]);
    }
}

#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};
    use crate::so3::exp_neg_skew;
    use crate::vec3::matmul;

    /// Directors turned by a constant local rotation per element give a constant curvature.
    #[test]
    fn constant_twist_gives_constant_kappa() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        let kappa = [0.0, 0.0, 2.0]; // twist, 1/m
        for k in 1..rod.n {
            let d = rod.rest_voronoi_lengths[k - 1];
            let step = exp_neg_skew([kappa[0] * d, kappa[1] * d, kappa[2] * d]);
            rod.director[k] = matmul(&step, &rod.director[k - 1]);
        }
        super::compute_bending_twist_strains(&mut rod);
        for k in &rod.kappa {
            assert!((k[2] - 2.0).abs() < 1e-9 && k[0].abs() < 1e-12 && k[1].abs() < 1e-12, "{k:?}");
        }
    }

    #[test]
    fn shear_strain_of_a_tilted_element() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        // Move the tip sideways along d1 (= +y) without turning the directors: pure shear.
        let l0 = rod.rest_lengths[rod.n - 1];
        rod.position[rod.n][1] += 0.1 * l0;
        super::compute_shear_stretch_strains(&mut rod);
        let s = rod.sigma[rod.n - 1];
        // e Q t = (dx . d1, dx . d2, dx . d3) / l0 = (0.1, 0, 1).
        assert!((s[0] - 0.1).abs() < 1e-12 && s[1].abs() < 1e-12 && s[2].abs() < 1e-12, "{s:?}");
    }
}
