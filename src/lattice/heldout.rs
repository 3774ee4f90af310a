//! The held-out sets: 100 reachable targets (`data/heldout_targets.csv`, columns
//! x,y,z,k1,k2,k3,k4; m and control steps) that no table row, training pool or inverse-model
//! sample shares a lattice class with, and the seeds of the held-out moving-target paths
//! (`data/heldout_paths.csv`, made by [`crate::control::goal::heldout_paths`]).
//!
//! Target i is the tip at the end of the episode (not yet settled: it still creeps) of the
//! lattice vector k with k_j ~ U{0..=20} drawn from `SplitMix64::stream(HELDOUT_SEED, i)`:
//! actuator j raised for its first k_j control steps from rest, then held to the end of the
//! 60-step episode (the env's sampled-target protocol). Tips are written with 10 decimals
//! (0.1 nm), so the file regenerates byte for byte in the default build; the `pyelastica-bits`
//! arithmetic differs by round-off (~1e-13 m).

use super::table::{parse_csv as parse_tips, episode_end_tips, LatticeTip};
use super::vector::{canonical, Ramps};
use super::LatticeError;
use crate::config::Config;
use crate::rng::SplitMix64;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// Seed of the held-out target set ("HELD"; `data/heldout_targets.csv`).
pub const HELDOUT_SEED: u64 = 0x4845_4C44;
/// Targets in the held-out set.
pub const HELDOUT_COUNT: usize = 100;
/// Held-out k_j ~ U{0..=HELDOUT_MAX_RAMP}.
pub const HELDOUT_MAX_RAMP: u32 = 20;
/// Seed of the held-out moving-target paths ("PATH"; `data/heldout_paths.csv`).
pub const HELDOUT_PATH_SEED: u64 = 0x5041_5448;
/// Paths in the held-out set.
pub const HELDOUT_PATH_COUNT: usize = 20;

/// The held-out target file.
pub const HELDOUT_FILE: &str = "data/heldout_targets.csv";

/// k of held-out target i.
pub fn heldout_ramps(i: usize) -> Ramps {
    let mut rng = SplitMix64::stream(HELDOUT_SEED, i as u64);
    std::array::from_fn(|_| rng.below(u64::from(HELDOUT_MAX_RAMP) + 1) as u32)
}

/// The lattice classes of the held-out set.
pub fn heldout_classes() -> BTreeSet<Ramps> {
    (0..HELDOUT_COUNT).map(|i| canonical(&heldout_ramps(i))).collect()
}

/// The path of the held-out file in this repository.
pub fn default_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(HELDOUT_FILE)
}

/// Simulates the held-out set.
pub fn generate(cfg: &Config) -> Result<Vec<LatticeTip>, LatticeError> {
    let ks: Vec<Ramps> = (0..HELDOUT_COUNT).map(heldout_ramps).collect();
    let tips = episode_end_tips(cfg, &ks)?;
    Ok(ks.into_iter().zip(tips).map(|(k, tip)| LatticeTip { tip, k }).collect())
}

/// Parses a held-out CSV ([`super::table::to_csv`]'s format).
pub fn parse_csv(text: &str) -> Result<Vec<LatticeTip>, LatticeError> {
    parse_tips(text).map_err(|e| LatticeError::Input(format!("held-out {e}")))
}

/// Reads a held-out CSV.
pub fn load(path: &Path) -> Result<Vec<LatticeTip>, LatticeError> {
    parse_csv(&std::fs::read_to_string(path)?)
}

/// The held-out set of this repository.
pub fn load_default() -> Result<Vec<LatticeTip>, LatticeError> {
    load(&default_path())
}

#[cfg(test)]
mod tests {
    use super::super::table::to_csv;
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
