//! Closest points between the rod's element segments and an obstacle's axis.

use crate::vec3::{dot, norm, V3};

#[inline(always)]
fn clip(x: f64, lo: f64, hi: f64) -> f64 {
    lo.max(x.min(hi))
}

#[inline(always)]
fn out_of(x: f64) -> bool {
    !(0.0..=1.0).contains(&x)
}

#[inline(always)]
fn at(x: V3, e: V3, t: f64) -> V3 {
    [x[0] + e[0] * t, x[1] + e[1] * t, x[2] + e[2] * t]
}

/// The closest points of segments x1 + t e1 and x2 + s e2 (t, s in [0, 1]), found as
/// PyElastica 0.3.3 finds them (`contact_utils._find_min_dist`): the lines' closest points
/// (Cauchy-Binet) when both fall inside, else the best of the four end clamps; parallel
/// segments (|1 - (e1.e2)^2 / (|e1|^2 |e2|^2)| < 1e-6) by projection.
///
/// Returns the vector from segment 1 to segment 2, (x2 + s e2) - (x1 + t e1), and the point
/// x2 + s e2 on segment 2.
pub(crate) fn closest_segment_segment(x1: V3, e1: V3, x2: V3, e2: V3) -> (V3, V3) {
    let e1e1 = dot(e1, e1);
    let e1e2 = dot(e1, e2);
    let e2e2 = dot(e2, e2);
    let x1e1 = dot(x1, e1);
    let x1e2 = dot(x1, e2);
    let x2e1 = dot(e1, x2);
    let x2e2 = dot(x2, e2);
    let (mut s, mut t);
    if (1.0 - e1e2 * e1e2 / (e1e1 * e2e2)).abs() < 1e-6 {
        t = clip((x2e1 - x1e1) / e1e1, 0.0, 1.0);
        s = clip((x1e2 + t * e1e2 - x2e2) / e2e2, 0.0, 1.0);
    } else {
        s = (e1e1 * (x1e2 - x2e2) + e1e2 * (x2e1 - x1e1)) / (e1e1 * e2e2 - e1e2 * e1e2);
        t = (e1e2 * s + x2e1 - x1e1) / e1e1;
        if out_of(s) || out_of(t) {
            let dist = |p: V3, q: V3| norm([p[0] - q[0], p[1] - q[1], p[2] - q[2]]);
            // s = 0: segment 1 against x2.
            s = 0.0;
            t = clip((x2e1 - x1e1) / e1e1, 0.0, 1.0);
            let mut best = dist(at(x1, e1, t), x2);
            // s = 1: against x2 + e2.
            let t1 = clip((x2e1 + e1e2 - x1e1) / e1e1, 0.0, 1.0);
            let d = dist(at(x1, e1, t1), at(x2, e2, 1.0));
            if d < best {
                (s, t, best) = (1.0, t1, d);
            }
            // t = 0: segment 2 against x1.
            let s0 = clip((x1e2 - x2e2) / e2e2, 0.0, 1.0);
            let d = dist(at(x2, e2, s0), x1);
            if d < best {
                (s, t, best) = (s0, 0.0, d);
            }
            // t = 1: against x1 + e1.
            let s1 = clip((x1e2 + e1e2 - x2e2) / e2e2, 0.0, 1.0);
            let d = dist(at(x2, e2, s1), at(x1, e1, 1.0));
            if d < best {
                (s, t) = (s1, 1.0);
            }
        }
    }
    let p2 = at(x2, e2, s);
    let p1 = at(x1, e1, t);
    ([p2[0] - p1[0], p2[1] - p1[1], p2[2] - p1[2]], p2)
}

/// The vector from the closest point of segment x1 + t e1 (t in [0, 1]) to the point c.
pub(crate) fn closest_segment_point(x1: V3, e1: V3, c: V3) -> V3 {
    let e1e1 = dot(e1, e1);
    let t = clip((dot(c, e1) - dot(x1, e1)) / e1e1, 0.0, 1.0);
    let p1 = at(x1, e1, t);
    [c[0] - p1[0], c[1] - p1[1], c[2] - p1[2]]
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    /// Brute force: the minimum over a fine grid of (t, s), refined.
    fn brute(x1: V3, e1: V3, x2: V3, e2: V3) -> f64 {
        let n = 400;
        let mut best = f64::INFINITY;
        for i in 0..=n {
            for j in 0..=n {
                let (t, s) = (i as f64 / n as f64, j as f64 / n as f64);
                let p = at(x1, e1, t);
                let q = at(x2, e2, s);
                best = best.min(norm([q[0] - p[0], q[1] - p[1], q[2] - p[2]]));
            }
        }
        best
    }

    #[test]
    fn crossing_segments_meet_at_their_midpoints() {
        let (d, p) = closest_segment_segment([-1.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, -1.0, 0.5], [0.0, 2.0, 0.0]);
        assert_eq!(d, [0.0, 0.0, 0.5]);
        assert_eq!(p, [0.0, 0.0, 0.5]);
    }

    #[test]
    fn parallel_segments_are_their_offset_apart() {
        let (d, _) = closest_segment_segment([0.0, 0.0, 0.0], [0.0, 0.0, 1.0], [0.3, 0.0, 0.2], [0.0, 0.0, 2.0]);
        assert!((norm(d) - 0.3).abs() < 1e-15);
    }

    #[test]
    fn point_beyond_the_end_is_measured_from_the_end() {
        let d = closest_segment_point([0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 1.0, 0.0]);
        assert_eq!(d, [1.0, 1.0, 0.0]);
    }

    proptest! {
        /// The distance is the true minimum (to the grid's resolution, 1/400 of each segment),
        /// and never below it.
        #[test]
        fn the_distance_is_the_minimum_over_both_segments(
            x1 in prop::array::uniform3(-1.0f64..1.0), e1 in prop::array::uniform3(-1.0f64..1.0),
            x2 in prop::array::uniform3(-1.0f64..1.0), e2 in prop::array::uniform3(-1.0f64..1.0),
        ) {
            prop_assume!(norm(e1) > 0.1 && norm(e2) > 0.1);
            let (d, _) = closest_segment_segment(x1, e1, x2, e2);
            let b = brute(x1, e1, x2, e2);
            let grid = 0.5 * (norm(e1) + norm(e2)) / 400.0;
            prop_assert!(norm(d) <= b + 1e-12, "{} > brute {}", norm(d), b);
            prop_assert!(norm(d) >= b - grid, "{} < brute {} - {}", norm(d), b, grid);
        }
    }
}
