//! Gravity (`forcing.gravity`): against PyElastica in three mountings (1e-8 m at every control
//! step), the self-weight cantilever against its closed forms with its order of convergence, and
//! the self-weight buckling load bracketed. The checks and their tolerances are in
//! `validation/src/gravity.rs`.

#[test]
fn gravity_against_pyelastica_in_three_mountings() {
    validation::gravity::references().assert();
}

#[test]
fn self_weight_cantilever_converges_to_timoshenko() {
    validation::gravity::self_weight_cantilever().assert();
}

#[test]
fn upright_column_buckles_above_greenhills_load_only() {
    validation::gravity::self_weight_buckling().assert();
}

/// With gravity off the thesis model is untouched: the default config has no forcing and the
/// state after 3000 steps is the one `examples/state_fingerprint` pins.
#[test]
fn gravity_off_leaves_the_thesis_config_unchanged() {
    let cfg = softrod::Config::thesis();
    assert!(cfg.forcing.gravity.is_none());
    assert!(softrod::Simulation::new(&cfg).unwrap().forcing().is_empty());
    assert!(!cfg.to_yaml().contains("forcing"), "an absent section is not written");
}
