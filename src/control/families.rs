//! Target families: reaching targets drawn from the whole reachable set in several ways, each
//! with its own held-out file (`data/targets/<family>.csv`, header `x,y,z`), so a
//! goal-conditioned controller is judged beyond the lattice table it may be built from
//! (the lattice's own held-out set, `data/heldout_targets.csv`, is a leave-one-out hole in its
//! grid).
//!
//! Each target is the tip of a plan of the MDP's actions (+1 raise, 0 keep, -1 lower per
//! actuator and control step, each moving a force by the rate limit) played from rest:
//!
//! - [`Family::Ramps`]: one to three distinct actuators, each raised for k ~ U{1..=K} control
//!   steps from a start d ~ U{0..=10} (k <= T - d; K = max_force / step, 60 in the thesis
//!   model: up to the force limit), then held; the tip at the end of the T-step episode.
//! - [`Family::Walks`]: a random walk of the actions, each entry uniform in {-1, 0, +1}; the
//!   tip at the end of the episode.
//! - [`Family::Settled`]: a [`Family::Ramps`] plan whose forces are then held for
//!   [`SETTLE_STEPS`] more control steps: the tip at rest, which the episode's own plan does
//!   not reach (the rod still creeps at T).
//! - [`Family::Thesis`]: the thesis' targets A and B.
//!
//! Target i of a family is drawn from `SplitMix64::stream(seed, i)`; the held-out files use
//! [`Family::heldout_seed`], training draws any other seed.

use super::error::ControlError;
use crate::config::Config;
use crate::rl::thesis_runs::{TARGET_A, TARGET_B};
use crate::rng::SplitMix64;
use crate::sim::Simulation;
use crate::vec3::V3;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Targets in each held-out file (the thesis family has its two).
pub const FAMILY_COUNT: usize = 100;
/// Largest start delay of a ramp (control steps).
pub const MAX_DELAY: u64 = 10;
/// Control steps the settled family holds its forces after the episode (20 s in the thesis
/// model, twice the creep's time to rest).
pub const SETTLE_STEPS: usize = 120;

/// A way of drawing reachable targets.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Family {
    Ramps,
    Walks,
    Settled,
    Thesis,
}

impl Family {
    pub const ALL: [Family; 4] = [Family::Ramps, Family::Walks, Family::Settled, Family::Thesis];

    pub fn name(self) -> &'static str {
        match self {
            Family::Ramps => "ramps",
            Family::Walks => "walks",
            Family::Settled => "settled",
            Family::Thesis => "thesis",
        }
    }

    /// One line on how the family's targets are made.
    pub fn describe(self) -> &'static str {
        match self {
            Family::Ramps => "1-3 actuators raised up to the force limit from a delayed start, then held; tip at the episode's end",
            Family::Walks => "a random walk of the actions (raise / keep / lower per actuator per step); tip at the episode's end",
            Family::Settled => "a ramps plan, its forces then held for 20 s; the tip at rest",
            Family::Thesis => "the thesis' targets A and B",
        }
    }

    /// The seed of the held-out file ("HO" and the family's index).
    pub fn heldout_seed(self) -> u64 {
        0x484F_0000 + self as u64
    }

    /// The held-out file of this family in this repository.
    pub fn heldout_path(self) -> PathBuf {
        Path::new(env!("CARGO_MANIFEST_DIR")).join("data/targets").join(format!("{}.csv", self.name()))
    }
}

/// The actions of target `i` of a drawn family over `steps` control steps (`max_ramp` = the
/// force limit in rate steps). The thesis family has no plan.
pub fn plan(family: Family, seed: u64, i: usize, steps: usize, max_ramp: u64) -> Vec<[i8; 4]> {
    let mut rng = SplitMix64::stream(seed, i as u64);
    match family {
        Family::Ramps | Family::Settled => {
            let raised = 1 + rng.below(3) as usize;
            let mut order = [0usize, 1, 2, 3];
            for j in 0..raised {
                let pick = j + rng.below((4 - j) as u64) as usize;
                order.swap(j, pick);
            }
            let mut start = [0usize; 4];
            let mut len = [0usize; 4];
            for &a in &order[..raised] {
                let d = rng.below(MAX_DELAY + 1) as usize;
                let k_max = max_ramp.min((steps - d.min(steps)) as u64).max(1);
                start[a] = d;
                len[a] = 1 + rng.below(k_max) as usize;
            }
            (0..steps).map(|t| std::array::from_fn(|a| i8::from(t >= start[a] && t < start[a] + len[a]))).collect()
        }
        Family::Walks => (0..steps).map(|_| std::array::from_fn(|_| rng.below(3) as i8 - 1)).collect(),
        Family::Thesis => Vec::new(),
    }
}

/// Target `i` of `family` drawn with `seed` in `cfg` (the plan played from rest).
pub fn target(cfg: &Config, family: Family, seed: u64, i: usize) -> Result<V3, ControlError> {
    if family == Family::Thesis {
        return [TARGET_A, TARGET_B].get(i).copied().ok_or_else(|| ControlError::Input(format!("the thesis family has 2 targets, not {}", i + 1)));
    }
    let mut sim = Simulation::new(cfg)?;
    let steps = cfg.env.max_episode_steps as usize;
    let max_ramp = (sim.actuation.max_force / sim.force_step_per_control()).round() as u64;
    let hold = if family == Family::Settled { SETTLE_STEPS } else { 0 };
    let played = plan(family, seed, i, steps, max_ramp).into_iter().chain(std::iter::repeat_n([0; 4], hold));
    for u in played {
        sim.control_step(&u).map_err(|e| ControlError::Model(format!("{} target {i}: {e}", family.name())))?;
    }
    Ok(sim.tip())
}

/// Targets `0..count` of `family` with `seed`, in parallel, in order (the thesis family: 2).
pub fn targets(cfg: &Config, family: Family, seed: u64, count: usize) -> Result<Vec<V3>, ControlError> {
    let count = if family == Family::Thesis { 2 } else { count };
    (0..count).into_par_iter().map(|i| target(cfg, family, seed, i)).collect()
}

/// The held-out file's text: `x,y,z`, 10 decimals (0.1 nm; the default build regenerates it
/// byte for byte).
pub fn to_csv(targets: &[V3]) -> String {
    let mut s = String::from("x,y,z\n");
    for t in targets {
        s.push_str(&format!("{:.10},{:.10},{:.10}\n", t[0], t[1], t[2]));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ramp_plans_raise_one_to_three_actuators_within_the_episode() {
        for i in 0..200 {
            let p = plan(Family::Ramps, 9, i, 60, 60);
            assert_eq!(p.len(), 60);
            let raised: Vec<usize> = (0..4).filter(|&a| p.iter().any(|u| u[a] == 1)).collect();
            assert!((1..=3).contains(&raised.len()), "{i}: {raised:?}");
            for &a in &raised {
                let first = p.iter().position(|u| u[a] == 1).unwrap();
                let len = p.iter().filter(|u| u[a] == 1).count();
                assert!(first as u64 <= MAX_DELAY, "{i}: delay {first}");
                // One contiguous ramp.
                assert!(p[first..first + len].iter().all(|u| u[a] == 1), "{i}: actuator {a} not contiguous");
            }
            assert!(p.iter().flatten().all(|&v| v >= 0));
        }
    }

    #[test]
    fn walks_use_every_action_and_draws_are_reproducible() {
        let p = plan(Family::Walks, 3, 0, 60, 60);
        for v in [-1, 0, 1] {
            assert!(p.iter().flatten().any(|&x| x == v));
        }
        assert_eq!(p, plan(Family::Walks, 3, 0, 60, 60));
        assert_ne!(p, plan(Family::Walks, 3, 1, 60, 60));
    }

    /// The first rows of each committed file regenerate (all of them: the goal example's
    /// `--write-families`), exactly in the default build, within 1e-9 m in `pyelastica-bits`.
    #[test]
    fn held_out_files_start_with_their_draws() {
        let cfg = Config::thesis();
        for family in Family::ALL {
            let path = family.heldout_path();
            let text = std::fs::read_to_string(&path).expect("held-out family file");
            let fresh = targets(&cfg, family, family.heldout_seed(), 3).unwrap();
            if cfg!(feature = "pyelastica-bits") {
                // The file's rounding (5e-11 m) and the two arithmetics' distance over the
                // settled family's 30 s (the validation suite holds them within 1e-9 m of each
                // other's reference runs).
                let file = crate::control::goal::load_targets(&path).unwrap();
                for (a, b) in file.iter().zip(&fresh) {
                    assert!((0..3).all(|j| (a[j] - b[j]).abs() < 1e-9), "{}: {a:?} against {b:?}", family.name());
                }
            } else {
                let want = to_csv(&fresh);
                let head: String = text.lines().take(want.lines().count()).map(|l| format!("{l}\n")).collect();
                assert_eq!(head, want, "{}", family.name());
            }
            let rows = text.lines().count() - 1;
            assert_eq!(rows, if family == Family::Thesis { 2 } else { FAMILY_COUNT }, "{}", family.name());
        }
    }
}
