//! Contact with rigid obstacles: cylinders, spheres and planes (walls), PyElastica 0.3.3's
//! penalty model (docs/contact.md).
//!
//! An [`Obstacle`] is a rigid shape, held in space or moved along a prescribed path
//! (kinematic: it pushes the rod and is never pushed back), with a [`ContactLaw`]: a penalty
//! spring k on the overlap, a dashpot nu on the normal relative velocity, and optionally
//! friction (a viscous stiction term and Coulomb's bound). A [`crate::Simulation`] applies its
//! obstacles every step at the half-step state, after the forcing and before the actuation, and
//! keeps what each did in its [`ContactReport`] (force and torque on the obstacle, deepest
//! overlap, elements touching).
//!
//! ```
//! use softrod::contact::{ContactLaw, Obstacle};
//! use softrod::{Config, Simulation};
//! let mut sim = Simulation::new(&Config::thesis()).unwrap();
//! // A wall 1 cm to the rod's +x side, which F3 bends the rod toward.
//! let law = ContactLaw::new(1.0e3, 0.1, 0.0, 0.0).unwrap();
//! sim.add_obstacle(Obstacle::plane([0.01, 0.0, 0.0], [-1.0, 0.0, 0.0], law).unwrap());
//! for _ in 0..60 { sim.control_step(&[0, 0, 1, 0]).unwrap(); }
//! assert!(sim.obstacles()[0].report().force[0] > 0.0); // the rod pushes the wall toward +x
//! ```
//!
//! Files: this one (obstacles, laws, reports, the scene's bounding box), `segment.rs` (closest
//! points), `capsule.rs` (cylinder and sphere), `plane.rs` (walls), `config.rs` (the YAML).

mod capsule;
pub(crate) mod config;
mod plane;
mod segment;
mod snapshot;

pub use config::ObstacleConfig;

pub use plane::SURFACE_TOLERANCE;
pub use snapshot::{ObstacleKind, ObstacleSample};

use crate::error::ConfigError;
use crate::rod::Rod;
use crate::vec3::{cross, norm, V3};

/// The contact constants of one obstacle (PyElastica's constructor arguments).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLaw {
    /// Penalty stiffness k (N/m): the normal force per metre of overlap.
    pub k: f64,
    /// Normal damping nu (N s/m), on the normal relative velocity.
    pub nu: f64,
    /// Viscous tangential coefficient c_v (N s/m): the stiction term c_v |slip| (0: none).
    pub velocity_damping_coefficient: f64,
    /// Coulomb friction coefficient mu: the tangential force is at most mu |normal force| (0: none).
    pub friction_coefficient: f64,
}

impl ContactLaw {
    /// k > 0 and finite; nu and the friction terms finite and >= 0 (nu = 0: no normal damping;
    /// the model still does not conserve energy, docs/contact.md).
    pub fn new(k: f64, nu: f64, velocity_damping_coefficient: f64, friction_coefficient: f64) -> Result<Self, ConfigError> {
        Self::checked("obstacle", k, nu, velocity_damping_coefficient, friction_coefficient)
    }

    pub(crate) fn checked(at: &str, k: f64, nu: f64, cv: f64, mu: f64) -> Result<Self, ConfigError> {
        positive(&format!("{at}.k"), k, "N/m")?;
        for (name, value) in [("nu", nu), ("velocity_damping_coefficient", cv), ("friction_coefficient", mu)] {
            if !(value.is_finite() && value >= 0.0) {
                return Err(ConfigError::new(format!("{at}.{name}"), value, "a finite number >= 0"));
            }
        }
        Ok(Self { k, nu, velocity_damping_coefficient: cv, friction_coefficient: mu })
    }
}

pub(crate) fn positive(field: &str, v: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, format!("a finite number > 0 ({unit})")))
    }
}

/// A unit vector along `v`, or an error naming `field` when v is not finite or has no direction.
pub(crate) fn unit(field: &str, v: V3) -> Result<V3, ConfigError> {
    let l = norm(v);
    if !(v.iter().all(|c| c.is_finite()) && l > 1e-12 && l.is_finite()) {
        return Err(ConfigError::new(field, format!("{v:?}"), "three finite numbers, not all zero (a direction)"));
    }
    Ok([v[0] / l, v[1] / l, v[2] / l])
}

/// The shape of an obstacle, in global coordinates at time 0.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Shape {
    /// A solid cylinder of radius `radius` whose axis runs from `start` along the unit
    /// `direction` for `length` (PyElastica's `Cylinder(start, direction, normal, length, radius)`).
    /// Its contact surface is the capsule around that axis segment (the flat ends are rounded).
    Cylinder { start: V3, direction: V3, length: f64, radius: f64 },
    /// A solid sphere (PyElastica's `Sphere(center, radius)`).
    Sphere { center: V3, radius: f64 },
    /// A half-space: the wall through `origin` with unit `normal` pointing out of it, toward
    /// the side the rod is on (PyElastica's `InteractionPlane(k, nu, plane_origin, plane_normal)`).
    Plane { origin: V3, normal: V3 },
}

impl Shape {
    /// A cylinder's midpoint, a sphere's centre, a plane's origin.
    pub fn center(&self) -> V3 {
        match *self {
            Shape::Cylinder { start, direction, length, .. } => {
                let h = 0.5 * length;
                [start[0] + h * direction[0], start[1] + h * direction[1], start[2] + h * direction[2]]
            }
            Shape::Sphere { center, .. } => center,
            Shape::Plane { origin, .. } => origin,
        }
    }
}

/// Element k's centre (x_k + x_(k+1)) / 2, where PyElastica's contact segment of the element starts.
#[inline(always)]
pub(crate) fn element_center(x: &crate::soa::Vectors, k: usize) -> V3 {
    [0.5 * (x.x[k + 1] + x.x[k]), 0.5 * (x.y[k + 1] + x.y[k]), 0.5 * (x.z[k + 1] + x.z[k])]
}

/// What an obstacle's contact did in the last step (all zero when it was not touched).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactReport {
    /// Total force the rod puts on the obstacle (N, global); the rod feels its opposite.
    pub force: V3,
    /// Torque of that force about the obstacle's centre (N m, global; zero for a plane).
    pub torque: V3,
    /// Deepest overlap of an element with the obstacle (m, 0 when none overlaps).
    pub penetration: f64,
    /// Elements overlapping the obstacle.
    pub elements_in_contact: usize,
}

impl ContactReport {
    /// Whether any element overlapped the obstacle.
    pub fn touching(&self) -> bool {
        self.elements_in_contact > 0
    }

    #[inline]
    pub(crate) fn add(&mut self, force: V3, torque: V3, overlap: f64, touching: bool) {
        for i in 0..3 {
            self.force[i] += force[i];
            self.torque[i] += torque[i];
        }
        if touching {
            self.penetration = self.penetration.max(overlap);
            self.elements_in_contact += 1;
        }
    }
}

/// How an obstacle moves: its displacement from its place at time 0, and its velocity, as
/// functions of the simulated time (kinematic: the rod never pushes it back).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Motion {
    /// Held in place.
    Held,
    /// A constant velocity (m/s): displacement v t.
    Linear {
        /// The velocity (m/s, global).
        velocity: V3,
    },
    /// An oscillation about the place at time 0: displacement a sin(omega t + phase) - a sin(phase)
    /// (so it starts in place), velocity a omega cos(omega t + phase).
    Oscillating {
        /// Amplitude vector (m, global).
        amplitude: V3,
        /// Angular frequency (rad/s).
        omega: f64,
        /// Phase (rad).
        phase: f64,
    },
    /// Set from outside with [`Obstacle::set_motion`] (displacement and velocity held until the next call).
    Driven {
        /// Displacement (m).
        offset: V3,
        /// Velocity (m/s).
        velocity: V3,
    },
}

impl Motion {
    /// (displacement, velocity) at time t.
    #[inline]
    pub fn at(&self, t: f64) -> (V3, V3) {
        match *self {
            Motion::Held => ([0.0; 3], [0.0; 3]),
            Motion::Linear { velocity: v } => ([v[0] * t, v[1] * t, v[2] * t], v),
            Motion::Oscillating { amplitude: a, omega, phase } => {
                let (s, c) = crate::math::sin_cos(omega * t + phase);
                let s0 = crate::math::sin(phase);
                ([a[0] * (s - s0), a[1] * (s - s0), a[2] * (s - s0)], [a[0] * omega * c, a[1] * omega * c, a[2] * omega * c])
            }
            Motion::Driven { offset, velocity } => (offset, velocity),
        }
    }
}

/// Contact statistics of an obstacle accumulated over the steps since the last
/// [`Obstacle::take_stats`] (an environment reads them once per control step).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactStats {
    /// Steps with an element overlapping the obstacle.
    pub steps_touching: u64,
    /// Largest |force on the obstacle| (N).
    pub peak_force: f64,
    /// Deepest overlap (m).
    pub peak_penetration: f64,
}

/// Which PyElastica contact kernel a cylinder uses.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub enum ContactKernel {
    /// PyElastica 0.3.3's `RodCylinderContact` (and 1.0's): the default ([`capsule`]).
    #[default]
    PyElastica03,
    /// PyElastica 0.1's `ExternalContact`, which the Elastica RL benchmark's original code ran
    /// (`capsule::apply_pyelastica01`): no friction (the law's friction terms are ignored), and
    /// its broad phase: the cylinder's box is |d1 r + d2 r + d3 L/2| per axis from its directors
    /// d1 = `normal`, d2 = d3 x d1, d3 its axis (0.1's `Cylinder(start, direction, normal, ...)`:
    /// a normal along the axis leaves d2 = 0 and a box without width, so contacts beside the
    /// axis are skipped unless the rod's box reaches the axis, as there).
    PyElastica01 {
        /// The normal the cylinder was built with.
        normal: V3,
    },
}

/// A rigid obstacle: its shape, its contact law, its motion and the report of the last step.
#[derive(Clone, Debug, PartialEq)]
pub struct Obstacle {
    shape: Shape,
    law: ContactLaw,
    kernel: ContactKernel,
    motion: Motion,
    /// The displacement and velocity in the last step.
    offset: V3,
    velocity: V3,
    /// A label for tasks: touching this obstacle is the failure (an artery near a surgical tool).
    vulnerable: bool,
    report: ContactReport,
    stats: ContactStats,
}

impl Obstacle {
    /// A cylinder held in space (checked: finite start, a direction, length and radius > 0).
    pub fn cylinder(start: V3, direction: V3, length: f64, radius: f64, law: ContactLaw) -> Result<Self, ConfigError> {
        if !start.iter().all(|c| c.is_finite()) {
            return Err(ConfigError::new("obstacle.start", format!("{start:?}"), "three finite numbers (m)"));
        }
        let direction = unit("obstacle.direction", direction)?;
        positive("obstacle.length", length, "m")?;
        positive("obstacle.radius", radius, "m")?;
        Ok(Self::held(Shape::Cylinder { start, direction, length, radius }, law))
    }

    /// A sphere held in space (checked: finite centre, radius > 0).
    pub fn sphere(center: V3, radius: f64, law: ContactLaw) -> Result<Self, ConfigError> {
        if !center.iter().all(|c| c.is_finite()) {
            return Err(ConfigError::new("obstacle.center", format!("{center:?}"), "three finite numbers (m)"));
        }
        positive("obstacle.radius", radius, "m")?;
        Ok(Self::held(Shape::Sphere { center, radius }, law))
    }

    /// A wall (checked: finite origin, a normal; the normal is made unit).
    pub fn plane(origin: V3, normal: V3, law: ContactLaw) -> Result<Self, ConfigError> {
        if !origin.iter().all(|c| c.is_finite()) {
            return Err(ConfigError::new("obstacle.origin", format!("{origin:?}"), "three finite numbers (m)"));
        }
        let normal = unit("obstacle.normal", normal)?;
        Ok(Self::held(Shape::Plane { origin, normal }, law))
    }

    fn held(shape: Shape, law: ContactLaw) -> Self {
        Self {
            shape,
            law,
            kernel: ContactKernel::PyElastica03,
            motion: Motion::Held,
            offset: [0.0; 3],
            velocity: [0.0; 3],
            vulnerable: false,
            report: ContactReport::default(),
            stats: ContactStats::default(),
        }
    }

    /// Moves the obstacle at a constant velocity (m/s, global) from its place at time 0.
    pub fn with_velocity(self, velocity: V3) -> Result<Self, ConfigError> {
        if !velocity.iter().all(|c| c.is_finite()) {
            return Err(ConfigError::new("obstacle.velocity", format!("{velocity:?}"), "three finite numbers (m/s)"));
        }
        self.with_motion(Motion::Linear { velocity })
    }

    /// Gives the obstacle a prescribed motion (checked: finite numbers).
    pub fn with_motion(mut self, motion: Motion) -> Result<Self, ConfigError> {
        let finite = match motion {
            Motion::Held => true,
            Motion::Linear { velocity } => velocity.iter().all(|c| c.is_finite()),
            Motion::Oscillating { amplitude, omega, phase } => amplitude.iter().all(|c| c.is_finite()) && omega.is_finite() && phase.is_finite(),
            Motion::Driven { offset, velocity } => offset.iter().chain(velocity.iter()).all(|c| c.is_finite()),
        };
        if !finite {
            return Err(ConfigError::new("obstacle motion", format!("{motion:?}"), "finite numbers"));
        }
        self.motion = motion;
        Ok(self)
    }

    /// Marks the obstacle vulnerable (or not): a label tasks read ([`crate::env`]).
    /// A cylinder with another PyElastica version's contact kernel ([`ContactKernel`]);
    /// spheres and walls have PyElastica 0.3.3's only (an error).
    pub fn with_kernel(mut self, kernel: ContactKernel) -> Result<Self, ConfigError> {
        if let ContactKernel::PyElastica01 { normal } = kernel {
            if !normal.iter().all(|c| c.is_finite()) {
                return Err(ConfigError::new("obstacle.kernel.normal", format!("{normal:?}"), "three finite numbers"));
            }
        }
        if kernel != ContactKernel::PyElastica03 && !matches!(self.shape, Shape::Cylinder { .. }) {
            return Err(ConfigError::new("obstacle.kernel", format!("{kernel:?}"), "PyElastica03 for spheres and walls (PyElastica 0.1's ExternalContact is a cylinder's)"));
        }
        self.kernel = kernel;
        Ok(self)
    }

    pub fn with_vulnerable(mut self, vulnerable: bool) -> Self {
        self.vulnerable = vulnerable;
        self
    }

    /// Whether the obstacle is marked vulnerable.
    pub fn vulnerable(&self) -> bool {
        self.vulnerable
    }

    /// The prescribed motion.
    pub fn motion(&self) -> &Motion {
        &self.motion
    }

    /// Drives the obstacle from outside: from the next step on it is displaced by `offset` (m)
    /// from its place at time 0 and moves at `velocity` (m/s), which the contact's dashpot and
    /// friction see. Non-finite values are refused.
    pub fn set_motion(&mut self, offset: V3, velocity: V3) -> Result<(), ConfigError> {
        if !(offset.iter().chain(velocity.iter()).all(|c| c.is_finite())) {
            return Err(ConfigError::new("obstacle motion", format!("{offset:?}, {velocity:?}"), "finite displacement and velocity"));
        }
        self.motion = Motion::Driven { offset, velocity };
        Ok(())
    }

    /// The contact statistics since the last call, and starts new ones.
    pub fn take_stats(&mut self) -> ContactStats {
        std::mem::take(&mut self.stats)
    }

    /// The shape at time 0.
    pub fn shape(&self) -> &Shape {
        &self.shape
    }

    /// The contact law.
    pub fn law(&self) -> &ContactLaw {
        &self.law
    }

    /// The obstacle's velocity in the last step (m/s, global).
    pub fn velocity(&self) -> V3 {
        self.velocity
    }

    /// The shape's displacement from its place at time 0 in the last step (m).
    pub fn offset(&self) -> V3 {
        self.offset
    }

    /// The shape where it was in the last step (moved by its displacement then).
    pub fn shape_now(&self) -> Shape {
        let o = self.offset;
        let mv = |p: V3| [p[0] + o[0], p[1] + o[1], p[2] + o[2]];
        match self.shape {
            Shape::Cylinder { start, direction, length, radius } => Shape::Cylinder { start: mv(start), direction, length, radius },
            Shape::Sphere { center, radius } => Shape::Sphere { center: mv(center), radius },
            Shape::Plane { origin, normal } => Shape::Plane { origin: mv(origin), normal },
        }
    }

    /// What the contact did in the last step.
    pub fn report(&self) -> &ContactReport {
        &self.report
    }

    /// The gap between the rod's surface and the obstacle's (m; negative when they overlap),
    /// the smallest over the elements, measured on the elements' contact capsules as the
    /// contact does (from the rod's last computed lengths and tangents).
    pub fn clearance(&self, rod: &Rod) -> f64 {
        let shape = self.shape_now();
        (0..rod.n).map(|k| element_gap(&shape, rod, k).gap).fold(f64::INFINITY, f64::min)
    }

    /// The elements overlapping the obstacle now, each with its closest points (for plots,
    /// the viewer and diagnostics; allocates).
    pub fn contact_points(&self, rod: &Rod) -> Vec<ContactPoint> {
        let shape = self.shape_now();
        (0..rod.n).map(|k| element_gap(&shape, rod, k)).filter(|p| p.gap < 0.0).collect()
    }

    /// Adds this obstacle's contact loads to the rod at simulated time `time`, inside the
    /// rod's bounding box `rod_box` (else nothing is computed), and records them. Returns
    /// whether it may have written the rod's external forces (it was not pruned).
    #[inline]
    pub(crate) fn apply(&mut self, rod: &mut Rod, time: f64, rod_box: &Aabb, box01: &mut Option<Aabb>) -> bool {
        (self.offset, self.velocity) = self.motion.at(time);
        self.report = ContactReport::default();
        let wrote = self.apply_shape(rod, rod_box, box01);
        if self.report.touching() {
            let s = &mut self.stats;
            s.steps_touching += 1;
            s.peak_force = s.peak_force.max(norm(self.report.force));
            s.peak_penetration = s.peak_penetration.max(self.report.penetration);
        }
        wrote
    }

    /// The shape's loads; false when pruned by the boxes (nothing written).
    #[inline]
    fn apply_shape(&mut self, rod: &mut Rod, rod_box: &Aabb, box01: &mut Option<Aabb>) -> bool {
        let shape = self.shape_now();
        match shape {
            Shape::Cylinder { start, direction, length, radius } => {
                let edge = [length * direction[0], length * direction[1], length * direction[2]];
                let center = shape.center();
                // The cylinder's exact box: per axis L/2 |d_i| + R sqrt(1 - d_i^2).
                let half = std::array::from_fn(|i| 0.5 * length * direction[i].abs() + radius * (1.0 - direction[i] * direction[i]).max(0.0).sqrt());
                if !rod_box.overlaps(center, half) {
                    return false;
                }
                match self.kernel {
                    ContactKernel::PyElastica03 => capsule::apply(rod, capsule::Axis::Segment { start, edge }, center, radius, self.velocity, &self.law, &mut self.report),
                    ContactKernel::PyElastica01 { normal } => {
                        // 0.1's boxes: the cylinder's from its directors, the rod's (one a step).
                        let d2 = cross(direction, normal);
                        let half: V3 = std::array::from_fn(|i| (normal[i] * radius + d2[i] * radius + direction[i] * (0.5 * length)).abs());
                        if !box01.get_or_insert_with(|| Aabb::pyelastica01(rod)).overlaps(center, half) {
                            return false;
                        }
                        capsule::apply_pyelastica01(rod, start, edge, length, center, radius, self.velocity, &self.law, &mut self.report)
                    }
                }
            }
            Shape::Sphere { center, radius } => {
                if !rod_box.overlaps(center, [radius; 3]) {
                    return false;
                }
                capsule::apply(rod, capsule::Axis::Point, center, radius, self.velocity, &self.law, &mut self.report);
            }
            Shape::Plane { origin, normal } => {
                if rod_box.above(origin, normal) {
                    return false;
                }
                plane::apply(rod, origin, normal, &self.law, &mut self.report);
            }
        }
        true
    }
}

/// Where an element meets an obstacle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactPoint {
    /// The element.
    pub element: usize,
    /// The closest point of the element's contact segment (on its axis; m, global).
    pub on_rod: V3,
    /// The closest point of the obstacle's axis (a cylinder's axis, a sphere's centre, the
    /// foot of the element centre on a plane; m, global).
    pub on_obstacle: V3,
    /// Surface gap (m): the axes' distance minus both radii (negative: overlap).
    pub gap: f64,
}

/// Element k's contact capsule against `shape`: its centre c_k along l_k t_k, radius r_k.
fn element_gap(shape: &Shape, rod: &Rod, k: usize) -> ContactPoint {
    let c = element_center(&rod.position, k);
    let l = rod.lengths[k];
    let edge = [l * rod.tangents.x[k], l * rod.tangents.y[k], l * rod.tangents.z[k]];
    let r = rod.radius(k);
    let (gap, on_rod, on_obstacle) = match *shape {
        Shape::Cylinder { start, direction, length, radius } => {
            let e = [length * direction[0], length * direction[1], length * direction[2]];
            let (d, p2) = segment::closest_segment_segment(c, edge, start, e);
            (norm(d) - r - radius, [p2[0] - d[0], p2[1] - d[1], p2[2] - d[2]], p2)
        }
        Shape::Sphere { center, radius } => {
            let d = segment::closest_segment_point(c, edge, center);
            (norm(d) - r - radius, [center[0] - d[0], center[1] - d[1], center[2] - d[2]], center)
        }
        Shape::Plane { origin, normal } => {
            let h = crate::vec3::dot(normal, [c[0] - origin[0], c[1] - origin[1], c[2] - origin[2]]);
            (h - r, c, [c[0] - h * normal[0], c[1] - h * normal[1], c[2] - h * normal[2]])
        }
    };
    ContactPoint { element: k, on_rod, on_obstacle, gap }
}

/// (min, max) of a non-empty slice, in four independent running extremes (a single chain of
/// dependent min/max operations costs its latency per element: the box is computed every step).
#[inline]
fn min_max(xs: &[f64]) -> (f64, f64) {
    let (mut lo, mut hi) = ([f64::INFINITY; 4], [f64::NEG_INFINITY; 4]);
    let mut chunks = xs.chunks_exact(4);
    for c in &mut chunks {
        for i in 0..4 {
            lo[i] = lo[i].min(c[i]);
            hi[i] = hi[i].max(c[i]);
        }
    }
    for &x in chunks.remainder() {
        lo[0] = lo[0].min(x);
        hi[0] = hi[0].max(x);
    }
    (lo[0].min(lo[1]).min(lo[2].min(lo[3])), hi[0].max(hi[1]).max(hi[2].max(hi[3])))
}

/// An axis-aligned box around the rod, grown by its largest radius plus its longest element
/// (PyElastica's rod box: any element's contact capsule lies inside).
#[derive(Clone, Copy, Debug)]
pub(crate) struct Aabb {
    lo: V3,
    hi: V3,
}

impl Aabb {
    /// The box of the rod's nodes grown by max r + max l, with max r bounded by
    /// sqrt(max (V_k / pi) / min l_k) >= max_k sqrt(V_k / (pi l_k)): one square root a step
    /// instead of one an element (the box only prunes; a larger one is still right).
    pub(crate) fn of_rod(rod: &Rod) -> Self {
        let (mut lo, mut hi) = ([0.0; 3], [0.0; 3]);
        for (c, xs) in rod.position.parts().iter().enumerate() {
            (lo[c], hi[c]) = min_max(&xs[..rod.n + 1]);
        }
        let (l_min, l_max) = min_max(&rod.lengths[..rod.n]);
        let (_, v_max) = min_max(&rod.volume_over_pi[..rod.n]);
        let grow = (v_max / l_min).sqrt() + l_max;
        Self { lo: std::array::from_fn(|c| lo[c] - grow), hi: std::array::from_fn(|c| hi[c] + grow) }
    }

    /// PyElastica 0.1's rod box: the nodes grown by max_k r_k + max_k l_k, each r_k =
    /// sqrt(V_k / (pi l_k)) (its `_prune_using_aabbs`).
    pub(crate) fn pyelastica01(rod: &Rod) -> Self {
        let n = rod.n;
        let r_max = (0..n).map(|k| (rod.volume_over_pi[k] * (1.0 / rod.lengths[k])).sqrt()).fold(f64::MIN, f64::max);
        let grow = r_max + rod.lengths[..n].iter().copied().fold(f64::MIN, f64::max);
        let mut b = Self { lo: [0.0; 3], hi: [0.0; 3] };
        for (c, xs) in rod.position.parts().iter().enumerate() {
            let (lo, hi) = min_max(&xs[..n + 1]);
            (b.lo[c], b.hi[c]) = (lo - grow, hi + grow);
        }
        b
    }

    /// Whether the box center +- half meets this one.
    fn overlaps(&self, center: V3, half: V3) -> bool {
        (0..3).all(|c| center[c] + half[c] >= self.lo[c] && center[c] - half[c] <= self.hi[c])
    }

    /// Whether the whole box lies more than the plane's tolerance on the normal's side.
    fn above(&self, origin: V3, normal: V3) -> bool {
        // The box corner nearest the wall: the smallest n . (x - o) over the corners.
        let mut d = 0.0;
        for c in 0..3 {
            let x = if normal[c] >= 0.0 { self.lo[c] } else { self.hi[c] };
            d += normal[c] * (x - origin[c]);
        }
        d > SURFACE_TOLERANCE
    }
}

/// What the interaction stage did in one step.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Applied {
    /// Some obstacle was not pruned, so it may have written the rod's external forces (they then
    /// need zeroing after the step; contact never writes torques).
    pub wrote: bool,
    /// Some obstacle was touched.
    pub touching: bool,
}

/// Applies every obstacle to the rod (the simulation's interaction stage).
#[inline]
pub(crate) fn apply_all(obstacles: &mut [Obstacle], rod: &mut Rod, time: f64) -> Applied {
    let mut done = Applied::default();
    if obstacles.is_empty() {
        return done;
    }
    let rod_box = Aabb::of_rod(rod);
    // PyElastica 0.1's exact rod box, made on the first obstacle that needs it (the contact moves
    // no node, so it holds for the whole stage).
    let mut box01 = None;
    for o in obstacles {
        done.wrote |= o.apply(rod, time, &rod_box, &mut box01);
        done.touching |= o.report.touching();
    }
    done
}

#[cfg(test)]
mod tests;
