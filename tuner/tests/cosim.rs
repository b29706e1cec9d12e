//! `wmr-tuner optimize --plant PATH.fmu`: the controller FMU co-simulated with a plant FMU.
//! With our WmrPlant the tuning is the monolithic one bit for bit; a plant that does not fit
//! is rejected before any run, naming the variable; and against a foreign plant (heavier, with
//! motor lag, other names: `foreign_plant/`) the tuner adapts the gains to it.

mod common;
mod foreign_plant;

use std::path::{Path, PathBuf};

use wmr_tuner::closed_loop::ClosedLoop;
use wmr_tuner::config::Config;
use wmr_tuner::fmu::cosim::{CoSimulation, PlantFmu};
use wmr_tuner::fmu::{Controller, Fmu};
use wmr_tuner::presets::Scenario;
use wmr_tuner::tuning::{tune, tune_loop};

fn fmu_dir() -> PathBuf {
    common::fmu_path()
        .parent()
        .expect("the FMU is in a folder")
        .to_path_buf()
}

/// The circle study against the foreign plant: its initial state mapped to the plant's names.
fn foreign_config(extra: &str) -> String {
    format!(
        "{}\n[initial]\nx0 = -0.5\ny0 = -0.5\ntheta0 = -0.7\n{}{extra}",
        Scenario::Circle.toml(),
        foreign_plant::MAPPING
    )
}

/// `wmr-tuner --fmu FMU optimize ARGS`: exit code, stdout, stderr.
fn optimize(args: &[&str]) -> (Option<i32>, String, String) {
    let fmu = common::fmu_path();
    let mut all = vec!["--fmu", fmu.to_str().unwrap(), "optimize", "--quiet"];
    all.extend_from_slice(args);
    let out = common::tuner(&all);
    (
        out.status.code(),
        String::from_utf8_lossy(&out.stdout).into_owned(),
        String::from_utf8_lossy(&out.stderr).into_owned(),
    )
}

fn without_elapsed(json: &str) -> serde_json::Value {
    let mut value: serde_json::Value = serde_json::from_str(json).expect("the report is JSON");
    value
        .as_object_mut()
        .expect("an object")
        .remove("elapsed")
        .expect("the report has its wall time");
    value
}

#[test]
fn with_wmr_plant_the_tuning_is_the_monolithic_one_bit_for_bit() {
    let dir = tempfile::tempdir().unwrap();
    let plant = fmu_dir().join("WmrPlant.fmu");
    // A robot heavier than the controller's model, simulated at another step: the config
    // means the same to WmrPlant (plant.* is its robot.*) as to the monolithic FMU.
    let config = dir.path().join("heavier.toml");
    std::fs::write(
        &config,
        format!(
            "{}\n[plant]\nm = 55.0\nJ = 6.0\n[simulation]\nstep_size = 0.02\n",
            Scenario::Spiral.toml()
        ),
    )
    .unwrap();
    let run = |log: &Path, extra: &[&str]| {
        let mut args = vec![
            "--config",
            config.to_str().unwrap(),
            "--max-iterations",
            "3",
            "--json",
            "--log",
            log.to_str().unwrap(),
        ];
        args.extend_from_slice(extra);
        let (code, stdout, stderr) = optimize(&args);
        assert_eq!(code, Some(0), "{stderr}");
        (
            without_elapsed(&stdout),
            std::fs::read_to_string(log).unwrap(),
        )
    };
    let (monolithic, monolithic_log) = run(&dir.path().join("mono.csv"), &[]);
    let (split, split_log) = run(
        &dir.path().join("split.csv"),
        &["--plant", plant.to_str().unwrap()],
    );
    // serde_json keeps every f64 exactly (shortest round trip), so equal JSON is equal bits.
    assert_eq!(split, monolithic);
    assert_eq!(split_log, monolithic_log);
    // Something was tuned: the comparison is not of two empty reports.
    assert_eq!(monolithic["iterations"], 3);
    assert_ne!(monolithic["scheme1"]["gains"], monolithic["start"]["gains"]);
    assert!(monolithic_log.lines().count() > 3);
}

/// Writes `text` as a config and runs `optimize --config` on it against `plant`.
fn rejected(dir: &Path, plant: &Path, text: &str) -> String {
    let config = dir.join("study.toml");
    std::fs::write(&config, text).unwrap();
    let (code, stdout, stderr) = optimize(&[
        "--config",
        config.to_str().unwrap(),
        "--plant",
        plant.to_str().unwrap(),
        "--max-iterations",
        "1",
    ]);
    assert_eq!(code, Some(1), "expected a rejection: {stdout}{stderr}");
    assert_eq!(stdout, "", "nothing may run before the rejection");
    stderr
}

#[test]
fn a_plant_that_does_not_fit_is_rejected_before_any_run_naming_the_variable() {
    let dir = tempfile::tempdir().unwrap();
    let md = foreign_plant::model_description();
    let plant = foreign_plant::fmu(dir.path(), "heavy", &md);
    let good = foreign_config("");

    // Our names, not mapped: the plant has none of them.
    let e = rejected(dir.path(), &plant, Scenario::Circle.toml());
    assert!(
        e.contains("heavy.fmu: no variable \"tau1\" (mapped from tau1)")
            && e.contains("[plant_fmu]"),
        "{e}"
    );
    // An input mapped to an output.
    let e = rejected(
        dir.path(),
        &plant,
        &good.replace("tau1 = \"torque_left\"", "tau1 = \"applied_left\""),
    );
    assert!(
        e.contains(
            "variable \"applied_left\" (mapped from tau1) has causality local, must be input"
        ),
        "{e}"
    );
    // An output that is not one.
    let local = foreign_plant::fmu(
        dir.path(),
        "local",
        &md.replace(
            r#"name="pos_y" valueReference="3" causality="output""#,
            r#"name="pos_y" valueReference="3" causality="local""#,
        ),
    );
    let e = rejected(dir.path(), &local, &good);
    assert!(
        e.contains("variable \"pos_y\" (mapped from y) has causality local, must be output"),
        "{e}"
    );
    // A mapped parameter the plant lacks, and one that is not a parameter.
    let e = rejected(
        dir.path(),
        &plant,
        &good.replace("\"x_start\"", "\"x_begin\""),
    );
    assert!(
        e.contains("no variable \"x_begin\" (mapped from initial.x0)"),
        "{e}"
    );
    let e = rejected(
        dir.path(),
        &plant,
        &good.replace("\"heading_start\"", "\"applied_right\""),
    );
    assert!(
        e.contains(
            "variable \"applied_right\" (mapped from initial.theta0) has causality local, must be \
             parameter"
        ),
        "{e}"
    );
    let e = rejected(
        dir.path(),
        &plant,
        &good.replace("v = \"speed\"", "v = \"mass\""),
    );
    assert!(
        e.contains("variable \"mass\" (mapped from v) has causality parameter, must be output"),
        "{e}"
    );
    // A config parameter neither FMU has.
    let e = rejected(
        dir.path(),
        &plant,
        &format!("{good}\n[robot]\nwheels = 3\n"),
    );
    assert!(
        e.contains("unknown field `robot.wheels`: neither the controller FMU"),
        "{e}"
    );
    // The robust tuning samples our plant model's parameters, not a foreign plant's.
    let config = dir.path().join("robust.toml");
    std::fs::write(&config, &good).unwrap();
    let (code, stdout, stderr) = optimize(&[
        "--config",
        config.to_str().unwrap(),
        "--plant",
        plant.to_str().unwrap(),
        "--robust",
    ]);
    assert_eq!((code, stdout.as_str()), (Some(1), ""), "{stderr}");
    assert!(
        stderr.contains("--robust is not available with --plant"),
        "{stderr}"
    );
    // One instance per process: not on several threads.
    let once = foreign_plant::fmu(
        dir.path(),
        "once",
        &md.replace(
            r#"canHandleVariableCommunicationStepSize="true"/>"#,
            r#"canHandleVariableCommunicationStepSize="true" canBeInstantiatedOnlyOncePerProcess="true"/>"#,
        ),
    );
    let e = rejected(dir.path(), &once, &good);
    assert!(
        e.contains("once.fmu can be instantiated only once per process")
            && e.contains("--threads 1"),
        "{e}"
    );
    // Model Exchange only.
    let me = foreign_plant::fmu(
        dir.path(),
        "me",
        &md.replace(
            r#"<CoSimulation modelIdentifier="HeavyLagPlant" canHandleVariableCommunicationStepSize="true"/>"#,
            r#"<ModelExchange modelIdentifier="HeavyLagPlant"/>"#,
        ),
    );
    let e = rejected(dir.path(), &me, &good);
    assert!(
        e.contains("me.fmu has no Co-Simulation interface (it is Model Exchange only)"),
        "{e}"
    );
    // Another FMI version.
    let v1 = foreign_plant::fmu(
        dir.path(),
        "v1",
        &md.replace(r#"fmiVersion="2.0""#, r#"fmiVersion="1.0""#),
    );
    let e = rejected(dir.path(), &v1, &good);
    assert!(
        e.contains("v1.fmu is FMI 1.0, must be FMI 2.0 or 3.0"),
        "{e}"
    );
    // A value the plant itself refuses at its initialisation (a parameter of its own, by the
    // same name: unmapped).
    let e = rejected(
        dir.path(),
        &plant,
        &format!("{good}\n[simulation]\nmotor_lag = 0.0\n"),
    );
    assert!(
        e.contains("the plant FMU") && e.contains("refused the values") && e.contains("motor_lag"),
        "{e}"
    );
}

#[test]
fn against_a_heavier_lagging_plant_the_tuner_adapts_the_gains() {
    let dir = tempfile::tempdir().unwrap();
    let md = foreign_plant::model_description();
    let path = foreign_plant::fmu(dir.path(), "heavy", &md);
    // A bounded budget keeps the test short; ours converges well within it.
    let budget = "\n[optimizer]\nmax_iterations = 60\n";
    let config = Config::from_toml(&foreign_config(budget), "foreign.toml").unwrap();
    let controller = Fmu::load(&fmu_dir().join("WmrController.fmu")).unwrap();
    let plant = PlantFmu::load(&path, &config.plant_fmu).unwrap();
    let foreign = CoSimulation::new(&controller, &plant, &config, Controller::ModelBased).unwrap();

    let monolithic = Fmu::load(&common::fmu_path()).unwrap();
    let circle = Config::from_toml(
        &format!("{}{budget}", Scenario::Circle.toml()),
        "circle.toml",
    )
    .unwrap();
    let ours = tune(&monolithic, &circle, None, |_| {}).unwrap();
    let theirs = tune_loop(&foreign, &config, None, |_| {}).unwrap();
    let ours1 = ours.scheme1.expect("gains for our robot");
    let theirs1 = theirs.scheme1.expect("gains for the foreign plant");

    // Each scheme is reported as run on its own plant: the foreign one keeps its limits there.
    assert!(
        theirs1.keeps_limits && theirs1.metrics.settled,
        "{theirs1:?}"
    );
    assert_ne!(theirs1.gains, ours1.gains);
    // Our gains on the foreign plant: they break its torque limits or settle later.
    let ours_there = foreign.run_on(&ours1.gains, None).unwrap();
    eprintln!(
        "foreign plant: its gains {:?} t_s {} tau {}/{}; ours {:?} t_s {} tau {}/{}",
        theirs1.gains,
        theirs1.metrics.settling_time,
        theirs1.metrics.tau1_max,
        theirs1.metrics.tau2_max,
        ours1.gains,
        ours_there.settling_time,
        ours_there.tau1_max,
        ours_there.tau2_max
    );
    assert!(
        !ours_there.keeps_limits() || ours_there.settling_time > theirs1.metrics.settling_time,
        "our gains on the foreign plant: {ours_there:?}"
    );
    // The plant matters: the same gains run differently on it than on our robot.
    assert_ne!(ours_there, ours1.metrics);
}
