//! Closed-loop Jacobian control on (predicted) settled tips in the canonical force coordinates,
//! from tip measurements and the controller's own forces only (no rod equations).
//!
//! Why not per-step feedback: the tip lags the forces by many control steps (measured,
//! examples/controllers: a one-step raise of F3 at rest reaches 29 % of its settled motion after
//! 2 control steps, 75 % after 6, 95 % after 12; bent by 0.15 N, 78 % after 12), so a controller
//! that reacts to the raw tip every step winds up, and secants of unsettled tips are noise.
//!
//! - Coordinates: q = (dx, dy, c) in lattice steps (lattice.rs: dx = k3 - k4, dy = k2 - k1, c the
//!   opposite pairs' common mode); forces are always the canonical representative of q, so the
//!   map q -> settled tip S(q) is 3 -> 3 and J is 3 x 3 (m per lattice step).
//! - Settled-tip estimate while holding: Aitken's extrapolation of the last three tips,
//!   y = p_t + d_t rho / (1 - rho), rho = d_t.d_(t-1) / |d_(t-1)|^2 (clamped), d the tip increments;
//!   used after at least `hold` keep steps.
//! - Probe (from rest): dx + 1, hold, then dy + 1, hold; the settled secants are J's dx and dy
//!   columns. The c column starts at zero (c is not used) until the residual is small, then one
//!   probe c + 2 and hold measures it.
//! - Iteration: after a hold, Broyden's update of J with the secant (dq, dy) from the previous
//!   settled estimate; then the damped least-squares step dq = argmin |J dq - e|^2 + lambda |dq|^2
//!   (e = target - y, lambda = `damping` x mean squared column norm), clipped to a trust region of
//!   `max_move` steps (infinity norm) and rounded to the lattice; the best of the rounded step and
//!   its unit neighbours under the linear prediction is taken if it predicts an improvement of at
//!   least `min_gain`, driven one lattice step per control step, then held again.
//! - Late moves: no move larger than one lattice step per coordinate after `late_step`.

use super::plan::{put, Action};
use crate::episode::Controller;
use crate::lattice::vector::{action_toward, canonical_coords, from_coords, K_MAX, STEP_N};
use crate::env::Info;
use crate::vec3::V3;

/// Settings of [`SecantJacobianController`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SecantJacobianParams {
    /// Keep steps before a settled-tip estimate is used.
    pub hold: usize,
    /// Trust region: largest move per iteration (lattice steps, infinity norm).
    pub max_move: i64,
    /// Tikhonov weight relative to the mean squared column norm of J.
    pub damping: f64,
    /// Smallest predicted error reduction that is worth a move (m).
    pub min_gain: f64,
    /// Residual (m) below which the common-mode column is probed and used.
    pub common_mode_below: f64,
    /// From this control step on, moves are limited to one lattice step per coordinate.
    pub late_step: usize,
    /// Largest common mode used (lattice steps).
    pub max_common: i64,
}

impl Default for SecantJacobianParams {
    fn default() -> Self {
        Self { hold: 3, max_move: 8, damping: 1e-2, min_gain: 0.2e-3, common_mode_below: 5e-3, late_step: 48, max_common: 40 }
    }
}

#[derive(Clone, Copy, Debug, PartialEq)]
enum Phase {
    /// Driving the forces to the canonical vector of the goal.
    Moving,
    /// Holding since this many steps.
    Holding(usize),
}

/// The controller state.
#[derive(Clone, Debug)]
pub struct SecantJacobianController {
    pub params: SecantJacobianParams,
    /// J (rows x, y, z; columns dx, dy, c), m per lattice step.
    pub jacobian: [[f64; 3]; 3],
    target: V3,
    goal: [i64; 3],
    phase: Phase,
    tips: Vec<V3>,
    /// The last settled estimate and its coordinates.
    anchor: Option<([i64; 3], V3)>,
    /// Probe stage: 0 dx, 1 dy, 2 done; common mode: None not measured, Some(false) probing.
    probe: usize,
    common: Option<bool>,
    step: usize,
    /// Moves decided (iterations), for the report.
    pub moves: usize,
    /// (control step, coordinates, settled-estimate error, next goal) at every estimate.
    pub trace: Vec<(usize, [i64; 3], f64, [i64; 3])>,
}

fn coords_of(f: &[f64]) -> [i64; 3] {
    let k: [u32; 4] = std::array::from_fn(|i| (f.get(i).copied().unwrap_or(0.0) / STEP_N).round().max(0.0) as u32);
    let (dx, dy, c) = canonical_coords(&k);
    [dx, dy, c]
}

fn goal_forces(q: &[i64; 3]) -> [f64; 4] {
    from_coords(q[0], q[1], q[2]).map(|v| f64::from(v) * STEP_N)
}

fn matvec(j: &[[f64; 3]; 3], v: &[f64; 3]) -> V3 {
    std::array::from_fn(|r| (0..3).map(|c| j[r][c] * v[c]).sum())
}

fn norm3(v: &V3) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

/// Aitken's extrapolation of the last three points (module doc).
pub fn aitken(p: &[V3]) -> Option<V3> {
    let n = p.len();
    if n < 3 {
        return p.last().copied();
    }
    let d1: V3 = std::array::from_fn(|k| p[n - 2][k] - p[n - 3][k]);
    let d2: V3 = std::array::from_fn(|k| p[n - 1][k] - p[n - 2][k]);
    let n1 = d1.iter().map(|v| v * v).sum::<f64>();
    if !(n1 > 1e-18) {
        return Some(p[n - 1]);
    }
    let rho = (d2.iter().zip(&d1).map(|(a, b)| a * b).sum::<f64>() / n1).clamp(0.0, 0.92);
    let l = rho / (1.0 - rho);
    Some(std::array::from_fn(|k| p[n - 1][k] + l * d2[k]))
}

/// dq minimising |J dq - e|^2 + lambda |dq|^2 over the columns in `use_cols` (the others 0).
pub fn damped_step(j: &[[f64; 3]; 3], e: &V3, use_cols: &[bool; 3], damping: f64) -> [f64; 3] {
    let cols: Vec<usize> = (0..3).filter(|&c| use_cols[c]).collect();
    let n = cols.len();
    let mut out = [0.0; 3];
    if n == 0 {
        return out;
    }
    let scale = cols.iter().map(|&c| (0..3).map(|r| j[r][c] * j[r][c]).sum::<f64>()).sum::<f64>() / n as f64;
    let lambda = damping * scale + 1e-30;
    let mut m = vec![vec![0.0; n + 1]; n];
    for (a, &ca) in cols.iter().enumerate() {
        for (b, &cb) in cols.iter().enumerate() {
            m[a][b] = (0..3).map(|r| j[r][ca] * j[r][cb]).sum::<f64>() + if a == b { lambda } else { 0.0 };
        }
        m[a][n] = (0..3).map(|r| j[r][ca] * e[r]).sum();
    }
    let Some(x) = crate::lattice::local_fit::solve_augmented(m) else {
        return out;
    };
    for (a, &c) in cols.iter().enumerate() {
        out[c] = if x[a].is_finite() { x[a] } else { 0.0 };
    }
    out
}

impl SecantJacobianController {
    pub fn new(params: SecantJacobianParams) -> Self {
        Self {
            params,
            jacobian: [[0.0; 3]; 3],
            target: [0.0; 3],
            goal: [0; 3],
            phase: Phase::Moving,
            tips: Vec::new(),
            anchor: None,
            probe: 0,
            common: None,
            step: 0,
            moves: 0,
            trace: Vec::new(),
        }
    }

    fn set_column(&mut self, c: usize, dq: f64, dy: &V3) {
        for r in 0..3 {
            self.jacobian[r][c] = dy[r] / dq;
        }
    }

    fn broyden(&mut self, dq: &[f64; 3], dy: &V3) {
        let dd: f64 = dq.iter().map(|v| v * v).sum();
        if dd < 0.5 {
            return;
        }
        let pred = matvec(&self.jacobian, dq);
        for r in 0..3 {
            let k = (dy[r] - pred[r]) / dd;
            for c in 0..3 {
                self.jacobian[r][c] += k * dq[c];
            }
        }
    }

    fn clamp_goal(&self, q: [i64; 3]) -> [i64; 3] {
        let c = q[2].clamp(0, self.params.max_common);
        let lim = K_MAX - (c + 1) / 2;
        [q[0].clamp(-lim, lim), q[1].clamp(-lim, lim), c]
    }

    /// Decides the next move from the settled estimate y at coordinates q; None: hold.
    fn decide(&mut self, q: [i64; 3], y: V3) -> Option<[i64; 3]> {
        let e: V3 = std::array::from_fn(|k| self.target[k] - y[k]);
        let err = norm3(&e);
        let use_c = self.common == Some(true);
        let late = self.step >= self.params.late_step;
        let tr = if late { 1.0 } else { self.params.max_move as f64 };
        // Levenberg: raise the damping until the step fits the trust region.
        let mut damping = self.params.damping;
        let mut dq = damped_step(&self.jacobian, &e, &[true, true, use_c], damping);
        for _ in 0..40 {
            if dq.iter().fold(0.0f64, |m, v| m.max(v.abs())) <= tr + 0.5 {
                break;
            }
            damping *= 2.0;
            dq = damped_step(&self.jacobian, &e, &[true, true, use_c], damping);
        }
        let inf = dq.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        if inf > tr {
            dq = dq.map(|v| v * tr / inf);
        }
        let base: [i64; 3] = std::array::from_fn(|i| dq[i].round() as i64);
        let mut best: Option<(f64, [i64; 3])> = None;
        for ox in -1..=1 {
            for oy in -1..=1 {
                for oc in -2..=2 {
                    if oc != 0 && !use_c {
                        continue;
                    }
                    let d = [base[0] + ox, base[1] + oy, base[2] + oc];
                    if late && d.iter().take(2).any(|v| v.abs() > 1) || d[2].abs() > 2 * tr as i64 {
                        continue;
                    }
                    let g = self.clamp_goal([q[0] + d[0], q[1] + d[1], q[2] + d[2]]);
                    let dqf = [(g[0] - q[0]) as f64, (g[1] - q[1]) as f64, (g[2] - q[2]) as f64];
                    let p = matvec(&self.jacobian, &dqf);
                    let r = norm3(&std::array::from_fn(|k| e[k] - p[k]));
                    if best.is_none_or(|(b, _)| r < b) {
                        best = Some((r, g));
                    }
                }
            }
        }
        let (r, g) = best?;
        (g != q && r < err - self.params.min_gain).then_some(g)
    }
}

impl Controller for SecantJacobianController {
    fn reset(&mut self, _obs: &[f64], info: &Info) {
        *self = Self::new(self.params);
        self.target = info.target;
        self.tips.push(info.tip);
        self.goal = coords_of(info.forces());
        self.anchor = Some((self.goal, info.tip));
        // Probe dx + 1 first.
        self.goal[0] += 1;
    }

    fn act(&mut self, _obs: &[f64], info: &Info, action: &mut [u8]) -> bool {
        put(action, self.next_action(info))
    }
}

impl SecantJacobianController {
    /// The next action, from the info.
    fn next_action(&mut self, info: &Info) -> Action {
        // A moving target: aim at where it is now (a fixed one never changes).
        self.target = info.target;
        self.step += 1;
        self.tips.push(info.tip);
        let f = info.forces();
        let q = coords_of(f);
        match self.phase {
            Phase::Moving if q == self.goal => self.phase = Phase::Holding(0),
            Phase::Holding(h) => self.phase = Phase::Holding(h + 1),
            Phase::Moving => {}
        }
        if let Phase::Holding(h) = self.phase {
            if h >= self.params.hold {
                if let Some(y) = aitken(&self.tips[self.tips.len() - 3..]) {
                    if let Some((qa, ya)) = self.anchor {
                        let dq = [(q[0] - qa[0]) as f64, (q[1] - qa[1]) as f64, (q[2] - qa[2]) as f64];
                        let dy: V3 = std::array::from_fn(|k| y[k] - ya[k]);
                        if self.probe < 2 {
                            self.set_column(self.probe, 1.0, &dy);
                            self.probe += 1;
                        } else if self.common == Some(false) {
                            self.set_column(2, dq[2], &dy);
                            self.common = Some(true);
                        } else if dq != [0.0; 3] {
                            self.broyden(&dq, &dy);
                        }
                    }
                    self.anchor = Some((q, y));
                    let next = if self.probe == 1 {
                        Some([q[0], q[1] + 1, q[2]])
                    } else {
                        let e = norm3(&std::array::from_fn(|k| self.target[k] - y[k]));
                        if self.common.is_none() && e < self.params.common_mode_below && self.step < self.params.late_step {
                            self.common = Some(false);
                            Some(self.clamp_goal([q[0], q[1], q[2] + 2]))
                        } else {
                            self.decide(q, y)
                        }
                    };
                    let err = norm3(&std::array::from_fn(|k| self.target[k] - y[k]));
                    self.trace.push((self.step, q, err, next.unwrap_or(q)));
                    if let Some(g) = next {
                        self.goal = g;
                        self.phase = Phase::Moving;
                        self.moves += 1;
                    }
                }
            }
        }
        match self.phase {
            Phase::Moving => action_toward(f, &goal_forces(&self.goal)),
            Phase::Holding(_) => [0; 4],
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{config_for, stats};
    use crate::episode;
    use crate::lattice::heldout;
    use crate::env::Env;

    /// On the first 10 held-out targets the median final error is below 3 mm (measured 2.09 mm,
    /// max 5.6 mm; the previous probe + Broyden controller: 18.8 mm median on all 100). The bound
    /// fails if the settled estimate, the secants or the Levenberg step break.
    #[test]
    fn heldout_subset_median_below_3mm() {
        let held = heldout::load_default().unwrap();
        let base = crate::Config::thesis();
        let e: Vec<f64> = held[..10]
            .iter()
            .map(|t| {
                let mut env = Env::new(&config_for(&base, t.tip, 3).unwrap()).unwrap();
                let mut c = SecantJacobianController::new(SecantJacobianParams::default());
                episode::run(&mut env, 0, &mut c).unwrap().final_error()
            })
            .collect();
        let m = stats::median(&e).unwrap();
        assert!(m < 3e-3, "median {m} m, errors {e:?}");
    }

    #[test]
    fn aitken_extrapolates_a_geometric_approach() {
        let p: Vec<V3> = (0..5).map(|t| [1.0 - 0.8f64.powi(t), 0.0, 0.0]).collect();
        let y = aitken(&p).unwrap();
        assert!((y[0] - 1.0).abs() < 1e-9, "{y:?}");
        let j = [[2.0, 0.0, 1.0], [0.0, 3.0, 0.0], [0.0, 0.0, 0.1]];
        let dq = damped_step(&j, &[2.0, 3.0, 0.0], &[true, true, false], 1e-9);
        assert!((dq[0] - 1.0).abs() < 1e-6 && (dq[1] - 1.0).abs() < 1e-6 && dq[2] == 0.0, "{dq:?}");
    }
}
