//! `wmr-bench-run`: the two measurements of `scripts/bench.sh` that criterion cannot make.
//!
//! - `wmr-bench-run interleave SECONDS FILE`: times the floor and paths (a), (b), (c) in turn, one
//!   evaluation each per round, for SECONDS, and appends the raw per-evaluation times as one
//!   JSON line to FILE. Criterion times the paths one after another, so a build starting
//!   on the shared machine between two of them skews their ratio; interleaved, every path
//!   sees the same load.
//! - `wmr-bench-run scaling SECONDS FILE`: alternates whole tunings on one thread and on every
//!   core (through the tuner's command line) with the same number of plain model runs on one
//!   thread and on every core, and appends the times as one JSON line. The model runs give
//!   the machine's parallel capacity at that moment, the ceiling for the tuner's speed-up.
//! - `wmr-bench-run profile floor|a|b|c [RUNS]`: one warm-up evaluation, then RUNS evaluations inside
//!   [`measured`], for a profiler. Instruction counts do not care how busy the machine is:
//!
//!   ```text
//!   valgrind --tool=callgrind --toggle-collect=wmr_bench_run::measured target/release/wmr-bench-run profile b 3
//!   ```
//!
//!   counts just the evaluations (setup and FMU extraction are outside the collected function).

use std::hint::black_box;
use std::io::Write as _;
use std::time::{Duration, Instant};

use wmr_bench::floor::floor_run;
use wmr_bench::summary::{Interleaved, Scaling, TunerReport};
use wmr_bench::{circle, cores, fmu_path, model_run, run_tuner, CApi, Outcome, PackagedFmu};
use wmr_tracking::model::Params;

/// Everything inside this function is what the profile shows.
#[inline(never)]
fn measured(runs: u32, evaluate: &dyn Fn() -> Outcome) -> Outcome {
    let mut last = evaluate();
    for _ in 1..runs {
        last = black_box(evaluate());
    }
    last
}

/// The floor's run of the circle, which it covers.
fn floor(params: &Params) -> Outcome {
    floor_run(params).expect("the floor covers the circle")
}

fn load_fmu() -> PackagedFmu {
    PackagedFmu::load(&fmu_path()).unwrap_or_else(|e| {
        panic!(
            "{}: {e} (build it with `cargo xtask bundle`)",
            fmu_path().display()
        )
    })
}

fn profile(path: &str, runs: u32) {
    let params = circle();
    let c_api;
    let fmu;
    let evaluate: Box<dyn Fn() -> Outcome + '_> = match path {
        "floor" => Box::new(|| floor(black_box(&params))),
        "a" => Box::new(|| model_run(black_box(&params))),
        "b" => {
            c_api = CApi::default();
            Box::new(|| c_api.run())
        }
        "c" => {
            fmu = load_fmu();
            Box::new(|| fmu.run())
        }
        other => usage(&format!("no path {other:?}")),
    };
    let warm_up = evaluate(); // first-call costs (lazy binding, page faults) stay out
    let outcome = measured(runs.max(1), &*evaluate);
    assert_eq!(outcome, warm_up, "runs are deterministic");
    println!("{path}: settling time {} s", outcome.settling_time);
}

fn interleave(seconds: f64, file: &str) {
    let params = circle();
    let c_api = CApi::default();
    let fmu = load_fmu();
    let expected = model_run(&params);
    assert_eq!(floor(&params), expected, "the floor computes what (a) does");
    assert_eq!(c_api.run(), expected, "(b) computes what (a) does");
    assert_eq!(fmu.run(), expected, "(c) computes what (a) does");
    let time = |samples: &mut Vec<u64>, evaluate: &dyn Fn() -> Outcome| {
        let started = Instant::now();
        black_box(evaluate());
        samples.push(started.elapsed().as_nanos() as u64);
    };
    let mut run = Interleaved::default();
    let deadline = Instant::now() + Duration::from_secs_f64(seconds);
    // Warm-up rounds first (caches, branch predictors, CPU frequency), then the timed ones.
    for _ in 0..20 {
        black_box((floor(&params), model_run(&params), c_api.run(), fmu.run()));
    }
    while Instant::now() < deadline || run.a_ns.len() < 30 {
        time(&mut run.floor_ns, &|| floor(black_box(&params)));
        time(&mut run.a_ns, &|| model_run(black_box(&params)));
        time(&mut run.b_ns, &|| c_api.run());
        time(&mut run.c_ns, &|| fmu.run());
    }
    append(file, &run);
    let median = |s: &[u64]| wmr_bench::summary::median(s) / 1e3;
    println!(
        "interleaved, {} rounds: median floor {:.1} µs, (a) {:.1} µs, (b) {:.1} µs, (c) {:.1} µs",
        run.a_ns.len(),
        median(&run.floor_ns),
        median(&run.a_ns),
        median(&run.b_ns),
        median(&run.c_ns)
    );
}

/// One tuning: (wall ns, the tuner's own ns, its evaluation count).
fn tuning(threads: usize) -> (u64, u64, usize) {
    let started = Instant::now();
    let report = run_tuner(threads);
    let wall = started.elapsed().as_nanos() as u64;
    let report: TunerReport = serde_json::from_str(&report).expect("the tuner's JSON report");
    assert_eq!(
        report.threads, threads,
        "the tuner ran on the threads asked for"
    );
    (wall, (report.elapsed * 1e9) as u64, report.evaluations)
}

/// `runs` model runs on each of `threads` threads at once; wall ns.
fn model_batch(threads: usize, runs: usize) -> u64 {
    let params = circle();
    let started = Instant::now();
    std::thread::scope(|scope| {
        for _ in 0..threads {
            scope.spawn(|| {
                for _ in 0..runs {
                    black_box(model_run(black_box(&params)));
                }
            });
        }
    });
    started.elapsed().as_nanos() as u64
}

fn scaling(seconds: f64, file: &str) {
    let threads = cores();
    // As many model runs as one tuning simulates, so both halves of a round are alike.
    let (_, _, evaluations) = tuning(1);
    let mut run = Scaling {
        threads,
        model_runs: evaluations,
        ..Scaling::default()
    };
    let deadline = Instant::now() + Duration::from_secs_f64(seconds);
    let mut round = 0;
    while Instant::now() < deadline || round < 3 {
        // Swap the order every round, so neither side always runs first.
        let order = if round % 2 == 0 {
            [1, threads]
        } else {
            [threads, 1]
        };
        for t in order {
            let (wall, own, _) = tuning(t);
            let model = model_batch(t, evaluations);
            if t == 1 {
                run.tuning_one_ns.push(wall);
                run.tuner_one_ns.push(own);
                run.model_one_ns.push(model);
            } else {
                run.tuning_all_ns.push(wall);
                run.tuner_all_ns.push(own);
                run.model_all_ns.push(model);
            }
        }
        round += 1;
    }
    append(file, &run);
    println!(
        "scaling, {round} rounds on {threads} threads: tuning speed-up {:.2} (tuner's clock {:.2}), machine capacity {:.2} cores",
        run.speedup(),
        run.tuner_speedup(),
        run.capacity()
    );
}

/// Appends `value` to `file` as one JSON line.
fn append(file: &str, value: &impl serde::Serialize) {
    let line = serde_json::to_string(value).expect("plain numbers serialise");
    let mut out = std::fs::OpenOptions::new()
        .create(true)
        .append(true)
        .open(file)
        .unwrap_or_else(|e| panic!("cannot append to {file}: {e}"));
    writeln!(out, "{line}").unwrap_or_else(|e| panic!("cannot append to {file}: {e}"));
}

fn usage(problem: &str) -> ! {
    eprintln!(
        "{problem}\nusage: wmr-bench-run interleave SECONDS FILE\n       wmr-bench-run scaling SECONDS FILE\n       wmr-bench-run profile floor|a|b|c [RUNS]"
    );
    std::process::exit(2);
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let args: Vec<&str> = args.iter().map(String::as_str).collect();
    match args.as_slice() {
        ["interleave", seconds, file] => interleave(
            seconds.parse().unwrap_or_else(|_| usage("bad SECONDS")),
            file,
        ),
        ["scaling", seconds, file] => scaling(
            seconds.parse().unwrap_or_else(|_| usage("bad SECONDS")),
            file,
        ),
        ["profile", path] => profile(path, 3),
        ["profile", path, runs] => {
            profile(path, runs.parse().unwrap_or_else(|_| usage("bad RUNS")))
        }
        _ => usage("unknown arguments"),
    }
}
