//! The reliability suite for WmrController and WmrPlant, over seeded random closed loops (a
//! controller and a plant instance wired by a feedthrough master, random scenario,
//! controller, gains, initial pose and grid): saved states of either FMU, restored into the
//! same, a fresh or a used instance, continue the loop bit for bit; a state never crosses
//! from one FMU to another (by handle or by bytes, even with the GUID forged); corrupted bytes
//! are rejected; loops in parallel threads equal the same loops one after another.

mod reliability_common;

use std::sync::Barrier;
use std::thread;

use proptest::prelude::RngExt;
use proptest::test_runner::TestRng;
use reliability_common::{open, outputs_of, restore, rng, save, Run, Trace};
use wmr_fmi_harness::{vr, Harness, Instance, Status, Var};
use wmr_tracking::fmi2::variables::{Causality, Fmu};

const STATE: [Var; 5] = [Var::X, Var::Y, Var::Theta, Var::V, Var::W];
const TORQUES: [Var; 2] = [Var::Tau1, Var::Tau2];
const SPLIT: [Fmu; 2] = [Fmu::Controller, Fmu::Plant];
/// Offsets in a serialised state (src/fmi2/snapshot.rs): the GUID, the payload.
const GUID_AT: usize = 8;
const HEADER_LEN: usize = 54;
const CRC_AT: usize = 50;

fn vrs(vars: &[Var]) -> Vec<u32> {
    vars.iter().map(|v| vr(*v)).collect()
}

/// One random closed loop: a [`Run`] of the reliability suite on a grid the split loop can
/// follow (the controller's torque is held over each communication step, so a coarse grid
/// is another, often unstable, loop).
#[derive(Clone, Debug)]
struct Loop(Run);

impl Loop {
    fn random(rng: &mut TestRng, seconds: f64) -> Self {
        let mut run = Run::random(rng, seconds);
        let grid = [0.01, 0.02, 0.05][rng.random_range(0..3usize)];
        let mut steps = Vec::new();
        let mut t = 0.0;
        while t < seconds {
            let h = if rng.random_bool(0.1) {
                rng.random_range(0.001..0.05)
            } else {
                grid
            };
            steps.push(h);
            t += h;
        }
        run.stop = run.stop.map(|_| t + 1.0);
        run.steps = steps;
        Self(run)
    }

    /// Sets each FMU's own parameters, initialises the plant, measures its state into the
    /// controller, and initialises the controller.
    fn start(&self, c: &Instance, p: &Instance) {
        let run = &self.0;
        for (instance, fmu) in [(p, Fmu::Plant), (c, Fmu::Controller)] {
            assert_eq!(instance.setup_experiment(0.0, run.stop), Status::Ok);
            assert_eq!(instance.enter_initialization_mode(), Status::Ok);
            let (refs, values): (Vec<u32>, Vec<f64>) = run
                .reals
                .iter()
                .filter(|(r, _)| {
                    let v = wmr_tracking::variables::variable(*r).expect("declared");
                    v.in_fmu(fmu)
                        .is_some_and(|v| v.causality == Causality::Parameter)
                })
                .copied()
                .unzip();
            assert_eq!(instance.set_reals(&refs, &values), Status::Ok, "{fmu:?}");
        }
        assert_eq!(
            c.set_integers(&[vr(Var::Controller)], &[run.controller as i32]),
            Status::Ok
        );
        assert_eq!(p.exit_initialization_mode(), Status::Ok);
        let (_, state) = p.get_reals(&vrs(&STATE));
        assert_eq!(c.set_reals(&vrs(&STATE), &state), Status::Ok);
        assert_eq!(c.exit_initialization_mode(), Status::Ok);
    }

    /// Steps `from..to`: each step the plant's state to the controller, its torques to the
    /// plant, then both step. Records the first status that is not OK (or OK) and both
    /// FMUs' outputs; stops at the first that is not OK.
    fn steps_between(&self, c: &Instance, p: &Instance, from: usize, to: usize) -> Trace {
        let run = &self.0;
        let mut t = run.time_at(from);
        let mut trace = Vec::new();
        for h in &run.steps[from..to] {
            let (_, state) = p.get_reals(&vrs(&STATE));
            let mut status = c.set_reals(&vrs(&STATE), &state);
            if status == Status::Ok {
                let (_, torques) = c.get_reals(&vrs(&TORQUES));
                status = p.set_reals(&vrs(&TORQUES), &torques);
            }
            for instance in [c, p] {
                if status == Status::Ok {
                    status = instance.do_step(t, *h);
                }
            }
            let mut out = outputs_of(c, Fmu::Controller);
            out.extend(outputs_of(p, Fmu::Plant));
            trace.push((status, out));
            if status != Status::Ok {
                break;
            }
            t += h;
        }
        trace
    }

    fn steps_from(&self, c: &Instance, p: &Instance, from: usize) -> Trace {
        self.steps_between(c, p, from, self.0.steps.len())
    }
}

fn pair(host: &Harness) -> (Instance<'_>, Instance<'_>) {
    (
        open(host, Fmu::Controller, "controller"),
        open(host, Fmu::Plant, "plant"),
    )
}

fn uninterrupted(host: &Harness, run: &Loop) -> Trace {
    let (c, p) = pair(host);
    run.start(&c, &p);
    run.steps_from(&c, &p, 0)
}

/// Where to pick up a loop saved at step `k`.
#[derive(Clone, Copy, Debug)]
enum Resume {
    /// fmi2SetFMUstate on the instances that saved it, after they ran on to the end.
    Rewind,
    /// Through bytes, into instances that were only instantiated.
    Fresh,
    /// Through bytes, into instances that ran another random loop to its end.
    Used,
    /// Through bytes, over an existing state of each instance (updated in place).
    InPlace,
}

#[test]
fn restored_controller_and_plant_states_continue_the_loop_bit_for_bit() {
    let host = Harness::default();
    let mut long = 0;
    for seed in 0..16 {
        let mut rng = rng(500 + seed);
        let run = Loop::random(&mut rng, 10.0);
        let expected = uninterrupted(&host, &run);
        let n = expected.len();
        long += usize::from(n > 100);
        for how in [Resume::Rewind, Resume::Fresh, Resume::Used, Resume::InPlace] {
            let k = rng.random_range(0..n);
            let (c, p) = pair(&host);
            run.start(&c, &p);
            assert_eq!(
                run.steps_between(&c, &p, 0, k),
                expected[..k],
                "seed {seed}"
            );
            let ((cs, c_bytes), (ps, p_bytes)) = (save(&c), save(&p));
            let at_k = (outputs_of(&c, Fmu::Controller), outputs_of(&p, Fmu::Plant));
            let (c, p) = match how {
                Resume::Rewind => {
                    assert_eq!(run.steps_from(&c, &p, k), expected[k..], "seed {seed}");
                    for (i, s) in [(&c, cs), (&p, ps)] {
                        assert_eq!(i.set_state(s), Status::Ok);
                        assert_eq!(i.free_state(s), Status::Ok);
                    }
                    (c, p)
                }
                Resume::Fresh | Resume::Used => {
                    let (c2, p2) = pair(&host);
                    if matches!(how, Resume::Used) {
                        let other = Loop::random(&mut rng, 3.0);
                        other.start(&c2, &p2);
                        let _ = other.steps_from(&c2, &p2, 0);
                    }
                    restore(&c2, &c_bytes);
                    restore(&p2, &p_bytes);
                    (c2, p2)
                }
                Resume::InPlace => {
                    let (c2, p2) = pair(&host);
                    for (i, bytes) in [(&c2, &c_bytes), (&p2, &p_bytes)] {
                        i.initialize(None);
                        let (_, existing) = i.get_state(None);
                        let existing = existing.expect("a state");
                        let (status, updated) = i.deserialize_into(bytes, existing);
                        assert_eq!((status, updated), (Status::Ok, Some(existing)));
                        assert_eq!(i.set_state(existing), Status::Ok);
                    }
                    (c2, p2)
                }
            };
            let now = (outputs_of(&c, Fmu::Controller), outputs_of(&p, Fmu::Plant));
            assert_eq!(now, at_k, "seed {seed} {how:?} at {k}");
            assert_eq!(
                run.steps_from(&c, &p, k),
                expected[k..],
                "seed {seed}: {how:?} at step {k} of {n}, {run:?}"
            );
        }
    }
    assert!(long >= 8, "only {long} of 16 loops ran over 100 steps");
}

#[test]
fn saving_and_restoring_both_at_every_step_changes_nothing() {
    let host = Harness::default();
    for seed in 600..602 {
        let run = Loop::random(&mut rng(seed), 2.0);
        let expected = uninterrupted(&host, &run);
        let (c, p) = pair(&host);
        run.start(&c, &p);
        for (k, want) in expected.iter().enumerate() {
            for i in [&c, &p] {
                let (state, bytes) = save(i);
                assert_eq!(i.free_state(state), Status::Ok);
                restore(i, &bytes);
            }
            assert_eq!(
                run.steps_between(&c, &p, k, k + 1)[0],
                *want,
                "seed {seed} step {k}"
            );
        }
    }
}

/// Serialised states of `fmu` in each machine state it reaches, from a random loop.
fn samples(host: &Harness, fmu: Fmu, seed: u64) -> Vec<Vec<u8>> {
    let run = Loop::random(&mut rng(seed), 2.0);
    let (c, p) = pair(host);
    let mine = if fmu == Fmu::Controller { &c } else { &p };
    let mut all = vec![save(mine).1]; // Instantiated
    run.start(&c, &p);
    all.push(save(mine).1); // StepComplete at t = 0
    let _ = run.steps_from(&c, &p, 0);
    all.push(save(mine).1); // later, or StepFailed / Error
    assert_eq!(mine.do_step(-1.0, 1.0), Status::Error);
    all.push(save(mine).1); // Error
    all
}

fn tracking_samples(host: &Harness) -> Vec<Vec<u8>> {
    let i = host.instantiate("tracking");
    let mut all = vec![save(&i).1];
    i.initialize(None);
    assert_eq!(i.do_step(0.0, 1.0), Status::Ok);
    all.push(save(&i).1);
    all
}

/// Whether `bytes` deserialise into `instance`; it is reset afterwards.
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

/// `bytes` under `fmu`'s GUID: a forgery the payload's consistency checks must see through.
fn relabelled(bytes: &[u8], fmu: Fmu) -> Vec<u8> {
    let mut out = bytes.to_vec();
    out[GUID_AT..GUID_AT + 38].copy_from_slice(wmr_tracking::guid(fmu).as_bytes());
    out
}

#[test]
fn a_state_never_crosses_from_one_fmu_to_another() {
    let host = Harness::default();
    let mut of: Vec<(Fmu, Vec<Vec<u8>>)> = SPLIT
        .iter()
        .map(|fmu| (*fmu, samples(&host, *fmu, 700)))
        .collect();
    of.push((Fmu::Tracking, tracking_samples(&host)));
    for (maker, all) in &of {
        let own = open(&host, *maker, "own");
        for target in Fmu::ALL.into_iter().filter(|t| t != maker) {
            let other = open(&host, target, "other");
            // The first sample was saved before initialisation, the others hold a run.
            for (k, bytes) in all.iter().enumerate() {
                assert!(accepted(&own, bytes), "{maker:?} restores its own state");
                assert!(
                    !accepted(&other, bytes),
                    "{target:?} accepted a state of {maker:?}"
                );
                assert!(host.logged(&[
                    "made by an FMU with GUID",
                    wmr_tracking::guid(*maker),
                    wmr_tracking::guid(target)
                ]));
                // Under the target's GUID, a state that holds a run is still refused: the
                // run names its kind. (One without a run holds only parameters and inputs,
                // which the target validates itself at initialisation.)
                host.clear();
                let forged = accepted(&other, &relabelled(bytes, target));
                if k > 0 {
                    assert!(!forged, "{target:?} accepted a relabelled run of {maker:?}");
                    let why = format!("holds a run of {}", maker.model_identifier());
                    assert!(host.logged(&[&why]), "{:?}", host.records());
                }
            }
            // By handle: another instance's state is foreign, whatever its FMU.
            let (status, state) = own.get_state(None);
            assert_eq!(status, Status::Ok);
            assert_eq!(other.set_state(state.unwrap()), Status::Error);
            assert_eq!(other.free_state(state.unwrap()), Status::Error);
            assert_eq!(other.reset(), Status::Ok);
            other.initialize(None);
            assert_eq!(other.do_step(0.0, 0.01), Status::Ok, "and still usable");
        }
    }
}

#[test]
fn corrupted_bytes_of_either_fmu_are_rejected() {
    let host = Harness::new(false);
    let mut rng = rng(800);
    let mut tried = 0;
    for fmu in SPLIT {
        let target = open(&host, fmu, "target");
        for bytes in samples(&host, fmu, 801) {
            assert!(accepted(&target, &bytes), "an intact state is accepted");
            let mut cases = vec![Vec::new(), bytes[..bytes.len() - 1].to_vec()];
            cases.push([bytes.as_slice(), &[0]].concat());
            for _ in 0..300 {
                let mut m = bytes.clone();
                let at = rng.random_range(0..m.len());
                match rng.random_range(0..3u8) {
                    0 => m[at] ^= 1 << rng.random_range(0..8u8),
                    1 => m.truncate(at),
                    _ => m[at] = m[at].wrapping_add(rng.random_range(1..=255u8)),
                }
                cases.push(m);
            }
            for case in cases {
                tried += 1;
                assert!(
                    !accepted(&target, &case),
                    "{fmu:?}: corrupted bytes were accepted ({} of {} bytes)",
                    case.len(),
                    bytes.len()
                );
            }
            // A payload byte changed and the checksum fixed up: rejected by the decoder or
            // its consistency checks, or a state that works (never a crash).
            let mut forged = bytes.clone();
            let last = forged.len() - 1;
            forged[last] ^= 0x55;
            let crc = crc32fast::hash(&forged[HEADER_LEN..]);
            forged[CRC_AT..HEADER_LEN].copy_from_slice(&crc.to_le_bytes());
            let _ = accepted(&target, &forged);
        }
    }
    assert!(tried > 2000, "{tried} corruptions tried");
}

fn workers() -> usize {
    2 * thread::available_parallelism().map_or(2, |n| n.get())
}

/// Worker `index`'s loop with its own host and instances, saved and restored through bytes
/// half-way; the trace.
fn worker(index: usize, start: Option<&Barrier>) -> Trace {
    let host = Harness::default();
    let run = Loop::random(&mut rng(900 + index as u64), 15.0);
    let (c, p) = pair(&host);
    run.start(&c, &p);
    if let Some(barrier) = start {
        barrier.wait();
    }
    let half = run.0.steps.len() / 2;
    let mut trace = run.steps_between(&c, &p, 0, half);
    for i in [&c, &p] {
        let (state, bytes) = save(i);
        assert_eq!(i.free_state(state), Status::Ok);
        restore(i, &bytes);
    }
    if trace.last().is_none_or(|(s, _)| *s == Status::Ok) {
        trace.extend(run.steps_from(&c, &p, half));
    }
    let names = ["controller", "plant"];
    assert!(host
        .records()
        .iter()
        .all(|r| names.contains(&r.instance.as_str())));
    trace
}

#[test]
fn controller_and_plant_instances_in_parallel_threads_match_sequential_runs_bit_for_bit() {
    let n = workers();
    let sequential: Vec<Trace> = (0..n).map(|i| worker(i, None)).collect();
    let barrier = Barrier::new(n);
    let parallel: Vec<Trace> = thread::scope(|s| {
        let handles: Vec<_> = (0..n)
            .map(|i| {
                let barrier = &barrier;
                s.spawn(move || worker(i, Some(barrier)))
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    for (i, (p, q)) in parallel.iter().zip(&sequential).enumerate() {
        assert!(p.len() > 10, "worker {i} ran {} steps", p.len());
        assert!(
            p == q,
            "worker {i}: the parallel loop differs from the sequential one"
        );
    }
    assert!(
        sequential.windows(2).all(|w| w[0] != w[1]),
        "the workers run different loops"
    );
}
