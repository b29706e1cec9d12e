//! Compiles the printf-style C logger the harness hands to the FMU.
fn main() {
    println!("cargo:rerun-if-changed=c/logger.c");
    cc::Build::new()
        .file("c/logger.c")
        .compile("harness_logger");
}
