//! Which FMU the loaded library was packaged as. One library serves WmrTracking,
//! WmrController and WmrPlant; `cargo xtask bundle` copies it into each FMU as
//! `binaries/<platform>/<modelIdentifier>.<so|dll|dylib>`, as FMI requires. fmi2Instantiate chooses the
//! kind from the GUID, and a library whose file is named after one FMU accepts only that
//! FMU's GUID, so a host that mixes the FMUs up is told so. Under any other name (the
//! build's `libwmr_tracking.so`, linked in-process by tests) it serves all three. The file
//! name comes from `/proc/self/maps` on Linux and from the loader on Windows and macOS.
#![forbid(unsafe_code)]

use std::sync::OnceLock;

use crate::variables::Fmu;

/// The FMU the library file is named after, if any (read once).
pub fn packaged_as() -> Option<Fmu> {
    static PACKAGED: OnceLock<Option<Fmu>> = OnceLock::new();
    *PACKAGED.get_or_init(|| library_file().as_deref().and_then(fmu_of_file))
}

/// The FMU a library file name stands for: `…/WmrPlant.so` (or `…\WmrPlant.dll`,
/// `…/WmrPlant.dylib`) is WmrPlant.
pub fn fmu_of_file(path: &str) -> Option<Fmu> {
    let file = path.rsplit(['/', '\\']).next()?;
    let stem = [".so", ".dll", ".dylib"]
        .iter()
        .find_map(|extension| file.strip_suffix(extension))?;
    Fmu::ALL
        .into_iter()
        .find(|fmu| fmu.model_identifier() == stem)
}

#[cfg(any(windows, target_os = "macos"))]
use super::own_file::library_file;

/// The path of the mapped file that holds this function's code.
#[cfg(not(any(windows, target_os = "macos")))]
fn library_file() -> Option<String> {
    let address = library_file as fn() -> Option<String> as usize;
    let maps = std::fs::read_to_string("/proc/self/maps").ok()?;
    maps.lines().find_map(|line| {
        let mut fields = line.split_whitespace();
        let (start, end) = fields.next()?.split_once('-')?;
        let start = usize::from_str_radix(start, 16).ok()?;
        let end = usize::from_str_radix(end, 16).ok()?;
        let path = fields.nth(4)?;
        (start..end).contains(&address).then(|| path.to_owned())
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_packaged_file_names_its_fmu_and_the_build_output_none() {
        assert_eq!(
            fmu_of_file("/tmp/x/binaries/linux64/WmrPlant.so"),
            Some(Fmu::Plant)
        );
        assert_eq!(fmu_of_file("WmrController.so"), Some(Fmu::Controller));
        assert_eq!(fmu_of_file("/a/WmrTracking.so"), Some(Fmu::Tracking));
        assert_eq!(fmu_of_file("/a/libwmr_tracking.so"), None);
        assert_eq!(
            fmu_of_file(r"C:\fmu\binaries\win64\WmrPlant.dll"),
            Some(Fmu::Plant)
        );
        assert_eq!(fmu_of_file("/a/WmrController.dylib"), Some(Fmu::Controller));
        assert_eq!(fmu_of_file("/a/WmrPlant.dll.txt"), None);
        assert_eq!(fmu_of_file(r"C:\a\wmr_tracking.dll"), None);
        // The test binary itself is not named after an FMU.
        assert_eq!(packaged_as(), None);
    }
}
