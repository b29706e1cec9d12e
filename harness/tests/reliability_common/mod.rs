//! Shared by the reliability tests: seeded random runs (scenario, controller, gains, initial
//! pose, communication grid), a bit-exact trace of every output, and FMU-state helpers.
// Each test crate uses a different subset of these helpers.
#![allow(dead_code)]

use proptest::prelude::RngExt;
use proptest::test_runner::{RngAlgorithm, TestRng};
use wmr_fmi_harness::{vr, Instance, State, Status, Var, VARIABLES};
use wmr_tracking::fmi2::variables::{table, Causality, Fmu, Kind};
use wmr_tracking::model::{ControllerKind, Params, Scenario};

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
    pub fn start(&self, instance: &Instance) {
        let (vrs, values): (Vec<u32>, Vec<f64>) = self.reals.iter().copied().unzip();
        assert_eq!(instance.set_reals(&vrs, &values), Status::Ok, "{self:?}");
        assert_eq!(
            instance.set_integers(&[vr(Var::Controller)], &[self.controller as i32]),
            Status::Ok
        );
        assert_eq!(
            instance.set_booleans(&[vr(Var::ActuatorSaturation)], &[self.saturation]),
            Status::Ok
        );
        instance.initialize(self.stop);
    }

    /// The communication point before step `k`.
    pub fn time_at(&self, k: usize) -> f64 {
        // The same sum, in the same order, as `steps_from` advances by.
        self.steps[..k].iter().fold(0.0, |t, h| t + h)
    }

    /// Runs steps `from..` and records the status and every output after each; stops at the
    /// first step that is not OK (a Discard ends the run).
    pub fn steps_from(&self, instance: &Instance, from: usize) -> Trace {
        self.steps_between(instance, from, self.steps.len())
    }

    /// As [`Run::steps_from`], steps `from..to` only.
    pub fn steps_between(&self, instance: &Instance, from: usize, to: usize) -> Trace {
        let mut t = self.time_at(from);
        let mut trace = Vec::new();
        for h in &self.steps[from..to] {
            let status = instance.do_step(t, *h);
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

/// Every output (Real, Integer, Boolean), as bits, so comparisons are bit for bit.
pub fn outputs(instance: &Instance) -> Vec<u64> {
    let of = |pred: fn(&Kind) -> bool| -> Vec<u32> {
        VARIABLES
            .iter()
            .filter(|v| v.causality == Causality::Output && pred(&v.kind))
            .map(|v| v.value_reference())
            .collect()
    };
    let (status, reals) = instance.get_reals(&of(|k| matches!(k, Kind::Real { .. })));
    assert_eq!(status, Status::Ok);
    let (status, integers) = instance.get_integers(&of(|k| matches!(k, Kind::Integer { .. })));
    assert_eq!(status, Status::Ok);
    let (status, booleans) = instance.get_booleans(&of(|k| matches!(k, Kind::Boolean { .. })));
    assert_eq!(status, Status::Ok);
    reals
        .iter()
        .map(|r| r.to_bits())
        .chain(integers.iter().map(|i| *i as u64))
        .chain(booleans.iter().map(|b| u64::from(*b)))
        .collect()
}

/// fmi2GetFMUstate + fmi2SerializeFMUstate, asserted OK: the state and its bytes.
pub fn save(instance: &Instance) -> (State, Vec<u8>) {
    let (status, state) = instance.get_state(None);
    assert_eq!(status, Status::Ok);
    let state = state.expect("a state");
    let (status, bytes) = instance.serialize(state);
    assert_eq!(status, Status::Ok);
    (state, bytes)
}

/// fmi2DeSerializeFMUstate + fmi2SetFMUstate + fmi2FreeFMUstate, asserted OK.
pub fn restore(instance: &Instance, bytes: &[u8]) {
    let (status, state) = instance.deserialize(bytes);
    assert_eq!(status, Status::Ok);
    let state = state.expect("a state");
    assert_eq!(instance.set_state(state), Status::Ok);
    assert_eq!(instance.free_state(state), Status::Ok);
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
