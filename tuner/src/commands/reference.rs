//! `reference`: a reference table and its start-pose snippet from a waypoint file.

use std::process::ExitCode;

use crate::cli::ReferenceArgs;
use crate::paths::{self, Limits};

/// Writes TABLE.csv and TABLE.toml and prints the start pose and the waypoint distances.
pub fn run(args: &ReferenceArgs) -> anyhow::Result<ExitCode> {
    let limits = Limits {
        speed: args.speed,
        accel: args.accel,
        turn_rate: args.turn_rate,
        step_size: args.step_size,
    };
    for line in paths::run(&args.waypoints, &args.out, limits)? {
        println!("{line}");
    }
    Ok(ExitCode::SUCCESS)
}
