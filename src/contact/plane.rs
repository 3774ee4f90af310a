//! Rod against a rigid plane: PyElastica 0.3.3's `InteractionPlane` (Gazzola et al., R. Soc.
//! open sci. 2018, eq. 4.8; `_contact_functions._calculate_contact_forces_rod_plane`).
//!
//! For each element k with centre c_k, radius r_k, mass-weighted velocity
//! v_k = (m_k v_k + m_(k+1) v_(k+1)) / (m_k + m_(k+1)), and the plane (origin o, unit normal n):
//!
//! - gap g_k = n . (c_k - o) - r_k; elements with g_k > 1e-4 m (PyElastica's `surface_tol`)
//!   feel nothing;
//! - the plane's reaction cancels the push of the element's load into the plane: with
//!   F_k = (f_k + f_(k+1)) / 2 (plus half of f_0 at the first element and half of f_n at the
//!   last), f the internal plus external node forces so far, R_k = -min(n . F_k, 0) n;
//! - a penalty spring on the penetration, -k min(g_k, 0) n, and a dashpot on the normal
//!   velocity, -nu (n . v_k) n (acting within the 1e-4 m band, as in PyElastica);
//! - the element's total is shared half and half by nodes k and k+1.

use super::{ContactLaw, ContactReport};
use crate::rod::Rod;
use crate::vec3::{dot, V3};

/// PyElastica's `surface_tol`: elements farther than this from the plane (m) feel no force.
pub const SURFACE_TOLERANCE: f64 = 1.0e-4;

/// Adds the plane's loads to the rod's external forces and fills `report`.
pub(crate) fn apply(rod: &mut Rod, origin: V3, normal: V3, law: &ContactLaw, report: &mut ContactReport) {
    let n = rod.n;
    let (x, v, m) = (&rod.position, &rod.velocity, &rod.mass);
    let (fi, fe) = (&rod.internal_forces, &mut rod.external_forces);
    // r_k = sqrt(V_k / (pi l_k)), as `Rod::radius`.
    let (vop, lengths) = (&rod.volume_over_pi, &rod.lengths);
    // The node force before this plane adds to it: f_(k+1) is read before element k writes it.
    let node_force = |fe: &crate::soa::Vectors, j: usize| [fi.x[j] + fe.x[j], fi.y[j] + fe.y[j], fi.z[j] + fe.z[j]];
    let mut f_k = node_force(fe, 0);
    for k in 0..n {
        let f_k1 = node_force(fe, k + 1);
        let c = super::element_center(x, k);
        let gap = dot(normal, [c[0] - origin[0], c[1] - origin[1], c[2] - origin[2]]) - (vop[k] * (1.0 / lengths[k])).sqrt();
        if gap > SURFACE_TOLERANCE {
            f_k = f_k1;
            continue;
        }
        let mut load = [0.5 * (f_k[0] + f_k1[0]), 0.5 * (f_k[1] + f_k1[1]), 0.5 * (f_k[2] + f_k1[2])];
        if k == 0 {
            for i in 0..3 {
                load[i] += 0.5 * f_k[i];
            }
        }
        if k == n - 1 {
            for i in 0..3 {
                load[i] += 0.5 * f_k1[i];
            }
        }
        let push = dot(normal, load);
        let (mk, mk1) = (m[k], m[k + 1]);
        let vel: V3 = [
            (mk1 * v.x[k + 1] + mk * v.x[k]) / (mk1 + mk),
            (mk1 * v.y[k + 1] + mk * v.y[k]) / (mk1 + mk),
            (mk1 * v.z[k + 1] + mk * v.z[k]) / (mk1 + mk),
        ];
        let vn = dot(normal, vel);
        let penetration = gap.min(0.0);
        let mut total = [0.0; 3];
        for i in 0..3 {
            let reaction = if push > 0.0 { 0.0 } else { -(normal[i] * push) };
            let elastic = -law.k * (normal[i] * penetration);
            let damping = -law.nu * (normal[i] * vn);
            total[i] = reaction + elastic + damping;
        }
        fe.x[k] += 0.5 * total[0];
        fe.y[k] += 0.5 * total[1];
        fe.z[k] += 0.5 * total[2];
        fe.x[k + 1] += 0.5 * total[0];
        fe.y[k + 1] += 0.5 * total[1];
        fe.z[k + 1] += 0.5 * total[2];
        report.add([-total[0], -total[1], -total[2]], [0.0; 3], -gap, gap < 0.0);
        f_k = f_k1;
    }
}
