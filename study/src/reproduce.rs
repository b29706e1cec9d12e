//! `wmr-study reproduce`: the paper's five schemes (plus its reported scheme 1 gains as a
//! reference, and the global scheme of both global methods) on its three scenarios, tuned and
//! simulated by the `wmr-tuner` library, then written as tables, time series, figures and a
//! report.

use std::process::ExitCode;
use std::time::Instant;

use anyhow::Context;
use rayon::prelude::*;

use wmr_tuner::commands::{load_fmu, print_global, print_summary, with_overrides};
use wmr_tuner::config::Config;
use wmr_tuner::evaluator::default_threads;
use wmr_tuner::fmu::{Controller, Fmu};
use wmr_tuner::global::{GlobalMethod, GlobalSettings};
use wmr_tuner::global_tuning::{tune_global, GlobalTuning};
use wmr_tuner::iteration_log::{IterationLog, ProgressLog};
use wmr_tuner::presets::Scenario;
use wmr_tuner::progress::{Progress, SearchProgress};
use wmr_tuner::tuning::{tune, Tuning};

use crate::cli::ReproduceArgs;
use crate::integrator::{self, Integrator};
use crate::own_paths;
use crate::paper;
use crate::report;
use crate::robustness;
use crate::runs::{Reproduction, ScenarioRuns, SchemeKind, SchemeRun};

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
            for g in &runs.global {
                print_global(g);
            }
        }
        scenarios.push(runs);
    }
    let settings = args.global.settings();
    let paths_started = Instant::now();
    let paths = own_paths::study_all(&fmu, args.max_iterations, &settings, threads, &pool, &logs)?;
    if !args.quiet {
        for study in &paths {
            let t_s = |scheme| {
                study.run(scheme).map_or_else(
                    || "none".to_owned(),
                    |r: &own_paths::PathRun| format!("{:.3} s", r.metrics.settling_time),
                )
            };
            println!(
                "path {}: t_s circle's gains {}, tuned {}, global {}",
                study.name,
                t_s(own_paths::PathScheme::CircleGains),
                t_s(own_paths::PathScheme::Gradient),
                t_s(own_paths::PathScheme::Global)
            );
        }
        println!(
            "your own paths: {} paths in {:.1} s",
            paths.len(),
            paths_started.elapsed().as_secs_f64()
        );
    }
    let mut reproduction = Reproduction {
        fmu_path: fmu.path().display().to_string(),
        fmu_guid: fmu.guid().to_owned(),
        scenarios,
        path_budget: settings.budget,
        paths,
        integrator: Integrator::NotRun,
        elapsed: started.elapsed(),
    };
    let mut written = report::write_all(&args.out, &reproduction)?;
    if let Some(python) = &args.python {
        let integrator_started = Instant::now();
        reproduction.integrator = integrator::run(python, fmu.path(), &args.out)?;
        report::write_report(&args.out, &reproduction)?;
        written
            .extend(["integrator.csv", "integrator.md"].map(|f| args.out.join("tables").join(f)));
        if !args.quiet {
            println!(
                "the integrator: every scheme under CVODE in {:.1} s",
                integrator_started.elapsed().as_secs_f64()
            );
        }
    }
    // Besides the report's files, each scenario logged its gradient run and each global method.
    // ... and the robust scheme's gradient run and CMA-ES.
    let logs = reproduction.scenarios.len() * (1 + GlobalMethod::ALL.len() + 2)
        // ... and each path's gradient run and CMA-ES.
        + reproduction.paths.len() * 2;
    println!(
        "wrote {} files under {} in {:.1} s; start with {}",
        written.len() + logs,
        args.out.display(),
        reproduction.elapsed.as_secs_f64(),
        written[0].display()
    );
    let all_met = reproduction
        .scenarios
        .iter()
        .all(|sr| sr.scheme1_improves() == Some(true));
    if !all_met {
        eprintln!(
            "warning: in some scenario scheme 1 does not both keep the torque limits and settle \
             faster than the default gains; see the report"
        );
    }
    for sr in &reproduction.scenarios {
        let (reached, sentence) = report::global::verdict(sr);
        if !reached {
            eprintln!(
                "note: {}: the global scheme {}",
                sr.scenario,
                sentence.replace("**", "")
            );
        }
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
    let experiment = fmu.experiment(&config, Controller::ModelBased)?;
    let limits = experiment.torque_limits;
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
    let global = GlobalMethod::ALL
        .into_iter()
        .map(|method| global_study(fmu, &config, &tuning, method, args, threads, logs))
        .collect::<anyhow::Result<Vec<_>>>()?;

    let default_gains = experiment.start_gains;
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
    if let Some(s2) = &tuning.scheme2_rounded {
        plan.push((SchemeKind::Scheme2Rounded, Controller::ModelBased, s2.gains));
    }
    plan.push((
        SchemeKind::PaperScheme1,
        Controller::ModelBased,
        paper::scheme1_gains(scenario),
    ));
    let mut best: Option<(f64, [f64; 5])> = None;
    for s in global.iter().filter_map(|g| g.scheme.as_ref()) {
        let j = s.metrics.evaluation().objective();
        if best.is_none_or(|(b, _)| j < b) {
            best = Some((j, s.gains));
        }
    }
    if let Some((_, gains)) = best {
        plan.push((SchemeKind::GlobalScheme, Controller::ModelBased, gains));
    }
    let robust_settings = GlobalSettings {
        budget: args.robust_budget,
        ..args.global.settings()
    };
    let robust_start = best.map_or(default_gains, |(_, gains)| gains);
    let robust = robustness::tune_robust(
        fmu,
        &config,
        robust_start,
        &robust_settings,
        threads,
        args.quiet,
        logs,
    )?;
    let robust_gains = robust
        .search
        .scheme
        .as_ref()
        .or(robust.gradient.scheme1.as_ref())
        .map(|s| s.gains);
    if let Some(gains) = robust_gains {
        plan.push((SchemeKind::Robust, Controller::ModelBased, gains));
    }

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
                    keeps_limits: metrics.keeps_limits(),
                    metrics,
                    samples,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()
    })?;
    let robustness = plan
        .iter()
        .filter(|(_, controller, _)| *controller == Controller::ModelBased)
        .map(|&(kind, _, gains)| robustness::robustness(fmu, &config, kind, gains, threads))
        .collect::<anyhow::Result<Vec<_>>>()?;
    Ok(ScenarioRuns {
        scenario,
        limits,
        stop_time: experiment.stop_time,
        runs,
        tuning,
        global,
        robust: Some(robust),
        robustness,
    })
}

/// One global method on one scenario, on top of its gradient tuning, logged under `logs/`.
fn global_study(
    fmu: &Fmu,
    config: &Config,
    tuning: &Tuning,
    method: GlobalMethod,
    args: &ReproduceArgs,
    threads: usize,
    logs: &std::path::Path,
) -> anyhow::Result<GlobalTuning> {
    let settings = args.global.settings();
    let log_path = logs.join(format!("{}_{}.csv", config.name, method.name()));
    let mut log = ProgressLog::create(&log_path)?;
    let mut log_error = None;
    let bar = SearchProgress::new(&config.name, method, settings.budget, args.quiet);
    let global = tune_global(fmu, config, tuning, method, &settings, Some(threads), |p| {
        bar.update(p);
        if let Err(e) = log.write(p) {
            log_error.get_or_insert(e);
        }
    });
    bar.finish();
    let global = global.with_context(|| format!("{} on the {} scenario", method, config.name))?;
    if let Some(e) = log_error {
        return Err(e).with_context(|| format!("cannot write {}", log_path.display()));
    }
    log.finish()
        .with_context(|| format!("cannot write {}", log_path.display()))?;
    Ok(global)
}
