//! Seeing the robot move: a recording ([`crate::recording`]) drawn as an animated GIF or a PNG
//! frame ([`animate`], `softrod animate`) and as a self-contained 3-D HTML viewer ([`viewer`],
//! `softrod view`). See docs/visualisation.md.
#![warn(missing_docs)]

#[cfg(feature = "figures")]
pub mod animate;
pub mod viewer;

#[cfg(feature = "figures")]
pub use animate::{animate_gif, frame_png, AnimateOptions};
pub use viewer::{open_in_browser, write_viewer};

/// A drawing could not be made or written, or an option is out of range.
#[derive(Clone, Debug, PartialEq)]
pub struct VisualError {
    /// What went wrong, naming the option or file.
    pub message: String,
}

impl From<crate::error::Error> for VisualError {
    fn from(e: crate::error::Error) -> Self {
        Self::new(e.to_string())
    }
}

impl VisualError {
    pub(crate) fn new(m: impl std::fmt::Display) -> Self {
        Self { message: m.to_string() }
    }

    #[cfg_attr(not(feature = "figures"), allow(dead_code))]
    pub(crate) fn draw(e: impl std::fmt::Display) -> Self {
        Self::new(format!("drawing: {e}"))
    }

    #[cfg_attr(not(feature = "figures"), allow(dead_code))]
    pub(crate) fn option(field: &str, value: impl std::fmt::Display, allowed: impl std::fmt::Display) -> Self {
        Self::new(format!("{field} = {value}: allowed {allowed}"))
    }
}

impl std::fmt::Display for VisualError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.message)
    }
}

impl std::error::Error for VisualError {}
