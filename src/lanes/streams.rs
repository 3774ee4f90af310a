//! Kernel bodies and their data: a [`Block`] runs over checked read and write streams ([`In`],
//! [`Out`]) of `f64` arrays, one lane at a time.

use super::{AlignedVec, Lane};
use std::marker::PhantomData;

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
pub fn out9(m: &mut [AlignedVec; 9], len: usize) -> [Out<'_>; 9] {
    let [a, b, c, d, e, f, g, h, i] = m;
    [Out::new(a, len), Out::new(b, len), Out::new(c, len), Out::new(d, len), Out::new(e, len), Out::new(f, len), Out::new(g, len), Out::new(h, len), Out::new(i, len)]
}

/// Streams that outlive the borrow they are made from, for passes set up once and run many
/// times ([`crate::sim::Simulation::run`] builds its step's passes once per call, not once per
/// step). Each is made from its array's own pointer ([`AlignedVec::as_ptr`], [`AlignedVec::as_mut_ptr`]: no
/// reference to the buffer is materialised), so short-lived references into the same buffers
/// between two runs of a pass (the boundary conditions, the actuation) leave the streams valid.
///
/// # Safety (every function here)
/// While a stream is in use, its array is neither reallocated nor dropped, and no reference into
/// its buffer is alive while a pass reads or writes through the stream.
pub mod detached {
    use super::{AlignedVec, In, Out};
    use std::marker::PhantomData;

    /// Items `offset .. offset + len` of `v`, read.
    /// # Safety
    /// See the [module](self).
    #[inline(always)]
    pub unsafe fn input<'a>(v: &AlignedVec, offset: usize, len: usize) -> In<'a> {
        assert!(v.len() >= offset + len, "kernel stream of {} items, {} needed", v.len(), offset + len);
        // SAFETY: offset <= v.len() (checked just above).
        In { p: unsafe { v.as_ptr().add(offset) }, _slice: PhantomData }
    }

    /// Items `offset .. offset + len` of `v`, written (or read and written).
    /// # Safety
    /// See the [module](self).
    #[inline(always)]
    pub unsafe fn output<'a>(v: &mut AlignedVec, offset: usize, len: usize) -> Out<'a> {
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
