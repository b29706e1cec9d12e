//! Address space an instance reserves up front. Its own test binary, so that no other test's
//! threads (stacks, malloc arenas of 64 MiB each) grow the process while it measures.

use wmr_fmi_harness::{vr, Harness, Status, Var};

/// The process's virtual size in bytes (statm's first field, in 4 KiB pages on x86-64).
fn virtual_size() -> u64 {
    let statm = std::fs::read_to_string("/proc/self/statm").expect("Linux /proc");
    statm
        .split_whitespace()
        .next()
        .unwrap()
        .parse::<u64>()
        .unwrap()
        * 4096
}

/// A robot that starts on its reference with a long stop time must not reserve a relative-band
/// buffer for every sample up front (it once took ~1.2 GB of address space per instance, which
/// aborts the host under `ulimit -v`).
#[test]
fn an_instance_reserves_little_address_space() {
    let host = Harness::default();
    let i = host.instantiate("on the reference");
    let on_reference = [0.0, 0.0, -std::f64::consts::FRAC_PI_2]; // xd0, yd0, thetad0
    let vrs = [vr(Var::X0), vr(Var::Y0), vr(Var::Theta0)];
    assert_eq!(i.set_reals(&vrs, &on_reference), Status::Ok);
    let before = virtual_size();
    i.initialize(Some(1e6));
    assert_eq!(i.do_step(0.0, 1.0), Status::Ok);
    let grown = virtual_size().saturating_sub(before);
    assert!(
        grown < 64 << 20,
        "one instance reserved {} MiB",
        grown >> 20
    );
}
