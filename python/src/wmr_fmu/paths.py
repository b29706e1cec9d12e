"""Reference tables from waypoints: the Python twin of `wmr-tuner reference`.

docs/PATHS.md defines every step (formulas, order of operations, constants, number format);
this module and tuner/src/paths/ implement that page, and both write the same bytes (the
shared vectors under tuner/paths/ check it). Only + − × ÷ and sqrt enter the table, which
IEEE 754 rounds correctly in both languages; sin and cos appear only in the Euler check.
"""

from __future__ import annotations

import itertools
import math
import re
from dataclasses import dataclass
from pathlib import Path

#: Spacing of the arc-length grid along the spline parameter (m).
GRID_SPACING = 0.01
#: Time between table rows (s).
SAMPLE_INTERVAL = 0.05
#: The slowest cruising speed a turn may demand, as a fraction of --speed.
MIN_SPEED_FRACTION = 0.1
#: Defaults of --accel (m/s²), --turn-rate (rad/s) and --step-size (s).
DEFAULT_ACCEL = 0.2
DEFAULT_TURN_RATE = 0.5
DEFAULT_STEP_SIZE = 0.01
#: The FMU's limit on table rows.
MAX_ROWS = 1_000_000

_NUMBER = re.compile(r"[+-]?(?:[0-9]+\.?[0-9]*|\.[0-9]+)(?:[eE][+-]?[0-9]+)?")
_NON_FINITE = {"inf", "infinity", "nan"}


class PathError(ValueError):
    """A bad waypoint file or option: one line naming the file, the line and the rule."""


@dataclass(frozen=True)
class Waypoint:
    x: float
    y: float
    line: int


def format_number(value: float) -> str:
    """Nine decimals, trailing zeros and a trailing point dropped, never `-0`."""
    text = f"{value:.9f}"
    if "." in text:
        text = text.rstrip("0").rstrip(".")
    return "0" if text in ("-0", "") else text


def parse_number(token: str) -> float | None:
    """The number a token spells, or None; the same grammar as the Rust twin."""
    if _NUMBER.fullmatch(token) is None:
        return None
    return float(token)


def read_waypoints(path: Path) -> list[Waypoint]:
    """The `x y` rows of a waypoint file (`#` comments, blank lines, spaces, tabs or commas)."""
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise PathError(f"{path}: cannot read the waypoint file ({exc})") from None
    return parse_waypoints(text, str(path))


def parse_waypoints(text: str, name: str) -> list[Waypoint]:
    points: list[Waypoint] = []
    # Lines end at "\n" (a "\r" before it dropped), as Rust's str::lines splits them.
    for number, raw in enumerate(text.split("\n"), start=1):
        body = raw.removesuffix("\r").split("#", 1)[0].strip()
        if not body:
            continue
        tokens = [t for t in re.split(r"[ \t,]+", body) if t]
        if len(tokens) != 2:
            raise PathError(f"{name}: line {number}: expected 2 numbers (x y), found {len(tokens)}")
        values = []
        for token in tokens:
            value = parse_number(token)
            if value is None:
                rule = (
                    "is not a finite number"
                    if token.lstrip("+-").lower() in _NON_FINITE
                    else "is not a number"
                )
                raise PathError(f"{name}: line {number}: `{token}` {rule}")
            if not math.isfinite(value):
                raise PathError(f"{name}: line {number}: `{token}` is not a finite number")
            values.append(value)
        points.append(Waypoint(values[0], values[1], number))
    if len(points) < 2:
        raise PathError(f"{name}: {len(points)} waypoint(s): a path needs at least two")
    for before, point in itertools.pairwise(points):
        if before.x == point.x and before.y == point.y:
            raise PathError(
                f"{name}: line {point.line}: the same waypoint as line {before.line}: two equal"
                " waypoints in a row make no path"
            )
    for a, b, c in zip(points, points[1:], points[2:]):
        ux, uy = b.x - a.x, b.y - a.y
        wx, wy = c.x - b.x, c.y - b.y
        if ux * wy - uy * wx == 0.0 and ux * wx + uy * wy < 0.0:
            raise PathError(
                f"{name}: line {b.line}: the path reverses at this waypoint (a cusp), which no"
                " speed above 0 can drive"
            )
    return points


def check_option(flag: str, value: float) -> None:
    """A finite number above 0, or a one-line error naming the flag."""
    if not (math.isfinite(value) and value > 0.0):
        shown = format_number(value) if math.isfinite(value) else repr(value)
        raise PathError(f"{flag} {shown}: must be a finite number above 0")


@dataclass(frozen=True)
class Segment:
    """One spline piece on σ ∈ [0, length]: x(σ) = x0 + bx·σ + cx·σ² + dx·σ³, likewise y."""

    length: float
    bx: float
    cx: float
    dx: float
    by: float
    cy: float
    dy: float

    def derivatives(self, s: float) -> tuple[float, float, float, float, float, float]:
        """(x', y', x'', y'', x''', y''') at σ = s."""
        x1 = self.bx + s * (2.0 * self.cx + s * (3.0 * self.dx))
        y1 = self.by + s * (2.0 * self.cy + s * (3.0 * self.dy))
        x2 = 2.0 * self.cx + s * (6.0 * self.dx)
        y2 = 2.0 * self.cy + s * (6.0 * self.dy)
        return x1, y1, x2, y2, 6.0 * self.dx, 6.0 * self.dy


def _end_slopes(secants: list[float], lengths: list[float]) -> tuple[float, float]:
    """The slopes at both ends: the three-point (Bessel) slope, or the secant for two points."""
    if len(secants) == 1:
        return secants[0], secants[0]
    h0, h1, m0, m1 = lengths[0], lengths[1], secants[0], secants[1]
    start = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    h0, h1, m0, m1 = lengths[-1], lengths[-2], secants[-1], secants[-2]
    end = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1)
    return start, end


def _second_derivatives(values: list[float], lengths: list[float]) -> list[float]:
    """The clamped spline's second derivatives M_k, end slopes from `_end_slopes`."""
    n = len(values)
    secants = [(values[k + 1] - values[k]) / lengths[k] for k in range(n - 1)]
    lower = [0.0] * n
    diag = [0.0] * n
    upper = [0.0] * n
    rhs = [0.0] * n
    start, end = _end_slopes(secants, lengths)
    diag[0] = 2.0 * lengths[0]
    upper[0] = lengths[0]
    rhs[0] = 6.0 * (secants[0] - start)
    for k in range(1, n - 1):
        lower[k] = lengths[k - 1]
        diag[k] = 2.0 * (lengths[k - 1] + lengths[k])
        upper[k] = lengths[k]
        rhs[k] = 6.0 * (secants[k] - secants[k - 1])
    lower[n - 1] = lengths[n - 2]
    diag[n - 1] = 2.0 * lengths[n - 2]
    rhs[n - 1] = 6.0 * (end - secants[n - 2])
    # Thomas algorithm: forward elimination, then back substitution.
    c = [0.0] * n
    d = [0.0] * n
    c[0] = upper[0] / diag[0]
    d[0] = rhs[0] / diag[0]
    for k in range(1, n):
        m = diag[k] - lower[k] * c[k - 1]
        c[k] = upper[k] / m
        d[k] = (rhs[k] - lower[k] * d[k - 1]) / m
    second = [0.0] * n
    second[n - 1] = d[n - 1]
    for k in range(n - 2, -1, -1):
        second[k] = d[k] - c[k] * second[k + 1]
    return second


def spline(points: list[Waypoint]) -> list[Segment]:
    """The C² cubic spline through the waypoints over cumulative chord length."""
    lengths = []
    for a, b in itertools.pairwise(points):
        ex, ey = b.x - a.x, b.y - a.y
        lengths.append(math.sqrt(ex * ex + ey * ey))
    segments = []
    coefficients = []
    for values in ([p.x for p in points], [p.y for p in points]):
        m = _second_derivatives(values, lengths)
        rows = []
        for k, h in enumerate(lengths):
            slope = (values[k + 1] - values[k]) / h - h * (2.0 * m[k] + m[k + 1]) / 6.0
            rows.append((slope, m[k] / 2.0, (m[k + 1] - m[k]) / (6.0 * h)))
        coefficients.append(rows)
    for k, h in enumerate(lengths):
        (bx, cx, dx), (by, cy, dy) = coefficients[0][k], coefficients[1][k]
        segments.append(Segment(h, bx, cx, dx, by, cy, dy))
    return segments


@dataclass(frozen=True)
class Geometry:
    speed: float  # |r'|
    curvature: float  # κ
    curvature_rate: float  # dκ/ds


def geometry(segment: Segment, s: float) -> Geometry:
    x1, y1, x2, y2, x3, y3 = segment.derivatives(s)
    q = x1 * x1 + y1 * y1
    speed = math.sqrt(q)
    cross = x1 * y2 - y1 * x2
    if q == 0.0:
        return Geometry(0.0, math.inf, 0.0)
    curvature = cross / (q * speed)
    rate = ((x1 * y3 - y1 * x3) * q - 3.0 * cross * (x1 * x2 + y1 * y2)) / (q * q * speed)
    return Geometry(speed, curvature, rate / speed)


@dataclass(frozen=True)
class GridPoint:
    segment: int
    sigma: float
    curvature: float


@dataclass
class Profile:
    """The grid, its speeds and times: constant acceleration between grid points."""

    segments: list[Segment]
    grid: list[GridPoint]
    ds: list[float]  # arc length of interval i
    sigma_end: list[float]  # σ at the end of interval i (on interval i's segment)
    speeds: list[float]
    times: list[float]
    accels: list[float]
    waypoint_index: list[int]  # grid index of each waypoint

    @property
    def duration(self) -> float:
        return self.times[-1]

    def motion(self, t: float, start: int) -> tuple[float, float, float, float, int]:
        """(v, v̇, ω, ω̇) at time t, searching intervals from `start`; the interval found."""
        last = len(self.ds)
        if t >= self.times[last]:
            return 0.0, 0.0, 0.0, 0.0, last
        i = start
        while self.times[i + 1] <= t:
            i += 1
        delta = t - self.times[i]
        a = self.accels[i]
        v = self.speeds[i] + a * delta
        travelled = delta * (self.speeds[i] + v) / 2.0
        point = self.grid[i]
        sigma = point.sigma + (self.sigma_end[i] - point.sigma) * (travelled / self.ds[i])
        g = geometry(self.segments[point.segment], sigma)
        w = v * g.curvature
        w_dot = a * g.curvature + v * v * g.curvature_rate
        return v, a, w, w_dot, i


def profile(
    points: list[Waypoint], name: str, speed: float, accel: float, turn_rate: float
) -> Profile:
    segments = spline(points)
    grid: list[GridPoint] = []
    ds: list[float] = []
    sigma_end: list[float] = []
    waypoint_index: list[int] = []
    max_curvature = turn_rate / (MIN_SPEED_FRACTION * speed)

    def check(k: int, fraction: float, curvature: float) -> None:
        if not abs(curvature) <= max_curvature:
            nearer = points[k] if fraction < 0.5 else points[k + 1]
            radius = "0" if math.isinf(curvature) else format_number(1.0 / abs(curvature))
            raise PathError(
                f"{name}: line {nearer.line}: the path turns with radius {radius} m near this"
                f" waypoint, tighter than the {format_number(1.0 / max_curvature)} m that"
                f" --turn-rate allows at the smallest speed, {format_number(MIN_SPEED_FRACTION)}"
                " × --speed"
            )

    for k, segment in enumerate(segments):
        pieces = max(1, math.ceil(segment.length / GRID_SPACING))
        waypoint_index.append(len(grid))
        for j in range(pieces):
            s0 = segment.length * j / pieces
            s1 = segment.length * (j + 1) / pieces
            mid = (s0 + s1) / 2.0
            g0, gm, g1 = geometry(segment, s0), geometry(segment, mid), geometry(segment, s1)
            check(k, j / pieces, g0.curvature)
            check(k, (j + 0.5) / pieces, gm.curvature)
            grid.append(GridPoint(k, s0, g0.curvature))
            length = (s1 - s0) / 6.0 * (g0.speed + 4.0 * gm.speed + g1.speed)
            ds.append(length)
            sigma_end.append(s1)
    last = segments[-1]
    g_end = geometry(last, last.length)
    check(len(segments) - 1, 1.0, g_end.curvature)
    grid.append(GridPoint(len(segments) - 1, last.length, g_end.curvature))
    waypoint_index.append(len(grid) - 1)

    limits = [
        speed if abs(p.curvature) * speed <= turn_rate else turn_rate / abs(p.curvature)
        for p in grid
    ]
    n = len(grid)
    v = [0.0] * n
    for i in range(n - 1):
        v[i + 1] = min(limits[i + 1], math.sqrt(v[i] * v[i] + 2.0 * accel * ds[i]))
    v[n - 1] = 0.0
    for i in range(n - 2, -1, -1):
        v[i] = min(v[i], math.sqrt(v[i + 1] * v[i + 1] + 2.0 * accel * ds[i]))
    times = [0.0] * n
    accels = [0.0] * (n - 1)
    for i in range(n - 1):
        dt = 2.0 * ds[i] / (v[i] + v[i + 1])
        times[i + 1] = times[i] + dt
        accels[i] = (v[i + 1] - v[i]) / dt
    return Profile(segments, grid, ds, sigma_end, v, times, accels, waypoint_index)


@dataclass
class Reference:
    """What `reference` writes and prints."""

    csv: str
    toml: str
    start: tuple[float, float, float]  # xd0, yd0, thetad0 as written
    waypoint_times: list[float]
    rows: list[tuple[float, float, float, float, float]]  # as written (parsed back)


def check_options(speed: float, accel: float, turn_rate: float, step_size: float) -> None:
    """Each option's rule, in the order the Rust twin checks them."""
    for flag, value in (
        ("--speed", speed),
        ("--accel", accel),
        ("--turn-rate", turn_rate),
        ("--step-size", step_size),
    ):
        check_option(flag, value)


def build(
    points: list[Waypoint],
    name: str,
    table_name: str,
    speed: float,
    accel: float = DEFAULT_ACCEL,
    turn_rate: float = DEFAULT_TURN_RATE,
    step_size: float = DEFAULT_STEP_SIZE,
) -> Reference:
    check_options(speed, accel, turn_rate, step_size)
    p = profile(points, name, speed, accel, turn_rate)
    count = math.ceil(p.duration / SAMPLE_INTERVAL) + 1
    if count > MAX_ROWS:
        raise PathError(
            f"{name}: the path takes {format_number(p.duration)} s, more than the"
            f" {MAX_ROWS} rows of {format_number(SAMPLE_INTERVAL)} s the FMU reads"
        )
    half = step_size / 2.0
    lines = ["t,vd,wd,vd_dot,wd_dot"]
    rows = []
    iv = iw = 0
    for j in range(count):
        t = j * SAMPLE_INTERVAL
        v, v_dot, _, _, iv = p.motion(t + half, iv)
        _, _, w, w_dot, iw = p.motion(t + step_size, iw)
        texts = [format_number(value) for value in (t, v, w, v_dot, w_dot)]
        lines.append(",".join(texts))
        rows.append(tuple(float(text) for text in texts))
    first = p.segments[0]
    heading = math.atan2(-first.bx, first.by)
    pose_texts = [format_number(points[0].x), format_number(points[0].y), format_number(heading)]
    quoted = table_name.replace("\\", "\\\\").replace('"', '\\"')
    toml = (
        "# The start pose of the reference in " + table_name + " (docs/PATHS.md).\n"
        "[reference]\n"
        f'table = "{quoted}"\n'
        f"xd0 = {pose_texts[0]}\n"
        f"yd0 = {pose_texts[1]}\n"
        f"thetad0 = {pose_texts[2]}\n"
    )
    return Reference(
        csv="\n".join(lines) + "\n",
        toml=toml,
        start=(float(pose_texts[0]), float(pose_texts[1]), float(pose_texts[2])),
        waypoint_times=[p.times[i] for i in p.waypoint_index],
        rows=rows,
    )


def hermite(
    rows: list[tuple[float, float, float, float, float]], t: float, start: int
) -> tuple[float, float, int]:
    """(vd, ωd) at t from the table's cubic Hermite pieces, searching from row `start`: the
    row at or before t (the first and last pieces extrapolate); the row found."""
    i = start
    last = len(rows) - 1
    while i < last - 1 and rows[i + 1][0] <= t:
        i += 1
    t0, v0, w0, dv0, dw0 = rows[i]
    t1, v1, w1, dv1, dw1 = rows[i + 1]
    h, x = t1 - t0, t - t0
    return _cubic(h, x, v0, dv0, v1, dv1), _cubic(h, x, w0, dw0, w1, dw1), i


def _cubic(h: float, x: float, y0: float, d0: float, y1: float, d1: float) -> float:
    """The cubic through (y0, d0), (y1, d1) over h at x, in docs/MODEL.md's coefficients and
    Horner order (SciPy's CubicHermiteSpline), as the FMU evaluates it."""
    slope = (y1 - y0) / h
    t = (d0 + d1 - 2.0 * slope) / h
    c0 = t / h
    c1 = (slope - d0) / h - t
    return ((c0 * x + c1) * x + d0) * x + y0


def euler_poses(reference: Reference, step_size: float) -> list[tuple[float, float, float]]:
    """The reference pose as the FMU integrates it: one explicit Euler step per step_size
    from the table's Hermite vd, ωd at t_k = k·step_size, over the table's span."""
    rows = reference.rows
    end = rows[-1][0]
    steps = math.floor(end / step_size + 1e-6)
    x, y, theta = reference.start
    poses = [(x, y, theta)]
    row = 0
    for k in range(steps):
        v, w, row = hermite(rows, k * step_size, row)
        x, y, theta = (
            x + step_size * (-v * math.sin(theta)),
            y + step_size * (v * math.cos(theta)),
            theta + step_size * w,
        )
        poses.append((x, y, theta))
    return poses


def waypoint_distances(
    points: list[Waypoint],
    waypoint_times: list[float],
    xs: list[float],
    ys: list[float],
    step_size: float,
) -> list[float]:
    """For each waypoint, the distance to the nearest point of the polyline through the
    poses at t_k = k·step_size, over the steps between the neighbouring waypoints' times."""
    distances = []
    last = len(xs) - 1
    for i, point in enumerate(points):
        lo = waypoint_times[i - 1] if i > 0 else 0.0
        hi = waypoint_times[i + 1] if i + 1 < len(points) else math.inf
        first = max(0, min(last - 1, math.floor(lo / step_size)))
        best = math.inf
        k = first
        while k < last and k * step_size <= hi:
            ax, ay = xs[k], ys[k]
            ex, ey = xs[k + 1] - ax, ys[k + 1] - ay
            wx, wy = point.x - ax, point.y - ay
            length2 = ex * ex + ey * ey
            lam = 0.0 if length2 == 0.0 else max(0.0, min(1.0, (wx * ex + wy * ey) / length2))
            dx, dy = wx - lam * ex, wy - lam * ey
            best = min(best, math.sqrt(dx * dx + dy * dy))
            k += 1
        distances.append(best)
    return distances


def report_lines(points: list[Waypoint], reference: Reference, distances: list[float]) -> list[str]:
    """What the command prints: the start pose, then each waypoint's distance and the max."""
    x0, y0, theta0 = reference.start
    lines = [
        f"xd0 = {format_number(x0)}",
        f"yd0 = {format_number(y0)}",
        f"thetad0 = {format_number(theta0)}",
    ]
    for point, t, d in zip(points, reference.waypoint_times, distances):
        lines.append(
            f"waypoint line {point.line} ({format_number(point.x)}, {format_number(point.y)})"
            f" at t = {t:.3f} s: passed at {d * 1000.0:.6f} mm"
        )
    lines.append(f"max distance: {max(distances) * 1000.0:.6f} mm")
    return lines


def snippet_path(out: Path) -> Path:
    return out.with_suffix(".toml")


def run(
    waypoints: Path,
    out: Path,
    speed: float,
    accel: float = DEFAULT_ACCEL,
    turn_rate: float = DEFAULT_TURN_RATE,
    step_size: float = DEFAULT_STEP_SIZE,
) -> list[str]:
    """The `reference` command: writes TABLE.csv and TABLE.toml, returns the lines to print."""
    snippet = snippet_path(out)
    if snippet == out:
        raise PathError(f"{out}: --out must not end in .toml (the snippet goes there)")
    check_options(speed, accel, turn_rate, step_size)
    points = read_waypoints(waypoints)
    reference = build(points, str(waypoints), out.name, speed, accel, turn_rate, step_size)
    poses = euler_poses(reference, step_size)
    distances = waypoint_distances(
        points,
        reference.waypoint_times,
        [p[0] for p in poses],
        [p[1] for p in poses],
        step_size,
    )
    try:
        out.write_text(reference.csv, encoding="utf-8", newline="\n")
        snippet.write_text(reference.toml, encoding="utf-8", newline="\n")
    except OSError as exc:
        raise PathError(f"{out}: cannot write the table ({exc})") from None
    return report_lines(points, reference, distances)
