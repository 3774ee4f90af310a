//! Boundary conditions. The thesis robot is clamped at its base: PyElastica's `OneEndFixedBC`.

use crate::rod::Rod;
use crate::vec3::{M3, V3};

/// Holds node 0 and element 0's directors at their initial values, with zero rates.
#[derive(Clone, Debug)]
pub struct OneEndFixed {
    position: V3,
    director: M3,
}

impl OneEndFixed {
    /// Records the current x_0 and Q_0 as the clamped values.
    pub fn new(rod: &Rod) -> Self {
        Self { position: rod.position.get(0), director: rod.director.get(0) }
    }

    /// x_0 <- x_0(initial) ; Q_0 <- Q_0(initial).
    #[inline(always)]
    pub fn constrain_values(&self, rod: &mut Rod) {
        rod.position.set(0, self.position);
        rod.director.set(0, self.director);
    }

    /// v_0 <- 0 ; omega_0 <- 0.
    #[inline(always)]
    pub fn constrain_rates(&self, rod: &mut Rod) {
        rod.velocity.set(0, [0.0; 3]);
        rod.omega.set(0, [0.0; 3]);
    }
}
