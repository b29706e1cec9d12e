//! Fast terminal sliding mode (MODEL.md §5): surfaces `s1 = xe`, `s2 = θe + atan(vd·ye)`.
#![forbid(unsafe_code)]

use super::controller::ControlInput;
use super::maths;
use super::params::SlidingModeGains;

/// Smallest magnitude allowed for the denominator `1 + Q·xe`.
const MIN_DENOMINATOR: f64 = 1e-6;

/// `sign(s)·|s|^a`, never a power of a negative base.
pub fn sig(s: f64, a: f64) -> f64 {
    if s == 0.0 {
        0.0
    } else {
        s.signum() * maths::powf(s.abs(), a)
    }
}

/// Commanded `(v_c, ω_c)`.
pub fn velocity_command(gains: &SlidingModeGains, input: &ControlInput) -> (f64, f64) {
    let e = input.error;
    let r = input.reference;
    let s1 = e.xe;
    let s2 = e.thetae + maths::atan(r.vd * e.ye);
    let scale = 1.0 + (r.vd * e.ye).powi(2);
    let q = r.vd / scale;
    let p = e.ye / scale;
    let reach2 = gains.alpha2 * s2 + gains.beta2 * sig(s2, gains.p2 / gains.q2);
    let mut denominator = 1.0 + q * e.xe;
    if denominator.abs() < MIN_DENOMINATOR {
        // Keep the sign so the command stays continuous from the side it came from.
        denominator = MIN_DENOMINATOR.copysign(denominator);
    }
    let w_c = (r.wd + q * r.vd * maths::sin(e.thetae) + p * r.vd_dot + reach2) / denominator;
    let reach1 = gains.alpha1 * s1 + gains.beta1 * sig(s1, gains.p1 / gains.q1);
    let v_c = w_c * e.ye + r.vd * maths::cos(e.thetae) + reach1;
    (v_c, w_c)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sig_is_odd_and_finite() {
        let a = 83.0 / 85.0;
        assert_eq!(sig(0.0, a), 0.0);
        assert!((sig(-0.5, a) + sig(0.5, a)).abs() < 1e-15);
        assert!(sig(-0.5, a).is_finite());
    }
}
