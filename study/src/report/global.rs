//! The global methods against the gradient method and the paper (issue 6): per scenario, the
//! settling time each method reached from the paper's default gains, the simulations it spent,
//! and whether the global scheme matches or beats the paper's reported scheme 1.

use wmr_tuner::global_tuning::GlobalTuning;
use wmr_tuner::metrics::Metrics;

use crate::page::Block;
use crate::paper;
use crate::runs::{ScenarioRuns, SchemeKind};
use crate::table::{Cell, Column, Format, Table};

/// Settling times this close to the paper's count as equal: it prints two decimals.
const MATCH: f64 = 0.005;

/// One line of the comparison.
struct Line {
    method: String,
    settling_time: Option<f64>,
    settled: Option<bool>,
    torques: Option<[f64; 2]>,
    keeps_limits: Option<bool>,
    /// The gradient run's simulations, then each global method's; empty for the paper.
    simulations: Vec<usize>,
    found_by: String,
    gains: Option<[f64; 5]>,
}

impl Line {
    fn from_metrics(method: String, metrics: &Metrics, keeps: bool, gains: [f64; 5]) -> Self {
        Self {
            method,
            settling_time: Some(metrics.settling_time),
            settled: Some(metrics.settled),
            torques: Some([metrics.tau1_max, metrics.tau2_max]),
            keeps_limits: Some(keeps),
            simulations: Vec::new(),
            found_by: "—".to_owned(),
            gains: Some(gains),
        }
    }

    fn empty(method: String) -> Self {
        Self {
            method,
            settling_time: None,
            settled: None,
            torques: None,
            keeps_limits: None,
            simulations: Vec::new(),
            found_by: "no feasible point".to_owned(),
            gains: None,
        }
    }
}

fn global_line(g: &GlobalTuning) -> Line {
    let method = format!(
        "{} (budget {}, seed {})",
        g.method.label(),
        g.settings.budget,
        g.settings.seed
    );
    let mut line = match &g.scheme {
        Some(s) => Line::from_metrics(method, &s.metrics, s.keeps_limits, s.gains),
        None => Line::empty(method),
    };
    line.simulations = vec![g.reference_evaluations, g.evaluations];
    if let Some(source) = g.source {
        line.found_by = source.to_string();
    }
    line
}

fn lines(sr: &ScenarioRuns) -> Vec<Line> {
    let mut lines = Vec::new();
    let t = &sr.tuning;
    let mut gradient = match &t.scheme1 {
        Some(s) => Line::from_metrics(
            "Gradient method (scheme 1)".to_owned(),
            &s.metrics,
            s.keeps_limits,
            s.gains,
        ),
        None => Line::empty("Gradient method (scheme 1)".to_owned()),
    };
    gradient.simulations = vec![t.evaluations];
    lines.push(gradient);
    lines.extend(sr.global.iter().map(global_line));
    let mut global = match sr.run(SchemeKind::GlobalScheme) {
        Some(r) => Line::from_metrics(
            "Global scheme (best of all)".to_owned(),
            &r.metrics,
            r.keeps_limits,
            r.gains.unwrap_or_default(),
        ),
        None => Line::empty("Global scheme (best of all)".to_owned()),
    };
    global.simulations = std::iter::once(t.evaluations)
        .chain(sr.global.iter().map(|g| g.evaluations))
        .collect();
    if let Some(winner) = sr.global_winner() {
        if let Some(source) = winner.source {
            global.found_by = format!("{}: {source}", winner.method.label());
        }
    }
    lines.push(global);
    let row = paper::table(sr.scenario)[3].1;
    lines.push(Line {
        method: "Paper's scheme 1 (reported)".to_owned(),
        settling_time: Some(row[7]),
        settled: Some(true),
        torques: Some([row[5], row[6]]),
        keeps_limits: Some(row[5] <= sr.limits[0] && row[6] <= sr.limits[1]),
        simulations: Vec::new(),
        found_by: "the paper's gradient descent".to_owned(),
        gains: Some(paper::scheme1_gains(sr.scenario)),
    });
    lines
}

/// Whether the global scheme matches or beats the paper's scheme 1, and the sentence saying so
/// (with the reason when it does not).
pub fn verdict(sr: &ScenarioRuns) -> (bool, String) {
    let paper_ts = paper::table(sr.scenario)[3].1[7];
    let limits = format!("{} / {} N·m", sr.limits[0], sr.limits[1]);
    let Some(global) = sr
        .run(SchemeKind::GlobalScheme)
        .filter(|r| r.keeps_limits && r.metrics.settled)
    else {
        return (
            false,
            format!(
                "**no**: no settled gains keeping the torque limits ({limits}) were found, so \
                 nothing compares with the paper's {paper_ts:.2} s"
            ),
        );
    };
    let ts = global.metrics.settling_time;
    if ts < paper_ts - MATCH {
        return (
            true,
            format!(
                "**beats** the paper's scheme 1 ({paper_ts:.2} s): {ts:.3} s keeping {limits}, \
                 {:.2} s faster",
                paper_ts - ts
            ),
        );
    }
    if ts <= paper_ts + MATCH {
        return (
            true,
            format!(
                "**matches** the paper's scheme 1 ({paper_ts:.2} s): {ts:.3} s keeping {limits}"
            ),
        );
    }
    let theirs = match sr.run(SchemeKind::PaperScheme1) {
        Some(p) if !p.keeps_limits => format!(
            "the paper's own scheme-1 gains, run through our FMU, peak at {:.3} / {:.3} N·m and \
             break these limits, so its figure belongs to a model that is not ours (see \"Why \
             the numbers differ\")",
            p.metrics.tau1_max, p.metrics.tau2_max
        ),
        Some(p) => format!(
            "the paper's own scheme-1 gains keep the limits through our FMU but settle in \
             {:.3} s there",
            p.metrics.settling_time
        ),
        None => "the paper's gains were not simulated".to_owned(),
    };
    (
        false,
        format!(
            "**does not reach** the paper's scheme 1 ({paper_ts:.2} s): the best found is \
             {ts:.3} s keeping {limits}, within the budget of the run; {theirs}. A larger \
             `--budget` or another `--seed` may find more"
        ),
    )
}

fn gains_text(gains: [f64; 5]) -> String {
    let parts: Vec<String> = gains.iter().map(|x| format!("{x:.4}")).collect();
    format!("[{}]", parts.join(", "))
}

/// One scenario's comparison. The pages combine what the CSV keeps apart (both torques, the
/// simulations as a sum, the gains as a vector), so those columns come in pairs of views.
pub fn table(sr: &ScenarioRuns) -> Table {
    let mut table = Table::new(vec![
        Column::new("method", "method"),
        Column::new("t_s [s]", "settling_time").right(),
        Column::csv("settled"),
        Column::page("τ1ma / τ2ma [N·m]").right(),
        Column::csv("tau1_max"),
        Column::csv("tau2_max"),
        Column::new("limits", "keeps_limits"),
        Column::page("simulations").right(),
        Column::csv("gradient_simulations"),
        Column::csv("global_simulations"),
        Column::csv("total_simulations"),
        Column::new("found by", "found_by"),
        Column::page("gains [k1, k2, k3, ρ1, ρ2]"),
        Column::csv("k1"),
        Column::csv("k2"),
        Column::csv("k3"),
        Column::csv("rho1"),
        Column::csv("rho2"),
    ]);
    for line in lines(sr) {
        let mut settling_time = Cell::fixed(line.settling_time, 3);
        if let (Some(t), Some(false)) = (line.settling_time, line.settled) {
            settling_time = settling_time.shown(format!("{t:.3} (unsettled)"));
        }
        let [tau1, tau2] = line.torques.map_or([None; 2], |t| t.map(Some));
        let torques = line.torques.map_or_else(Cell::missing, |[a, b]| {
            Cell::text(format!("{a:.3} / {b:.3}"))
        });
        let parts: Vec<String> = line.simulations.iter().map(usize::to_string).collect();
        let simulations = Cell::text(match parts.len() {
            0 => "not reported".to_owned(),
            1 => parts[0].clone(),
            _ => format!("{} = {}", parts.join(" + "), total(&line)),
        });
        let (gradient, global, all) = match line.simulations.split_first() {
            Some((g, rest)) => (
                Cell::count(*g),
                Cell::count(rest.iter().sum()),
                Cell::count(total(&line)),
            ),
            None => (Cell::missing(), Cell::missing(), Cell::missing()),
        };
        let flag = |value: Option<bool>, yes, no| {
            value.map_or_else(Cell::missing, |v| Cell::flag(v, yes, no))
        };
        let gains = line.gains.map_or([None; 5], |g| g.map(Some));
        let cells = [
            Cell::text(line.method),
            settling_time,
            flag(line.settled, "yes", "no"),
            torques,
            Cell::fixed(tau1, 3),
            Cell::fixed(tau2, 3),
            flag(line.keeps_limits, "kept", "exceeded"),
            simulations,
            gradient,
            global,
            all,
            Cell::text(line.found_by),
            line.gains
                .map_or_else(Cell::missing, |g| Cell::text(gains_text(g))),
        ]
        .into_iter()
        .chain(gains.map(|g| g.map_or_else(Cell::missing, |g| Cell::number(g, Format::Full))))
        .collect();
        table.push(cells);
    }
    table
}

/// Every scenario's comparison in one table, for `tables/global.csv`.
pub fn all_scenarios(scenarios: &[ScenarioRuns]) -> Table {
    Table::stack(
        Column::csv("scenario"),
        scenarios
            .iter()
            .map(|sr| (Cell::text(sr.scenario.name()), table(sr))),
    )
}

/// The comparison of every scenario with its verdict: `tables/global.md` and the report's.
pub fn blocks(scenarios: &[ScenarioRuns]) -> Vec<Block> {
    let mut blocks = Vec::new();
    for sr in scenarios {
        blocks.push(Block::Heading(3, title(sr)));
        blocks.push(Block::Table(table(sr)));
        blocks.push(Block::Prose(format!("Global scheme: {}.", verdict(sr).1)));
    }
    blocks
}

fn total(line: &Line) -> usize {
    line.simulations.iter().sum()
}

fn title(sr: &ScenarioRuns) -> String {
    format!(
        "{} (τ1m = {} N·m, τ2m = {} N·m), from the paper's default gains",
        sr.scenario.name(),
        sr.limits[0],
        sr.limits[1]
    )
}

#[cfg(test)]
mod tests {
    use std::time::Duration;

    use wmr_tuner::fmu::Controller;
    use wmr_tuner::optimizer::StopReason;
    use wmr_tuner::presets::Scenario;
    use wmr_tuner::tuning::{Scheme, Tuning};

    use super::*;
    use crate::page;
    use crate::runs::SchemeRun;

    fn metrics(settling_time: f64, tau: [f64; 2]) -> Metrics {
        Metrics {
            xe_max: 0.7,
            ye_max: 0.1,
            thetae_max: 0.9,
            v_max: 1.0,
            w_max: 0.5,
            tau1_max: tau[0],
            tau2_max: tau[1],
            settling_time,
            band_ratio: 0.5,
            settled: true,
            torque_limit_exceeded: false,
            guard_steps: 0,
        }
    }

    fn run(kind: SchemeKind, settling_time: f64, tau: [f64; 2]) -> SchemeRun {
        SchemeRun {
            kind,
            controller: Controller::ModelBased,
            gains: Some([1.0; 5]),
            metrics: metrics(settling_time, tau),
            keeps_limits: tau[0] <= 56.0 && tau[1] <= 56.0,
            samples: Vec::new(),
        }
    }

    /// The parabolic study with a global scheme settling in `global_ts`.
    fn parabolic(global_ts: f64) -> ScenarioRuns {
        let scheme = |ts| Scheme {
            gains: [1.0; 5],
            metrics: metrics(ts, [50.0, 50.0]),
            keeps_limits: true,
            robust: None,
            cases: None,
        };
        ScenarioRuns {
            scenario: Scenario::Parabolic,
            limits: [56.0, 56.0],
            stop_time: 80.0,
            runs: vec![
                run(SchemeKind::PaperScheme1, 1.416, [35.971, 57.976]),
                run(SchemeKind::GlobalScheme, global_ts, [50.0, 55.0]),
            ],
            tuning: Tuning {
                scenario: "parabolic".to_owned(),
                torque_limits: [56.0, 56.0],
                start: scheme(80.0),
                scheme1: Some(scheme(26.5)),
                scheme2: None,
                scheme2_rounded: None,
                scheme2_search: None,
                stop: StopReason::Converged,
                iterations: 13,
                evaluations: 173,
                failed_runs: 0,
                first_failure: None,
                threads: 1,
                elapsed: Duration::ZERO,
                uncertainty: None,
                plants: 1,
                cases: None,
            },
            global: Vec::new(),
            robust: None,
            robustness: Vec::new(),
        }
    }

    #[test]
    fn the_verdict_says_beats_matches_or_why_not() {
        let (reached, text) = verdict(&parabolic(1.094));
        assert!(
            reached && text.contains("**beats**") && text.contains("1.094 s"),
            "{text}"
        );
        let (reached, text) = verdict(&parabolic(1.143));
        assert!(reached && text.contains("**matches**"), "{text}");
        let (reached, text) = verdict(&parabolic(3.0));
        assert!(!reached, "{text}");
        assert!(
            text.contains("**does not reach**") && text.contains("3.000 s"),
            "{text}"
        );
        assert!(text.contains("57.976 N·m and break these limits"), "{text}");
    }

    #[test]
    fn the_table_has_a_line_per_method_and_numeric_simulations() {
        let sr = parabolic(1.094);
        let md = page::markdown(&blocks(std::slice::from_ref(&sr)));
        assert!(
            md.contains("| Gradient method (scheme 1) | 26.500 |"),
            "{md}"
        );
        assert!(
            md.contains("| Paper's scheme 1 (reported) | 1.140 |"),
            "{md}"
        );
        let csv = all_scenarios(&[sr]).csv();
        let gradient = csv.lines().nth(1).unwrap();
        assert!(gradient.contains(",173,0,173,"), "{gradient}");
    }
}
