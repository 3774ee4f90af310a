//! The goal encoder played directly, with no network: drive each force toward the lattice vector
//! the encoder ([`crate::lattice::encoder`]) predicts for the current target, re-encoding when
//! the target moves. What a policy that only follows its goal-encoding observation would do.

use super::plan::{put, Action};
use crate::episode::Controller;
use crate::lattice::vector::{action_toward, STEP_N};
use crate::lattice::{GoalEncoder, LeadAim};
use crate::env::Info;
use crate::vec3::V3;

/// The encoder's lattice plan as a controller.
pub struct EncoderController<'a> {
    encoder: &'a GoalEncoder,
    target: V3,
    goal: [f64; 4],
    /// Velocity feed-forward in control steps: aim at T + lead (T - T_prev), where the target
    /// will be `lead` steps on if it keeps its velocity (0: aim at T; [`crate::lattice::lead`]).
    aim: LeadAim,
}

impl<'a> EncoderController<'a> {
    pub fn new(encoder: &'a GoalEncoder) -> Self {
        Self { encoder, target: [f64::NAN; 3], goal: [0.0; 4], aim: LeadAim::new(0) }
    }

    /// Aims `lead` control steps ahead of a moving target, at T + lead (T - T_prev): the tip lags
    /// its forces, so a plan toward where the target will be arrives nearer it.
    pub fn with_lead(mut self, lead: u32) -> Self {
        self.aim = LeadAim::new(lead);
        self
    }
}

impl Controller for EncoderController<'_> {
    fn reset(&mut self, _obs: &[f64], _info: &Info) {
        self.target = [f64::NAN; 3];
        self.aim.reset();
    }

    fn act(&mut self, _obs: &[f64], info: &Info, action: &mut [u8]) -> bool {
        put(action, self.next_action(info))
    }
}

impl EncoderController<'_> {
    /// The next action, from the info.
    fn next_action(&mut self, info: &Info) -> Action {
        let aim = self.aim.aim(info.target);
        if aim != self.target {
            self.target = aim;
            self.goal = self.encoder.ramps(aim).map(|k| STEP_N * f64::from(k));
        }
        action_toward(info.forces(), &self.goal)
    }
}
