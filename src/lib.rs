//! # softrod
//!
//! A discrete Cosserat rod simulator for pneumatic soft continuum robots that reproduces
//! PyElastica 0.3.3's model step for step, with the four-actuator tip actuation of the
//! University of Twente thesis "Model-Free Reinforcement Learning Control of a Pneumatic-Driven
//! Soft Continuum Robot".
//!
//! ```
//! use softrod::{Config, Simulation};
//! let mut sim = Simulation::new(&Config::thesis()).unwrap();
//! sim.control_step(&[0, 0, 1, 0]).unwrap(); // raise F3 for 1000 steps: F3 = 0.01 N
//! sim.run(100).unwrap();                    // hold
//! assert!(sim.tip()[0] > 0.0);              // F3 bends the tip toward +x
//! ```
//!
//! Map: [`rod`] (state, geometry, strains, internal loads, energy), [`so3`] (rotation maps),
//! [`calculus`] (grid operators), [`integrator`] (position Verlet), [`boundary`], [`damping`],
//! [`actuation`], [`forcing`] (gravity and other loads), [`sim`] (the time loop), [`config`] (YAML), [`io`] (CSV files),
//! [`lattice`] (the force lattice: lattice vectors, the tip table, the goal encoder, the held-out
//! sets, the expert), [`env`] (the thesis MDP as an RL environment, single and vectorised),
//! [`rl`] (PPO), [`control`] (non-learning baselines).
//!
//! Arithmetic ([`sim::ARITHMETIC`]): by default the kernels use fused multiply-adds (`src/lanes/`),
//! ~20 % faster where the floating-point ports are the bottleneck, validated against PyElastica
//! to the same gates. Feature `pyelastica-bits` computes every product and sum as PyElastica
//! does, each rounded, so the step-by-step sequence follows PyElastica to round-off.
//!
//! Determinism: the same config and seed give the same bits on every thread count, instruction
//! set and CPU. The kernels of every lane width do the same operations in the same order, and a
//! lane's result never depends on its neighbours; the networks' matrix products sum in one fixed
//! order of fused multiply-adds (`lanes::gemm`); every sin, cos, acos, atan2, exp, log and tanh
//! is CORE-MATH's correctly rounded one (`math`), never the platform's libm, so nothing depends
//! on the CPU's vendor or the libm's version. `SOFTROD_ISA=scalar`, `avx2` or `avx512` forces
//! the instruction set, to test each path on one machine.

pub mod actuation;
pub mod arm;
pub mod autoreset;
pub mod boundary;
pub mod calculus;
pub mod config;
pub mod contact;
pub mod control;
pub mod damping;
pub mod dissipation;
pub mod env;
pub mod episode;
pub mod error;
pub mod forcing;
pub mod integrator;
pub mod io;
pub mod lattice;
pub(crate) mod lanes;
pub(crate) mod math;
pub mod progress;
pub mod recording;
pub mod report;
pub mod rl;
pub mod rng;
pub mod rod;
pub mod sim;
pub mod so3;
mod soa;
pub mod vec3;
pub mod visual;

pub use actuation::{ActuatorLayout, Actuation};
pub use config::Config;
pub use env::{Env, EnvConfig, Info, Observation, StepResult, VecEnv};
pub use error::{BlowUp, BlowUpReason, ConfigError, Error};
pub use rod::{Rod, RodParams};
pub use sim::Simulation;
pub use soa::{AlignedVec, Frames, Vectors};
