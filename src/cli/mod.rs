//! The `softrod` command line: the arguments (clap) here, one file per command, one error type
//! at the boundary ([`CliError`]: its message printed after `error: `, exit status 2).

mod error;
mod eval;
mod record;
mod rollout;
mod simulate;
mod train;
mod visual;

use clap::{Parser, Subcommand};
use error::CliResult;
use record::RecordArgs;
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
        /// Sample the tip every K simulation steps (`--record-every` elsewhere counts control
        /// steps of a recording; here it is an alias of this flag).
        #[arg(long, alias = "record-every", default_value_t = 100)]
        sample_every: u64,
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
        /// Continue from a training checkpoint of the same config (DIR/final.ckpt; a policy
        /// checkpoint has no optimizer state and is refused), or from the state of an interrupted
        /// imitation warm start (DIR/imitation.state).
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
        /// A training run's DIR/final.ckpt or a policy checkpoint (evaluation only, e.g. the
        /// report's policy.ckpt.gz; gzip-compressed files are read too).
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

/// Parses the arguments, runs the command, and maps its result to the exit status.
pub fn run() -> ExitCode {
    let cli = Cli::parse();
    let r: CliResult = match cli.command {
        Command::Simulate { config, commands, sample_every, out, hold_steps, overrides, initial_forces, record_rod, rod_every } => {
            simulate::simulate(&config, &commands, sample_every, &out, hold_steps, &overrides, &initial_forces, record_rod.as_deref(), rod_every)
        }
        Command::Rollout { config, actions, out, seed, overrides, record } => rollout::rollout(&config, &actions, &out, seed, &overrides, &record),
        Command::Animate { file, out, frame, width, max_frames, speed } => visual::animate(&file, &out, &frame, width, max_frames, speed),
        Command::View { file, out, no_open } => visual::view(&file, out.as_deref(), no_open),
        Command::Train { config, out, resume, overwrite, overrides, stop_after_updates } => {
            return match train::train(&config, &out, resume.as_deref(), overwrite, &overrides, stop_after_updates) {
                Ok(code) => ExitCode::from(code),
                Err(e) => exit(Err(e)),
            }
        }
        Command::Eval { record: RecordArgs { record: Some(_), .. }, targets: Some(_), .. } | Command::Eval { record: RecordArgs { record: Some(_), .. }, paths: Some(_), .. } => {
            Err("--record records one episode: it does not go with --targets or --paths".into())
        }
        Command::Eval { checkpoint, targets: Some(t), out, overrides, .. } => eval::eval_set(&checkpoint, eval::Set::Targets(&t), out.as_deref(), &overrides),
        Command::Eval { checkpoint, paths: Some(p), out, overrides, .. } => eval::eval_set(&checkpoint, eval::Set::Paths(&p), out.as_deref(), &overrides),
        Command::Eval { checkpoint, seed, out, overrides, models, record, .. } => eval::eval(&checkpoint, seed, out.as_deref(), &overrides, models, &record),
    };
    exit(r)
}

fn exit(r: CliResult) -> ExitCode {
    match r {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}
