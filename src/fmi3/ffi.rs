//! The exported FMI 3.0 C API (every function of `fmi3Functions.h`): thin shims that
//! null-check and length-check their arguments, catch every panic, and delegate to the safe
//! [`Instance`] of `crate::core`, whose call-sequence table applies FMI 3.0's rules.
//!
//! # Safety
//! Every exported function relies on the FMI 3.0 contract: a non-NULL instance is one this
//! library returned and has not freed; every non-NULL array holds as many elements as its
//! length argument says; strings are NUL-terminated. The re-entrancy rules are FMI 2.0's
//! (`core::boundary`).
#![allow(
    unsafe_code,
    non_snake_case,
    non_camel_case_types,
    missing_docs,
    clippy::missing_safety_doc,
    clippy::too_many_arguments
)]

use std::ffi::{c_char, c_int, c_void};
use std::panic::{catch_unwind, AssertUnwindSafe};

use crate::core::boundary::{
    c_string, c_texts, category_names, free, handle, out, slice, slice_mut, text, text_pointers,
    with_instance, Component,
};
use crate::core::instance::Instance;
use crate::core::logging::{LogSink, NoLog};
use crate::core::state_machine::Function;
use crate::core::status::{error, FmiResult, Status};
use crate::core::{FmiVersion, Interface};
use crate::fmi2::packaging::packaged_as;
use crate::variables::Fmu;

// fmi3PlatformTypes.h. `fmi3Boolean` (C `bool`) and `fmi3Clock` are `u8`, which has bool's
// size and ABI, so a host byte that is neither 0 nor 1 reads as true instead of being
// undefined behaviour.
pub type fmi3Instance = *mut c_void;
pub type fmi3InstanceEnvironment = *mut c_void;
pub type fmi3FMUState = *mut c_void;
pub type fmi3ValueReference = u32;
pub type fmi3Float32 = f32;
pub type fmi3Float64 = f64;
pub type fmi3Int8 = i8;
pub type fmi3UInt8 = u8;
pub type fmi3Int16 = i16;
pub type fmi3UInt16 = u16;
pub type fmi3Int32 = i32;
pub type fmi3UInt32 = u32;
pub type fmi3Int64 = i64;
pub type fmi3UInt64 = u64;
pub type fmi3Boolean = u8;
pub type fmi3Char = c_char;
pub type fmi3String = *const fmi3Char;
pub type fmi3Byte = u8;
pub type fmi3Binary = *const fmi3Byte;
pub type fmi3Clock = u8;
pub type fmi3Status = c_int;
pub type fmi3DependencyKind = c_int;
pub type fmi3IntervalQualifier = c_int;

/// `fmi3LogMessageCallback`: not printf-style, the message is passed as is.
pub type fmi3LogMessageCallback =
    unsafe extern "C" fn(fmi3InstanceEnvironment, fmi3Status, fmi3String, fmi3String);

/// `fmi3IntermediateUpdateCallback`: accepted, never called (providesIntermediateUpdate =
/// false).
pub type fmi3IntermediateUpdateCallback = unsafe extern "C" fn(
    fmi3InstanceEnvironment,
    fmi3Float64,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    fmi3Boolean,
    *mut fmi3Boolean,
    *mut fmi3Float64,
);

/// `fmi3ClockUpdateCallback`.
pub type fmi3ClockUpdateCallback = unsafe extern "C" fn(fmi3InstanceEnvironment);
/// `fmi3LockPreemptionCallback` and `fmi3UnlockPreemptionCallback`.
pub type fmi3PreemptionCallback = unsafe extern "C" fn();

/// The host's logger and its environment pointer, copied at instantiation.
#[derive(Clone, Copy)]
struct HostLogger {
    callback: fmi3LogMessageCallback,
    environment: fmi3InstanceEnvironment,
}

impl LogSink for HostLogger {
    fn log(&self, _instance_name: &str, status: Status, category: &str, message: &str) {
        let category = c_string(category);
        let message = c_string(message);
        // SAFETY: the host gave this callback for exactly this use; both strings are live,
        // NUL-terminated CStrings.
        unsafe {
            (self.callback)(
                self.environment,
                status as fmi3Status,
                category.as_ptr(),
                message.as_ptr(),
            );
        }
    }
}

fn status(result: Result<(), Status>) -> fmi3Status {
    match result {
        Ok(()) => Status::Ok as fmi3Status,
        Err(status) => status as fmi3Status,
    }
}

fn call(
    instance: fmi3Instance,
    function: Function,
    body: impl FnOnce(&mut Instance) -> FmiResult,
) -> fmi3Status {
    status(with_instance(instance, function, body))
}

/// FMI 3.0 passes both lengths; this FMU has only scalars, so they must agree.
fn scalars(nvr: usize, n_values: usize) -> FmiResult {
    if nvr == n_values {
        Ok(())
    } else {
        error(format!(
            "nValues = {n_values} but nValueReferences = {nvr}: this FMU has no array \
             variables, so every value reference has exactly one value"
        ))
    }
}

#[no_mangle]
pub extern "C" fn fmi3GetVersion() -> *const c_char {
    c"3.0".as_ptr()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetDebugLogging(
    instance: fmi3Instance,
    loggingOn: fmi3Boolean,
    nCategories: usize,
    categories: *const fmi3String,
) -> fmi3Status {
    call(instance, Function::SetDebugLogging, |i| {
        // SAFETY: `categories` holds `nCategories` C strings by the FMI contract.
        let names = unsafe { category_names(categories, nCategories) }?;
        let names: Vec<&str> = names.iter().map(String::as_str).collect();
        i.set_debug_logging(loggingOn != 0, &names)
    })
}

/// Logs a refused instantiation through the host's logger, if it gave one.
fn refuse(
    logger: Option<fmi3LogMessageCallback>,
    environment: fmi3InstanceEnvironment,
    message: &str,
) {
    if let Some(callback) = logger {
        let sink = HostLogger {
            callback,
            environment,
        };
        sink.log("", Status::Error, "logStatusError", message);
    }
}

/// The FMU `token` names, if this library serves it, or the message saying why not.
fn fmu_of(token: Option<&str>) -> Result<Fmu, String> {
    let given = match token {
        Some(token) => format!("'{token}'"),
        None => "NULL".to_owned(),
    };
    let named = token.and_then(crate::fmu_of_token);
    match (packaged_as(), named) {
        (None, Some(fmu)) => Ok(fmu),
        (Some(packaged), Some(fmu)) if packaged == fmu => Ok(fmu),
        (Some(packaged), Some(other)) => Err(format!(
            "instantiationToken {given} is the token of {}, but this library is {} (token {}): \
             load each FMU's own binary",
            other.model_identifier(),
            packaged.model_identifier(),
            crate::instantiation_token(packaged)
        )),
        (Some(packaged), None) => Err(format!(
            "instantiationToken {given} does not match this FMU's instantiationToken {} ({})",
            crate::instantiation_token(packaged),
            packaged.model_identifier()
        )),
        (None, None) => {
            let all: Vec<String> = Fmu::ALL
                .iter()
                .map(|f| {
                    format!(
                        "{} {}",
                        f.model_identifier(),
                        crate::instantiation_token(*f)
                    )
                })
                .collect();
            Err(format!(
                "instantiationToken {given} does not match this FMU's (this library serves {})",
                all.join(", ")
            ))
        }
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateCoSimulation(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    eventModeUsed: fmi3Boolean,
    _earlyReturnAllowed: fmi3Boolean,
    _requiredIntermediateVariables: *const fmi3ValueReference,
    nRequiredIntermediateVariables: usize,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    _intermediateUpdate: Option<fmi3IntermediateUpdateCallback>,
) -> fmi3Instance {
    let made = catch_unwind(AssertUnwindSafe(|| {
        let reject = |message: String| {
            refuse(
                logMessage,
                instanceEnvironment,
                &format!("fmi3InstantiateCoSimulation: {message}"),
            );
            std::ptr::null_mut()
        };
        // SAFETY: the FMI contract makes both NUL-terminated when not NULL.
        let (name, token) = unsafe { (text(instanceName), text(instantiationToken)) };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return reject("instanceName must be a non-empty string".to_owned());
        };
        if eventModeUsed != 0 {
            return reject(
                "eventModeUsed = true, but this FMU has no Event Mode (hasEventMode = false); \
                 instantiate it with eventModeUsed = false"
                    .to_owned(),
            );
        }
        // earlyReturnAllowed is ignored: this FMU never returns early from fmi3DoStep.
        if nRequiredIntermediateVariables != 0 {
            return reject(format!(
                "nRequiredIntermediateVariables = {nRequiredIntermediateVariables}, but no \
                 variable of this FMU is accessible in Intermediate Update Mode \
                 (providesIntermediateUpdate = false)"
            ));
        }
        let fmu = match fmu_of(token.as_deref()) {
            Ok(fmu) => fmu,
            Err(message) => return reject(message),
        };
        instantiated(
            Interface::CoSimulation,
            fmu,
            &name,
            loggingOn,
            instanceEnvironment,
            logMessage,
        )
    }));
    made.unwrap_or(std::ptr::null_mut())
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateModelExchange(
    instanceName: fmi3String,
    instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    let made = catch_unwind(AssertUnwindSafe(|| {
        let reject = |message: String| {
            refuse(
                logMessage,
                instanceEnvironment,
                &format!("fmi3InstantiateModelExchange: {message}"),
            );
            std::ptr::null_mut()
        };
        // SAFETY: the FMI contract makes both NUL-terminated when not NULL.
        let (name, token) = unsafe { (text(instanceName), text(instantiationToken)) };
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return reject("instanceName must be a non-empty string".to_owned());
        };
        let fmu = match fmu_of(token.as_deref()) {
            Ok(fmu) => fmu,
            Err(message) => return reject(message),
        };
        if !fmu.has_model_exchange() {
            return reject(format!(
                "{} is Co-Simulation only; use fmi3InstantiateCoSimulation",
                fmu.model_identifier()
            ));
        }
        instantiated(
            Interface::ModelExchange,
            fmu,
            &name,
            loggingOn,
            instanceEnvironment,
            logMessage,
        )
    }));
    made.unwrap_or(std::ptr::null_mut())
}

/// A new instance of `fmu` for `interface`, its handle for the host.
fn instantiated(
    interface: Interface,
    fmu: Fmu,
    name: &str,
    loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
) -> fmi3Instance {
    let sink = |callback| -> Box<dyn LogSink> {
        Box::new(HostLogger {
            callback,
            environment: instanceEnvironment,
        })
    };
    let instance = Instance::new_for(
        FmiVersion::Fmi3,
        interface,
        fmu,
        name,
        logMessage.map_or_else(|| Box::new(NoLog) as Box<dyn LogSink>, sink),
        loggingOn != 0,
    );
    instance.log(Status::Ok, "logEvents", "instantiated");
    Component::new(instance, logMessage.map(sink)).into_handle()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3InstantiateScheduledExecution(
    _instanceName: fmi3String,
    _instantiationToken: fmi3String,
    _resourcePath: fmi3String,
    _visible: fmi3Boolean,
    _loggingOn: fmi3Boolean,
    instanceEnvironment: fmi3InstanceEnvironment,
    logMessage: Option<fmi3LogMessageCallback>,
    _clockUpdate: Option<fmi3ClockUpdateCallback>,
    _lockPreemption: Option<fmi3PreemptionCallback>,
    _unlockPreemption: Option<fmi3PreemptionCallback>,
) -> fmi3Instance {
    let _ = catch_unwind(AssertUnwindSafe(|| {
        refuse(
            logMessage,
            instanceEnvironment,
            "fmi3InstantiateScheduledExecution: this FMU does not support Scheduled \
             Execution; use fmi3InstantiateCoSimulation",
        )
    }));
    std::ptr::null_mut()
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeInstance(instance: fmi3Instance) {
    // SAFETY: `instance` is NULL or came from fmi3InstantiateCoSimulation, not freed yet.
    unsafe { free(instance, Function::FreeInstance) }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterInitializationMode(
    instance: fmi3Instance,
    toleranceDefined: fmi3Boolean,
    tolerance: fmi3Float64,
    startTime: fmi3Float64,
    stopTimeDefined: fmi3Boolean,
    stopTime: fmi3Float64,
) -> fmi3Status {
    let stop = (stopTimeDefined != 0).then_some(stopTime);
    call(instance, Function::EnterInitializationMode, |i| {
        // The step is fixed, so the tolerance is not used; a defined one must still make sense.
        if toleranceDefined != 0 && !(tolerance.is_finite() && tolerance > 0.0) {
            return error(format!(
                "tolerance = {tolerance} must be positive and finite"
            ));
        }
        i.setup_experiment(startTime, stop)?;
        i.enter_initialization_mode()
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3ExitInitializationMode(instance: fmi3Instance) -> fmi3Status {
    call(
        instance,
        Function::ExitInitializationMode,
        Instance::exit_initialization_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Terminate(instance: fmi3Instance) -> fmi3Status {
    call(instance, Function::Terminate, Instance::terminate)
}

#[no_mangle]
pub unsafe extern "C" fn fmi3Reset(instance: fmi3Instance) -> fmi3Status {
    call(instance, Function::Reset, Instance::reset)
}

/// Getters and setters of the types this FMU has variables of: the lengths checked, both
/// arrays viewed as slices, then the instance's typed access.
macro_rules! typed_access {
    ($($name:ident: $function:ident($values:ty, $view:ident) => $method:ident;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: $values,
            nValues: usize,
        ) -> fmi3Status {
            call(instance, Function::$function, |i| {
                scalars(nValueReferences, nValues)?;
                // SAFETY: both arrays hold their lengths' elements by the FMI contract.
                let (vrs, values) = unsafe {
                    (
                        slice(valueReferences, nValueReferences, "valueReferences")?,
                        $view(values, nValues, "values")?,
                    )
                };
                i.$method(vrs, values)
            })
        }
    )*};
}

typed_access! {
    fmi3GetFloat64: GetReal(*mut fmi3Float64, slice_mut) => get_real;
    fmi3GetInt32: GetInteger(*mut fmi3Int32, slice_mut) => get_integer;
    fmi3GetInt64: GetInt64(*mut fmi3Int64, slice_mut) => get_int64;
    fmi3GetBoolean: GetBoolean(*mut fmi3Boolean, slice_mut) => get_boolean;
    fmi3SetFloat64: SetReal(*const fmi3Float64, slice) => set_real;
    fmi3SetInt32: SetInteger(*const fmi3Int32, slice) => set_integer;
    fmi3SetInt64: SetInt64(*const fmi3Int64, slice) => set_int64;
    fmi3SetBoolean: SetBoolean(*const fmi3Boolean, slice) => set_boolean;
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *mut fmi3String,
    nValues: usize,
) -> fmi3Status {
    call(instance, Function::GetString, |i| {
        scalars(nValueReferences, nValues)?;
        // SAFETY: both arrays hold their lengths' elements by the FMI contract.
        let (vrs, values) = unsafe {
            (
                slice(valueReferences, nValueReferences, "valueReferences")?,
                slice_mut(values, nValues, "values")?,
            )
        };
        text_pointers(i.get_string(vrs)?, values);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetString(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    values: *const fmi3String,
    nValues: usize,
) -> fmi3Status {
    call(instance, Function::SetString, |i| {
        scalars(nValueReferences, nValues)?;
        // SAFETY: both arrays hold their lengths' elements, each string NUL-terminated, by
        // the FMI contract.
        let (vrs, texts) = unsafe {
            (
                slice(valueReferences, nValueReferences, "valueReferences")?,
                c_texts(slice(values, nValues, "values")?, "values")?,
            )
        };
        i.set_string(vrs, &texts)
    })
}

/// The body of every getter and setter of a type this FMU has no variable of: the lengths
/// and arrays checked as for any getter, then each value reference refused with its real
/// type. The values are never touched, so only their NULL-ness is passed.
///
/// # Safety
/// `value_references` holds its length's elements (the FMI contract).
unsafe fn refuse_absent(
    instance: fmi3Instance,
    function: Function,
    (value_references, n_value_references): (*const fmi3ValueReference, usize),
    (values_are_null, n_values): (bool, usize),
) -> fmi3Status {
    call(instance, function, |i| {
        scalars(n_value_references, n_values)?;
        // SAFETY: the array holds its length's elements by the caller's contract.
        let vrs = unsafe { slice(value_references, n_value_references, "valueReferences")? };
        if n_values != 0 && values_are_null {
            return error(format!("values is NULL but nValues = {n_values}"));
        }
        i.no_variables_of(vrs, function)
    })
}

/// Getters and setters of types this FMU has no variable of: allowed where the standard
/// allows getters and setters, then any value reference is refused with its real type.
macro_rules! absent_types {
    ($($name:ident: $function:ident($value:ty);)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            valueReferences: *const fmi3ValueReference,
            nValueReferences: usize,
            values: $value,
            nValues: usize,
        ) -> fmi3Status {
            // SAFETY: forwarded under this function's own contract.
            unsafe {
                refuse_absent(
                    instance,
                    Function::$function(stringify!($name)),
                    (valueReferences, nValueReferences),
                    (values.is_null(), nValues),
                )
            }
        }
    )*};
}

absent_types! {
    fmi3GetFloat32: GetOther(*mut fmi3Float32);
    fmi3GetInt8: GetOther(*mut fmi3Int8);
    fmi3GetUInt8: GetOther(*mut fmi3UInt8);
    fmi3GetInt16: GetOther(*mut fmi3Int16);
    fmi3GetUInt16: GetOther(*mut fmi3UInt16);
    fmi3GetUInt32: GetOther(*mut fmi3UInt32);
    fmi3GetUInt64: GetOther(*mut fmi3UInt64);
    fmi3SetFloat32: SetOther(*const fmi3Float32);
    fmi3SetInt8: SetOther(*const fmi3Int8);
    fmi3SetUInt8: SetOther(*const fmi3UInt8);
    fmi3SetInt16: SetOther(*const fmi3Int16);
    fmi3SetUInt16: SetOther(*const fmi3UInt16);
    fmi3SetUInt32: SetOther(*const fmi3UInt32);
    fmi3SetUInt64: SetOther(*const fmi3UInt64);
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *mut usize,
    values: *mut fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under this function's own contract.
    unsafe {
        refuse_absent(
            instance,
            Function::GetOther("fmi3GetBinary"),
            (valueReferences, nValueReferences),
            (values.is_null(), nValues),
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetBinary(
    instance: fmi3Instance,
    valueReferences: *const fmi3ValueReference,
    nValueReferences: usize,
    _valueSizes: *const usize,
    values: *const fmi3Binary,
    nValues: usize,
) -> fmi3Status {
    // SAFETY: forwarded under this function's own contract.
    unsafe {
        refuse_absent(
            instance,
            Function::SetOther("fmi3SetBinary"),
            (valueReferences, nValueReferences),
            (values.is_null(), nValues),
        )
    }
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfVariableDependencies(
    instance: fmi3Instance,
    _valueReference: fmi3ValueReference,
    _nDependencies: *mut usize,
) -> fmi3Status {
    let function = Function::VariableDependencies("fmi3GetNumberOfVariableDependencies");
    call(instance, function, |i| {
        i.unsupported(
            "providesPerElementDependencies = false (the dependencies are in <ModelStructure>)",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetVariableDependencies(
    instance: fmi3Instance,
    _dependent: fmi3ValueReference,
    _elementIndicesOfDependent: *mut usize,
    _independents: *mut fmi3ValueReference,
    _elementIndicesOfIndependents: *mut usize,
    _dependencyKinds: *mut fmi3DependencyKind,
    _nDependencies: usize,
) -> fmi3Status {
    let function = Function::VariableDependencies("fmi3GetVariableDependencies");
    call(instance, function, |i| {
        i.unsupported(
            "providesPerElementDependencies = false (the dependencies are in <ModelStructure>)",
        )
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, Function::GetFmuState, |i| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        let slot = unsafe { out(FMUState, "FMUState")? };
        *slot = i.get_state(handle(*slot))? as fmi3FMUState;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
) -> fmi3Status {
    call(instance, Function::SetFmuState, |i| {
        match handle(FMUState) {
            Some(h) => i.set_state(h),
            None => error("FMUState is NULL"),
        }
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3FreeFMUState(
    instance: fmi3Instance,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, Function::FreeFmuState, |i| {
        // A NULL pointer, like a pointer to a NULL state, is ignored.
        if FMUState.is_null() {
            return Ok(());
        }
        // SAFETY: a non-NULL pointer is read- and writable by the FMI contract.
        let slot = unsafe { out(FMUState, "FMUState")? };
        if let Some(h) = handle(*slot) {
            i.free_state(h)?;
            *slot = std::ptr::null_mut();
        }
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializedFMUStateSize(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    size: *mut usize,
) -> fmi3Status {
    call(instance, Function::SerializedFmuStateSize, |i| {
        // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
        let size = unsafe { out(size, "size")? };
        let Some(h) = handle(FMUState) else {
            return error("FMUState is NULL");
        };
        *size = i.serialized_size(h)?;
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SerializeFMUState(
    instance: fmi3Instance,
    FMUState: fmi3FMUState,
    serializedState: *mut fmi3Byte,
    size: usize,
) -> fmi3Status {
    call(instance, Function::SerializeFmuState, |i| {
        // SAFETY: the buffer holds `size` bytes by the FMI contract.
        let buffer = unsafe { slice_mut(serializedState, size, "serializedState")? };
        let Some(h) = handle(FMUState) else {
            return error("FMUState is NULL");
        };
        i.serialize_state(h, buffer)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DeserializeFMUState(
    instance: fmi3Instance,
    serializedState: *const fmi3Byte,
    size: usize,
    FMUState: *mut fmi3FMUState,
) -> fmi3Status {
    call(instance, Function::DeSerializeFmuState, |i| {
        // SAFETY: the buffer holds `size` bytes and the out-pointer is writable, by contract.
        let (bytes, slot) = unsafe {
            (
                slice(serializedState, size, "serializedState")?,
                out(FMUState, "FMUState")?,
            )
        };
        *slot = i.deserialize_state(bytes, handle(*slot))? as fmi3FMUState;
        Ok(())
    })
}

/// fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative: the same arguments; the
/// directional one has a seed per known and a sensitivity per unknown, the adjoint one the
/// other way round (this FMU has only scalars).
macro_rules! derivatives {
    ($($name:ident: $function:ident => $method:ident, adjoint = $adjoint:literal;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            unknowns: *const fmi3ValueReference,
            nUnknowns: usize,
            knowns: *const fmi3ValueReference,
            nKnowns: usize,
            seed: *const fmi3Float64,
            nSeed: usize,
            sensitivity: *mut fmi3Float64,
            nSensitivity: usize,
        ) -> fmi3Status {
            call(instance, Function::$function, |i| {
                let (per_seed, per_sensitivity) = if $adjoint {
                    ((nUnknowns, "nUnknowns"), (nKnowns, "nKnowns"))
                } else {
                    ((nKnowns, "nKnowns"), (nUnknowns, "nUnknowns"))
                };
                let lengths = [
                    (nSeed, per_seed.0, "nSeed", per_seed.1),
                    (nSensitivity, per_sensitivity.0, "nSensitivity", per_sensitivity.1),
                ];
                for (given, wanted, what, of) in lengths {
                    if given != wanted {
                        return error(format!(
                            "{what} = {given} but {of} = {wanted}: this FMU has only scalar \
                             variables, so they must agree"
                        ));
                    }
                }
                // SAFETY: each array holds its length's elements by the FMI contract.
                let (unknowns, knowns, seed, sensitivity) = unsafe {
                    (
                        slice(unknowns, nUnknowns, "unknowns")?,
                        slice(knowns, nKnowns, "knowns")?,
                        slice(seed, nSeed, "seed")?,
                        slice_mut(sensitivity, nSensitivity, "sensitivity")?,
                    )
                };
                i.$method(unknowns, knowns, seed, sensitivity)
            })
        }
    )*};
}

derivatives! {
    fmi3GetDirectionalDerivative: GetDirectionalDerivative => directional_derivative, adjoint = false;
    fmi3GetAdjointDerivative: GetAdjointDerivative => adjoint_derivative, adjoint = true;
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetOutputDerivatives(
    instance: fmi3Instance,
    _valueReferences: *const fmi3ValueReference,
    _nValueReferences: usize,
    _orders: *const fmi3Int32,
    _values: *mut fmi3Float64,
    _nValues: usize,
) -> fmi3Status {
    call(instance, Function::GetRealOutputDerivatives, |i| {
        i.unsupported("maxOutputDerivativeOrder = 0")
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3DoStep(
    instance: fmi3Instance,
    currentCommunicationPoint: fmi3Float64,
    communicationStepSize: fmi3Float64,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    eventHandlingNeeded: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    earlyReturn: *mut fmi3Boolean,
    lastSuccessfulTime: *mut fmi3Float64,
) -> fmi3Status {
    call(instance, Function::DoStep, |i| {
        // SAFETY: non-NULL out-pointers are writable by the FMI contract.
        let (event, terminate, early, last) = unsafe {
            (
                out(eventHandlingNeeded, "eventHandlingNeeded")?,
                out(terminateSimulation, "terminateSimulation")?,
                out(earlyReturn, "earlyReturn")?,
                out(lastSuccessfulTime, "lastSuccessfulTime")?,
            )
        };
        let result = i.do_step(currentCommunicationPoint, communicationStepSize);
        // No events and no early return, ever; a diverged run asks to terminate and says
        // how far it got (FMI 3.0 §4.2.1: fmi3Discard with terminateSimulation = true).
        *event = 0;
        *early = 0;
        *terminate = fmi3Boolean::from(i.terminated());
        *last = i.last_successful_time();
        result
    })
}

/// Functions of interfaces and capabilities this FMU does not have: exported so that every
/// importer binds, always fmi3Error with a message saying why.
macro_rules! never_allowed {
    ($($name:ident: $kind:ident($($arg:ident: $ty:ty),*);)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(instance: fmi3Instance $(, $arg: $ty)*) -> fmi3Status {
            $(let _ = $arg;)*
            call(instance, Function::$kind(stringify!($name)), |_| Ok(()))
        }
    )*};
}

never_allowed! {
    fmi3EnterStepMode: EventMode();
    fmi3EnterConfigurationMode: Configuration();
    fmi3ExitConfigurationMode: Configuration();
    fmi3GetClock: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *mut fmi3Clock);
    fmi3SetClock: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, values: *const fmi3Clock);
    fmi3GetIntervalDecimal: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *mut fmi3Float64, qualifiers: *mut fmi3IntervalQualifier);
    fmi3GetIntervalFraction: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64, qualifiers: *mut fmi3IntervalQualifier);
    fmi3GetShiftDecimal: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *mut fmi3Float64);
    fmi3GetShiftFraction: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *mut fmi3UInt64, resolutions: *mut fmi3UInt64);
    fmi3SetIntervalDecimal: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, intervals: *const fmi3Float64);
    fmi3SetIntervalFraction: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
    fmi3SetShiftDecimal: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, shifts: *const fmi3Float64);
    fmi3SetShiftFraction: Clock(valueReferences: *const fmi3ValueReference, nValueReferences: usize, counters: *const fmi3UInt64, resolutions: *const fmi3UInt64);
    fmi3ActivateModelPartition: ScheduledExecution(clockReference: fmi3ValueReference, activationTime: fmi3Float64);
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterEventMode(instance: fmi3Instance) -> fmi3Status {
    call(
        instance,
        Function::EnterEventMode,
        Instance::enter_event_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EvaluateDiscreteStates(instance: fmi3Instance) -> fmi3Status {
    // No discrete states: nothing to evaluate.
    call(instance, Function::EvaluateDiscreteStates, |_| Ok(()))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3UpdateDiscreteStates(
    instance: fmi3Instance,
    discreteStatesNeedUpdate: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
    nominalsOfContinuousStatesChanged: *mut fmi3Boolean,
    valuesOfContinuousStatesChanged: *mut fmi3Boolean,
    nextEventTimeDefined: *mut fmi3Boolean,
    nextEventTime: *mut fmi3Float64,
) -> fmi3Status {
    call(instance, Function::NewDiscreteStates, |i| {
        // SAFETY: non-NULL out-pointers are writable by the FMI contract.
        let (update, terminate, nominals, values, defined, next) = unsafe {
            (
                out(discreteStatesNeedUpdate, "discreteStatesNeedUpdate")?,
                out(terminateSimulation, "terminateSimulation")?,
                out(
                    nominalsOfContinuousStatesChanged,
                    "nominalsOfContinuousStatesChanged",
                )?,
                out(
                    valuesOfContinuousStatesChanged,
                    "valuesOfContinuousStatesChanged",
                )?,
                out(nextEventTimeDefined, "nextEventTimeDefined")?,
                out(nextEventTime, "nextEventTime")?,
            )
        };
        let event = i.new_discrete_states()?;
        *update = event.discrete_states_need_update.into();
        *terminate = event.terminate.into();
        *nominals = event.nominals_changed.into();
        *values = event.values_changed.into();
        *defined = event.next_event_time.is_some().into();
        *next = event.next_event_time.unwrap_or(0.0);
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3EnterContinuousTimeMode(instance: fmi3Instance) -> fmi3Status {
    call(
        instance,
        Function::EnterContinuousTimeMode,
        Instance::enter_continuous_time_mode,
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3CompletedIntegratorStep(
    instance: fmi3Instance,
    _noSetFMUStatePriorToCurrentPoint: fmi3Boolean,
    enterEventMode: *mut fmi3Boolean,
    terminateSimulation: *mut fmi3Boolean,
) -> fmi3Status {
    call(instance, Function::CompletedIntegratorStep, |i| {
        // SAFETY: non-NULL out-pointers are writable by the FMI contract.
        let (event, terminate) = unsafe {
            (
                out(enterEventMode, "enterEventMode")?,
                out(terminateSimulation, "terminateSimulation")?,
            )
        };
        let (enter, stop) = i.completed_integrator_step()?;
        (*event, *terminate) = (enter.into(), stop.into());
        Ok(())
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetTime(instance: fmi3Instance, time: fmi3Float64) -> fmi3Status {
    call(instance, Function::SetTime, |i| i.set_time(time))
}

#[no_mangle]
pub unsafe extern "C" fn fmi3SetContinuousStates(
    instance: fmi3Instance,
    continuousStates: *const fmi3Float64,
    nContinuousStates: usize,
) -> fmi3Status {
    call(instance, Function::SetContinuousStates, |i| {
        // SAFETY: the array holds `nContinuousStates` elements by the FMI contract.
        let values = unsafe { slice(continuousStates, nContinuousStates, "continuousStates")? };
        i.set_continuous_states(values)
    })
}

/// The Model Exchange functions that fill one array of the continuous states' length.
macro_rules! state_arrays {
    ($($name:ident($array:ident): $function:ident => $method:ident;)*) => {$(
        #[no_mangle]
        pub unsafe extern "C" fn $name(
            instance: fmi3Instance,
            $array: *mut fmi3Float64,
            nContinuousStates: usize,
        ) -> fmi3Status {
            call(instance, Function::$function, |i| {
                // SAFETY: the array holds `nContinuousStates` elements by the FMI contract.
                let values = unsafe {
                    slice_mut($array, nContinuousStates, stringify!($array))?
                };
                i.$method(values)
            })
        }
    )*};
}

state_arrays! {
    fmi3GetContinuousStateDerivatives(derivatives): GetDerivatives => get_derivatives;
    fmi3GetContinuousStates(continuousStates): GetContinuousStates => get_continuous_states;
    fmi3GetNominalsOfContinuousStates(nominals): GetNominalsOfContinuousStates => get_nominals;
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetEventIndicators(
    instance: fmi3Instance,
    _eventIndicators: *mut fmi3Float64,
    nEventIndicators: usize,
) -> fmi3Status {
    call(instance, Function::GetEventIndicators, |i| {
        i.get_event_indicators(nEventIndicators)
    })
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfContinuousStates(
    instance: fmi3Instance,
    nContinuousStates: *mut usize,
) -> fmi3Status {
    call(
        instance,
        Function::NumberOf("fmi3GetNumberOfContinuousStates"),
        |i| {
            // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
            *unsafe { out(nContinuousStates, "nContinuousStates")? } =
                i.number_of_continuous_states();
            Ok(())
        },
    )
}

#[no_mangle]
pub unsafe extern "C" fn fmi3GetNumberOfEventIndicators(
    instance: fmi3Instance,
    nEventIndicators: *mut usize,
) -> fmi3Status {
    call(
        instance,
        Function::NumberOf("fmi3GetNumberOfEventIndicators"),
        |_| {
            // SAFETY: a non-NULL out-pointer is writable by the FMI contract.
            *unsafe { out(nEventIndicators, "nEventIndicators")? } = 0;
            Ok(())
        },
    )
}
