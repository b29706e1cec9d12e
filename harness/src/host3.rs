//! The host side of the FMI 3.0 boundary: raw calls into the exported fmi3* functions,
//! wrapped so that tests need no `unsafe`.
#![allow(unsafe_code)]

use std::ffi::{c_char, c_int, c_void, CStr, CString};
use std::ptr::{null, null_mut};
use std::sync::Mutex;

use wmr_tracking::core::status::Status;
use wmr_tracking::fmi3::ffi::{self, fmi3Instance, fmi3LogMessageCallback};

use crate::fmu_states::FMI3 as STATES;
use crate::host::Record;

/// What fmi3DoStep reports besides its status.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct StepReport {
    /// `eventHandlingNeeded`.
    pub event_handling_needed: bool,
    /// `terminateSimulation`.
    pub terminate_simulation: bool,
    /// `earlyReturn`.
    pub early_return: bool,
    /// `lastSuccessfulTime`.
    pub last_successful_time: f64,
}

extern "C" fn record3(
    environment: *mut c_void,
    status: c_int,
    category: *const c_char,
    message: *const c_char,
) {
    // SAFETY: `environment` is the host's log, alive while its instances are; the strings
    // are the FMU's NUL-terminated ones.
    let (log, text) = unsafe {
        (
            &*environment.cast::<Mutex<Vec<Record>>>(),
            |p: *const c_char| CStr::from_ptr(p).to_string_lossy().into_owned(),
        )
    };
    let record = Record {
        instance: String::new(),
        status,
        category: text(category),
        message: text(message),
    };
    log.lock().unwrap_or_else(|e| e.into_inner()).push(record);
}

/// An fmi3Status: FMI 2.0's without fmi2Pending.
fn status(raw: c_int) -> Status {
    assert_ne!(raw, 5, "the FMU returned 5, which is not an fmi3Status");
    crate::host::status(raw)
}

/// An FMI 3.0 host: its logger's records.
#[derive(Default)]
pub struct Harness3 {
    log: Box<Mutex<Vec<Record>>>,
}

/// How an FMI 3.0 instantiation is asked for; `None` passes NULL.
#[derive(Clone, Copy, Debug)]
pub struct Instantiation<'a> {
    /// `instanceName`.
    pub name: Option<&'a str>,
    /// `instantiationToken`.
    pub token: Option<&'a str>,
    /// `eventModeUsed`.
    pub event_mode_used: bool,
    /// `earlyReturnAllowed`.
    pub early_return_allowed: bool,
    /// `requiredIntermediateVariables`.
    pub required_intermediate: &'a [u32],
    /// Whether a logger is passed.
    pub logger: bool,
}

impl<'a> Instantiation<'a> {
    /// A valid request for `token`.
    pub fn of(token: &'a str) -> Self {
        Self {
            name: Some("fmi3"),
            token: Some(token),
            event_mode_used: false,
            early_return_allowed: false,
            required_intermediate: &[],
            logger: true,
        }
    }
}

impl Harness3 {
    /// Every message so far.
    pub fn records(&self) -> Vec<Record> {
        self.log.lock().unwrap_or_else(|e| e.into_inner()).clone()
    }

    /// Whether some message contains every one of `parts`.
    pub fn logged(&self, parts: &[&str]) -> bool {
        self.records()
            .iter()
            .any(|r| parts.iter().all(|p| r.message.contains(p)))
    }

    /// Forgets the messages so far.
    pub fn clear(&self) {
        self.log.lock().unwrap_or_else(|e| e.into_inner()).clear();
    }

    /// The `instanceEnvironment` and `logMessage` arguments that make an instance log into
    /// this host, for a caller that calls fmi3InstantiateCoSimulation itself (the fuzzer).
    /// The environment stays valid as long as the host does.
    pub fn logger(&self) -> (*mut c_void, fmi3LogMessageCallback) {
        (
            (&*self.log as *const Mutex<Vec<Record>>).cast_mut().cast(),
            record3,
        )
    }

    /// fmi3InstantiateCoSimulation of `fmu` with valid arguments.
    pub fn instantiate(&self, fmu: wmr_tracking::variables::Fmu) -> Instance3<'_> {
        self.instantiate_with(Instantiation::of(wmr_tracking::instantiation_token(fmu)))
            .expect("a valid instantiation succeeds")
    }

    /// fmi3InstantiateCoSimulation with every argument chosen.
    pub fn instantiate_with(&self, how: Instantiation<'_>) -> Option<Instance3<'_>> {
        let name = how.name.map(|n| CString::new(n).expect("no NUL in names"));
        let token = how
            .token
            .map(|t| CString::new(t).expect("no NUL in tokens"));
        let logger: Option<fmi3LogMessageCallback> = how.logger.then_some(record3);
        // SAFETY: every pointer is NULL or live for the call; the environment is this
        // host's log, which outlives the instance (it borrows the host).
        let c = unsafe {
            ffi::fmi3InstantiateCoSimulation(
                name.as_ref().map_or(null(), |n| n.as_ptr()),
                token.as_ref().map_or(null(), |t| t.as_ptr()),
                null(),
                0,
                0,
                u8::from(how.event_mode_used),
                u8::from(how.early_return_allowed),
                how.required_intermediate.as_ptr(),
                how.required_intermediate.len(),
                (&*self.log as *const Mutex<Vec<Record>>).cast_mut().cast(),
                logger,
                None,
            )
        };
        (!c.is_null()).then_some(Instance3 { c, _host: self })
    }

    /// fmi3InstantiateModelExchange of `token` (`None` passes NULL); `None` where the FMU
    /// refuses.
    pub fn instantiate_model_exchange(&self, token: Option<&str>) -> Option<Instance3<'_>> {
        let token = token.map(|t| CString::new(t).expect("no NUL in tokens"));
        // SAFETY: live strings or NULL; the environment is this host's log.
        let c = unsafe {
            ffi::fmi3InstantiateModelExchange(
                c"me".as_ptr(),
                token.as_ref().map_or(null(), |t| t.as_ptr()),
                null(),
                0,
                0,
                (&*self.log as *const Mutex<Vec<Record>>).cast_mut().cast(),
                Some(record3),
            )
        };
        (!c.is_null()).then_some(Instance3 { c, _host: self })
    }

    /// fmi3InstantiateScheduledExecution: always NULL.
    pub fn instantiate_scheduled_execution(&self) -> bool {
        // SAFETY: as above.
        let c = unsafe {
            ffi::fmi3InstantiateScheduledExecution(
                c"se".as_ptr(),
                null(),
                null(),
                0,
                0,
                (&*self.log as *const Mutex<Vec<Record>>).cast_mut().cast(),
                Some(record3),
                None,
                None,
                None,
            )
        };
        !c.is_null()
    }
}

/// An FMU state handle: the same type as FMI 2.0's.
pub use crate::host::State as State3;
use crate::host::State;

/// A live FMI 3.0 instance; dropped by fmi3FreeInstance.
pub struct Instance3<'h> {
    c: fmi3Instance,
    _host: &'h Harness3,
}

/// Every fmi3 function of an interface or capability the FMU lacks, called with harmless
/// arguments: (name, call).
pub type Absent = (&'static str, fn(fmi3Instance) -> c_int);

/// A getter or setter of a type the FMU lacks, called on one value reference: (name, call).
pub type AbsentType = (&'static str, fn(fmi3Instance, u32) -> c_int);

/// The functions that must always return fmi3Error.
pub fn never_allowed() -> Vec<Absent> {
    // SAFETY (every entry): the instance is live; every out-pointer is NULL or a live local
    // and every length is 0, so the FMU reads and writes nothing.
    vec![
        ("fmi3EnterEventMode", |c| unsafe {
            ffi::fmi3EnterEventMode(c)
        }),
        ("fmi3EnterStepMode", |c| unsafe {
            ffi::fmi3EnterStepMode(c)
        }),
        ("fmi3EvaluateDiscreteStates", |c| unsafe {
            ffi::fmi3EvaluateDiscreteStates(c)
        }),
        ("fmi3UpdateDiscreteStates", |c| unsafe {
            let (mut a, mut b, mut d, mut e, mut f, mut t) = (0, 0, 0, 0, 0, 0.0);
            ffi::fmi3UpdateDiscreteStates(c, &mut a, &mut b, &mut d, &mut e, &mut f, &mut t)
        }),
        ("fmi3EnterConfigurationMode", |c| unsafe {
            ffi::fmi3EnterConfigurationMode(c)
        }),
        ("fmi3ExitConfigurationMode", |c| unsafe {
            ffi::fmi3ExitConfigurationMode(c)
        }),
        ("fmi3GetClock", |c| unsafe {
            ffi::fmi3GetClock(c, null(), 0, null_mut())
        }),
        ("fmi3SetClock", |c| unsafe {
            ffi::fmi3SetClock(c, null(), 0, null())
        }),
        ("fmi3GetIntervalDecimal", |c| unsafe {
            ffi::fmi3GetIntervalDecimal(c, null(), 0, null_mut(), null_mut())
        }),
        ("fmi3GetIntervalFraction", |c| unsafe {
            ffi::fmi3GetIntervalFraction(c, null(), 0, null_mut(), null_mut(), null_mut())
        }),
        ("fmi3GetShiftDecimal", |c| unsafe {
            ffi::fmi3GetShiftDecimal(c, null(), 0, null_mut())
        }),
        ("fmi3GetShiftFraction", |c| unsafe {
            ffi::fmi3GetShiftFraction(c, null(), 0, null_mut(), null_mut())
        }),
        ("fmi3SetIntervalDecimal", |c| unsafe {
            ffi::fmi3SetIntervalDecimal(c, null(), 0, null())
        }),
        ("fmi3SetIntervalFraction", |c| unsafe {
            ffi::fmi3SetIntervalFraction(c, null(), 0, null(), null())
        }),
        ("fmi3SetShiftDecimal", |c| unsafe {
            ffi::fmi3SetShiftDecimal(c, null(), 0, null())
        }),
        ("fmi3SetShiftFraction", |c| unsafe {
            ffi::fmi3SetShiftFraction(c, null(), 0, null(), null())
        }),
        ("fmi3ActivateModelPartition", |c| unsafe {
            ffi::fmi3ActivateModelPartition(c, 0, 0.0)
        }),
        ("fmi3EnterContinuousTimeMode", |c| unsafe {
            ffi::fmi3EnterContinuousTimeMode(c)
        }),
        ("fmi3CompletedIntegratorStep", |c| unsafe {
            let (mut a, mut b) = (0, 0);
            ffi::fmi3CompletedIntegratorStep(c, 0, &mut a, &mut b)
        }),
        ("fmi3SetTime", |c| unsafe { ffi::fmi3SetTime(c, 0.0) }),
        ("fmi3SetContinuousStates", |c| unsafe {
            ffi::fmi3SetContinuousStates(c, null(), 0)
        }),
        ("fmi3GetContinuousStateDerivatives", |c| unsafe {
            ffi::fmi3GetContinuousStateDerivatives(c, null_mut(), 0)
        }),
        ("fmi3GetEventIndicators", |c| unsafe {
            ffi::fmi3GetEventIndicators(c, null_mut(), 0)
        }),
        ("fmi3GetContinuousStates", |c| unsafe {
            ffi::fmi3GetContinuousStates(c, null_mut(), 0)
        }),
        ("fmi3GetNominalsOfContinuousStates", |c| unsafe {
            ffi::fmi3GetNominalsOfContinuousStates(c, null_mut(), 0)
        }),
        ("fmi3GetNumberOfEventIndicators", |c| unsafe {
            let mut n = 0;
            ffi::fmi3GetNumberOfEventIndicators(c, &mut n)
        }),
        ("fmi3GetNumberOfContinuousStates", |c| unsafe {
            let mut n = 0;
            ffi::fmi3GetNumberOfContinuousStates(c, &mut n)
        }),
    ]
}

/// fmi3GetDirectionalDerivative, fmi3GetAdjointDerivative, fmi3GetOutputDerivatives and
/// the dependency functions, each with empty arrays: capabilities the FMU declares false.
pub fn unsupported_capabilities() -> Vec<Absent> {
    // SAFETY (every entry): empty arrays and live out-pointers.
    vec![
        ("fmi3GetDirectionalDerivative", |c| unsafe {
            ffi::fmi3GetDirectionalDerivative(c, null(), 0, null(), 0, null(), 0, null_mut(), 0)
        }),
        ("fmi3GetAdjointDerivative", |c| unsafe {
            ffi::fmi3GetAdjointDerivative(c, null(), 0, null(), 0, null(), 0, null_mut(), 0)
        }),
        ("fmi3GetOutputDerivatives", |c| unsafe {
            ffi::fmi3GetOutputDerivatives(c, null(), 0, null(), null_mut(), 0)
        }),
        ("fmi3GetNumberOfVariableDependencies", |c| unsafe {
            let mut n = 0usize;
            ffi::fmi3GetNumberOfVariableDependencies(c, 47, &mut n)
        }),
        ("fmi3GetVariableDependencies", |c| unsafe {
            ffi::fmi3GetVariableDependencies(
                c,
                47,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
                0,
            )
        }),
    ]
}

/// Getters and setters of the types the FMU has no variable of, each on one value
/// reference: (name, call).
pub fn absent_types() -> Vec<AbsentType> {
    // SAFETY (every entry): one value reference and a one-element local buffer.
    vec![
        ("fmi3GetFloat32", |c, vr| unsafe {
            let mut v = [0f32];
            ffi::fmi3GetFloat32(c, &vr, 1, v.as_mut_ptr(), 1)
        }),
        ("fmi3SetFloat32", |c, vr| unsafe {
            ffi::fmi3SetFloat32(c, &vr, 1, [0f32].as_ptr(), 1)
        }),
        ("fmi3GetInt8", |c, vr| unsafe {
            let mut v = [0i8];
            ffi::fmi3GetInt8(c, &vr, 1, v.as_mut_ptr(), 1)
        }),
        ("fmi3SetInt8", |c, vr| unsafe {
            ffi::fmi3SetInt8(c, &vr, 1, [0i8].as_ptr(), 1)
        }),
        ("fmi3GetUInt8", |c, vr| unsafe {
            let mut v = [0u8];
            ffi::fmi3GetUInt8(c, &vr, 1, v.as_mut_ptr(), 1)
        }),
        ("fmi3SetUInt8", |c, vr| unsafe {
            ffi::fmi3SetUInt8(c, &vr, 1, [0u8].as_ptr(), 1)
        }),
        ("fmi3GetInt16", |c, vr| unsafe {
            let mut v = [0i16];
            ffi::fmi3GetInt16(c, &vr, 1, v.as_mut_ptr(), 1)
        }),
        ("fmi3SetInt16", |c, vr| unsafe {
            ffi::fmi3SetInt16(c, &vr, 1, [0i16].as_ptr(), 1)
        }),
        ("fmi3GetUInt16", |c, vr| unsafe {
            let mut v = [0u16];
            ffi::fmi3GetUInt16(c, &vr, 1, v.as_mut_ptr(), 1)
        }),
        ("fmi3SetUInt16", |c, vr| unsafe {
            ffi::fmi3SetUInt16(c, &vr, 1, [0u16].as_ptr(), 1)
        }),
        ("fmi3GetUInt32", |c, vr| unsafe {
            let mut v = [0u32];
            ffi::fmi3GetUInt32(c, &vr, 1, v.as_mut_ptr(), 1)
        }),
        ("fmi3SetUInt32", |c, vr| unsafe {
            ffi::fmi3SetUInt32(c, &vr, 1, [0u32].as_ptr(), 1)
        }),
        ("fmi3GetUInt64", |c, vr| unsafe {
            let mut v = [0u64];
            ffi::fmi3GetUInt64(c, &vr, 1, v.as_mut_ptr(), 1)
        }),
        ("fmi3SetUInt64", |c, vr| unsafe {
            ffi::fmi3SetUInt64(c, &vr, 1, [0u64].as_ptr(), 1)
        }),
        ("fmi3GetBinary", |c, vr| unsafe {
            let (mut sizes, mut v) = ([0usize], [null::<u8>()]);
            ffi::fmi3GetBinary(c, &vr, 1, sizes.as_mut_ptr(), v.as_mut_ptr(), 1)
        }),
        ("fmi3SetBinary", |c, vr| unsafe {
            let byte = 0u8;
            ffi::fmi3SetBinary(
                c,
                &vr,
                1,
                [1usize].as_ptr(),
                [&byte as *const u8].as_ptr(),
                1,
            )
        }),
    ]
}

impl Instance3<'_> {
    /// The raw handle, for the tables of calls above.
    pub fn handle(&self) -> fmi3Instance {
        self.c
    }

    /// The host it was made by (whose log has its messages).
    pub fn host(&self) -> &Harness3 {
        self._host
    }

    /// fmi3GetNumberOfContinuousStates and fmi3GetNumberOfEventIndicators.
    pub fn numbers_of_states_and_indicators(&self) -> (Status, usize, usize) {
        let (mut states, mut indicators) = (usize::MAX, usize::MAX);
        // SAFETY: a live instance and live out-pointers.
        let raw = unsafe {
            [
                ffi::fmi3GetNumberOfContinuousStates(self.c, &mut states),
                ffi::fmi3GetNumberOfEventIndicators(self.c, &mut indicators),
            ]
        };
        (status(raw[0].max(raw[1])), states, indicators)
    }

    /// Calls one entry of [`never_allowed`] or the like.
    pub fn call(&self, f: fn(fmi3Instance) -> c_int) -> Status {
        status(f(self.c))
    }

    /// Calls one entry of [`absent_types`].
    pub fn call_vr(&self, f: fn(fmi3Instance, u32) -> c_int, vr: u32) -> Status {
        status(f(self.c, vr))
    }

    /// fmi3EnterInitializationMode.
    pub fn enter_initialization_mode(
        &self,
        tolerance: Option<f64>,
        start: f64,
        stop: Option<f64>,
    ) -> Status {
        // SAFETY: a live instance.
        status(unsafe {
            ffi::fmi3EnterInitializationMode(
                self.c,
                u8::from(tolerance.is_some()),
                tolerance.unwrap_or(0.0),
                start,
                u8::from(stop.is_some()),
                stop.unwrap_or(0.0),
            )
        })
    }

    /// fmi3ExitInitializationMode.
    pub fn exit_initialization_mode(&self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { ffi::fmi3ExitInitializationMode(self.c) })
    }

    /// Enter and exit initialisation mode from 0 to `stop`.
    pub fn initialize(&self, stop: Option<f64>) {
        assert_eq!(self.enter_initialization_mode(None, 0.0, stop), Status::Ok);
        assert_eq!(self.exit_initialization_mode(), Status::Ok);
    }

    /// fmi3DoStep.
    pub fn do_step(&self, t: f64, h: f64) -> (Status, StepReport) {
        let (mut event, mut terminate, mut early, mut last) = (9u8, 9u8, 9u8, f64::NAN);
        // SAFETY: a live instance and live out-parameters.
        let raw = unsafe {
            ffi::fmi3DoStep(
                self.c,
                t,
                h,
                0,
                &mut event,
                &mut terminate,
                &mut early,
                &mut last,
            )
        };
        let status = status(raw);
        // The out-parameters are defined only when the step was made or discarded.
        let made = status <= Status::Discard;
        let flag = |b: u8| {
            assert!(
                !made || b <= 1,
                "an fmi3Boolean out-parameter must be 0 or 1, got {b}"
            );
            made && b == 1
        };
        (
            status,
            StepReport {
                event_handling_needed: flag(event),
                terminate_simulation: flag(terminate),
                early_return: flag(early),
                last_successful_time: last,
            },
        )
    }

    /// fmi3DoStep with NULL out-parameters.
    pub fn do_step_without_outputs(&self, t: f64, h: f64) -> Status {
        // SAFETY: a live instance; NULL out-pointers are what is tested.
        status(unsafe {
            ffi::fmi3DoStep(
                self.c,
                t,
                h,
                0,
                null_mut(),
                null_mut(),
                null_mut(),
                null_mut(),
            )
        })
    }

    /// fmi3Terminate.
    pub fn terminate(&self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { ffi::fmi3Terminate(self.c) })
    }

    /// fmi3Reset.
    pub fn reset(&self) -> Status {
        // SAFETY: a live instance.
        status(unsafe { ffi::fmi3Reset(self.c) })
    }

    /// fmi3GetFloat64 with both lengths given.
    pub fn get_float64_raw(&self, vrs: &[u32], n_values: usize) -> (Status, Vec<f64>) {
        let mut values = vec![0.0; n_values];
        // SAFETY: the arrays hold the lengths passed.
        let raw = unsafe {
            ffi::fmi3GetFloat64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                n_values,
            )
        };
        (status(raw), values)
    }

    /// fmi3GetFloat64.
    pub fn get_float64(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        self.get_float64_raw(vrs, vrs.len())
    }

    /// fmi3GetFloat64 with a NULL value array.
    pub fn get_float64_null(&self, vrs: &[u32]) -> Status {
        // SAFETY: NULL is what is tested; the FMU must not write.
        status(unsafe {
            ffi::fmi3GetFloat64(self.c, vrs.as_ptr(), vrs.len(), null_mut(), vrs.len())
        })
    }

    /// fmi3SetFloat64.
    pub fn set_float64(&self, vrs: &[u32], values: &[f64]) -> Status {
        assert_eq!(
            vrs.len(),
            values.len(),
            "the harness passes matching lengths"
        );
        // SAFETY: the arrays hold the lengths passed.
        status(unsafe {
            ffi::fmi3SetFloat64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3GetInt32.
    pub fn get_int32(&self, vrs: &[u32]) -> (Status, Vec<i32>) {
        let mut values = vec![0; vrs.len()];
        // SAFETY: the arrays hold the lengths passed.
        let raw = unsafe {
            ffi::fmi3GetInt32(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                vrs.len(),
            )
        };
        (status(raw), values)
    }

    /// fmi3SetInt32.
    pub fn set_int32(&self, vrs: &[u32], values: &[i32]) -> Status {
        assert_eq!(
            vrs.len(),
            values.len(),
            "the harness passes matching lengths"
        );
        // SAFETY: the arrays hold the lengths passed.
        status(unsafe {
            ffi::fmi3SetInt32(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3GetInt64 (Enumerations).
    pub fn get_int64(&self, vrs: &[u32]) -> (Status, Vec<i64>) {
        let mut values = vec![0; vrs.len()];
        // SAFETY: the arrays hold the lengths passed.
        let raw = unsafe {
            ffi::fmi3GetInt64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                vrs.len(),
            )
        };
        (status(raw), values)
    }

    /// fmi3SetInt64 (Enumerations).
    pub fn set_int64(&self, vrs: &[u32], values: &[i64]) -> Status {
        assert_eq!(
            vrs.len(),
            values.len(),
            "the harness passes matching lengths"
        );
        // SAFETY: the arrays hold the lengths passed.
        status(unsafe {
            ffi::fmi3SetInt64(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3GetBoolean.
    pub fn get_boolean(&self, vrs: &[u32]) -> (Status, Vec<bool>) {
        let mut values = vec![7u8; vrs.len()];
        // SAFETY: the arrays hold the lengths passed.
        let raw = unsafe {
            ffi::fmi3GetBoolean(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_mut_ptr(),
                vrs.len(),
            )
        };
        let status = status(raw);
        if status == Status::Ok {
            assert!(values.iter().all(|b| *b <= 1), "fmi3Booleans are 0 or 1");
        }
        (status, values.iter().map(|b| *b == 1).collect())
    }

    /// fmi3SetBoolean, from raw bytes (any non-zero is true).
    pub fn set_boolean(&self, vrs: &[u32], values: &[u8]) -> Status {
        assert_eq!(
            vrs.len(),
            values.len(),
            "the harness passes matching lengths"
        );
        // SAFETY: the arrays hold the lengths passed.
        status(unsafe {
            ffi::fmi3SetBoolean(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                values.as_ptr(),
                values.len(),
            )
        })
    }

    /// fmi3SetString with `texts`, one per value reference.
    pub fn set_texts(&self, vrs: &[u32], texts: &[&str]) -> Status {
        assert_eq!(
            vrs.len(),
            texts.len(),
            "the harness passes matching lengths"
        );
        let owned: Vec<CString> = texts
            .iter()
            .map(|t| CString::new(*t).expect("no NUL in a text"))
            .collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: the arrays hold the lengths passed; the strings outlive the call.
        status(unsafe {
            ffi::fmi3SetString(
                self.c,
                vrs.as_ptr(),
                vrs.len(),
                pointers.as_ptr(),
                pointers.len(),
            )
        })
    }

    /// fmi3GetString, each string copied out (empty where the call failed).
    pub fn get_texts(&self, vrs: &[u32]) -> (Status, Vec<String>) {
        let mut out = vec![null::<c_char>(); vrs.len()];
        // SAFETY: the arrays hold the lengths passed.
        let s = status(unsafe {
            ffi::fmi3GetString(self.c, vrs.as_ptr(), vrs.len(), out.as_mut_ptr(), out.len())
        });
        (s, crate::host::texts_of(s, &out))
    }

    crate::fmu_states::fmu_state_methods!();

    /// fmi3SetDebugLogging.
    pub fn set_debug_logging(&self, on: bool, categories: &[&str]) -> Status {
        let owned: Vec<CString> = categories
            .iter()
            .map(|c| CString::new(*c).expect("no NUL"))
            .collect();
        let pointers: Vec<*const c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: the array holds its length's live strings.
        status(unsafe {
            ffi::fmi3SetDebugLogging(self.c, u8::from(on), pointers.len(), pointers.as_ptr())
        })
    }
}

impl Drop for Instance3<'_> {
    fn drop(&mut self) {
        // SAFETY: freed once, here.
        unsafe { ffi::fmi3FreeInstance(self.c) }
    }
}

/// fmi3GetVersion.
pub fn version() -> String {
    // SAFETY: a static NUL-terminated string.
    unsafe { CStr::from_ptr(ffi::fmi3GetVersion()) }
        .to_string_lossy()
        .into_owned()
}

/// Every fmi3 function that takes an instance, called with NULL: their statuses.
pub fn null_instance_statuses() -> Vec<(&'static str, Status)> {
    let mut out: Vec<(&'static str, Status)> = never_allowed()
        .into_iter()
        .map(|(name, f)| (name, status(f(null_mut()))))
        .collect();
    let c = null_mut();
    let (mut e, mut t, mut r, mut l) = (0u8, 0u8, 0u8, 0.0);
    // SAFETY: a NULL instance is what is tested; the FMU must touch nothing.
    unsafe {
        out.push((
            "fmi3DoStep",
            status(ffi::fmi3DoStep(
                c, 0.0, 0.01, 0, &mut e, &mut t, &mut r, &mut l,
            )),
        ));
        out.push(("fmi3Reset", status(ffi::fmi3Reset(c))));
        out.push(("fmi3Terminate", status(ffi::fmi3Terminate(c))));
        out.push((
            "fmi3ExitInitializationMode",
            status(ffi::fmi3ExitInitializationMode(c)),
        ));
        out.push((
            "fmi3EnterInitializationMode",
            status(ffi::fmi3EnterInitializationMode(c, 0, 0.0, 0.0, 0, 0.0)),
        ));
        out.push((
            "fmi3GetFloat64",
            status(ffi::fmi3GetFloat64(c, null(), 0, null_mut(), 0)),
        ));
        out.push((
            "fmi3SetFloat64",
            status(ffi::fmi3SetFloat64(c, null(), 0, null(), 0)),
        ));
        ffi::fmi3FreeInstance(c);
    }
    out
}
