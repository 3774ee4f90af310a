//! Targets: fixed, drawn at reset from a pool of reachable tip positions, or moving along a
//! smooth path through reachable tip positions.
//!
//! **The pool** (`env.target.mode: sampled`). Point i is the tip at the end of one episode played
//! open loop from the initial state, in which actuator j is raised (action 1) for the first k_j
//! control steps and then held (action 0), with k_j ~ U{0, ..., max_ramp_steps} drawn from
//! `SplitMix64::stream(pool_seed, i)`. So every point is exactly reachable by an action sequence
//! of the MDP, at the episode's last step, and the pool is uniform over the force lattice, not over
//! space. The tip is not settled then: after >= 6.7 s of hold it still creeps (0.1-10 mm between
//! control steps 60 and 120), so the point depends on the plan's timing, not only on its final
//! forces. The default
//! max_ramp_steps = 20 (forces up to 0.2 N) covers the thesis' targets: its fixed target
//! [0.0592, 0, 0.0783] m is 0.02 mm from the point k = (0, 0, 20, 0), [0.059196, 0, 0.078317] m.
//! With `exclude_heldout`, a draw whose lattice class ([`crate::lattice`]) is one of the held-out
//! set's ([`crate::lattice::heldout::heldout_classes`]) is redrawn from the next stream, so a
//! policy trained on the pool never sees a held-out target.
//!
//! **Paths** (`env.target.mode: path`). Path p starts at the rest tip (k = 0) and passes through
//! `path_waypoints` lattice points of a random walk, k_{m+1} = clamp(k_m + delta, 0,
//! max_ramp_steps) with delta_j ~ U{-path_step..=path_step} (redrawn until the class changes),
//! each waypoint the tip of its ramp episode as above. The target moves through them on a cubic
//! Hermite curve in time (C1: position and velocity continuous), at rest at both ends, segment m
//! taking |P_{m+1} - P_m| / path_speed seconds, so the speed is close to `path_speed`; after the
//! last waypoint it holds. Between waypoints the curve is an interpolation: it stays near, but
//! is not guaranteed on, the reachable set.
//!
//! Cost: a point costs one episode of simulation (about 0.05 s for the thesis rod), computed the
//! first time it is drawn and cached (a `OnceLock` per point or path). Its value depends only on
//! (config, seed, i), never on which environment or thread computed it, so a pool shared by the
//! environments of a [`super::VecEnv`] stays deterministic. A reset draws i uniformly from
//! 0..pool_size (or 0..path_pool_size) with the environment's seeded generator.

use crate::lattice::{canonical, Ramps};
use super::rng::SplitMix64;
use crate::actuation::MAX_ACTUATORS;
use crate::sim::Simulation;
use crate::vec3::{add, norm, scale, sub, V3};
use std::collections::BTreeSet;
use std::sync::{Arc, OnceLock};

/// The tip after one episode of `episode_steps` control steps from `initial` in which actuator j
/// is raised for its first k_j steps, then held. An unstable configuration blows up here too:
/// the point is then the initial tip, and the episode itself will report the blow-up.
pub fn ramp_tip(initial: &Simulation, k: &[u64], episode_steps: u64) -> V3 {
    let count = initial.actuation.count();
    let mut sim = initial.clone();
    let mut u = [0i8; MAX_ACTUATORS];
    for step in 0..episode_steps {
        for j in 0..count {
            u[j] = i8::from(step < k[j]);
        }
        let ok = sim.actuation.set_commands(&u[..count]).is_ok() && sim.run(sim.steps_per_control).is_ok();
        if !ok {
            return initial.tip();
        }
    }
    sim.tip()
}

fn as_ramps(k: &[u64; MAX_ACTUATORS]) -> Ramps {
    std::array::from_fn(|j| k[j] as u32)
}

/// A lazily computed pool of reachable targets.
#[derive(Debug)]
pub struct TargetPool {
    /// The initial state every point is reached from.
    initial: Simulation,
    episode_steps: u64,
    max_ramp_steps: u64,
    seed: u64,
    /// Probability that an actuator stays idle (k_j = 0) in a draw (`env.target.idle_probability`).
    idle: f64,
    /// Lattice classes never drawn (4 actuators only).
    banned: BTreeSet<Ramps>,
    points: Vec<OnceLock<V3>>,
}

impl TargetPool {
    /// A pool of `size` points reached from `initial` in `episode_steps` control steps.
    pub fn new(initial: &Simulation, size: usize, episode_steps: u64, max_ramp_steps: u64, seed: u64) -> Self {
        Self {
            initial: initial.clone(),
            episode_steps,
            max_ramp_steps,
            seed,
            idle: 0.0,
            banned: BTreeSet::new(),
            points: (0..size).map(|_| OnceLock::new()).collect(),
        }
    }

    /// The same pool with each actuator idle (k_j = 0) with probability `p`, else k_j ~
    /// U{0..=max_ramp_steps}: one- and two-actuator plans, the strongly bent rod, are drawn as
    /// often as the four-actuator ones (with p = 0, the default, (1/61)^2 of draws leave an
    /// opposite pair's common mode at 0 over the whole range).
    pub fn with_idle_probability(mut self, p: f64) -> Self {
        self.idle = p;
        self
    }

    /// The same pool without the lattice classes in `banned` (each such draw is redrawn).
    pub fn excluding(mut self, banned: BTreeSet<Ramps>) -> Self {
        self.banned = banned;
        self
    }

    /// Targets in the pool.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether the pool has no target.
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// k_j, the control steps actuator j is raised for to reach point i (first `count` used).
    pub fn ramp_steps(&self, i: usize) -> [u64; MAX_ACTUATORS] {
        let count = self.initial.actuation.count();
        for attempt in 0..1000u64 {
            let mut rng = SplitMix64::stream(self.seed, i as u64 + (attempt << 40));
            let mut k = [0; MAX_ACTUATORS];
            for kj in k.iter_mut().take(count) {
                // No extra draw when p = 0: the default pool's bits are those before the field.
                let idle = self.idle > 0.0 && rng.next_f64() < self.idle;
                *kj = if idle { 0 } else { rng.below(self.max_ramp_steps + 1) };
            }
            if count != 4 || !self.banned.contains(&canonical(&as_ramps(&k))) {
                return k;
            }
        }
        // Unreachable for any ban smaller than the lattice: 1000 draws all in the ban.
        [0; MAX_ACTUATORS]
    }

    /// Point i's lattice vector (4 actuators; None otherwise): the expert
    /// ([`crate::lattice::expert`]) holds its balanced representative to reach the point.
    pub fn lattice_vector(&self, i: usize) -> Option<Ramps> {
        (self.initial.actuation.count() == 4).then(|| as_ramps(&self.ramp_steps(i)))
    }

    /// Point i (computed on first use).
    pub fn point(&self, i: usize) -> V3 {
        *self.points[i].get_or_init(|| ramp_tip(&self.initial, &self.ramp_steps(i), self.episode_steps))
    }
}

/// A target moving on a cubic Hermite curve through waypoints (module doc).
#[derive(Clone, Debug, PartialEq)]
pub struct TargetPath {
    points: Vec<V3>,
    /// Time at each waypoint (s), from 0.
    times: Vec<f64>,
    /// Velocity at each waypoint (m/s): zero at the ends, centred differences inside.
    tangents: Vec<V3>,
    /// The lattice vectors of the waypoints, when known.
    pub ramps: Vec<Ramps>,
}

impl TargetPath {
    /// The path through `points` at `speed` m/s (consecutive duplicates dropped; `speed` > 0).
    pub fn new(points: &[V3], ramps: Vec<Ramps>, speed: f64) -> Self {
        let mut pts: Vec<V3> = Vec::with_capacity(points.len());
        for &p in points {
            if pts.last().is_none_or(|&q| norm(sub(p, q)) > 0.0) {
                pts.push(p);
            }
        }
        let mut times = vec![0.0];
        for w in pts.windows(2) {
            times.push(times.last().unwrap() + norm(sub(w[1], w[0])) / speed);
        }
        let n = pts.len();
        let tangents = (0..n)
            .map(|m| if m == 0 || m + 1 == n { [0.0; 3] } else { scale(sub(pts[m + 1], pts[m - 1]), 1.0 / (times[m + 1] - times[m - 1])) })
            .collect();
        Self { points: pts, times, tangents, ramps }
    }

    /// Seconds from the first waypoint to the last.
    pub fn duration(&self) -> f64 {
        *self.times.last().unwrap_or(&0.0)
    }

    /// The tips the path passes through, in order.
    pub fn waypoints(&self) -> &[V3] {
        &self.points
    }

    /// The target at time t (s): the first waypoint before 0, the last after the end.
    pub fn at(&self, t: f64) -> V3 {
        let n = self.points.len();
        if n == 0 {
            return [0.0; 3];
        }
        if !(t > 0.0) {
            return self.points[0];
        }
        if t >= self.duration() {
            return self.points[n - 1];
        }
        let m = self.times.partition_point(|&tm| tm <= t) - 1;
        let h = self.times[m + 1] - self.times[m];
        let s = (t - self.times[m]) / h;
        let (s2, s3) = (s * s, s * s * s);
        let (h00, h10, h01, h11) = (2.0 * s3 - 3.0 * s2 + 1.0, s3 - 2.0 * s2 + s, -2.0 * s3 + 3.0 * s2, s3 - s2);
        let p = add(scale(self.points[m], h00), scale(self.points[m + 1], h01));
        add(p, add(scale(self.tangents[m], h10 * h), scale(self.tangents[m + 1], h11 * h)))
    }
}

/// Parameters of the random-walk paths (module doc).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PathSpec {
    /// Waypoints per path.
    pub waypoints: usize,
    /// Lattice step between waypoints (control steps of increase).
    pub step: u64,
    /// Most control steps of a waypoint's ramp plan.
    pub max_ramp_steps: u64,
    /// Target speed along the path (m/s).
    pub speed: f64,
    /// Seed of the path draws.
    pub seed: u64,
}

/// The lattice vectors of path p: k = 0, then `spec.waypoints` steps of the random walk; a step
/// into a class of `banned` (the held-out classes, with `exclude_heldout`) is drawn again, so
/// an empty set gives the unfiltered walk's draws.
pub fn path_ramps(spec: &PathSpec, p: usize, actuators: usize, banned: &BTreeSet<Ramps>) -> Vec<Ramps> {
    let mut rng = SplitMix64::stream(spec.seed, p as u64);
    let mut k: Ramps = [0; 4];
    let mut out = vec![k];
    let width = 2 * spec.step + 1;
    for _ in 0..spec.waypoints {
        for _ in 0..1000 {
            let next: Ramps = std::array::from_fn(|j| {
                if j >= actuators {
                    return 0;
                }
                let d = rng.below(width) as i64 - spec.step as i64;
                (i64::from(k[j]) + d).clamp(0, spec.max_ramp_steps as i64) as u32
            });
            let class = canonical(&next);
            if class != canonical(&k) && !banned.contains(&class) {
                k = next;
                break;
            }
        }
        out.push(k);
    }
    out
}

/// The path through the ramp tips of `ramps` from `initial`.
pub fn path_through(initial: &Simulation, ramps: Vec<Ramps>, episode_steps: u64, speed: f64) -> TargetPath {
    let tips: Vec<V3> = ramps
        .iter()
        .map(|k| {
            let mut kk = [0u64; MAX_ACTUATORS];
            for (a, &b) in kk.iter_mut().zip(k) {
                *a = u64::from(b);
            }
            ramp_tip(initial, &kk, episode_steps)
        })
        .collect();
    TargetPath::new(&tips, ramps, speed)
}

/// A lazily computed pool of moving-target paths.
#[derive(Debug)]
pub struct PathPool {
    initial: Simulation,
    episode_steps: u64,
    spec: PathSpec,
    paths: Vec<OnceLock<Arc<TargetPath>>>,
    banned: BTreeSet<Ramps>,
}

impl PathPool {
    /// `size` paths for episodes of `episode_steps` control steps, from the rest state `initial`.
    pub fn new(initial: &Simulation, size: usize, episode_steps: u64, spec: PathSpec) -> Self {
        Self { initial: initial.clone(), episode_steps, spec, paths: (0..size).map(|_| OnceLock::new()).collect(), banned: BTreeSet::new() }
    }

    /// The pool with no waypoint in a class of `banned` (`exclude_heldout`).
    pub fn excluding(mut self, banned: BTreeSet<Ramps>) -> Self {
        self.banned = banned;
        self
    }

    /// Paths in the pool.
    pub fn len(&self) -> usize {
        self.paths.len()
    }

    /// Whether the pool has no path.
    pub fn is_empty(&self) -> bool {
        self.paths.is_empty()
    }

    /// Path p (computed on first use).
    pub fn path(&self, p: usize) -> Arc<TargetPath> {
        self.paths[p]
            .get_or_init(|| {
                let ramps = path_ramps(&self.spec, p, self.initial.actuation.count(), &self.banned);
                Arc::new(path_through(&self.initial, ramps, self.episode_steps, self.spec.speed))
            })
            .clone()
    }
}

/// Where an environment's targets come from.
#[derive(Clone, Debug)]
pub enum TargetSource {
    /// One target for every episode (`env.target.mode: fixed`).
    Fixed(V3),
    /// One target per episode drawn from a pool shared by the environments of a vectorised
    /// environment (`mode: sampled`).
    Sampled(Arc<TargetPool>),
    /// One moving-target path per episode drawn from a shared pool (`mode: path`).
    Paths(Arc<PathPool>),
    /// Always this one moving-target path (an evaluation on a file of paths).
    FixedPath(Arc<TargetPath>),
}

/// The target of a new episode.
#[derive(Clone, Debug)]
pub(crate) struct Drawn {
    pub position: V3,
    /// The pool point drawn (sampled targets).
    pub pool_index: Option<usize>,
    pub path: Option<Arc<TargetPath>>,
}

impl TargetSource {
    /// The target of a new episode (draws from `rng` only when sampled or moving).
    pub(crate) fn draw(&self, rng: &mut SplitMix64) -> Drawn {
        match self {
            TargetSource::Fixed(p) => Drawn { position: *p, pool_index: None, path: None },
            TargetSource::Sampled(pool) => {
                let i = rng.below(pool.len() as u64) as usize;
                Drawn { position: pool.point(i), pool_index: Some(i), path: None }
            }
            TargetSource::Paths(pool) => {
                let path = pool.path(rng.below(pool.len() as u64) as usize);
                Drawn { position: path.at(0.0), pool_index: None, path: Some(path) }
            }
            TargetSource::FixedPath(path) => Drawn { position: path.at(0.0), pool_index: None, path: Some(path.clone()) },
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line() -> TargetPath {
        TargetPath::new(&[[0.0; 3], [0.01, 0.0, 0.0], [0.01, 0.02, 0.0]], vec![], 0.005)
    }

    /// With `idle_probability` p each actuator is idle in about p + (1 - p)/61 of the draws
    /// (0..=60 uniform otherwise); p = 0 draws the vectors of the pool without the field.
    #[test]
    fn idle_actuators_are_drawn_with_their_probability() {
        let sim = Simulation::new(&crate::Config::thesis()).unwrap();
        let plain = TargetPool::new(&sim, 4000, 60, 60, 5);
        let zero = TargetPool::new(&sim, 4000, 60, 60, 5).with_idle_probability(0.0);
        let idle = TargetPool::new(&sim, 4000, 60, 60, 5).with_idle_probability(0.5);
        assert!((0..4000).all(|i| plain.ramp_steps(i) == zero.ramp_steps(i)));
        let zeros = |p: &TargetPool| (0..4000).map(|i| p.ramp_steps(i).iter().take(4).filter(|&&k| k == 0).count()).sum::<usize>() as f64 / 16_000.0;
        let (z0, z5) = (zeros(&plain), zeros(&idle));
        // Binomial standard error over 16 000 draws: < 0.004.
        assert!((z0 - 1.0 / 61.0).abs() < 0.01, "{z0}");
        assert!((z5 - (0.5 + 0.5 / 61.0)).abs() < 0.02, "{z5}");
    }

    #[test]
    fn path_passes_its_waypoints_at_their_times() {
        let p = line();
        // 10 mm at 5 mm/s, then 20 mm: waypoints at 0, 2 and 6 s.
        assert_eq!(p.duration(), 6.0);
        assert_eq!(p.at(-1.0), [0.0; 3]);
        for (t, w) in [(0.0, [0.0; 3]), (2.0, [0.01, 0.0, 0.0]), (6.0, [0.01, 0.02, 0.0]), (9.0, [0.01, 0.02, 0.0])] {
            let x = p.at(t);
            assert!(norm(sub(x, w)) < 1e-15, "{t}: {x:?}");
        }
    }

    #[test]
    fn path_is_c1_and_at_rest_at_the_ends() {
        let p = line();
        let v = |t: f64, h: f64| scale(sub(p.at(t + h), p.at(t - h)), 0.5 / h);
        // At rest at both ends (the one-sided difference there is O(h)).
        assert!(norm(scale(sub(p.at(1e-6), p.at(0.0)), 1e6)) < 1e-8);
        assert!(norm(scale(sub(p.at(6.0), p.at(6.0 - 1e-6)), 1e6)) < 1e-8);
        // At the inner waypoint the velocity is the centred difference (0.01, 0.02) m / 6 s, and
        // the one-sided slopes agree to O(h |p''|) (a kink would differ by O(|v|)).
        let want = [0.01 / 6.0, 0.02 / 6.0, 0.0];
        // (centred across the knot: O(h |jump of p''|) <= 1e-6 x 0.01 m/s^2)
        assert!(norm(sub(v(2.0, 1e-6), want)) < 1e-8, "{:?}", v(2.0, 1e-6));
        let h = 1e-5;
        let (a, b) = (scale(sub(p.at(2.0), p.at(2.0 - h)), 1.0 / h), scale(sub(p.at(2.0 + h), p.at(2.0)), 1.0 / h));
        assert!(norm(sub(a, b)) < 1e-4 * norm(want), "{a:?} {b:?}");
    }

    #[test]
    fn random_walk_moves_every_step_within_bounds() {
        let spec = PathSpec { waypoints: 12, step: 3, max_ramp_steps: 20, speed: 0.005, seed: 7 };
        let ks = path_ramps(&spec, 4, 4, &BTreeSet::new());
        assert_eq!(ks.len(), 13);
        assert_eq!(ks[0], [0; 4]);
        for w in ks.windows(2) {
            assert_ne!(canonical(&w[0]), canonical(&w[1]));
            for j in 0..4 {
                assert!(w[1][j] <= 20 && (i64::from(w[1][j]) - i64::from(w[0][j])).abs() <= 3);
            }
        }
        assert_eq!(ks, path_ramps(&spec, 4, 4, &BTreeSet::new()), "seeded");
    }

    #[test]
    fn banned_classes_are_never_waypoints() {
        let spec = PathSpec { waypoints: 12, step: 3, max_ramp_steps: 20, speed: 0.005, seed: 7 };
        let free: Vec<Vec<Ramps>> = (0..20).map(|p| path_ramps(&spec, p, 4, &BTreeSet::new())).collect();
        // Ban every class the unfiltered walks visit after their start.
        let banned: BTreeSet<Ramps> = free.iter().flat_map(|ks| ks[1..].iter().map(canonical)).collect();
        for p in 0..20 {
            let ks = path_ramps(&spec, p, 4, &banned);
            assert!(ks[1..].iter().all(|k| !banned.contains(&canonical(k))), "path {p}: {ks:?}");
        }
    }
}
