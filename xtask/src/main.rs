//! `cargo xtask bundle`: builds the cdylib, checks that every FMI 2.0 and FMI 3.0 symbol is
//! exported, and writes `target/fmu/WmrTracking.fmu`, `WmrController.fmu` and `WmrPlant.fmu`
//! and their FMI 3.0 versions under `target/fmu/fmi3/` (the same
//! library in each, named after the FMU's modelIdentifier; it tells the FMUs apart by their
//! GUID and by its file name). `cargo xtask codegen` refreshes the committed descriptions in
//! `modelDescription/` from the variable table.
#![forbid(unsafe_code)]

mod binary_checks;
mod cross_test;
mod documentation;
mod fmi3;
mod maths_imports;
mod platforms;
mod ssp;
mod symbols;

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand};
use wmr_tracking::variables::Fmu;
use zip::write::SimpleFileOptions;
use zip::{CompressionMethod, DateTime, ZipWriter};

#[derive(Parser)]
#[command(about = "Packaging tasks of the WmrTracking FMU")]
struct Cli {
    #[command(subcommand)]
    task: Task,
}

#[derive(Subcommand)]
enum Task {
    /// Build the release cdylib and package target/fmu/{WmrTracking,WmrController,WmrPlant}.fmu.
    Bundle {
        /// Package the debug build instead (for valgrind and debugging).
        #[arg(long)]
        debug: bool,
        /// Where to write WmrTracking.fmu (default: target/fmu/WmrTracking.fmu); the other
        /// FMUs go next to it.
        #[arg(long)]
        out: Option<PathBuf>,
        /// Carry a binary for every platform (linux64, aarch64-linux, win64, darwin64), each
        /// checked; installs the cross toolchain when missing (scripts/install-cross.sh).
        #[arg(long, conflicts_with = "debug")]
        all_platforms: bool,
    },
    /// Rewrite the descriptions in modelDescription/ and docs/VARIABLES.md's table.
    Codegen,
    /// Run WmrTracking.fmu's win64 and aarch64-linux binaries under wine and qemu-user and
    /// compare every output with linux64's (after `bundle --all-platforms`).
    CrossTest {
        /// The all-platform WmrTracking.fmu (default: target/fmu/WmrTracking.fmu).
        #[arg(long)]
        fmu: Option<PathBuf>,
    },
}

fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("xtask lives inside the workspace")
        .to_path_buf()
}

fn target_dir(root: &Path) -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map_or_else(|| root.join("target"), PathBuf::from)
}

fn build_library(root: &Path, debug: bool) -> Result<PathBuf> {
    let cargo = std::env::var_os("CARGO").unwrap_or_else(|| "cargo".into());
    let mut command = Command::new(cargo);
    command
        .current_dir(root)
        .args(["build", "--package", "wmr-tracking", "--lib"]);
    if !debug {
        command.arg("--release");
    }
    let status = command.status().context("running cargo build")?;
    if !status.success() {
        bail!("cargo build of the FMU library failed ({status})");
    }
    let library = target_dir(root)
        .join(if debug { "debug" } else { "release" })
        .join("libwmr_tracking.so");
    if !library.is_file() {
        bail!("the build did not produce {}", library.display());
    }
    Ok(library)
}

fn bundle(debug: bool, out: Option<PathBuf>, all_platforms: bool) -> Result<Vec<PathBuf>> {
    let root = workspace_root();
    let all = if all_platforms {
        Some(platforms::build_all(
            &root,
            &target_dir(&root).join("cross"),
        )?)
    } else {
        None
    };
    let host = if all.is_none() {
        let library = build_library(&root, debug)?;
        std::fs::read(&library).with_context(|| format!("reading {}", library.display()))?
    } else {
        Vec::new()
    };
    let tracking = out.unwrap_or_else(|| target_dir(&root).join("fmu").join("WmrTracking.fmu"));
    let mut written = Vec::new();
    let mut packaged = Vec::new();
    for fmu in Fmu::ALL {
        let path = match fmu {
            Fmu::Tracking => tracking.clone(),
            other => tracking.with_file_name(format!("{}.fmu", other.model_identifier())),
        };
        let binaries = match &all {
            Some(all) => all.binaries(fmu)?,
            None => {
                let identifier = fmu.model_identifier();
                symbols::check_exports(&host)
                    .with_context(|| format!("checking the exports of {identifier}.so"))?;
                vec![(format!("binaries/linux64/{identifier}.so"), host.clone())]
            }
        };
        package(fmu, &binaries, &path).with_context(|| format!("packaging {}", path.display()))?;
        written.push(path);
        packaged.push((fmu, binaries));
    }
    let system = tracking.with_extension("ssp");
    package_system(&written, &system).with_context(|| format!("packaging {}", system.display()))?;
    written.push(system);
    written.extend(fmi3::bundle(&packaged, &fmi3::directory(&tracking))?);
    Ok(written)
}

/// Writes the SSP archive: the variants' SSDs and parameter sets, and the split FMUs under
/// resources/.
fn package_system(fmus: &[PathBuf], path: &Path) -> Result<()> {
    let file = std::fs::File::create(path)?;
    let mut zip = ZipWriter::new(file);
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default())
        .unix_permissions(0o644);
    for (name, document) in ssp::documents() {
        zip.start_file(name, options)?;
        zip.write_all(document.as_bytes())?;
    }
    for (_, fmu) in ssp::ELEMENTS {
        let name = format!("{}.fmu", fmu.model_identifier());
        let source = fmus
            .iter()
            .find(|p| p.file_name().is_some_and(|f| f == name.as_str()))
            .with_context(|| format!("{name} was not packaged"))?;
        zip.start_file(format!("resources/{name}"), options)?;
        zip.write_all(&std::fs::read(source)?)?;
    }
    zip.finish()?;
    Ok(())
}

/// Writes the FMU `fmu` with its `binaries` (path in the archive, bytes) to `path`.
fn package(fmu: Fmu, binaries: &[(String, Vec<u8>)], path: &Path) -> Result<()> {
    let identifier = fmu.model_identifier();
    for (name, binary) in binaries {
        for slice in binary_checks::slices(binary)? {
            maths_imports::check_no_c_maths(slice)
                .with_context(|| format!("checking the imports of {name}"))?;
        }
    }
    let description = wmr_tracking::model_description(fmu);
    if !description.contains(&format!("modelIdentifier=\"{identifier}\"")) {
        bail!("the description of {identifier} names another modelIdentifier");
    }
    write_archive(fmu, description, binaries, path)
}

/// Writes the archive of `fmu` (either FMI version): `description`, `binaries` (path in the
/// archive, bytes) and the documentation.
fn write_archive(
    fmu: Fmu,
    description: &str,
    binaries: &[(String, Vec<u8>)],
    path: &Path,
) -> Result<()> {
    if let Some(parent) = path.parent() {
        std::fs::create_dir_all(parent)
            .with_context(|| format!("creating {}", parent.display()))?;
    }
    let file =
        std::fs::File::create(path).with_context(|| format!("creating {}", path.display()))?;
    let mut zip = ZipWriter::new(file);
    // A fixed timestamp keeps the archive reproducible.
    let options = SimpleFileOptions::default()
        .compression_method(CompressionMethod::Deflated)
        .last_modified_time(DateTime::default());
    let documentation = documentation::index_html(fmu);
    let mut entries: Vec<(&str, &[u8], u32)> =
        vec![("modelDescription.xml", description.as_bytes(), 0o644)];
    entries.extend(
        binaries
            .iter()
            .map(|(n, b)| (n.as_str(), b.as_slice(), 0o755)),
    );
    entries.push(("documentation/index.html", documentation.as_bytes(), 0o644));
    for (name, bytes, mode) in entries {
        zip.start_file(name, options.unix_permissions(mode))?;
        zip.write_all(bytes)?;
    }
    zip.finish()?;
    Ok(())
}

/// The committed copy of `fmu`'s description, relative to the workspace root.
fn committed_description(fmu: Fmu) -> PathBuf {
    let file = match fmu {
        Fmu::Tracking => "modelDescription.xml".to_owned(),
        other => format!("{}.modelDescription.xml", other.model_identifier()),
    };
    Path::new("modelDescription").join(file)
}

fn codegen() -> Result<()> {
    let root = workspace_root();
    for fmu in Fmu::ALL {
        let path = root.join(committed_description(fmu));
        std::fs::create_dir_all(path.parent().expect("has a parent"))?;
        std::fs::write(&path, wmr_tracking::model_description(fmu))
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    for fmu in Fmu::ALL {
        let path = root.join(fmi3::committed_description(fmu));
        std::fs::create_dir_all(path.parent().expect("has a parent"))?;
        std::fs::write(&path, wmr_tracking::model_description3(fmu))
            .with_context(|| format!("writing {}", path.display()))?;
        println!("wrote {}", path.display());
    }
    let page_path = root.join("docs/VARIABLES.md");
    let page = std::fs::read_to_string(&page_path)
        .with_context(|| format!("reading {}", page_path.display()))?;
    let fresh = documentation::refresh_variables_page(&page)
        .with_context(|| format!("{} lacks the variables markers", page_path.display()))?;
    std::fs::write(&page_path, fresh)?;
    println!("wrote {}", page_path.display());
    Ok(())
}

fn main() -> Result<()> {
    match Cli::parse().task {
        Task::Bundle {
            debug,
            out,
            all_platforms,
        } => {
            for fmu in bundle(debug, out, all_platforms)? {
                println!("wrote {}", fmu.display());
            }
        }
        Task::Codegen => codegen()?,
        Task::CrossTest { fmu } => {
            let root = workspace_root();
            let target = target_dir(&root);
            let fmu = fmu.unwrap_or_else(|| target.join("fmu").join("WmrTracking.fmu"));
            cross_test::cross_test(&root, &target, &fmu)?;
        }
    }
    Ok(())
}
