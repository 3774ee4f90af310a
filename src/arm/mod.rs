//! The Elastica RL benchmark's soft arm (Naughton et al., "Elastica: A compliant mechanics
//! environment for soft robotic control", RA-L 2021): a clamped Cosserat rod bent and twisted
//! by spline muscle torques, and its control cases as environments, with the numbers of the
//! benchmark's Gymnasium port (gym-softrobot 0.3.0) so each step can be checked against it
//! (docs/elastica_benchmark.md says where the port and the original repository differ).
//!
//! Files: [`spline`] (not-a-knot cubic spline), [`muscle`] (the torque field, a
//! [`crate::forcing::Forcing`]), [`config`] (the arm), [`target`] (the moving target), [`env`]
//! (the cases); [`original`] is cases 1-3 as the benchmark's own code ran them (the MDPs
//! of the paper's released curves), with case 1's target in [`bouncing_target`].

pub mod bouncing_target;
pub mod config;
pub mod env;
pub mod muscle;
pub mod original;
pub mod spline;
pub mod target;

pub use config::ArmConfig;
pub use env::{random_cylinder, structured_cylinders, ArmEnv, ArmStep, ArmTask, Cylinder};
pub use bouncing_target::BouncingTarget;
pub use muscle::{MuscleAxis, MuscleTorques};
pub use original::{original_case3_cylinders, NestCylinder, OriginalCase, OriginalConfig, OriginalEnv, OriginalStep};
pub use target::TrackingPath;
