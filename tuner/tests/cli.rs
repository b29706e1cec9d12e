//! End-to-end tests of the command line against the packaged FMU.

mod common;

use common::{tuner, tuner_ok};
use serde_json::Value;

fn json(text: &str) -> Value {
    serde_json::from_str(text).unwrap_or_else(|e| panic!("not JSON ({e}):\n{text}"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

#[test]
fn optimize_on_a_small_budget_keeps_the_limit_and_beats_the_defaults() {
    let dir = tempfile::tempdir().unwrap();
    let log = dir.path().join("iterations.csv");
    let out = tuner_ok(&[
        "optimize",
        "--scenario",
        "circle",
        "--max-iterations",
        "5",
        "--quiet",
        "--json",
        "--log",
        log.to_str().unwrap(),
    ]);
    let result = json(&out);
    let limits = &result["torque_limits"];
    let s1 = &result["scheme1"];
    let m1 = &s1["metrics"];
    assert_eq!(s1["keeps_limits"], true, "{result:#}");
    assert!(f(&m1["tau1_max"]) <= f(&limits[0]));
    assert!(f(&m1["tau2_max"]) <= f(&limits[1]));
    let start = f(&result["start"]["metrics"]["settling_time"]);
    assert!(
        f(&m1["settling_time"]) < start,
        "scheme 1 t_s {} is not below the default gains' {start}",
        m1["settling_time"]
    );
    assert_eq!(result["iterations"], 5);
    // The paper's scheme 2 is scheme 1 rounded to one decimal.
    for (a, b) in s1["gains"]
        .as_array()
        .unwrap()
        .iter()
        .zip(result["scheme2_rounded"]["gains"].as_array().unwrap())
    {
        assert!((f(a) - f(b)).abs() <= 0.05 + 1e-12, "{a} vs {b}");
        assert!(((f(b) * 10.0).round() - f(b) * 10.0).abs() < 1e-9);
    }

    let text = std::fs::read_to_string(&log).unwrap();
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), 1 + 6, "header and iterations 0..=5:\n{text}");
    assert!(lines[0].starts_with("iteration,phase,event,k1,k2,k3,rho1,rho2"));
    assert!(lines[1].starts_with("0,"));
}

#[test]
fn thread_count_does_not_change_any_number() {
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: &str| {
        let log = dir.path().join(format!("it{threads}.jsonl"));
        let out = tuner_ok(&[
            "optimize",
            "--scenario",
            "spiral",
            "--max-iterations",
            "6",
            "--threads",
            threads,
            "--quiet",
            "--json",
            "--log",
            log.to_str().unwrap(),
        ]);
        let mut result = json(&out);
        // Wall time and the pool size are the only fields allowed to differ.
        let object = result.as_object_mut().unwrap();
        assert_eq!(
            object.remove("threads").unwrap(),
            threads.parse::<u64>().unwrap()
        );
        object.remove("elapsed");
        (result, std::fs::read_to_string(log).unwrap())
    };
    let (one, log_one) = run("1");
    let (two, log_two) = run("2");
    assert_eq!(one, two);
    assert_eq!(log_one, log_two);
}

#[test]
fn simulate_writes_the_time_series_and_prints_metrics() {
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("run.csv");
    let out = tuner_ok(&[
        "simulate",
        "--scenario",
        "circle",
        "--controller",
        "backstepping",
        "--out",
        csv.to_str().unwrap(),
        "--json",
    ]);
    let report = json(&out);
    assert_eq!(report["controller"], "backstepping");
    assert_eq!(report["samples"], 8001);
    let text = std::fs::read_to_string(&csv).unwrap();
    let mut lines = text.lines();
    assert_eq!(
        lines.next().unwrap(),
        "t,x,y,theta,xd,yd,thetad,xe,ye,thetae,v,w,tau1,tau2"
    );
    let rows: Vec<Vec<f64>> = lines
        .map(|l| l.split(',').map(|v| v.parse().unwrap()).collect())
        .collect();
    assert_eq!(rows.len(), 8001);
    assert_eq!(rows[0][0], 0.0);
    assert_eq!(rows[8000][0], 80.0);
    // The metrics are the maxima of the written signals.
    let peak = |col: usize| rows.iter().map(|r| r[col].abs()).fold(0.0, f64::max);
    let m = &report["metrics"];
    assert!((peak(7) - f(&m["xe_max"])).abs() < 1e-12);
    assert!((peak(10) - f(&m["v_max"])).abs() < 1e-12);
    assert!(
        f(&m["tau1_max"]) > 100.0,
        "the deadbeat baseline makes large torques"
    );
}

#[test]
fn simulate_accepts_gains_and_a_config_file() {
    let out = tuner_ok(&[
        "simulate",
        "--config",
        "tuner/configs/parabolic.toml",
        "--gains",
        "16.7,12.3,25.1,13.4,20.4",
    ]);
    assert!(out.contains("scenario parabolic"), "{out}");
    assert!(out.contains("16.700000"), "{out}");
}

/// `optimize --method M --json` on a small budget, as JSON.
fn global_run(method: &str, scenario: &str, extra: &[&str]) -> Value {
    let mut args = vec![
        "optimize",
        "--scenario",
        scenario,
        "--method",
        method,
        "--quiet",
        "--json",
    ];
    args.extend_from_slice(extra);
    json(&tuner_ok(&args))
}

#[test]
fn global_methods_are_never_worse_than_the_gradient_method_and_keep_the_limits() {
    for method in ["cmaes", "multistart"] {
        for scenario in ["circle", "parabolic"] {
            let result = global_run(method, scenario, &["--budget", "150", "--seed", "4"]);
            let limits = [
                f(&result["torque_limits"][0]),
                f(&result["torque_limits"][1]),
            ];
            let gradient = &result["scheme1"]["metrics"];
            let global = &result["global"];
            let scheme = &global["scheme"];
            let m = &scheme["metrics"];
            assert_eq!(result["method"], method);
            assert_eq!(
                scheme["keeps_limits"], true,
                "{method} {scenario}: {global:#}"
            );
            // The exact test, no tolerance.
            assert!(f(&m["tau1_max"]) <= limits[0]);
            assert!(f(&m["tau2_max"]) <= limits[1]);
            assert!(f(&scheme["gains"][1]) >= 1.0, "k2 >= 1");
            let objective = |m: &Value| f(&m["settling_time"]) + f(&m["band_ratio"]).max(1.0).ln();
            assert!(
                objective(m) <= objective(gradient),
                "{method} {scenario}: {} > {}",
                objective(m),
                objective(gradient)
            );
            let spent = global["evaluations"].as_u64().unwrap();
            assert!(
                spent <= 150,
                "{method}: {spent} simulations for a budget of 150"
            );
            assert_eq!(
                global["total_evaluations"].as_u64().unwrap(),
                spent + result["evaluations"].as_u64().unwrap()
            );
            assert_eq!(global["candidates"][0]["source"]["kind"], "gradient");
        }
    }
}

#[test]
fn a_global_search_is_reproducible_and_independent_of_the_thread_count() {
    let dir = tempfile::tempdir().unwrap();
    for method in ["cmaes", "multistart"] {
        let run = |threads: &str, seed: &str| {
            let log = dir.path().join(format!("{method}{threads}{seed}.csv"));
            let mut result = global_run(
                method,
                "spiral",
                &[
                    "--budget",
                    "120",
                    "--seed",
                    seed,
                    "--threads",
                    threads,
                    "--log",
                    log.to_str().unwrap(),
                ],
            );
            // Wall time and the pool size are the only fields allowed to differ.
            for key in ["threads", "elapsed"] {
                result.as_object_mut().unwrap().remove(key);
                result["global"].as_object_mut().unwrap().remove(key);
            }
            (result, std::fs::read_to_string(log).unwrap())
        };
        let (one, log_one) = run("1", "9");
        let (two, log_two) = run("2", "9");
        assert_eq!(one, two, "{method}");
        assert_eq!(log_one, log_two, "{method}");
        assert!(log_one.starts_with("stage,run,step,evaluations"));
        assert!(log_one
            .lines()
            .nth(1)
            .unwrap()
            .starts_with("reference,0,0,"));
        let (other, _) = run("2", "10");
        assert_ne!(one["global"]["runs"], other["global"]["runs"], "{method}");
    }
}

#[test]
fn a_zero_budget_is_a_usage_error() {
    let out = tuner(&[
        "optimize",
        "--scenario",
        "circle",
        "--method",
        "cmaes",
        "--budget",
        "0",
    ]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("the budget must be at least 1 simulation"),
        "{stderr}"
    );
}

#[test]
fn budget_without_a_global_method_is_a_usage_error() {
    let out = tuner(&["optimize", "--scenario", "circle", "--budget", "100"]);
    assert_eq!(out.status.code(), Some(2));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("--method multistart or --method cmaes"),
        "{stderr}"
    );
}

#[test]
fn the_human_summary_names_the_global_scheme_and_its_cost() {
    let out = tuner_ok(&[
        "optimize",
        "--scenario",
        "circle",
        "--method",
        "multistart",
        "--budget",
        "60",
        "--quiet",
    ]);
    assert!(out.contains("scheme 1"), "{out}");
    assert!(out.contains("global"), "{out}");
    assert!(out.contains("(budget 60, seed 1)"), "{out}");
}

#[test]
fn a_bad_config_is_rejected_before_any_simulation() {
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("bad.toml");
    std::fs::write(&config, "[limits]\nv_cm2 = 1.6\n").unwrap();
    let fmu = common::fmu_path();
    let out = tuner(&[
        "--fmu",
        fmu.to_str().unwrap(),
        "optimize",
        "--config",
        config.to_str().unwrap(),
        "--json",
    ]);
    assert_eq!(out.status.code(), Some(1));
    assert!(out.stdout.is_empty(), "no result: nothing ran");
    // The FMU's rule, with the file it came from.
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains(&format!(
            "{}: limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5",
            config.display()
        )),
        "{stderr}"
    );
}

#[test]
fn bad_gains_on_the_command_line_are_rejected_with_the_rule() {
    let out = tuner(&[
        "optimize",
        "--scenario",
        "circle",
        "--gains",
        "2,0.5,10,1,1",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("gains.k2 = 0.5 must be in [1, 100]"),
        "{stderr}"
    );
}

#[test]
fn a_missing_fmu_says_how_to_build_it() {
    let out = tuner(&[
        "--fmu",
        "/nonexistent/WmrTracking.fmu",
        "simulate",
        "--scenario",
        "circle",
    ]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("cargo xtask bundle"), "{stderr}");
    assert!(stderr.contains("/nonexistent/WmrTracking.fmu"), "{stderr}");
}

#[test]
fn usage_errors_exit_with_two() {
    let out = tuner(&["optimize", "--scenario", "ellipse"]);
    assert_eq!(out.status.code(), Some(2));
}

/// A small FMI 2.0 description, for the bad FMUs the tests below make.
const GOOD_DESCRIPTION: &str = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n\
<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"{g}\">\n  \
<CoSimulation modelIdentifier=\"M\"/>\n  <ModelVariables/>\n  <ModelStructure/>\n\
</fmiModelDescription>\n";

/// Writes a zip archive of `entries`, names as given (absolute or with `..` too).
fn write_zip(path: &std::path::Path, entries: &[(&str, &[u8])]) {
    use std::io::Write;
    let mut zip = zip::ZipWriter::new(std::fs::File::create(path).unwrap());
    for (name, data) in entries {
        zip.start_file(*name, zip::write::SimpleFileOptions::default())
            .unwrap();
        zip.write_all(data).unwrap();
    }
    zip.finish().unwrap();
}

/// Each kind of bad FMU file: its name, how to make it, and what the line says after
/// `cannot import FMU PATH: ` (the Python driver's words too, python/tests/test_bad_input.py).
fn bad_fmus(dir: &std::path::Path) -> Vec<(std::path::PathBuf, &'static str)> {
    let description = GOOD_DESCRIPTION.as_bytes();
    let library: &[u8] = &[b'x'; 4000];
    let path = |name: &str| dir.join(format!("{name}.fmu"));
    std::fs::write(path("not_a_zip"), "this is a text file, not an FMU\n").unwrap();
    write_zip(
        &path("truncated"),
        &[
            ("modelDescription.xml", description),
            ("binaries/linux64/M.so", library),
        ],
    );
    let whole = std::fs::read(path("truncated")).unwrap();
    std::fs::write(path("truncated"), &whole[..whole.len() / 2]).unwrap();
    let unclosed = GOOD_DESCRIPTION.replace("</fmiModelDescription>", "");
    write_zip(
        &path("not_well_formed"),
        &[("modelDescription.xml", unclosed.as_bytes())],
    );
    write_zip(
        &path("absolute_path"),
        &[
            ("modelDescription.xml", description),
            ("/tmp/wmr-escaped.txt", b"x"),
        ],
    );
    write_zip(
        &path("dot_dot"),
        &[
            ("modelDescription.xml", description),
            ("resources/../../escaped.txt", b"x"),
        ],
    );
    let entities = format!(
        "<?xml version=\"1.0\"?>\n<!DOCTYPE fmiModelDescription [\n  <!ENTITY a \"aaaaaaaaaa\">\n]>\n{}<!-- &a; -->",
        GOOD_DESCRIPTION.split_once('\n').unwrap().1
    );
    write_zip(
        &path("entities"),
        &[("modelDescription.xml", entities.as_bytes())],
    );
    write_zip(&path("no_description"), &[("binaries/linux64/M.so", b"x")]);
    vec![
        (path("not_a_zip"), "it is not a zip archive (an FMU is one)"),
        (path("truncated"), "its zip archive is truncated or damaged"),
        (
            path("not_well_formed"),
            "modelDescription.xml is not well-formed XML: ",
        ),
        (
            path("absolute_path"),
            "archive entry \"/tmp/wmr-escaped.txt\" has an absolute path: refused",
        ),
        (
            path("dot_dot"),
            "archive entry \"resources/../../escaped.txt\" leaves the archive (\"..\"): refused",
        ),
        (
            path("entities"),
            "modelDescription.xml has a document type declaration (<!DOCTYPE>, which can \
             declare entities): refused, entities are never expanded",
        ),
        (
            path("no_description"),
            "there is no modelDescription.xml in its archive",
        ),
    ]
}

/// The one line of stderr of a failed run, checked to be one line and exit code 1.
fn one_line_error(out: &std::process::Output) -> String {
    assert_eq!(out.status.code(), Some(1), "{out:?}");
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(stderr.lines().count(), 1, "not one line:\n{stderr}");
    stderr
}

#[test]
fn a_bad_fmu_file_is_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    for (bad, says) in bad_fmus(dir.path()) {
        let out = tuner(&[
            "--fmu",
            bad.to_str().unwrap(),
            "simulate",
            "--scenario",
            "circle",
        ]);
        let line = one_line_error(&out);
        let expected = format!("error: cannot import FMU {}: {says}", bad.display());
        assert!(line.starts_with(&expected), "{line}\nexpected: {expected}");
    }
    assert!(!dir.path().parent().unwrap().join("escaped.txt").exists());
}

#[test]
fn a_bad_plant_or_controller_fmu_is_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    let bads = bad_fmus(dir.path());
    let (truncated, says) = &bads[1];
    let truncated = truncated.to_str().unwrap();
    let fmu = common::fmu_path();
    let plant = fmu.parent().unwrap().join("WmrPlant.fmu");
    let simulate_with = |more: &[&str]| {
        let mut args = vec![
            "--fmu",
            fmu.to_str().unwrap(),
            "simulate",
            "--scenario",
            "circle",
        ];
        args.extend_from_slice(more);
        one_line_error(&tuner(&args)).trim_end().to_owned()
    };
    assert_eq!(
        simulate_with(&["--plant", truncated]),
        format!("error: cannot import plant FMU {truncated}: {says}")
    );
    assert_eq!(
        simulate_with(&[
            "--plant",
            plant.to_str().unwrap(),
            "--controller-fmu",
            truncated
        ]),
        format!("error: the controller FMU: cannot import FMU {truncated}: {says}")
    );
}

#[test]
fn no_fmu_at_the_default_location_is_one_line_naming_where_it_looked() {
    let dir = tempfile::tempdir().unwrap();
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_wmr-tuner"))
        .args(["simulate", "--scenario", "circle"])
        .current_dir(dir.path())
        .env_remove("WMR_FMU")
        .output()
        .unwrap();
    let line = one_line_error(&out);
    let first = dir.path().join("target/fmu/WmrTracking.fmu");
    assert!(
        line.starts_with(&format!(
            "error: no FMU found (the default location): tried {}, ",
            first.display()
        )),
        "{line}"
    );
    assert!(
        line.trim_end()
            .ends_with("or pass --fmu PATH or set WMR_FMU"),
        "{line}"
    );
}

#[test]
fn an_unreadable_config_is_one_line_without_its_cause_twice() {
    let out = tuner(&["simulate", "--config", "/nonexistent/study.toml"]);
    let line = one_line_error(&out);
    assert_eq!(
        line.trim_end(),
        "error: cannot read config /nonexistent/study.toml: No such file or directory (os error 2)"
    );
}

#[test]
fn reference_writes_the_committed_example_and_bad_waypoints_get_one_line() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("lane-change.csv");
    let run = tuner(&[
        "reference",
        "--waypoints",
        "tuner/paths/lane-change.txt",
        "--speed",
        "0.3",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(run.status.success(), "{run:?}");
    let paths = common::workspace().join("tuner/paths");
    for name in ["lane-change.csv", "lane-change.toml"] {
        let written = std::fs::read(dir.path().join(name)).unwrap();
        assert!(
            written == std::fs::read(paths.join(name)).unwrap(),
            "{name}"
        );
    }
    let printed = String::from_utf8(run.stdout).unwrap();
    assert_eq!(
        printed,
        std::fs::read_to_string(paths.join("lane-change.report")).unwrap()
    );

    let waypoints = dir.path().join("route.txt");
    std::fs::write(&waypoints, "0 0\n1 0\n2 0\n1 0\n").unwrap();
    let bad = tuner(&[
        "reference",
        "--waypoints",
        waypoints.to_str().unwrap(),
        "--speed",
        "0.3",
        "--out",
        dir.path().join("route.csv").to_str().unwrap(),
    ]);
    assert_eq!(bad.status.code(), Some(1));
    let err = String::from_utf8(bad.stderr).unwrap();
    assert_eq!(
        err,
        format!(
            "error: {}: line 3: the path reverses at this waypoint (a cusp), which no speed \
             above 0 can drive\n",
            waypoints.display()
        )
    );
    assert!(!dir.path().join("route.csv").exists());
    let zero = tuner(&[
        "reference",
        "--waypoints",
        "tuner/paths/lane-change.txt",
        "--speed",
        "-1",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert_eq!(zero.status.code(), Some(1));
    assert_eq!(
        String::from_utf8(zero.stderr).unwrap(),
        "error: --speed -1: must be a finite number above 0\n"
    );
}

/// A table sampling the circle's ramp (vd = 0.2 m/s, ωd = 0.1 rad/s) every 0.5 s up to 10 s,
/// with a header and comments, as a user would write one.
fn circle_table(path: &std::path::Path) {
    let mut text = String::from("# the circle, tabulated\nt,vd,wd\n");
    for i in 0..=20 {
        text.push_str(&format!("{}, 0.2, 0.1  # row {i}\n", f64::from(i) * 0.5));
    }
    std::fs::write(path, text).unwrap();
}

#[test]
fn a_table_reference_runs_to_its_last_sample_from_a_config_or_the_command_line() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::create_dir(dir.path().join("tables")).unwrap();
    circle_table(&dir.path().join("tables/circle.csv"));
    let config = dir.path().join("tabled.toml");
    std::fs::write(
        &config,
        "name = \"tabled\"\n[limits]\ntau1_max = 2.0\ntau2_max = 2.0\n\
         [reference]\ntable = \"tables/circle.csv\"  # relative to this file\n",
    )
    .unwrap();
    let ramp = dir.path().join("ramp.toml");
    std::fs::write(
        &ramp,
        "name = \"ramp\"\n[simulation]\nstop_time = 10.0\n[limits]\ntau1_max = 2.0\n\
         tau2_max = 2.0\n[reference]\nvd0 = 0.2\nwd0 = 0.1\n",
    )
    .unwrap();
    let run = |args: &[&str]| {
        let mut all = vec!["simulate", "--json"];
        all.extend_from_slice(args);
        json(&tuner_ok(&all))
    };
    let from_config = run(&["--config", config.to_str().unwrap()]);
    let from_flag = run(&[
        "--scenario",
        "circle",
        "--reference",
        dir.path().join("tables/circle.csv").to_str().unwrap(),
    ]);
    let ramp = run(&["--config", ramp.to_str().unwrap()]);
    // The table's last sample is the stop time: 10 s on the 0.01 s grid.
    assert_eq!(from_config["samples"], 1001);
    assert_eq!(from_flag["samples"], 1001);
    assert_eq!(from_config["metrics"], from_flag["metrics"]);
    // A table sampling a ramp is the ramp (PCHIP of constants is the constant).
    let (a, b) = (&from_config["metrics"], &ramp["metrics"]);
    for (name, value) in a.as_object().unwrap() {
        if let Some(x) = value.as_f64() {
            let y = f(&b[name]);
            assert!(
                (x - y).abs() <= 1e-12 * x.abs().max(y.abs()),
                "{name}: {x} vs {y}"
            );
        } else {
            assert_eq!(value, &b[name], "{name}");
        }
    }
}

#[test]
fn every_method_tunes_on_a_table() {
    let fmu = common::fmu_path();
    let plant = fmu.parent().unwrap().join("WmrPlant.fmu");
    let reference = "tuner/paths/lane-change.toml";
    // The robot starts near the path's start (the paper's initial offset makes runs diverge on
    // some sampled plants, a result, but here every run is to succeed).
    let dir = tempfile::tempdir().unwrap();
    let config = dir.path().join("lane.toml");
    std::fs::write(
        &config,
        "name = \"lane\"\n[limits]\ntau1_max = 3\ntau2_max = 3\n\
         [initial]\nx0 = 0.05\ny0 = -0.05\ntheta0 = -1.5\n",
    )
    .unwrap();
    for extra in [
        &["--max-iterations", "2"][..],
        &[
            "--method",
            "multistart",
            "--budget",
            "12",
            "--max-iterations",
            "2",
        ],
        &[
            "--method",
            "cmaes",
            "--budget",
            "12",
            "--max-iterations",
            "2",
        ],
        &["--robust", "--max-iterations", "1"],
        &["--plant", plant.to_str().unwrap(), "--max-iterations", "1"],
    ] {
        let mut args = vec![
            "--fmu",
            fmu.to_str().unwrap(),
            "optimize",
            "--config",
            config.to_str().unwrap(),
            "--reference",
            reference,
            "--quiet",
            "--json",
        ];
        args.extend_from_slice(extra);
        let out = tuner(&args);
        // 3 (nothing found that keeps the limits) is a result, not a failure.
        assert!(
            matches!(out.status.code(), Some(0 | 3)),
            "{extra:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let report = json(&String::from_utf8(out.stdout).unwrap());
        // Every run covered the table (a run past its end would have failed).
        assert_eq!(report["failed_runs"], 0, "{extra:?}: {report:#}");
        assert!(report["evaluations"].as_u64().unwrap() > 1, "{extra:?}");
    }
}

#[test]
fn the_ci_gate_runs_on_a_table() {
    let out = tuner(&[
        "--fmu",
        common::fmu_path().to_str().unwrap(),
        "simulate",
        "--config",
        "examples/ci/gains.toml",
        "--reference",
        "tuner/paths/lane-change.toml",
        "--require",
        "limits,settled",
    ]);
    let line = one_line_error(&out);
    assert!(line.starts_with("error: requirement not met: "), "{line}");
}

/// Each kind of bad table or snippet: its file name, its bytes, and what the one line says.
const BAD_TABLES: [(&str, &[u8], &str); 9] = [
    (
        "decreasing.csv",
        b"t vd wd\n0 0.2 0.1\n2 0.2 0.1\n1 0.2 0.1\n",
        "reference.table line 4: times must increase strictly, but t = 1 follows t = 2",
    ),
    (
        "one-row.csv",
        b"0 0.2 0.1\n",
        "reference.table has 1 row; it needs at least two",
    ),
    (
        "columns.csv",
        b"0 0.2\n1 0.2 0.1\n",
        "reference.table line 1: 2 columns; a row is t vd wd (3 columns) or t vd wd vd_dot \
         wd_dot (5)",
    ),
    (
        "nan.csv",
        b"0 0.2 0.1\n1 nan 0.1\n",
        "reference.table line 2: nan is not a finite number",
    ),
    (
        "late.csv",
        b"1 0.2 0.1\n3 0.2 0.1\n",
        "reference.table starts at t = 1, after startTime = 0: the table must cover the whole \
         run",
    ),
    (
        "latin1.csv",
        b"t vd wd\n0 0.2 0.1 # \xe9\n",
        "is not UTF-8 text",
    ),
    (
        "nul.csv",
        b"0 0.2 0.1\n1 0.2\x000.1\n",
        "contains a NUL character, which a String parameter cannot hold",
    ),
    (
        "no-table.toml",
        b"[reference]\nxd0 = 0\n",
        "no [reference] table = \"FILE\"",
    ),
    (
        "unknown.toml",
        b"[reference]\ntable = \"late.csv\"\nvd0 = 1\n",
        "unknown field `reference.vd0`: expected table, xd0, yd0, thetad0",
    ),
];

#[test]
fn a_bad_table_is_one_line_naming_it() {
    let dir = tempfile::tempdir().unwrap();
    for (name, bytes, says) in BAD_TABLES {
        let path = dir.path().join(name);
        std::fs::write(&path, bytes).unwrap();
        let out = tuner(&[
            "--fmu",
            common::fmu_path().to_str().unwrap(),
            "simulate",
            "--scenario",
            "circle",
            "--reference",
            path.to_str().unwrap(),
        ]);
        let line = one_line_error(&out);
        assert!(
            line.contains(&path.display().to_string()) && line.trim_end().ends_with(says),
            "{name}: {line}"
        );
    }
    // A table the config names but that is not there; a table too short for the stop time.
    let config = dir.path().join("study.toml");
    for (toml, says) in [
        (
            "[reference]\ntable = \"missing.csv\"\n",
            format!(
                "error: cannot read table {}: No such file or directory",
                dir.path().join("missing.csv").display()
            ),
        ),
        (
            "[simulation]\nstop_time = 5.0\n[reference]\ntable = \"late.csv\"\n",
            format!(
                "error: table {}: reference.table starts at t = 1, after startTime = 0 and \
                 ends at t = 3, before stopTime = 5: the table must cover the whole run",
                dir.path().join("late.csv").display()
            ),
        ),
        (
            "[reference]\ntable = \"late.csv\"\nsource = 1\n",
            format!(
                "error: config {} is not valid TOML for this tool: reference.source = 1 \
                 contradicts reference.table: a table is source 3 (table)",
                config.display()
            ),
        ),
    ] {
        std::fs::write(&config, toml).unwrap();
        let out = tuner(&[
            "--fmu",
            common::fmu_path().to_str().unwrap(),
            "optimize",
            "--config",
            config.to_str().unwrap(),
        ]);
        assert_eq!(one_line_error(&out).trim_end(), says);
    }
}

#[test]
fn several_cases_are_tuned_at_once_each_held_to_its_own_limits() {
    let config = concat!(env!("CARGO_MANIFEST_DIR"), "/configs/all-cases.toml");
    let out = tuner_ok(&[
        "optimize", "--config", config, "--method", "cmaes", "--budget", "120", "--quiet", "--json",
    ]);
    let result = json(&out);
    let names = [
        "circle",
        "spiral",
        "parabolic",
        "lane-change",
        "figure-eight",
    ];
    assert_eq!(result["cases"]["names"], serde_json::json!(names));
    assert_eq!(result["cases"]["simulations_per_evaluation"], 5);
    let scheme = &result["global"]["scheme"];
    let rows = scheme["cases"].as_array().unwrap();
    assert_eq!(rows.len(), 5, "{scheme:#}");
    let limits = [2.0, 3.0, 56.0, 2.0, 2.0];
    let mut worst: f64 = 0.0;
    for (row, limit) in rows.iter().zip(limits) {
        let m = &row["metrics"];
        assert_eq!(row["keeps_limits"], true, "{row:#}");
        assert!(
            f(&m["tau1_max"]) <= limit && f(&m["tau2_max"]) <= limit,
            "{row:#}"
        );
        worst = worst.max(f(&m["settling_time"]));
    }
    assert_eq!(f(&scheme["metrics"]["settling_time"]), worst);
    // The paths end at their last samples (32.4 s and 38.2 s), the scenarios at 80 s.
    assert!(f(&rows[3]["metrics"]["settling_time"]) <= 32.4);
    assert!(f(&rows[4]["metrics"]["settling_time"]) <= 38.2);
}
