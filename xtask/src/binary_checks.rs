//! What each packaged binary must be, beyond exporting the FMI 2.0 and 3.0 APIs: the format and
//! architecture its folder promises, nothing public but the `fmi2*` and `fmi3*` functions, no glibc symbol
//! newer than 2.17 (so it loads on RHEL 7 and later, as fmpy's manylinux2014 wheels do), and
//! for macOS only libSystem linked, macOS 11.0 or older required, its own file as install name
//! and, on arm64, the signature Apple silicon demands.

use std::collections::BTreeSet;

use anyhow::{bail, ensure, Context, Result};
use object::elf;
use object::macho;
use object::read::elf::{ElfFile64, FileHeader, Sym};
use object::read::macho::{FatArch, LoadCommandVariant, MachHeader, MachOFatFile32, MachOFile64};
use object::{Endianness, Object, ObjectSymbol};

use crate::symbols::exported_functions;

/// The newest glibc a Linux binary may need.
pub const GLIBC_FLOOR: (u32, u32) = (2, 17);
/// The newest macOS a macOS binary may require (major, minor).
pub const MACOS_FLOOR: (u32, u32) = (11, 0);

/// The binary's kind, as its folder in the FMU promises it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Kind {
    /// ELF for x86_64 (`linux64`) or aarch64.
    Elf { machine: u16 },
    /// PE32+ for x86_64 (`win64`).
    Pe,
    /// A universal Mach-O with these CPU types (`darwin64`).
    MachO { cputypes: &'static [u32] },
}

/// Fails, naming the first rule broken, if `binary` (packaged as `file_name`) is not `kind`.
pub fn check(kind: Kind, file_name: &str, binary: &[u8]) -> Result<()> {
    match kind {
        Kind::Elf { machine } => check_elf(machine, binary),
        Kind::Pe => check_pe(binary),
        Kind::MachO { cputypes } => check_fat(cputypes, file_name, binary),
    }
}

/// The single-architecture binaries in `binary`: each slice of a universal Mach-O, or itself.
pub fn slices(binary: &[u8]) -> Result<Vec<&[u8]>> {
    match MachOFatFile32::parse(binary) {
        Ok(fat) => fat
            .arches()
            .iter()
            .map(|arch| Ok(arch.data(binary)?))
            .collect(),
        Err(_) => Ok(vec![binary]),
    }
}

/// Fails unless the exported names are exactly the FMI 2.0 and FMI 3.0 functions.
fn only_fmi(exported: &BTreeSet<String>) -> Result<()> {
    let wanted: BTreeSet<String> = exported_functions().map(str::to_owned).collect();
    let extra: Vec<&String> = exported.difference(&wanted).collect();
    let missing: Vec<&String> = wanted.difference(exported).collect();
    ensure!(
        missing.is_empty(),
        "the library does not export {}",
        join(&missing)
    );
    ensure!(
        extra.is_empty(),
        "the library exports {} besides the FMI 2.0 and 3.0 functions ({}{})",
        extra.len(),
        join(&extra[..extra.len().min(5)]),
        if extra.len() > 5 { ", …" } else { "" }
    );
    Ok(())
}

fn join(names: &[&String]) -> String {
    names
        .iter()
        .map(|s| s.as_str())
        .collect::<Vec<_>>()
        .join(", ")
}

fn check_elf(machine: u16, binary: &[u8]) -> Result<()> {
    let file = ElfFile64::<Endianness>::parse(binary).context("not a 64-bit ELF file")?;
    let endian = file.endian();
    let found = file.elf_header().e_machine(endian);
    ensure!(
        found == machine,
        "ELF machine {found}, expected {machine} for this folder"
    );
    let exported: BTreeSet<String> = file
        .dynamic_symbols()
        .filter(|s| s.is_definition() && s.is_global())
        .filter_map(|s| s.name().ok().map(str::to_owned))
        .collect();
    only_fmi(&exported)?;

    let sections = file.elf_section_table();
    let versions = sections
        .versions(endian, binary)?
        .context("the library has no symbol versions (not linked against glibc?)")?;
    let table = file.elf_dynamic_symbol_table();
    let mut too_new = Vec::new();
    for (index, symbol) in table.enumerate() {
        if symbol.st_shndx(endian) != elf::SHN_UNDEF {
            continue;
        }
        let Some(version) = versions.version(versions.version_index(endian, index))? else {
            continue;
        };
        let version = String::from_utf8_lossy(version.name());
        if glibc_version(&version).is_some_and(|v| v > GLIBC_FLOOR) {
            let name = String::from_utf8_lossy(symbol.name(endian, table.strings())?);
            too_new.push(format!("{name}@{version}"));
        }
    }
    ensure!(
        too_new.is_empty(),
        "the library needs glibc symbols newer than GLIBC_{}.{}: {}",
        GLIBC_FLOOR.0,
        GLIBC_FLOOR.1,
        too_new.join(", ")
    );
    Ok(())
}

/// `GLIBC_2.34` → (2, 34); other version names (`GCC_3.0`) → None.
fn glibc_version(name: &str) -> Option<(u32, u32)> {
    let mut parts = name.strip_prefix("GLIBC_")?.split('.');
    let major = parts.next()?.parse().ok()?;
    let minor = parts.next().map_or(Some(0), |m| m.parse().ok())?;
    Some((major, minor))
}

fn check_pe(binary: &[u8]) -> Result<()> {
    let file = object::read::pe::PeFile64::parse(binary).context("not a PE32+ file")?;
    ensure!(
        file.architecture() == object::Architecture::X86_64,
        "PE architecture {:?}, expected x86_64",
        file.architecture()
    );
    let exported: BTreeSet<String> = file
        .exports()?
        .iter()
        .map(|e| String::from_utf8_lossy(e.name()).into_owned())
        .collect();
    only_fmi(&exported)
}

fn check_fat(cputypes: &[u32], file_name: &str, binary: &[u8]) -> Result<()> {
    let fat = MachOFatFile32::parse(binary).context("not a universal (fat) Mach-O file")?;
    let found: Vec<u32> = fat.arches().iter().map(|a| a.cputype()).collect();
    ensure!(
        found == cputypes,
        "universal Mach-O holds CPU types {found:x?}, expected {cputypes:x?}"
    );
    for arch in fat.arches() {
        let slice = arch.data(binary)?;
        check_macho(arch.cputype(), file_name, slice)
            .with_context(|| format!("the {:?} slice", arch.architecture()))?;
    }
    Ok(())
}

fn check_macho(cputype: u32, file_name: &str, binary: &[u8]) -> Result<()> {
    let file = MachOFile64::<Endianness>::parse(binary).context("not a 64-bit Mach-O file")?;
    let endian = file.endian();
    let header = file.macho_header();
    ensure!(
        header.cputype(endian) == cputype,
        "Mach-O CPU type {:x}, expected {cputype:x}",
        header.cputype(endian)
    );
    ensure!(
        header.filetype(endian) == macho::MH_DYLIB,
        "Mach-O file type {}, not a dylib",
        header.filetype(endian)
    );
    let exported: BTreeSet<String> = file
        .exports()?
        .iter()
        .map(|e| {
            let name = String::from_utf8_lossy(e.name());
            name.strip_prefix('_').unwrap_or(&name).to_owned()
        })
        .collect();
    only_fmi(&exported)?;

    let wanted_id = format!("@rpath/{file_name}");
    let (mut id, mut minos, mut signed) = (None, None, false);
    let mut commands = file.macho_load_commands()?;
    while let Some(command) = commands.next()? {
        if command.cmd() == macho::LC_CODE_SIGNATURE {
            signed = true;
        }
        match command.variant()? {
            LoadCommandVariant::IdDylib(dylib) => {
                let name = command.string(endian, dylib.dylib.name)?;
                id = Some(String::from_utf8_lossy(name).into_owned());
            }
            LoadCommandVariant::Dylib(dylib) => {
                let name = String::from_utf8_lossy(command.string(endian, dylib.dylib.name)?);
                if name != "/usr/lib/libSystem.B.dylib" {
                    bail!("the library links {name}; only libSystem is allowed");
                }
            }
            LoadCommandVariant::BuildVersion(build) => {
                ensure!(
                    build.platform.get(endian) == macho::PLATFORM_MACOS,
                    "LC_BUILD_VERSION platform {}, not macOS",
                    build.platform.get(endian)
                );
                minos = Some(build.minos.get(endian));
            }
            _ => {}
        }
    }
    ensure!(
        id.as_deref() == Some(wanted_id.as_str()),
        "install name {id:?}, expected {wanted_id}"
    );
    let minos = minos.context("no LC_BUILD_VERSION: the minimum macOS is not stated")?;
    let (major, minor) = (minos >> 16, (minos >> 8) & 0xff);
    ensure!(
        (major, minor) <= MACOS_FLOOR,
        "the library requires macOS {major}.{minor}, newer than {}.{}",
        MACOS_FLOOR.0,
        MACOS_FLOOR.1
    );
    if cputype == macho::CPU_TYPE_ARM64 {
        ensure!(
            signed,
            "the arm64 slice has no code signature (Apple silicon refuses to load it)"
        );
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glibc_versions_are_read_and_others_ignored() {
        assert_eq!(glibc_version("GLIBC_2.17"), Some((2, 17)));
        assert_eq!(glibc_version("GLIBC_2.2.5"), Some((2, 2)));
        assert_eq!(glibc_version("GLIBC_2.34"), Some((2, 34)));
        assert!(glibc_version("GLIBC_2.34").unwrap() > GLIBC_FLOOR);
        assert_eq!(glibc_version("GCC_3.0"), None);
    }
}
