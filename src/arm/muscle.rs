//! Muscle torques along the arm from spline control points (the Elastica benchmark's
//! `MuscleTorquesWithVaryingBetaSplines`, Naughton et al. 2021, as gym-softrobot 0.3.0 runs it).
//!
//! The controller sets the values y_1..y_p of p control points at equidistant arc lengths
//! x_i = i L / (p + 1); the ends are held at zero (no torque at the base or the tip). The
//! torque on element k, about the material axis d_1 (normal), d_2 (binormal) or d_3 (twist), is
//!   tau_k = alpha S(s_k),  s_k = l_1 + ... + l_k (the current lengths),
//! with S the not-a-knot cubic spline through (x_i, y_i) ([`super::spline`]) and alpha the
//! torque scale. As in the benchmark the spline is rebuilt, and evaluated at the lengths of that
//! moment (the half step of the first simulation step after the change), only when the control
//! points change; between changes the torques stay those numbers.

use super::spline::CubicSpline;
use crate::dissipation::ViscousDissipation;
use crate::error::BlowUp;
use crate::forcing::Forcing;
use crate::rod::Rod;
use crate::sim::Simulation;
use std::sync::{Arc, OnceLock};

/// The material axis a muscle twists the elements about.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MuscleAxis {
    /// d_1 ("normal").
    Normal,
    /// d_2 ("binormal").
    Binormal,
    /// d_3 ("tangent": twist).
    Twist,
}

/// One muscle's torque field for one set of control points: a [`Forcing`]. Its magnitudes are
/// computed on the first step it acts (from that step's lengths) and reused after; clones share them.
#[derive(Clone, Debug)]
pub struct MuscleTorques {
    axis: MuscleAxis,
    scale: f64,
    spline: CubicSpline,
    magnitudes: Arc<OnceLock<Vec<f64>>>,
}

impl MuscleTorques {
    /// The field of control values `points` (p >= 2, the interior points; the ends are zero)
    /// on a rod of rest length `length`, scaled by `scale`. None when a value is not finite.
    pub fn new(axis: MuscleAxis, length: f64, points: &[f64], scale: f64) -> Option<Self> {
        Self::at_knots(axis, &crate::rod::construction::linspace(0.0, length, points.len() + 2), points, scale)
    }

    /// The same with the control points at arc lengths `knots` (p + 2 of them, increasing, the
    /// ends included) instead of evenly spaced. None when a value is not finite or the knots
    /// are not p + 2 increasing numbers.
    pub fn at_knots(axis: MuscleAxis, knots: &[f64], points: &[f64], scale: f64) -> Option<Self> {
        let p = points.len();
        if knots.len() != p + 2 {
            return None;
        }
        let x = knots;
        let mut y = vec![0.0; p + 2];
        y[1..=p].copy_from_slice(points);
        Some(Self { axis, scale, spline: CubicSpline::not_a_knot(x, &y)?, magnitudes: Arc::new(OnceLock::new()) })
    }

    /// tau_k = alpha S(l_1 + ... + l_k) for the given element lengths.
    pub fn magnitudes_at(&self, lengths: &[f64]) -> Vec<f64> {
        let mut s = 0.0;
        lengths
            .iter()
            .map(|l| {
                s += l;
                self.scale * self.spline.eval(s)
            })
            .collect()
    }

    /// The magnitudes in use, once the field has acted.
    pub fn magnitudes(&self) -> Option<&[f64]> {
        self.magnitudes.get().map(|m| m.as_slice())
    }
}

impl Forcing for MuscleTorques {
    fn apply(&self, rod: &mut Rod, _time: f64) {
        let tau = self.magnitudes.get_or_init(|| self.magnitudes_at(&rod.lengths));
        let component = match self.axis {
            MuscleAxis::Normal => &mut rod.external_torques.x,
            MuscleAxis::Binormal => &mut rod.external_torques.y,
            MuscleAxis::Twist => &mut rod.external_torques.z,
        };
        for (t, m) in component.iter_mut().zip(tau) {
            *t += m;
        }
    }
}

/// The control points a muscle holds, and the benchmark's rule for when its field is rebuilt,
/// asked at every simulation step: on the first step, and whenever the requested points differ
/// from the held ones. The held points move toward the request by at most `max_rate` each
/// (infinite in the benchmark's cases): y <- y + sign(r - y) min(max_rate, |r - y|), rounded as
/// written, so even unlimited the held value y + (r - y) can miss r by an ulp and get there
/// one step later.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleActivation {
    held: Vec<f64>,
    max_rate: f64,
    started: bool,
}

impl MuscleActivation {
    pub fn new(points: usize, max_rate: f64) -> Self {
        Self { held: vec![0.0; points], max_rate, started: false }
    }

    /// Takes a request; true when the held points changed (or on the first call), so the field
    /// is to be rebuilt from [`Self::points`].
    pub fn request(&mut self, r: &[f64]) -> bool {
        if self.started && self.held.as_slice() == r {
            return false;
        }
        self.started = true;
        for (y, &r) in self.held.iter_mut().zip(r) {
            let d = r - *y;
            *y += sign(d) * self.max_rate.min(d.abs());
        }
        true
    }

    /// The held control values.
    pub fn points(&self) -> &[f64] {
        &self.held
    }
}

/// An arm's muscles driven an action at a time: the first `driven` axes take the action's
/// control points (p each, in order), the others hold zero.
#[derive(Clone, Debug)]
pub(crate) struct Muscles {
    axes: &'static [MuscleAxis],
    driven: usize,
    points: usize,
    /// The control points' arc lengths, ends included (p + 2, evenly spaced unless placed).
    knots: Vec<f64>,
    scale: f64,
    max_rate: f64,
    activations: Vec<MuscleActivation>,
    fields: Vec<Option<MuscleTorques>>,
}

/// The control points of a muscle the action does not drive; as many as the configs allow.
const HELD_AT_ZERO: [f64; 64] = [0.0; 64];

impl Muscles {
    /// `points` control points a muscle (at most 64), on a rod of rest length `length`, torque
    /// scale `scale`, rate limit `max_rate` per rebuild.
    pub(crate) fn new(axes: &'static [MuscleAxis], driven: usize, points: usize, length: f64, scale: f64, max_rate: f64) -> Self {
        assert!(driven <= axes.len() && points <= HELD_AT_ZERO.len());
        let knots = crate::rod::construction::linspace(0.0, length, points + 2);
        let mut m = Self { axes, driven, points, knots, scale, max_rate, activations: Vec::new(), fields: Vec::new() };
        m.reset();
        m
    }

    /// The interior control points placed at `fractions` of the rest length (p of them,
    /// increasing, inside (0, 1); checked by the configs that take them).
    pub(crate) fn with_knot_fractions(mut self, length: f64, fractions: &[f64]) -> Self {
        assert_eq!(fractions.len(), self.points);
        self.knots = std::iter::once(0.0).chain(fractions.iter().map(|f| f * length)).chain(std::iter::once(length)).collect();
        self
    }

    /// Values an action takes: p per driven muscle.
    pub(crate) fn action_dim(&self) -> usize {
        self.points * self.driven
    }

    /// Back to the start of an episode: every muscle at zero, no field built.
    pub(crate) fn reset(&mut self) {
        self.activations = vec![MuscleActivation::new(self.points, self.max_rate); self.axes.len()];
        self.fields = vec![None; self.axes.len()];
    }

    /// `steps` simulation steps under the requested control points. The benchmark applies its
    /// rebuild rule ([`MuscleActivation`]) at every simulation step: the held points step toward
    /// the request, rounded, so they may reach it only on the second step (or, rate limited,
    /// later), and each change rebuilds the field at that step's lengths. Steps are run one at
    /// a time while some muscle's points change, the rest in one [`Simulation::run`]. A rebuild
    /// replaces the simulation's forcing with `dissipation` (if any) and the fields.
    pub(crate) fn run(&mut self, sim: &mut Simulation, action: &[f64], steps: u64, dissipation: Option<ViscousDissipation>) -> Result<(), BlowUp> {
        let p = self.points;
        let mut left = steps;
        while left > 0 {
            let mut changed = false;
            for (d, &axis) in self.axes.iter().enumerate() {
                let request = if d < self.driven { &action[d * p..(d + 1) * p] } else { &HELD_AT_ZERO[..p] };
                if self.activations[d].request(request) {
                    self.fields[d] = MuscleTorques::at_knots(axis, &self.knots, self.activations[d].points(), self.scale);
                    changed = true;
                }
            }
            if changed {
                sim.clear_forcing();
                if let Some(nu) = dissipation {
                    sim.add_forcing(nu);
                }
                for f in self.fields.iter().flatten() {
                    sim.add_forcing(f.clone());
                }
                sim.run(1)?;
                left -= 1;
            } else {
                sim.run(left)?;
                left = 0;
            }
        }
        Ok(())
    }
}

/// numpy's sign: -1, 0 or 1.
fn sign(d: f64) -> f64 {
    if d > 0.0 {
        1.0
    } else if d < 0.0 {
        -1.0
    } else {
        0.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::rod::RodParams;

    #[test]
    fn torques_land_on_the_chosen_axis_and_vanish_at_zero_points() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        let m = MuscleTorques::new(MuscleAxis::Binormal, 0.1, &[0.5, -0.2, 0.1], 2.0).unwrap();
        m.apply(&mut rod, 0.0);
        assert!(rod.external_torques.x.iter().chain(&rod.external_torques.z).all(|&t| t == 0.0));
        let want = m.magnitudes_at(&rod.rest_lengths.iter().map(|l| l + 1e-14).collect::<Vec<_>>());
        for (t, w) in rod.external_torques.y.iter().zip(&want) {
            assert!((t - w).abs() <= 1e-12 * w.abs().max(1e-3), "{t} vs {w}");
        }
        // Applied again the field adds the same numbers (computed once).
        m.apply(&mut rod, 0.0);
        assert_eq!(rod.external_torques.y[3], 2.0 * m.magnitudes().unwrap()[3]);
        let z = MuscleTorques::new(MuscleAxis::Normal, 0.1, &[0.0, 0.0], 5.0).unwrap();
        assert!(z.magnitudes_at(&rod.lengths).iter().all(|&t| t == 0.0));
    }

    #[test]
    fn activation_rebuilds_on_change_only_and_limits_the_rate() {
        let mut a = MuscleActivation::new(2, f64::INFINITY);
        assert!(a.request(&[0.0, 0.0]), "the first request always builds");
        assert!(!a.request(&[0.0, 0.0]));
        assert!(a.request(&[0.3, -1.0]));
        assert_eq!(a.points(), &[0.3, -1.0]);
        let mut slow = MuscleActivation::new(1, 0.25);
        slow.request(&[1.0]);
        assert_eq!(slow.points(), &[0.25]);
        assert!(slow.request(&[1.0]));
        assert_eq!(slow.points(), &[0.5]);
    }

    #[test]
    fn placed_knots_pass_through_their_values_and_even_ones_are_the_default() {
        let even = MuscleTorques::new(MuscleAxis::Normal, 1.0, &[0.7, -0.3], 2.0).unwrap();
        let same = MuscleTorques::at_knots(MuscleAxis::Normal, &[0.0, 1.0 / 3.0, 2.0 / 3.0, 1.0], &[0.7, -0.3], 2.0).unwrap();
        let lengths = [0.05; 20];
        assert_eq!(even.magnitudes_at(&lengths), same.magnitudes_at(&lengths));
        // Knots at 0.4 and 0.9 of a 1 m arm: elements ending there carry alpha y_i; the tip, 0.
        let placed = MuscleTorques::at_knots(MuscleAxis::Normal, &[0.0, 0.4, 0.9, 1.0], &[0.7, -0.3], 2.0).unwrap();
        let m = placed.magnitudes_at(&[0.4, 0.5, 0.1]);
        for (got, want) in m.iter().zip([1.4, -0.6, 0.0]) {
            assert!((got - want).abs() < 1e-12, "{got} vs {want}");
        }
        assert_ne!(placed.magnitudes_at(&lengths), even.magnitudes_at(&lengths));
        assert!(MuscleTorques::at_knots(MuscleAxis::Normal, &[0.0, 0.5, 1.0], &[0.7, -0.3], 2.0).is_none(), "p + 2 knots");
        assert!(MuscleTorques::at_knots(MuscleAxis::Normal, &[0.0, 0.9, 0.4, 1.0], &[0.7, -0.3], 2.0).is_none(), "increasing");
    }
}
