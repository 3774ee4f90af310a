//! Goal-conditioned evaluation: one controller on a set of targets (reaching) and on a set of
//! moving-target paths (tracking), each episode on its own env, in parallel, results by index.
//!
//! - Reaching, per target: the final tip error d_T (the thesis' measure), the control steps to
//!   first reach 1 mm, and the return. Summary: median / p90 / max of d_T.
//! - Tracking, per path: the RMS and the max over the episode's control steps t = 1..T of
//!   |target(t) - tip(t)|, the target moving during the episode. Summary: median and max of each.
//!
//! Files. Targets: CSV with the header `x,y,z` (m), optionally followed by `k1,k2,k3,k4` (the
//! held-out set `data/heldout_targets.csv` has them). Paths: CSV `path,waypoint,x,y,z,k1,k2,k3,k4`,
//! one row per waypoint in order; the target moves through the waypoints' x,y,z at the config's
//! `env.target.path_speed` ([`crate::env::TargetPath`]). `data/heldout_paths.csv` is generated
//! by [`heldout_paths`].

use super::error::ControlError;
use super::stats::quantile;
use crate::config::Config;
use crate::env::target::{path_ramps, path_through, PathSpec};
use crate::env::{Env, TargetMode, TargetPath, TargetSource};
use crate::episode::{self, Controller, Episode};
use crate::lattice::heldout::{HELDOUT_PATH_COUNT, HELDOUT_PATH_SEED};
use crate::sim::Simulation;
use crate::vec3::V3;
use rayon::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// A maker of fresh controllers, one per episode (episodes run in parallel): a PPO policy
/// ([`crate::rl::Greedy`]) or a baseline.
pub type MakeController<'a> = dyn Fn() -> Box<dyn Controller + 'a> + Sync + 'a;

/// Plays one episode of a controller from `make` on `env` from reset (seed 0).
pub fn play(env: &mut Env, make: &MakeController) -> Result<Episode, ControlError> {
    Ok(episode::run(env, 0, make().as_mut())?)
}

/// `cfg` with fixed targets (the env of a reaching evaluation).
fn fixed(cfg: &Config) -> Result<Config, ControlError> {
    let mut c = cfg.clone();
    c.env.target.mode = TargetMode::Fixed;
    c.validate()?;
    Ok(c)
}

/// The controller on every target (parallel, in order).
pub fn reach(cfg: &Config, controller: &MakeController, targets: &[V3]) -> Result<Vec<Episode>, ControlError> {
    let base = Env::new(&fixed(cfg)?)?;
    targets
        .par_iter()
        .map(|&t| {
            let mut env = base.clone();
            env.set_targets(TargetSource::Fixed(t));
            play(&mut env, controller)
        })
        .collect()
}

/// The controller on every path (parallel, in order).
pub fn track(cfg: &Config, controller: &MakeController, paths: &[Arc<TargetPath>]) -> Result<Vec<Episode>, ControlError> {
    let base = Env::new(&fixed(cfg)?)?;
    paths
        .par_iter()
        .map(|p| {
            let mut env = base.clone();
            env.set_targets(TargetSource::FixedPath(p.clone()));
            play(&mut env, controller)
        })
        .collect()
}

/// median, p90, max.
pub fn summary(values: &[f64]) -> (f64, f64, f64) {
    let mut v = values.to_vec();
    v.sort_by(f64::total_cmp);
    let q = |p| quantile(&v, p).unwrap_or(f64::NAN);
    (q(0.5), q(0.9), v.last().copied().unwrap_or(f64::NAN))
}

fn parse_f(c: &str, line: usize, what: &str) -> Result<f64, ControlError> {
    c.trim().parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| ControlError::Input(format!("line {line}: bad {what} {c:?}")))
}

/// Refuses a point of a targets or paths file farther from the rod's base than the bound
/// `env.target.position` has (10 rod lengths): the tip cannot go there, and the distances of
/// a point at 1e308 m overflow to NaN. `what(i)` names the point in the message.
pub fn check_within_reach(cfg: &Config, file: &Path, points: impl IntoIterator<Item = (String, V3)>) -> Result<(), ControlError> {
    let bound = crate::sim::BLOWUP_LENGTHS * cfg.rod.length;
    for (name, p) in points {
        if !(crate::vec3::norm(crate::vec3::sub(p, cfg.rod.start)) <= bound) {
            return Err(ControlError::Input(format!(
                "{}: {name} {p:?} is more than {bound} m (10 rod lengths) from the rod's base, the bound of env.target.position",
                file.display()
            )));
        }
    }
    Ok(())
}

/// The records of a user's CSV file ([`crate::io::csv_records`]: BOM, quoting, CRLF, `#`
/// comments), its header checked to start with `header`.
fn records(path: &Path, header: &str) -> Result<Vec<(usize, Vec<String>)>, ControlError> {
    let name = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|e| ControlError::Input(format!("{name}: {e}")))?;
    let mut records = crate::io::csv_records(&text, &name).map_err(|e| ControlError::Input(e.to_string()))?;
    let want: Vec<&str> = header.split(',').collect();
    if records.first().is_none_or(|(_, h)| h.len() < want.len() || h[..want.len()] != want[..]) {
        return Err(ControlError::Input(format!("{name}: the first line must be the header {header}[,...]")));
    }
    records.remove(0);
    Ok(records)
}

/// Reads a targets CSV (`x,y,z[,k1,k2,k3,k4]`).
pub fn load_targets(path: &Path) -> Result<Vec<V3>, ControlError> {
    let mut out = Vec::new();
    for (line, cols) in records(path, "x,y,z")? {
        if cols.len() < 3 {
            return Err(ControlError::Input(format!("{} line {line}: expected at least 3 columns", path.display())));
        }
        out.push([parse_f(&cols[0], line, "x")?, parse_f(&cols[1], line, "y")?, parse_f(&cols[2], line, "z")?]);
    }
    if out.is_empty() {
        return Err(ControlError::Input(format!("{}: no targets", path.display())));
    }
    Ok(out)
}

const PATH_HEADER: &str = "path,waypoint,x,y,z,k1,k2,k3,k4";

/// The held-out paths: path p is [`path_ramps`] of `HELDOUT_PATH_SEED` with the config's
/// waypoint count, step and ramp bound, through the ramp tips of `cfg`.
pub fn heldout_paths(cfg: &Config) -> Result<Vec<TargetPath>, ControlError> {
    let t = &cfg.env.target;
    let spec = PathSpec { waypoints: t.path_waypoints, step: t.path_step, max_ramp_steps: t.max_ramp_steps, speed: t.path_speed, seed: HELDOUT_PATH_SEED };
    let initial = Simulation::new(cfg)?;
    let steps = cfg.env.max_episode_steps;
    Ok((0..HELDOUT_PATH_COUNT)
        .into_par_iter()
        .map(|p| path_through(&initial, path_ramps(&spec, p, initial.actuation.count(), &Default::default()), steps, spec.speed))
        .collect())
}

/// The default held-out paths file of this repository.
pub fn default_paths_file() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("data/heldout_paths.csv")
}

pub fn paths_to_csv(paths: &[TargetPath]) -> String {
    let mut s = format!("{PATH_HEADER}\n");
    for (p, path) in paths.iter().enumerate() {
        for (w, x) in path.waypoints().iter().enumerate() {
            let k = path.ramps.get(w).copied().unwrap_or([0; 4]);
            s.push_str(&format!("{p},{w},{:.10},{:.10},{:.10},{},{},{},{}\n", x[0], x[1], x[2], k[0], k[1], k[2], k[3]));
        }
    }
    s
}

/// Reads a paths CSV; the target moves at `speed` m/s.
pub fn load_paths(path: &Path, speed: f64) -> Result<Vec<Arc<TargetPath>>, ControlError> {
    let mut groups: Vec<(usize, Vec<V3>)> = Vec::new();
    for (line, cols) in records(path, "path,waypoint,x,y,z")? {
        let bad = |what: &str| ControlError::Input(format!("{} line {line}: {what}", path.display()));
        if cols.len() < 5 {
            return Err(bad("expected at least 5 columns"));
        }
        let id: usize = cols[0].parse().map_err(|_| bad("bad path number"))?;
        let x = [parse_f(&cols[2], line, "x")?, parse_f(&cols[3], line, "y")?, parse_f(&cols[4], line, "z")?];
        match groups.last_mut() {
            Some((g, pts)) if *g == id => pts.push(x),
            _ => groups.push((id, vec![x])),
        }
    }
    if groups.is_empty() {
        return Err(ControlError::Input(format!("{}: no paths", path.display())));
    }
    Ok(groups.into_iter().map(|(_, pts)| Arc::new(TargetPath::new(&pts, Vec::new(), speed))).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regenerating the held-out paths reproduces the committed file (default build; the
    /// pyelastica-bits arithmetic differs by round-off).
    #[test]
    fn heldout_paths_file_regenerates() {
        let fresh = paths_to_csv(&heldout_paths(&Config::thesis()).unwrap());
        let text = std::fs::read_to_string(default_paths_file()).unwrap();
        if cfg!(feature = "pyelastica-bits") {
            let a = load_paths(&default_paths_file(), 0.005).unwrap();
            let dir = std::env::temp_dir().join(format!("softrod-paths-{}", std::process::id()));
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(dir.join("p.csv"), &fresh).unwrap();
            let b = load_paths(&dir.join("p.csv"), 0.005).unwrap();
            for (p, q) in a.iter().zip(&b) {
                for (x, y) in p.waypoints().iter().zip(q.waypoints()) {
                    assert!(super::super::plan::distance(*x, *y) < 1e-9);
                }
            }
        } else {
            assert_eq!(fresh, text, "data/heldout_paths.csv is stale: regenerate it with `cargo run --release --example goal_conditioned -- --write-paths`");
        }
    }

    /// The lattice expert on pool targets: its plan (the balanced representative of the drawn
    /// class) ends near the target but not on it, because at step 60 the tip still creeps (the
    /// drawn plan and the representative ramp differently; measured 0.1-10 mm of motion between
    /// steps 60 and 120). Checked: the drawn plan itself reproduces the target bit for bit, and
    /// the expert removes most of the initial error.
    #[test]
    fn expert_reaches_pool_targets() {
        let mut cfg = Config::thesis();
        cfg.env.target.mode = TargetMode::Sampled;
        cfg.env.target.pool_size = 8;
        let mut env = Env::new(&cfg).unwrap();
        let TargetSource::Sampled(pool) = env.targets().clone() else { unreachable!() };
        let init = Simulation::new(&cfg).unwrap();
        let mut errors = Vec::new();
        for seed in 0..6 {
            let (_, info) = env.reset(Some(seed));
            let i = env.pool_index().unwrap();
            assert_eq!(crate::env::target::ramp_tip(&init, &pool.ramp_steps(i), 60), info.target);
            loop {
                let a = env.expert_action().unwrap();
                let r = env.step(&a[..4]).unwrap();
                if r.done() {
                    errors.push(r.info.tip_error / info.tip_error.max(1e-12));
                    break;
                }
            }
        }
        assert!(errors.iter().all(|&e| e < 0.1), "final / initial error: {errors:?}");
    }
}
