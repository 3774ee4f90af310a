//! The actor-critic of Stable-Baselines3's `MlpPolicy` for PPO: two separate tanh MLPs,
//! policy obs -> 64 -> 64 -> action head and value obs -> 64 -> 64 -> 1, orthogonal init with
//! gain sqrt(2) on hidden layers, 0.01 on the action head and 1 on the value head, zero biases;
//! for Box actions one extra state-independent log_std vector (initially `log_std_init`).
//!
//! All parameters sit in one flat vector `params` = [policy net | value net | log_std].

use super::distributions::{CategoricalStats, DiagGaussian, MultiCategorical};
use super::env::ActionSpace;
use super::error::RlError;
use super::mlp::{Mlp, MlpTrace};
use super::rng::Rng;
use ndarray::{Array1, Array2, ArrayView2};
use std::ops::Range;

/// The action distribution the policy head parameterises.
#[derive(Clone, Debug, PartialEq)]
pub enum Head {
    Categorical(MultiCategorical),
    Gaussian(DiagGaussian),
}

impl Head {
    pub fn for_space(space: &ActionSpace) -> Self {
        match space {
            ActionSpace::Discrete(n) => Head::Categorical(MultiCategorical::new(vec![*n])),
            ActionSpace::MultiDiscrete(nvec) => Head::Categorical(MultiCategorical::new(nvec.clone())),
            ActionSpace::Box { low, .. } => Head::Gaussian(DiagGaussian { dim: low.len() }),
        }
    }

    /// Width of the policy net's output layer.
    pub fn width(&self) -> usize {
        match self {
            Head::Categorical(c) => c.n_logits(),
            Head::Gaussian(g) => g.dim,
        }
    }

    /// Number of log_std parameters.
    fn n_log_std(&self) -> usize {
        match self {
            Head::Categorical(_) => 0,
            Head::Gaussian(g) => g.dim,
        }
    }
}

#[derive(Clone, Debug, PartialEq)]
pub struct ActorCritic {
    pub obs_dim: usize,
    pub action_space: ActionSpace,
    pub head: Head,
    pub pi: Mlp,
    pub vf: Mlp,
    pub params: Vec<f64>,
}

/// Actions drawn by the policy for a batch of observations, with V(s) and log pi(a|s).
#[derive(Clone, Debug)]
pub struct Act {
    pub actions: Array2<f64>,
    pub values: Array1<f64>,
    pub log_prob: Array1<f64>,
}

/// A forward pass on a minibatch, kept for the backward pass.
#[derive(Clone, Debug)]
pub struct Evaluation {
    pub values: Array1<f64>,
    pub log_prob: Array1<f64>,
    pub entropy: Array1<f64>,
    pi_trace: MlpTrace,
    vf_trace: MlpTrace,
    cat: Option<CategoricalStats>,
}

impl ActorCritic {
    /// A fresh policy with the SB3 initialisation, drawn from `rng` (policy net, then value net).
    pub fn new(
        obs_dim: usize,
        action_space: &ActionSpace,
        pi_hidden: &[usize],
        vf_hidden: &[usize],
        log_std_init: f64,
        rng: &mut Rng,
    ) -> Self {
        let mut ac = Self::shape(obs_dim, action_space, pi_hidden, vf_hidden);
        let mut params = ac.pi.init(2f64.sqrt(), 0.01, rng);
        params.extend(ac.vf.init(2f64.sqrt(), 1.0, rng));
        params.extend(std::iter::repeat_n(log_std_init, ac.head.n_log_std()));
        ac.params = params;
        ac
    }

    /// The architecture with given parameters (from a checkpoint); their count must fit.
    pub fn with_params(
        obs_dim: usize,
        action_space: &ActionSpace,
        pi_hidden: &[usize],
        vf_hidden: &[usize],
        params: Vec<f64>,
    ) -> Result<Self, RlError> {
        Self::check_shape(obs_dim, action_space, pi_hidden, vf_hidden)?;
        let mut ac = Self::shape(obs_dim, action_space, pi_hidden, vf_hidden);
        let want = ac.n_params();
        if params.len() != want {
            return Err(RlError::Mismatch(format!(
                "{} parameters stored, the architecture (obs {obs_dim}, policy {pi_hidden:?}, value {vf_hidden:?}, \
                 actions {action_space:?}) has {want}",
                params.len()
            )));
        }
        ac.params = params;
        Ok(ac)
    }

    /// Errors unless the observation size and action space can make a policy, and the
    /// parameter count fits in memory addresses (so no arithmetic on a bad file can overflow).
    pub fn check_shape(
        obs_dim: usize,
        action_space: &ActionSpace,
        pi_hidden: &[usize],
        vf_hidden: &[usize],
    ) -> Result<(), RlError> {
        let bad = |m: String| Err(RlError::Mismatch(m));
        if obs_dim == 0 {
            return bad("observation dimension 0".into());
        }
        match action_space {
            ActionSpace::Discrete(0) => return bad("Discrete(0) action space".into()),
            ActionSpace::MultiDiscrete(n) if n.is_empty() || n.contains(&0) => {
                return bad(format!("MultiDiscrete({n:?}) needs one or more entries, each >= 1"))
            }
            ActionSpace::Box { low, high } => {
                let ordered = low.iter().zip(high).all(|(l, h)| l <= h);
                if low.is_empty() || low.len() != high.len() || !ordered {
                    return bad("a Box action space needs low <= high, of one equal length >= 1 (no NaN)".into());
                }
            }
            _ => {}
        }
        let head = match action_space {
            ActionSpace::Discrete(n) => Some(*n),
            ActionSpace::MultiDiscrete(n) => n.iter().try_fold(0usize, |s, &k| s.checked_add(k)),
            ActionSpace::Box { low, .. } => Some(low.len()),
        };
        // sum over layers of n_in n_out + n_out, with overflow checks.
        let count = |hidden: &[usize], out: usize| -> Option<usize> {
            let mut sizes = vec![obs_dim];
            sizes.extend_from_slice(hidden);
            sizes.push(out);
            sizes.windows(2).try_fold(0usize, |s, w| s.checked_add(w[0].checked_mul(w[1])?.checked_add(w[1])?))
        };
        let total = head.and_then(|h| count(pi_hidden, h)?.checked_add(count(vf_hidden, 1)?)?.checked_add(h));
        if total.is_none_or(|t| t > isize::MAX as usize / 8) {
            return bad(format!(
                "the networks (obs {obs_dim}, policy {pi_hidden:?}, value {vf_hidden:?}) are too large"
            ));
        }
        Ok(())
    }

    fn shape(obs_dim: usize, action_space: &ActionSpace, pi_hidden: &[usize], vf_hidden: &[usize]) -> Self {
        let head = Head::for_space(action_space);
        let sizes = |hidden: &[usize], out: usize| {
            let mut s = vec![obs_dim];
            s.extend_from_slice(hidden);
            s.push(out);
            s
        };
        Self {
            obs_dim,
            action_space: action_space.clone(),
            pi: Mlp::new(&sizes(pi_hidden, head.width())),
            vf: Mlp::new(&sizes(vf_hidden, 1)),
            head,
            params: Vec::new(),
        }
    }

    pub fn n_params(&self) -> usize {
        self.pi.n_params() + self.vf.n_params() + self.head.n_log_std()
    }

    fn ranges(&self) -> (Range<usize>, Range<usize>, Range<usize>) {
        let a = self.pi.n_params();
        let b = a + self.vf.n_params();
        (0..a, a..b, b..b + self.head.n_log_std())
    }

    pub fn log_std(&self) -> &[f64] {
        &self.params[self.ranges().2]
    }

    /// V(s) for a batch of observations.
    pub fn values(&self, obs: ArrayView2<f64>) -> Array1<f64> {
        let (_, vf, _) = self.ranges();
        self.vf.forward(&self.params[vf], obs).column(0).to_owned()
    }

    /// Actions for a batch: sampled when `rng` is given, else deterministic (argmax per entry, or
    /// the Gaussian mean). Box actions are NOT clipped here (SB3 stores the unclipped sample).
    pub fn act(&self, obs: ArrayView2<f64>, rng: Option<&mut Rng>) -> Act {
        let (pi, _, _) = self.ranges();
        let out = self.pi.forward(&self.params[pi], obs);
        let values = self.values(obs);
        let (actions, log_prob) = match &self.head {
            Head::Categorical(c) => {
                let st = c.stats(out.view());
                let a = match rng {
                    Some(r) => c.sample(&st, r),
                    None => c.mode(&st),
                };
                let lp = c.log_prob(&st, a.view());
                (a, lp)
            }
            Head::Gaussian(g) => {
                let a = match rng {
                    Some(r) => g.sample(out.view(), self.log_std(), r),
                    None => out.clone(),
                };
                let lp = g.log_prob(out.view(), self.log_std(), a.view());
                (a, lp)
            }
        };
        Act { actions, values, log_prob }
    }

    /// V(s), log pi(a|s) and the entropy for a minibatch (SB3 `evaluate_actions`). The two
    /// networks share nothing, so they run side by side ([`rayon::join`]: the same arithmetic
    /// on one thread or two).
    pub fn evaluate(&self, obs: ArrayView2<f64>, actions: ArrayView2<f64>) -> Evaluation {
        let (pi, vf, _) = self.ranges();
        let policy_side = || {
            let pi_trace = self.pi.forward_trace(&self.params[pi], obs);
            let out = pi_trace.output().view();
            let (log_prob, entropy, cat) = match &self.head {
                Head::Categorical(c) => {
                    let st = c.stats(out);
                    (c.log_prob(&st, actions), c.entropy(&st), Some(st))
                }
                Head::Gaussian(g) => {
                    (g.log_prob(out, self.log_std(), actions), g.entropy(out.nrows(), self.log_std()), None)
                }
            };
            (pi_trace, log_prob, entropy, cat)
        };
        let value_side = || self.vf.forward_trace(&self.params[vf], obs);
        let ((pi_trace, log_prob, entropy, cat), vf_trace) = rayon::join(policy_side, value_side);
        let values = vf_trace.output().column(0).to_owned();
        Evaluation { values, log_prob, entropy, pi_trace, vf_trace, cat }
    }

    /// dL/dparams from per-sample dL/dlog_prob, dL/dvalue and dL/dentropy of an `evaluate` pass,
    /// written into `grad` (overwritten; the update keeps one buffer for every minibatch).
    pub fn backward(
        &self,
        ev: &Evaluation,
        actions: ArrayView2<f64>,
        d_log_prob: &[f64],
        d_value: &[f64],
        d_entropy: &[f64],
        grad: &mut [f64],
    ) {
        let (pi, vf, ls) = self.ranges();
        assert_eq!(grad.len(), self.n_params(), "backward: gradient length");
        grad.fill(0.0);
        let (g_pi, rest) = grad.split_at_mut(vf.start);
        let (g_vf, g_ls) = rest.split_at_mut(ls.start - vf.start);
        // The policy side (head, then the policy net) and the value net side by side.
        let policy_side = || {
            let d_head = match &self.head {
                Head::Categorical(c) => c.backward(ev.cat.as_ref().unwrap(), actions, d_log_prob, d_entropy),
                Head::Gaussian(g) => {
                    let (dm, dls) = g.backward(ev.pi_trace.output().view(), self.log_std(), actions, d_log_prob, d_entropy);
                    g_ls.copy_from_slice(&dls);
                    dm
                }
            };
            self.pi.backward(&self.params[pi.clone()], &ev.pi_trace, &d_head, g_pi, false);
        };
        let value_side = || {
            let d_v = Array2::from_shape_vec((d_value.len(), 1), d_value.to_vec()).unwrap();
            self.vf.backward(&self.params[vf.clone()], &ev.vf_trace, &d_v, g_vf, false);
        };
        rayon::join(policy_side, value_side);
    }
}
