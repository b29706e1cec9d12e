//! Where the packaged FMU is: the `--fmu` flag, else `$WMR_FMU`, else
//! `target/fmu/WmrTracking.fmu` in the current directory or the nearest ancestor that has one
//! (so the tool works from anywhere inside the workspace).

use std::path::{Path, PathBuf};

use super::FmuError;

/// The environment variable that names the FMU.
pub const ENV_VAR: &str = "WMR_FMU";

/// The FMU's path relative to the workspace root, as `cargo xtask bundle` writes it.
pub const DEFAULT_RELATIVE: &str = "target/fmu/WmrTracking.fmu";

/// Resolves the FMU path, or explains every place that was tried.
pub fn locate(flag: Option<&Path>) -> Result<PathBuf, FmuError> {
    let env = std::env::var_os(ENV_VAR).map(PathBuf::from);
    let cwd = std::env::current_dir().unwrap_or_else(|_| PathBuf::from("."));
    locate_in(flag, env.as_deref(), &cwd)
}

/// [`locate`] with its inputs explicit (for tests).
pub fn locate_in(flag: Option<&Path>, env: Option<&Path>, cwd: &Path) -> Result<PathBuf, FmuError> {
    // An explicit choice is never second-guessed: if it is wrong, say so rather than
    // silently falling back to another FMU.
    if let Some(path) = flag {
        return existing(path, "--fmu");
    }
    if let Some(path) = env.filter(|p| !p.as_os_str().is_empty()) {
        return existing(path, ENV_VAR);
    }
    let mut tried = Vec::new();
    for dir in cwd.ancestors() {
        let candidate = dir.join(DEFAULT_RELATIVE);
        if candidate.is_file() {
            return Ok(candidate);
        }
        tried.push(candidate);
    }
    Err(FmuError::NotFound {
        origin: "the default location".to_owned(),
        tried,
    })
}

fn existing(path: &Path, origin: &str) -> Result<PathBuf, FmuError> {
    if path.is_file() {
        Ok(path.to_path_buf())
    } else {
        Err(FmuError::NotFound {
            origin: origin.to_owned(),
            tried: vec![path.to_path_buf()],
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flag_wins_over_env_and_default() {
        let dir = tempfile::tempdir().unwrap();
        let flag = dir.path().join("a.fmu");
        let env = dir.path().join("b.fmu");
        std::fs::write(&flag, b"").unwrap();
        std::fs::write(&env, b"").unwrap();
        assert_eq!(
            locate_in(Some(&flag), Some(&env), dir.path()).unwrap(),
            flag
        );
        assert_eq!(locate_in(None, Some(&env), dir.path()).unwrap(), env);
    }

    #[test]
    fn default_is_found_from_a_subdirectory() {
        let dir = tempfile::tempdir().unwrap();
        let fmu = dir.path().join(DEFAULT_RELATIVE);
        std::fs::create_dir_all(fmu.parent().unwrap()).unwrap();
        std::fs::write(&fmu, b"").unwrap();
        let sub = dir.path().join("tuner/src");
        std::fs::create_dir_all(&sub).unwrap();
        assert_eq!(locate_in(None, None, &sub).unwrap(), fmu);
    }

    #[test]
    fn missing_fmu_explains_how_to_build_it() {
        let dir = tempfile::tempdir().unwrap();
        let message = locate_in(None, None, dir.path()).unwrap_err().to_string();
        assert!(message.contains("cargo xtask bundle"), "{message}");
        assert!(message.contains(DEFAULT_RELATIVE), "{message}");
        let missing = dir.path().join("nope.fmu");
        let message = locate_in(Some(&missing), None, dir.path())
            .unwrap_err()
            .to_string();
        assert!(message.contains("--fmu"), "{message}");
        assert!(message.contains("nope.fmu"), "{message}");
    }
}
