//! Instances are independent: twice as many instances as cores, stepped in parallel threads
//! (each with its own host and logger), give bit-identical traces to the same runs one after
//! another; so does the packaged shared library from target/fmu/WmrTracking.fmu, loaded with
//! libloading, stepped in parallel too.
#![allow(unsafe_code)]

mod reliability_common;

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::path::PathBuf;
use std::sync::Barrier;
use std::thread;

use reliability_common::{restore, rng, save, Run};
use wmr_fmi_harness::{vr, Harness, Status, Var, VARIABLES};
use wmr_tracking::fmi2::ffi::fmi2CallbackFunctions;
use wmr_tracking::fmi2::variables::{Causality, Kind};

fn workers() -> usize {
    2 * thread::available_parallelism().map_or(2, |n| n.get())
}

/// Worker `index`'s run: a different random scenario, controller, gains and grid for each.
fn run_of(index: usize) -> Run {
    Run::random(&mut rng(1000 + index as u64), 40.0)
}

/// One worker's run in-process, with a save/restore through bytes half-way; the trace.
fn in_process(index: usize, start: Option<&Barrier>) -> Vec<(Status, Vec<u64>)> {
    let host = Harness::default();
    let name = format!("worker {index}");
    let instance = host.instantiate(&name);
    let run = run_of(index);
    run.start(&instance);
    if let Some(barrier) = start {
        barrier.wait();
    }
    let half = run.steps.len() / 2;
    let mut trace = run.steps_between(&instance, 0, half);
    let (state, bytes) = save(&instance);
    assert_eq!(instance.free_state(state), Status::Ok);
    restore(&instance, &bytes);
    if trace.last().is_none_or(|(s, _)| *s == Status::Ok) {
        trace.extend(run.steps_from(&instance, half));
    }
    // Each host hears only of its own instance, whatever the others do meanwhile.
    assert!(host.records().iter().all(|r| r.instance == name));
    trace
}

#[test]
fn parallel_instances_match_sequential_runs_bit_for_bit() {
    let n = workers();
    let sequential: Vec<_> = (0..n).map(|i| in_process(i, None)).collect();
    let barrier = Barrier::new(n);
    let parallel: Vec<_> = thread::scope(|s| {
        let handles: Vec<_> = (0..n)
            .map(|i| {
                let barrier = &barrier;
                s.spawn(move || in_process(i, Some(barrier)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (p, q)) in parallel.iter().zip(&sequential).enumerate() {
        assert!(p.len() > 10, "worker {i} ran {} steps", p.len());
        assert!(
            p == q,
            "worker {i}: the parallel run differs from the sequential one"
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

/// Skips (or, when required, fails) with `why`.
fn skip(why: String) -> Option<Packaged> {
    assert!(!required(), "{why}");
    eprintln!("skipped: {why} (cargo xtask bundle)");
    None
}

fn load() -> Option<Packaged> {
    let fmu = fmu_path();
    let Ok(file) = std::fs::File::open(&fmu) else {
        return skip(format!("no packaged FMU at {}", fmu.display()));
    };
    let mut archive = zip::ZipArchive::new(file).expect("the FMU is a zip archive");
    let mut description = String::new();
    std::io::Read::read_to_string(
        &mut archive
            .by_name("modelDescription.xml")
            .expect("a model description"),
        &mut description,
    )
    .unwrap();
    if description != wmr_tracking::MODEL_DESCRIPTION {
        return skip(format!("the FMU at {} is stale", fmu.display()));
    }
    let mut entry = archive
        .by_name("binaries/linux64/WmrTracking.so")
        .expect("the FMU has a linux64 binary");
    let dir = std::env::temp_dir().join(format!("wmr-reliability-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let so = dir.join("WmrTracking.so");
    std::io::copy(&mut entry, &mut std::fs::File::create(&so).unwrap()).unwrap();
    // SAFETY: the FMU's own library; its initialisers do nothing unusual.
    let library = unsafe { libloading::Library::new(&so) }.expect("the library loads");
    std::fs::remove_dir_all(&dir).ok();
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
    // The in-process runs, reduced to the same view (status, Real outputs).
    let reals = real_outputs().len();
    let expected: Vec<Vec<(i32, Vec<u64>)>> = (0..n)
        .map(|i| {
            in_process(i, None)
                .into_iter()
                .map(|(s, out)| (s as i32, out[..reals].to_vec()))
                .collect()
        })
        .collect();
    let sequential: Vec<_> = (0..n).map(|i| packaged(&api, i, None)).collect();
    let barrier = Barrier::new(n);
    let parallel: Vec<_> = thread::scope(|s| {
        let handles: Vec<_> = (0..n)
            .map(|i| {
                let (api, barrier) = (&api, &barrier);
                s.spawn(move || packaged(api, i, Some(barrier)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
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
