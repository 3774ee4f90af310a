//! Reusable report pieces: PNG figures ([`plot`]) and markdown tables ([`table`]); the layout
//! of a training run kept in `report/` ([`compact`]).
//!
//! Generic on purpose (the validation report and the thesis-reproduction example both use it):
//! a [`plot::Figure`] is a title, two axis labels, linear or log axes and a list of
//! [`plot::Series`] drawn as lines, markers or both; a [`table::Table`] is a header row and
//! string cells. Figures need no system libraries: text is drawn with the DejaVu Sans font
//! embedded by the `dejavu` crate, registered with plotters on first use.

pub mod compact;
#[cfg(feature = "figures")]
pub mod plot;
pub mod sections;
pub mod table;

#[cfg(feature = "figures")]
pub use plot::{Figure, Mark, Scale, Series};
pub use table::{Align, Table};

/// A figure could not be drawn or written.
#[derive(Debug, Clone, PartialEq)]
pub struct ReportError {
    pub message: String,
}

impl std::fmt::Display for ReportError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "report: {}", self.message)
    }
}

impl std::error::Error for ReportError {}

impl ReportError {
    pub(crate) fn new(m: impl std::fmt::Display) -> Self {
        Self { message: m.to_string() }
    }
}
