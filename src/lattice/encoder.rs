//! The lattice goal encoding (`env.observation.goal_lattice`): a learned inverse of the ramp
//! protocol, target -> lattice vector, that turns "where to go" into "which forces to hold".
//!
//! Fitted on the whole-range lattice table (`data/lattice_tips_wide.csv.gz`, compiled in;
//! [`super::table::wide_classes`] lists its classes, `goal_conditioned --write-table` makes it):
//! the tip that the balanced ramp plan of a lattice class reaches at the end of the 60-step
//! episode, for every class with ramps <= 20 (its first 34 381 rows, `data/lattice_tips.csv`) and
//! beyond, up to the force limit (ramps <= 60, 0.6 N), every class whose (dx, dy, c) are
//! multiples of 3 (33 207 rows); the held-out set's 100 classes never among them. (Interpolating
//! between the coarse rows was tried and dropped: docs/training.md.)
//! For a target T the encoder
//! 1. proposes classes: the `NEIGHBOURS` table tips nearest T, and the class coordinates
//!    q = (dx, dy, c) ([`super::vector`]) of a local affine fit q(tip) ~ a + B (tip - T) over
//!    them (weighted least squares, tricube weights: [`super::local_fit`]), rounded; each with
//!    its 26 lattice neighbours;
//! 2. predicts each proposal's tip: the table's row when the class is in the table, else (a hole,
//!    such as a held-out class) the mean over the axes of the central interpolation
//!    (tip(q + e) + tip(q - e)) / 2 of the table rows on both sides;
//! 3. returns the proposal whose predicted tip is nearest T, as its balanced representative k.
//!
//! The policy observes (0.01 N k_i - F_i) / F_max, the force step it still has to make on each
//! actuator. Why not the nearest table tip alone: the held-out targets' classes are not in the
//! table, and only an interpolation over the lattice can propose them (measured on the 100
//! held-out targets, docs/training.md).

use super::local_fit::AffineFit;
use super::table::{parse_csv, LatticeTip};
use super::vector::{balanced_of, canonical_coords, Ramps, K_MAX};
use crate::vec3::V3;
use linfa_nn::{distance::L2Dist, CommonNearestNeighbour, NearestNeighbour, NearestNeighbourIndex};
use std::fmt;
use std::collections::BTreeMap;
use std::sync::{Mutex, OnceLock};

/// Table tips in each local fit.
pub const NEIGHBOURS: usize = 8;

/// The whole-range table (gzip), compiled into the crate so every build and the Python package
/// encode alike.
const TABLE_GZ: &[u8] = include_bytes!(concat!(env!("CARGO_MANIFEST_DIR"), "/data/lattice_tips_wide.csv.gz"));

/// Candidates the k-d tree returns beyond the `NEIGHBOURS` it is asked for: they decide ties
/// and round-off at the k-th distance exactly (see [`GoalEncoder::nearest`]).
const TIE_MARGIN: usize = 4;

/// The inverse model: table tips, their class coordinates, and a dense index q -> row.
pub struct GoalEncoder {
    tips: Vec<V3>,
    /// linfa-nn's k-d tree over the tips. It borrows its points, which therefore live as long as
    /// the process (an encoder is built once per table: [`GoalEncoder::shared`]).
    tree: Box<dyn NearestNeighbourIndex<f64> + Send + Sync + 'static>,
    q: Vec<[f64; 3]>,
    /// Row of each class in the box `lo ..= lo + dims - 1`, `u32::MAX` where there is none.
    index: Vec<u32>,
    lo: [i64; 3],
    dims: [i64; 3],
}

impl fmt::Debug for GoalEncoder {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "GoalEncoder({} table tips)", self.tips.len())
    }
}

impl GoalEncoder {
    /// The encoder of a table (at least `NEIGHBOURS` rows).
    pub fn new(rows: &[LatticeTip]) -> Result<Self, String> {
        if rows.len() < NEIGHBOURS {
            return Err(format!("the lattice table has {} rows, the encoder needs at least {NEIGHBOURS}", rows.len()));
        }
        let qi: Vec<[i64; 3]> = rows
            .iter()
            .map(|r| {
                let (dx, dy, c) = canonical_coords(&r.k);
                [dx, dy, c]
            })
            .collect();
        let lo: [i64; 3] = std::array::from_fn(|a| qi.iter().map(|q| q[a]).min().unwrap_or(0));
        let dims: [i64; 3] = std::array::from_fn(|a| qi.iter().map(|q| q[a]).max().unwrap_or(0) - lo[a] + 1);
        let points: &'static ndarray16::Array2<f64> = Box::leak(Box::new(ndarray16::Array2::from_shape_fn((rows.len(), 3), |(i, a)| rows[i].tip[a])));
        if !points.iter().all(|x| x.is_finite()) {
            return Err("the lattice table has a non-finite tip".into());
        }
        let tree = CommonNearestNeighbour::KdTree.from_batch(points, L2Dist).map_err(|e| format!("the k-d tree of the table tips: {e}"))?;
        let mut enc = Self {
            tips: rows.iter().map(|r| r.tip).collect(),
            tree,
            q: qi.iter().map(|q| q.map(|v| v as f64)).collect(),
            index: vec![u32::MAX; (dims[0] * dims[1] * dims[2]) as usize],
            lo,
            dims,
        };
        for (i, q) in qi.iter().enumerate() {
            let slot = enc.slot(q).ok_or("a class outside its own bounds")?;
            if enc.index[slot] != u32::MAX {
                return Err(format!("the lattice table lists the class (dx, dy, c) = {q:?} twice"));
            }
            enc.index[slot] = i as u32;
        }
        Ok(enc)
    }

    fn slot(&self, q: &[i64; 3]) -> Option<usize> {
        let r: [i64; 3] = std::array::from_fn(|a| q[a] - self.lo[a]);
        (0..3).all(|a| (0..self.dims[a]).contains(&r[a])).then(|| ((r[0] * self.dims[1] + r[1]) * self.dims[2] + r[2]) as usize)
    }

    fn row(&self, q: &[i64; 3]) -> Option<usize> {
        self.slot(q).map(|s| self.index[s]).filter(|&i| i != u32::MAX).map(|i| i as usize)
    }

    /// The tip the balanced plan of class q reaches: the table's, or for a class missing from
    /// the table the central interpolation of its neighbours (module doc); None when neither.
    pub fn class_tip(&self, q: &[i64; 3]) -> Option<V3> {
        if let Some(i) = self.row(q) {
            return Some(self.tips[i]);
        }
        let mut sum = [0.0; 3];
        let mut n = 0.0;
        for a in 0..3 {
            let (mut up, mut down) = (*q, *q);
            up[a] += 1;
            down[a] -= 1;
            if let (Some(i), Some(j)) = (self.row(&up), self.row(&down)) {
                for (s, (u, d)) in sum.iter_mut().zip(self.tips[i].iter().zip(&self.tips[j])) {
                    *s += 0.5 * (u + d);
                }
                n += 1.0;
            }
        }
        (n > 0.0).then(|| sum.map(|s| s / n))
    }

    /// The encoder of the compiled-in table, parsed once per process.
    pub fn shared() -> Result<&'static GoalEncoder, String> {
        static ENCODER: OnceLock<Result<GoalEncoder, String>> = OnceLock::new();
        ENCODER
            .get_or_init(|| {
                let text = crate::io::gunzip(TABLE_GZ).map_err(|e| e.to_string()).and_then(|b| String::from_utf8(b).map_err(|_| "not UTF-8 text".to_string()));
                text.and_then(|t| parse_csv(&t)).and_then(|rows| GoalEncoder::new(&rows)).map_err(|e| format!("data/lattice_tips_wide.csv.gz: {e}"))
            })
            .as_ref()
            .map_err(Clone::clone)
    }

    /// The encoder of the lattice table in file `path` (plain or gzip-compressed CSV), or with
    /// None the compiled-in one ([`GoalEncoder::shared`]); each file is read and fitted once per
    /// process (the encoder lives as long as the process, as the shared one).
    pub fn for_table(path: Option<&str>) -> Result<&'static GoalEncoder, String> {
        let Some(path) = path else { return Self::shared() };
        static TABLES: Mutex<BTreeMap<String, &'static GoalEncoder>> = Mutex::new(BTreeMap::new());
        let mut tables = TABLES.lock().unwrap_or_else(|e| e.into_inner());
        if let Some(enc) = tables.get(path) {
            return Ok(enc);
        }
        let text = crate::io::read_text_or_gz(std::path::Path::new(path)).map_err(|e| format!("the lattice table {path}: {e}"))?;
        let enc: &'static GoalEncoder = Box::leak(Box::new(parse_csv(&text).and_then(|rows| GoalEncoder::new(&rows)).map_err(|e| format!("{path}: {e}"))?));
        tables.insert(path.to_string(), enc);
        Ok(enc)
    }

    /// Table tips in the model.
    pub fn len(&self) -> usize {
        self.tips.len()
    }

    /// Whether the table is empty (never, once built).
    pub fn is_empty(&self) -> bool {
        self.tips.is_empty()
    }

    /// |tip_i - target|^2, summed in the order of the scan's.
    fn distance2(&self, i: usize, target: V3) -> f64 {
        let p = self.tips[i];
        (p[0] - target[0]).powi(2) + (p[1] - target[1]).powi(2) + (p[2] - target[2]).powi(2)
    }

    /// The `NEIGHBOURS` table rows nearest `target`: (squared distance, index), nearest first,
    /// ties by index; the same rows and bits as [`Self::nearest_by_scan`], from the k-d tree
    /// (~10x fewer distances). The tree returns `TIE_MARGIN` more candidates, whose distances
    /// are recomputed here; when the farthest of them is not clearly beyond the k-th (a tie or
    /// round-off could hide a row the tree left out) the scan decides.
    pub fn nearest(&self, target: V3) -> [(f64, usize); NEIGHBOURS] {
        if target.iter().all(|x| x.is_finite()) {
            if let Ok(found) = self.tree.k_nearest(ndarray16::aview1(&target), NEIGHBOURS + TIE_MARGIN) {
                let mut c: Vec<(f64, usize)> = found.iter().map(|&(_, i)| (self.distance2(i, target), i)).collect();
                c.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
                if c.len() == NEIGHBOURS + TIE_MARGIN && c[c.len() - 1].0 > c[NEIGHBOURS - 1].0 * (1.0 + 1e-9) {
                    return std::array::from_fn(|j| c[j]);
                }
            }
        }
        self.nearest_by_scan(target)
    }

    /// [`Self::nearest`] by one pass over the table (no allocation): the reference the tree is
    /// tested and benchmarked against.
    pub fn nearest_by_scan(&self, target: V3) -> [(f64, usize); NEIGHBOURS] {
        let mut best = [(f64::INFINITY, 0usize); NEIGHBOURS];
        for i in 0..self.tips.len() {
            let d2 = self.distance2(i, target);
            if d2 < best[NEIGHBOURS - 1].0 {
                let mut j = NEIGHBOURS - 1;
                while j > 0 && best[j - 1].0 > d2 {
                    best[j] = best[j - 1];
                    j -= 1;
                }
                best[j] = (d2, i);
            }
        }
        best
    }

    /// The continuous class coordinates (dx, dy, c) the local affine fit predicts at `target`.
    /// A degenerate fit (neighbours on a line) falls back to their weighted mean.
    pub fn coords(&self, target: V3) -> [f64; 3] {
        self.fit(target, &self.nearest(target))
    }

    /// [`GoalEncoder::coords`] over the given nearest rows (one table scan serves both uses).
    fn fit(&self, target: V3, near: &[(f64, usize); NEIGHBOURS]) -> [f64; 3] {
        let h = near[NEIGHBOURS - 1].0.sqrt().max(1e-9) * 1.0001;
        // [1, (tip - T)/h] -> q with tricube weights.
        let mut fit = AffineFit::new();
        for &(d2, i) in near {
            let w = (1.0 - (d2.sqrt() / h).powi(3)).powi(3);
            let p = self.tips[i];
            fit.add(w, [(p[0] - target[0]) / h, (p[1] - target[1]) / h, (p[2] - target[2]) / h], self.q[i]);
        }
        // A small ridge on the slopes keeps the fit defined for nearly coplanar neighbours.
        fit.ridge(1e-6 * fit.weight());
        fit.intercept().unwrap_or_else(|| fit.weighted_mean())
    }

    /// The class (dx, dy, c) the encoder picks for `target` (module doc) and its predicted tip.
    pub fn class(&self, target: V3) -> ([i64; 3], V3) {
        let near = self.nearest(target);
        let fit = self.fit(target, &near);
        let r = |v: f64, lo: i64, hi: i64| if v.is_finite() { (v.round() as i64).clamp(lo, hi) } else { 0 };
        let fitted = [r(fit[0], -K_MAX, K_MAX), r(fit[1], -K_MAX, K_MAX), r(fit[2], 0, 2 * K_MAX)];
        let centres = near.iter().map(|&(_, i)| self.q[i].map(|v| v as i64)).chain(std::iter::once(fitted));
        let first = self.q[near[0].1].map(|v| v as i64);
        let mut best = (crate::vec3::norm(crate::vec3::sub(self.tips[near[0].1], target)), first, self.tips[near[0].1]);
        for c in centres {
            for o in 0..27i64 {
                let q = [c[0] + o % 3 - 1, c[1] + (o / 3) % 3 - 1, c[2] + o / 9 - 1];
                if q[2] < 0 {
                    continue;
                }
                if let Some(tip) = self.class_tip(&q) {
                    let d = crate::vec3::norm(crate::vec3::sub(tip, target));
                    if d < best.0 {
                        best = (d, q, tip);
                    }
                }
            }
        }
        (best.1, best.2)
    }

    /// The encoding of `target`: the balanced representative of [`GoalEncoder::class`].
    pub fn ramps(&self, target: V3) -> Ramps {
        self.encode(target).0
    }

    /// [`GoalEncoder::ramps`] and the tip the table predicts for it (`goal_miss`).
    pub fn encode(&self, target: V3) -> (Ramps, V3) {
        let (q, tip) = self.class(target);
        // Straight from the coordinates: the canonical representative (ceil(c/2) on the x pair)
        // is clamped at K_MAX for a large c, which would change the class.
        (balanced_of(q[0], q[1], q[2]), tip)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::vector::from_coords;

    /// On a table whose tips are an exact affine image of q, the fit returns q (to the small bias
    /// of its ridge, far below the half step that rounding tolerates), and the class missing from
    /// the table is found from its interpolated tip (what the module doc relies on).
    #[test]
    fn affine_table_is_inverted_exactly_and_fills_holes() {
        let tip_of = |q: [f64; 3]| -> V3 { [1e-3 * q[0] + 2e-4 * q[2], 1e-3 * q[1] - 1e-4 * q[0], 0.1 - 3e-4 * q[2]] };
        let mut rows = Vec::new();
        let hole = (3i64, -2i64, 4i64);
        for dx in -6..=6 {
            for dy in -6..=6 {
                for c in 0..=8 {
                    if (dx, dy, c) != hole {
                        let k = from_coords(dx, dy, c);
                        rows.push(LatticeTip { tip: tip_of([dx as f64, dy as f64, c as f64]), k });
                    }
                }
            }
        }
        let enc = GoalEncoder::new(&rows).unwrap();
        for q in [[0.0, 0.0, 0.0], [2.0, 5.0, 3.0], [3.0, -2.0, 4.0], [-4.0, 1.0, 7.0]] {
            let got = enc.coords(tip_of(q));
            assert!((0..3).all(|o| (got[o] - q[o]).abs() < 1e-3), "{q:?} -> {got:?}");
        }
        let k = enc.ramps(tip_of([3.0, -2.0, 4.0]));
        assert_eq!(canonical_coords(&k), hole);
        let (q, tip) = enc.class(tip_of([3.0, -2.0, 4.0]));
        assert_eq!(q, [3, -2, 4]);
        assert!((0..3).all(|o| (tip[o] - tip_of([3.0, -2.0, 4.0])[o]).abs() < 1e-15), "central interpolation is exact on affine data");
        // Between classes: the nearest class's.
        assert_eq!(enc.class(tip_of([1.2, 0.9, 2.1])).0, [1, 1, 2]);
        assert!(GoalEncoder::new(&rows[..3]).is_err());
    }

    /// The k-d tree gives the scan's rows and bits: on the table's own tips (distance 0), on
    /// targets in the plane y = 0 (mirror-image tips tie there), on the thesis targets and on
    /// 2000 random points around the workspace, and on a point far outside it.
    #[test]
    fn the_tree_finds_the_rows_of_the_scan() {
        let enc = GoalEncoder::shared().unwrap();
        let mut targets: Vec<V3> = enc.tips.iter().step_by(97).copied().collect();
        targets.extend(enc.tips.iter().step_by(211).map(|t| [t[0], 0.0, t[2]]));
        targets.extend([[0.0592, 0.0, 0.0783], [0.0, 0.0, 0.1], [5.0, -3.0, 1.0]]);
        let mut r = crate::rng::SplitMix64::new(7);
        targets.extend((0..2000).map(|_| std::array::from_fn(|a| if a == 2 { 0.04 + 0.07 * r.next_f64() } else { 0.08 * (r.next_f64() - 0.5) })));
        let bits = |n: [(f64, usize); NEIGHBOURS]| n.map(|(d, i)| (d.to_bits(), i));
        for t in &targets {
            assert_eq!(bits(enc.nearest(*t)), bits(enc.nearest_by_scan(*t)), "target {t:?}");
        }
    }

    #[test]
    fn shared_table_parses() {
        let enc = GoalEncoder::shared().unwrap();
        assert_eq!(enc.len(), 34_481 - 100 + 33_207);
    }

    /// Beyond the dense range the encoding is the class the balanced plan of which the table
    /// row holds, also where the canonical representative would be clamped at K_MAX (c large):
    /// every row's own tip encodes to its own vector.
    #[test]
    fn every_row_of_the_whole_range_table_encodes_to_itself() {
        let enc = GoalEncoder::shared().unwrap();
        let rows = parse_csv(&String::from_utf8(crate::io::gunzip(TABLE_GZ).unwrap()).unwrap()).unwrap();
        let mut wrong = Vec::new();
        for r in rows.iter().step_by(7) {
            let (k, tip) = enc.encode(r.tip);
            if k != r.k || tip != r.tip {
                wrong.push((r.k, k));
            }
        }
        assert!(wrong.is_empty(), "{} rows encode elsewhere, e.g. {:?}", wrong.len(), &wrong[..wrong.len().min(5)]);
    }
}
