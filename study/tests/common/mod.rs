//! Shared helpers of the end-to-end tests: where the FMU is and how to run the binary.
//!
//! CI always bundles the FMU before testing, so a missing FMU is a failure with a message that
//! says how to build it, never a silent skip.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The packaged FMU: `$WMR_FMU`, else the workspace's `target/fmu/WmrTracking.fmu`.
pub fn fmu_path() -> PathBuf {
    let path = std::env::var_os("WMR_FMU")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace().join("target/fmu/WmrTracking.fmu"));
    assert!(
        path.is_file(),
        "the end-to-end tests need the FMU at {}: build it with `cargo xtask bundle` in the \
         workspace (or point WMR_FMU at one)",
        path.display()
    );
    path
}

/// The workspace root (the study's parent directory).
pub fn workspace() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("the study lives inside the workspace")
        .to_path_buf()
}

/// Runs `wmr-study ARGS` from the workspace root.
pub fn study(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_wmr-study"))
        .args(args)
        .current_dir(workspace())
        .env_remove("WMR_FMU")
        .output()
        .expect("the wmr-study binary runs")
}

/// Runs `wmr-study --fmu FMU ARGS` and insists on success.
pub fn study_ok(args: &[&str]) -> String {
    let fmu = fmu_path();
    let mut all = vec!["--fmu", fmu.to_str().expect("a UTF-8 path")];
    all.extend_from_slice(args);
    let out = study(&all);
    assert!(
        out.status.success(),
        "wmr-study {} failed ({}):\n{}",
        args.join(" "),
        out.status,
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout).expect("UTF-8 output")
}
