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
    /// exp(-c dt m_e / J_ii) per element and axis.
    rotational: Vec<V3>,
    /// ln of `rotational` (= -c dt m_e / J_ii), for the power with the dilatation.
    log_rotational: Vec<V3>,
}

/// r^e from r and ln r, for e near 1: r^e = r exp((e - 1) ln r), with a 6-term series for the
/// exponential when |(e - 1) ln r| < 1e-3 (first omitted term < 2e-21 relative).
#[inline(always)]
fn pow_near_one(r: f64, ln_r: f64, e: f64) -> f64 {
    let d = (e - 1.0) * ln_r;
    if d.abs() < 1e-3 {
        r * (1.0 + d * (1.0 + d / 2.0 * (1.0 + d / 3.0 * (1.0 + d / 4.0 * (1.0 + d / 5.0)))))
    } else {
        (e * ln_r).exp()
    }
}

impl AnalyticalLinearDamper {
    pub fn new(rod: &Rod, damping_constant: f64, dt: f64) -> Self {
        let m = &rod.mass;
        let n = rod.n;
        let mut element_mass: Vec<f64> = (0..n).map(|k| 0.5 * (m[k + 1] + m[k])).collect();
        element_mass[0] += 0.5 * m[0];
        element_mass[n - 1] += 0.5 * m[n];
        let log_rotational: Vec<V3> = (0..n)
            .map(|k| {
                let ij = rod.inv_inertia[k];
                std::array::from_fn(|i| -damping_constant * dt * element_mass[k] * ij[i])
            })
            .collect();
        let rotational = log_rotational.iter().map(|l| [l[0].exp(), l[1].exp(), l[2].exp()]).collect();
        Self { translational: (-damping_constant * dt).exp(), rotational, log_rotational }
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
        for (((w, r), l), &e) in rod.omega.iter_mut().zip(&self.rotational).zip(&self.log_rotational).zip(&rod.dilatation) {
            // omega_i *= r_i^e (PyElastica: np.power). Bending axes share one factor when equal.
            let f0 = pow_near_one(r[0], l[0], e);
            let f1 = if r[1] == r[0] { f0 } else { pow_near_one(r[1], l[1], e) };
            w[0] *= f0;
            w[1] *= f1;
            w[2] *= pow_near_one(r[2], l[2], e);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rod::RodParams;

    #[test]
    fn pow_near_one_matches_powf() {
        for &ln_r in &[-1e-8, -0.82, -8.2, -8230.0] {
            let r = f64::exp(ln_r);
            for &e in &[0.99, 0.9999, 1.0, 1.0001, 1.002, 1.3] {
                let (got, want) = (pow_near_one(r, ln_r, e), r.powf(e));
                // exp(e ln r) carries the rounding of e ln r: |e ln r| ulps.
                let tol = 4.0 * f64::EPSILON * (1.0 + (e * ln_r).abs()) * want;
                assert!((got - want).abs() <= tol, "ln r {ln_r} e {e}: {got} vs {want}");
            }
        }
    }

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
