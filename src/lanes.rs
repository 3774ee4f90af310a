//! SIMD lanes for the element loops: a [`Lane`] is one `f64` or a vector of them, with exactly
//! the IEEE operations the kernels use (add, sub, mul, div, sqrt, clamp; no fused multiply-add),
//! so every lane width gives the same bits.
//!
//! The kernels are written once, generic over the lane type, as a [`Block`]: a body that
//! processes the `L::WIDTH` consecutive items starting at index `k`. [`for_each_block`] runs it
//! on full blocks of the wide type `W` and on the remainder one item at a time. LLVM does not
//! vectorise these loops by itself (too many array streams for its run-time alias checks), hence
//! explicit lanes.
//!
//! [`Avx2`] (`__m256d`, four lanes) is used only from a `#[target_feature(enable = "avx2")]`
//! function that checked the CPU first (see [`crate::sim::Simulation::step`]).

use std::marker::PhantomData;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// One or more `f64` processed together.
pub trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// Number of `f64` in the lane.
    const WIDTH: usize;
    fn splat(x: f64) -> Self;
    /// The first `WIDTH` values of `s` (panics if `s` is shorter).
    fn load(s: &[f64]) -> Self;
    /// Writes the lane into the first `WIDTH` values of `s` (panics if `s` is shorter).
    fn store(self, s: &mut [f64]);
    /// # Safety
    /// `p .. p + WIDTH` must be valid for reads.
    unsafe fn load_ptr(p: *const f64) -> Self;
    /// # Safety
    /// `p .. p + WIDTH` must be valid for writes.
    unsafe fn store_ptr(self, p: *mut f64);
    fn sqrt(self) -> Self;
    fn abs(self) -> Self;
    /// `f64::clamp` lane by lane (NaN stays NaN).
    fn clamp(self, lo: f64, hi: f64) -> Self;
    /// Whether any lane is `>= limit` (NaN is not).
    fn any_ge(self, limit: f64) -> bool;
    /// Whether every lane is `< limit` (NaN is not).
    fn all_lt(self, limit: f64) -> bool;
    /// Applies a scalar function lane by lane (for the rare branches that need libm).
    fn map(self, f: impl Fn(f64) -> f64) -> Self;
    /// Applies a scalar function of two lanes, lane by lane.
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self;
    /// Applies a scalar function of three lanes, lane by lane.
    fn zip3_map(self, b: Self, c: Self, f: impl Fn(f64, f64, f64) -> f64) -> Self;
}

impl Lane for f64 {
    const WIDTH: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        s[0]
    }
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        s[0] = self;
    }
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> Self {
        unsafe { *p }
    }
    #[inline(always)]
    unsafe fn store_ptr(self, p: *mut f64) {
        unsafe { *p = self }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        f64::clamp(self, lo, hi)
    }
    #[inline(always)]
    fn any_ge(self, limit: f64) -> bool {
        self >= limit
    }
    #[inline(always)]
    fn all_lt(self, limit: f64) -> bool {
        self < limit
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        f(self)
    }
    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        f(self, other)
    }
    #[inline(always)]
    fn zip3_map(self, b: Self, c: Self, f: impl Fn(f64, f64, f64) -> f64) -> Self {
        f(self, b, c)
    }
}

/// A kernel body over items `k .. k + L::WIDTH` of streams ([`In`], [`Out`]) that all hold
/// [`Block::len`] items.
pub trait Block {
    /// The number of items every stream of the block holds (checked when they were made).
    fn len(&self) -> usize;
    /// # Safety
    /// `k + L::WIDTH <= self.len()`.
    unsafe fn run<L: Lane>(&mut self, k: usize);
}

/// Runs `body` on items `0..body.len()`: blocks of `W::WIDTH`, then the remainder one by one.
#[inline(always)]
pub fn for_each_block<W: Lane, B: Block>(body: &mut B) {
    let len = body.len();
    let mut k = 0;
    while k + W::WIDTH <= len {
        // SAFETY: k + WIDTH <= len, the length of every stream.
        unsafe { body.run::<W>(k) };
        k += W::WIDTH;
    }
    while k < len {
        // SAFETY: k < len.
        unsafe { body.run::<f64>(k) };
        k += 1;
    }
}

/// A read stream: a slice checked once to hold `len` items, read by lanes without further checks.
#[derive(Clone, Copy)]
pub struct In<'a> {
    p: *const f64,
    _slice: PhantomData<&'a [f64]>,
}

impl<'a> In<'a> {
    /// Panics if `s` holds fewer than `len` items.
    #[inline(always)]
    pub fn new(s: &'a [f64], len: usize) -> Self {
        assert!(s.len() >= len, "kernel stream of {} items, {len} needed", s.len());
        Self { p: s.as_ptr(), _slice: PhantomData }
    }
    /// Items `k .. k + L::WIDTH`.
    /// # Safety
    /// `k + L::WIDTH <= len` (the length given to [`In::new`]).
    #[inline(always)]
    pub unsafe fn at<L: Lane>(self, k: usize) -> L {
        unsafe { L::load_ptr(self.p.add(k)) }
    }
}

/// A write (or read-modify-write) stream, checked once like [`In`].
pub struct Out<'a> {
    p: *mut f64,
    _slice: PhantomData<&'a mut [f64]>,
}

impl<'a> Out<'a> {
    /// Panics if `s` holds fewer than `len` items.
    #[inline(always)]
    pub fn new(s: &'a mut [f64], len: usize) -> Self {
        assert!(s.len() >= len, "kernel stream of {} items, {len} needed", s.len());
        Self { p: s.as_mut_ptr(), _slice: PhantomData }
    }
    /// # Safety
    /// As [`In::at`].
    #[inline(always)]
    pub unsafe fn at<L: Lane>(&self, k: usize) -> L {
        unsafe { L::load_ptr(self.p.add(k)) }
    }
    /// # Safety
    /// As [`In::at`].
    #[inline(always)]
    pub unsafe fn set<L: Lane>(&mut self, k: usize, v: L) {
        unsafe { v.store_ptr(self.p.add(k)) }
    }
}

/// Three read streams (x, y, z) of `len` items each.
#[inline(always)]
pub fn in3(s: [&[f64]; 3], len: usize) -> [In<'_>; 3] {
    s.map(|c| In::new(c, len))
}

/// Three write streams of `len` items each.
#[inline(always)]
pub fn out3(s: [&mut [f64]; 3], len: usize) -> [Out<'_>; 3] {
    s.map(|c| Out::new(c, len))
}

/// Lane `k` of three read streams.
/// # Safety
/// As [`In::at`].
#[inline(always)]
pub unsafe fn at3<L: Lane>(s: &[In<'_>; 3], k: usize) -> [L; 3] {
    unsafe { [s[0].at(k), s[1].at(k), s[2].at(k)] }
}

/// Stores lane `k` of three write streams.
/// # Safety
/// As [`In::at`].
#[inline(always)]
pub unsafe fn set3<L: Lane>(s: &mut [Out<'_>; 3], k: usize, v: [L; 3]) {
    unsafe {
        s[0].set(k, v[0]);
        s[1].set(k, v[1]);
        s[2].set(k, v[2]);
    }
}

#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::Lane;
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
        fn splat(x: f64) -> Self {
            Avx2(unsafe { _mm256_set1_pd(x) })
        }
        #[inline(always)]
        fn load(s: &[f64]) -> Self {
            assert!(s.len() >= 4);
            Avx2(unsafe { _mm256_loadu_pd(s.as_ptr()) })
        }
        #[inline(always)]
        fn store(self, s: &mut [f64]) {
            assert!(s.len() >= 4);
            unsafe { _mm256_storeu_pd(s.as_mut_ptr(), self.0) }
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
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every lane operation of the AVX2 type gives the bits of the scalar one.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_equal_scalar_lanes() {
        if !std::arch::is_x86_feature_detected!("avx2") {
            return;
        }
        #[target_feature(enable = "avx2")]
        unsafe fn check() {
            let a = [1.5, -0.0, f64::NAN, 3.0e-300];
            let b = [0.1, 7.0, -2.0, -1e300];
            let (va, vb) = (Avx2::load(&a), Avx2::load(&b));
            let ops: [(Avx2, &dyn Fn(f64, f64) -> f64); 8] = [
                (va + vb, &|x, y| x + y),
                (va - vb, &|x, y| x - y),
                (va * vb, &|x, y| x * y),
                (va / vb, &|x, y| x / y),
                (-va, &|x, _| -x),
                (va.abs().sqrt(), &|x, _| x.abs().sqrt()),
                (va.clamp(-1.0, 1.0), &|x, _| x.clamp(-1.0, 1.0)),
                (vb.clamp(-1.0, 3.0), &|_, y| y.clamp(-1.0, 3.0)),
            ];
            for (i, (got, want)) in ops.iter().enumerate() {
                let mut g = [0.0; 4];
                got.store(&mut g);
                for l in 0..4 {
                    assert_eq!(g[l].to_bits(), want(a[l], b[l]).to_bits(), "op {i} lane {l}");
                }
            }
            assert!(va.any_ge(2.0) == false && va.any_ge(1.5));
            assert!(vb.abs().all_lt(1e301) && !va.abs().all_lt(1e301));
        }
        unsafe { check() }
    }

    #[test]
    fn blocks_cover_every_item_once() {
        struct Count(Vec<u32>);
        impl Block for Count {
            fn len(&self) -> usize {
                self.0.len()
            }
            unsafe fn run<L: Lane>(&mut self, k: usize) {
                for i in 0..L::WIDTH {
                    self.0[k + i] += 1;
                }
            }
        }
        let mut c = Count(vec![0; 11]);
        #[cfg(target_arch = "x86_64")]
        for_each_block::<Avx2, _>(&mut c);
        #[cfg(not(target_arch = "x86_64"))]
        for_each_block::<f64, _>(&mut c);
        assert_eq!(c.0, vec![1; 11]);
    }
}
