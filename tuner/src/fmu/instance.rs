//! One Co-Simulation instance of either FMI version, behind the calls a master makes: set up,
//! initialise, set and get, step, terminate. Each call maps a failure to a [`RunError`]
//! naming the version's own function (`fmi2SetReal`, `fmi3SetFloat64`); FMI 3.0
//! Enumerations go through fmi3SetInt64, as the standard says.

use fmi::fmi2::instance::{CoSimulation as _, Common as Common2, InstanceCS as Instance2};
use fmi::fmi2::Fmi2Error;
use fmi::fmi3::instance::InstanceCS as Instance3;
use fmi::fmi3::{CoSimulation as _, Common as Common3, Fmi3Error, GetSet as _};

use std::ffi::CString;

use super::description::Version;
use super::{messages, RunError};

/// A live instance; dropping it frees it.
pub struct Instance {
    inner: Inner,
    /// Appended to every call's name in messages (`" (plant)"`).
    role: &'static str,
    /// FMI 3.0 takes the stop time at fmi3EnterInitializationMode, FMI 2.0 at
    /// fmi2SetupExperiment.
    stop_time: Option<f64>,
}

/// Boxed: the two differ much in size (each holds its version's whole function table).
enum Inner {
    Fmi2(Box<Instance2>),
    Fmi3(Box<Instance3>),
}

impl Instance {
    pub(crate) fn fmi2(instance: Instance2, role: &'static str) -> Self {
        Self {
            inner: Inner::Fmi2(Box::new(instance)),
            role,
            stop_time: None,
        }
    }

    pub(crate) fn fmi3(instance: Instance3, role: &'static str) -> Self {
        Self {
            inner: Inner::Fmi3(Box::new(instance)),
            role,
            stop_time: None,
        }
    }

    /// The experiment from 0 to `stop`: fmi2SetupExperiment, or kept for
    /// fmi3EnterInitializationMode.
    pub fn set_up(&mut self, stop: f64) -> Result<(), RunError> {
        self.stop_time = Some(stop);
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2(
                "fmi2SetupExperiment",
                role,
                Common2::setup_experiment(&mut **i, None, 0.0, Some(stop)),
            ),
            Inner::Fmi3(_) => Ok(()),
        }
    }

    pub fn enter_initialization_mode(&mut self) -> Result<(), RunError> {
        let (role, stop) = (self.role, self.stop_time);
        match &mut self.inner {
            Inner::Fmi2(i) => check2(
                "fmi2EnterInitializationMode",
                role,
                Common2::enter_initialization_mode(&mut **i),
            ),
            Inner::Fmi3(i) => check3(
                "fmi3EnterInitializationMode",
                role,
                Common3::enter_initialization_mode(&mut **i, None, 0.0, stop),
            ),
        }
    }

    pub fn exit_initialization_mode(&mut self) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2(
                "fmi2ExitInitializationMode",
                role,
                Common2::exit_initialization_mode(&mut **i),
            ),
            Inner::Fmi3(i) => check3(
                "fmi3ExitInitializationMode",
                role,
                Common3::exit_initialization_mode(&mut **i),
            ),
        }
    }

    pub fn terminate(&mut self) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2("fmi2Terminate", role, Common2::terminate(&mut **i)),
            Inner::Fmi3(i) => check3("fmi3Terminate", role, Common3::terminate(&mut **i)),
        }
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2("fmi2SetReal", role, i.set_real(vrs, values)),
            Inner::Fmi3(i) => check3("fmi3SetFloat64", role, i.set_float64(vrs, values)),
        }
    }

    pub fn get_real(&mut self, vrs: &[u32], values: &mut [f64]) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2("fmi2GetReal", role, i.get_real(vrs, values)),
            Inner::Fmi3(i) => check3("fmi3GetFloat64", role, i.get_float64(vrs, values)),
        }
    }

    /// FMI 2.0 Integer, FMI 3.0 Int32.
    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2("fmi2SetInteger", role, i.set_integer(vrs, values)),
            Inner::Fmi3(i) => check3("fmi3SetInt32", role, i.set_int32(vrs, values)),
        }
    }

    pub fn get_integer(&mut self, vrs: &[u32], values: &mut [i32]) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2("fmi2GetInteger", role, i.get_integer(vrs, values)),
            Inner::Fmi3(i) => check3("fmi3GetInt32", role, i.get_int32(vrs, values)),
        }
    }

    /// FMI 2.0 sets an Enumeration as an Integer, FMI 3.0 as an Int64.
    pub fn set_enumeration(&mut self, vrs: &[u32], values: &[i32]) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2("fmi2SetInteger", role, i.set_integer(vrs, values)),
            Inner::Fmi3(i) => {
                let wide: Vec<i64> = values.iter().map(|&v| i64::from(v)).collect();
                check3("fmi3SetInt64", role, i.set_int64(vrs, &wide))
            }
        }
    }

    /// Sets String variables (the reference table's text).
    pub fn set_string(&mut self, vrs: &[u32], values: &[CString]) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => check2(
                "fmi2SetString",
                role,
                Common2::set_string(&mut **i, vrs, values),
            ),
            Inner::Fmi3(i) => check3("fmi3SetString", role, i.set_string(vrs, values)),
        }
    }

    pub fn set_boolean(&mut self, vrs: &[u32], values: &[bool]) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => {
                let ints: Vec<i32> = values.iter().map(|&b| i32::from(b)).collect();
                check2("fmi2SetBoolean", role, i.set_boolean(vrs, &ints))
            }
            Inner::Fmi3(i) => check3("fmi3SetBoolean", role, i.set_boolean(vrs, values)),
        }
    }

    pub fn get_boolean(&mut self, vrs: &[u32], values: &mut [bool]) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => {
                let mut ints = vec![0; values.len()];
                check2("fmi2GetBoolean", role, i.get_boolean(vrs, &mut ints))?;
                for (b, i) in values.iter_mut().zip(ints) {
                    *b = i != 0;
                }
                Ok(())
            }
            Inner::Fmi3(i) => check3("fmi3GetBoolean", role, i.get_boolean(vrs, values)),
        }
    }

    /// One communication step from `t` by `h`; a discarded step is the model's divergence
    /// signal (FMI 2.0: fmi2Discard; FMI 3.0: fmi3Discard with `terminateSimulation`).
    pub fn do_step(&mut self, t: f64, h: f64) -> Result<(), RunError> {
        let role = self.role;
        match &mut self.inner {
            Inner::Fmi2(i) => match i.do_step(t, h, true) {
                Ok(_) => Ok(()),
                Err(Fmi2Error::Discard) => Err(RunError::Diverged {
                    version: Version::Fmi2,
                    time: i.last_successful_time().ok(),
                    messages: messages::take(),
                }),
                Err(e) => check2("fmi2DoStep", role, Err::<(), _>(e)),
            },
            Inner::Fmi3(i) => {
                let (mut event, mut terminate, mut early) = (false, false, false);
                let mut last = t;
                match i.do_step(
                    t,
                    h,
                    true,
                    &mut event,
                    &mut terminate,
                    &mut early,
                    &mut last,
                ) {
                    Ok(_) => Ok(()),
                    Err(Fmi3Error::Discard) => Err(RunError::Diverged {
                        version: Version::Fmi3,
                        time: Some(last),
                        messages: messages::take(),
                    }),
                    Err(e) => check3("fmi3DoStep", role, Err::<(), _>(e)),
                }
            }
        }
    }
}

fn check2<T>(call: &str, role: &str, result: Result<T, Fmi2Error>) -> Result<(), RunError> {
    result.map(|_| ()).map_err(|e| RunError::Call {
        call: format!("{call}{role}"),
        status: match e {
            Fmi2Error::Discard => "fmi2Discard".to_owned(),
            Fmi2Error::Error => "fmi2Error".to_owned(),
            Fmi2Error::Fatal => "fmi2Fatal".to_owned(),
            other => other.to_string(),
        },
        messages: messages::take(),
    })
}

fn check3<T>(call: &str, role: &str, result: Result<T, Fmi3Error>) -> Result<(), RunError> {
    result.map(|_| ()).map_err(|e| RunError::Call {
        call: format!("{call}{role}"),
        status: match e {
            Fmi3Error::Discard => "fmi3Discard",
            Fmi3Error::Error => "fmi3Error",
            Fmi3Error::Fatal => "fmi3Fatal",
        }
        .to_owned(),
        messages: messages::take(),
    })
}
