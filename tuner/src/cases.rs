//! A config's `[[case]]` tables (`docs/TUNING.md`, "Several cases"): the references (a paper
//! scenario or a table), start poses and limits one set of gains must serve at once. Each
//! case is the config with its own reference, pose and limits ([`Config::case_configs`]);
//! a config without `[[case]]` is one case, itself.

use std::collections::BTreeMap;
use std::path::Path;

use crate::config::{Config, Setting};
use crate::presets::Scenario;
use crate::reference::{self, Table, POSE};

/// The keys a `[[case]]` table may have.
const KEYS: &str = "name, scenario, table, reference, initial or limits";

/// One `[[case]]`.
#[derive(Clone, Debug, PartialEq)]
pub struct Case {
    pub name: String,
    pub reference: CaseReference,
    /// `[case.reference]` (the start pose), `[case.initial]` and `[case.limits]` as FMU
    /// parameters, over the config's.
    pub parameters: BTreeMap<String, Setting>,
}

/// A case's reference.
#[derive(Clone, Debug, PartialEq)]
pub enum CaseReference {
    /// One of the paper's scenarios: its `reference.vd0 … wd1` (the preset's, not its limits).
    Scenario(Scenario),
    /// A table, read as `[reference] table` reads it.
    Table(Table),
}

/// Parses the `case` array of a config at `place` (its tables are relative to it); each
/// error is one line naming the case and the rule.
pub fn parse(value: toml::Value, place: &Path) -> Result<Vec<Case>, String> {
    let toml::Value::Array(items) = value else {
        return Err(format!(
            "case = {value} must be an array of tables ([[case]])"
        ));
    };
    let mut cases: Vec<Case> = Vec::new();
    for (index, item) in items.into_iter().enumerate() {
        let number = index + 1;
        let toml::Value::Table(mut table) = item else {
            return Err(format!("[[case]] {number} must be a table"));
        };
        let name = match table.remove("name") {
            Some(toml::Value::String(name)) if !name.trim().is_empty() => name,
            Some(other) => {
                return Err(format!(
                    "[[case]] {number} name = {other} must be a non-empty string"
                ))
            }
            None => return Err(format!("[[case]] {number} has no name")),
        };
        if cases.iter().any(|c| c.name == name) {
            return Err(format!("[[case]] \"{name}\" is named twice"));
        }
        let who = format!("[[case]] \"{name}\"");
        if let Some(key) = table.keys().find(|k| {
            !["scenario", "table", "reference", "initial", "limits"].contains(&k.as_str())
        }) {
            return Err(format!("{who} has an unknown key `{key}`: expected {KEYS}"));
        }
        let reference = match (table.remove("scenario"), table.remove("table")) {
            (Some(_), Some(_)) => {
                return Err(format!("{who} sets both scenario and table: choose one"))
            }
            (None, None) => {
                return Err(format!(
                    "{who} sets neither scenario nor table: it needs one"
                ))
            }
            (Some(scenario), None) => CaseReference::Scenario(
                Scenario::ALL
                    .into_iter()
                    .find(|s| scenario.as_str() == Some(s.name()))
                    .ok_or_else(|| {
                        format!(
                            "{who} scenario = {scenario} must be \"circle\", \"spiral\" or \
                             \"parabolic\""
                        )
                    })?,
            ),
            (None, Some(toml::Value::String(file))) => CaseReference::Table(
                Table::read(&reference::beside(place, &file)).map_err(|e| e.to_string())?,
            ),
            (None, Some(other)) => {
                return Err(format!(
                    "{who} table = {other} must be a file name (a string)"
                ))
            }
        };
        let mut parameters = BTreeMap::new();
        for (section, value) in table {
            let toml::Value::Table(entries) = value else {
                return Err(format!("{who} {section} = {value} must be a table"));
            };
            for (key, value) in entries {
                if section == "reference" && !POSE.contains(&key.as_str()) {
                    return Err(format!(
                        "{who} [case.reference] has an unknown key `{key}`: expected xd0, yd0 \
                         or thetad0"
                    ));
                }
                let setting = match value {
                    toml::Value::Float(x) => Setting::Number(x),
                    toml::Value::Integer(i) => Setting::Integer(i),
                    other => {
                        return Err(format!("{who} {section}.{key} = {other} must be a number"))
                    }
                };
                parameters.insert(format!("{section}.{key}"), setting);
            }
        }
        cases.push(Case {
            name,
            reference,
            parameters,
        });
    }
    if cases.is_empty() {
        return Err("case = [] lists no case: leave it out for one case".to_owned());
    }
    Ok(cases)
}

/// The scenario parameters a case takes from a preset: its reference, not its limits.
const SCENARIO_REFERENCE: [&str; 4] = [
    "reference.vd0",
    "reference.vd1",
    "reference.wd0",
    "reference.wd1",
];

impl Config {
    /// Each case as a config of its own, named after it: the config with the case's reference
    /// (a scenario's `reference.vd0 … wd1`, or a table), pose and limits; the config itself
    /// when it has no `[[case]]`.
    pub fn case_configs(&self) -> Vec<Config> {
        if self.cases.is_empty() {
            return vec![self.clone()];
        }
        self.cases
            .iter()
            .map(|case| {
                let mut config = self.clone();
                config.cases.clear();
                config.name.clone_from(&case.name);
                config.origin = format!("{} [[case]] \"{}\"", self.origin, case.name);
                match &case.reference {
                    CaseReference::Scenario(scenario) => {
                        let preset = scenario.config();
                        if config.reference_table.take().is_some() {
                            config.parameters.remove(reference::SOURCE_VARIABLE);
                        }
                        for name in SCENARIO_REFERENCE {
                            let value = preset.get(name).expect("a preset sets its reference");
                            config.set(name, value);
                        }
                    }
                    CaseReference::Table(table) => {
                        config.reference_table = Some(table.clone());
                        config.parameters.remove(reference::SOURCE_VARIABLE);
                        config.set(
                            reference::SOURCE_VARIABLE,
                            Setting::Integer(reference::SOURCE_TABLE),
                        );
                    }
                }
                for (name, setting) in &case.parameters {
                    config.set(name, *setting);
                }
                config
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse_config(text: &str) -> Result<Config, String> {
        Config::from_toml(text, "c.toml").map_err(|e| e.to_string())
    }

    #[test]
    fn each_case_is_the_config_with_its_reference_pose_and_limits() {
        let config = parse_config(
            "name = \"all\"\n[limits]\ntau1_max = 3\ntau2_max = 3\n[initial]\nx0 = 0.5\n\
             [[case]]\nname = \"c\"\nscenario = \"circle\"\n[case.limits]\ntau1_max = 2\n\
             [[case]]\nname = \"p\"\nscenario = \"parabolic\"\n[case.initial]\nx0 = 0.1\n\
             [case.reference]\nthetad0 = 0.25\n",
        )
        .unwrap();
        let cases = config.case_configs();
        assert_eq!(cases.len(), 2);
        let (c, p) = (&cases[0], &cases[1]);
        assert_eq!((c.name.as_str(), p.name.as_str()), ("c", "p"));
        assert_eq!(c.real("limits.tau1_max"), Some(2.0));
        assert_eq!(c.real("limits.tau2_max"), Some(3.0));
        assert_eq!(c.real("reference.wd0"), Some(0.1));
        assert_eq!(c.real("initial.x0"), Some(0.5));
        assert_eq!(p.real("reference.wd0"), Some(0.01));
        assert_eq!(p.real("initial.x0"), Some(0.1));
        assert_eq!(p.real("reference.thetad0"), Some(0.25));
        assert_eq!(p.real("limits.tau1_max"), Some(3.0), "not the preset's 56");
        assert!(c.cases.is_empty());
        let one = parse_config("name = \"one\"").unwrap();
        assert_eq!(one.case_configs(), vec![one]);
    }

    #[test]
    fn bad_cases_are_one_line_naming_the_case_and_the_rule() {
        let prefix = "config c.toml is not valid TOML for this tool: ";
        for (text, message) in [
            ("[[case]]\nscenario = \"circle\"", "[[case]] 1 has no name"),
            (
                "[[case]]\nname = \"a\"\nscenario = \"circle\"\n[[case]]\nname = \"a\"\n\
                 scenario = \"spiral\"",
                "[[case]] \"a\" is named twice",
            ),
            (
                "[[case]]\nname = \"a\"\nscenario = \"circle\"\ntable = \"t.csv\"",
                "[[case]] \"a\" sets both scenario and table: choose one",
            ),
            (
                "[[case]]\nname = \"a\"",
                "[[case]] \"a\" sets neither scenario nor table: it needs one",
            ),
            (
                "[[case]]\nname = \"a\"\nscenario = \"circle\"\nstop = 3",
                "[[case]] \"a\" has an unknown key `stop`: expected name, scenario, table, \
                 reference, initial or limits",
            ),
            (
                "[[case]]\nname = \"a\"\nscenario = \"oval\"",
                "[[case]] \"a\" scenario = \"oval\" must be \"circle\", \"spiral\" or \
                 \"parabolic\"",
            ),
            (
                "[[case]]\nname = \"a\"\nscenario = \"circle\"\n[case.reference]\nvd0 = 1",
                "[[case]] \"a\" [case.reference] has an unknown key `vd0`: expected xd0, yd0 \
                 or thetad0",
            ),
            (
                "objective = \"median\"",
                "objective = \"median\" must be \"worst\" or \"mean\"",
            ),
        ] {
            assert_eq!(
                parse_config(text).unwrap_err(),
                format!("{prefix}{message}"),
                "{text}"
            );
        }
    }

    #[test]
    fn the_shipped_all_cases_config_has_five_cases_at_their_own_limits() {
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("configs/all-cases.toml");
        let config = Config::from_file(&path).unwrap();
        let cases = config.case_configs();
        let names: Vec<&str> = cases.iter().map(|c| c.name.as_str()).collect();
        assert_eq!(
            names,
            [
                "circle",
                "spiral",
                "parabolic",
                "lane-change",
                "figure-eight"
            ]
        );
        let limits: Vec<[Option<f64>; 2]> = cases
            .iter()
            .map(|c| [c.real("limits.tau1_max"), c.real("limits.tau2_max")])
            .collect();
        let at = |t| [Some(t), Some(t)];
        assert_eq!(limits, [at(2.0), at(3.0), at(56.0), at(2.0), at(2.0)]);
        assert!(cases[..3].iter().all(|c| c.reference_table.is_none()));
        assert_eq!(cases[3].table_end(), Some(32.4));
        assert_eq!(cases[4].table_end(), Some(38.2));
    }
}
