//! CartPole-v1 from its published equations (Barto, Sutton and Anderson 1983, with the dynamics
//! as documented for Gymnasium's `CartPole-v1`): a pole hinged on a cart, force +-10 N.
//!
//! ```text
//! temp  = (F + m_p l thdot^2 sin th) / (m_c + m_p)
//! thacc = (g sin th - cos th temp) / (l (4/3 - m_p cos^2 th / (m_c + m_p)))
//! xacc  = temp - m_p l thacc cos th / (m_c + m_p)
//! ```
//!
//! with g = 9.8, m_c = 1.0, m_p = 0.1, l = 0.5 (half the pole length), explicit Euler with
//! tau = 0.02 s (positions first, from the old velocities). Observation (x, xdot, th, thdot);
//! reward 1 every step (including the one that ends the episode); terminated when |x| > 2.4 or
//! |th| > 12 degrees; truncated after 500 steps; reset draws every state value uniformly from
//! (-0.05, 0.05). Action 0 pushes left, 1 pushes right.

use super::env::{ActionSpace, Environment, Transition};
use super::error::RlError;
use super::rng::Rng;

pub const GRAVITY: f64 = 9.8;
pub const MASS_CART: f64 = 1.0;
pub const MASS_POLE: f64 = 0.1;
pub const HALF_LENGTH: f64 = 0.5;
pub const FORCE_MAG: f64 = 10.0;
pub const TAU: f64 = 0.02;
pub const THETA_THRESHOLD: f64 = 12.0 * 2.0 * std::f64::consts::PI / 360.0;
pub const X_THRESHOLD: f64 = 2.4;
pub const MAX_EPISODE_STEPS: u64 = 500;

#[derive(Clone, Debug, PartialEq)]
pub struct CartPole {
    /// (x, xdot, theta, thetadot).
    pub state: [f64; 4],
    pub steps: u64,
    ended: bool,
    rng: Rng,
}

impl CartPole {
    /// An env whose first `reset(None)` draws from `Rng::new(seed)`.
    pub fn new(seed: u64) -> Self {
        Self { state: [0.0; 4], steps: 0, ended: true, rng: Rng::new(seed) }
    }

    /// One Euler step of the dynamics under horizontal force `force` (N).
    pub fn dynamics(state: [f64; 4], force: f64) -> [f64; 4] {
        let [x, x_dot, theta, theta_dot] = state;
        let total_mass = MASS_POLE + MASS_CART;
        let polemass_length = MASS_POLE * HALF_LENGTH;
        let (sin, cos) = crate::math::sin_cos(theta);
        // Operations in Gymnasium's order, so the states agree to the last bit.
        let temp = (force + polemass_length * (theta_dot * theta_dot) * sin) / total_mass;
        let theta_acc =
            (GRAVITY * sin - cos * temp) / (HALF_LENGTH * (4.0 / 3.0 - MASS_POLE * (cos * cos) / total_mass));
        let x_acc = temp - polemass_length * theta_acc * cos / total_mass;
        [x + TAU * x_dot, x_dot + TAU * x_acc, theta + TAU * theta_dot, theta_dot + TAU * theta_acc]
    }
}

impl Environment for CartPole {
    fn obs_dim(&self) -> usize {
        4
    }

    fn action_space(&self) -> ActionSpace {
        ActionSpace::Discrete(2)
    }

    fn reset(&mut self, seed: Option<u64>) -> Result<Vec<f64>, RlError> {
        if let Some(s) = seed {
            self.rng = Rng::new(s);
        }
        for v in &mut self.state {
            *v = -0.05 + 0.1 * self.rng.uniform();
        }
        self.steps = 0;
        self.ended = false;
        Ok(self.state.to_vec())
    }

    fn step(&mut self, action: &[f64]) -> Result<Transition, RlError> {
        if self.ended {
            return Err(RlError::Env("CartPole stepped after its episode ended: call reset".into()));
        }
        let force = match action {
            [a] if *a == 1.0 => FORCE_MAG,
            [a] if *a == 0.0 => -FORCE_MAG,
            _ => return Err(RlError::Env(format!("CartPole action {action:?}: expected [0] or [1]"))),
        };
        self.state = Self::dynamics(self.state, force);
        self.steps += 1;
        let [x, _, theta, _] = self.state;
        let terminated =
            !(-X_THRESHOLD..=X_THRESHOLD).contains(&x) || !(-THETA_THRESHOLD..=THETA_THRESHOLD).contains(&theta);
        let truncated = self.steps >= MAX_EPISODE_STEPS;
        self.ended = terminated || truncated;
        Ok(Transition { obs: self.state.to_vec(), reward: 1.0, terminated, truncated, info: Vec::new() })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_step_by_hand_from_rest() {
        // From rest, F = +10: temp = 10/1.1; thacc = -temp / (0.5 (4/3 - 0.1/1.1));
        // positions do not move on the first Euler step.
        let s = CartPole::dynamics([0.0; 4], 10.0);
        let temp = 10.0 / 1.1;
        let thacc = -temp / (0.5 * (4.0 / 3.0 - 0.1 / 1.1));
        let xacc = temp - 0.05 * thacc / 1.1;
        assert_eq!(s[0], 0.0);
        assert_eq!(s[2], 0.0);
        assert!((s[1] - 0.02 * xacc).abs() < 1e-15);
        assert!((s[3] - 0.02 * thacc).abs() < 1e-15);
        assert!(s[1] > 0.0 && s[3] < 0.0, "pushing right tips the pole left");
    }

    /// States recorded from Gymnasium 1.4.0's `CartPole-v1` (its float64 `env.unwrapped.state`)
    /// after setting the state to (0.01, -0.02, 0.03, -0.04) and stepping [1,0,0,1,1,1,0,1,0,0]
    /// repeated; the episode terminates on step 39.
    #[test]
    fn matches_gymnasium_bit_for_bit() {
        let actions = [1, 0, 0, 1, 1, 1, 0, 1, 0, 0];
        let want: [(usize, [f64; 4]); 5] = [
            (0, [0.009600000000000001, 0.17467919574755525, 0.0292, -0.3230687179600081]),
            (9, [0.03299021819632301, -0.022734986035086113, -0.011773021220865586, 0.020349917456688682]),
            (19, [0.05594556262943925, -0.019815348525135446, -0.05277838712972747, -0.044112128976076415]),
            (29, [0.08006097158319188, -0.009763710462219938, -0.11955605617621064, -0.267592495963084]),
            (38, [0.10305163345147897, 0.20401709483216676, -0.23343329857789105, -0.9949037032487489]),
        ];
        let mut env = CartPole::new(0);
        env.reset(Some(0)).unwrap();
        env.state = [0.01, -0.02, 0.03, -0.04];
        for k in 0..39 {
            let t = env.step(&[actions[k % 10] as f64]).unwrap();
            assert_eq!(t.terminated, k == 38, "step {k}");
            if let Some((_, s)) = want.iter().find(|(i, _)| *i == k) {
                assert_eq!(&env.state, s, "step {k}");
            }
        }
        // Always pushing right from rest: terminated after 9 steps in Gymnasium.
        env.reset(None).unwrap();
        env.state = [0.0; 4];
        let mut n = 0;
        while !env.step(&[1.0]).unwrap().terminated {
            n += 1;
        }
        assert_eq!(n + 1, 9);
        assert_eq!(env.state, [0.14065097203306187, 1.7603811257683097, -0.21518604988500967, -2.777886494012814]);
    }

    #[test]
    fn reset_range_termination_and_time_limit() {
        let mut env = CartPole::new(0);
        let obs = env.reset(Some(3)).unwrap();
        assert!(obs.iter().all(|v| v.abs() < 0.05));
        assert_eq!(env.reset(Some(3)).unwrap(), obs);
        // Always pushing right: the pole falls (or the cart leaves) long before 500 steps.
        let mut n = 0;
        loop {
            let t = env.step(&[1.0]).unwrap();
            n += 1;
            assert_eq!(t.reward, 1.0);
            if t.terminated {
                break;
            }
        }
        assert!(n < 100, "{n}");
        assert!(env.step(&[1.0]).is_err());
        assert!(env.reset(None).is_ok());
        assert!(env.step(&[2.0]).is_err());
        // A balanced pole at rest is an equilibrium only in theory; hold it there to hit the limit.
        env.reset(Some(1)).unwrap();
        for i in 1..=MAX_EPISODE_STEPS {
            env.state = [0.0; 4];
            let t = env.step(&[(i % 2) as f64]).unwrap();
            assert!(!t.terminated);
            assert_eq!(t.truncated, i == MAX_EPISODE_STEPS);
        }
    }
}
