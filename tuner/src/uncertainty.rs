//! The uncertainty set of robust tuning (`docs/OPTIMIZER.md`, "Robust tuning"): ranges for
//! some of the FMU's Real parameters, from the config's `[uncertainty]` table, and the plants
//! sampled from them (the nominal one, the corners, seeded random points).

use std::collections::BTreeMap;

use serde::Serialize;

use crate::global::SplitMix64;

/// At most this many uncertain parameters (`2^8` corners).
pub const MAX_PARAMETERS: usize = 8;

/// How far one parameter may be off.
#[derive(Clone, Copy, Debug, PartialEq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Range {
    /// `nominal·(1 − f) … nominal·(1 + f)`, `0 ≤ f < 1`.
    Relative(f64),
    /// `min … max`.
    Absolute { min: f64, max: f64 },
}

impl Range {
    /// `[lo, hi]` about `nominal`.
    pub fn bounds(self, nominal: f64) -> (f64, f64) {
        match self {
            Range::Relative(f) => (nominal * (1.0 - f), nominal * (1.0 + f)),
            Range::Absolute { min, max } => (min, max),
        }
    }
}

/// The `[uncertainty]` table.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Uncertainty {
    /// Seed of the random plants (not the global methods' `--seed`).
    pub seed: u64,
    /// Random plants besides the nominal one and the corners.
    pub random: usize,
    /// The uncertain parameters by FMU variable name, in byte order of the names.
    pub ranges: BTreeMap<String, Range>,
}

impl Default for Uncertainty {
    /// Mass and inertia ±10 %, the measured heading's resolution up to 0.002 rad and the
    /// position's up to 5 mm (docs/OPTIMIZER.md says why), 8 random plants, seed 1.
    fn default() -> Self {
        Self {
            seed: 1,
            random: 8,
            ranges: BTreeMap::from([
                ("plant.J".to_owned(), Range::Relative(0.1)),
                ("plant.m".to_owned(), Range::Relative(0.1)),
                (
                    "sensors.heading_resolution".to_owned(),
                    Range::Absolute {
                        min: 0.0,
                        max: 0.002,
                    },
                ),
                (
                    "sensors.position_resolution".to_owned(),
                    Range::Absolute {
                        min: 0.0,
                        max: 0.005,
                    },
                ),
            ]),
        }
    }
}

/// One sampled plant: a value for each uncertain parameter, in the order of the names.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct PlantSample {
    pub values: Vec<(String, f64)>,
}

impl PlantSample {
    /// `plant.J = 4.86, plant.m = 55`, for messages.
    pub fn label(&self) -> String {
        self.values
            .iter()
            .map(|(name, value)| format!("{name} = {value}"))
            .collect::<Vec<_>>()
            .join(", ")
    }
}

impl Uncertainty {
    /// Parses the table's entries; each error names the key, the value and the rule.
    pub fn from_table(table: &toml::Table) -> Result<Self, String> {
        let mut uncertainty = Uncertainty {
            ranges: BTreeMap::new(),
            ..Uncertainty::default()
        };
        for (key, value) in table {
            match key.as_str() {
                "seed" => {
                    uncertainty.seed = value
                        .as_integer()
                        .and_then(|i| u64::try_from(i).ok())
                        .ok_or_else(|| {
                            format!("[uncertainty] seed = {value} must be a whole number >= 0")
                        })?;
                }
                "random" => {
                    uncertainty.random = value
                        .as_integer()
                        .and_then(|i| usize::try_from(i).ok())
                        .filter(|&n| n <= 100_000)
                        .ok_or_else(|| {
                            format!(
                                "[uncertainty] random = {value} must be a whole number in \
                                 0..=100000"
                            )
                        })?;
                }
                name => {
                    let range = range(name, value)?;
                    uncertainty.ranges.insert(name.to_owned(), range);
                }
            }
        }
        let n = uncertainty.ranges.len();
        if n == 0 || n > MAX_PARAMETERS {
            return Err(format!(
                "[uncertainty] names {n} parameters; it must name 1 to {MAX_PARAMETERS} \
                 (e.g. \"plant.m\" = {{ relative = 0.1 }})"
            ));
        }
        Ok(uncertainty)
    }

    /// The table as a config writes it.
    pub fn to_table(&self) -> toml::Table {
        let mut table = toml::Table::new();
        table.insert("seed".to_owned(), toml::Value::Integer(self.seed as i64));
        table.insert(
            "random".to_owned(),
            toml::Value::Integer(self.random as i64),
        );
        for (name, range) in &self.ranges {
            let mut entry = toml::Table::new();
            match *range {
                Range::Relative(f) => {
                    entry.insert("relative".to_owned(), toml::Value::Float(f));
                }
                Range::Absolute { min, max } => {
                    entry.insert("min".to_owned(), toml::Value::Float(min));
                    entry.insert("max".to_owned(), toml::Value::Float(max));
                }
            }
            table.insert(name.clone(), toml::Value::Table(entry));
        }
        table
    }

    /// The sampled plants, given each parameter's nominal value: the nominal plant, the
    /// `2^n` corners (bit `i` of the corner's index picks `hi` of parameter `i`), then the
    /// random points, drawn parameter by parameter.
    pub fn samples(&self, nominal: &BTreeMap<String, f64>) -> Vec<PlantSample> {
        let names: Vec<&String> = self.ranges.keys().collect();
        let bounds: Vec<(f64, f64)> = self
            .ranges
            .iter()
            .map(|(name, range)| range.bounds(nominal[name]))
            .collect();
        let plant = |values: Vec<f64>| PlantSample {
            values: names.iter().map(|n| (*n).clone()).zip(values).collect(),
        };
        let mut samples = vec![plant(names.iter().map(|n| nominal[*n]).collect())];
        for corner in 0..1usize << names.len() {
            samples.push(plant(
                bounds
                    .iter()
                    .enumerate()
                    .map(|(i, &(lo, hi))| if corner >> i & 1 == 1 { hi } else { lo })
                    .collect(),
            ));
        }
        let mut rng = SplitMix64::new(self.seed);
        for _ in 0..self.random {
            samples.push(plant(
                bounds
                    .iter()
                    .map(|&(lo, hi)| lo + rng.next_f64() * (hi - lo))
                    .collect(),
            ));
        }
        samples
    }
}

/// One entry: `{ relative = f }` or `{ min = a, max = b }`.
fn range(name: &str, value: &toml::Value) -> Result<Range, String> {
    let shape = || {
        format!(
            "[uncertainty] \"{name}\" = {value} must be {{ relative = f }} (0 <= f < 1) or \
             {{ min = a, max = b }} (a <= b)"
        )
    };
    let table = value.as_table().ok_or_else(shape)?;
    let number = |key: &str| -> Result<Option<f64>, String> {
        match table.get(key) {
            None => Ok(None),
            Some(toml::Value::Float(x)) if x.is_finite() => Ok(Some(*x)),
            Some(toml::Value::Integer(i)) => Ok(Some(*i as f64)),
            Some(other) => Err(format!(
                "[uncertainty] \"{name}\" {key} = {other} must be a finite number"
            )),
        }
    };
    if let Some(key) = table
        .keys()
        .find(|k| !["relative", "min", "max"].contains(&k.as_str()))
    {
        return Err(format!(
            "[uncertainty] \"{name}\" has an unknown field `{key}`: expected relative, or min and max"
        ));
    }
    match (number("relative")?, number("min")?, number("max")?) {
        (Some(f), None, None) if (0.0..1.0).contains(&f) => Ok(Range::Relative(f)),
        (Some(f), None, None) => Err(format!(
            "[uncertainty] \"{name}\" relative = {f} must be in [0, 1)"
        )),
        (None, Some(min), Some(max)) if min <= max => Ok(Range::Absolute { min, max }),
        (None, Some(min), Some(max)) => Err(format!(
            "[uncertainty] \"{name}\" min = {min} must be at most max = {max}"
        )),
        _ => Err(shape()),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Uncertainty, String> {
        let table: toml::Table = toml::from_str(text).unwrap();
        Uncertainty::from_table(&table)
    }

    #[test]
    fn the_default_is_mass_and_inertia_ten_percent_and_the_pose_sensors() {
        let parsed = parse(
            "seed = 1\nrandom = 8\n\"plant.m\" = { relative = 0.1 }\n\
             \"plant.J\" = { relative = 0.1 }\n\
             \"sensors.heading_resolution\" = { min = 0.0, max = 0.002 }\n\
             \"sensors.position_resolution\" = { min = 0, max = 0.005 }",
        )
        .unwrap();
        assert_eq!(parsed, Uncertainty::default());
    }

    #[test]
    fn samples_are_nominal_then_corners_then_random_in_name_order() {
        let u = parse(
            "random = 3\nseed = 7\n\"plant.m\" = { relative = 0.1 }\n\
             \"sensors.heading_resolution\" = { min = 0.0, max = 0.004 }",
        )
        .unwrap();
        let nominal = BTreeMap::from([
            ("plant.m".to_owned(), 50.0),
            ("sensors.heading_resolution".to_owned(), 0.0),
        ]);
        let samples = u.samples(&nominal);
        assert_eq!(samples.len(), 1 + 4 + 3);
        let values: Vec<Vec<f64>> = samples
            .iter()
            .map(|s| s.values.iter().map(|(_, v)| *v).collect())
            .collect();
        let (lo, hi) = (50.0 * (1.0 - 0.1), 50.0 * (1.0 + 0.1));
        assert_eq!(values[0], [50.0, 0.0]);
        assert_eq!(values[1], [lo, 0.0]);
        assert_eq!(values[2], [hi, 0.0]);
        assert_eq!(values[3], [lo, 0.004]);
        assert_eq!(values[4], [hi, 0.004]);
        let mut rng = SplitMix64::new(7);
        for v in &values[5..] {
            assert_eq!(v[0], lo + rng.next_f64() * (hi - lo));
            assert_eq!(v[1], 0.0 + rng.next_f64() * 0.004);
        }
        assert_eq!(samples[0].values[0].0, "plant.m");
        assert_eq!(
            samples[4].label(),
            format!("plant.m = {hi}, sensors.heading_resolution = 0.004")
        );
    }

    #[test]
    fn the_table_round_trips() {
        let u = parse(
            "random = 2\nseed = 3\n\"plant.m\" = { relative = 0.05 }\n\
             \"sensors.speed_resolution\" = { min = 0.0, max = 0.01 }",
        )
        .unwrap();
        assert_eq!(Uncertainty::from_table(&u.to_table()).unwrap(), u);
    }

    #[test]
    fn bad_entries_name_the_key_value_and_rule() {
        for (text, message) in [
            (
                "\"plant.m\" = { relative = 1.5 }",
                "[uncertainty] \"plant.m\" relative = 1.5 must be in [0, 1)",
            ),
            (
                "\"plant.m\" = { min = 60.0, max = 40.0 }",
                "[uncertainty] \"plant.m\" min = 60 must be at most max = 40",
            ),
            (
                "\"plant.m\" = 0.1",
                "[uncertainty] \"plant.m\" = 0.1 must be { relative = f } (0 <= f < 1) or \
                 { min = a, max = b } (a <= b)",
            ),
            (
                "\"plant.m\" = { relative = 0.1, spread = 2 }",
                "[uncertainty] \"plant.m\" has an unknown field `spread`: expected relative, \
                 or min and max",
            ),
            (
                "random = -1\n\"plant.m\" = { relative = 0.1 }",
                "[uncertainty] random = -1 must be a whole number in 0..=100000",
            ),
            (
                "seed = 1",
                "[uncertainty] names 0 parameters; it must name 1 to 8 (e.g. \"plant.m\" = { \
                 relative = 0.1 })",
            ),
        ] {
            assert_eq!(parse(text).unwrap_err(), message, "{text}");
        }
    }
}
