//! Model-based and data-driven baselines for the thesis reaching task, to set the PPO results
//! against, evaluated on the thesis targets and a fixed held-out set of reachable targets
//! ([`crate::lattice::heldout`]):
//!
//! - [`optimum`]: what the best action sequence achieves with the simulator as the model;
//! - [`jacobian_broyden`], [`jacobian_secant`]: closed-loop Jacobian controllers that see only the tip and their
//!   own forces (probe + Broyden; settled secants);
//! - [`inverse_model`]: supervised inverse models tip -> forces, and the local-linear model
//!   with closed-loop refinement;
//! - [`encoder_controller`]: the goal encoder ([`crate::lattice::encoder`]) played directly;
//! - [`nudge_controller`]: the nudge expert ([`crate::lattice::nudge`]) played directly;
//! - [`detour`]: a via point beside the obstacles, then a reaching controller.
//!
//! Around them: [`plan`] plays a plan or a policy on an env, [`goal`] evaluates one controller
//! on target and path sets, [`obstacle_task`] summarises the obstacle task, [`report`] makes the
//! baseline table, [`stats`] its order statistics.
//!
//! Every search and data set is seeded and evaluated in parallel with results collected by
//! index, so the numbers do not depend on the thread count.

pub mod encoder_controller;
pub mod error;
pub mod families;
pub mod goal;
pub mod inverse_model;
pub mod detour;
pub mod jacobian_broyden;
pub mod jacobian_secant;
pub mod learned_nudge;
pub mod nudge_controller;
pub mod nudge_net;
pub mod obstacle_task;
pub mod optimum;
pub mod plan;
#[cfg(feature = "baselines")]
pub mod report;
pub mod stats;

pub use error::ControlError;
pub use plan::{evaluate_plan, Action, Plan};

use crate::config::Config;
use crate::env::TargetMode;
use crate::episode::{self, Controller, Episode};

/// Actuators of the thesis robot.
pub const ACTUATORS: usize = 4;
/// The "near the target" radius of the time-to-reach statistic (m).
pub use crate::episode::NEAR;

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

/// The episodes of the closed-loop controllers on `target`, named (settled-secant Jacobian,
/// the previous probe + Broyden Jacobian, and, with `model`, the local-linear inverse model
/// open loop and with refinement), for side-by-side plots of the tip error against time.
pub fn error_trajectories(base: &Config, target: [f64; 3], model: Option<&inverse_model::LocalLinear>) -> Result<Vec<(String, Episode)>, ControlError> {
    let cfg = config_for(base, target, 3)?;
    let mut env = crate::env::Env::new(&cfg)?;
    let mut out = Vec::new();
    let mut push = |name: &str, c: &mut dyn Controller| -> Result<(), ControlError> {
        out.push((name.to_string(), episode::run(&mut env, 0, c)?));
        Ok(())
    };
    push("jacobian (settled secants)", &mut jacobian_secant::SecantJacobianController::new(Default::default()))?;
    push("jacobian (probe + Broyden, previous)", &mut jacobian_broyden::BroydenJacobianController::new(Default::default()))?;
    if let Some(m) = model {
        push("inverse model (local linear, open loop)", &mut inverse_model::RefineController::new(m, false))?;
        push("inverse model (local linear + refinement)", &mut inverse_model::RefineController::new(m, true))?;
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    #[test]
    fn error_trajectories_start_at_d0_and_step_in_control_time() {
        let base = crate::Config::thesis();
        let t = super::error_trajectories(&base, crate::rl::thesis_runs::TARGET_B, None).unwrap();
        assert_eq!(t.len(), 2);
        for (_, e) in &t {
            assert_eq!(e.time.len(), 61);
            assert_eq!(e.time[0], 0.0);
            assert!((e.time[1] - 1000.0 * base.dt()).abs() < 1e-12);
            assert!((e.error[0] - 0.06305).abs() < 1e-4);
        }
    }
}
