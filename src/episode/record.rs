//! The record of one episode, laid out by column for the loops that read it (errors for the
//! statistics, tips and targets for the plots).

use crate::env::obstacles::ContactInfo;
use crate::env::{Info, Reward, StepResult};
use crate::vec3::V3;
use std::fmt::Write as _;

/// d <= 1 mm: "near" the target (the time-to-near measure).
pub const NEAR: f64 = 1e-3;

/// One episode. States are indexed by control step t = 0..=T (0: after reset, t: after step
/// t); what a step does (its action, reward) by t - 1.
#[derive(Clone, Debug, PartialEq)]
pub struct Episode {
    /// Actuators K (the width of `actions` and `forces` rows).
    pub actuators: usize,
    /// Simulated time at state t (s).
    pub time: Vec<f64>,
    /// Tip position x_n at state t (m).
    pub tip: Vec<V3>,
    /// The target at state t (m; it moves on a path).
    pub target: Vec<V3>,
    /// d_t = |target - tip| at state t (m).
    pub error: Vec<f64>,
    /// |a_tip| at state t (m/s^2).
    pub acceleration: Vec<f64>,
    /// Actuator forces at state t, K per state (N).
    pub forces: Vec<f64>,
    /// The action of step t = 1..=T, K per step.
    pub actions: Vec<u8>,
    /// The env's reward of step t = 1..=T.
    pub rewards: Vec<f64>,
    /// The simulation blew up on the last step (a real end).
    pub terminated: bool,
    /// The time limit ended the episode.
    pub truncated: bool,
    /// Why the simulation blew up, if it did.
    pub blowup: Option<String>,
    /// The env's blow-up penalty (to recompute returns under another reward).
    pub blowup_penalty: f64,
    /// What the obstacles did during step t = 1..=T (all zero without obstacles).
    pub contact: Vec<ContactInfo>,
}

impl Episode {
    /// An episode at its reset state `info`, with room for `steps` control steps.
    pub(crate) fn start(info: &Info, blowup_penalty: f64, steps: usize) -> Self {
        let k = info.actuators;
        let mut e = Self {
            actuators: k,
            time: Vec::with_capacity(steps + 1),
            tip: Vec::with_capacity(steps + 1),
            target: Vec::with_capacity(steps + 1),
            error: Vec::with_capacity(steps + 1),
            acceleration: Vec::with_capacity(steps + 1),
            forces: Vec::with_capacity(k * (steps + 1)),
            actions: Vec::with_capacity(k * steps),
            rewards: Vec::with_capacity(steps),
            terminated: false,
            truncated: false,
            blowup: None,
            blowup_penalty,
            contact: Vec::with_capacity(steps),
        };
        e.push_state(info);
        e
    }

    fn push_state(&mut self, info: &Info) {
        self.time.push(info.time);
        self.tip.push(info.tip);
        self.target.push(info.target);
        self.error.push(info.tip_error);
        self.acceleration.push(info.tip_acceleration);
        self.forces.extend_from_slice(info.forces());
    }

    /// Records control step `action` -> `r`.
    pub(crate) fn push(&mut self, action: &[u8], r: &StepResult) {
        self.actions.extend_from_slice(action);
        self.rewards.push(r.reward);
        self.push_state(&r.info);
        self.terminated = r.terminated;
        self.truncated = r.truncated;
        self.blowup.clone_from(&r.info.blowup);
        self.contact.push(r.info.contact);
    }

    /// The episode cut back to its first `t` control steps (the state before step t + 1), for a
    /// search that replays from there.
    pub(crate) fn truncate(&mut self, t: usize) {
        let k = self.actuators;
        self.time.truncate(t + 1);
        self.tip.truncate(t + 1);
        self.target.truncate(t + 1);
        self.error.truncate(t + 1);
        self.acceleration.truncate(t + 1);
        self.forces.truncate(k * (t + 1));
        self.actions.truncate(k * t);
        self.rewards.truncate(t);
        self.contact.truncate(t);
        self.terminated = false;
        self.truncated = false;
        self.blowup = None;
    }

    /// Control steps T taken.
    pub fn len(&self) -> usize {
        self.rewards.len()
    }

    /// No control step was taken.
    pub fn is_empty(&self) -> bool {
        self.rewards.is_empty()
    }

    /// d0, the tip error at reset (m).
    pub fn initial_error(&self) -> f64 {
        self.error[0]
    }

    /// d_t after control steps t = 1..=T (m).
    pub fn errors(&self) -> &[f64] {
        &self.error[1..]
    }

    /// d_T, the tip error after the last control step (the thesis' measure; d0 without steps).
    pub fn final_error(&self) -> f64 {
        *self.error.last().expect("an episode has its reset state")
    }

    /// The tip after the last control step.
    pub fn final_tip(&self) -> V3 {
        *self.tip.last().expect("an episode has its reset state")
    }

    /// The forces after control step t (t = 0: at reset).
    pub fn forces_at(&self, t: usize) -> &[f64] {
        &self.forces[self.actuators * t..self.actuators * (t + 1)]
    }

    /// The forces after the last control step.
    pub fn final_forces(&self) -> &[f64] {
        self.forces_at(self.len())
    }

    /// The action of control step t = 1..=T.
    pub fn action(&self, t: usize) -> &[u8] {
        &self.actions[self.actuators * (t - 1)..self.actuators * t]
    }

    /// The sum of the env's rewards.
    pub fn episode_return(&self) -> f64 {
        self.rewards.iter().sum()
    }

    /// sqrt(mean of d_t^2 over t = 1..=T) (m): the tracking measure (0 without steps).
    pub fn rms_error(&self) -> f64 {
        let e = self.errors();
        (e.iter().map(|d| d * d).sum::<f64>() / e.len().max(1) as f64).sqrt()
    }

    /// The largest d_t over t = 1..=T (m).
    pub fn max_error(&self) -> f64 {
        self.errors().iter().copied().fold(0.0, f64::max)
    }

    /// The first control step with d_t <= [`NEAR`] (1 mm); None: never.
    pub fn time_to_near(&self) -> Option<usize> {
        self.errors().iter().position(|&d| d <= NEAR).map(|t| t + 1)
    }

    /// The mean of d_t over the control steps that end in the last `seconds` of the episode,
    /// (t_T - seconds, t_T] (m).
    pub fn mean_error_last(&self, seconds: f64) -> f64 {
        let t_end = *self.time.last().expect("an episode has its reset state");
        let tail: Vec<f64> = self.time[1..].iter().zip(self.errors()).filter(|(&t, _)| t > t_end - seconds + 1e-6).map(|(_, &d)| d).collect();
        tail.iter().sum::<f64>() / tail.len() as f64
    }

    /// Simulation steps with some obstacle touched, over the episode.
    pub fn contact_steps(&self) -> u64 {
        self.contact.iter().map(|c| c.steps).sum()
    }

    /// The largest contact force on any obstacle over the episode (N).
    pub fn peak_contact_force(&self) -> f64 {
        self.contact.iter().map(|c| c.force).fold(0.0, f64::max)
    }

    /// A vulnerable obstacle was touched.
    pub fn vulnerable_contact(&self) -> bool {
        self.contact.iter().any(|c| c.vulnerable)
    }

    /// The return the same trajectory earns under `reward` (r_t = f(d_t, d_t-1, d0, a_t); a
    /// blow-up step earns the penalty).
    pub fn return_under(&self, reward: &Reward) -> f64 {
        let d0 = self.initial_error();
        let mut total = 0.0;
        for t in 1..=self.len() {
            if self.terminated && t == self.len() {
                total += self.blowup_penalty;
            } else {
                total += reward.evaluate(self.error[t], self.error[t - 1], d0, self.acceleration[t]).reward;
            }
        }
        total
    }

    /// The episode as CSV, one row per state: `step,time,a1..aK,reward,tip_x,tip_y,tip_z,
    /// target_x,target_y,target_z,tip_error,F1..FK` (SI units; step 0's action and reward empty;
    /// shortest round-trip numbers).
    pub fn to_csv(&self) -> String {
        let k = self.actuators;
        let cols = |p: &str| (1..=k).map(|i| format!("{p}{i}")).collect::<Vec<_>>().join(",");
        let mut s = format!("step,time,{},reward,tip_x,tip_y,tip_z,target_x,target_y,target_z,tip_error,{}\n", cols("a"), cols("F"));
        for t in 0..=self.len() {
            let (a, r) = if t == 0 {
                (vec![""; k].join(","), String::new())
            } else {
                (self.action(t).iter().map(u8::to_string).collect::<Vec<_>>().join(","), self.rewards[t - 1].to_string())
            };
            let f: Vec<String> = self.forces_at(t).iter().map(f64::to_string).collect();
            let (p, g) = (self.tip[t], self.target[t]);
            let _ = writeln!(
                s,
                "{t},{},{a},{r},{},{},{},{},{},{},{},{}",
                self.time[t],
                p[0],
                p[1],
                p[2],
                g[0],
                g[1],
                g[2],
                self.error[t],
                f.join(",")
            );
        }
        s
    }

    /// The episode as JSON lines, one object per state: `{"step", "time", "action", "reward",
    /// "tip", "target", "tip_error", "forces"}` (step 0's action and reward null; non-finite
    /// numbers null).
    pub fn to_jsonl(&self) -> String {
        #[derive(serde::Serialize)]
        struct Line<'a> {
            step: usize,
            time: f64,
            action: Option<&'a [u8]>,
            reward: Option<f64>,
            tip: V3,
            target: V3,
            tip_error: f64,
            forces: &'a [f64],
        }
        let mut s = String::new();
        for t in 0..=self.len() {
            let line = Line {
                step: t,
                time: self.time[t],
                action: (t > 0).then(|| self.action(t)),
                reward: (t > 0).then(|| self.rewards[t - 1]),
                tip: self.tip[t],
                target: self.target[t],
                tip_error: self.error[t],
                forces: self.forces_at(t),
            };
            s += &serde_json::to_string(&line).expect("plain numbers and arrays always serialise");
            s.push('\n');
        }
        s
    }

    /// Writes [`Self::to_csv`], or [`Self::to_jsonl`] when `path` ends in `.jsonl`, through
    /// the project's one write rule ([`crate::io::Output`]: complete or absent).
    pub fn write(&self, path: &str, inputs: &[&str]) -> Result<(), crate::Error> {
        let text = if path.ends_with(".jsonl") { self.to_jsonl() } else { self.to_csv() };
        let mut o = crate::io::Output::create(path, inputs)?;
        std::io::Write::write_all(o.writer(), text.as_bytes()).map_err(|e| o.error(e))?;
        o.commit()
    }
}
