//! Geometry of the current state: element lengths, tangents, dilatations and their rates.

use super::Rod;
use crate::lanes::{dot3 as dot, Lane};

/// The geometry of one element (or one lane of elements).
#[derive(Clone, Copy)]
pub struct ElementGeometry<L> {
    /// Current length l.
    pub length: L,
    /// Unit tangent t = (x_(k+1) - x_k) / l.
    pub tangent: [L; 3],
    /// Dilatation e = l / l0.
    pub dilatation: L,
    /// Rate of dilatation.
    pub dilatation_rate: L,
    /// 1 / l.
    pub inv_length: L,
}

/// l = |x1 - x0| + 1e-14 (PyElastica's guard) ; t = (x1 - x0) / l ; e = l / l0 ;
/// de/dt = (x1 - x0).(v1 - v0) / (l l0), with the numerator expanded as PyElastica does:
/// x0.v0 + x1.v1 - x0.v1 - x1.v0 (in the default (fma) build: (x1 - x0).(v1 - v0), fewer roundings
/// and no cancellation between the four products). (The radius, sqrt(V / (pi l)), is [`Rod::radius`]: only the
/// actuation reads it, at one element.)
#[inline(always)]
pub fn element_geometry<L: Lane>(x0: [L; 3], x1: [L; 3], v0: [L; 3], v1: [L; 3], inv_l0: L) -> ElementGeometry<L> {
    let (dx, dy, dz) = (x1[0] - x0[0], x1[1] - x0[1], x1[2] - x0[2]);
    let length = dot([dx, dy, dz], [dx, dy, dz]).sqrt() + L::splat(1e-14);
    let il = L::splat(1.0) / length;
    #[cfg(feature = "pyelastica-bits")]
    let stretch_rate = {
        let (x0v0, x1v1, x0v1, x1v0) = (dot(x0, v0), dot(x1, v1), dot(x0, v1), dot(x1, v0));
        x0v0 + x1v1 - x0v1 - x1v0
    };
    #[cfg(not(feature = "pyelastica-bits"))]
    let stretch_rate = dot([dx, dy, dz], [v1[0] - v0[0], v1[1] - v0[1], v1[2] - v0[2]]);
    ElementGeometry {
        length,
        tangent: [dx * il, dy * il, dz * il],
        dilatation: length * inv_l0,
        dilatation_rate: stretch_rate * il * inv_l0,
        inv_length: il,
    }
}


/// eps = ((l_k + l_(k+1)) / 2) / D0_k.
#[inline(always)]
pub fn voronoi_dilatation<L: Lane>(l_k: L, l_next: L, inv_d0: L) -> L {
    L::splat(0.5) * (l_next + l_k) * inv_d0
}

/// Lengths, tangents, dilatations, their rates and the Voronoi dilatations of the rod
/// (one element at a time; the stepper computes them inside its fused force pass).
pub fn compute_geometry(rod: &mut Rod) {
    let n = rod.n;
    for k in 0..n {
        let g = element_geometry(
            rod.position.get(k),
            rod.position.get(k + 1),
            rod.velocity.get(k),
            rod.velocity.get(k + 1),
            rod.inv_rest_lengths[k],
        );
        rod.lengths[k] = g.length;
        rod.tangents.set(k, g.tangent);
        rod.dilatation[k] = g.dilatation;
        rod.dilatation_rate[k] = g.dilatation_rate;
    }
    for k in 0..n - 1 {
        rod.voronoi_dilatation[k] = voronoi_dilatation(rod.lengths[k], rod.lengths[k + 1], rod.inv_rest_voronoi_lengths[k]);
    }
}

#[cfg(test)]
mod tests {
    use crate::rod::{Rod, RodParams};

    #[test]
    fn uniform_stretch_gives_uniform_dilatation_and_smaller_radius() {
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        for z in &mut rod.position.z {
            *z *= 1.01;
        }
        super::compute_geometry(&mut rod);
        // Every length carries PyElastica's +1e-14 m guard: a relative offset of 1e-14 / l0 = 3e-12.
        let guard = 1e-14 / rod.rest_lengths[0];
        for k in 0..rod.n {
            assert!((rod.dilatation[k] - 1.01).abs() < 2.0 * guard);
            // Volume conservation: r = r0 / sqrt(e).
            assert!((rod.radius(k) - 0.009 / 1.01f64.sqrt()).abs() < 0.009 * guard);
            assert!((rod.tangents.z[k] - 1.0).abs() < 2.0 * guard && rod.tangents.x[k] == 0.0);
        }
        for eps in &rod.voronoi_dilatation {
            assert!((eps - 1.01).abs() < 2.0 * guard);
        }
    }

    #[test]
    fn dilatation_rate_of_a_uniform_stretching_motion() {
        // x_j(t) = (1 + g t) x_j(0): de/dt = g at t = 0.
        let mut rod = Rod::straight(&RodParams::thesis()).unwrap();
        let g = 0.3;
        for j in 0..=rod.n {
            rod.velocity.z[j] = g * rod.position.z[j];
        }
        super::compute_geometry(&mut rod);
        for r in &rod.dilatation_rate {
            assert!((r - g).abs() < 1e-9, "{r}");
        }
    }
}
