//! Open-loop plans on the force lattice's MDP: playing one ([`crate::episode`] runs it), and
//! [`Rollout`], a played plan with snapshots so a search re-plays only the steps it changes.
//! The [`Episode`] keeps d_t and |a_tip| after every step, so the return under any reward
//! scenario is recomputed from one episode ([`Episode::return_under`]).

use super::error::ControlError;
use crate::config::Config;
use crate::env::Env;
use crate::episode::{self, Episode, OpenLoop};
use crate::vec3::{norm, V3};

/// One action of the MDP: per actuator 0 keep, 1 increase, 2 decrease.
pub type Action = [u8; 4];
/// An open-loop action sequence, one action per control step.
pub type Plan = Vec<Action>;

/// Writes the 4-actuator action `a` into `action` (the env's actuator count wide); always
/// continues (a feedback controller never ends an episode itself).
pub(crate) fn put(action: &mut [u8], a: Action) -> bool {
    for (slot, u) in action.iter_mut().zip(a) {
        *slot = u;
    }
    true
}

/// The actions an episode took, as a 4-actuator plan.
pub fn plan_of(e: &Episode) -> Plan {
    (1..=e.len()).map(|t| std::array::from_fn(|i| e.action(t).get(i).copied().unwrap_or(0))).collect()
}

/// Plays `plan` from reset on an env built from `cfg` (fixed target, its reward scenario).
/// A plan shorter than the episode is padded with keep; a longer one is an error.
pub fn evaluate_plan(cfg: &Config, plan: &[Action]) -> Result<Episode, ControlError> {
    let mut env = Env::new(cfg)?;
    evaluate_on(&mut env, plan)
}

/// As [`evaluate_plan`] on an existing env (reset first, seed 0).
pub fn evaluate_on(env: &mut Env, plan: &[Action]) -> Result<Episode, ControlError> {
    let steps = env.max_episode_steps() as usize;
    if plan.len() > steps {
        return Err(ControlError::Input(format!("plan has {} actions, the episode {steps} steps", plan.len())));
    }
    Ok(episode::run(env, 0, &mut OpenLoop::padded(plan))?)
}

/// A played plan with the env state before every step, so a plan that differs from step t on
/// is evaluated by replaying only steps t.. (local search).
#[derive(Clone, Debug)]
pub struct Rollout {
    pub plan: Plan,
    pub outcome: Episode,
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
        let outcome = Episode::start(&info, env.reward().blowup_penalty, env.max_episode_steps() as usize);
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
        outcome.truncate(t);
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
            self.outcome.push(&self.plan[t], &r);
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
    use crate::env::{Reward, RewardScenario};
    use crate::lattice::vector::ramp_plan;
    use crate::rl::thesis_runs::TARGET_B;

    /// The known result: raising F3 for 20 control steps then keeping ends 0.017 mm from B.
    #[test]
    fn ramp_f3_20_reaches_target_b() {
        let cfg = config_for(&crate::Config::thesis(), TARGET_B, 3).unwrap();
        let out = evaluate_plan(&cfg, &ramp_plan(&[0, 0, 20, 0], 60)).unwrap();
        assert_eq!(out.errors().len(), 60);
        assert!(out.final_error() < 0.3e-3, "final error {} m", out.final_error());
        assert!((out.final_forces()[2] - 0.2).abs() < 1e-9);
        // return_under reproduces the env's own rewards, and scenario 1 is -sum d.
        let r3 = out.return_under(&Reward::thesis(RewardScenario::SettleBonus));
        assert!((r3 - out.episode_return()).abs() < 1e-12);
        let r1 = out.return_under(&Reward::thesis(RewardScenario::Distance));
        assert!((r1 + out.errors().iter().sum::<f64>()).abs() < 1e-12);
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
