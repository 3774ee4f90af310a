//! Observation normalisation as Stable-Baselines3's `VecNormalize(norm_obs=True, norm_reward=False)`:
//! a running mean and variance per observation entry (Chan et al.'s parallel update, SB3's
//! `RunningMeanStd`, initial count 1e-4), updated with every batch of observations the envs return
//! during training, and applied as clip((o - mean) / sqrt(var + 1e-8), -clip, clip). Frozen at
//! evaluation and stored in checkpoints, so the policy always sees what it was trained on.
//!
//! Why it matters here: the thesis observation is node positions in metres, ~0.1 m in size, and the
//! controller must tell positions 3 mm apart (one force increment) to land within 0.3 mm; raw, those
//! differences are ~1e-3 of an input, normalised they are of order one.

use serde::{Deserialize, Serialize};

/// Added to the variance before the square root (SB3's `epsilon`).
pub const EPSILON: f64 = 1e-8;

/// Running statistics of the observations.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ObsNormalizer {
    pub mean: Vec<f64>,
    pub var: Vec<f64>,
    /// Number of observations seen (starts at 1e-4 as SB3's, so the first batch dominates).
    pub count: f64,
    /// Normalised values are clipped to [-clip, clip] (SB3 `clip_obs = 10`).
    pub clip: f64,
}

impl ObsNormalizer {
    pub fn new(dim: usize, clip: f64) -> Self {
        Self { mean: vec![0.0; dim], var: vec![1.0; dim], count: 1e-4, clip }
    }

    pub fn dim(&self) -> usize {
        self.mean.len()
    }

    /// Merges the batch `rows` (each of length `dim`) into the running moments:
    /// delta = m_b - m, m += delta n_b / n, M2 = var n_a + var_b n_b + delta^2 n_a n_b / n.
    pub fn update<'a>(&mut self, rows: impl Iterator<Item = &'a [f64]> + Clone) {
        let n_b = rows.clone().count() as f64;
        if n_b == 0.0 {
            return;
        }
        let n_a = self.count;
        let n = n_a + n_b;
        for i in 0..self.dim() {
            let m_b = rows.clone().map(|r| r[i]).sum::<f64>() / n_b;
            let var_b = rows.clone().map(|r| (r[i] - m_b) * (r[i] - m_b)).sum::<f64>() / n_b;
            let delta = m_b - self.mean[i];
            self.mean[i] += delta * n_b / n;
            let m2 = self.var[i] * n_a + var_b * n_b + delta * delta * n_a * n_b / n;
            self.var[i] = m2 / n;
        }
        self.count = n;
    }

    /// Normalises `obs` in place with the current statistics.
    pub fn apply(&self, obs: &mut [f64]) {
        for (i, o) in obs.iter_mut().enumerate() {
            *o = ((*o - self.mean[i]) / (self.var[i] + EPSILON).sqrt()).clamp(-self.clip, self.clip);
        }
    }

    /// Every statistic finite, variances >= 0, count > 0, clip > 0.
    pub fn is_valid(&self) -> bool {
        self.mean.len() == self.var.len()
            && self.mean.iter().all(|m| m.is_finite())
            && self.var.iter().all(|v| v.is_finite() && *v >= 0.0)
            && self.count.is_finite()
            && self.count > 0.0
            && self.clip.is_finite()
            && self.clip > 0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Merging batches gives the moments of the concatenation (to round-off, up to the 1e-4
    /// prior count, whose weight is 1e-4 / n).
    #[test]
    fn batched_moments_equal_the_whole_sample() {
        let data: Vec<Vec<f64>> = (0..50).map(|k| vec![k as f64 * 0.1, (k as f64).sin(), 3.0]).collect();
        let mut n = ObsNormalizer::new(3, 10.0);
        for chunk in data.chunks(7) {
            n.update(chunk.iter().map(Vec::as_slice));
        }
        for i in 0..3 {
            let m = data.iter().map(|r| r[i]).sum::<f64>() / 50.0;
            let v = data.iter().map(|r| (r[i] - m).powi(2)).sum::<f64>() / 50.0;
            // The prior (mean 0, var 1, count 1e-4) shifts the mean by ~m 2e-6 and the variance by
            // ~(1 + m^2) 2e-6 relative.
            assert!((n.mean[i] - m).abs() <= 1e-5 * (1.0 + m.abs()), "mean {i}: {} vs {m}", n.mean[i]);
            assert!((n.var[i] - v).abs() <= 1e-5 * (1.0 + v + m * m), "var {i}: {} vs {v}", n.var[i]);
        }
        assert!((n.count - (50.0 + 1e-4)).abs() < 1e-12);
    }

    #[test]
    fn apply_standardises_and_clips() {
        let n = ObsNormalizer { mean: vec![1.0, 0.0], var: vec![4.0, 1e-12], count: 10.0, clip: 5.0 };
        let mut o = [3.0, 1.0];
        n.apply(&mut o);
        assert!((o[0] - 1.0).abs() < 1e-8);
        assert_eq!(o[1], 5.0, "a near-constant entry is clipped, not blown up");
    }
}
