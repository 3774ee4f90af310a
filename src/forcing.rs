//! External forcing: loads a [`crate::Simulation`] adds to the rod every step, at the half-step
//! state, before the actuation (PyElastica's `add_forcing_to(rod).using(...)`, in the order
//! they were added). A forcing adds to `rod.external_forces` (global, per node) and
//! `rod.external_torques` (local, per element); the simulation zeroes both after every step.
//!
//! ```
//! use softrod::{forcing::Gravity, Config, Simulation};
//! let mut cfg = Config::thesis();
//! cfg.rod.direction = [0.0, 0.0, -1.0]; // hanging from its base
//! let mut sim = Simulation::new(&cfg).unwrap();
//! sim.add_forcing(Gravity::new([0.0, 0.0, -9.81]).unwrap());
//! sim.run(1000).unwrap();
//! assert!(sim.tip()[2] < 0.0); // it hangs below its base
//! ```

use crate::error::ConfigError;
use crate::rod::Rod;
use crate::vec3::V3;

/// A load that acts on the rod every step. Implementations are stateless (`&self`): a load
/// that depends on time takes it from `time`, the simulated time at the half step.
///
/// Adding a new one (docs/extending.md): a struct, `apply` adding to the load arrays, and
/// `footprint` if it writes only the tip; then `sim.add_forcing(MyLoad { .. })`.
pub trait Forcing: Send + Sync + std::fmt::Debug {
    /// Adds this load to `rod.external_forces` and / or `rod.external_torques`.
    fn apply(&self, rod: &mut Rod, time: f64);

    /// What `apply` writes; the simulation zeroes exactly the union of its forcings' footprints
    /// (and the actuation's, the tip) after every step of `run`. Default: anywhere.
    fn footprint(&self) -> Footprint {
        Footprint::Anywhere
    }
}

/// The part of the rod a load writes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Footprint {
    /// The tip node's force and the last element's torque (the actuation, a tip force).
    Tip,
    /// Any node's force and any element's torque.
    Anywhere,
}

/// A constant force on the tip node (N, global), e.g. a cantilever's load or a weight hung on the tip.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TipForce {
    pub force: V3,
}

impl TipForce {
    /// Each component finite.
    pub fn new(force: V3) -> Result<Self, ConfigError> {
        if !force.iter().all(|c| c.is_finite()) {
            return Err(ConfigError::new("tip force", format!("{force:?}"), "three finite numbers (N)"));
        }
        Ok(Self { force })
    }
}

impl Forcing for TipForce {
    fn apply(&self, rod: &mut Rod, _time: f64) {
        let tip = rod.n;
        rod.external_forces.x[tip] += self.force[0];
        rod.external_forces.y[tip] += self.force[1];
        rod.external_forces.z[tip] += self.force[2];
    }

    fn footprint(&self) -> Footprint {
        Footprint::Tip
    }
}

/// Largest gravitational acceleration accepted, m/s^2 (100 g: beyond it a rod of this
/// family is not a soft robot on a planet; the bound only catches unit mistakes).
pub const MAX_GRAVITY: f64 = 1000.0;

/// Uniform gravity, PyElastica's `GravityForces`: f_j += m_j g on every node j (the end nodes
/// carry half an element's mass, so the load is the lumped form of rho A g per length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gravity {
    g: V3,
}

impl Gravity {
    /// Gravity `g` (m/s^2, global). Each component finite and |g| <= [`MAX_GRAVITY`].
    pub fn new(g: V3) -> Result<Self, ConfigError> {
        let norm = (g[0] * g[0] + g[1] * g[1] + g[2] * g[2]).sqrt();
        if !(g.iter().all(|c| c.is_finite()) && norm <= MAX_GRAVITY) {
            return Err(ConfigError::new("forcing.gravity", format!("{g:?}"), format!("three finite numbers with |g| <= {MAX_GRAVITY} m/s^2")));
        }
        Ok(Self { g })
    }

    /// Standard gravity 9.80665 m/s^2 along -z.
    pub fn earth_down() -> Self {
        Self { g: [0.0, 0.0, -9.80665] }
    }

    /// The acceleration (m/s^2, global).
    pub fn acceleration(&self) -> V3 {
        self.g
    }
}

impl Forcing for Gravity {
    fn apply(&self, rod: &mut Rod, _time: f64) {
        let f = &mut rod.external_forces;
        for (j, &m) in rod.mass.iter().enumerate() {
            // g_i m_j, as PyElastica's _batch_product_i_k_to_ik (same product, same bits).
            f.x[j] += self.g[0] * m;
            f.y[j] += self.g[1] * m;
            f.z[j] += self.g[2] * m;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rod::RodParams;

    #[test]
    fn gravity_adds_the_weight_of_every_node() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        let g = Gravity::new([0.5, 0.0, -9.81]).unwrap();
        g.apply(&mut rod, 0.0);
        let total: f64 = rod.external_forces.z.iter().sum();
        let mass: f64 = rod.mass.iter().sum();
        // The total weight is M g (to round-off in the sum of 31 terms).
        assert!((total - (-9.81 * mass)).abs() <= 1e-15 * 9.81 * mass * 31.0, "{total} vs {}", -9.81 * mass);
        assert_eq!(rod.external_forces.x[0], 0.5 * rod.mass[0]);
        assert_eq!(rod.external_forces.y, vec![0.0; rod.n + 1]);
    }

    #[test]
    fn bad_gravity_names_the_field_and_the_range() {
        for g in [[f64::NAN, 0.0, 0.0], [0.0, 0.0, -2000.0], [f64::INFINITY, 0.0, 0.0]] {
            let e = Gravity::new(g).unwrap_err().to_string();
            assert!(e.contains("forcing.gravity") && e.contains("1000"), "{e}");
        }
    }
}
