//! YAML configuration. `configs/thesis.yaml` holds the thesis values; [`Config::thesis`] is the
//! same in code. Every field is checked by [`Config::validate`]; an error names the field, the
//! value and the allowed range.
#![warn(missing_docs)]

use crate::actuation::ActuatorLayout;
pub mod env;
pub mod randomization;

use env::EnvConfig;
use crate::error::{ConfigError, Error};
use crate::rod::construction::RodParams;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
/// The whole model: rod, time step, damping, actuation, environment, forcing, randomisation (the YAML file's sections; docs/model.md).
pub struct Config {
    /// The rod's geometry and material (`rod:`).
    pub rod: RodParams,
    /// The time step (`time:`).
    pub time: TimeConfig,
    /// The damping (`damping:`).
    pub damping: DampingConfig,
    /// The actuators (`actuation:`).
    pub actuation: ActuationConfig,
    /// External forcing beyond the actuation (gravity); absent means none, as in the thesis.
    #[serde(default, skip_serializing_if = "ForcingConfig::is_none")]
    pub forcing: ForcingConfig,
    /// The RL environment (thesis MDP); absent means the thesis defaults.
    #[serde(default)]
    pub env: EnvConfig,
    /// Per-episode model factors and sensor noise ([`crate::env::randomization`]); absent means
    /// the nominal model every episode.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub domain_randomization: Option<randomization::DomainRandomization>,
    /// Rigid obstacles the rod can touch ([`crate::contact`], docs/contact.md); absent means
    /// none, as in the thesis.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub obstacles: Vec<crate::contact::ObstacleConfig>,
}

/// The `forcing:` section: loads added every step before the actuation ([`crate::forcing`]).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ForcingConfig {
    /// Gravitational acceleration (m/s^2, global), e.g. [0, 0, -9.81]; absent means none.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub gravity: Option<[f64; 3]>,
}

impl ForcingConfig {
    /// No forcing at all (the thesis).
    pub fn is_none(&self) -> bool {
        self.gravity.is_none()
    }
}

/// Exactly one of `dt` (s) and `dt_factor` (a in dt = a L / n).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TimeConfig {
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Time step in seconds (exclusive with `dt_factor`).
    pub dt: Option<f64>,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    /// Time step as a fraction a of L / n: dt = a L / n (exclusive with `dt`).
    pub dt_factor: Option<f64>,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
/// The `damping:` section: PyElastica's analytical linear damper.
pub struct DampingConfig {
    /// PyElastica `AnalyticalLinearDamper` damping_constant c (1/s).
    pub constant: f64,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
/// Which actuator layout `actuation.layout` names.
pub enum LayoutKind {
    /// Four chambers at 90 degrees (the thesis model).
    Thesis,
    /// Three chambers at 120 degrees (the physical robot).
    ThreeChamber,
    /// Angles from `angles_deg`.
    Custom,
}

#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
/// The `actuation:` section: layout, lever arm, rate limit, clamp, control step.
pub struct ActuationConfig {
    /// `thesis`, `three_chamber` or `custom` (with `angles_deg`).
    pub layout: LayoutKind,
    /// Actuator angles in the thesis frame (degrees), only with `layout: custom`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angles_deg: Option<Vec<f64>>,
    /// Lever arm as a fraction of the current radius.
    pub lever_arm: f64,
    /// Force change per simulation step for a command of +-1 (N).
    pub rate_per_step: f64,
    /// Upper clamp of each force (N).
    pub max_force: f64,
    /// Simulation steps per control step.
    pub steps_per_control: u64,
}

/// Empirical stability limit of a in dt = a L / n at the thesis damping (PyElastica reference:
/// a = 0.14 stable, 0.15 unstable at c = 0.1).
pub const STABLE_DT_FACTOR: f64 = 0.14;
/// The same limit as a Courant number on the axial wave: 0.14 s/m x sqrt(E / rho) of the thesis rod.
pub const STABLE_COURANT: f64 = 0.9704;

fn finite_in(field: &str, v: f64, lo: f64, hi: f64, unit: &str) -> Result<(), ConfigError> {
    if v.is_finite() && v > lo && v <= hi {
        Ok(())
    } else {
        Err(ConfigError::new(field, v, format!("a number in ({lo}, {hi}] {unit}")))
    }
}

impl Config {
    /// The thesis model (same as `configs/thesis.yaml`).
    pub fn thesis() -> Self {
        Self {
            rod: RodParams::thesis(),
            time: TimeConfig { dt: None, dt_factor: Some(0.05) },
            damping: DampingConfig { constant: 0.1 },
            forcing: ForcingConfig::default(),
            domain_randomization: None,
            obstacles: Vec::new(),
            actuation: ActuationConfig {
                layout: LayoutKind::Thesis,
                angles_deg: None,
                lever_arm: 0.5,
                rate_per_step: 1e-5,
                max_force: 0.6,
                steps_per_control: 1000,
            },
            env: EnvConfig::thesis(),
        }
    }

    /// Parses YAML text (`source` names it in errors) and validates it.
    pub fn from_yaml(text: &str, source: &str) -> Result<Self, Error> {
        check_yaml_limits(text, source)?;
        let cfg: Config = serde_norway::from_str(text)
            .map_err(|e| Error::Yaml { source: source.to_string(), message: e.to_string() })?;
        cfg.validate()?;
        Ok(cfg)
    }

    /// Reads a YAML file, applies `key=value` overrides (dotted keys, YAML values), validates.
    pub fn load(path: &str, overrides: &[String]) -> Result<Self, Error> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.to_string(), message: e.to_string() })?;
        Self::from_yaml_with_overrides(&text, path, overrides)
    }

    /// As [`Config::from_yaml`], with `key=value` overrides applied first.
    pub fn from_yaml_with_overrides(text: &str, source: &str, overrides: &[String]) -> Result<Self, Error> {
        if overrides.is_empty() {
            return Self::from_yaml(text, source);
        }
        let yaml_err = |m: String| Error::Yaml { source: source.to_string(), message: m };
        check_yaml_limits(text, source)?;
        for o in overrides {
            check_yaml_limits(o, "--set")?;
        }
        let mut root: serde_norway::Value = serde_norway::from_str(text).map_err(|e| yaml_err(e.to_string()))?;
        for o in overrides {
            set_dotted(&mut root, o, "").map_err(yaml_err)?;
        }
        // Back through text so that type errors carry the field path and the overridden key.
        let text = serde_norway::to_string(&root).map_err(|e| yaml_err(e.to_string()))?;
        Self::from_yaml(&text, &format!("{source} (with --set {})", overrides.join(" --set ")))
    }

    /// The config as YAML.
    pub fn to_yaml(&self) -> String {
        serde_norway::to_string(self).expect("a Config always serialises")
    }

    /// Checks every field's range; the error names the field and what is allowed.
    pub fn validate(&self) -> Result<(), ConfigError> {
        self.rod.validate()?;
        match (self.time.dt, self.time.dt_factor) {
            (Some(dt), None) => finite_in("time.dt", dt, 0.0, 1.0, "s")?,
            (None, Some(a)) => finite_in("time.dt_factor", a, 0.0, 10.0, "(a in dt = a L / n)")?,
            (d, a) => {
                return Err(ConfigError::new(
                    "time",
                    format!("dt = {d:?}, dt_factor = {a:?}"),
                    "exactly one of `dt` and `dt_factor`",
                ))
            }
        }
        let c = self.damping.constant;
        if !(c.is_finite() && c >= 0.0) {
            return Err(ConfigError::new("damping.constant", c, "a finite number >= 0 (1/s)"));
        }
        let s = self.actuation.steps_per_control;
        if !(1..=10_000_000).contains(&s) {
            return Err(ConfigError::new("actuation.steps_per_control", s, "an integer in 1..=10000000"));
        }
        // One actuation validation: the one `Actuation::new` does (layout, rate, clamp).
        let a = &self.actuation;
        let layout = a.layout()?;
        crate::actuation::Actuation::new(&layout, a.rate_per_step, a.max_force)?;
        if self.env.observation.goal_lattice {
            // The encoder's table is the thesis actuators' 0.01 N lattice.
            let step = a.rate_per_step * s as f64;
            if layout.angles_deg.len() != 4 || (step - crate::lattice::vector::STEP_N).abs() > 1e-12 {
                return Err(ConfigError::new(
                    "env.observation.goal_lattice",
                    format!("true with {} actuators and a {step} N lattice step", layout.angles_deg.len()),
                    "the thesis' 4 actuators and rate_per_step x steps_per_control = 0.01 N",
                ));
            }
        }
        if let Some(g) = self.forcing.gravity {
            crate::forcing::Gravity::new(g)?;
        }
        if !self.obstacles.is_empty() {
            let rod = crate::rod::Rod::straight(&self.rod)?;
            crate::contact::config::build_all(&self.obstacles, &rod)?;
        }
        self.env.validate(&self.rod)?;
        match &self.domain_randomization {
            Some(dr) => dr.validate(self),
            None => Ok(()),
        }
    }

    /// The time step: dt, or a L / n.
    pub fn dt(&self) -> f64 {
        match (self.time.dt, self.time.dt_factor) {
            (Some(dt), _) => dt,
            (None, Some(a)) => a * self.rod.length / self.rod.n_elements as f64,
            (None, None) => f64::NAN,
        }
    }

    /// A warning when dt exceeds the stability limit of position Verlet on this rod: the axial
    /// wave crossing one element, dt < C (L / n) / sqrt(E / rho), with C calibrated on the thesis
    /// rod (PyElastica and softrod are stable at a = dt n / L = 0.14 and blow up at 0.15 with
    /// E = 50 kPa, rho = 1040.6 kg/m^3: C = 0.14 s/m x sqrt(E / rho) = 0.9704).
    pub fn stability_warning(&self) -> Option<String> {
        let wave_speed = (self.rod.youngs_modulus / self.rod.density).sqrt();
        let limit = STABLE_COURANT * (self.rod.length / self.rod.n_elements as f64) / wave_speed;
        let dt = self.dt();
        let rod_warning = (dt > limit).then(|| {
            format!(
                "warning: dt = {dt:.4e} s exceeds the stability limit dt ~ {STABLE_COURANT:.2} (L/n) / sqrt(E/rho) = {limit:.4e} s \
                 (axial wave speed {wave_speed:.4} m/s; the thesis rod blows up at a = dt n / L = 0.15 with c = 0.1); expect a blow-up"
            )
        });
        // The lightest node: an end node, half an element's mass rho pi r^2 (L / n).
        let end_mass = 0.5 * self.rod.density * std::f64::consts::PI * self.rod.radius.powi(2) * self.rod.length / self.rod.n_elements as f64;
        let contact_warning = crate::contact::config::stiffness_warning(&self.obstacles, end_mass, dt);
        match (rod_warning, contact_warning) {
            (Some(a), Some(b)) => Some(format!("{a}\n{b}")),
            (a, b) => a.or(b),
        }
    }
}

impl ActuationConfig {
    /// The actuator layout the section describes (checked).
    pub fn layout(&self) -> Result<ActuatorLayout, ConfigError> {
        let preset = |l: ActuatorLayout| ActuatorLayout { lever_arm: self.lever_arm, ..l };
        match (self.layout, &self.angles_deg) {
            (LayoutKind::Thesis, None) => Ok(preset(ActuatorLayout::thesis())),
            (LayoutKind::ThreeChamber, None) => Ok(preset(ActuatorLayout::three_chamber())),
            (LayoutKind::Custom, Some(a)) => Ok(ActuatorLayout { angles_deg: a.clone(), lever_arm: self.lever_arm }),
            (LayoutKind::Custom, None) => {
                Err(ConfigError::new("actuation.angles_deg", "missing", "a list of angles (degrees) with layout: custom"))
            }
            (_, Some(a)) => Err(ConfigError::new(
                "actuation.angles_deg",
                format!("{a:?}"),
                "absent unless layout: custom (thesis and three_chamber fix the angles)",
            )),
        }
    }
}

/// Largest config text accepted (bytes): a config is a few kilobytes.
pub const MAX_YAML_BYTES: usize = 1 << 20;
/// Deepest nesting accepted (flow brackets, or block levels by indentation and `- ` items): the
/// config's own depth is 4, and the YAML parser's time grows with the square of the depth.
pub const MAX_YAML_DEPTH: usize = 64;

/// Refuses config text beyond [`MAX_YAML_BYTES`] or nested beyond [`MAX_YAML_DEPTH`], before it
/// reaches the parser.
pub fn check_yaml_limits(text: &str, source: &str) -> Result<(), Error> {
    let err = |m: String| Error::Yaml { source: source.to_string(), message: m };
    if text.len() > MAX_YAML_BYTES {
        return Err(err(format!("{} bytes: a config is at most {MAX_YAML_BYTES} bytes", text.len())));
    }
    let (mut flow, mut deepest, mut line_no) = (0usize, 0usize, 0usize);
    for line in text.lines() {
        line_no += 1;
        let indent = line.len() - line.trim_start_matches([' ', '\t']).len();
        let items = line.trim_start().split_inclusive("- ").take_while(|p| *p == "- ").count();
        let (after, peak) = flow_depth(line, flow);
        (flow, deepest) = (after, deepest.max(peak));
        // Block depth: one level per two columns of indentation and per leading `- `.
        let block = indent / 2 + items;
        if deepest.max(block) > MAX_YAML_DEPTH {
            return Err(err(format!("line {line_no}: nested deeper than {MAX_YAML_DEPTH} levels (a config is 4 deep)")));
        }
        if line[..indent].contains('\t') {
            return Err(err(format!("line {line_no}: a tab in the indentation (YAML indents with spaces)")));
        }
    }
    check_duplicate_keys(text).map_err(err)
}

/// Open flow brackets (`[`, `{`) after `line` and the most open within it, starting from
/// `depth`; quoted text and comments skipped.
fn flow_depth(line: &str, mut depth: usize) -> (usize, usize) {
    let (mut quoted, mut peak) = (None, depth);
    for c in line.chars() {
        match (quoted, c) {
            (None, '#') => break,
            (None, '\'' | '"') => quoted = Some(c),
            (Some(q), c) if c == q => quoted = None,
            (None, '[' | '{') => depth += 1,
            (None, ']' | '}') => depth = depth.saturating_sub(1),
            _ => {}
        }
        peak = peak.max(depth);
    }
    (depth, peak)
}

/// The key of a block-mapping line (`key: value` or `key:`), if it is one: the text before the
/// first `:` that ends the line or is followed by a space, unless that text holds a quote, a
/// flow bracket or a comment.
fn block_key(rest: &str) -> Option<&str> {
    let b = rest.as_bytes();
    let colon = (0..b.len()).find(|&i| b[i] == b':' && (i + 1 == b.len() || b[i + 1] == b' '))?;
    let key = rest[..colon].trim();
    let plain = !key.is_empty() && !key.contains(['"', '\'', '[', ']', '{', '}', '#']);
    plain.then_some(key)
}

/// Refuses a key that appears twice in one block mapping, naming both lines. (The YAML parser
/// refuses it too, but reports the line where the mapping starts, not the duplicate.) Flow
/// collections and block scalars (`|`, `>`) are left to the parser.
fn check_duplicate_keys(text: &str) -> Result<(), String> {
    // One scope per open block mapping: its indentation and its keys with their lines.
    let mut scopes: Vec<(usize, Vec<(&str, usize)>)> = Vec::new();
    let mut block_scalar: Option<usize> = None;
    let mut flow = 0usize;
    for (i, line) in text.lines().enumerate() {
        let flow_at_start = flow;
        flow = flow_depth(line, flow).0;
        let trimmed = line.trim_start_matches(' ');
        let mut indent = line.len() - trimmed.len();
        if trimmed.is_empty() || trimmed.starts_with('#') || flow_at_start > 0 {
            continue;
        }
        if let Some(k) = block_scalar {
            if indent > k {
                continue;
            }
            block_scalar = None;
        }
        let mut rest = trimmed;
        let mut item = false;
        while let Some(r) = rest.strip_prefix("- ") {
            (rest, indent, item) = (r.trim_start_matches(' '), indent + 2 + (r.len() - r.trim_start_matches(' ').len()), true);
        }
        let Some(key) = block_key(rest) else { continue };
        while scopes.last().is_some_and(|(k, _)| *k > indent || (item && *k == indent)) {
            scopes.pop();
        }
        if scopes.last().map(|(k, _)| *k) != Some(indent) {
            scopes.push((indent, Vec::new()));
        }
        let keys = &mut scopes.last_mut().expect("a scope was pushed").1;
        if let Some((_, first)) = keys.iter().find(|(k, _)| *k == key) {
            return Err(format!("line {}: duplicate key `{key}` (first at line {first})", i + 1));
        }
        keys.push((key, i + 1));
        let value = rest[rest.find(':').map_or(rest.len(), |c| c + 1)..].trim();
        if value.starts_with('|') || value.starts_with('>') {
            block_scalar = Some(indent);
        }
    }
    Ok(())
}

/// Applies one `--set` assignment `a.b.c=value` to a YAML tree; the value is parsed as YAML.
/// Sections the tree leaves out are created (a misspelt one is then refused by the config's own
/// parsing, which names the unknown field); a key path through a value that is not a section is
/// an error. The simulator config and the training config (`ppo.`, `train.`) both set keys so;
/// `prefix` is the path of `root` in the whole config (messages name the whole key).
pub(crate) fn set_dotted(root: &mut serde_norway::Value, assignment: &str, prefix: &str) -> Result<(), String> {
    use serde_norway::Value;
    let (key, value) = assignment
        .split_once('=')
        .ok_or_else(|| format!("override `{prefix}{assignment}` is not of the form key=value"))?;
    let shown = format!("{prefix}{}", key.trim());
    let value: Value = serde_norway::from_str(value).map_err(|e| format!("override `{shown}`: value: {e}"))?;
    let parts: Vec<&str> = key.trim().split('.').collect();
    if parts.iter().any(|p| p.is_empty()) {
        return Err(format!("override `{prefix}{assignment}` has an empty key"));
    }
    if root.is_null() {
        *root = Value::Mapping(Default::default());
    }
    let mut node = root;
    for (i, part) in parts.iter().enumerate() {
        let map = node
            .as_mapping_mut()
            .ok_or_else(|| format!("override `{shown}`: `{prefix}{}` is not a section", parts[..i].join(".")))?;
        let k = Value::String(part.to_string());
        if i + 1 == parts.len() {
            map.insert(k, value);
            return Ok(());
        }
        node = map.entry(k).or_insert_with(|| Value::Mapping(Default::default()));
    }
    unreachable!("the key has at least one part")
}

#[cfg(test)]
mod tests {
    use super::*;

    const THESIS_YAML: &str = include_str!("../../configs/thesis.yaml");

    #[test]
    fn thesis_yaml_is_the_thesis_config() {
        let cfg = Config::from_yaml(THESIS_YAML, "thesis.yaml").unwrap();
        assert_eq!(cfg, Config::thesis());
        assert_eq!(cfg.dt(), 0.0001666666666666667);
        assert!(cfg.stability_warning().is_none());
    }

    #[test]
    fn round_trip() {
        let cfg = Config::thesis();
        assert_eq!(Config::from_yaml(&cfg.to_yaml(), "rt").unwrap(), cfg);
    }

    #[test]
    fn overrides_change_fields() {
        let cfg = Config::from_yaml_with_overrides(
            THESIS_YAML,
            "t",
            &["rod.n_elements=40".into(), "damping.constant=1000".into(), "rod.shear_modulus=2e4".into()],
        )
        .unwrap();
        assert_eq!(cfg.rod.n_elements, 40);
        assert_eq!(cfg.damping.constant, 1000.0);
        assert_eq!(cfg.rod.shear_modulus, Some(2e4));
        let e = Config::from_yaml_with_overrides(THESIS_YAML, "t", &["rod.nope=1".into()]).unwrap_err();
        assert!(e.to_string().contains("nope"), "{e}");
        let e = Config::from_yaml_with_overrides(THESIS_YAML, "t", &["bogus.x=1".into()]).unwrap_err();
        assert!(e.to_string().contains("bogus"), "{e}");
    }

    #[test]
    fn one_set_dotted_for_the_simulator_and_the_training_sections() {
        let mut root: serde_norway::Value = serde_norway::from_str("a:\n  b: 1\n").unwrap();
        set_dotted(&mut root, "a.c.d=[1, 2]", "").unwrap();
        assert_eq!(serde_norway::to_string(&root).unwrap(), "a:\n  b: 1\n  c:\n    d:\n    - 1\n    - 2\n");
        assert_eq!(set_dotted(&mut root, "a.b.x=1", "").unwrap_err(), "override `a.b.x`: `a.b` is not a section");
        assert_eq!(set_dotted(&mut root, "a..b=1", "").unwrap_err(), "override `a..b=1` has an empty key");
        let mut ppo = serde_norway::Value::Null;
        assert_eq!(set_dotted(&mut ppo, "n_steps", "ppo.").unwrap_err(), "override `ppo.n_steps` is not of the form key=value");
        assert!(set_dotted(&mut ppo, "n_steps=[", "ppo.").unwrap_err().starts_with("override `ppo.n_steps`: value:"));
        set_dotted(&mut ppo, "n_steps=30", "ppo.").unwrap();
        let e = crate::rl::TrainConfig::from_yaml("", "t", &["ppo.learning_rate.linear=[".into()]).unwrap_err().to_string();
        assert!(e.contains("override `ppo.learning_rate.linear`: value:"), "{e}");
        let t = crate::rl::TrainConfig::from_yaml("", "t", &["ppo.learning_rate={linear: 1.0e-4}".into(), "train.n_envs=2".into()]).unwrap();
        assert_eq!((t.ppo.learning_rate, t.train.n_envs), (crate::rl::Schedule::Linear { linear: 1e-4 }, 2));
    }

    #[test]
    fn bad_values_name_their_field() {
        let cases = [
            ("rod.n_elements=0", "rod.n_elements"),
            ("rod.radius=-1", "rod.radius"),
            ("rod.length=.nan", "rod.length"),
            ("rod.normal=[0,0,1]", "rod.normal"),
            ("time.dt=0.001", "time"),
            ("time.dt_factor=0", "time.dt_factor"),
            ("damping.constant=-0.1", "damping.constant"),
            ("actuation.steps_per_control=0", "actuation.steps_per_control"),
            ("actuation.max_force=0", "actuation.max_force"),
            ("actuation.lever_arm=2", "actuation.lever_arm"),
            ("actuation.angles_deg=[0,90]", "actuation.angles_deg"),
            ("actuation.layout=custom", "actuation.angles_deg"),
        ];
        for (o, field) in cases {
            match Config::from_yaml_with_overrides(THESIS_YAML, "t", &[o.to_string()]) {
                Err(Error::Config(e)) => assert_eq!(e.field, field, "{o}: {e}"),
                other => panic!("{o}: expected a config error, got {other:?}"),
            }
        }
    }

    #[test]
    fn wrong_types_and_missing_fields_are_yaml_errors() {
        let e = Config::from_yaml_with_overrides(THESIS_YAML, "t", &["rod.n_elements=abc".into()]).unwrap_err();
        assert!(matches!(e, Error::Yaml { .. }) && e.to_string().contains("n_elements"), "{e}");
        let text = THESIS_YAML.replace("  density:", "  # density:");
        let e = Config::from_yaml(&text, "t").unwrap_err();
        assert!(e.to_string().contains("density"), "{e}");
    }

    #[test]
    fn duplicate_keys_and_tab_indentation_are_named_by_line() {
        // A whole section twice: the second `rod:` is line k + 1 of the doubled text.
        let rod = THESIS_YAML.lines().position(|l| l.starts_with("rod:")).unwrap() + 1;
        let twice = format!("{THESIS_YAML}\nrod:\n  length: 0.2\n");
        let dup = THESIS_YAML.lines().count() + 2;
        let e = Config::from_yaml(&twice, "t").unwrap_err().to_string();
        assert!(e.contains(&format!("line {dup}: duplicate key `rod` (first at line {rod})")), "{e}");
        // A field twice inside a section.
        let e = check_duplicate_keys("rod:\n  length: 0.1\n  radius: 0.009\n  length: 0.2\n").unwrap_err();
        assert_eq!(e, "line 4: duplicate key `length` (first at line 2)");
        // The same key in sibling sections, list items and flow or block scalars is fine.
        let ok = "a:\n  x: 1\nb:\n  x: 2\nl:\n  - x: 1\n    y: 2\n  - x: 3\nf: {x: 1,\n  x: 2}\ns: |\n  x: 1\n  x: 2\n";
        assert_eq!(check_duplicate_keys(ok), Ok(()));
        let e = Config::from_yaml("\trod:\n  length: 0.1\n", "t").unwrap_err().to_string();
        assert!(e.contains("line 1: a tab in the indentation"), "{e}");
        assert!(Config::from_yaml(&THESIS_YAML.replace("rod:", "rod:\t# tab after the key"), "t").is_ok());
    }

    proptest::proptest! {
        /// Any valid config survives write -> read unchanged (floats included, bit for bit).
        #[test]
        fn valid_configs_round_trip(
            n in 2usize..500,
            length in 1e-3f64..10.0,
            radius_ratio in 1e-3f64..1.0,
            density in 1.0f64..1e4,
            e in 1e2f64..1e9,
            g_ratio in proptest::option::of(0.34f64..10.0),
            a in 1e-3f64..0.3,
            c in 0.0f64..1e3,
            angle in 0.0f64..360.0,
            steps in 1u64..5000,
        ) {
            let mut cfg = Config::thesis();
            cfg.rod.n_elements = n;
            cfg.rod.length = length;
            cfg.rod.radius = radius_ratio * length;
            cfg.rod.density = density;
            cfg.rod.youngs_modulus = e;
            cfg.rod.shear_modulus = g_ratio.map(|r| r * e);
            cfg.rod.normal = [crate::math::cos(angle.to_radians()), crate::math::sin(angle.to_radians()), 0.0];
            cfg.time.dt_factor = Some(a);
            cfg.damping.constant = c;
            cfg.actuation.layout = LayoutKind::Custom;
            cfg.actuation.angles_deg = Some(vec![angle, angle + 120.0, angle + 240.0]);
            cfg.actuation.steps_per_control = steps;
            // The target must lie within 10 rod lengths of the base: put it on the axis.
            cfg.env.target.position = [0.0, 0.0, 0.5 * length];
            cfg.validate().unwrap();
            let back = Config::from_yaml(&cfg.to_yaml(), "round trip").unwrap();
            proptest::prop_assert_eq!(back, cfg);
        }
    }

    #[test]
    fn stability_warning_beyond_the_limit() {
        let cfg = Config::from_yaml_with_overrides(THESIS_YAML, "t", &["time.dt_factor=0.2".into()]).unwrap();
        assert!(cfg.stability_warning().unwrap().contains("sqrt(E/rho) = 4.6664e-4 s"));
        // The thesis dt is inside the limit; a 20x stiffer material at that dt is not.
        assert!(Config::thesis().stability_warning().is_none());
        let mut stiff = Config::thesis();
        stiff.rod.youngs_modulus *= 20.0;
        assert!(stiff.stability_warning().is_some());
    }
}
