//! Position Verlet, split as PyElastica splits it: two kinematic half-steps around one
//! dynamic step. See [`crate::sim::Simulation::step`] for the full sequence.

use crate::rod::Rod;
use crate::so3::{sin_and_one_minus_cos_series, SERIES_ANGLE};

/// x += h v ; Q <- exp(-h [omega]x) Q, with omega local, so each director turns by |omega| h
/// about it. The rotation is [`crate::so3::exp_neg_skew`] (PyElastica's Rodrigues map with its
/// 1e-14 guard) evaluated for all elements at once: the sin / 1 - cos series for every element,
/// then libm for the rare elements turning faster than the series' range.
#[inline(always)]
pub fn kinematic_step(rod: &mut Rod, h: f64) {
    let nn = rod.n + 1;
    for c in 0..3 {
        let v = &rod.velocity.parts()[c][..nn];
        let x = &mut rod.position.parts_mut()[c][..nn];
        for j in 0..nn {
            x[j] += h * v[j];
        }
    }
    let n = rod.n;
    let [wx, wy, wz] = rod.omega.parts();
    let (wx, wy, wz) = (&wx[..n], &wy[..n], &wz[..n]);
    let (sn, c1) = (&mut rod.sin_scratch[..n], &mut rod.one_minus_cos_scratch[..n]);
    let mut beyond = false;
    for k in 0..n {
        let (a, b, c) = (h * wx[k], h * wy[k], h * wz[k]);
        let theta = (a * a + b * b + c * c).sqrt();
        beyond |= theta >= SERIES_ANGLE;
        let (s, o) = sin_and_one_minus_cos_series(theta);
        sn[k] = s;
        c1[k] = o;
    }
    if beyond {
        for k in 0..n {
            let (a, b, c) = (h * wx[k], h * wy[k], h * wz[k]);
            let theta = (a * a + b * b + c * c).sqrt();
            if theta >= SERIES_ANGLE {
                let (s, co) = theta.sin_cos();
                sn[k] = s;
                c1[k] = 1.0 - co;
            }
        }
    }
    let q = &mut rod.director.m;
    let [q0, q1, q2, q3, q4, q5, q6, q7, q8] = q;
    let (q0, q1, q2, q3, q4, q5, q6, q7, q8) =
        (&mut q0[..n], &mut q1[..n], &mut q2[..n], &mut q3[..n], &mut q4[..n], &mut q5[..n], &mut q6[..n], &mut q7[..n], &mut q8[..n]);
    for k in 0..n {
        let (a, b, c) = (h * wx[k], h * wy[k], h * wz[k]);
        let theta = (a * a + b * b + c * c).sqrt();
        let inv = 1.0 / (theta + 1e-14);
        let (v0, v1, v2) = (a * inv, b * inv, c * inv);
        let (s, o) = (sn[k], c1[k]);
        // R = exp(-[v]x), entries as PyElastica's _get_rotation_matrix.
        let r00 = 1.0 - o * (v1 * v1 + v2 * v2);
        let r11 = 1.0 - o * (v0 * v0 + v2 * v2);
        let r22 = 1.0 - o * (v0 * v0 + v1 * v1);
        let r01 = s * v2 + o * v0 * v1;
        let r10 = -s * v2 + o * v0 * v1;
        let r02 = -s * v1 + o * v0 * v2;
        let r20 = s * v1 + o * v0 * v2;
        let r12 = s * v0 + o * v1 * v2;
        let r21 = -s * v0 + o * v1 * v2;
        // Q <- R Q, column by column.
        let (a0, a1, a2) = (q0[k], q3[k], q6[k]);
        q0[k] = r00 * a0 + r01 * a1 + r02 * a2;
        q3[k] = r10 * a0 + r11 * a1 + r12 * a2;
        q6[k] = r20 * a0 + r21 * a1 + r22 * a2;
        let (a0, a1, a2) = (q1[k], q4[k], q7[k]);
        q1[k] = r00 * a0 + r01 * a1 + r02 * a2;
        q4[k] = r10 * a0 + r11 * a1 + r12 * a2;
        q7[k] = r20 * a0 + r21 * a1 + r22 * a2;
        let (a0, a1, a2) = (q2[k], q5[k], q8[k]);
        q2[k] = r00 * a0 + r01 * a1 + r02 * a2;
        q5[k] = r10 * a0 + r11 * a1 + r12 * a2;
        q8[k] = r20 * a0 + r21 * a1 + r22 * a2;
    }
}

/// v += dt a ; omega += dt alpha.
#[inline(always)]
pub fn dynamic_step(rod: &mut Rod, dt: f64) {
    for c in 0..3 {
        let a = &rod.acceleration.parts()[c];
        for (v, a) in rod.velocity.parts_mut()[c].iter_mut().zip(a.iter()) {
            *v += dt * a;
        }
        let al = &rod.alpha.parts()[c];
        for (w, a) in rod.omega.parts_mut()[c].iter_mut().zip(al.iter()) {
            *w += dt * a;
        }
    }
}

#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};
    use crate::so3::exp_neg_skew;
    use crate::vec3::matmul;

    /// The batched director update equals the scalar map exactly, on the series and the libm branches.
    #[test]
    fn batched_rotation_equals_the_scalar_map() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        for k in 0..rod.n {
            let s = k as f64;
            // |omega| h from 0 to ~0.5 rad: both branches.
            rod.omega.set(k, [200.0 * (0.3 * s).sin(), -50.0 * s, 3.0 * s * s]);
        }
        let h = 1e-3;
        let before = rod.clone();
        super::kinematic_step(&mut rod, h);
        for k in 0..rod.n {
            let w = before.omega.get(k);
            let want = matmul(&exp_neg_skew([h * w[0], h * w[1], h * w[2]]), &before.director.get(k));
            // Same operations in the same order: bit for bit.
            assert_eq!(rod.director.get(k), want, "element {k}");
        }
    }
}
