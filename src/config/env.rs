//! The `env:` section of the YAML config: episode length, reward scenario and target.
//! Every field has the thesis value as its default, so a config file without an `env:`
//! section (or with only some of its fields) describes the thesis MDP.

use crate::rod::RodParams;
use crate::error::ConfigError;
use crate::error::BLOWUP_LENGTHS;
use serde::{Deserialize, Serialize};

/// The MDP around the simulation (docs/model.md, "The environment"). The control step itself is
/// `actuation.steps_per_control` simulation steps (1000 in the thesis).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct EnvConfig {
    /// Control steps per episode; the episode is truncated after this many (thesis: 60 = 10 s).
    pub max_episode_steps: u64,
    /// The reward (`env.reward`).
    pub reward: RewardConfig,
    /// Where the target comes from (`env.target`).
    pub target: TargetConfig,
    /// What the observation holds beyond the thesis' 40 values (`env.observation`).
    pub observation: ObservationConfig,
    /// The obstacle task (`env.obstacles`): random obstacles per episode, what the policy sees
    /// of them, what touching them costs. Off (absent) in the thesis.
    #[serde(skip_serializing_if = "ObstacleTaskConfig::is_off")]
    pub obstacles: ObstacleTaskConfig,
    /// A residual action over the goal encoder's expert (needs `env.observation.goal_lattice`):
    /// per actuator, action 0 plays the expert's step toward the encoded forces
    /// ([`crate::lattice::expert`]), 1 and 2 override it with increase and decrease. A policy
    /// that learns nothing is the encoder controller.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub residual: bool,
}

/// A kind of random obstacle.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum RandomKind {
    /// A cylinder across the way to the target.
    Cylinder,
    /// A sphere on the way to the target.
    Sphere,
}

/// The `env.obstacles:` section ([`crate::env::obstacles`]). Fixed obstacles come from the
/// config's top-level `obstacles:` list; this section adds random ones per episode and the task
/// around all of them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObstacleTaskConfig {
    /// Random obstacles per episode: a count drawn from [lo, hi] (default [0, 0]: none).
    pub count: [usize; 2],
    /// The kinds drawn from (uniformly).
    pub kinds: Vec<RandomKind>,
    /// Radius range (m).
    pub radius: [f64; 2],
    /// Cylinder length (m).
    pub cylinder_length: f64,
    /// Contact law of the random obstacles (PyElastica's names).
    pub k: f64,
    /// Normal damping (N s/m).
    pub nu: f64,
    /// Stiction coefficient (N s/m).
    pub velocity_damping_coefficient: f64,
    /// Coulomb coefficient.
    pub friction_coefficient: f64,
    /// Probability that a random obstacle moves: an oscillation in a random direction.
    pub moving_probability: f64,
    /// The moving obstacles' amplitude range (m).
    pub amplitude: [f64; 2],
    /// The moving obstacles' period range (s).
    pub period: [f64; 2],
    /// Probability that a random obstacle is vulnerable.
    pub vulnerable_probability: f64,
    /// Obstacles observed (the first `observe` of the list: fixed ones first), 12 values each;
    /// 0: not observed.
    pub observe: usize,
    /// Reward: minus this times the peak contact force of the control step (per N).
    pub contact_weight: f64,
    /// Reward: minus this on a control step that touched a vulnerable obstacle.
    pub vulnerable_penalty: f64,
    /// End the episode (terminated) when a vulnerable obstacle is touched.
    pub terminate_on_vulnerable: bool,
    /// Seed offset of the obstacle stream (the reset seed and this pick the obstacles).
    pub seed: u64,
}

/// Most obstacles an observation holds.
pub const MAX_OBSERVED_OBSTACLES: usize = 8;

impl Default for ObstacleTaskConfig {
    fn default() -> Self {
        Self {
            count: [0, 0],
            kinds: vec![RandomKind::Cylinder, RandomKind::Sphere],
            radius: [0.004, 0.008],
            cylinder_length: 0.06,
            k: 1.0e3,
            nu: 0.1,
            velocity_damping_coefficient: 0.0,
            friction_coefficient: 0.0,
            moving_probability: 0.0,
            amplitude: [0.005, 0.015],
            period: [2.0, 6.0],
            vulnerable_probability: 0.0,
            observe: 0,
            contact_weight: 0.0,
            vulnerable_penalty: 0.0,
            terminate_on_vulnerable: false,
            seed: 0,
        }
    }
}

impl ObstacleTaskConfig {
    /// The section as the thesis has it (absent).
    pub fn is_off(&self) -> bool {
        *self == Self::default()
    }

    /// Checks every field; errors name `env.obstacles.FIELD`.
    pub fn validate(&self) -> Result<(), ConfigError> {
        let f = |name: &str| format!("env.obstacles.{name}");
        if !(self.count[0] <= self.count[1] && self.count[1] <= 16) {
            return Err(ConfigError::new(f("count"), format!("{:?}", self.count), "[lo, hi] with lo <= hi <= 16"));
        }
        if self.count[1] > 0 && self.kinds.is_empty() {
            return Err(ConfigError::new(f("kinds"), "[]", "at least one of cylinder, sphere"));
        }
        let range = |name: &str, r: [f64; 2], lo: f64, hi: f64, unit: &str| {
            if r[0].is_finite() && r[1].is_finite() && lo < r[0] && r[0] <= r[1] && r[1] <= hi {
                Ok(())
            } else {
                Err(ConfigError::new(f(name), format!("{r:?}"), format!("[lo, hi] with {lo} < lo <= hi <= {hi} {unit}")))
            }
        };
        range("radius", self.radius, 0.0, 0.05, "m")?;
        range("amplitude", self.amplitude, 0.0, 0.1, "m")?;
        range("period", self.period, 0.0, 1000.0, "s")?;
        if !(self.cylinder_length.is_finite() && self.cylinder_length > 0.0 && self.cylinder_length <= 1.0) {
            return Err(ConfigError::new(f("cylinder_length"), self.cylinder_length, "a number in (0, 1] m"));
        }
        crate::contact::ContactLaw::checked("env.obstacles", self.k, self.nu, self.velocity_damping_coefficient, self.friction_coefficient)?;
        for (name, p) in [("moving_probability", self.moving_probability), ("vulnerable_probability", self.vulnerable_probability)] {
            if !(0.0..=1.0).contains(&p) {
                return Err(ConfigError::new(f(name), p, "a probability in [0, 1]"));
            }
        }
        if self.observe > MAX_OBSERVED_OBSTACLES {
            return Err(ConfigError::new(f("observe"), self.observe, format!("an integer in 0..={MAX_OBSERVED_OBSTACLES}")));
        }
        for (name, w) in [("contact_weight", self.contact_weight), ("vulnerable_penalty", self.vulnerable_penalty)] {
            if !(w.is_finite() && w >= 0.0) {
                return Err(ConfigError::new(f(name), w, "a finite number >= 0"));
            }
        }
        Ok(())
    }
}

/// What the observation holds beyond the thesis' 40 values (both off in the thesis; see
/// [`crate::env::observation`] for the layout and why).
#[derive(Clone, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct ObservationConfig {
    /// Append each actuator's force F_i / F_max.
    pub forces: bool,
    /// Append the episode's progress k / K.
    pub time: bool,
    /// Append the tip error vector target - tip (m): the goal-conditioned tasks' feedback signal.
    pub error: bool,
    /// Append the lattice goal encoding (one value per actuator): (0.01 N k_i - F_i) / F_max, with
    /// k the lattice vector the learned inverse model ([`crate::lattice::encoder`]) predicts
    /// reaches the current target. Needs the thesis' four actuators and 0.01 N lattice step.
    pub goal_lattice: bool,
    /// With `goal_lattice`: encode a moving target this many control steps ahead, at
    /// T + lead (T - T_prev) ([`crate::lattice::lead`]); 0 (the default) encodes T itself.
    /// (Written only when set, so configs and checkpoints without it keep their bytes.)
    #[serde(skip_serializing_if = "is_zero")]
    pub goal_lead: u32,
    /// With `goal_lattice`: the lattice table the encoder is fitted on, a CSV written for this
    /// config by `cargo run --release --example goal_conditioned -- --write-table --config FILE
    /// --table-out TABLE` ([`crate::lattice::table`]); unset (the default), the compiled-in table
    /// of the thesis model, `data/lattice_tips.csv`. A relative path is the working directory's.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub goal_table: Option<String>,
    /// With `goal_lattice`: append the encoder's miss, aim - the tip its table predicts for the
    /// lattice vector it encodes (m, 3 values): where the table's lattice falls short of the aim.
    #[serde(skip_serializing_if = "std::ops::Not::not")]
    pub goal_miss: bool,
}

fn is_zero(v: &u32) -> bool {
    *v == 0
}

fn is_zero_f64(v: &f64) -> bool {
    *v == 0.0
}

/// Reward scenario and its constants (thesis eqs. 4.1, 4.2, 4.3).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct RewardConfig {
    /// 1: -d (eq. 4.1); 2: -d + (d_prev - d) (eq. 4.2); 3: -d plus a bonus near the target (eq. 4.3).
    pub scenario: u8,
    /// Reward of a control step that blows up; the episode then ends (every scenario).
    pub blowup_penalty: f64,
    /// Scenario 3: the bonus needs d <= this (m).
    pub bonus_radius: f64,
    /// Scenario 3: the bonus needs |a_tip| < this (m/s^2).
    pub bonus_max_acceleration: f64,
    /// Scenario 3: the bonus is (d0 - d) - w |a_tip| with this w (s^2).
    pub acceleration_weight: f64,
}

/// Where the target comes from.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum TargetMode {
    /// Always `position`.
    Fixed,
    /// Drawn at reset from a pool of reachable tips (see [`crate::env::target`]).
    Sampled,
    /// Moving along a smooth path through reachable tips, one path per episode (see
    /// [`crate::env::target`]).
    Path,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
/// The `env.target:` section: the mode and its parameters.
pub struct TargetConfig {
    /// Fixed, sampled at reset, or a moving path.
    pub mode: TargetMode,
    /// The fixed target (m, global).
    pub position: [f64; 3],
    /// Sampled: number of workspace points in the pool, each computed once on first use.
    pub pool_size: usize,
    /// Sampled: each actuator is raised for k ~ U{0..=max_ramp_steps} control steps, then held.
    pub max_ramp_steps: u64,
    /// Sampled: probability that an actuator stays idle (k_j = 0) in a draw, in [0, 1).
    #[serde(skip_serializing_if = "is_zero_f64")]
    pub idle_probability: f64,
    /// Sampled: seed of the pool (the reset seed picks among its points).
    pub pool_seed: u64,
    /// Sampled and path: never draw a target or a path waypoint of the held-out set's lattice
    /// classes (`data/heldout_targets.csv`).
    pub exclude_heldout: bool,
    /// Path: number of paths in the pool, each computed once on first use.
    pub path_pool_size: usize,
    /// Path: waypoints after the start (the rest tip).
    pub path_waypoints: usize,
    /// Path: each waypoint moves every actuator's lattice index by U{-path_step..=path_step}.
    pub path_step: u64,
    /// Path: target speed (m/s).
    pub path_speed: f64,
    /// Path: seed of the path pool.
    pub path_seed: u64,
}

/// The thesis' target of the mini-batch runs 1B-4 (m).
pub const THESIS_TARGET: [f64; 3] = [0.0592, 0.0, 0.0783];
/// The thesis' target of the reward-design runs 1-3 (m).
pub const THESIS_TARGET_REWARD_RUNS: [f64; 3] = [0.0, -0.0836, 0.0462];

impl Default for EnvConfig {
    fn default() -> Self {
        Self::thesis()
    }
}

impl Default for RewardConfig {
    fn default() -> Self {
        Self { scenario: 3, blowup_penalty: -500.0, bonus_radius: 1.3e-3, bonus_max_acceleration: 0.0035, acceleration_weight: 0.1 }
    }
}

impl Default for TargetConfig {
    fn default() -> Self {
        // 20 control steps x 0.01 N = 0.2 N: the force range of the thesis' targets
        // (its ramp to 0.198 N reaches [0.0583, 0, 0.0791] m).
        Self {
            mode: TargetMode::Fixed,
            position: THESIS_TARGET,
            pool_size: 256,
            max_ramp_steps: 20,
            idle_probability: 0.0,
            pool_seed: 0,
            exclude_heldout: false,
            path_pool_size: 256,
            path_waypoints: 8,
            path_step: 4,
            path_speed: 0.005,
            path_seed: 1,
        }
    }
}

impl EnvConfig {
    /// The thesis MDP: 60 control steps, reward scenario 3, target [0.0592, 0, 0.0783] m.
    pub fn thesis() -> Self {
        Self {
            max_episode_steps: 60,
            reward: RewardConfig::default(),
            target: TargetConfig::default(),
            observation: ObservationConfig::default(),
            obstacles: ObstacleTaskConfig::default(),
            residual: false,
        }
    }

    /// Checks every field; `rod` gives the workspace bound (targets within 10 L of the base,
    /// the blow-up bound, so the observation bounds hold).
    pub fn validate(&self, rod: &RodParams) -> Result<(), ConfigError> {
        let s = self.max_episode_steps;
        if !(1..=10_000_000).contains(&s) {
            return Err(ConfigError::new("env.max_episode_steps", s, "an integer in 1..=10000000"));
        }
        let o = &self.observation;
        if o.goal_lead > 0 && !o.goal_lattice {
            return Err(ConfigError::new("env.observation.goal_lead", o.goal_lead, "0 without env.observation.goal_lattice (it leads the goal encoding)"));
        }
        if self.residual && !o.goal_lattice {
            return Err(ConfigError::new("env.residual", true, "false without env.observation.goal_lattice (the residual is over the goal encoder's expert)"));
        }
        if o.goal_miss && !o.goal_lattice {
            return Err(ConfigError::new("env.observation.goal_miss", true, "false without env.observation.goal_lattice (it is the goal encoder's miss)"));
        }
        if o.goal_table.is_some() && !o.goal_lattice {
            return Err(ConfigError::new("env.observation.goal_table", o.goal_table.as_deref().unwrap_or_default(), "unset without env.observation.goal_lattice (the table is the goal encoder's)"));
        }
        if u64::from(o.goal_lead) > s {
            return Err(ConfigError::new("env.observation.goal_lead", o.goal_lead, format!("control steps in 0..={s} (env.max_episode_steps)")));
        }
        let r = &self.reward;
        if !(1..=3).contains(&r.scenario) {
            return Err(ConfigError::new("env.reward.scenario", r.scenario, "1, 2 or 3 (thesis eqs. 4.1, 4.2, 4.3)"));
        }
        if !(r.blowup_penalty.is_finite() && r.blowup_penalty <= 0.0) {
            return Err(ConfigError::new("env.reward.blowup_penalty", r.blowup_penalty, "a finite number <= 0"));
        }
        for (field, v) in [
            ("env.reward.bonus_radius", r.bonus_radius),
            ("env.reward.bonus_max_acceleration", r.bonus_max_acceleration),
            ("env.reward.acceleration_weight", r.acceleration_weight),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(ConfigError::new(field, v, "a finite number >= 0"));
            }
        }
        let t = &self.target;
        let bound = BLOWUP_LENGTHS * rod.length;
        let dist = crate::vec3::norm(crate::vec3::sub(t.position, rod.start));
        if !(t.position.iter().all(|x| x.is_finite()) && dist <= bound) {
            return Err(ConfigError::new(
                "env.target.position",
                format!("{:?}", t.position),
                format!("finite, within {bound} m (10 rod lengths) of the base"),
            ));
        }
        if !(1..=1_000_000).contains(&t.pool_size) {
            return Err(ConfigError::new("env.target.pool_size", t.pool_size, "an integer in 1..=1000000"));
        }
        if !(1..=1_000_000).contains(&t.path_pool_size) {
            return Err(ConfigError::new("env.target.path_pool_size", t.path_pool_size, "an integer in 1..=1000000"));
        }
        if !(1..=1000).contains(&t.path_waypoints) {
            return Err(ConfigError::new("env.target.path_waypoints", t.path_waypoints, "an integer in 1..=1000"));
        }
        if !(1..=20).contains(&t.path_step) {
            return Err(ConfigError::new("env.target.path_step", t.path_step, "an integer in 1..=20 (lattice steps)"));
        }
        if !(0.0..1.0).contains(&t.idle_probability) {
            return Err(ConfigError::new("env.target.idle_probability", t.idle_probability, "a number in [0, 1)"));
        }
        if !(t.path_speed.is_finite() && t.path_speed > 0.0 && t.path_speed <= 1.0) {
            return Err(ConfigError::new("env.target.path_speed", t.path_speed, "a number in (0, 1] m/s"));
        }
        self.obstacles.validate()?;
        if t.mode != TargetMode::Fixed && t.max_ramp_steps > s {
            return Err(ConfigError::new(
                "env.target.max_ramp_steps",
                t.max_ramp_steps,
                format!("at most env.max_episode_steps = {s}"),
            ));
        }
        Ok(())
    }
}
