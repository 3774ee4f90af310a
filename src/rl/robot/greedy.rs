//! A learner's deterministic policy as an episode [`Controller`]: the argmax action of each
//! MultiDiscrete dimension (SB3's `predict(deterministic=True)`).

use crate::env::Info;
use crate::episode::Controller;
use crate::rl::Ppo;

/// The deterministic (argmax) policy of `Ppo`.
#[derive(Clone, Copy)]
pub struct Greedy<'a>(pub &'a Ppo);

impl Controller for Greedy<'_> {
    fn act(&mut self, obs: &[f64], _info: &Info, action: &mut [u8]) -> bool {
        for (slot, a) in action.iter_mut().zip(self.0.predict_one(obs)) {
            *slot = a as u8;
        }
        true
    }
}
