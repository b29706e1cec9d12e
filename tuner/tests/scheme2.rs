//! Scheme 2 on the packaged FMU: the best 0.1 grid point keeping every limit, beside the
//! paper's plain rounding (`docs/OPTIMIZER.md`, "Scheme 2").

mod common;

use common::tuner_ok;
use serde_json::Value;

fn optimize(scenario: &str, max_iterations: &str) -> Value {
    let out = tuner_ok(&[
        "optimize",
        "--scenario",
        scenario,
        "--max-iterations",
        max_iterations,
        "--quiet",
        "--json",
    ]);
    serde_json::from_str(&out).unwrap_or_else(|e| panic!("not JSON ({e}):\n{out}"))
}

fn f(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Keeps the torque limits by the exact test, and settles.
fn keeps_every_limit(scheme: &Value, limits: &Value) -> bool {
    let m = &scheme["metrics"];
    f(&m["tau1_max"]) <= f(&limits[0]) && f(&m["tau2_max"]) <= f(&limits[1]) && m["settled"] == true
}

/// Checks what holds for every scheme 2 and returns its settling time.
fn check_scheme2(result: &Value) -> f64 {
    let limits = &result["torque_limits"];
    let s2 = &result["scheme2"];
    assert!(keeps_every_limit(s2, limits), "{s2:#}");
    assert_eq!(s2["keeps_limits"], true);
    let search = &result["scheme2_search"];
    let best = &search["best"];
    for (i, (g, n)) in s2["gains"]
        .as_array()
        .unwrap()
        .iter()
        .zip(best["tenths"].as_array().unwrap())
        .enumerate()
    {
        // Exactly n / 10, every gain at least 0.1 and k2 at least 1.
        let n = n.as_i64().unwrap();
        assert_eq!(f(g), n as f64 / 10.0, "gain {i}");
        assert!(n >= if i == 1 { 10 } else { 1 }, "gain {i} = {g}");
    }
    let ts = f(&s2["metrics"]["settling_time"]);
    assert_eq!(ts, f(&best["objective"]));
    // The descent starts at the best feasible corner and only improves on it.
    assert!(ts <= f(&search["best_corner"]["objective"]));
    assert!(f(&search["feasible_corners"]) >= 1.0);
    assert_eq!(search["corners"], 32);
    assert_eq!(search["stop"], "local_optimum");
    ts
}

#[test]
fn scheme_2_keeps_every_limit_in_all_three_scenarios() {
    // The paper's rounding breaks a limit in the circle and the spiral (issue 13): the search
    // is what keeps them. In the parabolic scenario it keeps them, and the search beats it.
    for (scenario, rounding_keeps_the_limits) in
        [("circle", false), ("spiral", false), ("parabolic", true)]
    {
        let result = optimize(scenario, "100");
        let ts = check_scheme2(&result);
        let rounded = &result["scheme2_rounded"];
        let keeps = keeps_every_limit(rounded, &result["torque_limits"]);
        assert_eq!(keeps, rounding_keeps_the_limits, "{scenario}: {rounded:#}");
        if keeps {
            assert!(ts < f(&rounded["metrics"]["settling_time"]), "{scenario}");
        }
    }
}

#[test]
fn scheme_2_is_never_worse_than_a_rounding_that_keeps_the_limits() {
    // Short runs whose scheme 1 rounds to a point that keeps every limit.
    for (scenario, iterations) in [("circle", "4"), ("circle", "6"), ("spiral", "3")] {
        let result = optimize(scenario, iterations);
        let rounded = &result["scheme2_rounded"];
        assert!(
            keeps_every_limit(rounded, &result["torque_limits"]),
            "{scenario} after {iterations}: {rounded:#}"
        );
        let ts = check_scheme2(&result);
        assert!(ts <= f(&rounded["metrics"]["settling_time"]), "{scenario}");
    }
}

#[test]
fn the_summary_shows_both_scheme_2s() {
    let out = tuner_ok(&["optimize", "--scenario", "circle", "--quiet"]);
    assert!(out.contains("scheme 2"), "{out}");
    assert!(
        out.contains("best 0.1 grid point keeping the limits"),
        "{out}"
    );
    assert!(out.contains("rounded"), "{out}");
    assert!(out.contains("as the paper"), "{out}");
}
