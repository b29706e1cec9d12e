//! Criterion benches of the floor and (a)–(c): one 80 s circle simulation (8,000 steps) as
//! the hand-inlined floor, through the model loop, the in-process C API and the packaged FMU. They run back to back in one process, and the
//! summary compares their medians, so the ratios come from the same machine state.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion};
use wmr_bench::floor::floor_run;
use wmr_bench::{circle, fmu_path, model_run, CApi, PackagedFmu};

fn evaluation(c: &mut Criterion) {
    let params = circle();
    let c_api = CApi::default();
    let path = fmu_path();
    // Extraction and dlopen happen once, here, outside the timed loop (as in the tuner).
    let fmu = PackagedFmu::load(&path).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; build it with `cargo xtask bundle` (scripts/bench.sh does)",
            path.display()
        )
    });
    // A ratio of two paths only means something if both compute the same run.
    let expected = model_run(&params);
    assert_eq!(floor_run(&params), Ok(expected), "the floor disagrees");
    assert_eq!(c_api.run(), expected, "the C API disagrees with the model");
    assert_eq!(
        fmu.run(),
        expected,
        "the packaged FMU disagrees with the model"
    );

    // Criterion's default times (3 s warm-up, 5 s measurement), so that the command line
    // (`scripts/bench.sh --quick`) can shorten them.
    let mut group = c.benchmark_group("evaluation");
    group.bench_function("floor", |b| b.iter(|| floor_run(black_box(&params))));
    group.bench_function("a_model", |b| b.iter(|| model_run(black_box(&params))));
    group.bench_function("b_c_api", |b| b.iter(|| c_api.run()));
    group.bench_function("c_fmu", |b| b.iter(|| fmu.run()));
    group.finish();
}

criterion_group!(benches, evaluation);
criterion_main!(benches);
