//! The network's matrix products in one fixed summation order, so a trained policy has the
//! same bits on every CPU, lane width and thread count.
//!
//! Every output entry is `c_ij = fma(a_i(k-1), b_(k-1)j, ... fma(a_i1, b_1j, fma(a_i0, b_0j, 0)))`:
//! one fused multiply-add per product (IEEE fusedMultiplyAdd, rounded once: the same bits
//! wherever it runs, in every build), the inner index in increasing order. The lanes run across
//! the output's columns `j` (each lane holds a different entry), never across the sum, so a lane
//! of 1, 4 or 8 gives the same bits. A general GEMM (matrixmultiply, BLAS) picks its kernel and
//! blocking per CPU, and with them the order of the sum. (On a CPU without FMA the scalar path
//! calls a software fma: the same bits, slower.)
//!
//! Register blocking: 4 rows x 2 vectors of outputs per pass over the inner index, one
//! broadcast of `a` and one load of `b` feeding each product.

use super::{isa, Isa, Lane};

/// Rows of `c` per block.
const ROWS: usize = 4;
/// Vectors of `c`'s columns per block.
const VECS: usize = 2;

/// One product `c = a b` (or `c += a b`), with `a`'s strides so that `a^T` needs no copy.
/// `c` is m x n row-major, `b` is k x n row-major; `a_ip` is `a[i * a_row + p * a_inner]`.
#[derive(Clone, Copy)]
struct Product<'a> {
    a: &'a [f64],
    a_row: usize,
    a_inner: usize,
    b: &'a [f64],
    m: usize,
    k: usize,
    n: usize,
    accumulate: bool,
}

impl Product<'_> {
    fn check(&self, c: &[f64]) {
        let Product { a, a_row, a_inner, b, m, k, n, .. } = *self;
        assert_eq!(b.len(), k * n, "b must be k x n");
        assert_eq!(c.len(), m * n, "c must be m x n");
        if m > 0 && k > 0 {
            assert!((m - 1) * a_row + (k - 1) * a_inner < a.len(), "a is too short for m x k");
        }
    }

    /// The block of `R` rows from `i` and `V` lanes of `L` from column `j`.
    #[inline(always)]
    fn block<L: Lane, const R: usize, const V: usize>(&self, c: &mut [f64], i: usize, j: usize) {
        assert!(i + R <= self.m && j + V * L::WIDTH <= self.n);
        let mut acc = [[L::splat(0.0); V]; R];
        let (a, b) = (self.a.as_ptr(), self.b.as_ptr());
        for p in 0..self.k {
            let mut bv = [L::splat(0.0); V];
            for (v, x) in bv.iter_mut().enumerate() {
                // SAFETY: p < k and j + V WIDTH <= n, and `check` found b to be k x n.
                *x = unsafe { L::load_ptr(b.add(p * self.n + j + v * L::WIDTH)) };
            }
            for (r, row) in acc.iter_mut().enumerate() {
                // SAFETY: i + r < m and p < k, and `check` found a long enough for m x k.
                let ar = L::splat(unsafe { *a.add((i + r) * self.a_row + p * self.a_inner) });
                for (x, bx) in row.iter_mut().zip(bv) {
                    *x = ar.fused_mul_add(bx, *x);
                }
            }
        }
        for (r, row) in acc.iter().enumerate() {
            for (v, x) in row.iter().enumerate() {
                let out = &mut c[(i + r) * self.n + j + v * L::WIDTH..];
                let x = if self.accumulate { L::load(out) + *x } else { *x };
                x.store(out);
            }
        }
    }

    /// Columns `j0..` of rows `i..i + R`: wide blocks of `V` vectors, then single vectors, then
    /// single columns.
    #[inline(always)]
    fn rows<L: Lane, const R: usize>(&self, c: &mut [f64], i: usize) {
        let mut j = 0;
        while j + VECS * L::WIDTH <= self.n {
            self.block::<L, R, VECS>(c, i, j);
            j += VECS * L::WIDTH;
        }
        while j + L::WIDTH <= self.n {
            self.block::<L, R, 1>(c, i, j);
            j += L::WIDTH;
        }
        while j < self.n {
            self.block::<f64, R, 1>(c, i, j);
            j += 1;
        }
    }

    #[inline(always)]
    fn run<L: Lane>(&self, c: &mut [f64]) {
        let mut i = 0;
        while i + ROWS <= self.m {
            self.rows::<L, ROWS>(c, i);
            i += ROWS;
        }
        while i < self.m {
            self.rows::<L, 1>(c, i);
            i += 1;
        }
    }

    /// The product on the lanes of `isa` (panics if this CPU lacks it).
    fn dispatch(&self, c: &mut [f64], isa: Isa) {
        self.check(c);
        assert!(isa.available(), "{isa:?} is not available on this CPU");
        match isa {
            // SAFETY: checked just above.
            #[cfg(target_arch = "x86_64")]
            Isa::Avx512 => unsafe { self.run_avx512(c) },
            #[cfg(target_arch = "x86_64")]
            Isa::Avx2 => unsafe { self.run_avx2(c) },
            _ => self.run::<f64>(c),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn run_avx512(&self, c: &mut [f64]) {
        self.run::<super::Avx512>(c)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_avx2(&self, c: &mut [f64]) {
        self.run::<super::Avx2>(c)
    }
}

/// `c = a b` (m x n) for row-major `a` (m x k) and `b` (k x n).
pub(crate) fn matmul(a: &[f64], b: &[f64], c: &mut [f64], m: usize, k: usize, n: usize) {
    Product { a, a_row: k, a_inner: 1, b, m, k, n, accumulate: false }.dispatch(c, isa());
}

/// `c += a^T b` (k x n) for row-major `a` (m x k) and `b` (m x n): the sum runs over the m rows,
/// in order, and is added to `c` once.
pub(crate) fn matmul_tn_add(a: &[f64], b: &[f64], c: &mut [f64], m: usize, k: usize, n: usize) {
    Product { a, a_row: 1, a_inner: k, b, m: k, k: m, n, accumulate: true }.dispatch(c, isa());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::rng::Rng;

    fn random(len: usize, rng: &mut Rng) -> Vec<f64> {
        (0..len).map(|_| rng.normal()).collect()
    }

    /// The definition, one entry at a time (fused multiply-adds in order).
    fn naive(a: &[f64], b: &[f64], m: usize, k: usize, n: usize) -> Vec<f64> {
        let mut c = vec![0.0; m * n];
        for i in 0..m {
            for j in 0..n {
                let mut s = 0.0f64;
                for p in 0..k {
                    s = a[i * k + p].mul_add(b[p * n + j], s);
                }
                c[i * n + j] = s;
            }
        }
        c
    }

    fn isas() -> Vec<Isa> {
        Isa::ALL.into_iter().filter(|i| i.available()).collect()
    }

    /// Every lane width gives the bits of the naive sum, for shapes that exercise every
    /// block and tail (rows not a multiple of 4, columns not a multiple of 8 or 16).
    #[test]
    fn every_isa_gives_the_naive_bits() {
        let mut rng = Rng::new(7);
        for (m, k, n) in [(1, 1, 1), (3, 5, 7), (4, 40, 64), (60, 64, 64), (15, 64, 12), (61, 64, 1), (9, 3, 33), (64, 52, 128), (64, 128, 12), (64, 12, 128), (64, 128, 52)] {
            let a = random(m * k, &mut rng);
            let b = random(k * n, &mut rng);
            let want = naive(&a, &b, m, k, n);
            for isa in isas() {
                let mut c = vec![f64::NAN; m * n];
                Product { a: &a, a_row: k, a_inner: 1, b: &b, m, k, n, accumulate: false }.dispatch(&mut c, isa);
                let same = c.iter().zip(&want).all(|(x, y)| x.to_bits() == y.to_bits());
                assert!(same, "{isa:?} {m}x{k}x{n}");
            }
        }
    }

    /// `c += a^T b` is `c + naive(a^T, b)`, the sum added once, on every lane width.
    #[test]
    fn transposed_accumulate_gives_the_naive_bits() {
        let mut rng = Rng::new(8);
        for (m, k, n) in [(60, 40, 64), (15, 64, 64), (7, 5, 12), (240, 64, 1), (64, 52, 128), (64, 128, 128), (64, 128, 12)] {
            let a = random(m * k, &mut rng);
            let b = random(m * n, &mut rng);
            let c0 = random(k * n, &mut rng);
            let at: Vec<f64> = (0..k * m).map(|x| a[(x % m) * k + x / m]).collect();
            let want: Vec<f64> = naive(&at, &b, k, m, n).iter().zip(&c0).map(|(s, c)| c + s).collect();
            for isa in isas() {
                let mut c = c0.clone();
                Product { a: &a, a_row: 1, a_inner: k, b: &b, m: k, k: m, n, accumulate: true }.dispatch(&mut c, isa);
                let same = c.iter().zip(&want).all(|(x, y)| x.to_bits() == y.to_bits());
                assert!(same, "{isa:?} {m}x{k}x{n}");
            }
        }
    }
}
