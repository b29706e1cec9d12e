//! `cargo xtask bundle --all-platforms`: the FMU library for every platform the FMUs carry,
//! built on this Linux machine (Debian 12) with the toolchain `scripts/install-cross.sh`
//! installs: Debian's rustc 1.96 (`rustc-web`) with `-Z build-std` for the targets rustup
//! cannot fetch here, zig through cargo-zigbuild for the glibc 2.17 floor of both Linux
//! binaries, mingw's gcc for Windows, and ld64.lld against zig's libSystem.tbd for macOS.
//!
//! std is built with `panic_unwind`, as the release profile's `panic = "unwind"` needs: the
//! boundary's `catch_unwind` must keep every panic inside the library on every platform.

use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use anyhow::{bail, Context, Result};
use object::macho;
use wmr_tracking::variables::Fmu;

use crate::binary_checks::{self, Kind};
use crate::symbols::exported_functions;

/// A platform the FMUs carry a binary for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Platform {
    /// x86_64 Linux, glibc 2.17 or newer.
    Linux64,
    /// aarch64 Linux, glibc 2.17 or newer. FMI 2.0 names no folder for it; this is FMI 3.0's.
    LinuxAarch64,
    /// x86_64 Windows.
    Win64,
    /// macOS 11.0 or newer, x86_64 and arm64 in one universal dylib.
    Darwin64,
}

impl Platform {
    pub const ALL: [Platform; 4] = [
        Platform::Linux64,
        Platform::LinuxAarch64,
        Platform::Win64,
        Platform::Darwin64,
    ];

    /// The folder under `binaries/`: FMI 2.0's names, and FMI 3.0's `aarch64-linux` where
    /// FMI 2.0 has none (docs/PLATFORMS.md).
    pub fn folder(self) -> &'static str {
        match self {
            Platform::Linux64 => "linux64",
            Platform::LinuxAarch64 => "aarch64-linux",
            Platform::Win64 => "win64",
            Platform::Darwin64 => "darwin64",
        }
    }

    pub fn extension(self) -> &'static str {
        match self {
            Platform::Linux64 | Platform::LinuxAarch64 => "so",
            Platform::Win64 => "dll",
            Platform::Darwin64 => "dylib",
        }
    }

    fn kind(self) -> Kind {
        match self {
            Platform::Linux64 => Kind::Elf {
                machine: object::elf::EM_X86_64,
            },
            Platform::LinuxAarch64 => Kind::Elf {
                machine: object::elf::EM_AARCH64,
            },
            Platform::Win64 => Kind::Pe,
            Platform::Darwin64 => Kind::MachO {
                cputypes: &[macho::CPU_TYPE_X86_64, macho::CPU_TYPE_ARM64],
            },
        }
    }
}

/// The two macOS architectures: (Rust target, ld64 `-arch`).
const DARWIN_TARGETS: [(&str, &str); 2] = [
    ("x86_64-apple-darwin", "x86_64"),
    ("aarch64-apple-darwin", "arm64"),
];
/// The oldest macOS the dylib runs on (also the objects' deployment target).
const MACOS_MIN: &str = "11.0";

/// Where the cross tools are, as `scripts/install-cross.sh` prints them.
struct Tools(HashMap<String, PathBuf>);

impl Tools {
    /// Installs what is missing and reads the paths.
    fn install(root: &Path) -> Result<Tools> {
        let output = Command::new(root.join("scripts/install-cross.sh"))
            .output()
            .context("running scripts/install-cross.sh")?;
        eprint!("{}", String::from_utf8_lossy(&output.stderr));
        if !output.status.success() {
            bail!("scripts/install-cross.sh failed ({})", output.status);
        }
        let paths = String::from_utf8(output.stdout)?
            .lines()
            .filter_map(|l| l.split_once('='))
            .map(|(k, v)| (k.to_owned(), PathBuf::from(v)))
            .collect();
        Ok(Tools(paths))
    }

    fn get(&self, name: &str) -> Result<&Path> {
        self.0
            .get(name)
            .map(PathBuf::as_path)
            .with_context(|| format!("scripts/install-cross.sh did not say where {name} is"))
    }

    /// A cargo (or cargo-zigbuild) command on Debian's toolchain, whichever cargo ran us.
    fn cargo(
        &self,
        program: &Path,
        subcommand: &str,
        root: &Path,
        target_dir: &Path,
    ) -> Result<Command> {
        let rustc = self.get("rustc")?;
        let cargo = self.get("cargo")?;
        let bin = cargo.parent().context("cargo's directory")?;
        let path = std::env::var_os("PATH").unwrap_or_default();
        let mut paths = vec![bin.to_path_buf()];
        paths.extend(std::env::split_paths(&path));
        let mut command = Command::new(program);
        command
            .current_dir(root)
            .env_remove("RUSTUP_TOOLCHAIN")
            .env_remove("RUSTC_WRAPPER")
            .env_remove("RUSTFLAGS")
            .env("CARGO", cargo)
            .env("RUSTC", rustc)
            .env("RUSTDOC", bin.join("rustdoc"))
            .env("PATH", std::env::join_paths(paths)?)
            // build-std is unstable; Debian's stable rustc allows it this way.
            .env("RUSTC_BOOTSTRAP", "1")
            .env("CARGO_ZIGBUILD_ZIG_PATH", self.get("zig")?)
            .env("MACOSX_DEPLOYMENT_TARGET", MACOS_MIN)
            .arg(subcommand)
            .arg("--target-dir")
            .arg(target_dir);
        Ok(command)
    }
}

fn run(mut command: Command, what: &str) -> Result<()> {
    let started = Instant::now();
    let status = command
        .status()
        .with_context(|| format!("running {command:?}"))?;
    if !status.success() {
        bail!("{what} failed ({status})");
    }
    eprintln!(
        "platforms: {what} in {:.1} s",
        started.elapsed().as_secs_f64()
    );
    Ok(())
}

/// The built libraries, before they are named after each FMU.
pub struct Libraries {
    linux64: Vec<u8>,
    linux_aarch64: Vec<u8>,
    win64: Vec<u8>,
    /// The static libraries the dylibs are linked from, one per macOS architecture.
    darwin_static: Vec<(&'static str, PathBuf)>,
    ld64: PathBuf,
    macos_sdk: PathBuf,
    scratch: PathBuf,
}

/// The arguments of every cross build.
const COMMON: [&str; 5] = [
    "--release",
    "--locked",
    "--package",
    "wmr-tracking",
    "--lib",
];
/// std without its `backtrace` feature (symbolising backtraces: gimli, addr2line, object): a
/// quarter less to build per target, and the FMU catches and logs every panic itself.
const BUILD_STD: [&str; 2] = [
    "-Zbuild-std=std,panic_unwind",
    "-Zbuild-std-features=panic-unwind",
];

/// Builds the library for every platform under `cross` (target/cross: the cross builds' own,
/// so that they can run beside the host's cargo without waiting on its lock; cached, so a
/// second run only checks). Two lanes side by side, each one target at a time in a target
/// directory of its own: each std build keeps about one core busy, so two lanes use both.
pub fn build_all(root: &Path, cross: &Path) -> Result<Libraries> {
    let tools = Tools::install(root)?;
    let (target_dir, darwin_dir) = (cross.join("linux-windows"), cross.join("darwin"));
    let darwin_static = std::thread::scope(|lanes| {
        let darwin = lanes.spawn(|| build_darwin(&tools, root, &darwin_dir));
        let others = build_linux_windows(&tools, root, &target_dir);
        let darwin = darwin
            .join()
            .unwrap_or_else(|panic| std::panic::resume_unwind(panic));
        others.and(darwin)
    })?;

    let read =
        |path: PathBuf| std::fs::read(&path).with_context(|| format!("reading {}", path.display()));
    let win64 = strip_pe(
        &target_dir.join("x86_64-pc-windows-gnu/release/wmr_tracking.dll"),
        &cross.join("platforms"),
    )?;
    Ok(Libraries {
        linux64: read(target_dir.join("x86_64-unknown-linux-gnu/release/libwmr_tracking.so"))?,
        linux_aarch64: read(
            target_dir.join("aarch64-unknown-linux-gnu/release/libwmr_tracking.so"),
        )?,
        win64: read(win64)?,
        darwin_static,
        ld64: PathBuf::from("/usr/bin/ld64.lld-22"),
        macos_sdk: tools.get("macos-sdk")?.to_path_buf(),
        scratch: cross.join("platforms"),
    })
}

/// Linux x86_64 and aarch64 (glibc 2.17, through cargo-zigbuild) and Windows (mingw-w64).
fn build_linux_windows(tools: &Tools, root: &Path, target_dir: &Path) -> Result<()> {
    let mut linux = tools.cargo(tools.get("zigbuild")?, "zigbuild", root, target_dir)?;
    linux
        .args(COMMON)
        .args(["--target", "x86_64-unknown-linux-gnu.2.17"]);
    run(linux, "linux64 (x86_64, glibc 2.17)")?;

    let mut arm = tools.cargo(tools.get("zigbuild")?, "zigbuild", root, target_dir)?;
    arm.args(COMMON)
        .args(["--target", "aarch64-unknown-linux-gnu.2.17"])
        .args(BUILD_STD);
    run(arm, "aarch64-linux (glibc 2.17, std built)")?;

    let mut windows = tools.cargo(tools.get("cargo")?, "build", root, target_dir)?;
    windows
        .args(COMMON)
        .args(["--target", "x86_64-pc-windows-gnu"])
        .args(BUILD_STD)
        .args([
            "--config",
            "target.x86_64-pc-windows-gnu.linker=\"x86_64-w64-mingw32-gcc\"",
        ]);
    run(windows, "win64 (mingw-w64, std built)")
}

/// Each macOS architecture's static library, linked per FMU later: each dylib's install
/// name is its own file. Returns (arch, archive).
fn build_darwin(
    tools: &Tools,
    root: &Path,
    target_dir: &Path,
) -> Result<Vec<(&'static str, PathBuf)>> {
    let mut darwin_static = Vec::new();
    for (target, arch) in DARWIN_TARGETS {
        let mut mac = tools.cargo(tools.get("cargo")?, "rustc", root, target_dir)?;
        mac.args(COMMON)
            .args(["--crate-type", "staticlib", "--target", target])
            .args(BUILD_STD);
        run(mac, &format!("darwin64 {arch} (static, std built)"))?;
        darwin_static.push((
            arch,
            target_dir
                .join(target)
                .join("release")
                .join("libwmr_tracking.a"),
        ));
    }
    Ok(darwin_static)
}

/// The DLL without its symbol table (mingw keeps it; it is 3/4 of the file).
fn strip_pe(dll: &Path, scratch: &Path) -> Result<PathBuf> {
    std::fs::create_dir_all(scratch)?;
    let stripped = scratch.join("wmr_tracking.dll");
    let mut strip = Command::new("x86_64-w64-mingw32-strip");
    strip.arg("--strip-all").arg("-o").arg(&stripped).arg(dll);
    run(strip, "win64 strip")?;
    Ok(stripped)
}

impl Libraries {
    /// `fmu`'s binaries: (path in the archive, bytes), each checked for its platform.
    pub fn binaries(&self, fmu: Fmu) -> Result<Vec<(String, Vec<u8>)>> {
        let identifier = fmu.model_identifier();
        let mut binaries = Vec::new();
        for platform in Platform::ALL {
            let file = format!("{identifier}.{}", platform.extension());
            let bytes = match platform {
                Platform::Linux64 => self.linux64.clone(),
                Platform::LinuxAarch64 => self.linux_aarch64.clone(),
                Platform::Win64 => self.win64.clone(),
                Platform::Darwin64 => self.link_darwin(&file)?,
            };
            binary_checks::check(platform.kind(), &file, &bytes)
                .with_context(|| format!("checking binaries/{}/{file}", platform.folder()))?;
            binaries.push((format!("binaries/{}/{file}", platform.folder()), bytes));
        }
        Ok(binaries)
    }

    /// Links one universal dylib named `file`: each architecture's static library with
    /// ld64.lld, exporting only the FMI 2.0 and 3.0 functions, then both slices in one fat file.
    fn link_darwin(&self, file: &str) -> Result<Vec<u8>> {
        std::fs::create_dir_all(&self.scratch)?;
        let exports = self.scratch.join("fmi.exp");
        let list: String = exported_functions().map(|f| format!("_{f}\n")).collect();
        std::fs::write(&exports, list)?;
        let mut slices = Vec::new();
        for (arch, archive) in &self.darwin_static {
            let out = self.scratch.join(format!("{arch}-{file}"));
            let mut link = Command::new(&self.ld64);
            link.args(["-arch", arch, "-dylib", "-dead_strip", "-x"])
                .args(["-platform_version", "macos", MACOS_MIN, MACOS_MIN])
                .args(["-install_name", &format!("@rpath/{file}")])
                .arg("-exported_symbols_list")
                .arg(&exports)
                .arg("-L")
                .arg(&self.macos_sdk)
                .arg("-lSystem")
                .arg("-force_load")
                .arg(archive)
                .arg("-o")
                .arg(&out);
            if *arch == "arm64" {
                link.arg("-adhoc_codesign");
            }
            let output = link.output().context("running ld64.lld-22")?;
            if !output.status.success() {
                bail!(
                    "linking {file} for {arch} failed:\n{}",
                    String::from_utf8_lossy(&output.stderr)
                );
            }
            slices.push(std::fs::read(&out)?);
        }
        fat(&slices)
    }
}

/// A universal Mach-O of `slices` (fat_header and fat_arch, big-endian; each slice at a
/// page-aligned offset, 16 KiB as arm64 needs).
fn fat(slices: &[Vec<u8>]) -> Result<Vec<u8>> {
    const ALIGN_LOG2: u32 = 14;
    const ALIGN: usize = 1 << ALIGN_LOG2;
    let word = |slice: &[u8], at: usize| -> Result<u32> {
        let bytes = slice
            .get(at..at + 4)
            .context("a Mach-O header is cut short")?;
        Ok(u32::from_le_bytes(bytes.try_into()?))
    };
    let count = u32::try_from(slices.len())?;
    let mut out = Vec::new();
    out.extend(macho::FAT_MAGIC.to_be_bytes());
    out.extend(count.to_be_bytes());
    let mut offset = ALIGN;
    for slice in slices {
        for field in [
            word(slice, 4)?,
            word(slice, 8)?,
            u32::try_from(offset)?,
            u32::try_from(slice.len())?,
            ALIGN_LOG2,
        ] {
            out.extend(field.to_be_bytes());
        }
        offset += slice.len().div_ceil(ALIGN) * ALIGN;
    }
    for slice in slices {
        out.resize(out.len().div_ceil(ALIGN) * ALIGN, 0);
        out.extend_from_slice(slice);
    }
    Ok(out)
}
