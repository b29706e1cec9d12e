//! The command line: `wmr-study reproduce` and its flags.

use std::path::PathBuf;

use clap::{Args, Parser, Subcommand};
use wmr_tuner::cli::GlobalArgs;

/// Reproduces the paper's study (Tables 1–3, Figures 2–10) through the packaged WmrTracking
/// FMU, tuning with the wmr-tuner library.
#[derive(Debug, Parser)]
#[command(name = "wmr-study", version, about, long_about = None)]
pub struct Cli {
    /// The packaged FMU [default: $WMR_FMU, else target/fmu/WmrTracking.fmu in the current
    /// directory or the nearest parent that has one]
    #[arg(long, global = true, value_name = "PATH")]
    pub fmu: Option<PathBuf>,

    #[command(subcommand)]
    pub command: Command,
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Run the paper's five schemes and the global scheme on its three scenarios and write
    /// tables, plots and a report.
    Reproduce(ReproduceArgs),
}

#[derive(Debug, Args)]
pub struct ReproduceArgs {
    /// Output directory.
    #[arg(long, value_name = "DIR", default_value = "results")]
    pub out: PathBuf,
    /// Iteration budget instead of the presets' (100).
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// Simulation threads [default: all cores]. Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// No progress bars.
    #[arg(long)]
    pub quiet: bool,
    /// Budget and seed of both global methods (the "global scheme" row).
    #[command(flatten)]
    pub global: GlobalArgs,
    /// Budget of the robust scheme's CMA-ES, in worst-case evaluations (each one simulation
    /// per sampled plant, 13 with the default uncertainty set).
    #[arg(long, value_name = "N", default_value_t = 1000, value_parser = wmr_tuner::cli::parse_budget)]
    pub robust_budget: usize,
    /// The Python with the wmr_fmu package and fmpy (`scripts/python-env.sh` prints it):
    /// "The integrator" then runs every scheme again through the FMU's Model Exchange
    /// interface under fmpy's CVODE.
    #[arg(long, value_name = "PATH")]
    pub python: Option<PathBuf>,
}

#[cfg(test)]
mod tests {
    use clap::CommandFactory;

    use super::*;

    #[test]
    fn cli_is_well_formed() {
        Cli::command().debug_assert();
    }

    #[test]
    fn reproduce_takes_the_tuners_global_flags() {
        let cli = Cli::try_parse_from([
            "wmr-study",
            "reproduce",
            "--out",
            "x",
            "--budget",
            "40",
            "--seed",
            "3",
            "--threads",
            "1",
        ])
        .unwrap();
        let Command::Reproduce(args) = cli.command;
        assert_eq!(args.out, PathBuf::from("x"));
        let settings = args.global.settings();
        assert_eq!((settings.budget, settings.seed), (40, 3));
        assert_eq!(args.threads, Some(1));
        for bad in [["--budget", "0"], ["--threads", "0"]] {
            let argv = ["wmr-study", "reproduce"].into_iter().chain(bad);
            assert!(Cli::try_parse_from(argv).is_err(), "{bad:?} accepted");
        }
    }
}
