//! The report's "The integrator": each scheme's settling time and peak torques under the
//! Co-Simulation FMU's Euler step and under CVODE through Model Exchange.

use crate::integrator::Integrator;
use crate::page::Block;
use crate::table::{Cell, Column, Format, Table};

const INTRO: &str = "The study's figures come from the Co-Simulation FMU, which integrates the \
    robot by its own explicit Euler step at `step_size` (0.01 s). Here every scheme above runs \
    again through the FMU's Model Exchange interface under fmpy's CVODE (relative tolerance \
    1e-8), the controller still sampled at 0.01 s (docs/MODEL_EXCHANGE.md): how far the \
    settling time and the peak torques move, and whether each scheme still keeps its torque \
    limit. The Co-Simulation column is run again through fmpy and must equal the study's own \
    figure exactly. CSV: `tables/integrator.csv`.";

/// The section's blocks (its heading is the page's).
pub fn blocks(integrator: &Integrator) -> Vec<Block> {
    let Integrator::Ran { rows, headline } = integrator else {
        return vec![Block::Prose(
            "Not run: `wmr-study reproduce --python PATH` runs it through the Python driver \
             (fmpy's CVODE), as `scripts/reproduce.sh` does."
                .to_owned(),
        )];
    };
    let mut table = Table::new(vec![
        Column::new("scenario", "scenario"),
        Column::new("scheme", "scheme"),
        Column::new("t_s Euler [s]", "t_s_cs").right(),
        Column::new("t_s CVODE [s]", "t_s_cvode").right(),
        Column::new("Δt_s [s]", "delta_t_s").right(),
        Column::new("τ1ma Euler / CVODE [N·m]", "tau1").right(),
        Column::new("τ2ma Euler / CVODE [N·m]", "tau2").right(),
        Column::new("limit [N·m]", "limit").right(),
        Column::new("keeps it: Euler / CVODE", "keeps"),
    ]);
    let yes = |kept: bool| if kept { "yes" } else { "no" };
    for row in rows {
        let [euler, cvode] = row.settling_time;
        table.push(vec![
            Cell::text(row.scenario.as_str()),
            Cell::text(row.scheme.as_str()),
            Cell::number(euler, Format::Fixed(3)),
            Cell::number(cvode, Format::Fixed(3)),
            Cell::number(cvode - euler, Format::Signed(3)),
            Cell::text(format!("{:.4} / {:.4}", row.tau1_max[0], row.tau1_max[1])),
            Cell::text(format!("{:.4} / {:.4}", row.tau2_max[0], row.tau2_max[1])),
            Cell::number(row.limit, Format::Fixed(0)),
            Cell::text(format!(
                "{} / {}",
                yes(row.keeps_limit[0]),
                yes(row.keeps_limit[1])
            )),
        ]);
    }
    vec![
        Block::Prose(INTRO.to_owned()),
        Block::Table(table),
        Block::Prose(format!("**{headline}**")),
    ]
}
