//! Position Verlet, split as PyElastica splits it: two kinematic half-steps around one
//! dynamic step. See [`crate::sim::Simulation::step`] for the full sequence.

use crate::damping::AnalyticalLinearDamper;
use crate::lanes::detached::input;
use crate::soa::detached::{input3, output3, output9};
use crate::lanes::{at3, dot3, for_each_block, in3, out3, out9, Block, In, Lane, Out};
use crate::rod::Rod;
use crate::so3::exp_neg_skew_lanes;

/// x += h v ; Q <- exp(-h \[omega\]x) Q, with omega local, so each director turns by |omega| h
/// about it. The rotation is [`crate::so3::exp_neg_skew`] (PyElastica's Rodrigues map with its
/// 1e-14 guard) evaluated for all elements at once: the sin / 1 - cos series, or libm for an
/// element turning faster than the series' range (rare).
pub fn kinematic_step(rod: &mut Rod, h: f64) {
    kinematic_step_lanes::<f64>(rod, h);
}

/// [`kinematic_step`] on lanes of `W`.
#[inline(always)]
pub(crate) fn kinematic_step_lanes<W: Lane>(rod: &mut Rod, h: f64) {
    let (n, nn) = (rod.n, rod.n + 1);
    let mut drift = Drift { len: nn, h, x: out3(rod.position.parts_mut(), nn), v: in3(rod.velocity.parts(), nn) };
    for_each_block::<W, _>(&mut drift);
    let mut turn = Turn { len: n, h, w: in3(rod.omega.parts(), n), q: out9(&mut rod.director.m, n) };
    for_each_block::<W, _>(&mut turn);
}

/// x += h v on nodes.
struct Drift<'a> {
    len: usize,
    h: f64,
    x: [Out<'a>; 3],
    v: [In<'a>; 3],
}

impl Block for Drift<'_> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, k: usize) {
        let h = L::splat(self.h);
        // SAFETY: k + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            for c in 0..3 {
                let x = h.mul_add(self.v[c].at::<L>(k), self.x[c].at::<L>(k));
                self.x[c].set(k, x);
            }
        }
    }
}

/// Q <- exp(-h [omega]x) Q on elements.
struct Turn<'a> {
    len: usize,
    h: f64,
    w: [In<'a>; 3],
    q: [Out<'a>; 9],
}

impl Block for Turn<'_> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, k: usize) {
        // SAFETY: k + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            let q = turned(L::splat(self.h), at3::<L>(&self.w, k), at9_out(&self.q, k));
            set9(&mut self.q, k, q);
        }
    }
}

/// exp(-h [omega]x) Q for one lane of elements; `q` row-major.
#[inline(always)]
fn turned<L: Lane>(h: L, w: [L; 3], q: [L; 9]) -> [L; 9] {
    let [r00, r01, r02, r10, r11, r12, r20, r21, r22] = exp_neg_skew_lanes([h * w[0], h * w[1], h * w[2]]);
    // Q <- R Q, column by column (column j holds entries j, 3 + j, 6 + j).
    let mut out = q;
    for j in 0..3 {
        let a = [q[j], q[3 + j], q[6 + j]];
        out[j] = dot3([r00, r01, r02], a);
        out[3 + j] = dot3([r10, r11, r12], a);
        out[6 + j] = dot3([r20, r21, r22], a);
    }
    out
}

/// Lane `k` of nine write streams (read back).
/// # Safety
/// As [`crate::lanes::In::at`].
#[inline(always)]
unsafe fn at9_out<L: Lane>(q: &[Out<'_>; 9], k: usize) -> [L; 9] {
    unsafe { [q[0].at(k), q[1].at(k), q[2].at(k), q[3].at(k), q[4].at(k), q[5].at(k), q[6].at(k), q[7].at(k), q[8].at(k)] }
}

/// # Safety
/// As [`crate::lanes::In::at`].
#[inline(always)]
unsafe fn set9<L: Lane>(q: &mut [Out<'_>; 9], k: usize, v: [L; 9]) {
    for i in 0..9 {
        unsafe { q[i].set(k, v[i]) };
    }
}

/// v += dt a ; omega += dt alpha (no damping; the validation suite's free-rod stepping).
pub fn dynamic_step(rod: &mut Rod, dt: f64) {
    for c in 0..3 {
        let a = &rod.acceleration.parts()[c];
        for (v, a) in rod.velocity.parts_mut()[c].iter_mut().zip(a.iter()) {
            *v = Lane::mul_add(dt, *a, *v);
        }
        let al = &rod.alpha.parts()[c];
        for (w, a) in rod.omega.parts_mut()[c].iter_mut().zip(al.iter()) {
            *w = Lane::mul_add(dt, *a, *w);
        }
    }
}

/// The stepper's kick, fused in one pass per grid: a = (F_int + F_ext) / m ;
/// alpha = J^-1 (tau_int + tau_ext) e ; v <- (v + dt a) exp(-c dt) ;
/// omega_i <- (omega_i + dt alpha_i) r_i^e (the damper, [`AnalyticalLinearDamper::dampen_rates`]).
/// Equal, bit for bit, to `update_accelerations`, `dynamic_step`, `dampen_rates` in sequence;
/// the clamped base's rates are zeroed by the caller afterwards (zero stays zero when damped).
pub fn kick_and_damp(rod: &mut Rod, dt: f64, damper: &AnalyticalLinearDamper) {
    kick_and_damp_lanes::<f64, true>(rod, dt, damper);
}

/// [`kick_and_damp`] on lanes of `W`; `FULL` false skips storing a and alpha (diagnostics).
#[inline(always)]
pub(crate) fn kick_and_damp_lanes<W: Lane, const FULL: bool>(rod: &mut Rod, dt: f64, damper: &AnalyticalLinearDamper) {
    let nn = rod.n + 1;
    let mut nodes = NodeKick::<FULL> {
        len: nn,
        dt,
        damping: damper.translational_factor(),
        internal: in3(rod.internal_forces.parts(), nn),
        external: in3(rod.external_forces.parts(), nn),
        inv_mass: In::new(&rod.inv_mass, nn),
        acceleration: out3(rod.acceleration.parts_mut(), nn),
        velocity: out3(rod.velocity.parts_mut(), nn),
    };
    for_each_block::<W, _>(&mut nodes);
    // SAFETY: the pass runs at once, while `rod` and `damper` are borrowed.
    for_each_block::<W, _>(&mut unsafe { ElementKick::<FULL>::new(rod, dt, damper) });
}

/// The leapfrog's kick and the full drift after it in one pass per grid (no diagnostics stored):
/// [`kick_and_damp`] then x += dt v, Q <- exp(-dt [omega]x) Q, the same operations in the same
/// order. The clamped base is left to the caller: its v and omega are zeroed, x and Q reset
/// afterwards, which gives the bits of zeroing before the drift (the drift of the base is
/// overwritten). Returns whether some node might be out of the blow-up bound (`|x - base|^2 <
/// bound2` failed or is NaN, on the drifted positions before the base is reset): the caller then
/// runs the exact check.
#[inline(always)]
pub(crate) fn kick_drift_lanes<W: Lane>(rod: &mut Rod, dt: f64, damper: &AnalyticalLinearDamper, base: [f64; 3], bound2: f64) -> bool {
    // SAFETY: the passes run at once, while `rod` and `damper` are borrowed.
    unsafe { KickDriftPasses::new(rod, dt, damper, base, bound2).run::<W>() }
}

/// The two passes of [`kick_drift_lanes`] with their streams set up once (as
/// [`crate::rod::internal_loads::InternalLoadPasses`], for [`crate::sim::Simulation::run`]).
pub(crate) struct KickDriftPasses<'a> {
    nodes: NodeKickDrift<'a>,
    elements: ElementKickTurn<'a>,
}

impl<'a> KickDriftPasses<'a> {
    /// # Safety
    /// As for [`crate::lanes::detached`] streams: while the passes are in use, the arrays of the
    /// rod and of the damper are neither reallocated nor dropped, and no reference into them is
    /// alive during [`Self::run`].
    #[inline(always)]
    pub(crate) unsafe fn new(rod: &mut Rod, dt: f64, damper: &AnalyticalLinearDamper, base: [f64; 3], bound2: f64) -> Self {
        let (n, nn) = (rod.n, rod.n + 1);
        // SAFETY: passed on to the caller.
        unsafe {
            let nodes = NodeKickDrift {
                len: nn,
                dt,
                damping: damper.translational_factor(),
                base,
                bound2,
                outside: false,
                internal: input3(&rod.internal_forces, 0, nn),
                external: input3(&rod.external_forces, 0, nn),
                inv_mass: input(&rod.inv_mass, 0, nn),
                velocity: output3(&mut rod.velocity, 0, nn),
                position: output3(&mut rod.position, 0, nn),
            };
            let elements = ElementKickTurn { kick: ElementKick::new(rod, dt, damper), q: output9(&mut rod.director, n) };
            Self { nodes, elements }
        }
    }

    /// One kick + drift; returns whether some node might be out of the blow-up bound (see
    /// [`kick_drift_lanes`]).
    #[inline(always)]
    pub(crate) fn run<W: Lane>(&mut self) -> bool {
        self.nodes.outside = false;
        for_each_block::<W, _>(&mut self.nodes);
        for_each_block::<W, _>(&mut self.elements);
        self.nodes.outside
    }
}

/// One component of a node's kick: a = (F_int + F_ext) / m and v <- (v + dt a) exp(-c dt),
/// with `im` = 1 / m and `c` = exp(-c dt).
#[inline(always)]
fn node_kick<L: Lane>(internal: L, external: L, im: L, v: L, dt: L, c: L) -> (L, L) {
    let a = (internal + external) * im;
    (a, dt.mul_add(a, v) * c)
}

struct NodeKickDrift<'a> {
    len: usize,
    dt: f64,
    damping: f64,
    base: [f64; 3],
    bound2: f64,
    outside: bool,
    internal: [In<'a>; 3],
    external: [In<'a>; 3],
    inv_mass: In<'a>,
    velocity: [Out<'a>; 3],
    position: [Out<'a>; 3],
}

impl Block for NodeKickDrift<'_> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, j: usize) {
        // SAFETY: j + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            let (dt, c, im) = (L::splat(self.dt), L::splat(self.damping), self.inv_mass.at::<L>(j));
            let mut d2 = L::splat(0.0);
            for i in 0..3 {
                let (_, v) = node_kick(self.internal[i].at(j), self.external[i].at(j), im, self.velocity[i].at(j), dt, c);
                self.velocity[i].set(j, v);
                let x = dt.mul_add(v, self.position[i].at::<L>(j));
                self.position[i].set(j, x);
                let d = x - L::splat(self.base[i]);
                d2 = d.mul_add(d, d2);
            }
            self.outside |= !d2.all_lt(self.bound2);
        }
    }
}

struct ElementKickTurn<'a> {
    kick: ElementKick<'a, false>,
    q: [Out<'a>; 9],
}

impl Block for ElementKickTurn<'_> {
    fn len(&self) -> usize {
        self.kick.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, k: usize) {
        // SAFETY: k + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            let w = self.kick.omega_after::<L>(k);
            let q = turned(L::splat(self.kick.dt), w, at9_out(&self.q, k));
            set9(&mut self.q, k, q);
        }
    }
}

struct NodeKick<'a, const FULL: bool> {
    len: usize,
    dt: f64,
    damping: f64,
    internal: [In<'a>; 3],
    external: [In<'a>; 3],
    inv_mass: In<'a>,
    acceleration: [Out<'a>; 3],
    velocity: [Out<'a>; 3],
}

impl<const FULL: bool> Block for NodeKick<'_, FULL> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, j: usize) {
        // SAFETY: j + L::WIDTH <= len, the length of every stream (Block::run's contract).
        unsafe {
            let (dt, c, im) = (L::splat(self.dt), L::splat(self.damping), self.inv_mass.at::<L>(j));
            for i in 0..3 {
                let (a, v) = node_kick(self.internal[i].at(j), self.external[i].at(j), im, self.velocity[i].at(j), dt, c);
                if FULL {
                    self.acceleration[i].set(j, a);
                }
                self.velocity[i].set(j, v);
            }
        }
    }
}

struct ElementKick<'a, const FULL: bool> {
    len: usize,
    dt: f64,
    r: [In<'a>; 3],
    ln_r: [In<'a>; 3],
    /// The damper's factors about d1 and d2 are equal on every element.
    isotropic_bending: bool,
    internal: [In<'a>; 3],
    external: [In<'a>; 3],
    inv_inertia: [In<'a>; 3],
    dilatation: In<'a>,
    alpha: [Out<'a>; 3],
    omega: [Out<'a>; 3],
}

impl<const FULL: bool> Block for ElementKick<'_, FULL> {
    fn len(&self) -> usize {
        self.len
    }
    #[inline(always)]
    unsafe fn run<L: Lane>(&mut self, k: usize) {
        // SAFETY: as below.
        unsafe { self.omega_after::<L>(k) };
    }
}

impl<'a, const FULL: bool> ElementKick<'a, FULL> {
    /// # Safety
    /// As [`KickDriftPasses::new`].
    #[inline(always)]
    unsafe fn new(rod: &mut Rod, dt: f64, damper: &AnalyticalLinearDamper) -> Self {
        let n = rod.n;
        let (r, ln_r) = damper.rotational_vectors();
        // SAFETY: passed on to the caller.
        unsafe {
            ElementKick {
                len: n,
                dt,
                r: input3(r, 0, n),
                ln_r: input3(ln_r, 0, n),
                isotropic_bending: damper.isotropic_bending(),
                internal: input3(&rod.internal_torques, 0, n),
                external: input3(&rod.external_torques, 0, n),
                inv_inertia: input3(&rod.inv_inertia, 0, n),
                dilatation: input(&rod.dilatation, 0, n),
                alpha: output3(&mut rod.alpha, 0, n),
                omega: output3(&mut rod.omega, 0, n),
            }
        }
    }

    /// Kicks and damps omega on lanes k.., stores it and returns it.
    /// # Safety
    /// k + L::WIDTH <= len, the length of every stream (Block::run's contract).
    #[inline(always)]
    unsafe fn omega_after<L: Lane>(&mut self, k: usize) -> [L; 3] {
        let mut out = [L::splat(0.0); 3];
        unsafe {
            let (dt, e) = (L::splat(self.dt), self.dilatation.at::<L>(k));
            // (No closure here: a closure does not inherit the SIMD target feature, and the
            // intrinsics inside it would not be inlined.)
            let (r, ln_r) = (at3::<L>(&self.r, k), at3::<L>(&self.ln_r, k));
            let f0 = AnalyticalLinearDamper::rotational_factor(r[0], ln_r[0], e);
            // Equal bending factors (a round cross-section): r_1^e is r_0^e, bit for bit.
            let f1 = if self.isotropic_bending { f0 } else { AnalyticalLinearDamper::rotational_factor(r[1], ln_r[1], e) };
            let f = [f0, f1, AnalyticalLinearDamper::rotational_factor(r[2], ln_r[2], e)];
            for i in 0..3 {
                let torque = self.internal[i].at::<L>(k) + self.external[i].at::<L>(k);
                let alpha = self.inv_inertia[i].at::<L>(k) * torque * e;
                if FULL {
                    self.alpha[i].set(k, alpha);
                }
                let w = dt.mul_add(alpha, self.omega[i].at::<L>(k)) * f[i];
                self.omega[i].set(k, w);
                out[i] = w;
            }
        }
        out
    }
}

#[cfg(test)]
mod tests {
    /// The fused kick equals the three separate steps bit for bit, with damping strong enough
    /// to take the damper's exp branch on some elements.
    #[test]
    fn fused_kick_equals_accelerations_then_kick_then_damping() {
        use crate::damping::AnalyticalLinearDamper;
        for c in [0.1, 1000.0] {
            let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
            for j in 0..rod.n_nodes() {
                let s = j as f64;
                rod.position.x[j] += 2e-3 * (0.7 * s).sin();
                rod.position.z[j] *= 1.0 + 5e-3 * (0.3 * s).cos();
                rod.velocity.set(j, [0.01 * s, -0.02, 0.003 * s * s]);
            }
            for k in 0..rod.n {
                rod.omega.set(k, [3.0 * (k as f64).cos(), -1.0, 0.5]);
            }
            rod.compute_internal_loads();
            rod.external_forces.z[rod.n] = 0.02;
            rod.external_torques.x[rod.n - 1] = 1e-4;
            let dt = 1.6e-4;
            let damper = AnalyticalLinearDamper::new(&rod, c, dt);
            let mut separate = rod.clone();
            super::kick_and_damp(&mut rod, dt, &damper);
            separate.update_accelerations();
            super::dynamic_step(&mut separate, dt);
            damper.dampen_rates(&mut separate);
            assert_eq!(rod.velocity, separate.velocity, "c = {c}");
            assert_eq!(rod.omega, separate.omega, "c = {c}");
            assert_eq!(rod.acceleration, separate.acceleration);
            assert_eq!(rod.alpha, separate.alpha);
        }
    }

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
