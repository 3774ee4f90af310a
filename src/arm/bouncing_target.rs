//! The original case 1's target (GazzolaLab/Elastica-RL-control, `Case1/set_environment.py`,
//! mode 4): a sphere moving at a constant speed in a box whose walls reflect it, turned into a
//! new random direction every so many actions. SI units.
//!
//! It moves as PyElastica 0.1 moves a force-free rigid body under position Verlet, with the
//! walls as a constraint on its values: each step
//!   x <- x + (dt/2) v,  walls,  x <- x + (dt/2) v,  walls
//! (the velocity step adds a zero acceleration), and the walls once more at the start (the
//! simulator's `finalize`). A wall turns the velocity component normal to it around whenever
//! the sphere overlaps it (x - r < low or x + r > high), checked in the order x, y, z. So a
//! sphere that starts overlapping a wall is held there in that axis (every half step turns it
//! back), until a new direction carries it out: the original's behaviour, kept.
//!
//! A direction is two angles theta_1, theta_2 = pi U(0, 2):
//!   v = V (cos theta_1 sin theta_2, sin theta_1 sin theta_2, cos theta_2).

use crate::math;
use crate::rng::SplitMix64;
use crate::vec3::V3;
use std::f64::consts::PI;

/// The sphere, its box and its speed.
#[derive(Clone, Debug, PartialEq)]
pub struct BouncingTarget {
    /// Centre (m).
    pub position: V3,
    /// Velocity (m/s).
    pub velocity: V3,
    /// Speed V (m/s).
    pub speed: f64,
    /// Radius r (m).
    pub radius: f64,
    /// The box's low corner (m).
    pub low: V3,
    /// The box's high corner (m).
    pub high: V3,
}

impl BouncingTarget {
    /// A sphere at `start` heading along the angles `direction`, the walls applied once.
    pub fn new(start: V3, direction: [f64; 2], speed: f64, radius: f64, low: V3, high: V3) -> Self {
        let mut t = Self { position: start, velocity: [0.0; 3], speed, radius, low, high };
        t.set_direction(direction);
        t.walls();
        t
    }

    /// The start drawn as the original draws it: U(low_a, high_a) per axis (the centre, not
    /// kept a radius inside).
    pub fn draw_start(rng: &mut SplitMix64, low: V3, high: V3) -> V3 {
        std::array::from_fn(|a| low[a] + (high[a] - low[a]) * rng.next_f64())
    }

    /// The angles theta_1, theta_2 = pi U(0, 2).
    pub fn draw_direction(rng: &mut SplitMix64) -> [f64; 2] {
        let mut u = || PI * (2.0 * rng.next_f64());
        let t1 = u();
        [t1, u()]
    }

    /// v = V (cos t1 sin t2, sin t1 sin t2, cos t2), multiplied in the original's order.
    pub fn set_direction(&mut self, [t1, t2]: [f64; 2]) {
        let (s1, c1) = (math::sin(t1), math::cos(t1));
        let (s2, c2) = (math::sin(t2), math::cos(t2));
        self.velocity = [self.speed * c1 * s2, self.speed * s1 * s2, self.speed * c2];
    }

    /// Turns the velocity around in each axis where the sphere overlaps a wall.
    fn walls(&mut self) {
        for a in 0..3 {
            let x = self.position[a];
            if x - self.radius < self.low[a] {
                self.velocity[a] = -self.velocity[a];
            }
            if x + self.radius > self.high[a] {
                self.velocity[a] = -self.velocity[a];
            }
        }
    }

    /// One simulation step of length dt.
    pub fn step(&mut self, dt: f64) {
        let h = 0.5 * dt;
        for _ in 0..2 {
            for a in 0..3 {
                self.position[a] += h * self.velocity[a];
            }
            self.walls();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const LOW: V3 = [-0.6, 0.3, -0.6];
    const HIGH: V3 = [0.6, 0.9, 0.6];

    #[test]
    fn moves_straight_at_its_speed_between_walls() {
        // Along +x from the centre: 0.5 m/s for 0.2 s is 0.1 m, no wall near.
        let mut t = BouncingTarget::new([0.0, 0.6, 0.0], [0.0, PI / 2.0], 0.5, 0.05, LOW, HIGH);
        assert!((t.velocity[0] - 0.5).abs() < 1e-16 && t.velocity[1] == 0.0 && t.velocity[2].abs() < 1e-16);
        for _ in 0..1000 {
            t.step(2e-4);
        }
        assert!((t.position[0] - 0.1).abs() < 1e-13, "{:?}", t.position);
        let speed = t.velocity.iter().map(|v| v * v).sum::<f64>().sqrt();
        assert!((speed - 0.5).abs() < 1e-15);
    }

    #[test]
    fn a_wall_reflects_and_the_sphere_stays_in_the_box() {
        // Toward the +x wall at 0.6: it turns at x = 0.55 (the radius) and comes back.
        let mut t = BouncingTarget::new([0.5, 0.6, 0.0], [0.0, PI / 2.0], 0.5, 0.05, LOW, HIGH);
        let mut most = 0.0f64;
        for _ in 0..2000 {
            t.step(2e-4);
            most = most.max(t.position[0]);
        }
        assert!(t.velocity[0] < 0.0, "turned around");
        // It turns within one half step's travel (0.5 m/s x 1e-4 s) of x = 0.55.
        assert!((most - 0.55).abs() <= 0.5 * 1e-4 + 1e-12, "{most}");
        // 0.4 s: 0.05 m out, 0.15 m back, less the turning step's travel (half out, half back:
        // 0.5 m/s x 2e-4 s = 1e-4 m).
        assert!((t.position[0] - 0.4001).abs() < 1e-12, "{:?}", t.position);
    }

    #[test]
    fn a_start_overlapping_a_wall_holds_that_axis() {
        // The original's behaviour: the centre drawn within a radius of the z wall, heading +z
        // (into the box): the start's wall check turns it to -z, and every half step after
        // turns it again, so z never moves; x does.
        let mut t = BouncingTarget::new([0.0, 0.6, -0.58], [0.0, PI / 4.0], 0.5, 0.05, LOW, HIGH);
        assert!(t.velocity[2] < 0.0, "turned by the start's wall check");
        for _ in 0..100 {
            t.step(2e-4);
        }
        assert!((t.position[2] + 0.58).abs() < 1e-15, "{:?}", t.position);
        assert!(t.position[0] > 0.003);
    }

    #[test]
    fn draws_fill_the_box_and_every_direction() {
        let mut rng = SplitMix64::new(9);
        for _ in 0..100 {
            let s = BouncingTarget::draw_start(&mut rng, LOW, HIGH);
            assert!((0..3).all(|a| s[a] >= LOW[a] && s[a] < HIGH[a]));
            let [t1, t2] = BouncingTarget::draw_direction(&mut rng);
            assert!((0.0..2.0 * PI).contains(&t1) && (0.0..2.0 * PI).contains(&t2));
        }
    }
}
