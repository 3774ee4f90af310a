//! Time per pass of one step (the profile behind docs/performance.md's cost breakdown), for
//! `examples/probes/pass_costs.rs`, with the kernels this CPU runs (AVX-512 or AVX2 + FMA). Each pass is
//! its own non-inlined function, timed on copies of one state: best of `rounds` x `reps` calls.
//! A pass that repeats a rate update (kick) is run from a fresh copy each round, so its rates
//! never decay to subnormal numbers.

use super::Simulation;
use std::time::Instant;

type Pass = unsafe fn(&mut Simulation);

/// The passes of a step for one lane width, each compiled with that width's target features.
macro_rules! passes_for {
    ($module:ident, $lane:ty, $features:literal) => {
        mod $module {
            use super::super::Simulation;
            use crate::integrator::kick_drift_lanes;

            #[target_feature(enable = $features)]
            #[inline(never)]
            pub unsafe fn forces(s: &mut Simulation) {
                crate::rod::internal_loads::compute_internal_forces_lanes::<$lane, false>(&mut s.rod)
            }

            #[target_feature(enable = $features)]
            #[inline(never)]
            pub unsafe fn torques(s: &mut Simulation) {
                crate::rod::internal_loads::compute_internal_torques_lanes::<$lane, false>(&mut s.rod)
            }

            #[target_feature(enable = $features)]
            #[inline(never)]
            pub unsafe fn external_loads(s: &mut Simulation) {
                s.apply_external_loads();
            }

            #[target_feature(enable = $features)]
            #[inline(never)]
            pub unsafe fn kick_drift(s: &mut Simulation) {
                let b2 = s.blowup_radius * s.blowup_radius;
                std::hint::black_box(kick_drift_lanes::<$lane>(&mut s.rod, 1e-9, &s.damper, s.base, b2));
            }

            #[target_feature(enable = $features)]
            #[inline(never)]
            pub unsafe fn clamps_and_zeroing(s: &mut Simulation) {
                s.boundary.constrain_rates(&mut s.rod);
                s.boundary.constrain_values(&mut s.rod);
                s.zero_applied_loads(false);
            }

            #[target_feature(enable = $features)]
            #[inline(never)]
            pub unsafe fn step_of_run(s: &mut Simulation) {
                let _ = std::hint::black_box(s.run_kernels::<$lane>(100));
            }
        }
    };
}

passes_for!(avx512, crate::lanes::Avx512, "avx512f");
passes_for!(avx2, crate::lanes::Avx2, "avx2,fma");

/// The kernels [`Simulation::run`] picks on this CPU, and their passes; `None` on a CPU with
/// neither AVX-512 nor AVX2 + FMA.
fn passes() -> Option<(&'static str, [(&'static str, Pass, f64); 6])> {
    macro_rules! table {
        ($m:ident) => {
            [
                ("internal forces (element pass + node difference)", $m::forces as Pass, 1.0),
                ("internal torques (Voronoi pass + element pass)", $m::torques, 1.0),
                ("actuation and tip load", $m::external_loads, 1.0),
                ("kick + damping + drift (fused node and element passes)", $m::kick_drift, 1.0),
                ("base clamp and load zeroing", $m::clamps_and_zeroing, 1.0),
                ("whole step of run()", $m::step_of_run, 100.0),
            ]
        };
    }
    match crate::lanes::isa() {
        crate::lanes::Isa::Avx512 => Some(("avx512", table!(avx512))),
        crate::lanes::Isa::Avx2 => Some(("avx2", table!(avx2))),
        crate::lanes::Isa::Scalar => None,
    }
}

/// (kernels, [(pass, ns per call)]) on this CPU; `None` without AVX-512 or AVX2 + FMA. The
/// last row is a whole step of [`Simulation::run`] (100 steps per call, divided by 100).
pub fn measure(sim: &Simulation, reps: usize, rounds: usize) -> Option<(&'static str, Vec<(&'static str, f64)>)> {
    let (kernels, passes) = passes()?;
    let mut out = Vec::new();
    for (name, pass, per) in passes {
        let mut best = f64::INFINITY;
        for _ in 0..rounds {
            let mut s = sim.clone();
            let start = Instant::now();
            for _ in 0..reps {
                // SAFETY: `passes` chose kernels whose target features this CPU has.
                unsafe { pass(&mut s) };
            }
            best = best.min(start.elapsed().as_secs_f64());
        }
        out.push((name, best / (reps as f64 * per) * 1e9));
    }
    Some((kernels, out))
}
