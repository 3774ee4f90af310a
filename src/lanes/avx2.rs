//! [`Avx2`]: four `f64` in a `__m256d` (AVX2 with FMA), used only inside code compiled with
//! those features on a CPU that has them.

use super::{Block, Lane, Last, TailStore};
use std::arch::x86_64::*;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Four `f64` in an AVX register. Only construct and use it inside code compiled with AVX2
/// enabled on a CPU that has it; the methods are inlined into that code.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct Avx2(__m256d);

// SAFETY (all `unsafe` blocks below): `Avx2` values only exist in code that runs after the
// CPU was checked for AVX2 (see the module doc); loads and stores check the slice length.
macro_rules! binary {
    ($tr:ident, $f:ident, $intr:ident) => {
        impl $tr for Avx2 {
            type Output = Avx2;
            #[inline(always)]
            fn $f(self, o: Avx2) -> Avx2 {
                Avx2(unsafe { $intr(self.0, o.0) })
            }
        }
    };
}
binary!(Add, add, _mm256_add_pd);
binary!(Sub, sub, _mm256_sub_pd);
binary!(Mul, mul, _mm256_mul_pd);
binary!(Div, div, _mm256_div_pd);

impl Neg for Avx2 {
    type Output = Avx2;
    #[inline(always)]
    fn neg(self) -> Avx2 {
        // Flips the sign bit, as f64's negation does.
        Avx2(unsafe { _mm256_xor_pd(self.0, _mm256_set1_pd(-0.0)) })
    }
}

impl Lane for Avx2 {
    const WIDTH: usize = 4;
    #[inline(always)]
    fn fused_mul_add(self, b: Self, c: Self) -> Self {
        Avx2(unsafe { _mm256_fmadd_pd(self.0, b.0, c.0) })
    }
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Avx2(unsafe { _mm256_set1_pd(x) })
    }
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> Self {
        Avx2(unsafe { _mm256_loadu_pd(p) })
    }
    #[inline(always)]
    unsafe fn store_ptr(self, p: *mut f64) {
        unsafe { _mm256_storeu_pd(p, self.0) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Avx2(unsafe { _mm256_sqrt_pd(self.0) })
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Avx2(unsafe { _mm256_andnot_pd(_mm256_set1_pd(-0.0), self.0) })
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        // max_pd / min_pd return their second operand when either is NaN: x last keeps NaN.
        unsafe { Avx2(_mm256_min_pd(_mm256_set1_pd(hi), _mm256_max_pd(_mm256_set1_pd(lo), self.0))) }
    }
    #[inline(always)]
    fn any_ge(self, limit: f64) -> bool {
        unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_GE_OQ>(self.0, _mm256_set1_pd(limit))) != 0 }
    }
    #[inline(always)]
    fn all_lt(self, limit: f64) -> bool {
        unsafe { _mm256_movemask_pd(_mm256_cmp_pd::<_CMP_LT_OQ>(self.0, _mm256_set1_pd(limit))) == 0b1111 }
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        let mut a = [0.0; 4];
        self.store(&mut a);
        Avx2::load(&a.map(f))
    }
    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        let (mut a, mut b) = ([0.0; 4], [0.0; 4]);
        self.store(&mut a);
        other.store(&mut b);
        Avx2::load(&std::array::from_fn::<f64, 4, _>(|i| f(a[i], b[i])))
    }
    #[inline(always)]
    fn zip3_map(self, b: Self, c: Self, f: impl Fn(f64, f64, f64) -> f64) -> Self {
        let (mut x, mut y, mut z) = ([0.0; 4], [0.0; 4], [0.0; 4]);
        self.store(&mut x);
        b.store(&mut y);
        c.store(&mut z);
        Avx2::load(&std::array::from_fn::<f64, 4, _>(|i| f(x[i], y[i], z[i])))
    }
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Avx2(unsafe { _mm256_fmadd_pd(self.0, b.0, c.0) })
    }
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        Avx2(unsafe { _mm256_fmsub_pd(self.0, b.0, c.0) })
    }
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        Avx2(unsafe { _mm256_fnmadd_pd(self.0, b.0, c.0) })
    }
    #[inline(always)]
    unsafe fn run_tail<B: Block>(body: &mut B, rem: usize) {
        let len = body.len();
        // SAFETY (all three): len >= 4, so the block len - 4 .. len is in every stream.
        match (len >= 4, rem) {
            (true, 1) => unsafe { body.run::<Last<Avx2, 1>>(len - 4) },
            (true, 2) => unsafe { body.run::<Last<Avx2, 2>>(len - 4) },
            (true, 3) => unsafe { body.run::<Last<Avx2, 3>>(len - 4) },
            _ => {
                for k in len - rem..len {
                    // SAFETY: k < len.
                    unsafe { body.run::<f64>(k) };
                }
            }
        }
    }
}

impl TailStore for Avx2 {
    #[inline(always)]
    unsafe fn store_last<const K: usize>(self, p: *mut f64) {
        // Read, blend, write: the first 4 - K values keep what is there (the tail block's
        // kernels only write; values they recompute there were already written). A blend is
        // cheaper than a masked store here.
        unsafe {
            let old = _mm256_loadu_pd(p);
            let v = match K {
                1 => _mm256_blend_pd::<0b1000>(old, self.0),
                2 => _mm256_blend_pd::<0b1100>(old, self.0),
                _ => _mm256_blend_pd::<0b1110>(old, self.0),
            };
            _mm256_storeu_pd(p, v)
        }
    }
}
