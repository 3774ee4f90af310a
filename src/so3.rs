//! Rotation maps on SO(3): the exponential used by the time stepper and the logarithm used
//! for the curvature.
//!
//! Conventions (PyElastica's): a director matrix `Q` has the directors d1, d2, d3 as its rows,
//! so `Q v_global = v_local`. Angular velocities and curvatures are in local components.

use crate::lanes::Lane;
use crate::vec3::{dot, M3, V3};

/// `exp(-[v]x)`, the matrix that turns a director matrix by the local rotation vector `v`:
/// `Q <- exp(-[v]x) Q` rotates every director by `|v|` about the local axis `v / |v|`.
///
/// Rodrigues with u = v/(|v| + 1e-14): `exp(-[v]x) = I - sin(t)[u]x + (1 - cos t)[u]x^2`.
/// The 1e-14 guard and the operation order are PyElastica's (`_get_rotation_matrix`), so a zero
/// vector gives exactly the identity.
///
/// In the default fma build (softrod's own arithmetic, not PyElastica's bits), below
/// [`SERIES_ANGLE`] it is `I - S(t^2)[v]x + O(t^2)[v]x^2` with S = sin t / t and
/// O = (1 - cos t) / t^2 as series in t^2 = |v|^2: no square root, no division and no guard.
#[inline(always)]
pub fn exp_neg_skew(v: V3) -> M3 {
    let r = exp_neg_skew_lanes::<f64>(v);
    [[r[0], r[1], r[2]], [r[3], r[4], r[5]], [r[6], r[7], r[8]]]
}

/// [`exp_neg_skew`] on lanes, row-major (the stepper's director update).
#[inline(always)]
pub(crate) fn exp_neg_skew_lanes<L: Lane>(v: [L; 3]) -> [L; 9] {
    #[cfg(not(feature = "pyelastica-bits"))]
    return exp_neg_skew_series_first(v);
    #[cfg(feature = "pyelastica-bits")]
    return exp_neg_skew_rodrigues(v);
}

/// The default build: the series in t^2 on every lane below [`SERIES_ANGLE`], Rodrigues with
/// libm on the lanes above. A lane's bits never depend on its neighbours, so every lane width
/// gives the scalar result.
#[cfg(not(feature = "pyelastica-bits"))]
#[inline(always)]
fn exp_neg_skew_series_first<L: Lane>(v: [L; 3]) -> [L; 9] {
    let [a, b, c] = v;
    let t2 = crate::lanes::dot3(v, v);
    let limit2 = SERIES_ANGLE * SERIES_ANGLE;
    let (s_small, o_small) = sinc_and_versine_over_square_series(t2);
    if !t2.any_ge(limit2) {
        return rotation_entries(s_small, o_small, a, b, c);
    }
    let theta = t2.sqrt();
    let inv = L::splat(1.0) / (theta + L::splat(1e-14));
    let big = |t2: f64| t2 >= limit2;
    // sin and cos of a lane from one correctly rounded sincos (the same bits as two calls, at
    // about the cost of one).
    let (mut t2s, mut ts, mut ss, mut os) = ([0.0; 8], [0.0; 8], [0.0; 8], [0.0; 8]);
    t2.store(&mut t2s);
    theta.store(&mut ts);
    s_small.store(&mut ss);
    o_small.store(&mut os);
    for i in 0..L::WIDTH {
        if big(t2s[i]) {
            let (sin, cos) = crate::math::sin_cos(ts[i]);
            ss[i] = sin;
            os[i] = 1.0 - cos;
        }
    }
    let (s, o) = (L::load(&ss), L::load(&os));
    let m = t2.zip_map(inv, |t2, inv| if big(t2) { inv } else { 1.0 });
    rotation_entries(s, o, a * m, b * m, c * m)
}

/// PyElastica's arithmetic: Rodrigues with u = v / (|v| + 1e-14), (sin t, 1 - cos t) by their
/// series below [`SERIES_ANGLE`] and libm above, lane by lane.
#[cfg(feature = "pyelastica-bits")]
#[inline(always)]
fn exp_neg_skew_rodrigues<L: Lane>(v: [L; 3]) -> [L; 9] {
    let [a, b, c] = v;
    let theta = crate::lanes::dot3(v, v).sqrt();
    let (s, o) = if theta.any_ge(SERIES_ANGLE) {
        let s = theta.map(|t| {
            if t >= SERIES_ANGLE {
                crate::math::sin(t)
            } else {
                sin_and_one_minus_cos_series(t).0
            }
        });
        let o = theta.map(|t| {
            if t >= SERIES_ANGLE {
                1.0 - crate::math::cos(t)
            } else {
                sin_and_one_minus_cos_series(t).1
            }
        });
        (s, o)
    } else {
        sin_and_one_minus_cos_series(theta)
    };
    let inv = L::splat(1.0) / (theta + L::splat(1e-14));
    rotation_entries(s, o, a * inv, b * inv, c * inv)
}

/// I - s[u]x + o[u]x^2 (with [u]x^2 = u u^T - |u|^2 I written as PyElastica's
/// `_get_rotation_matrix` does), row-major.
#[inline(always)]
fn rotation_entries<L: Lane>(s: L, o: L, v0: L, v1: L, v2: L) -> [L; 9] {
    let one = L::splat(1.0);
    let (o01, o02, o12) = (o * v0 * v1, o * v0 * v2, o * v1 * v2);
    [
        o.neg_mul_add(v2.mul_add(v2, v1 * v1), one),
        s.mul_add(v2, o01),
        s.neg_mul_add(v1, o02),
        s.neg_mul_add(v2, o01),
        o.neg_mul_add(v2.mul_add(v2, v0 * v0), one),
        s.mul_add(v0, o12),
        s.mul_add(v1, o02),
        s.neg_mul_add(v0, o12),
        o.neg_mul_add(v1.mul_add(v1, v0 * v0), one),
    ]
}

/// (sin t / t, (1 - cos t) / t^2) from t^2 by their Taylor series (4 terms each: the first
/// omitted, t^8 / 9! and t^8 / 10! against 1 and 1/2, is below 3e-22 relative for
/// t < [`SERIES_ANGLE`]).
#[cfg(not(feature = "pyelastica-bits"))]
#[inline(always)]
fn sinc_and_versine_over_square_series<L: Lane>(t2: L) -> (L, L) {
    let c = L::splat;
    let s = c(-1.0 / 5040.0).mul_add(t2, c(1.0 / 120.0)).mul_add(t2, c(-1.0 / 6.0)).mul_add(t2, c(1.0));
    let o = c(-1.0 / 40320.0).mul_add(t2, c(1.0 / 720.0)).mul_add(t2, c(-1.0 / 24.0)).mul_add(t2, c(0.5));
    (s, o)
}

/// 1 - (t2 a) x: one level of the nested series.
#[inline(always)]
fn nest<L: Lane>(t2: L, a: f64, x: L) -> L {
    (t2 * L::splat(a)).neg_mul_add(x, L::splat(1.0))
}

/// Below this angle the stepper uses Taylor series for sin and 1 - cos (5 terms each: the first
/// omitted term is below 1e-20 relative, so they are exact to round-off and, for 1 - cos, more
/// accurate than `1.0 - cos`).
pub const SERIES_ANGLE: f64 = 1e-2;

/// (sin t, 1 - cos t) by their Taylor series; exact to round-off for t < [`SERIES_ANGLE`].
#[inline(always)]
pub(crate) fn sin_and_one_minus_cos_series<L: Lane>(t: L) -> (L, L) {
    // Multiplications by the reciprocals (not divisions): the rounding of a correction term of
    // relative size t^2 < 1e-4 is invisible in the sum.
    let c = L::splat;
    let one = c(1.0);
    let t2 = t * t;
    let s = t * nest(t2, 1.0 / 6.0, nest(t2, 1.0 / 20.0, nest(t2, 1.0 / 42.0, one - t2 * c(1.0 / 72.0))));
    let c1 = c(0.5) * t2 * nest(t2, 1.0 / 12.0, nest(t2, 1.0 / 30.0, nest(t2, 1.0 / 56.0, one - t2 * c(1.0 / 90.0))));
    (s, c1)
}

/// (sin t, 1 - cos t): the series below [`SERIES_ANGLE`], libm above.
#[inline(always)]
pub fn sin_and_one_minus_cos(t: f64) -> (f64, f64) {
    if t < SERIES_ANGLE {
        sin_and_one_minus_cos_series(t)
    } else {
        let (s, c) = crate::math::sin_cos(t);
        (s, 1.0 - c)
    }
}

/// theta / sin(theta) as a function of y = 1 - cos(theta): the series
/// sum_k c_k y^k with c_0 = 1, c_k = c_(k-1) k / (2k + 1) (1, 1/3, 2/15, 2/35, 8/315, ...).
/// It converges like (y/2)^k; eight terms are exact to round-off for y < [`THETA_SERIES_LIMIT`]
/// (theta < 0.14).
#[inline(always)]
pub(crate) fn theta_over_sin_theta<L: Lane>(y: L) -> L {
    const C: [f64; 8] = [
        1.0,
        1.0 / 3.0,
        2.0 / 15.0,
        2.0 / 35.0,
        8.0 / 315.0,
        8.0 / 693.0,
        16.0 / 3003.0,
        16.0 / 6435.0,
    ];
    let mut acc = L::splat(C[7]);
    for c in C[..7].iter().rev() {
        acc = acc.mul_add(y, L::splat(*c));
    }
    acc
}

/// Where [`theta_over_sin_theta`] is exact to round-off: y = 1 - cos(theta) < 0.01.
pub const THETA_SERIES_LIMIT: f64 = 1e-2;

/// PyElastica's `-theta / (2 sin theta)` with `theta = acos((trace - 1)/2) + 1e-14`, by libm.
#[inline]
pub fn inv_rotate_magnitude(trace: f64) -> f64 {
    let theta = crate::math::acos(0.5 * trace - 0.5) + 1e-14;
    -0.5 * theta / crate::math::sin(theta)
}

/// `exp([v]x)` (Rodrigues' formula, unguarded), the rotation by exactly `|v|` about `v`.
///
/// The stepper's [`exp_neg_skew`] differs from `exp_skew(-v)` by its 1e-14 guard: it turns by
/// `sin^-1(sin|v| |v|/(|v| + 1e-14))`, a relative angle error of ~1e-14/|v| that PyElastica has too.
pub fn exp_skew(v: V3) -> M3 {
    let theta = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    if theta == 0.0 {
        return crate::vec3::IDENTITY;
    }
    let (u0, u1, u2) = (v[0] / theta, v[1] / theta, v[2] / theta);
    let (s, c) = crate::math::sin_cos(theta);
    let c1 = 1.0 - c;
    [
        [1.0 - c1 * (u1 * u1 + u2 * u2), -s * u2 + c1 * u0 * u1, s * u1 + c1 * u0 * u2],
        [s * u2 + c1 * u0 * u1, 1.0 - c1 * (u0 * u0 + u2 * u2), -s * u0 + c1 * u1 * u2],
        [-s * u1 + c1 * u0 * u2, s * u0 + c1 * u1 * u2, 1.0 - c1 * (u0 * u0 + u1 * u1)],
    ]
}

/// The rotation vector `phi` with `exp([phi]x) = R`, for rotation angles below pi.
///
/// From the skew part: `R - R^T = 2 sin(t) [u]x` and `trace R = 1 + 2 cos t`.
pub fn log(r: &M3) -> V3 {
    let w = [r[2][1] - r[1][2], r[0][2] - r[2][0], r[1][0] - r[0][1]];
    let trace = r[0][0] + r[1][1] + r[2][2];
    let cos_t = (0.5 * trace - 0.5).clamp(-1.0, 1.0);
    let sin_t = 0.5 * (w[0] * w[0] + w[1] * w[1] + w[2] * w[2]).sqrt();
    let theta = crate::math::atan2(sin_t, cos_t);
    // theta / (2 sin theta), with its series near zero (exact to round-off below 1e-4).
    let f = if theta < 1e-4 {
        0.5 * (1.0 + theta * theta / 6.0)
    } else {
        0.5 * theta / crate::math::sin(theta)
    };
    [f * w[0], f * w[1], f * w[2]]
}

/// The curvature rotation vector between consecutive director frames (PyElastica `_inv_rotate`):
/// with `M = Q_next Q^T` (`M_ij = d_i(next) . d_j`), `w = (M21 - M12, M02 - M20, M10 - M01)` and
/// `theta = acos((trace M - 1)/2) + 1e-14`, returns `-theta / (2 sin theta) w`,
/// which is `-a u` when `M = exp(a [u]x)`. Dividing by the rest Voronoi length gives kappa.
#[inline(always)]
pub fn inv_rotate(q_next: &M3, q: &M3) -> V3 {
    let w0 = dot(q_next[2], q[1]) - dot(q_next[1], q[2]);
    let w1 = dot(q_next[0], q[2]) - dot(q_next[2], q[0]);
    let w2 = dot(q_next[1], q[0]) - dot(q_next[0], q[1]);
    let trace = dot(q_next[0], q[0]) + dot(q_next[1], q[1]) + dot(q_next[2], q[2]);
    let trace = trace.clamp(-1.0, 3.0);
    let y = 1.0 - Lane::mul_sub(0.5, trace, 0.5);
    let magnitude = if y < THETA_SERIES_LIMIT {
        // PyElastica's +1e-14 on theta changes theta / sin(theta) by < theta 1e-14 / 3: below round-off.
        -0.5 * theta_over_sin_theta(y)
    } else {
        inv_rotate_magnitude(trace)
    };
    [w0 * magnitude, w1 * magnitude, w2 * magnitude]
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::vec3::{matmul, matvec, transpose, IDENTITY};

    /// The `fma` build's rotation series are sin t / t and (1 - cos t) / t^2 to round-off on
    /// their whole range (references: libm's sin, and 2 sin^2(t/2) / t^2, which has no
    /// cancellation).
    #[cfg(not(feature = "pyelastica-bits"))]
    #[test]
    fn guard_free_rotation_series_are_exact_to_round_off() {
        for i in 1..=2000 {
            let t = SERIES_ANGLE * i as f64 / 2000.0;
            let (s, o) = sinc_and_versine_over_square_series(t * t);
            let o_ref = 2.0 * (0.5 * t).sin().powi(2) / (t * t);
            assert!((s - t.sin() / t).abs() <= 2.0 * f64::EPSILON, "t = {t}");
            assert!((o - o_ref).abs() <= 4.0 * f64::EPSILON * o_ref, "t = {t}");
        }
        // t = 0 gives the identity exactly, as PyElastica's guarded map does.
        assert_eq!(exp_neg_skew([0.0; 3]), IDENTITY);
    }
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    fn assert_orthonormal(m: &M3, tol: f64) {
        let mmt = matmul(m, &transpose(m));
        for i in 0..3 {
            for j in 0..3 {
                assert!((mmt[i][j] - IDENTITY[i][j]).abs() < tol, "{mmt:?}");
            }
        }
        let det = m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0]);
        assert!((det - 1.0).abs() < tol);
    }

    #[test]
    fn series_match_libm() {
        for &t in &[0.0, 1e-8, 1e-5, 1e-3, 5e-3, 9.99e-3, 2e-2] {
            let (s, c1) = sin_and_one_minus_cos(t);
            assert!((s - t.sin()).abs() <= 2.0 * f64::EPSILON * t.max(1e-300), "{t}");
            // libm's 1 - cos has an absolute error of ~1 ulp of 1.
            assert!((c1 - (1.0 - t.cos())).abs() <= 2.0 * f64::EPSILON, "{t}");
            // The series itself is relatively exact (half-angle identity 1 - cos t = 2 sin^2(t/2)).
            if t < SERIES_ANGLE {
                let exact = 2.0 * (0.5 * t).sin().powi(2);
                assert!((c1 - exact).abs() <= 4.0 * f64::EPSILON * exact, "{t}");
            }
        }
        for &theta in &[1e-6f64, 1e-4, 1e-2, 0.1, 0.14] {
            let y = 2.0 * (0.5 * theta).sin().powi(2);
            let f = theta_over_sin_theta(y);
            assert!((f - theta / theta.sin()).abs() < 4.0 * f64::EPSILON, "{theta}");
        }
    }

    #[test]
    fn zero_vector_gives_identity_exactly() {
        assert_eq!(exp_neg_skew([0.0; 3]), IDENTITY);
        assert_eq!(inv_rotate(&IDENTITY, &IDENTITY), [0.0; 3]);
    }

    #[test]
    fn exp_about_z_is_the_textbook_rotation() {
        let a = 0.7_f64;
        let r = exp_skew([0.0, 0.0, a]);
        let expect = [[a.cos(), -a.sin(), 0.0], [a.sin(), a.cos(), 0.0], [0.0, 0.0, 1.0]];
        for i in 0..3 {
            for j in 0..3 {
                assert_relative_eq!(r[i][j], expect[i][j], epsilon = 1e-15);
            }
        }
    }

    /// A constant omega along d3 spins d1 toward d2 (docs/model.md, "Time stepping").
    #[test]
    fn omega_along_d3_spins_d1_toward_d2() {
        // Directors of the thesis rod: d1 = +y, d2 = -x, d3 = +z.
        let q: M3 = [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]];
        let small = 1e-3;
        let q2 = matmul(&exp_neg_skew([0.0, 0.0, small]), &q);
        let d1_new = q2[0];
        // d1 moves by ~small * d2.
        let moved = [d1_new[0] - q[0][0], d1_new[1] - q[0][1], d1_new[2] - q[0][2]];
        assert_relative_eq!(dot(moved, q[1]), small, max_relative = 1e-3);
        assert!(dot(moved, q[2]).abs() < 1e-15);
        // d3 is unchanged.
        assert_eq!(q2[2], q[2]);
    }

    /// Closed form: M = exp(a [u]x) gives inv_rotate = -a u (so kappa = -a u / D0).
    #[test]
    fn inv_rotate_closed_form() {
        let u = {
            let v = [0.3, -0.5, 0.81];
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]) as f64;
            let n = n.sqrt();
            [v[0] / n, v[1] / n, v[2] / n]
        };
        for &a in &[1e-6, 1e-3, 0.1, 1.0, 2.5] {
            let q = exp_skew([0.2, 0.1, -0.4]);
            let m = exp_skew([a * u[0], a * u[1], a * u[2]]);
            let q_next = matmul(&m, &q);
            let k = inv_rotate(&q_next, &q);
            // acos loses precision near theta = 0: its error is ~1e-16 / theta in the angle.
            let tol = 1e-12 + 2e-16 / a;
            for i in 0..3 {
                assert!((k[i] + a * u[i]).abs() < tol, "a={a} i={i} {k:?}");
            }
        }
    }

    proptest! {
        #[test]
        fn exp_is_orthonormal_and_log_inverts_it(
            x in -1.0f64..1.0, y in -1.0f64..1.0, z in -1.0f64..1.0, s in 1e-6f64..3.0
        ) {
            let n = (x * x + y * y + z * z).sqrt();
            prop_assume!(n > 1e-3);
            let v = [x / n * s, y / n * s, z / n * s];
            let r = exp_skew(v);
            assert_orthonormal(&r, 1e-14);
            // The guarded stepper map: |u|^2 = 1 - 2e-14/s, an error that multiplies (1 - cos s) <= 2.
            assert_orthonormal(&exp_neg_skew(v), 1e-14 + 4e-14 / s * (1.0 - s.cos()));
            let back = log(&r);
            for i in 0..3 {
                prop_assert!((back[i] - v[i]).abs() < 1e-12, "{:?} vs {:?}", back, v);
            }
            // exp_neg_skew is the inverse rotation, up to its guard (angle error 1e-14 / s * s).
            let id = matmul(&r, &exp_neg_skew(v));
            for i in 0..3 { for j in 0..3 {
                prop_assert!((id[i][j] - IDENTITY[i][j]).abs() < 1e-13);
            }}
            // The axis is fixed by the rotation.
            let axis = matvec(&r, v);
            for i in 0..3 { prop_assert!((axis[i] - v[i]).abs() < 1e-14); }
        }
    }
}
