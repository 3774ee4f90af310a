//! The benchmark's cases 1-3 as its original code ran them (GazzolaLab/Elastica-RL-control,
//! `Case1/`, `Case2/` and `Case3/ReacherSoft_Case3_main-text/set_environment.py` with the
//! arguments of their `logging_bio_args*.py`, on PyElastica 0.1): the code behind the paper's
//! released training curves. SI units. Case 3's numbers are on [`OriginalConfig::case3`] and
//! [`original_case3_cylinders`]; the list below is cases 1-2's.
//!
//! - The arm: 20 elements, L = 1 m, r = 0.05 m, density 1000, E = 1e7 Pa and G = E / 1.5
//!   (PyElastica 0.1's E / (1 + nu_Poisson) with nu_Poisson = 0.5), shear stiffness alpha_c G A
//!   with 0.1's alpha_c = 4/3 (27/28 since PyElastica 0.3), PyElastica 0.1's internal viscous
//!   dissipation nu = 30 ([`crate::dissipation`]), clamped at the base.
//! - The muscles: 6 control points each, alpha = 75 N m, no rate limit (the same rule as the
//!   port's, [`super::muscle`]); normal and binormal (case 1), and twist (case 2).
//! - Time: dt = 2e-4 s, 7 steps an action, int(int(T / dt) / 7) actions an episode: T = 10 s
//!   (7142 actions, case 1), 2 s (1428, case 2).
//! - The target, a sphere of radius 0.05 m drawn in the box [-0.6, 0.6] x [0.3, 0.9] x
//!   [-0.6, 0.6] m: case 1's moves at 0.5 m/s, reflected by the box, a new direction every
//!   500 actions ([`super::bouncing_target`]); case 2's stays, with an orientation turned by
//!   theta_y = U(-pi/2, pi/2) (directors R = [[-s, 0, c], [c, 0, s], [0, 1, 0]], s, c of theta_y).
//! - Observation (44 values, 52 in case 2): the positions of every s-th node, s = n / 10 (x of
//!   each, then y, then z: 33), the tip's speed and unit velocity (0 when at rest), [case 2: the
//!   last element's orientation quaternion], the target's position, speed and unit velocity,
//!   [case 2: its quaternion]. The quaternions are the original's w = sqrt(1 + tr Q) / 2,
//!   (x, y, z) = (Q21 - Q12, Q02 - Q20, Q10 - Q01) / (4 w), Q the directors as rows.
//! - Reward: -d^2, d = |tip - target|, plus 0.5 within 0.1 m and 1.5 more within 0.05 m. Case 2
//!   subtracts 0.5 o^2, o = 1 - (q . q_target)^2, and adds within 0.1 m 0.5 (1 - o) (+ 0.5 if
//!   o <= 0.1), within 0.05 m 1.5 (1 - o) (+ 1.5 if o <= 0.05).
//! - A blow-up ends the episode (terminated) with reward -1000 (case 1) or -10000 (case 2): the
//!   original's NaN checks (softrod detects a blow-up earlier, [`crate::error::BlowUp`]); case 2
//!   also ends on a NaN in its observation (a quaternion of a half turn). The last observation:
//!   the positions zeroed as the original does and any non-finite value 0 (case 1), all zeros
//!   (case 2). Reaching the episode's actions truncates it.

use super::bouncing_target::BouncingTarget;
use super::env::Cylinder;
use super::muscle::{MuscleAxis, Muscles};
use crate::contact::{ContactKernel, ContactLaw, Obstacle};
use crate::config::Config;
use crate::dissipation::ViscousDissipation;
use crate::error::ConfigError;
use crate::rl::env::Transition;
use crate::rl::{ActionSpace, Environment, RlError};
use crate::rng::SplitMix64;
use crate::rod::RodParams;
use crate::sim::Simulation;
use crate::vec3::V3;

/// Which of the original cases.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OriginalCase {
    /// Case 1: track the bouncing target (mode 4, dim 3.0).
    Tracking,
    /// Case 2: reach a fixed target and match its orientation (mode 2, dim 3.5).
    Reaching,
    /// Case 3: reach (-0.8, 0.5, 0.15) m past 8 fixed cylinders with the normal muscle alone
    /// (mode 1, dim 2.0; `Case3/ReacherSoft_Case3_main-text`).
    StructuredObstacles,
    /// Case 4: reach (-0.8, 0.5, 0.35) m through a nest of 12 tilted cylinders drawn once for the
    /// env (mode 1, dim 3.0; `Case4`).
    RandomObstacles,
}

/// One of case 4's cylinders as the original draws it: angles alpha, beta in U(pi/3, 2 pi/3),
/// axis d = (cos a cos b, -sin a, cos a sin b) and normal (sin a cos b, cos a, sin a sin b), both
/// normalised; start (U(-0.40, -0.55), t_y - (L/2) d_y, U(t_z - 0.5, t_z + 0.5)); L = 1 m,
/// r = 0.03 m.
#[derive(Clone, Debug, PartialEq)]
pub struct NestCylinder {
    pub cylinder: Cylinder,
    /// The normal it was built with (PyElastica 0.1's bounding box uses it).
    pub normal: V3,
}

impl NestCylinder {
    pub fn draw(rng: &mut SplitMix64, target: V3) -> Self {
        let mut u = |lo: f64, hi: f64| lo + (hi - lo) * rng.next_f64();
        let (alpha, beta) = (u(std::f64::consts::FRAC_PI_3, 2.0 * std::f64::consts::FRAC_PI_3), u(std::f64::consts::FRAC_PI_3, 2.0 * std::f64::consts::FRAC_PI_3));
        let (x, z) = (u(-0.40, -0.55), u(target[2] - 0.5, target[2] + 0.5));
        Self::from_draws(alpha, beta, x, z, target)
    }

    pub fn from_draws(alpha: f64, beta: f64, x: f64, z: f64, target: V3) -> Self {
        let (sa, ca) = (crate::math::sin(alpha), crate::math::cos(alpha));
        let (sb, cb) = (crate::math::sin(beta), crate::math::cos(beta));
        let unit = |v: V3| {
            let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
            v.map(|c| c / n)
        };
        let d = unit([ca * cb, -sa, ca * sb]);
        let normal = unit([sa * cb, ca, sa * sb]);
        let length = 1.0;
        let start = [x, target[1] - (0.5 * length * d[1]), z];
        Self { cylinder: Cylinder { start, direction: d, length, radius: 0.03 }, normal }
    }
}

/// The original cases' numbers.
#[derive(Clone, Debug, PartialEq)]
pub struct OriginalConfig {
    pub case: OriginalCase,
    pub n_elements: usize,
    /// m.
    pub length: f64,
    /// m.
    pub radius: f64,
    /// kg/m^3.
    pub density: f64,
    /// Pa.
    pub youngs_modulus: f64,
    /// Pa (the original: E / 1.5).
    pub shear_modulus: f64,
    /// The shear stiffnesses' alpha_c (PyElastica 0.1: 4/3).
    pub shear_correction: f64,
    /// Internal viscous dissipation nu (kg/(m s); the original's `NU`).
    pub dissipation: f64,
    /// s.
    pub dt: f64,
    pub steps_per_action: u64,
    /// s; the episode has int(int(final_time / dt) / steps_per_action) actions.
    pub final_time: f64,
    /// Interior control points per muscle.
    pub control_points: usize,
    /// alpha (N m).
    pub torque_scale: f64,
    /// m/s.
    pub target_speed: f64,
    /// m.
    pub target_radius: f64,
    /// The target's box (m): low and high corners.
    pub target_low: V3,
    pub target_high: V3,
    /// Actions between the target's new directions.
    pub direction_every: u64,
    /// The reward of the action that blows up.
    pub blowup_reward: f64,
    /// Largest change of a control point per simulation step (cases 1-2: none; case 3: the
    /// muscle class's default 0.01, which its env does not override).
    pub max_rate_of_change: f64,
    /// The rod's base, axis and first director.
    pub rod_start: V3,
    pub rod_direction: V3,
    pub rod_normal: V3,
    /// A target that is not drawn (cases 3-4).
    pub fixed_target: Option<V3>,
    /// The interior control points' places as fractions of the arm (p of them, increasing, in
    /// (0, 1)); None: evenly spaced, i / (p + 1), as the repository has them since commit
    /// 9be72db (2020-11-02). Before it, cases 3 and 4's muscle code placed its two at 0.4 and
    /// 0.9 (`[0.0, 0.4, 0.9, 1.0] * base_length`), and the paper's released logs are of July 2020.
    pub control_point_fractions: Option<Vec<f64>>,
}

/// Case 3's contact (PyElastica 0.1's `ExternalContact`): k = 8e4 N/m, nu = 4 kg/s, no friction;
/// its cylinders are built with the rod's normal (+y), which is also their axis.
pub const ORIGINAL_CONTACT_K: f64 = 8.0e4;
/// See [`ORIGINAL_CONTACT_K`].
pub const ORIGINAL_CONTACT_NU: f64 = 4.0;

/// A cylinder of the original cases with PyElastica 0.1's contact ([`ORIGINAL_CONTACT_K`]).
fn original_obstacle(c: &Cylinder, normal: V3) -> Result<Obstacle, ConfigError> {
    let law = ContactLaw::new(ORIGINAL_CONTACT_K, ORIGINAL_CONTACT_NU, 0.0, 0.0)?;
    Obstacle::cylinder(c.start, c.direction, c.length, c.radius, law)?.with_kernel(ContactKernel::PyElastica01 { normal })
}

/// Case 3's cylinders around the target t (radius 0.1 m, 1 m along +y from y = t_y - 0.5),
/// with the original's arithmetic.
pub fn original_case3_cylinders(t: V3) -> Vec<Cylinder> {
    let (r, l) = (0.1, 1.0);
    let y = t[1] - 0.5 * l;
    let mut s = [[0.0; 3]; 8];
    s[0] = [t[0] + 0.1 + r, y, t[2] - 0.3 * r];
    s[1] = [t[0] + 0.1 + 3.0 * r + 0.2, y, t[2] - 0.3 * r];
    s[2] = [t[0] + 0.1 + 2.0 * r + 0.1, y, t[2] + 2.2 * r];
    s[3] = [s[2][0], y, s[1][2] - 0.2 * r - r];
    s[4] = [s[2][0], y, s[3][2] - r - r];
    s[5] = [s[4][0], y, s[4][2] - r - r];
    s[6] = [s[2][0], y, s[2][2] + r + r];
    s[7] = [s[6][0], y, s[6][2] + r + r];
    s.iter().map(|&start| Cylinder { start, direction: [0.0, 1.0, 0.0], length: l, radius: r }).collect()
}

impl OriginalConfig {
    /// The case's own numbers ([`Self::case1`] to [`Self::case4`]), to change before
    /// [`OriginalEnv::with_config`].
    pub fn of(case: OriginalCase) -> Self {
        match case {
            OriginalCase::Tracking => Self::case1(),
            OriginalCase::Reaching => Self::case2(),
            OriginalCase::StructuredObstacles => Self::case3(),
            OriginalCase::RandomObstacles => Self::case4(),
        }
    }

    /// `Case1/logging_bio_args.py`'s environment.
    pub fn case1() -> Self {
        Self {
            case: OriginalCase::Tracking,
            n_elements: 20,
            length: 1.0,
            radius: 0.05,
            density: 1000.0,
            youngs_modulus: 1e7,
            shear_modulus: 1e7 / 1.5,
            shear_correction: 4.0 / 3.0,
            dissipation: 30.0,
            dt: 2e-4,
            steps_per_action: 7,
            final_time: 10.0,
            control_points: 6,
            torque_scale: 75.0,
            target_speed: 0.5,
            target_radius: 0.05,
            target_low: [-0.6, 0.3, -0.6],
            target_high: [0.6, 0.9, 0.6],
            direction_every: 500,
            blowup_reward: -1000.0,
            max_rate_of_change: f64::INFINITY,
            rod_start: [0.0; 3],
            rod_direction: [0.0, 1.0, 0.0],
            rod_normal: [0.0, 0.0, 1.0],
            fixed_target: None,
            control_point_fractions: None,
        }
    }

    /// `Case2/logging_bio_args.py`'s environment.
    pub fn case2() -> Self {
        Self { case: OriginalCase::Reaching, final_time: 2.0, target_speed: 0.0, blowup_reward: -10000.0, ..Self::case1() }
    }

    /// `Case3/ReacherSoft_Case3_main-text/logging_bio_args_OnPolicy.py`'s environment: 50
    /// elements along +z from (0, 0.5, 0), d1 = +y; dt = 1e-4 s, 14 steps an action, 5 s; 2
    /// control points; the target (-0.8, 0.5, 0.15) m; a blow-up -100.
    pub fn case3() -> Self {
        Self {
            case: OriginalCase::StructuredObstacles,
            n_elements: 50,
            dt: 1e-4,
            steps_per_action: 14,
            final_time: 5.0,
            control_points: 2,
            target_speed: 0.0,
            blowup_reward: -100.0,
            max_rate_of_change: 0.01,
            rod_start: [0.0, 0.5, 0.0],
            rod_direction: [0.0, 0.0, 1.0],
            rod_normal: [0.0, 1.0, 0.0],
            fixed_target: Some([-0.8, 0.5, 0.15]),
            ..Self::case1()
        }
    }

    /// `Case4/logging_bio_args.py`'s environment: case 3's arm and timing, normal and binormal
    /// muscles (2 control points each), the target (-0.8, 0.5, 0.35) m.
    pub fn case4() -> Self {
        Self { case: OriginalCase::RandomObstacles, fixed_target: Some([-0.8, 0.5, 0.35]), ..Self::case3() }
    }

    /// The muscles the simulation carries, and how many of them (the first) the action drives.
    fn axes(&self) -> (&'static [MuscleAxis], usize) {
        match self.case {
            OriginalCase::Tracking => (&[MuscleAxis::Normal, MuscleAxis::Binormal], 2),
            OriginalCase::Reaching => (&[MuscleAxis::Normal, MuscleAxis::Binormal, MuscleAxis::Twist], 3),
            OriginalCase::StructuredObstacles => (&[MuscleAxis::Normal, MuscleAxis::Binormal, MuscleAxis::Twist], 1),
            OriginalCase::RandomObstacles => (&[MuscleAxis::Normal, MuscleAxis::Binormal, MuscleAxis::Twist], 2),
        }
    }

    fn cylinder_count(&self) -> usize {
        match self.case {
            OriginalCase::StructuredObstacles => 8,
            OriginalCase::RandomObstacles => 12,
            _ => 0,
        }
    }

    /// Actions an episode: int(int(final_time / dt) / steps_per_action).
    pub fn episode_actions(&self) -> u64 {
        ((self.final_time / self.dt) as u64) / self.steps_per_action
    }

    /// Every s-th node is observed, s = n / 10 (at least 1).
    fn node_stride(&self) -> usize {
        (self.n_elements / 10).max(1)
    }

    pub fn obs_dim(&self) -> usize {
        let base = 3 * (self.n_elements / self.node_stride() + 1) + 4;
        match self.case {
            OriginalCase::Tracking => base + 7,
            OriginalCase::Reaching => base + 15,
            OriginalCase::StructuredObstacles | OriginalCase::RandomObstacles => base + 3 + 15 * self.cylinder_count(),
        }
    }

    /// Checks every field; errors name it (prefixed `original.`) and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        super::config::validate_arm_loop("original", self.control_points, self.n_elements, self.dt, self.final_time, self.steps_per_action)?;
        for (field, v) in [("original.torque_scale", self.torque_scale), ("original.target_radius", self.target_radius)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(ConfigError::new(field, v, "a finite number > 0"));
            }
        }
        if self.episode_actions() == 0 {
            return Err(ConfigError::new("original.final_time", self.final_time, "long enough for one action (final_time / dt >= steps_per_action)"));
        }
        if self.direction_every == 0 {
            return Err(ConfigError::new("original.direction_every", self.direction_every, "an integer >= 1"));
        }
        if !(self.target_speed.is_finite() && self.target_speed >= 0.0) {
            return Err(ConfigError::new("original.target_speed", self.target_speed, "a finite number >= 0 (m/s)"));
        }
        if !(0..3).all(|a| self.target_low[a].is_finite() && self.target_high[a].is_finite() && self.target_high[a] - self.target_low[a] > 2.0 * self.target_radius) {
            return Err(ConfigError::new("original.target_high", format!("{:?}", self.target_high), format!("finite corners, each side wider than the target's diameter (low {:?})", self.target_low)));
        }
        if !(self.blowup_reward.is_finite() && self.blowup_reward <= 0.0) {
            return Err(ConfigError::new("original.blowup_reward", self.blowup_reward, "a finite number <= 0"));
        }
        if !(self.max_rate_of_change > 0.0) {
            return Err(ConfigError::new("original.max_rate_of_change", self.max_rate_of_change, "a number > 0 (inf: no limit)"));
        }
        if let Some(f) = &self.control_point_fractions {
            let inside = f.iter().all(|v| v.is_finite() && *v > 0.0 && *v < 1.0) && f.windows(2).all(|w| w[1] > w[0]);
            if f.len() != self.control_points || !inside {
                return Err(ConfigError::new("original.control_point_fractions", format!("{f:?}"), format!("{} increasing numbers in (0, 1), one a control point", self.control_points)));
            }
        }
        if let Some(t) = self.fixed_target {
            if !t.iter().all(|v| v.is_finite()) {
                return Err(ConfigError::new("original.fixed_target", format!("{t:?}"), "three finite numbers (m)"));
            }
        }
        ViscousDissipation::new(self.dissipation).map_err(|e| ConfigError { field: "original.dissipation".into(), ..e })?;
        self.simulation_config().validate().map_err(|e| ConfigError { field: e.field.replacen("rod.", "original.", 1), ..e })
    }

    /// The rod along +y from the origin, d1 = +z; no analytical damper (the dissipation is a
    /// forcing); the thesis actuation left with zero commands (it adds nothing).
    pub fn simulation_config(&self) -> Config {
        let mut cfg = Config::thesis();
        cfg.rod = RodParams {
            n_elements: self.n_elements,
            length: self.length,
            radius: self.radius,
            density: self.density,
            youngs_modulus: self.youngs_modulus,
            shear_modulus: Some(self.shear_modulus),
            shear_correction: Some(self.shear_correction),
            start: self.rod_start,
            direction: self.rod_direction,
            normal: self.rod_normal,
        };
        cfg.time.dt = Some(self.dt);
        cfg.time.dt_factor = None;
        cfg.damping.constant = 0.0;
        cfg.actuation.steps_per_control = self.steps_per_action;
        cfg
    }
}

/// One step's outcome.
#[derive(Clone, Debug, PartialEq)]
pub struct OriginalStep {
    pub obs: Vec<f64>,
    pub reward: f64,
    pub terminated: bool,
    pub truncated: bool,
    /// |tip - target| (m; NaN after a blow-up).
    pub tip_target_distance: f64,
}

/// The original case 1 or 2.
#[derive(Clone, Debug)]
pub struct OriginalEnv {
    /// Case 2's target orientation (quaternion w, x, y, z).
    target_orientation: [f64; 4],
    /// Case 3's or 4's cylinders, and the normals they were built with.
    cylinders: Vec<Cylinder>,
    normals: Vec<V3>,
    /// The last observation returned (case 3 fills a blow-up's NaN from it).
    last_obs: Vec<f64>,
    cfg: OriginalConfig,
    initial: Simulation,
    sim: Simulation,
    dissipation: ViscousDissipation,
    muscles: Muscles,
    target: BouncingTarget,
    /// Directions to take, in order, instead of drawing them (a replayed episode).
    replay: Vec<[f64; 2]>,
    rng: SplitMix64,
    actions: u64,
    done: bool,
}

impl OriginalEnv {
    /// An original case with its own numbers.
    pub fn new(case: OriginalCase) -> Self {
        Self::with_config(OriginalConfig::of(case)).expect("the cases' own numbers are valid")
    }

    pub fn with_config(cfg: OriginalConfig) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let mut initial = Simulation::new(&cfg.simulation_config())?;
        let dissipation = ViscousDissipation::new(cfg.dissipation)?;
        let cylinders = match (cfg.case, cfg.fixed_target) {
            (OriginalCase::StructuredObstacles, Some(t)) => original_case3_cylinders(t),
            _ => Vec::new(),
        };
        let normals = vec![cfg.rod_normal; cylinders.len()];
        for (c, &normal) in cylinders.iter().zip(&normals) {
            initial.add_obstacle(original_obstacle(c, normal)?);
        }
        let (axes, driven) = cfg.axes();
        let mut muscles = Muscles::new(axes, driven, cfg.control_points, cfg.length, cfg.torque_scale, cfg.max_rate_of_change);
        if let Some(f) = &cfg.control_point_fractions {
            muscles = muscles.with_knot_fractions(cfg.length, f);
        }
        Ok(Self {
            muscles,
            target_orientation: [1.0, 0.0, 0.0, 0.0],
            cylinders,
            normals,
            last_obs: Vec::new(),
            target: BouncingTarget::new([0.0, 0.6, 0.0], [0.0, 0.0], cfg.target_speed, cfg.target_radius, cfg.target_low, cfg.target_high),
            sim: initial.clone(),
            initial,
            dissipation,
            replay: Vec::new(),
            rng: SplitMix64::new(0),
            actions: 0,
            done: true,
            cfg,
        })
    }

    pub fn config(&self) -> &OriginalConfig {
        &self.cfg
    }

    pub fn action_dim(&self) -> usize {
        self.muscles.action_dim()
    }

    pub fn obs_dim(&self) -> usize {
        self.cfg.obs_dim()
    }

    pub fn simulation(&self) -> &Simulation {
        &self.sim
    }

    pub fn target(&self) -> &BouncingTarget {
        &self.target
    }

    /// Starts an episode; `Some(seed)` reseeds the env's random stream (the target's draws: its
    /// start, then its direction (case 1) or its orientation theta_y = U(-pi/2, pi/2) (case 2)).
    pub fn reset(&mut self, seed: Option<u64>) -> Vec<f64> {
        if let Some(s) = seed {
            self.rng = SplitMix64::new(s);
        }
        if let Some(t) = self.cfg.fixed_target {
            if self.cfg.case == OriginalCase::RandomObstacles && (self.cylinders.is_empty() || seed.is_some()) {
                // The original draws its nest once, when the env is made: here on the first
                // reset, and again on a reset with a seed.
                let nest: Vec<NestCylinder> = (0..12).map(|_| NestCylinder::draw(&mut self.rng, t)).collect();
                self.set_nest(nest).expect("drawn cylinders are valid");
            }
            return self.start(t, [0.0; 2], Vec::new(), 0.0);
        }
        let start = BouncingTarget::draw_start(&mut self.rng, self.cfg.target_low, self.cfg.target_high);
        match self.cfg.case {
            OriginalCase::StructuredObstacles | OriginalCase::RandomObstacles => unreachable!("cases 3-4 have a fixed target"),
            OriginalCase::Tracking => {
                let first = BouncingTarget::draw_direction(&mut self.rng);
                self.start(start, first, Vec::new(), 0.0)
            }
            OriginalCase::Reaching => {
                let theta_y = -std::f64::consts::FRAC_PI_2 + std::f64::consts::PI * self.rng.next_f64();
                self.start(start, [0.0; 2], Vec::new(), theta_y)
            }
        }
    }

    /// Starts a case 1 episode with given draws (to replay the original's): the target's start,
    /// its first direction and those it takes every `direction_every` actions after.
    pub fn reset_with_draws(&mut self, start: V3, directions: &[[f64; 2]]) -> Result<Vec<f64>, RlError> {
        if self.cfg.case != OriginalCase::Tracking {
            return Err(RlError::Env("reset_with_draws: case 1 (tracking); case 2 takes reset_with_target".into()));
        }
        if directions.is_empty() || !start.iter().chain(directions.iter().flatten()).all(|v| v.is_finite()) {
            return Err(RlError::Env("reset_with_draws: a finite start and at least one direction (finite angles)".into()));
        }
        let mut later = directions[1..].to_vec();
        later.reverse();
        Ok(self.start(start, directions[0], later, 0.0))
    }

    /// Starts a case 2 episode with a given target: its position (m) and theta_y (rad).
    pub fn reset_with_target(&mut self, position: V3, theta_y: f64) -> Result<Vec<f64>, RlError> {
        if self.cfg.case != OriginalCase::Reaching {
            return Err(RlError::Env("reset_with_target: case 2 (reaching); case 1 takes reset_with_draws".into()));
        }
        if !(position.iter().all(|v| v.is_finite()) && theta_y.is_finite()) {
            return Err(RlError::Env("reset_with_target: a finite position and angle".into()));
        }
        Ok(self.start(position, [0.0; 2], Vec::new(), theta_y))
    }

    /// Case 2's target orientation (w, x, y, z).
    pub fn target_orientation(&self) -> [f64; 4] {
        self.target_orientation
    }

    fn start(&mut self, start: V3, first: [f64; 2], replay: Vec<[f64; 2]>, theta_y: f64) -> Vec<f64> {
        self.sim = self.initial.clone();
        self.sim.clear_forcing();
        self.sim.add_forcing(self.dissipation);
        self.muscles.reset();
        self.target = BouncingTarget::new(start, first, self.cfg.target_speed, self.cfg.target_radius, self.cfg.target_low, self.cfg.target_high);
        self.replay = replay;
        if self.cfg.case == OriginalCase::Reaching {
            let (sy, cy) = (crate::math::sin(theta_y), crate::math::cos(theta_y));
            self.target_orientation = naive_quaternion([[-sy, 0.0, cy], [cy, 0.0, sy], [0.0, 1.0, 0.0]]);
        }
        self.actions = 0;
        self.done = false;
        self.last_obs = self.observation(false);
        self.last_obs.clone()
    }

    /// Case 3's or 4's cylinders.
    pub fn cylinders(&self) -> &[Cylinder] {
        &self.cylinders
    }

    /// The normals the cylinders were built with (their bounding boxes use them).
    pub fn nest_normals(&self) -> &[V3] {
        &self.normals
    }

    /// Case 4 with a given nest (12 cylinders, e.g. the original's draws), kept until the next
    /// reset with a seed; starts an episode.
    pub fn reset_with_nest(&mut self, nest: Vec<NestCylinder>) -> Result<Vec<f64>, RlError> {
        if self.cfg.case != OriginalCase::RandomObstacles || nest.len() != 12 {
            return Err(RlError::Env(format!("reset_with_nest: case 4 takes 12 cylinders ({} given, case {:?})", nest.len(), self.cfg.case)));
        }
        self.set_nest(nest).map_err(|e| RlError::Env(format!("cylinder: {e}")))?;
        let t = self.cfg.fixed_target.expect("case 4's target is fixed");
        Ok(self.start(t, [0.0; 2], Vec::new(), 0.0))
    }

    fn set_nest(&mut self, nest: Vec<NestCylinder>) -> Result<(), ConfigError> {
        let mut initial = Simulation::new(&self.cfg.simulation_config())?;
        for c in &nest {
            initial.add_obstacle(original_obstacle(&c.cylinder, c.normal)?);
        }
        self.initial = initial;
        self.normals = nest.iter().map(|c| c.normal).collect();
        self.cylinders = nest.into_iter().map(|c| c.cylinder).collect();
        Ok(())
    }

    /// Simulation steps with a cylinder touched since the last call.
    pub fn take_contact_steps(&mut self) -> u64 {
        self.sim.take_contact_steps()
    }

    /// One action: the muscles' control points for `steps_per_action` steps of the arm and the target.
    pub fn step(&mut self, action: &[f64]) -> Result<OriginalStep, RlError> {
        if self.done {
            return Err(RlError::Env("step: the episode has ended (or not begun); call reset".into()));
        }
        if action.len() != self.action_dim() {
            return Err(RlError::Env(format!("action: {} values, the case takes {} (control points per muscle x muscles)", action.len(), self.action_dim())));
        }
        if let Some((i, a)) = action.iter().enumerate().find(|(_, a)| !(a.abs() <= 1.0)) {
            return Err(RlError::Env(format!("action[{i}] = {a}: each control point is in [-1, 1]")));
        }
        let blew_up = self.muscles.run(&mut self.sim, action, self.cfg.steps_per_action, Some(self.dissipation)).is_err();
        if self.cfg.case == OriginalCase::Tracking {
            for _ in 0..self.cfg.steps_per_action {
                self.target.step(self.cfg.dt);
            }
        }
        self.actions += 1;
        if self.cfg.case == OriginalCase::Tracking && self.actions % self.cfg.direction_every == 0 {
            let d = self.replay.pop().unwrap_or_else(|| BouncingTarget::draw_direction(&mut self.rng));
            self.target.set_direction(d);
        }
        let tip = self.sim.tip();
        let t = self.target.position;
        let distance = ((tip[0] - t[0]).powi(2) + (tip[1] - t[1]).powi(2) + (tip[2] - t[2]).powi(2)).sqrt();
        let mut obs = self.observation(blew_up && matches!(self.cfg.case, OriginalCase::Tracking | OriginalCase::Reaching));
        let reaching = self.cfg.case == OriginalCase::Reaching;
        // Case 2 also ends on a non-finite observation (its quaternion), all zeros.
        let terminated = blew_up || !distance.is_finite() || (reaching && obs.iter().any(|v| !v.is_finite()));
        if terminated {
            match self.cfg.case {
                OriginalCase::Reaching => obs.iter_mut().for_each(|v| *v = 0.0),
                OriginalCase::Tracking => obs.iter_mut().for_each(|v| *v = if v.is_finite() { *v } else { 0.0 }),
                // Case 3 keeps the last observation's value where the new one is not finite.
                OriginalCase::StructuredObstacles | OriginalCase::RandomObstacles => obs.iter_mut().zip(&self.last_obs).for_each(|(v, last)| {
                    if !v.is_finite() {
                        *v = *last
                    }
                }),
            }
        }
        self.last_obs.clone_from(&obs);
        let reward = if terminated {
            self.cfg.blowup_reward
        } else {
            let mut r = -(distance * distance);
            let o = if reaching {
                let q = self.tip_orientation();
                let qt = self.target_orientation;
                let c = q[0] * qt[0] + q[1] * qt[1] + q[2] * qt[2] + q[3] * qt[3];
                let o = 1.0 - c * c;
                r += 0.5 * -(o * o);
                o
            } else {
                0.0
            };
            // The two tiers: within 0.1 m 0.5 (and case 2's 0.5 (1 - o), 0.5 more if o <= 0.1),
            // within 0.05 m 1.5 (1.5 (1 - o), 1.5 if o <= 0.05).
            for (radius, bonus) in [(0.1, 0.5), (0.05, 1.5)] {
                if distance <= radius {
                    r += bonus;
                    if reaching {
                        r += bonus * (1.0 - o);
                        if o.abs() <= radius {
                            r += bonus;
                        }
                    }
                }
            }
            r
        };
        let truncated = !terminated && self.actions >= self.cfg.episode_actions();
        self.done = terminated || truncated;
        Ok(OriginalStep { obs, reward, terminated, truncated, tip_target_distance: if terminated { f64::NAN } else { distance } })
    }

    /// The last element's orientation, as the original computes it (module docs).
    pub fn tip_orientation(&self) -> [f64; 4] {
        naive_quaternion(self.sim.rod.director.get(self.cfg.n_elements - 1))
    }

    /// The observation (module docs), non-finite values kept; `blown_up` zeroes the positions,
    /// as the original does.
    fn observation(&self, blown_up: bool) -> Vec<f64> {
        let reaching = self.cfg.case == OriginalCase::Reaching;
        let rod = &self.sim.rod;
        let s = self.cfg.node_stride();
        let mut obs = Vec::with_capacity(self.obs_dim());
        for axis in [&rod.position.x, &rod.position.y, &rod.position.z] {
            obs.extend(axis.iter().step_by(s).map(|&x| if blown_up { 0.0 } else { x }));
        }
        let n = rod.n;
        push_speed_and_direction(&mut obs, [rod.velocity.x[n], rod.velocity.y[n], rod.velocity.z[n]]);
        if reaching {
            obs.extend(self.tip_orientation());
        }
        obs.extend(self.target.position);
        if matches!(self.cfg.case, OriginalCase::StructuredObstacles | OriginalCase::RandomObstacles) {
            // Five points along each cylinder's axis: start + f L d, f = 0, 1/4, ..., 1. Case 4's
            // code takes `start` there from the rod's base (a variable of the same name), so its
            // points run from (0, 0.5, 0) along each axis: kept.
            for c in &self.cylinders {
                let from = if self.cfg.case == OriginalCase::RandomObstacles { self.cfg.rod_start } else { c.start };
                for f in crate::rod::construction::linspace(0.0, c.length, 5) {
                    obs.extend((0..3).map(|i| from[i] + c.direction[i] * f));
                }
            }
            return obs;
        }
        push_speed_and_direction(&mut obs, self.target.velocity);
        if reaching {
            obs.extend(self.target_orientation);
        }
        obs
    }
}

/// The original's quaternion of directors Q (rows d1, d2, d3): w = sqrt(1 + tr Q) / 2, (x, y, z)
/// = (Q21 - Q12, Q02 - Q20, Q10 - Q01) / (4 w); NaN or infinite near a half turn, as there.
fn naive_quaternion(q: [[f64; 3]; 3]) -> [f64; 4] {
    let w = (1.0 + q[0][0] + q[1][1] + q[2][2]).sqrt() / 2.0;
    [w, (q[2][1] - q[1][2]) / (4.0 * w), (q[0][2] - q[2][0]) / (4.0 * w), (q[1][0] - q[0][1]) / (4.0 * w)]
}

/// |v| and v / |v| (zeros when |v| = 0).
fn push_speed_and_direction(obs: &mut Vec<f64>, v: V3) {
    let norm = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    obs.push(norm);
    obs.extend(v.map(|c| if norm != 0.0 { c / norm } else { 0.0 }));
}

impl Environment for OriginalEnv {
    fn obs_dim(&self) -> usize {
        OriginalEnv::obs_dim(self)
    }

    fn action_space(&self) -> ActionSpace {
        let n = self.action_dim();
        ActionSpace::Box { low: vec![-1.0; n], high: vec![1.0; n] }
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RlError> {
        Ok(OriginalEnv::reset(self, seed))
    }

    fn step(&mut self, action: &[f64]) -> Result<Transition, RlError> {
        let s = OriginalEnv::step(self, action)?;
        Ok(Transition { obs: s.obs, reward: s.reward, terminated: s.terminated, truncated: s.truncated, info: vec![("tip_target_distance", s.tip_target_distance)] })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn spaces_episode_length_and_the_reset_observation() {
        let mut env = OriginalEnv::new(OriginalCase::Tracking);
        assert_eq!((env.obs_dim(), env.action_dim(), env.config().episode_actions()), (44, 12, 7142));
        let reach = OriginalEnv::new(OriginalCase::Reaching);
        assert_eq!((reach.obs_dim(), reach.action_dim(), reach.config().episode_actions()), (52, 18, 1428));
        let obs = env.reset(Some(0));
        assert_eq!(obs.len(), 44);
        // Nodes 0, 2, ..., 20 of the straight arm along +y: x = z = 0, y = 0, 0.1, ..., 1.
        assert!(obs[..11].iter().chain(&obs[22..33]).all(|&v| v == 0.0));
        assert!((0..11).all(|i| (obs[11 + i] - 0.1 * i as f64).abs() < 1e-15));
        assert_eq!(&obs[33..37], &[0.0; 4], "the tip at rest");
        assert_eq!(obs[40], 0.5, "the target's speed");
        assert!(env.step(&[0.0; 11]).is_err() && env.step(&[2.0; 12]).is_err());
    }

    #[test]
    fn control_point_places_are_checked_and_move_the_arm() {
        let mut cfg = OriginalConfig::case3();
        for bad in [vec![0.4], vec![0.9, 0.4], vec![0.0, 0.9], vec![0.4, f64::NAN]] {
            cfg.control_point_fractions = Some(bad);
            let e = OriginalEnv::with_config(cfg.clone()).unwrap_err();
            assert_eq!(e.field, "original.control_point_fractions");
        }
        let tip_after = |f: Option<Vec<f64>>| {
            let mut cfg = OriginalConfig::case3();
            cfg.control_point_fractions = f;
            let mut env = OriginalEnv::with_config(cfg).unwrap();
            env.reset(None);
            for _ in 0..20 {
                env.step(&[0.5, -0.5, 0.0, 0.0][..env.action_dim()]).unwrap();
            }
            env.simulation().tip()
        };
        let third = 1.0 / 3.0;
        assert_eq!(tip_after(None), tip_after(Some(vec![third, 2.0 * third])), "evenly spaced is the default");
        assert_ne!(tip_after(None), tip_after(Some(vec![0.4, 0.9])));
    }

    #[test]
    fn the_reward_adds_the_bonuses_near_the_target() {
        // The target placed on the rest tip (0, 1, 0) and still: distance 0, -0 + 0.5 + 1.5.
        let mut cfg = OriginalConfig::case1();
        cfg.target_speed = 0.0;
        cfg.target_high = [0.6, 1.2, 0.6];
        let mut env = OriginalEnv::with_config(cfg).unwrap();
        env.reset_with_draws([0.0, 1.0, 0.0], &[[0.0, 0.0]]).unwrap();
        assert!(env.reset_with_target([0.0; 3], 0.0).is_err());
        env.reset_with_draws([0.0, 1.0, 0.0], &[[0.0, 0.0]]).unwrap();
        let s = env.step(&[0.0; 12]).unwrap();
        assert!(s.tip_target_distance < 1e-12 && s.reward == 2.0, "{s:?}");
        // 0.07 m away: only the outer bonus.
        env.reset_with_draws([0.07, 1.0, 0.0], &[[0.0, 0.0]]).unwrap();
        let s = env.step(&[0.0; 12]).unwrap();
        assert!((s.reward - (0.5 - 0.07f64.powi(2))).abs() < 1e-12, "{s:?}");
    }

    #[test]
    fn bad_configs_name_the_field() {
        let bad = |f: fn(&mut OriginalConfig)| {
            let mut c = OriginalConfig::case1();
            f(&mut c);
            OriginalEnv::with_config(c).unwrap_err().to_string()
        };
        assert!(bad(|c| c.dissipation = -1.0).contains("original.dissipation"));
        assert!(bad(|c| c.control_points = 1).contains("original.control_points"));
        assert!(bad(|c| c.final_time = 1e-4).contains("original.final_time"));
        assert!(bad(|c| c.direction_every = 0).contains("original.direction_every"));
        assert!(bad(|c| c.target_high = [0.6, 0.35, 0.6]).contains("original.target_high"));
        assert!(bad(|c| c.youngs_modulus = f64::NAN).contains("original.youngs_modulus"));
    }

    #[test]
    fn case4_draws_its_nest_once_and_again_on_a_seeded_reset() {
        let mut env = OriginalEnv::new(OriginalCase::RandomObstacles);
        assert_eq!((env.obs_dim(), env.action_dim(), env.config().episode_actions()), (220, 4, 3571));
        let obs = env.reset(Some(3));
        let first = env.cylinders().to_vec();
        assert_eq!((first.len(), obs.len()), (12, 220));
        for c in &first {
            let n = c.direction.iter().map(|v| v * v).sum::<f64>().sqrt();
            assert!((n - 1.0).abs() < 1e-15 && c.radius == 0.03 && c.length == 1.0);
            assert!((-0.55..=-0.40).contains(&c.start[0]) && (-0.15..=0.85).contains(&c.start[2]));
            // The axis crosses the target's height y = 0.5 at its middle.
            assert!((c.start[1] + 0.5 * c.direction[1] - 0.5).abs() < 1e-15);
        }
        env.reset(None);
        assert_eq!(env.cylinders(), &first[..], "one nest for the env");
        env.reset(Some(4));
        assert_ne!(env.cylinders(), &first[..], "a seeded reset draws another");
        env.reset(Some(3));
        assert_eq!(env.cylinders(), &first[..], "the same seed, the same nest");
        // Case 3's fixed nest: the 8 cylinders around its target.
        let case3 = OriginalEnv::new(OriginalCase::StructuredObstacles);
        assert_eq!((case3.cylinders().len(), case3.obs_dim(), case3.action_dim()), (8, 160, 2));
        assert!(env.reset_with_nest(Vec::new()).is_err());
    }

    #[test]
    fn case2_rewards_the_orientation_and_its_quaternions_are_unit() {
        // The straight arm's tip: d1 = z, d2 = x, d3 = y, a rotation by 2 pi / 3 about (1, 1, 1)
        // / sqrt 3: q = (1/2, 1/2, 1/2, 1/2).
        let mut env = OriginalEnv::new(OriginalCase::Reaching);
        let obs = env.reset_with_target([0.0, 1.0, 0.0], 0.3).unwrap();
        assert_eq!(env.tip_orientation(), [0.5; 4]);
        assert_eq!(&obs[37..41], &[0.5; 4]);
        let qt = env.target_orientation();
        assert!((qt.iter().map(|v| v * v).sum::<f64>() - 1.0).abs() < 1e-15, "{qt:?}");
        assert_eq!(&obs[48..52], &qt);
        // On the target, so d = 0: -0.5 o^2 + 0.5 + 0.5 (1 - o) + 1.5 + 1.5 (1 - o) (+ the
        // orientation bonuses if o is small).
        let s = env.step(&[0.0; 18]).unwrap();
        let c: f64 = env.tip_orientation().iter().zip(&qt).map(|(a, b)| a * b).sum();
        let o = 1.0 - c * c;
        let mut want = -0.5 * o * o + 2.0 + 2.0 * (1.0 - o);
        if o <= 0.1 {
            want += 0.5;
        }
        if o <= 0.05 {
            want += 1.5;
        }
        assert!((s.reward - want).abs() < 1e-12, "{} vs {want}, o = {o}", s.reward);
        assert!(env.reset_with_draws([0.0; 3], &[[0.0; 2]]).is_err());
    }
}
