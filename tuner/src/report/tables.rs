//! Tables 1–3 beside the paper's values, as Markdown, CSV and HTML, and a one-line-per-run
//! summary CSV.
//!
//! Each scheme has three rows: ours, the paper's, and the difference (ours − paper), so the
//! columns stay those of the paper: `x_em y_em θ_em v_m ω_m τ1ma τ2ma t_s`.

use super::{ScenarioRuns, SchemeKind};
use crate::paper;
use crate::presets::Scenario;

/// Column headers of the paper's tables.
pub const COLUMNS: [&str; 8] = [
    "x_em [m]",
    "y_em [m]",
    "θ_em [rad]",
    "v_m [m/s]",
    "ω_m [rad/s]",
    "τ1ma [N·m]",
    "τ2ma [N·m]",
    "t_s [s]",
];

/// Machine-friendly column names for the CSV files.
const CSV_COLUMNS: [&str; 8] = [
    "x_em", "y_em", "theta_em", "v_m", "w_m", "tau1ma", "tau2ma", "t_s",
];

/// `table1_circle` etc.
pub fn file_stem(scenario: Scenario) -> String {
    format!("table{}_{}", paper::table_number(scenario), scenario.name())
}

/// What a table row holds.
#[derive(Clone, Copy, PartialEq)]
enum Source {
    Ours,
    /// The paper's row, with its label (the global scheme is set against scheme 1).
    Paper(&'static str),
    /// Ours − paper.
    Difference,
}

impl Source {
    /// The label in the Markdown and HTML tables.
    fn label(self) -> &'static str {
        match self {
            Source::Ours => "ours",
            Source::Paper(label) => label,
            Source::Difference => "ours − paper",
        }
    }

    /// The CSV spelling.
    fn key(self) -> &'static str {
        match self {
            Source::Ours => "ours",
            Source::Paper(_) => "paper",
            Source::Difference => "difference",
        }
    }
}

/// One table row: scheme label, source, eight values.
struct Row {
    scheme: &'static str,
    source: Source,
    values: [Option<f64>; 8],
}

fn rows(sr: &ScenarioRuns) -> Vec<Row> {
    let paper_rows = paper::table(sr.scenario);
    let mut rows = Vec::new();
    for kind in SchemeKind::ALL {
        let ours = sr.run(kind).map(|r| r.metrics.table_row());
        rows.push(Row {
            scheme: kind.label(),
            source: Source::Ours,
            values: ours.map_or([None; 8], |v| v.map(Some)),
        });
        if let Some(index) = kind.compared_with() {
            let theirs = paper_rows[index].1;
            let label = if kind.paper_index() == Some(index) {
                "paper"
            } else {
                "paper, scheme 1"
            };
            rows.push(Row {
                scheme: kind.label(),
                source: Source::Paper(label),
                values: theirs.map(Some),
            });
            let mut diff = [None; 8];
            if let Some(ours) = ours {
                for i in 0..8 {
                    diff[i] = Some(ours[i] - theirs[i]);
                }
            }
            rows.push(Row {
                scheme: kind.label(),
                source: Source::Difference,
                values: diff,
            });
        }
    }
    rows
}

fn cell(value: Option<f64>, signed: bool) -> String {
    match value {
        None => "—".to_owned(),
        // Round first so a tiny negative difference prints as +0.000, not -0.000.
        Some(v) if signed => format!("{:+.3}", (v * 1000.0).round() / 1000.0 + 0.0),
        Some(v) => format!("{v:.3}"),
    }
}

/// The table's title line.
pub fn title(sr: &ScenarioRuns) -> String {
    format!(
        "Table {}: {} trajectory (τ1m = {} N·m, τ2m = {} N·m)",
        paper::table_number(sr.scenario),
        sr.scenario.name(),
        sr.limits[0],
        sr.limits[1]
    )
}

/// The comparison table and the run details, as Markdown.
pub fn markdown(sr: &ScenarioRuns) -> String {
    let mut out = format!("### {}\n\n", title(sr));
    out.push_str(&format!("| scheme | source | {} |\n", COLUMNS.join(" | ")));
    out.push_str(&format!("|---|---|{}\n", "---:|".repeat(8)));
    for row in rows(sr) {
        let signed = row.source == Source::Difference;
        let label = if row.source == Source::Ours {
            row.scheme
        } else {
            ""
        };
        let values: Vec<String> = row.values.iter().map(|v| cell(*v, signed)).collect();
        out.push_str(&format!(
            "| {label} | {} | {} |\n",
            row.source.label(),
            values.join(" | ")
        ));
    }
    out.push('\n');
    out.push_str(&details_markdown(sr));
    out
}

/// Gains, settling and limit flags of our runs.
fn details_markdown(sr: &ScenarioRuns) -> String {
    let mut out = String::from(
        "| scheme | controller | gains [k1, k2, k3, ρ1, ρ2] | settled | torque limits | velocity-guard steps |\n|---|---|---|---|---|---:|\n",
    );
    for run in &sr.runs {
        let gains = run.gains.map_or("—".to_owned(), |g| {
            let parts: Vec<String> = g.iter().map(|x| format!("{x:.6}")).collect();
            format!("[{}]", parts.join(", "))
        });
        out.push_str(&format!(
            "| {} | {} | {} | {} | {} | {} |\n",
            run.kind.label(),
            run.controller.name(),
            gains,
            if run.metrics.settled { "yes" } else { "**no**" },
            if run.keeps_limits { "kept" } else { "exceeded" },
            run.metrics.guard_steps
        ));
    }
    out
}

/// The comparison table as CSV (full precision; the difference rows are ours − paper).
pub fn csv(sr: &ScenarioRuns) -> String {
    let mut out = format!("scheme,source,{}\n", CSV_COLUMNS.join(","));
    for row in rows(sr) {
        let source = row.source.key();
        let values: Vec<String> = row
            .values
            .iter()
            .map(|v| v.map_or(String::new(), |v| v.to_string()))
            .collect();
        out.push_str(&format!("{},{source},{}\n", row.scheme, values.join(",")));
    }
    out
}

/// The comparison table as an HTML `<table>`.
pub fn html(sr: &ScenarioRuns) -> String {
    let mut out = String::from("<table>\n<thead><tr><th>scheme</th><th>source</th>");
    for c in COLUMNS {
        out.push_str(&format!("<th>{}</th>", escape(c)));
    }
    out.push_str("</tr></thead>\n<tbody>\n");
    for row in rows(sr) {
        let signed = row.source == Source::Difference;
        let class = match row.source {
            Source::Ours => "ours",
            Source::Paper(_) => "paper",
            Source::Difference => "diff",
        };
        let label = if row.source == Source::Ours {
            row.scheme
        } else {
            ""
        };
        out.push_str(&format!(
            "<tr class=\"{class}\"><td>{}</td><td>{}</td>",
            escape(label),
            escape(row.source.label())
        ));
        for v in row.values {
            out.push_str(&format!("<td>{}</td>", cell(v, signed)));
        }
        out.push_str("</tr>\n");
    }
    out.push_str("</tbody>\n</table>\n");
    out
}

/// One line per scenario and run, with gains and flags, for scripts.
pub fn summary_csv(scenarios: &[ScenarioRuns]) -> String {
    let mut out = format!(
        "scenario,scheme,controller,k1,k2,k3,rho1,rho2,{},settled,band_ratio,keeps_limits,guard_steps\n",
        CSV_COLUMNS.join(",")
    );
    for sr in scenarios {
        for run in &sr.runs {
            let gains: Vec<String> = match run.gains {
                Some(g) => g.iter().map(|x| x.to_string()).collect(),
                None => vec![String::new(); 5],
            };
            let values: Vec<String> = run
                .metrics
                .table_row()
                .iter()
                .map(|x| x.to_string())
                .collect();
            out.push_str(&format!(
                "{},{},{},{},{},{},{},{},{}\n",
                sr.scenario.name(),
                run.kind.key(),
                run.controller.name(),
                gains.join(","),
                values.join(","),
                run.metrics.settled,
                run.metrics.band_ratio,
                run.keeps_limits,
                run.metrics.guard_steps
            ));
        }
    }
    out
}

/// Minimal HTML escaping for text content.
pub fn escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}
