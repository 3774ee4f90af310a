//! [`Avx512`]: eight `f64` in a `__m512d` (AVX-512F), used only inside code compiled with it
//! on a CPU that has it.

use super::{Block, Lane, Last, TailStore};
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Eight `f64` in an AVX-512 register; like [`super::Avx2`], only used inside code compiled
/// with AVX-512F enabled on a CPU that has it.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct Avx512(__m512d);

// SAFETY (all `unsafe` blocks below): `Avx512` values only exist in code that runs after the
// CPU was checked for AVX-512F; loads and stores check the slice length or are `unsafe fn`.
macro_rules! binary {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for Avx512 {
            type Output = Avx512;
            #[inline(always)]
            fn $f(self, o: Avx512) -> Avx512 {
                Avx512(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
binary!(Add, add, _mm512_add_pd);
binary!(Sub, sub, _mm512_sub_pd);
binary!(Mul, mul, _mm512_mul_pd);
binary!(Div, div, _mm512_div_pd);

impl Neg for Avx512 {
    type Output = Avx512;
    #[inline(always)]
    fn neg(self) -> Avx512 {
        unsafe { Avx512(_mm512_castsi512_pd(_mm512_xor_si512(_mm512_castpd_si512(self.0), _mm512_set1_epi64(i64::MIN)))) }
    }
}

impl Avx512 {
    #[inline(always)]
    fn to_array(self) -> [f64; 8] {
        let mut a = [0.0; 8];
        unsafe { _mm512_storeu_pd(a.as_mut_ptr(), self.0) };
        a
    }
    #[inline(always)]
    fn from_array(a: [f64; 8]) -> Self {
        Avx512(unsafe { _mm512_loadu_pd(a.as_ptr()) })
    }
}

impl Lane for Avx512 {
    const WIDTH: usize = 8;
    #[inline(always)]
    fn fused_mul_add(self, b: Self, c: Self) -> Self {
        Avx512(unsafe { _mm512_fmadd_pd(self.0, b.0, c.0) })
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Avx512(unsafe { _mm512_set1_pd(x) })
    }
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> Self {
        Avx512(unsafe { _mm512_loadu_pd(p) })
    }
    #[inline(always)]
    unsafe fn store_ptr(self, p: *mut f64) {
        unsafe { _mm512_storeu_pd(p, self.0) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Avx512(unsafe { _mm512_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        unsafe { Avx512(_mm512_castsi512_pd(_mm512_and_si512(_mm512_castpd_si512(self.0), _mm512_set1_epi64(i64::MAX)))) }
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        // As in Avx2: max / min return their second operand when either is NaN.
        unsafe { Avx512(_mm512_min_pd(_mm512_set1_pd(hi), _mm512_max_pd(_mm512_set1_pd(lo), self.0))) }
    }
    #[inline(always)]
    fn any_ge(self, limit: f64) -> bool {
        unsafe { _mm512_cmp_pd_mask::<_CMP_GE_OQ>(self.0, _mm512_set1_pd(limit)) != 0 }
    }
    #[inline(always)]
    fn all_lt(self, limit: f64) -> bool {
        unsafe { _mm512_cmp_pd_mask::<_CMP_LT_OQ>(self.0, _mm512_set1_pd(limit)) == 0xff }
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Avx512::from_array(self.to_array().map(f))
    }
    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (a, b) = (self.to_array(), other.to_array());
        Avx512::from_array(std::array::from_fn(|i| f(a[i], b[i])))
    }
    #[inline(always)]
    fn zip3_map(self, b: Self, c: Self, f: impl Fn(f64, f64, f64) -> f64) -> Self {
        let (x, y, z) = (self.to_array(), b.to_array(), c.to_array());
        Avx512::from_array(std::array::from_fn(|i| f(x[i], y[i], z[i])))
    }
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Avx512(unsafe { _mm512_fmadd_pd(self.0, b.0, c.0) })
    }
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        Avx512(unsafe { _mm512_fmsub_pd(self.0, b.0, c.0) })
    }
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        Avx512(unsafe { _mm512_fnmadd_pd(self.0, b.0, c.0) })
    }
    #[inline(always)]
    unsafe fn run_tail<B: Block>(body: &mut B, rem: usize) {
        let len = body.len();
        // SAFETY: len >= 8, so the block len - 8 .. len is in every stream.
        unsafe {
            match (len >= 8, rem) {
                (true, 1) => body.run::<Last<Avx512, 1>>(len - 8),
                (true, 2) => body.run::<Last<Avx512, 2>>(len - 8),
                (true, 3) => body.run::<Last<Avx512, 3>>(len - 8),
                (true, 4) => body.run::<Last<Avx512, 4>>(len - 8),
                (true, 5) => body.run::<Last<Avx512, 5>>(len - 8),
                (true, 6) => body.run::<Last<Avx512, 6>>(len - 8),
                (true, 7) => body.run::<Last<Avx512, 7>>(len - 8),
                _ => {
                    for k in len - rem..len {
                        body.run::<f64>(k);
                    }
                }
            }
        }
    }
}

impl TailStore for Avx512 {
    #[inline(always)]
    unsafe fn store_last<const K: usize>(self, p: *mut f64) {
        // A masked store of the last K lanes (AVX-512 masks are cheap).
        let mask: __mmask8 = (0xffu16 << (8 - K)) as u8;
        unsafe { _mm512_mask_storeu_pd(p, mask, self.0) }
    }
}
