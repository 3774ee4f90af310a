//! The force lattice of the thesis MDP: from rest, a control step of increase adds
//! rate x steps_per_control = 0.01 N, so every reachable force is F_i = 0.01 k_i N.
//!
//! The tip load depends on the forces only through the two bending moments (F3 - F4, F1 - F2)
//! and the axial sum, so raising two opposite actuators together only stretches the rod. A
//! vector k = (k1, k2, k3, k4) is therefore described by (dx, dy, c) with dx = k3 - k4,
//! dy = k2 - k1 and c = min(k1, k2) + min(k3, k4) the opposite pairs' common mode
//! (sum = |dx| + |dy| + 2c); its canonical representative puts ceil(c/2) on the x pair and
//! floor(c/2) on the y pair. Two vectors of one class give the same settled tip.

use crate::vec3::V3;

/// Force per lattice step (N): 1e-5 N per simulation step x 1000 steps.
pub const STEP_N: f64 = 0.01;

/// Highest lattice index (0.6 N).
pub const K_MAX: i64 = 60;

/// Ramp lengths k = (k1, k2, k3, k4) in control steps (a lattice vector).
pub type Ramps = [u32; 4];

/// (dx, dy, c) of a lattice vector (module doc).
pub fn canonical_coords(k: &Ramps) -> (i64, i64, i64) {
    let [k1, k2, k3, k4] = k.map(i64::from);
    (k3 - k4, k2 - k1, k1.min(k2) + k3.min(k4))
}

/// The canonical representative of (dx, dy, c): ceil(c/2) common mode on the x pair, floor(c/2)
/// on the y pair, clamped to the lattice 0..=K_MAX.
pub fn from_coords(dx: i64, dy: i64, c: i64) -> Ramps {
    let c = c.max(0);
    let (cx, cy) = ((c + 1) / 2, c / 2);
    let clamp = |v: i64| v.clamp(0, K_MAX) as u32;
    [clamp(cy + (-dy).max(0)), clamp(cy + dy.max(0)), clamp(cx + dx.max(0)), clamp(cx + (-dx).max(0))]
}

/// The canonical representative of `k` (same moments and axial sum).
pub fn canonical(k: &Ramps) -> Ramps {
    let (dx, dy, c) = canonical_coords(k);
    from_coords(dx, dy, c)
}


/// The action that moves force `f` toward `target` by at most one lattice step of `step` N:
/// 1 (increase) or 2 (decrease) when they differ by at least half a step, else 0 (keep).
pub fn toward_by(f: f64, target: f64, step: f64) -> u8 {
    if target - f >= 0.5 * step {
        1
    } else if f - target >= 0.5 * step {
        2
    } else {
        0
    }
}

/// The representative of `k`'s class whose longest ramp is shortest: the common mode c split
/// between the pairs so that cx + |dx| and cy + |dy| are as equal as c allows (at most the
/// longest ramp of `k` itself). The expert plays it: a shorter ramp leaves longer to settle.
pub fn balanced(k: &Ramps) -> Ramps {
    let (dx, dy, c) = canonical_coords(k);
    let cx = ((c + dy.abs() - dx.abs() + 1).div_euclid(2)).clamp(0, c);
    let cy = c - cx;
    let clamp = |v: i64| v.clamp(0, K_MAX) as u32;
    [clamp(cy + (-dy).max(0)), clamp(cy + dy.max(0)), clamp(cx + dx.max(0)), clamp(cx + (-dx).max(0))]
}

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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn balanced_keeps_the_class_and_shortens_the_longest_ramp() {
        for k in [[0, 20, 20, 20], [3, 5, 7, 2], [20, 0, 1, 19], [4, 4, 4, 4], [0, 9, 0, 0], [20, 20, 0, 0]] {
            let b = balanced(&k);
            assert_eq!(canonical(&b), canonical(&k), "{k:?} -> {b:?}");
            assert!(b.iter().max() <= k.iter().max(), "{k:?} -> {b:?}");
        }
        // (0, 20, 20, 20): dy = 20, c = 20; canonical puts 10 + 20 = 30 on k2, balanced 20.
        assert_eq!(canonical(&[0, 20, 20, 20])[1], 30);
        assert_eq!(*balanced(&[0, 20, 20, 20]).iter().max().unwrap(), 20);
    }
}
