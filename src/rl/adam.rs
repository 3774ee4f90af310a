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
        let c = Coefs { b1, b2, step_size, bias2_sqrt, eps: self.eps };
        let (m, v) = (&mut self.m[..], &mut self.v[..]);
        match crate::lanes::isa() {
            // SAFETY: isa() returns only an instruction set this CPU has.
            #[cfg(target_arch = "x86_64")]
            crate::lanes::Isa::Avx512 => unsafe { update_avx512(params, grad, m, v, c) },
            #[cfg(target_arch = "x86_64")]
            crate::lanes::Isa::Avx2 => unsafe { update_avx2(params, grad, m, v, c) },
            _ => update(params, grad, m, v, c),
        }
    }
}

/// The per-step constants of the update.
#[derive(Clone, Copy)]
struct Coefs {
    b1: f64,
    b2: f64,
    step_size: f64,
    bias2_sqrt: f64,
    eps: f64,
}

/// The elementwise update: IEEE operations only (no contraction), so the vector loops that
/// LLVM makes for the wider instruction sets give the bits of the scalar one.
#[inline(always)]
fn update(params: &mut [f64], grad: &[f64], m: &mut [f64], v: &mut [f64], c: Coefs) {
    let n = params.len();
    let (grad, m, v) = (&grad[..n], &mut m[..n], &mut v[..n]);
    for i in 0..n {
        let g = grad[i];
        m[i] = c.b1 * m[i] + (1.0 - c.b1) * g;
        v[i] = c.b2 * v[i] + (1.0 - c.b2) * g * g;
        params[i] -= c.step_size * m[i] / (v[i].sqrt() / c.bias2_sqrt + c.eps);
    }
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx512f")]
unsafe fn update_avx512(params: &mut [f64], grad: &[f64], m: &mut [f64], v: &mut [f64], c: Coefs) {
    update(params, grad, m, v, c)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2,fma")]
unsafe fn update_avx2(params: &mut [f64], grad: &[f64], m: &mut [f64], v: &mut [f64], c: Coefs) {
    update(params, grad, m, v, c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_instruction_set_gives_the_scalar_bits() {
        let mut rng = crate::rl::rng::Rng::new(2);
        let n = 1003;
        let draw = |rng: &mut crate::rl::rng::Rng| -> Vec<f64> { (0..n).map(|_| rng.normal()).collect() };
        let (p0, g) = (draw(&mut rng), draw(&mut rng));
        let (m0, v0): (Vec<f64>, Vec<f64>) = (draw(&mut rng), draw(&mut rng).iter().map(|x| x * x).collect());
        let c = Coefs { b1: 0.9, b2: 0.999, step_size: 3e-4 / 0.271, bias2_sqrt: 0.0562, eps: 1e-5 };
        let run = |isa: crate::lanes::Isa| {
            let (mut p, mut m, mut v) = (p0.clone(), m0.clone(), v0.clone());
            match isa {
                #[cfg(target_arch = "x86_64")]
                crate::lanes::Isa::Avx512 => unsafe { update_avx512(&mut p, &g, &mut m, &mut v, c) },
                #[cfg(target_arch = "x86_64")]
                crate::lanes::Isa::Avx2 => unsafe { update_avx2(&mut p, &g, &mut m, &mut v, c) },
                _ => update(&mut p, &g, &mut m, &mut v, c),
            }
            [p, m, v].concat().iter().map(|x| x.to_bits()).collect::<Vec<u64>>()
        };
        let scalar = run(crate::lanes::Isa::Scalar);
        for isa in crate::lanes::Isa::ALL.into_iter().filter(|i| i.available()) {
            assert_eq!(run(isa), scalar, "{isa:?}");
        }
    }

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
