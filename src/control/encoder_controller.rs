//! The goal encoder played directly, with no network: drive each force toward the lattice vector
//! the encoder ([`crate::lattice::encoder`]) predicts for the current target, re-encoding when
//! the target moves. What a policy that only follows its goal-encoding observation would do.

use super::plan::{put, Action};
use crate::episode::Controller;
use crate::lattice::vector::{action_toward, STEP_N};
use crate::lattice::GoalEncoder;
use crate::env::Info;
use crate::vec3::V3;

/// The encoder's lattice plan as a controller.
pub struct EncoderController<'a> {
    encoder: &'a GoalEncoder,
    target: V3,
    goal: [f64; 4],
}

impl<'a> EncoderController<'a> {
    pub fn new(encoder: &'a GoalEncoder) -> Self {
        Self { encoder, target: [f64::NAN; 3], goal: [0.0; 4] }
    }
}

impl Controller for EncoderController<'_> {
    fn reset(&mut self, _obs: &[f64], _info: &Info) {
        self.target = [f64::NAN; 3];
    }

    fn act(&mut self, _obs: &[f64], info: &Info, action: &mut [u8]) -> bool {
        put(action, self.next_action(info))
    }
}

impl EncoderController<'_> {
    /// The next action, from the info.
    fn next_action(&mut self, info: &Info) -> Action {
        if info.target != self.target {
            self.target = info.target;
            self.goal = self.encoder.ramps(info.target).map(|k| STEP_N * f64::from(k));
        }
        action_toward(info.forces(), &self.goal)
    }
}
