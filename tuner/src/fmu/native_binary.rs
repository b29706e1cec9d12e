//! The fmi crate looks for an FMI 2.0 binary of a Linux ARM machine in `binaries/linux64`, as
//! fmpy does (FMI 2.0 names no aarch64 folder); our FMUs carry it in `binaries/aarch64-linux`,
//! FMI 3.0's name. Before binding, the machine's own binary is put where the crate looks, in
//! the crate's extracted copy only: the archive is not touched.

use std::path::Path;

/// Makes the FMI 2.0 import extracted in `archive` bind this machine's binary of `identifier`,
/// when the FMU carries one in a folder the fmi crate does not look in.
pub fn prefer_native(archive: &Path, identifier: &str) -> std::io::Result<()> {
    prefer(
        archive,
        identifier,
        std::env::consts::OS,
        std::env::consts::ARCH,
    )
}

fn prefer(dir: &Path, identifier: &str, os: &str, arch: &str) -> std::io::Result<()> {
    // (our folder, the folder the crate reads) for each platform where they differ.
    let (ours, crates) = match (os, arch) {
        ("linux", "aarch64") => ("aarch64-linux", "linux64"),
        _ => return Ok(()),
    };
    let file = format!("{identifier}.so");
    let source = dir.join("binaries").join(ours).join(&file);
    if !source.is_file() {
        // An FMU that follows the crate's convention (or has no such binary): as it is.
        return Ok(());
    }
    let target = dir.join("binaries").join(crates);
    std::fs::create_dir_all(&target)?;
    std::fs::copy(&source, target.join(&file))?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn fmu(entries: &[(&str, &str)]) -> tempfile::TempDir {
        let dir = tempfile::tempdir().unwrap();
        for (entry, content) in entries {
            let path = dir.path().join("binaries").join(entry);
            std::fs::create_dir_all(path.parent().unwrap()).unwrap();
            std::fs::write(path, content).unwrap();
        }
        dir
    }

    fn linux64(dir: &Path) -> String {
        std::fs::read_to_string(dir.join("binaries/linux64/WmrTracking.so")).unwrap()
    }

    #[test]
    fn linux_arm_binds_the_aarch64_binary() {
        let dir = fmu(&[
            ("linux64/WmrTracking.so", "x86_64"),
            ("aarch64-linux/WmrTracking.so", "aarch64"),
        ]);
        prefer(dir.path(), "WmrTracking", "linux", "aarch64").unwrap();
        assert_eq!(linux64(dir.path()), "aarch64");
    }

    #[test]
    fn other_platforms_and_fmus_without_it_are_left_alone() {
        let dir = fmu(&[
            ("linux64/WmrTracking.so", "x86_64"),
            ("aarch64-linux/WmrTracking.so", "aarch64"),
        ]);
        prefer(dir.path(), "WmrTracking", "linux", "x86_64").unwrap();
        prefer(dir.path(), "WmrTracking", "windows", "x86_64").unwrap();
        assert_eq!(linux64(dir.path()), "x86_64");
        let plain = fmu(&[("linux64/WmrTracking.so", "x86_64")]);
        prefer(plain.path(), "WmrTracking", "linux", "aarch64").unwrap();
        assert_eq!(linux64(plain.path()), "x86_64");
    }
}
