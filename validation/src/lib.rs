//! Shared helpers of the validation suite.
