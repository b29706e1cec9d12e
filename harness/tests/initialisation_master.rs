//! What an importer like OMSimulator may do with the split FMUs, through the exported C API,
//! in-process: read the plant's initial outputs in Initialization Mode before any input is
//! set (its InitialUnknowns depend on `initial.*` only, so there is no loop to solve), hand
//! them to the controller, its torques back to the plant, then leave initialisation and
//! step. And a check that every declared dependency list is complete: a known left out of an
//! unknown's list never changes it.

use wmr_fmi_harness::{vrs, Harness, Instance, Status, Var};
use wmr_tracking::model::{ControllerKind, Params, ReferenceSource, Scenario};
use wmr_tracking::variables::{
    dependencies, row, table, Causality, Fmu, Kind, Phase, Value, Variable, ENUM_TYPES,
};

const STATE: [Var; 5] = [Var::X, Var::Y, Var::Theta, Var::V, Var::W];
const TORQUES: [Var; 2] = [Var::Tau1, Var::Tau2];

/// A value of any type a known may be given: a number (of its type) or a String's text.
#[derive(Clone, Copy, Debug)]
enum Setting {
    Value(Value),
    Text(&'static str),
}

/// Sets `value` on `v`, by its type.
fn set(instance: &Instance, v: &Variable, value: Setting) -> Status {
    let r = [v.value_reference()];
    match value {
        Setting::Value(Value::Real(x)) => instance.set_reals(&r, &[x]),
        Setting::Value(Value::Integer(i)) => instance.set_integers(&r, &[i]),
        Setting::Value(Value::Boolean(b)) => instance.set_booleans(&r, &[b]),
        Setting::Text(text) => instance.set_texts(&r, &[text]),
    }
}

/// Every parameter of `fmu` set from `params` and `text` (the master's start values).
fn set_parameters(instance: &Instance, fmu: Fmu, params: &Params, text: &'static str) {
    for v in table(fmu).filter(|v| v.causality == Causality::Parameter) {
        let value = match v.kind {
            Kind::String { .. } => Setting::Text(text),
            _ => Setting::Value(params.slot(v.var).expect("a parameter has a slot").get()),
        };
        assert_eq!(set(instance, &v, value), Status::Ok, "{}", v.name);
    }
}

/// Every output of `fmu` now, as bits (Reals) or values.
fn outputs(instance: &Instance, fmu: Fmu) -> Vec<(&'static str, u64)> {
    table(fmu)
        .filter(|v| v.causality == Causality::Output)
        .map(|v| {
            let r = [v.value_reference()];
            let (status, value) = match v.kind {
                Kind::Real { .. } => {
                    let (s, x) = instance.get_reals(&r);
                    (s, x[0].to_bits())
                }
                Kind::Boolean { .. } => {
                    let (s, b) = instance.get_booleans(&r);
                    (s, u64::from(b[0]))
                }
                _ => {
                    let (s, i) = instance.get_integers(&r);
                    (s, i[0] as u64)
                }
            };
            assert_eq!(
                status,
                Status::Ok,
                "{} of {}",
                v.name,
                fmu.model_identifier()
            );
            (v.name, value)
        })
        .collect()
}

fn reals(instance: &Instance, vars: &[Var]) -> Vec<u64> {
    let (status, values) = instance.get_reals(&vrs(vars));
    assert_eq!(status, Status::Ok);
    values.iter().map(|x| x.to_bits()).collect()
}

#[test]
fn reading_the_plants_initial_outputs_first_reproduces_wmr_tracking_bit_for_bit() {
    let host = Harness::default();
    let shared: Vec<Var> = table(Fmu::Controller)
        .filter(|v| v.causality == Causality::Output && matches!(v.kind, Kind::Real { .. }))
        .map(|v| v.var)
        .collect();
    for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
        for controller in [
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
            ControllerKind::ModelBased,
        ] {
            let params = Params {
                controller,
                ..Params::scenario(scenario)
            };
            let label = format!("{scenario:?} {controller:?}");
            let tracking = host.open(Fmu::Tracking);
            assert_eq!(tracking.setup_experiment(0.0, Some(80.0)), Status::Ok);
            assert_eq!(tracking.enter_initialization_mode(), Status::Ok);
            set_parameters(&tracking, Fmu::Tracking, &params, "");
            assert_eq!(tracking.exit_initialization_mode(), Status::Ok);

            let (c, p) = (host.open(Fmu::Controller), host.open(Fmu::Plant));
            for (instance, fmu) in [(&c, Fmu::Controller), (&p, Fmu::Plant)] {
                assert_eq!(instance.setup_experiment(0.0, Some(80.0)), Status::Ok);
                assert_eq!(instance.enter_initialization_mode(), Status::Ok);
                set_parameters(instance, fmu, &params, "");
            }
            // Initialization Mode, no input set anywhere yet: the plant's initial outputs
            // are its initial state, whatever its torque inputs.
            let state = reals(&p, &STATE);
            assert_eq!(state, reals(&tracking, &STATE), "{label}: initial state");
            let state: Vec<f64> = state.iter().map(|b| f64::from_bits(*b)).collect();
            assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
            let (status, torques) = c.get_reals(&vrs(&TORQUES));
            assert_eq!(status, Status::Ok);
            assert_eq!(p.set_reals(&vrs(&TORQUES), &torques), Status::Ok);
            // The first exchange, still in Initialization Mode, is already the monolithic one.
            assert_eq!(
                reals(&c, &shared),
                reals(&tracking, &shared),
                "{label}: t = 0"
            );
            assert_eq!(
                reals(&p, &STATE),
                reals(&tracking, &STATE),
                "{label}: t = 0"
            );
            // The controller leaves initialisation first here, the reverse of
            // c_api_split.rs: the order does not matter once the inputs are set.
            assert_eq!(c.exit_initialization_mode(), Status::Ok);
            assert_eq!(p.exit_initialization_mode(), Status::Ok);
            for j in 0..8000 {
                let step = format!("{label} step {j}");
                assert_eq!(reals(&p, &STATE), reals(&tracking, &STATE), "{step}");
                assert_eq!(reals(&c, &shared), reals(&tracking, &shared), "{step}");
                let t = j as f64 * 0.01;
                for instance in [&tracking, &c, &p] {
                    assert_eq!(instance.do_step(t, 0.01), Status::Ok, "{step}");
                }
                let (_, state) = p.get_reals(&vrs(&STATE));
                assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
                let (_, torques) = c.get_reals(&vrs(&TORQUES));
                assert_eq!(p.set_reals(&vrs(&TORQUES), &torques), Status::Ok);
            }
            assert_eq!(
                reals(&c, &shared),
                reals(&tracking, &shared),
                "{label}: end"
            );
        }
    }
}

/// A point the dependencies are probed at: the parameters, the start time and the inputs.
struct Baseline {
    name: &'static str,
    params: Params,
    /// `reference.table`.
    table: &'static str,
    start: f64,
    inputs: Vec<(Var, f64)>,
}

/// The table of the table baseline, and another one a probe sets instead.
const TABLE: &str = "0 0.2 0.1\n0.5 0.25 0.12\n3 0.2 0.1\n";
const OTHER_TABLE: &str = "0 0.21 0.1\n0.5 0.25 0.13\n3 0.2 0.1\n";

fn baselines() -> Vec<Baseline> {
    let circle = Params::scenario(Scenario::Circle);
    let at_rest = [(Var::X, -0.5), (Var::Y, -0.5), (Var::Theta, -0.7)];
    let with = |name, params: Params, start, extra: &[(Var, f64)]| {
        let mut inputs = at_rest.to_vec();
        inputs.extend_from_slice(&[(Var::V, 0.05), (Var::W, -0.02), (Var::Tau1, 0.3)]);
        inputs.extend_from_slice(extra);
        Baseline {
            name,
            params,
            table: "",
            start,
            inputs,
        }
    };
    let mut sensors = circle;
    sensors.sensors.position = 0.001;
    sensors.sensors.heading = 0.001;
    sensors.sensors.speed = 0.001;
    sensors.sensors.turn_rate = 0.001;
    let mut inputs = Params::scenario(Scenario::Spiral);
    inputs.reference.source = ReferenceSource::Inputs;
    let mut tabulated = circle;
    tabulated.reference.source = ReferenceSource::Table;
    let reference = [
        (Var::InputVd, 0.2),
        (Var::InputWd, 0.1),
        (Var::InputVdDot, 0.001),
        (Var::InputWdDot, 0.008),
    ];
    vec![
        with("model-based", circle, 0.0, &[]),
        with(
            "backstepping",
            Params {
                controller: ControllerKind::Backstepping,
                ..circle
            },
            0.0,
            &[],
        ),
        with(
            "sliding mode",
            Params {
                controller: ControllerKind::SlidingMode,
                ..circle
            },
            0.0,
            &[],
        ),
        with("sensors", sensors, 0.0, &[]),
        with(
            "spiral from t = 1",
            Params::scenario(Scenario::Spiral),
            1.0,
            &[],
        ),
        with("reference inputs", inputs, 0.0, &reference),
        Baseline {
            table: TABLE,
            ..with("reference table", tabulated, 0.0, &[])
        },
    ]
}

/// Another valid value of `v`, near `value`.
fn perturbed(v: &Variable, value: Setting) -> Setting {
    let value = match value {
        Setting::Text(_) => return Setting::Text(OTHER_TABLE),
        Setting::Value(value) => value,
    };
    Setting::Value(match (value, v.kind) {
        (Value::Real(0.0), _) => Value::Real(0.01),
        (Value::Real(x), _) => Value::Real(x * 1.01),
        (Value::Boolean(b), _) => Value::Boolean(!b),
        (Value::Integer(i), Kind::Enumeration { declared_type, .. }) => {
            let ty = ENUM_TYPES.iter().find(|t| t.name == declared_type).unwrap();
            let other = ty.items.iter().find(|(_, item, _)| *item != i).unwrap();
            Value::Integer(other.1)
        }
        (Value::Integer(i), _) => Value::Integer(i + 1),
    })
}

/// `fmu`'s outputs at `baseline` in `phase`, with `change` applied last: in Initialization
/// Mode (parameters and inputs set, before it is left), or after one step (inputs set then).
fn probe(
    host: &Harness,
    fmu: Fmu,
    baseline: &Baseline,
    phase: Phase,
    change: Option<(&Variable, Setting)>,
) -> Vec<(&'static str, u64)> {
    let instance = host.open(fmu);
    let step = baseline.params.step_size;
    assert_eq!(
        instance.setup_experiment(baseline.start, Some(baseline.start + 1.0)),
        Status::Ok
    );
    assert_eq!(instance.enter_initialization_mode(), Status::Ok);
    set_parameters(&instance, fmu, &baseline.params, baseline.table);
    let inputs: Vec<Variable> = table(fmu)
        .filter(|v| v.causality == Causality::Input)
        .collect();
    let set_inputs = |change: Option<(&Variable, Setting)>| {
        for v in &inputs {
            let value = baseline
                .inputs
                .iter()
                .find(|(var, _)| *var == v.var)
                .map_or(v.start().unwrap(), |(_, x)| Value::Real(*x));
            assert_eq!(
                set(&instance, v, Setting::Value(value)),
                Status::Ok,
                "{}",
                v.name
            );
        }
        if let Some((v, value)) = change {
            assert_eq!(set(&instance, v, value), Status::Ok, "{} perturbed", v.name);
        }
    };
    match phase {
        Phase::Initialization => set_inputs(change),
        Phase::CommunicationPoint => {
            set_inputs(None);
            assert_eq!(instance.exit_initialization_mode(), Status::Ok);
            assert_eq!(instance.do_step(baseline.start, step), Status::Ok);
            set_inputs(change);
        }
        Phase::ContinuousTime => unreachable!("a Co-Simulation probe"),
    }
    outputs(&instance, fmu)
}

#[test]
fn a_known_outside_an_unknowns_dependencies_never_changes_it() {
    let host = Harness::default();
    let mut observed = 0;
    for fmu in Fmu::ALL {
        for phase in [Phase::Initialization, Phase::CommunicationPoint] {
            let knowns: Vec<Variable> = table(fmu)
                .filter(|v| match v.causality {
                    Causality::Input => true,
                    Causality::Parameter => phase == Phase::Initialization,
                    Causality::Output | Causality::Local => false,
                })
                .collect();
            for baseline in baselines() {
                let before = probe(&host, fmu, &baseline, phase, None);
                for known in &knowns {
                    let value = match (known.causality, known.kind) {
                        (Causality::Parameter, Kind::String { .. }) => {
                            Setting::Text(baseline.table)
                        }
                        (Causality::Parameter, _) => {
                            Setting::Value(baseline.params.slot(known.var).unwrap().get())
                        }
                        _ => Setting::Value(
                            baseline
                                .inputs
                                .iter()
                                .find(|(var, _)| *var == known.var)
                                .map_or(known.start().unwrap(), |(_, x)| Value::Real(*x)),
                        ),
                    };
                    let change = Some((known, perturbed(known, value)));
                    let after = probe(&host, fmu, &baseline, phase, change);
                    for ((name, a), (_, b)) in before.iter().zip(&after) {
                        if a == b {
                            continue;
                        }
                        observed += 1;
                        let unknown = table(fmu).find(|v| v.name == *name).unwrap().var;
                        let declared = dependencies(fmu, unknown, phase);
                        assert!(
                            declared.iter().any(|(k, _)| *k == known.var),
                            "{} {phase:?} ({}): {name} changes with {}, which its dependencies \
                             leave out: {:?}",
                            fmu.model_identifier(),
                            baseline.name,
                            known.name,
                            declared
                                .iter()
                                .map(|(k, _)| row(*k).name)
                                .collect::<Vec<_>>()
                        );
                    }
                }
            }
        }
    }
    // The probes move things: every FMU's outputs follow some known.
    assert!(observed > 500, "only {observed} changes observed");
}
