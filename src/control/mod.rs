//! Model-based and data-driven baselines for the thesis reaching task, to set the PPO results
//! against: what the best action sequence achieves with the simulator as the model
//! ([`optimum`]), a closed-loop Jacobian controller that sees only the tip and its own forces
//! ([`jacobian`]), and a supervised inverse model tip -> forces ([`inverse_model`]), evaluated
//! on the thesis targets and a fixed held-out set of reachable targets ([`heldout`]).
//!
//! Every search and data set is seeded and evaluated in parallel with results collected by
//! index, so the numbers do not depend on the thread count.

pub mod error;
pub mod heldout;
pub mod inverse_model;
pub mod jacobian;
pub mod lattice;
pub mod newton;
pub mod optimum;
pub mod plan;
pub mod stats;

pub use error::ControlError;
pub use plan::{evaluate_plan, run_policy, Action, Outcome, Plan, Policy};

use crate::config::Config;
use crate::env::TargetMode;

/// Actuators of the thesis robot.
pub const ACTUATORS: usize = 4;
/// The "near the target" radius of the time-to-reach statistic (m).
pub const NEAR: f64 = 1e-3;

/// `base` with a fixed target at `target` and reward scenario `scenario` (validated).
pub fn config_for(base: &Config, target: [f64; 3], scenario: u8) -> Result<Config, ControlError> {
    let mut cfg = base.clone();
    cfg.env.target.mode = TargetMode::Fixed;
    cfg.env.target.position = target;
    cfg.env.reward.scenario = scenario;
    cfg.validate()?;
    let count = cfg.actuation.layout()?.angles_deg.len();
    if count != ACTUATORS {
        return Err(ControlError::Input(format!(
            "the controllers assume the thesis' {ACTUATORS} actuators, the config has {count}"
        )));
    }
    Ok(cfg)
}
