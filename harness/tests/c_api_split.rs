//! WmrController and WmrPlant through the exported C API, in-process: where they differ from
//! WmrTracking (their inputs, the controller's direct feedthrough, their GUIDs, bad
//! measurements), and the master that reproduces WmrTracking bit for bit.

use wmr_fmi_harness::{vr, vrs, Harness, Instance, Status, Var, CO_SIMULATION};
use wmr_tracking::model::{ControllerKind, Params, Scenario};
use wmr_tracking::variables::Fmu;

const STATE: [Var; 5] = [Var::X, Var::Y, Var::Theta, Var::V, Var::W];
const TORQUES: [Var; 2] = [Var::Tau1, Var::Tau2];
/// What WmrTracking and WmrController both output.
const SHARED: [Var; 16] = [
    Var::Tau1,
    Var::Tau2,
    Var::Xd,
    Var::Yd,
    Var::Thetad,
    Var::Xe,
    Var::Ye,
    Var::Thetae,
    Var::XeMax,
    Var::YeMax,
    Var::ThetaeMax,
    Var::VMax,
    Var::Tau1Peak,
    Var::Tau2Peak,
    Var::SettlingTime,
    Var::BandRatio,
];

/// The scenario's parameters that `fmu` has.
fn configure(instance: &Instance, fmu: Fmu, params: &Params) {
    assert_eq!(instance.setup_experiment(0.0, Some(80.0)), Status::Ok);
    assert_eq!(instance.enter_initialization_mode(), Status::Ok);
    let mut reals = Vec::new();
    for v in wmr_tracking::variables::table(fmu) {
        if v.causality == wmr_tracking::variables::Causality::Parameter {
            if let Some(x) = params.real(v.var) {
                reals.push((vr(v.var), x));
            }
        }
    }
    let (refs, values): (Vec<u32>, Vec<f64>) = reals.into_iter().unzip();
    assert_eq!(instance.set_reals(&refs, &values), Status::Ok);
    if fmu != Fmu::Plant {
        let kind = params.controller as i32;
        assert_eq!(
            instance.set_integers(&[vr(Var::Controller)], &[kind]),
            Status::Ok
        );
    }
}

fn reals(instance: &Instance, vars: &[Var]) -> Vec<u64> {
    let (status, values) = instance.get_reals(&vrs(vars));
    assert_eq!(status, Status::Ok);
    values.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn a_feedthrough_master_reproduces_wmr_tracking_bit_for_bit() {
    let host = Harness::default();
    for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
        for controller in [
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
            ControllerKind::ModelBased,
        ] {
            let params = Params {
                controller,
                ..Params::scenario(scenario)
            };
            let tracking = host.open(Fmu::Tracking);
            configure(&tracking, Fmu::Tracking, &params);
            assert_eq!(tracking.exit_initialization_mode(), Status::Ok);
            let c = host.open(Fmu::Controller);
            let p = host.open(Fmu::Plant);
            configure(&c, Fmu::Controller, &params);
            configure(&p, Fmu::Plant, &params);
            assert_eq!(p.exit_initialization_mode(), Status::Ok);
            let exchange = || {
                let (_, state) = p.get_reals(&vrs(&STATE));
                assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
                let (_, torques) = c.get_reals(&vrs(&TORQUES));
                assert_eq!(p.set_reals(&vrs(&TORQUES), &torques), Status::Ok);
            };
            let (_, state) = p.get_reals(&vrs(&STATE));
            assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
            assert_eq!(c.exit_initialization_mode(), Status::Ok);
            exchange();
            for j in 0..8000 {
                let label = format!("{scenario:?} {controller:?} step {j}");
                assert_eq!(reals(&p, &STATE), reals(&tracking, &STATE), "{label}");
                assert_eq!(reals(&c, &SHARED), reals(&tracking, &SHARED), "{label}");
                let t = j as f64 * 0.01;
                for instance in [&tracking, &c, &p] {
                    assert_eq!(instance.do_step(t, 0.01), Status::Ok, "{label}");
                }
                exchange();
            }
            assert_eq!(reals(&c, &SHARED), reals(&tracking, &SHARED));
        }
    }
}

#[test]
fn each_fmu_has_its_own_inputs_and_variables() {
    let host = Harness::default();
    let c = host.open(Fmu::Controller);
    let p = host.open(Fmu::Plant);
    // Inputs are settable before and after initialisation, outputs never.
    assert_eq!(c.set_reals(&vrs(&STATE), &[0.1; 5]), Status::Ok);
    assert_eq!(p.set_reals(&vrs(&TORQUES), &[0.5, 0.5]), Status::Ok);
    for i in [&c, &p] {
        i.initialize(Some(80.0));
    }
    assert_eq!(c.set_reals(&vrs(&STATE), &[0.2; 5]), Status::Ok);
    assert_eq!(p.set_reals(&vrs(&TORQUES), &[0.1, 0.1]), Status::Ok);
    assert_eq!(p.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(c.do_step(0.0, 0.01), Status::Ok);
    assert_eq!(c.set_reals(&vrs(&STATE), &[0.3; 5]), Status::Ok);
    let host2 = Harness::default();
    let c2 = host2.open(Fmu::Controller);
    assert_eq!(c2.set_reals(&[vr(Var::Tau1)], &[1.0]), Status::Error);
    assert!(host2.logged(&["tau1", "is an output"]));
    let p2 = host2.open(Fmu::Plant);
    assert_eq!(p2.set_reals(&[vr(Var::X)], &[1.0]), Status::Error);
    assert!(host2.logged(&["(x)", "is an output"]));
    let p3 = host2.open(Fmu::Plant);
    p3.initialize(Some(80.0));
    assert_eq!(p3.get_reals(&[vr(Var::K1)]).0, Status::Error);
    assert!(host2.logged(&["value reference 2", "not a variable of this FMU (WmrPlant)"]));
    let c3 = host2.open(Fmu::Controller);
    assert_eq!(c3.set_reals(&[vr(Var::X0)], &[1.0]), Status::Error);
    assert!(host2.logged(&["not a variable of this FMU (WmrController)"]));
}

#[test]
fn the_controllers_outputs_follow_the_inputs_most_recently_set() {
    let host = Harness::default();
    let c = host.open(Fmu::Controller);
    let state = [-0.5, -0.5, -0.7, 0.0, 0.0];
    assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
    c.initialize(Some(80.0));
    let read = [Var::Tau1, Var::Tau2, Var::Xe, Var::Ye, Var::Thetae];
    let first = reals(&c, &read);
    let moved = [-0.4, -0.5, -0.6, 0.1, 0.05];
    assert_eq!(c.set_reals(&vrs(&STATE), &moved), Status::Ok);
    let second = reals(&c, &read);
    assert!(
        first.iter().zip(&second).all(|(a, b)| a != b),
        "every one follows"
    );
    assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
    assert_eq!(
        reals(&c, &read),
        first,
        "a function of the inputs, nothing accumulated"
    );
    assert_eq!(c.do_step(0.0, 0.01), Status::Ok);
    let after = reals(&c, &read);
    assert_eq!(c.set_reals(&vrs(&STATE), &moved), Status::Ok);
    assert_ne!(reals(&c, &read), after, "and after a step too");
}

#[test]
fn the_plant_has_no_direct_feedthrough() {
    let host = Harness::default();
    let p = host.open(Fmu::Plant);
    p.initialize(Some(80.0));
    let before = reals(&p, &STATE);
    assert_eq!(p.set_reals(&vrs(&TORQUES), &[1.0, -1.0]), Status::Ok);
    assert_eq!(reals(&p, &STATE), before, "torques act only over a step");
    assert_eq!(p.do_step(0.0, 0.01), Status::Ok);
    let (_, state) = p.get_reals(&vrs(&STATE));
    assert!(state[4] > 0.0, "w grows under tau1 > tau2: {state:?}");
}

#[test]
fn a_measurement_the_controller_cannot_act_on_is_refused_and_changes_nothing() {
    let host = Harness::default();
    let c = host.open(Fmu::Controller);
    c.initialize(Some(80.0));
    let before = reals(&c, &[Var::Tau1, Var::Tau2]);
    // At |v| = limits.v_cm1 the model-based barrier has no finite value.
    assert_eq!(
        c.set_reals(&[vr(Var::X), vr(Var::V)], &[1.0, 1.5]),
        Status::Error
    );
    assert!(
        host.logged(&["v = 1.5", "tau1", "limits.v_cm1 = 1.5"]),
        "{:?}",
        host.records()
    );
    assert_eq!(c.reset(), Status::Ok);
    c.initialize(Some(80.0));
    assert_eq!(reals(&c, &[Var::Tau1, Var::Tau2]), before);
    let (_, x) = c.get_reals(&[vr(Var::X)]);
    assert_eq!(x, [0.0], "the refused x was not stored either");
}

#[test]
fn validation_is_per_fmu() {
    let host = Harness::default();
    // The plant has no limits: an initial speed beyond limits.v_cm1 is its own business.
    let p = host.open(Fmu::Plant);
    assert_eq!(p.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(p.enter_initialization_mode(), Status::Ok);
    assert_eq!(p.set_reals(&[vr(Var::V0)], &[3.0]), Status::Ok);
    assert_eq!(p.exit_initialization_mode(), Status::Ok);
    // The controller still checks its own rules, naming value and rule.
    let c = host.open(Fmu::Controller);
    assert_eq!(c.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(c.enter_initialization_mode(), Status::Ok);
    assert_eq!(c.set_reals(&[vr(Var::VCm2)], &[1.6]), Status::Ok);
    assert_eq!(c.exit_initialization_mode(), Status::Error);
    assert!(host.logged(&["limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5"]));
    // The monolithic FMU keeps the rule the plant skips.
    let t = host.open(Fmu::Tracking);
    assert_eq!(t.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(t.enter_initialization_mode(), Status::Ok);
    assert_eq!(t.set_reals(&[vr(Var::V0)], &[3.0]), Status::Ok);
    assert_eq!(t.exit_initialization_mode(), Status::Error);
    assert!(host.logged(&["initial.v0 = 3", "limits.v_cm1"]));
}

#[test]
fn states_stay_with_their_fmu() {
    let host = Harness::default();
    let c = host.open(Fmu::Controller);
    let p = host.open(Fmu::Plant);
    for i in [&c, &p] {
        i.initialize(Some(80.0));
    }
    let (_, saved) = c.get_state(None);
    let (status, bytes) = c.serialize(saved.unwrap());
    assert_eq!(status, Status::Ok);
    // A controller's bytes restore a controller, never a plant.
    assert_eq!(c.deserialize(&bytes).0, Status::Ok);
    assert_eq!(p.deserialize(&bytes).0, Status::Error);
    assert!(host.logged(&[wmr_tracking::guid(Fmu::Controller), "not"]));
}

#[test]
fn unknown_guids_name_every_fmu_the_library_serves() {
    let host = Harness::default();
    assert!(host
        .instantiate_with(Some("x"), CO_SIMULATION, Some("{nope}"), true, false)
        .is_none());
    for fmu in Fmu::ALL {
        assert!(host.logged(&["{nope}", fmu.model_identifier(), wmr_tracking::guid(fmu)]));
    }
}

/// The states a split FMU's instance can be brought to.
#[derive(Clone, Copy, Debug)]
enum Reached {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

fn reach<'h>(host: &'h Harness, fmu: Fmu, state: Reached) -> Instance<'h> {
    let i = host.open(fmu);
    if matches!(state, Reached::Instantiated) {
        return i;
    }
    assert_eq!(i.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    match state {
        Reached::InitializationMode => return i,
        Reached::Error => {
            assert_eq!(i.do_step(0.0, 0.01), Status::Error);
            return i;
        }
        _ => {}
    }
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    match state {
        Reached::Terminated => assert_eq!(i.terminate(), Status::Ok),
        Reached::StepFailed => {
            // Only the plant can be driven to diverge from its inputs alone.
            assert_eq!(i.set_reals(&vrs(&TORQUES), &[1e16, 1e16]), Status::Ok);
            assert_eq!(i.do_step(0.0, 0.01), Status::Discard);
        }
        _ => {}
    }
    i
}

#[test]
fn call_sequence_matrix_of_the_split_fmus_inputs_and_outputs() {
    use Reached::*;
    use Status::{Error as E, Ok as K};
    type Call = fn(&Instance) -> Status;
    // states: Instantiated, InitMode, StepComplete, StepFailed, Terminated, Error (FMI 2.0
    // §4.2.4: inputs are set before initialisation, during it and between steps).
    let controller: [(&str, Call, [Option<Status>; 6]); 3] = [
        (
            "fmi2SetReal(x, v)",
            |i| i.set_reals(&[vr(Var::X), vr(Var::V)], &[0.1, 0.2]),
            [Some(K), Some(K), Some(K), None, Some(E), Some(E)],
        ),
        (
            "fmi2GetReal(tau1, xe)",
            |i| i.get_reals(&[vr(Var::Tau1), vr(Var::Xe)]).0,
            [Some(E), Some(K), Some(K), None, Some(K), Some(K)],
        ),
        (
            "fmi2SetReal(tau1)",
            |i| i.set_reals(&[vr(Var::Tau1)], &[1.0]),
            [Some(E), Some(E), Some(E), None, Some(E), Some(E)],
        ),
    ];
    let plant: [(&str, Call, [Option<Status>; 6]); 3] = [
        (
            "fmi2SetReal(tau1, tau2)",
            |i| i.set_reals(&vrs(&TORQUES), &[0.1, 0.2]),
            [Some(K), Some(K), Some(K), Some(E), Some(E), Some(E)],
        ),
        (
            "fmi2GetReal(x, w)",
            |i| i.get_reals(&[vr(Var::X), vr(Var::W)]).0,
            [Some(E), Some(K), Some(K), Some(K), Some(K), Some(K)],
        ),
        (
            "fmi2SetReal(x)",
            |i| i.set_reals(&[vr(Var::X)], &[1.0]),
            [Some(E), Some(E), Some(E), Some(E), Some(E), Some(E)],
        ),
    ];
    let host = Harness::default();
    for (fmu, calls) in [(Fmu::Controller, controller), (Fmu::Plant, plant)] {
        for (name, call, expected) in calls {
            let states = [
                Instantiated,
                InitializationMode,
                StepComplete,
                StepFailed,
                Terminated,
                Error,
            ];
            for (state, want) in states.into_iter().zip(expected) {
                let Some(want) = want else { continue };
                let instance = reach(&host, fmu, state);
                assert_eq!(call(&instance), want, "{fmu:?} {name} in {state:?}");
            }
        }
    }
}

/// The controller's torques at every step of a feedthrough master over `steps` steps.
fn split_torques(params: &Params, steps: usize) -> Vec<u64> {
    let host = Harness::default();
    let c = host.open(Fmu::Controller);
    let p = host.open(Fmu::Plant);
    configure(&c, Fmu::Controller, params);
    configure(&p, Fmu::Plant, params);
    assert_eq!(p.exit_initialization_mode(), Status::Ok);
    let (_, state) = p.get_reals(&vrs(&STATE));
    assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
    assert_eq!(c.exit_initialization_mode(), Status::Ok);
    let mut out = Vec::with_capacity(2 * steps);
    for j in 0..steps {
        let (_, state) = p.get_reals(&vrs(&STATE));
        assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
        let (_, torques) = c.get_reals(&vrs(&TORQUES));
        out.extend(torques.iter().map(|x| x.to_bits()));
        assert_eq!(p.set_reals(&vrs(&TORQUES), &torques), Status::Ok);
        let t = j as f64 * 0.01;
        assert_eq!(c.do_step(t, 0.01), Status::Ok);
        assert_eq!(p.do_step(t, 0.01), Status::Ok);
    }
    out
}

#[test]
fn split_masters_in_parallel_threads_match_sequential_runs_bit_for_bit() {
    let runs: Vec<Params> = [
        ControllerKind::Backstepping,
        ControllerKind::SlidingMode,
        ControllerKind::ModelBased,
    ]
    .into_iter()
    .flat_map(|controller| {
        [Scenario::Circle, Scenario::Parabolic].map(|scenario| Params {
            controller,
            ..Params::scenario(scenario)
        })
    })
    .collect();
    let sequential: Vec<Vec<u64>> = runs.iter().map(|p| split_torques(p, 1500)).collect();
    let parallel: Vec<Vec<u64>> = std::thread::scope(|scope| {
        let handles: Vec<_> = runs
            .iter()
            .map(|p| scope.spawn(move || split_torques(p, 1500)))
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert_eq!(parallel, sequential);
    assert!(
        sequential.windows(2).all(|w| w[0] != w[1]),
        "the runs differ"
    );
}
