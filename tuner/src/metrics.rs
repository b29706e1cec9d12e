//! The figures of merit one run of the FMU reports (its `metrics.*` outputs, MODEL.md §6),
//! and what the optimiser takes from them.

use serde::{Deserialize, Serialize};

use crate::optimizer::Evaluation;

/// The Real metric outputs, in the order [`Metrics::from_outputs`] takes them.
pub const REAL_METRICS: [&str; 9] = [
    "metrics.xe_max",
    "metrics.ye_max",
    "metrics.thetae_max",
    "metrics.v_max",
    "metrics.w_max",
    "metrics.tau1_max",
    "metrics.tau2_max",
    "metrics.settling_time",
    "metrics.band_ratio",
];

/// The Boolean metric outputs, in order.
pub const BOOL_METRICS: [&str; 2] = ["metrics.settled", "metrics.torque_limit_exceeded"];

/// The Integer metric outputs, in order.
pub const INT_METRICS: [&str; 1] = ["metrics.guard_steps"];

/// The `metrics.*` outputs at the end of a run.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Metrics {
    /// `metrics.xe_max` = max |xe|, in m.
    pub xe_max: f64,
    /// `metrics.ye_max` = max |ye|, in m.
    pub ye_max: f64,
    /// `metrics.thetae_max` = max |θe|, in rad.
    pub thetae_max: f64,
    /// `metrics.v_max` = max |v|, in m/s.
    pub v_max: f64,
    /// `metrics.w_max` = max |ω|, in rad/s.
    pub w_max: f64,
    /// `metrics.tau1_max` = max |τ1|, in N·m.
    pub tau1_max: f64,
    /// `metrics.tau2_max` = max |τ2|, in N·m.
    pub tau2_max: f64,
    /// `metrics.settling_time`, in s; the stop time when unsettled.
    pub settling_time: f64,
    /// `metrics.band_ratio`: max |e| / band at the end (≤ 1 when settled).
    pub band_ratio: f64,
    /// `metrics.settled`.
    pub settled: bool,
    /// `metrics.torque_limit_exceeded`, the FMU's own verdict on the torque limits.
    pub torque_limit_exceeded: bool,
    /// `metrics.guard_steps`: steps where the discrete-time velocity guard bit.
    pub guard_steps: i32,
}

impl Metrics {
    /// From the values of [`REAL_METRICS`], [`BOOL_METRICS`] and [`INT_METRICS`], in order.
    pub fn from_outputs(real: [f64; 9], boolean: [bool; 2], integer: [i32; 1]) -> Self {
        Self {
            xe_max: real[0],
            ye_max: real[1],
            thetae_max: real[2],
            v_max: real[3],
            w_max: real[4],
            tau1_max: real[5],
            tau2_max: real[6],
            settling_time: real[7],
            band_ratio: real[8],
            settled: boolean[0],
            torque_limit_exceeded: boolean[1],
            guard_steps: integer[0],
        }
    }

    /// What the optimiser needs from a successful run.
    pub fn evaluation(&self) -> Evaluation {
        Evaluation::new(
            self.settling_time,
            self.band_ratio,
            self.tau1_max,
            self.tau2_max,
        )
    }

    /// Both peak torques within the limits: the FMU's own verdict
    /// (`metrics.torque_limit_exceeded`, the same direct comparison the optimiser makes).
    pub fn keeps_limits(&self) -> bool {
        !self.torque_limit_exceeded
    }

    /// The eight columns of the paper's Tables 1–3, in order:
    /// `x_em y_em θ_em v_m ω_m τ1ma τ2ma t_s`.
    pub fn table_row(&self) -> [f64; 8] {
        [
            self.xe_max,
            self.ye_max,
            self.thetae_max,
            self.v_max,
            self.w_max,
            self.tau1_max,
            self.tau2_max,
            self.settling_time,
        ]
    }
}
