//! What one evaluation of the optimiser runs: the closed loop for a gain vector. The monolithic
//! FMU is one ([`Monolithic`]); the controller FMU co-simulated with a plant FMU
//! ([`crate::fmu::cosim::CoSimulation`]) is another. The evaluator, and through it the
//! optimiser, the global methods and the scheme-2 grid search, see only this interface.

use crate::fmu::{Experiment, Fmu, Plant, RunError};
use crate::metrics::Metrics;
use crate::optimizer::Vector;

/// A closed loop the tuner can run again and again, from any thread.
pub trait ClosedLoop: Sync {
    /// The experiment every run shares: stop time, start gains, limits, sampled plants.
    fn experiment(&self) -> &Experiment;
    /// One whole run with `gains` on fresh instances, to the stop time, then the metrics;
    /// `plant` is one of the experiment's sampled plants (robust), `None` the configured one.
    fn run_on(&self, gains: &Vector, plant: Option<&Plant>) -> Result<Metrics, RunError>;
}

impl<T: ClosedLoop + ?Sized> ClosedLoop for &T {
    fn experiment(&self) -> &Experiment {
        (**self).experiment()
    }

    fn run_on(&self, gains: &Vector, plant: Option<&Plant>) -> Result<Metrics, RunError> {
        (**self).run_on(gains, plant)
    }
}

/// The monolithic FMU (`WmrTracking.fmu`) bound to an experiment: one `DoStep(0, T)`
/// (fmi2DoStep or fmi3DoStep).
#[derive(Clone, Copy, Debug)]
pub struct Monolithic<'a> {
    pub fmu: &'a Fmu,
    pub experiment: &'a Experiment,
}

impl ClosedLoop for Monolithic<'_> {
    fn experiment(&self) -> &Experiment {
        self.experiment
    }

    fn run_on(&self, gains: &Vector, plant: Option<&Plant>) -> Result<Metrics, RunError> {
        self.fmu.run_on(self.experiment, gains, plant)
    }
}
