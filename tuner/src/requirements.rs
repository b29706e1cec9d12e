//! `simulate --require limits,settled [--max-settling-time S]`: what a CI job gates a gain
//! change on. The first broken requirement is one line naming the figure, its value and the
//! rule, e.g. `metrics.tau1_max = 11.2 exceeds limits.tau1_max = 10`.

use clap::ValueEnum;
use serde::Serialize;

use crate::metrics::Metrics;
use crate::run_set::broken_velocity_limit;

/// What a run must do.
#[derive(Clone, Copy, Debug, PartialEq, Eq, PartialOrd, Ord, ValueEnum, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Requirement {
    /// Keep both torque limits (`metrics.tau*_max <= limits.tau*_max`, the FMU's verdict) and
    /// both velocity limits (`metrics.v_max < limits.v_cm1`, `metrics.w_max < limits.w_cm1`).
    Limits,
    /// Settle within the run (`metrics.settled`), and by `--max-settling-time` if given.
    Settled,
}

/// The requirements of one check, with the limits the run was held to.
#[derive(Clone, Debug, PartialEq)]
pub struct Requirements {
    /// What is required, each once, in order.
    pub required: Vec<Requirement>,
    /// The latest acceptable settling time, in s (implies [`Requirement::Settled`]).
    pub max_settling_time: Option<f64>,
}

impl Requirements {
    /// `--require` and `--max-settling-time` as given; `None` when neither was.
    pub fn new(required: &[Requirement], max_settling_time: Option<f64>) -> Option<Self> {
        let mut required = required.to_vec();
        if max_settling_time.is_some() {
            required.push(Requirement::Settled);
        }
        required.sort();
        required.dedup();
        (!required.is_empty()).then_some(Self {
            required,
            max_settling_time,
        })
    }

    /// The first requirement `m` breaks, as one line; `None` when the run meets them all.
    /// `torque_limits` are `limits.tau1_max`, `limits.tau2_max`; `velocity_limits` are
    /// `limits.v_cm1`, `limits.w_cm1`.
    pub fn violation(
        &self,
        m: &Metrics,
        torque_limits: [f64; 2],
        velocity_limits: [f64; 2],
    ) -> Option<String> {
        self.required
            .iter()
            .find_map(|requirement| match requirement {
                Requirement::Limits => broken_torque_limit(m, torque_limits)
                    .or_else(|| broken_velocity_limit(m, velocity_limits)),
                Requirement::Settled => self.late_or_unsettled(m),
            })
    }

    fn late_or_unsettled(&self, m: &Metrics) -> Option<String> {
        if !m.settled {
            return Some(format!(
                "the run does not settle: metrics.settled = false (metrics.band_ratio = {} at \
                 the end, must be <= 1)",
                m.band_ratio
            ));
        }
        let max = self.max_settling_time?;
        (m.settling_time > max).then(|| {
            format!(
                "the run settles too late: metrics.settling_time = {} s exceeds \
                 --max-settling-time {max} s",
                m.settling_time
            )
        })
    }
}

/// Why a run broke a torque limit, if the FMU says it did.
fn broken_torque_limit(m: &Metrics, [tau1, tau2]: [f64; 2]) -> Option<String> {
    if !m.torque_limit_exceeded {
        return None;
    }
    Some(if m.tau1_max > tau1 {
        format!(
            "metrics.tau1_max = {} exceeds limits.tau1_max = {tau1}",
            m.tau1_max
        )
    } else if m.tau2_max > tau2 {
        format!(
            "metrics.tau2_max = {} exceeds limits.tau2_max = {tau2}",
            m.tau2_max
        )
    } else {
        "metrics.torque_limit_exceeded = true (the FMU's verdict on the torque limits)".to_owned()
    })
}

/// Parses `--max-settling-time`: positive, finite seconds.
pub fn parse_max_settling_time(text: &str) -> Result<f64, String> {
    let t: f64 = text
        .trim()
        .parse()
        .map_err(|_| format!("`{text}` is not a number of seconds"))?;
    if !(t > 0.0 && t.is_finite()) {
        return Err(format!("{text} s: must be positive and finite"));
    }
    Ok(t)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn metrics() -> Metrics {
        Metrics {
            xe_max: 0.1,
            ye_max: 0.2,
            thetae_max: 0.3,
            v_max: 1.0,
            w_max: 0.5,
            tau1_max: 9.0,
            tau2_max: 8.0,
            settling_time: 12.0,
            band_ratio: 0.9,
            settled: true,
            torque_limit_exceeded: false,
            guard_steps: 0,
        }
    }

    const TORQUE: [f64; 2] = [10.0, 10.0];
    const VELOCITY: [f64; 2] = [1.5, 1.0];

    fn check(r: &Requirements, m: &Metrics) -> Option<String> {
        r.violation(m, TORQUE, VELOCITY)
    }

    #[test]
    fn nothing_required_is_no_check() {
        assert_eq!(Requirements::new(&[], None), None);
        let r = Requirements::new(&[], Some(5.0)).unwrap();
        assert_eq!(r.required, [Requirement::Settled]);
    }

    #[test]
    fn each_broken_rule_is_named_with_its_value() {
        let all =
            Requirements::new(&[Requirement::Settled, Requirement::Limits], Some(12.5)).unwrap();
        assert_eq!(check(&all, &metrics()), None);
        let torque = Metrics {
            tau2_max: 10.5,
            torque_limit_exceeded: true,
            ..metrics()
        };
        assert_eq!(
            check(&all, &torque).unwrap(),
            "metrics.tau2_max = 10.5 exceeds limits.tau2_max = 10"
        );
        let fast = Metrics {
            w_max: 1.0,
            ..metrics()
        };
        assert!(check(&all, &fast)
            .unwrap()
            .contains("metrics.w_max = 1 reaches limits.w_cm1"));
        let unsettled = Metrics {
            settled: false,
            band_ratio: 1.7,
            ..metrics()
        };
        let reason = check(&all, &unsettled).unwrap();
        assert!(
            reason.contains("does not settle") && reason.contains("1.7"),
            "{reason}"
        );
        let late = Metrics {
            settling_time: 12.6,
            ..metrics()
        };
        assert_eq!(
            check(&all, &late).unwrap(),
            "the run settles too late: metrics.settling_time = 12.6 s exceeds \
             --max-settling-time 12.5 s"
        );
    }

    #[test]
    fn only_what_is_required_is_checked() {
        let limits = Requirements::new(&[Requirement::Limits], None).unwrap();
        let unsettled = Metrics {
            settled: false,
            ..metrics()
        };
        assert_eq!(check(&limits, &unsettled), None);
        let settled = Requirements::new(&[Requirement::Settled], None).unwrap();
        let over = Metrics {
            tau1_max: 11.0,
            torque_limit_exceeded: true,
            ..metrics()
        };
        assert_eq!(check(&settled, &over), None);
        assert!(check(&limits, &over)
            .unwrap()
            .starts_with("metrics.tau1_max = 11 exceeds"));
    }

    #[test]
    fn the_settling_time_bound_must_be_positive_and_finite() {
        assert_eq!(parse_max_settling_time("7.5"), Ok(7.5));
        for bad in ["0", "-1", "inf", "NaN", "soon"] {
            assert!(parse_max_settling_time(bad).is_err(), "{bad}");
        }
    }
}
