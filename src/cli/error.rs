//! The one error type of the command line: every command's failure, printed after `error: `.

/// A command's failure: what `error: ` prints.
#[derive(Debug)]
pub(crate) struct CliError(String);

pub(crate) type CliResult = Result<(), CliError>;

impl std::fmt::Display for CliError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl From<String> for CliError {
    fn from(s: String) -> Self {
        Self(s)
    }
}

impl From<&str> for CliError {
    fn from(s: &str) -> Self {
        Self(s.to_string())
    }
}

impl From<softrod::Error> for CliError {
    fn from(e: softrod::Error) -> Self {
        Self(e.to_string())
    }
}

impl From<softrod::ConfigError> for CliError {
    fn from(e: softrod::ConfigError) -> Self {
        Self(softrod::Error::from(e).to_string())
    }
}
