//! "The integrator": every scheme of the study run again through the FMU's Model Exchange
//! interface under fmpy's CVODE (docs/MODEL_EXCHANGE.md), by the Python driver's `integrator`
//! command: this crate drives Co-Simulation only, and CVODE is fmpy's.

use std::path::{Path, PathBuf};
use std::process::Command;

use anyhow::{bail, ensure, Context};

/// One scheme under both integrators.
#[derive(Clone, Debug, PartialEq)]
pub struct IntegratorRow {
    pub scenario: String,
    pub scheme: String,
    /// Settling time, Co-Simulation (Euler at step_size) and CVODE.
    pub settling_time: [f64; 2],
    pub tau1_max: [f64; 2],
    pub tau2_max: [f64; 2],
    pub limit: f64,
    pub keeps_limit: [bool; 2],
}

/// What the section shows: the table and its headline, or why it was not run.
#[derive(Clone, Debug, PartialEq)]
pub enum Integrator {
    NotRun,
    Ran {
        rows: Vec<IntegratorRow>,
        headline: String,
    },
}

/// Runs `python -m wmr_fmu integrator` on the study's `tables/summary.csv` under `out`,
/// writing `tables/integrator.csv` and `tables/integrator.md`.
pub fn run(python: &Path, fmu: &Path, out: &Path) -> anyhow::Result<Integrator> {
    let tables = out.join("tables");
    let csv = tables.join("integrator.csv");
    let output = Command::new(python)
        .args(["-m", "wmr_fmu", "integrator", "--fmu"])
        .arg(fmu)
        .arg("--summary")
        .arg(tables.join("summary.csv"))
        .arg("--out")
        .arg(&csv)
        .output()
        .with_context(|| format!("cannot run {} for the integrator", python.display()))?;
    if !output.status.success() {
        bail!(
            "the integrator ({} -m wmr_fmu integrator) failed: {}",
            python.display(),
            String::from_utf8_lossy(&output.stderr).trim()
        );
    }
    let printed = String::from_utf8(output.stdout).context("the integrator's output")?;
    let md: PathBuf = tables.join("integrator.md");
    std::fs::write(&md, &printed).with_context(|| format!("cannot write {}", md.display()))?;
    let headline = printed
        .lines()
        .rev()
        .find(|l| !l.trim().is_empty())
        .unwrap_or_default()
        .to_owned();
    let text =
        std::fs::read_to_string(&csv).with_context(|| format!("cannot read {}", csv.display()))?;
    Ok(Integrator::Ran {
        rows: parse(&text).with_context(|| format!("reading {}", csv.display()))?,
        headline,
    })
}

/// The rows of the integrator's CSV (its header names the columns).
pub fn parse(text: &str) -> anyhow::Result<Vec<IntegratorRow>> {
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().context("no header")?.split(',').collect();
    let column = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .with_context(|| format!("no column {name}"))
    };
    let names = [
        "scenario",
        "scheme",
        "t_s_cs",
        "t_s_cvode",
        "tau1_max_cs",
        "tau1_max_cvode",
        "tau2_max_cs",
        "tau2_max_cvode",
        "limit",
        "keeps_limit_cs",
        "keeps_limit_cvode",
    ];
    let at: Vec<usize> = names.iter().map(|n| column(n)).collect::<Result<_, _>>()?;
    let mut rows = Vec::new();
    for (number, line) in lines.enumerate() {
        let fields: Vec<&str> = line.split(',').collect();
        ensure!(
            fields.len() == header.len(),
            "line {}: {} fields",
            number + 2,
            fields.len()
        );
        let f = |i: usize| -> anyhow::Result<f64> {
            fields[at[i]]
                .parse()
                .with_context(|| format!("line {}: {}", number + 2, names[i]))
        };
        let b = |i: usize| fields[at[i]] == "true";
        rows.push(IntegratorRow {
            scenario: fields[at[0]].to_owned(),
            scheme: fields[at[1]].to_owned(),
            settling_time: [f(2)?, f(3)?],
            tau1_max: [f(4)?, f(5)?],
            tau2_max: [f(6)?, f(7)?],
            limit: f(8)?,
            keeps_limit: [b(9), b(10)],
        });
    }
    Ok(rows)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_the_python_drivers_csv_by_its_header() {
        let text = "scenario,scheme,controller,t_s_cs,t_s_cvode,settled_cs,settled_cvode,\
                    tau1_max_cs,tau1_max_cvode,tau2_max_cs,tau2_max_cvode,limit,\
                    keeps_limit_cs,keeps_limit_cvode\n\
                    circle,scheme1,model_based,11.9,11.92,true,true,1.45,1.44,1.99,1.98,2.0,\
                    true,false\n";
        let rows = parse(text).unwrap();
        assert_eq!(rows.len(), 1);
        assert_eq!(rows[0].scheme, "scheme1");
        assert_eq!(rows[0].settling_time, [11.9, 11.92]);
        assert_eq!(rows[0].tau2_max, [1.99, 1.98]);
        assert_eq!(rows[0].keeps_limit, [true, false]);
        assert!(
            parse("scenario,scheme\ncircle,x\n").is_err(),
            "columns missing"
        );
    }
}
