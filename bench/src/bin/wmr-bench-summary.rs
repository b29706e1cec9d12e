//! `wmr-bench-summary`: the last step of `scripts/bench.sh`. Collects what the run left under
//! `target/` (criterion estimates, fmpy timings, tuner reports, callgrind counts), prints the
//! Markdown table with the ratios and verdicts, and writes it to `target/bench/summary.md`
//! (and `summary.json`). Whatever a partial run did not measure is shown as missing.

use std::process::Command;

use wmr_bench::summary::{
    callgrind_total, criterion_timing, read_lines, timing_of, FmpyRound, Interleaved, Run, Scaling,
    TunerReport, CALLGRIND_RUNS, PATHS,
};
use wmr_bench::{circle, model_run, output_dir, target_dir};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let criterion = target_dir().join("criterion");
    let out = output_dir();
    let mut run = Run {
        cores: std::thread::available_parallelism().map_or(1, |n| n.get()),
        cpu: cpu_model(),
        rustc: command_line("rustc", &["--version"]),
        load_average: std::fs::read_to_string("/proc/loadavg")
            .map(|l| l.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
            .unwrap_or_default(),
        ..Run::default()
    };
    let missing = |what: &str, e: &dyn std::fmt::Display| eprintln!("summary: no {what}: {e}");

    for (key, id) in [
        ("floor", "floor"),
        ("a", "a_model"),
        ("b", "b_c_api"),
        ("c", "c_fmu"),
    ] {
        match criterion_timing(&criterion, "evaluation", id) {
            Ok(t) => run.criterion.push((key.to_owned(), t)),
            Err(e) => missing(id, &e),
        }
    }
    match read_lines::<Interleaved>(&out.join("interleaved.jsonl")) {
        Ok(rounds) => {
            let all = |pick: fn(&Interleaved) -> &Vec<u64>| -> Vec<u64> {
                rounds
                    .iter()
                    .flat_map(|r| pick(r).iter().copied())
                    .collect()
            };
            let floor = all(|r| &r.floor_ns);
            if !floor.is_empty() {
                run.side_by_side
                    .push(("floor".to_owned(), timing_of(&floor)));
            }
            run.side_by_side
                .push(("a".to_owned(), timing_of(&all(|r| &r.a_ns))));
            run.side_by_side
                .push(("b".to_owned(), timing_of(&all(|r| &r.b_ns))));
            run.side_by_side
                .push(("c".to_owned(), timing_of(&all(|r| &r.c_ns))));
        }
        Err(e) => missing("interleaved timings", &e),
    }
    match read_lines::<FmpyRound>(&out.join("fmpy.jsonl")) {
        Ok(rounds) if !rounds.is_empty() => {
            // Same case or the ratio is meaningless: fmpy must reach the Rust settling time.
            let expected = model_run(&circle()).settling_time;
            if let Some(r) = rounds
                .iter()
                .find(|r| r.settling_time_bits != expected.to_bits())
            {
                eprintln!(
                    "summary: WARNING fmpy's settling time {} differs from the model's {expected}",
                    f64::from_bits(r.settling_time_bits)
                );
            }
            let all = |pick: fn(&FmpyRound) -> &Vec<u64>| -> Vec<u64> {
                rounds
                    .iter()
                    .flat_map(|r| pick(r).iter().copied())
                    .collect()
            };
            run.side_by_side
                .push(("d".to_owned(), timing_of(&all(|r| &r.driver_ns))));
            run.side_by_side
                .push(("d0".to_owned(), timing_of(&all(|r| &r.bare_ns))));
            run.python = Some((rounds[0].fmpy.clone(), rounds[0].python.clone()));
        }
        Ok(_) => missing("fmpy timings", &"the file is empty"),
        Err(e) => missing("fmpy timings", &e),
    }
    for (key, _) in &PATHS[..4] {
        match callgrind_total(&out.join(format!("callgrind.{key}.out"))) {
            Ok(total) => run
                .instructions
                .push(((*key).to_owned(), total / u64::from(CALLGRIND_RUNS))),
            Err(e) => missing("callgrind count", &e),
        }
    }
    match criterion_timing(&criterion, "tuning", "threads_1") {
        Ok(t) => run.tuning_one = Some(t),
        Err(e) => missing("one-thread tuning", &e),
    }
    match criterion_timing(&criterion, "tuning", "threads_all") {
        Ok(t) => run.tuning_all = Some(t),
        Err(e) => missing("all-core tuning", &e),
    }
    match read_lines::<Scaling>(&out.join("scaling.jsonl")) {
        Ok(rounds) => run.scaling = Scaling::merge(&rounds),
        Err(e) => missing("side-by-side scaling", &e),
    }
    match read_json::<TunerReport>(&out.join("tuning-threads_1.json")) {
        Ok(report) => run.tuner_report = Some(report),
        Err(e) => missing("tuner report", &e),
    }

    let markdown = run.markdown();
    print!("{markdown}");
    std::fs::create_dir_all(&out)?;
    std::fs::write(out.join("summary.md"), &markdown)?;
    let json = serde_json::json!({ "run": run, "verdicts": run.verdicts() });
    std::fs::write(
        out.join("summary.json"),
        serde_json::to_string_pretty(&json)?,
    )?;
    eprintln!("summary: written to {}", out.join("summary.md").display());
    Ok(())
}

fn read_json<T: serde::de::DeserializeOwned>(
    path: &std::path::Path,
) -> Result<T, Box<dyn std::error::Error>> {
    let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(serde_json::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?)
}

fn cpu_model() -> String {
    std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|info| {
            info.lines()
                .find_map(|l| l.strip_prefix("model name"))
                .map(|rest| rest.trim_start_matches([' ', '\t', ':']).to_owned())
        })
        .unwrap_or_else(|| "unknown".to_owned())
}

fn command_line(program: &str, args: &[&str]) -> String {
    let program = std::env::var("RUSTC").unwrap_or_else(|_| program.to_owned());
    Command::new(program)
        .args(args)
        .output()
        .ok()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_owned())
        .unwrap_or_else(|| "unknown".to_owned())
}
