//! The lattice expert: the controller that knows the target's lattice vector k and holds the
//! forces 0.01 k_j N of its balanced representative ([`super::vector::balanced`]: the longest
//! ramp as short as the class allows, which leaves longest to settle). Per actuator it moves the
//! force one lattice step toward 0.01 k_j N when at least half a step away, else keeps it, so
//! from rest it plays the class's balanced ramp plan and ends on the tip that plan reaches (a
//! sampled target exactly). Its actions are the demonstrations of the imitation warm start
//! ([`crate::rl::robot::imitation`]; [`crate::Env::expert_action`] plays it in an environment).
//!
//! Which k: a sampled target's drawn vector; any other target (a moving one, a fixed one) has no
//! known lattice vector, so with the goal encoding observed the expert takes the encoder's
//! vector of the current target instead ([`super::encoder`]), and without it there is none.

use super::encoder::GoalEncoder;
use super::vector::{balanced, toward_by, Ramps};
use crate::actuation::MAX_ACTUATORS;
use crate::vec3::V3;

/// The lattice vector the expert moves toward (module doc): the balanced representative of
/// `drawn` (a sampled target's lattice vector) when there is one; else, with an encoder, its
/// encoding of `target` (`encoded`, an encoding already made, is used when it is of `target`:
/// no second query); else None.
pub fn ramps(drawn: Option<Ramps>, encoder: Option<(&GoalEncoder, V3, Ramps)>, target: V3) -> Option<Ramps> {
    match (drawn, encoder) {
        (Some(k), _) => Some(balanced(&k)),
        (None, Some((_, encoded_target, k))) if encoded_target == target => Some(k),
        (None, Some((encoder, _, _))) => Some(encoder.ramps(target)),
        (None, None) => None,
    }
}

/// The expert's action on forces `forces` (N; the first 4 actuators) toward `k`, for a lattice
/// step of `step` N: per actuator 1 (increase), 2 (decrease) or 0 (keep); 0 past the 4th.
pub fn action(forces: &[f64], step: f64, k: &Ramps) -> [u8; MAX_ACTUATORS] {
    let mut out = [0u8; MAX_ACTUATORS];
    for (j, &f) in forces.iter().enumerate().take(4) {
        out[j] = toward_by(f, f64::from(k[j]) * step, step);
    }
    out
}
