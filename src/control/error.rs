//! Errors of the controllers and their data files.

use crate::env::StepError;
use crate::error::ConfigError;
use std::fmt;

#[derive(Debug)]
pub enum ControlError {
    Config(ConfigError),
    Step(StepError),
    /// A bad argument (plan length, empty data set, malformed file ...).
    Input(String),
    /// smartcore refused to fit or predict.
    Model(String),
    Io(std::io::Error),
}

impl fmt::Display for ControlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Self::Config(e) => write!(f, "config: {e}"),
            Self::Step(e) => write!(f, "env step: {e}"),
            Self::Input(s) => write!(f, "input: {s}"),
            Self::Model(s) => write!(f, "model: {s}"),
            Self::Io(e) => write!(f, "io: {e}"),
        }
    }
}

impl std::error::Error for ControlError {}

impl From<ConfigError> for ControlError {
    fn from(e: ConfigError) -> Self {
        Self::Config(e)
    }
}
impl From<StepError> for ControlError {
    fn from(e: StepError) -> Self {
        Self::Step(e)
    }
}
impl From<std::io::Error> for ControlError {
    fn from(e: std::io::Error) -> Self {
        Self::Io(e)
    }
}
/// The same variant (and message) as the lattice's.
impl From<crate::lattice::LatticeError> for ControlError {
    fn from(e: crate::lattice::LatticeError) -> Self {
        match e {
            crate::lattice::LatticeError::Config(e) => Self::Config(e),
            crate::lattice::LatticeError::Input(s) => Self::Input(s),
            crate::lattice::LatticeError::Io(e) => Self::Io(e),
        }
    }
}
#[cfg(feature = "baselines")]
impl From<smartcore::error::Failed> for ControlError {
    fn from(e: smartcore::error::Failed) -> Self {
        Self::Model(e.to_string())
    }
}
impl From<crate::episode::EpisodeError> for ControlError {
    fn from(e: crate::episode::EpisodeError) -> Self {
        match e {
            crate::episode::EpisodeError::Step { error, .. } => Self::Step(error),
            crate::episode::EpisodeError::Observer(e) => Self::Input(e.to_string()),
        }
    }
}
