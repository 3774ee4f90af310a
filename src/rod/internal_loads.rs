//! Internal loads: stress and couple from the constitutive law, then node forces and element
//! torques (Gazzola et al. 2018, as implemented in PyElastica 0.3.3).
//!
//! Three fused passes, each one loop over its grid with the quantities kept in registers:
//! elements (geometry, shear strain, stress, Q^T n / e), Voronoi points (dilatation, curvature,
//! couple and its transport term), elements again (torques), plus the node difference of the
//! stress. The per-item physics lives in [`super::geometry`] and [`super::strains`].

use super::geometry::{element_geometry, voronoi_dilatation};
use super::strains::{curvature, shear_stretch_strain};
use super::Rod;
use crate::calculus::{difference, trapezoid};
use crate::lanes::detached::{input, output};
use crate::soa::detached::{input3, input9, output3};
use crate::lanes::{at3, at9, cross3, dot3, for_each_block, set3, Block, In, Lane, Out};

/// Geometry, strains, n_k = S_k (sigma_k - sigma0_k) (local), and the node forces
/// F = Delta(Q^T n / e): F_0 = q_0, F_j = q_j - q_(j-1), F_n = -q_(n-1).
pub fn compute_internal_forces(rod: &mut Rod) {
    compute_internal_forces_lanes::<f64, true>(rod);
}

/// [`compute_internal_forces`] on lanes of `W`. With `FULL` false it skips the stores that no
/// later kernel of the step reads (sigma): the stepper's lean steps, see [`crate::sim::Simulation::run`].
#[inline(always)]
pub(crate) fn compute_internal_forces_lanes<W: Lane, const FULL: bool>(rod: &mut Rod) {
    // SAFETY: the passes run at once, while `rod` is borrowed.
    unsafe {
        for_each_block::<W, _>(&mut force_pass::<FULL>(rod));
        for_each_block::<W, _>(&mut difference_pass(rod));
    }
}

/// The four passes of [`compute_internal_forces`] and [`compute_internal_torques`] with their
/// streams set up once: [`crate::sim::Simulation::run`] builds them once per call instead of once
/// per step (the set-up, ~100 pointers taken and lengths checked, was ~10 % of a step's
/// instructions at n = 30).
pub(crate) struct InternalLoadPasses<'a, const FULL: bool> {
    forces: ElementForcePass<'a, FULL>,
    difference: Difference<'a>,
    voronoi: VoronoiPass<'a, FULL>,
    torques: TorquePass<'a>,
}

impl<'a, const FULL: bool> InternalLoadPasses<'a, FULL> {
    /// # Safety
    /// As for [`crate::lanes::detached`] streams: while the passes are in use, the rod's arrays
    /// are neither reallocated nor dropped, and no reference into them is alive during [`Self::run`].
    #[inline(always)]
    pub(crate) unsafe fn new(rod: &mut Rod) -> Self {
        unsafe { Self { forces: force_pass(rod), difference: difference_pass(rod), voronoi: voronoi_pass(rod), torques: torque_pass(rod) } }
    }

    /// Stresses, couples, node forces and element torques of the rod's current state.
    #[inline(always)]
    pub(crate) fn run<W: Lane>(&mut self) {
        for_each_block::<W, _>(&mut self.forces);
        for_each_block::<W, _>(&mut self.difference);
        for_each_block::<W, _>(&mut self.voronoi);
        for_each_block::<W, _>(&mut self.torques);
    }
}

/// # Safety
/// As [`InternalLoadPasses::new`].
#[inline(always)]
unsafe fn difference_pass<'a>(rod: &mut Rod) -> Difference<'a> {
    let n = rod.n;
    unsafe {
        Difference {
            len: n + 1,
            lower: input3(&rod.global_stress_padded, 0, n + 1),
            upper: input3(&rod.global_stress_padded, 1, n + 1),
            out: output3(&mut rod.internal_forces, 0, n + 1),
        }
    }
}

/// # Safety
/// As [`InternalLoadPasses::new`].
#[inline(always)]
unsafe fn force_pass<'a, const FULL: bool>(rod: &mut Rod) -> ElementForcePass<'a, FULL> {
    let n = rod.n;
    // SAFETY: the caller keeps the arrays in place and unborrowed while the pass runs.
    unsafe {
        ElementForcePass::<FULL> {
            len: n,
            x0: input3(&rod.position, 0, n),
            x1: input3(&rod.position, 1, n),
            v0: input3(&rod.velocity, 0, n),
            v1: input3(&rod.velocity, 1, n),
            q: input9(&rod.director, 0, n),
            inv_l0: input(&rod.inv_rest_lengths, 0, n),
            l0: input(&rod.rest_lengths, 0, n),
            rest_sigma: input3(&rod.rest_sigma, 0, n),
            shear_matrix: input3(&rod.shear_matrix, 0, n),
            lengths: output(&mut rod.lengths, 0, n),
            tangents: output3(&mut rod.tangents, 0, n),
            dilatation: output(&mut rod.dilatation, 0, n),
            dilatation_rate: output(&mut rod.dilatation_rate, 0, n),
            inv_dilatation: output(&mut rod.inv_dilatation, 0, n),
            local_tangent: output3(&mut rod.local_tangent, 0, n),
            sigma: output3(&mut rod.sigma, 0, n),
            stress: output3(&mut rod.internal_stress, 0, n),
            global_stress: output3(&mut rod.global_stress_padded, 1, n),
        }
    }
}

struct ElementForcePass<'a, const FULL: bool> {
    len: usize,
    /// Positions and velocities of the element's first (x0, v0) and second (x1, v1) node.
    x0: [In<'a>; 3],
    x1: [In<'a>; 3],
    v0: [In<'a>; 3],
    v1: [In<'a>; 3],
    q: [In<'a>; 9],
    inv_l0: In<'a>,
    /// l0, for 1 / e = l0 / l in the default (fma) build.
    #[cfg_attr(feature = "pyelastica-bits", allow(dead_code))]
    l0: In<'a>,
    rest_sigma: [In<'a>; 3],
    shear_matrix: [In<'a>; 3],
    lengths: Out<'a>,
    tangents: [Out<'a>; 3],
    dilatation: Out<'a>,
    dilatation_rate: Out<'a>,
    inv_dilatation: Out<'a>,
    local_tangent: [Out<'a>; 3],
    sigma: [Out<'a>; 3],
    stress: [Out<'a>; 3],
    /// Q^T n / e, element k at index k (the padded array from index 1).
    global_stress: [Out<'a>; 3],
}

impl<const FULL: bool> Block for ElementForcePass<'_, FULL> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, k: usize) {
        // SAFETY: k + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            let g = element_geometry::<L>(
                at3(&self.x0, k),
                at3(&self.x1, k),
                at3(&self.v0, k),
                at3(&self.v1, k),
                self.inv_l0.at(k),
            );
            self.lengths.set(k, g.length);
            set3(&mut self.tangents, k, g.tangent);
            self.dilatation.set(k, g.dilatation);
            self.dilatation_rate.set(k, g.dilatation_rate);
            let q = at9::<L>(&self.q, k);
            let (qt, sigma) = shear_stretch_strain(&q, g.tangent, g.dilatation);
            set3(&mut self.local_tangent, k, qt);
            if FULL {
                set3(&mut self.sigma, k, sigma);
            }
            let (s0, sm) = (at3::<L>(&self.rest_sigma, k), at3::<L>(&self.shear_matrix, k));
            let stress = [sm[0] * (sigma[0] - s0[0]), sm[1] * (sigma[1] - s0[1]), sm[2] * (sigma[2] - s0[2])];
            set3(&mut self.stress, k, stress);
            // Q^T n / e: column i of Q dotted with n. 1 / e is PyElastica's division, or with
            // the default (fma) build l0 (1 / l) from the tangent's reciprocal (one division less).
            #[cfg(feature = "pyelastica-bits")]
            let ie = L::splat(1.0) / g.dilatation;
            #[cfg(not(feature = "pyelastica-bits"))]
            let ie = self.l0.at::<L>(k) * g.inv_length;
            self.inv_dilatation.set(k, ie);
            let global = [
                dot3([q[0], q[3], q[6]], stress) * ie,
                dot3([q[1], q[4], q[7]], stress) * ie,
                dot3([q[2], q[5], q[8]], stress) * ie,
            ];
            set3(&mut self.global_stress, k, global);
        }
    }
}

/// out_j = p_(j+1) - p_j on a zero-padded array ([`crate::calculus::difference`]).
struct Difference<'a> {
    len: usize,
    lower: [In<'a>; 3],
    upper: [In<'a>; 3],
    out: [Out<'a>; 3],
}

impl Block for Difference<'_> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, j: usize) {
        // SAFETY: j + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            let (hi, lo) = (at3::<L>(&self.upper, j), at3::<L>(&self.lower, j));
            set3(&mut self.out, j, [difference(lo[0], hi[0]), difference(lo[1], hi[1]), difference(lo[2], hi[2])]);
        }
    }
}

/// Element torques (local):
/// Delta(tau / eps^3) + A[(kappa x tau) D0 / eps^3] + (Q t x n) l0 + (J w / e) x w + (J w / e) (de/dt) / e,
/// with tau_k = B_k (kappa_k - kappa0_k). Runs after [`compute_internal_forces`] (it uses n, e,
/// de/dt, lengths and Q t from it).
pub fn compute_internal_torques(rod: &mut Rod) {
    compute_internal_torques_lanes::<f64, true>(rod);
}

/// [`compute_internal_torques`] on lanes of `W`; `FULL` false skips the stores of the Voronoi
/// dilatation, kappa and tau (read by diagnostics only).
#[inline(always)]
pub(crate) fn compute_internal_torques_lanes<W: Lane, const FULL: bool>(rod: &mut Rod) {
    // SAFETY: the passes run at once, while `rod` is borrowed.
    unsafe {
        for_each_block::<W, _>(&mut voronoi_pass::<FULL>(rod));
        for_each_block::<W, _>(&mut torque_pass(rod));
    }
}

/// # Safety
/// As [`InternalLoadPasses::new`].
#[inline(always)]
unsafe fn voronoi_pass<'a, const FULL: bool>(rod: &mut Rod) -> VoronoiPass<'a, FULL> {
    let n = rod.n;
    let m = n - 1;
    // SAFETY: the caller keeps the arrays in place and unborrowed while the pass runs.
    unsafe {
        VoronoiPass::<FULL> {
            len: m,
            q0: input9(&rod.director, 0, m),
            q1: input9(&rod.director, 1, m),
            l0: input(&rod.lengths, 0, m),
            l1: input(&rod.lengths, 1, m),
            inv_d0: input(&rod.inv_rest_voronoi_lengths, 0, m),
            d0: input(&rod.rest_voronoi_lengths, 0, m),
            rest_kappa: input3(&rod.rest_kappa, 0, m),
            bend_matrix: input3(&rod.bend_matrix, 0, m),
            voronoi_dilatation: output(&mut rod.voronoi_dilatation, 0, m),
            kappa: output3(&mut rod.kappa, 0, m),
            couple: output3(&mut rod.internal_couple, 0, m),
            couple_scaled: output3(&mut rod.couple_padded, 1, m),
            transport: output3(&mut rod.transport_padded, 1, m),
        }
    }
}

/// # Safety
/// As [`InternalLoadPasses::new`].
#[inline(always)]
unsafe fn torque_pass<'a>(rod: &mut Rod) -> TorquePass<'a> {
    let n = rod.n;
    // SAFETY: the caller keeps the arrays in place and unborrowed while the pass runs.
    unsafe {
        TorquePass {
            len: n,
            couple_lower: input3(&rod.couple_padded, 0, n),
            couple_upper: input3(&rod.couple_padded, 1, n),
            transport_lower: input3(&rod.transport_padded, 0, n),
            transport_upper: input3(&rod.transport_padded, 1, n),
            local_tangent: input3(&rod.local_tangent, 0, n),
            stress: input3(&rod.internal_stress, 0, n),
            omega: input3(&rod.omega, 0, n),
            inertia: input3(&rod.inertia, 0, n),
            l0: input(&rod.rest_lengths, 0, n),
            inv_dilatation: input(&rod.inv_dilatation, 0, n),
            dilatation_rate: input(&rod.dilatation_rate, 0, n),
            out: output3(&mut rod.internal_torques, 0, n),
        }
    }
}

struct VoronoiPass<'a, const FULL: bool> {
    len: usize,
    /// Directors and lengths of the elements before (q0, l0) and after (q1, l1) the point.
    q0: [In<'a>; 9],
    q1: [In<'a>; 9],
    l0: In<'a>,
    l1: In<'a>,
    inv_d0: In<'a>,
    d0: In<'a>,
    rest_kappa: [In<'a>; 3],
    bend_matrix: [In<'a>; 3],
    voronoi_dilatation: Out<'a>,
    kappa: [Out<'a>; 3],
    couple: [Out<'a>; 3],
    /// tau / eps^3, Voronoi point k at index k (padded array from index 1).
    couple_scaled: [Out<'a>; 3],
    /// (kappa x tau) D0 / eps^3, likewise.
    transport: [Out<'a>; 3],
}

impl<const FULL: bool> Block for VoronoiPass<'_, FULL> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, k: usize) {
        // SAFETY: k + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            let inv_d0 = self.inv_d0.at::<L>(k);
            let eps = voronoi_dilatation(self.l0.at::<L>(k), self.l1.at(k), inv_d0);
            let kappa = curvature(&at9::<L>(&self.q0, k), &at9(&self.q1, k), inv_d0);
            let (k0, bm) = (at3::<L>(&self.rest_kappa, k), at3::<L>(&self.bend_matrix, k));
            let tau = [bm[0] * (kappa[0] - k0[0]), bm[1] * (kappa[1] - k0[1]), bm[2] * (kappa[2] - k0[2])];
            if FULL {
                self.voronoi_dilatation.set(k, eps);
                set3(&mut self.kappa, k, kappa);
                set3(&mut self.couple, k, tau);
            }
            let inv_eps3 = L::splat(1.0) / (eps * (eps * eps));
            set3(&mut self.couple_scaled, k, [tau[0] * inv_eps3, tau[1] * inv_eps3, tau[2] * inv_eps3]);
            let d = self.d0.at::<L>(k);
            let kt = cross3(kappa, tau);
            let transport = [kt[0] * d * inv_eps3, kt[1] * d * inv_eps3, kt[2] * d * inv_eps3];
            set3(&mut self.transport, k, transport);
        }
    }
}

struct TorquePass<'a> {
    len: usize,
    /// The padded tau / eps^3 and transport arrays at items k (lower) and k + 1 (upper).
    couple_lower: [In<'a>; 3],
    couple_upper: [In<'a>; 3],
    transport_lower: [In<'a>; 3],
    transport_upper: [In<'a>; 3],
    local_tangent: [In<'a>; 3],
    stress: [In<'a>; 3],
    omega: [In<'a>; 3],
    inertia: [In<'a>; 3],
    l0: In<'a>,
    /// 1 / e from the force pass (the same division).
    inv_dilatation: In<'a>,
    dilatation_rate: In<'a>,
    out: [Out<'a>; 3],
}

impl Block for TorquePass<'_> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, k: usize) {
        // SAFETY: k + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            let l0 = self.l0.at::<L>(k);
            // (Q t x n) l0
            let pn = cross3(at3::<L>(&self.local_tangent, k), at3::<L>(&self.stress, k));
            let sc = [pn[0] * l0, pn[1] * l0, pn[2] * l0];
            // J w / e, (J w / e) x w, (J w / e) de/dt / e
            let ie = self.inv_dilatation.at::<L>(k);
            let [wx, wy, wz] = at3::<L>(&self.omega, k);
            let [jx, jy, jz] = at3::<L>(&self.inertia, k);
            let (j0, j1, j2) = (jx * wx * ie, jy * wy * ie, jz * wz * ie);
            let tr = cross3([j0, j1, j2], [wx, wy, wz]);
            let de_e = self.dilatation_rate.at::<L>(k) * ie;
            let jw = [j0, j1, j2];
            let (au, al) = (at3::<L>(&self.couple_upper, k), at3::<L>(&self.couple_lower, k));
            let (cu, cl) = (at3::<L>(&self.transport_upper, k), at3::<L>(&self.transport_lower, k));
            let mut out = [L::splat(0.0); 3];
            for c in 0..3 {
                out[c] = jw[c].mul_add(de_e, difference(al[c], au[c]) + trapezoid(cl[c], cu[c]) + sc[c] + tr[c]);
            }
            set3(&mut self.out, k, out);
        }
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
