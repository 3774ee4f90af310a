//! The `obstacles:` list of the YAML config: PyElastica's constructor arguments, one obstacle
//! a line.
//!
//! ```yaml
//! obstacles:
//!   - {kind: cylinder, start: [0.03, -0.04, 0.0], direction: [0, 1, 0], length: 0.08, radius: 0.005, k: 1.0e3, nu: 0.1}
//!   - {kind: sphere, center: [0.0, 0.03, 0.09], radius: 0.008, k: 1.0e3, nu: 0.1}
//!   - {kind: plane, origin: [0.02, 0, 0], normal: [-1, 0, 0], k: 1.0e3, nu: 0.1}
//! ```
//! `velocity_damping_coefficient` and `friction_coefficient` are optional (default 0), and so is
//! `velocity` (m/s: the obstacle then moves at that constant velocity from its place at t = 0).

use super::{ContactLaw, Obstacle};
use crate::error::ConfigError;
use crate::vec3::V3;
use serde::{Deserialize, Serialize};

/// One obstacle of the config.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "snake_case", deny_unknown_fields)]
pub enum ObstacleConfig {
    /// A rigid cylinder (`RodCylinderContact`).
    Cylinder {
        /// One end of the axis (m).
        start: V3,
        /// The axis direction (made unit).
        direction: V3,
        /// Axis length (m).
        length: f64,
        /// Radius (m).
        radius: f64,
        /// Penalty stiffness (N/m).
        k: f64,
        /// Normal damping (N s/m).
        nu: f64,
        #[serde(default, skip_serializing_if = "is_zero")]
        /// Viscous tangential (stiction) coefficient (N s/m).
        velocity_damping_coefficient: f64,
        #[serde(default, skip_serializing_if = "is_zero")]
        /// Coulomb friction coefficient.
        friction_coefficient: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        /// Constant velocity of a moving obstacle (m/s).
        velocity: Option<V3>,
        #[serde(default, skip_serializing_if = "is_false")]
        /// Touching it is the failure an obstacle task punishes hardest.
        vulnerable: bool,
    },
    /// A rigid sphere (`RodSphereContact`).
    Sphere {
        /// Centre (m).
        center: V3,
        /// Radius (m).
        radius: f64,
        /// Penalty stiffness (N/m).
        k: f64,
        /// Normal damping (N s/m).
        nu: f64,
        #[serde(default, skip_serializing_if = "is_zero")]
        /// Viscous tangential (stiction) coefficient (N s/m).
        velocity_damping_coefficient: f64,
        #[serde(default, skip_serializing_if = "is_zero")]
        /// Coulomb friction coefficient.
        friction_coefficient: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        /// Constant velocity of a moving obstacle (m/s).
        velocity: Option<V3>,
        #[serde(default, skip_serializing_if = "is_false")]
        /// Touching it is the failure an obstacle task punishes hardest.
        vulnerable: bool,
    },
    /// A wall (`InteractionPlane`): no friction in PyElastica's model.
    Plane {
        /// A point of the wall (m).
        origin: V3,
        /// The normal, pointing toward the rod's side (made unit).
        normal: V3,
        /// Penalty stiffness (N/m).
        k: f64,
        /// Normal damping (N s/m).
        nu: f64,
        #[serde(default, skip_serializing_if = "Option::is_none")]
        /// Constant velocity of a moving wall (m/s).
        velocity: Option<V3>,
        #[serde(default, skip_serializing_if = "is_false")]
        /// Touching it is the failure an obstacle task punishes hardest.
        vulnerable: bool,
    },
}

fn is_zero(x: &f64) -> bool {
    *x == 0.0
}

fn is_false(x: &bool) -> bool {
    !*x
}

impl ObstacleConfig {
    /// The obstacle this entry describes; errors name `obstacles[index].field`.
    pub fn build(&self, index: usize) -> Result<Obstacle, ConfigError> {
        let at = format!("obstacles[{index}]");
        let rename = |e: ConfigError| ConfigError { field: e.field.replacen("obstacle", &at, 1), ..e };
        let (obstacle, velocity, vulnerable) = match *self {
            Self::Cylinder { start, direction, length, radius, k, nu, velocity_damping_coefficient, friction_coefficient, velocity, vulnerable } => {
                let law = ContactLaw::checked(&at, k, nu, velocity_damping_coefficient, friction_coefficient)?;
                (Obstacle::cylinder(start, direction, length, radius, law).map_err(rename)?, velocity, vulnerable)
            }
            Self::Sphere { center, radius, k, nu, velocity_damping_coefficient, friction_coefficient, velocity, vulnerable } => {
                let law = ContactLaw::checked(&at, k, nu, velocity_damping_coefficient, friction_coefficient)?;
                (Obstacle::sphere(center, radius, law).map_err(rename)?, velocity, vulnerable)
            }
            Self::Plane { origin, normal, k, nu, velocity, vulnerable } => {
                let law = ContactLaw::checked(&at, k, nu, 0.0, 0.0)?;
                (Obstacle::plane(origin, normal, law).map_err(rename)?, velocity, vulnerable)
            }
        };
        let obstacle = obstacle.with_vulnerable(vulnerable);
        match velocity {
            Some(v) => obstacle.with_velocity(v).map_err(rename),
            None => Ok(obstacle),
        }
    }
}

/// Builds every obstacle of the list and refuses one that overlaps the straight rod at rest
/// (the penalty spring would fire the rod off at the first step).
pub(crate) fn build_all(list: &[ObstacleConfig], rod: &crate::rod::Rod) -> Result<Vec<Obstacle>, ConfigError> {
    let mut out = Vec::with_capacity(list.len());
    for (i, entry) in list.iter().enumerate() {
        let o = entry.build(i)?;
        let gap = o.clearance(rod);
        if gap < 0.0 {
            return Err(ConfigError::new(
                format!("obstacles[{i}]"),
                format!("{entry:?}"),
                format!(
                    "an obstacle clear of the rod at rest: this one overlaps it by {:.3} mm (the penalty spring would throw the rod at the first step)",
                    -gap * 1e3
                ),
            ));
        }
        out.push(o);
    }
    Ok(out)
}

/// The explicit stability bound of the stiffest obstacle's penalty spring and dashpot on the
/// lightest node: a node in contact feels up to (4/3) k (PyElastica's end-element weight; the
/// interior chain's stiffness matrix has largest eigenvalue k), so position Verlet needs
/// dt < 2 sqrt(m_min / (4/3 k)), and the dashpot (or the stiction term c_v, the larger) dt < 2 m_min / (4/3 nu).
/// Returns a warning when dt exceeds either.
pub(crate) fn stiffness_warning(list: &[ObstacleConfig], min_node_mass: f64, dt: f64) -> Option<String> {
    let mut worst: Option<(usize, f64, f64, f64)> = None;
    for (i, o) in list.iter().enumerate() {
        // The normal dashpot and the tangential stiction term are both viscous: the larger counts.
        let (k, nu) = match *o {
            ObstacleConfig::Cylinder { k, nu, velocity_damping_coefficient: cv, .. }
            | ObstacleConfig::Sphere { k, nu, velocity_damping_coefficient: cv, .. } => (k, nu.max(cv)),
            ObstacleConfig::Plane { k, nu, .. } => (k, nu),
        };
        let spring = 2.0 * (min_node_mass / (4.0 / 3.0 * k)).sqrt();
        let dashpot = 2.0 * min_node_mass / (4.0 / 3.0 * nu);
        let limit = spring.min(dashpot);
        if dt > limit && worst.is_none_or(|w| limit < w.1) {
            worst = Some((i, limit, k, nu));
        }
    }
    worst.map(|(i, limit, k, nu)| {
        format!(
            "warning: obstacles[{i}] (k = {k:e} N/m, max(nu, c_v) = {nu:e} N s/m) is too stiff for dt = {dt:.4e} s: the contact's explicit \
             stability limit is dt < min(2 sqrt(m / (4/3 k)), 2 m / (4/3 nu)) = {limit:.4e} s on the lightest node (m = {min_node_mass:.4e} kg); \
             expect the contact to blow up, or lower k"
        )
    })
}
