//! `documentation/index.html` inside the FMU: what it is, the equations in brief, and the
//! variables, rendered from the same table as modelDescription.xml.

use wmr_tracking::fmi2::variables::{table, Causality, Fmu, Kind, Variable, VARIABLES};

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// The columns both tables show: causality, type, start value and unit ("" when none).
struct Columns {
    causality: &'static str,
    ty: &'static str,
    start: String,
    unit: &'static str,
}

fn columns(v: &Variable) -> Columns {
    let causality = match v.causality {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    };
    let (ty, start, unit) = match &v.kind {
        Kind::Real { start, unit, .. } => {
            ("Real", start.map(|s| format!("{s}")), unit.unwrap_or(""))
        }
        Kind::Integer { start } => ("Integer", start.map(|s| s.to_string()), ""),
        Kind::Boolean { start } => ("Boolean", start.map(|s| s.to_string()), ""),
        Kind::Enumeration {
            declared_type,
            start,
        } => (*declared_type, Some(start.to_string()), ""),
        Kind::String { start } => ("String", Some(format!("\"{start}\"")), ""),
    };
    Columns {
        causality,
        ty,
        start: start.unwrap_or_default(),
        unit: if unit == "1" { "" } else { unit },
    }
}

fn row(v: &Variable) -> String {
    let c = columns(v);
    format!(
        "<tr><td><code>{}</code></td><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        escape(v.name),
        c.causality,
        c.ty,
        c.start,
        escape(c.unit),
        escape(v.description)
    )
}

/// What a split FMU is, for its page (empty for WmrTracking).
fn split_note(fmu: Fmu) -> &'static str {
    match fmu {
        Fmu::Tracking => "",
        Fmu::Controller => {
            "<p><strong>This is WmrController: the controller of WmrTracking alone.</strong> \
             Inputs: the measured state <code>x</code>, <code>y</code>, <code>theta</code>, \
             <code>v</code>, <code>w</code>; outputs: <code>tau1</code>, <code>tau2</code>, \
             the errors, the reference and the metrics, computed from the inputs last set \
             (direct feedthrough). Wired to WmrPlant at <code>step_size</code>, plant outputs \
             first, it reproduces WmrTracking bit for bit.</p>\n"
        }
        Fmu::Plant => {
            "<p><strong>This is WmrPlant: the robot of WmrTracking alone.</strong> Inputs: \
             <code>tau1</code>, <code>tau2</code>; outputs: <code>x</code>, <code>y</code>, \
             <code>theta</code>, <code>v</code>, <code>w</code> (no direct feedthrough).</p>\n"
        }
    }
}

/// The page of `fmu`.
pub fn index_html(fmu: Fmu) -> String {
    let rows: String = table(fmu).map(|v| row(&v)).collect();
    let identifier = fmu.model_identifier();
    let note = split_note(fmu);
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>{identifier} FMU</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}td,th{{padding:2px 8px;border-bottom:1px solid #ddd}}code{{white-space:nowrap}}</style>
</head><body>
<h1>{identifier}</h1>
{note}<p>An FMI 2.0 Co-Simulation FMU of a differential-drive robot tracking a reference trajectory
under velocity and torque limits, after Luo, Hou, Li, Lu and Yang, <em>A model-based parameter
optimization control strategy for trajectory tracking with torque and velocity constraints</em>.
Three controllers: the paper's model-based controller (eqs. 5, 17&ndash;29, with a discrete-time
velocity guard), Kanayama backstepping and fast terminal sliding mode (both with a deadbeat
velocity servo).</p>
<h2>Equations in brief</h2>
<ul>
<li>Kinematics: x&#775; = &minus;v sin&theta;, y&#775; = v cos&theta;, &theta;&#775; = &omega; (heading from the y axis).</li>
<li>Dynamics: v&#775; = (&tau;1 + &tau;2)/(m r), &omega;&#775; = (&tau;1 &minus; &tau;2) l/(J r); torques from the commanded accelerations by the inverse dynamics (32).</li>
<li>Reference: the same unicycle with vd = vd0 + vd1&middot;t, &omega;d = &omega;d0 + &omega;d1&middot;t, or the inputs.</li>
<li>Errors in the robot frame (6): xe, ye, &theta;e (wrapped to (&minus;&pi;, &pi;]).</li>
<li>Fixed-step explicit Euler at <code>step_size</code>; the sample at t<sub>j</sub> is the state and the torque computed from it.</li>
<li>Metrics over all samples: maxima of |xe|, |ye|, |&theta;e|, |v|, |&omega;|, |&tau;1|, |&tau;2| and the 2&nbsp;% settling time (band fixed by the initial error, last entry interpolated).</li>
</ul>
<h2>Using it</h2>
<p>One <code>fmi2DoStep(0, 80)</code> runs the whole 80&nbsp;s study; any communication grid gives the same metrics
(outputs hold the last internal sample). A diverging run returns fmi2Discard with
<code>fmi2Terminated</code> true. Parameters are validated at <code>fmi2ExitInitializationMode</code>;
errors are logged (category <code>logStatusError</code>) even with logging off.</p>
<h2>Variables</h2>
<table><tr><th>name</th><th>causality</th><th>type</th><th>start</th><th>unit</th><th>description</th></tr>
{rows}</table>
</body></html>
"#
    )
}

/// Markers around the generated variables table in docs/VARIABLES.md.
pub const TABLE_START: &str = "<!-- variables:start (generated by `cargo xtask codegen`) -->";
/// End marker.
pub const TABLE_END: &str = "<!-- variables:end -->";

/// The variables table of docs/VARIABLES.md, in Markdown.
pub fn variables_table() -> String {
    let mut table = String::from(
        "| name | causality | type | start | unit | description |\n|---|---|---|---|---|---|\n",
    );
    for v in VARIABLES {
        let c = columns(v);
        table.push_str(&format!(
            "| `{}` | {} | {} | {} | {} | {} |\n",
            v.name,
            c.causality,
            c.ty,
            c.start,
            c.unit,
            v.description.replace('|', "\\|")
        ));
    }
    table
}

/// `page` with its generated section replaced by the current table.
pub fn refresh_variables_page(page: &str) -> Option<String> {
    let start = page.find(TABLE_START)? + TABLE_START.len();
    let end = page.find(TABLE_END)?;
    Some(format!(
        "{}\n{}{}",
        &page[..start],
        variables_table(),
        &page[end..]
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn variables_page_is_fresh() {
        let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../docs/VARIABLES.md");
        let page = std::fs::read_to_string(path).expect("docs/VARIABLES.md exists");
        let fresh = refresh_variables_page(&page).expect("docs/VARIABLES.md has the markers");
        assert!(
            fresh == page,
            "docs/VARIABLES.md's table is stale: run `cargo xtask codegen`"
        );
    }
}
