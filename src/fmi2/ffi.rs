//! The exported FMI 2.0 C API: thin shims that null-check and length-check their arguments,
//! catch every panic, and delegate to the safe [`Instance`]. With `fmi3::ffi`, the helpers both
//! share (`core::boundary`) and `own_file` (the loader's answer to "which file am I" on Windows
//! and macOS), the only `unsafe` in the crate.
//!
//! # Safety
//! Every exported function relies on the FMI 2.0 contract: a non-NULL component is one this
//! library returned and has not freed, used from one thread at a time; every non-NULL array
//! holds as many elements as its length argument says; strings are NUL-terminated.
//!
//! A logger that calls back into the instance it is logging for is not supported. Such a
//! call (or one from a second thread while a call is in progress) does not alias the busy
//! instance: it returns fmi2Error, logs one message saying so (a logger that calls back from
//! that message too is refused silently, so nothing recurses), and changes nothing;
//! fmi2FreeInstance from inside the logger leaves the instance alive.
#![allow(
    unsafe_code,
    non_snake_case,
    non_camel_case_types,
    missing_docs,
    clippy::missing_safety_doc
)]

use std::ffi::{c_char, c_int, c_uint, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

use super::instance::{Instance, StatusKind};
use super::logging::{LogSink, NoLog};
use super::packaging::packaged_as;
use super::state_machine::Function;
use super::status::{error, FmiResult, Status};
use crate::core::boundary::{
    c_string, c_texts, category_names, free, handle, out, slice, slice_mut, text, text_pointers,
    with_instance, Component,
};
use crate::core::{FmiVersion, Interface};
use crate::variables::Fmu;

// fmi2TypesPlatform.h's types over std::ffi's C types, which are libc's; `size_t` arguments
// are `usize`, the same type on every Rust target, so the boundary needs no libc crate.
pub type fmi2Component = *mut c_void;
pub type fmi2ComponentEnvironment = *mut c_void;
pub type fmi2FMUstate = *mut c_void;
pub type fmi2ValueReference = c_uint;
pub type fmi2Real = f64;
pub type fmi2Integer = c_int;
pub type fmi2Boolean = c_int;
pub type fmi2String = *const c_char;
pub type fmi2Byte = c_char;
pub type fmi2Status = c_int;

/// `fmi2CallbackLogger`: printf-style, so messages are always passed through `"%s"`.
pub type fmi2CallbackLogger = unsafe extern "C" fn(
    fmi2ComponentEnvironment,
    fmi2String,
    fmi2Status,
    fmi2String,
    fmi2String,
    ...
);

/// `fmi2CallbackFunctions`.
#[repr(C)]
pub struct fmi2CallbackFunctions {
    pub logger: Option<fmi2CallbackLogger>,
    pub allocateMemory: Option<unsafe extern "C" fn(usize, usize) -> *mut c_void>,
    pub freeMemory: Option<unsafe extern "C" fn(*mut c_void)>,
    pub stepFinished: Option<unsafe extern "C" fn(fmi2ComponentEnvironment, fmi2Status)>,
    pub componentEnvironment: fmi2ComponentEnvironment,
}

const FMI2_MODEL_EXCHANGE: c_int = 0;
const FMI2_CO_SIMULATION: c_int = 1;

/// `fmi2EventInfo`.
#[repr(C)]
pub struct fmi2EventInfo {
    pub newDiscreteStatesNeeded: fmi2Boolean,
    pub terminateSimulation: fmi2Boolean,
    pub nominalsOfContinuousStatesChanged: fmi2Boolean,
    pub valuesOfContinuousStatesChanged: fmi2Boolean,
    pub nextEventTimeDefined: fmi2Boolean,
    pub nextEventTime: fmi2Real,
}

/// The host's logger and its environment pointer, copied at instantiation.
#[derive(Clone, Copy)]
struct HostLogger {
    callback: fmi2CallbackLogger,
    environment: fmi2ComponentEnvironment,
}

impl LogSink for HostLogger {
    fn log(&self, instance_name: &str, status: Status, category: &str, message: &str) {
        let name = c_string(instance_name);
        let category = c_string(category);
        let message = c_string(message);
        // SAFETY: the host gave this callback for exactly this use; every string is a live,
        // NUL-terminated CString, and "%s" consumes the one vararg.
        unsafe {
            (self.callback)(
                self.environment,
                name.as_ptr(),
                status as fmi2Status,
                category.as_ptr(),
                c"%s".as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

fn status(result: Result<(), Status>) -> fmi2Status {
    match result {
        Ok(()) => Status::Ok as fmi2Status,
        Err(status) => status as fmi2Status,
    }
}

fn call(
    c: fmi2Component,
    function: Function,
    body: impl FnOnce(&mut Instance) -> FmiResult,
) -> fmi2Status {
    status(with_instance(c, function, body))
}

#[no_mangle]
pub extern "C" fn fmi2GetTypesPlatform() -> *const c_char {
    c"default".as_ptr()
}

#[no_mangle]
pub extern "C" fn fmi2GetVersion() -> *const c_char {
    c"2.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Instantiate(
    instanceName: fmi2String,
    fmuType: c_int,
    fmuGUID: fmi2String,
    _fmuResourceLocation: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    loggingOn: fmi2Boolean,
) -> fmi2Component {
    let made = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: a non-NULL `functions` points to the host's callback struct.
        let callbacks = unsafe { functions.as_ref() };
        let logger = callbacks.and_then(|f| {
            f.logger.map(|callback| HostLogger {
                callback,
                environment: f.componentEnvironment,
            })
        });
        let sink: Box<dyn LogSink> = match logger {
            Some(logger) => Box::new(logger),
            None => Box::new(NoLog),
        };
        // SAFETY: the FMI contract makes both NUL-terminated when not NULL.
        let (name, guid) = unsafe { (text(instanceName), text(fmuGUID)) };
        let reject = |sink: &dyn LogSink, name: &str, message: String| {
            sink.log(
                name,
                Status::Error,
                "logStatusError",
                &format!("fmi2Instantiate: {message}"),
            );
            std::ptr::null_mut()
        };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return reject(
                sink.as_ref(),
                "",
                "instanceName must be a non-empty string".to_owned(),
            );
        };
        if callbacks.is_none() {
            return reject(
                sink.as_ref(),
                &name,
                "functions (fmi2CallbackFunctions) is NULL".to_owned(),
            );
        }
        let interface = match fmuType {
            FMI2_CO_SIMULATION => Interface::CoSimulation,
            FMI2_MODEL_EXCHANGE => Interface::ModelExchange,
            other => {
                let message = format!(
                    "fmuType = {other} is neither fmi2ModelExchange (0) nor fmi2CoSimulation (1)"
                );
                return reject(sink.as_ref(), &name, message);
            }
        };
        let Some(fmu) = guid
            .as_deref()
            .and_then(crate::fmu_of_guid)
            .filter(|fmu| packaged_as().is_none_or(|packaged| packaged == *fmu))
        else {
            let given = match &guid {
                Some(guid) => format!("'{guid}'"),
                None => "NULL".to_owned(),
            };
            let message = match (packaged_as(), guid.as_deref().and_then(crate::fmu_of_guid)) {
                (Some(packaged), Some(other)) => format!(
                    "fmuGUID {given} is the GUID of {}, but this library is {} (GUID {}): \
                     load each FMU's own binary",
                    other.model_identifier(),
                    packaged.model_identifier(),
                    crate::guid(packaged)
                ),
                (Some(packaged), None) => format!(
                    "fmuGUID {given} does not match this FMU's GUID {} ({})",
                    crate::guid(packaged),
                    packaged.model_identifier()
                ),
                (None, _) => {
                    let all: Vec<String> = Fmu::ALL
                        .iter()
                        .map(|f| format!("{} {}", f.model_identifier(), crate::guid(*f)))
                        .collect();
                    format!(
                        "fmuGUID {given} does not match this FMU's GUID (this library serves {})",
                        all.join(", ")
                    )
                }
            };
            return reject(sink.as_ref(), &name, message);
        };
        if interface == Interface::ModelExchange && !fmu.has_model_exchange() {
            let message = format!(
                "fmuType = 0 (fmi2ModelExchange), but {} is Co-Simulation only",
                fmu.model_identifier()
            );
            return reject(sink.as_ref(), &name, message);
        }
        let instance = Instance::new_for(
            FmiVersion::Fmi2,
            interface,
            fmu,
            &name,
            sink,
            loggingOn != 0,
        );
        instance.log(Status::Ok, "logEvents", "instantiated");
        let refusals = logger.map(|logger| Box::new(logger) as Box<dyn LogSink>);
        Component::new(instance, refusals).into_handle()
    }));
    made.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeInstance(c: fmi2Component) {
    // SAFETY: `c` is NULL or came from fmi2Instantiate and is not freed yet.
    unsafe { free(c, Function::FreeInstance) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetDebugLogging(
    c: fmi2Component,
    loggingOn: fmi2Boolean,
    nCategories: usize,
    categories: *const fmi2String,
) -> fmi2Status {
    call(c, Function::SetDebugLogging, |instance| {
        // SAFETY: `categories` holds `nCategories` C strings by the FMI contract.
        let names = unsafe { category_names(categories, nCategories) }?;
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        instance.set_debug_logging(loggingOn != 0, &names)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetupExperiment(
    c: fmi2Component,
    _toleranceDefined: fmi2Boolean,
    _tolerance: fmi2Real,
    startTime: fmi2Real,
    stopTimeDefined: fmi2Boolean,
    stopTime: fmi2Real,
) -> fmi2Status {
    let stop = (stopTimeDefined != 0).then_some(stopTime);
    call(c, Function::SetupExperiment, |instance| {
        instance.setup_experiment(startTime, stop)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        Function::EnterInitializationMode,
        Instance::enter_initialization_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2ExitInitializationMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        Function::ExitInitializationMode,
        Instance::exit_initialization_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Terminate(c: fmi2Component) -> fmi2Status {
    call(c, Function::Terminate, Instance::terminate)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2Reset(c: fmi2Component) -> fmi2Status {
    call(c, Function::Reset, Instance::reset)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(c, Function::GetReal, |instance| {
        // SAFETY: both arrays hold `nvr` elements by the FMI contract.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        instance.get_real(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, Function::GetInteger, |instance| {
        // SAFETY: both arrays hold `nvr` elements by the FMI contract.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        instance.get_integer(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, Function::GetBoolean, |instance| {
        // SAFETY: both arrays hold `nvr` elements by the FMI contract.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        instance.get_boolean(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *mut fmi2String,
) -> fmi2Status {
    call(c, Function::GetString, |instance| {
        // SAFETY: both arrays hold `nvr` elements by the FMI contract.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice_mut(value, nvr, "value")?) };
        text_pointers(instance.get_string(vrs)?, values);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetReal(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Real,
) -> fmi2Status {
    call(c, Function::SetReal, |instance| {
        // SAFETY: both arrays hold `nvr` elements by the FMI contract.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        instance.set_real(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetInteger(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Integer,
) -> fmi2Status {
    call(c, Function::SetInteger, |instance| {
        // SAFETY: both arrays hold `nvr` elements by the FMI contract.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        instance.set_integer(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetBoolean(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2Boolean,
) -> fmi2Status {
    call(c, Function::SetBoolean, |instance| {
        // SAFETY: both arrays hold `nvr` elements by the FMI contract.
        let (vrs, values) = unsafe { (slice(vr, nvr, "vr")?, slice(value, nvr, "value")?) };
        instance.set_boolean(vrs, values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetString(
    c: fmi2Component,
    vr: *const fmi2ValueReference,
    nvr: usize,
    value: *const fmi2String,
) -> fmi2Status {
    call(c, Function::SetString, |instance| {
        // SAFETY: both arrays hold `nvr` elements, each string NUL-terminated, by the FMI
        // contract.
        let (vrs, texts) = unsafe {
            (
                slice(vr, nvr, "vr")?,
                c_texts(slice(value, nvr, "value")?, "value")?,
            )
        };
        instance.set_string(vrs, &texts)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, Function::GetFmuState, |instance| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        let slot = unsafe { out(FMUstate, "FMUstate")? };
        *slot = instance.get_state(handle(*slot))? as fmi2FMUstate;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetFMUstate(c: fmi2Component, FMUstate: fmi2FMUstate) -> fmi2Status {
    call(c, Function::SetFmuState, |instance| {
        match handle(FMUstate) {
            Some(h) => instance.set_state(h),
            None => error("FMUstate is NULL"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2FreeFMUstate(
    c: fmi2Component,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, Function::FreeFmuState, |instance| {
        // A NULL pointer, like a pointer to a NULL state, is ignored (FMI 2.0 §2.1.8).
        if FMUstate.is_null() {
            return Ok(());
        }
        // SAFETY: a non-NULL pointer is read- and writable by the FMI contract.
        let slot = unsafe { out(FMUstate, "FMUstate")? };
        if let Some(h) = handle(*slot) {
            instance.free_state(h)?;
            *slot = std::ptr::null_mut();
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializedFMUstateSize(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    size: *mut usize,
) -> fmi2Status {
    call(c, Function::SerializedFmuStateSize, |instance| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        let size = unsafe { out(size, "size")? };
        let Some(h) = handle(FMUstate) else {
            return error("FMUstate is NULL");
        };
        *size = instance.serialized_size(h)?;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SerializeFMUstate(
    c: fmi2Component,
    FMUstate: fmi2FMUstate,
    serializedState: *mut fmi2Byte,
    size: usize,
) -> fmi2Status {
    call(c, Function::SerializeFmuState, |instance| {
        // SAFETY: the buffer holds `size` bytes by the FMI contract.
        let buffer = unsafe { slice_mut(serializedState.cast::<u8>(), size, "serializedState")? };
        let Some(h) = handle(FMUstate) else {
            return error("FMUstate is NULL");
        };
        instance.serialize_state(h, buffer)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DeSerializeFMUstate(
    c: fmi2Component,
    serializedState: *const fmi2Byte,
    size: usize,
    FMUstate: *mut fmi2FMUstate,
) -> fmi2Status {
    call(c, Function::DeSerializeFmuState, |instance| {
        // SAFETY: the buffer holds `size` bytes and the out-pointer is writable, by contract.
        let (bytes, slot) = unsafe {
            (
                slice(serializedState.cast::<u8>(), size, "serializedState")?,
                out(FMUstate, "FMUstate")?,
            )
        };
        *slot = instance.deserialize_state(bytes, handle(*slot))? as fmi2FMUstate;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDirectionalDerivative(
    c: fmi2Component,
    vUnknown_ref: *const fmi2ValueReference,
    nUnknown: usize,
    vKnown_ref: *const fmi2ValueReference,
    nKnown: usize,
    dvKnown: *const fmi2Real,
    dvUnknown: *mut fmi2Real,
) -> fmi2Status {
    call(c, Function::GetDirectionalDerivative, |instance| {
        // SAFETY: each array holds its length's elements by the FMI contract.
        let (unknowns, knowns, seed, sensitivity) = unsafe {
            (
                slice(vUnknown_ref, nUnknown, "vUnknown_ref")?,
                slice(vKnown_ref, nKnown, "vKnown_ref")?,
                slice(dvKnown, nKnown, "dvKnown")?,
                slice_mut(dvUnknown, nUnknown, "dvUnknown")?,
            )
        };
        instance.directional_derivative(unknowns, knowns, seed, sensitivity)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetRealInputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *const fmi2Real,
) -> fmi2Status {
    call(c, Function::SetRealInputDerivatives, |instance| {
        instance.unsupported("canInterpolateInputs = false")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealOutputDerivatives(
    c: fmi2Component,
    _vr: *const fmi2ValueReference,
    _nvr: usize,
    _order: *const fmi2Integer,
    _value: *mut fmi2Real,
) -> fmi2Status {
    call(c, Function::GetRealOutputDerivatives, |instance| {
        instance.unsupported("maxOutputDerivativeOrder = 0")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2DoStep(
    c: fmi2Component,
    currentCommunicationPoint: fmi2Real,
    communicationStepSize: fmi2Real,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
) -> fmi2Status {
    call(c, Function::DoStep, |instance| {
        instance.do_step(currentCommunicationPoint, communicationStepSize)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CancelStep(c: fmi2Component) -> fmi2Status {
    call(c, Function::CancelStep, |instance| {
        instance.unsupported("canRunAsynchronuously = false")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2Status,
) -> fmi2Status {
    call(c, Function::GetStatus, |instance| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        unsafe { out(value, "value")? };
        instance.unavailable_status(StatusKind::from_raw(s))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetRealStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2Real,
) -> fmi2Status {
    call(c, Function::GetRealStatus, |instance| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        let value = unsafe { out(value, "value")? };
        *value = instance.real_status(StatusKind::from_raw(s))?;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetIntegerStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2Integer,
) -> fmi2Status {
    call(c, Function::GetIntegerStatus, |instance| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        unsafe { out(value, "value")? };
        instance.unavailable_status(StatusKind::from_raw(s))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetBooleanStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, Function::GetBooleanStatus, |instance| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        let value = unsafe { out(value, "value")? };
        *value = fmi2Boolean::from(instance.boolean_status(StatusKind::from_raw(s))?);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetStringStatus(
    c: fmi2Component,
    s: c_int,
    value: *mut fmi2String,
) -> fmi2Status {
    call(c, Function::GetStringStatus, |instance| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        unsafe { out(value, "value")? };
        instance.unavailable_status(StatusKind::from_raw(s))
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterEventMode(c: fmi2Component) -> fmi2Status {
    call(c, Function::EnterEventMode, Instance::enter_event_mode)
}

#[no_mangle]
pub unsafe extern "C" fn fmi2NewDiscreteStates(
    c: fmi2Component,
    eventInfo: *mut fmi2EventInfo,
) -> fmi2Status {
    call(c, Function::NewDiscreteStates, |instance| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        let info = unsafe { out(eventInfo, "fmi2eventInfo")? };
        let event = instance.new_discrete_states()?;
        *info = fmi2EventInfo {
            newDiscreteStatesNeeded: event.discrete_states_need_update.into(),
            terminateSimulation: event.terminate.into(),
            nominalsOfContinuousStatesChanged: event.nominals_changed.into(),
            valuesOfContinuousStatesChanged: event.values_changed.into(),
            nextEventTimeDefined: event.next_event_time.is_some().into(),
            nextEventTime: event.next_event_time.unwrap_or(0.0),
        };
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2EnterContinuousTimeMode(c: fmi2Component) -> fmi2Status {
    call(
        c,
        Function::EnterContinuousTimeMode,
        Instance::enter_continuous_time_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi2CompletedIntegratorStep(
    c: fmi2Component,
    _noSetFMUStatePriorToCurrentPoint: fmi2Boolean,
    enterEventMode: *mut fmi2Boolean,
    terminateSimulation: *mut fmi2Boolean,
) -> fmi2Status {
    call(c, Function::CompletedIntegratorStep, |instance| {
        // SAFETY: non-NULL out-pointers are writable by the FMI contract.
        let (event, terminate) = unsafe {
            (
                out(enterEventMode, "enterEventMode")?,
                out(terminateSimulation, "terminateSimulation")?,
            )
        };
        let (enter, stop) = instance.completed_integrator_step()?;
        (*event, *terminate) = (enter.into(), stop.into());
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetTime(c: fmi2Component, time: fmi2Real) -> fmi2Status {
    call(c, Function::SetTime, |instance| instance.set_time(time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi2SetContinuousStates(
    c: fmi2Component,
    x: *const fmi2Real,
    nx: usize,
) -> fmi2Status {
    call(c, Function::SetContinuousStates, |instance| {
        // SAFETY: `x` holds `nx` elements by the FMI contract.
        let values = unsafe { slice(x, nx, "x")? };
        instance.set_continuous_states(values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetDerivatives(
    c: fmi2Component,
    derivatives: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    call(c, Function::GetDerivatives, |instance| {
        // SAFETY: `derivatives` holds `nx` elements by the FMI contract.
        let values = unsafe { slice_mut(derivatives, nx, "derivatives")? };
        instance.get_derivatives(values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetEventIndicators(
    c: fmi2Component,
    _eventIndicators: *mut fmi2Real,
    ni: usize,
) -> fmi2Status {
    call(c, Function::GetEventIndicators, |instance| {
        instance.get_event_indicators(ni)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetContinuousStates(
    c: fmi2Component,
    x: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    call(c, Function::GetContinuousStates, |instance| {
        // SAFETY: `x` holds `nx` elements by the FMI contract.
        let values = unsafe { slice_mut(x, nx, "x")? };
        instance.get_continuous_states(values)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi2GetNominalsOfContinuousStates(
    c: fmi2Component,
    x_nominal: *mut fmi2Real,
    nx: usize,
) -> fmi2Status {
    call(c, Function::GetNominalsOfContinuousStates, |instance| {
        // SAFETY: `x_nominal` holds `nx` elements by the FMI contract.
        let values = unsafe { slice_mut(x_nominal, nx, "x_nominal")? };
        instance.get_nominals(values)
    })
}

#[cfg(test)]
mod tests {
    use std::cell::RefCell;
    use std::rc::Rc;

    use super::*;
    use crate::fmi2::state_machine::MachineState;

    #[derive(Clone, Default)]
    struct Collector(Rc<RefCell<Vec<(Status, String)>>>);

    impl LogSink for Collector {
        fn log(&self, _: &str, status: Status, _: &str, message: &str) {
            self.0.borrow_mut().push((status, message.to_owned()));
        }
    }

    #[test]
    fn a_panic_becomes_fatal_with_a_message_and_the_instance_can_still_be_freed() {
        let log = Collector::default();
        let instance = Instance::new(Fmu::Tracking, "panicky", Box::new(log.clone()), false);
        let c = Component::new(instance, None).into_handle();
        let result: Result<(), Status> =
            with_instance(c, Function::Reset, |_| panic!("deliberate test panic"));
        assert_eq!(result, Err(Status::Fatal));
        assert!(log
            .0
            .borrow()
            .iter()
            .any(|(s, m)| *s == Status::Fatal && m.contains("deliberate test panic")));
        // SAFETY: `c` is the live component made above, and no call is in progress.
        let state = unsafe { (*(*c.cast::<Component>()).instance.get()).machine_state() };
        assert_eq!(state, MachineState::Fatal);
        for attempt in ["first", "second"] {
            // SAFETY: as above.
            assert_eq!(
                unsafe { fmi2Reset(c) },
                Status::Error as fmi2Status,
                "nothing but free after Fatal ({attempt} reset)"
            );
        }
        // SAFETY: freed once.
        unsafe { fmi2FreeInstance(c) };
    }
}
