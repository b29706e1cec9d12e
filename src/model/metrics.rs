//! Figures of merit (the columns of Tables 1–3), updated online at every sample.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::maths;
use super::plant::Torques;
use super::settling::{FixedBand, RelativeBand, Settling, SettlingTracker};
use super::tracking_error::TrackingError;

/// Maxima and settling state over the samples so far.
///
/// Error and velocity terms are recorded when a sample is created; the torque terms of the
/// current sample stay pending until the step that applies them, because with external
/// reference inputs the current torque may still be recomputed.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    fraction: f64,
    xe_max: f64,
    ye_max: f64,
    thetae_max: f64,
    v_max: f64,
    w_max: f64,
    tau1_committed: f64,
    tau2_committed: f64,
    guard_steps_committed: u32,
    xe: SettlingTracker,
    ye: SettlingTracker,
    thetae: SettlingTracker,
}

impl Clone for Metrics {
    fn clone(&self) -> Self {
        Self {
            xe: self.xe.clone(),
            ye: self.ye.clone(),
            thetae: self.thetae.clone(),
            ..*self
        }
    }

    /// Field by field, so that the trackers keep their buffers: the controller copies its
    /// committed metrics at every measurement, which must not allocate.
    fn clone_from(&mut self, source: &Self) {
        let Self {
            fraction,
            xe_max,
            ye_max,
            thetae_max,
            v_max,
            w_max,
            tau1_committed,
            tau2_committed,
            guard_steps_committed,
            xe,
            ye,
            thetae,
        } = source;
        self.fraction = *fraction;
        self.xe_max = *xe_max;
        self.ye_max = *ye_max;
        self.thetae_max = *thetae_max;
        self.v_max = *v_max;
        self.w_max = *w_max;
        self.tau1_committed = *tau1_committed;
        self.tau2_committed = *tau2_committed;
        self.guard_steps_committed = *guard_steps_committed;
        self.xe.clone_from(xe);
        self.ye.clone_from(ye);
        self.thetae.clone_from(thetae);
    }
}

/// A snapshot of every figure of merit at the current sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Summary {
    /// max |xe|.
    pub xe_max: f64,
    /// max |ye|.
    pub ye_max: f64,
    /// max |θe|.
    pub thetae_max: f64,
    /// max |v|.
    pub v_max: f64,
    /// max |ω|.
    pub w_max: f64,
    /// max |τ1|.
    pub tau1_max: f64,
    /// max |τ2|.
    pub tau2_max: f64,
    /// Settling time of xe.
    pub settling_xe: Settling,
    /// Settling time of ye.
    pub settling_ye: Settling,
    /// Settling time of θe.
    pub settling_thetae: Settling,
    /// max of the three; the current time while any is unsettled.
    pub settling_time: f64,
    /// All three inside their bands now.
    pub settled: bool,
    /// max over the three of |e| / band now.
    pub band_ratio: f64,
    /// Steps where the velocity guard bit.
    pub guard_steps: u32,
    /// Some peak torque so far exceeds its limit.
    pub torque_limit_exceeded: bool,
}

/// `max = max.max(value)` for a `max` that is not NaN, with one comparison: `f64::max`
/// also keeps `max` when `value` is NaN, but takes several instructions to say so.
#[inline(always)]
fn raise(max: &mut f64, value: f64) {
    if value > *max {
        *max = value;
    }
}

fn ratio(value: f64, band: f64) -> f64 {
    if band > 0.0 {
        value / band
    } else if value > 0.0 {
        f64::INFINITY
    } else {
        0.0
    }
}

impl Metrics {
    /// Trackers for the band `fraction` of the initial error; `capacity` is the expected
    /// number of samples, reserved only when an initial error is zero (relative band).
    pub fn new(fraction: f64, initial: &TrackingError, capacity: usize) -> Self {
        let position = maths::hypot(initial.xe, initial.ye);
        let tracker = |initial_magnitude: f64| {
            if initial_magnitude > 0.0 {
                SettlingTracker::Fixed(FixedBand::new(fraction * initial_magnitude))
            } else {
                SettlingTracker::Relative(RelativeBand::with_capacity(capacity))
            }
        };
        Self {
            fraction,
            xe_max: 0.0,
            ye_max: 0.0,
            thetae_max: 0.0,
            v_max: 0.0,
            w_max: 0.0,
            tau1_committed: 0.0,
            tau2_committed: 0.0,
            guard_steps_committed: 0,
            xe: tracker(position),
            ye: tracker(position),
            thetae: tracker(initial.thetae.abs()),
        }
    }

    /// Records the state-dependent terms of a new sample.
    // Inlined: the loop's step is then one function, like the floor (BENCHMARKS.md).
    #[inline(always)]
    pub fn record_state(&mut self, t: f64, error: &TrackingError, v: f64, w: f64) {
        raise(&mut self.xe_max, error.xe.abs());
        raise(&mut self.ye_max, error.ye.abs());
        raise(&mut self.thetae_max, error.thetae.abs());
        raise(&mut self.v_max, v.abs());
        raise(&mut self.w_max, w.abs());
        self.xe.record(t, error.xe.abs());
        self.ye.record(t, error.ye.abs());
        self.thetae.record(t, error.thetae.abs());
    }

    /// Commits the torque terms of the sample about to be applied.
    pub fn commit_control(&mut self, torques: &Torques, guarded: bool) {
        raise(&mut self.tau1_committed, torques.tau1.abs());
        raise(&mut self.tau2_committed, torques.tau2.abs());
        self.guard_steps_committed += u32::from(guarded);
    }

    /// Every figure at time `now`, including the pending torque of the current sample.
    pub fn summary(
        &self,
        now: f64,
        error: &TrackingError,
        torques: &Torques,
        guarded: bool,
        torque_limits: [f64; 2],
    ) -> Summary {
        let position_band = self.fraction * self.xe_max.max(self.ye_max);
        let heading_band = self.fraction * self.thetae_max;
        let settling_xe = self.xe.settling(position_band, now);
        let settling_ye = self.ye.settling(position_band, now);
        let settling_thetae = self.thetae.settling(heading_band, now);
        let band_ratio = ratio(error.xe.abs(), self.xe.band(position_band))
            .max(ratio(error.ye.abs(), self.ye.band(position_band)))
            .max(ratio(error.thetae.abs(), self.thetae.band(heading_band)));
        let tau1_max = self.tau1_committed.max(torques.tau1.abs());
        let tau2_max = self.tau2_committed.max(torques.tau2.abs());
        Summary {
            torque_limit_exceeded: tau1_max > torque_limits[0] || tau2_max > torque_limits[1],
            xe_max: self.xe_max,
            ye_max: self.ye_max,
            thetae_max: self.thetae_max,
            v_max: self.v_max,
            w_max: self.w_max,
            tau1_max,
            tau2_max,
            settling_time: settling_xe
                .time
                .max(settling_ye.time)
                .max(settling_thetae.time),
            settled: settling_xe.settled && settling_ye.settled && settling_thetae.settled,
            settling_xe,
            settling_ye,
            settling_thetae,
            band_ratio,
            guard_steps: self.guard_steps_committed + u32::from(guarded),
        }
    }
}
