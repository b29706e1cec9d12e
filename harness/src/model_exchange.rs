//! Model Exchange from the host side, one copy for both FMI versions: the versions' ME
//! functions have the same arguments (but for the Boolean width and the event report), so a
//! table of C function pointers per version ([`FMI2`], [`FMI3`]) drives one handle, [`Me`].
//! [`Host`] is what both versions' instances share, so one test body serves both.
#![allow(unsafe_code)]

use std::ffi::{c_int, c_void};
use std::ptr::null_mut;

use wmr_tracking::core::status::Status;
use wmr_tracking::fmi2::ffi as fmi2;
use wmr_tracking::fmi3::ffi as fmi3;

/// What an event update reports (fmi2EventInfo, fmi3UpdateDiscreteStates' out-arguments).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Event {
    /// newDiscreteStatesNeeded / discreteStatesNeedUpdate.
    pub discrete_states_need_update: bool,
    /// terminateSimulation.
    pub terminate_simulation: bool,
    /// nominalsOfContinuousStatesChanged.
    pub nominals_changed: bool,
    /// valuesOfContinuousStatesChanged.
    pub values_changed: bool,
    /// nextEventTime, where nextEventTimeDefined.
    pub next_event_time: Option<f64>,
}

type Instance = *mut c_void;

/// One version's Model Exchange functions.
pub struct Functions {
    /// The C names' prefix ("fmi2", "fmi3"), for messages.
    pub prefix: &'static str,
    set_time: unsafe extern "C" fn(Instance, f64) -> c_int,
    set_states: unsafe extern "C" fn(Instance, *const f64, usize) -> c_int,
    get_states: unsafe extern "C" fn(Instance, *mut f64, usize) -> c_int,
    get_derivatives: unsafe extern "C" fn(Instance, *mut f64, usize) -> c_int,
    get_nominals: unsafe extern "C" fn(Instance, *mut f64, usize) -> c_int,
    get_event_indicators: unsafe extern "C" fn(Instance, *mut f64, usize) -> c_int,
    enter_event_mode: unsafe extern "C" fn(Instance) -> c_int,
    enter_continuous_time_mode: unsafe extern "C" fn(Instance) -> c_int,
    completed_integrator_step: unsafe fn(Instance) -> (c_int, bool, bool),
    update: unsafe fn(Instance) -> (c_int, Event),
    directional: Derivative,
    /// FMI 3.0 only.
    adjoint: Option<Derivative>,
}

/// fmi3GetDirectionalDerivative and fmi3GetAdjointDerivative (the same arguments).
type Derivative3 = unsafe extern "C" fn(
    Instance,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    usize,
    *mut f64,
    usize,
) -> c_int;

/// fmi2GetDirectionalDerivative.
type Derivative2 = unsafe extern "C" fn(
    Instance,
    *const u32,
    usize,
    *const u32,
    usize,
    *const f64,
    *mut f64,
) -> c_int;

/// A version's directional (or adjoint) derivative function.
#[derive(Clone, Copy)]
enum Derivative {
    Fmi2(Derivative2),
    Fmi3(Derivative3),
}

impl Derivative {
    /// Calls it with the arrays' lengths (FMI 2.0 has the seed's and the result's implied).
    #[rustfmt::skip]
    unsafe fn call(self, c: Instance, u: &[u32], k: &[u32], seed: &[f64], out: &mut [f64]) -> c_int {
        // SAFETY: each array holds the length passed with it.
        unsafe {
            match self {
                Self::Fmi2(f) => f(c, u.as_ptr(), u.len(), k.as_ptr(), k.len(), seed.as_ptr(), out.as_mut_ptr()),
                Self::Fmi3(f) => f(c, u.as_ptr(), u.len(), k.as_ptr(), k.len(), seed.as_ptr(), seed.len(), out.as_mut_ptr(), out.len()),
            }
        }
    }
}

unsafe fn completed2(c: Instance) -> (c_int, bool, bool) {
    let (mut event, mut terminate) = (7, 7);
    // SAFETY: a live instance and live out-arguments.
    let raw = unsafe { fmi2::fmi2CompletedIntegratorStep(c, 1, &mut event, &mut terminate) };
    (raw, event == 1, terminate == 1)
}

unsafe fn completed3(c: Instance) -> (c_int, bool, bool) {
    let (mut event, mut terminate) = (7, 7);
    // SAFETY: a live instance and live out-arguments.
    let raw = unsafe { fmi3::fmi3CompletedIntegratorStep(c, 1, &mut event, &mut terminate) };
    (raw, event == 1, terminate == 1)
}

unsafe fn update2(c: Instance) -> (c_int, Event) {
    let mut info = fmi2::fmi2EventInfo {
        newDiscreteStatesNeeded: 7,
        terminateSimulation: 7,
        nominalsOfContinuousStatesChanged: 7,
        valuesOfContinuousStatesChanged: 7,
        nextEventTimeDefined: 7,
        nextEventTime: f64::NAN,
    };
    // SAFETY: a live instance and a live out-struct.
    let raw = unsafe { fmi2::fmi2NewDiscreteStates(c, &mut info) };
    let event = Event {
        discrete_states_need_update: info.newDiscreteStatesNeeded == 1,
        terminate_simulation: info.terminateSimulation == 1,
        nominals_changed: info.nominalsOfContinuousStatesChanged == 1,
        values_changed: info.valuesOfContinuousStatesChanged == 1,
        next_event_time: (info.nextEventTimeDefined == 1).then_some(info.nextEventTime),
    };
    (raw, event)
}

unsafe fn update3(c: Instance) -> (c_int, Event) {
    let (mut update, mut terminate, mut nominals, mut values, mut defined) = (7, 7, 7, 7, 7);
    let mut next = f64::NAN;
    // SAFETY: a live instance and live out-arguments.
    let raw = unsafe {
        fmi3::fmi3UpdateDiscreteStates(
            c,
            &mut update,
            &mut terminate,
            &mut nominals,
            &mut values,
            &mut defined,
            &mut next,
        )
    };
    let event = Event {
        discrete_states_need_update: update == 1,
        terminate_simulation: terminate == 1,
        nominals_changed: nominals == 1,
        values_changed: values == 1,
        next_event_time: (defined == 1).then_some(next),
    };
    (raw, event)
}

/// FMI 2.0's Model Exchange functions.
pub static FMI2: Functions = Functions {
    prefix: "fmi2",
    set_time: fmi2::fmi2SetTime,
    set_states: fmi2::fmi2SetContinuousStates,
    get_states: fmi2::fmi2GetContinuousStates,
    get_derivatives: fmi2::fmi2GetDerivatives,
    get_nominals: fmi2::fmi2GetNominalsOfContinuousStates,
    get_event_indicators: fmi2::fmi2GetEventIndicators,
    enter_event_mode: fmi2::fmi2EnterEventMode,
    enter_continuous_time_mode: fmi2::fmi2EnterContinuousTimeMode,
    completed_integrator_step: completed2,
    update: update2,
    directional: Derivative::Fmi2(fmi2::fmi2GetDirectionalDerivative),
    adjoint: None,
};

/// FMI 3.0's Model Exchange functions.
pub static FMI3: Functions = Functions {
    prefix: "fmi3",
    set_time: fmi3::fmi3SetTime,
    set_states: fmi3::fmi3SetContinuousStates,
    get_states: fmi3::fmi3GetContinuousStates,
    get_derivatives: fmi3::fmi3GetContinuousStateDerivatives,
    get_nominals: fmi3::fmi3GetNominalsOfContinuousStates,
    get_event_indicators: fmi3::fmi3GetEventIndicators,
    enter_event_mode: fmi3::fmi3EnterEventMode,
    enter_continuous_time_mode: fmi3::fmi3EnterContinuousTimeMode,
    completed_integrator_step: completed3,
    update: update3,
    directional: Derivative::Fmi3(fmi3::fmi3GetDirectionalDerivative),
    adjoint: Some(Derivative::Fmi3(fmi3::fmi3GetAdjointDerivative)),
};

/// The Model Exchange calls on one live instance.
pub struct Me<'i> {
    c: Instance,
    functions: &'static Functions,
    status: fn(c_int) -> Status,
    _instance: std::marker::PhantomData<&'i ()>,
}

// SAFETY (every method): `self.c` is live while the instance it was taken from is, which
// `'i` borrows; every array passed holds the length passed with it.
impl<'i> Me<'i> {
    /// The calls of `functions` on `c`, whose statuses `status` reads.
    pub(crate) fn new(
        c: Instance,
        functions: &'static Functions,
        status: fn(c_int) -> Status,
    ) -> Self {
        Self {
            c,
            functions,
            status,
            _instance: std::marker::PhantomData,
        }
    }

    /// The calls of `version` on the raw instance `c`, for hosts that hold raw pointers (the
    /// fuzzer).
    ///
    /// # Safety
    /// `c` must be NULL or a live instance made through `version` for as long as the handle
    /// is used.
    pub unsafe fn of(c: *mut c_void, version: wmr_tracking::core::FmiVersion) -> Me<'static> {
        let functions = match version {
            wmr_tracking::core::FmiVersion::Fmi2 => &FMI2,
            wmr_tracking::core::FmiVersion::Fmi3 => &FMI3,
        };
        Me::new(c, functions, |raw| match raw {
            0..=4 => crate::host::status(raw),
            other => panic!("the FMU returned {other}, which is not a status of this call"),
        })
    }

    /// Which version's functions these are.
    pub fn functions(&self) -> &'static Functions {
        self.functions
    }

    /// SetTime.
    pub fn set_time(&self, t: f64) -> Status {
        (self.status)(unsafe { (self.functions.set_time)(self.c, t) })
    }

    /// SetContinuousStates.
    pub fn set_states(&self, x: &[f64]) -> Status {
        (self.status)(unsafe { (self.functions.set_states)(self.c, x.as_ptr(), x.len()) })
    }

    /// SetContinuousStates with a NULL array of length `n`.
    pub fn set_states_null(&self, n: usize) -> Status {
        (self.status)(unsafe { (self.functions.set_states)(self.c, std::ptr::null(), n) })
    }

    fn read(
        &self,
        f: unsafe extern "C" fn(Instance, *mut f64, usize) -> c_int,
        n: usize,
    ) -> (Status, Vec<f64>) {
        let mut values = vec![f64::NAN; n];
        let raw = unsafe { f(self.c, values.as_mut_ptr(), n) };
        ((self.status)(raw), values)
    }

    /// GetContinuousStates of `n` states.
    pub fn states(&self, n: usize) -> (Status, Vec<f64>) {
        self.read(self.functions.get_states, n)
    }

    /// GetDerivatives (fmi3GetContinuousStateDerivatives) of `n` states.
    pub fn derivatives(&self, n: usize) -> (Status, Vec<f64>) {
        self.read(self.functions.get_derivatives, n)
    }

    /// GetDerivatives with a NULL array of length `n`.
    pub fn derivatives_null(&self, n: usize) -> Status {
        (self.status)(unsafe { (self.functions.get_derivatives)(self.c, null_mut(), n) })
    }

    /// GetNominalsOfContinuousStates of `n` states.
    pub fn nominals(&self, n: usize) -> (Status, Vec<f64>) {
        self.read(self.functions.get_nominals, n)
    }

    /// GetEventIndicators of `n` indicators.
    pub fn event_indicators(&self, n: usize) -> Status {
        self.read(self.functions.get_event_indicators, n).0
    }

    /// EnterEventMode.
    pub fn enter_event_mode(&self) -> Status {
        (self.status)(unsafe { (self.functions.enter_event_mode)(self.c) })
    }

    /// EnterContinuousTimeMode.
    pub fn enter_continuous_time_mode(&self) -> Status {
        (self.status)(unsafe { (self.functions.enter_continuous_time_mode)(self.c) })
    }

    /// CompletedIntegratorStep: the status, enterEventMode and terminateSimulation.
    pub fn completed_integrator_step(&self) -> (Status, bool, bool) {
        let (raw, event, terminate) = unsafe { (self.functions.completed_integrator_step)(self.c) };
        ((self.status)(raw), event, terminate)
    }

    /// GetDirectionalDerivative: `J · seed`, one value per unknown.
    pub fn directional(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> (Status, Vec<f64>) {
        let mut out = vec![f64::NAN; unknowns.len()];
        let raw = unsafe {
            self.functions
                .directional
                .call(self.c, unknowns, knowns, seed, &mut out)
        };
        ((self.status)(raw), out)
    }

    /// fmi3GetAdjointDerivative: `seedᵀ · J`, one value per known; `None` in FMI 2.0.
    pub fn adjoint(
        &self,
        unknowns: &[u32],
        knowns: &[u32],
        seed: &[f64],
    ) -> Option<(Status, Vec<f64>)> {
        let adjoint = self.functions.adjoint?;
        let mut out = vec![f64::NAN; knowns.len()];
        let raw = unsafe { adjoint.call(self.c, unknowns, knowns, seed, &mut out) };
        Some(((self.status)(raw), out))
    }

    /// fmi2NewDiscreteStates / fmi3UpdateDiscreteStates.
    pub fn update_discrete_states(&self) -> (Status, Event) {
        let (raw, event) = unsafe { (self.functions.update)(self.c) };
        ((self.status)(raw), event)
    }
}

/// What both versions' instances do alike, for test bodies written once.
pub trait Host {
    /// The FMU state handle.
    type State: Copy;
    /// Enter Initialization Mode at t = 0 (FMI 2.0: after fmi2SetupExperiment).
    fn enter_initialization(&self, stop: Option<f64>) -> Status;
    /// Exit Initialization Mode.
    fn exit_initialization(&self) -> Status;
    /// Terminate.
    fn terminate(&self) -> Status;
    /// Reset.
    fn reset(&self) -> Status;
    /// Get Real / Float64 values.
    fn reals(&self, vrs: &[u32]) -> (Status, Vec<f64>);
    /// Set Real / Float64 values.
    fn set_reals_of(&self, vrs: &[u32], values: &[f64]) -> Status;
    /// DoStep.
    fn step(&self, t: f64, h: f64) -> Status;
    /// Get the FMU state into a new handle.
    fn save(&self) -> (Status, Option<Self::State>);
    /// Set the FMU state.
    fn restore(&self, state: Self::State) -> Status;
    /// Serialise an FMU state.
    fn serialized(&self, state: Self::State) -> (Status, Vec<u8>);
    /// Deserialise bytes into a new FMU state.
    fn deserialized(&self, bytes: &[u8]) -> (Status, Option<Self::State>);
    /// The Model Exchange calls.
    fn me(&self) -> Me<'_>;
    /// Whether some message of the instance's host contains every one of `parts`.
    fn logged(&self, parts: &[&str]) -> bool;
}

/// The [`Host`] methods both versions' instances have under the same names.
macro_rules! same_in_both_versions {
    () => {
        fn save(&self) -> (Status, Option<Self::State>) {
            self.get_state(None)
        }
        fn restore(&self, state: Self::State) -> Status {
            self.set_state(state)
        }
        fn serialized(&self, state: Self::State) -> (Status, Vec<u8>) {
            self.serialize(state)
        }
        fn deserialized(&self, bytes: &[u8]) -> (Status, Option<Self::State>) {
            self.deserialize(bytes)
        }
        fn logged(&self, parts: &[&str]) -> bool {
            self.host().logged(parts)
        }
    };
}

impl Host for crate::host::Instance<'_> {
    type State = crate::host::State;
    fn enter_initialization(&self, stop: Option<f64>) -> Status {
        match self.setup_experiment(0.0, stop) {
            Status::Ok => self.enter_initialization_mode(),
            refused => refused,
        }
    }
    fn exit_initialization(&self) -> Status {
        self.exit_initialization_mode()
    }
    fn terminate(&self) -> Status {
        crate::host::Instance::terminate(self)
    }
    fn reset(&self) -> Status {
        crate::host::Instance::reset(self)
    }
    fn reals(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        self.get_reals(vrs)
    }
    fn set_reals_of(&self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_reals(vrs, values)
    }
    fn step(&self, t: f64, h: f64) -> Status {
        self.do_step(t, h)
    }
    same_in_both_versions!();
    fn me(&self) -> Me<'_> {
        Me::new(self.component(), &FMI2, crate::host::status)
    }
}

impl Host for crate::host3::Instance3<'_> {
    type State = crate::host3::State3;
    fn enter_initialization(&self, stop: Option<f64>) -> Status {
        self.enter_initialization_mode(None, 0.0, stop)
    }
    fn exit_initialization(&self) -> Status {
        self.exit_initialization_mode()
    }
    fn terminate(&self) -> Status {
        crate::host3::Instance3::terminate(self)
    }
    fn reset(&self) -> Status {
        crate::host3::Instance3::reset(self)
    }
    fn reals(&self, vrs: &[u32]) -> (Status, Vec<f64>) {
        self.get_float64(vrs)
    }
    fn set_reals_of(&self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_float64(vrs, values)
    }
    fn step(&self, t: f64, h: f64) -> Status {
        self.do_step(t, h).0
    }
    same_in_both_versions!();
    fn me(&self) -> Me<'_> {
        Me::new(self.handle(), &FMI3, crate::host::status)
    }
}
