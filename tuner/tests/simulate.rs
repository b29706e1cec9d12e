//! `wmr-tuner simulate --plant PATH.fmu` (one closed-loop run against someone's plant, the same
//! series as `simulate`), a plant whose library will not load (the missing symbol named, and
//! for libpython's how to preload it), and `simulate --require` as a CI gate: exit 1 with a
//! one-line reason for each broken requirement, 0 when all are met, and the example workflow's
//! own command.

mod common;
mod foreign_plant;

use std::path::{Path, PathBuf};
use std::process::Output;

use serde_json::Value;

fn fmu_dir() -> PathBuf {
    common::fmu_path()
        .parent()
        .expect("the FMU is in a folder")
        .to_path_buf()
}

/// `wmr-tuner --fmu FMU simulate ARGS`.
fn simulate(args: &[&str]) -> Output {
    let fmu = common::fmu_path();
    let mut all = vec!["--fmu", fmu.to_str().unwrap(), "simulate"];
    all.extend_from_slice(args);
    common::tuner(&all)
}

fn text(bytes: &[u8]) -> String {
    String::from_utf8_lossy(bytes).into_owned()
}

/// The run's JSON report, insisting on success.
fn report(args: &[&str]) -> Value {
    let mut all = args.to_vec();
    all.push("--json");
    let out = simulate(&all);
    assert!(
        out.status.success(),
        "simulate {args:?}: {}",
        text(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("the report is JSON")
}

fn metric(report: &Value, name: &str) -> f64 {
    report["metrics"][name]
        .as_f64()
        .unwrap_or_else(|| panic!("no metric {name} in {report}"))
}

/// The circle study with these `[limits]` and `[simulation]` lines.
fn circle_config(dir: &Path, name: &str, limits: &str, simulation: &str) -> PathBuf {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(
        &path,
        format!(
            "name = \"{name}\"\n[reference]\nvd0 = 0.2\nvd1 = 0.0\nwd0 = 0.1\nwd1 = 0.0\n\
             [limits]\n{limits}\n[simulation]\n{simulation}\n"
        ),
    )
    .unwrap();
    path
}

#[test]
fn with_wmr_plant_simulate_writes_the_monolithic_series() {
    let dir = tempfile::tempdir().unwrap();
    let mono = dir.path().join("mono.csv");
    let split = dir.path().join("split.csv");
    let plant = fmu_dir().join("WmrPlant.fmu");
    let base = ["--scenario", "spiral", "--gains", "2.5,8,11,0.4,1.4"];
    let a = report(&[&base[..], &["--out", mono.to_str().unwrap()]].concat());
    let b = report(
        &[
            &base[..],
            &[
                "--out",
                split.to_str().unwrap(),
                "--plant",
                plant.to_str().unwrap(),
            ],
        ]
        .concat(),
    );
    assert_eq!(a["metrics"], b["metrics"]);
    assert_eq!(a["samples"], b["samples"]);
    assert_eq!(b["plant"].as_str(), plant.to_str());
    let (mono, split) = (
        std::fs::read_to_string(mono).unwrap(),
        std::fs::read_to_string(split).unwrap(),
    );
    assert!(mono.lines().count() > 8000, "{}", mono.lines().count());
    assert_eq!(
        mono.lines().next(),
        split.lines().next(),
        "the same columns"
    );
    for (row, (m, s)) in mono.lines().zip(split.lines()).enumerate() {
        assert_eq!(m, s, "row {row} differs");
    }
}

#[test]
fn simulate_against_a_foreign_plant_uses_the_configs_mapping() {
    let dir = tempfile::tempdir().unwrap();
    let plant = foreign_plant::fmu(dir.path(), "heavy", &foreign_plant::model_description());
    let config = dir.path().join("foreign.toml");
    std::fs::write(
        &config,
        format!(
            "{}\n[initial]\nx0 = -0.5\ny0 = -0.5\ntheta0 = -0.7\n{}",
            wmr_tuner::presets::Scenario::Circle.toml(),
            foreign_plant::MAPPING
        ),
    )
    .unwrap();
    let own = report(&["--scenario", "circle"]);
    let foreign = report(&[
        "--config",
        config.to_str().unwrap(),
        "--plant",
        plant.to_str().unwrap(),
    ]);
    // The same gains on a heavier robot with motor lag: a different run.
    assert_eq!(own["gains"], foreign["gains"]);
    assert_ne!(metric(&own, "tau1_max"), metric(&foreign, "tau1_max"));
    let unmapped = simulate(&["--scenario", "circle", "--plant", plant.to_str().unwrap()]);
    assert_eq!(unmapped.status.code(), Some(1));
    assert!(
        text(&unmapped.stderr).contains("no variable \"tau1\""),
        "{}",
        text(&unmapped.stderr)
    );
}

#[test]
fn a_plant_needing_libpython_says_to_preload_it() {
    let dir = tempfile::tempdir().unwrap();
    let description = foreign_plant::model_description();
    let python = foreign_plant::fmu_needing(dir.path(), "py", &description, Some("_Py_NoneStruct"));
    let out = simulate(&["--scenario", "circle", "--plant", python.to_str().unwrap()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("cannot load plant FMU"), "{stderr}");
    assert!(stderr.contains("`_Py_NoneStruct`"), "{stderr}");
    assert!(
        stderr.contains("LD_PRELOAD=") && stderr.contains("libpython"),
        "{stderr}"
    );

    let other = foreign_plant::fmu_needing(dir.path(), "blas", &description, Some("dgesv_"));
    let out = simulate(&["--scenario", "circle", "--plant", other.to_str().unwrap()]);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("needs the symbol `dgesv_`"), "{stderr}");
    assert!(!stderr.contains("LD_PRELOAD"), "{stderr}");
}

/// The number after `prefix` in `line` is `expected` (to an ulp or so: serde_json may read the
/// report's figures a last bit off).
fn assert_figure(line: &str, prefix: &str, expected: f64) {
    let (_, rest) = line
        .split_once(prefix)
        .unwrap_or_else(|| panic!("no `{prefix}` in {line}"));
    let value: f64 = rest.split_whitespace().next().unwrap().parse().unwrap();
    assert!(
        (value - expected).abs() <= 1e-12 * expected.abs(),
        "{line}: expected {expected}"
    );
}

/// Exit 1 with a one-line reason on stderr that contains `reason`; the line.
fn assert_gate_fails(args: &[&str], reason: &str) -> String {
    let out = simulate(args);
    let stderr = text(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    let lines: Vec<&str> = stderr.lines().collect();
    assert_eq!(lines.len(), 1, "{stderr}");
    assert!(
        lines[0].starts_with("error: requirement not met: ") && lines[0].contains(reason),
        "{args:?}: {stderr}"
    );
    lines[0].to_owned()
}

#[test]
fn require_fails_on_each_broken_rule_and_passes_otherwise() {
    let dir = tempfile::tempdir().unwrap();
    let roomy = circle_config(dir.path(), "roomy", "tau1_max = 50.0\ntau2_max = 50.0", "");
    let roomy = roomy.to_str().unwrap();
    let run = report(&["--config", roomy]);
    let (ts, tau1, tau2) = (
        metric(&run, "settling_time"),
        metric(&run, "tau1_max"),
        metric(&run, "tau2_max"),
    );
    assert_eq!(run["metrics"]["settled"], true, "{run}");
    assert!(tau1 < 50.0 && tau2 < 50.0, "{run}");

    // Just above the run's own settling time passes, just below fails.
    let above = format!("{}", ts * 1.001);
    let below = format!("{}", ts * 0.999);
    let pass = simulate(&[
        "--config",
        roomy,
        "--require",
        "limits,settled",
        "--max-settling-time",
        &above,
    ]);
    assert!(pass.status.success(), "{}", text(&pass.stderr));
    assert!(text(&pass.stdout).contains("requirements met: limits, settled"));
    let late = assert_gate_fails(
        &["--config", roomy, "--max-settling-time", &below],
        &format!(" s exceeds --max-settling-time {below} s"),
    );
    assert_figure(
        &late,
        "the run settles too late: metrics.settling_time = ",
        ts,
    );

    // A torque limit just below the run's peak: the same run, now over the limit.
    let bound = tau1 * 0.99;
    let tight = circle_config(
        dir.path(),
        "tight",
        &format!("tau1_max = {bound}\ntau2_max = 50.0"),
        "",
    );
    let over = assert_gate_fails(
        &["--config", tight.to_str().unwrap(), "--require", "limits"],
        &format!(" exceeds limits.tau1_max = {bound}"),
    );
    assert_figure(&over, "requirement not met: metrics.tau1_max = ", tau1);
    // ... which `--require settled` alone does not check.
    let settled_only = simulate(&["--config", tight.to_str().unwrap(), "--require", "settled"]);
    assert!(
        settled_only.status.success(),
        "{}",
        text(&settled_only.stderr)
    );

    // Stopped before it settles.
    let short = circle_config(
        dir.path(),
        "short",
        "tau1_max = 50.0\ntau2_max = 50.0",
        "stop_time = 1.0",
    );
    assert_gate_fails(
        &["--config", short.to_str().unwrap(), "--require", "settled"],
        "the run does not settle: metrics.settled = false",
    );

    // The JSON report carries the verdict.
    let json = simulate(&["--config", roomy, "--max-settling-time", &below, "--json"]);
    assert_eq!(json.status.code(), Some(1));
    let verdict: Value = serde_json::from_slice(&json.stdout).unwrap();
    assert_eq!(
        verdict["requirements"]["required"],
        serde_json::json!(["settled"])
    );
    assert!(verdict["requirements"]["failure"]
        .as_str()
        .unwrap()
        .contains("settles too late"));
}

#[test]
fn the_example_ci_workflow_runs_its_gate() {
    let workflow = common::workspace().join("examples/ci/gate-gains.yml");
    let yaml = std::fs::read_to_string(&workflow).expect("the example workflow exists");
    // The gate is the one step that runs the tuner's `simulate --require`.
    let command = yaml
        .lines()
        .map(str::trim)
        .filter_map(|l| l.strip_prefix("run: "))
        .find(|l| l.contains("simulate") && l.contains("--require"))
        .expect("the workflow runs `wmr-tuner simulate --require`");
    let words: Vec<&str> = command.split_whitespace().collect();
    assert_eq!(words[0], "target/release/wmr-tuner", "{command}");
    let config = words
        .iter()
        .position(|w| *w == "--config")
        .map(|i| common::workspace().join(words[i + 1]))
        .expect("the gate checks a committed config");
    assert!(config.is_file(), "{}", config.display());
    // Run from the workspace root, as the job does, on the packaged FMU.
    let mut args: Vec<&str> = words[1..].to_vec();
    let fmu = common::fmu_path();
    if let Some(i) = args.iter().position(|w| *w == "--fmu") {
        args[i + 1] = fmu.to_str().unwrap();
    }
    // Its artifact goes to a temporary folder, not into the workspace.
    let dir = tempfile::tempdir().unwrap();
    let csv = dir.path().join("gate-run.csv");
    if let Some(i) = args.iter().position(|w| *w == "--out") {
        args[i + 1] = csv.to_str().unwrap();
    }
    let out = common::tuner(&args);
    assert!(
        out.status.success(),
        "the workflow's gate fails on the committed config: {}",
        text(&out.stderr)
    );
    assert!(text(&out.stdout).contains("requirements met"));
    assert!(csv.is_file(), "the job's artifact is written");
}
