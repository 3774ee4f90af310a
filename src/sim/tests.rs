//! The simulation's own tests: the CPU paths agree bit for bit, `run` equals repeated steps,
//! recording leaves the run unchanged, blow-ups are reported.

use super::*;
use crate::error::BlowUpReason;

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

/// A lane's bits never depend on its neighbours: elements turning by less than the rotation
/// series' limit beside elements turning by more (per half step 0.002 and 0.05 rad,
/// alternating), and, with strong damping and alternating stretch, the damper's short series
/// beside its long one, give on AVX2 and the dispatched path exactly the scalar state. (Each
/// path once chose one formula for the whole lane group.)
#[cfg(target_arch = "x86_64")]
#[test]
fn lanes_with_mixed_branches_give_the_scalar_bits() {
    if !crate::lanes::has_avx2_fma() {
        return;
    }
    for c in [0.1, 1.0] {
        let mut cfg = Config::thesis();
        cfg.damping.constant = c;
        let mut a = Simulation::new(&cfg).unwrap();
        let (n, dt) = (a.rod.n, a.dt);
        for k in 0..n {
            let w = if k % 2 == 0 { 0.004 } else { 0.1 } / dt;
            a.rod.omega.set(k, [0.6 * w, -0.8 * w, 0.0]);
        }
        for j in 0..=n {
            a.rod.position.z[j] *= if j % 2 == 0 { 1.0 } else { 1.0 + 0.02 / n as f64 };
        }
        let (mut b, mut d) = (a.clone(), a.clone());
        for step in 0..3 {
            a.step_avx2_only().unwrap();
            b.step_portable().unwrap();
            d.step().unwrap();
            assert_same_state(&a, &b, &format!("c = {c}, step {step}, avx2"));
            assert_same_state(&d, &b, &format!("c = {c}, step {step}, dispatched"));
        }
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

/// `run_until` never stopped is `run` bit for bit; stopped after k steps (asked every 250), its
/// state is exactly `run(k)`'s, and `stop` was asked only at multiples of the interval.
#[test]
fn run_until_stops_at_the_state_of_a_shorter_run() {
    let mut start = Simulation::new(&Config::thesis()).unwrap();
    start.actuation.set_forces(&[0.05, 0.0, 0.3, 0.01]).unwrap();
    start.actuation.set_commands(&[1, 0, -1, 1]).unwrap();
    let (mut a, mut b) = (start.clone(), start.clone());
    a.run(3000).unwrap();
    assert_eq!(b.run_until(3000, 250, || false).unwrap(), 3000);
    assert_same_state(&a, &b, "unstopped");
    assert_eq!((a.time, a.steps), (b.time, b.steps));
    let (mut c, mut d) = (start.clone(), start.clone());
    let mut asked = 0;
    let done = d.run_until(3000, 250, || {
        asked += 1;
        asked == 3
    });
    assert_eq!(done.unwrap(), 750);
    c.run(750).unwrap();
    assert_same_state(&c, &d, "stopped at 750");
    assert_eq!((c.time, c.steps, c.actuation.forces()), (d.time, d.steps, d.actuation.forces()));
}
