//! `wmr-tuner reproduce`: the paper's five schemes (plus its reported scheme 1 gains as a
//! reference) on its three scenarios, written as tables, time series, figures and a report.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;

use super::{load_fmu, optimize::print_summary, with_overrides};
use crate::cli::ReproduceArgs;
use crate::evaluator::default_threads;
use crate::fmu::{Controller, Fmu};
use crate::iteration_log::IterationLog;
use crate::paper;
use crate::presets::Scenario;
use crate::progress::Progress;
use crate::report::{self, Reproduction, ScenarioRuns, SchemeKind, SchemeRun};
use crate::tuning::tune;

pub fn run(args: &ReproduceArgs, fmu_flag: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    let fmu = load_fmu(fmu_flag)?;
    let threads = args.threads.map_or_else(default_threads, usize::from);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let logs = args.out.join("logs");
    std::fs::create_dir_all(&logs).with_context(|| format!("cannot create {}", logs.display()))?;

    let started = Instant::now();
    let mut scenarios = Vec::new();
    for scenario in Scenario::ALL {
        let runs = study(&fmu, scenario, args, threads, &pool, &logs)?;
        if !args.quiet {
            print_summary(&runs.tuning);
        }
        scenarios.push(runs);
    }
    let reproduction = Reproduction {
        fmu_path: fmu.path().display().to_string(),
        fmu_guid: fmu.guid().to_owned(),
        scenarios,
        elapsed: started.elapsed(),
    };
    let written = report::write_all(&args.out, &reproduction)?;
    println!(
        "wrote {} files under {} in {:.1} s; start with {}",
        written.len() + 3,
        args.out.display(),
        reproduction.elapsed.as_secs_f64(),
        written[0].display()
    );
    let all_met = reproduction.scenarios.iter().all(|sr| {
        matches!(
            (sr.run(SchemeKind::Scheme1), sr.run(SchemeKind::ModelBased)),
            (Some(s1), Some(mb)) if s1.keeps_limits && s1.metrics.settled
                && (!mb.metrics.settled || s1.metrics.settling_time < mb.metrics.settling_time)
        )
    });
    if !all_met {
        eprintln!("warning: in some scenario scheme 1 does not both keep the torque limits and settle faster than the default gains; see the report");
    }
    Ok(ExitCode::SUCCESS)
}

/// Tunes one scenario, then runs every scheme with its time series.
fn study(
    fmu: &Fmu,
    scenario: Scenario,
    args: &ReproduceArgs,
    threads: usize,
    pool: &rayon::ThreadPool,
    logs: &std::path::Path,
) -> anyhow::Result<ScenarioRuns> {
    let config = with_overrides(scenario.config(), None, args.max_iterations)?;
    let limits = [config.limits.tau1_max, config.limits.tau2_max];
    let log_path = logs.join(format!("{}_iterations.csv", scenario.name()));
    let mut log = IterationLog::create(&log_path)?;
    let mut log_error = None;
    let progress = Progress::new(
        scenario.name(),
        config.optimizer.max_iterations,
        limits,
        args.quiet,
    );
    let tuning = tune(fmu, &config, Some(threads), |it| {
        progress.update(it);
        if let Err(e) = log.write(it) {
            log_error.get_or_insert(e);
        }
    });
    progress.finish();
    let tuning = tuning.with_context(|| format!("tuning the {scenario} scenario"))?;
    if let Some(e) = log_error {
        return Err(e).with_context(|| format!("cannot write {}", log_path.display()));
    }
    log.finish()
        .with_context(|| format!("cannot write {}", log_path.display()))?;

    let default_gains = config.gains.to_array();
    let mut plan: Vec<(SchemeKind, Controller, [f64; 5])> = vec![
        (
            SchemeKind::Backstepping,
            Controller::Backstepping,
            default_gains,
        ),
        (
            SchemeKind::SlidingMode,
            Controller::SlidingMode,
            default_gains,
        ),
        (
            SchemeKind::ModelBased,
            Controller::ModelBased,
            default_gains,
        ),
    ];
    if let Some(s1) = &tuning.scheme1 {
        plan.push((SchemeKind::Scheme1, Controller::ModelBased, s1.gains));
    }
    if let Some(s2) = &tuning.scheme2 {
        plan.push((SchemeKind::Scheme2, Controller::ModelBased, s2.gains));
    }
    plan.push((
        SchemeKind::PaperScheme1,
        Controller::ModelBased,
        paper::scheme1_gains(scenario),
    ));

    let runs = pool.install(|| {
        plan.par_iter()
            .map(|&(kind, controller, gains)| -> anyhow::Result<SchemeRun> {
                let experiment = fmu.experiment(&config, controller)?;
                let context = || format!("simulating {} on {scenario}", kind.label());
                // Table metrics come from the single-step run, exactly as the optimiser saw
                // them; the sampled run supplies the time series.
                let metrics = fmu.run(&experiment, &gains).with_context(context)?;
                let (samples, _) = fmu.run_series(&experiment, &gains).with_context(context)?;
                Ok(SchemeRun {
                    kind,
                    controller,
                    gains: (controller == Controller::ModelBased).then_some(gains),
                    keeps_limits: metrics.keeps_limits(limits),
                    metrics,
                    samples,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()
    })?;
    Ok(ScenarioRuns {
        scenario,
        limits,
        stop_time: config.simulation.stop_time,
        runs,
        tuning,
    })
}
