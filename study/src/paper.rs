//! What the paper reports (MODEL.md §8), as data for the side-by-side tables: Tables 1–3 and
//! the optimal scheme 1 parameters. A comparison, not a test oracle.

use wmr_tuner::presets::Scenario;

/// A row of the paper's tables: the scheme's name as printed and the eight columns
/// `x_em y_em θ_em v_m ω_m τ1ma τ2ma t_s`.
pub type PaperRow = (&'static str, [f64; 8]);

/// The paper's rows, in its order: backstepping, sliding mode, model-based, scheme 1, scheme 2.
pub fn table(scenario: Scenario) -> &'static [PaperRow; 5] {
    match scenario {
        Scenario::Circle => &TABLE_1,
        Scenario::Spiral => &TABLE_2,
        Scenario::Parabolic => &TABLE_3,
    }
}

/// The paper's Table number of a scenario.
pub fn table_number(scenario: Scenario) -> u8 {
    match scenario {
        Scenario::Circle => 1,
        Scenario::Spiral => 2,
        Scenario::Parabolic => 3,
    }
}

/// The paper's optimal scheme 1 parameters `[k1, k2, k3, ρ1, ρ2]`.
pub fn scheme1_gains(scenario: Scenario) -> [f64; 5] {
    match scenario {
        Scenario::Circle => [
            2.662004181965706,
            8.846506030156295,
            11.49758173762747,
            0.329043268812957,
            1.551636615967679,
        ],
        Scenario::Spiral => [
            3.686967461306886,
            7.96746438723441,
            9.931440380829557,
            0.491122644557975,
            2.044105956253549,
        ],
        Scenario::Parabolic => [
            16.664718729426582,
            12.347534665360824,
            25.05424491961028,
            13.378510292167398,
            20.41544569504766,
        ],
    }
}

/// The paper's figure numbers (position errors/trajectory, velocities/torques) per scenario.
pub fn figure_numbers(scenario: Scenario) -> (u8, u8) {
    match scenario {
        Scenario::Circle => (2, 3),
        Scenario::Spiral => (4, 5),
        Scenario::Parabolic => (6, 7),
    }
}

/// Table 1, circle.
const TABLE_1: [PaperRow; 5] = [
    (
        "Backstepping",
        [0.706, 0.062, 0.871, 3.504, 0.100, 678.668, 1069.739, 17.050],
    ),
    (
        "Sliding mode",
        [0.706, 0.101, 0.871, 3.274, 2.262, 572.725, 1061.061, 38.090],
    ),
    (
        "Model-based",
        [0.718, 0.203, 0.871, 0.834, 0.696, 2.035, 2.466, 17.080],
    ),
    (
        "Optimal scheme 1",
        [0.740, 0.096, 0.871, 0.896, 0.529, 1.870, 2.000, 11.090],
    ),
    (
        "Optimal scheme 2",
        [0.744, 0.116, 0.871, 0.900, 0.531, 1.894, 1.986, 13.040],
    ),
];

/// Table 2, spiral.
const TABLE_2: [PaperRow; 5] = [
    (
        "Backstepping",
        [0.706, 0.062, 0.871, 3.504, 0.740, 678.668, 1069.739, 14.680],
    ),
    (
        "Sliding mode",
        [0.706, 0.101, 0.871, 3.274, 2.262, 572.725, 1061.061, 32.700],
    ),
    (
        "Model-based",
        [0.714, 0.253, 1.009, 0.827, 0.787, 1.844, 3.113, 14.600],
    ),
    (
        "Optimal scheme 1",
        [0.726, 0.077, 0.871, 0.961, 0.740, 2.463, 3.000, 6.330],
    ),
    (
        "Optimal scheme 2",
        [0.725, 0.077, 0.871, 0.962, 0.740, 2.476, 3.020, 7.350],
    ),
];

/// Table 3, parabolic.
const TABLE_3: [PaperRow; 5] = [
    (
        "Backstepping",
        [0.706, 0.070, 0.871, 3.496, 0.010, 667.025, 1077.537, 24.050],
    ),
    (
        "Sliding mode",
        [0.706, 0.111, 0.871, 3.280, 2.340, 565.395, 1070.770, 40.660],
    ),
    (
        "Model-based",
        [0.885, 1.060, 2.186, 1.102, 2.115, 118.796, 119.307, 33.330],
    ),
    (
        "Optimal scheme 1",
        [0.706, 0.062, 0.871, 1.377, 0.085, 33.612, 56.000, 1.140],
    ),
    (
        "Optimal scheme 2",
        [0.706, 0.062, 0.871, 1.377, 0.086, 33.693, 56.075, 1.140],
    ),
];

#[cfg(test)]
mod tests {
    use super::*;
    use wmr_tuner::optimizer::round_gains;

    #[test]
    fn scheme1_torque_hits_the_preset_limit() {
        // MODEL.md §2: the presets' torque limits are the paper's scheme 1 peaks.
        for scenario in Scenario::ALL {
            let row = table(scenario)[3].1;
            let limit = scenario.config().real("limits.tau2_max").unwrap();
            assert_eq!(row[5].max(row[6]), limit, "{scenario}");
        }
    }

    #[test]
    fn scheme2_is_scheme1_rounded_as_printed() {
        assert_eq!(
            round_gains(&scheme1_gains(Scenario::Circle)),
            [2.7, 8.8, 11.5, 0.3, 1.6]
        );
        assert_eq!(
            round_gains(&scheme1_gains(Scenario::Spiral)),
            [3.7, 8.0, 9.9, 0.5, 2.0]
        );
        assert_eq!(
            round_gains(&scheme1_gains(Scenario::Parabolic)),
            [16.7, 12.3, 25.1, 13.4, 20.4]
        );
    }
}
