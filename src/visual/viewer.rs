//! `softrod view`: a recording in a self-contained HTML page (one file, no network at view time):
//! the rod in 3-D with orbit, zoom, play / pause, scrub and speed controls, and the tip error
//! plotted under it. The page draws with its own small perspective renderer on a 2-D canvas, so
//! there is no library to vendor; the recording is embedded in it as JSON Lines.

use super::VisualError;
use std::io::Write;
use std::path::Path;

/// The page, with `/*RECORDING*/` where the recording goes.
const TEMPLATE: &str = include_str!("viewer.html");

/// The viewer page for a recording's text (already checked by [`crate::recording::Recording::parse`]).
pub fn page(recording_text: &str) -> String {
    // Inside a <script> element "</" could end it early and "<!--" switch the HTML parser into a
    // state that swallows the code after it. A recording has "<" only inside JSON strings, where
    // "\u003c" is the same character: with no "<" left, no parser state can leak.
    TEMPLATE.replace("/*RECORDING*/", &recording_text.replace('<', "\\u003c"))
}

/// Reads the recording at `recording`, checks it, and writes its viewer page to `out` (never over
/// the recording itself; complete or not at all: [`crate::io::Output`]).
pub fn write_viewer(recording: &str, out: &Path) -> Result<usize, VisualError> {
    let text = crate::io::read_text(recording).map_err(|e| VisualError::new(e.to_string()))?;
    let rec = crate::recording::Recording::parse(&text, recording).map_err(|e| VisualError::new(e.to_string()))?;
    let mut o = crate::io::Output::create(&out.to_string_lossy(), &[recording])?;
    o.writer().write_all(page(&text).as_bytes()).map_err(|e| o.error(e))?;
    o.commit()?;
    Ok(rec.frames.len())
}

/// Opens `page` in the desktop's browser where there is one (`xdg-open` with a display, `open`
/// on macOS); returns false when there is none.
pub fn open_in_browser(page: &Path) -> bool {
    let opener = if cfg!(target_os = "macos") {
        "open"
    } else if cfg!(windows) {
        "explorer"
    } else if std::env::var_os("DISPLAY").is_some() || std::env::var_os("WAYLAND_DISPLAY").is_some() {
        "xdg-open"
    } else {
        return false;
    };
    std::process::Command::new(opener).arg(page).status().map(|s| s.success()).unwrap_or(false)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_recording_cannot_close_the_script_element() {
        let p = page("{\"source\":\"a</script><b><!--<script>\"}\n");
        assert!(!p.contains("a</script>") && !p.contains("<!--<script>"));
        assert!(p.contains("a\\u003c/script>\\u003cb>\\u003c!--\\u003cscript>"));
        // The data between the template's own tags holds no "<" at all.
        let data = p.split("type=\"application/x-ndjson\">").nth(1).unwrap().split("</script>").next().unwrap();
        assert!(!data.contains('<'), "{data}");
        // And it is the same JSON: "\u003c" decodes to "<".
        let v: serde_json::Value = serde_json::from_str(data.trim()).unwrap();
        assert_eq!(v["source"], "a</script><b><!--<script>");
        assert!(!p.contains("/*RECORDING*/"));
        // Nothing is fetched at view time.
        for needle in ["http://", "https://", "src=\"", "import "] {
            assert!(!TEMPLATE.contains(needle), "the viewer must not load {needle}");
        }
    }
}
