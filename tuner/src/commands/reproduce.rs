//! `wmr-tuner reproduce`.
use std::process::ExitCode;
use crate::cli::ReproduceArgs;
pub fn run(_args: &ReproduceArgs, _fmu_flag: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    todo!()
}
