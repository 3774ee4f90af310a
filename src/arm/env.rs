//! The benchmark's four cases as environments (Gymnasium semantics).
//!
//! Observation (the port's `get_state`), with p control points and n elements:
//! - the bending curvatures kappa_1, kappa_2 averaged over p segments of the n - 1 Voronoi
//!   points (p - 1 segments of floor((n-1)/p) points, the last one to the end), times L / (2 pi)
//!   (1 = the curvature of a ring): 2p values;
//! - the tip position / L (3) and the target / 1000 (3, metres);
//! - the reaching case adds the last element's orientation and the target's, as unit
//!   quaternions (w, x, y, z): 8 values;
//! - the obstacle cases add 5 points along each cylinder's axis (its ends and 3 between) / L:
//!   15 values a cylinder.
//!
//! Action: p control points per muscle in [-1, 1]: normal then binormal (and twist, reaching;
//! normal only in the planar obstacle case, the binormal muscle held at zero).
//! Reward: -|tip - target|^2 (m^2); reaching subtracts 0.5 (1 - (q . q_target)^2)^2. Touching an
//! obstacle costs nothing (the port's reward; the contact only blocks the way).
//! A blow-up (a node not finite or beyond 10 L) ends the episode (terminated) with reward -100
//! (the port's; [`ArmConfig::blowup_reward_per_remaining_action`] can make it cost more) and the
//! last observation with NaN as 0 and +-inf as the largest double (numpy's nan_to_num).
//! The episode is truncated once the simulated steps k reach k dt >= final_time.

use super::config::ArmConfig;
use super::muscle::{MuscleAxis, Muscles};
use super::target::TrackingPath;
use crate::contact::{ContactLaw, Obstacle};
use crate::error::ConfigError;
use crate::rl::env::Transition;
use crate::rl::{ActionSpace, Environment, RlError};
use crate::rng::SplitMix64;
use crate::sim::Simulation;
use crate::vec3::{M3, V3};
use std::f64::consts::PI;

/// The case.
#[derive(Clone, Debug, PartialEq)]
pub enum ArmTask {
    /// Case 1: track the moving target (`ElasticaArmTracking-v0`); normal and binormal muscles.
    Tracking,
    /// Case 2: reach a fixed point with a fixed tip orientation (`ElasticaArmReach-v0`); normal,
    /// binormal and twist muscles.
    Reach {
        /// The target point (mm).
        target: V3,
        /// The target's directors, rows d1, d2, d3.
        orientation: M3,
    },
    /// Case 3 (`ElasticaArmObstacle-v0`): reach (-800, 500, 150) mm past 8 fixed cylinders,
    /// with the normal muscle alone (planar actuation, 2 control points).
    StructuredObstacles,
    /// Case 4 (`ElasticaArmObstacleRandom-v0`): reach (-800, 500, 350) mm through 12 cylinders
    /// drawn every episode, normal and binormal muscles (2 control points each).
    RandomObstacles,
}

/// A rigid cylinder of the obstacle cases (mm).
#[derive(Clone, Debug, PartialEq)]
pub struct Cylinder {
    pub start: V3,
    /// Unit axis.
    pub direction: V3,
    pub length: f64,
    pub radius: f64,
}

/// The obstacle cases' contact (PyElastica's `RodCylinderContact` as the port sets it): penalty
/// stiffness 8e4 g/s^2 (80 N/m) and normal damping 4 g/s, no friction.
pub const CONTACT_K: f64 = 8.0e4;
/// See [`CONTACT_K`].
pub const CONTACT_NU: f64 = 4.0;

impl ArmTask {
    /// Case 2 as ported: the point (-400, 600, 200) mm, directors turned by pi/4 about y.
    pub fn reach() -> Self {
        let (s, c) = crate::math::sin_cos(PI / 4.0);
        ArmTask::Reach { target: [-400.0, 600.0, 200.0], orientation: [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]] }
    }

    /// The port's arm for this case: 6 control points a muscle, 2 in the obstacle cases.
    pub fn port_config(&self) -> ArmConfig {
        let mut c = ArmConfig::port();
        if matches!(self, ArmTask::StructuredObstacles | ArmTask::RandomObstacles) {
            c.control_points = 2;
        }
        c
    }

    /// The muscles the simulation carries.
    fn muscles(&self) -> &'static [MuscleAxis] {
        match self {
            ArmTask::Reach { .. } => &[MuscleAxis::Normal, MuscleAxis::Binormal, MuscleAxis::Twist],
            _ => &[MuscleAxis::Normal, MuscleAxis::Binormal],
        }
    }

    /// The muscles the action drives (the first ones; the others hold zero).
    fn driven(&self) -> usize {
        match self {
            ArmTask::StructuredObstacles => 1,
            _ => self.muscles().len(),
        }
    }

    fn cylinder_count(&self) -> usize {
        match self {
            ArmTask::StructuredObstacles => 8,
            ArmTask::RandomObstacles => 12,
            _ => 0,
        }
    }

    /// The fixed target of the reaching cases (mm).
    fn fixed_target(&self) -> Option<V3> {
        match self {
            ArmTask::Tracking => None,
            ArmTask::Reach { target, .. } => Some(*target),
            ArmTask::StructuredObstacles => Some([-800.0, 500.0, 150.0]),
            ArmTask::RandomObstacles => Some([-800.0, 500.0, 350.0]),
        }
    }
}

/// Case 3's cylinders: radius 100 mm, 1000 mm along +y from y = 0, around the target.
pub fn structured_cylinders() -> Vec<Cylinder> {
    let t = [-800.0, 500.0, 150.0];
    let mut s = [[0.0; 3]; 8];
    s[0] = [t[0] + 200.0, t[1] - 500.0, t[2] - 30.0];
    s[1] = [t[0] + 600.0, t[1] - 500.0, t[2] - 30.0];
    s[2] = [t[0] + 400.0, t[1] - 500.0, t[2] + 220.0];
    s[3] = [s[2][0], s[2][1], s[1][2] - 120.0];
    s[4] = [s[3][0], s[3][1], s[3][2] - 200.0];
    s[5] = [s[4][0], s[4][1], s[4][2] - 200.0];
    s[6] = [s[2][0], s[2][1], s[2][2] + 200.0];
    s[7] = [s[6][0], s[6][1], s[6][2] + 200.0];
    s.iter().map(|&start| Cylinder { start, direction: [0.0, 1.0, 0.0], length: 1000.0, radius: 100.0 }).collect()
}

/// Case 4's draw of one cylinder, in the port's order: angles alpha, beta in U(pi/3, 2 pi/3),
/// axis (cos a cos b, -sin a, cos a sin b), midpoint (U(-550, -400), 500, U(0, 1000)) mm;
/// length 1000 mm, radius 30 mm.
pub fn random_cylinder(alpha: f64, beta: f64, mid_x: f64, mid_z: f64) -> Cylinder {
    let (sa, ca) = crate::math::sin_cos(alpha);
    let (sb, cb) = crate::math::sin_cos(beta);
    let d = [ca * cb, -sa, ca * sb];
    let n = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let d = [d[0] / n, d[1] / n, d[2] / n];
    let mid = [mid_x, 500.0, mid_z];
    Cylinder { start: [mid[0] - 500.0 * d[0], mid[1] - 500.0 * d[1], mid[2] - 500.0 * d[2]], direction: d, length: 1000.0, radius: 30.0 }
}

/// One step's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmStep {
    pub obs: Vec<f64>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    /// |tip - target| (m).
    pub tip_target_distance: f64,
    /// 1 - (q . q_target)^2 (reaching; 0 otherwise).
    pub orientation_distance: f64,
}

/// The arm with its task.
#[derive(Clone, Debug)]
pub struct ArmEnv {
    pub task: ArmTask,
    cfg: ArmConfig,
    initial: Simulation,
    sim: Simulation,
    muscles: Muscles,
    path: Option<TrackingPath>,
    cylinders: Vec<Cylinder>,
    rng: SplitMix64,
    steps: u64,
    /// The episode has ended, or none has begun: `step` is refused until `reset`.
    done: bool,
}

impl ArmEnv {
    /// The case with the port's arm ([`ArmTask::port_config`]).
    pub fn new(task: ArmTask) -> Result<Self, ConfigError> {
        let cfg = task.port_config();
        Self::with_config(task, cfg)
    }

    pub fn with_config(task: ArmTask, cfg: ArmConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        if let ArmTask::Reach { target, orientation } = &task {
            if !target.iter().chain(orientation.iter().flatten()).all(|v| v.is_finite()) {
                return Err(ConfigError::new("arm.task.target", format!("{target:?}"), "finite numbers (mm) and a finite orientation"));
            }
        }
        let initial = Simulation::new(&cfg.simulation_config())?;
        Ok(Self {
            muscles: Muscles::new(task.muscles(), task.driven(), cfg.control_points, cfg.length, cfg.torque_amplitude(), cfg.max_rate_of_change),
            sim: initial.clone(),
            initial,
            path: None,
            cylinders: Vec::new(),
            rng: SplitMix64::new(0),
            steps: 0,
            done: true,
            cfg,
            task,
        })
    }

    pub fn config(&self) -> &ArmConfig {
        &self.cfg
    }

    /// Values per action: p per driven muscle.
    pub fn action_dim(&self) -> usize {
        self.muscles.action_dim()
    }

    pub fn obs_dim(&self) -> usize {
        2 * self.cfg.control_points + 6 + if matches!(self.task, ArmTask::Reach { .. }) { 8 } else { 0 } + 15 * self.task.cylinder_count()
    }

    /// Simulation steps with a cylinder touched since the last call.
    pub fn take_contact_steps(&mut self) -> u64 {
        self.sim.take_contact_steps()
    }

    /// This episode's cylinders (obstacle cases).
    pub fn cylinders(&self) -> &[Cylinder] {
        &self.cylinders
    }

    /// The simulation (the rod's state).
    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    /// The moving target's draws this episode (tracking).
    pub fn path(&self) -> Option<&TrackingPath> {
        self.path.as_ref()
    }

    /// Starts an episode; `Some(seed)` reseeds the env's random stream (the tracking target's draws).
    pub fn reset(&mut self, seed: Option<u64>) -> Vec<f64> {
        if let Some(s) = seed {
            self.rng = SplitMix64::new(s);
        }
        let path = matches!(self.task, ArmTask::Tracking).then(|| TrackingPath::draw(&mut self.rng, self.cfg.final_time, self.cfg.dt));
        let cylinders = match self.task {
            ArmTask::StructuredObstacles => structured_cylinders(),
            ArmTask::RandomObstacles => {
                let mut u = |lo: f64, hi: f64| lo + (hi - lo) * self.rng.next_f64();
                (0..12).map(|_| random_cylinder(u(PI / 3.0, 2.0 * PI / 3.0), u(PI / 3.0, 2.0 * PI / 3.0), u(-550.0, -400.0), u(0.0, 1000.0))).collect()
            }
            _ => Vec::new(),
        };
        self.start(path, cylinders).expect("the cases' own cylinders are valid")
    }

    /// Starts a random-obstacle episode among given cylinders (12, e.g. the port's draws).
    pub fn reset_with_cylinders(&mut self, cylinders: Vec<Cylinder>) -> Result<Vec<f64>, RlError> {
        if self.task != ArmTask::RandomObstacles || cylinders.len() != 12 {
            return Err(RlError::Env(format!("reset_with_cylinders: the random-obstacle case takes 12 cylinders ({} given, case {:?})", cylinders.len(), self.task)));
        }
        self.start(None, cylinders)
    }

    /// Starts a tracking episode on the given path (to replay the port's draws).
    pub fn reset_with_path(&mut self, path: TrackingPath) -> Result<Vec<f64>, RlError> {
        if !matches!(self.task, ArmTask::Tracking) {
            return Err(RlError::Env("reset_with_path: only the tracking case has a moving target".into()));
        }
        if !(path.samples >= 2 && path.samples > self.cfg.episode_steps() && path.offset.is_finite() && path.frequencies.iter().flatten().chain(&path.signs).all(|f| f.is_finite())) {
            return Err(RlError::Env(format!("reset_with_path: the path needs finite draws and more than {} samples", self.cfg.episode_steps())));
        }
        self.start(Some(path), Vec::new())
    }

    fn start(&mut self, path: Option<TrackingPath>, cylinders: Vec<Cylinder>) -> Result<Vec<f64>, RlError> {
        let law = ContactLaw::new(CONTACT_K, CONTACT_NU, 0.0, 0.0).map_err(|e| RlError::Env(e.to_string()))?;
        let obstacles = cylinders
            .iter()
            .map(|c| Obstacle::cylinder(c.start, c.direction, c.length, c.radius, law))
            .collect::<Result<Vec<_>, _>>()
            .map_err(|e| RlError::Env(format!("cylinder: {e}")))?;
        self.sim = self.initial.clone();
        for o in obstacles {
            self.sim.add_obstacle(o);
        }
        self.cylinders = cylinders;
        self.muscles.reset();
        self.path = path;
        self.steps = 0;
        self.done = false;
        Ok(self.observation())
    }

    /// The target now (mm).
    pub fn target(&self) -> V3 {
        match (self.task.fixed_target(), &self.path) {
            (Some(t), _) => t,
            (None, Some(p)) => p.at(self.steps),
            (None, None) => [0.0; 3],
        }
    }

    /// One action: the muscles' control points, then `steps_per_action` simulation steps.
    pub fn step(&mut self, action: &[f64]) -> Result<ArmStep, RlError> {
        if self.done {
            return Err(RlError::Env("step: the episode has ended (or not begun); call reset".into()));
        }
        if action.len() != self.action_dim() {
            return Err(RlError::Env(format!("action: {} values, the case takes {} (control points per muscle x muscles)", action.len(), self.action_dim())));
        }
        if let Some((i, a)) = action.iter().enumerate().find(|(_, a)| !(a.abs() <= 1.0)) {
            return Err(RlError::Env(format!("action[{i}] = {a}: each control point is in [-1, 1]")));
        }
        let blew_up = self.muscles.run(&mut self.sim, action, self.cfg.steps_per_action, None).is_err();
        self.steps += self.cfg.steps_per_action;
        let target = self.target();
        let tip = self.sim.tip();
        let d = ((target[0] - tip[0]) / 1000.0, (target[1] - tip[1]) / 1000.0, (target[2] - tip[2]) / 1000.0);
        let distance = (d.0 * d.0 + d.1 * d.1 + d.2 * d.2).sqrt();
        let mut reward = -(distance * distance);
        let mut orientation_distance = 0.0;
        if let ArmTask::Reach { orientation, .. } = &self.task {
            let q = quaternion(self.sim.rod.director.get(self.cfg.n_elements - 1));
            let qt = quaternion(*orientation);
            let c = q[0] * qt[0] + q[1] * qt[1] + q[2] * qt[2] + q[3] * qt[3];
            orientation_distance = 1.0 - c * c;
            reward -= 0.5 * orientation_distance * orientation_distance;
        }
        let mut obs = self.observation();
        let terminated = blew_up || obs.iter().any(|v| v.is_nan()) || !reward.is_finite();
        if terminated {
            let actions_left = (self.cfg.episode_steps().saturating_sub(self.steps)).div_ceil(self.cfg.steps_per_action);
            reward = self.cfg.blowup_reward + self.cfg.blowup_reward_per_remaining_action * actions_left as f64;
            obs.iter_mut().for_each(|v| *v = nan_to_num(*v));
        }
        let truncated = !terminated && (self.steps as f64) * self.cfg.dt >= self.cfg.final_time;
        self.done = terminated || truncated;
        Ok(ArmStep { obs, reward, terminated, truncated, tip_target_distance: if terminated { f64::NAN } else { distance }, orientation_distance })
    }

    /// The observation of the current state (module docs).
    pub fn observation(&self) -> Vec<f64> {
        let rod = &self.sim.rod;
        let p = self.cfg.control_points;
        let l = self.cfg.length;
        let mut obs = Vec::with_capacity(self.obs_dim());
        for kappa in [&rod.kappa.x, &rod.kappa.y] {
            let per = (rod.n - 1) / p;
            for i in 0..p {
                let seg = if i + 1 < p { &kappa[per * i..per * (i + 1)] } else { &kappa[per * i..] };
                let mean = seg.iter().sum::<f64>() / seg.len() as f64;
                obs.push(mean * l / (2.0 * PI));
            }
        }
        let tip = rod.tip();
        obs.extend(tip.iter().map(|x| x / l));
        obs.extend(self.target().iter().map(|x| x / 1000.0));
        if let ArmTask::Reach { orientation, .. } = &self.task {
            obs.extend(quaternion(rod.director.get(rod.n - 1)));
            obs.extend(quaternion(*orientation));
        }
        // The port's samples: start + (f length) direction, f = 0, 1/4, ..., 1.
        for c in &self.cylinders {
            for f in [0.0, 0.25, 0.5, 0.75, 1.0] {
                let fl = f * c.length;
                obs.extend((0..3).map(|i| (c.start[i] + fl * c.direction[i]) / l));
            }
        }
        obs
    }
}

/// The unit quaternion (w, x, y, z) of the rotation R = Q^T whose columns are the directors
/// (rows of Q): Shepperd's method, from the trace when it is positive, otherwise from the
/// largest diagonal entry (as the port computes it, so the sign convention is the same).
pub fn quaternion(q: M3) -> [f64; 4] {
    // R[i][j] = Q[j][i].
    let r = |i: usize, j: usize| q[j][i];
    let trace = r(0, 0) + r(1, 1) + r(2, 2);
    let v = if trace > 0.0 {
        let s = 2.0 * (trace + 1.0).sqrt();
        [0.25 * s, (r(2, 1) - r(1, 2)) / s, (r(0, 2) - r(2, 0)) / s, (r(1, 0) - r(0, 1)) / s]
    } else {
        let diag = [r(0, 0), r(1, 1), r(2, 2)];
        // numpy's argmax: the first of equal maxima.
        let a = (0..3).fold(0, |best, i| if diag[i] > diag[best] { i } else { best });
        let (b, c) = ((a + 1) % 3, (a + 2) % 3);
        let s = 2.0 * (1.0 + r(a, a) - r(b, b) - r(c, c)).sqrt();
        let mut v = [0.0; 4];
        v[a + 1] = 0.25 * s;
        v[0] = (r(c, b) - r(b, c)) / s;
        v[b + 1] = (r(b, a) + r(a, b)) / s;
        v[c + 1] = (r(c, a) + r(a, c)) / s;
        v
    };
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2] + v[3] * v[3]).sqrt();
    v.map(|x| x / n)
}

/// numpy's nan_to_num: NaN -> 0, +-inf -> +-f64::MAX.
fn nan_to_num(v: f64) -> f64 {
    if v.is_nan() {
        0.0
    } else if v.is_infinite() {
        f64::MAX.copysign(v)
    } else {
        v
    }
}

impl Environment for ArmEnv {
    fn obs_dim(&self) -> usize {
        ArmEnv::obs_dim(self)
    }

    fn action_space(&self) -> ActionSpace {
        let n = self.action_dim();
        ActionSpace::Box { low: vec![-1.0; n], high: vec![1.0; n] }
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RlError> {
        Ok(ArmEnv::reset(self, seed))
    }


    fn step(&mut self, action: &[f64]) -> Result<Transition, RlError> {
        let s = ArmEnv::step(self, action)?;
        let mut info = vec![("tip_target_distance", s.tip_target_distance)];
        if matches!(self.task, ArmTask::Reach { .. }) {
            info.push(("orientation_distance", s.orientation_distance));
        }
        Ok(Transition { obs: s.obs, reward: s.reward, terminated: s.terminated, truncated: s.truncated, info })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bad_arm_configs_name_the_field() {
        let bad = |f: fn(&mut ArmConfig)| {
            let mut c = ArmConfig::port();
            f(&mut c);
            ArmEnv::with_config(ArmTask::Tracking, c).unwrap_err().to_string()
        };
        assert!(bad(|c| c.control_points = 1).contains("arm.control_points"));
        assert!(bad(|c| c.n_elements = 4).contains("arm.n_elements"));
        assert!(bad(|c| c.n_elements = 1).contains("arm.n_elements"));
        assert!(bad(|c| c.dt = f64::NAN).contains("arm.dt"));
        assert!(bad(|c| c.final_time = 1e12).contains("arm.final_time"));
        assert!(bad(|c| c.steps_per_action = 0).contains("arm.steps_per_action"));
        assert!(bad(|c| c.blowup_reward = 5.0).contains("arm.blowup_reward"));
        assert!(bad(|c| c.max_rate_of_change = 0.0).contains("arm.max_rate_of_change"));
        assert!(bad(|c| c.youngs_modulus = -1.0).contains("arm.youngs_modulus"));
        assert!(bad(|c| c.damping_constant = -1.0).contains("arm.damping_constant"));
    }

    #[test]
    fn quaternion_of_known_rotations() {
        let id = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(quaternion(id), [1.0, 0.0, 0.0, 0.0]);
        // A half turn about z: the trace is -1, so the diagonal branch.
        let half = [[-1.0, 0.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0]];
        assert_eq!(quaternion(half), [0.0, 0.0, 0.0, 1.0]);
        // Turned by theta about y: (cos theta/2, 0, +-sin theta/2, 0).
        if let ArmTask::Reach { orientation, .. } = ArmTask::reach() {
            let q = quaternion(orientation);
            let h = (PI / 8.0).cos();
            assert!((q[0] - h).abs() < 1e-15 && q[1] == 0.0 && (q[2].abs() - (PI / 8.0).sin()).abs() < 1e-15 && q[3] == 0.0, "{q:?}");
        }
    }

    #[test]
    fn spaces_episode_length_and_bad_actions() {
        let mut env = ArmEnv::new(ArmTask::Tracking).unwrap();
        assert_eq!((env.obs_dim(), env.action_dim()), (18, 12));
        let obs = env.reset(Some(3));
        assert_eq!(obs.len(), 18);
        assert!(obs[..12].iter().all(|&k| k == 0.0), "straight at rest: {obs:?}");
        assert!(env.step(&[0.0; 11]).unwrap_err().to_string().contains("12"));
        assert!(env.step(&[f64::NAN; 12]).unwrap_err().to_string().contains("[-1, 1]"));
        let mut n = 0;
        loop {
            let s = env.step(&[0.0; 12]).unwrap();
            n += 1;
            assert!(!s.terminated);
            if s.truncated {
                break;
            }
        }
        assert_eq!(n, 500);
        assert!(env.step(&[0.0; 12]).is_err(), "a step after the end is refused");
        // Full-scale random actions blow the port's arm up (docs/elastica_benchmark.md): the
        // port's -100, or with the costly blow-up -100 - 4.5 per action left.
        for (cfg, per) in [(ArmConfig::port(), 0.0), (ArmConfig::port().with_costly_blowup(), -4.5)] {
            let mut env = ArmEnv::with_config(ArmTask::Tracking, cfg).unwrap();
            env.reset(Some(0));
            let mut rng = SplitMix64::new(102);
            let mut k = 0u64;
            let last = loop {
                let a: Vec<f64> = (0..12).map(|_| 2.0 * rng.next_f64() - 1.0).collect();
                let s = env.step(&a).unwrap();
                k += 1;
                if s.terminated || s.truncated {
                    break s;
                }
            };
            assert!(last.terminated && k < 500, "no blow-up in {k} actions");
            assert_eq!(last.reward, -100.0 + per * (500 - k) as f64);
            assert!(last.obs.iter().all(|v| v.is_finite()));
        }
        let reach = ArmEnv::new(ArmTask::reach()).unwrap();
        assert_eq!((reach.obs_dim(), reach.action_dim()), (26, 18));
        let mut planar = ArmEnv::new(ArmTask::StructuredObstacles).unwrap();
        assert_eq!((planar.obs_dim(), planar.action_dim()), (10 + 8 * 15, 2));
        assert_eq!(planar.reset(None).len(), 130);
        let mut random = ArmEnv::new(ArmTask::RandomObstacles).unwrap();
        assert_eq!((random.obs_dim(), random.action_dim()), (10 + 12 * 15, 4));
        random.reset(Some(5));
        let first = random.cylinders().to_vec();
        random.reset(None);
        assert_ne!(first, random.cylinders(), "a new nest every episode");
        random.reset(Some(5));
        assert_eq!(first, random.cylinders(), "the same nest for the same seed");
    }

    #[test]
    fn the_planar_case_stays_in_its_plane_until_a_cylinder_pushes_it_out() {
        // Normal torques only: the arm bends in the x-y plane, until it meets the cylinder at
        // (-200, y, 120) mm (radius 100: 30 mm of overlap with the arm's 50 mm at z = 0),
        // which pushes it toward -z. The port's contact is soft (80 N/m against torques of 1 N m):
        // the overlap grows to tens of mm, but stays below the 150 mm of the two radii.
        let mut env = ArmEnv::new(ArmTask::StructuredObstacles).unwrap();
        env.reset(None);
        let (mut touched, mut deepest) = (false, 0.0f64);
        for _ in 0..200 {
            env.step(&[0.6, 0.6]).unwrap();
            let now = env.simulation().obstacles().iter().any(|o| o.report().touching());
            touched |= now;
            if !touched {
                assert!(env.simulation().rod.position.z.iter().all(|z| *z == 0.0), "left the plane untouched");
            }
            deepest = env.simulation().obstacles().iter().fold(deepest, |d, o| d.max(o.report().penetration));
        }
        assert!(touched, "the arm reached a cylinder");
        assert!(deepest > 0.0 && deepest < 150.0, "deepest overlap {deepest} mm");
        assert!(env.simulation().rod.position.z.iter().any(|z| *z < -1.0), "pushed out of the plane");
    }

    #[test]
    fn normal_muscle_bends_the_arm_toward_the_binormal_plane() {
        // A positive torque about d1 = +z bends the rod (along +y) within the x-y plane.
        let mut env = ArmEnv::new(ArmTask::Tracking).unwrap();
        env.reset(Some(0));
        for _ in 0..50 {
            env.step(&[0.3, 0.3, 0.3, 0.3, 0.3, 0.3, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]).unwrap();
        }
        let tip = env.simulation().tip();
        assert!(tip[2].abs() < 1e-9 && tip[0].abs() > 10.0 && tip[1] < 1000.0, "{tip:?}");
    }
}
