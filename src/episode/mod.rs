//! One episode, one way: a [`Controller`] (a trained policy, a feedback baseline or an
//! open-loop plan) acts on an [`Env`](crate::env::Env) from reset until the episode ends, and
//! the [`Episode`] record keeps what every consumer reads: the tip, target and tip error after
//! every control step, the actions, rewards and forces, blow-up and contact.
//!
//! The CLI's `eval` and `rollout`, the controllers' reports, training's evaluation and the
//! thesis report all run episodes through [`run`], so a final error, an RMS error or a time to
//! 1 mm means the same thing wherever it is printed.

mod controller;
mod record;
mod run;
pub mod rollout;

pub use controller::{Controller, OpenLoop};
pub use record::{Episode, NEAR};
pub use run::{run, run_observed, EpisodeError, Event};
