//! PyElastica's `AnalyticalLinearDamper` with a `damping_constant` c (the thesis' damper).
//!
//! Each step: v_j *= exp(-c dt) and omega_k,i *= exp(-c dt m_e / J_k,ii)^(e_k), with the
//! element mass m_e = rho V_k. Since m_e / J_ii = A0 / I_i = 4 / r0^2 for bending, rotation is
//! damped about 4 / r0^2 ~ 5e4 times faster than translation: for the thesis rod with c = 0.1 the
//! bending rates decay at ~4938 1/s, and c >= 10 suppresses bending altogether.

use crate::lanes::Lane;
use crate::rod::Rod;
use crate::soa::Vectors;

#[derive(Clone, Debug)]
pub struct AnalyticalLinearDamper {
    translational: f64,
    /// exp(-c dt m_e / J_ii) per element and axis.
    rotational: Vectors,
    /// ln of `rotational` (= -c dt m_e / J_ii), for the power with the dilatation.
    log_rotational: Vectors,
    /// J_11 = J_22 on every element (bit for bit), so the two bending factors are one.
    isotropic_bending: bool,
}

/// Range of the series in [`pow_near_one_series`]. With c = 0.1 the thesis rod's bending factor
/// has ln r = -0.82, so the series covers axial strains up to 6 %, which training reaches
/// (a narrower range sent ~40 % of a training step to libm's exp).
const POW_SERIES_LIMIT: f64 = 0.05;

/// r^e = r exp(d) with d = (e - 1) ln r, by the Taylor series of exp(d) through d^10 / 10!:
/// exact to round-off for |d| < 0.05 (first omitted term d^11 / 11! < 1.3e-22 relative).
/// Summed in Estrin's form (pairs c_k + c_(k+1) d, combined with d^2, d^4, d^8), so the chain
/// of dependent operations is 5 long instead of Horner's 20: the step's kick waits on it.
#[inline(always)]
fn pow_near_one_series<L: Lane>(r: L, d: L) -> L {
    const C: [f64; 11] = [
        1.0,
        1.0,
        1.0 / 2.0,
        1.0 / 6.0,
        1.0 / 24.0,
        1.0 / 120.0,
        1.0 / 720.0,
        1.0 / 5040.0,
        1.0 / 40320.0,
        1.0 / 362880.0,
        1.0 / 3628800.0,
    ];
    #[inline(always)]
    fn pair<L: Lane>(k: usize, d: L) -> L {
        L::splat(C[k + 1]).mul_add(d, L::splat(C[k]))
    }
    let d2 = d * d;
    let (d4, low) = (d2 * d2, d2.mul_add(pair(2, d), pair(0, d)));
    // The `fma` build stops at d^5 where |d| < 1e-3 (first omitted term d^6 / 6! < 1.4e-21),
    // lane by lane: a lane's bits never depend on its neighbours.
    #[cfg(not(feature = "pyelastica-bits"))]
    let short = r * d4.mul_add(pair(4, d), low);
    #[cfg(not(feature = "pyelastica-bits"))]
    if d.abs().all_lt(1e-3) {
        return short;
    }
    let d8 = d4 * d4;
    let mid = d2.mul_add(pair(6, d), pair(4, d));
    let high = d2.mul_add(L::splat(C[10]), pair(8, d));
    let long = r * d8.mul_add(high, d4.mul_add(mid, low));
    #[cfg(not(feature = "pyelastica-bits"))]
    let long = d.zip3_map(short, long, |d, s, l| if d.abs() < 1e-3 { s } else { l });
    long
}

/// r^e from r and ln r, for any e: the series near e = 1, exp(e ln r) elsewhere.
#[inline]
fn pow_near_one(r: f64, ln_r: f64, e: f64) -> f64 {
    let d = (e - 1.0) * ln_r;
    if d.abs() < POW_SERIES_LIMIT {
        pow_near_one_series(r, d)
    } else {
        crate::math::exp(e * ln_r)
    }
}

impl AnalyticalLinearDamper {
    pub fn new(rod: &Rod, damping_constant: f64, dt: f64) -> Self {
        let m = &rod.mass;
        let n = rod.n;
        let mut element_mass: Vec<f64> = (0..n).map(|k| 0.5 * (m[k + 1] + m[k])).collect();
        element_mass[0] += 0.5 * m[0];
        element_mass[n - 1] += 0.5 * m[n];
        let log_rotational = Vectors::from_fn(n, |k| {
            let ij = rod.inv_inertia.get(k);
            std::array::from_fn(|i| -damping_constant * dt * element_mass[k] * ij[i])
        });
        let rotational = Vectors::from_fn(n, |k| log_rotational.get(k).map(crate::math::exp));
        let [l1, l2, _] = log_rotational.parts();
        let isotropic_bending = l1.iter().zip(l2).all(|(a, b)| a.to_bits() == b.to_bits());
        Self { translational: crate::math::exp(-damping_constant * dt), rotational, log_rotational, isotropic_bending }
    }

    /// The per-step rotational factor r^e of one element (lane), from r = exp(-c dt m_e / J_ii),
    /// its log and the dilatation e: the series on lanes where it is exact, exp elsewhere.
    #[inline(always)]
    pub(crate) fn rotational_factor<L: Lane>(r: L, ln_r: L, e: L) -> L {
        let d = (e - L::splat(1.0)) * ln_r;
        if d.abs().all_lt(POW_SERIES_LIMIT) {
            pow_near_one_series(r, d)
        } else {
            r.zip3_map(ln_r, e, pow_near_one)
        }
    }

    /// (r, ln r) per axis: the arrays [`Self::rotational_factor`] reads.
    pub(crate) fn rotational_vectors(&self) -> (&Vectors, &Vectors) {
        (&self.rotational, &self.log_rotational)
    }

    /// Whether the factors about d1 and d2 are equal on every element (a round rod).
    pub(crate) fn isotropic_bending(&self) -> bool {
        self.isotropic_bending
    }

    /// The per-step velocity factor exp(-c dt).
    pub fn translational_factor(&self) -> f64 {
        self.translational
    }

    /// v *= exp(-c dt) ; omega_i *= r_i^e (PyElastica: np.power), with r^e by the series for
    /// e near 1 where it is exact to round-off. (The stepper fuses this into its kick,
    /// [`crate::integrator::kick_and_damp`].)
    pub fn dampen_rates(&self, rod: &mut Rod) {
        let c = self.translational;
        for comp in rod.velocity.parts_mut() {
            for v in comp.iter_mut() {
                *v *= c;
            }
        }
        let (r, l) = (self.rotational.parts(), self.log_rotational.parts());
        for axis in 0..3 {
            for k in 0..rod.n {
                let e = rod.dilatation[k];
                rod.omega.parts_mut()[axis][k] *= Self::rotational_factor(r[axis][k], l[axis][k], e);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rod::RodParams;

    /// The series equals exp(d) to round-off over its whole range.
    #[test]
    fn series_is_exp_to_round_off() {
        for i in -1000..=1000 {
            let d = POW_SERIES_LIMIT * i as f64 / 1000.0 * 0.999_999;
            let (got, want) = (pow_near_one_series(1.0, d), d.exp());
            assert!((got - want).abs() <= 2.0 * f64::EPSILON * want, "d {d}: {got} vs {want}");
        }
    }

    /// Densely where the `fma` build takes its short series (|d| < 1e-3).
    #[test]
    fn series_is_exp_to_round_off_near_zero() {
        for i in -2000..=2000 {
            let d = 1e-3 * i as f64 / 2000.0 * 0.999_999;
            let (got, want) = (pow_near_one_series(1.0, d), d.exp());
            assert!((got - want).abs() <= 2.0 * f64::EPSILON * want, "d {d}: {got} vs {want}");
        }
    }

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
        let rate = -d.rotational.x[5].ln() / dt;
        assert!((rate - 0.1 * 4.0 / 0.009f64.powi(2)).abs() < 1e-6 * rate, "{rate}");
        let rate3 = -d.rotational.z[5].ln() / dt;
        assert!((rate3 - 0.1 * 2.0 / 0.009f64.powi(2)).abs() < 1e-6 * rate3);
        // The end elements get the same element mass as the others.
        assert!((d.rotational.x[0] - d.rotational.x[5]).abs() < 1e-15);
        assert!((d.translational_factor() - (-1e-5f64).exp()).abs() < 1e-18);
    }
}
