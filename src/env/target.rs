//! Targets: fixed, or drawn at reset from a pool of reachable tip positions.
//!
//! Method of the pool: point i is the tip at the end of one episode played open loop from the
//! initial state, in which actuator j is raised (action 1) for the first k_j control steps and
//! then held (action 0), with k_j ~ U{0, ..., max_ramp_steps} drawn from
//! `SplitMix64::stream(pool_seed, i)`. So every point is exactly reachable by an action sequence
//! of the MDP, at the episode's last step (for k_j <= 20 the tip has then been held >= 6.7 s and is
//! close to settled). The default max_ramp_steps = 20 (forces up to 0.2 N) covers the thesis'
//! targets: its fixed target [0.0592, 0, 0.0783] m is 0.02 mm from the point
//! k = (0, 0, 20, 0), [0.059196, 0, 0.078317] m.
//!
//! Cost: a point costs one episode of simulation (about 0.2 s for the thesis rod), computed the
//! first time it is drawn and cached (a `OnceLock` per point). Its value depends only on
//! (config, pool_seed, i), never on which environment or thread computed it, so a pool shared by
//! the environments of a [`super::VecEnv`] stays deterministic. A reset draws i uniformly from
//! 0..pool_size with the environment's seeded generator.

use super::rng::SplitMix64;
use crate::actuation::MAX_ACTUATORS;
use crate::sim::Simulation;
use crate::vec3::V3;
use std::sync::{Arc, OnceLock};

/// A lazily computed pool of reachable targets.
#[derive(Debug)]
pub struct TargetPool {
    /// The initial state every point is reached from.
    initial: Simulation,
    episode_steps: u64,
    max_ramp_steps: u64,
    seed: u64,
    points: Vec<OnceLock<V3>>,
}

impl TargetPool {
    /// A pool of `size` points reached from `initial` in `episode_steps` control steps.
    pub fn new(initial: &Simulation, size: usize, episode_steps: u64, max_ramp_steps: u64, seed: u64) -> Self {
        Self {
            initial: initial.clone(),
            episode_steps,
            max_ramp_steps,
            seed,
            points: (0..size).map(|_| OnceLock::new()).collect(),
        }
    }

    pub fn len(&self) -> usize {
        self.points.len()
    }

    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// k_j, the control steps actuator j is raised for to reach point i (first `count` used).
    pub fn ramp_steps(&self, i: usize) -> [u64; MAX_ACTUATORS] {
        let mut rng = SplitMix64::stream(self.seed, i as u64);
        let mut k = [0; MAX_ACTUATORS];
        for kj in k.iter_mut().take(self.initial.actuation.count()) {
            *kj = rng.below(self.max_ramp_steps + 1);
        }
        k
    }

    /// Point i (computed on first use).
    pub fn point(&self, i: usize) -> V3 {
        *self.points[i].get_or_init(|| self.compute(i))
    }

    /// Plays the ramp plan of point i. An unstable configuration blows up here too: the point is
    /// then the initial tip, and the episode itself will report the blow-up.
    fn compute(&self, i: usize) -> V3 {
        let k = self.ramp_steps(i);
        let count = self.initial.actuation.count();
        let mut sim = self.initial.clone();
        let mut u = [0i8; MAX_ACTUATORS];
        for step in 0..self.episode_steps {
            for j in 0..count {
                u[j] = i8::from(step < k[j]);
            }
            let ok = sim.actuation.set_commands(&u[..count]).is_ok() && sim.run(sim.steps_per_control).is_ok();
            if !ok {
                return self.initial.tip();
            }
        }
        sim.tip()
    }
}

/// Where an environment's targets come from.
#[derive(Clone, Debug)]
pub enum TargetSource {
    Fixed(V3),
    /// Shared by the environments of a vectorised environment.
    Sampled(Arc<TargetPool>),
}

impl TargetSource {
    /// The target of a new episode (draws from `rng` only when sampled).
    pub fn draw(&self, rng: &mut SplitMix64) -> V3 {
        match self {
            TargetSource::Fixed(p) => *p,
            TargetSource::Sampled(pool) => pool.point(rng.below(pool.len() as u64) as usize),
        }
    }
}
