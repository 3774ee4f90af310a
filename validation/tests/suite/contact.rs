//! Contact (`obstacles:`): against PyElastica 0.3.3 with a cylinder, a sphere and a wall (with
//! and without friction) and a moving cylinder. The checks and their tolerances are in
//! `validation/src/contact.rs`.

#[test]
fn contact_against_pyelastica() {
    validation::contact::references().assert();
}

/// Without obstacles the thesis model is untouched: the default config has none and writes no
/// `obstacles:` key.
#[test]
fn no_obstacles_leaves_the_thesis_config_unchanged() {
    let cfg = softrod::Config::thesis();
    assert!(cfg.obstacles.is_empty());
    assert!(softrod::Simulation::new(&cfg).unwrap().obstacles().is_empty());
    assert!(!cfg.to_yaml().contains("obstacles"), "an absent list is not written");
}

#[test]
fn propped_cantilever_converges_to_beam_theory() {
    validation::contact::propped_cantilever().assert();
}

#[test]
fn rotating_the_scene_rotates_the_result() {
    validation::contact::rotated_scene().assert();
}

#[test]
fn the_energy_change_of_an_elastic_contact_is_the_models() {
    validation::contact::bounce_energy_section().assert();
}

#[test]
fn a_rod_below_the_energy_barrier_does_not_tunnel() {
    validation::contact::tunnelling().assert();
}
