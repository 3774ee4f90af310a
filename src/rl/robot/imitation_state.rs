//! `imitation.state`: a stopped imitation warm start (Ctrl-C in the demonstrations or the DAgger
//! rounds), written so that `softrod train --resume DIR/imitation.state` continues to the bits
//! of an uninterrupted run.
//!
//! File layout: one header line, a JSON line (the learner's checkpoint, the phase counters,
//! Adam, the random stream, the training config it belongs to), then the data set D as raw
//! little-endian f64 (observations, actions, returns):
//!
//! ```text
//! softrod-imitation-state 1 fnv1a64=<16 hex digits> bytes=<payload length>\n<JSON>\n<D>
//! ```
//!
//! D is binary because it is large (the goal recipe's holds ~2e5 samples of ~40 numbers); the
//! checksum and the length catch a damaged or truncated file, as for checkpoints.

use super::imitation::{Dataset, WarmStartState};
use crate::rl::adam::Adam;
use crate::rl::checkpoint::{fnv1a64, fnv1a64_continue, Checkpoint};
use crate::rl::error::RlError;
use crate::rl::ppo::Ppo;
use crate::rl::rng::Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

pub const MAGIC: &str = "softrod-imitation-state";
pub const VERSION: u32 = 1;

#[derive(Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Meta {
    /// The training config (YAML, `ppo.total_timesteps` excluded) the state belongs to.
    config: String,
    learner: Checkpoint,
    demo_batches: usize,
    demo_fitted: bool,
    rounds_done: usize,
    env_steps: u64,
    rng: Rng,
    adam: Adam,
    obs_dim: usize,
    act_dim: usize,
    samples: usize,
}

/// True when the file at `path` starts like an imitation state (so `--resume` can take either).
pub fn is_state_file(path: &Path) -> bool {
    use std::io::Read;
    let mut head = [0u8; MAGIC.len()];
    std::fs::File::open(path).and_then(|mut f| f.read_exact(&mut head)).is_ok() && head == MAGIC.as_bytes()
}

/// Writes the learner and the warm start's state for `config` (through a temporary file).
pub fn save(path: &Path, config: &str, learner: &Ppo, st: &WarmStartState) -> Result<(), RlError> {
    let d = &st.data;
    let meta = Meta {
        config: config.to_string(),
        learner: learner.to_checkpoint(),
        demo_batches: st.demo_batches,
        demo_fitted: st.demo_fitted,
        rounds_done: st.rounds_done,
        env_steps: st.env_steps,
        rng: st.rng.clone(),
        adam: st.adam.clone(),
        obs_dim: d.obs_dim,
        act_dim: d.act_dim,
        samples: d.returns.len(),
    };
    // Streamed: D is hashed in one pass and written in another, never copied whole (it may be
    // gigabytes, and this runs when the user asked to stop).
    let mut json = serde_json::to_vec(&meta).expect("a state always serialises");
    json.push(b'\n');
    let numbers = || d.obs.iter().chain(&d.actions).chain(&d.returns);
    let sum = numbers().fold(fnv1a64(&json), |h, x| fnv1a64_continue(h, &x.to_le_bytes()));
    let len = json.len() + 8 * (d.obs.len() + d.actions.len() + d.returns.len());
    let io = |e: std::io::Error| crate::Error::Io { path: path.display().to_string(), message: e.to_string() };
    crate::io::write_via_temp(path, &[], |tmp| {
        use std::io::Write;
        let mut w = std::io::BufWriter::new(std::fs::File::create(tmp).map_err(io)?);
        write!(w, "{MAGIC} {VERSION} fnv1a64={sum:016x} bytes={len}\n").map_err(io)?;
        w.write_all(&json).map_err(io)?;
        for x in numbers() {
            w.write_all(&x.to_le_bytes()).map_err(io)?;
        }
        w.flush().map_err(io)
    })
    .map_err(RlError::Softrod)
}

/// Reads a state written by [`save`] for `config`: the learner and where the warm start stands.
pub fn load(path: &Path, config: &str) -> Result<(Ppo, WarmStartState), RlError> {
    let err = |reason: String| RlError::checkpoint(path, reason);
    let bytes = std::fs::read(path).map_err(|e| RlError::io(path, e))?;
    let nl = bytes.iter().position(|&b| b == b'\n').ok_or_else(|| err("not an imitation state (no header line)".into()))?;
    let header = std::str::from_utf8(&bytes[..nl]).map_err(|_| err("not an imitation state (the header is not text)".into()))?;
    let fields: Vec<&str> = header.split(' ').collect();
    if fields.first() != Some(&MAGIC) {
        return Err(err(format!("not an imitation state (the first line does not start with `{MAGIC}`)")));
    }
    if fields.get(1).and_then(|v| v.parse::<u32>().ok()) != Some(VERSION) {
        return Err(err(format!("imitation state format {:?}; this build reads version {VERSION}", fields.get(1))));
    }
    let field = |name: &str| fields[2..].iter().find_map(|f| f.strip_prefix(name));
    let sum = field("fnv1a64=").and_then(|s| u64::from_str_radix(s, 16).ok()).ok_or_else(|| err("header has no readable checksum".into()))?;
    let len: usize = field("bytes=").and_then(|s| s.parse().ok()).ok_or_else(|| err("header has no readable length".into()))?;
    let payload = &bytes[nl + 1..];
    if payload.len() != len {
        return Err(err(format!("truncated or padded: the header says {len} bytes of content, the file has {}", payload.len())));
    }
    if fnv1a64(payload) != sum {
        return Err(err(format!("corrupt: content checksum {:016x} differs from the header's {sum:016x}", fnv1a64(payload))));
    }
    let split = payload.iter().position(|&b| b == b'\n').ok_or_else(|| err("malformed content: no end of the JSON line".into()))?;
    let meta: Meta = serde_json::from_slice(&payload[..split]).map_err(|e| err(format!("malformed content: {e}")))?;
    if meta.config != config {
        return Err(err("the imitation state was written by a run with another config (only ppo.total_timesteps may differ on resume)".into()));
    }
    let raw = &payload[split + 1..];
    let counts = [meta.samples.checked_mul(meta.obs_dim), meta.samples.checked_mul(meta.act_dim), Some(meta.samples)];
    let want = counts.iter().try_fold(0usize, |a, c| c.and_then(|c| a.checked_add(c)));
    if want.and_then(|w| w.checked_mul(8)) != Some(raw.len()) {
        return Err(err(format!("malformed content: {} bytes of data for {} samples of {} + {} + 1 numbers", raw.len(), meta.samples, meta.obs_dim, meta.act_dim)));
    }
    let mut nums = raw.chunks_exact(8).map(|c| f64::from_le_bytes(c.try_into().expect("8 bytes")));
    let mut take = |k: usize| nums.by_ref().take(k).collect::<Vec<f64>>();
    let data = Dataset {
        obs: take(meta.samples * meta.obs_dim),
        actions: take(meta.samples * meta.act_dim),
        returns: take(meta.samples),
        obs_dim: meta.obs_dim,
        act_dim: meta.act_dim,
    };
    let learner = Ppo::from_checkpoint(meta.learner).map_err(|e| err(e.to_string()))?;
    if meta.adam.m.len() != learner.policy.n_params() || meta.adam.v.len() != learner.policy.n_params() {
        return Err(err("malformed content: the Adam moments do not match the learner's parameters".into()));
    }
    let st = WarmStartState {
        demo_batches: meta.demo_batches,
        demo_fitted: meta.demo_fitted,
        rounds_done: meta.rounds_done,
        env_steps: meta.env_steps,
        rng: meta.rng,
        adam: meta.adam,
        data,
    };
    Ok((learner, st))
}
