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
    // Slices of known length let the compiler drop the bounds checks in the loops.
    let (x, v) = (&rod.position[..n + 1], &rod.velocity[..n + 1]);
    let (vop, inv_l0) = (&rod.volume_over_pi[..n], &rod.inv_rest_lengths[..n]);
    let (director, shear, rest_sigma) = (&rod.director[..n], &rod.shear_matrix[..n], &rod.rest_sigma[..n]);
    let (lengths, tangents, radius) = (&mut rod.lengths[..n], &mut rod.tangents[..n], &mut rod.radius[..n]);
    let (dilatation, rate) = (&mut rod.dilatation[..n], &mut rod.dilatation_rate[..n]);
    let (local_tangent, sigma_out) = (&mut rod.local_tangent[..n], &mut rod.sigma[..n]);
    let (stress_out, global_stress) = (&mut rod.internal_stress[..n], &mut rod.global_stress[..n]);
    for k in 0..n {
        let g = element_geometry(x[k], x[k + 1], vop[k], inv_l0[k]);
        lengths[k] = g.length;
        tangents[k] = g.tangent;
        radius[k] = g.radius;
        dilatation[k] = g.dilatation;
        rate[k] = element_dilatation_rate(x[k], x[k + 1], v[k], v[k + 1], g.inv_length, inv_l0[k]);

        let q = &director[k];
        let (qt, sigma) = element_shear_strain(q, g.tangent, g.dilatation);
        local_tangent[k] = qt;
        sigma_out[k] = sigma;
        let stress = hadamard(shear[k], sub(sigma, rest_sigma[k]));
        stress_out[k] = stress;
        let qn = matvec_t(q, stress);
        let inv_e = 1.0 / g.dilatation;
        global_stress[k] = [qn[0] * inv_e, qn[1] * inv_e, qn[2] * inv_e];
    }
    let (inv_d0, eps) = (&rod.inv_rest_voronoi_lengths[..n - 1], &mut rod.voronoi_dilatation[..n - 1]);
    for k in 0..n - 1 {
        eps[k] = voronoi_dilatation(lengths[k], lengths[k + 1], inv_d0[k]);
    }
    two_point_difference(&rod.global_stress, &mut rod.internal_forces);
}

/// Element torques (local):
/// Delta(tau / eps^3) + A[(kappa x tau) D0 / eps^3] + (Q t x n) l0 + (J w / e) x w + (J w / e) (de/dt) / e,
/// with tau_k = B_k (kappa_k - kappa0_k). Runs after [`compute_internal_forces`] (it uses n, e,
/// eps, de/dt and Q t from it).
pub fn compute_internal_torques(rod: &mut Rod) {
    let n = rod.n;
    let m = n - 1;
    let director = &rod.director[..n];
    let (inv_d0, d0, eps_all) = (&rod.inv_rest_voronoi_lengths[..m], &rod.rest_voronoi_lengths[..m], &rod.voronoi_dilatation[..m]);
    let (bend, rest_kappa) = (&rod.bend_matrix[..m], &rod.rest_kappa[..m]);
    let (kappa_out, couple_out) = (&mut rod.kappa[..m], &mut rod.internal_couple[..m]);
    let (a_out, b_out) = (&mut rod.couple_over_eps3[..m], &mut rod.transport_couple[..m]);
    for k in 0..m {
        let kappa = voronoi_curvature(&director[k + 1], &director[k], inv_d0[k]);
        kappa_out[k] = kappa;
        let tau = hadamard(bend[k], sub(kappa, rest_kappa[k]));
        couple_out[k] = tau;
        let eps = eps_all[k];
        let inv_eps3 = 1.0 / (eps * (eps * eps));
        a_out[k] = [tau[0] * inv_eps3, tau[1] * inv_eps3, tau[2] * inv_eps3];
        let kxt = cross(kappa, tau);
        let d = d0[k];
        b_out[k] = [kxt[0] * d * inv_eps3, kxt[1] * d * inv_eps3, kxt[2] * d * inv_eps3];
    }
    // Delta(tau / eps^3) goes straight into the torques; the other terms are added below.
    two_point_difference(&rod.couple_over_eps3, &mut rod.internal_torques);
    trapezoid(&rod.transport_couple, &mut rod.transport_on_elements);
    let (l0, qt, stress) = (&rod.rest_lengths[..n], &rod.local_tangent[..n], &rod.internal_stress[..n]);
    let (omega, inertia, e_all, de_all) = (&rod.omega[..n], &rod.inertia[..n], &rod.dilatation[..n], &rod.dilatation_rate[..n]);
    let (torques, c3_all) = (&mut rod.internal_torques[..n], &rod.transport_on_elements[..n]);
    for k in 0..n {
        let sc = cross(qt[k], stress[k]);
        let l = l0[k];
        let shear_couple = [sc[0] * l, sc[1] * l, sc[2] * l];
        let w = omega[k];
        let jw = hadamard(inertia[k], w);
        let inv_e = 1.0 / e_all[k];
        let jw_e = [jw[0] * inv_e, jw[1] * inv_e, jw[2] * inv_e];
        let transport = cross(jw_e, w);
        let de_e = de_all[k] * inv_e;
        let unsteady = [jw_e[0] * de_e, jw_e[1] * de_e, jw_e[2] * de_e];
        let (c2, c3) = (torques[k], c3_all[k]);
        torques[k] = std::array::from_fn(|i| c2[i] + c3[i] + shear_couple[i] + transport[i] + unsteady[i]);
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
