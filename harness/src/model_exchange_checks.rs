//! The Model Exchange checks, written once over [`Host`] and run by `tests/c_api.rs`
//! (FMI 2.0) and `tests/c_api3.rs` (FMI 3.0) on WmrPlant: the call-sequence matrix, an
//! explicit Euler step that reproduces Co-Simulation bit for bit, FMU states and bad input.

use crate::model_exchange::Host;
use crate::{vr, Status, Var};

/// The continuous states, in the FMU's order.
pub const STATES: [Var; 5] = [Var::X, Var::Y, Var::Theta, Var::V, Var::W];

/// The states a Model Exchange instance is brought to for the matrix.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Reached {
    /// After instantiation.
    Instantiated,
    /// In Initialization Mode.
    InitializationMode,
    /// After initialisation (FMI 2.0 and 3.0 Model Exchange enter Event Mode).
    EventMode,
    /// Continuous-Time Mode.
    ContinuousTimeMode,
    /// After Terminate.
    Terminated,
    /// After a refused call.
    Error,
}

/// Every state of [`Reached`], in the matrix's column order.
pub const REACHED: [Reached; 6] = [
    Reached::Instantiated,
    Reached::InitializationMode,
    Reached::EventMode,
    Reached::ContinuousTimeMode,
    Reached::Terminated,
    Reached::Error,
];

/// Brings `instance` (just instantiated) to `state`.
pub fn reach<H: Host>(instance: &H, state: Reached) {
    use Reached::*;
    if state == Instantiated {
        return;
    }
    assert_eq!(instance.enter_initialization(Some(10.0)), Status::Ok);
    if state == InitializationMode {
        return;
    }
    assert_eq!(instance.exit_initialization(), Status::Ok);
    match state {
        Terminated => assert_eq!(instance.terminate(), Status::Ok),
        ContinuousTimeMode | Error => {
            assert_eq!(instance.me().enter_continuous_time_mode(), Status::Ok);
            if state == Error {
                assert_eq!(instance.me().set_states(&[1.0]), Status::Error);
            }
        }
        _ => {}
    }
}

/// One row of the matrix: a name, the call, the status in each state of [`REACHED`].
pub type Row<H> = (&'static str, fn(&H) -> Status, [Status; 6]);

/// The call-sequence matrix of a Model Exchange instance: every Model Exchange function and
/// the common ones, in every state, against `version3`'s table (FMI 3.0: no getter after an
/// error, states read in Initialization Mode, fmi3EnterEventMode from Continuous-Time Mode
/// only). A refusal names the function and the state.
pub fn call_sequence_matrix<H: Host>(make: impl Fn() -> H, version3: bool) {
    use Status::{Error as E, Ok as K};
    const X: [f64; 5] = [0.1, -0.2, 0.3, 0.4, -0.5];
    let x = X;
    let (after_error, in_init) = if version3 { (E, K) } else { (K, E) };
    #[rustfmt::skip]
    let rows: Vec<Row<H>> = vec![
        ("SetTime", |i| i.me().set_time(1.0), [E, E, K, K, E, E]),
        ("SetContinuousStates", |i| i.me().set_states(&X), [E, E, E, K, E, E]),
        ("GetContinuousStates", |i| i.me().states(5).0, [E, K, K, K, K, after_error]),
        ("GetDerivatives", |i| i.me().derivatives(5).0, [E, in_init, K, K, K, after_error]),
        ("GetEventIndicators", |i| i.me().event_indicators(0), [E, K, K, K, K, after_error]),
        ("EnterContinuousTimeMode", |i| i.me().enter_continuous_time_mode(), [E, E, K, E, E, E]),
        ("CompletedIntegratorStep", |i| i.me().completed_integrator_step().0, [E, E, E, K, E, E]),
        ("DiscreteStates", |i| i.me().update_discrete_states().0, [E, E, K, E, E, E]),
        ("Terminate", |i| i.terminate(), [E, E, K, K, E, E]),
        ("Reset", |i| i.reset(), [K, K, K, K, K, K]),
        ("GetReal(x)", |i| i.reals(&[vr(Var::X)]).0, [E, K, K, K, K, after_error]),
        ("GetReal(der(v))", |i| i.reals(&[vr(Var::DerV)]).0, [E, K, K, K, K, after_error]),
        ("SetReal(tau1)", |i| i.set_reals_of(&[vr(Var::Tau1)], &[0.5]), [K, K, K, K, E, E]),
        ("SetReal(robot.m)", |i| i.set_reals_of(&[vr(Var::Mass)], &[40.0]), [K, K, E, E, E, E]),
        ("GetFMUState", |i| i.save().0, [K, K, K, K, K, K]),
        // Co-Simulation's: refused in every state of a Model Exchange instance.
        ("DoStep", |i| i.step(0.0, 0.01), [E, E, E, E, E, E]),
    ];
    // FMI 3.0: fmi3EnterEventMode from Continuous-Time Mode only, the nominals read where
    // the states are.
    let (event_mode, nominals) = if version3 {
        ([E, E, E, K, E, E], [E, K, K, K, K, E])
    } else {
        ([E, E, K, K, E, E], [K, E, K, K, K, K])
    };
    let mut rows = rows;
    rows.push(("EnterEventMode", |i| i.me().enter_event_mode(), event_mode));
    rows.push(("GetNominals", |i| i.me().nominals(5).0, nominals));
    for (name, call, expected) in rows {
        for (state, want) in REACHED.into_iter().zip(expected) {
            let instance = make();
            reach(&instance, state);
            assert_eq!(call(&instance), want, "{name} in {state:?}");
        }
    }
    // A refusal names the function and the state.
    let prefix = make().me().functions().prefix;
    let instance = make();
    reach(&instance, Reached::EventMode);
    assert_eq!(instance.me().set_states(&x), Status::Error);
    let function = format!("{prefix}SetContinuousStates");
    assert!(instance.logged(&[&function, "not allowed in state", "EventMode"]));
    let instance = make();
    reach(&instance, Reached::ContinuousTimeMode);
    assert_eq!(instance.step(0.0, 0.01), Status::Error);
    assert!(instance.logged(&["DoStep", "Co-Simulation function", "Model Exchange"]));
}

/// The importer's explicit Euler step at `step_size` reproduces the Co-Simulation plant bit
/// for bit, under torques that change at every step.
pub fn euler_reproduces_co_simulation<H: Host, C: Host>(me: &H, cs: &C, steps: usize) {
    let h = 0.01;
    let torques = |k: usize| {
        let t = k as f64 * h;
        [0.8 * (1.3 * t).sin() + 0.1, -0.6 * (0.7 * t).cos()]
    };
    let taus = [vr(Var::Tau1), vr(Var::Tau2)];
    assert_eq!(me.enter_initialization(Some(1e3)), Status::Ok);
    assert_eq!(me.exit_initialization(), Status::Ok);
    assert_eq!(me.me().update_discrete_states().0, Status::Ok);
    assert_eq!(me.me().enter_continuous_time_mode(), Status::Ok);
    assert_eq!(cs.enter_initialization(Some(1e3)), Status::Ok);
    assert_eq!(cs.exit_initialization(), Status::Ok);
    let (_, mut x) = me.me().states(5);
    for k in 0..steps {
        let tau = torques(k);
        assert_eq!(me.set_reals_of(&taus, &tau), Status::Ok);
        assert_eq!(cs.set_reals_of(&taus, &tau), Status::Ok);
        let (s, dx) = me.me().derivatives(5);
        assert_eq!(s, Status::Ok);
        for (xi, di) in x.iter_mut().zip(&dx) {
            *xi += h * di;
        }
        let t = (k + 1) as f64 * h;
        assert_eq!(me.me().set_time(t), Status::Ok);
        assert_eq!(me.me().set_states(&x), Status::Ok);
        assert_eq!(
            me.me().completed_integrator_step(),
            (Status::Ok, false, false)
        );
        assert_eq!(cs.step(k as f64 * h, h), Status::Ok);
        let state_vrs: Vec<u32> = STATES.iter().map(|v| vr(*v)).collect();
        let (_, of_cs) = cs.reals(&state_vrs);
        let (_, of_me) = me.reals(&state_vrs);
        let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
        assert_eq!(bits(&of_me), bits(&of_cs), "step {k}");
        assert_eq!(bits(&of_me), bits(&x), "the outputs are the states");
    }
}

/// FMU states of a Model Exchange instance restore its continuous states bit for bit, also
/// serialised into another instance; a state of the other interface is refused.
pub fn states_round_trip<H: Host, C: Host>(make: impl Fn() -> H, cs: &C) {
    let a = make();
    reach(&a, Reached::ContinuousTimeMode);
    let x = [0.125, -1.0 / 3.0, 2.0f64.sqrt(), 0.4, -0.5];
    assert_eq!(a.me().set_states(&x), Status::Ok);
    assert_eq!(a.set_reals_of(&[vr(Var::Tau1)], &[0.7]), Status::Ok);
    let (_, before) = a.me().derivatives(5);
    let (s, saved) = a.save();
    assert_eq!(s, Status::Ok);
    let saved = saved.expect("a state");
    assert_eq!(a.me().set_states(&[9.0; 5]), Status::Ok);
    assert_eq!(a.restore(saved), Status::Ok);
    assert_eq!(a.me().states(5).1, x);
    assert_eq!(a.me().derivatives(5).1, before);
    let (_, bytes) = a.serialized(saved);
    let b = make();
    let (s, copy) = b.deserialized(&bytes);
    assert_eq!(s, Status::Ok);
    assert_eq!(b.restore(copy.unwrap()), Status::Ok);
    assert_eq!(b.me().states(5).1, x);
    assert_eq!(b.me().derivatives(5).1, before);
    assert_eq!(
        b.me().set_states(&x),
        Status::Ok,
        "b is in Continuous-Time Mode"
    );
    // A Co-Simulation state (StepComplete) does not fit a Model Exchange instance, nor the
    // other way round.
    assert_eq!(cs.enter_initialization(None), Status::Ok);
    assert_eq!(cs.exit_initialization(), Status::Ok);
    let (_, cs_state) = cs.save();
    let (_, cs_bytes) = cs.serialized(cs_state.unwrap());
    let c = make();
    assert_eq!(c.deserialized(&cs_bytes).0, Status::Error);
    assert!(c.logged(&["is not one of a Model Exchange instance"]));
    assert_eq!(cs.deserialized(&bytes).0, Status::Error);
}

/// Bad arguments are errors that name them.
pub fn bad_input_is_refused<H: Host>(make: impl Fn() -> H) {
    type Bad<H> = (fn(&H) -> Status, &'static str);
    let bad: [Bad<H>; 6] = [
        (
            |i| i.me().set_states(&[0.0, 0.0, f64::NAN, 0.0, 0.0]),
            "theta = NaN is not finite",
        ),
        (
            |i| i.me().set_states(&[0.0; 4]),
            "WmrPlant has 5 continuous states (x, y, theta, v, w)",
        ),
        (|i| i.me().set_states_null(5), "is NULL but its length is 5"),
        (
            |i| i.me().derivatives(6).0,
            "nx = 6, but WmrPlant has 5 continuous states",
        ),
        (|i| i.me().event_indicators(1), "no event indicators"),
        (
            |i| i.me().set_time(f64::INFINITY),
            "time = inf must be finite",
        ),
    ];
    for (call, message) in bad {
        let i = make();
        reach(&i, Reached::ContinuousTimeMode);
        assert_eq!(call(&i), Status::Error, "{message}");
        assert!(i.logged(&[message]), "{message}");
    }
}

/// The knowns of the plant's Jacobian (the states, then the inputs) and its unknowns (the
/// derivatives, then the states as outputs), as value references.
fn jacobian_variables() -> (Vec<u32>, Vec<u32>) {
    let knowns = STATES.iter().chain(&[Var::Tau1, Var::Tau2]).map(|v| vr(*v));
    let derivatives = [Var::DerX, Var::DerY, Var::DerTheta, Var::DerV, Var::DerW];
    let unknowns = derivatives.iter().chain(&STATES).map(|v| vr(*v));
    (knowns.collect(), unknowns.collect())
}

/// A small deterministic generator (xorshift64*), uniform in `[lo, hi)`.
struct Points(u64);

impl Points {
    fn next(&mut self, lo: f64, hi: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        lo + (hi - lo) * (bits as f64 / (1u64 << 53) as f64)
    }
}

/// Sets the states and torques `point` (5 states, then 2 torques) and reads the derivatives
/// and the states back: the values of the Jacobian's unknowns there.
fn unknowns_at<H: Host>(i: &H, point: &[f64]) -> Vec<f64> {
    assert_eq!(i.me().set_states(&point[..5]), Status::Ok);
    let taus = [vr(Var::Tau1), vr(Var::Tau2)];
    assert_eq!(i.set_reals_of(&taus, &point[5..]), Status::Ok);
    let (s, mut values) = i.me().derivatives(5);
    assert_eq!(s, Status::Ok);
    values.extend(i.me().states(5).1);
    values
}

/// The directional derivatives (and FMI 3.0's adjoint ones) are the central differences of
/// the FMU's own derivatives at 100 random points, within 1e-7 relative to the larger of
/// the entry and 1e-3 (where an entry is that small, the differences' rounding, about 1e-10,
/// is what is left); a random seed gives `J · seed`. Returns how many entries were compared.
pub fn jacobian_matches_central_differences<H: Host>(i: &H) -> usize {
    reach(i, Reached::ContinuousTimeMode);
    let (knowns, unknowns) = jacobian_variables();
    let mut points = Points(0x9e37_79b9_7f4a_7c15);
    let mut compared = 0;
    for _ in 0..100 {
        let mut point: Vec<f64> = (0..7).map(|_| points.next(-2.0, 2.0)).collect();
        point[2] = points.next(-std::f64::consts::PI, std::f64::consts::PI);
        unknowns_at(i, &point);
        let mut jacobian = vec![vec![0.0; knowns.len()]; unknowns.len()];
        for (j, _) in knowns.iter().enumerate() {
            let seed: Vec<f64> = (0..knowns.len())
                .map(|k| f64::from(u8::from(k == j)))
                .collect();
            let (s, column) = i.me().directional(&unknowns, &knowns, &seed);
            assert_eq!(s, Status::Ok);
            for (row, value) in jacobian.iter_mut().zip(column) {
                row[j] = value;
            }
        }
        for (j, _) in knowns.iter().enumerate() {
            let h = 1e-5 * point[j].abs().max(1.0);
            let (mut up, mut down) = (point.clone(), point.clone());
            up[j] += h;
            down[j] -= h;
            let (f_up, f_down) = (unknowns_at(i, &up), unknowns_at(i, &down));
            for (k, row) in jacobian.iter().enumerate() {
                let difference = (f_up[k] - f_down[k]) / (up[j] - down[j]);
                let error = (row[j] - difference).abs();
                assert!(
                    error <= 1e-7 * row[j].abs().max(1e-3),
                    "∂{}/∂{} at {point:?}: {} analytic, {difference} by differences",
                    k,
                    j,
                    row[j]
                );
                compared += 1;
            }
        }
        unknowns_at(i, &point);
        let seed: Vec<f64> = (0..knowns.len()).map(|_| points.next(-1.0, 1.0)).collect();
        let (_, product) = i.me().directional(&unknowns, &knowns, &seed);
        for (row, value) in jacobian.iter().zip(&product) {
            let expected: f64 = row.iter().zip(&seed).map(|(a, b)| a * b).sum();
            assert!((value - expected).abs() <= 1e-12 * expected.abs().max(1.0));
        }
        // FMI 3.0: the adjoint with a seed per unknown is seedᵀ · J.
        let weights: Vec<f64> = (0..unknowns.len())
            .map(|_| points.next(-1.0, 1.0))
            .collect();
        if let Some((s, adjoint)) = i.me().adjoint(&unknowns, &knowns, &weights) {
            assert_eq!(s, Status::Ok);
            for (j, value) in adjoint.iter().enumerate() {
                let expected: f64 = jacobian
                    .iter()
                    .zip(&weights)
                    .map(|(row, w)| row[j] * w)
                    .sum();
                assert!((value - expected).abs() <= 1e-12 * expected.abs().max(1.0));
            }
        }
    }
    compared
}

/// An implicit solver on the FMU's Jacobian: backward Euler with Newton's method, stepping
/// the plant through the Model Exchange calls. With the exact Jacobian Newton converges in a
/// few iterations at every step (a wrong one would converge linearly or not at all), and the
/// speed, whose rate is constant under constant torques, is exact. Returns the most Newton
/// iterations a step took.
pub fn backward_euler_with_newton<H: Host>(i: &H) -> usize {
    reach(i, Reached::ContinuousTimeMode);
    let taus = [vr(Var::Tau1), vr(Var::Tau2)];
    let torques = [1.0, 0.4];
    assert_eq!(i.set_reals_of(&taus, &torques), Status::Ok);
    let (knowns, unknowns) = jacobian_variables();
    let (knowns, unknowns) = (&knowns[..5], &unknowns[..5]);
    let (h, steps) = (0.05, 40);
    let (_, mut x) = i.me().states(5);
    let v0 = x[3];
    let mut most = 0;
    for step in 1..=steps {
        let previous = x.clone();
        let mut converged = false;
        for iteration in 1..=8 {
            assert_eq!(i.me().set_states(&x), Status::Ok);
            let (_, f) = i.me().derivatives(5);
            let residual: Vec<f64> = (0..5).map(|k| x[k] - previous[k] - h * f[k]).collect();
            if residual.iter().all(|r| r.abs() < 1e-13) {
                most = most.max(iteration - 1);
                converged = true;
                break;
            }
            // (I - h J) δ = -residual, J the derivatives' Jacobian in the states.
            let mut a = [[0.0; 6]; 5];
            for j in 0..5 {
                let seed: Vec<f64> = (0..5).map(|k| f64::from(u8::from(k == j))).collect();
                let (s, column) = i.me().directional(unknowns, knowns, &seed);
                assert_eq!(s, Status::Ok);
                for (k, (row, derivative)) in a.iter_mut().zip(column).enumerate() {
                    row[j] = f64::from(u8::from(k == j)) - h * derivative;
                }
            }
            for (row, r) in a.iter_mut().zip(&residual) {
                row[5] = -r;
            }
            for (k, delta) in solve(a).iter().enumerate() {
                x[k] += delta;
            }
        }
        assert!(converged, "Newton did not converge at step {step}");
        let t = step as f64 * h;
        assert_eq!(i.me().set_time(t), Status::Ok);
        assert_eq!(
            i.me().completed_integrator_step(),
            (Status::Ok, false, false)
        );
        let exact_v = v0 + t * (torques[0] + torques[1]) / (50.0 * 0.1);
        assert!((x[3] - exact_v).abs() < 1e-12, "v = {} at t = {t}", x[3]);
    }
    most
}

/// Gaussian elimination with partial pivoting of a 5×5 system (the last column is the
/// right-hand side).
fn solve(mut a: [[f64; 6]; 5]) -> [f64; 5] {
    for col in 0..5 {
        let pivot = (col..5)
            .max_by(|&p, &q| a[p][col].abs().total_cmp(&a[q][col].abs()))
            .expect("rows left");
        a.swap(col, pivot);
        let pivot_row = a[col];
        for row in a.iter_mut().skip(col + 1) {
            let factor = row[col] / pivot_row[col];
            for (value, above) in row.iter_mut().zip(pivot_row).skip(col) {
                *value -= factor * above;
            }
        }
    }
    let mut x = [0.0; 5];
    for row in (0..5).rev() {
        let tail: f64 = (row + 1..5).map(|k| a[row][k] * x[k]).sum();
        x[row] = (a[row][5] - tail) / a[row][row];
    }
    x
}

/// WmrTracking for Model Exchange under the importer's explicit Euler step at `step_size`,
/// stopping at every time event: every output (the robot's state, the errors, the torques,
/// the metrics) is the Co-Simulation run's, bit for bit, at every sample.
pub fn sampled_tracking_reproduces_co_simulation<H: Host, C: Host>(me: &H, cs: &C, steps: usize) {
    let h = 0.01;
    assert_eq!(me.enter_initialization(Some(1e3)), Status::Ok);
    assert_eq!(me.exit_initialization(), Status::Ok);
    assert_eq!(cs.enter_initialization(Some(1e3)), Status::Ok);
    assert_eq!(cs.exit_initialization(), Status::Ok);
    let (s, event) = me.me().update_discrete_states();
    assert_eq!(s, Status::Ok);
    assert_eq!(
        event.next_event_time,
        Some(h),
        "the first sample after t = 0"
    );
    assert_eq!(me.me().enter_continuous_time_mode(), Status::Ok);
    let outputs: Vec<u32> = crate::VARIABLES
        .iter()
        .filter(|v| v.causality == wmr_tracking::variables::Causality::Output)
        .filter(|v| matches!(v.kind, wmr_tracking::variables::Kind::Real { .. }))
        .map(|v| v.value_reference())
        .collect();
    let bits = |v: Vec<f64>| v.into_iter().map(f64::to_bits).collect::<Vec<_>>();
    let (_, mut x) = me.me().states(5);
    let mut next = event.next_event_time;
    for k in 0..steps {
        let (_, dx) = me.me().derivatives(5);
        for (xi, di) in x.iter_mut().zip(&dx) {
            *xi += h * di;
        }
        let t = next.expect("a time event at every sample");
        assert_eq!(me.me().set_time(t), Status::Ok);
        assert_eq!(me.me().set_states(&x), Status::Ok);
        assert_eq!(
            me.me().completed_integrator_step(),
            (Status::Ok, false, false)
        );
        assert_eq!(me.me().enter_event_mode(), Status::Ok);
        let (s, event) = me.me().update_discrete_states();
        assert_eq!(s, Status::Ok);
        assert!(!event.values_changed && !event.terminate_simulation);
        next = event.next_event_time;
        assert_eq!(me.me().enter_continuous_time_mode(), Status::Ok);
        assert_eq!(cs.step(k as f64 * h, h), Status::Ok);
        assert_eq!(
            bits(me.reals(&outputs).1),
            bits(cs.reals(&outputs).1),
            "sample {}",
            k + 1
        );
    }
}

/// A Model Exchange lifecycle for valgrind (`tests/reliability_lifecycle.rs`): in every
/// state, two FMU states held (one serialised and restored), some Model Exchange calls, and
/// the instance freed with them still held.
pub fn lifecycle_in_every_state<H: Host>(make: impl Fn() -> H) {
    for state in REACHED {
        let i = make();
        reach(&i, state);
        let (_, a) = i.save();
        let (_, b) = i.save();
        if let (Some(a), Some(_)) = (a, b) {
            let (_, bytes) = i.serialized(a);
            if let (Status::Ok, Some(c)) = i.deserialized(&bytes) {
                assert_eq!(i.restore(c), Status::Ok, "{state:?}");
            }
        }
        i.me().states(5);
        i.me().derivatives(5);
        i.me().update_discrete_states();
        i.me().set_states(&[0.0; 5]);
        // Dropped here: freed in whatever state the calls left it, its states still held.
    }
}

/// The Model Exchange tests of one FMI version, written once: `host` makes a host, `me(&host,
/// fmu)` a Model Exchange instance of `fmu` on it, `cs(&host, fmu)` a Co-Simulation one;
/// `version3` picks FMI 3.0's call-sequence table.
#[macro_export]
macro_rules! model_exchange_tests {
    (host: $host:expr, me: $me:path, cs: $cs:path, version3: $version3:expr) => {
        mod model_exchange_checks {
            use super::*;
            use wmr_tracking::variables::Fmu;
            use $crate::model_exchange_checks as checks;

            #[test]
            fn call_sequence_matrix() {
                let host = $host;
                checks::call_sequence_matrix(|| $me(&host, Fmu::Plant).unwrap(), $version3);
            }

            #[test]
            fn an_euler_step_of_the_importer_is_co_simulation_bit_for_bit() {
                let host = $host;
                let (me, cs) = ($me(&host, Fmu::Plant).unwrap(), $cs(&host, Fmu::Plant));
                checks::euler_reproduces_co_simulation(&me, &cs, 300);
                let (me, cs) = (
                    $me(&host, Fmu::Tracking).unwrap(),
                    $cs(&host, Fmu::Tracking),
                );
                checks::sampled_tracking_reproduces_co_simulation(&me, &cs, 300);
            }

            #[test]
            fn states_and_bad_input() {
                let host = $host;
                let cs = $cs(&host, Fmu::Plant);
                checks::states_round_trip(|| $me(&host, Fmu::Plant).unwrap(), &cs);
                checks::bad_input_is_refused(|| $me(&host, Fmu::Plant).unwrap());
            }

            #[test]
            fn the_jacobian_is_the_central_differences_and_drives_a_newton_solver() {
                let host = $host;
                let plant = $me(&host, Fmu::Plant).unwrap();
                assert_eq!(
                    checks::jacobian_matches_central_differences(&plant),
                    100 * 7 * 10
                );
                let iterations =
                    checks::backward_euler_with_newton(&$me(&host, Fmu::Plant).unwrap());
                assert!(iterations <= 4, "{iterations} Newton iterations in a step");
            }
        }
    };
}
