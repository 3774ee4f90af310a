//! Energy (validation::energy): conservation without damping, the model's power budget, and
//! decay with damping.

use validation::energy;

#[test]
fn axial_vibration_conserves_the_exact_energy_to_second_order() {
    energy::axial_conservation().assert();
}

#[test]
fn undamped_arc_energy_budget() {
    energy::budget().assert();
}

#[test]
fn damped_energy_decays() {
    energy::damped_decay().assert();
}
