//! `target/fmu/WmrTracking.ssp`: an SSP 1.0 archive with WmrController.fmu and WmrPlant.fmu,
//! their connections and the circle scenario's parameters, so an SSP-aware tool loads the
//! closed loop in one step; plus one SSV 1.0 parameter set per scenario
//! (`resources/<scenario>.ssv`, names `<element>.<variable>`) that a tool applies to the
//! system to select that scenario (fmpy: `simulate_ssp(..., parameter_set=read_ssv(ssp,
//! "resources/spiral.ssv"))`).

use std::fmt::Write as _;

use wmr_tracking::model::{Params, Scenario};
use wmr_tracking::variables::{table, Causality, Fmu, Kind};

/// The scenarios a parameter set is written for, by name (`resources/<name>.ssv`).
pub const SCENARIOS: [(&str, Scenario); 3] = [
    ("circle", Scenario::Circle),
    ("spiral", Scenario::Spiral),
    ("parabolic", Scenario::Parabolic),
];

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

/// One component: its connected inputs and its outputs as connectors, the scenario's Real parameters it
/// has as a parameter binding.
fn component(out: &mut String, name: &str, fmu: Fmu, params: &Params) {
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
        Causality::Parameter => false,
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
    out.push_str("        </ssd:Connectors>\n");
    out.push_str("        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n");
    out.push_str("            <ssd:ParameterValues>\n");
    out.push_str(r#"              <ssv:ParameterSet version="1.0" name="circle">"#);
    out.push_str("\n                <ssv:Parameters>\n");
    parameters(out, "                  ", "", fmu, params);
    out.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n");
    out.push_str("            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n");
    out.push_str("        </ssd:ParameterBindings>\n      </ssd:Component>\n");
}

/// One `ssv:Parameter` line per Real parameter of `fmu` in `params`, named `prefix` + name.
fn parameters(out: &mut String, indent: &str, prefix: &str, fmu: Fmu, params: &Params) {
    for v in table(fmu).filter(|v| v.causality == Causality::Parameter) {
        if let Some(value) = params.real(v.var) {
            let _ = writeln!(
                out,
                r#"{indent}<ssv:Parameter name="{}"><ssv:Real value="{value:?}"/></ssv:Parameter>"#,
                escape(&format!("{prefix}{}", v.name))
            );
        }
    }
}

/// `resources/<name>.ssv`: the scenario's Real parameters of both elements, as a parameter
/// set for the whole system (each name `<element>.<variable>`).
pub fn parameter_set(name: &str, scenario: Scenario) -> String {
    let params = Params::scenario(scenario);
    let mut out = format!(
        "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<ssv:ParameterSet {NAMESPACES} version=\"1.0\" name=\"{name}\">\n  <ssv:Parameters>\n"
    );
    for (element, fmu) in ELEMENTS {
        parameters(&mut out, "    ", &format!("{element}."), fmu, &params);
    }
    out.push_str("  </ssv:Parameters>\n</ssv:ParameterSet>\n");
    out
}

/// `SystemStructure.ssd`.
pub fn system_structure() -> String {
    let params = Params::scenario(Scenario::Circle);
    let mut out = format!(
        r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription {NAMESPACES} version="1.0" name="WmrTracking" generationTool="wmr-tracking xtask">
  <ssd:System name="WmrTracking" description="WmrController driving WmrPlant: the closed loop of WmrTracking.fmu, split at the torques and the measured state">
    <ssd:Elements>
"#,
    );
    for (name, fmu) in ELEMENTS {
        component(&mut out, name, fmu, &params);
    }
    out.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for (from, to, variable) in CONNECTIONS {
        let _ = writeln!(
            out,
            r#"      <ssd:Connection startElement="{from}" startConnector="{variable}" endElement="{to}" endConnector="{variable}"/>"#
        );
    }
    out.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    out.push_str(r#"  <ssd:DefaultExperiment startTime="0.0" stopTime="80.0"/>"#);
    out.push_str("\n</ssd:SystemStructureDescription>\n");
    out
}
