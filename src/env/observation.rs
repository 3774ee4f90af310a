//! The observation. The thesis' 40 values, in this order:
//!
//! | index  | value                                                        |
//! |--------|--------------------------------------------------------------|
//! | 0..33  | positions x_j of the 11 nodes j = round(i n / 10), i = 0..=10 (x, y, z each, base first, tip last) |
//! | 33..36 | target position                                              |
//! | 36     | tip speed \|v_n\|                                            |
//! | 37..40 | tip velocity direction v_n / \|v_n\| (zeros when \|v_n\| = 0) |
//!
//! then, only when `env.observation` asks for them (not in the thesis):
//!
//! | index        | value                                                   |
//! |--------------|---------------------------------------------------------|
//! | 40..40+m     | `forces: true`: the actuator forces F_i / F_max, in [0, 1] (m actuators) |
//! | next         | `time: true`: the episode's progress k / K (control step k of K), in [0, 1] |
//! | next 3       | `error: true`: the tip error vector target - tip (m)    |
//! | next m       | `goal_lattice: true`: (0.01 N k_i - F_i) / F_max, k the lattice vector the goal encoder predicts reaches the target ([`crate::lattice::encoder`]) |
//! | next 3       | `goal_miss: true`: the encoder's own miss, aim - the tip its table predicts for k (m): how far its lattice vector falls short |
//! | next 12 o    | `env.obstacles.observe: o`: per obstacle kind, centre, axis, radius, velocity, vulnerable ([`super::obstacles`]) |
//!
//! Why the extras: the node positions of a rod still swinging toward its rest shape do not tell
//! which force level drives it, and the time limit is not in the thesis observation (Pardo et al.
//! 2018 on time limits), so the thesis MDP is partially observed. The extras show two of the hidden
//! variables; the velocities of the inner nodes and the directors stay unobserved.
//!
//! All positions global, SI units. `round` is Python's (ties to even), as the thesis code would
//! compute it; for n a multiple of 10 (the thesis' 30, 40 and 50) the indices are exact: i n / 10.

use crate::actuation::MAX_ACTUATORS;
use crate::rod::Rod;
use crate::vec3::{norm, V3};
use std::ops::{Deref, DerefMut};

/// Nodes sampled along the rod.
pub const OBS_NODES: usize = 11;
/// The thesis observation's length: 11 x 3 positions + 3 target + 1 speed + 3 direction.
pub const OBS_DIM: usize = 3 * OBS_NODES + 3 + 1 + 3;
/// Longest observation: the thesis' 40, a force per actuator, the time, the error vector, the
/// goal encoding and the obstacles.
pub const OBS_MAX: usize =
    OBS_DIM + MAX_ACTUATORS + 1 + 3 + MAX_ACTUATORS + 3 + crate::config::env::MAX_OBSERVED_OBSTACLES * super::obstacles::OBSTACLE_SLOT;
/// Offset of the target in the observation.
pub const OBS_TARGET: usize = 3 * OBS_NODES;
/// Offset of the tip speed.
pub const OBS_SPEED: usize = OBS_TARGET + 3;
/// Offset of the tip velocity direction.
pub const OBS_DIRECTION: usize = OBS_SPEED + 1;

/// One observation: `len()` values (40 for the thesis MDP) in a fixed-size buffer, so building
/// one allocates nothing. It dereferences to the slice of its values.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Observation {
    values: [f64; OBS_MAX],
    len: usize,
}

impl Observation {
    /// `len` zeros (`len` at most [`OBS_MAX`]).
    pub fn zeros(len: usize) -> Self {
        assert!(len <= OBS_MAX, "an observation has at most {OBS_MAX} values");
        Self { values: [0.0; OBS_MAX], len }
    }
}

impl Deref for Observation {
    type Target = [f64];
    fn deref(&self) -> &[f64] {
        &self.values[..self.len]
    }
}

impl DerefMut for Observation {
    fn deref_mut(&mut self) -> &mut [f64] {
        &mut self.values[..self.len]
    }
}

impl<'a> IntoIterator for &'a Observation {
    type Item = &'a f64;
    type IntoIter = std::slice::Iter<'a, f64>;
    fn into_iter(self) -> Self::IntoIter {
        self.iter()
    }
}

/// What the observation holds beyond the thesis' 40 values (the `env.observation` section).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub(crate) struct Extras {
    /// Actuators whose forces are observed (0: none).
    pub forces: usize,
    pub time: bool,
    pub error: bool,
    /// Actuators with a goal-encoding value (0: none).
    pub goal: usize,
    /// The encoder's miss vector (3 values).
    pub miss: bool,
    /// Obstacles observed (12 values each, [`super::obstacles`]).
    pub obstacles: usize,
}

impl Extras {
    pub fn len(&self) -> usize {
        self.obstacle_offset() + super::obstacles::OBSTACLE_SLOT * self.obstacles
    }

    /// Offset of the error vector (when observed).
    pub fn error_offset(&self) -> usize {
        OBS_DIM + self.forces + self.time as usize
    }

    /// Offset of the goal encoding (when observed).
    pub fn goal_offset(&self) -> usize {
        self.error_offset() + 3 * self.error as usize
    }

    /// Offset of the encoder's miss vector (when observed).
    pub fn miss_offset(&self) -> usize {
        self.goal_offset() + self.goal
    }

    /// Offset of the obstacles (when observed).
    pub fn obstacle_offset(&self) -> usize {
        self.miss_offset() + 3 * self.miss as usize
    }
}

/// Python's round(i n / 10) in integers: ties go to the even neighbour.
pub fn node_index(i: usize, n: usize) -> usize {
    let (q, r) = ((i * n) / 10, (i * n) % 10);
    if r > 5 || (r == 5 && q % 2 == 1) {
        q + 1
    } else {
        q
    }
}

/// The observed node indices for a rod of n elements: round(i n / 10), i = 0..=10.
pub fn node_indices(n: usize) -> [usize; OBS_NODES] {
    std::array::from_fn(|i| node_index(i, n))
}

/// Writes the thesis observation of `rod` with `target` into `out[..40]`.
#[inline]
pub fn observe(rod: &Rod, nodes: &[usize; OBS_NODES], target: V3, out: &mut Observation) {
    for (k, &j) in nodes.iter().enumerate() {
        out[3 * k..3 * k + 3].copy_from_slice(&rod.position.get(j));
    }
    out[OBS_TARGET..OBS_SPEED].copy_from_slice(&target);
    let v = rod.tip_velocity();
    let speed = norm(v);
    out[OBS_SPEED] = speed;
    // Clamped: a component can exceed 1 by an ulp when the other two are tiny.
    let unit = |c: f64| (c / speed).clamp(-1.0, 1.0);
    let dir = if speed > 0.0 { [unit(v[0]), unit(v[1]), unit(v[2])] } else { [0.0; 3] };
    out[OBS_DIRECTION..OBS_DIM].copy_from_slice(&dir);
}

/// Writes the extras after the thesis' 40 values: forces / `max_force`, `progress`,
/// `target - tip`, then (`goal_forces` - forces) / `max_force`.
#[inline]
pub(crate) fn observe_extras(extras: Extras, forces: &[f64], max_force: f64, progress: f64, error: V3, goal_forces: &[f64], miss: V3, out: &mut Observation) {
    let mut k = OBS_DIM;
    for &f in &forces[..extras.forces] {
        out[k] = f / max_force;
        k += 1;
    }
    if extras.time {
        out[k] = progress;
        k += 1;
    }
    if extras.error {
        out[k..k + 3].copy_from_slice(&error);
        k += 3;
    }
    let goal = goal_values(extras.goal, goal_forces, forces, max_force);
    out[k..k + extras.goal].copy_from_slice(&goal[..extras.goal]);
    k += extras.goal;
    if extras.miss {
        out[k..k + 3].copy_from_slice(&miss);
    }
}

/// The goal encoding of the first `n` actuators: (goal force - force) / `max_force`; zeros after.
#[inline]
pub(crate) fn goal_values(n: usize, goal_forces: &[f64], forces: &[f64], max_force: f64) -> [f64; MAX_ACTUATORS] {
    std::array::from_fn(|i| match (goal_forces.get(i), forces.get(i)) {
        (Some(g), Some(f)) if i < n => (g - f) / max_force,
        _ => 0.0,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn layout_constants() {
        assert_eq!((OBS_TARGET, OBS_SPEED, OBS_DIRECTION, OBS_DIM), (33, 36, 37, 40));
    }

    #[test]
    fn ties_round_to_even() {
        // n = 25: i n / 10 = 2.5, 5, 7.5, 10, 12.5 -> 2, 5, 8, 10, 12 (Python's round).
        assert_eq!(&node_indices(25)[..6], &[0, 2, 5, 8, 10, 12]);
        // n = 7: 0.7, 1.4, 2.1, 2.8, 3.5 -> 1, 1, 2, 3, 4.
        assert_eq!(&node_indices(7)[..6], &[0, 1, 1, 2, 3, 4]);
        assert_eq!(node_indices(7)[10], 7);
    }
}
