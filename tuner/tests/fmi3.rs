//! `wmr-tuner` on the FMI 3.0 FMUs (`target/fmu/fmi3/`): the tuner reads the version from each
//! FMU's description, so the same commands take either. Every result equals the FMI 2.0
//! FMUs' bit for bit: the tuning (gradient, robust, CMA-ES), the simulated series byte for
//! byte, `--plant` with the two versions mixed either way, a bad value's one-line error, and a
//! divergence reported through fmi3DoStep.

mod common;

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

/// `target/fmu/` (FMI 2.0) and `target/fmu/fmi3/` (FMI 3.0).
fn fmu_dirs() -> (PathBuf, PathBuf) {
    let fmi2 = common::fmu_path()
        .parent()
        .expect("the FMU is in a folder")
        .to_path_buf();
    let fmi3 = fmi2.join("fmi3");
    for name in ["WmrTracking", "WmrController", "WmrPlant"] {
        let path = fmi3.join(format!("{name}.fmu"));
        assert!(
            path.is_file(),
            "{} is missing: run `cargo xtask bundle` first",
            path.display()
        );
    }
    (fmi2, fmi3)
}

fn run(fmu: &Path, args: &[&str]) -> Output {
    let mut all = vec!["--fmu", fmu.to_str().unwrap()];
    all.extend_from_slice(args);
    common::tuner(&all)
}

fn ok(out: Output, what: &str) -> String {
    assert!(
        out.status.success(),
        "{what} failed ({}):\n{}",
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}

/// The `--json` report without its wall times (serde_json keeps every f64 exactly, so equal
/// values are equal bits).
fn report(stdout: &str) -> Value {
    fn strip(value: &mut Value) {
        match value {
            Value::Object(map) => {
                map.remove("elapsed");
                map.values_mut().for_each(strip);
            }
            Value::Array(items) => items.iter_mut().for_each(strip),
            _ => {}
        }
    }
    let mut value: Value = serde_json::from_str(stdout).expect("the report is JSON");
    assert!(value["elapsed"].is_f64(), "the report has its wall time");
    strip(&mut value);
    value
}

/// `optimize ARGS --quiet --json --log LOG` on `fmu`: the report and the iteration log.
fn optimize(fmu: &Path, args: &[&str], log: &Path) -> (Value, String) {
    let mut all = vec![
        "optimize",
        "--quiet",
        "--json",
        "--log",
        log.to_str().unwrap(),
    ];
    all.extend_from_slice(args);
    let stdout = ok(
        run(fmu, &all),
        &format!("optimize {args:?} on {}", fmu.display()),
    );
    (report(&stdout), std::fs::read_to_string(log).unwrap())
}

/// Checks that the tuning did something, so equality is not of two empty reports.
fn assert_tuned(report: &Value, iterations: u64) {
    assert_eq!(report["iterations"], iterations, "{report:#}");
    assert_ne!(report["scheme1"]["gains"], report["start"]["gains"]);
    assert!(report["scheme1"]["metrics"]["settling_time"].is_f64());
}

#[test]
fn the_fmi3_fmu_tunes_to_the_fmi2_gains_and_settling_time_bit_for_bit() {
    let (fmi2, fmi3) = fmu_dirs();
    let dir = tempfile::tempdir().unwrap();
    for (name, args, iterations) in [
        (
            "gradient",
            &["--scenario", "spiral", "--max-iterations", "3"][..],
            3,
        ),
        (
            "robust",
            &["--scenario", "circle", "--robust", "--max-iterations", "6"][..],
            6,
        ),
    ] {
        let (two, two_log) = optimize(
            &fmi2.join("WmrTracking.fmu"),
            args,
            &dir.path().join(format!("{name}2.csv")),
        );
        let (three, three_log) = optimize(
            &fmi3.join("WmrTracking.fmu"),
            args,
            &dir.path().join(format!("{name}3.csv")),
        );
        assert_tuned(&two, iterations);
        assert_eq!(three, two, "{name}: the reports differ");
        assert_eq!(three_log, two_log, "{name}: the iteration logs differ");
        assert!(two_log.lines().count() > 3, "{name}");
        let plants = if name == "robust" { 25 } else { 1 };
        assert_eq!(
            two["plants"], plants,
            "{name}: the runs were on the sampled plants"
        );
    }
}

#[test]
fn a_global_method_on_the_fmi3_fmu_is_the_fmi2_one_bit_for_bit() {
    let (fmi2, fmi3) = fmu_dirs();
    let dir = tempfile::tempdir().unwrap();
    let args = [
        "--scenario",
        "spiral",
        "--method",
        "cmaes",
        "--budget",
        "40",
        "--max-iterations",
        "2",
    ];
    let (two, two_log) = optimize(
        &fmi2.join("WmrTracking.fmu"),
        &args,
        &dir.path().join("2.csv"),
    );
    let (three, three_log) = optimize(
        &fmi3.join("WmrTracking.fmu"),
        &args,
        &dir.path().join("3.csv"),
    );
    assert_eq!(three, two);
    assert_eq!(three_log, two_log);
    assert!(two_log.lines().count() > 3);
}

/// `simulate ARGS --out CSV` on `fmu`: the CSV.
fn simulate(fmu: &Path, args: &[&str], csv: &Path) -> String {
    let mut all = vec!["simulate", "--out", csv.to_str().unwrap()];
    all.extend_from_slice(args);
    ok(
        run(fmu, &all),
        &format!("simulate {args:?} on {}", fmu.display()),
    );
    std::fs::read_to_string(csv).unwrap()
}

const GAINS: [&str; 4] = ["--scenario", "spiral", "--gains", "2.5,8,11,0.4,1.4"];

#[test]
fn simulate_on_the_fmi3_fmu_writes_the_fmi2_csv_byte_for_byte() {
    let (fmi2, fmi3) = fmu_dirs();
    let dir = tempfile::tempdir().unwrap();
    for controller in ["model_based", "backstepping"] {
        let args = [&GAINS[..], &["--controller", controller]].concat();
        let two = simulate(
            &fmi2.join("WmrTracking.fmu"),
            &args,
            &dir.path().join("2.csv"),
        );
        let three = simulate(
            &fmi3.join("WmrTracking.fmu"),
            &args,
            &dir.path().join("3.csv"),
        );
        assert!(two.lines().count() > 8000, "{controller}");
        assert!(two == three, "{controller}: the CSVs differ");
    }
}

#[test]
fn plant_with_the_versions_mixed_either_way_is_the_monolithic_run() {
    let (fmi2, fmi3) = fmu_dirs();
    let dir = tempfile::tempdir().unwrap();
    let monolithic = fmi2.join("WmrTracking.fmu");
    // (controller, plant): FMI 3.0 controller with FMI 2.0 plant, and the other way round.
    let pairs = [
        (fmi3.join("WmrController.fmu"), fmi2.join("WmrPlant.fmu")),
        (fmi2.join("WmrController.fmu"), fmi3.join("WmrPlant.fmu")),
    ];
    let series = simulate(&monolithic, &GAINS, &dir.path().join("mono.csv"));
    // Scheme 2's grid search runs hundreds of co-simulations: a shorter run keeps this cheap.
    let short = config(
        dir.path(),
        "short.toml",
        &format!(
            "{}\n[simulation]\nstop_time = 20.0\n",
            wmr_tuner::presets::Scenario::Spiral.toml()
        ),
    );
    let tuning_args = ["--config", short.to_str().unwrap(), "--max-iterations", "2"];
    let (tuning, tuning_log) =
        optimize(&monolithic, &tuning_args, &dir.path().join("mono_log.csv"));
    assert_tuned(&tuning, 2);
    for (controller, plant) in &pairs {
        let with = [
            "--plant",
            plant.to_str().unwrap(),
            "--controller-fmu",
            controller.to_str().unwrap(),
        ];
        let what = format!("{} with {}", controller.display(), plant.display());
        let split = simulate(
            &monolithic,
            &[&GAINS[..], &with[..]].concat(),
            &dir.path().join("split.csv"),
        );
        assert!(split == series, "simulate, {what}: the CSVs differ");
        let (split, split_log) = optimize(
            &monolithic,
            &[&tuning_args[..], &with[..]].concat(),
            &dir.path().join("split_log.csv"),
        );
        assert_eq!(split, tuning, "optimize, {what}");
        assert_eq!(split_log, tuning_log, "optimize, {what}");
    }
}

/// Writes `text` as `dir/name`.
fn config(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

/// The command fails with exit code 1, nothing on stdout and one line on stderr.
fn one_line_error(out: Output) -> String {
    assert_eq!(out.status.code(), Some(1), "expected a rejection");
    assert!(
        out.stdout.is_empty(),
        "nothing may run before the rejection"
    );
    let stderr = String::from_utf8(out.stderr).unwrap();
    assert_eq!(stderr.lines().count(), 1, "{stderr}");
    stderr
}

#[test]
fn a_bad_value_on_an_fmi3_fmu_is_the_same_one_line_error() {
    let (fmi2, fmi3) = fmu_dirs();
    let dir = tempfile::tempdir().unwrap();
    // The FMU's own rule (the tuner does not check limits itself).
    let bad = config(dir.path(), "bad.toml", "[limits]\nv_cm2 = 1.6\n");
    let bad = bad.to_str().unwrap();
    let expected = format!("error: {bad}: limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5\n");
    for fmu in [fmi2.join("WmrTracking.fmu"), fmi3.join("WmrTracking.fmu")] {
        let simulate = one_line_error(run(&fmu, &["simulate", "--config", bad]));
        assert_eq!(simulate, expected, "simulate on {}", fmu.display());
        let optimize = one_line_error(run(&fmu, &["optimize", "--config", bad, "--quiet"]));
        assert_eq!(optimize, expected, "optimize on {}", fmu.display());
    }
    // A plant parameter out of range, refused by the plant FMU of either version.
    let heavy = config(dir.path(), "negative.toml", "[plant]\nm = -50.0\n");
    let refused = |controller: &Path, plant: &Path| {
        let e = one_line_error(run(
            &fmi2.join("WmrTracking.fmu"),
            &[
                "simulate",
                "--config",
                heavy.to_str().unwrap(),
                "--plant",
                plant.to_str().unwrap(),
                "--controller-fmu",
                controller.to_str().unwrap(),
            ],
        ));
        e.replace(plant.to_str().unwrap(), "PLANT")
    };
    let two = refused(&fmi2.join("WmrController.fmu"), &fmi2.join("WmrPlant.fmu"));
    assert!(
        two.ends_with("the plant FMU PLANT refused the values: robot.m = -50 must be positive\n"),
        "{two}"
    );
    for (controller, plant) in [
        (fmi3.join("WmrController.fmu"), fmi3.join("WmrPlant.fmu")),
        (fmi2.join("WmrController.fmu"), fmi3.join("WmrPlant.fmu")),
    ] {
        assert_eq!(refused(&controller, &plant), two, "{}", plant.display());
    }
}

#[test]
fn an_fmi3_plant_that_does_not_fit_names_the_variable() {
    let (fmi2, fmi3) = fmu_dirs();
    let dir = tempfile::tempdir().unwrap();
    // The FMI 3.0 controller as the plant: tau1 is its output, not an input.
    let config = dir.path().join("circle.toml");
    std::fs::write(&config, wmr_tuner::presets::Scenario::Circle.toml()).unwrap();
    let e = one_line_error(run(
        &fmi2.join("WmrTracking.fmu"),
        &[
            "optimize",
            "--config",
            config.to_str().unwrap(),
            "--plant",
            fmi3.join("WmrController.fmu").to_str().unwrap(),
            "--quiet",
        ],
    ));
    assert!(
        e.contains("variable \"tau1\" (mapped from tau1) has causality output, must be input"),
        "{e}"
    );
}

#[test]
fn a_diverging_fmi3_run_says_so_through_fmi3_do_step() {
    let (fmi2, fmi3) = fmu_dirs();
    let dir = tempfile::tempdir().unwrap();
    let wild = config(dir.path(), "wild.toml", "[backstepping]\nc1 = 1e9\n");
    let args = [
        "simulate",
        "--config",
        wild.to_str().unwrap(),
        "--controller",
        "backstepping",
    ];
    let two = one_line_error(run(&fmi2.join("WmrTracking.fmu"), &args));
    let three = one_line_error(run(&fmi3.join("WmrTracking.fmu"), &args));
    let diverged = "the run diverged after t = 0.01 s";
    assert!(
        two.contains(&format!("{diverged} (fmi2DoStep returned fmi2Discard)")),
        "{two}"
    );
    // fmi3Discard with lastSuccessfulTime, and the FMU's own reason.
    assert!(
        three.contains(&format!("{diverged} (fmi3DoStep returned fmi3Discard)")),
        "{three}"
    );
    assert!(
        three.contains("tau1 = -1.742097e18 is not finite"),
        "{three}"
    );
}
