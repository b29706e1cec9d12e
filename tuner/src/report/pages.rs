//! `report.md` and `index.html`: the tables, the figures, what the optimiser did, and why our
//! numbers differ from the paper's.

use super::{
    bar_figure_files, global, scenario_figure_files, tables, Reproduction, ScenarioRuns, SchemeKind,
};
use crate::paper;

/// What the global methods are, before their table.
const GLOBAL_INTRO: &str = "The paper's gradient descent stops in the first local optimum it \
    meets; the paper names global optimisation as future work. From the same default gains, \
    `reproduce` also runs two global methods (`docs/OPTIMIZER.md`, \"Global methods\") under \
    exactly the same constraints (the exact `tau_max <= limit` test, `k2 >= 1`, positive gains): \
    a **multi-start** of the gradient method from seeded random points around the defaults, and \
    **CMA-ES** on a penalised objective in log coordinates followed by a gradient polish. Each \
    builds on the gradient run from the defaults and returns the best feasible point it knows, \
    so it can never do worse than scheme 1. \"Simulations\" counts every FMU run: the gradient \
    run's, plus the global method's (at most its budget). The **global scheme** is the best of \
    all of them, and the row the paper's tables gain.";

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
    lines.push(format!(
        "optimal scheme 2 (scheme 1 rounded to 0.1): {}",
        describe(SchemeKind::Scheme2)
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
    let verdict = match (sr.run(SchemeKind::Scheme1), sr.run(SchemeKind::ModelBased)) {
        (Some(s1), Some(mb)) => {
            let faster = s1.metrics.settled
                && (s1.metrics.settling_time < mb.metrics.settling_time || !mb.metrics.settled);
            if s1.keeps_limits && faster {
                "**yes**: scheme 1 keeps the torque limits and settles faster than the \
                 model-based controller with the paper's default gains"
            } else {
                "**no**: scheme 1 does not both keep the limits and settle faster than the \
                 default gains"
            }
        }
        _ => "**no**: no feasible scheme 1",
    };
    lines.push(format!("outcome requirement: {verdict}"));
    lines
}

/// `report.md`.
pub fn markdown(r: &Reproduction) -> String {
    let mut out = String::from("# Reproduction of the paper's Tables 1–3 and Figures 2–10\n\n");
    out.push_str(&format!(
        "Produced by `wmr-tuner reproduce` in {:.1} s from the FMU `{}` (GUID `{}`), which is \
         driven like any FMI 2.0 Co-Simulation tool would drive it. The paper's values are \
         copied from its tables (MODEL.md §8); every other number is a simulation.\n\n",
        r.elapsed.as_secs_f64(),
        r.fmu_path,
        r.fmu_guid
    ));
    out.push_str(
        "Contents: [summary](#summary) · [tables](#tables) · [figures](#figures) · \
                  [global methods](#global-methods) · \
                  [why the numbers differ](#why-the-numbers-differ-from-the-paper) · \
                  [files](#files) · [browser view](index.html)\n\n",
    );
    out.push_str("## Summary\n\n");
    for sr in &r.scenarios {
        out.push_str(&format!(
            "**{}** (Table {}):\n\n",
            sr.scenario.name(),
            paper::table_number(sr.scenario)
        ));
        for line in summary_lines(sr) {
            out.push_str(&format!("- {line}\n"));
        }
        out.push('\n');
    }
    out.push_str("## Tables\n\n");
    out.push_str(
        "Each scheme has our row, the paper's row and the difference. \"Paper's scheme 1 gains \
         (reference)\" is not in the paper's tables: it is the paper's reported scheme 1 gains \
         simulated through our FMU. \"Global scheme\" is not in them either: the best of the \
         gradient method and the global methods from the same default gains (see \
         [global methods](#global-methods)), set against the paper's scheme 1. CSV versions are \
         under `tables/`.\n\n",
    );
    for sr in &r.scenarios {
        out.push_str(&tables::markdown(sr));
        out.push('\n');
    }
    out.push_str("## Global methods\n\n");
    out.push_str(GLOBAL_INTRO);
    out.push_str(" CSV: `tables/global.csv`.\n\n");
    out.push_str(&global::markdown(&r.scenarios));
    out.push_str("## Figures\n\n");
    for sr in &r.scenarios {
        out.push_str(&format!("### {}\n\n", sr.scenario.name()));
        for (file, caption) in scenario_figure_files(sr.scenario) {
            out.push_str(&format!("![{caption}]({file})\n\n*{caption}*\n\n"));
        }
    }
    out.push_str("### Averages over the three trajectories\n\n");
    for (file, caption) in bar_figure_files() {
        out.push_str(&format!("![{caption}]({file})\n\n*{caption}*\n\n"));
    }
    out.push_str("## Why the numbers differ from the paper\n\n");
    for item in DIFFERENCES {
        out.push_str(&format!("- {item}\n"));
    }
    out.push_str("\n## Files\n\n");
    out.push_str(
        "- `tables/table1_circle.{md,csv}`, `tables/table2_spiral.{md,csv}`, \
                  `tables/table3_parabolic.{md,csv}`: the comparison tables\n",
    );
    out.push_str(
        "- `tables/summary.csv`: one line per scenario and scheme, with gains and flags\n",
    );
    out.push_str(
        "- `tables/global.{md,csv}`: the global methods against the gradient method and the paper\n",
    );
    out.push_str(
        "- `series/<scenario>_<scheme>.csv`: every time series \
                  (t x y theta xd yd thetad xe ye thetae v w tau1 tau2)\n",
    );
    out.push_str("- `logs/<scenario>_iterations.csv`: every optimiser iteration\n");
    out.push_str(
        "- `logs/<scenario>_<multistart|cmaes>.csv`: every generation and iteration of the \
         global searches\n",
    );
    out.push_str("- `figures/*.svg`: the figures above\n");
    out
}

/// `index.html`: the same content for a browser, with the SVGs inline as images.
pub fn html(r: &Reproduction) -> String {
    let mut out = String::from(
        "<!DOCTYPE html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <title>wmr-tuner: reproduction of the paper's tables and figures</title>\n<style>\n\
         body{font-family:sans-serif;max-width:1100px;margin:2em auto;padding:0 1em;color:#222}\n\
         table{border-collapse:collapse;margin:1em 0;font-size:14px}\n\
         th,td{border:1px solid #ccc;padding:3px 8px;text-align:right}\n\
         td:first-child,td:nth-child(2),th:first-child,th:nth-child(2){text-align:left}\n\
         tr.paper td{color:#555}tr.diff td{color:#777;font-size:12px}\n\
         tr.ours{border-top:2px solid #888}\n\
         figure{margin:1.5em 0}img{max-width:100%;border:1px solid #eee}\n\
         figcaption{font-style:italic;color:#444}\n</style>\n</head>\n<body>\n",
    );
    out.push_str("<h1>Reproduction of the paper's Tables 1–3 and Figures 2–10</h1>\n");
    out.push_str(&format!(
        "<p>Produced by <code>wmr-tuner reproduce</code> in {:.1} s from the FMU <code>{}</code> \
         (GUID <code>{}</code>). The paper's values are copied from its tables; every other \
         number is a simulation. The same content as Markdown: <a href=\"report.md\">report.md</a>.</p>\n",
        r.elapsed.as_secs_f64(),
        tables::escape(&r.fmu_path),
        tables::escape(&r.fmu_guid)
    ));
    out.push_str("<h2>Summary</h2>\n");
    for sr in &r.scenarios {
        out.push_str(&format!("<h3>{}</h3>\n<ul>\n", sr.scenario.name()));
        for line in summary_lines(sr) {
            out.push_str(&format!("<li>{}</li>\n", inline_markdown(&line)));
        }
        out.push_str("</ul>\n");
    }
    out.push_str("<h2>Tables</h2>\n");
    for sr in &r.scenarios {
        out.push_str(&format!(
            "<h3>{}</h3>\n",
            tables::escape(&tables::title(sr))
        ));
        out.push_str(&tables::html(sr));
    }
    out.push_str("<h2>Global methods</h2>\n");
    out.push_str(&format!("<p>{}</p>\n", inline_markdown(GLOBAL_INTRO)));
    out.push_str(&global::html(&r.scenarios));
    out.push_str("<h2>Figures</h2>\n");
    for sr in &r.scenarios {
        out.push_str(&format!("<h3>{}</h3>\n", sr.scenario.name()));
        for (file, caption) in scenario_figure_files(sr.scenario) {
            out.push_str(&figure(&file, &caption));
        }
    }
    out.push_str("<h3>Averages over the three trajectories</h3>\n");
    for (file, caption) in bar_figure_files() {
        out.push_str(&figure(&file, &caption));
    }
    out.push_str("<h2>Why the numbers differ from the paper</h2>\n<ul>\n");
    for item in DIFFERENCES {
        out.push_str(&format!("<li>{}</li>\n", inline_markdown(item)));
    }
    out.push_str("</ul>\n</body>\n</html>\n");
    out
}

fn figure(file: &str, caption: &str) -> String {
    let caption = tables::escape(caption);
    format!(
        "<figure><a href=\"{file}\"><img src=\"{file}\" alt=\"{caption}\"></a>\
         <figcaption>{caption}</figcaption></figure>\n"
    )
}

/// Escapes text and renders the `**bold**` and `` `code` `` of the summary lines.
pub(super) fn inline_markdown(text: &str) -> String {
    let mut out = String::new();
    let mut bold = false;
    let mut code = false;
    let escaped = tables::escape(text);
    let mut rest = escaped.as_str();
    while !rest.is_empty() {
        if let Some(tail) = rest.strip_prefix("**") {
            out.push_str(if bold { "</strong>" } else { "<strong>" });
            bold = !bold;
            rest = tail;
        } else if let Some(tail) = rest.strip_prefix('`') {
            out.push_str(if code { "</code>" } else { "<code>" });
            code = !code;
            rest = tail;
        } else {
            let c = rest.chars().next().expect("not empty");
            out.push(c);
            rest = &rest[c.len_utf8()..];
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inline_markdown_renders_bold_and_code() {
        assert_eq!(
            inline_markdown("**no**: see `a < b`"),
            "<strong>no</strong>: see <code>a &lt; b</code>"
        );
    }
}
