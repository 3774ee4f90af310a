//! The nudge expert ([`crate::lattice::nudge`]) played as a controller, with no network: the
//! goal encoder's plan, switched late in the episode by one lattice step where a lookahead with
//! the simulator ends nearest. It keeps its own copy of the model (a twin simulation built from
//! the config and stepped with its own actions from rest), so it is the expert the DAgger rounds
//! of `train.imitation.expert: nudge` label with, on the nominal model. A moving target (one
//! that changes after the first step) has no nudges: the encoder aimed `lead` steps ahead, as the
//! DAgger expert does on the moving-target envs.

use super::plan::put;
use crate::config::Config;
use crate::env::spaces::command;
use crate::env::Info;
use crate::episode::Controller;
use crate::lattice::expert::action;
use crate::lattice::nudge::{NudgeExpert, NudgeRule};
use crate::lattice::{GoalEncoder, LeadAim};
use crate::sim::Simulation;
use crate::vec3::V3;

/// The nudge expert as a controller.
pub struct NudgeController<'a> {
    encoder: &'a GoalEncoder,
    initial: Simulation,
    twin: Simulation,
    steps: usize,
    target: V3,
    expert: Option<NudgeExpert>,
    /// Velocity feed-forward on a moving target ([`crate::lattice::lead`]) and whether it moved.
    aim: LeadAim,
}

impl<'a> NudgeController<'a> {
    /// The controller of the model `cfg` (its episode length and twin).
    pub fn new(encoder: &'a GoalEncoder, cfg: &Config) -> Result<Self, crate::error::ConfigError> {
        let initial = Simulation::new(cfg)?;
        Ok(Self { encoder, twin: initial.clone(), initial, steps: cfg.env.max_episode_steps as usize, target: [f64::NAN; 3], expert: None, aim: LeadAim::new(0) })
    }

    /// Aims `lead` control steps ahead of a moving target (as [`super::encoder_controller::EncoderController::with_lead`]).
    pub fn with_lead(mut self, lead: u32) -> Self {
        self.aim = LeadAim::new(lead);
        self
    }
}

impl Controller for NudgeController<'_> {
    fn reset(&mut self, _obs: &[f64], _info: &Info) {
        self.twin = self.initial.clone();
        self.target = [f64::NAN; 3];
        self.expert = None;
        self.aim.reset();
    }

    fn act(&mut self, _obs: &[f64], info: &Info, out: &mut [u8]) -> bool {
        let aim = self.aim.aim(info.target);
        if aim != self.target || self.expert.is_none() {
            self.target = aim;
            let rule = if self.aim.moving() { NudgeRule { from_step: self.steps, max_nudges: 0 } } else { NudgeRule::for_episode(self.steps) };
            self.expert = Some(NudgeExpert::new(rule, self.encoder.ramps(aim)));
        }
        let expert = self.expert.as_mut().expect("made above");
        let t = info.episode_step as usize;
        // A lookahead that blows up plans nothing: the class held so far.
        let k = expert.class_at(&self.twin, t, self.steps, info.target).unwrap_or(expert.class());
        let a = action(info.forces(), self.twin.force_step_per_control(), &k);
        let u: Vec<i8> = (0..self.twin.actuation.count()).map(|j| a.get(j).copied().and_then(command).unwrap_or(0)).collect();
        // The twin follows the env; a twin that blows up stops planning (the env reports its own).
        if self.twin.control_step(&u).is_err() {
            self.expert = Some(NudgeExpert::new(NudgeRule { from_step: self.steps, max_nudges: 0 }, k));
        }
        put(out, [a[0], a[1], a[2], a[3]])
    }
}
