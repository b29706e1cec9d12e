//! Reference tables from waypoints (`wmr-tuner reference`): a C² spline through the waypoints,
//! a speed profile within the speed, acceleration and turn-rate limits, and the table and
//! start-pose snippet the FMU takes, checked against the pose as the FMU integrates it.
//!
//! docs/PATHS.md defines every step; the Python twin (`wmr_fmu.paths`) implements the same
//! page and writes the same bytes. Only + − × ÷ and sqrt enter the table (correctly rounded
//! in both languages); the start heading's atan2 and the check's sin and cos are the only
//! transcendental functions.

mod check;
mod profile;
mod spline;
mod table;
#[cfg(test)]
mod vectors;
mod waypoints;

use std::path::{Path, PathBuf};

pub use check::{euler_poses, fmu_waypoint_distances, report_lines, waypoint_distances};
pub use table::{build, Reference};
pub use waypoints::{parse_waypoints, read_waypoints, Waypoint};

/// Spacing of the arc-length grid along the spline parameter (m).
pub const GRID_SPACING: f64 = 0.01;
/// Time between table rows (s).
pub const SAMPLE_INTERVAL: f64 = 0.05;
/// The slowest cruising speed a turn may demand, as a fraction of `--speed`.
pub const MIN_SPEED_FRACTION: f64 = 0.1;
/// Default `--accel` (m/s²).
pub const DEFAULT_ACCEL: f64 = 0.2;
/// Default `--turn-rate` (rad/s).
pub const DEFAULT_TURN_RATE: f64 = 0.5;
/// Default `--step-size` (s): the FMU's.
pub const DEFAULT_STEP_SIZE: f64 = 0.01;
/// The most rows the FMU reads.
pub const MAX_ROWS: usize = 1_000_000;

/// A bad waypoint file or option: one line naming the file, the line and the rule.
#[derive(Debug, Clone, PartialEq, Eq, thiserror::Error)]
#[error("{0}")]
pub struct PathError(pub String);

/// The limits a path is laid out for.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Limits {
    /// `--speed` (m/s).
    pub speed: f64,
    /// `--accel` (m/s²).
    pub accel: f64,
    /// `--turn-rate` (rad/s).
    pub turn_rate: f64,
    /// `--step-size` (s): the FMU's step the table is laid out for.
    pub step_size: f64,
}

impl Limits {
    /// The limits with the defaults for everything but the speed.
    pub fn with_speed(speed: f64) -> Self {
        Limits {
            speed,
            accel: DEFAULT_ACCEL,
            turn_rate: DEFAULT_TURN_RATE,
            step_size: DEFAULT_STEP_SIZE,
        }
    }

    /// Each a finite number above 0.
    pub fn check(&self) -> Result<(), PathError> {
        for (flag, value) in [
            ("--speed", self.speed),
            ("--accel", self.accel),
            ("--turn-rate", self.turn_rate),
            ("--step-size", self.step_size),
        ] {
            if !(value.is_finite() && value > 0.0) {
                return Err(PathError(format!(
                    "{flag} {}: must be a finite number above 0",
                    format_any(value)
                )));
            }
        }
        Ok(())
    }
}

/// Nine decimals, trailing zeros and a trailing point dropped, never `-0` (docs/PATHS.md).
pub fn format_number(value: f64) -> String {
    let mut text = format!("{value:.9}");
    if text.contains('.') {
        let trimmed = text.trim_end_matches('0').trim_end_matches('.').len();
        text.truncate(trimmed);
    }
    if text == "-0" {
        "0".to_owned()
    } else {
        text
    }
}

/// [`format_number`], with `inf`, `-inf` and `nan` spelled as Python spells them.
fn format_any(value: f64) -> String {
    if value.is_nan() {
        "nan".to_owned()
    } else if value.is_infinite() {
        if value > 0.0 { "inf" } else { "-inf" }.to_owned()
    } else {
        format_number(value)
    }
}

/// Where the snippet goes: the table's path with the extension `.toml`.
pub fn snippet_path(out: &Path) -> PathBuf {
    out.with_extension("toml")
}

/// The `reference` command: writes the table and the snippet, returns the lines to print.
pub fn run(waypoints: &Path, out: &Path, limits: Limits) -> Result<Vec<String>, PathError> {
    let snippet = snippet_path(out);
    if snippet == out {
        return Err(PathError(format!(
            "{}: --out must not end in .toml (the snippet goes there)",
            out.display()
        )));
    }
    limits.check()?;
    let points = read_waypoints(waypoints)?;
    let table_name = out
        .file_name()
        .map(|name| name.to_string_lossy().into_owned())
        .ok_or_else(|| PathError(format!("{}: --out names no file", out.display())))?;
    let reference = build(
        &points,
        &waypoints.display().to_string(),
        &table_name,
        limits,
    )?;
    let distances = fmu_waypoint_distances(&points, &reference, limits.step_size);
    let write = |path: &Path, text: &str| {
        std::fs::write(path, text)
            .map_err(|error| PathError(format!("{}: cannot write it ({error})", path.display())))
    };
    write(out, &reference.csv)?;
    write(&snippet, &reference.toml)?;
    Ok(report_lines(&points, &reference, &distances))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn numbers_are_formatted_with_nine_decimals_trimmed() {
        for (value, text) in [
            (0.0, "0"),
            (-0.0, "0"),
            (-1e-12, "0"),
            (1.0, "1"),
            (0.25, "0.25"),
            (-std::f64::consts::FRAC_PI_2, "-1.570796327"),
            (12.3456789014, "12.345678901"),
            (100.0, "100"),
        ] {
            assert_eq!(format_number(value), text, "{value}");
        }
    }

    #[test]
    fn a_tie_rounds_to_even_as_python_does() {
        // 2^-10 = 0.0009765625 is a tie at nine decimals.
        assert_eq!(format_number(0.0009765625), "0.000976562");
        assert_eq!(format_number(0.0029296875), "0.002929688");
    }

    #[test]
    fn bad_limits_name_the_flag_and_the_rule() {
        for (limits, flag) in [
            (Limits::with_speed(0.0), "--speed 0:"),
            (Limits::with_speed(f64::NAN), "--speed nan:"),
            (
                Limits {
                    accel: -1.0,
                    ..Limits::with_speed(1.0)
                },
                "--accel -1:",
            ),
            (
                Limits {
                    turn_rate: f64::INFINITY,
                    ..Limits::with_speed(1.0)
                },
                "--turn-rate inf:",
            ),
        ] {
            let message = limits.check().unwrap_err().0;
            assert!(message.starts_with(flag), "{message}");
            assert!(message.ends_with("must be a finite number above 0"));
        }
    }
}
