//! The `[plant_fmu]` table of a config: how the tuner's names map to a plant FMU's variables
//! when the controller is co-simulated with a plant of someone else's (`--plant PATH.fmu`).
//!
//! ```toml
//! [plant_fmu]
//! tau1 = "torque_left"     # the plant's inputs
//! tau2 = "torque_right"
//! x = "pos_x"              # its outputs: x, y, theta, v, w
//! theta = "heading"
//! initial.x0 = "x_start"   # any parameter the config sets
//! ```
//!
//! A name left out maps to the same name. The plant's modelDescription is checked against the
//! mapping when it is loaded ([`crate::fmu::cosim`]); here only the table's shape.

use std::collections::BTreeMap;

/// The plant's inputs, by the tuner's (and WmrPlant's) names: the controller's torques.
pub const PLANT_INPUTS: [&str; 2] = ["tau1", "tau2"];

/// The plant's outputs, by the tuner's names: the state the controller measures.
pub const PLANT_OUTPUTS: [&str; 5] = ["x", "y", "theta", "v", "w"];

/// The table's name in the config.
pub const TABLE: &str = "plant_fmu";

/// Our name → the plant FMU's variable name, for signals and parameters.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct PlantMap {
    names: BTreeMap<String, String>,
}

impl PlantMap {
    /// From the config's `[plant_fmu]` table; nested tables (`initial.x0 = "..."`) are joined
    /// with dots.
    pub fn from_table(table: toml::Table) -> Result<Self, String> {
        let mut map = PlantMap::default();
        map.add("", table)?;
        let mut seen: BTreeMap<&str, &str> = BTreeMap::new();
        for (ours, theirs) in &map.names {
            if let Some(first) = seen.insert(theirs, ours) {
                return Err(format!(
                    "{TABLE}.{ours} = {theirs:?}: {first} maps to that variable already; each \
                     plant variable can stand for one name only"
                ));
            }
        }
        Ok(map)
    }

    fn add(&mut self, prefix: &str, table: toml::Table) -> Result<(), String> {
        for (key, value) in table {
            let name = if prefix.is_empty() {
                key
            } else {
                format!("{prefix}.{key}")
            };
            match value {
                toml::Value::Table(inner) => self.add(&name, inner)?,
                toml::Value::String(theirs) if !theirs.trim().is_empty() => {
                    self.names.insert(name, theirs);
                }
                other => {
                    return Err(format!(
                        "{TABLE}.{name} = {other} must be the plant FMU's variable name, a \
                         non-empty string"
                    ))
                }
            }
        }
        Ok(())
    }

    /// The plant's name for `ours`: the mapped one, else the same.
    pub fn plant_name<'a>(&'a self, ours: &'a str) -> &'a str {
        self.names.get(ours).map_or(ours, String::as_str)
    }

    /// Maps `ours` to `theirs` unless `ours` is mapped already.
    pub fn or_insert(&mut self, ours: &str, theirs: &str) {
        self.names
            .entry(ours.to_owned())
            .or_insert_with(|| theirs.to_owned());
    }

    /// Whether `ours` is mapped explicitly.
    pub fn is_mapped(&self, ours: &str) -> bool {
        self.names.contains_key(ours)
    }

    /// The explicit mappings of names that are not signals: parameters.
    pub fn parameters(&self) -> impl Iterator<Item = (&str, &str)> {
        self.names
            .iter()
            .filter(|(ours, _)| !is_signal(ours))
            .map(|(a, b)| (a.as_str(), b.as_str()))
    }

    /// Whether nothing is mapped.
    pub fn is_empty(&self) -> bool {
        self.names.is_empty()
    }

    /// The table as TOML (nested tables for dotted names).
    pub fn to_toml(&self) -> toml::Table {
        let mut table = toml::Table::new();
        for (ours, theirs) in &self.names {
            let mut path: Vec<&str> = ours.split('.').collect();
            let last = path.pop().expect("split yields one part at least");
            let mut place = &mut table;
            for part in path {
                place = place
                    .entry(part.to_owned())
                    .or_insert_with(|| toml::Value::Table(toml::Table::new()))
                    .as_table_mut()
                    .expect("a prefix is a table");
            }
            place.insert(last.to_owned(), toml::Value::String(theirs.clone()));
        }
        table
    }
}

/// Whether `name` is one of the plant's signals (an input or an output).
pub fn is_signal(name: &str) -> bool {
    PLANT_INPUTS.contains(&name) || PLANT_OUTPUTS.contains(&name)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn map(text: &str) -> Result<PlantMap, String> {
        PlantMap::from_table(toml::from_str(text).unwrap())
    }

    #[test]
    fn names_map_and_the_rest_keep_theirs() {
        let m = map("tau1 = \"torque_left\"\ninitial.x0 = \"x_start\"\n").unwrap();
        assert_eq!(m.plant_name("tau1"), "torque_left");
        assert_eq!(m.plant_name("tau2"), "tau2");
        assert_eq!(m.plant_name("initial.x0"), "x_start");
        assert!(m.is_mapped("initial.x0") && !m.is_mapped("x"));
        assert_eq!(
            m.parameters().collect::<Vec<_>>(),
            [("initial.x0", "x_start")]
        );
        assert_eq!(PlantMap::from_table(m.to_toml()).unwrap(), m);
    }

    #[test]
    fn bad_tables_are_rejected_naming_the_entry() {
        let e = map("tau1 = 3").unwrap_err();
        assert!(
            e.contains("plant_fmu.tau1 = 3") && e.contains("string"),
            "{e}"
        );
        let e = map("tau1 = \"\"").unwrap_err();
        assert!(e.contains("plant_fmu.tau1"), "{e}");
        let e = map("tau1 = \"t\"\ntau2 = \"t\"").unwrap_err();
        assert!(e.contains("tau1 maps to that variable already"), "{e}");
    }
}
