//! The committed modelDescription.xml is the generated one, and the generated one describes
//! exactly the variable table (names, value references, causality, start values).

use quick_xml::events::Event;
use quick_xml::Reader;
use wmr_tracking::fmi2::variables::{Causality, Kind, VARIABLES};

/// Both versions' committed copies: modelDescription/ (FMI 2.0) and modelDescription/fmi3/.
#[test]
fn committed_copies_are_fresh() {
    use wmr_tracking::variables::Fmu;
    for fmu in Fmu::ALL {
        let fmi2 = match fmu {
            Fmu::Tracking => "modelDescription.xml".to_owned(),
            other => format!("{}.modelDescription.xml", other.model_identifier()),
        };
        let fmi3 = format!("fmi3/{}.modelDescription.xml", fmu.model_identifier());
        for (file, generated) in [
            (fmi2, wmr_tracking::model_description(fmu)),
            (fmi3, wmr_tracking::model_description3(fmu)),
        ] {
            let path = format!("{}/modelDescription/{file}", env!("CARGO_MANIFEST_DIR"));
            let committed = std::fs::read_to_string(&path)
                .unwrap_or_else(|e| panic!("modelDescription/{file} must exist: {e}"));
            assert!(
                committed == generated,
                "modelDescription/{file} is stale: run `cargo xtask codegen` and commit it"
            );
        }
    }
}

fn attribute(e: &quick_xml::events::BytesStart, name: &str) -> Option<String> {
    e.try_get_attribute(name)
        .expect("well-formed attribute")
        .map(|a| a.unescape_value().expect("valid escape").into_owned())
}

#[test]
fn description_matches_the_table() {
    let mut reader = Reader::from_str(wmr_tracking::MODEL_DESCRIPTION);
    let mut variables = Vec::new();
    let mut outputs = Vec::new();
    let mut derivatives = Vec::new();
    let mut initial_unknowns = Vec::new();
    let mut section = String::new();
    let mut guid = None;
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                match name.as_str() {
                    "fmiModelDescription" => guid = attribute(&e, "guid"),
                    "ScalarVariable" => variables.push((
                        attribute(&e, "name").unwrap(),
                        attribute(&e, "valueReference")
                            .unwrap()
                            .parse::<u32>()
                            .unwrap(),
                        attribute(&e, "causality").unwrap(),
                    )),
                    "Real" | "Integer" | "Boolean" | "Enumeration" | "String"
                        if section == "ModelVariables" =>
                    {
                        let last = variables.len() - 1;
                        let start = attribute(&e, "start");
                        let v = &VARIABLES[last];
                        match v.kind {
                            Kind::Real { start: s, .. } => {
                                assert_eq!(
                                    start.map(|x| x.parse::<f64>().unwrap()),
                                    s,
                                    "{}",
                                    v.name
                                )
                            }
                            Kind::Enumeration { start: s, .. } => {
                                assert_eq!(start, Some(s.to_string()))
                            }
                            Kind::Boolean { start: s } => {
                                assert_eq!(start, s.map(|b| b.to_string()))
                            }
                            Kind::Integer { start: s } => {
                                assert_eq!(start, s.map(|i| i.to_string()))
                            }
                            Kind::String { start: s } => {
                                assert_eq!(start.as_deref(), Some(s), "{}", v.name)
                            }
                        }
                    }
                    "ModelVariables" | "Outputs" | "Derivatives" | "InitialUnknowns" => {
                        section = name
                    }
                    "Unknown" => {
                        let index: usize = attribute(&e, "index").unwrap().parse().unwrap();
                        match section.as_str() {
                            "Outputs" => outputs.push(index),
                            "Derivatives" => derivatives.push(index),
                            _ => initial_unknowns.push(index),
                        }
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    assert_eq!(guid.as_deref(), Some(wmr_tracking::GUID));
    assert_eq!(variables.len(), VARIABLES.len());
    for ((name, vr, causality), v) in variables.iter().zip(VARIABLES) {
        assert_eq!(name, v.name);
        assert_eq!(*vr, v.value_reference());
        let expected = match v.causality {
            Causality::Parameter => "parameter",
            Causality::Input => "input",
            Causality::Output => "output",
            Causality::Local => "local",
        };
        assert_eq!(causality, expected, "{name}");
    }
    let expected: Vec<usize> = VARIABLES
        .iter()
        .enumerate()
        .filter(|(_, v)| v.causality == Causality::Output)
        .map(|(i, _)| i + 1)
        .collect();
    assert_eq!(outputs, expected, "every output is listed under Outputs");
    let locals = |(i, v): (usize, &wmr_tracking::variables::Variable)| {
        (v.causality == Causality::Local).then_some(i + 1)
    };
    let expected_derivatives: Vec<usize> =
        VARIABLES.iter().enumerate().filter_map(locals).collect();
    assert_eq!(
        derivatives, expected_derivatives,
        "Model Exchange's derivatives"
    );
    let mut initial = [expected, expected_derivatives].concat();
    initial.sort_unstable();
    assert_eq!(
        initial_unknowns, initial,
        "every output and derivative is an initial unknown"
    );
    let mut names: Vec<&str> = VARIABLES.iter().map(|v| v.name).collect();
    names.sort_unstable();
    names.dedup();
    assert_eq!(names.len(), VARIABLES.len(), "names are unique");
}

#[test]
fn the_guid_is_deterministic_and_well_formed() {
    let guid = wmr_tracking::GUID;
    assert_eq!(guid.len(), 38);
    assert!(guid.starts_with('{') && guid.ends_with('}'));
}

/// (name, valueReference, causality, has a start) of one ScalarVariable.
type Described = (String, u32, String, bool);

/// Every ScalarVariable, and the indices under Outputs.
fn scalar_variables(xml: &str) -> (Vec<Described>, Vec<usize>) {
    let mut reader = Reader::from_str(xml);
    let (mut variables, mut outputs) = (Vec::new(), Vec::new());
    let mut section = String::new();
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                match name.as_str() {
                    "ScalarVariable" => variables.push((
                        attribute(&e, "name").unwrap(),
                        attribute(&e, "valueReference").unwrap().parse().unwrap(),
                        attribute(&e, "causality").unwrap(),
                        false,
                    )),
                    "Real" | "Integer" | "Boolean" | "Enumeration" | "String"
                        if section == "ModelVariables" =>
                    {
                        variables.last_mut().unwrap().3 = attribute(&e, "start").is_some();
                    }
                    "ModelVariables" | "Outputs" | "Derivatives" | "InitialUnknowns" => {
                        section = name
                    }
                    "Unknown" if section == "Outputs" => {
                        outputs.push(attribute(&e, "index").unwrap().parse().unwrap())
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (variables, outputs)
}

#[test]
fn the_other_fmus_descriptions_come_from_the_same_declarations() {
    use wmr_tracking::variables::{table, Fmu};
    let described = [
        (
            Fmu::Controller,
            include_str!(concat!(
                env!("OUT_DIR"),
                "/WmrController.modelDescription.xml"
            )),
        ),
        (
            Fmu::Plant,
            include_str!(concat!(env!("OUT_DIR"), "/WmrPlant.modelDescription.xml")),
        ),
    ];
    for (fmu, xml) in described {
        assert!(xml.contains(&format!("modelIdentifier=\"{}\"", fmu.model_identifier())));
        let (variables, outputs) = scalar_variables(xml);
        let expected: Vec<Described> = table(fmu)
            .map(|v| {
                let causality = match v.causality {
                    Causality::Parameter => "parameter",
                    Causality::Input => "input",
                    Causality::Output => "output",
                    Causality::Local => "local",
                };
                let has_start = !matches!(v.causality, Causality::Output | Causality::Local);
                (
                    v.name.to_owned(),
                    v.value_reference(),
                    causality.to_owned(),
                    has_start,
                )
            })
            .collect();
        assert_eq!(variables, expected, "{}", fmu.model_identifier());
        let output_positions: Vec<usize> = (1..=variables.len())
            .filter(|&i| variables[i - 1].2 == "output")
            .collect();
        assert_eq!(outputs, output_positions, "{}", fmu.model_identifier());
    }
}

/// One `<Unknown>`: its index and, if given, its dependencies and their kinds.
#[derive(Debug)]
struct Unknown {
    index: usize,
    dependencies: Option<Vec<usize>>,
    kinds: Option<Vec<String>>,
}

/// A description's variable names (by 1-based index) and its Outputs and InitialUnknowns.
fn model_structure(xml: &str) -> (Vec<String>, Vec<Unknown>, Vec<Unknown>) {
    let mut reader = Reader::from_str(xml);
    let (mut names, mut outputs, mut initial) = (Vec::new(), Vec::new(), Vec::new());
    let mut section = String::new();
    let list = |text: Option<String>| -> Option<Vec<String>> {
        text.map(|t| t.split_whitespace().map(str::to_owned).collect())
    };
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                match name.as_str() {
                    "ScalarVariable" => names.push(attribute(&e, "name").unwrap()),
                    "Outputs" | "InitialUnknowns" | "Derivatives" => section = name,
                    "Unknown" => {
                        let unknown = Unknown {
                            index: attribute(&e, "index").unwrap().parse().unwrap(),
                            dependencies: list(attribute(&e, "dependencies"))
                                .map(|d| d.iter().map(|i| i.parse().expect("an index")).collect()),
                            kinds: list(attribute(&e, "dependenciesKind")),
                        };
                        match section.as_str() {
                            "Outputs" => outputs.push(unknown),
                            "InitialUnknowns" => initial.push(unknown),
                            // Model Exchange's: `model_exchange_is_declared_for_the_plant`.
                            "Derivatives" => {}
                            other => panic!("an Unknown under {other}"),
                        }
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    (names, outputs, initial)
}

/// The committed description of `fmu` (equal to the generated one, `committed_copies_are_fresh`).
fn committed(fmu: wmr_tracking::variables::Fmu) -> String {
    use wmr_tracking::variables::Fmu;
    let file = match fmu {
        Fmu::Tracking => "modelDescription.xml".to_owned(),
        other => format!("{}.modelDescription.xml", other.model_identifier()),
    };
    let path = format!("{}/modelDescription/{file}", env!("CARGO_MANIFEST_DIR"));
    std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Each FMU's `<Unknown>`s by name: (dependencies by name, kinds), for Outputs and
/// InitialUnknowns.
type Declared = std::collections::BTreeMap<String, (Vec<String>, Vec<String>)>;

fn declared(fmu: wmr_tracking::variables::Fmu) -> (Declared, Declared) {
    let (names, outputs, initial) = model_structure(&committed(fmu));
    let by_name = |unknowns: Vec<Unknown>| -> Declared {
        unknowns
            .into_iter()
            .map(|u| {
                let dependencies = u.dependencies.unwrap_or_else(|| {
                    panic!(
                        "{}: {} has no dependencies",
                        fmu.model_identifier(),
                        names[u.index - 1]
                    )
                });
                assert!(
                    dependencies.windows(2).all(|w| w[0] < w[1]),
                    "FMI 2.0 lists dependencies by ascending index"
                );
                let kinds = u
                    .kinds
                    .unwrap_or_else(|| vec!["dependent".into(); dependencies.len()]);
                assert_eq!(kinds.len(), dependencies.len(), "one kind per dependency");
                let on = dependencies.iter().map(|i| names[i - 1].clone()).collect();
                (names[u.index - 1].clone(), (on, kinds))
            })
            .collect()
    };
    (by_name(outputs), by_name(initial))
}

#[test]
fn every_unknowns_dependencies_are_the_tables() {
    use wmr_tracking::variables::{dependencies, row, table, DependencyKind, Fmu, Phase};
    for fmu in Fmu::ALL {
        let (outputs, initial) = declared(fmu);
        for (phase, described) in [
            (Phase::CommunicationPoint, &outputs),
            (Phase::Initialization, &initial),
        ] {
            // Initial unknowns are also Model Exchange's derivatives.
            let derivative = |v: &wmr_tracking::variables::Variable| {
                phase == Phase::Initialization
                    && fmu.has_model_exchange()
                    && v.causality == Causality::Local
            };
            let expected: Declared = table(fmu)
                .filter(|v| v.causality == Causality::Output || derivative(v))
                .map(|v| {
                    let known = dependencies(fmu, v.var, phase);
                    let names = known.iter().map(|(k, _)| row(*k).name.to_owned()).collect();
                    let kinds = known
                        .iter()
                        .map(|(_, kind)| match kind {
                            DependencyKind::Dependent => "dependent".to_owned(),
                            DependencyKind::Constant => "constant".to_owned(),
                        })
                        .collect();
                    (v.name.to_owned(), (names, kinds))
                })
                .collect();
            assert_eq!(described, &expected, "{} {phase:?}", fmu.model_identifier());
        }
    }
}

#[test]
fn the_declared_dependencies_say_what_the_model_does() {
    use wmr_tracking::variables::Fmu;
    let deps = |d: &Declared, name: &str| d[name].0.join(" ");
    let (plant_outputs, plant_initial) = declared(Fmu::Plant);
    // The plant's outputs are its state: no feedthrough of the torques, and at
    // initialisation each is its start parameter (so no loop with the controller).
    assert!(plant_outputs.values().all(|(on, _)| on.is_empty()));
    for (state, start) in [
        ("x", "initial.x0"),
        ("y", "initial.y0"),
        ("theta", "initial.theta0"),
        ("v", "initial.v0"),
        ("w", "initial.w0"),
    ] {
        assert_eq!(
            plant_initial[state],
            (vec![start.to_owned()], vec!["constant".to_owned()])
        );
    }
    let (controller, controller_initial) = declared(Fmu::Controller);
    let every_input = "input.vd input.wd input.vd_dot input.wd_dot x y theta v w";
    assert_eq!(deps(&controller, "tau1"), every_input);
    assert_eq!(deps(&controller, "metrics.guard_steps"), every_input);
    assert_eq!(deps(&controller, "xe"), "x y theta");
    assert_eq!(deps(&controller, "thetae"), "theta");
    assert_eq!(deps(&controller, "metrics.v_max"), "v");
    assert_eq!(deps(&controller, "vd"), "input.vd");
    assert_eq!(deps(&controller, "xd"), "");
    // At initialisation the torques also read the parameters of the law, but not the
    // settling band or the torque limits, which only the metrics use.
    let tau = deps(&controller_initial, "tau1");
    for known in [
        "gains.k1",
        "backstepping.c1",
        "limits.v_cm1",
        "robot.m",
        "step_size",
        "x",
    ] {
        assert!(
            tau.split(' ').any(|k| k == known),
            "tau1 reads {known}: {tau}"
        );
    }
    for known in ["settling_band", "limits.tau1_max"] {
        assert!(
            !tau.split(' ').any(|k| k == known),
            "tau1 ignores {known}: {tau}"
        );
    }
    assert_eq!(
        deps(&controller_initial, "xd"),
        "reference.xd0",
        "the reference starts at its parameter"
    );
    let (tracking, tracking_initial) = declared(Fmu::Tracking);
    assert_eq!(deps(&tracking, "x"), "");
    assert_eq!(deps(&tracking, "xe"), "");
    assert_eq!(
        deps(&tracking, "tau1"),
        "input.vd input.wd input.vd_dot input.wd_dot"
    );
    let xe = deps(&tracking_initial, "xe");
    assert_eq!(
        xe,
        "reference.xd0 reference.yd0 initial.x0 initial.y0 initial.theta0"
    );
    assert!(
        !deps(&tracking_initial, "tau1").contains("plant."),
        "the simulated robot acts only over a step"
    );
}

#[test]
fn each_fmu_describes_its_own_robot() {
    use wmr_tracking::variables::{row, Fmu, Var};
    let mass = row(Var::Mass);
    assert_eq!(
        mass.in_fmu(Fmu::Plant).unwrap().description,
        "Mass of the simulated robot"
    );
    let controller = mass.in_fmu(Fmu::Controller).unwrap().description;
    assert!(controller.contains("controller's model") && !controller.contains("plant.m"));
    assert!(mass
        .in_fmu(Fmu::Tracking)
        .unwrap()
        .description
        .contains("plant.m"));
    for fmu in Fmu::ALL {
        let xml = committed(fmu);
        let plant_words = xml.contains(
            "name=\"robot.m\" valueReference=\"23\" description=\"Mass of the simulated robot\"",
        );
        assert_eq!(plant_words, fmu == Fmu::Plant, "{}", fmu.model_identifier());
    }
}

#[test]
fn model_exchange_is_declared_for_the_plant() {
    use wmr_tracking::variables::{table, Fmu};
    for fmu in Fmu::ALL {
        let xml = wmr_tracking::model_description(fmu);
        let xml3 = wmr_tracking::model_description3(fmu);
        let me = format!(
            "<ModelExchange modelIdentifier=\"{}\"",
            fmu.model_identifier()
        );
        assert_eq!(xml.contains(&me), fmu.has_model_exchange(), "{fmu:?}");
        assert_eq!(xml3.contains(&me), fmu.has_model_exchange(), "{fmu:?}");
        assert_eq!(xml.contains("<Derivatives>"), fmu.has_model_exchange());
    }
    let xml = wmr_tracking::model_description(Fmu::Plant);
    let names: Vec<&str> = table(Fmu::Plant).map(|v| v.name).collect();
    let index = |name: &str| names.iter().position(|n| *n == name).unwrap() + 1;
    // Each derivative names its state and depends on the states and inputs it is made of.
    for (derivative, state, knowns) in [
        ("der(x)", "x", ["theta", "v"].as_slice()),
        ("der(y)", "y", &["theta", "v"]),
        ("der(theta)", "theta", &["w"]),
        ("der(v)", "v", &["tau1", "tau2"]),
        ("der(w)", "w", &["tau1", "tau2"]),
    ] {
        assert!(
            xml.contains(&format!("derivative=\"{}\"", index(state))),
            "{derivative}"
        );
        let dependencies: Vec<String> = knowns.iter().map(|k| index(k).to_string()).collect();
        let unknown = format!(
            "<Unknown index=\"{}\" dependencies=\"{}\"/>",
            index(derivative),
            dependencies.join(" ")
        );
        let derivatives =
            &xml[xml.find("<Derivatives>").unwrap()..xml.find("</Derivatives>").unwrap()];
        assert!(derivatives.contains(&unknown), "{unknown}");
    }
}
