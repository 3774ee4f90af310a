//! Global gradient-norm clipping over all parameters of both networks (PyTorch's
//! `clip_grad_norm_`, called by Stable-Baselines3 with max_norm 0.5 before every Adam step):
//!
//! ```text
//! n = sqrt(sum g^2);  g *= min(1, max_norm / (n + 1e-6))
//! ```

/// Scales `grad` in place; returns the norm before clipping.
pub fn clip_grad_norm(grad: &mut [f64], max_norm: f64) -> f64 {
    let norm = grad.iter().map(|g| g * g).sum::<f64>().sqrt();
    let coef = (max_norm / (norm + 1e-6)).min(1.0);
    if coef < 1.0 {
        grad.iter_mut().for_each(|g| *g *= coef);
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clips_large_and_keeps_small() {
        let mut g = vec![3.0, 4.0];
        assert_eq!(clip_grad_norm(&mut g, 0.5), 5.0);
        let c = 0.5 / (5.0 + 1e-6);
        assert_eq!(g, vec![3.0 * c, 4.0 * c]);
        let mut small = vec![0.1, 0.2];
        clip_grad_norm(&mut small, 0.5);
        assert_eq!(small, vec![0.1, 0.2]);
    }
}
