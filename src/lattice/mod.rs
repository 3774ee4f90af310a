//! The force lattice of the thesis MDP.
//!
//! From rest, a control step of increase adds 0.01 N, so every force the robot reaches is
//! F_i = 0.01 k_i N for a lattice vector k = (k1, k2, k3, k4). The tip depends on the four forces
//! only through three numbers (the two bending moments and the axial sum), so each vector has a
//! class (dx, dy, c) and a canonical form under this 4 -> 3 force map ([`vector`]).
//!
//! - [`vector`]: the lattice vector, its class and canonical form, the ramp plan that reaches it.
//! - [`table`]: lattice tips and their CSV files.

pub mod table;
pub mod vector;

pub use table::LatticeTip;
pub use vector::{balanced, canonical, canonical_coords, from_coords, Ramps, K_MAX, STEP_N};
