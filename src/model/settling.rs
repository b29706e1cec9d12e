//! Online settling time of one error signal (MODEL.md §6): the interpolated time of the last
//! entry into the band for good, exact at every sample without storing the series.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

/// One error signal's settling tracker.
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub enum SettlingTracker {
    /// The usual case: the band is fixed by the initial error.
    Fixed(FixedBand),
    /// The band is a fraction of the group's running peak (the initial error was zero),
    /// so every past crossing may change meaning; keeps the suffix maxima to stay exact.
    Relative(RelativeBand),
}

/// Tracker for a band known from the start.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FixedBand {
    band: f64,
    outside: bool,
    last_entry: f64,
    previous: Option<(f64, f64)>,
}

/// Tracker for a band that is only known at the end (a fraction of the running peak).
#[derive(Debug, PartialEq, Serialize, Deserialize)]
pub struct RelativeBand {
    /// Suffix maxima, strictly decreasing in magnitude; the newest sample is always on top.
    suffix_maxima: Vec<Sample>,
}

impl Clone for SettlingTracker {
    fn clone(&self) -> Self {
        match self {
            Self::Fixed(tracker) => Self::Fixed(tracker.clone()),
            Self::Relative(tracker) => Self::Relative(tracker.clone()),
        }
    }

    /// A relative tracker copies into its own buffer (no allocation within its capacity).
    fn clone_from(&mut self, source: &Self) {
        if let (Self::Relative(mine), Self::Relative(theirs)) = (&mut *self, source) {
            mine.clone_from(theirs);
            return;
        }
        *self = source.clone();
    }
}

impl Clone for RelativeBand {
    /// With the source's capacity: a copy reserved for the run stays so.
    fn clone(&self) -> Self {
        let mut suffix_maxima = Vec::with_capacity(self.suffix_maxima.capacity());
        suffix_maxima.extend_from_slice(&self.suffix_maxima);
        Self { suffix_maxima }
    }

    fn clone_from(&mut self, source: &Self) {
        self.suffix_maxima.clone_from(&source.suffix_maxima);
    }
}

/// A sample and the one after it (`next` is None for the newest sample).
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
struct Sample {
    t: f64,
    magnitude: f64,
    next: Option<(f64, f64)>,
}

/// The tracker's answer at the current sample.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settling {
    /// Settling time; the current time while outside the band.
    pub time: f64,
    /// Inside the band now.
    pub settled: bool,
}

/// Linear interpolation of the time where the magnitude falls through `band`.
fn crossing(t0: f64, m0: f64, t1: f64, m1: f64, band: f64) -> f64 {
    t0 + (t1 - t0) * (m0 - band) / (m0 - m1)
}

impl FixedBand {
    /// A tracker with a fixed band half-width.
    pub fn new(band: f64) -> Self {
        Self {
            band,
            outside: false,
            last_entry: 0.0,
            previous: None,
        }
    }

    /// The band half-width.
    pub fn band(&self) -> f64 {
        self.band
    }

    fn record(&mut self, t: f64, magnitude: f64) {
        if magnitude > self.band {
            self.outside = true;
        } else if let (true, Some((t_prev, m_prev))) = (self.outside, self.previous) {
            self.last_entry = crossing(t_prev, m_prev, t, magnitude, self.band);
            self.outside = false;
        }
        self.previous = Some((t, magnitude));
    }

    fn settling(&self, now: f64) -> Settling {
        if self.outside {
            Settling {
                time: now,
                settled: false,
            }
        } else {
            Settling {
                time: self.last_entry,
                settled: true,
            }
        }
    }
}

impl RelativeBand {
    /// A tracker with room for `capacity` samples reserved up front.
    pub fn with_capacity(capacity: usize) -> Self {
        Self {
            suffix_maxima: Vec::with_capacity(capacity),
        }
    }

    fn record(&mut self, t: f64, magnitude: f64) {
        if let Some(top) = self.suffix_maxima.last_mut() {
            top.next = Some((t, magnitude));
        }
        while self
            .suffix_maxima
            .last()
            .is_some_and(|top| top.magnitude <= magnitude)
        {
            self.suffix_maxima.pop();
        }
        self.suffix_maxima.push(Sample {
            t,
            magnitude,
            next: None,
        });
    }

    fn settling(&self, band: f64, now: f64) -> Settling {
        // Every later sample is smaller than a suffix maximum, so the latest sample above the
        // band is the last suffix maximum above it.
        let above = self.suffix_maxima.partition_point(|s| s.magnitude > band);
        let Some(last_out) = above.checked_sub(1).map(|i| self.suffix_maxima[i]) else {
            return Settling {
                time: 0.0,
                settled: true,
            };
        };
        match last_out.next {
            None => Settling {
                time: now,
                settled: false,
            },
            Some((t_next, m_next)) => Settling {
                time: crossing(last_out.t, last_out.magnitude, t_next, m_next, band),
                settled: true,
            },
        }
    }
}

impl SettlingTracker {
    /// Records the magnitude of the error at time `t`.
    // Inlined: the loop's step is then one function, like the floor (BENCHMARKS.md).
    #[inline]
    pub fn record(&mut self, t: f64, magnitude: f64) {
        match self {
            Self::Fixed(tracker) => tracker.record(t, magnitude),
            Self::Relative(tracker) => tracker.record(t, magnitude),
        }
    }

    /// Settling time and state at `now`, with `relative_band` used by a relative tracker.
    pub fn settling(&self, relative_band: f64, now: f64) -> Settling {
        match self {
            Self::Fixed(tracker) => tracker.settling(now),
            Self::Relative(tracker) => tracker.settling(relative_band, now),
        }
    }

    /// The band in force: the fixed one, or `relative_band`.
    pub fn band(&self, relative_band: f64) -> f64 {
        match self {
            Self::Fixed(tracker) => tracker.band(),
            Self::Relative(_) => relative_band,
        }
    }
}

/// Offline reference: the settling time of a whole series against a band.
pub fn settling_time_offline(times: &[f64], magnitudes: &[f64], band: f64) -> Settling {
    let Some(last_out) = magnitudes.iter().rposition(|&m| m > band) else {
        return Settling {
            time: 0.0,
            settled: true,
        };
    };
    if last_out + 1 == magnitudes.len() {
        return Settling {
            time: times[last_out],
            settled: false,
        };
    }
    Settling {
        time: crossing(
            times[last_out],
            magnitudes[last_out],
            times[last_out + 1],
            magnitudes[last_out + 1],
            band,
        ),
        settled: true,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use proptest::prelude::*;

    proptest! {
        /// The online trackers agree with the offline computation after every sample.
        #[test]
        fn online_equals_offline(values in proptest::collection::vec(0.0..1.0f64, 1..300), band in 0.05..0.95f64) {
            let times: Vec<f64> = (0..values.len()).map(|j| j as f64 * 0.01).collect();
            let mut fixed = SettlingTracker::Fixed(FixedBand::new(band));
            let mut relative = SettlingTracker::Relative(RelativeBand::with_capacity(4));
            for j in 0..values.len() {
                fixed.record(times[j], values[j]);
                relative.record(times[j], values[j]);
                let offline = settling_time_offline(&times[..=j], &values[..=j], band);
                prop_assert_eq!(fixed.settling(band, times[j]), offline);
                prop_assert_eq!(relative.settling(band, times[j]), offline);
                // The relative tracker must answer for any band, not just the one it saw.
                let other = band * 0.5;
                prop_assert_eq!(
                    relative.settling(other, times[j]),
                    settling_time_offline(&times[..=j], &values[..=j], other)
                );
            }
        }
    }

    #[test]
    fn interpolates_the_last_entry() {
        let times = [0.0, 1.0, 2.0, 3.0];
        let values = [1.0, 0.5, 0.3, 0.1];
        let s = settling_time_offline(&times, &values, 0.2);
        assert!(s.settled);
        assert!((s.time - 2.5).abs() < 1e-12);
    }
}
