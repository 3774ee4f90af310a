//! The velocity feed-forward of a moving target: the goal encoder aims at where the target will
//! be, not where it is. The tip follows a change of the forces with a lag of about a second
//! (the rod's slow bending mode under the thesis damping), so a plan toward the current target
//! arrives behind it; extrapolating the target `lead` control steps at its last step's velocity,
//! aim = T + lead (T - T_prev), takes that lag out. A fixed target (T = T_prev) is aimed at as it
//! is, so reaching is unchanged.

use crate::vec3::V3;

/// The aim T + lead (T - T_prev); T itself without a previous target or with `lead` 0.
pub fn lead_target(target: V3, previous: Option<V3>, lead: u32) -> V3 {
    match previous {
        Some(prev) if lead > 0 => std::array::from_fn(|a| target[a] + f64::from(lead) * (target[a] - prev[a])),
        _ => target,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_target_moving_at_constant_velocity_is_aimed_at_lead_steps_ahead() {
        let v = [1e-3, -2e-3, 5e-4];
        let at = |k: f64| -> V3 { std::array::from_fn(|a| 0.01 + k * v[a]) };
        let aim = lead_target(at(4.0), Some(at(3.0)), 9);
        for a in 0..3 {
            assert!((aim[a] - at(13.0)[a]).abs() < 1e-15);
        }
    }

    #[test]
    fn a_fixed_target_or_no_lead_or_no_history_aims_at_the_target() {
        let t = [0.03, 0.02, 0.09];
        assert_eq!(lead_target(t, Some(t), 9), t);
        assert_eq!(lead_target(t, Some([0.0; 3]), 0), t);
        assert_eq!(lead_target(t, None, 9), t);
    }
}
