//! The packaged FMU path (c) computes exactly what the model loop (a) does, so the benchmark
//! ratio (c)/(a) compares equal work. Needs `cargo xtask bundle` first, like the tuner's tests.

use wmr_bench::{circle, fmu_path, model_run, PackagedFmu};

#[test]
fn the_packaged_fmu_computes_exactly_what_the_model_does() {
    let path = fmu_path();
    assert!(
        path.is_file(),
        "{} is missing: run `cargo xtask bundle` first",
        path.display()
    );
    let fmu = PackagedFmu::load(&path).expect("the FMU loads");
    let expected = model_run(&circle());
    // Twice: a second instance on the same loaded library must not see the first one's state.
    assert_eq!(fmu.run(), expected);
    assert_eq!(fmu.run(), expected);
}
