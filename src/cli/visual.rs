//! `softrod animate` (GIF / PNG) and `softrod view` (the HTML viewer) of a recording.

use super::error::CliResult;

/// `softrod animate`: a GIF of the recording, or one frame as a PNG.
pub(crate) fn animate(file: &str, out: &str, frame: &str, width: u32, max_frames: usize, speed: f64) -> CliResult {
    use softrod::visual::{animate_gif, frame_png, AnimateOptions};
    softrod::io::check_not_input(out, &[file]).map_err(|e| format!("--out {e}"))?;
    let rec = softrod::recording::Recording::read(file).map_err(|e| e.to_string())?;
    let opts = AnimateOptions { width, max_frames, speed };
    let path = std::path::Path::new(out);
    match path.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("gif") => {
            let n = animate_gif(&rec, path, &opts).map_err(|e| e.to_string())?;
            eprintln!("wrote {n} frames ({:.2} s of simulated time) to {out}", rec.frames.last().map_or(0.0, |f| f.rod.time) - rec.frames[0].rod.time);
        }
        Some("png") => {
            let i = match frame {
                "last" => rec.frames.len() - 1,
                s => s.parse::<usize>().map_err(|_| format!("--frame = {s}: allowed a frame number 0..{} or `last`", rec.frames.len()))?,
            };
            frame_png(&rec, i, path, &opts).map_err(|e| e.to_string())?;
            eprintln!("wrote frame {i} (t = {:.4} s) to {out}", rec.frames[i].rod.time);
        }
        _ => return Err(format!("--out = {out}: allowed a .gif (animation) or .png (one frame) file name").into()),
    }
    Ok(())
}

/// `softrod view`: the HTML viewer page, opened where a browser exists.
pub(crate) fn view(file: &str, out: Option<&str>, no_open: bool) -> CliResult {
    let out = out.map(std::path::PathBuf::from).unwrap_or_else(|| std::path::Path::new(file).with_extension("html"));
    // The same file by identity (./rec.jsonl, an absolute path, a symlink), not by name.
    softrod::io::check_not_input(&out, &[file]).map_err(|e| format!("--out {e}"))?;
    let frames = softrod::visual::write_viewer(file, &out).map_err(|e| e.to_string())?;
    eprintln!("wrote the viewer of {frames} frames to {}", out.display());
    if !no_open && !softrod::visual::open_in_browser(&out) {
        eprintln!("no desktop browser found: open {} in a browser", out.display());
    }
    Ok(())
}
