//! Builds the foreign plant FMU of the co-simulation tests: `plant.c` compiled with `cc` and
//! zipped with its modelDescription.xml (optionally edited, for the rejection tests).

use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The sources, shared with the Python tests.
pub fn source_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/foreign_plant")
}

/// The foreign plant's model identifier (the library's name).
pub const IDENTIFIER: &str = "HeavyLagPlant";

/// Its modelDescription.xml as shipped.
pub fn model_description() -> String {
    std::fs::read_to_string(source_dir().join("modelDescription.xml"))
        .expect("the foreign plant's modelDescription.xml is readable")
}

/// Compiles the plant once into `dir` and returns the library's path; with `host_symbol`, a
/// plant that needs that symbol from the host process (as PythonFMU's libraries need
/// libpython's), which no library provides, so the loader refuses it.
pub fn library_needing(dir: &Path, host_symbol: Option<&str>) -> PathBuf {
    let out = dir.join(match host_symbol {
        None => format!("{IDENTIFIER}.so"),
        Some(symbol) => format!("{IDENTIFIER}-{symbol}.so"),
    });
    if out.is_file() {
        return out;
    }
    let mut cc = Command::new("cc");
    cc.args(["-shared", "-fPIC", "-O2", "-o"]).arg(&out);
    if let Some(symbol) = host_symbol {
        cc.arg(format!("-DHOST_SYMBOL={symbol}"));
    }
    let status = cc
        .arg(source_dir().join("plant.c"))
        .arg("-lm")
        .status()
        .expect("the C compiler `cc` runs (the tests need it to build the foreign plant)");
    assert!(
        status.success(),
        "cc failed to build the foreign plant: {status}"
    );
    out
}

/// `dir/NAME.fmu` with `description` as its modelDescription.xml and the compiled plant.
pub fn fmu(dir: &Path, name: &str, description: &str) -> PathBuf {
    fmu_needing(dir, name, description, None)
}

/// [`fmu`] with the library of [`library_needing`].
pub fn fmu_needing(
    dir: &Path,
    name: &str,
    description: &str,
    host_symbol: Option<&str>,
) -> PathBuf {
    let library =
        std::fs::read(library_needing(dir, host_symbol)).expect("the compiled plant is readable");
    let path = dir.join(format!("{name}.fmu"));
    let file = std::fs::File::create(&path).expect("the FMU file can be created");
    let mut zip = zip::ZipWriter::new(file);
    let options =
        zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    zip.start_file("modelDescription.xml", options).unwrap();
    zip.write_all(description.as_bytes()).unwrap();
    zip.start_file(format!("binaries/linux64/{IDENTIFIER}.so"), options)
        .unwrap();
    zip.write_all(&library).unwrap();
    zip.finish().expect("the FMU is written");
    path
}

/// The `[plant_fmu]` table that maps our names to the foreign plant's.
pub const MAPPING: &str = r#"
[plant_fmu]
tau1 = "torque_left"
tau2 = "torque_right"
x = "pos_x"
y = "pos_y"
theta = "heading"
v = "speed"
w = "yaw_rate"
initial.x0 = "x_start"
initial.y0 = "y_start"
initial.theta0 = "heading_start"
"#;
