//! Frame invariance: a rigid rotation and translation of a deformed, moving state leaves the
//! strains, energies, local torques and load magnitudes unchanged and rotates the (global)
//! internal forces with it. The property tests (tests/suite/invariance.rs) draw random rotations;
//! the report runs a fixed sample of them.
//!
//! Tolerances come from a round-off analysis of the transform (eps = 2^-52 ~ 2.2e-16):
//! the moved positions carry an absolute error <= 3 eps X (X the largest coordinate), so each
//! edge, and the shear/stretch strain (edge / l0), changes by <= 6 eps X / l0; the directors
//! Q R^T carry <= 3 eps per entry, so the curvature (from products of neighbouring directors)
//! changes by <= ~12 eps / D0. Each bound is taken with a factor ~3 margin and propagated
//! linearly to the energies and loads; a real frame error (a missing or transposed rotation)
//! is O(1) relative, far outside.

use crate::states::{general, rigid_motion, rotation, stir, thesis_rod};
use crate::Check;
use softrod::vec3::{matvec, norm, sub, M3, V3};
use softrod::Rod;

const EPS: f64 = f64::EPSILON;

/// Measured differences between a state and its rigidly moved copy, each with its bound.
#[derive(Clone, Debug)]
pub struct Invariance {
    /// (name, measured, bound)
    pub figures: Vec<(&'static str, f64, f64)>,
}

fn max_over(n: usize, f: impl Fn(usize) -> f64) -> f64 {
    (0..n).map(f).fold(0.0, f64::max)
}

/// Compares `rod` with `rigid_motion(rod, r, t)`.
pub fn compare(rod: &Rod, r: &M3, t: V3) -> Invariance {
    let mut a = rod.clone();
    let mut b = rigid_motion(rod, r, t);
    let (ea, eb) = (a.energies(), b.energies());
    a.compute_internal_loads();
    b.compute_internal_loads();
    let n = rod.n;
    let x_max = (0..=n).map(|j| b.position.get(j).iter().fold(0.0f64, |m, v| m.max(v.abs()))).fold(0.0, f64::max).max(1e-300);
    let l0 = rod.rest_lengths.iter().cloned().fold(f64::INFINITY, f64::min);
    let d0 = rod.rest_voronoi_lengths.iter().cloned().fold(f64::INFINITY, f64::min);
    let tol_sigma = 16.0 * EPS * (x_max / l0);
    let tol_kappa = 32.0 * EPS / d0 * (1.0 + max_over(n - 1, |k| norm(a.kappa.get(k))) * d0);
    let s_max = max_over(n, |k| a.shear_matrix.get(k).iter().cloned().fold(0.0, f64::max));
    let b_max = max_over(n - 1, |k| a.bend_matrix.get(k).iter().cloned().fold(0.0, f64::max));
    let sig_abs: f64 = (0..n).map(|k| norm(a.sigma.get(k)) * a.rest_lengths[k]).sum();
    let kap_abs: f64 = (0..n - 1).map(|k| norm(a.kappa.get(k)) * a.rest_voronoi_lengths[k]).sum();
    let f_max = max_over(n + 1, |j| norm(a.internal_forces.get(j)));
    let t_max = max_over(n, |k| norm(a.internal_torques.get(k)));

    let d_sigma = max_over(n, |k| norm(sub(a.sigma.get(k), b.sigma.get(k))));
    let d_kappa = max_over(n - 1, |k| norm(sub(a.kappa.get(k), b.kappa.get(k))));
    let d_shear = (ea.shear - eb.shear).abs();
    let d_bend = (ea.bending - eb.bending).abs();
    let d_trans = (ea.translational - eb.translational).abs();
    let d_rot = (ea.rotational - eb.rotational).abs();
    let d_force = max_over(n + 1, |j| norm(sub(b.internal_forces.get(j), matvec(r, a.internal_forces.get(j)))));
    let d_fmag = max_over(n + 1, |j| (norm(b.internal_forces.get(j)) - norm(a.internal_forces.get(j))).abs());
    let d_torque = max_over(n, |k| norm(sub(a.internal_torques.get(k), b.internal_torques.get(k))));
    // Load bounds: n = S sigma changes by S tol_sigma, differenced onto nodes (x2); the torque
    // picks up (Q t x n) l0 (l0 S tol_sigma, and |n| times the director error) and the couples'
    // differences (2 B tol_kappa); plus the rounding of the loads themselves (8 eps of their size).
    let tol_force = 2.0 * s_max * tol_sigma + 8.0 * EPS * f_max;
    let tol_torque = 2.0 * l0 * s_max * tol_sigma + 4.0 * b_max * tol_kappa + 8.0 * EPS * t_max + 8.0 * EPS * l0 * f_max;
    Invariance {
        figures: vec![
            ("shear/stretch strain sigma", d_sigma, tol_sigma),
            ("curvature/twist kappa (1/m)", d_kappa, tol_kappa),
            ("shear energy (J)", d_shear, s_max * tol_sigma * sig_abs + 8.0 * EPS * ea.shear),
            ("bending energy (J)", d_bend, b_max * tol_kappa * kap_abs + 8.0 * EPS * ea.bending),
            ("translational energy (J)", d_trans, 8.0 * EPS * ea.translational),
            ("rotational energy (J)", d_rot, (tol_sigma + 8.0 * EPS) * ea.rotational),
            ("internal forces rotate with the state: |F' - R F| (N)", d_force, tol_force),
            ("internal force magnitudes (N)", d_fmag, tol_force),
            ("internal torques, local frame (N m)", d_torque, tol_torque),
        ],
    }
}

impl Invariance {
    pub fn checks(&self, label: &str) -> Vec<Check> {
        self.figures.iter().map(|(name, m, b)| Check::at_most(&format!("{label}: {name}"), *m, *b)).collect()
    }
}

/// A deformed, moving thesis-rod state: deformation amplitude `amp` (rad), node speeds ~0.05 m/s
/// and rates ~3 rad/s from `seed`.
pub fn moving_state(n: usize, amp: f64, seed: u64) -> Rod {
    let mut rod = thesis_rod(n);
    general(&mut rod, amp);
    stir(&mut rod, seed, 0.05, 3.0);
    rod
}

/// `count` pseudo-random rigid motions (deterministic), for the report: each check is the
/// worst measured / bound over the sample.
pub fn sample(count: usize) -> crate::Section {
    let mut s = crate::Section::new("invariance", "Frame invariance under rigid rotations and translations (fixed random sample)");
    let mut st = 0x9E37_79B9_7F4A_7C15u64;
    let mut u = || {
        st ^= st << 13;
        st ^= st >> 7;
        st ^= st << 17;
        (st >> 11) as f64 / (1u64 << 53) as f64
    };
    let mut worst: Vec<(&'static str, f64)> = Vec::new();
    for i in 0..count {
        let axis = [u() * 2.0 - 1.0, u() * 2.0 - 1.0, u() * 2.0 - 1.0 + 1e-3];
        let r = rotation(axis, u() * std::f64::consts::TAU);
        let t = [u() * 2.0 - 1.0, u() * 2.0 - 1.0, u() * 2.0 - 1.0];
        let n = [10, 30, 57][i % 3];
        let rod = moving_state(n, 0.1 * u(), i as u64);
        let inv = compare(&rod, &r, t);
        for (k, (name, m, b)) in inv.figures.iter().enumerate() {
            let ratio = m / b;
            if worst.len() <= k {
                worst.push((name, ratio));
            } else if ratio > worst[k].1 {
                worst[k].1 = ratio;
            }
        }
    }
    for (name, ratio) in worst {
        s.check(Check::at_most(&format!("{count} random rigid motions: worst {name} / its round-off bound"), ratio, 1.0));
    }
    s
}
