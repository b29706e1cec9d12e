//! Shared by the reliability tests: seeded random runs (scenario, controller, gains, initial
//! pose, communication grid), a bit-exact trace of every output, and FMU-state helpers, for
//! FMI 2.0 and FMI 3.0 instances alike (through [`Fmi`]).
// Each test crate uses a different subset of these helpers.
#![allow(dead_code)]

use proptest::prelude::RngExt;
use proptest::test_runner::{RngAlgorithm, TestRng};
use wmr_fmi_harness::fmi3::{Instance3, State3};
use wmr_fmi_harness::{vr, Instance, State, Status, Var, VARIABLES};
use wmr_tracking::fmi2::variables::{table, Causality, Fmu, Kind};
use wmr_tracking::model::{ControllerKind, Params, Scenario};

/// What the runs and state helpers need of an instance, of either FMI version: WmrTracking's
/// outputs are read in the same order through both, so their traces compare bit for bit.
pub trait Fmi {
    /// The version's FMU-state handle.
    type State: Copy;
    /// fmi2SetReal / fmi3SetFloat64.
    fn put_reals(&self, vrs: &[u32], values: &[f64]) -> Status;
    /// An Enumeration parameter: fmi2SetInteger / fmi3SetInt64.
    fn put_enumeration(&self, vr: u32, value: i32) -> Status;
    /// fmi2SetBoolean / fmi3SetBoolean.
    fn put_boolean(&self, vr: u32, value: bool) -> Status;
    /// Initialisation from t = 0 to `stop`, asserted OK.
    fn start(&self, stop: Option<f64>);
    /// fmi2DoStep / fmi3DoStep (its out-parameters checked by the harness).
    fn step(&self, t: f64, h: f64) -> Status;
    /// The Real, Integer (Int32) and Boolean outputs of `of`.
    fn output_values(&self, of: &[Vec<u32>; 3]) -> (Vec<f64>, Vec<i32>, Vec<bool>);
    /// A new FMU state.
    fn new_state(&self) -> (Status, Option<Self::State>);
    /// Size, then serialise.
    fn bytes_of(&self, state: Self::State) -> (Status, Vec<u8>);
    /// Deserialise into a new state.
    fn state_of(&self, bytes: &[u8]) -> (Status, Option<Self::State>);
    /// Deserialise over an existing state (updated in place).
    fn state_into(&self, bytes: &[u8], existing: Self::State) -> (Status, Option<Self::State>);
    /// Set the instance to a state.
    fn restore_state(&self, state: Self::State) -> Status;
    /// Free a state.
    fn drop_state(&self, state: Self::State) -> Status;
    /// fmi2Reset / fmi3Reset.
    fn reset_instance(&self) -> Status;
}

impl Fmi for Instance<'_> {
    type State = State;
    fn put_reals(&self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_reals(vrs, values)
    }
    fn put_enumeration(&self, vr: u32, value: i32) -> Status {
        self.set_integers(&[vr], &[value])
    }
    fn put_boolean(&self, vr: u32, value: bool) -> Status {
        self.set_booleans(&[vr], &[value])
    }
    fn start(&self, stop: Option<f64>) {
        self.initialize(stop);
    }
    fn step(&self, t: f64, h: f64) -> Status {
        self.do_step(t, h)
    }
    fn output_values(&self, of: &[Vec<u32>; 3]) -> (Vec<f64>, Vec<i32>, Vec<bool>) {
        let (status, reals) = self.get_reals(&of[0]);
        assert_eq!(status, Status::Ok);
        let (status, integers) = self.get_integers(&of[1]);
        assert_eq!(status, Status::Ok);
        let (status, booleans) = self.get_booleans(&of[2]);
        assert_eq!(status, Status::Ok);
        (reals, integers, booleans)
    }
    fn new_state(&self) -> (Status, Option<State>) {
        self.get_state(None)
    }
    fn bytes_of(&self, state: State) -> (Status, Vec<u8>) {
        self.serialize(state)
    }
    fn state_of(&self, bytes: &[u8]) -> (Status, Option<State>) {
        self.deserialize(bytes)
    }
    fn state_into(&self, bytes: &[u8], existing: State) -> (Status, Option<State>) {
        self.deserialize_into(bytes, existing)
    }
    fn restore_state(&self, state: State) -> Status {
        self.set_state(state)
    }
    fn drop_state(&self, state: State) -> Status {
        self.free_state(state)
    }
    fn reset_instance(&self) -> Status {
        self.reset()
    }
}

impl Fmi for Instance3<'_> {
    type State = State3;
    fn put_reals(&self, vrs: &[u32], values: &[f64]) -> Status {
        self.set_float64(vrs, values)
    }
    fn put_enumeration(&self, vr: u32, value: i32) -> Status {
        self.set_int64(&[vr], &[i64::from(value)])
    }
    fn put_boolean(&self, vr: u32, value: bool) -> Status {
        self.set_boolean(&[vr], &[u8::from(value)])
    }
    fn start(&self, stop: Option<f64>) {
        self.initialize(stop);
    }
    fn step(&self, t: f64, h: f64) -> Status {
        let (status, report) = self.do_step(t, h);
        // What FMI 3.0 adds to a step's status must agree with it.
        assert!(!report.event_handling_needed && !report.early_return);
        assert_eq!(report.terminate_simulation, status == Status::Discard);
        if status == Status::Ok {
            assert_eq!(report.last_successful_time.to_bits(), (t + h).to_bits());
        }
        status
    }
    fn output_values(&self, of: &[Vec<u32>; 3]) -> (Vec<f64>, Vec<i32>, Vec<bool>) {
        let (status, reals) = self.get_float64(&of[0]);
        assert_eq!(status, Status::Ok);
        let (status, integers) = self.get_int32(&of[1]);
        assert_eq!(status, Status::Ok);
        let (status, booleans) = self.get_boolean(&of[2]);
        assert_eq!(status, Status::Ok);
        (reals, integers, booleans)
    }
    fn new_state(&self) -> (Status, Option<State3>) {
        self.get_state(None)
    }
    fn bytes_of(&self, state: State3) -> (Status, Vec<u8>) {
        self.serialize(state)
    }
    fn state_of(&self, bytes: &[u8]) -> (Status, Option<State3>) {
        self.deserialize(bytes)
    }
    fn state_into(&self, bytes: &[u8], existing: State3) -> (Status, Option<State3>) {
        self.deserialize_into(bytes, existing)
    }
    fn restore_state(&self, state: State3) -> Status {
        self.set_state(state)
    }
    fn drop_state(&self, state: State3) -> Status {
        self.free_state(state)
    }
    fn reset_instance(&self) -> Status {
        self.reset()
    }
}

/// A deterministic RNG for `seed`, so every failure names a reproducible case.
pub fn rng(seed: u64) -> TestRng {
    let mut bytes = [0u8; 32];
    bytes[..8].copy_from_slice(&seed.to_le_bytes());
    bytes[8..16].copy_from_slice(&(!seed).rotate_left(17).to_le_bytes());
    TestRng::from_seed(RngAlgorithm::ChaCha, &bytes)
}

/// One random run: what is set before initialisation, and the communication grid.
#[derive(Clone, Debug)]
pub struct Run {
    pub scenario: Scenario,
    pub controller: ControllerKind,
    pub saturation: bool,
    /// (value reference, value) of every Real parameter set.
    pub reals: Vec<(u32, f64)>,
    pub stop: Option<f64>,
    /// Communication step sizes, in order.
    pub steps: Vec<f64>,
}

impl Run {
    /// A random run of about `seconds` simulated seconds.
    pub fn random(rng: &mut TestRng, seconds: f64) -> Self {
        let scenario =
            [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic][rng.random_range(0..3usize)];
        let controller = [
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
            ControllerKind::ModelBased,
        ][rng.random_range(0..3usize)];
        let p = Params::scenario(scenario);
        let mut reals = vec![
            (vr(Var::Vd0), p.reference.vd0),
            (vr(Var::Vd1), p.reference.vd1),
            (vr(Var::Wd0), p.reference.wd0),
            (vr(Var::Wd1), p.reference.wd1),
            (vr(Var::Tau1Max), p.limits.tau1_max),
            (vr(Var::Tau2Max), p.limits.tau2_max),
            (vr(Var::K1), rng.random_range(0.5..4.0)),
            (vr(Var::K2), rng.random_range(1.0..12.0)),
            (vr(Var::K3), rng.random_range(2.0..15.0)),
            (vr(Var::Rho1), rng.random_range(0.5..2.0)),
            (vr(Var::Rho2), rng.random_range(0.5..2.0)),
            (vr(Var::C1), rng.random_range(1.0..10.0)),
            (vr(Var::C2), rng.random_range(1.0..10.0)),
            (vr(Var::Alpha1), rng.random_range(0.5..4.0)),
            (vr(Var::Alpha2), rng.random_range(0.5..4.0)),
            (vr(Var::X0), rng.random_range(-1.0..1.0)),
            (vr(Var::Y0), rng.random_range(-1.0..1.0)),
            (vr(Var::Theta0), rng.random_range(-3.0..3.0)),
        ];
        // Now and then a run that diverges, so restores before a Discard are covered too.
        if rng.random_bool(0.1) {
            reals.push((vr(Var::C1), 1e9));
        }
        let grid = [0.01, 0.05, 0.1, 0.37, 1.0, 2.5][rng.random_range(0..6usize)];
        let mut steps = Vec::new();
        let mut t = 0.0;
        while t < seconds {
            // A grid with now and then an odd step, as co-simulation masters do.
            let h = if rng.random_bool(0.2) {
                rng.random_range(0.001..0.5)
            } else {
                grid
            };
            steps.push(h);
            t += h;
        }
        Self {
            scenario,
            controller,
            saturation: rng.random_bool(0.3),
            reals,
            stop: rng.random_bool(0.5).then_some(t + 1.0),
            steps,
        }
    }

    /// Sets every parameter and initialises at t = 0.
    pub fn start(&self, instance: &impl Fmi) {
        let (vrs, values): (Vec<u32>, Vec<f64>) = self.reals.iter().copied().unzip();
        assert_eq!(instance.put_reals(&vrs, &values), Status::Ok, "{self:?}");
        assert_eq!(
            instance.put_enumeration(vr(Var::Controller), self.controller as i32),
            Status::Ok
        );
        assert_eq!(
            instance.put_boolean(vr(Var::ActuatorSaturation), self.saturation),
            Status::Ok
        );
        instance.start(self.stop);
    }

    /// The communication point before step `k`.
    pub fn time_at(&self, k: usize) -> f64 {
        // The same sum, in the same order, as `steps_from` advances by.
        self.steps[..k].iter().fold(0.0, |t, h| t + h)
    }

    /// Runs steps `from..` and records the status and every output after each; stops at the
    /// first step that is not OK (a Discard ends the run).
    pub fn steps_from(&self, instance: &impl Fmi, from: usize) -> Trace {
        self.steps_between(instance, from, self.steps.len())
    }

    /// As [`Run::steps_from`], steps `from..to` only.
    pub fn steps_between(&self, instance: &impl Fmi, from: usize, to: usize) -> Trace {
        let mut t = self.time_at(from);
        let mut trace = Vec::new();
        for h in &self.steps[from..to] {
            let status = instance.step(t, *h);
            trace.push((status, outputs(instance)));
            if status != Status::Ok {
                break;
            }
            t += h;
        }
        trace
    }
}

/// The status of each step and every output after it, as bit patterns.
pub type Trace = Vec<(Status, Vec<u64>)>;

/// Every output (Real, Integer, Boolean) of WmrTracking, as bits, so comparisons are bit for
/// bit (the same in both FMI versions).
pub fn outputs(instance: &impl Fmi) -> Vec<u64> {
    let of = |pred: fn(&Kind) -> bool| -> Vec<u32> {
        VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output && pred(&v.kind))
            .map(|v| v.value_reference())
            .collect()
    };
    let (reals, integers, booleans) = instance.output_values(&[
        of(|k| matches!(k, Kind::Real { .. })),
        of(|k| matches!(k, Kind::Integer { .. })),
        of(|k| matches!(k, Kind::Boolean { .. })),
    ]);
    reals
        .iter()
        .map(|r| r.to_bits())
        .chain(integers.iter().map(|i| *i as u64))
        .chain(booleans.iter().map(|b| u64::from(*b)))
        .collect()
}

/// Get and serialise an FMU state, asserted OK: the state and its bytes.
pub fn save<I: Fmi>(instance: &I) -> (I::State, Vec<u8>) {
    let (status, state) = instance.new_state();
    assert_eq!(status, Status::Ok);
    let state = state.expect("a state");
    let (status, bytes) = instance.bytes_of(state);
    assert_eq!(status, Status::Ok);
    (state, bytes)
}

/// Deserialise, set and free an FMU state, asserted OK.
pub fn restore(instance: &impl Fmi, bytes: &[u8]) {
    let (status, state) = instance.state_of(bytes);
    assert_eq!(status, Status::Ok);
    let state = state.expect("a state");
    assert_eq!(instance.restore_state(state), Status::Ok);
    assert_eq!(instance.drop_state(state), Status::Ok);
}

/// An instance of `fmu`, under its own GUID.
pub fn open<'h>(host: &'h wmr_fmi_harness::Harness, fmu: Fmu, name: &str) -> Instance<'h> {
    host.instantiate_with(
        Some(name),
        wmr_fmi_harness::CO_SIMULATION,
        Some(wmr_tracking::guid(fmu)),
        true,
        false,
    )
    .expect("an FMU's own GUID is accepted")
}

/// Every output of `fmu` (Real, Integer, Boolean), as bits, as [`outputs`] for WmrTracking.
pub fn outputs_of(instance: &Instance, fmu: Fmu) -> Vec<u64> {
    let of = |pred: fn(&Kind) -> bool| -> Vec<u32> {
        table(fmu)
            .filter(|v| v.causality == Causality::Output && pred(&v.kind))
            .map(|v| v.value_reference())
            .collect()
    };
    let (status, reals) = instance.get_reals(&of(|k| matches!(k, Kind::Real { .. })));
    assert_eq!(status, Status::Ok, "{fmu:?}");
    let (status, integers) = instance.get_integers(&of(|k| matches!(k, Kind::Integer { .. })));
    assert_eq!(status, Status::Ok, "{fmu:?}");
    let (status, booleans) = instance.get_booleans(&of(|k| matches!(k, Kind::Boolean { .. })));
    assert_eq!(status, Status::Ok, "{fmu:?}");
    reals
        .iter()
        .map(|r| r.to_bits())
        .chain(integers.iter().map(|i| *i as u64))
        .chain(booleans.iter().map(|b| u64::from(*b)))
        .collect()
}
