//! Hyperparameter schedules over training progress, as Stable-Baselines3: the value is a function
//! of progress_remaining = 1 - num_timesteps / total_timesteps (1 at the start, 0 at the end).
//! rl-baselines3-zoo's `lin_X` is `Linear { linear: X }`: value = X * progress_remaining.
//!
//! In YAML: `learning_rate: 3.0e-4` (constant) or `learning_rate: {linear: 1.0e-3}`.

use serde::{Deserialize, Serialize};

#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(untagged)]
pub enum Schedule {
    Constant(f64),
    /// initial value * progress_remaining.
    Linear {
        linear: f64,
    },
}

impl Schedule {
    /// The value at `progress_remaining`. SB3 lets progress go slightly negative on the last
    /// rollout (num_timesteps overshoots total_timesteps); it is clamped to [0, 1] here so a
    /// linear learning rate or clip range never turns negative.
    pub fn value(&self, progress_remaining: f64) -> f64 {
        match *self {
            Schedule::Constant(v) => v,
            Schedule::Linear { linear } => linear * progress_remaining.clamp(0.0, 1.0),
        }
    }

    /// The value at the start of training.
    pub fn initial(&self) -> f64 {
        self.value(1.0)
    }
}

/// progress_remaining = 1 - done / total.
pub fn progress_remaining(done: u64, total: u64) -> f64 {
    1.0 - done as f64 / total as f64
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn values() {
        assert_eq!(Schedule::Constant(0.2).value(0.3), 0.2);
        let lin = Schedule::Linear { linear: 1e-3 };
        assert_eq!(lin.value(1.0), 1e-3);
        assert_eq!(lin.value(0.5), 5e-4);
        assert_eq!(lin.value(-0.001), 0.0);
        assert_eq!(progress_remaining(256, 100_000), 1.0 - 0.00256);
    }

    #[test]
    fn yaml_forms() {
        let c: Schedule = serde_norway::from_str("0.0003").unwrap();
        assert_eq!(c, Schedule::Constant(3e-4));
        let l: Schedule = serde_norway::from_str("linear: 0.001").unwrap();
        assert_eq!(l, Schedule::Linear { linear: 1e-3 });
    }
}
