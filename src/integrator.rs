//! Position Verlet, split as PyElastica splits it: two kinematic half-steps around one
//! dynamic step. See [`crate::sim::Simulation::step`] for the full sequence.

use crate::rod::Rod;
use crate::so3::exp_neg_skew;
use crate::vec3::matmul;

/// x += h v ; Q <- exp(-h [omega]x) Q (omega local, so each director turns by |omega| h about it).
#[inline]
pub fn kinematic_step(rod: &mut Rod, h: f64) {
    for (x, v) in rod.position.iter_mut().zip(&rod.velocity) {
        x[0] += h * v[0];
        x[1] += h * v[1];
        x[2] += h * v[2];
    }
    for (q, w) in rod.director.iter_mut().zip(&rod.omega) {
        let r = exp_neg_skew([h * w[0], h * w[1], h * w[2]]);
        *q = matmul(&r, q);
    }
}

/// v += dt a ; omega += dt alpha.
#[inline]
pub fn dynamic_step(rod: &mut Rod, dt: f64) {
    for (v, a) in rod.velocity.iter_mut().zip(&rod.acceleration) {
        v[0] += dt * a[0];
        v[1] += dt * a[1];
        v[2] += dt * a[2];
    }
    for (w, a) in rod.omega.iter_mut().zip(&rod.alpha) {
        w[0] += dt * a[0];
        w[1] += dt * a[1];
        w[2] += dt * a[2];
    }
}
