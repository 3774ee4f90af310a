//! The goal encoder's plan corrected late by a network ([`super::nudge_net::NudgeNet`]), with no
//! simulator in the loop. In the last window of a fixed-target episode, at every control step t
//! it asks the network, from the observation, where following the class ends (f) and how far a
//! lattice step on each actuator at each later step t' moves that end (E_j(t')); it plays the
//! nudge expert's choice ([`crate::lattice::nudge::choose`]): switch to k +- e_j now when the
//! nearest predicted end is a switch at this step, wait when it is a later one, and keep the
//! class when none is predicted nearer than following, at most
//! [`crate::lattice::nudge::MAX_NUDGES`] times, and only where the predicted follow offset is at
//! most [`TRUST_MM`]. A moving target is the encoder aimed `lead`
//! steps ahead, as for the nudge expert.

use super::nudge_net::{features, NudgeNet, FEATURES};
use super::error::ControlError;
use super::plan::put;
use crate::config::Config;
use crate::env::{Info, OBS_DIM};
use crate::episode::Controller;
use crate::lattice::expert::action;
use crate::lattice::nudge::{choose, MAX_NUDGES};
use crate::lattice::vector::Ramps;
use crate::lattice::{GoalEncoder, LeadAim};
use crate::vec3::V3;

/// Largest predicted follow offset (mm) at which the controller nudges by default: where the end
/// tip still moves more in the last steps, the prediction's error outweighs a lattice step's
/// shift. Chosen on training-seed targets (seed 777 of the ramps, walks and settled families;
/// 1, 2, 3, 5 and 10 mm tried, `examples/nudge_net --eval-seed 777 --trust X`), not on the
/// held-out files.
pub const TRUST_MM: f64 = 3.0;

/// The encoder with the network's late nudges.
pub struct LearnedNudgeController<'a> {
    encoder: &'a GoalEncoder,
    net: &'a NudgeNet,
    target: V3,
    class: Option<Ramps>,
    nudges: usize,
    /// The aim (velocity feed-forward on a moving target) and whether the target moved.
    aim: LeadAim,
    /// The observation one control step before (its thesis part).
    prev: Option<[f64; OBS_DIM]>,
    /// Largest predicted follow offset (mm) at which it nudges.
    trust_mm: f64,
}

impl<'a> LearnedNudgeController<'a> {
    /// The controller for the model `cfg`, which must be the one the network was fit on (its
    /// episode length and force limit).
    pub fn new(encoder: &'a GoalEncoder, net: &'a NudgeNet, cfg: &Config) -> Result<Self, ControlError> {
        if cfg.env.max_episode_steps as usize != net.steps || cfg.actuation.max_force != net.max_force {
            return Err(ControlError::Input(format!(
                "the nudge network was fit on {}-step episodes with a {} N force limit; env.max_episode_steps is {} and actuation.max_force {} N",
                net.steps, net.max_force, cfg.env.max_episode_steps, cfg.actuation.max_force
            )));
        }
        Ok(Self { encoder, net, target: [f64::NAN; 3], class: None, nudges: 0, aim: LeadAim::new(0), prev: None, trust_mm: net.trust_mm.unwrap_or(TRUST_MM) })
    }

    /// Nudges only where the predicted follow offset is at most `mm` (default: the network's
    /// own [`NudgeNet::trust_mm`], else [`TRUST_MM`]).
    pub fn with_trust(mut self, mm: f64) -> Self {
        self.trust_mm = mm;
        self
    }

    /// Aims `lead` control steps ahead of a moving target.
    pub fn with_lead(mut self, lead: u32) -> Self {
        self.aim = LeadAim::new(lead);
        self
    }

    /// The class to hold at step `t`: the current one or the switch the predictions choose now.
    fn class_at(&mut self, obs: &[f64], info: &Info, k: Ramps) -> Ramps {
        let (steps, window) = (self.net.steps, self.net.window);
        let t = info.episode_step as usize;
        if self.aim.moving() || self.nudges >= MAX_NUDGES || t + window < steps || t >= steps {
            return k;
        }
        let prev = self.prev.as_ref().map_or(&obs[..OBS_DIM], |p| &p[..]);
        let xs: Vec<[f64; FEATURES]> = (t..steps).map(|tp| features(obs, prev, info.forces(), self.net.step, self.net.max_force, &k, steps - t, steps - tp, window)).collect();
        let p = self.net.predict(&xs);
        // The follow end as the first row predicts it (every row predicts it; the first is of
        // this step's switch).
        if p[0][..3].iter().map(|c| c * c).sum::<f64>().sqrt() > self.trust_mm {
            return k;
        }
        let follow: V3 = std::array::from_fn(|i| info.tip[i] + 1e-3 * p[0][i]);
        let rows: Vec<(usize, [Option<V3>; 4])> =
            p.iter().enumerate().map(|(r, y)| (t + r, std::array::from_fn(|j| Some(std::array::from_fn(|i| 1e-3 * y[3 + 3 * j + i]))))).collect();
        match choose(follow, rows.iter().map(|(tp, e)| (*tp, e)), &k, info.target) {
            Some((tp, c)) if tp == t => {
                self.nudges += 1;
                c
            }
            _ => k,
        }
    }
}

impl Controller for LearnedNudgeController<'_> {
    fn reset(&mut self, _obs: &[f64], _info: &Info) {
        self.target = [f64::NAN; 3];
        self.class = None;
        self.nudges = 0;
        self.aim.reset();
        self.prev = None;
    }

    fn act(&mut self, obs: &[f64], info: &Info, out: &mut [u8]) -> bool {
        let aim = self.aim.aim(info.target);
        if aim != self.target || self.class.is_none() {
            self.target = aim;
            self.class = Some(self.encoder.ramps(aim));
        }
        let k = self.class_at(obs, info, self.class.expect("set above"));
        self.prev = obs[..OBS_DIM].try_into().ok();
        self.class = Some(k);
        let a = action(info.forces(), self.net.step, &k);
        put(out, [a[0], a[1], a[2], a[3]])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::encoder_controller::EncoderController;
    use crate::control::goal;
    use crate::control::nudge_net::OUTPUTS;
    use crate::rl::mlp::Mlp;

    /// A network that predicts no motion and no shift (every parameter zero).
    fn still_net(cfg: &Config) -> NudgeNet {
        let mlp = Mlp::new(&[FEATURES, 8, OUTPUTS]);
        NudgeNet { steps: cfg.env.max_episode_steps as usize, window: 10, step: 0.01, max_force: cfg.actuation.max_force, params: vec![0.0; mlp.n_params()], mlp, x_mean: vec![0.0; FEATURES], x_scale: vec![1.0; FEATURES], squash_mm: None, trust_mm: None }
    }

    /// With no shift predicted no switch is nearer than following, so the controller plays the
    /// encoder's plan: the same end tips, bit for bit.
    #[test]
    fn a_network_that_predicts_no_shift_plays_the_encoder() {
        let cfg = Config::thesis();
        let enc = GoalEncoder::shared().unwrap();
        let net = still_net(&cfg);
        let targets = [[0.02, 0.01, 0.09], [-0.01, 0.03, 0.085]];
        let learned = || Box::new(LearnedNudgeController::new(enc, &net, &cfg).unwrap()) as Box<dyn crate::episode::Controller + '_>;
        let plain = || Box::new(EncoderController::new(enc)) as Box<dyn crate::episode::Controller + '_>;
        let a: Vec<f64> = goal::reach(&cfg, &learned, &targets).unwrap().iter().map(|e| e.final_error()).collect();
        let b: Vec<f64> = goal::reach(&cfg, &plain, &targets).unwrap().iter().map(|e| e.final_error()).collect();
        assert_eq!(a, b);
    }

    /// A network fit on another model is refused, naming the fields.
    #[test]
    fn a_network_of_another_horizon_is_refused() {
        let cfg = Config::thesis();
        let mut net = still_net(&cfg);
        net.steps += 1;
        let e = LearnedNudgeController::new(GoalEncoder::shared().unwrap(), &net, &cfg).err().expect("refused").to_string();
        assert!(e.contains("env.max_episode_steps") && e.contains("actuation.max_force"), "{e}");
    }
}
