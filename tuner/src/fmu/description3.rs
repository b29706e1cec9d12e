//! Reads an FMI 3.0 modelDescription.xml into a [`Description`]: the header, the
//! Co-Simulation interface, the DefaultExperiment's stop time and each variable element of
//! `<ModelVariables>` (attributes the tuner does not need are skipped, as the standard lets a
//! description carry many).

use quick_xml::events::{BytesStart, Event};
use quick_xml::Reader;

use super::description::{
    Base, Causality, CoSimulationInterface, Description, Variability, Variable, Version,
};

/// Parses `xml`, or says what in it is not FMI 3.0.
pub fn parse(xml: &str) -> Result<Description, String> {
    let mut reader = Reader::from_str(xml);
    let mut header = None;
    let mut co_simulation = None;
    let mut model_exchange = false;
    let mut stop_time = None;
    let mut variables: Vec<Variable> = Vec::new();
    // The open elements' names, root first.
    let mut path: Vec<String> = Vec::new();
    loop {
        let event = reader
            .read_event()
            .map_err(|e| format!("not well-formed XML: {e}"))?;
        let (element, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                path.pop();
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let name = String::from_utf8_lossy(element.name().as_ref()).into_owned();
        let parent = path.last().map(String::as_str);
        match (path.len(), parent, name.as_str()) {
            (0, _, "fmiModelDescription") => {
                header = Some((
                    required(element, "fmiVersion")?,
                    required(element, "modelName")?,
                    required(element, "instantiationToken")?,
                ));
            }
            (1, _, "CoSimulation") => {
                co_simulation = Some(CoSimulationInterface {
                    model_identifier: required(element, "modelIdentifier")?,
                    single_instance: attribute(element, "canBeInstantiatedOnlyOncePerProcess")?
                        .is_some_and(|v| v == "true"),
                });
            }
            (1, _, "ModelExchange") => model_exchange = true,
            (1, _, "DefaultExperiment") => {
                stop_time = attribute(element, "stopTime")?
                    .map(|v| number(&v, "DefaultExperiment stopTime"))
                    .transpose()?;
            }
            (2, Some("ModelVariables"), _) => variables.push(variable(element, &name)?),
            (3, Some(_), "Dimension") if path.get(1).is_some_and(|p| p == "ModelVariables") => {
                // An array: not a scalar the tuner can set or read.
                if let Some(last) = variables.last_mut() {
                    last.base = None;
                    last.type_name = "an array";
                }
            }
            _ => {}
        }
        if !empty {
            path.push(name);
        }
    }
    let (fmi_version, model_name, token) =
        header.ok_or("the root element is not <fmiModelDescription>")?;
    if !fmi_version.starts_with("3.") {
        return Err(format!("fmiVersion is {fmi_version}, not 3.x"));
    }
    Ok(Description::new(
        Version::Fmi3,
        model_name,
        token,
        co_simulation,
        model_exchange,
        stop_time,
        variables,
    ))
}

/// One variable element named `tag`.
fn variable(element: &BytesStart, tag: &str) -> Result<Variable, String> {
    let (base, type_name): (Option<Base>, &'static str) = match tag {
        "Float64" => (Some(Base::Real), "Float64"),
        "Int32" => (Some(Base::Integer), "Int32"),
        "Boolean" => (Some(Base::Boolean), "Boolean"),
        "Enumeration" => (Some(Base::Enumeration), "Enumeration"),
        "Float32" => (None, "Float32"),
        "Int8" => (None, "Int8"),
        "UInt8" => (None, "UInt8"),
        "Int16" => (None, "Int16"),
        "UInt16" => (None, "UInt16"),
        "UInt32" => (None, "UInt32"),
        "Int64" => (None, "Int64"),
        "UInt64" => (None, "UInt64"),
        "String" => (None, "String"),
        "Binary" => (None, "Binary"),
        "Clock" => (None, "Clock"),
        other => return Err(format!("<{other}> is not an FMI 3.0 variable element")),
    };
    let name = required(element, "name")?;
    let value_reference = required(element, "valueReference")?
        .parse()
        .map_err(|_| format!("variable {name}: valueReference is not an unsigned integer"))?;
    let causality = match attribute(element, "causality")?.as_deref() {
        None | Some("local") => Causality::Local,
        Some("parameter") => Causality::Parameter,
        Some("calculatedParameter") => Causality::CalculatedParameter,
        Some("structuralParameter") => Causality::StructuralParameter,
        Some("input") => Causality::Input,
        Some("output") => Causality::Output,
        Some("independent") => Causality::Independent,
        Some(other) => return Err(format!("variable {name}: unknown causality {other}")),
    };
    let variability = match attribute(element, "variability")?.as_deref() {
        // The standard's defaults: continuous for floats, discrete for the rest.
        None if matches!(tag, "Float64" | "Float32") => Variability::Continuous,
        None => Variability::Discrete,
        Some("constant") => Variability::Constant,
        Some("fixed") => Variability::Fixed,
        Some("tunable") => Variability::Tunable,
        Some("discrete") => Variability::Discrete,
        Some("continuous") => Variability::Continuous,
        Some(other) => return Err(format!("variable {name}: unknown variability {other}")),
    };
    // An array's start lists its elements; its `<Dimension>` follows and marks it.
    let real_start = match (base, attribute(element, "start")?) {
        (Some(Base::Real), Some(start)) if start.split_whitespace().count() == 1 => {
            Some(number(&start, &format!("{name} start"))?)
        }
        _ => None,
    };
    Ok(Variable {
        name,
        value_reference,
        base,
        type_name,
        causality,
        variability,
        real_start,
    })
}

fn attribute(element: &BytesStart, name: &str) -> Result<Option<String>, String> {
    let attribute = element
        .try_get_attribute(name)
        .map_err(|e| format!("attribute {name}: {e}"))?;
    attribute
        .map(|a| {
            a.unescape_value()
                .map(|v| v.into_owned())
                .map_err(|e| format!("attribute {name}: {e}"))
        })
        .transpose()
}

fn required(element: &BytesStart, name: &str) -> Result<String, String> {
    attribute(element, name)?.ok_or_else(|| {
        format!(
            "<{}> has no {name}",
            String::from_utf8_lossy(element.name().as_ref())
        )
    })
}

fn number(text: &str, what: &str) -> Result<f64, String> {
    text.trim()
        .parse()
        .map_err(|_| format!("{what} = {text:?} is not a number"))
}

#[cfg(test)]
mod tests {
    use super::*;

    const XML: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<fmiModelDescription fmiVersion="3.0" modelName="M" instantiationToken="{t}">
  <CoSimulation modelIdentifier="M" canBeInstantiatedOnlyOncePerProcess="true"/>
  <DefaultExperiment startTime="0" stopTime="80.0"/>
  <ModelVariables>
    <Float64 name="time" valueReference="0" causality="independent" variability="continuous"/>
    <Enumeration name="mode" valueReference="1" declaredType="K" causality="parameter" variability="fixed" start="3"/>
    <Float64 name="k" valueReference="2" causality="parameter" variability="tunable" unit="s" start="2.5"/>
    <Float64 name="arr" valueReference="3" start="1 2">
      <Dimension start="2"/>
    </Float64>
    <String name="s" valueReference="4" causality="parameter" variability="fixed"><Start value="x"/></String>
    <Int32 name="n" valueReference="5" causality="output"/>
  </ModelVariables>
  <ModelStructure><Output valueReference="5"/></ModelStructure>
</fmiModelDescription>"#;

    #[test]
    fn reads_what_the_tuner_needs_and_skips_the_rest() {
        let d = parse(XML).unwrap();
        assert_eq!(d.version, Version::Fmi3);
        assert_eq!((d.model_name.as_str(), d.token.as_str()), ("M", "{t}"));
        let cs = d.co_simulation.as_ref().unwrap();
        assert_eq!(cs.model_identifier, "M");
        assert!(cs.single_instance);
        assert!(!d.model_exchange);
        assert_eq!(d.stop_time, Some(80.0));
        let mode = d.variable("mode").unwrap();
        assert_eq!(mode.base, Some(Base::Enumeration));
        assert_eq!(mode.value_reference, 1);
        assert_eq!(mode.causality, Causality::Parameter);
        let k = d.variable("k").unwrap();
        assert_eq!(
            (k.real_start, k.variability),
            (Some(2.5), Variability::Tunable)
        );
        assert_eq!(d.variable("arr").unwrap().base, None);
        assert_eq!(d.variable("arr").unwrap().causality, Causality::Local);
        assert_eq!(d.variable("s").unwrap().type_name, "String");
        let n = d.variable("n").unwrap();
        assert_eq!(
            (n.base, n.variability),
            (Some(Base::Integer), Variability::Discrete)
        );
        assert!(d.variable("Dimension").is_none());
    }

    #[test]
    fn a_description_that_is_not_fmi3_is_refused() {
        let two = XML.replace("fmiVersion=\"3.0\"", "fmiVersion=\"2.0\"");
        assert!(parse(&two).unwrap_err().contains("fmiVersion is 2.0"));
        let bad = XML.replace("valueReference=\"2\"", "valueReference=\"two\"");
        assert!(parse(&bad)
            .unwrap_err()
            .contains("variable k: valueReference"));
    }
}
