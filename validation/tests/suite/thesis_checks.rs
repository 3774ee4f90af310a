//! The thesis' appendix checks and chapter-3 runs (validation::sweeps): time-step sweeps at
//! c = 1000 and c = 0.1, damping sweep, flexibility (n = 30, 40, 50), step response, ramp and
//! single action. Each check prints measured, expected and tolerance; the reasons for the
//! tolerances are in validation/src/sweeps.rs.

use validation::sweeps;

#[test]
fn time_step_sweep_c1000() {
    sweeps::dt_sweep_c1000().assert();
}

#[test]
fn time_step_sweep_c01() {
    sweeps::dt_sweep_c01().assert();
}

#[test]
fn damping_sweep() {
    sweeps::damping_sweep().assert();
}

#[test]
fn flexibility_workspace_grows_with_n() {
    sweeps::flexibility().assert();
}

#[test]
fn chapter3_step_ramp_and_single_action() {
    sweeps::chapter3().assert();
}
