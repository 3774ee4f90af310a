//! Discrete operators between the three staggered grids of a rod: nodes (n+1),
//! elements (n) and Voronoi points (n-1, the interior nodes).

use crate::vec3::V3;

/// Two-point difference onto a grid one longer, with zero padding at both ends:
/// `out_0 = in_0`, `out_j = in_j - in_(j-1)`, `out_last = -in_(last)`.
///
/// Elements -> nodes for the internal force, Voronoi -> elements for the bending couple.
#[inline(always)]
pub fn two_point_difference(input: &[V3], out: &mut [V3]) {
    let m = input.len();
    debug_assert_eq!(out.len(), m + 1);
    out[0] = input[0];
    for j in 1..m {
        let (a, b) = (input[j], input[j - 1]);
        out[j] = [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    }
    let l = input[m - 1];
    out[m] = [-l[0], -l[1], -l[2]];
}

/// Trapezoid quadrature onto a grid one longer, zero padded:
/// `out_0 = in_0 / 2`, `out_j = (in_j + in_(j-1)) / 2`, `out_last = in_last / 2`.
#[inline(always)]
pub fn trapezoid(input: &[V3], out: &mut [V3]) {
    let m = input.len();
    debug_assert_eq!(out.len(), m + 1);
    let f = input[0];
    out[0] = [0.5 * f[0], 0.5 * f[1], 0.5 * f[2]];
    for j in 1..m {
        let (a, b) = (input[j], input[j - 1]);
        out[j] = [0.5 * (a[0] + b[0]), 0.5 * (a[1] + b[1]), 0.5 * (a[2] + b[2])];
    }
    let l = input[m - 1];
    out[m] = [0.5 * l[0], 0.5 * l[1], 0.5 * l[2]];
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn difference_of_a_constant_only_has_end_terms() {
        let input = vec![[1.0, 2.0, 3.0]; 4];
        let mut out = vec![[9.0; 3]; 5];
        two_point_difference(&input, &mut out);
        assert_eq!(out[0], [1.0, 2.0, 3.0]);
        for o in &out[1..4] {
            assert_eq!(*o, [0.0; 3]);
        }
        assert_eq!(out[4], [-1.0, -2.0, -3.0]);
        // The sum telescopes to zero: internal forces are self-equilibrated.
        let s: f64 = out.iter().map(|v| v[0]).sum();
        assert_eq!(s, 0.0);
    }

    #[test]
    fn difference_of_a_ramp() {
        let input: Vec<V3> = (0..3).map(|k| [k as f64, 0.0, 0.0]).collect();
        let mut out = vec![[0.0; 3]; 4];
        two_point_difference(&input, &mut out);
        let xs: Vec<f64> = out.iter().map(|v| v[0]).collect();
        assert_eq!(xs, vec![0.0, 1.0, 1.0, -2.0]);
    }

    #[test]
    fn trapezoid_conserves_the_sum() {
        let input: Vec<V3> = (0..5).map(|k| [k as f64 + 0.5, -(k as f64), 2.0]).collect();
        let mut out = vec![[0.0; 3]; 6];
        trapezoid(&input, &mut out);
        for i in 0..3 {
            let a: f64 = input.iter().map(|v| v[i]).sum();
            let b: f64 = out.iter().map(|v| v[i]).sum();
            assert!((a - b).abs() < 1e-12);
        }
        assert_eq!(out[0], [0.25, 0.0, 1.0]);
        assert_eq!(out[2], [2.0, -1.5, 2.0]);
        assert_eq!(out[5], [2.25, -2.0, 1.0]);
    }
}
