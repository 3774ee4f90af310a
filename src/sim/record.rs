//! Samples of a run: the tip every `every` steps, optionally every node, optionally the whole
//! rod (for `crate::recording`), taken without changing the run.

use super::Simulation;
use crate::actuation::MAX_ACTUATORS;
use crate::rod::Rod;
use crate::vec3::V3;
use serde::{Deserialize, Serialize};

/// One recorded sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Steps completed.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Tip position (m).
    pub tip_position: V3,
    /// Tip velocity (m/s).
    pub tip_velocity: V3,
    /// Actuator forces during the last step (first `count` entries used).
    pub forces: [f64; MAX_ACTUATORS],
}

/// The whole rod at one step (for [`crate::recording`]): full-step node positions and directors,
/// the radii (from the element lengths of the step's load computation), the actuator forces.
/// Also the rod part of every [`crate::recording::Frame`].
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct RodSample {
    /// Steps completed.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Node positions (m).
    pub positions: Vec<V3>,
    /// Row-major director matrices (rows d1, d2, d3).
    pub directors: Vec<[f64; 9]>,
    /// Element radii (m).
    pub radii: Vec<f64>,
    /// Actuator forces (N).
    pub forces: Vec<f64>,
    /// The obstacles at this step, in samples taken inside a run (a recording frame writes them
    /// beside the rod: not part of the rod's JSON).
    #[serde(skip)]
    pub obstacles: Vec<crate::contact::ObstacleSample>,
}

/// Records a sample every `every` steps, optionally all node positions, and optionally the
/// whole rod every `rod_every` steps.
#[derive(Clone, Debug)]
pub struct Recorder {
    /// Steps between tip samples.
    pub every: u64,
    /// The tip samples.
    pub samples: Vec<Sample>,
    /// When set, the node positions of each sample, `n + 1` per sample, concatenated.
    pub nodes: Option<Vec<V3>>,
    /// Steps between whole-rod samples; 0: none.
    pub rod_every: u64,
    /// The whole-rod samples.
    pub rod: Vec<RodSample>,
}

impl Recorder {
    /// Samples every `every` steps (with `all_nodes`, every node's position too).
    pub fn new(every: u64, all_nodes: bool) -> Self {
        Self { every: every.max(1), samples: Vec::new(), nodes: all_nodes.then(Vec::new), rod_every: 0, rod: Vec::new() }
    }

    /// Also samples the whole rod every `rod_every` steps (0: never).
    pub fn with_rod(mut self, rod_every: u64) -> Self {
        self.rod_every = rod_every;
        self
    }

    /// Whether step `s` is sampled (tip or whole rod).
    pub(super) fn due(&self, s: u64) -> bool {
        s % self.every == 0 || (self.rod_every > 0 && s % self.rod_every == 0)
    }
}

impl Simulation {
    /// Appends the state to the recorder (if any) as sample `step` at `time`, with the node
    /// positions drifted by `h`: x + h v (`h` = 0: the positions as they are).
    pub(super) fn record_sample(&mut self, step: u64, time: f64, h: f64) {
        let rod = &self.rod;
        if let Some(rec) = &mut self.recorder {
            if step % rec.every == 0 {
                let mut forces = [0.0; MAX_ACTUATORS];
                forces[..self.actuation.count()].copy_from_slice(self.actuation.forces());
                rec.samples.push(Sample { step, time, tip_position: drifted(rod, rod.n, h), tip_velocity: rod.tip_velocity(), forces });
                if let Some(nodes) = &mut rec.nodes {
                    nodes.extend((0..rod.n_nodes()).map(|j| drifted(rod, j, h)));
                }
            }
            if rec.rod_every > 0 && step % rec.rod_every == 0 {
                let mut s = RodSample::default();
                s.fill(rod, self.actuation.forces(), step, time, h);
                s.obstacles.extend(self.obstacles.iter().map(|o| crate::contact::ObstacleSample::of(o, rod)));
                rec.rod.push(s);
            }
        }
    }
}

/// Node `j`'s position drifted by `h`: x + h v (`h` = 0: as it is).
fn drifted(rod: &Rod, j: usize, h: f64) -> V3 {
    let x = rod.position.get(j);
    if h == 0.0 {
        return x;
    }
    let v = rod.velocity.get(j);
    [x[0] + h * v[0], x[1] + h * v[1], x[2] + h * v[2]]
}

impl RodSample {
    /// Overwrites `self` with `rod`'s state drifted by `h` (x + h v, Q <- exp(-h [omega]x) Q: the
    /// full step's state seen from a half step; `h` = 0: the state as it is) and `forces`,
    /// reusing the buffers.
    pub(crate) fn fill(&mut self, rod: &Rod, forces: &[f64], step: u64, time: f64, h: f64) {
        self.step = step;
        self.time = time;
        self.positions.clear();
        self.positions.extend((0..rod.n_nodes()).map(|j| drifted(rod, j, h)));
        self.directors.clear();
        self.directors.extend((0..rod.n).map(|k| {
            let q = rod.director_of(k);
            let q = if h == 0.0 { q } else { crate::vec3::matmul(&crate::so3::exp_neg_skew(crate::vec3::scale(rod.omega.get(k), h)), &q) };
            [q[0][0], q[0][1], q[0][2], q[1][0], q[1][1], q[1][2], q[2][0], q[2][1], q[2][2]]
        }));
        self.radii.clear();
        self.radii.extend((0..rod.n).map(|k| rod.radius(k)));
        self.forces.clear();
        self.forces.extend_from_slice(forces);
    }
}
