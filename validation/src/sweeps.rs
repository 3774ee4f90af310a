//! The thesis' appendix checks and chapter-3 runs: time-step sweep, damping sweep, flexibility
//! (number of elements), step response, ramp, single action, 45 Pa axial test.
//!
//! Every run is the PyElastica reference's scenario (validation/reference/README.md); the final
//! tips are compared with `summary.json` (1e-8 m, as the trajectories).

use crate::{experiment, experiment_vec3, interp_tip, max_abs_diff, thesis_with, tip_series, Check, Drive, Run, Scenario, Section};
use softrod::report::{Figure, Series};
use softrod::BlowUpReason;

/// The 0.1 N step on F3 (constant from step 1, no rate limit), as the PyElastica runs.
pub fn step_on_f3() -> Drive {
    Drive::ConstantForces(vec![0.0, 0.0, 0.1, 0.0])
}

/// Agreement with PyElastica's final tips, m.
pub const REFERENCE_TOL: f64 = 1e-8;

/// A run of the 0.1 N step at dt = a L / n and damping c for `t_end` seconds, recorded about
/// every 1/60 s (every `record` steps if given).
pub fn step_run(a: f64, c: f64, t_end: f64, record: Option<u64>) -> (Run, u64) {
    let cfg = thesis_with(&[&format!("time.dt_factor={a}"), &format!("damping.constant={c}")]);
    let steps = (t_end / cfg.dt()).round() as u64;
    let mut s = Scenario::new(cfg, step_on_f3(), steps);
    s.record_every = record.unwrap_or(((0.05 / a) * 100.0).round().max(1.0) as u64);
    (s.run(), steps)
}

/// g(z) = z / (e^z - 1), z = k dt: the per-step rotational mobility of PyElastica's damper
/// relative to the continuous one. Between two kicks of dt alpha the damper multiplies omega by
/// e^(-k dt) once, so a steadily driven rotation settles at omega = dt alpha e^(-z) / (1 - e^(-z))
/// = g(z) alpha / k instead of alpha / k. For bending k = c A / I = 4 c / r0^2.
pub fn damper_mobility(z: f64) -> f64 {
    if z == 0.0 {
        1.0
    } else {
        z / z.exp_m1()
    }
}

/// Checks of one unstable run: the blow-up is reported as an error, and nothing non-finite was
/// recorded before it.
fn unstable_checks(s: &mut Section, label: &str, run: &Run, steps: u64, reference_key: &[&str]) {
    let detected = run.blowup.is_some();
    let finite = run.samples.iter().all(|x| x.tip_position.iter().all(|v| v.is_finite()));
    s.check(Check::holds(&format!("{label}: unstable (blow-up detected before {steps} steps)"), detected, true));
    s.check(Check::holds(&format!("{label}: every recorded sample finite (no NaN handed back)"), finite, true));
    if let Some(b) = &run.blowup {
        let why = match b.reason {
            BlowUpReason::NonFinite { node } => format!("node {node} not finite"),
            BlowUpReason::Runaway { node, distance, .. } => format!("node {node} at {distance:.2e} m"),
        };
        let pe = experiment(reference_key)["blowup"]["step"].as_u64();
        s.note(format!(
            "{label}: blow-up detected at step {} (t = {:.4} s, {why}); PyElastica with the same every-step, any-node criterion: step {}. \
             The step is not asserted: the growth is seeded by round-off and chaotic, only the verdict is.",
            b.step,
            b.time,
            pe.map(|p| p.to_string()).unwrap_or("-".into())
        ));
    }
}

/// Time-step sweep at c = 1000 (thesis appendix: a <= 0.15 stable, a = 0.2 unstable).
pub fn dt_sweep_c1000() -> Section {
    let mut s = Section::new("dt_c1000", "Time-step sweep, c = 1000 (0.1 N step on F3, 10 s)");
    let c = 1000.0;
    let mut fig_z = Figure::new("Time-step sweep, c = 1000: tip z", "t (s)", "tip z (mm)");
    let l = 0.1;
    for a in [0.01, 0.05, 0.10, 0.15, 0.2] {
        let (run, steps) = step_run(a, c, 10.0, None);
        let label = format!("c = 1000, a = {a}");
        let key = format!("a={a}");
        let pe_stable = experiment(&["dt_sweep_c1000", &key, "stable"]).as_bool().unwrap();
        let expect_stable = a <= 0.15;
        s.check(Check::holds(&format!("{label}: verdict = PyElastica's ({})", if pe_stable { "stable" } else { "unstable" }), run.blowup.is_none(), pe_stable));
        if !expect_stable {
            unstable_checks(&mut s, &label, &run, steps, &["dt_sweep_c1000", &key]);
            continue;
        }
        s.check(Check::holds(&format!("{label}: stable for 10 s (thesis)"), run.blowup.is_none(), true));
        let tip = run.sim.tip();
        let pe = experiment_vec3(&["dt_sweep_c1000", &key, "final_tip"]);
        s.check(Check::at_most(&format!("{label}: final tip vs PyElastica (m)"), max_abs_diff(tip, pe), REFERENCE_TOL));
        // At c = 1000 the rotational damping factor exp(-c dt 4 / r0^2) underflows to 0 (exponent
        // < -1645 for every a here): omega is exactly 0 after every step, the directors never
        // turn, the tip force stays along +z and the tip never leaves the axis: x = y = 0 exactly.
        s.check(Check::holds(&format!("{label}: tip x = y = 0 exactly (bending frozen)"), tip[0] == 0.0 && tip[1] == 0.0, true));
        // The stable runs agree with each other because they all settle to the same static
        // state (axial velocities decay by exp(-c dt) per step, e-fold in 1 ms): the static
        // stretch of F along the axis is exactly eps = F / (EA - F) (node force EA (e-1)/e),
        // independent of dt, so the dt^2 error of the transient is gone. 1e-12 m allows the
        // round-off of 30 summed element lengths (~1e-15 m) and PyElastica's 1e-14 m length
        // guard (2e-15 m here) with a wide margin; it is 1e-10 of the 0.8 mm stretch.
        let ea = run.sim.rod.shear_matrix.z[0];
        let z_static = l * (1.0 + 0.1 / (ea - 0.1));
        s.check(Check::at_most(&format!("{label}: settled |tip z - L (1 + F/(EA - F))| (m)"), (tip[2] - z_static).abs(), 1e-12));
        fig_z = fig_z.with(tip_series(&format!("a = {a}"), &run.samples, 2, 1e3));
    }
    s.note(format!(
        "a = 0.15 is stable at c = 1000 although it exceeds the undamped CFL limit a = sqrt(rho/E) = 0.1443 s/m (see the c = 0.1 sweep): the translational damping, exp(-c dt) = {:.3} per step at a = 0.15, stabilises it; a = 0.2 still blows up.",
        (-1000.0f64 * 0.15 * 0.1 / 30.0).exp()
    ));
    s.figure("tip_z", fig_z);
    s
}

/// Time-step sweep at c = 0.1 (the reference: a <= 0.14 stable, a = 0.15 unstable), with the
/// dt dependence of the stable runs explained by the damper's per-step mobility.
pub fn dt_sweep_c01() -> Section {
    let mut s = Section::new("dt_c0.1", "Time-step sweep, c = 0.1 (0.1 N step on F3, 10 s)");
    let c = 0.1;
    let r0: f64 = 0.009;
    let k = 4.0 * c / (r0 * r0);
    let dt_of = |a: f64| a * 0.1 / 30.0;
    // The a = 0.05 (thesis) run to 15 s, every 10 steps: the base of the comparison.
    let (base, _) = step_run(0.05, c, 15.0, Some(10));
    assert!(base.blowup.is_none(), "a = 0.05 must be stable");
    let at10 = base.samples.iter().find(|x| x.step == 60000).expect("step 60000 recorded");
    let pe05 = experiment_vec3(&["damping_sweep", "c=0.1", "final_tip"]);
    s.check(Check::at_most("c = 0.1, a = 0.05: tip at 10 s vs PyElastica (m)", max_abs_diff(at10.tip_position, pe05), REFERENCE_TOL));
    let x05 = at10.tip_position[0];
    let g05 = damper_mobility(k * dt_of(0.05));
    let mut fig_x = Figure::new("Time-step sweep, c = 0.1: tip x", "t (s)", "tip x (mm)");
    let mut fig_z = Figure::new("Time-step sweep, c = 0.1: tip z", "t (s)", "tip z (mm)");
    let base10: Vec<_> = base.samples.iter().filter(|x| x.time <= 10.0 + 1e-9).cloned().collect();
    fig_x = fig_x.with(tip_series("a = 0.05", &base10, 0, 1e3));
    fig_z = fig_z.with(tip_series("a = 0.05", &base10, 2, 1e3));
    let (mut last_stable, mut first_unstable) = (0.05f64, f64::INFINITY);
    for a in [0.01, 0.1, 0.12, 0.14, 0.15, 0.2] {
        let (run, steps) = step_run(a, c, 10.0, None);
        let label = format!("c = 0.1, a = {a}");
        let key = format!("a={a}");
        let in_sweep = a >= 0.1;
        if in_sweep {
            let pe_stable = experiment(&["dt_sweep_c0.1", &key, "stable"]).as_bool().unwrap();
            s.check(Check::holds(&format!("{label}: verdict = PyElastica's ({})", if pe_stable { "stable" } else { "unstable" }), run.blowup.is_none(), pe_stable));
        }
        if a >= 0.15 {
            first_unstable = first_unstable.min(a);
            unstable_checks(&mut s, &label, &run, steps, &["dt_sweep_c0.1", &key]);
            continue;
        }
        last_stable = last_stable.max(a);
        s.check(Check::holds(&format!("{label}: stable for 10 s"), run.blowup.is_none(), true));
        let tip = run.sim.tip();
        if in_sweep {
            let pe = experiment_vec3(&["dt_sweep_c0.1", &key, "final_tip"]);
            s.check(Check::at_most(&format!("{label}: final tip vs PyElastica (m)"), max_abs_diff(tip, pe), REFERENCE_TOL));
        }
        // Agreement of the stable runs. At c = 0.1 the bending rates are damped at k = 4 c / r0^2
        // = 4938 1/s, so k dt = 0.16 .. 2.3 here: not small, and the dt dependence is not the
        // Verlet dt^2 but the damper's first-order splitting. The tip creeps toward its
        // equilibrium at a speed proportional to the mobility g(k dt) (see `damper_mobility`),
        // so a run at a is the a = 0.05 run with time rescaled: x_a(10 s) = x_0.05(10 s g_a / g_0.05).
        let ga = damper_mobility(k * dt_of(a));
        let t_eff = 10.0 * ga / g05;
        let predicted = interp_tip(&base.samples, 0, t_eff);
        let raw = tip[0] - x05;
        let residual = tip[0] - predicted;
        s.note(format!(
            "{label}: k dt = {:.3}, g = {ga:.4}, effective time {t_eff:.3} s; x = {:.6} mm, differs from a = 0.05 by {:.3e} m, from the mobility prediction by {:.3e} m",
            k * dt_of(a),
            tip[0] * 1e3,
            raw,
            residual
        ));
        // The rescaling is exact for the overdamped rotational creep; what it leaves out is the
        // dt dependence of the rest of the motion (the lightly damped axial/shear transient, a
        // Verlet dt^2 effect of relative size (omega dt)^2 ~ 1e-3 of the 4 um transient amplitude)
        // and the creep's own curvature in time. Tolerance: 20 % of the raw dt effect, with an
        // absolute floor of 2e-6 m (5e-4 of the 3.7 mm still to creep at 1 s, i.e. the size of
        // the neglected terms); measured: 4-7 % and below 1.3e-5 m.
        let tol = (0.2 * raw.abs()).max(2e-6);
        s.check(Check::close(&format!("{label}: final tip x vs the damper-mobility prediction from a = 0.05 (m)"), tip[0], predicted, tol));
        fig_x = fig_x.with(tip_series(&format!("a = {a}"), &run.samples, 0, 1e3));
        fig_z = fig_z.with(tip_series(&format!("a = {a}"), &run.samples, 2, 1e3));
    }
    // The stability limit is the CFL limit of the axial (and bending) waves of the lumped chain:
    // omega_max = 2 sqrt(E/rho) / l0, stable for dt < 2/omega_max, i.e. a < sqrt(rho/E).
    let (rho, e): (f64, f64) = (1040.5979, 50000.0);
    let a_cfl = (rho / e).sqrt();
    s.note(format!("CFL estimate of the stability limit: a = sqrt(rho/E) = {a_cfl:.4} s/m; the sweep brackets it: largest stable {last_stable}, smallest unstable {first_unstable}."));
    s.check(Check::holds(&format!("c = 0.1: largest stable a ({last_stable}) < sqrt(rho/E) = {a_cfl:.4} < smallest unstable a ({first_unstable})"), last_stable < a_cfl && a_cfl < first_unstable, true));
    s.figure("tip_x", fig_x);
    s.figure("tip_z", fig_z);
    s
}

/// Damping sweep c in {0.1, 0.5, 1, 10, 1000}, the 0.1 N step for 10 s at a = 0.05.
pub fn damping_sweep() -> Section {
    let mut s = Section::new("damping", "Damping sweep (0.1 N step on F3, 10 s, a = 0.05)");
    let mut fig_x = Figure::new("Damping sweep: tip x", "t (s)", "tip x (mm)");
    let mut fig_z = Figure::new("Damping sweep: tip z", "t (s)", "tip z (mm)");
    let mut finals = Vec::new();
    for c in [0.1, 0.5, 1.0, 10.0, 1000.0] {
        let (run, _) = step_run(0.05, c, 10.0, Some(100));
        let key = format!("c={c}");
        let label = format!("c = {c}");
        s.check(Check::holds(&format!("{label}: stable"), run.blowup.is_none(), true));
        let tip = run.sim.tip();
        let pe = experiment_vec3(&["damping_sweep", &key, "final_tip"]);
        s.check(Check::at_most(&format!("{label}: final tip vs PyElastica (m)"), max_abs_diff(tip, pe), REFERENCE_TOL));
        let at = experiment(&["damping_sweep", &key, "tip_at_steps=6000,12000,30000,60000"]).as_array().unwrap();
        let mut worst: f64 = 0.0;
        for (i, step) in [6000u64, 12000, 30000, 60000].into_iter().enumerate() {
            let smp = run.samples.iter().find(|x| x.step == step).expect("recorded");
            let want: Vec<f64> = at[i].as_array().unwrap().iter().map(|v| v.as_f64().unwrap()).collect();
            worst = worst.max(max_abs_diff(smp.tip_position, [want[0], want[1], want[2]]));
        }
        s.check(Check::at_most(&format!("{label}: tips at 1, 2, 5, 10 s vs PyElastica (m)"), worst, REFERENCE_TOL));
        if c >= 10.0 {
            // No bending at all. The rotational damping multiplies omega by r = exp(-c dt 4/r0^2)
            // once per step (r = 1.9e-36 at c = 10, 0 at c = 1000), so after any kick
            // |omega| <= dt alpha r, and over N steps the directors turn by at most
            // N dt^2 alpha r, alpha = tau / J with the actuation torque tau = 0.5 r0 F.
            // The tip cannot move sideways by more than L times that angle (times 2 for a
            // possible overshoot of the node that follows its element by shear):
            // 2 L N dt^2 (0.5 r0 F / J) r = 2.8e-35 m at c = 10 — PyElastica's 7.5e-63 m is
            // far below it, and both are far below the asserted 1e-12 m.
            let dt = run.sim.dt;
            let j = run.sim.rod.inertia.x[run.sim.rod.n - 1];
            let r = (-c * dt * 4.0 / (0.009f64 * 0.009)).exp();
            let bound = 2.0 * 0.1 * 60000.0 * dt * dt * (0.5 * 0.009 * 0.1 / j) * r;
            s.check(Check::at_most(&format!("{label}: |tip x| (m), no bending (the derived bound is {bound:.1e} m)"), tip[0].abs(), 1e-12));
            s.check(Check::at_most(&format!("{label}: |tip x| within the damper bound 2 L N dt^2 alpha exp(-4 c dt / r0^2) (m)"), tip[0].abs(), bound));
        }
        if c == 0.1 {
            // Thesis: the tip bends to x ~ 18.3 mm at 10 s with c = 0.1 (stated to 0.1 mm).
            s.check(Check::close("c = 0.1: tip x at 10 s (mm), thesis ~18.3", tip[0] * 1e3, 18.3, 0.05));
        }
        finals.push((c, tip[0]));
        fig_x = fig_x.with(tip_series(&label, &run.samples, 0, 1e3));
        fig_z = fig_z.with(tip_series(&label, &run.samples, 2, 1e3));
    }
    let monotone = finals.windows(2).all(|w| w[1].1 <= w[0].1);
    s.check(Check::holds("more damping, less bending at 10 s (tip x non-increasing in c)", monotone, true));
    s.figure("tip_x", fig_x);
    s.figure("tip_z", fig_z);
    s
}

/// One flexibility ramp: F3 raised by 0.06 N/s * dt per step for 3.3 s (to 0.198 N), held to 10.01 s.
pub fn ramp_run(n: usize) -> Run {
    let mut cfg = thesis_with(&[&format!("rod.n_elements={n}")]);
    let dt = cfg.dt();
    if n != 30 {
        // n = 30: du = 1e-5 exactly (the thesis' rate); 0.06 dt evaluates to the same double.
        cfg.actuation.rate_per_step = 0.06 * dt;
    }
    let ramp = (3.3 / dt).round() as u64;
    let total = (10.01 / dt).round() as u64;
    let mut s = Scenario::new(cfg, Drive::CommandFor { u: vec![0, 0, 1, 0], steps: ramp }, total);
    s.record_every = (100 * n / 30) as u64;
    s.run()
}

/// Flexibility: the same 0.198 N ramp at n = 30, 40, 50.
pub fn flexibility() -> Section {
    let mut s = Section::new("flexibility", "Flexibility: n = 30, 40, 50 (F3 ramp to 0.198 N over 3.3 s, hold to 10.01 s)");
    let mut fig_x = Figure::new("Flexibility: tip x for the same force ramp", "t (s)", "tip x (mm)");
    let mut fig_z = Figure::new("Flexibility: tip z for the same force ramp", "t (s)", "tip z (mm)");
    let mut xs = Vec::new();
    for n in [30usize, 40, 50] {
        let run = ramp_run(n);
        let label = format!("n = {n}");
        s.check(Check::holds(&format!("{label}: stable"), run.blowup.is_none(), true));
        let tip = run.sim.tip();
        let pe = experiment_vec3(&["flexibility_ramp_final_tips", &format!("n={n}"), "final_tip"]);
        s.check(Check::at_most(&format!("{label}: final tip vs PyElastica (m)"), max_abs_diff(tip, pe), REFERENCE_TOL));
        xs.push((n as f64, tip[0]));
        fig_x = fig_x.with(tip_series(&label, &run.samples, 0, 1e3));
        fig_z = fig_z.with(tip_series(&label, &run.samples, 2, 1e3));
    }
    // Thesis: more elements, a larger workspace: the same force bends the tip farther.
    s.check(Check::at_least("lateral reach grows n = 30 -> 40: x40 - x30 (m)", xs[1].1 - xs[0].1, 0.0));
    s.check(Check::at_least("lateral reach grows n = 40 -> 50: x50 - x40 (m)", xs[2].1 - xs[1].1, 0.0));
    // Why: the discretisation converges at first order (the clamp holds a whole element; the
    // static cantilever's deflection is low by 3/(2n)). With x(n) = x_inf - C/n fitted to n = 30
    // and 40, x(50) is predicted; the O(1/n^2) term left out is ~1/(3n) of the O(1/n) one in the
    // static cantilever (-3/(2n) + 1/(2n^2)), a few % of the 30 -> 50 correction: tolerance 10 %
    // of the 40 -> 50 increment.
    let (x30, x40, x50) = (xs[0].1, xs[1].1, xs[2].1);
    let cc = (x40 - x30) / (1.0 / 30.0 - 1.0 / 40.0);
    let x_inf = x40 + cc / 40.0;
    let pred50 = x_inf - cc / 50.0;
    s.check(Check::close("x50 predicted by first-order convergence from n = 30, 40 (m)", x50, pred50, 0.1 * (x50 - x40)));
    s.note(format!(
        "The workspace growth with n is the first-order convergence of the discretisation: x(n) = x_inf - C/n with x_inf = {:.2} mm, C = {:.3} mm: the thesis rod (n = 30) bends {:.1} % less than the converged model at this load.",
        x_inf * 1e3,
        cc * 1e3,
        100.0 * (x_inf - x30) / x_inf
    ));
    s.figure("tip_x", fig_x);
    s.figure("tip_z", fig_z);
    s
}

/// The chapter-3 step response and ramp and the single-action equilibrium of figure 4.2 (n = 30,
/// c = 0.1), as figures, with the checks that pin them.
pub fn chapter3() -> Section {
    let mut s = Section::new("chapter3", "Chapter 3 step response and ramp, figure 4.2 single action");
    let (step, _) = step_run(0.05, 0.1, 10.0, Some(100));
    let ramp = ramp_run(30);
    let mut single = Scenario::new(thesis_with(&[]), Drive::CommandFor { u: vec![0, 0, 1, 0], steps: 1000 }, 60060);
    single.record_every = 100;
    let single = single.run();
    for (name, run) in [("step", &step), ("ramp", &ramp), ("single action", &single)] {
        s.check(Check::holds(&format!("{name}: stable"), run.blowup.is_none(), true));
    }
    let t = single.sim.tip();
    s.check(Check::close("single action: tip x (mm), thesis 0.927 (3 digits)", t[0] * 1e3, 0.927, 0.0015));
    s.check(Check::close("single action: tip z (mm), thesis 100.07", t[2] * 1e3, 100.07, 0.005));
    let pe = experiment_vec3(&["exp4_single_action_thesis", "final_tip"]);
    s.check(Check::at_most("single action: final tip vs PyElastica (m)", max_abs_diff(t, pe), REFERENCE_TOL));
    let pe = experiment_vec3(&["flexibility_ramp_final_tips", "n=30", "final_tip"]);
    s.check(Check::at_most("ramp: final tip vs PyElastica (m)", max_abs_diff(ramp.sim.tip(), pe), REFERENCE_TOL));
    // Figure 4.2's statement: one action gives an equilibrium. The tip still creeps at c = 0.1
    // (overdamped bending); its speed at 10 s is small against the 0.93 mm deflection per 10 s.
    let v = single.sim.rod.tip_velocity();
    let speed = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    s.note(format!("single action: tip speed at 10.01 s = {speed:.3e} m/s"));
    let xy = |run: &Run, axis: usize| tip_series("", &run.samples, axis, 1e3);
    let force = |run: &Run| Series::line("F3 (N x 100)", run.samples.iter().map(|x| (x.time, x.forces[2] * 100.0)).collect());
    s.figure(
        "step",
        Figure::new("0.1 N step on F3 (c = 0.1): tip", "t (s)", "mm")
            .with(Series { label: "x".into(), ..xy(&step, 0) })
            .with(Series { label: "z - 90".into(), points: xy(&step, 2).points.iter().map(|p| (p.0, p.1 - 90.0)).collect(), ..xy(&step, 2) }),
    );
    s.figure(
        "ramp",
        Figure::new("Ramp of F3 to 0.198 N over 3.3 s (c = 0.1): tip", "t (s)", "mm  /  N x 100")
            .with(Series { label: "x".into(), ..xy(&ramp, 0) })
            .with(Series { label: "z".into(), ..xy(&ramp, 2) })
            .with(force(&ramp)),
    );
    s.figure(
        "single_action",
        Figure::new("Single action on F3 (0.01 N after 1000 steps), figure 4.2: tip x", "t (s)", "tip x (mm)").with(Series { label: "x".into(), ..xy(&single, 0) }),
    );
    s
}

/// Appendix A's 45 Pa axial test: 0.01145 N along +z, c = 1, 40 s.
pub fn axial_45pa() -> Section {
    let mut s = Section::new("axial", "45 Pa axial test (0.01145 N along +z, c = 1, 40 s)");
    let mut sc = Scenario::new(thesis_with(&["damping.constant=1"]), Drive::TipLoad([0.0, 0.0, 0.01145]), 240000);
    sc.record_every = 1000;
    let run = sc.run();
    let f = 0.01145;
    let ea = run.sim.rod.shear_matrix.z[0];
    let eps_exact = f / (ea - f);
    let eps = (run.sim.tip()[2] - 0.1) / 0.1;
    s.check(Check::close("settled strain, relative error to F/(EA - F)", (eps - eps_exact) / eps_exact, 0.0, 1e-8));
    s.check(Check::close("length increase (m), thesis 0.00009", run.sim.tip()[2] - 0.1, 0.00009, 1e-6));
    s.figure("tip_z", Figure::new("45 Pa axial test: tip z", "t (s)", "tip z - L (um)").with(Series::line("", run.samples.iter().map(|x| (x.time, (x.tip_position[2] - 0.1) * 1e6)).collect())));
    s
}
