//! "Your own paths": the example paths of `tuner/paths/` (docs/PATHS.md), each run with the
//! paper's scheme 1 gains of the circle, retuned on the path by the gradient method from those
//! gains, and the global scheme of CMA-ES on top of that gradient run, with the circle's torque
//! limits.

use std::path::{Path, PathBuf};

use anyhow::Context;
use rayon::prelude::*;

use wmr_tuner::commands::with_overrides;
use wmr_tuner::config::{Config, Gains, Setting};
use wmr_tuner::fmu::{Controller, Fmu};
use wmr_tuner::global::{GlobalMethod, GlobalSettings};
use wmr_tuner::global_tuning::{tune_global, GlobalTuning};
use wmr_tuner::iteration_log::{IterationLog, ProgressLog};
use wmr_tuner::metrics::Metrics;
use wmr_tuner::paths::parse_waypoints;
use wmr_tuner::presets::Scenario;
use wmr_tuner::reference::{Table, SOURCE_TABLE, SOURCE_VARIABLE};
use wmr_tuner::series::Sample;
use wmr_tuner::tuning::{tune, Tuning};

use crate::paper;

/// One example path: its name, what it is, and its files (compiled in, so the study runs from
/// anywhere).
pub struct ExamplePath {
    pub name: &'static str,
    pub description: &'static str,
    waypoints: &'static str,
    table: &'static str,
    snippet: &'static str,
}

/// The three example paths of `tuner/paths/`.
pub const EXAMPLES: [ExamplePath; 3] = [
    ExamplePath {
        name: "figure-eight",
        description: "a figure eight whose curvature is a sine of arc length (ωd a sine at \
                      cruise speed), after a 1 m lead-in",
        waypoints: include_str!("../../tuner/paths/figure-eight.txt"),
        table: include_str!("../../tuner/paths/figure-eight.csv"),
        snippet: include_str!("../../tuner/paths/figure-eight.toml"),
    },
    ExamplePath {
        name: "lane-change",
        description: "a 1 m lane change to the left between two straight lanes",
        waypoints: include_str!("../../tuner/paths/lane-change.txt"),
        table: include_str!("../../tuner/paths/lane-change.csv"),
        snippet: include_str!("../../tuner/paths/lane-change.toml"),
    },
    ExamplePath {
        name: "warehouse",
        description: "straight lanes joined by three 90° turns of radius 1 m",
        waypoints: include_str!("../../tuner/paths/warehouse.txt"),
        table: include_str!("../../tuner/paths/warehouse.csv"),
        snippet: include_str!("../../tuner/paths/warehouse.toml"),
    },
];

/// The schemes each path is run with.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathScheme {
    /// The paper's scheme 1 gains of the circle, as they are.
    CircleGains,
    /// The gradient method (Algorithm 1) on the path, from the circle's gains.
    Gradient,
    /// CMA-ES on top of that gradient run, then its polish: the global scheme.
    Global,
}

impl PathScheme {
    pub const ALL: [PathScheme; 3] = [
        PathScheme::CircleGains,
        PathScheme::Gradient,
        PathScheme::Global,
    ];

    pub fn key(self) -> &'static str {
        match self {
            PathScheme::CircleGains => "circle_scheme1_gains",
            PathScheme::Gradient => "gradient",
            PathScheme::Global => "global_scheme",
        }
    }

    pub fn label(self) -> &'static str {
        match self {
            PathScheme::CircleGains => "Paper's scheme 1 gains of the circle",
            PathScheme::Gradient => "Tuned on the path (gradient, from the circle's gains)",
            PathScheme::Global => "Global scheme (CMA-ES + polish)",
        }
    }
}

/// One scheme on one path.
#[derive(Clone, Debug)]
pub struct PathRun {
    pub scheme: PathScheme,
    pub gains: [f64; 5],
    pub metrics: Metrics,
    pub samples: Vec<Sample>,
}

/// Everything run on one path.
#[derive(Clone, Debug)]
pub struct PathStudy {
    pub name: &'static str,
    pub description: &'static str,
    pub limits: [f64; 2],
    pub stop_time: f64,
    /// The waypoints (m), for the figure.
    pub waypoints: Vec<(f64, f64)>,
    /// In [`PathScheme::ALL`] order; a scheme without a feasible point is missing.
    pub runs: Vec<PathRun>,
    pub tuning: Tuning,
    pub global: GlobalTuning,
}

impl PathStudy {
    pub fn run(&self, scheme: PathScheme) -> Option<&PathRun> {
        self.runs.iter().find(|r| r.scheme == scheme)
    }
}

/// The path's config: the circle's (its torque limits and everything else), the path's table
/// and start pose, and the paper's scheme 1 gains of the circle as start gains.
pub fn config(path: &ExamplePath) -> anyhow::Result<Config> {
    let mut config = Scenario::Circle.config();
    config.name = path.name.to_owned();
    config.origin = format!("tuner/paths/{}.toml on the circle's config", path.name);
    let snippet: toml::Table =
        toml::from_str(path.snippet).with_context(|| format!("tuner/paths/{}.toml", path.name))?;
    let reference = snippet
        .get("reference")
        .and_then(|r| r.as_table())
        .with_context(|| format!("tuner/paths/{}.toml has no [reference]", path.name))?;
    for key in ["xd0", "yd0", "thetad0"] {
        let value = reference
            .get(key)
            .and_then(|v| v.as_float().or_else(|| v.as_integer().map(|i| i as f64)))
            .with_context(|| format!("tuner/paths/{}.toml: no number {key}", path.name))?;
        config.set(&format!("reference.{key}"), Setting::Number(value));
    }
    config.set(SOURCE_VARIABLE, Setting::Integer(SOURCE_TABLE));
    config.reference_table = Some(Table {
        path: PathBuf::from(format!("tuner/paths/{}.csv", path.name)),
        text: path.table.to_owned(),
    });
    config.set_gains(Gains::from_array(paper::scheme1_gains(Scenario::Circle)));
    Ok(config)
}

/// Runs the three schemes on every example path, logging the tunings under `logs`.
pub fn study_all(
    fmu: &Fmu,
    max_iterations: Option<usize>,
    settings: &GlobalSettings,
    threads: usize,
    pool: &rayon::ThreadPool,
    logs: &Path,
) -> anyhow::Result<Vec<PathStudy>> {
    EXAMPLES
        .iter()
        .map(|path| {
            let config = with_overrides(config(path)?, None, max_iterations)?;
            study(fmu, path, &config, settings, threads, pool, logs)
        })
        .collect()
}

fn study(
    fmu: &Fmu,
    path: &ExamplePath,
    config: &Config,
    settings: &GlobalSettings,
    threads: usize,
    pool: &rayon::ThreadPool,
    logs: &Path,
) -> anyhow::Result<PathStudy> {
    let experiment = fmu.experiment(config, Controller::ModelBased)?;
    let log_path = logs.join(format!("{}_iterations.csv", path.name));
    let mut log = IterationLog::create(&log_path)?;
    let mut log_error = None;
    let tuning = tune(fmu, config, Some(threads), |it| {
        if let Err(e) = log.write(it) {
            log_error.get_or_insert(e);
        }
    })
    .with_context(|| format!("tuning on the {} path", path.name))?;
    if let Some(e) = log_error {
        return Err(e).with_context(|| format!("cannot write {}", log_path.display()));
    }
    log.finish()
        .with_context(|| format!("cannot write {}", log_path.display()))?;

    let method = GlobalMethod::Cmaes;
    let log_path = logs.join(format!("{}_{}.csv", path.name, method.name()));
    let mut log = ProgressLog::create(&log_path)?;
    let mut log_error = None;
    let global = tune_global(fmu, config, &tuning, method, settings, Some(threads), |p| {
        if let Err(e) = log.write(p) {
            log_error.get_or_insert(e);
        }
    })
    .with_context(|| format!("{method} on the {} path", path.name))?;
    if let Some(e) = log_error {
        return Err(e).with_context(|| format!("cannot write {}", log_path.display()));
    }
    log.finish()
        .with_context(|| format!("cannot write {}", log_path.display()))?;

    let mut plan = vec![(
        PathScheme::CircleGains,
        paper::scheme1_gains(Scenario::Circle),
    )];
    if let Some(s1) = &tuning.scheme1 {
        plan.push((PathScheme::Gradient, s1.gains));
    }
    if let Some(g) = &global.scheme {
        plan.push((PathScheme::Global, g.gains));
    }
    let runs = pool.install(|| {
        plan.par_iter()
            .map(|&(scheme, gains)| -> anyhow::Result<PathRun> {
                let context = || format!("simulating {} on the {} path", scheme.label(), path.name);
                let metrics = fmu.run(&experiment, &gains).with_context(context)?;
                let (samples, _) = fmu.run_series(&experiment, &gains).with_context(context)?;
                Ok(PathRun {
                    scheme,
                    gains,
                    metrics,
                    samples,
                })
            })
            .collect::<anyhow::Result<Vec<_>>>()
    })?;
    let waypoints = parse_waypoints(path.waypoints, path.name)
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .iter()
        .map(|p| (p.x, p.y))
        .collect();
    Ok(PathStudy {
        name: path.name,
        description: path.description,
        limits: experiment.torque_limits,
        stop_time: experiment.stop_time,
        waypoints,
        runs,
        tuning,
        global,
    })
}
