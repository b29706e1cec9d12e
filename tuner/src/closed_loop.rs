//! What one evaluation of the optimiser runs: the closed loop for a gain vector. The monolithic
//! FMU is one ([`Monolithic`]); the controller FMU co-simulated with a plant FMU
//! ([`crate::fmu::cosim::CoSimulation`]) is another. The optimiser, the global methods and the
//! scheme-2 grid search see only this interface.

use crate::fmu::{Experiment, Fmu, RunError};
use crate::metrics::Metrics;
use crate::optimizer::Vector;

/// A closed loop the tuner can run again and again, from any thread.
pub trait ClosedLoop: Sync {
    /// The start gains `ζ₀` of the experiment.
    fn start_gains(&self) -> Vector;
    /// `limits.tau1_max` and `limits.tau2_max` as the runs see them.
    fn torque_limits(&self) -> [f64; 2];
    /// One whole run with `gains` on fresh instances, to the stop time, then the metrics.
    fn run(&self, gains: &Vector) -> Result<Metrics, RunError>;
}

impl<T: ClosedLoop + ?Sized> ClosedLoop for &T {
    fn start_gains(&self) -> Vector {
        (**self).start_gains()
    }

    fn torque_limits(&self) -> [f64; 2] {
        (**self).torque_limits()
    }

    fn run(&self, gains: &Vector) -> Result<Metrics, RunError> {
        (**self).run(gains)
    }
}

/// The monolithic FMU (`WmrTracking.fmu`) bound to an experiment: one `fmi2DoStep(0, T)`.
#[derive(Clone, Copy, Debug)]
pub struct Monolithic<'a> {
    pub fmu: &'a Fmu,
    pub experiment: &'a Experiment,
}

impl ClosedLoop for Monolithic<'_> {
    fn start_gains(&self) -> Vector {
        self.experiment.start_gains
    }

    fn torque_limits(&self) -> [f64; 2] {
        self.experiment.torque_limits
    }

    fn run(&self, gains: &Vector) -> Result<Metrics, RunError> {
        self.fmu.run(self.experiment, gains)
    }
}
