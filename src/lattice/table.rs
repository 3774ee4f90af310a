//! Lattice tips: a lattice vector and the tip its ramp plan reaches, and their CSV format.

use super::vector::{Ramps, K_MAX};
use crate::vec3::V3;


/// A lattice vector and the tip its ramp plan reaches at the end of the episode.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LatticeTip {
    /// The tip (m).
    pub tip: V3,
    /// The ramp lengths (control steps).
    pub k: Ramps,
}

/// Header of a lattice-tip CSV (m and control steps).
pub const CSV_HEADER: &str = "x,y,z,k1,k2,k3,k4";

/// The CSV of lattice tips: the header, then one row per tip with 10 decimals (0.1 nm).
pub fn to_csv(rows: &[LatticeTip]) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for t in rows {
        s.push_str(&format!("{:.10},{:.10},{:.10},{},{},{},{}\n", t.tip[0], t.tip[1], t.tip[2], t.k[0], t.k[1], t.k[2], t.k[3]));
    }
    s
}

/// Parses [`to_csv`]'s format; the error names the line.
pub fn parse_csv(text: &str) -> Result<Vec<LatticeTip>, String> {
    let mut lines = text.lines();
    if lines.next().map(str::trim) != Some(CSV_HEADER) {
        return Err(format!("the CSV must start with the header {CSV_HEADER}"));
    }
    let mut out = Vec::new();
    for (n, line) in lines.enumerate().filter(|(_, l)| !l.trim().is_empty()) {
        let bad = |what: &str| format!("CSV line {}: {what}", n + 2);
        let cols: Vec<&str> = line.split(',').map(str::trim).collect();
        if cols.len() != 7 {
            return Err(bad("expected 7 columns"));
        }
        let mut tip = [0.0; 3];
        for (v, c) in tip.iter_mut().zip(&cols[..3]) {
            *v = c.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| bad("bad coordinate"))?;
        }
        let mut k = [0u32; 4];
        for (v, c) in k.iter_mut().zip(&cols[3..]) {
            *v = c.parse().ok().filter(|&x| i64::from(x) <= K_MAX).ok_or_else(|| bad("bad ramp length (0..=60)"))?;
        }
        out.push(LatticeTip { tip, k });
    }
    Ok(out)
}

