//! Discrete operators between the three staggered grids of a rod: nodes (n+1), elements (n)
//! and Voronoi points (n-1, the interior nodes).
//!
//! Both operators map m values onto m + 1 with zero padding at the ends. The kernels keep their
//! inputs in arrays with a zero at each end (`p_0 = p_(m+1) = 0`, value i at `p_(i+1)`), so the
//! operators become branch-free stencils of the two neighbours `p_j` (lower) and `p_(j+1)`
//! (upper), for one value or a SIMD lane of them.

use crate::lanes::Lane;

/// Two-point difference at output j of a zero-padded array: `p_(j+1) - p_j`, i.e.
/// `out_0 = in_0`, `out_j = in_j - in_(j-1)`, `out_m = -in_(m-1)`.
/// Elements -> nodes for the internal force, Voronoi -> elements for the bending couple.
#[inline(always)]
pub fn difference<L: Lane>(lower: L, upper: L) -> L {
    upper - lower
}

/// Trapezoid quadrature at output j of a zero-padded array: `(p_(j+1) + p_j) / 2`, i.e.
/// `out_0 = in_0 / 2`, `out_j = (in_j + in_(j-1)) / 2`, `out_m = in_(m-1) / 2`.
#[inline(always)]
pub fn trapezoid<L: Lane>(lower: L, upper: L) -> L {
    L::splat(0.5) * (upper + lower)
}


#[cfg(test)]
mod tests {
    use super::*;

    fn pad(v: &[f64]) -> Vec<f64> {
        let mut p = vec![0.0];
        p.extend_from_slice(v);
        p.push(0.0);
        p
    }

    #[test]
    fn difference_of_a_constant_only_has_end_terms() {
        let p = pad(&[2.0; 4]);
        let out: Vec<f64> = (0..5).map(|j| difference(p[j], p[j + 1])).collect();
        assert_eq!(out, vec![2.0, 0.0, 0.0, 0.0, -2.0]);
        // The sum telescopes to zero: internal forces are self-equilibrated.
        assert_eq!(out.iter().sum::<f64>(), 0.0);
    }

    #[test]
    fn difference_of_a_ramp() {
        let p = pad(&[0.0, 1.0, 2.0]);
        let out: Vec<f64> = (0..4).map(|j| difference(p[j], p[j + 1])).collect();
        assert_eq!(out, vec![0.0, 1.0, 1.0, -2.0]);
    }

    #[test]
    fn trapezoid_conserves_the_sum() {
        let v = [0.5, 1.5, 2.5, 3.5, 4.5];
        let p = pad(&v);
        let out: Vec<f64> = (0..6).map(|j| trapezoid(p[j], p[j + 1])).collect();
        assert!((out.iter().sum::<f64>() - v.iter().sum::<f64>()).abs() < 1e-12);
        assert_eq!(out[0], 0.25);
        assert_eq!(out[2], 2.0);
        assert_eq!(out[5], 2.25);
    }
}
