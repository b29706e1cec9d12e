//! Robust tuning in the study: the robust scheme (the gradient method then CMA-ES on the
//! worst case over the default uncertainty set, from the global scheme's gains), and every
//! model-based scheme run on the plants of that set and of a larger held-out one.

use std::path::Path;

use anyhow::Context;

use wmr_tuner::config::Config;
use wmr_tuner::evaluator::BatchEvaluator;
use wmr_tuner::fmu::{Controller, Fmu};
use wmr_tuner::global::{GlobalMethod, GlobalSettings};
use wmr_tuner::global_tuning::tune_global;
use wmr_tuner::iteration_log::{IterationLog, ProgressLog};
use wmr_tuner::progress::SearchProgress;
use wmr_tuner::run_set;
use wmr_tuner::tuning::tune;
use wmr_tuner::uncertainty::Uncertainty;

use crate::runs::{PlantRun, PlantSet, RobustStudy, Robustness, SchemeKind};

/// The held-out set of the robustness table: the default box, more random plants, another
/// seed, so the table does not only show the plants the robust scheme was tuned on.
pub fn held_out() -> Uncertainty {
    Uncertainty {
        seed: 2,
        random: 64,
        ..Uncertainty::default()
    }
}

/// Tunes `config` for the worst case over the default uncertainty set from `start`, logging
/// under `logs/` as `<scenario>_robust_iterations.csv` and `<scenario>_robust_cmaes.csv`.
pub fn tune_robust(
    fmu: &Fmu,
    config: &Config,
    start: [f64; 5],
    settings: &GlobalSettings,
    threads: usize,
    quiet: bool,
    logs: &Path,
) -> anyhow::Result<RobustStudy> {
    let mut config = config.clone();
    config.robust = true;
    config.uncertainty = None;
    config.set_gains(wmr_tuner::config::Gains::from_array(start));
    let name = &config.name;

    let gradient_log = logs.join(format!("{name}_robust_iterations.csv"));
    let mut log = IterationLog::create(&gradient_log)?;
    let mut log_error = None;
    let gradient = tune(fmu, &config, Some(threads), |it| {
        if let Err(e) = log.write(it) {
            log_error.get_or_insert(e);
        }
    })
    .with_context(|| format!("robust tuning of the {name} scenario"))?;
    if let Some(e) = log_error {
        return Err(e).with_context(|| format!("cannot write {}", gradient_log.display()));
    }
    log.finish()
        .with_context(|| format!("cannot write {}", gradient_log.display()))?;

    let method = GlobalMethod::Cmaes;
    let search_log = logs.join(format!("{name}_robust_{}.csv", method.name()));
    let mut log = ProgressLog::create(&search_log)?;
    let mut log_error = None;
    let bar = SearchProgress::new(&format!("{name} (robust)"), method, settings.budget, quiet);
    let search = tune_global(
        fmu,
        &config,
        &gradient,
        method,
        settings,
        Some(threads),
        |p| {
            bar.update(p);
            if let Err(e) = log.write(p) {
                log_error.get_or_insert(e);
            }
        },
    );
    bar.finish();
    let search = search.with_context(|| format!("robust {method} on the {name} scenario"))?;
    if let Some(e) = log_error {
        return Err(e).with_context(|| format!("cannot write {}", search_log.display()));
    }
    log.finish()
        .with_context(|| format!("cannot write {}", search_log.display()))?;
    Ok(RobustStudy { gradient, search })
}

/// `gains` on every plant of `uncertainty` about `config`'s robot.
fn plant_set(
    fmu: &Fmu,
    config: &Config,
    uncertainty: Uncertainty,
    gains: [f64; 5],
    threads: usize,
) -> anyhow::Result<PlantSet> {
    let mut config = config.clone();
    config.robust = true;
    config.uncertainty = Some(uncertainty);
    let experiment = fmu.experiment(&config, Controller::ModelBased)?;
    let evaluator = BatchEvaluator::new(fmu, &experiment, Some(threads))?;
    let runs = evaluator
        .run_plants(&gains)
        .into_iter()
        .zip(&experiment.plants)
        .map(|(run, plant)| PlantRun {
            plant: plant.sample.clone(),
            // The robust evaluation's own rules: a failed run or a broken velocity limit.
            result: run_set::worst_case(
                vec![run],
                |_| plant.sample.label(),
                experiment.velocity_limits,
            )
            .map_err(|e| e.to_string()),
        })
        .collect();
    Ok(PlantSet { runs })
}

/// A model-based scheme on the default set and on the held-out set.
pub fn robustness(
    fmu: &Fmu,
    config: &Config,
    kind: SchemeKind,
    gains: [f64; 5],
    threads: usize,
) -> anyhow::Result<Robustness> {
    let context = || format!("{} on the sampled plants of {}", kind.label(), config.name);
    Ok(Robustness {
        kind,
        gains,
        tuning_set: plant_set(fmu, config, Uncertainty::default(), gains, threads)
            .with_context(context)?,
        held_out: plant_set(fmu, config, held_out(), gains, threads).with_context(context)?,
    })
}
