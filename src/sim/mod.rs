//! A simulation: rod + actuation + damping + boundary condition + time stepping + recording.
//!
//! Files: this one (the `Simulation` and its set-up), `step.rs` (`step` and `run`, their CPU
//! dispatch and kernels), `record.rs` (samples of a run), `blowup.rs` (the blow-up check).
#![warn(missing_docs)]

mod blowup;
mod record;
mod step;
#[cfg(test)]
mod tests;

pub use record::{Recorder, RodSample, Sample};

use crate::actuation::Actuation;
use crate::boundary::OneEndFixed;
use crate::config::Config;
use crate::contact::Obstacle;
use crate::damping::AnalyticalLinearDamper;
use crate::error::ConfigError;
use crate::forcing::{Footprint, Forcing, Gravity};
use crate::rod::Rod;
use crate::vec3::V3;
use std::sync::Arc;

/// The simulated robot. `step` performs one PyElastica position-Verlet step without allocating
/// (recording, when on, appends to preallocated-on-growth vectors every `every` steps).
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The rod's state.
    pub rod: Rod,
    /// The actuators.
    pub actuation: Actuation,
    damper: AnalyticalLinearDamper,
    boundary: OneEndFixed,
    /// Time step (s).
    pub dt: f64,
    /// Simulated time (s), advanced by dt/2 twice per step as PyElastica does.
    pub time: f64,
    /// Steps completed.
    pub steps: u64,
    /// Simulation steps per control step.
    pub steps_per_control: u64,
    /// Loads added every step before the actuation, in order ([`Self::add_forcing`]).
    forcing: Vec<Arc<dyn Forcing>>,
    /// Rigid obstacles, applied every step after the forcing and before the actuation
    /// ([`Self::add_obstacle`], [`crate::contact`]).
    obstacles: Vec<Obstacle>,
    /// Some forcing writes beyond the tip ([`Footprint::Anywhere`]): `run` then zeroes every load.
    loads_anywhere: bool,
    /// An obstacle was not pruned this step, so it may have written node forces: `run` then
    /// zeroes the forces (contact never writes torques).
    contact_wrote: bool,
    /// Steps with some obstacle touched since the last [`Self::take_contact_steps`].
    contact_steps: u64,
    base: V3,
    blowup_radius: f64,
    /// Samples of the run, when on ([`Self::record`]).
    pub recorder: Option<Recorder>,
}

/// The arithmetic this build's kernels use: "fma" (the default: fused multiply-adds and a few
/// shorter formulas, see [`crate::lanes`]; validated against PyElastica to the 1e-8 m gate) or
/// "pyelastica" (the crate feature `pyelastica-bits`: a multiply and an add, each rounded, in
/// PyElastica's order, so `Simulation::step` follows PyElastica to round-off, ~1e-14 m).
pub const ARITHMETIC: &str = if cfg!(feature = "pyelastica-bits") { "pyelastica" } else { "fma" };

/// The instruction set [`Simulation::step`] and the PPO networks use: "avx512", "avx2" or
/// "scalar"; this CPU's best unless the environment variable `SOFTROD_ISA` names another (the
/// same bits on each: tested).
pub fn simd_path() -> &'static str {
    crate::lanes::isa().name()
}

#[cfg(target_arch = "x86_64")]
#[doc(hidden)]
pub mod pass_costs;

pub use crate::error::BLOWUP_LENGTHS;

impl Simulation {
    /// Builds the simulation a config describes (validated first).
    pub fn new(cfg: &Config) -> Result<Self, ConfigError> {
        cfg.validate()?;
        crate::lanes::Isa::from_env()?;
        let rod = Rod::straight(&cfg.rod)?;
        let dt = cfg.dt();
        let actuation = Actuation::new(&cfg.actuation.layout()?, cfg.actuation.rate_per_step, cfg.actuation.max_force)?;
        let damper = AnalyticalLinearDamper::new(&rod, cfg.damping.constant, dt);
        let boundary = OneEndFixed::new(&rod);
        let mut forcing: Vec<Arc<dyn Forcing>> = Vec::new();
        if let Some(g) = cfg.forcing.gravity {
            forcing.push(Arc::new(Gravity::new(g)?));
        }
        let obstacles = crate::contact::config::build_all(&cfg.obstacles, &rod)?;
        Ok(Self {
            loads_anywhere: forcing.iter().any(|f| f.footprint() == Footprint::Anywhere),
            contact_wrote: false,
            contact_steps: 0,
            forcing,
            obstacles,
            base: rod.position.get(0),
            blowup_radius: BLOWUP_LENGTHS * cfg.rod.length,
            rod,
            actuation,
            damper,
            boundary,
            dt,
            time: 0.0,
            steps: 0,
            steps_per_control: cfg.actuation.steps_per_control,
            recorder: None,
        })
    }

    /// Adds a load applied every step from now on, after those added before it and before the
    /// actuation (PyElastica's `add_forcing_to(rod).using(...)`); see [`crate::forcing`].
    pub fn add_forcing(&mut self, forcing: impl Forcing + 'static) -> &mut Self {
        self.loads_anywhere |= forcing.footprint() == Footprint::Anywhere;
        self.forcing.push(Arc::new(forcing));
        self
    }

    /// Removes every load added so far (the config's gravity too); the actuation and the
    /// obstacles stay.
    pub fn clear_forcing(&mut self) {
        self.forcing.clear();
        self.loads_anywhere = false;
    }

    /// Adds a rigid obstacle, touched from the next step on (after the forcing, before the
    /// actuation, in the order added); see [`crate::contact`].
    pub fn add_obstacle(&mut self, obstacle: Obstacle) -> &mut Self {
        self.obstacles.push(obstacle);
        self
    }

    /// The obstacles, each with the report of the last step's contact.
    pub fn obstacles(&self) -> &[Obstacle] {
        &self.obstacles
    }

    /// The obstacles, to drive their motion ([`Obstacle::set_motion`]).
    pub fn obstacles_mut(&mut self) -> &mut [Obstacle] {
        &mut self.obstacles
    }

    /// Removes every obstacle.
    pub fn clear_obstacles(&mut self) {
        self.obstacles.clear();
    }

    /// The steps with some obstacle touched since the last call (and starts a new count).
    pub fn take_contact_steps(&mut self) -> u64 {
        std::mem::take(&mut self.contact_steps)
    }

    /// The loads added to this simulation, in the order they act.
    pub fn forcing(&self) -> &[Arc<dyn Forcing>] {
        &self.forcing
    }

    /// Turns recording on (every `every` steps; with `all_nodes`, all node positions too).
    pub fn record(&mut self, every: u64, all_nodes: bool) {
        self.recorder = Some(Recorder::new(every, all_nodes));
    }

    /// Holds the commands `u` for one control step (`steps_per_control` simulation steps).
    pub fn control_step(&mut self, u: &[i8]) -> Result<(), crate::Error> {
        self.actuation.set_commands(u)?;
        self.run(self.steps_per_control)?;
        Ok(())
    }

    /// The force one control step of ramping changes an actuator by (N): the rate per step times
    /// the steps of a control step (the lattice step, 0.01 N in the thesis).
    pub fn force_step_per_control(&self) -> f64 {
        self.actuation.rate * self.steps_per_control as f64
    }

    /// Tip position (global).
    pub fn tip(&self) -> V3 {
        self.rod.tip()
    }

    /// The last node's acceleration from the last step (global).
    pub fn tip_acceleration(&self) -> V3 {
        self.rod.acceleration.get(self.rod.n)
    }
}
