//! A simulated robot that differs from the controller's model (`plant.*`) and sensors that
//! quantise what the controller sees (`sensors.*`): the closed loop still equals the
//! controller and plant wired at `step_size`, and each change acts where it should.

use wmr_tracking::model::params::{Params, Robot, Sensors};
use wmr_tracking::model::plant::{RobotState, Torques};
use wmr_tracking::model::reference::ReferenceVelocity;
use wmr_tracking::model::simulation::Sample;
use wmr_tracking::model::{ControllerRun, PlantRun, Scenario, Simulation};

const STEPS: usize = 8000;

fn heavier(robot: Robot) -> Robot {
    Robot {
        m: robot.m * 1.1,
        j: robot.j * 1.1,
        ..robot
    }
}

fn coarse_sensors() -> Sensors {
    Sensors {
        position: 0.002,
        heading: 0.004,
        speed: 0.001,
        turn_rate: 0.003,
    }
}

fn closed_loop(params: Params) -> Vec<Sample> {
    let mut sim = Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
    let mut samples = vec![*sim.sample()];
    for _ in 0..STEPS {
        sim.step().unwrap();
        samples.push(*sim.sample());
    }
    samples
}

/// A feedthrough master over the split runs: the plant FMU's `robot.*` is the closed loop's
/// `plant.*`, the controller's is its model.
fn split_loop(params: Params) -> Vec<Sample> {
    let plant_params = Params {
        robot: params.plant,
        ..params
    };
    let inputs = ReferenceVelocity::default();
    let mut plant = PlantRun::new(plant_params, 0.0, Torques::default()).unwrap();
    let mut controller = ControllerRun::new(params, 0.0, inputs, *plant.state(), 0).unwrap();
    let mut samples = vec![*controller.sample()];
    for _ in 0..STEPS {
        plant.set_torques(controller.sample().torques);
        plant.step().unwrap();
        controller.step().unwrap();
        controller.measure(*plant.state(), inputs).unwrap();
        samples.push(*controller.sample());
    }
    samples
}

#[test]
fn the_split_runs_reproduce_a_mismatched_plant_and_quantised_sensors_bit_for_bit() {
    for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
        let mut params = Params::scenario(scenario);
        params.plant = heavier(params.robot);
        params.sensors = coarse_sensors();
        let (closed, split) = (closed_loop(params), split_loop(params));
        assert_eq!(closed.len(), split.len());
        for (j, (a, b)) in closed.iter().zip(&split).enumerate() {
            assert_eq!(a, b, "{scenario:?}, sample {j}");
        }
    }
}

#[test]
fn a_plant_equal_to_the_model_changes_nothing_and_a_heavier_one_changes_the_run() {
    let nominal = Params::default();
    assert_eq!(nominal.plant, nominal.robot, "the defaults are equal");
    let base = closed_loop(nominal);
    let mut explicit = nominal;
    explicit.plant = Robot { ..nominal.robot };
    assert_eq!(closed_loop(explicit), base);

    let mut mismatched = nominal;
    mismatched.plant = heavier(nominal.robot);
    let run = closed_loop(mismatched);
    // Same commands at t = 0, then the heavier robot accelerates less under them.
    assert_eq!(run[0].torques, base[0].torques);
    assert!(
        run[1].v.abs() < base[1].v.abs(),
        "{} vs {}",
        run[1].v,
        base[1].v
    );
    // The controller still computes with its model: the torques of a sample are the model's
    // for the state it sees, whatever robot is simulated.
    let model_only = Sample::measured(
        &nominal,
        run[500].state(),
        run[500].reference_pose,
        run[500].reference,
    );
    assert_eq!(model_only.torques, run[500].torques);
}

#[test]
fn quantised_sensors_feed_the_controller_and_the_outputs_stay_true() {
    let params = Params {
        sensors: coarse_sensors(),
        ..Params::default()
    };
    let run = closed_loop(params);
    let exact = closed_loop(Params::default());
    assert_ne!(run, exact, "quantisation changes the commands");
    for sample in [run[0], run[1234], run[STEPS]] {
        let seen = params.sensors.measure(&sample.state());
        assert_ne!(seen, sample.state(), "the sample shows the true state");
        // Torques: the exact controller acting on the measurement.
        let on_seen = Sample::measured(
            &Params::default(),
            seen,
            sample.reference_pose,
            sample.reference,
        );
        assert_eq!(on_seen.torques, sample.torques);
        // Errors: the true ones.
        let on_true = Sample::measured(
            &Params::default(),
            sample.state(),
            sample.reference_pose,
            sample.reference,
        );
        assert_eq!(on_true.error, sample.error);
    }
}

#[test]
fn bad_plant_and_sensor_values_are_rejected_by_name() {
    let params = Params {
        plant: Robot {
            m: 0.0,
            ..Params::default().plant
        },
        sensors: Sensors {
            heading: -0.1,
            ..Sensors::default()
        },
        ..Params::default()
    };
    let messages: Vec<String> = params.violations().iter().map(|e| e.to_string()).collect();
    assert_eq!(
        messages,
        [
            "plant.m = 0 must be positive",
            "sensors.heading_resolution = -0.1 must be >= 0"
        ]
    );
}

#[test]
fn the_initial_state_is_seen_through_the_sensors_too() {
    let params = Params {
        sensors: coarse_sensors(),
        ..Params::default()
    };
    let sim = Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
    let s = sim.sample();
    let initial = RobotState {
        pose: s.pose,
        v: s.v,
        w: s.w,
    };
    let on_seen = Sample::measured(
        &Params::default(),
        params.sensors.measure(&initial),
        s.reference_pose,
        s.reference,
    );
    assert_eq!(on_seen.torques, s.torques);
}
