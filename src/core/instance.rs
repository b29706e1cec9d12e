//! A safe instance of either FMI version and either interface: every exported function
//! delegates here, through [`Instance::call`], which checks the function's interface and the
//! call-sequence table first and logs every failure. The version only picks the rules, the C
//! names in messages and the token; the interface, which functions apply (Model Exchange's
//! own are in `core::model_exchange`).
#![forbid(unsafe_code)]

use std::collections::HashMap;
use std::ffi::CString;

use serde::{Deserialize, Serialize};

use super::access::{self, Inputs, Texts};
use super::logging::{CategoryFilter, LogSink, CATEGORIES};
use super::run::Run;
use super::snapshot;
use super::state_machine::{Function, MachineState};
use super::status::{discard, error, Failure, FmiResult, Status};
use super::{FmiVersion, Interface};
use crate::model::maths;
use crate::model::params::Params;
use crate::model::table::MAX_TABLE_BYTES;
use crate::variables::{declared, Causality, Fmu, Kind, Value, Variable, ENUM_TYPES, TIME_VR};

/// Largest relative-band buffer reserved up front (samples): a longer run grows it instead of
/// reserving memory it may never use.
const MAX_RESERVED_SAMPLES: f64 = 1e5;

/// Everything an FMU state captures (fmi2GetFMUstate) and serialises.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ModelState {
    pub(crate) machine: MachineState,
    pub(crate) params: Params,
    pub(crate) texts: Texts,
    pub(crate) inputs: Inputs,
    pub(crate) start_time: f64,
    pub(crate) stop_time: Option<f64>,
    pub(crate) communication_time: f64,
    pub(crate) simulation: Option<Run>,
    pub(crate) last_successful_time: f64,
    pub(crate) terminated: bool,
}

impl ModelState {
    fn new(fmu: Fmu) -> Self {
        let params = Params::default();
        let inputs = access::start_inputs(fmu);
        Self {
            machine: MachineState::Instantiated,
            params,
            texts: Texts::default(),
            inputs,
            start_time: 0.0,
            stop_time: None,
            communication_time: 0.0,
            simulation: None,
            last_successful_time: 0.0,
            terminated: false,
        }
    }
}

/// One FMU instance.
pub struct Instance {
    fmu: Fmu,
    version: FmiVersion,
    interface: Interface,
    name: String,
    sink: Box<dyn LogSink>,
    filter: CategoryFilter,
    pub(super) model: ModelState,
    snapshots: HashMap<usize, Box<ModelState>>,
    /// The strings the last fmi2GetString returned: they live until the next one.
    returned_texts: Vec<CString>,
}

/// `fmi2StatusKind`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusKind {
    /// fmi2DoStepStatus.
    DoStep,
    /// fmi2PendingStatus.
    Pending,
    /// fmi2LastSuccessfulTime.
    LastSuccessfulTime,
    /// fmi2Terminated.
    Terminated,
    /// Any other value.
    Unknown(i32),
}

impl StatusKind {
    /// From the C enum value.
    pub fn from_raw(value: i32) -> Self {
        match value {
            0 => Self::DoStep,
            1 => Self::Pending,
            2 => Self::LastSuccessfulTime,
            3 => Self::Terminated,
            other => Self::Unknown(other),
        }
    }

    /// The C enumerator's name, for messages ("fmi2StatusKind" for a value that is none).
    pub fn name(self) -> &'static str {
        match self {
            Self::DoStep => "fmi2DoStepStatus",
            Self::Pending => "fmi2PendingStatus",
            Self::LastSuccessfulTime => "fmi2LastSuccessfulTime",
            Self::Terminated => "fmi2Terminated",
            Self::Unknown(_) => "fmi2StatusKind",
        }
    }
}

fn describe(v: &Variable) -> String {
    format!("value reference {} ({})", v.value_reference(), v.name)
}

/// The variable `vr` as `fmu` declares it.
fn lookup(fmu: Fmu, vr: u32) -> FmiResult<&'static Variable> {
    match declared(fmu, vr) {
        Some(v) => Ok(v),
        None => error(format!(
            "value reference {vr} is not a variable of this FMU ({})",
            fmu.model_identifier()
        )),
    }
}

/// The type's name with its article, in `version`'s terms.
fn kind_name(kind: &Kind, version: FmiVersion) -> &'static str {
    match (kind, version) {
        (Kind::Real { .. }, FmiVersion::Fmi2) => "a Real",
        (Kind::Real { .. }, FmiVersion::Fmi3) => "a Float64",
        (Kind::Integer { .. }, FmiVersion::Fmi2) => "an Integer",
        (Kind::Integer { .. }, FmiVersion::Fmi3) => "an Int32",
        (Kind::Boolean { .. }, _) => "a Boolean",
        (Kind::Enumeration { .. }, _) => "an Enumeration",
        (Kind::String { .. }, _) => "a String",
    }
}

/// What `function` accesses, with its article ("a Float32" for fmi3GetFloat32).
fn accessed_type(function: Function, version: FmiVersion) -> String {
    let real = Kind::Real {
        start: None,
        unit: None,
        min: None,
        max: None,
    };
    match function {
        Function::GetReal | Function::SetReal => kind_name(&real, version).to_owned(),
        Function::GetInteger | Function::SetInteger => format!(
            "{} or Enumeration",
            kind_name(&Kind::Integer { start: None }, version)
        ),
        Function::GetBoolean | Function::SetBoolean => "a Boolean".to_owned(),
        Function::GetInt64 | Function::SetInt64 => "an Int64 or Enumeration".to_owned(),
        Function::GetOther(name) | Function::SetOther(name) => {
            let ty = name.get(7..).unwrap_or(name);
            let article = if ty.starts_with('I') { "an" } else { "a" };
            format!("{article} {ty}")
        }
        _ => "a String".to_owned(),
    }
}

/// A status this FMU cannot give through the function asked: fmi2Discard, which in
/// Co-Simulation means "the slave cannot provide it", and the instance stays usable. A value
/// that is no fmi2StatusKind at all is bad input, an fmi2Error.
fn unavailable<T>(kind: StatusKind) -> FmiResult<T> {
    match kind {
        StatusKind::Unknown(raw) => error(format!(
            "s = {raw} is not an fmi2StatusKind (0 fmi2DoStepStatus, 1 fmi2PendingStatus, \
             2 fmi2LastSuccessfulTime, 3 fmi2Terminated)"
        )),
        StatusKind::DoStep | StatusKind::Pending => discard(format!(
            "{} is not available: no asynchronous fmi2DoStep is pending, this FMU always \
             steps synchronously",
            kind.name()
        )),
        _ => discard(format!(
            "{} is not available from this function; this FMU gives fmi2LastSuccessfulTime \
             through fmi2GetRealStatus and fmi2Terminated through fmi2GetBooleanStatus",
            kind.name()
        )),
    }
}

impl Instance {
    /// A new instance of `fmu` in state Instantiated with every start value.
    pub fn new(fmu: Fmu, name: &str, sink: Box<dyn LogSink>, logging_on: bool) -> Self {
        Self::new_in(FmiVersion::Fmi2, fmu, name, sink, logging_on)
    }

    /// A new Co-Simulation instance of `fmu` made through `version`'s API.
    pub fn new_in(
        version: FmiVersion,
        fmu: Fmu,
        name: &str,
        sink: Box<dyn LogSink>,
        logging_on: bool,
    ) -> Self {
        Self::new_for(
            version,
            Interface::CoSimulation,
            fmu,
            name,
            sink,
            logging_on,
        )
    }

    /// A new instance of `fmu` for `interface`, made through `version`'s API; the caller
    /// has checked that `fmu` has that interface ([`Fmu::has_model_exchange`]).
    pub fn new_for(
        version: FmiVersion,
        interface: Interface,
        fmu: Fmu,
        name: &str,
        sink: Box<dyn LogSink>,
        logging_on: bool,
    ) -> Self {
        debug_assert!(interface == Interface::CoSimulation || fmu.has_model_exchange());
        // The lookup table is built now (once a process), so no getter or setter allocates.
        let _ = declared(fmu, 0);
        Self {
            fmu,
            version,
            interface,
            name: name.to_owned(),
            sink,
            filter: CategoryFilter::new(logging_on),
            model: ModelState::new(fmu),
            snapshots: HashMap::new(),
            returned_texts: Vec::new(),
        }
    }

    /// The FMU this instance is one of.
    pub fn fmu(&self) -> Fmu {
        self.fmu
    }

    /// The FMI version the instance was made through.
    pub fn version(&self) -> FmiVersion {
        self.version
    }

    /// The interface the instance was made for.
    pub fn interface(&self) -> Interface {
        self.interface
    }

    /// The token the instance's description carries (FMI 2.0's GUID, FMI 3.0's
    /// instantiationToken): it marks the instance's serialised states.
    pub fn token(&self) -> &'static str {
        crate::token(self.fmu, self.version)
    }

    /// The instance name given to fmi2Instantiate.
    pub fn name(&self) -> &str {
        &self.name
    }

    /// The current state of the call-sequence machine.
    pub fn machine_state(&self) -> MachineState {
        self.model.machine
    }

    /// Logs `message` if its category is on.
    pub fn log(&self, status: Status, category: &str, message: &str) {
        if self.filter.enabled(category) {
            self.sink.log(&self.name, status, category, message);
        }
    }

    /// Runs `body` as `function`: rejects it if the current state forbids it, logs any
    /// failure, and moves to Error or Fatal on those statuses.
    pub fn call<T>(
        &mut self,
        function: Function,
        body: impl FnOnce(&mut Self) -> FmiResult<T>,
    ) -> Result<T, Status> {
        let version = self.version;
        // The name is looked up only for a message: most calls make none.
        let name = || function.name_in(version);
        if self.filter.calls_enabled() {
            self.sink.log(&self.name, Status::Ok, "logCalls", name());
        }
        let state = self.model.machine;
        let result = if let Some(other) = function
            .interface()
            .filter(|interface| *interface != self.interface)
        {
            let why = if other == Interface::CoSimulation || self.fmu.has_model_exchange() {
                format!("this instance is {}", self.interface.name())
            } else {
                format!(
                    "{} supports Co-Simulation only",
                    self.fmu.model_identifier()
                )
            };
            error(format!(
                "{} is not available: it is a {} function; {why}",
                name(),
                other.name()
            ))
        } else if function.allowed_in_version(version, state) {
            body(self)
        } else if function.allowed_states_in(version) == 0 {
            error(format!(
                "{} is not available: {}",
                name(),
                function.never_allowed_because()
            ))
        } else {
            error(format!(
                "{} is not allowed in state {}",
                name(),
                state.name_in(version)
            ))
        };
        result.map_err(|Failure { status, message }| {
            self.log(status, status.category(), &format!("{}: {message}", name()));
            match status {
                // Fatal is final: a forbidden call there must not downgrade it to Error,
                // from which fmi2Reset would revive the instance.
                Status::Error if self.model.machine != MachineState::Fatal => {
                    self.model.machine = MachineState::Error
                }
                Status::Fatal => self.model.machine = MachineState::Fatal,
                _ => {}
            }
            status
        })
    }

    /// Moves to Fatal after a panic was caught at the boundary.
    pub fn fail_fatally(&mut self, function: Function, what: &str) {
        self.model.machine = MachineState::Fatal;
        self.log(
            Status::Fatal,
            "logStatusFatal",
            &format!(
                "{}: internal error, the instance is unusable: {what}",
                function.name_in(self.version)
            ),
        );
    }

    /// fmi2SetDebugLogging.
    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> FmiResult {
        if categories.is_empty() {
            self.filter.set_all(on);
            return Ok(());
        }
        if let Some(unknown) = categories.iter().find(|c| !CATEGORIES.contains(c)) {
            return error(format!(
                "log category '{unknown}' is not declared; the categories are {}",
                CATEGORIES.join(", ")
            ));
        }
        for category in categories {
            self.filter.set(category, on);
        }
        Ok(())
    }

    /// fmi2SetupExperiment (the tolerance is not used: the step is fixed).
    pub fn setup_experiment(&mut self, start: f64, stop: Option<f64>) -> FmiResult {
        if !start.is_finite() {
            return error(format!("startTime = {start} must be finite"));
        }
        if let Some(stop) = stop {
            if !stop.is_finite() || stop < start {
                return error(format!(
                    "stopTime = {stop} must be finite and not before startTime = {start}"
                ));
            }
        }
        self.model.start_time = start;
        self.model.stop_time = stop;
        self.model.communication_time = start;
        self.model.simulation = None;
        Ok(())
    }

    /// fmi2EnterInitializationMode.
    pub fn enter_initialization_mode(&mut self) -> FmiResult {
        self.model.machine = MachineState::InitializationMode;
        self.log(Status::Ok, "logEvents", "entered initialization mode");
        Ok(())
    }

    /// fmi2ExitInitializationMode: validates every parameter and computes the first sample.
    pub fn exit_initialization_mode(&mut self) -> FmiResult {
        // Built afresh, so a preview restored from an FMU state cannot carry over.
        self.model.simulation = None;
        self.simulation()?;
        self.model.communication_time = self.model.start_time;
        self.model.last_successful_time = self.model.start_time;
        self.model.machine = match self.interface {
            Interface::CoSimulation => MachineState::StepComplete,
            Interface::ModelExchange => MachineState::EventMode,
        };
        self.log(Status::Ok, "logEvents", "initialized");
        Ok(())
    }

    /// fmi2Terminate.
    pub fn terminate(&mut self) -> FmiResult {
        self.model.machine = MachineState::Terminated;
        self.log(Status::Ok, "logEvents", "terminated");
        Ok(())
    }

    /// fmi2Reset: every start value again, state Instantiated; FMU states stay valid.
    pub fn reset(&mut self) -> FmiResult {
        self.model = ModelState::new(self.fmu);
        self.log(Status::Ok, "logEvents", "reset");
        Ok(())
    }

    /// The run, built from the current parameters if initialisation has not fixed it yet.
    // Inlined, the build out of line: every getter of an output asks for the run.
    #[inline]
    pub(super) fn simulation(&mut self) -> FmiResult<&mut Run> {
        if self.model.simulation.is_none() {
            self.build_simulation()?;
        }
        Ok(self.model.simulation.as_mut().expect("just built"))
    }

    /// Builds the run from the current parameters.
    #[cold]
    #[inline(never)]
    fn build_simulation(&mut self) -> FmiResult {
        let (fmu, interface) = (self.fmu, self.interface);
        let m = &mut self.model;
        let capacity = m
            .stop_time
            .map_or(0.0, |stop| {
                maths::ceil((stop - m.start_time) / m.params.step_size) + 1.0
            })
            .clamp(0.0, MAX_RESERVED_SAMPLES) as usize;
        let simulation = Run::new(
            fmu,
            m.params,
            &m.texts,
            (m.start_time, m.stop_time),
            &m.inputs,
            capacity,
        )
        .map_err(|message| Failure {
            status: Status::Error,
            message,
        })?;
        m.simulation = Some(match interface {
            Interface::CoSimulation => simulation,
            Interface::ModelExchange => simulation.for_model_exchange(),
        });
        Ok(())
    }

    /// The value of `v` now.
    #[inline]
    fn value(&mut self, v: &Variable) -> FmiResult<Value> {
        let value = match v.causality {
            Causality::Parameter => self.model.params.slot(v.var).map(|slot| slot.get()),
            Causality::Input => access::input(&mut self.model.inputs, v.var).map(|slot| slot.get()),
            Causality::Output | Causality::Local => self.simulation()?.output(v.var),
        };
        Ok(value.expect("every declared variable has a place"))
    }

    /// fmi2GetReal.
    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> FmiResult {
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            if *vr == TIME_VR && self.version == FmiVersion::Fmi3 {
                *value = self.model.communication_time;
                continue;
            }
            let v = lookup(self.fmu, *vr)?;
            if !matches!(v.kind, Kind::Real { .. }) {
                return self.wrong_type(v, Function::GetReal);
            }
            let Value::Real(x) = self.value(v)? else {
                unreachable!("a Real variable has a Real place")
            };
            *value = x;
        }
        Ok(())
    }

    /// fmi2GetInteger (Integer and Enumeration variables); fmi3GetInt32 (Int32 variables:
    /// FMI 3.0 reads Enumerations with fmi3GetInt64).
    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> FmiResult {
        let enumerations = self.version == FmiVersion::Fmi2;
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            let v = lookup(self.fmu, *vr)?;
            let accepted = match v.kind {
                Kind::Integer { .. } => true,
                Kind::Enumeration { .. } => enumerations,
                _ => false,
            };
            if !accepted {
                return self.wrong_type(v, Function::GetInteger);
            }
            let Value::Integer(i) = self.value(v)? else {
                unreachable!("an Integer variable has an Integer place")
            };
            *value = i;
        }
        Ok(())
    }

    /// fmi3GetInt64: the Enumeration variables (this FMU has no Int64 ones).
    pub fn get_int64(&mut self, vrs: &[u32], values: &mut [i64]) -> FmiResult {
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            let v = lookup(self.fmu, *vr)?;
            if !matches!(v.kind, Kind::Enumeration { .. }) {
                return self.wrong_type(v, Function::GetInt64);
            }
            let Value::Integer(i) = self.value(v)? else {
                unreachable!("an Enumeration variable has an Integer place")
            };
            *value = i64::from(i);
        }
        Ok(())
    }

    /// fmi2GetBoolean, into `bool`s or straight into the host's `fmi2Boolean`s (0 or 1), so
    /// the boundary needs no buffer.
    pub fn get_boolean<B: From<bool>>(&mut self, vrs: &[u32], values: &mut [B]) -> FmiResult {
        for (vr, value) in vrs.iter().zip(values.iter_mut()) {
            let v = lookup(self.fmu, *vr)?;
            if !matches!(v.kind, Kind::Boolean { .. }) {
                return self.wrong_type(v, Function::GetBoolean);
            }
            let Value::Boolean(b) = self.value(v)? else {
                unreachable!("a Boolean variable has a Boolean place")
            };
            *value = B::from(b);
        }
        Ok(())
    }

    /// A refusal of `v` by `function`, which accesses another type.
    fn wrong_type<T>(&self, v: &Variable, function: Function) -> FmiResult<T> {
        error(format!(
            "{} is {}, not {}; {} cannot access it",
            describe(v),
            kind_name(&v.kind, self.version),
            accessed_type(function, self.version),
            function.name_in(self.version)
        ))
    }

    /// fmi2GetString: the values as NUL-terminated copies, which stay valid until the next
    /// fmi2GetString on this instance (the standard's "until the next call").
    pub fn get_string(&mut self, vrs: &[u32]) -> FmiResult<&[CString]> {
        let mut copies = Vec::with_capacity(vrs.len());
        for vr in vrs {
            let v = lookup(self.fmu, *vr)?;
            if !matches!(v.kind, Kind::String { .. }) {
                return self.wrong_type(v, Function::GetString);
            }
            let text = access::text(&self.model.texts, v.var).expect("a String has a text place");
            // No NUL inside: every text came in as a C string or is a declared start.
            copies.push(CString::new(text.as_bytes()).expect("a text holds no NUL"));
        }
        self.returned_texts = copies;
        Ok(&self.returned_texts)
    }

    /// fmi2SetString, from the bytes of each C string (without its NUL): all values are
    /// checked (type, state, size, UTF-8) before any is copied in.
    pub fn set_string(&mut self, vrs: &[u32], values: &[&[u8]]) -> FmiResult {
        let mut texts = Vec::with_capacity(vrs.len());
        for (vr, bytes) in vrs.iter().zip(values) {
            let v = lookup(self.fmu, *vr)?;
            if !matches!(v.kind, Kind::String { .. }) {
                if v.causality == Causality::Output {
                    return error(format!("{} is an output and cannot be set", describe(v)));
                }
                return self.wrong_type(v, Function::SetString);
            }
            self.settable(v)?;
            if bytes.len() > MAX_TABLE_BYTES {
                return error(format!(
                    "{} is {} bytes long, more than the {MAX_TABLE_BYTES} (64 MiB) it may hold",
                    v.name,
                    bytes.len()
                ));
            }
            match std::str::from_utf8(bytes) {
                Ok(text) => texts.push((v.var, text)),
                Err(e) => {
                    return error(format!(
                        "{} is not UTF-8 text (an invalid byte at offset {})",
                        v.name,
                        e.valid_up_to()
                    ))
                }
            }
        }
        if texts.is_empty() {
            return Ok(());
        }
        for (var, text) in texts {
            let slot = access::text_mut(&mut self.model.texts, var).expect("a String has a place");
            text.clone_into(slot);
        }
        self.changed(true)
    }

    /// A getter or setter of a type this FMU has no variable of (in FMI 3.0 Float32, the
    /// other integers and Binary): any value reference is refused.
    pub fn no_variables_of(&self, vrs: &[u32], function: Function) -> FmiResult {
        match vrs.first() {
            None => Ok(()),
            Some(vr) => {
                let v = lookup(self.fmu, *vr)?;
                self.wrong_type(v, function)
            }
        }
    }

    /// Checks that `v` may be set now, in the current state.
    #[inline]
    fn settable(&self, v: &Variable) -> FmiResult {
        let allowed = match v.causality {
            Causality::Output | Causality::Local => false,
            Causality::Parameter => !self.initialized(),
            _ => true,
        };
        if allowed {
            Ok(())
        } else {
            self.not_settable(v)
        }
    }

    /// Why `v` cannot be set now.
    #[cold]
    fn not_settable(&self, v: &Variable) -> FmiResult {
        match v.causality {
            Causality::Output => error(format!("{} is an output and cannot be set", describe(v))),
            Causality::Local => error(format!(
                "{} is a local variable (a state derivative) and cannot be set",
                describe(v)
            )),
            _ => error(format!(
                "{} is a fixed parameter and cannot be set after initialisation (state {})",
                describe(v),
                self.model.machine.name_in(self.version)
            )),
        }
    }

    fn initialized(&self) -> bool {
        !matches!(
            self.model.machine,
            MachineState::Instantiated | MachineState::InitializationMode
        )
    }

    /// The inputs changed: before initialisation the run is rebuilt, after it the current
    /// sample follows them (its torque, and the controller's errors).
    fn changed(&mut self, parameters: bool) -> FmiResult {
        if !self.initialized() {
            self.model.simulation = None;
        } else if !parameters {
            let inputs = self.model.inputs;
            if let Some(simulation) = self.model.simulation.as_mut() {
                simulation.inputs_changed(&inputs).or_else(error)?;
            }
        }
        Ok(())
    }

    /// Stores a value already checked to fit `v` (type, causality, state, range).
    fn assign(&mut self, v: &Variable, value: Value) {
        let slot = match v.causality {
            Causality::Parameter => self.model.params.slot_mut(v.var),
            Causality::Input => access::input(&mut self.model.inputs, v.var),
            Causality::Output | Causality::Local => None,
        };
        let stored = slot.is_some_and(|slot| slot.set(value));
        debug_assert!(stored, "{} was checked before it was stored", v.name);
    }

    /// fmi2SetReal: all values are checked before any is applied.
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> FmiResult {
        let mut parameters = false;
        // The inputs as they will be, for a run that checks them before any is stored.
        let mut inputs = self.model.inputs;
        for (vr, value) in vrs.iter().zip(values) {
            let v = lookup(self.fmu, *vr)?;
            if !matches!(v.kind, Kind::Real { .. }) {
                return self.wrong_type(v, Function::SetReal);
            }
            self.settable(v)?;
            if !value.is_finite() {
                return error(format!("{} = {value} is not finite", v.name));
            }
            parameters |= v.causality == Causality::Parameter;
            if let Some(slot) = access::input(&mut inputs, v.var) {
                slot.set(Value::Real(*value));
            }
        }
        if !parameters && self.initialized() {
            if let Some(run) = self.model.simulation.as_mut() {
                // Checked and applied in one go (the controller's law computed once): a
                // refused measurement changes nothing.
                run.inputs_changed(&inputs).or_else(error)?;
                self.model.inputs = inputs;
                return Ok(());
            }
        }
        for (vr, value) in vrs.iter().zip(values) {
            let v = lookup(self.fmu, *vr)?;
            self.assign(v, Value::Real(*value));
        }
        self.changed(parameters)
    }

    /// fmi2SetInteger (Enumeration parameters); fmi3SetInt32, which has nothing to set (the
    /// only Int32 variable is an output). All values are checked before any is applied.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> FmiResult {
        if self.version == FmiVersion::Fmi3 {
            let Some(vr) = vrs.first() else {
                return Ok(());
            };
            let v = lookup(self.fmu, *vr)?;
            if v.causality == Causality::Output {
                return error(format!("{} is an output and cannot be set", describe(v)));
            }
            return self.wrong_type(v, Function::SetInteger);
        }
        self.set_enumerations(vrs, values, Function::SetInteger)
    }

    /// fmi3SetInt64: the Enumeration parameters; all values are checked before any is applied.
    pub fn set_int64(&mut self, vrs: &[u32], values: &[i64]) -> FmiResult {
        self.set_enumerations(vrs, values, Function::SetInt64)
    }

    /// Sets Enumeration parameters from `i32`s or `i64`s, without a buffer (no allocation).
    fn set_enumerations<V: Copy + Into<i64> + std::fmt::Display>(
        &mut self,
        vrs: &[u32],
        values: &[V],
        function: Function,
    ) -> FmiResult {
        for (vr, value) in vrs.iter().zip(values) {
            let v = lookup(self.fmu, *vr)?;
            let Kind::Enumeration { declared_type, .. } = v.kind else {
                if v.causality == Causality::Output {
                    return error(format!("{} is an output and cannot be set", describe(v)));
                }
                return self.wrong_type(v, function);
            };
            self.settable(v)?;
            let ty = ENUM_TYPES
                .iter()
                .find(|t| t.name == declared_type)
                .expect("declared");
            if !ty
                .items
                .iter()
                .any(|(_, item, _)| i64::from(*item) == (*value).into())
            {
                let items: Vec<String> = ty
                    .items
                    .iter()
                    .map(|(name, item, _)| format!("{item} {name}"))
                    .collect();
                return error(format!(
                    "{} = {value} is not an item of {declared_type} ({})",
                    v.name,
                    items.join(", ")
                ));
            }
        }
        for (vr, value) in vrs.iter().zip(values) {
            let item = i32::try_from((*value).into()).expect("an item is an i32");
            self.assign(lookup(self.fmu, *vr)?, Value::Integer(item));
        }
        self.changed(true)
    }

    /// fmi2SetBoolean, from `bool`s or the host's `fmi2Boolean`s (any non-zero is true).
    pub fn set_boolean<B>(&mut self, vrs: &[u32], values: &[B]) -> FmiResult
    where
        B: Copy + From<bool> + PartialEq,
    {
        for vr in vrs {
            let v = lookup(self.fmu, *vr)?;
            if !matches!(v.kind, Kind::Boolean { .. }) {
                if v.causality == Causality::Output {
                    return error(format!("{} is an output and cannot be set", describe(v)));
                }
                return self.wrong_type(v, Function::SetBoolean);
            }
            self.settable(v)?;
        }
        let mut parameters = false;
        for (vr, value) in vrs.iter().zip(values) {
            let v = lookup(self.fmu, *vr)?;
            parameters |= v.causality == Causality::Parameter;
            self.assign(v, Value::Boolean(*value != B::from(false)));
        }
        if !vrs.is_empty() {
            self.changed(parameters)?;
        }
        Ok(())
    }

    /// fmi2DoStep: runs every internal step the communication step covers.
    pub fn do_step(&mut self, current: f64, step: f64) -> FmiResult {
        let now = self.model.communication_time;
        if !current.is_finite() || (current - now).abs() > 1e-9 * now.abs().max(1.0) {
            return error(format!(
                "currentCommunicationPoint = {current} does not match the current time {now}"
            ));
        }
        if !step.is_finite() || step <= 0.0 {
            return error(format!(
                "communicationStepSize = {step} must be positive and finite"
            ));
        }
        let target = current + step;
        if target - current < 0.5 * step {
            return error(format!(
                "communicationStepSize = {step} is lost to rounding at t = {current}: the time cannot advance"
            ));
        }
        if let Some(stop) = self.model.stop_time {
            if target > stop + 1e-9 * stop.abs().max(1.0) {
                return error(format!(
                    "a step to t = {target} goes beyond stopTime = {stop}"
                ));
            }
        }
        let stop_time = self.model.stop_time;
        let simulation = self.simulation()?;
        let ahead = target - simulation.time();
        let dt = simulation.params().step_size;
        if ahead > step + dt * (1.0 + 1e-3) {
            return error(format!(
                "internal inconsistency: the run stands at t = {} but the communication time is {current}",
                simulation.time()
            ));
        }
        // Without a stopTime nothing checked that the table covers this step: it ends
        // the run at its last sample.
        let table_end = match stop_time {
            None => simulation.table().map(|t| t.table().end()),
            Some(_) => None,
        }
        .filter(|end| target > end + 1e-9 * end.abs().max(1.0));
        let outcome = simulation.advance_to(table_end.unwrap_or(target));
        let reached = simulation.time();
        let failure = match (outcome, table_end) {
            (Ok(()), None) => {
                self.model.communication_time = target;
                self.model.last_successful_time = target;
                return Ok(());
            }
            (Ok(()), Some(end)) => format!(
                "a step to t = {target} goes past the last sample of reference.table \
                 (t = {end}) and no stopTime was set; the run stops at t = {reached}"
            ),
            (Err(divergence), _) => format!("{divergence}; the simulation cannot continue"),
        };
        self.model.last_successful_time = reached;
        self.model.terminated = true;
        self.model.machine = MachineState::StepFailed;
        Err(Failure {
            status: Status::Discard,
            message: failure,
        })
    }

    /// The time the last step reached: its end, or where a diverging run stopped.
    pub fn last_successful_time(&self) -> f64 {
        self.model.last_successful_time
    }

    /// Whether the run cannot continue (a step diverged): FMI 2.0's fmi2Terminated, FMI
    /// 3.0's terminateSimulation.
    pub fn terminated(&self) -> bool {
        self.model.terminated
    }

    /// fmi2GetRealStatus: only fmi2LastSuccessfulTime.
    pub fn real_status(&self, kind: StatusKind) -> FmiResult<f64> {
        match kind {
            StatusKind::LastSuccessfulTime => Ok(self.model.last_successful_time),
            other => unavailable(other),
        }
    }

    /// fmi2GetBooleanStatus: only fmi2Terminated.
    pub fn boolean_status(&self, kind: StatusKind) -> FmiResult<bool> {
        match kind {
            StatusKind::Terminated => Ok(self.model.terminated),
            other => unavailable(other),
        }
    }

    /// fmi2GetStatus, fmi2GetIntegerStatus, fmi2GetStringStatus: this FMU has nothing to
    /// report through them (their kinds describe asynchronous steps, and it has none).
    pub fn unavailable_status(&self, kind: StatusKind) -> FmiResult {
        unavailable(kind)
    }

    /// A capability this FMU does not have (see modelDescription.xml).
    pub fn unsupported(&self, what: &str) -> FmiResult {
        error(format!(
            "{what} is not supported by this FMU (see its capability flags)"
        ))
    }

    /// fmi2GetFMUstate: a new state, or an update of `existing`.
    pub fn get_state(&mut self, existing: Option<usize>) -> FmiResult<usize> {
        let state = self.model.clone();
        self.store(existing, state)
    }

    fn store(&mut self, existing: Option<usize>, state: ModelState) -> FmiResult<usize> {
        match existing {
            Some(handle) => {
                let slot = self.snapshot_mut(handle)?;
                *slot = state;
                Ok(handle)
            }
            None => {
                let boxed = Box::new(state);
                let handle = &*boxed as *const ModelState as usize;
                self.snapshots.insert(handle, boxed);
                Ok(handle)
            }
        }
    }

    fn snapshot(&self, handle: usize) -> FmiResult<&ModelState> {
        match self.snapshots.get(&handle) {
            Some(state) => Ok(state),
            None => error(format!(
                "FMU state {handle:#x} was not made by this instance, or was freed"
            )),
        }
    }

    fn snapshot_mut(&mut self, handle: usize) -> FmiResult<&mut ModelState> {
        match self.snapshots.get_mut(&handle) {
            Some(state) => Ok(state),
            None => error(format!(
                "FMU state {handle:#x} was not made by this instance, or was freed"
            )),
        }
    }

    /// fmi2SetFMUstate.
    pub fn set_state(&mut self, handle: usize) -> FmiResult {
        self.model = self.snapshot(handle)?.clone();
        Ok(())
    }

    /// fmi2FreeFMUstate.
    pub fn free_state(&mut self, handle: usize) -> FmiResult {
        match self.snapshots.remove(&handle) {
            Some(_) => Ok(()),
            None => error(format!(
                "FMU state {handle:#x} was not made by this instance, or was freed"
            )),
        }
    }

    /// fmi2SerializedFMUstateSize.
    pub fn serialized_size(&self, handle: usize) -> FmiResult<usize> {
        Ok(snapshot::encode(self.snapshot(handle)?, self.token()).len())
    }

    /// fmi2SerializeFMUstate into a buffer of exactly the size fmi2SerializedFMUstateSize gave.
    pub fn serialize_state(&self, handle: usize, buffer: &mut [u8]) -> FmiResult {
        let bytes = snapshot::encode(self.snapshot(handle)?, self.token());
        if buffer.len() != bytes.len() {
            return error(format!(
                "the buffer holds {} bytes but the serialized FMU state has {} (ask {})",
                buffer.len(),
                bytes.len(),
                Function::SerializedFmuStateSize.name_in(self.version)
            ));
        }
        buffer.copy_from_slice(&bytes);
        Ok(())
    }

    /// fmi2DeSerializeFMUstate: a new state from bytes, rejected whole if anything is off.
    pub fn deserialize_state(&mut self, bytes: &[u8], existing: Option<usize>) -> FmiResult<usize> {
        let state = snapshot::decode(bytes, self.fmu, self.token()).map_err(|e| Failure {
            status: Status::Error,
            message: format!("the serialized FMU state is invalid: {e}"),
        })?;
        // The format does not record the interface; the machine's state and the run tell it.
        let run_fits = state
            .simulation
            .as_ref()
            .and_then(Run::interface)
            .is_none_or(|interface| interface == self.interface);
        if !run_fits || !super::model_exchange::state_of_interface(state.machine, self.interface) {
            return error(format!(
                "the serialized FMU state is invalid: state {} is not one of a {} instance",
                state.machine.name_in(self.version),
                self.interface.name()
            ));
        }
        self.store(existing, state)
    }
}
