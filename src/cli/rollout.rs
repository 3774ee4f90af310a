//! `softrod rollout`: a fixed action sequence through the RL environment, one JSON line a step.

use super::record::RecordArgs;
use super::error::CliResult;
use softrod::Config;

pub(crate) fn rollout(config: &str, actions: &str, out: &str, seed: u64, overrides: &[String], record: &RecordArgs) -> CliResult {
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
