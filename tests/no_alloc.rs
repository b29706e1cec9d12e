//! A step allocates nothing: once a run is built and has taken one warm-up step, thousands of
//! further steps (model loop, and fmi2DoStep through the safe FMI instance) make zero heap
//! allocations. Counted by a global allocator that counts only on a thread that opened a
//! counting window, so the test harness's other threads cannot disturb the count.

use std::alloc::{GlobalAlloc, Layout, System};
use std::cell::Cell;

use wmr_tracking::fmi2::instance::Instance;
use wmr_tracking::fmi2::logging::NoLog;
use wmr_tracking::fmi2::state_machine::Function;
use wmr_tracking::model::reference::ReferenceVelocity;
use wmr_tracking::model::{ControllerKind, Params, Scenario, Simulation};
use wmr_tracking::variables::{Fmu, Var};

/// The system allocator, counting allocations and bytes on threads inside a window.
struct Counting;

thread_local! {
    // Const-initialised Cells: reading them never allocates (no lazy init, no destructor).
    static COUNTING: Cell<bool> = const { Cell::new(false) };
    static ALLOCATIONS: Cell<u64> = const { Cell::new(0) };
    static BYTES: Cell<u64> = const { Cell::new(0) };
}

fn record(size: usize) {
    // `try_with`: an allocation during thread teardown must not panic inside the allocator.
    if COUNTING.try_with(Cell::get).unwrap_or(false) {
        let _ = ALLOCATIONS.try_with(|n| n.set(n.get() + 1));
        let _ = BYTES.try_with(|n| n.set(n.get() + size as u64));
    }
}

// SAFETY: every call is forwarded unchanged to the system allocator; counting only reads and
// writes this thread's Cells.
unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        unsafe { System.alloc(layout) }
    }

    unsafe fn alloc_zeroed(&self, layout: Layout) -> *mut u8 {
        record(layout.size());
        unsafe { System.alloc_zeroed(layout) }
    }

    unsafe fn realloc(&self, ptr: *mut u8, layout: Layout, new_size: usize) -> *mut u8 {
        record(new_size); // a growth is an allocation too
        unsafe { System.realloc(ptr, layout, new_size) }
    }

    unsafe fn dealloc(&self, ptr: *mut u8, layout: Layout) {
        unsafe { System.dealloc(ptr, layout) }
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// (allocations, bytes) that `body` made on this thread.
fn allocations_in<T>(body: impl FnOnce() -> T) -> (T, u64, u64) {
    ALLOCATIONS.with(|n| n.set(0));
    BYTES.with(|n| n.set(0));
    COUNTING.with(|c| c.set(true));
    let result = body();
    COUNTING.with(|c| c.set(false));
    (result, ALLOCATIONS.with(Cell::get), BYTES.with(Cell::get))
}

const STEPS: usize = 8_000;

#[test]
fn the_counter_sees_an_allocation() {
    // Without this, a counter that never counts would pass every test below.
    let (v, count, bytes) = allocations_in(|| std::hint::black_box(vec![0u8; 64]));
    drop(v);
    assert_eq!((count, bytes), (1, 64));
}

#[test]
fn a_model_step_allocates_nothing_in_any_scenario_or_controller() {
    for scenario in [Scenario::Circle, Scenario::Spiral, Scenario::Parabolic] {
        for controller in [
            ControllerKind::ModelBased,
            ControllerKind::Backstepping,
            ControllerKind::SlidingMode,
        ] {
            let params = Params {
                controller,
                ..Params::scenario(scenario)
            };
            let mut sim = Simulation::new(params, 0.0, ReferenceVelocity::default(), 0).unwrap();
            sim.step().unwrap(); // warm-up
            let (result, count, bytes) = allocations_in(|| {
                for _ in 0..STEPS {
                    sim.step()?;
                }
                Ok::<_, wmr_tracking::model::Divergence>(sim.summary())
            });
            result.unwrap();
            assert_eq!(
                (count, bytes),
                (0, 0),
                "{scenario:?} {controller:?}: {STEPS} steps allocated"
            );
        }
    }
}

#[test]
fn the_relative_band_allocates_nothing_once_its_capacity_is_reserved() {
    // Starting on the reference makes every initial error zero, so every settling tracker is
    // the relative kind, which stores suffix maxima; the FMU reserves them from the stop time.
    let mut params = Params::default();
    params.initial.x0 = params.reference.xd0;
    params.initial.y0 = params.reference.yd0;
    params.initial.theta0 = params.reference.thetad0;
    let mut sim = Simulation::new(params, 0.0, ReferenceVelocity::default(), STEPS + 2).unwrap();
    sim.step().unwrap();
    let (result, count, bytes) = allocations_in(|| {
        for _ in 0..STEPS {
            sim.step()?;
        }
        Ok::<_, wmr_tracking::model::Divergence>(())
    });
    result.unwrap();
    assert_eq!(
        (count, bytes),
        (0, 0),
        "{STEPS} relative-band steps allocated"
    );
}

/// Initialises `instance` (its experiment already set up), takes one warm-up fmi2DoStep, then
/// counts the allocations of `STEPS` more.
fn allocations_of_do_steps(instance: &mut Instance) -> (u64, u64) {
    instance
        .call(Function::EnterInitializationMode, |i| {
            i.enter_initialization_mode()
        })
        .unwrap();
    instance
        .call(Function::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
    let step = |instance: &mut Instance, j: usize| {
        let t = j as f64 * 0.01;
        instance.call(Function::DoStep, |i| i.do_step(t, 0.01))
    };
    step(instance, 0).unwrap(); // warm-up
    let (result, count, bytes) = allocations_in(|| {
        for j in 1..=STEPS {
            step(instance, j)?;
        }
        Ok::<_, wmr_tracking::fmi2::status::Status>(())
    });
    result.unwrap();
    (count, bytes)
}

#[test]
fn an_fmi_do_step_allocates_nothing() {
    // One fmi2DoStep per internal step, as a co-simulation master sampling every step does.
    let mut instance = Instance::new(Fmu::Tracking, "no-alloc", Box::new(NoLog), false);
    let stop = (STEPS + 1) as f64 * 0.01;
    instance
        .call(Function::SetupExperiment, |i| {
            i.setup_experiment(0.0, Some(stop))
        })
        .unwrap();
    let (count, bytes) = allocations_of_do_steps(&mut instance);
    assert_eq!((count, bytes), (0, 0), "{STEPS} fmi2DoStep calls allocated");
}

#[test]
fn a_table_reference_step_allocates_nothing() {
    // Steps through the segments of a table, in the model loop and through fmi2DoStep
    // (no stop time, so every step also checks the table's end).
    let table: String = (0..=20)
        .map(|k| {
            let t = f64::from(k) * 5.0;
            format!(
                "{t} {} {}\n",
                0.2 + 0.01 * f64::from(k % 3),
                0.1 * f64::from(k % 4)
            )
        })
        .collect();
    let mut params = Params::default();
    params.reference.source = wmr_tracking::model::ReferenceSource::Table;
    let parsed = wmr_tracking::model::table::ReferenceTable::parse(&table).unwrap();
    let mut sim =
        Simulation::with_table(params, Some(parsed), 0.0, ReferenceVelocity::default(), 0).unwrap();
    sim.step().unwrap();
    let (result, count, bytes) = allocations_in(|| {
        for _ in 0..STEPS {
            sim.step()?;
        }
        Ok::<_, wmr_tracking::model::Divergence>(())
    });
    result.unwrap();
    assert_eq!((count, bytes), (0, 0), "{STEPS} table steps allocated");

    let mut instance = Instance::new(Fmu::Tracking, "no-alloc", Box::new(NoLog), false);
    let (source, text) = (Var::ReferenceSource as u32, Var::ReferenceTable as u32);
    instance
        .call(Function::SetString, |i| {
            i.set_string(&[text], &[table.as_bytes()])
        })
        .unwrap();
    instance
        .call(Function::SetInteger, |i| i.set_integer(&[source], &[3]))
        .unwrap();
    instance
        .call(Function::SetupExperiment, |i| i.setup_experiment(0.0, None))
        .unwrap();
    let (count, bytes) = allocations_of_do_steps(&mut instance);
    assert_eq!(
        (count, bytes),
        (0, 0),
        "{STEPS} table fmi2DoStep calls allocated"
    );
}

#[test]
fn a_co_simulated_controller_step_allocates_nothing() {
    // The controller and the plant as separate instances, wired as a master wires them: the
    // plant's state into the controller, its torques into the plant, both step. The robot
    // starts on the reference, so every settling tracker is the relative kind (a buffer the
    // controller copies at every measurement).
    let stop = (STEPS + 1) as f64 * 0.01;
    let start = |fmu: Fmu, set: &[(Var, f64)]| {
        let mut instance = Instance::new(fmu, "no-alloc", Box::new(NoLog), false);
        for (var, value) in set {
            let vr = *var as u32;
            instance
                .call(Function::SetReal, |i| i.set_real(&[vr], &[*value]))
                .unwrap();
        }
        instance
            .call(Function::SetupExperiment, |i| {
                i.setup_experiment(0.0, Some(stop))
            })
            .unwrap();
        instance
            .call(Function::EnterInitializationMode, |i| {
                i.enter_initialization_mode()
            })
            .unwrap();
        instance
    };
    let reference = Params::default().reference;
    let mut plant = start(
        Fmu::Plant,
        &[
            (Var::X0, reference.xd0),
            (Var::Y0, reference.yd0),
            (Var::Theta0, reference.thetad0),
        ],
    );
    plant
        .call(Function::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
    let mut controller = start(Fmu::Controller, &[]);
    let state = [Var::X, Var::Y, Var::Theta, Var::V, Var::W].map(|v| v as u32);
    let torques = [Var::Tau1, Var::Tau2].map(|v| v as u32);
    let (mut x, mut tau) = ([0.0; 5], [0.0; 2]);
    let mut exchange = |c: &mut Instance, p: &mut Instance| {
        p.call(Function::GetReal, |i| i.get_real(&state, &mut x))?;
        c.call(Function::SetReal, |i| i.set_real(&state, &x))?;
        c.call(Function::GetReal, |i| i.get_real(&torques, &mut tau))?;
        p.call(Function::SetReal, |i| i.set_real(&torques, &tau))
    };
    plant
        .call(Function::GetReal, |i| i.get_real(&state, &mut [0.0; 5]))
        .unwrap();
    exchange(&mut controller, &mut plant).unwrap();
    controller
        .call(Function::ExitInitializationMode, |i| {
            i.exit_initialization_mode()
        })
        .unwrap();
    exchange(&mut controller, &mut plant).unwrap();
    let mut step = |c: &mut Instance, p: &mut Instance, j: usize| {
        let t = j as f64 * 0.01;
        c.call(Function::DoStep, |i| i.do_step(t, 0.01))?;
        p.call(Function::DoStep, |i| i.do_step(t, 0.01))?;
        exchange(c, p)
    };
    step(&mut controller, &mut plant, 0).unwrap(); // warm-up
    let (result, count, bytes) = allocations_in(|| {
        for j in 1..=STEPS {
            step(&mut controller, &mut plant, j)?;
        }
        Ok::<_, wmr_tracking::fmi2::status::Status>(())
    });
    result.unwrap();
    assert_eq!(
        (count, bytes),
        (0, 0),
        "{STEPS} co-simulated steps allocated"
    );
}
