//! Geometry of the current state: element lengths, tangents, radii and the dilatations.

use super::Rod;
use crate::vec3::{dot, sub};
use std::f64::consts::PI;

/// l_k = |x_(k+1) - x_k| + 1e-14 ; t_k = (x_(k+1) - x_k) / l_k ; r_k = sqrt(V_k / l_k / pi)
/// (the radius keeps each element's volume constant);
/// e_k = l_k / l0_k ; eps_k = ((l_k + l_(k+1)) / 2) / D0_k.
pub fn compute_all_dilatations(rod: &mut Rod) {
    let n = rod.n;
    for k in 0..n {
        let d = sub(rod.position[k + 1], rod.position[k]);
        let l = dot(d, d).sqrt() + 1e-14;
        rod.lengths[k] = l;
        rod.tangents[k] = [d[0] / l, d[1] / l, d[2] / l];
        rod.radius[k] = (rod.volume[k] / l / PI).sqrt();
        rod.dilatation[k] = l / rod.rest_lengths[k];
    }
    for k in 0..n - 1 {
        let voronoi_length = 0.5 * (rod.lengths[k + 1] + rod.lengths[k]);
        rod.voronoi_dilatation[k] = voronoi_length / rod.rest_voronoi_lengths[k];
    }
}

/// de_k/dt = (x_(k+1) - x_k).(v_(k+1) - v_k) / (l_k l0_k), expanded as PyElastica does:
/// (x_k.v_k + x_(k+1).v_(k+1) - x_k.v_(k+1) - x_(k+1).v_k) / l_k / l0_k.
pub fn compute_dilatation_rate(rod: &mut Rod) {
    let (x, v) = (&rod.position, &rod.velocity);
    for k in 0..rod.n {
        let num = dot(x[k], v[k]) + dot(x[k + 1], v[k + 1]) - dot(x[k], v[k + 1]) - dot(x[k + 1], v[k]);
        rod.dilatation_rate[k] = num / rod.lengths[k] / rod.rest_lengths[k];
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
