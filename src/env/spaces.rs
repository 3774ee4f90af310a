//! Action and observation spaces (Gymnasium's `MultiDiscrete` and `Box`), and the thesis'
//! action coding: per actuator 0 = keep, 1 = increase, 2 = decrease, i.e. the command
//! u = 0, +1, -1 that the force follows for the whole control step (F <- clamp(F + u 1e-5 N, 0, 0.6 N)
//! once per simulation step).

use super::observation::{Extras, Observation, OBS_DIM, OBS_DIRECTION, OBS_SPEED};
use crate::vec3::V3;
use std::fmt;

/// Choices per actuator: keep, increase, decrease.
pub const ACTION_CHOICES: u8 = 3;

/// Gymnasium `MultiDiscrete(nvec)`: entry i takes the values `0..nvec[i]`.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MultiDiscrete {
    /// Choices per dimension (3 per actuator: keep, increase, decrease).
    pub nvec: Vec<u8>,
}

/// Gymnasium `Box(low, high, shape = (n,))`: n = 40 for the thesis observation.
#[derive(Clone, Debug, PartialEq)]
pub struct BoxSpace {
    /// Lower bounds.
    pub low: Observation,
    /// Upper bounds.
    pub high: Observation,
}

/// A rejected action.
#[derive(Clone, Debug, PartialEq, Eq)]
pub enum ActionError {
    /// Not one value per actuator.
    Length {
        /// Values given.
        got: usize,
        /// Values expected (one per actuator).
        expected: usize,
    },
    /// Entry `index` is outside 0..nvec.
    Value {
        /// Which entry.
        index: usize,
        /// Its value.
        value: u8,
        /// Its number of choices.
        nvec: u8,
    },
}

impl fmt::Display for ActionError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            ActionError::Length { got, expected } => write!(f, "action has {got} values: expected {expected} (one per actuator)"),
            ActionError::Value { index, value, nvec } => write!(
                f,
                "action a{} = {value}: allowed 0..{} (0 = keep, 1 = increase, 2 = decrease)",
                index + 1,
                nvec - 1
            ),
        }
    }
}

impl std::error::Error for ActionError {}

impl MultiDiscrete {
    /// The thesis space: [3; count].
    pub fn thesis(count: usize) -> Self {
        Self { nvec: vec![ACTION_CHOICES; count] }
    }

    /// `[K]`, K actuators.
    pub fn shape(&self) -> [usize; 1] {
        [self.nvec.len()]
    }

    /// Ok when `action` has one value per entry, each below its nvec.
    pub fn check(&self, action: &[u8]) -> Result<(), ActionError> {
        if action.len() != self.nvec.len() {
            return Err(ActionError::Length { got: action.len(), expected: self.nvec.len() });
        }
        match action.iter().zip(&self.nvec).position(|(a, n)| a >= n) {
            Some(index) => Err(ActionError::Value { index, value: action[index], nvec: self.nvec[index] }),
            None => Ok(()),
        }
    }

    /// Whether `action` has one value per dimension, each below its `nvec`.
    pub fn contains(&self, action: &[u8]) -> bool {
        self.check(action).is_ok()
    }
}

/// Thesis coding of one actuator's choice: 0 -> 0 (keep), 1 -> +1 (increase), 2 -> -1 (decrease).
#[inline]
pub fn command(choice: u8) -> Option<i8> {
    match choice {
        0 => Some(0),
        1 => Some(1),
        2 => Some(-1),
        _ => None,
    }
}

/// Decodes a whole action into commands u (`commands.len()` = `action.len()`).
pub fn decode(action: &[u8], commands: &mut [i8]) -> Result<(), ActionError> {
    if action.len() != commands.len() {
        return Err(ActionError::Length { got: action.len(), expected: commands.len() });
    }
    for (index, (&a, u)) in action.iter().zip(commands.iter_mut()).enumerate() {
        *u = command(a).ok_or(ActionError::Value { index, value: a, nvec: ACTION_CHOICES })?;
    }
    Ok(())
}

impl BoxSpace {
    /// Bounds of the thesis observation: positions (nodes and target) within `radius` of `base`
    /// on each axis (the simulator stops any node farther than 10 L from the base), speed in
    /// [0, inf), direction in [-1, 1].
    pub fn thesis(base: V3, radius: f64) -> Self {
        Self::with_extras(base, radius, Extras::default())
    }

    /// The thesis bounds, then [0, 1] for forces / F_max and progress, +-2 radius for the error,
    /// [-1, 1] for the goal encoding.
    pub(crate) fn with_extras(base: V3, radius: f64, extras: Extras) -> Self {
        let mut low = Observation::zeros(extras.len());
        let mut high = Observation::zeros(extras.len());
        for k in 0..OBS_SPEED {
            low[k] = base[k % 3] - radius;
            high[k] = base[k % 3] + radius;
        }
        low[OBS_SPEED] = 0.0;
        high[OBS_SPEED] = f64::INFINITY;
        for k in OBS_DIRECTION..OBS_DIM {
            low[k] = -1.0;
            high[k] = 1.0;
        }
        for h in &mut high[OBS_DIM..extras.error_offset()] {
            *h = 1.0;
        }
        let g = extras.goal_offset();
        for k in g..g + extras.goal {
            low[k] = -1.0;
            high[k] = 1.0;
        }
        // Obstacles: kind in [1, 3] (0: no obstacle in the slot), centre and velocity unbounded,
        // axis [-1, 1], radius [0, inf), vulnerable [0, 1].
        let o = extras.obstacle_offset();
        for slot in 0..extras.obstacles {
            let b = o + slot * super::obstacles::OBSTACLE_SLOT;
            high[b] = 3.0;
            for k in (b + 1..b + 4).chain(b + 8..b + 11) {
                low[k] = f64::NEG_INFINITY;
                high[k] = f64::INFINITY;
            }
            for k in b + 4..b + 7 {
                low[k] = -1.0;
                high[k] = 1.0;
            }
            high[b + 7] = f64::INFINITY;
            high[b + 11] = 1.0;
        }
        // Tip and target both lie within `radius` of the base, and so do the aim's prediction.
        let vectors = [(extras.error, extras.error_offset()), (extras.miss, extras.miss_offset())];
        for (_, e) in vectors.into_iter().filter(|v| v.0) {
            for k in e..e + 3 {
                low[k] = -2.0 * radius;
                high[k] = 2.0 * radius;
            }
        }
        Self { low, high }
    }

    /// `[obs_dim]`.
    pub fn shape(&self) -> [usize; 1] {
        [self.low.len()]
    }

    /// Whether every entry lies within its bounds.
    pub fn contains(&self, obs: &Observation) -> bool {
        obs.len() == self.low.len()
            && obs
                .iter().zip(self.low.iter().zip(self.high.iter())).all(|(x, (lo, hi))| *lo <= *x && *x <= *hi)
    }
}
