//! Saved FMU states over seeded random runs: getting, serialising, deserialising and setting
//! a state at random points, into the same, a fresh or a used instance, and continuing,
//! reproduces the uninterrupted run bit for bit, through FMI 2.0 and FMI 3.0 (whose states
//! the other version refuses); corrupted serialised bytes (truncated, oversized, random
//! mutations, spliced) are always fmi2Error and change nothing.

mod reliability_common;

use std::ops::Range;

use proptest::prelude::RngExt;
use reliability_common::{outputs, restore, rng, save, Fmi, Run, Trace};
use wmr_fmi_harness::fmi3::Harness3;
use wmr_fmi_harness::{vr, Harness, Instance, Status, Var};
use wmr_tracking::model::ControllerKind;
use wmr_tracking::variables::Fmu;

/// Seeds of the random runs; each failure message names its seed.
const SEEDS: u64 = 24;
/// Seeds of the FMI 3.0 runs.
const SEEDS3: u64 = 8;
/// Simulated seconds per run (kept short: the tests also run unoptimised).
const SECONDS: f64 = 30.0;

fn uninterrupted<I: Fmi>(instantiate: &dyn Fn(&str) -> I, run: &Run) -> Trace {
    let instance = instantiate("uninterrupted");
    run.start(&instance);
    run.steps_from(&instance, 0)
}

/// Where to pick up a run that was saved at step `k`.
#[derive(Clone, Copy, Debug)]
enum Resume {
    /// fmi2SetFMUstate on the instance that saved it, after it ran on to the end.
    Rewind,
    /// Through bytes, into an instance that was only instantiated.
    Fresh,
    /// Through bytes, into an instance that ran another random run to its end.
    Used,
    /// Through bytes, over an existing state of that instance (updated in place).
    InPlace,
}

/// For each seed, a random run saved at random steps and resumed in each [`Resume`] way
/// continues as the uninterrupted run, bit for bit; `check_bytes` sees every state's bytes.
fn restored_states_continue<I: Fmi>(
    instantiate: &dyn Fn(&str) -> I,
    seeds: Range<u64>,
    check_bytes: &dyn Fn(&[u8]),
) {
    for seed in seeds {
        let mut rng = rng(seed);
        let run = Run::random(&mut rng, SECONDS);
        let expected = uninterrupted(instantiate, &run);
        let n = expected.len();
        for how in [Resume::Rewind, Resume::Fresh, Resume::Used, Resume::InPlace] {
            let k = rng.random_range(0..n);
            // Run up to step k, then save.
            let saver = instantiate("saver");
            run.start(&saver);
            assert_eq!(
                run.steps_between(&saver, 0, k),
                expected[..k],
                "seed {seed}"
            );
            let (state, bytes) = save(&saver);
            check_bytes(&bytes);
            let outputs_at_k = outputs(&saver);
            let target: I = match how {
                Resume::Rewind => {
                    assert_eq!(run.steps_from(&saver, k), expected[k..], "seed {seed}");
                    assert_eq!(saver.restore_state(state), Status::Ok);
                    assert_eq!(saver.drop_state(state), Status::Ok);
                    saver
                }
                Resume::Fresh => {
                    let fresh = instantiate("fresh");
                    restore(&fresh, &bytes);
                    fresh
                }
                Resume::Used => {
                    let used = instantiate("used");
                    let other = Run::random(&mut rng, SECONDS / 2.0);
                    other.start(&used);
                    let _ = other.steps_from(&used, 0);
                    restore(&used, &bytes);
                    used
                }
                Resume::InPlace => {
                    let host_of = instantiate("in place");
                    host_of.start(None);
                    assert_eq!(host_of.step(0.0, 1.0), Status::Ok);
                    let (_, existing) = host_of.new_state();
                    let existing = existing.expect("a state");
                    let (status, updated) = host_of.state_into(&bytes, existing);
                    assert_eq!(status, Status::Ok);
                    assert!(updated.is_some(), "updated in place");
                    assert_eq!(host_of.restore_state(existing), Status::Ok);
                    host_of
                }
            };
            assert_eq!(outputs(&target), outputs_at_k, "seed {seed} {how:?} at {k}");
            assert_eq!(
                run.steps_from(&target, k),
                expected[k..],
                "seed {seed}: {how:?} at step {k} of {n}, {run:?}"
            );
        }
    }
}

#[test]
fn a_restored_state_continues_the_run_bit_for_bit() {
    let host = Harness::default();
    restored_states_continue(&|name| host.instantiate(name), 0..SEEDS, &|_| {});
}

/// The same through FMI 3.0 (fewer seeds: the state code is shared); every state's bytes are
/// refused by an FMI 2.0 instance of the same FMU, whose states FMI 3.0 refuses in turn.
#[test]
fn a_restored_fmi3_state_continues_the_run_bit_for_bit_and_stays_in_its_version() {
    let host3 = Harness3::default();
    let host2 = Harness::new(false);
    let fmi2 = host2.instantiate("FMI 2.0");
    let (_, bytes2) = save(&fmi2);
    restored_states_continue(
        &|_| host3.instantiate(Fmu::Tracking),
        0..SEEDS3,
        &|bytes3| {
            assert_eq!(fmi2.deserialize(bytes3).0, Status::Error, "FMI 3.0 bytes");
            assert_eq!(fmi2.reset(), Status::Ok);
            let fmi3 = host3.instantiate(Fmu::Tracking);
            assert_eq!(fmi3.deserialize(&bytes2).0, Status::Error, "FMI 2.0 bytes");
        },
    );
}

#[test]
fn saving_and_restoring_at_every_step_changes_nothing() {
    // Many round trips in one run: each step is preceded by save, serialise, deserialise, set.
    let host = Harness::default();
    for seed in 100..103 {
        let run = Run::random(&mut rng(seed), 3.0);
        let expected = uninterrupted(&|name| host.instantiate(name), &run);
        let instance = host.instantiate("round trips");
        run.start(&instance);
        for (k, want) in expected.iter().enumerate() {
            let (state, bytes) = save(&instance);
            assert_eq!(instance.free_state(state), Status::Ok);
            restore(&instance, &bytes);
            assert_eq!(
                run.steps_between(&instance, k, k + 1)[0],
                *want,
                "seed {seed} step {k}"
            );
        }
    }
}

/// Serialised states of several kinds: from each reachable machine state, of random runs.
fn samples(host: &Harness) -> Vec<Vec<u8>> {
    let mut all = Vec::new();
    for seed in 200..204 {
        let run = Run::random(&mut rng(seed), 4.0);
        let i = host.instantiate("sample");
        all.push(save(&i).1); // Instantiated
        run.start(&i);
        all.push(save(&i).1); // StepComplete at t = 0
        let trace = run.steps_from(&i, 0);
        all.push(save(&i).1); // later, or StepFailed
        if trace.last().is_some_and(|(s, _)| *s == Status::Ok) {
            assert_eq!(i.terminate(), Status::Ok);
            all.push(save(&i).1); // Terminated
        }
        assert_eq!(i.do_step(-1.0, 1.0), Status::Error);
        all.push(save(&i).1); // Error
    }
    all
}

/// Whether `bytes` deserialise; the instance is reset afterwards (a failure leaves it in Error).
fn accepted(instance: &Instance, bytes: &[u8]) -> bool {
    let (status, state) = instance.deserialize(bytes);
    assert_ne!(status, Status::Fatal);
    assert_eq!(
        status == Status::Ok,
        state.is_some(),
        "a state exactly when OK"
    );
    if let Some(state) = state {
        assert_eq!(instance.free_state(state), Status::Ok);
    }
    assert_eq!(instance.reset(), Status::Ok);
    status == Status::Ok
}

#[test]
fn every_corruption_of_serialized_bytes_is_rejected() {
    let host = Harness::new(false);
    let samples = samples(&host);
    let target = host.instantiate("target");
    let mut rng = rng(300);
    let mut tried = 0;
    for bytes in &samples {
        assert!(accepted(&target, bytes), "an intact state is accepted");
        let mut cases: Vec<(String, Vec<u8>)> = vec![
            ("empty".into(), Vec::new()),
            ("one byte".into(), bytes[..1].to_vec()),
            ("oversized".into(), [bytes.as_slice(), &[0]].concat()),
            ("doubled".into(), bytes.repeat(2)),
        ];
        for len in [0, 3, 4, 8, 45, 46, 50, 53, 54, 55, bytes.len() - 1] {
            cases.push((format!("truncated to {len}"), bytes[..len].to_vec()));
        }
        for _ in 0..300 {
            let mut m = bytes.clone();
            let what = match rng.random_range(0..4u8) {
                0 => {
                    // One to eight random bytes anywhere (multi-site: a 2^-32 chance to pass CRC-32).
                    for _ in 0..rng.random_range(1..=8u8) {
                        let at = rng.random_range(0..m.len());
                        m[at] = rng.random();
                    }
                    "random bytes"
                }
                1 => {
                    let at = rng.random_range(0..m.len());
                    m[at] ^= 1 << rng.random_range(0..8u8);
                    "one bit"
                }
                2 => {
                    let (a, b) = (rng.random_range(0..m.len()), rng.random_range(0..m.len()));
                    m.swap(a, b);
                    "swapped bytes"
                }
                _ => {
                    let cut = rng.random_range(0..m.len());
                    m.truncate(cut);
                    m.extend((0..rng.random_range(1..64usize)).map(|_| rng.random::<u8>()));
                    "cut and extended"
                }
            };
            if m != *bytes {
                cases.push((what.into(), m));
            }
        }
        // Another state's payload under this header, and the other way round.
        for other in samples.iter().filter(|o| o.len() > 54 && *o != bytes) {
            cases.push(("spliced".into(), [&bytes[..54], &other[54..]].concat()));
        }
        for (what, case) in cases {
            tried += 1;
            assert!(
                !accepted(&target, &case),
                "{what}: corrupted bytes were accepted ({} of {} bytes)",
                case.len(),
                bytes.len()
            );
        }
    }
    eprintln!("{tried} corruptions tried");
    assert!(tried > 5000, "{tried} corruptions tried");
}

#[test]
fn a_rejected_deserialisation_into_an_existing_state_leaves_it_untouched() {
    let host = Harness::new(false);
    let samples = samples(&host);
    let i = host.instantiate("keeper");
    i.initialize(None);
    assert_eq!(i.do_step(0.0, 2.0), Status::Ok);
    let (state, original) = save(&i);
    let mut corrupt = samples[2].clone();
    let at = corrupt.len() - 1;
    corrupt[at] ^= 0x80;
    let (status, after) = i.deserialize_into(&corrupt, state);
    assert_eq!((status, after), (Status::Error, Some(state)));
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.serialize(state), (Status::Ok, original), "unchanged");
    assert_eq!(i.set_state(state), Status::Ok);
    assert_eq!(i.do_step(2.0, 1.0), Status::Ok, "and still usable");
}

/// Offsets in a serialised state (src/fmi2/snapshot.rs): length, CRC-32, payload.
const LENGTH_AT: usize = 46;
const CRC_AT: usize = 50;
const HEADER_LEN: usize = 54;

/// `bytes` with every f64 `from` in the payload replaced by `to`, length and CRC made valid
/// again: what a host (or a bug) could hand over that passes the checksum.
fn reseal_replacing(bytes: &[u8], from: f64, to: f64) -> Vec<u8> {
    let mut out = bytes.to_vec();
    let (pattern, replacement) = (from.to_le_bytes(), to.to_le_bytes());
    let mut replaced = 0;
    for at in HEADER_LEN..out.len() - 7 {
        if out[at..at + 8] == pattern {
            out[at..at + 8].copy_from_slice(&replacement);
            replaced += 1;
        }
    }
    assert!(replaced > 0, "{from} not found in the payload");
    let length = (out.len() - HEADER_LEN) as u32;
    out[LENGTH_AT..CRC_AT].copy_from_slice(&length.to_le_bytes());
    let crc = crc32fast::hash(&out[HEADER_LEN..]);
    out[CRC_AT..HEADER_LEN].copy_from_slice(&crc.to_le_bytes());
    out
}

/// A state whose communication time is 1e9 while its run stands at t = 0.43 is impossible:
/// accepting it would make fmi2DoStep(1e9, 0.01) run 1e11 internal steps.
#[test]
fn a_resealed_state_whose_times_disagree_is_rejected() {
    let host = Harness::new(false);
    let i = host.instantiate("forger");
    i.initialize(None);
    // 0.4375 is off the 0.01 grid: only the communication and last successful times hold it.
    assert_eq!(i.do_step(0.0, 0.4375), Status::Ok);
    let (_, bytes) = save(&i);
    let sane = reseal_replacing(&bytes, 0.4375, 0.4375);
    assert_eq!(sane, bytes, "re-sealing unchanged bytes is the identity");
    let forged = reseal_replacing(&bytes, 0.4375, 1e9);
    let fresh = host.instantiate("victim");
    assert_eq!(
        fresh.deserialize(&forged).0,
        Status::Error,
        "a communication time 1e9 s after the run's time is an impossible state"
    );
}

/// Found by the fuzzer's restore oracle: a huge gain (valid: it is positive) made the first
/// sample's torque infinite, so the run held a state no FMU state may hold, which then did
/// not restore. Such a first sample is now refused where the run is built, naming the value.
#[test]
fn a_first_sample_that_is_not_finite_is_refused_so_every_state_restores() {
    let host = Harness::default();
    let i = host.instantiate("huge gain");
    assert_eq!(
        i.set_integers(
            &[vr(Var::Controller)],
            &[ControllerKind::Backstepping as i32]
        ),
        Status::Ok
    );
    assert_eq!(i.set_reals(&[vr(Var::C1)], &[f64::MAX]), Status::Ok);
    assert_eq!(i.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    // Reading an output builds the run: refused, and no run is kept.
    assert_eq!(i.get_reals(&[vr(Var::Tau1)]).0, Status::Error);
    assert!(
        host.logged(&["the first sample (t = 0) gives tau1 = ", "not finite"]),
        "{:?}",
        host.records()
    );
    let (_, bytes) = save(&i);
    let fresh = host.instantiate("fresh");
    assert_eq!(
        fresh.deserialize(&bytes).0,
        Status::Ok,
        "the state restores"
    );
    assert_eq!(i.reset(), Status::Ok);
    assert_eq!(i.set_reals(&[vr(Var::C1)], &[f64::MAX]), Status::Ok);
    let backstepping = ControllerKind::Backstepping as i32;
    assert_eq!(
        i.set_integers(&[vr(Var::Controller)], &[backstepping]),
        Status::Ok
    );
    assert_eq!(i.setup_experiment(0.0, None), Status::Ok);
    assert_eq!(i.enter_initialization_mode(), Status::Ok);
    assert_eq!(i.exit_initialization_mode(), Status::Error);
}

/// The same through the reference inputs: after initialisation, inputs whose sample would
/// not be finite are refused (as WmrController refuses such a measurement) and not stored.
#[test]
fn reference_inputs_that_make_a_sample_not_finite_are_refused_and_not_stored() {
    let host = Harness::default();
    let i = host.instantiate("huge input");
    assert_eq!(
        i.set_integers(&[vr(Var::ReferenceSource)], &[2]),
        Status::Ok
    );
    i.initialize(None);
    let before = outputs(&i);
    assert_eq!(i.set_reals(&[vr(Var::InputVd)], &[f64::MAX]), Status::Error);
    assert!(
        host.logged(&[
            "input.vd = 1797693134862315",
            "tau1 = NaN, which is not finite"
        ]),
        "{:?}",
        host.records()
    );
    assert_eq!(outputs(&i), before, "nothing stored");
    assert_eq!(i.get_reals(&[vr(Var::InputVd)]).1, [0.2]);
    let (_, bytes) = save(&i);
    assert_eq!(host.instantiate("fresh").deserialize(&bytes).0, Status::Ok);
}
