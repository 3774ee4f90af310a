//! Rod states and stepping for tests that need more than a [`softrod::Simulation`]: deformed
//! states, rigid motions of a state, and a free (unclamped, undamped, unloaded) time step.

use softrod::integrator::{dynamic_step, kinematic_step};
use softrod::so3::exp_neg_skew;
use softrod::vec3::{add, matmul, matvec, matvec_t, transpose, M3, V3};
use softrod::{Rod, RodParams};

/// One PyElastica position-Verlet step of a FREE rod: sim.rs's step without boundary condition,
/// damping or external loads (half drift, internal loads, kick, half drift, zero external loads).
///
/// softrod has no boundary-free option in `Simulation` yet, so free-rod tests step the rod here.
pub fn free_step(rod: &mut Rod, dt: f64) {
    kinematic_step(rod, 0.5 * dt);
    rod.compute_internal_loads();
    rod.update_accelerations();
    dynamic_step(rod, dt);
    kinematic_step(rod, 0.5 * dt);
    rod.zero_external_loads();
}

/// The thesis rod with `n` elements.
pub fn thesis_rod(n: usize) -> Rod {
    Rod::straight(&RodParams { n_elements: n, ..RodParams::thesis() }).expect("valid rod")
}

/// Turns element k's directors by the local rotation vector `phi(k)` and lays the nodes out from
/// node 0 so that element k's edge is `l0 Q_k^T local(k)` (local(k) = (0, 0, 1) gives no shear
/// and no stretch). Velocities are untouched.
pub fn shape(rod: &mut Rod, phi: impl Fn(usize) -> V3, local: impl Fn(usize) -> V3) {
    for k in 0..rod.n {
        let q = rod.director.get(k);
        rod.director.set(k, matmul(&exp_neg_skew(phi(k)), &q));
    }
    for k in 0..rod.n {
        let d = matvec_t(&rod.director.get(k), local(k));
        let l0 = rod.rest_lengths[k];
        let x = rod.position.get(k);
        rod.position.set(k + 1, [x[0] + l0 * d[0], x[1] + l0 * d[1], x[2] + l0 * d[2]]);
    }
}

/// A clamp-compatible arc: element k turned by (kappa, 0, twist) k l0 (element 0 unturned, so a
/// clamped rod can start from it), no shear, stretch eps (1 + sin(3 k / n)) (between 0 and 2 eps).
pub fn arc(rod: &mut Rod, kappa: f64, twist: f64, eps: f64) {
    let n = rod.n as f64;
    let l0: Vec<f64> = rod.rest_lengths.to_vec();
    shape(rod, |k| [kappa * k as f64 * l0[k], 0.0, twist * k as f64 * l0[k]], |k| [0.0, 0.0, 1.0 + eps * (1.0 + (3.0 * k as f64 / n).sin())]);
}

/// A general smooth deformation of amplitude `amp` (rad of director rotation, order of the
/// strains): bend in both planes, twist, shear and stretch, every element turned.
pub fn general(rod: &mut Rod, amp: f64) {
    let n = rod.n as f64;
    let pi = std::f64::consts::PI;
    shape(
        rod,
        |k| {
            let u = (k as f64 + 0.5) / n;
            [amp * 3.0 * u * u, amp * 2.0 * (pi * u).sin(), amp * 1.5 * u]
        },
        |k| {
            let u = (k as f64 + 0.5) / n;
            [amp * 0.01 * u, -amp * 0.02 * u, 1.0 + amp * 0.05 * (3.0 * u).cos()]
        },
    );
}

/// Smooth pseudo-random node velocities and angular velocities of size `v` (m/s) and `w` (rad/s),
/// from `seed` (deterministic).
pub fn stir(rod: &mut Rod, seed: u64, v: f64, w: f64) {
    let mut s = seed.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    let (a, b, c, d, e, f) = (next(), next(), next(), next(), next(), next());
    let n = rod.n as f64;
    for j in 0..=rod.n {
        let u = j as f64 / n;
        rod.velocity.set(j, [v * a * (3.0 * u).sin(), v * b * u * u, v * c * (1.0 - u) * u]);
    }
    for k in 0..rod.n {
        let u = (k as f64 + 0.5) / n;
        rod.omega.set(k, [w * d * (2.0 * u).cos(), w * e * u, w * f * (5.0 * u).sin()]);
    }
}

/// The state moved rigidly: x -> R x + t, v -> R v, directors d_i -> R d_i (Q -> Q R^T), local
/// angular velocities unchanged. Loads and per-step quantities are left as they were.
pub fn rigid_motion(rod: &Rod, r: &M3, t: V3) -> Rod {
    let mut out = rod.clone();
    let rt = transpose(r);
    for j in 0..=rod.n {
        out.position.set(j, add(matvec(r, rod.position.get(j)), t));
        out.velocity.set(j, matvec(r, rod.velocity.get(j)));
    }
    for k in 0..rod.n {
        out.director.set(k, matmul(&rod.director.get(k), &rt));
    }
    out
}

/// Rotation by `angle` about the unit `axis` (Rodrigues), independent of the stepper's maps.
pub fn rotation(axis: V3, angle: f64) -> M3 {
    let nrm = (axis[0] * axis[0] + axis[1] * axis[1] + axis[2] * axis[2]).sqrt();
    let u = [axis[0] / nrm, axis[1] / nrm, axis[2] / nrm];
    let (s, c) = angle.sin_cos();
    let c1 = 1.0 - c;
    [
        [c + u[0] * u[0] * c1, u[0] * u[1] * c1 - u[2] * s, u[0] * u[2] * c1 + u[1] * s],
        [u[1] * u[0] * c1 + u[2] * s, c + u[1] * u[1] * c1, u[1] * u[2] * c1 - u[0] * s],
        [u[2] * u[0] * c1 - u[1] * s, u[2] * u[1] * c1 + u[0] * s, c + u[2] * u[2] * c1],
    ]
}
