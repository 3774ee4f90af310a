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

/// A controller's view of its target, control step by control step: the aim with the lead
/// ([`lead_target`]) and whether the target has moved since the episode began.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct LeadAim {
    /// Control steps of feed-forward (0: aim at the target).
    pub lead: u32,
    last: Option<V3>,
    moving: bool,
}

impl LeadAim {
    pub fn new(lead: u32) -> Self {
        Self { lead, last: None, moving: false }
    }

    /// Forgets the episode's targets (at reset).
    pub fn reset(&mut self) {
        *self = Self::new(self.lead);
    }

    /// The aim for this control step's `target`, which it remembers for the next.
    pub fn aim(&mut self, target: V3) -> V3 {
        self.moving |= self.last.is_some_and(|l| l != target);
        let aim = lead_target(target, self.last, self.lead);
        self.last = Some(target);
        aim
    }

    /// True once the target has changed within the episode.
    pub fn moving(&self) -> bool {
        self.moving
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

    #[test]
    fn the_aim_tracks_the_target_and_tells_when_it_moved() {
        let mut a = LeadAim::new(2);
        let (t0, t1) = ([0.0, 0.0, 0.1], [0.001, 0.0, 0.1]);
        assert_eq!(a.aim(t0), t0);
        assert_eq!(a.aim(t0), t0);
        assert!(!a.moving());
        assert_eq!(a.aim(t1), lead_target(t1, Some(t0), 2));
        assert!(a.moving());
        a.reset();
        assert!(!a.moving());
        assert_eq!(a.aim(t1), t1);
    }
}
