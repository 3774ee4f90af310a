//! `softrod eval`: a checkpoint's deterministic policy on one episode (with a recording), on
//! K models, on every target of a file or on every moving-target path of a file.

use super::record::RecordArgs;
use super::error::{CliError, CliResult};
use softrod::io;
use std::io::Write;

/// Episodes (or targets, or paths) evaluated between two progress reports.
const EVAL_BLOCK: usize = 64;
/// The most episodes one `eval` runs (each keeps a row in memory for the quantiles).
const MAX_EVAL_EPISODES: usize = 1_000_000;

pub(crate) fn eval(checkpoint: &str, seed: u64, out: Option<&str>, overrides: &[String], models: usize, record: &RecordArgs) -> CliResult {
    if !(1..=MAX_EVAL_EPISODES).contains(&models) {
        return Err(softrod::ConfigError::new("--models", models, format!("an integer in 1..={MAX_EVAL_EPISODES} (episodes)")).to_string().into());
    }
    if seed.checked_add(models as u64 - 1).is_none() {
        return Err(softrod::ConfigError::new("--seed", seed, format!("at most {} with --models {models} (episode i is reset with seed + i)", u64::MAX - (models as u64 - 1))).to_string().into());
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
    let r = softrod::rl::evaluate_observed(&ppo, &cfg, seed, &mut |env| match recording.as_mut() {
        Some(rec) => rec.observe(env),
        None => Ok(()),
    })
    .map_err(|e| e.to_string())?;
    if let Some(rec) = recording {
        rec.finish()?;
    }
    if let Some(path) = out {
        r.write(path, &[checkpoint]).map_err(|e| e.to_string())?;
    }
    println!("final tip error: {:.4} mm", r.final_error() * 1e3);
    println!("mean tip error over the last second: {:.4} mm", r.mean_error_last(1.0) * 1e3);
    println!("return: {:.6}", r.episode_return());
    if let Some(b) = &r.blowup {
        println!("the episode blew up: {b}");
    }
    Ok(())
}

/// `run` on `items` (a file's targets or paths, one episode each; at most [`MAX_EVAL_EPISODES`])
/// in blocks of [`EVAL_BLOCK`], with progress.
fn in_blocks<T, R>(
    file: &str,
    what: &str,
    items: &[T],
    run: impl Fn(&[T]) -> Result<Vec<R>, softrod::control::ControlError>,
) -> Result<Vec<R>, CliError> {
    if items.len() > MAX_EVAL_EPISODES {
        return Err(format!("{file}: {} {what}: allowed at most {MAX_EVAL_EPISODES} (one episode each)", items.len()).into());
    }
    let mut bar = softrod::progress::Bar::new("[eval]", items.len() as u64);
    let mut out = Vec::with_capacity(items.len());
    for block in items.chunks(EVAL_BLOCK) {
        out.extend(run(block).map_err(|e| e.to_string())?);
        bar.set(out.len() as u64, what);
    }
    bar.finish();
    Ok(out)
}

pub(crate) enum Set<'a> {
    Targets(&'a str),
    Paths(&'a str),
}

/// `softrod eval --targets FILE` / `--paths FILE`: the deterministic policy on every target or path.
pub(crate) fn eval_set(checkpoint: &str, set: Set, out: Option<&str>, overrides: &[String]) -> CliResult {
    use softrod::control::goal;
    let input = match set {
        Set::Targets(f) | Set::Paths(f) => f,
    };
    // Refused before the work: an output that is an input (checked again when it is written).
    if let Some(path) = out {
        softrod::io::check_not_input(path, &[checkpoint, input]).map_err(|e| format!("--out {e}"))?;
    }
    let (ppo, cfg) = softrod::rl::load_policy(checkpoint, overrides).map_err(|e| e.to_string())?;
    let controller = || -> Box<dyn softrod::episode::Controller> { Box::new(softrod::rl::Greedy(&ppo)) };
    let e = |x: softrod::control::ControlError| x.to_string();
    let csv;
    match set {
        Set::Targets(file) => {
            let targets = goal::load_targets(std::path::Path::new(file)).map_err(e)?;
            goal::check_within_reach(&cfg, std::path::Path::new(file), targets.iter().enumerate().map(|(i, t)| (format!("target {i}"), *t))).map_err(e)?;
            let tracks = in_blocks(file, "targets", &targets, |block| goal::reach(&cfg, &controller, block))?;
            let mut t_csv = io::CsvText::new(&["target", "x", "y", "z", "final_tip_error", "steps_to_1mm", "return", "blowup"]);
            for (i, (t, tr)) in targets.iter().zip(&tracks).enumerate() {
                let near = tr.time_to_near().map_or(String::new(), |s| s.to_string());
                let e = |x: f64| format!("{x:e}");
                t_csv.row([i.to_string(), t[0].to_string(), t[1].to_string(), t[2].to_string(), e(tr.final_error()), near, e(tr.episode_return()), tr.blowup.is_some().to_string()]);
            }
            csv = t_csv.finish();
            let (m, p90, max) = goal::summary(&tracks.iter().map(|t| 1e3 * t.final_error()).collect::<Vec<_>>());
            let within = tracks.iter().filter(|t| t.final_error() <= 1e-3).count();
            println!("{} targets: final tip error median {m:.4} mm, p90 {p90:.4} mm, max {max:.4} mm; {within} within 1 mm", tracks.len());
        }
        Set::Paths(file) => {
            let paths = goal::load_paths(std::path::Path::new(file), cfg.env.target.path_speed).map_err(e)?;
            let points = paths.iter().enumerate().flat_map(|(p, path)| path.waypoints().iter().enumerate().map(move |(w, x)| (format!("path {p} waypoint {w}"), *x)));
            goal::check_within_reach(&cfg, std::path::Path::new(file), points).map_err(e)?;
            let tracks = in_blocks(file, "paths", &paths, |block| goal::track(&cfg, &controller, block))?;
            let mut p_csv = io::CsvText::new(&["path", "rms_error", "max_error", "final_error", "return", "blowup"]);
            for (i, tr) in tracks.iter().enumerate() {
                let e = |x: f64| format!("{x:e}");
                p_csv.row([i.to_string(), e(tr.rms_error()), e(tr.max_error()), e(tr.final_error()), e(tr.episode_return()), tr.blowup.is_some().to_string()]);
            }
            csv = p_csv.finish();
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
fn eval_models(checkpoint: &str, seed: u64, out: Option<&str>, overrides: &[String], models: usize) -> CliResult {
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
    let mut csv = io::CsvText::new(&["seed", "youngs_modulus", "damping", "density", "actuator_gain", "final_tip_error", "mean_tip_error_last_second", "return", "blowup"]);
    println!("seed | E factor | damping factor | density factor | gain factor | final tip error (mm) | return");
    for r in &runs {
        let (m, e) = (&r.model, &r.episode);
        println!("{} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4} | {:.4}{}", r.seed, m.youngs_modulus, m.damping, m.density, m.actuator_gain, 1e3 * e.final_error(), e.episode_return(), if e.blowup.is_some() { " (blew up)" } else { "" });
        let g = |x: f64| format!("{x:e}");
        csv.row([
            r.seed.to_string(),
            m.youngs_modulus.to_string(),
            m.damping.to_string(),
            m.density.to_string(),
            m.actuator_gain.to_string(),
            g(e.final_error()),
            g(e.mean_error_last(1.0)),
            g(e.episode_return()),
            e.blowup.is_some().to_string(),
        ]);
    }
    let errs: Vec<f64> = runs.iter().map(|r| 1e3 * r.episode.final_error()).collect();
    let q = |p: f64| softrod::control::stats::quantile(&errs, p).unwrap_or(f64::NAN);
    let blowups = runs.iter().filter(|r| r.episode.blowup.is_some()).count();
    println!("{} episodes: final tip error median {:.4} mm, p90 {:.4} mm, max {:.4} mm; {blowups} blew up", runs.len(), q(0.5), q(0.9), q(1.0));
    if !cfg.obstacles.is_empty() || cfg.env.obstacles.count[1] > 0 {
        // The obstacle task's table (docs/contact.md).
        let eps: Vec<softrod::control::obstacle_task::TaskEpisode> = runs.iter().map(|r| (&r.episode).into()).collect();
        if let Some(s) = softrod::control::obstacle_task::TaskSummary::of(&eps, cfg.dt()) {
            println!("{}", s.line());
        }
    }
    if let Some(path) = out {
        let csv = csv.finish();
        let mut o = io::Output::create(path, &[checkpoint]).map_err(|e| e.to_string())?;
        o.writer().write_all(csv.as_bytes()).map_err(|e| o.error(e).to_string())?;
        o.commit().map_err(|e| e.to_string())?;
    }
    Ok(())
}
