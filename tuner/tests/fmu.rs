//! The FMU layer against the packaged FMU: determinism, parallel batches, and agreement of the
//! single-step run with the sampled one.

mod common;

use wmr_tuner::evaluator::BatchEvaluator;
use wmr_tuner::fmu::{Controller, Fmu};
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
        let gains = config.gains.to_array();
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
    let gains = config.gains.to_array();
    let peak = |controller| {
        let experiment = fmu.experiment(&config, controller).unwrap();
        fmu.run(&experiment, &gains).unwrap().tau2_max
    };
    let model_based = peak(Controller::ModelBased);
    assert!(peak(Controller::Backstepping) > 50.0 * model_based);
    assert!(peak(Controller::SlidingMode) > 50.0 * model_based);
}
