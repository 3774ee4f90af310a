//! Training PPO on the soft robot, the library side of `softrod train`: the loop over updates
//! (with the imitation warm start first when configured), interrupts and resume, and the run
//! directory's files.
//!
//! [`train`] writes into the output directory: `config.yaml` (the resolved config),
//! `learning_curve.csv` (one row per episode: return, length, final tip error, ...),
//! `updates.csv` (one row per PPO update: losses, KL, clip fraction, explained variance),
//! `checkpoints/update_NNNNNN.ckpt` and `final.ckpt`.

use super::imitation::{dataset_bytes, warm_start, DemoSpec, WarmStart, WarmStartState, LOG_HEADER};
use super::imitation_state;
use super::RobotVecEnv;
use crate::rl::env::VecEnvironment;
use crate::rl::error::RlError;
use crate::rl::ppo::{EpisodeRecord, IterationStats, Ppo};
use std::collections::VecDeque;
use std::fs::File;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};
use super::train_config::*;
use super::eval::evaluate_with;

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
    /// Of the wall time, the PPO iterations' rollouts (environments and the policy's forward
    /// passes) and updates (gradient steps).
    pub rollout_time: Duration,
    pub update_time: Duration,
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
            e.set_targets(crate::env::TargetSource::Paths(paths.clone()));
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
                            rollout_time: Duration::ZERO,
                            update_time: Duration::ZERO,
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
    let (mut rollout_time, mut update_time) = (Duration::ZERO, Duration::ZERO);
    while !ppo.done() {
        if stop.load(Ordering::SeqCst) {
            interrupted = true;
            break;
        }
        let episodes_before = ppo.counters.episodes;
        // The state before this update: kept when the update goes non-finite.
        let before = ppo.clone();
        let stats = ppo.iterate(&mut env)?;
        rollout_time += stats.rollout_time;
        update_time += stats.update_time;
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
                r.final_error() < b.final_tip_error || (r.final_error() == b.final_tip_error && r.episode_return() > b.ret)
            });
            if better {
                let checkpoint = out_dir.join("best.ckpt");
                ppo.save(&checkpoint)?;
                let (final_tip_error, ret, episodes) = (r.final_error(), r.episode_return(), ppo.counters.episodes);
                best = Some(BestSnapshot { update, episodes, final_tip_error, ret, checkpoint });
            }
            writeln!(w, "{update},{},{},{},{}", ppo.counters.episodes, r.final_error(), r.episode_return(), better as u8)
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
        rollout_time,
        update_time,
        interrupted,
        stopped_in_warm_start: None,
        best,
    })
}
