//! The outputs of `reproduce` and where they are written: Tables 1–3 as Markdown and CSV
//! beside the paper's values, the global methods' comparison, one time-series CSV per scenario
//! and scheme, SVG figures in the manner of the paper's Figures 2–10, and `report.md` /
//! `index.html` linking everything.

pub mod global;
mod integrator;
pub mod own_paths;
mod pages;
mod plots;
pub mod robustness;
pub mod tables;

use std::path::{Path, PathBuf};

use anyhow::Context;
use wmr_tuner::series;

use crate::page;
use crate::runs::Reproduction;

/// Writes every output under `out`; returns the files written, report first.
pub fn write_all(out: &Path, reproduction: &Reproduction) -> anyhow::Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    for dir in ["tables", "series", "figures"] {
        let dir = out.join(dir);
        std::fs::create_dir_all(&dir)
            .with_context(|| format!("cannot create {}", dir.display()))?;
    }
    let scenarios = &reproduction.scenarios;
    for sr in scenarios {
        let stem = tables::file_stem(sr.scenario);
        let md = out.join("tables").join(format!("{stem}.md"));
        write(&md, &page::markdown(&tables::blocks(sr)))?;
        let csv = out.join("tables").join(format!("{stem}.csv"));
        write(&csv, &tables::comparison(sr).csv())?;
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
        if !sr.robustness.is_empty() {
            written.push(plots::robustness_figure(&out.join("figures"), sr)?);
        }
    }
    written.extend(plots::bar_figures(&out.join("figures"), scenarios)?);
    let summary = out.join("tables").join("summary.csv");
    write(&summary, &tables::summary(scenarios).csv())?;
    written.push(summary);
    let global_md = out.join("tables").join("global.md");
    write(&global_md, &page::markdown(&global::blocks(scenarios)))?;
    let global_csv = out.join("tables").join("global.csv");
    write(&global_csv, &global::all_scenarios(scenarios).csv())?;
    written.extend([global_md, global_csv]);
    for study in &reproduction.paths {
        for run in &study.runs {
            let path =
                out.join("series")
                    .join(format!("path_{}_{}.csv", study.name, run.scheme.key()));
            let file = std::fs::File::create(&path)
                .with_context(|| format!("cannot create {}", path.display()))?;
            series::write_csv(&run.samples, file)
                .with_context(|| format!("cannot write {}", path.display()))?;
            written.push(path);
        }
        written.push(own_paths::figure(&out.join("figures"), study)?);
    }
    let paths_md = out.join("tables").join("paths.md");
    write(
        &paths_md,
        &page::markdown(&own_paths::blocks(
            &reproduction.paths,
            reproduction.path_budget,
        )),
    )?;
    let paths_csv = out.join("tables").join("paths.csv");
    write(&paths_csv, &own_paths::all_paths(&reproduction.paths).csv())?;
    written.extend([paths_md, paths_csv]);
    let robustness_csv = out.join("tables").join("robustness.csv");
    write(&robustness_csv, &robustness::all_scenarios(scenarios).csv())?;
    written.push(robustness_csv);

    let [report, index] = write_report(out, reproduction)?;
    written.insert(0, index);
    written.insert(0, report);
    Ok(written)
}

/// Writes `report.md` and `index.html` (again, once "The integrator" has run).
pub fn write_report(out: &Path, reproduction: &Reproduction) -> anyhow::Result<[PathBuf; 2]> {
    let blocks = pages::blocks(reproduction);
    let report = out.join("report.md");
    write(&report, &page::markdown(&blocks))?;
    let index = out.join("index.html");
    write(&index, &page::html(pages::TITLE, &blocks))?;
    Ok([report, index])
}

fn write(path: &Path, text: &str) -> anyhow::Result<()> {
    std::fs::write(path, text).with_context(|| format!("cannot write {}", path.display()))
}
