//! `wmr-tuner optimize`: Algorithm 1 on one scenario, with progress, an iteration log and a
//! human or JSON summary of the start gains and optimal schemes 1 and 2 (scheme 2 also as
//! the paper's rounding); with `--method multistart|cmaes`, a global method on top of it and
//! its global scheme.

use std::cell::RefCell;
use std::process::ExitCode;

use anyhow::Context;
use serde::Serialize;

use super::{gains_text, load_fmu, with_overrides};
use crate::cli::OptimizeArgs;
use crate::closed_loop::{ClosedLoop, Monolithic};
use crate::config::Config;
use crate::evaluator::CaseLoop;
use crate::fmu::cosim::{CoSimulation, PlantFmu};
use crate::fmu::Controller;
use crate::global::{GlobalMethod, Progress as SearchRecord, Stage};
use crate::global_tuning::{tune_global_cases, GlobalTuning};
use crate::iteration_log::{IterationLog, LogRecord, ProgressLog, RecordLog};
use crate::optimizer::Iteration;
use crate::progress::{Progress, SearchProgress};
use crate::tuning::{tune_cases, Scheme, Tuning};
use crate::uncertainty::Range;

pub fn run(args: &OptimizeArgs, fmu_flag: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    let mut config = with_overrides(args.study.load()?, args.gains, args.max_iterations)?;
    config.robust = args.robust;
    // One config per case (the config itself without [[case]]), each checked before any run.
    let case_configs = config.case_configs();
    match &args.plant {
        None => {
            if !config.plant_fmu.is_empty() {
                eprintln!("note: the config's [plant_fmu] table applies only with --plant");
            }
            let fmu = load_fmu(fmu_flag)?;
            let experiments = case_configs
                .iter()
                .map(|c| fmu.experiment(c, Controller::ModelBased))
                .collect::<Result<Vec<_>, _>>()?;
            let loops: Vec<Monolithic> = experiments
                .iter()
                .map(|experiment| Monolithic {
                    fmu: &fmu,
                    experiment,
                })
                .collect();
            let cases = case_loops(&config, &case_configs, &loops);
            run_cases(args, &config, &cases)
        }
        Some(plant_path) => {
            // Both FMUs are checked, and the config against them, before any run.
            let controller = super::load_controller(args.controller_fmu.as_deref(), fmu_flag)?;
            let plant = PlantFmu::load(plant_path, &config.plant_fmu)?;
            anyhow::ensure!(
                !plant.single_instance() || args.threads == Some(1),
                "plant FMU {} can be instantiated only once per process \
                 (canBeInstantiatedOnlyOncePerProcess), so its runs cannot go in parallel: add \
                 --threads 1",
                plant.path().display()
            );
            let loops = case_configs
                .iter()
                .map(|c| CoSimulation::new(&controller, &plant, c, Controller::ModelBased))
                .collect::<Result<Vec<_>, _>>()?;
            let cases = case_loops(&config, &case_configs, &loops);
            run_cases(args, &config, &cases)
        }
    }
}

/// The cases as the evaluator takes them: each named (the config's name for one case).
fn case_loops<'a, L: ClosedLoop>(
    config: &'a Config,
    case_configs: &'a [Config],
    loops: &'a [L],
) -> Vec<CaseLoop<'a>> {
    loops
        .iter()
        .zip(case_configs)
        .map(|(closed_loop, case)| CaseLoop {
            name: if config.cases.is_empty() {
                &config.name
            } else {
                &case.name
            },
            closed_loop,
        })
        .collect()
}

fn run_cases(args: &OptimizeArgs, config: &Config, cases: &[CaseLoop]) -> anyhow::Result<ExitCode> {
    match args.method.global() {
        None => run_gradient(args, config, cases),
        Some(method) => run_global(args, config, cases, method),
    }
}

/// The gradient method alone: schemes 1 and 2.
fn run_gradient(
    args: &OptimizeArgs,
    config: &Config,
    cases: &[CaseLoop],
) -> anyhow::Result<ExitCode> {
    let limits = cases[0].closed_loop.experiment().torque_limits;
    let log = args
        .log
        .as_deref()
        .map(IterationLog::create)
        .transpose()?
        .map(RefCell::new);
    let progress = Progress::new(
        &config.name,
        config.optimizer.max_iterations,
        limits,
        args.quiet,
    );
    let log_error = RefCell::new(None);
    let result = tune_cases(
        cases,
        config,
        args.threads.map(usize::from),
        |it: &Iteration| {
            progress.update(it);
            if let Some(log) = &log {
                if let Err(e) = log.borrow_mut().write(it) {
                    log_error.borrow_mut().get_or_insert(e);
                }
            }
        },
    );
    progress.finish();
    let tuning = result?;
    finish_log::<Iteration>(log, log_error.into_inner(), args)?;

    if args.json {
        println!("{}", serde_json::to_string_pretty(&tuning)?);
    } else {
        print_summary(&tuning);
        print_plant(args);
        if let Some(path) = &args.log {
            println!("iteration log written to {}", path.display());
        }
    }
    if tuning.scheme1.is_none() {
        eprintln!(
            "error: no gains keeping the torque limits were found ({}); see the iteration log",
            tuning.stop
        );
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// The JSON report of a global method: the gradient tuning's fields, then the global search.
#[derive(Serialize)]
struct GlobalReport<'a> {
    #[serde(flatten)]
    gradient: &'a Tuning,
    method: GlobalMethod,
    global: &'a GlobalTuning,
}

/// A global method on top of the gradient method from the same start.
fn run_global(
    args: &OptimizeArgs,
    config: &Config,
    cases: &[CaseLoop],
    method: GlobalMethod,
) -> anyhow::Result<ExitCode> {
    let settings = args.global.settings();
    let threads = args.threads.map(usize::from);
    let log = args
        .log
        .as_deref()
        .map(ProgressLog::create)
        .transpose()?
        .map(RefCell::new);
    let log_error = RefCell::new(None);
    let write = |record: &SearchRecord| {
        if let Some(log) = &log {
            if let Err(e) = log.borrow_mut().write(record) {
                log_error.borrow_mut().get_or_insert(e);
            }
        }
    };

    let bar = SearchProgress::new(&config.name, method, settings.budget, args.quiet);
    let gradient = tune_cases(cases, config, threads, |it: &Iteration| {
        let record = reference_record(it, settings.budget);
        bar.update(&record);
        write(&record);
    });
    let gradient = match gradient {
        Ok(gradient) => gradient,
        Err(e) => {
            bar.finish();
            return Err(e);
        }
    };
    let global = tune_global_cases(cases, config, &gradient, method, &settings, threads, |p| {
        bar.update(p);
        write(p);
    });
    bar.finish();
    let global = global?;
    finish_log(log, log_error.into_inner(), args)?;

    if args.json {
        let report = GlobalReport {
            gradient: &gradient,
            method,
            global: &global,
        };
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_summary(&gradient);
        print_plant(args);
        print_global(&global);
        if let Some(path) = &args.log {
            println!("search log written to {}", path.display());
        }
    }
    if global.scheme.is_none() {
        eprintln!(
            "error: no gains keeping the torque limits were found by the gradient method or {}",
            method.label()
        );
        return Ok(ExitCode::from(3));
    }
    Ok(ExitCode::SUCCESS)
}

/// A gradient iteration of the reference run as a search log record.
fn reference_record(it: &Iteration, budget: usize) -> SearchRecord {
    let feasible = it.phase == 2;
    SearchRecord {
        stage: Stage::Reference,
        run: 0,
        step: it.iteration,
        evaluations: it.evaluations,
        budget,
        current: it.objective,
        best_objective: if feasible {
            it.objective
        } else {
            f64::INFINITY
        },
        best_settling_time: if feasible {
            it.settling_time
        } else {
            f64::INFINITY
        },
        best_gains: feasible.then_some(it.gains),
    }
}

/// Reports a write error seen during the search, else flushes the log.
fn finish_log<R: LogRecord>(
    log: Option<RefCell<RecordLog<R>>>,
    error: Option<std::io::Error>,
    args: &OptimizeArgs,
) -> anyhow::Result<()> {
    if let Some(e) = error {
        return Err(e).context("cannot write the log");
    }
    if let (Some(log), Some(path)) = (log, &args.log) {
        log.into_inner()
            .finish()
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    Ok(())
}

/// Which plant the runs were against, when not the monolithic FMU's own.
fn print_plant(args: &OptimizeArgs) {
    if let Some(plant) = &args.plant {
        println!(
            "  every run: the controller FMU co-simulated with the plant FMU {}",
            plant.display()
        );
    }
}

/// The global search's lines of the human summary.
pub fn print_global(g: &GlobalTuning) {
    match (&g.scheme, &g.source) {
        (Some(s), Some(source)) => {
            print_scheme("global", s);
            println!("  {:<12} {} (found by {source})", "", g.method.label());
        }
        _ => println!("  global       none: no feasible point"),
    }
    println!(
        "  {}: {} simulations (budget {}, seed {}) on top of the gradient run's {}, {} in all, \
         in {:.2} s{}",
        g.method.label(),
        g.evaluations,
        g.settings.budget,
        g.settings.seed,
        g.reference_evaluations,
        g.total_evaluations,
        g.elapsed.as_secs_f64(),
        if g.failed_runs > 0 {
            format!(", {} failed runs", g.failed_runs)
        } else {
            String::new()
        }
    );
}

/// The human summary of a gradient tuning.
pub fn print_summary(t: &Tuning) {
    println!(
        "{}: torque limits {} / {} N·m, model-based controller",
        t.scenario, t.torque_limits[0], t.torque_limits[1]
    );
    if let Some(u) = &t.uncertainty {
        let ranges: Vec<String> = u
            .ranges
            .iter()
            .map(|(name, range)| match range {
                Range::Relative(f) => format!("{name} ±{} %", f * 100.0),
                Range::Absolute { min, max } => format!("{name} in [{min}, {max}]"),
            })
            .collect();
        println!(
            "  robust: every figure is the worst case over {} sampled plants ({}; the nominal \
             plant, the corners and {} random, seed {})",
            t.plants,
            ranges.join(", "),
            u.random,
            u.seed
        );
    }
    if let Some(c) = &t.cases {
        println!(
            "  cases: {} ({} of their settling times, {} runs per evaluation; every limit \
             held in every case; torques scaled to the first case's limits)",
            c.names.join(", "),
            c.objective.name(),
            c.simulations_per_evaluation
        );
    }
    print_scheme("start gains", &t.start);
    match &t.scheme1 {
        Some(s) => print_scheme("scheme 1", s),
        None => println!("  scheme 1     none: no feasible point"),
    }
    if let Some(search) = &t.scheme2_search {
        match &t.scheme2 {
            Some(s) => print_scheme("scheme 2", s),
            None => println!(
                "  scheme 2     none: no point of the 0.1 grid around scheme 1 keeps the limits"
            ),
        }
        println!(
            "  {:<12} best 0.1 grid point keeping the limits: {} of {} corners kept them, \
             {} moves, {} simulations",
            "", search.feasible_corners, search.corners, search.moves, search.evaluations
        );
    }
    if let Some(s) = &t.scheme2_rounded {
        print_scheme("rounded", s);
        println!("  {:<12} scheme 1 rounded to 0.1, as the paper", "");
    }
    let runs = t
        .cases
        .as_ref()
        .map_or(t.plants, |c| c.simulations_per_evaluation);
    let per_plant = match &t.cases {
        Some(c) => format!(" × {runs} runs ({} cases)", c.names.len()),
        None if t.plants > 1 => format!(" × {} plants", t.plants),
        None => String::new(),
    };
    println!(
        "  stopped: {} after {} iterations, {} simulations{per_plant} in {:.2} s ({:.0} simulations/s on {} thread{}){}",
        t.stop,
        t.iterations,
        t.evaluations,
        t.elapsed.as_secs_f64(),
        t.evaluations_per_second() * runs as f64,
        t.threads,
        if t.threads == 1 { "" } else { "s" },
        if t.failed_runs > 0 {
            format!(", {} failed runs", t.failed_runs)
        } else {
            String::new()
        }
    );
}

fn print_scheme(label: &str, s: &Scheme) {
    let m = &s.metrics;
    let worst = if s.robust.is_some() { "worst " } else { "" };
    println!(
        "  {label:<12} {}  {worst}t_s {:>8.4} s{}  tau {:.4} / {:.4} N·m  limits {}",
        gains_text(&s.gains),
        m.settling_time,
        if m.settled { "" } else { " (unsettled)" },
        m.tau1_max,
        m.tau2_max,
        if s.keeps_limits { "kept" } else { "EXCEEDED" }
    );
    if let Some(r) = &s.robust {
        match &r.failure {
            None => println!(
                "  {:<12} nominal plant: t_s {:.4} s, tau {:.4} / {:.4} N·m",
                "", r.nominal.settling_time, r.nominal.tau1_max, r.nominal.tau2_max
            ),
            Some(why) => println!(
                "  {:<12} no worst case ({why}); the figures above are the nominal plant's",
                ""
            ),
        }
    }
    for case in s.cases.iter().flatten() {
        match &case.metrics {
            Some(m) => println!(
                "  {:<12}   case {}: t_s {:.4} s{}  tau {:.4} / {:.4} N·m  limits {}",
                "",
                case.name,
                m.settling_time,
                if m.settled { "" } else { " (unsettled)" },
                m.tau1_max,
                m.tau2_max,
                if case.keeps_limits {
                    "kept"
                } else {
                    "EXCEEDED"
                }
            ),
            None => println!(
                "  {:<12}   case {}: {}",
                "",
                case.name,
                case.failure.as_deref().unwrap_or("failed")
            ),
        }
    }
}
