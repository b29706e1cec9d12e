//! Kanayama's kinematic backstepping law (MODEL.md §5), `Kx = Ky = c1`, `Kθ = c2`.
#![forbid(unsafe_code)]

use super::controller::ControlInput;
use super::maths;
use super::params::BacksteppingGains;

/// Commanded `(v_c, ω_c)`.
pub fn velocity_command(gains: &BacksteppingGains, input: &ControlInput) -> (f64, f64) {
    let e = input.error;
    let vd = input.reference.vd;
    let v_c = vd * maths::cos(e.thetae) + gains.c1 * e.xe;
    let w_c = input.reference.wd + vd * (gains.c1 * e.ye + gains.c2 * maths::sin(e.thetae));
    (v_c, w_c)
}
