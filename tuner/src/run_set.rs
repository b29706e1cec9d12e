//! A set of (reference, plant, sensors) runs of one gain vector reduced to one set of figures
//! (`docs/OPTIMIZER.md`, "Run sets"): the cases of a config × the sampled plants of
//! `--robust`. What the optimiser, the global methods and the scheme-2 grid see of a gain
//! vector is its set's reduction; [`crate::evaluator`] fans the set's runs out to FMU instances.

use serde::{Deserialize, Serialize};

use crate::fmu::{Experiment, RunError};
use crate::metrics::Metrics;

/// How a set's runs reduce to the figures the optimiser sees.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Objective {
    /// Every figure at its worst over the runs (the settling time too).
    #[default]
    Worst,
    /// The settling time is the mean over the runs (summed in the set's order, then divided
    /// by their number); every other figure still at its worst.
    Mean,
}

impl Objective {
    /// As a config writes it.
    pub fn name(self) -> &'static str {
        match self {
            Objective::Worst => "worst",
            Objective::Mean => "mean",
        }
    }
}

/// One run of the set: a case, and one of its sampled plants (`None`: the configured plant).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Member {
    pub case: usize,
    pub plant: Option<usize>,
}

/// What the reduction needs to know of one case.
#[derive(Clone, Debug, PartialEq)]
pub struct CaseRuns {
    /// The case's name (the config's own name for a config without `[[case]]`).
    pub name: String,
    /// `limits.tau1_max`, `limits.tau2_max` of the case.
    pub torque_limits: [f64; 2],
    /// `limits.v_cm1`, `limits.w_cm1` of the case.
    pub velocity_limits: [f64; 2],
    /// Each sampled plant's label, in the experiment's order (empty: nominal).
    pub plants: Vec<String>,
}

impl CaseRuns {
    /// A case named `name` run as `experiment` sets it.
    pub fn of(name: &str, experiment: &Experiment) -> Self {
        Self {
            name: name.to_owned(),
            torque_limits: experiment.torque_limits,
            velocity_limits: experiment.velocity_limits,
            plants: experiment.plants.iter().map(|p| p.sample.label()).collect(),
        }
    }
}

/// The runs of one gain vector: every case, each on every sampled plant (case by case, the
/// plants in their order), and how they reduce.
#[derive(Clone, Debug, PartialEq)]
pub struct RunSet {
    cases: Vec<CaseRuns>,
    members: Vec<Member>,
    objective: Objective,
}

impl RunSet {
    /// The set of `cases` (at least one).
    pub fn new(cases: Vec<CaseRuns>, objective: Objective) -> Self {
        assert!(!cases.is_empty(), "a run set has one case at least");
        let members = cases
            .iter()
            .enumerate()
            .flat_map(|(case, c)| {
                let plants: Vec<Option<usize>> = if c.plants.is_empty() {
                    vec![None]
                } else {
                    (0..c.plants.len()).map(Some).collect()
                };
                plants.into_iter().map(move |plant| Member { case, plant })
            })
            .collect();
        Self {
            cases,
            members,
            objective,
        }
    }

    /// The runs, in the order [`RunSet::reduce`] takes their results.
    pub fn members(&self) -> &[Member] {
        &self.members
    }

    /// The cases, in order.
    pub fn cases(&self) -> &[CaseRuns] {
        &self.cases
    }

    /// How the runs reduce.
    pub fn objective(&self) -> Objective {
        self.objective
    }

    /// One case on the configured plant: its run is the set's result as it is.
    pub fn is_single_run(&self) -> bool {
        self.members.len() == 1 && self.members[0].plant.is_none()
    }

    /// Whether the cases run on sampled plants (`--robust`).
    pub fn is_robust(&self) -> bool {
        self.members.iter().any(|m| m.plant.is_some())
    }

    /// The torque limits the optimiser holds the reduction to: the first case's. Another
    /// case's peak torques are scaled by `first / its own` limit before the maximum, so each
    /// case is held to its own limit (exactly so when the limits are equal: the scale is 1).
    pub fn torque_limits(&self) -> [f64; 2] {
        self.cases[0].torque_limits
    }

    /// The reduction of `runs`, one per member in order: an error if any run failed, has a NaN
    /// figure or broke its case's velocity limit (`v_max ≥ v_cm1` or `w_max ≥ w_cm1`), else
    /// every figure at its worst (the settling time per [`Objective`], `settled` only if every
    /// run settled, `torque_limit_exceeded` if any exceeded its case's limits). A single run
    /// on the configured plant is returned as it is.
    pub fn reduce(&self, runs: Vec<Result<Metrics, RunError>>) -> Result<Metrics, RunError> {
        assert_eq!(runs.len(), self.members.len(), "one run per member");
        if self.is_single_run() {
            return runs.into_iter().next().expect("one run");
        }
        let first = self.torque_limits();
        let several = self.cases.len() > 1;
        let mut worst: Option<Metrics> = None;
        let mut settling_sum = 0.0;
        for (member, run) in self.members.iter().zip(runs) {
            let case = &self.cases[member.case];
            let m = run.map_err(|e| self.name_error(*member, e.to_string()))?;
            if has_nan(&m) {
                return Err(self.name_error(*member, "a metric is NaN".to_owned()));
            }
            if let Some(reason) = broken_velocity_limit(&m, case.velocity_limits) {
                return Err(self.name_error(*member, reason));
            }
            let mut m = m;
            if several {
                // x · 1 = x: a case with the first case's limits keeps its torques exactly.
                m.tau1_max *= first[0] / case.torque_limits[0];
                m.tau2_max *= first[1] / case.torque_limits[1];
            }
            settling_sum += m.settling_time;
            worst = Some(match worst {
                None => m,
                Some(w) => worse(&w, &m),
            });
        }
        let mut worst = worst.expect("a run set has one member at least");
        if self.objective == Objective::Mean {
            worst.settling_time = settling_sum / self.members.len() as f64;
        }
        Ok(worst)
    }

    /// Each case's own worst case over its plants, at its own limits (the report's rows), from
    /// the set's `runs` in member order.
    pub fn per_case(&self, runs: &[Result<Metrics, RunError>]) -> Vec<Result<Metrics, RunError>> {
        (0..self.cases.len())
            .map(|case| {
                let own = RunSet::new(vec![self.cases[case].clone()], Objective::Worst);
                let mine = self
                    .members
                    .iter()
                    .zip(runs)
                    .filter(|(m, _)| m.case == case)
                    .map(|(_, r)| r.clone())
                    .collect();
                own.reduce(mine)
            })
            .collect()
    }

    /// An error of one member's run, naming its plant and (when there are several) its case.
    fn name_error(&self, member: Member, reason: String) -> RunError {
        let case = &self.cases[member.case];
        let error = match member.plant {
            Some(index) => RunError::OnPlant {
                index,
                plant: case.plants[index].clone(),
                reason,
            },
            None => RunError::InCase {
                case: case.name.clone(),
                reason,
            },
        };
        match error {
            RunError::OnPlant { .. } if self.cases.len() > 1 => RunError::InCase {
                case: case.name.clone(),
                reason: error.to_string(),
            },
            error => error,
        }
    }
}

/// Every figure of `a` and `b` at its worst.
fn worse(w: &Metrics, m: &Metrics) -> Metrics {
    Metrics {
        xe_max: w.xe_max.max(m.xe_max),
        ye_max: w.ye_max.max(m.ye_max),
        thetae_max: w.thetae_max.max(m.thetae_max),
        v_max: w.v_max.max(m.v_max),
        w_max: w.w_max.max(m.w_max),
        tau1_max: w.tau1_max.max(m.tau1_max),
        tau2_max: w.tau2_max.max(m.tau2_max),
        settling_time: w.settling_time.max(m.settling_time),
        band_ratio: w.band_ratio.max(m.band_ratio),
        settled: w.settled && m.settled,
        torque_limit_exceeded: w.torque_limit_exceeded || m.torque_limit_exceeded,
        guard_steps: w.guard_steps.max(m.guard_steps),
    }
}

/// The worst case of `runs`, one per plant of one case in the experiment's order (`label`
/// names plant `i` in an error): [`RunSet::reduce`] on a robust set of one case.
pub fn worst_case(
    runs: Vec<Result<Metrics, RunError>>,
    label: impl Fn(usize) -> String,
    velocity_limits: [f64; 2],
) -> Result<Metrics, RunError> {
    let set = RunSet::new(
        vec![CaseRuns {
            name: String::new(),
            torque_limits: [f64::INFINITY; 2],
            velocity_limits,
            plants: (0..runs.len()).map(label).collect(),
        }],
        Objective::Worst,
    );
    set.reduce(runs)
}

/// Whether any figure of a run is NaN (which `f64::max` would silently skip).
fn has_nan(m: &Metrics) -> bool {
    m.table_row()
        .into_iter()
        .chain([m.band_ratio])
        .any(f64::is_nan)
}

/// Why a run broke a velocity limit, if it did (`|v| < v_cm1`, `|ω| < ω_cm1`, MODEL.md).
pub(crate) fn broken_velocity_limit(m: &Metrics, [v_cm1, w_cm1]: [f64; 2]) -> Option<String> {
    if m.v_max >= v_cm1 {
        Some(format!(
            "metrics.v_max = {} reaches limits.v_cm1 = {v_cm1}",
            m.v_max
        ))
    } else if m.w_max >= w_cm1 {
        Some(format!(
            "metrics.w_max = {} reaches limits.w_cm1 = {w_cm1}",
            m.w_max
        ))
    } else {
        None
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metrics(settling_time: f64, tau1_max: f64, w_max: f64) -> Metrics {
        Metrics {
            xe_max: 0.1,
            ye_max: 0.2,
            thetae_max: 0.3,
            v_max: 0.5,
            w_max,
            tau1_max,
            tau2_max: 1.0,
            settling_time,
            band_ratio: 0.5,
            settled: true,
            torque_limit_exceeded: tau1_max > 2.0,
            guard_steps: 0,
        }
    }

    fn label(i: usize) -> String {
        format!("plant.m = {}", 45 + i)
    }

    #[test]
    fn the_worst_case_takes_every_figure_at_its_worst() {
        let mut unsettled = metrics(80.0, 1.5, 0.2);
        unsettled.settled = false;
        unsettled.band_ratio = 3.0;
        let runs = vec![
            Ok(metrics(5.0, 1.9, 0.4)),
            Ok(metrics(7.0, 2.5, 0.3)),
            Ok(unsettled),
        ];
        let w = worst_case(runs, label, [1.5, 1.0]).unwrap();
        assert_eq!(
            (w.settling_time, w.tau1_max, w.w_max, w.band_ratio),
            (80.0, 2.5, 0.4, 3.0)
        );
        assert!(!w.settled && w.torque_limit_exceeded);
        let nominal = metrics(5.0, 1.9, 0.4);
        assert_eq!(
            worst_case(vec![Ok(nominal)], label, [1.5, 1.0]).unwrap(),
            nominal
        );
    }

    #[test]
    fn a_nan_on_any_plant_fails_the_evaluation() {
        let mut bad = metrics(5.0, 1.0, 0.4);
        bad.tau2_max = f64::NAN;
        let e = worst_case(
            vec![
                Ok(metrics(5.0, 1.0, 0.4)),
                Ok(metrics(6.0, 1.0, 0.4)),
                Ok(bad),
            ],
            label,
            [1.5, 1.0],
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "on sampled plant 2 (plant.m = 47): a metric is NaN"
        );
    }

    #[test]
    fn a_failed_run_or_a_broken_velocity_limit_fails_the_evaluation_naming_the_plant() {
        let diverged = RunError::Diverged {
            version: crate::fmu::description::Version::Fmi2,
            time: Some(12.15),
            messages: vec![],
        };
        let e = worst_case(
            vec![Ok(metrics(5.0, 1.0, 0.4)), Err(diverged)],
            label,
            [1.5, 1.0],
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "on sampled plant 1 (plant.m = 46): the run diverged after t = 12.15 s \
             (fmi2DoStep returned fmi2Discard)"
        );
        let e = worst_case(
            vec![Ok(metrics(5.0, 1.0, 0.4)), Ok(metrics(5.0, 1.0, 1.0))],
            label,
            [1.5, 1.0],
        )
        .unwrap_err();
        assert_eq!(
            e.to_string(),
            "on sampled plant 1 (plant.m = 46): metrics.w_max = 1 reaches limits.w_cm1 = 1"
        );
    }

    fn case(name: &str, tau: f64, plants: usize) -> CaseRuns {
        CaseRuns {
            name: name.to_owned(),
            torque_limits: [tau, tau],
            velocity_limits: [1.5, 1.0],
            plants: (0..plants).map(label).collect(),
        }
    }

    #[test]
    fn several_cases_hold_each_to_its_own_limit_and_reduce_per_the_objective() {
        let set = RunSet::new(vec![case("a", 2.0, 0), case("b", 4.0, 2)], Objective::Worst);
        assert_eq!(
            set.members(),
            [
                Member {
                    case: 0,
                    plant: None
                },
                Member {
                    case: 1,
                    plant: Some(0)
                },
                Member {
                    case: 1,
                    plant: Some(1)
                }
            ]
        );
        assert!(set.is_robust() && !set.is_single_run());
        let runs = || {
            vec![
                Ok(metrics(5.0, 1.5, 0.2)),
                Ok(metrics(9.0, 3.6, 0.2)),
                Ok(metrics(7.0, 1.0, 0.2)),
            ]
        };
        let w = set.reduce(runs()).unwrap();
        // 3.6 N·m of 4 is 1.8 of the first case's 2: within, and the worst.
        assert_eq!((w.settling_time, w.tau1_max), (9.0, 1.8));
        let mean = RunSet::new(vec![case("a", 2.0, 0), case("b", 4.0, 2)], Objective::Mean);
        assert_eq!(
            mean.reduce(runs()).unwrap().settling_time,
            (5.0 + 9.0 + 7.0) / 3.0
        );
        let per_case = set.per_case(&runs());
        assert_eq!(per_case[0].as_ref().unwrap().tau1_max, 1.5);
        assert_eq!(per_case[1].as_ref().unwrap().tau1_max, 3.6);
        let e = set
            .reduce(vec![
                Ok(metrics(5.0, 1.5, 0.2)),
                Ok(metrics(9.0, 3.6, 1.0)),
                Ok(metrics(7.0, 1.0, 0.2)),
            ])
            .unwrap_err();
        assert_eq!(
            e.to_string(),
            "in case b: on sampled plant 0 (plant.m = 45): metrics.w_max = 1 reaches \
             limits.w_cm1 = 1"
        );
        let nominal = RunSet::new(vec![case("a", 2.0, 0)], Objective::Mean);
        assert!(nominal.is_single_run());
        let mut odd = metrics(5.0, 1.5, 0.2);
        odd.tau2_max = f64::NAN;
        assert_eq!(
            nominal.reduce(vec![Ok(odd)]).unwrap().tau1_max,
            1.5,
            "as it is"
        );
    }
}
