//! `softrod._native`: the Rust side of the Python package. Thin wrappers over `softrod::Env`,
//! `softrod::VecEnv` and `softrod::Simulation` that move numbers in and out as numpy arrays.
//! The Gymnasium classes (`softrod.ThesisEnv`, `softrod.ThesisVectorEnv`) are written in Python
//! on top of these (python/softrod/).
//!
//! Errors: a bad config or action raises `ValueError` with the message of the Rust error (it
//! names the field and the allowed range); a simulation blow-up raises `softrod.BlowUpError`
//! from `Simulation` and ends the episode (`terminated`, `info["blow_up"]`) in the envs. No
//! input reaches a Rust panic: every value is checked by the Rust API before it is used.

use numpy::{IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::create_exception;
use pyo3::exceptions::{PyOSError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use softrod::env::{AutoReset, Info, StepResult};
use softrod::recording::Recording;
use softrod::rl::TrainConfig;
use softrod::Config;

create_exception!(_native, BlowUpError, PyRuntimeError, "The simulation left its valid range (a node non-finite or farther than 10 rod lengths from the base).");

fn value_error(e: impl std::fmt::Display) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// The config a YAML text describes, with `key=value` overrides. A text without a `rod:` section
/// is a recipe over the thesis model (as `softrod train` reads it); `ppo:` and `train:` sections
/// are checked and ignored here.
fn config(yaml: &str, source: &str, overrides: Vec<String>) -> PyResult<Config> {
    TrainConfig::from_yaml(yaml, source, &overrides).map(|t| t.sim).map_err(value_error)
}

/// The thesis config as YAML (the base that partial configs are written over).
#[pyfunction]
fn thesis_yaml() -> String {
    Config::thesis().to_yaml()
}

/// The config after parsing, overlaying and validating, as YAML (what the envs will use).
#[pyfunction]
#[pyo3(signature = (yaml, source, overrides))]
fn resolve_config(yaml: &str, source: &str, overrides: Vec<String>) -> PyResult<String> {
    Ok(config(yaml, source, overrides)?.to_yaml())
}

/// The thesis' PPO runs: (name, reward scenario, target (m), batch size, episodes, thesis tip error (mm)).
#[pyfunction]
fn thesis_runs() -> Vec<(&'static str, u8, [f64; 3], usize, u64, f64)> {
    softrod::rl::THESIS_RUNS.iter().map(|r| (r.name, r.scenario, r.target, r.batch, r.episodes, r.thesis_tip_mm)).collect()
}

/// Reference for the tests: `softrod::VecEnv` stepped through `actions` (T, N, k) in one Rust
/// loop on `num_threads` threads, no Python in between; returns the observations (T + 1, N, d)
/// after reset(seed) and after every step, and the rewards (T, N).
#[pyfunction]
#[pyo3(signature = (yaml, source, overrides, seed, actions, num_threads=1, autoreset="same_step"))]
#[allow(clippy::too_many_arguments, clippy::type_complexity)]
fn reference_vec_rollout<'py>(
    py: Python<'py>,
    yaml: &str,
    source: &str,
    overrides: Vec<String>,
    seed: u64,
    actions: numpy::PyReadonlyArray3<'py, u8>,
    num_threads: usize,
    autoreset: &str,
) -> PyResult<(Bound<'py, PyArray3<f64>>, Bound<'py, PyArray2<f64>>)> {
    let [t, n, k] = [actions.shape()[0], actions.shape()[1], actions.shape()[2]];
    let cfg = config(yaml, source, overrides)?;
    let mut venv = softrod::VecEnv::new(&cfg, n).map_err(value_error)?.with_autoreset(autoreset_mode(autoreset)?);
    let d = venv.envs()[0].obs_dim();
    let a: Vec<u8> = actions.as_array().iter().copied().collect();
    let pool = rayon::ThreadPoolBuilder::new().num_threads(num_threads).build().map_err(|e| PyRuntimeError::new_err(e.to_string()))?;
    let (obs, rew) = pool.install(|| -> PyResult<(Vec<f64>, Vec<f64>)> {
        let mut obs = Vec::with_capacity((t + 1) * n * d);
        let mut rew = Vec::with_capacity(t * n);
        for o in venv.reset(Some(seed)).0 {
            obs.extend_from_slice(&o);
        }
        for step in a.chunks_exact(n * k) {
            for r in venv.step(step).map_err(value_error)? {
                obs.extend_from_slice(&r.obs);
                rew.push(r.reward);
            }
        }
        Ok((obs, rew))
    })?;
    Ok((obs.into_pyarray(py).reshape([t + 1, n, d])?, rew.into_pyarray(py).reshape([t, n])?))
}

/// A recording file read by `softrod::recording::Recording` (the reader of `softrod animate` and
/// `softrod view`, so Python accepts exactly what they accept): a dict of the header (a dict)
/// and numpy arrays over the F frames: step (F,) int64, time (F,), positions (F, n+1, 3),
/// directors (F, n, 3, 3), radii (F, n), forces (F, K), target (F, 3) and tip_error (F,) or
/// None. A malformed file raises ValueError with the Rust message (file:line: what is wrong);
/// an unreadable one OSError (FileNotFoundError, ...). The file is read with the GIL released
/// and costs about its size in memory while it is parsed, then the arrays (~0.4x its size:
/// each number is ~20 characters of text and 8 bytes in an array).
#[pyfunction]
fn read_recording<'py>(py: Python<'py>, path: std::path::PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let name = path.to_string_lossy().into_owned();
    let (header, arrays) = py.detach(|| -> PyResult<_> {
        let bytes = std::fs::read(&path).map_err(|e| os_error(&e, &name))?;
        let rec = Recording::from_bytes(bytes, &name).map_err(value_error)?;
        Ok((rec.header.clone(), RecordingArrays::of(rec)))
    })?;
    let f = arrays.time.len();
    let (n, k) = (header.n_elements, header.actuators.len());
    let h = PyDict::new(py);
    h.set_item("format", &header.format)?;
    h.set_item("version", header.version)?;
    h.set_item("source", &header.source)?;
    h.set_item("n_elements", header.n_elements)?;
    h.set_item("length", header.length)?;
    h.set_item("dt", header.dt)?;
    h.set_item("every_steps", header.every_steps)?;
    h.set_item("actuators", header.actuators.iter().map(|a| a.to_vec()).collect::<Vec<_>>())?;
    h.set_item("lever_arm", header.lever_arm)?;
    h.set_item("max_force", header.max_force)?;
    h.set_item("fields", header.fields.iter().map(|(a, b)| vec![a.clone(), b.clone()]).collect::<Vec<_>>())?;
    let d = PyDict::new(py);
    d.set_item("header", h)?;
    d.set_item("step", arrays.step.into_pyarray(py))?;
    d.set_item("time", arrays.time.into_pyarray(py))?;
    d.set_item("positions", arrays.positions.into_pyarray(py).reshape([f, n + 1, 3])?)?;
    d.set_item("directors", arrays.directors.into_pyarray(py).reshape([f, n, 3, 3])?)?;
    d.set_item("radii", arrays.radii.into_pyarray(py).reshape([f, n])?)?;
    d.set_item("forces", arrays.forces.into_pyarray(py).reshape([f, k])?)?;
    match arrays.target {
        Some((target, tip_error)) => {
            d.set_item("target", target.into_pyarray(py).reshape([f, 3])?)?;
            d.set_item("tip_error", tip_error.into_pyarray(py))?;
        }
        None => {
            d.set_item("target", py.None())?;
            d.set_item("tip_error", py.None())?;
        }
    }
    Ok(d)
}

/// A recording's frames as flat arrays, frame after frame.
struct RecordingArrays {
    step: Vec<i64>,
    time: Vec<f64>,
    positions: Vec<f64>,
    directors: Vec<f64>,
    radii: Vec<f64>,
    forces: Vec<f64>,
    target: Option<(Vec<f64>, Vec<f64>)>,
}

impl RecordingArrays {
    /// Moves the frames out one by one (each frame's buffers freed as it is copied).
    fn of(rec: Recording) -> Self {
        let f = rec.frames.len();
        let (n, k) = (rec.header.n_elements, rec.header.actuators.len());
        // The reader checked that every frame has a target or none does.
        let targeted = rec.frames.first().is_some_and(|fr| fr.target.is_some());
        let mut a = Self {
            step: Vec::with_capacity(f),
            time: Vec::with_capacity(f),
            positions: Vec::with_capacity(f * (n + 1) * 3),
            directors: Vec::with_capacity(f * n * 9),
            radii: Vec::with_capacity(f * n),
            forces: Vec::with_capacity(f * k),
            target: targeted.then(|| (Vec::with_capacity(3 * f), Vec::with_capacity(f))),
        };
        for fr in rec.frames {
            let r = fr.rod;
            // The reader bounds the step to i64 (numpy's int64).
            a.step.push(i64::try_from(r.step).unwrap_or(i64::MAX));
            a.time.push(r.time);
            a.positions.extend(r.positions.iter().flatten());
            a.directors.extend(r.directors.iter().flatten());
            a.radii.extend_from_slice(&r.radii);
            a.forces.extend_from_slice(&r.forces);
            if let (Some((target, tip_error)), Some(t), Some(e)) = (&mut a.target, fr.target, fr.tip_error) {
                target.extend_from_slice(&t);
                tip_error.push(e);
            }
        }
        a
    }
}

/// An I/O error as Python's OSError of its errno (FileNotFoundError, PermissionError, ...),
/// naming the file.
fn os_error(e: &std::io::Error, name: &str) -> PyErr {
    match e.raw_os_error() {
        Some(code) => {
            let text = e.to_string();
            let text = text.strip_suffix(&format!(" (os error {code})")).unwrap_or(&text).to_string();
            PyOSError::new_err((code, text, name.to_string()))
        }
        None => PyOSError::new_err(format!("{name}: {e}")),
    }
}

/// "fma" (the default build) or "pyelastica" (feature `pyelastica-bits`).
#[pyfunction]
fn arithmetic() -> &'static str {
    softrod::sim::ARITHMETIC
}

fn v3<'py>(py: Python<'py>, v: [f64; 3]) -> Bound<'py, PyArray1<f64>> {
    v.to_vec().into_pyarray(py)
}

/// Gymnasium's info dict for one env.
fn info_dict<'py>(py: Python<'py>, info: &Info) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("tip_error", info.tip_error)?;
    d.set_item("tip", v3(py, info.tip))?;
    d.set_item("target", v3(py, info.target))?;
    d.set_item("tip_acceleration", info.tip_acceleration)?;
    d.set_item("forces", info.forces().to_vec().into_pyarray(py))?;
    d.set_item("time", info.time)?;
    d.set_item("sim_steps", info.sim_steps)?;
    d.set_item("episode_step", info.episode_step)?;
    d.set_item("bonus", info.bonus)?;
    d.set_item("blow_up", info.blowup.clone())?;
    let c = &info.contact;
    d.set_item("contact_force", c.force)?;
    d.set_item("penetration", c.penetration)?;
    d.set_item("contact_steps", c.steps)?;
    d.set_item("touched", c.touched)?;
    d.set_item("vulnerable_contact", c.vulnerable)?;
    Ok(d)
}

/// Node positions (n+1, 3) of a simulation.
fn positions<'py>(py: Python<'py>, sim: &softrod::Simulation) -> Bound<'py, PyArray2<f64>> {
    let rod = &sim.rod;
    let rows: Vec<Vec<f64>> = (0..=rod.n).map(|i| rod.position.get(i).to_vec()).collect();
    PyArray2::from_vec2(py, &rows).expect("rows of 3")
}

/// Directors (n, 3, 3): row i of element k's matrix is its director d_{i+1} in global axes.
fn directors<'py>(py: Python<'py>, sim: &softrod::Simulation) -> Bound<'py, PyArray3<f64>> {
    let rod = &sim.rod;
    let mats: Vec<Vec<Vec<f64>>> = (0..rod.n).map(|k| rod.director.get(k).iter().map(|r| r.to_vec()).collect()).collect();
    PyArray3::from_vec3(py, &mats).expect("3 x 3 matrices")
}

/// One thesis environment (`softrod::Env`).
#[pyclass(module = "softrod._native")]
struct Env {
    env: softrod::Env,
}

#[pymethods]
impl Env {
    #[new]
    #[pyo3(signature = (yaml, source, overrides))]
    fn new(yaml: &str, source: &str, overrides: Vec<String>) -> PyResult<Self> {
        let cfg = config(yaml, source, overrides)?;
        Ok(Self { env: softrod::Env::new(&cfg).map_err(value_error)? })
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.obs_dim()
    }

    #[getter]
    fn nvec(&self) -> Vec<u32> {
        self.env.action_space().nvec.iter().map(|&v| v as u32).collect()
    }

    #[getter]
    fn obs_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.env.observation_space().low.to_vec().into_pyarray(py)
    }

    #[getter]
    fn obs_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.env.observation_space().high.to_vec().into_pyarray(py)
    }

    #[getter]
    fn max_episode_steps(&self) -> u64 {
        self.env.max_episode_steps()
    }

    #[getter]
    fn needs_reset(&self) -> bool {
        self.env.needs_reset()
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<(Bound<'py, PyArray1<f64>>, Bound<'py, PyDict>)> {
        let (obs, info) = self.env.reset(seed);
        Ok((obs.to_vec().into_pyarray(py), info_dict(py, &info)?))
    }

    /// (obs, reward, terminated, truncated, info).
    #[allow(clippy::type_complexity)]
    fn step<'py>(&mut self, py: Python<'py>, action: Vec<u8>) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool, Bound<'py, PyDict>)> {
        let r: StepResult = self.env.step(&action).map_err(value_error)?;
        Ok((r.obs.to_vec().into_pyarray(py), r.reward, r.terminated, r.truncated, info_dict(py, &r.info)?))
    }

    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        positions(py, self.env.simulation())
    }

    fn directors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        directors(py, self.env.simulation())
    }

    fn target<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        v3(py, self.env.target())
    }

    #[getter]
    fn rod_length(&self) -> f64 {
        let rod = &self.env.simulation().rod;
        rod.rest_lengths.iter().sum()
    }
}

/// N environments stepped on a thread pool of their own, the GIL released (`softrod::VecEnv`:
/// auto-reset in the same step, the episode's last observation returned beside the next first).
#[pyclass(module = "softrod._native")]
struct VecEnv {
    venv: softrod::VecEnv,
    pool: Pool,
    actions: Vec<u8>,
}

/// A rayon thread pool that survives `os.fork()`. A forked child has only the thread that
/// forked: the pool's workers are gone, so a job sent to them would wait forever (the child of
/// a parent that had stepped deadlocked). The pool remembers the process that built it; in
/// another process (a child) it builds a new one with as many threads, and leaks the inherited
/// one: dropping it would signal workers that do not exist (and could wait on a lock one of
/// them held at the fork). A few hundred bytes per fork, once.
struct Pool {
    pool: std::mem::ManuallyDrop<rayon::ThreadPool>,
    pid: u32,
}

impl Pool {
    fn new(num_threads: usize) -> PyResult<Self> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(num_threads)
            .build()
            .map_err(|e| PyRuntimeError::new_err(format!("thread pool: {e}")))?;
        Ok(Self { pool: std::mem::ManuallyDrop::new(pool), pid: std::process::id() })
    }

    /// The pool of this process.
    fn get(&mut self) -> PyResult<&rayon::ThreadPool> {
        if self.pid != std::process::id() {
            let fresh = Self::new(self.pool.current_num_threads())?;
            // The old pool's threads are in the parent, not here: leak it (see above).
            let old = std::mem::replace(self, fresh);
            std::mem::forget(old);
        }
        Ok(&self.pool)
    }

    fn current_num_threads(&self) -> usize {
        self.pool.current_num_threads()
    }
}

impl Drop for Pool {
    fn drop(&mut self) {
        if self.pid == std::process::id() {
            // SAFETY: the pool is not used after this (the struct is being dropped), and dropped
            // only here.
            unsafe { std::mem::ManuallyDrop::drop(&mut self.pool) }
        }
        // In a forked child, leaked: its workers are in the parent.
    }
}

/// What one vector step hands back, as arrays over the envs.
struct Batch {
    obs: Vec<f64>,
    reward: Vec<f64>,
    terminated: Vec<bool>,
    truncated: Vec<bool>,
    tip_error: Vec<f64>,
    tip: Vec<f64>,
    target: Vec<f64>,
    tip_acceleration: Vec<f64>,
    forces: Vec<f64>,
    time: Vec<f64>,
    episode_step: Vec<u64>,
    bonus: Vec<bool>,
    blow_up: Vec<Option<String>>,
    contact_force: Vec<f64>,
    penetration: Vec<f64>,
    vulnerable_contact: Vec<bool>,
    final_obs: Vec<f64>,
    has_final: Vec<bool>,
}

impl Batch {
    fn gather(results: &[StepResult], obs_dim: usize, actuators: usize) -> Self {
        let n = results.len();
        let mut b = Batch {
            obs: Vec::with_capacity(n * obs_dim),
            reward: Vec::with_capacity(n),
            terminated: Vec::with_capacity(n),
            truncated: Vec::with_capacity(n),
            tip_error: Vec::with_capacity(n),
            tip: Vec::with_capacity(3 * n),
            target: Vec::with_capacity(3 * n),
            tip_acceleration: Vec::with_capacity(n),
            forces: Vec::with_capacity(actuators * n),
            time: Vec::with_capacity(n),
            episode_step: Vec::with_capacity(n),
            bonus: Vec::with_capacity(n),
            blow_up: Vec::with_capacity(n),
            contact_force: Vec::with_capacity(n),
            penetration: Vec::with_capacity(n),
            vulnerable_contact: Vec::with_capacity(n),
            final_obs: vec![0.0; n * obs_dim],
            has_final: Vec::with_capacity(n),
        };
        for (i, r) in results.iter().enumerate() {
            b.obs.extend_from_slice(&r.obs);
            b.reward.push(r.reward);
            b.terminated.push(r.terminated);
            b.truncated.push(r.truncated);
            let info = &r.info;
            b.tip_error.push(info.tip_error);
            b.tip.extend_from_slice(&info.tip);
            b.target.extend_from_slice(&info.target);
            b.tip_acceleration.push(info.tip_acceleration);
            b.forces.extend_from_slice(info.forces());
            b.time.push(info.time);
            b.episode_step.push(info.episode_step);
            b.bonus.push(info.bonus);
            b.blow_up.push(info.blowup.clone());
            b.contact_force.push(info.contact.force);
            b.penetration.push(info.contact.penetration);
            b.vulnerable_contact.push(info.contact.vulnerable);
            b.has_final.push(info.final_observation.is_some());
            if let Some(f) = &info.final_observation {
                b.final_obs[i * obs_dim..(i + 1) * obs_dim].copy_from_slice(f);
            }
        }
        b
    }

    fn into_py<'py>(self, py: Python<'py>, n: usize, obs_dim: usize, actuators: usize) -> PyResult<Bound<'py, PyDict>> {
        let shaped = |v: Vec<f64>, cols: usize| v.into_pyarray(py).reshape([n, cols]);
        let d = PyDict::new(py);
        d.set_item("obs", shaped(self.obs, obs_dim)?)?;
        d.set_item("reward", self.reward.into_pyarray(py))?;
        d.set_item("terminated", self.terminated.into_pyarray(py))?;
        d.set_item("truncated", self.truncated.into_pyarray(py))?;
        d.set_item("tip_error", self.tip_error.into_pyarray(py))?;
        d.set_item("tip", shaped(self.tip, 3)?)?;
        d.set_item("target", shaped(self.target, 3)?)?;
        d.set_item("tip_acceleration", self.tip_acceleration.into_pyarray(py))?;
        d.set_item("forces", shaped(self.forces, actuators)?)?;
        d.set_item("time", self.time.into_pyarray(py))?;
        d.set_item("episode_step", self.episode_step.into_pyarray(py))?;
        d.set_item("bonus", self.bonus.into_pyarray(py))?;
        d.set_item("blow_up", self.blow_up)?;
        d.set_item("contact_force", self.contact_force.into_pyarray(py))?;
        d.set_item("penetration", self.penetration.into_pyarray(py))?;
        d.set_item("vulnerable_contact", self.vulnerable_contact.into_pyarray(py))?;
        d.set_item("final_obs", shaped(self.final_obs, obs_dim)?)?;
        d.set_item("has_final", self.has_final.into_pyarray(py))?;
        Ok(d)
    }
}

fn autoreset_mode(name: &str) -> PyResult<AutoReset> {
    match name {
        "same_step" => Ok(AutoReset::SameStep),
        "next_step" => Ok(AutoReset::NextStep),
        other => Err(PyValueError::new_err(format!("autoreset = {other:?}: allowed \"same_step\" or \"next_step\""))),
    }
}

impl VecEnv {
    fn dims(&self) -> (usize, usize, usize) {
        let e = &self.venv.envs()[0];
        (self.venv.num_envs(), e.obs_dim(), self.venv.action_len())
    }
}

#[pymethods]
impl VecEnv {
    /// `num_threads` = 0: one per core.
    #[new]
    #[pyo3(signature = (yaml, source, overrides, num_envs, num_threads=0, autoreset="same_step"))]
    fn new(yaml: &str, source: &str, overrides: Vec<String>, num_envs: usize, num_threads: usize, autoreset: &str) -> PyResult<Self> {
        let mode = autoreset_mode(autoreset)?;
        if !(1..=softrod::rl::MAX_ENVS).contains(&num_envs) {
            return Err(PyValueError::new_err(format!(
                "num_envs = {num_envs}: allowed an integer in 1..={}",
                softrod::rl::MAX_ENVS
            )));
        }
        if num_threads > 1024 {
            return Err(PyValueError::new_err(format!("num_threads = {num_threads}: allowed an integer in 0..=1024 (0: one per core)")));
        }
        let cfg = config(yaml, source, overrides)?;
        let venv = softrod::VecEnv::new(&cfg, num_envs).map_err(value_error)?.with_autoreset(mode);
        let pool = Pool::new(num_threads)?;
        let actions = Vec::with_capacity(num_envs * venv.action_len());
        Ok(Self { venv, pool, actions })
    }

    #[getter]
    fn num_envs(&self) -> usize {
        self.venv.num_envs()
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.venv.envs()[0].obs_dim()
    }

    #[getter]
    fn nvec(&self) -> Vec<u32> {
        self.venv.envs()[0].action_space().nvec.iter().map(|&v| v as u32).collect()
    }

    #[getter]
    fn obs_low<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.venv.envs()[0].observation_space().low.to_vec().into_pyarray(py)
    }

    #[getter]
    fn obs_high<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.venv.envs()[0].observation_space().high.to_vec().into_pyarray(py)
    }

    #[getter]
    fn autoreset(&self) -> &'static str {
        match self.venv.autoreset() {
            AutoReset::SameStep => "same_step",
            AutoReset::NextStep => "next_step",
        }
    }

    #[getter]
    fn num_threads(&self) -> usize {
        self.pool.current_num_threads()
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> PyResult<Bound<'py, PyDict>> {
        let (n, obs_dim, k) = self.dims();
        let (venv, pool) = (&mut self.venv, self.pool.get()?);
        py.detach(|| pool.install(|| venv.reset(seed)));
        Batch::gather(self.venv.results(), obs_dim, k).into_py(py, n, obs_dim, k)
    }

    /// `actions`: (num_envs, actuators) integers in {0, 1, 2}.
    fn step<'py>(&mut self, py: Python<'py>, actions: PyReadonlyArray2<'py, u8>) -> PyResult<Bound<'py, PyDict>> {
        let (n, obs_dim, k) = self.dims();
        if actions.shape() != [n, k] {
            return Err(PyValueError::new_err(format!("actions: shape {:?}, expected ({n}, {k})", actions.shape())));
        }
        self.actions.clear();
        self.actions.extend(actions.as_array().iter().copied());
        let (venv, pool, a) = (&mut self.venv, self.pool.get()?, &self.actions);
        py.detach(|| pool.install(|| venv.step(a).map(|_| ()))).map_err(value_error)?;
        Batch::gather(self.venv.results(), obs_dim, k).into_py(py, n, obs_dim, k)
    }
}

/// The simulator alone (`softrod::Simulation`), for work without RL.
#[pyclass(module = "softrod._native")]
struct Simulation {
    sim: softrod::Simulation,
}

/// Steps of `run` between two looks for a signal (Ctrl-C): about 2^20 element-steps (tens of
/// milliseconds), at most 10 000 steps.
fn signal_interval(n_elements: usize) -> u64 {
    ((1u64 << 20) / (n_elements as u64 + 1)).clamp(1, 10_000)
}

fn blow_up(e: softrod::BlowUp) -> PyErr {
    BlowUpError::new_err(e.to_string())
}

#[pymethods]
impl Simulation {
    #[new]
    #[pyo3(signature = (yaml, source, overrides))]
    fn new(yaml: &str, source: &str, overrides: Vec<String>) -> PyResult<Self> {
        let cfg = config(yaml, source, overrides)?;
        Ok(Self { sim: softrod::Simulation::new(&cfg).map_err(value_error)? })
    }

    /// One time step (dt).
    fn step(&mut self) -> PyResult<()> {
        self.sim.step().map_err(blow_up)
    }

    /// `n` time steps (`softrod::Simulation::run_until`), the GIL released; every
    /// [`signal_interval`] steps it takes the GIL for a moment to run Python's signal handlers.
    /// On an exception (KeyboardInterrupt from Ctrl-C) the run ends at that step, the state
    /// exactly that of a run of the steps done (`steps` says how many), and the exception is raised.
    fn run(&mut self, py: Python<'_>, n: u64) -> PyResult<()> {
        let every = signal_interval(self.sim.rod.n);
        let mut raised = None;
        let sim = &mut self.sim;
        let result = py.detach(|| {
            sim.run_until(n, every, || match Python::attach(|py| py.check_signals()) {
                Ok(()) => false,
                Err(e) => {
                    raised = Some(e);
                    true
                }
            })
        });
        match raised {
            Some(e) => Err(e),
            None => result.map(|_| ()).map_err(blow_up),
        }
    }

    /// Steps of `run` between two looks for Ctrl-C.
    #[getter]
    fn _signal_interval(&self) -> u64 {
        signal_interval(self.sim.rod.n)
    }

    /// Holds the commands `u` (each -1, 0 or +1) for one control step.
    fn control_step(&mut self, py: Python<'_>, u: Vec<i8>) -> PyResult<()> {
        let sim = &mut self.sim;
        match py.detach(|| sim.control_step(&u)) {
            Ok(()) => Ok(()),
            Err(softrod::Error::BlowUp(b)) => Err(blow_up(b)),
            Err(e) => Err(value_error(e)),
        }
    }

    /// Exactly one force per actuator (a short list would leave the rest at zero).
    fn set_forces(&mut self, forces: Vec<f64>) -> PyResult<()> {
        let count = self.sim.actuation.forces().len();
        if forces.len() != count {
            return Err(PyValueError::new_err(format!("forces: {} values: expected exactly {count} (one per actuator)", forces.len())));
        }
        self.sim.actuation.set_forces(&forces).map_err(value_error)
    }

    fn forces<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        self.sim.actuation.forces().to_vec().into_pyarray(py)
    }

    fn tip<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        v3(py, self.sim.tip())
    }

    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        positions(py, &self.sim)
    }

    fn velocities<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        let rod = &self.sim.rod;
        let rows: Vec<Vec<f64>> = (0..=rod.n).map(|i| rod.velocity.get(i).to_vec()).collect();
        PyArray2::from_vec2(py, &rows).expect("rows of 3")
    }

    fn directors<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray3<f64>> {
        directors(py, &self.sim)
    }

    #[getter]
    fn time(&self) -> f64 {
        self.sim.time
    }

    #[getter]
    fn steps(&self) -> u64 {
        self.sim.steps
    }

    #[getter]
    fn dt(&self) -> f64 {
        self.sim.dt
    }

    #[getter]
    fn steps_per_control(&self) -> u64 {
        self.sim.steps_per_control
    }

    #[getter]
    fn n_elements(&self) -> usize {
        self.sim.rod.n
    }
}

/// One case of the Elastica RL benchmark's arm (`softrod::arm::ArmEnv`, gym-softrobot 0.3.0's
/// numbers): "tracking" (case 1), "reach" (case 2), "obstacle" (case 3), "obstacle_random" (case 4).
#[pyclass(module = "softrod._native")]
struct ArmEnv {
    env: softrod::arm::ArmEnv,
}

#[pymethods]
impl ArmEnv {
    #[new]
    #[pyo3(signature = (case, costly_blowup=false))]
    fn new(case: &str, costly_blowup: bool) -> PyResult<Self> {
        let task = match case {
            "tracking" => softrod::arm::ArmTask::Tracking,
            "reach" => softrod::arm::ArmTask::reach(),
            "obstacle" => softrod::arm::ArmTask::StructuredObstacles,
            "obstacle_random" => softrod::arm::ArmTask::RandomObstacles,
            _ => return Err(PyValueError::new_err(format!("case = {case:?}: allowed 'tracking', 'reach', 'obstacle' or 'obstacle_random'"))),
        };
        let mut cfg = task.port_config();
        if costly_blowup {
            cfg = cfg.with_costly_blowup();
        }
        Ok(Self { env: softrod::arm::ArmEnv::with_config(task, cfg).map_err(value_error)? })
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.obs_dim()
    }

    #[getter]
    fn action_dim(&self) -> usize {
        self.env.action_dim()
    }

    #[getter]
    fn max_episode_steps(&self) -> u64 {
        let c = self.env.config();
        c.episode_steps().div_ceil(c.steps_per_action)
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArray1<f64>> {
        self.env.reset(seed).into_pyarray(py)
    }

    /// A tracking episode on given draws of the moving target (t_0, 3 x 3 frequencies, 3 signs),
    /// e.g. those gym-softrobot's generator made.
    fn reset_with_path<'py>(&mut self, py: Python<'py>, offset: f64, frequencies: [[f64; 3]; 3], signs: [f64; 3]) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let c = self.env.config();
        let path = softrod::arm::TrackingPath::new(offset, frequencies, signs, c.final_time, c.dt);
        Ok(self.env.reset_with_path(path).map_err(value_error)?.into_pyarray(py))
    }

    /// A random-obstacle episode among 12 given cylinders: (start (mm), unit axis, length, radius) each.
    fn reset_with_cylinders<'py>(&mut self, py: Python<'py>, cylinders: Vec<([f64; 3], [f64; 3], f64, f64)>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        let cs = cylinders.into_iter().map(|(start, direction, length, radius)| softrod::arm::Cylinder { start, direction, length, radius }).collect();
        Ok(self.env.reset_with_cylinders(cs).map_err(value_error)?.into_pyarray(py))
    }

    /// Simulation steps with a cylinder touched since the last call.
    fn take_contact_steps(&mut self) -> u64 {
        self.env.take_contact_steps()
    }

    /// (obs, reward, terminated, truncated, tip_target_distance (m), orientation_distance).
    #[allow(clippy::type_complexity)]
    fn step<'py>(&mut self, py: Python<'py>, action: Vec<f64>) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool, f64, f64)> {
        let s = self.env.step(&action).map_err(value_error)?;
        Ok((s.obs.into_pyarray(py), s.reward, s.terminated, s.truncated, s.tip_target_distance, s.orientation_distance))
    }

    /// (n + 1, 3) node positions (mm).
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        positions(py, self.env.simulation())
    }

    /// The target now (mm).
    fn target<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        v3(py, self.env.target())
    }
}

/// The benchmark's case 1 ("tracking"), 2 ("reaching"), 3 ("obstacle") or 4 ("obstacle_random") as its original code
/// (Elastica-RL-control) ran it (`softrod::arm::OriginalEnv`, SI units).
#[pyclass(module = "softrod._native")]
struct OriginalArmEnv {
    env: softrod::arm::OriginalEnv,
}

#[pymethods]
impl OriginalArmEnv {
    /// `control_point_fractions`: the muscles' inner control points as fractions of the arm
    /// (None: evenly spaced; cases 3-4's code before 2020-11-02 had them at 0.4 and 0.9).
    #[new]
    #[pyo3(signature = (case, control_point_fractions=None))]
    fn new(case: &str, control_point_fractions: Option<Vec<f64>>) -> PyResult<Self> {
        let case = match case {
            "tracking" => softrod::arm::OriginalCase::Tracking,
            "reaching" => softrod::arm::OriginalCase::Reaching,
            "obstacle" => softrod::arm::OriginalCase::StructuredObstacles,
            "obstacle_random" => softrod::arm::OriginalCase::RandomObstacles,
            _ => return Err(PyValueError::new_err(format!("case = {case:?}: allowed 'tracking', 'reaching', 'obstacle' or 'obstacle_random'"))),
        };
        let mut cfg = softrod::arm::OriginalConfig::of(case);
        cfg.control_point_fractions = control_point_fractions;
        Ok(Self { env: softrod::arm::OriginalEnv::with_config(cfg).map_err(|e| PyValueError::new_err(e.to_string()))? })
    }

    #[getter]
    fn obs_dim(&self) -> usize {
        self.env.obs_dim()
    }

    #[getter]
    fn action_dim(&self) -> usize {
        self.env.action_dim()
    }

    #[getter]
    fn max_episode_steps(&self) -> u64 {
        self.env.config().episode_actions()
    }

    #[pyo3(signature = (seed=None))]
    fn reset<'py>(&mut self, py: Python<'py>, seed: Option<u64>) -> Bound<'py, PyArray1<f64>> {
        self.env.reset(seed).into_pyarray(py)
    }

    /// An episode on given draws of the target: its start (m) and its directions (theta_1,
    /// theta_2), the first at the start and one every 500 actions after.
    fn reset_with_draws<'py>(&mut self, py: Python<'py>, start: [f64; 3], directions: Vec<[f64; 2]>) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.env.reset_with_draws(start, &directions).map_err(value_error)?.into_pyarray(py))
    }

    /// A case 2 episode with a given target: its position (m) and orientation angle theta_y (rad).
    fn reset_with_target<'py>(&mut self, py: Python<'py>, position: [f64; 3], theta_y: f64) -> PyResult<Bound<'py, PyArray1<f64>>> {
        Ok(self.env.reset_with_target(position, theta_y).map_err(value_error)?.into_pyarray(py))
    }

    /// Simulation steps with a cylinder touched since the last call (case 3).
    fn take_contact_steps(&mut self) -> u64 {
        self.env.take_contact_steps()
    }

    /// (obs, reward, terminated, truncated, tip_target_distance (m)).
    fn step<'py>(&mut self, py: Python<'py>, action: Vec<f64>) -> PyResult<(Bound<'py, PyArray1<f64>>, f64, bool, bool, f64)> {
        let s = self.env.step(&action).map_err(value_error)?;
        Ok((s.obs.into_pyarray(py), s.reward, s.terminated, s.truncated, s.tip_target_distance))
    }

    /// (n + 1, 3) node positions (m).
    fn positions<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray2<f64>> {
        positions(py, self.env.simulation())
    }

    /// The target now (m).
    fn target<'py>(&self, py: Python<'py>) -> Bound<'py, PyArray1<f64>> {
        v3(py, self.env.target().position)
    }
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Env>()?;
    m.add_class::<VecEnv>()?;
    m.add_class::<Simulation>()?;
    m.add_class::<ArmEnv>()?;
    m.add_class::<OriginalArmEnv>()?;
    m.add("BlowUpError", m.py().get_type::<BlowUpError>())?;
    m.add_function(wrap_pyfunction!(thesis_yaml, m)?)?;
    m.add_function(wrap_pyfunction!(resolve_config, m)?)?;
    m.add_function(wrap_pyfunction!(arithmetic, m)?)?;
    m.add_function(wrap_pyfunction!(thesis_runs, m)?)?;
    m.add_function(wrap_pyfunction!(reference_vec_rollout, m)?)?;
    m.add_function(wrap_pyfunction!(read_recording, m)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
