//! The study configuration: a TOML file (or a built-in preset) that overrides some of the
//! FMU's parameters and sets the tuner's own settings (name, stop time, optimiser).
//!
//! The tuner keeps no copy of the model's parameters, defaults or rules: `[section] key = v`
//! sets the FMU variable `section.key` (`[simulation]` holds the top-level ones such as
//! `settling_band`), everything left out keeps the FMU's start value, and the FMU itself
//! checks the values when it initialises (see [`crate::fmu::Fmu::experiment`], which also
//! rejects a name that is not one of its parameters). Checked here: the syntax, the value
//! types, and the tuner's own rules (its name, stop time, optimiser settings and gain box).
//! `[plant_fmu]` is no parameter: it maps names to a plant FMU's for `--plant`
//! ([`crate::plant_map`]); nor is `[reference] table`, a file (relative to the config) read
//! into the FMU's String `reference.table` ([`crate::reference`]).

use std::collections::BTreeMap;
use std::fmt;
use std::path::Path;

use serde::{Deserialize, Serialize};
use thiserror::Error;

use crate::bounds::Bounds;
use crate::cases::{self, Case};
use crate::fmu::GAIN_VARIABLES;
use crate::optimizer::{self, Vector};
use crate::plant_map::{self, PlantMap};
use crate::reference::{self, Reference, ReferenceError, Table};
use crate::run_set::Objective;
use crate::uncertainty::Uncertainty;

/// The section of the tuner's own experiment settings; its other keys are FMU variables
/// without a prefix.
const SIMULATION: &str = "simulation";

/// A whole study.
#[derive(Clone, Debug, PartialEq)]
pub struct Config {
    /// Scenario name used in reports and file names.
    pub name: String,
    /// Where the config came from (a path, or `configs/circle.toml` for a preset); it
    /// prefixes every message about its values.
    pub origin: String,
    /// FMU parameters to set, by variable name; the rest keep their start values.
    pub parameters: BTreeMap<String, Setting>,
    /// Stop time `T`, in s; `None` takes the FMU's DefaultExperiment stopTime.
    pub stop_time: Option<f64>,
    /// The optimiser's settings (its own defaults, docs/OPTIMIZER.md).
    pub optimizer: optimizer::Settings,
    /// The `[uncertainty]` table, if the config has one.
    pub uncertainty: Option<Uncertainty>,
    /// The box every method keeps the gains in: `[bounds]` over [`Bounds::default`].
    pub bounds: Bounds,
    /// Tune for the worst case over the uncertainty set (`--robust`): the config's, else
    /// [`Uncertainty::default`].
    pub robust: bool,
    /// `[plant_fmu]`: the names of a plant FMU's variables, for `--plant` (empty: ours).
    pub plant_fmu: PlantMap,
    /// `[reference] table = "FILE"` or `--reference`: a tabulated reference, set as the FMU's
    /// `reference.table` with `reference.source = table`.
    pub reference_table: Option<Table>,
    /// The `[[case]]` tables (empty: the config is one case), see [`crate::cases`].
    pub cases: Vec<Case>,
    /// `objective = "worst" | "mean"`: how the cases × sampled plants reduce.
    pub objective: Objective,
}

impl Default for Config {
    /// Sets nothing: every parameter at the FMU's start value.
    fn default() -> Self {
        Self {
            name: "custom".to_owned(),
            origin: "the default config".to_owned(),
            parameters: BTreeMap::new(),
            stop_time: None,
            optimizer: optimizer::Settings::default(),
            uncertainty: None,
            bounds: Bounds::default(),
            robust: false,
            plant_fmu: PlantMap::default(),
            reference_table: None,
            cases: Vec::new(),
            objective: Objective::Worst,
        }
    }
}

/// A value for an FMU variable as written in TOML; the FMU's type decides how it is set.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Setting {
    Number(f64),
    /// An integer, also accepted for a Real.
    Integer(i64),
    Boolean(bool),
}

impl Setting {
    /// As a Real, if it is a number.
    pub fn real(self) -> Option<f64> {
        match self {
            Setting::Number(x) => Some(x),
            Setting::Integer(i) => Some(i as f64),
            Setting::Boolean(_) => None,
        }
    }

    fn to_toml(self) -> toml::Value {
        match self {
            Setting::Number(x) => toml::Value::Float(x),
            Setting::Integer(i) => toml::Value::Integer(i),
            Setting::Boolean(b) => toml::Value::Boolean(b),
        }
    }
}

impl fmt::Display for Setting {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Setting::Number(x) => write!(f, "{x}"),
            Setting::Integer(i) => write!(f, "{i}"),
            Setting::Boolean(b) => write!(f, "{b}"),
        }
    }
}

/// Gains `ζ = [k1, k2, k3, ρ1, ρ2]` of the model-based controller (the FMU's `gains.*`).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Gains {
    pub k1: f64,
    pub k2: f64,
    pub k3: f64,
    pub rho1: f64,
    pub rho2: f64,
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
    // `cause`, not `source`: the message includes it, so it is no separate cause to print.
    #[error("cannot read config {path}: {cause}")]
    Read { path: String, cause: std::io::Error },
    #[error("config {origin} is not valid TOML for this tool: {message}")]
    Parse { origin: String, message: String },
    #[error("config {origin} is invalid:\n{}", list(.violations))]
    Invalid {
        origin: String,
        violations: Vec<Violation>,
    },
    /// `--reference` on a config whose cases each name their own reference.
    #[error(
        "--reference {path} cannot replace the references of a config with [[case]] tables: \
         each case names its own"
    )]
    CasesHaveReferences { path: String },
    /// Its table (or `--reference`) cannot be read; the message names the file.
    #[error("{0}")]
    Reference(ReferenceError),
}

fn list(violations: &[Violation]) -> String {
    violations
        .iter()
        .map(|v| format!("  - {v}"))
        .collect::<Vec<_>>()
        .join("\n")
}

impl Config {
    /// Reads, parses and validates a config file; its `[reference] table` is relative to it.
    pub fn from_file(path: &Path) -> Result<Self, ConfigError> {
        let text = std::fs::read_to_string(path).map_err(|cause| ConfigError::Read {
            path: path.display().to_string(),
            cause,
        })?;
        Self::parse(&text, &path.display().to_string(), path)
    }

    /// Parses and validates TOML text; `origin` names it in error messages (and a
    /// `[reference] table` is relative to the current directory).
    pub fn from_toml(text: &str, origin: &str) -> Result<Self, ConfigError> {
        Self::parse(text, origin, Path::new(""))
    }

    /// [`Config::from_toml`], a table relative to the folder of `place`.
    fn parse(text: &str, origin: &str, place: &Path) -> Result<Self, ConfigError> {
        let parse_error = |message: String| ConfigError::Parse {
            origin: origin.to_owned(),
            message,
        };
        let table: toml::Table = toml::from_str(text)
            .map_err(|e: toml::de::Error| parse_error(e.to_string().trim_end().to_owned()))?;
        let mut config = Config {
            origin: origin.to_owned(),
            ..Config::default()
        };
        for (key, value) in table {
            match (key.as_str(), value) {
                ("name", toml::Value::String(name)) => config.name = name,
                ("name", other) => {
                    return Err(parse_error(format!("name = {other} must be a string")))
                }
                ("case", value) => {
                    config.cases = cases::parse(value, place).map_err(parse_error)?
                }
                ("objective", value) => {
                    config.objective = match value.as_str() {
                        Some("worst") => Objective::Worst,
                        Some("mean") => Objective::Mean,
                        _ => {
                            return Err(parse_error(format!(
                                "objective = {value} must be \"worst\" or \"mean\""
                            )))
                        }
                    }
                }
                ("uncertainty", toml::Value::Table(entries)) => {
                    config.uncertainty =
                        Some(Uncertainty::from_table(&entries).map_err(parse_error)?);
                }
                ("uncertainty", other) => {
                    return Err(parse_error(format!(
                        "uncertainty = {other} must be a table"
                    )))
                }
                ("bounds", toml::Value::Table(entries)) => {
                    config.bounds = Bounds::from_table(&entries).map_err(parse_error)?;
                }
                ("bounds", other) => {
                    return Err(parse_error(format!("bounds = {other} must be a table")))
                }
                ("optimizer", value) => {
                    // Settings rejects unknown fields, naming them.
                    config.optimizer = optimizer::Settings::deserialize(value)
                        .map_err(|e| parse_error(format!("in [optimizer]: {e}")))?;
                }
                (plant_map::TABLE, toml::Value::Table(entries)) => {
                    config.plant_fmu = PlantMap::from_table(entries).map_err(parse_error)?;
                }
                (plant_map::TABLE, other) => {
                    return Err(parse_error(format!(
                        "{} = {other} must be a table of variable names",
                        plant_map::TABLE
                    )))
                }
                ("reference", toml::Value::Table(mut entries)) => {
                    match entries.remove("table") {
                        Some(toml::Value::String(file)) => {
                            let table = Table::read(&reference::beside(place, &file))
                                .map_err(ConfigError::Reference)?;
                            config.reference_table = Some(table);
                        }
                        Some(other) => {
                            return Err(parse_error(format!(
                                "reference.table = {other} must be a file name (a string)"
                            )))
                        }
                        None => {}
                    }
                    config
                        .add(String::new(), key, toml::Value::Table(entries))
                        .map_err(parse_error)?;
                }
                (SIMULATION, toml::Value::Table(entries)) => {
                    for (key, value) in entries {
                        if key == "stop_time" {
                            let stop = setting(&key, &value).map_err(parse_error)?;
                            config.stop_time = Some(stop.real().ok_or_else(|| {
                                parse_error(format!(
                                    "simulation.stop_time = {value} must be a number"
                                ))
                            })?);
                        } else {
                            config.add(String::new(), key, value).map_err(parse_error)?;
                        }
                    }
                }
                (_, value) => config.add(String::new(), key, value).map_err(parse_error)?,
            }
        }
        if config.reference_table.is_some() {
            config.select_table().map_err(parse_error)?;
        }
        config
            .validate()
            .map_err(|violations| ConfigError::Invalid {
                origin: origin.to_owned(),
                violations,
            })?;
        Ok(config)
    }

    /// `reference.source = table`, unless the config chose another source.
    fn select_table(&mut self) -> Result<(), String> {
        match self.get(reference::SOURCE_VARIABLE) {
            None => {}
            Some(Setting::Integer(reference::SOURCE_TABLE)) => {}
            Some(other) => {
                return Err(format!(
                    "{} = {other} contradicts reference.table: a table is source {} (table)",
                    reference::SOURCE_VARIABLE,
                    reference::SOURCE_TABLE
                ))
            }
        }
        self.set(
            reference::SOURCE_VARIABLE,
            Setting::Integer(reference::SOURCE_TABLE),
        );
        Ok(())
    }

    /// `--reference PATH`: the table (and a snippet's start pose) instead of the config's
    /// reference; the command line wins over the config's `reference.source`.
    pub fn use_reference(&mut self, path: &Path) -> Result<(), ConfigError> {
        if !self.cases.is_empty() {
            return Err(ConfigError::CasesHaveReferences {
                path: path.display().to_string(),
            });
        }
        let reference = Reference::read(path).map_err(ConfigError::Reference)?;
        for (name, value) in reference.pose {
            self.set(&name, Setting::Number(value));
        }
        self.reference_table = Some(reference.table);
        self.parameters.remove(reference::SOURCE_VARIABLE);
        self.select_table()
            .expect("no source is set, so the table's is chosen");
        self.origin = format!("{} with --reference {}", self.origin, path.display());
        Ok(())
    }

    /// The stop time runs take when the config sets none and the FMU has no other say: the
    /// table's last sample time.
    pub fn table_end(&self) -> Option<f64> {
        self.reference_table.as_ref().and_then(Table::last_time)
    }

    /// Adds `prefix.key` (tables nest with dots) as FMU parameters.
    fn add(&mut self, prefix: String, key: String, value: toml::Value) -> Result<(), String> {
        let name = if prefix.is_empty() {
            key
        } else {
            format!("{prefix}.{key}")
        };
        match value {
            toml::Value::Table(entries) => {
                for (key, value) in entries {
                    self.add(name.clone(), key, value)?;
                }
                Ok(())
            }
            value => {
                let setting = setting(&name, &value)?;
                self.set(&name, setting);
                Ok(())
            }
        }
    }

    /// Sets the FMU variable `name`, replacing an earlier setting of it.
    pub fn set(&mut self, name: &str, setting: Setting) {
        self.parameters.insert(name.to_owned(), setting);
    }

    /// The setting of the FMU variable `name`, if the config sets it.
    pub fn get(&self, name: &str) -> Option<Setting> {
        self.parameters.get(name).copied()
    }

    /// The Real the config sets for `name`, if any.
    pub fn real(&self, name: &str) -> Option<f64> {
        self.get(name).and_then(Setting::real)
    }

    /// The uncertainty set robust tuning uses: `None` unless [`Config::robust`].
    pub fn robust_set(&self) -> Option<Uncertainty> {
        self.robust
            .then(|| self.uncertainty.clone().unwrap_or_default())
    }

    /// Sets all five start gains.
    pub fn set_gains(&mut self, gains: Gains) {
        for (name, value) in GAIN_VARIABLES.iter().zip(gains.to_array()) {
            self.set(name, Setting::Number(value));
        }
    }

    /// The config as TOML (the sections the file would have; not its `[[case]]` tables).
    pub fn to_toml(&self) -> String {
        let mut table = toml::Table::new();
        table.insert("name".to_owned(), toml::Value::String(self.name.clone()));
        let mut simulation = toml::Table::new();
        if let Some(stop) = self.stop_time {
            simulation.insert("stop_time".to_owned(), toml::Value::Float(stop));
        }
        for (name, setting) in &self.parameters {
            let mut path: Vec<&str> = name.split('.').collect();
            let last = path.pop().expect("split yields one part at least");
            let mut place = if path.is_empty() {
                &mut simulation
            } else {
                &mut table
            };
            for part in path {
                place = place
                    .entry(part.to_owned())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .expect("a prefix is a table");
            }
            place.insert(last.to_owned(), setting.to_toml());
        }
        if !simulation.is_empty() {
            table.insert(SIMULATION.to_owned(), toml::Value::Table(simulation));
        }
        if let Some(reference) = &self.reference_table {
            // The path as read (relative to where the tuner ran, or absolute).
            table
                .entry("reference".to_owned())
                .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                .as_table_mut()
                .expect("reference.* are FMU parameters, so [reference] is a table")
                .insert(
                    "table".to_owned(),
                    toml::Value::String(reference.path.display().to_string()),
                );
        }
        if !self.plant_fmu.is_empty() {
            table.insert(
                plant_map::TABLE.to_owned(),
                toml::Value::Table(self.plant_fmu.to_toml()),
            );
        }
        let optimizer = toml::Value::try_from(self.optimizer).expect("settings serialise");
        table.insert("optimizer".to_owned(), optimizer);
        if self.bounds != Bounds::default() {
            table.insert(
                "bounds".to_owned(),
                toml::Value::Table(self.bounds.to_table()),
            );
        }
        if let Some(uncertainty) = &self.uncertainty {
            table.insert(
                "uncertainty".to_owned(),
                toml::Value::Table(uncertainty.to_table()),
            );
        }
        toml::to_string(&table).expect("a Config always serialises")
    }

    /// The tuner's own rules, every broken one in order; the FMU checks its parameters.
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

        // The gains' box (docs/OPTIMIZER.md), for the start gains the config sets.
        for (i, name) in GAIN_VARIABLES.iter().enumerate() {
            let Some(value) = self.real(name) else {
                continue;
            };
            let (lo, hi) = (self.bounds.lower[i], self.bounds.upper[i]);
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
                v.push(*name, num(value), rule);
            }
        }

        if let Some(stop) = self.stop_time {
            v.positive("simulation.stop_time", stop);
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

/// A TOML scalar as a setting of `name`.
fn setting(name: &str, value: &toml::Value) -> Result<Setting, String> {
    match value {
        toml::Value::Float(x) => Ok(Setting::Number(*x)),
        toml::Value::Integer(i) => Ok(Setting::Integer(*i)),
        toml::Value::Boolean(b) => Ok(Setting::Boolean(*b)),
        other => Err(format!(
            "{name} = {other} must be a number or a boolean (an FMU parameter)"
        )),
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
    fn the_plant_fmu_table_maps_names_and_sets_no_parameter() {
        let text = "[plant_fmu]\ntau1 = \"torque_left\"\ninitial.x0 = \"x_start\"\n";
        let config = Config::from_toml(text, "test.toml").unwrap();
        assert!(config.parameters.is_empty());
        assert_eq!(config.plant_fmu.plant_name("tau1"), "torque_left");
        assert_eq!(config.plant_fmu.plant_name("initial.x0"), "x_start");
        let again = Config::from_toml(&config.to_toml(), "again").unwrap();
        assert_eq!(again.plant_fmu, config.plant_fmu);
        let e = errors("plant_fmu = 3");
        assert!(
            e.contains("test.toml") && e.contains("table of variable names"),
            "{e}"
        );
        let e = errors("[plant_fmu]\nx = 1.5");
        assert!(e.contains("plant_fmu.x = 1.5 must be"), "{e}");
    }

    #[test]
    fn an_empty_file_sets_nothing() {
        let config = Config::from_toml("", "empty").unwrap();
        assert_eq!(
            config,
            Config {
                origin: "empty".to_owned(),
                ..Config::default()
            }
        );
        assert!(config.parameters.is_empty());
        assert_eq!(config.stop_time, None);
        assert_eq!(config.optimizer, optimizer::Settings::default());
    }

    #[test]
    fn sections_name_fmu_variables() {
        let config = Config::from_toml(
            "[limits]\nv_cm2 = 1.2\n[robot]\nJ = 6\n[simulation]\nstop_time = 40\n\
             settling_band = 0.05\n[sub.deeper]\nx = true\n",
            "t",
        )
        .unwrap();
        let expected = [
            ("limits.v_cm2", Setting::Number(1.2)),
            ("robot.J", Setting::Integer(6)),
            ("settling_band", Setting::Number(0.05)),
            ("sub.deeper.x", Setting::Boolean(true)),
        ];
        let expected: BTreeMap<String, Setting> = expected
            .into_iter()
            .map(|(n, s)| (n.to_owned(), s))
            .collect();
        assert_eq!(config.parameters, expected);
        assert_eq!(config.stop_time, Some(40.0));
        assert_eq!(config.real("robot.J"), Some(6.0));
    }

    #[test]
    fn wrong_types_are_rejected() {
        let message = errors("[robot]\nm = \"heavy\"\n");
        assert!(message.contains("robot.m"), "{message}");
        assert!(message.contains("test.toml"), "{message}");
    }

    #[test]
    fn unknown_optimizer_fields_are_rejected_with_their_name() {
        let message = errors("[optimizer]\nfd_stpe = 1.0\n");
        assert!(message.contains("fd_stpe"), "{message}");
        assert!(message.contains("test.toml"), "{message}");
    }

    #[test]
    fn k2_below_one_is_rejected_with_the_reason() {
        let message = errors("[gains]\nk2 = 0.5\n");
        assert!(
            message.contains("gains.k2 = 0.5 must be in [1, 100] (the model needs k2 >= 1)"),
            "{message}"
        );
    }

    #[test]
    fn all_of_the_tuners_violations_are_listed() {
        let message = errors(
            "name = \"\"\n[gains]\nk1 = 0\n[simulation]\nstop_time = -1\n[optimizer]\narmijo = 2\n",
        );
        for expected in [
            "name = \"\" must be",
            "gains.k1 = 0 must be in [0.001, 100]",
            "simulation.stop_time = -1 must be positive and finite",
            "optimizer.armijo = 2 must be in (0, 1)",
        ] {
            assert!(message.contains(expected), "{expected}: {message}");
        }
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
        let mut config = Config::from_toml(
            "name = \"rt\"\nsettling_band = 0.05\n[limits]\nv_cm2 = 1.2\n[simulation]\nstop_time = 40\n",
            "rt",
        )
        .unwrap();
        config.set_gains(Gains::from_array([2.5, 8.0, 10.0, 1.0, 1.0]));
        assert_eq!(Config::from_toml(&config.to_toml(), "rt").unwrap(), config);
    }

    #[test]
    fn a_table_is_read_beside_the_config_selects_the_table_source_and_round_trips() {
        let dir = tempfile::tempdir().unwrap();
        std::fs::write(
            dir.path().join("lane.csv"),
            "t vd wd\n0 0.2 0\n12.5 0.2 0\n",
        )
        .unwrap();
        let path = dir.path().join("study.toml");
        std::fs::write(&path, "[reference]\ntable = \"lane.csv\"\nxd0 = 1.0\n").unwrap();
        let config = Config::from_file(&path).unwrap();
        let table = config.reference_table.as_ref().unwrap();
        assert_eq!(table.path, dir.path().join("lane.csv"));
        assert_eq!(config.table_end(), Some(12.5));
        assert_eq!(config.get("reference.source"), Some(Setting::Integer(3)));
        assert_eq!(config.real("reference.xd0"), Some(1.0));
        assert!(
            config.get("reference.table").is_none(),
            "a file, not a setting"
        );
        assert_eq!(
            Config::from_toml(&config.to_toml(), &config.origin).unwrap(),
            config
        );
        let e = errors("[reference]\ntable = 3\n");
        assert!(e.contains("reference.table = 3 must be a file name"), "{e}");
    }
}
