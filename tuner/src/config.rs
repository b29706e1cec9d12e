//! The study configuration: a TOML file (or a built-in preset) describing the robot, its
//! limits, the reference trajectory, the initial state, the start gains, the stop time and the
//! optimiser settings, with validation that names the field, the value and the rule.
//!
//! Every field has the paper's (circle scenario) value as its default, so a config file only
//! needs the fields it changes; unknown fields are rejected so a typo cannot pass silently.

use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::optimizer::{self, Vector};

/// A whole study.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Scenario name used in reports and file names.
    pub name: String,
    pub robot: Robot,
    pub limits: Limits,
    pub reference: Reference,
    pub initial: Initial,
    pub gains: Gains,
    pub simulation: Simulation,
    pub optimizer: optimizer::Settings,
}

impl Default for Config {
    fn default() -> Self {
        Self {
            name: "custom".to_owned(),
            robot: Robot::default(),
            limits: Limits::default(),
            reference: Reference::default(),
            initial: Initial::default(),
            gains: Gains::default(),
            simulation: Simulation::default(),
            optimizer: optimizer::Settings::default(),
        }
    }
}

/// Robot of MODEL.md §1.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Robot {
    /// Mass, in kg.
    pub m: f64,
    /// Yaw inertia, in kg·m².
    #[serde(rename = "J")]
    pub j: f64,
    /// Half the wheel track, in m.
    pub l: f64,
    /// Wheel radius, in m.
    pub r: f64,
}

impl Default for Robot {
    fn default() -> Self {
        Self {
            m: 50.0,
            j: 5.4,
            l: 0.25,
            r: 0.1,
        }
    }
}

/// Velocity limits (MODEL.md §4) and torque limits (§2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Limits {
    pub v_cm1: f64,
    pub v_cm2: f64,
    pub w_cm1: f64,
    pub w_cm2: f64,
    pub tau1_max: f64,
    pub tau2_max: f64,
}

impl Default for Limits {
    fn default() -> Self {
        Self {
            v_cm1: 1.5,
            v_cm2: 1.3,
            w_cm1: 1.0,
            w_cm2: 0.8,
            tau1_max: 2.0,
            tau2_max: 2.0,
        }
    }
}

/// Reference trajectory `vd = vd0 + vd1·t`, `ωd = wd0 + wd1·t` from `qd(0)` (MODEL.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Reference {
    pub vd0: f64,
    pub vd1: f64,
    pub wd0: f64,
    pub wd1: f64,
    pub xd0: f64,
    pub yd0: f64,
    pub thetad0: f64,
}

impl Default for Reference {
    fn default() -> Self {
        Self {
            vd0: 0.2,
            vd1: 0.0,
            wd0: 0.1,
            wd1: 0.0,
            xd0: 0.0,
            yd0: 0.0,
            thetad0: -std::f64::consts::FRAC_PI_2,
        }
    }
}

/// Initial robot state (MODEL.md §3).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Initial {
    pub x0: f64,
    pub y0: f64,
    pub theta0: f64,
    pub v0: f64,
    pub w0: f64,
}

impl Default for Initial {
    fn default() -> Self {
        Self {
            x0: -0.5,
            y0: -0.5,
            theta0: -0.7,
            v0: 0.0,
            w0: 0.0,
        }
    }
}

/// Gains `ζ = [k1, k2, k3, ρ1, ρ2]` of the model-based controller; the optimiser's start.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Gains {
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub rho1: f64,
    pub rho2: f64,
}

impl Default for Gains {
    fn default() -> Self {
        Self::from_array([2.0, 8.0, 10.0, 1.0, 1.0])
    }
}

impl Gains {
    /// Field names in vector order.
    pub const NAMES: [&'static str; 5] = ["k1", "k2", "k3", "rho1", "rho2"];

    /// From the optimiser's vector order.
    pub fn from_array(z: Vector) -> Self {
        Self {
            k1: z[0],
            k2: z[1],
            k3: z[2],
            rho1: z[3],
            rho2: z[4],
        }
    }

    /// In the optimiser's vector order.
    pub fn to_array(self) -> Vector {
        [self.k1, self.k2, self.k3, self.rho1, self.rho2]
    }
}

/// Run length and settling rule.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Simulation {
    /// Stop time `T`, in s; one study is one `fmi2DoStep(0, T)`.
    pub stop_time: f64,
    /// Settling band as a fraction of the initial error (MODEL.md §6).
    pub settling_band: f64,
}

impl Default for Simulation {
    fn default() -> Self {
        Self {
            stop_time: 80.0,
            settling_band: 0.02,
        }
    }
}

/// One broken rule: `field = value rule`.
#[derive(Clone, Debug, PartialEq)]
pub struct Violation {
    pub field: String,
    pub value: String,
    pub rule: String,
}

impl fmt::Display for Violation {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{} = {} {}", self.field, self.value, self.rule)
    }
}

/// Why a configuration was rejected.
#[derive(Debug, Error)]
pub enum ConfigError {
    #[error("cannot read config {path}: {source}")]
    Read {
        path: String,
        source: std::io::Error,
    },
    #[error("config {origin} is not valid TOML for this tool: {message}")]
    Parse { origin: String, message: String },
    #[error("config {origin} is invalid:\n{}", list(.violations))]
    Invalid {
        origin: String,
        violations: Vec<Violation>,
    },
}

fn list(violations: &[Violation]) -> String {
    violations
        .iter()
        .map(|v| format!("  - {v}"))
        .collect::<Vec<_>>()
        .join("\n")
}

impl Config {
    /// Reads, parses and validates a config file.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|source| ConfigError::Read {
            path: path.display().to_string(),
            source,
        })?;
        Self::from_toml(&text, &path.display().to_string())
    }

    /// Parses and validates TOML text; `origin` names it in error messages.
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        let config: Config = toml::from_str(text).map_err(|e| ConfigError::Parse {
            origin: origin.to_owned(),
            message: e.to_string().trim_end().to_owned(),
        })?;
        config
            .validate()
            .map_err(|violations| ConfigError::Invalid {
                origin: origin.to_owned(),
                violations,
            })?;
        Ok(config)
    }

    /// The config as TOML (for `--json` echoes and shipped examples).
    pub fn to_toml(&self) -> String {
        toml::to_string(self).expect("a Config always serialises")
    }

    /// Every broken rule, in field order; empty when the config is usable.
    pub fn validate(&self) -> Result<(), Vec<Violation>> {
        let mut v = Rules::default();
        if self.name.trim().is_empty()
            || !self
                .name
                .chars()
                .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-')
        {
            v.push(
                "name",
                format!("{:?}", self.name),
                "must be a non-empty file-name-safe word (letters, digits, _ or -)",
            );
        }

        let r = &self.robot;
        v.positive("robot.m", r.m);
        v.positive("robot.J", r.j);
        v.positive("robot.l", r.l);
        v.positive("robot.r", r.r);

        let l = &self.limits;
        v.positive("limits.v_cm1", l.v_cm1);
        v.positive("limits.v_cm2", l.v_cm2);
        v.below("limits.v_cm2", l.v_cm2, "limits.v_cm1", l.v_cm1);
        v.positive("limits.w_cm1", l.w_cm1);
        v.positive("limits.w_cm2", l.w_cm2);
        v.below("limits.w_cm2", l.w_cm2, "limits.w_cm1", l.w_cm1);
        v.positive("limits.tau1_max", l.tau1_max);
        v.positive("limits.tau2_max", l.tau2_max);

        let re = &self.reference;
        for (field, value) in [
            ("reference.vd0", re.vd0),
            ("reference.vd1", re.vd1),
            ("reference.wd0", re.wd0),
            ("reference.wd1", re.wd1),
            ("reference.xd0", re.xd0),
            ("reference.yd0", re.yd0),
            ("reference.thetad0", re.thetad0),
            ("initial.x0", self.initial.x0),
            ("initial.y0", self.initial.y0),
            ("initial.theta0", self.initial.theta0),
            ("initial.v0", self.initial.v0),
            ("initial.w0", self.initial.w0),
        ] {
            v.finite(field, value);
        }
        if self.initial.v0.abs() >= l.v_cm1 {
            v.push(
                "initial.v0",
                num(self.initial.v0),
                format!("must satisfy |v0| < limits.v_cm1 = {}", num(l.v_cm1)),
            );
        }
        if self.initial.w0.abs() >= l.w_cm1 {
            v.push(
                "initial.w0",
                num(self.initial.w0),
                format!("must satisfy |w0| < limits.w_cm1 = {}", num(l.w_cm1)),
            );
        }

        for (i, (name, value)) in Gains::NAMES.iter().zip(self.gains.to_array()).enumerate() {
            let (lo, hi) = (optimizer::LOWER[i], optimizer::UPPER[i]);
            if !(lo..=hi).contains(&value) {
                let rule = if i == 1 {
                    format!(
                        "must be in [{}, {}] (the model needs k2 >= 1)",
                        num(lo),
                        num(hi)
                    )
                } else {
                    format!("must be in [{}, {}]", num(lo), num(hi))
                };
                v.push(format!("gains.{name}"), num(value), rule);
            }
        }

        let s = &self.simulation;
        v.positive("simulation.stop_time", s.stop_time);
        if !(s.settling_band > 0.0 && s.settling_band < 1.0) {
            v.push(
                "simulation.settling_band",
                num(s.settling_band),
                "must be in (0, 1)",
            );
        }

        let o = &self.optimizer;
        v.positive("optimizer.fd_step", o.fd_step);
        if !(0.0..1.0).contains(&o.active_margin) {
            v.push(
                "optimizer.active_margin",
                num(o.active_margin),
                "must be in [0, 1)",
            );
        }
        if !(1..=16).contains(&o.line_search_points) {
            v.push(
                "optimizer.line_search_points",
                o.line_search_points.to_string(),
                "must be in 1..=16",
            );
        }
        if !(o.armijo > 0.0 && o.armijo < 1.0) {
            v.push("optimizer.armijo", num(o.armijo), "must be in (0, 1)");
        }
        v.positive("optimizer.s_min", o.s_min);
        v.positive("optimizer.s0", o.s0);
        v.positive("optimizer.s_max", o.s_max);
        v.below("optimizer.s_min", o.s_min, "optimizer.s0", o.s0);
        if o.s_max < o.s0 {
            v.push(
                "optimizer.s_max",
                num(o.s_max),
                format!("must be at least optimizer.s0 = {}", num(o.s0)),
            );
        }
        v.finish()
    }
}

/// Collects violations.
#[derive(Default)]
struct Rules(Vec<Violation>);

impl Rules {
    fn push(&mut self, field: impl Into<String>, value: String, rule: impl Into<String>) {
        self.0.push(Violation {
            field: field.into(),
            value,
            rule: rule.into(),
        });
    }

    fn finite(&mut self, field: &str, value: f64) {
        if !value.is_finite() {
            self.push(field, num(value), "must be finite");
        }
    }

    fn positive(&mut self, field: &str, value: f64) {
        if !(value > 0.0 && value.is_finite()) {
            self.push(field, num(value), "must be positive and finite");
        }
    }

    /// `field < other`, reported only when both are otherwise valid.
    fn below(&mut self, field: &str, value: f64, other: &str, bound: f64) {
        if value > 0.0 && bound > 0.0 && value >= bound {
            self.push(
                field,
                num(value),
                format!("must be below {other} = {}", num(bound)),
            );
        }
    }

    fn finish(self) -> Result<(), Vec<Violation>> {
        if self.0.is_empty() {
            Ok(())
        } else {
            Err(self.0)
        }
    }
}

/// Shortest round-trip rendering, as the user would have typed it.
fn num(x: f64) -> String {
    format!("{x}")
}

#[cfg(test)]
mod tests {
    use super::*;

    fn errors(text: &str) -> String {
        Config::from_toml(text, "test.toml")
            .unwrap_err()
            .to_string()
    }

    #[test]
    fn empty_file_is_the_paper_circle_study() {
        let config = Config::from_toml("", "empty").unwrap();
        assert_eq!(config, Config::default());
        assert_eq!(config.limits.tau1_max, 2.0);
        assert_eq!(config.gains.to_array(), [2.0, 8.0, 10.0, 1.0, 1.0]);
        assert_eq!(config.optimizer, optimizer::Settings::default());
    }

    #[test]
    fn inner_limit_above_outer_names_both_fields() {
        let message = errors("[limits]\nv_cm2 = 1.6\n");
        assert!(
            message.contains("limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5"),
            "{message}"
        );
    }

    #[test]
    fn unknown_fields_are_rejected_with_their_name() {
        let message = errors("[limits]\nv_cm3 = 1.0\n");
        assert!(message.contains("v_cm3"), "{message}");
        let message = errors("[robots]\nm = 1.0\n");
        assert!(message.contains("robots"), "{message}");
    }

    #[test]
    fn wrong_types_are_rejected() {
        let message = errors("[robot]\nm = \"heavy\"\n");
        assert!(message.contains("m"), "{message}");
        assert!(message.contains("test.toml"), "{message}");
    }

    #[test]
    fn integers_are_accepted_for_reals() {
        let config = Config::from_toml("[robot]\nm = 60\n", "int").unwrap();
        assert_eq!(config.robot.m, 60.0);
    }

    #[test]
    fn k2_below_one_is_rejected_with_the_reason() {
        let message = errors("[gains]\nk2 = 0.5\n");
        assert!(
            message.contains("gains.k2 = 0.5 must be in [1, 1000] (the model needs k2 >= 1)"),
            "{message}"
        );
    }

    #[test]
    fn all_violations_are_listed() {
        let message =
            errors("[robot]\nm = -1\n[limits]\ntau2_max = 0\n[simulation]\nsettling_band = 1.5\n");
        assert!(
            message.contains("robot.m = -1 must be positive and finite"),
            "{message}"
        );
        assert!(
            message.contains("limits.tau2_max = 0 must be positive"),
            "{message}"
        );
        assert!(
            message.contains("simulation.settling_band = 1.5 must be in (0, 1)"),
            "{message}"
        );
    }

    #[test]
    fn non_finite_values_are_rejected() {
        let message = errors("[reference]\nvd1 = nan\n");
        assert!(
            message.contains("reference.vd1 = NaN must be finite"),
            "{message}"
        );
    }

    #[test]
    fn optimizer_settings_are_checked() {
        let message = errors("[optimizer]\ns_min = 0.5\nline_search_points = 0\n");
        assert!(
            message.contains("optimizer.s_min = 0.5 must be below optimizer.s0 = 0.1"),
            "{message}"
        );
        assert!(
            message.contains("optimizer.line_search_points = 0"),
            "{message}"
        );
    }

    #[test]
    fn bad_names_are_rejected() {
        let message = errors("name = \"../x\"\n");
        assert!(message.contains("name = \"../x\""), "{message}");
    }

    #[test]
    fn round_trips_through_toml() {
        let config = Config::default();
        assert_eq!(Config::from_toml(&config.to_toml(), "rt").unwrap(), config);
    }
}
