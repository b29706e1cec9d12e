//! One run's time series, sampled at every internal step, and its CSV form.

use std::io::{self, Write};

use serde::{Deserialize, Serialize};

/// The signals at one sample time `t_j = j·Δt`.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    pub t: f64,
    pub x: f64,
    pub y: f64,
    pub theta: f64,
    pub xd: f64,
    pub yd: f64,
    pub thetad: f64,
    pub xe: f64,
    pub ye: f64,
    pub thetae: f64,
    pub v: f64,
    pub w: f64,
    pub tau1: f64,
    pub tau2: f64,
}

impl Sample {
    /// The FMU output names read for a sample, in [`Sample::from_outputs`] order (no `t`).
    pub const OUTPUTS: [&'static str; 13] = [
        "x", "y", "theta", "xd", "yd", "thetad", "xe", "ye", "thetae", "v", "w", "tau1", "tau2",
    ];

    /// The CSV header.
    pub const COLUMNS: [&'static str; 14] = [
        "t", "x", "y", "theta", "xd", "yd", "thetad", "xe", "ye", "thetae", "v", "w", "tau1",
        "tau2",
    ];

    /// Builds a sample from the values of [`Sample::OUTPUTS`].
    pub fn from_outputs(t: f64, o: &[f64; 13]) -> Self {
        Self {
            t,
            x: o[0],
            y: o[1],
            theta: o[2],
            xd: o[3],
            yd: o[4],
            thetad: o[5],
            xe: o[6],
            ye: o[7],
            thetae: o[8],
            v: o[9],
            w: o[10],
            tau1: o[11],
            tau2: o[12],
        }
    }

    /// The values in [`Sample::COLUMNS`] order.
    pub fn values(&self) -> [f64; 14] {
        [
            self.t,
            self.x,
            self.y,
            self.theta,
            self.xd,
            self.yd,
            self.thetad,
            self.xe,
            self.ye,
            self.thetae,
            self.v,
            self.w,
            self.tau1,
            self.tau2,
        ]
    }
}

/// Writes samples as CSV with a header; values at full (round-trip) precision.
pub fn write_csv<W: Write>(samples: &[Sample], out: W) -> io::Result<()> {
    let mut out = io::BufWriter::new(out);
    writeln!(out, "{}", Sample::COLUMNS.join(","))?;
    for sample in samples {
        let row: Vec<String> = sample.values().iter().map(|v| v.to_string()).collect();
        writeln!(out, "{}", row.join(","))?;
    }
    out.flush()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn csv_has_the_documented_columns_and_full_precision() {
        let mut o = [0.0; 13];
        o[0] = 0.1 + 0.2;
        let samples = [
            Sample::from_outputs(0.0, &o),
            Sample::from_outputs(0.01, &o),
        ];
        let mut buffer = Vec::new();
        write_csv(&samples, &mut buffer).unwrap();
        let text = String::from_utf8(buffer).unwrap();
        let mut lines = text.lines();
        assert_eq!(
            lines.next().unwrap(),
            "t,x,y,theta,xd,yd,thetad,xe,ye,thetae,v,w,tau1,tau2"
        );
        let first: Vec<f64> = lines
            .next()
            .unwrap()
            .split(',')
            .map(|v| v.parse().unwrap())
            .collect();
        assert_eq!(first.len(), 14);
        assert_eq!(first[1], 0.1 + 0.2);
        assert_eq!(text.lines().count(), 3);
    }
}
