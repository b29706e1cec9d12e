//! Criterion bench (e): a whole scheme-1 tuning of the circle scenario, as the user runs it
//! (`wmr-tuner optimize --scenario circle --threads N --quiet --json`), on one thread and on
//! every core, through its command line (see [`run_tuner`]); the process start and FMU
//! extraction it includes are a few milliseconds of a tuning's tenths of a second.
//! `wmr-bench-run scaling` measures the same pair alternately, side by side.

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, Criterion, SamplingMode};
use wmr_bench::{cores, output_dir, run_tuner, tuner_path};

/// Samples per thread count; one sample is one whole tuning (a few tenths of a second).
const SAMPLES: usize = 20;

fn tuning(c: &mut Criterion) {
    let tuner = tuner_path();
    assert!(
        tuner.is_file(),
        "{} is missing: run `cargo build --release -p wmr-tuner` (scripts/bench.sh does)",
        tuner.display()
    );
    let mut group = c.benchmark_group("tuning");
    group
        .sample_size(SAMPLES)
        .sampling_mode(SamplingMode::Flat)
        .warm_up_time(Duration::from_millis(1));
    for (id, threads) in [("threads_1", 1), ("threads_all", cores())] {
        // One untimed run: checks the command works, keeps the tuner's own report (evaluation
        // count, its clock) for the summary, and sizes the measurement so criterion runs
        // exactly one tuning per sample instead of warning that it could not.
        let started = Instant::now();
        let report = run_tuner(threads);
        let once = started.elapsed();
        std::fs::create_dir_all(output_dir()).expect("target/bench is writable");
        std::fs::write(output_dir().join(format!("tuning-{id}.json")), report)
            .expect("target/bench is writable");
        group.measurement_time(once.mul_f64(SAMPLES as f64 * 1.1));
        group.bench_function(id, |b| b.iter(|| run_tuner(threads)));
    }
    group.finish();
}

criterion_group!(benches, tuning);
criterion_main!(benches);
