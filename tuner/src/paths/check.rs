//! The check: the reference pose as the FMU integrates it (explicit Euler at the step size
//! from the table's cubic Hermite vd, ωd, MODEL.md §2), and how far it passes from each
//! waypoint.

use super::{format_number, Reference, Waypoint};

/// `(vd, ωd)` at `t` from the table's Hermite pieces, searching from row `*start`: the row
/// at or before `t` (the first and last pieces extrapolate).
fn hermite(rows: &[[f64; 5]], t: f64, start: &mut usize) -> (f64, f64) {
    let last = rows.len() - 1;
    let mut i = *start;
    while i < last - 1 && rows[i + 1][0] <= t {
        i += 1;
    }
    *start = i;
    let [t0, v0, w0, dv0, dw0] = rows[i];
    let [t1, v1, w1, dv1, dw1] = rows[i + 1];
    let (h, x) = (t1 - t0, t - t0);
    (cubic(h, x, v0, dv0, v1, dv1), cubic(h, x, w0, dw0, w1, dw1))
}

/// The cubic through `(y0, d0)` and `(y1, d1)` over `h`, at `x`, in the coefficients and
/// Horner order of docs/MODEL.md (SciPy's `CubicHermiteSpline`), as the FMU evaluates it.
fn cubic(h: f64, x: f64, y0: f64, d0: f64, y1: f64, d1: f64) -> f64 {
    let slope = (y1 - y0) / h;
    let t = (d0 + d1 - 2.0 * slope) / h;
    let c0 = t / h;
    let c1 = (slope - d0) / h - t;
    ((c0 * x + c1) * x + d0) * x + y0
}

/// The reference pose `[x, y, θ]` at `t_k = k·step_size` over the table's span, integrated
/// as the FMU does.
pub fn euler_poses(reference: &Reference, step_size: f64) -> Vec<[f64; 3]> {
    let rows = &reference.rows;
    let end = rows[rows.len() - 1][0];
    let steps = (end / step_size + 1e-6).floor() as usize;
    let [mut x, mut y, mut theta] = reference.start;
    let mut poses = Vec::with_capacity(steps + 1);
    poses.push([x, y, theta]);
    let mut row = 0;
    for k in 0..steps {
        let (v, w) = hermite(rows, k as f64 * step_size, &mut row);
        let (sin, cos) = theta.sin_cos();
        (x, y, theta) = (
            x + step_size * (-v * sin),
            y + step_size * (v * cos),
            theta + step_size * w,
        );
        poses.push([x, y, theta]);
    }
    poses
}

/// For each waypoint, the distance to the polyline through the poses `(xs[k], ys[k])` at
/// `t_k = k·step_size`, over the steps between the neighbouring waypoints' times.
pub fn waypoint_distances(
    points: &[Waypoint],
    waypoint_times: &[f64],
    xs: &[f64],
    ys: &[f64],
    step_size: f64,
) -> Vec<f64> {
    let last = xs.len() - 1;
    points
        .iter()
        .enumerate()
        .map(|(i, point)| {
            let lo = if i > 0 { waypoint_times[i - 1] } else { 0.0 };
            let hi = waypoint_times.get(i + 1).copied().unwrap_or(f64::INFINITY);
            let mut k = ((lo / step_size).floor().max(0.0) as usize).min(last - 1);
            let mut best = f64::INFINITY;
            while k < last && k as f64 * step_size <= hi {
                let (ax, ay) = (xs[k], ys[k]);
                let (ex, ey) = (xs[k + 1] - ax, ys[k + 1] - ay);
                let (wx, wy) = (point.x - ax, point.y - ay);
                let length2 = ex * ex + ey * ey;
                let lambda = if length2 == 0.0 {
                    0.0
                } else {
                    ((wx * ex + wy * ey) / length2).clamp(0.0, 1.0)
                };
                let (dx, dy) = (wx - lambda * ex, wy - lambda * ey);
                best = best.min((dx * dx + dy * dy).sqrt());
                k += 1;
            }
            best
        })
        .collect()
}

/// For each waypoint, how far the reference pose the FMU integrates from `reference` at
/// `step_size` passes from it ([`euler_poses`], then [`waypoint_distances`]).
pub fn fmu_waypoint_distances(
    points: &[Waypoint],
    reference: &Reference,
    step_size: f64,
) -> Vec<f64> {
    let poses = euler_poses(reference, step_size);
    let xs: Vec<f64> = poses.iter().map(|p| p[0]).collect();
    let ys: Vec<f64> = poses.iter().map(|p| p[1]).collect();
    waypoint_distances(points, &reference.waypoint_times, &xs, &ys, step_size)
}

/// What the command prints: the start pose, then each waypoint's distance and the largest.
pub fn report_lines(points: &[Waypoint], reference: &Reference, distances: &[f64]) -> Vec<String> {
    let [x0, y0, theta0] = reference.start;
    let mut lines = vec![
        format!("xd0 = {}", format_number(x0)),
        format!("yd0 = {}", format_number(y0)),
        format!("thetad0 = {}", format_number(theta0)),
    ];
    for ((point, t), d) in points.iter().zip(&reference.waypoint_times).zip(distances) {
        lines.push(format!(
            "waypoint line {} ({}, {}) at t = {t:.3} s: passed at {:.6} mm",
            point.line,
            format_number(point.x),
            format_number(point.y),
            d * 1000.0
        ));
    }
    let max = distances.iter().copied().fold(0.0, f64::max);
    lines.push(format!("max distance: {:.6} mm", max * 1000.0));
    lines
}
