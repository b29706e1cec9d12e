//! The shared test vectors (tuner/paths/vectors.toml): the Python twin's tests read the same
//! file, so both regenerate the same bytes and print the same one-line errors.

use std::path::{Path, PathBuf};

use serde::Deserialize;

use super::{build, fmu_waypoint_distances, parse_waypoints, report_lines, Limits};
use super::{DEFAULT_ACCEL, DEFAULT_STEP_SIZE, DEFAULT_TURN_RATE};

#[derive(Deserialize)]
struct Vectors {
    case: Vec<Case>,
    error: Vec<ErrorCase>,
}

#[derive(Deserialize)]
struct Options {
    speed: f64,
    #[serde(default = "accel")]
    accel: f64,
    #[serde(default = "turn_rate")]
    turn_rate: f64,
    #[serde(default = "step_size")]
    step_size: f64,
}

fn accel() -> f64 {
    DEFAULT_ACCEL
}
fn turn_rate() -> f64 {
    DEFAULT_TURN_RATE
}
fn step_size() -> f64 {
    DEFAULT_STEP_SIZE
}

impl Options {
    fn limits(&self) -> Limits {
        Limits {
            speed: self.speed,
            accel: self.accel,
            turn_rate: self.turn_rate,
            step_size: self.step_size,
        }
    }
}

#[derive(Deserialize)]
struct Case {
    waypoints: String,
    out: String,
    report: String,
    #[serde(flatten)]
    options: Options,
}

#[derive(Deserialize)]
struct ErrorCase {
    text: String,
    message: String,
    #[serde(flatten)]
    options: Options,
}

fn folder() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("paths")
}

fn vectors() -> Vectors {
    let text = std::fs::read_to_string(folder().join("vectors.toml")).unwrap();
    toml::from_str(&text).unwrap()
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

#[test]
fn every_case_regenerates_its_committed_table_snippet_and_report() {
    let cases = vectors().case;
    assert!(cases.len() >= 5);
    for case in cases {
        let waypoints = folder().join(&case.waypoints);
        let out = folder().join(&case.out);
        let points = parse_waypoints(&read(&waypoints), &case.waypoints).unwrap();
        let limits = case.options.limits();
        let name = out.file_name().unwrap().to_str().unwrap();
        let reference = build(&points, &case.waypoints, name, limits).unwrap();
        assert!(
            reference.csv == read(&out),
            "{}: the table differs",
            case.out
        );
        assert_eq!(
            reference.toml,
            read(&out.with_extension("toml")),
            "{}",
            case.out
        );
        let distances = fmu_waypoint_distances(&points, &reference, limits.step_size);
        let report = report_lines(&points, &reference, &distances).join("\n") + "\n";
        assert_eq!(
            report,
            read(&folder().join(&case.report)),
            "{}",
            case.report
        );
        // Every example and vector passes its waypoints within 2 cm (in fact within 1 mm).
        let worst = distances.iter().copied().fold(0.0, f64::max);
        assert!(worst <= 0.001, "{}: {worst} m", case.waypoints);
    }
}

#[test]
fn every_error_case_gets_its_one_line() {
    for case in vectors().error {
        let limits = case.options.limits();
        let message = limits
            .check()
            .and_then(|()| parse_waypoints(&case.text, "w.txt"))
            .and_then(|points| build(&points, "w.txt", "t.csv", limits))
            .map(|_| ())
            .unwrap_err()
            .0;
        assert_eq!(message, case.message);
    }
}
