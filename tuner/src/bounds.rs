//! The box every method keeps the gains in (`docs/OPTIMIZER.md`, "Decision vector and box"):
//! the config's `[bounds]` table (`k1 = [lo, hi]` per gain) over the default box, inside the
//! hard box `[1e-3, 1e3]` (`k2 ≥ 1`).

use crate::optimizer::{Vector, DIM, LOWER, UPPER};

/// The gains' names in `[bounds]`, in the order of `ζ`.
pub const NAMES: [&str; DIM] = ["k1", "k2", "k3", "rho1", "rho2"];

/// The default upper bound of every gain: a larger gain turns a sensor's quantum into a
/// command jump above the reference itself (docs/OPTIMIZER.md).
pub const DEFAULT_UPPER: f64 = 100.0;

/// `[lower, upper]` per gain.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Bounds {
    pub lower: Vector,
    pub upper: Vector,
}

impl Default for Bounds {
    /// The hard box's lower ends (`k2 ≥ 1`, the others `≥ 1e-3`), every gain `≤ 100`.
    fn default() -> Self {
        Self {
            lower: LOWER,
            upper: [DEFAULT_UPPER; DIM],
        }
    }
}

impl Bounds {
    /// The default box with the table's gains replaced; each error is one line naming the
    /// gain, its value and the rule.
    pub fn from_table(table: &toml::Table) -> Result<Self, String> {
        let mut bounds = Bounds::default();
        for (key, value) in table {
            let Some(i) = NAMES.iter().position(|n| n == key) else {
                return Err(format!(
                    "[bounds] has an unknown gain `{key}`: expected k1, k2, k3, rho1 or rho2"
                ));
            };
            let pair = value
                .as_array()
                .filter(|a| a.len() == 2)
                .and_then(|a| Some(((number(&a[0])?, &a[0]), (number(&a[1])?, &a[1]))));
            let Some(((lo, lo_text), (hi, hi_text))) = pair else {
                return Err(format!(
                    "[bounds] {key} = {value} must be [lo, hi], two numbers"
                ));
            };
            let rule = |what: String| format!("[bounds] {key} = {value}: {what}");
            if lo.is_nan() || lo < LOWER[i] {
                return Err(rule(if i == 1 {
                    format!("lo = {lo_text} must be at least 1 (the model needs k2 >= 1)")
                } else {
                    format!("lo = {lo_text} must be at least 0.001")
                }));
            }
            if hi.is_nan() || hi > UPPER[i] {
                return Err(rule(format!(
                    "hi = {hi_text} must be at most 1000 (the hard cap)"
                )));
            }
            if lo >= hi {
                return Err(rule(format!("lo = {lo_text} must be below hi = {hi_text}")));
            }
            bounds.lower[i] = lo;
            bounds.upper[i] = hi;
        }
        Ok(bounds)
    }

    /// The table as a config writes it (every gain).
    pub fn to_table(&self) -> toml::Table {
        NAMES
            .iter()
            .enumerate()
            .map(|(i, name)| {
                let pair = vec![
                    toml::Value::Float(self.lower[i]),
                    toml::Value::Float(self.upper[i]),
                ];
                ((*name).to_owned(), toml::Value::Array(pair))
            })
            .collect()
    }

    /// Whether `gains` lie inside the box.
    pub fn contain(&self, gains: &Vector) -> bool {
        (0..DIM).all(|i| gains[i] >= self.lower[i] && gains[i] <= self.upper[i])
    }
}

/// A TOML number (integers accepted, booleans not).
fn number(value: &toml::Value) -> Option<f64> {
    match value {
        toml::Value::Float(x) => Some(*x),
        toml::Value::Integer(i) => Some(*i as f64),
        _ => None,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn parse(text: &str) -> Result<Bounds, String> {
        Bounds::from_table(&toml::from_str(text).unwrap())
    }

    #[test]
    fn the_default_caps_every_gain_at_100_and_k2_at_least_1() {
        let b = Bounds::default();
        assert_eq!(b.upper, [100.0; DIM]);
        assert_eq!(b.lower, [1e-3, 1.0, 1e-3, 1e-3, 1e-3]);
        assert_eq!(parse("").unwrap(), b);
    }

    #[test]
    fn a_table_replaces_the_gains_it_names_and_round_trips() {
        let b = parse("k2 = [2, 50.5]\nrho2 = [0.5, 1000]").unwrap();
        assert_eq!(b.lower, [1e-3, 2.0, 1e-3, 1e-3, 0.5]);
        assert_eq!(b.upper, [100.0, 50.5, 100.0, 100.0, 1000.0]);
        assert_eq!(Bounds::from_table(&b.to_table()).unwrap(), b);
        assert!(b.contain(&[1.0, 2.0, 3.0, 4.0, 999.0]));
        assert!(!b.contain(&[1.0, 51.0, 3.0, 4.0, 5.0]));
    }

    #[test]
    fn bad_bounds_are_one_line_naming_the_gain_value_and_rule() {
        for (text, message) in [
            (
                "k4 = [1, 2]",
                "[bounds] has an unknown gain `k4`: expected k1, k2, k3, rho1 or rho2",
            ),
            ("k1 = 3", "[bounds] k1 = 3 must be [lo, hi], two numbers"),
            (
                "k1 = [1, 2, 3]",
                "[bounds] k1 = [1, 2, 3] must be [lo, hi], two numbers",
            ),
            (
                "k1 = [5, 2]",
                "[bounds] k1 = [5, 2]: lo = 5 must be below hi = 2",
            ),
            (
                "k3 = [2.0, 2.0]",
                "[bounds] k3 = [2.0, 2.0]: lo = 2.0 must be below hi = 2.0",
            ),
            (
                "rho1 = [0, 2]",
                "[bounds] rho1 = [0, 2]: lo = 0 must be at least 0.001",
            ),
            (
                "k2 = [0.5, 2]",
                "[bounds] k2 = [0.5, 2]: lo = 0.5 must be at least 1 (the model needs k2 >= 1)",
            ),
            (
                "rho2 = [1, 2000]",
                "[bounds] rho2 = [1, 2000]: hi = 2000 must be at most 1000 (the hard cap)",
            ),
        ] {
            assert_eq!(parse(text).unwrap_err(), message, "{text}");
        }
    }
}
