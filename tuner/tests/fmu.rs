//! The FMU layer against the packaged FMU: determinism, parallel batches, and agreement of the
//! single-step run with the sampled one.

mod common;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::schema::ScalarVariableElement;
use fmi::traits::FmiImport;
use wmr_tuner::config::Config;
use wmr_tuner::evaluator::BatchEvaluator;
use wmr_tuner::fmu::{Controller, Fmu, GAIN_VARIABLES};
use wmr_tuner::presets::Scenario;

fn load() -> Fmu {
    Fmu::load(&common::fmu_path()).expect("the FMU loads")
}

#[test]
fn variables_are_resolved_by_name() {
    let fmu = load();
    assert_eq!(fmu.model_name(), "WmrTracking");
    assert!(!fmu.guid().is_empty());
    for scenario in Scenario::ALL {
        for controller in [
            Controller::Backstepping,
            Controller::SlidingMode,
            Controller::ModelBased,
        ] {
            fmu.experiment(&scenario.config(), controller).unwrap();
        }
    }
}

#[test]
fn a_run_is_deterministic_and_matches_the_sampled_run() {
    let fmu = load();
    for scenario in Scenario::ALL {
        let config = scenario.config();
        let experiment = fmu.experiment(&config, Controller::ModelBased).unwrap();
        let gains = experiment.start_gains;
        let once = fmu.run(&experiment, &gains).unwrap();
        let twice = fmu.run(&experiment, &gains).unwrap();
        assert_eq!(once, twice, "{scenario}");
        let (samples, sampled) = fmu.run_series(&experiment, &gains).unwrap();
        assert_eq!(samples.len(), 8001);
        assert_eq!(
            once, sampled,
            "{scenario}: one fmi2DoStep(0, 80) vs 8000 steps of 0.01"
        );
    }
}

#[test]
fn batches_are_identical_on_one_or_two_threads() {
    let fmu = load();
    let config = Scenario::Circle.config();
    let experiment = fmu.experiment(&config, Controller::ModelBased).unwrap();
    let points: Vec<[f64; 5]> = (0..12)
        .map(|i| {
            let s = 1.0 + 0.05 * i as f64;
            [2.0 * s, 8.0, 10.0 / s, 1.0, s]
        })
        .collect();
    let one = BatchEvaluator::new(&fmu, &experiment, Some(1))
        .unwrap()
        .run(&points);
    let two = BatchEvaluator::new(&fmu, &experiment, Some(2))
        .unwrap()
        .run(&points);
    assert_eq!(one, two);
    for (point, result) in points.iter().zip(&one) {
        assert_eq!(result, &fmu.run(&experiment, point), "order is kept");
    }
}

#[test]
fn the_controller_selection_reaches_the_fmu() {
    let fmu = load();
    let config = Scenario::Circle.config();
    let gains = fmu
        .experiment(&config, Controller::ModelBased)
        .unwrap()
        .start_gains;
    let peak = |controller| {
        let experiment = fmu.experiment(&config, controller).unwrap();
        fmu.run(&experiment, &gains).unwrap().tau2_max
    };
    let model_based = peak(Controller::ModelBased);
    assert!(peak(Controller::Backstepping) > 50.0 * model_based);
    assert!(peak(Controller::SlidingMode) > 50.0 * model_based);
}

/// The start value of `name` as the packaged modelDescription.xml declares it, read with the
/// `fmi` crate directly.
fn declared_start(name: &str) -> f64 {
    let import: Fmi2Import = fmi::import::from_path(common::fmu_path()).unwrap();
    let variable = import
        .model_description()
        .model_variable_by_name(name)
        .unwrap();
    match &variable.elem {
        ScalarVariableElement::Real(real) => real.start.unwrap(),
        other => panic!("{name} is {other:?}"),
    }
}

fn rejection(toml: &str) -> String {
    let config = Config::from_toml(toml, "tuner/configs/x.toml").expect("well-formed");
    load()
        .experiment(&config, Controller::ModelBased)
        .unwrap_err()
        .to_string()
}

#[test]
fn a_config_that_sets_nothing_takes_the_fmus_start_values() {
    let fmu = load();
    let empty = Config::from_toml("", "empty.toml").unwrap();
    assert!(empty.parameters.is_empty());
    let experiment = fmu.experiment(&empty, Controller::ModelBased).unwrap();
    let starts = GAIN_VARIABLES.map(declared_start);
    assert_eq!(experiment.start_gains, starts);
    assert_eq!(starts, [2.0, 8.0, 10.0, 1.0, 1.0], "the paper's gains");
    assert_eq!(
        experiment.torque_limits,
        [
            declared_start("limits.tau1_max"),
            declared_start("limits.tau2_max")
        ]
    );
    assert_eq!(experiment.stop_time, 80.0, "the DefaultExperiment");
    // The FMU's starts are the circle scenario, so nothing set runs exactly the circle.
    let circle = fmu
        .experiment(&Scenario::Circle.config(), Controller::ModelBased)
        .unwrap();
    assert_eq!(
        fmu.run(&experiment, &starts).unwrap(),
        fmu.run(&circle, &starts).unwrap()
    );
}

#[test]
fn a_config_value_reaches_the_fmu_and_integers_count_as_reals() {
    let fmu = load();
    let gains = GAIN_VARIABLES.map(declared_start);
    let run = |toml: &str| {
        let config = Config::from_toml(toml, "t.toml").unwrap();
        let experiment = fmu.experiment(&config, Controller::ModelBased).unwrap();
        fmu.run(&experiment, &gains).unwrap()
    };
    let heavier = run("[robot]\nm = 60\n");
    assert_ne!(heavier, run(""));
    assert_eq!(heavier, run("[robot]\nm = 60.0\n"));
    let config = Config::from_toml("[gains]\nk1 = 2.5\n", "t.toml").unwrap();
    let experiment = fmu.experiment(&config, Controller::ModelBased).unwrap();
    assert_eq!(experiment.start_gains, [2.5, 8.0, 10.0, 1.0, 1.0]);
}

#[test]
fn a_bad_value_fails_with_the_fmus_message_and_the_file() {
    assert_eq!(
        rejection("[limits]\nv_cm2 = 1.6\n"),
        "tuner/configs/x.toml: limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5"
    );
    assert_eq!(
        rejection("[reference]\nvd1 = nan\n"),
        "tuner/configs/x.toml: reference.vd1 = NaN is not finite"
    );
    assert_eq!(
        rejection("[initial]\nv0 = 2.0\n"),
        "tuner/configs/x.toml: initial.v0 = 2 must satisfy |v0| < limits.v_cm1 = 1.5"
    );
}

#[test]
fn every_broken_rule_is_listed() {
    let message =
        rejection("[robot]\nm = -1\n[limits]\ntau2_max = 0\n[simulation]\nsettling_band = 1.5\n");
    assert!(message.starts_with("tuner/configs/x.toml: "), "{message}");
    for rule in [
        "robot.m = -1 must be positive",
        "limits.tau2_max = 0 must be positive",
        "settling_band = 1.5 must be in (0, 1)",
    ] {
        assert!(message.contains(rule), "{rule}: {message}");
    }
}

#[test]
fn unknown_fields_are_rejected_with_their_name() {
    for (toml, name) in [
        ("[limits]\nv_cm3 = 1.0\n", "limits.v_cm3"),
        ("[robots]\nm = 1.0\n", "robots.m"),
        ("x = 1.0\n", "x"), // an output, not a parameter
    ] {
        let message = rejection(toml);
        assert!(message.contains(&format!("`{name}`")), "{message}");
        assert!(message.starts_with("tuner/configs/x.toml: "), "{message}");
    }
}

#[test]
fn the_controller_and_the_types_are_the_fmus() {
    assert!(rejection("controller = 1\n").contains("--controller"));
    let message = rejection("actuator_saturation = 1.0\n");
    assert!(
        message.contains("actuator_saturation = 1 does not fit the FMU's Boolean"),
        "{message}"
    );
    // A Boolean parameter takes a TOML boolean.
    let config = Config::from_toml("actuator_saturation = true\n", "t.toml").unwrap();
    load()
        .experiment(&config, Controller::ModelBased)
        .expect("a Boolean setting");
}
