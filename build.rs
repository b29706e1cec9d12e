//! Generates modelDescription.xml from the declarations in `src/variables.rs`, and the
//! deterministic GUID (a UUID v5 of the description without it).

#[path = "src/variables.rs"]
mod variables;

#[path = "build/fmi3_description.rs"]
mod fmi3_description;

use std::io::Cursor;

use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use quick_xml::Writer;
use variables::{
    dependencies, table, Causality, DependencyKind, Fmu, Kind, Phase, Sources, Var, Variable,
    ENUM_TYPES, UNITS,
};

/// Namespace for the GUID: any fixed UUID works; this one is the project's.
const GUID_NAMESPACE: uuid::Uuid = uuid::uuid!("6f0c2d4e-8a51-4a0e-9a63-2b7d1c9e4f10");

const LOG_CATEGORIES: &[(&str, &str)] = &[
    ("logStatusWarning", "Warnings"),
    ("logStatusDiscard", "Discarded steps (divergence)"),
    (
        "logStatusError",
        "Errors: bad calls, bad values, call-sequence violations",
    ),
    ("logStatusFatal", "Fatal errors (an internal panic)"),
    (
        "logEvents",
        "Lifecycle events: instantiation, initialisation, reset, termination",
    ),
    ("logCalls", "Every FMI function call"),
];

type Xml = Writer<Cursor<Vec<u8>>>;

fn element(name: &str, attributes: &[(&str, String)]) -> BytesStart<'static> {
    let mut start = BytesStart::new(name.to_owned());
    for (key, value) in attributes {
        start.push_attribute((*key, value.as_str()));
    }
    start
}

fn empty(writer: &mut Xml, name: &str, attributes: &[(&str, String)]) {
    let start = element(name, attributes);
    writer.write_event(Event::Empty(start)).unwrap();
}

fn open(writer: &mut Xml, name: &str, attributes: &[(&str, String)]) {
    let start = element(name, attributes);
    writer.write_event(Event::Start(start)).unwrap();
}

fn close(writer: &mut Xml, name: &str) {
    writer
        .write_event(Event::End(BytesEnd::new(name.to_owned())))
        .unwrap();
}

fn real(value: f64) -> String {
    format!("{value:?}")
}

/// A new description: the writer, with the XML declaration written.
fn document() -> Xml {
    let mut w = Writer::new_with_indent(Cursor::new(Vec::new()), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))
        .unwrap();
    w
}

/// The finished description's text, ending in a newline.
fn finish(w: Xml) -> String {
    let mut xml = String::from_utf8(w.into_inner().into_inner()).unwrap();
    xml.push('\n');
    xml
}

/// The description made by `describe(stamp)` and its stamp (GUID or instantiationToken): a
/// UUID v5 of the description with an empty stamp, so it is deterministic.
fn stamped(describe: impl Fn(&str) -> String) -> (String, String) {
    let stamp = format!(
        "{{{}}}",
        uuid::Uuid::new_v5(&GUID_NAMESPACE, describe("").as_bytes())
    );
    (describe(&stamp), stamp)
}

/// A unit's `<BaseUnit>`: its SI exponents, the zero ones left out.
fn base_unit(w: &mut Xml, [kg, m, sec, rad]: &[i32; 4]) {
    let exponents: Vec<(&str, String)> = [("kg", kg), ("m", m), ("s", sec), ("rad", rad)]
        .into_iter()
        .filter(|(_, e)| **e != 0)
        .map(|(k, e)| (k, e.to_string()))
        .collect();
    empty(w, "BaseUnit", &exponents);
}

/// An enumeration type's `<Item>`s.
fn enumeration_items(w: &mut Xml, items: &[(&str, i32, &str)]) {
    for (name, value, description) in items {
        empty(
            w,
            "Item",
            &[
                ("name", (*name).to_owned()),
                ("value", value.to_string()),
                ("description", (*description).to_owned()),
            ],
        );
    }
}

/// `<LogCategories>` and `<DefaultExperiment>`, the same in both FMI versions.
fn log_categories_and_default_experiment(w: &mut Xml) {
    open(w, "LogCategories", &[]);
    for (name, description) in LOG_CATEGORIES {
        empty(
            w,
            "Category",
            &[
                ("name", (*name).to_owned()),
                ("description", (*description).to_owned()),
            ],
        );
    }
    close(w, "LogCategories");
    empty(
        w,
        "DefaultExperiment",
        &[
            ("startTime", "0.0".to_owned()),
            ("stopTime", "80.0".to_owned()),
            ("stepSize", "0.01".to_owned()),
        ],
    );
}

/// A real variable's `min`, `max` and `start`, those it has.
fn real_limits(
    attributes: &mut Vec<(&'static str, String)>,
    (min, max, start): (Option<f64>, Option<f64>, Option<f64>),
) {
    attributes.extend(min.map(|min| ("min", real(min))));
    attributes.extend(max.map(|max| ("max", real(max))));
    attributes.extend(start.map(|start| ("start", real(start))));
}

/// An output's `dependencies` (each known named by `name_of`) and, where they say more than
/// the default ("dependent": an output that starts as a parameter), `dependenciesKind`.
fn dependency_attributes(
    known: &[(Var, DependencyKind)],
    name_of: impl Fn(Var) -> String,
) -> Vec<(&'static str, String)> {
    let names: Vec<String> = known.iter().map(|(var, _)| name_of(*var)).collect();
    let mut attributes = vec![("dependencies", names.join(" "))];
    if known
        .iter()
        .any(|(_, kind)| *kind == DependencyKind::Constant)
    {
        let kinds: Vec<&str> = known
            .iter()
            .map(|(_, kind)| match kind {
                DependencyKind::Constant => "constant",
                DependencyKind::Dependent => "dependent",
            })
            .collect();
        attributes.push(("dependenciesKind", kinds.join(" ")));
    }
    attributes
}

/// An interface element (`<ModelExchange>`, `<CoSimulation>`): the capabilities both
/// interfaces share, then its own.
fn interface(w: &mut Xml, name: &str, shared: &[(&str, &str)], own: &[(&str, &str)]) {
    let attributes: Vec<(&str, String)> = shared
        .iter()
        .chain(own)
        .map(|(key, value)| (*key, (*value).to_owned()))
        .collect();
    empty(w, name, &attributes);
}

/// "true" where `fmu` provides directional (and adjoint) derivatives.
fn jacobian_flag(fmu: Fmu) -> &'static str {
    if fmu.provides_directional_derivatives() {
        "true"
    } else {
        "false"
    }
}

fn model_description(fmu: Fmu, guid: &str) -> String {
    let identifier = fmu.model_identifier();
    let jacobian = jacobian_flag(fmu);
    let variables: Vec<Variable> = table(fmu).collect();
    let mut w = document();
    let s = |v: &str| v.to_owned();
    open(
        &mut w,
        "fmiModelDescription",
        &[
            ("fmiVersion", s("2.0")),
            ("modelName", s(identifier)),
            ("guid", s(guid)),
            ("description", s(fmu.description())),
            ("version", s(env!("CARGO_PKG_VERSION"))),
            ("license", s(env!("CARGO_PKG_LICENSE"))),
            ("generationTool", s("wmr-tracking build.rs")),
            ("variableNamingConvention", s("structured")),
            ("numberOfEventIndicators", s("0")),
        ],
    );
    // What both interfaces have alike, then each one's own.
    let shared = [
        ("modelIdentifier", identifier),
        ("needsExecutionTool", "false"),
        ("canBeInstantiatedOnlyOncePerProcess", "false"),
        ("canNotUseMemoryManagementFunctions", "true"),
        ("canGetAndSetFMUstate", "true"),
        ("canSerializeFMUstate", "true"),
        ("providesDirectionalDerivative", jacobian),
    ];
    if fmu.has_model_exchange() {
        let own = [("completedIntegratorStepNotNeeded", "false")];
        interface(&mut w, "ModelExchange", &shared, &own);
    }
    let own = [
        ("canHandleVariableCommunicationStepSize", "true"),
        ("canInterpolateInputs", "false"),
        ("maxOutputDerivativeOrder", "0"),
        ("canRunAsynchronuously", "false"),
    ];
    interface(&mut w, "CoSimulation", &shared, &own);

    open(&mut w, "UnitDefinitions", &[]);
    for (name, exponents) in UNITS {
        open(&mut w, "Unit", &[("name", s(name))]);
        base_unit(&mut w, exponents);
        close(&mut w, "Unit");
    }
    close(&mut w, "UnitDefinitions");

    open(&mut w, "TypeDefinitions", &[]);
    for ty in ENUM_TYPES {
        open(
            &mut w,
            "SimpleType",
            &[("name", s(ty.name)), ("description", s(ty.description))],
        );
        open(&mut w, "Enumeration", &[]);
        enumeration_items(&mut w, ty.items);
        close(&mut w, "Enumeration");
        close(&mut w, "SimpleType");
    }
    close(&mut w, "TypeDefinitions");
    log_categories_and_default_experiment(&mut w);

    open(&mut w, "ModelVariables", &[]);
    for v in &variables {
        let (causality, variability) = match (v.causality, v.kind) {
            (Causality::Parameter, _) => ("parameter", "fixed"),
            (Causality::Input, _) => ("input", "continuous"),
            (Causality::Output, Kind::Real { .. }) => ("output", "continuous"),
            (Causality::Output, _) => ("output", "discrete"),
            (Causality::Local, _) => ("local", "continuous"),
        };
        let mut attributes = vec![
            ("name", s(v.name)),
            ("valueReference", v.value_reference().to_string()),
            ("description", s(v.description)),
            ("causality", s(causality)),
            ("variability", s(variability)),
        ];
        if v.causality == Causality::Parameter {
            attributes.push(("initial", s("exact")));
        }
        open(&mut w, "ScalarVariable", &attributes);
        match v.kind {
            Kind::Real {
                start,
                unit,
                min,
                max,
            } => {
                let mut a = Vec::new();
                a.extend(unit.filter(|u| *u != "1").map(|unit| ("unit", s(unit))));
                real_limits(&mut a, (min, max, start));
                if let Sources::Derivative(state, _) = v.sources {
                    let index = variables.iter().position(|s| s.var == state);
                    a.push((
                        "derivative",
                        (index.expect("a state of this FMU") + 1).to_string(),
                    ));
                }
                empty(&mut w, "Real", &a);
            }
            Kind::Integer { start } => {
                let a: Vec<_> = start
                    .map(|v| ("start", v.to_string()))
                    .into_iter()
                    .collect();
                empty(&mut w, "Integer", &a);
            }
            Kind::Boolean { start } => {
                let a: Vec<_> = start
                    .map(|v| ("start", v.to_string()))
                    .into_iter()
                    .collect();
                empty(&mut w, "Boolean", &a);
            }
            Kind::Enumeration {
                declared_type,
                start,
            } => {
                empty(
                    &mut w,
                    "Enumeration",
                    &[
                        ("declaredType", s(declared_type)),
                        ("start", start.to_string()),
                    ],
                );
            }
            Kind::String { start } => empty(&mut w, "String", &[("start", s(start))]),
        }
        close(&mut w, "ScalarVariable");
    }
    close(&mut w, "ModelVariables");

    // ModelStructure refers to variables by their 1-based position in ModelVariables.
    let index_of = |var: Var| variables.iter().position(|v| v.var == var).map(|i| i + 1);
    open(&mut w, "ModelStructure", &[]);
    for (section, phase, unknowns) in structure(fmu, &variables) {
        if unknowns.is_empty() && section == "Derivatives" {
            continue;
        }
        open(&mut w, section, &[]);
        for v in unknowns {
            let index = index_of(v.var).expect("an unknown of this FMU");
            let mut attributes = vec![("index", index.to_string())];
            attributes.extend(dependency_attributes(
                &dependencies(fmu, v.var, phase),
                |var| index_of(var).expect("a known of this FMU").to_string(),
            ));
            empty(&mut w, "Unknown", &attributes);
        }
        close(&mut w, section);
    }
    close(&mut w, "ModelStructure");
    close(&mut w, "fmiModelDescription");
    finish(w)
}

/// ModelStructure's sections in FMI 2.0's names, each with its phase and its unknowns in
/// table order: the outputs, the derivatives (of an FMU with Model Exchange) and the initial
/// unknowns (both of those).
fn structure(fmu: Fmu, variables: &[Variable]) -> [(&'static str, Phase, Vec<Variable>); 3] {
    let outputs = || {
        variables
            .iter()
            .filter(|v| v.causality == Causality::Output)
    };
    let derivatives = || {
        variables
            .iter()
            .filter(|v| fmu.has_model_exchange() && matches!(v.sources, Sources::Derivative(..)))
    };
    let initial = variables
        .iter()
        .filter(|v| outputs().chain(derivatives()).any(|u| u.var == v.var));
    [
        (
            "Outputs",
            Phase::CommunicationPoint,
            outputs().copied().collect(),
        ),
        (
            "Derivatives",
            Phase::ContinuousTime,
            derivatives().copied().collect(),
        ),
        (
            "InitialUnknowns",
            Phase::Initialization,
            initial.copied().collect(),
        ),
    ]
}

/// The description of `fmu` and its GUID.
fn generate(fmu: Fmu) -> (String, String) {
    stamped(|guid| model_description(fmu, guid))
}

fn main() {
    println!("cargo:rerun-if-changed=src/variables.rs");
    println!("cargo:rerun-if-changed=build.rs");
    let out = std::env::var("OUT_DIR").expect("cargo sets OUT_DIR");
    let out = std::path::Path::new(&out);
    for fmu in Fmu::ALL {
        let (xml, guid) = generate(fmu);
        let identifier = fmu.model_identifier();
        let file = format!("{identifier}.modelDescription.xml");
        std::fs::write(out.join(file), xml).expect("OUT_DIR is writable");
        println!(
            "cargo:rustc-env=WMR_GUID_{}={guid}",
            identifier.to_uppercase()
        );
    }
    println!("cargo:rerun-if-changed=build/fmi3_description.rs");
    std::fs::create_dir_all(out.join("fmi3")).expect("OUT_DIR is writable");
    for fmu in Fmu::ALL {
        let (xml, token) = fmi3_description::generate(fmu);
        let identifier = fmu.model_identifier();
        let file = format!("{identifier}.modelDescription.xml");
        std::fs::write(out.join("fmi3").join(file), xml).expect("OUT_DIR is writable");
        println!(
            "cargo:rustc-env=WMR_TOKEN3_{}={token}",
            identifier.to_uppercase()
        );
    }
}
