//! Instances are independent: twice as many instances as cores, stepped in parallel threads
//! (each with its own host and logger), give bit-identical traces to the same runs one after
//! another; so does the packaged shared library from target/fmu/WmrTracking.fmu, loaded with
//! libloading, stepped in parallel too. The same for FMI 3.0 instances (in-process, and the
//! packaged target/fmu/fmi3/WmrTracking.fmu), whose traces also equal FMI 2.0's.
//! Model Exchange instances of both versions, stepped in parallel, equal their Co-Simulation
//! twins bit for bit.
#![allow(unsafe_code)]

mod reliability_common;

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::path::{Path, PathBuf};
use std::sync::Barrier;
use std::thread;

use reliability_common::{restore, rng, save, Fmi, Run, Trace};
use wmr_fmi_harness::fmi3::Harness3;
use wmr_fmi_harness::{vr, Harness, Status, Var, VARIABLES};
use wmr_tracking::fmi2::ffi::fmi2CallbackFunctions;
use wmr_tracking::fmi2::variables::{Causality, Fmu, Kind};
use wmr_tracking::fmi3::ffi::{fmi3InstanceEnvironment, fmi3LogMessageCallback};

fn workers() -> usize {
    2 * thread::available_parallelism().map_or(2, |n| n.get())
}

/// Worker `index`'s run: a different random scenario, controller, gains and grid for each.
fn run_of(index: usize) -> Run {
    Run::random(&mut rng(1000 + index as u64), 40.0)
}

/// Worker `index`'s run on `instance`, with a save/restore through bytes half-way; the trace.
fn worker(instance: &impl Fmi, index: usize, start: Option<&Barrier>) -> Trace {
    let run = run_of(index);
    run.start(instance);
    if let Some(barrier) = start {
        barrier.wait();
    }
    let half = run.steps.len() / 2;
    let mut trace = run.steps_between(instance, 0, half);
    let (state, bytes) = save(instance);
    assert_eq!(instance.drop_state(state), Status::Ok);
    restore(instance, &bytes);
    if trace.last().is_none_or(|(s, _)| *s == Status::Ok) {
        trace.extend(run.steps_from(instance, half));
    }
    trace
}

/// One worker's run in-process through FMI 2.0; the trace.
fn in_process(index: usize, start: Option<&Barrier>) -> Trace {
    let host = Harness::default();
    let name = format!("worker {index}");
    let trace = worker(&host.instantiate(&name), index, start);
    // Each host hears only of its own instance, whatever the others do meanwhile.
    assert!(host.records().iter().all(|r| r.instance == name));
    trace
}

/// One worker's run in-process through FMI 3.0; the trace.
fn in_process3(index: usize, start: Option<&Barrier>) -> Trace {
    let host = Harness3::default();
    let instance = host.instantiate(Fmu::Tracking);
    // Something each host hears (an error naming this worker), and nothing from the others:
    // the logger's environment pointer is the instance's own.
    let marker = format!("worker {index}");
    assert_eq!(instance.set_debug_logging(true, &[&marker]), Status::Error);
    assert_eq!(instance.reset(), Status::Ok);
    let trace = worker(&instance, index, start);
    let records = host.records();
    let refusals: Vec<_> = records
        .iter()
        .filter(|r| r.message.contains("is not declared"))
        .collect();
    assert!(
        refusals.len() == 1 && refusals[0].message.contains(&format!("'{marker}'")),
        "{marker} heard {refusals:?}"
    );
    trace
}

/// The traces of `n` workers run one after another, then in parallel threads.
fn sequential_and_parallel<T: Send>(
    n: usize,
    work: impl Fn(usize, Option<&Barrier>) -> T + Sync,
) -> (Vec<T>, Vec<T>) {
    let sequential: Vec<_> = (0..n).map(|i| work(i, None)).collect();
    let barrier = Barrier::new(n);
    let parallel: Vec<_> = thread::scope(|s| {
        let handles: Vec<_> = (0..n)
            .map(|i| {
                let (work, barrier) = (&work, &barrier);
                s.spawn(move || work(i, Some(barrier)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    (sequential, parallel)
}

/// The in-process runs of `n` workers reduced to what the packaged tests see: the status and
/// the Real outputs.
fn packaged_view(
    n: usize,
    in_process: fn(usize, Option<&Barrier>) -> Trace,
) -> Vec<Vec<(i32, Vec<u64>)>> {
    let reals = real_outputs().len();
    (0..n)
        .map(|i| {
            in_process(i, None)
                .into_iter()
                .map(|(s, out)| (s as i32, out[..reals].to_vec()))
                .collect()
        })
        .collect()
}

#[test]
fn parallel_instances_match_sequential_runs_bit_for_bit() {
    let (sequential, parallel) = sequential_and_parallel(workers(), in_process);
    for (i, (p, q)) in parallel.iter().zip(&sequential).enumerate() {
        assert!(p.len() > 10, "worker {i} ran {} steps", p.len());
        assert!(
            p == q,
            "worker {i}: the parallel run differs from the sequential one"
        );
    }
}

#[test]
fn parallel_fmi3_instances_match_sequential_runs_and_fmi2_bit_for_bit() {
    let n = workers();
    let (sequential, parallel) = sequential_and_parallel(n, in_process3);
    for (i, (p, q)) in parallel.iter().zip(&sequential).enumerate() {
        assert!(p.len() > 10, "worker {i} ran {} steps", p.len());
        assert!(
            p == q,
            "worker {i}: the parallel FMI 3.0 run differs from the sequential one"
        );
        assert!(
            *q == in_process(i, None),
            "worker {i}: the FMI 3.0 run differs from the FMI 2.0 one"
        );
    }
}

type Component = *mut c_void;
type Instantiate = unsafe extern "C" fn(
    *const c_char,
    c_int,
    *const c_char,
    *const c_char,
    *const fmi2CallbackFunctions,
    c_int,
    c_int,
) -> Component;
type Setup = unsafe extern "C" fn(Component, c_int, f64, f64, c_int, f64) -> c_int;
type Plain = unsafe extern "C" fn(Component) -> c_int;
type DoStep = unsafe extern "C" fn(Component, f64, f64, c_int) -> c_int;
type SetReal = unsafe extern "C" fn(Component, *const c_uint, usize, *const f64) -> c_int;
type GetReal = unsafe extern "C" fn(Component, *const c_uint, usize, *mut f64) -> c_int;
type SetInteger = unsafe extern "C" fn(Component, *const c_uint, usize, *const c_int) -> c_int;
type SetBoolean = SetInteger;
type Free = unsafe extern "C" fn(Component);

/// The packaged library's entry points.
struct Packaged {
    instantiate: Instantiate,
    setup: Setup,
    enter: Plain,
    exit: Plain,
    do_step: DoStep,
    set_real: SetReal,
    get_real: GetReal,
    set_integer: SetInteger,
    set_boolean: SetBoolean,
    free: Free,
    _library: libloading::Library,
}

/// The FMU to load: $WMR_FMU, or target/fmu/WmrTracking.fmu as `cargo xtask bundle` makes it.
fn fmu_path() -> PathBuf {
    std::env::var_os("WMR_FMU").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/WmrTracking.fmu"),
        PathBuf::from,
    )
}

/// Whether the packaged FMU must be there and current (scripts/reliability.sh bundles it).
fn required() -> bool {
    std::env::var_os("WMR_REQUIRE_FMU").is_some()
}

/// The shared library `binary` of the FMU archive at `fmu`, copied out and loaded, if the
/// archive is there and its description is `description` (else skipped, or failed).
fn open_library(fmu: &Path, description: &str, binary: &str) -> Option<libloading::Library> {
    let Ok(file) = std::fs::File::open(fmu) else {
        assert!(!required(), "no packaged FMU at {}", fmu.display());
        eprintln!(
            "skipped: no packaged FMU at {} (cargo xtask bundle)",
            fmu.display()
        );
        return None;
    };
    let mut archive = zip::ZipArchive::new(file).expect("the FMU is a zip archive");
    let mut packaged_description = String::new();
    std::io::Read::read_to_string(
        &mut archive
            .by_name("modelDescription.xml")
            .expect("a model description"),
        &mut packaged_description,
    )
    .unwrap();
    if packaged_description != description {
        assert!(!required(), "the FMU at {} is stale", fmu.display());
        eprintln!(
            "skipped: the FMU at {} is stale (cargo xtask bundle)",
            fmu.display()
        );
        return None;
    }
    let mut entry = archive
        .by_name(binary)
        .unwrap_or_else(|_| panic!("the FMU has {binary}"));
    // One directory per archive: the FMI 2.0 and 3.0 tests load theirs at the same time.
    let dir = std::env::temp_dir().join(format!(
        "wmr-reliability-{}-{}",
        std::process::id(),
        binary.replace('/', "-")
    ));
    std::fs::create_dir_all(&dir).unwrap();
    let so = dir.join("WmrTracking.so");
    std::io::copy(&mut entry, &mut std::fs::File::create(&so).unwrap()).unwrap();
    // SAFETY: the FMU's own library; its initialisers do nothing unusual.
    let library = unsafe { libloading::Library::new(&so) }.expect("the library loads");
    std::fs::remove_dir_all(&dir).ok();
    Some(library)
}

fn load() -> Option<Packaged> {
    let library = open_library(
        &fmu_path(),
        wmr_tracking::MODEL_DESCRIPTION,
        "binaries/linux64/WmrTracking.so",
    )?;
    // SAFETY: each symbol has the C type of the FMI 2.0 header it is declared with here.
    unsafe {
        Some(Packaged {
            instantiate: *library.get(b"fmi2Instantiate\0").unwrap(),
            setup: *library.get(b"fmi2SetupExperiment\0").unwrap(),
            enter: *library.get(b"fmi2EnterInitializationMode\0").unwrap(),
            exit: *library.get(b"fmi2ExitInitializationMode\0").unwrap(),
            do_step: *library.get(b"fmi2DoStep\0").unwrap(),
            set_real: *library.get(b"fmi2SetReal\0").unwrap(),
            get_real: *library.get(b"fmi2GetReal\0").unwrap(),
            set_integer: *library.get(b"fmi2SetInteger\0").unwrap(),
            set_boolean: *library.get(b"fmi2SetBoolean\0").unwrap(),
            free: *library.get(b"fmi2FreeInstance\0").unwrap(),
            _library: library,
        })
    }
}

fn real_outputs() -> Vec<u32> {
    VARIABLES
        .iter()
        .filter(|v| v.causality == Causality::Output && matches!(v.kind, Kind::Real { .. }))
        .map(|v| v.value_reference())
        .collect()
}

/// Worker `index`'s run through the packaged library: status and Real outputs per step.
fn packaged(api: &Packaged, index: usize, start: Option<&Barrier>) -> Vec<(i32, Vec<u64>)> {
    let host = Harness::default();
    let run = run_of(index);
    let outputs = real_outputs();
    let mut trace = Vec::new();
    // SAFETY: the FMI 2.0 calling sequence with live, correctly sized arrays; the callbacks
    // outlive the instance, which is freed once at the end.
    let guid = std::ffi::CString::new(wmr_tracking::GUID).unwrap();
    unsafe {
        let c = (api.instantiate)(
            c"packaged".as_ptr(),
            1,
            guid.as_ptr(),
            c"file:///nonexistent".as_ptr(),
            host.callbacks_ptr(),
            0,
            0,
        );
        assert!(!c.is_null(), "the packaged FMU instantiates");
        let (vrs, values): (Vec<u32>, Vec<f64>) = run.reals.iter().copied().unzip();
        assert_eq!(
            (api.set_real)(c, vrs.as_ptr(), vrs.len(), values.as_ptr()),
            0
        );
        let controller = [run.controller as c_int];
        assert_eq!(
            (api.set_integer)(c, &vr(Var::Controller), 1, controller.as_ptr()),
            0
        );
        let saturation = [c_int::from(run.saturation)];
        let saturation_vr = vr(Var::ActuatorSaturation);
        assert_eq!(
            (api.set_boolean)(c, &saturation_vr, 1, saturation.as_ptr()),
            0
        );
        let stop = run.stop.unwrap_or(0.0);
        assert_eq!(
            (api.setup)(c, 0, 0.0, 0.0, c_int::from(run.stop.is_some()), stop),
            0
        );
        assert_eq!((api.enter)(c), 0);
        assert_eq!((api.exit)(c), 0);
        if let Some(barrier) = start {
            barrier.wait();
        }
        let mut t = 0.0;
        for h in &run.steps {
            let status = (api.do_step)(c, t, *h, 0);
            let mut values = vec![f64::NAN; outputs.len()];
            let got = (api.get_real)(c, outputs.as_ptr(), outputs.len(), values.as_mut_ptr());
            assert_eq!(got, 0);
            trace.push((status, values.iter().map(|v| v.to_bits()).collect()));
            if status != 0 {
                break;
            }
            t += h;
        }
        (api.free)(c);
    }
    trace
}

#[test]
fn the_packaged_library_runs_in_parallel_bit_for_bit() {
    let Some(api) = load() else { return };
    let n = workers();
    let expected = packaged_view(n, in_process);
    let (sequential, parallel) = sequential_and_parallel(n, |i, start| packaged(&api, i, start));
    for i in 0..n {
        assert!(
            parallel[i] == sequential[i],
            "worker {i}: parallel != sequential"
        );
        // Only a freshly bundled library must equal this build (code may have changed since).
        assert!(
            !required() || sequential[i] == expected[i],
            "worker {i}: the packaged library differs from the in-process build"
        );
    }
}

type Instance3 = *mut c_void;
type Instantiate3 = unsafe extern "C" fn(
    *const c_char,
    *const c_char,
    *const c_char,
    u8,
    u8,
    u8,
    u8,
    *const c_uint,
    usize,
    fmi3InstanceEnvironment,
    Option<fmi3LogMessageCallback>,
    *const c_void,
) -> Instance3;
type Enter3 = unsafe extern "C" fn(Instance3, u8, f64, f64, u8, f64) -> c_int;
type Plain3 = unsafe extern "C" fn(Instance3) -> c_int;
type DoStep3 =
    unsafe extern "C" fn(Instance3, f64, f64, u8, *mut u8, *mut u8, *mut u8, *mut f64) -> c_int;
type SetFloat64 = unsafe extern "C" fn(Instance3, *const c_uint, usize, *const f64, usize) -> c_int;
type GetFloat64 = unsafe extern "C" fn(Instance3, *const c_uint, usize, *mut f64, usize) -> c_int;
type SetInt64 = unsafe extern "C" fn(Instance3, *const c_uint, usize, *const i64, usize) -> c_int;
type SetBoolean3 = unsafe extern "C" fn(Instance3, *const c_uint, usize, *const u8, usize) -> c_int;
type Free3 = unsafe extern "C" fn(Instance3);

/// The packaged FMI 3.0 library's entry points.
struct Packaged3 {
    instantiate: Instantiate3,
    enter: Enter3,
    exit: Plain3,
    do_step: DoStep3,
    set_float64: SetFloat64,
    get_float64: GetFloat64,
    set_int64: SetInt64,
    set_boolean: SetBoolean3,
    free: Free3,
    _library: libloading::Library,
}

/// The FMI 3.0 FMU to load: $WMR_FMU3, or target/fmu/fmi3/WmrTracking.fmu.
fn fmu3_path() -> PathBuf {
    std::env::var_os("WMR_FMU3").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/fmi3/WmrTracking.fmu"),
        PathBuf::from,
    )
}

fn load3() -> Option<Packaged3> {
    let library = open_library(
        &fmu3_path(),
        wmr_tracking::model_description3(Fmu::Tracking),
        "binaries/x86_64-linux/WmrTracking.so",
    )?;
    // SAFETY: each symbol has the C type of the FMI 3.0 header it is declared with here.
    unsafe {
        Some(Packaged3 {
            instantiate: *library.get(b"fmi3InstantiateCoSimulation\0").unwrap(),
            enter: *library.get(b"fmi3EnterInitializationMode\0").unwrap(),
            exit: *library.get(b"fmi3ExitInitializationMode\0").unwrap(),
            do_step: *library.get(b"fmi3DoStep\0").unwrap(),
            set_float64: *library.get(b"fmi3SetFloat64\0").unwrap(),
            get_float64: *library.get(b"fmi3GetFloat64\0").unwrap(),
            set_int64: *library.get(b"fmi3SetInt64\0").unwrap(),
            set_boolean: *library.get(b"fmi3SetBoolean\0").unwrap(),
            free: *library.get(b"fmi3FreeInstance\0").unwrap(),
            _library: library,
        })
    }
}

/// Worker `index`'s run through the packaged FMI 3.0 library: status and Real outputs per
/// step.
fn packaged3(api: &Packaged3, index: usize, start: Option<&Barrier>) -> Vec<(i32, Vec<u64>)> {
    let host = Harness3::default();
    let (environment, logger) = host.logger();
    let run = run_of(index);
    let outputs = real_outputs();
    let mut trace = Vec::new();
    let token = std::ffi::CString::new(wmr_tracking::instantiation_token(Fmu::Tracking)).unwrap();
    // SAFETY: the FMI 3.0 calling sequence with live, correctly sized arrays and
    // out-parameters; the host's log outlives the instance, which is freed once at the end.
    unsafe {
        let c = (api.instantiate)(
            c"packaged".as_ptr(),
            token.as_ptr(),
            std::ptr::null(),
            0,
            0,
            0,
            0,
            std::ptr::null(),
            0,
            environment,
            Some(logger),
            std::ptr::null(),
        );
        assert!(!c.is_null(), "the packaged FMI 3.0 FMU instantiates");
        let (vrs, values): (Vec<u32>, Vec<f64>) = run.reals.iter().copied().unzip();
        let n = vrs.len();
        assert_eq!((api.set_float64)(c, vrs.as_ptr(), n, values.as_ptr(), n), 0);
        let controller = [run.controller as i64];
        assert_eq!(
            (api.set_int64)(c, &vr(Var::Controller), 1, controller.as_ptr(), 1),
            0
        );
        let saturation = [u8::from(run.saturation)];
        let saturation_vr = vr(Var::ActuatorSaturation);
        assert_eq!(
            (api.set_boolean)(c, &saturation_vr, 1, saturation.as_ptr(), 1),
            0
        );
        let stop = run.stop.unwrap_or(0.0);
        assert_eq!(
            (api.enter)(c, 0, 0.0, 0.0, u8::from(run.stop.is_some()), stop),
            0
        );
        assert_eq!((api.exit)(c), 0);
        if let Some(barrier) = start {
            barrier.wait();
        }
        let mut t = 0.0;
        let (mut event, mut terminate, mut early, mut last) = (0u8, 0u8, 0u8, 0.0);
        for h in &run.steps {
            let status = (api.do_step)(
                c,
                t,
                *h,
                0,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            );
            assert_eq!(
                terminate == 1,
                status == 2,
                "terminateSimulation iff Discard"
            );
            let mut values = vec![f64::NAN; outputs.len()];
            let n = outputs.len();
            let got = (api.get_float64)(c, outputs.as_ptr(), n, values.as_mut_ptr(), n);
            assert_eq!(got, 0);
            trace.push((status, values.iter().map(|v| v.to_bits()).collect()));
            if status != 0 {
                break;
            }
            t += h;
        }
        (api.free)(c);
    }
    trace
}

#[test]
fn the_packaged_fmi3_library_runs_in_parallel_bit_for_bit() {
    let Some(api) = load3() else { return };
    let n = workers();
    let expected = packaged_view(n, in_process3);
    let (sequential, parallel) = sequential_and_parallel(n, |i, start| packaged3(&api, i, start));
    for i in 0..n {
        assert!(
            sequential[i].len() > 10,
            "worker {i} ran {} steps",
            sequential[i].len()
        );
        assert!(
            parallel[i] == sequential[i],
            "worker {i}: parallel != sequential (FMI 3.0)"
        );
        assert!(
            !required() || sequential[i] == expected[i],
            "worker {i}: the packaged FMI 3.0 library differs from the in-process build"
        );
    }
}

#[test]
fn model_exchange_instances_run_in_parallel_as_alone() {
    use wmr_fmi_harness::model_exchange_checks::sampled_tracking_reproduces_co_simulation;
    // Each thread's Model Exchange closed loop must equal its own Co-Simulation twin bit for
    // bit while the others run (no shared state between instances).
    std::thread::scope(|scope| {
        for k in 0..4 {
            scope.spawn(move || {
                if k % 2 == 0 {
                    let host = wmr_fmi_harness::Harness::default();
                    let me = host.open_model_exchange(Fmu::Tracking).unwrap();
                    sampled_tracking_reproduces_co_simulation(&me, &host.open(Fmu::Tracking), 200);
                } else {
                    let host = wmr_fmi_harness::fmi3::Harness3::default();
                    let token = wmr_tracking::instantiation_token(Fmu::Tracking);
                    let me = host.instantiate_model_exchange(Some(token)).unwrap();
                    sampled_tracking_reproduces_co_simulation(
                        &me,
                        &host.instantiate(Fmu::Tracking),
                        200,
                    );
                }
            });
        }
    });
}
