//! What the controller measures: the robot's state rounded to the sensors' resolutions.
#![forbid(unsafe_code)]

use super::maths;
use super::params::Sensors;
use super::plant::{Pose, RobotState};

impl Sensors {
    /// The state as these sensors report it.
    pub fn measure(&self, state: &RobotState) -> RobotState {
        RobotState {
            pose: Pose {
                x: quantised(state.pose.x, self.position),
                y: quantised(state.pose.y, self.position),
                theta: quantised(state.pose.theta, self.heading),
            },
            v: quantised(state.v, self.speed),
            w: quantised(state.w, self.turn_rate),
        }
    }

    /// Whether every quantity is measured exactly (the default): the state itself.
    pub fn ideal(&self) -> bool {
        self.exact_pose() && self.speed == 0.0 && self.turn_rate == 0.0
    }

    /// Whether the pose is measured exactly, so the measured errors are the true ones.
    pub fn exact_pose(&self) -> bool {
        self.position == 0.0 && self.heading == 0.0
    }
}

/// `value` rounded to the nearest multiple of `resolution` (ties away from zero); `value`
/// itself for resolution 0.
fn quantised(value: f64, resolution: f64) -> f64 {
    if resolution > 0.0 {
        resolution * maths::round(value / resolution)
    } else {
        value
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn state(x: f64, y: f64, theta: f64, v: f64, w: f64) -> RobotState {
        RobotState {
            pose: Pose { x, y, theta },
            v,
            w,
        }
    }

    #[test]
    fn exact_sensors_return_the_state_bit_for_bit() {
        let s = state(-0.123456789, 1e-300, -0.7, 0.3, f64::MIN_POSITIVE);
        assert_eq!(Sensors::default().measure(&s), s);
        assert!(Sensors::default().exact_pose());
    }

    #[test]
    fn each_quantity_rounds_to_its_own_resolution() {
        let sensors = Sensors {
            position: 0.01,
            heading: 0.5,
            speed: 0.25,
            turn_rate: 2.0,
        };
        let seen = sensors.measure(&state(0.123, -0.126, 0.74, 0.13, -2.9));
        assert!((seen.pose.x - 0.12).abs() < 1e-15);
        assert!((seen.pose.y + 0.13).abs() < 1e-15);
        assert_eq!(seen.pose.theta, 0.5);
        assert_eq!(seen.v, 0.25);
        assert_eq!(seen.w, -2.0);
        assert!(!sensors.exact_pose());
    }

    #[test]
    fn ties_round_away_from_zero_and_the_error_is_at_most_half_a_step() {
        assert_eq!(quantised(0.75, 0.5), 1.0);
        assert_eq!(quantised(-0.75, 0.5), -1.0);
        for i in -1000..1000 {
            let x = f64::from(i) * 0.0137;
            assert!((quantised(x, 0.05) - x).abs() <= 0.025 + 1e-12, "{x}");
        }
    }
}
