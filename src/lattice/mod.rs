//! The force lattice of the thesis MDP.
//!
//! From rest, a control step of increase adds 0.01 N, so every force the robot reaches is
//! F_i = 0.01 k_i N for a lattice vector k = (k1, k2, k3, k4). The tip depends on the four forces
//! only through three numbers (the two bending moments and the axial sum), so each vector has a
//! class (dx, dy, c) and a canonical form under this 4 -> 3 force map ([`vector`]).
//!
//! Layering: below `env` (its goal observation uses the encoder, its sampled targets the
//! held-out classes) and `control`; it uses only `sim`, `config` and the numbers under them.
//!
//! - [`vector`]: the lattice vector, its class and canonical form, the ramp plan that reaches it.
//! - [`table`]: the lattice table (`data/lattice_tips.csv`), the tip of every class's ramp plan.
//! - [`heldout`]: the held-out targets and paths, whose classes nothing is fitted on.
//! - [`encoder`]: the goal encoder, target -> lattice vector, fitted on the table.
//! - [`expert`]: the controller that holds a target's lattice vector (the imitation's teacher).
//! - [`lead`]: the velocity feed-forward that aims the encoder ahead of a moving target.
//! - [`nudge`]: the nudge expert, the encoder's plan corrected late in the episode by one lattice
//!   step at the time a lookahead with the simulator picks.
//! - [`local_fit`]: the weighted affine least-squares fit of the encoder and the local-linear
//!   baseline, and its small dense solver.

pub mod encoder;
pub mod expert;
pub mod heldout;
pub mod lead;
pub mod local_fit;
pub mod nudge;
pub mod table;
pub mod vector;

use crate::error::ConfigError;
use std::fmt;

pub use encoder::GoalEncoder;
pub use lead::{lead_target, LeadAim};
pub use table::LatticeTip;
pub use vector::{balanced, canonical, canonical_coords, from_coords, Ramps, K_MAX, STEP_N};

/// Errors of the lattice's data files and of the episodes that make them.
#[derive(Debug)]
pub enum LatticeError {
    /// The config does not build a simulation.
    Config(ConfigError),
    /// A malformed file, or a ramp episode that failed.
    Input(String),
    Io(std::io::Error),
}

impl fmt::Display for LatticeError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Config(e) => write!(f, "config: {e}"),
            Self::Input(s) => write!(f, "input: {s}"),
            Self::Io(e) => write!(f, "io: {e}"),
        }
    }
}

impl std::error::Error for LatticeError {}

impl From<ConfigError> for LatticeError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}

impl From<std::io::Error> for LatticeError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}
