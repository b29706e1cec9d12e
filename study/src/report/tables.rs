//! Tables 1–3 beside the paper's values with the run details, and a one-line-per-run summary
//! for scripts.
//!
//! Each scheme has three rows: ours, the paper's, and the difference (ours − paper), so the
//! columns stay those of the paper: `x_em y_em θ_em v_m ω_m τ1ma τ2ma t_s`.

use wmr_tuner::presets::Scenario;

use crate::page::Block;
use crate::paper;
use crate::runs::{ScenarioRuns, SchemeKind};
use crate::table::{Cell, Column, Format, Table};

/// The paper's eight columns: title on the pages, name in the CSV.
const COLUMNS: [(&str, &str); 8] = [
    ("x_em [m]", "x_em"),
    ("y_em [m]", "y_em"),
    ("θ_em [rad]", "theta_em"),
    ("v_m [m/s]", "v_m"),
    ("ω_m [rad/s]", "w_m"),
    ("τ1ma [N·m]", "tau1ma"),
    ("τ2ma [N·m]", "tau2ma"),
    ("t_s [s]", "t_s"),
];

fn value_columns() -> impl Iterator<Item = Column> {
    COLUMNS
        .iter()
        .map(|(title, key)| Column::new(*title, *key).right())
}

/// `table1_circle` etc.
pub fn file_stem(scenario: Scenario) -> String {
    format!("table{}_{}", paper::table_number(scenario), scenario.name())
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

/// The title, the comparison and the details: `tables/table1_circle.md` and the report's.
pub fn blocks(sr: &ScenarioRuns) -> Vec<Block> {
    vec![
        Block::Heading(3, title(sr)),
        Block::Table(comparison(sr)),
        Block::Table(details(sr)),
    ]
}

/// Ours, the paper's and the difference for every scheme. On the pages the scheme is named on
/// its first row only; the CSV names it on every row and spells the source as a key.
pub fn comparison(sr: &ScenarioRuns) -> Table {
    let mut table = Table::new(
        [
            Column::new("scheme", "scheme"),
            Column::new("source", "source"),
        ]
        .into_iter()
        .chain(value_columns())
        .collect(),
    );
    let paper_rows = paper::table(sr.scenario);
    let row = |scheme: &str, first: bool, source: Cell, values: Vec<Cell>| {
        let scheme = Cell::text(scheme);
        let scheme = if first { scheme } else { scheme.shown("") };
        [scheme, source].into_iter().chain(values).collect()
    };
    for kind in SchemeKind::ALL {
        let ours = sr.run(kind).map(|r| r.metrics.table_row());
        let values = (0..8).map(|i| Cell::fixed(ours.map(|v| v[i]), 3)).collect();
        table.push_classed(
            Some("ours"),
            row(kind.label(), true, Cell::text("ours"), values),
        );
        let Some(index) = kind.compared_with() else {
            continue;
        };
        let theirs = paper_rows[index].1;
        let source = if kind.paper_index() == Some(index) {
            Cell::text("paper")
        } else {
            Cell::text("paper").shown("paper, scheme 1")
        };
        let values = theirs
            .iter()
            .map(|v| Cell::number(*v, Format::Fixed(3)))
            .collect();
        table.push_classed(Some("paper"), row(kind.label(), false, source, values));
        let values = (0..8)
            .map(|i| match ours {
                Some(ours) => Cell::number(ours[i] - theirs[i], Format::Signed(3)),
                None => Cell::missing(),
            })
            .collect();
        let source = Cell::text("difference").shown("ours − paper");
        table.push_classed(Some("diff"), row(kind.label(), false, source, values));
    }
    table
}

fn gains_text(gains: &[f64; 5], digits: usize) -> String {
    let parts: Vec<String> = gains.iter().map(|x| format!("{x:.digits$}")).collect();
    format!("[{}]", parts.join(", "))
}

/// Gains, settling and limit flags of our runs.
fn details(sr: &ScenarioRuns) -> Table {
    let mut table = Table::new(vec![
        Column::page("scheme"),
        Column::page("controller"),
        Column::page("gains [k1, k2, k3, ρ1, ρ2]"),
        Column::page("settled"),
        Column::page("torque limits"),
        Column::page("velocity-guard steps").right(),
    ]);
    for run in &sr.runs {
        let settled = Cell::flag(run.metrics.settled, "yes", "no");
        table.push(vec![
            Cell::text(run.kind.label()),
            Cell::text(run.controller.name()),
            run.gains
                .map_or_else(Cell::missing, |g| Cell::text(gains_text(&g, 6))),
            if run.metrics.settled {
                settled
            } else {
                settled.strong()
            },
            Cell::flag(run.keeps_limits, "kept", "exceeded"),
            Cell::integer(run.metrics.guard_steps.into()),
        ]);
    }
    table
}

/// One line per scenario and run, with gains and flags, for scripts (`tables/summary.csv`).
pub fn summary(scenarios: &[ScenarioRuns]) -> Table {
    let columns = [
        "scenario",
        "scheme",
        "controller",
        "k1",
        "k2",
        "k3",
        "rho1",
        "rho2",
    ]
    .into_iter()
    .chain(COLUMNS.iter().map(|(_, key)| *key))
    .chain(["settled", "band_ratio", "keeps_limits", "guard_steps"])
    .map(Column::csv)
    .collect();
    let mut table = Table::new(columns);
    for sr in scenarios {
        for run in &sr.runs {
            let m = &run.metrics;
            let gains = run.gains.map_or([None; 5], |g| g.map(Some));
            let cells = [
                Cell::text(sr.scenario.name()),
                Cell::text(run.kind.key()),
                Cell::text(run.controller.name()),
            ]
            .into_iter()
            .chain(gains.map(|g| Cell::fixed(g, 6)))
            .chain(m.table_row().map(|v| Cell::number(v, Format::Full)))
            .chain([
                Cell::flag(m.settled, "yes", "no"),
                Cell::number(m.band_ratio, Format::Full),
                Cell::flag(run.keeps_limits, "kept", "exceeded"),
                Cell::integer(m.guard_steps.into()),
            ])
            .collect();
            table.push(cells);
        }
    }
    table
}
