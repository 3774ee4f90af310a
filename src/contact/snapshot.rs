//! An obstacle as a recording frame holds it: where it is, what touches it, the force on it
//! (`crate::recording`; also taken inside `Simulation::run` with the whole-rod samples).

use super::{Obstacle, Shape};
use crate::rod::Rod;
use crate::vec3::V3;
use serde::{Deserialize, Serialize};

/// A kind of obstacle, as recorded.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ObstacleKind {
    /// A cylinder (capsule contact).
    Cylinder,
    /// A sphere.
    Sphere,
    /// A wall.
    Plane,
}

/// One obstacle in a frame.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObstacleSample {
    /// Cylinder, sphere or plane.
    pub kind: ObstacleKind,
    /// A cylinder's midpoint, a sphere's centre, a plane's origin (m).
    pub center: V3,
    /// A cylinder's unit direction, a plane's unit normal, zeros for a sphere.
    pub axis: V3,
    /// A cylinder's length (m; 0 otherwise).
    pub length: f64,
    /// Radius (m; 0 for a plane).
    pub radius: f64,
    /// Force the rod puts on it in the last step (N, global).
    pub force: V3,
    /// Where it is touched: the mean of the touching elements' closest points on it (m), if any.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub contact: Option<V3>,
    /// An element overlapped it in the last step.
    pub touching: bool,
    /// Marked vulnerable.
    pub vulnerable: bool,
}

impl ObstacleSample {
    /// The sample of an obstacle where it is now, touched by `rod`.
    pub fn of(o: &Obstacle, rod: &Rod) -> Self {
        let shape = o.shape_now();
        let center = shape.center();
        let (kind, axis, length, radius) = match shape {
            Shape::Cylinder { direction, length, radius, .. } => (ObstacleKind::Cylinder, direction, length, radius),
            Shape::Sphere { radius, .. } => (ObstacleKind::Sphere, [0.0; 3], 0.0, radius),
            Shape::Plane { normal, .. } => (ObstacleKind::Plane, normal, 0.0, 0.0),
        };
        let r = o.report();
        let points = o.contact_points(rod);
        let contact = (!points.is_empty()).then(|| {
            let m = 1.0 / points.len() as f64;
            points.iter().fold([0.0; 3], |a, p| [a[0] + m * p.on_obstacle[0], a[1] + m * p.on_obstacle[1], a[2] + m * p.on_obstacle[2]])
        });
        Self { kind, center, axis, length, radius, force: r.force, contact, touching: r.touching(), vulnerable: o.vulnerable() }
    }
}

