//! Resident memory stays flat over 10,000 instantiate/free cycles, each with initialisation,
//! a short step, an error (logged), and FMU states got, serialised, deserialised and freed.
//! The only test in its binary, so no other test allocates while the RSS is read.

use wmr_fmi_harness::{vr, Harness, Status, Var};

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

fn cycle(host: &Harness, k: usize) {
    let i = host.instantiate("cycle");
    let gain = 2.0 + (k % 7) as f64 * 0.25;
    assert_eq!(i.set_reals(&[vr(Var::K1)], &[gain]), Status::Ok);
    i.initialize(Some(1.0));
    assert_eq!(i.do_step(0.0, 0.25), Status::Ok);
    let (status, state) = i.get_state(None);
    assert_eq!(status, Status::Ok);
    let state = state.unwrap();
    let (status, bytes) = i.serialize(state);
    assert_eq!(status, Status::Ok);
    let (status, copy) = i.deserialize(&bytes);
    assert_eq!(status, Status::Ok);
    assert_eq!(i.set_state(copy.unwrap()), Status::Ok);
    assert_eq!(i.free_state(copy.unwrap()), Status::Ok);
    // Every other cycle leaves its state to fmi2FreeInstance.
    if k.is_multiple_of(2) {
        assert_eq!(i.free_state(state), Status::Ok);
    }
    // An error path, which formats and logs a message.
    assert_eq!(i.do_step(9.0, 1.0), Status::Error);
    assert_eq!(i.reset(), Status::Ok);
    host.clear();
}

#[test]
fn ten_thousand_cycles_keep_resident_memory_flat() {
    let host = Harness::default();
    for k in 0..WARM_UP {
        cycle(&host, k);
    }
    let before = rss();
    for k in 0..CYCLES {
        cycle(&host, k);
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
