//! The FMI 3.0 modelDescription.xml of each FMU, from the same declarations as the FMI 2.0
//! one (`src/variables.rs`) and the same dependencies (`variables::dependencies`). What differs
//! is FMI 3.0's schema: typed variable elements, value references in `<ModelStructure>`,
//! display units, and the Co-Simulation capabilities FMI 3.0 added (all false here).

use super::variables::{
    dependencies, table, Causality, Fmu, Kind, Sources, Variable, DISPLAY_UNITS, ENUM_TYPES,
    TIME_VR, UNITS,
};
use super::{
    base_unit, close, dependency_attributes, document, empty, enumeration_items, finish, interface,
    jacobian_flag, log_categories_and_default_experiment, open, real, real_limits, stamped,
    structure,
};

fn model_description(fmu: Fmu, token: &str) -> String {
    let identifier = fmu.model_identifier();
    let jacobian = jacobian_flag(fmu);
    let variables: Vec<Variable> = table(fmu).collect();
    let mut w = document();
    let s = |v: &str| v.to_owned();
    open(
        &mut w,
        "fmiModelDescription",
        &[
            ("fmiVersion", s("3.0")),
            ("modelName", s(identifier)),
            ("instantiationToken", s(token)),
            ("description", s(fmu.description())),
            ("version", s(env!("CARGO_PKG_VERSION"))),
            ("license", s(env!("CARGO_PKG_LICENSE"))),
            ("generationTool", s("wmr-tracking build.rs")),
            ("variableNamingConvention", s("structured")),
        ],
    );
    // What both interfaces have alike, then each one's own.
    let shared = [
        ("modelIdentifier", identifier),
        ("needsExecutionTool", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canGetAndSetFMUState", "true"),
        ("canSerializeFMUState", "true"),
        ("providesDirectionalDerivatives", jacobian),
        ("providesAdjointDerivatives", jacobian),
        ("providesPerElementDependencies", "false"),
    ];
    if fmu.has_model_exchange() {
        let own = [
            ("needsCompletedIntegratorStep", "true"),
            ("providesEvaluateDiscreteStates", "true"),
        ];
        interface(&mut w, "ModelExchange", &shared, &own);
    }
    let own = [
        ("canHandleVariableCommunicationStepSize", "true"),
        ("maxOutputDerivativeOrder", "0"),
        ("providesIntermediateUpdate", "false"),
        ("mightReturnEarlyFromDoStep", "false"),
        ("canReturnEarlyAfterIntermediateUpdate", "false"),
        ("hasEventMode", "false"),
        ("providesEvaluateDiscreteStates", "false"),
    ];
    interface(&mut w, "CoSimulation", &shared, &own);

    open(&mut w, "UnitDefinitions", &[]);
    for (name, exponents) in UNITS {
        open(&mut w, "Unit", &[("name", s(name))]);
        base_unit(&mut w, exponents);
        for (unit, display, factor) in DISPLAY_UNITS {
            if unit == name {
                empty(
                    &mut w,
                    "DisplayUnit",
                    &[("name", s(display)), ("factor", real(*factor))],
                );
            }
        }
        close(&mut w, "Unit");
    }
    close(&mut w, "UnitDefinitions");

    open(&mut w, "TypeDefinitions", &[]);
    for ty in ENUM_TYPES {
        open(
            &mut w,
            "EnumerationType",
            &[("name", s(ty.name)), ("description", s(ty.description))],
        );
        enumeration_items(&mut w, ty.items);
        close(&mut w, "EnumerationType");
    }
    close(&mut w, "TypeDefinitions");
    log_categories_and_default_experiment(&mut w);

    open(&mut w, "ModelVariables", &[]);
    // FMI 3.0 requires exactly one independent variable.
    empty(
        &mut w,
        "Float64",
        &[
            ("name", s("time")),
            ("valueReference", TIME_VR.to_string()),
            ("description", s("Simulation time")),
            ("causality", s("independent")),
            ("variability", s("continuous")),
            ("unit", s("s")),
        ],
    );
    for v in &variables {
        let (causality, variability) = match (v.causality, v.kind) {
            (Causality::Parameter, _) => ("parameter", "fixed"),
            (Causality::Input, Kind::Real { .. }) => ("input", "continuous"),
            (Causality::Input, _) => ("input", "discrete"),
            (Causality::Output, Kind::Real { .. }) => ("output", "continuous"),
            (Causality::Output, _) => ("output", "discrete"),
            (Causality::Local, _) => ("local", "continuous"),
        };
        let mut a = vec![
            ("name", s(v.name)),
            ("valueReference", v.value_reference().to_string()),
            ("description", s(v.description)),
            ("causality", s(causality)),
            ("variability", s(variability)),
        ];
        if v.causality == Causality::Parameter {
            a.push(("initial", s("exact")));
        }
        let element = match v.kind {
            Kind::Real {
                start,
                unit,
                min,
                max,
            } => {
                if let Some(unit) = unit.filter(|u| *u != "1") {
                    a.push(("unit", s(unit)));
                    if let Some((_, display, _)) = DISPLAY_UNITS.iter().find(|d| d.0 == unit) {
                        a.push(("displayUnit", s(display)));
                    }
                }
                real_limits(&mut a, (min, max, start));
                if let Sources::Derivative(state, _) = v.sources {
                    a.push(("derivative", (state as u32).to_string()));
                }
                "Float64"
            }
            Kind::Integer { start } => {
                a.extend(start.map(|v| ("start", v.to_string())));
                "Int32"
            }
            Kind::Boolean { start } => {
                a.extend(start.map(|v| ("start", v.to_string())));
                "Boolean"
            }
            Kind::Enumeration {
                declared_type,
                start,
            } => {
                a.push(("declaredType", s(declared_type)));
                a.push(("start", start.to_string()));
                "Enumeration"
            }
            Kind::String { start } => {
                // FMI 3.0 gives a String's start as a child element, not an attribute.
                open(&mut w, "String", &a);
                empty(&mut w, "Start", &[("value", s(start))]);
                close(&mut w, "String");
                continue;
            }
        };
        empty(&mut w, element, &a);
    }
    close(&mut w, "ModelVariables");

    // FMI 3.0's ModelStructure names variables by value reference; the dependencies are
    // the FMI 2.0 description's (the same function of the table), in both phases.
    open(&mut w, "ModelStructure", &[]);
    for (section, phase, unknowns) in structure(fmu, &variables) {
        let element = match section {
            "Outputs" => "Output",
            "Derivatives" => "ContinuousStateDerivative",
            _ => "InitialUnknown",
        };
        for v in unknowns {
            let mut attributes = vec![("valueReference", v.value_reference().to_string())];
            attributes.extend(dependency_attributes(
                &dependencies(fmu, v.var, phase),
                |var| (var as u32).to_string(),
            ));
            empty(&mut w, element, &attributes);
        }
    }
    close(&mut w, "ModelStructure");
    close(&mut w, "fmiModelDescription");
    finish(w)
}

/// The FMI 3.0 description of `fmu` and its instantiationToken (a UUID v5 of the description
/// without it, so it is deterministic and differs from the FMI 2.0 GUID).
pub fn generate(fmu: Fmu) -> (String, String) {
    stamped(|token| model_description(fmu, token))
}
