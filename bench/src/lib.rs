//! The paths the benchmarks time, as plain functions, so the criterion benches, the
//! callgrind driver (`wmr-bench-run`) and the tests all run exactly the same code:
//!
//! - (a) [`model_run`]: the model loop called directly;
//! - (b) [`CApi::run`]: the exported FMI C API in-process, through the harness;
//! - (c) [`PackagedFmu::run`]: the packaged FMU through the `fmi` crate, as the tuner uses it.
//!
//! Each returns the same [`Outcome`] (the figures of merit the tuner reads), so a test can
//! check that every path does the same work before anything is timed. Path (e), a whole
//! tuning, is [`run_tuner`]; [`summary`] turns one `scripts/bench.sh` run into the table of
//! BENCHMARKS.md.

use std::error::Error;
use std::path::{Path, PathBuf};

use fmi::fmi2::binding::Fmi2Binding;
use fmi::fmi2::import::Fmi2Import;
use fmi::fmi2::instance::{CoSimulation, Common};
use fmi::traits::FmiImport;
use wmr_fmi_harness::{vr_of, Harness, Status};
use wmr_tracking::model::reference::ReferenceVelocity;
use wmr_tracking::model::{Params, Scenario, Simulation, Summary};

pub mod summary;

/// One circle simulation runs to 80 s: 8,000 Euler steps of 10 ms.
pub const STOP_TIME: f64 = 80.0;

/// The real-valued metrics read after a run, in [`Outcome::reals`] order (the tuner's order).
pub const REAL_METRICS: [&str; 9] = [
    "metrics.xe_max",
    "metrics.ye_max",
    "metrics.thetae_max",
    "metrics.v_max",
    "metrics.w_max",
    "metrics.tau1_max",
    "metrics.tau2_max",
    "metrics.settling_time",
    "metrics.band_ratio",
];

/// The Boolean metrics, in order.
pub const BOOLEAN_METRICS: [&str; 2] = ["metrics.settled", "metrics.torque_limit_exceeded"];

/// The Integer metric.
pub const INTEGER_METRIC: &str = "metrics.guard_steps";

/// What one evaluation yields: every metric the tuner reads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Outcome {
    /// The [`REAL_METRICS`], in order.
    pub reals: [f64; 9],
    /// `metrics.settled`.
    pub settled: bool,
    /// `metrics.torque_limit_exceeded`.
    pub torque_limit_exceeded: bool,
    /// `metrics.guard_steps`.
    pub guard_steps: i32,
}

impl Outcome {
    /// The outputs an FMU would report for `summary` under `params`.
    pub fn from_summary(params: &Params, summary: &Summary) -> Self {
        let s = summary;
        Self {
            reals: [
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
            settled: s.settled,
            torque_limit_exceeded: s.tau1_max > params.limits.tau1_max
                || s.tau2_max > params.limits.tau2_max,
            guard_steps: i32::try_from(s.guard_steps).unwrap_or(i32::MAX),
        }
    }

    /// `metrics.settling_time`.
    pub fn settling_time(&self) -> f64 {
        self.reals[7]
    }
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
    Outcome::from_summary(params, &simulation.summary())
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
            bool_vrs: BOOLEAN_METRICS.map(vr_of),
            int_vr: vr_of(INTEGER_METRIC),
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
        Outcome {
            reals,
            settled: booleans[0],
            torque_limit_exceeded: booleans[1],
            guard_steps: integers[0],
        } // `instance` drops here: fmi2FreeInstance
    }
}

/// (c) The packaged FMU through the `fmi` crate: extracted and loaded once, then one fresh
/// instance per run, as the tuner's evaluator does.
pub struct PackagedFmu {
    import: Fmi2Import,
    /// Keeps the library mapped between instances (the tuner holds it for the same reason).
    _library: Fmi2Binding,
    real_vrs: [u32; 9],
    bool_vrs: [u32; 2],
    int_vr: u32,
}

impl PackagedFmu {
    /// Extracts the FMU at `path`, loads its library and resolves the metrics by name.
    pub fn load(path: &Path) -> Result<Self, Box<dyn Error>> {
        let import: Fmi2Import = fmi::import::from_path(path)?;
        let description = import.model_description();
        let identifier = &description
            .co_simulation
            .as_ref()
            .ok_or("the FMU has no Co-Simulation interface")?
            .model_identifier;
        let library = import.binding(identifier)?;
        let resolve = |name: &str| -> Result<u32, Box<dyn Error>> {
            Ok(description
                .model_variable_by_name(name)
                .map_err(|_| format!("the FMU has no variable {name}"))?
                .value_reference)
        };
        let mut real_vrs = [0; 9];
        for (vr, name) in real_vrs.iter_mut().zip(REAL_METRICS) {
            *vr = resolve(name)?;
        }
        let bool_vrs = [resolve(BOOLEAN_METRICS[0])?, resolve(BOOLEAN_METRICS[1])?];
        let int_vr = resolve(INTEGER_METRIC)?;
        Ok(Self {
            import,
            _library: library,
            real_vrs,
            bool_vrs,
            int_vr,
        })
    }

    /// The same call sequence as [`CApi::run`], through the `fmi` crate's bindings.
    pub fn run(&self) -> Outcome {
        let mut instance = self
            .import
            .instantiate_cs("wmr-bench", false, false)
            .expect("fmi2Instantiate");
        Common::setup_experiment(&mut instance, None, 0.0, Some(STOP_TIME))
            .expect("fmi2SetupExperiment");
        Common::enter_initialization_mode(&mut instance).expect("fmi2EnterInitializationMode");
        Common::exit_initialization_mode(&mut instance).expect("fmi2ExitInitializationMode");
        instance.do_step(0.0, STOP_TIME, true).expect("fmi2DoStep");
        let mut reals = [0.0; 9];
        instance
            .get_real(&self.real_vrs, &mut reals)
            .expect("fmi2GetReal");
        let mut booleans = [0; 2];
        instance
            .get_boolean(&self.bool_vrs, &mut booleans)
            .expect("fmi2GetBoolean");
        let mut integer = [0; 1];
        instance
            .get_integer(&[self.int_vr], &mut integer)
            .expect("fmi2GetInteger");
        Common::terminate(&mut instance).expect("fmi2Terminate");
        Outcome {
            reals,
            settled: booleans[0] != 0,
            torque_limit_exceeded: booleans[1] != 0,
            guard_steps: integer[0],
        } // `instance` drops here: fmi2FreeInstance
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
        assert!(direct.settled && direct.settling_time() > 0.0);
    }
}
