//! Robust tuning on the packaged FMU (`docs/OPTIMIZER.md`, "Robust tuning"): the worst case
//! over the sampled plants, checked against plants simulated one by one, and the config's
//! `[uncertainty]` table rejected with messages that name what is wrong.

mod common;

use std::io::Write;

use common::{fmu_path, tuner, tuner_ok};
use serde_json::Value;

fn json(out: &str) -> Value {
    serde_json::from_str(out).unwrap_or_else(|e| panic!("not JSON ({e}):\n{out}"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

fn config_file(text: &str) -> tempfile::NamedTempFile {
    let mut file = tempfile::Builder::new().suffix(".toml").tempfile().unwrap();
    file.write_all(text.as_bytes()).unwrap();
    file
}

const CIRCLE: &str = "name = \"c\"\n[limits]\ntau1_max = 2.0\ntau2_max = 2.0\n";

/// The metrics of `gains` on one plant, set through the config like any parameter.
fn nominal_run(gains: &str, plant: &[(String, f64)]) -> Value {
    let mut text = CIRCLE.to_owned();
    text.push_str("[simulation]\n");
    for (name, value) in plant {
        text.push_str(&format!("\"{name}\" = {value:?}\n"));
    }
    let file = config_file(&text);
    let out = tuner_ok(&[
        "optimize",
        "--config",
        file.path().to_str().unwrap(),
        "--gains",
        gains,
        "--max-iterations",
        "0",
        "--quiet",
        "--json",
    ]);
    json(&out)["start"]["metrics"].clone()
}

#[test]
fn the_robust_figures_are_the_worst_over_plants_simulated_one_by_one() {
    let file = config_file(&format!(
        "{CIRCLE}[uncertainty]\nrandom = 2\nseed = 5\n\"plant.m\" = {{ relative = 0.1 }}\n\
         \"sensors.speed_resolution\" = {{ min = 0.0, max = 0.002 }}\n"
    ));
    let gains = "0.5182124888986164,6.75088542835771,3.007661793027792,2.1492712087456503,2.815656375795885";
    let out = tuner_ok(&[
        "optimize",
        "--config",
        file.path().to_str().unwrap(),
        "--robust",
        "--gains",
        gains,
        "--max-iterations",
        "0",
        "--quiet",
        "--json",
    ]);
    let result = json(&out);
    assert_eq!(result["plants"], 1 + 4 + 2);
    let start = &result["start"];
    let robust = &start["robust"];
    assert_eq!(robust["failure"], Value::Null, "{robust:#}");
    // The plants: nominal, corners (bit 0 = plant.m), then the random ones.
    let (lo, hi) = (50.0 * (1.0 - 0.1), 50.0 * (1.0 + 0.1));
    let mut plants = vec![
        vec![50.0, 0.0],
        vec![lo, 0.0],
        vec![hi, 0.0],
        vec![lo, 0.002],
        vec![hi, 0.002],
    ];
    let mut rng = wmr_tuner::global::SplitMix64::new(5);
    for _ in 0..2 {
        let m = lo + rng.next_f64() * (hi - lo);
        let q = 0.0 + rng.next_f64() * 0.002;
        plants.push(vec![m, q]);
    }
    let names = ["plant.m", "sensors.speed_resolution"];
    let runs: Vec<Value> = plants
        .iter()
        .map(|p| {
            let values: Vec<(String, f64)> =
                names.iter().map(|n| n.to_string()).zip(p.clone()).collect();
            nominal_run(gains, &values)
        })
        .collect();
    assert_eq!(robust["nominal"], runs[0]);
    let worst = &start["metrics"];
    for key in [
        "settling_time",
        "tau1_max",
        "tau2_max",
        "v_max",
        "w_max",
        "band_ratio",
    ] {
        let max = runs.iter().map(|m| f(&m[key])).fold(f64::MIN, f64::max);
        assert_eq!(f(&worst[key]), max, "{key}");
    }
    assert!(
        f(&worst["settling_time"]) > f(&runs[0]["settling_time"]),
        "some sampled plant settles later than the nominal one"
    );
}

#[test]
fn robust_scheme_one_keeps_every_limit_on_every_plant_and_threads_change_nothing() {
    let run = |threads: &str| {
        json(&tuner_ok(&[
            "optimize",
            "--scenario",
            "circle",
            "--robust",
            "--max-iterations",
            "6",
            "--threads",
            threads,
            "--quiet",
            "--json",
        ]))
    };
    let (one, two) = (run("1"), run("2"));
    assert_eq!(one["scheme1"]["gains"], two["scheme1"]["gains"]);
    assert_eq!(one["scheme1"]["metrics"], two["scheme1"]["metrics"]);
    assert_eq!(one["plants"], 25);
    let s1 = &one["scheme1"];
    assert_eq!(s1["keeps_limits"], true);
    // Every default plant, simulated on its own, keeps the torque limits with these gains.
    let gains: Vec<String> = s1["gains"]
        .as_array()
        .unwrap()
        .iter()
        .map(|g| format!("{:?}", f(g)))
        .collect();
    let gains = gains.join(",");
    let (lo, hi) = (1.0 - 0.1, 1.0 + 0.1);
    for (m, j) in [(lo, lo), (hi, lo), (lo, hi), (hi, hi)] {
        let (m, j) = (50.0 * m, 5.4 * j);
        let plant = vec![("plant.m".to_owned(), m), ("plant.J".to_owned(), j)];
        let metrics = nominal_run(&gains, &plant);
        assert!(f(&metrics["tau1_max"]) <= 2.0 && f(&metrics["tau2_max"]) <= 2.0);
        assert!(f(&metrics["settling_time"]) <= f(&s1["metrics"]["settling_time"]));
    }
}

#[test]
fn a_bad_uncertainty_table_is_rejected_before_any_run() {
    let fmu = fmu_path();
    for (table, message) in [
        (
            "\"plant.mass\" = { relative = 0.1 }",
            "[uncertainty]: unknown field `plant.mass`",
        ),
        (
            "\"gains.k1\" = { relative = 0.1 }",
            "`gains.k1` is what the tuner chooses, so it cannot be uncertain",
        ),
        (
            "\"plant.m\" = { relative = 1.0 }",
            "[uncertainty] \"plant.m\" relative = 1 must be in [0, 1)",
        ),
        (
            "\"sensors.heading_resolution\" = { min = -0.01, max = 0.01 }",
            "sampled plant sensors.heading_resolution = -0.01: \
             sensors.heading_resolution = -0.01 must be >= 0",
        ),
    ] {
        let file = config_file(&format!("{CIRCLE}[uncertainty]\n{table}\n"));
        let out = tuner(&[
            "--fmu",
            fmu.to_str().unwrap(),
            "optimize",
            "--config",
            file.path().to_str().unwrap(),
            "--robust",
            "--quiet",
        ]);
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(!out.status.success(), "{table}: accepted");
        assert!(stderr.contains(message), "{table}: {stderr}");
        assert!(out.stdout.is_empty(), "{table}: nothing ran");
    }
}
