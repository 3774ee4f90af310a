//! Imitation warm start for goal-conditioned reaching, before PPO: hindsight demonstrations,
//! then DAgger (Ross et al. 2011).
//!
//! **Demonstrations.** A ramp plan (actuator j raised for its first k_j control steps, then
//! held) ends at some tip T; relabelled with T as the target, its episode is an exact
//! demonstration of reaching T (the actions are the plan, the target and error entries of each
//! observation are rewritten, the rewards recomputed). k is drawn as the sampled-target pool
//! draws it (k_j ~ U{0..=max_ramp_steps}, never a held-out class with `exclude_heldout`) and
//! replaced by its balanced class representative ([`crate::lattice::balanced`]), so the
//! label is a function of the target. One demonstration costs one episode.
//!
//! **DAgger.** With sampled targets every training target is the tip of a known lattice vector
//! k, so an expert exists: per actuator, move the force toward 0.01 k_j N of its balanced
//! representative ([`crate::lattice::expert`], [`crate::Env::expert_action`]). DAgger rounds:
//!
//! ```text
//! round r: at each step each env plays the expert's action with probability beta^r, else
//! the learner's deterministic (argmax) action (round 0: the expert only)
//! every visited state is labelled with the expert's action; the data set D grows
//! Adam on minibatches drawn from all of D (epochs x the round's new samples):
//!   loss = -mean log pi(a_expert | s) + vf_coef mean (V(s) - G)^2
//! ```
//!
//! G is the discounted return-to-go of the episode the state was in (under the rewards of the
//! action taken), so the value network starts near the learner's own values when PPO takes
//! over. Because the learner acts from round 1 on, D holds the states the learner's own
//! mistakes lead to (a force off by a step, the tip settled beside the target), labelled with
//! the correction: with the tip error in the observation, that is a feedback law, not only an
//! inverse model. Observation statistics are updated with every round's states (as PPO's
//! collector does) and D is normalised with the current ones.

use crate::rl::clip_grad::clip_grad_norm;
use crate::rl::error::RlError;
use crate::rl::ppo::Ppo;
use crate::rl::rng::Rng;
use crate::rl::adam::Adam;
use crate::lattice::{balanced, canonical, Ramps};
use crate::env::{SplitMix64, VecEnv, OBS_NODES};
use crate::env::observation::OBS_TARGET;
use crate::vec3::V3;
use rayon::prelude::*;
use ndarray::{Array2, ArrayView2};
use serde::{Deserialize, Serialize};
use std::io::Write;

/// The `train.imitation:` section (off with `rounds: 0`, the default).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ImitationOptions {
    /// DAgger rounds (0: no warm start).
    pub rounds: usize,
    /// Episodes collected per round (spread over the envs; rounded up to a multiple of them).
    pub episodes_per_round: usize,
    /// Samples drawn from D to train on after each round, per new sample (the cost of a round
    /// does not grow with D).
    pub epochs: usize,
    pub batch_size: usize,
    pub learning_rate: f64,
    /// Weight of the value regression on the returns-to-go.
    pub vf_coef: f64,
    /// The expert acts with probability beta^round (DAgger's mixing; 0: the learner only from
    /// round 1 on).
    pub beta: f64,
    /// Hindsight ramp-plan demonstrations collected before the rounds (0: none).
    pub demonstrations: usize,
    /// Passes over the demonstrations before the first round.
    pub demo_epochs: usize,
    /// Whose lattice vector the DAgger expert moves toward on a sampled target.
    #[serde(skip_serializing_if = "Expert::is_drawn")]
    pub expert: Expert,
    /// Times each sample of an episode's last [`crate::lattice::nudge::WINDOW`] control steps
    /// enters D (1: once, as every other sample): the nudge expert's few late decisions weigh
    /// as much as the ramps before them.
    #[serde(skip_serializing_if = "is_one")]
    pub window_repeats: usize,
    /// Times each sample whose nudge-expert label differs from the encoder's law (a nudge)
    /// enters D (1: as the window's; `expert: nudge` only).
    #[serde(skip_serializing_if = "is_one")]
    pub nudge_repeats: usize,
}

fn is_one(n: &usize) -> bool {
    *n == 1
}

/// The DAgger expert's lattice vector on a sampled target (`train.imitation.expert`).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Expert {
    /// The target's own drawn vector (exact: its plan ends on the target).
    #[default]
    Drawn,
    /// The goal encoder's vector of the target, as on a moving target: the law "step toward
    /// the encoded forces" on every target. Where the encoder's table is coarse (the whole-range
    /// table beyond 0.2 N) the drawn vector is finer than anything the observation holds, and
    /// cloning it was measured to fail (docs/training.md); the encoder's is a function of the
    /// observation. Needs `env.observation.goal_lattice` and no demonstrations (their plans are
    /// the drawn vectors').
    Encoder,
    /// The encoder's vector, corrected late in the episode by the nudge expert's plan with the
    /// env's own simulation ([`crate::lattice::nudge`], [`crate::Env::nudge_expert_action`]): an
    /// expert better than the table, from the state. The same requirements as `encoder`, and
    /// not with `env.residual`.
    Nudge,
}

impl Expert {
    fn is_drawn(&self) -> bool {
        *self == Self::Drawn
    }

    /// The name a config gives it.
    pub fn name(&self) -> &'static str {
        match self {
            Self::Drawn => "drawn",
            Self::Encoder => "encoder",
            Self::Nudge => "nudge",
        }
    }

    /// Whether the expert steps toward the goal encoder's vector (encoder or nudge).
    pub fn uses_encoder(&self) -> bool {
        matches!(self, Self::Encoder | Self::Nudge)
    }
}

impl Default for ImitationOptions {
    fn default() -> Self {
        Self { rounds: 0, episodes_per_round: 64, epochs: 2, batch_size: 256, learning_rate: 1e-3, vf_coef: 0.5, beta: 0.5, demonstrations: 0, demo_epochs: 10, expert: Expert::Drawn, window_repeats: 1, nudge_repeats: 1 }
    }
}

impl ImitationOptions {
    pub fn validate(&self) -> Result<(), RlError> {
        let bad = |f: &str, v: String, allowed: &str| Err(RlError::config(&format!("train.imitation.{f}"), v, allowed));
        if self.rounds > 100_000 {
            return bad("rounds", self.rounds.to_string(), "an integer in 0..=100000");
        }
        if !(1..=1_000_000).contains(&self.episodes_per_round) {
            return bad("episodes_per_round", self.episodes_per_round.to_string(), "an integer in 1..=1000000");
        }
        if !(1..=1000).contains(&self.epochs) {
            return bad("epochs", self.epochs.to_string(), "an integer in 1..=1000");
        }
        // Its forward and backward passes hold batch_size x (widths) activations: 65536 x 128
        // hidden units is ~70 MB a layer.
        if !(1..=65_536).contains(&self.batch_size) {
            return bad("batch_size", self.batch_size.to_string(), "an integer in 1..=65536 (memory: one batch's activations)");
        }
        if !(self.learning_rate.is_finite() && self.learning_rate > 0.0 && self.learning_rate <= 1.0) {
            return bad("learning_rate", self.learning_rate.to_string(), "a number in (0, 1]");
        }
        if self.demonstrations > 10_000_000 {
            return bad("demonstrations", self.demonstrations.to_string(), "an integer in 0..=10000000");
        }
        if !(1..=10_000).contains(&self.demo_epochs) {
            return bad("demo_epochs", self.demo_epochs.to_string(), "an integer in 1..=10000");
        }
        if !(1..=100).contains(&self.window_repeats) {
            return bad("window_repeats", self.window_repeats.to_string(), "an integer in 1..=100");
        }
        if !(1..=1000).contains(&self.nudge_repeats) {
            return bad("nudge_repeats", self.nudge_repeats.to_string(), "an integer in 1..=1000");
        }
        if !(0.0..=1.0).contains(&self.beta) {
            return bad("beta", self.beta.to_string(), "a number in [0, 1]");
        }
        if !(self.vf_coef.is_finite() && self.vf_coef >= 0.0) {
            return bad("vf_coef", self.vf_coef.to_string(), "a finite number >= 0");
        }
        Ok(())
    }
}

/// One round's summary (a row of `imitation.csv`).
#[derive(Clone, Debug, PartialEq)]
pub struct RoundStats {
    pub round: usize,
    pub samples: usize,
    /// Mean final tip error (m) of the round's episodes, under whoever acted.
    pub final_tip_error: f64,
    /// Mean -log pi(a_expert | s) over D after training.
    pub bc_loss: f64,
    /// Fraction of actuator decisions in D where the learner's argmax is the expert's.
    pub agreement: f64,
    pub env_steps: u64,
}

/// The labelled data set D.
#[derive(Clone, Debug, Default, PartialEq)]
pub(crate) struct Dataset {
    pub(crate) obs: Vec<f64>,
    pub(crate) actions: Vec<f64>,
    pub(crate) returns: Vec<f64>,
    pub(crate) obs_dim: usize,
    pub(crate) act_dim: usize,
}

impl Dataset {
    fn len(&self) -> usize {
        self.returns.len()
    }

    /// Back to its first `len` samples (a phase that did not finish leaves nothing in D).
    fn truncate(&mut self, len: usize) {
        self.obs.truncate(len * self.obs_dim);
        self.actions.truncate(len * self.act_dim);
        self.returns.truncate(len);
    }

    fn rows(&self, idx: &[usize], ppo: &Ppo) -> (Array2<f64>, Array2<f64>, Vec<f64>) {
        let mut o = Array2::from_shape_fn((idx.len(), self.obs_dim), |(r, c)| self.obs[idx[r] * self.obs_dim + c]);
        ppo.normalize(&mut o);
        let a = Array2::from_shape_fn((idx.len(), self.act_dim), |(r, c)| self.actions[idx[r] * self.act_dim + c]);
        (o, a, idx.iter().map(|&i| self.returns[i]).collect())
    }
}

/// Where a warm start stands between two of its phases: what `imitation.state` holds besides
/// the learner, so that a stopped warm start resumes to the bits of an uninterrupted one.
/// Phases: each demonstration batch (n envs x one episode; it touches only D), the fit on the
/// demonstrations, each DAgger round (collect, then train). A stop inside a fit or a round
/// goes back to the phase's start (the learner, Adam, the random stream and D as they were).
#[derive(Clone, Debug, PartialEq)]
pub struct WarmStartState {
    /// Demonstration batches collected.
    pub demo_batches: usize,
    /// The fit on the demonstrations is done (and its row is in `imitation.csv`).
    pub demo_fitted: bool,
    /// DAgger rounds done.
    pub rounds_done: usize,
    pub env_steps: u64,
    pub(crate) rng: Rng,
    pub(crate) adam: Adam,
    pub(crate) data: Dataset,
}

impl WarmStartState {
    fn new(ppo: &Ppo, obs_dim: usize, act_dim: usize) -> Self {
        Self {
            demo_batches: 0,
            demo_fitted: false,
            rounds_done: 0,
            env_steps: 0,
            rng: Rng::new(ppo.config.seed ^ 0x4441_4747_4552), // "DAGGER"
            adam: Adam::new(ppo.policy.n_params(), ppo.config.adam_eps),
            data: Dataset { obs_dim, act_dim, ..Default::default() },
        }
    }

    /// Rows of `imitation.csv` after the header that the completed phases wrote.
    pub fn log_rows(&self) -> usize {
        usize::from(self.demo_fitted) + self.rounds_done
    }

    /// What is done, for messages: "412 of 2000 demonstrations", "2 of 6 DAgger rounds".
    pub fn describe(&self, opts: &ImitationOptions, n_envs: usize) -> String {
        if opts.demonstrations > 0 && !self.demo_fitted {
            let done = (self.demo_batches * n_envs).min(opts.demonstrations);
            format!("{done} of {} demonstrations collected, not yet fitted", opts.demonstrations)
        } else {
            format!("{} of {} DAgger rounds done", self.rounds_done, opts.rounds)
        }
    }
}

/// How [`warm_start`] ended.
#[derive(Debug)]
pub enum WarmStart {
    /// Every phase ran; the statistics of the phases this call ran.
    Done(Vec<RoundStats>),
    /// The stop flag ended it: the learner is as it was at the end of the last completed phase,
    /// and the state resumes from there.
    Stopped(Box<WarmStartState>),
}

/// Bytes D reaches with these options (obs, actions, return: f64 each), for the size bound.
pub fn dataset_bytes(opts: &ImitationOptions, n_envs: usize, steps: u64, obs_dim: usize, act_dim: usize) -> u128 {
    // Both are collected in whole batches of n_envs episodes; a round's episode holds its
    // window's samples `window_repeats` times (the few nudges' `nudge_repeats` are not counted).
    let n = n_envs.max(1) as u128;
    let demos = (opts.demonstrations as u128).div_ceil(n) * n;
    let rounds = opts.rounds as u128 * (opts.episodes_per_round as u128).div_ceil(n) * n;
    let (steps, window) = (steps as u128, (steps as u128).min(crate::lattice::nudge::WINDOW as u128));
    let samples = demos * steps + rounds * (steps + (opts.window_repeats.max(1) as u128 - 1) * window);
    samples * (obs_dim + act_dim + 1) as u128 * 8
}

/// Runs the warm start on `env` (sampled targets), training `ppo`'s networks in place; writes one
/// line per phase to `log` (CSV rows under [`LOG_HEADER`], which the caller writes). `resume`
/// continues a stopped warm start (`None`: from the beginning). `on_round` sees the learner
/// after each phase (the trainer saves a checkpoint there); `stop` ends it at the next phase
/// boundary or inside a phase, which is then undone (Ctrl-C: [`WarmStart::Stopped`]).
#[allow(clippy::too_many_arguments)]
pub fn warm_start(
    ppo: &mut Ppo,
    env: &mut VecEnv,
    demo_env: &mut VecEnv,
    demo: &DemoSpec,
    opts: &ImitationOptions,
    resume: Option<WarmStartState>,
    mut log: impl Write,
    stop: &std::sync::atomic::AtomicBool,
    mut on_round: impl FnMut(&Ppo, &RoundStats) -> Result<(), RlError>,
) -> Result<WarmStart, RlError> {
    let stopped = || stop.load(std::sync::atomic::Ordering::SeqCst);
    let n = env.num_envs();
    let act_dim = env.action_len();
    let obs_dim = env.envs()[0].obs_dim();
    let steps = env.envs()[0].max_episode_steps() as usize;
    let gamma = ppo.config.gamma;
    let mut st = resume.unwrap_or_else(|| WarmStartState::new(ppo, obs_dim, act_dim));
    if (st.data.obs_dim, st.data.act_dim) != (obs_dim, act_dim) {
        return Err(RlError::Mismatch(format!(
            "the imitation state holds {} observations and {} actions, the environment has {obs_dim} and {act_dim}",
            st.data.obs_dim, st.data.act_dim
        )));
    }
    let mut out = Vec::with_capacity(opts.rounds);
    let log_err = |e: std::io::Error| RlError::Env(e.to_string());
    if opts.demonstrations > 0 && !st.demo_fitted {
        let batches = opts.demonstrations.div_ceil(demo_env.num_envs());
        while st.demo_batches < batches {
            if stopped() {
                return Ok(WarmStart::Stopped(Box::new(st)));
            }
            st.env_steps += demonstration_batch(demo_env, demo, st.demo_batches, gamma, &mut st.data)?;
            st.demo_batches += 1;
        }
        // The fit: undone if stopped inside it (it changes the learner, Adam and the random
        // stream, not D, which is not copied).
        let (before_ppo, before_adam, before_rng) = (ppo.clone(), st.adam.clone(), st.rng.clone());
        if let Some(norm) = &mut ppo.obs_norm {
            norm.update(st.data.obs.chunks(obs_dim));
        }
        for _ in 0..opts.demo_epochs {
            if stopped() {
                *ppo = before_ppo;
                (st.adam, st.rng) = (before_adam, before_rng);
                return Ok(WarmStart::Stopped(Box::new(st)));
            }
            fit_epoch(ppo, &mut st.adam, &mut st.rng, &st.data, opts);
        }
        let (bc_loss, agreement) = diagnostics(ppo, &st.data);
        let s = RoundStats { round: 0, samples: st.data.len(), final_tip_error: 0.0, bc_loss, agreement, env_steps: st.env_steps };
        writeln!(log, "demonstrations,{},{},0,{},{}", s.samples, s.env_steps, s.bc_loss, s.agreement).and_then(|_| log.flush()).map_err(log_err)?;
        st.demo_fitted = true;
        on_round(ppo, &s)?;
    }
    let per_env = opts.episodes_per_round.div_ceil(n);
    while st.rounds_done < opts.rounds {
        if stopped() {
            return Ok(WarmStart::Stopped(Box::new(st)));
        }
        let round = st.rounds_done;
        // The round's start, restored if it is stopped before its end.
        let (before_ppo, before_rng, before_adam, before_len, before_steps) = (ppo.clone(), st.rng.clone(), st.adam.clone(), st.data.len(), st.env_steps);
        let undo = |ppo: &mut Ppo, mut st: WarmStartState| {
            *ppo = before_ppo.clone();
            (st.rng, st.adam, st.env_steps) = (before_rng.clone(), before_adam.clone(), before_steps);
            st.data.truncate(before_len);
            Ok(WarmStart::Stopped(Box::new(st)))
        };
        // --- collect: per_env whole episodes in every env ---
        let before = st.data.len();
        let (first, _) = env.reset(Some(ppo.config.seed.wrapping_add(1_000_003 * round as u64)));
        let mut obs: Vec<Vec<f64>> = first.iter().map(|o| o.to_vec()).collect();
        let mut traj: Vec<Vec<(Vec<f64>, [u8; 4], f64, bool)>> = vec![Vec::new(); n];
        let mut tip_errors = Vec::new();
        let mut actions = vec![0u8; n * act_dim];
        for _ in 0..per_env * steps {
            if stopped() {
                return undo(ppo, st);
            }
            let experts: Vec<[u8; 4]> = match opts.expert {
                Expert::Drawn => env.envs().iter().map(|e| Ok(e.expert_action())).collect::<Vec<_>>(),
                Expert::Encoder => env.envs().iter().map(|e| Ok(e.encoder_expert_action())).collect(),
                // Each env's lookahead is its own (in parallel; the same bits for any thread count).
                Expert::Nudge => env.envs_mut().par_iter_mut().map(|e| e.nudge_expert_action()).collect(),
            }
            .into_iter()
            .map(|a| a.map_err(|e| RlError::Env(format!("the nudge expert's lookahead: {e}"))).map(|a| a.map(|a| [a[0], a[1], a[2], a[3]])))
            .collect::<Result<Option<_>, _>>()?
            .ok_or_else(|| RlError::Env("the imitation warm start needs env.target.mode: sampled with 4 actuators".into()))?;
            // Which labels are nudges (they differ from the encoder's law).
            let nudged: Vec<bool> = match opts.expert {
                Expert::Nudge => env.envs().iter().zip(&experts).map(|(e, x)| e.encoder_expert_action().is_some_and(|l| l[..4] != x[..])).collect(),
                _ => vec![false; n],
            };
            let beta = opts.beta.powi(round as i32);
            let learner = if round == 0 {
                None
            } else {
                let mut o = Array2::from_shape_fn((n, obs_dim), |(i, j)| obs[i][j]);
                ppo.normalize(&mut o);
                Some(ppo.policy.act(o.view(), None).actions)
            };
            for (i, e) in experts.iter().enumerate() {
                let expert_acts = learner.is_none() || st.rng.uniform() < beta;
                for j in 0..act_dim {
                    actions[i * act_dim + j] = match &learner {
                        Some(l) if !expert_acts => l[[i, j]] as u8,
                        _ => e[j],
                    };
                }
            }
            let res = env.step(&actions)?;
            st.env_steps += n as u64;
            for (i, r) in res.iter().enumerate() {
                traj[i].push((std::mem::replace(&mut obs[i], r.obs.to_vec()), experts[i], r.reward, nudged[i]));
                if r.terminated || r.truncated {
                    tip_errors.push(r.info.tip_error);
                    // Returns-to-go of the finished episode, then into D.
                    let rets = returns_to_go(traj[i].iter().map(|s| s.2), gamma);
                    let window = traj[i].len().saturating_sub(crate::lattice::nudge::WINDOW);
                    for (t, ((o, a, _, nudge), g)) in traj[i].drain(..).zip(rets).enumerate() {
                        let repeats = if nudge { opts.nudge_repeats.max(opts.window_repeats) } else if t >= window { opts.window_repeats } else { 1 };
                        for _ in 0..repeats {
                            st.data.obs.extend_from_slice(&o);
                            st.data.actions.extend(a[..act_dim].iter().map(|&x| f64::from(x)));
                            st.data.returns.push(g);
                        }
                    }
                }
            }
        }
        if let Some(norm) = &mut ppo.obs_norm {
            norm.update(st.data.obs[before * obs_dim..].chunks(obs_dim));
        }
        // --- train on D: `epochs` x (new samples) draws from all of D, so a round costs the same
        // however large D has grown ---
        let draws = opts.epochs * (st.data.len() - before);
        for b in 0..draws.div_ceil(opts.batch_size) {
            if b % 64 == 0 && stopped() {
                return undo(ppo, st);
            }
            let idx: Vec<usize> = (0..opts.batch_size).map(|_| st.rng.below(st.data.len() as u64) as usize).collect();
            step(ppo, &mut st.adam, &st.data, &idx, opts);
        }
        let (bc_loss, agreement) = diagnostics(ppo, &st.data);
        let s = RoundStats {
            round,
            samples: st.data.len(),
            final_tip_error: tip_errors.iter().sum::<f64>() / tip_errors.len().max(1) as f64,
            bc_loss,
            agreement,
            env_steps: st.env_steps,
        };
        writeln!(log, "{},{},{},{},{},{}", s.round, s.samples, s.env_steps, s.final_tip_error, s.bc_loss, s.agreement)
            .and_then(|_| log.flush())
            .map_err(log_err)?;
        if !s.bc_loss.is_finite() {
            return Err(RlError::NonFinite { update: round as u64, quantity: "imitation loss".into(), kept: "no checkpoint was written".into() });
        }
        st.rounds_done += 1;
        on_round(ppo, &s)?;
        out.push(s);
    }
    Ok(WarmStart::Done(out))
}

/// The header of `imitation.csv`.
pub const LOG_HEADER: &str = "round,samples,env_steps,final_tip_error,bc_loss,agreement";

/// G_t = r_t + gamma G_(t+1) over one episode's rewards (G after the last step is 0).
fn returns_to_go(rewards: impl DoubleEndedIterator<Item = f64> + ExactSizeIterator, gamma: f64) -> Vec<f64> {
    let mut rets = vec![0.0; rewards.len()];
    let mut g = 0.0;
    for (t, r) in rewards.enumerate().rev() {
        g = r + gamma * g;
        rets[t] = g;
    }
    rets
}

/// One pass of minibatch Adam over D.
fn fit_epoch(ppo: &mut Ppo, adam: &mut Adam, rng: &mut Rng, data: &Dataset, opts: &ImitationOptions) {
    let perm = rng.permutation(data.len());
    for idx in perm.chunks(opts.batch_size) {
        step(ppo, adam, data, idx, opts);
    }
}

/// One Adam step on the minibatch `idx` of D.
fn step(ppo: &mut Ppo, adam: &mut Adam, data: &Dataset, idx: &[usize], opts: &ImitationOptions) {
    let (o, a, g) = data.rows(idx, ppo);
    let (_, mut grad) = bc_loss_and_grad(ppo, o.view(), a.view(), &g, opts.vf_coef);
    clip_grad_norm(&mut grad, ppo.config.max_grad_norm);
    adam.step(&mut ppo.policy.params, &grad, opts.learning_rate);
}

/// Mean -log pi(a_expert | s) over D and the fraction of actuator decisions where the argmax
/// is the expert's.
fn diagnostics(ppo: &Ppo, data: &Dataset) -> (f64, f64) {
    let (mut loss, mut agree) = (0.0, 0usize);
    for idx in (0..data.len()).collect::<Vec<_>>().chunks(4096) {
        let (o, a, g) = data.rows(idx, ppo);
        loss += bc_loss_and_grad(ppo, o.view(), a.view(), &g, 0.0).0 * idx.len() as f64;
        let mode = ppo.policy.act(o.view(), None).actions;
        agree += mode.iter().zip(a.iter()).filter(|(x, y)| x == y).count();
    }
    (loss / data.len().max(1) as f64, agree as f64 / (data.len() * data.act_dim).max(1) as f64)
}

/// Where the demonstrations' lattice vectors come from (the sampled-target pool's protocol).
#[derive(Clone, Debug)]
pub struct DemoSpec {
    pub max_ramp_steps: u64,
    pub seed: u64,
    /// Lattice classes never demonstrated (the held-out set's, with `exclude_heldout`).
    pub banned: std::collections::BTreeSet<Ramps>,
}

/// Plays batch `batch` of the balanced ramp plans (one episode in each env of `env`: plans
/// batch n .. batch n + n - 1; any target, every observation is relabelled) and appends them to
/// D; returns the env steps taken. A batch depends on its index only, so a stopped collection
/// resumes at the next batch.
fn demonstration_batch(env: &mut VecEnv, spec: &DemoSpec, batch: usize, gamma: f64, data: &mut Dataset) -> Result<u64, RlError> {
    let n = env.num_envs();
    let steps = env.envs()[0].max_episode_steps() as usize;
    let error_at = env.envs()[0].error_offset();
    let goal_at = env.envs()[0].goal_offset();
    let miss_at = env.envs()[0].miss_offset();
    let reward = env.envs()[0].reward().clone();
    let tip_at = 3 * (OBS_NODES - 1);
    let mut env_steps = 0;
    let mut actions = vec![0u8; n * data.act_dim];
    {
        let ks: Vec<Ramps> = (0..n)
            .map(|i| {
                let idx = (batch * n + i) as u64;
                (0..1000u64)
                    .map(|attempt| {
                        let mut r = SplitMix64::stream(spec.seed ^ 0x44454D4F, idx + (attempt << 40)); // "DEMO"
                        balanced(&std::array::from_fn(|_| r.below(spec.max_ramp_steps + 1) as u32))
                    })
                    .find(|k| !spec.banned.contains(&canonical(k)))
                    .unwrap_or([0; 4])
            })
            .collect();
        let (first, _) = env.reset(Some(batch as u64));
        let mut obs: Vec<Vec<f64>> = first.iter().map(|o| o.to_vec()).collect();
        // The forces of each env's current observation (zero at reset).
        let mut forces: Vec<[f64; 4]> = vec![[0.0; 4]; n];
        // Per env: (observation before the step and its forces, action, tip and |a_tip| after it).
        let mut traj: Vec<Vec<(Vec<f64>, [f64; 4], [u8; 4], V3, f64)>> = vec![Vec::with_capacity(steps); n];
        let mut ok = vec![true; n];
        for t in 0..steps {
            for (i, k) in ks.iter().enumerate() {
                for j in 0..data.act_dim {
                    actions[i * data.act_dim + j] = u8::from((t as u32) < k[j]);
                }
            }
            let res = env.step(&actions)?;
            env_steps += n as u64;
            for (i, r) in res.iter().enumerate() {
                let a: [u8; 4] = std::array::from_fn(|j| actions[i * data.act_dim + j]);
                let f = std::mem::replace(&mut forces[i], std::array::from_fn(|j| r.info.forces[j]));
                traj[i].push((std::mem::replace(&mut obs[i], r.obs.to_vec()), f, a, r.info.tip, r.info.tip_acceleration));
                ok[i] &= !r.terminated;
            }
        }
        for (_, tr) in traj.into_iter().enumerate().filter(|(i, _)| ok[*i]) {
            let goal = tr.last().map(|s| s.3).unwrap_or([0.0; 3]);
            let d0 = crate::vec3::norm(crate::vec3::sub(goal, [tr[0].0[tip_at], tr[0].0[tip_at + 1], tr[0].0[tip_at + 2]]));
            let mut rewards = Vec::with_capacity(tr.len());
            let mut d_prev = d0;
            for (_, _, _, tip, acc) in &tr {
                let d = crate::vec3::norm(crate::vec3::sub(goal, *tip));
                rewards.push(reward.evaluate(d, d_prev, d0, *acc).reward);
                d_prev = d;
            }
            let rets = returns_to_go(rewards.into_iter(), gamma);
            let encoding_of = |f: &[f64; 4]| env.envs()[0].goal_encoding(goal, f);
            let miss = env.envs()[0].goal_miss(goal);
            for ((mut o, f, a, _, _), g) in tr.into_iter().zip(rets) {
                o[OBS_TARGET..OBS_TARGET + 3].copy_from_slice(&goal);
                if let Some(e) = error_at {
                    for k in 0..3 {
                        o[e + k] = goal[k] - o[tip_at + k];
                    }
                }
                if let (Some(at), Some(enc)) = (goal_at, encoding_of(&f)) {
                    let m = data.act_dim;
                    o[at..at + m].copy_from_slice(&enc[..m]);
                }
                if let (Some(at), Some(miss)) = (miss_at, miss) {
                    o[at..at + 3].copy_from_slice(&miss);
                }
                data.obs.extend_from_slice(&o);
                data.actions.extend(a[..data.act_dim].iter().map(|&x| f64::from(x)));
                data.returns.push(g);
            }
        }
    }
    Ok(env_steps)
}

/// -mean log pi(a | s) + vf_coef mean (V(s) - G)^2 and its gradient (the policy's behaviour
/// cloning loss; `vf_coef` 0 leaves the value network alone).
pub fn bc_loss_and_grad(ppo: &Ppo, obs: ArrayView2<f64>, actions: ArrayView2<f64>, returns: &[f64], vf_coef: f64) -> (f64, Vec<f64>) {
    let b = returns.len() as f64;
    let ev = ppo.policy.evaluate(obs, actions);
    let loss = -ev.log_prob.sum() / b;
    let d_log_prob = vec![-1.0 / b; returns.len()];
    let d_value: Vec<f64> = ev.values.iter().zip(returns).map(|(v, g)| vf_coef * 2.0 * (v - g) / b).collect();
    let d_entropy = vec![0.0; returns.len()];
    let mut grad = vec![0.0; ppo.policy.n_params()];
    ppo.policy.backward(&ev, actions, &d_log_prob, &d_value, &d_entropy, &mut grad);
    (loss, grad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::ActionSpace;

    /// A relabelled demonstration is what the env itself observes with that target: replaying
    /// its actions on an env whose fixed target is the demonstration's end tip gives the same
    /// observations, bit for bit (target, error vector and goal encoding included).
    #[test]
    fn relabelled_demonstrations_equal_the_env_observations_of_their_target() {
        let mut cfg = crate::config::Config::thesis();
        let o = &mut cfg.env.observation;
        (o.forces, o.time, o.error, o.goal_lattice) = (true, true, true, true);
        let mut venv = VecEnv::new(&cfg, 1).unwrap();
        let spec = DemoSpec { max_ramp_steps: 8, seed: 5, banned: Default::default() };
        let obs_dim = venv.envs()[0].obs_dim();
        let mut data = Dataset { obs_dim, act_dim: 4, ..Default::default() };
        demonstration_batch(&mut venv, &spec, 0, 0.99, &mut data).unwrap();
        let steps = venv.envs()[0].max_episode_steps() as usize;
        assert_eq!(data.len(), steps);
        let goal: V3 = std::array::from_fn(|j| data.obs[OBS_TARGET + j]);
        let mut fixed = cfg.clone();
        fixed.env.target.position = goal;
        let mut env = crate::env::Env::new(&fixed).unwrap();
        let (mut o, _) = env.reset(Some(0));
        for t in 0..steps {
            let row = &data.obs[t * obs_dim..(t + 1) * obs_dim];
            let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
            assert_eq!(bits(&o), bits(row), "step {t}");
            let a: Vec<u8> = data.actions[t * 4..t * 4 + 4].iter().map(|&x| x as u8).collect();
            o = env.step(&a).unwrap().obs;
        }
        assert!(env.goal_offset().is_some());
    }

    /// The gradient of the behaviour-cloning loss matches central differences.
    /// `window_repeats` and `nudge_repeats` default to 1, are refused outside their ranges
    /// naming the field, and are not written to a config at 1 (checkpoints keep their bytes).
    #[test]
    fn window_and_nudge_repeats_are_checked_and_written_only_when_set() {
        let o = ImitationOptions::default();
        assert_eq!((o.window_repeats, o.nudge_repeats), (1, 1));
        assert!(o.validate().is_ok());
        for (w, r, field) in [(0, 1, "window_repeats"), (101, 1, "window_repeats"), (1, 0, "nudge_repeats"), (1, 1001, "nudge_repeats")] {
            let e = ImitationOptions { window_repeats: w, nudge_repeats: r, ..o.clone() }.validate().unwrap_err().to_string();
            assert!(e.contains(&format!("train.imitation.{field}")), "{e}");
        }
        assert!(!serde_norway::to_string(&o).unwrap().contains("repeats"));
        let set = ImitationOptions { window_repeats: 4, nudge_repeats: 20, ..o };
        let yaml = serde_norway::to_string(&set).unwrap();
        assert!(yaml.contains("window_repeats: 4") && yaml.contains("nudge_repeats: 20"), "{yaml}");
    }

    /// The size bound's count: whole batches of n_envs episodes of `steps` samples, plus the
    /// window's extra copies in a round's episode.
    #[test]
    fn dataset_bytes_counts_whole_batches_and_the_window_copies() {
        let row = (55 + 4 + 1) * 8;
        let o = ImitationOptions { demonstrations: 10, rounds: 3, episodes_per_round: 20, ..Default::default() };
        // 10 -> 16 demonstration episodes, 20 -> 24 a round (batches of 8).
        assert_eq!(dataset_bytes(&o, 8, 60, 55, 4), (16 + 3 * 24) * 60 * row);
        let w = ImitationOptions { window_repeats: 4, ..o };
        assert_eq!(dataset_bytes(&w, 8, 60, 55, 4), (16 * 60 + 3 * 24 * (60 + 3 * 10)) * row);
    }

    #[test]
    fn bc_gradient_matches_finite_differences() {
        let cfg = crate::rl::PpoConfig { policy_net: vec![5], value_net: vec![4], ..Default::default() };
        let mut ppo = Ppo::new(cfg, 3, ActionSpace::MultiDiscrete(vec![3, 3])).unwrap();
        let obs = Array2::from_shape_fn((4, 3), |(i, j)| ((i * 3 + j) as f64 * 0.37).sin());
        let act = Array2::from_shape_fn((4, 2), |(i, j)| ((i + 2 * j) % 3) as f64);
        let g = [0.5, -1.0, 0.2, 2.0];
        let (_, grad) = bc_loss_and_grad(&ppo, obs.view(), act.view(), &g, 0.7);
        let loss = |p: &Ppo| {
            let ev = p.policy.evaluate(obs.view(), act.view());
            -ev.log_prob.sum() / 4.0 + 0.7 * ev.values.iter().zip(&g).map(|(v, r)| (v - r) * (v - r)).sum::<f64>() / 4.0
        };
        for k in (0..ppo.policy.n_params()).step_by(3) {
            let p0 = ppo.policy.params[k];
            ppo.policy.params[k] = p0 + 1e-6;
            let up = loss(&ppo);
            ppo.policy.params[k] = p0 - 1e-6;
            let down = loss(&ppo);
            ppo.policy.params[k] = p0;
            let fd = (up - down) / 2e-6;
            assert!((fd - grad[k]).abs() < 1e-6 * (1.0 + fd.abs()), "param {k}: {fd} vs {}", grad[k]);
        }
    }
}
