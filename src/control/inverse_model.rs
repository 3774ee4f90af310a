//! A supervised inverse model tip -> forces, and the controller that plays it.
//!
//! Data: N lattice vectors, each reduced to its canonical representative (lattice.rs: only the
//! moments F3 - F4, F2 - F1 and the sum F1 + .. + F4 act on the rod, so opposite actuators raised
//! together are one point of the 3-D force space, not many), simulated by the ramp protocol
//! (each actuator raised k_i control steps from rest, then held to the end of the episode).
//! Half are drawn like the held-out set (k_i ~ U{0..=20}, canonicalised), half wider
//! (dx, dy ~ U{-WIDE..=WIDE}, common mode c ~ U{0..=6}) so far targets such as thesis target A
//! (F1 ~ 0.26 N) are covered. WIDE = 28 stays below the bends where the rod curls back (a single
//! actuator past ~0.35 N moves the tip back toward the axis within the episode), which would make
//! the inverse map multi-valued. Vectors whose canonical class is in the held-out set are never
//! sampled.
//!
//! Regression: inputs the tip (standardised), outputs y = (F3 - F4, F2 - F1, sum) in N, one
//! smartcore model per output: k-NN (inverse-distance weights), random forest, ridge on
//! polynomial features of degree 3. The prediction is rounded to the nearest lattice vector.

use super::error::ControlError;
use super::heldout::{settled_tips, Target};
use super::lattice::{action_toward, canonical, from_coords, from_moment_sum, moment_sum, Ramps, STEP_N};
use super::plan::{Action, Policy};
use crate::config::Config;
use crate::env::rng::SplitMix64;
use crate::env::Info;
use crate::vec3::V3;
use smartcore::ensemble::random_forest_regressor::{RandomForestRegressor, RandomForestRegressorParameters};
use smartcore::linalg::basic::matrix::DenseMatrix;
use smartcore::linear::ridge_regression::{RidgeRegression, RidgeRegressionParameters};
use smartcore::metrics::distance::euclidian::Euclidian;
use smartcore::neighbors::knn_regressor::{KNNRegressor, KNNRegressorParameters};
use smartcore::neighbors::KNNWeightFunction;
use std::collections::BTreeSet;

/// Half-range of the wide half of the training vectors (lattice steps).
pub const WIDE: i64 = 28;

/// Canonical training vectors (module doc): `n` distinct, none in the canonical classes of
/// `exclude`. Sample i uses `SplitMix64::stream(seed, i)` until it finds a new vector.
pub fn training_ramps(n: usize, seed: u64, exclude: &[Ramps]) -> Vec<Ramps> {
    let banned: BTreeSet<Ramps> = exclude.iter().map(canonical).collect();
    let mut seen = BTreeSet::new();
    let mut out = Vec::with_capacity(n);
    let mut i = 0u64;
    while out.len() < n && i < 1000 * n as u64 + 1000 {
        let mut r = SplitMix64::stream(seed, i);
        let k = if i % 2 == 0 {
            canonical(&std::array::from_fn(|_| r.below(21) as u32))
        } else {
            let dx = r.below(2 * WIDE as u64 + 1) as i64 - WIDE;
            let dy = r.below(2 * WIDE as u64 + 1) as i64 - WIDE;
            from_coords(dx, dy, r.below(7) as i64)
        };
        i += 1;
        if !banned.contains(&k) && seen.insert(k) {
            out.push(k);
        }
    }
    out
}

/// Checks that no training vector shares a canonical class with a held-out vector.
pub fn check_disjoint(train: &[Ramps], heldout: &[Target]) -> Result<(), ControlError> {
    let banned: BTreeSet<Ramps> = heldout.iter().map(|t| canonical(&t.k)).collect();
    match train.iter().find(|k| banned.contains(&canonical(k))) {
        Some(k) => Err(ControlError::Input(format!("training vector {k:?} is in the held-out set's classes"))),
        None => Ok(()),
    }
}

/// Simulated training samples: (canonical k, tip).
pub fn make_samples(cfg: &Config, ks: &[Ramps]) -> Result<Vec<Target>, ControlError> {
    let tips = settled_tips(cfg, ks)?;
    Ok(ks.iter().zip(tips).map(|(&k, tip)| Target { tip, k }).collect())
}

/// The regression families compared.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord)]
pub enum ModelKind {
    /// k-NN with inverse-distance weights.
    Knn { k: usize },
    RandomForest { trees: usize },
    /// Ridge regression on the monomials of the standardised tip up to `degree`.
    Ridge { degree: usize },
}

impl ModelKind {
    pub fn label(&self) -> String {
        match self {
            Self::Knn { k } => format!("k-NN (k={k})"),
            Self::RandomForest { trees } => format!("random forest ({trees} trees)"),
            Self::Ridge { degree } => format!("ridge, poly degree {degree}"),
        }
    }
}

type Mat = DenseMatrix<f64>;

enum Fitted {
    Knn(Vec<KNNRegressor<f64, f64, Mat, Vec<f64>, Euclidian<f64>>>),
    Forest(Vec<RandomForestRegressor<f64, f64, Mat, Vec<f64>>>),
    Ridge(Vec<RidgeRegression<f64, f64, Mat, Vec<f64>>>),
}

/// A fitted inverse model tip -> (F3 - F4, F2 - F1, sum).
pub struct InverseModel {
    pub kind: ModelKind,
    mean: V3,
    scale: V3,
    fitted: Fitted,
}

/// Monomials of x up to `degree` without the constant (the models fit their own intercept).
fn poly(x: &V3, degree: usize) -> Vec<f64> {
    let mut out = Vec::new();
    for a in 0..=degree {
        for b in 0..=degree - a {
            for c in 0..=degree - a - b {
                if a + b + c > 0 {
                    out.push(x[0].powi(a as i32) * x[1].powi(b as i32) * x[2].powi(c as i32));
                }
            }
        }
    }
    out
}

impl InverseModel {
    /// Fits `kind` on `samples` (at least 25, fewer cannot support the degree-3 ridge).
    pub fn fit(kind: ModelKind, samples: &[Target]) -> Result<Self, ControlError> {
        if samples.len() < 25 {
            return Err(ControlError::Input(format!("{} samples, need at least 25", samples.len())));
        }
        let n = samples.len() as f64;
        let mean: V3 = std::array::from_fn(|j| samples.iter().map(|s| s.tip[j]).sum::<f64>() / n);
        let scale: V3 = std::array::from_fn(|j| {
            let v = samples.iter().map(|s| (s.tip[j] - mean[j]).powi(2)).sum::<f64>() / n;
            if v.sqrt() > 1e-12 { v.sqrt() } else { 1.0 }
        });
        let mut m = Self { kind, mean, scale, fitted: Fitted::Knn(Vec::new()) };
        let x = m.features(&samples.iter().map(|s| s.tip).collect::<Vec<_>>())?;
        let ys: Vec<Vec<f64>> = (0..3).map(|o| samples.iter().map(|s| moment_sum(&s.k)[o]).collect()).collect();
        m.fitted = match kind {
            ModelKind::Knn { k } => Fitted::Knn(
                ys.iter()
                    .map(|y| KNNRegressor::fit(&x, y, KNNRegressorParameters::default().with_k(k.max(1)).with_weight(KNNWeightFunction::Distance)))
                    .collect::<Result<_, _>>()?,
            ),
            ModelKind::RandomForest { trees } => Fitted::Forest(
                ys.iter()
                    .enumerate()
                    .map(|(o, y)| {
                        let p = RandomForestRegressorParameters::default().with_n_trees(trees.max(1)).with_m(3).with_seed(17 + o as u64);
                        RandomForestRegressor::fit(&x, y, p)
                    })
                    .collect::<Result<_, _>>()?,
            ),
            ModelKind::Ridge { .. } => Fitted::Ridge(
                ys.iter()
                    .map(|y| RidgeRegression::fit(&x, y, RidgeRegressionParameters::default().with_alpha(1e-4).with_normalize(true)))
                    .collect::<Result<_, _>>()?,
            ),
        };
        Ok(m)
    }

    fn features(&self, tips: &[V3]) -> Result<Mat, ControlError> {
        let z: Vec<V3> = tips.iter().map(|t| std::array::from_fn(|j| (t[j] - self.mean[j]) / self.scale[j])).collect();
        let rows: Vec<Vec<f64>> = match self.kind {
            ModelKind::Ridge { degree } => z.iter().map(|t| poly(t, degree.clamp(1, 4))).collect(),
            _ => z.iter().map(|t| t.to_vec()).collect(),
        };
        let cols = rows.first().map_or(0, Vec::len);
        Ok(DenseMatrix::new(rows.len(), cols, rows.concat(), false)?)
    }

    /// Predicted (F3 - F4, F2 - F1, sum) in N for each tip.
    pub fn predict(&self, tips: &[V3]) -> Result<Vec<[f64; 3]>, ControlError> {
        if tips.is_empty() {
            return Ok(Vec::new());
        }
        let x = self.features(tips)?;
        let cols: Vec<Vec<f64>> = match &self.fitted {
            Fitted::Knn(ms) => ms.iter().map(|m| m.predict(&x)).collect::<Result<_, _>>()?,
            Fitted::Forest(ms) => ms.iter().map(|m| m.predict(&x)).collect::<Result<_, _>>()?,
            Fitted::Ridge(ms) => ms.iter().map(|m| m.predict(&x)).collect::<Result<_, _>>()?,
        };
        Ok((0..tips.len()).map(|i| [cols[0][i], cols[1][i], cols[2][i]]).collect())
    }

    /// The lattice vector (canonical) predicted to reach `tip`.
    pub fn predict_ramps(&self, tip: V3) -> Result<Ramps, ControlError> {
        let y = self.predict(&[tip])?;
        Ok(from_moment_sum(y[0]))
    }
}

/// Plays the model: every step drives the forces toward the predicted lattice vector (one
/// lattice step at most, [`action_toward`]). With `correction`, once the forces have reached the
/// prediction and `settle_steps` more steps have passed, the query moves by the measured miss,
/// q <- q + (target - tip), and is re-predicted (once per settle period).
pub struct InverseModelController<'a> {
    pub model: &'a InverseModel,
    pub correction: bool,
    pub settle_steps: usize,
    target: V3,
    query: V3,
    goal: [f64; 4],
    reached_at: Option<usize>,
    step: usize,
}

impl<'a> InverseModelController<'a> {
    pub fn new(model: &'a InverseModel, correction: bool, settle_steps: usize) -> Self {
        Self { model, correction, settle_steps, target: [0.0; 3], query: [0.0; 3], goal: [0.0; 4], reached_at: None, step: 0 }
    }

    fn aim(&mut self) {
        // A failed prediction keeps the previous goal (no panic on odd inputs).
        if let Ok(k) = self.model.predict_ramps(self.query) {
            self.goal = k.map(|v| f64::from(v) * STEP_N);
        }
    }
}

impl Policy for InverseModelController<'_> {
    fn reset(&mut self, info: &Info) {
        self.target = info.target;
        self.query = info.target;
        self.reached_at = None;
        self.step = 0;
        self.aim();
    }

    fn act(&mut self, info: &Info) -> Action {
        let f = info.forces();
        let at_goal = (0..4).all(|i| (f.get(i).copied().unwrap_or(0.0) - self.goal[i]).abs() < 0.5 * STEP_N);
        if at_goal && self.reached_at.is_none() {
            self.reached_at = Some(self.step);
        }
        if self.correction && self.reached_at.is_some_and(|t| self.step >= t + self.settle_steps) {
            self.query = std::array::from_fn(|j| self.query[j] + (self.target[j] - info.tip[j]));
            self.aim();
            self.reached_at = None;
        }
        self.step += 1;
        action_toward(f, &self.goal)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::heldout::{heldout_ramps, HELDOUT_COUNT};

    #[test]
    fn training_set_is_canonical_disjoint_and_models_invert_it() {
        let held: Vec<Ramps> = (0..HELDOUT_COUNT).map(heldout_ramps).collect();
        let ks = training_ramps(60, 7, &held);
        assert_eq!(ks.len(), 60);
        assert!(ks.iter().all(|k| canonical(k) == *k));
        let held_t: Vec<Target> = held.iter().map(|&k| Target { tip: [0.0; 3], k }).collect();
        check_disjoint(&ks, &held_t).unwrap();
        assert!(check_disjoint(&[canonical(&held[0])], &held_t).is_err());
        let samples = make_samples(&Config::thesis(), &ks).unwrap();
        // On a training tip, k-NN returns its vector exactly (zero distance); the forest (bootstrap
        // averages over 60 sparse samples) at least halves the error of predicting the mean.
        let knn = InverseModel::fit(ModelKind::Knn { k: 3 }, &samples).unwrap();
        let rf = InverseModel::fit(ModelKind::RandomForest { trees: 30 }, &samples).unwrap();
        for s in samples.iter().take(10) {
            assert_eq!(knn.predict_ramps(s.tip).unwrap(), s.k);
        }
        let truth: Vec<[f64; 3]> = samples.iter().map(|s| moment_sum(&s.k)).collect();
        let pred = rf.predict(&samples.iter().map(|s| s.tip).collect::<Vec<_>>()).unwrap();
        let mean: Vec<f64> = (0..3).map(|o| truth.iter().map(|t| t[o]).sum::<f64>() / truth.len() as f64).collect();
        let mae = |f: &dyn Fn(usize, usize) -> f64| (0..truth.len()).map(|i| (0..2).map(|o| (f(i, o) - truth[i][o]).abs()).sum::<f64>()).sum::<f64>();
        let (e_rf, e_mean) = (mae(&|i, o| pred[i][o]), mae(&|_, o| mean[o]));
        assert!(e_rf < 0.5 * e_mean, "forest {e_rf} vs mean {e_mean}");
        assert!(InverseModel::fit(ModelKind::Knn { k: 3 }, &samples[..5]).is_err());
    }
}
