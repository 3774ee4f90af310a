//! `softrod simulate`: a command schedule played on the simulator, the tip trajectory written.

use super::error::CliResult;
use softrod::{io, Config, Error, Simulation};

/// Most samples `simulate` records (~2 GB in memory).
const MAX_SAMPLES: u64 = 20_000_000;
/// Most whole-rod frames `simulate --record-rod` records (~7 KB each for the thesis rod in the file).
const MAX_ROD_FRAMES: u64 = 200_000;

pub(crate) fn simulate(
    config: &str,
    commands: &str,
    sample_every: u64,
    out: &str,
    hold_steps: u64,
    overrides: &[String],
    initial_forces: &[f64],
    record_rod: Option<&str>,
    rod_every: Option<u64>,
) -> CliResult {
    let cfg = Config::load(config, overrides)?;
    if let Some(w) = cfg.stability_warning() {
        eprintln!("{w}");
    }
    if sample_every == 0 {
        return Err(softrod::ConfigError::new("--sample-every", 0, "an integer >= 1").into());
    }
    // Fail before simulating when the output cannot be written; the file appears only at the
    // end (a failed run leaves what was there), and an input named as the output is refused.
    let mut output = io::Output::create(out, &[config, commands])?;
    let mut sim = Simulation::new(&cfg)?;
    let count = sim.actuation.count();
    let rows = io::read_commands(commands, count)?;
    // Bounded before recording: every sample is kept in memory until the file is written.
    let samples = (rows.len() as u128 * sim.steps_per_control as u128 + hold_steps as u128) / sample_every as u128;
    if samples == 0 {
        let total = rows.len() as u128 * sim.steps_per_control as u128 + hold_steps as u128;
        return Err(softrod::ConfigError::new("--sample-every", sample_every, format!("at most the run's {total} steps (this run would record no sample)")).into());
    }
    if samples > MAX_SAMPLES as u128 {
        return Err(softrod::ConfigError::new(
            "--sample-every",
            sample_every,
            format!("a value that keeps the recorded samples at most {MAX_SAMPLES} (this run would record {samples}: raise --sample-every or shorten --hold-steps)"),
        )
        .into());
    }
    if !initial_forces.is_empty() {
        sim.actuation.set_forces(initial_forces).map_err(|e| softrod::ConfigError::new("--initial-forces", e.value, e.allowed))?;
    }
    sim.record(sample_every, false);
    // The whole rod, every `rod_every` steps, sampled inside `run` (the trajectory keeps its
    // bits) and written after the run with the initial state as frame 0.
    let rod = match record_rod {
        Some(path) => {
            let every = rod_every.unwrap_or(sim.steps_per_control);
            if every == 0 {
                return Err(softrod::ConfigError::new("--rod-every", 0, "an integer >= 1 (simulation steps)").into());
            }
            let frames = (rows.len() as u128 * sim.steps_per_control as u128 + hold_steps as u128) / every as u128;
            if frames > MAX_ROD_FRAMES as u128 {
                return Err(softrod::ConfigError::new("--rod-every", every, format!("a value that keeps the rod frames at most {MAX_ROD_FRAMES} (this run would record {frames})")).into());
            }
            let io = |e: std::io::Error| Error::Io { path: path.into(), message: e.to_string() };
            // Beside its path until complete; never over an input.
            let file = softrod::io::Output::create(path, &[config, commands])?;
            let mut w = softrod::recording::Writer::new(file, &softrod::recording::Header::new("simulate", &sim, every)).map_err(io)?;
            w.frame(&sim, None).map_err(io)?;
            if let Some(r) = sim.recorder.take() {
                sim.recorder = Some(r.with_rod(every));
            }
            Some((path, w))
        }
        None => None,
    };
    let mut result = Ok(());
    for u in &rows {
        result = sim.control_step(u);
        if result.is_err() {
            break;
        }
    }
    if result.is_ok() && hold_steps > 0 {
        sim.actuation.set_commands(&[])?;
        result = sim.run(hold_steps).map_err(Error::from);
    }
    if let Some((path, mut w)) = rod {
        let io = |e: std::io::Error| Error::Io { path: path.into(), message: e.to_string() };
        for s in &sim.recorder.as_ref().expect("recording was switched on").rod {
            w.sample(s).map_err(io)?;
        }
        let frames = w.frames();
        w.finish().map_err(io)?.commit()?;
        eprintln!("recorded {frames} rod frames to {path}");
    }
    let rec = sim.recorder.take().expect("recording was switched on");
    // A blow-up still writes the trajectory up to it, then reports the error.
    io::write_trajectory_to(&mut output, &rec.samples, count)?;
    output.commit()?;
    result?;
    let tip = sim.tip();
    eprintln!(
        "{} steps, t = {:.4} s, tip = [{:.6}, {:.6}, {:.6}] mm; wrote {} samples to {out}",
        sim.steps,
        sim.time,
        tip[0] * 1e3,
        tip[1] * 1e3,
        tip[2] * 1e3,
        rec.samples.len()
    );
    Ok(())
}
