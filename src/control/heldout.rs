//! A fixed held-out set of reachable targets, in `data/heldout_targets.csv` at the repository
//! root (columns x,y,z,k1,k2,k3,k4; m and control steps).
//!
//! Target i is the tip at the end of the episode (not yet settled: it still creeps) of the lattice vector k with k_j ~ U{0..=20} drawn from
//! `SplitMix64::stream(HELDOUT_SEED, i)`: actuator j raised for its first k_j control steps from
//! rest, then held to the end of the 60-step episode (the env's sampled-target protocol). Tips
//! are written with 10 decimals (0.1 nm), so the file regenerates byte for byte in the default
//! build; the `pyelastica-bits` arithmetic differs by round-off (~1e-13 m).

use super::error::ControlError;
use crate::lattice::vector::{ramp_plan, Ramps};
use super::ACTUATORS;
use crate::config::Config;
use crate::sim::Simulation;
use crate::vec3::V3;
use rayon::prelude::*;
use std::path::{Path, PathBuf};

pub use crate::env::target::{heldout_ramps, HELDOUT_COUNT, HELDOUT_MAX_RAMP, HELDOUT_SEED};
pub const HELDOUT_FILE: &str = "data/heldout_targets.csv";

/// A reachable target and the lattice vector that reaches it.
pub use crate::lattice::LatticeTip as Target;

/// The path of the held-out file in this repository.
pub fn default_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(HELDOUT_FILE)
}

/// The tip after playing the ramp plan of `k` for one episode of `cfg` from rest.
pub fn settled_tip(cfg: &Config, k: &Ramps) -> Result<V3, ControlError> {
    let mut sim = Simulation::new(cfg)?;
    for a in ramp_plan(k, cfg.env.max_episode_steps as usize) {
        let u: [i8; ACTUATORS] = a.map(|v| v as i8);
        sim.control_step(&u).map_err(|e| ControlError::Input(format!("ramp plan {k:?}: {e}")))?;
    }
    Ok(sim.tip())
}

/// [`settled_tip`] of every vector, in parallel, in order.
pub fn settled_tips(cfg: &Config, ks: &[Ramps]) -> Result<Vec<V3>, ControlError> {
    ks.par_iter().map(|k| settled_tip(cfg, k)).collect()
}

/// Simulates the held-out set.
pub fn generate(cfg: &Config) -> Result<Vec<Target>, ControlError> {
    let ks: Vec<Ramps> = (0..HELDOUT_COUNT).map(heldout_ramps).collect();
    let tips = settled_tips(cfg, &ks)?;
    Ok(ks.into_iter().zip(tips).map(|(k, tip)| Target { tip, k }).collect())
}

pub fn to_csv(targets: &[Target]) -> String {
    crate::lattice::table::to_csv(targets)
}

pub fn parse_csv(text: &str) -> Result<Vec<Target>, ControlError> {
    crate::lattice::table::parse_csv(text).map_err(|e| ControlError::Input(format!("held-out {e}")))
}

pub fn load(path: &Path) -> Result<Vec<Target>, ControlError> {
    parse_csv(&std::fs::read_to_string(path)?)
}

/// The held-out set of this repository.
pub fn load_default() -> Result<Vec<Target>, ControlError> {
    load(&default_path())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Regenerating the set reproduces the committed file (exactly in the default build).
    #[test]
    fn heldout_file_regenerates() {
        let fresh = generate(&Config::thesis()).unwrap();
        let text = std::fs::read_to_string(default_path()).unwrap();
        if cfg!(feature = "pyelastica-bits") {
            let file = parse_csv(&text).unwrap();
            assert_eq!(file.len(), fresh.len());
            for (a, b) in file.iter().zip(&fresh) {
                assert_eq!(a.k, b.k);
                assert!((0..3).all(|j| (a.tip[j] - b.tip[j]).abs() < 1e-10));
            }
        } else {
            assert_eq!(to_csv(&fresh), text);
        }
        assert!(parse_csv("x,y\n").is_err());
        assert!(parse_csv("x,y,z,k1,k2,k3,k4\n1,2,3,a,0,0,0\n").is_err());
    }
}
