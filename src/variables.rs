//! The declaration of every model variable, one line each (Reference-FMUs' `config.h`).
//!
//! `declarations!` holds the table and hands it to a callback macro; each consumer turns the
//! same lines into what it needs: this file the [`Var`] enum, [`VARIABLES`] and each output's
//! [`dependencies`], build.rs the modelDescription.xml, `model::slots` the parameter access (from which `Params::default`
//! sets the starts), `model::rules` the validation, and `fmi2::access` the inputs,
//! outputs and String parameters (whose text `model::table` validates). So a parameter is
//! declared once.
//!
//! This file is also compiled into build.rs (`#[path]`), so it must stay plain data with no
//! crate-internal imports.
#![forbid(unsafe_code)]
#![allow(dead_code, missing_docs)]

/// The table. Columns:
///
/// - `Var = vr`: the enum variant and the value reference;
/// - the name in modelDescription.xml;
/// - `[T C P]`: the causality in each FMU ([`Fmu::ALL`] order: WmrTracking, WmrController,
///   WmrPlant): `p` parameter, `i` input, `o` output, `l` local, `_` not in that FMU;
/// - the type with its start value and unit;
/// - the validation rules ([`Rule`]), checked at fmi2ExitInitializationMode;
/// - where the value lives: `params.…` (a field of `Params`), `texts.…` (a String
///   parameter's text, in `core::access::Texts`), `inputs.…` (of the reference inputs),
///   `sample.…` or `summary.…` (computed, read only);
/// - what the value is computed from where it is an output ([`Sources`]): `known()` (only
///   ever a parameter or an input), `state(V)` (held between steps, starting as `V`),
///   `of![…]` (computed at each instant from those variables) or `rate(S, &[…])` (the time
///   derivative of the state `S`, computed from those); [`dependencies`] turns it into each
///   FMU's ModelStructure;
/// - the description, then `Fmu = "…"` where an FMU's own reads differently.
///
/// `declarations!(callback)` hands the rows to `callback` without the sources and the
/// per-FMU descriptions (what the places, slots and rules read), `declarations!(@all
/// callback)` with every column.
macro_rules! declarations {
    ($callback:ident) => {
        $crate::variables::declarations! { @rows [$crate::variables::without_sources] [$callback] }
    };
    (@all $callback:ident) => { $crate::variables::declarations! { @rows [$callback] [] } };
    (@rows [$($callback:tt)*] [$($first:tt)*]) => { $($callback)*! { $($first)*
// Var                vr  name                             T C P    type                                rules                                             place                          sources                                     description
// Parameters: controller selection and gains.
Controller          =  1, "controller",                    [p p _], enumeration("ControllerKind", 3),  [],                                               params.controller,             known(),                                    "Tracking controller";
K1                  =  2, "gains.k1",                      [p p _], real(2.0, "1/s"),                  [Positive],                                       params.gains.k1,               known(),                                    "Model-based gain k1 > 0 (eq. 5)";
K2                  =  3, "gains.k2",                      [p p _], real(8.0, "1"),                    [Positive, AtLeast(1.0)],                         params.gains.k2,               known(),                                    "Model-based gain k2 >= 1 (eq. 5)";
K3                  =  4, "gains.k3",                      [p p _], real(10.0, "1"),                   [Positive],                                       params.gains.k3,               known(),                                    "Model-based gain k3 > 0 (eq. 5)";
Rho1                =  5, "gains.rho1",                    [p p _], real(1.0, "1"),                    [Positive],                                       params.gains.rho1,             known(),                                    "Model-based gain rho1 > 0 (eq. 17)";
Rho2                =  6, "gains.rho2",                    [p p _], real(1.0, "1"),                    [Positive],                                       params.gains.rho2,             known(),                                    "Model-based gain rho2 > 0 (eq. 17)";
C1                  =  7, "backstepping.c1",               [p p _], real(5.0, "1/s"),                  [Positive],                                       params.backstepping.c1,        known(),                                    "Backstepping gain Kx = Ky";
C2                  =  8, "backstepping.c2",               [p p _], real(5.0, "1"),                    [Positive],                                       params.backstepping.c2,        known(),                                    "Backstepping heading gain";
Alpha1              =  9, "sliding_mode.alpha1",           [p p _], real(2.0, "1/s"),                  [Positive],                                       params.sliding_mode.alpha1,    known(),                                    "Sliding-mode linear gain of s1";
Alpha2              = 10, "sliding_mode.alpha2",           [p p _], real(2.0, "1/s"),                  [Positive],                                       params.sliding_mode.alpha2,    known(),                                    "Sliding-mode linear gain of s2";
Beta1               = 11, "sliding_mode.beta1",            [p p _], real(1.0, "1"),                    [Positive],                                       params.sliding_mode.beta1,     known(),                                    "Sliding-mode terminal gain of s1";
Beta2               = 12, "sliding_mode.beta2",            [p p _], real(1.0, "1"),                    [Positive],                                       params.sliding_mode.beta2,     known(),                                    "Sliding-mode terminal gain of s2";
P1                  = 13, "sliding_mode.p1",               [p p _], real(83.0, "1"),                   [Positive, RatioAtMost(Q1, 1.0, "0 < p/q <= 1")], params.sliding_mode.p1,        known(),                                    "Sliding-mode exponent numerator p1";
P2                  = 14, "sliding_mode.p2",               [p p _], real(83.0, "1"),                   [Positive, RatioAtMost(Q2, 1.0, "0 < p/q <= 1")], params.sliding_mode.p2,        known(),                                    "Sliding-mode exponent numerator p2";
Q1                  = 15, "sliding_mode.q1",               [p p _], real(85.0, "1"),                   [Positive],                                       params.sliding_mode.q1,        known(),                                    "Sliding-mode exponent denominator q1";
Q2                  = 16, "sliding_mode.q2",               [p p _], real(85.0, "1"),                   [Positive],                                       params.sliding_mode.q2,        known(),                                    "Sliding-mode exponent denominator q2";
// Parameters: limits.
VCm1                = 17, "limits.v_cm1",                  [p p _], real(1.5, "m/s"),                  [Positive],                                       params.limits.v_cm1,           known(),                                    "Linear speed limit |v| < v_cm1";
VCm2                = 18, "limits.v_cm2",                  [p p _], real(1.3, "m/s"),                  [Positive, Below(VCm1)],                          params.limits.v_cm2,           known(),                                    "Inner linear speed threshold v_cm2 < v_cm1";
WCm1                = 19, "limits.w_cm1",                  [p p _], real(1.0, "rad/s"),                [Positive],                                       params.limits.w_cm1,           known(),                                    "Angular speed limit |w| < w_cm1";
WCm2                = 20, "limits.w_cm2",                  [p p _], real(0.8, "rad/s"),                [Positive, Below(WCm1)],                          params.limits.w_cm2,           known(),                                    "Inner angular speed threshold w_cm2 < w_cm1";
Tau1Max             = 21, "limits.tau1_max",               [p p _], real(2.0, "N.m"),                  [Positive],                                       params.limits.tau1_max,        known(),                                    "Torque limit of wheel 1";
Tau2Max             = 22, "limits.tau2_max",               [p p _], real(2.0, "N.m"),                  [Positive],                                       params.limits.tau2_max,        known(),                                    "Torque limit of wheel 2";
// Parameters: robot.
Mass                = 23, "robot.m",                       [p p p], real(50.0, "kg"),                  [Positive],                                       params.robot.m,                known(),                                    "Robot mass in the controller's model (WmrTracking simulates plant.m)", Controller = "Robot mass in the controller's model (its inverse dynamics)", Plant = "Mass of the simulated robot";
Inertia             = 24, "robot.J",                       [p p p], real(5.4, "kg.m2"),                [Positive],                                       params.robot.j,                known(),                                    "Robot yaw inertia in the controller's model (WmrTracking simulates plant.J)", Controller = "Robot yaw inertia in the controller's model (its inverse dynamics)", Plant = "Yaw inertia of the simulated robot";
HalfTrack           = 25, "robot.l",                       [p p p], real(0.25, "m"),                   [Positive],                                       params.robot.l,                known(),                                    "Half the wheel track in the controller's model (WmrTracking simulates plant.l)", Controller = "Half the wheel track in the controller's model (its inverse dynamics)", Plant = "Half the wheel track of the simulated robot";
WheelRadius         = 26, "robot.r",                       [p p p], real(0.1, "m"),                    [Positive],                                       params.robot.r,                known(),                                    "Wheel radius in the controller's model (WmrTracking simulates plant.r)", Controller = "Wheel radius in the controller's model (its inverse dynamics)", Plant = "Wheel radius of the simulated robot";
// Parameters: the simulated robot, which may differ from the controller's model of it.
PlantMass           = 77, "plant.m",                       [p _ _], real(50.0, "kg"),                  [Positive],                                       params.plant.m,                known(),                                    "Mass of the simulated robot";
PlantInertia        = 78, "plant.J",                       [p _ _], real(5.4, "kg.m2"),                [Positive],                                       params.plant.j,                known(),                                    "Yaw inertia of the simulated robot";
PlantHalfTrack      = 79, "plant.l",                       [p _ _], real(0.25, "m"),                   [Positive],                                       params.plant.l,                known(),                                    "Half the wheel track of the simulated robot";
PlantWheelRadius    = 80, "plant.r",                       [p _ _], real(0.1, "m"),                    [Positive],                                       params.plant.r,                known(),                                    "Wheel radius of the simulated robot";
// Parameters: sensors. The controller acts on measurements rounded to these resolutions.
PositionResolution  = 81, "sensors.position_resolution",   [p p _], real(0.0, "m"),                    [AtLeast(0.0)],                                   params.sensors.position,       known(),                                    "Resolution of the measured x and y (0 = exact)";
HeadingResolution   = 82, "sensors.heading_resolution",    [p p _], real(0.0, "rad"),                  [AtLeast(0.0)],                                   params.sensors.heading,        known(),                                    "Resolution of the measured heading (0 = exact)";
SpeedResolution     = 83, "sensors.speed_resolution",      [p p _], real(0.0, "m/s"),                  [AtLeast(0.0)],                                   params.sensors.speed,          known(),                                    "Resolution of the measured speed v (0 = exact)";
TurnRateResolution  = 84, "sensors.turn_rate_resolution",  [p p _], real(0.0, "rad/s"),                [AtLeast(0.0)],                                   params.sensors.turn_rate,      known(),                                    "Resolution of the measured turn rate w (0 = exact)";
// Parameters: reference.
ReferenceSource     = 27, "reference.source",              [p p _], enumeration("ReferenceSource", 1), [],                                               params.reference.source,       known(),                                    "Reference velocities from the parameters below, from the inputs or from reference.table";
Vd0                 = 28, "reference.vd0",                 [p p _], real(0.2, "m/s"),                  [],                                               params.reference.vd0,          known(),                                    "Reference speed at t = 0";
Vd1                 = 29, "reference.vd1",                 [p p _], real(0.0, "m/s2"),                 [],                                               params.reference.vd1,          known(),                                    "Reference speed slope";
Wd0                 = 30, "reference.wd0",                 [p p _], real(0.1, "rad/s"),                [],                                               params.reference.wd0,          known(),                                    "Reference turn rate at t = 0";
Wd1                 = 31, "reference.wd1",                 [p p _], real(0.0, "rad/s2"),               [],                                               params.reference.wd1,          known(),                                    "Reference turn rate slope";
Xd0                 = 32, "reference.xd0",                 [p p _], real(0.0, "m"),                    [],                                               params.reference.xd0,          known(),                                    "Reference x at t = 0";
Yd0                 = 33, "reference.yd0",                 [p p _], real(0.0, "m"),                    [],                                               params.reference.yd0,          known(),                                    "Reference y at t = 0";
Thetad0             = 34, "reference.thetad0",             [p p _], real(-FRAC_PI_2, "rad"),           [],                                               params.reference.thetad0,      known(),                                    "Reference heading at t = 0 (from the y axis)";
ReferenceTable      = 85, "reference.table",               [p p _], string(""),                        [],                                               texts.reference_table,         known(),                                    "Reference samples when reference.source = table: one row per line, t vd wd or t vd wd vd_dot wd_dot (piecewise cubic Hermite between them; PCHIP without the slopes)";
// Parameters: initial state.
X0                  = 35, "initial.x0",                    [p _ p], real(-0.5, "m"),                   [],                                               params.initial.x0,             known(),                                    "Robot x at t = 0";
Y0                  = 36, "initial.y0",                    [p _ p], real(-0.5, "m"),                   [],                                               params.initial.y0,             known(),                                    "Robot y at t = 0";
Theta0              = 37, "initial.theta0",                [p _ p], real(-0.7, "rad"),                 [],                                               params.initial.theta0,         known(),                                    "Robot heading at t = 0 (from the y axis)";
V0                  = 38, "initial.v0",                    [p _ p], real(0.0, "m/s"),                  [AbsBelowWhen(VCm1, Controller, 3)],              params.initial.v0,             known(),                                    "Robot speed at t = 0";
W0                  = 39, "initial.w0",                    [p _ p], real(0.0, "rad/s"),                [AbsBelowWhen(WCm1, Controller, 3)],              params.initial.w0,             known(),                                    "Robot turn rate at t = 0";
// Parameters: simulation.
StepSize            = 40, "step_size",                     [p p p], real(0.01, "s"),                   [Positive],                                       params.step_size,              known(),                                    "Fixed internal Euler step";
SettlingBand        = 41, "settling_band",                 [p p _], real(0.02, "1"),                   [Positive, Fraction],                             params.settling_band,          known(),                                    "Settling band as a fraction of the initial error, in (0, 1)";
ActuatorSaturation  = 42, "actuator_saturation",           [p _ _], boolean(false),                    [],                                               params.actuator_saturation,    known(),                                    "When true the plant clips the applied torques to the limits";
// Inputs.
InputVd             = 43, "input.vd",                      [i i _], real(0.2, "m/s"),                  [],                                               inputs.vd,                     known(),                                    "Reference speed when reference.source = inputs";
InputWd             = 44, "input.wd",                      [i i _], real(0.1, "rad/s"),                [],                                               inputs.wd,                     known(),                                    "Reference turn rate when reference.source = inputs";
InputVdDot          = 45, "input.vd_dot",                  [i i _], real(0.0, "m/s2"),                 [],                                               inputs.vd_dot,                 known(),                                    "Time derivative of input.vd";
InputWdDot          = 46, "input.wd_dot",                  [i i _], real(0.0, "rad/s2"),               [],                                               inputs.wd_dot,                 known(),                                    "Time derivative of input.wd";
// Outputs: signals.
X                   = 47, "x",                             [o i o], output("m"),                       [],                                               sample.pose.x,                 state(X0),                                  "Robot x", Controller = "Measured robot x";
Y                   = 48, "y",                             [o i o], output("m"),                       [],                                               sample.pose.y,                 state(Y0),                                  "Robot y", Controller = "Measured robot y";
Theta               = 49, "theta",                         [o i o], output("rad"),                     [],                                               sample.pose.theta,             state(Theta0),                              "Robot heading (from the y axis)", Controller = "Measured robot heading (from the y axis)";
Xd                  = 50, "xd",                            [o o _], output("m"),                       [],                                               sample.reference_pose.x,       state(Xd0),                                 "Reference x";
Yd                  = 51, "yd",                            [o o _], output("m"),                       [],                                               sample.reference_pose.y,       state(Yd0),                                 "Reference y";
Thetad              = 52, "thetad",                        [o o _], output("rad"),                     [],                                               sample.reference_pose.theta,   state(Thetad0),                             "Reference heading";
Vd                  = 53, "vd",                            [o o _], output("m/s"),                     [],                                               sample.reference.vd,           of![ReferenceSource, Vd0, Vd1, InputVd, ReferenceTable], "Reference speed in use";
Wd                  = 54, "wd",                            [o o _], output("rad/s"),                   [],                                               sample.reference.wd,           of![ReferenceSource, Wd0, Wd1, InputWd, ReferenceTable], "Reference turn rate in use";
Xe                  = 55, "xe",                            [o o _], output("m"),                       [],                                               sample.error.xe,               of![X, Y, Theta, Xd, Yd],                   "Longitudinal tracking error (robot frame)";
Ye                  = 56, "ye",                            [o o _], output("m"),                       [],                                               sample.error.ye,               of![X, Y, Theta, Xd, Yd],                   "Lateral tracking error (robot frame)";
Thetae              = 57, "thetae",                        [o o _], output("rad"),                     [],                                               sample.error.thetae,           of![Theta, Thetad],                         "Heading error, wrapped to (-pi, pi]";
V                   = 58, "v",                             [o i o], output("m/s"),                     [],                                               sample.v,                      state(V0),                                  "Robot speed", Controller = "Measured robot speed";
W                   = 59, "w",                             [o i o], output("rad/s"),                   [],                                               sample.w,                      state(W0),                                  "Robot turn rate", Controller = "Measured robot turn rate";
Tau1                = 60, "tau1",                          [o o i], output("N.m"),                     [],                                               sample.torques.tau1,           of![..GUARD_INPUTS, ..TORQUE_INPUTS],       "Commanded torque of wheel 1", Plant = "Torque applied to wheel 1";
Tau2                = 61, "tau2",                          [o o i], output("N.m"),                     [],                                               sample.torques.tau2,           of![..GUARD_INPUTS, ..TORQUE_INPUTS],       "Commanded torque of wheel 2", Plant = "Torque applied to wheel 2";
// Locals: the robot's state derivatives, which Model Exchange integrates (the states are x, y, theta, v, w).
DerX                = 90, "der(x)",                        [l _ l], output("m/s"),                     [],                                               rate.pose.x,                   rate(X, &[Theta, V]),                       "Rate of x: -v sin(theta)";
DerY                = 91, "der(y)",                        [l _ l], output("m/s"),                     [],                                               rate.pose.y,                   rate(Y, &[Theta, V]),                       "Rate of y: v cos(theta)";
DerTheta            = 92, "der(theta)",                    [l _ l], output("rad/s"),                   [],                                               rate.pose.theta,               rate(Theta, &[W]),                          "Rate of theta: w";
DerV                = 93, "der(v)",                        [l _ l], output("m/s2"),                    [],                                               rate.v,                        rate(V, &[Tau1, Tau2, Mass, WheelRadius]),  "Rate of v: (tau1 + tau2) / (m r) of the simulated robot";
DerW                = 94, "der(w)",                        [l _ l], output("rad/s2"),                  [],                                               rate.w,                        rate(W, &[Tau1, Tau2, Inertia, HalfTrack, WheelRadius]), "Rate of w: (tau1 - tau2) l / (J r) of the simulated robot";
// Outputs: metrics.
XeMax               = 62, "metrics.xe_max",                [o o _], output("m"),                       [],                                               summary.xe_max,                of![Xe],                                    "max |xe| so far";
YeMax               = 63, "metrics.ye_max",                [o o _], output("m"),                       [],                                               summary.ye_max,                of![Ye],                                    "max |ye| so far";
ThetaeMax           = 64, "metrics.thetae_max",            [o o _], output("rad"),                     [],                                               summary.thetae_max,            of![Thetae],                                "max |thetae| so far";
VMax                = 65, "metrics.v_max",                 [o o _], output("m/s"),                     [],                                               summary.v_max,                 of![V],                                     "max |v| so far";
WMax                = 66, "metrics.w_max",                 [o o _], output("rad/s"),                   [],                                               summary.w_max,                 of![W],                                     "max |w| so far";
Tau1Peak            = 67, "metrics.tau1_max",              [o o _], output("N.m"),                     [],                                               summary.tau1_max,              of![Tau1],                                  "max |tau1| so far";
Tau2Peak            = 68, "metrics.tau2_max",              [o o _], output("N.m"),                     [],                                               summary.tau2_max,              of![Tau2],                                  "max |tau2| so far";
SettlingTime        = 69, "metrics.settling_time",         [o o _], output("s"),                       [],                                               summary.settling_time,         of![Xe, Ye, Thetae, SettlingBand],          "Settling time max(ts_xe, ts_ye, ts_thetae); the current time while unsettled";
SettlingTimeXe      = 70, "metrics.settling_time_xe",      [o o _], output("s"),                       [],                                               summary.settling_xe.time,      of![Xe, Ye, SettlingBand],                  "Settling time of xe";
SettlingTimeYe      = 71, "metrics.settling_time_ye",      [o o _], output("s"),                       [],                                               summary.settling_ye.time,      of![Xe, Ye, SettlingBand],                  "Settling time of ye";
SettlingTimeThetae  = 72, "metrics.settling_time_thetae",  [o o _], output("s"),                       [],                                               summary.settling_thetae.time,  of![Thetae, SettlingBand],                  "Settling time of thetae";
BandRatio           = 73, "metrics.band_ratio",            [o o _], output("1"),                       [],                                               summary.band_ratio,            of![Xe, Ye, Thetae, SettlingBand],          "max over xe, ye, thetae of |e| / band now (<= 1 inside every band)";
Settled             = 74, "metrics.settled",               [o o _], boolean_output(),                  [],                                               summary.settled,               of![Xe, Ye, Thetae, SettlingBand],          "All three errors are inside their bands now";
TorqueLimitExceeded = 75, "metrics.torque_limit_exceeded", [o o _], boolean_output(),                  [],                                               summary.torque_limit_exceeded, of![Tau1Peak, Tau2Peak, Tau1Max, Tau2Max],  "Some |tau_i| so far exceeded limits.tau_i_max";
GuardSteps          = 76, "metrics.guard_steps",           [o o _], integer_output(),                  [],                                               summary.guard_steps,           of![..GUARD_INPUTS],                        "Steps where the discrete-time velocity guard limited the acceleration";
    } };
}
// For the crate's other consumers; build.rs calls the macro in this file only.
#[allow(unused_imports)]
pub(crate) use declarations;

/// Hands the rows without the sources and the per-FMU descriptions to `$callback`.
#[allow(unused_macros)]
macro_rules! without_sources {
    ($callback:ident $( $var:ident = $vr:literal, $name:literal, [$($role:tt)*], $kind:expr,
        [$($rule:expr),*], $src:ident $(. $field:ident)+, $sources:expr, $description:literal
        $(, $fmu:ident = $own:literal)*; )*) => {
        $callback! { $( $var = $vr, $name, [$($role)*], $kind, [$($rule),*], $src $(. $field)+,
            $description; )* }
    };
}
#[allow(unused_imports)]
pub(crate) use without_sources;

/// One FMU the declarations can describe.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Fmu {
    /// Controller and plant in one (the FMU built today).
    Tracking,
    /// The controller alone: the robot's state in, torques, errors and metrics out.
    Controller,
    /// The plant alone: torques in, the robot's state out.
    Plant,
}

impl Fmu {
    /// Every FMU, in the order of the table's `[T C P]` column.
    pub const ALL: [Fmu; 3] = [Fmu::Tracking, Fmu::Controller, Fmu::Plant];

    /// The modelDescription's `description`.
    pub const fn description(self) -> &'static str {
        match self {
            Fmu::Tracking => {
                "Wheeled mobile robot tracking a trajectory under velocity and torque limits \
                 (Luo et al., model-based parameter optimisation), with backstepping and \
                 sliding-mode baselines"
            }
            Fmu::Controller => {
                "The tracking controller of WmrTracking alone: the robot's state in, the \
                 torques, errors, reference and metrics out"
            }
            Fmu::Plant => "The robot of WmrTracking alone: the torques in, its state out",
        }
    }

    /// The model identifier (also the shared library's name).
    pub const fn model_identifier(self) -> &'static str {
        match self {
            Fmu::Tracking => "WmrTracking",
            Fmu::Controller => "WmrController",
            Fmu::Plant => "WmrPlant",
        }
    }
}

impl Fmu {
    /// Whether the FMU has the Model Exchange interface besides Co-Simulation: its
    /// continuous states are the variables its [`derivatives`] are the rates of.
    pub const fn has_model_exchange(self) -> bool {
        matches!(self, Fmu::Plant | Fmu::Tracking)
    }

    /// Whether the FMU gives the analytic Jacobian of its derivatives and outputs
    /// (directional and adjoint derivatives), in both interfaces.
    pub const fn provides_directional_derivatives(self) -> bool {
        matches!(self, Fmu::Plant)
    }
}

/// The derivatives `fmu` declares, each with the state it is the rate of, in table order:
/// the order of Model Exchange's continuous-state vector.
pub fn derivatives(fmu: Fmu) -> impl Iterator<Item = (Variable, Var)> {
    table(fmu).filter_map(|v| match v.sources {
        Sources::Derivative(state, _) => Some((v, state)),
        _ => None,
    })
}

/// FMI 2.0 causality.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    Input,
    Output,
    /// A value of the model that is no output (the state derivatives).
    Local,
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
    /// A String parameter; its value lives in the instance's texts (`core::access::Texts`),
    /// not in a [`Value`].
    String {
        start: &'static str,
    },
}

/// A validation rule of a Real parameter. Every Real parameter must also be finite.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Rule {
    /// `> 0` ("must be positive"); the description's `min` is 0.
    Positive,
    /// `>= bound` ("must be >= 1"); the description's `min` is the bound.
    AtLeast(f64),
    /// `< 1`, for a value also positive ("must be in (0, 1)").
    Fraction,
    /// `< other` ("must be below limits.v_cm1 = 1.5").
    Below(Var),
    /// `self / other <= max`, worded by the phrase ("must satisfy 0 < p/q <= 1").
    RatioAtMost(Var, f64, &'static str),
    /// `|self| < other` while the enumeration `when` has the item `value`.
    AbsBelowWhen(Var, Var, i32),
}

impl Rule {
    /// Whether the rule involves another variable (checked after every variable's own rules).
    pub const fn other(&self) -> Option<Var> {
        match *self {
            Rule::Below(other) | Rule::RatioAtMost(other, ..) | Rule::AbsBelowWhen(other, ..) => {
                Some(other)
            }
            _ => None,
        }
    }
}

/// A value of any FMI type this FMU has (Enumerations are Integers).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
}

/// One row of the table, as the monolithic FMU (WmrTracking) declares it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Variable {
    pub var: Var,
    pub name: &'static str,
    pub causality: Causality,
    pub kind: Kind,
    pub rules: &'static [Rule],
    /// What the value is computed from where it is an output.
    pub sources: Sources,
    /// The description (in WmrTracking, and in any FMU without its own).
    pub description: &'static str,
    /// The FMUs that describe it in their own words.
    pub own_descriptions: &'static [(Fmu, &'static str)],
    /// The causality in each FMU of [`Fmu::ALL`], `None` where it is not a variable.
    pub roles: [Option<Causality>; 3],
}

/// What a variable is computed from where it is an output (the table's sources column).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Sources {
    /// Nothing: it is a parameter or an input wherever it is declared.
    Known,
    /// A state, held between steps (no instantaneous dependency), that starts equal to this
    /// parameter.
    State(Var),
    /// Computed at every instant from these variables (groups of them).
    Of(&'static [&'static [Var]]),
    /// The time derivative of the state `Var` (a continuous state of Model Exchange),
    /// computed at every instant from these variables.
    Derivative(Var, &'static [Var]),
}

/// When an unknown's dependencies hold: FMI's initial unknowns (Initialization Mode, whose
/// knowns are the inputs and the parameters, `initial = "exact"`) or its outputs at
/// communication points (whose knowns are the inputs).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Phase {
    Initialization,
    CommunicationPoint,
    /// Model Exchange's continuous-time evaluation, whose knowns are the inputs and the
    /// continuous states.
    ContinuousTime,
}

/// How a known enters an unknown (FMI's `dependenciesKind`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DependencyKind {
    /// Any function of it (`dependent`).
    Dependent,
    /// The unknown is the known itself, a constant factor 1 (`constant`).
    Constant,
}

/// The knowns the output or derivative `unknown` of `fmu` depends on during `phase`, with how, in table
/// order (which is every FMU's modelDescription order); empty where it depends on none. The
/// table's sources are followed through the other outputs to the knowns of `fmu`: an input
/// in either phase, a parameter in Initialization Mode; a state stops the search at a
/// communication point, stands for its start parameter during initialisation and is itself
/// the known in continuous time.
///
/// # Panics
///
/// If `unknown` is not an output of `fmu`, or the table's sources reach a variable `fmu`
/// lacks or go round in a circle (errors of the table, caught when build.rs runs).
pub fn dependencies(fmu: Fmu, unknown: Var, phase: Phase) -> Vec<(Var, DependencyKind)> {
    let v = row(unknown);
    assert!(
        matches!(
            v.roles[fmu as usize],
            Some(Causality::Output | Causality::Local)
        ),
        "{} is not an output or local of {}",
        v.name,
        fmu.model_identifier()
    );
    let mut found = vec![None; VARIABLES.len()];
    follow(fmu, phase, v, true, 0, &mut found);
    VARIABLES
        .iter()
        .zip(found)
        .filter_map(|(v, kind)| kind.map(|k| (v.var, k)))
        .collect()
}

/// Records the knowns behind the output `v` into `found` (by row); `identity` while every
/// step so far passed the value on unchanged (a state's start).
fn follow(
    fmu: Fmu,
    phase: Phase,
    v: &Variable,
    identity: bool,
    depth: usize,
    found: &mut [Option<DependencyKind>],
) {
    assert!(
        depth <= VARIABLES.len(),
        "the sources of {} go round in a circle",
        v.name
    );
    let mut visit = |source: Var, identity: bool| {
        let s = row(source);
        let index = usize::from(ROW_OF_VR[source as usize]);
        let kind = if identity {
            DependencyKind::Constant
        } else {
            DependencyKind::Dependent
        };
        let known = match s.roles[fmu as usize] {
            None => panic!(
                "{} depends on {}, which {} lacks",
                v.name,
                s.name,
                fmu.model_identifier()
            ),
            Some(Causality::Input) => true,
            Some(Causality::Parameter) => phase == Phase::Initialization,
            Some(Causality::Output | Causality::Local) => {
                follow(fmu, phase, s, identity, depth + 1, found);
                false
            }
        };
        if known && found[index] != Some(DependencyKind::Dependent) {
            found[index] = Some(kind);
        }
    };
    match v.sources {
        Sources::Known => panic!("the output {} has no sources", v.name),
        Sources::State(start) => match phase {
            Phase::Initialization => visit(start, identity),
            Phase::CommunicationPoint => {}
            Phase::ContinuousTime => {
                let index = usize::from(ROW_OF_VR[v.var as usize]);
                if found[index] != Some(DependencyKind::Dependent) {
                    found[index] = Some(if identity {
                        DependencyKind::Constant
                    } else {
                        DependencyKind::Dependent
                    });
                }
            }
        },
        Sources::Of(groups) => {
            for source in groups.iter().flat_map(|group| group.iter()) {
                visit(*source, false);
            }
        }
        Sources::Derivative(_, sources) => {
            for source in sources {
                visit(*source, false);
            }
        }
    }
}

impl Variable {
    pub fn value_reference(&self) -> u32 {
        self.var as u32
    }

    /// The start value, if it has one (a String's is [`Variable::start_text`]).
    pub fn start(&self) -> Option<Value> {
        match self.kind {
            Kind::Real { start, .. } => start.map(Value::Real),
            Kind::Integer { start } => start.map(Value::Integer),
            Kind::Boolean { start } => start.map(Value::Boolean),
            Kind::Enumeration { start, .. } => Some(Value::Integer(start)),
            Kind::String { .. } => None,
        }
    }

    /// The start value of a String variable.
    pub fn start_text(&self) -> Option<&'static str> {
        match self.kind {
            Kind::String { start } => Some(start),
            _ => None,
        }
    }

    /// This row as `fmu` declares it, if it is one of its variables: its causality there, no
    /// start value where it is an output, and 0 where a signal another FMU computes is an
    /// input (FMI 2.0 needs an input's start; the master sets it before initialisation).
    pub fn in_fmu(&self, fmu: Fmu) -> Option<Variable> {
        let causality = self.roles[fmu as usize]?;
        let mut row = *self;
        row.causality = causality;
        if let Some((_, own)) = self.own_descriptions.iter().find(|(f, _)| *f == fmu) {
            row.description = own;
        }
        if let (Causality::Input, Kind::Real { start, .. }) = (causality, &mut row.kind) {
            start.get_or_insert(0.0);
        }
        if matches!(causality, Causality::Output | Causality::Local) {
            row.kind = match row.kind {
                Kind::Real { unit, min, max, .. } => Kind::Real {
                    start: None,
                    unit,
                    min,
                    max,
                },
                Kind::Integer { .. } => Kind::Integer { start: None },
                Kind::Boolean { .. } => Kind::Boolean { start: None },
                enumeration => enumeration,
            };
        }
        Some(row)
    }
}

/// The variables of `fmu`, in modelDescription order.
pub fn table(fmu: Fmu) -> impl Iterator<Item = Variable> {
    VARIABLES.iter().filter_map(move |v| v.in_fmu(fmu))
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
            (
                "table",
                3,
                "Piecewise cubic Hermite through the samples of reference.table",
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

/// The value reference of FMI 3.0's independent variable `time`, which FMI 3.0 descriptions
/// declare besides the table (no row of the table has it).
pub const TIME_VR: u32 = 0;

/// (unit, display unit, factor): the display units FMI 3.0 descriptions declare (a value in
/// the display unit is `factor` times the value in the unit).
pub const DISPLAY_UNITS: &[(&str, &str, f64)] = &[
    ("rad", "deg", 180.0 / std::f64::consts::PI),
    ("rad/s", "deg/s", 180.0 / std::f64::consts::PI),
    ("rad/s2", "deg/s2", 180.0 / std::f64::consts::PI),
];

// The sources column's constructors.

const fn known() -> Sources {
    Sources::Known
}

const fn state(start: Var) -> Sources {
    Sources::State(start)
}

const fn rate(state: Var, sources: &'static [Var]) -> Sources {
    Sources::Derivative(state, sources)
}

/// `of![A, B]`, `of![..GROUP, A]`: computed from these variables and groups of them.
macro_rules! of {
    ($(..$group:ident),+ $(, $var:ident)*) => {
        Sources::Of(&[$($group,)+ &[$($var),*]])
    };
    ($($var:ident),+) => {
        Sources::Of(&[&[$($var),+]])
    };
}

/// What the model-based law and its velocity guard read: the measured state,
/// the reference pose and velocities with their source and slopes, the selected controller,
/// its gains, the velocity limits, the step and the sensors' resolutions.
#[rustfmt::skip]
const GUARD_INPUTS: &[Var] = {
    use Var::*;
    &[
        X, Y, Theta, V, W, Xd, Yd, Thetad, Vd, Wd, InputVdDot, InputWdDot, ReferenceSource, Vd1,
        Wd1, ReferenceTable, Controller, K1, K2, K3, Rho1, Rho2, VCm1, VCm2, WCm1, WCm2, StepSize,
        PositionResolution, HeadingResolution, SpeedResolution, TurnRateResolution,
    ]
};

/// What a commanded torque reads beyond that: the baselines' gains and the controller's model
/// of the robot (the inverse dynamics (32)).
#[rustfmt::skip]
const TORQUE_INPUTS: &[Var] = {
    use Var::*;
    &[
        C1, C2, Alpha1, Alpha2, Beta1, Beta2, P1, P2, Q1, Q2, Mass, Inertia, HalfTrack,
        WheelRadius,
    ]
};

// The type column's constructors.

const fn real(start: f64, unit: &'static str) -> Kind {
    Kind::Real {
        start: Some(start),
        unit: Some(unit),
        min: None,
        max: None,
    }
}

const fn output(unit: &'static str) -> Kind {
    Kind::Real {
        start: None,
        unit: Some(unit),
        min: None,
        max: None,
    }
}

const fn enumeration(declared_type: &'static str, start: i32) -> Kind {
    Kind::Enumeration {
        declared_type,
        start,
    }
}

const fn string(start: &'static str) -> Kind {
    Kind::String { start }
}

const fn boolean(start: bool) -> Kind {
    Kind::Boolean { start: Some(start) }
}

const fn boolean_output() -> Kind {
    Kind::Boolean { start: None }
}

const fn integer_output() -> Kind {
    Kind::Integer { start: None }
}

/// The description's `min`: the largest lower bound the rules give.
const fn with_min(kind: Kind, rules: &[Rule]) -> Kind {
    let Kind::Real {
        start, unit, max, ..
    } = kind
    else {
        return kind;
    };
    let mut min: Option<f64> = None;
    let mut i = 0;
    while i < rules.len() {
        let bound = match rules[i] {
            Rule::Positive | Rule::Fraction => Some(0.0),
            Rule::AtLeast(bound) => Some(bound),
            _ => None,
        };
        if let Some(b) = bound {
            min = match min {
                Some(m) if m >= b => Some(m),
                _ => Some(b),
            };
        }
        i += 1;
    }
    Kind::Real {
        start,
        unit,
        min,
        max,
    }
}

/// Every declared variable is one of the monolithic FMU's.
const fn monolithic(role: Option<Causality>) -> Causality {
    match role {
        Some(c) => c,
        None => panic!("every declared variable belongs to WmrTracking"),
    }
}

macro_rules! role {
    (p) => {
        Some(Causality::Parameter)
    };
    (i) => {
        Some(Causality::Input)
    };
    (o) => {
        Some(Causality::Output)
    };
    (l) => {
        Some(Causality::Local)
    };
    (_) => {
        None
    };
}

/// The callback that makes [`Var`] and [`VARIABLES`].
macro_rules! define_variables {
    ($( $var:ident = $vr:literal, $name:literal, [$t:tt $c:tt $p:tt], $kind:expr,
        [$($rule:expr),*], $src:ident $(. $field:ident)+, $sources:expr, $description:literal
        $(, $fmu:ident = $own:literal)*; )*) => {
        /// A model variable; its value reference is `self as u32`.
        #[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
        #[repr(u32)]
        pub enum Var {
            $( $var = $vr, )*
        }

        /// Every variable, in modelDescription order. Start values are the paper's circle
        /// scenario.
        pub const VARIABLES: &[Variable] = {
            use std::f64::consts::FRAC_PI_2;
            use Rule::*;
            use Var::*;
            &[ $( Variable {
                var: Var::$var,
                name: $name,
                causality: monolithic(role!($t)),
                kind: with_min($kind, &[$($rule),*]),
                rules: &[$($rule),*],
                sources: $sources,
                description: $description,
                own_descriptions: &[$( (Fmu::$fmu, $own) ),*],
                roles: [role!($t), role!($c), role!($p)],
            }, )* ]
        };
    };
}

declarations!(@all define_variables);

/// One past the largest value reference.
const VR_END: usize = {
    let mut end = 0;
    let mut i = 0;
    while i < VARIABLES.len() {
        let vr = VARIABLES[i].var as usize;
        if vr >= end {
            end = vr + 1;
        }
        i += 1;
    }
    end
};

/// The row index of each value reference (`u8::MAX` where none); value references stay
/// stable when rows are added in the middle of the table, so they are not the row order.
const ROW_OF_VR: [u8; VR_END] = {
    assert!(VARIABLES.len() < u8::MAX as usize);
    let mut rows = [u8::MAX; VR_END];
    let mut i = 0;
    while i < VARIABLES.len() {
        let vr = VARIABLES[i].var as usize;
        assert!(rows[vr] == u8::MAX, "value references are unique");
        rows[vr] = i as u8;
        i += 1;
    }
    rows
};

/// The row of a value reference, if any.
pub fn variable(value_reference: u32) -> Option<&'static Variable> {
    let row = *ROW_OF_VR.get(usize::try_from(value_reference).ok()?)?;
    VARIABLES.get(usize::from(row))
}

/// The variable `value_reference` as `fmu` declares it ([`Variable::in_fmu`]), if it is one
/// of its variables: every FMU's rows are made once, so a getter or setter called at every
/// step looks its variables up without copying or rewriting a row.
pub fn declared(fmu: Fmu, value_reference: u32) -> Option<&'static Variable> {
    static DECLARED: std::sync::OnceLock<[Vec<Option<Variable>>; 3]> = std::sync::OnceLock::new();
    let rows = DECLARED.get_or_init(|| {
        Fmu::ALL.map(|fmu| {
            (0..VR_END as u32)
                .map(|vr| variable(vr).and_then(|v| v.in_fmu(fmu)))
                .collect()
        })
    });
    rows[fmu as usize]
        .get(usize::try_from(value_reference).ok()?)?
        .as_ref()
}

/// The row of `var`.
pub fn row(var: Var) -> &'static Variable {
    variable(var as u32).expect("every Var is declared")
}

/// A place that holds a variable's value: read as a [`Value`], written from one.
pub trait Slot {
    /// The value, in its FMI type.
    fn get(&self) -> Value;
    /// Stores `value`; false (and nothing stored) when it is not of this slot's type or range.
    fn set(&mut self, value: Value) -> bool;
}

impl Slot for f64 {
    fn get(&self) -> Value {
        Value::Real(*self)
    }

    fn set(&mut self, value: Value) -> bool {
        match value {
            Value::Real(x) => {
                *self = x;
                true
            }
            _ => false,
        }
    }
}

impl Slot for bool {
    fn get(&self) -> Value {
        Value::Boolean(*self)
    }

    fn set(&mut self, value: Value) -> bool {
        match value {
            Value::Boolean(b) => {
                *self = b;
                true
            }
            _ => false,
        }
    }
}

/// A count, reported as an FMI Integer that saturates at `i32::MAX`.
impl Slot for u32 {
    fn get(&self) -> Value {
        Value::Integer(i32::try_from(*self).unwrap_or(i32::MAX))
    }

    fn set(&mut self, _: Value) -> bool {
        false
    }
}
