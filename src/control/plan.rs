//! Playing an episode: an open-loop action sequence, or a closed-loop policy, on an [`Env`].
//!
//! The outcome keeps the tip error d_t and tip acceleration a_t after every control step, so the
//! return under any reward scenario can be recomputed from one episode
//! ([`Outcome::return_under`]): the rewards depend only on (d0, d_prev, d, a).

use super::error::ControlError;
use super::NEAR;
use crate::config::Config;
use crate::env::{Env, Info, Reward};
use crate::vec3::{norm, V3};

/// One action of the MDP: per actuator 0 keep, 1 increase, 2 decrease.
pub type Action = [u8; 4];
/// An open-loop action sequence, one action per control step.
pub type Plan = Vec<Action>;

/// What an episode did.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// d0 at reset (m).
    pub initial_error: f64,
    /// d_t after control step t = 1..=T (m).
    pub errors: Vec<f64>,
    /// |a_tip| after each control step (m/s^2).
    pub accelerations: Vec<f64>,
    /// The env's rewards (its scenario).
    pub rewards: Vec<f64>,
    pub final_tip: V3,
    pub final_forces: [f64; 4],
    /// The simulation blew up on the last recorded step.
    pub terminated: bool,
    /// The blow-up penalty of the env (to recompute returns).
    pub blowup_penalty: f64,
    /// Obstacles: simulation steps with some obstacle touched, the peak contact force (N) and
    /// whether a vulnerable obstacle was touched (zeros without obstacles).
    pub contact_steps: u64,
    pub peak_contact_force: f64,
    pub vulnerable_contact: bool,
}

impl Outcome {
    /// d after the last control step (m); d0 when no step was taken.
    pub fn final_error(&self) -> f64 {
        self.errors.last().copied().unwrap_or(self.initial_error)
    }

    /// Sum of the env's rewards.
    pub fn episode_return(&self) -> f64 {
        self.rewards.iter().sum()
    }

    /// Control steps until d <= 1 mm for the first time (None: never).
    pub fn time_to_near(&self) -> Option<usize> {
        self.errors.iter().position(|&d| d <= NEAR).map(|t| t + 1)
    }

    /// The return the same trajectory earns under `reward` (reward.rs: r_t = f(d_t, d_t-1, d0, a_t);
    /// a blow-up step earns the penalty).
    pub fn return_under(&self, reward: &Reward) -> f64 {
        let mut d_prev = self.initial_error;
        let mut total = 0.0;
        let last = self.errors.len();
        for (t, (&d, &a)) in self.errors.iter().zip(&self.accelerations).enumerate() {
            if self.terminated && t + 1 == last {
                total += self.blowup_penalty;
            } else {
                total += reward.evaluate(d, d_prev, self.initial_error, a).reward;
            }
            d_prev = d;
        }
        total
    }

    fn start(env: &Env, info: &Info) -> Self {
        Self {
            initial_error: info.tip_error,
            errors: Vec::with_capacity(env.max_episode_steps() as usize),
            accelerations: Vec::with_capacity(env.max_episode_steps() as usize),
            rewards: Vec::with_capacity(env.max_episode_steps() as usize),
            final_tip: info.tip,
            final_forces: forces4(info),
            terminated: false,
            blowup_penalty: env.reward().blowup_penalty,
            contact_steps: 0,
            peak_contact_force: 0.0,
            vulnerable_contact: false,
        }
    }

    fn push(&mut self, r: &crate::env::StepResult) {
        self.errors.push(r.info.tip_error);
        self.accelerations.push(r.info.tip_acceleration);
        self.rewards.push(r.reward);
        self.final_tip = r.info.tip;
        self.final_forces = forces4(&r.info);
        self.terminated = r.terminated;
        self.contact_steps += r.info.contact.steps;
        self.peak_contact_force = self.peak_contact_force.max(r.info.contact.force);
        self.vulnerable_contact |= r.info.contact.vulnerable;
    }
}

fn forces4(info: &Info) -> [f64; 4] {
    std::array::from_fn(|i| info.forces().get(i).copied().unwrap_or(0.0))
}

/// Plays `plan` from reset on an env built from `cfg` (fixed target, its reward scenario).
/// A plan shorter than the episode is padded with keep; a longer one is an error.
pub fn evaluate_plan(cfg: &Config, plan: &[Action]) -> Result<Outcome, ControlError> {
    let mut env = Env::new(cfg)?;
    evaluate_on(&mut env, plan)
}

/// As [`evaluate_plan`] on an existing env (reset first, seed 0).
pub fn evaluate_on(env: &mut Env, plan: &[Action]) -> Result<Outcome, ControlError> {
    let steps = env.max_episode_steps() as usize;
    if plan.len() > steps {
        return Err(ControlError::Input(format!("plan has {} actions, the episode {steps} steps", plan.len())));
    }
    let (_, info) = env.reset(Some(0));
    let mut out = Outcome::start(env, &info);
    for t in 0..steps {
        let a = plan.get(t).copied().unwrap_or([0; 4]);
        let r = env.step(&a)?;
        out.push(&r);
        if r.done() {
            break;
        }
    }
    Ok(out)
}

/// A closed-loop controller: sees the info after reset and after each step, returns the action.
pub trait Policy {
    /// A new episode starts at `info` (tip, target, forces).
    fn reset(&mut self, info: &Info);
    /// The action for the next control step, given the current info.
    fn act(&mut self, info: &Info) -> Action;
}

/// Plays `policy` for one episode from reset (seed 0); returns the outcome and the actions taken.
pub fn run_policy(env: &mut Env, policy: &mut dyn Policy) -> Result<(Outcome, Plan), ControlError> {
    run_policy_seeded(env, policy, 0)
}

/// As [`run_policy`], the env reset with `seed` (its target, model and obstacles).
pub fn run_policy_seeded(env: &mut Env, policy: &mut dyn Policy, seed: u64) -> Result<(Outcome, Plan), ControlError> {
    let (_, info) = env.reset(Some(seed));
    let mut out = Outcome::start(env, &info);
    policy.reset(&info);
    let mut info = info;
    let mut actions = Vec::with_capacity(env.max_episode_steps() as usize);
    loop {
        let a = policy.act(&info);
        let r = env.step(&a)?;
        actions.push(a);
        out.push(&r);
        if r.done() {
            return Ok((out, actions));
        }
        info = r.info;
    }
}

/// A played plan with the env state before every step, so a plan that differs from step t on
/// is evaluated by replaying only steps t.. (local search).
#[derive(Clone, Debug)]
pub struct Rollout {
    pub plan: Plan,
    pub outcome: Outcome,
    /// snapshots[t]: the env before step t (t = 0..T-1).
    snapshots: Vec<Env>,
}

impl Rollout {
    /// Plays `plan` (exactly one action per episode step) from reset, keeping snapshots.
    pub fn new(env: &Env, plan: Plan) -> Result<Self, ControlError> {
        let mut env = env.clone();
        if plan.len() != env.max_episode_steps() as usize {
            return Err(ControlError::Input(format!("plan has {} actions, the episode {} steps", plan.len(), env.max_episode_steps())));
        }
        let (_, info) = env.reset(Some(0));
        let outcome = Outcome::start(&env, &info);
        let mut r = Self { plan, outcome, snapshots: Vec::new() };
        r.play_from(env, 0)?;
        Ok(r)
    }

    /// The same rollout with `plan` from step `t` on (plan[..t] must equal self.plan[..t]):
    /// replays steps t.. from the snapshot.
    pub fn branch(&self, t: usize, plan: Plan) -> Result<Self, ControlError> {
        let Some(env) = self.snapshots.get(t).cloned() else {
            return Err(ControlError::Input(format!("no snapshot before step {t}")));
        };
        let mut outcome = self.outcome.clone();
        outcome.errors.truncate(t);
        outcome.accelerations.truncate(t);
        outcome.rewards.truncate(t);
        outcome.terminated = false;
        let mut r = Self { plan, outcome, snapshots: self.snapshots[..t].to_vec() };
        r.play_from(env, t)?;
        Ok(r)
    }

    /// Control steps simulated by a branch at `t` (cost accounting).
    pub fn branch_cost(&self, t: usize) -> usize {
        self.plan.len().saturating_sub(t)
    }

    fn play_from(&mut self, mut env: Env, t0: usize) -> Result<(), ControlError> {
        for t in t0..self.plan.len() {
            self.snapshots.push(env.clone());
            let r = env.step(&self.plan[t])?;
            self.outcome.push(&r);
            if r.done() {
                break;
            }
        }
        Ok(())
    }
}

/// |target - tip| (m).
pub fn distance(a: V3, b: V3) -> f64 {
    norm(crate::vec3::sub(a, b))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::config_for;
    use crate::lattice::vector::ramp_plan;
    use crate::env::RewardScenario;
    use crate::rl::thesis_runs::TARGET_B;

    /// The known result: raising F3 for 20 control steps then keeping ends 0.017 mm from B.
    #[test]
    fn ramp_f3_20_reaches_target_b() {
        let cfg = config_for(&crate::Config::thesis(), TARGET_B, 3).unwrap();
        let out = evaluate_plan(&cfg, &ramp_plan(&[0, 0, 20, 0], 60)).unwrap();
        assert_eq!(out.errors.len(), 60);
        assert!(out.final_error() < 0.3e-3, "final error {} m", out.final_error());
        assert!((out.final_forces[2] - 0.2).abs() < 1e-9);
        // return_under reproduces the env's own rewards, and scenario 1 is -sum d.
        let r3 = out.return_under(&Reward::thesis(RewardScenario::SettleBonus));
        assert!((r3 - out.episode_return()).abs() < 1e-12);
        let r1 = out.return_under(&Reward::thesis(RewardScenario::Distance));
        assert!((r1 + out.errors.iter().sum::<f64>()).abs() < 1e-12);
        assert!(out.time_to_near().is_some_and(|t| t > 20 && t < 60));
        // A snapshot branch replays to the same outcome as a fresh evaluation.
        let env = Env::new(&cfg).unwrap();
        let base = Rollout::new(&env, ramp_plan(&[0, 0, 19, 0], 60)).unwrap();
        let b = base.branch(19, ramp_plan(&[0, 0, 20, 0], 60)).unwrap();
        assert_eq!(b.outcome, out);
        // Too long a plan is an error, not a panic.
        assert!(evaluate_plan(&cfg, &vec![[0; 4]; 61]).is_err());
    }
}
