//! Where each variable of the table lives: a field of the parameters, an input, or a value
//! computed from the current sample and metrics (Reference-FMUs' per-getter `switch`).
#![forbid(unsafe_code)]

use super::variables::Var;
use crate::model::metrics::Summary;
use crate::model::params::Params;
use crate::model::reference::ReferenceVelocity;
use crate::model::simulation::Sample;

/// The Real parameter behind `var`, if it is one.
pub fn real_parameter(params: &mut Params, var: Var) -> Option<&mut f64> {
    let p = params;
    Some(match var {
        Var::K1 => &mut p.gains.k1,
        Var::K2 => &mut p.gains.k2,
        Var::K3 => &mut p.gains.k3,
        Var::Rho1 => &mut p.gains.rho1,
        Var::Rho2 => &mut p.gains.rho2,
        Var::C1 => &mut p.backstepping.c1,
        Var::C2 => &mut p.backstepping.c2,
        Var::Alpha1 => &mut p.sliding_mode.alpha1,
        Var::Alpha2 => &mut p.sliding_mode.alpha2,
        Var::Beta1 => &mut p.sliding_mode.beta1,
        Var::Beta2 => &mut p.sliding_mode.beta2,
        Var::P1 => &mut p.sliding_mode.p1,
        Var::P2 => &mut p.sliding_mode.p2,
        Var::Q1 => &mut p.sliding_mode.q1,
        Var::Q2 => &mut p.sliding_mode.q2,
        Var::VCm1 => &mut p.limits.v_cm1,
        Var::VCm2 => &mut p.limits.v_cm2,
        Var::WCm1 => &mut p.limits.w_cm1,
        Var::WCm2 => &mut p.limits.w_cm2,
        Var::Tau1Max => &mut p.limits.tau1_max,
        Var::Tau2Max => &mut p.limits.tau2_max,
        Var::Mass => &mut p.robot.m,
        Var::Inertia => &mut p.robot.j,
        Var::HalfTrack => &mut p.robot.l,
        Var::WheelRadius => &mut p.robot.r,
        Var::Vd0 => &mut p.reference.vd0,
        Var::Vd1 => &mut p.reference.vd1,
        Var::Wd0 => &mut p.reference.wd0,
        Var::Wd1 => &mut p.reference.wd1,
        Var::Xd0 => &mut p.reference.xd0,
        Var::Yd0 => &mut p.reference.yd0,
        Var::Thetad0 => &mut p.reference.thetad0,
        Var::X0 => &mut p.initial.x0,
        Var::Y0 => &mut p.initial.y0,
        Var::Theta0 => &mut p.initial.theta0,
        Var::V0 => &mut p.initial.v0,
        Var::W0 => &mut p.initial.w0,
        Var::StepSize => &mut p.step_size,
        Var::SettlingBand => &mut p.settling_band,
        _ => return None,
    })
}

/// The Real input behind `var`, if it is one.
pub fn real_input(inputs: &mut ReferenceVelocity, var: Var) -> Option<&mut f64> {
    Some(match var {
        Var::InputVd => &mut inputs.vd,
        Var::InputWd => &mut inputs.wd,
        Var::InputVdDot => &mut inputs.vd_dot,
        Var::InputWdDot => &mut inputs.wd_dot,
        _ => return None,
    })
}

/// The Real output `var` of the current sample, if it is one.
pub fn real_output(sample: &Sample, summary: &Summary, var: Var) -> Option<f64> {
    let s = sample;
    Some(match var {
        Var::X => s.pose.x,
        Var::Y => s.pose.y,
        Var::Theta => s.pose.theta,
        Var::Xd => s.reference_pose.x,
        Var::Yd => s.reference_pose.y,
        Var::Thetad => s.reference_pose.theta,
        Var::Vd => s.reference.vd,
        Var::Wd => s.reference.wd,
        Var::Xe => s.error.xe,
        Var::Ye => s.error.ye,
        Var::Thetae => s.error.thetae,
        Var::V => s.v,
        Var::W => s.w,
        Var::Tau1 => s.torques.tau1,
        Var::Tau2 => s.torques.tau2,
        Var::XeMax => summary.xe_max,
        Var::YeMax => summary.ye_max,
        Var::ThetaeMax => summary.thetae_max,
        Var::VMax => summary.v_max,
        Var::WMax => summary.w_max,
        Var::Tau1Peak => summary.tau1_max,
        Var::Tau2Peak => summary.tau2_max,
        Var::SettlingTime => summary.settling_time,
        Var::SettlingTimeXe => summary.settling_xe.time,
        Var::SettlingTimeYe => summary.settling_ye.time,
        Var::SettlingTimeThetae => summary.settling_thetae.time,
        Var::BandRatio => summary.band_ratio,
        _ => return None,
    })
}

/// The Boolean output `var`, if it is one.
pub fn boolean_output(params: &Params, summary: &Summary, var: Var) -> Option<bool> {
    Some(match var {
        Var::Settled => summary.settled,
        Var::TorqueLimitExceeded => {
            summary.tau1_max > params.limits.tau1_max || summary.tau2_max > params.limits.tau2_max
        }
        _ => return None,
    })
}
