//! The one table of model variables: build.rs turns it into modelDescription.xml and the
//! FMI layer takes its value references from it, so the two cannot drift.
//!
//! This file is also compiled into build.rs (`#[path]`), so it must stay plain data with no
//! crate-internal imports.
#![forbid(unsafe_code)]
#![allow(dead_code, missing_docs)]

/// A model variable; its value reference is `self as u32`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
#[repr(u32)]
pub enum Var {
    // Parameters: controller selection and gains.
    Controller = 1,
    K1,
    K2,
    K3,
    Rho1,
    Rho2,
    C1,
    C2,
    Alpha1,
    Alpha2,
    Beta1,
    Beta2,
    P1,
    P2,
    Q1,
    Q2,
    // Parameters: limits.
    VCm1,
    VCm2,
    WCm1,
    WCm2,
    Tau1Max,
    Tau2Max,
    // Parameters: robot.
    Mass,
    Inertia,
    HalfTrack,
    WheelRadius,
    // Parameters: reference.
    ReferenceSource,
    Vd0,
    Vd1,
    Wd0,
    Wd1,
    Xd0,
    Yd0,
    Thetad0,
    // Parameters: initial state.
    X0,
    Y0,
    Theta0,
    V0,
    W0,
    // Parameters: simulation.
    StepSize,
    SettlingBand,
    ActuatorSaturation,
    // Inputs.
    InputVd,
    InputWd,
    InputVdDot,
    InputWdDot,
    // Outputs: signals.
    X,
    Y,
    Theta,
    Xd,
    Yd,
    Thetad,
    Vd,
    Wd,
    Xe,
    Ye,
    Thetae,
    V,
    W,
    Tau1,
    Tau2,
    // Outputs: metrics.
    XeMax,
    YeMax,
    ThetaeMax,
    VMax,
    WMax,
    Tau1Peak,
    Tau2Peak,
    SettlingTime,
    SettlingTimeXe,
    SettlingTimeYe,
    SettlingTimeThetae,
    BandRatio,
    Settled,
    TorqueLimitExceeded,
    GuardSteps,
}

/// FMI 2.0 causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
}

/// The FMI base type and, for parameters and inputs, the start value.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kind {
    Real {
        start: Option<f64>,
        unit: Option<&'static str>,
        min: Option<f64>,
        max: Option<f64>,
    },
    Integer {
        start: Option<i32>,
    },
    Boolean {
        start: Option<bool>,
    },
    Enumeration {
        declared_type: &'static str,
        start: i32,
    },
}

/// One row of the table.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub var: Var,
    pub name: &'static str,
    pub causality: Causality,
    pub kind: Kind,
    pub description: &'static str,
}

impl Variable {
    pub fn value_reference(&self) -> u32 {
        self.var as u32
    }
}

/// An enumeration type declared in `<TypeDefinitions>`: (name, description, items).
pub struct EnumType {
    pub name: &'static str,
    pub description: &'static str,
    pub items: &'static [(&'static str, i32, &'static str)],
}

pub const ENUM_TYPES: &[EnumType] = &[
    EnumType {
        name: "ControllerKind",
        description: "Which tracking controller drives the robot",
        items: &[
            (
                "backstepping",
                1,
                "Kanayama kinematic backstepping with a deadbeat velocity servo",
            ),
            (
                "sliding_mode",
                2,
                "Fast terminal sliding mode with a deadbeat velocity servo",
            ),
            (
                "model_based",
                3,
                "The paper's model-based controller with velocity limits",
            ),
        ],
    },
    EnumType {
        name: "ReferenceSource",
        description: "Where the reference velocities come from",
        items: &[
            ("internal", 1, "vd = vd0 + vd1*t, wd = wd0 + wd1*t"),
            (
                "inputs",
                2,
                "The inputs input.vd, input.wd and their derivatives",
            ),
        ],
    },
];

/// (name, kg, m, s, rad) exponents of each declared unit; "1" marks a dimensionless value.
pub const UNITS: &[(&str, [i32; 4])] = &[
    ("s", [0, 0, 1, 0]),
    ("1/s", [0, 0, -1, 0]),
    ("m", [0, 1, 0, 0]),
    ("rad", [0, 0, 0, 1]),
    ("m/s", [0, 1, -1, 0]),
    ("rad/s", [0, 0, -1, 1]),
    ("m/s2", [0, 1, -2, 0]),
    ("rad/s2", [0, 0, -2, 1]),
    ("N.m", [1, 2, -2, 0]),
    ("kg", [1, 0, 0, 0]),
    ("kg.m2", [1, 2, 0, 0]),
];

const fn param(
    var: Var,
    name: &'static str,
    start: f64,
    unit: &'static str,
    min: Option<f64>,
    description: &'static str,
) -> Variable {
    Variable {
        var,
        name,
        causality: Causality::Parameter,
        kind: Kind::Real {
            start: Some(start),
            unit: Some(unit),
            min,
            max: None,
        },
        description,
    }
}

const fn input(
    var: Var,
    name: &'static str,
    start: f64,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        var,
        name,
        causality: Causality::Input,
        kind: Kind::Real {
            start: Some(start),
            unit: Some(unit),
            min: None,
            max: None,
        },
        description,
    }
}

const fn output(
    var: Var,
    name: &'static str,
    unit: &'static str,
    description: &'static str,
) -> Variable {
    Variable {
        var,
        name,
        causality: Causality::Output,
        kind: Kind::Real {
            start: None,
            unit: Some(unit),
            min: None,
            max: None,
        },
        description,
    }
}

const POS: Option<f64> = Some(0.0);
const NONE: Option<f64> = None;

/// Every variable, in modelDescription order. Start values are the paper's circle scenario.
pub const VARIABLES: &[Variable] = &[
    Variable {
        var: Var::Controller,
        name: "controller",
        causality: Causality::Parameter,
        kind: Kind::Enumeration {
            declared_type: "ControllerKind",
            start: 3,
        },
        description: "Tracking controller",
    },
    param(
        Var::K1,
        "gains.k1",
        2.0,
        "1/s",
        POS,
        "Model-based gain k1 > 0 (eq. 5)",
    ),
    param(
        Var::K2,
        "gains.k2",
        8.0,
        "1",
        Some(1.0),
        "Model-based gain k2 >= 1 (eq. 5)",
    ),
    param(
        Var::K3,
        "gains.k3",
        10.0,
        "1",
        POS,
        "Model-based gain k3 > 0 (eq. 5)",
    ),
    param(
        Var::Rho1,
        "gains.rho1",
        1.0,
        "1",
        POS,
        "Model-based gain rho1 > 0 (eq. 17)",
    ),
    param(
        Var::Rho2,
        "gains.rho2",
        1.0,
        "1",
        POS,
        "Model-based gain rho2 > 0 (eq. 17)",
    ),
    param(
        Var::C1,
        "backstepping.c1",
        5.0,
        "1/s",
        POS,
        "Backstepping gain Kx = Ky",
    ),
    param(
        Var::C2,
        "backstepping.c2",
        5.0,
        "1",
        POS,
        "Backstepping heading gain",
    ),
    param(
        Var::Alpha1,
        "sliding_mode.alpha1",
        2.0,
        "1/s",
        POS,
        "Sliding-mode linear gain of s1",
    ),
    param(
        Var::Alpha2,
        "sliding_mode.alpha2",
        2.0,
        "1/s",
        POS,
        "Sliding-mode linear gain of s2",
    ),
    param(
        Var::Beta1,
        "sliding_mode.beta1",
        1.0,
        "1",
        POS,
        "Sliding-mode terminal gain of s1",
    ),
    param(
        Var::Beta2,
        "sliding_mode.beta2",
        1.0,
        "1",
        POS,
        "Sliding-mode terminal gain of s2",
    ),
    param(
        Var::P1,
        "sliding_mode.p1",
        83.0,
        "1",
        POS,
        "Sliding-mode exponent numerator p1",
    ),
    param(
        Var::P2,
        "sliding_mode.p2",
        83.0,
        "1",
        POS,
        "Sliding-mode exponent numerator p2",
    ),
    param(
        Var::Q1,
        "sliding_mode.q1",
        85.0,
        "1",
        POS,
        "Sliding-mode exponent denominator q1",
    ),
    param(
        Var::Q2,
        "sliding_mode.q2",
        85.0,
        "1",
        POS,
        "Sliding-mode exponent denominator q2",
    ),
    param(
        Var::VCm1,
        "limits.v_cm1",
        1.5,
        "m/s",
        POS,
        "Linear speed limit |v| < v_cm1",
    ),
    param(
        Var::VCm2,
        "limits.v_cm2",
        1.3,
        "m/s",
        POS,
        "Inner linear speed threshold v_cm2 < v_cm1",
    ),
    param(
        Var::WCm1,
        "limits.w_cm1",
        1.0,
        "rad/s",
        POS,
        "Angular speed limit |w| < w_cm1",
    ),
    param(
        Var::WCm2,
        "limits.w_cm2",
        0.8,
        "rad/s",
        POS,
        "Inner angular speed threshold w_cm2 < w_cm1",
    ),
    param(
        Var::Tau1Max,
        "limits.tau1_max",
        2.0,
        "N.m",
        POS,
        "Torque limit of wheel 1",
    ),
    param(
        Var::Tau2Max,
        "limits.tau2_max",
        2.0,
        "N.m",
        POS,
        "Torque limit of wheel 2",
    ),
    param(Var::Mass, "robot.m", 50.0, "kg", POS, "Robot mass"),
    param(
        Var::Inertia,
        "robot.J",
        5.4,
        "kg.m2",
        POS,
        "Robot yaw inertia",
    ),
    param(
        Var::HalfTrack,
        "robot.l",
        0.25,
        "m",
        POS,
        "Half the wheel track",
    ),
    param(Var::WheelRadius, "robot.r", 0.1, "m", POS, "Wheel radius"),
    Variable {
        var: Var::ReferenceSource,
        name: "reference.source",
        causality: Causality::Parameter,
        kind: Kind::Enumeration {
            declared_type: "ReferenceSource",
            start: 1,
        },
        description: "Reference velocities from the parameters below or from the inputs",
    },
    param(
        Var::Vd0,
        "reference.vd0",
        0.2,
        "m/s",
        NONE,
        "Reference speed at t = 0",
    ),
    param(
        Var::Vd1,
        "reference.vd1",
        0.0,
        "m/s2",
        NONE,
        "Reference speed slope",
    ),
    param(
        Var::Wd0,
        "reference.wd0",
        0.1,
        "rad/s",
        NONE,
        "Reference turn rate at t = 0",
    ),
    param(
        Var::Wd1,
        "reference.wd1",
        0.0,
        "rad/s2",
        NONE,
        "Reference turn rate slope",
    ),
    param(
        Var::Xd0,
        "reference.xd0",
        0.0,
        "m",
        NONE,
        "Reference x at t = 0",
    ),
    param(
        Var::Yd0,
        "reference.yd0",
        0.0,
        "m",
        NONE,
        "Reference y at t = 0",
    ),
    param(
        Var::Thetad0,
        "reference.thetad0",
        -std::f64::consts::FRAC_PI_2,
        "rad",
        NONE,
        "Reference heading at t = 0 (from the y axis)",
    ),
    param(Var::X0, "initial.x0", -0.5, "m", NONE, "Robot x at t = 0"),
    param(Var::Y0, "initial.y0", -0.5, "m", NONE, "Robot y at t = 0"),
    param(
        Var::Theta0,
        "initial.theta0",
        -0.7,
        "rad",
        NONE,
        "Robot heading at t = 0 (from the y axis)",
    ),
    param(
        Var::V0,
        "initial.v0",
        0.0,
        "m/s",
        NONE,
        "Robot speed at t = 0",
    ),
    param(
        Var::W0,
        "initial.w0",
        0.0,
        "rad/s",
        NONE,
        "Robot turn rate at t = 0",
    ),
    param(
        Var::StepSize,
        "step_size",
        0.01,
        "s",
        POS,
        "Fixed internal Euler step",
    ),
    param(
        Var::SettlingBand,
        "settling_band",
        0.02,
        "1",
        POS,
        "Settling band as a fraction of the initial error, in (0, 1)",
    ),
    Variable {
        var: Var::ActuatorSaturation,
        name: "actuator_saturation",
        causality: Causality::Parameter,
        kind: Kind::Boolean { start: Some(false) },
        description: "When true the plant clips the applied torques to the limits",
    },
    input(
        Var::InputVd,
        "input.vd",
        0.2,
        "m/s",
        "Reference speed when reference.source = inputs",
    ),
    input(
        Var::InputWd,
        "input.wd",
        0.1,
        "rad/s",
        "Reference turn rate when reference.source = inputs",
    ),
    input(
        Var::InputVdDot,
        "input.vd_dot",
        0.0,
        "m/s2",
        "Time derivative of input.vd",
    ),
    input(
        Var::InputWdDot,
        "input.wd_dot",
        0.0,
        "rad/s2",
        "Time derivative of input.wd",
    ),
    output(Var::X, "x", "m", "Robot x"),
    output(Var::Y, "y", "m", "Robot y"),
    output(
        Var::Theta,
        "theta",
        "rad",
        "Robot heading (from the y axis)",
    ),
    output(Var::Xd, "xd", "m", "Reference x"),
    output(Var::Yd, "yd", "m", "Reference y"),
    output(Var::Thetad, "thetad", "rad", "Reference heading"),
    output(Var::Vd, "vd", "m/s", "Reference speed in use"),
    output(Var::Wd, "wd", "rad/s", "Reference turn rate in use"),
    output(
        Var::Xe,
        "xe",
        "m",
        "Longitudinal tracking error (robot frame)",
    ),
    output(Var::Ye, "ye", "m", "Lateral tracking error (robot frame)"),
    output(
        Var::Thetae,
        "thetae",
        "rad",
        "Heading error, wrapped to (-pi, pi]",
    ),
    output(Var::V, "v", "m/s", "Robot speed"),
    output(Var::W, "w", "rad/s", "Robot turn rate"),
    output(Var::Tau1, "tau1", "N.m", "Commanded torque of wheel 1"),
    output(Var::Tau2, "tau2", "N.m", "Commanded torque of wheel 2"),
    output(Var::XeMax, "metrics.xe_max", "m", "max |xe| so far"),
    output(Var::YeMax, "metrics.ye_max", "m", "max |ye| so far"),
    output(
        Var::ThetaeMax,
        "metrics.thetae_max",
        "rad",
        "max |thetae| so far",
    ),
    output(Var::VMax, "metrics.v_max", "m/s", "max |v| so far"),
    output(Var::WMax, "metrics.w_max", "rad/s", "max |w| so far"),
    output(
        Var::Tau1Peak,
        "metrics.tau1_max",
        "N.m",
        "max |tau1| so far",
    ),
    output(
        Var::Tau2Peak,
        "metrics.tau2_max",
        "N.m",
        "max |tau2| so far",
    ),
    output(
        Var::SettlingTime,
        "metrics.settling_time",
        "s",
        "Settling time max(ts_xe, ts_ye, ts_thetae); the current time while unsettled",
    ),
    output(
        Var::SettlingTimeXe,
        "metrics.settling_time_xe",
        "s",
        "Settling time of xe",
    ),
    output(
        Var::SettlingTimeYe,
        "metrics.settling_time_ye",
        "s",
        "Settling time of ye",
    ),
    output(
        Var::SettlingTimeThetae,
        "metrics.settling_time_thetae",
        "s",
        "Settling time of thetae",
    ),
    output(
        Var::BandRatio,
        "metrics.band_ratio",
        "1",
        "max over xe, ye, thetae of |e| / band now (<= 1 inside every band)",
    ),
    Variable {
        var: Var::Settled,
        name: "metrics.settled",
        causality: Causality::Output,
        kind: Kind::Boolean { start: None },
        description: "All three errors are inside their bands now",
    },
    Variable {
        var: Var::TorqueLimitExceeded,
        name: "metrics.torque_limit_exceeded",
        causality: Causality::Output,
        kind: Kind::Boolean { start: None },
        description: "Some |tau_i| so far exceeded limits.tau_i_max",
    },
    Variable {
        var: Var::GuardSteps,
        name: "metrics.guard_steps",
        causality: Causality::Output,
        kind: Kind::Integer { start: None },
        description: "Steps where the discrete-time velocity guard limited the acceleration",
    },
];

/// The row of a value reference, if any.
pub fn variable(value_reference: u32) -> Option<&'static Variable> {
    let index = value_reference.checked_sub(1)? as usize;
    VARIABLES
        .get(index)
        .filter(|row| row.value_reference() == value_reference)
}
