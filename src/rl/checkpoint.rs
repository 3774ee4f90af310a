//! PPO checkpoints, of two kinds:
//! - a **training checkpoint** ([`Checkpoint`], `DIR/final.ckpt` of `softrod train`): config,
//!   weights, Adam state, random-stream state, counters and the collector state, so that loading
//!   gives back the learner bit for bit and training resumes as if it had never stopped;
//! - a **policy checkpoint** ([`PolicyCheckpoint`], evaluation only, about a third of the size):
//!   what acting needs — config, observation size, action space, weights, observation
//!   statistics and the environment description. `eval` and [`crate::rl::load_policy`] read
//!   both kinds; resuming training refuses a policy checkpoint ([`Ppo::load`]).
//!
//! File layout: one header line, then compact JSON (f64 values are written shortest-round-trip and
//! parsed with serde_json's `float_roundtrip`, so every bit survives):
//!
//! ```text
//! softrod-ppo-checkpoint 1 fnv1a64=<16 hex digits> bytes=<payload length>\n<payload>
//! softrod-ppo-checkpoint 1 kind=policy fnv1a64=<16 hex digits> bytes=<payload length>\n<payload>
//! ```
//!
//! The checksum (FNV-1a, 64 bit) and the length catch truncated and damaged files; the version
//! catches files written by an incompatible build. Every failure names the file and the reason.
//! A file may also be gzip-compressed (the report keeps `policy.ckpt.gz`): readers tell it by its
//! first bytes, writers compress when the path ends in `.gz`.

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

/// What acting needs, for evaluation only: a [`Checkpoint`] without the optimiser (Adam's
/// moments), the random stream, the counters and the collector state ([`Checkpoint::policy_only`]).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PolicyCheckpoint {
    pub config: PpoConfig,
    pub obs_dim: usize,
    pub action_space: ActionSpace,
    pub params: Vec<f64>,
    /// Running observation statistics, when the learner normalises observations.
    pub obs_norm: Option<ObsNormalizer>,
    /// The environment description the policy was trained on (see [`Ppo::env_config`]).
    pub env_config: Option<String>,
}

/// The header field of a policy checkpoint (a training checkpoint's header has no `kind=`).
pub const POLICY_KIND: &str = "policy";

/// A checkpoint file of either kind.
#[derive(Clone, Debug, PartialEq)]
pub enum AnyCheckpoint {
    Training(Checkpoint),
    Policy(PolicyCheckpoint),
}

impl Checkpoint {
    /// The policy checkpoint of this learner: the same config, weights, observation statistics
    /// and environment description, nothing of the training state.
    pub fn policy_only(&self) -> PolicyCheckpoint {
        PolicyCheckpoint {
            config: self.config.clone(),
            obs_dim: self.obs_dim,
            action_space: self.action_space.clone(),
            params: self.params.clone(),
            obs_norm: self.obs_norm.clone(),
            env_config: self.env_config.clone(),
        }
    }
}

/// Why a policy checkpoint cannot resume training (the error names the file).
pub const POLICY_CANNOT_RESUME: &str = "a policy checkpoint (evaluation only: it has no optimizer state, random stream, counters or collector state); resume needs DIR/final.ckpt of a training run";

/// FNV-1a 64-bit hash: h = (h xor byte) * 0x100000001b3 from the offset basis.
pub fn fnv1a64(bytes: &[u8]) -> u64 {
    fnv1a64_continue(0xcbf2_9ce4_8422_2325, bytes)
}

/// The FNV-1a hash `h` of some bytes, continued over `bytes` (a file hashed in pieces).
pub fn fnv1a64_continue(h: u64, bytes: &[u8]) -> u64 {
    bytes.iter().fold(h, |h, &b| (h ^ b as u64).wrapping_mul(0x0000_0100_0000_01b3))
}

fn with_header(kind: Option<&str>, payload: Vec<u8>) -> Vec<u8> {
    let kind = kind.map_or(String::new(), |k| format!(" kind={k}"));
    let mut out = format!("{MAGIC} {VERSION}{kind} fnv1a64={:016x} bytes={}\n", fnv1a64(&payload), payload.len()).into_bytes();
    out.extend_from_slice(&payload);
    out
}

/// The file's bytes.
pub fn encode(ck: &Checkpoint) -> Vec<u8> {
    with_header(None, serde_json::to_vec(ck).expect("a checkpoint always serialises"))
}

/// A policy checkpoint's bytes (its header says `kind=policy`).
pub fn encode_policy(ck: &PolicyCheckpoint) -> Vec<u8> {
    with_header(Some(POLICY_KIND), serde_json::to_vec(ck).expect("a checkpoint always serialises"))
}

/// Parses and checks a file's bytes, of either kind; gzip-compressed bytes are decompressed first
/// (`path` only names the file in errors).
pub fn decode_any(bytes: &[u8], path: &Path) -> Result<AnyCheckpoint, RlError> {
    let err = |reason: String| RlError::checkpoint(path, reason);
    let unzipped;
    let bytes = if crate::io::is_gzip(bytes) {
        unzipped = crate::io::gunzip(bytes).map_err(|e| err(format!("gzip: {e}")))?;
        &unzipped[..]
    } else {
        bytes
    };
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
    let malformed = |e: serde_json::Error| err(format!("malformed content: {e}"));
    match field("kind=") {
        None => serde_json::from_slice(payload).map(AnyCheckpoint::Training).map_err(malformed),
        Some(POLICY_KIND) => serde_json::from_slice(payload).map(AnyCheckpoint::Policy).map_err(malformed),
        Some(other) => Err(err(format!("unknown checkpoint kind `{other}` (this build reads training checkpoints and kind={POLICY_KIND})"))),
    }
}

/// Parses and checks a training checkpoint's bytes; a policy checkpoint is refused
/// ([`POLICY_CANNOT_RESUME`]).
pub fn decode(bytes: &[u8], path: &Path) -> Result<Checkpoint, RlError> {
    match decode_any(bytes, path)? {
        AnyCheckpoint::Training(ck) => Ok(ck),
        AnyCheckpoint::Policy(_) => Err(RlError::checkpoint(path, POLICY_CANNOT_RESUME)),
    }
}

/// Writes the policy checkpoint of the checkpoint file `from` (either kind, checked as
/// [`Ppo::load_for_evaluation`] checks it) to `to`, gzip-compressed when `to` ends in `.gz`.
/// Evaluating `to` gives the same numbers as evaluating `from`: the weights, observation
/// statistics and config are the same bits.
pub fn write_policy(from: impl AsRef<Path>, to: impl AsRef<Path>) -> Result<(), RlError> {
    Ppo::load_for_evaluation(from)?.save_policy(to)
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

    /// The policy checkpoint of this learner ([`Checkpoint::policy_only`]).
    pub fn to_policy_checkpoint(&self) -> PolicyCheckpoint {
        PolicyCheckpoint {
            config: self.config.clone(),
            obs_dim: self.policy.obs_dim,
            action_space: self.policy.action_space.clone(),
            params: self.policy.params.clone(),
            obs_norm: self.obs_norm.clone(),
            env_config: self.env_config.clone(),
        }
    }

    /// The policy of a checkpoint with a valid config, after checking that the weights and the
    /// observation statistics fit it (the part of [`Ppo::from_checkpoint`] both kinds share).
    fn checked_policy(
        config: &PpoConfig,
        obs_dim: usize,
        action_space: &ActionSpace,
        params: Vec<f64>,
        obs_norm: &Option<ObsNormalizer>,
    ) -> Result<ActorCritic, RlError> {
        let policy = ActorCritic::with_params(obs_dim, action_space, &config.policy_net, &config.value_net, params)?;
        if !policy.params.iter().all(|p| p.is_finite()) {
            return Err(RlError::Mismatch("a policy parameter is not finite".into()));
        }
        match (obs_norm, config.normalize_observations) {
            (None, false) => {}
            (Some(n), true) if n.dim() == obs_dim && n.is_valid() => {}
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
        Ok(policy)
    }

    /// The learner a checkpoint describes, after checking that its parts fit together.
    pub fn from_checkpoint(ck: Checkpoint) -> Result<Self, RlError> {
        ck.config.validate()?;
        if ck.rng.state() == [0; 4] {
            return Err(RlError::Mismatch("random-stream state is all zero (xoshiro256++ would stay at zero)".into()));
        }
        let policy = Self::checked_policy(&ck.config, ck.obs_dim, &ck.action_space, ck.params, &ck.obs_norm)?;
        let n = policy.n_params();
        if ck.adam.m.len() != n || ck.adam.v.len() != n {
            return Err(RlError::Mismatch(format!(
                "Adam state for {} / {} parameters, the policy has {n}",
                ck.adam.m.len(),
                ck.adam.v.len()
            )));
        }
        if !ck.adam.m.iter().all(|m| m.is_finite()) {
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

    /// A learner for acting only, from a policy checkpoint: its policy and observation
    /// statistics as saved; the training state a policy checkpoint does not hold is fresh (zero
    /// Adam moments, the config seed's random stream, zero counters), so it must not be trained on
    /// as if resumed.
    pub fn from_policy_checkpoint(ck: PolicyCheckpoint) -> Result<Self, RlError> {
        ck.config.validate()?;
        let policy = Self::checked_policy(&ck.config, ck.obs_dim, &ck.action_space, ck.params, &ck.obs_norm)?;
        Ok(Self {
            adam: Adam::new(policy.n_params(), ck.config.adam_eps),
            rng: Rng::new(ck.config.seed),
            counters: Counters::default(),
            rollout: None,
            obs_norm: ck.obs_norm,
            config: ck.config,
            policy,
            env_config: ck.env_config,
        })
    }

    pub fn save(&self, path: impl AsRef<Path>) -> Result<(), RlError> {
        write_atomic(path.as_ref(), &encode(&self.to_checkpoint()))
    }

    /// Writes the policy checkpoint ([`Ppo::to_policy_checkpoint`]), gzip-compressed when the
    /// path ends in `.gz`.
    pub fn save_policy(&self, path: impl AsRef<Path>) -> Result<(), RlError> {
        let path = path.as_ref();
        let bytes = encode_policy(&self.to_policy_checkpoint());
        let gz = path.extension().is_some_and(|e| e == "gz");
        write_atomic(path, &if gz { crate::io::gzip(&bytes) } else { bytes })
    }

    /// Loads a training checkpoint (the whole learner, to resume training from); a policy
    /// checkpoint is refused, naming what it lacks ([`POLICY_CANNOT_RESUME`]).
    pub fn load(path: impl AsRef<Path>) -> Result<Self, RlError> {
        match Self::read_any(path.as_ref())? {
            AnyCheckpoint::Training(ck) => Self::checked(path.as_ref(), Self::from_checkpoint(ck)),
            AnyCheckpoint::Policy(_) => Err(RlError::checkpoint(path.as_ref(), POLICY_CANNOT_RESUME)),
        }
    }

    /// Loads a checkpoint of either kind for acting ([`Ppo::from_policy_checkpoint`] for a
    /// policy checkpoint): what `eval` and [`crate::rl::load_policy`] read.
    pub fn load_for_evaluation(path: impl AsRef<Path>) -> Result<Self, RlError> {
        let path = path.as_ref();
        match Self::read_any(path)? {
            AnyCheckpoint::Training(ck) => Self::checked(path, Self::from_checkpoint(ck)),
            AnyCheckpoint::Policy(ck) => Self::checked(path, Self::from_policy_checkpoint(ck)),
        }
    }

    fn read_any(path: &Path) -> Result<AnyCheckpoint, RlError> {
        let bytes = std::fs::read(path).map_err(|e| RlError::io(path, e))?;
        decode_any(&bytes, path).map_err(|e| match e {
            RlError::Mismatch(m) => RlError::checkpoint(path, m),
            other => other,
        })
    }

    /// A learner's check failures, as errors naming the file.
    fn checked(path: &Path, learner: Result<Self, RlError>) -> Result<Self, RlError> {
        learner.map_err(|e| match e {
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

    /// A cart-pole learner after two updates, observations normalised (so its statistics are
    /// saved too), with an environment description.
    fn trained() -> Ppo {
        use crate::rl::cartpole::CartPole;
        use crate::rl::env::Vectorized;
        let mut env = Vectorized::new((0..2).map(CartPole::new).collect(), false);
        let cfg = PpoConfig { seed: 5, n_steps: 32, batch_size: 32, n_epochs: 2, normalize_observations: true, ..PpoConfig::zoo_cartpole() };
        let mut ppo = Ppo::new(cfg, 4, ActionSpace::Discrete(2)).unwrap();
        ppo.env_config = Some("the env".into());
        for _ in 0..2 {
            ppo.iterate(&mut env).unwrap();
        }
        ppo
    }

    fn tmp(name: &str) -> std::path::PathBuf {
        let d = std::env::temp_dir().join(format!("softrod-policy-ckpt-{}", std::process::id()));
        std::fs::create_dir_all(&d).unwrap();
        d.join(name)
    }

    /// A policy checkpoint (plain or gzip) holds what acting needs and acts as the learner did;
    /// it is a third of the training checkpoint; `write_policy` gives the same bytes from either.
    #[test]
    fn a_policy_checkpoint_acts_as_the_learner() {
        let ppo = trained();
        let (full, policy, zipped) = (tmp("final.ckpt"), tmp("policy.ckpt"), tmp("policy.ckpt.gz"));
        ppo.save(&full).unwrap();
        ppo.save_policy(&policy).unwrap();
        ppo.save_policy(&zipped).unwrap();
        let bytes = std::fs::read(&policy).unwrap();
        assert!(bytes.starts_with(b"softrod-ppo-checkpoint 1 kind=policy fnv1a64="), "{:?}", &bytes[..60]);
        assert!(bytes.len() * 2 < std::fs::read(&full).unwrap().len(), "no Adam moments or rollout state");
        assert!(crate::io::is_gzip(&std::fs::read(&zipped).unwrap()));
        assert_eq!(decode_any(&bytes, &policy).unwrap(), AnyCheckpoint::Policy(ppo.to_checkpoint().policy_only()));
        let obs: Vec<Vec<f64>> = (0..20).map(|i| (0..4).map(|j| ((i * 4 + j) as f64 * 0.37).sin() * 2.0).collect()).collect();
        for path in [&full, &policy, &zipped] {
            let p = Ppo::load_for_evaluation(path).unwrap();
            assert_eq!(p.to_policy_checkpoint(), ppo.to_policy_checkpoint(), "{}", path.display());
            for o in &obs {
                assert_eq!(p.predict_one(o), ppo.predict_one(o));
            }
        }
        let (from_full, from_policy) = (tmp("from_full.ckpt"), tmp("from_policy.ckpt"));
        write_policy(&full, &from_full).unwrap();
        write_policy(&zipped, &from_policy).unwrap();
        assert_eq!(std::fs::read(&from_full).unwrap(), bytes);
        assert_eq!(std::fs::read(&from_policy).unwrap(), bytes);
        // A training checkpoint is unchanged by the second kind (no `kind=` in its header).
        assert!(std::fs::read(&full).unwrap().starts_with(b"softrod-ppo-checkpoint 1 fnv1a64="));
    }

    /// Training cannot resume from a policy checkpoint: refused, naming the file, what it lacks
    /// and what to give instead; an unknown kind is refused too.
    #[test]
    fn a_policy_checkpoint_cannot_resume_training() {
        let ppo = trained();
        for name in ["resume.ckpt", "resume.ckpt.gz"] {
            let path = tmp(name);
            ppo.save_policy(&path).unwrap();
            let e = Ppo::load(&path).unwrap_err().to_string();
            assert!(e.contains(name) && e.contains("policy checkpoint") && e.contains("no optimizer state") && e.contains("DIR/final.ckpt"), "{e}");
            let e = decode(&std::fs::read(&path).unwrap(), &path).unwrap_err().to_string();
            assert!(e.contains("policy checkpoint"), "{e}");
        }
        let text = String::from_utf8(encode_policy(&ppo.to_policy_checkpoint())).unwrap().replacen("kind=policy", "kind=other", 1);
        let e = decode_any(text.as_bytes(), Path::new("k.ckpt")).unwrap_err().to_string();
        assert!(e.contains("unknown checkpoint kind `other`"), "{e}");
        // A policy checkpoint whose statistics do not fit is refused like a training one.
        let mut ck = ppo.to_policy_checkpoint();
        ck.obs_norm = None;
        let e = Ppo::from_policy_checkpoint(ck).unwrap_err().to_string();
        assert!(e.contains("normalize_observations"), "{e}");
        let mut ck = ppo.to_policy_checkpoint();
        ck.params.pop();
        assert!(Ppo::from_policy_checkpoint(ck).is_err());
    }
}
