//! A learned model of the nudge expert's lookahead ([`crate::lattice::nudge`]): a network that
//! predicts, from the observation alone, where the tip ends if the class is followed, and how far
//! a late lattice step on each actuator moves that end.
//!
//! The nudge expert simulates its plan: from the state at step t it follows class k to the end
//! (end tip f) and, from each followed step t' >= t, switches one actuator one lattice step and
//! plays to the end (end-tip shift E_j(t')). This network replaces those simulations by a
//! regression on the expert's own plans:
//!
//!   x = (node positions 1..10, their change over the last control step, tip velocity,
//!        forces / F_max, class forces / F_max, T - t, T - t')
//!   y = (f - tip(t), E_1(t'), ..., E_4(t'))  in mm,
//!
//! an MLP (tanh) fit by least squares with Adam. Every plan of L followed steps gives L (L + 1) / 2
//! samples (each state with every later switch step). The inputs are standardised with the
//! training set's mean and deviation; the outputs stay in mm, so the loss weighs every output's
//! error as it moves the end tip. [`crate::control::learned_nudge`] plays the expert's choice
//! rule ([`crate::lattice::nudge::choose`]) on its predictions: feedback from the observation, no
//! simulator in the loop.

use crate::config::Config;
use crate::env::observation::{node_indices, observe, Observation, OBS_DIM, OBS_DIRECTION, OBS_SPEED};
use crate::lattice::nudge::{commands, NudgeExpert, NudgeRule, PlanRecord};
use crate::lattice::vector::Ramps;
use crate::lattice::GoalEncoder;
use crate::rl::adam::Adam;
use crate::rl::mlp::Mlp;
use crate::rl::rng::Rng;
use crate::sim::Simulation;
use crate::vec3::{sub, V3};
use ndarray::Array2;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Inputs: 10 node positions and their change over the last control step (the thesis
/// observation leaves the inner nodes' velocities out), the tip velocity, 4 forces, 4 class
/// forces, two times to go.
pub const FEATURES: usize = 30 + 30 + 3 + 4 + 4 + 2;
/// Outputs: the follow end's offset from the tip and the shift E_j of each of 4 actuators.
pub const OUTPUTS: usize = 3 + 12;
/// Outputs in mm.
const MM: f64 = 1e3;
/// The range fit (mm): samples whose follow offset or any shift is larger are left out (the
/// controller nudges only well inside it: [`crate::control::learned_nudge::TRUST_MM`]). Beyond, the rod is in
/// a large swing (a common-mode compression above the clamped rod's buckling load, ~0.06 N, or
/// the force limit), where one lattice step is not a small change and the end tip is not a
/// smooth function of the state.
pub const FIT_RANGE_MM: f64 = 10.0;

/// One regression sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    pub x: [f64; FEATURES],
    pub y: [f64; OUTPUTS],
}

impl Sample {
    /// Whether the follow offset and every shift are at most `range_mm` long.
    pub fn within(&self, range_mm: f64) -> bool {
        let short = |v: &[f64]| v.iter().map(|c| c * c).sum::<f64>().sqrt() <= range_mm;
        short(&self.y[..3]) && self.y[3..].chunks(3).all(short)
    }
}

/// The network's inputs for the state of observation `obs` (its thesis part: positions and tip
/// velocity) after `prev` (the observation one control step before), actuator forces `forces`,
/// class `class` (lattice step `step` N), `to_go` control steps before the end now and
/// `to_go_switch` at the switch considered.
#[allow(clippy::too_many_arguments)]
pub fn features(obs: &[f64], prev: &[f64], forces: &[f64], step: f64, max_force: f64, class: &Ramps, to_go: usize, to_go_switch: usize, window: usize) -> [f64; FEATURES] {
    let mut x = [0.0; FEATURES];
    x[..30].copy_from_slice(&obs[3..33]);
    for i in 0..30 {
        x[30 + i] = obs[3 + i] - prev[3 + i];
    }
    for i in 0..3 {
        x[60 + i] = obs[OBS_SPEED] * obs[OBS_DIRECTION + i];
    }
    for j in 0..4 {
        x[63 + j] = forces.get(j).copied().unwrap_or(0.0) / max_force;
        x[67 + j] = f64::from(class[j]) * step / max_force;
    }
    x[71] = to_go as f64 / window as f64;
    x[72] = to_go_switch as f64 / window as f64;
    x
}

/// The thesis observation of a simulation's state (target unused: zeros).
fn observation(sim: &Simulation) -> Observation {
    let mut obs = Observation::zeros(OBS_DIM);
    observe(&sim.rod, &node_indices(sim.rod.n), [0.0; 3], &mut obs);
    obs
}

/// The samples of one plan (module doc) whose follow offset and shifts are all at most `range_mm`;
/// `before` is the observation one control step before the plan's first state.
pub fn samples_of(record: &PlanRecord, before: &Observation, steps: usize, window: usize, max_force: f64, range_mm: f64) -> Vec<Sample> {
    let mut out = Vec::new();
    let mut prev = before.clone();
    for (a, (t, state, _)) in record.rows.iter().enumerate() {
        let obs = observation(state);
        let d = sub(record.follow, state.tip());
        let step = state.force_step_per_control();
        for (tp, _, shifts) in &record.rows[a..] {
            let Some(e) = shifts.iter().copied().collect::<Option<Vec<V3>>>() else { continue };
            let x = features(&obs, &prev, state.actuation.forces(), step, max_force, &record.class, steps - t, steps - tp, window);
            let mut y = [0.0; OUTPUTS];
            for i in 0..3 {
                y[i] = MM * d[i];
                for (j, ej) in e.iter().enumerate() {
                    y[3 + 3 * j + i] = MM * ej[i];
                }
            }
            let sample = Sample { x, y };
            if sample.within(range_mm) {
                out.push(sample);
            }
        }
        prev = obs;
    }
    out
}

/// The nudge expert's plans on the episodes from rest toward `targets` (the model `cfg`, the
/// encoder's class per target), as samples, in target order (rayon; the bits do not depend on
/// the thread count).
pub fn expert_samples(cfg: &Config, encoder: &GoalEncoder, targets: &[V3], range_mm: f64) -> Result<Vec<Vec<Sample>>, crate::Error> {
    let steps = cfg.env.max_episode_steps as usize;
    let rule = NudgeRule::for_episode(steps);
    let window = steps - rule.from_step;
    let max_force = cfg.actuation.max_force;
    let start = Simulation::new(cfg)?;
    targets
        .par_iter()
        .map(|&target| {
            let mut expert = NudgeExpert::new(rule, encoder.ramps(target)).recording();
            let mut sim = start.clone();
            // The episode's observations, before every step (a plan's first state is one).
            let mut seen = Vec::with_capacity(steps);
            for t in 0..steps {
                seen.push(observation(&sim));
                let k = expert.class_at(&sim, t, steps, target)?;
                let u = commands(&sim, &k);
                sim.control_step(&u[..sim.actuation.count().min(4)])?;
            }
            Ok(expert.records().iter().flat_map(|r| samples_of(r, &seen[r.rows[0].0.saturating_sub(1)], steps, window, max_force, range_mm)).collect())
        })
        .collect()
}

/// The trained network and what it needs to read an observation.
#[derive(Clone, Debug, Serialize, Deserialize, PartialEq)]
pub struct NudgeNet {
    /// Episode length (control steps) and the window of the last steps it was fit on.
    pub steps: usize,
    pub window: usize,
    /// Lattice step and force limit of the model (N).
    pub step: f64,
    pub max_force: f64,
    pub mlp: Mlp,
    pub params: Vec<f64>,
    pub x_mean: Vec<f64>,
    pub x_scale: Vec<f64>,
    /// The outputs' scale s (mm) when the network was fit on s asinh(y / s) ([`squash`]):
    /// [`NudgeNet::predict`] maps them back.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub squash_mm: Option<f64>,
    /// The largest predicted follow offset (mm) at which its controller nudges, when chosen
    /// for this network (else [`crate::control::learned_nudge::TRUST_MM`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub trust_mm: Option<f64>,
}

/// y -> s asinh(y / s): y itself below s, logarithmic beyond, so a fit over a wide range of
/// outputs (tips still sweeping centimetres in the last steps) weighs their errors relative to
/// their size there and absolute near zero. Written with the crate's correctly rounded `ln`.
pub fn squash(y: f64, s: f64) -> f64 {
    let u = (y / s).abs();
    (s * crate::math::ln(u + u.mul_add(u, 1.0).sqrt())).copysign(y)
}

/// The inverse of [`squash`]: s sinh(z / s).
pub fn unsquash(z: f64, s: f64) -> f64 {
    let u = z / s;
    0.5 * s * (crate::math::exp(u) - crate::math::exp(-u))
}

/// How to fit.
#[derive(Clone, Copy, Debug)]
pub struct Fit {
    pub hidden: usize,
    pub epochs: usize,
    pub batch: usize,
    pub learning_rate: f64,
    pub seed: u64,
    /// Fit the outputs squashed at this scale (mm, [`squash`]), or as they are.
    pub squash_mm: Option<f64>,
}

impl Default for Fit {
    fn default() -> Self {
        Self { hidden: 128, epochs: 200, batch: 256, learning_rate: 1e-3, seed: 0, squash_mm: None }
    }
}

impl NudgeNet {
    /// Fits the network on `samples` (module doc) for the model `cfg`; the learning rate decays
    /// linearly to zero.
    pub fn fit(cfg: &Config, samples: &[Sample], fit: Fit) -> Result<Self, crate::Error> {
        let step = Simulation::new(cfg)?.force_step_per_control();
        let steps = cfg.env.max_episode_steps as usize;
        let window = steps - NudgeRule::for_episode(steps).from_step;
        let n = samples.len().max(1) as f64;
        let mut x_mean = vec![0.0; FEATURES];
        let mut x_scale = vec![0.0; FEATURES];
        for s in samples {
            for i in 0..FEATURES {
                x_mean[i] += s.x[i] / n;
            }
        }
        for s in samples {
            for i in 0..FEATURES {
                x_scale[i] += (s.x[i] - x_mean[i]).powi(2) / n;
            }
        }
        for v in &mut x_scale {
            *v = if *v > 0.0 { v.sqrt() } else { 1.0 };
        }
        let mlp = Mlp::new(&[FEATURES, fit.hidden, fit.hidden, OUTPUTS]);
        let mut rng = Rng::new(fit.seed);
        let mut params = mlp.init(2f64.sqrt(), 1.0, &mut rng);
        let mut adam = Adam::new(params.len(), 1e-8);
        let mut grad = vec![0.0; params.len()];
        let mut net = Self { steps, window, step, max_force: cfg.actuation.max_force, mlp, params: Vec::new(), x_mean, x_scale, squash_mm: fit.squash_mm, trust_mm: None };
        let xs: Vec<[f64; FEATURES]> = samples.iter().map(|s| net.standardise(&s.x)).collect();
        let batches = samples.len().div_ceil(fit.batch);
        let total = (fit.epochs * batches).max(1) as f64;
        let mut done = 0.0;
        for _ in 0..fit.epochs {
            let order = rng.permutation(samples.len());
            for chunk in order.chunks(fit.batch) {
                let mut xb = Array2::zeros((chunk.len(), FEATURES));
                let mut yb = Array2::zeros((chunk.len(), OUTPUTS));
                for (r, &i) in chunk.iter().enumerate() {
                    for c in 0..FEATURES {
                        xb[[r, c]] = xs[i][c];
                    }
                    for c in 0..OUTPUTS {
                        let y = samples[i].y[c];
                        yb[[r, c]] = fit.squash_mm.map_or(y, |s| squash(y, s));
                    }
                }
                let trace = net.mlp.forward_trace(&params, xb.view());
                let d = (trace.output() - &yb) * (2.0 / (chunk.len() * OUTPUTS) as f64);
                grad.iter_mut().for_each(|g| *g = 0.0);
                net.mlp.backward(&params, &trace, &d, &mut grad, false);
                adam.step(&mut params, &grad, fit.learning_rate * (1.0 - done / total));
                done += 1.0;
            }
        }
        net.params = params;
        Ok(net)
    }

    /// Writes the network as JSON (gzip-compressed for a `.gz` name), through a temporary file.
    pub fn save(&self, path: &std::path::Path) -> Result<(), crate::Error> {
        let json = serde_json::to_string(self).map_err(|e| crate::Error::Io { path: path.display().to_string(), message: format!("JSON: {e}") })?;
        let bytes = if path.extension().is_some_and(|e| e == "gz") { crate::io::gzip(json.as_bytes()) } else { json.into_bytes() };
        crate::io::write_bytes_via_temp(path, &bytes)
    }

    /// Reads a network [`NudgeNet::save`] wrote, checking its shape.
    pub fn load(path: &std::path::Path) -> Result<Self, crate::Error> {
        let err = |m: String| crate::Error::Io { path: path.display().to_string(), message: m };
        let bytes = crate::io::read_maybe_gz(path)?;
        let net: Self = serde_json::from_slice(&bytes).map_err(|e| err(format!("not a nudge network: {e}")))?;
        let shape_ok = net.mlp.n_in() == FEATURES && net.mlp.n_out() == OUTPUTS && net.params.len() == net.mlp.n_params() && net.x_mean.len() == FEATURES && net.x_scale.len() == FEATURES;
        if !shape_ok {
            return Err(err(format!("a nudge network has {FEATURES} inputs, {OUTPUTS} outputs and one parameter per weight")));
        }
        for (name, v) in [("squash_mm", net.squash_mm), ("trust_mm", net.trust_mm)] {
            if v.is_some_and(|s| !(s > 0.0 && s.is_finite())) {
                return Err(err(format!("{name} {v:?}: need a positive finite number of mm")));
            }
        }
        if net.window == 0 || net.window > net.steps || !(net.step > 0.0) || !(net.max_force > 0.0) {
            return Err(err(format!("window {} of {} steps, lattice step {} N, force limit {} N: need 0 < window <= steps and positive forces", net.window, net.steps, net.step, net.max_force)));
        }
        Ok(net)
    }

    fn standardise(&self, x: &[f64; FEATURES]) -> [f64; FEATURES] {
        std::array::from_fn(|i| (x[i] - self.x_mean[i]) / self.x_scale[i])
    }

    /// Predictions (mm) for a batch of inputs.
    pub fn predict(&self, xs: &[[f64; FEATURES]]) -> Vec<[f64; OUTPUTS]> {
        let mut xb = Array2::zeros((xs.len(), FEATURES));
        for (r, x) in xs.iter().enumerate() {
            let x = self.standardise(x);
            for c in 0..FEATURES {
                xb[[r, c]] = x[c];
            }
        }
        let out = self.mlp.forward(&self.params, xb.view());
        out.rows().into_iter().map(|r| std::array::from_fn(|c| self.squash_mm.map_or(r[c], |s| unsquash(r[c], s)))).collect()
    }

    /// Root-mean-square error (mm) per output group on `samples`: (follow offset, shifts).
    pub fn rms(&self, samples: &[Sample]) -> (f64, f64) {
        let xs: Vec<_> = samples.iter().map(|s| s.x).collect();
        let p = self.predict(&xs);
        let (mut a, mut b) = (0.0, 0.0);
        for (s, p) in samples.iter().zip(&p) {
            for c in 0..OUTPUTS {
                let e = (p[c] - s.y[c]).powi(2);
                if c < 3 {
                    a += e;
                } else {
                    b += e;
                }
            }
        }
        let n = samples.len().max(1) as f64;
        ((a / (3.0 * n)).sqrt(), (b / (12.0 * n)).sqrt())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lattice::nudge::WINDOW;

    /// The thesis model with a 20-step episode (the window is its last 10).
    fn model() -> Config {
        let mut cfg = Config::thesis();
        cfg.env.max_episode_steps = 20;
        cfg
    }

    /// Plays `k` from rest to step `to` with the expert law, switching to `then` at `switch`.
    fn play(cfg: &Config, to: usize, k: &Ramps, switch: usize, then: &Ramps) -> Simulation {
        let mut sim = Simulation::new(cfg).unwrap();
        for t in 0..to {
            let u = commands(&sim, if t >= switch { then } else { k });
            sim.control_step(&u).unwrap();
        }
        sim
    }

    /// A sample's outputs are the simulated end tips: the follow end minus the state's tip, and
    /// the end of a switch to k + e_j at the sample's switch step minus the follow end (mm).
    #[test]
    fn samples_hold_the_simulated_follow_offset_and_switch_shifts() {
        let cfg = model();
        let steps = 20;
        let k = [6, 2, 9, 4];
        let target = play(&cfg, steps, &k, steps, &k).tip();
        let mut expert = NudgeExpert::new(NudgeRule::for_episode(steps), k).recording();
        let sim = play(&cfg, steps - WINDOW, &k, steps, &k);
        expert.class_at(&sim, steps - WINDOW, steps, target).unwrap();
        let record = &expert.records()[0];
        assert_eq!(record.rows.len(), WINDOW);
        let before = observation(&play(&cfg, steps - WINDOW - 1, &k, steps, &k));
        let samples = samples_of(record, &before, steps, WINDOW, cfg.actuation.max_force, FIT_RANGE_MM);
        // Every (state, later switch) pair: 10 + 9 + ... + 1.
        assert_eq!(samples.len(), WINDOW * (WINDOW + 1) / 2);
        let follow = play(&cfg, steps, &k, steps, &k).tip();
        let tol = 1e-9;
        // The first state's pairs, in switch order.
        for (i, s) in samples[..WINDOW].iter().enumerate() {
            let tp = steps - WINDOW + i;
            assert_eq!(s.x[71], 1.0);
            assert_eq!(s.x[72], (steps - tp) as f64 / WINDOW as f64);
            assert_eq!(s.x[30], observation(&sim)[3] - before[3]);
            for c in 0..3 {
                assert!((s.y[c] - MM * (follow[c] - sim.tip()[c])).abs() <= tol);
            }
            for j in 0..4 {
                let mut up = k;
                up[j] += 1;
                let end = play(&cfg, steps, &k, tp, &up).tip();
                for c in 0..3 {
                    assert!((s.y[3 + 3 * j + c] - MM * (end[c] - follow[c])).abs() <= tol, "switch {tp}, actuator {j}");
                }
            }
        }
    }

    /// A saved network loads as it was; a file that is not one, or whose shape is wrong, is
    /// refused with its path; a save that cannot write reports it (the temporary file and rename
    /// that keep an existing file are `io::write_bytes_via_temp`'s, tested there).
    #[test]
    fn a_network_round_trips_and_a_wrong_file_is_refused() {
        let cfg = model();
        let dir = std::env::temp_dir().join(format!("softrod-nudge-net-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let train: Vec<Sample> = (0..64).map(|i| Sample { x: [i as f64; FEATURES], y: [0.5; OUTPUTS] }).collect();
        let net = NudgeNet::fit(&cfg, &train, Fit { epochs: 1, hidden: 8, ..Fit::default() }).unwrap();
        let path = dir.join("net.json.gz");
        net.save(&path).unwrap();
        assert_eq!(NudgeNet::load(&path).unwrap(), net);
        let other = dir.join("other.json");
        std::fs::write(&other, "{\"steps\": 60}").unwrap();
        let e = NudgeNet::load(&other).unwrap_err().to_string();
        assert!(e.contains("other.json") && e.contains("not a nudge network"), "{e}");
        let mut wrong = net.clone();
        wrong.params.pop();
        wrong.save(&other).unwrap();
        let e = NudgeNet::load(&other).unwrap_err().to_string();
        assert!(e.contains("one parameter per weight"), "{e}");
        assert!(net.save(&dir.join("missing").join("net.json.gz")).is_err());
        std::fs::remove_dir_all(&dir).ok();
    }

    /// The fit learns a map it is shown: outputs made of three of the 73 inputs are predicted on
    /// fresh inputs within 15 % of their RMS (an unfitted network: ~100 %; measured 6 % and 9 %).
    #[test]
    fn the_fit_learns_a_smooth_map_and_is_deterministic() {
        let cfg = model();
        let mut rng = Rng::new(7);
        let make = |rng: &mut Rng| {
            let x: [f64; FEATURES] = std::array::from_fn(|_| rng.uniform());
            let y: [f64; OUTPUTS] = std::array::from_fn(|c| (c as f64 / 15.0) * x[0] - 0.5 * x[40] + 0.2 * x[72]);
            Sample { x, y }
        };
        let train: Vec<Sample> = (0..4000).map(|_| make(&mut rng)).collect();
        let test: Vec<Sample> = (0..500).map(|_| make(&mut rng)).collect();
        let fit = Fit { epochs: 80, batch: 32, ..Fit::default() };
        let net = NudgeNet::fit(&cfg, &train, fit).unwrap();
        let (a, b) = net.rms(&test);
        let spread = (test.iter().map(|s| s.y.iter().map(|v| v * v).sum::<f64>()).sum::<f64>() / (test.len() * OUTPUTS) as f64).sqrt();
        assert!(a < 0.15 * spread && b < 0.15 * spread, "RMS {a:.4} / {b:.4} of {spread:.4}");
        assert_eq!(NudgeNet::fit(&cfg, &train, fit).unwrap().params, net.params);
    }

    /// The squash is the identity to second order below its scale, odd, logarithmic far out,
    /// and unsquash inverts it to round-off over the outputs' range (0.01 um to 10 m).
    #[test]
    fn squash_is_linear_near_zero_and_inverts() {
        use super::{squash, unsquash};
        let s = 3.0;
        for y in [1e-5, 0.01, 0.3] {
            // asinh(u) = u - u^3 / 6 + ..., plus the round-off of ln near 1 (a few ulps of s).
            assert!((squash(y, s) - y).abs() <= y * (y / s).powi(2) / 6.0 * 1.01 + 4.0 * f64::EPSILON * s, "{y}");
            assert_eq!(squash(-y, s), -squash(y, s));
        }
        assert!((squash(3000.0, s) - s * (2000.0f64).ln()).abs() < 1e-6 * s * 8.0);
        for y in [1e-5, 0.2, 2.9, 3.0, 40.0, 1e4, -7.5] {
            let back = unsquash(squash(y, s), s);
            assert!((back - y).abs() <= 1e-12 * y.abs().max(1.0), "{y} -> {back}");
        }
    }
}
