//! Energies of a rod state (PyElastica's definitions).

use super::strains::{compute_bending_twist_strains, compute_shear_stretch_strains};
use super::Rod;
use crate::vec3::{dot, hadamard, sub};

/// The four energies of a state (J).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Energies {
    /// sum_j m_j |v_j|^2 / 2.
    pub translational: f64,
    /// sum_k w_k . (J_k w_k / e_k) / 2.
    pub rotational: f64,
    /// sum_k (kappa - kappa0) . B (kappa - kappa0) D0_k / 2.
    pub bending: f64,
    /// sum_k (sigma - sigma0) . S (sigma - sigma0) l0_k / 2.
    pub shear: f64,
}

impl Energies {
    /// The sum of the terms.
    pub fn total(&self) -> f64 {
        self.translational + self.rotational + self.bending + self.shear
    }
}

impl Rod {
    /// Energies of the current state (recomputes the strains from the state).
    pub fn energies(&mut self) -> Energies {
        compute_shear_stretch_strains(self);
        compute_bending_twist_strains(self);
        let translational = 0.5 * (0..=self.n).map(|j| self.mass[j] * dot(self.velocity.get(j), self.velocity.get(j))).sum::<f64>();
        let rotational = 0.5
            * (0..self.n)
                .map(|k| {
                    let w = self.omega.get(k);
                    let jw = hadamard(self.inertia.get(k), w);
                    let e = self.dilatation[k];
                    dot(w, [jw[0] / e, jw[1] / e, jw[2] / e])
                })
                .sum::<f64>();
        let bending = 0.5
            * (0..self.n - 1)
                .map(|k| {
                    let dk = sub(self.kappa.get(k), self.rest_kappa.get(k));
                    dot(dk, hadamard(self.bend_matrix.get(k), dk)) * self.rest_voronoi_lengths[k]
                })
                .sum::<f64>();
        let shear = 0.5
            * (0..self.n)
                .map(|k| {
                    let ds = sub(self.sigma.get(k), self.rest_sigma.get(k));
                    dot(ds, hadamard(self.shear_matrix.get(k), ds)) * self.rest_lengths[k]
                })
                .sum::<f64>();
        Energies { translational, rotational, bending, shear }
    }

    /// Total linear momentum sum_j m_j v_j (global).
    pub fn linear_momentum(&self) -> [f64; 3] {
        let mut p = [0.0; 3];
        for j in 0..=self.n {
            let v = self.velocity.get(j);
            for i in 0..3 {
                p[i] += self.mass[j] * v[i];
            }
        }
        p
    }
}

#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};

    #[test]
    fn uniform_stretch_energy_is_ea_eps2_l_over_2() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        let eps = 1e-3;
        for z in &mut rod.position.z {
            *z *= 1.0 + eps;
        }
        let e = rod.energies();
        let ea = rod.shear_matrix.z[0];
        let expect = 0.5 * ea * eps * eps * 0.1;
        assert!((e.shear - expect).abs() < 1e-6 * expect, "{} vs {}", e.shear, expect);
        assert_eq!(e.bending, 0.0);
        assert_eq!(e.translational, 0.0);
    }

    #[test]
    fn rigid_translation_kinetic_energy() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        rod.velocity.fill([0.0, 2.0, 0.0]);
        let e = rod.energies();
        let m = rod.total_mass();
        assert!((e.translational - 0.5 * m * 4.0).abs() < 1e-15);
        let p = rod.linear_momentum();
        assert!((p[1] - 2.0 * m).abs() < 1e-15);
    }
}
