//! The "Your own paths" section: per example path a table of the three schemes and a
//! trajectory figure, `tables/paths.{md,csv}` and `figures/path_<name>.svg`.

use std::path::{Path, PathBuf};

use super::plots::{path_style, trajectory_figure, Curve, Frame};
use crate::own_paths::{PathScheme, PathStudy};
use crate::page::Block;
use crate::table::{Cell, Column, Format, Table};

/// What the section is, before the tables.
pub fn intro(studies: &[PathStudy], budget: usize) -> String {
    let limits = studies.first().map_or_else(String::new, |s| {
        format!("{} / {} N·m", s.limits[0], s.limits[1])
    });
    format!(
        "The paper tunes for three ramps; a robot drives paths. `tuner/paths/` holds three \
         example paths made from waypoints by `wmr-tuner reference` (`docs/PATHS.md`): each \
         starts at the origin heading −π/2 at rest, so the paper's initial offset (robot at \
         −0.5, −0.5, −0.7) means what it means on the circle. Each is run with the circle's \
         config (its torque limits {limits}, the paper's robot and initial state) and three \
         gain sets: **the paper's scheme 1 gains of the circle** as they are; **tuned on the \
         path** by the gradient method (Algorithm 1, `docs/OPTIMIZER.md`) from those gains; \
         and the **global scheme**: CMA-ES from the same start on top of that gradient run, \
         then its polish, with a budget of {budget} simulations per path (the study's \
         `--budget`). A scheme that finds no gains keeping the torque limits says so in its \
         row. CSV: `tables/paths.csv`; every run's time series: \
         `series/path_<path>_<scheme>.csv`; the tunings' logs: `logs/<path>_*.csv`."
    )
}

/// `figures/path_<name>.svg` and its caption.
pub fn figure_name(study: &PathStudy) -> (String, String) {
    (
        format!("path_{}.svg", study.name),
        format!(
            "{}: the robot's path under each scheme, the reference dashed, the waypoints as \
             rings; a curve leaving the frame is cut at its edge",
            study.name
        ),
    )
}

/// The trajectory figure of one path.
pub fn figure(dir: &Path, study: &PathStudy) -> anyhow::Result<PathBuf> {
    let path = dir.join(figure_name(study).0);
    let reference: Vec<(f64, f64)> = study
        .runs
        .first()
        .map(|r| r.samples.iter().map(|s| (s.xd, s.yd)).collect())
        .unwrap_or_default();
    let curves: Vec<Curve> = study
        .runs
        .iter()
        .map(|run| Curve {
            label: run.scheme.label().to_owned(),
            line: path_style(run.scheme),
            points: run.samples.iter().map(|s| (s.x, s.y)).collect(),
        })
        .collect();
    let start = study
        .runs
        .first()
        .and_then(|r| r.samples.first())
        .map(|s| (s.x, s.y));
    // The path and the robot's start, with room around them: a diverging run would
    // otherwise shrink the path to a dot.
    let frame = Frame::around(reference.iter().copied().chain(start), 0.25);
    let title = format!("{}: trajectories", study.name);
    trajectory_figure(
        &path,
        &title,
        &reference,
        &curves,
        &study.waypoints,
        start,
        frame,
    )?;
    Ok(path)
}

fn gains_text(gains: &[f64; 5]) -> String {
    let parts: Vec<String> = gains.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}

/// The largest distance between the robot and the reference over the run (m).
fn worst_distance(run: &crate::own_paths::PathRun) -> f64 {
    run.samples
        .iter()
        .map(|s| (s.x - s.xd).hypot(s.y - s.yd))
        .fold(0.0, f64::max)
}

/// One path's table: per scheme the gains, the paper's eight columns, settling and limits.
pub fn table(study: &PathStudy) -> Table {
    let mut table = Table::new(vec![
        Column::new("scheme", "scheme"),
        Column::page("gains [k1, k2, k3, ρ1, ρ2]"),
        Column::csv("k1"),
        Column::csv("k2"),
        Column::csv("k3"),
        Column::csv("rho1"),
        Column::csv("rho2"),
        Column::new("t_s [s]", "t_s").right(),
        Column::new("settled", "settled"),
        Column::new("τ1ma [N·m]", "tau1ma").right(),
        Column::new("τ2ma [N·m]", "tau2ma").right(),
        Column::new("torque limits", "keeps_limits"),
        Column::new("x_em [m]", "x_em").right(),
        Column::new("y_em [m]", "y_em").right(),
        Column::new("θ_em [rad]", "theta_em").right(),
        Column::new("v_m [m/s]", "v_m").right(),
        Column::new("ω_m [rad/s]", "w_m").right(),
        Column::new("farthest from the reference [m]", "max_distance").right(),
    ]);
    for scheme in PathScheme::ALL {
        let Some(run) = study.run(scheme) else {
            let mut cells = vec![
                Cell::text(scheme.key()).shown(scheme.label()),
                Cell::text("none found").strong(),
            ];
            cells.extend((0..16).map(|_| Cell::missing()));
            table.push(cells);
            continue;
        };
        let m = &run.metrics;
        let row = m.table_row();
        let settled = Cell::flag(m.settled, "yes", "no");
        table.push(vec![
            Cell::text(scheme.key()).shown(scheme.label()),
            Cell::text(gains_text(&run.gains)),
            Cell::fixed(Some(run.gains[0]), 6),
            Cell::fixed(Some(run.gains[1]), 6),
            Cell::fixed(Some(run.gains[2]), 6),
            Cell::fixed(Some(run.gains[3]), 6),
            Cell::fixed(Some(run.gains[4]), 6),
            Cell::number(m.settling_time, Format::Fixed(3)),
            if m.settled { settled } else { settled.strong() },
            Cell::number(m.tau1_max, Format::Fixed(3)),
            Cell::number(m.tau2_max, Format::Fixed(3)),
            Cell::flag(m.keeps_limits(), "kept", "exceeded"),
            Cell::number(row[0], Format::Fixed(3)),
            Cell::number(row[1], Format::Fixed(3)),
            Cell::number(row[2], Format::Fixed(3)),
            Cell::number(row[3], Format::Fixed(3)),
            Cell::number(row[4], Format::Fixed(3)),
            Cell::number(worst_distance(run), Format::Fixed(3)),
        ]);
    }
    table
}

/// Every path's table in one CSV, a `path` column first.
pub fn all_paths(studies: &[PathStudy]) -> Table {
    Table::stack(
        Column::new("path", "path"),
        studies.iter().map(|s| (Cell::text(s.name), table(s))),
    )
}

/// One line on how each tuning went.
fn outcome(study: &PathStudy) -> String {
    let t = &study.tuning;
    let gradient = match &t.scheme1 {
        Some(_) => format!(
            "the gradient method stopped `{}` after {} iterations and {} simulations",
            t.stop, t.iterations, t.evaluations
        ),
        None => format!(
            "the gradient method found no gains keeping the torque limits (`{}` after {} \
             iterations and {} simulations)",
            t.stop, t.iterations, t.evaluations
        ),
    };
    let g = &study.global;
    format!(
        "{gradient}; CMA-ES and its polish ran {} simulations on top ({} in all).",
        g.evaluations, g.total_evaluations
    )
}

/// The section's blocks after its heading: the intro, then per path its table and figure.
pub fn blocks(studies: &[PathStudy], budget: usize) -> Vec<Block> {
    let mut blocks = vec![Block::Prose(intro(studies, budget))];
    for study in studies {
        blocks.push(Block::Heading(
            3,
            format!(
                "{} ({}; {:.1} s of path, τ1m = {} N·m, τ2m = {} N·m)",
                study.name, study.description, study.stop_time, study.limits[0], study.limits[1]
            ),
        ));
        blocks.push(Block::Table(table(study)));
        blocks.push(Block::Prose(format!("{}: {}", study.name, outcome(study))));
        let (file, caption) = figure_name(study);
        blocks.push(Block::Figure {
            file: format!("figures/{file}"),
            caption,
        });
    }
    blocks
}
