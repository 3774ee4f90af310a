//! tanh over a slice, correctly rounded: the same bits as [`crate::math::tanh`] (CORE-MATH's
//! `cr_tanh`), at a fraction of its cost. Training spends most of its update in the networks'
//! tanh layers; one correctly rounded tanh keeps the bits of every CPU, and any two correctly
//! rounded functions agree, so this one leaves every checkpoint as it was.
//!
//! Ziv's strategy. For 2^-400 <= |x| < 22 each value is computed in double-double,
//!
//! ```text
//! r = -2|x| = k ln2/64 + s,  |s| <= ln2/128     (k = round(64 r / ln2), Cody-Waite in three parts)
//! expm1(s) = s + s^2/2 + s^3 (1/6 + s/24 + ... + s^5/8!)      (truncation < 2^-78 |s|)
//! e = expm1(r) = T expm1(s) + (T - 1),  T = 2^(k/64) = 2^m 2^(j/64)   (table of 2^(j/64) in dd)
//! tanh|x| = -e / (2 + e)
//! ```
//!
//! with a relative error below 2^-65 (the budget: expm1(s) 2^-67, at most a factor 2 in the
//! sum T expm1(s) + (T - 1) and 2 in the quotient; `scripts/exp2_table.py` makes the table, the
//! tests measure the error against 60-digit values of `scripts/tanh_reference.py`). The
//! rounded hi is returned when hi + (lo - eps) and hi + (lo + eps) round to the same double,
//! eps = 2^-62 |hi|: then that double is the correctly rounded tanh. Otherwise (about 1 value
//! in 300, and every |x| outside the range, NaN included) the value comes from
//! [`crate::math::tanh`].
//!
//! The loop uses only IEEE operations, `mul_add` (one rounding) and integer bit operations, so
//! LLVM's vectorised loop and the scalar loop give the same bits; the vector loop is compiled
//! for the instruction set in force ([`super::isa`]).

use super::Isa;

/// 2^(j/64), j = 0..63, as (hi, lo) bit patterns (`scripts/exp2_table.py`).
const EXP2_64: [(u64, u64); 64] = [
    (0x3ff0000000000000, 0x0000000000000000), // 2^(0/64)
    (0x3ff02c9a3e778061, 0xbc719083535b085d), // 2^(1/64)
    (0x3ff059b0d3158574, 0x3c8d73e2a475b465), // 2^(2/64)
    (0x3ff0874518759bc8, 0x3c6186be4bb284ff), // 2^(3/64)
    (0x3ff0b5586cf9890f, 0x3c98a62e4adc610b), // 2^(4/64)
    (0x3ff0e3ec32d3d1a2, 0x3c403a1727c57b53), // 2^(5/64)
    (0x3ff11301d0125b51, 0xbc96c51039449b3a), // 2^(6/64)
    (0x3ff1429aaea92de0, 0xbc932fbf9af1369e), // 2^(7/64)
    (0x3ff172b83c7d517b, 0xbc819041b9d78a76), // 2^(8/64)
    (0x3ff1a35beb6fcb75, 0x3c8e5b4c7b4968e4), // 2^(9/64)
    (0x3ff1d4873168b9aa, 0x3c9e016e00a2643c), // 2^(10/64)
    (0x3ff2063b88628cd6, 0x3c8dc775814a8495), // 2^(11/64)
    (0x3ff2387a6e756238, 0x3c99b07eb6c70573), // 2^(12/64)
    (0x3ff26b4565e27cdd, 0x3c82bd339940e9d9), // 2^(13/64)
    (0x3ff29e9df51fdee1, 0x3c8612e8afad1255), // 2^(14/64)
    (0x3ff2d285a6e4030b, 0x3c90024754db41d5), // 2^(15/64)
    (0x3ff306fe0a31b715, 0x3c86f46ad23182e4), // 2^(16/64)
    (0x3ff33c08b26416ff, 0x3c932721843659a6), // 2^(17/64)
    (0x3ff371a7373aa9cb, 0xbc963aeabf42eae2), // 2^(18/64)
    (0x3ff3a7db34e59ff7, 0xbc75e436d661f5e3), // 2^(19/64)
    (0x3ff3dea64c123422, 0x3c8ada0911f09ebc), // 2^(20/64)
    (0x3ff4160a21f72e2a, 0xbc5ef3691c309278), // 2^(21/64)
    (0x3ff44e086061892d, 0x3c489b7a04ef80d0), // 2^(22/64)
    (0x3ff486a2b5c13cd0, 0x3c73c1a3b69062f0), // 2^(23/64)
    (0x3ff4bfdad5362a27, 0x3c7d4397afec42e2), // 2^(24/64)
    (0x3ff4f9b2769d2ca7, 0xbc94b309d25957e3), // 2^(25/64)
    (0x3ff5342b569d4f82, 0xbc807abe1db13cad), // 2^(26/64)
    (0x3ff56f4736b527da, 0x3c99bb2c011d93ad), // 2^(27/64)
    (0x3ff5ab07dd485429, 0x3c96324c054647ad), // 2^(28/64)
    (0x3ff5e76f15ad2148, 0x3c9ba6f93080e65e), // 2^(29/64)
    (0x3ff6247eb03a5585, 0xbc9383c17e40b497), // 2^(30/64)
    (0x3ff6623882552225, 0xbc9bb60987591c34), // 2^(31/64)
    (0x3ff6a09e667f3bcd, 0xbc9bdd3413b26456), // 2^(32/64)
    (0x3ff6dfb23c651a2f, 0xbc6bbe3a683c88ab), // 2^(33/64)
    (0x3ff71f75e8ec5f74, 0xbc816e4786887a99), // 2^(34/64)
    (0x3ff75feb564267c9, 0xbc90245957316dd3), // 2^(35/64)
    (0x3ff7a11473eb0187, 0xbc841577ee04992f), // 2^(36/64)
    (0x3ff7e2f336cf4e62, 0x3c705d02ba15797e), // 2^(37/64)
    (0x3ff82589994cce13, 0xbc9d4c1dd41532d8), // 2^(38/64)
    (0x3ff868d99b4492ed, 0xbc9fc6f89bd4f6ba), // 2^(39/64)
    (0x3ff8ace5422aa0db, 0x3c96e9f156864b27), // 2^(40/64)
    (0x3ff8f1ae99157736, 0x3c85cc13a2e3976c), // 2^(41/64)
    (0x3ff93737b0cdc5e5, 0xbc675fc781b57ebc), // 2^(42/64)
    (0x3ff97d829fde4e50, 0xbc9d185b7c1b85d1), // 2^(43/64)
    (0x3ff9c49182a3f090, 0x3c7c7c46b071f2be), // 2^(44/64)
    (0x3ffa0c667b5de565, 0xbc9359495d1cd533), // 2^(45/64)
    (0x3ffa5503b23e255d, 0xbc9d2f6edb8d41e1), // 2^(46/64)
    (0x3ffa9e6b5579fdbf, 0x3c90fac90ef7fd31), // 2^(47/64)
    (0x3ffae89f995ad3ad, 0x3c97a1cd345dcc81), // 2^(48/64)
    (0x3ffb33a2b84f15fb, 0xbc62805e3084d708), // 2^(49/64)
    (0x3ffb7f76f2fb5e47, 0xbc75584f7e54ac3b), // 2^(50/64)
    (0x3ffbcc1e904bc1d2, 0x3c823dd07a2d9e84), // 2^(51/64)
    (0x3ffc199bdd85529c, 0x3c811065895048dd), // 2^(52/64)
    (0x3ffc67f12e57d14b, 0x3c92884dff483cad), // 2^(53/64)
    (0x3ffcb720dcef9069, 0x3c7503cbd1e949db), // 2^(54/64)
    (0x3ffd072d4a07897c, 0xbc9cbc3743797a9c), // 2^(55/64)
    (0x3ffd5818dcfba487, 0x3c82ed02d75b3707), // 2^(56/64)
    (0x3ffda9e603db3285, 0x3c9c2300696db532), // 2^(57/64)
    (0x3ffdfc97337b9b5f, 0xbc91a5cd4f184b5c), // 2^(58/64)
    (0x3ffe502ee78b3ff6, 0x3c839e8980a9cc8f), // 2^(59/64)
    (0x3ffea4afa2a490da, 0xbc9e9c23179c2893), // 2^(60/64)
    (0x3ffefa1bee615a27, 0x3c9dc7f486a4b6b0), // 2^(61/64)
    (0x3fff50765b6e4540, 0x3c99d3e12dd8a18b), // 2^(62/64)
    (0x3fffa7c1819e90d8, 0x3c874853f3a5931e), // 2^(63/64)
];

/// 64 / ln 2, rounded.
const INV_L: f64 = f64::from_bits(0x40571547652b82fe);
/// ln2 / 64 in three parts (each the rounded remainder of the ones before).
const L1: f64 = f64::from_bits(0x3f862e42fefa39ef);
const L2: f64 = f64::from_bits(0x3c1abc9e3b39803f);
/// 1.5 2^52: adding it rounds to an integer held in the low bits of the sum.
const SHIFTER: f64 = 6755399441055744.0;
/// The relative error bound the rounding test assumes: 2^-62, 8 times the budget of 2^-65 (the
/// largest error measured on the reference values is below 2^-68).
const EPS: f64 = 2.168404344971009e-19;
/// The fast path's range of |x|: above 22, tanh rounds to 1 (1 - tanh 22 < 2^-62), below
/// 2^-400 the square of s may leave the normal range.
const LO: f64 = 3.872591914849318e-121;
const HI: f64 = 22.0;

/// (a + b) as hi + lo exactly (Knuth's two-sum).
#[inline(always)]
fn two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    let bb = s - a;
    (s, (a - (s - bb)) + (b - bb))
}

/// (a + b) as hi + lo exactly, for |a| >= |b| (Dekker's fast two-sum).
#[inline(always)]
fn fast_two_sum(a: f64, b: f64) -> (f64, f64) {
    let s = a + b;
    (s, b - (s - a))
}

/// tanh|x| as hi + lo (|hi| >= |lo| / ulp), for LO <= |x| < HI (any other x gives tanh 1).
#[inline(always)]
fn double_double(x: f64) -> (f64, f64) {
    let a = x.abs();
    let a = if a >= LO && a < HI { a } else { 1.0 };
    let r = -2.0 * a;
    // k = round(r 64 / ln2) in the low bits of y; j = k mod 64, m = floor(k / 64).
    let y = r.mul_add(INV_L, SHIFTER);
    let kf = y - SHIFTER;
    let bits = y.to_bits().wrapping_sub(SHIFTER.to_bits()).wrapping_add(1023 * 64);
    let j = (bits & 63) as usize;
    let scale = f64::from_bits((bits >> 6) << 52); // 2^m
    // s = r - k ln2/64 as s_hi + s_lo.
    let p1 = kf * L1;
    let p1_lo = kf.mul_add(L1, -p1);
    let (d, d_err) = two_sum(r, -p1);
    let c = d_err - kf.mul_add(L2, p1_lo);
    let (s, s_lo) = two_sum(d, c);
    // expm1(s) = es + es_lo.
    let sq = s * s;
    let sq_lo = s.mul_add(s, -sq);
    let poly = s.mul_add(1.0 / 40320.0, 1.0 / 5040.0);
    let poly = s.mul_add(poly, 1.0 / 720.0);
    let poly = s.mul_add(poly, 1.0 / 120.0);
    let poly = s.mul_add(poly, 1.0 / 24.0);
    let poly = s.mul_add(poly, 1.0 / 6.0);
    let (es, es_lo) = fast_two_sum(s, 0.5 * sq);
    let tail = (s * sq).mul_add(poly, s_lo.mul_add(s, 0.5 * sq_lo + s_lo));
    let (es, es_lo) = fast_two_sum(es, es_lo + tail);
    // e = T expm1(s) + (T - 1).
    let (th, tl) = EXP2_64[j];
    let (th, tl) = (f64::from_bits(th) * scale, f64::from_bits(tl) * scale);
    let (u, u_lo) = two_sum(th, -1.0);
    let u_lo = u_lo + tl;
    let p = th * es;
    let p_lo = th.mul_add(es, -p) + th.mul_add(es_lo, tl * es);
    let (h, l) = two_sum(u, p);
    let (e, e_lo) = fast_two_sum(h, l + (u_lo + p_lo));
    // tanh|x| = -e / (2 + e), e in (-1, 0).
    let (den, den_lo) = fast_two_sum(2.0, e);
    let den_lo = den_lo + e_lo;
    let q = -e / den;
    let rem = (-q).mul_add(den, -e) - e_lo - q * den_lo;
    fast_two_sum(q, rem / den)
}

/// tanh x rounded to a double when the double-double value certifies its rounding and x is in
/// the fast range, else NaN.
#[inline(always)]
fn certified(x: f64) -> f64 {
    let (hi, lo) = double_double(x);
    let err = EPS * hi;
    let a = x.abs();
    let t = if hi + (lo - err) == hi + (lo + err) && a >= LO && a < HI { hi } else { f64::NAN };
    if x < 0.0 { -t } else { t }
}

/// The vectorisable pass: each value certified or NaN.
#[inline(always)]
fn fast_pass(z: &[f64], h: &mut [f64]) {
    for (h, &z) in h.iter_mut().zip(z) {
        *h = certified(z);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f,avx512dq,avx512vl,avx2,fma")]
unsafe fn fast_pass_avx512(z: &[f64], h: &mut [f64]) {
    fast_pass(z, h)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn fast_pass_avx2(z: &[f64], h: &mut [f64]) {
    fast_pass(z, h)
}

/// h = tanh(z) elementwise, correctly rounded (the bits of [`crate::math::tanh`]).
pub(crate) fn tanh_into(z: &[f64], h: &mut [f64]) {
    assert_eq!(z.len(), h.len(), "tanh_into: input and output lengths differ");
    match super::isa() {
        // SAFETY: isa() returns only an instruction set this CPU has.
        #[cfg(target_arch = "x86_64")]
        Isa::Avx512 => unsafe { fast_pass_avx512(z, h) },
        #[cfg(target_arch = "x86_64")]
        Isa::Avx2 => unsafe { fast_pass_avx2(z, h) },
        _ => fast_pass(z, h),
    }
    for (h, &z) in h.iter_mut().zip(z) {
        if h.is_nan() {
            *h = crate::math::tanh(z);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::rng::Rng;

    /// Log-uniform magnitudes over [2^lo, 2^hi], both signs.
    fn draws(n: usize, lo: f64, hi: f64, seed: u64) -> Vec<f64> {
        let mut rng = Rng::new(seed);
        (0..n)
            .map(|i| {
                let m = (lo + (hi - lo) * rng.uniform()).exp2();
                if i % 2 == 0 { m } else { -m }
            })
            .collect()
    }

    #[test]
    fn table_entries_are_the_rounded_powers_and_square_consistently() {
        for (j, &(hi, lo)) in EXP2_64.iter().enumerate() {
            let (hi, lo) = (f64::from_bits(hi), f64::from_bits(lo));
            assert_eq!(hi, core_math::exp2(j as f64 / 64.0), "2^({j}/64)");
            assert!(lo.abs() <= 0.5 * (hi.next_up() - hi), "2^({j}/64): lo is not a remainder");
            if 2 * j < 64 {
                // (hi + lo)^2 = 2^(2j/64) to double-double accuracy.
                let (h2, l2) = (f64::from_bits(EXP2_64[2 * j].0), f64::from_bits(EXP2_64[2 * j].1));
                let sq = hi * hi;
                let sq_lo = hi.mul_add(hi, -sq) + 2.0 * hi * lo;
                let diff = (sq - h2) + (sq_lo - l2);
                assert!(diff.abs() < 1e-30, "2^({j}/64)^2 against 2^({}/64): {diff:e}", 2 * j);
            }
        }
    }

    #[test]
    fn the_same_bits_as_the_correctly_rounded_tanh() {
        // 2 million values over the whole range and beyond it, on every instruction set this CPU has.
        let mut z = draws(1 << 21, -30.0, 5.0, 7);
        z.extend([0.0, -0.0, f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 22.0, -22.0, 21.999999999999996, LO, -LO, 1e-300, f64::MIN_POSITIVE, 5e-324]);
        let want: Vec<u64> = z.iter().map(|&x| crate::math::tanh(x).to_bits()).collect();
        let mut h = vec![0.0; z.len()];
        tanh_into(&z, &mut h);
        let mismatch = z.iter().zip(&h).zip(&want).find(|((_, h), w)| h.to_bits() != **w);
        assert!(mismatch.is_none(), "tanh({:e}): {:e}, correctly rounded {:e}", mismatch.unwrap().0 .0, mismatch.unwrap().0 .1, f64::from_bits(*mismatch.unwrap().1));
        for isa in Isa::ALL.into_iter().filter(|i| i.available()) {
            let mut hv = vec![0.0; z.len()];
            match isa {
                #[cfg(target_arch = "x86_64")]
                Isa::Avx512 => unsafe { fast_pass_avx512(&z, &mut hv) },
                #[cfg(target_arch = "x86_64")]
                Isa::Avx2 => unsafe { fast_pass_avx2(&z, &mut hv) },
                _ => fast_pass(&z, &mut hv),
            }
            let mut hs = vec![0.0; z.len()];
            fast_pass(&z, &mut hs);
            assert!(hv.iter().zip(&hs).all(|(a, b)| a.to_bits() == b.to_bits()), "{isa:?}: the vector pass differs from the scalar one");
        }
    }

    #[test]
    fn double_double_error_within_the_budget() {
        let text = include_str!("tanh_reference.txt");
        let mut worst = 0.0f64;
        for line in text.lines().filter(|l| !l.starts_with('#')) {
            let v: Vec<f64> = line.split(' ').map(|b| f64::from_bits(u64::from_str_radix(b, 16).unwrap())).collect();
            let (hi, lo) = double_double(v[0]);
            let (hi, lo) = if v[0] < 0.0 { (-hi, -lo) } else { (hi, lo) };
            // (hi + lo) - (t_hi + t_lo), both double-doubles of the same magnitude.
            let rel = ((hi - v[1]) + (lo - v[2])).abs() / v[1].abs();
            worst = worst.max(rel);
        }
        // The budget of the module doc (2^-65); the rounding test assumes 2^-62.
        assert!(worst < (-65.0f64).exp2(), "largest relative error {worst:e} = 2^{:.1}", worst.log2());
    }

    #[test]
    fn the_fast_path_certifies_almost_every_value() {
        // Where a network's pre-activations live: |z| in [2^-12, 8].
        let z = draws(1 << 18, -12.0, 3.0, 11);
        let mut h = vec![0.0; z.len()];
        fast_pass(&z, &mut h);
        let fallback = h.iter().filter(|v| v.is_nan()).count() as f64 / z.len() as f64;
        // The expected share is about 2 eps / ulp: 2^-9 to 2^-8 of the values.
        assert!(fallback < 0.006, "{:.4} of the values fell back", fallback);
    }
}
