//! Resident memory stays flat over 10,000 instantiate/free cycles of each FMU (WmrTracking,
//! WmrController, WmrPlant) through each FMI version, each with initialisation, inputs, a
//! short step, an error (logged), and FMU states got, serialised, deserialised and freed.
//! The only test in its binary, so no other test allocates while the RSS is read.

mod reliability_common;

use reliability_common::{open, Fmi};
use wmr_fmi_harness::fmi3::Harness3;
use wmr_fmi_harness::{vr, Harness, Status, Var};
use wmr_tracking::variables::Fmu;

const WARM_UP: usize = 1_000;
const CYCLES: usize = 10_000;
/// Allowed growth: allocator noise; a leak of even 105 bytes a cycle would exceed it.
const SLACK: u64 = 1 << 20;

/// Resident set size in bytes: statm's second field (pages) times the page size.
fn rss() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("Linux /proc");
    let pages: u64 = statm.split_whitespace().nth(1).unwrap().parse().unwrap();
    pages * page_size()
}

/// The page size, from the kernel's own accounting (statm counts pages of this size).
fn page_size() -> u64 {
    let smaps = std::fs::read_to_string("/proc/self/smaps").unwrap_or_default();
    smaps
        .lines()
        .find_map(|l| l.strip_prefix("KernelPageSize:"))
        .and_then(|kb| kb.trim().trim_end_matches("kB").trim().parse::<u64>().ok())
        .map_or(4096, |kb| kb * 1024)
}

/// Sets up `i`, an instance of `fmu`: a parameter each cycle changes (its robot's mass,
/// which all three have), its inputs, initialisation and a step.
fn start(i: &impl Fmi, fmu: Fmu, k: usize) {
    let mass = 50.0 + (k % 7) as f64 * 2.5;
    assert_eq!(i.put_reals(&[vr(Var::Mass)], &[mass]), Status::Ok);
    let inputs = match fmu {
        Fmu::Tracking => vec![(Var::InputVd, 0.2)],
        Fmu::Controller => vec![(Var::X, -0.5), (Var::Y, -0.5), (Var::Theta, -0.7)],
        Fmu::Plant => vec![(Var::Tau1, 0.5), (Var::Tau2, -0.25)],
    };
    let (vrs, values): (Vec<u32>, Vec<f64>) = inputs.iter().map(|(v, x)| (vr(*v), *x)).unzip();
    assert_eq!(i.put_reals(&vrs, &values), Status::Ok, "{fmu:?}");
    i.start(Some(1.0));
    assert_eq!(i.put_reals(&vrs, &values), Status::Ok, "{fmu:?}");
    assert_eq!(i.step(0.0, 0.25), Status::Ok, "{fmu:?}");
}

fn cycle(host: &Harness, host3: &Harness3, k: usize) {
    for fmu in Fmu::ALL {
        cycle_of(&open(host, fmu, "cycle"), fmu, k);
        cycle_of(&host3.instantiate(fmu), fmu, k);
    }
    host.clear();
    host3.clear();
}

fn cycle_of(i: &impl Fmi, fmu: Fmu, k: usize) {
    start(i, fmu, k);
    let (status, state) = i.new_state();
    assert_eq!(status, Status::Ok);
    let state = state.unwrap();
    let (status, bytes) = i.bytes_of(state);
    assert_eq!(status, Status::Ok);
    let (status, copy) = i.state_of(&bytes);
    assert_eq!(status, Status::Ok);
    assert_eq!(i.restore_state(copy.unwrap()), Status::Ok);
    assert_eq!(i.drop_state(copy.unwrap()), Status::Ok);
    // Every other cycle leaves its state to the instance's freeing.
    if k.is_multiple_of(2) {
        assert_eq!(i.drop_state(state), Status::Ok);
    }
    // An error path, which formats and logs a message.
    assert_eq!(i.step(9.0, 1.0), Status::Error);
    assert_eq!(i.reset_instance(), Status::Ok);
}

#[test]
fn ten_thousand_cycles_keep_resident_memory_flat() {
    let (host, host3) = (Harness::default(), Harness3::default());
    for k in 0..WARM_UP {
        cycle(&host, &host3, k);
    }
    let before = rss();
    for k in 0..CYCLES {
        cycle(&host, &host3, k);
    }
    let after = rss();
    let growth = after.saturating_sub(before);
    eprintln!(
        "RSS after {WARM_UP} warm-up cycles: {} KiB; after {CYCLES} more: {} KiB (growth {} KiB)",
        before / 1024,
        after / 1024,
        growth / 1024
    );
    assert!(
        growth < SLACK,
        "RSS grew by {growth} bytes over {CYCLES} cycles"
    );
}
