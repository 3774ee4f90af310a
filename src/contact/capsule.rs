//! Rod against a rigid cylinder or sphere: PyElastica 0.3.3's `RodCylinderContact` and
//! `RodSphereContact` force law (`_contact_functions._calculate_contact_forces_rod_cylinder`).
//!
//! For each element k, with its contact segment from the element's centre
//! c_k = (x_k + x_(k+1)) / 2 along its edge l_k t_k (PyElastica's segment: it starts at the
//! centre, not at node k), and the obstacle's axis (a cylinder's segment; a sphere's centre):
//!
//! - d = closest-point vector from the element to the obstacle, |d| its length, n = d / |d|;
//! - gamma = (r_k + R) - |d|, the overlap; elements with gamma < -1e-5 are skipped;
//! - v_rel = v_obstacle - (v_k + v_(k+1)) / 2, v_n = (v_rel . n) n;
//! - f = H(gamma) (k gamma n - nu v_n) / 2  (H the Heaviside step: spring and dashpot act only
//!   in overlap);
//! - friction: slip s = v_rel - v_n, f -= min(c_v |s|, mu |f|) s / (|s| + 1e-14), the smaller of a
//!   viscous stiction term and Coulomb's bound;
//! - the rod's nodes k and k+1 each get -f (-2f/3 and -4f/3 at the first element, -4f/3 and
//!   -2f/3 at the last: PyElastica's weights), the obstacle 2f at the closest point.

use super::segment::{closest_segment_point, closest_segment_segment};
use super::{ContactLaw, ContactReport};
use crate::rod::Rod;
use crate::vec3::{cross, dot, norm, V3};

/// The obstacle's axis as the contact sees it.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Axis {
    /// A cylinder: its axis from `start` along `edge` (length L times the unit direction).
    Segment { start: V3, edge: V3 },
    /// A sphere: its centre.
    Point,
}

/// Adds the contact loads of one capsule-like obstacle (axis, radius `radius`, centre
/// `center` and velocity `velocity`) to the rod's external forces and fills `report`.
pub(crate) fn apply(rod: &mut Rod, axis: Axis, center: V3, radius: f64, velocity: V3, law: &ContactLaw, report: &mut ContactReport) {
    let n = rod.n;
    let (x, v, f) = (&rod.position, &rod.velocity, &mut rod.external_forces);
    // r_k = sqrt(V_k / (pi l_k)), as `Rod::radius`.
    let (vop, lengths, tg) = (&rod.volume_over_pi, &rod.lengths, &rod.tangents);
    for k in 0..n {
        let c = super::element_center(x, k);
        let l = lengths[k];
        let r = (vop[k] * (1.0 / lengths[k])).sqrt();
        // Exact pruning, tighter than PyElastica's per-element bound (the same forces): the
        // element's segment [c, c + l t] lies within l of c, so it is apart (gamma < -1e-5)
        // when c is more than r + R + l (+ 1e-5 of rounding slack) from the axis or the centre.
        let gap = match axis {
            Axis::Segment { start, edge: axis_edge, .. } => norm(closest_segment_point(start, axis_edge, c)),
            Axis::Point => norm([c[0] - center[0], c[1] - center[1], c[2] - center[2]]),
        };
        if gap >= (r + radius) + l + 2e-5 {
            continue;
        }
        let edge = [l * tg.x[k], l * tg.y[k], l * tg.z[k]];
        let (d, point) = match axis {
            Axis::Segment { start, edge: axis_edge, .. } => closest_segment_segment(c, edge, start, axis_edge),
            Axis::Point => (closest_segment_point(c, edge, center), center),
        };
        let dl = norm(d);
        let gamma = (r + radius) - dl;
        if gamma < -1e-5 || dl == 0.0 {
            // Apart; or the axes cross exactly (no direction: PyElastica divides by zero here).
            continue;
        }
        let nrm = [d[0] / dl, d[1] / dl, d[2] / dl];
        let mask = if gamma > 0.0 { 1.0 } else { 0.0 };
        let vrel = [
            velocity[0] - 0.5 * (v.x[k] + v.x[k + 1]),
            velocity[1] - 0.5 * (v.y[k] + v.y[k + 1]),
            velocity[2] - 0.5 * (v.z[k] + v.z[k + 1]),
        ];
        let vn_mag = dot(vrel, nrm);
        let mut net = [0.0; 3];
        let mut slip = [0.0; 3];
        for i in 0..3 {
            let spring = law.k * gamma * nrm[i];
            let vn = vn_mag * nrm[i];
            let damping = -law.nu * vn;
            net[i] = 0.5 * mask * (damping + spring);
            slip[i] = vrel[i] - vn;
        }
        let slip_mag = norm(slip);
        let stiction = law.velocity_damping_coefficient * slip_mag;
        let coulomb = law.friction_coefficient * norm(net);
        let friction = stiction.min(coulomb);
        for i in 0..3 {
            net[i] += -friction * (slip[i] / (slip_mag + 1e-14));
        }
        let (wk, wk1) = if k == 0 {
            (2.0 / 3.0, 4.0 / 3.0)
        } else if k == n - 1 {
            (4.0 / 3.0, 2.0 / 3.0)
        } else {
            (1.0, 1.0)
        };
        f.x[k] -= wk * net[0];
        f.y[k] -= wk * net[1];
        f.z[k] -= wk * net[2];
        f.x[k + 1] -= wk1 * net[0];
        f.y[k + 1] -= wk1 * net[1];
        f.z[k + 1] -= wk1 * net[2];
        let on_obstacle = [2.0 * net[0], 2.0 * net[1], 2.0 * net[2]];
        let arm = [point[0] - center[0], point[1] - center[1], point[2] - center[2]];
        report.add(on_obstacle, cross(arm, on_obstacle), gamma, mask > 0.0);
    }
}

/// PyElastica 0.1's `ExternalContact` against a cylinder (`_elastica_numba/_joint.py`,
/// `_calculate_contact_forces`), the contact of the Elastica RL benchmark's original code. It
/// differs from [`apply`] in four ways:
/// - the element's segment runs from node k along l_k t_k (not from the element's centre);
/// - besides the penalty it applies the normal force that balances the rod's own load into the
///   cylinder, N = |min(F_eq . n, 0)| with F_eq = -((F_ext + F_int)_k + (F_ext + F_int)_(k+1)) / 2
///   + F_cyl (F_cyl the reaction the cylinder has collected so far this step), whenever
///   gamma >= -1e-5, overlapping or not: f = (N + H(gamma) (k gamma + nu (v_rod - v_cyl) . n) / 2) n;
/// - the first element's nodes take -f/2 and -f, every other element's -f and -f (its branch for
///   the last element can never run), the cylinder 1.5 f and 2 f;
/// - no friction.
///
/// The elements are taken in order, each seeing the loads the earlier ones (and the obstacles
/// before this one) left, as in the original; the rod's internal forces are this step's.
#[allow(clippy::too_many_arguments)]
pub(crate) fn apply_pyelastica01(rod: &mut Rod, start: V3, edge_cyl: V3, length_cyl: f64, center: V3, radius: f64, velocity: V3, law: &ContactLaw, report: &mut ContactReport) {
    let n = rod.n;
    let (x, v, f, fi) = (&rod.position, &rod.velocity, &mut rod.external_forces, &rod.internal_forces);
    let (vop, lengths, tg) = (&rod.volume_over_pi, &rod.lengths, &rod.tangents);
    let mut on_cylinder = [0.0; 3];
    for k in 0..n {
        let xk = [x.x[k], x.y[k], x.z[k]];
        let l = lengths[k];
        let r = (vop[k] * (1.0 / l)).sqrt();
        let radii = r + radius;
        // Its coarse prune: the node's distance to the cylinder's base against both lengths.
        if norm([xk[0] - start[0], xk[1] - start[1], xk[2] - start[2]]) >= radii + (l + length_cyl) {
            continue;
        }
        let edge = [l * tg.x[k], l * tg.y[k], l * tg.z[k]];
        let (d, point) = closest_segment_segment(xk, edge, start, edge_cyl);
        let dl = norm(d);
        let gamma = radii - dl;
        if gamma < -1e-5 || dl == 0.0 {
            continue;
        }
        let nrm = [d[0] / dl, d[1] / dl, d[2] / dl];
        let eq: V3 = std::array::from_fn(|i| {
            let (fx, ix) = (f.parts()[i], fi.parts()[i]);
            -(0.5 * (fx[k] + fx[k + 1] + ix[k] + ix[k + 1])) + on_cylinder[i]
        });
        let normal_force = dot(eq, nrm).min(0.0).abs();
        let mask = if gamma > 0.0 { 1.0 } else { 0.0 };
        let vin = [0.5 * (v.x[k] + v.x[k + 1]) - velocity[0], 0.5 * (v.y[k] + v.y[k + 1]) - velocity[1], 0.5 * (v.z[k] + v.z[k + 1]) - velocity[2]];
        let damping = law.nu * dot(vin, nrm);
        let magnitude = normal_force + 0.5 * mask * (damping + law.k * gamma);
        let net = nrm.map(|c| magnitude * c);
        let (wk, wk1, wc) = if k == 0 { (0.5, 1.0, 1.5) } else { (1.0, 1.0, 2.0) };
        f.x[k] -= wk * net[0];
        f.y[k] -= wk * net[1];
        f.z[k] -= wk * net[2];
        f.x[k + 1] -= wk1 * net[0];
        f.y[k + 1] -= wk1 * net[1];
        f.z[k + 1] -= wk1 * net[2];
        let pushed = net.map(|c| wc * c);
        for i in 0..3 {
            on_cylinder[i] += pushed[i];
        }
        let arm = [point[0] - center[0], point[1] - center[1], point[2] - center[2]];
        report.add(pushed, cross(arm, pushed), gamma, mask > 0.0 || normal_force > 0.0);
    }
}
