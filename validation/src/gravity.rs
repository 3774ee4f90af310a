//! Gravity (PyElastica's `GravityForces`, f_j += m_j g): the thesis rod under gravity against
//! PyElastica in three mountings, the self-weight cantilever against its closed forms, and the
//! self-weight buckling load of the upright column bracketed.

use crate::cantilever::Beam;
use crate::{max_tip_deviation, observed_order, reference, reference_commands, thesis_with, Check, Drive, Scenario, Section};
use softrod::report::{Figure, Series};
use softrod::forcing::TipForce;
use softrod::Simulation;

/// Standard gravity (m/s^2), as the reference runs use it.
pub const G_STANDARD: f64 = 9.80665;

/// The three PyElastica gravity runs: name, rest direction, file stem.
pub const MOUNTINGS: [(&str, &str, &str); 3] = [
    ("upright (d3 = +z)", "[0, 0, 1]", "exp_gravity_upright"),
    ("horizontal (d3 = +x)", "[1, 0, 0]", "exp_gravity_horizontal"),
    ("hanging (d3 = -z)", "[0, 0, -1]", "exp_gravity_hanging"),
];

/// The scenario of one gravity reference run: the thesis rod mounted along `direction`, gravity
/// -z, 60 control steps of the run's random commands, the tip every control step.
pub fn reference_scenario(direction: &str, stem: &str) -> Scenario {
    let cfg = thesis_with(&[&format!("rod.direction={direction}"), &format!("forcing.gravity=[0, 0, -{G_STANDARD}]")]);
    let rows = reference_commands(&format!("data/{stem}_commands.csv"));
    let mut s = Scenario::new(cfg, Drive::Schedule(rows), 60000);
    s.record_every = 1000;
    s
}

/// softrod against PyElastica with gravity on, every control step, 1e-8 m (the simulator gate).
pub fn references() -> Section {
    let mut s = Section::new("gravity_reference", "Gravity: against PyElastica 0.3.3 in three mountings");
    s.note(format!(
        "Gravity {G_STANDARD} m/s^2 along -z (PyElastica's GravityForces, added before the actuation), 60 control steps of random \
         commands (numpy default_rng(11, 12, 13).integers(-1, 2, (60, 4))), the tip compared at every control step."
    ));
    let mut fig = Figure::new("Tip height under gravity (softrod)", "t (s)", "tip z (mm)");
    for (name, direction, stem) in MOUNTINGS {
        let run = reference_scenario(direction, stem).run();
        if !s.check(Check::holds(&format!("{name}: no blow-up"), run.blowup.is_none(), true)) {
            continue;
        }
        let dev = max_tip_deviation(&reference(&format!("data/{stem}.full.csv")), &run.samples);
        s.check(Check::at_most(&format!("{name}: max tip deviation from PyElastica, every control step (m)"), dev, 1e-8));
        let tip = run.sim.tip();
        s.note(format!("{name}: final tip [{:.4}, {:.4}, {:.4}] mm, max deviation {dev:.2e} m", 1e3 * tip[0], 1e3 * tip[1], 1e3 * tip[2]));
        fig = fig.with(crate::tip_series(name, &run.samples, 2, 1e3));
    }
    s.figure("tip_z", fig);
    s
}

/// Small-deflection tip deflection of the discrete rod with n elements under its own weight
/// (gravity g transverse to the rod, clamped at node 0 and element 0), from its static
/// equations. Node loads P_j = m_j g (the tip node carries half an element's mass). The shear
/// force in element i is V_i = sum_(j > i) P_j, each element shears by V_i / (k G A); the
/// couple at the Voronoi point of node p is M_p = sum_(j > p) P_j (s_j - s_p) (torque balance
/// from the free end), turning element i by sum_(1 <= p <= i) M_p l0 / EI. The deflection is
/// sum_i l0 (theta_i + V_i / (k G A)).
pub fn discrete_self_weight_deflection(beam: &Beam, g: f64, n: usize) -> f64 {
    let l0 = beam.l / n as f64;
    let p = |j: usize| beam.rho * beam.area() * l0 * g * if j == n { 0.5 } else { 1.0 };
    let v = |i: usize| (i + 1..=n).map(p).sum::<f64>();
    let m = |q: usize| (q + 1..=n).map(|j| p(j) * (j - q) as f64 * l0).sum::<f64>();
    let (mut theta, mut bending, mut shear) = (0.0, 0.0, 0.0);
    for i in 0..n {
        if i >= 1 {
            theta += m(i) * l0 / beam.ei();
        }
        bending += l0 * theta;
        shear += l0 * v(i) / beam.kga();
    }
    bending + shear
}

/// The continuum (Timoshenko) self-weight cantilever: q L^4 / (8 E I) + q L^2 / (2 k G A),
/// q = rho A g.
pub fn continuum_self_weight_deflection(beam: &Beam, g: f64) -> f64 {
    let q = beam.rho * beam.area() * g;
    q * beam.l.powi(4) / (8.0 * beam.ei()) + q * beam.l.powi(2) / (2.0 * beam.kga())
}

/// The settled tip deflection (along +x) of the upright thesis rod with n elements under a
/// transverse gravity g along +x (the horizontal cantilever, turned), damping c, after t seconds.
fn settled_self_weight_deflection(n: usize, g: f64, c: f64, t: f64) -> f64 {
    crate::cantilever::settled_tip_x(n, c, t, &[&format!("forcing.gravity=[{g:e}, 0, 0]")], [0.0; 3])
}

/// The cantilever sagging under its own weight, small deflection, n = 10 .. 160.
pub fn self_weight_cantilever() -> Section {
    let mut s = Section::new("gravity_cantilever", "Gravity: the cantilever under its own weight vs Timoshenko");
    let beam = Beam::thesis();
    // g = 1e-3 m/s^2: tip deflection 1.3e-5 m = 1.3e-4 L, so the geometric nonlinearity
    // (relative size ~(q L^3 / EI)^2 = 1e-6) stays below the 1e-5 tolerance of the closed-form
    // check. (At 9.81 m/s^2 the thesis rod would sag 0.13 m = 1.3 L: no small deflection.)
    let g = 1e-3;
    // Settling as for the tip-load cantilever (cantilever.rs): c = 0.03, 6 s.
    let (c, t) = (0.03, 6.0);
    let exact = continuum_self_weight_deflection(&beam, g);
    s.note(format!(
        "g = {g:e} m/s^2 across the rod (q = rho A g = {:.6e} N/m); Timoshenko deflection {exact:.6e} m = q L^4/(8 EI) {:.6e} m + q L^2/(2 kGA) {:.6e} m.",
        beam.rho * beam.area() * g,
        beam.rho * beam.area() * g * beam.l.powi(4) / (8.0 * beam.ei()),
        beam.rho * beam.area() * g * beam.l.powi(2) / (2.0 * beam.kga())
    ));
    let ns = [10usize, 20, 40, 80, 160];
    let (mut errs, mut closed) = (Vec::new(), Vec::new());
    for &n in &ns {
        let x = settled_self_weight_deflection(n, g, c, t);
        let disc = discrete_self_weight_deflection(&beam, g, n);
        // The discrete rod's own static solution (lumped node loads, clamped first element):
        // 1e-5 relative = the nonlinearity (1e-6) plus the settling residual with a margin.
        s.check(Check::close_rel(&format!("n = {n}: settled deflection vs the discrete closed form (m)"), x, disc, 1e-5));
        let rel = (x - exact) / exact;
        s.note(format!("n = {n}: deflection {x:.9e} m, discrete closed form {disc:.9e} m, relative error to Timoshenko {rel:+.4e}"));
        errs.push(rel.abs());
        closed.push(((disc - exact) / exact).abs());
    }
    for i in 0..ns.len() - 1 {
        let (h1, h2) = (1.0 / ns[i] as f64, 1.0 / ns[i + 1] as f64);
        let p = observed_order(errs[i], h1, errs[i + 1], h2);
        let want = observed_order(closed[i], h1, closed[i + 1], h2);
        // First order, as the tip-load cantilever: the clamp holds element 0, so the first
        // hinge sits at s = l0. The closed form's own order between n and 2n is the expectation;
        // 0.02 covers the settling and nonlinearity residuals at n = 160 (error 1e-2 vs 1e-5).
        s.check(Check::within(&format!("observed order n = {} -> {} (closed form: {want:.4})", ns[i], ns[i + 1]), p, want - 0.02, want + 0.02));
        s.check(Check::within(&format!("closed-form order n = {} -> {} is first order", ns[i], ns[i + 1]), want, 0.9, 1.1));
    }
    s.figure(
        "convergence",
        Figure::log_log("Self-weight cantilever: relative tip-deflection error vs Timoshenko", "n (elements)", "|relative error|")
            .with(Series::line_points("softrod", ns.iter().zip(&errs).map(|(&n, &e)| (n as f64, e)).collect()))
            .with(Series::dashed("discrete closed form", ns.iter().zip(&closed).map(|(&n, &e)| (n as f64, e)).collect()))
            .with(Series::dashed("order 1", ns.iter().map(|&n| (n as f64, errs[0] * 10.0 / n as f64)).collect())),
    );
    s
}

/// Critical self-weight of a clamped-free column: q L^3 = 7.837 E I (Greenhill).
pub const GREENHILL: f64 = 7.837;

/// The lateral tip deflection after `t` seconds of the upright rod (n elements) under gravity
/// `factor` times the critical value (-z), with a small lateral tip force `f` (+x) that picks
/// the buckling direction; also the deflection over time (s, m), every 0.1 s.
pub fn column_under_self_weight(n: usize, factor: f64, f: f64, t: f64) -> (f64, Vec<(f64, f64)>) {
    let beam = Beam::thesis();
    let g = factor * GREENHILL * beam.ei() / (beam.rho * beam.area() * beam.l.powi(3));
    let cfg = thesis_with(&[&format!("rod.n_elements={n}"), &format!("forcing.gravity=[0, 0, {:e}]", -g)]);
    let mut sim = Simulation::new(&cfg).expect("valid");
    sim.add_forcing(TipForce::new([f, 0.0, 0.0]).expect("finite"));
    let every = (0.1 / cfg.dt()).round() as u64;
    let mut curve = vec![(0.0, 0.0)];
    for _ in 0..(t / 0.1).round() as u64 {
        sim.run(every).expect("stable");
        curve.push((sim.time, sim.tip()[0]));
    }
    (sim.tip()[0], curve)
}

/// Self-weight buckling of the upright column: stable at 0.9 of Greenhill's load, buckled at 1.1.
pub fn self_weight_buckling() -> Section {
    let mut s = Section::new("gravity_buckling", "Gravity: self-weight buckling of the upright column");
    let beam = Beam::thesis();
    let g_critical = GREENHILL * beam.ei() / (beam.rho * beam.area() * beam.l.powi(3));
    s.note(format!(
        "Greenhill: q L^3 = {GREENHILL} E I, i.e. g_c = {g_critical:.4} m/s^2 for the thesis rod; on Earth ({G_STANDARD} m/s^2, {:.2} g_c) \
         the upright thesis robot cannot stand: it buckles under its own weight.",
        G_STANDARD / g_critical
    ));
    // A lateral tip force of 1e-6 N (its own deflection F L^3 / (3 EI) = 1.3e-6 m) picks the
    // direction. Below the critical load it is amplified by about 1 / (1 - q / q_c) (10x at 0.9);
    // above it the column leaves the straight state for a post-buckled shape with a deflection
    // of order L. The threshold 1 mm (1 % of L, 770x the unloaded deflection) separates the two.
    let (f, threshold) = (1e-6, 1e-3);
    let (n, t) = (120usize, 40.0);
    let mut fig = Figure::new("Upright column under its own weight: lateral tip deflection", "t (s)", "tip x (mm)");
    for (factor, buckles) in [(0.9, false), (1.1, true)] {
        let (x, curve) = column_under_self_weight(n, factor, f, t);
        let at = |ts: f64| curve.iter().find(|p| p.0 >= ts - 1e-9).map(|p| p.1).unwrap_or(f64::NAN);
        s.note(format!(
            "n = {n}, g = {factor} g_c: lateral tip deflection at 5, 10, 20, 40 s: {:.3e}, {:.3e}, {:.3e}, {:.3e} m (final {x:.4e} m)",
            at(5.0), at(10.0), at(20.0), at(40.0)
        ));
        s.check(Check::holds(&format!("n = {n}, g = {factor} g_c: buckled (|tip x| > {threshold} m after {t} s)"), x.abs() > threshold, buckles));
        fig = fig.with(Series::line(&format!("{factor} g_c"), curve.iter().map(|&(t, x)| (t, 1e3 * x)).collect()));
    }
    s.figure("deflection", fig);
    s
}
