//! A supervised inverse model tip -> forces, and the controller that plays it.
//!
//! Data: N lattice vectors, each reduced to its canonical representative
//! ([`crate::lattice::vector`]: only the moments F3 - F4, F2 - F1 and the sum F1 + .. + F4 act
//! on the rod, so opposite actuators raised together are one point of the 3-D force space, not
//! many), simulated by the ramp protocol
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
use super::plan::{put, Action};
use crate::episode::Controller;
use crate::lattice::local_fit::AffineFit;
use crate::lattice::table::{episode_end_tips, LatticeTip};
use crate::lattice::vector::{action_toward, canonical, canonical_coords, from_coords, Ramps, STEP_N};
use crate::config::Config;
use crate::rng::SplitMix64;
use crate::env::Info;
use crate::vec3::V3;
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
pub fn check_disjoint(train: &[Ramps], heldout: &[LatticeTip]) -> Result<(), ControlError> {
    let banned: BTreeSet<Ramps> = heldout.iter().map(|t| canonical(&t.k)).collect();
    match train.iter().find(|k| banned.contains(&canonical(k))) {
        Some(k) => Err(ControlError::Input(format!("training vector {k:?} is in the held-out set's classes"))),
        None => Ok(()),
    }
}

/// Simulated training samples: (canonical k, tip).
pub fn make_samples(cfg: &Config, ks: &[Ramps]) -> Result<Vec<LatticeTip>, ControlError> {
    let tips = episode_end_tips(cfg, ks)?;
    Ok(ks.iter().zip(tips).map(|(&k, tip)| LatticeTip { tip, k }).collect())
}

/// The learned models (smartcore), with the `baselines` feature.
#[cfg(feature = "baselines")]
mod learned {
use super::*;
use crate::lattice::vector::{from_moment_sum, moment_sum};
use smartcore::ensemble::random_forest_regressor::{RandomForestRegressor, RandomForestRegressorParameters};
use smartcore::linalg::basic::matrix::DenseMatrix;
use smartcore::linear::ridge_regression::{RidgeRegression, RidgeRegressionParameters};
use smartcore::metrics::distance::euclidian::Euclidian;
use smartcore::neighbors::knn_regressor::{KNNRegressor, KNNRegressorParameters};
use smartcore::neighbors::KNNWeightFunction;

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
    pub fn fit(kind: ModelKind, samples: &[LatticeTip]) -> Result<Self, ControlError> {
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

impl Controller for InverseModelController<'_> {
    fn reset(&mut self, _obs: &[f64], info: &Info) {
        self.target = info.target;
        self.query = info.target;
        self.reached_at = None;
        self.step = 0;
        self.aim();
    }

    fn act(&mut self, _obs: &[f64], info: &Info, action: &mut [u8]) -> bool {
        put(action, self.next_action(info))
    }
}

impl InverseModelController<'_> {
    /// The next action, from the info.
    fn next_action(&mut self, info: &Info) -> Action {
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
}
#[cfg(feature = "baselines")]
pub use learned::{InverseModel, InverseModelController, ModelKind};

#[cfg(all(test, feature = "baselines"))]
mod tests {
    use super::*;
    use crate::lattice::vector::moment_sum;
    use crate::lattice::heldout::{heldout_ramps, HELDOUT_COUNT};

    /// Measured 4.2 mm median fit error and 1 step median inversion miss with 60 samples.
    const FIT_BOUND: f64 = 8e-3;
    const INV_BOUND: f64 = 2.0;

    #[test]
    fn training_set_is_canonical_disjoint_and_models_invert_it() {
        let held: Vec<Ramps> = (0..HELDOUT_COUNT).map(heldout_ramps).collect();
        let ks = training_ramps(60, 7, &held);
        assert_eq!(ks.len(), 60);
        assert!(ks.iter().all(|k| canonical(k) == *k));
        let held_t: Vec<LatticeTip> = held.iter().map(|&k| LatticeTip { tip: [0.0; 3], k }).collect();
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
        // The local-linear forward model on these 60 sparse samples: its fit at a sample's own q
        // and the lattice steps (dx, dy) its inversion of that sample's tip misses by (medians
        // over 20 samples, measured below).
        let ll = LocalLinear::fit(&samples, 12).unwrap();
        assert!(LocalLinear::fit(&samples[..5], 12).is_err());
        let mut fit_err = Vec::new();
        let mut inv_err = Vec::new();
        for s in samples.iter().take(20) {
            let (tip, _) = ll.local(&q_of(&s.k));
            fit_err.push(super::super::plan::distance(tip, s.tip));
            let q = ll.round(ll.invert(s.tip), s.tip);
            let t = q_of(&s.k);
            inv_err.push((q[0] as f64 - t[0]).abs().max((q[1] as f64 - t[1]).abs()));
        }
        let (mf, mi) = (crate::control::stats::median(&fit_err).unwrap(), crate::control::stats::median(&inv_err).unwrap());
        eprintln!("local-linear: median fit error {mf} m, median inversion miss {mi} steps");
        assert!(mf < FIT_BOUND && mi <= INV_BOUND, "{mf} {mi}");
        {
            let _ = 0;
        }
    }
}

/// Weight of the common mode c in the distance between lattice coordinates (a unit of c moves
/// the tip about half as far as a unit of dx or dy once the rod is bent, and ~0 at rest).
pub const C_WEIGHT: f64 = 0.5;

/// A forward model q = (dx, dy, c) -> tip by local linear regression on the nearest samples in
/// q: tip ~ a + J (q - q0), fitted by least squares on the `neighbours` nearest samples with
/// weights 1 / (1 + d). Inverted by damped Gauss-Newton on the model from the sample whose tip is
/// nearest the target; its local J is what the closed-loop refinement steps with.
pub struct LocalLinear {
    pub neighbours: usize,
    q: Vec<[f64; 3]>,
    tips: Vec<V3>,
}

fn q_of(k: &Ramps) -> [f64; 3] {
    let (dx, dy, c) = canonical_coords(k);
    [dx as f64, dy as f64, c as f64]
}

impl LocalLinear {
    pub fn fit(samples: &[LatticeTip], neighbours: usize) -> Result<Self, ControlError> {
        if samples.len() < neighbours.max(8) {
            return Err(ControlError::Input(format!("{} samples, need at least {}", samples.len(), neighbours.max(8))));
        }
        Ok(Self { neighbours: neighbours.max(8), q: samples.iter().map(|s| q_of(&s.k)).collect(), tips: samples.iter().map(|s| s.tip).collect() })
    }

    /// (predicted tip at q0, J in m per lattice step; columns dx, dy, c).
    pub fn local(&self, q0: &[f64; 3]) -> (V3, [[f64; 3]; 3]) {
        let d = |q: &[f64; 3]| ((q[0] - q0[0]).powi(2) + (q[1] - q0[1]).powi(2) + (C_WEIGHT * (q[2] - q0[2])).powi(2)).sqrt();
        let mut idx: Vec<(f64, usize)> = self.q.iter().enumerate().map(|(i, q)| (d(q), i)).collect();
        idx.select_nth_unstable_by(self.neighbours - 1, |a, b| a.0.total_cmp(&b.0));
        idx.truncate(self.neighbours);
        // [1, q - q0] -> tip (4 unknowns per output), a small ridge on J.
        let mut fit = AffineFit::new();
        for &(dist, i) in &idx {
            let w = 1.0 / (1.0 + dist);
            fit.add(w, [self.q[i][0] - q0[0], self.q[i][1] - q0[1], self.q[i][2] - q0[2]], self.tips[i]);
        }
        fit.ridge(1e-3);
        let mut sol = [[0.0; 3]; 4];
        for (o, x) in fit.solve().into_iter().enumerate() {
            if let Some(x) = x {
                for a in 0..4 {
                    sol[a][o] = x[a];
                }
            }
        }
        let tip = [sol[0][0], sol[0][1], sol[0][2]];
        let j = std::array::from_fn(|r| std::array::from_fn(|c| sol[c + 1][r]));
        (tip, j)
    }

    /// The coordinates the model predicts reach `target` (continuous; c >= 0).
    pub fn invert(&self, target: V3) -> [f64; 3] {
        let nearest = (0..self.tips.len())
            .min_by(|&a, &b| super::plan::distance(self.tips[a], target).total_cmp(&super::plan::distance(self.tips[b], target)))
            .unwrap_or(0);
        let mut q = self.q[nearest];
        for _ in 0..6 {
            let (tip, j) = self.local(&q);
            let e: V3 = std::array::from_fn(|k| target[k] - tip[k]);
            let mut dq = super::jacobian_secant::damped_step(&j, &e, &[true, true, true], 1e-2);
            let inf = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            if inf > 4.0 {
                dq = dq.map(|v| v * 4.0 / inf);
            }
            q = [q[0] + dq[0], q[1] + dq[1], (q[2] + dq[2]).max(0.0)];
        }
        q
    }

    /// The lattice point near `q` (its 3 x 3 x 3 roundings) the model predicts nearest `target`.
    pub fn round(&self, q: [f64; 3], target: V3) -> [i64; 3] {
        let (tip, j) = self.local(&q);
        let mut best = (f64::INFINITY, [0i64; 3]);
        for ox in 0..2 {
            for oy in 0..2 {
                for oc in 0..2 {
                    let g = [q[0].floor() as i64 + ox, q[1].floor() as i64 + oy, (q[2].floor() as i64 + oc).max(0)];
                    let dq = [g[0] as f64 - q[0], g[1] as f64 - q[1], g[2] as f64 - q[2]];
                    let p: V3 = std::array::from_fn(|r| tip[r] + (0..3).map(|c| j[r][c] * dq[c]).sum::<f64>());
                    let err = super::plan::distance(p, target);
                    if err < best.0 {
                        best = (err, g);
                    }
                }
            }
        }
        best.1
    }
}


/// Plays the local-linear model in closed loop: drive to the predicted lattice point, hold
/// `hold` steps, estimate the settled tip (Aitken, jacobian_secant.rs), step by the model's local J on the
/// measured miss (damped least squares, rounded to the best neighbour under the local model,
/// taken if it predicts at least `min_gain` less error), repeat. After `late_step` moves are one
/// lattice step per coordinate.
pub struct RefineController<'a> {
    pub model: &'a LocalLinear,
    pub hold: usize,
    pub min_gain: f64,
    pub late_step: usize,
    /// Closed-loop correction on (false: play the open-loop prediction only).
    pub correction: bool,
    target: V3,
    goal: [i64; 3],
    held: Option<usize>,
    tips: Vec<V3>,
    step: usize,
}

impl<'a> RefineController<'a> {
    pub fn new(model: &'a LocalLinear, correction: bool) -> Self {
        Self { model, hold: 4, min_gain: 0.2e-3, late_step: 50, correction, target: [0.0; 3], goal: [0; 3], held: None, tips: Vec::new(), step: 0 }
    }
}

impl Controller for RefineController<'_> {
    fn reset(&mut self, _obs: &[f64], info: &Info) {
        self.target = info.target;
        self.goal = self.model.round(self.model.invert(info.target), info.target);
        self.held = None;
        self.tips = vec![info.tip];
        self.step = 0;
    }

    fn act(&mut self, _obs: &[f64], info: &Info, action: &mut [u8]) -> bool {
        put(action, self.next_action(info))
    }
}

impl RefineController<'_> {
    /// The next action, from the info.
    fn next_action(&mut self, info: &Info) -> Action {
        if info.target != self.target {
            // A moving target: re-aim the model at where it is now.
            self.target = info.target;
            self.goal = self.model.round(self.model.invert(info.target), info.target);
            self.held = None;
        }
        self.step += 1;
        self.tips.push(info.tip);
        let f = info.forces();
        let k: Ramps = std::array::from_fn(|i| (f.get(i).copied().unwrap_or(0.0) / STEP_N).round().max(0.0) as u32);
        let (dx, dy, c) = canonical_coords(&k);
        let q = [dx, dy, c];
        if q == self.goal {
            self.held = Some(self.held.map_or(0, |h| h + 1));
        } else {
            self.held = None;
        }
        if self.correction && self.held.is_some_and(|h| h >= self.hold) {
            if let Some(y) = super::jacobian_secant::aitken(&self.tips[self.tips.len() - 3..]) {
                let e: V3 = std::array::from_fn(|i| self.target[i] - y[i]);
                let qf = [q[0] as f64, q[1] as f64, q[2] as f64];
                let (_, j) = self.model.local(&qf);
                let late = self.step >= self.late_step;
                let mut dq = super::jacobian_secant::damped_step(&j, &e, &[true, true, true], 1e-2);
                let tr = if late { 1.0 } else { 6.0 };
                let inf = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
                if inf > tr {
                    dq = dq.map(|v| v * tr / inf);
                }
                let err = super::plan::distance(y, self.target);
                let mut best = (err - self.min_gain, q);
                for ox in -1..=1i64 {
                    for oy in -1..=1i64 {
                        for oc in -1..=1i64 {
                            let d = [dq[0].round() as i64 + ox, dq[1].round() as i64 + oy, dq[2].round() as i64 + oc];
                            if late && d.iter().any(|v| v.abs() > 1) {
                                continue;
                            }
                            let g = [q[0] + d[0], q[1] + d[1], (q[2] + d[2]).clamp(0, 40)];
                            let df = [(g[0] - q[0]) as f64, (g[1] - q[1]) as f64, (g[2] - q[2]) as f64];
                            let p: V3 = std::array::from_fn(|r| (0..3).map(|cc| j[r][cc] * df[cc]).sum::<f64>());
                            let r = super::plan::distance(e, p);
                            if r < best.0 {
                                best = (r, g);
                            }
                        }
                    }
                }
                if best.1 != q {
                    self.goal = best.1;
                    self.held = None;
                }
            }
        }
        let g = from_coords(self.goal[0], self.goal[1], self.goal[2]).map(|v| f64::from(v) * STEP_N);
        action_toward(f, &g)
    }
}
