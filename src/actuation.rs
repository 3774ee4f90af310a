//! Pneumatic tip actuation (the thesis model).
//!
//! Actuator i pulls with force F_i >= 0 along the tip tangent, at a lever arm lambda R from the
//! axis (R the current radius of the last element) in the direction phi_i of the thesis frame
//! (D1, D2, D3) = (-d2, d1, d3), which lines up with global (x, y, z) at rest for the thesis rod.
//! Once per simulation step the force follows its command u_i in {-1, 0, 1}:
//! F_i <- clamp(F_i + u_i rate, 0, F_max).
//!
//! Loads, at the half-step state of the last element (index n-1) and node (index n):
//! - force on the last node (global): (sum_i F_i) t_(n-1);
//! - torque on the last element: with s = (-t2, t1, t3) the tangent in the thesis frame
//!   (t = Q t_global) and the lever moment m = lambda sum_i F_i (cos phi_i, sin phi_i),
//!   tau_th = R (m_y s3, -m_x s3, m_x s2 - m_y s1) = sum_i r_i x (F_i s), and in the local frame
//!   tau = (tau_th_2, -tau_th_1, tau_th_3).
//!
//! The thesis layout (four chambers at 90 degrees, lever 0.5 R) puts F4 at phi = 0, F1 at 90,
//! F3 at 180 and F2 at 270 degrees, which gives tau_th = 0.5 R [(F1 - F2) s3, (F3 - F4) s3,
//! (F4 - F3) s2 - (F1 - F2) s1]: F3 > F4 bends the tip toward +x, F1 > F2 toward -y.

use crate::error::ConfigError;
use crate::rod::Rod;

/// Most actuators a layout may have (the force state is a fixed-size array: no allocation).
pub const MAX_ACTUATORS: usize = 8;

/// Where the chambers sit around the axis.
#[derive(Clone, Debug, PartialEq)]
pub struct ActuatorLayout {
    /// Angle of each actuator in the thesis frame, degrees from D1 toward D2.
    pub angles_deg: Vec<f64>,
    /// Lever arm as a fraction of the current radius.
    pub lever_arm: f64,
}

impl ActuatorLayout {
    /// Thesis: F1 at 90, F2 at 270, F3 at 180, F4 at 0 degrees; lever 0.5 R.
    pub fn thesis() -> Self {
        Self { angles_deg: vec![90.0, 270.0, 180.0, 0.0], lever_arm: 0.5 }
    }

    /// The physical robot: three chambers 120 degrees apart, the first along +D2; lever 0.5 R.
    pub fn three_chamber() -> Self {
        Self { angles_deg: vec![90.0, 210.0, 330.0], lever_arm: 0.5 }
    }

    pub fn validate(&self) -> Result<(), ConfigError> {
        let k = self.angles_deg.len();
        if k == 0 || k > MAX_ACTUATORS {
            return Err(ConfigError::new(
                "actuation.angles_deg",
                format!("{k} actuators"),
                format!("1..={MAX_ACTUATORS} actuators"),
            ));
        }
        if let Some(a) = self.angles_deg.iter().find(|a| !a.is_finite()) {
            return Err(ConfigError::new("actuation.angles_deg", a, "finite angles in degrees"));
        }
        if !(self.lever_arm.is_finite() && self.lever_arm >= 0.0 && self.lever_arm <= 1.0) {
            return Err(ConfigError::new("actuation.lever_arm", self.lever_arm, "a fraction of the radius in [0, 1]"));
        }
        Ok(())
    }
}

/// (cos, sin) of an angle in degrees, exact at multiples of 90 degrees so that mirror and
/// permutation symmetries of the thesis layout hold bit for bit.
fn direction(deg: f64) -> (f64, f64) {
    let r = deg.rem_euclid(360.0);
    match r {
        x if x == 0.0 => (1.0, 0.0),
        x if x == 90.0 => (0.0, 1.0),
        x if x == 180.0 => (-1.0, 0.0),
        x if x == 270.0 => (0.0, -1.0),
        _ => {
            let (s, c) = crate::math::sin_cos(r.to_radians());
            (c, s)
        }
    }
}

/// The actuators' state: forces, commands and the rate limit.
#[derive(Clone, Debug)]
pub struct Actuation {
    count: usize,
    dirs: [(f64, f64); MAX_ACTUATORS],
    lever_arm: f64,
    /// Force change per simulation step for a command of +-1 (N).
    pub rate: f64,
    /// Upper clamp of each force (N).
    pub max_force: f64,
    forces: [f64; MAX_ACTUATORS],
    commands: [i8; MAX_ACTUATORS],
}

impl Actuation {
    pub fn new(layout: &ActuatorLayout, rate: f64, max_force: f64) -> Result<Self, ConfigError> {
        layout.validate()?;
        if !(rate.is_finite() && rate >= 0.0) {
            return Err(ConfigError::new("actuation.rate_per_step", rate, "a finite number >= 0 (N per step)"));
        }
        if !(max_force.is_finite() && max_force > 0.0) {
            return Err(ConfigError::new("actuation.max_force", max_force, "a finite number > 0 (N)"));
        }
        let mut dirs = [(0.0, 0.0); MAX_ACTUATORS];
        for (d, a) in dirs.iter_mut().zip(&layout.angles_deg) {
            *d = direction(*a);
        }
        Ok(Self {
            count: layout.angles_deg.len(),
            dirs,
            lever_arm: layout.lever_arm,
            rate,
            max_force,
            forces: [0.0; MAX_ACTUATORS],
            commands: [0; MAX_ACTUATORS],
        })
    }

    /// Each actuator's direction (cos phi_i, sin phi_i) in the thesis frame.
    pub fn directions(&self) -> &[(f64, f64)] {
        &self.dirs[..self.count]
    }

    /// Lever arm as a fraction of the current radius.
    pub fn lever_arm(&self) -> f64 {
        self.lever_arm
    }

    /// Number of actuators.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Current forces F_i (N).
    pub fn forces(&self) -> &[f64] {
        &self.forces[..self.count]
    }

    /// Current commands u_i.
    pub fn commands(&self) -> &[i8] {
        &self.commands[..self.count]
    }

    /// Sets the commands u_i in {-1, 0, 1}, held until changed. Missing entries are 0.
    pub fn set_commands(&mut self, u: &[i8]) -> Result<(), ConfigError> {
        if u.len() > self.count {
            return Err(ConfigError::new("commands", format!("{} values", u.len()), format!("at most {} (one per actuator)", self.count)));
        }
        if let Some(bad) = u.iter().find(|x| !(-1..=1).contains(*x)) {
            return Err(ConfigError::new("commands", bad, "-1, 0 or 1"));
        }
        self.commands = [0; MAX_ACTUATORS];
        self.commands[..u.len()].copy_from_slice(u);
        Ok(())
    }

    /// Sets the forces directly (clamped to [0, max_force]), e.g. for a step input.
    pub fn set_forces(&mut self, f: &[f64]) -> Result<(), ConfigError> {
        // Exactly one force per actuator: a short list would silently zero the rest.
        if f.len() != self.count {
            return Err(ConfigError::new("forces", format!("{} values", f.len()), format!("exactly {} (one per actuator)", self.count)));
        }
        // Out of range is an error, not a silent clamp: a force the actuators cannot make.
        if let Some(bad) = f.iter().find(|x| !(x.is_finite() && (0.0..=self.max_force).contains(*x))) {
            return Err(ConfigError::new("forces", bad, format!("forces in [0, {}] N (actuation.max_force)", self.max_force)));
        }
        self.forces = [0.0; MAX_ACTUATORS];
        self.forces[..f.len()].copy_from_slice(f);
        Ok(())
    }

    /// F_i <- clamp(F_i + u_i rate, 0, F_max); once per simulation step.
    #[inline]
    pub fn update_forces(&mut self) {
        for i in 0..self.count {
            let f = self.forces[i] + f64::from(self.commands[i]) * self.rate;
            self.forces[i] = f.clamp(0.0, self.max_force);
        }
    }

    /// Adds the actuation loads to the rod's external loads (state: the current geometry).
    #[inline]
    pub fn apply(&self, rod: &mut Rod) {
        let last = rod.n - 1;
        let mut total = 0.0;
        let (mut mx, mut my) = (0.0, 0.0);
        for i in 0..self.count {
            let f = self.forces[i];
            total += f;
            mx += f * self.dirs[i].0;
            my += f * self.dirs[i].1;
        }
        let t = rod.tangents.get(last);
        let tip = rod.n;
        rod.external_forces.x[tip] += total * t[0];
        rod.external_forces.y[tip] += total * t[1];
        rod.external_forces.z[tip] += total * t[2];

        let lr = self.lever_arm * rod.radius(last);
        let tl = rod.local_tangent.get(last);
        let (s1, s2, s3) = (-tl[1], tl[0], tl[2]);
        let tau_th = [lr * my * s3, -(lr * mx * s3), lr * (mx * s2 - my * s1)];
        rod.external_torques.x[last] += tau_th[1];
        rod.external_torques.y[last] -= tau_th[0];
        rod.external_torques.z[last] += tau_th[2];
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rod::RodParams;

    fn thesis() -> Actuation {
        Actuation::new(&ActuatorLayout::thesis(), 1e-5, 0.6).unwrap()
    }

    #[test]
    fn rate_limit_and_clamp() {
        let mut a = thesis();
        a.set_commands(&[1, -1, 1, 0]).unwrap();
        for _ in 0..1000 {
            a.update_forces();
        }
        assert!((a.forces()[0] - 0.01).abs() < 1e-15);
        assert_eq!(a.forces()[1], 0.0);
        assert_eq!(a.forces()[3], 0.0);
        for _ in 0..100_000 {
            a.update_forces();
        }
        assert_eq!(a.forces()[0], 0.6);
        assert!(a.set_commands(&[2, 0, 0, 0]).is_err());
        assert!(a.set_commands(&[0, 0, 0, 0, 0]).is_err());
    }

    /// At rest (t = d3) the thesis torques point where the convention says.
    #[test]
    fn thesis_torque_directions_at_rest() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        rod.compute_internal_loads();
        let r = rod.radius(rod.n - 1);
        let mut a = thesis();
        a.set_forces(&[0.0, 0.0, 0.1, 0.0]).unwrap();
        a.apply(&mut rod);
        let t = rod.external_torques.get(rod.n - 1);
        // |t| = 1 - 1e-14 / l0 (PyElastica's length guard): relative tolerance 1e-11.
        // tau_th = 0.5 R (0, F3, 0) -> local (0.5 R F3, 0, 0): a torque about d1 = +y,
        // which turns d3 = +z toward +x.
        assert!((t[0] - 0.5 * r * 0.1).abs() < 1e-11 * t[0] && t[1] == 0.0 && t[2] == 0.0, "{t:?}");
        let f = rod.external_forces.get(rod.n);
        assert!((f[2] - 0.1).abs() < 1e-12);
        // F1 alone: tau_th = 0.5 R (F1, 0, 0) -> local (0, -0.5 R F1, 0): about -d2 = +x,
        // which turns +z toward -y.
        rod.zero_external_loads();
        a.set_forces(&[0.1, 0.0, 0.0, 0.0]).unwrap();
        a.apply(&mut rod);
        let t = rod.external_torques.get(rod.n - 1);
        assert!(t[0] == 0.0 && (t[1] + 0.5 * r * 0.1).abs() < 1e-11 * t[1].abs(), "{t:?}");
    }

    #[test]
    fn layouts_validate() {
        assert!(ActuatorLayout::three_chamber().validate().is_ok());
        let bad = ActuatorLayout { angles_deg: vec![], lever_arm: 0.5 };
        assert_eq!(bad.validate().unwrap_err().field, "actuation.angles_deg");
        let bad = ActuatorLayout { angles_deg: vec![0.0], lever_arm: f64::NAN };
        assert_eq!(bad.validate().unwrap_err().field, "actuation.lever_arm");
    }

    /// Three equal chamber forces give no net torque (the 120-degree moments cancel).
    #[test]
    fn three_chamber_equal_forces_are_purely_axial() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        rod.compute_internal_loads();
        let mut a = Actuation::new(&ActuatorLayout::three_chamber(), 1e-5, 0.6).unwrap();
        a.set_forces(&[0.1, 0.1, 0.1]).unwrap();
        a.apply(&mut rod);
        let t = rod.external_torques.get(rod.n - 1);
        assert!(t.iter().all(|x| x.abs() < 1e-17), "{t:?}");
    }
}
