//! The exported C API called in-process: lifecycle, the call-sequence matrix, bad input,
//! reset, FMU states and logging. Expected statuses come from the FMI 2.0 standard, written
//! out here independently of the library's own table.

use wmr_fmi_harness::{
    null_component_statuses, vr, vr_of, Harness, Instance, Reentry, State, Status, Var,
    CO_SIMULATION, MODEL_EXCHANGE, VARIABLES,
};
use wmr_tracking::fmi2::variables::{Causality, Kind};
use wmr_tracking::model::reference::ReferenceVelocity;
use wmr_tracking::model::{ControllerKind, Params, Scenario, Simulation};

const METRICS: [Var; 13] = [
    Var::XeMax,
    Var::YeMax,
    Var::ThetaeMax,
    Var::VMax,
    Var::WMax,
    Var::Tau1Peak,
    Var::Tau2Peak,
    Var::SettlingTime,
    Var::SettlingTimeXe,
    Var::SettlingTimeYe,
    Var::SettlingTimeThetae,
    Var::BandRatio,
    Var::X,
];

fn metrics(instance: &Instance) -> Vec<f64> {
    let vrs: Vec<u32> = METRICS.iter().map(|v| vr(*v)).collect();
    let (status, values) = instance.get_reals(&vrs);
    assert_eq!(status, Status::Ok);
    values
}

fn model_metrics(params: Params) -> Vec<f64> {
    let mut sim = Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
    sim.advance_to(80.0).unwrap();
    let m = sim.summary();
    vec![
        m.xe_max,
        m.ye_max,
        m.thetae_max,
        m.v_max,
        m.w_max,
        m.tau1_max,
        m.tau2_max,
        m.settling_time,
        m.settling_xe.time,
        m.settling_ye.time,
        m.settling_thetae.time,
        m.band_ratio,
        sim.sample().pose.x,
    ]
}

fn set_scenario(instance: &Instance, scenario: Scenario, controller: ControllerKind) {
    let p = Params::scenario(scenario);
    let vrs = [
        Var::Vd0,
        Var::Vd1,
        Var::Wd0,
        Var::Wd1,
        Var::Tau1Max,
        Var::Tau2Max,
    ]
    .map(vr);
    let values = [
        p.reference.vd0,
        p.reference.vd1,
        p.reference.wd0,
        p.reference.wd1,
        p.limits.tau1_max,
        p.limits.tau2_max,
    ];
    assert_eq!(instance.set_reals(&vrs, &values), Status::Ok);
    assert_eq!(
        instance.set_integers(&[vr(Var::Controller)], &[controller as i32]),
        Status::Ok
    );
}

#[test]
fn every_scenario_and_controller_matches_the_model_bit_for_bit() {
    let host = Harness::default();
    for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
        for controller in [
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
            ControllerKind::ModelBased,
        ] {
            let instance = host.instantiate("run");
            set_scenario(&instance, scenario, controller);
            instance.initialize(Some(80.0));
            assert_eq!(instance.do_step(0.0, 80.0), Status::Ok);
            let params = Params {
                controller,
                ..Params::scenario(scenario)
            };
            assert_eq!(
                metrics(&instance),
                model_metrics(params),
                "{scenario:?} {controller:?}"
            );
        }
    }
}

#[test]
fn communication_grid_does_not_change_the_result() {
    let host = Harness::default();
    let reference = {
        let instance = host.instantiate("one-step");
        instance.initialize(None);
        assert_eq!(instance.do_step(0.0, 80.0), Status::Ok);
        metrics(&instance)
    };
    for h in [0.01f64, 0.05, 0.1, 0.25, 0.037] {
        let instance = host.instantiate("grid");
        instance.initialize(Some(80.0));
        let n = (80.0 / h).floor() as usize;
        for i in 0..n {
            assert_eq!(instance.do_step(i as f64 * h, h), Status::Ok);
        }
        let t = n as f64 * h;
        if t < 80.0 - 1e-9 {
            assert_eq!(instance.do_step(t, 80.0 - t), Status::Ok);
        }
        assert_eq!(metrics(&instance), reference, "communication step {h}");
    }
}

/// The states a test can put an instance in, and how.
#[derive(Clone, Copy, Debug)]
enum Reached {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
}

fn reach<'h>(host: &'h Harness, state: Reached) -> Instance<'h> {
    let instance = host.instantiate("matrix");
    match state {
        Reached::Instantiated => {}
        Reached::InitializationMode => {
            instance.setup_experiment(0.0, Some(80.0));
            instance.enter_initialization_mode();
        }
        Reached::StepComplete => instance.initialize(Some(80.0)),
        Reached::StepFailed => {
            instance.set_integers(
                &[vr(Var::Controller)],
                &[ControllerKind::Backstepping as i32],
            );
            instance.set_reals(&[vr(Var::C1)], &[1e9]);
            instance.initialize(Some(80.0));
            assert_eq!(instance.do_step(0.0, 80.0), Status::Discard);
        }
        Reached::Terminated => {
            instance.initialize(Some(80.0));
            assert_eq!(instance.terminate(), Status::Ok);
        }
        Reached::Error => {
            instance.initialize(Some(80.0));
            assert_eq!(instance.do_step(5.0, 1.0), Status::Error);
        }
    }
    instance
}

#[test]
fn call_sequence_matrix() {
    use Reached::*;
    use Status::{Discard as D, Error as E, Ok as K};
    type Call = fn(&Instance) -> Status;
    let calls: [(&str, Call, [Status; 6]); 18] = [
        // states:               Instantiated, InitMode, StepComplete, StepFailed, Terminated, Error
        (
            "fmi2SetupExperiment",
            |i| i.setup_experiment(0.0, None),
            [K, E, E, E, E, E],
        ),
        (
            "fmi2EnterInitializationMode",
            |i| i.enter_initialization_mode(),
            [K, E, E, E, E, E],
        ),
        (
            "fmi2ExitInitializationMode",
            |i| i.exit_initialization_mode(),
            [E, K, E, E, E, E],
        ),
        ("fmi2DoStep", |i| i.do_step(0.0, 0.01), [E, E, K, E, E, E]),
        ("fmi2Terminate", |i| i.terminate(), [E, E, K, K, E, E]),
        ("fmi2Reset", |i| i.reset(), [K, K, K, K, K, K]),
        (
            "fmi2GetReal(output)",
            |i| i.get_reals(&[vr(Var::X)]).0,
            [E, K, K, K, K, K],
        ),
        (
            "fmi2GetReal(parameter)",
            |i| i.get_reals(&[vr(Var::K1)]).0,
            [E, K, K, K, K, K],
        ),
        (
            "fmi2SetReal(parameter)",
            |i| i.set_reals(&[vr(Var::K1)], &[3.0]),
            [K, K, E, E, E, E],
        ),
        (
            "fmi2SetReal(input)",
            |i| i.set_reals(&[vr(Var::InputVd)], &[0.3]),
            [K, K, K, E, E, E],
        ),
        (
            "fmi2GetString(parameter)",
            |i| i.get_texts(&[vr(Var::ReferenceTable)]).0,
            [E, K, K, K, K, K],
        ),
        (
            "fmi2SetString(parameter)",
            |i| i.set_texts(&[vr(Var::ReferenceTable)], &["0 0.2 0.1\n80 0.2 0.1"]),
            [K, K, E, E, E, E],
        ),
        (
            "fmi2GetFMUstate",
            |i| i.get_state(None).0,
            [K, K, K, K, K, K],
        ),
        (
            "fmi2GetBooleanStatus",
            |i| i.boolean_status(3).0,
            [E, E, K, K, K, E],
        ),
        (
            "fmi2GetRealStatus(fmi2LastSuccessfulTime)",
            |i| i.real_status(2).0,
            [E, E, K, K, K, E],
        ),
        // A status the slave cannot provide is fmi2Discard (FMI 2.0 §4.2.3), where the
        // status functions are allowed at all.
        (
            "fmi2GetStatus(fmi2DoStepStatus)",
            |i| i.get_status(0),
            [E, E, D, D, D, E],
        ),
        (
            "fmi2GetRealStatus(fmi2Terminated)",
            |i| i.real_status(3).0,
            [E, E, D, D, D, E],
        ),
        (
            "fmi2FreeFMUstate(NULL)",
            |i| i.free_state_null_pointer(),
            [K, K, K, K, K, K],
        ),
    ];
    let host = Harness::default();
    for (name, call, expected) in calls {
        for (state, want) in [
            Instantiated,
            InitializationMode,
            StepComplete,
            StepFailed,
            Terminated,
            Error,
        ]
        .into_iter()
        .zip(expected)
        {
            let instance = reach(&host, state);
            assert_eq!(call(&instance), want, "{name} in {state:?}");
        }
    }
    // A forbidden call names the function and the state.
    let instance = reach(&host, InitializationMode);
    host.clear();
    assert_eq!(instance.do_step(0.0, 1.0), Status::Error);
    assert!(
        host.logged(&["fmi2DoStep", "not allowed", "InitializationMode"]),
        "{:?}",
        host.records()
    );
}

#[test]
fn after_an_error_only_reset_free_get_and_set_state_work() {
    let host = Harness::default();
    let instance = reach(&host, Reached::StepComplete);
    let (_, saved) = instance.get_state(None);
    assert_eq!(instance.do_step(3.0, 1.0), Status::Error);
    assert_eq!(instance.do_step(0.0, 1.0), Status::Error, "Error is sticky");
    assert_eq!(instance.set_state(saved.unwrap()), Status::Ok);
    assert_eq!(
        instance.do_step(0.0, 1.0),
        Status::Ok,
        "a saved state restores a usable instance"
    );
}

#[test]
fn instantiation_is_checked() {
    let host = Harness::default();
    assert!(host
        .instantiate_with(Some("x"), CO_SIMULATION, Some("{wrong}"), true, false)
        .is_none());
    assert!(host.logged(&["fmuGUID", "{wrong}", wmr_tracking::GUID]));
    assert!(host
        .instantiate_with(
            Some("x"),
            MODEL_EXCHANGE,
            Some(wmr_tracking::guid(wmr_tracking::variables::Fmu::Controller)),
            true,
            false
        )
        .is_none());
    assert!(host.logged(&["fmuType = 0", "Co-Simulation only"]));
    assert!(host
        .instantiate_with(None, CO_SIMULATION, Some(wmr_tracking::GUID), true, false)
        .is_none());
    assert!(host.logged(&["instanceName"]));
    assert!(host
        .instantiate_with(Some("x"), CO_SIMULATION, None, true, false)
        .is_none());
    assert!(host
        .instantiate_with(
            Some("x"),
            CO_SIMULATION,
            Some(wmr_tracking::GUID),
            false,
            false
        )
        .is_none());
    assert!(null_component_statuses()
        .iter()
        .all(|s| *s == Status::Error));
    let silent = Harness::new(false);
    let instance = silent
        .instantiate_with(
            Some("no logger"),
            CO_SIMULATION,
            Some(wmr_tracking::GUID),
            true,
            true,
        )
        .unwrap();
    assert_eq!(
        instance.do_step(0.0, 1.0),
        Status::Error,
        "errors without a logger do not crash"
    );
}

fn rejected(host: &Harness, status: Status, parts: &[&str]) {
    assert_eq!(status, Status::Error, "expected an error naming {parts:?}");
    assert!(
        host.logged(parts),
        "no message with {parts:?} in {:#?}",
        host.records()
    );
}

#[test]
fn bad_input_is_an_error_that_names_it() {
    let host = Harness::default();
    let i = host.instantiate("bad");
    let s = i.set_real_raw(None, 2, None);
    rejected(&host, s, &["vr is NULL", "length is 2"]);

    let i = host.instantiate("bad");
    rejected(
        &host,
        i.set_reals(&[9999], &[1.0]),
        &["value reference 9999"],
    );

    let i = host.instantiate("bad");
    rejected(
        &host,
        i.set_reals(&[vr(Var::Controller)], &[1.0]),
        &["controller", "Enumeration", "not a Real"],
    );

    let i = host.instantiate("bad");
    rejected(
        &host,
        i.set_reals(&[vr(Var::K1)], &[f64::NAN]),
        &["gains.k1 = NaN", "not finite"],
    );

    let i = host.instantiate("bad");
    rejected(
        &host,
        i.set_integers(&[vr(Var::Controller)], &[7]),
        &["controller = 7", "ControllerKind"],
    );

    let i = host.instantiate("bad");
    rejected(
        &host,
        i.set_reals(&[vr(Var::X)], &[1.0]),
        &["(x)", "output"],
    );

    let i = host.instantiate("bad");
    i.initialize(Some(80.0));
    rejected(
        &host,
        i.set_reals(&[vr(Var::K2)], &[3.0]),
        &["gains.k2", "fixed parameter", "after initialisation"],
    );

    let i = host.instantiate("bad");
    assert_eq!(
        i.set_reals(&[vr(Var::VCm2)], &[1.6]),
        Status::Ok,
        "checked when initialisation ends"
    );
    i.setup_experiment(0.0, Some(80.0));
    i.enter_initialization_mode();
    rejected(
        &host,
        i.exit_initialization_mode(),
        &["limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5"],
    );

    for (var, value, rule) in [
        (Var::K2, 0.5, "gains.k2 = 0.5 must be >= 1"),
        (Var::Mass, -1.0, "robot.m = -1 must be positive"),
        (Var::StepSize, 0.0, "step_size = 0 must be positive"),
        (
            Var::SettlingBand,
            1.5,
            "settling_band = 1.5 must be in (0, 1)",
        ),
        (Var::P1, 90.0, "0 < p/q <= 1"),
    ] {
        let i = host.instantiate("bad");
        assert_eq!(i.set_reals(&[vr(var)], &[value]), Status::Ok);
        i.setup_experiment(0.0, None);
        i.enter_initialization_mode();
        rejected(&host, i.exit_initialization_mode(), &[rule]);
    }

    // Every broken rule at once, in declaration order.
    let i = host.instantiate("bad");
    let bad = [vr(Var::Mass), vr(Var::VCm2), vr(Var::SettlingBand)];
    assert_eq!(i.set_reals(&bad, &[-1.0, 1.6, 1.5]), Status::Ok);
    i.setup_experiment(0.0, None);
    i.enter_initialization_mode();
    rejected(
        &host,
        i.exit_initialization_mode(),
        &[
            "invalid parameters: robot.m = -1 must be positive; settling_band = 1.5 must be in \
           (0, 1); limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5",
        ],
    );

    let i = host.instantiate("bad");
    i.initialize(Some(10.0));
    rejected(
        &host,
        i.do_step(1.0, 1.0),
        &["currentCommunicationPoint = 1", "current time 0"],
    );
    let i = host.instantiate("bad");
    i.initialize(Some(10.0));
    rejected(&host, i.do_step(0.0, -1.0), &["communicationStepSize = -1"]);
    let i = host.instantiate("bad");
    i.initialize(Some(10.0));
    rejected(&host, i.do_step(0.0, 11.0), &["beyond stopTime = 10"]);
    let i = host.instantiate("bad");
    rejected(
        &host,
        i.setup_experiment(5.0, Some(1.0)),
        &["stopTime = 1", "startTime = 5"],
    );
    let i = host.instantiate("bad");
    rejected(
        &host,
        i.set_debug_logging(true, &["logBogus"]),
        &["logBogus", "not declared"],
    );

    let i = host.instantiate("bad");
    i.initialize(None);
    rejected(&host, i.get_strings(&[vr(Var::X)]), &["not a String"]);
    let i = host.instantiate("bad");
    i.initialize(None);
    rejected(
        &host,
        i.directional_derivative(),
        &["providesDirectionalDerivative"],
    );
    let i = host.instantiate("bad");
    rejected(&host, i.set_input_derivatives(), &["canInterpolateInputs"]);
    let i = host.instantiate("bad");
    i.initialize(None);
    rejected(&host, i.cancel_step(), &["fmi2CancelStep", "not allowed"]);
    let i = host.instantiate("bad");
    i.initialize(None);
    rejected(
        &host,
        i.real_status(9).0,
        &["s = 9", "not an fmi2StatusKind"],
    );
    let i = host.instantiate("bad");
    rejected(&host, i.set_time(1.0), &["fmi2SetTime", "Model Exchange"]);
}

#[test]
fn a_set_is_all_or_nothing() {
    let host = Harness::default();
    let i = host.instantiate("atomic");
    assert_eq!(
        i.set_reals(&[vr(Var::K1), vr(Var::K3)], &[4.0, f64::INFINITY]),
        Status::Error
    );
    assert_eq!(i.reset(), Status::Ok);
    i.setup_experiment(0.0, None);
    i.enter_initialization_mode();
    assert_eq!(
        i.real(vr(Var::K1)),
        2.0,
        "the valid first value was not applied either"
    );
}

#[test]
fn start_values_match_the_table_and_reset_restores_them() {
    let host = Harness::default();
    let i = host.instantiate("reset");
    let check = |i: &Instance| {
        for v in VARIABLES
            .iter()
            .filter(|v| !matches!(v.causality, Causality::Output | Causality::Local))
        {
            match v.kind {
                Kind::Real {
                    start: Some(start), ..
                } => assert_eq!(i.real(v.value_reference()), start, "{}", v.name),
                Kind::Enumeration { start, .. } => assert_eq!(
                    i.get_integers(&[v.value_reference()]),
                    (Status::Ok, vec![start]),
                    "{}",
                    v.name
                ),
                Kind::Boolean { start: Some(start) } => assert_eq!(
                    i.get_booleans(&[v.value_reference()]),
                    (Status::Ok, vec![start])
                ),
                Kind::String { start } => assert_eq!(
                    i.get_texts(&[v.value_reference()]),
                    (Status::Ok, vec![start.to_owned()])
                ),
                _ => panic!("{} has no start value", v.name),
            }
        }
    };
    i.setup_experiment(0.0, Some(80.0));
    i.enter_initialization_mode();
    check(&i);
    let fresh = {
        i.exit_initialization_mode();
        i.do_step(0.0, 80.0);
        metrics(&i)
    };
    assert_eq!(i.reset(), Status::Ok);
    set_scenario(&i, Scenario::Spiral, ControllerKind::SlidingMode);
    assert_eq!(
        i.set_booleans(&[vr(Var::ActuatorSaturation)], &[true]),
        Status::Ok
    );
    i.initialize(Some(80.0));
    assert_eq!(i.do_step(0.0, 33.0), Status::Ok);
    assert_eq!(i.reset(), Status::Ok);
    i.setup_experiment(0.0, Some(80.0));
    i.enter_initialization_mode();
    check(&i);
    i.exit_initialization_mode();
    assert_eq!(i.do_step(0.0, 80.0), Status::Ok);
    assert_eq!(metrics(&i), fresh);
}

#[test]
fn saved_states_reproduce_the_run_bit_for_bit() {
    let host = Harness::default();
    let i = host.instantiate("states");
    set_scenario(&i, Scenario::Spiral, ControllerKind::ModelBased);
    i.initialize(Some(80.0));
    assert_eq!(i.do_step(0.0, 20.0), Status::Ok);
    let (status, saved) = i.get_state(None);
    assert_eq!(status, Status::Ok);
    let saved = saved.unwrap();
    let (status, bytes) = i.serialize(saved);
    assert_eq!(status, Status::Ok);
    assert_eq!(i.do_step(20.0, 60.0), Status::Ok);
    let uninterrupted = metrics(&i);

    assert_eq!(i.set_state(saved), Status::Ok);
    assert_eq!(i.do_step(20.0, 60.0), Status::Ok);
    assert_eq!(metrics(&i), uninterrupted);

    // Into another instance, through bytes.
    let other = host.instantiate("other");
    let (status, restored) = other.deserialize(&bytes);
    assert_eq!(status, Status::Ok);
    assert_eq!(other.set_state(restored.unwrap()), Status::Ok);
    assert_eq!(other.do_step(20.0, 60.0), Status::Ok);
    assert_eq!(metrics(&other), uninterrupted);

    // Updating a state in place keeps its handle.
    let (status, same) = i.get_state(Some(saved));
    assert_eq!((status, same), (Status::Ok, Some(saved)));
    assert_eq!(i.free_state(saved), Status::Ok);
    assert_eq!(
        i.set_state(saved),
        Status::Error,
        "a freed state is rejected"
    );
}

#[test]
fn corrupt_serialized_states_are_rejected() {
    let host = Harness::default();
    let i = host.instantiate("corrupt");
    i.initialize(None);
    i.do_step(0.0, 5.0);
    let (_, state) = i.get_state(None);
    let (_, bytes) = i.serialize(state.unwrap());
    let mut too_small = vec![0u8; bytes.len() - 1];
    assert_eq!(
        i.serialize_into(state.unwrap(), &mut too_small),
        Status::Error
    );
    let mut cases: Vec<(&str, Vec<u8>)> = vec![
        ("empty", Vec::new()),
        ("truncated", bytes[..bytes.len() - 3].to_vec()),
        ("header only", bytes[..50].to_vec()),
        ("oversized", [bytes.clone(), vec![0; 8]].concat()),
    ];
    for position in [0, 5, 10, 47, 60, bytes.len() / 2, bytes.len() - 1] {
        let mut flipped = bytes.clone();
        flipped[position] ^= 0x10;
        cases.push(("flipped", flipped));
    }
    for (what, case) in cases {
        let fresh = host.instantiate("target");
        assert_eq!(fresh.deserialize(&case).0, Status::Error, "{what}");
    }
    assert!(host.logged(&["serialized FMU state is invalid"]));
}

#[test]
fn divergence_is_a_discard_with_terminated_and_last_time() {
    let host = Harness::default();
    let i = reach(&host, Reached::StepFailed);
    assert_eq!(i.boolean_status(3), (Status::Ok, true));
    let (status, last) = i.real_status(2);
    assert_eq!(status, Status::Ok);
    assert!(last < 80.0);
    assert!(host.logged(&["diverged"]));
    let (status, values) = i.get_reals(&METRICS.map(vr));
    assert_eq!(status, Status::Ok);
    assert!(values.iter().all(|v| v.is_finite()), "{values:?}");
    assert_eq!(i.terminate(), Status::Ok);
}

#[test]
fn reference_inputs_reproduce_the_internal_profile() {
    let host = Harness::default();
    let internal = {
        let i = host.instantiate("internal");
        set_scenario(&i, Scenario::Spiral, ControllerKind::ModelBased);
        i.initialize(Some(80.0));
        i.do_step(0.0, 80.0);
        metrics(&i)
    };
    let i = host.instantiate("inputs");
    set_scenario(&i, Scenario::Spiral, ControllerKind::ModelBased);
    assert_eq!(
        i.set_integers(&[vr(Var::ReferenceSource)], &[2]),
        Status::Ok
    );
    let inputs = [Var::InputVd, Var::InputWd, Var::InputVdDot, Var::InputWdDot].map(vr);
    let feed = |t: f64| [0.2 + 0.001 * t, 0.1 + 0.008 * t, 0.001, 0.008];
    assert_eq!(i.set_reals(&inputs, &feed(0.0)), Status::Ok);
    i.initialize(Some(80.0));
    for j in 0..8000 {
        let t = j as f64 * 0.01;
        assert_eq!(i.set_reals(&inputs, &feed(t)), Status::Ok);
        assert_eq!(i.do_step(t, 0.01), Status::Ok);
    }
    let fed = metrics(&i);
    for (a, b) in fed.iter().zip(&internal) {
        assert!(
            (a - b).abs() <= 1e-9 * b.abs().max(1.0),
            "{fed:?} vs {internal:?}"
        );
    }
}

#[test]
fn messages_reach_a_printf_logger_intact() {
    let host = Harness::default();
    let name = "robot %s %n %d 100% ünïcødé";
    let i = host.instantiate(name);
    host.clear();
    assert_eq!(i.set_debug_logging(true, &["50%s ünï"]), Status::Error);
    let records = host.records();
    let record = records.last().expect("the error was logged");
    assert_eq!(record.instance, name);
    assert_eq!(record.category, "logStatusError");
    assert_eq!(record.status, 3);
    assert!(record.message.contains("'50%s ünï'"), "{}", record.message);
}

#[test]
fn debug_logging_is_honoured() {
    let host = Harness::default();
    let i = host
        .instantiate_with(
            Some("quiet"),
            CO_SIMULATION,
            Some(wmr_tracking::GUID),
            true,
            false,
        )
        .unwrap();
    host.clear();
    i.initialize(None);
    assert!(
        host.records().is_empty(),
        "no debug messages with logging off"
    );
    assert_eq!(i.set_debug_logging(true, &["logCalls"]), Status::Ok);
    i.do_step(0.0, 1.0);
    assert!(host
        .records()
        .iter()
        .any(|r| r.category == "logCalls" && r.message == "fmi2DoStep"));
    assert_eq!(i.set_debug_logging(false, &[]), Status::Ok);
    host.clear();
    i.do_step(5.0, 1.0);
    assert!(
        host.records().is_empty(),
        "everything off, errors included, when the host asks"
    );
    let _ = vr_of("gains.k1");
}

#[test]
fn every_variable_reads_with_the_getter_of_its_type() {
    let host = Harness::default();
    let i = host.instantiate("all");
    i.initialize(Some(80.0));
    assert_eq!(i.do_step(0.0, 10.0), Status::Ok);
    for v in VARIABLES {
        let vr = v.value_reference();
        let status = match v.kind {
            Kind::Real { .. } => {
                let (status, value) = i.get_reals(&[vr]);
                assert!(value[0].is_finite(), "{}", v.name);
                status
            }
            Kind::Integer { .. } | Kind::Enumeration { .. } => i.get_integers(&[vr]).0,
            Kind::Boolean { .. } => i.get_booleans(&[vr]).0,
            Kind::String { .. } => i.get_texts(&[vr]).0,
        };
        assert_eq!(status, Status::Ok, "{}", v.name);
    }
}

#[test]
fn freeing_a_null_state_pointer_or_a_null_state_is_ignored() {
    use Reached::*;
    let host = Harness::default();
    for state in [
        Instantiated,
        InitializationMode,
        StepComplete,
        StepFailed,
        Terminated,
        Error,
    ] {
        let i = reach(&host, state);
        host.clear();
        assert_eq!(
            i.free_state_null_pointer(),
            Status::Ok,
            "NULL FMUstate* in {state:?}"
        );
        assert_eq!(
            i.free_state(State(0)),
            Status::Ok,
            "NULL FMUstate in {state:?}"
        );
        assert!(host.records().is_empty(), "{:?}", host.records());
        // Unaffected: the call that comes next behaves as it would have without them.
        let next = match state {
            Instantiated => i.setup_experiment(0.0, Some(80.0)),
            InitializationMode => i.exit_initialization_mode(),
            StepComplete => i.do_step(0.0, 1.0),
            StepFailed | Terminated => i.real_status(2).0,
            Error => i.do_step(0.0, 1.0),
        };
        let want = if matches!(state, Error) {
            Status::Error
        } else {
            Status::Ok
        };
        assert_eq!(next, want, "the call after them in {state:?}");
    }
    // An own state is still freed (and its handle then unknown).
    let i = reach(&host, StepComplete);
    let (_, saved) = i.get_state(None);
    assert_eq!(i.free_state_null_pointer(), Status::Ok);
    assert_eq!(
        i.set_state(saved.unwrap()),
        Status::Ok,
        "the NULL free freed nothing"
    );
    assert_eq!(i.free_state(saved.unwrap()), Status::Ok);
    assert_eq!(i.set_state(saved.unwrap()), Status::Error);
}

#[test]
fn statuses_this_fmu_cannot_provide_are_discards_and_the_instance_stays_usable() {
    let host = Harness::default();
    let i = host.instantiate("status");
    i.initialize(Some(80.0));
    type Query = fn(&Instance, i32) -> Status;
    let queries: [(&str, Query, &[i32]); 5] = [
        ("fmi2GetStatus", |i, k| i.get_status(k), &[0, 1, 2, 3]),
        (
            "fmi2GetIntegerStatus",
            |i, k| i.integer_status(k),
            &[0, 1, 2, 3],
        ),
        (
            "fmi2GetStringStatus",
            |i, k| i.string_status(k),
            &[0, 1, 2, 3],
        ),
        ("fmi2GetRealStatus", |i, k| i.real_status(k).0, &[0, 1, 3]),
        (
            "fmi2GetBooleanStatus",
            |i, k| i.boolean_status(k).0,
            &[0, 1, 2],
        ),
    ];
    let names = [
        "fmi2DoStepStatus",
        "fmi2PendingStatus",
        "fmi2LastSuccessfulTime",
        "fmi2Terminated",
    ];
    let mut t = 0.0;
    for (function, query, kinds) in queries {
        for &kind in kinds {
            host.clear();
            assert_eq!(query(&i, kind), Status::Discard, "{function}({kind})");
            let records = host.records();
            assert!(
                records.iter().any(|r| r.status == 2
                    && r.category == "logStatusDiscard"
                    && r.message.starts_with(function)
                    && r.message.contains(names[kind as usize])),
                "{function}({kind}): {records:?}"
            );
            if kind <= 1 {
                assert!(
                    host.logged(&["no asynchronous fmi2DoStep is pending"]),
                    "{records:?}"
                );
            }
            // Still usable: it steps, and the supported kinds still answer.
            assert_eq!(
                i.do_step(t, 0.5),
                Status::Ok,
                "a step after {function}({kind})"
            );
            t += 0.5;
            assert_eq!(i.real_status(2), (Status::Ok, t));
            assert_eq!(i.boolean_status(3), (Status::Ok, false));
        }
    }
    // A Discard in StepFailed leaves it there: fmi2Terminate is still allowed.
    let failed = reach(&host, Reached::StepFailed);
    assert_eq!(failed.get_status(0), Status::Discard);
    assert_eq!(failed.boolean_status(3), (Status::Ok, true));
    assert_eq!(failed.terminate(), Status::Ok);
    // A value that is no fmi2StatusKind, or a NULL out-pointer, is bad input: fmi2Error.
    for kind in [-1, 4, 77] {
        let i = reach(&host, Reached::StepComplete);
        rejected(
            &host,
            i.get_status(kind),
            &[&format!("s = {kind}"), "not an fmi2StatusKind"],
        );
        assert_eq!(i.do_step(0.0, 1.0), Status::Error, "now in state Error");
    }
    let i = reach(&host, Reached::StepComplete);
    rejected(
        &host,
        i.get_status_null(0),
        &["fmi2GetStatus", "value is NULL"],
    );
}

/// Rust's Debug formatting: what a host must never see in a message.
const DEBUG_ARTEFACTS: [&str; 6] = ["Some(", "None", "\"", "Unknown(", "Ok(", "Err("];

#[test]
fn messages_of_bad_calls_carry_no_debug_formatting() {
    let host = Harness::default();
    // Rejected instantiations.
    assert!(host
        .instantiate_with(Some("x"), CO_SIMULATION, Some("{wrong}"), true, true)
        .is_none());
    assert!(host
        .instantiate_with(Some("x"), CO_SIMULATION, None, true, true)
        .is_none());
    assert!(host
        .instantiate_with(None, CO_SIMULATION, Some(wmr_tracking::GUID), true, true)
        .is_none());
    assert!(host
        .instantiate_with(
            Some("x"),
            MODEL_EXCHANGE,
            Some(wmr_tracking::guid(wmr_tracking::variables::Fmu::Controller)),
            true,
            true
        )
        .is_none());
    assert!(host.logged(&["fmuGUID NULL does not match"]));
    assert!(host.logged(&["fmuGUID '{wrong}' does not match"]));
    type Bad = fn(&Instance) -> Status;
    let bad: &[(&str, Bad)] = &[
        ("unknown vr", |i| i.set_reals(&[9999], &[1.0])),
        ("NaN", |i| i.set_reals(&[vr(Var::K1)], &[f64::NAN])),
        ("wrong type", |i| {
            i.set_reals(&[vr(Var::Controller)], &[1.0])
        }),
        ("bad item", |i| i.set_integers(&[vr(Var::Controller)], &[7])),
        ("output", |i| i.set_booleans(&[vr(Var::Settled)], &[true])),
        ("NULL array", |i| i.set_real_raw(None, 2, None)),
        ("strings", |i| i.set_strings(&[vr(Var::X)])),
        ("bad category", |i| i.set_debug_logging(true, &["logBogus"])),
        ("bad setup", |i| i.setup_experiment(5.0, Some(1.0))),
        ("bad parameter", |i| {
            i.set_reals(&[vr(Var::VCm2)], &[1.6]);
            i.setup_experiment(0.0, None);
            i.enter_initialization_mode();
            i.exit_initialization_mode()
        }),
        ("forbidden", |i| i.do_step(0.0, 1.0)),
        ("bad step", |i| {
            i.initialize(Some(10.0));
            i.do_step(3.0, -1.0)
        }),
        ("unknown kind", |i| {
            i.initialize(None);
            i.get_status(9)
        }),
        ("unavailable kinds", |i| {
            i.initialize(None);
            [i.get_status(0), i.integer_status(2), i.string_status(1)]
                .into_iter()
                .chain([i.real_status(3).0, i.boolean_status(2).0])
                .max()
                .unwrap()
        }),
        ("foreign state", |i| i.set_state(State(8))),
        ("free foreign state", |i| i.free_state(State(8))),
        ("corrupt bytes", |i| i.deserialize(&[1, 2, 3]).0),
        ("small buffer", |i| {
            let (_, s) = i.get_state(None);
            i.serialize_into(s.unwrap(), &mut [0; 3])
        }),
        ("capability", |i| i.directional_derivative()),
        ("model exchange", |i| i.set_time(1.0)),
        ("diverged", |i| {
            i.set_integers(
                &[vr(Var::Controller)],
                &[ControllerKind::Backstepping as i32],
            );
            i.set_reals(&[vr(Var::C1)], &[1e9]);
            i.initialize(Some(80.0));
            i.do_step(0.0, 80.0)
        }),
    ];
    for (what, call) in bad {
        let i = host
            .instantiate_with(
                Some("debug"),
                CO_SIMULATION,
                Some(wmr_tracking::GUID),
                true,
                true,
            )
            .unwrap();
        assert_eq!(i.set_debug_logging(true, &[]), Status::Ok);
        assert!(call(&i) >= Status::Discard, "{what} is a bad call");
    }
    let records = host.records();
    assert!(
        records.len() > bad.len(),
        "every bad call was logged: {records:?}"
    );
    for record in &records {
        for artefact in DEBUG_ARTEFACTS {
            assert!(
                !record.message.contains(artefact),
                "{artefact} in a message: {}",
                record.message
            );
        }
    }
}

#[test]
fn a_logger_calling_back_into_its_instance_is_refused_without_aliasing() {
    // The same run with a well-behaved logger, for comparison.
    let plain = Harness::default();
    let reference = {
        let i = plain
            .instantiate_with(
                Some("r"),
                CO_SIMULATION,
                Some(wmr_tracking::GUID),
                true,
                true,
            )
            .unwrap();
        i.initialize(Some(80.0));
        for j in 0..4 {
            assert_eq!(i.do_step(f64::from(j), 1.0), Status::Ok);
        }
        metrics(&i)
    };
    for what in [
        Reentry::GetReal,
        Reentry::SetReal,
        Reentry::DoStep,
        Reentry::Reset,
        Reentry::GetFmuState,
        Reentry::FreeInstance,
    ] {
        let host = Harness::reentrant();
        let i = host
            .instantiate_with(
                Some("r"),
                CO_SIMULATION,
                Some(wmr_tracking::GUID),
                true,
                true,
            )
            .unwrap();
        // Every call logs (logCalls, logEvents), so every call makes the logger call back.
        host.call_back(&i, Some(what));
        i.initialize(Some(80.0));
        for j in 0..4 {
            assert_eq!(i.do_step(f64::from(j), 1.0), Status::Ok, "{what:?}");
        }
        let reentries = host.reentries();
        assert!(reentries.len() >= 8, "{what:?}: {reentries:?}");
        let refused = if what == Reentry::FreeInstance {
            Status::Ok // void: refused, and the instance below is still alive
        } else {
            Status::Error
        };
        assert!(
            reentries.iter().all(|(_, s)| *s == refused),
            "{what:?}: {reentries:?}"
        );
        // One level of refusal message, whose own call-back is refused silently.
        assert_eq!(host.max_reentry_depth(), 2, "{what:?}");
        let refusals = host
            .records()
            .iter()
            .filter(|r| {
                r.message
                    .contains("refused, another call on this instance is in progress")
            })
            .count();
        assert!(refusals >= 4, "{what:?}: {:?}", host.records());
        assert!(host.records().iter().all(|r| r.instance == "r"));
        // Nothing changed behind the calls in progress: the run is the plain one.
        host.call_back(&i, None);
        assert_eq!(metrics(&i), reference, "{what:?}");
        assert_eq!(i.do_step(4.0, 1.0), Status::Ok, "{what:?}: still usable");
        // A refused call from inside an error message does not change the error either.
        host.call_back(&i, Some(what));
        assert_eq!(i.do_step(0.0, 1.0), Status::Error);
        host.call_back(&i, None);
        assert_eq!(
            i.do_step(5.0, 1.0),
            Status::Error,
            "{what:?}: in state Error"
        );
        assert_eq!(i.reset(), Status::Ok, "{what:?}");
    }
}

/// Sets the table `text` as the reference (reference.source = table).
fn set_table(instance: &Instance, text: &str) {
    assert_eq!(
        instance.set_texts(&[vr(Var::ReferenceTable)], &[text]),
        Status::Ok
    );
    assert_eq!(
        instance.set_integers(&[vr(Var::ReferenceSource)], &[3]),
        Status::Ok
    );
}

#[test]
fn a_table_run_reproduces_the_ramp_and_restores_bit_for_bit() {
    let host = Harness::default();
    let params = Params::scenario(Scenario::Spiral);
    let ramp = model_metrics(params);
    let i = host.instantiate("table");
    set_scenario(&i, Scenario::Spiral, ControllerKind::ModelBased);
    let text = wmr_fmi_harness::ramp_table(&params, 80.0, 0.5, false);
    set_table(&i, &text);
    i.initialize(Some(80.0));
    assert!(i.get_texts(&[vr(Var::ReferenceTable)]) == (Status::Ok, vec![text.clone()]));
    assert_eq!(i.do_step(0.0, 20.0), Status::Ok);
    let (_, saved) = i.get_state(None);
    let (_, bytes) = i.serialize(saved.unwrap());
    assert_eq!(i.do_step(20.0, 60.0), Status::Ok);
    let whole = metrics(&i);
    for (a, b) in whole.iter().zip(&ramp) {
        assert!((a - b).abs() <= 1e-12 * b.abs(), "{whole:?} vs {ramp:?}");
    }
    assert_eq!(i.set_state(saved.unwrap()), Status::Ok);
    assert_eq!(i.do_step(20.0, 60.0), Status::Ok);
    assert_eq!(metrics(&i), whole);
    let other = host.instantiate("other");
    let (status, restored) = other.deserialize(&bytes);
    assert_eq!(status, Status::Ok);
    assert_eq!(other.set_state(restored.unwrap()), Status::Ok);
    assert!(other.get_texts(&[vr(Var::ReferenceTable)]) == (Status::Ok, vec![text]));
    assert_eq!(other.do_step(20.0, 60.0), Status::Ok);
    assert_eq!(metrics(&other), whole);
}

#[test]
fn bad_tables_are_errors_that_name_the_row_and_the_rule() {
    let host = Harness::default();
    let exit_with = |text: &str, stop: Option<f64>, parts: &[&str]| {
        let i = host.instantiate("bad table");
        set_table(&i, text);
        i.setup_experiment(0.0, stop);
        i.enter_initialization_mode();
        host.clear();
        rejected(&host, i.exit_initialization_mode(), parts);
    };
    exit_with(
        "",
        Some(1.0),
        &["reference.source = 3 (table) needs reference.table, which is empty"],
    );
    exit_with(
        "0 0.2 0.1\n",
        Some(1.0),
        &["reference.table has 1 row; it needs at least two"],
    );
    exit_with(
        "t vd wd\n0 0.2 0.1\n2 0.2 0.1\n1 0.2 0.1\n",
        Some(1.0),
        &["reference.table line 4: times must increase strictly, but t = 1 follows t = 2"],
    );
    exit_with(
        "0 0.2 0.1\n1 nan 0.1\n",
        Some(1.0),
        &["reference.table line 2: nan is not a finite number"],
    );
    exit_with(
        "0 0.2 0.1 0\n1 0.2 0.1 0\n",
        Some(1.0),
        &["reference.table line 1: 4 columns"],
    );
    exit_with(
        "1 0.2 0.1\n5 0.2 0.1\n",
        Some(8.0),
        &[
            "reference.table starts at t = 1, after startTime = 0 and ends at t = 5, before \
             stopTime = 8",
        ],
    );
    exit_with(
        "0 0.2 0.1\n5 0.2 0.1\n",
        Some(8.0),
        &["reference.table ends at t = 5, before stopTime = 8"],
    );
    // Refused when set, and nothing of a refused set is stored.
    let i = host.instantiate("bad table");
    host.clear();
    let table = vr(Var::ReferenceTable);
    rejected(
        &host,
        i.set_text_bytes(&[table], &[&vec![b' '; 64 << 20 | 1]]),
        &["reference.table is 67108865 bytes long, more than the 67108864 (64 MiB)"],
    );
    let i = host.instantiate("bad table");
    rejected(
        &host,
        i.set_text_bytes(&[table], &[b"0 0.2 \xff"]),
        &["reference.table is not UTF-8 text (an invalid byte at offset 6)"],
    );
    let i = host.instantiate("half set");
    rejected(
        &host,
        i.set_texts(&[table, vr(Var::K1)], &["0 1 1\n1 1 1\n", "2"]),
        &["(gains.k1) is a Real, not a String"],
    );
    assert_eq!(i.reset(), Status::Ok);
    i.setup_experiment(0.0, None);
    i.enter_initialization_mode();
    assert_eq!(i.get_texts(&[table]), (Status::Ok, vec![String::new()]));
}

#[test]
fn a_step_past_the_table_without_a_stop_time_is_a_discard_that_says_so() {
    let host = Harness::default();
    let i = host.instantiate("open end");
    set_table(&i, "0 0.2 0.1\n2 0.3 0.1\n5.005 0.2 0\n");
    i.initialize(None);
    assert_eq!(i.do_step(0.0, 4.0), Status::Ok);
    host.clear();
    assert_eq!(i.do_step(4.0, 2.0), Status::Discard);
    assert!(
        host.logged(&[
            "a step to t = 6 goes past the last sample of reference.table (t = 5.005) and no \
             stopTime was set; the run stops at t = 5",
        ]),
        "{:?}",
        host.records()
    );
    assert_eq!(i.boolean_status(3), (Status::Ok, true));
    let (status, last) = i.real_status(2);
    assert_eq!(status, Status::Ok);
    assert!((last - 5.0).abs() < 1e-9, "{last}");
    assert_eq!(i.terminate(), Status::Ok);
}

#[test]
fn a_state_of_the_format_before_strings_is_refused_by_name() {
    let host = Harness::default();
    let i = host.instantiate("old format");
    i.initialize(Some(10.0));
    let (_, state) = i.get_state(None);
    let (_, mut bytes) = i.serialize(state.unwrap());
    assert_eq!(bytes[4..8], 3u32.to_le_bytes(), "format 3 holds the texts");
    bytes[4..8].copy_from_slice(&2u32.to_le_bytes());
    let fresh = host.instantiate("target");
    host.clear();
    rejected(
        &host,
        fresh.deserialize(&bytes).0,
        &["the serialized FMU state is invalid: format version 2 is not 3"],
    );
}

mod model_exchange {
    use super::*;
    use wmr_tracking::variables::Fmu;

    pub fn open_me(host: &Harness, fmu: Fmu) -> Option<Instance<'_>> {
        host.open_model_exchange(fmu)
    }

    pub fn open_cs(host: &Harness, fmu: Fmu) -> Instance<'_> {
        host.open(fmu)
    }

    wmr_fmi_harness::model_exchange_tests!(
        host: Harness::default(),
        me: open_me,
        cs: open_cs,
        version3: false
    );

    #[test]
    fn the_controller_has_no_model_exchange() {
        let host = Harness::default();
        assert!(host.open_model_exchange(Fmu::Controller).is_none());
        assert!(host.logged(&["fmuType = 0", "WmrController", "Co-Simulation only"]));
        // A Co-Simulation instance refuses the Model Exchange functions, naming them.
        let cs = host.open(Fmu::Plant);
        cs.initialize(Some(1.0));
        host.clear();
        use wmr_fmi_harness::model_exchange::Host;
        assert_eq!(cs.me().enter_continuous_time_mode(), Status::Error);
        assert!(host.logged(&["fmi2EnterContinuousTimeMode", "Model Exchange function"]));
    }
}
