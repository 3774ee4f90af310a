//! Training and evaluating PPO on the soft robot: the library side of `softrod train` and
//! `softrod eval`.
//!
//! A training config is the simulator's YAML (rod, time, damping, actuation, env; absent means
//! the thesis model) plus two sections read here:
//!
//! ```yaml
//! ppo:                  # fields absent take the SB3 default, except the thesis run 1B values
//!   n_steps: 60         #   n_steps 60 (one episode per update), batch_size 60, total 90000 steps
//!   batch_size: 15      #   (1500 episodes): set batch_size 60 / 30 / 20 / 15 for runs 1B-4
//!   total_timesteps: 360000
//!   learning_rate: 3.0e-4        # or {linear: 3.0e-4}
//!   seed: 0
//! train:
//!   n_envs: 1           # parallel environments (rayon); the thesis used 1
//!   checkpoint_every: 100   # updates between checkpoints (0: only the final one)
//! ```
//!
//! [`train`] writes into the output directory: `config.yaml` (the resolved config),
//! `learning_curve.csv` (one row per episode: return, length, final tip error, ...),
//! `updates.csv` (one row per PPO update: losses, KL, clip fraction, explained variance),
//! `checkpoints/update_NNNNNN.ckpt` and `final.ckpt`. [`evaluate`] runs the deterministic
//! (argmax) policy of a checkpoint for one episode.

use crate::rl::env::VecEnvironment;
use crate::rl::error::RlError;
use super::imitation::{dataset_bytes, warm_start, DemoSpec, ImitationOptions, WarmStart, WarmStartState, LOG_HEADER};
use super::imitation_state;
use crate::rl::ppo::{EpisodeRecord, IterationStats, Ppo, PpoConfig};
use super::RobotVecEnv;
use crate::config::Config;
use crate::env::Env as RobotEnv;
use crate::error::Error;
use crate::vec3::V3;
use serde::{Deserialize, Serialize};
use serde_norway::{Mapping, Value};
use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

/// The `train:` section.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct TrainOptions {
    /// Parallel environments (env i reset with seed + i).
    pub n_envs: usize,
    /// Updates between checkpoints; 0 saves only the final one.
    pub checkpoint_every: u64,
    /// Best-snapshot selection as SB3's `EvalCallback`: every this many updates the deterministic
    /// policy runs one episode (reset seed 0) and `best.ckpt` keeps the policy with the lowest
    /// final tip error so far (ties: the higher return). 0: off. With a fixed start and target
    /// that episode *is* the test episode, so a number from `best.ckpt` is chosen by selection.
    pub eval_every: u64,
    /// Imitation warm start before PPO (goal-conditioned reaching; off by default).
    pub imitation: ImitationOptions,
    /// Of the `n_envs` training envs, the first this many draw moving targets (the
    /// `env.target.path_*` settings) instead of the config's sampled targets, in the imitation
    /// rounds and in PPO: one run learns reaching and tracking. Needs `env.target.mode: sampled`
    /// and, with imitation rounds, `env.observation.goal_lattice` (the expert on a moving target
    /// is the goal encoder's lattice vector). 0: off.
    pub moving_envs: usize,
}

impl Default for TrainOptions {
    fn default() -> Self {
        Self { n_envs: 1, checkpoint_every: 100, eval_every: 0, imitation: ImitationOptions::default(), moving_envs: 0 }
    }
}

/// Simulator + environment config, PPO hyperparameters and training options.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainConfig {
    pub sim: Config,
    pub ppo: PpoConfig,
    pub train: TrainOptions,
}

/// Most parallel environments (each holds a simulation; far beyond what one machine steps usefully).
pub const MAX_ENVS: usize = 1024;

/// The `ppo:` defaults of a training file: SB3's, with the thesis run 1B's n_steps = 60,
/// batch_size = 60 and 1500 episodes.
pub fn thesis_ppo_defaults() -> PpoConfig {
    PpoConfig::thesis(60, 1500)
}

fn yaml_err(source: &str, message: impl ToString) -> RlError {
    RlError::Softrod(Error::Yaml { source: source.to_string(), message: message.to_string() })
}

/// Writes `over` onto `base`: mappings key by key (recursively), anything else replaced.
fn overlay(base: &mut Value, over: Value) {
    match (base, over) {
        (Value::Mapping(b), Value::Mapping(o)) => {
            for (k, v) in o {
                match b.get_mut(&k) {
                    Some(slot) => overlay(slot, v),
                    None => {
                        b.insert(k, v);
                    }
                }
            }
        }
        (slot, v) => *slot = v,
    }
}

/// `defaults` with the keys of `user` (a mapping, or absent) written over it.
fn merged<T: Serialize>(defaults: &T, user: Option<Value>, section: &str, source: &str) -> Result<Value, RlError> {
    let mut base = serde_norway::to_value(defaults).expect("defaults serialise");
    match user {
        None | Some(Value::Null) => {}
        Some(m @ Value::Mapping(_)) => overlay(&mut base, m),
        Some(other) => return Err(yaml_err(source, format!("`{section}` must be a mapping, found {other:?}"))),
    }
    Ok(base)
}

impl TrainConfig {
    /// The thesis model and MDP with the run 1B PPO settings.
    pub fn thesis() -> Self {
        Self { sim: Config::thesis(), ppo: thesis_ppo_defaults(), train: TrainOptions::default() }
    }

    /// Parses a training config; `overrides` are `key=value` with dotted keys (`ppo.batch_size=30`,
    /// `train.n_envs=4`, `env.reward.scenario=1`, ...). A file with a `rod:` section describes the
    /// whole model; a file without one is a recipe over the thesis model, its simulator keys
    /// written over the thesis config. Everything is validated.
    pub fn from_yaml(text: &str, source: &str, overrides: &[String]) -> Result<Self, RlError> {
        crate::config::check_yaml_limits(text, source)?;
        for o in overrides {
            crate::config::check_yaml_limits(o, "--set")?;
        }
        let mut root: Value = serde_norway::from_str(text).map_err(|e| yaml_err(source, e))?;
        if root.is_null() {
            root = Value::Mapping(Mapping::new());
        }
        let map = root.as_mapping_mut().ok_or_else(|| yaml_err(source, "the config must be a mapping"))?;
        let mut ppo = map.remove("ppo");
        let mut train = map.remove("train");
        let mut sim_overrides = Vec::new();
        for o in overrides {
            // `ppo.x=v` and `train.x=v` go to those sections; everything else is the simulator's.
            let (target, prefix) = match o.split_once('.').map(|(section, _)| section) {
                Some("ppo") => (&mut ppo, "ppo."),
                Some("train") => (&mut train, "train."),
                _ => {
                    sim_overrides.push(o.clone());
                    continue;
                }
            };
            let t = target.get_or_insert_with(|| Value::Mapping(Mapping::new()));
            crate::config::set_dotted(t, &o[prefix.len()..], prefix).map_err(|m| yaml_err(source, m))?;
        }
        // A file with a `rod:` section describes the whole model; one without is a recipe over
        // the thesis model (e.g. `env: {observation: {forces: true}}`): its keys are written over
        // the thesis config, section by section.
        let sim_root = if map.contains_key("rod") {
            root
        } else {
            let mut base = serde_norway::to_value(Config::thesis()).expect("a Config serialises");
            overlay(&mut base, root);
            base
        };
        let sim_text = serde_norway::to_string(&sim_root).map_err(|e| yaml_err(source, e))?;
        let sim = Config::from_yaml_with_overrides(&sim_text, source, &sim_overrides)?;
        let ppo: PpoConfig = serde_norway::from_value(merged(&thesis_ppo_defaults(), ppo, "ppo", source)?)
            .map_err(|e| yaml_err(source, format!("ppo: {e}")))?;
        ppo.validate()?;
        let train: TrainOptions = serde_norway::from_value(merged(&TrainOptions::default(), train, "train", source)?)
            .map_err(|e| yaml_err(source, format!("train: {e}")))?;
        if !(1..=MAX_ENVS).contains(&train.n_envs) || train.n_envs * ppo.n_steps > crate::rl::ppo::MAX_ROLLOUT {
            return Err(RlError::Config {
                field: "train.n_envs".into(),
                value: train.n_envs.to_string(),
                allowed: format!(
                    "an integer in 1..={MAX_ENVS} with n_envs x ppo.n_steps <= {} (the rollout buffer; n_steps = {})",
                    crate::rl::ppo::MAX_ROLLOUT,
                    ppo.n_steps
                ),
            });
        }
        train.imitation.validate()?;
        let four = sim.actuation.layout()?.angles_deg.len() == 4;
        if train.imitation.demonstrations > 0 && !four {
            return Err(RlError::config("train.imitation.demonstrations", train.imitation.demonstrations, "0 unless the actuation has the thesis' 4 actuators"));
        }
        if train.imitation.rounds > 0 && (sim.env.target.mode != crate::env::TargetMode::Sampled || !four) {
            return Err(RlError::config(
                "train.imitation.rounds",
                train.imitation.rounds,
                "0 unless env.target.mode is sampled with the thesis' 4 actuators (the expert is the pool's lattice vector)",
            ));
        }
        if train.moving_envs > 0 {
            if train.moving_envs > train.n_envs || sim.env.target.mode != crate::env::TargetMode::Sampled {
                return Err(RlError::config("train.moving_envs", train.moving_envs, &format!("an integer in 0..=train.n_envs ({}) with env.target.mode: sampled", train.n_envs)));
            }
            if train.imitation.rounds > 0 && !sim.env.observation.goal_lattice {
                return Err(RlError::config("train.moving_envs", train.moving_envs, "0 with imitation rounds unless env.observation.goal_lattice is true (the moving-target expert)"));
            }
        }
        Ok(Self { sim, ppo, train })
    }

    pub fn load(path: impl AsRef<Path>, overrides: &[String]) -> Result<Self, RlError> {
        let path = path.as_ref();
        let text = std::fs::read_to_string(path).map_err(|e| RlError::io(path, e))?;
        Self::from_yaml(&text, &path.display().to_string(), overrides)
    }

    /// The whole config as YAML (simulator sections, then `ppo:` and `train:`).
    pub fn to_yaml(&self) -> String {
        let mut root: Value = serde_norway::to_value(&self.sim).expect("a Config serialises");
        let m = root.as_mapping_mut().unwrap();
        m.insert("ppo".into(), serde_norway::to_value(&self.ppo).expect("PpoConfig serialises"));
        m.insert("train".into(), serde_norway::to_value(&self.train).expect("TrainOptions serialises"));
        serde_norway::to_string(&root).expect("YAML value serialises")
    }
}

/// What the progress callback sees after every update.
#[derive(Clone, Debug, PartialEq)]
pub struct Progress {
    pub update: u64,
    pub timesteps: u64,
    pub total_timesteps: u64,
    pub episodes: u64,
    /// Mean return of the last 100 episodes (SB3's `rollout/ep_rew_mean`).
    pub mean_return: f64,
    /// Final tip error of the latest episode (m).
    pub last_tip_error: f64,
    pub elapsed: Duration,
    /// Remaining time at the rate of this session.
    pub eta: Duration,
    /// The update's statistics.
    pub stats: IterationStats,
}

impl Progress {
    /// A one-line progress bar: `[#####.....] 42% | ep 630 | mean return -1.234 | tip 5.60 mm | ETA 1m05s`.
    pub fn line(&self) -> String {
        let frac = (self.timesteps as f64 / self.total_timesteps.max(1) as f64).min(1.0);
        let filled = (frac * 20.0).round() as usize;
        let bar: String = "#".repeat(filled) + &".".repeat(20 - filled);
        let secs = self.eta.as_secs();
        format!(
            "[{bar}] {:3.0}% | ep {} | mean return {:.4} | tip {:.2} mm | ETA {}m{:02}s",
            frac * 100.0,
            self.episodes,
            self.mean_return,
            self.last_tip_error * 1e3,
            secs / 60,
            secs % 60
        )
    }
}

/// The end of a training run.
#[derive(Clone, Debug, PartialEq)]
pub struct TrainSummary {
    pub episodes: u64,
    pub timesteps: u64,
    pub mean_return: f64,
    pub last_tip_error: f64,
    pub final_checkpoint: PathBuf,
    pub wall_time: Duration,
    /// Stopped early by the stop flag (the final checkpoint can be resumed).
    pub interrupted: bool,
    /// Stopped inside the imitation warm start: what was done ("2 of 6 DAgger rounds done");
    /// `final_checkpoint` is then `imitation.state`, which `--resume` takes.
    pub stopped_in_warm_start: Option<String>,
    /// With `train.eval_every`: the selected snapshot (`best.ckpt`).
    pub best: Option<BestSnapshot>,
}

/// The snapshot best-snapshot selection kept.
#[derive(Clone, Debug, PartialEq)]
pub struct BestSnapshot {
    pub update: u64,
    pub episodes: u64,
    pub final_tip_error: f64,
    pub ret: f64,
    pub checkpoint: PathBuf,
}

const CURVE_HEADER: &str = "episode,timesteps,update,env,return,length,final_tip_error,terminated,truncated";
const EVALS_HEADER: &str = "update,episodes,final_tip_error,return,best";
const UPDATES_HEADER: &str = "update,timesteps,learning_rate,clip_range,policy_loss,value_loss,entropy_loss,\
                              approx_kl,clip_fraction,explained_variance,epochs,gradient_steps";

/// Opens a CSV for appending; when resuming keeps only the header and the rows whose first
/// column is at most `keep_upto` (rows written after the checkpoint are dropped).
fn open_csv(path: &Path, header: &str, keep_upto: Option<u64>) -> Result<(BufWriter<File>, String), RlError> {
    let mut kept = String::new();
    if let (Some(limit), Ok(text)) = (keep_upto, std::fs::read_to_string(path)) {
        for line in text.lines().skip(1) {
            let first = line.split(',').next().and_then(|v| v.parse::<u64>().ok());
            if first.is_some_and(|v| v <= limit) {
                kept.push_str(line);
                kept.push('\n');
            }
        }
    }
    let w = rewrite_then_append(path, &format!("{header}\n{kept}"))?;
    Ok((w, kept))
}

/// Removes what an earlier training wrote into `out_dir` (a new run there, `--overwrite`): its
/// checkpoints, logs and states, so that a run that fails leaves no file of the old run beside
/// its own. Files the trainer does not write are left alone.
fn clear_run_files(out_dir: &Path, ck_dir: &Path) -> Result<(), RlError> {
    const RUN_FILES: [&str; 9] = [
        "final.ckpt", "best.ckpt", "last_finite.ckpt", "imitation.ckpt", "imitation.state", "imitation.csv", "evaluations.csv",
        "learning_curve.csv", "updates.csv",
    ];
    let remove = |p: &Path| match std::fs::remove_file(p) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => Err(RlError::io(p, e)),
        _ => Ok(()),
    };
    for name in RUN_FILES {
        remove(&out_dir.join(name))?;
    }
    for entry in std::fs::read_dir(ck_dir).map_err(|e| RlError::io(ck_dir, e))?.flatten() {
        let name = entry.file_name();
        if name.to_str().is_some_and(|n| n.starts_with("update_") && n.ends_with(".ckpt")) && entry.file_type().is_ok_and(|t| t.is_file()) {
            remove(&entry.path())?;
        }
    }
    Ok(())
}

/// The imitation data set's size bound (bytes of samples).
const MAX_IMITATION_BYTES: u128 = 4_000_000_000;

/// Opens a phase log (`imitation.csv`): the header and its first `keep` rows, written through a
/// temporary file and a rename (an interrupted rewrite leaves the old file), then appended to.
fn open_log(path: &Path, header: &str, keep: usize) -> Result<BufWriter<File>, RlError> {
    let kept: String = if keep > 0 {
        std::fs::read_to_string(path).unwrap_or_default().lines().skip(1).take(keep).map(|l| format!("{l}\n")).collect()
    } else {
        String::new()
    };
    rewrite_then_append(path, &format!("{header}\n{kept}"))
}

/// Replaces `path` with `text` (temporary file, rename) and opens it for appending.
fn rewrite_then_append(path: &Path, text: &str) -> Result<BufWriter<File>, RlError> {
    crate::io::write_bytes_via_temp(path, text.as_bytes()).map_err(RlError::Softrod)?;
    let f = std::fs::OpenOptions::new().append(true).open(path).map_err(|e| RlError::io(path, e))?;
    Ok(BufWriter::new(f))
}

/// Appends a return to the window of the last 100 (the summaries' "mean return (last 100)").
fn push_last_100(recent: &mut VecDeque<f64>, r: f64) {
    if recent.len() == 100 {
        recent.pop_front();
    }
    recent.push_back(r);
}

/// The first non-finite quantity of an update (losses, then the policy's parameters, then the
/// optimiser's moments), or None when all are finite.
fn non_finite(ppo: &Ppo, stats: &IterationStats) -> Option<&'static str> {
    let l = &stats.loss;
    let checks: [(&'static str, bool); 6] = [
        ("the policy loss", l.policy_loss.is_finite()),
        ("the value loss", l.value_loss.is_finite()),
        ("the entropy loss", l.entropy_loss.is_finite()),
        ("a policy parameter", ppo.policy.params.iter().all(|p| p.is_finite())),
        ("an Adam first moment (gradient average)", ppo.adam.m.iter().all(|p| p.is_finite())),
        ("an Adam second moment", ppo.adam.v.iter().all(|p| p.is_finite() && *p >= 0.0)),
    ];
    checks.into_iter().find(|(_, ok)| !ok).map(|(q, _)| q)
}

/// The named scalar `key` of an episode's last step (NaN when absent).
fn info_value(e: &EpisodeRecord, key: &str) -> f64 {
    e.info.iter().find(|(k, _)| *k == key).map_or(f64::NAN, |(_, v)| *v)
}

/// The config (minus what may change on resume) must match the checkpoint's.
fn check_resume(ck: &Ppo, cfg: &TrainConfig, env_yaml: &str) -> Result<(), RlError> {
    let mut saved = ck.config.clone();
    saved.total_timesteps = cfg.ppo.total_timesteps;
    if saved != cfg.ppo {
        return Err(RlError::Mismatch(format!(
            "the checkpoint was trained with other PPO settings (only total_timesteps may change on resume):\n\
             checkpoint: {:?}\nconfig:     {:?}",
            ck.config, cfg.ppo
        )));
    }
    if ck.env_config.as_deref() != Some(env_yaml) {
        return Err(RlError::Mismatch("the checkpoint was trained on a different simulator/environment config".into()));
    }
    Ok(())
}

/// Trains PPO on the soft robot (`cfg.train.n_envs` environments), writing the learning curve,
/// the update log and checkpoints into `out_dir`; `resume` continues from a checkpoint of the
/// same config (fresh environments, the learner's state and counters as saved). `progress` is
/// called after every update.
pub fn train(
    cfg: &TrainConfig,
    out_dir: &Path,
    resume: Option<&Path>,
    progress: impl FnMut(&Progress) + Send,
) -> Result<TrainSummary, RlError> {
    train_until(cfg, out_dir, resume, &AtomicBool::new(false), progress)
}

/// [`train`], stopping early when `stop` becomes true (e.g. on Ctrl-C): the update in progress
/// finishes, `final.ckpt` is written and the summary says `interrupted`. Resuming from that
/// checkpoint with the same config continues to the same result as an uninterrupted run.
///
/// With several environments the whole loop runs on a worker thread of a rayon pool (as many
/// threads as the current pool), so the caller's thread steps environments too and the workers
/// stay awake between steps: entering the pool once per step instead cost 1.3-1.8x where the
/// loop inside gives 1.7-2.0x on 2 cores (`examples/probes/vec_env_scaling.rs`). The numbers do not
/// depend on it (envs are stepped independently, results gathered by index).
pub fn train_until(
    cfg: &TrainConfig,
    out_dir: &Path,
    resume: Option<&Path>,
    stop: &AtomicBool,
    progress: impl FnMut(&Progress) + Send,
) -> Result<TrainSummary, RlError> {
    if cfg.train.n_envs > 1 && rayon::current_thread_index().is_none() {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(rayon::current_num_threads())
            .build()
            .map_err(|e| RlError::Env(format!("starting the rayon pool: {e}")))?;
        return pool.install(|| train_loop(cfg, out_dir, resume, stop, progress));
    }
    train_loop(cfg, out_dir, resume, stop, progress)
}

fn train_loop(
    cfg: &TrainConfig,
    out_dir: &Path,
    resume: Option<&Path>,
    stop: &AtomicBool,
    mut progress: impl FnMut(&Progress),
) -> Result<TrainSummary, RlError> {
    let start = Instant::now();
    let ck_dir = out_dir.join("checkpoints");
    std::fs::create_dir_all(&ck_dir).map_err(|e| RlError::io(&ck_dir, e))?;
    // One training at a time in a run directory (two would tear its files).
    let _lock = crate::io::DirLock::acquire(out_dir).map_err(RlError::Softrod)?;
    // What can be refused is refused before any file of an earlier run is removed.
    let env_yaml = cfg.sim.to_yaml();
    let mut env = RobotVecEnv::new(&cfg.sim, cfg.train.n_envs)?;
    let im = &cfg.train.imitation;
    if im.rounds > 0 || im.demonstrations > 0 {
        let steps = cfg.sim.env.max_episode_steps;
        let bytes = dataset_bytes(im, cfg.train.n_envs, steps, env.obs_dim(), env.inner.action_len());
        if bytes > MAX_IMITATION_BYTES {
            return Err(RlError::config(
                "train.imitation.demonstrations",
                format!("{} (with {} rounds x {} episodes: {:.1} GB of samples)", im.demonstrations, im.rounds, im.episodes_per_round, bytes as f64 / 1e9),
                &format!("sizes that keep the imitation data set at most {} GB (demonstrations + rounds x episodes_per_round episodes of {steps} steps)", MAX_IMITATION_BYTES / 1_000_000_000),
            ));
        }
    }
    if resume.is_none() {
        clear_run_files(out_dir, &ck_dir)?;
    }
    crate::io::write_bytes_via_temp(out_dir.join("config.yaml"), cfg.to_yaml().as_bytes()).map_err(RlError::Softrod)?;
    if cfg.train.moving_envs > 0 {
        let initial = crate::sim::Simulation::new(&cfg.sim)?;
        let paths = Arc::new(crate::env::Env::path_pool(&cfg.sim, &initial));
        for e in env.inner.envs_mut().iter_mut().take(cfg.train.moving_envs) {
            e.set_targets(crate::env::TargetSource::Moving(paths.clone()));
        }
    }
    // The config an imitation state belongs to: the whole run's, except the PPO budget.
    let state_config = {
        let mut c = cfg.clone();
        c.ppo.total_timesteps = 0;
        c.to_yaml()
    };
    let state_path = out_dir.join("imitation.state");
    let resume_warm_start = resume.filter(|p| imitation_state::is_state_file(p));
    let mut ppo = match resume {
        Some(path) if resume_warm_start.is_none() => {
            let mut p = Ppo::load(path)?;
            check_resume(&p, cfg, &env_yaml).map_err(|e| RlError::checkpoint(path, e.to_string()))?;
            p.config.total_timesteps = cfg.ppo.total_timesteps;
            p.forget_rollout_state();
            p
        }
        _ => {
            let (mut p, state) = match resume_warm_start {
                Some(path) => {
                    let (mut p, st) = imitation_state::load(path, &state_config)?;
                    p.config.total_timesteps = cfg.ppo.total_timesteps;
                    (p, Some(st))
                }
                None => {
                    let mut p = Ppo::new(cfg.ppo.clone(), env.obs_dim(), env.action_space())?;
                    p.env_config = Some(env_yaml.clone());
                    (p, None)
                }
            };
            if im.rounds > 0 || im.demonstrations > 0 {
                let path = out_dir.join("imitation.csv");
                let log = open_log(&path, LOG_HEADER, state.as_ref().map_or(0, WarmStartState::log_rows))?;
                let ck = out_dir.join("imitation.ckpt");
                // Demonstrations are relabelled, so their env needs no target pool.
                let mut fixed = cfg.sim.clone();
                fixed.env.target.mode = crate::env::TargetMode::Fixed;
                let mut demo_env = crate::env::VecEnv::new(&fixed, cfg.train.n_envs)?;
                let t = &cfg.sim.env.target;
                let banned = if t.exclude_heldout { crate::lattice::heldout::heldout_classes() } else { Default::default() };
                let demo = DemoSpec { max_ramp_steps: t.max_ramp_steps, seed: cfg.ppo.seed, banned };
                match warm_start(&mut p, &mut env.inner, &mut demo_env, &demo, im, state, log, stop, |p, _| p.save(&ck))? {
                    WarmStart::Done(_) => {
                        let _ = std::fs::remove_file(&state_path);
                    }
                    WarmStart::Stopped(st) => {
                        imitation_state::save(&state_path, &state_config, &p, &st)?;
                        return Ok(TrainSummary {
                            episodes: 0,
                            timesteps: 0,
                            mean_return: f64::NAN,
                            last_tip_error: f64::NAN,
                            final_checkpoint: state_path,
                            wall_time: start.elapsed(),
                            interrupted: true,
                            stopped_in_warm_start: Some(st.describe(im, cfg.train.n_envs)),
                            best: None,
                        });
                    }
                }
            }
            p
        }
    };
    ppo.check_env(&env)?;
    // (A resumed warm start is a new run's start: with ppo.total_timesteps 0 it is done here.)
    if resume.is_some() && resume_warm_start.is_none() && ppo.done() {
        // Nothing to train: refused before any file of the run is touched.
        return Err(RlError::config(
            "total_timesteps",
            cfg.ppo.total_timesteps,
            &format!("more than the checkpoint's {} timesteps, to continue training", ppo.counters.num_timesteps),
        ));
    }
    let keep = resume.map(|_| (ppo.counters.episodes, ppo.counters.iterations));
    let (mut curve, kept_episodes) = open_csv(&out_dir.join("learning_curve.csv"), CURVE_HEADER, keep.map(|k| k.0))?;
    let (mut updates, _) = open_csv(&out_dir.join("updates.csv"), UPDATES_HEADER, keep.map(|k| k.1))?;
    let csv_err = |name: &str, e: std::io::Error| RlError::io(&out_dir.join(name), e);
    let mut evals = if cfg.train.eval_every > 0 {
        Some(open_csv(&out_dir.join("evaluations.csv"), EVALS_HEADER, keep.map(|k| k.1))?.0)
    } else {
        None
    };
    let mut best: Option<BestSnapshot> = None;
    // The summaries cover the whole run: a resumed run starts from the kept episodes' returns.
    let mut recent: VecDeque<f64> = VecDeque::with_capacity(100);
    let mut last_tip_error = f64::NAN;
    for line in kept_episodes.lines() {
        let cols: Vec<&str> = line.split(',').collect();
        if let (Some(r), Some(t)) = (cols.get(4).and_then(|v| v.parse().ok()), cols.get(6).and_then(|v| v.parse().ok())) {
            push_last_100(&mut recent, r);
            last_tip_error = t;
        }
    }
    let steps_at_start = ppo.counters.num_timesteps;
    let mut interrupted = false;
    while !ppo.done() {
        if stop.load(Ordering::SeqCst) {
            interrupted = true;
            break;
        }
        let episodes_before = ppo.counters.episodes;
        // The state before this update: kept when the update goes non-finite.
        let before = ppo.clone();
        let stats = ppo.iterate(&mut env)?;
        let update = ppo.counters.iterations;
        if let Some(quantity) = non_finite(&ppo, &stats) {
            let kept = out_dir.join("last_finite.ckpt");
            before.save(&kept)?;
            return Err(RlError::NonFinite {
                update,
                quantity: quantity.into(),
                kept: format!("the state before that update is in {} (no final.ckpt was written)", kept.display()),
            });
        }
        for (k, e) in stats.episodes.iter().enumerate() {
            let tip = info_value(e, "tip_error");
            last_tip_error = tip;
            push_last_100(&mut recent, e.ret);
            writeln!(
                curve,
                "{},{},{update},{},{},{},{tip},{},{}",
                episodes_before + k as u64 + 1,
                ppo.counters.num_timesteps,
                e.env,
                e.ret,
                e.length,
                e.terminated as u8,
                e.truncated as u8
            )
            .map_err(|e| csv_err("learning_curve.csv", e))?;
        }
        let l = &stats.loss;
        writeln!(
            updates,
            "{update},{},{},{},{},{},{},{},{},{},{},{}",
            ppo.counters.num_timesteps,
            stats.learning_rate,
            stats.clip_range,
            l.policy_loss,
            l.value_loss,
            l.entropy_loss,
            l.approx_kl,
            l.clip_fraction,
            stats.explained_variance,
            stats.epochs,
            stats.gradient_steps
        )
        .map_err(|e| csv_err("updates.csv", e))?;
        curve.flush().map_err(|e| csv_err("learning_curve.csv", e))?;
        updates.flush().map_err(|e| csv_err("updates.csv", e))?;
        if cfg.train.checkpoint_every > 0 && update % cfg.train.checkpoint_every == 0 {
            ppo.save(ck_dir.join(format!("update_{update:06}.ckpt")))?;
        }
        if let Some(w) = evals.as_mut().filter(|_| update % cfg.train.eval_every == 0) {
            let r = evaluate_with(&ppo, &cfg.sim, 0)?;
            let better = best.as_ref().is_none_or(|b| {
                r.final_tip_error < b.final_tip_error || (r.final_tip_error == b.final_tip_error && r.ret > b.ret)
            });
            if better {
                let checkpoint = out_dir.join("best.ckpt");
                ppo.save(&checkpoint)?;
                let (final_tip_error, ret, episodes) = (r.final_tip_error, r.ret, ppo.counters.episodes);
                best = Some(BestSnapshot { update, episodes, final_tip_error, ret, checkpoint });
            }
            writeln!(w, "{update},{},{},{},{}", ppo.counters.episodes, r.final_tip_error, r.ret, better as u8)
                .and_then(|_| w.flush())
                .map_err(|e| csv_err("evaluations.csv", e))?;
        }
        let elapsed = start.elapsed();
        let done_here = (ppo.counters.num_timesteps - steps_at_start).max(1) as f64;
        let left = ppo.config.total_timesteps.saturating_sub(ppo.counters.num_timesteps) as f64;
        progress(&Progress {
            update,
            timesteps: ppo.counters.num_timesteps,
            total_timesteps: ppo.config.total_timesteps,
            episodes: ppo.counters.episodes,
            mean_return: recent.iter().sum::<f64>() / recent.len().max(1) as f64,
            last_tip_error,
            elapsed,
            eta: Duration::from_secs_f64(elapsed.as_secs_f64() * left / done_here),
            stats,
        });
    }
    let final_checkpoint = out_dir.join("final.ckpt");
    ppo.save(&final_checkpoint)?;
    Ok(TrainSummary {
        episodes: ppo.counters.episodes,
        timesteps: ppo.counters.num_timesteps,
        mean_return: recent.iter().sum::<f64>() / recent.len().max(1) as f64,
        last_tip_error,
        final_checkpoint,
        wall_time: start.elapsed(),
        interrupted,
        stopped_in_warm_start: None,
        best,
    })
}

/// One control step of an evaluation episode (step 0 = the reset state, with no action).
#[derive(Clone, Debug, PartialEq)]
pub struct EvalStep {
    pub step: u64,
    /// Simulated time at the end of the step (s).
    pub time: f64,
    pub action: Option<Vec<u8>>,
    pub reward: f64,
    pub tip: V3,
    pub target: V3,
    pub tip_error: f64,
    pub forces: Vec<f64>,
}

/// The deterministic policy's episode.
#[derive(Clone, Debug, PartialEq)]
pub struct EvalReport {
    /// Tip error after the last control step (m).
    pub final_tip_error: f64,
    /// Mean tip error over the control steps that end in the last second, (T - 1 s, T] (m).
    pub mean_tip_error_last_second: f64,
    /// Sum of rewards.
    pub ret: f64,
    pub terminated: bool,
    /// Why the simulation blew up, if it did.
    pub blowup: Option<String>,
    /// Obstacles ([`crate::env::obstacles`]): simulation steps in contact over the episode, the
    /// peak contact force (N) and whether a vulnerable obstacle was touched.
    pub contact_steps: u64,
    pub peak_contact_force: f64,
    pub vulnerable_contact: bool,
    pub trajectory: Vec<EvalStep>,
}

impl EvalReport {
    /// `step,time,a1..aK,reward,tip_x,tip_y,tip_z,target_x,target_y,target_z,tip_error,F1..FK`
    /// (SI units; the actions and reward of step 0 are empty).
    pub fn write_trajectory_csv(&self, path: impl AsRef<Path>) -> Result<(), RlError> {
        let path = path.as_ref();
        let k = self.trajectory.first().map_or(0, |s| s.forces.len());
        let mut w = crate::io::Output::create(&path.to_string_lossy(), &[]).map_err(RlError::Softrod)?;
        let cols = |p: &str| (1..=k).map(|i| format!("{p}{i}")).collect::<Vec<_>>().join(",");
        let mut text = format!(
            "step,time,{},reward,tip_x,tip_y,tip_z,target_x,target_y,target_z,tip_error,{}\n",
            cols("a"),
            cols("F")
        );
        for s in &self.trajectory {
            let (a, r) = match &s.action {
                Some(a) => (a.iter().map(u8::to_string).collect::<Vec<_>>().join(","), s.reward.to_string()),
                None => (vec![""; k].join(","), String::new()),
            };
            let f: Vec<String> = s.forces.iter().map(f64::to_string).collect();
            text += &format!(
                "{},{},{a},{r},{},{},{},{},{},{},{},{}\n",
                s.step,
                s.time,
                s.tip[0],
                s.tip[1],
                s.tip[2],
                s.target[0],
                s.target[1],
                s.target[2],
                s.tip_error,
                f.join(",")
            );
        }
        w.writer().write_all(text.as_bytes()).map_err(|e| RlError::io(path, e))?;
        w.commit().map_err(RlError::Softrod)
    }
}

/// Runs one episode of `ppo`'s deterministic policy on the env `cfg` describes, reset with `seed`.
pub fn evaluate_with(ppo: &Ppo, cfg: &Config, seed: u64) -> Result<EvalReport, RlError> {
    evaluate_observed(ppo, cfg, seed, &mut |_| Ok(()))
}

/// As [`evaluate_with`], calling `observe` after the reset and after every step (a recording,
/// for one: [`crate::recording::EnvRecorder::observe`]).
pub fn evaluate_observed(
    ppo: &Ppo,
    cfg: &Config,
    seed: u64,
    observe: &mut dyn FnMut(&RobotEnv) -> Result<(), Error>,
) -> Result<EvalReport, RlError> {
    let mut env = RobotEnv::new(cfg)?;
    let (obs, info) = env.reset(Some(seed));
    observe(&env)?;
    let mut obs = obs.to_vec();
    let mut trajectory = vec![EvalStep {
        step: 0,
        time: info.time,
        action: None,
        reward: 0.0,
        tip: info.tip,
        target: info.target,
        tip_error: info.tip_error,
        forces: info.forces().to_vec(),
    }];
    let mut ret = 0.0;
    let (mut contact_steps, mut peak_contact_force, mut vulnerable_contact) = (0, 0.0f64, false);
    let (terminated, blowup) = loop {
        let action: Vec<u8> = ppo.predict_one(&obs).iter().map(|&a| a as u8).collect();
        let r = env.step(&action)?;
        observe(&env)?;
        ret += r.reward;
        contact_steps += r.info.contact.steps;
        peak_contact_force = peak_contact_force.max(r.info.contact.force);
        vulnerable_contact |= r.info.contact.vulnerable;
        trajectory.push(EvalStep {
            step: r.info.episode_step,
            time: r.info.time,
            action: Some(action),
            reward: r.reward,
            tip: r.info.tip,
            target: r.info.target,
            tip_error: r.info.tip_error,
            forces: r.info.forces().to_vec(),
        });
        if r.done() {
            break (r.terminated, r.info.blowup.clone());
        }
        obs = r.obs.to_vec();
    };
    let last = trajectory.last().unwrap();
    let t_end = last.time;
    let tail: Vec<f64> = trajectory[1..].iter().filter(|s| s.time > t_end - 1.0 + 1e-6).map(|s| s.tip_error).collect();
    Ok(EvalReport {
        final_tip_error: last.tip_error,
        mean_tip_error_last_second: tail.iter().sum::<f64>() / tail.len() as f64,
        ret,
        terminated,
        blowup,
        contact_steps,
        peak_contact_force,
        vulnerable_contact,
        trajectory,
    })
}

/// Loads a checkpoint written by [`train`] and evaluates its deterministic policy on the
/// simulator/environment config stored in it.
pub fn evaluate(checkpoint: impl AsRef<Path>, seed: u64) -> Result<EvalReport, RlError> {
    let (ppo, cfg) = load_policy(checkpoint, &[])?;
    evaluate_with(&ppo, &cfg, seed)
}

/// A checkpoint's policy and its stored simulator/environment config with `overrides`
/// (`key=value`, e.g. `forcing.gravity=[0, 0, -9.81]`: the policy on another model).
pub fn load_policy(checkpoint: impl AsRef<Path>, overrides: &[String]) -> Result<(Ppo, Config), RlError> {
    let path = checkpoint.as_ref();
    let ppo = Ppo::load(path)?;
    let yaml = ppo
        .env_config
        .as_deref()
        .ok_or_else(|| RlError::checkpoint(path, "holds no simulator/environment config (not written by `train`)"))?;
    let source = format!("{} (stored config)", path.display());
    let cfg = Config::from_yaml_with_overrides(yaml, &source, overrides)?;
    // Overrides may change the model (E, gravity, obstacles, ...), not what the policy sees or
    // the actions it takes: the network was trained on those.
    let trained = Config::from_yaml_with_overrides(yaml, &source, &[])?;
    for ((field, was), (_, now)) in interface_fields(&trained).into_iter().zip(interface_fields(&cfg)) {
        if was != now {
            return Err(RlError::config(
                field,
                now,
                &format!("{was}, as the checkpoint was trained (what the policy observes and how it acts are fixed by its training; overrides may change the model)"),
            ));
        }
    }
    Ok((ppo, cfg))
}

/// The config fields that make a policy's observation and action spaces.
fn interface_fields(c: &Config) -> [(&'static str, String); 7] {
    let o = &c.env.observation;
    [
        ("env.observation.forces", o.forces.to_string()),
        ("env.observation.time", o.time.to_string()),
        ("env.observation.error", o.error.to_string()),
        ("env.observation.goal_lattice", o.goal_lattice.to_string()),
        ("env.obstacles.observe", c.env.obstacles.observe.to_string()),
        ("actuation.layout", format!("{:?}", c.actuation.layout)),
        ("actuation.angles_deg", format!("{:?}", c.actuation.angles_deg)),
    ]
}

/// One episode of [`evaluate_models`]: its reset seed, the model it ran on, the result.
#[derive(Clone, Debug)]
pub struct ModelEval {
    pub seed: u64,
    pub model: crate::env::ModelFactors,
    pub report: EvalReport,
}

/// The deterministic policy on `k` models: episode i is reset with seed `seed + i`, which
/// draws its model from the config's `domain_randomization` section (all nominal without one).
pub fn evaluate_models(ppo: &Ppo, cfg: &Config, seed: u64, k: usize) -> Result<Vec<ModelEval>, RlError> {
    (0..k as u64)
        .map(|i| {
            let s = seed + i;
            let model = cfg.domain_randomization.as_ref().map(|d| d.model_for_seed(s)).unwrap_or(crate::env::ModelFactors::NOMINAL);
            Ok(ModelEval { seed: s, model, report: evaluate_with(ppo, cfg, s)? })
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The goal recipe loads; `train.moving_envs` is refused beyond `n_envs`, and with imitation
    /// rounds but no goal encoding (no expert on a moving target), naming the field.
    #[test]
    fn goal_recipe_loads_and_moving_envs_are_checked() {
        let text = include_str!("../../../configs/goal_reaching.yaml");
        let t = TrainConfig::from_yaml(text, "goal_reaching.yaml", &[]).unwrap();
        assert_eq!((t.train.moving_envs, t.train.n_envs, t.ppo.total_timesteps), (4, 8, 0));
        assert!(t.sim.env.observation.goal_lattice);
        for (set, needle) in [("train.moving_envs=9", "train.n_envs (8)"), ("env.observation.goal_lattice=false", "goal_lattice is true")] {
            let e = TrainConfig::from_yaml(text, "g", &[set.to_string()]).unwrap_err().to_string();
            assert!(e.contains("train.moving_envs") && e.contains(needle), "{set}: {e}");
        }
    }

    /// A training file without `rod:` is a recipe over the thesis model; with one it is the whole model.
    #[test]
    fn a_recipe_file_is_written_over_the_thesis_model() {
        let t = TrainConfig::from_yaml("env:\n  observation:\n    forces: true\nppo:\n  ent_coef: 0.01\n", "r", &[]).unwrap();
        let mut expect = Config::thesis();
        expect.env.observation.forces = true;
        assert_eq!(t.sim, expect);
        assert_eq!(t.ppo.ent_coef, 0.01);
        assert_eq!(t.ppo.n_steps, thesis_ppo_defaults().n_steps, "ppo keys the file leaves out keep their defaults");
        let e = TrainConfig::from_yaml("rod:\n  length: 0.2\n", "r", &[]).unwrap_err().to_string();
        assert!(e.contains("missing field"), "a whole-model file must be whole: {e}");
        let e = TrainConfig::from_yaml("env:\n  observation:\n    colour: 1\n", "r", &[]).unwrap_err().to_string();
        assert!(e.contains("unknown field `colour`"), "{e}");
    }
}
