//! The FMI 3.0 C API in-process: the same numbers as FMI 2.0 bit for bit (3 controllers × 3
//! scenarios, every output at every communication point), the split FMUs under a
//! feedthrough master, states that restore bit for bit, FMI 3.0's call-sequence rules, and
//! bad input.

use wmr_fmi_harness::fmi3::{
    absent_types, never_allowed, null_instance_statuses, unsupported_capabilities, version,
    Harness3, Instance3, Instantiation,
};
use wmr_fmi_harness::{vr, vrs, Harness, Instance, Status, Var};
use wmr_tracking::model::{ControllerKind, Params, Scenario};
use wmr_tracking::variables::{table, Causality, Fmu, Kind};

const CONTROLLERS: [ControllerKind; 3] = [
    ControllerKind::Backstepping,
    ControllerKind::SlidingMode,
    ControllerKind::ModelBased,
];
const SCENARIOS: [Scenario; 3] = [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic];
const STEPS: usize = 8000;
const STATE: [Var; 5] = [Var::X, Var::Y, Var::Theta, Var::V, Var::W];
const TORQUES: [Var; 2] = [Var::Tau1, Var::Tau2];

/// `fmu`'s outputs of each type: (Float64, Int32, Boolean) value references.
fn outputs(fmu: Fmu) -> (Vec<u32>, Vec<u32>, Vec<u32>) {
    let mut out = (Vec::new(), Vec::new(), Vec::new());
    for v in table(fmu).filter(|v| v.causality == Causality::Output) {
        match v.kind {
            Kind::Real { .. } => out.0.push(vr(v.var)),
            Kind::Integer { .. } => out.1.push(vr(v.var)),
            Kind::Boolean { .. } => out.2.push(vr(v.var)),
            Kind::Enumeration { .. } | Kind::String { .. } => {
                unreachable!("no enumeration or string is an output")
            }
        }
    }
    out
}

/// The scenario's Float64 parameters `fmu` has.
fn parameters(fmu: Fmu, params: &Params) -> (Vec<u32>, Vec<f64>) {
    table(fmu)
        .filter(|v| v.causality == Causality::Parameter)
        .filter_map(|v| params.real(v.var).map(|x| (vr(v.var), x)))
        .unzip()
}

fn configure2(i: &Instance, fmu: Fmu, params: &Params) {
    assert_eq!(i.setup_experiment(0.0, Some(80.0)), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    let (refs, values) = parameters(fmu, params);
    assert_eq!(i.set_reals(&refs, &values), Status::Ok);
    if fmu != Fmu::Plant {
        let kind = params.controller as i32;
        assert_eq!(i.set_integers(&[vr(Var::Controller)], &[kind]), Status::Ok);
    }
}

fn configure3(i: &Instance3, fmu: Fmu, params: &Params) {
    assert_eq!(
        i.enter_initialization_mode(None, 0.0, Some(80.0)),
        Status::Ok
    );
    let (refs, values) = parameters(fmu, params);
    assert_eq!(i.set_float64(&refs, &values), Status::Ok);
    if fmu != Fmu::Plant {
        let kind = params.controller as i64;
        assert_eq!(i.set_int64(&[vr(Var::Controller)], &[kind]), Status::Ok);
    }
}

/// Every output of an FMI 2.0 instance, as bits.
fn snapshot2(i: &Instance, fmu: Fmu) -> (Vec<u64>, Vec<i32>, Vec<bool>) {
    let (reals, integers, booleans) = outputs(fmu);
    let (s1, r) = i.get_reals(&reals);
    let (s2, n) = i.get_integers(&integers);
    let (s3, b) = i.get_booleans(&booleans);
    assert_eq!([s1, s2, s3], [Status::Ok; 3]);
    (r.iter().map(|x| x.to_bits()).collect(), n, b)
}

/// Every output of an FMI 3.0 instance, as bits.
fn snapshot3(i: &Instance3, fmu: Fmu) -> (Vec<u64>, Vec<i32>, Vec<bool>) {
    let (reals, integers, booleans) = outputs(fmu);
    let (s1, r) = i.get_float64(&reals);
    let (s2, n) = i.get_int32(&integers);
    let (s3, b) = i.get_boolean(&booleans);
    assert_eq!([s1, s2, s3], [Status::Ok; 3]);
    (r.iter().map(|x| x.to_bits()).collect(), n, b)
}

#[test]
fn fmi3_equals_fmi2_bit_for_bit_at_every_communication_point() {
    let (host2, host3) = (Harness::default(), Harness3::default());
    for scenario in SCENARIOS {
        for controller in CONTROLLERS {
            let params = Params {
                controller,
                ..Params::scenario(scenario)
            };
            let two = host2.open(Fmu::Tracking);
            let three = host3.instantiate(Fmu::Tracking);
            configure2(&two, Fmu::Tracking, &params);
            configure3(&three, Fmu::Tracking, &params);
            assert_eq!(two.exit_initialization_mode(), Status::Ok);
            assert_eq!(three.exit_initialization_mode(), Status::Ok);
            for j in 0..STEPS {
                let label = format!("{scenario:?} {controller:?} step {j}");
                assert_eq!(
                    snapshot3(&three, Fmu::Tracking),
                    snapshot2(&two, Fmu::Tracking),
                    "{label}"
                );
                let t = j as f64 * 0.01;
                assert_eq!(two.do_step(t, 0.01), Status::Ok, "{label}");
                let (status, report) = three.do_step(t, 0.01);
                assert_eq!(status, Status::Ok, "{label}");
                assert!(!report.terminate_simulation && !report.event_handling_needed);
                assert!(!report.early_return);
                assert_eq!(report.last_successful_time, t + 0.01, "{label}");
            }
            assert_eq!(
                snapshot3(&three, Fmu::Tracking),
                snapshot2(&two, Fmu::Tracking)
            );
        }
    }
}

#[test]
fn split_fmi3_fmus_under_a_feedthrough_master_equal_the_monolithic_one() {
    let host = Harness3::default();
    // The outputs WmrController shares with WmrTracking.
    let (controller_reals, ..) = outputs(Fmu::Controller);
    for scenario in SCENARIOS {
        for controller in CONTROLLERS {
            let params = Params {
                controller,
                ..Params::scenario(scenario)
            };
            let tracking = host.instantiate(Fmu::Tracking);
            configure3(&tracking, Fmu::Tracking, &params);
            assert_eq!(tracking.exit_initialization_mode(), Status::Ok);
            let c = host.instantiate(Fmu::Controller);
            let p = host.instantiate(Fmu::Plant);
            configure3(&c, Fmu::Controller, &params);
            configure3(&p, Fmu::Plant, &params);
            assert_eq!(p.exit_initialization_mode(), Status::Ok);
            // The controller's torques depend on its inputs at the same instant (its
            // declared feedthrough): the plant's state first, then the torques back.
            let exchange = || {
                let (_, state) = p.get_float64(&vrs(&STATE));
                assert_eq!(c.set_float64(&vrs(&STATE), &state), Status::Ok);
                let (_, torques) = c.get_float64(&vrs(&TORQUES));
                assert_eq!(p.set_float64(&vrs(&TORQUES), &torques), Status::Ok);
            };
            let (_, state) = p.get_float64(&vrs(&STATE));
            assert_eq!(c.set_float64(&vrs(&STATE), &state), Status::Ok);
            assert_eq!(c.exit_initialization_mode(), Status::Ok);
            exchange();
            let bits = |i: &Instance3, refs: &[u32]| -> Vec<u64> {
                let (status, values) = i.get_float64(refs);
                assert_eq!(status, Status::Ok);
                values.iter().map(|x| x.to_bits()).collect()
            };
            for j in 0..STEPS {
                let label = format!("{scenario:?} {controller:?} step {j}");
                assert_eq!(
                    bits(&p, &vrs(&STATE)),
                    bits(&tracking, &vrs(&STATE)),
                    "{label}"
                );
                assert_eq!(
                    bits(&c, &controller_reals),
                    bits(&tracking, &controller_reals),
                    "{label}"
                );
                let t = j as f64 * 0.01;
                for i in [&tracking, &c, &p] {
                    assert_eq!(i.do_step(t, 0.01).0, Status::Ok, "{label}");
                }
                exchange();
            }
        }
    }
}

#[test]
fn a_state_saved_in_fmi3_restores_bit_for_bit_also_serialised_into_another_instance() {
    let host = Harness3::default();
    let params = Params {
        controller: ControllerKind::ModelBased,
        ..Params::scenario(Scenario::Spiral)
    };
    let first = host.instantiate(Fmu::Tracking);
    configure3(&first, Fmu::Tracking, &params);
    assert_eq!(first.exit_initialization_mode(), Status::Ok);
    for j in 0..1234 {
        assert_eq!(first.do_step(j as f64 * 0.01, 0.01).0, Status::Ok);
    }
    let (status, state) = first.get_state(None);
    assert_eq!(status, Status::Ok);
    let state = state.expect("a state");
    let (status, bytes) = first.serialize(state);
    assert_eq!(status, Status::Ok);
    let run = |i: &Instance3| -> Vec<(Vec<u64>, Vec<i32>, Vec<bool>)> {
        (1234..1800)
            .map(|j| {
                assert_eq!(i.do_step(j as f64 * 0.01, 0.01).0, Status::Ok);
                snapshot3(i, Fmu::Tracking)
            })
            .collect()
    };
    let original = run(&first);
    assert_eq!(first.set_state(state), Status::Ok);
    assert_eq!(run(&first), original, "restored in the same instance");
    let second = host.instantiate(Fmu::Tracking);
    let (status, restored) = second.deserialize(&bytes);
    assert_eq!(status, Status::Ok);
    assert_eq!(second.set_state(restored.expect("a state")), Status::Ok);
    assert_eq!(run(&second), original, "deserialised into another instance");
    assert_eq!(first.free_state(state), Status::Ok);
    // An FMI 2.0 state of the same FMU is another FMU's to an FMI 3.0 instance.
    let host2 = Harness::default();
    let two = host2.open(Fmu::Tracking);
    two.initialize(Some(80.0));
    let (_, state2) = two.get_state(None);
    let (_, bytes2) = two.serialize(state2.expect("a state"));
    let (status, none) = second.deserialize(&bytes2);
    assert_eq!((status, none), (Status::Error, None));
    assert!(host.logged(&["fmi3DeserializeFMUState", "GUID"]));
}

/// The states a test can put an FMI 3.0 instance in.
#[derive(Clone, Copy, Debug, PartialEq)]
enum Reached {
    Instantiated,
    InitializationMode,
    StepMode,
    Discarded,
    Terminated,
    Error,
}

const REACHED: [Reached; 6] = [
    Reached::Instantiated,
    Reached::InitializationMode,
    Reached::StepMode,
    Reached::Discarded,
    Reached::Terminated,
    Reached::Error,
];

fn diverging(i: &Instance3) {
    assert_eq!(
        i.set_int64(
            &[vr(Var::Controller)],
            &[ControllerKind::Backstepping as i64]
        ),
        Status::Ok
    );
    assert_eq!(i.set_float64(&[vr(Var::C1)], &[1e9]), Status::Ok);
}

fn reach(host: &Harness3, state: Reached) -> Instance3<'_> {
    let i = host.instantiate(Fmu::Tracking);
    match state {
        Reached::Instantiated => {}
        Reached::InitializationMode => {
            assert_eq!(
                i.enter_initialization_mode(None, 0.0, Some(80.0)),
                Status::Ok
            );
        }
        Reached::StepMode => i.initialize(Some(80.0)),
        Reached::Discarded => {
            diverging(&i);
            i.initialize(Some(80.0));
            assert_eq!(i.do_step(0.0, 80.0).0, Status::Discard);
        }
        Reached::Terminated => {
            i.initialize(Some(80.0));
            assert_eq!(i.terminate(), Status::Ok);
        }
        Reached::Error => {
            i.initialize(Some(80.0));
            assert_eq!(i.do_step(5.0, 1.0).0, Status::Error);
        }
    }
    i
}

#[test]
fn call_sequence_matrix_of_fmi3() {
    use Reached::*;
    // (call, the states FMI 3.0 §4.2's Co-Simulation state machine allows it in), written
    // out from the standard rather than from the FMU's table.
    type Call = fn(&Instance3) -> Status;
    let cases: [(&str, Call, &[Reached]); 8] = [
        (
            "fmi3GetFloat64",
            |i| i.get_float64(&[vr(Var::X)]).0,
            &[InitializationMode, StepMode, Discarded, Terminated],
        ),
        (
            "fmi3SetFloat64",
            |i| i.set_float64(&[vr(Var::InputVd)], &[0.2]),
            &[Instantiated, InitializationMode, StepMode],
        ),
        ("fmi3DoStep", |i| i.do_step(0.0, 0.01).0, &[StepMode]),
        (
            "fmi3EnterInitializationMode",
            |i| i.enter_initialization_mode(None, 0.0, Some(80.0)),
            &[Instantiated],
        ),
        (
            "fmi3ExitInitializationMode",
            |i| i.exit_initialization_mode(),
            &[InitializationMode],
        ),
        ("fmi3Terminate", |i| i.terminate(), &[StepMode, Discarded]),
        (
            "fmi3Reset",
            |i| i.reset(),
            &[
                Instantiated,
                InitializationMode,
                StepMode,
                Discarded,
                Terminated,
                Error,
            ],
        ),
        (
            "fmi3GetFMUState",
            |i| i.get_state(None).0,
            &[
                Instantiated,
                InitializationMode,
                StepMode,
                Discarded,
                Terminated,
                Error,
            ],
        ),
    ];
    for (name, call, allowed) in cases {
        for state in REACHED {
            let host = Harness3::default();
            let i = reach(&host, state);
            host.clear();
            let status = call(&i);
            if allowed.contains(&state) {
                assert!(status <= Status::Discard, "{name} in {state:?}: {status:?}");
            } else {
                assert_eq!(status, Status::Error, "{name} in {state:?}");
                assert!(
                    host.logged(&[name, "is not allowed in state"]),
                    "{name} in {state:?}: {:?}",
                    host.records()
                );
            }
        }
    }
    // Every function of an interface or capability the FMU lacks: an error with a message
    // in every state, and the instance is in Error afterwards (fmi3Reset revives it).
    for (name, call) in never_allowed() {
        for state in REACHED {
            let host = Harness3::default();
            let i = reach(&host, state);
            assert_eq!(i.call(call), Status::Error, "{name} in {state:?}");
            assert!(host.logged(&[name, "is not available"]), "{name}");
            assert_eq!(
                i.get_float64(&[vr(Var::X)]).0,
                Status::Error,
                "Error after {name}"
            );
            assert_eq!(i.reset(), Status::Ok);
        }
    }
}

#[test]
fn a_diverging_run_says_so_through_do_step_and_must_terminate() {
    let host = Harness3::default();
    let i = host.instantiate(Fmu::Tracking);
    diverging(&i);
    i.initialize(Some(80.0));
    let (status, report) = i.do_step(0.0, 80.0);
    assert_eq!(status, Status::Discard);
    assert!(report.terminate_simulation, "{report:?}");
    assert!(!report.early_return && !report.event_handling_needed);
    assert!(
        report.last_successful_time > 0.0 && report.last_successful_time < 80.0,
        "{report:?}"
    );
    assert!(host.logged(&["fmi3DoStep", "diverged"]));
    let (status, values) = i.get_float64(&[vr(Var::X), vr(Var::Y)]);
    assert_eq!(status, Status::Ok);
    assert!(values.iter().all(|v| v.is_finite()));
    assert_eq!(i.terminate(), Status::Ok);
    // Stepping on is refused (and, as every refused call, leaves the instance in Error).
    let again = host.instantiate(Fmu::Tracking);
    diverging(&again);
    again.initialize(Some(80.0));
    assert_eq!(again.do_step(0.0, 80.0).0, Status::Discard);
    assert_eq!(
        again.do_step(report.last_successful_time, 0.01).0,
        Status::Error
    );
    assert!(host.logged(&["fmi3DoStep is not allowed in state StepMode after a discarded step"]));
}

#[test]
fn instantiation_refuses_what_the_fmu_does_not_support() {
    let host = Harness3::default();
    let token = wmr_tracking::instantiation_token(Fmu::Tracking);
    let refused = [
        (
            Instantiation {
                event_mode_used: true,
                ..Instantiation::of(token)
            },
            "eventModeUsed = true",
        ),
        (
            Instantiation {
                required_intermediate: &[47],
                ..Instantiation::of(token)
            },
            "providesIntermediateUpdate = false",
        ),
        (
            Instantiation {
                token: Some(wmr_tracking::guid(Fmu::Tracking)),
                ..Instantiation::of(token)
            },
            "does not match",
        ),
        (
            Instantiation {
                token: None,
                ..Instantiation::of(token)
            },
            "instantiationToken NULL",
        ),
        (
            Instantiation {
                name: None,
                ..Instantiation::of(token)
            },
            "instanceName",
        ),
        (
            Instantiation {
                name: Some(""),
                ..Instantiation::of(token)
            },
            "instanceName",
        ),
    ];
    for (how, message) in refused {
        host.clear();
        assert!(host.instantiate_with(how).is_none(), "{how:?}");
        assert!(
            host.logged(&["fmi3InstantiateCoSimulation", message]),
            "{how:?}: {:?}",
            host.records()
        );
    }
    // Early return is only an offer: accepted, and never taken.
    let i = host
        .instantiate_with(Instantiation {
            early_return_allowed: true,
            ..Instantiation::of(token)
        })
        .expect("earlyReturnAllowed is ignored");
    i.initialize(Some(1.0));
    assert!(!i.do_step(0.0, 0.5).1.early_return);
    // Without a logger, a valid instantiation works and a refused one is silent.
    assert!(host
        .instantiate_with(Instantiation {
            logger: false,
            ..Instantiation::of(token)
        })
        .is_some());
    let controller = wmr_tracking::instantiation_token(wmr_tracking::variables::Fmu::Controller);
    assert!(host.instantiate_model_exchange(Some(controller)).is_none());
    assert!(host.logged(&[
        "fmi3InstantiateModelExchange",
        "WmrController is Co-Simulation only"
    ]));
    assert!(host.instantiate_model_exchange(None).is_none());
    assert!(!host.instantiate_scheduled_execution());
    assert!(host.logged(&["fmi3InstantiateScheduledExecution", "Scheduled Execution"]));
    assert_eq!(version(), "3.0");
    for (name, status) in null_instance_statuses() {
        assert_eq!(status, Status::Error, "{name}(NULL)");
    }
}

#[test]
fn bad_input_is_an_error_naming_the_value_and_the_rule() {
    let host = Harness3::default();
    let i = host.instantiate(Fmu::Tracking);
    // Enumerations are Int64 in FMI 3.0, not Int32.
    assert_eq!(i.set_int32(&[vr(Var::Controller)], &[1]), Status::Error);
    assert!(host.logged(&["controller", "is an Enumeration, not an Int32"]));
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_int64(&[vr(Var::Controller)], &[7]), Status::Error);
    assert!(host.logged(&["controller = 7 is not an item of ControllerKind"]));
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(
        i.enter_initialization_mode(Some(-1.0), 0.0, None),
        Status::Error
    );
    assert!(host.logged(&["tolerance = -1 must be positive and finite"]));
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(
        i.enter_initialization_mode(None, 0.0, Some(-1.0)),
        Status::Error
    );
    assert!(host.logged(&["stopTime = -1"]));
    assert_eq!(i.reset(), Status::Ok);
    i.initialize(Some(80.0));
    type Check<'a> = Box<dyn Fn() -> Status + 'a>;
    let checks: [(&str, Check); 7] = [
        (
            "nValues = 2 but nValueReferences = 1",
            Box::new(|| i.get_float64_raw(&[vr(Var::X)], 2).0),
        ),
        (
            "values is NULL but its length is 1",
            Box::new(|| i.get_float64_null(&[vr(Var::X)])),
        ),
        (
            "value reference 9999 is not a variable",
            Box::new(|| i.get_float64(&[9999]).0),
        ),
        (
            "is an output and cannot be set",
            Box::new(|| i.set_float64(&[vr(Var::X)], &[1.0])),
        ),
        (
            "input.vd = NaN is not finite",
            Box::new(|| i.set_float64(&[vr(Var::InputVd)], &[f64::NAN])),
        ),
        (
            "is a Float64, not a Boolean",
            Box::new(|| i.get_boolean(&[vr(Var::X)]).0),
        ),
        (
            "eventHandlingNeeded is NULL",
            Box::new(|| i.do_step_without_outputs(0.0, 0.01)),
        ),
    ];
    for (message, call) in checks {
        assert_eq!(call(), Status::Error, "{message}");
        assert!(host.logged(&[message]), "{message}: {:?}", host.records());
        assert_eq!(i.reset(), Status::Ok);
        i.initialize(Some(80.0));
    }
    // Every type the FMU has no variable of is refused with the variable's real type.
    for (name, call) in absent_types() {
        assert_eq!(i.call_vr(call, vr(Var::X)), Status::Error, "{name}");
        let ty = &name[7..];
        assert!(
            host.logged(&[name, "(x) is a Float64, not a", ty]),
            "{name}: {:?}",
            host.records()
        );
        assert_eq!(i.reset(), Status::Ok);
        i.initialize(Some(80.0));
    }
    for (name, call) in unsupported_capabilities() {
        assert_eq!(i.call(call), Status::Error, "{name}");
        assert!(
            host.logged(&[name, "is not supported by this FMU"]),
            "{name}"
        );
        assert_eq!(i.reset(), Status::Ok);
        i.initialize(Some(80.0));
    }
    assert_eq!(
        i.set_debug_logging(true, &["noSuchCategory"]),
        Status::Error
    );
    assert!(host.logged(&["log category 'noSuchCategory' is not declared"]));
}

#[test]
fn enumerations_and_booleans_read_back_through_int64_and_boolean() {
    let host = Harness3::default();
    let i = host.instantiate(Fmu::Tracking);
    assert_eq!(i.set_int64(&[vr(Var::Controller)], &[2]), Status::Ok);
    assert_eq!(
        i.set_boolean(&[vr(Var::ActuatorSaturation)], &[5]),
        Status::Ok
    );
    assert_eq!(
        i.enter_initialization_mode(None, 0.0, Some(1.0)),
        Status::Ok
    );
    assert_eq!(i.get_int64(&[vr(Var::Controller)]), (Status::Ok, vec![2]));
    assert_eq!(
        i.get_boolean(&[vr(Var::ActuatorSaturation)]),
        (Status::Ok, vec![true])
    );
    assert_eq!(i.exit_initialization_mode(), Status::Ok);
    let (status, steps) = i.get_int32(&[vr(Var::GuardSteps)]);
    assert_eq!((status, steps.len()), (Status::Ok, 1));
    // The independent variable reads as the communication time.
    let time = wmr_tracking::variables::TIME_VR;
    assert_eq!(i.do_step(0.0, 0.25).0, Status::Ok);
    assert_eq!(i.get_float64(&[time]), (Status::Ok, vec![0.25]));
    assert_eq!(i.set_float64(&[time], &[1.0]), Status::Error);
}

/// Sets the table `text` as the reference (reference.source = table).
fn set_table3(i: &Instance3, text: &str) {
    assert_eq!(i.set_texts(&[vr(Var::ReferenceTable)], &[text]), Status::Ok);
    assert_eq!(i.set_int64(&[vr(Var::ReferenceSource)], &[3]), Status::Ok);
}

#[test]
fn strings_follow_the_fmi3_state_machine() {
    use Reached::*;
    let table = vr(Var::ReferenceTable);
    for state in REACHED {
        let host = Harness3::default();
        let i = reach(&host, state);
        let got = i.get_texts(&[table]);
        if [InitializationMode, StepMode, Discarded, Terminated].contains(&state) {
            assert_eq!(got, (Status::Ok, vec![String::new()]), "{state:?}");
        } else {
            assert_eq!(got.0, Status::Error, "fmi3GetString in {state:?}");
            assert!(host.logged(&["fmi3GetString", "is not allowed in state"]));
        }
        let host = Harness3::default();
        let i = reach(&host, state);
        let set = i.set_texts(&[table], &["0 1 0\n80 1 0\n"]);
        if [Instantiated, InitializationMode].contains(&state) {
            assert_eq!(set, Status::Ok, "fmi3SetString in {state:?}");
        } else {
            assert_eq!(set, Status::Error, "fmi3SetString in {state:?}");
            assert!(
                host.logged(&["fmi3SetString", "not allowed in state"])
                    || host.logged(&["fmi3SetString", "fixed parameter"]),
                "{state:?}: {:?}",
                host.records()
            );
        }
    }
}

#[test]
fn a_table_run_in_fmi3_restores_bit_for_bit_and_feeds_the_controller() {
    let host = Harness3::default();
    let params = Params::scenario(Scenario::Spiral);
    let text = wmr_fmi_harness::ramp_table(&params, 80.0, 0.25, true);
    let first = host.instantiate(Fmu::Tracking);
    configure3(&first, Fmu::Tracking, &params);
    set_table3(&first, &text);
    assert_eq!(first.exit_initialization_mode(), Status::Ok);
    assert!(first.get_texts(&[vr(Var::ReferenceTable)]) == (Status::Ok, vec![text.clone()]));
    assert_eq!(first.do_step(0.0, 7.5).0, Status::Ok);
    let (_, state) = first.get_state(None);
    let (status, bytes) = first.serialize(state.expect("a state"));
    assert_eq!(status, Status::Ok);
    let run = |i: &Instance3| -> Vec<(Vec<u64>, Vec<i32>, Vec<bool>)> {
        (750..1000)
            .map(|j| {
                assert_eq!(i.do_step(j as f64 * 0.01, 0.01).0, Status::Ok);
                snapshot3(i, Fmu::Tracking)
            })
            .collect()
    };
    let original = run(&first);
    let second = host.instantiate(Fmu::Tracking);
    let (status, restored) = second.deserialize(&bytes);
    assert_eq!(status, Status::Ok);
    assert_eq!(second.set_state(restored.expect("a state")), Status::Ok);
    assert_eq!(run(&second), original, "deserialised into another instance");
    // The controller alone follows the same table.
    let controller = host.instantiate(Fmu::Controller);
    configure3(&controller, Fmu::Controller, &params);
    set_table3(&controller, &text);
    assert_eq!(controller.exit_initialization_mode(), Status::Ok);
    assert_eq!(controller.do_step(0.0, 10.0).0, Status::Ok);
    let (_, vd) = controller.get_float64(&[vr(Var::Vd), vr(Var::Wd)]);
    let (_, expected) = first.get_float64(&[vr(Var::Vd), vr(Var::Wd)]);
    assert_eq!(vd, expected);
    // A table that ends before the stop time is refused at initialisation.
    let short = host.instantiate(Fmu::Controller);
    configure3(&short, Fmu::Controller, &params);
    set_table3(&short, "0 0.2 0.1\n10 0.2 0.1\n");
    assert_eq!(short.exit_initialization_mode(), Status::Error);
    assert!(host.logged(&[
        "fmi3ExitInitializationMode",
        "reference.table ends at t = 10, before stopTime = 80"
    ]));
    // Without a stop time, a step past the last sample runs up to it and is a Discard.
    let open = host.instantiate(Fmu::Tracking);
    assert_eq!(open.enter_initialization_mode(None, 0.0, None), Status::Ok);
    set_table3(&open, "0 0.2 0.1\n2 0.2 0.1\n");
    assert_eq!(open.exit_initialization_mode(), Status::Ok);
    let (status, report) = open.do_step(0.0, 3.0);
    assert_eq!(status, Status::Discard);
    assert!(report.terminate_simulation);
    assert!(
        (report.last_successful_time - 2.0).abs() < 1e-9,
        "{report:?}"
    );
    assert!(host.logged(&[
        "fmi3DoStep",
        "goes past the last sample of reference.table (t = 2) and no stopTime was set"
    ]));
}

mod model_exchange {
    use super::*;
    use wmr_fmi_harness::fmi3::{Harness3, Instance3};

    pub fn open_me(host: &Harness3, fmu: Fmu) -> Option<Instance3<'_>> {
        host.instantiate_model_exchange(Some(wmr_tracking::instantiation_token(fmu)))
    }

    pub fn open_cs(host: &Harness3, fmu: Fmu) -> Instance3<'_> {
        host.instantiate(fmu)
    }

    wmr_fmi_harness::model_exchange_tests!(
        host: Harness3::default(),
        me: open_me,
        cs: open_cs,
        version3: true
    );

    #[test]
    fn the_counts_are_the_descriptions() {
        let host = Harness3::default();
        let i = open_me(&host, Fmu::Plant).unwrap();
        assert_eq!(
            i.numbers_of_states_and_indicators(),
            (wmr_fmi_harness::Status::Ok, 5, 0)
        );
    }
}
