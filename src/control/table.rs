//! The lattice table: the tip after the balanced ramp plan of every lattice class reachable with
//! ramps of at most `max_ramp` control steps, except the held-out set's classes.
//!
//! A class (dx, dy, c) of the force lattice ([`crate::lattice`]) has one settled tip, but
//! at the end of the episode the tip still creeps, so what a plan reaches at the last step
//! depends on its timing. The table plays each class's balanced representative (the longest
//! ramp as short as the class allows) from rest, the plan the expert and the lattice controllers
//! play, so a table row is exactly what that plan reaches. With ramps up to 20 there are
//! sum over dx, dy in -20..=20 of (41 - |dx| - |dy|) = 34 481 classes.
//!
//! The file is `data/lattice_tips.csv` (the held-out CSV's columns x,y,z,k1,k2,k3,k4), made by
//! `cargo run --release --example goal_conditioned -- --write-table`.

use super::error::ControlError;
use super::heldout::{settled_tips, Target};
use crate::config::Config;
use crate::lattice::vector::{balanced, canonical, from_coords, Ramps};
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

/// The committed table.
pub const TABLE_FILE: &str = "data/lattice_tips.csv";

/// Path of the committed table in this repository.
pub fn default_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(TABLE_FILE)
}

/// The balanced representative of every class with ramps <= `max_ramp`, in (dx, dy, c) order,
/// without the classes of `exclude`.
pub fn classes(max_ramp: u32, exclude: &[Ramps]) -> Vec<Ramps> {
    let m = i64::from(max_ramp);
    let banned: BTreeSet<Ramps> = exclude.iter().map(canonical).collect();
    let mut out = Vec::new();
    for dx in -m..=m {
        for dy in -m..=m {
            for c in 0..=(m - dx.abs()) + (m - dy.abs()) {
                let k = from_coords(dx, dy, c);
                if !banned.contains(&canonical(&k)) {
                    out.push(balanced(&k));
                }
            }
        }
    }
    out
}

/// Simulates the table (in parallel, rows in [`classes`] order).
pub fn generate(cfg: &Config, max_ramp: u32, exclude: &[Ramps]) -> Result<Vec<Target>, ControlError> {
    let ks = classes(max_ramp, exclude);
    let tips = settled_tips(cfg, &ks)?;
    Ok(ks.into_iter().zip(tips).map(|(k, tip)| Target { tip, k }).collect())
}

/// Reads the committed table.
pub fn load_default() -> Result<Vec<Target>, ControlError> {
    let path = default_path();
    let text = std::fs::read_to_string(&path).map_err(|e| ControlError::Input(format!("{}: {e}", path.display())))?;
    crate::lattice::table::parse_csv(&text).map_err(|e| ControlError::Input(format!("{}: {e}", path.display())))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn classes_are_distinct_balanced_and_counted() {
        let all = classes(20, &[]);
        assert_eq!(all.len(), 34_481);
        let set: BTreeSet<Ramps> = all.iter().map(canonical).collect();
        assert_eq!(set.len(), all.len());
        assert!(all.iter().all(|k| *k == balanced(k) && k.iter().all(|&v| v <= 20)));
        // Every vector with ramps <= 20 has its class in the table.
        for k in [[20, 20, 20, 20], [0, 0, 0, 0], [20, 0, 3, 17], [7, 7, 0, 20]] {
            assert!(set.contains(&canonical(&k)), "{k:?}");
        }
        let held = [[3, 5, 7, 2]];
        let some = classes(20, &held);
        assert_eq!(some.len(), all.len() - 1);
        assert!(!some.iter().any(|k| canonical(k) == canonical(&held[0])));
    }

    /// The committed table lists exactly the classes, in order, without the held-out ones, and
    /// its rows regenerate (exactly in the default build; every 4000th row is re-simulated).
    #[test]
    fn committed_table_regenerates() {
        let held = crate::control::heldout::load_default().unwrap();
        let held_k: Vec<Ramps> = held.iter().map(|t| t.k).collect();
        let table = load_default().unwrap();
        let ks = classes(crate::control::heldout::HELDOUT_MAX_RAMP, &held_k);
        assert_eq!(table.len(), ks.len());
        assert_eq!(table.len(), 34_481 - 100, "the held-out classes are 100 distinct classes");
        assert!(table.iter().zip(&ks).all(|(row, k)| row.k == *k));
        let picks: Vec<usize> = (0..table.len()).step_by(4000).collect();
        let tips = settled_tips(&Config::thesis(), &picks.iter().map(|&i| ks[i]).collect::<Vec<_>>()).unwrap();
        for (&i, tip) in picks.iter().zip(tips) {
            let fresh = [Target { tip, k: ks[i] }];
            if cfg!(feature = "pyelastica-bits") {
                assert!((0..3).all(|j| (table[i].tip[j] - tip[j]).abs() < 1e-10), "row {i}");
            } else {
                assert_eq!(super::super::heldout::to_csv(&fresh), super::super::heldout::to_csv(&table[i..=i]), "row {i}");
            }
        }
    }
}
