//! The paths the benchmarks time, as plain functions, so the criterion benches, the
//! callgrind driver (`wmr-bench-run`) and the tests all run exactly the same code:
//!
//! - the floor ([`floor::floor_run`]): the same arithmetic as one hand-inlined loop, the
//!   yardstick for the others;
//! - (a) [`model_run`]: the model loop called directly;
//! - (b) [`CApi::run`]: the exported FMI C API in-process, through the harness;
//! - (c) [`PackagedFmu::run`]: the packaged FMU through the tuner's own runner
//!   (`wmr_tuner::fmu::Fmu::run`, the `fmi` crate underneath), so it measures the tuner's code.
//!
//! Each returns the same [`Outcome`] (the tuner's [`Metrics`], the figures of merit it reads),
//! so a test can check that every path does the same work before anything is timed. Path (e),
//! a whole tuning, is [`run_tuner`]; [`summary`] turns one `scripts/bench.sh` run into the
//! table of BENCHMARKS.md.

use std::error::Error;
use std::path::{Path, PathBuf};

use wmr_fmi_harness::{vr_of, Harness, Status};
use wmr_tracking::model::reference::ReferenceVelocity;
use wmr_tracking::model::{Params, Scenario, Simulation, Summary};
use wmr_tuner::config::Config;
use wmr_tuner::fmu::{Controller, Experiment, Fmu};
use wmr_tuner::metrics::{Metrics, BOOL_METRICS, INT_METRICS, REAL_METRICS};

pub mod floor;
pub mod summary;

/// One circle simulation runs to 80 s: 8,000 Euler steps of 10 ms.
pub const STOP_TIME: f64 = 80.0;

/// What one evaluation yields: every metric the tuner reads.
pub type Outcome = Metrics;

/// The outputs an FMU reports for `summary` (the model's own figures, no FMI in between).
pub fn outcome_of(summary: &Summary) -> Outcome {
    let s = summary;
    Metrics::from_outputs(
        [
            s.xe_max,
            s.ye_max,
            s.thetae_max,
            s.v_max,
            s.w_max,
            s.tau1_max,
            s.tau2_max,
            s.settling_time,
            s.band_ratio,
        ],
        [s.settled, s.torque_limit_exceeded],
        [i32::try_from(s.guard_steps).unwrap_or(i32::MAX)],
    )
}

/// The circle scenario with the model-based controller and the paper's gains: the FMU's
/// start values, so paths (b) and (c) need not set anything to run the same case.
pub fn circle() -> Params {
    Params::scenario(Scenario::Circle)
}

/// (a) One 80 s run of the model loop, no FMI in between.
pub fn model_run(params: &Params) -> Outcome {
    let mut simulation = Simulation::new(*params, 0.0, ReferenceVelocity::default(), 0)
        .expect("the circle parameters are valid");
    simulation
        .advance_to(STOP_TIME)
        .expect("the circle run does not diverge");
    outcome_of(&simulation.summary())
}

/// (b) The exported C API called in-process, with a host's callbacks made once.
pub struct CApi {
    harness: Harness,
    real_vrs: [u32; 9],
    bool_vrs: [u32; 2],
    int_vr: u32,
}

impl Default for CApi {
    fn default() -> Self {
        Self {
            harness: Harness::default(),
            real_vrs: REAL_METRICS.map(vr_of),
            bool_vrs: BOOL_METRICS.map(vr_of),
            int_vr: vr_of(INT_METRICS[0]),
        }
    }
}

impl CApi {
    /// Instantiate, setup, initialise, one `fmi2DoStep(0, 80)`, read the metrics, terminate
    /// and free.
    pub fn run(&self) -> Outcome {
        let instance = self.harness.instantiate("wmr-bench");
        instance.initialize(Some(STOP_TIME));
        assert_eq!(instance.do_step(0.0, STOP_TIME), Status::Ok);
        let mut reals = [0.0; 9];
        let status = instance.get_real_raw(Some(&self.real_vrs), 9, Some(&mut reals));
        assert_eq!(status, Status::Ok);
        let (status, booleans) = instance.get_booleans(&self.bool_vrs);
        assert_eq!(status, Status::Ok);
        let (status, integers) = instance.get_integers(&[self.int_vr]);
        assert_eq!(status, Status::Ok);
        assert_eq!(instance.terminate(), Status::Ok);
        Metrics::from_outputs(reals, [booleans[0], booleans[1]], [integers[0]])
        // `instance` drops here: fmi2FreeInstance
    }
}

/// (c) The packaged FMU through the tuner's runner: extracted and loaded once, then one fresh
/// instance per run, exactly as the tuner's evaluator runs it.
pub struct PackagedFmu {
    fmu: Fmu,
    experiment: Experiment,
}

impl PackagedFmu {
    /// Loads the FMU at `path` as the tuner does, with a config that sets nothing (the
    /// FMU's start values are the circle scenario).
    pub fn load(path: &Path) -> Result<Self, Box<dyn Error>> {
        let fmu = Fmu::load(path)?;
        let experiment = fmu.experiment(&Config::default(), Controller::ModelBased)?;
        Ok(Self { fmu, experiment })
    }

    /// One evaluation of the start gains, as the optimiser makes it (`Fmu::run`).
    pub fn run(&self) -> Outcome {
        self.fmu
            .run(&self.experiment, &self.experiment.start_gains)
            .expect("the circle run succeeds")
    }
}

/// The workspace root (this crate's parent folder).
pub fn workspace_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .parent()
        .expect("bench/ has a parent")
        .to_path_buf()
}

/// The cargo target folder: `$CARGO_TARGET_DIR`, else `target/` in the workspace.
pub fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| workspace_root().join("target"))
}

/// The packaged FMU: `$WMR_FMU`, else what `cargo xtask bundle` writes.
pub fn fmu_path() -> PathBuf {
    std::env::var_os("WMR_FMU")
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| target_dir().join("fmu/WmrTracking.fmu"))
}

/// The tuner's release binary: `$WMR_TUNER`, else `target/release/wmr-tuner`.
pub fn tuner_path() -> PathBuf {
    std::env::var_os("WMR_TUNER")
        .filter(|p| !p.is_empty())
        .map(PathBuf::from)
        .unwrap_or_else(|| target_dir().join("release/wmr-tuner"))
}

/// One whole scheme-1 tuning of the circle scenario on `threads` threads, through the tuner's
/// command line (its stable interface: the bench does not break while its library API
/// moves). Returns the JSON report it prints.
pub fn run_tuner(threads: usize) -> String {
    let tuner = tuner_path();
    let output = std::process::Command::new(&tuner)
        .env("WMR_FMU", fmu_path())
        .args(["optimize", "--scenario", "circle", "--quiet", "--json"])
        .args(["--threads", &threads.to_string()])
        .output()
        .unwrap_or_else(|e| {
            panic!(
                "cannot run {} ({e}): build it with `cargo build --release -p wmr-tuner`",
                tuner.display()
            )
        });
    assert!(
        output.status.success(),
        "{} optimize failed ({}): {}",
        tuner.display(),
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    String::from_utf8(output.stdout).expect("the JSON report is UTF-8")
}

/// Every core this process may use (`nproc`).
pub fn cores() -> usize {
    std::thread::available_parallelism().map_or(1, |n| n.get())
}

/// Where the benchmark side files and the summary go: `target/bench/`.
pub fn output_dir() -> PathBuf {
    target_dir().join("bench")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_c_api_computes_exactly_what_the_model_does() {
        let params = circle();
        let direct = model_run(&params);
        assert_eq!(CApi::default().run(), direct);
        // A settled run with the torque inside its limit is the case the tuner starts from.
        assert!(direct.settled && direct.settling_time > 0.0);
    }
}
