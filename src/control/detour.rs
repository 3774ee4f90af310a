//! A non-learning baseline for the obstacle task: a reaching controller (the settled-secant
//! Jacobian controller [`super::jacobian_secant::SecantJacobianController`], or the goal encoder played directly,
//! [`super::encoder_controller::EncoderController`]) sent first to a via point beside the
//! obstacles, then to the target. It sees what the policy sees (the obstacles at reset, their
//! prescribed motion, the tip and its own forces), no rod equations and no search.
//!
//! Geometry: rest tip p0, target x*, the rod's base b, the way u = x* - p0 and its midpoint m.
//! The settled tips form a curved 2-D set around b, so the detour is sideways on it: the lateral
//! direction w = unit(u x n), n = unit(m - b). Obstacle i (centre c_i, radius r_i, lateral place
//! s_i = (c_i - m).w, half-extent e_i along w: a cylinder's h |d.w| plus an oscillation's |A.w|)
//! is passed on side sigma = +-1 at the lateral offset
//!   y_sigma = sigma max_i (sigma s_i + r_i + e_i + r_tip + margin);
//! the side with the smaller |y| is taken and the via point is m + y w (the controller ends at
//! the settled tip nearest to it; with the goal encoder's table, that settled tip is the via
//! point). Walls are not passed (they have no side). The controller aims at the via point until
//! the tip is within `reach` of it, has come no closer over `stall` control steps in which the
//! inner controller kept its forces (it has arrived where it aims; the tip lags the forces, so
//! steps that still move them do not count), or control step `switch_at` is reached; then at the
//! target.

use super::plan::{plan_of, Plan};
use crate::episode::{self, Controller, Episode};
use super::ControlError;
use crate::contact::{Motion, Shape};
use crate::env::{Env, Info};
use crate::sim::Simulation;
use crate::vec3::{add, cross, dot, norm, scale, sub, V3};

/// Settings of the detour.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DetourParams {
    /// Clearance added to the tip's and the obstacle's radii (m).
    pub margin: f64,
    /// Distance to the via point at which the controller turns to the target (m).
    pub reach: f64,
    /// Keep steps without getting closer to the via point after which it turns.
    pub stall: usize,
    /// The control step at which it turns to the target in any case.
    pub switch_at: usize,
}

impl Default for DetourParams {
    fn default() -> Self {
        Self { margin: 3e-3, reach: 5e-3, stall: 3, switch_at: 30 }
    }
}

fn unit(v: V3) -> Option<V3> {
    let n = norm(v);
    (n > 1e-12).then(|| [v[0] / n, v[1] / n, v[2] / n])
}

/// The via point for the obstacles of `sim` (its rod at rest) on the way to `target` (module
/// doc); None when no obstacle needs passing (none, or walls only) or the way is degenerate.
pub fn via_point(sim: &Simulation, target: V3, margin: f64) -> Option<V3> {
    let p0 = sim.tip();
    let base = sim.rod.position.get(0);
    let way = sub(target, p0);
    let m = add(p0, scale(way, 0.5));
    let w = unit(cross(way, unit(sub(m, base))?))?;
    let r_tip = sim.rod.radius(sim.rod.n - 1);
    let mut need = [f64::NEG_INFINITY; 2];
    for o in sim.obstacles() {
        let (r, mut e) = match *o.shape() {
            Shape::Sphere { radius, .. } => (radius, 0.0),
            Shape::Cylinder { direction, length, radius, .. } => (radius, 0.5 * length * dot(direction, w).abs()),
            Shape::Plane { .. } => continue,
        };
        if let Motion::Oscillating { amplitude, .. } = o.motion() {
            e += dot(*amplitude, w).abs();
        }
        let s = dot(sub(o.shape().center(), m), w);
        for (k, sigma) in [1.0, -1.0].into_iter().enumerate() {
            need[k] = need[k].max(sigma * s + r + e + r_tip + margin);
        }
    }
    if need[0] == f64::NEG_INFINITY {
        return None;
    }
    let y = if need[0] <= need[1] { need[0] } else { -need[1] };
    Some(add(m, scale(w, y)))
}

/// The controller of one episode: `inner` aiming at the via point, then at the target.
#[derive(Clone, Debug)]
pub struct DetourController<P: Controller> {
    pub params: DetourParams,
    inner: P,
    via: Option<V3>,
    /// The control step at which it turned to the target (None: not yet, or no via point).
    pub turned_at: Option<usize>,
    step: usize,
    /// The closest the tip came to the via point, and the control steps since.
    closest: f64,
    since_closest: usize,
    /// The last action kept every force.
    kept: bool,
}

impl<P: Controller> DetourController<P> {
    /// For an episode whose via point is `via` (None: straight to the target).
    pub fn new(params: DetourParams, inner: P, via: Option<V3>) -> Self {
        Self { params, inner, via, turned_at: None, step: 0, closest: f64::INFINITY, since_closest: 0, kept: false }
    }

    fn aimed(&self, info: &Info) -> Info {
        let mut i = info.clone();
        if let Some(v) = self.via {
            i.target = v;
            i.tip_error = norm(sub(v, info.tip));
        }
        i
    }
}

impl<P: Controller> Controller for DetourController<P> {
    fn reset(&mut self, obs: &[f64], info: &Info) {
        self.step = 0;
        self.turned_at = None;
        self.closest = f64::INFINITY;
        self.since_closest = 0;
        self.kept = false;
        let i = self.aimed(info);
        self.inner.reset(obs, &i);
    }

    fn act(&mut self, obs: &[f64], info: &Info, action: &mut [u8]) -> bool {
        self.step += 1;
        if let Some(v) = self.via {
            let d = norm(sub(v, info.tip));
            if d < self.closest {
                (self.closest, self.since_closest) = (d, 0);
            } else if self.kept {
                self.since_closest += 1;
            }
            let p = &self.params;
            if d <= p.reach || self.since_closest >= p.stall || self.step >= p.switch_at {
                self.via = None;
                self.turned_at = Some(self.step);
            }
        }
        let i = self.aimed(info);
        let go = self.inner.act(obs, &i, action);
        self.kept = action.iter().all(|&u| u == 0);
        go
    }
}

/// Plays the detour baseline on the episode `env` starts with `seed`: the via point from that
/// episode's obstacles (moved onto the settled tips by `settle`, e.g. the goal encoder's nearest
/// class), then `inner` behind the detour from the same reset.
pub fn run_detour<P: Controller>(env: &mut Env, params: DetourParams, inner: P, settle: impl Fn(V3) -> V3, seed: u64) -> Result<(Episode, Plan, Option<V3>), ControlError> {
    let (_, info) = env.reset(Some(seed));
    let via = via_point(env.simulation(), info.target, params.margin).map(settle);
    let mut c = DetourController::new(params, inner, via);
    let o = episode::run(env, seed, &mut c)?;
    let plan = plan_of(&o);
    Ok((o, plan, via))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::contact::{ContactLaw, Obstacle};

    fn law() -> ContactLaw {
        ContactLaw { k: 1e3, nu: 0.1, velocity_damping_coefficient: 0.0, friction_coefficient: 0.0 }
    }

    /// A sphere on the way, a little to one side: the via point is on the other side, at the
    /// clearance the module doc gives, and perpendicular to the way.
    #[test]
    fn the_via_point_passes_on_the_far_side_at_the_clearance() {
        let mut sim = Simulation::new(&Config::thesis()).unwrap();
        let p0 = sim.tip();
        let target = [0.0592, 0.0, 0.0783];
        let way = sub(target, p0);
        let m = [p0[0] + 0.5 * way[0], p0[1] + 0.5 * way[1], p0[2] + 0.5 * way[2]];
        assert!(via_point(&sim, target, 3e-3).is_none(), "no obstacles: straight");
        // For this way (in the x-z plane, the base at the origin) w is -y or +y.
        let c = [m[0], m[1] + 2e-3, m[2] + 0.02];
        sim.add_obstacle(Obstacle::sphere(c, 5e-3, law()).unwrap());
        let v = via_point(&sim, target, 3e-3).unwrap();
        let d = sub(v, m);
        assert!(dot(d, way).abs() < 1e-12 && d[1] < 0.0, "sideways, away from the sphere's offset: {d:?}");
        let expected = -2e-3 + 5e-3 + sim.rod.radius(sim.rod.n - 1) + 3e-3;
        assert!((norm(d) - expected).abs() < 1e-12, "{} vs {expected}", norm(d));
    }
}
