//! The packaged FMU through an independent importer, the `fmi` crate used directly (not the
//! tuner's wrapper): instantiate, set, step, get, reset, and the FMU-state round trip.

use std::path::PathBuf;

use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common, InstanceCS};
use fmi::traits::{FmiImport, FmiStatus};

fn fmu_path() -> PathBuf {
    let path = std::env::var_os("WMR_FMU").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/WmrTracking.fmu"),
        PathBuf::from,
    );
    assert!(
        path.is_file(),
        "{} is missing: run `cargo xtask bundle` first",
        path.display()
    );
    path
}

struct Fmu {
    import: Fmi2Import,
}

impl Fmu {
    fn load() -> Self {
        Self {
            import: fmi::import::from_path(fmu_path()).expect("the FMU imports"),
        }
    }

    fn vr(&self, name: &str) -> u32 {
        self.import
            .model_description()
            .get_model_variables()
            .find(|v| v.name == name)
            .unwrap_or_else(|| panic!("no variable {name}"))
            .value_reference
    }

    fn instance(&self) -> InstanceCS {
        self.import
            .instantiate_cs("fmi-crate", false, false)
            .expect("instantiates")
    }

    fn outputs(&self, instance: &mut InstanceCS) -> Vec<f64> {
        let names = [
            "metrics.settling_time",
            "metrics.tau1_max",
            "metrics.tau2_max",
            "x",
            "y",
            "theta",
            "xe",
        ];
        let vrs: Vec<u32> = names.iter().map(|n| self.vr(n)).collect();
        let mut values = vec![0.0; vrs.len()];
        instance.get_real(&vrs, &mut values).expect("fmi2GetReal");
        values
    }
}

fn initialize(instance: &mut InstanceCS) {
    instance
        .setup_experiment(None, 0.0, Some(80.0))
        .expect("setup");
    instance.enter_initialization_mode().expect("enter");
    instance.exit_initialization_mode().expect("exit");
}

#[test]
fn description_parses_and_names_the_binary() {
    let fmu = Fmu::load();
    let description = fmu.import.model_description();
    assert_eq!(description.fmi_version, "2.0");
    assert_eq!(description.model_name, "WmrTracking");
    let cs = description
        .co_simulation
        .as_ref()
        .expect("a Co-Simulation interface");
    assert_eq!(cs.model_identifier, "WmrTracking");
    assert_eq!(description.guid.len(), 38);
    assert!(description.model_variables.variables.len() > 70);
}

#[test]
fn set_step_get_reset_and_again() {
    let fmu = Fmu::load();
    let mut instance = fmu.instance();
    instance
        .set_real(&[fmu.vr("gains.k1")], &[2.5])
        .expect("set k1");
    initialize(&mut instance);
    let mut read = [0.0];
    instance
        .get_real(&[fmu.vr("gains.k1")], &mut read)
        .expect("get k1");
    assert_eq!(read[0], 2.5);
    instance.do_step(0.0, 80.0, true).expect("doStep");
    let tuned = fmu.outputs(&mut instance);
    assert!(tuned.iter().all(|v| v.is_finite()));

    instance.reset().expect("reset");
    initialize(&mut instance);
    instance
        .get_real(&[fmu.vr("gains.k1")], &mut read)
        .expect("get k1");
    assert_eq!(read[0], 2.0, "reset restores the start value");
    instance.do_step(0.0, 80.0, true).expect("doStep");
    let default = fmu.outputs(&mut instance);
    assert_ne!(default, tuned);

    let mut fresh = fmu.instance();
    initialize(&mut fresh);
    fresh.do_step(0.0, 80.0, true).expect("doStep");
    assert_eq!(
        fmu.outputs(&mut fresh),
        default,
        "a reset instance equals a fresh one"
    );
}

#[test]
fn state_round_trip_through_bytes() {
    let fmu = Fmu::load();
    let mut instance = fmu.instance();
    initialize(&mut instance);
    instance.do_step(0.0, 30.0, true).expect("doStep");
    let state = instance.get_fmu_state().expect("get state");
    let bytes = instance.serialize_fmu_state(&state).expect("serialize");
    instance.do_step(30.0, 50.0, true).expect("doStep");
    let uninterrupted = fmu.outputs(&mut instance);

    let mut other = fmu.instance();
    let restored = other.deserialize_fmu_state(&bytes).expect("deserialize");
    other.set_fmu_state(&restored).ok().expect("set state");
    other
        .do_step(30.0, 50.0, true)
        .expect("doStep after restore");
    assert_eq!(fmu.outputs(&mut other), uninterrupted);

    let mut corrupt = bytes.clone();
    let middle = corrupt.len() / 2;
    corrupt[middle] ^= 1;
    assert!(
        other.deserialize_fmu_state(&corrupt).is_err(),
        "a corrupted state is rejected"
    );
}

#[test]
fn bad_values_are_errors_not_crashes() {
    let fmu = Fmu::load();
    let mut instance = fmu.instance();
    assert!(instance
        .set_real(&[fmu.vr("gains.k1")], &[f64::NAN])
        .is_err());
    let mut instance = fmu.instance();
    instance
        .set_real(&[fmu.vr("gains.k2")], &[0.5])
        .expect("checked later");
    instance.setup_experiment(None, 0.0, None).expect("setup");
    instance.enter_initialization_mode().expect("enter");
    assert!(
        instance.exit_initialization_mode().is_err(),
        "k2 < 1 is rejected"
    );
}
