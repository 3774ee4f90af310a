//! Errors of the RL toolkit: each names what was wrong and, for files, where.

use std::fmt;

#[derive(Debug)]
pub enum RlError {
    /// A hyperparameter outside its allowed range: field, value, what is allowed.
    Config {
        field: String,
        value: String,
        allowed: String,
    },
    /// The environment failed or was misused.
    Env(String),
    /// A checkpoint file could not be used: path and reason.
    Checkpoint {
        path: String,
        reason: String,
    },
    /// The checkpoint (or policy) does not fit the environment or config it is used with.
    Mismatch(String),
    Io {
        path: String,
        message: String,
    },
    /// The simulator or its config refused (config error, YAML error, ...).
    Softrod(crate::Error),
    /// Training produced a non-finite value: the update, the quantity, and where the last finite
    /// state was saved.
    NonFinite { update: u64, quantity: String, kept: String },
}

impl RlError {
    pub fn config(field: &str, value: impl fmt::Display, allowed: &str) -> Self {
        RlError::Config { field: field.into(), value: value.to_string(), allowed: allowed.into() }
    }

    pub fn checkpoint(path: &std::path::Path, reason: impl Into<String>) -> Self {
        RlError::Checkpoint { path: path.display().to_string(), reason: reason.into() }
    }

    pub fn io(path: &std::path::Path, e: impl fmt::Display) -> Self {
        RlError::Io { path: path.display().to_string(), message: e.to_string() }
    }
}

impl fmt::Display for RlError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            RlError::Config { field, value, allowed } => {
                // A bare name is a `ppo:` field; a dotted one names its section itself.
                let prefix = if field.contains('.') { "" } else { "ppo." };
                write!(f, "invalid `{prefix}{field}` = {value}: allowed {allowed}")
            }
            RlError::Env(m) => write!(f, "environment: {m}"),
            RlError::Checkpoint { path, reason } => write!(f, "checkpoint {path}: {reason}"),
            RlError::Mismatch(m) => write!(f, "mismatch: {m}"),
            RlError::Io { path, message } => write!(f, "{path}: {message}"),
            RlError::Softrod(e) => write!(f, "{e}"),
            RlError::NonFinite { update, quantity, kept } => {
                write!(f, "training diverged at update {update}: {quantity} is not finite (a learning rate or clip range too large?); {kept}")
            }
        }
    }
}

impl std::error::Error for RlError {}

impl From<crate::Error> for RlError {
    fn from(e: crate::Error) -> Self {
        RlError::Softrod(e)
    }
}

impl From<crate::ConfigError> for RlError {
    fn from(e: crate::ConfigError) -> Self {
        RlError::Softrod(crate::Error::Config(e))
    }
}

impl From<crate::env::StepError> for RlError {
    fn from(e: crate::env::StepError) -> Self {
        RlError::Env(e.to_string())
    }
}

impl From<crate::episode::EpisodeError> for RlError {
    fn from(e: crate::episode::EpisodeError) -> Self {
        match e {
            crate::episode::EpisodeError::Step { error, .. } => Self::from(error),
            crate::episode::EpisodeError::Observer(e) => RlError::Softrod(e),
        }
    }
}
