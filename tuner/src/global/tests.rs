//! Tests of the global methods on analytic stand-ins for the FMU.

use std::sync::atomic::{AtomicUsize, Ordering};
use std::sync::Mutex;

use super::*;
use crate::optimizer::{LOWER, UPPER};

const START: Vector = [2.0, 8.0, 10.0, 1.0, 1.0];

/// A broad bowl in log coordinates centred far from the start (`J = 1` there), with a narrow
/// dip next to the start whose local minimum (`J ≈ 2.7`) traps the gradient method. The bowl's
/// centre needs `τ1 = k1·ρ1 = 180` against a limit of 60, so the constrained global optimum lies
/// on `k1·ρ1 = 60`, at distance `ln 3 / √2` from the centre: `J* = 1 + (ln 3)² / 20`.
fn two_basins(z: &Vector) -> Evaluation {
    let u0 = START.map(f64::ln);
    let dip: Vector = std::array::from_fn(|i| u0[i] - 0.3);
    let far_offset = [2.5, 1.5, 2.0, 2.0, 3.0];
    let far: Vector = std::array::from_fn(|i| u0[i] + far_offset[i]);
    let u = z.map(f64::ln);
    let d2 = |c: &Vector| (0..DIM).map(|i| (u[i] - c[i]).powi(2)).sum::<f64>();
    let j = 1.0 + d2(&far) / 10.0 - 1.5 * (-d2(&dip) / 0.25).exp();
    Evaluation::new(j, 1.0, z[0] * z[3], 0.0)
}

const TWO_BASIN_LIMITS: [f64; 2] = [60.0, 1.0];

fn two_basin_optimum() -> f64 {
    1.0 + 3f64.ln().powi(2) / 20.0
}

fn pool(threads: usize) -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()
        .unwrap()
}

fn run(
    method: GlobalMethod,
    evaluate: impl Fn(&Vector) -> Evaluation + Sync,
    limits: [f64; 2],
    global: GlobalSettings,
    threads: usize,
) -> GlobalOutcome {
    search(
        method,
        &Problem::new(START, limits),
        &Settings::default(),
        &global,
        &pool(threads),
        evaluate,
        |_: &Progress| {},
    )
    .unwrap()
}

fn with_budget(budget: usize, seed: u64) -> GlobalSettings {
    GlobalSettings {
        budget,
        seed,
        ..GlobalSettings::default()
    }
}

#[test]
fn the_gradient_method_stays_in_the_near_basin() {
    let outcome = optimizer::optimize(
        &Problem::new(START, TWO_BASIN_LIMITS),
        &Settings::default(),
        |p: &[Vector]| p.iter().map(two_basins).collect(),
        |_: &Iteration| {},
    )
    .unwrap();
    let j = outcome.best.unwrap().evaluation.objective();
    assert!(j > 2.5, "J = {j}");
}

#[test]
fn cmaes_finds_the_global_constrained_optimum() {
    for seed in [1, 2, 3] {
        let outcome = run(
            GlobalMethod::Cmaes,
            two_basins,
            TWO_BASIN_LIMITS,
            with_budget(3000, seed),
            2,
        );
        let best = outcome.best.unwrap();
        let j = best.objective();
        assert!(j < two_basin_optimum() + 0.01, "seed {seed}: J = {j}");
        assert!(
            j >= two_basin_optimum() - 1e-9,
            "below the optimum: J = {j}"
        );
        assert!(best.point.evaluation.tau1_max <= TWO_BASIN_LIMITS[0]);
        assert_ne!(best.source, Source::Gradient);
        assert!(outcome.evaluations <= 3000);
    }
}

#[test]
fn multistart_finds_the_far_basin() {
    let outcome = run(
        GlobalMethod::Multistart,
        two_basins,
        TWO_BASIN_LIMITS,
        with_budget(3000, 1),
        2,
    );
    let best = outcome.best.unwrap();
    assert!(
        best.objective() < two_basin_optimum() + 0.02,
        "J = {}",
        best.objective()
    );
    assert!(matches!(best.source, Source::Start { .. }));
    assert!(best.point.evaluation.tau1_max <= TWO_BASIN_LIMITS[0]);
}

#[test]
fn a_seed_gives_the_same_search_and_another_seed_another() {
    for method in GlobalMethod::ALL {
        let a = run(method, two_basins, TWO_BASIN_LIMITS, with_budget(400, 7), 2);
        let b = run(method, two_basins, TWO_BASIN_LIMITS, with_budget(400, 7), 2);
        let c = run(method, two_basins, TWO_BASIN_LIMITS, with_budget(400, 8), 2);
        assert_eq!(a, b, "{method}");
        assert_ne!(a.runs, c.runs, "{method}");
    }
}

#[test]
fn the_thread_count_does_not_change_the_outcome() {
    for method in GlobalMethod::ALL {
        let one = run(method, two_basins, TWO_BASIN_LIMITS, with_budget(600, 3), 1);
        let four = run(method, two_basins, TWO_BASIN_LIMITS, with_budget(600, 3), 4);
        assert_eq!(one, four, "{method}");
    }
}

/// A convex bowl whose constrained optimum the gradient method already reaches.
fn bowl(z: &Vector) -> Evaluation {
    let target = [4.0, 3.0, 10.0, 2.0, 1.5];
    let j = 1.0
        + z.iter()
            .zip(target)
            .map(|(z, t)| (z / t).ln().powi(2))
            .sum::<f64>();
    Evaluation::new(j, 1.0, 0.5 * (z[0] + z[3]), 0.0)
}

#[test]
fn never_worse_than_the_gradient_method_from_the_same_start() {
    let limits = [2.0, 1.0];
    let reference = optimizer::optimize(
        &Problem::new(START, limits),
        &Settings::default(),
        |p: &[Vector]| p.iter().map(bowl).collect(),
        |_: &Iteration| {},
    )
    .unwrap();
    let gradient = reference.best.unwrap();
    for method in GlobalMethod::ALL {
        for budget in [1, 9, 15, 40, 300] {
            for seed in [0, 1, 2] {
                let outcome = run(method, bowl, limits, with_budget(budget, seed), 2);
                let best = outcome.best.unwrap();
                assert!(
                    best.objective() <= gradient.evaluation.objective(),
                    "{method}, budget {budget}, seed {seed}"
                );
                assert!(best.point.evaluation.is_feasible(limits));
                assert_eq!(outcome.candidates[0].source, Source::Gradient);
                assert_eq!(outcome.candidates[0].point, gradient);
                if budget < 15 {
                    // Too small for any run: the gradient method's own result.
                    assert_eq!(best.point, gradient, "{method}, budget {budget}");
                }
            }
        }
    }
}

#[test]
fn the_budget_is_never_exceeded() {
    for method in GlobalMethod::ALL {
        for budget in [1, 7, 15, 16, 100, 1000] {
            let count = AtomicUsize::new(0);
            let outcome = explore(
                method,
                &Problem::new(START, TWO_BASIN_LIMITS),
                &Settings::default(),
                &with_budget(budget, 5),
                &Reference {
                    best: None,
                    evaluations: 0,
                },
                &pool(2),
                |z: &Vector| {
                    count.fetch_add(1, Ordering::Relaxed);
                    two_basins(z)
                },
                |_: &Progress| {},
            )
            .unwrap();
            let used = count.load(Ordering::Relaxed);
            assert_eq!(used, outcome.evaluations, "{method}, budget {budget}");
            assert!(used <= budget, "{method}: {used} > {budget}");
            let per_run: usize = outcome.runs.iter().map(|r| r.evaluations).sum();
            assert_eq!(per_run, used, "{method}, budget {budget}");
        }
    }
}

#[test]
fn every_simulated_point_is_inside_the_box() {
    // The optimum is outside the box (k2 → 0.01, k3 → 1e5): every sample must be clamped.
    let pull = |z: &Vector| {
        let target = [2.0, 0.01, 1e5, 1.0, 1.0];
        let j = 1.0
            + z.iter()
                .zip(target)
                .map(|(z, t)| (z / t).ln().powi(2))
                .sum::<f64>();
        Evaluation::new(j, 1.0, 0.0, 0.0)
    };
    for method in GlobalMethod::ALL {
        let seen = Mutex::new(Vec::new());
        let outcome = run(
            method,
            |z: &Vector| {
                seen.lock().unwrap().push(*z);
                pull(z)
            },
            [1.0, 1.0],
            with_budget(1500, 1),
            2,
        );
        for z in seen.into_inner().unwrap() {
            for i in 0..DIM {
                assert!(z[i] >= LOWER[i] && z[i] <= UPPER[i], "{method}: {z:?}");
            }
        }
        let best = outcome.best.unwrap().point.gains;
        assert!(
            best[1] >= 1.0 && best[1] < 1.01,
            "{method}: k2 = {}",
            best[1]
        );
    }
}

#[test]
fn failed_runs_are_never_chosen() {
    // Everything with k1 > 4 "diverges", the deep basin included.
    let fragile = |z: &Vector| {
        if z[0] > 4.0 {
            Evaluation::failure()
        } else {
            two_basins(z)
        }
    };
    for method in GlobalMethod::ALL {
        let outcome = run(method, fragile, TWO_BASIN_LIMITS, with_budget(800, 1), 2);
        for c in &outcome.candidates {
            assert!(!c.point.evaluation.failed);
            assert!(c.point.gains[0] <= 4.0);
        }
    }
}

#[test]
fn a_global_method_can_succeed_where_the_gradient_method_finds_nothing() {
    let problem = Problem::new(START, TWO_BASIN_LIMITS);
    let outcome = explore(
        GlobalMethod::Cmaes,
        &problem,
        &Settings::default(),
        &with_budget(2000, 1),
        &Reference {
            best: None,
            evaluations: 123,
        },
        &pool(2),
        two_basins,
        |_: &Progress| {},
    )
    .unwrap();
    assert!(outcome.best.is_some());
    assert_eq!(outcome.total_evaluations(), 123 + outcome.evaluations);
}

#[test]
fn progress_counts_up_to_the_evaluations_spent() {
    let mut last = 0;
    let mut stages = Vec::new();
    let outcome = search(
        GlobalMethod::Cmaes,
        &Problem::new(START, TWO_BASIN_LIMITS),
        &Settings::default(),
        &with_budget(500, 1),
        &pool(2),
        two_basins,
        |p: &Progress| {
            assert!(p.evaluations >= last && p.evaluations <= p.budget);
            last = p.evaluations;
            if stages.last() != Some(&p.stage) {
                stages.push(p.stage);
            }
        },
    )
    .unwrap();
    assert_eq!(stages, [Stage::Explore, Stage::Polish]);
    assert_eq!(last, outcome.evaluations);
}

#[test]
fn bad_settings_are_rejected() {
    let problem = Problem::new(START, [1.0, 1.0]);
    for (settings, name) in [
        (with_budget(0, 1), "budget"),
        (
            GlobalSettings {
                sigma0: 0.0,
                ..GlobalSettings::default()
            },
            "sigma0",
        ),
        (
            GlobalSettings {
                population: 1,
                ..GlobalSettings::default()
            },
            "population",
        ),
    ] {
        let err = search(
            GlobalMethod::Cmaes,
            &problem,
            &Settings::default(),
            &settings,
            &pool(1),
            two_basins,
            |_: &Progress| {},
        )
        .unwrap_err();
        assert!(
            matches!(err, GlobalError::BadSetting { name: n, .. } if n == name),
            "{err}"
        );
    }
}
