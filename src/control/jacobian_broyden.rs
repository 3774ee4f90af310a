//! Closed-loop Jacobian control from tip measurements and the controller's own forces only
//! (no rod equations).
//!
//! - Probing (6 control steps inside the episode, from rest, no undo: it leaves a 0.01 N common
//!   mode): raise F1 on step 1 and keep on steps 2 and 3, then raise F2, F3, F4 on steps 4, 5, 6.
//!   The tip lags the forces (the rod settles over many control steps), so each tip increment
//!   also carries the earlier probes' motion. Assuming one linear impulse response h for all
//!   actuators, dp_t = sum_i g_i h_(t - t_i + 1): steps 1-3 give the shape h2/h1, h3/h1 (the
//!   projection on g1) and a geometric tail rho = h3/h2; the later steps are deconvolved for
//!   g2, g3, g4; the static gain of column i is g_i S / 0.01 N with S = sum_k h_k / h1
//!   = 1 + h2 + h3 / (1 - rho).
//! - Measurement: the settled-tip prediction of a geometric tail, y_t = p_t + L (p_t - p_t-1),
//!   L = rho / (1 - rho) from the probe (or fixed), p the measured tip.
//! - Broyden's update J += ((dy - J df) df^T) / (df^T df) after every later step with
//!   |df| >= half a lattice step (the static map stiffens/softens with the forces).
//! - Control: f* = f + df, df = argmin |J df - (target - y)|^2 + lambda |df|^2 subject to
//!   0 <= f + df <= f_max, by an active set (clamp the actuators that leave the box and re-solve
//!   for the rest); each actuator increases / decreases when |f*_i - f_i| >= 0.005 N, else keeps.

use super::plan::{put, Action};
use crate::episode::Controller;
use crate::lattice::vector::{action_toward, STEP_N};
use super::ACTUATORS;
use crate::env::Info;
use crate::vec3::V3;

/// Settings of the Jacobian controller.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct BroydenJacobianParams {
    /// Lead L of the settled-tip prediction (control steps); None: rho / (1 - rho) from the
    /// probe; Some(0) feeds back the raw tip.
    pub lead: Option<f64>,
    /// Keep updating J by Broyden after probing.
    pub broyden: bool,
    /// Tikhonov weight relative to the mean squared column norm of J.
    pub damping: f64,
    /// Upper force bound (N).
    pub max_force: f64,
}

/// Default lead 6 control steps: the best of the sweep {probe estimate (~4.7), 0, 3, 6} with
/// Broyden on the first 40 held-out targets and on A and B (examples/controllers --sweep).
impl Default for BroydenJacobianParams {
    fn default() -> Self {
        Self { lead: Some(6.0), broyden: true, damping: 1e-4, max_force: 0.6 }
    }
}

/// The controller state.
#[derive(Clone, Debug)]
pub struct BroydenJacobianController {
    pub params: BroydenJacobianParams,
    /// J (rows x, y, z; columns F1..F4), m/N.
    pub jacobian: [[f64; ACTUATORS]; 3],
    target: V3,
    tip_prev: V3,
    y_prev: V3,
    f_prev: [f64; ACTUATORS],
    step: usize,
    /// Tip increments of the probe steps.
    probe: Vec<V3>,
    /// The lead in use.
    pub lead: f64,
}

/// Probe steps at the start of every episode.
pub const PROBE_STEPS: usize = 6;
/// The probe's action at step s (0-based).
const PROBE: [Action; PROBE_STEPS] = [[1, 0, 0, 0], [0; 4], [0; 4], [0, 1, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]];

fn dot(a: &V3, b: &V3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Static Jacobian (m/N) and tail ratio rho from the six probe increments (module doc).
pub fn identify(dp: &[V3]) -> Option<([[f64; ACTUATORS]; 3], f64)> {
    if dp.len() < PROBE_STEPS {
        return None;
    }
    let n1 = dot(&dp[0], &dp[0]);
    if !(n1 > 0.0 && n1.is_finite()) {
        return None;
    }
    let (r2, r3) = (dot(&dp[1], &dp[0]) / n1, dot(&dp[2], &dp[0]) / n1);
    let rho = if r2 > 0.0 { (r3 / r2).clamp(0.0, 0.95) } else { 0.0 };
    // h_1 = 1, h_2 = r2, h_3 = r3, h_k = r3 rho^(k-3).
    let h = |k: usize| match k {
        1 => 1.0,
        2 => r2,
        _ => r3 * rho.powi(k as i32 - 3),
    };
    let mut g: Vec<V3> = vec![dp[0]];
    // Probe i (i = 1, 2, 3 for F2, F3, F4) was raised on step 4 + i - 1 (1-based).
    for i in 1..ACTUATORS {
        let t = 3 + i; // 1-based step of probe i
        let mut v = dp[t - 1];
        for (j, gj) in g.iter().enumerate() {
            let tj = if j == 0 { 1 } else { 3 + j };
            let w = h(t - tj + 1);
            for k in 0..3 {
                v[k] -= w * gj[k];
            }
        }
        g.push(v);
    }
    let s = 1.0 + r2 + r3 / (1.0 - rho);
    let j = std::array::from_fn(|k| std::array::from_fn(|i| g[i][k] * s / STEP_N));
    Some((j, rho))
}

impl BroydenJacobianController {
    pub fn new(params: BroydenJacobianParams) -> Self {
        Self { params, jacobian: [[0.0; ACTUATORS]; 3], target: [0.0; 3], tip_prev: [0.0; 3], y_prev: [0.0; 3], f_prev: [0.0; ACTUATORS], step: 0, probe: Vec::new(), lead: 0.0 }
    }

    fn measure(&mut self, tip: V3) -> V3 {
        let l = self.lead;
        let y = std::array::from_fn(|k| tip[k] + l * (tip[k] - self.tip_prev[k]));
        self.tip_prev = tip;
        y
    }

    /// Broyden's rank-one update with the step (df, dy).
    fn update(&mut self, df: &[f64; ACTUATORS], dy: &V3) {
        let dd: f64 = df.iter().map(|v| v * v).sum();
        if dd < (0.5 * STEP_N).powi(2) {
            return;
        }
        for k in 0..3 {
            let pred: f64 = (0..ACTUATORS).map(|i| self.jacobian[k][i] * df[i]).sum();
            let r = (dy[k] - pred) / dd;
            for i in 0..ACTUATORS {
                self.jacobian[k][i] += r * df[i];
            }
        }
    }
}

/// df minimising |J df - e|^2 + lambda |df|^2 with 0 <= f + df <= f_max (active set).
pub fn constrained_step(j: &[[f64; ACTUATORS]; 3], f: &[f64; ACTUATORS], e: V3, max_force: f64, damping: f64) -> [f64; ACTUATORS] {
    let mut fixed: [Option<f64>; ACTUATORS] = [None; ACTUATORS]; // fixed df_i
    let mut df = [0.0; ACTUATORS];
    for _ in 0..=ACTUATORS {
        let free: Vec<usize> = (0..ACTUATORS).filter(|&i| fixed[i].is_none()).collect();
        // Residual after the fixed actuators.
        let mut r = e;
        for i in 0..ACTUATORS {
            if let Some(d) = fixed[i] {
                for k in 0..3 {
                    r[k] -= j[k][i] * d;
                }
            }
        }
        let n = free.len();
        let mut sol = vec![0.0; n];
        if n > 0 {
            // (A^T A + lambda I) x = A^T r.
            let mut m = vec![vec![0.0; n + 1]; n];
            let scale = free.iter().map(|&i| (0..3).map(|k| j[k][i] * j[k][i]).sum::<f64>()).sum::<f64>() / n as f64;
            let lambda = damping * scale + 1e-30;
            for (a, &ia) in free.iter().enumerate() {
                for (b, &ib) in free.iter().enumerate() {
                    m[a][b] = (0..3).map(|k| j[k][ia] * j[k][ib]).sum::<f64>() + if a == b { lambda } else { 0.0 };
                }
                m[a][n] = (0..3).map(|k| j[k][ia] * r[k]).sum();
            }
            sol = crate::lattice::local_fit::solve_finite(m).unwrap_or(sol);
        }
        for (a, &i) in free.iter().enumerate() {
            df[i] = sol[a];
        }
        for i in 0..ACTUATORS {
            if let Some(d) = fixed[i] {
                df[i] = d;
            }
        }
        let mut changed = false;
        for &i in &free {
            let fi = f[i] + df[i];
            if !fi.is_finite() {
                fixed[i] = Some(0.0);
                changed = true;
            } else if fi < 0.0 {
                fixed[i] = Some(-f[i]);
                changed = true;
            } else if fi > max_force {
                fixed[i] = Some(max_force - f[i]);
                changed = true;
            }
        }
        if !changed {
            break;
        }
    }
    df
}


impl Controller for BroydenJacobianController {
    fn reset(&mut self, _obs: &[f64], info: &Info) {
        self.jacobian = [[0.0; ACTUATORS]; 3];
        self.target = info.target;
        self.tip_prev = info.tip;
        self.y_prev = info.tip;
        self.f_prev = forces(info);
        self.step = 0;
        self.probe.clear();
        self.lead = self.params.lead.unwrap_or(0.0);
    }

    fn act(&mut self, _obs: &[f64], info: &Info, action: &mut [u8]) -> bool {
        put(action, self.next_action(info))
    }
}

impl BroydenJacobianController {
    /// The next action, from the info.
    fn next_action(&mut self, info: &Info) -> Action {
        // A moving target: aim at where it is now (a fixed one never changes).
        self.target = info.target;
        let f = forces(info);
        if self.step > 0 && self.step <= PROBE_STEPS {
            self.probe.push(std::array::from_fn(|k| info.tip[k] - self.tip_prev[k]));
        }
        if self.step == PROBE_STEPS {
            if let Some((j, rho)) = identify(&self.probe) {
                self.jacobian = j;
                self.lead = self.params.lead.unwrap_or(rho / (1.0 - rho));
            }
        }
        if self.step >= PROBE_STEPS {
            let y = self.measure(info.tip);
            if self.step > PROBE_STEPS && self.params.broyden {
                let df = std::array::from_fn(|i| f[i] - self.f_prev[i]);
                let dy = std::array::from_fn(|k| y[k] - self.y_prev[k]);
                self.update(&df, &dy);
            }
            self.y_prev = y;
        } else {
            self.tip_prev = info.tip;
        }
        self.f_prev = f;
        self.step += 1;
        if self.step <= PROBE_STEPS {
            return PROBE[self.step - 1];
        }
        let e = std::array::from_fn(|k| self.target[k] - self.y_prev[k]);
        let df = constrained_step(&self.jacobian, &f, e, self.params.max_force, self.params.damping);
        let fstar: [f64; ACTUATORS] = std::array::from_fn(|i| f[i] + df[i]);
        action_toward(&f, &fstar)
    }
}

fn forces(info: &Info) -> [f64; ACTUATORS] {
    std::array::from_fn(|i| info.forces().get(i).copied().unwrap_or(0.0))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::control::{config_for, plan::plan_of};
    use crate::episode;
    use crate::env::Env;
    use crate::rl::thesis_runs::TARGET_B;

    /// On target B the controller (6 probe steps, then Broyden, lead 6) ends within 1 mm;
    /// measured 0.18 mm (1.19 mm with the probe's own lead estimate; the probe Jacobian alone,
    /// without Broyden, does not move toward B: 67 mm).
    #[test]
    fn reaches_target_b() {
        let cfg = config_for(&crate::Config::thesis(), TARGET_B, 3).unwrap();
        let mut env = Env::new(&cfg).unwrap();
        let mut c = BroydenJacobianController::new(BroydenJacobianParams::default());
        let out = episode::run(&mut env, 0, &mut c).unwrap();
        let actions = plan_of(&out);
        assert_eq!(actions.len(), 60);
        assert_eq!(&actions[..PROBE_STEPS], &PROBE[..]);
        assert!(out.final_error() < 1e-3, "final error {} m", out.final_error());
        assert!(c.lead > 0.0 && c.lead < 20.0, "lead {}", c.lead);
    }

    #[test]
    fn active_set_respects_bounds() {
        // Pure +x bending columns: F3 +x, F4 -x; asking for -x with F4 = 0.6 (max) must lower F3.
        let j = [[0.0, 0.0, 0.1, -0.1], [-0.1, 0.1, 0.0, 0.0], [0.01, 0.01, 0.01, 0.01]];
        let f = [0.0, 0.0, 0.2, 0.6];
        let df = constrained_step(&j, &f, [-0.01, 0.0, 0.0], 0.6, 1e-6);
        for i in 0..4 {
            assert!(f[i] + df[i] >= -1e-12 && f[i] + df[i] <= 0.6 + 1e-12, "{df:?}");
        }
        assert!(df[2] < -0.05, "{df:?}");
    }
}
