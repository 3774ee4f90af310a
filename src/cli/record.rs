//! `--record` of `rollout` and `eval`: the whole rod, every few control steps, as a recording.

use super::error::CliError;
use softrod::Error;

/// Recording the whole rod from `rollout` and `eval`.
#[derive(clap::Args)]
pub(crate) struct RecordArgs {
    /// Record the whole rod (nodes, directors, radii, forces, target) to this JSON Lines file, for
    /// `softrod animate` / `softrod view` (docs/visualisation.md).
    #[arg(long)]
    pub(crate) record: Option<String>,
    /// Control steps between two recorded frames (the last step is always recorded).
    #[arg(long, default_value_t = 1, requires = "record")]
    pub(crate) record_every: u64,
}

impl RecordArgs {
    /// An observer that records the env after the reset and every step. The recording is written
    /// beside its path and moved into place by [`EnvRecording::finish`] (a failed run leaves
    /// whatever was there); `inputs` are refused as the recording's path.
    pub(crate) fn observer(&self, source: &'static str, inputs: &[&str]) -> Result<Option<EnvRecording>, CliError> {
        let Some(path) = &self.record else { return Ok(None) };
        // Bounded so that the header's interval in simulation steps (x steps_per_control) cannot wrap.
        if !(1..=1_000_000).contains(&self.record_every) {
            return Err(softrod::ConfigError::new("--record-every", self.record_every, "an integer in 1..=1000000 (control steps)").to_string().into());
        }
        let file = softrod::io::Output::create(path, inputs).map_err(|e| format!("--record {e}"))?;
        Ok(Some(EnvRecording { path: path.clone(), rec: softrod::recording::EnvRecorder::new(file, source, self.record_every) }))
    }
}

/// A recording being written from an env.
pub(crate) struct EnvRecording {
    path: String,
    rec: softrod::recording::EnvRecorder<softrod::io::Output>,
}

impl EnvRecording {
    pub(crate) fn observe(&mut self, env: &softrod::Env) -> Result<(), Error> {
        self.rec.observe(env).map_err(|e| match e {
            Error::Io { message, .. } => Error::Io { path: self.path.clone(), message },
            other => other,
        })
    }

    pub(crate) fn finish(self) -> Result<(), CliError> {
        let frames = self.rec.frames();
        self.rec.finish().and_then(|o| o.commit()).map_err(|e| format!("{}: {e}", self.path))?;
        eprintln!("recorded {frames} frames to {} (softrod animate / softrod view)", self.path);
        Ok(())
    }
}
