//! The paper's three scenarios (MODEL.md §2) as built-in configs.
//!
//! The presets are the example files shipped under `tuner/configs/`, compiled in, so the
//! documented examples and what `--scenario` runs cannot drift apart.

use clap::ValueEnum;
use serde::{Deserialize, Serialize};

use crate::config::Config;

/// A built-in scenario.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, ValueEnum, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Scenario {
    Circle,
    Spiral,
    Parabolic,
}

impl Scenario {
    /// All three, in the paper's order (Tables 1–3).
    pub const ALL: [Scenario; 3] = [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic];

    /// The lower-case name, as on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Scenario::Circle => "circle",
            Scenario::Spiral => "spiral",
            Scenario::Parabolic => "parabolic",
        }
    }

    /// The TOML text of the shipped example.
    pub fn toml(self) -> &'static str {
        match self {
            Scenario::Circle => include_str!("../configs/circle.toml"),
            Scenario::Spiral => include_str!("../configs/spiral.toml"),
            Scenario::Parabolic => include_str!("../configs/parabolic.toml"),
        }
    }

    /// The validated config.
    pub fn config(self) -> Config {
        Config::from_toml(self.toml(), &format!("tuner/configs/{}.toml", self.name()))
            .expect("the shipped preset configs are valid (tested)")
    }
}

impl std::fmt::Display for Scenario {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn presets_match_the_model_table() {
        // (vd0, vd1, wd0, wd1, torque limit) from MODEL.md §2.
        let table = [
            (Scenario::Circle, [0.2, 0.0, 0.1, 0.0, 2.0]),
            (Scenario::Spiral, [0.2, 0.001, 0.1, 0.008, 3.0]),
            (Scenario::Parabolic, [0.2, 0.0, 0.01, 0.0, 56.0]),
        ];
        for (scenario, [vd0, vd1, wd0, wd1, tau]) in table {
            let c = scenario.config();
            assert_eq!(c.name, scenario.name());
            let r = |name| c.real(name).unwrap();
            assert_eq!(
                [
                    r("reference.vd0"),
                    r("reference.vd1"),
                    r("reference.wd0"),
                    r("reference.wd1")
                ],
                [vd0, vd1, wd0, wd1],
                "{scenario}"
            );
            assert_eq!(
                [r("limits.tau1_max"), r("limits.tau2_max")],
                [tau, tau],
                "{scenario}"
            );
        }
    }

    #[test]
    fn presets_set_only_the_scenario_the_rest_is_the_fmus() {
        for scenario in Scenario::ALL {
            let c = scenario.config();
            let names: Vec<&str> = c.parameters.keys().map(String::as_str).collect();
            assert_eq!(
                names,
                [
                    "limits.tau1_max",
                    "limits.tau2_max",
                    "reference.vd0",
                    "reference.vd1",
                    "reference.wd0",
                    "reference.wd1"
                ],
                "{scenario}"
            );
            assert_eq!(c.stop_time, None, "{scenario}: the FMU's stop time");
            assert_eq!(c.optimizer, crate::optimizer::Settings::default());
        }
    }
}
