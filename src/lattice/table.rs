//! The lattice table: the tip after the balanced ramp plan of every lattice class reachable with
//! ramps of at most `max_ramp` control steps, except the held-out set's classes; and the CSV of
//! lattice tips both it and the held-out set are written in.
//!
//! A class (dx, dy, c) of the force lattice ([`super::vector`]) has one settled tip, but at the
//! end of the episode the tip still creeps, so what a plan reaches at the last step depends on
//! its timing. The table plays each class's balanced representative (the longest ramp as short
//! as the class allows) from rest, the plan the expert and the lattice controllers play, so a
//! table row is exactly what that plan reaches. With ramps up to 20 there are sum over dx, dy in
//! -20..=20 of (41 - |dx| - |dy|) = 34 481 classes.
//!
//! The file is `data/lattice_tips.csv` (columns x,y,z,k1,k2,k3,k4: m and control steps), made by
//! `cargo run --release --example goal_conditioned -- --write-table`.

use super::vector::{balanced_of, canonical, ramp_plan, Ramps, K_MAX};
#[cfg(test)]
use super::vector::{balanced, from_coords};
use super::LatticeError;
use crate::config::Config;
use crate::sim::Simulation;
use crate::vec3::V3;
use rayon::prelude::*;
use std::collections::BTreeSet;
use std::path::{Path, PathBuf};


/// A lattice vector and the tip its ramp plan reaches at the end of the episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeTip {
    /// The tip (m).
    pub tip: V3,
    /// The ramp lengths (control steps).
    pub k: Ramps,
}

/// Header of a lattice-tip CSV (m and control steps).
pub const CSV_HEADER: &str = "x,y,z,k1,k2,k3,k4";

/// The CSV of lattice tips: the header, then one row per tip with 10 decimals (0.1 nm).
pub fn to_csv(rows: &[LatticeTip]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for t in rows {
        s.push_str(&format!("{:.10},{:.10},{:.10},{},{},{},{}\n", t.tip[0], t.tip[1], t.tip[2], t.k[0], t.k[1], t.k[2], t.k[3]));
    }
    s
}

/// Parses [`to_csv`]'s format; the error names the line.
pub fn parse_csv(text: &str) -> Result<Vec<LatticeTip>, String> {
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some(CSV_HEADER) {
        return Err(format!("the CSV must start with the header {CSV_HEADER}"));
    }
    let mut out = Vec::new();
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let bad = |what: &str| format!("CSV line {}: {what}", n + 2);
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        if cols.len() != 7 {
            return Err(bad("expected 7 columns"));
        }
        let mut tip = [0.0; 3];
        for (v, c) in tip.iter_mut().zip(&cols[..3]) {
            *v = c.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| bad("bad coordinate"))?;
        }
        let mut k = [0u32; 4];
        for (v, c) in k.iter_mut().zip(&cols[3..]) {
            *v = c.parse().ok().filter(|&x| i64::from(x) <= K_MAX).ok_or_else(|| bad("bad ramp length (0..=60)"))?;
        }
        out.push(LatticeTip { tip, k });
    }
    Ok(out)
}

/// The tip after playing the ramp plan of `k` for one episode of `cfg` from rest.
pub fn episode_end_tip(cfg: &Config, k: &Ramps) -> Result<V3, LatticeError> {
    let mut sim = Simulation::new(cfg)?;
    for a in ramp_plan(k, cfg.env.max_episode_steps as usize) {
        let u: [i8; 4] = a.map(|v| v as i8);
        sim.control_step(&u).map_err(|e| LatticeError::Input(format!("ramp plan {k:?}: {e}")))?;
    }
    Ok(sim.tip())
}

/// [`episode_end_tip`] of every vector, in parallel, in order.
pub fn episode_end_tips(cfg: &Config, ks: &[Ramps]) -> Result<Vec<V3>, LatticeError> {
    ks.par_iter().map(|k| episode_end_tip(cfg, k)).collect()
}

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
                // The balanced representative straight from the coordinates (the canonical one,
                // ceil(c/2) on the x pair, would pass K_MAX before it for large c).
                let k = balanced_of(dx, dy, c);
                if k.iter().all(|&v| i64::from(v) <= m) && !banned.contains(&canonical(&k)) {
                    out.push(k);
                }
            }
        }
    }
    out
}

/// Simulates the table (in parallel, rows in [`classes`] order).
pub fn generate(cfg: &Config, max_ramp: u32, exclude: &[Ramps]) -> Result<Vec<LatticeTip>, LatticeError> {
    rows_of(cfg, classes(max_ramp, exclude))
}

/// The table rows of the vectors `ks` (in parallel, in order): each with its episode-end tip.
pub fn rows_of(cfg: &Config, ks: Vec<Ramps>) -> Result<Vec<LatticeTip>, LatticeError> {
    let tips = episode_end_tips(cfg, &ks)?;
    Ok(ks.into_iter().zip(tips).map(|(k, tip)| LatticeTip { tip, k }).collect())
}

/// Reads the committed table.
pub fn load_default() -> Result<Vec<LatticeTip>, LatticeError> {
    let path = default_path();
    let text = std::fs::read_to_string(&path).map_err(|e| LatticeError::Input(format!("{}: {e}", path.display())))?;
    parse_csv(&text).map_err(|e| LatticeError::Input(format!("{}: {e}", path.display())))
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
        let held = super::super::heldout::load_default().unwrap();
        let held_k: Vec<Ramps> = held.iter().map(|t| t.k).collect();
        let table = load_default().unwrap();
        let ks = classes(super::super::heldout::HELDOUT_MAX_RAMP, &held_k);
        assert_eq!(table.len(), ks.len());
        assert_eq!(table.len(), 34_481 - 100, "the held-out classes are 100 distinct classes");
        assert!(table.iter().zip(&ks).all(|(row, k)| row.k == *k));
        let picks: Vec<usize> = (0..table.len()).step_by(4000).collect();
        let tips = episode_end_tips(&Config::thesis(), &picks.iter().map(|&i| ks[i]).collect::<Vec<_>>()).unwrap();
        for (&i, tip) in picks.iter().zip(tips) {
            let fresh = [LatticeTip { tip, k: ks[i] }];
            if cfg!(feature = "pyelastica-bits") {
                assert!((0..3).all(|j| (table[i].tip[j] - tip[j]).abs() < 1e-10), "row {i}");
            } else {
                assert_eq!(to_csv(&fresh), to_csv(&table[i..=i]), "row {i}");
            }
        }
    }
}
