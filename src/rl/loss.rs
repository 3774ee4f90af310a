//! The PPO objective of Stable-Baselines3 (Schulman et al. 2017) on one minibatch of B samples,
//! and its derivatives with respect to each sample's log pi(a|s), V(s) and entropy:
//!
//! ```text
//! A = (A - mean A) / (std A + 1e-8)       (unbiased std; skipped when B = 1)
//! ratio = exp(log pi - log pi_old)
//! policy_loss  = -mean(min(A ratio, A clamp(ratio, 1 - c, 1 + c)))
//! value_loss   = mean((R - V)^2)                  (no 1/2, no value clipping)
//! entropy_loss = -mean(H)
//! loss = policy_loss + ent_coef entropy_loss + vf_coef value_loss
//! ```
//!
//! At a tie of the min (ratio inside the clip range) PyTorch sends half the gradient to each
//! branch and the clamp passes it, which sums to the unclipped gradient; outside the range the
//! clipped branch is the min and carries no gradient.

/// Per-minibatch advantage normalisation: (A - mean) / (unbiased std + 1e-8); a single
/// sample is returned unchanged (its std is undefined).
pub fn normalize_advantages(adv: &[f64]) -> Vec<f64> {
    let n = adv.len();
    if n <= 1 {
        return adv.to_vec();
    }
    let mean = adv.iter().sum::<f64>() / n as f64;
    let var = adv.iter().map(|a| (a - mean) * (a - mean)).sum::<f64>() / (n - 1) as f64;
    let scale = var.sqrt() + 1e-8;
    adv.iter().map(|a| (a - mean) / scale).collect()
}

/// The loss and its diagnostics (SB3's logged `train/...` values).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LossTerms {
    pub policy_loss: f64,
    pub value_loss: f64,
    pub entropy_loss: f64,
    pub loss: f64,
    /// mean((ratio - 1) - log ratio), the KL estimate SB3 logs.
    pub approx_kl: f64,
    /// Fraction of samples with |ratio - 1| > clip range.
    pub clip_fraction: f64,
}

/// dL/d(per-sample quantity).
#[derive(Clone, Debug, PartialEq)]
pub struct LossGrads {
    pub d_log_prob: Vec<f64>,
    pub d_value: Vec<f64>,
    pub d_entropy: Vec<f64>,
}

/// Hyperparameters of the objective.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LossCoefs {
    pub clip_range: f64,
    pub ent_coef: f64,
    pub vf_coef: f64,
}

/// The objective for `advantages` that are already normalised (or deliberately not).
pub fn ppo_loss(
    log_prob: &[f64],
    old_log_prob: &[f64],
    advantages: &[f64],
    values: &[f64],
    returns: &[f64],
    entropy: &[f64],
    c: LossCoefs,
) -> (LossTerms, LossGrads) {
    let b = log_prob.len();
    let inv_b = 1.0 / b as f64;
    let mut t = LossTerms::default();
    let mut g = LossGrads { d_log_prob: vec![0.0; b], d_value: vec![0.0; b], d_entropy: vec![-c.ent_coef * inv_b; b] };
    let (lo, hi) = (1.0 - c.clip_range, 1.0 + c.clip_range);
    for i in 0..b {
        let log_ratio = log_prob[i] - old_log_prob[i];
        let ratio = crate::math::exp(log_ratio);
        let a = advantages[i];
        let unclipped = a * ratio;
        let clipped = a * ratio.clamp(lo, hi);
        t.policy_loss -= unclipped.min(clipped) * inv_b;
        // d(-min)/d ratio: -A where the unclipped branch is the min (ties included), else 0.
        let d_ratio = if unclipped <= clipped { -a * inv_b } else { 0.0 };
        g.d_log_prob[i] = d_ratio * ratio;
        let err = values[i] - returns[i];
        t.value_loss += err * err * inv_b;
        g.d_value[i] = c.vf_coef * 2.0 * err * inv_b;
        t.entropy_loss -= entropy[i] * inv_b;
        t.approx_kl += ((ratio - 1.0) - log_ratio) * inv_b;
        if (ratio - 1.0).abs() > c.clip_range {
            t.clip_fraction += inv_b;
        }
    }
    t.loss = t.policy_loss + c.ent_coef * t.entropy_loss + c.vf_coef * t.value_loss;
    (t, g)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn normalisation_by_hand() {
        // [1, 2, 3]: mean 2, unbiased std 1.
        let n = normalize_advantages(&[1.0, 2.0, 3.0]);
        let s = 1.0 + 1e-8;
        assert_eq!(n, vec![-1.0 / s, 0.0, 1.0 / s]);
        assert_eq!(normalize_advantages(&[5.0]), vec![5.0]);
    }

    #[test]
    fn clipped_surrogate_by_hand() {
        // Four samples, clip 0.2: ratios 1.5 (A > 0, clipped), 0.5 (A > 0, not clipped),
        // 1.5 (A < 0, not clipped), 0.5 (A < 0, clipped).
        let lr = [1.5f64.ln(), 0.5f64.ln(), 1.5f64.ln(), 0.5f64.ln()];
        let old = [0.0; 4];
        let adv = [2.0, 2.0, -1.0, -1.0];
        let values = [1.0, 0.0, 0.5, 2.0];
        let returns = [0.0, 0.0, 1.5, 0.0];
        let entropy = [1.0, 2.0, 3.0, 4.0];
        let c = LossCoefs { clip_range: 0.2, ent_coef: 0.01, vf_coef: 0.5 };
        let (t, g) = ppo_loss(&lr, &old, &adv, &values, &returns, &entropy, c);
        // mins: 2*1.2 = 2.4; 2*0.5 = 1.0; -1*1.5 = -1.5; -1*0.8 = -0.8.
        let pg = -(2.4 + 1.0 - 1.5 - 0.8) / 4.0;
        assert!((t.policy_loss - pg).abs() < 1e-15);
        let vl = (1.0 + 0.0 + 1.0 + 4.0) / 4.0;
        assert!((t.value_loss - vl).abs() < 1e-15);
        assert!((t.entropy_loss + 2.5).abs() < 1e-15);
        assert!((t.loss - (pg + 0.01 * -2.5 + 0.5 * vl)).abs() < 1e-15);
        assert_eq!(t.clip_fraction, 1.0);
        // d/dlog pi = -A ratio / B for the unclipped ones, 0 for the clipped.
        let want = [0.0, -2.0 * 0.5 / 4.0, 1.0 * 1.5 / 4.0, 0.0];
        for (x, y) in g.d_log_prob.iter().zip(want) {
            assert!((x - y).abs() < 1e-15, "{x} vs {y}");
        }
        assert_eq!(g.d_value, vec![0.5 * 2.0 * 1.0 / 4.0, 0.0, -0.5 * 2.0 / 4.0, 0.5 * 2.0 * 2.0 / 4.0]);
        assert_eq!(g.d_entropy, vec![-0.01 / 4.0; 4]);
        let kl = ((0.5 - 1.5f64.ln()) * 2.0 + (-0.5 - 0.5f64.ln()) * 2.0) / 4.0;
        assert!((t.approx_kl - kl).abs() < 1e-15);
    }

    #[test]
    fn ratio_one_gives_the_plain_policy_gradient() {
        let (t, g) = ppo_loss(
            &[0.3, -0.2],
            &[0.3, -0.2],
            &[1.0, -3.0],
            &[0.0, 0.0],
            &[0.0, 0.0],
            &[0.0, 0.0],
            LossCoefs { clip_range: 0.2, ent_coef: 0.0, vf_coef: 0.5 },
        );
        assert_eq!(t.policy_loss, -(1.0 - 3.0) / 2.0);
        assert_eq!(g.d_log_prob, vec![-0.5, 1.5]);
        assert_eq!(t.approx_kl, 0.0);
        assert_eq!(t.clip_fraction, 0.0);
    }
}
