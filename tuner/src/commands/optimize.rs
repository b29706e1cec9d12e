//! `wmr-tuner optimize`: Algorithm 1 on one scenario, with progress, an iteration log and a
//! human or JSON summary of the start gains and optimal schemes 1 and 2.

use std::cell::RefCell;
use std::process::ExitCode;

use anyhow::Context;

use super::{gains_text, load_fmu, with_overrides};
use crate::cli::OptimizeArgs;
use crate::iteration_log::IterationLog;
use crate::optimizer::Iteration;
use crate::progress::Progress;
use crate::tuning::{tune, Scheme, Tuning};

pub fn run(args: &OptimizeArgs, fmu_flag: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    let config = with_overrides(args.study.load()?, args.gains, args.max_iterations)?;
    let fmu = load_fmu(fmu_flag)?;
    let limits = [config.limits.tau1_max, config.limits.tau2_max];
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
    let result = tune(
        &fmu,
        &config,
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
    if let Some(e) = log_error.into_inner() {
        return Err(e).context("cannot write the iteration log");
    }
    if let (Some(log), Some(path)) = (log, &args.log) {
        log.into_inner()
            .finish()
            .with_context(|| format!("cannot write {}", path.display()))?;
    }

    if args.json {
        println!("{}", serde_json::to_string_pretty(&tuning)?);
    } else {
        print_summary(&tuning);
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

/// The human summary (also used by `reproduce`).
pub(super) fn print_summary(t: &Tuning) {
    println!(
        "{}: torque limits {} / {} N·m, model-based controller",
        t.scenario, t.torque_limits[0], t.torque_limits[1]
    );
    print_scheme("start gains", &t.start);
    match &t.scheme1 {
        Some(s) => print_scheme("scheme 1", s),
        None => println!("  scheme 1     none: no feasible point"),
    }
    if let Some(s) = &t.scheme2 {
        print_scheme("scheme 2", s);
    }
    println!(
        "  stopped: {} after {} iterations, {} simulations in {:.2} s ({:.0} simulations/s on {} thread{}){}",
        t.stop,
        t.iterations,
        t.evaluations,
        t.elapsed.as_secs_f64(),
        t.evaluations_per_second(),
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
    println!(
        "  {label:<12} {}  t_s {:>8.4} s{}  tau {:.4} / {:.4} N·m  limits {}",
        gains_text(&s.gains),
        m.settling_time,
        if m.settled { "" } else { " (unsettled)" },
        m.tau1_max,
        m.tau2_max,
        if s.keeps_limits { "kept" } else { "EXCEEDED" }
    );
}
