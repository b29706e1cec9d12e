//! The subcommands, and what they share (also with other drivers such as `wmr-study`): loading
//! the FMU, applying overrides to a config and the human summary of a tuning.

mod optimize;
mod reference;
mod simulate;

use std::process::ExitCode;

use anyhow::Context;

use crate::cli::{Cli, Command};
use crate::config::{Config, ConfigError, Gains};
use crate::fmu::{cosim, locate, Fmu};

pub use optimize::{print_global, print_summary};

/// Runs the parsed command line.
pub fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Simulate(args) => simulate::run(&args, cli.fmu.as_deref()),
        Command::Optimize(args) => optimize::run(&args, cli.fmu.as_deref()),
        Command::Reference(args) => reference::run(&args),
    }
}

/// Finds and loads the FMU (its errors name the file).
pub fn load_fmu(flag: Option<&std::path::Path>) -> anyhow::Result<Fmu> {
    let path = locate(flag)?;
    Ok(Fmu::load(&path)?)
}

/// The error and its causes on one line, `a: b: c`, leaving out a cause whose text is already
/// in the line (a message that includes its cause is not followed by it again).
pub fn error_line(error: &anyhow::Error) -> String {
    let mut line = String::new();
    for cause in error.chain() {
        let text = cause.to_string();
        if line.contains(&text) {
            continue;
        }
        if !line.is_empty() {
            line.push_str(": ");
        }
        line.push_str(&text);
    }
    line
}

/// Finds and loads the controller FMU for `--plant`: `--controller-fmu`, else
/// WmrController.fmu next to the monolithic FMU (wherever `--fmu` or the default finds it).
pub fn load_controller(
    flag: Option<&std::path::Path>,
    fmu_flag: Option<&std::path::Path>,
) -> anyhow::Result<Fmu> {
    let path = match flag {
        Some(path) => {
            anyhow::ensure!(
                path.is_file(),
                "no controller FMU at {} (--controller-fmu)",
                path.display()
            );
            path.to_path_buf()
        }
        None => cosim::controller_next_to(&locate(fmu_flag)?),
    };
    anyhow::ensure!(
        path.is_file(),
        "no controller FMU at {} (next to the monolithic FMU): build it with `cargo xtask \
         bundle` in the workspace, or pass --controller-fmu PATH",
        path.display()
    );
    Fmu::load(&path).context("the controller FMU")
}

/// Applies command-line overrides and validates the result again, so an override is held to
/// the same rules (and the same messages) as a config file; the FMU checks them too, when the
/// experiment is made.
pub fn with_overrides(
    mut config: Config,
    gains: Option<Gains>,
    max_iterations: Option<usize>,
) -> Result<Config, ConfigError> {
    if let Some(gains) = gains {
        config.set_gains(gains);
        config.origin = format!("{} with --gains", config.origin);
    }
    if let Some(n) = max_iterations {
        config.optimizer.max_iterations = n;
    }
    config
        .validate()
        .map_err(|violations| ConfigError::Invalid {
            origin: "after command-line overrides".to_owned(),
            violations,
        })?;
    Ok(config)
}

/// Formats a gain vector compactly for humans.
fn gains_text(gains: &[f64; 5]) -> String {
    let parts: Vec<String> = gains.iter().map(|g| format!("{g:.6}")).collect();
    format!("[{}]", parts.join(", "))
}
