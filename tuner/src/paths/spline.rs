//! The C² cubic spline through the waypoints over cumulative chord length, with three-point
//! (Bessel) end slopes, and its curvature.

use super::Waypoint;

/// One piece on `σ ∈ [0, length]`: `x(σ) = x_k + bx·σ + cx·σ² + dx·σ³`, likewise y.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// The chord length, the piece's span of σ.
    pub length: f64,
    pub bx: f64,
    pub cx: f64,
    pub dx: f64,
    pub by: f64,
    pub cy: f64,
    pub dy: f64,
}

/// |r'|, κ and dκ/ds at one point.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Geometry {
    /// |r'(σ)|, the arc length per unit of σ.
    pub speed: f64,
    /// κ (1/m), positive turning towards +θ.
    pub curvature: f64,
    /// dκ/ds (1/m²).
    pub curvature_rate: f64,
}

impl Segment {
    /// `(x', y', x'', y'', x''', y''')` at `σ = s`.
    fn derivatives(&self, s: f64) -> [f64; 6] {
        [
            self.bx + s * (2.0 * self.cx + s * (3.0 * self.dx)),
            self.by + s * (2.0 * self.cy + s * (3.0 * self.dy)),
            2.0 * self.cx + s * (6.0 * self.dx),
            2.0 * self.cy + s * (6.0 * self.dy),
            6.0 * self.dx,
            6.0 * self.dy,
        ]
    }

    /// |r'|, κ and dκ/ds at `σ = s`; κ is infinite where r' vanishes.
    pub fn geometry(&self, s: f64) -> Geometry {
        let [x1, y1, x2, y2, x3, y3] = self.derivatives(s);
        let q = x1 * x1 + y1 * y1;
        let speed = q.sqrt();
        if q == 0.0 {
            return Geometry {
                speed: 0.0,
                curvature: f64::INFINITY,
                curvature_rate: 0.0,
            };
        }
        let cross = x1 * y2 - y1 * x2;
        let curvature = cross / (q * speed);
        let rate = ((x1 * y3 - y1 * x3) * q - 3.0 * cross * (x1 * x2 + y1 * y2)) / (q * q * speed);
        Geometry {
            speed,
            curvature,
            curvature_rate: rate / speed,
        }
    }
}

/// The spline's pieces, one per pair of consecutive waypoints.
pub fn spline(points: &[Waypoint]) -> Vec<Segment> {
    let lengths: Vec<f64> = points
        .windows(2)
        .map(|pair| {
            let (ex, ey) = (pair[1].x - pair[0].x, pair[1].y - pair[0].y);
            (ex * ex + ey * ey).sqrt()
        })
        .collect();
    let xs: Vec<f64> = points.iter().map(|p| p.x).collect();
    let ys: Vec<f64> = points.iter().map(|p| p.y).collect();
    let (cx, cy) = (coefficients(&xs, &lengths), coefficients(&ys, &lengths));
    lengths
        .iter()
        .zip(cx.iter().zip(&cy))
        .map(|(&length, (&(bx, cx, dx), &(by, cy, dy)))| Segment {
            length,
            bx,
            cx,
            dx,
            by,
            cy,
            dy,
        })
        .collect()
}

/// Each piece's `(b, c, d)` for one coordinate.
fn coefficients(values: &[f64], lengths: &[f64]) -> Vec<(f64, f64, f64)> {
    let m = second_derivatives(values, lengths);
    lengths
        .iter()
        .enumerate()
        .map(|(k, &h)| {
            let slope = (values[k + 1] - values[k]) / h - h * (2.0 * m[k] + m[k + 1]) / 6.0;
            (slope, m[k] / 2.0, (m[k + 1] - m[k]) / (6.0 * h))
        })
        .collect()
}

/// The slopes at both ends: the three-point (Bessel) slope, or the secant for two points.
fn end_slopes(secants: &[f64], lengths: &[f64]) -> (f64, f64) {
    let n = secants.len();
    if n == 1 {
        return (secants[0], secants[0]);
    }
    let bessel = |h0: f64, h1: f64, m0: f64, m1: f64| ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    (
        bessel(lengths[0], lengths[1], secants[0], secants[1]),
        bessel(
            lengths[n - 1],
            lengths[n - 2],
            secants[n - 1],
            secants[n - 2],
        ),
    )
}

/// The clamped spline's second derivatives `M_k` at the waypoints (the Thomas algorithm).
fn second_derivatives(values: &[f64], lengths: &[f64]) -> Vec<f64> {
    let n = values.len();
    let secants: Vec<f64> = (0..n - 1)
        .map(|k| (values[k + 1] - values[k]) / lengths[k])
        .collect();
    let (start, end) = end_slopes(&secants, lengths);
    let (mut lower, mut diag, mut upper, mut rhs) =
        (vec![0.0; n], vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    diag[0] = 2.0 * lengths[0];
    upper[0] = lengths[0];
    rhs[0] = 6.0 * (secants[0] - start);
    for k in 1..n - 1 {
        lower[k] = lengths[k - 1];
        diag[k] = 2.0 * (lengths[k - 1] + lengths[k]);
        upper[k] = lengths[k];
        rhs[k] = 6.0 * (secants[k] - secants[k - 1]);
    }
    lower[n - 1] = lengths[n - 2];
    diag[n - 1] = 2.0 * lengths[n - 2];
    rhs[n - 1] = 6.0 * (end - secants[n - 2]);
    let (mut c, mut d) = (vec![0.0; n], vec![0.0; n]);
    c[0] = upper[0] / diag[0];
    d[0] = rhs[0] / diag[0];
    for k in 1..n {
        let m = diag[k] - lower[k] * c[k - 1];
        c[k] = upper[k] / m;
        d[k] = (rhs[k] - lower[k] * d[k - 1]) / m;
    }
    let mut second = vec![0.0; n];
    second[n - 1] = d[n - 1];
    for k in (0..n - 1).rev() {
        second[k] = d[k] - c[k] * second[k + 1];
    }
    second
}

#[cfg(test)]
mod tests {
    use super::*;

    fn points(xy: &[(f64, f64)]) -> Vec<Waypoint> {
        xy.iter()
            .enumerate()
            .map(|(i, &(x, y))| Waypoint { x, y, line: i + 1 })
            .collect()
    }

    fn position(segment: &Segment, start: &Waypoint, s: f64) -> (f64, f64) {
        (
            start.x + s * (segment.bx + s * (segment.cx + s * segment.dx)),
            start.y + s * (segment.by + s * (segment.cy + s * segment.dy)),
        )
    }

    #[test]
    fn the_spline_passes_every_waypoint_with_continuous_slope_and_curvature() {
        let p = points(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.5), (2.5, 1.5), (2.0, 3.0)]);
        let segments = spline(&p);
        for k in 0..segments.len() {
            let (x, y) = position(&segments[k], &p[k], segments[k].length);
            assert!((x - p[k + 1].x).abs() < 1e-12 && (y - p[k + 1].y).abs() < 1e-12);
        }
        for k in 1..segments.len() {
            let left = segments[k - 1].derivatives(segments[k - 1].length);
            let right = segments[k].derivatives(0.0);
            for i in 0..4 {
                assert!((left[i] - right[i]).abs() < 1e-12, "{k} {i}");
            }
        }
    }

    #[test]
    fn collinear_starts_give_the_chord_heading_and_a_circle_its_curvature() {
        let p = points(&[(0.0, 0.0), (1.0, 0.0), (2.0, 0.0), (3.0, 1.0)]);
        let first = spline(&p)[0];
        assert_eq!((first.bx, first.by), (1.0, 0.0));
        // Thirteen points 15° apart on the unit circle: κ and |r'| within 1 % of 1 halfway.
        let circle: Vec<(f64, f64)> = (0..=12)
            .map(|i| {
                let a = i as f64 * std::f64::consts::PI / 12.0;
                (a.sin(), 1.0 - a.cos())
            })
            .collect();
        let segments = spline(&points(&circle));
        let g = segments[6].geometry(0.0);
        assert!((g.curvature - 1.0).abs() < 1e-2, "{g:?}");
        assert!((g.speed - 1.0).abs() < 1e-2, "{g:?}");
    }
}
