//! The committed modelDescription.xml is the generated one, and the generated one describes
//! exactly the variable table (names, value references, causality, start values).

use quick_xml::events::Event;
use quick_xml::Reader;
use wmr_tracking::fmi2::variables::{Causality, Kind, VARIABLES};

#[test]
fn committed_copies_are_fresh() {
    use wmr_tracking::variables::Fmu;
    for fmu in Fmu::ALL {
        let file = match fmu {
            Fmu::Tracking => "modelDescription.xml".to_owned(),
            other => format!("{}.modelDescription.xml", other.model_identifier()),
        };
        let path = format!("{}/modelDescription/{file}", env!("CARGO_MANIFEST_DIR"));
        let committed = std::fs::read_to_string(&path)
            .unwrap_or_else(|e| panic!("modelDescription/{file} must exist: {e}"));
        assert!(
            committed == wmr_tracking::model_description(fmu),
            "modelDescription/{file} is stale: run `cargo xtask codegen` and commit it"
        );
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
                    "Real" | "Integer" | "Boolean" | "Enumeration"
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
                        }
                    }
                    "ModelVariables" | "Outputs" | "InitialUnknowns" => section = name,
                    "Unknown" => {
                        let index: usize = attribute(&e, "index").unwrap().parse().unwrap();
                        if section == "Outputs" {
                            outputs.push(index);
                        } else {
                            initial_unknowns.push(index);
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
    assert_eq!(
        initial_unknowns, expected,
        "every output is an initial unknown"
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
                    "Real" | "Integer" | "Boolean" | "Enumeration"
                        if section == "ModelVariables" =>
                    {
                        variables.last_mut().unwrap().3 = attribute(&e, "start").is_some();
                    }
                    "ModelVariables" | "Outputs" | "InitialUnknowns" => section = name,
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
                };
                let has_start = v.causality != Causality::Output;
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
