//! Geometry of the current state: element lengths, tangents, radii, dilatations and their rates.

use super::Rod;

/// l_k = |x_(k+1) - x_k| + 1e-14 (PyElastica's guard) ; t_k = (x_(k+1) - x_k) / l_k ;
/// r_k = sqrt(V_k / (pi l_k)) (volume conserved) ; e_k = l_k / l0_k ;
/// eps_k = ((l_k + l_(k+1)) / 2) / D0_k ;
/// de_k/dt = (x_(k+1) - x_k).(v_(k+1) - v_k) / (l_k l0_k), with the numerator expanded as
/// PyElastica does: x_k.v_k + x_(k+1).v_(k+1) - x_k.v_(k+1) - x_(k+1).v_k.
#[inline(always)]
pub fn compute_geometry(rod: &mut Rod) {
    let n = rod.n;
    let [x, y, z] = rod.position.parts();
    let (x, y, z) = (&x[..n + 1], &y[..n + 1], &z[..n + 1]);
    let [vx, vy, vz] = rod.velocity.parts();
    let (vx, vy, vz) = (&vx[..n + 1], &vy[..n + 1], &vz[..n + 1]);
    let (vop, inv_l0) = (&rod.volume_over_pi[..n], &rod.inv_rest_lengths[..n]);
    let [tx, ty, tz] = rod.tangents.parts_mut();
    let (tx, ty, tz) = (&mut tx[..n], &mut ty[..n], &mut tz[..n]);
    let (lengths, radius) = (&mut rod.lengths[..n], &mut rod.radius[..n]);
    let (dilatation, rate) = (&mut rod.dilatation[..n], &mut rod.dilatation_rate[..n]);
    for k in 0..n {
        let (dx, dy, dz) = (x[k + 1] - x[k], y[k + 1] - y[k], z[k + 1] - z[k]);
        let l = (dx * dx + dy * dy + dz * dz).sqrt() + 1e-14;
        let il = 1.0 / l;
        lengths[k] = l;
        tx[k] = dx * il;
        ty[k] = dy * il;
        tz[k] = dz * il;
        radius[k] = (vop[k] * il).sqrt();
        dilatation[k] = l * inv_l0[k];
        let x0v0 = x[k] * vx[k] + y[k] * vy[k] + z[k] * vz[k];
        let x1v1 = x[k + 1] * vx[k + 1] + y[k + 1] * vy[k + 1] + z[k + 1] * vz[k + 1];
        let x0v1 = x[k] * vx[k + 1] + y[k] * vy[k + 1] + z[k] * vz[k + 1];
        let x1v0 = x[k + 1] * vx[k] + y[k + 1] * vy[k] + z[k + 1] * vz[k];
        rate[k] = (x0v0 + x1v1 - x0v1 - x1v0) * il * inv_l0[k];
    }
    let inv_d0 = &rod.inv_rest_voronoi_lengths[..n - 1];
    let eps = &mut rod.voronoi_dilatation[..n - 1];
    for k in 0..n - 1 {
        eps[k] = 0.5 * (lengths[k + 1] + lengths[k]) * inv_d0[k];
    }
}

#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};

    #[test]
    fn uniform_stretch_gives_uniform_dilatation_and_smaller_radius() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        for z in &mut rod.position.z {
            *z *= 1.01;
        }
        super::compute_geometry(&mut rod);
        // Every length carries PyElastica's +1e-14 m guard: a relative offset of 1e-14 / l0 = 3e-12.
        let guard = 1e-14 / rod.rest_lengths[0];
        for k in 0..rod.n {
            assert!((rod.dilatation[k] - 1.01).abs() < 2.0 * guard);
            // Volume conservation: r = r0 / sqrt(e).
            assert!((rod.radius[k] - 0.009 / 1.01f64.sqrt()).abs() < 0.009 * guard);
            assert!((rod.tangents.z[k] - 1.0).abs() < 2.0 * guard && rod.tangents.x[k] == 0.0);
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
            rod.velocity.z[j] = g * rod.position.z[j];
        }
        super::compute_geometry(&mut rod);
        for r in &rod.dilatation_rate {
            assert!((r - g).abs() < 1e-9, "{r}");
        }
    }
}
