//! The command line: `simulate` and `optimize`, and the flag rules clap cannot express.

use std::path::PathBuf;

use clap::error::ErrorKind;
use clap::{Args, CommandFactory, Parser, Subcommand, ValueEnum};

use crate::config::{Config, ConfigError, Gains};
use crate::fmu::Controller;
use crate::global::{GlobalMethod, GlobalSettings};
use crate::paths;
use crate::presets::Scenario;
use crate::requirements::{parse_max_settling_time, Requirement};

/// Tunes the WmrTracking FMU's model-based controller for the shortest settling time under
/// torque limits (the paper's Algorithm 1, or global methods on top of it).
#[derive(Debug, Parser)]
#[command(name = "wmr-tuner", version, about, long_about = None)]
pub struct Cli {
    /// The packaged FMU [default: $WMR_FMU, else target/fmu/WmrTracking.fmu in the current
    /// directory or the nearest parent that has one]
    #[arg(long, global = true, value_name = "PATH")]
    pub fmu: Option<PathBuf>,

    #[command(subcommand)]
    pub command: Command,
}

impl Cli {
    /// The rules clap cannot express: `--budget` and `--seed` only go with a global method.
    pub fn validate(&self) -> Result<(), clap::Error> {
        if let Command::Optimize(args) = &self.command {
            if args.method == Method::Gradient {
                for (flag, given) in [
                    ("--budget", args.global.budget.is_some()),
                    ("--seed", args.global.seed.is_some()),
                ] {
                    if given {
                        return Err(Cli::command().error(
                            ErrorKind::ArgumentConflict,
                            format!(
                                "{flag} applies to the global methods only: add \
                                 --method multistart or --method cmaes"
                            ),
                        ));
                    }
                }
            }
        }
        Ok(())
    }
}

#[derive(Debug, Subcommand)]
pub enum Command {
    /// Simulate one run, write its time series as CSV and print its metrics.
    Simulate(SimulateArgs),
    /// Run Algorithm 1 and report optimal schemes 1 and 2; with --method multistart|cmaes, a
    /// global method on top of it and its global scheme.
    Optimize(OptimizeArgs),
    /// Lay a reference through waypoints: write a table (TABLE.csv) and its start-pose
    /// snippet (TABLE.toml) for `[reference] table`, and print how far the reference pose, as
    /// the FMU integrates it, passes from each waypoint (docs/PATHS.md).
    Reference(ReferenceArgs),
}

/// `reference`'s flags; the numbers are checked (finite, above 0) when the command runs.
#[derive(Debug, Args)]
pub struct ReferenceArgs {
    /// The waypoint file: `x y` rows in metres (heading from the y axis), `#` comments.
    #[arg(long, value_name = "FILE")]
    pub waypoints: PathBuf,
    /// The cruising speed V (m/s).
    #[arg(long, value_name = "V", allow_negative_numbers = true)]
    pub speed: f64,
    /// The largest acceleration and deceleration A along the path (m/s²).
    #[arg(long, value_name = "A", default_value_t = paths::DEFAULT_ACCEL, allow_negative_numbers = true)]
    pub accel: f64,
    /// The largest turn rate W (rad/s): the speed is held to W/|κ| in turns.
    #[arg(long, value_name = "W", default_value_t = paths::DEFAULT_TURN_RATE, allow_negative_numbers = true)]
    pub turn_rate: f64,
    /// The FMU step size the table is laid out for (s): the FMU's `step_size`.
    #[arg(long, value_name = "S", default_value_t = paths::DEFAULT_STEP_SIZE, allow_negative_numbers = true)]
    pub step_size: f64,
    /// The table to write (CSV); the snippet goes beside it with the extension .toml.
    #[arg(long, value_name = "TABLE.csv")]
    pub out: PathBuf,
}

/// Which study: a built-in scenario or a config file.
#[derive(Debug, Args)]
#[group(required = true, multiple = false)]
pub struct StudyChoice {
    /// A built-in scenario of the paper.
    #[arg(long)]
    pub scenario: Option<Scenario>,
    /// A TOML config file (see tuner/configs/ for complete examples).
    #[arg(long, value_name = "FILE")]
    pub config: Option<PathBuf>,
}

/// The study and the reference it follows.
#[derive(Debug, Args)]
pub struct Study {
    #[command(flatten)]
    pub choice: StudyChoice,
    /// Follow this tabulated reference instead of the study's: a table (rows `t vd wd [vd_dot
    /// wd_dot]`; the start pose stays the study's) or a `.toml` snippet naming one and the
    /// start pose (`[reference] table = "FILE"`, `xd0`, `yd0`, `thetad0`). With no
    /// simulation.stop_time, the runs end at the table's last sample.
    #[arg(long, value_name = "PATH")]
    pub reference: Option<PathBuf>,
}

impl Study {
    /// The validated config, with `--reference` applied.
    pub fn load(&self) -> Result<Config, ConfigError> {
        let mut config = match (&self.choice.scenario, &self.choice.config) {
            (Some(scenario), _) => scenario.config(),
            (None, Some(path)) => Config::from_file(path)?,
            (None, None) => unreachable!("clap requires one of --scenario and --config"),
        };
        if let Some(path) = &self.reference {
            config.use_reference(path)?;
        }
        Ok(config)
    }
}

#[derive(Debug, Args)]
pub struct SimulateArgs {
    #[command(flatten)]
    pub study: Study,
    /// The controller to run.
    #[arg(long, value_enum, default_value_t = Controller::ModelBased)]
    pub controller: Controller,
    /// Gains of the model-based controller instead of the config's.
    #[arg(long, value_name = "K1,K2,K3,RHO1,RHO2", value_parser = parse_gains)]
    pub gains: Option<Gains>,
    /// Write the time series here as CSV.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print the metrics as JSON.
    #[arg(long)]
    pub json: bool,
    /// Exit 1 with a one-line reason when the run breaks one: `limits` (the torque limits and
    /// the velocity limits v_cm1, w_cm1), `settled` (settles within the run). For CI jobs.
    #[arg(long, value_enum, value_delimiter = ',', value_name = "limits,settled")]
    pub require: Vec<Requirement>,
    /// Exit 1 when the run settles later than this many seconds (implies `--require
    /// settled`).
    #[arg(long, value_name = "S", value_parser = parse_max_settling_time)]
    pub max_settling_time: Option<f64>,
    /// Simulate against this plant (any FMI 2.0 or 3.0 Co-Simulation FMU with inputs tau1,
    /// tau2 and outputs x, y, theta, v, w, or the names the config's `[plant_fmu]` table
    /// maps), co-simulated with the controller FMU, instead of the monolithic FMU.
    #[arg(long, value_name = "PATH")]
    pub plant: Option<PathBuf>,
    /// The controller FMU to co-simulate with --plant [default: WmrController.fmu next to the
    /// monolithic FMU].
    #[arg(long, value_name = "PATH", requires = "plant")]
    pub controller_fmu: Option<PathBuf>,
}

/// How `optimize` tunes.
#[derive(Clone, Copy, Debug, PartialEq, Eq, ValueEnum)]
pub enum Method {
    /// The paper's local gradient descent (Algorithm 1, docs/OPTIMIZER.md): scheme 1.
    Gradient,
    /// The gradient method from the start plus seeded random starts, each a full gradient run.
    #[value(alias = "multi-start")]
    Multistart,
    /// CMA-ES on the penalised objective, then a gradient polish, on top of the gradient run.
    #[value(alias = "cma-es")]
    Cmaes,
}

impl Method {
    /// The global method, or `None` for the gradient method.
    pub fn global(self) -> Option<GlobalMethod> {
        match self {
            Method::Gradient => None,
            Method::Multistart => Some(GlobalMethod::Multistart),
            Method::Cmaes => Some(GlobalMethod::Cmaes),
        }
    }
}

/// The global methods' flags.
#[derive(Debug, Args)]
pub struct GlobalArgs {
    /// Simulations a global method may run beyond the gradient run from the start
    /// [default: 3000].
    #[arg(long, value_name = "N", value_parser = parse_budget)]
    pub budget: Option<usize>,
    /// Seed of a global method's random choices; the same seed gives the same result
    /// [default: 1].
    #[arg(long, value_name = "S")]
    pub seed: Option<u64>,
}

impl GlobalArgs {
    /// The global settings with these flags applied.
    pub fn settings(&self) -> GlobalSettings {
        let defaults = GlobalSettings::default();
        GlobalSettings {
            budget: self.budget.unwrap_or(defaults.budget),
            seed: self.seed.unwrap_or(defaults.seed),
            ..defaults
        }
    }
}

#[derive(Debug, Args)]
pub struct OptimizeArgs {
    #[command(flatten)]
    pub study: Study,
    /// The tuning method.
    #[arg(long, value_enum, default_value_t = Method::Gradient)]
    pub method: Method,
    #[command(flatten)]
    pub global: GlobalArgs,
    /// Start gains instead of the config's.
    #[arg(long, value_name = "K1,K2,K3,RHO1,RHO2", value_parser = parse_gains)]
    pub gains: Option<Gains>,
    /// Iteration budget instead of the config's (each iteration is one step or one shrink).
    #[arg(long, value_name = "N")]
    pub max_iterations: Option<usize>,
    /// Tune for the worst case over the config's `[uncertainty]` set of plants (default:
    /// plant.m and plant.J ±10 %, the corners and 8 random plants): every limit must hold on
    /// every sampled plant.
    #[arg(long)]
    pub robust: bool,
    /// Simulation threads [default: all cores]. Results do not depend on it.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u16).range(1..))]
    pub threads: Option<u16>,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Print the result as JSON on stdout.
    #[arg(long)]
    pub json: bool,
    /// Log every iteration (a global method: every generation and iteration) to this file
    /// (.csv or .jsonl).
    #[arg(long, value_name = "FILE")]
    pub log: Option<PathBuf>,
    /// Tune against this plant (any FMI 2.0 or 3.0 Co-Simulation FMU with inputs tau1,
    /// tau2 and outputs x, y, theta, v, w, or the names the config's `[plant_fmu]` table
    /// maps), co-simulated with the controller FMU, instead of the monolithic FMU.
    #[arg(long, value_name = "PATH")]
    pub plant: Option<PathBuf>,
    /// The controller FMU to co-simulate with --plant [default: WmrController.fmu next to the
    /// monolithic FMU].
    #[arg(long, value_name = "PATH", requires = "plant")]
    pub controller_fmu: Option<PathBuf>,
}

/// Parses `--budget`: a whole number of simulations, at least 1.
pub fn parse_budget(text: &str) -> Result<usize, String> {
    let n: usize = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a whole number of simulations"))?;
    if n == 0 {
        return Err("the budget must be at least 1 simulation".to_owned());
    }
    Ok(n)
}

/// Parses `k1,k2,k3,rho1,rho2`; the range checks are the config's, applied later.
pub fn parse_gains(text: &str) -> Result<Gains, String> {
    let values: Vec<f64> = text
        .split(',')
        .map(|part| {
            let part = part.trim();
            part.parse::<f64>()
                .map_err(|_| format!("`{part}` is not a number"))
        })
        .collect::<Result<_, _>>()?;
    let array: [f64; 5] = values.try_into().map_err(|v: Vec<f64>| {
        format!(
            "expected 5 comma-separated gains k1,k2,k3,rho1,rho2, got {}",
            v.len()
        )
    })?;
    Ok(Gains::from_array(array))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn cli_is_well_formed() {
        Cli::command().debug_assert();
    }

    #[test]
    fn gains_parse() {
        let g = parse_gains("2.662, 8.8,11.5,0.3,1.6").unwrap();
        assert_eq!(g.to_array(), [2.662, 8.8, 11.5, 0.3, 1.6]);
        assert!(parse_gains("1,2,3").unwrap_err().contains("got 3"));
        assert!(parse_gains("1,2,x,4,5").unwrap_err().contains("`x`"));
    }

    #[test]
    fn methods_budget_and_seed_parse() {
        let cli = Cli::try_parse_from([
            "wmr-tuner",
            "optimize",
            "--scenario",
            "circle",
            "--method",
            "cma-es",
            "--budget",
            "500",
            "--seed",
            "7",
        ])
        .unwrap();
        cli.validate().unwrap();
        let Command::Optimize(args) = cli.command else {
            panic!("not optimize")
        };
        assert_eq!(args.method, Method::Cmaes);
        let settings = args.global.settings();
        assert_eq!((settings.budget, settings.seed), (500, 7));
        let default =
            Cli::try_parse_from(["wmr-tuner", "optimize", "--scenario", "circle"]).unwrap();
        let Command::Optimize(args) = default.command else {
            panic!("not optimize")
        };
        assert_eq!(args.method, Method::Gradient);
    }

    #[test]
    fn bad_budgets_are_rejected_with_the_rule() {
        for (budget, message) in [
            ("0", "at least 1 simulation"),
            ("2.5", "not a whole number"),
            ("many", "not a whole number"),
        ] {
            let err = Cli::try_parse_from([
                "wmr-tuner",
                "optimize",
                "--scenario",
                "circle",
                "--method",
                "cmaes",
                "--budget",
                budget,
            ])
            .unwrap_err();
            assert!(err.to_string().contains(message), "{budget}: {err}");
        }
    }

    #[test]
    fn budget_and_seed_need_a_global_method() {
        for flag in [["--budget", "100"], ["--seed", "3"]] {
            let cli = Cli::try_parse_from(
                ["wmr-tuner", "optimize", "--scenario", "circle"]
                    .into_iter()
                    .chain(flag),
            )
            .unwrap();
            let err = cli.validate().unwrap_err();
            assert_eq!(err.kind(), ErrorKind::ArgumentConflict);
            assert!(err.to_string().contains("--method cmaes"), "{err}");
        }
    }

    #[test]
    fn scenario_and_config_are_exclusive_and_one_is_required() {
        assert!(Cli::try_parse_from(["wmr-tuner", "optimize"]).is_err());
        assert!(Cli::try_parse_from([
            "wmr-tuner",
            "optimize",
            "--scenario",
            "circle",
            "--config",
            "x.toml"
        ])
        .is_err());
        let cli = Cli::try_parse_from(["wmr-tuner", "optimize", "--scenario", "spiral"]).unwrap();
        assert!(matches!(cli.command, Command::Optimize(_)));
    }

    #[test]
    fn require_takes_a_comma_separated_list() {
        let cli = Cli::try_parse_from([
            "wmr-tuner",
            "simulate",
            "--scenario",
            "circle",
            "--require",
            "limits,settled",
            "--max-settling-time",
            "20",
        ])
        .unwrap();
        let Command::Simulate(args) = cli.command else {
            panic!("not simulate")
        };
        assert_eq!(args.require, [Requirement::Limits, Requirement::Settled]);
        assert_eq!(args.max_settling_time, Some(20.0));
        for bad in [["--require", "fast"], ["--max-settling-time", "0"]] {
            let err = Cli::try_parse_from(
                ["wmr-tuner", "simulate", "--scenario", "circle"]
                    .into_iter()
                    .chain(bad),
            )
            .unwrap_err();
            assert!(
                matches!(
                    err.kind(),
                    ErrorKind::InvalidValue | ErrorKind::ValueValidation
                ),
                "{err}"
            );
        }
        let err = Cli::try_parse_from([
            "wmr-tuner",
            "simulate",
            "--scenario",
            "circle",
            "--controller-fmu",
            "c.fmu",
        ])
        .unwrap_err();
        assert_eq!(err.kind(), ErrorKind::MissingRequiredArgument, "{err}");
    }

    #[test]
    fn controllers_take_the_modeldescription_spelling_too() {
        for (text, expected) in [
            ("sliding-mode", Controller::SlidingMode),
            ("sliding_mode", Controller::SlidingMode),
            ("model_based", Controller::ModelBased),
            ("backstepping", Controller::Backstepping),
        ] {
            let cli = Cli::try_parse_from([
                "wmr-tuner",
                "simulate",
                "--scenario",
                "circle",
                "--controller",
                text,
            ])
            .unwrap();
            match cli.command {
                Command::Simulate(args) => assert_eq!(args.controller, expected),
                other => panic!("{other:?}"),
            }
        }
    }
}
