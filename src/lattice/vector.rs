//! A lattice vector k = (k1, k2, k3, k4): the forces F_i = 0.01 k_i N, its class under the
//! 4 -> 3 force map and the ramp plan that reaches it.
//!
//! From rest, a control step of increase adds rate x steps_per_control = 0.01 N, so every
//! reachable force is F_i = 0.01 k_i N. The tip load depends on the forces only through the two
//! bending moments (F3 - F4, F1 - F2) and the axial sum, so raising two opposite actuators
//! together only stretches the rod. A vector k is therefore described by (dx, dy, c) with
//! dx = k3 - k4, dy = k2 - k1 and c = min(k1, k2) + min(k3, k4) the opposite pairs' common mode
//! (sum = |dx| + |dy| + 2c); its canonical representative puts ceil(c/2) on the x pair and
//! floor(c/2) on the y pair. Two vectors of one class give the same settled tip.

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

/// The representative of `k`'s class whose longest ramp is shortest: the common mode c split
/// between the pairs so that cx + |dx| and cy + |dy| are as equal as c allows (at most the
/// longest ramp of `k` itself). The expert plays it: a shorter ramp leaves longer to settle.
pub fn balanced(k: &Ramps) -> Ramps {
    let (dx, dy, c) = canonical_coords(k);
    balanced_of(dx, dy, c)
}

/// [`balanced`] of the class (dx, dy, c), clamped to the lattice 0..=K_MAX.
pub fn balanced_of(dx: i64, dy: i64, c: i64) -> Ramps {
    let cx = ((c + dy.abs() - dx.abs() + 1).div_euclid(2)).clamp(0, c);
    let cy = c - cx;
    let clamp = |v: i64| v.clamp(0, K_MAX) as u32;
    [clamp(cy + (-dy).max(0)), clamp(cy + dy.max(0)), clamp(cx + dx.max(0)), clamp(cx + (-dx).max(0))]
}

/// (F3 - F4, F2 - F1, sum) in N of a lattice vector.
pub fn moment_sum(k: &Ramps) -> [f64; 3] {
    let [k1, k2, k3, k4] = k.map(f64::from);
    [(k3 - k4) * STEP_N, (k2 - k1) * STEP_N, (k1 + k2 + k3 + k4) * STEP_N]
}

/// The lattice vector nearest to the moment / sum coordinates (F3 - F4, F2 - F1, sum) in N.
pub fn from_moment_sum(y: [f64; 3]) -> Ramps {
    let r = |v: f64| if v.is_finite() { (v / STEP_N).round().clamp(-(K_MAX as f64) * 4.0, K_MAX as f64 * 4.0) as i64 } else { 0 };
    let (dx, dy, s) = (r(y[0]), r(y[1]), r(y[2]));
    let common = s - dx.abs() - dy.abs();
    from_coords(dx, dy, (common as f64 / 2.0).round() as i64)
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

/// [`toward_by`] one lattice step of [`STEP_N`].
pub fn toward(f: f64, target: f64) -> u8 {
    toward_by(f, target, STEP_N)
}

/// Per actuator [`toward`] (a force past the end of `f` counts as 0).
pub fn action_toward(f: &[f64], target: &[f64; 4]) -> [u8; 4] {
    std::array::from_fn(|i| toward(f.get(i).copied().unwrap_or(0.0), target[i]))
}

/// Each actuator raised for its first k_i control steps, then held, over `steps` steps (the
/// protocol of the env's sampled targets, the table and the held-out set).
pub fn ramp_plan(k: &Ramps, steps: usize) -> Vec<[u8; 4]> {
    (0..steps).map(|t| std::array::from_fn(|i| u8::from((t as u32) < k[i]))).collect()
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

    #[test]
    fn canonical_keeps_moments_and_sum() {
        for k in [[0, 0, 0, 0], [3, 5, 7, 2], [20, 0, 1, 19], [4, 4, 4, 4], [0, 9, 0, 0]] {
            let c = canonical(&k);
            assert_eq!(moment_sum(&c), moment_sum(&k), "{k:?} -> {c:?}");
            assert_eq!(canonical(&c), c);
            assert_eq!(i64::from(c[0].min(c[1]) + c[2].min(c[3])), canonical_coords(&k).2);
        }
        assert_eq!(from_moment_sum(moment_sum(&[3, 5, 7, 2])), canonical(&[3, 5, 7, 2]));
    }

    #[test]
    fn ramp_plan_raises_then_keeps() {
        let p = ramp_plan(&[0, 2, 1, 0], 4);
        assert_eq!(p, vec![[0, 1, 1, 0], [0, 1, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]);
    }
}
