//! Ramp plans and force targets on the force lattice ([`crate::env::lattice`]: F_i = 0.01 k_i N
//! from rest, and the canonical form of a lattice vector under the 4 -> 3 force map).

use super::plan::{Action, Plan};
pub use crate::env::lattice::{canonical, canonical_coords, from_coords, Ramps, K_MAX, STEP_N};


/// Each actuator raised for its first k_i control steps, then held, over `steps` steps (the
/// protocol of the env's sampled targets).
pub fn ramp_plan(k: &Ramps, steps: usize) -> Plan {
    (0..steps).map(|t| std::array::from_fn(|i| u8::from((t as u32) < k[i]))).collect()
}

/// The lattice vector nearest to the moment / sum coordinates (F3 - F4, F2 - F1, sum) in N.
pub fn from_moment_sum(y: [f64; 3]) -> Ramps {
    let r = |v: f64| if v.is_finite() { (v / STEP_N).round().clamp(-(K_MAX as f64) * 4.0, K_MAX as f64 * 4.0) as i64 } else { 0 };
    let (dx, dy, s) = (r(y[0]), r(y[1]), r(y[2]));
    let common = s - dx.abs() - dy.abs();
    from_coords(dx, dy, (common as f64 / 2.0).round() as i64)
}

/// (F3 - F4, F2 - F1, sum) in N of a lattice vector.
pub fn moment_sum(k: &Ramps) -> [f64; 3] {
    let [k1, k2, k3, k4] = k.map(f64::from);
    [(k3 - k4) * STEP_N, (k2 - k1) * STEP_N, (k1 + k2 + k3 + k4) * STEP_N]
}

/// The action that moves force `f` toward `target` by at most one lattice step: increase or
/// decrease when they differ by at least half a step, else keep.
pub fn toward(f: f64, target: f64) -> u8 {
    crate::env::lattice::toward_by(f, target, STEP_N)
}

/// Per actuator [`toward`].
pub fn action_toward(f: &[f64], target: &[f64; 4]) -> Action {
    std::array::from_fn(|i| toward(f.get(i).copied().unwrap_or(0.0), target[i]))
}

#[cfg(test)]
mod tests {
    use super::*;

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
