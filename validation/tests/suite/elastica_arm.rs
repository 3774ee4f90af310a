//! The Elastica RL benchmark's arm against its Gymnasium port (gym-softrobot 0.3.0): the
//! muscle torque field and whole episodes of cases 1 and 2. Checks and tolerances in
//! `validation/src/elastica_arm.rs`.

#[test]
fn muscle_torque_field_against_the_port() {
    validation::elastica_arm::muscle_torques().assert();
}

#[test]
fn episodes_against_the_port() {
    validation::elastica_arm::port_episodes().assert();
}

#[test]
fn pyelastica_pruning_skips_contact_on_tilted_cylinders() {
    validation::elastica_arm::pyelastica_pruning_skips_contact().assert();
}

/// The original benchmark's damping (PyElastica 0.2's `nu`) against PyElastica 0.2.4.
#[test]
fn viscous_dissipation_against_pyelastica_0_2() {
    validation::dissipation::against_pyelastica_0_2().assert();
}

#[test]
fn original_cases_episodes() {
    validation::elastica_original::original_episodes().assert();
}
