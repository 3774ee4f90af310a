//! Playing a fixed action sequence through an [`Env`] and writing every step as a JSON line
//! (`softrod rollout`).
//!
//! Actions file: CSV with the header `a1,...,aK` (K actuators), then one row per control step with
//! values in {0, 1, 2} (thesis coding: keep, increase, decrease). Blank lines and lines starting
//! with `#` are skipped. Output: one JSON object per control step,
//! `{"step", "action", "obs" (40, more with `env.observation`), "reward", "terminated", "truncated", "info": {"tip_error",
//! "tip", "target", "tip_acceleration", "forces", "time", "sim_steps", "episode_step", "bonus",
//! "blowup"}}`, numbers in shortest round-trip form (non-finite ones as null).

use crate::env::{Env, StepResult};
use crate::config::Config;
use crate::episode::{self, Episode, EpisodeError, Event, OpenLoop};
use crate::error::Error;
use serde::Serialize;
use std::io::Write;

/// Reads an actions file (see the module doc) for `count` actuators.
pub fn read_actions(path: &str, count: usize) -> Result<Vec<Vec<u8>>, Error> {
    parse_actions(&crate::io::read_text(path)?, path, count)
}

/// As [`read_actions`], from text (`path` names it in errors, with the 1-based line).
pub fn parse_actions(text: &str, path: &str, count: usize) -> Result<Vec<Vec<u8>>, Error> {
    crate::io::parse_table(text, path, "a", count, |v: u8| v <= 2, "0 (keep), 1 (increase) or 2 (decrease)", "action")
}

#[derive(Serialize)]
struct InfoJson<'a> {
    tip_error: f64,
    tip: [f64; 3],
    target: [f64; 3],
    tip_acceleration: f64,
    forces: &'a [f64],
    time: f64,
    sim_steps: u64,
    episode_step: u64,
    bonus: bool,
    blowup: Option<&'a str>,
}

#[derive(Serialize)]
struct LineJson<'a> {
    step: u64,
    action: &'a [u8],
    obs: &'a [f64],
    reward: f64,
    terminated: bool,
    truncated: bool,
    info: InfoJson<'a>,
}

/// One step as a JSON object (one line, no newline).
pub fn step_json(action: &[u8], r: &StepResult) -> String {
    let i = &r.info;
    let line = LineJson {
        step: i.episode_step,
        action,
        obs: &r.obs,
        reward: r.reward,
        terminated: r.terminated,
        truncated: r.truncated,
        info: InfoJson {
            tip_error: i.tip_error,
            tip: i.tip,
            target: i.target,
            tip_acceleration: i.tip_acceleration,
            forces: i.forces(),
            time: i.time,
            sim_steps: i.sim_steps,
            episode_step: i.episode_step,
            bonus: i.bonus,
            blowup: i.blowup.as_deref(),
        },
    };
    serde_json::to_string(&line).expect("plain numbers, strings and arrays always serialise")
}

/// Resets `env` with `seed`, plays `actions` until they or the episode run out, and writes one
/// JSON line per control step to `out` ([`step_json`]).
pub fn play(env: &mut Env, seed: u64, actions: &[Vec<u8>], out: &mut impl Write) -> Result<Episode, Error> {
    play_observed(env, seed, actions, out, &mut |_| Ok(()))
}

/// As [`play`], calling `observe` after the reset and after every step (a recording, for one).
pub fn play_observed(
    env: &mut Env,
    seed: u64,
    actions: &[Vec<u8>],
    out: &mut impl Write,
    observe: &mut dyn FnMut(&Env) -> Result<(), Error>,
) -> Result<Episode, Error> {
    let played = episode::run_observed(env, seed, &mut OpenLoop::exact(actions), &mut |e| match e {
        Event::Reset(env) => observe(env),
        Event::Step { env, action, result } => {
            writeln!(out, "{}", step_json(action, result)).map_err(|e| Error::Io { path: "output".into(), message: e.to_string() })?;
            observe(env)
        }
    });
    played.map_err(|e| match e {
        EpisodeError::Step { step, error } => crate::ConfigError::new(format!("actions row {step}"), format!("{:?}", actions[step - 1]), error.to_string()).into(),
        EpisodeError::Observer(e) => e,
    })
}

/// `softrod rollout`: config (with `key=value` overrides), actions CSV, JSONL output. Returns the
/// episode and the action rows left unplayed because it ended first.
pub fn run(config: &str, overrides: &[String], actions: &str, out: &str, seed: u64) -> Result<(Episode, usize), Error> {
    run_observed(config, overrides, actions, out, seed, &mut |_: &Env| Ok(()))
}

/// As [`run`], calling `observe` after the reset and after every step (a recording, for one).
pub fn run_observed<F: FnMut(&Env) -> Result<(), Error>>(
    config: &str,
    overrides: &[String],
    actions: &str,
    out: &str,
    seed: u64,
    observe: &mut F,
) -> Result<(Episode, usize), Error> {
    let cfg = Config::load(config, overrides)?;
    let mut env = Env::new(&cfg)?;
    let rows = read_actions(actions, env.action_space().nvec.len())?;
    // The output appears only when the rollout completes; an input named as the output is refused.
    let mut o = crate::io::Output::create(out, &[config, actions])?;
    let episode = play_observed(&mut env, seed, &rows, o.writer(), observe).map_err(|e| match e {
        Error::Io { message, .. } => Error::Io { path: out.into(), message },
        other => other,
    })?;
    o.commit()?;
    let unplayed = rows.len() - episode.len();
    Ok((episode, unplayed))
}
