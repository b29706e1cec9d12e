//! `wmr-tuner simulate`: one run, its time series as CSV and its metrics.

use std::fs::File;
use std::process::ExitCode;

use anyhow::Context;
use serde::Serialize;

use super::{gains_text, load_fmu, with_overrides};
use crate::cli::SimulateArgs;
use crate::fmu::Controller;
use crate::metrics::Metrics;
use crate::series;

#[derive(Serialize)]
struct Report<'a> {
    scenario: &'a str,
    controller: Controller,
    gains: [f64; 5],
    torque_limits: [f64; 2],
    keeps_limits: bool,
    samples: usize,
    metrics: Metrics,
}

pub fn run(args: &SimulateArgs, fmu_flag: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    let config = with_overrides(args.study.load()?, args.gains, None)?;
    let fmu = load_fmu(fmu_flag)?;
    let experiment = fmu.experiment(&config, args.controller)?;
    let gains = experiment.start_gains;
    let (samples, metrics) = fmu
        .run_series(&experiment, &gains)
        .with_context(|| format!("simulating {} with {}", config.name, args.controller.name()))?;
    if let Some(path) = &args.out {
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        let file =
            File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        series::write_csv(&samples, file)
            .with_context(|| format!("cannot write {}", path.display()))?;
    }
    let limits = experiment.torque_limits;
    let report = Report {
        scenario: &config.name,
        controller: args.controller,
        gains,
        torque_limits: limits,
        keeps_limits: metrics.keeps_limits(),
        samples: samples.len(),
        metrics,
    };
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print_human(&report);
        if let Some(path) = &args.out {
            println!(
                "time series ({} samples) written to {}",
                samples.len(),
                path.display()
            );
        }
    }
    Ok(ExitCode::SUCCESS)
}

fn print_human(r: &Report) {
    let m = &r.metrics;
    println!(
        "scenario {}, controller {}",
        r.scenario,
        r.controller.name()
    );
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
