//! `softrod train`: a training run into a directory, Ctrl-C and SIGTERM saving what resumes.

use super::error::CliError;

/// `softrod train`. Returns the exit status: 0 when the run completed, 130 / 143 when SIGINT /
/// SIGTERM cut it short (after the update in progress and a final checkpoint).
pub(crate) fn train(config: &str, out: &str, resume: Option<&str>, overwrite: bool, overrides: &[String], stop_after_updates: Option<u64>) -> Result<u8, CliError> {
    use softrod::rl::{train_until, TrainConfig};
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
                )
                .into());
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
    let sets: String = overrides.iter().map(|o| format!(" --set {}", shell_quoted(o))).collect();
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
            "{} episodes, {} steps in {:.0} s (rollouts {:.1} s, updates {:.1} s); mean return (last 100) {:.4}; latest tip error {:.3} mm; final checkpoint {}",
            summary.episodes,
            summary.timesteps,
            summary.wall_time.as_secs_f64(),
            summary.rollout_time.as_secs_f64(),
            summary.update_time.as_secs_f64(),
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

/// `s` as one shell word: as it is when it holds only safe characters, else in single quotes.
fn shell_quoted(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || "-_.,:=/+@%".contains(c)) {
        s.to_string()
    } else {
        format!("'{}'", s.replace('\'', "'\\''"))
    }
}
