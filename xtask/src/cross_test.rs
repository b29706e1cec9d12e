//! `cargo xtask cross-test`: runs the packaged FMUs' binaries for every platform this machine
//! can run (linux64 natively, win64 under wine, aarch64-linux under qemu-user) through the
//! same small C host (tests/cross-host/fmi_host.c, compiled for each), and fails unless every
//! platform's transcript equals linux64's byte for byte: 3 controllers × 3 scenarios, every
//! output at every 0.01 s, a table reference, Model Exchange (WmrTracking under an explicit
//! Euler step stopping at its time events, whose outputs must equal the Co-Simulation run's
//! bit for bit; WmrPlant with its Jacobian), and a bad GUID, a parameter out of range and a
//! saved state restored.
//! darwin64 cannot run here; `cargo xtask bundle --all-platforms` checks it.

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::Instant;

use anyhow::{bail, ensure, Context, Result};
use wmr_tracking::model::{ControllerKind, Params, Scenario};
use wmr_tracking::variables::{table, Causality, Fmu, Kind};

use crate::ssp::SCENARIOS;

/// The communication step of every run.
const STEP: f64 = 0.01;
/// The scenarios' duration (MODEL.md §2).
const STOP: f64 = 80.0;
const CONTROLLERS: [(&str, ControllerKind); 3] = [
    ("backstepping", ControllerKind::Backstepping),
    ("sliding_mode", ControllerKind::SlidingMode),
    ("model_based", ControllerKind::ModelBased),
];

/// A platform the host runs on here: (folder, library extension, how to compile the host,
/// how to run it).
struct Runner {
    folder: &'static str,
    extension: &'static str,
    compiler: &'static str,
    host_file: &'static str,
    /// The program and arguments that run the host (empty: run it directly).
    prefix: Vec<String>,
}

fn runners() -> Vec<Runner> {
    vec![
        Runner {
            folder: "linux64",
            extension: "so",
            compiler: "gcc",
            host_file: "fmi_host",
            prefix: vec![],
        },
        Runner {
            folder: "win64",
            extension: "dll",
            compiler: "x86_64-w64-mingw32-gcc",
            host_file: "fmi_host.exe",
            prefix: vec!["/usr/lib/wine/wine64".into()],
        },
        Runner {
            folder: "aarch64-linux",
            extension: "so",
            compiler: "aarch64-linux-gnu-gcc",
            host_file: "fmi_host",
            prefix: vec![
                "qemu-aarch64".into(),
                "-L".into(),
                "/usr/aarch64-linux-gnu".into(),
            ],
        },
    ]
}

fn hex(x: f64) -> String {
    format!("{:016x}", x.to_bits())
}

fn vr(name: &str) -> Result<u32> {
    vr_of(Fmu::Tracking, name)
}

fn vr_of(fmu: Fmu, name: &str) -> Result<u32> {
    table(fmu)
        .find(|v| v.name == name)
        .map(|v| v.value_reference())
        .with_context(|| format!("{fmu:?} has no variable {name}"))
}

/// The `outputs` lines: every output of `fmu`, by type.
fn outputs(fmu: Fmu) -> String {
    let mut lines = String::new();
    for (tag, wanted) in [("r", 0), ("i", 1), ("b", 2)] {
        let vrs: Vec<String> = table(fmu)
            .filter(|v| v.causality == Causality::Output)
            .filter(|v| {
                let kind = match v.kind {
                    Kind::Real { .. } => 0,
                    Kind::Boolean { .. } => 2,
                    _ => 1,
                };
                kind == wanted
            })
            .map(|v| v.value_reference().to_string())
            .collect();
        let _ = writeln!(lines, "outputs {tag} {}", vrs.join(" "));
    }
    lines
}

/// Instantiate WmrTracking and set `params`' Reals and the controller, up to initialisation.
fn start(params: &Params, controller: ControllerKind) -> Result<String> {
    start_as(params, controller, "")
}

/// [`start`] for Co-Simulation (`interface` "") or Model Exchange (" me").
fn start_as(params: &Params, controller: ControllerKind, interface: &str) -> Result<String> {
    let mut script = format!(
        "instantiate {}{interface}\nsetup {}\nenter\n",
        wmr_tracking::guid(Fmu::Tracking),
        hex(STOP)
    );
    for v in table(Fmu::Tracking).filter(|v| v.causality == Causality::Parameter) {
        if let Some(value) = params.real(v.var) {
            let _ = writeln!(script, "real {} {}", v.value_reference(), hex(value));
        }
    }
    let _ = writeln!(script, "int {} {}", vr("controller")?, controller as i32);
    script.push_str(&outputs(Fmu::Tracking));
    Ok(script)
}

/// A table reference over the run (MODEL.md §2, PCHIP between its samples).
const TABLE: &str = "t vd wd\n0 0.2 0.1\n20 0.35 -0.05\n50 0.25 0.15\n80 0.3 0\n";

/// The Model Exchange cases: WmrTracking sampled on its time events, WmrPlant under constant
/// torques with its Jacobian of the derivatives by the states and inputs at the end.
fn model_exchange_cases() -> Result<Vec<(String, String)>> {
    let steps = (STOP / STEP).round() as u32;
    let mut tracking = start_as(
        &Params::scenario(Scenario::Circle),
        ControllerKind::ModelBased,
        " me",
    )?;
    let _ = write!(tracking, "exit\nme_steps {steps} {}\nfree\n", hex(STEP));
    let mut plant = format!(
        "instantiate {} me\nsetup {}\nenter\n",
        wmr_tracking::guid(Fmu::Plant),
        hex(STOP)
    );
    let _ = writeln!(plant, "real {} {}", vr_of(Fmu::Plant, "tau1")?, hex(0.3));
    let _ = writeln!(plant, "real {} {}", vr_of(Fmu::Plant, "tau2")?, hex(-0.2));
    plant.push_str(&outputs(Fmu::Plant));
    let list = |names: &[&str]| -> Result<String> {
        let vrs: Result<Vec<String>> = names
            .iter()
            .map(|n| vr_of(Fmu::Plant, n).map(|v| v.to_string()))
            .collect();
        Ok(vrs?.join(","))
    };
    let _ = write!(
        plant,
        "exit\nme_steps {steps} {}\njacobian {} {}\nfree\n",
        hex(STEP),
        list(&["der(x)", "der(y)", "der(theta)", "der(v)", "der(w)"])?,
        list(&["x", "y", "theta", "v", "w", "tau1", "tau2"])?
    );
    Ok(vec![
        ("me-tracking".into(), tracking),
        ("me-plant".into(), plant),
    ])
}

/// The cases: (name, host script).
fn cases() -> Result<Vec<(String, String)>> {
    let steps = (STOP / STEP).round() as u32;
    let mut cases = Vec::new();
    for (scenario_name, scenario) in SCENARIOS {
        for (controller_name, controller) in CONTROLLERS {
            let mut script = start(&Params::scenario(scenario), controller)?;
            let _ = write!(script, "exit\nsteps {steps} {}\nfree\n", hex(STEP));
            cases.push((format!("{scenario_name}-{controller_name}"), script));
        }
    }
    let mut tabulated = start(
        &Params::scenario(Scenario::Circle),
        ControllerKind::ModelBased,
    )?;
    let text: String = TABLE.bytes().map(|b| format!("{b:02x}")).collect();
    let _ = write!(
        tabulated,
        "int {} 3\nstring {} {text}\nexit\nsteps {steps} {}\nfree\n",
        vr("reference.source")?,
        vr("reference.table")?,
        hex(STEP)
    );
    cases.push(("table".into(), tabulated));
    cases.extend(model_exchange_cases()?);
    let bad_guid = format!(
        "instantiate {}\ninstantiate not-a-guid\n",
        wmr_tracking::guid(Fmu::Plant)
    );
    cases.push(("bad-guid".into(), bad_guid));
    let mut out_of_range = start(
        &Params::scenario(Scenario::Circle),
        ControllerKind::ModelBased,
    )?;
    let _ = write!(
        out_of_range,
        "real {} {}\nexit\nfree\n",
        vr("limits.v_cm2")?,
        hex(1.6)
    );
    cases.push(("out-of-range".into(), out_of_range));
    let mut state = start(
        &Params::scenario(Scenario::Parabolic),
        ControllerKind::SlidingMode,
    )?;
    let step = hex(STEP);
    let _ = write!(
        state,
        "exit\nsteps 500 {step}\ngetstate\nroundtrip\nsteps 300 {step}\nsetstate\nsteps 300 {step}\nfree\n"
    );
    cases.push(("saved-state".into(), state));
    Ok(cases)
}

/// The zip entries of `fmu` under `binaries/<folder>/`, extracted to `dir`.
fn extract(fmu: &Path, folder: &str, dir: &Path) -> Result<PathBuf> {
    let file = std::fs::File::open(fmu).with_context(|| format!("opening {}", fmu.display()))?;
    let mut zip = zip::ZipArchive::new(file)?;
    let prefix = format!("binaries/{folder}/");
    let name = zip
        .file_names()
        .find(|n| n.starts_with(&prefix) && n.len() > prefix.len())
        .map(str::to_owned)
        .with_context(|| format!("{} carries no binaries/{folder}", fmu.display()))?;
    let mut entry = zip.by_name(&name)?;
    std::fs::create_dir_all(dir)?;
    let out = dir.join(name.rsplit('/').next().unwrap_or(&name));
    let mut sink = std::fs::File::create(&out)?;
    std::io::copy(&mut entry, &mut sink)?;
    Ok(out)
}

fn compile(compiler: &str, source: &Path, out: &Path, extra: &[&str]) -> Result<()> {
    let status = Command::new(compiler)
        .args(["-std=c99", "-O1", "-Wall", "-Wextra", "-Werror"])
        .arg("-o")
        .arg(out)
        .arg(source)
        .args(extra)
        .status()
        .with_context(|| format!("running {compiler}"))?;
    ensure!(
        status.success(),
        "{compiler} failed on {}",
        source.display()
    );
    Ok(())
}

/// Runs `script` through the host on `runner`'s platform; the transcript.
fn run(runner: &Runner, host: &Path, library: &Path, script: &Path, work: &Path) -> Result<String> {
    let mut command = match runner.prefix.split_first() {
        Some((program, args)) => {
            let mut c = Command::new(program);
            c.args(args).arg(host);
            c
        }
        None => Command::new(host),
    };
    command
        .arg(library)
        .arg(script)
        .env("WINEPREFIX", work.join("wineprefix"))
        .env("WINEDEBUG", "-all")
        .stdin(Stdio::null());
    let output = command
        .output()
        .with_context(|| format!("running the {} host", runner.folder))?;
    ensure!(
        output.status.success(),
        "the {} host failed ({}): {}",
        runner.folder,
        output.status,
        String::from_utf8_lossy(&output.stderr)
    );
    Ok(String::from_utf8(output.stdout)?)
}

/// The first line where `other` differs from `reference`, as a one-line report.
fn first_difference(reference: &str, other: &str) -> Option<String> {
    let (mut a, mut b) = (reference.lines(), other.lines());
    for line in 1.. {
        match (a.next(), b.next()) {
            (None, None) => return None,
            (x, y) if x == y => continue,
            (x, y) => {
                let cut = |s: Option<&str>| {
                    s.map_or("(end)".to_owned(), |s| s.chars().take(160).collect())
                };
                return Some(format!(
                    "line {line}: linux64 `{}`, here `{}`",
                    cut(x),
                    cut(y)
                ));
            }
        }
    }
    None
}

/// A line of a step: the time's 64 bits in hex, then the statuses and outputs.
fn is_step(line: &str) -> bool {
    line.len() > 17 && line[..16].bytes().all(|b| b.is_ascii_hexdigit()) && &line[16..17] == " "
}

/// The outputs of a transcript's steps: each step line after its time and statuses (the
/// fields that are all status digits).
fn step_outputs(transcript: &str) -> Vec<Vec<&str>> {
    transcript
        .lines()
        .filter(|l| is_step(l))
        .map(|l| {
            l.split(' ')
                .skip(1)
                .skip_while(|f| f.len() < 16 && f.bytes().all(|b| b.is_ascii_digit()))
                .collect()
        })
        .collect()
}

/// Model Exchange under the host's Euler steps gives the Co-Simulation run's outputs, bit for
/// bit, at every step (the same circle, the same controller).
fn same_outputs(
    cases: &[(String, String)],
    transcripts: &[String],
    model_exchange: &str,
    co_simulation: &str,
) -> Result<()> {
    let of = |name: &str| {
        cases
            .iter()
            .position(|(n, _)| n == name)
            .map(|i| step_outputs(&transcripts[i]))
            .with_context(|| format!("no case {name}"))
    };
    let (me, cs) = (of(model_exchange)?, of(co_simulation)?);
    ensure!(
        me.len() == cs.len() && me == cs,
        "{model_exchange}'s outputs differ from {co_simulation}'s ({} and {} steps)",
        me.len(),
        cs.len()
    );
    Ok(())
}

/// What the linux64 transcripts themselves must show.
fn check_reference(case: &str, transcript: &str) -> Result<()> {
    match case {
        "bad-guid" => ensure!(
            transcript.contains("is the GUID of WmrPlant, but this library is WmrTracking"),
            "the bad GUID was not refused as WmrPlant's:\n{transcript}"
        ),
        "out-of-range" => ensure!(
            transcript.contains("limits.v_cm2 = 1.6 must be below limits.v_cm1 = 1.5"),
            "the parameter out of range was not named:\n{transcript}"
        ),
        "me-plant" => {
            let columns: Vec<&str> = transcript
                .lines()
                .filter(|l| l.starts_with("column "))
                .collect();
            ensure!(
                columns.len() == 7 && columns.iter().all(|l| l.contains(" status 0 ")),
                "the Jacobian's seven columns were not all given:\n{}",
                columns.join("\n")
            );
            let steps = transcript.lines().filter(|l| is_step(l)).count();
            ensure!(
                steps >= (STOP / STEP) as usize,
                "{case} stopped after {steps} steps"
            );
        }
        "saved-state" => {
            let runs: Vec<&str> = transcript.split("> steps\n").skip(2).collect();
            let segment = |s: &str| s.split("> ").next().unwrap_or("").to_owned();
            ensure!(
                runs.len() == 2 && segment(runs[0]) == segment(runs[1]),
                "the run after fmi2SetFMUstate differs from the run it was saved before"
            );
            ensure!(
                !transcript.contains("status 3"),
                "a state call failed:\n{transcript}"
            );
        }
        _ => {
            let steps = transcript.lines().filter(|l| is_step(l)).count();
            ensure!(
                steps >= (STOP / STEP) as usize,
                "{case} stopped after {steps} steps"
            );
        }
    }
    Ok(())
}

pub fn cross_test(root: &Path, target_dir: &Path, fmu: &Path) -> Result<()> {
    let work = target_dir.join("cross-test");
    let source = root.join("tests/cross-host/fmi_host.c");
    let scripts = work.join("scripts");
    std::fs::create_dir_all(&scripts)?;
    let cases = cases()?;
    for (name, script) in &cases {
        std::fs::write(scripts.join(format!("{name}.txt")), script)?;
    }

    let mut reference: Vec<String> = Vec::new();
    let (mut passed, mut failed) = (0, 0);
    for runner in runners() {
        let dir = work.join(runner.folder);
        let library = extract(fmu, runner.folder, &dir)?;
        // A library refuses another FMU's GUID: WmrPlant's case runs WmrPlant's copy.
        let plant_library = extract(
            &fmu.with_file_name("WmrPlant.fmu"),
            runner.folder,
            &dir.join("plant"),
        )?;
        for library in [&library, &plant_library] {
            ensure!(
                library.extension().is_some_and(|e| e == runner.extension),
                "{} is not a .{} library",
                library.display(),
                runner.extension
            );
        }
        let host = dir.join(runner.host_file);
        let libs: &[&str] = if runner.folder == "win64" {
            &[]
        } else {
            &["-ldl"]
        };
        compile(runner.compiler, &source, &host, libs)?;
        if runner.folder == "win64" {
            // Wine 8.0 lacks bcryptprimitives.dll (std's ProcessPrng): a test-only stand-in
            // next to the host, never packaged. Real Windows 10 and later has the DLL.
            compile(
                runner.compiler,
                &root.join("tests/cross-host/bcryptprimitives.c"),
                &dir.join("bcryptprimitives.dll"),
                &["-shared", "-ladvapi32"],
            )?;
        }
        let started = Instant::now();
        for (index, (name, _)) in cases.iter().enumerate() {
            let script = scripts.join(format!("{name}.txt"));
            let library = if name == "me-plant" {
                &plant_library
            } else {
                &library
            };
            let transcript = run(&runner, &host, library, &script, &work)
                .with_context(|| format!("case {name}"))?;
            std::fs::write(dir.join(format!("{name}.out")), &transcript)?;
            if runner.folder == "linux64" {
                check_reference(name, &transcript).with_context(|| format!("case {name}"))?;
                reference.push(transcript);
                passed += 1;
                continue;
            }
            match first_difference(&reference[index], &transcript) {
                None => passed += 1,
                Some(difference) => {
                    failed += 1;
                    eprintln!(
                        "cross-test: {name} on {}: differs at {difference}",
                        runner.folder
                    );
                }
            }
        }
        if runner.folder == "linux64" {
            same_outputs(&cases, &reference, "me-tracking", "circle-model_based")?;
        }
        eprintln!(
            "cross-test: {} ran {} cases in {:.1} s",
            runner.folder,
            cases.len(),
            started.elapsed().as_secs_f64()
        );
    }
    println!("cross-test: {passed} passed, {failed} failed");
    if failed > 0 {
        bail!(
            "{failed} cases differ from linux64 (transcripts in {})",
            work.display()
        );
    }
    Ok(())
}
