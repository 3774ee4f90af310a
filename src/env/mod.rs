//! The thesis MDP as a reinforcement-learning environment with Gymnasium semantics
//! (docs/model.md, "The environment").
//!
//! - Control step: the action is held for `actuation.steps_per_control` simulation steps
//!   (thesis: 1000 x 1.6667e-4 s = 0.16667 s); an episode is `env.max_episode_steps` control
//!   steps (thesis: 60 = 10 s), after which it is `truncated`. No gravity.
//! - Action: `MultiDiscrete([3, 3, 3, 3])`, per actuator 0 = keep, 1 = increase, 2 = decrease,
//!   i.e. the command u = 0, +1, -1 of F <- clamp(F + u 1e-5 N, 0, 0.6 N) per simulation step
//!   ([`spaces`]). A whole control step of increase adds 0.01 N.
//! - Observation: 40 values, 11 node positions, target, tip speed, tip direction; optionally the
//!   forces and the time (`env.observation`, not in the thesis) ([`observation`]).
//! - Reward: thesis eq. 4.1, 4.2 or 4.3 by `env.reward.scenario` ([`reward`]).
//! - A blow-up (non-finite state, or a node farther than 10 L from the base) ends the episode:
//!   `terminated = true`, reward = `env.reward.blowup_penalty` (-500), `info.blowup` = the reason.
//! - Target: fixed, drawn at reset from reachable tips, or moving along a path through them
//!   ([`target`]).
//!
//! ```
//! use softrod::{Config, env::Env};
//! let mut env = Env::new(&Config::thesis()).unwrap();
//! let (obs, info) = env.reset(Some(0));
//! assert_eq!(obs.len(), 40);
//! assert!((info.tip_error - 0.06305).abs() < 1e-5); // rest tip [0, 0, 0.1] to [0.0592, 0, 0.0783]
//! let r = env.step(&[0, 0, 1, 0]).unwrap(); // raise F3 for one control step
//! assert!((r.info.forces()[2] - 0.01).abs() < 1e-12);
//! assert!(r.reward < 0.0 && !r.terminated && !r.truncated);
//! ```
#![warn(missing_docs)]

pub use crate::config::env as config;
pub mod error;
pub mod info;
pub mod observation;
pub mod obstacles;
pub use crate::config::randomization;
pub mod reward;
pub use crate::rng;
pub mod spaces;
pub mod target;
pub mod vec_env;

pub use config::{EnvConfig, ObservationConfig, RewardConfig, TargetConfig, TargetMode};
pub use error::StepError;
pub use info::{Info, StepResult};
pub use observation::{node_indices, Observation, OBS_DIM, OBS_MAX, OBS_NODES};
pub use randomization::{DomainRandomization, ModelFactors};
pub use reward::{Reward, RewardScenario, RewardTerms};
pub use rng::SplitMix64;
pub use spaces::{ActionError, BoxSpace, MultiDiscrete};
pub use target::{PathPool, PathSpec, TargetPath, TargetPool, TargetSource};
pub use vec_env::{AutoReset, VecEnv};

use crate::actuation::MAX_ACTUATORS;
use crate::lattice;
use crate::config::Config;
use crate::error::ConfigError;
use crate::sim::{Simulation, BLOWUP_LENGTHS};
use crate::vec3::{norm, sub, V3};
use std::sync::Arc;

/// One environment: a simulation, its initial snapshot, the target and the episode bookkeeping.
#[derive(Clone, Debug)]
pub struct Env {
    /// The state every episode starts from; reset copies it back (no rebuild).
    initial: Simulation,
    sim: Simulation,
    reward: Reward,
    max_episode_steps: u64,
    nodes: [usize; OBS_NODES],
    extras: observation::Extras,
    /// The goal encoder (`env.observation.goal_lattice`) and its encoding of the current target.
    goal: Option<GoalEncoding>,
    targets: TargetSource,
    rng: SplitMix64,
    action_space: MultiDiscrete,
    observation_space: BoxSpace,
    // --- the episode ---
    target: V3,
    /// The pool point of a sampled target (for [`Env::expert_action`]).
    pool_index: Option<usize>,
    /// The path of a moving target.
    path: Option<Arc<target::TargetPath>>,
    /// d0: tip error at reset.
    initial_distance: f64,
    /// d after the last control step (d_prev of the next).
    distance: f64,
    episode_step: u64,
    /// The last observation returned.
    obs: Observation,
    needs_reset: bool,
    /// `env.residual`: action 0 plays the goal encoder's expert.
    residual: bool,
    /// The nudge expert of this episode's fixed target ([`Env::nudge_expert_action`]), made on
    /// its first use.
    nudge: Option<lattice::nudge::NudgeExpert>,
    // --- domain randomisation (absent: the nominal model, no noise, no draws) ---
    randomization: Option<Randomized>,
    // --- the obstacle task (`env.obstacles`; off: no draws, nothing observed, no penalties) ---
    task: Arc<config::ObstacleTaskConfig>,
    obstacle_rng: SplitMix64,
    /// The last control step's contact summary.
    contact: obstacles::ContactInfo,
}

/// The goal encoder and its lattice vector for the target it last encoded (re-encoded when the
/// target moves).
#[derive(Clone, Copy, Debug)]
struct GoalEncoding {
    encoder: &'static lattice::GoalEncoder,
    /// The point last encoded: the target, or with a lead its extrapolation ([`lattice::lead`]).
    target: V3,
    k: lattice::Ramps,
    /// `env.observation.goal_lead` (control steps).
    lead: u32,
    /// The target of the last observation this episode (the lead's velocity estimate).
    previous: Option<V3>,
    /// The tip the encoder's table predicts for `k` (`goal_miss`).
    predicted: V3,
}

/// The forces 0.01 N k_i of a lattice vector (zeros past its 4 actuators).
fn lattice_forces(k: &lattice::Ramps) -> [f64; MAX_ACTUATORS] {
    std::array::from_fn(|i| k.get(i).map_or(0.0, |&k| lattice::STEP_N * f64::from(k)))
}

/// What an environment with a `domain_randomization` section keeps: the nominal config, the
/// stream of model draws and the noise stream, and the model of the current episode.
#[derive(Clone, Debug)]
struct Randomized {
    nominal: Arc<Config>,
    section: DomainRandomization,
    models: SplitMix64,
    noise: SplitMix64,
    model: ModelFactors,
}

impl Env {
    /// The environment a config describes (validated first). Call [`Env::reset`] before stepping.
    /// With `env.target.mode: sampled` the environment gets its own target pool.
    /// Clones share the pool.
    pub fn new(cfg: &Config) -> Result<Self, ConfigError> {
        let initial = Simulation::new(cfg)?;
        let e = &cfg.env;
        let reward = Reward::from_config(&e.reward)
            .ok_or_else(|| ConfigError::new("env.reward.scenario", e.reward.scenario, "1, 2 or 3"))?;
        let targets = match e.target.mode {
            TargetMode::Fixed => TargetSource::Fixed(e.target.position),
            TargetMode::Sampled => TargetSource::Sampled(Arc::new(Self::target_pool(cfg, &initial))),
            TargetMode::Path => TargetSource::Paths(Arc::new(Self::path_pool(cfg, &initial))),
        };
        let count = initial.actuation.count();
        let o = &e.observation;
        let goal = match o.goal_lattice {
            false => None,
            true => {
                let encoder = match &o.goal_table {
                    None => lattice::GoalEncoder::shared().map_err(|e| ConfigError::new("env.observation.goal_lattice", true, e))?,
                    Some(t) => lattice::GoalEncoder::for_table(Some(t)).map_err(|e| ConfigError::new("env.observation.goal_table", t, e))?,
                };
                Some(GoalEncoding { encoder, target: [f64::NAN; 3], k: [0; 4], lead: o.goal_lead, previous: None, predicted: [0.0; 3] })
            }
        };
        let extras = observation::Extras {
            forces: if o.forces { count } else { 0 },
            time: o.time,
            error: o.error,
            goal: if o.goal_lattice { count } else { 0 },
            miss: o.goal_miss,
            obstacles: e.obstacles.observe,
        };
        Ok(Self {
            sim: initial.clone(),
            reward,
            max_episode_steps: e.max_episode_steps,
            nodes: node_indices(initial.rod.n),
            extras,
            goal,
            targets,
            rng: SplitMix64::new(0),
            action_space: MultiDiscrete::thesis(count),
            observation_space: BoxSpace::with_extras(cfg.rod.start, BLOWUP_LENGTHS * cfg.rod.length, extras),
            target: e.target.position,
            pool_index: None,
            path: None,
            initial_distance: 0.0,
            distance: 0.0,
            episode_step: 0,
            obs: Observation::zeros(extras.len()),
            needs_reset: true,
            residual: cfg.env.residual,
            nudge: None,
            randomization: cfg.domain_randomization.clone().map(|section| Randomized {
                nominal: Arc::new(cfg.clone()),
                models: DomainRandomization::stream(0),
                noise: SplitMix64::stream(0, 1),
                model: ModelFactors::NOMINAL,
                section,
            }),
            task: Arc::new(e.obstacles.clone()),
            obstacle_rng: SplitMix64::stream(e.obstacles.seed, 2),
            contact: obstacles::ContactInfo::default(),
            initial,
        })
    }

    /// The pool a sampled-target config describes.
    pub(crate) fn target_pool(cfg: &Config, initial: &Simulation) -> TargetPool {
        let t = &cfg.env.target;
        let pool = TargetPool::new(initial, t.pool_size, cfg.env.max_episode_steps, t.max_ramp_steps, t.pool_seed).with_idle_probability(t.idle_probability);
        if t.exclude_heldout {
            pool.excluding(lattice::heldout::heldout_classes())
        } else {
            pool
        }
    }

    /// The path pool a moving-target config describes.
    pub(crate) fn path_pool(cfg: &Config, initial: &Simulation) -> PathPool {
        let t = &cfg.env.target;
        let spec = PathSpec { waypoints: t.path_waypoints, step: t.path_step, max_ramp_steps: t.max_ramp_steps, speed: t.path_speed, seed: t.path_seed };
        let pool = PathPool::new(initial, t.path_pool_size, cfg.env.max_episode_steps, spec);
        if t.exclude_heldout {
            pool.excluding(lattice::heldout::heldout_classes())
        } else {
            pool
        }
    }

    /// Offset of the error vector target - tip in the observation (when observed).
    pub fn error_offset(&self) -> Option<usize> {
        self.extras.error.then(|| self.extras.error_offset())
    }

    /// Offset of the goal encoding in the observation (when observed).
    pub fn goal_offset(&self) -> Option<usize> {
        (self.extras.goal > 0).then(|| self.extras.goal_offset())
    }

    /// The goal encoding a target and the actuator `forces` (N) give (when observed):
    /// (0.01 N k_i - F_i) / F_max per actuator, k = the encoder's lattice vector for `target`.
    /// What [`Env::reset`] and [`Env::step`] write at [`Env::goal_offset`]; demonstrations that
    /// relabel their target rewrite it with this.
    pub fn goal_encoding(&self, target: V3, forces: &[f64]) -> Option<[f64; MAX_ACTUATORS]> {
        let g = self.goal.as_ref()?;
        let goal = lattice_forces(&g.encoder.ramps(target));
        Some(observation::goal_values(self.extras.goal, &goal, forces, self.sim.actuation.max_force))
    }

    /// The encoder's miss for a fixed `target` (when observed, `goal_miss`): target - the tip its
    /// table predicts for the vector it encodes. Demonstrations that relabel their target
    /// rewrite [`Env::miss_offset`] with this.
    pub fn goal_miss(&self, target: V3) -> Option<V3> {
        let g = self.goal.as_ref().filter(|_| self.extras.miss)?;
        Some(sub(target, g.encoder.encode(target).1))
    }

    /// Offset of the encoder's miss vector in the observation (when observed).
    pub fn miss_offset(&self) -> Option<usize> {
        self.extras.miss.then(|| self.extras.miss_offset())
    }

    /// The pool point of the current episode's target (sampled targets).
    pub fn pool_index(&self) -> Option<usize> {
        self.pool_index
    }

    /// Replaces where the targets come from (for evaluation on a given target or path); the
    /// next reset draws from it.
    pub fn set_targets(&mut self, targets: TargetSource) {
        self.targets = targets;
        self.needs_reset = true;
    }

    /// The action of the lattice expert ([`lattice::expert`]) on the current target: toward a
    /// sampled target's lattice vector, else (goal encoding observed) the encoder's vector of
    /// the target, aimed ahead by `goal_lead` (the encoding the last observation holds); None otherwise
    /// and for actuator counts other than 4.
    pub fn expert_action(&self) -> Option<[u8; MAX_ACTUATORS]> {
        let drawn = match (&self.targets, self.pool_index) {
            (TargetSource::Sampled(pool), Some(i)) => pool.lattice_vector(i),
            _ => None,
        };
        // The encoding of the last observation: of its aim (the target, or its lead).
        let encoder = self.goal.filter(|_| self.extras.goal == 4).map(|g| (g.encoder, g.target, g.k));
        let aim = self.goal.map(|g| g.target).unwrap_or(self.target);
        let k = lattice::expert::ramps(drawn, encoder, aim)?;
        let a = &self.sim.actuation;
        Some(lattice::expert::action(a.forces(), self.sim.force_step_per_control(), &k))
    }

    /// [`Self::expert_action`] toward the goal encoder's vector of the aim even on a sampled
    /// target (`train.imitation.expert: encoder`); None without the goal encoding.
    /// With `env.residual` that is action 0 on every actuator (the residual's "follow").
    pub fn encoder_expert_action(&self) -> Option<[u8; MAX_ACTUATORS]> {
        let law = self.encoder_law()?;
        Some(if self.residual { [0; MAX_ACTUATORS] } else { law })
    }

    /// The nudge expert's action (`train.imitation.expert: nudge`, [`lattice::nudge`]): on a
    /// fixed target the encoder's vector, switched late in the episode to the neighbouring class
    /// a lookahead with this env's own simulation picks; on a moving target the encoder's
    /// expert. None without the goal encoding, under `env.residual` and for actuator counts
    /// other than 4; an error when a lookahead rollout blows up.
    pub fn nudge_expert_action(&mut self) -> Result<Option<[u8; MAX_ACTUATORS]>, crate::Error> {
        let Some(g) = self.goal.filter(|_| self.extras.goal == 4 && !self.residual && self.sim.actuation.count() == 4) else { return Ok(None) };
        if self.path.is_some() {
            return Ok(self.encoder_law());
        }
        let steps = self.max_episode_steps as usize;
        let expert = self.nudge.get_or_insert_with(|| lattice::nudge::NudgeExpert::new(lattice::nudge::NudgeRule::for_episode(steps), g.k));
        let k = expert.class_at(&self.sim, self.episode_step as usize, steps, self.target)?;
        let a = &self.sim.actuation;
        Ok(Some(lattice::expert::action(a.forces(), self.sim.force_step_per_control(), &k)))
    }

    /// The goal encoder's expert on the current forces (thesis action codes).
    fn encoder_law(&self) -> Option<[u8; MAX_ACTUATORS]> {
        let g = self.goal.filter(|_| self.extras.goal == 4)?;
        let a = &self.sim.actuation;
        Some(lattice::expert::action(a.forces(), self.sim.force_step_per_control(), &g.k))
    }

    /// Seeds the target generator without resetting.
    pub(crate) fn seed(&mut self, seed: u64) {
        self.rng = SplitMix64::new(seed);
        self.obstacle_rng = SplitMix64::stream(seed ^ self.task.seed, 2);
        if let Some(r) = &mut self.randomization {
            r.models = DomainRandomization::stream(seed);
            r.noise = SplitMix64::stream(seed, 1);
        }
    }

    /// Starts an episode: copies the initial state back and picks the target (with `seed`, the
    /// generator is reseeded first; without, it continues). Returns the first observation and
    /// the info (tip error d0, zero forces, time 0).
    pub fn reset(&mut self, seed: Option<u64>) -> (Observation, Info) {
        if let Some(s) = seed {
            self.seed(s);
        }
        self.sim = match &mut self.randomization {
            None => self.initial.clone(),
            Some(r) => {
                r.model = r.section.draw(&mut r.models);
                // Valid: the section's validation checked the config at both ends of every range.
                Simulation::new(&randomization::apply(&r.nominal, &r.model)).expect("a randomised model inside the validated ranges")
            }
        };
        let drawn = self.targets.draw(&mut self.rng);
        self.target = drawn.position;
        self.pool_index = drawn.pool_index;
        self.path = drawn.path;
        obstacles::draw(&self.task, &mut self.obstacle_rng, &mut self.sim, self.target);
        self.contact = obstacles::ContactInfo::default();
        self.initial_distance = norm(sub(self.target, self.sim.tip()));
        self.distance = self.initial_distance;
        self.episode_step = 0;
        self.needs_reset = false;
        self.nudge = None;
        if let Some(g) = &mut self.goal {
            g.previous = None;
        }
        self.observe();
        (self.obs, self.info(self.distance, false, None))
    }

    /// Planning on one episode of the obstacle task: resets with `seed` and makes the obstacles
    /// drawn for it part of the initial state, with no more draws, so every later reset
    /// (whatever its seed) starts that episode again; the reward keeps its contact terms. For
    /// searches that replay one episode many times ([`crate::control::optimum::search_env`]).
    /// Refused (the env unchanged) where a reset draws more than obstacles: a target that is not
    /// fixed, or a randomised model.
    pub fn fix_obstacles(&mut self, seed: u64) -> Result<(), String> {
        if !matches!(self.targets, TargetSource::Fixed(_)) {
            return Err("fix_obstacles needs env.target.mode: fixed (the target is drawn per episode)".into());
        }
        if self.randomization.is_some() {
            return Err("fix_obstacles needs the nominal model (domain_randomization draws a model per episode)".into());
        }
        self.reset(Some(seed));
        self.initial = self.sim.clone();
        let mut task = (*self.task).clone();
        task.count = [0, 0];
        self.task = Arc::new(task);
        self.reset(Some(seed));
        Ok(())
    }

    /// One control step: holds `action` for `steps_per_control` simulation steps, then observes
    /// and rewards. On a blow-up: `terminated`, the penalty, `info.blowup` set, and the
    /// observation is the last finite one (the one before this step); `info` describes the
    /// state as it blew up. Errors (state unchanged): an action outside the space, or an episode
    /// that has ended.
    pub fn step(&mut self, action: &[u8]) -> Result<StepResult, StepError> {
        if self.needs_reset {
            return Err(StepError::NeedsReset);
        }
        self.action_space.check(action)?;
        let count = action.len();
        let mut u = [0i8; MAX_ACTUATORS];
        spaces::decode(action, &mut u[..count])?;
        if self.residual {
            // Action 0 follows the expert (the config check guarantees the goal encoding).
            let law = self.encoder_law().unwrap_or([0; MAX_ACTUATORS]);
            let mut e = [0i8; MAX_ACTUATORS];
            spaces::decode(&law[..count], &mut e[..count])?;
            for j in 0..count {
                if action[j] == 0 {
                    u[j] = e[j];
                }
            }
        }
        self.sim.actuation.set_commands(&u[..count]).expect("decoded commands are in {-1, 0, 1}");
        let outcome = self.sim.run(self.sim.steps_per_control);
        self.episode_step += 1;
        self.contact = obstacles::take_contact(&mut self.sim);

        let d_prev = self.distance;
        if let Some(path) = &self.path {
            // The moving target at the end of this control step.
            self.target = path.at(self.episode_step as f64 * self.sim.steps_per_control as f64 * self.sim.dt);
        }
        let d = norm(sub(self.target, self.sim.tip()));
        if let Err(blowup) = outcome {
            self.needs_reset = true;
            let info = self.info(d, false, Some(blowup.to_string()));
            return Ok(StepResult { obs: self.obs, reward: self.reward.blowup_penalty, terminated: true, truncated: false, info });
        }
        let a_tip = norm(self.sim.tip_acceleration());
        let terms = self.reward.evaluate(d, d_prev, self.initial_distance, a_tip);
        let c = &self.contact;
        let reward = terms.reward - self.task.contact_weight * c.force - if c.vulnerable { self.task.vulnerable_penalty } else { 0.0 };
        let terminated = c.vulnerable && self.task.terminate_on_vulnerable;
        self.distance = d;
        let truncated = !terminated && self.episode_step >= self.max_episode_steps;
        self.needs_reset = truncated || terminated;
        self.observe();
        Ok(StepResult { obs: self.obs, reward, terminated, truncated, info: self.info(d, terms.bonus, None) })
    }

    /// The observation of the current state, with the sensor noise when randomised.
    fn observe(&mut self) {
        observation::observe(&self.sim.rod, &self.nodes, self.target, &mut self.obs);
        let a = &self.sim.actuation;
        let progress = self.episode_step as f64 / self.max_episode_steps as f64;
        let error = sub(self.target, self.sim.tip());
        let mut goal_forces = [0.0; MAX_ACTUATORS];
        if let Some(g) = &mut self.goal {
            let aim = lattice::lead_target(self.target, g.previous, g.lead);
            g.previous = Some(self.target);
            if g.target != aim {
                (g.k, g.predicted) = g.encoder.encode(aim);
                g.target = aim;
            }
            goal_forces = lattice_forces(&g.k);
        }
        let miss = self.goal.map(|g| sub(g.target, g.predicted)).unwrap_or_default();
        observation::observe_extras(self.extras, a.forces(), a.max_force, progress, error, &goal_forces, miss, &mut self.obs);
        if self.extras.obstacles > 0 {
            let o = self.extras.obstacle_offset();
            obstacles::observe(&self.sim, self.extras.obstacles, &mut self.obs[o..]);
        }
        if let Some(r) = &mut self.randomization {
            let sigma = r.section.observation_noise;
            if sigma > 0.0 {
                for x in &mut self.obs[..3 * OBS_NODES] {
                    *x += sigma * randomization::standard_normal(&mut r.noise);
                }
            }
        }
    }

    /// The model factors of the current episode (nominal without randomisation).
    pub fn model(&self) -> ModelFactors {
        self.randomization.as_ref().map(|r| r.model).unwrap_or(ModelFactors::NOMINAL)
    }

    fn info(&self, tip_error: f64, bonus: bool, blowup: Option<String>) -> Info {
        let count = self.sim.actuation.count();
        let mut forces = [0.0; MAX_ACTUATORS];
        forces[..count].copy_from_slice(self.sim.actuation.forces());
        Info {
            tip_error,
            tip: self.sim.tip(),
            target: self.target,
            tip_acceleration: norm(self.sim.tip_acceleration()),
            forces,
            actuators: count,
            time: self.sim.time,
            sim_steps: self.sim.steps,
            episode_step: self.episode_step,
            bonus,
            blowup,
            contact: self.contact,
            final_observation: None,
        }
    }

    /// `MultiDiscrete([3; K])`: keep, increase or decrease per actuator.
    pub fn action_space(&self) -> &MultiDiscrete {
        &self.action_space
    }

    /// Values per observation: 40, plus the extras `env.observation` asks for.
    pub fn obs_dim(&self) -> usize {
        self.extras.len()
    }

    /// The observation bounds (`Box`).
    pub fn observation_space(&self) -> &BoxSpace {
        &self.observation_space
    }

    /// The simulation in its current state.
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The observed node indices round(i n / 10), i = 0..=10.
    pub fn node_indices(&self) -> &[usize; OBS_NODES] {
        &self.nodes
    }

    /// The target of the current episode.
    pub fn target(&self) -> V3 {
        self.target
    }

    /// Where the targets come from.
    pub fn targets(&self) -> &TargetSource {
        &self.targets
    }

    /// The reward function.
    pub fn reward(&self) -> &Reward {
        &self.reward
    }

    /// Control steps per episode (then `truncated`).
    pub fn max_episode_steps(&self) -> u64 {
        self.max_episode_steps
    }

    /// Control steps taken in the current episode.
    pub fn episode_step(&self) -> u64 {
        self.episode_step
    }

    /// d0: the tip error at reset.
    pub fn initial_distance(&self) -> f64 {
        self.initial_distance
    }

    /// The episode has ended (or never started): `step` needs a `reset` first.
    pub fn needs_reset(&self) -> bool {
        self.needs_reset
    }
}
