//! The summary table of one `scripts/bench.sh` run: reads criterion's `estimates.json`, the
//! side-by-side rounds (`interleaved.jsonl`, `fmpy.jsonl`, `scaling.jsonl`), the tuner's own
//! JSON report and the callgrind counts that the run left under `target/`, and turns them
//! into the ratios of issue 5 with pass/fail verdicts.
//!
//! Medians, not means: the machine is shared, and a median shrugs off the runs that another
//! engineer's build preempted.

use std::error::Error;
use std::fmt::Write as _;
use std::path::Path;

use serde::{Deserialize, Serialize};

/// Evaluations each callgrind run collects (after one uncollected warm-up evaluation).
pub const CALLGRIND_RUNS: u32 = 3;

/// The per-path rows: key and what is timed.
pub const PATHS: [(&str, &str); 6] = [
    (
        "floor",
        "the floor: the same arithmetic as one hand-inlined loop",
    ),
    ("a", "model loop, direct Rust call"),
    ("b", "FMI C API, in-process (harness)"),
    ("c", "packaged FMU, `fmi` crate (instantiate … free)"),
    ("d", "packaged FMU, fmpy, Python driver's `FmuEvaluator`"),
    ("d0", "packaged FMU, fmpy, bare `FMU2Slave` calls as in (c)"),
];

/// A timing in nanoseconds per iteration.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Median over the samples.
    pub median_ns: f64,
    /// Mean over the samples.
    pub mean_ns: f64,
}

#[derive(Deserialize)]
struct Point {
    point_estimate: f64,
}

#[derive(Deserialize)]
struct Estimates {
    mean: Point,
    median: Point,
}

/// Reads `<criterion>/<group>/<id>/new/estimates.json`.
pub fn criterion_timing(criterion: &Path, group: &str, id: &str) -> Result<Timing, Box<dyn Error>> {
    let path = criterion.join(group).join(id).join("new/estimates.json");
    let text = std::fs::read_to_string(&path).map_err(|e| {
        format!(
            "{}: {e} (run `cargo bench -p wmr-bench` first)",
            path.display()
        )
    })?;
    let e: Estimates =
        serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(Timing {
        median_ns: e.median.point_estimate,
        mean_ns: e.mean.point_estimate,
    })
}

/// One `wmr-bench-run interleave` round: raw nanoseconds per evaluation of the floor and of
/// (a), (b), (c).
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct Interleaved {
    /// The floor ([`crate::floor`]); absent from rounds written before it existed.
    #[serde(default)]
    pub floor_ns: Vec<u64>,
    /// (a) model loop.
    pub a_ns: Vec<u64>,
    /// (b) C API in-process.
    pub b_ns: Vec<u64>,
    /// (c) packaged FMU through the `fmi` crate.
    pub c_ns: Vec<u64>,
}

/// One `wmr-bench-run scaling` round: whole tunings on one thread and on every core, taken
/// alternately, and the same for plain model runs, which gives the machine's own parallel
/// capacity under the load of the moment: the ceiling for the tuner's speed-up.
#[derive(Clone, Debug, Default, Deserialize, Serialize)]
pub struct Scaling {
    /// Threads of the all-core runs.
    pub threads: usize,
    /// Wall time of `wmr-tuner optimize` on one thread, per tuning.
    pub tuning_one_ns: Vec<u64>,
    /// The same on every core.
    pub tuning_all_ns: Vec<u64>,
    /// The tuner's own clock (`elapsed`, the optimisation alone), one thread, in ns.
    pub tuner_one_ns: Vec<u64>,
    /// The same on every core.
    pub tuner_all_ns: Vec<u64>,
    /// Model runs per thread in each capacity sample.
    pub model_runs: usize,
    /// `model_runs` model runs on one thread.
    pub model_one_ns: Vec<u64>,
    /// `model_runs` model runs on each of `threads` threads at once.
    pub model_all_ns: Vec<u64>,
}

impl Scaling {
    /// Rounds concatenated.
    pub fn merge(rounds: &[Scaling]) -> Option<Scaling> {
        let first = rounds.first()?;
        let mut all = Scaling {
            threads: first.threads,
            model_runs: first.model_runs,
            ..Scaling::default()
        };
        for r in rounds {
            all.tuning_one_ns.extend(&r.tuning_one_ns);
            all.tuning_all_ns.extend(&r.tuning_all_ns);
            all.tuner_one_ns.extend(&r.tuner_one_ns);
            all.tuner_all_ns.extend(&r.tuner_all_ns);
            all.model_one_ns.extend(&r.model_one_ns);
            all.model_all_ns.extend(&r.model_all_ns);
        }
        Some(all)
    }

    /// Whole-command speed-up, one thread ÷ every core (medians).
    pub fn speedup(&self) -> f64 {
        median(&self.tuning_one_ns) / median(&self.tuning_all_ns)
    }

    /// The optimisation's own speed-up by the tuner's clock.
    pub fn tuner_speedup(&self) -> f64 {
        median(&self.tuner_one_ns) / median(&self.tuner_all_ns)
    }

    /// How many cores' worth of model runs the machine delivered at once: `threads` for an
    /// idle machine with independent cores, less when other work or shared hardware interferes.
    pub fn capacity(&self) -> f64 {
        self.threads as f64 * median(&self.model_one_ns) / median(&self.model_all_ns)
    }

    /// The one-thread scheme-1 tuning by the tuner's clock (Algorithm 1, start to scheme 1)
    /// over as many plain model runs on one thread (medians): what the tuning costs beyond
    /// its simulations. The command's later scheme-2 grid search has its own simulations,
    /// and its process start and FMU load are outside that clock.
    pub fn overhead(&self) -> f64 {
        median(&self.tuner_one_ns) / median(&self.model_one_ns)
    }

    /// Rounds measured.
    pub fn rounds(&self) -> usize {
        self.tuning_one_ns.len()
    }

    /// Only the rounds in which the machine delivered at least [`QUIET_CAPACITY`] of its
    /// cores: on a shared machine another job often holds a core for a minute (a fuzzer, a
    /// build), and a speed-up measured then says nothing about the tuner. A round whose
    /// one-thread model runs were themselves slowed (more than 10% over the fastest round)
    /// is out too, since that would fake a high capacity.
    pub fn quiet(&self) -> Scaling {
        let fastest = self.model_one_ns.iter().copied().min().unwrap_or(0) as f64;
        let keep: Vec<usize> = (0..self.rounds())
            .filter(|&i| {
                let one = self.model_one_ns[i] as f64;
                let capacity = self.threads as f64 * one / self.model_all_ns[i] as f64;
                capacity >= QUIET_CAPACITY * self.threads as f64 && one <= 1.1 * fastest
            })
            .collect();
        let pick = |v: &[u64]| keep.iter().map(|&i| v[i]).collect();
        Scaling {
            threads: self.threads,
            model_runs: self.model_runs,
            tuning_one_ns: pick(&self.tuning_one_ns),
            tuning_all_ns: pick(&self.tuning_all_ns),
            tuner_one_ns: pick(&self.tuner_one_ns),
            tuner_all_ns: pick(&self.tuner_all_ns),
            model_one_ns: pick(&self.model_one_ns),
            model_all_ns: pick(&self.model_all_ns),
        }
    }
}

/// A scaling round counts as quiet when the machine delivered this fraction of its cores.
pub const QUIET_CAPACITY: f64 = 0.9;

/// Quiet rounds needed for a verdict on the parallel speed-up.
pub const QUIET_ROUNDS: usize = 3;

/// Paths (a)–(c) may cost at most this multiple of the floor, in instructions and in time.
pub const FLOOR_LIMIT: f64 = 1.3;

/// A tuning on 2 cores must run at least this many times as many simulations per second as
/// on one (issue 14; 1.7 before).
pub const SPEEDUP_LIMIT: f64 = 1.8;

/// A one-thread scheme-1 tuning may take at most this multiple of its simulations run back
/// to back as model runs (what instantiation, the optimiser and the batch hand-offs add).
pub const OVERHEAD_LIMIT: f64 = 1.15;

/// One round of `bench/fmpy_bench.py`: raw nanoseconds per evaluation of (d) and (d0).
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct FmpyRound {
    /// fmpy's version.
    pub fmpy: String,
    /// The interpreter's version.
    pub python: String,
    /// `metrics.settling_time` of the run as IEEE-754 bits, to check bit for bit that it is
    /// the same case as the Rust paths (a JSON float would not survive parsing exactly).
    pub settling_time_bits: u64,
    /// (d): one evaluation as the Python driver makes it.
    pub driver_ns: Vec<u64>,
    /// (d0): the bare call sequence of (c) on an `FMU2Slave`.
    pub bare_ns: Vec<u64>,
}

/// Every JSON line of `path`, parsed.
pub fn read_lines<T: serde::de::DeserializeOwned>(path: &Path) -> Result<Vec<T>, Box<dyn Error>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| serde_json::from_str(l).map_err(|e| format!("{}: {e}", path.display()).into()))
        .collect()
}

/// The median of raw samples (the mean of the middle two for an even count).
pub fn median(samples: &[u64]) -> f64 {
    let mut sorted = samples.to_vec();
    sorted.sort_unstable();
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2] as f64,
        n => (sorted[n / 2 - 1] as f64 + sorted[n / 2] as f64) / 2.0,
    }
}

/// Median and mean of raw samples.
pub fn timing_of(samples: &[u64]) -> Timing {
    Timing {
        median_ns: median(samples),
        mean_ns: samples.iter().map(|&n| n as f64).sum::<f64>() / samples.len() as f64,
    }
}

/// The fields of the tuner's `optimize --json` report that the summary uses.
#[derive(Clone, Debug, Deserialize, Serialize)]
pub struct TunerReport {
    /// Simulations the optimiser ran.
    pub evaluations: usize,
    /// Iterations.
    pub iterations: usize,
    /// Threads the evaluator used.
    pub threads: usize,
    /// Seconds the optimisation took, as the tuner measured it.
    pub elapsed: f64,
}

/// The total instruction count of a callgrind output file (its `totals:` or `summary:` line).
pub fn callgrind_total(path: &Path) -> Result<u64, Box<dyn Error>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    parse_callgrind_total(&text).ok_or_else(|| format!("{}: no totals line", path.display()).into())
}

fn parse_callgrind_total(text: &str) -> Option<u64> {
    text.lines()
        .rev()
        .find_map(|l| {
            l.strip_prefix("totals:")
                .or_else(|| l.strip_prefix("summary:"))
        })
        .and_then(|rest| rest.split_whitespace().next())
        .and_then(|n| n.parse().ok())
}

/// Everything one run measured.
#[derive(Clone, Debug, Default, Serialize)]
pub struct Run {
    /// `nproc`.
    pub cores: usize,
    /// The CPU model from /proc/cpuinfo.
    pub cpu: String,
    /// `rustc --version`.
    pub rustc: String,
    /// /proc/loadavg when the summary was made (how busy the shared machine was).
    pub load_average: String,
    /// fmpy and Python versions.
    pub python: Option<(String, String)>,
    /// Criterion's estimates per path (a, b, c).
    pub criterion: Vec<(String, Timing)>,
    /// Side-by-side timings per path: (a), (b), (c) interleaved evaluation by evaluation, in
    /// rounds alternating with the fmpy rounds of (d), (d0).
    pub side_by_side: Vec<(String, Timing)>,
    /// Instructions per evaluation under callgrind, per path (a, b, c), if it was run.
    pub instructions: Vec<(String, u64)>,
    /// Whole tuning, one thread (criterion).
    pub tuning_one: Option<Timing>,
    /// Whole tuning, every core (criterion).
    pub tuning_all: Option<Timing>,
    /// Tunings and model runs on one thread and every core, alternately.
    pub scaling: Option<Scaling>,
    /// The tuner's own report of the one-thread run.
    pub tuner_report: Option<TunerReport>,
}

/// A target and how a run did against it.
#[derive(Clone, Debug, PartialEq, Serialize)]
pub struct Verdict {
    /// E.g. "(b)/(a)".
    pub ratio: &'static str,
    /// From the side-by-side medians: what the verdict is on, where measured.
    pub side_by_side: Option<f64>,
    /// From criterion's medians (each path measured after the other).
    pub criterion: Option<f64>,
    /// The same ratio in callgrind instructions, where there is one.
    pub instructions: Option<f64>,
    /// E.g. "≤ 1.10".
    pub target: &'static str,
    /// Pass, fail, or neither (not measured, or the machine could not show it).
    pub pass: Option<bool>,
    /// Why there is no verdict, if there is none.
    pub note: String,
}

fn find<T: Copy>(list: &[(String, T)], key: &str) -> Option<T> {
    list.iter().find(|(k, _)| k == key).map(|(_, v)| *v)
}

impl Run {
    fn ratio(list: &[(String, Timing)], num: &str, den: &str) -> Option<f64> {
        Some(find(list, num)?.median_ns / find(list, den)?.median_ns)
    }

    /// The targets of issues 5 and 14.
    pub fn verdicts(&self) -> Vec<Verdict> {
        let ir = |key| find(&self.instructions, key).map(|n| n as f64);
        let ir_ratio = |n, d| Some(ir(n)? / ir(d)?);
        // Against the floor both measures must pass: instructions repeat, time is what users wait.
        let over_floor = |ratio, num| {
            let side_by_side = Self::ratio(&self.side_by_side, num, "floor");
            let instructions = ir_ratio(num, "floor");
            let measured: Vec<f64> = [side_by_side, instructions].into_iter().flatten().collect();
            Verdict {
                ratio,
                side_by_side,
                criterion: Self::ratio(&self.criterion, num, "floor"),
                instructions,
                target: "≤ 1.3 (time and instructions)",
                pass: (!measured.is_empty()).then(|| measured.iter().all(|&r| r <= FLOOR_LIMIT)),
                note: "not measured".to_owned(),
            }
        };
        let at_most = |ratio, num, den, limit: f64, target| {
            let side_by_side = Self::ratio(&self.side_by_side, num, den);
            // (d) has no criterion figure; compare it with criterion's (c) then.
            let criterion = Self::ratio(&self.criterion, num, den).or_else(|| {
                (num == "d").then_some(())?;
                Some(
                    find(&self.side_by_side, num)?.median_ns
                        / find(&self.criterion, den)?.median_ns,
                )
            });
            Verdict {
                ratio,
                side_by_side,
                criterion,
                instructions: ir_ratio(num, den),
                target,
                pass: side_by_side.or(criterion).map(|v| v <= limit),
                note: "not measured".to_owned(),
            }
        };
        let criterion_speedup = match (self.tuning_one, self.tuning_all) {
            (Some(one), Some(all)) => Some(one.median_ns / all.median_ns),
            _ => None,
        };
        let quiet = self.scaling.as_ref().map(Scaling::quiet);
        let quiet = quiet.filter(|q| q.rounds() >= QUIET_ROUNDS);
        let side_speedup = quiet.as_ref().map(Scaling::speedup);
        let (pass, note) = match (&self.scaling, &quiet) {
            // Only two or more cores can show a parallel speed-up at all.
            _ if self.cores < 2 => (None, "needs 2 cores".to_owned()),
            (_, Some(q)) => (Some(q.speedup() >= SPEEDUP_LIMIT), String::new()),
            // The target cannot be shown while another job holds a core: no verdict then.
            (Some(all), None) => (
                None,
                format!(
                    "inconclusive: the machine delivered only {:.2} cores (fewer than {} quiet rounds)",
                    all.capacity(),
                    QUIET_ROUNDS
                ),
            ),
            (None, None) => match criterion_speedup {
                Some(s) => (Some(s >= SPEEDUP_LIMIT), String::new()),
                None => (None, "not measured".to_owned()),
            },
        };
        // The one-thread scheme-1 tuning against as many model runs on one thread, taken
        // right after it in the same round; only quiet rounds, as above, since another job
        // slowing one half of a round and not the other fakes any ratio.
        let overhead = quiet.as_ref().map(Scaling::overhead);
        let overhead_note = match &self.scaling {
            Some(all) if overhead.is_none() => format!(
                "inconclusive: fewer than {QUIET_ROUNDS} quiet rounds (all {}: {:.3})",
                all.rounds(),
                all.overhead()
            ),
            _ => "not measured".to_owned(),
        };
        vec![
            over_floor("(a)/floor", "a"),
            over_floor("(b)/floor", "b"),
            over_floor("(c)/floor", "c"),
            at_most("(b)/(a)", "b", "a", 1.10, "≤ 1.10"),
            at_most("(c)/(a)", "c", "a", 1.5, "≤ 1.5"),
            at_most("(d)/(c)", "d", "c", 2.0, "≤ 2"),
            Verdict {
                ratio: "(e) tuning, 1 thread ÷ all cores",
                side_by_side: side_speedup,
                criterion: criterion_speedup,
                instructions: None,
                target: "≥ 1.8 on 2 cores",
                pass,
                note,
            },
            Verdict {
                ratio:
                    "(e) scheme-1 tuning (tuner's clock), 1 thread ÷ its simulations as model runs",
                side_by_side: overhead,
                criterion: None,
                instructions: None,
                target: "≤ 1.15",
                pass: overhead.map(|r| r <= OVERHEAD_LIMIT),
                note: overhead_note,
            },
        ]
    }

    /// The Markdown report: machine, per-path table, ratios with verdicts.
    pub fn markdown(&self) -> String {
        let mut out = String::new();
        let w = &mut out;
        let _ = writeln!(w, "| machine | |\n| --- | --- |");
        let _ = writeln!(w, "| cores (`nproc`) | {} |", self.cores);
        let _ = writeln!(w, "| CPU | {} |", self.cpu);
        let _ = writeln!(w, "| rustc | {} |", self.rustc);
        if let Some((fmpy, python)) = &self.python {
            let _ = writeln!(w, "| Python, fmpy | {python}, fmpy {fmpy} |");
        }
        let _ = writeln!(w, "| load average after the run | {} |", self.load_average);
        let _ = writeln!(w);
        let cell = |t: Option<Timing>| t.map_or(String::new(), |t| duration(t.median_ns));
        let a = find(&self.side_by_side, "a");
        let _ = writeln!(
            w,
            "| | one 80 s circle simulation (8,000 steps) | criterion median | side-by-side median | ÷ (a) side by side | instructions |"
        );
        let _ = writeln!(w, "| --- | --- | ---: | ---: | ---: | ---: |");
        for (key, what) in PATHS {
            let side = find(&self.side_by_side, key);
            let vs_a = match (side, a) {
                (Some(t), Some(a)) => format!("{:.3}", t.median_ns / a.median_ns),
                _ => String::new(),
            };
            let ir = find(&self.instructions, key)
                .map_or(String::new(), |n| format!("{:.2} M", n as f64 / 1e6));
            let _ = writeln!(
                w,
                "| ({key}) | {what} | {} | {} | {vs_a} | {ir} |",
                cell(find(&self.criterion, key)),
                cell(side)
            );
        }
        for (label, timing, what) in [
            (
                "(e1)",
                self.tuning_one,
                "whole scheme-1 tuning, circle, 1 thread",
            ),
            (
                "(eN)",
                self.tuning_all,
                "whole scheme-1 tuning, circle, all cores",
            ),
        ] {
            if timing.is_some() {
                let _ = writeln!(w, "| {label} | {what} | {} | | | |", cell(timing));
            }
        }
        if let (Some(report), Some(c)) = (&self.tuner_report, find(&self.side_by_side, "c")) {
            // The median of the side-by-side quiet one-thread tunings, else the single report.
            let quiet = self.scaling.as_ref().map(Scaling::quiet);
            let elapsed_ns = match quiet.filter(|q| q.rounds() > 0) {
                Some(q) => median(&q.tuner_one_ns),
                None => report.elapsed * 1e9,
            };
            let per_eval = elapsed_ns / report.evaluations.max(1) as f64;
            let _ = writeln!(
                w,
                "\nOne scheme-1 tuning = {} simulations in {} iterations (the command adds the \
                 FMU load, the re-simulations and the scheme-2 grid search); on one thread the \
                 tuner's own clock gives {} per simulation, {:.2}× (c).",
                report.evaluations,
                report.iterations,
                duration(per_eval),
                per_eval / c.median_ns,
            );
        }
        if let Some(all) = &self.scaling {
            let quiet = all.quiet();
            let _ = writeln!(
                w,
                "\nSide by side, tunings on 1 thread and on {} threads alternately, each pair with \
                 {} plain model runs on 1 thread and on each of {} threads to gauge how many \
                 cores the machine delivered then:\n",
                all.threads, all.model_runs, all.threads
            );
            let _ = writeln!(
                w,
                "| rounds | tuning, 1 thread | tuning, {} threads | speed-up | by the tuner's clock | machine delivered |",
                all.threads
            );
            let _ = writeln!(w, "| --- | ---: | ---: | ---: | ---: | ---: |");
            for (label, sc) in [("all", all), ("quiet (≥ 90% of the cores)", &quiet)] {
                if sc.rounds() == 0 {
                    let _ = writeln!(w, "| {label}: 0 | | | | | |");
                    continue;
                }
                let _ = writeln!(
                    w,
                    "| {label}: {} | {} | {} | {:.3} | {:.3} | {:.2} cores |",
                    sc.rounds(),
                    duration(median(&sc.tuning_one_ns)),
                    duration(median(&sc.tuning_all_ns)),
                    sc.speedup(),
                    sc.tuner_speedup(),
                    sc.capacity()
                );
            }
        }
        let _ = writeln!(
            w,
            "\n| ratio | side by side | criterion | callgrind instructions | target | verdict |"
        );
        let _ = writeln!(w, "| --- | ---: | ---: | ---: | --- | --- |");
        let number = |x: Option<f64>| x.map_or(String::new(), |x| format!("{x:.3}"));
        for v in self.verdicts() {
            let verdict = match v.pass {
                Some(true) => "pass",
                Some(false) => "**FAIL**",
                None => &v.note,
            };
            let _ = writeln!(
                w,
                "| {} | {} | {} | {} | {} | {verdict} |",
                v.ratio,
                number(v.side_by_side),
                number(v.criterion),
                number(v.instructions),
                v.target
            );
        }
        out
    }
}

/// A duration in ns, in the unit that keeps 3–4 significant digits.
pub fn duration(ns: f64) -> String {
    if ns >= 1e9 {
        format!("{:.3} s", ns / 1e9)
    } else if ns >= 1e6 {
        format!("{:.3} ms", ns / 1e6)
    } else if ns >= 1e3 {
        format!("{:.2} µs", ns / 1e3)
    } else {
        format!("{ns:.0} ns")
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn timing(ms: f64) -> Timing {
        Timing {
            median_ns: ms * 1e6,
            mean_ns: ms * 1e6,
        }
    }

    #[test]
    fn reads_callgrind_totals() {
        let text = "events: Ir\nfn=main\n1 5\nsummary: 12345\ntotals: 12345\n";
        assert_eq!(parse_callgrind_total(text), Some(12345));
        assert_eq!(parse_callgrind_total("events: Ir\n"), None);
    }

    #[test]
    fn criterion_estimates_are_read_as_medians_and_means() {
        let dir = std::env::temp_dir().join(format!("wmr-bench-test-{}", std::process::id()));
        let new = dir.join("g/id/new");
        std::fs::create_dir_all(&new).unwrap();
        let ci = r#"{"confidence_level":0.95,"lower_bound":1.0,"upper_bound":3.0}"#;
        let json = format!(
            r#"{{"mean":{{"confidence_interval":{ci},"point_estimate":2.5,"standard_error":0.1}},
                "median":{{"confidence_interval":{ci},"point_estimate":2.0,"standard_error":0.1}},
                "median_abs_dev":{{"confidence_interval":{ci},"point_estimate":0.1,"standard_error":0.1}},
                "slope":null,
                "std_dev":{{"confidence_interval":{ci},"point_estimate":0.2,"standard_error":0.1}}}}"#
        );
        std::fs::write(new.join("estimates.json"), json).unwrap();
        let t = criterion_timing(&dir, "g", "id").unwrap();
        std::fs::remove_dir_all(&dir).unwrap();
        assert_eq!((t.median_ns, t.mean_ns), (2.0, 2.5));
    }

    #[test]
    fn verdicts_follow_the_targets() {
        let run = Run {
            cores: 2,
            side_by_side: vec![
                ("a".into(), timing(1.0)),
                ("b".into(), timing(1.05)),
                ("c".into(), timing(1.6)),
                ("d".into(), timing(2.0)),
            ],
            criterion: vec![("a".into(), timing(1.0)), ("c".into(), timing(1.0))],
            instructions: vec![("a".into(), 100), ("b".into(), 101)],
            tuning_one: Some(timing(1000.0)),
            tuning_all: Some(timing(600.0)),
            ..Run::default()
        };
        // The three verdicts against the floor come first (see the next test).
        let v = &run.verdicts()[3..];
        assert_eq!(v[0].pass, Some(true));
        assert_eq!((v[0].criterion, v[0].instructions), (None, Some(1.01)));
        assert_eq!(
            v[1].pass,
            Some(false),
            "1.6 > 1.5 side by side wins over criterion"
        );
        assert_eq!(v[1].criterion, Some(1.0));
        assert_eq!(v[2].pass, Some(true), "2.0/1.6 ≤ 2");
        assert_eq!(v[2].criterion, Some(2.0), "(d) against criterion's (c)");
        assert_eq!(v[3].pass, Some(false), "1.67 < 1.7");
        let one_core = Run {
            cores: 1,
            ..run.clone()
        };
        assert_eq!(one_core.verdicts()[6].pass, None);
        assert!(one_core.markdown().contains("**FAIL**"));
        // Side by side wins, over the quiet rounds only; without enough of them, no verdict.
        let round = |one: u64, all: u64, model_one: u64, model_all: u64| Scaling {
            threads: 2,
            tuning_one_ns: vec![one],
            tuning_all_ns: vec![all],
            tuner_one_ns: vec![one],
            tuner_all_ns: vec![all],
            model_runs: 1,
            model_one_ns: vec![model_one],
            model_all_ns: vec![model_all],
        };
        let busy = Run {
            scaling: Scaling::merge(&[
                round(100, 100, 10, 16),
                round(100, 90, 10, 17),
                round(100, 56, 10, 10),
            ]),
            ..run.clone()
        };
        let v = &busy.verdicts()[3..];
        assert_eq!((v[3].side_by_side, v[3].pass), (None, None));
        assert!(v[3].note.contains("inconclusive"), "{}", v[3].note);
        assert_eq!(
            v[4].pass, None,
            "no overhead verdict from busy rounds either"
        );
        assert!(v[4].note.contains("inconclusive"), "{}", v[4].note);
        // The last two are out: the machine was busy, or the one-thread half was slowed.
        let rounds: Vec<Scaling> = (0..3)
            .map(|_| round(100, 80, 10, 10))
            .chain([round(100, 100, 10, 20), round(100, 50, 12, 12)])
            .collect();
        let quiet = Run {
            scaling: Scaling::merge(&rounds),
            ..run
        };
        assert_eq!(quiet.scaling.as_ref().unwrap().quiet().rounds(), 3);
        let v = &quiet.verdicts()[3..];
        assert_eq!((v[3].side_by_side, v[3].pass), (Some(1.25), Some(false)));
        // 100 ns of tuning against 10 ns of model runs in the quiet rounds: 10× over.
        assert_eq!((v[4].side_by_side, v[4].pass), (Some(10.0), Some(false)));
        assert!(quiet
            .markdown()
            .contains("| quiet (≥ 90% of the cores): 3 |"));
    }

    #[test]
    fn verdicts_against_the_floor_need_time_and_instructions() {
        let run = Run {
            side_by_side: vec![
                ("floor".into(), timing(1.0)),
                ("a".into(), timing(1.2)),
                ("b".into(), timing(1.25)),
                ("c".into(), timing(1.35)),
            ],
            instructions: vec![("floor".into(), 100), ("a".into(), 125), ("b".into(), 140)],
            ..Run::default()
        };
        let v = run.verdicts();
        assert_eq!(v[0].ratio, "(a)/floor");
        assert_eq!(
            (v[0].side_by_side, v[0].instructions),
            (Some(1.2), Some(1.25))
        );
        assert_eq!(v[0].pass, Some(true));
        assert_eq!(
            v[1].pass,
            Some(false),
            "1.40 instructions fail though 1.25 in time passes"
        );
        assert_eq!(v[2].pass, Some(false), "1.35 in time, no instruction count");
        let nothing = Run::default().verdicts();
        assert_eq!(
            (nothing[0].pass, nothing[0].note.as_str()),
            (None, "not measured")
        );
        // A scheme-1 tuning 1.1× its simulations passes, 1.2× fails; no rounds, no verdict.
        // The command's wall time (with its grid search) is not what this verdict is on.
        let round = |one: u64, model_one: u64| Scaling {
            threads: 2,
            tuning_one_ns: vec![3 * one],
            tuning_all_ns: vec![one / 2],
            tuner_one_ns: vec![one],
            tuner_all_ns: vec![one / 2],
            model_runs: 1,
            model_one_ns: vec![model_one],
            model_all_ns: vec![model_one],
        };
        for (one, pass) in [(110, true), (120, false)] {
            let tuned = Run {
                cores: 2,
                scaling: Scaling::merge(&[round(one, 100), round(one, 100), round(one, 100)]),
                ..Run::default()
            };
            assert_eq!(tuned.verdicts()[7].pass, Some(pass), "{one}");
        }
        assert_eq!(nothing[7].pass, None);
    }

    #[test]
    fn medians_of_raw_samples() {
        assert_eq!(median(&[3, 1, 2]), 2.0);
        assert_eq!(median(&[4, 1, 2, 3]), 2.5);
        assert!(median(&[]).is_nan());
        assert_eq!(timing_of(&[1, 2, 6]).mean_ns, 3.0);
    }

    #[test]
    fn durations_keep_their_digits() {
        assert_eq!(duration(1_234_567.0), "1.235 ms");
        assert_eq!(duration(2.5e9), "2.500 s");
        assert_eq!(duration(950.0), "950 ns");
    }
}
