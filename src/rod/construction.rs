//! Straight-rod construction, as PyElastica's `CosseratRod.straight_rod`.

use super::Rod;
use crate::error::ConfigError;
use crate::soa::{AlignedVec, Frames, Vectors};
use crate::vec3::{cross, norm, scale, V3};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Shear correction factor for a circular cross-section (Kaneko 1975), as PyElastica (0.3 on)
/// hard-codes it: the default of [`RodParams::shear_correction`]. PyElastica 0.1 used 4/3 and
/// 0.2 0.964.
pub const SHEAR_CORRECTION: f64 = 27.0 / 28.0;

/// Geometry and material of a straight, uniform rod (the `rod:` section of the YAML config).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RodParams {
    /// Number of elements n.
    pub n_elements: usize,
    /// Rod length L (m).
    pub length: f64,
    /// Cross-section radius r0 (m).
    pub radius: f64,
    /// Density rho (kg/m^3).
    pub density: f64,
    /// Young's modulus E (Pa).
    pub youngs_modulus: f64,
    /// Shear modulus G (Pa); None (absent in YAML) means E / 3 (Poisson ratio 0.5).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_modulus: Option<f64>,
    /// Shear correction factor alpha_c of the shear stiffnesses alpha_c G A; None (absent in YAML)
    /// means [`SHEAR_CORRECTION`] (27/28, PyElastica's since 0.3).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shear_correction: Option<f64>,
    /// Base position (m).
    pub start: V3,
    /// Rod axis direction d3 (normalised here).
    pub direction: V3,
    /// First director d1 (normalised here); must be perpendicular to `direction`.
    pub normal: V3,
}

/// Allowed range of `n_elements`.
pub const N_ELEMENTS_RANGE: std::ops::RangeInclusive<usize> = 2..=10_000;

fn positive_finite(field: &str, v: f64, what: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, format!("a finite number > 0 ({what})")))
    }
}

fn unit(field: &str, v: V3) -> Result<V3, ConfigError> {
    let n = norm(v);
    if !(v.iter().all(|x| x.is_finite()) && n > 1e-12) {
        return Err(ConfigError::new(field, format!("{v:?}"), "a finite, non-zero 3-vector"));
    }
    Ok(scale(v, 1.0 / n))
}

impl RodParams {
    /// The thesis rod: 10 cm, 9 mm radius, Eco-Flex 00-10 (E = 50 kPa, rho = 1040.5979 kg/m^3),
    /// 30 elements, base at the origin, axis +z, normal +y.
    pub fn thesis() -> Self {
        Self {
            n_elements: 30,
            length: 0.1,
            radius: 0.009,
            density: 1040.5979,
            youngs_modulus: 50_000.0,
            shear_modulus: None,
            shear_correction: None,
            start: [0.0; 3],
            direction: [0.0, 0.0, 1.0],
            normal: [0.0, 1.0, 0.0],
        }
    }

    /// Shear modulus in use: the given one, or E / (2 (1 + 0.5)).
    pub fn shear_modulus(&self) -> f64 {
        self.shear_modulus.unwrap_or(self.youngs_modulus / (2.0 * (1.0 + 0.5)))
    }

    /// Checks every field; the error names the field (prefixed `rod.`) and the allowed range.
    pub fn validate(&self) -> Result<(), ConfigError> {
        if !N_ELEMENTS_RANGE.contains(&self.n_elements) {
            return Err(ConfigError::new(
                "rod.n_elements",
                self.n_elements,
                format!("an integer in {}..={}", N_ELEMENTS_RANGE.start(), N_ELEMENTS_RANGE.end()),
            ));
        }
        positive_finite("rod.length", self.length, "m")?;
        positive_finite("rod.radius", self.radius, "m")?;
        positive_finite("rod.density", self.density, "kg/m^3")?;
        positive_finite("rod.youngs_modulus", self.youngs_modulus, "Pa")?;
        if let Some(c) = self.shear_correction {
            positive_finite("rod.shear_correction", c, "dimensionless, 27/28 for a circle")?;
        }
        if let Some(g) = self.shear_modulus {
            positive_finite("rod.shear_modulus", g, "Pa")?;
            // G = E / (2 (1 + nu)): an isotropic solid has nu in (-1, 0.5].
            let ratio = g / self.youngs_modulus;
            if !(MIN_SHEAR_RATIO..=MAX_SHEAR_RATIO).contains(&ratio) {
                return Err(ConfigError::new(
                    "rod.shear_modulus",
                    format!("{g:e} (G/E = {ratio:.4e})"),
                    format!("G/E in [{MIN_SHEAR_RATIO}, {MAX_SHEAR_RATIO}] (Poisson's ratio E/(2G) - 1 from 0.505 down to -0.95)"),
                ));
            }
        }
        if self.radius > self.length {
            return Err(ConfigError::new("rod.radius", self.radius, format!("at most rod.length = {} m (the rod model is for slender rods)", self.length)));
        }
        let far = MAX_START_LENGTHS * self.length;
        if !self.start.iter().all(|x| x.is_finite() && x.abs() <= far) {
            return Err(ConfigError::new(
                "rod.start",
                format!("{:?}", self.start),
                format!("a finite 3-vector within {MAX_START_LENGTHS} rod lengths ({far} m) of the origin (farther, round-off of the coordinates eats the strains)"),
            ));
        }
        let d = unit("rod.direction", self.direction)?;
        let p = unit("rod.normal", self.normal)?;
        let c = crate::vec3::dot(d, p);
        if c.abs() > 1e-9 {
            return Err(ConfigError::new(
                "rod.normal",
                format!("{:?} (cosine with rod.direction = {c:.3e})", self.normal),
                "a vector perpendicular to rod.direction (|cos| <= 1e-9)",
            ));
        }
        Ok(())
    }
}

/// Smallest and largest G / E accepted: Poisson's ratio from 0.505 (incompressible, with a margin
/// for rounding) down to -0.95.
pub const MIN_SHEAR_RATIO: f64 = 0.3322;
/// Largest shear-to-Young's modulus ratio accepted (G = E/3 for an incompressible material).
pub const MAX_SHEAR_RATIO: f64 = 10.0;
/// Farthest base from the origin, in rod lengths: there the coordinates' round-off is 2e-13 L.
pub const MAX_START_LENGTHS: f64 = 1000.0;

/// numpy.linspace(a, b, num) for one component, with numpy's rounding (so rest lengths match).
pub(crate) fn linspace(a: f64, b: f64, num: usize) -> Vec<f64> {
    let div = (num - 1) as f64;
    let delta = b - a;
    let step = delta / div;
    let mut y: Vec<f64> = (0..num)
        .map(|k| if step == 0.0 { (k as f64) / div * delta } else { k as f64 * step })
        .map(|v| v + a)
        .collect();
    y[num - 1] = b;
    y
}

impl Rod {
    /// A straight rod at rest, built as PyElastica builds it (same rounding of every rest quantity).
    pub fn straight(p: &RodParams) -> Result<Rod, ConfigError> {
        p.validate()?;
        let n = p.n_elements;
        let direction = unit("rod.direction", p.direction)?;
        let normal = unit("rod.normal", p.normal)?;

        let end: V3 = std::array::from_fn(|i| p.start[i] + direction[i] * p.length);
        let comps: Vec<Vec<f64>> = (0..3).map(|i| linspace(p.start[i], end[i], n + 1)).collect();
        let position = Vectors { x: comps[0][..].into(), y: comps[1][..].into(), z: comps[2][..].into() };

        let mut rest_lengths = vec![0.0; n];
        let mut director = Frames::zeros(n);
        for k in 0..n {
            let d = crate::vec3::sub(position.get(k + 1), position.get(k));
            let l = norm(d);
            rest_lengths[k] = l;
            let t = [d[0] / l, d[1] / l, d[2] / l];
            director.set(k, [normal, cross(t, normal), t]);
        }

        let r = p.radius;
        let a0 = PI * r * r;
        let i1 = a0 * a0 / (4.0 * PI);
        let i3 = 2.0 * i1;
        let e = p.youngs_modulus;
        let g = p.shear_modulus();

        let inertia = Vectors::from_fn(n, |k| {
            let rl = p.density * rest_lengths[k];
            [i1 * rl, i1 * rl, i3 * rl]
        });
        let inv_inertia = Vectors::from_fn(n, |k| {
            let j = inertia.get(k);
            [1.0 / j[0], 1.0 / j[1], 1.0 / j[2]]
        });
        let alpha_c = p.shear_correction.unwrap_or(SHEAR_CORRECTION);
        let shear_matrix = Vectors::from_fn(n, |_| [alpha_c * g * a0, alpha_c * g * a0, e * a0]);
        let bend_element = [e * i1, e * i1, g * i3];
        let bend_matrix = Vectors::from_fn(n - 1, |k| {
            let (la, lb) = (rest_lengths[k], rest_lengths[k + 1]);
            std::array::from_fn(|i| (bend_element[i] * lb + bend_element[i] * la) / (lb + la))
        });
        let rest_voronoi_lengths: Vec<f64> =
            (0..n - 1).map(|k| 0.5 * (rest_lengths[k + 1] + rest_lengths[k])).collect();
        let volume: Vec<f64> = rest_lengths.iter().map(|&l| PI * r.powi(2) * l).collect();
        let mut mass = vec![0.0; n + 1];
        for k in 0..n {
            let half = 0.5 * p.density * volume[k];
            mass[k] += half;
            mass[k + 1] += half;
        }

        let mut rod = Rod {
            n,
            velocity: Vectors::zeros(n + 1),
            position,
            director,
            omega: Vectors::zeros(n),
            volume_over_pi: volume.iter().map(|v| v / PI).collect(),
            inv_rest_lengths: rest_lengths.iter().map(|l| 1.0 / l).collect(),
            inv_rest_voronoi_lengths: rest_voronoi_lengths.iter().map(|l| 1.0 / l).collect(),
            inv_mass: mass.iter().map(|m| 1.0 / m).collect(),
            volume: volume.into(),
            mass: mass.into(),
            rest_lengths: rest_lengths.into(),
            rest_voronoi_lengths: rest_voronoi_lengths.into(),
            inertia,
            inv_inertia,
            shear_matrix,
            bend_matrix,
            rest_sigma: Vectors::zeros(n),
            rest_kappa: Vectors::zeros(n - 1),
            lengths: AlignedVec::zeros(n),
            tangents: Vectors::zeros(n),
            dilatation: AlignedVec::zeros(n),
            voronoi_dilatation: AlignedVec::zeros(n - 1),
            dilatation_rate: AlignedVec::zeros(n),
            sigma: Vectors::zeros(n),
            kappa: Vectors::zeros(n - 1),
            internal_stress: Vectors::zeros(n),
            internal_couple: Vectors::zeros(n - 1),
            internal_forces: Vectors::zeros(n + 1),
            internal_torques: Vectors::zeros(n),
            external_forces: Vectors::zeros(n + 1),
            external_torques: Vectors::zeros(n),
            acceleration: Vectors::zeros(n + 1),
            alpha: Vectors::zeros(n),
            local_tangent: Vectors::zeros(n),
            inv_dilatation: AlignedVec::filled(1.0, n),
            global_stress_padded: Vectors::zeros(n + 2),
            couple_padded: Vectors::zeros(n + 1),
            transport_padded: Vectors::zeros(n + 1),
        };
        // As PyElastica's constructor: strains of the initial state (rest strains stay zero).
        super::strains::compute_shear_stretch_strains(&mut rod);
        super::strains::compute_bending_twist_strains(&mut rod);
        Ok(rod)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    /// The thesis' printed matrices for the last element (docs/model.md), to 8 digits.
    #[test]
    fn thesis_matrices_of_the_last_element() {
        let rod = Rod::straight(&RodParams::thesis()).unwrap();
        let s = rod.shear_matrix.get(rod.n - 1);
        let b = rod.bend_matrix.get(rod.n - 2);
        for (got, want) in s.iter().zip([4.08968044, 4.08968044, 12.72345025]) {
            assert_relative_eq!(*got, want, max_relative = 5e-9);
        }
        for (got, want) in b.iter().zip([2.5765e-4, 2.5765e-4, 1.7177e-4]) {
            assert_relative_eq!(*got, want, max_relative = 5e-5); // the thesis prints 5 digits
        }
        // PyElastica's values (reference results.json, exp0) to round-off.
        assert_relative_eq!(s[0], 4.089680436548141, max_relative = 1e-15);
        assert_relative_eq!(s[2], 12.723450247038661, max_relative = 1e-15);
        assert_relative_eq!(b[0], 0.00025764986750253285, max_relative = 1e-15);
        assert_relative_eq!(b[2], 0.00017176657833502192, max_relative = 1e-15);
    }

    #[test]
    fn thesis_masses_inertia_and_frame() {
        let rod = Rod::straight(&RodParams::thesis()).unwrap();
        assert_eq!(rod.director.get(0), [[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]);
        // results.json exp0: node masses first, second, last; total; last inertia.
        assert_relative_eq!(rod.mass[0], 0.00044133318692743043, max_relative = 1e-15);
        assert_relative_eq!(rod.mass[1], 0.0008826663738548609, max_relative = 1e-15);
        assert_relative_eq!(rod.mass[30], 0.00044133318692742956, max_relative = 1e-15);
        assert_relative_eq!(rod.total_mass(), 0.026479991215645825, max_relative = 1e-14);
        let j = rod.inertia.get(29);
        assert_relative_eq!(j[0], 1.7873994070560895e-08, max_relative = 1e-15);
        assert_relative_eq!(j[2], 3.574798814112179e-08, max_relative = 1e-15);
        assert_relative_eq!(rod.rest_lengths[0], 0.1 / 30.0, max_relative = 1e-14);
    }

    #[test]
    fn rest_state_has_zero_strain() {
        let rod = Rod::straight(&RodParams::thesis()).unwrap();
        for s in rod.sigma.to_vec() {
            for x in s {
                assert!(x.abs() < 1e-12);
            }
        }
        assert!(rod.kappa.to_vec().iter().all(|k| *k == [0.0; 3]));
    }

    #[test]
    fn bad_geometry_is_rejected_with_the_field_name() {
        let mut p = RodParams::thesis();
        p.normal = [0.0, 0.3, 1.0];
        assert_eq!(Rod::straight(&p).unwrap_err().field, "rod.normal");
        let mut p = RodParams::thesis();
        p.direction = [0.0; 3];
        assert_eq!(Rod::straight(&p).unwrap_err().field, "rod.direction");
        let mut p = RodParams::thesis();
        p.n_elements = 1;
        assert_eq!(Rod::straight(&p).unwrap_err().field, "rod.n_elements");
        let mut p = RodParams::thesis();
        p.radius = f64::NAN;
        assert_eq!(Rod::straight(&p).unwrap_err().field, "rod.radius");
    }
}
