//! `softrod view`: a recording in a self-contained HTML page (one file, no network at view time):
//! the rod in 3-D with orbit, zoom, play / pause, scrub and speed controls, and the tip error
//! plotted under it. The page draws with its own small perspective renderer on a 2-D canvas, so
//! there is no library to vendor; the recording is embedded in it as JSON Lines.

use super::VisualError;
use std::io::Write;
use std::path::Path;

/// The page, with `/*RECORDING*/` where the recording's script elements go.
const TEMPLATE: &str = include_str!("viewer.html");

/// Bytes of the recording in one script element of the page, at least (each ends at a line end).
/// One element of the whole text made Chromium's HTML parser slower than in proportion (a 100 MB
/// recording: 5 s to reach the page's code, 0.6 s in 1 MB elements; 250 MB: 29 s and 1.8 s), and
/// past V8's string limit (~512 MB) the page could not read it at all.
const CHUNK: usize = 1 << 20;

/// The viewer page for a recording's text (already checked by [`crate::recording::Recording::parse`]).
pub fn page(recording_text: &str) -> String {
    // Inside a <script> element "</" could end it early and "<!--" switch the HTML parser into a
    // state that swallows the code after it. A recording has "<" only inside JSON strings, where
    // "\u003c" is the same character: with no "<" left, no parser state can leak.
    // The HTML parser also turns every carriage return into a line feed, so a lone "\r" inside a
    // line (JSON whitespace: the reader accepts it) would split that line in two on the page. A
    // "\r" is never inside a JSON string (it would be escaped there), so a space is the same JSON,
    // and "\r\n" becomes " \n": the page's lines are the reader's.
    let data = recording_text.replace('<', "\\u003c").replace('\r', " ");
    // The elements hold the text exactly: their texts joined are the (escaped) file, line for line.
    let mut scripts = String::with_capacity(data.len() + data.len() / CHUNK * 80 + 80);
    let mut rest = data.as_str();
    while !rest.is_empty() {
        // A "\n" byte is always a character boundary in UTF-8.
        let end = rest.as_bytes().iter().skip(CHUNK).position(|&b| b == b'\n').map_or(rest.len(), |k| CHUNK + k + 1);
        scripts.push_str("<script class=\"recording\" type=\"application/x-ndjson\">");
        scripts.push_str(&rest[..end]);
        scripts.push_str("</script>\n");
        rest = &rest[end..];
    }
    TEMPLATE.replace("/*RECORDING*/", &scripts)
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

    /// The texts of the page's recording elements, in order.
    fn embedded(p: &str) -> Vec<&str> {
        p.split("<script class=\"recording\" type=\"application/x-ndjson\">").skip(1).map(|s| s.split("</script>").next().unwrap()).collect()
    }

    #[test]
    fn the_recording_cannot_close_the_script_element() {
        let p = page("{\"source\":\"a</script><b><!--<script>\"}\n");
        assert!(!p.contains("a</script>") && !p.contains("<!--<script>"));
        assert!(p.contains("a\\u003c/script>\\u003cb>\\u003c!--\\u003cscript>"));
        // The data between the template's own tags holds no "<" at all.
        let data = embedded(&p)[0];
        assert!(!data.contains('<'), "{data}");
        // And it is the same JSON: "\u003c" decodes to "<".
        let v: serde_json::Value = serde_json::from_str(data.trim()).unwrap();
        assert_eq!(v["source"], "a</script><b><!--<script>");
        assert!(!p.contains("/*RECORDING*/"));
        // A carriage return inside a line stays inside it (the HTML parser would make it a new line).
        let p = page("{\"a\":1,\r\"b\":2}\r\n{\"c\":3}\n");
        assert_eq!(embedded(&p), ["{\"a\":1, \"b\":2} \n{\"c\":3}\n"]);
        // A long recording is split into elements of about CHUNK bytes at line ends; joined, they
        // are the text (here with a character of two bytes that CHUNK falls inside of).
        let line = "{\"source\":\"\u{e9}<\",\"x\":[1.5,2.5]}\n";
        let text = line.repeat(3 * CHUNK / line.len() + 7);
        let p = page(&text);
        let parts = embedded(&p);
        assert!(parts.len() >= 3 && parts.len() <= 4, "{} elements", parts.len());
        let escaped = line.replace('<', "\\u003c").len();
        assert!(parts.iter().all(|s| s.ends_with('\n')));
        assert!(parts[..parts.len() - 1].iter().all(|s| s.len() > CHUNK && s.len() <= CHUNK + escaped), "{:?}", parts.iter().map(|s| s.len()).collect::<Vec<_>>());
        assert_eq!(parts.concat(), text.replace('<', "\\u003c"));
        assert_eq!(embedded(&page("{}")), ["{}"], "a last line without its line end");
        // Nothing is fetched at view time.
        for needle in ["http://", "https://", "src=\"", "import "] {
            assert!(!TEMPLATE.contains(needle), "the viewer must not load {needle}");
        }
    }
}
