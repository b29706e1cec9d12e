//! The reference velocities (eq. 3): the internal linear profile, or values fed from outside.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::params::ReferenceParams;

/// Reference velocities and their time derivatives at one instant.
#[derive(Clone, Copy, Debug, Default, PartialEq, Serialize, Deserialize)]
pub struct ReferenceVelocity {
    /// vd (m/s).
    pub vd: f64,
    /// ωd (rad/s).
    pub wd: f64,
    /// v̇d (m/s²).
    pub vd_dot: f64,
    /// ω̇d (rad/s²).
    pub wd_dot: f64,
}

impl ReferenceVelocity {
    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.vd.is_finite()
            && self.wd.is_finite()
            && self.vd_dot.is_finite()
            && self.wd_dot.is_finite()
    }
}

impl ReferenceParams {
    /// The internal profile `vd = vd0 + vd1·t`, `ωd = ωd0 + ωd1·t` at time `t`.
    pub fn velocity_at(&self, t: f64) -> ReferenceVelocity {
        ReferenceVelocity {
            vd: self.vd0 + self.vd1 * t,
            wd: self.wd0 + self.wd1 * t,
            vd_dot: self.vd1,
            wd_dot: self.wd1,
        }
    }
}
