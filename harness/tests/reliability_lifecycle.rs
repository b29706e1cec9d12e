//! Lifecycle paths a host can take, kept small so that scripts/reliability.sh can run this
//! binary under valgrind memcheck (no invalid access, no definite or indirect leak): full
//! runs with FMU states, rejected instantiations, freeing in every state with states still
//! held, a host without a logger, NULL arguments; the same through FMI 3.0, for each of the
//! three FMUs, and Model Exchange instances of both versions. Plus the open bug reports on
//! the lifecycle.

use std::sync::mpsc;
use std::time::Duration;

use wmr_fmi_harness::fmi3::{Harness3, Instance3, Instantiation};
use wmr_fmi_harness::{vr, Harness, Instance, Status, Var, CO_SIMULATION, MODEL_EXCHANGE};
use wmr_tracking::variables::Fmu;

#[test]
fn full_lifecycles_with_states() {
    let host = Harness::default();
    for k in 0..20 {
        let i = host.instantiate("lifecycle");
        assert_eq!(i.set_debug_logging(true, &[]), Status::Ok);
        i.initialize(Some(2.0));
        assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
        let (_, a) = i.get_state(None);
        let (_, bytes) = i.serialize(a.unwrap());
        let (status, b) = i.deserialize(&bytes);
        assert_eq!(status, Status::Ok);
        assert_eq!(i.set_state(b.unwrap()), Status::Ok);
        assert_eq!(i.do_step(0.5, 0.5), Status::Ok);
        assert_eq!(i.get_state(a), (Status::Ok, a), "updated in place");
        if k % 2 == 0 {
            assert_eq!(i.free_state(a.unwrap()), Status::Ok);
        }
        assert_eq!(i.terminate(), Status::Ok);
        assert_eq!(i.reset(), Status::Ok);
        i.initialize(None);
        assert_eq!(i.do_step(0.0, 0.1), Status::Ok);
        // `b` (and `a` every other time) are left to fmi2FreeInstance.
    }
    assert!(
        host.logged(&["initialized"]),
        "debug logging reached the host"
    );
}

#[test]
fn rejected_instantiations_leave_nothing_behind() {
    let host = Harness::default();
    let guid = Some(wmr_tracking::GUID);
    for _ in 0..5 {
        assert!(host
            .instantiate_with(Some("x"), CO_SIMULATION, Some("{bad}"), true, true)
            .is_none());
        // WmrController is Co-Simulation only.
        let controller = wmr_tracking::guid(wmr_tracking::variables::Fmu::Controller);
        assert!(host
            .instantiate_with(Some("x"), MODEL_EXCHANGE, Some(controller), true, true)
            .is_none());
        assert!(host
            .instantiate_with(Some("x"), 77, guid, true, true)
            .is_none());
        assert!(host
            .instantiate_with(None, CO_SIMULATION, guid, true, true)
            .is_none());
        assert!(host
            .instantiate_with(Some(""), CO_SIMULATION, guid, true, true)
            .is_none());
        assert!(host
            .instantiate_with(Some("x"), CO_SIMULATION, None, true, true)
            .is_none());
        assert!(host
            .instantiate_with(Some("x"), CO_SIMULATION, guid, false, true)
            .is_none());
    }
    assert!(host.logged(&["fmuGUID"]));
}

/// An instance brought to each state, holding two FMU states, then freed there.
#[test]
fn freeing_in_every_state_with_states_held() {
    let host = Harness::default();
    type Reach = fn(&Instance);
    let reach: [(&str, Reach); 6] = [
        ("Instantiated", |_| {}),
        ("InitializationMode", |i| {
            i.setup_experiment(0.0, None);
            i.enter_initialization_mode();
        }),
        ("StepComplete", |i| i.initialize(None)),
        ("StepFailed", |i| {
            i.set_integers(&[vr(Var::Controller)], &[1]);
            i.set_reals(&[vr(Var::C1)], &[1e9]);
            i.initialize(None);
            assert_eq!(i.do_step(0.0, 10.0), Status::Discard);
        }),
        ("Terminated", |i| {
            i.initialize(None);
            i.terminate();
        }),
        ("Error", |i| {
            assert_eq!(i.do_step(0.0, 1.0), Status::Error);
        }),
    ];
    for (name, to) in reach {
        let i = host.instantiate(name);
        let (_, first) = i.get_state(None);
        to(&i);
        let (status, _) = i.get_state(None);
        assert_eq!(status, Status::Ok, "{name}");
        let (_, bytes) = i.serialize(first.unwrap());
        assert!(!bytes.is_empty());
        drop(i);
    }
}

#[test]
fn no_logger_and_null_arguments() {
    let silent = Harness::new(false);
    let i = silent.instantiate("silent");
    assert_eq!(
        i.set_debug_logging(true, &["logCalls", "logEvents"]),
        Status::Ok
    );
    assert_eq!(i.get_real_raw(None, 3, None), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_real_raw(Some(&[1, 2]), 2, None), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(
        i.set_debug_logging_raw(true, Some(&[None]), 1),
        Status::Error
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_debug_logging_raw(true, None, 4), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.deserialize(&[]).0, Status::Error);
    assert_eq!(i.set_state(wmr_fmi_harness::State(0xdead)), Status::Error);
    assert_eq!(i.free_state(wmr_fmi_harness::State(0xbeef)), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    i.initialize(None);
    assert_eq!(i.do_step(0.0, f64::NAN), Status::Error);
}

/// Instantiates, sets up at `start`, initialises and steps `h` from `start`: the first
/// status that is not OK, or the step's.
fn step_far_away(start: f64, h: f64) -> Status {
    let host = Harness::default();
    let i = host.instantiate("far future");
    for status in [
        i.setup_experiment(start, None),
        i.enter_initialization_mode(),
        i.exit_initialization_mode(),
    ] {
        if status != Status::Ok {
            return status;
        }
    }
    i.do_step(start, h)
}

/// With a start time so large that adding the step size to it rounds back to it, fmi2DoStep
/// used to loop for ever (`Simulation::advance_to`); it must return, with an error.
#[test]
fn do_step_returns_for_a_huge_start_time() {
    let (done, wait) = mpsc::channel();
    std::thread::spawn(move || done.send(step_far_away(1e25, 1.0)).ok());
    let status = wait
        .recv_timeout(Duration::from_secs(10))
        .expect("fmi2DoStep(1e25, 1) returned within 10 s");
    // Either the start time is refused, or the step (zero-length after rounding) is.
    assert_eq!(status, Status::Error);
}

/// At t = 1e20 a 1 s step is lost to rounding (1e20 + 1 == 1e20): an error, not thousands of
/// silent internal steps.
#[test]
fn a_step_lost_in_rounding_is_an_error() {
    assert_eq!(step_far_away(1e20, 1.0), Status::Error);
}

/// FMI 3.0: full lifecycles of each FMU with states (got, serialised, deserialised, set,
/// updated in place, freed or left to fmi3FreeInstance), terminate, reset and a second run.
#[test]
fn fmi3_full_lifecycles_with_states() {
    let host = Harness3::default();
    for k in 0..6 {
        let fmu = Fmu::ALL[k % 3];
        let i = host.instantiate(fmu);
        assert_eq!(i.set_debug_logging(true, &[]), Status::Ok);
        i.initialize(Some(2.0));
        assert_eq!(i.do_step(0.0, 0.5).0, Status::Ok, "{fmu:?}");
        let (_, a) = i.get_state(None);
        let (_, bytes) = i.serialize(a.unwrap());
        let (status, b) = i.deserialize(&bytes);
        assert_eq!(status, Status::Ok);
        assert_eq!(i.set_state(b.unwrap()), Status::Ok);
        assert_eq!(i.do_step(0.5, 0.5).0, Status::Ok);
        assert_eq!(i.get_state(a), (Status::Ok, a), "updated in place");
        assert_eq!(i.deserialize_into(&bytes, a.unwrap()), (Status::Ok, a));
        if k % 2 == 0 {
            assert_eq!(i.free_state(a.unwrap()), Status::Ok);
        }
        assert_eq!(i.terminate(), Status::Ok);
        assert_eq!(i.reset(), Status::Ok);
        i.initialize(None);
        assert_eq!(i.do_step(0.0, 0.1).0, Status::Ok);
        // `b` (and `a` every other time) are left to fmi3FreeInstance.
    }
    assert!(
        host.logged(&["initialized"]),
        "debug logging reached the host"
    );
}

/// FMI 3.0: every refused instantiation (and the Model Exchange and Scheduled Execution
/// ones) returns NULL and leaves nothing allocated.
#[test]
fn fmi3_rejected_instantiations_leave_nothing_behind() {
    let host = Harness3::default();
    let token = wmr_tracking::instantiation_token(Fmu::Plant);
    let of = Instantiation::of(token);
    let refused = [
        Instantiation {
            token: Some("{bad}"),
            ..of
        },
        Instantiation {
            token: Some(wmr_tracking::guid(Fmu::Plant)),
            ..of
        },
        Instantiation { token: None, ..of },
        Instantiation { name: None, ..of },
        Instantiation {
            name: Some(""),
            ..of
        },
        Instantiation {
            event_mode_used: true,
            ..of
        },
        Instantiation {
            required_intermediate: &[47, 48],
            ..of
        },
        Instantiation {
            token: Some("{bad}"),
            logger: false,
            ..of
        },
    ];
    for _ in 0..3 {
        for how in refused {
            assert!(host.instantiate_with(how).is_none(), "{how:?}");
        }
        assert!(host.instantiate_model_exchange(None).is_none());
        assert!(!host.instantiate_scheduled_execution());
    }
    assert!(host.logged(&["instantiationToken"]));
}

/// FMI 3.0: an instance of each FMU brought to each state, holding two FMU states, then
/// freed there.
#[test]
fn fmi3_freeing_in_every_state_with_states_held() {
    let host = Harness3::default();
    type Reach = fn(&Instance3);
    let reach: [(&str, Reach); 6] = [
        ("Instantiated", |_| {}),
        ("InitializationMode", |i| {
            assert_eq!(i.enter_initialization_mode(None, 0.0, None), Status::Ok);
        }),
        ("StepMode", |i| i.initialize(None)),
        ("StepMode after a discarded step", |i| {
            i.set_int64(&[vr(Var::Controller)], &[1]);
            i.set_float64(&[vr(Var::C1)], &[1e9]);
            i.initialize(None);
            assert_eq!(i.do_step(0.0, 10.0).0, Status::Discard);
        }),
        ("Terminated", |i| {
            i.initialize(None);
            assert_eq!(i.terminate(), Status::Ok);
        }),
        ("Error", |i| {
            assert_eq!(i.do_step(0.0, 1.0).0, Status::Error);
        }),
    ];
    for fmu in Fmu::ALL {
        for (name, to) in reach {
            if fmu != Fmu::Tracking && name.contains("discarded") {
                continue; // only the closed loop diverges on its own
            }
            let i = host.instantiate(fmu);
            let (_, first) = i.get_state(None);
            to(&i);
            let (status, _) = i.get_state(None);
            assert_eq!(status, Status::Ok, "{fmu:?} {name}");
            let (_, bytes) = i.serialize(first.unwrap());
            assert!(!bytes.is_empty());
            drop(i);
        }
    }
}

/// FMI 3.0: a host without a logger, NULL arrays and out-parameters, mismatched lengths:
/// errors, never crashes, and the instance is usable again after fmi3Reset.
#[test]
fn fmi3_no_logger_and_null_arguments() {
    let host = Harness3::default();
    let i = host
        .instantiate_with(Instantiation {
            logger: false,
            ..Instantiation::of(wmr_tracking::instantiation_token(Fmu::Tracking))
        })
        .expect("a logger is optional");
    assert_eq!(i.set_debug_logging(true, &["logCalls"]), Status::Ok);
    i.initialize(None);
    let x = [vr(Var::X)];
    let errors: [fn(&Instance3) -> Status; 6] = [
        |i| i.get_float64_null(&[vr(Var::X)]),
        |i| i.get_float64_raw(&[vr(Var::X)], 2).0,
        |i| i.do_step_without_outputs(0.0, 0.1),
        |i| i.set_float64(&[vr(Var::K1)], &[f64::NAN]),
        |i| i.deserialize(b"WMRS").0,
        |i| i.set_state(wmr_fmi_harness::fmi3::State3(0xdead)),
    ];
    for error in errors {
        assert_eq!(error(&i), Status::Error);
        assert_eq!(i.reset(), Status::Ok);
        i.initialize(None);
    }
    assert_eq!(i.get_float64(&x).0, Status::Ok);
    assert_eq!(i.do_step(0.0, 0.1).0, Status::Ok);
    assert!(host.records().is_empty(), "no logger, no messages");
}

#[test]
fn model_exchange_lifecycles_of_both_versions() {
    use wmr_fmi_harness::model_exchange_checks::lifecycle_in_every_state;
    let (host, host3) = (Harness::default(), Harness3::default());
    for fmu in [Fmu::Plant, Fmu::Tracking] {
        lifecycle_in_every_state(|| host.open_model_exchange(fmu).unwrap());
        let token = wmr_tracking::instantiation_token(fmu);
        lifecycle_in_every_state(|| host3.instantiate_model_exchange(Some(token)).unwrap());
    }
}
