//! Why a step was refused (the state is then unchanged).

use super::spaces::ActionError;
use std::fmt;

#[derive(Clone, Debug, PartialEq, Eq)]
/// Why [`crate::env::Env::step`] refused to step.
pub enum StepError {
    /// The action is not in the action space.
    Action(ActionError),
    /// Stepping an episode that has ended, or before the first `reset`.
    NeedsReset,
}

impl fmt::Display for StepError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            StepError::Action(e) => write!(f, "{e}"),
            StepError::NeedsReset => write!(f, "call reset() first: the episode has ended or has not started"),
        }
    }
}

impl std::error::Error for StepError {}

impl From<ActionError> for StepError {
    fn from(e: ActionError) -> Self {
        StepError::Action(e)
    }
}
