//! The arm and its control loop, with the numbers of the benchmark's Gymnasium port
//! (gym-softrobot 0.3.0, `envs/soft_arm`), in its units: millimetres, grams, seconds (so E = 2e6 is 2 MPa, a density of 1e-3 is
//! 1000 kg/m^3 and a torque of 1e9 is 1 N m).

use crate::config::Config;
use crate::error::ConfigError;
use crate::rod::RodParams;

/// The benchmark arm: a uniform Cosserat rod clamped at its base, driven by spline muscle torques.
#[derive(Clone, Debug, PartialEq)]
pub struct ArmConfig {
    /// Elements (the port: 40).
    pub n_elements: usize,
    /// Rest length L (mm; the port: 1000).
    pub length: f64,
    /// Radius (mm; the port: 50).
    pub radius: f64,
    /// Density (g/mm^3; the port: 1000 x 1e-6 = 1e-3, i.e. 1000 kg/m^3).
    pub density: f64,
    /// Young's modulus (g/(mm s^2) = Pa; the port: 2e6). The shear modulus is E/3, PyElastica's default.
    pub youngs_modulus: f64,
    /// `AnalyticalLinearDamper` constant (1/s; the port: E 1e-7 = 0.2).
    pub damping_constant: f64,
    /// Time step (s; the port: 2e-4).
    pub dt: f64,
    /// Simulation steps per action (the port: rint(0.01 / dt) = 50).
    pub steps_per_action: u64,
    /// The episode ends (truncated) once steps x dt >= this (s; the port: 5).
    pub final_time: f64,
    /// Interior spline control points per muscle (the port: 6 for cases 1-2, 2 for 3-4).
    pub control_points: usize,
    /// Torque scale alpha = `torque_scale` x radius x E (the port: 10, alpha = 1e9 g mm^2/s^2 = 1 N m).
    pub torque_scale: f64,
    /// Largest change of a control point per action (the port: infinite).
    pub max_rate_of_change: f64,
    /// Reward of the action that blows up (the port: -100).
    pub blowup_reward: f64,
    /// Added to `blowup_reward` per action the episode had left (the port: 0). With the port's
    /// 0 a blow-up can pay: an episode costs up to d^2 <= ~4 m^2 an action, so ending it early for
    /// -100 beats living on far from the target (PPO learns to blow up, docs/elastica_benchmark.md);
    /// -4.5 (the largest cost of an action, 4 m^2 plus case 2's 0.5) makes a blow-up never pay.
    pub blowup_reward_per_remaining_action: f64,
}

impl ArmConfig {
    /// gym-softrobot 0.3.0's arm (every case).
    pub fn port() -> Self {
        Self {
            n_elements: 40,
            length: 1000.0,
            radius: 50.0,
            density: 1e-3,
            youngs_modulus: 2e6,
            damping_constant: 2e6 * 1e-7,
            dt: 2e-4,
            steps_per_action: 50,
            final_time: 5.0,
            control_points: 6,
            torque_scale: 10.0,
            max_rate_of_change: f64::INFINITY,
            blowup_reward: -100.0,
            blowup_reward_per_remaining_action: 0.0,
        }
    }

    /// The port's arm with a blow-up that never pays (-100 - 4.5 per remaining action).
    pub fn with_costly_blowup(mut self) -> Self {
        self.blowup_reward_per_remaining_action = -4.5;
        self
    }

    /// alpha = torque_scale x radius x E.
    pub fn torque_amplitude(&self) -> f64 {
        self.torque_scale * self.radius * self.youngs_modulus
    }

    /// Simulation steps of a whole episode: the first k with k dt >= final_time.
    pub fn episode_steps(&self) -> u64 {
        let mut k = (self.final_time / self.dt).floor().max(0.0) as u64;
        while (k as f64) * self.dt < self.final_time {
            k += 1;
        }
        while k > 0 && ((k - 1) as f64) * self.dt >= self.final_time {
            k -= 1;
        }
        k
    }

    /// Checks every field; errors name it (prefixed `arm.`) and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        validate_arm_loop("arm", self.control_points, self.n_elements, self.dt, self.final_time, self.steps_per_action)?;
        if !(self.torque_scale.is_finite() && self.torque_scale > 0.0) {
            return Err(ConfigError::new("arm.torque_scale", self.torque_scale, "a finite number > 0"));
        }
        for (field, v) in [("arm.blowup_reward", self.blowup_reward), ("arm.blowup_reward_per_remaining_action", self.blowup_reward_per_remaining_action)] {
            if !(v.is_finite() && v <= 0.0) {
                return Err(ConfigError::new(field, v, "a finite number <= 0"));
            }
        }
        if !(self.max_rate_of_change > 0.0) {
            return Err(ConfigError::new("arm.max_rate_of_change", self.max_rate_of_change, "a number > 0 (inf: no limit)"));
        }
        self.simulation_config().validate().map_err(|e| ConfigError { field: e.field.replacen("rod.", "arm.", 1).replacen("damping.constant", "arm.damping_constant", 1), ..e })
    }

    /// The simulator's config: the rod along +y from the origin, d1 = +z (the port's), the
    /// damper, dt; the thesis actuation is left in place with zero commands (it adds nothing).
    pub fn simulation_config(&self) -> Config {
        let mut cfg = Config::thesis();
        cfg.rod = RodParams {
            n_elements: self.n_elements,
            length: self.length,
            radius: self.radius,
            density: self.density,
            youngs_modulus: self.youngs_modulus,
            shear_modulus: None,
            shear_correction: None,
            start: [0.0; 3],
            direction: [0.0, 1.0, 0.0],
            normal: [0.0, 0.0, 1.0],
        };
        cfg.time.dt = Some(self.dt);
        cfg.time.dt_factor = None;
        cfg.damping.constant = self.damping_constant;
        cfg.actuation.steps_per_control = self.steps_per_action;
        cfg
    }
}

/// The checks every arm config shares (fields `{prefix}.*`): 2..=64 control points, more
/// elements than control points, dt and final_time finite and > 0 with at most 1e9 steps, and
/// 1..=1e6 steps an action.
pub(crate) fn validate_arm_loop(prefix: &str, control_points: usize, n_elements: usize, dt: f64, final_time: f64, steps_per_action: u64) -> Result<(), ConfigError> {
    if !(2..=64).contains(&control_points) {
        return Err(ConfigError::new(format!("{prefix}.control_points"), control_points, "an integer in 2..=64"));
    }
    if n_elements < control_points + 1 {
        return Err(ConfigError::new(format!("{prefix}.n_elements"), n_elements, format!("at least {prefix}.control_points + 1 = {}", control_points + 1)));
    }
    for (field, v) in [("dt", dt), ("final_time", final_time)] {
        if !(v.is_finite() && v > 0.0) {
            return Err(ConfigError::new(format!("{prefix}.{field}"), v, "a finite number > 0"));
        }
    }
    if !(final_time / dt <= 1e9) {
        return Err(ConfigError::new(format!("{prefix}.final_time"), final_time, format!("at most 1e9 steps of {prefix}.dt = {dt} s")));
    }
    if !(1..=1_000_000).contains(&steps_per_action) {
        return Err(ConfigError::new(format!("{prefix}.steps_per_action"), steps_per_action, "an integer in 1..=1000000"));
    }
    Ok(())
}
