//! The model's parameters as named fields, their declared defaults (`crate::variables`) and
//! the paper's scenarios; validation is in `rules`, the access by declaration in `slots`.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::rules;
use crate::variables::{Fmu, Slot, Value, VARIABLES};

/// Which tracking controller drives the robot.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ControllerKind {
    /// Kanayama backstepping with a deadbeat velocity servo (MODEL.md §5).
    Backstepping = 1,
    /// Fast terminal sliding mode with a deadbeat velocity servo (MODEL.md §5).
    SlidingMode = 2,
    /// The paper's model-based controller (MODEL.md §4).
    ModelBased = 3,
}

impl ControllerKind {
    /// From the FMI enumeration value.
    pub fn from_index(value: i32) -> Option<Self> {
        match value {
            1 => Some(Self::Backstepping),
            2 => Some(Self::SlidingMode),
            3 => Some(Self::ModelBased),
            _ => None,
        }
    }
}

/// Where the reference velocities come from.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReferenceSource {
    /// `vd = vd0 + vd1·t`, `ωd = ωd0 + ωd1·t`.
    #[default]
    Internal = 1,
    /// Fed from outside (FMU inputs), with their derivatives.
    Inputs = 2,
    /// Interpolated in the samples of `reference.table` (MODEL.md §2).
    Table = 3,
}

impl Slot for ControllerKind {
    fn get(&self) -> Value {
        Value::Integer(*self as i32)
    }

    fn set(&mut self, value: Value) -> bool {
        match value {
            Value::Integer(i) => Self::from_index(i).map(|kind| *self = kind).is_some(),
            _ => false,
        }
    }
}

impl ReferenceSource {
    /// From the FMI enumeration value.
    pub fn from_index(value: i32) -> Option<Self> {
        match value {
            1 => Some(Self::Internal),
            2 => Some(Self::Inputs),
            3 => Some(Self::Table),
            _ => None,
        }
    }
}

impl Slot for ReferenceSource {
    fn get(&self) -> Value {
        Value::Integer(*self as i32)
    }

    fn set(&mut self, value: Value) -> bool {
        match value {
            Value::Integer(i) => Self::from_index(i).map(|source| *self = source).is_some(),
            _ => false,
        }
    }
}

/// Robot inertial and geometric data (MODEL.md §1).
///
/// `Default` is all zeros, a placeholder: the declared start values are [`Params::default`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Robot {
    /// Mass (kg).
    pub m: f64,
    /// Yaw inertia (kg·m²).
    pub j: f64,
    /// Half the wheel track (m).
    pub l: f64,
    /// Wheel radius (m).
    pub r: f64,
}

/// Velocity and torque limits (eq. 2 and problem 33).
///
/// `Default` is all zeros, a placeholder: the declared start values are [`Params::default`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Limits {
    /// Outer speed limit (m/s).
    pub v_cm1: f64,
    /// Inner speed threshold (m/s).
    pub v_cm2: f64,
    /// Outer turn-rate limit (rad/s).
    pub w_cm1: f64,
    /// Inner turn-rate threshold (rad/s).
    pub w_cm2: f64,
    /// Torque limit of wheel 1 (N·m).
    pub tau1_max: f64,
    /// Torque limit of wheel 2 (N·m).
    pub tau2_max: f64,
}

/// Gains of the model-based controller: the decision vector ζ of the optimiser.
///
/// `Default` is all zeros, a placeholder: the declared start values are [`Params::default`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ModelBasedGains {
    /// k1 > 0.
    pub k1: f64,
    /// k2 ≥ 1.
    pub k2: f64,
    /// k3 > 0.
    pub k3: f64,
    /// ρ1 > 0.
    pub rho1: f64,
    /// ρ2 > 0.
    pub rho2: f64,
}

impl ModelBasedGains {
    /// The vector view `[k1, k2, k3, ρ1, ρ2]` the optimiser works on.
    pub fn to_vector(&self) -> [f64; 5] {
        [self.k1, self.k2, self.k3, self.rho1, self.rho2]
    }

    /// From the vector view `[k1, k2, k3, ρ1, ρ2]`.
    pub fn from_vector(z: [f64; 5]) -> Self {
        Self {
            k1: z[0],
            k2: z[1],
            k3: z[2],
            rho1: z[3],
            rho2: z[4],
        }
    }
}

/// Gains of the backstepping baseline.
///
/// `Default` is all zeros, a placeholder: the declared start values are [`Params::default`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct BacksteppingGains {
    /// Kx = Ky.
    pub c1: f64,
    /// Kθ.
    pub c2: f64,
}

/// Gains of the fast terminal sliding-mode baseline.
///
/// `Default` is all zeros, a placeholder: the declared start values are [`Params::default`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct SlidingModeGains {
    /// Linear reaching gain of s1.
    pub alpha1: f64,
    /// Linear reaching gain of s2.
    pub alpha2: f64,
    /// Terminal reaching gain of s1.
    pub beta1: f64,
    /// Terminal reaching gain of s2.
    pub beta2: f64,
    /// Exponent numerator of s1.
    pub p1: f64,
    /// Exponent numerator of s2.
    pub p2: f64,
    /// Exponent denominator of s1.
    pub q1: f64,
    /// Exponent denominator of s2.
    pub q2: f64,
}

/// The reference trajectory (eq. 3).
///
/// `Default` is all zeros, a placeholder: the declared start values are [`Params::default`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ReferenceParams {
    /// Internal profile, inputs or table.
    pub source: ReferenceSource,
    /// vd at t = 0 (m/s).
    pub vd0: f64,
    /// vd slope (m/s²).
    pub vd1: f64,
    /// ωd at t = 0 (rad/s).
    pub wd0: f64,
    /// ωd slope (rad/s²).
    pub wd1: f64,
    /// xd(0) (m).
    pub xd0: f64,
    /// yd(0) (m).
    pub yd0: f64,
    /// θd(0) (rad).
    pub thetad0: f64,
}

/// The robot's state at t = 0.
///
/// `Default` is all zeros, a placeholder: the declared start values are [`Params::default`].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct InitialState {
    /// x(0) (m).
    pub x0: f64,
    /// y(0) (m).
    pub y0: f64,
    /// θ(0) (rad).
    pub theta0: f64,
    /// v(0) (m/s).
    pub v0: f64,
    /// ω(0) (rad/s).
    pub w0: f64,
}

/// Sensor resolutions: the controller sees each measured quantity rounded to the nearest
/// multiple of its resolution (ties away from zero); 0 is an exact sensor.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Sensors {
    /// Resolution of x and y (m).
    pub position: f64,
    /// Resolution of θ (rad).
    pub heading: f64,
    /// Resolution of v (m/s).
    pub speed: f64,
    /// Resolution of ω (rad/s).
    pub turn_rate: f64,
}

/// Every parameter of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Params {
    /// The controller in the loop.
    pub controller: ControllerKind,
    /// Model-based gains.
    pub gains: ModelBasedGains,
    /// Backstepping gains.
    pub backstepping: BacksteppingGains,
    /// Sliding-mode gains.
    pub sliding_mode: SlidingModeGains,
    /// Limits.
    pub limits: Limits,
    /// The robot as the controller models it (the torque map (32)).
    pub robot: Robot,
    /// The simulated robot, which the closed loop integrates (the dynamics (16)); equal to
    /// `robot` unless the model is meant to be wrong.
    pub plant: Robot,
    /// What the controller's sensors resolve.
    pub sensors: Sensors,
    /// Reference trajectory.
    pub reference: ReferenceParams,
    /// Initial state.
    pub initial: InitialState,
    /// Fixed Euler step (s).
    pub step_size: f64,
    /// Settling band as a fraction of the initial error.
    pub settling_band: f64,
    /// Whether the plant clips the applied torques to the limits.
    pub actuator_saturation: bool,
}

/// The paper's scenarios (MODEL.md §2).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scenario {
    /// vd = 0.2, ωd = 0.1, torque limit 2 N·m.
    Circle,
    /// vd = 0.2 + 0.001 t, ωd = 0.1 + 0.008 t, torque limit 3 N·m.
    Spiral,
    /// vd = 0.2, ωd = 0.01, torque limit 56 N·m.
    Parabolic,
}

impl Default for Params {
    /// The declared start values (the paper's defaults, circle scenario).
    fn default() -> Self {
        let mut params = Self {
            controller: ControllerKind::ModelBased,
            gains: ModelBasedGains::default(),
            backstepping: BacksteppingGains::default(),
            sliding_mode: SlidingModeGains::default(),
            limits: Limits::default(),
            robot: Robot::default(),
            plant: Robot::default(),
            sensors: Sensors::default(),
            reference: ReferenceParams::default(),
            initial: InitialState::default(),
            step_size: 0.0,
            settling_band: 0.0,
            actuator_saturation: false,
        };
        for v in VARIABLES {
            if let (Some(slot), Some(start)) = (params.slot_mut(v.var), v.start()) {
                let stored = slot.set(start);
                debug_assert!(stored, "{}: the start value fits the field", v.name);
            }
        }
        params
    }
}

impl Params {
    /// The paper's defaults with one scenario's reference and torque limits.
    pub fn scenario(scenario: Scenario) -> Self {
        let mut params = Self::default();
        let (vd0, vd1, wd0, wd1, tau) = match scenario {
            Scenario::Circle => (0.2, 0.0, 0.1, 0.0, 2.0),
            Scenario::Spiral => (0.2, 0.001, 0.1, 0.008, 3.0),
            Scenario::Parabolic => (0.2, 0.0, 0.01, 0.0, 56.0),
        };
        params.reference.vd0 = vd0;
        params.reference.vd1 = vd1;
        params.reference.wd0 = wd0;
        params.reference.wd1 = wd1;
        params.limits.tau1_max = tau;
        params.limits.tau2_max = tau;
        params
    }

    /// Checks every rule the declarations give; the error names the value and the rule
    /// (the first of [`Params::violations`]).
    pub fn validate(&self) -> Result<(), ParamError> {
        self.validate_for(Fmu::Tracking)
    }

    /// The first broken rule among the parameters of `fmu`.
    pub fn validate_for(&self, fmu: Fmu) -> Result<(), ParamError> {
        match self.violations_for(fmu).into_iter().next() {
            Some(error) => Err(error),
            None => Ok(()),
        }
    }

    /// Every broken rule: each variable's own rules in declaration order, then the rules
    /// between variables whose values passed their own.
    pub fn violations(&self) -> Vec<ParamError> {
        self.violations_for(Fmu::Tracking)
    }

    /// Every broken rule among the parameters of `fmu`.
    pub fn violations_for(&self, fmu: Fmu) -> Vec<ParamError> {
        rules::violations(self, fmu)
    }
}

/// A parameter that breaks a rule.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{name} = {value} {rule}")]
pub struct ParamError {
    /// The variable's name, as in modelDescription.xml (or two of them, for a ratio).
    pub name: String,
    /// The offending value.
    pub value: f64,
    /// The rule it breaks, as a phrase.
    pub rule: String,
}

impl ParamError {
    pub(crate) fn new(name: impl Into<String>, value: f64, rule: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            value,
            rule: rule.into(),
        }
    }
}
