//! `wmr-tuner reproduce`.
use crate::cli::ReproduceArgs;
use std::process::ExitCode;
pub fn run(_args: &ReproduceArgs, _fmu_flag: Option<&std::path::Path>) -> anyhow::Result<ExitCode> {
    todo!()
}
