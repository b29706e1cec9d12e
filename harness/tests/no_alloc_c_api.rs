//! The exported getters, setters, status queries and fmi2DoStep allocate nothing once a run
//! is built, called through the C symbols as a host calls them (with a logger, debug logging
//! off). Counted by a global allocator in this test binary, on the calling thread only, as
//! `tests/no_alloc.rs` does for the model loop and the safe instance.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use wmr_fmi_harness::{vr, Harness, Instance, Status, Var, CO_SIMULATION, VARIABLES};
use wmr_tracking::fmi2::variables::Kind;

struct Counting;

thread_local! {
    // Const-initialised Cells: reading them never allocates.
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
}

fn record() {
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting only touches
// this thread's Cells.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record();
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        record();
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record();
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// The allocations `body` made on this thread.
fn allocations_in<T>(body: impl FnOnce() -> T) -> (T, u64) {
    ALLOCATIONS.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
    let result = body();
    COUNTING.with(|c| c.set(false));
    (result, ALLOCATIONS.with(Cell::get))
}

#[test]
fn the_counter_sees_an_allocation_behind_the_c_api() {
    // Without this, a counter that never counts would pass the test below. The failing
    // call allocates its error message.
    let host = Harness::default();
    let i = host.instantiate("counted");
    let (status, count) = allocations_in(|| i.do_step(0.0, 1.0));
    assert_eq!(status, Status::Error);
    assert!(count > 0);
}

fn vrs_where(keep: impl Fn(&Kind) -> bool) -> Vec<u32> {
    VARIABLES
        .iter()
        .filter(|v| keep(&v.kind))
        .map(|v| v.value_reference())
        .collect()
}

const STEPS: usize = 4_000;

#[test]
fn exported_getters_setters_and_do_step_allocate_nothing() {
    let host = Harness::default();
    let i: Instance = host
        .instantiate_with(
            Some("no-alloc"),
            CO_SIMULATION,
            Some(wmr_tracking::GUID),
            true,
            false,
        )
        .unwrap();
    let reals = vrs_where(|k| matches!(k, Kind::Real { .. }));
    let integers = vrs_where(|k| matches!(k, Kind::Integer { .. } | Kind::Enumeration { .. }));
    let booleans = vrs_where(|k| matches!(k, Kind::Boolean { .. }));
    assert!(!reals.is_empty() && !integers.is_empty() && !booleans.is_empty());
    let (mut real_out, mut integer_out, mut boolean_out) = (
        vec![f64::NAN; reals.len()],
        vec![i32::MIN; integers.len()],
        vec![-1; booleans.len()],
    );
    let inputs = [Var::InputVd, Var::InputWd, Var::InputVdDot, Var::InputWdDot].map(vr);

    // Before initialisation: every kind of setter, parameters included.
    let (statuses, count) = allocations_in(|| {
        let mut worst = Status::Ok;
        for j in 0..STEPS {
            let k = 2.0 + (j % 7) as f64 * 0.1;
            for status in [
                i.set_reals(&[vr(Var::K1), vr(Var::InputVd)], &[k, 0.2]),
                i.set_integers(&[vr(Var::Controller)], &[1 + (j % 3) as i32]),
                i.set_booleans_raw(&[vr(Var::ActuatorSaturation)], &[(j % 2) as i32]),
                i.set_strings(&[]),
            ] {
                worst = worst.max(status);
            }
        }
        worst
    });
    assert_eq!(statuses, Status::Ok);
    assert_eq!(
        count, 0,
        "{STEPS} rounds of setters before initialisation allocated"
    );

    assert_eq!(i.set_integers(&[vr(Var::Controller)], &[3]), Status::Ok);
    i.initialize(Some((STEPS + 1) as f64 * 0.01));
    assert_eq!(i.do_step(0.0, 0.01), Status::Ok); // warm-up
    let (statuses, count) = allocations_in(|| {
        let mut worst = Status::Ok;
        for j in 1..=STEPS {
            let t = j as f64 * 0.01;
            for status in [
                i.set_reals(&inputs, &[0.2, 0.1, 0.0, 0.0]),
                i.do_step(t, 0.01),
                i.get_real_raw(Some(&reals), reals.len(), Some(&mut real_out)),
                i.get_integers_into(&integers, &mut integer_out),
                i.get_booleans_into(&booleans, &mut boolean_out),
                i.get_strings(&[]),
                i.real_status(2).0,
                i.boolean_status(3).0,
            ] {
                worst = worst.max(status);
            }
        }
        worst
    });
    assert_eq!(statuses, Status::Ok);
    assert_eq!(count, 0, "{STEPS} steps with every getter allocated");
    assert!(real_out.iter().all(|v| v.is_finite()));
    assert!(boolean_out.iter().all(|b| *b == 0 || *b == 1));
    assert!(integer_out.iter().all(|v| *v != i32::MIN));
}

#[test]
fn a_co_simulated_controller_step_allocates_nothing() {
    // The tuner's master at every step, through the C symbols: the plant's state into the
    // controller, its torques into the plant, both step. The robot starts on the reference:
    // every initial error is zero, so every settling tracker is the relative kind, the one
    // with a buffer, which the controller copies at every measurement.
    let host = Harness::default();
    let controller = host.open(wmr_tracking::variables::Fmu::Controller);
    let plant = host.open(wmr_tracking::variables::Fmu::Plant);
    let state = [Var::X, Var::Y, Var::Theta, Var::V, Var::W].map(vr);
    let torques = [Var::Tau1, Var::Tau2].map(vr);
    let stop = Some((STEPS + 1) as f64 * 0.01);
    let reference = wmr_tracking::model::Params::default().reference;
    assert_eq!(
        plant.set_reals(
            &[Var::X0, Var::Y0, Var::Theta0].map(vr),
            &[reference.xd0, reference.yd0, reference.thetad0]
        ),
        Status::Ok
    );
    plant.initialize(stop);
    assert_eq!(controller.setup_experiment(0.0, stop), Status::Ok);
    assert_eq!(controller.enter_initialization_mode(), Status::Ok);
    let (mut x, mut tau) = ([f64::NAN; 5], [f64::NAN; 2]);
    let exchange = |x: &mut [f64; 5], tau: &mut [f64; 2]| {
        [
            plant.get_real_raw(Some(&state), 5, Some(x)),
            controller.set_reals(&state, x),
            controller.get_real_raw(Some(&torques), 2, Some(tau)),
            plant.set_reals(&torques, tau),
        ]
        .into_iter()
        .max()
        .expect("four calls")
    };
    assert_eq!(
        plant.get_real_raw(Some(&state), 5, Some(&mut x)),
        Status::Ok
    );
    assert_eq!(controller.set_reals(&state, &x), Status::Ok);
    assert_eq!(controller.exit_initialization_mode(), Status::Ok);
    assert_eq!(exchange(&mut x, &mut tau), Status::Ok);
    let step = |j: usize, x: &mut [f64; 5], tau: &mut [f64; 2]| {
        let t = j as f64 * 0.01;
        let stepped = controller.do_step(t, 0.01).max(plant.do_step(t, 0.01));
        stepped.max(exchange(x, tau))
    };
    assert_eq!(step(0, &mut x, &mut tau), Status::Ok); // warm-up
    let (worst, count) = allocations_in(|| {
        (1..=STEPS)
            .map(|j| step(j, &mut x, &mut tau))
            .max()
            .expect("steps")
    });
    assert_eq!(worst, Status::Ok);
    assert_eq!(count, 0, "{STEPS} co-simulated steps allocated");
    assert!(x.iter().chain(&tau).all(|v| v.is_finite()));
    assert!(
        tau.iter().any(|t| *t != 0.0),
        "the controller commands torques"
    );
}
