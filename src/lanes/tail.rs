//! The tail of a kernel loop: a full-width lane placed to end at the last item that stores
//! only the items not done yet ([`Last`]).

use super::Lane;
use std::ops::{Add, Div, Mul, Neg, Sub};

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
    fn fused_mul_add(self, b: Self, c: Self) -> Self {
        Last(self.0.fused_mul_add(b.0, c.0))
    }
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
