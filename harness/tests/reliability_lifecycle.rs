//! Lifecycle paths a host can take, kept small so that scripts/reliability.sh can run this
//! binary under valgrind memcheck (no invalid access, no definite or indirect leak): full
//! runs with FMU states, rejected instantiations, freeing in every state with states still
//! held, a host without a logger, NULL arguments. Plus the open bug reports on the lifecycle.

use std::sync::mpsc;
use std::time::Duration;

use wmr_fmi_harness::{vr, Harness, Instance, Status, Var, CO_SIMULATION, MODEL_EXCHANGE};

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
        assert!(host
            .instantiate_with(Some("x"), MODEL_EXCHANGE, guid, true, true)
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
