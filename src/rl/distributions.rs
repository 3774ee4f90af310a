//! Action distributions of the policy head, with the gradients PPO needs.
//!
//! - [`MultiCategorical`] (Stable-Baselines3 `MultiCategoricalDistribution`, and `Discrete` as one
//!   entry): one head of sum(nvec) logits split into independent categoricals;
//!   `log pi(a) = sum_k log softmax(z_k)[a_k]`, `H = sum_k H_k`. Deterministic action = argmax per entry.
//! - [`DiagGaussian`] (SB3 `DiagGaussianDistribution`): mean = head output, one state-independent
//!   log_std parameter per action dimension;
//!   `log pi(a) = sum_i [-(a_i - mu_i)^2 / (2 sigma_i^2) - log sigma_i - log(2 pi) / 2]`,
//!   `H = sum_i [1/2 + log(2 pi) / 2 + log sigma_i]`. Deterministic action = mu.
//!
//! Each `backward` turns per-sample dL/dlog_prob and dL/dentropy into dL/dhead (and dL/dlog_std).

use super::rng::Rng;
use ndarray::{Array1, Array2, ArrayView2};

const HALF_LN_2PI: f64 = 0.918_938_533_204_672_8;

/// Independent categoricals over the entries of a MultiDiscrete action.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct MultiCategorical {
    pub nvec: Vec<usize>,
}

/// The per-entry log-probabilities of a batch, log p = z - logsumexp(z) per segment.
#[derive(Clone, Debug)]
pub struct CategoricalStats {
    pub log_p: Array2<f64>,
}

impl MultiCategorical {
    pub fn new(nvec: Vec<usize>) -> Self {
        assert!(nvec.iter().all(|&n| n >= 1), "every categorical needs at least one choice");
        Self { nvec }
    }

    /// Head width sum(nvec).
    pub fn n_logits(&self) -> usize {
        self.nvec.iter().sum()
    }

    /// Segments (start, len) of the head.
    pub fn segments(&self) -> impl Iterator<Item = (usize, usize)> + '_ {
        self.nvec.iter().scan(0, |s, &n| {
            let start = *s;
            *s += n;
            Some((start, n))
        })
    }

    /// Log-softmax per segment, with the max subtracted first for stability.
    pub fn stats(&self, logits: ArrayView2<f64>) -> CategoricalStats {
        let mut log_p = logits.to_owned();
        for mut r in log_p.rows_mut() {
            for (s, n) in self.segments() {
                let seg = &mut r.as_slice_mut().unwrap()[s..s + n];
                let max = seg.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                let lse = max + crate::math::ln(seg.iter().map(|z| crate::math::exp(z - max)).sum::<f64>());
                seg.iter_mut().for_each(|z| *z -= lse);
            }
        }
        CategoricalStats { log_p }
    }

    /// `sum_k log p_k[a_k]` per row; `actions` hold choice indices as f64.
    pub fn log_prob(&self, st: &CategoricalStats, actions: ArrayView2<f64>) -> Array1<f64> {
        Array1::from_iter(
            st.log_p
                .rows()
                .into_iter()
                .zip(actions.rows())
                .map(|(lp, a)| self.segments().zip(a.iter()).map(|((s, _), &ak)| lp[s + ak as usize]).sum::<f64>()),
        )
    }

    /// sum_k H_k with H_k = -sum_j p_j log p_j, per row.
    pub fn entropy(&self, st: &CategoricalStats) -> Array1<f64> {
        Array1::from_iter(st.log_p.rows().into_iter().map(|lp| lp.iter().map(|&l| -crate::math::exp(l) * l).sum::<f64>()))
    }

    /// One action per row: inverse-CDF sampling per entry (one uniform per entry).
    pub fn sample(&self, st: &CategoricalStats, rng: &mut Rng) -> Array2<f64> {
        let mut a = Array2::zeros((st.log_p.nrows(), self.nvec.len()));
        for (lp, mut ar) in st.log_p.rows().into_iter().zip(a.rows_mut()) {
            for (k, (s, n)) in self.segments().enumerate() {
                let u = rng.uniform();
                let mut cum = 0.0;
                let mut choice = n - 1;
                for j in 0..n {
                    cum += crate::math::exp(lp[s + j]);
                    if u < cum {
                        choice = j;
                        break;
                    }
                }
                ar[k] = choice as f64;
            }
        }
        a
    }

    /// Argmax per entry (the first maximum on ties, as torch.argmax).
    pub fn mode(&self, st: &CategoricalStats) -> Array2<f64> {
        let mut a = Array2::zeros((st.log_p.nrows(), self.nvec.len()));
        for (lp, mut ar) in st.log_p.rows().into_iter().zip(a.rows_mut()) {
            for (k, (s, n)) in self.segments().enumerate() {
                let mut best = 0;
                for j in 1..n {
                    if lp[s + j] > lp[s + best] {
                        best = j;
                    }
                }
                ar[k] = best as f64;
            }
        }
        a
    }

    /// dL/dz from per-row dL/dlog_prob (`d_lp`) and dL/dentropy (`d_ent`):
    /// d log p(a)/dz_j = [j = a] - p_j;  dH_k/dz_j = -p_j (log p_j + H_k)  (j in segment k).
    pub fn backward(
        &self,
        st: &CategoricalStats,
        actions: ArrayView2<f64>,
        d_lp: &[f64],
        d_ent: &[f64],
    ) -> Array2<f64> {
        let mut dz = Array2::zeros(st.log_p.dim());
        for (i, (lp, mut dr)) in st.log_p.rows().into_iter().zip(dz.rows_mut()).enumerate() {
            for (k, (s, n)) in self.segments().enumerate() {
                let a = actions[[i, k]] as usize;
                let h_k: f64 = (s..s + n).map(|j| -crate::math::exp(lp[j]) * lp[j]).sum();
                for j in s..s + n {
                    let p = crate::math::exp(lp[j]);
                    let onehot = if j - s == a { 1.0 } else { 0.0 };
                    dr[j] = d_lp[i] * (onehot - p) - d_ent[i] * p * (lp[j] + h_k);
                }
            }
        }
        dz
    }
}

/// A diagonal Gaussian with state-independent log standard deviations.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct DiagGaussian {
    pub dim: usize,
}

impl DiagGaussian {
    /// sum_i [-(a_i - mu_i)^2 / (2 sigma_i^2) - log sigma_i - log(2 pi)/2] per row.
    pub fn log_prob(&self, mean: ArrayView2<f64>, log_std: &[f64], actions: ArrayView2<f64>) -> Array1<f64> {
        Array1::from_iter(mean.rows().into_iter().zip(actions.rows()).map(|(mu, a)| {
            (0..self.dim)
                .map(|i| {
                    let z = (a[i] - mu[i]) / crate::math::exp(log_std[i]);
                    -0.5 * z * z - log_std[i] - HALF_LN_2PI
                })
                .sum::<f64>()
        }))
    }

    /// sum_i [1/2 + log(2 pi)/2 + log sigma_i], the same for every row.
    pub fn entropy(&self, n_rows: usize, log_std: &[f64]) -> Array1<f64> {
        let h: f64 = log_std.iter().map(|l| 0.5 + HALF_LN_2PI + l).sum();
        Array1::from_elem(n_rows, h)
    }

    /// mu + sigma * eps, eps ~ N(0, I).
    pub fn sample(&self, mean: ArrayView2<f64>, log_std: &[f64], rng: &mut Rng) -> Array2<f64> {
        let mut a = mean.to_owned();
        for mut r in a.rows_mut() {
            for i in 0..self.dim {
                r[i] += crate::math::exp(log_std[i]) * rng.normal();
            }
        }
        a
    }

    /// (dL/dmu, dL/dlog_std) from per-row dL/dlog_prob and dL/dentropy:
    /// d log p/dmu_i = (a_i - mu_i)/sigma_i^2;  d log p/dlog sigma_i = (a_i - mu_i)^2/sigma_i^2 - 1;
    /// dH/dlog sigma_i = 1.
    pub fn backward(
        &self,
        mean: ArrayView2<f64>,
        log_std: &[f64],
        actions: ArrayView2<f64>,
        d_lp: &[f64],
        d_ent: &[f64],
    ) -> (Array2<f64>, Vec<f64>) {
        let mut d_mean = Array2::zeros(mean.dim());
        let mut d_log_std = vec![0.0; self.dim];
        for (r, ((mu, a), mut dm)) in mean.rows().into_iter().zip(actions.rows()).zip(d_mean.rows_mut()).enumerate() {
            for i in 0..self.dim {
                let inv_var = crate::math::exp(-2.0 * log_std[i]);
                let diff = a[i] - mu[i];
                dm[i] = d_lp[r] * diff * inv_var;
                d_log_std[i] += d_lp[r] * (diff * diff * inv_var - 1.0) + d_ent[r];
            }
        }
        (d_mean, d_log_std)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use ndarray::array;

    #[test]
    fn categorical_by_hand() {
        // Logits [0, ln 2, ln 3 | 0, 0]: p = [1/6, 2/6, 3/6] and [1/2, 1/2].
        let d = MultiCategorical::new(vec![3, 2]);
        let z = array![[0.0, 2f64.ln(), 3f64.ln(), 0.0, 0.0]];
        let st = d.stats(z.view());
        let a = array![[2.0, 0.0]];
        let lp = d.log_prob(&st, a.view());
        assert!((lp[0] - (0.5f64.ln() + 0.5f64.ln())).abs() < 1e-15);
        let h1 = -(1.0 / 6.0 * (1.0f64 / 6.0).ln() + 2.0 / 6.0 * (2.0f64 / 6.0).ln() + 0.5 * 0.5f64.ln());
        let h2 = 2f64.ln();
        assert!((d.entropy(&st)[0] - (h1 + h2)).abs() < 1e-15);
        assert_eq!(d.mode(&st), array![[2.0, 0.0]]);
    }

    #[test]
    fn categorical_sampling_frequencies() {
        let d = MultiCategorical::new(vec![3]);
        let z = array![[0.0, 2f64.ln(), 3f64.ln()]];
        let st = d.stats(z.view());
        let mut rng = Rng::new(5);
        let mut counts = [0usize; 3];
        for _ in 0..60_000 {
            counts[d.sample(&st, &mut rng)[[0, 0]] as usize] += 1;
        }
        for (c, want) in counts.iter().zip([10_000.0, 20_000.0, 30_000.0]) {
            assert!((*c as f64 - want).abs() < 500.0, "{counts:?}");
        }
    }

    fn numeric(f: &dyn Fn(&[f64]) -> f64, x: &[f64]) -> Vec<f64> {
        (0..x.len())
            .map(|i| {
                let mut q = x.to_vec();
                q[i] += 1e-6;
                let up = f(&q);
                q[i] -= 2e-6;
                (up - f(&q)) / 2e-6
            })
            .collect()
    }

    #[test]
    fn categorical_gradients() {
        let d = MultiCategorical::new(vec![3, 3, 2]);
        let mut rng = Rng::new(8);
        let z = Array2::from_shape_simple_fn((4, 8), || rng.normal());
        let a = array![[0.0, 2.0, 1.0], [1.0, 1.0, 0.0], [2.0, 0.0, 1.0], [0.0, 0.0, 0.0]];
        let (c_lp, c_ent) = ([0.3, -1.2, 0.7, 2.0], [-0.4, 0.9, 1.5, -0.2]);
        let obj = |zs: &[f64]| {
            let zz = Array2::from_shape_vec((4, 8), zs.to_vec()).unwrap();
            let st = d.stats(zz.view());
            let lp = d.log_prob(&st, a.view());
            let h = d.entropy(&st);
            (0..4).map(|i| c_lp[i] * lp[i] + c_ent[i] * h[i]).sum::<f64>()
        };
        let st = d.stats(z.view());
        let g = d.backward(&st, a.view(), &c_lp, &c_ent);
        let n = numeric(&obj, z.as_slice().unwrap());
        for (x, y) in g.iter().zip(&n) {
            assert!((x - y).abs() < 1e-8, "{x} vs {y}");
        }
    }

    #[test]
    fn gaussian_by_hand_and_gradients() {
        let d = DiagGaussian { dim: 2 };
        let mean = array![[0.5, -1.0], [0.0, 0.2]];
        let log_std = [0.0, 0.5f64.ln()];
        let a = array![[1.5, -1.0], [0.3, 0.0]];
        let lp = d.log_prob(mean.view(), &log_std, a.view());
        // Row 0: z = (1, 0): -1/2 - 0 - c + (0 - ln 0.5 - c).
        let c = HALF_LN_2PI;
        assert!((lp[0] - (-0.5 - c - 0.5f64.ln() - c)).abs() < 1e-15);
        let h = d.entropy(2, &log_std);
        assert!((h[0] - (1.0 + 2.0 * c + 0.5f64.ln())).abs() < 1e-15);
        let (c_lp, c_ent) = ([0.7, -1.3], [0.4, 2.0]);
        let (dm, dls) = d.backward(mean.view(), &log_std, a.view(), &c_lp, &c_ent);
        // Parameters: mean (4 values) then log_std (2).
        let mut x: Vec<f64> = mean.iter().copied().collect();
        x.extend(log_std);
        let obj = |q: &[f64]| {
            let m = Array2::from_shape_vec((2, 2), q[..4].to_vec()).unwrap();
            let lp = d.log_prob(m.view(), &q[4..], a.view());
            let h = d.entropy(2, &q[4..]);
            (0..2).map(|i| c_lp[i] * lp[i] + c_ent[i] * h[i]).sum::<f64>()
        };
        let n = numeric(&obj, &x);
        let analytic: Vec<f64> = dm.iter().copied().chain(dls).collect();
        for (x, y) in analytic.iter().zip(&n) {
            assert!((x - y).abs() < 1e-8, "{x} vs {y}");
        }
    }
}
