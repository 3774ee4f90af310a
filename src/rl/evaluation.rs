//! Deterministic evaluation (SB3 `evaluate_policy(deterministic=True)`): run whole episodes with
//! the argmax (or mean) action and report each episode's return.

use super::env::Environment;
use super::error::RlError;
use super::ppo::{EpisodeRecord, Ppo};

/// `n_episodes` episodes on `env`; the first reset is seeded with `seed`, later ones continue the
/// env's own random stream.
pub fn evaluate_policy(
    ppo: &Ppo,
    env: &mut dyn Environment,
    n_episodes: usize,
    seed: u64,
) -> Result<Vec<EpisodeRecord>, RlError> {
    let mut out = Vec::with_capacity(n_episodes);
    for k in 0..n_episodes {
        let mut obs = env.reset(if k == 0 { Some(seed) } else { None })?;
        let (mut ret, mut length) = (0.0, 0u64);
        loop {
            let t = env.step(&ppo.predict_one(&obs))?;
            ret += t.reward;
            length += 1;
            if t.terminated || t.truncated {
                out.push(EpisodeRecord {
                    env: 0,
                    ret,
                    length,
                    terminated: t.terminated,
                    truncated: t.truncated,
                    info: t.info,
                });
                break;
            }
            obs = t.obs;
        }
    }
    Ok(out)
}

/// Mean of the returns.
pub fn mean_return(episodes: &[EpisodeRecord]) -> f64 {
    episodes.iter().map(|e| e.ret).sum::<f64>() / episodes.len() as f64
}
