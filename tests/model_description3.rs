//! Each FMI 3.0 description describes exactly the variable table: names, value references,
//! causalities, FMI 3.0 types, starts, units and display units, the instantiationToken, and
//! the dependencies the FMI 2.0 one declares. (That the committed copies are the generated
//! ones is `model_description::committed_copies_are_fresh`.)

use quick_xml::events::Event;
use quick_xml::Reader;
use wmr_tracking::variables::{table, Causality, Fmu, Kind, DISPLAY_UNITS, TIME_VR};

fn attribute(e: &quick_xml::events::BytesStart, name: &str) -> Option<String> {
    e.try_get_attribute(name)
        .expect("well-formed attribute")
        .map(|a| a.unescape_value().expect("valid escape").into_owned())
}

/// One variable element: (element, name, valueReference, causality, start, unit, displayUnit).
type Described = (
    String,
    String,
    u32,
    String,
    Option<String>,
    Option<String>,
    Option<String>,
);

struct Description {
    token: Option<String>,
    capabilities: Vec<(String, String)>,
    variables: Vec<Described>,
    /// (valueReference, dependencies) of each Output.
    outputs: Vec<(u32, Option<String>)>,
    initial_unknowns: Vec<u32>,
    /// (valueReference, dependencies) of each InitialUnknown.
    initial_dependencies: Vec<(u32, Option<String>)>,
    /// (valueReference, dependencies) of each ContinuousStateDerivative.
    derivatives: Vec<(u32, Option<String>)>,
    display_units: Vec<(String, String)>,
    independent: usize,
}

fn parse(xml: &str) -> Description {
    let mut reader = Reader::from_str(xml);
    let mut d = Description {
        token: None,
        capabilities: Vec::new(),
        variables: Vec::new(),
        outputs: Vec::new(),
        initial_unknowns: Vec::new(),
        initial_dependencies: Vec::new(),
        derivatives: Vec::new(),
        display_units: Vec::new(),
        independent: 0,
    };
    let (mut section, mut unit) = (String::new(), String::new());
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                match name.as_str() {
                    "fmiModelDescription" => {
                        assert_eq!(attribute(&e, "fmiVersion").as_deref(), Some("3.0"));
                        d.token = attribute(&e, "instantiationToken");
                    }
                    "CoSimulation" => {
                        for a in e.attributes() {
                            let a = a.unwrap();
                            d.capabilities.push((
                                String::from_utf8(a.key.as_ref().to_vec()).unwrap(),
                                a.unescape_value().unwrap().into_owned(),
                            ));
                        }
                    }
                    "Unit" => unit = attribute(&e, "name").unwrap(),
                    "DisplayUnit" => d
                        .display_units
                        .push((unit.clone(), attribute(&e, "name").unwrap())),
                    "ModelVariables" | "ModelStructure" => section = name,
                    "Float64" if attribute(&e, "causality").as_deref() == Some("independent") => {
                        assert_eq!(attribute(&e, "name").as_deref(), Some("time"));
                        assert_eq!(attribute(&e, "valueReference"), Some(TIME_VR.to_string()));
                        d.independent += 1;
                    }
                    // A String's start is its <Start value="…"/> child.
                    "Start" if section == "ModelVariables" => {
                        let last = d.variables.last_mut().expect("a Start inside a variable");
                        last.4 = attribute(&e, "value");
                    }
                    "Float64" | "Int32" | "Boolean" | "Enumeration" | "String"
                        if section == "ModelVariables" =>
                    {
                        d.variables.push((
                            name,
                            attribute(&e, "name").unwrap(),
                            attribute(&e, "valueReference").unwrap().parse().unwrap(),
                            attribute(&e, "causality").unwrap(),
                            attribute(&e, "start"),
                            attribute(&e, "unit"),
                            attribute(&e, "displayUnit"),
                        ))
                    }
                    "ContinuousStateDerivative" => d.derivatives.push((
                        attribute(&e, "valueReference").unwrap().parse().unwrap(),
                        attribute(&e, "dependencies"),
                    )),
                    "Output" => d.outputs.push((
                        attribute(&e, "valueReference").unwrap().parse().unwrap(),
                        attribute(&e, "dependencies"),
                    )),
                    "InitialUnknown" => {
                        let vr = attribute(&e, "valueReference").unwrap().parse().unwrap();
                        d.initial_unknowns.push(vr);
                        d.initial_dependencies
                            .push((vr, attribute(&e, "dependencies")));
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    d
}

#[test]
fn each_fmi3_description_describes_the_table() {
    for fmu in Fmu::ALL {
        let id = fmu.model_identifier();
        let d = parse(wmr_tracking::model_description3(fmu));
        assert_eq!(
            d.token.as_deref(),
            Some(wmr_tracking::instantiation_token(fmu))
        );
        assert_ne!(
            wmr_tracking::instantiation_token(fmu),
            wmr_tracking::guid(fmu)
        );
        for (flag, value) in [
            ("modelIdentifier", id),
            ("canGetAndSetFMUState", "true"),
            ("canSerializeFMUState", "true"),
            ("hasEventMode", "false"),
            ("providesIntermediateUpdate", "false"),
            ("mightReturnEarlyFromDoStep", "false"),
        ] {
            assert!(
                d.capabilities
                    .contains(&(flag.to_owned(), value.to_owned())),
                "{id}: {flag} = {value}"
            );
        }
        let expected: Vec<Described> = table(fmu)
            .map(|v| {
                let causality = match v.causality {
                    Causality::Parameter => "parameter",
                    Causality::Input => "input",
                    Causality::Output => "output",
                    Causality::Local => "local",
                };
                let (element, start, unit) = match v.kind {
                    Kind::Real { start, unit, .. } => (
                        "Float64",
                        start.map(|x| format!("{x:?}")),
                        unit.filter(|u| *u != "1").map(str::to_owned),
                    ),
                    Kind::Integer { start } => ("Int32", start.map(|i| i.to_string()), None),
                    Kind::Boolean { start } => ("Boolean", start.map(|b| b.to_string()), None),
                    Kind::Enumeration { start, .. } => {
                        ("Enumeration", Some(start.to_string()), None)
                    }
                    Kind::String { start } => ("String", Some(start.to_owned()), None),
                };
                let display = unit.as_deref().and_then(|u| {
                    DISPLAY_UNITS
                        .iter()
                        .find(|d| d.0 == u)
                        .map(|d| d.1.to_owned())
                });
                (
                    element.to_owned(),
                    v.name.to_owned(),
                    v.value_reference(),
                    causality.to_owned(),
                    start,
                    unit,
                    display,
                )
            })
            .collect();
        assert_eq!(d.variables, expected, "{id}");
        assert_eq!(
            d.independent, 1,
            "{id}: FMI 3.0 needs exactly one independent variable"
        );
        assert!(
            wmr_tracking::variables::variable(TIME_VR).is_none(),
            "no row has time's vr"
        );
        let outputs: Vec<u32> = expected
            .iter()
            .filter(|v| v.3 == "output")
            .map(|v| v.2)
            .collect();
        assert_eq!(
            d.outputs.iter().map(|o| o.0).collect::<Vec<_>>(),
            outputs,
            "{id}"
        );
        // Model Exchange's state derivatives are initial unknowns too.
        let initial: Vec<u32> = table(fmu)
            .filter(|v| {
                v.causality == Causality::Output
                    || (fmu.has_model_exchange() && v.causality == Causality::Local)
            })
            .map(|v| v.value_reference())
            .collect();
        assert_eq!(
            d.initial_unknowns, initial,
            "{id}: every output (and derivative) is an initial unknown"
        );
        for (unit, display) in &d.display_units {
            assert!(
                DISPLAY_UNITS.iter().any(|d| d.0 == unit && d.1 == display),
                "{id}: {unit} -> {display}"
            );
        }
    }
}

/// The FMI 2.0 description's ModelStructure, by value reference: (section, unknown,
/// dependencies) for every Unknown.
fn fmi2_structure(xml: &str) -> Vec<(String, u32, Option<String>)> {
    let mut reader = Reader::from_str(xml);
    let (mut vrs, mut unknowns, mut section) = (Vec::new(), Vec::new(), String::new());
    loop {
        match reader.read_event().expect("well-formed XML") {
            Event::Start(e) | Event::Empty(e) => {
                let name = String::from_utf8(e.name().as_ref().to_vec()).unwrap();
                match name.as_str() {
                    "ScalarVariable" => vrs.push(
                        attribute(&e, "valueReference")
                            .unwrap()
                            .parse::<u32>()
                            .unwrap(),
                    ),
                    "Outputs" | "Derivatives" | "InitialUnknowns" => section = name,
                    "Unknown" => {
                        let at = |i: &str| vrs[i.parse::<usize>().unwrap() - 1];
                        let dependencies = attribute(&e, "dependencies").map(|d| {
                            d.split_whitespace()
                                .map(|i| at(i).to_string())
                                .collect::<Vec<_>>()
                                .join(" ")
                        });
                        unknowns.push((
                            section.clone(),
                            at(&attribute(&e, "index").unwrap()),
                            dependencies,
                        ));
                    }
                    _ => {}
                }
            }
            Event::Eof => break,
            _ => {}
        }
    }
    unknowns
}

#[test]
fn the_dependencies_are_the_fmi2_descriptions_in_both_phases() {
    for fmu in Fmu::ALL {
        let d = parse(wmr_tracking::model_description3(fmu));
        let fmi2 = fmi2_structure(wmr_tracking::model_description(fmu));
        let outputs: Vec<(String, u32, Option<String>)> = d
            .outputs
            .iter()
            .map(|(vr, deps)| ("Outputs".to_owned(), *vr, deps.clone()))
            .chain(
                d.derivatives
                    .iter()
                    .map(|(vr, deps)| ("Derivatives".to_owned(), *vr, deps.clone())),
            )
            .chain(
                d.initial_dependencies
                    .iter()
                    .map(|(vr, deps)| ("InitialUnknowns".to_owned(), *vr, deps.clone())),
            )
            .collect();
        assert_eq!(outputs, fmi2, "{}", fmu.model_identifier());
    }
    // The controller's direct feedthrough: its torques depend on the measured state.
    let d = parse(wmr_tracking::model_description3(Fmu::Controller));
    let tau1 = wmr_tracking::variables::Var::Tau1 as u32;
    let x = (wmr_tracking::variables::Var::X as u32).to_string();
    let (_, deps) = d.outputs.iter().find(|(vr, _)| *vr == tau1).unwrap();
    assert!(deps.as_deref().unwrap().split(' ').any(|v| v == x));
}
