//! The thesis rewards. With d = |x_target - x_tip| after the control step, d_prev before it,
//! d0 at reset (all in m) and a = |a_tip| the tip node's acceleration from the last simulation
//! step (m/s^2):
//!
//! - scenario 1 (thesis eq. 4.1): r = -d
//! - scenario 2 (thesis eq. 4.2): r = -d + (d_prev - d)
//! - scenario 3 (thesis eq. 4.3): r = -d + [d <= 1.3 mm and a < 0.0035 m/s^2] ((d0 - d) - 0.1 a)
//!
//! In every scenario a control step that blows up earns the blow-up penalty (-500) instead and
//! ends the episode.

use super::config::RewardConfig;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
/// The thesis' reward equations.
pub enum RewardScenario {
    /// Eq. 4.1: the distance alone.
    Distance,
    /// Eq. 4.2: the distance plus the progress of this step.
    Progress,
    /// Eq. 4.3: the distance plus a settling bonus inside the target ball.
    SettleBonus,
}

impl RewardScenario {
    /// The thesis' numbering 1, 2, 3.
    pub fn from_number(k: u8) -> Option<Self> {
        match k {
            1 => Some(Self::Distance),
            2 => Some(Self::Progress),
            3 => Some(Self::SettleBonus),
            _ => None,
        }
    }
}

/// The reward function with its constants.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Reward {
    /// Which equation.
    pub scenario: RewardScenario,
    /// Reward of a control step that blows up.
    pub blowup_penalty: f64,
    /// Scenario 3: bonus only when d <= bonus_radius (m) ...
    pub bonus_radius: f64,
    /// ... and |a_tip| < bonus_max_acceleration (m/s^2).
    pub bonus_max_acceleration: f64,
    /// Scenario 3: weight w of |a_tip| in the bonus (d0 - d) - w |a_tip|.
    pub acceleration_weight: f64,
}

/// What one control step earned.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RewardTerms {
    /// The reward.
    pub reward: f64,
    /// Scenario 3's bonus was paid.
    pub bonus: bool,
}

impl Reward {
    /// From a validated config section (the scenario number is checked there).
    pub fn from_config(c: &RewardConfig) -> Option<Self> {
        Some(Self {
            scenario: RewardScenario::from_number(c.scenario)?,
            blowup_penalty: c.blowup_penalty,
            bonus_radius: c.bonus_radius,
            bonus_max_acceleration: c.bonus_max_acceleration,
            acceleration_weight: c.acceleration_weight,
        })
    }

    /// The thesis constants with the given scenario.
    pub fn thesis(scenario: RewardScenario) -> Self {
        let mut r = Self::from_config(&RewardConfig::default()).expect("the default scenario is valid");
        r.scenario = scenario;
        r
    }

    /// The reward of a control step that ended at distance `d` (see the module doc).
    #[inline]
    pub fn evaluate(&self, d: f64, d_prev: f64, d0: f64, tip_acceleration: f64) -> RewardTerms {
        match self.scenario {
            RewardScenario::Distance => RewardTerms { reward: -d, bonus: false },
            RewardScenario::Progress => RewardTerms { reward: -d + (d_prev - d), bonus: false },
            RewardScenario::SettleBonus => {
                let bonus = d <= self.bonus_radius && tip_acceleration < self.bonus_max_acceleration;
                let reward = if bonus { -d + ((d0 - d) - self.acceleration_weight * tip_acceleration) } else { -d };
                RewardTerms { reward, bonus }
            }
        }
    }
}
