//! [`AlignedVec`]: a fixed-length `f64` array whose first item starts a 64-byte cache line.
//!
//! A kernel reads its streams from items 0, W, 2W, ... (W = 8 lanes on AVX-512, 4 on AVX2). With
//! the first item on a 64-byte boundary every AVX-512 load and store of items 8k .. 8k + 8 is one
//! cache line; from the allocator's usual 16-byte boundary three in four of them straddle two
//! lines, each such access costing a second one. The bits are the same either way; the time is
//! not (`docs/performance.md`).

use std::fmt;
use std::ops::{Deref, DerefMut};

/// Bytes of one cache line (and of one AVX-512 vector).
pub const ALIGN_BYTES: usize = 64;
/// Items of slack a buffer needs so that some item in it starts a line.
const SLACK: usize = ALIGN_BYTES / std::mem::size_of::<f64>() - 1;

/// A fixed-length list of `f64` whose first item is 64-byte aligned. It reads and writes as a
/// slice (`Deref<Target = [f64]>`); its length never changes. Made from safe parts: a `Vec`
/// over-allocated by 7 items and the offset of its first aligned item.
#[derive(Default)]
pub struct AlignedVec {
    buf: Vec<f64>,
    offset: usize,
    len: usize,
}

impl AlignedVec {
    /// `len` copies of `value`.
    pub fn filled(value: f64, len: usize) -> Self {
        let buf = vec![value; len + SLACK];
        // `align_offset` may give up (usize::MAX); the list is then unaligned, still correct.
        let offset = buf.as_ptr().align_offset(ALIGN_BYTES).min(SLACK);
        Self { buf, offset, len }
    }

    /// `len` zeros.
    pub fn zeros(len: usize) -> Self {
        Self::filled(0.0, len)
    }

    /// A copy of `items`.
    pub fn from_slice(items: &[f64]) -> Self {
        let mut v = Self::zeros(items.len());
        v.copy_from_slice(items);
        v
    }

    /// The items as a `Vec` (allocates).
    pub fn to_vec(&self) -> Vec<f64> {
        self.deref().to_vec()
    }

    /// Pointer to the first item, from the buffer's own pointer ([`Vec::as_ptr`]: no reference
    /// to the items is made, as the kernels' detached streams need).
    #[inline(always)]
    pub fn as_ptr(&self) -> *const f64 {
        self.buf.as_ptr().wrapping_add(self.offset)
    }

    /// Mutable pointer to the first item, likewise from [`Vec::as_mut_ptr`].
    #[inline(always)]
    pub fn as_mut_ptr(&mut self) -> *mut f64 {
        self.buf.as_mut_ptr().wrapping_add(self.offset)
    }

    /// The number of items.
    #[inline(always)]
    pub fn len(&self) -> usize {
        self.len
    }

    /// True for no items.
    #[inline(always)]
    pub fn is_empty(&self) -> bool {
        self.len == 0
    }
}

impl Deref for AlignedVec {
    type Target = [f64];
    #[inline(always)]
    fn deref(&self) -> &[f64] {
        &self.buf[self.offset..self.offset + self.len]
    }
}

impl DerefMut for AlignedVec {
    #[inline(always)]
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.buf[self.offset..self.offset + self.len]
    }
}

/// A clone is a new allocation, aligned on its own (a copied offset would not be).
impl Clone for AlignedVec {
    fn clone(&self) -> Self {
        Self::from_slice(self)
    }
}

impl PartialEq for AlignedVec {
    fn eq(&self, other: &Self) -> bool {
        self.deref() == other.deref()
    }
}

impl PartialEq<Vec<f64>> for AlignedVec {
    fn eq(&self, other: &Vec<f64>) -> bool {
        self.deref() == other.as_slice()
    }
}

impl PartialEq<[f64]> for AlignedVec {
    fn eq(&self, other: &[f64]) -> bool {
        self.deref() == other
    }
}

impl fmt::Debug for AlignedVec {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.deref().fmt(f)
    }
}

impl From<Vec<f64>> for AlignedVec {
    fn from(v: Vec<f64>) -> Self {
        Self::from_slice(&v)
    }
}

impl From<&[f64]> for AlignedVec {
    fn from(v: &[f64]) -> Self {
        Self::from_slice(v)
    }
}

impl FromIterator<f64> for AlignedVec {
    fn from_iter<I: IntoIterator<Item = f64>>(iter: I) -> Self {
        Self::from(iter.into_iter().collect::<Vec<f64>>())
    }
}

impl<'a> IntoIterator for &'a AlignedVec {
    type Item = &'a f64;
    type IntoIter = std::slice::Iter<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

impl<'a> IntoIterator for &'a mut AlignedVec {
    type Item = &'a mut f64;
    type IntoIter = std::slice::IterMut<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter_mut()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_item_starts_a_cache_line_and_clones_realign() {
        for len in [0, 1, 7, 8, 31, 100] {
            let v: AlignedVec = (0..len).map(|i| i as f64).collect();
            assert_eq!(v.len(), len);
            assert_eq!(v.as_ptr() as usize % ALIGN_BYTES, 0, "len {len}");
            assert_eq!(&v[..], &(0..len).map(|i| i as f64).collect::<Vec<_>>()[..]);
            let w = v.clone();
            assert_eq!(w.as_ptr() as usize % ALIGN_BYTES, 0);
            assert_eq!(w, v);
        }
    }

    #[test]
    fn writes_through_the_slice_and_the_pointer_agree() {
        let mut v = AlignedVec::zeros(5);
        v[2] = 3.0;
        // SAFETY: item 4 of 5.
        unsafe { *v.as_mut_ptr().add(4) = 7.0 };
        assert_eq!(v.to_vec(), vec![0.0, 0.0, 3.0, 0.0, 7.0]);
        assert_eq!(AlignedVec::filled(1.5, 2).to_vec(), vec![1.5, 1.5]);
    }
}
