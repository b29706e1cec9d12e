//! The outputs of `reproduce`: what was run (the data model below) and where it is written —
//! Tables 1–3 as Markdown and CSV beside the paper's values, the global methods' comparison,
//! one time-series CSV per scenario and scheme, SVG figures in the manner of the paper's
//! Figures 2–10, and `report.md` / `index.html` linking everything.

mod global;
mod pages;
mod plots;
mod tables;

use std::path::{Path, PathBuf};
use std::time::Duration;

use anyhow::Context;
use plotters::style::RGBColor;

use crate::fmu::Controller;
use crate::global_tuning::GlobalTuning;
use crate::metrics::Metrics;
use crate::presets::Scenario;
use crate::series::{self, Sample};
use crate::tuning::Tuning;

/// The schemes of a scenario, in table order.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum SchemeKind {
    Backstepping,
    SlidingMode,
    ModelBased,
    Scheme1,
    Scheme2,
    /// The paper's reported scheme 1 gains, simulated through the FMU (an extra reference row).
    PaperScheme1,
    /// The best of the gradient method and the global methods from the same start (issue 6).
    GlobalScheme,
}

impl SchemeKind {
    /// The five schemes of the paper's tables, the reference row, then the global scheme.
    pub const ALL: [SchemeKind; 7] = [
        SchemeKind::Backstepping,
        SchemeKind::SlidingMode,
        SchemeKind::ModelBased,
        SchemeKind::Scheme1,
        SchemeKind::Scheme2,
        SchemeKind::PaperScheme1,
        SchemeKind::GlobalScheme,
    ];

    /// File-name-safe identifier.
    pub fn key(self) -> &'static str {
        match self {
            SchemeKind::Backstepping => "backstepping",
            SchemeKind::SlidingMode => "sliding_mode",
            SchemeKind::ModelBased => "model_based",
            SchemeKind::Scheme1 => "scheme1",
            SchemeKind::Scheme2 => "scheme2",
            SchemeKind::PaperScheme1 => "paper_scheme1_gains",
            SchemeKind::GlobalScheme => "global_scheme",
        }
    }

    /// Row label.
    pub fn label(self) -> &'static str {
        match self {
            SchemeKind::Backstepping => "Backstepping",
            SchemeKind::SlidingMode => "Sliding mode",
            SchemeKind::ModelBased => "Model-based",
            SchemeKind::Scheme1 => "Optimal scheme 1",
            SchemeKind::Scheme2 => "Optimal scheme 2",
            SchemeKind::PaperScheme1 => "Paper's scheme 1 gains (reference)",
            SchemeKind::GlobalScheme => "Global scheme",
        }
    }

    /// The paper's row for this scheme, if it has one (the reference row and the global
    /// scheme have none).
    pub fn paper_index(self) -> Option<usize> {
        match self {
            SchemeKind::Backstepping => Some(0),
            SchemeKind::SlidingMode => Some(1),
            SchemeKind::ModelBased => Some(2),
            SchemeKind::Scheme1 => Some(3),
            SchemeKind::Scheme2 => Some(4),
            SchemeKind::PaperScheme1 | SchemeKind::GlobalScheme => None,
        }
    }

    /// The paper's row this scheme is compared with in the tables: its own, or for the global
    /// scheme the paper's best (scheme 1).
    pub fn compared_with(self) -> Option<usize> {
        match self {
            SchemeKind::GlobalScheme => Some(3),
            other => other.paper_index(),
        }
    }

    /// Plot colour (a colour-blind-safe palette), and whether the line is dashed.
    pub fn style(self) -> (RGBColor, bool) {
        match self {
            SchemeKind::Backstepping => (RGBColor(0, 114, 178), false),
            SchemeKind::SlidingMode => (RGBColor(230, 159, 0), false),
            SchemeKind::ModelBased => (RGBColor(0, 158, 115), false),
            SchemeKind::Scheme1 => (RGBColor(213, 94, 0), false),
            SchemeKind::Scheme2 => (RGBColor(204, 121, 167), false),
            SchemeKind::PaperScheme1 => (RGBColor(110, 110, 110), true),
            SchemeKind::GlobalScheme => (RGBColor(86, 180, 233), false),
        }
    }

    /// The baselines' deadbeat servo makes hundreds of N·m at t = 0 (MODEL.md §5); they are
    /// left out when choosing a torque axis, or the model-based curves would be flat lines.
    pub fn sets_torque_axis(self) -> bool {
        !matches!(self, SchemeKind::Backstepping | SchemeKind::SlidingMode)
    }
}

/// One scheme run on one scenario.
#[derive(Clone, Debug)]
pub struct SchemeRun {
    pub kind: SchemeKind,
    pub controller: Controller,
    /// Model-based gains `[k1, k2, k3, ρ1, ρ2]`; `None` for the baselines.
    pub gains: Option<[f64; 5]>,
    /// From the single-step run, as the optimiser evaluates it.
    pub metrics: Metrics,
    pub keeps_limits: bool,
    pub samples: Vec<Sample>,
}

/// Everything run for one scenario.
#[derive(Clone, Debug)]
pub struct ScenarioRuns {
    pub scenario: Scenario,
    pub limits: [f64; 2],
    pub stop_time: f64,
    /// In [`SchemeKind::ALL`] order; schemes 1 and 2 (and the global scheme) are missing if no
    /// feasible point was found.
    pub runs: Vec<SchemeRun>,
    pub tuning: Tuning,
    /// The global methods from the same start, in [`crate::global::GlobalMethod::ALL`] order.
    pub global: Vec<GlobalTuning>,
}

impl ScenarioRuns {
    /// The run of a scheme, if it exists.
    pub fn run(&self, kind: SchemeKind) -> Option<&SchemeRun> {
        self.runs.iter().find(|r| r.kind == kind)
    }

    /// The global method whose scheme is the global scheme: the lowest `J`, the first on a tie.
    pub fn global_winner(&self) -> Option<&GlobalTuning> {
        let mut best: Option<(&GlobalTuning, f64)> = None;
        for g in &self.global {
            if let Some(s) = &g.scheme {
                let j = s.metrics.evaluation().objective();
                if best.is_none_or(|(_, b)| j < b) {
                    best = Some((g, j));
                }
            }
        }
        best.map(|(g, _)| g)
    }

    /// Simulations behind the global scheme: the gradient run and every global method's.
    pub fn global_evaluations(&self) -> usize {
        self.tuning.evaluations + self.global.iter().map(|g| g.evaluations).sum::<usize>()
    }
}

/// The whole reproduction.
#[derive(Clone, Debug)]
pub struct Reproduction {
    pub fmu_path: String,
    pub fmu_guid: String,
    pub scenarios: Vec<ScenarioRuns>,
    pub elapsed: Duration,
}

/// Whether the global scheme of a scenario matches or beats the paper's scheme 1, with the
/// report's sentence saying so (and why not, when it does not).
pub fn global_verdict(sr: &ScenarioRuns) -> (bool, String) {
    global::verdict(sr)
}

/// Writes every output under `out`; returns the files written, report first.
pub fn write_all(out: &Path, reproduction: &Reproduction) -> anyhow::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for dir in ["tables", "series", "figures"] {
        let dir = out.join(dir);
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
    }
    for sr in &reproduction.scenarios {
        let stem = tables::file_stem(sr.scenario);
        let md = out.join("tables").join(format!("{stem}.md"));
        write(&md, &tables::markdown(sr))?;
        let csv = out.join("tables").join(format!("{stem}.csv"));
        write(&csv, &tables::csv(sr))?;
        written.extend([md, csv]);
        for run in &sr.runs {
            let path =
                out.join("series")
                    .join(format!("{}_{}.csv", sr.scenario.name(), run.kind.key()));
            let file = std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            series::write_csv(&run.samples, file)
                .with_context(|| format!("cannot write {}", path.display()))?;
            written.push(path);
        }
        written.extend(plots::scenario_figures(&out.join("figures"), sr)?);
    }
    written.extend(plots::bar_figures(
        &out.join("figures"),
        &reproduction.scenarios,
    )?);
    let summary = out.join("tables").join("summary.csv");
    write(&summary, &tables::summary_csv(&reproduction.scenarios))?;
    written.push(summary);
    let global_md = out.join("tables").join("global.md");
    write(&global_md, &global::markdown(&reproduction.scenarios))?;
    let global_csv = out.join("tables").join("global.csv");
    write(&global_csv, &global::csv(&reproduction.scenarios))?;
    written.extend([global_md, global_csv]);

    let report = out.join("report.md");
    write(&report, &pages::markdown(reproduction))?;
    let index = out.join("index.html");
    write(&index, &pages::html(reproduction))?;
    written.insert(0, index);
    written.insert(0, report);
    Ok(written)
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}

/// The figure files of a scenario, relative to the output directory, with their captions.
pub fn scenario_figure_files(scenario: Scenario) -> Vec<(String, String)> {
    plots::scenario_figure_names(scenario)
        .into_iter()
        .map(|(file, caption)| (format!("figures/{file}"), caption))
        .collect()
}

/// The bar-chart files, relative to the output directory, with their captions.
pub fn bar_figure_files() -> Vec<(String, String)> {
    plots::bar_figure_names()
        .into_iter()
        .map(|(file, caption)| (format!("figures/{file}"), caption))
        .collect()
}
