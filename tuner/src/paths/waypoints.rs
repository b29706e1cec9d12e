//! Reading a waypoint file: `x y` rows, `#` comments, numbers of one grammar in both twins.

use std::path::Path;

use super::PathError;

/// One waypoint and the line of the file it came from.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Waypoint {
    /// x (m).
    pub x: f64,
    /// y (m).
    pub y: f64,
    /// Its line in the file, from 1.
    pub line: usize,
}

/// The waypoints of a file.
pub fn read_waypoints(path: &Path) -> Result<Vec<Waypoint>, PathError> {
    let text = std::fs::read_to_string(path).map_err(|error| {
        PathError(format!(
            "{}: cannot read the waypoint file ({error})",
            path.display()
        ))
    })?;
    parse_waypoints(&text, &path.display().to_string())
}

/// The waypoints in `text` (named `name` in messages), checked: at least two, no two equal in
/// a row, no reversal.
pub fn parse_waypoints(text: &str, name: &str) -> Result<Vec<Waypoint>, PathError> {
    let mut points = Vec::new();
    for (index, raw) in text.lines().enumerate() {
        let line = index + 1;
        let body = raw.split('#').next().unwrap_or("").trim();
        if body.is_empty() {
            continue;
        }
        let tokens: Vec<&str> = body
            .split([' ', '\t', ','])
            .filter(|t| !t.is_empty())
            .collect();
        if tokens.len() != 2 {
            return Err(PathError(format!(
                "{name}: line {line}: expected 2 numbers (x y), found {}",
                tokens.len()
            )));
        }
        let mut values = [0.0; 2];
        for (value, token) in values.iter_mut().zip(&tokens) {
            *value = parse_number(token).ok_or_else(|| {
                let bare = token.trim_start_matches(['+', '-']).to_ascii_lowercase();
                let rule = if ["inf", "infinity", "nan"].contains(&bare.as_str()) {
                    "is not a finite number"
                } else {
                    "is not a number"
                };
                PathError(format!("{name}: line {line}: `{token}` {rule}"))
            })?;
            if !value.is_finite() {
                return Err(PathError(format!(
                    "{name}: line {line}: `{token}` is not a finite number"
                )));
            }
        }
        points.push(Waypoint {
            x: values[0],
            y: values[1],
            line,
        });
    }
    if points.len() < 2 {
        return Err(PathError(format!(
            "{name}: {} waypoint(s): a path needs at least two",
            points.len()
        )));
    }
    for pair in points.windows(2) {
        let (before, point) = (pair[0], pair[1]);
        if before.x == point.x && before.y == point.y {
            return Err(PathError(format!(
                "{name}: line {}: the same waypoint as line {}: two equal waypoints in a row \
                 make no path",
                point.line, before.line
            )));
        }
    }
    for triple in points.windows(3) {
        let (a, b, c) = (triple[0], triple[1], triple[2]);
        let (ux, uy) = (b.x - a.x, b.y - a.y);
        let (wx, wy) = (c.x - b.x, c.y - b.y);
        if ux * wy - uy * wx == 0.0 && ux * wx + uy * wy < 0.0 {
            return Err(PathError(format!(
                "{name}: line {}: the path reverses at this waypoint (a cusp), which no speed \
                 above 0 can drive",
                b.line
            )));
        }
    }
    Ok(points)
}

/// A decimal number `[+-](digits[.digits]|.digits)[(e|E)[+-]digits]`, or `None`.
fn parse_number(token: &str) -> Option<f64> {
    let bytes = token.as_bytes();
    let mut i = 0;
    if matches!(bytes.first(), Some(b'+' | b'-')) {
        i += 1;
    }
    let digits = |from: usize| {
        bytes[from..]
            .iter()
            .take_while(|b| b.is_ascii_digit())
            .count()
    };
    let whole = digits(i);
    i += whole;
    let mut fraction = 0;
    if bytes.get(i) == Some(&b'.') {
        i += 1;
        fraction = digits(i);
        i += fraction;
    }
    if whole + fraction == 0 {
        return None;
    }
    if matches!(bytes.get(i), Some(b'e' | b'E')) {
        i += 1;
        if matches!(bytes.get(i), Some(b'+' | b'-')) {
            i += 1;
        }
        let exponent = digits(i);
        if exponent == 0 {
            return None;
        }
        i += exponent;
    }
    if i != bytes.len() {
        return None;
    }
    token.parse().ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_number_grammar_is_plain_decimals() {
        for good in ["0", "-1.5", "+2.", ".5", "1e3", "1.5E-2", "007"] {
            assert!(parse_number(good).is_some(), "{good}");
        }
        for bad in [
            "", ".", "e3", "1e", "1_0", "0x10", "inf", "nan", "1.2.3", "--1",
        ] {
            assert_eq!(parse_number(bad), None, "{bad}");
        }
        assert_eq!(parse_number("1e999"), Some(f64::INFINITY));
    }

    #[test]
    fn rows_comments_and_separators() {
        let points = parse_waypoints("# header\n0 0\n\n1,0 # east\n2\t1\n", "w.txt").unwrap();
        assert_eq!(points.len(), 3);
        assert_eq!((points[2].x, points[2].y, points[2].line), (2.0, 1.0, 5));
    }

    #[test]
    fn bad_files_get_one_line_naming_the_line_and_the_rule() {
        for (text, expected) in [
            ("0 0\n", "w.txt: 1 waypoint(s): a path needs at least two"),
            (
                "# none\n",
                "w.txt: 0 waypoint(s): a path needs at least two",
            ),
            (
                "0 0\n1 0 2\n",
                "w.txt: line 2: expected 2 numbers (x y), found 3",
            ),
            ("0 0\nx 1\n", "w.txt: line 2: `x` is not a number"),
            (
                "0 0\n1 NaN\n",
                "w.txt: line 2: `NaN` is not a finite number",
            ),
            (
                "0 0\n1 -inf\n",
                "w.txt: line 2: `-inf` is not a finite number",
            ),
            (
                "0 0\n1e999 0\n",
                "w.txt: line 2: `1e999` is not a finite number",
            ),
            (
                "0 0\n1 1\n1 1\n",
                "w.txt: line 3: the same waypoint as line 2: two equal waypoints in a row make \
                 no path",
            ),
            (
                "0 0\n2 0\n1 0\n",
                "w.txt: line 2: the path reverses at this waypoint (a cusp), which no speed \
                 above 0 can drive",
            ),
        ] {
            let message = parse_waypoints(text, "w.txt").unwrap_err().0;
            assert_eq!(message, expected);
            assert!(!message.contains('\n'));
        }
    }
}
