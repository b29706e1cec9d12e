//! `wmr-tuner simulate`: one run, its time series as CSV and its metrics; with `--plant`, the
//! controller FMU co-simulated with a plant FMU; with `--require`, a CI gate (exit 1 and a
//! one-line reason when the run breaks a requirement).

use std::fs::File;
use std::process::ExitCode;

use anyhow::Context;
use serde::Serialize;

use super::{gains_text, load_controller, load_fmu, with_overrides};
use crate::cli::SimulateArgs;
use crate::config::Config;
use crate::fmu::cosim::{CoSimulation, PlantFmu};
use crate::fmu::{Controller, Experiment};
use crate::metrics::Metrics;
use crate::requirements::{Requirement, Requirements};
use crate::series::{self, Sample};

#[derive(Serialize)]
struct Report<'a> {
    scenario: &'a str,
    controller: Controller,
    gains: [f64; 5],
    torque_limits: [f64; 2],
    keeps_limits: bool,
    samples: usize,
    metrics: Metrics,
    /// The plant FMU of `--plant`.
    #[serde(skip_serializing_if = "Option::is_none")]
    plant: Option<String>,
    /// What `--require` checked, and the first requirement broken (`null`: all met).
    #[serde(skip_serializing_if = "Option::is_none")]
    requirements: Option<Verdict>,
}

#[derive(Serialize)]
struct Verdict {
    required: Vec<Requirement>,
    max_settling_time: Option<f64>,
    failure: Option<String>,
}

/// A finished run and the limits it was held to.
struct Run {
    samples: Vec<Sample>,
    metrics: Metrics,
    gains: [f64; 5],
    torque_limits: [f64; 2],
    velocity_limits: [f64; 2],
}

impl Run {
    fn new(experiment: &Experiment, (samples, metrics): (Vec<Sample>, Metrics)) -> Self {
        Self {
            samples,
            metrics,
            gains: experiment.start_gains,
            torque_limits: experiment.torque_limits,
            velocity_limits: experiment.velocity_limits,
        }
    }
}

pub fn run(args: &SimulateArgs, fmu_flag: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    let config = with_overrides(args.study.load()?, args.gains, None)?;
    anyhow::ensure!(
        config.cases.len() <= 1,
        "config {} has {} [[case]] tables: simulate runs one experiment (optimize tunes them \
         all)",
        config.origin,
        config.cases.len()
    );
    let config = config.case_configs().remove(0);
    let context = || format!("simulating {} with {}", config.name, args.controller.name());
    let run = match &args.plant {
        None => {
            if !config.plant_fmu.is_empty() {
                eprintln!("note: the config's [plant_fmu] table applies only with --plant");
            }
            let fmu = load_fmu(fmu_flag)?;
            let experiment = fmu.experiment(&config, args.controller)?;
            let gains = experiment.start_gains;
            Run::new(
                &experiment,
                fmu.run_series(&experiment, &gains).with_context(context)?,
            )
        }
        Some(plant_path) => co_simulate(args, &config, fmu_flag, plant_path)?,
    };
    if let Some(path) = &args.out {
        write_series(path, &run.samples)?;
    }
    let requirements = Requirements::new(&args.require, args.max_settling_time);
    let failure = requirements
        .as_ref()
        .and_then(|r| r.violation(&run.metrics, run.torque_limits, run.velocity_limits));
    let report = Report {
        scenario: &config.name,
        controller: args.controller,
        gains: run.gains,
        torque_limits: run.torque_limits,
        keeps_limits: run.metrics.keeps_limits(),
        samples: run.samples.len(),
        metrics: run.metrics,
        plant: args.plant.as_ref().map(|p| p.display().to_string()),
        requirements: requirements.as_ref().map(|r| Verdict {
            required: r.required.clone(),
            max_settling_time: r.max_settling_time,
            failure: failure.clone(),
        }),
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_human(&report);
        if let Some(path) = &args.out {
            println!(
                "time series ({} samples) written to {}",
                run.samples.len(),
                path.display()
            );
        }
        if let (Some(r), None) = (&requirements, &failure) {
            println!("requirements met: {}", required_text(r));
        }
    }
    if let Some(reason) = failure {
        eprintln!("error: requirement not met: {reason}");
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}

/// The controller FMU against the plant FMU, both checked (and the config against them)
/// before the run, as `optimize --plant` does.
fn co_simulate(
    args: &SimulateArgs,
    config: &Config,
    fmu_flag: Option<&std::path::Path>,
    plant_path: &std::path::Path,
) -> anyhow::Result<Run> {
    let controller = load_controller(args.controller_fmu.as_deref(), fmu_flag)?;
    let plant = PlantFmu::load(plant_path, &config.plant_fmu)?;
    let closed_loop = CoSimulation::new(&controller, &plant, config, args.controller)?;
    let experiment = crate::closed_loop::ClosedLoop::experiment(&closed_loop);
    let series = closed_loop
        .run_series(&experiment.start_gains)
        .with_context(|| {
            format!(
                "simulating {} with {} against {}",
                config.name,
                args.controller.name(),
                plant_path.display()
            )
        })?;
    Ok(Run::new(experiment, series))
}

fn write_series(path: &std::path::Path, samples: &[Sample]) -> anyhow::Result<()> {
    if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let file = File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
    series::write_csv(samples, file).with_context(|| format!("cannot write {}", path.display()))
}

fn required_text(r: &Requirements) -> String {
    let names: Vec<&str> = r
        .required
        .iter()
        .map(|q| match q {
            Requirement::Limits => "limits",
            Requirement::Settled => "settled",
        })
        .collect();
    match r.max_settling_time {
        Some(max) => format!("{} (t_s <= {max} s)", names.join(", ")),
        None => names.join(", "),
    }
}

fn print_human(r: &Report) {
    let m = &r.metrics;
    println!(
        "scenario {}, controller {}",
        r.scenario,
        r.controller.name()
    );
    if let Some(plant) = &r.plant {
        println!("plant FMU {plant}");
    }
    if r.controller == Controller::ModelBased {
        println!("gains [k1, k2, k3, rho1, rho2] = {}", gains_text(&r.gains));
    }
    println!(
        "  x_em {:.4} m   y_em {:.4} m   theta_em {:.4} rad",
        m.xe_max, m.ye_max, m.thetae_max
    );
    println!("  v_m {:.4} m/s   w_m {:.4} rad/s", m.v_max, m.w_max);
    println!(
        "  tau1_max {:.4} N·m   tau2_max {:.4} N·m   limits {} / {} N·m: {}",
        m.tau1_max,
        m.tau2_max,
        r.torque_limits[0],
        r.torque_limits[1],
        if r.keeps_limits { "kept" } else { "exceeded" }
    );
    println!(
        "  t_s {:.4} s ({}), band ratio {:.4}, velocity guard bit on {} steps",
        m.settling_time,
        if m.settled { "settled" } else { "NOT settled" },
        m.band_ratio,
        m.guard_steps
    );
}
