//! Which gains survive a robot that is not the controller's model: every model-based scheme
//! on the sampled plants (the default uncertainty set the robust scheme was tuned on, and a
//! larger held-out set), and the plain answer to which gains a user should put on a robot.

use crate::page::Block;
use crate::runs::{PlantSet, Robustness, ScenarioRuns, SchemeKind};
use crate::table::{Cell, Column, Format, Table};

/// What the robustness table shows, before it.
pub const INTRO: &str = "Gains tuned on the nominal robot meet a real one whose mass and \
    inertia are not the controller's model of them, and whose sensors are not exact. Each \
    model-based scheme is run here on sampled plants, the controller keeping the nominal \
    model (`robot.*`) while the simulated robot (`plant.m`, `plant.J`) varies by ±10 % and the \
    measured heading and position are rounded to up to 0.002 rad and 5 mm \
    (`sensors.heading_resolution`, `sensors.position_resolution`, from 0 = exact): the \
    **tuning set** the robust scheme was tuned on (the nominal plant, the 16 corners and 8 \
    seeded random plants, 25 in all) and a **held-out set** it never saw (the same box, the \
    nominal plant, the corners and 64 random plants of another seed, 81 in all). A plant \
    *keeps the limits* when its run completes with both peak torques within the limits and \
    the velocities inside the barrier; a run that fails (the velocity barrier breaks on a \
    plant lighter than the model) counts as breaking them. The **robust scheme** minimises the \
    worst settling time over the tuning set with every limit kept on each of its plants, every \
    gain within its bounds (at most 100 by default; `docs/OPTIMIZER.md`, \"Robust tuning\" and \
    \"Decision vector and box\"; the gradient method then CMA-ES, starting from the global \
    scheme). A sensor's quantum is not monotone in its effect, so a plant between the corners \
    can break a limit the tuning set keeps: the held-out columns show how often.";

fn worst(set: &PlantSet) -> Cell {
    match set.worst_settling_time() {
        Some(t) => Cell::number(t, Format::Fixed(3)),
        None => {
            let failed = set.runs.iter().filter(|r| r.result.is_err()).count();
            Cell::missing().shown(format!("{failed} failed"))
        }
    }
}

fn keeping(set: &PlantSet, limits: [f64; 2]) -> Cell {
    let k = set.keeping(limits);
    let n = set.runs.len();
    Cell::count(k).shown(format!("{k} of {n}"))
}

/// Every scenario's rows, for `tables/robustness.csv` (and per scenario on the pages).
fn rows(sr: &ScenarioRuns, table: &mut Table, with_scenario: bool) {
    for r in &sr.robustness {
        let mut cells = Vec::new();
        if with_scenario {
            cells.push(Cell::text(sr.scenario.name()));
        }
        cells.push(Cell::text(r.kind.key()).shown(r.kind.label()));
        cells.extend(r.gains.map(|g| Cell::fixed(Some(g), 3)));
        cells.push(Cell::fixed(r.held_out.nominal_settling_time(), 3));
        cells.push(worst(&r.tuning_set));
        cells.push(keeping(&r.tuning_set, sr.limits));
        cells.push(worst(&r.held_out));
        cells.push(keeping(&r.held_out, sr.limits));
        cells.push(Cell::fixed(r.held_out.worst_torque_ratio(sr.limits), 3));
        table.push(cells);
    }
}

fn columns(with_scenario: bool) -> Vec<Column> {
    let mut columns = Vec::new();
    if with_scenario {
        columns.push(Column::new("scenario", "scenario"));
    }
    columns.push(Column::new("scheme", "scheme"));
    for gain in ["k1", "k2", "k3", "rho1", "rho2"] {
        columns.push(Column::new(gain, gain).right());
    }
    columns.extend([
        Column::new("nominal t_s [s]", "nominal_t_s").right(),
        Column::new("worst t_s, tuning set [s]", "worst_t_s_tuning_set").right(),
        Column::new(
            "plants keeping the limits, tuning set",
            "keeping_tuning_set",
        )
        .right(),
        Column::new("worst t_s, held-out [s]", "worst_t_s_held_out").right(),
        Column::new("plants keeping the limits, held-out", "keeping_held_out").right(),
        Column::new(
            "worst torque / limit, held-out",
            "worst_torque_ratio_held_out",
        )
        .right(),
    ]);
    columns
}

/// One table over all scenarios (`tables/robustness.csv`).
pub fn all_scenarios(scenarios: &[ScenarioRuns]) -> Table {
    let mut table = Table::new(columns(true));
    for sr in scenarios {
        rows(sr, &mut table, true);
    }
    table
}

/// The scheme to put on a real robot: among those that keep the limits on every held-out
/// plant, the one with the smallest worst settling time there.
pub fn recommended(sr: &ScenarioRuns) -> Option<&Robustness> {
    sr.robustness
        .iter()
        .filter(|r| r.held_out.keeping(sr.limits) == r.held_out.runs.len())
        .filter_map(|r| r.held_out.worst_settling_time().map(|t| (r, t)))
        .reduce(|best, next| if next.1 < best.1 { next } else { best })
        .map(|(r, _)| r)
}

fn gains_text(gains: &[f64; 5]) -> String {
    let parts: Vec<String> = gains.iter().map(|g| format!("{g:.4}")).collect();
    format!("[{}]", parts.join(", "))
}

/// The plain answer for one scenario, and how the robust scheme compares with the global one
/// on the tuning set (the requirement: robust worst case at most the global one's).
pub fn verdict(sr: &ScenarioRuns) -> String {
    let name = sr.scenario.name();
    let n = |r: &Robustness| r.held_out.runs.len();
    let mut text = match recommended(sr) {
        Some(r) => format!(
            "**{name}: put the {} gains `{}` on a real robot.** On every one of the {} \
             held-out plants they keep the limits and settle within {:.3} s ({:.3} s on the \
             nominal robot).",
            r.kind.label().to_lowercase(),
            gains_text(&r.gains),
            n(r),
            r.held_out.worst_settling_time().unwrap_or(f64::NAN),
            r.held_out.nominal_settling_time().unwrap_or(f64::NAN),
        ),
        None => format!(
            "**{name}: no scheme keeps the limits on every held-out plant**; see the table \
             for the share each keeps."
        ),
    };
    if let Some(global) = sr.robustness(SchemeKind::GlobalScheme) {
        let kept = global.held_out.keeping(sr.limits);
        let worst = global
            .held_out
            .worst_settling_time()
            .map_or_else(|| "fails on some plant".to_owned(), |t| format!("{t:.3} s"));
        text.push_str(&format!(
            " The global scheme, tuned on the nominal robot only, settles in {:.3} s there, \
             but its worst held-out settling time is {worst} and it keeps the limits on {kept} \
             of {} plants.",
            global.held_out.nominal_settling_time().unwrap_or(f64::NAN),
            n(global)
        ));
    }
    if let (Some(robust), Some(global)) = (
        sr.robustness(SchemeKind::Robust),
        sr.robustness(SchemeKind::GlobalScheme),
    ) {
        let (r, g) = (
            robust.tuning_set.worst_settling_time(),
            global.tuning_set.worst_settling_time(),
        );
        let met = match (r, g) {
            (Some(r), Some(g)) => r <= g,
            (Some(_), None) => true,
            _ => false,
        };
        let show = |t: Option<f64>| {
            t.map_or_else(|| "none (a run fails)".to_owned(), |t| format!("{t:.3} s"))
        };
        text.push_str(&format!(
            " On the tuning set, the robust scheme's worst settling time is {} against the \
             global scheme's {} ({}).",
            show(r),
            show(g),
            if met {
                "no worse than the global scheme's"
            } else {
                "**above the global scheme's**"
            }
        ));
    }
    text
}

/// The section's blocks after its intro: per scenario the verdict, the table and the figure.
pub fn blocks(sr: &ScenarioRuns, figure: (String, String)) -> Vec<Block> {
    let mut table = Table::new(columns(false));
    rows(sr, &mut table, false);
    vec![
        Block::Heading(3, sr.scenario.name().to_owned()),
        Block::Prose(verdict(sr)),
        Block::Table(table),
        Block::Figure {
            file: format!("figures/{}", figure.0),
            caption: figure.1,
        },
    ]
}
