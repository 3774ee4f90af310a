//! Helpers the integration modules share.

use std::path::PathBuf;
use std::process::Command;

/// The `softrod` binary of this build, run from the repository root.
pub fn softrod() -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_softrod"));
    c.current_dir(env!("CARGO_MANIFEST_DIR"));
    c
}

/// `name` in this process's scratch folder for `module` (created).
pub fn tmp(module: &str, name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("softrod-{module}-{}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d.join(name)
}
