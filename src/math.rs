//! The transcendental functions of softrod: CORE-MATH's correctly rounded ones (crate
//! `core_math`), never the platform's libm.
//!
//! A correctly rounded result is the one nearest the exact value, so it is the same on every
//! CPU, OS, libm and compiler; with IEEE-754 arithmetic for the rest, the same config and seed
//! give the same bits everywhere. glibc's sin, cos, acos, exp and pow are accurate to about an
//! ulp but not correctly rounded, and glibc picks an implementation per CPU at load time, so
//! their last bits may depend on the machine and the libm's version. `tests/integration/isa.rs`
//! checks that the `softrod` binary imports none of libm's transcendental functions.

/// sin x.
#[inline]
pub fn sin(x: f64) -> f64 {
    core_math::sin(x)
}

/// cos x.
#[inline]
pub fn cos(x: f64) -> f64 {
    core_math::cos(x)
}

/// (sin x, cos x), each correctly rounded.
#[inline]
pub fn sin_cos(x: f64) -> (f64, f64) {
    core_math::sincos(x)
}

/// acos x, in [0, pi].
#[inline]
pub fn acos(x: f64) -> f64 {
    core_math::acos(x)
}

/// atan2(y, x), in [-pi, pi].
#[inline]
pub fn atan2(y: f64, x: f64) -> f64 {
    core_math::atan2(y, x)
}

/// e^x.
#[inline]
pub fn exp(x: f64) -> f64 {
    core_math::exp(x)
}

/// ln x.
#[inline]
pub fn ln(x: f64) -> f64 {
    core_math::log(x)
}

/// log10 x (the figures' log axes).
#[inline]
#[cfg_attr(not(feature = "figures"), allow(dead_code))]
pub fn log10(x: f64) -> f64 {
    core_math::log10(x)
}

/// x^y.
#[inline]
#[cfg_attr(not(feature = "figures"), allow(dead_code))]
pub fn pow(x: f64, y: f64) -> f64 {
    core_math::pow(x, y)
}

/// tanh x.
#[inline]
pub fn tanh(x: f64) -> f64 {
    core_math::tanh(x)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Correct rounding on values whose exact results are known: exact cases, and the
    /// nearest double of a few constants.
    #[test]
    fn known_values() {
        assert_eq!(sin(0.0), 0.0);
        assert_eq!(cos(0.0), 1.0);
        assert_eq!(acos(-1.0), std::f64::consts::PI);
        assert_eq!(atan2(1.0, 1.0), std::f64::consts::FRAC_PI_4);
        assert_eq!(exp(1.0), std::f64::consts::E);
        assert_eq!(ln(2.0), std::f64::consts::LN_2);
        assert_eq!(log10(1000.0), 3.0);
        assert_eq!(pow(2.0, 10.0), 1024.0);
        assert_eq!(tanh(0.0), 0.0);
        let (s, c) = sin_cos(0.5);
        assert_eq!((s, c), (sin(0.5), cos(0.5)));
    }

    /// Next to the platform's value: glibc's manual ("Errors in Math Functions") lists at most
    /// 1 ulp from the exact value for these on x86-64, 2 for tanh, and a correctly rounded result
    /// is within half an ulp of it, so they differ by at most 1 ulp (2 for tanh). A wrapper bound
    /// to the wrong function fails by far more.
    #[test]
    fn within_one_ulp_of_the_platform() {
        let ulps = |a: f64, b: f64| (a.to_bits() as i64 - b.to_bits() as i64).unsigned_abs();
        for k in 1..2000 {
            let x = k as f64 * 0.00731 - 7.0;
            assert!(
                ulps(sin(x), x.sin()) <= 1 && ulps(cos(x), x.cos()) <= 1,
                "{x}"
            );
            assert!(
                ulps(exp(x), x.exp()) <= 1 && ulps(tanh(x), x.tanh()) <= 2,
                "{x}"
            );
            let y = x.abs() + 1e-3;
            assert!(ulps(ln(y), y.ln()) <= 1, "{y}");
            let c = (x / 7.0).clamp(-1.0, 1.0);
            assert!(
                ulps(acos(c), c.acos()) <= 1 && ulps(atan2(x, 0.3), x.atan2(0.3)) <= 1,
                "{x}"
            );
        }
    }
}
