//! The machine-readable iteration log: one record per optimiser iteration, as CSV or JSON
//! Lines (chosen by the file extension), written as the search runs so a long or interrupted
//! search still leaves its trace.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::Path;

use anyhow::{bail, Context};

use crate::optimizer::Iteration;

/// CSV header; `gains` expands to the five named columns.
const CSV_HEADER: &str =
    "iteration,phase,event,k1,k2,k3,rho1,rho2,objective,settling_time,r1,r2,step,evaluations";

enum Format {
    Csv,
    Jsonl,
}

/// An open log file.
pub struct IterationLog {
    format: Format,
    out: BufWriter<File>,
}

impl IterationLog {
    /// Creates `path`; `.csv` writes CSV, `.jsonl` or `.ndjson` writes JSON Lines.
    pub fn create(path: &Path) -> anyhow::Result<Self> {
        let format = match path.extension().and_then(|e| e.to_str()) {
            Some("csv") => Format::Csv,
            Some("jsonl" | "ndjson") => Format::Jsonl,
            _ => bail!(
                "--log {}: the file name must end in .csv or .jsonl",
                path.display()
            ),
        };
        if let Some(dir) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir)
                .with_context(|| format!("cannot create {}", dir.display()))?;
        }
        let file =
            File::create(path).with_context(|| format!("cannot create {}", path.display()))?;
        let mut log = Self {
            format,
            out: BufWriter::new(file),
        };
        if let Format::Csv = log.format {
            writeln!(log.out, "{CSV_HEADER}")?;
        }
        Ok(log)
    }

    /// Appends one record.
    pub fn write(&mut self, it: &Iteration) -> io::Result<()> {
        match self.format {
            Format::Csv => {
                let event = serde_json::to_value(it.event)
                    .ok()
                    .and_then(|v| v.as_str().map(str::to_owned))
                    .unwrap_or_default();
                let g = it.gains;
                writeln!(
                    self.out,
                    "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                    it.iteration,
                    it.phase,
                    event,
                    g[0],
                    g[1],
                    g[2],
                    g[3],
                    g[4],
                    it.objective,
                    it.settling_time,
                    it.r1,
                    it.r2,
                    it.step,
                    it.evaluations
                )
            }
            Format::Jsonl => {
                serde_json::to_writer(&mut self.out, it)?;
                writeln!(self.out)
            }
        }
    }

    /// Flushes to disk.
    pub fn finish(mut self) -> io::Result<()> {
        self.out.flush()
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::optimizer::Event;

    fn record() -> Iteration {
        Iteration {
            iteration: 3,
            phase: 2,
            event: Event::Step,
            gains: [2.0, 8.0, 10.0, 1.0, 1.0],
            objective: 12.5,
            settling_time: 12.5,
            r1: 0.9,
            r2: 1.0,
            step: 0.2,
            evaluations: 43,
        }
    }

    #[test]
    fn csv_and_jsonl_are_written() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("log.csv");
        let mut log = IterationLog::create(&csv).unwrap();
        log.write(&record()).unwrap();
        log.finish().unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        assert_eq!(
            text.lines().nth(1).unwrap(),
            "3,2,step,2,8,10,1,1,12.5,12.5,0.9,1,0.2,43"
        );

        let jsonl = dir.path().join("sub/log.jsonl");
        let mut log = IterationLog::create(&jsonl).unwrap();
        log.write(&record()).unwrap();
        log.finish().unwrap();
        let line = std::fs::read_to_string(&jsonl).unwrap();
        let back: Iteration = serde_json::from_str(line.trim()).unwrap();
        assert_eq!(back, record());
    }

    #[test]
    fn other_extensions_are_refused() {
        let dir = tempfile::tempdir().unwrap();
        let err = IterationLog::create(&dir.path().join("log.txt"))
            .err()
            .unwrap();
        assert!(err.to_string().contains(".csv or .jsonl"));
    }
}
