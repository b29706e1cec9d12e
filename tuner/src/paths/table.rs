//! The table and the snippet: rows every [`SAMPLE_INTERVAL`], `vd` half a step and `ωd` one
//! step ahead of the row's time, so that the FMU's explicit Euler steps are the midpoint rule.

use super::profile::profile;
use super::{format_number, Limits, PathError, Waypoint, MAX_ROWS, SAMPLE_INTERVAL};

/// What `reference` writes, and what its check needs.
#[derive(Debug, Clone, PartialEq)]
pub struct Reference {
    /// TABLE.csv.
    pub csv: String,
    /// TABLE.toml.
    pub toml: String,
    /// `xd0, yd0, θd0` as written.
    pub start: [f64; 3],
    /// When the path reaches each waypoint (s).
    pub waypoint_times: Vec<f64>,
    /// `t, vd, wd, vd_dot, wd_dot` as written (the text read back).
    pub rows: Vec<[f64; 5]>,
}

/// The table and snippet for these waypoints (`name` is the waypoint file in messages,
/// `table_name` the table's file name the snippet refers to).
pub fn build(
    points: &[Waypoint],
    name: &str,
    table_name: &str,
    limits: Limits,
) -> Result<Reference, PathError> {
    limits.check()?;
    let p = profile(points, name, limits)?;
    let count = (p.duration() / SAMPLE_INTERVAL).ceil() as usize + 1;
    if count > MAX_ROWS {
        return Err(PathError(format!(
            "{name}: the path takes {} s, more than the {MAX_ROWS} rows of {} s the FMU reads",
            format_number(p.duration()),
            format_number(SAMPLE_INTERVAL)
        )));
    }
    let (h, half) = (limits.step_size, limits.step_size / 2.0);
    let mut csv = String::from("t,vd,wd,vd_dot,wd_dot\n");
    let mut rows = Vec::with_capacity(count);
    let (mut iv, mut iw) = (0, 0);
    for j in 0..count {
        let t = j as f64 * SAMPLE_INTERVAL;
        let speed = p.motion(t + half, &mut iv);
        let turn = p.motion(t + h, &mut iw);
        let texts = [t, speed.v, turn.w, speed.v_dot, turn.w_dot].map(format_number);
        csv.push_str(&texts.join(","));
        csv.push('\n');
        rows.push(texts.each_ref().map(|text| read_back(text)));
    }
    let first = p.start_tangent();
    let pose = [
        format_number(points[0].x),
        format_number(points[0].y),
        format_number((-first.0).atan2(first.1)),
    ];
    let quoted = table_name.replace('\\', "\\\\").replace('"', "\\\"");
    let toml = format!(
        "# The start pose of the reference in {table_name} (docs/PATHS.md).\n\
         [reference]\n\
         table = \"{quoted}\"\n\
         xd0 = {}\n\
         yd0 = {}\n\
         thetad0 = {}\n",
        pose[0], pose[1], pose[2]
    );
    Ok(Reference {
        csv,
        toml,
        start: pose.each_ref().map(|text| read_back(text)),
        waypoint_times: p.waypoint_index.iter().map(|&i| p.times[i]).collect(),
        rows,
    })
}

/// A number as the FMU reads the text [`format_number`] wrote.
fn read_back(text: &str) -> f64 {
    text.parse()
        .expect("format_number writes decimal numbers, which parse")
}
