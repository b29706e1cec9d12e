//! The machine-readable logs: one record per optimiser iteration ([`IterationLog`]) or per
//! step of a global search ([`ProgressLog`]), as CSV or JSON Lines (chosen by the file
//! extension), written as the search runs so a long or interrupted search still leaves its
//! trace.

use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::marker::PhantomData;
use std::path::Path;

use anyhow::{bail, Context};
use serde::Serialize;

use crate::global::Progress;
use crate::optimizer::Iteration;

/// A record type that can be logged.
pub trait LogRecord: Serialize {
    /// The CSV header line.
    const CSV_HEADER: &'static str;
    /// The record as one CSV line, without the line end.
    fn csv_row(&self) -> String;
}

impl LogRecord for Iteration {
    /// `gains` expands to the five named columns.
    const CSV_HEADER: &'static str =
        "iteration,phase,event,k1,k2,k3,rho1,rho2,objective,settling_time,r1,r2,step,evaluations";

    fn csv_row(&self) -> String {
        let event = serde_json::to_value(self.event)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default();
        let g = self.gains;
        format!(
            "{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
            self.iteration,
            self.phase,
            event,
            g[0],
            g[1],
            g[2],
            g[3],
            g[4],
            self.objective,
            self.settling_time,
            self.r1,
            self.r2,
            self.step,
            self.evaluations
        )
    }
}

impl LogRecord for Progress {
    /// `best_gains` expands to the five named columns, empty while nothing is feasible.
    const CSV_HEADER: &'static str = "stage,run,step,evaluations,budget,current,best_objective,\
                                      best_settling_time,k1,k2,k3,rho1,rho2";

    fn csv_row(&self) -> String {
        let stage = serde_json::to_value(self.stage)
            .ok()
            .and_then(|v| v.as_str().map(str::to_owned))
            .unwrap_or_default();
        let gains = self.best_gains.map_or_else(
            || ",,,,".to_owned(),
            |g| {
                g.iter()
                    .map(|x| x.to_string())
                    .collect::<Vec<_>>()
                    .join(",")
            },
        );
        format!(
            "{stage},{},{},{},{},{},{},{},{gains}",
            self.run,
            self.step,
            self.evaluations,
            self.budget,
            self.current,
            self.best_objective,
            self.best_settling_time
        )
    }
}

enum Format {
    Csv,
    Jsonl,
}

/// An open log file of `R` records.
pub struct RecordLog<R> {
    format: Format,
    out: BufWriter<File>,
    record: PhantomData<fn(&R)>,
}

/// The gradient method's iteration log.
pub type IterationLog = RecordLog<Iteration>;

/// A global search's log.
pub type ProgressLog = RecordLog<Progress>;

impl<R: LogRecord> RecordLog<R> {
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
            record: PhantomData,
        };
        if let Format::Csv = log.format {
            writeln!(log.out, "{}", R::CSV_HEADER)?;
        }
        Ok(log)
    }

    /// Appends one record.
    pub fn write(&mut self, record: &R) -> io::Result<()> {
        match self.format {
            Format::Csv => writeln!(self.out, "{}", record.csv_row()),
            Format::Jsonl => {
                serde_json::to_writer(&mut self.out, record)?;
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
    fn progress_records_have_their_own_columns() {
        let dir = tempfile::tempdir().unwrap();
        let csv = dir.path().join("search.csv");
        let mut log = ProgressLog::create(&csv).unwrap();
        let mut p = Progress {
            stage: crate::global::Stage::Explore,
            run: 1,
            step: 4,
            evaluations: 40,
            budget: 100,
            current: 1e9,
            best_objective: f64::INFINITY,
            best_settling_time: f64::INFINITY,
            best_gains: None,
        };
        log.write(&p).unwrap();
        p.best_gains = Some([2.0, 8.0, 10.0, 1.0, 1.0]);
        log.write(&p).unwrap();
        log.finish().unwrap();
        let text = std::fs::read_to_string(&csv).unwrap();
        let lines: Vec<&str> = text.lines().collect();
        assert!(lines[0].starts_with("stage,run,step,evaluations,budget,current"));
        assert_eq!(lines[1], "explore,1,4,40,100,1000000000,inf,inf,,,,,");
        assert!(lines[2].ends_with(",2,8,10,1,1"));
        let columns = lines[0].split(',').count();
        assert!(lines[1..].iter().all(|l| l.split(',').count() == columns));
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
