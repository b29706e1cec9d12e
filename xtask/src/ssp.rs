//! `target/fmu/WmrTracking.ssp`: an SSP 1.0 archive with WmrController.fmu and WmrPlant.fmu
//! and their connections, in one variant per scenario (SSP 1.0 §3: several `.ssd` files at
//! the root, `SystemStructure.ssd` the default). Each variant binds its scenario's SSV 1.0
//! parameter set (`resources/<scenario>.ssv`, names `<element>.<variable>`) at system level
//! and nowhere else, so no binding at another level can override it (OMSimulator applies a
//! system's set first and its components' last; the standard ranks them the other way).
//! An OpenModelica annotation gives OMSimulator's importer the system type it requires (a
//! fixed-step master at the controller's `step_size`); other tools ignore it.

use std::fmt::Write as _;

use wmr_tracking::model::{Params, Scenario};
use wmr_tracking::variables::{table, Causality, Fmu, Kind};

/// The scenarios, by name: each has `<name>.ssd` and `resources/<name>.ssv`.
pub const SCENARIOS: [(&str, Scenario); 3] = [
    ("circle", Scenario::Circle),
    ("spiral", Scenario::Spiral),
    ("parabolic", Scenario::Parabolic),
];

/// The default variant's scenario (the FMUs' own start values).
const DEFAULT: &str = "circle";

/// OMSimulator's namespace for its vendor annotations, as its own exports declare it.
const OMS_NAMESPACE: &str =
    "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

const NAMESPACES: &str = r#"xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues""#;

/// The system's elements: (name, FMU).
pub const ELEMENTS: [(&str, Fmu); 2] = [("controller", Fmu::Controller), ("plant", Fmu::Plant)];

/// The signals wired from the plant to the controller and back: (from, to, variable).
pub const CONNECTIONS: [(&str, &str, &str); 7] = [
    ("plant", "controller", "x"),
    ("plant", "controller", "y"),
    ("plant", "controller", "theta"),
    ("plant", "controller", "v"),
    ("plant", "controller", "w"),
    ("controller", "plant", "tau1"),
    ("controller", "plant", "tau2"),
];

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// Every XML document of the archive but the FMUs: (path in the archive, contents).
pub fn documents() -> Vec<(String, String)> {
    let mut documents = vec![(
        "SystemStructure.ssd".to_owned(),
        system_structure("WmrTracking", DEFAULT),
    )];
    for (name, _) in SCENARIOS {
        documents.push((
            format!("{name}.ssd"),
            system_structure(&format!("WmrTracking_{name}"), name),
        ));
    }
    for (name, scenario) in SCENARIOS {
        documents.push((
            format!("resources/{name}.ssv"),
            parameter_set(name, scenario),
        ));
    }
    documents
}

/// One component: its connected inputs and its outputs as connectors; no parameter
/// binding (the system's binding reaches its variables by their hierarchical names).
fn component(out: &mut String, name: &str, fmu: Fmu) {
    let id = fmu.model_identifier();
    let _ = writeln!(
        out,
        r#"      <ssd:Component name="{name}" type="application/x-fmu-sharedlibrary" source="resources/{id}.fmu">"#
    );
    out.push_str("        <ssd:Connectors>\n");
    // Inputs only where connected (the reference inputs stay internal): a master may
    // require every input connector to be driven.
    let connected = |v: &str| {
        CONNECTIONS
            .iter()
            .any(|(_, to, var)| *to == name && *var == v)
    };
    let connectors = table(fmu).filter(|v| match v.causality {
        Causality::Parameter | Causality::Local => false,
        Causality::Input => connected(v.name),
        Causality::Output => true,
    });
    for v in connectors {
        let kind = if v.causality == Causality::Input {
            "input"
        } else {
            "output"
        };
        let ty = match v.kind {
            Kind::Real { .. } => "Real",
            Kind::Boolean { .. } => "Boolean",
            _ => "Integer",
        };
        let _ = writeln!(
            out,
            r#"          <ssd:Connector name="{}" kind="{kind}"><ssc:{ty}/></ssd:Connector>"#,
            escape(v.name)
        );
    }
    out.push_str("        </ssd:Connectors>\n      </ssd:Component>\n");
}

/// `resources/<name>.ssv`: the scenario's Real parameters of both elements, as a parameter
/// set for the whole system (each name `<element>.<variable>`).
pub fn parameter_set(name: &str, scenario: Scenario) -> String {
    let params = Params::scenario(scenario);
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet {NAMESPACES} version=\"1.0\" name=\"{name}\">\n  <ssv:Parameters>\n"
    );
    for (element, fmu) in ELEMENTS {
        for v in table(fmu).filter(|v| v.causality == Causality::Parameter) {
            if let Some(value) = params.real(v.var) {
                let _ = writeln!(
                    out,
                    r#"    <ssv:Parameter name="{}"><ssv:Real value="{value:?}"/></ssv:Parameter>"#,
                    escape(&format!("{element}.{}", v.name))
                );
            }
        }
    }
    out.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    out
}

/// A variant: the system named `model` with the parameter set of `scenario` bound at system
/// level.
fn system_structure(model: &str, scenario: &str) -> String {
    let (_, which) = SCENARIOS
        .into_iter()
        .find(|(name, _)| *name == scenario)
        .expect("a declared scenario");
    let step_size = Params::scenario(which).step_size;
    let mut out = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {NAMESPACES} xmlns:oms="{OMS_NAMESPACE}" version="1.0" name="{model}" generationTool="wmr-tracking xtask">
  <ssd:System name="WmrTracking" description="WmrController driving WmrPlant: the closed loop of WmrTracking.fmu, split at the torques and the measured state; the {scenario} scenario">
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="resources/{scenario}.ssv"/>
    </ssd:ParameterBindings>
    <ssd:Elements>
"#,
    );
    for (name, fmu) in ELEMENTS {
        component(&mut out, name, fmu);
    }
    out.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for (from, to, variable) in CONNECTIONS {
        let _ = writeln!(
            out,
            r#"      <ssd:Connection startElement="{from}" startConnector="{variable}" endElement="{to}" endConnector="{variable}"/>"#
        );
    }
    out.push_str("    </ssd:Connections>\n");
    // OMSimulator reads the system type from the first annotation of the system, by these
    // qualified names; "oms-ma" is its fixed-step master.
    let _ = write!(
        out,
        r#"    <ssd:Annotations>
      <ssc:Annotation type="org.openmodelica">
        <oms:Annotations>
          <oms:SimulationInformation>
            <oms:FixedStepMaster description="oms-ma" stepSize="{step_size:?}" absoluteTolerance="0.0001" relativeTolerance="0.0001"/>
          </oms:SimulationInformation>
        </oms:Annotations>
      </ssc:Annotation>
    </ssd:Annotations>
  </ssd:System>
  <ssd:DefaultExperiment startTime="0.0" stopTime="80.0"/>
</ssd:SystemStructureDescription>
"#
    );
    out
}
