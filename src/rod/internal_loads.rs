//! Internal loads: stress and couple from the constitutive law, then node forces and element
//! torques (Gazzola et al. 2018, as implemented in PyElastica 0.3.3).

use super::strains::{compute_bending_twist_strains, compute_shear_stretch_strains};
use super::Rod;
use crate::calculus::{difference_at, trapezoid_at};

/// Strains, n_k = S_k (sigma_k - sigma0_k) (local), and the node forces F = Delta(Q^T n / e):
/// F_0 = q_0, F_j = q_j - q_(j-1), F_n = -q_(n-1).
#[inline(always)]
pub fn compute_internal_forces(rod: &mut Rod) {
    compute_shear_stretch_strains(rod);
    let n = rod.n;
    let q: [&[f64]; 9] = std::array::from_fn(|i| &rod.director.m[i][..n]);
    let [sx, sy, sz] = rod.sigma.parts();
    let [rx, ry, rz] = rod.rest_sigma.parts();
    let [kx, ky, kz] = rod.shear_matrix.parts();
    let e = &rod.dilatation[..n];
    let [nx_out, ny_out, nz_out] = rod.internal_stress.parts_mut();
    let [gx, gy, gz] = rod.global_stress_padded.parts_mut();
    let (nx_out, ny_out, nz_out) = (&mut nx_out[..n], &mut ny_out[..n], &mut nz_out[..n]);
    let (gx, gy, gz) = (&mut gx[1..n + 1], &mut gy[1..n + 1], &mut gz[1..n + 1]);
    let (sx, sy, sz, rx, ry, rz, kx, ky, kz) = (&sx[..n], &sy[..n], &sz[..n], &rx[..n], &ry[..n], &rz[..n], &kx[..n], &ky[..n], &kz[..n]);
    for k in 0..n {
        let nx = kx[k] * (sx[k] - rx[k]);
        let ny = ky[k] * (sy[k] - ry[k]);
        let nz = kz[k] * (sz[k] - rz[k]);
        nx_out[k] = nx;
        ny_out[k] = ny;
        nz_out[k] = nz;
        // Q^T n / e: column i of Q dotted with n.
        let ie = 1.0 / e[k];
        gx[k] = (q[0][k] * nx + q[3][k] * ny + q[6][k] * nz) * ie;
        gy[k] = (q[1][k] * nx + q[4][k] * ny + q[7][k] * nz) * ie;
        gz[k] = (q[2][k] * nx + q[5][k] * ny + q[8][k] * nz) * ie;
    }
    for c in 0..3 {
        let g = &rod.global_stress_padded.parts()[c][..n + 2];
        let f = &mut rod.internal_forces.parts_mut()[c][..n + 1];
        for j in 0..n + 1 {
            f[j] = difference_at(g, j);
        }
    }
}

/// Element torques (local):
/// Delta(tau / eps^3) + A[(kappa x tau) D0 / eps^3] + (Q t x n) l0 + (J w / e) x w + (J w / e) (de/dt) / e,
/// with tau_k = B_k (kappa_k - kappa0_k). Runs after [`compute_internal_forces`] (it uses n, e,
/// eps, de/dt and Q t from it).
#[inline(always)]
pub fn compute_internal_torques(rod: &mut Rod) {
    compute_bending_twist_strains(rod);
    let n = rod.n;
    let m = n - 1;
    {
        let [kx, ky, kz] = rod.kappa.parts();
        let [rx, ry, rz] = rod.rest_kappa.parts();
        let [bx, by, bz] = rod.bend_matrix.parts();
        let (kx, ky, kz, rx, ry, rz, bx, by, bz) = (&kx[..m], &ky[..m], &kz[..m], &rx[..m], &ry[..m], &rz[..m], &bx[..m], &by[..m], &bz[..m]);
        let (eps, d0) = (&rod.voronoi_dilatation[..m], &rod.rest_voronoi_lengths[..m]);
        let [tx, ty, tz] = rod.internal_couple.parts_mut();
        let (tx, ty, tz) = (&mut tx[..m], &mut ty[..m], &mut tz[..m]);
        let [ax, ay, az] = rod.couple_padded.parts_mut();
        let (ax, ay, az) = (&mut ax[1..m + 1], &mut ay[1..m + 1], &mut az[1..m + 1]);
        let [cx, cy, cz] = rod.transport_padded.parts_mut();
        let (cx, cy, cz) = (&mut cx[1..m + 1], &mut cy[1..m + 1], &mut cz[1..m + 1]);
        for k in 0..m {
            let (t0, t1, t2) = (bx[k] * (kx[k] - rx[k]), by[k] * (ky[k] - ry[k]), bz[k] * (kz[k] - rz[k]));
            tx[k] = t0;
            ty[k] = t1;
            tz[k] = t2;
            let inv_eps3 = 1.0 / (eps[k] * (eps[k] * eps[k]));
            ax[k] = t0 * inv_eps3;
            ay[k] = t1 * inv_eps3;
            az[k] = t2 * inv_eps3;
            // (kappa x tau) D0 / eps^3
            let d = d0[k];
            cx[k] = (ky[k] * t2 - kz[k] * t1) * d * inv_eps3;
            cy[k] = (kz[k] * t0 - kx[k] * t2) * d * inv_eps3;
            cz[k] = (kx[k] * t1 - ky[k] * t0) * d * inv_eps3;
        }
    }
    let [ax, ay, az] = rod.couple_padded.parts();
    let [cx, cy, cz] = rod.transport_padded.parts();
    let [px, py, pz] = rod.local_tangent.parts();
    let [nx, ny, nz] = rod.internal_stress.parts();
    let [wx, wy, wz] = rod.omega.parts();
    let [jx, jy, jz] = rod.inertia.parts();
    let [ox, oy, oz] = rod.internal_torques.parts_mut();
    torque_pass(
        n,
        [ax, ay, az],
        [cx, cy, cz],
        [px, py, pz],
        [nx, ny, nz],
        [wx, wy, wz],
        [jx, jy, jz],
        [&rod.rest_lengths, &rod.dilatation, &rod.dilatation_rate],
        [ox, oy, oz],
    );
}

/// The element pass of the torques. Separate, with slice arguments, so that the compiler knows
/// the outputs alias no input (Rust `&mut` parameters are `noalias`) and vectorises without
/// run-time overlap checks.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn torque_pass(
    n: usize,
    a: [&[f64]; 3],
    c: [&[f64]; 3],
    p: [&[f64]; 3],
    s: [&[f64]; 3],
    w: [&[f64]; 3],
    j: [&[f64]; 3],
    scalars: [&[f64]; 3],
    out: [&mut [f64]; 3],
) {
    let (ax, ay, az) = (&a[0][..n + 1], &a[1][..n + 1], &a[2][..n + 1]);
    let (cx, cy, cz) = (&c[0][..n + 1], &c[1][..n + 1], &c[2][..n + 1]);
    let (px, py, pz) = (&p[0][..n], &p[1][..n], &p[2][..n]);
    let (nx, ny, nz) = (&s[0][..n], &s[1][..n], &s[2][..n]);
    let (wx, wy, wz) = (&w[0][..n], &w[1][..n], &w[2][..n]);
    let (jx, jy, jz) = (&j[0][..n], &j[1][..n], &j[2][..n]);
    let (l0, e, de) = (&scalars[0][..n], &scalars[1][..n], &scalars[2][..n]);
    let [ox, oy, oz] = out;
    let (ox, oy, oz) = (&mut ox[..n], &mut oy[..n], &mut oz[..n]);
    for k in 0..n {
        // (Q t x n) l0
        let sc0 = (py[k] * nz[k] - pz[k] * ny[k]) * l0[k];
        let sc1 = (pz[k] * nx[k] - px[k] * nz[k]) * l0[k];
        let sc2 = (px[k] * ny[k] - py[k] * nx[k]) * l0[k];
        // J w / e, (J w / e) x w, (J w / e) de/dt / e
        let ie = 1.0 / e[k];
        let (j0, j1, j2) = (jx[k] * wx[k] * ie, jy[k] * wy[k] * ie, jz[k] * wz[k] * ie);
        let tr0 = j1 * wz[k] - j2 * wy[k];
        let tr1 = j2 * wx[k] - j0 * wz[k];
        let tr2 = j0 * wy[k] - j1 * wx[k];
        let de_e = de[k] * ie;
        ox[k] = difference_at(ax, k) + trapezoid_at(cx, k) + sc0 + tr0 + j0 * de_e;
        oy[k] = difference_at(ay, k) + trapezoid_at(cy, k) + sc1 + tr1 + j1 * de_e;
        oz[k] = difference_at(az, k) + trapezoid_at(cz, k) + sc2 + tr2 + j2 * de_e;
    }
}

#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};

    #[test]
    fn rest_state_has_zero_internal_loads() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        rod.compute_internal_loads();
        // The 1e-14 length guard cancels in sigma = e Q t - d3 (e t = dx / l0 up to rounding), so
        // the rest strain is round-off: a few ulps of 1, times EA = 12.7 N, bounds the forces.
        let ea = rod.shear_matrix.z[0];
        for f in rod.internal_forces.to_vec() {
            assert!(f.iter().all(|x| x.abs() <= 4.0 * f64::EPSILON * ea), "{f:?}");
        }
        for t in rod.internal_torques.to_vec() {
            assert!(t.iter().all(|x| x.abs() < 1e-14), "{t:?}");
        }
    }

    /// Newton's third law: internal forces sum to zero for any state.
    #[test]
    fn internal_forces_are_self_equilibrated() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        for j in 0..rod.n_nodes() {
            let s = j as f64;
            rod.position.x[j] += 1e-3 * (0.7 * s).sin();
            rod.position.y[j] += 5e-4 * (0.3 * s).cos();
            rod.position.z[j] *= 1.0 + 1e-3 * (s * 0.1).sin();
        }
        rod.compute_internal_loads();
        for i in 0..3 {
            let f = rod.internal_forces.parts()[i];
            let s: f64 = f.iter().sum();
            let m: f64 = f.iter().map(|x| x.abs()).sum();
            assert!(s.abs() <= 1e-14 * m.max(1e-300), "sum {s} of {m}");
        }
    }
}
