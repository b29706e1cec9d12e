//! The model's parameters as named fields, their paper defaults and presets, and validation
//! with messages that name the value and the rule it breaks.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};
use thiserror::Error;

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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ReferenceSource {
    /// `vd = vd0 + vd1·t`, `ωd = ωd0 + ωd1·t`.
    Internal = 1,
    /// Fed from outside (FMU inputs), with their derivatives.
    Inputs = 2,
}

impl ReferenceSource {
    /// From the FMI enumeration value.
    pub fn from_index(value: i32) -> Option<Self> {
        match value {
            1 => Some(Self::Internal),
            2 => Some(Self::Inputs),
            _ => None,
        }
    }
}

/// Robot inertial and geometric data (MODEL.md §1).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct BacksteppingGains {
    /// Kx = Ky.
    pub c1: f64,
    /// Kθ.
    pub c2: f64,
}

/// Gains of the fast terminal sliding-mode baseline.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceParams {
    /// Internal profile or inputs.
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
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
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
    /// Robot data.
    pub robot: Robot,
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
    /// The paper's defaults, circle scenario.
    fn default() -> Self {
        Self {
            controller: ControllerKind::ModelBased,
            gains: ModelBasedGains {
                k1: 2.0,
                k2: 8.0,
                k3: 10.0,
                rho1: 1.0,
                rho2: 1.0,
            },
            backstepping: BacksteppingGains { c1: 5.0, c2: 5.0 },
            sliding_mode: SlidingModeGains {
                alpha1: 2.0,
                alpha2: 2.0,
                beta1: 1.0,
                beta2: 1.0,
                p1: 83.0,
                p2: 83.0,
                q1: 85.0,
                q2: 85.0,
            },
            limits: Limits {
                v_cm1: 1.5,
                v_cm2: 1.3,
                w_cm1: 1.0,
                w_cm2: 0.8,
                tau1_max: 2.0,
                tau2_max: 2.0,
            },
            robot: Robot {
                m: 50.0,
                j: 5.4,
                l: 0.25,
                r: 0.1,
            },
            reference: ReferenceParams {
                source: ReferenceSource::Internal,
                vd0: 0.2,
                vd1: 0.0,
                wd0: 0.1,
                wd1: 0.0,
                xd0: 0.0,
                yd0: 0.0,
                thetad0: -std::f64::consts::FRAC_PI_2,
            },
            initial: InitialState {
                x0: -0.5,
                y0: -0.5,
                theta0: -0.7,
                v0: 0.0,
                w0: 0.0,
            },
            step_size: 0.01,
            settling_band: 0.02,
            actuator_saturation: false,
        }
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

    /// Checks every rule the equations need; the error names the value and the rule.
    pub fn validate(&self) -> Result<(), ParamError> {
        let all = [
            ("gains.k1", self.gains.k1),
            ("gains.k2", self.gains.k2),
            ("gains.k3", self.gains.k3),
            ("gains.rho1", self.gains.rho1),
            ("gains.rho2", self.gains.rho2),
            ("backstepping.c1", self.backstepping.c1),
            ("backstepping.c2", self.backstepping.c2),
            ("sliding_mode.alpha1", self.sliding_mode.alpha1),
            ("sliding_mode.alpha2", self.sliding_mode.alpha2),
            ("sliding_mode.beta1", self.sliding_mode.beta1),
            ("sliding_mode.beta2", self.sliding_mode.beta2),
            ("sliding_mode.p1", self.sliding_mode.p1),
            ("sliding_mode.p2", self.sliding_mode.p2),
            ("sliding_mode.q1", self.sliding_mode.q1),
            ("sliding_mode.q2", self.sliding_mode.q2),
            ("limits.v_cm1", self.limits.v_cm1),
            ("limits.v_cm2", self.limits.v_cm2),
            ("limits.w_cm1", self.limits.w_cm1),
            ("limits.w_cm2", self.limits.w_cm2),
            ("limits.tau1_max", self.limits.tau1_max),
            ("limits.tau2_max", self.limits.tau2_max),
            ("robot.m", self.robot.m),
            ("robot.J", self.robot.j),
            ("robot.l", self.robot.l),
            ("robot.r", self.robot.r),
            ("step_size", self.step_size),
            ("settling_band", self.settling_band),
        ];
        for (name, value) in all {
            if !value.is_finite() {
                return Err(ParamError::new(name, value, "must be finite"));
            }
            if value <= 0.0 {
                return Err(ParamError::new(name, value, "must be positive"));
            }
        }
        let free = [
            ("reference.vd0", self.reference.vd0),
            ("reference.vd1", self.reference.vd1),
            ("reference.wd0", self.reference.wd0),
            ("reference.wd1", self.reference.wd1),
            ("reference.xd0", self.reference.xd0),
            ("reference.yd0", self.reference.yd0),
            ("reference.thetad0", self.reference.thetad0),
            ("initial.x0", self.initial.x0),
            ("initial.y0", self.initial.y0),
            ("initial.theta0", self.initial.theta0),
            ("initial.v0", self.initial.v0),
            ("initial.w0", self.initial.w0),
        ];
        for (name, value) in free {
            if !value.is_finite() {
                return Err(ParamError::new(name, value, "must be finite"));
            }
        }
        if self.gains.k2 < 1.0 {
            return Err(ParamError::new("gains.k2", self.gains.k2, "must be >= 1"));
        }
        let below = |inner: &'static str, a: f64, outer: &'static str, b: f64| {
            if a < b {
                Ok(())
            } else {
                Err(ParamError {
                    name: inner,
                    value: a,
                    rule: format!("must be below {outer} = {b}"),
                })
            }
        };
        below(
            "limits.v_cm2",
            self.limits.v_cm2,
            "limits.v_cm1",
            self.limits.v_cm1,
        )?;
        below(
            "limits.w_cm2",
            self.limits.w_cm2,
            "limits.w_cm1",
            self.limits.w_cm1,
        )?;
        for (name, p, q) in [
            (
                "sliding_mode.p1 / sliding_mode.q1",
                self.sliding_mode.p1,
                self.sliding_mode.q1,
            ),
            (
                "sliding_mode.p2 / sliding_mode.q2",
                self.sliding_mode.p2,
                self.sliding_mode.q2,
            ),
        ] {
            if p / q > 1.0 {
                return Err(ParamError::new(name, p / q, "must satisfy 0 < p/q <= 1"));
            }
        }
        if self.settling_band >= 1.0 {
            return Err(ParamError::new(
                "settling_band",
                self.settling_band,
                "must be in (0, 1)",
            ));
        }
        let model_based = self.controller == ControllerKind::ModelBased;
        if model_based && self.initial.v0.abs() >= self.limits.v_cm1 {
            return Err(ParamError {
                name: "initial.v0",
                value: self.initial.v0,
                rule: format!("must satisfy |v0| < limits.v_cm1 = {}", self.limits.v_cm1),
            });
        }
        if model_based && self.initial.w0.abs() >= self.limits.w_cm1 {
            return Err(ParamError {
                name: "initial.w0",
                value: self.initial.w0,
                rule: format!("must satisfy |w0| < limits.w_cm1 = {}", self.limits.w_cm1),
            });
        }
        Ok(())
    }
}

/// A parameter that breaks a rule.
#[derive(Clone, Debug, PartialEq, Error)]
#[error("{name} = {value} {rule}")]
pub struct ParamError {
    /// The variable's name, as in modelDescription.xml.
    pub name: &'static str,
    /// The offending value.
    pub value: f64,
    /// The rule it breaks, as a phrase.
    pub rule: String,
}

impl ParamError {
    fn new(name: &'static str, value: f64, rule: &str) -> Self {
        Self {
            name,
            value,
            rule: rule.to_owned(),
        }
    }
}
