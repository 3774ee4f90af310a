//! Domain randomisation: every episode runs on a model whose Young's modulus, damping constant,
//! density and actuator gain are the config's times factors drawn uniformly from the ranges of
//! the `domain_randomization:` section, and the observed node positions carry Gaussian sensor
//! noise. The draws come from their own stream of the reset seed, so the same seed gives the
//! same model (and the targets are drawn as without randomisation).
//!
//! ```yaml
//! domain_randomization:
//!   youngs_modulus: [0.8, 1.2]   # factor on rod.youngs_modulus (and the shear modulus with it)
//!   damping: [0.5, 2.0]          # factor on damping.constant
//!   density: [0.9, 1.1]          # factor on rod.density
//!   actuator_gain: [0.8, 1.2]    # factor on every actuator force (rate and maximum alike)
//!   observation_noise: 1.0e-4    # m, standard deviation on each observed node coordinate
//! ```

use crate::rng::SplitMix64;
use crate::config::Config;
use crate::error::ConfigError;
use serde::{Deserialize, Serialize};

/// The `domain_randomization:` section; an absent range means the factor 1.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DomainRandomization {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Range of the factor on Young's (and the shear) modulus.
    pub youngs_modulus: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Range of the factor on the damping constant.
    pub damping: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Range of the factor on the density.
    pub density: Option<[f64; 2]>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Range of the factor on every actuator force (rate and clamp).
    pub actuator_gain: Option<[f64; 2]>,
    /// m, standard deviation of the noise on each observed node coordinate (0: none).
    #[serde(default)]
    pub observation_noise: f64,
}

/// The factors of one randomised model.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ModelFactors {
    /// Factor on Young's and the shear modulus.
    pub youngs_modulus: f64,
    /// Factor on the damping constant.
    pub damping: f64,
    /// Factor on the density.
    pub density: f64,
    /// Factor on the actuator forces.
    pub actuator_gain: f64,
}

impl ModelFactors {
    /// The nominal model.
    pub const NOMINAL: Self = Self { youngs_modulus: 1.0, damping: 1.0, density: 1.0, actuator_gain: 1.0 };
}

/// Largest factor range accepted (a factor of 10 either way already leaves the material family).
pub const MAX_FACTOR: f64 = 10.0;
/// Largest observation noise accepted, m (a tenth of the thesis rod's length).
pub const MAX_NOISE: f64 = 0.01;

/// The random stream of the model draws, per reset seed.
const MODEL_STREAM: u64 = 0x6d6f_6465_6c;

impl DomainRandomization {
    /// Each range finite with 1/10 <= lo <= hi <= 10, the noise in [0, 0.01] m, and the config
    /// valid at the low and the high corner of every range.
    pub fn validate(&self, cfg: &Config) -> Result<(), ConfigError> {
        for (name, r) in self.ranges() {
            if let Some([lo, hi]) = r {
                if !(lo.is_finite() && hi.is_finite() && (1.0 / MAX_FACTOR..=MAX_FACTOR).contains(&lo) && (lo..=MAX_FACTOR).contains(&hi)) {
                    return Err(ConfigError::new(
                        format!("domain_randomization.{name}"),
                        format!("[{lo}, {hi}]"),
                        format!("[lo, hi] with {} <= lo <= hi <= {MAX_FACTOR} (factors on the nominal value)", 1.0 / MAX_FACTOR),
                    ));
                }
            }
        }
        let s = self.observation_noise;
        if !(s.is_finite() && (0.0..=MAX_NOISE).contains(&s)) {
            return Err(ConfigError::new("domain_randomization.observation_noise", s, format!("a number in [0, {MAX_NOISE}] (m, standard deviation)")));
        }
        let corner = |pick: fn([f64; 2]) -> f64| {
            let f = |r: Option<[f64; 2]>| r.map(pick).unwrap_or(1.0);
            ModelFactors { youngs_modulus: f(self.youngs_modulus), damping: f(self.damping), density: f(self.density), actuator_gain: f(self.actuator_gain) }
        };
        for (which, factors) in [("low", corner(|r| r[0])), ("high", corner(|r| r[1]))] {
            apply(cfg, &factors).validate().map_err(|e| {
                ConfigError::new(format!("domain_randomization ({which} ends of the ranges): {}", e.field), e.value, e.allowed)
            })?;
        }
        Ok(())
    }

    fn ranges(&self) -> [(&'static str, Option<[f64; 2]>); 4] {
        [("youngs_modulus", self.youngs_modulus), ("damping", self.damping), ("density", self.density), ("actuator_gain", self.actuator_gain)]
    }

    /// The model of the episode reset with `seed`: four uniform draws, in the order E, damping,
    /// density, gain (drawn even for an absent range, so one range does not shift the others).
    pub fn model_for_seed(&self, seed: u64) -> ModelFactors {
        self.draw(&mut Self::stream(seed))
    }

    pub(crate) fn stream(seed: u64) -> SplitMix64 {
        SplitMix64::stream(seed, MODEL_STREAM)
    }

    pub(crate) fn draw(&self, rng: &mut SplitMix64) -> ModelFactors {
        let mut f = |r: Option<[f64; 2]>| {
            let u = rng.next_f64();
            r.map(|[lo, hi]| lo + (hi - lo) * u).unwrap_or(1.0)
        };
        ModelFactors { youngs_modulus: f(self.youngs_modulus), damping: f(self.damping), density: f(self.density), actuator_gain: f(self.actuator_gain) }
    }
}

/// `cfg` with the model factors applied (E and G together, so Poisson's ratio is kept), and
/// without its randomisation section.
pub fn apply(cfg: &Config, f: &ModelFactors) -> Config {
    let mut c = cfg.clone();
    c.domain_randomization = None;
    c.rod.youngs_modulus *= f.youngs_modulus;
    c.rod.shear_modulus = c.rod.shear_modulus.map(|g| g * f.youngs_modulus);
    c.damping.constant *= f.damping;
    c.rod.density *= f.density;
    c.actuation.rate_per_step *= f.actuator_gain;
    c.actuation.max_force *= f.actuator_gain;
    c
}

/// A standard normal draw (Box-Muller, the cosine branch): two uniforms per draw.
pub(crate) fn standard_normal(rng: &mut SplitMix64) -> f64 {
    let u1 = 1.0 - rng.next_f64(); // (0, 1]: ln is finite
    let u2 = rng.next_f64();
    (-2.0 * crate::math::ln(u1)).sqrt() * crate::math::cos(std::f64::consts::TAU * u2)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn section() -> DomainRandomization {
        DomainRandomization { youngs_modulus: Some([0.8, 1.2]), damping: Some([0.5, 2.0]), density: None, actuator_gain: Some([0.9, 1.1]), observation_noise: 1e-4 }
    }

    #[test]
    fn draws_are_in_range_and_a_function_of_the_seed() {
        let dr = section();
        for seed in 0..200 {
            let m = dr.model_for_seed(seed);
            assert!((0.8..=1.2).contains(&m.youngs_modulus) && (0.5..=2.0).contains(&m.damping));
            assert!((0.9..=1.1).contains(&m.actuator_gain));
            assert_eq!(m.density, 1.0, "an absent range is the factor 1");
            assert_eq!(m, dr.model_for_seed(seed));
        }
        assert_ne!(dr.model_for_seed(0), dr.model_for_seed(1));
    }

    #[test]
    fn apply_scales_the_right_fields() {
        let cfg = Config::thesis();
        let f = ModelFactors { youngs_modulus: 1.2, damping: 2.0, density: 0.9, actuator_gain: 0.5 };
        let c = apply(&cfg, &f);
        assert_eq!(c.rod.youngs_modulus, cfg.rod.youngs_modulus * 1.2);
        assert_eq!(c.damping.constant, cfg.damping.constant * 2.0);
        assert_eq!(c.rod.density, cfg.rod.density * 0.9);
        assert_eq!((c.actuation.rate_per_step, c.actuation.max_force), (cfg.actuation.rate_per_step * 0.5, cfg.actuation.max_force * 0.5));
        assert_eq!(apply(&cfg, &ModelFactors::NOMINAL), cfg);
    }

    #[test]
    fn bad_sections_name_the_field_and_the_range() {
        let cfg = Config::thesis();
        let mut dr = section();
        dr.damping = Some([2.0, 0.5]);
        assert!(dr.validate(&cfg).unwrap_err().to_string().contains("domain_randomization.damping"));
        let mut dr = section();
        dr.youngs_modulus = Some([f64::NAN, 1.0]);
        assert!(dr.validate(&cfg).unwrap_err().to_string().contains("domain_randomization.youngs_modulus"));
        let mut dr = section();
        dr.observation_noise = -1.0;
        assert!(dr.validate(&cfg).unwrap_err().to_string().contains("observation_noise"));
        assert!(section().validate(&cfg).is_ok());
    }

    #[test]
    fn normal_draws_have_unit_variance() {
        let mut rng = SplitMix64::new(5);
        let n = 20000;
        let xs: Vec<f64> = (0..n).map(|_| standard_normal(&mut rng)).collect();
        let mean = xs.iter().sum::<f64>() / n as f64;
        let var = xs.iter().map(|x| (x - mean).powi(2)).sum::<f64>() / (n - 1) as f64;
        // Standard errors: mean 1/sqrt(n) = 0.007, variance sqrt(2/n) = 0.01; 4 sigma.
        assert!(mean.abs() < 0.03 && (var - 1.0).abs() < 0.04, "mean {mean}, variance {var}");
    }
}
