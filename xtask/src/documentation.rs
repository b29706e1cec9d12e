//! `documentation/index.html` inside the FMU: what it is, the equations in brief, and the
//! variables, rendered from the same table as modelDescription.xml.

use wmr_tracking::fmi2::variables::{Causality, Kind, VARIABLES};

fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

fn row(name: &str, causality: Causality, kind: &Kind, description: &str) -> String {
    let causality = match causality {
        Causality::Parameter => "parameter",
        Causality::Input => "input",
        Causality::Output => "output",
    };
    let (ty, start, unit) = match kind {
        Kind::Real { start, unit, .. } => {
            ("Real", start.map(|s| format!("{s}")), unit.unwrap_or(""))
        }
        Kind::Integer { start } => ("Integer", start.map(|s| s.to_string()), ""),
        Kind::Boolean { start } => ("Boolean", start.map(|s| s.to_string()), ""),
        Kind::Enumeration {
            declared_type,
            start,
        } => (*declared_type, Some(start.to_string()), ""),
    };
    format!(
        "<tr><td><code>{}</code></td><td>{causality}</td><td>{ty}</td><td>{}</td><td>{}</td><td>{}</td></tr>\n",
        escape(name),
        start.unwrap_or_default(),
        escape(unit),
        escape(description)
    )
}

/// The page.
pub fn index_html() -> String {
    let rows: String = VARIABLES
        .iter()
        .map(|v| row(v.name, v.causality, &v.kind, v.description))
        .collect();
    format!(
        r#"<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>WmrTracking FMU</title>
<style>body{{font-family:sans-serif;max-width:60em;margin:2em auto}}td,th{{padding:2px 8px;border-bottom:1px solid #ddd}}code{{white-space:nowrap}}</style>
</head><body>
<h1>WmrTracking</h1>
<p>An FMI 2.0 Co-Simulation FMU of a differential-drive robot tracking a reference trajectory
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
