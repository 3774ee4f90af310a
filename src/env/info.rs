//! What `reset` and `step` return besides the observation.

use super::observation::Observation;
use crate::actuation::MAX_ACTUATORS;
use crate::vec3::V3;

/// Diagnostics of the current state (Gymnasium's `info`).
#[derive(Clone, Debug, PartialEq)]
pub struct Info {
    /// d = |x_target - x_tip| (m).
    pub tip_error: f64,
    /// Tip position x_n (m).
    pub tip: V3,
    /// The target (m, global).
    pub target: V3,
    /// |a_tip|, the tip node's acceleration from the last simulation step (m/s^2).
    pub tip_acceleration: f64,
    /// Actuator forces F_i (N); the first `actuators` entries are used.
    pub forces: [f64; MAX_ACTUATORS],
    /// Actuators in use (the first `actuators` entries of the force array).
    pub actuators: usize,
    /// Simulated time since reset (s).
    pub time: f64,
    /// Simulation steps since reset.
    pub sim_steps: u64,
    /// Control steps since reset.
    pub episode_step: u64,
    /// Scenario 3's bonus was paid on this step.
    pub bonus: bool,
    /// Why the simulation blew up on this step (then `terminated`).
    pub blowup: Option<String>,
    /// What the obstacles did during the control step (all zero without obstacles).
    pub contact: super::obstacles::ContactInfo,
    /// Vectorised environments only: the last observation of an episode that ended on this step
    /// (the returned observation is then the first of the next episode). Use it to bootstrap
    /// the value of a truncated episode.
    pub final_observation: Option<Observation>,
}

impl Info {
    /// The forces in use.
    pub fn forces(&self) -> &[f64] {
        &self.forces[..self.actuators]
    }
}

/// The result of one control step (Gymnasium's 5-tuple).
#[derive(Clone, Debug, PartialEq)]
pub struct StepResult {
    /// The observation after the step (after an auto-reset: the next episode's first).
    pub obs: Observation,
    /// The step's reward.
    pub reward: f64,
    /// A real end: the simulation blew up.
    pub terminated: bool,
    /// The time limit (max_episode_steps control steps) was reached.
    pub truncated: bool,
    /// Diagnostics of the step.
    pub info: Info,
}

impl StepResult {
    /// The episode ended on this step.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}
