//! Training the thesis' PPO runs from scratch inside the validation suite.

use softrod::rl::{evaluate, thesis_run, train, Recipe, TrainConfig};
use std::path::PathBuf;
use std::time::Instant;

/// What one training run gave.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// Final tip error of the deterministic policy's episode (mm).
    pub tip_mm: f64,
    /// Return of that episode.
    pub ret: f64,
    /// Return of every training episode, in order.
    pub returns: Vec<f64>,
    /// Wall time of training and evaluation (s).
    pub wall_s: f64,
    /// The final checkpoint's header line (format, version, FNV-1a hash and length of its
    /// payload): equal headers mean equal files.
    pub checkpoint_header: String,
}

/// The header line of a checkpoint file (see [`RunOutcome::checkpoint_header`]).
pub fn checkpoint_header(path: &std::path::Path) -> String {
    let bytes = std::fs::read(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    String::from_utf8_lossy(bytes.split(|&b| b == b'\n').next().unwrap_or(&[])).into_owned()
}

impl RunOutcome {
    /// Mean return of training episodes `range`.
    pub fn mean_return(&self, range: std::ops::Range<usize>) -> f64 {
        let r = &self.returns[range];
        r.iter().sum::<f64>() / r.len() as f64
    }
}

/// Trains thesis run `name` with `seed` (for `episodes`, default the thesis' count) in a
/// temporary directory and evaluates its deterministic policy for one episode.
pub fn train_thesis_run(name: &str, seed: u64, episodes: Option<u64>) -> RunOutcome {
    train_thesis_run_with(Recipe::Thesis, name, seed, episodes)
}

/// [`train_thesis_run`] with the given recipe.
pub fn train_thesis_run_with(recipe: Recipe, name: &str, seed: u64, episodes: Option<u64>) -> RunOutcome {
    let start = Instant::now();
    let run = thesis_run(name).unwrap_or_else(|| panic!("no thesis run {name}"));
    let cfg = run.train_config_with(recipe, seed, episodes).expect("thesis run config");
    train_and_evaluate(&cfg, &format!("run{name}-{}-seed{seed}", recipe.name()), start)
}

/// Trains a whole training YAML (a `softrod train --config` file, e.g. configs/ppo_fast.yaml)
/// with `ppo.seed = seed`, as [`train_thesis_run`] does.
pub fn train_config_file(path: &str, seed: u64) -> RunOutcome {
    let start = Instant::now();
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{path}: {e}"));
    let cfg = TrainConfig::from_yaml(&text, path, &[format!("ppo.seed={seed}"), "train.checkpoint_every=0".into()]).expect("training config");
    let stem = std::path::Path::new(path).file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    train_and_evaluate(&cfg, &format!("{stem}-seed{seed}"), start)
}

fn train_and_evaluate(cfg: &TrainConfig, label: &str, start: Instant) -> RunOutcome {
    let dir: PathBuf = std::env::temp_dir().join(format!("softrod-validation-{label}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temporary directory");
    let summary = train(cfg, &dir, None, |_| {}).expect("training");
    let eval = evaluate(&summary.final_checkpoint, 0).expect("evaluation");
    let curve = std::fs::read_to_string(dir.join("learning_curve.csv")).expect("learning curve");
    let checkpoint_header = checkpoint_header(&summary.final_checkpoint);
    let returns = curve.lines().skip(1).map(|l| l.split(',').nth(4).and_then(|v| v.parse().ok()).expect("return column")).collect();
    let _ = std::fs::remove_dir_all(&dir);
    RunOutcome { tip_mm: eval.final_error() * 1e3, ret: eval.episode_return(), returns, wall_s: start.elapsed().as_secs_f64(), checkpoint_header }
}
