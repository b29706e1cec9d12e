//! What the study ran: every scheme on every scenario, the tunings behind them, and the
//! schemes' names and order in the tables.

use std::time::Duration;

use wmr_tuner::fmu::Controller;
use wmr_tuner::global_tuning::GlobalTuning;
use wmr_tuner::metrics::Metrics;
use wmr_tuner::presets::Scenario;
use wmr_tuner::series::Sample;
use wmr_tuner::tuning::Tuning;
use wmr_tuner::uncertainty::PlantSample;

use crate::own_paths::PathStudy;

/// The schemes of a scenario, in table order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SchemeKind {
    Backstepping,
    SlidingMode,
    ModelBased,
    Scheme1,
    /// The best point of the 0.1 grid around scheme 1 that keeps every limit.
    Scheme2,
    /// Scheme 1 rounded to one decimal, as the paper makes scheme 2 (for comparison).
    Scheme2Rounded,
    /// The paper's reported scheme 1 gains, simulated through the FMU (an extra reference row).
    PaperScheme1,
    /// The best of the gradient method and the global methods from the same start (issue 6).
    GlobalScheme,
    /// The best worst case over the sampled plants of the default uncertainty set (robust
    /// tuning from the global scheme).
    Robust,
}

impl SchemeKind {
    /// The five schemes of the paper's tables (scheme 2 both ways), the reference row, then
    /// the global scheme.
    pub const ALL: [SchemeKind; 9] = [
        SchemeKind::Backstepping,
        SchemeKind::SlidingMode,
        SchemeKind::ModelBased,
        SchemeKind::Scheme1,
        SchemeKind::Scheme2,
        SchemeKind::Scheme2Rounded,
        SchemeKind::PaperScheme1,
        SchemeKind::GlobalScheme,
        SchemeKind::Robust,
    ];

    /// File-name-safe identifier.
    pub fn key(self) -> &'static str {
        match self {
            SchemeKind::Backstepping => "backstepping",
            SchemeKind::SlidingMode => "sliding_mode",
            SchemeKind::ModelBased => "model_based",
            SchemeKind::Scheme1 => "scheme1",
            SchemeKind::Scheme2 => "scheme2",
            SchemeKind::Scheme2Rounded => "scheme2_rounded",
            SchemeKind::PaperScheme1 => "paper_scheme1_gains",
            SchemeKind::GlobalScheme => "global_scheme",
            SchemeKind::Robust => "robust",
        }
    }

    /// Row label.
    pub fn label(self) -> &'static str {
        match self {
            SchemeKind::Backstepping => "Backstepping",
            SchemeKind::SlidingMode => "Sliding mode",
            SchemeKind::ModelBased => "Model-based",
            SchemeKind::Scheme1 => "Optimal scheme 1",
            SchemeKind::Scheme2 => "Optimal scheme 2",
            SchemeKind::Scheme2Rounded => "Optimal scheme 2 (rounded, as the paper)",
            SchemeKind::PaperScheme1 => "Paper's scheme 1 gains (reference)",
            SchemeKind::GlobalScheme => "Global scheme",
            SchemeKind::Robust => "Robust scheme",
        }
    }

    /// The paper's row for this scheme, if it has one (the reference row and the global
    /// scheme have none). Both scheme 2s stand for the paper's scheme 2.
    pub fn paper_index(self) -> Option<usize> {
        match self {
            SchemeKind::Backstepping => Some(0),
            SchemeKind::SlidingMode => Some(1),
            SchemeKind::ModelBased => Some(2),
            SchemeKind::Scheme1 => Some(3),
            SchemeKind::Scheme2 | SchemeKind::Scheme2Rounded => Some(4),
            SchemeKind::PaperScheme1 | SchemeKind::GlobalScheme | SchemeKind::Robust => None,
        }
    }

    /// The paper's row this scheme is compared with in the tables: its own, or for the global
    /// scheme the paper's best (scheme 1).
    pub fn compared_with(self) -> Option<usize> {
        match self {
            SchemeKind::GlobalScheme => Some(3),
            other => other.paper_index(),
        }
    }

    /// The baselines' deadbeat servo makes hundreds of N·m at t = 0 (MODEL.md §5); they are
    /// left out when choosing a torque axis, or the model-based curves would be flat lines.
    pub fn sets_torque_axis(self) -> bool {
        !matches!(self, SchemeKind::Backstepping | SchemeKind::SlidingMode)
    }
}

/// One scheme run on one scenario.
#[derive(Clone, Debug)]
pub struct SchemeRun {
    pub kind: SchemeKind,
    pub controller: Controller,
    /// Model-based gains `[k1, k2, k3, ρ1, ρ2]`; `None` for the baselines.
    pub gains: Option<[f64; 5]>,
    /// From the single-step run, as the optimiser evaluates it.
    pub metrics: Metrics,
    pub keeps_limits: bool,
    pub samples: Vec<Sample>,
}

/// Everything run for one scenario.
#[derive(Clone, Debug)]
pub struct ScenarioRuns {
    pub scenario: Scenario,
    pub limits: [f64; 2],
    pub stop_time: f64,
    /// In [`SchemeKind::ALL`] order; schemes 1 and 2 (both) and the global scheme are missing
    /// if no feasible point was found, and scheme 2 also if no 0.1 grid point keeps the limits.
    pub runs: Vec<SchemeRun>,
    pub tuning: Tuning,
    /// The global methods from the same start, in [`wmr_tuner::global::GlobalMethod::ALL`]
    /// order.
    pub global: Vec<GlobalTuning>,
    /// The robust tuning behind [`SchemeKind::Robust`].
    pub robust: Option<RobustStudy>,
    /// Every model-based scheme on the sampled plants, in [`SchemeKind::ALL`] order.
    pub robustness: Vec<Robustness>,
}

/// The robust tuning of one scenario: the gradient method then CMA-ES on the worst case over
/// the default uncertainty set, from the global scheme's gains.
#[derive(Clone, Debug)]
pub struct RobustStudy {
    pub gradient: Tuning,
    pub search: GlobalTuning,
}

/// One plant's run of a scheme, or why it does not count (it failed or broke a velocity
/// limit).
#[derive(Clone, Debug)]
pub struct PlantRun {
    pub plant: PlantSample,
    pub result: Result<Metrics, String>,
}

/// One scheme on the plants of an uncertainty set.
#[derive(Clone, Debug)]
pub struct PlantSet {
    pub runs: Vec<PlantRun>,
}

impl PlantSet {
    /// The nominal plant's settling time (the first plant is the nominal one).
    pub fn nominal_settling_time(&self) -> Option<f64> {
        self.runs[0].result.as_ref().ok().map(|m| m.settling_time)
    }

    /// The worst settling time, `None` if some plant failed.
    pub fn worst_settling_time(&self) -> Option<f64> {
        self.runs.iter().try_fold(f64::MIN, |worst, run| {
            run.result.as_ref().ok().map(|m| worst.max(m.settling_time))
        })
    }

    /// Plants that keep every limit: ran, the velocity limits and both torque limits held.
    pub fn keeping(&self, limits: [f64; 2]) -> usize {
        self.runs
            .iter()
            .filter(|run| {
                run.result
                    .as_ref()
                    .is_ok_and(|m| m.tau1_max <= limits[0] && m.tau2_max <= limits[1])
            })
            .count()
    }

    /// The largest peak torque over its limit among the plants that ran.
    pub fn worst_torque_ratio(&self, limits: [f64; 2]) -> Option<f64> {
        self.runs
            .iter()
            .filter_map(|run| run.result.as_ref().ok())
            .map(|m| (m.tau1_max / limits[0]).max(m.tau2_max / limits[1]))
            .reduce(f64::max)
    }

    /// The settling times of the plants that ran.
    pub fn settling_times(&self) -> Vec<f64> {
        self.runs
            .iter()
            .filter_map(|run| run.result.as_ref().ok().map(|m| m.settling_time))
            .collect()
    }
}

/// One model-based scheme's robustness: on the default set the robust scheme was tuned on,
/// and on a larger held-out set it never saw.
#[derive(Clone, Debug)]
pub struct Robustness {
    pub kind: SchemeKind,
    pub gains: [f64; 5],
    pub tuning_set: PlantSet,
    pub held_out: PlantSet,
}

impl ScenarioRuns {
    /// The run of a scheme, if it exists.
    pub fn run(&self, kind: SchemeKind) -> Option<&SchemeRun> {
        self.runs.iter().find(|r| r.kind == kind)
    }

    /// The robustness of a scheme, if it was evaluated.
    pub fn robustness(&self, kind: SchemeKind) -> Option<&Robustness> {
        self.robustness.iter().find(|r| r.kind == kind)
    }

    /// The global method whose scheme is the global scheme: the lowest `J`, the first on a tie.
    pub fn global_winner(&self) -> Option<&GlobalTuning> {
        let mut best: Option<(&GlobalTuning, f64)> = None;
        for g in &self.global {
            if let Some(s) = &g.scheme {
                let j = s.metrics.evaluation().objective();
                if best.is_none_or(|(_, b)| j < b) {
                    best = Some((g, j));
                }
            }
        }
        best.map(|(g, _)| g)
    }

    /// Simulations behind the global scheme: the gradient run and every global method's.
    pub fn global_evaluations(&self) -> usize {
        self.tuning.evaluations + self.global.iter().map(|g| g.evaluations).sum::<usize>()
    }

    /// Whether scheme 1 keeps the limits and settles faster than the default gains (the
    /// outcome the paper claims); `None` without both runs.
    pub fn scheme1_improves(&self) -> Option<bool> {
        let s1 = self.run(SchemeKind::Scheme1)?;
        let mb = self.run(SchemeKind::ModelBased)?;
        Some(
            s1.keeps_limits
                && s1.metrics.settled
                && (!mb.metrics.settled || s1.metrics.settling_time < mb.metrics.settling_time),
        )
    }
}

/// The whole reproduction.
#[derive(Clone, Debug)]
pub struct Reproduction {
    pub fmu_path: String,
    pub fmu_guid: String,
    pub scenarios: Vec<ScenarioRuns>,
    /// "Your own paths": the example paths of `tuner/paths/`.
    pub paths: Vec<PathStudy>,
    /// The CMA-ES budget of each path.
    pub path_budget: usize,
    /// "The integrator": the schemes again under CVODE through Model Exchange.
    pub integrator: crate::integrator::Integrator,
    pub elapsed: Duration,
}
