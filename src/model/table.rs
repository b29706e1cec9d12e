//! A tabulated reference (MODEL.md §2, docs/MODEL.md "Tabulated references"): the text of
//! `reference.table` parsed once into knots with slopes (the given ones, or PCHIP's as SciPy's
//! `PchipInterpolator` computes them), and evaluated between knots as SciPy's
//! `CubicHermiteSpline` does, through a segment cursor so a run's lookups are O(1) amortised
//! and never allocate.
#![forbid(unsafe_code)]

use serde::{Deserialize, Serialize};

use super::reference::ReferenceVelocity;

/// The longest text `reference.table` may hold (64 MiB), refused when it is set.
pub const MAX_TABLE_BYTES: usize = 64 << 20;

/// The most rows a table may have.
pub const MAX_TABLE_ROWS: usize = 1_000_000;

/// One sample with the slopes of both signals there.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Knot {
    /// Time t_i (s).
    pub t: f64,
    /// vd at t_i (m/s).
    pub vd: f64,
    /// ωd at t_i (rad/s).
    pub wd: f64,
    /// The slope of vd at t_i (m/s²).
    pub vd_dot: f64,
    /// The slope of ωd at t_i (rad/s²).
    pub wd_dot: f64,
}

/// The parsed table: at least two knots, times strictly increasing, every number finite.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ReferenceTable {
    knots: Vec<Knot>,
    /// Whether the text gave the slopes (5 columns) or PCHIP made them (3 columns).
    given_slopes: bool,
}

/// Why a text is not a reference table: the line (1-based, counting headers, comments and
/// blank lines) and the rule, or a rule of the whole table (`line` = None).
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct TableError {
    /// The line of the text at fault, if one is.
    pub line: Option<usize>,
    /// The rule it breaks, as a phrase.
    pub rule: String,
}

impl std::fmt::Display for TableError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self.line {
            Some(line) => write!(f, "reference.table line {line}: {}", self.rule),
            None => write!(f, "reference.table {}", self.rule),
        }
    }
}

impl std::error::Error for TableError {}

fn at_line(line: usize, rule: impl Into<String>) -> TableError {
    TableError {
        line: Some(line),
        rule: rule.into(),
    }
}

/// The fields of a line without its comment, split on spaces, commas and tabs.
fn fields(line: &str) -> impl Iterator<Item = &str> {
    let content = line.split('#').next().unwrap_or("");
    content
        .split(|c: char| c == ',' || c.is_whitespace())
        .filter(|f| !f.is_empty())
}

impl ReferenceTable {
    /// Parses `text`: one row per line, `t vd wd` or `t vd wd vd_dot wd_dot`, numbers
    /// separated by spaces, commas or tabs; `#` starts a comment; the first line with fields
    /// is a header when its first field is not a number. Every row has the first row's
    /// column count.
    pub fn parse(text: &str) -> Result<Self, TableError> {
        if text.len() > MAX_TABLE_BYTES {
            return Err(TableError {
                line: None,
                rule: format!(
                    "is {} bytes, more than the {MAX_TABLE_BYTES} (64 MiB) it may hold",
                    text.len()
                ),
            });
        }
        let mut knots: Vec<Knot> = Vec::new();
        let mut columns: Option<(usize, usize)> = None; // (count, line of the first row)
        let mut seen_content = false;
        for (index, line) in text.lines().enumerate() {
            let number = index + 1;
            let mut row = [0.0; 5];
            let mut count = 0;
            let mut first = true;
            for field in fields(line) {
                let value = field.parse::<f64>();
                if first && !seen_content && value.is_err() {
                    // A header: the first line with fields, not starting with a number.
                    count = usize::MAX;
                    break;
                }
                first = false;
                let value =
                    value.map_err(|_| at_line(number, format!("'{field}' is not a number")))?;
                if !value.is_finite() {
                    return Err(at_line(number, format!("{field} is not a finite number")));
                }
                if count < row.len() {
                    row[count] = value;
                }
                count += 1;
            }
            if first && count == 0 {
                continue; // blank or comment only
            }
            seen_content = true;
            if count == usize::MAX {
                continue;
            }
            let (expected, first_line) = *columns.get_or_insert((count, number));
            if count != 3 && count != 5 {
                return Err(at_line(
                    number,
                    format!(
                        "{count} columns; a row is t vd wd (3 columns) or t vd wd vd_dot wd_dot (5)"
                    ),
                ));
            }
            if count != expected {
                return Err(at_line(
                    number,
                    format!(
                        "{count} columns, but the first row (line {first_line}) has {expected}"
                    ),
                ));
            }
            if let Some(previous) = knots.last() {
                if row[0] <= previous.t {
                    return Err(at_line(
                        number,
                        format!(
                            "times must increase strictly, but t = {} follows t = {}",
                            row[0], previous.t
                        ),
                    ));
                }
            }
            if knots.len() == MAX_TABLE_ROWS {
                return Err(at_line(
                    number,
                    format!("more than {MAX_TABLE_ROWS} rows, the most a table may have"),
                ));
            }
            knots.push(Knot {
                t: row[0],
                vd: row[1],
                wd: row[2],
                vd_dot: row[3],
                wd_dot: row[4],
            });
        }
        if knots.len() < 2 {
            return Err(TableError {
                line: None,
                rule: format!(
                    "has {} row{}; it needs at least two",
                    knots.len(),
                    if knots.len() == 1 { "" } else { "s" }
                ),
            });
        }
        let given_slopes = columns.is_some_and(|(count, _)| count == 5);
        if !given_slopes {
            let vd = pchip_slopes(&knots, |k| k.vd);
            let wd = pchip_slopes(&knots, |k| k.wd);
            for ((knot, vd_dot), wd_dot) in knots.iter_mut().zip(vd).zip(wd) {
                (knot.vd_dot, knot.wd_dot) = (vd_dot, wd_dot);
            }
        }
        // A finite table can still overflow its secants (1e308 apart over 1e-300 s).
        for (i, k) in knots.iter().enumerate() {
            if !(k.vd_dot.is_finite() && k.wd_dot.is_finite()) {
                return Err(TableError {
                    line: None,
                    rule: format!(
                        "row {} (t = {}) has a slope that is not finite (the samples change too \
                         fast for their spacing)",
                        i + 1,
                        k.t
                    ),
                });
            }
        }
        Ok(Self {
            knots,
            given_slopes,
        })
    }

    /// The knots with their slopes.
    pub fn knots(&self) -> &[Knot] {
        &self.knots
    }

    /// Whether the slopes came from the text (rather than PCHIP).
    pub fn given_slopes(&self) -> bool {
        self.given_slopes
    }

    /// The first sample's time.
    pub fn start(&self) -> f64 {
        self.knots[0].t
    }

    /// The last sample's time.
    pub fn end(&self) -> f64 {
        self.knots[self.knots.len() - 1].t
    }

    /// The segment that holds `t`, as SciPy's `PPoly` picks it (the last knot at or before
    /// `t`, clamped to the first and last segments, which extrapolate), moved from
    /// `cursor`: O(1) for the small steps of a run.
    #[inline]
    pub fn segment(&self, t: f64, cursor: usize) -> usize {
        let last = self.knots.len() - 2;
        let mut i = cursor.min(last);
        while i < last && t >= self.knots[i + 1].t {
            i += 1;
        }
        while i > 0 && t < self.knots[i].t {
            i -= 1;
        }
        i
    }

    /// vd, ωd and their derivatives at `t`; `cursor` is the segment of the last lookup,
    /// updated to this one's.
    #[inline]
    pub fn at(&self, t: f64, cursor: &mut usize) -> ReferenceVelocity {
        let i = self.segment(t, *cursor);
        *cursor = i;
        let (a, b) = (&self.knots[i], &self.knots[i + 1]);
        let h = b.t - a.t;
        let x = t - a.t;
        let (vd, vd_dot) = hermite(h, x, (a.vd, a.vd_dot), (b.vd, b.vd_dot));
        let (wd, wd_dot) = hermite(h, x, (a.wd, a.wd_dot), (b.wd, b.wd_dot));
        ReferenceVelocity {
            vd,
            wd,
            vd_dot,
            wd_dot,
        }
    }
}

/// The cubic Hermite on a segment of length `h` through `(y0, d0)` and `(y1, d1)`, and its
/// derivative, at `x` from the segment's start, with SciPy's `CubicHermiteSpline`
/// coefficients and Horner evaluation (docs/MODEL.md gives the order).
#[inline(always)]
fn hermite(h: f64, x: f64, (y0, d0): (f64, f64), (y1, d1): (f64, f64)) -> (f64, f64) {
    let slope = (y1 - y0) / h;
    let t = (d0 + d1 - 2.0 * slope) / h;
    let c0 = t / h;
    let c1 = (slope - d0) / h - t;
    let c2 = d0;
    let c3 = y0;
    let value = ((c0 * x + c1) * x + c2) * x + c3;
    let derivative = (3.0 * c0 * x + 2.0 * c1) * x + c2;
    (value, derivative)
}

/// PCHIP's slopes of one signal (`value` of each knot), as SciPy's
/// `PchipInterpolator._find_derivatives` computes them, operation for operation.
fn pchip_slopes(knots: &[Knot], value: impl Fn(&Knot) -> f64) -> Vec<f64> {
    let n = knots.len();
    let h = |k: usize| knots[k + 1].t - knots[k].t;
    let m = |k: usize| (value(&knots[k + 1]) - value(&knots[k])) / h(k);
    if n == 2 {
        return vec![m(0), m(0)];
    }
    let mut slopes = Vec::with_capacity(n);
    slopes.push(edge(h(0), h(1), m(0), m(1)));
    for k in 1..n - 1 {
        let (m_before, m_after) = (m(k - 1), m(k));
        if sign(m_after) != sign(m_before) || m_after == 0.0 || m_before == 0.0 {
            slopes.push(0.0);
        } else {
            let w1 = 2.0 * h(k) + h(k - 1);
            let w2 = h(k) + 2.0 * h(k - 1);
            let harmonic_mean = (w1 / m_before + w2 / m_after) / (w1 + w2);
            slopes.push(1.0 / harmonic_mean);
        }
    }
    slopes.push(edge(h(n - 2), h(n - 3), m(n - 2), m(n - 3)));
    slopes
}

/// SciPy's `pchip._edge_case`: the one-sided three-point slope, kept shape-preserving.
fn edge(h0: f64, h1: f64, m0: f64, m1: f64) -> f64 {
    let d = ((2.0 * h0 + h1) * m0 - h0 * m1) / (h0 + h1);
    if sign(d) != sign(m0) {
        0.0
    } else if sign(m0) != sign(m1) && d.abs() > 3.0 * m0.abs() {
        3.0 * m0
    } else {
        d
    }
}

/// NumPy's `sign`: -1, 0 or 1.
fn sign(x: f64) -> i8 {
    if x > 0.0 {
        1
    } else if x < 0.0 {
        -1
    } else {
        0
    }
}

/// A table with the segment of its last lookup: what a run holds.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct TableRun {
    table: ReferenceTable,
    cursor: usize,
}

impl TableRun {
    /// A run of `table` from its first segment.
    pub fn new(table: ReferenceTable) -> Self {
        Self { table, cursor: 0 }
    }

    /// The table.
    pub fn table(&self) -> &ReferenceTable {
        &self.table
    }

    /// The segment of the last lookup.
    pub fn cursor(&self) -> usize {
        self.cursor
    }

    /// vd, ωd and their derivatives at `t`.
    #[inline]
    pub fn at(&mut self, t: f64) -> ReferenceVelocity {
        self.table.at(t, &mut self.cursor)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> ReferenceTable {
        ReferenceTable::parse(text).unwrap()
    }

    fn error(text: &str) -> String {
        ReferenceTable::parse(text).unwrap_err().to_string()
    }

    fn close(a: f64, b: f64) -> bool {
        (a - b).abs() <= 1e-15 * b.abs().max(1.0)
    }

    /// The worked example of docs/MODEL.md: its slopes and values, computed by hand there.
    #[test]
    fn the_worked_example_has_the_documented_slopes_and_values() {
        let table = parse("t vd wd\n0 0 0\n1 1 0\n3 1.5 0\n4 0.5 0\n");
        let slopes: Vec<f64> = table.knots().iter().map(|k| k.vd_dot).collect();
        let expected = [1.25, 3.0 / 7.0, 0.0, -17.0 / 12.0];
        for (got, want) in slopes.iter().zip(expected) {
            assert!(close(*got, want), "{slopes:?}");
        }
        let mut cursor = 0;
        let r = table.at(2.0, &mut cursor);
        assert!(close(r.vd, 19.0 / 14.0), "{}", r.vd);
        assert!(close(r.vd_dot, 15.0 / 56.0), "{}", r.vd_dot);
        assert_eq!(cursor, 1);
        assert_eq!((r.wd, r.wd_dot), (0.0, 0.0));
    }

    /// SciPy's values and derivatives on two tables (python/tests/test_table.py writes the
    /// file and checks it is SciPy's), matched to 1e-12 of each signal's largest magnitude.
    #[test]
    fn scipys_vectors_are_matched() {
        let file = include_str!("../../tests/data/table_scipy.txt");
        let mut sections: Vec<(String, String)> = Vec::new();
        for line in file.lines() {
            if let Some(title) = line.strip_prefix("## ") {
                sections.push((title.to_owned(), String::new()));
            } else if let Some((_, body)) = sections.last_mut() {
                body.push_str(line);
                body.push('\n');
            }
        }
        assert_eq!(sections.len(), 4, "two tables, each with SciPy's points");
        for pair in sections.chunks(2) {
            let table = parse(&pair[0].1);
            let rows: Vec<[f64; 5]> = pair[1]
                .1
                .lines()
                .map(|l| {
                    let v: Vec<f64> = l.split(' ').map(|x| x.parse().unwrap()).collect();
                    [v[0], v[1], v[2], v[3], v[4]]
                })
                .collect();
            assert_eq!(rows.len(), 257, "{}", pair[1].0);
            let mut scale = [0.0f64; 4];
            for row in &rows {
                for (s, x) in scale.iter_mut().zip(&row[1..]) {
                    *s = s.max(x.abs());
                }
            }
            let mut cursor = 0;
            for row in &rows {
                let r = table.at(row[0], &mut cursor);
                for (k, got) in [r.vd, r.wd, r.vd_dot, r.wd_dot].into_iter().enumerate() {
                    let want = row[k + 1];
                    assert!(
                        (got - want).abs() <= 1e-12 * scale[k],
                        "{} at t = {}: column {} is {got}, SciPy {want}",
                        pair[0].0,
                        row[0],
                        k + 1
                    );
                }
            }
        }
    }

    #[test]
    fn pchip_never_overshoots_the_samples() {
        let table = parse("0 0 1\n1 1 1\n2 1 0\n3 5 0\n4 4 0\n");
        let mut cursor = 0;
        for j in 0..=400 {
            let t = f64::from(j) * 0.01;
            let r = table.at(t, &mut cursor);
            let i = table.segment(t, 0);
            let (a, b) = (table.knots()[i], table.knots()[i + 1]);
            let (lo, hi) = (a.vd.min(b.vd), a.vd.max(b.vd));
            assert!(
                r.vd >= lo - 1e-15 && r.vd <= hi + 1e-15,
                "t = {t}: {}",
                r.vd
            );
        }
    }

    #[test]
    fn samples_of_a_line_give_the_line_and_its_slope() {
        let text: String = (0..=8)
            .map(|i| {
                let t = f64::from(i) * 1.5;
                format!("{t}\t{}\t{}\n", 0.2 + 0.001 * t, 0.1 + 0.008 * t)
            })
            .collect();
        let table = parse(&text);
        let mut cursor = 0;
        for j in 0..=1200 {
            let t = f64::from(j) * 0.01;
            let r = table.at(t, &mut cursor);
            assert!((r.vd - (0.2 + 0.001 * t)).abs() < 1e-15, "{t}");
            assert!((r.wd - (0.1 + 0.008 * t)).abs() < 1e-15, "{t}");
            assert!((r.vd_dot - 0.001).abs() < 1e-15 && (r.wd_dot - 0.008).abs() < 1e-14);
        }
    }

    #[test]
    fn given_slopes_are_kept_and_two_rows_take_the_secant() {
        let table = parse("# comment\n0, 1, 2, 3, 4  # trailing\n\n2, 1, 2, -3, -4\n");
        assert!(table.given_slopes());
        assert_eq!(table.knots()[1].vd_dot, -3.0);
        assert_eq!(table.knots()[1].wd_dot, -4.0);
        let mut cursor = 0;
        // The cubic through the given slopes: p'(0) = 3 at the first knot.
        assert_eq!(table.at(0.0, &mut cursor).vd_dot, 3.0);
        let two = parse("0 0 1\n2 1 0\n");
        assert!(!two.given_slopes());
        assert_eq!((two.knots()[0].vd_dot, two.knots()[1].wd_dot), (0.5, -0.5));
    }

    #[test]
    fn the_cursor_finds_the_segment_from_anywhere() {
        let table = parse("0 0 0\n1 1 1\n2 0 4\n3 2 2\n5 1 1\n");
        for t in [-1.0, 0.0, 0.5, 1.0, 1.5, 2.0, 2.9, 3.0, 4.0, 5.0, 6.0] {
            let fresh = table.at(t, &mut 0);
            for start in 0..8 {
                let mut cursor = start;
                assert_eq!(table.at(t, &mut cursor), fresh, "t = {t} from {start}");
            }
        }
        // At a knot, the segment that starts there (as SciPy's PPoly picks it).
        assert_eq!(table.segment(2.0, 0), 2);
        assert_eq!(table.segment(5.0, 0), 3);
        assert_eq!(table.at(2.0, &mut 0).wd, 4.0);
    }

    #[test]
    fn bad_tables_name_the_line_and_the_rule() {
        let cases = [
            ("", "reference.table has 0 rows; it needs at least two"),
            (
                "t vd wd\n0 1 2\n",
                "reference.table has 1 row; it needs at least two",
            ),
            (
                "0 1 2\n1 1 2\n1 1 2\n",
                "reference.table line 3: times must increase strictly, but t = 1 follows t = 1",
            ),
            (
                "0 1 2\n2 1 2\n1 1 2\n",
                "reference.table line 3: times must increase strictly, but t = 1 follows t = 2",
            ),
            (
                "0 1 2\n1 inf 2\n",
                "reference.table line 2: inf is not a finite number",
            ),
            (
                "0 1 2\n1 NaN 2\n",
                "reference.table line 2: NaN is not a finite number",
            ),
            (
                "0 1 2\n1 x 2\n",
                "reference.table line 2: 'x' is not a number",
            ),
            (
                "t vd\n0 1\n1 2\n",
                "reference.table line 2: 2 columns; a row is t vd wd (3 columns) or t vd wd \
                 vd_dot wd_dot (5)",
            ),
            (
                "0 1 2 3\n",
                "reference.table line 1: 4 columns; a row is t vd wd (3 columns) or t vd wd \
                 vd_dot wd_dot (5)",
            ),
            (
                "0 1 2 3 4 5\n",
                "reference.table line 1: 6 columns; a row is t vd wd (3 columns) or t vd wd \
                 vd_dot wd_dot (5)",
            ),
            (
                "# header next\nt,vd,wd\n0,1,2\n1,1,2,0,0\n",
                "reference.table line 4: 5 columns, but the first row (line 3) has 3",
            ),
            (
                "0 1e308 0\n1e-300 -1e308 0\n2e-300 1e308 0\n",
                "reference.table row 1 (t = 0) has a slope that is not finite (the samples \
                 change too fast for their spacing)",
            ),
        ];
        for (text, message) in cases {
            assert_eq!(error(text), message, "{text:?}");
        }
    }

    #[test]
    fn the_row_and_size_limits_hold() {
        let mut text = String::with_capacity(14 * (MAX_TABLE_ROWS + 1));
        for i in 0..=MAX_TABLE_ROWS {
            text.push_str(&i.to_string());
            text.push_str(" 0 0\n");
        }
        assert_eq!(
            error(&text),
            "reference.table line 1000001: more than 1000000 rows, the most a table may have"
        );
        let long = " ".repeat(MAX_TABLE_BYTES + 1);
        assert_eq!(
            error(&long),
            "reference.table is 67108865 bytes, more than the 67108864 (64 MiB) it may hold"
        );
    }
}
