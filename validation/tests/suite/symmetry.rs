//! Symmetries and conservation (validation::symmetry): mirror images and the 90-degree actuator
//! permutation (exact), zero loads at rest, linear momentum of a free rod.

use validation::symmetry;

#[test]
fn actuator_mirror_and_rotation_symmetries_are_exact() {
    symmetry::actuator_symmetries().assert();
}

#[test]
fn zero_internal_loads_at_rest() {
    symmetry::rest_loads().assert();
}

#[test]
fn free_rod_keeps_its_linear_momentum() {
    symmetry::free_momentum().assert();
}
