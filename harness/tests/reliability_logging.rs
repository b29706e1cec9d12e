//! Messages reach a printf-style logger (harness/c/logger.c formats with vsnprintf) intact,
//! even when they are built from host-supplied values full of `%` directives and non-ASCII
//! text, on error paths of every kind; a host without a logger, and NULL category pointers
//! in fmi2SetDebugLogging, never crash. FMI 3.0's logger (which takes the message as is, not
//! as a format) gets the same texts verbatim.

use wmr_fmi_harness::fmi3::{Harness3, Instantiation};
use wmr_fmi_harness::{vr, Harness, Record, Status, Var, CO_SIMULATION, MODEL_EXCHANGE};
use wmr_tracking::variables::Fmu;

/// An instance name that would crash (`%n`) or garble (`%s`, `%x`) a logger that used it, or
/// a message containing it, as a format string.
const NAME: &str = "robot %n%s%x%p%% 100% ünïcødé ✓ \u{1F916}";

fn last(host: &Harness) -> Record {
    host.records().pop().expect("a message was logged")
}

#[test]
fn instance_names_and_values_in_error_paths_arrive_verbatim() {
    let host = Harness::default();
    let i = host.instantiate(NAME);

    // A category built from host text, echoed in the message.
    host.clear();
    let category = "%n%s%d ∆ 50%";
    assert_eq!(i.set_debug_logging(true, &[category]), Status::Error);
    let r = last(&host);
    assert_eq!(r.instance, NAME);
    assert_eq!((r.status, r.category.as_str()), (3, "logStatusError"));
    assert!(
        r.message.starts_with(&format!(
            "fmi2SetDebugLogging: log category '{category}' is not declared"
        )),
        "{r:?}"
    );

    // Numbers formatted into messages, after the error the instance is reset and reused.
    assert_eq!(i.reset(), Status::Ok);
    i.initialize(Some(4.0));
    host.clear();
    assert_eq!(i.do_step(1.5, 1.0), Status::Error);
    let r = last(&host);
    assert_eq!(r.instance, NAME);
    assert_eq!(
        r.message,
        "fmi2DoStep: currentCommunicationPoint = 1.5 does not match the current time 0"
    );

    // A forbidden call names the function and the state.
    host.clear();
    assert_eq!(i.exit_initialization_mode(), Status::Error);
    let r = last(&host);
    assert!(
        r.message
            .ends_with("fmi2ExitInitializationMode is not allowed in state Error"),
        "{r:?}"
    );

    // A very long message (a 4000-character category) still arrives whole.
    let long = "%s%n".repeat(1000);
    assert_eq!(i.reset(), Status::Ok);
    host.clear();
    assert_eq!(i.set_debug_logging(true, &[&long]), Status::Error);
    assert!(last(&host).message.contains(&format!("'{long}'")));
}

#[test]
fn instantiation_errors_echo_the_host_strings_verbatim() {
    let host = Harness::default();
    let guid = "{%n%s-ünï-%x}";
    assert!(host
        .instantiate_with(Some(NAME), CO_SIMULATION, Some(guid), true, false)
        .is_none());
    let r = last(&host);
    assert_eq!(r.instance, NAME);
    assert_eq!(r.status, 3);
    assert!(
        r.message
            .contains(&format!("fmuGUID '{guid}' does not match")),
        "{r:?}"
    );
    assert!(host
        .instantiate_with(
            Some(NAME),
            MODEL_EXCHANGE,
            Some(wmr_tracking::guid(wmr_tracking::variables::Fmu::Controller)),
            true,
            false
        )
        .is_none());
    let r = last(&host);
    assert_eq!(r.instance, NAME);
    assert!(r.message.contains("fmuType = 0"), "{r:?}");
}

#[test]
fn debug_messages_carry_the_name_verbatim() {
    let host = Harness::default();
    let i = host
        .instantiate_with(
            Some(NAME),
            CO_SIMULATION,
            Some(wmr_tracking::GUID),
            true,
            true,
        )
        .unwrap();
    assert_eq!(i.set_debug_logging(true, &["logCalls"]), Status::Ok);
    i.initialize(None);
    assert_eq!(i.do_step(0.0, 0.5), Status::Ok);
    let records = host.records();
    assert!(records.iter().all(|r| r.instance == NAME), "{records:?}");
    assert!(records
        .iter()
        .any(|r| r.category == "logCalls" && r.message == "fmi2DoStep"));
    assert!(records
        .iter()
        .any(|r| r.category == "logEvents" && r.message == "instantiated"));
}

#[test]
fn a_null_logger_never_crashes() {
    let host = Harness::new(false);
    // Rejected instantiations log to nobody.
    assert!(host
        .instantiate_with(Some(NAME), CO_SIMULATION, Some("{x}"), true, true)
        .is_none());
    let i = host
        .instantiate_with(
            Some(NAME),
            CO_SIMULATION,
            Some(wmr_tracking::GUID),
            true,
            true,
        )
        .unwrap();
    assert_eq!(i.set_debug_logging(true, &[]), Status::Ok);
    let errors: [fn(&wmr_fmi_harness::Instance) -> Status; 6] = [
        |i| i.set_debug_logging(true, &["%n%s"]),
        |i| i.set_reals(&[vr(Var::K1)], &[f64::NAN]),
        |i| i.set_integers(&[vr(Var::Controller)], &[99]),
        |i| i.do_step(0.0, 1.0),
        |i| i.get_strings(&[vr(Var::X)]),
        |i| i.deserialize(b"WMRS").0,
    ];
    for error in errors {
        assert_eq!(error(&i), Status::Error);
        assert_eq!(i.reset(), Status::Ok);
    }
    i.initialize(None);
    assert_eq!(i.do_step(0.0, 1.0), Status::Ok, "debug messages go nowhere");
    assert!(host.records().is_empty());
}

#[test]
fn null_category_pointers_are_errors_not_crashes() {
    for with_logger in [true, false] {
        let host = Harness::new(with_logger);
        let i = host.instantiate("categories");
        type Case<'a> = (Option<&'a [Option<&'a str>]>, usize, Status);
        let cases: [Case; 6] = [
            (Some(&[None]), 1, Status::Error),
            (Some(&[Some("logCalls"), None]), 2, Status::Error),
            (Some(&[None, Some("logCalls")]), 2, Status::Error),
            (None, 3, Status::Error),
            (None, 0, Status::Ok),
            // A NULL entry beyond the count is never read.
            (Some(&[Some("logEvents"), None]), 1, Status::Ok),
        ];
        for (categories, n, want) in cases {
            assert_eq!(
                i.set_debug_logging_raw(true, categories, n),
                want,
                "{categories:?} with n = {n}"
            );
            assert_eq!(i.reset(), Status::Ok);
        }
        if with_logger {
            assert!(host.logged(&["a category name is NULL"]));
            assert!(host.logged(&["categories is NULL but its length is 3"]));
        }
    }
}

/// FMI 3.0: host strings full of `%` directives and non-ASCII text come back verbatim in
/// refusals (a category, a token, a value), in their declared categories, and debug
/// messages name the fmi3 function.
#[test]
fn fmi3_messages_carry_host_strings_verbatim() {
    let host = Harness3::default();
    let token = wmr_tracking::instantiation_token(Fmu::Tracking);
    let bad = "{%n%s-ünï-%x}";
    assert!(host
        .instantiate_with(Instantiation {
            name: Some(NAME),
            token: Some(bad),
            ..Instantiation::of(token)
        })
        .is_none());
    let r = host.records().pop().expect("a message");
    assert_eq!((r.status, r.category.as_str()), (3, "logStatusError"));
    assert!(
        r.message.contains(&format!("instantiationToken '{bad}'")),
        "{r:?}"
    );

    let i = host
        .instantiate_with(Instantiation {
            name: Some(NAME),
            ..Instantiation::of(token)
        })
        .unwrap();
    let category = "%n%s%d ∆ 50%";
    assert_eq!(i.set_debug_logging(true, &[category]), Status::Error);
    let r = host.records().pop().expect("a message");
    assert_eq!((r.status, r.category.as_str()), (3, "logStatusError"));
    assert!(
        r.message.starts_with(&format!(
            "fmi3SetDebugLogging: log category '{category}' is not declared"
        )),
        "{r:?}"
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_debug_logging(true, &["logCalls"]), Status::Ok);
    i.initialize(Some(4.0));
    assert_eq!(i.do_step(1.5, 1.0).0, Status::Error);
    assert!(host.logged(&[
        "fmi3DoStep: currentCommunicationPoint = 1.5 does not match the current time 0"
    ]));
    let records = host.records();
    assert!(records
        .iter()
        .any(|r| r.category == "logCalls" && r.message == "fmi3DoStep"));
    let declared = wmr_tracking::core::logging::CATEGORIES;
    assert!(records
        .iter()
        .all(|r| declared.contains(&r.category.as_str())));
}
