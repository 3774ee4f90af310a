//! PPO checkpoints: config, weights, Adam state, random-stream state, counters and the
//! collector state, so that loading gives back the learner bit for bit and training resumes as if
//! it had never stopped.
//!
//! File layout: one header line, then compact JSON (f64 values are written shortest-round-trip and
//! parsed with serde_json's `float_roundtrip`, so every bit survives):
//!
//! ```text
//! softrod-ppo-checkpoint 1 fnv1a64=<16 hex digits> bytes=<payload length>\n<payload>
//! ```
//!
//! The checksum (FNV-1a, 64 bit) and the length catch truncated and damaged files; the version
//! catches files written by an incompatible build. Every failure names the file and the reason.

use super::adam::Adam;
use super::env::ActionSpace;
use super::error::RlError;
use super::obs_norm::ObsNormalizer;
use super::policy::ActorCritic;
use super::ppo::{Counters, Ppo, PpoConfig, RolloutState};
use super::rng::Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const MAGIC: &str = "softrod-ppo-checkpoint";
pub const VERSION: u32 = 1;

/// Everything a learner is.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    pub config: PpoConfig,
    pub obs_dim: usize,
    pub action_space: ActionSpace,
    pub params: Vec<f64>,
    pub adam: Adam,
    pub rng: Rng,
    pub counters: Counters,
    pub rollout: Option<RolloutState>,
    /// The environment description the learner was trained on (see [`Ppo::env_config`]).
    #[serde(default)]
    pub env_config: Option<String>,
    /// Running observation statistics, when the learner normalises observations.
    #[serde(default)]
    pub obs_norm: Option<ObsNormalizer>,
}

/// FNV-1a 64-bit hash: h = (h xor byte) * 0x100000001b3 from the offset basis.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    fnv1a64_continue(0xcbf2_9ce4_8422_2325, bytes)
}

/// The FNV-1a hash `h` of some bytes, continued over `bytes` (a file hashed in pieces).
pub fn fnv1a64_continue(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

/// The file's bytes.
pub fn encode(ck: &Checkpoint) -> Vec<u8> {
    let payload = serde_json::to_vec(ck).expect("a checkpoint always serialises");
    let mut out =
        format!("{MAGIC} {VERSION} fnv1a64={:016x} bytes={}\n", fnv1a64(&payload), payload.len()).into_bytes();
    out.extend_from_slice(&payload);
    out
}

/// Parses and checks a file's bytes (`path` only names the file in errors).
pub fn decode(bytes: &[u8], path: &Path) -> Result<Checkpoint, RlError> {
    let err = |reason: String| RlError::checkpoint(path, reason);
    let nl = bytes.iter().position(|&b| b == b'\n');
    let header = nl.and_then(|i| std::str::from_utf8(&bytes[..i]).ok());
    let fields: Vec<&str> = header.map(|h| h.split(' ').collect()).unwrap_or_default();
    if fields.first() != Some(&MAGIC) {
        return Err(err(format!("not a softrod PPO checkpoint (the first line does not start with `{MAGIC}`)")));
    }
    let version: u32 =
        fields.get(1).and_then(|v| v.parse().ok()).ok_or_else(|| err("unreadable format version".into()))?;
    if version != VERSION {
        return Err(err(format!("format version {version}; this build reads version {VERSION}")));
    }
    let field = |name: &str| fields.get(2..).unwrap_or(&[]).iter().find_map(|f| f.strip_prefix(name));
    let sum = field("fnv1a64=")
        .and_then(|s| u64::from_str_radix(s, 16).ok())
        .ok_or_else(|| err("header has no readable checksum".into()))?;
    let len: usize =
        field("bytes=").and_then(|s| s.parse().ok()).ok_or_else(|| err("header has no readable length".into()))?;
    let payload = &bytes[nl.unwrap() + 1..];
    if payload.len() != len {
        return Err(err(format!(
            "truncated or padded: the header says {len} bytes of content, the file has {}",
            payload.len()
        )));
    }
    let found = fnv1a64(payload);
    if found != sum {
        return Err(err(format!("corrupt: content checksum {found:016x} differs from the header's {sum:016x}")));
    }
    serde_json::from_slice(payload).map_err(|e| err(format!("malformed content: {e}")))
}

/// Writes `bytes` to `path` through a temporary file beside it and a rename
/// ([`crate::io::write_via_temp`]), so a crash never leaves a half-written checkpoint under the
/// real name.
fn write_atomic(path: &Path, bytes: &[u8]) -> Result<(), RlError> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(|e| RlError::io(dir, e))?;
    }
    crate::io::write_bytes_via_temp(path, bytes).map_err(RlError::Softrod)
}

impl Ppo {
    pub fn to_checkpoint(&self) -> Checkpoint {
        Checkpoint {
            config: self.config.clone(),
            obs_dim: self.policy.obs_dim,
            action_space: self.policy.action_space.clone(),
            params: self.policy.params.clone(),
            adam: self.adam.clone(),
            rng: self.rng.clone(),
            counters: self.counters.clone(),
            rollout: self.rollout.clone(),
            env_config: self.env_config.clone(),
            obs_norm: self.obs_norm.clone(),
        }
    }

    /// The learner a checkpoint describes, after checking that its parts fit together.
    pub fn from_checkpoint(ck: Checkpoint) -> Result<Self, RlError> {
        ck.config.validate()?;
        if ck.rng.state() == [0; 4] {
            return Err(RlError::Mismatch("random-stream state is all zero (xoshiro256++ would stay at zero)".into()));
        }
        let policy = ActorCritic::with_params(
            ck.obs_dim,
            &ck.action_space,
            &ck.config.policy_net,
            &ck.config.value_net,
            ck.params,
        )?;
        let n = policy.n_params();
        if ck.adam.m.len() != n || ck.adam.v.len() != n {
            return Err(RlError::Mismatch(format!(
                "Adam state for {} / {} parameters, the policy has {n}",
                ck.adam.m.len(),
                ck.adam.v.len()
            )));
        }
        if !policy.params.iter().all(|p| p.is_finite()) || !ck.adam.m.iter().all(|m| m.is_finite()) {
            return Err(RlError::Mismatch("a policy parameter or an Adam first moment is not finite".into()));
        }
        if !ck.adam.v.iter().all(|v| v.is_finite() && *v >= 0.0) {
            return Err(RlError::Mismatch("an Adam second moment is negative or not finite (they are averages of squares)".into()));
        }
        if let Some(r) = &ck.rollout {
            let n_envs = r.last_obs.len();
            let ok = r.last_obs.iter().all(|o| o.len() == ck.obs_dim)
                && r.last_episode_starts.len() == n_envs
                && r.episode_returns.len() == n_envs
                && r.episode_lengths.len() == n_envs;
            if !ok {
                return Err(RlError::Mismatch(
                    "the collector state does not fit the observation size or env count".into(),
                ));
            }
        }
        match (&ck.obs_norm, ck.config.normalize_observations) {
            (None, false) => {}
            (Some(n), true) if n.dim() == ck.obs_dim && n.is_valid() => {}
            (Some(_), true) => {
                return Err(RlError::Mismatch(
                    "the observation statistics do not fit the observation size or hold invalid values".into(),
                ))
            }
            (_, on) => {
                return Err(RlError::Mismatch(format!(
                    "normalize_observations is {on} but the checkpoint {} observation statistics",
                    if on { "holds no" } else { "holds" }
                )))
            }
        }
        Ok(Self {
            obs_norm: ck.obs_norm,
            config: ck.config,
            policy,
            adam: ck.adam,
            rng: ck.rng,
            counters: ck.counters,
            rollout: ck.rollout,
            env_config: ck.env_config,
        })
    }

    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), RlError> {
        write_atomic(path.as_ref(), &encode(&self.to_checkpoint()))
    }

    pub fn load(path: impl AsRef<Path>) -> Result<Self, RlError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|e| RlError::io(path, e))?;
        Self::from_checkpoint(decode(&bytes, path).map_err(|e| match e {
            RlError::Mismatch(m) => RlError::checkpoint(path, m),
            other => other,
        })?)
        .map_err(|e| match e {
            RlError::Mismatch(m) => RlError::checkpoint(path, m),
            RlError::Config { field, value, allowed } => {
                RlError::checkpoint(path, format!("stored config has `{field}` = {value} (allowed {allowed})"))
            }
            other => other,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fnv_reference_values() {
        assert_eq!(fnv1a64(b""), 0xcbf2_9ce4_8422_2325);
        assert_eq!(fnv1a64(b"a"), 0xaf63_dc4c_8601_ec8c);
    }
}
