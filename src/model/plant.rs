//! The differential-drive robot: kinematics (1), dynamics (16) and inverse dynamics (32).
#![forbid(unsafe_code)]

use nalgebra::{Matrix2, Vector2};
use serde::{Deserialize, Serialize};

use super::maths;
use super::params::Robot;

/// Planar pose; the heading is measured from the y axis, as in the paper.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Pose {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// θ (rad).
    pub theta: f64,
}

impl Pose {
    /// Pose rate of a unicycle with body velocities `v`, `w` (eqs. 1 and 3).
    pub fn rate(&self, v: f64, w: f64) -> Pose {
        self.rate_at(self.heading(), v, w)
    }

    /// `(sin θ, cos θ)`, which the rate (1) and the error rotation (6) share.
    pub fn heading(&self) -> (f64, f64) {
        maths::sin_cos(self.theta)
    }

    /// [`Pose::rate`] with this pose's [`Pose::heading`] already at hand.
    pub fn rate_at(&self, (sin, cos): (f64, f64), v: f64, w: f64) -> Pose {
        Pose {
            x: -v * sin,
            y: v * cos,
            theta: w,
        }
    }

    /// One explicit Euler step.
    pub fn advanced(&self, v: f64, w: f64, dt: f64) -> Pose {
        self.advanced_at(self.heading(), v, w, dt)
    }

    /// [`Pose::advanced`] with this pose's [`Pose::heading`] already at hand.
    pub fn advanced_at(&self, heading: (f64, f64), v: f64, w: f64, dt: f64) -> Pose {
        let rate = self.rate_at(heading, v, w);
        Pose {
            x: self.x + dt * rate.x,
            y: self.y + dt * rate.y,
            theta: self.theta + dt * rate.theta,
        }
    }

    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.x.is_finite() && self.y.is_finite() && self.theta.is_finite()
    }
}

/// Wheel torques (N·m).
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct Torques {
    /// Wheel 1.
    pub tau1: f64,
    /// Wheel 2.
    pub tau2: f64,
}

impl Robot {
    /// Inverse dynamics (32): the torques that produce the accelerations `v_dot`, `w_dot`,
    /// `τ = ½r·[m, J/l; m, −J/l]·[v̇; ω̇]`.
    pub fn torques_for(&self, v_dot: f64, w_dot: f64) -> Torques {
        let inertia = self.j / self.l;
        let map = Matrix2::new(self.m, inertia, self.m, -inertia);
        let tau = (0.5 * self.r) * (map * Vector2::new(v_dot, w_dot));
        Torques {
            tau1: tau.x,
            tau2: tau.y,
        }
    }

    /// Dynamics (16): body accelerations `(v̇, ω̇)` under the torques.
    pub fn accelerations(&self, torques: Torques) -> (f64, f64) {
        (
            (torques.tau1 + torques.tau2) / (self.m * self.r),
            (torques.tau1 - torques.tau2) * self.l / (self.j * self.r),
        )
    }
}

/// The robot's state: what the plant integrates and outputs, and the controller measures.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct RobotState {
    /// Pose.
    pub pose: Pose,
    /// Speed v (m/s).
    pub v: f64,
    /// Turn rate ω (rad/s).
    pub w: f64,
}

impl RobotState {
    /// The plant's step: one explicit Euler step of (1) and (16) under `torques`. Both the
    /// closed loop and the plant FMU step with this function, so they agree bit for bit.
    pub fn advanced(&self, robot: &Robot, torques: Torques, dt: f64) -> RobotState {
        self.advanced_at(self.pose.heading(), robot, torques, dt)
    }

    /// [`RobotState::advanced`] with the pose's [`Pose::heading`] already at hand.
    pub fn advanced_at(
        &self,
        heading: (f64, f64),
        robot: &Robot,
        torques: Torques,
        dt: f64,
    ) -> RobotState {
        let (v_dot, w_dot) = robot.accelerations(torques);
        RobotState {
            pose: self.pose.advanced_at(heading, self.v, self.w, dt),
            v: self.v + dt * v_dot,
            w: self.w + dt * w_dot,
        }
    }

    /// The rates of (1) and (16) under `torques`: what a Model Exchange importer integrates.
    /// [`RobotState::advanced`] is `state + dt·rate` of these very values, so an explicit
    /// Euler step of the importer's at the same `dt` reproduces it bit for bit.
    pub fn rate(&self, robot: &Robot, torques: Torques) -> RobotState {
        let (v_dot, w_dot) = robot.accelerations(torques);
        RobotState {
            pose: self.pose.rate(self.v, self.w),
            v: v_dot,
            w: w_dot,
        }
    }

    /// The Jacobian of [`RobotState::rate`]: `∂(ẋ, ẏ, θ̇, v̇, ω̇) / ∂(x, y, θ, v, ω, τ1, τ2)`, one
    /// row per rate. The pose rates depend on θ and v only, the accelerations on the torques
    /// only (linearly).
    pub fn rate_jacobian(&self, robot: &Robot) -> [[f64; 7]; 5] {
        let (sin, cos) = self.pose.heading();
        let v = self.v;
        let linear = 1.0 / (robot.m * robot.r);
        let angular = robot.l / (robot.j * robot.r);
        [
            [0.0, 0.0, -v * cos, -sin, 0.0, 0.0, 0.0],
            [0.0, 0.0, -v * sin, cos, 0.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0],
            [0.0, 0.0, 0.0, 0.0, 0.0, linear, linear],
            [0.0, 0.0, 0.0, 0.0, 0.0, angular, -angular],
        ]
    }

    /// The quantities a divergence check looks at, by output name.
    pub fn quantities(&self) -> [(&'static str, f64); 5] {
        [
            ("x", self.pose.x),
            ("y", self.pose.y),
            ("theta", self.pose.theta),
            ("v", self.v),
            ("w", self.w),
        ]
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::params::Params;
    use approx::assert_relative_eq;

    #[test]
    fn inverse_dynamics_inverts_dynamics() {
        let robot = Params::default().robot;
        for (v_dot, w_dot) in [(0.3, -1.2), (-5.0, 0.0), (0.0, 7.5), (123.0, -45.0)] {
            let (a, b) = robot.accelerations(robot.torques_for(v_dot, w_dot));
            assert_relative_eq!(a, v_dot, max_relative = 1e-12, epsilon = 1e-12);
            assert_relative_eq!(b, w_dot, max_relative = 1e-12, epsilon = 1e-12);
        }
    }

    #[test]
    fn an_euler_step_is_the_state_plus_dt_times_the_rate_bit_for_bit() {
        let robot = Params::default().robot;
        let state = RobotState {
            pose: Pose {
                x: 0.3,
                y: -1.1,
                theta: 0.7,
            },
            v: 0.4,
            w: -0.2,
        };
        let torques = Torques {
            tau1: 0.9,
            tau2: -0.35,
        };
        let dt = 0.01;
        let (next, rate) = (
            state.advanced(&robot, torques, dt),
            state.rate(&robot, torques),
        );
        assert_eq!(next.pose.x, state.pose.x + dt * rate.pose.x);
        assert_eq!(next.pose.y, state.pose.y + dt * rate.pose.y);
        assert_eq!(next.pose.theta, state.pose.theta + dt * rate.pose.theta);
        assert_eq!(next.v, state.v + dt * rate.v);
        assert_eq!(next.w, state.w + dt * rate.w);
    }

    #[test]
    fn heading_zero_drives_along_y() {
        let pose = Pose {
            x: 0.0,
            y: 0.0,
            theta: 0.0,
        };
        let rate = pose.rate(2.0, 0.5);
        assert_relative_eq!(rate.x, 0.0);
        assert_relative_eq!(rate.y, 2.0);
        assert_relative_eq!(rate.theta, 0.5);
    }
}
