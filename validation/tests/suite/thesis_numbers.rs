//! The thesis' own numbers (chapter 3, appendix A and figure 4.2) that the simulator issue pins.

use validation::{thesis_with, Check, Drive, Scenario};

/// One action on F3 (F3 -> 0.01 N over 1000 steps), then hold to 10.01 s: thesis tip
/// [0.927, 0, 100.07] mm; PyElastica [0.92599, 0, 100.07195] mm. Checked to the thesis' printed
/// digits (half a unit of the last digit) and to PyElastica's full value (1e-8 m).
#[test]
fn single_action_equilibrium() {
    let run = Scenario::new(thesis_with(&[]), Drive::CommandFor { u: vec![0, 0, 1, 0], steps: 1000 }, 60060).run();
    let tip = run.sim.tip();
    let mm = [tip[0] * 1e3, tip[1] * 1e3, tip[2] * 1e3];
    Check::close("single action tip x (mm), issue value 0.926", mm[0], 0.926, 0.0005).assert();
    Check::close("single action tip y (mm)", mm[1], 0.0, 1e-12).assert();
    Check::close("single action tip z (mm), issue value 100.072", mm[2], 100.072, 0.0005).assert();
    Check::close("single action tip x (mm), thesis 0.927 (3 digits)", mm[0], 0.927, 0.0015).assert();
    Check::close("single action tip z (mm), thesis 100.07", mm[2], 100.07, 0.005).assert();
    Check::close("single action tip x (m) vs PyElastica", tip[0], 0.0009259887681060778, 1e-8).assert();
    Check::close("single action tip z (m) vs PyElastica", tip[2], 0.10007195299149499, 1e-8).assert();
    Check::close("F3 after one action (N)", run.sim.actuation.forces()[2], 0.01, 1e-15).assert();
}

/// 45 Pa on the 9 mm section: F = 0.01145 N along the axis. The model's exact static strain is
/// eps = F / (EA - F) (the node force is S (e - 1) / e), so the settled tip is at L (1 + eps),
/// less PyElastica's 1e-14 m length guard per element (n 1e-14 = 3e-13 m, 3e-12 relative).
/// c = 1 settles to 0.1 um within 13 s (reference); 40 s is run.
#[test]
fn axial_45_pa_strain() {
    let cfg = thesis_with(&["damping.constant=1"]);
    let f = 0.01145;
    let run = Scenario::new(cfg.clone(), Drive::TipLoad([0.0, 0.0, f]), 240000).run();
    let ea = run.sim.rod.shear_matrix.z[0];
    let eps_exact = f / (ea - f);
    let l = cfg.rod.length;
    let eps = (run.sim.tip()[2] - l) / l;
    Check::close("45 Pa settled strain, relative error to F/(EA-F)", (eps - eps_exact) / eps_exact, 0.0, 1e-8).assert();
    // Thesis appendix A: "length increases by 0.00009 m".
    Check::close("45 Pa length increase (m), thesis 0.00009", run.sim.tip()[2] - l, 0.00009, 1e-6).assert();
    // Purely axial: no lateral motion at all.
    Check::close("45 Pa lateral tip (m)", run.sim.tip()[0].abs() + run.sim.tip()[1].abs(), 0.0, 0.0).assert();
}

/// a = 0.2 (dt = 6.67e-4 s) is unstable: the blow-up is detected (not returned as NaN) within
/// 0.5 s, at c = 0.1 and at c = 1000, while a = 0.05 runs the same 0.5 s without one.
#[test]
fn large_time_step_blows_up_and_is_detected() {
    for c in ["0.1", "1000"] {
        let cfg = thesis_with(&["time.dt_factor=0.2", &format!("damping.constant={c}")]);
        assert!(cfg.stability_warning().is_some());
        let steps = (0.5 / cfg.dt()).round() as u64;
        let run = Scenario::new(cfg, Drive::ConstantForces(vec![0.0, 0.0, 0.1, 0.0]), steps).run();
        let b = run.blowup.expect("a = 0.2 must blow up");
        Check::at_most(&format!("a = 0.2, c = {c}: blow-up time (s)"), b.time, 0.5).assert();
        // The state at detection is reported, never silently returned: the simulator stopped.
        assert!(run.sim.steps < steps);
        let stable = Scenario::new(thesis_with(&[&format!("damping.constant={c}")]), Drive::ConstantForces(vec![0.0, 0.0, 0.1, 0.0]), 3000).run();
        Check::holds(&format!("a = 0.05, c = {c}: stable for 0.5 s"), stable.blowup.is_none(), true).assert();
    }
}
