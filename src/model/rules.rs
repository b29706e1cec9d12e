//! Parameter validation, interpreted from the declared rules (`crate::variables::Rule`): the
//! messages name the value and the rule, e.g. `limits.v_cm2 = 1.6 must be below
//! limits.v_cm1 = 1.5`.
#![forbid(unsafe_code)]

use super::params::{ParamError, Params};
use crate::variables::{row, Causality, Fmu, Kind, Rule, Value, Var, VARIABLES};

/// Every broken rule of `params`: each Real parameter's own rules (finite first) in
/// declaration order, then the rules between variables, skipped where a value involved has
/// already failed its own (so one bad value gives one message). Only the parameters of
/// `fmu` count: a rule that involves a variable `fmu` lacks is skipped (the plant has no
/// `limits.v_cm1`, so its `initial.v0` is unbounded).
pub fn violations(params: &Params, fmu: Fmu) -> Vec<ParamError> {
    let mut errors = Vec::new();
    let mut failed: Vec<Var> = Vec::new();
    let is_parameter = |var: Var| row(var).roles[fmu as usize] == Some(Causality::Parameter);
    let reals = VARIABLES
        .iter()
        .filter(|v| is_parameter(v.var) && matches!(v.kind, Kind::Real { .. }));
    for v in reals.clone() {
        let Some(x) = params.real(v.var) else {
            continue;
        };
        let broken = if x.is_finite() {
            v.rules.iter().find_map(|rule| own(*rule, x))
        } else {
            Some("must be finite".to_owned())
        };
        if let Some(rule) = broken {
            errors.push(ParamError::new(v.name, x, rule));
            failed.push(v.var);
        }
    }
    for v in reals {
        for rule in v.rules {
            let Some(other) = rule.other() else {
                continue;
            };
            let when = match rule {
                Rule::AbsBelowWhen(_, when, _) => Some(*when),
                _ => None,
            };
            if !is_parameter(other) || when.is_some_and(|w| !is_parameter(w)) {
                continue;
            }
            if failed.contains(&v.var) || failed.contains(&other) {
                continue;
            }
            if let Some(error) = between(params, v.var, *rule, other) {
                errors.push(error);
            }
        }
    }
    errors
}

/// A rule on the value alone, broken: its phrase.
fn own(rule: Rule, x: f64) -> Option<String> {
    match rule {
        Rule::Positive if x <= 0.0 => Some("must be positive".to_owned()),
        Rule::AtLeast(bound) if x < bound => Some(format!("must be >= {bound}")),
        Rule::Fraction if x >= 1.0 => Some("must be in (0, 1)".to_owned()),
        _ => None,
    }
}

/// A rule between `var` and `other`, broken.
fn between(params: &Params, var: Var, rule: Rule, other: Var) -> Option<ParamError> {
    let name = row(var).name;
    let other_name = row(other).name;
    let x = params.real(var)?;
    let bound = params.real(other)?;
    match rule {
        Rule::Below(_) if x >= bound => Some(ParamError::new(
            name,
            x,
            format!("must be below {other_name} = {bound}"),
        )),
        Rule::RatioAtMost(_, max, phrase) if x / bound > max => Some(ParamError::new(
            format!("{name} / {other_name}"),
            x / bound,
            format!("must satisfy {phrase}"),
        )),
        Rule::AbsBelowWhen(_, when, item)
            if params.slot(when)?.get() == Value::Integer(item) && x.abs() >= bound =>
        {
            let short = name.rsplit('.').next().unwrap_or(name);
            Some(ParamError::new(
                name,
                x,
                format!("must satisfy |{short}| < {other_name} = {bound}"),
            ))
        }
        _ => None,
    }
}
