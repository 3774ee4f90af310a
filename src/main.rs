//! The `softrod` command-line program.

use clap::{Parser, Subcommand};
use softrod::{io, Config, Error, Simulation};
use std::io::Write;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "softrod", version, about = "Cosserat rod simulation of a pneumatic soft robot")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Play a command schedule (one row of u1..uK in {-1,0,1} per control step) and write the tip trajectory.
    Simulate {
        /// YAML config (see configs/thesis.yaml).
        #[arg(long, default_value = "configs/thesis.yaml")]
        config: String,
        /// CSV with header u1,...,uK; each row is held for one control step.
        #[arg(long)]
        commands: String,
        /// Record the tip every K simulation steps.
        #[arg(long, default_value_t = 100)]
        record_every: u64,
        /// Output CSV: step,t,x,y,z,F1..FK (F is the force during that step).
        #[arg(long)]
        out: String,
        /// Run N more steps with zero commands after the last row.
        #[arg(long, default_value_t = 0)]
        hold_steps: u64,
        /// Override a config field, e.g. --set rod.n_elements=40 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Initial actuator forces in N, comma separated (default all zero).
        #[arg(long, value_delimiter = ',')]
        initial_forces: Vec<f64>,
        /// Also record the whole rod (nodes, directors, radii, forces) to this JSON Lines file
        /// (for `softrod animate` / `softrod view`; docs/visualisation.md).
        #[arg(long)]
        record_rod: Option<String>,
        /// Simulation steps between two rod frames (default: one control step).
        #[arg(long)]
        rod_every: Option<u64>,
    },
    /// Play a fixed action sequence through the RL environment (thesis coding per actuator:
    /// 0 = keep, 1 = increase, 2 = decrease) and write one JSON line per control step.
    Rollout {
        /// YAML config (see configs/thesis.yaml); its `env:` section sets the reward and target.
        #[arg(long, default_value = "configs/thesis.yaml")]
        config: String,
        /// CSV with header a1,...,aK, one row per control step, values 0, 1 or 2.
        #[arg(long)]
        actions: String,
        /// Output JSONL: step, action, obs, reward, terminated, truncated, info.
        #[arg(long)]
        out: String,
        /// Reset seed (picks the target when `env.target.mode: sampled`).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Override a config field, e.g. --set env.reward.scenario=1 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        #[command(flatten)]
        record: RecordArgs,
    },
    /// Train PPO on the soft robot: writes config.yaml, learning_curve.csv, updates.csv and
    /// checkpoints into DIR, with a progress line (episodes, mean return, latest tip error, ETA).
    Train {
        /// Training YAML: the simulator sections plus `ppo:` and `train:` (absent: thesis defaults).
        #[arg(long, default_value = "configs/thesis.yaml")]
        config: String,
        /// Output directory.
        #[arg(long)]
        out: String,
        /// Continue from a checkpoint of the same config (DIR/final.ckpt), or from the state of an
        /// interrupted imitation warm start (DIR/imitation.state).
        #[arg(long)]
        resume: Option<String>,
        /// Replace a run already in --out (without it, a non-empty --out is refused).
        #[arg(long)]
        overwrite: bool,
        /// Override a field, e.g. --set ppo.batch_size=15 --set env.reward.scenario=1 (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Stop after this many PPO updates in all, as Ctrl-C would (final.ckpt, which --resume
        /// continues to the same result as one run), and exit 0: training in chunks, or the
        /// first updates of a run to compare.
        #[arg(long, value_name = "N", value_parser = clap::value_parser!(u64).range(1..))]
        stop_after_updates: Option<u64>,
    },
    /// Evaluate a checkpoint's deterministic (argmax) policy for one episode.
    Eval {
        #[arg(long)]
        checkpoint: String,
        /// Reset seed (picks the target when the target is sampled).
        #[arg(long, default_value_t = 0)]
        seed: u64,
        /// Trajectory CSV (step, time, actions, reward, tip, target, tip error, forces); with
        /// --models, one row per model (seed, factors, errors, return).
        #[arg(long)]
        out: Option<String>,
        /// Override a field of the stored config, e.g. --set forcing.gravity=[0,0,-9.81] or
        /// --set domain_randomization.youngs_modulus=[0.8,1.2] (repeatable).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        overrides: Vec<String>,
        /// Run K episodes, reset with seeds seed..seed+K-1 (each its own randomised model when
        /// the config has `domain_randomization`), and print the error distribution.
        #[arg(long, default_value_t = 1)]
        models: usize,
        /// Reaching: one episode per target of this CSV (header x,y,z[,k1..k4], e.g.
        /// data/heldout_targets.csv); --out gets one row per target, stdout the median / p90 / max.
        #[arg(long, conflicts_with_all = ["models", "paths"])]
        targets: Option<String>,
        /// Tracking: one episode per moving-target path of this CSV (e.g. data/heldout_paths.csv,
        /// at env.target.path_speed); --out gets one row per path (RMS, max, final error).
        #[arg(long, conflicts_with = "models")]
        paths: Option<String>,
        #[command(flatten)]
        record: RecordArgs,
    },
    /// Draw a recording (from --record / --record-rod) as an animated GIF, or one frame as a PNG:
    /// the rod as a tube with its cross-section frames, the target, the actuator forces as arrows,
    /// front, side and top views, time and tip error on every frame.
    Animate {
        /// The recording (JSON Lines).
        file: String,
        /// Output: .gif (animation) or .png (one frame, see --frame).
        #[arg(long)]
        out: String,
        /// For a .png: the frame to draw, 0-based, or `last`.
        #[arg(long, default_value = "last")]
        frame: String,
        /// Image width in pixels.
        #[arg(long, default_value_t = 960)]
        width: u32,
        /// Most frames in the GIF (longer recordings are subsampled evenly).
        #[arg(long, default_value_t = 150)]
        max_frames: usize,
        /// Playback speed relative to simulated time.
        #[arg(long, default_value_t = 1.0)]
        speed: f64,
    },
    /// Write a self-contained HTML viewer of a recording (3-D view with orbit, play, scrub and
    /// speed controls, tip error plot) and open it where a browser exists.
    View {
        /// The recording (JSON Lines).
        file: String,
        /// Output HTML (default: the recording's name with .html).
        #[arg(long)]
        out: Option<String>,
        /// Only write the page; do not try to open a browser.
        #[arg(long)]
        no_open: bool,
    },
}

/// Recording the whole rod from `rollout` and `eval`.
#[derive(clap::Args)]
struct RecordArgs {
    /// Record the whole rod (nodes, directors, radii, forces, target) to this JSON Lines file, for
    /// `softrod animate` / `softrod view` (docs/visualisation.md).
    #[arg(long)]
    record: Option<String>,
    /// Control steps between two recorded frames (the last step is always recorded).
    #[arg(long, default_value_t = 1, requires = "record")]
    record_every: u64,
}

impl RecordArgs {
    /// An observer that records the env after the reset and every step. The recording is written
    /// beside its path and moved into place by [`EnvRecording::finish`] (a failed run leaves
    /// whatever was there); `inputs` are refused as the recording's path.
    fn observer(&self, source: &'static str, inputs: &[&str]) -> Result<Option<EnvRecording>, String> {
        let Some(path) = &self.record else { return Ok(None) };
        // Bounded so that the header's interval in simulation steps (x steps_per_control) cannot wrap.
        if !(1..=1_000_000).contains(&self.record_every) {
            return Err(softrod::ConfigError::new("--record-every", self.record_every, "an integer in 1..=1000000 (control steps)").to_string());
        }
        let file = softrod::io::Output::create(path, inputs).map_err(|e| format!("--record {e}"))?;
        Ok(Some(EnvRecording { path: path.clone(), rec: softrod::recording::EnvRecorder::new(file, source, self.record_every) }))
    }
}

/// A recording being written from an env.
struct EnvRecording {
    path: String,
    rec: softrod::recording::EnvRecorder<softrod::io::Output>,
}

impl EnvRecording {
    fn observe(&mut self, env: &softrod::Env) -> Result<(), Error> {
        self.rec.observe(env).map_err(|e| match e {
            Error::Io { message, .. } => Error::Io { path: self.path.clone(), message },
            other => other,
        })
    }

    fn finish(self) -> Result<(), String> {
        let frames = self.rec.frames();
        self.rec.finish().and_then(|o| o.commit()).map_err(|e| format!("{}: {e}", self.path))?;
        eprintln!("recorded {frames} frames to {} (softrod animate / softrod view)", self.path);
        Ok(())
    }
}

/// `softrod train`. Returns the exit status: 0 when the run completed, 130 / 143 when SIGINT /
/// SIGTERM cut it short (after the update in progress and a final checkpoint).
fn train(config: &str, out: &str, resume: Option<&str>, overwrite: bool, overrides: &[String], stop_after_updates: Option<u64>) -> Result<u8, String> {
    use softrod::rl::{train::TrainConfig, train_until};
    use std::sync::atomic::{AtomicBool, Ordering};
    use std::sync::Arc;
    let cfg = TrainConfig::load(config, overrides).map_err(|e| e.to_string())?;
    if let Some(w) = cfg.sim.stability_warning() {
        eprintln!("{w}");
    }
    let out_dir = std::path::Path::new(out);
    // A run already in --out is neither replaced nor mixed with a new one unless asked.
    if resume.is_none() && !overwrite {
        if let Ok(mut entries) = std::fs::read_dir(out_dir) {
            if entries.next().is_some() {
                return Err(format!(
                    "--out {out} is not empty (a previous run?): continue it with --resume {out}/final.ckpt (or {out}/imitation.state), replace it with --overwrite, or choose another --out"
                ));
            }
        }
    }
    std::fs::create_dir_all(out_dir).map_err(|e| format!("{out}: {e}"))?;
    // SIGINT (Ctrl-C) or SIGTERM: finish the update in progress, write final.ckpt, exit 130 / 143;
    // --resume continues.
    let stop = Arc::new(AtomicBool::new(false));
    let term = Arc::new(AtomicBool::new(false));
    for (sig, flag) in [(signal_hook::consts::SIGINT, &stop), (signal_hook::consts::SIGTERM, &stop), (signal_hook::consts::SIGTERM, &term)] {
        signal_hook::flag::register(sig, flag.clone()).map_err(|e| format!("installing the signal handlers: {e}"))?;
    }
    let mut bar = softrod::progress::Bar::new("[train]", cfg.ppo.total_timesteps);
    let mut asked = false;
    let summary = train_until(&cfg, out_dir, resume.map(std::path::Path::new), &stop, |p| {
        bar.set(p.timesteps, &format!("ep {} | mean return {:.4} | tip {:.2} mm", p.episodes, p.mean_return, p.last_tip_error * 1e3));
        if stop_after_updates.is_some_and(|n| p.update >= n) {
            asked = true;
            stop.store(true, Ordering::SeqCst);
        }
    })
    .map_err(|e| e.to_string())?;
    bar.finish();
    if let Some(n) = stop_after_updates.filter(|_| summary.interrupted && asked && !term.load(Ordering::SeqCst)) {
        println!(
            "stopped after {n} updates as asked ({} episodes); checkpoint {} (continue with --resume)",
            summary.episodes,
            summary.final_checkpoint.display()
        );
        return Ok(0);
    }
    // The command that continues this run: the same config and overrides.
    let sets: String = overrides.iter().map(|o| format!(" --set {o}")).collect();
    if let (true, Some(done)) = (summary.interrupted, &summary.stopped_in_warm_start) {
        let (name, code) = if term.load(Ordering::SeqCst) { ("SIGTERM", 143) } else { ("SIGINT", 130) };
        let state = summary.final_checkpoint.display();
        eprintln!(
            "interrupted by {name} in the imitation warm start ({done}): the run is incomplete and has no final.ckpt; its state is in {state} (continue with: softrod train --config {config}{sets} --out {out} --resume {state})"
        );
        return Ok(code);
    }
    if summary.interrupted {
        let (name, code) = if term.load(Ordering::SeqCst) { ("SIGTERM", 143) } else { ("SIGINT", 130) };
        eprintln!(
            "interrupted by {name} after {} episodes: the run is incomplete; checkpoint {} (continue with: softrod train --config {config}{sets} --out {out} --resume {})",
            summary.episodes,
            summary.final_checkpoint.display(),
            summary.final_checkpoint.display()
        );
        return Ok(code);
    }
    if summary.episodes == 0 {
        // ppo.total_timesteps: 0 (the imitation policy is the final one): no PPO statistics.
        println!("no PPO episodes (ppo.total_timesteps = 0) in {:.0} s; final checkpoint {}", summary.wall_time.as_secs_f64(), summary.final_checkpoint.display());
    } else {
        println!(
            "{} episodes, {} steps in {:.0} s; mean return (last 100) {:.4}; latest tip error {:.3} mm; final checkpoint {}",
            summary.episodes,
            summary.timesteps,
            summary.wall_time.as_secs_f64(),
            summary.mean_return,
            summary.last_tip_error * 1e3,
            summary.final_checkpoint.display()
        );
    }
    if let Some(b) = &summary.best {
        println!(
            "best snapshot (selected on the evaluation episode, which is the test episode for a fixed target): update {}, episode {}, final tip error {:.4} mm, return {:.4}; {}",
            b.update,
            b.episodes,
            b.final_tip_error * 1e3,
            b.ret,
            b.checkpoint.display()
        );
    }
    Ok(0)
}

/// Episodes (or targets, or paths) evaluated between two progress reports.
const EVAL_BLOCK: usize = 64;
/// The most episodes one `eval` runs (each keeps a row in memory for the quantiles).
const MAX_EVAL_EPISODES: usize = 1_000_000;

fn eval(checkpoint: &str, seed: u64, out: Option<&str>, overrides: &[String], models: usize, record: &RecordArgs) -> Result<(), String> {
    if !(1..=MAX_EVAL_EPISODES).contains(&models) {
        return Err(softrod::ConfigError::new("--models", models, format!("an integer in 1..={MAX_EVAL_EPISODES} (episodes)")).to_string());
    }
    if seed.checked_add(models as u64 - 1).is_none() {
        return Err(softrod::ConfigError::new("--seed", seed, format!("at most {} with --models {models} (episode i is reset with seed + i)", u64::MAX - (models as u64 - 1))).to_string());
    }
    if models > 1 {
        if record.record.is_some() {
            return Err("--record records one episode: it does not go with --models".into());
        }
        return eval_models(checkpoint, seed, out, overrides, models);
    }
    let (ppo, cfg) = softrod::rl::load_policy(checkpoint, overrides).map_err(|e| e.to_string())?;
    if let Some(path) = out {
        softrod::io::check_not_input(path, &[checkpoint]).map_err(|e| format!("--out {e}"))?;
    }
    let mut recording = record.observer("eval", &[checkpoint])?;
    let r = softrod::rl::train::evaluate_observed(&ppo, &cfg, seed, &mut |env| match recording.as_mut() {
        Some(rec) => rec.observe(env),
        None => Ok(()),
    })
    .map_err(|e| e.to_string())?;
    if let Some(rec) = recording {
        rec.finish()?;
    }
    if let Some(path) = out {
        r.write_trajectory_csv(path).map_err(|e| e.to_string())?;
    }
    println!("final tip error: {:.4} mm", r.final_tip_error * 1e3);
    println!("mean tip error over the last second: {:.4} mm", r.mean_tip_error_last_second * 1e3);
    println!("return: {:.6}", r.ret);
    if let Some(b) = &r.blowup {
        println!("the episode blew up: {b}");
    }
    Ok(())
}

enum Set<'a> {
    Targets(&'a str),
    Paths(&'a str),
}

/// `softrod eval --targets FILE` / `--paths FILE`: the deterministic policy on every target or path.
fn eval_set(checkpoint: &str, set: Set, out: Option<&str>, overrides: &[String]) -> Result<(), String> {
    use softrod::control::goal::{self, Controller};
    let input = match set {
        Set::Targets(f) | Set::Paths(f) => f,
    };
    // Refused before the work: an output that is an input (checked again when it is written).
    if let Some(path) = out {
        softrod::io::check_not_input(path, &[checkpoint, input]).map_err(|e| format!("--out {e}"))?;
    }
    let (ppo, cfg) = softrod::rl::load_policy(checkpoint, overrides).map_err(|e| e.to_string())?;
    let controller = Controller::Ppo(&ppo);
    let e = |x: softrod::control::ControlError| x.to_string();
    let mut csv;
    match set {
        Set::Targets(file) => {
            let targets = goal::load_targets(std::path::Path::new(file)).map_err(e)?;
            goal::check_within_reach(&cfg, std::path::Path::new(file), targets.iter().enumerate().map(|(i, t)| (format!("target {i}"), *t))).map_err(e)?;
            if targets.len() > MAX_EVAL_EPISODES {
                return Err(format!("{file}: {} targets: allowed at most {MAX_EVAL_EPISODES} (one episode each)", targets.len()));
            }
            let mut bar = softrod::progress::Bar::new("[eval]", targets.len() as u64);
            let mut tracks = Vec::with_capacity(targets.len());
            for block in targets.chunks(EVAL_BLOCK) {
                tracks.extend(goal::reach(&cfg, &controller, block).map_err(e)?);
                bar.set(tracks.len() as u64, "targets");
            }
            bar.finish();
            csv = String::from("target,x,y,z,final_tip_error,steps_to_1mm,return,blowup\n");
            for (i, (t, tr)) in targets.iter().zip(&tracks).enumerate() {
                let near = tr.time_to_near().map_or(String::new(), |s| s.to_string());
                csv.push_str(&format!("{i},{},{},{},{:e},{near},{:e},{}\n", t[0], t[1], t[2], tr.final_error(), tr.ret, tr.blowup.is_some()));
            }
            let (m, p90, max) = goal::summary(&tracks.iter().map(|t| 1e3 * t.final_error()).collect::<Vec<_>>());
            let within = tracks.iter().filter(|t| t.final_error() <= 1e-3).count();
            println!("{} targets: final tip error median {m:.4} mm, p90 {p90:.4} mm, max {max:.4} mm; {within} within 1 mm", tracks.len());
        }
        Set::Paths(file) => {
            let paths = goal::load_paths(std::path::Path::new(file), cfg.env.target.path_speed).map_err(e)?;
            let points = paths.iter().enumerate().flat_map(|(p, path)| path.waypoints().iter().enumerate().map(move |(w, x)| (format!("path {p} waypoint {w}"), *x)));
            goal::check_within_reach(&cfg, std::path::Path::new(file), points).map_err(e)?;
            if paths.len() > MAX_EVAL_EPISODES {
                return Err(format!("{file}: {} paths: allowed at most {MAX_EVAL_EPISODES} (one episode each)", paths.len()));
            }
            let mut bar = softrod::progress::Bar::new("[eval]", paths.len() as u64);
            let mut tracks = Vec::with_capacity(paths.len());
            for block in paths.chunks(EVAL_BLOCK) {
                tracks.extend(goal::track(&cfg, &controller, block).map_err(e)?);
                bar.set(tracks.len() as u64, "paths");
            }
            bar.finish();
            csv = String::from("path,rms_error,max_error,final_error,return,blowup\n");
            for (i, tr) in tracks.iter().enumerate() {
                csv.push_str(&format!("{i},{:e},{:e},{:e},{:e},{}\n", tr.rms_error(), tr.max_error(), tr.final_error(), tr.ret, tr.blowup.is_some()));
            }
            let (rm, _, rmax) = goal::summary(&tracks.iter().map(|t| 1e3 * t.rms_error()).collect::<Vec<_>>());
            let (_, _, mmax) = goal::summary(&tracks.iter().map(|t| 1e3 * t.max_error()).collect::<Vec<_>>());
            println!("{} paths at {} m/s: RMS tracking error median {rm:.4} mm (worst path {rmax:.4} mm); max error {mmax:.4} mm", tracks.len(), cfg.env.target.path_speed);
        }
    }
    if let Some(path) = out {
        let mut o = softrod::io::Output::create(path, &[checkpoint, input]).map_err(|e| format!("--out {e}"))?;
        o.writer().write_all(csv.as_bytes()).map_err(|e| o.error(e).to_string())?;
        o.commit().map_err(|e| e.to_string())?;
    }
    Ok(())
}

/// The policy over `models` episodes (randomised models when configured): one line each, then
/// the distribution of the final tip error.
fn eval_models(checkpoint: &str, seed: u64, out: Option<&str>, overrides: &[String], models: usize) -> Result<(), String> {
    let (ppo, cfg) = softrod::rl::load_policy(checkpoint, overrides).map_err(|e| e.to_string())?;
    // In blocks, with progress (a million episodes take hours).
    let mut bar = softrod::progress::Bar::new("[eval]", models as u64);
    let mut runs = Vec::with_capacity(models);
    while runs.len() < models {
        let block = (models - runs.len()).min(EVAL_BLOCK);
        runs.extend(softrod::rl::evaluate_models(&ppo, &cfg, seed + runs.len() as u64, block).map_err(|e| e.to_string())?);
        bar.set(runs.len() as u64, "episodes");
    }
    bar.finish();
    let mut csv = String::from("seed,youngs_modulus,damping,density,actuator_gain,final_tip_error,mean_tip_error_last_second,return,blowup\n");
    println!("seed | E factor | damping factor | density factor | gain factor | final tip error (mm) | return");
    for r in &runs {
        let (m, e) = (&r.model, &r.report);
        println!("{} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4}{}", r.seed, m.youngs_modulus, m.damping, m.density, m.actuator_gain, 1e3 * e.final_tip_error, e.ret, if e.blowup.is_some() { " (blew up)" } else { "" });
        csv.push_str(&format!(
            "{},{},{},{},{},{:e},{:e},{:e},{}\n",
            r.seed, m.youngs_modulus, m.damping, m.density, m.actuator_gain, e.final_tip_error, e.mean_tip_error_last_second, e.ret, e.blowup.is_some()
        ));
    }
    let errs: Vec<f64> = runs.iter().map(|r| 1e3 * r.report.final_tip_error).collect();
    let q = |p: f64| softrod::control::stats::quantile(&errs, p).unwrap_or(f64::NAN);
    let blowups = runs.iter().filter(|r| r.report.blowup.is_some()).count();
    println!("{} episodes: final tip error median {:.4} mm, p90 {:.4} mm, max {:.4} mm; {blowups} blew up", runs.len(), q(0.5), q(0.9), q(1.0));
    if !cfg.obstacles.is_empty() || cfg.env.obstacles.count[1] > 0 {
        // The obstacle task's table (docs/contact.md).
        let eps: Vec<softrod::control::obstacle_task::TaskEpisode> = runs.iter().map(|r| (&r.report).into()).collect();
        if let Some(s) = softrod::control::obstacle_task::TaskSummary::of(&eps, cfg.dt()) {
            println!("{}", s.line());
        }
    }
    if let Some(path) = out {
        let mut o = io::Output::create(path, &[checkpoint]).map_err(|e| e.to_string())?;
        o.writer().write_all(csv.as_bytes()).map_err(|e| o.error(e).to_string())?;
        o.commit().map_err(|e| e.to_string())?;
    }
    Ok(())
}

fn rollout(config: &str, actions: &str, out: &str, seed: u64, overrides: &[String], record: &RecordArgs) -> Result<(), String> {
    if let Some(w) = Config::load(config, overrides).ok().and_then(|c| c.stability_warning()) {
        eprintln!("{w}");
    }
    let mut recording = record.observer("rollout", &[config, actions])?;
    let s = softrod::env::rollout::run_observed(config, overrides, actions, out, seed, &mut |env| match recording.as_mut() {
        Some(rec) => rec.observe(env),
        None => Ok(()),
    })
    .map_err(|e| e.to_string())?;
    if let Some(rec) = recording {
        rec.finish()?;
    }
    let last = s.last.as_ref().expect("an actions file has at least one row");
    let i = &last.info;
    let end = if last.terminated {
        format!("terminated ({})", i.blowup.as_deref().unwrap_or("blow-up"))
    } else if last.truncated {
        "truncated (time limit)".to_string()
    } else {
        "running".to_string()
    };
    eprintln!(
        "{} control steps, return {:.6}, episode {end}, tip error {:.6} mm at t = {:.4} s; wrote {out}",
        s.steps,
        s.total_reward,
        i.tip_error * 1e3,
        i.time
    );
    if s.unplayed > 0 {
        eprintln!("note: the episode ended; {} action rows were not played", s.unplayed);
    }
    Ok(())
}

/// Most samples `simulate` records (~2 GB in memory).
const MAX_SAMPLES: u64 = 20_000_000;
/// Most whole-rod frames `simulate --record-rod` records (~7 KB each for the thesis rod in the file).
const MAX_ROD_FRAMES: u64 = 200_000;

fn simulate(
    config: &str,
    commands: &str,
    record_every: u64,
    out: &str,
    hold_steps: u64,
    overrides: &[String],
    initial_forces: &[f64],
    record_rod: Option<&str>,
    rod_every: Option<u64>,
) -> Result<(), Error> {
    let cfg = Config::load(config, overrides)?;
    if let Some(w) = cfg.stability_warning() {
        eprintln!("{w}");
    }
    if record_every == 0 {
        return Err(softrod::ConfigError::new("--record-every", 0, "an integer >= 1").into());
    }
    // Fail before simulating when the output cannot be written; the file appears only at the
    // end (a failed run leaves what was there), and an input named as the output is refused.
    let mut output = io::Output::create(out, &[config, commands])?;
    let mut sim = Simulation::new(&cfg)?;
    let count = sim.actuation.count();
    let rows = io::read_commands(commands, count)?;
    // Bounded before recording: every sample is kept in memory until the file is written.
    let samples = (rows.len() as u128 * sim.steps_per_control as u128 + hold_steps as u128) / record_every as u128;
    if samples == 0 {
        let total = rows.len() as u128 * sim.steps_per_control as u128 + hold_steps as u128;
        return Err(softrod::ConfigError::new("--record-every", record_every, format!("at most the run's {total} steps (this run would record no sample)")).into());
    }
    if samples > MAX_SAMPLES as u128 {
        return Err(softrod::ConfigError::new(
            "--record-every",
            record_every,
            format!("a value that keeps the recorded samples at most {MAX_SAMPLES} (this run would record {samples}: raise --record-every or shorten --hold-steps)"),
        )
        .into());
    }
    if !initial_forces.is_empty() {
        sim.actuation.set_forces(initial_forces).map_err(|e| softrod::ConfigError::new("--initial-forces", e.value, e.allowed))?;
    }
    sim.record(record_every, false);
    // The whole rod, every `rod_every` steps, sampled inside `run` (the trajectory keeps its
    // bits) and written after the run with the initial state as frame 0.
    let rod = match record_rod {
        Some(path) => {
            let every = rod_every.unwrap_or(sim.steps_per_control);
            if every == 0 {
                return Err(softrod::ConfigError::new("--rod-every", 0, "an integer >= 1 (simulation steps)").into());
            }
            let frames = (rows.len() as u128 * sim.steps_per_control as u128 + hold_steps as u128) / every as u128;
            if frames > MAX_ROD_FRAMES as u128 {
                return Err(softrod::ConfigError::new("--rod-every", every, format!("a value that keeps the rod frames at most {MAX_ROD_FRAMES} (this run would record {frames})")).into());
            }
            let io = |e: std::io::Error| Error::Io { path: path.into(), message: e.to_string() };
            // Beside its path until complete; never over an input.
            let file = softrod::io::Output::create(path, &[config, commands])?;
            let mut w = softrod::recording::Writer::new(file, &softrod::recording::Header::new("simulate", &sim, every)).map_err(io)?;
            w.frame(&sim, None).map_err(io)?;
            if let Some(r) = sim.recorder.take() {
                sim.recorder = Some(r.with_rod(every));
            }
            Some((path, w))
        }
        None => None,
    };
    let mut result = Ok(());
    for u in &rows {
        result = sim.control_step(u);
        if result.is_err() {
            break;
        }
    }
    if result.is_ok() && hold_steps > 0 {
        sim.actuation.set_commands(&[])?;
        result = sim.run(hold_steps).map_err(Error::from);
    }
    if let Some((path, mut w)) = rod {
        let io = |e: std::io::Error| Error::Io { path: path.into(), message: e.to_string() };
        for s in &sim.recorder.as_ref().expect("recording was switched on").rod {
            w.sample(s).map_err(io)?;
        }
        let frames = w.frames();
        w.finish().map_err(io)?.commit()?;
        eprintln!("recorded {frames} rod frames to {path}");
    }
    let rec = sim.recorder.take().expect("recording was switched on");
    // A blow-up still writes the trajectory up to it, then reports the error.
    io::write_trajectory_to(&mut output, &rec.samples, count)?;
    output.commit()?;
    result?;
    let tip = sim.tip();
    eprintln!(
        "{} steps, t = {:.4} s, tip = [{:.6}, {:.6}, {:.6}] mm; wrote {} samples to {out}",
        sim.steps,
        sim.time,
        tip[0] * 1e3,
        tip[1] * 1e3,
        tip[2] * 1e3,
        rec.samples.len()
    );
    Ok(())
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    let r = match cli.command {
        Command::Simulate { config, commands, record_every, out, hold_steps, overrides, initial_forces, record_rod, rod_every } => {
            simulate(&config, &commands, record_every, &out, hold_steps, &overrides, &initial_forces, record_rod.as_deref(), rod_every)
        }
        Command::Rollout { config, actions, out, seed, overrides, record } => return exit(rollout(&config, &actions, &out, seed, &overrides, &record)),
        Command::Animate { file, out, frame, width, max_frames, speed } => return exit(animate(&file, &out, &frame, width, max_frames, speed)),
        Command::View { file, out, no_open } => return exit(view(&file, out.as_deref(), no_open)),
        Command::Train { config, out, resume, overwrite, overrides, stop_after_updates } => {
            return match train(&config, &out, resume.as_deref(), overwrite, &overrides, stop_after_updates) {
                Ok(code) => ExitCode::from(code),
                Err(e) => exit(Err(e)),
            }
        }
        Command::Eval { record: RecordArgs { record: Some(_), .. }, targets: Some(_), .. } | Command::Eval { record: RecordArgs { record: Some(_), .. }, paths: Some(_), .. } => {
            return exit(Err("--record records one episode: it does not go with --targets or --paths".into()))
        }
        Command::Eval { checkpoint, targets: Some(t), out, overrides, .. } => return exit(eval_set(&checkpoint, Set::Targets(&t), out.as_deref(), &overrides)),
        Command::Eval { checkpoint, paths: Some(p), out, overrides, .. } => return exit(eval_set(&checkpoint, Set::Paths(&p), out.as_deref(), &overrides)),
        Command::Eval { checkpoint, seed, out, overrides, models, record, .. } => return exit(eval(&checkpoint, seed, out.as_deref(), &overrides, models, &record)),
    };
    exit(r.map_err(|e| e.to_string()))
}

/// `softrod animate`: a GIF of the recording, or one frame as a PNG.
fn animate(file: &str, out: &str, frame: &str, width: u32, max_frames: usize, speed: f64) -> Result<(), String> {
    use softrod::visual::{animate_gif, frame_png, AnimateOptions};
    softrod::io::check_not_input(out, &[file]).map_err(|e| format!("--out {e}"))?;
    let rec = softrod::recording::Recording::read(file).map_err(|e| e.to_string())?;
    let opts = AnimateOptions { width, max_frames, speed };
    let path = std::path::Path::new(out);
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("gif") => {
            let n = animate_gif(&rec, path, &opts).map_err(|e| e.to_string())?;
            eprintln!("wrote {n} frames ({:.2} s of simulated time) to {out}", rec.frames.last().map_or(0.0, |f| f.rod.time) - rec.frames[0].rod.time);
        }
        Some("png") => {
            let i = match frame {
                "last" => rec.frames.len() - 1,
                s => s.parse::<usize>().map_err(|_| format!("--frame = {s}: allowed a frame number 0..{} or `last`", rec.frames.len()))?,
            };
            frame_png(&rec, i, path, &opts).map_err(|e| e.to_string())?;
            eprintln!("wrote frame {i} (t = {:.4} s) to {out}", rec.frames[i].rod.time);
        }
        _ => return Err(format!("--out = {out}: allowed a .gif (animation) or .png (one frame) file name")),
    }
    Ok(())
}

/// `softrod view`: the HTML viewer page, opened where a browser exists.
fn view(file: &str, out: Option<&str>, no_open: bool) -> Result<(), String> {
    let out = out.map(std::path::PathBuf::from).unwrap_or_else(|| std::path::Path::new(file).with_extension("html"));
    // The same file by identity (./rec.jsonl, an absolute path, a symlink), not by name.
    softrod::io::check_not_input(&out.to_string_lossy(), &[file]).map_err(|e| format!("--out {e}"))?;
    let frames = softrod::visual::write_viewer(file, &out).map_err(|e| e.to_string())?;
    eprintln!("wrote the viewer of {frames} frames to {}", out.display());
    if !no_open && !softrod::visual::open_in_browser(&out) {
        eprintln!("no desktop browser found: open {} in a browser", out.display());
    }
    Ok(())
}

fn exit(r: Result<(), String>) -> ExitCode {
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
