//! Internal loads: stress and couple from the constitutive law, then node forces and element
//! torques (Gazzola et al. 2018, as implemented in PyElastica 0.3.3).
//!
//! The kernels are fused (one pass over elements, one over Voronoi points) but compute exactly
//! the quantities of PyElastica's split: geometry -> strains -> stresses -> loads.

use super::geometry::{element_dilatation_rate, element_geometry, voronoi_dilatation};
use super::strains::{element_shear_strain, voronoi_curvature};
use super::Rod;
use crate::calculus::{trapezoid, two_point_difference};
use crate::vec3::{cross, hadamard, matvec_t, sub};

/// Geometry, dilatations and their rates, sigma, n_k = S_k (sigma_k - sigma0_k) (local), and
/// the node forces F = Delta(Q^T n / e): F_0 = q_0, F_j = q_j - q_(j-1), F_n = -q_(n-1).
pub fn compute_internal_forces(rod: &mut Rod) {
    let n = rod.n;
    let (x, v) = (&rod.position[..n + 1], &rod.velocity[..n + 1]);
    for k in 0..n {
        let g = element_geometry(x[k], x[k + 1], rod.volume_over_pi[k], rod.inv_rest_lengths[k]);
        rod.lengths[k] = g.length;
        rod.tangents[k] = g.tangent;
        rod.radius[k] = g.radius;
        rod.dilatation[k] = g.dilatation;
        rod.dilatation_rate[k] = element_dilatation_rate(x[k], x[k + 1], v[k], v[k + 1], g.inv_length, rod.inv_rest_lengths[k]);

        let q = &rod.director[k];
        let (qt, sigma) = element_shear_strain(q, g.tangent, g.dilatation);
        rod.local_tangent[k] = qt;
        rod.sigma[k] = sigma;
        let stress = hadamard(rod.shear_matrix[k], sub(sigma, rod.rest_sigma[k]));
        rod.internal_stress[k] = stress;
        let qn = matvec_t(q, stress);
        let inv_e = 1.0 / g.dilatation;
        rod.global_stress[k] = [qn[0] * inv_e, qn[1] * inv_e, qn[2] * inv_e];
    }
    for k in 0..n - 1 {
        rod.voronoi_dilatation[k] = voronoi_dilatation(rod.lengths[k], rod.lengths[k + 1], rod.inv_rest_voronoi_lengths[k]);
    }
    two_point_difference(&rod.global_stress, &mut rod.internal_forces);
}

/// Element torques (local):
/// Delta(tau / eps^3) + A[(kappa x tau) D0 / eps^3] + (Q t x n) l0 + (J w / e) x w + (J w / e) (de/dt) / e,
/// with tau_k = B_k (kappa_k - kappa0_k). Runs after [`compute_internal_forces`] (it uses n, e,
/// eps, de/dt and Q t from it).
pub fn compute_internal_torques(rod: &mut Rod) {
    let n = rod.n;
    for k in 0..n - 1 {
        let kappa = voronoi_curvature(&rod.director[k + 1], &rod.director[k], rod.inv_rest_voronoi_lengths[k]);
        rod.kappa[k] = kappa;
        let tau = hadamard(rod.bend_matrix[k], sub(kappa, rod.rest_kappa[k]));
        rod.internal_couple[k] = tau;
        let eps = rod.voronoi_dilatation[k];
        let inv_eps3 = 1.0 / (eps * (eps * eps));
        rod.couple_over_eps3[k] = [tau[0] * inv_eps3, tau[1] * inv_eps3, tau[2] * inv_eps3];
        let kxt = cross(kappa, tau);
        let d0 = rod.rest_voronoi_lengths[k];
        rod.transport_couple[k] = [kxt[0] * d0 * inv_eps3, kxt[1] * d0 * inv_eps3, kxt[2] * d0 * inv_eps3];
    }
    // Delta(tau / eps^3) goes straight into the torques; the other terms are added below.
    two_point_difference(&rod.couple_over_eps3, &mut rod.internal_torques);
    trapezoid(&rod.transport_couple, &mut rod.transport_on_elements);
    for k in 0..n {
        let l0 = rod.rest_lengths[k];
        let sc = cross(rod.local_tangent[k], rod.internal_stress[k]);
        let shear_couple = [sc[0] * l0, sc[1] * l0, sc[2] * l0];
        let w = rod.omega[k];
        let jw = hadamard(rod.inertia[k], w);
        let inv_e = 1.0 / rod.dilatation[k];
        let jw_e = [jw[0] * inv_e, jw[1] * inv_e, jw[2] * inv_e];
        let transport = cross(jw_e, w);
        let de_e = rod.dilatation_rate[k] * inv_e;
        let unsteady = [jw_e[0] * de_e, jw_e[1] * de_e, jw_e[2] * de_e];
        let (c2, c3) = (rod.internal_torques[k], rod.transport_on_elements[k]);
        rod.internal_torques[k] = std::array::from_fn(|i| c2[i] + c3[i] + shear_couple[i] + transport[i] + unsteady[i]);
    }
}

#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};

    #[test]
    fn rest_state_has_zero_internal_loads() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        rod.compute_internal_loads();
        // 1e-14 is added to every length, so the rest strain is -1e-14/l0 ~ -3e-12: loads of
        // order E A 3e-12 ~ 4e-11 N at most.
        for f in &rod.internal_forces {
            assert!(f.iter().all(|x| x.abs() < 1e-10), "{f:?}");
        }
        for t in &rod.internal_torques {
            assert!(t.iter().all(|x| x.abs() < 1e-14), "{t:?}");
        }
    }

    /// Newton's third law: internal forces sum to zero for any state.
    #[test]
    fn internal_forces_are_self_equilibrated() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        for (j, x) in rod.position.iter_mut().enumerate() {
            let s = j as f64;
            x[0] += 1e-3 * (0.7 * s).sin();
            x[1] += 5e-4 * (0.3 * s).cos();
            x[2] *= 1.0 + 1e-3 * (s * 0.1).sin();
        }
        rod.compute_internal_loads();
        for i in 0..3 {
            let s: f64 = rod.internal_forces.iter().map(|f| f[i]).sum();
            let m: f64 = rod.internal_forces.iter().map(|f| f[i].abs()).sum();
            assert!(s.abs() <= 1e-14 * m.max(1e-300), "sum {s} of {m}");
        }
    }
}
