//! The worst case of one gain vector over the sampled plants of a robust experiment
//! (`docs/OPTIMIZER.md`, "Robust tuning"): what the optimiser sees with `--robust`.

use crate::fmu::RunError;
use crate::metrics::Metrics;

/// The worst case of `runs`, one per plant in the experiment's order (`label` names plant
/// `i` in an error): an error if any run failed or broke a velocity limit (`v_max ≥ v_cm1` or
/// `w_max ≥ w_cm1`), else every figure at its worst (maxima of the peaks and of `t_s`,
/// `settled` only if every plant settled).
pub fn worst_case(
    runs: Vec<Result<Metrics, RunError>>,
    label: impl Fn(usize) -> String,
    velocity_limits: [f64; 2],
) -> Result<Metrics, RunError> {
    let mut worst: Option<Metrics> = None;
    for (index, run) in runs.into_iter().enumerate() {
        let on_plant = |reason: String| RunError::OnPlant {
            index,
            plant: label(index),
            reason,
        };
        let m = run.map_err(|e| on_plant(e.to_string()))?;
        if has_nan(&m) {
            return Err(on_plant("a metric is NaN".to_owned()));
        }
        if let Some(reason) = broken_velocity_limit(&m, velocity_limits) {
            return Err(on_plant(reason));
        }
        worst = Some(match worst {
            None => m,
            Some(w) => Metrics {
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
            },
        });
    }
    Ok(worst.expect("a robust experiment has the nominal plant at least"))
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
}
