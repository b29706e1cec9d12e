//! The `wmr-tuner` binary: parses the command line and maps failures to exit codes
//! (1: error, 2: bad usage, 3: no gains keeping the torque limits were found).
#![forbid(unsafe_code)]

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = wmr_tuner::cli::Cli::parse();
    if let Err(error) = cli.validate() {
        error.exit();
    }
    match wmr_tuner::commands::run(cli) {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {}", wmr_tuner::commands::error_line(&error));
            ExitCode::FAILURE
        }
    }
}
