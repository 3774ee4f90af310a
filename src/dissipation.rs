//! The rod's internal viscous dissipation of PyElastica 0.1-0.2 (`CosseratRod.straight_rod(...,
//! nu, ...)`, removed in 0.3), which the Elastica RL benchmark's original code ran on; a
//! [`Forcing`], added with [`crate::Simulation::add_forcing`].
//!
//! On element k with length l_k, velocity v_k = (v_k + v_(k+1)) / 2 of its nodes and angular
//! velocity omega_k (local frame):
//!   f_k = nu l_k v_k  (global),  tau_k = nu l_k omega_k  (local),
//! the forces spread to the nodes by the quadrature (node j takes (f_(j-1) + f_j) / 2, an end
//! node half its element's), and both subtracted from the loads. PyElastica subtracts them from
//! the internal forces and torques, softrod from the external ones: the sums are the same up to
//! round-off (the acceleration adds both, and both torques are multiplied by the dilatation).

use crate::error::ConfigError;
use crate::forcing::Forcing;
use crate::rod::Rod;

/// Viscous dissipation with constant nu (kg/(m s): force per length per velocity).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ViscousDissipation {
    nu: f64,
}

impl ViscousDissipation {
    /// nu finite and >= 0.
    pub fn new(nu: f64) -> Result<Self, ConfigError> {
        if !(nu.is_finite() && nu >= 0.0) {
            return Err(ConfigError::new("dissipation.nu", nu, "a finite number >= 0 (kg/(m s))"));
        }
        Ok(Self { nu })
    }
}

impl Forcing for ViscousDissipation {
    fn apply(&self, rod: &mut Rod, _time: f64) {
        let n = rod.n;
        let (v, f) = (&rod.velocity, &mut rod.external_forces);
        let mut previous = [0.0; 3];
        for k in 0..=n {
            // The element's damping force (zero past the ends), then the node's share.
            let here = if k < n {
                let c = self.nu * rod.lengths[k];
                [c * (0.5 * (v.x[k + 1] + v.x[k])), c * (0.5 * (v.y[k + 1] + v.y[k])), c * (0.5 * (v.z[k + 1] + v.z[k]))]
            } else {
                [0.0; 3]
            };
            f.x[k] -= 0.5 * (previous[0] + here[0]);
            f.y[k] -= 0.5 * (previous[1] + here[1]);
            f.z[k] -= 0.5 * (previous[2] + here[2]);
            previous = here;
        }
        let (w, t) = (&rod.omega, &mut rod.external_torques);
        for k in 0..n {
            let c = self.nu * rod.lengths[k];
            t.x[k] -= c * w.x[k];
            t.y[k] -= c * w.y[k];
            t.z[k] -= c * w.z[k];
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rod::RodParams;

    #[test]
    fn a_rigid_translation_loses_nu_l_v_in_all() {
        // Every node at velocity u: the total force is -nu (sum l_k) u = -nu L u, and no torque.
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        let u = [0.3, -0.2, 0.1];
        for j in 0..=rod.n {
            rod.velocity.set(j, u);
        }
        ViscousDissipation::new(2.0).unwrap().apply(&mut rod, 0.0);
        let l: f64 = rod.lengths.iter().sum();
        for (i, comp) in rod.external_forces.parts().iter().enumerate() {
            let total: f64 = comp.iter().sum();
            assert!((total + 2.0 * l * u[i]).abs() < 1e-15, "{total}");
        }
        // The end nodes take half an element's share.
        assert!((rod.external_forces.x[0] - 0.5 * rod.external_forces.x[1]).abs() < 1e-15);
        assert!(rod.external_torques.parts().iter().all(|c| c.iter().all(|t| *t == 0.0)));
    }

    #[test]
    fn spin_is_damped_per_element_and_bad_nu_is_refused() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        rod.omega.set(3, [1.0, 0.0, -2.0]);
        ViscousDissipation::new(5.0).unwrap().apply(&mut rod, 0.0);
        assert_eq!(rod.external_torques.get(3), [-5.0 * rod.lengths[3], 0.0, 10.0 * rod.lengths[3]]);
        for nu in [-1.0, f64::NAN, f64::INFINITY] {
            assert!(ViscousDissipation::new(nu).unwrap_err().to_string().contains("dissipation.nu"));
        }
    }
}
