//! Structure-of-arrays storage: one contiguous, cache-line aligned array ([`AlignedVec`]) per
//! component, so the kernels' loops over elements run on contiguous data and vectorise (8
//! elements per AVX-512 instruction, 4 per AVX2).

pub use crate::lanes::AlignedVec;
use crate::vec3::{M3, V3};

/// A list of 3-vectors stored as three component arrays.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Vectors {
    pub x: AlignedVec,
    pub y: AlignedVec,
    pub z: AlignedVec,
}

impl Vectors {
    pub fn zeros(n: usize) -> Self {
        Self { x: AlignedVec::zeros(n), y: AlignedVec::zeros(n), z: AlignedVec::zeros(n) }
    }

    pub fn from_fn(n: usize, f: impl Fn(usize) -> V3) -> Self {
        let mut v = Self::zeros(n);
        for i in 0..n {
            v.set(i, f(i));
        }
        v
    }

    pub fn len(&self) -> usize {
        self.x.len()
    }

    pub fn is_empty(&self) -> bool {
        self.x.is_empty()
    }

    #[inline(always)]
    pub fn get(&self, i: usize) -> V3 {
        [self.x[i], self.y[i], self.z[i]]
    }

    #[inline(always)]
    pub fn set(&mut self, i: usize, v: V3) {
        self.x[i] = v[0];
        self.y[i] = v[1];
        self.z[i] = v[2];
    }

    pub fn fill(&mut self, v: V3) {
        self.x.fill(v[0]);
        self.y.fill(v[1]);
        self.z.fill(v[2]);
    }

    /// The vectors as `[x, y, z]` arrays (allocates; for output and tests).
    pub fn to_vec(&self) -> Vec<V3> {
        (0..self.len()).map(|i| self.get(i)).collect()
    }

    /// The three component slices, mutable.
    #[inline(always)]
    pub fn parts_mut(&mut self) -> [&mut [f64]; 3] {
        [&mut self.x, &mut self.y, &mut self.z]
    }

    /// The three component slices.
    #[inline(always)]
    pub fn parts(&self) -> [&[f64]; 3] {
        [&self.x, &self.y, &self.z]
    }
}

/// A list of 3x3 matrices: `m[3 i + j][k]` is entry (i, j) of matrix k.
#[derive(Clone, Debug, PartialEq)]
pub struct Frames {
    pub m: [AlignedVec; 9],
}

impl Frames {
    pub fn zeros(n: usize) -> Self {
        Self { m: std::array::from_fn(|_| AlignedVec::zeros(n)) }
    }

    pub fn len(&self) -> usize {
        self.m[0].len()
    }

    pub fn is_empty(&self) -> bool {
        self.m[0].is_empty()
    }

    #[inline(always)]
    pub fn get(&self, k: usize) -> M3 {
        std::array::from_fn(|i| std::array::from_fn(|j| self.m[3 * i + j][k]))
    }

    #[inline(always)]
    pub fn set(&mut self, k: usize, q: M3) {
        for i in 0..3 {
            for j in 0..3 {
                self.m[3 * i + j][k] = q[i][j];
            }
        }
    }
}

/// Kernel streams over whole component arrays ([`crate::lanes::detached`] streams, one per
/// component): the storage side of the kernels, so `lanes` needs nothing of this module.
pub(crate) mod detached {
    use super::{Frames, Vectors};
    use crate::lanes::detached::{input, output};
    use crate::lanes::{In, Out};

    /// The x, y, z streams of `v` from item `offset`.
    /// # Safety
    /// See [`crate::lanes::detached`].
    #[inline(always)]
    pub unsafe fn input3<'a>(v: &Vectors, offset: usize, len: usize) -> [In<'a>; 3] {
        unsafe { [input(&v.x, offset, len), input(&v.y, offset, len), input(&v.z, offset, len)] }
    }

    /// # Safety
    /// See [`crate::lanes::detached`].
    #[inline(always)]
    pub unsafe fn output3<'a>(v: &mut Vectors, offset: usize, len: usize) -> [Out<'a>; 3] {
        unsafe { [output(&mut v.x, offset, len), output(&mut v.y, offset, len), output(&mut v.z, offset, len)] }
    }

    /// The nine entry streams of a list of matrices from item `offset`.
    /// # Safety
    /// See [`crate::lanes::detached`].
    #[inline(always)]
    pub unsafe fn input9<'a>(f: &Frames, offset: usize, len: usize) -> [In<'a>; 9] {
        let at = |i: usize| unsafe { input(&f.m[i], offset, len) };
        [at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7), at(8)]
    }

    /// # Safety
    /// See [`crate::lanes::detached`].
    #[inline(always)]
    pub unsafe fn output9<'a>(f: &mut Frames, len: usize) -> [Out<'a>; 9] {
        let [a, b, c, d, e, g, h, i, j] = &mut f.m;
        unsafe {
            [
                output(a, 0, len),
                output(b, 0, len),
                output(c, 0, len),
                output(d, 0, len),
                output(e, 0, len),
                output(g, 0, len),
                output(h, 0, len),
                output(i, 0, len),
                output(j, 0, len),
            ]
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn get_set_round_trip() {
        let mut v = Vectors::zeros(3);
        v.set(1, [1.0, 2.0, 3.0]);
        assert_eq!(v.get(1), [1.0, 2.0, 3.0]);
        assert_eq!(v.to_vec()[0], [0.0; 3]);
        let mut f = Frames::zeros(2);
        let q = [[1.0, 2.0, 3.0], [4.0, 5.0, 6.0], [7.0, 8.0, 9.0]];
        f.set(1, q);
        assert_eq!(f.get(1), q);
        assert_eq!(f.m[5][1], 6.0);
    }
}
