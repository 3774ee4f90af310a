//! Frame invariance, property-tested: random rotations (axis, angle) and translations of random
//! deformed, moving states. Bounds from the round-off analysis in validation/src/invariance.rs.

use proptest::prelude::*;
use validation::invariance::{compare, moving_state};
use validation::states::rotation;

proptest! {
    #![proptest_config(ProptestConfig { cases: 96, ..ProptestConfig::default() })]

    #[test]
    fn strains_energies_and_loads_are_frame_invariant(
        ax in -1.0f64..1.0, ay in -1.0f64..1.0, az in -1.0f64..1.0,
        angle in 0.0f64..std::f64::consts::TAU,
        tx in -1.0f64..1.0, ty in -1.0f64..1.0, tz in -1.0f64..1.0,
        amp in 0.0f64..0.1,
        n in prop::sample::select(vec![10usize, 30, 57]),
        seed in any::<u64>(),
    ) {
        prop_assume!(ax * ax + ay * ay + az * az > 1e-4);
        let rod = moving_state(n, amp, seed);
        let inv = compare(&rod, &rotation([ax, ay, az], angle), [tx, ty, tz]);
        for (name, measured, bound) in &inv.figures {
            prop_assert!(measured <= bound, "{}: {:e} > bound {:e}", name, measured, bound);
        }
    }
}

/// The same comparison on a fixed sample, printed (the report's figures).
#[test]
fn fixed_sample_of_rigid_motions() {
    validation::invariance::sample(24).assert();
}

/// The checks can fail: a state whose directors are NOT rotated with it (a frame error) breaks
/// the strain invariance by far more than the bound.
#[test]
fn a_frame_error_is_detected() {
    let rod = moving_state(30, 0.05, 3);
    let r = rotation([0.3, -0.2, 0.9], 0.7);
    let mut wrong = validation::states::rigid_motion(&rod, &r, [0.0; 3]);
    wrong.director = rod.director.clone();
    let mut a = rod.clone();
    let _ = a.energies();
    let _ = wrong.energies();
    let d = (0..30).map(|k| { let (p, q) = (a.sigma.get(k), wrong.sigma.get(k)); (p[0]-q[0]).abs().max((p[1]-q[1]).abs()) }).fold(0.0, f64::max);
    let bound = compare(&rod, &r, [0.0; 3]).figures[0].2;
    assert!(d > 1e6 * bound, "{d:e} vs {bound:e}");
}
