//! The one declaration per variable and what is generated from it agree: the enum, the
//! table, the access (parameters, inputs, outputs), the defaults, the validation, and the
//! tables of the other FMUs.

use wmr_tracking::fmi2::access;
use wmr_tracking::model::params::{
    BacksteppingGains, InitialState, Limits, ModelBasedGains, Params, ReferenceParams, Robot,
    Sensors, SlidingModeGains,
};
use wmr_tracking::model::reference::ReferenceVelocity;
use wmr_tracking::model::{ReferenceSource, Simulation};
use wmr_tracking::variables::{
    row, table, variable, Causality, Fmu, Kind, Value, Var, Variable, VARIABLES,
};

fn same_type(kind: &Kind, value: Value) -> bool {
    matches!(
        (kind, value),
        (Kind::Real { .. }, Value::Real(_))
            | (
                Kind::Integer { .. } | Kind::Enumeration { .. },
                Value::Integer(_)
            )
            | (Kind::Boolean { .. }, Value::Boolean(_))
    )
}

#[test]
fn value_references_and_names_are_unique_and_every_var_is_declared() {
    for (i, v) in VARIABLES.iter().enumerate() {
        assert_eq!(variable(v.value_reference()), Some(v), "{}", v.name);
        assert_eq!(row(v.var), v);
        for w in &VARIABLES[i + 1..] {
            assert_ne!(v.value_reference(), w.value_reference(), "{}", v.name);
            assert_ne!(v.name, w.name);
        }
    }
    assert_eq!(variable(0), None);
    let end = VARIABLES.iter().map(|v| v.value_reference()).max().unwrap() + 1;
    assert_eq!(variable(end), None);
}

#[test]
fn every_variable_has_exactly_the_place_its_causality_needs() {
    let sim = Simulation::new(Params::default(), 0.0, ReferenceVelocity::default(), 0).unwrap();
    let (sample, summary) = (*sim.sample(), sim.summary());
    let state = sample.state();
    let mut params = Params::default();
    let mut inputs = access::start_inputs(Fmu::Tracking);
    let mut texts = access::Texts::default();
    for fmu in Fmu::ALL {
        for v in table(fmu) {
            let text = access::text(&texts, v.var).is_some();
            assert_eq!(access::text_mut(&mut texts, v.var).is_some(), text);
            if let Kind::String { .. } = v.kind {
                // A String parameter lives in the texts only.
                assert!(text && v.causality == Causality::Parameter, "{}", v.name);
                assert!(
                    params.slot(v.var).is_none() && access::input(&mut inputs, v.var).is_none()
                );
                assert!(access::output(&sample, &summary, v.var).is_none());
                continue;
            }
            assert!(!text, "{} has a text place", v.name);
            let parameter = params.slot(v.var).map(|s| s.get());
            let input = access::input(&mut inputs, v.var).map(|s| s.get());
            let output = match fmu {
                Fmu::Plant => access::state_output(&state, v.var),
                _ => access::output(&sample, &summary, v.var),
            };
            let rate = access::rate_output(&state, v.var);
            // A signal one FMU outputs may be another's input, so it has both places.
            let input_elsewhere = v.roles.contains(&Some(Causality::Input));
            let (place, others) = match v.causality {
                Causality::Parameter => (parameter, [input, output]),
                Causality::Input => (input, [parameter, None]),
                Causality::Output if input_elsewhere => (output, [parameter, None]),
                Causality::Output => (output, [parameter, input]),
                // A derivative is the rate of the robot's state, nothing else.
                Causality::Local => (rate, [parameter, input.or(output)]),
            };
            let name = v.name;
            let value = place.unwrap_or_else(|| panic!("{name} has no place in {fmu:?}"));
            assert!(same_type(&v.kind, value), "{name}: {value:?}");
            assert_eq!(others, [None, None], "{name} has one place in {fmu:?}");
            assert_eq!(params.slot_mut(v.var).is_some(), parameter.is_some());
            if v.causality == Causality::Input {
                assert!(output.is_none() || input_elsewhere, "{name}");
            }
        }
    }
}

#[test]
fn the_defaults_are_the_declared_starts() {
    let params = Params::default();
    let mut inputs = access::start_inputs(Fmu::Tracking);
    let texts = access::Texts::default();
    for v in VARIABLES {
        if let Some(start) = v.start_text() {
            assert_eq!(access::text(&texts, v.var).map(String::as_str), Some(start));
            continue;
        }
        let now = match v.causality {
            Causality::Parameter => params.slot(v.var).map(|s| s.get()),
            Causality::Input => access::input(&mut inputs, v.var).map(|s| s.get()),
            Causality::Output | Causality::Local => {
                assert_eq!(v.start(), None, "{}: outputs have no start", v.name);
                continue;
            }
        };
        assert_eq!(now, v.start(), "{}", v.name);
    }
    // Spot checks against the paper (MODEL.md §2, §4).
    assert_eq!(params.gains.to_vector(), [2.0, 8.0, 10.0, 1.0, 1.0]);
    assert_eq!(params.limits.v_cm2, 1.3);
    assert_eq!(params.reference.source, ReferenceSource::Internal);
    assert_eq!(params.reference.thetad0, -std::f64::consts::FRAC_PI_2);
}

#[test]
fn every_parameter_field_is_declared() {
    // Give every declared Real parameter a distinct value; a field no line declares would keep
    // its start. Adding a field breaks this exhaustive pattern until it is listed here.
    let mut params = Params::default();
    let mut next = 1000.0;
    for v in VARIABLES {
        if let Some(slot) = params.slot_mut(v.var) {
            if slot.set(Value::Real(next)) {
                next += 1.0;
            }
        }
    }
    let Params {
        controller: _,
        gains:
            ModelBasedGains {
                k1,
                k2,
                k3,
                rho1,
                rho2,
            },
        backstepping: BacksteppingGains { c1, c2 },
        sliding_mode:
            SlidingModeGains {
                alpha1,
                alpha2,
                beta1,
                beta2,
                p1,
                p2,
                q1,
                q2,
            },
        limits:
            Limits {
                v_cm1,
                v_cm2,
                w_cm1,
                w_cm2,
                tau1_max,
                tau2_max,
            },
        robot: Robot { m, j, l, r },
        plant:
            Robot {
                m: plant_m,
                j: plant_j,
                l: plant_l,
                r: plant_r,
            },
        sensors:
            Sensors {
                position,
                heading,
                speed,
                turn_rate,
            },
        reference:
            ReferenceParams {
                source: _,
                vd0,
                vd1,
                wd0,
                wd1,
                xd0,
                yd0,
                thetad0,
            },
        initial:
            InitialState {
                x0,
                y0,
                theta0,
                v0,
                w0,
            },
        step_size,
        settling_band,
        actuator_saturation: _,
    } = params;
    let mut fields = vec![
        k1,
        k2,
        k3,
        rho1,
        rho2,
        c1,
        c2,
        alpha1,
        alpha2,
        beta1,
        beta2,
        p1,
        p2,
        q1,
        q2,
        v_cm1,
        v_cm2,
        w_cm1,
        w_cm2,
        tau1_max,
        tau2_max,
        m,
        j,
        l,
        r,
        plant_m,
        plant_j,
        plant_l,
        plant_r,
        position,
        heading,
        speed,
        turn_rate,
        vd0,
        vd1,
        wd0,
        wd1,
        xd0,
        yd0,
        thetad0,
        x0,
        y0,
        theta0,
        v0,
        w0,
        step_size,
        settling_band,
    ];
    fields.sort_by(f64::total_cmp);
    let expected: Vec<f64> = (0..fields.len()).map(|i| 1000.0 + i as f64).collect();
    assert_eq!(fields, expected, "one declaration per field");
}

/// A change to the defaults.
type Change = fn(&mut Params);

fn first_error(change: Change) -> String {
    let mut params = Params::default();
    change(&mut params);
    params.validate().unwrap_err().to_string()
}

#[test]
fn each_kind_of_rule_gives_its_message() {
    let cases: [(Change, &str); 9] = [
        (|p| p.robot.m = -1.0, "robot.m = -1 must be positive"),
        (
            |p| p.reference.vd1 = f64::NAN,
            "reference.vd1 = NaN must be finite",
        ),
        (|p| p.gains.k2 = 0.5, "gains.k2 = 0.5 must be >= 1"),
        (|p| p.gains.k2 = -2.0, "gains.k2 = -2 must be positive"),
        (
            |p| p.limits.v_cm2 = 1.6,
            "limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5",
        ),
        (
            |p| p.sliding_mode.p2 = 170.0,
            "sliding_mode.p2 / sliding_mode.q2 = 2 must satisfy 0 < p/q <= 1",
        ),
        (
            |p| p.settling_band = 1.5,
            "settling_band = 1.5 must be in (0, 1)",
        ),
        (
            |p| p.initial.v0 = -1.5,
            "initial.v0 = -1.5 must satisfy |v0| < limits.v_cm1 = 1.5",
        ),
        (
            |p| p.initial.w0 = 2.0,
            "initial.w0 = 2 must satisfy |w0| < limits.w_cm1 = 1",
        ),
    ];
    for (change, message) in cases {
        assert_eq!(first_error(change), message);
    }
    assert_eq!(Params::default().violations(), vec![]);
}

#[test]
fn a_conditional_rule_holds_only_under_its_condition() {
    let mut params = Params::default();
    params.initial.v0 = 2.0;
    assert!(params.validate().is_err());
    params.controller = wmr_tracking::model::ControllerKind::Backstepping;
    assert_eq!(params.validate(), Ok(()));
}

#[test]
fn violations_are_all_listed_once_each() {
    let mut params = Params::default();
    params.robot.m = -1.0;
    params.limits.tau2_max = 0.0;
    params.settling_band = 1.5;
    // v_cm1 fails its own rule, so the rule v_cm2 < v_cm1 is not reported on top of it.
    params.limits.v_cm1 = -1.0;
    let all: Vec<String> = params.violations().iter().map(|e| e.to_string()).collect();
    assert_eq!(
        all,
        [
            "limits.v_cm1 = -1 must be positive",
            "limits.tau2_max = 0 must be positive",
            "robot.m = -1 must be positive",
            "settling_band = 1.5 must be in (0, 1)",
        ]
    );
}

#[test]
fn the_description_min_comes_from_the_rules() {
    let min = |var| match row(var).kind {
        Kind::Real { min, .. } => min,
        _ => panic!("not a Real"),
    };
    assert_eq!(min(Var::K2), Some(1.0));
    assert_eq!(min(Var::Mass), Some(0.0));
    assert_eq!(min(Var::SettlingBand), Some(0.0));
    assert_eq!(min(Var::Vd0), None);
    assert_eq!(min(Var::V0), None);
}

fn names(fmu: Fmu, causality: Causality) -> Vec<&'static str> {
    table(fmu)
        .filter(|v| v.causality == causality)
        .map(|v| v.name)
        .collect()
}

#[test]
fn each_fmu_draws_its_table_from_the_same_declarations() {
    let monolithic: Vec<Variable> = table(Fmu::Tracking).collect();
    assert_eq!(
        monolithic, VARIABLES,
        "WmrTracking has every variable as declared"
    );

    let controller_inputs = names(Fmu::Controller, Causality::Input);
    for name in ["x", "y", "theta", "v", "w"] {
        assert!(controller_inputs.contains(&name), "{name}");
    }
    let controller_outputs = names(Fmu::Controller, Causality::Output);
    for name in ["tau1", "tau2", "xe", "thetad", "metrics.settling_time"] {
        assert!(controller_outputs.contains(&name), "{name}");
    }

    assert_eq!(names(Fmu::Plant, Causality::Input), ["tau1", "tau2"]);
    assert_eq!(
        names(Fmu::Plant, Causality::Local),
        ["der(x)", "der(y)", "der(theta)", "der(v)", "der(w)"]
    );
    let states: Vec<Var> = wmr_tracking::variables::derivatives(Fmu::Plant)
        .map(|(_, state)| state)
        .collect();
    assert_eq!(states, [Var::X, Var::Y, Var::Theta, Var::V, Var::W]);
    assert_eq!(
        names(Fmu::Plant, Causality::Output),
        ["x", "y", "theta", "v", "w"]
    );
    for name in names(Fmu::Plant, Causality::Parameter) {
        assert!(
            name.starts_with("robot.") || name.starts_with("initial.") || name == "step_size",
            "{name}"
        );
    }
    // FMI 2.0: parameters and inputs have a start value, outputs and locals none; where a
    // monolithic output becomes an input it starts at 0.
    for fmu in Fmu::ALL {
        for v in table(fmu) {
            let expected = !matches!(v.causality, Causality::Output | Causality::Local);
            assert_eq!(
                v.start().is_some() || v.start_text().is_some(),
                expected,
                "{}: {}",
                fmu.model_identifier(),
                v.name
            );
        }
    }
    let tau1 = table(Fmu::Plant).find(|v| v.name == "tau1").unwrap();
    assert_eq!(tau1.start(), Some(Value::Real(0.0)));
    assert_eq!(row(Var::Tau1).start(), None, "an output of WmrTracking");
}
