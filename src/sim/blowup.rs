//! The blow-up check: every node finite and within `BLOWUP_LENGTHS` rod lengths of the base.

use super::Simulation;
use crate::error::{BlowUp, BlowUpReason};
use crate::vec3::sub;

impl Simulation {
    /// Every node finite and within the bound of the base; `time` is the one to report.
    pub(super) fn check_blowup(&self, time: f64) -> Result<(), BlowUp> {
        let bound2 = self.blowup_radius * self.blowup_radius;
        let [x, y, z] = self.rod.position.parts();
        let mut bad = false;
        for j in 0..x.len() {
            let (dx, dy, dz) = (x[j] - self.base[0], y[j] - self.base[1], z[j] - self.base[2]);
            // NaN compares false, so this catches non-finite positions as well.
            bad |= !(dx * dx + dy * dy + dz * dz <= bound2);
        }
        if !bad {
            return Ok(());
        }
        for j in 0..x.len() {
            let p = self.rod.position.get(j);
            let d = sub(p, self.base);
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if !(d2 <= bound2) {
                let reason = if crate::vec3::is_finite(p) {
                    BlowUpReason::Runaway { node: j, distance: d2.sqrt(), bound: self.blowup_radius }
                } else {
                    BlowUpReason::NonFinite { node: j }
                };
                return Err(BlowUp { step: self.steps, time, reason });
            }
        }
        unreachable!("a node failed the bound above")
    }

}
