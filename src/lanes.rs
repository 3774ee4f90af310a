//! SIMD lanes for the element loops: a [`Lane`] is one `f64` or a vector of them, with exactly
//! the IEEE operations the kernels use (add, sub, mul, div, sqrt, clamp), so every lane width
//! gives the same bits. The kernels write each product that feeds a sum as [`Lane::mul_add`]
//! (or `mul_sub`, `neg_mul_add`): by default one fused multiply-add, rounded once (IEEE
//! `fusedMultiplyAdd`, so the same bits on every lane width, but not PyElastica's); with the
//! feature `pyelastica-bits` a multiply and an add, each rounded, PyElastica's arithmetic.
//!
//! The kernels are written once, generic over the lane type, as a [`Block`]: a body that
//! processes the `L::WIDTH` consecutive items starting at index `k`. [`for_each_block`] runs it
//! on full blocks of the wide type `W` and on the remainder one item at a time. LLVM does not
//! vectorise these loops by itself (too many array streams for its run-time alias checks), hence
//! explicit lanes.
//!
//! [`Avx2`] (`__m256d`, four lanes) is used only from a `#[target_feature(enable = "avx2,fma")]`
//! function that checked the CPU first (see [`crate::sim::Simulation::step`]).

use std::marker::PhantomData;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// Whether this CPU can run the [`Avx2`] lanes: AVX2 with FMA (every AVX2 CPU has both; the
/// fma arithmetic needs the second).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// The instruction set the kernels run on: the one place the CPU's features are read.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// AVX-512F: the [`Avx512`] lanes (8 per vector).
    Avx512,
    /// AVX2 with FMA: the [`Avx2`] lanes (4).
    Avx2,
    /// Baseline instructions: `f64`, one lane.
    Scalar,
}

impl Isa {
    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Scalar => "scalar",
        }
    }
}

/// This CPU's best: AVX-512F, else AVX2 + FMA, else baseline (std caches the CPUID query, so a
/// call per step costs an atomic load).
#[inline]
pub fn isa() -> Isa {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("avx512f") {
            return Isa::Avx512;
        }
        if has_avx2_fma() {
            return Isa::Avx2;
        }
    }
    Isa::Scalar
}

/// a . b as (a0 b0 + a1 b1) + a2 b2, PyElastica's order, the products through [`Lane::mul_add`].
/// Every dot product of the kernels is this one function, so one order holds everywhere.
#[inline(always)]
pub fn dot3<L: Lane>(a: [L; 3], b: [L; 3]) -> L {
    a[2].mul_add(b[2], a[1].mul_add(b[1], a[0] * b[0]))
}

/// a x b, each component a_i b_j - a_j b_i through [`Lane::mul_sub`].
#[inline(always)]
pub fn cross3<L: Lane>(a: [L; 3], b: [L; 3]) -> [L; 3] {
    [a[1].mul_sub(b[2], a[2] * b[1]), a[2].mul_sub(b[0], a[0] * b[2]), a[0].mul_sub(b[1], a[1] * b[0])]
}

/// One or more `f64` processed together.
pub trait Lane:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Div<Output = Self> + Neg<Output = Self>
{
    /// Number of `f64` in the lane.
    const WIDTH: usize;
    fn splat(x: f64) -> Self;
    /// The first `WIDTH` values of `s` (panics if `s` is shorter).
    #[inline(always)]
    fn load(s: &[f64]) -> Self {
        assert!(s.len() >= Self::WIDTH);
        // SAFETY: checked just above.
        unsafe { Self::load_ptr(s.as_ptr()) }
    }
    /// Writes the lane into the first `WIDTH` values of `s` (panics if `s` is shorter).
    #[inline(always)]
    fn store(self, s: &mut [f64]) {
        assert!(s.len() >= Self::WIDTH);
        // SAFETY: checked just above.
        unsafe { self.store_ptr(s.as_mut_ptr()) }
    }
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
    /// self * b + c: two roundings, or one in the default (fma) build.
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        self * b + c
    }
    /// self * b - c: two roundings, or one in the default (fma) build.
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        self * b - c
    }
    /// c - self * b: two roundings, or one in the default (fma) build.
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        c - self * b
    }
    /// Runs `body` on its last `rem < WIDTH` items (after the full blocks). By default one at a
    /// time; a vector type may run one full block ending at `body.len()` that stores only its
    /// last `rem` lanes (its other lanes recompute items already done, from valid data).
    /// # Safety
    /// `rem <= body.len()` and `rem < WIDTH`.
    #[inline(always)]
    unsafe fn run_tail<B: Block>(body: &mut B, rem: usize) {
        let len = body.len();
        for k in len - rem..len {
            // SAFETY: k < len.
            unsafe { body.run::<f64>(k) };
        }
    }
}

impl Lane for f64 {
    const WIDTH: usize = 1;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        x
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
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        f64::mul_add(self, b, c)
    }
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        f64::mul_add(self, b, -c)
    }
    #[cfg(not(feature = "pyelastica-bits"))]
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        f64::mul_add(-self, b, c)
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
    if k < len {
        // SAFETY: len - k < WIDTH items remain.
        unsafe { W::run_tail(body, len - k) };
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
    in3_from(s, 0, len)
}

/// Three read streams from item `offset`, `len` items each.
#[inline(always)]
pub fn in3_from(s: [&[f64]; 3], offset: usize, len: usize) -> [In<'_>; 3] {
    let [x, y, z] = s;
    [In::new(&x[offset..], len), In::new(&y[offset..], len), In::new(&z[offset..], len)]
}

/// Three write streams of `len` items each.
#[inline(always)]
pub fn out3(s: [&mut [f64]; 3], len: usize) -> [Out<'_>; 3] {
    out3_from(s, 0, len)
}

/// Three write streams from item `offset`, `len` items each.
#[inline(always)]
pub fn out3_from(s: [&mut [f64]; 3], offset: usize, len: usize) -> [Out<'_>; 3] {
    let [x, y, z] = s;
    [Out::new(&mut x[offset..], len), Out::new(&mut y[offset..], len), Out::new(&mut z[offset..], len)]
}

/// Nine write streams of the entries of a list of matrices.
#[inline(always)]
pub fn out9(m: &mut [Vec<f64>; 9], len: usize) -> [Out<'_>; 9] {
    let [a, b, c, d, e, f, g, h, i] = m;
    [Out::new(a, len), Out::new(b, len), Out::new(c, len), Out::new(d, len), Out::new(e, len), Out::new(f, len), Out::new(g, len), Out::new(h, len), Out::new(i, len)]
}

/// Streams that outlive the borrow they are made from, for passes set up once and run many
/// times ([`crate::sim::Simulation::run`] builds its step's passes once per call, not once per
/// step). Each is made from its `Vec`'s own pointer ([`Vec::as_ptr`], [`Vec::as_mut_ptr`]: no
/// reference to the buffer is materialised), so short-lived references into the same buffers
/// between two runs of a pass (the boundary conditions, the actuation) leave the streams valid.
///
/// # Safety (every function here)
/// While a stream is in use, its `Vec` is neither reallocated nor dropped, and no reference into
/// its buffer is alive while a pass reads or writes through the stream.
pub mod detached {
    use super::{In, Out};
    use std::marker::PhantomData;

    /// Items `offset .. offset + len` of `v`, read.
    /// # Safety
    /// See the [module](self).
    #[inline(always)]
    #[allow(clippy::ptr_arg)] // `Vec::as_ptr`, not the slice's: see the module's note
    pub unsafe fn input<'a>(v: &Vec<f64>, offset: usize, len: usize) -> In<'a> {
        assert!(v.len() >= offset + len, "kernel stream of {} items, {} needed", v.len(), offset + len);
        // SAFETY: offset <= v.len() (checked just above).
        In { p: unsafe { v.as_ptr().add(offset) }, _slice: PhantomData }
    }

    /// Items `offset .. offset + len` of `v`, written (or read and written).
    /// # Safety
    /// See the [module](self).
    #[inline(always)]
    pub unsafe fn output<'a>(v: &mut Vec<f64>, offset: usize, len: usize) -> Out<'a> {
        assert!(v.len() >= offset + len, "kernel stream of {} items, {} needed", v.len(), offset + len);
        // SAFETY: offset <= v.len() (checked just above).
        Out { p: unsafe { v.as_mut_ptr().add(offset) }, _slice: PhantomData }
    }

}

/// Lane `k` of nine read streams (a matrix, row-major).
/// # Safety
/// As [`In::at`].
#[inline(always)]
pub unsafe fn at9<L: Lane>(q: &[In<'_>; 9], k: usize) -> [L; 9] {
    unsafe { [q[0].at(k), q[1].at(k), q[2].at(k), q[3].at(k), q[4].at(k), q[5].at(k), q[6].at(k), q[7].at(k), q[8].at(k)] }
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
pub use avx512::Avx512;

#[cfg(target_arch = "x86_64")]
mod avx2 {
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
}

#[cfg(target_arch = "x86_64")]
mod avx512 {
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
}

/// A vector lane type that can store only its last `K` values.
pub trait TailStore: Lane {
    /// # Safety
    /// As [`Lane::store_ptr`].
    unsafe fn store_last<const K: usize>(self, p: *mut f64);
}

/// The tail block of a kernel: a `B` lane placed to end at the last item, whose stores write
/// only its last `K` values (the items not done yet); its other lanes recompute done items from
/// valid data and are dropped.
#[derive(Clone, Copy, Debug)]
#[repr(transparent)]
pub struct Last<B, const K: usize>(B);

macro_rules! forward {
    ($tr:ident, $f:ident) => {
        impl<B: TailStore, const K: usize> $tr for Last<B, K> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Last(self.0.$f(o.0))
            }
        }
    };
}
forward!(Add, add);
forward!(Sub, sub);
forward!(Mul, mul);
forward!(Div, div);

impl<B: TailStore, const K: usize> Neg for Last<B, K> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Last(-self.0)
    }
}

impl<B: TailStore, const K: usize> Lane for Last<B, K> {
    const WIDTH: usize = B::WIDTH;
    #[inline(always)]
    fn splat(x: f64) -> Self {
        Last(B::splat(x))
    }
    #[inline(always)]
    unsafe fn load_ptr(p: *const f64) -> Self {
        Last(unsafe { B::load_ptr(p) })
    }
    #[inline(always)]
    unsafe fn store_ptr(self, p: *mut f64) {
        unsafe { self.0.store_last::<K>(p) }
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        Last(self.0.sqrt())
    }
    #[inline(always)]
    fn abs(self) -> Self {
        Last(self.0.abs())
    }
    #[inline(always)]
    fn clamp(self, lo: f64, hi: f64) -> Self {
        Last(Lane::clamp(self.0, lo, hi))
    }
    #[inline(always)]
    fn any_ge(self, limit: f64) -> bool {
        self.0.any_ge(limit)
    }
    #[inline(always)]
    fn all_lt(self, limit: f64) -> bool {
        self.0.all_lt(limit)
    }
    #[inline(always)]
    fn map(self, f: impl Fn(f64) -> f64) -> Self {
        Last(self.0.map(f))
    }
    #[inline(always)]
    fn zip_map(self, other: Self, f: impl Fn(f64, f64) -> f64) -> Self {
        Last(self.0.zip_map(other.0, f))
    }
    #[inline(always)]
    fn zip3_map(self, b: Self, c: Self, f: impl Fn(f64, f64, f64) -> f64) -> Self {
        Last(self.0.zip3_map(b.0, c.0, f))
    }
    #[inline(always)]
    fn mul_add(self, b: Self, c: Self) -> Self {
        Last(self.0.mul_add(b.0, c.0))
    }
    #[inline(always)]
    fn mul_sub(self, b: Self, c: Self) -> Self {
        Last(self.0.mul_sub(b.0, c.0))
    }
    #[inline(always)]
    fn neg_mul_add(self, b: Self, c: Self) -> Self {
        Last(self.0.neg_mul_add(b.0, c.0))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every lane operation of the AVX2 type gives the bits of the scalar one.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_lanes_equal_scalar_lanes() {
        if !has_avx2_fma() {
            return;
        }
        #[target_feature(enable = "avx2,fma")]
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

    /// The AVX-512 type likewise, where the CPU has it.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx512_lanes_equal_scalar_lanes() {
        if !std::arch::is_x86_feature_detected!("avx512f") {
            return;
        }
        #[target_feature(enable = "avx512f")]
        unsafe fn check() {
            let a = [1.5, -0.0, f64::NAN, 3.0e-300, 2.0, -7.5, 1e-320, 4.0];
            let b = [0.1, 7.0, -2.0, -1e300, 2.0, 0.0, -3.0, f64::INFINITY];
            let (va, vb) = (Avx512::load(&a), Avx512::load(&b));
            let ops: [(Avx512, &dyn Fn(f64, f64) -> f64); 8] = [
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
                let mut g = [0.0; 8];
                got.store(&mut g);
                for l in 0..8 {
                    assert_eq!(g[l].to_bits(), want(a[l], b[l]).to_bits(), "op {i} lane {l}");
                }
            }
            assert!(!va.any_ge(5.0) && va.any_ge(4.0));
            assert!(!vb.abs().all_lt(1e301));
        }
        unsafe { check() }
    }

    /// An in-place update x += 1 through the lanes touches every item exactly once, for every
    /// length (full blocks plus each tail size, including lengths below one block).
    #[test]
    fn in_place_blocks_update_every_item_once() {
        struct Increment<'a>(usize, Out<'a>);
        impl Block for Increment<'_> {
            fn len(&self) -> usize {
                self.0
            }
            unsafe fn run<L: Lane>(&mut self, k: usize) {
                unsafe {
                    let x = self.1.at::<L>(k) + L::splat(1.0);
                    self.1.set(k, x);
                }
            }
        }
        fn check<W: Lane>(len: usize) {
            let mut v: Vec<f64> = (0..len).map(|i| i as f64).collect();
            for_each_block::<W, _>(&mut Increment(len, Out::new(&mut v, len)));
            assert_eq!(v, (0..len).map(|i| i as f64 + 1.0).collect::<Vec<_>>(), "len {len}, width {}", W::WIDTH);
        }
        for len in 0..40 {
            check::<f64>(len);
        }
        #[cfg(target_arch = "x86_64")]
        {
            #[target_feature(enable = "avx2,fma")]
            unsafe fn avx2(len: usize) {
                check::<Avx2>(len);
            }
            #[target_feature(enable = "avx512f")]
            unsafe fn avx512(len: usize) {
                check::<Avx512>(len);
            }
            for len in 0..40 {
                if has_avx2_fma() {
                    unsafe { avx2(len) };
                }
                if std::arch::is_x86_feature_detected!("avx512f") {
                    unsafe { avx512(len) };
                }
            }
        }
    }
}
