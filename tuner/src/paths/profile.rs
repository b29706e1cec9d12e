//! The speed profile over an arc-length grid (forward–backward pass within V, A and W) and
//! the motion it gives at any time: constant acceleration between grid points.

use super::spline::{spline, Segment};
use super::{format_number, Limits, PathError, Waypoint, GRID_SPACING, MIN_SPEED_FRACTION};

/// A grid point: its piece, its σ on that piece and its κ.
#[derive(Debug, Clone, Copy)]
struct GridPoint {
    segment: usize,
    sigma: f64,
    curvature: f64,
}

/// The motion along the path: speeds and times at the grid points.
#[derive(Debug, Clone)]
pub struct Profile {
    segments: Vec<Segment>,
    grid: Vec<GridPoint>,
    /// Arc length of interval i.
    ds: Vec<f64>,
    /// σ at the end of interval i, on interval i's piece.
    sigma_end: Vec<f64>,
    speeds: Vec<f64>,
    /// Time at each grid point.
    pub times: Vec<f64>,
    accels: Vec<f64>,
    /// The grid index of each waypoint.
    pub waypoint_index: Vec<usize>,
}

/// `(v, v̇, ω, ω̇)` at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Motion {
    pub v: f64,
    pub v_dot: f64,
    pub w: f64,
    pub w_dot: f64,
}

impl Profile {
    /// The time the path takes.
    pub fn duration(&self) -> f64 {
        self.times[self.times.len() - 1]
    }

    /// The spline's tangent `(x', y')` at the first waypoint.
    pub fn start_tangent(&self) -> (f64, f64) {
        (self.segments[0].bx, self.segments[0].by)
    }

    /// The motion at `t`, searching intervals from `*start` (which it moves on): at rest
    /// from the end of the path on.
    pub fn motion(&self, t: f64, start: &mut usize) -> Motion {
        let last = self.ds.len();
        if t >= self.times[last] {
            *start = last;
            return Motion {
                v: 0.0,
                v_dot: 0.0,
                w: 0.0,
                w_dot: 0.0,
            };
        }
        let mut i = *start;
        while self.times[i + 1] <= t {
            i += 1;
        }
        *start = i;
        let delta = t - self.times[i];
        let a = self.accels[i];
        let v = self.speeds[i] + a * delta;
        let travelled = delta * (self.speeds[i] + v) / 2.0;
        let point = self.grid[i];
        let sigma = point.sigma + (self.sigma_end[i] - point.sigma) * (travelled / self.ds[i]);
        let g = self.segments[point.segment].geometry(sigma);
        Motion {
            v,
            v_dot: a,
            w: v * g.curvature,
            w_dot: a * g.curvature + v * v * g.curvature_rate,
        }
    }
}

/// Lays the profile out; a turn too sharp for the turn rate at the smallest speed is an
/// error naming the waypoint nearer to it.
pub fn profile(points: &[Waypoint], name: &str, limits: Limits) -> Result<Profile, PathError> {
    let Limits {
        speed,
        accel,
        turn_rate,
        ..
    } = limits;
    let segments = spline(points);
    let max_curvature = turn_rate / (MIN_SPEED_FRACTION * speed);
    let check = |k: usize, fraction: f64, curvature: f64| {
        if curvature.abs() <= max_curvature {
            return Ok(());
        }
        let nearer = if fraction < 0.5 {
            points[k]
        } else {
            points[k + 1]
        };
        let radius = if curvature.is_infinite() {
            "0".to_owned()
        } else {
            format_number(1.0 / curvature.abs())
        };
        Err(PathError(format!(
            "{name}: line {}: the path turns with radius {radius} m near this waypoint, tighter \
             than the {} m that --turn-rate allows at the smallest speed, {} × --speed",
            nearer.line,
            format_number(1.0 / max_curvature),
            format_number(MIN_SPEED_FRACTION)
        )))
    };
    let mut grid = Vec::new();
    let mut ds = Vec::new();
    let mut sigma_end = Vec::new();
    let mut waypoint_index = Vec::new();
    for (k, segment) in segments.iter().enumerate() {
        let pieces = ((segment.length / GRID_SPACING).ceil() as usize).max(1);
        waypoint_index.push(grid.len());
        for j in 0..pieces {
            let s0 = segment.length * j as f64 / pieces as f64;
            let s1 = segment.length * (j + 1) as f64 / pieces as f64;
            let mid = (s0 + s1) / 2.0;
            let (g0, gm, g1) = (
                segment.geometry(s0),
                segment.geometry(mid),
                segment.geometry(s1),
            );
            check(k, j as f64 / pieces as f64, g0.curvature)?;
            check(k, (j as f64 + 0.5) / pieces as f64, gm.curvature)?;
            grid.push(GridPoint {
                segment: k,
                sigma: s0,
                curvature: g0.curvature,
            });
            ds.push((s1 - s0) / 6.0 * (g0.speed + 4.0 * gm.speed + g1.speed));
            sigma_end.push(s1);
        }
    }
    let k_last = segments.len() - 1;
    let last = segments[k_last];
    let g_end = last.geometry(last.length);
    check(k_last, 1.0, g_end.curvature)?;
    grid.push(GridPoint {
        segment: k_last,
        sigma: last.length,
        curvature: g_end.curvature,
    });
    waypoint_index.push(grid.len() - 1);

    let n = grid.len();
    let limit = |p: &GridPoint| {
        if p.curvature.abs() * speed <= turn_rate {
            speed
        } else {
            turn_rate / p.curvature.abs()
        }
    };
    let mut v = vec![0.0; n];
    for i in 0..n - 1 {
        v[i + 1] = limit(&grid[i + 1]).min((v[i] * v[i] + 2.0 * accel * ds[i]).sqrt());
    }
    v[n - 1] = 0.0;
    for i in (0..n - 1).rev() {
        v[i] = v[i].min((v[i + 1] * v[i + 1] + 2.0 * accel * ds[i]).sqrt());
    }
    let mut times = vec![0.0; n];
    let mut accels = vec![0.0; n - 1];
    for i in 0..n - 1 {
        let dt = 2.0 * ds[i] / (v[i] + v[i + 1]);
        times[i + 1] = times[i] + dt;
        accels[i] = (v[i + 1] - v[i]) / dt;
    }
    Ok(Profile {
        segments,
        grid,
        ds,
        sigma_end,
        speeds: v,
        times,
        accels,
        waypoint_index,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn line(xs: &[f64]) -> Vec<Waypoint> {
        xs.iter()
            .enumerate()
            .map(|(i, &x)| Waypoint {
                x,
                y: 0.0,
                line: i + 1,
            })
            .collect()
    }

    #[test]
    fn a_straight_line_is_a_trapezoid_within_speed_and_acceleration() {
        let limits = Limits::with_speed(0.5);
        let p = profile(&line(&[0.0, 2.0, 4.0]), "w", limits).unwrap();
        // Accelerating 2.5 s over 0.625 m, cruising 2.75 m in 5.5 s, braking 2.5 s: 10.5 s
        // (the grid interval where the cruise starts has v² linear in s, a little slower).
        assert!((p.duration() - 10.5).abs() < 1e-4, "{}", p.duration());
        let (mut i, mut peak) = (0, 0.0_f64);
        for step in 0..1100 {
            let m = p.motion(step as f64 * 0.01, &mut i);
            assert!(m.v_dot.abs() <= limits.accel * (1.0 + 1e-9));
            assert_eq!((m.w, m.w_dot), (0.0, 0.0));
            peak = peak.max(m.v);
        }
        assert!((peak - 0.5).abs() < 1e-12);
        assert_eq!(p.motion(10.6, &mut i).v, 0.0);
    }

    #[test]
    fn a_turn_sharper_than_the_turn_rate_allows_names_its_waypoint() {
        let p = [(0.0, 0.0), (1.0, 0.0), (1.05, 0.05), (1.0, 0.1), (0.0, 0.1)];
        let points: Vec<Waypoint> = p
            .iter()
            .enumerate()
            .map(|(i, &(x, y))| Waypoint { x, y, line: i + 3 })
            .collect();
        let message = profile(&points, "w.txt", Limits::with_speed(0.5))
            .unwrap_err()
            .0;
        assert!(message.starts_with("w.txt: line "), "{message}");
        assert!(message.contains("tighter than the 0.1 m"), "{message}");
    }
}
