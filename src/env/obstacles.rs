//! The obstacle task (`env.obstacles`, docs/contact.md): the thesis MDP with rigid obstacles,
//! the thesis' surgical outlook ("the robot could learn to avoid randomly moving obstacles").
//!
//! - Fixed obstacles come from the config's `obstacles:` list; `env.obstacles.count` more are
//!   drawn every reset (a stream of their own: the targets stay those of the same seed).
//! - A random obstacle sits on the straight way from the rest tip to the target, at a fraction
//!   U(0.35, 0.65) of it, its centre within 0.3 R of the line (a cylinder lies across the line in
//!   a random direction). It is redrawn (up to 32 times, else left out) unless the rest rod is
//!   2 mm clear of it and the target is r_rod + 3 mm clear of its surface, so the tip can sit on
//!   the target. Whether a way around it exists is not checked.
//! - A moving one oscillates about its place: amplitude U(amplitude) along a random direction,
//!   period U(period), random phase; it starts in place.
//! - Observed (`observe: m`): 12 values per obstacle, the first m of the list (zeros when
//!   fewer): kind (1 cylinder, 2 sphere, 3 wall), centre (3, m; a wall's origin), axis (3; a
//!   cylinder's direction, a wall's normal, zeros for a sphere), radius (m; 0 for a wall),
//!   velocity (3, m/s), vulnerable (0/1).
//! - Every control step the info reports the peak contact force and overlap, the steps in
//!   contact, which obstacles were touched and whether a vulnerable one was; the reward loses
//!   `contact_weight` x the peak force and `vulnerable_penalty` on a vulnerable touch.

use crate::config::env::{ObstacleTaskConfig, RandomKind};
use crate::contact::{ContactLaw, Motion, Obstacle, Shape};
use crate::rng::SplitMix64;
use crate::sim::Simulation;
use crate::vec3::{cross, dot, norm, sub, V3};

/// Values per observed obstacle.
pub const OBSTACLE_SLOT: usize = 12;

/// What the obstacles did during one control step.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct ContactInfo {
    /// Largest |contact force| on any obstacle over the control step (N).
    pub force: f64,
    /// Deepest overlap over the control step (m).
    pub penetration: f64,
    /// Simulation steps with some obstacle touched.
    pub steps: u64,
    /// Bit i: obstacle i was touched (the first 32).
    pub touched: u32,
    /// A vulnerable obstacle was touched.
    pub vulnerable: bool,
}

/// The contact summary of the steps since the last call (and starts a new one).
pub fn take_contact(sim: &mut Simulation) -> ContactInfo {
    let mut c = ContactInfo::default();
    c.steps = sim.take_contact_steps();
    for (i, o) in sim.obstacles_mut().iter_mut().enumerate() {
        let vulnerable = o.vulnerable();
        let s = o.take_stats();
        if s.steps_touching > 0 {
            if i < 32 {
                c.touched |= 1 << i;
            }
            c.vulnerable |= vulnerable;
        }
        c.force = c.force.max(s.peak_force);
        c.penetration = c.penetration.max(s.peak_penetration);
    }
    c
}

fn uniform(rng: &mut SplitMix64, r: [f64; 2]) -> f64 {
    r[0] + (r[1] - r[0]) * rng.next_f64()
}

/// A unit vector perpendicular to the unit `u`, at a random angle.
fn perpendicular(rng: &mut SplitMix64, u: V3) -> V3 {
    let helper = if u[0].abs() < 0.9 { [1.0, 0.0, 0.0] } else { [0.0, 1.0, 0.0] };
    let a = cross(u, helper);
    let a = [a[0] / norm(a), a[1] / norm(a), a[2] / norm(a)];
    let b = cross(u, a);
    let phi = std::f64::consts::TAU * rng.next_f64();
    let (s, c) = crate::math::sin_cos(phi);
    [c * a[0] + s * b[0], c * a[1] + s * b[1], c * a[2] + s * b[2]]
}

/// A random unit vector (uniform on the sphere).
fn direction(rng: &mut SplitMix64) -> V3 {
    let z = 2.0 * rng.next_f64() - 1.0;
    let phi = std::f64::consts::TAU * rng.next_f64();
    let r = (1.0 - z * z).max(0.0).sqrt();
    [r * crate::math::cos(phi), r * crate::math::sin(phi), z]
}

/// Draws this episode's random obstacles for the way from `tip` (the rest tip) to `target` and
/// adds them to `sim` (whose rod is at rest, its geometry computed).
pub fn draw(cfg: &ObstacleTaskConfig, rng: &mut SplitMix64, sim: &mut Simulation, target: V3) {
    if cfg.count[1] == 0 {
        return;
    }
    let count = cfg.count[0] + (rng.next_u64() % (cfg.count[1] - cfg.count[0] + 1) as u64) as usize;
    let tip = sim.tip();
    let way = sub(target, tip);
    let len = norm(way);
    if len < 1e-6 {
        return;
    }
    let u = [way[0] / len, way[1] / len, way[2] / len];
    let law = ContactLaw { k: cfg.k, nu: cfg.nu, velocity_damping_coefficient: cfg.velocity_damping_coefficient, friction_coefficient: cfg.friction_coefficient };
    let rod_radius = sim.rod.radius(sim.rod.n - 1);
    for _ in 0..count {
        for _attempt in 0..32 {
            let kind = cfg.kinds[(rng.next_u64() % cfg.kinds.len() as u64) as usize];
            let radius = uniform(rng, cfg.radius);
            let s = uniform(rng, [0.35, 0.65]);
            let side = perpendicular(rng, u);
            let off = 0.3 * radius * (2.0 * rng.next_f64() - 1.0);
            let c = [tip[0] + s * way[0] + off * side[0], tip[1] + s * way[1] + off * side[1], tip[2] + s * way[2] + off * side[2]];
            let o = match kind {
                RandomKind::Sphere => Obstacle::sphere(c, radius, law),
                RandomKind::Cylinder => {
                    let d = perpendicular(rng, u);
                    let h = 0.5 * cfg.cylinder_length;
                    Obstacle::cylinder([c[0] - h * d[0], c[1] - h * d[1], c[2] - h * d[2]], d, cfg.cylinder_length, radius, law)
                }
            };
            let Ok(mut o) = o else { continue };
            let moving = rng.next_f64() < cfg.moving_probability;
            let vulnerable = rng.next_f64() < cfg.vulnerable_probability;
            if moving {
                let a = uniform(rng, cfg.amplitude);
                let d = direction(rng);
                let period = uniform(rng, cfg.period);
                let phase = std::f64::consts::TAU * rng.next_f64();
                let motion = Motion::Oscillating { amplitude: [a * d[0], a * d[1], a * d[2]], omega: std::f64::consts::TAU / period, phase };
                o = o.with_motion(motion).expect("finite motion");
            }
            o = o.with_vulnerable(vulnerable);
            if o.clearance(&sim.rod) < 2e-3 || surface_distance(&o, target) < rod_radius + 3e-3 {
                continue;
            }
            sim.add_obstacle(o);
            break;
        }
    }
}

/// Distance from a point to an obstacle's surface at time 0 (negative inside).
pub fn surface_distance(o: &Obstacle, p: V3) -> f64 {
    match *o.shape() {
        Shape::Sphere { center, radius } => norm(sub(p, center)) - radius,
        Shape::Cylinder { start, direction, length, radius } => {
            let t = dot(sub(p, start), direction).clamp(0.0, length);
            norm(sub(p, [start[0] + t * direction[0], start[1] + t * direction[1], start[2] + t * direction[2]])) - radius
        }
        Shape::Plane { origin, normal } => dot(sub(p, origin), normal),
    }
}

/// Writes the first `slots` obstacles' encodings into `out` (12 values each, zeros past the
/// last obstacle).
pub fn observe(sim: &Simulation, slots: usize, out: &mut [f64]) {
    out[..slots * OBSTACLE_SLOT].fill(0.0);
    for (i, o) in sim.obstacles().iter().take(slots).enumerate() {
        let v = &mut out[i * OBSTACLE_SLOT..(i + 1) * OBSTACLE_SLOT];
        let shape = o.shape_now();
        let (kind, axis, radius) = match shape {
            Shape::Cylinder { direction, radius, .. } => (1.0, direction, radius),
            Shape::Sphere { radius, .. } => (2.0, [0.0; 3], radius),
            Shape::Plane { normal, .. } => (3.0, normal, 0.0),
        };
        let center = shape.center();
        let vel = o.velocity();
        v[0] = kind;
        v[1..4].copy_from_slice(&center);
        v[4..7].copy_from_slice(&axis);
        v[7] = radius;
        v[8..11].copy_from_slice(&vel);
        v[11] = if o.vulnerable() { 1.0 } else { 0.0 };
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::env::Env;

    fn task_config(extra: &[&str]) -> Config {
        let mut o: Vec<String> = vec![
            "env.obstacles.count=[2, 3]".into(),
            "env.obstacles.observe=4".into(),
            "env.obstacles.moving_probability=0.5".into(),
            "env.obstacles.vulnerable_probability=0.5".into(),
        ];
        o.extend(extra.iter().map(|s| s.to_string()));
        Config::from_yaml_with_overrides(&Config::thesis().to_yaml(), "test", &o).unwrap()
    }

    /// Does the segment a-b come within `r` of the obstacle's surface (at time 0)?
    fn blocks(o: &Obstacle, a: V3, b: V3, r: f64) -> bool {
        (0..=200).any(|i| {
            let t = i as f64 / 200.0;
            surface_distance(o, [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]), a[2] + t * (b[2] - a[2])]) < r
        })
    }

    /// Every drawn obstacle blocks the straight way (the rod's tube around it), clears the rest
    /// rod by 2 mm and the target by r + 3 mm; the same seed draws the same obstacles.
    #[test]
    fn random_obstacles_block_the_way_and_leave_the_target_free() {
        let cfg = task_config(&[]);
        let mut env = Env::new(&cfg).unwrap();
        let mut twin = env.clone();
        let mut drawn = 0;
        for seed in 0..20 {
            env.reset(Some(seed));
            twin.reset(Some(seed));
            let sim = env.simulation();
            assert_eq!(sim.obstacles(), twin.simulation().obstacles(), "seed {seed}: same draw");
            let (tip, target) = (sim.tip(), env.target());
            let r = sim.rod.radius(sim.rod.n - 1);
            for o in sim.obstacles() {
                assert!(blocks(o, tip, target, r), "seed {seed}: {o:?} does not block the way");
                assert!(o.clearance(&sim.rod) >= 2e-3, "seed {seed}: too close to the rest rod");
                assert!(surface_distance(o, target) >= r + 3e-3 - 1e-12, "seed {seed}: covers the target");
                drawn += 1;
            }
            assert!(sim.obstacles().len() <= 3);
        }
        assert!(drawn >= 30, "most draws succeed: {drawn} of 40-60");
        // The thesis' target stream is untouched by the obstacles.
        let mut plain = Env::new(&Config::thesis()).unwrap();
        assert_eq!(plain.reset(Some(3)).1.target, env.reset(Some(3)).1.target);
    }

    /// The observation holds each obstacle's 12 values, zeros in empty slots; the space bounds it.
    #[test]
    fn the_observation_encodes_the_obstacles() {
        let cfg = task_config(&["env.obstacles.count=[1, 1]", "env.obstacles.kinds=[sphere]"]);
        let mut env = Env::new(&cfg).unwrap();
        let (obs, _) = env.reset(Some(1));
        assert_eq!(obs.len(), 40 + 4 * OBSTACLE_SLOT);
        let o = &env.simulation().obstacles()[0];
        let Shape::Sphere { center, radius } = *o.shape() else { panic!("a sphere") };
        assert_eq!(obs[40], 2.0);
        assert_eq!(&obs[41..44], &center);
        assert_eq!(&obs[44..47], &[0.0; 3]);
        assert_eq!(obs[47], radius);
        assert_eq!(obs[51], if o.vulnerable() { 1.0 } else { 0.0 });
        assert!(obs[52..].iter().all(|&v| v == 0.0), "empty slots are zeros");
        assert!(env.observation_space().contains(&obs));
        for _ in 0..5 {
            let r = env.step(&[0, 0, 1, 0]).unwrap();
            assert!(env.observation_space().contains(&r.obs));
        }
    }

    /// A fixed vulnerable wall the tip is pushed into: the info reports it, the reward pays
    /// the penalties, and the episode ends when asked to.
    #[test]
    fn touching_a_vulnerable_wall_is_reported_and_punished() {
        let wall = "obstacles=[{kind: plane, origin: [0.02, 0, 0], normal: [-1, 0, 0], k: 1.0e3, nu: 0.1, vulnerable: true}]";
        let plain = Config::from_yaml_with_overrides(&Config::thesis().to_yaml(), "test", &[wall.to_string()]).unwrap();
        let punished = Config::from_yaml_with_overrides(
            &Config::thesis().to_yaml(),
            "test",
            &[wall.to_string(), "env.obstacles.contact_weight=10".into(), "env.obstacles.vulnerable_penalty=5".into(), "env.obstacles.terminate_on_vulnerable=true".into()],
        )
        .unwrap();
        let (mut a, mut b) = (Env::new(&plain).unwrap(), Env::new(&punished).unwrap());
        a.reset(Some(0));
        b.reset(Some(0));
        for step in 0..40 {
            let (ra, rb) = (a.step(&[0, 0, 1, 0]).unwrap(), b.step(&[0, 0, 1, 0]).unwrap());
            let c = ra.info.contact;
            assert_eq!(c, rb.info.contact);
            if c.steps == 0 {
                assert_eq!(ra.reward, rb.reward, "step {step}: no contact, no penalty");
                assert!(!rb.terminated);
                continue;
            }
            assert!(c.vulnerable && c.touched == 1 && c.force > 0.0 && c.penetration > 0.0, "{c:?}");
            assert!((ra.reward - rb.reward - (10.0 * c.force + 5.0)).abs() < 1e-12);
            assert!(rb.terminated && !rb.truncated && !ra.terminated);
            return;
        }
        panic!("the tip never reached the wall at x = 2 cm");
    }

    /// Without `env.obstacles` the thesis MDP is untouched: the section is not written, and an
    /// episode gives the thesis' numbers (the same as before this feature: the observation
    /// length, no contact in the info).
    #[test]
    fn the_thesis_env_is_unchanged() {
        let cfg = Config::thesis();
        assert!(!cfg.to_yaml().contains("obstacles"));
        let mut env = Env::new(&cfg).unwrap();
        let (obs, info) = env.reset(Some(0));
        assert_eq!(obs.len(), 40);
        assert_eq!(info.contact, ContactInfo::default());
    }

    #[test]
    fn bad_task_fields_are_named() {
        for (set, named) in [
            ("env.obstacles.count=[3, 1]", "env.obstacles.count"),
            ("env.obstacles.radius=[0, 0.01]", "env.obstacles.radius"),
            ("env.obstacles.observe=9", "env.obstacles.observe"),
            ("env.obstacles.moving_probability=1.5", "env.obstacles.moving_probability"),
            ("env.obstacles.k=-1", "env.obstacles.k"),
            ("env.obstacles.contact_weight=.nan", "env.obstacles.contact_weight"),
        ] {
            let e = Config::from_yaml_with_overrides(&Config::thesis().to_yaml(), "test", &[set.to_string()])
                .and_then(|c| c.validate().map_err(crate::Error::from))
                .unwrap_err()
                .to_string();
            assert!(e.contains(named), "{set}: {e}");
        }
    }
}
