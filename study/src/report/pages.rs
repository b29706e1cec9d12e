//! The report page (`report.md`, and `index.html` from the same blocks): the summary, the
//! tables, the figures, what the optimiser did, and why our numbers differ from the paper's.

use super::plots::{bar_figure_names, robustness_figure_name, scenario_figure_names};
use super::{global, integrator, own_paths, robustness, tables};
use crate::page::Block;
use crate::paper;
use crate::runs::{Reproduction, ScenarioRuns, SchemeKind};

/// The page's title.
pub const TITLE: &str = "Reproduction of the paper's Tables 1–3 and Figures 2–10";

/// What the global methods are, before their table.
const GLOBAL_INTRO: &str = "The paper's gradient descent stops in the first local optimum it \
    meets; the paper names global optimisation as future work. From the same default gains, \
    `wmr-study reproduce` also runs two global methods (`docs/OPTIMIZER.md`, \"Global \
    methods\") under exactly the same constraints (the exact `tau_max <= limit` test, \
    `k2 >= 1`, positive gains): a **multi-start** of the gradient method from seeded random \
    points around the defaults, and **CMA-ES** on a penalised objective in log coordinates \
    followed by a gradient polish. Each builds on the gradient run from the defaults and \
    returns the best feasible point it knows, so it can never do worse than scheme 1. \
    \"Simulations\" counts every FMU run: the gradient run's, plus the global method's (at most \
    its budget). The **global scheme** is the best of all of them, and the row the paper's \
    tables gain.";

/// Why our numbers are not the paper's (MODEL.md), as Markdown list items.
const DIFFERENCES: &[&str] = &[
    "**Unspecified baselines.** The paper names backstepping and fast terminal sliding mode \
     control but gives no equations. We use Kanayama's kinematic law (c1 = c2 = 5) and a fast \
     terminal sliding mode law (α = 2, β = 1, p/q = 83/85), both followed through a one-step \
     (deadbeat) velocity servo and the inverse dynamics (MODEL.md §5). Their torques are hundreds \
     of N·m as in the paper, but not the paper's exact values.",
    "**Misprinted C_i corrected.** The paper prints `C = cm2 + 1/(1/(cm1 − cm2))`, which equals \
     `cm1` and makes the minimiser jump; we use `C = cm2 + 1/(cm1 − cm2)`, the point where the \
     barrier minimiser leaves the kink at `cm2` (MODEL.md §4).",
    "**Settling-time rule.** The paper only says \"2 % error band\". Our band is 2 % of the \
     initial error (xe and ye share one band, θe has its own), and t_s is the last exit from \
     it, linearly interpolated, so it varies continuously with the gains (MODEL.md §6). A run \
     still outside its band at 80 s is unsettled and reported with t_s = 80 s.",
    "**Velocity guard.** The barrier is only defined for |u| < cm1, and an explicit Euler step \
     can jump across it (the paper's own Table 3 reports ω_m = 2.115 rad/s with ω_cm1 = 1). \
     The model limits the acceleration so the next velocity stays inside the limit and counts \
     the steps where this bites (\"velocity-guard steps\" above).",
    "**Torque at t = 0.** The torque reported at t = 0 is the controller's first command, which \
     counts in τ1ma and τ2ma; the paper's τ(0) = 0 is only its algorithm's array initialiser.",
    "**The optimiser.** The paper does not say how Algorithm 1 keeps the torque limit, nor its \
     step size or stopping rule. Ours is `docs/OPTIMIZER.md`: gradient descent in log \
     coordinates with central differences, a feasibility-restoring phase, projection off \
     near-active torque constraints, an Armijo line search that accepts only feasible points, \
     and the objective t_s + ln(max(1, band ratio)) so an unsettled run still has a slope. \
     Gradient descent stops in a local optimum, so optimal schemes found from the same start \
     by another method can differ a lot: the global scheme shows how much.",
    "**The paper's own figures.** Some cannot all hold at once (for example a 1.14 s settling \
     time of θe from −0.87 rad with ω_m = 0.085 rad/s in Table 3). The reference row \
     \"Paper's scheme 1 gains\" runs the paper's reported gains through our FMU: where it does \
     not reproduce the paper's row either, the difference lies in the model, not the optimiser.",
];

fn summary_lines(sr: &ScenarioRuns) -> Vec<String> {
    let mut lines = Vec::new();
    let limit = format!("{} / {} N·m", sr.limits[0], sr.limits[1]);
    let describe = |kind: SchemeKind| -> String {
        match sr.run(kind) {
            None => "not available (no feasible point was found)".to_owned(),
            Some(r) => {
                let m = &r.metrics;
                format!(
                    "t_s = {:.3} s{}, peak torques {:.3} / {:.3} N·m ({} the limits {limit})",
                    m.settling_time,
                    if m.settled { "" } else { " (**not settled**)" },
                    m.tau1_max,
                    m.tau2_max,
                    if r.keeps_limits {
                        "keeps"
                    } else {
                        "**exceeds**"
                    },
                )
            }
        }
    };
    lines.push(format!(
        "model-based, paper's default gains: {}",
        describe(SchemeKind::ModelBased)
    ));
    lines.push(format!(
        "optimal scheme 1: {}",
        describe(SchemeKind::Scheme1)
    ));
    let scheme2 = match (sr.run(SchemeKind::Scheme2), &sr.tuning.scheme2_search) {
        (None, Some(search)) => format!(
            "**infeasible**: none of the {} floor/ceil corners of scheme 1 on the 0.1 grid \
             keeps the limits and settles, so there is no scheme 2",
            search.corners
        ),
        (_, Some(search)) => format!(
            "{}; reached from the best of the {} (of {}) corners that keep the limits in {} \
             descent moves ({} simulations)",
            describe(SchemeKind::Scheme2),
            search.feasible_corners,
            search.corners,
            search.moves,
            search.evaluations
        ),
        (_, None) => describe(SchemeKind::Scheme2),
    };
    lines.push(format!(
        "optimal scheme 2 (the best point of the 0.1 grid that keeps every limit): {scheme2}"
    ));
    lines.push(format!(
        "optimal scheme 2 rounded as the paper (scheme 1 rounded to 0.1): {}",
        describe(SchemeKind::Scheme2Rounded)
    ));
    lines.push(format!(
        "paper's scheme 1 gains through our FMU: {}",
        describe(SchemeKind::PaperScheme1)
    ));
    lines.push(format!(
        "global scheme (best of the gradient method, multi-start and CMA-ES; {} simulations): {}",
        sr.global_evaluations(),
        describe(SchemeKind::GlobalScheme)
    ));
    lines.push(format!(
        "global scheme against the paper: {}",
        global::verdict(sr).1
    ));
    let t = &sr.tuning;
    lines.push(format!(
        "optimiser: stopped `{}` after {} iterations and {} simulations ({:.2} s on {} threads){}",
        t.stop,
        t.iterations,
        t.evaluations,
        t.elapsed.as_secs_f64(),
        t.threads,
        if t.failed_runs > 0 {
            format!("; {} runs diverged and counted as J = ∞", t.failed_runs)
        } else {
            String::new()
        }
    ));
    let verdict = match sr.scheme1_improves() {
        Some(true) => {
            "**yes**: scheme 1 keeps the torque limits and settles faster than the \
             model-based controller with the paper's default gains"
        }
        Some(false) => {
            "**no**: scheme 1 does not both keep the limits and settle faster than the \
             default gains"
        }
        None => "**no**: no feasible scheme 1",
    };
    lines.push(format!("outcome requirement: {verdict}"));
    lines
}

/// Files of a figure list as page blocks, relative to the output directory.
fn figures(names: Vec<(String, String)>) -> impl Iterator<Item = Block> {
    names.into_iter().map(|(file, caption)| Block::Figure {
        file: format!("figures/{file}"),
        caption,
    })
}

/// What the output directory holds.
const FILES: &str = "\
- `tables/table1_circle.{md,csv}`, `tables/table2_spiral.{md,csv}`, \
  `tables/table3_parabolic.{md,csv}`: the comparison tables
- `tables/summary.csv`: one line per scenario and scheme, with gains and flags
- `tables/global.{md,csv}`: the global methods against the gradient method and the paper
- `tables/paths.{md,csv}`: the example paths under each scheme (\"Your own paths\")
- `series/path_<path>_<scheme>.csv`: their time series
- `logs/<path>_{iterations,cmaes}.csv`: their tunings
- `tables/robustness.csv`: every model-based scheme on the sampled plants (tuning and \
  held-out sets)
- `tables/integrator.{md,csv}`: every scheme under CVODE beside the Euler step (\"The \
  integrator\", with `--python`)
- `series/<scenario>_<scheme>.csv`: every time series \
  (t x y theta xd yd thetad xe ye thetae v w tau1 tau2)
- `logs/<scenario>_iterations.csv`: every optimiser iteration
- `logs/<scenario>_<multistart|cmaes>.csv`: every generation and iteration of the global searches
- `logs/<scenario>_robust_{iterations,cmaes}.csv`: the same for the robust scheme's tuning
- `figures/*.svg`: the figures above";

/// The report, as blocks for both `report.md` and `index.html`.
pub fn blocks(r: &Reproduction) -> Vec<Block> {
    let heading = |level: u8, text: &str| Block::Heading(level, text.to_owned());
    let mut blocks = vec![
        heading(1, TITLE),
        Block::Prose(format!(
            "Produced by `wmr-study reproduce` in {:.1} s from the FMU `{}` (GUID `{}`), which \
             is driven like any FMI 2.0 Co-Simulation tool would drive it. The paper's values \
             are copied from its tables (MODEL.md §8); every other number is a simulation.",
            r.elapsed.as_secs_f64(),
            r.fmu_path,
            r.fmu_guid
        )),
        Block::Prose(
            "Contents: [summary](#summary) · [tables](#tables) · [figures](#figures) · \
             [global methods](#global-methods) · \
             [gains for a real robot](#gains-for-a-real-robot) · \
             [your own paths](#your-own-paths) · \
             [the integrator](#the-integrator) · \
             [why the numbers differ](#why-the-numbers-differ-from-the-paper) · \
             [files](#files). The same report for a browser: [index.html](index.html); \
             as Markdown: [report.md](report.md)."
                .to_owned(),
        ),
        heading(2, "Summary"),
    ];
    for sr in &r.scenarios {
        let mut text = format!(
            "**{}** (Table {}):\n\n",
            sr.scenario.name(),
            paper::table_number(sr.scenario)
        );
        for line in summary_lines(sr) {
            text.push_str(&format!("- {line}\n"));
        }
        blocks.push(Block::Prose(text));
    }
    blocks.push(heading(2, "Tables"));
    blocks.push(Block::Prose(
        "Each scheme has our row, the paper's row and the difference. \"Paper's scheme 1 gains \
         (reference)\" is not in the paper's tables: it is the paper's reported scheme 1 gains \
         simulated through our FMU. \"Global scheme\" is not in them either: the best of the \
         gradient method and the global methods from the same default gains (see \
         [global methods](#global-methods)), set against the paper's scheme 1. The paper makes \
         scheme 2 by rounding scheme 1 to one decimal, which can break a limit (scheme 1 lies \
         on the torque limit), so \"Optimal scheme 2\" is the best point of the 0.1 grid that \
         keeps every limit (the torque limits by the exact test, and settling): the 32 \
         floor/ceil combinations of scheme 1's gains, then a descent by ±0.1 per gain while \
         the settling time improves (`docs/OPTIMIZER.md`, \"Scheme 2\"). The paper's plain \
         rounding stays beside it as \"Optimal scheme 2 (rounded, as the paper)\"; both are \
         set against the paper's scheme 2. CSV versions are under `tables/`."
            .to_owned(),
    ));
    for sr in &r.scenarios {
        blocks.extend(tables::blocks(sr));
    }
    blocks.push(heading(2, "Global methods"));
    blocks.push(Block::Prose(format!(
        "{GLOBAL_INTRO} CSV: `tables/global.csv`."
    )));
    blocks.extend(global::blocks(&r.scenarios));
    blocks.push(heading(2, "Gains for a real robot"));
    blocks.push(Block::Prose(format!(
        "{} CSV: `tables/robustness.csv`.",
        robustness::INTRO
    )));
    for sr in r.scenarios.iter().filter(|sr| !sr.robustness.is_empty()) {
        blocks.extend(robustness::blocks(sr, robustness_figure_name(sr.scenario)));
    }
    blocks.push(heading(2, "Your own paths"));
    blocks.extend(own_paths::blocks(&r.paths, r.path_budget));
    blocks.push(heading(2, "The integrator"));
    blocks.extend(integrator::blocks(&r.integrator));
    blocks.push(heading(2, "Figures"));
    for sr in &r.scenarios {
        blocks.push(heading(3, sr.scenario.name()));
        blocks.extend(figures(scenario_figure_names(sr.scenario)));
    }
    blocks.push(heading(3, "Averages over the three trajectories"));
    blocks.extend(figures(bar_figure_names()));
    blocks.push(heading(2, "Why the numbers differ from the paper"));
    let items: Vec<String> = DIFFERENCES.iter().map(|item| format!("- {item}")).collect();
    blocks.push(Block::Prose(items.join("\n")));
    blocks.push(heading(2, "Files"));
    blocks.push(Block::Prose(FILES.to_owned()));
    blocks
}
