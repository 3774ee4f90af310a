//! `softrod rollout`: a fixed action sequence through the RL environment, one JSON line a step.

use super::record::RecordArgs;
use super::error::CliResult;
use softrod::Config;

pub(crate) fn rollout(config: &str, actions: &str, out: &str, seed: u64, overrides: &[String], record: &RecordArgs) -> CliResult {
    if let Some(w) = Config::load(config, overrides).ok().and_then(|c| c.stability_warning()) {
        eprintln!("{w}");
    }
    let mut recording = record.observer("rollout", &[config, actions])?;
    let (s, unplayed) = softrod::episode::rollout::run_observed(config, overrides, actions, out, seed, &mut |env| match recording.as_mut() {
        Some(rec) => rec.observe(env),
        None => Ok(()),
    })
    .map_err(|e| e.to_string())?;
    if let Some(rec) = recording {
        rec.finish()?;
    }
    let end = if s.terminated {
        format!("terminated ({})", s.blowup.as_deref().unwrap_or("blow-up"))
    } else if s.truncated {
        "truncated (time limit)".to_string()
    } else {
        "running".to_string()
    };
    eprintln!(
        "{} control steps, return {:.6}, episode {end}, tip error {:.6} mm at t = {:.4} s; wrote {out}",
        s.len(),
        s.episode_return(),
        s.final_error() * 1e3,
        s.time.last().copied().unwrap_or(0.0)
    );
    if unplayed > 0 {
        eprintln!("note: the episode ended; {unplayed} action rows were not played");
    }
    Ok(())
}
