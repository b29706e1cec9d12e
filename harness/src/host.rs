//! The host side of the FMI boundary: raw calls into the exported functions.
#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::atomic::{AtomicPtr, AtomicUsize, Ordering};
use std::sync::Mutex;

use wmr_tracking::fmi2::ffi::{
    self, fmi2CallbackFunctions, fmi2CallbackLogger, fmi2Component, fmi2FMUstate,
};
use wmr_tracking::fmi2::status::Status;

use crate::fmu_states::FMI2 as STATES;

/// fmi2ModelExchange.
pub const MODEL_EXCHANGE: i32 = 0;
/// fmi2CoSimulation.
pub const CO_SIMULATION: i32 = 1;

extern "C" {
    fn harness_logger(
        environment: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
    fn harness_reentrant_logger(
        environment: *mut c_void,
        instance: *const c_char,
        status: c_int,
        category: *const c_char,
        message: *const c_char,
        ...
    );
}

/// One message as the host received it, after printf formatting.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Record {
    /// The instance name the FMU passed.
    pub instance: String,
    /// The status.
    pub status: i32,
    /// The category.
    pub category: String,
    /// The formatted message.
    pub message: String,
}

/// What a re-entrant logger (`Harness::reentrant`) calls, from inside every message it gets,
/// on the instance it logs for: the misuse the FMU must refuse cleanly.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reentry {
    /// fmi2GetReal of one output.
    GetReal,
    /// fmi2SetReal of one input.
    SetReal,
    /// fmi2DoStep(0, 0.01).
    DoStep,
    /// fmi2Reset.
    Reset,
    /// fmi2GetFMUstate (a state it would then have to free).
    GetFmuState,
    /// fmi2FreeInstance: must leave the instance alive.
    FreeInstance,
}

/// What the host's callbacks see through `componentEnvironment`.
#[derive(Default)]
struct Log {
    records: Mutex<Vec<Record>>,
    /// The re-entrant logger's target (NULL: it calls nothing) and what it calls.
    target: AtomicPtr<c_void>,
    reentry: Mutex<Option<Reentry>>,
    /// Every call the re-entrant logger made, with the raw status (0 for fmi2FreeInstance).
    reentries: Mutex<Vec<(Reentry, c_int)>>,
    depth: AtomicUsize,
    max_depth: AtomicUsize,
}

/// A re-entrant logger that got this deep would be recursing without end: stop it there.
const MAX_REENTRY_DEPTH: usize = 8;

#[no_mangle]
extern "C" fn harness_reenter(environment: *mut c_void) {
    // SAFETY: `environment` is the Log the harness registered and keeps alive.
    let log = unsafe { &*environment.cast::<Log>() };
    let c = log.target.load(Ordering::SeqCst);
    let what = *log.reentry.lock().unwrap_or_else(|e| e.into_inner());
    let Some(what) = what.filter(|_| !c.is_null()) else {
        return;
    };
    let depth = log.depth.fetch_add(1, Ordering::SeqCst) + 1;
    log.max_depth.fetch_max(depth, Ordering::SeqCst);
    if depth <= MAX_REENTRY_DEPTH {
        let (mut value, mut state) = (0.0f64, null_mut::<c_void>());
        let (output, input) = (crate::vr(crate::Var::X), crate::vr(crate::Var::InputVd));
        // SAFETY: `c` is an instance of this harness, alive while it is the target; the
        // arrays hold one element each. That the FMU is busy is the point of the test.
        let raw = unsafe {
            match what {
                Reentry::GetReal => ffi::fmi2GetReal(c, &output, 1, &mut value),
                Reentry::SetReal => ffi::fmi2SetReal(c, &input, 1, &0.3),
                Reentry::DoStep => ffi::fmi2DoStep(c, 0.0, 0.01, 0),
                Reentry::Reset => ffi::fmi2Reset(c),
                Reentry::GetFmuState => ffi::fmi2GetFMUstate(c, &mut state),
                Reentry::FreeInstance => {
                    ffi::fmi2FreeInstance(c);
                    0
                }
            }
        };
        let mut reentries = log.reentries.lock().unwrap_or_else(|e| e.into_inner());
        reentries.push((what, raw));
    }
    log.depth.fetch_sub(1, Ordering::SeqCst);
}

#[no_mangle]
extern "C" fn harness_record(
    environment: *mut c_void,
    instance: *const c_char,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `environment` is the Log the harness registered and keeps alive; the strings
    // come from the C logger, NUL-terminated.
    let (log, text) = unsafe {
        (&*environment.cast::<Log>(), |p: *const c_char| {
            CStr::from_ptr(p).to_string_lossy().into_owned()
        })
    };
    let record = Record {
        instance: text(instance),
        status,
        category: text(category),
        message: text(message),
    };
    log.records
        .lock()
        .unwrap_or_else(|e| e.into_inner())
        .push(record);
}

/// The strings a GetString of either version filled `out` with: empty unless it returned Ok,
/// when every pointer must be set.
pub(crate) fn texts_of(s: Status, out: &[*const c_char]) -> Vec<String> {
    out.iter()
        .map(|p| {
            if s == Status::Ok {
                assert!(!p.is_null(), "an Ok GetString fills every pointer");
                // SAFETY: the FMU's NUL-terminated copy, valid until its next call.
                unsafe { CStr::from_ptr(*p) }.to_string_lossy().into_owned()
            } else {
                String::new()
            }
        })
        .collect()
}

pub(crate) fn status(raw: c_int) -> Status {
    match raw {
        0 => Status::Ok,
        1 => Status::Warning,
        2 => Status::Discard,
        3 => Status::Error,
        4 => Status::Fatal,
        5 => Status::Pending,
        other => panic!("the FMU returned {other}, which is not an fmi2Status"),
    }
}

/// A host: its callbacks and the log they fill.
pub struct Harness {
    log: Box<Log>,
    callbacks: Box<fmi2CallbackFunctions>,
}

impl Default for Harness {
    fn default() -> Self {
        Self::new(true)
    }
}

impl Harness {
    /// A host whose callbacks carry the printf-style logger, or no logger at all.
    pub fn new(with_logger: bool) -> Self {
        Self::with(with_logger.then_some(harness_logger as fmi2CallbackLogger))
    }

    /// A host whose logger records every message and then calls back into the instance it
    /// logs for, once `call_back` has armed it: a contract violation the FMU must survive.
    pub fn reentrant() -> Self {
        Self::with(Some(harness_reentrant_logger as fmi2CallbackLogger))
    }

    fn with(logger: Option<fmi2CallbackLogger>) -> Self {
        let mut log = Box::new(Log::default());
        let callbacks = Box::new(fmi2CallbackFunctions {
            logger,
            allocateMemory: None,
            freeMemory: None,
            stepFinished: None,
            componentEnvironment: (&mut *log as *mut Log).cast(),
        });
        Self { log, callbacks }
    }

    /// The callbacks struct this host passes to fmi2Instantiate, for hosts that call the C
    /// functions themselves (the fuzzer, tests of the packaged library). It lives as long as
    /// the harness, and so must every instance made with it.
    pub fn callbacks_ptr(&self) -> *const fmi2CallbackFunctions {
        &*self.callbacks
    }

    /// Every message so far.
    pub fn records(&self) -> Vec<Record> {
        self.log
            .records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clone()
    }

    /// Forgets the messages so far.
    pub fn clear(&self) {
        self.log
            .records
            .lock()
            .unwrap_or_else(|e| e.into_inner())
            .clear();
    }

    /// Arms (or, with `None`, disarms) a `reentrant` host's logger: from now on every
    /// message makes it call `what` on `instance` (until that instance is dropped).
    pub fn call_back(&self, instance: &Instance<'_>, what: Option<Reentry>) {
        *self.log.reentry.lock().unwrap_or_else(|e| e.into_inner()) = what;
        let target = if what.is_some() {
            instance.c
        } else {
            null_mut()
        };
        self.log.target.store(target, Ordering::SeqCst);
    }

    /// Every call the re-entrant logger made, with its status (fmi2FreeInstance: Ok).
    pub fn reentries(&self) -> Vec<(Reentry, Status)> {
        let reentries = self.log.reentries.lock().unwrap_or_else(|e| e.into_inner());
        reentries
            .iter()
            .map(|(w, raw)| (*w, status(*raw)))
            .collect()
    }

    /// How deep the re-entrant logger's calls nested at most (1: no call re-entered from
    /// inside a re-entrant call's own message).
    pub fn max_reentry_depth(&self) -> usize {
        self.log.max_depth.load(Ordering::SeqCst)
    }

    /// Whether some message contains every one of `parts`.
    pub fn logged(&self, parts: &[&str]) -> bool {
        self.records()
            .iter()
            .any(|r| parts.iter().all(|p| r.message.contains(p)))
    }

    /// fmi2Instantiate with the right GUID, Co-Simulation.
    pub fn instantiate(&self, name: &str) -> Instance<'_> {
        self.instantiate_with(
            Some(name),
            CO_SIMULATION,
            Some(wmr_tracking::GUID),
            true,
            false,
        )
        .expect("a valid instantiation succeeds")
    }

    /// fmi2Instantiate of `fmu`, named after its modelIdentifier, with its own GUID.
    pub fn open(&self, fmu: wmr_tracking::variables::Fmu) -> Instance<'_> {
        self.instantiate_with(
            Some(fmu.model_identifier()),
            CO_SIMULATION,
            Some(wmr_tracking::guid(fmu)),
            true,
            false,
        )
        .expect("an FMU's own GUID is accepted")
    }

    /// fmi2Instantiate of `fmu` for Model Exchange (fmuType fmi2ModelExchange), with its own
    /// GUID; `None` where the FMU refuses (it is Co-Simulation only).
    pub fn open_model_exchange(&self, fmu: wmr_tracking::variables::Fmu) -> Option<Instance<'_>> {
        self.instantiate_with(
            Some(fmu.model_identifier()),
            MODEL_EXCHANGE,
            Some(wmr_tracking::guid(fmu)),
            true,
            false,
        )
    }

    /// fmi2Instantiate with every argument chosen; `None` passes NULL.
    pub fn instantiate_with(
        &self,
        name: Option<&str>,
        fmu_type: i32,
        guid: Option<&str>,
        with_callbacks: bool,
        logging_on: bool,
    ) -> Option<Instance<'_>> {
        let name = name.map(|n| CString::new(n).expect("no NUL in test names"));
        let guid = guid.map(|g| CString::new(g).expect("no NUL in GUIDs"));
        let callbacks: *const fmi2CallbackFunctions = if with_callbacks {
            &*self.callbacks
        } else {
            null()
        };
        // SAFETY: every pointer is NULL or a live NUL-terminated string / struct.
        let c = unsafe {
            ffi::fmi2Instantiate(
                name.as_ref().map_or(null(), |n| n.as_ptr()),
                fmu_type,
                guid.as_ref().map_or(null(), |g| g.as_ptr()),
                c"file:///nonexistent".as_ptr(),
                callbacks,
                0,
                c_int::from(logging_on),
            )
        };
        (!c.is_null()).then_some(Instance { c, harness: self })
    }
}

/// An FMU state handle, as the host holds it.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct State(pub usize);

/// A live instance; dropped by fmi2FreeInstance.
pub struct Instance<'h> {
    c: fmi2Component,
    harness: &'h Harness,
}

fn c_strings(names: &[&str]) -> (Vec<CString>, Vec<*const c_char>) {
    let owned: Vec<CString> = names
        .iter()
        .map(|n| CString::new(*n).expect("no NUL"))
        .collect();
    let pointers = owned.iter().map(|c| c.as_ptr()).collect();
    (owned, pointers)
}

/// Checks that a claimed length fits the buffer, so the harness itself stays sound.
fn fits<T>(buffer: Option<&[T]>, n: usize) -> *const T {
    match buffer {
        Some(b) => {
            assert!(
                n <= b.len(),
                "the harness never passes a length beyond its buffer"
            );
            b.as_ptr()
        }
        None => null(),
    }
}

fn fits_mut<T>(buffer: Option<&mut [T]>, n: usize) -> *mut T {
    match buffer {
        Some(b) => {
            assert!(
                n <= b.len(),
                "the harness never passes a length beyond its buffer"
            );
            b.as_mut_ptr()
        }
        None => null_mut(),
    }
}

// SAFETY (for every method below): `self.c` is live until drop, and every array passed has
// at least the length passed with it (checked by `fits`).
#[allow(clippy::missing_safety_doc)]
impl Instance<'_> {
    /// The raw component pointer.
    pub fn component(&self) -> *mut c_void {
        self.c
    }

    /// The host it was made by (whose log has its messages).
    pub fn host(&self) -> &Harness {
        self.harness
    }

    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let (_owned, pointers) = c_strings(categories);
        status(unsafe {
            ffi::fmi2SetDebugLogging(self.c, c_int::from(on), pointers.len(), pointers.as_ptr())
        })
    }

    /// fmi2SetDebugLogging with a chosen array: `None` passes a NULL array, a `None` entry a
    /// NULL category pointer, and `n` may be below the array's length.
    pub fn set_debug_logging_raw(
        &self,
        on: bool,
        categories: Option<&[Option<&str>]>,
        n: usize,
    ) -> Status {
        let owned: Option<Vec<Option<CString>>> = categories.map(|list| {
            list.iter()
                .map(|c| c.map(|c| CString::new(c).expect("no NUL")))
                .collect()
        });
        let pointers: Option<Vec<*const c_char>> = owned.as_ref().map(|list| {
            list.iter()
                .map(|c| c.as_ref().map_or(null(), |c| c.as_ptr()))
                .collect()
        });
        let array = fits(pointers.as_deref(), n);
        status(unsafe { ffi::fmi2SetDebugLogging(self.c, c_int::from(on), n, array) })
    }

    pub fn setup_experiment(&self, start: f64, stop: Option<f64>) -> Status {
        status(unsafe {
            ffi::fmi2SetupExperiment(
                self.c,
                0,
                0.0,
                start,
                c_int::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    pub fn enter_initialization_mode(&self) -> Status {
        status(unsafe { ffi::fmi2EnterInitializationMode(self.c) })
    }

    pub fn exit_initialization_mode(&self) -> Status {
        status(unsafe { ffi::fmi2ExitInitializationMode(self.c) })
    }

    /// SetupExperiment(0, stop), Enter and Exit initialisation, each asserted OK.
    pub fn initialize(&self, stop: Option<f64>) {
        assert_eq!(self.setup_experiment(0.0, stop), Status::Ok);
        assert_eq!(self.enter_initialization_mode(), Status::Ok);
        assert_eq!(self.exit_initialization_mode(), Status::Ok);
    }

    pub fn terminate(&self) -> Status {
        status(unsafe { ffi::fmi2Terminate(self.c) })
    }

    pub fn reset(&self) -> Status {
        status(unsafe { ffi::fmi2Reset(self.c) })
    }

    pub fn do_step(&self, t: f64, h: f64) -> Status {
        status(unsafe { ffi::fmi2DoStep(self.c, t, h, 0) })
    }

    pub fn get_real_raw(&self, vrs: Option<&[u32]>, n: usize, out: Option<&mut [f64]>) -> Status {
        let (v, o) = (fits(vrs, n), fits_mut(out, n));
        status(unsafe { ffi::fmi2GetReal(self.c, v, n, o) })
    }

    pub fn set_real_raw(&self, vrs: Option<&[u32]>, n: usize, values: Option<&[f64]>) -> Status {
        let (v, x) = (fits(vrs, n), fits(values, n));
        status(unsafe { ffi::fmi2SetReal(self.c, v, n, x) })
    }

    pub fn get_reals(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; vrs.len()];
        (self.get_real_raw(Some(vrs), vrs.len(), Some(&mut out)), out)
    }

    /// One Real, asserting OK.
    pub fn real(&self, vr: u32) -> f64 {
        let (s, v) = self.get_reals(&[vr]);
        assert_eq!(s, Status::Ok, "fmi2GetReal of {vr}");
        v[0]
    }

    pub fn set_reals(&self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(vrs.len(), values.len());
        self.set_real_raw(Some(vrs), vrs.len(), Some(values))
    }

    pub fn get_integers(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut out = vec![i32::MIN; vrs.len()];
        let s = status(unsafe {
            ffi::fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        });
        (s, out)
    }

    pub fn set_integers(&self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(vrs.len(), values.len());
        status(unsafe { ffi::fmi2SetInteger(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) })
    }

    pub fn get_booleans(&self, vrs: &[u32]) -> (Status, Vec<bool>) {
        let mut out = vec![-1; vrs.len()];
        let s = status(unsafe {
            ffi::fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        });
        (s, out.into_iter().map(|b| b != 0).collect())
    }

    /// fmi2GetBoolean into the host's own `fmi2Boolean` buffer (allocates nothing).
    pub fn get_booleans_into(&self, vrs: &[u32], out: &mut [c_int]) -> Status {
        let o = fits_mut(Some(out), vrs.len());
        status(unsafe { ffi::fmi2GetBoolean(self.c, vrs.as_ptr(), vrs.len(), o) })
    }

    /// fmi2SetBoolean of raw `fmi2Boolean`s (allocates nothing).
    pub fn set_booleans_raw(&self, vrs: &[u32], values: &[c_int]) -> Status {
        let v = fits(Some(values), vrs.len());
        status(unsafe { ffi::fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), v) })
    }

    /// fmi2GetInteger into a caller's buffer (allocates nothing).
    pub fn get_integers_into(&self, vrs: &[u32], out: &mut [i32]) -> Status {
        let o = fits_mut(Some(out), vrs.len());
        status(unsafe { ffi::fmi2GetInteger(self.c, vrs.as_ptr(), vrs.len(), o) })
    }

    pub fn set_booleans(&self, vrs: &[u32], values: &[bool]) -> Status {
        assert_eq!(vrs.len(), values.len());
        let raw: Vec<c_int> = values.iter().map(|b| c_int::from(*b)).collect();
        status(unsafe { ffi::fmi2SetBoolean(self.c, vrs.as_ptr(), vrs.len(), raw.as_ptr()) })
    }

    pub fn get_strings(&self, vrs: &[u32]) -> Status {
        let mut out = vec![null::<c_char>(); vrs.len()];
        status(unsafe { ffi::fmi2GetString(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) })
    }

    pub fn set_strings(&self, vrs: &[u32]) -> Status {
        let values = vec![c"x".as_ptr(); vrs.len()];
        status(unsafe { ffi::fmi2SetString(self.c, vrs.as_ptr(), vrs.len(), values.as_ptr()) })
    }

    /// fmi2SetString with `texts`, one per value reference.
    pub fn set_texts(&self, vrs: &[u32], texts: &[&str]) -> Status {
        let bytes: Vec<&[u8]> = texts.iter().map(|t| t.as_bytes()).collect();
        self.set_text_bytes(vrs, &bytes)
    }

    /// fmi2SetString with raw bytes (any but NUL), one string per value reference.
    pub fn set_text_bytes(&self, vrs: &[u32], texts: &[&[u8]]) -> Status {
        assert_eq!(vrs.len(), texts.len());
        let owned: Vec<CString> = texts
            .iter()
            .map(|t| CString::new(*t).expect("no NUL in a text"))
            .collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        status(unsafe { ffi::fmi2SetString(self.c, vrs.as_ptr(), vrs.len(), pointers.as_ptr()) })
    }

    /// fmi2GetString, each string copied out (empty where the call failed).
    pub fn get_texts(&self, vrs: &[u32]) -> (Status, Vec<String>) {
        let mut out = vec![null::<c_char>(); vrs.len()];
        let s = status(unsafe {
            ffi::fmi2GetString(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr())
        });
        (s, texts_of(s, &out))
    }

    crate::fmu_states::fmu_state_methods!();

    pub fn real_status(&self, kind: i32) -> (Status, f64) {
        let mut value = f64::NAN;
        (
            status(unsafe { ffi::fmi2GetRealStatus(self.c, kind, &mut value) }),
            value,
        )
    }

    pub fn boolean_status(&self, kind: i32) -> (Status, bool) {
        let mut value = -1;
        (
            status(unsafe { ffi::fmi2GetBooleanStatus(self.c, kind, &mut value) }),
            value != 0,
        )
    }

    pub fn get_status(&self, kind: i32) -> Status {
        let mut value = 0;
        status(unsafe { ffi::fmi2GetStatus(self.c, kind, &mut value) })
    }

    pub fn integer_status(&self, kind: i32) -> Status {
        let mut value = 0;
        status(unsafe { ffi::fmi2GetIntegerStatus(self.c, kind, &mut value) })
    }

    pub fn string_status(&self, kind: i32) -> Status {
        let mut value = null();
        status(unsafe { ffi::fmi2GetStringStatus(self.c, kind, &mut value) })
    }

    /// fmi2GetStatus with a NULL out-pointer.
    pub fn get_status_null(&self, kind: i32) -> Status {
        status(unsafe { ffi::fmi2GetStatus(self.c, kind, null_mut()) })
    }

    pub fn directional_derivative(&self) -> Status {
        let (mut unknown, known, dv) = ([0.0f64], [1u32], [1.0f64]);
        status(unsafe {
            ffi::fmi2GetDirectionalDerivative(
                self.c,
                known.as_ptr(),
                1,
                known.as_ptr(),
                1,
                dv.as_ptr(),
                unknown.as_mut_ptr(),
            )
        })
    }

    pub fn set_input_derivatives(&self) -> Status {
        let (vr, order, value) = ([1u32], [1i32], [0.0f64]);
        status(unsafe {
            ffi::fmi2SetRealInputDerivatives(self.c, vr.as_ptr(), 1, order.as_ptr(), value.as_ptr())
        })
    }

    pub fn cancel_step(&self) -> Status {
        status(unsafe { ffi::fmi2CancelStep(self.c) })
    }

    pub fn set_time(&self, t: f64) -> Status {
        status(unsafe { ffi::fmi2SetTime(self.c, t) })
    }
}

impl Drop for Instance<'_> {
    fn drop(&mut self) {
        // A re-entrant logger must not call into a freed instance.
        let _ = self.harness.log.target.compare_exchange(
            self.c,
            null_mut(),
            Ordering::SeqCst,
            Ordering::SeqCst,
        );
        // SAFETY: freed exactly once, here.
        unsafe { ffi::fmi2FreeInstance(self.c) }
    }
}

/// Calls with a NULL component: each must return fmi2Error, never crash.
pub fn null_component_statuses() -> Vec<Status> {
    let c = null_mut();
    let mut value = 0.0;
    let mut state: fmi2FMUstate = null_mut();
    // SAFETY: NULL components are the case under test; no other pointer is dereferenced.
    unsafe {
        vec![
            status(ffi::fmi2SetupExperiment(c, 0, 0.0, 0.0, 0, 0.0)),
            status(ffi::fmi2EnterInitializationMode(c)),
            status(ffi::fmi2DoStep(c, 0.0, 1.0, 0)),
            status(ffi::fmi2GetReal(c, null(), 0, &mut value)),
            status(ffi::fmi2GetFMUstate(c, &mut state)),
            status(ffi::fmi2Reset(c)),
            status(ffi::fmi2Terminate(c)),
        ]
    }
}
