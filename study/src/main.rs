//! The `wmr-study` binary: parses the command line and maps failures to exit codes
//! (1: error, 2: bad usage).
#![forbid(unsafe_code)]

use std::process::ExitCode;

use clap::Parser;

fn main() -> ExitCode {
    let cli = wmr_study::cli::Cli::parse();
    let result = match &cli.command {
        wmr_study::cli::Command::Reproduce(args) => {
            wmr_study::reproduce::run(args, cli.fmu.as_deref())
        }
    };
    match result {
        Ok(code) => code,
        Err(error) => {
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}
