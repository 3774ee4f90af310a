//! Geometry of the current state: element lengths, tangents, radii and the dilatations.

use super::Rod;
use crate::vec3::{dot, sub, V3};

/// Geometry of one element from its end nodes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct ElementGeometry {
    /// l = |x1 - x0| + 1e-14 (PyElastica's guard against zero length).
    pub length: f64,
    pub inv_length: f64,
    /// t = (x1 - x0) / l.
    pub tangent: V3,
    /// r = sqrt(V / (pi l)): the volume is conserved.
    pub radius: f64,
    /// e = l / l0.
    pub dilatation: f64,
}

#[inline(always)]
pub(crate) fn element_geometry(x0: V3, x1: V3, volume_over_pi: f64, inv_rest_length: f64) -> ElementGeometry {
    let d = sub(x1, x0);
    let length = dot(d, d).sqrt() + 1e-14;
    let inv_length = 1.0 / length;
    ElementGeometry {
        length,
        inv_length,
        tangent: [d[0] * inv_length, d[1] * inv_length, d[2] * inv_length],
        radius: (volume_over_pi * inv_length).sqrt(),
        dilatation: length * inv_rest_length,
    }
}

/// de/dt = (x1 - x0).(v1 - v0) / (l l0), with the numerator expanded as PyElastica does:
/// x0.v0 + x1.v1 - x0.v1 - x1.v0.
#[inline(always)]
pub(crate) fn element_dilatation_rate(x0: V3, x1: V3, v0: V3, v1: V3, inv_length: f64, inv_rest_length: f64) -> f64 {
    (dot(x0, v0) + dot(x1, v1) - dot(x0, v1) - dot(x1, v0)) * inv_length * inv_rest_length
}

/// eps = ((l_k + l_(k+1)) / 2) / D0_k.
#[inline(always)]
pub(crate) fn voronoi_dilatation(l: f64, l_next: f64, inv_rest_voronoi_length: f64) -> f64 {
    0.5 * (l_next + l) * inv_rest_voronoi_length
}

/// Lengths, tangents, radii, dilatations and Voronoi dilatations of the current positions.
pub fn compute_all_dilatations(rod: &mut Rod) {
    let n = rod.n;
    for k in 0..n {
        let g = element_geometry(rod.position[k], rod.position[k + 1], rod.volume_over_pi[k], rod.inv_rest_lengths[k]);
        rod.lengths[k] = g.length;
        rod.tangents[k] = g.tangent;
        rod.radius[k] = g.radius;
        rod.dilatation[k] = g.dilatation;
    }
    for k in 0..n - 1 {
        rod.voronoi_dilatation[k] = voronoi_dilatation(rod.lengths[k], rod.lengths[k + 1], rod.inv_rest_voronoi_lengths[k]);
    }
}

/// de_k/dt for every element (needs the lengths of the current positions).
pub fn compute_dilatation_rate(rod: &mut Rod) {
    let (x, v) = (&rod.position, &rod.velocity);
    for k in 0..rod.n {
        rod.dilatation_rate[k] =
            element_dilatation_rate(x[k], x[k + 1], v[k], v[k + 1], 1.0 / rod.lengths[k], rod.inv_rest_lengths[k]);
    }
}
#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};

    #[test]
    fn uniform_stretch_gives_uniform_dilatation_and_smaller_radius() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        for x in &mut rod.position {
            x[2] *= 1.01;
        }
        super::compute_all_dilatations(&mut rod);
        // Every length carries PyElastica's +1e-14 m guard: a relative offset of 1e-14 / l0 = 3e-12.
        let guard = 1e-14 / rod.rest_lengths[0];
        for k in 0..rod.n {
            assert!((rod.dilatation[k] - 1.01).abs() < 2.0 * guard);
            // Volume conservation: r = r0 / sqrt(e).
            assert!((rod.radius[k] - 0.009 / 1.01f64.sqrt()).abs() < 0.009 * guard);
            assert!((rod.tangents[k][2] - 1.0).abs() < 2.0 * guard && rod.tangents[k][0] == 0.0);
        }
        for eps in &rod.voronoi_dilatation {
            assert!((eps - 1.01).abs() < 2.0 * guard);
        }
    }

    #[test]
    fn dilatation_rate_of_a_uniform_stretching_motion() {
        // x_j(t) = (1 + g t) x_j(0): de/dt = g at t = 0.
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        let g = 0.3;
        for j in 0..=rod.n {
            rod.velocity[j] = [0.0, 0.0, g * rod.position[j][2]];
        }
        super::compute_all_dilatations(&mut rod);
        super::compute_dilatation_rate(&mut rod);
        for r in &rod.dilatation_rate {
            assert!((r - g).abs() < 1e-9, "{r}");
        }
    }
}
