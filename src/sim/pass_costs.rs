//! Time per pass of the AVX-512 step (the profile behind the README's cost breakdown), for
//! `examples/pass_costs.rs`. Each pass is its own non-inlined function, timed on copies of one
//! state: best of `rounds` x `reps` calls. A pass that repeats a rate update (kick) is run from
//! a fresh copy each round, so its rates never decay to subnormal numbers.

use super::Simulation;
use crate::integrator::kick_drift_lanes;
use crate::lanes::Avx512;
use std::time::Instant;

#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn forces(s: &mut Simulation) {
    crate::rod::internal_loads::compute_internal_forces_lanes::<Avx512, false>(&mut s.rod)
}

#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn torques(s: &mut Simulation) {
    crate::rod::internal_loads::compute_internal_torques_lanes::<Avx512, false>(&mut s.rod)
}

#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn external_loads(s: &mut Simulation) {
    s.apply_external_loads();
}

#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn kick_drift(s: &mut Simulation) {
    let b2 = s.blowup_radius * s.blowup_radius;
    std::hint::black_box(kick_drift_lanes::<Avx512>(&mut s.rod, 1e-9, &s.damper, s.base, b2));
}

#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn clamps_and_zeroing(s: &mut Simulation) {
    s.boundary.constrain_rates(&mut s.rod);
    s.boundary.constrain_values(&mut s.rod);
    s.zero_applied_loads(false);
}

#[target_feature(enable = "avx512f")]
#[inline(never)]
unsafe fn step_of_run(s: &mut Simulation) {
    let _ = std::hint::black_box(s.run_kernels::<Avx512>(100));
}

/// (pass, ns per call) on this CPU; `None` without AVX-512. The last row is a whole step of
/// [`Simulation::run`] (100 steps per call, divided by 100).
pub fn measure(sim: &Simulation, reps: usize, rounds: usize) -> Option<Vec<(&'static str, f64)>> {
    if !std::arch::is_x86_feature_detected!("avx512f") {
        return None;
    }
    type Pass = unsafe fn(&mut Simulation);
    let passes: [(&'static str, Pass, f64); 6] = [
        ("internal forces (element pass + node difference)", forces, 1.0),
        ("internal torques (Voronoi pass + element pass)", torques, 1.0),
        ("actuation and tip load", external_loads, 1.0),
        ("kick + damping + drift (fused node and element passes)", kick_drift, 1.0),
        ("base clamp and load zeroing", clamps_and_zeroing, 1.0),
        ("whole step of run()", step_of_run, 100.0),
    ];
    let mut out = Vec::new();
    for (name, pass, per) in passes {
        let mut best = f64::INFINITY;
        for _ in 0..rounds {
            let mut s = sim.clone();
            let start = Instant::now();
            for _ in 0..reps {
                // SAFETY: the CPU has AVX-512F (checked above).
                unsafe { pass(&mut s) };
            }
            best = best.min(start.elapsed().as_secs_f64());
        }
        out.push((name, best / (reps as f64 * per) * 1e9));
    }
    Some(out)
}
