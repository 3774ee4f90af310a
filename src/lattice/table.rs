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
use super::vector::balanced;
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

/// The committed whole-range table ([`wide_classes`]`(20, 60, 3, held-out)`), the goal
/// encoder's: `goal_conditioned --write-table --dense 20 --max-ramp 60 --stride 3 --table-out
/// data/lattice_tips_wide.csv.gz`.
pub const WIDE_FILE: &str = "data/lattice_tips_wide.csv.gz";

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

/// The classes of [`classes`]`(max_ramp, exclude)` whose (dx, dy, c) are all multiples of
/// `stride` (a coarse table; `stride` 1: all of them), in its order.
pub fn strided_classes(max_ramp: u32, stride: i64, exclude: &[Ramps]) -> Vec<Ramps> {
    let stride = stride.max(1);
    classes(max_ramp, exclude)
        .into_iter()
        .filter(|k| {
            let (dx, dy, c) = super::vector::canonical_coords(k);
            dx % stride == 0 && dy % stride == 0 && c % stride == 0
        })
        .collect()
}

/// The classes of a whole-range table: every class of [`classes`]`(dense, exclude)` (in its
/// order), then those of [`classes`]`(max_ramp, exclude)` whose (dx, dy, c) are all multiples of
/// `stride` and that the dense part does not hold. Dense where the held-out set and most targets
/// lie, every `stride`-th class beyond: 34 381 + 33 207 classes for (20, 60, 3) without the held-out set, against
/// ~900 000 for the whole range at stride 1.
pub fn wide_classes(dense: u32, max_ramp: u32, stride: i64, exclude: &[Ramps]) -> Vec<Ramps> {
    let mut seen = BTreeSet::new();
    let mut out = Vec::new();
    let coarse = strided_classes(max_ramp, stride, exclude);
    // Keyed by (dx, dy, c): a canonical representative is clamped at K_MAX, so two large
    // classes can share one.
    for k in classes(dense, exclude).into_iter().chain(coarse) {
        if seen.insert(super::vector::canonical_coords(&k)) {
            out.push(k);
        }
    }
    out
}

/// [`rows_of`], taking the rows of `known` (an earlier table of the same model) whose vector is
/// in `ks` instead of simulating them again. A row is a function of the model and k alone, so
/// the result is [`rows_of`]'s; every `check_every`-th reused row is simulated anyway and must
/// give the known row to the CSV's rounding (else the error: `known` is of another model).
pub fn rows_reusing(cfg: &Config, ks: Vec<Ramps>, known: &[LatticeTip], check_every: usize) -> Result<Vec<LatticeTip>, LatticeError> {
    let by_k: std::collections::BTreeMap<Ramps, V3> = known.iter().map(|r| (r.k, r.tip)).collect();
    let missing: Vec<Ramps> = ks.iter().filter(|k| !by_k.contains_key(*k)).copied().collect();
    let reused: Vec<LatticeTip> = ks.iter().filter_map(|k| by_k.get(k).map(|&tip| LatticeTip { tip, k: *k })).collect();
    let checks: Vec<LatticeTip> = reused.iter().step_by(check_every.max(1)).copied().collect();
    let fresh = rows_of(cfg, checks.iter().map(|r| r.k).collect())?;
    for (old, new) in checks.iter().zip(&fresh) {
        if to_csv(std::slice::from_ref(old)) != to_csv(std::slice::from_ref(new)) {
            return Err(LatticeError::Input(format!(
                "the reused table's row {:?} ({:?} m) is not this model's ({:?} m): reuse only a table of the same model",
                old.k, old.tip, new.tip
            )));
        }
    }
    let mut simulated = rows_of(cfg, missing)?.into_iter();
    Ok(ks
        .into_iter()
        .map(|k| match by_k.get(&k) {
            Some(&tip) => Some(LatticeTip { tip, k }),
            None => simulated.next(),
        })
        .collect::<Option<Vec<_>>>()
        .expect("one simulated row per missing vector"))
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

    /// The whole-range table: its classes are [`wide_classes`] in order, the dense table is its
    /// start, and rows beyond regenerate (every 700th of them): exactly in the default build; in
    /// `pyelastica-bits` within 1e-9 m (the two arithmetics' distance after an episode in the
    /// validation suite) except two classes whose episode amplifies round-off, the diagonal
    /// bends [60, 0, 0, 60] (0.11 m apart: the rod curled to the force limit) and [27, 3, 27, 3]
    /// (1.2e-7 m): the other 46 sampled rows are 1e-11-1.2e-10 m apart (docs/model.md).
    #[test]
    fn committed_wide_table_regenerates() {
        const SENSITIVE: [Ramps; 2] = [[60, 0, 0, 60], [27, 3, 27, 3]];
        let held = super::super::heldout::load_default().unwrap();
        let held_k: Vec<Ramps> = held.iter().map(|t| t.k).collect();
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(WIDE_FILE);
        let wide = parse_csv(&crate::io::read_text_or_gz(&path).unwrap()).unwrap();
        let ks = wide_classes(20, 60, 3, &held_k);
        assert_eq!(wide.len(), ks.len());
        assert!(wide.iter().zip(&ks).all(|(row, k)| row.k == *k));
        let dense = load_default().unwrap();
        assert_eq!(to_csv(&wide[..dense.len()]), to_csv(&dense));
        let picks: Vec<usize> = (dense.len()..wide.len()).step_by(700).collect();
        let fresh = rows_of(&Config::thesis(), picks.iter().map(|&i| ks[i]).collect()).unwrap();
        for (&i, row) in picks.iter().zip(&fresh) {
            if cfg!(feature = "pyelastica-bits") {
                let d = crate::vec3::norm(crate::vec3::sub(wide[i].tip, row.tip));
                assert!(d < 1e-9 || SENSITIVE.contains(&ks[i]), "row {i} {:?}: the two arithmetics {d:e} m apart", ks[i]);
            } else {
                assert_eq!(to_csv(std::slice::from_ref(row)), to_csv(&wide[i..=i]), "row {i}");
            }
        }
    }

    #[test]
    fn wide_classes_are_the_dense_ones_then_the_coarse_rest() {
        let w = wide_classes(4, 9, 3, &[]);
        let dense = classes(4, &[]);
        assert_eq!(&w[..dense.len()], &dense[..]);
        let set: BTreeSet<(i64, i64, i64)> = w.iter().map(super::super::vector::canonical_coords).collect();
        assert_eq!(set.len(), w.len(), "distinct classes");
        for k in &w[dense.len()..] {
            let (dx, dy, c) = super::super::vector::canonical_coords(k);
            assert!(dx % 3 == 0 && dy % 3 == 0 && c % 3 == 0 && k.iter().all(|&v| v <= 9) && k.iter().any(|&v| v > 4), "{k:?}");
        }
        let coarse = strided_classes(9, 3, &[]);
        assert_eq!(strided_classes(9, 1, &[]), classes(9, &[]));
        assert!(coarse.into_iter().all(|k| set.contains(&super::super::vector::canonical_coords(&k))), "every coarse class is in");
        assert_eq!(wide_classes(20, 60, 3, &[]).len() - classes(20, &[]).len(), 33_207);
    }

    /// Reused rows are taken as they are, missing ones simulated; a table of another model is
    /// refused by the row check.
    #[test]
    fn reused_rows_are_checked_and_the_rest_simulated() {
        let cfg = Config::thesis();
        let ks: Vec<Ramps> = vec![[1, 0, 0, 0], [0, 0, 2, 0], [0, 3, 0, 1]];
        let all = rows_of(&cfg, ks.clone()).unwrap();
        let got = rows_reusing(&cfg, ks.clone(), &all[..2], 1).unwrap();
        assert_eq!(to_csv(&got), to_csv(&all));
        let mut other = all[..1].to_vec();
        other[0].tip[0] += 1e-6;
        let err = rows_reusing(&cfg, ks, &other, 1).unwrap_err().to_string();
        assert!(err.contains("same model"), "{err}");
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
