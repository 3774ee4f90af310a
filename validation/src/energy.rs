//! Energy: conservation without damping, decay with damping, and what PyElastica's energy
//! definitions conserve.
//!
//! Finding. PyElastica's energies (translational sum m v^2/2, rotational sum w.(J w/e)/2,
//! bending sum D0 dk.B dk/2, shear sum l0 ds.S ds/2, as `Rod::energies` computes them) are NOT
//! the conserved quantity of its semi-discrete equations. The loads are the conservative loads
//! of those energies, scaled element by element:
//! - shear/stretch: the node forces Delta(Q^T n / e) and the torque (Q t x n) l0 = (u x n) l0 / e
//!   (u = Q dx / l0) are 1/e times the gradient of the shear energy, so their power is
//!   -(1/e_k) dU_s,k/dt;
//! - bending/twist: Delta(tau/eps^3) + A[(kappa x tau) D0/eps^3] is 1/eps^3 times the (first-
//!   order) gradient of the bending energy: power -(1/eps_k^3) dU_b,k/dt;
//! - rotation: with J' = J/e the equation is d(J' w)/dt = tau + (J' w) x w, so the rotational
//!   energy gains (de/dt / e) w.J'w/2 that no potential pays for.
//!
//! So dE/dt = sum (1 - 1/e) dU_s/dt + sum (1 - 1/eps^3) dU_b/dt + sum (de/dt / e) T_rot: relative
//! size O(strain). For pure stretching (1-D) the exact energy is known, U = sum l0 EA (e - 1 - ln e)
//! (the force EA (1 - 1/e) integrated), and the time stepper conserves THAT to O(dt^2).

use crate::states::{arc, free_step, thesis_rod};
use crate::{observed_order, thesis_with, Check, Section};
use softrod::report::{Figure, Series};
use softrod::{Rod, Simulation};

/// Energy parts per element of a state, for the power budget.
struct Parts {
    shear: Vec<f64>,
    bend: Vec<f64>,
    rot: Vec<f64>,
    e: Vec<f64>,
    eps: Vec<f64>,
    de: Vec<f64>,
    total: f64,
}

fn parts(rod: &mut Rod) -> Parts {
    let total = rod.energies().total(); // also recomputes the strains, dilatations and rates
    let n = rod.n;
    let quad = |s: [f64; 3], c: [f64; 3]| c[0] * s[0] * s[0] + c[1] * s[1] * s[1] + c[2] * s[2] * s[2];
    let dif = |a: [f64; 3], b: [f64; 3]| [a[0] - b[0], a[1] - b[1], a[2] - b[2]];
    Parts {
        shear: (0..n).map(|k| 0.5 * rod.rest_lengths[k] * quad(dif(rod.sigma.get(k), rod.rest_sigma.get(k)), rod.shear_matrix.get(k))).collect(),
        bend: (0..n - 1).map(|k| 0.5 * rod.rest_voronoi_lengths[k] * quad(dif(rod.kappa.get(k), rod.rest_kappa.get(k)), rod.bend_matrix.get(k))).collect(),
        rot: (0..n).map(|k| 0.5 * quad(rod.omega.get(k), rod.inertia.get(k)) / rod.dilatation[k]).collect(),
        e: rod.dilatation.to_vec(),
        eps: rod.voronoi_dilatation.to_vec(),
        de: rod.dilatation_rate.to_vec(),
        total,
    }
}

/// The energy the model's non-conservative scaling adds over one step (trapezoid in the scale
/// factors, exact differences of the element energies).
fn model_work(a: &Parts, b: &Parts, dt: f64) -> f64 {
    let mut w = 0.0;
    for k in 0..a.shear.len() {
        let f = 0.5 * ((1.0 - 1.0 / a.e[k]) + (1.0 - 1.0 / b.e[k]));
        w += f * (b.shear[k] - a.shear[k]);
        w += 0.5 * dt * (a.de[k] / a.e[k] * a.rot[k] + b.de[k] / b.e[k] * b.rot[k]);
    }
    for j in 0..a.bend.len() {
        let f = 0.5 * ((1.0 - 1.0 / a.eps[j].powi(3)) + (1.0 - 1.0 / b.eps[j].powi(3)));
        w += f * (b.bend[j] - a.bend[j]);
    }
    w
}

/// The exactly conserved energy of a purely axial state: T + sum l0 EA (e - 1 - ln e).
fn axial_exact(rod: &mut Rod) -> (f64, f64) {
    let e = rod.energies();
    let u: f64 = (0..rod.n)
        .map(|k| {
            let d = rod.dilatation[k];
            rod.rest_lengths[k] * rod.shear_matrix.z[k] * (d - 1.0 - d.ln())
        })
        .sum();
    (e.total(), e.translational + u)
}

/// Free rod, pure axial vibration from a non-uniform stretch (0 .. 2 eps) for 1 s:
/// (max relative deviation of PyElastica's energy, of the exact 1-D energy, lateral motion seen).
fn axial_run(a: f64, eps: f64) -> (f64, f64, bool, Vec<(f64, f64)>) {
    let mut rod = thesis_rod(30);
    arc(&mut rod, 0.0, 0.0, eps);
    let dt = a * 0.1 / 30.0;
    let (p0, x0) = axial_exact(&mut rod);
    let (mut dp, mut dx): (f64, f64) = (0.0, 0.0);
    let mut lateral = false;
    let mut trace = Vec::new();
    let steps = (1.0 / dt).round() as u64;
    for k in 1..=steps {
        free_step(&mut rod, dt);
        let (p, x) = axial_exact(&mut rod);
        dp = dp.max((p - p0).abs() / p0);
        dx = dx.max((x - x0).abs() / x0);
        lateral |= rod.position.x.iter().chain(&rod.position.y).any(|v| *v != 0.0);
        if k % (steps / 200) == 0 {
            trace.push((k as f64 * dt, (p - p0) / p0));
        }
    }
    (dp, dx, lateral, trace)
}

/// Undamped free rod, pure stretching: the exact energy is conserved to O(dt^2); PyElastica's
/// energy deviates by a dt-independent O(strain) amount.
pub fn axial_conservation() -> Section {
    let mut s = Section::new("energy_axial", "Energy, free rod, undamped axial vibration (exact energy known)");
    let factors = [0.05, 0.025, 0.0125];
    let mut runs = Vec::new();
    for a in factors {
        let r = axial_run(a, 1e-3);
        s.note(format!("a = {a}: max relative deviation over 1 s: PyElastica energy {:.4e}, exact energy T + sum l0 EA (e - 1 - ln e) {:.4e}", r.0, r.1));
        s.check(Check::holds(&format!("a = {a}: motion stays on the axis (x = y = 0 exactly)"), !r.2, true));
        runs.push(r);
    }
    for i in 0..2 {
        // Position Verlet is second order for position-dependent forces; its energy error is the
        // bounded O((omega dt)^2) oscillation of the modified energy. Asserted 2 +- 0.2 (measured 2.0-2.1).
        let p = observed_order(runs[i].1, factors[i], runs[i + 1].1, factors[i + 1]);
        s.check(Check::within(&format!("exact energy drift: observed order in dt, a = {} -> {}", factors[i], factors[i + 1]), p, 1.8, 2.2));
    }
    // PyElastica's energy is off by sum l0 EA [(e-1)^2/2 - (e - 1 - ln e)] = sum l0 EA (e-1)^3/3 + ...,
    // a relative O(e - 1) error that no dt removes: it converges (4 % change from a = 0.025 to
    // 0.0125, tolerance 10 %) and is 30x the exact energy's drift at a = 0.0125.
    let (d1, d2) = (runs[1].0, runs[2].0);
    s.check(Check::close_rel("PyElastica energy deviation is dt-independent: a = 0.025 vs 0.0125", d1, d2, 0.1));
    s.check(Check::at_most("exact energy drift / PyElastica energy deviation at a = 0.0125", runs[2].1 / runs[2].0, 0.1));
    // ... and it is linear in the strain: doubling the stretch doubles the relative deviation (2 +- 0.2).
    let double = axial_run(0.0125, 2e-3);
    s.check(Check::within("PyElastica energy deviation: ratio for a doubled stretch (2e-3 vs 1e-3)", double.0 / d2, 1.8, 2.2));
    s.figure(
        "trace",
        Figure::new("Free axial vibration: (E(t) - E(0)) / E(0) of PyElastica's energy", "t (s)", "relative deviation")
            .with(Series::line("a = 0.05", runs[0].3.clone()))
            .with(Series::line("a = 0.0125", runs[2].3.clone())),
    );
    s
}

/// Clamped, undamped rod released from a twisted, stretched arc: PyElastica's energy changes by
/// ~1 % (dt-independent); the model work of its 1/e, 1/eps^3 and de/dt terms accounts for it.
pub fn budget() -> Section {
    let mut s = Section::new("energy_budget", "Energy, clamped rod, undamped, released from a twisted arc: the power budget");
    let factors = [0.05, 0.025, 0.0125];
    let mut dev = Vec::new();
    let mut corr = Vec::new();
    let mut traces = Vec::new();
    for a in factors {
        let mut sim = Simulation::new(&thesis_with(&["damping.constant=0", &format!("time.dt_factor={a}")])).expect("valid");
        arc(&mut sim.rod, 2.0, 1.0, 1e-3);
        let dt = sim.dt;
        let mut p = parts(&mut sim.rod);
        let e0 = p.total;
        let (mut work, mut d, mut dc): (f64, f64, f64) = (0.0, 0.0, 0.0);
        let steps = (2.0 / dt).round() as u64;
        let mut tr = (Vec::new(), Vec::new());
        for k in 1..=steps {
            sim.step().expect("stable");
            let q = parts(&mut sim.rod);
            work += model_work(&p, &q, dt);
            p = q;
            d = d.max((p.total - e0).abs() / e0);
            dc = dc.max((p.total - work - e0).abs() / e0);
            if k % (steps / 200) == 0 {
                tr.0.push((k as f64 * dt, (p.total - e0) / e0));
                tr.1.push((k as f64 * dt, (p.total - work - e0) / e0));
            }
        }
        s.note(format!("a = {a}: max |E - E0| / E0 over 2 s: PyElastica energy {d:.4e}; minus the model work {dc:.4e}"));
        dev.push(d);
        corr.push(dc);
        traces.push(tr);
    }
    // The deviation is the model's, not the time step's: it changes by 1.5 % from a = 0.025 to 0.0125 (tolerance 5 %).
    s.check(Check::close_rel("PyElastica energy deviation is dt-independent: a = 0.025 vs 0.0125", dev[1], dev[2], 0.05));
    // The budget explains it: what is left after subtracting the model work is <= 5 % of it at
    // a = 0.0125 (measured 1.8 %) and shrinks with dt (by >= 1.5x per halving; measured 3.0x and 2.2x:
    // the residual is the O(dt) error of the explicit velocity-dependent torques (J w / e) x w and
    // (J w / e) de/dt / e, evaluated at the start of the step, and the O(dt^2) Verlet error).
    s.check(Check::at_most("budget residual / PyElastica deviation at a = 0.0125", corr[2] / dev[2], 0.05));
    for i in 0..2 {
        s.check(Check::at_least(&format!("budget residual shrinks with dt: a = {} / a = {}", factors[i], factors[i + 1]), corr[i] / corr[i + 1], 1.5));
    }
    s.figure(
        "trace",
        Figure::new("Undamped clamped arc (a = 0.0125): relative energy deviation", "t (s)", "(E - E0) / E0")
            .with(Series::line("PyElastica energy", traces[2].0.clone()))
            .with(Series::line("minus the model work", traces[2].1.clone())),
    );
    s
}

/// With damping the energy decays; it never rises by more than the undamped model does.
pub fn damped_decay() -> Section {
    let mut s = Section::new("energy_damped", "Energy with damping: clamped arc released, a = 0.05, 2 s");
    let run = |c: f64| {
        let mut sim = Simulation::new(&thesis_with(&[&format!("damping.constant={c}")])).expect("valid");
        arc(&mut sim.rod, 2.0, 1.0, 1e-3);
        let mut e = vec![sim.rod.energies().total()];
        for _ in 0..12000 {
            sim.step().expect("stable");
            e.push(sim.rod.energies().total());
        }
        e
    };
    let max_rise = |e: &[f64], every: usize| e.iter().step_by(every).collect::<Vec<_>>().windows(2).map(|w| (w[1] - w[0]) / e[0]).fold(f64::NEG_INFINITY, f64::max);
    let free = run(0.0);
    let free_rise = max_rise(&free, 1);
    s.note(format!("undamped: the energy rises by up to {free_rise:.3e} E0 in one step (Verlet's O(dt^2) oscillation and the model's non-conservation)"));
    let mut fig = Figure::new("Energy of the released arc (a = 0.05)", "t (s)", "E / E0").with_scales(softrod::report::Scale::Linear, softrod::report::Scale::Log);
    fig = fig.with(Series::line("c = 0", free.iter().enumerate().step_by(40).map(|(k, v)| (k as f64 * 1.0 / 6000.0, v / free[0])).collect()));
    for c in [0.01, 0.1, 1.0] {
        let e = run(c);
        // Step to step, the energy is not monotone even with damping: the undamped model itself
        // moves it by free_rise per step. Damping must never add to that.
        s.check(Check::at_most(&format!("c = {c}: largest one-step rise / E0 (bound: the undamped run's)"), max_rise(&e, 1), free_rise));
        // Over a control step (1000 steps = 0.167 s) the dissipation dominates: strictly decreasing.
        s.check(Check::at_most(&format!("c = {c}: largest rise over a control step (1000 steps) / E0"), max_rise(&e, 1000), 0.0));
        s.check(Check::at_most(&format!("c = {c}: E(2 s) / E0"), e[e.len() - 1] / e[0], 1.0));
        fig = fig.with(Series::line(format!("c = {c}"), e.iter().enumerate().step_by(40).map(|(k, v)| (k as f64 / 6000.0, v / e[0])).collect()));
    }
    s.figure("decay", fig);
    s
}
