//! The report's compact layout (`report/` under 15 MB): a training run kept in the report holds
//! its policy checkpoint, gzip-compressed ([`POLICY`], `policy.ckpt.gz`: what evaluating and
//! animating the policy need, a seventh of the training checkpoint; it cannot be resumed, the
//! run's `config.yaml` retrains it), and its per-episode and per-update logs gzip-compressed
//! (`learning_curve.csv.gz`, `updates.csv.gz`; [`crate::io::read_text_or_gz`] reads them under
//! their plain names). [`compact_run`] turns a directory written by `softrod train` into that
//! layout: `reproduce_thesis` calls it on every run it trains, and
//! `cargo run --release --example compact_report` on runs copied into the report by hand.

use super::ReportError;
use crate::rl::{checkpoint, Ppo};
use std::path::{Path, PathBuf};

/// The policy checkpoint of a run in the report.
pub const POLICY: &str = "policy.ckpt.gz";
/// The training logs a run in the report keeps compressed.
pub const LOGS: [&str; 2] = ["learning_curve.csv", "updates.csv"];
/// The checkpoints [`compact_run`] turns into [`POLICY`], in this order of preference: a
/// training run's final checkpoint, or an uncompressed policy checkpoint.
pub const CHECKPOINTS: [&str; 2] = ["final.ckpt", "policy.ckpt"];

/// The checkpoint of a run directory: [`POLICY`] or, in a directory not yet compacted, one of
/// [`CHECKPOINTS`].
pub fn run_checkpoint(dir: &Path) -> Option<PathBuf> {
    std::iter::once(POLICY).chain(CHECKPOINTS).map(|name| dir.join(name)).find(|p| p.is_file())
}

/// Compacts a run directory for the report: its checkpoint ([`CHECKPOINTS`]) becomes
/// [`POLICY`] (through [`checkpoint::write_policy`], and only once the written file reads back
/// with the same weights, observation statistics and config bit for bit), the logs ([`LOGS`])
/// become `.csv.gz`, and the trainer's `checkpoints/` directory goes when empty. A directory
/// already compact is left as it is. Returns the files written.
pub fn compact_run(dir: &Path) -> Result<Vec<PathBuf>, ReportError> {
    let err = |e: &dyn std::fmt::Display| ReportError::new(e);
    let mut written = Vec::new();
    if let Some(src) = CHECKPOINTS.iter().map(|name| dir.join(name)).find(|p| p.is_file()) {
        let dst = dir.join(POLICY);
        checkpoint::write_policy(&src, &dst).map_err(|e| err(&e))?;
        let acting = |p: &Path| Ppo::load_for_evaluation(p).map(|l| l.to_policy_checkpoint()).map_err(|e| err(&e));
        if acting(&src)? != acting(&dst)? {
            return Err(ReportError::new(format!("{}: does not read back as the policy of {} (kept both)", dst.display(), src.display())));
        }
        std::fs::remove_file(&src).map_err(|e| err(&format!("{}: {e}", src.display())))?;
        written.push(dst);
    }
    for log in LOGS {
        let p = dir.join(log);
        if p.is_file() {
            written.push(crate::io::gzip_file(&p).map_err(|e| err(&e))?);
        }
    }
    let _ = std::fs::remove_dir(dir.join("checkpoints"));
    Ok(written)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rl::env::ActionSpace;
    use crate::rl::ppo::PpoConfig;

    /// A run directory becomes the compact layout once; the policy acts as the run's final one.
    #[test]
    fn a_run_directory_is_compacted_once() {
        let dir = std::env::temp_dir().join(format!("softrod-compact-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(dir.join("checkpoints")).unwrap();
        let ppo = Ppo::new(PpoConfig::zoo_cartpole(), 4, ActionSpace::Discrete(2)).unwrap();
        ppo.save(dir.join("final.ckpt")).unwrap();
        std::fs::write(dir.join("learning_curve.csv"), "episode,return\n1,-2.5\n").unwrap();
        std::fs::write(dir.join("config.yaml"), "ppo: {}\n").unwrap();
        assert_eq!(run_checkpoint(&dir), Some(dir.join("final.ckpt")));
        let written = compact_run(&dir).unwrap();
        assert_eq!(written, [dir.join(POLICY), dir.join("learning_curve.csv.gz")]);
        assert!(!dir.join("final.ckpt").exists() && !dir.join("learning_curve.csv").exists() && !dir.join("checkpoints").exists());
        assert!(dir.join("config.yaml").exists(), "other files stay");
        assert_eq!(run_checkpoint(&dir), Some(dir.join(POLICY)));
        assert_eq!(Ppo::load_for_evaluation(dir.join(POLICY)).unwrap().to_policy_checkpoint(), ppo.to_policy_checkpoint());
        assert_eq!(crate::io::read_text_or_gz(dir.join("learning_curve.csv")).unwrap(), "episode,return\n1,-2.5\n");
        assert!(compact_run(&dir).unwrap().is_empty(), "already compact");
        std::fs::remove_dir_all(&dir).ok();
    }
}
