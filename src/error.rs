//! Errors. Every user-facing failure names what was wrong and where; nothing panics on user input.

use std::fmt;

/// Blow-up bound: a node farther than this many rod lengths from the base.
pub const BLOWUP_LENGTHS: f64 = 10.0;

/// A configuration value outside its allowed range.
#[derive(Clone, Debug, PartialEq)]
pub struct ConfigError {
    /// Dotted path of the field, e.g. `rod.n_elements`.
    pub field: String,
    /// The offending value, as text.
    pub value: String,
    /// What is allowed, e.g. `an integer in 2..=10000`.
    pub allowed: String,
}

impl ConfigError {
    pub fn new(field: impl Into<String>, value: impl fmt::Display, allowed: impl Into<String>) -> Self {
        Self { field: field.into(), value: cut(compact_numbers(&value.to_string())), allowed: allowed.into() }
    }
}

/// `text` with the long numbers Rust prints for large or tiny f64 values written in scientific
/// notation (the f64 1e300 prints as 301 digits, which no message should quote): an integer of
/// more than 40 digits (longer than any u128) or a decimal of more than 24 characters. A dot
/// ends a number unless a digit follows it (`1234.csv` keeps its name).
pub fn compact_numbers(text: &str) -> String {
    let mut out = String::with_capacity(text.len());
    let mut rest = text;
    while let Some(start) = rest.find(|c: char| c.is_ascii_digit()) {
        out.push_str(&rest[..start]);
        let tail = &rest[start..];
        let b = tail.as_bytes();
        let mut len = 0;
        let mut dot = false;
        while len < b.len() && (b[len].is_ascii_digit() || (b[len] == b'.' && !dot && b.get(len + 1).is_some_and(u8::is_ascii_digit))) {
            dot |= b[len] == b'.';
            len += 1;
        }
        let number = &tail[..len];
        let long = if dot { len > 24 } else { len > 40 };
        match number.parse::<f64>() {
            Ok(x) if long => out.push_str(&format!("{x:e}")),
            _ => out.push_str(number),
        }
        rest = &tail[len..];
    }
    out.push_str(rest);
    out
}

/// A time in s for messages: fixed-point while readable, scientific beyond.
pub fn fmt_seconds(t: f64) -> String {
    if t.abs() < 1e6 {
        format!("{t:.6}")
    } else {
        format!("{t:.3e}")
    }
}

/// Longest value or parser message quoted whole in an error; a longer one is cut, with its size.
pub const MAX_QUOTED: usize = 500;

/// `text`, or its first [`MAX_QUOTED`] characters and its length when longer.
pub fn cut(text: String) -> String {
    if text.chars().count() <= MAX_QUOTED {
        return text;
    }
    let head: String = text.chars().take(MAX_QUOTED).collect();
    format!("{head}... ({} bytes in all)", text.len())
}

impl fmt::Display for ConfigError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "invalid `{}` = {}: allowed {}", self.field, self.value, self.allowed)
    }
}

impl std::error::Error for ConfigError {}

/// Why a simulation was stopped.
#[derive(Clone, Debug, PartialEq)]
pub enum BlowUpReason {
    /// A node position is NaN or infinite.
    NonFinite { node: usize },
    /// A node is farther from the base than the allowed bound.
    Runaway { node: usize, distance: f64, bound: f64 },
}

/// A numerical blow-up, detected at the end of a simulation step.
#[derive(Clone, Debug, PartialEq)]
pub struct BlowUp {
    /// Steps completed (1-based index of the step that blew up).
    pub step: u64,
    /// Simulated time at the end of that step (s).
    pub time: f64,
    pub reason: BlowUpReason,
}

impl fmt::Display for BlowUp {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match &self.reason {
            BlowUpReason::NonFinite { node } => write!(
                f,
                "numerical blow-up at step {} (t = {} s): node {} position is not finite",
                self.step, fmt_seconds(self.time), node
            ),
            BlowUpReason::Runaway { node, distance, bound } => write!(
                f,
                "numerical blow-up at step {} (t = {} s): node {} is {:.3e} m from the base (bound {:.3e} m)",
                self.step, fmt_seconds(self.time), node, distance, bound
            ),
        }
    }
}

impl std::error::Error for BlowUp {}

/// Any error of the library.
#[derive(Debug)]
pub enum Error {
    Config(ConfigError),
    /// The YAML text could not be parsed into a config (unknown field, wrong type, ...).
    Yaml { source: String, message: String },
    Io { path: String, message: String },
    /// A malformed data file: path, 1-based line, message.
    Parse { path: String, line: usize, message: String },
    BlowUp(BlowUp),
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Error::Config(e) => write!(f, "config: {e}"),
            Error::Yaml { source, message } => write!(f, "config {}: {}", cut(source.clone()), cut(message.clone())),
            Error::Io { path, message } => write!(f, "{path}: {message}"),
            Error::Parse { path, line, message } => write!(f, "{path}:{line}: {message}"),
            Error::BlowUp(b) => write!(f, "{b}"),
        }
    }
}

impl std::error::Error for Error {}

impl From<ConfigError> for Error {
    fn from(e: ConfigError) -> Self {
        Error::Config(e)
    }
}

impl From<BlowUp> for Error {
    fn from(e: BlowUp) -> Self {
        Error::BlowUp(e)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn long_numbers_are_compacted_and_nothing_else() {
        assert_eq!(compact_numbers(&format!("= {}: allowed", 1e300)), "= 1e300: allowed");
        assert_eq!(compact_numbers(&format!("t = {} s", 1e-30)), "t = 1e-30 s");
        let seed = u128::MAX.to_string();
        assert_eq!(compact_numbers(&seed), seed, "a u128 keeps its digits");
        for kept in ["run_123456789012345678901234567.csv", "10.0.0.1", "0.001 N", "version 2", "7ed2b66d5d599107"] {
            assert_eq!(compact_numbers(kept), kept);
        }
    }
}
