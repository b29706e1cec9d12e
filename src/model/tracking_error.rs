//! Tracking errors in the robot frame (6) and their exact rates (7).
#![forbid(unsafe_code)]

use std::f64::consts::PI;

use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use super::maths;
use super::plant::Pose;

/// `[xe, ye, θe]` with θe wrapped to (−π, π].
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct TrackingError {
    /// Longitudinal error (m).
    pub xe: f64,
    /// Lateral error (m).
    pub ye: f64,
    /// Heading error (rad).
    pub thetae: f64,
}

/// Wraps an angle to (−π, π].
pub fn wrap_angle(angle: f64) -> f64 {
    let wrapped = angle - 2.0 * PI * maths::floor((angle + PI) / (2.0 * PI));
    // floor puts −π in range and +π out of it; the convention here is the reverse.
    if wrapped <= -PI {
        wrapped + 2.0 * PI
    } else {
        wrapped
    }
}

impl TrackingError {
    /// Errors (6) of the robot `q` against the reference `qd`: the position difference
    /// rotated into the robot frame; the heading difference is (6)'s identity row.
    // (6)'s whole 3×3 product gives the same bits but multiplies by its zeros every step:
    // 12 instructions a step more (callgrind), so only the rotation block is a matrix.
    pub fn between(q: &Pose, qd: &Pose) -> Self {
        Self::between_at(q, q.heading(), qd)
    }

    /// [`TrackingError::between`] with the robot's [`Pose::heading`] already at hand.
    pub fn between_at(q: &Pose, (sin, cos): (f64, f64), qd: &Pose) -> Self {
        let rotation = Matrix2::new(-sin, cos, -cos, -sin);
        let e = rotation * Vector2::new(qd.x - q.x, qd.y - q.y);
        Self {
            xe: e.x,
            ye: e.y,
            thetae: wrap_angle(qd.theta - q.theta),
        }
    }

    /// Exact rates (7) for robot velocities `v, w` and reference velocities `vd, wd`.
    pub fn rate(&self, v: f64, w: f64, vd: f64, wd: f64) -> Self {
        Self {
            xe: self.ye * w - v + vd * maths::cos(self.thetae),
            ye: -self.xe * w + vd * maths::sin(self.thetae),
            thetae: wd - w,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;
    use proptest::prelude::*;

    #[test]
    fn paper_initial_errors() {
        let q = Pose {
            x: -0.5,
            y: -0.5,
            theta: -0.7,
        };
        let qd = Pose {
            x: 0.0,
            y: 0.0,
            theta: -PI / 2.0,
        };
        let e = TrackingError::between(&q, &qd);
        assert_relative_eq!(e.xe, 0.7045, epsilon = 1e-4);
        assert_relative_eq!(e.ye, -0.0603, epsilon = 1e-4);
        assert_relative_eq!(e.thetae, -0.8708, epsilon = 1e-4);
    }

    #[test]
    fn wrap_is_half_open() {
        assert_relative_eq!(wrap_angle(PI), PI);
        assert_relative_eq!(wrap_angle(-PI), PI);
        assert_relative_eq!(wrap_angle(3.0 * PI), PI, epsilon = 1e-12);
        assert_relative_eq!(wrap_angle(0.5), 0.5);
        assert_relative_eq!(wrap_angle(-7.0), -7.0 + 2.0 * PI, epsilon = 1e-12);
    }

    proptest! {
        /// (7) agrees with a central finite difference of (6) along the true motion.
        #[test]
        fn rates_match_finite_difference(
            x in -2.0..2.0f64, y in -2.0..2.0f64, th in -3.0..3.0f64,
            xd in -2.0..2.0f64, yd in -2.0..2.0f64, thd in -3.0..3.0f64,
            v in -1.5..1.5f64, w in -1.0..1.0f64, vd in -1.0..1.0f64, wd in -1.0..1.0f64,
        ) {
            let q = Pose { x, y, theta: th };
            let qd = Pose { x: xd, y: yd, theta: thd };
            let e = TrackingError::between(&q, &qd);
            prop_assume!(e.thetae.abs() < 3.0); // keep the wrap away from the stencil
            let h = 1e-6;
            let fwd = TrackingError::between(&q.advanced(v, w, h), &qd.advanced(vd, wd, h));
            let bwd = TrackingError::between(&q.advanced(v, w, -h), &qd.advanced(vd, wd, -h));
            let rate = e.rate(v, w, vd, wd);
            prop_assert!(((fwd.xe - bwd.xe) / (2.0 * h) - rate.xe).abs() < 1e-5);
            prop_assert!(((fwd.ye - bwd.ye) / (2.0 * h) - rate.ye).abs() < 1e-5);
            prop_assert!(((fwd.thetae - bwd.thetae) / (2.0 * h) - rate.thetae).abs() < 1e-5);
        }
    }
}
