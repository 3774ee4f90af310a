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
//!
//! Files: this one (the [`Lane`] trait, its scalar `f64` impl, the CPU's instruction set
//! [`isa`], `dot3` / `cross3`), `streams.rs` (kernel bodies, checked and detached streams),
//! `tail.rs` (the masked tail block), `avx2.rs`, `avx512.rs` (the vector lanes), `gemm.rs` (the
//! network's matrix products on the same lanes).

use std::ops::{Add, Div, Mul, Neg, Sub};

/// Whether this CPU can run the [`Avx2`] lanes: AVX2 with FMA (every AVX2 CPU has both; the
/// fma arithmetic needs the second).
#[cfg(target_arch = "x86_64")]
#[inline]
pub fn has_avx2_fma() -> bool {
    std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma")
}

/// The instruction set the kernels run on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Isa {
    /// AVX-512F: the [`Avx512`] lanes (8 per vector).
    Avx512,
    /// AVX2 with FMA: the [`Avx2`] lanes (4).
    Avx2,
    /// Baseline instructions: `f64`, one lane.
    Scalar,
}

/// The environment variable that forces an instruction set: `scalar`, `avx2` or `avx512`.
pub const ISA_VAR: &str = "SOFTROD_ISA";

impl Isa {
    /// Every instruction set, narrowest first.
    pub const ALL: [Isa; 3] = [Isa::Scalar, Isa::Avx2, Isa::Avx512];

    pub fn name(self) -> &'static str {
        match self {
            Isa::Avx512 => "avx512",
            Isa::Avx2 => "avx2",
            Isa::Scalar => "scalar",
        }
    }

    /// Whether this CPU runs it (the one place the CPU's features are read).
    pub fn available(self) -> bool {
        match self {
            Isa::Scalar => true,
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => has_avx2_fma(),
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => std::arch::is_x86_feature_detected!("avx512f"),
            #[cfg(not(target_arch = "x86_64"))]
            _ => false,
        }
    }

    /// This CPU's best: AVX-512F, else AVX2 + FMA, else baseline.
    pub fn detected() -> Isa {
        [Isa::Avx512, Isa::Avx2].into_iter().find(|i| i.available()).unwrap_or(Isa::Scalar)
    }

    /// The instruction set [`ISA_VAR`] asks for (this CPU's best when it is unset or empty), or
    /// an error naming the variable, its value and what this CPU allows.
    pub fn from_env() -> Result<Isa, crate::error::ConfigError> {
        let value = match std::env::var(ISA_VAR) {
            Ok(v) if !v.trim().is_empty() => v,
            Ok(_) | Err(std::env::VarError::NotPresent) => return Ok(Isa::detected()),
            Err(std::env::VarError::NotUnicode(v)) => {
                return Err(Self::refused(format!("{v:?}")));
            }
        };
        match Isa::ALL.into_iter().find(|i| i.name() == value.trim()) {
            Some(i) if i.available() => Ok(i),
            _ => Err(Self::refused(format!("{value:?}"))),
        }
    }

    fn refused(value: String) -> crate::error::ConfigError {
        let here: Vec<&str> = Isa::ALL.into_iter().filter(|i| i.available()).map(Isa::name).collect();
        crate::error::ConfigError::new(
            format!("{ISA_VAR} (environment variable)"),
            value,
            format!("one of the instruction sets this CPU has: {} (or unset: the best)", here.join(", ")),
        )
    }
}

/// The instruction set in force for the whole process: [`ISA_VAR`]'s, read once, or this CPU's
/// best. A value this CPU cannot run is never used: [`Isa::from_env`] reports it (every
/// `Simulation::new` and `Ppo::new` calls it) and the kernels fall back to the CPU's best, so a
/// refused value cannot reach an instruction the CPU lacks. Cached: a call per step costs an
/// atomic load.
#[inline]
pub fn isa() -> Isa {
    static IN_FORCE: std::sync::OnceLock<Isa> = std::sync::OnceLock::new();
    *IN_FORCE.get_or_init(|| Isa::from_env().unwrap_or_else(|_| Isa::detected()))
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
    /// self * b + c rounded once (IEEE fusedMultiplyAdd) in every build: the networks'
    /// arithmetic ([`gemm`]), independent of the physics' `pyelastica-bits`.
    fn fused_mul_add(self, b: Self, c: Self) -> Self;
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
    fn fused_mul_add(self, b: Self, c: Self) -> Self {
        f64::mul_add(self, b, c)
    }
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

pub mod aligned;
pub(crate) mod gemm;
pub(crate) mod tanh;
mod streams;
mod tail;
#[cfg(target_arch = "x86_64")]
mod avx2;
#[cfg(target_arch = "x86_64")]
mod avx512;

pub use aligned::AlignedVec;
pub use streams::*;
pub use tail::{Last, TailStore};
#[cfg(target_arch = "x86_64")]
pub use avx2::Avx2;
#[cfg(target_arch = "x86_64")]
pub use avx512::Avx512;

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
