//! A simulation: rod + actuation + damping + boundary condition + time stepping + recording.
#![warn(missing_docs)]

use crate::actuation::{Actuation, MAX_ACTUATORS};
use crate::boundary::OneEndFixed;
use crate::config::Config;
use crate::damping::AnalyticalLinearDamper;
use crate::error::{BlowUp, BlowUpReason, ConfigError};
use crate::forcing::{Footprint, Forcing, Gravity};
use crate::integrator::{kick_and_damp_lanes, kinematic_step_lanes, KickDriftPasses};
use crate::rod::internal_loads::InternalLoadPasses;
use crate::lanes::Lane;
use crate::rod::Rod;
use crate::vec3::{sub, V3};
use std::sync::Arc;

/// One recorded sample.
#[derive(Clone, Debug, PartialEq)]
pub struct Sample {
    /// Steps completed.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Tip position (m).
    pub tip_position: V3,
    /// Tip velocity (m/s).
    pub tip_velocity: V3,
    /// Actuator forces during the last step (first `count` entries used).
    pub forces: [f64; MAX_ACTUATORS],
}

/// The whole rod at one step (for [`crate::recording`]): full-step node positions and directors,
/// the radii (from the element lengths of the step's load computation), the actuator forces.
#[derive(Clone, Debug, PartialEq)]
pub struct RodSample {
    /// Steps completed.
    pub step: u64,
    /// Simulated time (s).
    pub time: f64,
    /// Node positions (m).
    pub positions: Vec<V3>,
    /// Row-major director matrices (rows d1, d2, d3).
    pub directors: Vec<[f64; 9]>,
    /// Element radii (m).
    pub radii: Vec<f64>,
    /// Actuator forces (N).
    pub forces: Vec<f64>,
}

/// Records a sample every `every` steps, optionally all node positions, and optionally the
/// whole rod every `rod_every` steps.
#[derive(Clone, Debug)]
pub struct Recorder {
    /// Steps between tip samples.
    pub every: u64,
    /// The tip samples.
    pub samples: Vec<Sample>,
    /// When set, the node positions of each sample, `n + 1` per sample, concatenated.
    pub nodes: Option<Vec<V3>>,
    /// Steps between whole-rod samples; 0: none.
    pub rod_every: u64,
    /// The whole-rod samples.
    pub rod: Vec<RodSample>,
}

impl Recorder {
    /// Samples every `every` steps (with `all_nodes`, every node's position too).
    pub fn new(every: u64, all_nodes: bool) -> Self {
        Self { every: every.max(1), samples: Vec::new(), nodes: all_nodes.then(Vec::new), rod_every: 0, rod: Vec::new() }
    }

    /// Also samples the whole rod every `rod_every` steps (0: never).
    pub fn with_rod(mut self, rod_every: u64) -> Self {
        self.rod_every = rod_every;
        self
    }

    /// Whether step `s` is sampled (tip or whole rod).
    fn due(&self, s: u64) -> bool {
        s % self.every == 0 || (self.rod_every > 0 && s % self.rod_every == 0)
    }
}

/// The simulated robot. `step` performs one PyElastica position-Verlet step without allocating
/// (recording, when on, appends to preallocated-on-growth vectors every `every` steps).
#[derive(Clone, Debug)]
pub struct Simulation {
    /// The rod's state.
    pub rod: Rod,
    /// The actuators.
    pub actuation: Actuation,
    damper: AnalyticalLinearDamper,
    boundary: OneEndFixed,
    /// Time step (s).
    pub dt: f64,
    /// Simulated time (s), advanced by dt/2 twice per step as PyElastica does.
    pub time: f64,
    /// Steps completed.
    pub steps: u64,
    /// Simulation steps per control step.
    pub steps_per_control: u64,
    /// Loads added every step before the actuation, in order ([`Self::add_forcing`]).
    forcing: Vec<Arc<dyn Forcing>>,
    /// Some forcing writes beyond the tip ([`Footprint::Anywhere`]): `run` then zeroes every load.
    loads_anywhere: bool,
    base: V3,
    blowup_radius: f64,
    /// Samples of the run, when on ([`Self::record`]).
    pub recorder: Option<Recorder>,
}

/// The arithmetic this build's kernels use: "fma" (the default: fused multiply-adds and a few
/// shorter formulas, see [`crate::lanes`]; validated against PyElastica to the 1e-8 m gate) or
/// "pyelastica" (the crate feature `pyelastica-bits`: a multiply and an add, each rounded, in
/// PyElastica's order, so `Simulation::step` follows PyElastica to round-off, ~1e-14 m).
pub const ARITHMETIC: &str = if cfg!(feature = "pyelastica-bits") { "pyelastica" } else { "fma" };

/// The instruction set [`Simulation::step`] uses on this CPU: "avx512", "avx2" or "scalar".
pub fn simd_path() -> &'static str {
    crate::lanes::isa().name()
}

#[cfg(target_arch = "x86_64")]
#[doc(hidden)]
pub mod pass_costs;

pub use crate::error::BLOWUP_LENGTHS;

impl Simulation {
    /// Builds the simulation a config describes (validated first).
    pub fn new(cfg: &Config) -> Result<Self, ConfigError> {
        cfg.validate()?;
        let rod = Rod::straight(&cfg.rod)?;
        let dt = cfg.dt();
        let actuation = Actuation::new(&cfg.actuation.layout()?, cfg.actuation.rate_per_step, cfg.actuation.max_force)?;
        let damper = AnalyticalLinearDamper::new(&rod, cfg.damping.constant, dt);
        let boundary = OneEndFixed::new(&rod);
        let mut forcing: Vec<Arc<dyn Forcing>> = Vec::new();
        if let Some(g) = cfg.forcing.gravity {
            forcing.push(Arc::new(Gravity::new(g)?));
        }
        Ok(Self {
            loads_anywhere: forcing.iter().any(|f| f.footprint() == Footprint::Anywhere),
            forcing,
            base: rod.position.get(0),
            blowup_radius: BLOWUP_LENGTHS * cfg.rod.length,
            rod,
            actuation,
            damper,
            boundary,
            dt,
            time: 0.0,
            steps: 0,
            steps_per_control: cfg.actuation.steps_per_control,
            recorder: None,
        })
    }

    /// Adds a load applied every step from now on, after those added before it and before the
    /// actuation (PyElastica's `add_forcing_to(rod).using(...)`); see [`crate::forcing`].
    pub fn add_forcing(&mut self, forcing: impl Forcing + 'static) -> &mut Self {
        self.loads_anywhere |= forcing.footprint() == Footprint::Anywhere;
        self.forcing.push(Arc::new(forcing));
        self
    }

    /// Removes every load added so far (the config's gravity too); the actuation stays.
    pub fn clear_forcing(&mut self) {
        self.forcing.clear();
        self.loads_anywhere = false;
    }

    /// The loads added to this simulation, in the order they act.
    pub fn forcing(&self) -> &[Arc<dyn Forcing>] {
        &self.forcing
    }

    /// Turns recording on (every `every` steps; with `all_nodes`, all node positions too).
    pub fn record(&mut self, every: u64, all_nodes: bool) {
        self.recorder = Some(Recorder::new(every, all_nodes));
    }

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
    fn step_portable(&mut self) -> Result<(), BlowUp> {
        self.step_kernels::<f64>();
        self.finish_step()
    }

    /// The AVX2 step even where AVX-512 is available; for the same-bits test.
    #[cfg(all(test, target_arch = "x86_64"))]
    fn step_avx2_only(&mut self) -> Result<(), BlowUp> {
        assert!(crate::lanes::has_avx2_fma());
        // SAFETY: checked just above.
        unsafe { self.step_avx2() };
        self.finish_step()
    }

    /// [`Self::run`] on baseline instructions and on AVX2; for the same-bits tests.
    #[cfg(test)]
    fn run_portable(&mut self, n: u64) -> Result<(), BlowUp> {
        self.run_kernels::<f64>(n)
    }

    #[cfg(all(test, target_arch = "x86_64"))]
    fn run_avx2_only(&mut self, n: u64) -> Result<(), BlowUp> {
        assert!(crate::lanes::has_avx2_fma());
        // SAFETY: checked just above.
        unsafe { self.run_avx2(n) }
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

    /// The step's external loads: the forcing ([`Self::add_forcing`]), then the actuation
    /// (forces first follow their commands), which writes the tip node and the last element.
    #[inline(always)]
    fn apply_external_loads(&mut self) {
        let rod = &mut self.rod;
        for f in &self.forcing {
            f.apply(rod, self.time);
        }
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

    /// Appends the state to the recorder (if any) as sample `step` at `time`, with the node
    /// positions drifted by `h`: x + h v (`h` = 0: the positions as they are).
    fn record_sample(&mut self, step: u64, time: f64, h: f64) {
        let rod = &self.rod;
        let at = |j: usize| {
            let x = rod.position.get(j);
            if h == 0.0 {
                return x;
            }
            let v = rod.velocity.get(j);
            [x[0] + h * v[0], x[1] + h * v[1], x[2] + h * v[2]]
        };
        if let Some(rec) = &mut self.recorder {
            if step % rec.every == 0 {
                let mut forces = [0.0; MAX_ACTUATORS];
                forces[..self.actuation.count()].copy_from_slice(self.actuation.forces());
                rec.samples.push(Sample { step, time, tip_position: at(rod.n), tip_velocity: rod.tip_velocity(), forces });
                if let Some(nodes) = &mut rec.nodes {
                    nodes.extend((0..rod.n_nodes()).map(at));
                }
            }
            if rec.rod_every > 0 && step % rec.rod_every == 0 {
                // The full step's Q = exp(-h [omega]x) Q_half, as the half drift would leave it.
                let director = |k: usize| {
                    let q = rod.director_of(k);
                    let q = if h == 0.0 { q } else { crate::vec3::matmul(&crate::so3::exp_neg_skew(crate::vec3::scale(rod.omega.get(k), h)), &q) };
                    [q[0][0], q[0][1], q[0][2], q[1][0], q[1][1], q[1][2], q[2][0], q[2][1], q[2][2]]
                };
                rec.rod.push(RodSample {
                    step,
                    time,
                    positions: (0..rod.n_nodes()).map(at).collect(),
                    directors: (0..rod.n).map(director).collect(),
                    radii: (0..rod.n).map(|k| rod.radius(k)).collect(),
                    forces: self.actuation.forces().to_vec(),
                });
            }
        }
    }

    /// Every node finite and within the bound of the base; `time` is the one to report.
    fn check_blowup(&self, time: f64) -> Result<(), BlowUp> {
        let bound2 = self.blowup_radius * self.blowup_radius;
        let [x, y, z] = self.rod.position.parts();
        let mut bad = false;
        for j in 0..x.len() {
            let (dx, dy, dz) = (x[j] - self.base[0], y[j] - self.base[1], z[j] - self.base[2]);
            // NaN compares false, so this catches non-finite positions as well.
            bad |= !(dx * dx + dy * dy + dz * dz <= bound2);
        }
        if !bad {
            return Ok(());
        }
        for j in 0..x.len() {
            let p = self.rod.position.get(j);
            let d = sub(p, self.base);
            let d2 = d[0] * d[0] + d[1] * d[1] + d[2] * d[2];
            if !(d2 <= bound2) {
                let reason = if crate::vec3::is_finite(p) {
                    BlowUpReason::Runaway { node: j, distance: d2.sqrt(), bound: self.blowup_radius }
                } else {
                    BlowUpReason::NonFinite { node: j }
                };
                return Err(BlowUp { step: self.steps, time, reason });
            }
        }
        unreachable!("a node failed the bound above")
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
        if n == 0 {
            return Ok(());
        }
        match crate::lanes::isa() {
            // SAFETY: `isa()` found AVX-512F on this CPU.
            #[cfg(target_arch = "x86_64")]
            crate::lanes::Isa::Avx512 => unsafe { self.run_avx512(n) },
            // SAFETY: `isa()` found AVX2 and FMA on this CPU.
            #[cfg(target_arch = "x86_64")]
            crate::lanes::Isa::Avx2 => unsafe { self.run_avx2(n) },
            _ => self.run_kernels::<f64>(n),
        }
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx512f")]
    unsafe fn run_avx512(&mut self, n: u64) -> Result<(), BlowUp> {
        self.run_kernels::<crate::lanes::Avx512>(n)
    }

    #[cfg(target_arch = "x86_64")]
    #[target_feature(enable = "avx2,fma")]
    unsafe fn run_avx2(&mut self, n: u64) -> Result<(), BlowUp> {
        self.run_kernels::<crate::lanes::Avx2>(n)
    }

    /// The leapfrog form of `n` steps: half drift, n x (loads, kick, drift), with the last
    /// drift a half drift.
    #[inline(always)]
    fn run_kernels<W: Lane>(&mut self, n: u64) -> Result<(), BlowUp> {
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
        for i in 0..n {
            let last = i + 1 == n;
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
        }
        Ok(())
    }

    /// Zeroes the external loads after a step: all of them after the first step of a run (which
    /// may carry loads the caller set), afterwards exactly the footprint of what the step adds:
    /// the tip node's force and the last element's torque (the actuation, [`Footprint::Tip`]
    /// forcing), or everything when some forcing is [`Footprint::Anywhere`].
    #[inline(always)]
    fn zero_applied_loads(&mut self, all: bool) {
        if all || self.loads_anywhere {
            self.rod.zero_external_loads();
        } else {
            let n = self.rod.n;
            self.rod.external_forces.set(n, [0.0; 3]);
            self.rod.external_torques.set(n - 1, [0.0; 3]);
        }
    }

    /// Holds the commands `u` for one control step (`steps_per_control` simulation steps).
    pub fn control_step(&mut self, u: &[i8]) -> Result<(), crate::Error> {
        self.actuation.set_commands(u)?;
        self.run(self.steps_per_control)?;
        Ok(())
    }

    /// Tip position (global).
    pub fn tip(&self) -> V3 {
        self.rod.tip()
    }

    /// The last node's acceleration from the last step (global).
    pub fn tip_acceleration(&self) -> V3 {
        self.rod.acceleration.get(self.rod.n)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The AVX2 and the baseline builds of the kernels give identical states, bit for bit
    /// (no fused multiply-add in either), through bending, twist-free and libm-branch states.
    #[test]
    fn dispatched_and_portable_steps_agree_bitwise() {
        let mut a = Simulation::new(&Config::thesis()).unwrap();
        a.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).unwrap();
        let mut b = a.clone();
        for _ in 0..3000 {
            a.step().unwrap();
            b.step_portable().unwrap();
        }
        assert!(a.tip()[0] != 0.0 && a.tip()[1] != 0.0);
        assert_eq!(a.rod.position, b.rod.position);
        assert_eq!(a.rod.velocity, b.rod.velocity);
        assert_eq!(a.rod.director, b.rod.director);
        assert_eq!(a.rod.omega, b.rod.omega);
    }

    fn assert_same_state(a: &Simulation, b: &Simulation, what: &str) {
        assert_eq!(a.rod.position, b.rod.position, "{what}");
        assert_eq!(a.rod.director, b.rod.director, "{what}");
        assert_eq!(a.rod.omega, b.rod.omega, "{what}");
        assert_eq!(a.rod.velocity, b.rod.velocity, "{what}");
    }

    /// `step` and `run` give the portable bits on AVX2 too (the test above exercises AVX-512
    /// where the CPU has it), for every n mod 8 (all tail blocks), bending and twisting.
    #[cfg(target_arch = "x86_64")]
    #[test]
    fn avx2_and_portable_agree_bitwise_for_every_tail() {
        if !crate::lanes::has_avx2_fma() {
            return;
        }
        for n in [5usize, 9, 10, 11, 12, 13, 14, 15, 16, 30] {
            let mut cfg = Config::thesis();
            cfg.rod.n_elements = n;
            let mut a = Simulation::new(&cfg).unwrap();
            a.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).unwrap();
            let start = a.clone();
            let (mut b, mut c) = (a.clone(), a.clone());
            for _ in 0..500 {
                a.step_avx2_only().unwrap();
                b.step_portable().unwrap();
                c.step().unwrap();
            }
            assert_same_state(&a, &b, &format!("step, n = {n}, avx2"));
            assert_same_state(&c, &b, &format!("step, n = {n}, dispatched"));
            let (mut a, mut b, mut c) = (start.clone(), start.clone(), start);
            a.run_avx2_only(500).unwrap();
            b.run_portable(500).unwrap();
            c.run(500).unwrap();
            assert_same_state(&a, &b, &format!("run, n = {n}, avx2"));
            assert_same_state(&c, &b, &format!("run, n = {n}, dispatched"));
        }
    }

    /// `run` (leapfrog: one full drift between kicks) equals `step` repeated (two half drifts)
    /// to round-off over a thesis episode's worth of steps with every actuator ramping, which
    /// whips the tip through large bends. Measured: 5e-11 m in position after 60000 steps. The
    /// bound, 1e-9 m, is 10x below the validation suite's PyElastica bound (1e-8 m), while a
    /// wrong drift length at either end of a run would be off by ~dt |v| ~ 1e-5 m.
    #[test]
    fn run_equals_repeated_steps_to_round_off() {
        let mut a = Simulation::new(&Config::thesis()).unwrap();
        a.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).unwrap();
        a.actuation.set_commands(&[1, -1, 1, 1]).unwrap();
        let mut b = a.clone();
        for _ in 0..60 {
            a.run(1000).unwrap();
            for _ in 0..1000 {
                b.step().unwrap();
            }
        }
        assert_eq!((a.steps, a.time), (b.steps, b.time));
        assert!(a.tip()[0].abs() > 0.01, "the run bent the rod");
        let dx = (0..=a.rod.n).flat_map(|j| (0..3).map(move |i| (j, i)));
        let worst = dx.map(|(j, i)| (a.rod.position.get(j)[i] - b.rod.position.get(j)[i]).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-9, "max |x_run - x_step| = {worst:e} m");
        let w = (0..a.rod.n).flat_map(|k| (0..3).map(move |i| (k, i)));
        let worst_q = w.map(|(k, i)| (a.rod.director.get(k)[i][2] - b.rod.director.get(k)[i][2]).abs()).fold(0.0, f64::max);
        assert!(worst_q < 1e-8, "max |Q_run - Q_step| = {worst_q:e}");
    }

    /// One leapfrog step is PyElastica's step, bit for bit; a recorder samples what `step`
    /// would have recorded and leaves the run's bits alone.
    #[test]
    fn recording_is_exact_and_does_not_change_the_run() {
        let mut a = Simulation::new(&Config::thesis()).unwrap();
        a.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).unwrap();
        let mut b = a.clone();
        a.run(1).unwrap();
        b.step().unwrap();
        assert_eq!((a.rod.position.clone(), a.rod.director.clone(), a.time), (b.rod.position.clone(), b.rod.director.clone(), b.time));
        let (mut plain, mut recorded) = (a.clone(), a.clone());
        recorded.record(7, true);
        plain.run(700).unwrap();
        recorded.run(700).unwrap();
        assert_eq!(plain.rod.position, recorded.rod.position);
        assert_eq!(plain.rod.director, recorded.rod.director);
        // The samples are the full-step states: compare with stepping to each sample.
        let rec = recorded.recorder.as_ref().unwrap();
        assert_eq!(rec.samples.len(), 100);
        // Each sample equals a run stopped at its step (which ends with a half drift).
        for (i, sample) in rec.samples.iter().enumerate().step_by(33) {
            let mut e = a.clone();
            e.run(sample.step - a.steps).unwrap();
            assert_eq!(sample.step, e.steps);
            assert_eq!(sample.time, e.time);
            assert_eq!(sample.tip_position, e.tip(), "sample {i}");
            assert_eq!(sample.tip_velocity, e.rod.tip_velocity());
            let nodes = &rec.nodes.as_ref().unwrap()[i * 31..(i + 1) * 31];
            assert_eq!(nodes[12], e.rod.position.get(12));
        }
    }

    /// The fused kick + drift of `run`'s common steps gives the bits of the separate kick, drift
    /// and clamps (which `run` takes on every step when it records every step), here through a
    /// twisting, bending episode with a tip load and on every tail length of the blocks.
    #[test]
    fn fused_kick_drift_equals_the_separate_passes_bitwise() {
        for n in [3usize, 7, 8, 9, 16, 30] {
            let mut cfg = Config::thesis();
            cfg.rod.n_elements = n;
            let mut a = Simulation::new(&cfg).unwrap();
            a.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).unwrap();
            a.actuation.set_commands(&[1, -1, 1, 1]).unwrap();
            a.add_forcing(crate::forcing::TipForce::new([1e-3, -2e-3, 0.0]).unwrap());
            let mut b = a.clone();
            b.record(1, false);
            for _ in 0..4 {
                a.run(500).unwrap();
                b.run(500).unwrap();
            }
            assert!(a.tip()[0].abs() > 1e-4, "the rod bent");
            assert_same_state(&a, &b, &format!("n = {n}"));
            assert_eq!((a.time, a.steps), (b.time, b.steps));
            assert_eq!(a.rod.kappa, b.rod.kappa);
            assert_eq!(a.rod.acceleration, b.rod.acceleration);
        }
    }

    #[test]
    fn nan_state_is_reported_as_a_blow_up_by_run() {
        let mut s = Simulation::new(&Config::thesis()).unwrap();
        s.rod.velocity.x[12] = f64::NAN;
        let e = s.run(10).unwrap_err();
        assert!(matches!(e.reason, BlowUpReason::NonFinite { .. }), "{e}");
        assert_eq!((e.step, s.steps), (1, 1));
        assert!((e.time - s.dt).abs() < 1e-18, "reported at the end of step 1: {}", e.time);
    }

    #[test]
    fn recorder_samples_every_k_steps() {
        let mut s = Simulation::new(&Config::thesis()).unwrap();
        s.record(7, true);
        s.run(50).unwrap();
        let r = s.recorder.as_ref().unwrap();
        let steps: Vec<u64> = r.samples.iter().map(|x| x.step).collect();
        assert_eq!(steps, vec![7, 14, 21, 28, 35, 42, 49]);
        assert_eq!(r.nodes.as_ref().unwrap().len(), 7 * 31);
    }

    #[test]
    fn nan_state_is_reported_as_a_blow_up() {
        let mut s = Simulation::new(&Config::thesis()).unwrap();
        s.rod.velocity.x[12] = f64::NAN;
        let e = s.step().unwrap_err();
        assert!(matches!(e.reason, BlowUpReason::NonFinite { .. }), "{e}");
        assert_eq!(e.step, 1);
    }
}
