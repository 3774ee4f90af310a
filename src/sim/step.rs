//! `Simulation::step` and `Simulation::run`: the time step (docs/model.md), its dispatch to the
//! AVX-512, AVX2 or baseline kernels, and the leapfrog form of many steps.

use super::Simulation;
use crate::error::BlowUp;
use crate::integrator::{kick_and_damp_lanes, kinematic_step_lanes, KickDriftPasses};
use crate::rod::internal_loads::InternalLoadPasses;
use crate::lanes::Lane;

impl Simulation {
    /// One time step (docs/model.md):
    ///
    /// 1. x, Q half drift; t += dt/2; clamp values.
    /// 2. internal loads at the half step.
    /// 3. actuation (forces first follow their commands) and the tip load.
    /// 4. v, omega kick and damping (one fused pass), then clamp rates.
    /// 5. x, Q half drift; t += dt/2; clamp values.
    /// 6. record; zero external loads; blow-up check (every node finite and within 10 L of the base).
    ///
    /// The kernels ([`crate::lanes`]) are compiled three times, for AVX-512 (8 lanes), AVX2
    /// (4 lanes) and baseline instructions (1 lane), and picked at run time ([`crate::lanes::isa`]).
    /// Each lane does the scalar operations in the same order (fused multiply-adds in the default
    /// build, separately rounded ones with `pyelastica-bits`), so all give the same bits (tested).
    pub fn step(&mut self) -> Result<(), BlowUp> {
        match crate::lanes::isa() {
            // SAFETY: `isa()` found AVX-512F on this CPU.
            #[cfg(target_arch = "x86_64")]
            crate::lanes::Isa::Avx512 => unsafe { self.step_avx512() },
            // SAFETY: `isa()` found AVX2 and FMA on this CPU.
            #[cfg(target_arch = "x86_64")]
            crate::lanes::Isa::Avx2 => unsafe { self.step_avx2() },
            _ => self.step_kernels::<f64>(),
        }
        self.finish_step()
    }

    /// The step without the SIMD dispatch (baseline instructions); for the same-bits test.
    #[cfg(test)]
    pub(super) fn step_portable(&mut self) -> Result<(), BlowUp> {
        self.step_kernels::<f64>();
        self.finish_step()
    }

    /// The AVX2 step even where AVX-512 is available; for the same-bits test.
    #[cfg(all(test, target_arch = "x86_64"))]
    pub(super) fn step_avx2_only(&mut self) -> Result<(), BlowUp> {
        assert!(crate::lanes::has_avx2_fma());
        // SAFETY: checked just above.
        unsafe { self.step_avx2() };
        self.finish_step()
    }

    /// [`Self::run`] on baseline instructions and on AVX2; for the same-bits tests.
    #[cfg(test)]
    pub(crate) fn run_portable(&mut self, n: u64) -> Result<(), BlowUp> {
        self.run_kernels::<f64>(n)
    }

    #[cfg(all(test, target_arch = "x86_64"))]
    pub(super) fn run_avx2_only(&mut self, n: u64) -> Result<(), BlowUp> {
        assert!(crate::lanes::has_avx2_fma());
        // SAFETY: checked just above.
        unsafe { self.run_avx2(n, u64::MAX, &mut || false).map(|_| ()) }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn step_avx512(&mut self) {
        self.step_kernels::<crate::lanes::Avx512>();
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn step_avx2(&mut self) {
        self.step_kernels::<crate::lanes::Avx2>();
    }

    #[inline(always)]
    fn step_kernels<W: Lane>(&mut self) {
        let h = 0.5 * self.dt;
        kinematic_step_lanes::<W>(&mut self.rod, h);
        self.time += h;
        self.boundary.constrain_values(&mut self.rod);
        self.kick::<W, true>();
        kinematic_step_lanes::<W>(&mut self.rod, h);
        self.time += h;
        self.boundary.constrain_values(&mut self.rod);
        self.steps += 1;
    }

    /// The dynamic half of a step, at the half-step state: internal loads, actuation (forces
    /// first follow their commands) and the tip load, the fused kick + damping, clamped rates.
    /// `FULL` false skips the stores only diagnostics read (sigma, kappa, tau, a, alpha): the
    /// state's bits are the same either way.
    #[inline(always)]
    fn kick<W: Lane, const FULL: bool>(&mut self) {
        self.rod.compute_internal_loads_lanes::<W, FULL>();
        self.apply_external_loads();
        kick_and_damp_lanes::<W, FULL>(&mut self.rod, self.dt, &self.damper);
        self.boundary.constrain_rates(&mut self.rod);
    }

    /// The step's external loads: the forcing ([`Self::add_forcing`]), the obstacles' contact
    /// ([`Self::add_obstacle`]), then the actuation (forces first follow their commands), which
    /// writes the tip node and the last element.
    #[inline(always)]
    pub(super) fn apply_external_loads(&mut self) {
        let rod = &mut self.rod;
        for f in &self.forcing {
            f.apply(rod, self.time);
        }
        let applied = crate::contact::apply_all(&mut self.obstacles, rod, self.time);
        self.contact_wrote = applied.wrote;
        self.contact_steps += applied.touching as u64;
        self.actuation.update_forces();
        self.actuation.apply(rod);
    }

    /// Recording, zeroing of the external loads, blow-up check.
    fn finish_step(&mut self) -> Result<(), BlowUp> {
        if self.recorder.as_ref().is_some_and(|rec| rec.due(self.steps)) {
            self.record_sample(self.steps, self.time, 0.0);
        }
        self.rod.zero_external_loads();
        self.check_blowup(self.time)
    }

    /// Runs `n` steps with the current commands.
    ///
    /// The second half drift of each step and the first of the next are one full drift (they
    /// use the same v and omega, nothing happens between them): x += dt v,
    /// Q <- exp(-dt \[omega\]x) Q. That is the same scheme (position Verlet written as leapfrog),
    /// equal to [`Self::step`] repeated `n` times up to round-off (`run_equals_repeated_steps_to_round_off`),
    /// with one drift instead of two per step. Between drifts the state is at a half step: the
    /// blow-up check runs on half-step positions, and a recorder samples the full-step
    /// positions x + (dt/2) v without storing them, so recording does not change the run.
    /// After a blow-up error the state is the half-step one the check saw.
    pub fn run(&mut self, n: u64) -> Result<(), BlowUp> {
        self.run_until(n, u64::MAX, || false).map(|_| ())
    }

    /// [`Self::run`], asking `stop` every `every` steps whether to end early (Ctrl-C in the
    /// Python binding): when it says yes, the step in progress is the run's last (it ends with
    /// the half drift), so the state is exactly that of `run(k)` for the k steps done. Returns
    /// k (n when never stopped). The bits of an unstopped run are those of `run(n)`.
    pub fn run_until(&mut self, n: u64, every: u64, mut stop: impl FnMut() -> bool) -> Result<u64, BlowUp> {
        if n == 0 {
            return Ok(0);
        }
        let every = every.max(1);
        match crate::lanes::isa() {
            // SAFETY: `isa()` found AVX-512F on this CPU.
            #[cfg(target_arch = "x86_64")]
            crate::lanes::Isa::Avx512 => unsafe { self.run_avx512(n, every, &mut stop) },
            // SAFETY: `isa()` found AVX2 and FMA on this CPU.
            #[cfg(target_arch = "x86_64")]
            crate::lanes::Isa::Avx2 => unsafe { self.run_avx2(n, every, &mut stop) },
            _ => self.run_kernels_until::<f64>(n, every, &mut stop),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn run_avx512(&mut self, n: u64, every: u64, stop: &mut dyn FnMut() -> bool) -> Result<u64, BlowUp> {
        self.run_kernels_until::<crate::lanes::Avx512>(n, every, stop)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_avx2(&mut self, n: u64, every: u64, stop: &mut dyn FnMut() -> bool) -> Result<u64, BlowUp> {
        self.run_kernels_until::<crate::lanes::Avx2>(n, every, stop)
    }

    /// The leapfrog form of `n` steps on lanes `W` (never stopped).
    #[inline(always)]
    pub(super) fn run_kernels<W: Lane>(&mut self, n: u64) -> Result<(), BlowUp> {
        if n == 0 {
            return Ok(());
        }
        self.run_kernels_until::<W>(n, u64::MAX, &mut || false).map(|_| ())
    }

    /// The leapfrog form of up to `n >= 1` steps: half drift, n x (loads, kick, drift), with the
    /// last drift a half drift; `stop` is asked after every `every` steps (one comparison a step
    /// otherwise) and a yes makes the step in progress the last.
    #[inline(always)]
    fn run_kernels_until<W: Lane>(&mut self, n: u64, every: u64, stop: &mut dyn FnMut() -> bool) -> Result<u64, BlowUp> {
        let h = 0.5 * self.dt;
        let bound2 = self.blowup_radius * self.blowup_radius;
        kinematic_step_lanes::<W>(&mut self.rod, h);
        self.time += h;
        self.boundary.constrain_values(&mut self.rod);
        // The common step's passes, their streams set up once for all n steps (~10 % of a
        // step's instructions when set up every step).
        // SAFETY: no array of the rod or the damper is reallocated or dropped in this loop, and
        // the references into them made here between two runs of the passes (boundary
        // conditions, actuation, the full steps' kernels) end before the next run.
        let (mut loads, mut kick_drift) = unsafe {
            (
                InternalLoadPasses::<false>::new(&mut self.rod),
                KickDriftPasses::new(&mut self.rod, self.dt, &self.damper, self.base, bound2),
            )
        };
        let mut next_check = every;
        for i in 0..n {
            let mut last = i + 1 == n;
            if i + 1 == next_check {
                next_check = next_check.saturating_add(every);
                last |= stop();
            }
            let record = self.recorder.as_ref().is_some_and(|rec| rec.due(self.steps + 1));
            if !last && !record {
                // The common step: lean loads, then kick and drift fused (same bits as below).
                loads.run::<W>();
                self.apply_external_loads();
                let outside = kick_drift.run::<W>();
                self.boundary.constrain_rates(&mut self.rod);
                self.boundary.constrain_values(&mut self.rod);
                self.zero_applied_loads(i == 0);
                // Two halves, as PyElastica advances time (dt would round differently).
                self.time += h;
                self.time += h;
                self.steps += 1;
                if outside {
                    self.check_blowup(self.time - h)?;
                }
                continue;
            }
            // The diagnostics (strains, couples, accelerations) are stored on the last step, so
            // after `run` they describe its last step as after `step`.
            if last {
                self.kick::<W, true>();
            } else {
                self.kick::<W, false>();
            }
            self.zero_applied_loads(i == 0);
            if record {
                // The full step's x = x_half + h v, as the half drift would leave it.
                self.record_sample(self.steps + 1, self.time + h, h);
            }
            let rod = &mut self.rod;
            kinematic_step_lanes::<W>(rod, if last { h } else { self.dt });
            self.time += h;
            if !last {
                self.time += h;
            }
            self.boundary.constrain_values(rod);
            self.steps += 1;
            // Reported at the step's end (t - dt/2 while the positions are at a half step).
            self.check_blowup(if last { self.time } else { self.time - h })?;
            if last {
                return Ok(i + 1);
            }
        }
        Ok(n)
    }

    /// Zeroes the external loads after a step: all of them after the first step of a run (which
    /// may carry loads the caller set), afterwards exactly the footprint of what the step adds:
    /// the tip node's force and the last element's torque (the actuation, [`Footprint::Tip`]
    /// forcing), every node force when an obstacle was not pruned, or everything when some
    /// forcing is [`Footprint::Anywhere`].
    #[inline(always)]
    pub(super) fn zero_applied_loads(&mut self, all: bool) {
        if all || self.loads_anywhere {
            self.rod.zero_external_loads();
        } else {
            let n = self.rod.n;
            if self.contact_wrote {
                self.rod.external_forces.fill([0.0; 3]);
            } else {
                self.rod.external_forces.set(n, [0.0; 3]);
            }
            self.rod.external_torques.set(n - 1, [0.0; 3]);
        }
    }

}
