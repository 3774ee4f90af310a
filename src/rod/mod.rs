//! The discrete Cosserat rod (PyElastica's model): state, material properties, and the kernels
//! that turn a state into internal loads.
//!
//! Grids: `n` elements, `n + 1` nodes, `n - 1` Voronoi points (interior nodes).
//! Vectors attached to elements and Voronoi points (`omega`, `sigma`, `kappa`, stresses,
//! couples, torques) are in the LOCAL (material) frame; node vectors are global.
//! Storage is structure-of-arrays ([`Vectors`], [`Frames`]) so the element loops vectorise.
//!
//! Files: [`construction`] (straight rod), [`geometry`] (lengths, tangents, dilatations),
//! [`strains`] (sigma, kappa), [`internal_loads`] (stresses, forces, torques), [`energy`].
#![warn(missing_docs)]

pub mod construction;
pub mod energy;
pub mod geometry;
pub mod internal_loads;
pub mod strains;

use crate::soa::{AlignedVec, Frames, Vectors};
use crate::vec3::{M3, V3};

pub use construction::RodParams;

/// A discrete Cosserat rod: state, rest configuration, material matrices and the per-step
/// quantities the kernels compute (kept here so a step allocates nothing).
#[derive(Clone, Debug)]
pub struct Rod {
    /// Number of elements.
    pub n: usize,

    // --- state ---
    /// Node positions x_j (global), n + 1.
    pub position: Vectors,
    /// Node velocities v_j (global), n + 1.
    pub velocity: Vectors,
    /// Element director matrices Q_k, rows d1, d2, d3 in global components, n.
    pub director: Frames,
    /// Element angular velocities omega_k (local), n.
    pub omega: Vectors,

    // --- rest configuration and material ---
    /// Rest element lengths l0_k, n.
    pub rest_lengths: AlignedVec,
    /// Rest Voronoi lengths D0_k = (l0_k + l0_(k+1)) / 2, n - 1.
    pub rest_voronoi_lengths: AlignedVec,
    /// Element volumes V_k = pi r0^2 l0_k (constant: the radius follows the length).
    pub volume: AlignedVec,
    /// Node masses m_j, n + 1.
    pub mass: AlignedVec,
    /// Diagonal of the mass second moment of inertia J_k = rho l0 diag(I1, I2, I3), n.
    pub inertia: Vectors,
    /// Diagonal of J_k^-1, n.
    pub inv_inertia: Vectors,
    /// Diagonal of the shear/stretch matrix S_k = diag(ac G A0, ac G A0, E A0), n.
    pub shear_matrix: Vectors,
    /// Diagonal of the bend/twist matrix B_k on Voronoi points, n - 1.
    pub bend_matrix: Vectors,
    /// Rest shear strain sigma0, n.
    pub rest_sigma: Vectors,
    /// Rest curvature kappa0, n - 1.
    pub rest_kappa: Vectors,
    /// V_k / pi, so that r_k = sqrt(V_k / pi / l_k) costs no division.
    pub(crate) volume_over_pi: AlignedVec,
    /// 1 / l0_k.
    pub(crate) inv_rest_lengths: AlignedVec,
    /// 1 / D0_k.
    pub(crate) inv_rest_voronoi_lengths: AlignedVec,
    /// 1 / m_j.
    pub(crate) inv_mass: AlignedVec,

    // --- computed from the state every step ---
    /// Element lengths l_k = |x_(k+1) - x_k| + 1e-14.
    pub lengths: AlignedVec,
    /// Unit tangents t_k (global).
    pub tangents: Vectors,
    /// Dilatation e_k = l_k / l0_k.
    pub dilatation: AlignedVec,
    /// Voronoi dilatation eps_k = ((l_k + l_(k+1)) / 2) / D0_k.
    pub voronoi_dilatation: AlignedVec,
    /// de_k/dt.
    pub dilatation_rate: AlignedVec,
    /// Shear/stretch strain sigma_k = e_k Q_k t_k - (0, 0, 1) (local).
    pub sigma: Vectors,
    /// Curvature kappa_k (local, Voronoi).
    pub kappa: Vectors,
    /// Internal stress n_k = S_k (sigma_k - sigma0_k) (local).
    pub internal_stress: Vectors,
    /// Internal couple tau_k = B_k (kappa_k - kappa0_k) (local, Voronoi).
    pub internal_couple: Vectors,
    /// Internal node forces (global).
    pub internal_forces: Vectors,
    /// Internal element torques (local).
    pub internal_torques: Vectors,
    /// External node forces (global), zeroed after every step.
    pub external_forces: Vectors,
    /// External element torques (LOCAL frame), zeroed after every step.
    pub external_torques: Vectors,
    /// Node accelerations (global).
    pub acceleration: Vectors,
    /// Element angular accelerations (local).
    pub alpha: Vectors,

    // --- scratch of the kernels (kept to avoid allocation) ---
    /// 1 / e_k, from the force pass, reused by the torque pass.
    pub(crate) inv_dilatation: AlignedVec,
    /// Q_k t_k, the tangent in local components (elements).
    pub(crate) local_tangent: Vectors,
    /// Q^T n / e with a zero at both ends (n + 2), differenced into the node forces.
    pub(crate) global_stress_padded: Vectors,
    /// tau / eps^3 with a zero at both ends (n + 1), differenced into the torques.
    pub(crate) couple_padded: Vectors,
    /// (kappa x tau) D0 / eps^3 with a zero at both ends (n + 1), averaged onto the elements.
    pub(crate) transport_padded: Vectors,
}

impl Rod {
    /// Number of nodes, n + 1.
    pub fn n_nodes(&self) -> usize {
        self.n + 1
    }

    /// The last node's position.
    pub fn tip(&self) -> V3 {
        self.position.get(self.n)
    }

    /// The last node's velocity.
    pub fn tip_velocity(&self) -> V3 {
        self.velocity.get(self.n)
    }

    /// Director matrix of element k.
    pub fn director_of(&self, k: usize) -> M3 {
        self.director.get(k)
    }

    /// Total mass.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Current radius of element k, r_k = sqrt(V_k / (pi l_k)) (the volume is conserved), from
    /// the lengths of the last load computation. Computed where it is needed (the actuation's
    /// lever arm at the last element) instead of for every element every step.
    #[inline]
    pub fn radius(&self, k: usize) -> f64 {
        (self.volume_over_pi[k] * (1.0 / self.lengths[k])).sqrt()
    }

    /// A hash (64-bit FNV-1a) of every bit of the state: positions, velocities, angular
    /// velocities and directors. Two runs with equal fingerprints have the same state bit for
    /// bit; an optimisation of the step must leave it unchanged.
    pub fn fingerprint(&self) -> u64 {
        let mut h = 0xcbf2_9ce4_8422_2325u64;
        let mut eat = |xs: &[f64]| {
            for x in xs {
                for b in x.to_bits().to_le_bytes() {
                    h ^= b as u64;
                    h = h.wrapping_mul(0x100_0000_01b3);
                }
            }
        };
        for v in [&self.position, &self.velocity, &self.omega] {
            for c in v.parts() {
                eat(c);
            }
        }
        for m in &self.director.m {
            eat(m);
        }
        h
    }

    /// Sets the external loads to zero (PyElastica does this after every step).
    pub fn zero_external_loads(&mut self) {
        self.external_forces.fill([0.0; 3]);
        self.external_torques.fill([0.0; 3]);
    }

    /// Everything the kernels need from the state: geometry, strains, internal forces and torques.
    pub fn compute_internal_loads(&mut self) {
        self.compute_internal_loads_lanes::<f64, true>();
    }

    /// [`Self::compute_internal_loads`] on lanes of `W`; `FULL` false leaves the diagnostics
    /// (sigma, kappa, tau, the Voronoi dilatation) as they were.
    #[inline(always)]
    pub(crate) fn compute_internal_loads_lanes<W: crate::lanes::Lane, const FULL: bool>(&mut self) {
        internal_loads::compute_internal_forces_lanes::<W, FULL>(self);
        internal_loads::compute_internal_torques_lanes::<W, FULL>(self);
    }

    /// a_j = (F_int + F_ext)_j / m_j ; alpha_k = J^-1 (tau_int + tau_ext)_k e_k.
    #[inline(always)]
    pub fn update_accelerations(&mut self) {
        let nn = self.n + 1;
        let im = &self.inv_mass[..nn];
        for c in 0..3 {
            let fi = &self.internal_forces.parts()[c][..nn];
            let fe = &self.external_forces.parts()[c][..nn];
            let a = &mut self.acceleration.parts_mut()[c][..nn];
            for j in 0..nn {
                a[j] = (fi[j] + fe[j]) * im[j];
            }
        }
        let n = self.n;
        let e = &self.dilatation[..n];
        for c in 0..3 {
            let ti = &self.internal_torques.parts()[c][..n];
            let te = &self.external_torques.parts()[c][..n];
            let ij = &self.inv_inertia.parts()[c][..n];
            let al = &mut self.alpha.parts_mut()[c][..n];
            for k in 0..n {
                al[k] = ij[k] * (ti[k] + te[k]) * e[k];
            }
        }
    }
}
