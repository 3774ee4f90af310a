//! The discrete Cosserat rod (PyElastica's model): state, material properties, and the kernels
//! that turn a state into internal loads.
//!
//! Grids: `n` elements, `n + 1` nodes, `n - 1` Voronoi points (interior nodes).
//! Vectors attached to elements and Voronoi points (`omega`, `sigma`, `kappa`, stresses,
//! couples, torques) are in the LOCAL (material) frame; node vectors are global.
//!
//! Files: [`construction`] (straight rod), [`geometry`] (lengths, tangents, dilatations),
//! [`strains`] (sigma, kappa), [`internal_loads`] (stresses, forces, torques), [`energy`].

pub mod construction;
pub mod energy;
pub mod geometry;
pub mod internal_loads;
pub mod strains;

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
    pub position: Vec<V3>,
    /// Node velocities v_j (global), n + 1.
    pub velocity: Vec<V3>,
    /// Element director matrices Q_k, rows d1, d2, d3 in global components, n.
    pub director: Vec<M3>,
    /// Element angular velocities omega_k (local), n.
    pub omega: Vec<V3>,

    // --- rest configuration and material ---
    /// Rest element lengths l0_k, n.
    pub rest_lengths: Vec<f64>,
    /// Rest Voronoi lengths D0_k = (l0_k + l0_(k+1)) / 2, n - 1.
    pub rest_voronoi_lengths: Vec<f64>,
    /// Element volumes V_k = pi r0^2 l0_k (constant: the radius follows the length).
    pub volume: Vec<f64>,
    /// V_k / pi, so that r_k = sqrt(V_k / pi / l_k) costs one division.
    pub(crate) volume_over_pi: Vec<f64>,
    /// 1 / l0_k.
    pub(crate) inv_rest_lengths: Vec<f64>,
    /// 1 / D0_k.
    pub(crate) inv_rest_voronoi_lengths: Vec<f64>,
    /// 1 / m_j.
    pub(crate) inv_mass: Vec<f64>,
    /// Node masses m_j, n + 1.
    pub mass: Vec<f64>,
    /// Diagonal of the mass second moment of inertia J_k = rho l0 diag(I1, I2, I3), n.
    pub inertia: Vec<V3>,
    /// Diagonal of J_k^-1, n.
    pub inv_inertia: Vec<V3>,
    /// Diagonal of the shear/stretch matrix S_k = diag(ac G A0, ac G A0, E A0), n.
    pub shear_matrix: Vec<V3>,
    /// Diagonal of the bend/twist matrix B_k on Voronoi points, n - 1.
    pub bend_matrix: Vec<V3>,
    /// Rest shear strain sigma0, n.
    pub rest_sigma: Vec<V3>,
    /// Rest curvature kappa0, n - 1.
    pub rest_kappa: Vec<V3>,

    // --- computed from the state every step ---
    /// Element lengths l_k = |x_(k+1) - x_k| + 1e-14.
    pub lengths: Vec<f64>,
    /// Unit tangents t_k (global).
    pub tangents: Vec<V3>,
    /// Current radius r_k = sqrt(V_k / (pi l_k)).
    pub radius: Vec<f64>,
    /// Dilatation e_k = l_k / l0_k.
    pub dilatation: Vec<f64>,
    /// Voronoi dilatation eps_k = ((l_k + l_(k+1)) / 2) / D0_k.
    pub voronoi_dilatation: Vec<f64>,
    /// de_k/dt.
    pub dilatation_rate: Vec<f64>,
    /// Shear/stretch strain sigma_k = e_k Q_k t_k - (0, 0, 1) (local).
    pub sigma: Vec<V3>,
    /// Curvature kappa_k (local, Voronoi).
    pub kappa: Vec<V3>,
    /// Internal stress n_k = S_k (sigma_k - sigma0_k) (local).
    pub internal_stress: Vec<V3>,
    /// Internal couple tau_k = B_k (kappa_k - kappa0_k) (local, Voronoi).
    pub internal_couple: Vec<V3>,
    /// Internal node forces (global).
    pub internal_forces: Vec<V3>,
    /// Internal element torques (local).
    pub internal_torques: Vec<V3>,
    /// External node forces (global), zeroed after every step.
    pub external_forces: Vec<V3>,
    /// External element torques (LOCAL frame), zeroed after every step.
    pub external_torques: Vec<V3>,
    /// Node accelerations (global).
    pub acceleration: Vec<V3>,
    /// Element angular accelerations (local).
    pub alpha: Vec<V3>,

    // --- scratch of the load kernels (kept to avoid allocation) ---
    /// Q_k t_k, the tangent in local components (elements).
    pub(crate) local_tangent: Vec<V3>,
    /// Q^T n / e (elements), differenced into the node forces.
    pub(crate) global_stress: Vec<V3>,
    /// tau / eps^3 (Voronoi), differenced into the torques.
    pub(crate) couple_over_eps3: Vec<V3>,
    /// (kappa x tau) D0 / eps^3 (Voronoi), averaged onto the elements.
    pub(crate) transport_couple: Vec<V3>,
    /// Trapezoid of `transport_couple` (elements).
    pub(crate) transport_on_elements: Vec<V3>,
}

impl Rod {
    /// Number of nodes, n + 1.
    pub fn n_nodes(&self) -> usize {
        self.n + 1
    }

    /// The last node's position.
    pub fn tip(&self) -> V3 {
        self.position[self.n]
    }

    /// Total mass.
    pub fn total_mass(&self) -> f64 {
        self.mass.iter().sum()
    }

    /// Sets the external loads to zero (PyElastica does this after every step).
    pub fn zero_external_loads(&mut self) {
        for f in &mut self.external_forces {
            *f = [0.0; 3];
        }
        for t in &mut self.external_torques {
            *t = [0.0; 3];
        }
    }

    /// Everything the kernels need from the state: geometry, strains, internal forces and torques.
    pub fn compute_internal_loads(&mut self) {
        internal_loads::compute_internal_forces(self);
        internal_loads::compute_internal_torques(self);
    }

    /// a_j = (F_int + F_ext)_j / m_j ; alpha_k = J^-1 (tau_int + tau_ext)_k e_k.
    pub fn update_accelerations(&mut self) {
        let nn = self.n + 1;
        let (fi, fe, im) = (&self.internal_forces[..nn], &self.external_forces[..nn], &self.inv_mass[..nn]);
        for (j, a) in self.acceleration[..nn].iter_mut().enumerate() {
            let (fi, fe, im) = (fi[j], fe[j], im[j]);
            *a = [(fi[0] + fe[0]) * im, (fi[1] + fe[1]) * im, (fi[2] + fe[2]) * im];
        }
        let n = self.n;
        let (ti, te) = (&self.internal_torques[..n], &self.external_torques[..n]);
        let (ij, e) = (&self.inv_inertia[..n], &self.dilatation[..n]);
        for (k, al) in self.alpha[..n].iter_mut().enumerate() {
            let (ti, te, ij, e) = (ti[k], te[k], ij[k], e[k]);
            *al = [ij[0] * (ti[0] + te[0]) * e, ij[1] * (ti[1] + te[1]) * e, ij[2] * (ti[2] + te[2]) * e];
        }
    }
}
