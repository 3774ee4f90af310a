//! PyElastica's `AnalyticalLinearDamper` with a `damping_constant` c (the thesis' damper).
//!
//! Each step: v_j *= exp(-c dt) and omega_k,i *= exp(-c dt m_e / J_k,ii)^(e_k), with the
//! element mass m_e = rho V_k. Since m_e / J_ii = A0 / I_i = 4 / r0^2 for bending, rotation is
//! damped about 4 / r0^2 ~ 5e4 times faster than translation: for the thesis rod with c = 0.1 the
//! bending rates decay at ~4938 1/s, and c >= 10 suppresses bending altogether.

use crate::rod::Rod;
use crate::vec3::V3;

#[derive(Clone, Debug)]
pub struct AnalyticalLinearDamper {
    translational: f64,
    rotational: Vec<V3>,
}

impl AnalyticalLinearDamper {
    pub fn new(rod: &Rod, damping_constant: f64, dt: f64) -> Self {
        let m = &rod.mass;
        let n = rod.n;
        let mut element_mass: Vec<f64> = (0..n).map(|k| 0.5 * (m[k + 1] + m[k])).collect();
        element_mass[0] += 0.5 * m[0];
        element_mass[n - 1] += 0.5 * m[n];
        let rotational = (0..n)
            .map(|k| {
                let ij = rod.inv_inertia[k];
                std::array::from_fn(|i| (-damping_constant * dt * element_mass[k] * ij[i]).exp())
            })
            .collect();
        Self { translational: (-damping_constant * dt).exp(), rotational }
    }

    /// The per-step velocity factor exp(-c dt).
    pub fn translational_factor(&self) -> f64 {
        self.translational
    }

    #[inline]
    pub fn dampen_rates(&self, rod: &mut Rod) {
        let c = self.translational;
        for v in rod.velocity.iter_mut() {
            v[0] *= c;
            v[1] *= c;
            v[2] *= c;
        }
        for ((w, r), e) in rod.omega.iter_mut().zip(&self.rotational).zip(&rod.dilatation) {
            w[0] *= r[0].powf(*e);
            w[1] *= r[1].powf(*e);
            w[2] *= r[2].powf(*e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rod::RodParams;

    #[test]
    fn bending_decay_rate_of_the_thesis_rod() {
        let rod = Rod::straight(&RodParams::thesis()).unwrap();
        let dt = 1e-4;
        let d = AnalyticalLinearDamper::new(&rod, 0.1, dt);
        // rate = -ln(factor) / dt = c * 4 / r0^2 = 4938.27 1/s (twist: 2 / r0^2).
        let rate = -d.rotational[5][0].ln() / dt;
        assert!((rate - 0.1 * 4.0 / 0.009f64.powi(2)).abs() < 1e-6 * rate, "{rate}");
        let rate3 = -d.rotational[5][2].ln() / dt;
        assert!((rate3 - 0.1 * 2.0 / 0.009f64.powi(2)).abs() < 1e-6 * rate3);
        // The end elements get the same element mass as the others.
        assert!((d.rotational[0][0] - d.rotational[5][0]).abs() < 1e-15);
        assert!((d.translational_factor() - (-1e-5f64).exp()).abs() < 1e-18);
    }
}
