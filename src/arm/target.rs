//! Where the arm's target is: a fixed point, or the tracking case's moving target (the port's
//! `generate_trajectory`), in millimetres.
//!
//! The moving target, per axis a, is sampled at t_j = T' j / (N - 1) + t_0 (T' = 1.1 T, N =
//! rint(T' / dt), j the simulation step):
//!   x_a(t) = s_a A_a sin(2 pi f_a1 t) sin(2 pi f_a2 t) sin(2 pi f_a3 t) x 1000 (+ 0.4 on y),
//! with A = (0.8, 0.4, 0.8), signs s_a = +-1, frequencies f = U(2, 5) x 0.025 x v_scale (Hz) and
//! t_0 = U(0, 1) x 3600 s. The port computes in millimetres but adds the y offset as 0.4 (the
//! original code's metres): the box is x, z in [-800, 800] mm, y in [-399.6, 400.4] mm.

use crate::math;
use crate::rng::SplitMix64;
use crate::vec3::V3;
use std::f64::consts::PI;

/// The moving target's draws.
#[derive(Clone, Debug, PartialEq)]
pub struct TrackingPath {
    /// t_0 (s).
    pub offset: f64,
    /// f_a1, f_a2, f_a3 per axis (Hz).
    pub frequencies: [[f64; 3]; 3],
    /// s_a.
    pub signs: [f64; 3],
    /// T' = 1.1 T (s).
    pub end_time: f64,
    /// N, the samples of the path.
    pub samples: u64,
}

/// The port's target speed scale (`target_v_scale`).
pub const TARGET_SPEED_SCALE: f64 = 0.1;
const AMPLITUDE: [f64; 3] = [0.8, 0.4, 0.8];

impl TrackingPath {
    /// The draws in the port's order (t_0, then per axis three frequencies and a sign), from
    /// softrod's random stream.
    pub fn draw(rng: &mut SplitMix64, final_time: f64, dt: f64) -> Self {
        let offset = rng.next_f64() * 3600.0;
        let mut frequencies = [[0.0; 3]; 3];
        let mut signs = [0.0; 3];
        for a in 0..3 {
            for f in &mut frequencies[a] {
                *f = (2.0 + 3.0 * rng.next_f64()) * 0.025 * TARGET_SPEED_SCALE;
            }
            signs[a] = (rng.below(2) * 2) as f64 - 1.0;
        }
        Self::new(offset, frequencies, signs, final_time, dt)
    }

    /// A path from given draws (e.g. those the port's generator made).
    pub fn new(offset: f64, frequencies: [[f64; 3]; 3], signs: [f64; 3], final_time: f64, dt: f64) -> Self {
        let end_time = final_time * 1.1;
        let samples = (1.0 / dt * end_time).round_ties_even() as u64;
        Self { offset, frequencies, signs, end_time, samples }
    }

    /// The target at simulation step j (mm).
    pub fn at(&self, j: u64) -> V3 {
        let t = self.end_time * j as f64 / (self.samples - 1) as f64 + self.offset;
        let mut p = [0.0; 3];
        for a in 0..3 {
            let f = self.frequencies[a];
            p[a] = self.signs[a] * AMPLITUDE[a] * math::sin(2.0 * PI * f[0] * t) * math::sin(2.0 * PI * f[1] * t) * math::sin(2.0 * PI * f[2] * t) * 1000.0;
        }
        p[1] += 0.4;
        p
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stays_in_its_box_and_moves_smoothly() {
        let mut rng = SplitMix64::new(7);
        for _ in 0..20 {
            let p = TrackingPath::draw(&mut rng, 5.0, 2e-4);
            assert_eq!(p.samples, 27_500);
            assert!(p.signs.iter().all(|s| s.abs() == 1.0));
            assert!(p.frequencies.iter().flatten().all(|&f| (0.005..0.0125).contains(&f)));
            let mut last = p.at(0);
            for j in (0..25_000).step_by(50) {
                let x = p.at(j);
                assert!(x[0].abs() <= 800.0 && x[2].abs() <= 800.0 && (-399.6..=400.4).contains(&x[1]), "{x:?}");
                // |dx/dt| <= sum of the three frequencies' 2 pi f A 1000 (mm/s), over 50 steps.
                let step = ((x[0] - last[0]).powi(2) + (x[1] - last[1]).powi(2) + (x[2] - last[2]).powi(2)).sqrt();
                assert!(step <= 3.0 * 2.0 * PI * 0.0125 * 800.0 * 1.732 * 0.01 * 1.1 + 1e-9, "{step}");
                last = x;
            }
        }
    }
}
