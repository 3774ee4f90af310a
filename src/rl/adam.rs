//! Adam (Kingma and Ba 2015) in PyTorch's arrangement, which Stable-Baselines3 uses with
//! eps = 1e-5 and betas (0.9, 0.999), no weight decay:
//!
//! ```text
//! t += 1;  m = b1 m + (1 - b1) g;  v = b2 v + (1 - b2) g^2
//! p -= (lr / (1 - b1^t)) m / (sqrt(v) / sqrt(1 - b2^t) + eps)
//! ```

use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Adam {
    pub beta1: f64,
    pub beta2: f64,
    pub eps: f64,
    /// Steps taken.
    pub t: u64,
    /// First-moment estimate, one entry per parameter.
    pub m: Vec<f64>,
    /// Second-moment estimate.
    pub v: Vec<f64>,
}

impl Adam {
    pub fn new(n_params: usize, eps: f64) -> Self {
        Self { beta1: 0.9, beta2: 0.999, eps, t: 0, m: vec![0.0; n_params], v: vec![0.0; n_params] }
    }

    /// One update of `params` with gradient `grad` and learning rate `lr`.
    pub fn step(&mut self, params: &mut [f64], grad: &[f64], lr: f64) {
        assert_eq!(params.len(), self.m.len(), "Adam: parameter count changed");
        assert_eq!(grad.len(), self.m.len(), "Adam: gradient length");
        self.t += 1;
        let (b1, b2) = (self.beta1, self.beta2);
        let bias1 = 1.0 - b1.powi(self.t as i32);
        let bias2_sqrt = (1.0 - b2.powi(self.t as i32)).sqrt();
        let step_size = lr / bias1;
        for (((p, &g), m), v) in params.iter_mut().zip(grad).zip(&mut self.m).zip(&mut self.v) {
            *m = b1 * *m + (1.0 - b1) * g;
            *v = b2 * *v + (1.0 - b2) * g * g;
            *p -= step_size * *m / (v.sqrt() / bias2_sqrt + self.eps);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_step_moves_each_parameter_by_about_lr() {
        // t = 1: m = 0.1 g, v = 0.001 g^2, so the step is lr g / (|g| + eps / ...) ~ lr sign(g).
        let mut adam = Adam::new(3, 1e-5);
        let mut p = vec![1.0, 2.0, 3.0];
        adam.step(&mut p, &[0.5, -2.0, 0.0], 0.1);
        let want = |g: f64| 0.1 * g / (g.abs() + 1e-5);
        assert!((p[0] - (1.0 - want(0.5))).abs() < 1e-14);
        assert!((p[1] - (2.0 - want(-2.0))).abs() < 1e-14);
        assert_eq!(p[2], 3.0);
        assert_eq!(adam.t, 1);
    }

    #[test]
    fn two_steps_by_hand() {
        let mut adam = Adam::new(1, 1e-5);
        let mut p = vec![0.0];
        adam.step(&mut p, &[1.0], 0.01);
        adam.step(&mut p, &[3.0], 0.01);
        let m1 = 0.1;
        let v1 = 0.001;
        let p1 = -0.01 / 0.1 * m1 / (f64::sqrt(v1) / (0.001f64).sqrt() + 1e-5);
        let m2 = 0.9 * m1 + 0.1 * 3.0;
        let v2 = 0.999 * v1 + 0.001 * 9.0;
        let bc1 = 1.0 - 0.81;
        let bc2 = 1.0 - 0.999f64 * 0.999;
        let p2 = p1 - 0.01 / bc1 * m2 / (f64::sqrt(v2) / bc2.sqrt() + 1e-5);
        assert!((p[0] - p2).abs() < 1e-15, "{} vs {}", p[0], p2);
    }

    #[test]
    fn minimises_a_quadratic() {
        let mut adam = Adam::new(2, 1e-8);
        let mut p = vec![3.0, -4.0];
        for _ in 0..2000 {
            let g = [2.0 * p[0], 20.0 * p[1]];
            adam.step(&mut p, &g, 0.05);
        }
        assert!(p[0].abs() < 1e-3 && p[1].abs() < 1e-3, "{p:?}");
    }
}
