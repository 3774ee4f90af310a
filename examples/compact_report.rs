//! Puts run directories in the report into its compact layout (`softrod::report::compact`):
//! every directory under DIR (default `report`, two levels down) holding a training checkpoint
//! (`final.ckpt`), an uncompressed policy checkpoint (`policy.ckpt`) or uncompressed logs
//! (`learning_curve.csv`, `updates.csv`) gets `policy.ckpt.gz` and `.csv.gz` logs, each policy
//! checked to read back with its source's weights, statistics and config bit for bit.
//! `reproduce_thesis` does this for the runs it trains; this is for a run copied into the report
//! (`softrod train ... --out report/NAME`, then this).
//!
//!     cargo run --release --example compact_report [-- DIR] [--png]
//!
//! `--png` also re-encodes every PNG under DIR at the best compression (`softrod::report::plot::
//! png_bytes`: figures written by an older build were 2-3x larger), only when the pixels decode
//! equal and the file gets smaller.

use softrod::report::compact::{compact_run, CHECKPOINTS, LOGS};
use std::path::{Path, PathBuf};

/// DIR and the directories one and two levels below it.
fn dirs(root: &Path) -> Vec<PathBuf> {
    let sub = |d: &Path| -> Vec<PathBuf> {
        let mut v: Vec<PathBuf> = std::fs::read_dir(d).into_iter().flatten().flatten().map(|e| e.path()).filter(|p| p.is_dir()).collect();
        v.sort();
        v
    };
    let mut out = vec![root.to_path_buf()];
    for d in sub(root) {
        out.extend(sub(&d));
        out.push(d);
    }
    out
}

fn files(root: &Path, out: &mut Vec<PathBuf>) {
    for e in std::fs::read_dir(root).into_iter().flatten().flatten() {
        let p = e.path();
        if p.is_dir() {
            files(&p, out);
        } else {
            out.push(p);
        }
    }
}

/// Bytes of the files under `root`.
fn size(root: &Path) -> u64 {
    let mut all = Vec::new();
    files(root, &mut all);
    all.iter().filter_map(|p| std::fs::metadata(p).ok()).map(|m| m.len()).sum()
}

/// The decoded image of a PNG: (width, height, colour type, bit depth, bytes).
fn decode(bytes: &[u8]) -> Result<(u32, u32, png::ColorType, png::BitDepth, Vec<u8>), String> {
    let mut r = png::Decoder::new(bytes).read_info().map_err(|e| e.to_string())?;
    let mut buf = vec![0; r.output_buffer_size()];
    let info = r.next_frame(&mut buf).map_err(|e| e.to_string())?;
    buf.truncate(info.buffer_size());
    Ok((info.width, info.height, info.color_type, info.bit_depth, buf))
}

/// Re-encodes an 8-bit RGB PNG with `png_bytes`; true when it was rewritten.
fn recompress(path: &Path) -> Result<bool, String> {
    let old = std::fs::read(path).map_err(|e| e.to_string())?;
    let (w, h, color, depth, pixels) = decode(&old)?;
    if (color, depth) != (png::ColorType::Rgb, png::BitDepth::Eight) {
        return Ok(false);
    }
    let new = softrod::report::plot::png_bytes(&pixels, (w, h)).map_err(|e| e.to_string())?;
    if new.len() >= old.len() {
        return Ok(false);
    }
    if decode(&new)?.4 != pixels {
        return Err("the re-encoded pixels differ".into());
    }
    softrod::io::write_bytes_via_temp(path, &new).map_err(|e| e.to_string())?;
    Ok(true)
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let root = PathBuf::from(args.iter().find(|a| !a.starts_with("--")).map_or("report", String::as_str));
    let before = size(&root);
    for dir in dirs(&root) {
        let pending = CHECKPOINTS.iter().chain(&LOGS).any(|f| dir.join(f).is_file());
        if !pending {
            continue;
        }
        match compact_run(&dir) {
            Ok(written) => {
                for p in written {
                    println!("wrote {}", p.display());
                }
            }
            Err(e) => {
                eprintln!("{}: {e}", dir.display());
                std::process::exit(1);
            }
        }
    }
    if args.iter().any(|a| a == "--png") {
        let mut all = Vec::new();
        files(&root, &mut all);
        all.sort();
        for p in all.iter().filter(|p| p.extension().is_some_and(|e| e == "png")) {
            let was = std::fs::metadata(p).map_or(0, |m| m.len());
            match recompress(p) {
                Ok(true) => println!("re-encoded {} ({was} -> {} bytes, the same pixels)", p.display(), std::fs::metadata(p).map_or(0, |m| m.len())),
                Ok(false) => {}
                Err(e) => {
                    eprintln!("{}: {e}", p.display());
                    std::process::exit(1);
                }
            }
        }
    }
    println!("{}: {before} -> {} bytes", root.display(), size(&root));
}
