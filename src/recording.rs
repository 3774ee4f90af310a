//! Whole-rod recordings: node positions, directors, radii, actuator forces and the target at a
//! chosen interval, in one self-describing file (`simulate --record-rod`, `rollout --record`,
//! `eval --record`; read by `softrod animate`, `softrod view` and the Python package's
//! `softrod.load_recording`).
//!
//! Format: JSON Lines. The first line is the [`Header`] (`"format": "softrod-recording"`, a
//! version, the rod's size, the time step, the actuator layout, the units); every further line is
//! one [`Frame`]. Why JSON Lines: any language reads it without a schema library (Python's `json`,
//! the browser's `JSON.parse`), a cut-short run still leaves every frame written before the cut,
//! numbers are written in shortest round-trip form (they read back bit for bit), and the size is
//! modest (the 30-element thesis rod is ~7 KB a frame: 0.44 MB for a 60-step episode recorded
//! every control step).
//! A binary format would be ~3x smaller, but would need a reader in each language.
#![warn(missing_docs)]

use crate::error::Error;
pub use crate::contact::{ObstacleKind, ObstacleSample};
use crate::sim::{RodSample, Simulation};
use crate::vec3::V3;
use serde::{Deserialize, Serialize};
use std::io::Write;

/// The `format` field of every recording's header.
pub const FORMAT: &str = "softrod-recording";
/// The version this build writes and reads.
pub const VERSION: u32 = 1;

/// The first line: what the frames hold and how to read them.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// Always [`FORMAT`].
    pub format: String,
    /// [`VERSION`].
    pub version: u32,
    /// What wrote it: `simulate`, `rollout` or `eval`.
    pub source: String,
    /// Elements n (n + 1 nodes).
    pub n_elements: usize,
    /// Rest length of the rod (m).
    pub length: f64,
    /// Simulation time step (s).
    pub dt: f64,
    /// Simulation steps between two frames.
    pub every_steps: u64,
    /// Each actuator's direction (cos phi, sin phi) in the thesis frame (D1, D2) = (-d2, d1) of the
    /// last element; actuator i sits at lever_arm * r from the axis there and pushes along d3.
    pub actuators: Vec<[f64; 2]>,
    /// Lever arm as a fraction of the last element's radius.
    pub lever_arm: f64,
    /// Upper clamp of each actuator force (N).
    pub max_force: f64,
    /// Units and layout of the frame fields, for a reader without this documentation.
    pub fields: Vec<(String, String)>,
}

impl Header {
    /// The header of a recording of `sim` every `every_steps` steps, written by `source`.
    pub fn new(source: &str, sim: &Simulation, every_steps: u64) -> Self {
        let a = &sim.actuation;
        let rod = &sim.rod;
        let field = |k: &str, v: &str| (k.to_string(), v.to_string());
        Self {
            format: FORMAT.into(),
            version: VERSION,
            source: source.into(),
            n_elements: rod.n,
            length: rod.rest_lengths.iter().sum(),
            dt: sim.dt,
            every_steps,
            actuators: a.directions().iter().map(|&(c, s)| [c, s]).collect(),
            lever_arm: a.lever_arm(),
            max_force: a.max_force,
            fields: vec![
                field("step", "simulation steps completed"),
                field("time", "s"),
                field("positions", "m, n+1 nodes x [x, y, z], global frame"),
                field("directors", "n elements x [d1 | d2 | d3] (row-major 3x3: rows are the directors in global components)"),
                field("radii", "m, n elements, current radius"),
                field("forces", "N, one per actuator"),
                field("target", "m, [x, y, z] or null (no target)"),
                field("tip_error", "m, |tip - target| or null"),
                field(
                    "obstacles",
                    "absent without obstacles; each: kind (cylinder, sphere, plane), center (m: a cylinder's midpoint, a plane's origin), \
                     axis (a cylinder's unit direction, a plane's unit normal, zeros for a sphere), length (m), radius (m), \
                     force (N, on the obstacle, last step), contact (m, where it is touched, absent when not), touching, vulnerable",
                ),
            ],
        }
    }
}

/// One recorded instant: the rod (its fields flattened into the frame's JSON object), the target
/// and the obstacles.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Frame {
    /// Step, time, positions, directors, radii, forces.
    #[serde(flatten)]
    pub rod: RodSample,
    /// The target (m), if there is one.
    pub target: Option<V3>,
    /// |tip - target| (m), if there is a target.
    pub tip_error: Option<f64>,
    /// The obstacles where they are at this instant (absent from the file without obstacles).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<ObstacleSample>,
}

impl Frame {
    /// The tip (last node).
    pub fn tip(&self) -> V3 {
        *self.rod.positions.last().unwrap_or(&[0.0; 3])
    }

    /// Overwrites `self` with `sim`'s state (reusing the buffers: no allocation once they are sized).
    fn fill(&mut self, sim: &Simulation, target: Option<V3>) {
        self.rod.fill(&sim.rod, sim.actuation.forces(), sim.steps, sim.time, 0.0);
        self.target = target;
        self.tip_error = target.map(|t| crate::vec3::norm(crate::vec3::sub(sim.rod.tip(), t)));
        self.obstacles.clear();
        self.obstacles.extend(sim.obstacles().iter().map(|o| ObstacleSample::of(o, &sim.rod)));
    }

    fn is_finite(&self) -> bool {
        let r = &self.rod;
        r.positions.iter().flatten().chain(r.directors.iter().flatten()).chain(&r.radii).all(|x| x.is_finite())
    }

    /// The first field holding a non-finite number, if any.
    fn non_finite(&self) -> Option<&'static str> {
        let r = &self.rod;
        let fields: [(&'static str, bool); 8] = [
            ("time", r.time.is_finite()),
            ("positions", finite(r.positions.iter().flatten())),
            ("directors", finite(r.directors.iter().flatten())),
            ("radii", finite(&r.radii)),
            ("forces", finite(&r.forces)),
            ("target", finite(self.target.iter().flatten())),
            ("tip_error", finite(&self.tip_error)),
            (
                "obstacles",
                self.obstacles.iter().all(|o| finite(o.center.iter().chain(&o.axis).chain(&o.force).chain(o.contact.iter().flatten()).chain([&o.length, &o.radius]))),
            ),
        ];
        fields.into_iter().find(|&(_, ok)| !ok).map(|(name, _)| name)
    }
}

fn finite<'a>(v: impl IntoIterator<Item = &'a f64>) -> bool {
    v.into_iter().all(|x| x.is_finite())
}

impl Header {
    /// The first field holding a non-finite number, if any.
    fn non_finite(&self) -> Option<&'static str> {
        let fields = [
            ("length", self.length.is_finite()),
            ("dt", self.dt.is_finite()),
            ("actuators", finite(self.actuators.iter().flatten())),
            ("lever_arm", self.lever_arm.is_finite()),
            ("max_force", self.max_force.is_finite()),
        ];
        fields.into_iter().find(|&(_, ok)| !ok).map(|(name, _)| name)
    }
}

/// Writes a recording: the header at creation, then one line per [`Writer::frame`].
pub struct Writer<W: Write> {
    out: W,
    frame: Frame,
    frames: usize,
    every_steps: u64,
}

impl<W: Write> Writer<W> {
    /// Writes `header` to `out`.
    pub fn new(mut out: W, header: &Header) -> std::io::Result<Self> {
        serde_json::to_writer(&mut out, header)?;
        out.write_all(b"\n")?;
        Ok(Self { out, frame: Frame::default(), frames: 0, every_steps: header.every_steps })
    }

    /// Simulation steps between frames, as the header says.
    pub fn every_steps(&self) -> u64 {
        self.every_steps
    }

    /// Appends `sim`'s current state (and `target`, when there is one) as a frame. A state with a
    /// non-finite value (a blow-up) is not written: returns `Ok(false)`.
    pub fn frame(&mut self, sim: &Simulation, target: Option<V3>) -> std::io::Result<bool> {
        self.frame.fill(sim, target);
        self.write_frame()
    }

    /// Fills the frame buffer from `sim` without writing it ([`Self::write_staged`] writes it).
    fn stage(&mut self, sim: &Simulation, target: Option<V3>) {
        self.frame.fill(sim, target);
    }

    /// Writes the frame last staged.
    fn write_staged(&mut self) -> std::io::Result<bool> {
        self.write_frame()
    }

    /// Appends a whole-rod sample taken inside [`Simulation::run`] (see
    /// [`crate::sim::Recorder::with_rod`]: sampling there leaves the run's bits unchanged, which
    /// stopping the run on every frame would not). Non-finite samples are skipped, as in [`Self::frame`].
    pub fn sample(&mut self, s: &RodSample) -> std::io::Result<bool> {
        self.frame.rod.clone_from(s);
        self.frame.target = None;
        self.frame.tip_error = None;
        self.frame.obstacles.clone_from(&s.obstacles);
        self.write_frame()
    }

    fn write_frame(&mut self) -> std::io::Result<bool> {
        if !self.frame.is_finite() {
            return Ok(false);
        }
        serde_json::to_writer(&mut self.out, &self.frame)?;
        self.out.write_all(b"\n")?;
        self.frames += 1;
        Ok(true)
    }

    /// Frames written so far.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Flushes and returns the output.
    pub fn finish(mut self) -> std::io::Result<W> {
        self.out.flush()?;
        Ok(self.out)
    }
}

/// A recording read back.
#[derive(Clone, Debug, PartialEq)]
pub struct Recording {
    /// The header line.
    pub header: Header,
    /// The frames, in order.
    pub frames: Vec<Frame>,
}

impl Recording {
    /// Reads a recording file.
    pub fn read(path: &str) -> Result<Self, Error> {
        let bytes = std::fs::read(path).map_err(|e| Error::Io { path: path.into(), message: e.to_string() })?;
        Self::from_bytes(bytes, path)
    }

    /// Parses a recording's bytes: text that is not UTF-8 is refused with the line of the first
    /// bad byte (`path` names the file in errors), the text as [`Self::parse`] reads it. The
    /// bytes are freed before the frames are returned (what the Python package's
    /// `load_recording` reads through, so that a file costs about its size once in memory).
    pub fn from_bytes(bytes: Vec<u8>, path: &str) -> Result<Self, Error> {
        let text = String::from_utf8(bytes).map_err(|e| {
            let at = e.utf8_error().valid_up_to();
            let line = 1 + e.as_bytes()[..at].iter().filter(|&&b| b == b'\n').count();
            Error::Parse { path: path.into(), line, message: format!("not UTF-8 text (byte {at} of the file): a recording is JSON Lines text") }
        })?;
        Self::parse(&text, path)
    }

    /// Parses a recording's text (`path` names it in errors, with the 1-based line).
    pub fn parse(text: &str, path: &str) -> Result<Self, Error> {
        let err = |line: usize, message: String| Error::Parse { path: path.into(), line, message };
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (i, first) = lines.next().ok_or_else(|| err(1, "empty file: a recording starts with its header line".into()))?;
        let value = serde_json::from_str::<serde_json::Value>(first);
        let format = value.as_ref().ok().and_then(|v| v.get("format").and_then(|f| f.as_str()).map(str::to_string));
        if format.as_deref() != Some(FORMAT) {
            // A header line that names the format but is not JSON (cut short, a number out of
            // range such as 1e400): say what the JSON error is rather than "not a recording".
            if let (Err(e), true) = (&value, first.contains(FORMAT)) {
                return Err(err(i + 1, format!("header: {}", json_message(e))));
            }
            return Err(err(i + 1, format!("not a softrod recording: the first line must be a JSON header with \"format\": \"{FORMAT}\"")));
        }
        // The version first (an integer: 1.0 or true is not a version), so that a later version's
        // other fields are not reported as errors.
        let version = value.as_ref().ok().and_then(|v| v.get("version"));
        if version.and_then(serde_json::Value::as_u64) != Some(u64::from(VERSION)) {
            let shown = version.map_or_else(|| "missing".to_string(), |v| v.to_string());
            return Err(err(i + 1, format!("recording version {shown} (this build reads version {VERSION})")));
        }
        drop(value);
        let header: Header = serde_json::from_str(first).map_err(|e| err(i + 1, format!("header: {}", why(first, &e, HEADER_FIELDS))))?;
        // What the header promises, in the ranges a simulation can have (animate and view divide by
        // these and size their buffers by them).
        let elements = crate::rod::construction::N_ELEMENTS_RANGE;
        if !elements.contains(&header.n_elements) {
            return Err(err(i + 1, format!("header: n_elements = {}: allowed {}..={}", header.n_elements, elements.start(), elements.end())));
        }
        // animate scales the force arrows by max_force (0 made every drawn point NaN, reported as
        // "positions are not finite").
        for (name, v) in [("length", header.length), ("dt", header.dt), ("max_force", header.max_force)] {
            if !(v.is_finite() && v > 0.0) {
                return Err(err(i + 1, format!("header: {name} = {v}: allowed a finite number > 0")));
            }
        }
        if !(header.lever_arm.is_finite() && (0.0..=1.0).contains(&header.lever_arm)) {
            return Err(err(i + 1, format!("header: lever_arm = {}: allowed a number in [0, 1] (of the radius)", header.lever_arm)));
        }
        let max_k = crate::actuation::MAX_ACTUATORS;
        if !(1..=max_k).contains(&header.actuators.len()) {
            return Err(err(i + 1, format!("header: {} actuators: allowed 1..={max_k}", header.actuators.len())));
        }
        if header.every_steps == 0 {
            return Err(err(i + 1, "header: every_steps = 0: allowed an integer >= 1".into()));
        }
        // Every number finite. serde_json refuses NaN and Infinity tokens and a number that
        // overflows f64 (1e400: "number out of range"), so this holds for any parsed file; it is
        // checked anyway, so that a change of the JSON reader cannot let one through.
        if let Some(name) = header.non_finite() {
            return Err(err(i + 1, format!("header: {name}: allowed finite numbers")));
        }
        let (n, k) = (header.n_elements, header.actuators.len());
        let mut frames: Vec<Frame> = Vec::new();
        // The line of the first frame, whose target (or none) every other frame must match.
        let mut first_line = 0;
        for (i, l) in lines {
            let f: Frame = serde_json::from_str(l).map_err(|e| err(i + 1, format!("frame: {}", why(l, &e, FRAME_FIELDS))))?;
            if let Some(name) = f.non_finite() {
                return Err(err(i + 1, format!("frame: {name}: allowed finite numbers")));
            }
            // A simulation never runs 2^63 steps; readers hold the step in an i64 (numpy's int64).
            if f.rod.step > i64::MAX as u64 {
                return Err(err(i + 1, format!("frame: step = {}: allowed 0..={}", f.rod.step, i64::MAX)));
            }
            if f.target.is_some() != f.tip_error.is_some() {
                return Err(err(
                    i + 1,
                    format!(
                        "frame: target is {} but tip_error is {}: a frame has both (a target) or neither",
                        if f.target.is_some() { "set" } else { "null" },
                        if f.tip_error.is_some() { "set" } else { "null" }
                    ),
                ));
            }
            match frames.first() {
                None => first_line = i + 1,
                Some(first) if first.target.is_some() != f.target.is_some() => {
                    let (this, that) = if f.target.is_some() { ("a target", "none") } else { ("no target", "one") };
                    return Err(err(
                        i + 1,
                        format!("frame: target: this frame has {this} but the first frame (line {first_line}) has {that}: every frame has a target or none does"),
                    ));
                }
                Some(_) => {}
            }
            if let Some(prev) = frames.last() {
                if !(f.rod.time >= prev.rod.time) {
                    return Err(err(i + 1, format!("frame time {} s is before the previous frame's {} s: frames must run forward in time", f.rod.time, prev.rod.time)));
                }
            }
            if f.rod.positions.len() != n + 1 || f.rod.directors.len() != n || f.rod.radii.len() != n || f.rod.forces.len() != k {
                return Err(err(
                    i + 1,
                    format!(
                        "frame sizes: {} positions, {} directors, {} radii, {} forces (the header says {} nodes, {n} elements, {k} actuators)",
                        f.rod.positions.len(),
                        f.rod.directors.len(),
                        f.rod.radii.len(),
                        f.rod.forces.len(),
                        n + 1
                    ),
                ));
            }
            frames.push(f);
        }
        if frames.is_empty() {
            return Err(err(1, "the recording has a header but no frames".into()));
        }
        Ok(Self { header, frames })
    }
}

/// A field of a JSON line and a check that its value has the field's type.
type FieldCheck = (&'static str, fn(&serde_json::Value) -> Result<(), serde_json::Error>);

fn check<T: serde::de::DeserializeOwned>(v: &serde_json::Value) -> Result<(), serde_json::Error> {
    T::deserialize(v).map(drop)
}

const HEADER_FIELDS: &[FieldCheck] = &[
    ("format", check::<String>),
    ("version", check::<u32>),
    ("source", check::<String>),
    ("n_elements", check::<usize>),
    ("length", check::<f64>),
    ("dt", check::<f64>),
    ("every_steps", check::<u64>),
    ("actuators", check::<Vec<[f64; 2]>>),
    ("lever_arm", check::<f64>),
    ("max_force", check::<f64>),
    ("fields", check::<Vec<(String, String)>>),
];

const FRAME_FIELDS: &[FieldCheck] = &[
    ("step", check::<u64>),
    ("time", check::<f64>),
    ("positions", check::<Vec<V3>>),
    ("directors", check::<Vec<[f64; 9]>>),
    ("radii", check::<Vec<f64>>),
    ("forces", check::<Vec<f64>>),
    ("target", check::<Option<V3>>),
    ("tip_error", check::<Option<f64>>),
    ("obstacles", check::<Vec<ObstacleSample>>),
];

/// serde_json's message without its " at line 1 column c" (line 1 of the one line it read, not
/// of the file), the column kept.
fn json_message(e: &serde_json::Error) -> String {
    let s = e.to_string();
    let suffix = format!(" at line {} column {}", e.line(), e.column());
    match s.strip_suffix(&suffix) {
        Some(m) if e.line() > 0 => format!("{m} (column {})", e.column()),
        _ => s,
    }
}

/// Why a line did not deserialize: the first of `fields` whose value has the wrong type, named
/// (serde_json's message names no field), else serde_json's message (not JSON, a missing field).
fn why(line: &str, e: &serde_json::Error, fields: &[FieldCheck]) -> String {
    if let Ok(serde_json::Value::Object(o)) = serde_json::from_str::<serde_json::Value>(line) {
        for (name, check) in fields {
            if let Some(Err(fe)) = o.get(*name).map(check) {
                return format!("{name}: {fe}");
            }
        }
    }
    json_message(e)
}

/// Records an [`Env`](crate::env::Env) episode every `every` control steps (and its last step):
/// call [`EnvRecorder::observe`] after the reset and after every step. The header is written at
/// the first observation, when the env (and so the rod) is known: a caller whose env is built
/// inside a loop it does not own (`rl::evaluate_observed`) needs no env to make one.
pub struct EnvRecorder<W: Write> {
    /// The output until the first observation writes the header.
    out: Option<W>,
    writer: Option<Writer<W>>,
    source: String,
    every: u64,
    /// The last observed state is staged but not yet written (it is written by `finish`, so a
    /// rollout that stops before the episode ends still has its last step).
    pending: bool,
}

fn io_error(e: std::io::Error) -> Error {
    Error::Io { path: "recording".into(), message: e.to_string() }
}

impl<W: Write> EnvRecorder<W> {
    /// A recording written by `source` to `out`, a frame every `every_control_steps`.
    pub fn new(out: W, source: &str, every_control_steps: u64) -> Self {
        Self { out: Some(out), writer: None, source: source.into(), every: every_control_steps.max(1), pending: false }
    }

    /// Writes a frame when the episode step is a multiple of the interval or the episode ended;
    /// otherwise keeps it for [`Self::finish`] (the last step is always recorded).
    pub fn observe(&mut self, env: &crate::env::Env) -> Result<(), Error> {
        let sim = env.simulation();
        let writer = match &mut self.writer {
            Some(w) => w,
            None => {
                let out = self.out.take().expect("the output waits for the first observation");
                let header = Header::new(&self.source, sim, self.every * sim.steps_per_control);
                self.writer.insert(Writer::new(out, &header).map_err(io_error)?)
            }
        };
        writer.stage(sim, Some(env.target()));
        self.pending = true;
        if env.episode_step() % self.every == 0 || env.needs_reset() {
            self.flush_pending()?;
        }
        Ok(())
    }

    fn flush_pending(&mut self) -> Result<(), Error> {
        if std::mem::take(&mut self.pending) {
            if let Some(w) = &mut self.writer {
                w.write_staged().map_err(io_error)?;
            }
        }
        Ok(())
    }

    /// Frames the recording holds once finished: those written and the pending last step.
    pub fn frames(&self) -> usize {
        self.writer.as_ref().map_or(0, Writer::frames) + usize::from(self.pending)
    }

    /// Writes the last observed step if it is not written yet, flushes, and returns the output
    /// (untouched when nothing was observed).
    pub fn finish(mut self) -> Result<W, Error> {
        self.flush_pending()?;
        match (self.writer, self.out) {
            (Some(w), _) => w.finish().map_err(io_error),
            (None, Some(out)) => Ok(out),
            (None, None) => unreachable!("the output is either waiting or in the writer"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Config;

    fn sim() -> Simulation {
        let mut cfg = Config::thesis();
        cfg.rod.n_elements = 8;
        Simulation::new(&cfg).unwrap()
    }

    /// What is written reads back bit for bit, and recording leaves the trajectory unchanged.
    #[test]
    fn round_trip_and_no_effect_on_the_state() {
        let mut a = sim();
        let mut b = sim();
        let mut w = Writer::new(Vec::new(), &Header::new("simulate", &a, 300)).unwrap();
        w.frame(&a, None).unwrap();
        a.recorder = Some(crate::sim::Recorder::new(1000, false).with_rod(300));
        a.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
        b.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
        a.run(1000).unwrap();
        b.run(1000).unwrap();
        assert_eq!(a.rod.fingerprint(), b.rod.fingerprint(), "sampling the rod inside run leaves its bits");
        for s in &a.recorder.as_ref().unwrap().rod {
            w.sample(s).unwrap();
        }
        w.frame(&a, None).unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let r = Recording::parse(&text, "mem").unwrap();
        assert_eq!(r.frames.iter().map(|f| f.rod.step).collect::<Vec<_>>(), [0, 300, 600, 900, 1000]);
        assert_eq!(r.header.n_elements, 8);
        assert_eq!(r.header.actuators.len(), 4);
        let last = r.frames.last().unwrap();
        assert_eq!(last.rod.positions, a.rod.position.to_vec());
        assert_eq!(last.rod.forces, a.actuation.forces());
        assert_eq!((last.target, last.tip_error), (None, None));
        // With a target (every frame has one or none does): its tip error.
        let mut t = Writer::new(Vec::new(), &Header::new("rollout", &a, 300)).unwrap();
        t.frame(&a, Some([0.0, 0.01, 0.09])).unwrap();
        let targeted = Recording::parse(&String::from_utf8(t.finish().unwrap()).unwrap(), "mem").unwrap();
        let e = crate::vec3::norm(crate::vec3::sub(a.tip(), [0.0, 0.01, 0.09]));
        assert_eq!(targeted.frames[0].tip_error, Some(e));
        assert_eq!(targeted.frames[0].target, Some([0.0, 0.01, 0.09]));
        // A sample inside the run is the full step's state, not the half step's: against 900
        // separate steps it agrees to the run-vs-step round-off the simulation's own test allows
        // (1e-9 m, 1e-8 on Q), while a half-step sample would be off by h |v| and h |omega|,
        // measured here as well above those bounds.
        let mut c = sim();
        c.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
        for _ in 0..900 {
            c.step().unwrap();
        }
        let at900 = &r.frames[3];
        let h = 0.5 * c.dt;
        let (mut dx, mut hv) = (0.0f64, 0.0f64);
        for (j, (p, q)) in at900.rod.positions.iter().zip(c.rod.position.to_vec()).enumerate() {
            dx = dx.max(crate::vec3::norm(crate::vec3::sub(*p, q)));
            hv = hv.max(h * crate::vec3::norm(c.rod.velocity.get(j)));
        }
        assert!(dx < 1e-9 && hv > 1e-8, "sample vs steps {dx:e} m; a half step moves the tip {hv:e} m");
        let (mut dq, mut hw) = (0.0f64, 0.0f64);
        for k in 0..8 {
            let q = c.rod.director_of(k);
            for i in 0..9 {
                dq = dq.max((at900.rod.directors[k][i] - q[i / 3][i % 3]).abs());
            }
            hw = hw.max(h * crate::vec3::norm(c.rod.omega.get(k)));
        }
        assert!(dq < 1e-8 && hw > 1e-7, "sample vs steps {dq:e} on Q; a half step turns {hw:e} rad");
        // The directors are rotations: rows orthonormal to round-off.
        for q in &at900.rod.directors {
            for i in 0..3 {
                for j in 0..3 {
                    let d: f64 = (0..3).map(|k| q[3 * i + k] * q[3 * j + k]).sum();
                    assert!((d - f64::from(u8::from(i == j))).abs() < 1e-12);
                }
            }
        }
    }

    /// Obstacles are recorded where they are, with the force on them and where they are touched;
    /// a recording without obstacles has no `obstacles` key; `animate` draws each kind.
    #[test]
    #[cfg(feature = "figures")]
    fn obstacles_are_recorded_and_drawn() {
        use crate::contact::{ContactLaw, Obstacle};
        let mut s = Simulation::new(&Config::thesis()).unwrap();
        let law = ContactLaw::new(1.0e3, 0.1, 0.0, 0.0).unwrap();
        s.add_obstacle(Obstacle::plane([0.02, 0.0, 0.0], [-1.0, 0.0, 0.0], law).unwrap().with_vulnerable(true));
        s.add_obstacle(Obstacle::sphere([-0.03, 0.0, 0.08], 0.005, law).unwrap());
        s.add_obstacle(Obstacle::cylinder([-0.03, -0.02, 0.04], [0.0, 1.0, 0.0], 0.04, 0.004, law).unwrap().with_velocity([0.0, 0.0, 0.001]).unwrap());
        let mut w = Writer::new(Vec::new(), &Header::new("simulate", &s, 1000)).unwrap();
        w.frame(&s, None).unwrap();
        s.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
        for _ in 0..40 {
            s.run(1000).unwrap();
            w.frame(&s, None).unwrap();
        }
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let rec = Recording::parse(&text, "o.jsonl").unwrap();
        let last = rec.frames.last().unwrap();
        assert_eq!(last.obstacles.len(), 3);
        let wall = &last.obstacles[0];
        assert!(wall.touching && wall.vulnerable && wall.force[0] > 0.0, "{wall:?}");
        let at = wall.contact.unwrap();
        assert!((at[0] - 0.02).abs() < 1e-12, "the contact point is on the wall: {at:?}");
        assert_eq!(last.obstacles[1].kind, ObstacleKind::Sphere);
        assert!(!last.obstacles[1].touching && last.obstacles[1].contact.is_none());
        // The moving cylinder is where its path took it: 1 mm/s up for the 40 control steps' time.
        let c = last.obstacles[2].center;
        assert!((c[2] - (0.04 + 0.001 * last.rod.time)).abs() < 1e-6, "{c:?}");
        let plain = sim();
        let mut w = Writer::new(Vec::new(), &Header::new("simulate", &plain, 1)).unwrap();
        w.frame(&plain, None).unwrap();
        assert!(!String::from_utf8(w.finish().unwrap()).unwrap().lines().nth(1).unwrap().contains("obstacles"));
        let dir = std::env::temp_dir().join(format!("softrod-obstacles-{}", std::process::id()));
        std::fs::create_dir_all(&dir).unwrap();
        let png = dir.join("o.png");
        let opts = crate::visual::animate::AnimateOptions::default();
        crate::visual::animate::frame_png(&rec, rec.frames.len() - 1, &png, &opts).unwrap();
        assert!(std::fs::metadata(&png).unwrap().len() > 1000);
        std::fs::remove_dir_all(&dir).ok();
    }

    /// Whole-rod samples taken inside a run (`simulate --record-rod`) carry the obstacles as
    /// they were at that step: the moving cylinder where its path took it, the wall's force
    /// appearing once the rod presses on it.
    #[test]
    fn rod_samples_taken_inside_a_run_carry_the_obstacles() {
        use crate::contact::{ContactLaw, Obstacle};
        let mut s = Simulation::new(&Config::thesis()).unwrap();
        let law = ContactLaw::new(1.0e3, 0.1, 0.0, 0.0).unwrap();
        s.add_obstacle(Obstacle::plane([0.02, 0.0, 0.0], [-1.0, 0.0, 0.0], law).unwrap());
        s.add_obstacle(Obstacle::cylinder([-0.03, -0.02, 0.04], [0.0, 1.0, 0.0], 0.04, 0.004, law).unwrap().with_velocity([0.0, 0.0, 0.001]).unwrap());
        let every = 1000;
        let mut w = Writer::new(Vec::new(), &Header::new("simulate", &s, every)).unwrap();
        w.frame(&s, None).unwrap();
        s.record(every, false);
        if let Some(r) = s.recorder.take() {
            s.recorder = Some(r.with_rod(every));
        }
        s.actuation.set_commands(&[0, 0, 1, 0]).unwrap();
        s.run(40 * every).unwrap();
        for sample in &s.recorder.as_ref().unwrap().rod {
            w.sample(sample).unwrap();
        }
        let rec = Recording::parse(&String::from_utf8(w.finish().unwrap()).unwrap(), "o.jsonl").unwrap();
        assert_eq!(rec.frames.len(), 41);
        let (first, last) = (&rec.frames[1], rec.frames.last().unwrap());
        assert!(!first.obstacles[0].touching && first.obstacles[0].force == [0.0; 3]);
        assert!(last.obstacles[0].touching && last.obstacles[0].force[0] > 0.0, "{:?}", last.obstacles[0]);
        for f in &rec.frames[1..] {
            let c = f.obstacles[1].center;
            assert!((c[2] - (0.04 + 0.001 * f.rod.time)).abs() < 1e-6, "t = {}: {c:?}", f.rod.time);
        }
    }

    /// A header outside a simulation's ranges (no elements, a zero time step) and frames running
    /// backwards are refused with file:line (animate panicked on n_elements 0).
    #[test]
    fn headers_out_of_range_and_backward_time_are_refused() {
        let mut w = Writer::new(Vec::new(), &Header::new("simulate", &sim(), 1)).unwrap();
        let mut s = sim();
        w.frame(&s, None).unwrap();
        s.run(10).unwrap();
        w.frame(&s, None).unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let n = Recording::parse(&text, "r.jsonl").unwrap().header.n_elements;
        for (from, to, needle) in [
            (format!("\"n_elements\":{n}"), "\"n_elements\":0".to_string(), "n_elements = 0"),
            ("\"dt\":".to_string(), "\"dt\":0,\"was_dt\":".to_string(), "dt = 0"),
            ("\"max_force\":".to_string(), "\"max_force\":0,\"was\":".to_string(), "max_force = 0"),
            ("\"lever_arm\":".to_string(), "\"lever_arm\":-2,\"was\":".to_string(), "lever_arm = -2"),
            ("\"every_steps\":".to_string(), "\"every_steps\":0,\"was\":".to_string(), "every_steps = 0"),
        ] {
            let bad = text.replacen(&from, &to, 1);
            let e = Recording::parse(&bad, "r.jsonl").unwrap_err().to_string();
            assert!(e.contains("r.jsonl:1") && e.contains(needle), "{e}");
        }
        let mut lines: Vec<&str> = text.lines().collect();
        lines.swap(1, 2);
        let e = Recording::parse(&lines.join("\n"), "r.jsonl").unwrap_err().to_string();
        assert!(e.contains("r.jsonl:3") && e.contains("run forward in time"), "{e}");
    }

    #[test]
    fn bad_files_say_what_is_wrong() {
        let e = Recording::parse("", "r.jsonl").unwrap_err().to_string();
        assert!(e.contains("r.jsonl:1") && e.contains("header"), "{e}");
        let e = Recording::parse("{\"step\": 1}\n", "r.jsonl").unwrap_err().to_string();
        assert!(e.contains("not a softrod recording"), "{e}");
        let s = sim();
        let mut w = Writer::new(Vec::new(), &Header::new("simulate", &s, 1)).unwrap();
        w.frame(&s, None).unwrap();
        let text = String::from_utf8(w.finish().unwrap()).unwrap();
        let header = text.lines().next().unwrap();
        let e = Recording::parse(header, "r.jsonl").unwrap_err().to_string();
        assert!(e.contains("no frames"), "{e}");
        let cut = format!("{header}\n{}\n", &text.lines().nth(1).unwrap()[..40]);
        let e = Recording::parse(&cut, "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:2: frame"), "{e}");
        let v2 = text.replace("\"version\":1", "\"version\":2");
        let e = Recording::parse(&v2, "r.jsonl").unwrap_err().to_string();
        assert!(e.contains("version 2"), "{e}");
        let wrong = text.replace("\"n_elements\":8", "\"n_elements\":9");
        let e = Recording::parse(&wrong, "r.jsonl").unwrap_err().to_string();
        assert!(e.contains("frame sizes"), "{e}");
    }

    /// A recording with a target on every frame (`rollout --record`): a header and 3 frames.
    fn targeted_text() -> String {
        let mut s = sim();
        let mut w = Writer::new(Vec::new(), &Header::new("rollout", &s, 10)).unwrap();
        for _ in 0..3 {
            w.frame(&s, Some([0.0, 0.01, 0.09])).unwrap();
            s.run(10).unwrap();
        }
        String::from_utf8(w.finish().unwrap()).unwrap()
    }

    /// `text` with line `line` (0-based) rewritten through its JSON object.
    fn edit(text: &str, line: usize, f: impl FnOnce(&mut serde_json::Map<String, serde_json::Value>)) -> String {
        let mut lines: Vec<String> = text.lines().map(String::from).collect();
        let mut v: serde_json::Value = serde_json::from_str(&lines[line]).unwrap();
        f(v.as_object_mut().unwrap());
        lines[line] = v.to_string();
        lines.join("\n")
    }

    /// Every frame has a target or none does, and a frame has its tip_error exactly when it has a
    /// target; a mixed file is refused at the first frame that differs from the first (the
    /// Python reader dropped every frame's target when one was null).
    #[test]
    fn targets_are_on_every_frame_or_none() {
        let text = targeted_text();
        let r = Recording::parse(&text, "r.jsonl").unwrap();
        assert!(r.frames.iter().all(|f| f.target.is_some() && f.tip_error.is_some()));
        let no_target = |o: &mut serde_json::Map<String, serde_json::Value>| {
            o.insert("target".into(), serde_json::Value::Null);
            o.insert("tip_error".into(), serde_json::Value::Null);
        };
        // The third frame (line 4) without a target.
        let e = Recording::parse(&edit(&text, 3, no_target), "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:4: frame: target") && e.contains("first frame (line 2)"), "{e}");
        // The first frame without: the second is the first that differs.
        let e = Recording::parse(&edit(&text, 1, no_target), "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:3: frame: target") && e.contains("has a target"), "{e}");
        // Keys left out read as null: the same error.
        let e = Recording::parse(&edit(&text, 2, |o| drop((o.remove("target"), o.remove("tip_error")))), "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:3: frame: target"), "{e}");
        // No frame with a target is fine.
        let none = (1..4).fold(text.clone(), |t, l| edit(&t, l, no_target));
        assert!(Recording::parse(&none, "r.jsonl").unwrap().frames.iter().all(|f| f.target.is_none() && f.tip_error.is_none()));
        // A target without its tip_error, and a tip_error without a target.
        let e = Recording::parse(&edit(&text, 2, |o| drop(o.insert("tip_error".into(), serde_json::Value::Null))), "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:3: frame: target is set but tip_error is null"), "{e}");
        let e = Recording::parse(&edit(&none, 1, |o| drop(o.insert("tip_error".into(), 0.5.into()))), "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:2: frame: target is null but tip_error is set"), "{e}");
    }

    /// No number of a recording is non-finite: NaN and Infinity tokens and numbers beyond f64
    /// (1e400, which Python's json read as inf) are refused with file:line, in the frames and in
    /// the header (which says "header", not "not a softrod recording"); a version is an integer.
    #[test]
    fn every_number_is_finite_and_the_version_an_integer() {
        let text = targeted_text();
        let t = text.lines().nth(2).unwrap();
        let time = format!("\"time\":{}", serde_json::to_string(&Recording::parse(&text, "r").unwrap().frames[1].rod.time).unwrap());
        assert!(t.contains(&time), "{t}");
        for bad in ["1e400", "-1e400", "NaN", "Infinity", "-Infinity", "nan", "inf"] {
            let e = Recording::parse(&text.replacen(&time, &format!("\"time\":{bad}"), 1), "r.jsonl").unwrap_err().to_string();
            assert!(e.starts_with("r.jsonl:3: frame:"), "{bad}: {e}");
        }
        let e = Recording::parse(&text.replacen(&time, "\"time\":1e400", 1), "r.jsonl").unwrap_err().to_string();
        assert!(e.contains("number out of range"), "{e}");
        let positions = edit(&text, 2, |o| o["positions"][3][1] = serde_json::Value::from(12345.678));
        let huge = positions.replacen("12345.678", "-7e999", 1);
        let e = Recording::parse(&huge, "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:3: frame:") && e.contains("out of range"), "{e}");
        // Underflow is not an error: 1e-400 reads as 0.
        let r = Recording::parse(&positions.replacen("12345.678", "1e-400", 1), "r.jsonl").unwrap();
        assert_eq!(r.frames[1].rod.positions[3][1], 0.0);
        for field in ["length", "dt", "lever_arm", "max_force"] {
            let bad = edit(&text, 0, |o| drop(o.insert(field.into(), 12345.678.into()))).replacen("12345.678", "1e400", 1);
            let e = Recording::parse(&bad, "r.jsonl").unwrap_err().to_string();
            assert!(e.starts_with("r.jsonl:1: header:") && e.contains("out of range"), "{field}: {e}");
        }
        let big = edit(&text, 2, |o| drop(o.insert("step".into(), (1u64 << 63).into())));
        let e = Recording::parse(&big, "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:3: frame: step = 9223372036854775808: allowed 0..=9223372036854775807"), "{e}");
        // A value of the wrong type is reported with its field's name.
        let e = Recording::parse(&edit(&text, 2, |o| drop(o.insert("radii".into(), "x".into()))), "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:3: frame: radii: invalid type: string"), "{e}");
        let e = Recording::parse(&edit(&text, 0, |o| drop(o.insert("n_elements".into(), 1.5.into()))), "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:1: header: n_elements: invalid type: floating point"), "{e}");
        let e = Recording::parse(&edit(&text, 1, |o| drop(o.remove("step"))), "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:2: frame: missing field `step`"), "{e}");
        for version in ["1.0", "true", "\"1\"", "-1", "4294967297", "null"] {
            let bad = text.replacen("\"version\":1", &format!("\"version\":{version}"), 1);
            let e = Recording::parse(&bad, "r.jsonl").unwrap_err().to_string();
            assert!(e.starts_with("r.jsonl:1:") && e.contains("version"), "{version}: {e}");
        }
    }

    /// Bytes that are not UTF-8 are refused with the line of the first bad byte.
    #[test]
    fn text_that_is_not_utf8_names_its_line() {
        let text = targeted_text();
        Recording::from_bytes(text.clone().into_bytes(), "r.jsonl").unwrap();
        let mut bytes = text.into_bytes();
        let second_frame = bytes.iter().enumerate().filter(|(_, &b)| b == b'\n').nth(1).unwrap().0 + 1;
        bytes[second_frame + 5] = 0xff;
        let e = Recording::from_bytes(bytes, "r.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("r.jsonl:3: not UTF-8 text"), "{e}");
        let e = Recording::read("/no/such/recording.jsonl").unwrap_err().to_string();
        assert!(e.starts_with("/no/such/recording.jsonl:"), "{e}");
    }

    /// A blown-up state is not written as NaN.
    #[test]
    fn non_finite_states_are_skipped() {
        let mut s = sim();
        let mut w = Writer::new(Vec::new(), &Header::new("simulate", &s, 1)).unwrap();
        s.rod.position.x[3] = f64::NAN;
        assert!(!w.frame(&s, None).unwrap());
        assert_eq!(w.frames(), 0);
    }
}
